//! Particle state as a struct of arrays, `f64`, SI units.

use crate::math::Vector;

/// Extra fields a model evolves in time beside position, velocity, density
/// and energy: none for the hydro model (`()`), deviatoric stress and damage
/// for the solid model. The integrators only need these few operations, so a
/// hydro run carries and pays for nothing.
pub trait Fields: Clone + Send + Sync {
    /// Time derivatives of the fields.
    type Rates: Clone + Send + Sync;
    /// Zeroed rates for `n` particles.
    fn zero_rates(&self, n: usize) -> Self::Rates;
    /// `self = base + dt * rates`.
    fn set_advanced(&mut self, base: &Self, rates: &Self::Rates, dt: f64);
    /// `self += dt * rates`.
    fn kick(&mut self, rates: &Self::Rates, dt: f64);
    /// `self = (a + b) / 2`.
    fn set_mean(&mut self, a: &Self, b: &Self);
    /// Largest scaled difference between two states (for error control).
    fn max_error(&self, other: &Self, rtol: f64) -> f64;
    /// First particle and field name holding a non-finite value.
    fn first_non_finite(&self) -> Option<(usize, &'static str)>;
    /// Appends the evolved fields as numbers (checkpoints).
    fn write_f64s(&self, out: &mut Vec<f64>);
    /// Reads back what [`Fields::write_f64s`] wrote; `None` when `src` runs out.
    fn read_f64s(&mut self, src: &mut std::slice::Iter<'_, f64>) -> Option<()>;
    /// Appends the rates as numbers (checkpoints).
    fn write_rate_f64s(rates: &Self::Rates, out: &mut Vec<f64>);
    /// Reads back what [`Fields::write_rate_f64s`] wrote.
    fn read_rate_f64s(rates: &mut Self::Rates, src: &mut std::slice::Iter<'_, f64>) -> Option<()>;
    /// The model's own output columns (name, one value per particle); the
    /// snapshot files, recordings and viewers show them. None by default.
    fn output_columns(&self) -> Vec<(&'static str, Vec<f64>)> {
        Vec::new()
    }
    /// `self = src`, reusing `self`'s allocations (the integrators copy the
    /// state every step).
    fn copy_from(&mut self, src: &Self) {
        *self = src.clone();
    }
    /// Mean damage per SPH particle, as Fig. 2 of the paper averages it
    /// ("average damage per SPH particle"), where damage is modelled.
    fn mean_damage(&self) -> Option<f64> {
        None
    }
}

impl Fields for () {
    type Rates = ();
    fn zero_rates(&self, _n: usize) {}
    fn set_advanced(&mut self, _: &(), _: &(), _: f64) {}
    fn kick(&mut self, _: &(), _: f64) {}
    fn set_mean(&mut self, _: &(), _: &()) {}
    fn max_error(&self, _: &(), _: f64) -> f64 {
        0.0
    }
    fn first_non_finite(&self) -> Option<(usize, &'static str)> {
        None
    }
    fn write_f64s(&self, _: &mut Vec<f64>) {}
    fn read_f64s(&mut self, _: &mut std::slice::Iter<'_, f64>) -> Option<()> {
        Some(())
    }
    fn write_rate_f64s(_: &(), _: &mut Vec<f64>) {}
    fn read_rate_f64s(_: &mut (), _: &mut std::slice::Iter<'_, f64>) -> Option<()> {
        Some(())
    }
}

/// All particles of a run.
#[derive(Clone, Debug)]
pub struct Particles<const D: usize, F: Fields = ()> {
    /// Stable identifier (the index at set-up).
    pub id: Vec<u32>,
    pub pos: Vec<Vector<D>>,
    pub vel: Vec<Vector<D>>,
    pub mass: Vec<f64>,
    /// Density, integrated by the continuity equation (eq. 1).
    pub rho: Vec<f64>,
    /// Specific internal energy [J/kg].
    pub u: Vec<f64>,
    /// Index into the run's material table.
    pub material: Vec<u16>,
    /// Body of origin (index of the set-up's body; 0 where there is one).
    pub body: Vec<u16>,
    /// Kinematic particles: they move with their initial velocity, feel no
    /// force and keep their density and energy (shock-tube walls at rest,
    /// the driven grips of a tension rod); neighbours of the others.
    pub frozen: Vec<bool>,
    pub fields: F,
}

/// Time derivatives of the evolved state.
#[derive(Clone, Debug)]
pub struct Rates<const D: usize, R: Clone = ()> {
    pub acc: Vec<Vector<D>>,
    pub drho: Vec<f64>,
    pub du: Vec<f64>,
    /// Signal speed per particle for the Courant condition [m/s].
    pub vsig: Vec<f64>,
    /// Pressure at the evaluation \[Pa\] (reused by outputs).
    pub p: Vec<f64>,
    /// Sound speed at the evaluation [m/s].
    pub cs: Vec<f64>,
    pub fields: R,
}

/// One particle's initial values, for [`Particles::push`].
#[derive(Clone, Copy, Debug)]
pub struct NewParticle<const D: usize> {
    pub pos: Vector<D>,
    pub vel: Vector<D>,
    pub mass: f64,
    pub rho: f64,
    pub u: f64,
    pub material: u16,
    pub body: u16,
    pub frozen: bool,
}

impl<const D: usize> Particles<D> {
    /// No particles, no model fields (what set-ups start from).
    pub fn empty() -> Self {
        Self {
            id: Vec::new(),
            pos: Vec::new(),
            vel: Vec::new(),
            mass: Vec::new(),
            rho: Vec::new(),
            u: Vec::new(),
            material: Vec::new(),
            body: Vec::new(),
            frozen: Vec::new(),
            fields: (),
        }
    }

    /// The same particles with a model's fields (built by
    /// [`crate::model::Model::init_fields`]).
    pub fn with_fields<F: Fields>(self, fields: F) -> Particles<D, F> {
        Particles {
            id: self.id,
            pos: self.pos,
            vel: self.vel,
            mass: self.mass,
            rho: self.rho,
            u: self.u,
            material: self.material,
            body: self.body,
            frozen: self.frozen,
            fields,
        }
    }

    /// Appends a particle; its id is its index.
    pub fn push(&mut self, n: NewParticle<D>) {
        self.id.push(self.pos.len() as u32);
        self.pos.push(n.pos);
        self.vel.push(n.vel);
        self.mass.push(n.mass);
        self.rho.push(n.rho);
        self.u.push(n.u);
        self.material.push(n.material);
        self.body.push(n.body);
        self.frozen.push(n.frozen);
    }
}

impl<const D: usize, F: Fields> Particles<D, F> {
    /// `self = src`, reusing `self`'s allocations. The destructuring makes
    /// a field added to [`Particles`] a compile error here until it is copied.
    pub fn copy_from(&mut self, src: &Self) {
        let Self {
            id,
            pos,
            vel,
            mass,
            rho,
            u,
            material,
            body,
            frozen,
            fields,
        } = self;
        id.clone_from(&src.id);
        pos.clone_from(&src.pos);
        vel.clone_from(&src.vel);
        mass.clone_from(&src.mass);
        rho.clone_from(&src.rho);
        u.clone_from(&src.u);
        material.clone_from(&src.material);
        body.clone_from(&src.body);
        frozen.clone_from(&src.frozen);
        fields.copy_from(&src.fields);
    }

    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    pub fn zero_rates(&self) -> Rates<D, F::Rates> {
        let n = self.len();
        Rates {
            acc: vec![Vector::<D>::zeros(); n],
            drho: vec![0.0; n],
            du: vec![0.0; n],
            vsig: vec![0.0; n],
            p: vec![0.0; n],
            cs: vec![0.0; n],
            fields: self.fields.zero_rates(n),
        }
    }

    /// `self = base + dt * d/dt(base)`, with `vel_rate` the velocity that moves
    /// positions (frozen particles stay put).
    pub fn set_advanced(
        &mut self,
        base: &Self,
        vel_rate: &[Vector<D>],
        rates: &Rates<D, F::Rates>,
        dt: f64,
    ) {
        for i in 0..self.len() {
            self.pos[i] = base.pos[i] + vel_rate[i] * dt;
            if base.frozen[i] {
                continue;
            }
            self.vel[i] = base.vel[i] + rates.acc[i] * dt;
            self.rho[i] = base.rho[i] + rates.drho[i] * dt;
            self.u[i] = base.u[i] + rates.du[i] * dt;
        }
        self.fields.set_advanced(&base.fields, &rates.fields, dt);
    }

    /// Kick: velocity, density, energy and fields by `dt` times their rates.
    pub fn kick(&mut self, rates: &Rates<D, F::Rates>, dt: f64) {
        for i in 0..self.len() {
            if self.frozen[i] {
                continue;
            }
            self.vel[i] += rates.acc[i] * dt;
            self.rho[i] += rates.drho[i] * dt;
            self.u[i] += rates.du[i] * dt;
        }
        self.fields.kick(&rates.fields, dt);
    }

    /// Drift: positions by `dt` times the velocity (kinematic ones too).
    pub fn drift(&mut self, dt: f64) {
        for i in 0..self.len() {
            self.pos[i] += self.vel[i] * dt;
        }
    }

    /// First non-finite value: (particle index, quantity).
    pub fn first_non_finite(&self) -> Option<(usize, &'static str)> {
        for i in 0..self.len() {
            if !self.pos[i].iter().all(|x| x.is_finite()) {
                return Some((i, "position"));
            }
            if !self.vel[i].iter().all(|x| x.is_finite()) {
                return Some((i, "velocity"));
            }
            if !self.rho[i].is_finite() {
                return Some((i, "density"));
            }
            if !self.u[i].is_finite() {
                return Some((i, "internal energy"));
            }
        }
        self.fields.first_non_finite()
    }
}

impl<const D: usize, F: Fields> Particles<D, F> {
    /// `self = (a + b) / 2` for every evolved quantity.
    pub fn set_mean(&mut self, a: &Self, b: &Self) {
        for i in 0..self.len() {
            self.pos[i] = (a.pos[i] + b.pos[i]) * 0.5;
            self.vel[i] = (a.vel[i] + b.vel[i]) * 0.5;
            self.rho[i] = 0.5 * (a.rho[i] + b.rho[i]);
            self.u[i] = 0.5 * (a.u[i] + b.u[i]);
        }
        self.fields.set_mean(&a.fields, &b.fields);
    }
}

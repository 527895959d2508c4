//! One simulation: state, model, materials and the integrator's memory.
//! Pure computation: no I/O and no threads of its own (rayon inside loops).

mod self_gravity;

use crate::gravity::GravityParams;
use crate::integrate::{
    GravityHistory, Integrator, Limiter, StepLimit, TimeStepParams, scaled_error, stable_step,
};
use crate::kernel::{Kernel, KernelEval};
use crate::material::Material;
use crate::math::{Vector, deterministic_sum};
use crate::model::{Model, SphContext};
use crate::neighbour::{NeighbourList, VerletLists};
use crate::particles::{Fields, Particles, Rates};
use self_gravity::SelfGravity;

/// Why a run cannot go on.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("non-finite {quantity} of particle {id} at t = {t_s} s")]
    NonFinite {
        id: u32,
        quantity: &'static str,
        t_s: f64,
    },
    /// The continuity equation (eq. 1) over one step took a density to or
    /// below zero: no equation of state or kernel sum can go on from there.
    #[error(
        "density of particle {id} fell to {rho_kgm3:e} kg/m^3 in the step of {dt_s:e} s from t = {t_s} s"
    )]
    NonPositiveDensity {
        id: u32,
        rho_kgm3: f64,
        dt_s: f64,
        t_s: f64,
    },
    #[error(
        "time step collapsed to {dt_s:e} s (below dt_min_s = {dt_min_s:e} s) at t = {t_s} s, set by the {limiter} criterion of particle {id}"
    )]
    StepCollapse {
        dt_s: f64,
        dt_min_s: f64,
        limiter: &'static str,
        id: u32,
        t_s: f64,
    },
}

/// Conserved quantities of a state (3-vectors whatever the dimension).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Budget {
    pub e_kin_j: f64,
    pub e_int_j: f64,
    pub e_grav_j: f64,
    pub momentum: [f64; 3],
    pub angular_momentum: [f64; 3],
    /// Particles whose specific internal energy has fallen below zero (the
    /// EOS evaluates them at zero; reported, not hidden).
    pub n_u_negative: usize,
}

impl Budget {
    pub fn e_tot_j(&self) -> f64 {
        self.e_kin_j + self.e_int_j + self.e_grav_j
    }
}

fn to3<const D: usize>(v: &Vector<D>) -> [f64; 3] {
    let mut o = [0.0; 3];
    for d in 0..D.min(3) {
        o[d] = v[d];
    }
    o
}

/// What one accepted step did.
#[derive(Clone, Copy, Debug)]
pub struct StepInfo {
    pub dt_s: f64,
    pub limiter: Limiter,
    pub rejected: u32,
}

pub struct Simulation<'m, const D: usize, M: Model<D>> {
    pub model: M,
    pub materials: &'m [Material],
    pub kernel: Kernel,
    pub h_m: f64,
    pub balsara: bool,
    pub integrator: Integrator,
    pub time_step: TimeStepParams,
    pub state: Particles<D, M::Fields>,
    /// Rates at the current state (leapfrog: at the predicted state).
    pub rates: Rates<D, <M::Fields as Fields>::Rates>,
    pub t_s: f64,
    pub steps: u64,
    /// Derivative evaluations so far (the cost measure of the comparison).
    pub evaluations: u64,
    pub rejected_steps: u64,
    /// Self-gravity, when the scene asks for it (no tree is built otherwise).
    gravity: Option<SelfGravity>,
    next: StepLimit,
    /// RK2's proposal for the next step from the error control.
    rk_dt_s: f64,
    neighbours: NeighbourList,
    search: VerletLists<D>,
    /// Buffers kept between steps so a step allocates nothing: the state
    /// before the step (restored when it turns non-finite), the leapfrog's
    /// predicted state and the rates' spare.
    spare_before: Option<Particles<D, M::Fields>>,
    spare_predicted: Option<Particles<D, M::Fields>>,
    spare_rates: Option<Rates<D, <M::Fields as Fields>::Rates>>,
}

/// Default Verlet skin of the neighbour search, as a fraction of `h`.
pub const DEFAULT_NEIGHBOUR_SKIN: f64 = 0.2;

impl<'m, const D: usize, M: Model<D>> Simulation<'m, D, M> {
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: M,
        materials: &'m [Material],
        kernel: Kernel,
        h_m: f64,
        balsara: bool,
        integrator: Integrator,
        time_step: TimeStepParams,
        state: Particles<D, M::Fields>,
        gravity: Option<GravityParams>,
    ) -> Self {
        let rates = state.zero_rates();
        let gravity = gravity.map(|g| SelfGravity::new(g, kernel, h_m));
        let mut sim = Self {
            model,
            materials,
            kernel,
            h_m,
            balsara,
            integrator,
            time_step,
            state,
            rates,
            t_s: 0.0,
            steps: 0,
            evaluations: 0,
            rejected_steps: 0,
            next: StepLimit {
                dt_s: 0.0,
                limiter: Limiter::MaxStep,
                particle: 0,
            },
            gravity,
            rk_dt_s: f64::INFINITY,
            neighbours: NeighbourList::default(),
            search: VerletLists::new(DEFAULT_NEIGHBOUR_SKIN),
            spare_before: None,
            spare_predicted: None,
            spare_rates: None,
        };
        sim.refresh();
        sim
    }

    /// Rates and step limit at the current state.
    fn refresh(&mut self) {
        let mut rates = self.state.zero_rates();
        let mut s = self.state.clone();
        self.evaluate(&mut s, &mut rates);
        self.state = s;
        self.rates = rates;
        if self.gravity_split()
            && let Some(g) = self.gravity.as_mut()
        {
            let acc = g.field(&self.state.pos, &self.state.mass, true);
            g.history = GravityHistory::start(self.t_s, acc);
            g.add_predicted(self.t_s, &self.state.frozen, &mut self.rates.acc);
        }
        self.next = stable_step(&self.state, &self.rates, 0.5 * self.h_m, &self.time_step);
    }

    /// Whether gravity is sub-stepped ([`GravityHistory`]: leapfrog with
    /// `substeps > 1`) rather than part of every evaluation.
    fn gravity_split(&self) -> bool {
        self.integrator == Integrator::Leapfrog
            && self.gravity.as_ref().is_some_and(|g| g.params.substeps > 1)
    }

    /// The potential energy [J] of the last gravity evaluation, computed
    /// from the current positions where that evaluation left it out.
    fn e_grav_now(&self) -> f64 {
        self.gravity
            .as_ref()
            .map_or(0.0, |g| g.e_grav_now(&self.state.pos, &self.state.mass))
    }

    /// Closes the open gravity interval when the SPH steps have reached its
    /// end: the positions, velocities and the state's rates corrected from
    /// the predicted field to the field at the new positions.
    fn close_gravity_interval(&mut self) {
        let Some(g) = self.gravity.as_mut() else {
            return;
        };
        let s = &mut self.state;
        let Some((end_s, corrections)) = g.close_interval(self.t_s, &s.pos, &s.mass) else {
            return;
        };
        self.t_s = end_s;
        for (i, c) in corrections.iter().enumerate() {
            if !s.frozen[i] {
                for d in 0..D.min(3) {
                    s.pos[i][d] += c.dx_m[d];
                    s.vel[i][d] += c.dv_mps[d];
                    self.rates.acc[i][d] += c.da_mps2[d];
                }
            }
        }
    }

    fn ctx(&self) -> SphContext<'m, D> {
        SphContext {
            kernel: KernelEval::new(self.kernel, self.h_m),
            h_m: self.h_m,
            materials: self.materials,
            balsara: self.balsara,
        }
    }

    /// Neighbour search and model right-hand sides at `s`, with the
    /// densities of `s` set from its positions where the model sums them
    /// (then `true`: [`Model::update_density`]).
    fn evaluate(
        &mut self,
        s: &mut Particles<D, M::Fields>,
        out: &mut Rates<D, <M::Fields as Fields>::Rates>,
    ) -> bool {
        self.search
            .neighbours_into(&s.pos, self.h_m, &mut self.neighbours);
        let ctx = self.ctx();
        let summed = self.model.update_density(&ctx, s, &self.neighbours);
        self.model.rates(&ctx, s, &self.neighbours, out);
        if !self.gravity_split()
            && let Some(g) = self.gravity.as_mut()
        {
            let g = g.field(&s.pos, &s.mass, true);
            for i in 0..s.len() {
                if !s.frozen[i] {
                    for d in 0..D.min(3) {
                        out.acc[i][d] += g[i][d];
                    }
                }
            }
        }
        self.evaluations += 1;
        summed
    }

    /// The progress scalars a checkpoint needs (the impact record is the
    /// caller's).
    pub fn progress(&self, output_index: u64, impact: [f64; 12]) -> crate::checkpoint::Progress {
        crate::checkpoint::Progress {
            t_s: self.t_s,
            steps: self.steps,
            evaluations: self.evaluations,
            rejected_steps: self.rejected_steps,
            output_index,
            next_dt_s: self.next.dt_s,
            next_limiter: self.next.limiter.code(),
            next_particle: self.next.particle as u64,
            rk_dt_s: self.rk_dt_s,
            e_grav_j: self.e_grav_now(),
            impact,
            gravity_prev: self.gravity.as_ref().and_then(|g| g.history.prev.clone()),
            gravity_last: self
                .gravity
                .as_ref()
                .filter(|_| self.gravity_split())
                .map(|g| g.history.acc.clone()),
            rates_hold_gravity: true,
        }
    }

    /// Puts back the progress of a checkpoint whose state and rates have
    /// been loaded into `self.state` and `self.rates`. The neighbour lists
    /// are rebuilt at the next evaluation, as in an uninterrupted run.
    pub fn restore_progress(&mut self, p: &crate::checkpoint::Progress) {
        self.t_s = p.t_s;
        self.steps = p.steps;
        self.evaluations = p.evaluations;
        self.rejected_steps = p.rejected_steps;
        self.next = StepLimit {
            dt_s: p.next_dt_s,
            limiter: Limiter::from_code(p.next_limiter).unwrap_or(Limiter::MaxStep),
            particle: p.next_particle as usize,
        };
        self.rk_dt_s = p.rk_dt_s;
        self.search
            .neighbours_into(&self.state.pos, self.h_m, &mut self.neighbours);
        // Checkpoints are taken between gravity intervals and store the
        // last two evaluations (the last was taken before its interval's
        // position correction, so cannot be recomputed), so the run
        // continues bit for bit. A format-4 checkpoint lacks the last; its
        // positions are those its tree saw.
        let t_s = self.t_s;
        if let Some(g) = self.gravity.as_mut() {
            g.interval = None;
            g.e_grav_j = Some(p.e_grav_j);
        }
        if self.gravity_split()
            && let Some(g) = self.gravity.as_mut()
        {
            let acc = match &p.gravity_last {
                Some(acc) => acc.clone(),
                None => g.field(&self.state.pos, &self.state.mass, false),
            };
            g.history = GravityHistory::resume(t_s, acc, p.gravity_prev.clone());
            if !p.rates_hold_gravity {
                // A format-3 checkpoint (impulse splitting): its rates are
                // the SPH forces alone and its velocities complete.
                g.add_predicted(t_s, &self.state.frozen, &mut self.rates.acc);
            }
            g.e_grav_j = Some(p.e_grav_j);
        }
    }

    /// False inside a gravity interval of sub-stepped gravity, where the
    /// velocities still lack the interval's correction and the potential
    /// energy is that of the interval's start.
    pub fn gravity_synchronised(&self) -> bool {
        self.gravity.as_ref().is_none_or(|g| g.interval.is_none())
    }

    /// The orbit of bodies `a` and `b` now, with their exact mutual
    /// potential under the solver's own softening and constant
    /// ([`crate::bodies::orbit_energy`]); `None` without gravity or either body.
    pub fn orbit_energy(&self, a: u16, b: u16) -> Option<crate::bodies::OrbitEnergy> {
        let g = self.gravity.as_ref()?;
        crate::bodies::orbit_energy(&self.state, a, b, &g.soft, g.params.constant_si)
    }

    /// The virial of the self-gravity now, by direct summation with the
    /// solver's own softening and constant ([`crate::bodies::gravity_virial_j`]);
    /// `None` without gravity.
    pub fn gravity_virial_j(&self) -> Option<f64> {
        let g = self.gravity.as_ref()?;
        Some(crate::bodies::gravity_virial_j(
            &self.state,
            &g.soft,
            g.params.constant_si,
        ))
    }

    /// Self-gravity evaluations so far (tree builds and walks).
    pub fn tree_evaluations(&self) -> u64 {
        self.gravity.as_ref().map_or(0, |g| g.evaluations)
    }

    /// Rebuilds of the Verlet candidate lists so far (full cell-grid
    /// searches); every other evaluation only filtered the candidates.
    pub fn neighbour_rebuilds(&self) -> u64 {
        self.search.rebuilds()
    }

    /// Neighbour lists of the last evaluation.
    pub fn neighbours(&self) -> &NeighbourList {
        &self.neighbours
    }

    /// The step the criteria allow now.
    pub fn step_limit(&self) -> StepLimit {
        self.next
    }

    /// First particle whose rates are not finite, and which rate.
    fn non_finite_rate(&self) -> Option<(usize, &'static str)> {
        let r = &self.rates;
        (0..self.state.len()).find_map(|i| {
            // The magnitude too: components near 1e308 overflow |a| (and dt).
            if !r.acc[i].norm().is_finite() {
                Some((i, "acceleration"))
            } else if !r.drho[i].is_finite() {
                Some((i, "density rate"))
            } else if !r.du[i].is_finite() {
                Some((i, "internal energy rate"))
            } else if !r.p[i].is_finite() {
                Some((i, "pressure"))
            } else {
                None
            }
        })
    }

    /// One step towards the output time `t_out_s`, never past it, landing
    /// on it exactly when the step ends within rounding of it (so an output
    /// loop `while sim.t_s < t_out_s` ends there, not a sliver short).
    pub fn step_toward(&mut self, t_out_s: f64) -> Result<StepInfo, SimError> {
        let info = self.step(t_out_s - self.t_s)?;
        if t_out_s - self.t_s < 1e-12 * t_out_s {
            self.t_s = t_out_s;
        }
        Ok(info)
    }

    /// Advances by one step no longer than `dt_cap_s` (to land on output times).
    pub fn step(&mut self, dt_cap_s: f64) -> Result<StepInfo, SimError> {
        if let Some((i, quantity)) = self.non_finite_rate() {
            return Err(SimError::NonFinite {
                id: self.state.id[i],
                quantity,
                t_s: self.t_s,
            });
        }
        let mut limit = self.next;
        if self.integrator == Integrator::Rk2 && self.rk_dt_s < limit.dt_s {
            limit = StepLimit {
                dt_s: self.rk_dt_s,
                limiter: Limiter::ErrorControl,
                particle: limit.particle,
            };
        }
        // The physics' own limit must clear dt_min_s; the cuts below (to
        // land on an output time, or on a gravity interval's end in equal
        // steps) may shorten a step as far as they need. Checked after
        // them, the collapse went unseen whenever a gravity interval
        // shortened the step by a hair, which is nearly always: a run
        // whose sound speed demanded 1e-5 s steps crawled on instead.
        self.check_step(&limit)?;
        let split = self.gravity_split();
        if split
            && let Some(g) = self.gravity.as_mut()
            && g.interval.is_none()
        {
            g.open_interval(
                self.t_s,
                self.next.dt_s,
                &self.time_step,
                self.h_m,
                dt_cap_s,
            );
        }
        if dt_cap_s < limit.dt_s {
            limit = StepLimit {
                dt_s: dt_cap_s,
                limiter: Limiter::OutputTime,
                particle: limit.particle,
            };
        }
        if let Some((end_s, _)) = self.gravity.as_ref().and_then(|g| g.interval) {
            // The rest of the interval in equal steps no longer than the
            // limit, so no sliver step is left at its end.
            let rest = end_s - self.t_s;
            let dt = rest / (rest / limit.dt_s * (1.0 - 1e-9)).ceil().max(1.0);
            if dt < limit.dt_s {
                limit = StepLimit {
                    dt_s: dt,
                    limiter: Limiter::GravityInterval,
                    particle: limit.particle,
                };
            }
        }
        let mut before = self
            .spare_before
            .take()
            .unwrap_or_else(|| self.state.clone());
        before.copy_from(&self.state);
        let info = match self.integrator {
            Integrator::Leapfrog => self.leapfrog(limit),
            Integrator::Rk2 => self.rk2(limit)?,
        };
        if let Some((i, quantity)) = self.state.first_non_finite() {
            let id = self.state.id[i];
            self.state = before;
            return Err(SimError::NonFinite {
                id,
                quantity,
                t_s: self.t_s,
            });
        }
        // (Left alone, the next density-change limit, rho / |drho/dt|, came
        // out negative and was reported as a collapsed step.)
        if let Some(i) = self.state.rho.iter().position(|r| *r <= 0.0) {
            let (id, rho_kgm3) = (self.state.id[i], self.state.rho[i]);
            self.state = before;
            return Err(SimError::NonPositiveDensity {
                id,
                rho_kgm3,
                dt_s: info.dt_s,
                t_s: self.t_s,
            });
        }
        self.spare_before = Some(before);
        if split {
            self.close_gravity_interval();
        }
        self.steps += 1;
        Ok(info)
    }

    /// A step is collapsed when it is shorter than `dt_min_s` (a step of
    /// exactly `dt_min_s`, as `dt_min_s = dt_max_s` asks for, is not), or
    /// not a positive finite length at all.
    fn check_step(&self, limit: &StepLimit) -> Result<(), SimError> {
        let dt = limit.dt_s;
        if !(dt > 0.0 && dt >= self.time_step.dt_min_s && dt.is_finite()) {
            return Err(SimError::StepCollapse {
                dt_s: limit.dt_s,
                dt_min_s: self.time_step.dt_min_s,
                limiter: limit.limiter.as_str(),
                id: self.state.id[limit.particle],
                t_s: self.t_s,
            });
        }
        Ok(())
    }

    /// Kick-drift-kick with predicted velocities for the force evaluation.
    fn leapfrog(&mut self, limit: StepLimit) -> StepInfo {
        let dt = limit.dt_s;
        let spare = self
            .spare_rates
            .take()
            .unwrap_or_else(|| self.state.zero_rates());
        let old_rates = std::mem::replace(&mut self.rates, spare);
        self.state.kick(&old_rates, 0.5 * dt);
        self.state.drift(dt);
        let mut predicted = self
            .spare_predicted
            .take()
            .unwrap_or_else(|| self.state.clone());
        predicted.copy_from(&self.state);
        predicted.kick(&old_rates, 0.5 * dt);
        let mut new_rates = old_rates;
        if self.evaluate(&mut predicted, &mut new_rates) {
            // The prediction moved no particle: its sums are the state's.
            self.state.rho.copy_from_slice(&predicted.rho);
        }
        if let Some(g) = self.gravity.as_ref().filter(|g| g.interval.is_some()) {
            g.add_predicted(self.t_s + dt, &self.state.frozen, &mut new_rates.acc);
        }
        self.spare_predicted = Some(predicted);
        self.state.kick(&new_rates, 0.5 * dt);
        self.model.project(self.materials, &mut self.state);
        self.spare_rates = Some(std::mem::replace(&mut self.rates, new_rates));
        self.t_s += dt;
        self.next = stable_step(&self.state, &self.rates, 0.5 * self.h_m, &self.time_step);
        StepInfo {
            dt_s: dt,
            limiter: limit.limiter,
            rejected: 0,
        }
    }

    /// Heun's method with the embedded Euler step as error estimate.
    fn rk2(&mut self, mut limit: StepLimit) -> Result<StepInfo, SimError> {
        let mut rejected = 0;
        let mut k2 = self.state.zero_rates();
        loop {
            let dt = limit.dt_s;
            let mut euler = self.state.clone();
            euler.set_advanced(&self.state, &self.state.vel, &self.rates, dt);
            self.evaluate(&mut euler, &mut k2);
            let mut tmp = euler.clone();
            tmp.set_advanced(&euler, &euler.vel, &k2, dt);
            let mut heun = self.state.clone();
            heun.set_mean(&self.state, &tmp);
            let err = scaled_error(
                &heun,
                &euler,
                &self.rates.cs,
                0.5 * self.h_m,
                &self.time_step,
            );
            let factor = if err > 0.0 {
                (0.9 * err.powf(-0.5)).clamp(0.2, 2.0)
            } else {
                2.0
            };
            if err <= 1.0 {
                self.state = heun;
                self.model.project(self.materials, &mut self.state);
                let mut rates = std::mem::replace(&mut self.rates, k2);
                let mut s = self.state.clone();
                self.evaluate(&mut s, &mut rates);
                self.state = s;
                self.rates = rates;
                self.t_s += dt;
                self.rk_dt_s = dt * factor;
                self.next = stable_step(&self.state, &self.rates, 0.5 * self.h_m, &self.time_step);
                return Ok(StepInfo {
                    dt_s: dt,
                    limiter: limit.limiter,
                    rejected,
                });
            }
            rejected += 1;
            self.rejected_steps += 1;
            limit = StepLimit {
                dt_s: dt * factor.min(0.9),
                limiter: Limiter::ErrorControl,
                particle: limit.particle,
            };
            self.check_step(&limit)?;
        }
    }

    /// Energies and momenta of the current state, summed in a fixed order.
    pub fn budget(&self) -> Budget {
        let s = &self.state;
        let n = s.len();
        let e_kin_j = deterministic_sum((0..n).map(|i| 0.5 * s.mass[i] * s.vel[i].norm_squared()));
        let e_int_j = deterministic_sum((0..n).map(|i| s.mass[i] * s.u[i]));
        let mut momentum = [0.0; 3];
        let mut angular_momentum = [0.0; 3];
        for k in 0..3 {
            momentum[k] = deterministic_sum((0..n).map(|i| to3(&(s.vel[i] * s.mass[i]))[k]));
            angular_momentum[k] = deterministic_sum((0..n).map(|i| {
                let x = to3(&s.pos[i]);
                let v = to3(&s.vel[i]);
                let l = [
                    x[1] * v[2] - x[2] * v[1],
                    x[2] * v[0] - x[0] * v[2],
                    x[0] * v[1] - x[1] * v[0],
                ];
                s.mass[i] * l[k]
            }));
        }
        Budget {
            e_kin_j,
            e_int_j,
            e_grav_j: self.e_grav_now(),
            momentum,
            angular_momentum,
            n_u_negative: (0..n).filter(|&i| s.u[i] < 0.0 && !s.frozen[i]).count(),
        }
    }
}

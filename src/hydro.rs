//! The strengthless hydro model, Maindl et al. (2015), Sect. 2.2, eq. (11),
//! with the continuity equation (1) integrated for the density and the
//! Monaghan (1992) artificial viscosity.
//!
//! SPH forms (Monaghan 1992, with `W_ij = W(|x_i - x_j|, h)` and
//! `v_ij = v_i - v_j`):
//! - eq. (1), `drho/dt = -rho div v`:
//!   `drho_i/dt = rho_i sum_j (m_j / rho_j) v_ij . grad_i W_ij`.
//!   The volume-weighted divergence (rather than `sum_j m_j v_ij . grad W`)
//!   stays consistent across density jumps where neighbour masses differ
//!   (the shock tube's contact, the target's ice/basalt interface): with the
//!   mass-weighted form the first particle of the light side of a factor-8
//!   jump is emptied within a few steps.
//! - eq. (11), momentum:
//!   `dv_i/dt = -sum_j m_j (p_i/rho_i^2 + p_j/rho_j^2 + Pi_ij) grad_i W_ij`
//! - eq. (11), energy:
//!   `du_i/dt = p_i/rho_i^2 sum_j m_j v_ij . grad_i W_ij + 1/2 sum_j m_j Pi_ij v_ij . grad_i W_ij`
//!
//! Momentum and energy are the classic conservative pair (Monaghan 1992), as
//! in the paper's code family. The alternative `(p_i + p_j)/(rho_i rho_j)`
//! pair (Ott & Schnetter 2003) was measured against it: no gain on the shock
//! tube (L1 0.03204 against 0.03206 on the equal-spacing lattice) and a
//! worse Sedov radius (-5.6 % against -0.6 % at 32^3), so it is not used
//! (docs/validation.md).
//!
//! Each pair's momentum term is exactly antisymmetric in floating point, so
//! linear momentum is conserved to round-off. Loops gather over each
//! particle's own list, which needs no atomics and gives the same bits for
//! every thread count.

use crate::eos::EosState;
use crate::math::Vector;
use crate::model::{Model, SphContext};
use crate::neighbour::NeighbourList;
use crate::particles::{Particles, Rates};
use rayon::prelude::*;

/// The hydro model: no fields beyond density and energy.
#[derive(Clone, Copy, Debug, Default)]
pub struct Hydro;

/// `epsilon` in the denominator of `mu_ij` (Monaghan 1992), against `r -> 0`.
const AV_EPS: f64 = 0.01;

/// Monaghan (1992) artificial viscosity `Pi_ij` and `mu_ij`.
///
/// `mu_ij = h vr / (r^2 + eps h^2)` for approaching pairs (`vr = v_ij . x_ij < 0`),
/// `Pi_ij = (-alpha c_ij mu_ij + beta mu_ij^2) / rho_ij` with pair means of
/// `c`, `rho`, `alpha`, `beta`. Every operation is symmetric in `i, j`.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn monaghan_viscosity(
    vr: f64,
    r2: f64,
    h_smooth: f64,
    c_mean: f64,
    rho_mean: f64,
    alpha: f64,
    beta: f64,
) -> (f64, f64) {
    if vr >= 0.0 {
        return (0.0, 0.0);
    }
    let mu = h_smooth * vr / (r2 + AV_EPS * h_smooth * h_smooth);
    ((-alpha * c_mean * mu + beta * mu * mu) / rho_mean, mu)
}

/// What every SPH pair term needs: separation `x_i - x_j`, its square and
/// length, the kernel gradient `grad_i W_ij`, the relative velocity
/// `v_i - v_j` and `v_ij . grad_i W_ij`. Shared by the hydro and solid loops.
#[derive(Clone, Copy, Debug)]
pub struct Pair<const D: usize> {
    pub dx: Vector<D>,
    pub r2: f64,
    pub r: f64,
    pub grad: Vector<D>,
    pub dv: Vector<D>,
    pub vgrad: f64,
}

impl<const D: usize> Pair<D> {
    #[inline]
    pub fn new<F: crate::particles::Fields>(
        ctx: &SphContext<'_, D>,
        s: &Particles<D, F>,
        i: usize,
        j: usize,
    ) -> Self {
        let dx = s.pos[i] - s.pos[j];
        let r2 = dx.norm_squared();
        let r = r2.sqrt();
        let grad = dx * ctx.kernel.dw_dr_over_r(r);
        let dv = s.vel[i] - s.vel[j];
        Self {
            dx,
            r2,
            r,
            grad,
            dv,
            vgrad: dv.dot(&grad),
        }
    }

    /// The pair's artificial viscosity `(Pi_ij, mu_ij)` with pair means of
    /// sound speed, density and the materials' coefficients, scaled by the
    /// Balsara factors when given.
    #[inline]
    pub fn viscosity<F: crate::particles::Fields>(
        &self,
        ctx: &SphContext<'_, D>,
        s: &Particles<D, F>,
        (i, j): (usize, usize),
        (c_i, c_j): (f64, f64),
        balsara: Option<&[f64]>,
    ) -> (f64, f64) {
        let mat_i = &ctx.materials[s.material[i] as usize].viscosity;
        let mat_j = &ctx.materials[s.material[j] as usize].viscosity;
        let (mut pi_ij, mu) = monaghan_viscosity(
            self.dv.dot(&self.dx),
            self.r2,
            ctx.h_smooth_m(),
            0.5 * (c_i + c_j),
            0.5 * (s.rho[i] + s.rho[j]),
            0.5 * (mat_i.alpha + mat_j.alpha),
            0.5 * (mat_i.beta + mat_j.beta),
        );
        if let Some(b) = balsara {
            pi_ij *= 0.5 * (b[i] + b[j]);
        }
        (pi_ij, mu)
    }
}

/// Pressure and sound speed of every particle for the strengthless model.
pub fn eos_pass<const D: usize, F: crate::particles::Fields>(
    ctx: &SphContext<'_, D>,
    s: &Particles<D, F>,
    p: &mut [f64],
    cs: &mut [f64],
) {
    p.par_iter_mut()
        .zip(cs.par_iter_mut())
        .enumerate()
        .for_each(|(i, (p, c))| {
            let EosState {
                pressure_pa,
                sound_speed_mps,
                ..
            } = ctx.materials[s.material[i] as usize]
                .eos
                .evaluate_strengthless(s.rho[i], s.u[i]);
            *p = pressure_pa;
            *c = sound_speed_mps;
        });
}

/// Balsara (1995) factor `|div v| / (|div v| + |curl v| + 1e-4 c / h)` per
/// particle: suppresses the viscosity in shear flows.
pub fn balsara_factors<const D: usize, F: crate::particles::Fields>(
    ctx: &SphContext<'_, D>,
    s: &Particles<D, F>,
    nl: &NeighbourList,
    cs: &[f64],
) -> Vec<f64> {
    let hs = ctx.h_smooth_m();
    (0..s.len())
        .into_par_iter()
        .map(|i| {
            let mut div = 0.0;
            let mut curl = [0.0f64; 3];
            for &j in nl.of(i) {
                let j = j as usize;
                let dx = s.pos[i] - s.pos[j];
                let r = dx.norm();
                let g = dx * ctx.kernel.dw_dr_over_r(r);
                let dv = s.vel[i] - s.vel[j];
                div -= s.mass[j] * dv.dot(&g);
                let c = cross(&dv, &g);
                for k in 0..3 {
                    curl[k] -= s.mass[j] * c[k];
                }
            }
            let div = (div / s.rho[i]).abs();
            let curl =
                (curl[0] * curl[0] + curl[1] * curl[1] + curl[2] * curl[2]).sqrt() / s.rho[i];
            div / (div + curl + 1e-4 * cs[i] / hs)
        })
        .collect()
}

/// `a x b` with missing components taken as zero (2D gives the z part only).
#[inline]
fn cross<const D: usize>(a: &Vector<D>, b: &Vector<D>) -> [f64; 3] {
    match D {
        2 => [0.0, 0.0, a[0] * b[1] - a[1] * b[0]],
        3 => [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ],
        _ => [0.0; 3],
    }
}

impl<const D: usize> Model<D> for Hydro {
    type Fields = ();

    fn name(&self) -> &'static str {
        "hydro"
    }

    fn init_fields(&self, _: &Particles<D>, _: &[crate::material::Material]) {}

    fn rates(
        &self,
        ctx: &SphContext<'_, D>,
        s: &Particles<D, ()>,
        nl: &NeighbourList,
        out: &mut Rates<D, ()>,
    ) {
        eos_pass(ctx, s, &mut out.p, &mut out.cs);
        let balsara = ctx.balsara.then(|| balsara_factors(ctx, s, nl, &out.cs));
        let (p, cs) = (&out.p, &out.cs);
        (
            out.acc.par_iter_mut(),
            out.drho.par_iter_mut(),
            out.du.par_iter_mut(),
            out.vsig.par_iter_mut(),
        )
            .into_par_iter()
            .enumerate()
            .for_each(|(i, (acc, drho, du, vsig))| {
                let rhoi = s.rho[i];
                let pi_rho2 = p[i] / (rhoi * rhoi);
                let mat_i = &ctx.materials[s.material[i] as usize].viscosity;
                let mut a = Vector::<D>::zeros();
                let (mut dr, mut de_p, mut de_av, mut mu_max) = (0.0, 0.0, 0.0, 0.0f64);
                for &j in nl.of(i) {
                    let j = j as usize;
                    let pair = Pair::new(ctx, s, i, j);
                    let (grad, vgrad) = (pair.grad, pair.vgrad);
                    let mj = s.mass[j];
                    dr += mj / s.rho[j] * vgrad;
                    let (pi_ij, mu) =
                        pair.viscosity(ctx, s, (i, j), (cs[i], cs[j]), balsara.as_deref());
                    mu_max = mu_max.max(-mu);
                    let rhoj = s.rho[j];
                    a -= grad * (mj * (p[i] / (rhoi * rhoi) + p[j] / (rhoj * rhoj) + pi_ij));
                    de_p += mj * vgrad;
                    de_av += mj * pi_ij * vgrad;
                }
                if s.frozen[i] {
                    *acc = Vector::<D>::zeros();
                    *drho = 0.0;
                    *du = 0.0;
                } else {
                    *acc = a;
                    *drho = rhoi * dr;
                    *du = pi_rho2 * de_p + 0.5 * de_av;
                }
                // Monaghan (1992) signal speed for the Courant condition.
                *vsig = cs[i] + 1.2 * (mat_i.alpha * cs[i] + mat_i.beta * mu_max);
            });
    }
}

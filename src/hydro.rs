//! The strengthless hydro model, Maindl et al. (2015), Sect. 2.2, eq. (11),
//! with the continuity equation (1) integrated for the density (or, for
//! gas tests without free surfaces, the kernel sum: [`Density`]) and the
//! Monaghan (1992) artificial viscosity; optionally the Price (2008)
//! artificial conductivity, which the paper does not have.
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
//! worse Sedov radius (-5.6 % against -0.6 % at 32^3), so it is not used,
//! though it holds a contact at rest across a mass jump exactly, where this
//! pair leaves a pressure blip on the two particles beside the jump
//! (docs/validation.md, "A mass jump at rest").
//!
//! Each pair's momentum term is exactly antisymmetric in floating point, so
//! linear momentum is conserved to round-off. Loops gather over each
//! particle's own list, which needs no atomics and gives the same bits for
//! every thread count.
//!
//! `sph.pressure_gradient = "corrected"` (not the paper's model) replaces
//! the pressure pair by the adjoint of the tensorially corrected gradient,
//! the form the solid model gives its deviatoric stress (Bonet & Lok 1999):
//! `dv_i/dt = -1/rho_i sum_j V_j (p_i C_i^T + p_j C_j^T) grad_i W_ij` and
//! `du_i/dt = p_i/rho_i sum_j V_j v_ij . C_i^T grad_i W_ij`, the exact work
//! of that force (`C_i`: [`crate::correction`], its gain capped at
//! [`MAX_PRESSURE_CORRECTION_GAIN`] where the kernel is under-sampled). The
//! standard pair carries
//! the lattice's kernel sum `-sum_j V_j x_ij (x) grad_i W_ij` into the force
//! along each axis, which on a lattice deformed unequally along the axes
//! biases equilibrium figures (docs/validation.md, Maclaurin spheroids);
//! the corrected pair is exact for linear pressure fields. Both keep linear
//! momentum to round-off.

use crate::correction::{MAX_PRESSURE_CORRECTION_GAIN, correction_matrices, with_gain_at_most};
use crate::eos::EosState;
use crate::kernel::BATCH;
use crate::math::{Tensor, Vector};
use crate::model::{Model, SphContext};
use crate::neighbour::NeighbourList;
use crate::particles::{Particles, Rates};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The hydro model: no fields beyond density and energy.
#[derive(Clone, Copy, Debug, Default)]
pub struct Hydro {
    pub pressure_gradient: PressureGradient,
    pub density: Density,
    /// `alpha_u` of the artificial conductivity (`sph.conductivity_alpha`;
    /// 0, the paper's, conducts nothing): Price (2008, J. Comput. Phys.
    /// 227, 10040),
    /// `du_i/dt += sum_j m_j alpha_u v_sig (u_i - u_j) / rho_ij dW/dr`
    /// with the pair's mean density and the signal speed `v_sig` of
    /// [`ConductivitySignal`].
    /// Without it the energy of a point blast stays in the few particles
    /// that received it, the hot centre keeps mass the exact solution has
    /// swept out, and the shell of the Sedov blast lags the similarity
    /// solution by 8.5-8.9 % from 32^3 to 48^3 (docs/validation.md).
    pub conductivity_alpha: f64,
    /// The conductivity's signal speed `v_sig` (`sph.conductivity_signal`;
    /// read only when `conductivity_alpha > 0`).
    pub conductivity_signal: ConductivitySignal,
}

/// The signal speed of the artificial conductivity.
///
/// Price (2008) takes the pressure jump, which smooths a contact
/// discontinuity but also conducts across every pressure gradient, the
/// hydrostatic one of a self-gravitating body included, so a scene with
/// self-gravity refuses it. Wadsley, Veeravalli & Couchman (2008, MNRAS
/// 387, 427) take the pairs' approach speed along their separation, which
/// vanishes for a body at rest whatever its pressure profile, and Price et
/// al. (2018, PASA 35, e031; the Phantom code) use that form wherever
/// there is self-gravity.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ConductivitySignal {
    /// `v_sig = sqrt(|p_i - p_j| / rho_ij)` (Price 2008).
    #[default]
    Pressure,
    /// `v_sig = |v_ij . x_ij| / |x_ij|` (Wadsley et al. 2008).
    Velocity,
}

/// The pair loop's conduction, a const parameter so that each scene
/// compiles the loop it uses: none, or one of the [`ConductivitySignal`]s.
const NO_CONDUCTION: u8 = 0;
const PRESSURE_SIGNAL: u8 = 1;
const VELOCITY_SIGNAL: u8 = 2;

/// Where the hydro model's density comes from (`sph.density`).
///
/// The continuity equation's volume-weighted divergence is not the time
/// derivative of any kernel sum, so where the density changes within a
/// kernel (a shock, a rarefaction) the density it integrates parts from the
/// particles' own spacing by an amount set by the jump, not by `h`: +2.1 %
/// behind the shock of Toro's test 1 and +0.8 % behind Sod's, at every
/// resolution. The momentum equation then feels `p (rho_geo / rho)^2`, the
/// shocked gas is softer than its equation of state, and the shock runs
/// 0.8 % slow (docs/validation.md, "Toro's test 1"). The kernel sum has
/// exactly the rate `sum_j m_j v_ij . grad W` that the energy equation
/// uses, so with it the pair is the Lagrangian SPH of a fixed `h` and the
/// shock converges. At a free surface it falls short by the missing
/// neighbours, which a condensed material's equation of state turns into
/// tension, so it is offered for the hydro model with ideal gases only and
/// the paper's continuity stays the default.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Density {
    /// Eq. (1) integrated in time (the paper's).
    #[default]
    Continuity,
    /// `rho_i = sum_j m_j W_ij` over every neighbour and the particle
    /// itself, from the positions at each evaluation. Its rate is left
    /// zero, so `time_step.max_rel_change_rho` has nothing to limit and the
    /// Courant condition sets the step.
    Summation,
}

/// The kernel-sum density `rho_i = m_i W(0) + sum_j m_j W_ij` of every
/// particle that moves; frozen (wall) particles keep theirs. Each sum runs
/// in list order, so it has the same bits for every thread count.
pub fn summation_density<const D: usize, F: crate::particles::Fields>(
    ctx: &SphContext<'_, D>,
    s: &mut Particles<D, F>,
    nl: &NeighbourList,
) {
    let w0 = ctx.kernel.w(0.0);
    let (pos, mass, frozen) = (&s.pos, &s.mass, &s.frozen);
    s.rho.par_iter_mut().enumerate().for_each(|(i, rho)| {
        if !frozen[i] {
            *rho = nl.of(i).iter().fold(mass[i] * w0, |acc, &j| {
                let j = j as usize;
                acc + mass[j] * ctx.kernel.w((pos[i] - pos[j]).norm())
            });
        }
    });
}

/// How the hydro model discretises the pressure force
/// (`sph.pressure_gradient`; module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PressureGradient {
    /// `p_i / rho_i^2 + p_j / rho_j^2` (Monaghan 1992): the paper's.
    #[default]
    Standard,
    /// The adjoint of the tensorially corrected gradient (Bonet & Lok 1999).
    Corrected,
}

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

/// What a pair term reads of one particle, packed once per evaluation: the
/// pair loops then touch one contiguous record per neighbour instead of one
/// cache line in each of a dozen arrays, and the quotients `m/rho` and
/// `p/rho^2` are formed once per particle instead of once per pair (the
/// same expressions, so the same bits).
#[derive(Clone, Copy, Debug)]
pub struct Site<const D: usize> {
    pub pos: Vector<D>,
    pub vel: Vector<D>,
    pub mass: f64,
    pub rho: f64,
    /// `m / rho` [m^3].
    pub vol: f64,
    /// `p / rho^2` with the model's pressure.
    pub p_rho2: f64,
    /// Sound speed [m/s].
    pub c: f64,
    /// The material's artificial-viscosity coefficients.
    pub alpha: f64,
    pub beta: f64,
    /// Balsara factor (1 without the switch).
    pub balsara: f64,
}

/// The sites of every particle of `s` with the pressures `p` and sound
/// speeds `cs` the model computed, and Balsara factors when given.
pub fn sites<const D: usize, F: crate::particles::Fields>(
    ctx: &SphContext<'_, D>,
    s: &Particles<D, F>,
    p: &[f64],
    cs: &[f64],
    balsara: Option<&[f64]>,
) -> Vec<Site<D>> {
    (0..s.len())
        .into_par_iter()
        .map(|i| {
            let visc = &ctx.materials[s.material[i] as usize].viscosity;
            let rho = s.rho[i];
            Site {
                pos: s.pos[i],
                vel: s.vel[i],
                mass: s.mass[i],
                rho,
                vol: s.mass[i] / rho,
                p_rho2: p[i] / (rho * rho),
                c: cs[i],
                alpha: visc.alpha,
                beta: visc.beta,
                balsara: balsara.map_or(1.0, |b| b[i]),
            }
        })
        .collect()
}

/// The pair terms of up to [`BATCH`] neighbours `j` of one particle `i`, in
/// structure-of-arrays form: separation `x_i - x_j`, its square and length,
/// the kernel gradient `grad_i W_ij`, the relative velocity `v_i - v_j`,
/// `v_ij . grad_i W_ij`, the Monaghan viscosity `Pi_ij` and `mu_ij`, and the
/// neighbour's `m`, `m/rho` and `p/rho^2`. Shared by the hydro and solid
/// loops.
///
/// Why batches: the gathers from the neighbours stay scalar, but the
/// arithmetic (square roots, divisions, the kernel's branches as selects)
/// then runs over contiguous arrays, where the compiler can vectorise it.
/// On the baseline x86-64 target that alone measured no faster than a
/// pair-by-pair loop (the gathers and divisions bound it;
/// docs/speed-vs-error.md). Each term is computed with the operations of a
/// pair-by-pair loop and the loops sum them in list order, so the sums have
/// the same bits.
pub struct PairBatch<const D: usize> {
    pub len: usize,
    pub dx: [[f64; BATCH]; D],
    pub dv: [[f64; BATCH]; D],
    pub r2: [f64; BATCH],
    pub r: [f64; BATCH],
    pub grad: [[f64; BATCH]; D],
    pub vgrad: [f64; BATCH],
    pub pi: [f64; BATCH],
    pub mu: [f64; BATCH],
    pub mass: [f64; BATCH],
    pub vol: [f64; BATCH],
    pub p_rho2: [f64; BATCH],
    c: [f64; BATCH],
    rho: [f64; BATCH],
    alpha: [f64; BATCH],
    beta: [f64; BATCH],
    balsara: [f64; BATCH],
    w_grad: [f64; BATCH],
    vr: [f64; BATCH],
}

impl<const D: usize> Default for PairBatch<D> {
    fn default() -> Self {
        let z = [0.0; BATCH];
        Self {
            len: 0,
            dx: [z; D],
            dv: [z; D],
            r2: z,
            r: z,
            grad: [z; D],
            vgrad: z,
            pi: z,
            mu: z,
            mass: z,
            vol: z,
            p_rho2: z,
            c: z,
            rho: z,
            alpha: z,
            beta: z,
            balsara: z,
            w_grad: z,
            vr: z,
        }
    }
}

impl<const D: usize> PairBatch<D> {
    /// The terms of `i` (site `si`) with the neighbours `js` (at most
    /// [`BATCH`]).
    #[inline]
    pub fn fill(&mut self, ctx: &SphContext<'_, D>, si: &Site<D>, site: &[Site<D>], js: &[u32]) {
        let n = js.len().min(BATCH);
        self.len = n;
        for (k, &j) in js[..n].iter().enumerate() {
            let sj = &site[j as usize];
            for a in 0..D {
                self.dx[a][k] = si.pos[a] - sj.pos[a];
                self.dv[a][k] = si.vel[a] - sj.vel[a];
            }
            self.mass[k] = sj.mass;
            self.vol[k] = sj.vol;
            self.p_rho2[k] = sj.p_rho2;
            self.c[k] = sj.c;
            self.rho[k] = sj.rho;
            self.alpha[k] = sj.alpha;
            self.beta[k] = sj.beta;
            self.balsara[k] = sj.balsara;
        }
        // |dx|^2 summed as nalgebra's dot: ((x x + y y) + z z).
        for k in 0..n {
            let mut r2 = self.dx[0][k] * self.dx[0][k];
            for a in 1..D {
                r2 += self.dx[a][k] * self.dx[a][k];
            }
            self.r2[k] = r2;
            self.r[k] = r2.sqrt();
        }
        ctx.kernel
            .dw_dr_over_r_batch(&self.r[..n], &mut self.w_grad[..n]);
        for a in 0..D {
            for k in 0..n {
                self.grad[a][k] = self.dx[a][k] * self.w_grad[k];
            }
        }
        // Monaghan (1992) viscosity, as `monaghan_viscosity` with the pair
        // means of sound speed, density and coefficients.
        let hs = ctx.h_smooth_m();
        let eps_h2 = AV_EPS * hs * hs;
        for k in 0..n {
            let (mut vgrad, mut vr) = (
                self.dv[0][k] * self.grad[0][k],
                self.dv[0][k] * self.dx[0][k],
            );
            for a in 1..D {
                vgrad += self.dv[a][k] * self.grad[a][k];
                vr += self.dv[a][k] * self.dx[a][k];
            }
            self.vgrad[k] = vgrad;
            self.vr[k] = vr;
        }
        // Every pair's `mu` and `Pi` first, receding ones too, and only then
        // the mask: written as one loop, the compiler branches around the two
        // divisions, which mispredicts on the half of the pairs that recede
        // and keeps the divisions scalar. Apart, both loops vectorise; the
        // values kept are the same bits.
        for k in 0..n {
            let c_mean = 0.5 * (si.c + self.c[k]);
            let rho_mean = 0.5 * (si.rho + self.rho[k]);
            let alpha = 0.5 * (si.alpha + self.alpha[k]);
            let beta = 0.5 * (si.beta + self.beta[k]);
            let mu = hs * self.vr[k] / (self.r2[k] + eps_h2);
            self.mu[k] = mu;
            self.pi[k] = (-alpha * c_mean * mu + beta * mu * mu) / rho_mean;
        }
        for k in 0..n {
            // `!(vr >= 0)` as the scalar form, so a NaN stays a NaN.
            let approaching = !(self.vr[k] >= 0.0);
            self.mu[k] = if approaching { self.mu[k] } else { 0.0 };
            self.pi[k] = if approaching { self.pi[k] } else { 0.0 };
        }
        if ctx.balsara {
            for k in 0..n {
                self.pi[k] *= 0.5 * (si.balsara + self.balsara[k]);
            }
        }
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

    fn update_density(
        &self,
        ctx: &SphContext<'_, D>,
        s: &mut Particles<D, ()>,
        nl: &NeighbourList,
    ) -> bool {
        let sums = self.density == Density::Summation;
        if sums {
            summation_density(ctx, s, nl);
        }
        sums
    }

    fn rates(
        &self,
        ctx: &SphContext<'_, D>,
        s: &Particles<D, ()>,
        nl: &NeighbourList,
        out: &mut Rates<D, ()>,
    ) {
        eos_pass(ctx, s, &mut out.p, &mut out.cs);
        let balsara = ctx.balsara.then(|| balsara_factors(ctx, s, nl, &out.cs));
        let site = sites(ctx, s, &out.p, &out.cs, balsara.as_deref());
        let conduction = match (self.conductivity_alpha > 0.0, self.conductivity_signal) {
            (false, _) => NO_CONDUCTION,
            (true, ConductivitySignal::Pressure) => PRESSURE_SIGNAL,
            (true, ConductivitySignal::Velocity) => VELOCITY_SIGNAL,
        };
        let alpha_u = self.conductivity_alpha;
        let pc: Vec<Tensor<D>> = match self.pressure_gradient {
            PressureGradient::Standard => Vec::new(),
            // `p_i C_i^T`, formed once per particle, with the gain capped.
            PressureGradient::Corrected => correction_matrices(ctx, s, nl)
                .into_par_iter()
                .zip(out.p.par_iter())
                .map(|(c, &p)| with_gain_at_most(c, MAX_PRESSURE_CORRECTION_GAIN).transpose() * p)
                .collect(),
        };
        let corrected = self.pressure_gradient == PressureGradient::Corrected;
        let args = (ctx, s, nl, &site[..], &pc[..], alpha_u);
        match (corrected, conduction) {
            (false, NO_CONDUCTION) => pair_loop::<D, false, NO_CONDUCTION>(args, out),
            (false, PRESSURE_SIGNAL) => pair_loop::<D, false, PRESSURE_SIGNAL>(args, out),
            (false, _) => pair_loop::<D, false, VELOCITY_SIGNAL>(args, out),
            (true, NO_CONDUCTION) => pair_loop::<D, true, NO_CONDUCTION>(args, out),
            (true, PRESSURE_SIGNAL) => pair_loop::<D, true, PRESSURE_SIGNAL>(args, out),
            (true, _) => pair_loop::<D, true, VELOCITY_SIGNAL>(args, out),
        }
        if self.density == Density::Summation {
            // The density is the kernel sum at each evaluation, not integrated.
            out.drho.fill(0.0);
        }
    }
}

/// What [`pair_loop`] reads: the context, the particles, their lists, their
/// sites, `pc[i] = p_i C_i^T` (empty unless corrected) and `alpha_u`.
type PairArgs<'a, 'c, const D: usize> = (
    &'a SphContext<'c, D>,
    &'a Particles<D, ()>,
    &'a NeighbourList,
    &'a [Site<D>],
    &'a [Tensor<D>],
    f64,
);

/// The hydro model's pair sums, with the standard pressure pair or, for
/// `CORRECTED`, the corrected one from `pc[i] = p_i C_i^T`, and for
/// `CONDUCTION` the artificial conductivity of coefficient `alpha_u` with
/// one of the signal speeds ([`ConductivitySignal`]); each chosen once per
/// scene, so no scene pays for what it does not use.
fn pair_loop<const D: usize, const CORRECTED: bool, const CONDUCTION: u8>(
    (ctx, s, nl, site, pc, alpha_u): PairArgs<'_, '_, D>,
    out: &mut Rates<D, ()>,
) {
    (
        out.acc.par_iter_mut(),
        out.drho.par_iter_mut(),
        out.du.par_iter_mut(),
        out.vsig.par_iter_mut(),
    )
        .into_par_iter()
        .enumerate()
        .for_each_init(PairBatch::<D>::default, |b, (i, (acc, drho, du, vsig))| {
            let si = &site[i];
            let mut a = Vector::<D>::zeros();
            let (mut dr, mut de_p, mut de_av, mut mu_max) = (0.0, 0.0, 0.0, 0.0f64);
            let mut de_c = 0.0;
            let p_i = si.p_rho2 * si.rho * si.rho;
            let mut a_p = Vector::<D>::zeros();
            for js in nl.of(i).chunks(BATCH) {
                b.fill(ctx, si, site, js);
                for k in 0..b.len {
                    let (vgrad, pi_ij, mj) = (b.vgrad[k], b.pi[k], b.mass[k]);
                    dr += b.vol[k] * vgrad;
                    mu_max = mu_max.max(-b.mu[k]);
                    let f = if CORRECTED {
                        mj * pi_ij
                    } else {
                        mj * (si.p_rho2 + b.p_rho2[k] + pi_ij)
                    };
                    for d in 0..D {
                        a[d] -= b.grad[d][k] * f;
                    }
                    if CORRECTED {
                        let grad = Vector::<D>::from_fn(|d, _| b.grad[d][k]);
                        let dv = Vector::<D>::from_fn(|d, _| b.dv[d][k]);
                        a_p += (pc[i] + pc[js[k] as usize]) * grad * b.vol[k];
                        de_p += b.vol[k] * dv.dot(&(pc[i] * grad));
                    } else {
                        de_p += mj * vgrad;
                    }
                    de_av += mj * pi_ij * vgrad;
                    if CONDUCTION != NO_CONDUCTION {
                        // Price (2008); `w_grad r = dW/dr <= 0`, so
                        // heat flows from the hotter particle; each pair's
                        // term is antisymmetric, so energy is conserved.
                        let rho_ij = 0.5 * (si.rho + b.rho[k]);
                        let v_sig = if CONDUCTION == PRESSURE_SIGNAL {
                            let p_j = b.p_rho2[k] * b.rho[k] * b.rho[k];
                            ((p_i - p_j).abs() / rho_ij).sqrt()
                        } else if b.r[k] > 0.0 {
                            b.vr[k].abs() / b.r[k]
                        } else {
                            // Coincident particles: no direction, and
                            // `dW/dr` is zero there anyway.
                            0.0
                        };
                        let du_ij = s.u[i] - s.u[js[k] as usize];
                        de_c += mj * v_sig * du_ij / rho_ij * (b.w_grad[k] * b.r[k]);
                    }
                }
            }
            if s.frozen[i] {
                *acc = Vector::<D>::zeros();
                *drho = 0.0;
                *du = 0.0;
            } else if CORRECTED {
                *acc = a - a_p / si.rho;
                *drho = si.rho * dr;
                *du = de_p / si.rho + 0.5 * de_av;
            } else {
                *acc = a;
                *drho = si.rho * dr;
                *du = si.p_rho2 * de_p + 0.5 * de_av;
            }
            if CONDUCTION != NO_CONDUCTION && !s.frozen[i] {
                *du += alpha_u * de_c;
            }
            // Monaghan (1992) signal speed for the Courant condition.
            *vsig = si.c + 1.2 * (si.alpha * si.c + si.beta * mu_max);
        });
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::{Kernel, KernelEval};

    /// Bits of `x`, every NaN taken as one value.
    fn bits(x: f64) -> u64 {
        if x.is_nan() { u64::MAX } else { x.to_bits() }
    }

    /// The batch's `mu` and `Pi` are those of the scalar
    /// `monaghan_viscosity` to the bit, for approaching and receding pairs,
    /// a pair at rest, one at `vr = 0` and one with a NaN velocity, with and
    /// without the Balsara factor.
    #[test]
    fn batch_viscosity_has_the_scalar_form_s_bits() {
        let h_m = 70e3;
        let site = |k: usize, vel: Vector<3>| {
            let t = k as f64;
            Site::<3> {
                pos: Vector::<3>::new(
                    20e3 * (0.7 * t).sin(),
                    25e3 * (1.3 * t).cos(),
                    15e3 * (0.4 * t + 1.0).sin(),
                ),
                vel,
                mass: 1e17 * (1.0 + 0.1 * t),
                rho: 2700.0 + 13.0 * t,
                vol: 1.0,
                p_rho2: 0.0,
                c: 3000.0 + 40.0 * t,
                alpha: 1.0 + 0.01 * t,
                beta: 2.0 - 0.01 * t,
                balsara: 0.3 + 0.01 * t,
            }
        };
        let mut sites = vec![site(0, Vector::<3>::new(10.0, -20.0, 5.0))];
        for k in 1..BATCH + 7 {
            let t = k as f64;
            let vel = match k {
                1 => sites[0].vel,
                2 => Vector::<3>::new(f64::NAN, 0.0, 0.0),
                _ => Vector::<3>::new(300.0 * (2.1 * t).sin(), 200.0 * (0.9 * t).cos(), 50.0),
            };
            sites.push(site(k, vel));
        }
        // `vr = 0` exactly: the relative velocity along z, the separation in
        // the x-y plane.
        let last = sites.len();
        let mut perpendicular = site(last, sites[0].vel + Vector::<3>::new(0.0, 0.0, 80.0));
        perpendicular.pos = sites[0].pos + Vector::<3>::new(9e3, -4e3, 0.0);
        sites.push(perpendicular);
        let js: Vec<u32> = (1..sites.len() as u32).collect();
        for balsara in [false, true] {
            let ctx = SphContext::<3> {
                kernel: KernelEval::new(Kernel::CubicSpline, h_m),
                h_m,
                materials: &[],
                balsara,
            };
            let (mut receding, mut approaching) = (0, 0);
            let mut b = PairBatch::<3>::default();
            let si = &sites[0];
            for chunk in js.chunks(BATCH) {
                b.fill(&ctx, si, &sites, chunk);
                for (k, &j) in chunk.iter().enumerate() {
                    let sj = &sites[j as usize];
                    let (dx, dv) = (si.pos - sj.pos, si.vel - sj.vel);
                    let vr = dv.dot(&dx);
                    let (mut pi, mu) = monaghan_viscosity(
                        vr,
                        dx.norm_squared(),
                        ctx.h_smooth_m(),
                        0.5 * (si.c + sj.c),
                        0.5 * (si.rho + sj.rho),
                        0.5 * (si.alpha + sj.alpha),
                        0.5 * (si.beta + sj.beta),
                    );
                    if balsara {
                        pi *= 0.5 * (si.balsara + sj.balsara);
                    }
                    assert_eq!(bits(b.mu[k]), bits(mu), "mu of pair {j}");
                    assert_eq!(bits(b.pi[k]), bits(pi), "Pi of pair {j}");
                    if vr >= 0.0 {
                        receding += 1;
                    } else if vr < 0.0 {
                        approaching += 1;
                    }
                }
            }
            assert!(
                receding >= 5 && approaching >= 5,
                "{receding} / {approaching}"
            );
        }
    }
}

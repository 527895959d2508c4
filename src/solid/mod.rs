//! The solid model of Maindl et al. (2015), Sect. 2.1: continuum mechanics
//! with the full stress tensor `sigma = -p I + S` (eq. 2), Hooke's law with
//! the Jaumann rate for the deviatoric stress `S` (eqs. 3-5), von Mises
//! plasticity (eq. 9) and Grady & Kipp brittle failure with Weibull flaws
//! (eq. 10) as implemented by Benz & Asphaug (1994, 1995).
//!
//! SPH forms (`g_ij = grad_i W(|x_i - x_j|, h)`, `V_j = m_j / rho_j`,
//! `v_ij = v_i - v_j`, `C_i` the correction matrix below):
//! - continuity (eq. 1) as in the hydro model (volume-weighted divergence),
//!   so the two models differ by strength only;
//! - velocity gradient with the tensorial correction of Schäfer et al.
//!   (2007), after Bonet & Lok (1999): `grad v_i = (sum_j V_j (v_j - v_i)
//!   (x) g_ij) C_i` with `C_i = (sum_j V_j (x_j - x_i) (x) g_ij)^-1`, exact
//!   for linear velocity fields (a rigid rotation makes no strain); the
//!   uncorrected gradient where `C_i` is ill-conditioned
//!   ([`crate::correction::correction_matrix`]). Strain rate (eq. 4) and rotation rate
//!   (eq. 5) follow from it;
//! - momentum (eq. 2): pressure and artificial viscosity as in the hydro
//!   model, plus the deviatoric stress in the form that is the adjoint of
//!   the corrected gradient (Bonet & Lok 1999),
//!   `dv_i/dt += 1/rho_i sum_j V_j (S_i C_i^T + S_j C_j^T) g_ij`, plus the
//!   artificial stress `sum_j m_j (f^n_i R_i + f^n_j R_j) g_ij`. Every pair
//!   term is antisymmetric (linear momentum to round-off), and the
//!   deviatoric torques cancel exactly because `sum_j V_j (x_j - x_i) (x)
//!   C_i^T g_ij = I`: angular momentum is conserved to round-off where no
//!   artificial stress acts (tests/suite/solid.rs, a rotating disc);
//! - energy (eq. 6): `du_i/dt = p_i / rho_i^2 sum_j m_j v_ij . g_ij +
//!   S_i : eps_dot_i / rho_i` with the corrected strain rate, plus the work
//!   of the viscosity and of the artificial stress: each term is the work of
//!   the matching momentum term, so the total energy is conserved to
//!   time-integration error.
//!
//! Brittle failure, choices the papers leave open (docs/validation.md):
//! - local tensile strain `eps = sigma_1 / ((1 - D) E)` with `sigma_1` the
//!   largest principal value of the damaged stress and `E = 9 K mu /
//!   (3 K + mu)` Young's modulus from the bulk modulus `K` (Tillotson `A`,
//!   Table 1) and the shear modulus (Benz & Asphaug 1995, eq. 8);
//! - flaws activate in tension only, and stay active;
//! - crack growth `d(D^1/3)/dt = n c_g / R_s` with `c_g = 0.4
//!   sqrt((K + 4/3 mu) / rho0)` and `R_s` the kernel support radius `h`
//!   (as miluphcuda and OpenSPH take the particle size), `D^1/3` capped at
//!   `(n_act / n_flaws)^1/3`; `n` is every flaw activated so far
//!   ([`CrackGrowth::OnceActivated`]) or only those the present strain
//!   activates ([`CrackGrowth::InTension`], miluphcuda's choice);
//! - damage scales `S` and negative pressure by `(1 - D)` where they enter
//!   the forces; the evolved `S` itself is not scaled (Benz & Asphaug 1994),
//!   so a fully damaged particle (`D = 1`) is a fluid without tension.
//!
//! A scene that does not ask for the solid model never builds any of this:
//! the hydro model's fields are `()` (see [`crate::model`]).

pub mod flaws;
pub mod tensor;

use crate::correction::correction_matrices;
use crate::hydro::{PairBatch, balsara_factors, sites};
use crate::kernel::BATCH;
use crate::material::{ArtificialStress, Material};
use crate::math::{Tensor, Vector};
use crate::model::{Model, SphContext};
use crate::neighbour::NeighbourList;
use crate::particles::{Fields, Particles, Rates};
use flaws::{Flaws, Part};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use tensor::{
    artificial_stress, deviator_components, hooke_jaumann_rate, max_principal, max_principal_bound,
    von_mises_factor,
};

/// What a solid run includes (`[solid]` in a scenario; all on by default,
/// as in the paper). Each switch removes work, not just its effect.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolidOptions {
    /// Tensorial correction of the strain and rotation rates (Sect. 3).
    pub tensorial_correction: bool,
    /// Von Mises yielding, eq. (9).
    pub plasticity: bool,
    /// Grady-Kipp brittle failure: no flaw or damage arrays when off.
    pub damage: bool,
    /// Which flaws drive crack growth (the papers leave it open).
    pub crack_growth: CrackGrowth,
}

/// Which activated flaws grow cracks in `d(D^1/3)/dt = n c_g / R_s`.
///
/// Benz & Asphaug (1994) grow damage from the activated flaws; whether a
/// flaw activated once keeps its crack growing after the tension is gone
/// they do not say. The cap `(n_act / n_flaws)^1/3` counts every flaw
/// activated so far either way.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CrackGrowth {
    /// Every flaw activated so far, in tension or not.
    #[default]
    OnceActivated,
    /// Only the flaws the present tensile strain activates: no growth under
    /// compression (as miluphcuda, the code of the paper's group, does).
    InTension,
}

impl Default for SolidOptions {
    fn default() -> Self {
        Self {
            tensorial_correction: true,
            plasticity: true,
            damage: true,
            crack_growth: CrackGrowth::default(),
        }
    }
}

/// Crack growth speed as a fraction of the longitudinal sound speed
/// (Benz & Asphaug 1994, after Grady & Kipp 1980).
pub const CRACK_SPEED_FRACTION: f64 = 0.4;

/// Young's modulus from bulk and shear modulus \[Pa\].
#[inline]
pub fn young_modulus_pa(bulk_pa: f64, shear_pa: f64) -> f64 {
    9.0 * bulk_pa * shear_pa / (3.0 * bulk_pa + shear_pa)
}

/// Longitudinal (P-wave) sound speed `sqrt((K + 4/3 mu) / rho)` [m/s].
#[inline]
pub fn longitudinal_speed_mps(bulk_pa: f64, shear_pa: f64, rho: f64) -> f64 {
    ((bulk_pa + 4.0 / 3.0 * shear_pa) / rho).sqrt()
}

/// Per-material constants of one evaluation.
#[derive(Clone, Copy, Debug)]
struct MatConst {
    shear_pa: f64,
    yield_pa: f64,
    young_pa: f64,
    crack_speed_mps: f64,
    artificial: Option<ArtificialStress>,
}

impl MatConst {
    fn of(m: &Material) -> Self {
        // Loading refuses a solid scene whose materials lack strength or a
        // bulk modulus; were one to slip through it would act as a fluid.
        let (shear_pa, yield_pa, artificial) = m.strength.map_or((0.0, f64::INFINITY, None), |s| {
            (s.shear_modulus_pa, s.yield_stress_pa, s.artificial_stress)
        });
        let bulk = m.eos.bulk_modulus_pa().unwrap_or(0.0);
        let rho0 = m.eos.reference_density().unwrap_or(f64::NAN);
        Self {
            shear_pa,
            yield_pa,
            young_pa: young_modulus_pa(bulk, shear_pa),
            crack_speed_mps: CRACK_SPEED_FRACTION * longitudinal_speed_mps(bulk, shear_pa, rho0),
            artificial,
        }
    }
}

/// The solid model with its options.
#[derive(Clone, Debug)]
pub struct Solid {
    pub options: SolidOptions,
    /// Mean particle spacing `dp` of the artificial stress's `W(r) / W(dp)` \[m\].
    pub spacing_m: f64,
    /// Seed of the flaw distribution.
    pub seed: u64,
}

/// The solid model's evolved fields.
#[derive(Clone, Debug)]
pub struct SolidFields<const D: usize> {
    /// Deviatoric stress `S` \[Pa\] as evolved (before yield and damage).
    pub stress: Vec<Tensor<D>>,
    /// `D^(1/3)`, the quantity whose growth the crack model gives; empty
    /// when damage is off.
    pub damage_root: Vec<f64>,
    /// Flaws activated so far, per particle; empty when damage is off.
    pub active_flaws: Vec<u32>,
    /// Activation thresholds (constant over a run, shared by all copies).
    pub flaws: Arc<Flaws>,
}

impl<const D: usize> SolidFields<D> {
    /// Damage `D` of particle `i` (0 when damage is off).
    #[inline]
    pub fn damage(&self, i: usize) -> f64 {
        self.damage_root
            .get(i)
            .map_or(0.0, |r| (r * r * r).min(1.0))
    }

    /// Largest `D^(1/3)` particle `i` may have.
    #[inline]
    fn damage_root_cap(&self, i: usize) -> f64 {
        damage_root_cap(&self.flaws, self.active_flaws[i], i)
    }
}

/// Largest `D^(1/3)` particle `i` with `active` of its flaws active may
/// have: `(n_act / n_flaws)^(1/3)`. With every flaw active (most particles
/// once a collision has broken them) it is 1 without the cube root, a
/// library call taken twice per particle and step, whose value there is
/// exactly 1 (`tests::the_cap_with_every_flaw_active_is_the_cube_root_s_value`).
#[inline]
fn damage_root_cap(flaws: &Flaws, active: u32, i: usize) -> f64 {
    let total = flaws.count(i);
    if total == 0 {
        0.0
    } else if active == total {
        1.0
    } else {
        (f64::from(active) / f64::from(total)).cbrt()
    }
}

/// Time derivatives of the solid fields.
#[derive(Clone, Debug)]
pub struct SolidRates<const D: usize> {
    pub dstress: Vec<Tensor<D>>,
    pub ddamage_root: Vec<f64>,
    /// Flaws active at the evaluation (taken over by the update: activation
    /// is a threshold, not a rate).
    pub active_flaws: Vec<u32>,
}

impl<const D: usize> Fields for SolidFields<D> {
    type Rates = SolidRates<D>;

    fn copy_from(&mut self, src: &Self) {
        // Exhaustive, so a new field cannot be left out of the copy.
        let Self {
            stress,
            damage_root,
            active_flaws,
            flaws,
        } = self;
        stress.clone_from(&src.stress);
        damage_root.clone_from(&src.damage_root);
        active_flaws.clone_from(&src.active_flaws);
        flaws.clone_from(&src.flaws);
    }

    fn zero_rates(&self, n: usize) -> SolidRates<D> {
        let nd = if self.damage_root.is_empty() { 0 } else { n };
        SolidRates {
            dstress: vec![Tensor::<D>::zeros(); n],
            ddamage_root: vec![0.0; nd],
            active_flaws: vec![0; nd],
        }
    }

    fn set_advanced(&mut self, base: &Self, r: &SolidRates<D>, dt: f64) {
        for i in 0..self.stress.len() {
            self.stress[i] = base.stress[i] + r.dstress[i] * dt;
        }
        for i in 0..self.damage_root.len() {
            self.damage_root[i] = base.damage_root[i] + r.ddamage_root[i] * dt;
            self.active_flaws[i] = base.active_flaws[i].max(r.active_flaws[i]);
        }
    }

    fn kick(&mut self, r: &SolidRates<D>, dt: f64) {
        for i in 0..self.stress.len() {
            self.stress[i] += r.dstress[i] * dt;
        }
        for i in 0..self.damage_root.len() {
            self.damage_root[i] += r.ddamage_root[i] * dt;
            self.active_flaws[i] = self.active_flaws[i].max(r.active_flaws[i]);
        }
    }

    fn set_mean(&mut self, a: &Self, b: &Self) {
        for i in 0..self.stress.len() {
            self.stress[i] = (a.stress[i] + b.stress[i]) * 0.5;
        }
        for i in 0..self.damage_root.len() {
            self.damage_root[i] = 0.5 * (a.damage_root[i] + b.damage_root[i]);
            self.active_flaws[i] = a.active_flaws[i].max(b.active_flaws[i]);
        }
    }

    /// The RK2 error control watches positions, velocities, density and
    /// energy; the stress follows the strain those imply and the damage is
    /// bounded by its cap, so neither adds a criterion.
    fn max_error(&self, _: &Self, _: f64) -> f64 {
        0.0
    }

    fn first_non_finite(&self) -> Option<(usize, &'static str)> {
        if let Some(i) = self
            .stress
            .iter()
            .position(|s| !s.iter().all(|x| x.is_finite()))
        {
            return Some((i, "deviatoric stress"));
        }
        self.damage_root
            .iter()
            .position(|d| !d.is_finite())
            .map(|i| (i, "damage"))
    }

    fn write_f64s(&self, out: &mut Vec<f64>) {
        for s in &self.stress {
            out.extend(s.iter());
        }
        out.extend(&self.damage_root);
        out.extend(self.active_flaws.iter().map(|&a| f64::from(a)));
    }

    fn read_f64s(&mut self, src: &mut std::slice::Iter<'_, f64>) -> Option<()> {
        for s in &mut self.stress {
            for x in s.iter_mut() {
                *x = *src.next()?;
            }
        }
        for d in &mut self.damage_root {
            *d = *src.next()?;
        }
        for a in &mut self.active_flaws {
            *a = *src.next()? as u32;
        }
        Some(())
    }

    fn write_rate_f64s(r: &SolidRates<D>, out: &mut Vec<f64>) {
        for s in &r.dstress {
            out.extend(s.iter());
        }
        out.extend(&r.ddamage_root);
        out.extend(r.active_flaws.iter().map(|&a| f64::from(a)));
    }

    fn read_rate_f64s(r: &mut SolidRates<D>, src: &mut std::slice::Iter<'_, f64>) -> Option<()> {
        for s in &mut r.dstress {
            for x in s.iter_mut() {
                *x = *src.next()?;
            }
        }
        for d in &mut r.ddamage_root {
            *d = *src.next()?;
        }
        for a in &mut r.active_flaws {
            *a = *src.next()? as u32;
        }
        Some(())
    }

    fn output_columns(&self) -> Vec<(&'static str, Vec<f64>)> {
        let n = self.stress.len();
        let mut cols: Vec<(&'static str, Vec<f64>)> =
            ["damage", "sxx", "syy", "szz", "sxy", "sxz", "syz"]
                .into_iter()
                .map(|name| (name, Vec::with_capacity(n)))
                .collect();
        for i in 0..n {
            cols[0].1.push(self.damage(i));
            for (c, v) in deviator_components(&self.stress[i]).into_iter().enumerate() {
                cols[c + 1].1.push(v);
            }
        }
        cols
    }

    fn mean_damage(&self) -> Option<f64> {
        if self.damage_root.is_empty() {
            return None;
        }
        let n = self.damage_root.len();
        Some(crate::math::deterministic_sum((0..n).map(|i| self.damage(i))) / n as f64)
    }
}

/// What the first passes give each particle.
#[derive(Clone, Copy)]
struct Local<const D: usize> {
    /// Effective deviatoric stress `(1 - D) f_Y S` [Pa].
    s_eff: Tensor<D>,
    /// `s_eff C^T`, the deviatoric stress with the particle's correction.
    s_corr: Tensor<D>,
    /// Correction matrix `C` (identity where off or ill-conditioned).
    corr: Tensor<D>,
    /// Artificial stress `R` [Pa m^6 kg^-2] (zero where off).
    art: Tensor<D>,
    /// Pressure, negative values scaled by `(1 - D)` [Pa].
    p_pa: f64,
    c_mps: f64,
}

impl<const D: usize> Local<D> {
    /// The stress `sigma = -p I + s_eff` [Pa], whose largest principal
    /// value decides which flaws activate.
    fn sigma(&self) -> Tensor<D> {
        let mut sigma = self.s_eff;
        for a in 0..D {
            sigma[(a, a)] -= self.p_pa;
        }
        sigma
    }
}

/// What the pair loop gives each particle.
struct PairSums<const D: usize> {
    acc: Vector<D>,
    drho: f64,
    du: f64,
    vsig: f64,
    dstress: Tensor<D>,
    ddamage_root: f64,
    active: u32,
}

impl Solid {
    /// The correction matrices `C_i` (one neighbour pass), identity where
    /// the correction is off or `M_i` is ill-conditioned.
    fn corrections<const D: usize>(
        &self,
        ctx: &SphContext<'_, D>,
        s: &Particles<D, SolidFields<D>>,
        nl: &NeighbourList,
    ) -> Vec<Tensor<D>> {
        if !self.options.tensorial_correction {
            return vec![Tensor::<D>::identity(); s.len()];
        }
        correction_matrices(ctx, s, nl)
    }

    /// Per-particle pass: EOS with tension, yield (eq. 9), damage,
    /// artificial stress.
    fn locals<const D: usize>(
        &self,
        ctx: &SphContext<'_, D>,
        mats: &[MatConst],
        s: &Particles<D, SolidFields<D>>,
        corr: Vec<Tensor<D>>,
    ) -> Vec<Local<D>> {
        let f = &s.fields;
        corr.into_par_iter()
            .enumerate()
            .map(|(i, corr)| {
                let m = s.material[i] as usize;
                let mc = &mats[m];
                let st = ctx.materials[m].eos.evaluate(s.rho[i], s.u[i]);
                let d = f.damage(i);
                let p_eff = if st.pressure_pa < 0.0 {
                    (1.0 - d) * st.pressure_pa
                } else {
                    st.pressure_pa
                };
                let fy = if self.options.plasticity {
                    von_mises_factor(&f.stress[i], mc.yield_pa)
                } else {
                    1.0
                };
                let s_eff = f.stress[i] * ((1.0 - d) * fy);
                let mut sigma = s_eff;
                for a in 0..D {
                    sigma[(a, a)] -= p_eff;
                }
                let art = mc.artificial.map_or(Tensor::<D>::zeros(), |a| {
                    artificial_stress(&sigma, s.rho[i], a.epsilon)
                });
                Local {
                    s_eff,
                    s_corr: s_eff * corr.transpose(),
                    corr,
                    art,
                    p_pa: p_eff,
                    c_mps: st.sound_speed_mps,
                }
            })
            .collect()
    }
}

impl<const D: usize> Model<D> for Solid {
    type Fields = SolidFields<D>;

    fn name(&self) -> &'static str {
        "solid"
    }

    /// Zero stress; with damage, flaws seeded per part (one material of one
    /// body, kinematic particles excluded) from the part's volume.
    fn init_fields(&self, s: &Particles<D>, materials: &[Material]) -> SolidFields<D> {
        let n = s.len();
        let stress = vec![Tensor::<D>::zeros(); n];
        if !self.options.damage {
            return SolidFields {
                stress,
                damage_root: Vec::new(),
                active_flaws: Vec::new(),
                flaws: Arc::new(Flaws::default()),
            };
        }
        let mut keys: Vec<(u16, u16)> = Vec::new();
        let mut parts: Vec<Part> = Vec::new();
        let mut part_of = vec![None; n];
        for i in 0..n {
            let Some(st) = materials[s.material[i] as usize].strength else {
                continue;
            };
            if s.frozen[i] {
                continue;
            }
            let key = (s.body[i], s.material[i]);
            let k = keys.iter().position(|x| *x == key).unwrap_or_else(|| {
                keys.push(key);
                parts.push(Part {
                    weibull_k_m3: st.weibull_k_m3,
                    weibull_m: st.weibull_m,
                    volume_m3: 0.0,
                });
                keys.len() - 1
            });
            parts[k].volume_m3 += s.mass[i] / s.rho[i];
            part_of[i] = Some(k);
        }
        SolidFields {
            stress,
            damage_root: vec![0.0; n],
            active_flaws: vec![0; n],
            flaws: Arc::new(flaws::seed_flaws(&part_of, &parts, self.seed)),
        }
    }

    fn rates(
        &self,
        ctx: &SphContext<'_, D>,
        s: &Particles<D, SolidFields<D>>,
        nl: &NeighbourList,
        out: &mut Rates<D, SolidRates<D>>,
    ) {
        let mats: Vec<MatConst> = ctx.materials.iter().map(MatConst::of).collect();
        let corr = self.corrections(ctx, s, nl);
        let local = self.locals(ctx, &mats, s, corr);
        for (i, l) in local.iter().enumerate() {
            out.p[i] = l.p_pa;
            out.cs[i] = l.c_mps;
        }
        let balsara = ctx.balsara.then(|| balsara_factors(ctx, s, nl, &out.cs));
        let site = sites(ctx, s, &out.p, &out.cs, balsara.as_deref());
        let any_art = mats.iter().any(|m| m.artificial.is_some());
        let w_dp = ctx.kernel.w(self.spacing_m);
        let f = &s.fields;
        let damage_on = !f.damage_root.is_empty();
        let in_tension = self.options.crack_growth == CrackGrowth::InTension;
        let sums: Vec<PairSums<D>> = (0..s.len())
            .into_par_iter()
            .map_init(PairBatch::<D>::default, |b, i| {
                let si = &site[i];
                let rhoi = si.rho;
                let li = &local[i];
                let mi = s.material[i] as usize;
                let n_i = mats[mi].artificial.map_or(0.0, |a| a.exponent);
                let p_rho2_i = si.p_rho2;
                let mut acc = Vector::<D>::zeros();
                let mut grad_v = Tensor::<D>::zeros();
                let (mut dr, mut de_p, mut de_av, mut de_art, mut mu_max) =
                    (0.0, 0.0, 0.0, 0.0, 0.0f64);
                for js in nl.of(i).chunks(BATCH) {
                    b.fill(ctx, si, &site, js);
                    for (k, &j) in js.iter().enumerate() {
                        let lj = &local[j as usize];
                        let grad = Vector::<D>::from_fn(|d, _| b.grad[d][k]);
                        let dv = Vector::<D>::from_fn(|d, _| b.dv[d][k]);
                        let (vgrad, pi_ij, mj, vol_j) = (b.vgrad[k], b.pi[k], b.mass[k], b.vol[k]);
                        dr += vol_j * vgrad;
                        grad_v -= (dv * vol_j) * grad.transpose();
                        mu_max = mu_max.max(-b.mu[k]);
                        // Pressure and viscosity: the hydro model's pair.
                        let iso = p_rho2_i + b.p_rho2[k] + pi_ij;
                        acc -= grad * (mj * iso);
                        // Deviatoric stress with the corrected gradients.
                        acc += ((li.s_corr + lj.s_corr) * grad) * (vol_j / rhoi);
                        if any_art {
                            let ratio = ctx.kernel.w(b.r[k]) / w_dp;
                            let n_j = mats[s.material[j as usize] as usize]
                                .artificial
                                .map_or(0.0, |a| a.exponent);
                            let art = li.art * ratio.powf(n_i) + lj.art * ratio.powf(n_j);
                            let ag = art * grad;
                            de_art += mj * dv.dot(&ag);
                            acc += ag * mj;
                        }
                        de_p += mj * vgrad;
                        de_av += mj * pi_ij * vgrad;
                    }
                }
                let mc = &mats[mi];
                let grad_v = grad_v * li.corr;
                let c_l = (li.c_mps * li.c_mps + 4.0 / 3.0 * mc.shear_pa / rhoi).sqrt();
                let vsig = c_l + 1.2 * (si.alpha * li.c_mps + si.beta * mu_max);
                let (mut ddamage_root, mut active) = (0.0, 0);
                if damage_on {
                    active = f.active_flaws[i];
                    let count = f.flaws.count(i);
                    // Flaws the present strain activates. With every flaw
                    // active, no strain can activate more, and only growth
                    // in tension, and only below full damage, needs it.
                    let mut now = 0;
                    let grows_in_tension = in_tension && f.damage_root[i] < 1.0;
                    if count > 0 && (active < count || grows_in_tension) {
                        let d = f.damage(i);
                        // The largest principal stress is a 3D eigenvalue
                        // problem, a tenth of a solid step if taken for
                        // every particle. A cheap bound decides most: where
                        // it is not positive, or its strain is below the
                        // flaw whose activation would change the outcome
                        // (the next one; in tension, where the count itself
                        // sets the growth, the first), the exact value
                        // would activate nothing that matters either.
                        let sigma = li.sigma();
                        let k = if in_tension { 0 } else { active as usize };
                        let bound = max_principal_bound(&sigma);
                        let decided = bound <= 0.0
                            || (d < 1.0 && bound / ((1.0 - d) * mc.young_pa) < f.flaws.of(i)[k]);
                        let sigma_1 = if decided { 0.0 } else { max_principal(&sigma) };
                        if sigma_1 > 0.0 {
                            let strain = if d < 1.0 {
                                sigma_1 / ((1.0 - d) * mc.young_pa)
                            } else {
                                f64::INFINITY
                            };
                            now = f.flaws.activated(i, strain);
                            active = active.max(now);
                        }
                    }
                    if count > 0 {
                        let cap = damage_root_cap(&f.flaws, active, i);
                        let growing = if in_tension { now } else { active };
                        if growing > 0 && f.damage_root[i] < cap {
                            ddamage_root = f64::from(growing) * mc.crack_speed_mps / ctx.h_m;
                        }
                    }
                }
                if s.frozen[i] {
                    return PairSums {
                        acc: Vector::<D>::zeros(),
                        drho: 0.0,
                        du: 0.0,
                        vsig,
                        dstress: Tensor::<D>::zeros(),
                        ddamage_root: 0.0,
                        active,
                    };
                }
                // Eq. (6): the pressure part as in the hydro model, the
                // deviatoric part S:eps_dot with the corrected strain rate.
                let du =
                    p_rho2_i * de_p + li.s_eff.dot(&grad_v) / rhoi + 0.5 * de_av - 0.5 * de_art;
                PairSums {
                    acc,
                    drho: rhoi * dr,
                    du,
                    vsig,
                    dstress: hooke_jaumann_rate(&f.stress[i], &grad_v, mc.shear_pa),
                    ddamage_root,
                    active,
                }
            })
            .collect();
        for (i, p) in sums.into_iter().enumerate() {
            out.acc[i] = p.acc;
            out.drho[i] = p.drho;
            out.du[i] = p.du;
            out.vsig[i] = p.vsig;
            out.fields.dstress[i] = p.dstress;
            if damage_on {
                out.fields.ddamage_root[i] = p.ddamage_root;
                out.fields.active_flaws[i] = p.active;
            }
        }
    }

    /// Eq. (9) on the evolved stress, and damage within `[0, cap]`.
    fn project(&self, materials: &[Material], s: &mut Particles<D, SolidFields<D>>) {
        let mats: Vec<MatConst> = materials.iter().map(MatConst::of).collect();
        if self.options.plasticity {
            let material = &s.material;
            s.fields
                .stress
                .par_iter_mut()
                .enumerate()
                .for_each(|(i, st)| {
                    let f = von_mises_factor(st, mats[material[i] as usize].yield_pa);
                    if f < 1.0 {
                        *st *= f;
                    }
                });
        }
        if !s.fields.damage_root.is_empty() {
            for i in 0..s.len() {
                let cap = s.fields.damage_root_cap(i);
                s.fields.damage_root[i] = s.fields.damage_root[i].clamp(0.0, cap);
            }
        }
    }

    /// The EOS with tension, negative pressure scaled by `(1 - D)`.
    fn output_pressure(
        &self,
        materials: &[Material],
        s: &Particles<D, SolidFields<D>>,
    ) -> Vec<f64> {
        (0..s.len())
            .into_par_iter()
            .map(|i| {
                let p = materials[s.material[i] as usize]
                    .eos
                    .evaluate(s.rho[i], s.u[i])
                    .pressure_pa;
                if p < 0.0 {
                    (1.0 - s.fields.damage(i)) * p
                } else {
                    p
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shortcut of [`damage_root_cap`] keeps the bits of the cube root
    /// it skips: every flaw count up to 3000 per particle (a part of N
    /// particles holds about ln N per particle, 9 at the paper's 20k), with
    /// none, one, half, all but one and all of them active.
    #[test]
    fn the_cap_with_every_flaw_active_is_the_cube_root_s_value() {
        let totals: Vec<u32> = (1..=3000).collect();
        let mut offsets = vec![0u32];
        for t in &totals {
            offsets.push(offsets.last().unwrap() + t);
        }
        let flaws = Flaws {
            eps: vec![1e-4; *offsets.last().unwrap() as usize],
            offsets,
        };
        for (i, &total) in totals.iter().enumerate() {
            for active in [0, 1, total / 2, total - 1, total] {
                let cube_root = (f64::from(active) / f64::from(total)).cbrt();
                assert_eq!(
                    damage_root_cap(&flaws, active, i).to_bits(),
                    cube_root.to_bits(),
                    "{active} of {total}"
                );
            }
        }
        assert_eq!(
            damage_root_cap(
                &Flaws {
                    offsets: vec![0, 0],
                    eps: vec![]
                },
                0,
                0
            ),
            0.0
        );
    }
}

//! Adaptive time stepping and the two integrators shatter offers.
//!
//! - [`Integrator::Leapfrog`]: kick-drift-kick leapfrog (second order) with a
//!   predicted velocity, density and energy for the force evaluation (the
//!   velocity-dependent viscosity needs them); one derivative evaluation per
//!   step, the step from the Courant, acceleration and relative-change
//!   criteria evaluated after each step.
//! - [`Integrator::Rk2`]: Heun's method with the embedded Euler solution as
//!   error estimate (the scheme of the paper's successor code, miluphcuda's
//!   `rk2_adaptive`); two evaluations per step, steps rejected and retried
//!   when the scaled error exceeds one, and never longer than the Courant step.
//!
//! The comparison of the two on the shock tube (error against cost) is in
//! `docs/validation.md`; the leapfrog is the default.

use crate::particles::{Fields, Particles, Rates};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    Leapfrog,
    Rk2,
}

/// Time-step criteria. Lengths use Monaghan's smoothing length `h/2`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TimeStepParams {
    /// Courant factor: `dt <= cfl * (h/2) / v_sig`.
    pub cfl: f64,
    /// Acceleration criterion: `dt <= acc_factor * sqrt((h/2) / |a|)`.
    pub acc_factor: f64,
    /// `dt <= max_rel_change_rho * rho / |drho/dt|`.
    pub max_rel_change_rho: f64,
    /// `dt <= max_rel_change_u * (|u| + u_floor_jkg) / |du/dt|`; 0 disables.
    pub max_rel_change_u: f64,
    /// Energy scale below which relative energy changes are not limited [J/kg].
    pub u_floor_jkg: f64,
    /// Relative tolerance of the RK2 error control.
    pub rk_rtol: f64,
    /// No step is longer [s].
    pub dt_max_s: f64,
    /// A step shorter than this stops the run with an error naming the
    /// particle and limiter [s].
    pub dt_min_s: f64,
}

impl Default for TimeStepParams {
    fn default() -> Self {
        Self {
            cfl: 0.3,
            acc_factor: 0.3,
            max_rel_change_rho: 0.1,
            max_rel_change_u: 0.0,
            u_floor_jkg: 0.0,
            rk_rtol: 1e-3,
            dt_max_s: f64::INFINITY,
            dt_min_s: 0.0,
        }
    }
}

/// Which criterion set the step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Limiter {
    Courant,
    Acceleration,
    Density,
    Energy,
    MaxStep,
    ErrorControl,
    OutputTime,
    /// The end of a gravity interval (sub-stepped gravity).
    GravityInterval,
}

impl Limiter {
    const ALL: [Limiter; 8] = [
        Limiter::Courant,
        Limiter::Acceleration,
        Limiter::Density,
        Limiter::Energy,
        Limiter::MaxStep,
        Limiter::ErrorControl,
        Limiter::OutputTime,
        Limiter::GravityInterval,
    ];

    /// A stable code for checkpoints.
    pub fn code(self) -> u8 {
        Self::ALL.iter().position(|l| *l == self).expect("listed") as u8
    }

    pub fn from_code(c: u8) -> Option<Self> {
        Self::ALL.get(c as usize).copied()
    }

    pub fn as_str(self) -> &'static str {
        match self {
            Limiter::Courant => "courant",
            Limiter::Acceleration => "acceleration",
            Limiter::Density => "density-change",
            Limiter::Energy => "energy-change",
            Limiter::MaxStep => "dt_max_s",
            Limiter::ErrorControl => "rk2-error-control",
            Limiter::OutputTime => "output-time",
            Limiter::GravityInterval => "gravity-interval",
        }
    }
}

/// The step the criteria allow, the criterion that set it and the particle.
#[derive(Clone, Copy, Debug)]
pub struct StepLimit {
    pub dt_s: f64,
    pub limiter: Limiter,
    pub particle: usize,
}

/// Smallest step over all particles and criteria. The reduction is a plain
/// minimum with ties broken by index, so it is deterministic.
pub fn stable_step<const D: usize, F: Fields>(
    s: &Particles<D, F>,
    rates: &Rates<D, F::Rates>,
    h_smooth_m: f64,
    tp: &TimeStepParams,
) -> StepLimit {
    let mut best = StepLimit {
        dt_s: tp.dt_max_s,
        limiter: Limiter::MaxStep,
        particle: 0,
    };
    let mut consider = |dt: f64, limiter: Limiter, i: usize| {
        if dt < best.dt_s {
            best = StepLimit {
                dt_s: dt,
                limiter,
                particle: i,
            };
        }
    };
    for i in 0..s.len() {
        if s.frozen[i] {
            continue;
        }
        if rates.vsig[i] > 0.0 {
            consider(tp.cfl * h_smooth_m / rates.vsig[i], Limiter::Courant, i);
        }
        let a = rates.acc[i].norm();
        if a > 0.0 {
            consider(
                tp.acc_factor * (h_smooth_m / a).sqrt(),
                Limiter::Acceleration,
                i,
            );
        }
        if tp.max_rel_change_rho > 0.0 && rates.drho[i] != 0.0 {
            consider(
                tp.max_rel_change_rho * s.rho[i] / rates.drho[i].abs(),
                Limiter::Density,
                i,
            );
        }
        if tp.max_rel_change_u > 0.0 && rates.du[i] != 0.0 {
            consider(
                tp.max_rel_change_u * (s.u[i].abs() + tp.u_floor_jkg) / rates.du[i].abs(),
                Limiter::Energy,
                i,
            );
        }
    }
    best
}

/// Largest error of `a` against `b` scaled by the RK2 tolerances:
/// positions by `rtol h/2`, velocities by `rtol (|v| + c)`, density by
/// `rtol rho`, energy by `rtol (|u| + u_floor)`.
pub fn scaled_error<const D: usize, F: Fields>(
    a: &Particles<D, F>,
    b: &Particles<D, F>,
    cs: &[f64],
    h_smooth_m: f64,
    tp: &TimeStepParams,
) -> f64 {
    let rtol = tp.rk_rtol;
    let mut err: f64 = 0.0;
    for i in 0..a.len() {
        if a.frozen[i] {
            continue;
        }
        err = err.max((a.pos[i] - b.pos[i]).norm() / (rtol * h_smooth_m));
        let vscale = a.vel[i].norm() + cs[i];
        if vscale > 0.0 {
            err = err.max((a.vel[i] - b.vel[i]).norm() / (rtol * vscale));
        }
        err = err.max((a.rho[i] - b.rho[i]).abs() / (rtol * a.rho[i].abs()));
        let uscale = a.u[i].abs() + tp.u_floor_jkg;
        if uscale > 0.0 {
            err = err.max((a.u[i] - b.u[i]).abs() / (rtol * uscale));
        }
    }
    err.max(a.fields.max_error(&b.fields, rtol))
}

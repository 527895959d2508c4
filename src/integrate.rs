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
    /// No step is longer \[s\].
    pub dt_max_s: f64,
    /// A step shorter than this stops the run with an error naming the
    /// particle and limiter \[s\].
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

/// Self-gravity between tree evaluations (`gravity.substeps > 1`): the
/// field of the last two evaluations, from which the SPH steps of the next
/// interval take a predicted field and its end takes a correction.
///
/// Gravity changes on the orbital and free-fall time (tens of minutes),
/// the pressure forces on the sound-crossing time of a smoothing length
/// (seconds), so the tree need not be evaluated at every SPH step. Inside an
/// interval `[t0, t1]` each SPH step adds the linear extrapolation of the
/// last two evaluations, `a0 + (t - t0) (a0 - a_-1) / (t0 - t_-1)`; at `t1`
/// the tree gives `a1` and the velocities and positions are corrected by
/// the single and double integrals of the difference between the quadratic
/// through the three evaluations and that prediction
/// ([`interval_correction`]). Gravity is thereby integrated
/// to third order in the interval (the three-point Adams-Moulton rule),
/// where the impulse splitting of r-RESPA (half kicks at both ends) is the
/// trapezoidal rule: at one tree evaluation per 30-s output the drift of
/// the total energy to contact equals that of a tree at every step
/// (docs/validation.md). Velocities stay synchronised with positions
/// throughout, so the SPH forces see no advance impulse.
#[derive(Clone, Debug, Default)]
pub struct GravityHistory {
    /// Time of the last evaluation \[s\].
    pub t_s: f64,
    /// The field then [m/s^2].
    pub acc: Vec<[f64; 3]>,
    /// The evaluation before it, once there is one.
    pub prev: Option<(f64, Vec<[f64; 3]>)>,
    /// Chord rate of change `(acc - prev) / (t - t_prev)` [m/s^3]; zero
    /// without `prev`.
    pub rate: Vec<[f64; 3]>,
}

impl GravityHistory {
    /// The first evaluation, `acc` at `t_s` (no rate of change yet).
    pub fn start(t_s: f64, acc: Vec<[f64; 3]>) -> Self {
        let rate = vec![[0.0; 3]; acc.len()];
        Self {
            t_s,
            acc,
            prev: None,
            rate,
        }
    }

    /// The history resumed from a checkpoint: the field `acc` at `t_s`
    /// (recomputed from the positions) and the stored previous evaluation.
    pub fn resume(t_s: f64, acc: Vec<[f64; 3]>, prev: Option<(f64, Vec<[f64; 3]>)>) -> Self {
        let rate = match &prev {
            Some((tp, ap)) => chord(&acc, ap, t_s - tp),
            None => vec![[0.0; 3]; acc.len()],
        };
        Self {
            t_s,
            acc,
            prev,
            rate,
        }
    }

    /// The predicted field of particle `i` at time `t_s`.
    #[inline]
    pub fn predicted(&self, i: usize, t_s: f64) -> [f64; 3] {
        let dt = t_s - self.t_s;
        let (a, r) = (&self.acc[i], &self.rate[i]);
        [a[0] + dt * r[0], a[1] + dt * r[1], a[2] + dt * r[2]]
    }

    /// Takes the evaluation `acc1` at `t1_s` (the end of the interval that
    /// began at `self.t_s`): returns per particle the corrections of the
    /// velocity, the position and the field at `t1_s` from the predicted
    /// gravity to the interpolated one, and moves the history on.
    pub fn advance(&mut self, t1_s: f64, acc1: Vec<[f64; 3]>) -> Vec<IntervalCorrection> {
        let tau = t1_s - self.t_s;
        let sigma = self.prev.as_ref().map(|(tp, _)| self.t_s - tp);
        let out = (0..acc1.len())
            .map(|i| {
                let mut c = IntervalCorrection::default();
                for d in 0..3 {
                    (c.dv_mps[d], c.dx_m[d], c.da_mps2[d]) = interval_correction(
                        self.acc[i][d],
                        self.rate[i][d],
                        acc1[i][d],
                        tau,
                        sigma,
                    );
                }
                c
            })
            .collect();
        self.rate = chord(&acc1, &self.acc, tau);
        let acc0 = std::mem::replace(&mut self.acc, acc1);
        self.prev = Some((self.t_s, acc0));
        self.t_s = t1_s;
        out
    }
}

/// What the end of a gravity interval changes for one particle
/// ([`GravityHistory::advance`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IntervalCorrection {
    /// Velocity [m/s].
    pub dv_mps: [f64; 3],
    /// Position \[m\].
    pub dx_m: [f64; 3],
    /// The field at the interval's end, from predicted to evaluated [m/s^2].
    pub da_mps2: [f64; 3],
}

/// `(a - b) / dt` per particle and component.
fn chord(a: &[[f64; 3]], b: &[[f64; 3]], dt: f64) -> Vec<[f64; 3]> {
    a.iter()
        .zip(b)
        .map(|(a, b)| [(a[0] - b[0]) / dt, (a[1] - b[1]) / dt, (a[2] - b[2]) / dt])
        .collect()
}

/// One component's correction at the end of a gravity interval of length
/// `tau` that was integrated with the prediction `a0 + t rate0`, given the
/// evaluation `a1` at its end and, where there is one, the spacing `sigma`
/// to the evaluation before `a0` (from which `rate0` was formed):
/// `(dv, dx, da)`, the velocity change `int_0^tau (q - p) dt` and the
/// position change `int_0^tau int_0^t (q - p) dt' dt`, with `q` the
/// quadratic through the three evaluations (the straight line through `a0`
/// and `a1` without an earlier one) and `p` the prediction, and the change
/// `a1 - p(tau)` of the field at the end.
///
/// With `q - p = delta t / tau + c t (t - tau)`, `delta = a1 - p(tau)` and
/// `c` the second divided difference, `dv = delta tau / 2 - c tau^3 / 6`
/// (since `delta = c tau (tau + sigma)`, for equal spacing the
/// Adams-Moulton term `5 tau (a1 - 2 a0 + a_-1) / 12`) and `dx = delta
/// tau^2 / 6 - c tau^4 / 12`. Without `dx` the positions would keep the
/// prediction's error, `c tau^4 / 4` for equal spacing: where the field
/// turns along a particle's path (`c` about `-omega^2 a / 2` on an orbit
/// of angular frequency `omega`) that error points against the field in
/// every interval and drains energy at the rate `m omega^2 a^2 tau^3 / 8`.
#[inline]
pub fn interval_correction(
    a0: f64,
    rate0: f64,
    a1: f64,
    tau: f64,
    sigma: Option<f64>,
) -> (f64, f64, f64) {
    let delta = a1 - (a0 + tau * rate0);
    let tau2 = tau * tau;
    let (dv, dx) = match sigma {
        Some(sigma) => {
            let c = ((a1 - a0) / tau - rate0) / (tau + sigma);
            (
                delta * 0.5 * tau - c * tau2 * tau / 6.0,
                delta * tau2 / 6.0 - c * tau2 * tau2 / 12.0,
            )
        }
        None => (delta * 0.5 * tau, delta * tau2 / 6.0),
    };
    (dv, dx, delta)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A field quadratic in time, sampled at unequal spacings: the
    /// prediction plus the correction integrate it exactly over the
    /// interval (third order), and the field at its end becomes the
    /// evaluated one.
    #[test]
    fn correction_integrates_a_quadratic_field_exactly() {
        let a = |t: f64| 0.3 - 2.0e-3 * t + 4.0e-5 * t * t;
        let (tm, t0, t1) = (-17.0, 0.0, 29.0);
        let mut h = GravityHistory::start(tm, vec![[a(tm), 0.0, 1.0]]);
        h.advance(t0, vec![[a(t0), 0.0, 1.0]]);
        // Inside the interval the SPH steps integrate the straight
        // prediction; its integral over [t0, t1] is exact for the
        // leapfrog's trapezoidal kicks.
        let p0 = h.predicted(0, t0)[0];
        let p1 = h.predicted(0, t1)[0];
        let predicted_impulse = 0.5 * (p0 + p1) * (t1 - t0);
        let exact_impulse = {
            let f = |t: f64| 0.3 * t - 1.0e-3 * t * t + 4.0e-5 * t * t * t / 3.0;
            f(t1) - f(t0)
        };
        // The displacement from rest of the prediction and of the field:
        // int_0^tau int_0^t over [t0, t1] (t0 = 0).
        let tau = t1 - t0;
        let predicted_shift = p0 * tau * tau / 2.0 + (p1 - p0) / tau * tau * tau * tau / 6.0;
        let exact_shift =
            0.3 * tau * tau / 2.0 - 2.0e-3 * tau.powi(3) / 6.0 + 4.0e-5 * tau.powi(4) / 12.0;
        let c = h.advance(t1, vec![[a(t1), 0.0, 1.0]]);
        let IntervalCorrection {
            dv_mps: dv,
            dx_m: dx,
            da_mps2: da,
        } = c[0];
        assert!(
            (predicted_impulse + dv[0] - exact_impulse).abs() < 1e-12 * exact_impulse.abs(),
            "{predicted_impulse} + {} against {exact_impulse}",
            dv[0]
        );
        assert!(
            (predicted_shift + dx[0] - exact_shift).abs() < 1e-12 * exact_shift.abs(),
            "{predicted_shift} + {} against {exact_shift}",
            dx[0]
        );
        assert!((p1 + da[0] - a(t1)).abs() < 1e-15);
        // A constant component needs no correction.
        assert_eq!((dv[1], dv[2], dx[2], da[2]), (0.0, 0.0, 0.0, 0.0));
        // The history moved on: the chord of the last two evaluations.
        assert_eq!(h.t_s, t1);
        assert!((h.rate[0][0] - (a(t1) - a(t0)) / (t1 - t0)).abs() < 1e-15);
    }

    /// Without an earlier evaluation the interval is integrated as the
    /// straight line between its ends (the trapezoidal rule).
    #[test]
    fn first_interval_is_trapezoidal() {
        let mut h = GravityHistory::start(0.0, vec![[1.0, 0.0, 0.0]]);
        let c = h.advance(10.0, vec![[3.0, 0.0, 0.0]]);
        // Predicted: 1.0 for 10 s; trapezoid: 20; correction 10. The
        // displacement from rest: 50 predicted, 50 + 2 * 100 / 6 along the
        // straight line.
        assert_eq!(c[0].dv_mps[0], 10.0);
        assert!((c[0].dx_m[0] - 200.0 / 6.0).abs() < 1e-12);
        assert_eq!(c[0].da_mps2[0], 2.0);
    }

    /// A circular orbit about a point mass (`GM = 1`, radius 1) integrated
    /// as the solver does: leapfrog steps under the predicted field, one
    /// evaluation per interval of 8 steps, corrected at each interval's
    /// end. Without the position correction the prediction's error points
    /// against the field in every interval and drains the orbit's energy
    /// secularly (`omega^2 a^2 tau^3 / 8` per unit time, 2.1e-4 of it over
    /// 15 orbits at `omega tau = 2 pi / 260`, about the post-impact orbits
    /// at 30-s intervals); with it the drift is halved.
    #[test]
    fn the_position_correction_halves_an_orbit_s_energy_drift() {
        fn drift(correct_position: bool) -> f64 {
            let acc = |x: [f64; 2]| {
                let r3 = (x[0] * x[0] + x[1] * x[1]).powf(1.5);
                [-x[0] / r3, -x[1] / r3, 0.0]
            };
            let energy = |x: [f64; 2], v: [f64; 2]| {
                0.5 * (v[0] * v[0] + v[1] * v[1]) - 1.0 / x[0].hypot(x[1])
            };
            let (mut x, mut v) = ([1.0, 0.0], [0.0, 1.0]);
            let e0 = energy(x, v);
            let (tau, n) = (std::f64::consts::TAU / 260.0, 8);
            let dt = tau / f64::from(n);
            let mut h = GravityHistory::start(0.0, vec![acc(x)]);
            for k in 0..15 * 260 {
                let t0 = f64::from(k) * tau;
                for j in 0..n {
                    let a = h.predicted(0, t0 + f64::from(j) * dt);
                    for d in 0..2 {
                        v[d] += 0.5 * dt * a[d];
                        x[d] += dt * v[d];
                    }
                    let a = h.predicted(0, t0 + f64::from(j + 1) * dt);
                    for d in 0..2 {
                        v[d] += 0.5 * dt * a[d];
                    }
                }
                let c = h.advance(t0 + tau, vec![acc(x)])[0];
                for d in 0..2 {
                    v[d] += c.dv_mps[d];
                    if correct_position {
                        x[d] += c.dx_m[d];
                    }
                }
            }
            (energy(x, v) - e0) / e0.abs()
        }
        let (without, with) = (drift(false), drift(true));
        assert!(without < -1.5e-4, "{without}");
        assert!(with.abs() < 0.6 * without.abs(), "{with} against {without}");
    }

    /// A resumed history has the rate of change an uninterrupted one has.
    #[test]
    fn resumed_history_has_the_same_rate() {
        let mut h = GravityHistory::start(0.0, vec![[1.0, 2.0, 3.0]]);
        h.advance(7.0, vec![[1.5, 2.5, 2.0]]);
        let r = GravityHistory::resume(h.t_s, h.acc.clone(), h.prev.clone());
        assert_eq!(r.rate, h.rate);
        assert_eq!(r.predicted(0, 9.0), h.predicted(0, 9.0));
    }
}

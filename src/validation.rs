//! Error measures of the validation problems against their exact solutions,
//! shared by the tests, `shatter validate` and the documentation.

use crate::analytic::maclaurin::MaclaurinSpheroid;
use crate::analytic::riemann::{Primitive, RiemannSolution, Wave};
use crate::analytic::sedov::SedovSolution;
use crate::bodies::body_figure;
use crate::math::deterministic_sum;
use crate::particles::{Fields, Particles};
use serde::Serialize;

/// Shock-tube errors at one time.
#[derive(Clone, Debug, Serialize)]
pub struct ShockTubeReport {
    /// `int |rho - rho_exact| dx` over the window [kg/m^2 in 1D].
    pub l1_density: f64,
    pub window_m: [f64; 2],
    /// Measured minus exact position of each wave \[m\]: density crossings of
    /// the same thresholds in the SPH and the exact profile. `None` (JSON
    /// `null`) where the exact solution has no such wave: the thresholds are
    /// Sod's pattern (a left rarefaction, a contact, a right shock), and a
    /// stationary contact has neither a rarefaction nor a shock to measure.
    pub rarefaction_head_error_m: Option<f64>,
    pub rarefaction_tail_error_m: Option<f64>,
    pub contact_error_m: Option<f64>,
    pub shock_error_m: Option<f64>,
    /// Waves of the exact solution whose threshold the SPH profile never
    /// crosses (their error is NaN, which JSON writes as `null` too).
    pub waves_not_found: Vec<&'static str>,
    pub particles_in_window: usize,
}

/// First `x` (scanning in the given order) where `rho` crosses `level`,
/// linearly interpolated between neighbouring samples.
fn crossing(profile: &[(f64, f64)], level: f64, from_right: bool) -> Option<f64> {
    let n = profile.len();
    let idx: Vec<usize> = if from_right {
        (0..n).rev().collect()
    } else {
        (0..n).collect()
    };
    for w in idx.windows(2) {
        let (a, b) = (profile[w[0]], profile[w[1]]);
        if (a.1 - level) * (b.1 - level) <= 0.0 && a.1 != b.1 {
            let f = (level - a.1) / (b.1 - a.1);
            return Some(a.0 + f * (b.0 - a.0));
        }
    }
    None
}

/// Compares a 1D state with the exact Riemann solution at `t_s` for a
/// diaphragm at `x0_m`, in the window `[a, b]`. Frozen particles are ignored.
pub fn shock_tube_report<F: Fields>(
    s: &Particles<1, F>,
    exact: &RiemannSolution,
    x0_m: f64,
    t_s: f64,
    window_m: [f64; 2],
) -> ShockTubeReport {
    let mut sph: Vec<(f64, f64)> = (0..s.len())
        .filter(|&i| !s.frozen[i])
        .map(|i| (s.pos[i][0], s.rho[i]))
        .collect();
    sph.sort_by(|a, b| a.0.total_cmp(&b.0));
    let exact_rho = |x: f64| exact.sample((x - x0_m) / t_s).rho;
    let inside: Vec<(f64, f64)> = sph
        .iter()
        .copied()
        .filter(|p| p.0 >= window_m[0] && p.0 <= window_m[1])
        .collect();
    // Midpoint rule on the particles' own spacing, integrand |error|.
    let mut l1 = 0.0;
    for k in 0..inside.len() {
        let lo = if k == 0 {
            window_m[0]
        } else {
            0.5 * (inside[k - 1].0 + inside[k].0)
        };
        let hi = if k + 1 == inside.len() {
            window_m[1]
        } else {
            0.5 * (inside[k].0 + inside[k + 1].0)
        };
        l1 += (inside[k].1 - exact_rho(inside[k].0)).abs() * (hi - lo);
    }
    // Exact profile on a fine grid for the threshold crossings.
    let fine: Vec<(f64, f64)> = (0..=20000)
        .map(|k| {
            let x = window_m[0] - 0.1 + (window_m[1] - window_m[0] + 0.2) * k as f64 / 20000.0;
            (x, exact_rho(x))
        })
        .collect();
    let (l, r) = (exact.left.rho, exact.right.rho);
    let (sl, sr) = (exact.rho_star_left, exact.rho_star_right);
    let err = |level: f64, from_right: bool| match (
        crossing(&sph, level, from_right),
        crossing(&fine, level, from_right),
    ) {
        (Some(a), Some(b)) => a - b,
        _ => f64::NAN,
    };
    let rarefaction = exact.left_wave() == Wave::Rarefaction;
    let shock = exact.right_wave() == Wave::Shock;
    let waves = [
        ("rarefaction head", rarefaction, l - 0.1 * (l - sl), false),
        ("rarefaction tail", rarefaction, sl + 0.1 * (l - sl), false),
        ("contact", sl != sr, 0.5 * (sl + sr), false),
        ("shock", shock, 0.5 * (sr + r), true),
    ];
    let errors = waves.map(|(_, exists, level, from_right)| exists.then(|| err(level, from_right)));
    let waves_not_found = waves
        .iter()
        .zip(&errors)
        .filter(|(_, e)| e.is_some_and(f64::is_nan))
        .map(|(w, _)| w.0)
        .collect();
    ShockTubeReport {
        l1_density: l1,
        window_m,
        rarefaction_head_error_m: errors[0],
        rarefaction_tail_error_m: errors[1],
        contact_error_m: errors[2],
        shock_error_m: errors[3],
        waves_not_found,
        particles_in_window: inside.len(),
    }
}

/// The exact solution of a shock-tube set-up.
pub fn riemann_for(
    gamma: f64,
    left: (f64, f64, f64),
    right: (f64, f64, f64),
) -> Option<RiemannSolution> {
    RiemannSolution::solve(
        gamma,
        Primitive {
            rho: left.0,
            v: left.1,
            p: left.2,
        },
        Primitive {
            rho: right.0,
            v: right.1,
            p: right.2,
        },
    )
}

/// Blast-wave errors.
#[derive(Clone, Debug, Serialize)]
pub struct SedovReport {
    pub t_s: f64,
    pub shock_radius_exact_m: f64,
    /// Radius of the peak of the radially binned density (lags the front by
    /// about half a kernel support: reported, not tested).
    pub shock_radius_peak_m: f64,
    /// Outermost radius where the binned density is halfway between the
    /// ambient and the peak value: where a kernel-smoothed step puts its front.
    pub shock_radius_measured_m: f64,
    pub relative_error: f64,
    pub peak_density_kgm3: f64,
}

/// Measures the blast's shock radius as the radius of the largest mean
/// density in bins of width `bin_m` around the origin.
pub fn sedov_report<const D: usize, F: Fields>(
    s: &Particles<D, F>,
    solution: &SedovSolution,
    energy_j: f64,
    rho1: f64,
    t_s: f64,
    bin_m: f64,
) -> SedovReport {
    let r_exact = solution.shock_radius_m(energy_j, rho1, t_s);
    let nbins = ((2.0 * r_exact) / bin_m).ceil() as usize + 1;
    let mut sum = vec![0.0; nbins];
    let mut count = vec![0usize; nbins];
    for i in 0..s.len() {
        let r = s.pos[i].norm();
        let k = (r / bin_m) as usize;
        if k < nbins {
            sum[k] += s.rho[i];
            count[k] += 1;
        }
    }
    let (mut best, mut peak) = (0, 0.0);
    for k in 0..nbins {
        if count[k] > 0 && sum[k] / count[k] as f64 > peak {
            peak = sum[k] / count[k] as f64;
            best = k;
        }
    }
    let r_peak = (best as f64 + 0.5) * bin_m;
    let half = 0.5 * (peak + rho1);
    let mean = |k: usize| {
        if count[k] > 0 {
            sum[k] / count[k] as f64
        } else {
            rho1
        }
    };
    let mut r_meas = r_peak;
    for k in best..nbins - 1 {
        let (a, b) = (mean(k), mean(k + 1));
        if a >= half && b < half {
            r_meas = (k as f64 + 0.5 + (a - half) / (a - b)) * bin_m;
            break;
        }
    }
    SedovReport {
        t_s,
        shock_radius_exact_m: r_exact,
        shock_radius_peak_m: r_peak,
        shock_radius_measured_m: r_meas,
        relative_error: (r_meas - r_exact) / r_exact,
        peak_density_kgm3: peak,
    }
}

/// A spinning body's figure against the Maclaurin spheroid of its own
/// angular momentum, mass and mean density (M over the SPH volume, sum m /
/// rho), at the given G (docs/validation.md, "Rotating bodies").
#[derive(Clone, Debug, Serialize)]
pub struct MaclaurinReport {
    pub t_s: f64,
    /// Semi-axes of the homogeneous ellipsoid with the body's second
    /// moments, longest first \[m\].
    pub semi_axes_m: [f64; 3],
    pub mean_density_kgm3: f64,
    pub angular_momentum_kgm2ps: f64,
    /// `1 - c / a` with `a` the mean of the two equatorial semi-axes
    /// (geometric) and `c` the shortest.
    pub flattening: f64,
    pub flattening_exact: f64,
    pub eccentricity_exact: f64,
    pub flattening_error_rel: f64,
    /// The rigid rotation `I^-1 L` [rad/s].
    pub omega_radps: f64,
    pub omega_exact_radps: f64,
    pub omega_error_rel: f64,
    /// RMS of the motion besides the rigid rotation, over `Omega a`.
    pub nonrigid_rms_rel: f64,
}

/// The figure of `body` against its Maclaurin spheroid; `None` if the body
/// has no mass, does not spin (its spheroid is a sphere, and the relative
/// errors would divide by zero) or no spheroid holds its angular momentum.
pub fn maclaurin_report<F: Fields>(
    s: &Particles<3, F>,
    body: u16,
    g_si: f64,
    t_s: f64,
) -> Option<MaclaurinReport> {
    let fig = body_figure(s, body)?;
    let volume = deterministic_sum(
        (0..s.len())
            .filter(|&i| s.body[i] == body)
            .map(|i| s.mass[i] / s.rho[i]),
    );
    let rho = fig.mass_kg / volume;
    let (l, omega) = (fig.spin_kgm2ps.norm(), fig.angular_velocity_radps.norm());
    if !(omega > 0.0 && l > 0.0) {
        return None;
    }
    let exact = MaclaurinSpheroid::with_angular_momentum(l, fig.mass_kg, rho, g_si)?;
    let [a1, a2, c] = fig.semi_axes_m;
    let a = (a1 * a2).sqrt();
    let flattening = 1.0 - c / a;
    let flattening_exact = 1.0 - exact.polar_radius_m() / exact.equatorial_radius_m();
    Some(MaclaurinReport {
        t_s,
        semi_axes_m: fig.semi_axes_m,
        mean_density_kgm3: rho,
        angular_momentum_kgm2ps: l,
        flattening,
        flattening_exact,
        eccentricity_exact: exact.eccentricity,
        flattening_error_rel: flattening / flattening_exact - 1.0,
        omega_radps: omega,
        omega_exact_radps: exact.angular_velocity_radps(),
        omega_error_rel: omega / exact.angular_velocity_radps() - 1.0,
        nonrigid_rms_rel: fig.nonrigid_rms_mps / (omega * a),
    })
}

/// Why a scene cannot be validated.
#[derive(Debug, thiserror::Error)]
pub enum ValidationError {
    #[error("{0}")]
    Scene(String),
    /// A scenario key the exact solution cannot be held to (the command
    /// names its file and line).
    #[error("key `{key}`: {message}")]
    Key { key: &'static str, message: String },
    #[error(transparent)]
    Run(#[from] crate::run::RunError),
}

/// The exact solution is the unbounded tube's only while its outermost
/// waves stay clear of the walls (which move with the states beside them):
/// the end time must come before either wave reaches its wall. A side whose
/// pressure the solution keeps (no wave, as beside a contact at rest) sets
/// no limit.
fn walls_clear(
    t: &crate::scenario::setup::ShockTube,
    exact: &RiemannSolution,
    t_end_s: f64,
) -> Result<(), ValidationError> {
    // Wave speeds: the positions after unit time from the origin.
    let w = exact.waves(0.0, 1.0);
    let sides = [
        (
            "left",
            exact.left_wave(),
            (t.x_diaphragm_m - t.x_min_m) / (t.left.v_mps - w.left_head),
            "head",
        ),
        (
            "right",
            exact.right_wave(),
            (t.x_max_m - t.x_diaphragm_m) / (w.right_front - t.right.v_mps),
            "front",
        ),
    ];
    for (side, wave, t_reach_s, edge) in sides {
        let what = match wave {
            Wave::None => continue,
            Wave::Shock => "shock".to_string(),
            Wave::Rarefaction => format!("rarefaction's {edge}"),
        };
        if t_reach_s < t_end_s {
            return Err(ValidationError::Key {
                key: "time.t_end_s",
                message: format!(
                    "{t_end_s} s is past the time the exact solution holds: the {side} {what} \
                     reaches the {side} wall (moving with the {side} state) at t = \
                     {t_reach_s:.6} s; allowed: an end time before that, or a longer tube \
                     (`setup.x_min_m`, `setup.x_max_m`)"
                ),
            });
        }
    }
    Ok(())
}

/// Evolves a validation scene (the 1D shock tube, the 3D Sedov blast, or
/// one spinning self-gravitating body of a 3D `spheres` set-up) on the
/// current rayon pool and measures it against its exact solution: the
/// report's fields plus steps, wall time and the energy drift (and, for
/// the spinning body, the angular momentum's), as JSON.
pub fn validate_scene(
    s: &crate::scenario::Scenario,
    materials: &[crate::material::Material],
) -> Result<serde_json::Value, ValidationError> {
    use crate::eos::Eos;
    use crate::scenario::setup::Setup;
    let gamma = || match materials.first().map(|m| &m.eos) {
        Some(Eos::IdealGas(g)) => Ok(g.gamma),
        _ => Err(ValidationError::Scene(
            "the shock tube and the blast use one ideal-gas material".into(),
        )),
    };
    let drift =
        |i: &crate::sim::Budget, f: &crate::sim::Budget| (f.e_tot_j() - i.e_tot_j()) / i.e_tot_j();
    let out = match (&s.setup, s.run.dimension) {
        (Setup::ShockTube(t), 1) => {
            let gamma = gamma()?;
            let exact = riemann_for(
                gamma,
                (t.left.rho_kgm3, t.left.v_mps, t.left.p_pa),
                (t.right.rho_kgm3, t.right.v_mps, t.right.p_pa),
            )
            .ok_or_else(|| {
                ValidationError::Scene("the shock-tube states generate vacuum".into())
            })?;
            walls_clear(t, &exact, s.time.t_end_s)?;
            let e = crate::run::evolve::<1>(s, materials)?;
            // A tenth of the tube in from each end, and further where a wall
            // moving with its state has come in.
            let window = [
                t.x_min_m + 0.1 * (t.x_max_m - t.x_min_m) + (t.left.v_mps * e.t_s).max(0.0),
                t.x_max_m - 0.1 * (t.x_max_m - t.x_min_m) + (t.right.v_mps * e.t_s).min(0.0),
            ];
            let r = shock_tube_report(&e.state, &exact, t.x_diaphragm_m, e.t_s, window);
            let mut v = serde_json::to_value(r).expect("plain numbers");
            v["steps"] = e.steps.into();
            v["derivative_evaluations"] = e.evaluations.into();
            v["wall_time_s"] = e.wall_time_s.into();
            // Walls moving with their states push on undisturbed gas, so
            // their work per unit area is exact: (p_L v_L - p_R v_R) t. The
            // drift is what the energy changed by beyond it.
            let work = (t.left.p_pa * t.left.v_mps - t.right.p_pa * t.right.v_mps) * e.t_s;
            let (e0, e1) = (e.initial_budget.e_tot_j(), e.final_budget.e_tot_j());
            v["wall_work_j"] = work.into();
            v["energy_drift_rel"] = ((e1 - e0 - work) / e0).into();
            v
        }
        (Setup::Sedov(b), 3) => {
            let gamma = gamma()?;
            let e = crate::run::evolve::<3>(s, materials)?;
            let sol = SedovSolution::new(gamma, 20000);
            let dx = b.box_size_m / b.particles_per_side as f64;
            let r = sedov_report(&e.state, &sol, b.energy_j, b.rho_kgm3, e.t_s, 0.5 * dx);
            let mut v = serde_json::to_value(r).expect("plain numbers");
            v["xi0"] = sol.xi0.into();
            v["steps"] = e.steps.into();
            v["wall_time_s"] = e.wall_time_s.into();
            v["energy_drift_rel"] = drift(&e.initial_budget, &e.final_budget).into();
            v
        }
        // One homogeneous spinning body: a Maclaurin spheroid to settle into.
        (Setup::Spheres(sp), 3)
            if matches!(sp.bodies.as_slice(), [b] if b.spin_radps != 0.0
                && b.core.is_none() && b.inner_radius_m.is_none()) =>
        {
            let g_si =
                s.gravity.as_ref().map(|g| g.constant_si).ok_or_else(|| {
                    ValidationError::Scene("a spinning body needs [gravity]".into())
                })?;
            let e = crate::run::evolve::<3>(s, materials)?;
            let r = maclaurin_report(&e.state, 0, g_si, e.t_s).ok_or_else(|| {
                ValidationError::Scene("no Maclaurin spheroid holds the body's spin".into())
            })?;
            let l = |b: &crate::sim::Budget| crate::math::Vector::<3>::from(b.angular_momentum);
            let (l0, l1) = (l(&e.initial_budget), l(&e.final_budget));
            let mut v = serde_json::to_value(r).expect("plain numbers");
            v["steps"] = e.steps.into();
            v["wall_time_s"] = e.wall_time_s.into();
            v["energy_drift_rel"] = drift(&e.initial_budget, &e.final_budget).into();
            v["angular_momentum_drift_rel"] = ((l1 - l0).norm() / l0.norm()).into();
            v
        }
        _ => {
            return Err(ValidationError::Scene(
                "`validate` knows the 1D shock_tube, the 3D sedov and the 3D spheres set-up of \
                 one homogeneous spinning body"
                    .into(),
            ));
        }
    };
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vector;
    use crate::particles::NewParticle;

    /// A lattice cut as the e = 0.6 spheroid of its own mass, spinning at
    /// the spheroid's Omega, measures as its own spheroid (to the lattice's
    /// surface error, 25 spacings along the short semi-axis); at rest it
    /// has no spheroid to compare with.
    #[test]
    fn the_maclaurin_spheroid_measures_as_itself() {
        let (g, rho, dx) = (6.6743e-11, 2700.0, 15.0e3);
        let nominal = MaclaurinSpheroid {
            mass_kg: 4.0 / 3.0 * std::f64::consts::PI * rho * 437e3_f64.powi(3),
            rho_kgm3: rho,
            eccentricity: 0.6,
            g_si: g,
        };
        let (a, c) = (nominal.equatorial_radius_m(), nominal.polar_radius_m());
        let omega = nominal.angular_velocity_radps();
        let build = |spin: f64| {
            let mut p = Particles::<3>::empty();
            let n = (a / dx).ceil() as i32;
            for i in -n..=n {
                for j in -n..=n {
                    for k in -n..=n {
                        let x = Vector::<3>::new(f64::from(i), f64::from(j), f64::from(k)) * dx;
                        if (x[0] / a).powi(2) + (x[1] / a).powi(2) + (x[2] / c).powi(2) <= 1.0 {
                            p.push(NewParticle {
                                pos: x,
                                vel: Vector::<3>::new(-spin * x[1], spin * x[0], 0.0),
                                mass: rho * dx.powi(3),
                                rho,
                                u: 0.0,
                                material: 0,
                                body: 0,
                                frozen: false,
                            });
                        }
                    }
                }
            }
            p
        };
        let r = maclaurin_report(&build(omega), 0, g, 0.0).unwrap();
        assert!(r.flattening_error_rel.abs() < 0.02, "{r:?}");
        assert!(r.omega_error_rel.abs() < 0.005, "{r:?}");
        assert!(r.nonrigid_rms_rel < 1e-12, "{r:?}");
        assert!((r.mean_density_kgm3 / rho - 1.0).abs() < 1e-12);
        assert!(maclaurin_report(&build(0.0), 0, g, 0.0).is_none());
        assert!(maclaurin_report(&build(omega), 1, g, 0.0).is_none());
    }
}

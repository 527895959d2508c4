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
    /// The fan between them: of the crossings at 10, 20, ..., 90 % of the
    /// rarefaction's density drop, the error largest in size (signed) \[m\].
    /// The head and tail levels are two of these nine; the middle ones show
    /// where the fan's states travel at the wrong speed, which the ends'
    /// levels alone can miss (docs/validation.md, "Toro's test 3").
    pub rarefaction_fan_error_m: Option<f64>,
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
    // NaN (a level not crossed) wins the fold, so a broken fan is not hidden.
    let fan = rarefaction.then(|| {
        (1..=9)
            .map(|k| err(l - 0.1 * k as f64 * (l - sl), false))
            .fold(0.0f64, |worst, e| {
                if e.is_nan() || worst.is_nan() {
                    f64::NAN
                } else if e.abs() > worst.abs() {
                    e
                } else {
                    worst
                }
            })
    });
    let waves_not_found = waves
        .iter()
        .map(|w| w.0)
        .zip(errors)
        .chain(std::iter::once(("rarefaction fan", fan)))
        .filter(|(_, e)| e.is_some_and(f64::is_nan))
        .map(|(w, _)| w)
        .collect();
    ShockTubeReport {
        l1_density: l1,
        window_m,
        rarefaction_head_error_m: errors[0],
        rarefaction_tail_error_m: errors[1],
        rarefaction_fan_error_m: fan,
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
    /// `(measured - exact) / exact` of the half-rise radius.
    pub relative_error: f64,
    /// The shock radius whose similarity profile, smoothed by the kernel as
    /// SPH smooths it (`SmoothedSedov::density`), fits the particles'
    /// densities within 1.5 exact radii best in least squares: the shell as
    /// a whole, where the half-rise reads one point of a front that the
    /// viscosity and conduction widen.
    pub shock_radius_fit_m: f64,
    /// `(fit - exact) / exact`.
    pub fit_relative_error: f64,
    /// RMS of `rho - rho_fit` over the fitted particles, over `rho1`.
    pub fit_rms_rel: f64,
    pub peak_density_kgm3: f64,
}

/// Measures the blast's shock radius around its centre from the radially
/// binned density (bins of half a lattice spacing: the peak and the outer
/// half-rise between ambient and peak) and by fitting the kernel-smoothed
/// similarity profile of a kernel of support `h_m` to every particle.
pub fn sedov_report<F: Fields>(
    s: &Particles<3, F>,
    solution: &SedovSolution,
    blast: &crate::scenario::setup::Sedov,
    t_s: f64,
    kernel: crate::kernel::Kernel,
    h_m: f64,
) -> SedovReport {
    let rho1 = blast.rho_kgm3;
    let r_exact = solution.shock_radius_m(blast.energy_j, rho1, t_s);
    let centre = crate::math::Vector::<3>::from(blast.blast_center_m);
    let radii: Vec<f64> = s.pos.iter().map(|x| (x - centre).norm()).collect();
    let bin_m = 0.5 * blast.box_size_m / blast.particles_per_side as f64;
    let nbins = ((2.0 * r_exact) / bin_m).ceil() as usize + 1;
    let mut sum = vec![0.0; nbins];
    let mut count = vec![0usize; nbins];
    for (&r, &rho) in radii.iter().zip(&s.rho) {
        let k = (r / bin_m) as usize;
        if k < nbins {
            sum[k] += rho;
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
    let profile = SmoothedSedov {
        solution,
        q: KernelMoment::new(kernel, h_m),
        h_m,
        rho1,
    };
    let (r_fit, rms) = fit_sedov_radius(&radii, &s.rho, &profile, r_exact);
    SedovReport {
        t_s,
        shock_radius_exact_m: r_exact,
        shock_radius_peak_m: r_peak,
        shock_radius_measured_m: r_meas,
        relative_error: (r_meas - r_exact) / r_exact,
        shock_radius_fit_m: r_fit,
        fit_relative_error: (r_fit - r_exact) / r_exact,
        fit_rms_rel: rms / rho1,
        peak_density_kgm3: peak,
    }
}

/// `Q(s) = int_0^s W(t) t dt` of the 3D kernel of support `h`, tabulated
/// (Simpson on each of 2000 cells) and read linearly.
struct KernelMoment {
    ds: f64,
    q: Vec<f64>,
}

impl KernelMoment {
    const CELLS: usize = 2000;

    fn new(kernel: crate::kernel::Kernel, h: f64) -> Self {
        let ds = h / Self::CELLS as f64;
        let f = |s: f64| kernel.w(s, h, 3) * s;
        let mut q = vec![0.0; Self::CELLS + 1];
        for k in 0..Self::CELLS {
            let (a, b) = (k as f64 * ds, (k + 1) as f64 * ds);
            q[k + 1] = q[k] + ds / 6.0 * (f(a) + 4.0 * f(0.5 * (a + b)) + f(b));
        }
        Self { ds, q }
    }

    fn at(&self, s: f64) -> f64 {
        let x = s / self.ds;
        if x >= Self::CELLS as f64 {
            return self.q[Self::CELLS];
        }
        let k = x as usize;
        self.q[k] + (x - k as f64) * (self.q[k + 1] - self.q[k])
    }
}

/// The similarity solution's density seen through a 3D kernel.
struct SmoothedSedov<'a> {
    solution: &'a SedovSolution,
    q: KernelMoment,
    h_m: f64,
    rho1: f64,
}

impl SmoothedSedov<'_> {
    /// The density of a blast of shock radius `r_shock_m`, convolved with
    /// the kernel and read at radius `r`. Averaged over spheres,
    /// `rho1 + int (rho(r') - rho1) 2 pi (r' / r) [Q(r + r') - Q(|r - r'|)] dr'`
    /// over `r' < R` within `h` of `r` ([`KernelMoment`]; Simpson, 256
    /// intervals): what SPH's kernel sum reads of the exact profile.
    fn density(&self, r_shock_m: f64, r: f64) -> f64 {
        let h = self.h_m;
        let r = r.max(1e-6 * h);
        let (a, b) = ((r - h).max(0.0), (r + h).min(r_shock_m));
        if b <= a {
            return self.rho1;
        }
        let n = 256;
        let dr = (b - a) / n as f64;
        let f = |rp: f64| {
            (self.solution.density_ratio(rp / r_shock_m) - 1.0)
                * rp
                * (self.q.at(r + rp) - self.q.at((r - rp).abs()))
        };
        let mut acc = f(a) + f(b);
        for k in 1..n {
            acc += if k % 2 == 1 { 4.0 } else { 2.0 } * f(a + k as f64 * dr);
        }
        self.rho1 * (1.0 + 2.0 * std::f64::consts::PI / r * acc * dr / 3.0)
    }
}

/// The shock radius whose smoothed similarity profile fits the densities
/// of the particles within `1.5 r_exact` best (golden section on the sum of
/// squares, within 20 % of `r_exact`; the profile tabulated every `h / 16`
/// and read linearly for each trial), and the fit's RMS residual [kg/m^3].
fn fit_sedov_radius(
    radii: &[f64],
    rho: &[f64],
    profile: &SmoothedSedov<'_>,
    r_exact: f64,
) -> (f64, f64) {
    let r_max = 1.5 * r_exact;
    let fitted: Vec<(f64, f64)> = radii
        .iter()
        .zip(rho)
        .filter(|&(&r, _)| r < r_max)
        .map(|(&r, &d)| (r, d))
        .collect();
    let dr = profile.h_m / 16.0;
    let n = (r_max / dr).ceil() as usize + 1;
    let squares = |r_shock: f64| {
        let table: Vec<f64> = (0..=n)
            .map(|k| profile.density(r_shock, k as f64 * dr))
            .collect();
        let model = |r: f64| {
            let x = r / dr;
            let k = (x as usize).min(n - 1);
            table[k] + (x - k as f64) * (table[k + 1] - table[k])
        };
        fitted
            .iter()
            .map(|&(r, d)| (d - model(r)).powi(2))
            .sum::<f64>()
    };
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut lo, mut hi) = (0.8 * r_exact, 1.2 * r_exact);
    let (mut x1, mut x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
    let (mut f1, mut f2) = (squares(x1), squares(x2));
    while hi - lo > 1e-6 * r_exact {
        if f1 <= f2 {
            (hi, x2, f2) = (x2, x1, f1);
            x1 = hi - g * (hi - lo);
            f1 = squares(x1);
        } else {
            (lo, x1, f1) = (x1, x2, f2);
            x2 = lo + g * (hi - lo);
            f2 = squares(x2);
        }
    }
    let r_fit = 0.5 * (lo + hi);
    let rms = (squares(r_fit) / fitted.len().max(1) as f64).sqrt();
    (r_fit, rms)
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
            let h_m = crate::run::smoothing_length_m(s, materials);
            let r = sedov_report(&e.state, &sol, b, e.t_s, s.sph.kernel, h_m);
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

    /// A 1D state whose density at `x` is `rho(x)`, on 4000 points of [0, 1].
    fn tube(rho: impl Fn(f64) -> f64) -> Particles<1> {
        let n = 4000;
        let pos: Vec<f64> = (0..n).map(|k| (k as f64 + 0.5) / n as f64).collect();
        Particles {
            id: (0..n as u32).collect(),
            pos: pos.iter().map(|&x| Vector::<1>::new(x)).collect(),
            vel: vec![Vector::<1>::zeros(); n],
            mass: vec![0.0; n],
            rho: pos.iter().map(|&x| rho(x)).collect(),
            u: vec![0.0; n],
            material: vec![0; n],
            body: vec![0; n],
            frozen: vec![false; n],
            fields: (),
        }
    }

    /// Toro's test 3 at t = 0.012 s, diaphragm at 0.5 m.
    fn toro3() -> (RiemannSolution, f64, f64) {
        (
            riemann_for(1.4, (1.0, 0.0, 1000.0), (1.0, 0.0, 0.01)).unwrap(),
            0.5,
            0.012,
        )
    }

    /// The exact profile a little later is the same self-similar profile
    /// stretched about the diaphragm, so every level is off by `eps` times
    /// its distance from it: the fan's worst is its head level, the
    /// farthest out, and the contact and shock are `eps u* t` and `eps S t`.
    #[test]
    fn the_fan_error_of_a_stretched_profile_is_its_head_s() {
        let (exact, x0, t) = toro3();
        let eps = 0.01;
        let s = tube(|x| exact.sample((x - x0) / (t * (1.0 + eps))).rho);
        let r = shock_tube_report(&s, &exact, x0, t, [0.02, 0.98]);
        assert!(r.waves_not_found.is_empty(), "{r:?}");
        let w = exact.waves(x0, t);
        let (head, fan) = (
            r.rarefaction_head_error_m.unwrap(),
            r.rarefaction_fan_error_m.unwrap(),
        );
        // The head level lies a tenth of the drop into the fan.
        let cl = (1.4f64 * 1000.0).sqrt();
        let c = cl * (1.0 - 0.1 * (1.0 - exact.rho_star_left)).powf(0.2);
        let xi_head_level = 5.0 * (cl - c) - c;
        assert!((head - eps * xi_head_level * t).abs() < 2e-5, "{r:?}");
        assert_eq!(fan, head);
        // The jumps are found between two samples: half a spacing.
        let contact = r.contact_error_m.unwrap();
        assert!((contact - eps * (w.contact - x0)).abs() < 1.3e-4, "{r:?}");
        let shock = r.shock_error_m.unwrap();
        assert!((shock - eps * (w.right_front - x0)).abs() < 1.3e-4, "{r:?}");
    }

    /// States displaced inside the fan only, by up to 10 mm in its middle
    /// and not at the head and tail levels: the ends read nothing and the
    /// fan error reads the displacement.
    #[test]
    fn the_fan_error_sees_what_the_ends_miss() {
        let (exact, x0, t) = toro3();
        let w = exact.waves(x0, t);
        let (a, b) = (w.left_head, w.left_tail);
        let shift = |x: f64| {
            let f = ((x - a) / (b - a)).clamp(0.0, 1.0);
            // Zero outside the middle half of the fan, 10 mm at its centre.
            let g = ((f - 0.25) / 0.5).clamp(0.0, 1.0);
            0.01 * (std::f64::consts::PI * g).sin().powi(2)
        };
        let s = tube(|x| exact.sample((x - shift(x) - x0) / t).rho);
        let r = shock_tube_report(&s, &exact, x0, t, [0.02, 0.98]);
        assert!(r.waves_not_found.is_empty(), "{r:?}");
        for e in [r.rarefaction_head_error_m, r.rarefaction_tail_error_m] {
            assert!(e.unwrap().abs() < 1e-5, "{r:?}");
        }
        let fan = r.rarefaction_fan_error_m.unwrap();
        assert!(fan > 0.007 && fan <= 0.01 + 1e-5, "{r:?}");
    }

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

    /// Smoothing moves mass but keeps it: the excess over the ambient of
    /// the smoothed profile integrates to that of the exact one (zero, the
    /// shell holding what it swept up, to the profile's own accuracy); and
    /// the smoothed peak lies below the exact `(g+1)/(g-1)` jump, within
    /// one support inside the front.
    #[test]
    fn the_smoothed_similarity_profile_keeps_the_mass_and_lowers_the_peak() {
        let sol = SedovSolution::new(5.0 / 3.0, 20000);
        for kernel in [
            crate::kernel::Kernel::CubicSpline,
            crate::kernel::Kernel::WendlandC2,
        ] {
            let (h, r_shock) = (0.075, 0.2833);
            let p = SmoothedSedov {
                solution: &sol,
                q: KernelMoment::new(kernel, h),
                h_m: h,
                rho1: 1.0,
            };
            // The front on a cell edge, so the exact jump costs the sum nothing.
            let dr = r_shock / 15000.0;
            let n = ((r_shock + 2.0 * h) / dr).ceil() as usize;
            let (mut excess, mut exact, mut absolute, mut peak) = (0.0, 0.0, 0.0, (0.0, 0.0));
            for k in 0..n {
                let r = (k as f64 + 0.5) * dr;
                let d = p.density(r_shock, r);
                excess += (d - 1.0) * r * r * dr;
                exact += (sol.density_ratio(r / r_shock) - 1.0) * r * r * dr;
                absolute += (d - 1.0).abs() * r * r * dr;
                if d > peak.1 {
                    peak = (r, d);
                }
            }
            eprintln!("{kernel:?}: smoothed {excess:e}, exact {exact:e}, of {absolute:e}");
            assert!(
                (excess - exact).abs() < 1e-5 * absolute,
                "{excess} against {exact} of {absolute}"
            );
            assert_eq!(p.density(r_shock, r_shock + 1.01 * h), 1.0);
            assert!(peak.1 > 1.0 && peak.1 < 4.0, "{peak:?}");
            assert!(peak.0 < r_shock && peak.0 > r_shock - h, "{peak:?}");
        }
    }
}

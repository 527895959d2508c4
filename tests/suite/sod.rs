//! `shatter run scenarios/validation/sod.toml` against the exact Riemann
//! solution: L1 density error on [0.1, 0.9] and the wave positions.

use crate::common::*;
use nalgebra::SVector;
use shatter::particles::Particles;
use shatter::validation::{riemann_for, shock_tube_report};

/// Reads a 1D snapshot written by `shatter run` back into particles.
fn read_snapshot(path: &std::path::Path) -> Particles<1> {
    let (h, rows) = csv(path);
    let col = |name: &str| h.iter().position(|c| c == name).unwrap();
    let (x, rho) = (col("x"), col("rho"));
    let n = rows.len();
    Particles {
        id: (0..n as u32).collect(),
        pos: rows
            .iter()
            .map(|r| SVector::from([r[x].parse::<f64>().unwrap()]))
            .collect(),
        vel: vec![SVector::zeros(); n],
        mass: vec![0.0; n],
        rho: rows.iter().map(|r| r[rho].parse().unwrap()).collect(),
        u: vec![0.0; n],
        material: vec![0; n],
        body: vec![0; n],
        frozen: vec![false; n],
        fields: (),
    }
}

#[test]
fn sod_final_snapshot_matches_exact_solution() {
    let dir = tempfile::tempdir().unwrap();
    shatter_ok(&[
        "run",
        repo("scenarios/validation/sod.toml").to_str().unwrap(),
        "--out",
        dir.path().to_str().unwrap(),
        "-q",
    ]);
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("run.json")).unwrap())
            .unwrap();
    assert_eq!(run["status"], "finished");
    assert!(run["n_particles"].as_u64().unwrap() <= 2000);
    assert!(run["smoothing_length_m"].as_f64().unwrap() > 0.0);
    let last = dir.path().join("snapshots/000010.csv");
    let (header, _) = csv(&last);
    assert_eq!(header.join(","), "id,x,y,z,vx,vy,vz,mass,rho,p,u,material");
    let s = read_snapshot(&last);
    let exact = riemann_for(1.4, (1.0, 0.0, 1.0), (0.125, 0.0, 0.1)).unwrap();
    let r = shock_tube_report(&s, &exact, 0.5, 0.2, [0.1, 0.9]);
    eprintln!("{r:?}");
    assert!(r.l1_density <= 0.01, "L1 {}", r.l1_density);
    // Each wave within 4 particle spacings of the sparse side (4.5e-3 m each).
    for (what, e) in [
        ("rarefaction head", r.rarefaction_head_error_m),
        ("rarefaction tail", r.rarefaction_tail_error_m),
        ("rarefaction fan", r.rarefaction_fan_error_m),
        ("contact", r.contact_error_m),
        ("shock", r.shock_error_m),
    ] {
        let e = e.unwrap_or_else(|| panic!("Sod has a {what}"));
        assert!(e.abs() <= 0.005, "{what} off by {e} m");
    }
}

#[test]
fn sod_conserves_energy() {
    let (s, m) = scenario("scenarios/validation/sod.toml", &[]);
    let e = shatter::run::evolve::<1>(&s, &m).unwrap();
    // The frozen walls do no work, so total energy is conserved up to the
    // time-integration error.
    let drift =
        (e.final_budget.e_tot_j() - e.initial_budget.e_tot_j()) / e.initial_budget.e_tot_j();
    assert!(drift.abs() < 1e-5, "energy drift {drift}");
}

#[test]
fn rk2_meets_the_same_bound() {
    let (s, m) = scenario("scenarios/validation/sod.toml", &["time.integrator=rk2"]);
    let e = shatter::run::evolve::<1>(&s, &m).unwrap();
    let exact = riemann_for(1.4, (1.0, 0.0, 1.0), (0.125, 0.0, 0.1)).unwrap();
    let r = shock_tube_report(&e.state, &exact, 0.5, 0.2, [0.1, 0.9]);
    assert!(r.l1_density <= 0.01, "L1 {}", r.l1_density);
    for e in [
        r.rarefaction_head_error_m,
        r.rarefaction_tail_error_m,
        r.rarefaction_fan_error_m,
        r.contact_error_m,
        r.shock_error_m,
    ] {
        assert!(e.is_some_and(|e| e.abs() <= 0.005), "{r:?}");
    }
}

/// A contact discontinuity at rest, with the particle mass jumping by 8
/// across it (`scenarios/validation/contact.toml`, equal spacing, `h` = 2
/// spacings): the exact solution is the initial state, so whatever moves is
/// the scheme's error at a mass jump, the kind the paper's target has at its
/// basalt/ice interface (2.9:1). The two particles at the jump settle at
/// pressures 0.64 and 1.08 (at every resolution) and send out a sound pulse
/// as they do; the density error and the pulse shrink as the particles grow
/// in number, and the contact stays put. Measured at t = 0.2, 500 and 1000
/// particles: L1 1.15e-3 and 5.8e-4, the fastest particle at 0.081 and
/// 0.055 of the dense side's sound speed, the contact 45 and 35 um off
/// (docs/validation.md, with 250 to 4000 particles).
#[test]
fn a_stationary_contact_with_an_eightfold_mass_jump_stays_put_and_converges() {
    let exact = riemann_for(1.4, (1.0, 0.0, 1.0), (0.125, 0.0, 1.0)).unwrap();
    assert_eq!(exact.v_star, 0.0);
    let c_dense = 1.4f64.sqrt();
    let at = |n: usize| {
        let (s, m) = scenario(
            "scenarios/validation/contact.toml",
            &[&format!("setup.particles={n}")],
        );
        let e = shatter::run::evolve::<1>(&s, &m).unwrap();
        let (lo, hi) = e
            .state
            .mass
            .iter()
            .fold((f64::MAX, 0.0f64), |(lo, hi), &m| (lo.min(m), hi.max(m)));
        assert!((hi / lo - 8.0).abs() < 1e-9, "mass ratio {}", hi / lo);
        let r = shock_tube_report(&e.state, &exact, 0.5, e.t_s, [0.1, 0.9]);
        let v_max = e.state.vel.iter().map(|v| v[0].abs()).fold(0.0, f64::max);
        eprintln!("{n} particles: {r:?}, max |v| / c = {}", v_max / c_dense);
        assert!(r.rarefaction_head_error_m.is_none() && r.shock_error_m.is_none());
        let contact = r.contact_error_m.expect("the contact is a wave");
        // Within a tenth of a spacing.
        assert!(
            contact.abs() <= 0.1 / n as f64,
            "{n}: contact off by {contact} m"
        );
        (r.l1_density, v_max / c_dense)
    };
    let (l1_coarse, v_coarse) = at(500);
    let (l1, v) = at(1000);
    assert!(l1 <= 1e-3, "L1 {l1}");
    assert!(
        l1_coarse / l1 >= 1.8,
        "L1 {l1_coarse} -> {l1}: not first order"
    );
    assert!(v <= 0.08, "max |v| / c {v}");
    assert!(
        v_coarse / v >= 1.3,
        "max |v| / c {v_coarse} -> {v}: the pulse does not shrink"
    );
}

/// Toro's test 1 (`scenarios/validation/toro1.toml`): Sod's states with the
/// left gas flowing in at 0.75, a sonic point in the rarefaction. The walls
/// move with their states, so the unbounded tube's exact solution holds
/// (fixed walls sent a rarefaction into the window: L1 0.105), and their
/// work, `(p_L v_L - p_R v_R) t` = 0.15, is the energy's only change. The
/// same problem seen from the left gas (every velocity less 0.75) must give
/// the same errors: SPH only sees relative velocities. Measured at 1000
/// particles: L1 0.0053; head -1.4, tail +1.8, contact +1.1, shock -3.8 mm
/// (docs/validation.md).
#[test]
fn toro_s_test_1_matches_in_the_lab_and_in_the_left_gas_s_frame() {
    let report = |over: &[&str]| validated("scenarios/validation/toro1.toml", over);
    let lab = report(&[]);
    let moving = report(&["setup.left.v_mps=0.0", "setup.right.v_mps=-0.75"]);
    eprintln!("{lab}\n{moving}");
    let f = field;
    assert!(f(&lab, "l1_density") <= 0.01, "{lab}");
    assert!((f(&lab, "wall_work_j") - 0.15).abs() < 1e-12, "{lab}");
    for k in WAVE_ERRORS {
        assert!(f(&lab, k).abs() <= 0.005, "{k}: {lab}");
        assert!(
            (f(&lab, k) - f(&moving, k)).abs() <= 1e-9,
            "{k}: {lab} against {moving}"
        );
    }
    assert!((f(&lab, "l1_density") - f(&moving, "l1_density")).abs() <= 1e-9);
    for r in [&lab, &moving] {
        assert!(f(r, "energy_drift_rel").abs() < 1e-5, "{r}");
    }
}

/// The continuity equation's density parts from the particles' own spacing
/// behind a shock by an amount the jump sets, not `h`, so Toro 1's shock
/// lags by the same 3.5 mm at every resolution; the kernel-sum density
/// (`sph.density = "summation"`) has the rate the energy equation uses and
/// converges (docs/validation.md, "Toro's test 1").
#[test]
fn toro_s_test_1_converges_with_the_summation_density() {
    let report = |density: &str, n: usize| {
        let over = [
            format!("sph.density={density}"),
            format!("setup.particles={n}"),
            "setup.boundary_particles=40".to_string(),
        ];
        let over: Vec<&str> = over.iter().map(String::as_str).collect();
        validated("scenarios/validation/toro1.toml", &over)
    };
    let f = field;
    let [sum1, sum2] = [1000, 2000].map(|n| report("summation", n));
    let cont2 = report("continuity", 2000);
    eprintln!("summation {sum1}\n{sum2}\ncontinuity {cont2}");
    for r in [&sum1, &sum2] {
        assert!(f(r, "shock_error_m").abs() <= 1e-3, "{r}");
        for k in [
            "rarefaction_head_error_m",
            "rarefaction_tail_error_m",
            "contact_error_m",
        ] {
            assert!(f(r, k).abs() <= 0.0025, "{k}: {r}");
        }
        assert!(f(r, "energy_drift_rel").abs() < 1e-5, "{r}");
    }
    // The fan's worst level converges too:
    // 2.6 and 1.4 mm.
    let fan = |r: &serde_json::Value| f(r, "rarefaction_fan_error_m").abs();
    assert!(fan(&sum2) <= 0.7 * fan(&sum1), "{sum1}\n{sum2}");
    // First order in the spacing, and below half of continuity's L1.
    assert!(f(&sum1, "l1_density") <= 2.5e-3, "{sum1}");
    assert!(
        f(&sum2, "l1_density") <= 0.6 * f(&sum1, "l1_density"),
        "{sum1}\n{sum2}"
    );
    assert!(
        f(&sum2, "l1_density") <= 0.5 * f(&cont2, "l1_density"),
        "{sum2}\n{cont2}"
    );
    assert!(
        f(&sum2, "shock_error_m").abs() <= f(&cont2, "shock_error_m").abs() / 3.0,
        "{sum2}\n{cont2}"
    );
}

/// The mean relative errors of density and pressure (gamma = 1.4) over the
/// inner halves of the two star plateaus, left and right of the contact,
/// of `path` with the overrides `over` against `exact` (diaphragm at `x0`,
/// at `t_s`, the scene's end).
fn star_plateaus(
    path: &str,
    over: &[&str],
    exact: &shatter::analytic::riemann::RiemannSolution,
    x0: f64,
    t_s: f64,
) -> [[f64; 2]; 2] {
    let (s, m) = scenario(path, over);
    let e = shatter::run::evolve::<1>(&s, &m).unwrap();
    let waves = exact.waves(x0, t_s);
    let plateau = |a: f64, b: f64, rho_exact: f64| {
        let (lo, hi) = (a + 0.25 * (b - a), b - 0.25 * (b - a));
        let inside: Vec<usize> = (0..e.state.len())
            .filter(|&i| !e.state.frozen[i] && (lo..hi).contains(&e.state.pos[i][0]))
            .collect();
        assert!(
            inside.len() > 100,
            "{} particles in [{lo}, {hi}]",
            inside.len()
        );
        let mean = |f: &dyn Fn(usize) -> f64| {
            inside.iter().map(|&i| f(i)).sum::<f64>() / inside.len() as f64
        };
        let rho = mean(&|i| e.state.rho[i]);
        let p = mean(&|i| 0.4 * e.state.rho[i] * e.state.u[i]);
        [rho / rho_exact - 1.0, p / exact.p_star - 1.0]
    };
    [
        plateau(waves.left_tail, waves.contact, exact.rho_star_left),
        plateau(waves.contact, waves.right_front, exact.rho_star_right),
    ]
}

/// The kernel sum's own lattice error, which the corrected gradient leaves:
/// under the fixed support (4 spacings of the left gas) Toro's test 3's
/// rarefied star state lies on a lattice of 4 rho* = 2.30 spacings per
/// support, where the cubic spline's kernel sum is 1.00100
/// (`shatter::analytic::lattice::kernel_sum_1d`), so its plateau reads
/// 0.100 % high at every resolution; the shocked state, at 24 spacings
/// (even: the spline's knots on the lattice), reads true. Measured, star
/// left and right, from the inner halves of their plateaus: +0.091 % and
/// -0.051 % at 1000 particles, +0.099 % and -0.004 % at 2000, +0.100 % and
/// -0.002 % at 4000.
#[test]
fn toro_s_test_3_star_plateaus_read_the_lattice_s_kernel_sum() {
    use shatter::analytic::lattice::kernel_sum_1d;
    use shatter::kernel::Kernel;
    let exact = riemann_for(1.4, (1.0, 0.0, 1000.0), (1.0, 0.0, 0.01)).unwrap();
    let [[rarefied, _], [shocked, _]] = star_plateaus(
        "scenarios/validation/toro3.toml",
        &["setup.particles=2000"],
        &exact,
        0.5,
        0.012,
    );
    let predicted = |rho_star: f64| kernel_sum_1d(Kernel::CubicSpline, 4.0 * rho_star) - 1.0;
    let (p_rarefied, p_shocked) = (
        predicted(exact.rho_star_left),
        predicted(exact.rho_star_right),
    );
    eprintln!(
        "star left {rarefied:+.3e} (predicted {p_rarefied:+.3e}), right {shocked:+.3e} (predicted {p_shocked:+.3e})"
    );
    assert!(p_rarefied > 9e-4 && p_shocked.abs() < 1e-12);
    for (measured, expected) in [(rarefied, p_rarefied), (shocked, p_shocked)] {
        assert!(
            (measured - expected).abs() < 2e-4,
            "{measured:+.3e} against {expected:+.3e}"
        );
    }
}

/// The standard pressure force carries the lattice sum `S` into the stress
/// it transmits (`shatter::analytic::lattice`), so a contact between
/// lattices of different spacings balances `p S`, not `p`. In Toro's test
/// 1 with the kernel sum the star states lie at 9.28 and 5.43 spacings per
/// support (the support is 2 spacings of the right gas), where `S` is
/// 0.99918 and 0.99607: the shocked side's pressure is predicted 0.313 %
/// above the rarefied side's, and measured 0.323 % above it (2000 and 4000
/// particles alike), the rarefied side within 0.001 % of the exact star
/// pressure. The corrected gradient transmits `p` itself: the two sides
/// within 0.009 %, a 37th of the standard's jump, and each density then
/// reads the kernel sum at its spacings: +0.006 and +0.014 % against the
/// predicted +0.003 and +0.016 %.
#[test]
fn a_contact_balances_the_lattice_s_pressure_unless_the_gradient_is_corrected() {
    use shatter::analytic::lattice::{kernel_sum_1d, lattice_sums_1d};
    use shatter::kernel::Kernel;
    let exact = riemann_for(1.4, (1.0, 0.75, 1.0), (0.125, 0.0, 0.1)).unwrap();
    let spacings = |rho: f64| 2.0 * rho / 0.125;
    let (left, right) = (
        spacings(exact.rho_star_left),
        spacings(exact.rho_star_right),
    );
    let s = |n: f64| lattice_sums_1d(Kernel::CubicSpline, n).s;
    let predicted_jump = s(left) / s(right) - 1.0;
    assert!(predicted_jump > 3e-3, "{predicted_jump}");
    let run = |gradient: &str| {
        let over = [
            "sph.density=summation".to_string(),
            format!("sph.pressure_gradient={gradient}"),
            "setup.particles=2000".to_string(),
            "setup.boundary_particles=40".to_string(),
        ];
        let over: Vec<&str> = over.iter().map(String::as_str).collect();
        star_plateaus("scenarios/validation/toro1.toml", &over, &exact, 0.3, 0.2)
    };
    let [[_, p_left], [_, p_right]] = run("standard");
    let jump = (1.0 + p_right) / (1.0 + p_left) - 1.0;
    eprintln!(
        "standard: left p {p_left:+.3e}, right {p_right:+.3e}; jump {jump:+.3e} against {predicted_jump:+.3e}"
    );
    assert!(p_left.abs() < 1e-4, "{p_left}");
    assert!(
        (jump - predicted_jump).abs() < 3e-4,
        "{jump} against {predicted_jump}"
    );
    let [[rho_left, p_left], [rho_right, p_right]] = run("corrected");
    eprintln!(
        "corrected: left rho {rho_left:+.3e} p {p_left:+.3e}, right rho {rho_right:+.3e} p {p_right:+.3e}"
    );
    let jump_corrected = (1.0 + p_right) / (1.0 + p_left) - 1.0;
    assert!(
        jump_corrected.abs() < 0.05 * predicted_jump,
        "{jump_corrected:+.3e} against the standard's {jump:+.3e}"
    );
    let reads = |n: f64| kernel_sum_1d(Kernel::CubicSpline, n) - 1.0;
    for (measured, n) in [(rho_left, left), (rho_right, right)] {
        assert!(
            (measured - reads(n)).abs() < 1e-4,
            "{measured:+.3e} against {:+.3e} at {n} spacings",
            reads(n)
        );
    }
}

/// Toro's test 3 (p 1000 against 0.01 at one density): a shock compressing
/// the gas nearly sixfold and a rarefaction expanding it 1.75 times under a
/// fixed support. The shipped scene takes the kernel-sum density (with the
/// continuity equation L1 stays at 0.13-0.16 at every resolution) and the
/// corrected pressure gradient: with the standard one the fan's states
/// travel at speeds set by how many of their spacings the support covers,
/// 60-64 mm off at every resolution. Measured at 1000 and 2000 particles:
/// L1 0.0143 and 0.0074; shock 0.20 and 0.09 mm, contact 0.24 and 0.12,
/// fan 4.9 and 3.6 mm; standard gradient fan 62 and 63 mm
/// (docs/validation.md, "Toro's test 3").
#[test]
fn toro_s_test_3_converges_with_the_corrected_gradient_and_the_kernel_sum() {
    let report = |over: &[&str]| validated("scenarios/validation/toro3.toml", over);
    let f = field;
    let shipped = [report(&[]), report(&["setup.particles=2000"])];
    let continuity = report(&["sph.density=continuity"]);
    let standard = report(&["sph.pressure_gradient=standard"]);
    eprintln!(
        "shipped {}\n{}\ncontinuity {continuity}\nstandard {standard}",
        shipped[0], shipped[1]
    );
    for r in &shipped {
        assert_eq!(r["waves_not_found"], serde_json::json!([]), "{r}");
        for (k, bound) in [
            ("contact_error_m", 1e-3),
            ("shock_error_m", 1e-3),
            ("rarefaction_head_error_m", 2e-3),
            ("rarefaction_tail_error_m", 5e-3),
            ("rarefaction_fan_error_m", 6e-3),
        ] {
            assert!(f(r, k).abs() <= bound, "{k}: {r}");
        }
        assert!(f(r, "energy_drift_rel").abs() < 1e-5, "{r}");
    }
    // First order in the spacing; the fan converges too.
    let [coarse, fine] = &shipped;
    assert!(f(coarse, "l1_density") <= 0.02, "{coarse}");
    assert!(
        f(fine, "l1_density") <= 0.6 * f(coarse, "l1_density"),
        "{coarse}\n{fine}"
    );
    let fan = |r: &serde_json::Value| f(r, "rarefaction_fan_error_m").abs();
    assert!(fan(fine) < fan(coarse), "{coarse}\n{fine}");
    assert!(
        f(coarse, "l1_density") <= 0.25 * f(&continuity, "l1_density"),
        "{coarse}\n{continuity}"
    );
    // The standard gradient's fan is off by a tenth of its 449 mm path.
    assert!(fan(&standard) >= 0.04, "{standard}");
}

/// Sod's tube on equally spaced particles with a support of 3 spacings
/// (the rarefied left gas then covers 1.3 of its spacings) is far off with
/// the standard gradient, the fan's tail 205 mm out; the corrected
/// gradient puts the waves right only with the kernel-sum density: with
/// the continuity equation it opens an expansion shock, the tail 58 mm
/// in. Measured at 1000 particles: L1 0.032, 0.018 and 0.0104
/// (docs/validation.md, "Equal spacing's Sod error is the kernel support").
#[test]
fn equal_spacing_sod_is_put_right_by_the_corrected_gradient_with_the_kernel_sum() {
    let report = |gradient: &str, density: &str| {
        let over = [
            "setup.lattice=equal_spacing".to_string(),
            "sph.h_over_spacing=3".to_string(),
            "setup.boundary_particles=12".to_string(),
            format!("sph.pressure_gradient={gradient}"),
            format!("sph.density={density}"),
        ];
        let over: Vec<&str> = over.iter().map(String::as_str).collect();
        validated("scenarios/validation/sod.toml", &over)
    };
    let f = field;
    let standard = report("standard", "continuity");
    let corrected_continuity = report("corrected", "continuity");
    let both = report("corrected", "summation");
    eprintln!(
        "standard {standard}\ncorrected, continuity {corrected_continuity}\ncorrected, summation {both}"
    );
    assert_eq!(both["waves_not_found"], serde_json::json!([]), "{both}");
    for k in WAVE_ERRORS {
        assert!(f(&both, k).abs() <= 8e-3, "{k}: {both}");
    }
    assert!(f(&both, "l1_density") <= 0.013, "{both}");
    assert!(f(&both, "energy_drift_rel").abs() < 1e-5, "{both}");
    assert!(f(&standard, "rarefaction_fan_error_m") >= 0.1, "{standard}");
    assert!(f(&standard, "l1_density") >= 0.025, "{standard}");
    // The expansion shock: the fan stops at rho 0.79 and drops to the star
    // state in one jump, 58 mm ahead of where its tail belongs.
    assert!(
        f(&corrected_continuity, "rarefaction_tail_error_m") <= -0.03,
        "{corrected_continuity}"
    );
}

/// A 1 % pressure step (p 1 against 0.99 at one density) sends sound both
/// ways. With the standard gradient its fronts travel at the lattice's
/// long-wave sound speed (`shatter::analytic::lattice`), not the gas's: 0.843
/// c at a support of 3 spacings and 1.052 c at 3.5 for the cubic spline;
/// with the corrected gradient at the gas's own. Measured at 1000
/// particles, the fronts' half-maximum of velocity from t = 0.1 to 0.2:
/// 0.847 c and 1.050 c (standard), 0.998 c and 0.998 c (corrected).
#[test]
fn sound_fronts_travel_at_the_lattice_s_sound_speed_unless_the_gradient_is_corrected() {
    use shatter::analytic::lattice::sound_speed_ratio_1d;
    use shatter::kernel::Kernel;
    let gamma: f64 = 1.4;
    // The mean of the two sides' sound speeds: one front runs into each.
    let c = 0.5 * ((gamma * 1.0).sqrt() + (gamma * 0.99).sqrt());
    let fronts = |spacings: f64, gradient: &str, t_s: f64| {
        let over = [
            "setup.lattice=equal_spacing".to_string(),
            "setup.boundary_particles=12".to_string(),
            "setup.right.rho_kgm3=1.0".to_string(),
            "setup.right.p_pa=0.99".to_string(),
            format!("sph.h_over_spacing={spacings}"),
            format!("sph.pressure_gradient={gradient}"),
            format!("time.t_end_s={t_s}"),
        ];
        let over: Vec<&str> = over.iter().map(String::as_str).collect();
        let (s, m) = scenario("scenarios/validation/sod.toml", &over);
        let e = shatter::run::evolve::<1>(&s, &m).unwrap();
        let mut v: Vec<(f64, f64)> = (0..e.state.len())
            .filter(|&i| !e.state.frozen[i])
            .map(|i| (e.state.pos[i][0], e.state.vel[i][0]))
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        // Half the velocity at the diaphragm, where both fronts have passed.
        let mid = v
            .iter()
            .min_by(|a, b| (a.0 - 0.5).abs().total_cmp(&(b.0 - 0.5).abs()));
        let half = 0.5 * mid.unwrap().1;
        let cross = |w: &[(f64, f64)]| {
            let f = (half - w[0].1) / (w[1].1 - w[0].1);
            w[0].0 + f * (w[1].0 - w[0].0)
        };
        let left = v
            .windows(2)
            .find(|w| w[0].1 < half && w[1].1 >= half)
            .map(cross);
        let right = v
            .windows(2)
            .rev()
            .find(|w| w[0].1 >= half && w[1].1 < half)
            .map(cross);
        (left.unwrap(), right.unwrap())
    };
    for spacings in [3.0, 3.5] {
        let predicted = sound_speed_ratio_1d(Kernel::CubicSpline, spacings, 1.0 / gamma);
        for (gradient, expected) in [("standard", predicted), ("corrected", 1.0)] {
            let (l1, r1) = fronts(spacings, gradient, 0.1);
            let (l2, r2) = fronts(spacings, gradient, 0.2);
            let speed = 0.5 * ((r2 - r1) + (l1 - l2)) / 0.1;
            eprintln!(
                "{spacings} spacings, {gradient}: {:.4} c, expected {expected:.4} c",
                speed / c
            );
            assert!(
                (speed / c / expected - 1.0).abs() < 0.01,
                "{spacings} spacings, {gradient}: {} c against {expected}",
                speed / c
            );
        }
    }
}

/// Every wave's error in a shock-tube report, the fan's worst level included.
const WAVE_ERRORS: [&str; 5] = [
    "rarefaction_head_error_m",
    "rarefaction_tail_error_m",
    "rarefaction_fan_error_m",
    "contact_error_m",
    "shock_error_m",
];

/// `shatter validate`'s report of `path` with the overrides `over`.
fn validated(path: &str, over: &[&str]) -> serde_json::Value {
    let (s, m) = scenario(path, over);
    shatter::validation::validate_scene(&s, &m).unwrap()
}

/// The number under `k` in a report.
fn field(v: &serde_json::Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("{k}: {v}"))
}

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
    for k in [
        "rarefaction_head_error_m",
        "rarefaction_tail_error_m",
        "contact_error_m",
        "shock_error_m",
    ] {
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

/// Toro's test 3 (p 1000 against 0.01 at one density): a shock compressing
/// the gas nearly sixfold. With the kernel-sum density the shock and the
/// contact converge; with the continuity equation L1 stays at 0.13-0.16 at
/// every resolution. The rarefaction's ends lag by a fixed 12 mm (head) and
/// 4-8 mm (tail) at this support of 4 spacings, as the support's lattice
/// effect predicts (docs/validation.md, "Toro's test 3"): bounded, not
/// claimed to converge.
#[test]
fn toro_s_test_3_s_shock_and_contact_converge_with_the_summation_density() {
    let report = |over: &[&str]| validated("scenarios/validation/toro3.toml", over);
    let f = field;
    let sum = [report(&[]), report(&["setup.particles=2000"])];
    let cont = report(&["sph.density=continuity"]);
    eprintln!("summation {}\n{}\ncontinuity {cont}", sum[0], sum[1]);
    for r in &sum {
        assert_eq!(r["waves_not_found"], serde_json::json!([]), "{r}");
        for k in ["contact_error_m", "shock_error_m"] {
            assert!(f(r, k).abs() <= 2e-3, "{k}: {r}");
        }
        for k in ["rarefaction_head_error_m", "rarefaction_tail_error_m"] {
            assert!(f(r, k).abs() <= 0.015, "{k}: {r}");
        }
        assert!(f(r, "energy_drift_rel").abs() < 1e-5, "{r}");
    }
    assert!(f(&sum[0], "l1_density") <= 0.03, "{}", sum[0]);
    assert!(
        f(&sum[1], "l1_density") < f(&sum[0], "l1_density"),
        "{}\n{}",
        sum[0],
        sum[1]
    );
    assert!(
        f(&sum[0], "l1_density") <= 0.2 * f(&cont, "l1_density"),
        "{}\n{cont}",
        sum[0]
    );
}

/// `shatter validate`'s report of `path` with the overrides `over`.
fn validated(path: &str, over: &[&str]) -> serde_json::Value {
    let (s, m) = scenario(path, over);
    shatter::validation::validate_scene(&s, &m).unwrap()
}

/// The number under `k` in a report.
fn field(v: &serde_json::Value, k: &str) -> f64 {
    v[k].as_f64().unwrap_or_else(|| panic!("{k}: {v}"))
}

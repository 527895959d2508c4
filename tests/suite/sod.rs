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

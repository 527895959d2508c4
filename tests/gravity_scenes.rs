//! Self-gravity in SPH scenes: a uniform sphere's binding energy, and two
//! bodies falling together at the speed energy conservation predicts.

mod common;
use common::*;
use shatter::bodies::{body_centre, in_contact};
use shatter::math::G_SI;

#[test]
fn uniform_sphere_binding_energy() {
    let (s, m) = scenario(
        "scenarios/validation/two_body_fall.toml",
        &[
            "setup.bodies=[{ material = \"basalt\", radius_m = 437.0e3 }]",
            "setup.particles=4000",
        ],
    );
    let sim = shatter::run::simulation::<3>(&s, &m).unwrap();
    let b = sim.budget();
    let mass: f64 = sim.state.mass.iter().sum();
    // Radius of a uniform sphere of the lattice's mass at its density.
    let r = (3.0 * mass / (4.0 * std::f64::consts::PI * 2700.0)).cbrt();
    let exact = -3.0 * G_SI * mass * mass / (5.0 * r);
    let rel = (b.e_grav_j - exact) / exact;
    eprintln!(
        "N = {}, E_grav = {:e} J, -3GM^2/5R = {exact:e} J, relative {rel:e}",
        sim.state.len(),
        b.e_grav_j
    );
    assert!(rel.abs() < 0.01, "binding energy off by {rel}");
}

#[test]
fn two_bodies_meet_at_the_energy_conserving_speed() {
    let (excess, evaluations) = two_body_fall(&[]);
    // Sub-stepped gravity (r-RESPA, 8 SPH steps per tree evaluation) meets
    // the same bounds with an eighth of the tree evaluations, and the same
    // excess over the energy-conserving speed at contact to 2e-4.
    let (excess8, evaluations8) = two_body_fall(&["gravity.substeps=8"]);
    eprintln!(
        "substeps 8: contact speed excess {:+.4} % against {:+.4} %, tree evaluations {evaluations8} against {evaluations}",
        100.0 * excess8,
        100.0 * excess
    );
    assert!(
        (excess8 - excess).abs() < 2e-4,
        "substeps 8: excess {excess8} against {excess}"
    );
    assert!(
        8 * evaluations8 < evaluations + 8 * 40,
        "substeps 8 evaluated the tree {evaluations8} times against {evaluations}"
    );
}

/// The two-body approach to contact with the given overrides; asserts the
/// energy-conservation bounds and returns the relative excess of the
/// contact speed over energy conservation and the number of tree
/// evaluations.
fn two_body_fall(overrides: &[&str]) -> (f64, u64) {
    let (s, m) = scenario("scenarios/validation/two_body_fall.toml", overrides);
    let mut sim = shatter::run::simulation::<3>(&s, &m).unwrap();
    let c0 = (
        body_centre(&sim.state, 0).unwrap(),
        body_centre(&sim.state, 1).unwrap(),
    );
    let r0 = (c0.1.position_m - c0.0.position_m).norm();
    let m_tot = c0.0.mass_kg + c0.1.mass_kg;
    let v0 = (c0.1.velocity_mps - c0.0.velocity_mps).norm();
    let e0 = sim.budget();
    let speed_check = |sim: &shatter::sim::Simulation<'_, 3, shatter::hydro::Hydro>| {
        let (a, b) = (
            body_centre(&sim.state, 0).unwrap(),
            body_centre(&sim.state, 1).unwrap(),
        );
        let r = (b.position_m - a.position_m).norm();
        let v = (b.velocity_mps - a.velocity_mps).norm();
        (
            r,
            v,
            (v0 * v0 + 2.0 * G_SI * m_tot * (1.0 / r - 1.0 / r0)).sqrt(),
        )
    };
    // Far apart (R/r < 0.2): point masses.
    // Velocities and potential are consistent between gravity intervals.
    while speed_check(&sim).0 > 0.5 * r0 || !sim.gravity_synchronised() {
        sim.step(f64::INFINITY).unwrap();
    }
    let (r_far, v_far, pred_far) = speed_check(&sim);
    eprintln!(
        "at r = {r_far:e} m: v = {v_far:.3} m/s, predicted {pred_far:.3} m/s ({:+.3} %)",
        100.0 * (v_far / pred_far - 1.0)
    );
    assert!(
        (v_far / pred_far - 1.0).abs() < 5e-4,
        "far: v = {v_far}, predicted {pred_far}"
    );
    while !in_contact(&sim.state, sim.neighbours(), 0, 1) {
        assert!(sim.t_s < s.time.t_end_s, "no contact by t = {} s", sim.t_s);
        sim.step(f64::INFINITY).unwrap();
    }
    while !sim.gravity_synchronised() {
        sim.step(f64::INFINITY).unwrap();
    }
    let (a, b) = (
        body_centre(&sim.state, 0).unwrap(),
        body_centre(&sim.state, 1).unwrap(),
    );
    let r = (b.position_m - a.position_m).norm();
    let v = (b.velocity_mps - a.velocity_mps).norm();
    let predicted = (v0 * v0 + 2.0 * G_SI * m_tot * (1.0 / r - 1.0 / r0)).sqrt();
    let e1 = sim.budget();
    let drift = (e1.e_tot_j() - e0.e_tot_j()) / e0.e_grav_j.abs();
    eprintln!(
        "contact at t = {:.1} s after {} steps: r = {r:e} m, v = {v:.2} m/s, predicted {predicted:.2} m/s ({:+.3} %), energy drift {drift:e} of |E_grav|",
        sim.t_s,
        sim.steps,
        100.0 * (v / predicted - 1.0)
    );
    // At contact the unrelaxed, strengthless bodies are tidally stretched and
    // attract a little more than point masses (docs/validation.md: +0.19 %
    // measured here; the excess scales with R/r and vanishes for small bodies).
    assert!(
        v >= predicted && v / predicted - 1.0 < 0.01,
        "v = {v}, predicted {predicted}"
    );
    // Momentum: the tree's forces are not exactly antisymmetric.
    let p: f64 = e1.momentum.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!(p < 1e-4 * m_tot * v, "net momentum {p:e}");
    assert!(drift.abs() < 0.01, "energy drift {drift}");
    (v / predicted - 1.0, sim.tree_evaluations())
}

//! Self-gravity in SPH scenes: a uniform sphere's binding energy, and two
//! bodies falling together at the speed energy conservation predicts.

use crate::common::*;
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
    let (excess, evaluations, drift) = two_body_fall(&[]);
    // Sub-stepped gravity (at most 32 SPH steps per tree evaluation, never
    // across an output) meets the same bounds with a tenth of the tree
    // evaluations: the same excess over the energy-conserving speed at
    // contact to 2e-4, and the same energy drift.
    let (excess32, evaluations32, drift32) = two_body_fall(&["gravity.substeps=32"]);
    eprintln!(
        "substeps 32: contact speed excess {:+.4} % against {:+.4} %, energy drift {drift32:.3e} against {drift:.3e}, tree evaluations {evaluations32} against {evaluations}",
        100.0 * excess32,
        100.0 * excess
    );
    assert!(
        (excess32 - excess).abs() < 2e-4,
        "substeps 32: excess {excess32} against {excess}"
    );
    // Third order in the gravity (`GravityHistory`): the energy drift of a
    // tree at every step, to a tenth of it.
    assert!(
        (drift32 - drift).abs() < 0.1 * drift.abs(),
        "substeps 32: energy drift {drift32:e} against {drift:e}"
    );
    assert!(
        10 * evaluations32 < evaluations,
        "substeps 32 evaluated the tree {evaluations32} times against {evaluations}"
    );
}

/// The two-body approach to contact with the given overrides; asserts the
/// energy-conservation bounds and returns the relative excess of the
/// contact speed over energy conservation, the number of tree evaluations
/// and the energy drift to contact as a fraction of |E_grav|.
fn two_body_fall(overrides: &[&str]) -> (f64, u64, f64) {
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
    // Both are looked at every 30 s of simulated time, as the paper looked
    // for contact (Sect. 4.1); sub-stepped gravity ends its intervals there.
    let every_s = 30.0;
    let to_next_output = |sim: &mut shatter::sim::Simulation<'_, 3, shatter::hydro::Hydro>| {
        let next = ((sim.t_s / every_s).round() + 1.0) * every_s;
        while next - sim.t_s > 1e-9 * next {
            sim.step(next - sim.t_s).unwrap();
        }
        sim.t_s = next;
        assert!(sim.gravity_synchronised());
    };
    // Far apart (R/r < 0.2): point masses.
    while speed_check(&sim).0 > 0.5 * r0 {
        to_next_output(&mut sim);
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
        to_next_output(&mut sim);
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
    (v / predicted - 1.0, sim.tree_evaluations(), drift)
}

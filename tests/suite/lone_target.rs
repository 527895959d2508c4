//! The paper's target alone for 2000 minutes in the hydro model stays one
//! body (scenarios/hard/lone_target.toml): finite state, momentum bounded by
//! the tree's accuracy, energy drift reported.

use crate::common::*;
use shatter::fragments::find_fragments;

#[test]
fn lone_target_stays_one_body_for_2000_minutes() {
    let (s, m) = scenario("scenarios/hard/lone_target.toml", &[]);
    let mut sim = shatter::run::simulation::<3>(&s, &m).unwrap();
    let e0 = sim.budget();
    let mass: f64 = sim.state.mass.iter().sum();
    while sim.t_s < s.time.t_end_s {
        sim.step(s.time.t_end_s - sim.t_s).unwrap();
    }
    let e1 = sim.budget();
    let (_, frags) = find_fragments(&sim.state, sim.neighbours(), m.len(), 1);
    let largest = frags[0].mass_kg / mass;
    let p: f64 = e1.momentum.iter().map(|x| x * x).sum::<f64>().sqrt();
    // Scale: the body's mass at its surface escape speed (sqrt(2GM/R) ~ 500 m/s).
    let v_esc = (2.0 * shatter::math::G_SI * mass / 509.1e3).sqrt();
    let drift = (e1.e_tot_j() - e0.e_tot_j()) / e0.e_grav_j.abs();
    let mean_rho = |name: &str| {
        let idx: Vec<usize> = (0..sim.state.len())
            .filter(|&i| m[sim.state.material[i] as usize].name == name)
            .collect();
        idx.iter().map(|&i| sim.state.rho[i]).sum::<f64>() / idx.len() as f64
    };
    eprintln!(
        "{} particles, {} steps: {} fragments, largest {:.5} of the mass; |p| / (M v_esc) = {:.2e}; energy drift {:.2e} of |E_grav|; mean rho basalt {:.0}, ice {:.0} kg/m^3",
        sim.state.len(),
        sim.steps,
        frags.len(),
        largest,
        p / (mass * v_esc),
        drift,
        mean_rho("basalt"),
        mean_rho("ice")
    );
    assert!(sim.state.first_non_finite().is_none());
    assert!(
        largest > 0.995,
        "the target came apart: largest fragment {largest}"
    );
    assert!(p < 1e-3 * mass * v_esc, "net momentum {p:e}");
    assert!(drift.abs() < 0.02, "energy drift {drift}");
}

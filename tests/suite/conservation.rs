//! Linear momentum is conserved to round-off by the pairwise-antisymmetric
//! forces; total energy drift is bounded (and reported).

use crate::common::*;

fn momentum_scale(e: &shatter::run::Evolved<3>) -> f64 {
    (0..e.state.len())
        .map(|i| e.state.mass[i] * e.state.vel[i].norm())
        .sum()
}

#[test]
fn off_centre_blast_conserves_momentum_to_round_off() {
    // An off-centre blast on a lattice: nothing symmetric cancels the forces.
    for integrator in ["leapfrog", "rk2"] {
        let (s, m) = scenario(
            "scenarios/validation/sedov.toml",
            &[
                "setup.particles_per_side=14",
                "setup.blast_center_m=[0.031, -0.017, 0.052]",
                "time.t_end_s=0.01",
                &format!("time.integrator={integrator}"),
            ],
        );
        let e = shatter::run::evolve::<3>(&s, &m).unwrap();
        let scale = momentum_scale(&e);
        assert!(scale > 0.0);
        let worst = e
            .final_budget
            .momentum
            .iter()
            .fold(0.0f64, |a, p| a.max(p.abs()));
        eprintln!("{integrator}: max |p_k| / sum m|v| = {:e}", worst / scale);
        for k in 0..3 {
            let p = e.final_budget.momentum[k];
            assert!(
                p.abs() <= 1e-13 * scale,
                "{integrator}: p[{k}] = {p:e} against sum m|v| = {scale:e}"
            );
        }
        let drift =
            (e.final_budget.e_tot_j() - e.initial_budget.e_tot_j()) / e.initial_budget.e_tot_j();
        eprintln!("{integrator}: energy drift {drift:e}, steps {}", e.steps);
        assert!(drift.abs() < 5e-3, "{integrator}: energy drift {drift}");
    }
}

//! Sedov-Taylor blast (3D, gamma = 5/3): the shock radius against the
//! similarity solution, at reduced resolution (24^3) to keep CI short.

mod common;
use common::*;
use shatter::analytic::sedov::SedovSolution;
use shatter::validation::sedov_report;

#[test]
fn shock_radius_matches_similarity_solution() {
    let (s, m) = scenario(
        "scenarios/validation/sedov.toml",
        &["setup.particles_per_side=24"],
    );
    let e = shatter::run::evolve::<3>(&s, &m).unwrap();
    let sol = SedovSolution::new(5.0 / 3.0, 20000);
    let dx = 1.0 / 24.0;
    let r = sedov_report(&e.state, &sol, 1.0, 1.0, e.t_s, 0.5 * dx);
    eprintln!("{r:?}");
    assert!(
        r.relative_error.abs() <= 0.04,
        "shock radius error {}",
        r.relative_error
    );
    // Peak lags the front by about half a kernel support, never more than h.
    let h = 2.4 * dx;
    assert!(r.shock_radius_exact_m - r.shock_radius_peak_m < h);
    let drift =
        (e.final_budget.e_tot_j() - e.initial_budget.e_tot_j()) / e.initial_budget.e_tot_j();
    assert!(drift.abs() < 2e-3, "energy drift {drift}");
}

//! Sedov-Taylor blast (3D, gamma = 5/3) at the shipped resolution (32^3):
//! the shock radius against the similarity solution.

use crate::common::*;
use shatter::analytic::sedov::SedovSolution;
use shatter::validation::sedov_report;

#[test]
fn shock_radius_matches_similarity_solution() {
    let (r, drift) = paper_blast();
    let dx = 1.0 / 32.0;
    let h = 2.4 * dx;
    eprintln!("{r:?}");
    // docs/validation.md: |error| <= 3 % for every resolution from 28^3 to
    // 40^3 (+3.3 %, -0.6 %, -2.9 %); coarser lattices overshoot (+5 % at 24^3).
    assert!(
        r.relative_error.abs() <= 0.03,
        "shock radius error {}",
        r.relative_error
    );
    // The density peak lags the front, by less than one kernel support.
    assert!(
        r.shock_radius_peak_m < r.shock_radius_exact_m
            && r.shock_radius_exact_m - r.shock_radius_peak_m < h
    );
    assert!(drift.abs() < 1e-3, "energy drift {drift}");
}

/// With the artificial conductivity (Price 2008) the blast's energy leaves
/// the particles that received it, and the shell as a whole (the fit of the
/// kernel-smoothed similarity profile) sits on the exact one and converges:
/// +2.7 % at 24^3, +2.0 % at 32^3, +0.9 % at 48^3, where the paper's scheme
/// lags by 5.1, 8.5 and 8.9 % (docs/validation.md).
#[test]
fn conduction_puts_the_blast_s_shell_on_the_similarity_solution() {
    let fit = |n: usize| {
        let side = format!("setup.particles_per_side={n}");
        let (r, drift) = blast(&["sph.conductivity_alpha=1.0", &side]);
        eprintln!("{n}^3: {r:?}");
        assert!(drift.abs() < 1e-3, "{n}^3: energy drift {drift}");
        r.fit_relative_error
    };
    let (coarse, fine) = (fit(24), fit(32));
    assert!(fine.abs() <= 0.03, "32^3: the shell {fine:+.4} off");
    assert!(
        fine.abs() < coarse.abs(),
        "no convergence: {coarse:+.4} at 24^3, {fine:+.4} at 32^3"
    );
}

/// With the velocity signal speed (Wadsley et al. 2008), the one
/// self-gravity allows, the conduction also lets the centre's energy out:
/// at 32^3 the shell sits within 1 % of the similarity solution (-0.46 %),
/// where the paper's scheme lags 8.5 %. It conducts only where the flow
/// converges or diverges across a kernel, which shrinks with the lattice,
/// so it does not converge as the pressure signal does: -0.9, -1.5 and
/// -2.7 % at 40^3, 48^3 and 64^3 (docs/validation.md).
#[test]
fn velocity_signal_conduction_lets_the_centre_s_energy_out() {
    let (paper, _) = paper_blast();
    let (r, drift) = blast(&[
        "sph.conductivity_alpha=1.0",
        "sph.conductivity_signal=velocity",
    ]);
    eprintln!("{r:?}");
    assert!(
        r.fit_relative_error.abs() <= 0.01,
        "the shell {:+.4} off",
        r.fit_relative_error
    );
    assert!(
        r.fit_relative_error.abs() < 0.2 * paper.fit_relative_error.abs(),
        "{:+.4} against the paper's scheme's {:+.4}",
        r.fit_relative_error,
        paper.fit_relative_error
    );
    assert!(drift.abs() < 1e-3, "energy drift {drift}");
}

/// The corrected pressure gradient keeps the blast's energy with either
/// density. Its gain is capped where the evacuated centre leaves a few
/// neighbours near the edge of a particle's support
/// (`shatter::correction::MAX_PRESSURE_CORRECTION_GAIN`); uncapped, the
/// energy drifted +1.1 % with the continuity equation and +70 % with the
/// kernel sum at 32^3. It also brings the shell closer than the paper's
/// scheme: -2.6 % and -1.7 % against -8.5 % (docs/validation.md).
#[test]
fn the_corrected_gradient_keeps_the_blast_s_energy() {
    let (paper, _) = paper_blast();
    for density in ["continuity", "summation"] {
        let (r, drift) = blast(&[
            "sph.pressure_gradient=corrected",
            &format!("sph.density={density}"),
        ]);
        eprintln!("{density}: {r:?}");
        assert!(drift.abs() < 1e-3, "{density}: energy drift {drift}");
        assert!(
            r.fit_relative_error.abs() <= 0.03
                && r.fit_relative_error.abs() < 0.5 * paper.fit_relative_error.abs(),
            "{density}: the shell {:+.4} off, the paper's scheme's {:+.4}",
            r.fit_relative_error,
            paper.fit_relative_error
        );
    }
}

/// The radius is measured around `setup.blast_center_m`: moving the blast
/// by one lattice spacing moves the particles' arrangement about it by
/// nothing, so the measured front stays where it was (16^3, the front well
/// inside the box either way).
#[test]
fn the_shock_radius_is_measured_around_the_blast_s_centre() {
    let measure = |centre: &str| blast(&["setup.particles_per_side=16", centre]).0;
    let centred = measure("setup.blast_center_m=[0.0, 0.0, 0.0]");
    let moved = measure("setup.blast_center_m=[0.0625, 0.0, 0.0]");
    let shift = (moved.shock_radius_measured_m - centred.shock_radius_measured_m).abs();
    assert!(
        shift < 1e-6 * centred.shock_radius_measured_m,
        "{centred:?} against {moved:?}"
    );
    assert_eq!(moved.shock_radius_peak_m, centred.shock_radius_peak_m);
}

/// The shipped Sedov scene (32^3, the paper's scheme), evolved once for
/// the tests that measure it or compare against it.
fn paper_blast() -> &'static (shatter::validation::SedovReport, f64) {
    static BLAST: std::sync::OnceLock<(shatter::validation::SedovReport, f64)> =
        std::sync::OnceLock::new();
    BLAST.get_or_init(|| blast(&[]))
}

/// The Sedov scene with the overrides `over`, evolved: its report and the
/// relative energy drift.
fn blast(over: &[&str]) -> (shatter::validation::SedovReport, f64) {
    let (s, m) = scenario("scenarios/validation/sedov.toml", over);
    let e = shatter::run::evolve::<3>(&s, &m).unwrap();
    let shatter::scenario::setup::Setup::Sedov(b) = &s.setup else {
        panic!("the Sedov scene has a Sedov set-up")
    };
    let h = shatter::run::smoothing_length_m(&s, &m);
    let sol = SedovSolution::new(5.0 / 3.0, 20000);
    let r = sedov_report(&e.state, &sol, b, e.t_s, s.sph.kernel, h);
    let drift =
        (e.final_budget.e_tot_j() - e.initial_budget.e_tot_j()) / e.initial_budget.e_tot_j();
    (r, drift)
}

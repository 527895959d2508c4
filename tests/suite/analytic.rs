//! The exact solutions against published numbers we did not compute.

use shatter::analytic::riemann::{Primitive, RiemannSolution, Wave};
use shatter::analytic::sedov::SedovSolution;

fn solve(l: (f64, f64, f64), r: (f64, f64, f64)) -> RiemannSolution {
    RiemannSolution::solve(
        1.4,
        Primitive {
            rho: l.0,
            v: l.1,
            p: l.2,
        },
        Primitive {
            rho: r.0,
            v: r.1,
            p: r.2,
        },
    )
    .unwrap()
}

#[test]
fn riemann_star_states_match_toro_table_4_3() {
    // Toro (2009), Table 4.3: p*, u*, rho*_L, rho*_R of his tests 1-5
    // (5-6 significant figures as printed).
    let cases = [
        (
            (1.0, 0.0, 1.0),
            (0.125, 0.0, 0.1),
            (0.30313, 0.92745, 0.42632, 0.26557),
        ),
        (
            (1.0, -2.0, 0.4),
            (1.0, 2.0, 0.4),
            (0.00189, 0.0, 0.02185, 0.02185),
        ),
        (
            (1.0, 0.0, 1000.0),
            (1.0, 0.0, 0.01),
            (460.894, 19.5975, 0.57506, 5.99924),
        ),
        (
            (1.0, 0.0, 0.01),
            (1.0, 0.0, 100.0),
            (46.0950, -6.19633, 5.99242, 0.57511),
        ),
        (
            (5.99924, 19.5975, 460.894),
            (5.99242, -6.19633, 46.0950),
            (1691.64, 8.68975, 14.2823, 31.0426),
        ),
    ];
    for (l, r, (p, u, rl, rr)) in cases {
        let s = solve(l, r);
        let close = |a: f64, b: f64, what: &str| {
            let tol = 5e-5 * b.abs().max(1e-3) + 6e-6;
            assert!(
                (a - b).abs() <= tol,
                "{what}: {a} vs Toro {b} for {l:?} {r:?}"
            );
        };
        close(s.p_star, p, "p*");
        close(s.v_star, u, "u*");
        close(s.rho_star_left, rl, "rho*L");
        close(s.rho_star_right, rr, "rho*R");
    }
}

#[test]
fn sod_wave_speeds() {
    let s = solve((1.0, 0.0, 1.0), (0.125, 0.0, 0.1));
    let w = s.waves(0.0, 1.0);
    // Rarefaction head at -c_L, shock at 1.75216 (Toro 2009, Sect. 4.3.3).
    assert!((w.left_head + 1.4f64.sqrt()).abs() < 1e-12);
    assert!((w.right_front - 1.75216).abs() < 1e-5);
    assert!((w.contact - 0.92745).abs() < 1e-5);
}

/// Which wave each side sends out, for Toro's Table 4.1 tests (tests 1 and
/// 3: a left rarefaction and a right shock; test 2: two rarefactions; test
/// 4: two shocks) and a contact at rest (neither side sends one).
#[test]
fn each_side_s_wave_is_named_by_its_star_pressure() {
    use Wave::*;
    for (l, r, left, right) in [
        ((1.0, 0.75, 1.0), (0.125, 0.0, 0.1), Rarefaction, Shock),
        ((1.0, -2.0, 0.4), (1.0, 2.0, 0.4), Rarefaction, Rarefaction),
        ((1.0, 0.0, 1000.0), (1.0, 0.0, 0.01), Rarefaction, Shock),
        (
            (5.99924, 19.5975, 460.894),
            (5.99242, -6.19633, 46.095),
            Shock,
            Shock,
        ),
        ((1.0, 0.0, 1.0), (0.125, 0.0, 1.0), None, None),
    ] {
        let s = solve(l, r);
        assert_eq!(
            (s.left_wave(), s.right_wave()),
            (left, right),
            "{l:?} {r:?}"
        );
    }
}

#[test]
fn sedov_constant_matches_the_literature() {
    // xi0 for a spherical blast: gamma = 5/3: 1.15167; gamma = 7/5: 1.03275
    // (Sedov 1959; Kamm & Timmes 2007, Table 1 gives alpha = 0.4936, 0.8510).
    for (gamma, xi0) in [(5.0 / 3.0, 1.15167), (1.4, 1.03275)] {
        let s = SedovSolution::new(gamma, 20000);
        assert!(
            (s.xi0 - xi0).abs() < 2e-4,
            "gamma {gamma}: xi0 {} vs {xi0}",
            s.xi0
        );
    }
}

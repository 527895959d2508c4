//! Tillotson EOS against an independent transcription of eqs. (7) and (8)
//! of Maindl et al. (2015), the materials against Table 1, the sound speed
//! against an isentropic finite difference, and `shatter eos`.

use crate::common::{shatter, shatter_ok};
use shatter::eos::{Domain, Eos, Tillotson};
use shatter::material::Material;

fn tillotson(name: &str) -> Tillotson {
    match Material::lookup(name, None).unwrap().eos {
        Eos::Tillotson(t) => t,
        other => panic!("{name} is not Tillotson: {other:?}"),
    }
}

/// Eqs. (7), (8) and the interpolation exactly as printed in the paper,
/// written out again here (parameters in the order of Table 1).
fn paper_pressure(t: &Tillotson, rho: f64, u: f64) -> f64 {
    let (rho0, a_cap, b_cap, e0, eiv, ecv) = (
        t.rho0_kgm3,
        t.bulk_a_pa,
        t.bulk_b_pa,
        t.e0_jkg,
        t.eiv_jkg,
        t.ecv_jkg,
    );
    let (a, b, alpha_t, beta_t) = (t.a, t.b, t.alpha, t.beta);
    let eta = rho / rho0;
    let mu_t = eta - 1.0;
    let eq7 =
        (a + b / (1.0 + u / (e0 * eta.powi(2)))) * rho * u + a_cap * mu_t + b_cap * mu_t.powi(2);
    let eq8 = a * rho * u
        + (b * rho * u / (1.0 + u / (e0 * eta.powi(2)))
            + a_cap * mu_t / (beta_t * (rho0 / rho - 1.0)).exp())
            * (-alpha_t * (rho0 / rho - 1.0).powi(2)).exp();
    if rho >= rho0 || u <= eiv {
        eq7
    } else if u >= ecv {
        eq8
    } else {
        ((u - eiv) * eq8 + (ecv - u) * eq7) / (ecv - eiv)
    }
}

const STATES: &[(f64, f64)] = &[
    // (rho / rho0, u / E_iv)
    (1.0, 0.0),
    (1.3, 0.1),
    (3.0, 0.5),
    (3.0, 50.0),
    (0.95, 0.2),
    (0.5, 0.9),
    (0.5, 1.5),
    (0.3, 2.5),
    (0.1, 10.0),
    (0.01, 100.0),
    (0.9, 3.0),
];

#[test]
fn materials_are_table_1() {
    let b = tillotson("basalt");
    assert_eq!(
        (
            b.rho0_kgm3,
            b.bulk_a_pa,
            b.bulk_b_pa,
            b.e0_jkg,
            b.eiv_jkg,
            b.ecv_jkg,
            b.a,
            b.b,
            b.alpha,
            b.beta
        ),
        (
            2700.0, 26.7e9, 26.7e9, 487e6, 4.72e6, 18.2e6, 0.5, 1.5, 5.0, 5.0
        )
    );
    let i = tillotson("ice");
    assert_eq!(
        (
            i.rho0_kgm3,
            i.bulk_a_pa,
            i.bulk_b_pa,
            i.e0_jkg,
            i.eiv_jkg,
            i.ecv_jkg,
            i.a,
            i.b,
            i.alpha,
            i.beta
        ),
        (
            917.0, 9.47e9, 9.47e9, 10e6, 0.773e6, 3.04e6, 0.3, 0.1, 10.0, 5.0
        )
    );
    let sb = Material::lookup("basalt", None).unwrap().strength.unwrap();
    assert_eq!(
        (
            sb.shear_modulus_pa,
            sb.yield_stress_pa,
            sb.weibull_m,
            sb.weibull_k_m3
        ),
        (22.7e9, 3.5e9, 16.0, 1e61)
    );
    let si = Material::lookup("ice", None).unwrap().strength.unwrap();
    assert_eq!(
        (
            si.shear_modulus_pa,
            si.yield_stress_pa,
            si.weibull_m,
            si.weibull_k_m3
        ),
        (2.8e9, 1e9, 9.1, 1e46)
    );
}

#[test]
fn pressure_agrees_with_eqs_7_and_8_to_rounding() {
    for name in ["basalt", "ice"] {
        let t = tillotson(name);
        for &(eta, ue) in STATES {
            let (rho, u) = (eta * t.rho0_kgm3, ue * t.eiv_jkg);
            let (p, _, _) = t.evaluate(rho, u);
            let want = paper_pressure(&t, rho, u);
            let scale = want.abs().max(1e-6 * t.bulk_a_pa);
            assert!(
                (p - want).abs() <= 1e-13 * scale,
                "{name} rho={rho} u={u}: {p} vs {want}"
            );
        }
    }
}

#[test]
fn domains_follow_melosh() {
    let t = tillotson("basalt");
    let r0 = t.rho0_kgm3;
    assert_eq!(t.domain(1.2 * r0, 100.0 * t.ecv_jkg), Domain::Compressed);
    assert_eq!(t.domain(0.9 * r0, 0.5 * t.eiv_jkg), Domain::ColdExpanded);
    assert_eq!(
        t.domain(0.9 * r0, 0.5 * (t.eiv_jkg + t.ecv_jkg)),
        Domain::Hybrid
    );
    assert_eq!(t.domain(0.9 * r0, 2.0 * t.ecv_jkg), Domain::Expanded);
}

#[test]
fn interpolation_is_continuous_at_both_ends() {
    let t = tillotson("ice");
    let rho = 0.7 * t.rho0_kgm3;
    for (u, branch) in [
        (t.eiv_jkg, t.eq7(rho, t.eiv_jkg).p),
        (t.ecv_jkg, t.eq8(rho, t.ecv_jkg).p),
    ] {
        let below = t.evaluate(rho, u * (1.0 - 1e-12)).0;
        let above = t.evaluate(rho, u * (1.0 + 1e-12)).0;
        for p in [below, above] {
            assert!(
                (p - branch).abs() <= 1e-9 * branch.abs().max(1.0),
                "{p} vs {branch}"
            );
        }
    }
}

#[test]
fn sound_speed_is_the_isentropic_derivative() {
    for name in ["basalt", "ice"] {
        let t = tillotson(name);
        for &(eta, ue) in STATES {
            let (rho, u) = (eta * t.rho0_kgm3, ue * t.eiv_jkg);
            let (p, c, _) = t.evaluate(rho, u);
            // Along an isentrope du = p / rho^2 drho.
            let d = 1e-6 * rho;
            let pp = t.evaluate(rho + d, u + p / (rho * rho) * d).0;
            let pm = t.evaluate(rho - d, u - p / (rho * rho) * d).0;
            let c2 = (pp - pm) / (2.0 * d);
            if c2.sqrt() > 1.01 * t.sound_speed_floor_mps {
                assert!(
                    (c - c2.sqrt()).abs() <= 1e-4 * c,
                    "{name} eta={eta} u/Eiv={ue}: c={c}, fd={}",
                    c2.sqrt()
                );
            } else {
                assert_eq!(
                    c, t.sound_speed_floor_mps,
                    "{name} eta={eta}: floor expected"
                );
            }
        }
    }
}

#[test]
fn hydro_model_carries_no_tension_below_the_cutoff() {
    let t = tillotson("basalt");
    let u = 1.0e3; // cold: the thermal term is negligible against A mu
    // Slightly expanded: tension kept (a body at rest holds together).
    let rho = 0.95 * t.rho0_kgm3;
    assert!(t.evaluate_strengthless(rho, u).0 < 0.0);
    // Far expanded and cold: eq. (7) gives tension, the hydro model none.
    let rho = 0.5 * t.rho0_kgm3;
    assert!(t.evaluate(rho, u).0 < 0.0);
    assert_eq!(t.evaluate_strengthless(rho, u).0, 0.0);
    assert_eq!(t.evaluate_strengthless(rho, u).1, t.sound_speed_floor_mps);
}

/// A cold state at a density so low that `eta^2` underflows: eq. (7) at
/// `u = 0` is `A mu + B mu^2` at every density, and printed NaN there
/// (`u / (E0 eta^2)` was 0/0).
#[test]
fn a_cold_state_at_vanishing_density_is_eq_7_s_limit_not_nan() {
    for name in ["basalt", "ice"] {
        let t = tillotson(name);
        for rho in [1e-320, 1e-310, 1e-200, 1e-3] {
            let mu = rho / t.rho0_kgm3 - 1.0;
            let (p, c, d) = t.evaluate(rho, 0.0);
            assert_eq!(d, Domain::ColdExpanded, "{name} at {rho:e}");
            assert_eq!(
                p,
                t.bulk_a_pa * mu + t.bulk_b_pa * mu * mu,
                "{name} at {rho:e}"
            );
            assert!(c.is_finite() && c > 0.0, "{name} at {rho:e}: c = {c}");
            assert_eq!(t.evaluate_strengthless(rho, 0.0).0, p.max(0.0), "{name}");
        }
        // Where eta^2 is still representable, the paper's form to rounding
        // (A mu and B mu^2 cancel to 4e-7 of either).
        let rho = 1e-3;
        let paper = paper_pressure(&t, rho, 0.0);
        assert!(
            (t.evaluate(rho, 0.0).0 - paper).abs() <= 1e-15 * t.bulk_a_pa,
            "{name}"
        );
    }
    let out = shatter_ok(&["eos", "basalt", "--rho", "1e-320", "--u", "0", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["domain"], "cold-expanded");
    assert_eq!(v["pressure_hydro_pa"], 0.0);
}

#[test]
fn cli_eos_json_agrees_with_the_paper() {
    let t = tillotson("basalt");
    let (rho, u) = (3000.0, 2.0e6);
    let out = shatter_ok(&[
        "eos",
        "basalt",
        "--rho-kgm3",
        "3000",
        "--u-jkg",
        "2e6",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let p = v["pressure_pa"].as_f64().unwrap();
    let want = paper_pressure(&t, rho, u);
    assert!((p - want).abs() <= 1e-13 * want.abs());
    assert_eq!(v["domain"], "compressed");
    assert!(v["sound_speed_mps"].as_f64().unwrap() > 3000.0);
    for (rho, u, domain) in [
        ("2000", "1e6", "cold-expanded"),
        ("2000", "1e7", "hybrid"),
        ("2000", "3e7", "expanded"),
    ] {
        let out = shatter_ok(&["eos", "basalt", "--rho", rho, "--u", u, "--json"]);
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["domain"], domain);
    }
}

#[test]
fn cli_eos_rejects_bad_input_with_exit_code_2() {
    for args in [
        vec!["eos", "granite", "--rho", "1", "--u", "1"],
        vec!["eos", "basalt", "--rho", "-5", "--u", "1"],
        vec!["eos", "basalt", "--rho", "0", "--u", "1"],
        vec!["eos", "/nonexistent/rock.toml", "--rho", "1", "--u", "1"],
        // Finite, but the pressure overflows: it printed inf (JSON: null).
        vec!["eos", "basalt", "--rho", "2700", "--u", "1e308", "--json"],
    ] {
        let out = shatter(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.starts_with("error: "), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // A negative density is ours to refuse, not taken for a flag.
    let out = shatter(&["eos", "basalt", "--rho-kgm3", "-5", "--u-jkg", "1"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--rho-kgm3 must be a positive finite density in kg/m^3, got -5"),
        "{err}"
    );
    // A negative energy printed the state at u = 0 as its own.
    let out = shatter(&["eos", "basalt", "--rho-kgm3", "2700", "--u-jkg", "-1"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--u-jkg must be a finite specific energy of at least 0 J/kg, got -1"),
        "{err}"
    );
    let out = shatter(&["eos", "basalt", "--rho", "1e308", "--u", "1"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("the pressure of basalt at rho = 1e308 kg/m^3, u = 1e0 J/kg is inf"),
        "{err}"
    );
}

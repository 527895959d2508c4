//! Inclined impacts of the paper's grid (Table 5) at the paper's resolution
//! (20,000 particles) in both models, the v0 = 1 and 1.5 km/s rows: the
//! impact angle and speed at contact against the paper's values, within the
//! uncertainty it states for the angle.
//!
//! The paper looked for contact in its 30 s snapshots (Sect. 4.1), so the
//! values compared are those at the first output time in contact
//! (`impact_at_output`); the first contact, up to 30 s earlier, is printed
//! beside them.
//!
//! Contact is detected at one smoothing length, so the angle depends on the
//! resolution: at 5000 particles (h = 113 km instead of 70 km) contact comes
//! earlier on the inward-bending orbit and the angle is smaller (hydro, v0 =
//! 1000 m/s, b0 = 437 km: 22.6 deg against the paper's 24). The test
//! therefore runs at 20k particles, about 170 s per case on one core (45
//! minutes for the sixteen), too long for CI:
//! `cargo test --release --test table5 -- --ignored --nocapture`
//! (`SHATTER_TABLE5_PARTICLES` sets another count, `SHATTER_TABLE5_ONLY=solid/1000/437`
//! runs one case; docs/validation.md has the measured angles).

mod common;
use common::*;
use shatter::model::Model;
use shatter::outcome::{ImpactWatch, escape_speed_mps};
use shatter::sim::Simulation;

fn impact(v0: f64, b0_km: f64, solid: bool) -> ImpactWatch {
    let (s, m) = scenario(
        "scenarios/maindl2015/base.toml",
        &[
            &format!("impact.v0_mps={v0}"),
            &format!("impact.b0_km={b0_km}"),
            &format!("setup.particles={}", particles()),
        ],
    );
    let every = s.time.output_interval_s;
    if solid {
        until_contact(shatter::run::solid_simulation::<3>(&s, &m).unwrap(), every)
    } else {
        until_contact(shatter::run::simulation::<3>(&s, &m).unwrap(), every)
    }
}

fn particles() -> usize {
    std::env::var("SHATTER_TABLE5_PARTICLES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20_000)
}

fn until_contact<M: Model<3>>(mut sim: Simulation<'_, 3, M>, every_s: f64) -> ImpactWatch {
    let mass: f64 = sim.state.mass.iter().sum();
    let v_esc = escape_speed_mps(mass, 946.0e3);
    shatter::run::until_contact(&mut sim, v_esc, every_s, 3.0e4)
        .unwrap()
        .expect("contact by 30,000 s")
}

/// (v0, b0 [km], model, paper alpha [deg], its stated uncertainty, paper
/// v_0,i [m/s]): the v0 = 1 and 1.5 km/s rows of Table 5 (b0 = 1892 km is a
/// fly-by there). The table states an uncertainty only for b0 = 819 and 946
/// km; it is the paper's `dalpha = (dr / r) tan(alpha)` with `dr / r = 0.05`
/// (Sect. 4.1) rounded, so where the table states none ([`None`]) the
/// formula itself is the bound ([`stated_uncertainty_deg`]).
const CASES: [(f64, f64, bool, f64, Option<f64>, f64); 16] = [
    (1000.0, 219.0, false, 12.0, None, 1094.0),
    (1000.0, 437.0, false, 24.0, None, 1095.0),
    (1000.0, 819.0, false, 48.0, Some(3.0), 1094.0),
    (1000.0, 946.0, false, 59.0, Some(5.0), 1092.0),
    (1000.0, 219.0, true, 12.0, None, 1095.0),
    (1000.0, 437.0, true, 25.0, None, 1096.0),
    (1000.0, 819.0, true, 50.0, Some(3.0), 1098.0),
    (1000.0, 946.0, true, 62.0, Some(5.0), 1095.0),
    (1500.0, 219.0, false, 12.0, None, 1566.0),
    (1500.0, 437.0, false, 25.0, None, 1565.0),
    (1500.0, 819.0, false, 51.0, Some(4.0), 1564.0),
    (1500.0, 946.0, false, 65.0, Some(6.0), 1564.0),
    (1500.0, 219.0, true, 12.0, None, 1566.0),
    (1500.0, 437.0, true, 25.0, None, 1566.0),
    (1500.0, 819.0, true, 53.0, Some(4.0), 1567.0),
    (1500.0, 946.0, true, 67.0, Some(7.0), 1567.0),
];

/// The angle's uncertainty [deg]: the table's where it states one, else the
/// paper's formula 0.05 tan(alpha) (in radians).
fn stated_uncertainty_deg(alpha_deg: f64, table: Option<f64>) -> f64 {
    table.unwrap_or_else(|| (0.05 * alpha_deg.to_radians().tan()).to_degrees())
}

#[test]
fn the_formula_reproduces_the_stated_uncertainties() {
    // Every uncertainty the table states is the formula's value rounded.
    for (_, _, _, alpha, table, _) in CASES {
        if let Some(d) = table {
            let f = stated_uncertainty_deg(alpha, None);
            assert!((f - d).abs() <= 0.5, "alpha {alpha}: {f} against {d}");
        }
    }
}

/// Every case is run and printed before the verdict, so one miss does not
/// hide the others.
#[test]
#[ignore = "20k particles, too long for CI; run with --ignored"]
fn inclined_impacts_match_table_5() {
    let mut misses = Vec::new();
    // `SHATTER_TABLE5_ONLY=solid/1000/437` runs one case, `/1500/` a row.
    let only = std::env::var("SHATTER_TABLE5_ONLY").ok();
    for (v0, b0, solid, alpha, table, v_paper) in CASES {
        let model = if solid { "solid" } else { "hydro" };
        if only
            .as_ref()
            .is_some_and(|o| !format!("{model}/{v0}/{b0}").contains(o.as_str()))
        {
            continue;
        }
        let d_alpha = stated_uncertainty_deg(alpha, table);
        let w = impact(v0, b0, solid);
        let (first, i) = (w.first.unwrap(), w.at_output.unwrap());
        eprintln!(
            "{model} v0 = {v0} m/s, b0 = {b0} km: alpha {:.2} deg (paper {alpha} +- {d_alpha:.2}), v {:.1} m/s (paper {v_paper}, {:+.2} %), b {:.1} km, r {:.0} km, t {:.0} s; first contact {:.0} s earlier: alpha {:.2} deg, v {:.1} m/s, r {:.0} km",
            i.angle_deg,
            i.speed_mps,
            100.0 * (i.speed_mps / v_paper - 1.0),
            i.b_km,
            i.r_km,
            i.t_s,
            i.t_s - first.t_s,
            first.angle_deg,
            first.speed_mps,
            first.r_km,
        );
        if (i.angle_deg - alpha).abs() > d_alpha {
            misses.push(format!(
                "{model} v0 = {v0}, b0 = {b0}: alpha {:.2} against {alpha} +- {d_alpha:.2}",
                i.angle_deg
            ));
        }
        if (i.speed_mps / v_paper - 1.0).abs() >= 0.02 {
            misses.push(format!(
                "{model} v0 = {v0}, b0 = {b0}: v {:.1} against {v_paper}",
                i.speed_mps
            ));
        }
    }
    assert!(misses.is_empty(), "{}", misses.join("; "));
}

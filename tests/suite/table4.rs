//! The paper's head-on scenes (Table 3, b0 = 0) in both models: the impact
//! speed at contact against Table 4. As the paper (Sect. 4.1), contact is
//! looked for at the 30 s output times (`impact_at_output`); the first
//! contact is printed beside it.
//!
//! All four rows run at 5000 particles; the two fast ones (1000 and 1500
//! m/s, the shortest approaches) also at the paper's resolution, 20k.
//! `SHATTER_TABLE4_PARTICLES=20000` runs all four rows at 20k (18 minutes
//! on 2 cores, too long for CI; docs/validation.md has the figures).

use crate::common::*;
use shatter::model::Model;
use shatter::outcome::escape_speed_mps;
use shatter::run::Approach;
use shatter::sim::Simulation;

/// Steps the paper's scene at `v0` until first contact; the impact speed.
fn impact_speed(v0: f64, solid: bool, particles: usize) -> f64 {
    let (s, m) = scenario(
        "scenarios/maindl2015/base.toml",
        &[
            &format!("impact.v0_mps={v0}"),
            "impact.b0_km=0",
            &format!("setup.particles={particles}"),
        ],
    );
    if solid {
        let sim = shatter::run::solid_simulation::<3>(&s, &m).unwrap();
        until_contact(sim, v0, s.time.output_interval_s)
    } else {
        let sim = shatter::run::simulation::<3>(&s, &m).unwrap();
        until_contact(sim, v0, s.time.output_interval_s)
    }
}

fn particles() -> usize {
    std::env::var("SHATTER_TABLE4_PARTICLES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5000)
}

fn until_contact<M: Model<3>>(mut sim: Simulation<'_, 3, M>, v0: f64, every_s: f64) -> f64 {
    let mass: f64 = sim.state.mass.iter().sum();
    // R_P + R_T = 946 km (eq. 12); v_esc only scales the reported ratio.
    let v_esc = escape_speed_mps(mass, 946.0e3);
    let Approach::Contact(w) =
        shatter::run::until_contact(&mut sim, v_esc, every_s, 3.0e4).unwrap()
    else {
        panic!("no contact by 30,000 s")
    };
    let (first, i) = (w.first.unwrap(), w.at_output.unwrap());
    eprintln!(
        "{} v0 = {v0} m/s: impact at t = {:.0} s, v = {:.1} m/s = {:.3} v_esc, angle {:.3} deg; first contact {:.0} s earlier at {:.1} m/s",
        sim.model.name(),
        i.t_s,
        i.speed_mps,
        i.speed_vesc,
        i.angle_deg,
        i.t_s - first.t_s,
        first.speed_mps,
    );
    assert!(i.angle_deg < 0.5, "head-on impact at {} deg", i.angle_deg);
    i.speed_mps
}

/// Table 4 at `particles`, the rows whose v0 is in `rows`: v0 -> v_0,i
/// [m/s] of the model; bounds as the issue states them.
fn check(solid: bool, particles: usize, rows: &[f64]) {
    let table = if solid {
        [
            (1000.0, 1096.0, 0.02),
            (1500.0, 1566.0, 0.02),
            (516.0, 685.0, 0.02),
            (231.0, 496.0, 0.03),
        ]
    } else {
        [
            (1000.0, 1096.0, 0.02),
            (1500.0, 1566.0, 0.02),
            (516.0, 679.0, 0.02),
            (231.0, 492.0, 0.03),
        ]
    };
    for (v0, paper, tol) in table.into_iter().filter(|row| rows.contains(&row.0)) {
        let v = impact_speed(v0, solid, particles);
        let rel = v / paper - 1.0;
        eprintln!(
            "  against Table 4: {v:.1} vs {paper} m/s ({:+.2} %)",
            100.0 * rel
        );
        assert!(rel.abs() <= tol, "v0 = {v0}: {v} m/s against {paper} m/s");
    }
}

const ALL_ROWS: [f64; 4] = [1000.0, 1500.0, 516.0, 231.0];

#[test]
fn head_on_impact_speeds_match_table_4_hydro() {
    check(false, particles(), &ALL_ROWS);
}

#[test]
fn head_on_impact_speeds_match_table_4_solid() {
    check(true, particles(), &ALL_ROWS);
}

/// The paper's resolution, 19,824 particles, for the rows whose approach
/// is short enough for CI (both rows about 3 minutes per model on one core).
#[test]
fn fast_head_on_impact_speeds_match_table_4_at_20k_hydro() {
    check(false, 20_000, &[1000.0, 1500.0]);
}

#[test]
fn fast_head_on_impact_speeds_match_table_4_at_20k_solid() {
    check(true, 20_000, &[1000.0, 1500.0]);
}

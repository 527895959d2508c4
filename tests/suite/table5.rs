//! Inclined impacts of the paper's grid (Table 5) at the paper's resolution
//! (20,000 particles) in both models, all seven rows of v0 and all five
//! columns of b0: the impact angle and speed at contact against the
//! paper's values, within the uncertainty its table states for the angle,
//! and a fly-by where the table has none ("-").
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
//! therefore runs at 20k particles, 1 to 8 min per case on one core (about
//! 4 h for the 70), too long for CI, which runs the paper's underlined
//! case (v0 = 1 km/s, b0 = 946 km) in both models; the whole table:
//! `cargo test --release --test suite table5:: -- --ignored --nocapture`
//! (`SHATTER_TABLE5_PARTICLES` sets another count; `SHATTER_TABLE5_ONLY`
//! picks cases by `model/v0/b0`, several comma-separated: `solid/1000/437`
//! one case, `/1500/` a row, `/1892` a column; `SHATTER_TABLE5_SET` adds
//! scenario overrides, e.g. `solid.damage=false`; `SHATTER_TABLE5_FOLLOW=N`
//! follows each contact N more output intervals and prints when the angle
//! reaches the paper's; docs/validation.md has the measured angles).

use crate::common::*;
use shatter::bodies::OrbitEnergy;
use shatter::model::Model;
use shatter::outcome::{ImpactRecord, detect_impact, escape_speed_mps};
use shatter::run::Approach;
use shatter::sim::Simulation;

/// One case: its approach, the followed contact, and the orbit of our
/// bodies at the start and at the output time in contact.
struct Case {
    got: Approach,
    after: Vec<ImpactRecord>,
    orbit: [OrbitEnergy; 2],
    v_esc_mps: f64,
}

fn approach(v0: f64, b0_km: f64, solid: bool) -> Case {
    let mut overrides = vec![
        format!("impact.v0_mps={v0}"),
        format!("impact.b0_km={b0_km}"),
        format!("setup.particles={}", particles()),
    ];
    // `SHATTER_TABLE5_SET`: further overrides (`solid.damage=false` runs the
    // table without brittle failure).
    overrides.extend(env_overrides("SHATTER_TABLE5_SET"));
    let overrides: Vec<&str> = overrides.iter().map(String::as_str).collect();
    let (s, m) = scenario("scenarios/maindl2015/base.toml", &overrides);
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

/// `SHATTER_TABLE5_FOLLOW`: output intervals to follow a contact for.
fn follow() -> usize {
    std::env::var("SHATTER_TABLE5_FOLLOW")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0)
}

/// The approach, and the centres' conditions at the [`follow`] output
/// times after the first one in contact (while the bodies still touch).
fn until_contact<M: Model<3>>(mut sim: Simulation<'_, 3, M>, every_s: f64) -> Case {
    let mass: f64 = sim.state.mass.iter().sum();
    let v_esc = escape_speed_mps(mass, 946.0e3);
    let start = sim.orbit_energy(0, 1).unwrap();
    let got = shatter::run::until_contact(&mut sim, v_esc, every_s, 3.0e4).unwrap();
    let there = sim.orbit_energy(0, 1).unwrap();
    let mut after = Vec::new();
    if matches!(got, Approach::Contact(_)) {
        for _ in 0..follow() {
            let t_s = sim.t_s + every_s;
            advance(&mut sim, t_s);
            match detect_impact(&sim.state, sim.neighbours(), t_s, v_esc) {
                Some(r) => after.push(r),
                None => break,
            }
        }
    }
    Case {
        got,
        after,
        orbit: [start, there],
        v_esc_mps: v_esc,
    }
}

/// The conditions when the angle first reaches `alpha_deg` on a followed
/// contact, linearly interpolated between output times.
fn when_angle_reaches(track: &[ImpactRecord], alpha_deg: f64) -> Option<ImpactRecord> {
    // Every field linearly, through the record's own array form.
    let at = |a: &ImpactRecord, b: &ImpactRecord, f: f64| {
        let (x, y) = (a.to_array(), b.to_array());
        ImpactRecord::from_array(std::array::from_fn(|k| x[k] + f * (y[k] - x[k])))
    };
    if track.first()?.angle_deg >= alpha_deg {
        return track.first().copied();
    }
    track.windows(2).find_map(|w| {
        let (a, b) = (&w[0], &w[1]);
        (a.angle_deg < alpha_deg && b.angle_deg >= alpha_deg)
            .then(|| {
                at(
                    a,
                    b,
                    (alpha_deg - a.angle_deg) / (b.angle_deg - a.angle_deg),
                )
            })
            .flatten()
    })
}

#[test]
fn the_angle_on_a_followed_contact_is_interpolated_between_outputs() {
    let rec = |t_s: f64, angle_deg: f64, speed_mps: f64| ImpactRecord {
        t_s,
        r_km: 1000.0 - t_s,
        speed_mps,
        speed_vesc: speed_mps / 516.0,
        angle_deg,
        b_km: 0.0,
    };
    let track = [
        rec(0.0, 9.5, 680.0),
        rec(30.0, 10.0, 684.0),
        rec(60.0, 11.0, 680.0),
    ];
    let hit = when_angle_reaches(&track, 10.5).unwrap();
    assert!((hit.t_s - 45.0).abs() < 1e-9 && (hit.speed_mps - 682.0).abs() < 1e-9);
    assert!((hit.r_km - 955.0).abs() < 1e-9);
    assert_eq!(when_angle_reaches(&track, 9.0).unwrap().t_s, 0.0);
    assert!(when_angle_reaches(&track, 12.0).is_none());
    assert!(when_angle_reaches(&[], 10.0).is_none());
}

/// What Table 5 holds for one case.
#[derive(Clone, Copy, Debug)]
enum Paper {
    /// alpha [deg], the uncertainty its cell states (where it states one),
    /// v_0,i [m/s].
    Contact(f64, Option<f64>, f64),
    /// "-": no collision.
    FlyBy,
}
use Paper::{Contact as C, FlyBy as F};

/// Table 5 by row: v0 [m/s], then per model (hydro, solid) the five
/// columns b0 = 219, 437, 819, 946, 1892 km.
const B0_KM: [f64; 5] = [219.0, 437.0, 819.0, 946.0, 1892.0];
const TABLE: [(f64, [[Paper; 5]; 2]); 7] = [
    (
        231.0,
        [
            [
                C(6.0, None, 490.0),
                C(11.0, None, 486.0),
                C(21.0, Some(1.0), 486.0),
                C(25.0, Some(1.0), 486.0),
                C(58.0, None, 488.0),
            ],
            [
                C(14.0, None, 435.0),
                C(23.0, None, 472.0),
                C(25.0, Some(1.0), 513.0),
                C(31.0, Some(2.0), 505.0),
                C(62.0, None, 509.0),
            ],
        ],
    ),
    (
        516.0,
        [
            [
                C(9.0, None, 677.0),
                C(19.0, None, 676.0),
                C(37.0, Some(2.0), 675.0),
                C(44.0, Some(3.0), 675.0),
                F,
            ],
            [
                C(11.0, None, 686.0),
                C(21.0, None, 680.0),
                C(40.0, Some(2.0), 682.0),
                C(48.0, Some(3.0), 681.0),
                F,
            ],
        ],
    ),
    (
        537.0,
        [
            [
                C(9.0, None, 691.0),
                C(19.0, None, 690.0),
                C(38.0, Some(2.0), 690.0),
                C(45.0, Some(3.0), 690.0),
                F,
            ],
            [
                C(11.0, None, 704.0),
                C(20.0, None, 699.0),
                C(40.0, Some(2.0), 697.0),
                C(48.0, Some(3.0), 694.0),
                F,
            ],
        ],
    ),
    (
        1000.0,
        [
            [
                C(12.0, None, 1094.0),
                C(24.0, None, 1095.0),
                C(48.0, Some(3.0), 1094.0),
                C(59.0, Some(5.0), 1092.0),
                F,
            ],
            [
                C(12.0, None, 1095.0),
                C(25.0, None, 1096.0),
                C(50.0, Some(3.0), 1098.0),
                C(62.0, Some(5.0), 1095.0),
                F,
            ],
        ],
    ),
    (
        1500.0,
        [
            [
                C(12.0, None, 1566.0),
                C(25.0, None, 1565.0),
                C(51.0, Some(4.0), 1564.0),
                C(65.0, Some(6.0), 1564.0),
                F,
            ],
            [
                C(12.0, None, 1566.0),
                C(25.0, None, 1566.0),
                C(53.0, Some(4.0), 1567.0),
                C(67.0, Some(7.0), 1567.0),
                F,
            ],
        ],
    ),
    (
        2000.0,
        [
            [
                C(13.0, None, 2049.0),
                C(27.0, None, 2050.0),
                C(55.0, Some(4.0), 2050.0),
                C(69.0, Some(7.0), 2049.0),
                F,
            ],
            [
                C(13.0, None, 2050.0),
                C(27.0, None, 2050.0),
                C(55.0, Some(4.0), 2049.0),
                C(72.0, Some(9.0), 2051.0),
                F,
            ],
        ],
    ),
    (
        3000.0,
        [
            [
                C(13.0, None, 3034.0),
                C(28.0, None, 3031.0),
                C(58.0, Some(5.0), 3034.0),
                C(72.0, Some(9.0), 3033.0),
                F,
            ],
            [
                C(13.0, None, 3033.0),
                C(28.0, None, 3031.0),
                C(58.0, Some(5.0), 3033.0),
                C(72.0, Some(9.0), 3033.0),
                F,
            ],
        ],
    ),
];

/// The uncertainty Table 5 states for the angle [deg]: its cell's where it
/// has one (b0 = 819 and 946 km), else its last row's for the column:
/// "dalpha <~ +-1 deg" under b0 = 219 and 437 km, "+-5 deg" under 1892 km.
fn stated_uncertainty_deg(b0_km: f64, cell: Option<f64>) -> f64 {
    cell.unwrap_or_else(|| match b0_km {
        219.0 | 437.0 => 1.0,
        1892.0 => 5.0,
        _ => panic!("Table 5 states an uncertainty in every cell of b0 = {b0_km} km"),
    })
}

/// R_P + R_T (eq. 12) and the paper's uncertainty of the measured centre
/// distance, dr = max(h / 2, v dt / 2) <~ 45 km (Sect. 4.1) [km].
const RADII_SUM_KM: f64 = 946.0;
const DR_KM: f64 = 45.0;

/// The centre distance at contact [km] that a Table 5 entry implies: the
/// orbital angular momentum per reduced mass b0 v0 is conserved on the
/// approach and equals r v sin(alpha) at contact (Fig. 1), so r = b0 v0 /
/// (v sin alpha); the largest r allowed by alpha rounded to a degree.
fn implied_distance_km(v0: f64, b0_km: f64, alpha_deg: f64, v_mps: f64) -> f64 {
    b0_km * v0 / (v_mps * (alpha_deg - 0.5).to_radians().sin())
}

/// Whether a Table 5 entry can be a first contact of two bodies that keep
/// their orbital angular momentum: its implied centre distance is at least
/// R_P + R_T - dr. An entry that is not is printed beside the measurement
/// but not compared with it; the measurement is held to the same rule.
fn is_first_contact(r_km: f64) -> bool {
    r_km >= RADII_SUM_KM - DR_KM
}

#[test]
fn the_table_s_uncertainties_are_the_formula_rounded() {
    // Every uncertainty a cell states is the paper's formula dalpha = (dr /
    // r) tan(alpha), dr / r = 0.05 (Sect. 4.1), rounded: a check on the
    // transcription of the table. (The column-wide "+-1 deg" of b0 = 437 km
    // is tighter than the formula there, 1.2-1.5 deg; the test holds the
    // measurement to the table.)
    for (_, models) in TABLE {
        for row in models {
            for (b0, p) in B0_KM.into_iter().zip(row) {
                if let C(alpha, cell, _) = p {
                    assert!(stated_uncertainty_deg(b0, cell) >= 1.0);
                    if let Some(d) = cell {
                        let f = (0.05 * alpha.to_radians().tan()).to_degrees();
                        assert!((f - d).abs() <= 0.5, "alpha {alpha}: {f} against {d}");
                    }
                }
            }
        }
    }
}

#[test]
fn four_solid_entries_at_231_mps_are_not_first_contacts() {
    // The rule is the paper's own numbers against each other, fixed before
    // any of those cases ran here: every entry passes it except the solid
    // model's at v0 = 231 m/s and b0 <= 946 km, whose implied centre
    // distances (500-890 km) put the bodies hundreds of km into each other.
    let mut failing = Vec::new();
    for (v0, models) in TABLE {
        for (m, row) in models.iter().enumerate() {
            for (b0, p) in B0_KM.iter().zip(row) {
                if let C(alpha, _, v) = *p {
                    let r = implied_distance_km(v0, *b0, alpha, v);
                    assert!(r > 0.0 && r < 1200.0, "{v0} {b0}: r = {r}");
                    if !is_first_contact(r) {
                        failing.push((v0, m, *b0));
                    }
                }
            }
        }
    }
    assert_eq!(
        failing,
        [219.0, 437.0, 819.0, 946.0].map(|b0| (231.0, 1, b0)),
        "entries whose implied contact distance is below R_P + R_T - dr"
    );
}

/// G (M_P + M_T) of the paper's bodies [m^3 s^-2] (Sect. 3: two Ceres
/// masses) and their start distance r0 = 5 (R_P + R_T) (Table 3) [km].
const GM_M3PS2: f64 = 6.6743e-11 * 2.0 * 9.43e20;
const R0_KM: f64 = 5.0 * RADII_SUM_KM;

/// The orbital energy per reduced mass the approach lost before contact,
/// in units of v_esc^2 / 2 = G (M_P + M_T) / (R_P + R_T): the two-body
/// speed of point masses at the centre distance r, v_c^2 = v0^2 + 2 G M
/// (1 / r - 1 / r0), against the speed v found there.
fn energy_lost_vesc2(v0: f64, r_km: f64, v_mps: f64) -> f64 {
    let vc2 = v0 * v0 + 2.0 * GM_M3PS2 * (1.0 / r_km - 1.0 / R0_KM) / 1e3;
    (vc2 - v_mps * v_mps) / (2.0 * GM_M3PS2 / (RADII_SUM_KM * 1e3))
}

/// The least energy loss a Table 5 entry needs ([`energy_lost_vesc2`] at
/// the centre distance its angle implies), over the box its rounding
/// allows (alpha +- 0.5 deg, v +- 0.5 m/s).
fn least_energy_lost_vesc2(v0: f64, b0_km: f64, alpha_deg: f64, v_mps: f64) -> f64 {
    let mut least = f64::INFINITY;
    for i in -5..=5 {
        for j in -5..=5 {
            let (a, v) = (alpha_deg + 0.1 * f64::from(i), v_mps + 0.1 * f64::from(j));
            let r_km = b0_km * v0 / (v * a.to_radians().sin());
            least = least.min(energy_lost_vesc2(v0, r_km, v));
        }
    }
    least
}

#[test]
fn slow_solid_entries_need_the_approach_to_lose_energy_no_hydro_entry_needs() {
    // The angle of an entry gives the centre distance (angular momentum),
    // its speed then the energy the approach lost (two-body energy). Up to
    // v0 = 1000 m/s, where the 30 s snapshots fall within 30 km of first
    // contact, this isolates the approach (faster, the snapshot lies up
    // to 90 km into contact, where pressure brakes the bodies). Every
    // hydro entry there is consistent with a loss under 0.5 % of v_esc^2
    // / 2, though the paper says the fluid loses more to tides than the
    // solid (Sect. 4.2). Eleven solid entries need more than 2 %: the four
    // at 231 m/s excluded above, five of the six cases that miss here (not
    // 231 m/s, b0 = 1892 km, whose speed misses), and the two at b0 = 946
    // km of 516 and 537 m/s, which pass within their +-3 deg. Our solid
    // bodies, counted the same way, lose 0.3-0.6 % on these approaches;
    // with their own masses and exact mutual potential the tides take
    // 0.06-0.34 % (docs/validation.md, "What the tides take").
    let mut hydro_most = f64::NEG_INFINITY;
    let mut solid_needing = Vec::new();
    for (v0, models) in TABLE.into_iter().filter(|(v0, _)| *v0 <= 1000.0) {
        for (m, row) in models.iter().enumerate() {
            for (b0, p) in B0_KM.into_iter().zip(row) {
                if let C(alpha, _, v) = *p {
                    let loss = least_energy_lost_vesc2(v0, b0, alpha, v);
                    eprintln!(
                        "{}/{v0}/{b0}: at least {:+.2} %",
                        ["hydro", "solid"][m],
                        100.0 * loss
                    );
                    if m == 0 {
                        hydro_most = hydro_most.max(loss);
                    } else if loss > 0.02 {
                        solid_needing.push((v0, b0));
                    }
                }
            }
        }
    }
    assert!(hydro_most < 0.005, "a hydro entry needs {hydro_most}");
    assert_eq!(
        solid_needing,
        [
            (231.0, 219.0),
            (231.0, 437.0),
            (231.0, 819.0),
            (231.0, 946.0),
            (516.0, 219.0),
            (516.0, 437.0),
            (516.0, 819.0),
            (516.0, 946.0),
            (537.0, 219.0),
            (537.0, 946.0),
            (1000.0, 437.0),
        ]
    );
}

/// The centre distance [km] at which two point masses from the start state
/// reach the speed `v_mps` without losing energy (the inverse of
/// [`energy_lost_vesc2`] at zero loss).
fn lossless_distance_km(v0: f64, v_mps: f64) -> f64 {
    1.0 / ((v_mps * v_mps - v0 * v0) / (2.0 * GM_M3PS2) + 1e-3 / R0_KM) / 1e3
}

#[test]
fn the_paper_s_solid_entry_at_516_mps_b0_219_km_disagrees_with_its_own_head_on_contact() {
    // Table 4's solid head-on speed at v0 = 516 m/s is 685 m/s; Table 5's
    // solid entry at b0 = 219 km is 11 deg at 686 m/s. The two orbits differ
    // only in angular momentum, so with the same tidal loss the same speed
    // means the same centre distance. Lossless, the speeds (+-0.5 m/s)
    // put both contacts at 975-985 km, touching ranges; the entry's angle
    // (+-0.5 deg) needs r <= 904 km, more than the paper's own dr = 45 km
    // below. So that entry's angle and speed are not one first contact of
    // the kind its head-on run shows (docs/validation.md, "The paper's own
    // head-on run says the same").
    const HEAD_ON_SOLID_516_MPS: f64 = 685.0;
    let (alpha, v) = match TABLE.iter().find(|(v0, _)| *v0 == 516.0) {
        Some((_, [_, solid])) => match solid[0] {
            C(alpha, _, v) => (alpha, v),
            _ => panic!("Table 5 has a contact at solid/516/219"),
        },
        None => panic!("Table 5 has a row v0 = 516 m/s"),
    };
    assert_eq!((alpha, v), (11.0, 686.0), "the transcription of the entry");
    let range = |v: f64| {
        (
            lossless_distance_km(516.0, v + 0.5),
            lossless_distance_km(516.0, v - 0.5),
        )
    };
    let (head_lo, head_hi) = range(HEAD_ON_SOLID_516_MPS);
    let (entry_lo, entry_hi) = range(v);
    eprintln!(
        "lossless contact: head-on {head_lo:.1}-{head_hi:.1} km, b0 = 219 km {entry_lo:.1}-{entry_hi:.1} km"
    );
    assert!(
        head_lo <= entry_hi && entry_lo <= head_hi,
        "the ranges overlap"
    );
    assert!((974.0..986.0).contains(&entry_lo) && (974.0..986.0).contains(&head_hi));
    let r_angle = implied_distance_km(516.0, 219.0, alpha, v);
    eprintln!("the angle needs r <= {r_angle:.1} km");
    assert!(r_angle < 905.0);
    assert!(entry_lo - r_angle > DR_KM, "more than dr apart");
}

/// Every case is run and printed before the verdict, so one miss does not
/// hide the others.
#[test]
#[ignore = "20k particles, hours: too long for CI; fails on six solid entries (docs/validation.md, Table 5); run with --ignored"]
fn inclined_impacts_match_table_5() {
    let mut misses = Vec::new();
    let only = std::env::var("SHATTER_TABLE5_ONLY").ok();
    for (v0, models) in TABLE {
        for (solid, row) in [false, true].into_iter().zip(models) {
            for (b0, paper) in B0_KM.into_iter().zip(row) {
                let model = if solid { "solid" } else { "hydro" };
                let name = format!("{model}/{v0}/{b0}");
                if only
                    .as_ref()
                    .is_some_and(|o| !o.split(',').any(|o| name.contains(o)))
                {
                    continue;
                }
                if let Some(miss) = compare(&name, v0, b0, paper, approach(v0, b0, solid)) {
                    misses.push(miss);
                }
            }
        }
    }
    assert!(misses.is_empty(), "{}", misses.join("; "));
}

/// The paper's underlined scenario (Table 5, v0 = 1 km/s, b0 = 946 km; its
/// Fig. 3, and the demo scene) in both models at the paper's resolution,
/// held to the same rule as the whole table: the one inclined case of the
/// table that CI runs (about 2 min per model on one core).
#[test]
fn the_underlined_scenario_matches_table_5_in_both_models() {
    let (v0, b0) = (1000.0, 946.0);
    let (_, models) = TABLE.into_iter().find(|(v, _)| *v == v0).unwrap();
    let column = B0_KM.into_iter().position(|b| b == b0).unwrap();
    let misses: Vec<String> = [false, true]
        .into_iter()
        .zip(models)
        .filter_map(|(solid, row)| {
            let model = if solid { "solid" } else { "hydro" };
            let name = format!("{model}/{v0}/{b0}");
            compare(&name, v0, b0, row[column], approach(v0, b0, solid))
        })
        .collect();
    assert!(misses.is_empty(), "{}", misses.join("; "));
}

/// Prints one case and returns what misses the paper, if anything.
fn compare(name: &str, v0: f64, b0: f64, paper: Paper, case: Case) -> Option<String> {
    let Case {
        got,
        after,
        orbit: [start, there],
        v_esc_mps,
    } = case;
    let w = match got {
        Approach::Contact(w) => w,
        Approach::FlyBy {
            t_s,
            closest_km,
            closest_t_s,
        } => {
            eprintln!(
                "{name}: fly-by (receding at {t_s:.0} s), closest centres {closest_km:.0} km at {closest_t_s:.0} s (paper: {paper:?})"
            );
            return matches!(paper, C(..))
                .then(|| format!("{name}: fly-by where the paper has {paper:?}"));
        }
        Approach::Undecided { t_s } => {
            return Some(format!("{name}: neither contact nor fly-by by {t_s:.0} s"));
        }
    };
    let (first, i) = (w.first.unwrap(), w.at_output.unwrap());
    let C(alpha, cell, v_paper) = paper else {
        eprintln!(
            "{name}: contact at {:.0} s, alpha {:.2} deg, v {:.1} m/s, r {:.0} km (paper: fly-by)",
            i.t_s, i.angle_deg, i.speed_mps, i.r_km
        );
        return Some(format!("{name}: contact where the paper has a fly-by"));
    };
    let d_alpha = stated_uncertainty_deg(b0, cell);
    let r_paper = implied_distance_km(v0, b0, alpha, v_paper);
    eprintln!(
        "{name}: alpha {:.2} deg (paper {alpha} +- {d_alpha}), v {:.1} m/s (paper {v_paper}, {:+.2} %), b {:.1} km, r {:.0} km (paper's <= {r_paper:.0}), energy lost {:.2} % of v_esc^2 / 2 (paper's >= {:.2} %), t {:.0} s; first contact {:.0} s earlier: alpha {:.2} deg, v {:.1} m/s, r {:.0} km",
        i.angle_deg,
        i.speed_mps,
        100.0 * (i.speed_mps / v_paper - 1.0),
        i.b_km,
        i.r_km,
        100.0 * energy_lost_vesc2(v0, i.r_km, i.speed_mps),
        100.0 * least_energy_lost_vesc2(v0, b0, alpha, v_paper),
        i.t_s,
        i.t_s - first.t_s,
        first.angle_deg,
        first.speed_mps,
        first.r_km,
    );
    // The same loss counted with our bodies' own masses (at 20k particles
    // 0.8 % below two Ceres masses, which the line above assumes, as it
    // must for the paper's entries), and with their exact mutual
    // potential, which also counts what the tides' deformation adds to the
    // attraction (both at the output time, so with up to 30 s of contact).
    let unit = 0.5 * v_esc_mps * v_esc_mps;
    eprintln!(
        "{name}: orbit energy lost by the output time, our bodies' masses: {:.2} % as point masses, {:.2} % with the exact mutual potential (attracting {:.2} % more than point masses)",
        100.0 * (start.point_mass_total_j_kg() - there.point_mass_total_j_kg()) / unit,
        100.0 * (start.total_j_kg() - there.total_j_kg()) / unit,
        100.0 * (there.mutual_j_kg / there.point_mass_j_kg - 1.0),
    );
    if follow() > 0 {
        let mut track = vec![i];
        track.extend_from_slice(&after);
        let last = track.last().unwrap();
        match when_angle_reaches(&track, alpha) {
            Some(a) => eprintln!(
                "{name}: followed, alpha reaches the paper's {alpha} deg {:.0} s after the first contact: v {:.1} m/s ({:+.2} % against the paper's), r {:.0} km",
                a.t_s - first.t_s,
                a.speed_mps,
                100.0 * (a.speed_mps / v_paper - 1.0),
                a.r_km
            ),
            None => eprintln!(
                "{name}: followed {:.0} s after the first contact, alpha stays below the paper's {alpha} deg (last {:.2} deg, v {:.1} m/s)",
                last.t_s - first.t_s,
                last.angle_deg,
                last.speed_mps
            ),
        }
    }
    if !is_first_contact(first.r_km) {
        return Some(format!("{name}: first contact at r = {:.0} km", first.r_km));
    }
    if !is_first_contact(r_paper) {
        eprintln!(
            "{name}: the paper's entry implies r = {r_paper:.0} km, not a first contact; not compared"
        );
        return None;
    }
    let mut miss = Vec::new();
    if (i.angle_deg - alpha).abs() > d_alpha {
        miss.push(format!(
            "alpha {:.2} against {alpha} +- {d_alpha}",
            i.angle_deg
        ));
    }
    if (i.speed_mps / v_paper - 1.0).abs() >= 0.02 {
        miss.push(format!("v {:.1} against {v_paper}", i.speed_mps));
    }
    (!miss.is_empty()).then(|| format!("{name}: {}", miss.join(", ")))
}

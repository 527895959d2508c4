//! Collision outcomes of the Table 3 grid against what Sect. 4.3 of the
//! paper says of them, at the workbench's resolution (2000 particles).
//!
//! The paper describes each grid row in words and numbers (merging or
//! hit-and-run, the survivors' mass fractions, when a bridge breaks and the
//! bodies merge, where water is lost). These tests run the cases whose
//! statement is sharp enough to test and hold our run to it; the whole grid
//! at 2000 particles, beside the paper's words, is in docs/validation.md
//! ("The grid's outcomes against Sect. 4.3").

use crate::common::*;

/// One output row of summary.csv: the fragment columns that Sect. 4.3 reads.
#[derive(Clone, Copy, Debug)]
struct Row {
    t_min: f64,
    n_frag: u32,
    m1: f64,
    m2: f64,
    water3: f64,
}

/// Runs the paper's scene at `v0_mps`, `b0_km` in `model` with 2000
/// particles to `t_end_min`; returns outcome.json and the summary rows.
fn run(model: &str, v0_mps: f64, b0_km: f64, t_end_min: f64) -> (serde_json::Value, Vec<Row>) {
    let root = tempfile::tempdir().unwrap();
    let out = root.path().join("D");
    let sets = [
        format!("run.model={model}"),
        format!("impact.v0_mps={v0_mps}"),
        format!("impact.b0_km={b0_km}"),
    ];
    let t_end = format!("{}", t_end_min * 60.0);
    let scene = repo("scenarios/maindl2015/base.toml");
    let mut args = vec![
        "run",
        scene.to_str().unwrap(),
        "--particles",
        "2000",
        "--t-end-s",
        &t_end,
        "--threads",
        "1",
        "--no-rrd",
        "-q",
        "--out",
        out.to_str().unwrap(),
    ];
    for s in &sets {
        args.extend(["--set", s.as_str()]);
    }
    shatter_ok(&args);
    let outcome: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("outcome.json")).unwrap()).unwrap();
    let (header, rows) = csv(&out.join("summary.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).expect(name);
    let (t, n, m1, m2, w3) = (
        col("t_s"),
        col("n_frag"),
        col("m1_frac"),
        col("m2_frac"),
        col("water3_frac"),
    );
    let rows = rows
        .iter()
        .map(|r| Row {
            t_min: r[t].parse::<f64>().unwrap() / 60.0,
            n_frag: r[n].parse().unwrap(),
            m1: r[m1].parse().unwrap(),
            m2: r[m2].parse().unwrap(),
            water3: r[w3].parse().unwrap(),
        })
        .collect();
    (outcome, rows)
}

/// Minutes of the first contact (outcome.json), or `None` for a fly-by.
fn contact_min(outcome: &serde_json::Value) -> Option<f64> {
    outcome["impact"]["t_s"].as_f64().map(|t| t / 60.0)
}

/// "Two main fragments of about half the total mass each": each of the two
/// largest holds 40-60 % of it.
fn two_halves(r: &Row) -> bool {
    (0.4..=0.6).contains(&r.m1) && (0.4..=0.6).contains(&r.m2)
}

/// The bridge of Sect. 4.3: the first output after contact with one body
/// (at least 90 % of the mass in the largest fragment), then the first
/// later output in [`two_halves`], when the bridge has broken. Returns the
/// contact time and both indices; fails the test if either never happens.
fn bridge_then_break(outcome: &serde_json::Value, rows: &[Row]) -> (f64, usize, usize) {
    let contact = contact_min(outcome).expect("the bodies touch");
    let bridge = rows
        .iter()
        .position(|r| r.t_min > contact && r.m1 >= 0.9)
        .expect("a bridge forms");
    let parted = bridge
        + rows[bridge..]
            .iter()
            .position(two_halves)
            .expect("the bridge breaks");
    (contact, bridge, parted)
}

/// The first output from which every later one holds at least 90 % of the
/// mass in the largest fragment (one body for good); fails the test if the
/// last output does not.
fn merged_for_good(rows: &[Row]) -> usize {
    let i = rows.iter().rposition(|r| r.m1 < 0.9).unwrap();
    assert!(i + 1 < rows.len(), "not merged at the end: {:?}", rows[i]);
    i + 1
}

/// Sect. 4.3, v_0,i = 1.32 v_esc, b0 = 819 km (hydro): "both models result
/// in a material bridge forming which breaks up [...] two main fragments of
/// about half the total mass each. At a time of roughly 500 minutes into
/// the simulation the two bodies merge [...] the resulting dumbbell-like
/// body rotates quickly and loses primarily water while approaching [...] a
/// mass of about 95 % M_tot. From about 1000 min into the simulation we also
/// observe a significantly increasing fragment count originating from
/// material loss"; Fig. 11: the water in the three largest falls to about
/// 82 %.
#[test]
fn at_1_32_v_esc_and_b0_819_km_the_fluid_bodies_part_then_merge_near_500_minutes() {
    let (outcome, rows) = run("hydro", 516.0, 819.0, 1300.0);
    // The bridge: one body soon after contact, that breaks into two halves
    // ...
    let (contact, bridge, first_parted) = bridge_then_break(&outcome, &rows);
    let last_parted = rows.iter().rposition(two_halves).unwrap();
    let (first_parted, last_parted) = (&rows[first_parted], &rows[last_parted]);
    // ... then one body for good.
    let merge = rows[merged_for_good(&rows)].t_min;
    eprintln!(
        "contact {contact:.1} min; bridge {:.1} min; two halves {:.1}-{:.1} min; merged from {merge:.1} min; end {:?}",
        rows[bridge].t_min,
        first_parted.t_min,
        last_parted.t_min,
        rows.last().unwrap()
    );
    assert!(last_parted.t_min < merge);
    // "Roughly 500 minutes": within 400-700.
    assert!((400.0..=700.0).contains(&merge), "merged from {merge} min");
    // The merged body loses mass, and more of its water than of its mass.
    let end = rows.last().unwrap();
    assert!((0.9..0.99).contains(&end.m1), "{end:?}");
    assert!(1.0 - end.water3 > 1.5 * (1.0 - end.m1), "{end:?}");
    // The fragment count rises from the mass loss only after about 1000 min.
    let shedding = rows
        .iter()
        .find(|r| r.t_min > merge && r.n_frag > 2)
        .expect("the merged body sheds mass");
    assert!((800.0..=1200.0).contains(&shedding.t_min), "{shedding:?}");
    assert_eq!(outcome["classification"], "merging");
}

/// Sect. 4.3, v_0,i = 1.35 v_esc, b0 = 819 km: the hydro case behaves as at
/// 1.32 v_esc (the bodies merge, with mass and water loss), but "the
/// resulting configuration is completely different in the solid model: the
/// bridge that forms right after the collision breaks apart and the two
/// bodies escape [...] This marks the onset of hit-and-run at alpha = 40
/// deg and v_0,i between 1.32 and 1.35 v_esc" (Fig. 9). The same scene, two
/// outcomes: material strength decides.
#[test]
fn at_1_35_v_esc_and_b0_819_km_the_fluid_bodies_merge_where_the_solid_ones_hit_and_run() {
    let (hydro, hydro_rows) = run("hydro", 537.0, 819.0, 1100.0);
    let (solid, solid_rows) = run("solid", 537.0, 819.0, 600.0);
    // Both form a bridge (one body) soon after contact, which breaks into
    // two halves.
    let mut parted = [0; 2];
    for (k, (outcome, rows)) in [(&hydro, &hydro_rows), (&solid, &solid_rows)]
        .into_iter()
        .enumerate()
    {
        let (contact, bridge, first_parted) = bridge_then_break(outcome, rows);
        parted[k] = first_parted;
        eprintln!(
            "{}: contact {contact:.1} min, bridge {:.1} min, parted {:.1} min, end {:?}",
            outcome["classification"],
            rows[bridge].t_min,
            rows[first_parted].t_min,
            rows.last().unwrap()
        );
    }
    // The fluid halves fall back together (at 834 min at this resolution;
    // the mass and water loss of the spinning body follows from about 1400
    // min, past this test's end): one body to the end.
    let merge = &hydro_rows[merged_for_good(&hydro_rows)];
    assert!(merge.t_min < 1000.0, "{merge:?}");
    assert_eq!(hydro["classification"], "merging");
    // The solid halves escape: from the break-up on, every output holds
    // two halves, and the run ends as hit-and-run.
    let bridge_back = solid_rows[parted[1]..].iter().find(|r| !two_halves(r));
    assert!(bridge_back.is_none(), "re-merged: {bridge_back:?}");
    assert_eq!(solid["classification"], "hit-and-run");
}

/// Sect. 4.3, v_0,i = 2.12 v_esc, head-on: "we still observe merging, but
/// in both models it involves some erosion shortly after the impact and
/// most of the eroded material being re-accreted by the one surviving
/// body. Erosion is more prominent in the solid model (>~ 10 % M_tot
/// initially, > 90 % M_tot in the survivor) than in the hydro case (<~ 5 %
/// M_tot initial fragmentation and almost 100 % M_tot in the survivor).
/// Also, the solid model predicts higher loss of water - less than 70 % of
/// the water remains in the surviving fragment as opposed to > 95 % in
/// hydro" (Fig. 11).
#[test]
fn at_2_12_v_esc_head_on_the_solid_bodies_erode_more_and_lose_more_water() {
    let (hydro, hydro_rows) = run("hydro", 1000.0, 0.0, 800.0);
    let (solid, solid_rows) = run("solid", 1000.0, 0.0, 800.0);
    // The least mass in the largest fragment after contact: the erosion
    // before re-accretion.
    let least = |outcome: &serde_json::Value, rows: &[Row]| {
        let contact = contact_min(outcome).expect("the bodies touch");
        rows.iter()
            .filter(|r| r.t_min > contact + 10.0)
            .map(|r| r.m1)
            .fold(f64::INFINITY, f64::min)
    };
    let (hydro_least, solid_least) = (least(&hydro, &hydro_rows), least(&solid, &solid_rows));
    let (hydro_end, solid_end) = (hydro_rows.last().unwrap(), solid_rows.last().unwrap());
    eprintln!(
        "least m1 after contact: hydro {hydro_least:.3}, solid {solid_least:.3}; end hydro {hydro_end:?}, solid {solid_end:?}"
    );
    // Solid: at least 10 % eroded at first, more than 90 % in the survivor
    // at the end, less than 70 % of the water kept.
    assert!(solid_least <= 0.9, "{solid_least}");
    assert!(solid_end.m1 > 0.9, "{solid_end:?}");
    assert!(solid_end.water3 < 0.7, "{solid_end:?}");
    // Hydro erodes less and keeps more water than solid.
    assert!(
        hydro_least > solid_least + 0.05,
        "{hydro_least} vs {solid_least}"
    );
    assert!(hydro_end.m1 > 0.9, "{hydro_end:?}");
    assert!(hydro_end.water3 > solid_end.water3 + 0.1, "{hydro_end:?}");
    for outcome in [&hydro, &solid] {
        assert_eq!(outcome["classification"], "merging");
    }
}

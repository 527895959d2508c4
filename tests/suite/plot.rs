//! `shatter plot` draws the paper's figure types (PNG) and xy projections
//! (SVG) of runs side by side; a folder without a run or snapshots is a
//! clear input error.

use crate::common::*;

/// The tension rod to 30 us (four snapshots) into `out`, with `extra` flags.
fn run_rod(out: &std::path::Path, extra: &[&str]) {
    let scene = repo("scenarios/validation/tension_rod.toml");
    let mut args = vec![
        "run",
        scene.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
        "--t-end-s",
        "3e-5",
    ];
    args.extend_from_slice(extra);
    shatter_ok(&args);
}

#[test]
fn plot_draws_the_chosen_snapshots() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("rod");
    run_rod(&run, &[]);
    let svg = dir.path().join("rod.svg");
    for color in ["material", "damage"] {
        shatter_ok(&[
            "plot",
            run.to_str().unwrap(),
            "--frames",
            "0,3",
            "--color",
            color,
            "--out",
            svg.to_str().unwrap(),
        ]);
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
        // Two panels, titled by their times from summary.csv.
        assert_eq!(text.matches("<rect x=").count(), 2);
        assert!(
            text.contains("t = 0.0000e0 s") && text.contains("t = 3.0000e-5 s"),
            "{text:.400}"
        );
        // 500 particles per panel, one dot each.
        assert_eq!(text.matches("h0").count(), 1000);
    }
    // A hydro run, whose damage the cases below ask for.
    let hydro = dir.path().join("rod-hydro");
    run_rod(&hydro, &["--set", "run.model=\"hydro\""]);
    // --color without the SVG view was ignored; a picture's name for the
    // figure folder made a folder of that name; an SVG into a missing
    // folder failed to write (exit 1) after drawing; a refused figure
    // folder was left behind, empty.
    let run = run.to_str().unwrap();
    let (empty, svg) = (dir.path().to_str().unwrap(), svg.to_str().unwrap());
    let png = dir.path().join("rod.png");
    let lost = dir.path().join("nowhere").join("rod.svg");
    let figs = dir.path().join("figs");
    let summary = dir.path().join("rod").join("summary.csv");
    let svg_of_nothing = dir.path().join("nothing.svg");
    for (args, says) in [
        // A folder that holds no run is an input error naming what is missing.
        (vec!["plot", empty], "summary.csv"),
        (
            vec![
                "plot",
                hydro.to_str().unwrap(),
                "--color",
                "damage",
                "--out",
                svg,
            ],
            // Damage of a hydro run: said why there is none.
            "a hydro run has no damage; --color damage is for solid runs",
        ),
        (
            vec!["plot", empty, "--out", svg_of_nothing.to_str().unwrap()],
            "no snapshots",
        ),
        (
            vec!["plot", run, "--frames", "99", "--out", svg],
            "no snapshot 000099.csv",
        ),
        (
            vec!["plot", run, "--frames", "3,0,3", "--out", svg],
            "--frames names snapshot 3 twice",
        ),
        (
            vec!["plot", run, "--out", lost.to_str().unwrap()],
            "no folder",
        ),
        (
            vec![
                "plot",
                run,
                "--frames",
                "99",
                "--out",
                figs.to_str().unwrap(),
            ],
            "no snapshot 000099.csv",
        ),
        (
            vec!["plot", run, "--out", summary.to_str().unwrap()],
            "a file is there, not a folder",
        ),
        (
            vec!["plot", run, "--color", "damage"],
            "--color colours the SVG view",
        ),
        (
            vec!["plot", run, "--out", png.to_str().unwrap()],
            "give a folder for the PNG figures",
        ),
    ] {
        let err = shatter(&args);
        let text = String::from_utf8_lossy(&err.stderr);
        assert_eq!(err.status.code(), Some(2), "{args:?}: {text}");
        assert!(text.contains(says), "{args:?}: {text}");
    }
    assert!(!png.exists(), "nothing named rod.png is made");
    assert!(!figs.exists(), "a refused plot leaves no folder");
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(path: &std::path::Path) -> (u32, u32) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n", "{} is a PNG", path.display());
    let be = |i: usize| u32::from_be_bytes(b[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

#[test]
fn plot_draws_the_paper_figures_of_a_hydro_and_a_solid_run_side_by_side() {
    let root = tempfile::tempdir().unwrap();
    let (h, s) = (root.path().join("hydro"), root.path().join("solid"));
    for (dir, model) in [(&h, "hydro"), (&s, "solid")] {
        shatter_ok(&[
            "run",
            "demo",
            "--out",
            dir.to_str().unwrap(),
            "-q",
            "--particles",
            "400",
            "--t-end-s",
            "1800",
            "--no-rrd",
            "--set",
            &format!("run.model={model}"),
        ]);
    }
    let figs = root.path().join("figs");
    let out = shatter_ok(&[
        "plot",
        h.to_str().unwrap(),
        s.to_str().unwrap(),
        "--out",
        figs.to_str().unwrap(),
    ]);
    let listed = String::from_utf8_lossy(&out.stdout);
    // Time series: one 640-pixel panel per run; damage only for the solid run.
    for (file, panels) in [
        ("fragments.png", 2),
        ("masses.png", 2),
        ("water.png", 2),
        ("damage.png", 1),
    ] {
        assert!(listed.contains(file), "{listed}");
        assert_eq!(png_size(&figs.join(file)), (640 * panels, 420), "{file}");
    }
    // xy projections: a row per run, four snapshots each; damage for solid.
    assert_eq!(png_size(&figs.join("xy.png")), (4 * 360, 2 * 380));
    assert_eq!(png_size(&figs.join("xy_damage.png")), (4 * 360, 380));
    // One run alone goes to its own figures folder.
    let out = shatter(&["plot", h.to_str().unwrap()]);
    assert!(out.status.success());
    assert_eq!(png_size(&h.join("figures/masses.png")), (640, 420));
    assert!(!h.join("figures/damage.png").exists());
}

/// A run's files changed since the run wrote them: a short summary row
/// panicked (index out of bounds); an empty summary drew only the xy view
/// and a header-only one empty axes, both with success; an unreadable
/// run.json labelled every panel `hydro: run`; an `inf` position drew the
/// panel at a scale of zero. Each is now refused naming the file and line.
/// A last row without its newline, as a live run leaves it, is left out.
#[test]
fn files_changed_since_the_run_are_refused_by_name() {
    let root = tempfile::tempdir().unwrap();
    let seed = root.path().join("seed");
    shatter_ok(&[
        "run",
        "demo",
        "--out",
        seed.to_str().unwrap(),
        "-q",
        "--particles",
        "300",
        "--t-end-s",
        "120",
        "--snapshots",
        "--no-rrd",
        "--set",
        "time.output_interval_s=30",
    ]);
    let summary = std::fs::read_to_string(seed.join("summary.csv")).unwrap();
    let header = summary.lines().next().unwrap().to_string();
    let snapshot = std::fs::read_to_string(seed.join("snapshots/000002.csv")).unwrap();
    let n_cols = header.split(',').count();
    assert_eq!(
        (header.split(',').nth(4), header.split(',').nth(16)),
        (Some("e_kin_j"), Some("m1_frac"))
    );
    let last_row = summary.lines().last().unwrap();
    let with_field = |row: &str, k: usize, v: &str| {
        let mut f: Vec<&str> = row.split(',').collect();
        f[k] = v;
        f.join(",")
    };
    let cases: Vec<(&str, String, String)> = vec![
        (
            "summary.csv",
            String::new(),
            "summary.csv: empty: no header line".into(),
        ),
        (
            "summary.csv",
            format!("{header}\n"),
            "summary.csv: no rows below the header".into(),
        ),
        (
            "summary.csv",
            format!("{}1,2,3\n", &summary),
            format!(
                "summary.csv: line {}: 3 columns, the header has {n_cols}",
                summary.lines().count() + 1
            ),
        ),
        (
            "summary.csv",
            "a,b\n1,2\n".into(),
            "summary.csv: line 1: no `t_s` column".into(),
        ),
        // An infinite value hung the figure (its axis's tick search never
        // ended); NaN drew nothing where the value was.
        (
            "summary.csv",
            format!("{}{}\n", &summary, with_field(last_row, 4, "inf")),
            format!(
                "summary.csv: line {}, column `e_kin_j`: inf is not a finite number",
                summary.lines().count() + 1
            ),
        ),
        (
            "summary.csv",
            format!("{}{}\n", &summary, with_field(last_row, 16, "NaN")),
            format!(
                "summary.csv: line {}, column `m1_frac`: NaN is not a finite number",
                summary.lines().count() + 1
            ),
        ),
        (
            "run.json",
            "{\"a\": 1}".into(),
            "run.json: no scenario.run.model".into(),
        ),
        ("run.json", "{".into(), "run.json: EOF while parsing".into()),
        (
            "snapshots/000002.csv",
            snapshot.lines().next().unwrap().to_string() + "\n",
            "000002.csv: no particles below the header".into(),
        ),
        (
            "snapshots/000002.csv",
            snapshot.replacen("\n0,", "\n0,inf", 1),
            "000002.csv: line 2: `x` is not a finite number: \"inf".into(),
        ),
    ];
    for (file, text, says) in cases {
        let run = root.path().join("run");
        let _ = std::fs::remove_dir_all(&run);
        copy_dir(&seed, &run);
        std::fs::write(run.join(file), &text).unwrap();
        let out = shatter(&["plot", run.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{file} {text:.60}: {err}");
        assert!(err.contains(&says), "{file}: `{says}` missing in: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!run.join("figures").exists(), "{file}: nothing drawn");
    }
    let run = root.path().join("run");
    let _ = std::fs::remove_dir_all(&run);
    copy_dir(&seed, &run);
    std::fs::write(run.join("summary.csv"), format!("{summary}30,0.5")).unwrap();
    shatter_ok(&["plot", run.to_str().unwrap()]);
}

fn copy_dir(from: &std::path::Path, to: &std::path::Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let dest = to.join(p.file_name().unwrap());
        if p.is_dir() {
            copy_dir(&p, &dest);
        } else {
            std::fs::copy(&p, &dest).unwrap();
        }
    }
}

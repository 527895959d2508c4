//! `shatter plot` draws the paper's figure types (PNG) and xy projections
//! (SVG) of runs side by side; a folder without a run or snapshots is a
//! clear input error.

use crate::common::*;

#[test]
fn plot_draws_the_chosen_snapshots() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("rod");
    shatter_ok(&[
        "run",
        repo("scenarios/validation/tension_rod.toml")
            .to_str()
            .unwrap(),
        "--out",
        run.to_str().unwrap(),
        "-q",
        "--t-end-s",
        "3e-5",
    ]);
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
    // A folder that holds no run is an input error naming what is missing.
    let err = shatter(&["plot", dir.path().to_str().unwrap()]);
    assert_eq!(err.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&err.stderr).contains("summary.csv"));
    let svg_of_nothing = dir.path().join("nothing.svg");
    let err = shatter(&[
        "plot",
        dir.path().to_str().unwrap(),
        "--out",
        svg_of_nothing.to_str().unwrap(),
    ]);
    assert_eq!(err.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&err.stderr).contains("no snapshots"));
    let err = shatter(&[
        "plot",
        run.to_str().unwrap(),
        "--frames",
        "99",
        "--out",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(err.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&err.stderr).contains("no snapshot 000099.csv"));
    // --color without the SVG view was ignored; a picture's name for the
    // figure folder made a folder of that name; an SVG into a missing
    // folder failed to write (exit 1) after drawing; a refused figure
    // folder was left behind, empty.
    let run = run.to_str().unwrap();
    let png = dir.path().join("rod.png");
    let lost = dir.path().join("nowhere").join("rod.svg");
    let figs = dir.path().join("figs");
    let summary = dir.path().join("rod").join("summary.csv");
    for (args, says) in [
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

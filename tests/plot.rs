//! `shatter plot` draws a run's snapshots side by side; a folder without
//! snapshots is a clear input error.

mod common;
use common::*;

#[test]
fn plot_draws_the_chosen_snapshots() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("rod");
    let out = shatter(&[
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
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = dir.path().join("rod.svg");
    for color in ["material", "damage"] {
        let out = shatter(&[
            "plot",
            run.to_str().unwrap(),
            "--frames",
            "0,3",
            "--color",
            color,
            "--out",
            svg.to_str().unwrap(),
        ]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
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
    let err = shatter(&["plot", dir.path().to_str().unwrap()]);
    assert_eq!(err.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&err.stderr).contains("no snapshots"));
    let err = shatter(&["plot", run.to_str().unwrap(), "--frames", "99"]);
    assert_eq!(err.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&err.stderr).contains("no snapshot 000099.csv"));
}

//! `shatter bench`: the throughput table and the speed-against-error sweep
//! produce well-formed tables and plots whose numbers behave as the methods
//! they measure must (errors fall with resolution and rise with the tree's
//! opening angle). Timings themselves are not asserted.

use crate::common::*;

fn rows(path: &std::path::Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn throughput_table_covers_every_case() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = shatter(&[
        "bench",
        "throughput",
        "--particles",
        "400,800",
        "--models",
        "hydro,solid",
        "--threads",
        "1,2",
        "--steps",
        "2",
        "--warmup",
        "1",
        "--out",
        out,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = rows(&dir.path().join("throughput.csv"));
    assert_eq!(r.len(), 8, "2 sizes x 2 models x 2 thread counts");
    for row in &r {
        let ms: f64 = row[5].parse().unwrap();
        let dt: f64 = row[7].parse().unwrap();
        assert!(ms > 0.0 && dt > 0.0, "{row:?}");
    }
    let md = std::fs::read_to_string(dir.path().join("throughput.md")).unwrap();
    assert!(
        md.contains("cost ~ N^k") && md.contains("speed-up over 1 thread"),
        "{md}"
    );
    let o = shatter(&[
        "bench",
        "--models",
        "fluid",
        "--particles",
        "400",
        "--out",
        out,
    ]);
    assert_eq!(o.status.code(), Some(2), "an unknown model is bad input");
    assert!(String::from_utf8_lossy(&o.stderr).contains("`hydro` and `solid`"));
    // No timed step: it timed one, and said nothing of it.
    let o = shatter(&["bench", "--steps", "0", "--particles", "400", "--out", out]);
    assert_eq!(o.status.code(), Some(2), "--steps 0 is bad input");
    assert!(
        String::from_utf8_lossy(&o.stderr)
            .contains("invalid value '0' for '--steps <STEPS>': must be at least 1")
    );
    // Step counts beyond any run: a typo of a few zeros ran for days.
    for (flag, n) in [
        ("--steps", "1000001"),
        ("--warmup", "1000001"),
        ("--warmup", "-1"),
    ] {
        let o = shatter(&["bench", flag, n, "--particles", "400", "--out", out]);
        assert_eq!(o.status.code(), Some(2), "{flag} {n} is bad input");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains(&format!("invalid value '{n}' for '{flag} <")),
            "{err}"
        );
        assert!(err.contains("at most 1000000"), "{err}");
    }
    // A flag this bench does not read: it ran, and ignored it.
    let o = shatter(&[
        "bench",
        "--thetas",
        "0.5",
        "--particles",
        "400",
        "--out",
        out,
    ]);
    assert_eq!(o.status.code(), Some(2), "an unread flag is bad input");
    assert!(String::from_utf8_lossy(&o.stderr).contains("bench throughput does not use --thetas"));
    // A table to redraw that is not there is bad input too (it exited 1).
    let o = shatter(&["bench", "accuracy", "--replot", "nowhere.csv", "--out", out]);
    assert_eq!(o.status.code(), Some(2), "a missing --replot is bad input");
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot read nowhere.csv"));
    // Nor is a table that is not the bench's, or has no rows: each wrote
    // an empty accuracy.md and no plot, and said it had.
    let header = "problem,knob,value,error_name,error,wall_s\n";
    for (text, says) in [
        ("", "line 1: not a `shatter bench accuracy` table"),
        ("a,b\n1,2\n", "line 1: not a `shatter bench accuracy` table"),
        (header, "no rows below the header"),
    ] {
        let csv = dir.path().join("other.csv");
        std::fs::write(&csv, text).unwrap();
        let o = shatter(&[
            "bench",
            "accuracy",
            "--replot",
            csv.to_str().unwrap(),
            "--out",
            out,
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{text:?}: {err}");
        assert!(err.contains(says), "{text:?}: {err}");
        assert!(!dir.path().join("accuracy.md").exists(), "{text:?}");
    }
    // A refused bench into a new folder leaves none (it left an empty one);
    // a folder that was there stays.
    let fresh = dir.path().join("fresh");
    let fresh_s = fresh.to_str().unwrap();
    for args in [
        &[
            "bench",
            "accuracy",
            "--replot",
            "nowhere.csv",
            "--out",
            fresh_s,
        ][..],
        &[
            "bench",
            "fragments",
            "--reference",
            "nowhere",
            "--out",
            fresh_s,
        ][..],
        &[
            "bench",
            "--set",
            "time.cfl=1",
            "--particles",
            "400",
            "--out",
            fresh_s,
        ][..],
    ] {
        let o = shatter(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(!fresh.exists(), "{args:?} left {}", fresh.display());
    }
    let o = shatter(&["bench", "accuracy", "--replot", "nowhere.csv", "--out", out]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        dir.path().join("throughput.csv").exists(),
        "the folder is kept whole"
    );
    // A --set of what the bench sets itself: run.model was ignored under
    // the --models label, setup.particles made every row one size.
    for (args, says) in [
        (
            vec![
                "bench",
                "--set",
                "run.model=\"solid\"",
                "--particles",
                "400",
            ],
            "--set run.model: the bench sets it for each measurement; give --models",
        ),
        (
            vec![
                "bench",
                "--set",
                "setup.particles=800",
                "--particles",
                "400",
            ],
            "give --particles",
        ),
        (
            vec![
                "bench",
                "fragments",
                "--reference",
                "r",
                "--set",
                "run.model=\"solid\"",
            ],
            "the runs take the reference run's model",
        ),
    ] {
        let o = shatter(&[&args[..], &["--out", fresh_s]].concat());
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
    // A file where the folder should be (it exited 1, "File exists").
    let file = dir.path().join("throughput.csv");
    let o = shatter(&[
        "bench",
        "--particles",
        "400",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("a file is there, not a folder"));
}

#[test]
fn accuracy_sweep_errors_behave() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = shatter(&[
        "bench",
        "accuracy",
        "--quick",
        "--threads",
        "2",
        "--out",
        out,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = rows(&dir.path().join("accuracy.csv"));
    let error = |problem: &str, knob: &str, value: &str| -> f64 {
        r.iter()
            .find(|row| row[0] == problem && row[1] == knob && row[2] == value)
            .unwrap_or_else(|| panic!("{problem} {knob} {value} missing"))[4]
            .parse()
            .unwrap()
    };
    // Sod converges with resolution; the tree error grows with theta.
    assert!(error("sod", "particles", "400") < 0.6 * error("sod", "particles", "100"));
    assert!(error("tree", "theta", "0.7") > 5.0 * error("tree", "theta", "0.3"));
    // Sub-stepped gravity keeps the impact speed of every-step gravity.
    let (v1, v32) = (
        error("table4", "gravity.substeps", "1"),
        error("table4", "gravity.substeps", "32"),
    );
    assert!(
        v1 < 0.02 && v32 < 0.02 && (v32 - v1).abs() < 2e-3,
        "{v1} {v32}"
    );
    assert!(error("energy", "gravity.substeps", "32") < 1e-3);
    // The solid model's approach reaches the same contact speed (Table 4:
    // 1096 m/s in both models) and keeps its energy as well.
    let (hydro, solid) = (
        error("table4", "particles", "400"),
        error("table4", "solid: particles", "400"),
    );
    assert!(
        solid < 0.02 && (solid - hydro).abs() < 5e-3,
        "{hydro} {solid}"
    );
    assert!(error("energy", "solid: particles", "400") < 1e-3);
    // The Sedov shell's fit with each conduction and with the corrected
    // gradient (its accuracy is sedov.rs's; 8^3 is too coarse for a bound)
    // has a row and a finite error.
    for signal in ["none", "pressure", "velocity"] {
        assert!(error("sedov_fit", "conduction", signal).is_finite());
    }
    assert!(error("sedov_fit", "pressure gradient", "corrected").is_finite());
    // Toro's test 3: the standard gradient's fan is off by a tenth of its
    // path at any resolution, the corrected one's far less (250 particles:
    // 58 and 13 mm).
    let fan = |gradient: &str| {
        error(
            "toro3_fan",
            &format!("{gradient} gradient: particles"),
            "250",
        )
    };
    assert!(fan("standard") > 0.04, "{}", fan("standard"));
    assert!(
        fan("corrected") < 0.5 * fan("standard"),
        "{}",
        fan("corrected")
    );
    // The saved table redraws to the same table.
    let again = tempfile::tempdir().unwrap();
    let csv = dir.path().join("accuracy.csv");
    let o = shatter(&[
        "bench",
        "accuracy",
        "--replot",
        csv.to_str().unwrap(),
        "--out",
        again.path().to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read_to_string(&csv).unwrap(),
        std::fs::read_to_string(again.path().join("accuracy.csv")).unwrap()
    );
    for p in [
        "sod",
        "toro3",
        "toro3_fan",
        "sedov",
        "sedov_fit",
        "tree",
        "table4",
        "energy",
    ] {
        let png = dir.path().join(format!("speed_vs_error_{p}.png"));
        let img = image::open(&png).unwrap();
        assert_eq!((img.width(), img.height()), (720, 480), "{}", png.display());
    }
}

/// A table with errors a log axis cannot show (infinite, zero, above
/// 1e300) draws the rest and names how many rows it left out: an infinite
/// error sent the axis's tick search into an endless loop that ate memory
/// until the process was killed.
#[test]
fn errors_a_log_axis_cannot_show_are_left_out_of_the_plot() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("table.csv");
    std::fs::write(
        &csv,
        "problem,knob,value,error_name,error,wall_s\n\
         p,particles,1,\"e\",inf,1.0\n\
         p,particles,2,\"e\",0.0,2.0\n\
         p,particles,3,\"e\",1e301,3.0\n\
         p,particles,4,\"e\",0.1,4.0\n\
         p,particles,5,\"e\",0.01,8.0\n",
    )
    .unwrap();
    let out = dir.path().join("out");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_shatter"))
        .args(["bench", "accuracy", "--replot"])
        .arg(&csv)
        .arg("--out")
        .arg(&out)
        .stderr(std::process::Stdio::piped())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let start = std::time::Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > std::time::Duration::from_secs(60) {
            child.kill().unwrap();
            panic!("the plot did not finish in 60 s");
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let o = child.wait_with_output().unwrap();
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{e}");
    assert!(e.contains("3 of the table's `p` rows left out"), "{e}");
    let img = image::open(out.join("speed_vs_error_p.png")).unwrap();
    assert_eq!((img.width(), img.height()), (720, 480));
    // The table itself keeps every row.
    assert_eq!(rows(&out.join("accuracy.csv")).len(), 5);
}

/// The fragments comparison reruns the reference's own scene: at the
/// reference's particle count it reproduces the reference's largest fragment
/// exactly (error 0), at a lower count it gives a finite, nonzero error; a
/// missing reference is a clear error naming the folder.
#[test]
fn fragments_against_a_reference_run() {
    let dir = tempfile::tempdir().unwrap();
    let reference = dir.path().join("reference");
    // Contact is at about 67 min; 100 min leaves the bodies in contact.
    let o = shatter(&[
        "run",
        "maindl2015",
        "--particles",
        "800",
        "--set",
        "time.t_end_s=6000",
        "--no-rrd",
        "-q",
        "--out",
        reference.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.path().join("bench");
    let o = shatter(&[
        "bench",
        "fragments",
        "--reference",
        reference.to_str().unwrap(),
        "--particles",
        "400,800",
        "--threads",
        "1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = rows(&out.join("fragments.csv"));
    assert_eq!(r.len(), 2);
    let err = |k: usize| r[k][4].parse::<f64>().unwrap();
    assert_eq!((r[0][2].as_str(), r[1][2].as_str()), ("400", "800"));
    assert!(err(0) > 0.0 && err(0) < 1.0, "400 particles: {}", err(0));
    assert_eq!(err(1), 0.0, "the reference's own resolution reproduces it");
    assert!(out.join("speed_vs_error_fragments.png").exists());
    assert!(out.join("fragments_400").join("outcome.json").exists());

    let o = shatter(&[
        "bench",
        "fragments",
        "--reference",
        dir.path().join("nowhere").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("nowhere") && e.contains("run.json"), "{e}");
    let o = shatter(&["bench", "fragments", "--out", out.to_str().unwrap()]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--reference"));

    // A reference that is not a finished run's end is refused before any
    // run: a killed run compared its last output's fragments, and a mass
    // share of zero gave an infinite error whose plot never finished.
    let edit = |file: &str, from: &str, to: &str| {
        let p = reference.join(file);
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(text.contains(from), "{file}: {from}");
        std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
    };
    let refused = |said: &str| {
        let out = dir.path().join("refused");
        let o = shatter(&[
            "bench",
            "fragments",
            "--reference",
            reference.to_str().unwrap(),
            "--particles",
            "400",
            "--out",
            out.to_str().unwrap(),
        ]);
        let e = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{e}");
        assert!(e.contains(said), "{e}");
        assert!(!out.exists(), "nothing is written");
    };
    edit(
        "run.json",
        "\"status\": \"finished\"",
        "\"status\": \"running\"",
    );
    refused("the run's status is \"running\": the reference must be a finished run");
    edit(
        "run.json",
        "\"status\": \"running\"",
        "\"status\": \"finished\"",
    );
    edit(
        "outcome.json",
        "\"mass_frac\": ",
        "\"mass_frac\": 0.0, \"was\": ",
    );
    refused("fragments[0].mass_frac is 0: a share of the total mass above 0 and at most 1");
}

/// `bench tree` on a run's snapshots: at a tiny opening angle the walk
/// opens every node, so each particle sums all others directly and the
/// tree equals direct summation to round-off; the error grows with theta
/// while the walk's work shrinks; bad states are clear errors.
#[test]
fn tree_against_direct_summation_on_a_run_s_state() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let o = shatter(&[
        "run",
        "maindl2015",
        "--particles",
        "600",
        "--t-end-s",
        "60",
        "--snapshots",
        "--no-rrd",
        "-q",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.path().join("bench");
    // `bench tree ARGS` on one thread: its tree.csv.
    let tree_csv = |args: &[&str]| {
        let mut all = vec![
            "bench",
            "tree",
            "--threads",
            "1",
            "--out",
            out.to_str().unwrap(),
        ];
        all.extend_from_slice(args);
        let o = shatter(&all);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(out.join("tree.csv")).unwrap()
    };
    let first = run.join("snapshots").join("000000.csv");
    let states = format!("{},{}", first.display(), run.display());
    let text = tree_csv(&["--state", &states, "--thetas", "0.01,0.5,1.0"]);
    // The state label is quoted and holds no comma; split after it.
    let r: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| {
            let rest = &l[l.rfind('"').unwrap() + 2..];
            rest.split(',').map(|v| v.parse().unwrap()).collect()
        })
        .collect();
    assert_eq!(r.len(), 6, "{text}");
    assert!(
        text.contains("t = 0 s") && text.contains("t = 60 s"),
        "{text}"
    );
    for state in r.chunks(3) {
        let n = state[0][0];
        // particles, theta, rms, max, groups, members/group, multipole, pair, wall
        let (tiny, mid, wide) = (&state[0], &state[1], &state[2]);
        assert_eq!(tiny[6], 0.0, "theta 0.01 uses no node whole");
        assert_eq!(tiny[7], n, "theta 0.01 sums every particle directly");
        assert!(tiny[2] < 1e-12, "theta 0.01: RMS error {}", tiny[2]);
        assert!(
            mid[2] > tiny[2] && wide[2] > mid[2],
            "error grows with theta: {state:?}"
        );
        assert!(mid[2] < 2e-3 && wide[2] < 5e-2, "{state:?}");
        assert!(
            wide[6] + wide[7] < mid[6] + mid[7],
            "work shrinks with theta"
        );
        assert!(
            mid[5] > 1.0 && mid[5] <= 32.0,
            "members per group {}",
            mid[5]
        );
    }
    assert!(out.join("tree.md").exists());

    // Without --state: the paper's start at each particle count (it
    // measured the first count only).
    let text = tree_csv(&["--particles", "300,600", "--thetas", "0.5"]);
    let starts: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(starts.len(), 2, "{text}");
    assert!(starts[0].starts_with("\"maindl2015 start ("), "{text}");
    assert_ne!(starts[0], starts[1], "two counts, two states: {text}");

    // A folder without snapshots, a scene without gravity, a bad theta:
    // each fails with a message that names what is wrong.
    let fails_with = |args: &[&str], needles: &[&str]| {
        let mut all = vec!["bench", "tree", "--out", out.to_str().unwrap()];
        all.extend_from_slice(args);
        let o = shatter(&all);
        assert!(!o.status.success(), "{args:?} must fail");
        let e = String::from_utf8_lossy(&o.stderr);
        for n in needles {
            assert!(e.contains(n), "{args:?}: `{n}` not in: {e}");
        }
    };
    let empty = dir.path().join("empty");
    std::fs::create_dir_all(empty.join("snapshots")).unwrap();
    fails_with(
        &["--state", empty.to_str().unwrap()],
        &["empty", "no snapshots"],
    );
    let sod = dir.path().join("sod");
    let o = shatter(&[
        "run",
        "sod",
        "--snapshots",
        "-q",
        "--out",
        sod.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    fails_with(&["--state", sod.to_str().unwrap()], &["no self-gravity"]);
    fails_with(&["--thetas", "0"], &["--thetas"]);
    fails_with(&["--thetas", "2"], &["--thetas: 2", "at most 1.5"]);
    fails_with(
        &["--threads", "1,2"],
        &["bench tree runs on one thread count"],
    );
    let bad = dir.path().join("bad");
    std::fs::create_dir_all(bad.join("snapshots")).unwrap();
    // The run.json of a run that has not finished: no particle count.
    let mut run_json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(run.join("run.json")).unwrap()).unwrap();
    let n = run_json
        .as_object_mut()
        .unwrap()
        .remove("n_particles")
        .unwrap();
    std::fs::write(bad.join("run.json"), run_json.to_string()).unwrap();
    let snap = bad.join("snapshots").join("000000.csv");
    for (text, says) in [
        (
            "id,x,y,z,mass\n0,1,2,3,4\n1,1,2,oops,4\n",
            vec!["line 3", "`z`"],
        ),
        (
            "id,x,y,z,mass\n0,1,2,3,4\n1,1,2,3,0\n",
            vec!["line 3", "`mass` must be positive, got 0"],
        ),
        // Cut in a line: it read as missing values.
        (
            "id,x,y,z,mass\n0,1,2,3,4\n1,1,2\n",
            vec!["line 3 has 3 fields, the header 5", "cut or changed"],
        ),
        (
            "id,x,y,z,x,mass\n0,1,2,3,4,5\n1,1,2,3,4,5\n",
            vec!["column `x` twice (columns 2 and 5)"],
        ),
    ] {
        std::fs::write(&snap, text).unwrap();
        let mut needles = vec!["000000.csv"];
        needles.extend(says);
        fails_with(&["--state", snap.to_str().unwrap()], &needles);
    }
    // Cut at a line's end, the file reads whole: a finished run's count
    // tells it.
    let whole = std::fs::read_to_string(&first).unwrap();
    let cut: String = whole.lines().take(101).map(|l| format!("{l}\n")).collect();
    let cut_run = dir.path().join("cut");
    std::fs::create_dir_all(cut_run.join("snapshots")).unwrap();
    std::fs::copy(run.join("run.json"), cut_run.join("run.json")).unwrap();
    std::fs::write(cut_run.join("snapshots").join("000000.csv"), cut).unwrap();
    fails_with(
        &["--state", cut_run.to_str().unwrap()],
        &[
            &format!("holds 100 particles, its run {n}"),
            "cut or changed",
        ],
    );
}

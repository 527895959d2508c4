//! Sweeps: a grid killed half-way and restarted completes with every run in
//! the catalog once; `--list` gives self-contained commands that reproduce
//! a run of the sweep.

use crate::common::*;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

/// `dir/grid.toml` on the paper's bodies: `models` and `axes` as TOML.
fn write_grid(dir: &Path, models: &str, axes: &str) -> std::path::PathBuf {
    let grid = dir.join("grid.toml");
    let base = repo("scenarios/maindl2015/base.toml");
    let text = format!(
        "base = {:?}\nmodels = {models}\n{axes}",
        base.display().to_string()
    );
    std::fs::write(&grid, text).unwrap();
    grid
}

/// A 2 x 2 grid in both models on the paper's bodies, short and coarse.
fn small_grid(dir: &Path) -> std::path::PathBuf {
    write_grid(
        dir,
        r#"["hydro", "solid"]"#,
        "[[axes]]\nkey = \"impact.v0_mps\"\nvalues = [1000.0, 3000.0]\n\n[[axes]]\nkey = \"impact.b0_km\"\nvalues = [0.0, 946.0]\n",
    )
}

const RUN_ARGS: &[&str] = &[
    "--particles",
    "800",
    "--set",
    "time.t_end_s=4800",
    "--set",
    "time.output_interval_s=240",
    "--threads",
    "2",
];

/// `shatter sweep GRID --out OUT FLAG` followed by `run_args`.
fn sweep_args<'a>(
    grid: &'a Path,
    out: &'a Path,
    flag: &'a str,
    run_args: &[&'a str],
) -> Vec<&'a str> {
    let mut args = vec![
        "sweep",
        grid.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        flag,
    ];
    args.extend_from_slice(run_args);
    args
}

/// The catalog of a sweep as a header and rows (`shatter catalog --csv -`).
fn csv_of_catalog(out: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let o = shatter_ok(&["catalog", out.to_str().unwrap(), "--csv", "-"]);
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    let mut lines = text
        .lines()
        .map(|l| l.split(',').map(str::to_string).collect());
    (lines.next().unwrap(), lines.collect())
}

fn catalog_rows(out: &Path) -> usize {
    let o = shatter(&["catalog", out.to_str().unwrap(), "--csv", "-"]);
    if !o.status.success() {
        return 0;
    }
    String::from_utf8_lossy(&o.stdout)
        .lines()
        .count()
        .saturating_sub(1)
}

#[test]
fn a_killed_sweep_restarted_completes_with_every_run_once() {
    let root = tempfile::tempdir().unwrap();
    let grid = small_grid(root.path());
    let out = root.path().join("sweep");
    let args = sweep_args(&grid, &out, "-q", RUN_ARGS);
    let mut child = Command::new(env!("CARGO_BIN_EXE_shatter"))
        .args(&args)
        .spawn()
        .unwrap();
    // Kill once two runs are in the catalog and a third is half-way, with
    // a checkpoint to continue from.
    let half_way = || {
        std::fs::read_dir(out.join("runs"))
            .into_iter()
            .flatten()
            .flatten()
            .any(|e| {
                let run = std::fs::read_to_string(e.path().join("run.json")).unwrap_or_default();
                run.contains("\"running\"")
                    && e.path().join("snapshots").exists()
                    && std::fs::read_to_string(e.path().join("summary.csv"))
                        .is_ok_and(|s| s.lines().count() > 6)
            })
    };
    let start = Instant::now();
    while catalog_rows(&out) < 2 || !half_way() {
        assert!(
            start.elapsed() < Duration::from_secs(300),
            "the sweep makes no progress"
        );
        assert!(
            child.try_wait().unwrap().is_none(),
            "the sweep ended before the kill"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = catalog_rows(&out);
    assert!((2..8).contains(&before), "{before} rows at the kill");

    let o = shatter(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(
        said.contains(&format!("8 runs: {before} done before")),
        "{said}"
    );

    let (header, rows) = {
        let o = shatter(&["catalog", out.to_str().unwrap(), "--csv", "-"]);
        let text = String::from_utf8_lossy(&o.stdout).to_string();
        let mut lines = text.lines();
        let h: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
        let r: Vec<Vec<String>> = lines
            .map(|l| l.split(',').map(String::from).collect())
            .collect();
        (h, r)
    };
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    assert_eq!(rows.len(), 8);
    let mut names: Vec<&str> = rows.iter().map(|r| r[col("name")].as_str()).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), 8, "every run once");
    for r in &rows {
        assert_eq!(r[col("status")], "finished", "{r:?}");
        assert!(r[col("particles")].parse::<usize>().unwrap() > 700);
        let m: Vec<f64> = ["m1_frac", "m2_frac", "m3_frac"]
            .iter()
            .map(|c| r[col(c)].parse().unwrap())
            .collect();
        assert!(
            m[0] > 0.0 && m[0] <= 1.0 && m[0] >= m[1] && m[1] >= m[2],
            "{r:?}"
        );
        assert!(!r[col("classification")].is_empty());
    }
    // The grid's axes are columns of their own.
    let v0: Vec<f64> = rows
        .iter()
        .map(|r| r[col("impact_v0_mps")].parse().unwrap())
        .collect();
    assert_eq!(
        v0,
        [
            1000.0, 1000.0, 3000.0, 3000.0, 1000.0, 1000.0, 3000.0, 3000.0
        ]
    );

    // A third invocation has nothing left to do.
    let o = shatter(&args);
    assert!(String::from_utf8_lossy(&o.stdout).contains("8 runs: 8 done before, 0 finished"));

    // The table view.
    let o = shatter(&["catalog", out.to_str().unwrap()]);
    let table = String::from_utf8_lossy(&o.stdout);
    assert_eq!(table.lines().count(), 9);
    assert!(table.starts_with("name"), "{table}");
    // A CSV file into a folder that is not there, or onto a folder, is bad
    // input named before the catalog is read (it failed to write, exit 1).
    let lost = root.path().join("nowhere").join("c.csv");
    for (to, says) in [
        (lost.to_str().unwrap(), "no folder"),
        (
            out.to_str().unwrap(),
            "is a folder; give the name of a file",
        ),
    ] {
        let o = shatter(&["catalog", out.to_str().unwrap(), "--csv", to]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(says), "{err}");
    }
}

#[test]
fn list_prints_one_self_contained_command_per_run() {
    let root = tempfile::tempdir().unwrap();
    let grid = small_grid(root.path());
    let out = root.path().join("sweep");
    let o = shatter_ok(&sweep_args(&grid, &out, "--list", &RUN_ARGS[..6]));
    let text = String::from_utf8_lossy(&o.stdout);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 8);
    assert!(
        lines[0].starts_with("shatter run ") && lines[0].contains("run.model=\"hydro\""),
        "{}",
        lines[0]
    );
    assert!(
        lines[7].contains("solid_v0_mps3000_b0_km946"),
        "{}",
        lines[7]
    );
    assert!(!out.exists(), "--list runs nothing");
    // A run's folder is named after its values as one writes them: 1e-300
    // gave a name of 300 digits, which no file system takes. (Speeds of
    // 0.1 c and more are refused, so the large value is a mass.)
    let grid = write_grid(
        root.path(),
        r#"["hydro"]"#,
        "[[axes]]\nkey = \"impact.v0_mps\"\nvalues = [1e-300, 2.5e7]\n\n[[axes]]\nkey = \"setup.mass_kg\"\nvalues = [2.5e20]\n",
    );
    let o = shatter_ok(&sweep_args(&grid, &out, "--list", &[]));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("runs/hydro_v0_mps1e-300_mass_kg2.5e20 "),
        "{text}"
    );
    assert!(
        text.contains("runs/hydro_v0_mps25000000_mass_kg2.5e20 "),
        "{text}"
    );
}

/// An axis takes the values its key takes: whole numbers (a resolution
/// study: `setup.particles` refused every real, and TOML's 200 was read as
/// one), names and switches; each reaches its run and its catalog column.
#[test]
fn an_axis_of_whole_numbers_names_or_switches_reaches_its_runs() {
    let root = tempfile::tempdir().unwrap();
    let grid = write_grid(
        root.path(),
        r#"["hydro"]"#,
        "[[axes]]\nkey = \"setup.particles\"\nvalues = [200, 400]\n\n[[axes]]\nkey = \"sph.kernel\"\nvalues = [\"cubic_spline\", \"wendland_c2\"]\n\n[[axes]]\nkey = \"sph.balsara\"\nvalues = [true]\n",
    );
    let out = root.path().join("sweep");
    let o = shatter_ok(&sweep_args(&grid, &out, "--list", &[]));
    let text = String::from_utf8_lossy(&o.stdout);
    assert_eq!(text.lines().count(), 4, "{text}");
    for want in [
        "runs/hydro_particles200_kernelcubic_spline_balsaratrue ",
        "--set setup.particles=400 ",
        "--set 'sph.kernel=\"wendland_c2\"'",
        "--set sph.balsara=true ",
    ] {
        assert!(text.contains(want), "`{want}` missing in: {text}");
    }
    let quick = [
        "-q",
        "--set",
        "time.t_end_s=60",
        "--set",
        "time.output_interval_s=60",
    ];
    shatter_ok(&sweep_args(&grid, &out, quick[0], &quick[1..]));
    let (header, rows) = csv_of_catalog(&out);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let got: Vec<(String, String, String, String)> = rows
        .iter()
        .map(|r| {
            let c = |n: &str| r[col(n)].clone();
            (
                c("setup_particles"),
                c("sph_kernel"),
                c("sph_balsara"),
                c("status"),
            )
        })
        .collect();
    let row = |n: &str, k: &str| {
        (
            n.to_string(),
            k.to_string(),
            "1".to_string(),
            "finished".to_string(),
        )
    };
    assert_eq!(
        got,
        [
            row("200", "cubic_spline"),
            row("200", "wendland_c2"),
            row("400", "cubic_spline"),
            row("400", "wendland_c2")
        ]
    );
    // The count reached the runs: each made its own lattice.
    let n = |name: &str| {
        let run: serde_json::Value = serde_json::from_slice(
            &std::fs::read(out.join("runs").join(name).join("run.json")).unwrap(),
        )
        .unwrap();
        run["n_particles"].as_u64().unwrap()
    };
    assert!(
        n("hydro_particles200_kernelcubic_spline_balsaratrue")
            < n("hydro_particles400_kernelcubic_spline_balsaratrue")
    );
}

/// An axis value no run can take, or no folder can be named after, is
/// refused by the grid's file, line and axis.
#[test]
fn an_axis_value_no_run_can_take_is_refused_by_line() {
    let root = tempfile::tempdir().unwrap();
    for (values, says) in [
        (
            "[1000.0, nan]",
            "grid.toml:5: axis `impact.v0_mps`: NaN is not a finite number",
        ),
        (
            "[inf]",
            "grid.toml:5: axis `impact.v0_mps`: inf is not a finite number",
        ),
        (
            "[1000.0, \"fast\"]",
            "axis `impact.v0_mps`: fast is a string, the values before it a number",
        ),
        ("[\"../up\"]", "cannot be part of a run's folder name"),
        ("[[1000.0]]", "array is not an axis value"),
        (
            "[1000, 1000.0]",
            "axis `impact.v0_mps`: the value 1000 is given twice",
        ),
    ] {
        let axes = format!("[[axes]]\nkey = \"impact.v0_mps\"\nvalues = {values}\n");
        let grid = write_grid(root.path(), r#"["hydro"]"#, &axes);
        let o = shatter(&["sweep", grid.to_str().unwrap(), "--list"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{values}: {err}");
        assert!(err.contains(says), "{values}: `{says}` missing in: {err}");
    }
}

#[test]
fn a_missing_grid_or_catalog_is_a_clear_error() {
    let root = tempfile::tempdir().unwrap();
    let o = shatter(&[
        "sweep",
        "no-such-grid.toml",
        "--out",
        root.path().to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no-such-grid.toml"));
    let o = shatter(&["catalog", root.path().to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no catalog"));
    // A scenario for a grid, and a grid for a scenario: each error says
    // which command takes the file.
    let base = repo("scenarios/maindl2015/base.toml");
    let grid = repo("scenarios/maindl2015/grid.toml");
    let out = root.path().join("o");
    for (args, says) in [
        (
            vec!["sweep", base.to_str().unwrap(), "--list"],
            "this is a scenario: `shatter run` runs it",
        ),
        (
            vec![
                "run",
                grid.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ],
            "this is a grid (base, models, axes): `shatter sweep` runs it",
        ),
        (
            vec!["validate", grid.to_str().unwrap()],
            "`shatter sweep` runs it",
        ),
    ] {
        let o = shatter(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// A catalog that does not read is named as damaged, with what to do, by
/// the sweep and by `shatter catalog`, and left as it is (the sweep and the
/// catalog command gave SQLite's bare "file is not a database"); a catalog
/// of an earlier version, without the outcome columns added since, gains
/// them and is filled from the run folders (the sweep failed at its first
/// row).
#[test]
fn a_damaged_or_older_catalog_is_named_or_brought_up_to_date() {
    let root = tempfile::tempdir().unwrap();
    let (out, args) = finished_quick_sweep(root.path());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let cat = out.join("catalog.sqlite");
    let (header, rows) = csv_of_catalog(&out);
    let good = std::fs::read(&cat).unwrap();
    let show = ["catalog", out.to_str().unwrap()];
    for bytes in [good[..3000].to_vec(), vec![0x5a; 8192]] {
        std::fs::write(&cat, &bytes).unwrap();
        for cmd in [&args[..], &show[..]] {
            let o = shatter(cmd);
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{err}");
            assert!(
                err.contains("catalog.sqlite: is damaged")
                    && err.contains("remove it and run the sweep's command again"),
                "{err}"
            );
            assert_eq!(std::fs::read(&cat).unwrap(), bytes, "left as it is");
        }
    }
    std::fs::write(&cat, b"").unwrap();
    let o = shatter(&show);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("holds no sweep catalog"), "{err}");
    std::fs::write(&cat, &good).unwrap();
    let conn = rusqlite::Connection::open(&cat).unwrap();
    conn.execute_batch(
        "ALTER TABLE runs DROP COLUMN m1_frac; ALTER TABLE runs DROP COLUMN classification;",
    )
    .unwrap();
    drop(conn);
    shatter_ok(&args);
    let (header_now, rows_now) = csv_of_catalog(&out);
    for name in ["m1_frac", "classification"] {
        let at = |h: &[String]| h.iter().position(|c| c == name).unwrap();
        assert_eq!(rows_now[0][at(&header_now)], rows[0][at(&header)], "{name}");
        assert!(!rows[0][at(&header)].is_empty(), "{name}");
    }
}

/// A value, model or key given twice is refused: a repeated value or model
/// listed two runs of one name, into one folder; a repeated key, one run
/// with the key set twice. So is a sweep `--set` of a key the grid sets.
#[test]
fn a_grid_that_repeats_a_point_or_a_set_that_overrides_it_is_refused() {
    let root = tempfile::tempdir().unwrap();
    let axis = |key: &str, values: &str| format!("[[axes]]\nkey = {key:?}\nvalues = {values}\n");
    for (models, axes, says) in [
        (
            r#"["hydro"]"#,
            axis("impact.v0_mps", "[1000.0, 3000.0, 1000.0]"),
            "axis `impact.v0_mps`: the value 1000 is given twice",
        ),
        (
            r#"["hydro", "solid", "hydro"]"#,
            axis("impact.v0_mps", "[1000.0]"),
            "models: `hydro` is given twice",
        ),
        (
            r#"["hydro"]"#,
            axis("impact.v0_mps", "[1000.0]") + &axis("impact.v0_mps", "[2000.0]"),
            "axes: the key `impact.v0_mps` has two axes",
        ),
        (
            r#"["hydro"]"#,
            axis("run.model", "[1.0]"),
            "is set by the grid's `models` list",
        ),
    ] {
        let grid = write_grid(root.path(), models, &axes);
        let o = shatter(&["sweep", grid.to_str().unwrap(), "--list"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(says), "{err}");
        assert!(o.stdout.is_empty(), "nothing listed");
    }
    // The sweep's own --set of a key the grid sets ran every run at that
    // one value, under its grid point's name.
    let grid = repo("scenarios/maindl2015/grid.toml");
    for (set, says) in [
        (
            "impact.v0_mps=5",
            "--set impact.v0_mps: an axis of the grid sets this key",
        ),
        (
            "run.model=\"solid\"",
            "--set run.model: the grid's `models` list sets the model",
        ),
    ] {
        let o = shatter(&["sweep", grid.to_str().unwrap(), "--list", "--set", set]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(says), "{err}");
    }
}

/// A grid of one hydro run on the paper's bodies, `key` = 1000.
fn one_run_grid(dir: &Path, key: &str) -> std::path::PathBuf {
    write_grid(
        dir,
        r#"["hydro"]"#,
        &format!("[[axes]]\nkey = {key:?}\nvalues = [1000.0]\n"),
    )
}

/// A grid whose runs cannot load (a misspelt axis key, a bad `--set` of
/// the sweep) is refused before anything starts, naming the run and the
/// key: it started all 84 runs of Table 3, each failing at once, and
/// exited 0. `--list` refuses it the same way.
#[test]
fn a_grid_whose_scenarios_do_not_load_is_refused_before_it_starts() {
    let root = tempfile::tempdir().unwrap();
    let grid = one_run_grid(root.path(), "impact.v0");
    let out = root.path().join("sweep");
    for flag in ["-q", "--list"] {
        let o = shatter(&sweep_args(&grid, &out, flag, &[]));
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flag}: {err}");
        assert!(
            err.contains("run hydro_v01000 of the grid")
                && err.contains("key `impact.v0`: unknown field"),
            "{flag}: {err}"
        );
        assert!(!out.exists(), "{flag}: nothing is started");
    }
    let table3 = repo("scenarios/maindl2015/grid.toml");
    let o = shatter(&sweep_args(&table3, &out, "--list", &["--particles", "0"]));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("key `setup.particles`: gives no particles"),
        "{err}"
    );
}

/// The folder of [`one_run_grid`]'s run in the sweep `out`, holding a
/// run.json that says the run failed with `error`.
fn failed_run(out: &Path, error: &str) -> std::path::PathBuf {
    let run = out.join("runs").join("hydro_v0_mps1000");
    std::fs::create_dir_all(&run).unwrap();
    let json = serde_json::json!({"status": "failed", "error": error});
    std::fs::write(run.join("run.json"), json.to_string()).unwrap();
    run
}

/// A sweep that ends with failed runs (here one that failed before, not
/// retried) says so in its exit status, for scripts and array jobs.
#[test]
fn a_sweep_with_failed_runs_exits_with_failure() {
    let root = tempfile::tempdir().unwrap();
    let grid = one_run_grid(root.path(), "impact.v0_mps");
    let out = root.path().join("sweep");
    failed_run(&out, "non-finite density");
    let o = shatter(&sweep_args(&grid, &out, "-q", &[]));
    let said = String::from_utf8_lossy(&o.stdout);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{said}{err}");
    assert!(
        said.contains("1 run: 1 done before, 0 finished, 0 resumed, 1 failed")
            && said.contains("failed: hydro_v0_mps1000: non-finite density"),
        "{said}"
    );
    assert!(
        err.contains("1 of 1 runs failed (listed above); --retry-failed runs them again"),
        "{err}"
    );
}

/// A short, coarse run of the paper's bodies for the folder tests below.
const QUICK: &[&str] = &[
    "-q",
    "--particles",
    "400",
    "--set",
    "time.t_end_s=2400",
    "--set",
    "time.output_interval_s=600",
    "--threads",
    "1",
];

/// [`one_run_grid`] swept with [`QUICK`] into `root/sweep`: the sweep
/// folder, and the arguments that made it.
fn finished_quick_sweep(root: &Path) -> (std::path::PathBuf, Vec<String>) {
    let grid = one_run_grid(root, "impact.v0_mps");
    let out = root.join("sweep");
    let mut args = sweep_args(&grid, &out, "-q", &[]);
    args.extend_from_slice(&QUICK[1..]);
    shatter_ok(&args);
    let args = args.into_iter().map(String::from).collect();
    (out, args)
}

/// Every file under `dir` with its bytes, to show that nothing changed.
fn files_of(dir: &Path) -> std::collections::BTreeMap<std::path::PathBuf, Vec<u8>> {
    let mut files = std::collections::BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                files.insert(p.clone(), std::fs::read(&p).unwrap());
            }
        }
    }
    files
}

/// A sweep restarted with another scene (here `--particles 800` after a
/// sweep at 400) is refused, naming the run and the key that differs, and
/// leaves the sweep folder as it was: it reported the 400-particle runs as
/// "done before" and catalogued them as the 800-particle sweep's.
#[test]
fn a_sweep_restarted_with_another_scene_is_refused() {
    let root = tempfile::tempdir().unwrap();
    let (out, args) = finished_quick_sweep(root.path());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let before = files_of(&out);
    // The same command with `--particles 800`.
    let other: Vec<&str> = args
        .iter()
        .map(|a| if *a == "400" { "800" } else { a })
        .collect();
    assert!(other.windows(2).any(|w| w == ["--particles", "800"]));
    let o = shatter(&other);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("hydro_v0_mps1000: holds a run of another scene than this sweep gives it")
            && err.contains("`setup.particles` is 400 there, 800 here")
            && err.contains("give another --out, or remove the folder"),
        "{err}"
    );
    assert!(files_of(&out) == before, "the sweep folder changed");
    // The same command as before is still the same sweep.
    let o = shatter_ok(&args);
    assert!(
        String::from_utf8_lossy(&o.stdout).contains("1 run: 1 done before, 0 finished"),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
}

/// A run folder whose run.json does not read is left as it is, and the
/// sweep says which file and what to do: it was taken for a run not
/// started, and the whole folder (with anything else kept in it) was
/// deleted and run again.
#[test]
fn a_run_folder_that_does_not_read_is_left_as_it_is() {
    let root = tempfile::tempdir().unwrap();
    let (out, args) = finished_quick_sweep(root.path());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let run = out.join("runs").join("hydro_v0_mps1000");
    std::fs::write(run.join("notes.txt"), "mine").unwrap();
    for (damage, said) in [
        (r#"{"status": "finish"#, "EOF while parsing"),
        (
            r#"{"status": "done"}"#,
            "its status is \"done\", not one a run writes",
        ),
    ] {
        std::fs::write(run.join("run.json"), damage).unwrap();
        let before = files_of(&out);
        let o = shatter(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(
            err.contains("hydro_v0_mps1000/run.json: ")
                && err.contains(said)
                && err.contains(
                    "the sweep leaves this folder as it is; remove it to run this point again"
                ),
            "{err}"
        );
        assert!(files_of(&out) == before, "the sweep folder changed");
    }
}

/// A finished collision run whose outcome.json is gone or damaged is
/// resumed from its last checkpoint (or, without one, made again from its
/// start), which writes the same outcome.json again; its catalog row had no
/// outcome and nothing said why.
#[test]
fn a_finished_run_without_its_outcome_is_made_again_to_write_it() {
    let root = tempfile::tempdir().unwrap();
    let (out, args) = finished_quick_sweep(root.path());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let outcome = out
        .join("runs")
        .join("hydro_v0_mps1000")
        .join("outcome.json");
    let written = std::fs::read(&outcome).unwrap();
    for damage in [None, Some(&written[..written.len() / 2])] {
        match damage {
            None => std::fs::remove_file(&outcome).unwrap(),
            Some(b) => std::fs::write(&outcome, b).unwrap(),
        }
        let o = shatter_ok(&args);
        warns_and_counts(
            &o,
            &[
                "outcome.json ",
                "the finished run is resumed from its last checkpoint to write it again",
            ],
            "0 done before, 0 finished, 1 resumed",
        );
        assert!(std::fs::read(&outcome).unwrap() == written);
    }
    let (header, rows) = csv_of_catalog(&out);
    let col = header.iter().position(|h| h == "n_fragments").unwrap();
    assert!(!rows[0][col].is_empty(), "the catalog row has its outcome");
    // With its checkpoint gone too, the run is made again from its start,
    // to the same outcome: resuming failed at every invocation.
    let run = outcome.parent().unwrap();
    std::fs::remove_file(&outcome).unwrap();
    std::fs::remove_file(run.join("checkpoint.bin")).unwrap();
    let o = shatter_ok(&args);
    warns_and_counts(
        &o,
        &["no checkpoint.bin to resume: the run is made again from its start"],
        "0 done before, 1 finished, 0 resumed",
    );
    assert!(std::fs::read(&outcome).unwrap() == written);
    assert!(run.join("checkpoint.bin").is_file());
}

/// A sweep's output warns with every one of `warnings` (stderr) and counts
/// its runs as `counts` (stdout).
fn warns_and_counts(o: &std::process::Output, warnings: &[&str], counts: &str) {
    let err = String::from_utf8_lossy(&o.stderr);
    for w in warnings {
        assert!(err.contains(w), "{w:?} not in: {err}");
    }
    let said = String::from_utf8_lossy(&o.stdout);
    assert!(said.contains(counts), "{counts:?} not in: {said}");
}

/// A failed run that `--retry-failed` runs again replaces its own files
/// and leaves others in its folder: the whole folder was deleted.
#[test]
fn a_retried_run_keeps_what_else_is_in_its_folder() {
    let root = tempfile::tempdir().unwrap();
    let grid = one_run_grid(root.path(), "impact.v0_mps");
    let out = root.path().join("sweep");
    let run = failed_run(&out, "x");
    std::fs::write(run.join("notes.txt"), "mine").unwrap();
    let mut args = sweep_args(&grid, &out, "--retry-failed", &[]);
    args.extend_from_slice(QUICK);
    let o = shatter_ok(&args);
    // Said as a sweep's retry, not with `shatter run`'s advice of another
    // --out (which a sweep does not take per run).
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("failed before; run again from its start (--retry-failed)"),
        "{err}"
    );
    assert!(!err.contains("--out"), "{err}");
    assert_eq!(
        std::fs::read_to_string(run.join("notes.txt")).unwrap(),
        "mine"
    );
    let rj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("run.json")).unwrap()).unwrap();
    assert_eq!(rj["status"], "finished");
}

//! Rerun recordings: what a run writes can be read back, entity by entity
//! and time point by time point, also when the run was killed.
#![cfg(feature = "rerun")]

use crate::common::rrd::read;
use crate::common::*;
use std::path::Path;

/// Output times [ns, as the `sim_time` timeline stores them] of summary.csv.
fn summary_times_ns(dir: &Path) -> Vec<i64> {
    let (_, rows) = csv(&dir.join("summary.csv"));
    rows.iter()
        .map(|r| (r[0].parse::<f64>().unwrap() * 1e9).round() as i64)
        .collect()
}

fn run_ok(args: &[&str]) {
    shatter_ok(args);
}

const SCENE: &[&str] = &["--particles", "400", "--t-end-s", "1500", "-q"];

#[test]
fn a_solid_run_records_particles_damage_and_series() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("solid");
    let mut args = vec!["run", "demo", "--out", dir.to_str().unwrap()];
    args.extend_from_slice(SCENE);
    args.extend_from_slice(&["--set", "run.model=solid"]);
    run_ok(&args);
    let (c, complete) = read(&dir.join("run.rrd"));
    assert!(complete, "the finished recording decodes to its end");
    let outputs = summary_times_ns(&dir);
    assert_eq!(outputs.len(), 6);
    let n: u64 = csv(&dir.join("snapshots/000005.csv")).1.len() as u64;
    // Particles: every output (6 outputs is under the default 200 frames).
    for entity in ["/solid/particles", "/solid/damage"] {
        let t: Vec<i64> = c.times[entity].iter().copied().collect();
        assert_eq!(t, outputs, "{entity}");
    }
    for comp in [
        "Points3D:positions",
        "Points3D:radii",
        "Points3D:class_ids",
        "damage",
        "body",
        "fragment",
    ] {
        assert_eq!(
            c.instances[&("/solid/particles".into(), comp.into())],
            n,
            "{comp}"
        );
    }
    assert_eq!(
        c.instances[&("/solid/damage".into(), "Points3D:colors".into())],
        n
    );
    // The scalar series: one point per output.
    for series in [
        "n_frag",
        "m1_frac",
        "m2_frac",
        "m3_frac",
        "water3_frac",
        "mean_damage",
        "energy/kin_j",
        "energy/int_j",
        "energy/grav_j",
        "energy/tot_j",
    ] {
        let t: Vec<i64> = c.times[&format!("/solid/{series}")]
            .iter()
            .copied()
            .collect();
        assert_eq!(t, outputs, "{series}");
    }
}

/// An `--rrd` file that cannot be made is bad input before the run: it
/// failed (after writing the run's folder) when the recording opened. A
/// file in the run's own new folder is fine: the run makes the folder.
#[test]
fn an_rrd_file_that_cannot_be_made_is_refused_before_the_run() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("run");
    let lost = root.path().join("nowhere").join("x.rrd");
    for (rrd, says) in [
        (lost.as_path(), "no folder"),
        (root.path(), "is a folder; give the name of a file"),
    ] {
        let mut args = vec!["run", "demo", "--out", dir.to_str().unwrap()];
        args.extend_from_slice(SCENE);
        args.extend_from_slice(&["--rrd", rrd.to_str().unwrap()]);
        let o = shatter(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(says), "{err}");
        assert!(!dir.exists(), "a refused run writes nothing");
    }
    // A particle cadence for no recording was ignored without a word.
    for (args, says) in [
        (
            vec![
                "run",
                "sod",
                "--out",
                dir.to_str().unwrap(),
                "--rrd-every",
                "2",
            ],
            "--rrd-every: a 1D scene writes no recording unless asked; give --rrd FILE",
        ),
        (
            vec![
                "run",
                "demo",
                "--out",
                dir.to_str().unwrap(),
                "--no-rrd",
                "--rrd-every",
                "2",
            ],
            "cannot be used with",
        ),
    ] {
        let o = shatter(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert!(err.contains(says), "{err}");
        assert!(!dir.exists());
    }
    let inside = dir.join("mine.rrd");
    let mut args = vec!["run", "demo", "--out", dir.to_str().unwrap()];
    args.extend_from_slice(SCENE);
    args.extend_from_slice(&["--rrd", inside.to_str().unwrap()]);
    run_ok(&args);
    let (c, _) = read(&inside);
    assert!(c.times.contains_key("/hydro/particles"));
}

/// A --rerun-connect address the SDK cannot stream to: the run's folder
/// was written and the run set up before the stream said so.
#[test]
fn an_address_that_is_not_a_viewer_s_is_refused_before_the_run() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("run");
    for (addr, says) in [
        ("localhost:9876", "not of a viewer's proxy"),
        ("viewer", "Invalid or missing scheme"),
        ("", "Invalid or missing scheme"),
        ("rerun+http://127.0.0.1:9876", "not of a viewer's proxy"),
    ] {
        let mut args = vec!["run", "demo", "--out", dir.to_str().unwrap()];
        args.extend_from_slice(SCENE);
        args.extend_from_slice(&["--rerun-connect", addr]);
        let o = shatter(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{addr}: {err}");
        assert!(
            err.contains(&format!("--rerun-connect {addr}: not a viewer's address"))
                && err.contains(says)
                && err.contains("rerun+http://127.0.0.1:9876/proxy"),
            "{addr}: {err}"
        );
        assert!(!dir.exists(), "{addr}: a refused run writes nothing");
    }
    for addr in [
        "rerun+http://127.0.0.1:9876/proxy",
        "rerun+https://example.org:443/proxy",
        "rerun://example.org/proxy",
    ] {
        assert_eq!(
            shatter::record::check_viewer_address(addr),
            Ok(()),
            "{addr}"
        );
    }
}

#[test]
fn the_particle_cadence_thins_frames_but_keeps_the_last() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("hydro");
    let rrd = root.path().join("elsewhere.rrd");
    let mut args = vec!["run", "demo", "--out", dir.to_str().unwrap()];
    args.extend_from_slice(SCENE);
    args.extend_from_slice(&["--rrd", rrd.to_str().unwrap(), "--rrd-every", "2"]);
    run_ok(&args);
    assert!(!dir.join("run.rrd").exists());
    let (c, _) = read(&rrd);
    let outputs = summary_times_ns(&dir);
    let want: Vec<i64> = [0, 2, 4, 5].iter().map(|&k| outputs[k]).collect();
    let got: Vec<i64> = c.times["/hydro/particles"].iter().copied().collect();
    assert_eq!(got, want);
    assert!(!c.times.contains_key("/hydro/damage"));
    assert!(!c.times.contains_key("/hydro/mean_damage"));
    assert_eq!(c.times["/hydro/n_frag"].len(), 6);
}

#[test]
fn no_rrd_and_one_dimensional_scenes_record_nothing() {
    let root = tempfile::tempdir().unwrap();
    let a = root.path().join("a");
    let mut args = vec!["run", "demo", "--out", a.to_str().unwrap(), "--no-rrd"];
    args.extend_from_slice(SCENE);
    run_ok(&args);
    assert!(!a.join("run.rrd").exists());
    let b = root.path().join("b");
    run_ok(&["run", "sod", "--out", b.to_str().unwrap(), "-q"]);
    assert!(!b.join("run.rrd").exists());
}

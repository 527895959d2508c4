//! A run killed half-way and resumed ends bit for bit where an uninterrupted
//! run ends; files written before the kill are complete.

use crate::common::*;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

const SCENE: &[&str] = &[
    "--set",
    "setup.particles=800",
    "--t-end-s",
    "6000",
    "--threads",
    "2",
];

/// Output index stored in a checkpoint (bytes 80..88, see src/checkpoint.rs).
fn checkpoint_index(dir: &Path) -> Option<u64> {
    let b = std::fs::read(dir.join("checkpoint.bin")).ok()?;
    Some(u64::from_le_bytes(b.get(80..88)?.try_into().ok()?))
}

/// Resumes `b` (with `extra` arguments) and checks that it ends as the
/// uninterrupted run `a` ends, byte for byte; its run.json.
fn resume_matches(a: &Path, b: &Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["resume", b.to_str().unwrap(), "-q"];
    args.extend_from_slice(extra);
    shatter_ok(&args);
    for file in ["summary.csv", "outcome.json", "snapshots/000020.csv"] {
        let (x, y) = (
            std::fs::read(a.join(file)).unwrap(),
            std::fs::read(b.join(file)).unwrap(),
        );
        assert!(x == y, "{file} differs after resume {extra:?}");
    }
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(b.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["status"], "finished");
    run
}

/// `shatter run SCENE ARGS` into `root/a` to `t_end` in one go and into
/// `root/b` to the earlier `t_mid`, the pair an extension is checked on.
fn one_go_and_shorter(
    root: &Path,
    scene: &[&str],
    t_mid: &str,
    t_end: &str,
) -> (std::path::PathBuf, std::path::PathBuf) {
    let (a, b) = (root.join("a"), root.join("b"));
    for (dir, t) in [(&a, t_end), (&b, t_mid)] {
        let mut args = vec!["run"];
        args.extend_from_slice(&scene[..1]);
        args.extend_from_slice(&["--out", dir.to_str().unwrap(), "-q"]);
        args.extend_from_slice(&scene[1..]);
        args.extend_from_slice(&["--t-end-s", t]);
        shatter_ok(&args);
    }
    (a, b)
}

#[test]
fn killed_run_resumes_bit_identically() {
    kill_and_resume(&[]);
}

/// The solid model's stress, damage and activated flaws are checkpointed
/// too (its flaws are re-seeded from the scenario).
#[test]
fn killed_solid_run_resumes_bit_identically() {
    kill_and_resume(&["--set", "run.model=solid"]);
}

fn kill_and_resume(model: &[&str]) {
    let root = tempfile::tempdir().unwrap();
    let (a, b) = (root.path().join("a"), root.path().join("b"));
    let mut args = vec!["run", "demo", "--out", a.to_str().unwrap(), "-q"];
    args.extend_from_slice(SCENE);
    args.extend_from_slice(model);
    shatter_ok(&args);

    // The same run, killed (SIGKILL) once a few outputs are checkpointed.
    let mut args = vec!["run", "demo", "--out", b.to_str().unwrap(), "-q"];
    args.extend_from_slice(SCENE);
    args.extend_from_slice(model);
    let mut child = Command::new(env!("CARGO_BIN_EXE_shatter"))
        .args(&args)
        .spawn()
        .unwrap();
    let start = Instant::now();
    while checkpoint_index(&b).is_none_or(|k| k < 4) {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no checkpoint written"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(b.join("run.json")).unwrap()).unwrap();
    assert_eq!(
        run["status"], "running",
        "the run must have been killed before it finished"
    );
    // Every file left behind is complete: the summary's rows all parse.
    let (_, rows) = csv(&b.join("summary.csv"));
    assert!(
        rows.iter()
            .all(|r| r.iter().all(|v| v.parse::<f64>().is_ok()))
    );

    // The recording cut by the kill decodes up to its last frame, and holds
    // every output the checkpoint claims.
    #[cfg(feature = "rerun")]
    let name = if model.is_empty() { "hydro" } else { "solid" };
    #[cfg(feature = "rerun")]
    let checkpointed = checkpoint_index(&b).unwrap() as usize;
    #[cfg(feature = "rerun")]
    let cut_times = {
        let (c, _) = crate::common::rrd::read(&b.join("run.rrd"));
        let t = c.times["/{m}/particles".replace("{m}", name).as_str()].clone();
        assert!(
            t.len() > checkpointed,
            "{} frames, checkpoint {checkpointed}",
            t.len()
        );
        t
    };

    resume_matches(&a, &b, &[]);
    // The continuation records to its own file under the same recording id;
    // together the two hold every output of the uninterrupted run.
    #[cfg(feature = "rerun")]
    {
        let key = "/{m}/particles".replace("{m}", name);
        let (whole, _) = crate::common::rrd::read(&a.join("run.rrd"));
        let cont = b.join(format!("run.resume-{:06}.rrd", checkpointed + 1));
        let (rest, complete) = crate::common::rrd::read(&cont);
        assert!(complete);
        let mut both = cut_times;
        both.extend(rest.times[&key].iter().copied());
        assert_eq!(both, whole.times[&key]);
    }
}

#[test]
fn resume_without_a_run_is_a_clear_error() {
    let root = tempfile::tempdir().unwrap();
    let out = shatter(&["resume", root.path().to_str().unwrap(), "-q"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("cannot resume") && err.contains("run.json"),
        "{err}"
    );
}

/// A summary.csv cut inside the rows the checkpoint was written after (an
/// edit: a kill cannot, each row being flushed before its checkpoint) is
/// refused and left as it was; resume kept the cut row and went on after it.
/// A cut row after the checkpoint's, as a kill leaves, is dropped.
#[test]
fn a_summary_cut_before_its_checkpoint_is_refused() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("sod");
    let d = dir.to_str().unwrap();
    shatter_ok(&["run", "sod", "--out", d, "-q"]);
    let path = dir.join("summary.csv");
    let whole = std::fs::read_to_string(&path).unwrap();
    let cut = &whole[..whole.len() - 40];
    std::fs::write(&path, cut).unwrap();
    let out = shatter(&["resume", d, "-q", "--t-end-s", "0.25"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("summary.csv: the header and the 11 rows up to the checkpoint are not all there whole (11 whole lines of 12)"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&path).unwrap(), cut);
    std::fs::write(&path, format!("{whole}0.22,0.0004")).unwrap();
    shatter_ok(&["resume", d, "-q", "--t-end-s", "0.25"]);
    let resumed = std::fs::read_to_string(&path).unwrap();
    assert!(
        resumed.starts_with(&whole),
        "the rows before are kept whole"
    );
    assert_eq!(
        resumed.lines().count(),
        12 + 3,
        "rows at 0.22, 0.24 and 0.25"
    );
}

/// A checkpoint changed on disk (one byte) is refused and the run's folder
/// left as it was: it resumed from a state nobody computed, or panicked on
/// a material index beyond the table.
#[test]
fn a_damaged_checkpoint_is_refused_and_nothing_is_touched() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("sod");
    let d = dir.to_str().unwrap();
    shatter_ok(&["run", "sod", "--out", d, "-q", "--t-end-s", "0.05"]);
    let files = [
        "checkpoint.bin",
        "summary.csv",
        "run.json",
        "snapshots/000000.csv",
    ];
    let read = || files.map(|f| std::fs::read(dir.join(f)).unwrap());
    let mut ckp = std::fs::read(dir.join("checkpoint.bin")).unwrap();
    let k = ckp.len() / 3;
    ckp[k] ^= 1;
    std::fs::write(dir.join("checkpoint.bin"), &ckp).unwrap();
    let before = read();
    let out = shatter(&["resume", d, "-q", "--t-end-s", "0.06"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("checkpoint.bin: checkpoint is damaged: its checksum does not match"),
        "{err}"
    );
    assert!(read() == before, "the folder is left as it was");
}

/// Snapshots deleted before a resume: it goes on (they are not needed to
/// continue) and says which are gone, where it said nothing.
#[test]
fn a_resume_names_the_snapshots_that_are_gone() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("sod");
    let d = dir.to_str().unwrap();
    shatter_ok(&[
        "run",
        "sod",
        "--out",
        d,
        "-q",
        "--t-end-s",
        "0.1",
        "--snapshots",
    ]);
    let snap = |k: usize| dir.join("snapshots").join(format!("{k:06}.csv"));
    assert!(snap(5).is_file() && !snap(6).exists(), "outputs 0 to 5");
    let kept = shatter_ok(&["resume", d, "-q", "--t-end-s", "0.12"]);
    let err = String::from_utf8_lossy(&kept.stderr);
    assert!(!err.contains("missing"), "{err}");
    for k in [2, 3] {
        std::fs::remove_file(snap(k)).unwrap();
    }
    let gaps = shatter_ok(&["resume", d, "-q", "--t-end-s", "0.14"]);
    let err = String::from_utf8_lossy(&gaps.stderr);
    assert!(
        err.contains("2 of the 7 snapshots before the checkpoint are missing")
            && err.contains(&format!(
                "(the first {}, the last {})",
                snap(2).display(),
                snap(3).display()
            )),
        "{err}"
    );
    assert!(snap(7).is_file(), "the run went on");
}

/// `resume --t-end-s` extends a finished run: the extension ends bit for bit
/// where a run made to the later end in one go ends, and an end before the
/// checkpoint is refused with the times named.
#[test]
fn finished_run_extends_bit_identically() {
    let root = tempfile::tempdir().unwrap();
    let scene = [
        "demo",
        "--set",
        "setup.particles=800",
        "--threads",
        "2",
        "--no-rrd",
    ];
    let (a, b) = one_go_and_shorter(root.path(), &scene, "3000", "6000");
    let out = shatter(&["resume", b.to_str().unwrap(), "-q", "--t-end-s", "2000"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--t-end-s") && err.contains("3000") && err.contains("2000"),
        "{err}"
    );
    // An end that asks for more outputs than any run may, refused as in
    // `run`, before anything is written.
    let out = shatter(&["resume", b.to_str().unwrap(), "-q", "--t-end-s", "1e12"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("key `time.output_interval_s`") && err.contains("at most 1000000"),
        "{err}"
    );
    let run = resume_matches(&a, &b, &["--t-end-s", "6000"]);
    assert_eq!(run["scenario"]["time"]["t_end_s"], 6000.0);
}

/// A resume reads its materials back from run.json: a constant that needs
/// all 17 digits (here A = 26700000000.000034 Pa) comes back bit for bit,
/// so the extension still ends where one run to the later end ends.
/// serde_json's default float parser read it one unit in the last place
/// off, and the resumed run drifted from line 13 of its summary on.
#[test]
fn a_constant_that_needs_every_digit_resumes_bit_identically() {
    let root = tempfile::tempdir().unwrap();
    let basalt = std::fs::read_to_string(repo("assets/materials/basalt.toml")).unwrap();
    let basalt = basalt.replace("bulk_a_pa = 26.7e9", "bulk_a_pa = 26700000000.000034");
    assert!(basalt.contains("26700000000.000034"));
    let file = root.path().join("basalt.toml");
    std::fs::write(&file, basalt).unwrap();
    let material = format!("materials.basalt.library={:?}", file.to_str().unwrap());
    let scene = [
        "demo",
        "--set",
        "setup.particles=800",
        "--set",
        &material,
        "--threads",
        "2",
        "--no-rrd",
    ];
    let (a, b) = one_go_and_shorter(root.path(), &scene, "3000", "6000");
    let run_b = resume_matches(&a, &b, &["--t-end-s", "6000"]);
    assert_eq!(
        run_b["materials"][0]["eos"]["bulk_a_pa"].as_f64(),
        Some(26700000000.000034)
    );
}

/// A run started by the shooting aim resumes from its checkpoint without
/// aiming again: the extension ends bit for bit where one run to the later
/// end ends, and run.json keeps the aim's record.
#[test]
fn a_shooting_aim_run_extends_bit_identically_and_keeps_its_aim() {
    let root = tempfile::tempdir().unwrap();
    let live = repo("scenarios/maindl2015/live.toml");
    let scene = [
        live.to_str().unwrap(),
        "--snapshots",
        "--no-rrd",
        "--threads",
        "2",
    ];
    // 1200 s is past the first contact (about 650 s), so the aim is done.
    let (a, b) = one_go_and_shorter(root.path(), &scene, "1200", "2520");
    let run_b = resume_matches(&a, &b, &["--t-end-s", "2520"]);
    let run_a: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("run.json")).unwrap()).unwrap();
    assert!(run_a["aim"]["tries"].as_array().unwrap().len() >= 2);
    assert_eq!(run_a["aim"], run_b["aim"]);
}

/// A run into a folder that holds an earlier run replaces it whole: a
/// shorter 1D run into the folder of a 3D collision kept the collision's
/// later snapshots (which `shatter plot` and `bench tree` took for its
/// own), its outcome.json and run.rrd, and its checkpoint until the first
/// output. The replacement says so on stderr.
#[test]
fn a_run_into_an_earlier_run_s_folder_replaces_it_whole() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("d");
    let out = out.to_str().unwrap();
    let collision = [
        "run",
        "demo",
        "--particles",
        "400",
        "--t-end-s",
        "120",
        "--set",
        "time.output_interval_s=30",
        "--snapshots",
        "-q",
        "--out",
        out,
    ];
    shatter_ok(&collision);
    // The sorted names in `dir`.
    let names = |dir: &Path| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    };
    let listing = |sub: &str| names(&Path::new(out).join(sub));
    let before = listing("");
    for f in ["outcome.json", "run.rrd", "checkpoint.bin"] {
        assert!(before.iter().any(|x| x == f), "{f} in {before:?}");
    }
    assert_eq!(listing("snapshots").len(), 5);
    // Something of the user's in the folder is theirs to keep.
    std::fs::write(Path::new(out).join("notes.txt"), "mine").unwrap();
    std::fs::write(Path::new(out).join("snapshots").join("x.csv"), "mine").unwrap();
    let o = shatter_ok(&["run", "sod", "-q", "--out", out]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("holds an earlier run: this run replaces its snapshots"),
        "{err}"
    );
    assert_eq!(
        listing(""),
        [
            "checkpoint.bin",
            "notes.txt",
            "run.json",
            "snapshots",
            "summary.csv"
        ]
    );
    // Exactly the snapshots of the same run into a fresh folder.
    let fresh = dir.path().join("fresh");
    shatter_ok(&["run", "sod", "-q", "--out", fresh.to_str().unwrap()]);
    let mut want = names(&fresh.join("snapshots"));
    want.push("x.csv".into());
    want.sort();
    assert!(want.len() < 15, "{want:?}");
    assert_eq!(listing("snapshots"), want);
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(Path::new(out).join("run.json")).unwrap())
            .unwrap();
    assert_eq!(run["scenario"]["run"]["name"], "sod", "{run}");
    // And they are the fresh run's, byte for byte.
    for f in want.iter().filter(|f| *f != "x.csv") {
        let snap = |d: &Path| std::fs::read(d.join("snapshots").join(f)).unwrap();
        assert!(
            snap(&fresh) == snap(Path::new(out)),
            "{f} differs from the fresh run's"
        );
    }
}

/// The kernel-sum density (`sph.density = "summation"`) is summed again
/// from the checkpoint's positions, so an extended run ends bit for bit
/// where one run to the later end does.
#[test]
fn a_summation_density_run_extends_bit_identically() {
    let root = tempfile::tempdir().unwrap();
    let scene = repo("scenarios/validation/toro1.toml");
    let scene = [
        scene.to_str().unwrap(),
        "--set",
        "sph.density=summation",
        "--no-rrd",
    ];
    let (a, b) = one_go_and_shorter(root.path(), &scene, "0.2", "0.4");
    shatter_ok(&["resume", b.to_str().unwrap(), "-q", "--t-end-s", "0.4"]);
    for file in ["summary.csv", "snapshots/000020.csv"] {
        let (x, y) = (
            std::fs::read(a.join(file)).unwrap(),
            std::fs::read(b.join(file)).unwrap(),
        );
        assert!(x == y, "{file} differs after resume");
    }
}

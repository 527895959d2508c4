//! The same scenario and build give bit-identical snapshots with 1 and 2
//! threads (gather loops, fixed-order reductions, deterministic sorting).

use crate::common::*;

fn run(scene: &str, threads: &str, extra: &[&str]) -> (Vec<u8>, Vec<u8>) {
    let dir = tempfile::tempdir().unwrap();
    let mut args = vec![
        "run",
        scene,
        "--out",
        dir.path().to_str().unwrap(),
        "-q",
        "--threads",
        threads,
    ];
    args.extend_from_slice(extra);
    shatter_ok(&args);
    let snaps = dir.path().join("snapshots");
    let mut last: Vec<_> = std::fs::read_dir(&snaps)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    last.sort();
    (
        std::fs::read(last.last().unwrap()).unwrap(),
        std::fs::read(dir.path().join("summary.csv")).unwrap(),
    )
}

/// Sod's tube, and Toro's test 3 with the corrected pressure gradient and
/// the kernel-sum density.
#[test]
fn shock_tubes_are_bit_identical_across_thread_counts() {
    for path in [
        "scenarios/validation/sod.toml",
        "scenarios/validation/toro3.toml",
    ] {
        let scene = repo(path);
        let a = run(scene.to_str().unwrap(), "1", &[]);
        let b = run(scene.to_str().unwrap(), "2", &[]);
        assert!(a.0 == b.0, "{path}: final snapshots differ");
        assert!(a.1 == b.1, "{path}: summaries differ");
    }
}

/// With the integrated density (eq. 1), with the kernel sum, with the
/// artificial conductivity of either signal speed, and with the corrected
/// pressure gradient.
#[test]
fn blast_3d_is_bit_identical_across_thread_counts() {
    let scene = repo("scenarios/validation/sedov.toml");
    let standard = "sph.pressure_gradient=standard";
    for [density, conduction, signal, gradient] in [
        [
            "sph.density=continuity",
            "sph.conductivity_alpha=0",
            "sph.conductivity_signal=pressure",
            standard,
        ],
        [
            "sph.density=summation",
            "sph.conductivity_alpha=0",
            "sph.conductivity_signal=pressure",
            standard,
        ],
        [
            "sph.density=continuity",
            "sph.conductivity_alpha=1",
            "sph.conductivity_signal=pressure",
            standard,
        ],
        [
            "sph.density=continuity",
            "sph.conductivity_alpha=1",
            "sph.conductivity_signal=velocity",
            standard,
        ],
        [
            "sph.density=continuity",
            "sph.conductivity_alpha=0",
            "sph.conductivity_signal=pressure",
            "sph.pressure_gradient=corrected",
        ],
    ] {
        let extra = [
            "--set",
            "setup.particles_per_side=12",
            "--set",
            "setup.blast_center_m=[0.02,0.01,-0.03]",
            "--set",
            density,
            "--set",
            conduction,
            "--set",
            signal,
            "--set",
            gradient,
            "--t-end-s",
            "0.005",
        ];
        let scheme = format!("{density}, {conduction}, {signal}, {gradient}");
        let a = run(scene.to_str().unwrap(), "1", &extra);
        let b = run(scene.to_str().unwrap(), "2", &extra);
        assert!(a.0 == b.0, "{scheme}: final snapshots differ");
        assert!(a.1 == b.1, "{scheme}: summaries differ");
        let c = run(scene.to_str().unwrap(), "2", &extra);
        assert!(b.0 == c.0, "{scheme}: two runs with 2 threads differ");
    }
}

/// The solid model (stress, flaws seeded from the seed, damage) on the
/// tension rod and on a collision with self-gravity.
#[test]
fn solid_model_is_bit_identical_across_thread_counts() {
    let rod = repo("scenarios/validation/tension_rod.toml");
    let a = run(rod.to_str().unwrap(), "1", &[]);
    let b = run(rod.to_str().unwrap(), "2", &[]);
    assert!(a.0 == b.0, "tension rod: final snapshots differ");
    assert!(a.1 == b.1, "tension rod: summaries differ");
    let extra = [
        "--set",
        "run.model=solid",
        "--set",
        "setup.particles=800",
        "--t-end-s",
        "4800",
    ];
    let a = run("demo", "1", &extra);
    let b = run("demo", "2", &extra);
    assert!(a.0 == b.0, "solid collision: final snapshots differ");
    assert!(a.1 == b.1, "solid collision: summaries differ");
}

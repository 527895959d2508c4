//! Fuzzing the scenario loader and the `--set` overrides for panics: every
//! mutation of a shipped scenario either loads (and then sets up and takes
//! a step without a panic) or is refused with an error; never a panic.

use proptest::prelude::*;
use shatter::material::Material;
use shatter::scenario::{ModelKind, Scenario, parse_scenario};

const SCENES: &[&str] = &[
    include_str!("../../scenarios/validation/sod.toml"),
    include_str!("../../scenarios/validation/sedov.toml"),
    include_str!("../../scenarios/validation/rings.toml"),
    include_str!("../../scenarios/validation/tension_rod.toml"),
    include_str!("../../scenarios/validation/elastic_wave.toml"),
    include_str!("../../scenarios/maindl2015/demo.toml"),
    include_str!("../../scenarios/hard/far_ejecta.toml"),
];

/// Keys for `--set`: real ones, deeper ones, array indices, tables, none.
const KEYS: &[&str] = &[
    "run.dimension",
    "run.model",
    "time.t_end_s",
    "time.output_interval_s",
    "sph.h_over_spacing",
    "sph.smoothing_length_m",
    "setup.particles",
    "setup.spacing_m",
    "setup.bodies.0.radius_m",
    "setup.bodies.1.center_m",
    "setup.bodies.5.radius_m",
    "setup.size_m",
    "setup.size_m.1",
    "setup.grip_layers",
    "setup.left.rho_kgm3",
    "setup.x_max_m",
    "impact.v0_mps",
    "impact.b0_km",
    "impact.angle_deg",
    "gravity.theta",
    "materials.rock.strength.shear_modulus_pa",
    "solid.damage",
    "time_step.dt_min_s",
    "setup",
    "nonsense",
];

/// Values that break naive parsers and validators.
const NASTY: &[&str] = &[
    "-1",
    "0",
    "1e400",
    "-1e400",
    "nan",
    "inf",
    "-inf",
    "1e-320",
    "99999999999999",
    "\"x\"",
    "\"\"",
    "[1, 2]",
    "[]",
    "{ a = 1 }",
    "{}",
    "true",
    "2.5",
    "-0.0",
    "\"solid\"",
    "\"hydro\"",
    "3",
    "4",
    "1e30",
    "[1e9, -1e9, 0]",
];

/// Loads (and, when small enough, sets up and steps once) a scenario;
/// panics propagate. (A set-up that loaded but panicked in its first step,
/// an infinite shock tube in the neighbour grid, was found by stepping.)
fn exercise(text: &str, overrides: &[String]) {
    let Ok((s, m)) = parse_scenario(text, "fuzz.toml", overrides, None) else {
        return;
    };
    if s.setup.particle_count(s.run.dimension) > 5000 {
        return;
    }
    match s.run.dimension {
        1 => step_once::<1>(&s, &m),
        2 => step_once::<2>(&s, &m),
        _ => step_once::<3>(&s, &m),
    }
}

/// Builds the scene in its model and takes one step; errors are answers.
fn step_once<const D: usize>(s: &Scenario, m: &[Material]) {
    match s.run.model {
        ModelKind::Hydro => {
            if let Ok(mut sim) = shatter::run::simulation::<D>(s, m) {
                let _ = sim.step(f64::INFINITY);
            }
        }
        ModelKind::Solid => {
            if let Ok(mut sim) = shatter::run::solid_simulation::<D>(s, m) {
                let _ = sim.step(f64::INFINITY);
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// A value on a random line replaced by a nasty one.
    #[test]
    fn value_replaced(scene in 0..SCENES.len(), line in 0usize..200, v in 0..NASTY.len()) {
        let text = SCENES[scene];
        let lines: Vec<&str> = text.lines().collect();
        let k = line % lines.len();
        let mut out = String::new();
        for (i, l) in lines.iter().enumerate() {
            if i == k {
                if let Some((key, _)) = l.split_once('=') {
                    out.push_str(&format!("{key}= {}", NASTY[v]));
                } else {
                    out.push_str(l);
                }
            } else {
                out.push_str(l);
            }
            out.push('\n');
        }
        exercise(&out, &[]);
    }

    /// Random bytes written over the text, lines dropped.
    #[test]
    fn bytes_mangled(scene in 0..SCENES.len(), edits in prop::collection::vec((0usize..4000, any::<u8>()), 1..6), drop in 0usize..200) {
        let mut bytes = SCENES[scene].as_bytes().to_vec();
        for (at, b) in edits {
            let i = at % bytes.len();
            bytes[i] = b;
        }
        let text = String::from_utf8_lossy(&bytes).to_string();
        let kept: String = text
            .lines()
            .enumerate()
            .filter(|(i, _)| *i != drop)
            .map(|(_, l)| format!("{l}\n"))
            .collect();
        exercise(&kept, &[]);
    }

    /// `--set` with random keys (real ones, deeper ones, array indices) and values.
    #[test]
    fn overrides(scene in 0..SCENES.len(), keys in prop::collection::vec((0..KEYS.len(), 0..NASTY.len()), 1..4)) {
        let o: Vec<String> = keys.iter().map(|(k, v)| format!("{}={}", KEYS[*k], NASTY[*v])).collect();
        exercise(SCENES[scene], &o);
    }
}

/// Every key with every nasty value, one `--set` at a time, in every scene:
/// no draw is left to chance (`setup.x_max_m=inf` panicked in sod's first
/// step).
#[test]
fn every_key_with_every_nasty_value() {
    for scene in SCENES {
        for key in KEYS {
            for v in NASTY {
                exercise(scene, &[format!("{key}={v}")]);
            }
        }
    }
}

/// The command line itself: random subcommands, flags and values never
/// panic; the exit code is 0, 1 (a run failed) or 2 (bad input).
#[test]
fn command_line_never_panics() {
    const WORDS: &[&str] = &[
        "run",
        "resume",
        "validate",
        "eos",
        "plot",
        "sweep",
        "catalog",
        "gui",
        "--list",
        "--jobs",
        "--rrd",
        "--no-rrd",
        "--rrd-every",
        "--preset",
        "--out",
        "--set",
        "--threads",
        "--particles",
        "--t-end-s",
        "--frames",
        "--color",
        "--rho",
        "--u",
        "--json",
        "-q",
        "sod",
        "demo",
        "basalt",
        "ice",
        "nonsense",
        "0",
        "-1",
        "2",
        "1e-3",
        "nan",
        "inf",
        "time.t_end_s=1e-3",
        "run.model=solid",
        "setup.particles=0",
        "=",
        "",
        "--",
        "damage",
        "1,2",
        "/dev/null",
    ];
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig::with_cases(60));
    let words = prop::collection::vec(0..WORDS.len(), 1..7);
    runner
        .run(&words, |w| {
            let mut args: Vec<String> = w.iter().map(|&k| WORDS[k].to_string()).collect();
            // Keep any run that starts short and in a scratch folder.
            args.extend(["--t-end-s".into(), "1e-3".into(), "--out".into()]);
            args.push(out.to_str().unwrap().into());
            // In the scratch folder: a word taken for a path (`--rrd gui`)
            // wrote its file into the repository.
            let o = std::process::Command::new(env!("CARGO_BIN_EXE_shatter"))
                .args(&args)
                .current_dir(dir.path())
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            prop_assert!(!err.contains("panicked"), "{args:?}: {err}");
            prop_assert!(
                matches!(o.status.code(), Some(0..=2)),
                "{args:?}: {:?} {err}",
                o.status
            );
            Ok(())
        })
        .unwrap();
}

/// Found by `value_replaced`: a spacing of 2.5 m under a 100 km body asks
/// for about 3e11 particles; validation must refuse it from the volume,
/// before it enumerates (and stores) the lattice. Found by `overrides` (a
/// run of the suite that never ended): the check that each body holds a
/// site scanned such a lattice point by point, 28 s for the 2.5 m spacing
/// and for ever for a body of 1e14 m; now the count refuses both first,
/// and says so without the saturated count (it said "gives
/// 18446744073709551615 particles").
#[test]
fn an_absurd_lattice_is_refused_before_it_is_built() {
    let text = SCENES[6].replace("spacing_m = 10000.0", "spacing_m = 2.5");
    let Err(err) = parse_scenario(&text, "far_ejecta.toml", &[], None) else {
        panic!("a 3e11-particle lattice was accepted");
    };
    let msg = err.to_string();
    assert!(
        msg.contains("key `setup.spacing_m`: gives more than 50000000 particles; allowed: 1 to"),
        "{msg}"
    );
    // A 1e14 m body at the 10 km spacing, the other body moved clear of it.
    let huge = [
        "setup.bodies.0.radius_m=1e14".to_string(),
        "setup.bodies.1.center_m=[1e15, 0.0, 0.0]".to_string(),
    ];
    let Err(err) = parse_scenario(SCENES[6], "far_ejecta.toml", &huge, None) else {
        panic!("a 4e27-particle lattice was accepted");
    };
    let msg = err.to_string();
    assert!(
        msg.contains("key `setup.spacing_m`: gives more than 50000000 particles"),
        "{msg}"
    );
}

//! Bad input gets a clear error naming file, line and key, and exit code 2;
//! a blow-up stops the run naming particle, quantity and time, after
//! writing the last good state. Never a panic.

use crate::common::*;
use std::path::Path;

/// Line (1-based) of the first occurrence of `fragment` in sod.toml.
fn line_of(fragment: &str) -> usize {
    let text = std::fs::read_to_string(repo("scenarios/validation/sod.toml")).unwrap();
    text[..text.find(fragment).unwrap()].matches('\n').count() + 1
}

fn write_variant(dir: &Path, name: &str, from: &str, to: &str) -> String {
    let text = std::fs::read_to_string(repo("scenarios/validation/sod.toml")).unwrap();
    assert!(text.contains(from), "fixture text `{from}` not in sod.toml");
    let path = dir.join(name);
    std::fs::write(&path, text.replacen(from, to, 1)).unwrap();
    path.to_str().unwrap().to_string()
}

/// Runs and returns stderr, asserting exit code 2 and no panic.
fn input_error(args: &[&str]) -> String {
    let out = shatter(args);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.starts_with("error: "), "{err}");
    err
}

/// Asserts that `err` says each of `wants`.
fn says(err: &str, wants: &[&str]) {
    for w in wants {
        assert!(err.contains(w), "`{w}` missing in: {err}");
    }
}

#[test]
fn scenario_errors_name_file_line_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    let cases = [
        // (file name, replace, by, line offset from `replace`, expected fragments)
        (
            "unknown.toml",
            "t_end_s = 0.2\n",
            "t_end_s = 0.2\nfoo_s = 3\n",
            1,
            vec!["key `time.foo_s`", "unknown field", "expected one of"],
        ),
        (
            "type.toml",
            "t_end_s = 0.2",
            "t_end_s = \"soon\"",
            0,
            vec!["key `time.t_end_s`", "invalid type"],
        ),
        (
            "density.toml",
            "left = { rho_kgm3 = 1.0",
            "left = { rho_kgm3 = -1.0",
            0,
            vec!["key `setup.left.rho_kgm3`", "positive"],
        ),
        (
            "zero.toml",
            "left = { rho_kgm3 = 1.0",
            "left = { rho_kgm3 = 0.0",
            0,
            vec!["key `setup.left.rho_kgm3`", "positive"],
        ),
        (
            "material.toml",
            "eos = { kind = \"ideal_gas\", gamma = 1.4 }",
            "library = \"granite\"",
            0,
            vec!["material `gas`", "`granite`", "`basalt`, `ice`"],
        ),
        (
            "gamma.toml",
            "gamma = 1.4",
            "gamma = 0.5",
            0,
            vec!["materials.gas.eos.gamma", "must be > 1"],
        ),
        (
            "count.toml",
            "particles = 1000 ",
            "particles = 0 ",
            0,
            vec!["key `setup.particles`"],
        ),
        (
            "absurd.toml",
            "particles = 1000 ",
            "particles = 900000000000 ",
            0,
            vec!["key `setup.particles`", "allowed"],
        ),
        // An infinite tube panicked in the neighbour grid.
        (
            "tube.toml",
            "x_max_m = 1.0",
            "x_max_m = inf",
            0,
            vec!["key `setup.x_max_m`", "must be a finite position"],
        ),
        // A floor above the cap stopped the run at its first step.
        (
            "floor.toml",
            "dt_min_s = 1e-12",
            "dt_min_s = 3.0",
            0,
            vec!["key `time_step.dt_min_s`", "above dt_max_s"],
        ),
        // A relative energy limit without a floor stopped cold scenes at once.
        (
            "heat.toml",
            "max_rel_change_u = 0.0",
            "max_rel_change_u = 0.1",
            1,
            vec!["key `time_step.u_floor_jkg`", "cold particle"],
        ),
        // In `[setup]` and an `eos` (tables serde reads whole to find their
        // `kind`) an error was put on the table's first line, with no key.
        (
            "whole.toml",
            "particles = 1000 ",
            "particles = 1000.0 ",
            0,
            vec!["key `setup.particles`", "floating point `1000.0`"],
        ),
        (
            "setup_field.toml",
            "particles = 1000 ",
            "particles = 1000\nparticle_count = 3\n",
            1,
            vec!["key `setup.particle_count`", "unknown field"],
        ),
        (
            "inline.toml",
            "left = { rho_kgm3 = 1.0",
            "left = { rho_kgm3 = \"dense\"",
            0,
            vec!["key `setup.left.rho_kgm3`", "invalid type: string"],
        ),
        (
            "gas.toml",
            "gamma = 1.4",
            "gamma = \"air\"",
            0,
            vec!["key `materials.gas.eos.gamma`", "expected f64"],
        ),
        // A name given a number was told only "wanted string or table".
        (
            "kernel.toml",
            "kernel = \"cubic_spline\"",
            "kernel = 2",
            0,
            vec![
                "key `sph.kernel`",
                "wanted a name: expected `cubic_spline` or `wendland_c2`",
            ],
        ),
        // Serde wrote 1e308 out in 309 digits.
        (
            "digits.toml",
            "particles = 1000 ",
            "particles = 1e308 ",
            0,
            vec!["key `setup.particles`", "floating point `1e308`"],
        ),
        ("syntax.toml", "[sph]", "[sph", 0, vec!["unclosed table"]),
        (
            "gradient.toml",
            "pressure_gradient = \"standard\"",
            "pressure_gradient = \"sideways\"",
            0,
            vec![
                "key `sph.pressure_gradient`",
                "expected `standard` or `corrected`",
            ],
        ),
        (
            "density.toml",
            "density = \"continuity\"",
            "density = \"measured\"",
            0,
            vec!["key `sph.density`", "expected `continuity` or `summation`"],
        ),
        (
            "conductivity.toml",
            "density = \"continuity\"",
            "density = \"continuity\"\nconductivity_alpha = 5.0",
            1,
            vec![
                "key `sph.conductivity_alpha`",
                "must lie in [0, 2]",
                "got 5",
            ],
        ),
        (
            "model.toml",
            "model = \"hydro\"",
            "model = \"plasma\"",
            0,
            vec!["key `run.model`", "expected `hydro`"],
        ),
    ];
    for (name, from, to, offset, fragments) in cases {
        let line = line_of(from) + offset;
        let path = write_variant(dir.path(), name, from, to);
        let err = input_error(&["run", &path, "--out", out, "-q"]);
        assert!(
            err.contains(&format!("{name}:{line}")),
            "{name}: no line {line} in: {err}"
        );
        for f in fragments {
            assert!(err.contains(f), "{name}: `{f}` missing in: {err}");
        }
        assert!(!err.contains("000000000000"), "{name}: {err}");
    }
}

/// Runs `scene` with the overrides `sets`, asserting exit code 2, every
/// fragment in the message, and nothing written.
fn refused_overrides(scene: &str, sets: &[&str], fragments: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let mut args = vec!["run", scene];
    for set in sets {
        args.extend(["--set", set]);
    }
    args.extend(["--out", out.to_str().unwrap(), "-q"]);
    let err = input_error(&args);
    for f in fragments {
        assert!(err.contains(f), "{sets:?}: `{f}` missing in: {err}");
    }
    assert!(
        !out.exists(),
        "{sets:?}: nothing is written for a refused scene"
    );
}

#[test]
fn the_hydro_model_s_own_options_are_refused_for_the_solid_model() {
    for (set, key) in [
        (
            "sph.pressure_gradient=corrected",
            "key `sph.pressure_gradient`",
        ),
        ("sph.density=summation", "key `sph.density`"),
        ("sph.conductivity_alpha=1", "key `sph.conductivity_alpha`"),
    ] {
        refused_overrides(
            "demo",
            &["run.model=solid", set],
            &[key, "hydro model only"],
        );
    }
}

/// The conductivity's pressure signal speed follows pressure jumps, so it
/// would conduct down a self-gravitating body's pressure gradient (the
/// refusal names the velocity signal, which self-gravity allows); and its
/// coefficient has a range.
#[test]
fn artificial_conductivity_is_refused_with_self_gravity_or_out_of_range() {
    let sedov = repo("scenarios/validation/sedov.toml");
    let sedov = sedov.to_str().unwrap();
    let key = "key `sph.conductivity_alpha`";
    refused_overrides(
        "demo",
        &["sph.conductivity_alpha=1"],
        &[
            key,
            "self-gravitating",
            "sph.conductivity_signal = \"velocity\"",
        ],
    );
    refused_overrides(
        "demo",
        &["sph.conductivity_alpha=1", "sph.conductivity_signal=sound"],
        &["sph.conductivity_signal", "pressure", "velocity"],
    );
    refused_overrides(
        sedov,
        &["sph.conductivity_alpha=-0.5"],
        &[key, "must lie in [0, 2]", "-0.5"],
    );
    refused_overrides(
        sedov,
        &["sph.conductivity_alpha=nan"],
        &[key, "must lie in [0, 2]"],
    );
}

/// The kernel-sum density reads about half the density at a free surface:
/// harmless for a gas, a spurious tension for a condensed material.
#[test]
fn the_kernel_sum_density_is_refused_where_a_material_is_not_a_gas() {
    refused_overrides(
        "demo",
        &["sph.density=summation"],
        &["key `sph.density`", "ideal gas", "material `basalt`"],
    );
}

#[test]
fn override_and_file_errors() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    let err = input_error(&["run", "sod", "--out", out, "-q", "--set", "time.t_end_s=-1"]);
    assert!(
        err.contains("key `time.t_end_s`") && err.contains("(with --set)"),
        "{err}"
    );
    // An output interval a unit slip too small: refused, not a disk filled
    // with rows and snapshots.
    let err = input_error(&[
        "run",
        "demo",
        "--out",
        out,
        "-q",
        "--set",
        "time.output_interval_s=1e-9",
    ]);
    assert!(
        err.contains("key `time.output_interval_s`") && err.contains("at most 1000000"),
        "{err}"
    );
    assert!(!Path::new(out).exists(), "nothing is written for it");
    let err = input_error(&["run", "sod", "--out", out, "-q", "--set", "nonsense"]);
    assert!(
        err.contains("--set nonsense") && err.contains("KEY.PATH=VALUE"),
        "{err}"
    );
    let err = input_error(&["run", "sod", "--out", out, "-q", "--set", "setup.left=3"]);
    assert!(err.contains("is a table"), "{err}");
    for (set, says) in [
        ("a..b=1", "the key path is empty or has an empty part"),
        ("=1", "the key path is empty or has an empty part"),
        // It was read as the empty string and refused as a string.
        ("time.t_end_s=", "no value after `=`"),
        ("run.name= ", "no value after `=`"),
    ] {
        let err = input_error(&["run", "sod", "--out", out, "-q", "--set", set]);
        assert!(err.contains(&format!("--set {set}: {says}")), "{err}");
    }
    // Two --sets of one key: the last won without a word.
    for cmd in [&["run", "demo", "--out", out][..], &["validate", "sod"][..]] {
        let err = input_error(
            &[
                cmd,
                &["--set", "time.t_end_s=1", "--set", "time.t_end_s = 2"][..],
            ]
            .concat(),
        );
        assert!(
            err.contains("--set time.t_end_s=1 and --set time.t_end_s = 2 both set time.t_end_s"),
            "{err}"
        );
    }
    // A flag and a --set of its key: the flag won without a word.
    for (flag, v, set) in [
        ("--particles", "400", "setup.particles=800"),
        ("--t-end-s", "600", "time.t_end_s=900"),
    ] {
        let err = input_error(&["run", "demo", "--out", out, "-q", flag, v, "--set", set]);
        assert!(
            err.contains(&format!("{flag} and --set {set} both set")),
            "{err}"
        );
    }
    let err = input_error(&["run", "/definitely/missing.toml", "--out", out, "-q"]);
    assert!(
        err.contains("cannot read scenario /definitely/missing.toml"),
        "{err}"
    );
    let live = repo("scenarios/maindl2015/live.toml");
    let live = live.to_str().unwrap();
    // (scene, --set, what the error must say)
    let cases: &[(&str, &str, &[&str])] = &[
        // Gravity sub-stepping: a count from 1 to 64, leapfrog only.
        (
            "maindl2015",
            "gravity.substeps=0",
            &["key `gravity.substeps`", "1 to 64"],
        ),
        (
            "maindl2015",
            "time.integrator=\"rk2\"",
            &["gravity.substeps", "leapfrog"],
        ),
        // The start geometry is checked with the scenario, so its errors
        // carry the key's line (they had none when found while building).
        (
            "maindl2015",
            "impact.r0_km=500",
            &["(with --set):", ": key `impact.r0_km`: the bodies overlap"],
        ),
        (
            "maindl2015",
            "impact.b0_km=1e9",
            &["(with --set):", ": key `impact.b0_km`: must be smaller"],
        ),
        (
            "sod",
            "time_step.cfl=1.5",
            &["key `time_step.cfl`", "at most 1"],
        ),
        // Presets: the known names, and only for collision scenes.
        (
            "maindl2015",
            "run.preset=fast",
            &["key `run.preset`", "`interactive`, `survey`, `publication`"],
        ),
        ("sod", "run.preset=survey", &["collision", "shock_tube"]),
        // The contact form's aim: a known name, not on the paper's form,
        // and tolerances only for the shooting aim, each positive.
        (
            live,
            "impact.aim=sideways",
            &["key `impact.aim`", "`lattices`", "`shoot`"],
        ),
        (
            "maindl2015",
            "impact.aim=shoot",
            &["key `impact.aim`", "paper's form"],
        ),
        (
            live,
            "impact={ angle_deg = 45.0, speed_vesc = 1.5, aim_tolerance_deg = 0.5 }",
            &["key `impact.aim_tolerance_deg`", "aim = \"shoot\""],
        ),
        (
            live,
            "impact={ angle_deg = 45.0, speed_vesc = 1.5, aim_tolerance_speed = 1e-2 }",
            &["key `impact.aim_tolerance_speed`", "aim = \"shoot\""],
        ),
        (
            live,
            "impact.aim_tolerance_speed=-1e-3",
            &["key `impact.aim_tolerance_speed`", "positive"],
        ),
        // A contact speed so far below escape that the bound orbit turns
        // back where the lattices already touch: the run started in
        // contact and reported an impact at 90 deg and 0.07 v_esc for
        // 45 deg at 0.1 (the lattices' aim), or every shooting try did.
        (
            live,
            "impact={ angle_deg = 45.0, speed_vesc = 0.1 }",
            &[
                "key `impact.speed_vesc`",
                "(0.100 v_esc) at 45 deg",
                "would start in contact",
            ],
        ),
        (
            live,
            "impact.speed_vesc=0.1",
            &[
                "key `impact.speed_vesc`",
                "every try (10) starts in contact",
            ],
        ),
        (
            live,
            "impact={ angle_deg = 45.0, speed_mps = 50.0, aim = \"shoot\" }",
            &[
                "key `impact.speed_mps`",
                "starts in contact",
                "allowed: a higher speed",
            ],
        ),
        // A start geometry on a scene that is not a collision would be ignored.
        (
            "sod",
            "impact.v0_mps=1000",
            &["key `impact`", "collision", "(with --set)"],
        ),
    ];
    for (scene, set, wants) in cases {
        says(
            &input_error(&["run", scene, "--out", out, "-q", "--set", set]),
            wants,
        );
        // Refused in loading or by the aim, none leaves a folder behind
        // (the aim's refusals came after the output folder was made).
        assert!(!Path::new(out).exists(), "{set} left {out}");
    }
    // A count of 0 is refused by every command, in one wording (validate
    // and resume ran --threads 0 on all cores, as rayon reads 0; --jobs 0
    // said "0 is not in 1..18446744073709551615"); so is a thread count far
    // beyond any machine's cores (`--threads 99999` spent minutes starting
    // OS threads for a 0.3-s scene).
    let max = shatter::run::max_threads();
    let too_many = (max + 1).to_string();
    let at_most = format!("at most {max} (1024, or four per core where that is more)");
    let at_least = "must be at least 1".to_string();
    let threaded: [&[&str]; 5] = [
        &["run", "sod", "--out", out, "-q"],
        &["validate", "sod"],
        &["resume", out],
        &["sweep", "grid.toml", "--out", out],
        &["bench", "tree", "--out", out],
    ];
    let mut cases: Vec<(&[&str], &str, &str, &String)> = Vec::new();
    for args in threaded {
        cases.push((args, "--threads <THREADS>", "0", &at_least));
        cases.push((args, "--threads <THREADS>", &too_many, &at_most));
    }
    let sweep = ["sweep", "grid.toml", "--out", out];
    let run = ["run", "sod", "--out", out];
    let bench = ["bench", "--out", out];
    cases.extend([
        (&sweep[..], "--jobs <JOBS>", "0", &at_least),
        (&run, "--rrd-every <N>", "0", &at_least),
        (&bench, "--particles <PARTICLES>", "0", &at_least),
        (&bench, "--threads <THREADS>", &too_many, &at_most),
    ]);
    for (args, flag, value, says) in cases {
        let name = flag.split(' ').next().unwrap();
        let err = input_error(&[args, &[name, value]].concat());
        assert!(
            err.contains(&format!("invalid value '{value}' for '{flag}': {says}")),
            "{args:?} {name}: {err}"
        );
    }
    assert!(max >= 1024);
    // The library holds runs to the same bound, before it writes anything.
    let (scn, materials) = crate::common::scenario("scenarios/validation/sod.toml", &[]);
    let opts = shatter::run::RunOptions {
        out_dir: Path::new(out).join("lib"),
        threads: Some(max + 1),
        ..shatter::run::RunOptions::default()
    };
    let e = shatter::run::run(&scn, &materials, &opts).unwrap_err();
    assert!(
        matches!(e, shatter::run::RunError::Threads { threads, .. } if threads == max + 1),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains(&format!("at most {max} are started")),
        "{e}"
    );
    assert!(!opts.out_dir.exists());
    // More threads than cores is allowed (the results are the same) but
    // slower, and the run says so in a plain-text log line.
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let many = (cores + 1).to_string();
    let o = shatter_ok(&[
        "run",
        "sod",
        "--out",
        out,
        "-q",
        "--t-end-s",
        "1e-3",
        "--threads",
        &many,
    ]);
    let log = String::from_utf8_lossy(&o.stderr);
    assert!(
        log.contains("more threads than cores") && !log.contains('\x1b'),
        "{log}"
    );
    // The solid model on a gas (no strength, no bulk modulus), and a
    // negative shear modulus: named material, key and what is allowed.
    let err = input_error(&["run", "sod", "--out", out, "-q", "--set", "run.model=solid"]);
    assert!(
        err.contains("materials.gas.strength") && err.contains("shear_modulus_pa"),
        "{err}"
    );
    let err = input_error(&[
        "run",
        "demo",
        "--out",
        out,
        "-q",
        "--set",
        "run.model=solid",
        "--set",
        "materials.ice.strength={ shear_modulus_pa = -1.0, yield_stress_pa = 1e9, weibull_m = 9.1, weibull_k_m3 = 1e46 }",
    ]);
    assert!(
        err.contains("materials.ice.strength.shear_modulus_pa") && err.contains("positive"),
        "{err}"
    );
    // An output folder that cannot be created, checked before any work.
    let blocker = dir.path().join("file");
    std::fs::write(&blocker, "").unwrap();
    let bad_out = blocker.join("sub");
    let err = input_error(&["run", "sod", "--out", bad_out.to_str().unwrap(), "-q"]);
    assert!(err.contains("output folder"), "{err}");
    // A user material file with a negative modulus.
    let mat = dir.path().join("rock.toml");
    let basalt = include_str!("../../assets/materials/basalt.toml");
    std::fs::write(
        &mat,
        basalt.replace("bulk_a_pa = 26.7e9", "bulk_a_pa = -26.7e9"),
    )
    .unwrap();
    let out = shatter(&["eos", mat.to_str().unwrap(), "--rho", "2700", "--u", "0"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("rock.toml") && err.contains("eos.bulk_a_pa"),
        "{err}"
    );
}

/// A material file's error names the file, the line and the key inside its
/// `[eos]`; it was put on the `[eos]` line.
#[test]
fn a_material_file_error_names_its_line_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let basalt = include_str!("../../assets/materials/basalt.toml");
    let line = basalt[..basalt.find("e0_jkg").unwrap()]
        .matches('\n')
        .count()
        + 1;
    let cases = [
        (
            "e0_jkg = 487.0e6",
            "e0_jkg = \"hot\"",
            "eos.e0_jkg",
            "expected f64",
        ),
        (
            "e0_jkg = 487.0e6",
            "e0_jkg2 = 487.0e6",
            "eos.e0_jkg2",
            "unknown field",
        ),
    ];
    for (from, to, key, what) in cases {
        let mat = dir.path().join("rock.toml");
        std::fs::write(&mat, basalt.replacen(from, to, 1)).unwrap();
        let out = shatter(&["eos", mat.to_str().unwrap(), "--rho", "2700", "--u", "0"]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        says(&err, &[&format!("rock.toml:{line}: key `{key}`: "), what]);
    }
}

#[test]
fn blow_up_stops_with_particle_quantity_and_time_after_writing_last_good_state() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // An absurd ambient energy overflows the pressure force to infinity.
    let args = [
        "run",
        "sedov",
        "--out",
        out.to_str().unwrap(),
        "-q",
        "--set",
        "setup.particles_per_side=8",
        "--set",
        "setup.ambient_u_jkg=1e307",
        "--set",
        "time_step.dt_min_s=0",
    ];
    let o = shatter(&args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        err.contains("non-finite acceleration of particle") && err.contains("at t = 0 s"),
        "{err}"
    );
    assert!(err.contains("last good state written to"), "{err}");
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["status"], "failed");
    assert!(run["error"].as_str().unwrap().contains("non-finite"));
    let snaps: Vec<_> = std::fs::read_dir(out.join("snapshots")).unwrap().collect();
    assert!(!snaps.is_empty());
    for s in snaps {
        let (_, rows) = csv(&s.unwrap().path());
        assert_eq!(rows.len(), 512);
        assert!(rows.iter().all(|r| {
            r[1..7]
                .iter()
                .all(|v| v.parse::<f64>().unwrap().is_finite())
        }));
    }
}

/// `shatter validate` runs in memory: a stopped run says why and that it
/// wrote nothing, instead of naming an empty path as its last good state.
#[test]
fn a_stopped_validation_says_it_wrote_nothing() {
    let o = shatter(&["validate", "sod", "--set", "time_step.dt_min_s=0.01"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    says(
        &err,
        &[
            "run stopped (an in-memory run: nothing written): time step collapsed",
            "below dt_min_s = 1e-2 s",
        ],
    );
    assert!(!err.contains("written to"), "{err}");
}

/// A step that takes a density below zero stops the run naming the
/// particle, the density and the step, with the last good state written:
/// it was reported as a step collapsed to a negative length (the next
/// density-change limit, rho / |drho/dt|, came out negative). The tension
/// rod stretched at 1e7 /s (its grips at 2.5e6 m/s), without the density
/// limit: the continuity equation empties it in 1e-7 s, a fifth of the
/// 4.7e-7-s Courant step.
/// (Bodies meeting at 1e300 m/s did it before such speeds were refused.)
#[test]
fn a_density_driven_below_zero_stops_the_run_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let rod = repo("scenarios/validation/tension_rod.toml");
    let o = shatter(&[
        "run",
        rod.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "-q",
        "--set",
        "setup.strain_rate_per_s=1e7",
        "--set",
        "time_step.max_rel_change_rho=0",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("density of particle") && err.contains("kg/m^3 in the step of"),
        "{err}"
    );
    assert!(!err.contains("collapsed"), "{err}");
    let last = err
        .split("last good state written to ")
        .nth(1)
        .and_then(|r| r.split(')').next())
        .expect("names the last good state");
    let (header, rows) = csv(Path::new(last));
    let rho = header.iter().position(|h| h == "rho").unwrap();
    assert!(rows.iter().all(|r| r[rho].parse::<f64>().unwrap() > 0.0));
}

#[test]
fn collapsing_step_names_particle_and_limiter() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = shatter(&[
        "run",
        "sod",
        "--out",
        out.to_str().unwrap(),
        "-q",
        "--set",
        "time_step.dt_min_s=1e-3",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("time step collapsed") && err.contains("criterion of particle"),
        "{err}"
    );
}

/// The default scene at 300 particles on one thread into `out`, with `extra`.
fn demo_300(out: &Path, extra: &[&str]) -> std::process::Output {
    shatter(&demo_300_args(out, extra))
}

/// The arguments of [`demo_300`].
fn demo_300_args<'a>(out: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "run",
        "demo",
        "--out",
        out.to_str().unwrap(),
        "-q",
        "--no-rrd",
        "--particles",
        "300",
        "--threads",
        "1",
    ];
    args.extend_from_slice(extra);
    args
}

/// RK2 on a scene that starts cold (u = 0, as the paper's bodies) with no
/// energy floor held every particle's energy to an error of zero: the run
/// stopped at t = 0 with a collapsed step, blamed on the error control. It
/// is refused before anything is written, naming the key and the way out;
/// with a floor the same scene runs.
#[test]
fn rk2_on_a_cold_start_needs_an_energy_floor() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let rk2 = [
        "--set",
        "time.integrator=rk2",
        "--set",
        "gravity.substeps=1",
        "--t-end-s",
        "60",
    ];
    let err = input_error(&demo_300_args(&out, &rk2));
    says(
        &err,
        &[
            "(with --set):",
            ": key `time_step.u_floor_jkg`",
            "must be positive with integrator = \"rk2\" when particles start cold",
            "a collision's bodies start at u = 0",
            "integrator = \"leapfrog\"",
        ],
    );
    assert!(!out.exists(), "nothing is written for a refused scene");
    let o = demo_300(
        &out,
        &[rk2.as_slice(), &["--set", "time_step.u_floor_jkg=1e4"]].concat(),
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// `Setup::cold_start`, which the check above reads, agrees with the
/// particles the builders make: a scene has a cold evolved particle exactly
/// when it says so, over every shipped scene and the variants that make one
/// cold or warm.
#[test]
fn cold_start_says_what_the_builders_do() {
    fn has_cold<const D: usize>(
        s: &shatter::scenario::Scenario,
        m: &[shatter::material::Material],
    ) -> bool {
        let h_m = shatter::run::smoothing_length_m(s, m);
        let p = shatter::scenario::setup::build::<D>(s, m, h_m).expect("builds");
        (0..p.len()).any(|i| !p.frozen[i] && p.u[i] == 0.0)
    }
    let cases: &[(&str, &[&str], bool)] = &[
        ("scenarios/validation/sod.toml", &[], false),
        (
            "scenarios/validation/sod.toml",
            &["setup.right.p_pa=0"],
            true,
        ),
        (
            "scenarios/validation/sedov.toml",
            &["setup.particles_per_side=8"],
            false,
        ),
        (
            "scenarios/validation/sedov.toml",
            &["setup.particles_per_side=8", "setup.ambient_u_jkg=0"],
            true,
        ),
        ("scenarios/validation/rings.toml", &[], true),
        (
            "scenarios/validation/rings.toml",
            &["setup.bodies.0.u_jkg=1", "setup.bodies.1.u_jkg=1"],
            false,
        ),
        ("scenarios/validation/tension_rod.toml", &[], true),
        (
            "scenarios/validation/tension_rod.toml",
            &["setup.u_jkg=1"],
            false,
        ),
        ("scenarios/validation/elastic_wave.toml", &[], true),
        ("scenarios/validation/two_body_fall.toml", &[], true),
        ("scenarios/hard/compressed_ball.toml", &[], true),
        (
            "scenarios/maindl2015/base.toml",
            &["setup.particles=500"],
            true,
        ),
    ];
    for (path, sets, cold) in cases {
        let (s, m) = scenario(path, sets);
        let built = match s.run.dimension {
            1 => has_cold::<1>(&s, &m),
            2 => has_cold::<2>(&s, &m),
            _ => has_cold::<3>(&s, &m),
        };
        assert_eq!(built, *cold, "{path} {sets:?}: the built particles");
        assert_eq!(
            s.setup.cold_start().is_some(),
            *cold,
            "{path} {sets:?}: cold_start"
        );
    }
}

/// In a scene with self-gravity the collapse is seen too: when a gravity
/// interval shortened a step by a hair (its end in equal steps), which is
/// nearly always, the check was skipped, and this run (whose Courant limit
/// falls to 4.99 s at contact, about t = 4010 s) finished with exit 0.
#[test]
fn a_step_collapse_under_self_gravity_stops_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let o = demo_300(&dir.path().join("out"), &["--set", "time_step.dt_min_s=5"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("(below dt_min_s = 5e0 s) at t = 4010 s, set by the courant criterion"),
        "{err}"
    );
}

/// A floor equal to the cap (which validation allows) asks for steps of
/// exactly that length: they were counted as collapsed at the first step.
#[test]
fn a_step_floor_equal_to_the_cap_is_kept_not_collapsed() {
    let dir = tempfile::tempdir().unwrap();
    let o = demo_300(
        &dir.path().join("out"),
        &[
            "--t-end-s",
            "600",
            "--set",
            "time_step.dt_max_s=1",
            "--set",
            "time_step.dt_min_s=1",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // 600 steps of 1 s, each limited by dt_max_s.
    assert!(
        String::from_utf8_lossy(&o.stdout).contains(" 600 steps in "),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
}

#[test]
fn overrides_reach_into_arrays_of_bodies() {
    let scene = repo("scenarios/validation/two_body_fall.toml");
    let o = |arg: &str| -> Vec<String> { vec![arg.to_string()] };
    let (s, _) = shatter::scenario::load_scenario(
        &scene,
        &o("setup.bodies.1.velocity_mps=[-300.0, 5.0, 0.0]"),
    )
    .unwrap();
    match &s.setup {
        shatter::scenario::setup::Setup::Spheres(sp) => {
            assert_eq!(sp.bodies[1].velocity_mps, [-300.0, 5.0, 0.0])
        }
        other => panic!("unexpected set-up {other:?}"),
    }
    let err = shatter::scenario::load_scenario(&scene, &o("setup.bodies.5.u_jkg=1"))
        .unwrap_err()
        .to_string();
    assert!(err.contains("index 5 is out of range"), "{err}");
    // An index that is not one said `bodies` is a value.
    for i in ["-1", "first"] {
        let err =
            shatter::scenario::load_scenario(&scene, &o(&format!("setup.bodies.{i}.u_jkg=1")))
                .unwrap_err()
                .to_string();
        assert!(
            err.contains(&format!(
                "`bodies` is an array of 2: `{i}` is not an index of it (0 to 1)"
            )),
            "{err}"
        );
    }
    // Overlapping bodies are refused before the run, naming the body.
    let err = shatter::scenario::load_scenario(
        &scene,
        &o("setup.bodies.1.center_m=[-2000.0e3, 0.0, 0.0]"),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("setup.bodies.1.center_m") && err.contains("overlaps"),
        "{err}"
    );
}

/// A lattice too coarse for a body, or for one of its layers, is refused
/// before the run, naming the key, its line and what would do: such a run
/// used to go on without that body (`--particles 3` ran 0 particles to a
/// "fly-by"; `--particles 10` a target without its core).
#[test]
fn a_lattice_that_leaves_a_body_or_a_layer_empty_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    let particles = |n: &str| input_error(&["run", "demo", "--out", out, "-q", "--particles", n]);
    says(
        &particles("3"),
        &[
            "key `setup.particles`",
            "3 particles give a lattice spacing of 670.0 km",
            "leaves the projectile (radius 436.9 km, basalt at 2700 kg/m^3) without a particle",
            "ask for at least 32",
        ],
    );
    let err = particles("10");
    assert!(
        err.contains("the target's core") && err.contains("ask for at least 32"),
        "{err}"
    );
    // No particles at all gets the same advice, not just a range.
    says(
        &particles("0"),
        &[
            "key `setup.particles`",
            "gives no particles; ask for at least 32",
        ],
    );
    // The count it names does fill every layer.
    let o = shatter_ok(&[
        "run",
        "demo",
        "--out",
        out,
        "-q",
        "--particles",
        "32",
        "--t-end-s",
        "30",
    ]);
    assert!(o.status.success());
    let (s, m) = shatter::scenario::load_scenario(
        &repo("scenarios/maindl2015/demo.toml"),
        &["setup.particles=32".to_string()],
    )
    .unwrap();
    let shatter::scenario::setup::Setup::Collision(c) = &s.setup else {
        panic!("demo is a collision scene");
    };
    let density = s.reference_density(&m);
    let counts = c.layer_counts(&density);
    assert!(counts.iter().all(|&n| n > 0), "{counts:?}");
    let fewer = shatter::scenario::collision::Collision {
        particles: 31,
        ..c.clone()
    };
    assert!(fewer.layer_counts(&density).contains(&0));
    // A shell too thin for the lattice would lose the target's water.
    let err = input_error(&[
        "run",
        "demo",
        "--out",
        out,
        "-q",
        "--set",
        "setup.shell_mass_fraction=1e-4",
    ]);
    assert!(
        err.contains("the target's shell (0.043 km thick, ice at 917 kg/m^3) without a particle"),
        "{err}"
    );
    // A body of no size names the density that makes it so (a material
    // file's rho0 of 1e308 kg/m^3 gave "radius 0.00e0 m" and nothing more).
    let rock = dir.path().join("dense.toml");
    let basalt = include_str!("../../assets/materials/basalt.toml");
    std::fs::write(
        &rock,
        basalt.replacen("rho0_kgm3 = 2700.0", "rho0_kgm3 = 1e308", 1),
    )
    .unwrap();
    let library = format!("materials.basalt.library={:?}", rock.to_str().unwrap());
    says(
        &input_error(&["run", "demo", "--out", out, "-q", "--set", &library]),
        &["the projectile (radius 0.00e0 m, basalt at 1e308 kg/m^3) without a particle"],
    );
    // A body of a `spheres` set-up smaller than the spacing, and a core
    // too small for it, named with the body's line.
    let scene = repo("scenarios/validation/two_body_fall.toml");
    let text = std::fs::read_to_string(&scene).unwrap();
    let body_line = text[..text.find("{ material = \"basalt\", radius_m").unwrap()]
        .matches('\n')
        .count()
        + 1;
    let scene = scene.to_str().unwrap();
    let err = input_error(&[
        "run",
        scene,
        "--out",
        out,
        "-q",
        "--set",
        "setup.bodies.0.radius_m=1.0",
    ]);
    assert!(
        err.contains(&format!(":{body_line}: key `setup.bodies.0.radius_m`"))
            && err.contains("the body holds no particle"),
        "{err}"
    );
    let err = input_error(&[
        "run",
        scene,
        "--out",
        out,
        "-q",
        "--set",
        "setup.bodies.0.core={ material = \"basalt\", radius_m = 1.0 }",
    ]);
    assert!(
        err.contains("key `setup.bodies.0.core.radius_m`")
            && err.contains("its core holds no particle"),
        "{err}"
    );
}

/// An error's cause is printed once, and a missing input is bad input
/// (code 2): `plot` and `bench tree` on a folder without outputs said "No
/// such file or directory" twice (the message repeated its source, which
/// the command line prints as well), and `bench tree` exited with 1.
#[test]
fn a_missing_file_s_cause_is_said_once() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().to_str().unwrap();
    for args in [vec!["plot", empty], vec!["bench", "tree", "--state", empty]] {
        let out = shatter(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(!err.contains("panicked"), "{err}");
        assert_eq!(
            err.matches("No such file or directory").count(),
            1,
            "{args:?}: {err}"
        );
    }
    // A bare word that is neither a file nor an embedded scene lists the
    // embedded ones (it said only "No such file or directory"); so does an
    // empty name (it said "cannot read scenario : No such file").
    for (cmd, name) in [("run", "rings"), ("validate", "rings"), ("run", "")] {
        let out = shatter(&[cmd, name, "--out", empty][..if cmd == "run" { 4 } else { 2 }]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{cmd}: {err}");
        assert!(
            err.contains(&format!("no scenario file `{name}` and no embedded scene of that name; embedded scenes: demo, maindl2015, live, sod, sedov, toro3")),
            "{cmd}: {err}"
        );
    }
}

/// A support radius that does not reach the nearest neighbour is refused,
/// under the key that set it: `--set sph.smoothing_length_m=1` on the demo
/// scene ran for minutes of Courant steps (dt scales with h) in which no
/// particle saw another. One so large that each particle has more than
/// 1000 neighbours is refused too. Every shipped scenario passes the check.
#[test]
fn a_support_radius_outside_its_range_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    let demo = ["run", "demo", "--out", out, "-q", "--set"];
    says(
        &input_error(&[&demo[..], &["sph.smoothing_length_m=1"]].concat()),
        &[
            "key `sph.smoothing_length_m`",
            "h = 1.0000e0 m does not exceed the particle spacing",
            "no particle has a neighbour",
        ],
    );
    let sod = write_variant(
        dir.path(),
        "h.toml",
        "h_over_spacing = ",
        "h_over_spacing = 0.5 #",
    );
    let err = input_error(&["run", &sod, "--out", out, "-q"]);
    assert!(
        err.contains(&format!(
            ":{}: key `sph.h_over_spacing`",
            line_of("h_over_spacing")
        )) && err.contains("h = 2.2500e-3 m does not exceed the particle spacing 4.5000e-3 m"),
        "{err}"
    );
    // Far above it, the per-pair neighbour lists outgrow memory: 1000
    // spacings held 6.2 GB after a minute of the 20k-particle scene.
    says(
        &input_error(&[&demo[..], &["sph.h_over_spacing=7"]].concat()),
        &[
            "key `sph.h_over_spacing`",
            "spans 7.000e0 particle spacings",
            "about 1437 neighbours per particle",
            "allowed: at most 1000 (h_over_spacing up to 6.2 in 3D",
        ],
    );
    let base = repo("scenarios/maindl2015/base.toml");
    let set = |kv: &str| shatter::scenario::load_scenario(&base, &[kv.to_string()]);
    assert!(set("sph.h_over_spacing=6.2").is_ok());
    assert!(set("sph.h_over_spacing=6.3").is_err());
    for sub in ["hard", "maindl2015", "validation"] {
        for f in std::fs::read_dir(repo("scenarios").join(sub)).unwrap() {
            let p = f.unwrap().path();
            if p.file_name().is_some_and(|n| n == "grid.toml") {
                continue; // a sweep grid, not a scene
            }
            if let Err(e) = shatter::scenario::load_scenario(&p, &[]) {
                panic!("{}: {e}", p.display());
            }
        }
    }
}

/// An output folder with a file in its place, or in the place of one of
/// its parents: each command said the system's "Not a directory (os error
/// 20)", which names neither the file nor what is wrong with it.
#[test]
fn a_file_in_the_way_of_an_output_folder_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("f");
    std::fs::write(&file, "kept").unwrap();
    let under = file.join("out");
    let (file_s, under_s) = (file.to_str().unwrap(), under.to_str().unwrap());
    let seed = dir.path().join("seed");
    let seed_s = seed.to_str().unwrap();
    shatter_ok(&[
        "run",
        "demo",
        "--out",
        seed_s,
        "-q",
        "--particles",
        "300",
        "--t-end-s",
        "60",
    ]);
    let grid = repo("scenarios/maindl2015/grid.toml");
    let grid = grid.to_str().unwrap();
    for (out, why) in [
        (file_s, "a file is there, not a folder".to_string()),
        (under_s, format!("{file_s} is a file, not a folder")),
    ] {
        for args in [
            &["run", "sod", "-q", "--out", out][..],
            &["bench", "--particles", "300", "--steps", "1", "--out", out][..],
            &["plot", seed_s, "--out", out][..],
            &["sweep", grid, "-q", "--out", out][..],
        ] {
            let err = input_error(args);
            says(&err, &[&format!("{out}: "), &format!(": {why}")]);
        }
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "kept");
}

/// A run's name labels its outputs, recording and panels: an empty one, or
/// one with a newline (which split the run's closing line in two), is
/// refused; any other text, Unicode included, is taken.
#[test]
fn a_run_name_must_be_one_line_of_text() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    for (name, why) in [
        ("\"\"", "must not be empty, got \"\""),
        ("\"  \"", "must not be empty"),
        ("\"a\\nb\"", "must be one line, without a newline"),
        ("\"a\\tb\"", "must be one line"),
    ] {
        let err = input_error(&[
            "run",
            "sod",
            "--out",
            out,
            "-q",
            "--set",
            &format!("run.name={name}"),
        ]);
        says(&err, &["key `run.name`", why]);
    }
    let ok = shatter_ok(&[
        "run",
        "sod",
        "--out",
        out,
        "-q",
        "--t-end-s",
        "0.001",
        "--set",
        "run.name=\"Ceres ø\"",
    ]);
    assert!(String::from_utf8_lossy(&ok.stdout).starts_with("Ceres ø: "));
}

/// A number outside everyday magnitudes is quoted as a person writes it:
/// `got -1e308` said `got -1000...0` in 309 digits, and `1e-320` came out
/// as 325 characters of `0.000...`.
#[test]
fn extreme_numbers_are_quoted_as_typed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    let base = repo("scenarios/maindl2015/base.toml");
    let base = base.to_str().unwrap();
    let gas = write_variant(dir.path(), "g.toml", "gamma = 1.4", "gamma = 1e-320");
    let seed = dir.path().join("seed");
    let seed = seed.to_str().unwrap();
    shatter_ok(&["run", "sod", "--out", seed, "-q", "--t-end-s", "0.01"]);
    let cases: [(&[&str], &str); 11] = [
        // A value starting with `-` that is not digits (`-inf`) is ours to
        // refuse: clap read it as the flag `-i`.
        (
            &["run", "demo", "--out", out, "-q", "--t-end-s", "-inf"],
            "key `time.t_end_s`: must be a positive finite number, got -inf",
        ),
        (
            &["eos", "basalt", "--rho-kgm3", "-inf", "--u-jkg", "0"],
            "--rho-kgm3 must be a positive finite density in kg/m^3, got -inf",
        ),
        (
            &["bench", "tree", "--out", out, "--thetas", "0.5,-inf"],
            "--thetas: -inf is not an opening angle",
        ),
        (
            &[
                "run",
                "sod",
                "--out",
                out,
                "-q",
                "--set",
                "setup.x_max_m=-1e308",
            ],
            "must lie strictly between x_min_m = 0 and x_max_m = -1e308",
        ),
        // Passed on as Rust writes it, `NaN` read as a string.
        (
            &["run", "demo", "--out", out, "-q", "--t-end-s", "nan"],
            "key `time.t_end_s`: must be a positive finite number, got NaN",
        ),
        (
            &[
                "run",
                "demo",
                "--out",
                out,
                "-q",
                "--set",
                "time.t_end_s=-1e308",
            ],
            "must be a positive finite number, got -1e308",
        ),
        (
            &[
                "run",
                base,
                "--out",
                out,
                "-q",
                "--set",
                "setup.shell_mass_fraction=1e308",
            ],
            "must be in [0, 1), got 1e308",
        ),
        (
            &["run", &gas, "--out", out, "-q"],
            "must be > 1, got 1e-320",
        ),
        (
            &["eos", "basalt", "--rho-kgm3", "2700", "--u-jkg", "-1e308"],
            "got -1e308 (a run evaluates",
        ),
        (
            &["bench", "tree", "--out", out, "--thetas", "1e308"],
            "--thetas: 1e308 is not an opening angle",
        ),
        (
            &["resume", seed, "--t-end-s", "1e-320"],
            "at or after the checkpoint's t = 0.01 s, got 1e-320",
        ),
    ];
    for (args, wants) in cases {
        let err = input_error(args);
        says(&err, &[wants]);
        assert!(!err.contains("00000000"), "{err}");
    }
    assert!(!Path::new(out).exists(), "nothing is written for them");
}

/// Output into a pipe its reader has closed (`shatter sweep --list | head
/// -1`) ends the command quietly with 141, the status a shell gives a tool
/// killed by SIGPIPE: `println!` panicked with "failed printing to stdout:
/// Broken pipe" and a backtrace.
#[test]
fn a_closed_standard_output_ends_the_command_quietly() {
    let grid = repo("scenarios/maindl2015/grid.toml");
    let grid = grid.to_str().unwrap();
    for args in [
        &["sweep", grid, "--list"][..],
        &["eos", "basalt", "--rho-kgm3", "2700", "--u-jkg", "1e6"],
    ] {
        let (reader, writer) = std::io::pipe().unwrap();
        drop(reader);
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_shatter"))
            .args(args)
            .stdout(writer)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(141), "{args:?}: {err}");
        assert!(err.is_empty(), "{args:?}: {err}");
    }
}

/// A start faster than 0.1 c (the solver is Newtonian) or farther than
/// 1000 times the bodies' size is refused at load, naming the key: such
/// inputs (an exponent's typo) ran with exit 0 and reported infinite
/// energies and NaN angular momenta (`impact.v0_mps = 1e300`,
/// `setup.bodies.0.center_m = [-1e300, 0, 0]`). Inside both bounds the
/// same scenes run.
#[test]
fn starts_faster_than_a_tenth_of_light_or_too_far_apart_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let out = out.to_str().unwrap();
    let base = repo("scenarios/maindl2015/base.toml");
    let live = repo("scenarios/maindl2015/live.toml");
    let fall = repo("scenarios/validation/two_body_fall.toml");
    let rod = repo("scenarios/validation/tension_rod.toml");
    let wave = repo("scenarios/validation/elastic_wave.toml");
    let (base, live, fall) = (
        base.to_str().unwrap(),
        live.to_str().unwrap(),
        fall.to_str().unwrap(),
    );
    let (rod, wave) = (rod.to_str().unwrap(), wave.to_str().unwrap());
    // The contact form in m/s (live.toml gives its speed in v_esc).
    let text = std::fs::read_to_string(live).unwrap();
    assert!(
        text.contains("speed_vesc = 1.5"),
        "fixture text not in live.toml"
    );
    let live_mps = dir.path().join("live_mps.toml");
    std::fs::write(
        &live_mps,
        text.replacen("speed_vesc = 1.5", "speed_mps = 760.0", 1),
    )
    .unwrap();
    let live_mps = live_mps.to_str().unwrap();
    const FAST: &str = "allowed: below 0.1 c = 29979245.8 m/s (the solver is Newtonian";
    const FAR: &str = "allowed: at most 1000 (the paper starts at 5)";
    let cases: [(&str, &str, &str, &str); 11] = [
        (base, "impact.v0_mps=1e300", "gives 1e300 m/s", FAST),
        (base, "impact.v0_mps=3e7", "gives 30000000 m/s", FAST),
        (
            base,
            "impact.r0_km=1e6",
            "starts the bodies 1057.02 times",
            FAR,
        ),
        (live_mps, "impact.speed_mps=1e300", "gives 1e300 m/s", FAST),
        (live, "impact.speed_vesc=1e12", "gives 5.15858e14 m/s", FAST),
        (
            live,
            "impact.start_separation=1e6",
            "starts the bodies 1000000 times",
            FAR,
        ),
        (
            fall,
            "setup.bodies.0.velocity_mps=[1e300, 1e300, 0.0]",
            "gives the body a speed of 1.41421e300 m/s",
            FAST,
        ),
        (
            fall,
            "setup.bodies.1.spin_radps=1e3",
            "turns the body's equator at 4.37e8 m/s",
            FAST,
        ),
        (
            fall,
            "setup.bodies.0.center_m=[-1e300, 0.0, 0.0]",
            "puts the body's centre 1.14416e294 times",
            FAR,
        ),
        (
            rod,
            "setup.strain_rate_per_s=1e300",
            "pulls the block's ends at",
            FAST,
        ),
        (
            wave,
            "setup.pulse.amplitude_mps=-1e300",
            "gives 1e300 m/s",
            FAST,
        ),
    ];
    for (file, set, what, allowed) in cases {
        let err = input_error(&["run", file, "--out", out, "-q", "--set", set]);
        let key = set.split('=').next().unwrap();
        says(&err, &[&format!("key `{key}`: {what}"), allowed]);
        // The message names the line of the key (or of its array of bodies).
        let line = err.split(':').nth(2).unwrap().trim();
        assert!(line.parse::<usize>().is_ok(), "no line in {err}");
    }
    let err = input_error(&[
        "run",
        "sod",
        "--out",
        out,
        "-q",
        "--set",
        "setup.left.v_mps=-1e300",
    ]);
    says(
        &err,
        &[
            &format!(
                "embedded scene `sod` (with --set):{}: key `setup.left.v_mps`: gives 1e300 m/s",
                line_of("left = {")
            ),
            FAST,
        ],
    );
    assert!(!Path::new(out).exists(), "nothing is written for them");
    // Just inside both bounds, the same scenes start and run.
    shatter_ok(&[
        "run",
        "sod",
        "--out",
        out,
        "-q",
        "--set",
        "setup.left.v_mps=2.99e7",
        "--t-end-s",
        "1e-9",
    ]);
    let far = dir.path().join("far");
    shatter_ok(&[
        "run",
        fall,
        "--out",
        far.to_str().unwrap(),
        "-q",
        "--no-rrd",
        "--particles",
        "200",
        "--t-end-s",
        "1",
        // 999 times the two radii (874 km) from the origin.
        "--set",
        "setup.bodies.0.center_m=[-873.1e6, 0.0, 0.0]",
    ]);
}

/// `shatter validate` holds a shock tube to the unbounded tube's exact
/// solution, which stops holding when a wave reaches a wall: an end time
/// past that is refused, naming the file, the line, the key, which wave and
/// when, instead of reporting errors against a solution that no longer
/// applies. (Sod's shock reaches the right wall at t = 0.285363 s.)
#[test]
fn a_validation_past_a_wave_reaching_a_wall_is_refused_by_key_and_line() {
    let dir = tempfile::tempdir().unwrap();
    let long = dir.path().join("sod_long.toml");
    let text = std::fs::read_to_string(repo("scenarios/validation/sod.toml")).unwrap();
    assert!(text.contains("\nt_end_s = 0.2\n"));
    std::fs::write(
        &long,
        text.replacen("\nt_end_s = 0.2\n", "\nt_end_s = 0.3\n", 1),
    )
    .unwrap();
    let o = shatter(&["validate", long.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    says(
        &err,
        &[
            "sod_long.toml:13: key `time.t_end_s`: 0.3 s is past the time the exact solution holds",
            "the right shock reaches the right wall",
            "at t = 0.285363 s",
            "allowed: an end time before that",
        ],
    );
    // Walls that move with their states: Toro's test 5 on [0, 1] loses its
    // right state to the incoming wall at t = 0.0085 s, before its 0.012 s.
    let toro1 = repo("scenarios/validation/toro1.toml");
    let o = shatter(&[
        "validate",
        toro1.to_str().unwrap(),
        "--set",
        "setup.left={ rho_kgm3 = 1.0, p_pa = 1000.0, v_mps = -19.59745 }",
        "--set",
        "setup.right={ rho_kgm3 = 1.0, p_pa = 0.01, v_mps = -19.59745 }",
        "--set",
        "setup.x_diaphragm_m=0.8",
        "--set",
        "time.t_end_s=0.012",
        "--set",
        "time.output_interval_s=0.0012",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    says(
        &err,
        &[
            "toro1.toml (with --set):15: key `time.t_end_s`",
            "the right shock reaches the right wall (moving with the right state) at t = 0.0085",
        ],
    );
}

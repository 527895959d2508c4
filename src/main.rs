//! The `shatter` command line.

use anyhow::Context as _;
use clap::{CommandFactory as _, FromArgMatches as _, Parser, Subcommand};
use shatter::material::{Material, MaterialError};
use shatter::run::{Recording, RunError, RunOptions, run, smoothing_length_m};
use shatter::scenario::{ScenarioError, load_scenario_keeping_text, parse_scenario};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Standard output closed by its reader (`shatter sweep --list | head`):
/// the command stops quietly with the status a shell gives a tool killed by
/// SIGPIPE, 141, instead of panicking in `println!`.
#[derive(Debug, thiserror::Error)]
#[error("standard output was closed")]
struct StdoutClosed;

/// Writes `text` to standard output; a closed pipe is [`StdoutClosed`].
fn emit(text: &str) -> anyhow::Result<()> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(StdoutClosed.into()),
        r => Ok(r.context("cannot write to standard output")?),
    }
}

/// `println!` through [`emit`]: an `anyhow::Result<()>`.
macro_rules! say {
    ($($arg:tt)*) => {
        emit(&format!("{}\n", format_args!($($arg)*)))
    };
}

// After `say!`: a macro is in scope only below its definition.
mod cli;

/// A count flag (`--threads`, `--jobs`, `--rrd-every`, bench `--particles`
/// and `--steps`): at least 1. (For threads, rayon would read 0 as "all
/// cores", which leaving the flag out says.)
fn count(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("must be at least 1".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(e.to_string()),
    }
}

/// A thread count flag (`--threads`): a [`count`] of at most
/// [`shatter::run::max_threads`]; more took minutes to start, or never did.
fn threads(s: &str) -> Result<usize, String> {
    let n = count(s)?;
    let max = shatter::run::max_threads();
    if n > max {
        return Err(format!(
            "at most {max} ({}): each is an OS thread, and beyond the cores they only slow the run",
            shatter::run::MAX_THREADS_RULE
        ));
    }
    Ok(n)
}

/// The scene `shatter run` uses when none is given.
const DEFAULT_SCENE: &str = "demo";

#[derive(Parser)]
#[command(
    name = "shatter",
    version,
    about = "SPH workbench for collisions of planetesimals"
)]
struct Cli {
    /// Without a command: the workbench (`shatter gui`).
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario headless and write summary.csv, snapshots and run.json.
    Run(RunArgs),
    /// Continue a killed or interrupted run from its last checkpoint.
    Resume {
        /// The run's output folder.
        dir: PathBuf,
        /// Worker threads (default: all cores; results do not depend on it).
        #[arg(long, allow_negative_numbers = true, value_parser = threads)]
        threads: Option<usize>,
        /// Move the run's end to this simulated time [s] (extends a finished run).
        #[arg(long, allow_hyphen_values = true)]
        t_end_s: Option<f64>,
        /// No progress bar.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Run a validation scenario and print its errors against the exact solution.
    Validate {
        /// Scenario file or embedded scene (sod, sedov, toro3; a spinning body:
        /// scenarios/validation/maclaurin_spheroid.toml).
        scenario: String,
        /// Override a scenario key, e.g. --set setup.particles=800 (repeatable).
        #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
        overrides: Vec<String>,
        /// Worker threads (default: all cores; results do not depend on it).
        #[arg(long, allow_negative_numbers = true, value_parser = threads)]
        threads: Option<usize>,
        /// Print a JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Draw the paper's figure types as PNG (fragments, masses, damage, water
    /// against time; xy projections); several runs are drawn side by side.
    Plot {
        /// Run output folders (e.g. the hydro and the solid run of one scene).
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Figure folder (default DIR/figures of the first run); a path
        /// ending in .svg draws one run's xy projections as SVG instead.
        #[arg(long, short)]
        out: Option<PathBuf>,
        /// Snapshot indices to show side by side (default: first, thirds, last).
        #[arg(long, allow_negative_numbers = true, value_delimiter = ',')]
        frames: Vec<usize>,
        /// What colours the particles of the SVG view (default material;
        /// the PNG figures show both).
        #[arg(long, value_enum)]
        color: Option<shatter::plot::ColorBy>,
    },
    /// Run every scenario of a grid (e.g. scenarios/maindl2015/grid.toml, the
    /// paper's Table 3), each in DIR/runs/NAME, with an outcome catalog;
    /// the same command continues an interrupted sweep.
    Sweep(cli::sweep::SweepArgs),
    /// Measure speed: whole solver steps of the paper's scene (throughput),
    /// error against wall time for each accuracy knob (accuracy), the
    /// largest fragment's mass against a high-resolution run (fragments), or
    /// the gravity tree against direct summation on a run's state (tree);
    /// tables as CSV and markdown, trade-off plots as PNG.
    Bench(cli::bench::BenchArgs),
    /// Print a sweep's outcome catalog as a table, or export it as CSV.
    Catalog {
        /// Sweep folder.
        dir: PathBuf,
        /// Write every column as CSV to this file ("-" for standard output).
        #[arg(long, value_name = "FILE")]
        csv: Option<PathBuf>,
    },
    /// The desktop workbench: hydro and solid runs of one scene side by side.
    Gui {
        /// Render off-screen after --frames frames and save as PNG instead of opening a window.
        #[arg(long, value_name = "FILE.png")]
        screenshot: Option<PathBuf>,
        /// UI frames before the screenshot (each waits for one solver frame).
        #[arg(long, allow_negative_numbers = true, default_value_t = 200, value_parser = count, requires = "screenshot")]
        frames: usize,
        /// Teaching preset (free-collision, merging, hit-and-run, erosion,
        /// disruption, fly-by, rubber-rings, shock-tube).
        #[arg(long, default_value = "free-collision")]
        preset: String,
        /// Impact angle at contact [deg] (collision presets), 0 to 90.
        #[arg(long, allow_hyphen_values = true)]
        angle_deg: Option<f64>,
        /// Impact speed at contact in units of the mutual escape speed (collision presets), 0.5 to 10.
        #[arg(long, allow_hyphen_values = true)]
        speed_vesc: Option<f64>,
        /// Particles of the collision scene, 300 to 20000 (the slider's range).
        #[arg(long, allow_negative_numbers = true)]
        particles: Option<usize>,
        /// Start paused.
        #[arg(long)]
        paused: bool,
        /// Screenshot width in points.
        #[arg(
            long,
            allow_hyphen_values = true,
            default_value_t = 1600.0,
            requires = "screenshot"
        )]
        width: f32,
        /// Screenshot height in points.
        #[arg(
            long,
            allow_hyphen_values = true,
            default_value_t = 1000.0,
            requires = "screenshot"
        )]
        height: f32,
    },
    /// Evaluate a material's equation of state.
    Eos(cli::eos::EosArgs),
}

/// `shatter run`: one scenario, headless.
#[derive(clap::Args)]
struct RunArgs {
    /// Scenario file, or the name of an embedded scene (demo, maindl2015, live, sod, sedov, toro3).
    #[arg(default_value = DEFAULT_SCENE)]
    scenario: String,
    /// Output folder.
    #[arg(long, short)]
    out: PathBuf,
    /// Override a scenario key, e.g. --set time.t_end_s=0.1 (repeatable).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    overrides: Vec<String>,
    /// End time [s] (same as --set time.t_end_s=T).
    #[arg(long = "t-end-s", value_name = "T", allow_hyphen_values = true)]
    t_end_s: Option<f64>,
    /// Worker threads (default: all cores).
    #[arg(long, allow_negative_numbers = true, value_parser = threads)]
    threads: Option<usize>,
    /// Total particle count (same as --set setup.particles=N).
    #[arg(long, allow_negative_numbers = true)]
    particles: Option<usize>,
    /// Write a snapshot at every output time.
    #[arg(long)]
    snapshots: bool,
    #[command(flatten)]
    record: RecordArgs,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// Rerun recording flags.
#[derive(clap::Args)]
struct RecordArgs {
    /// Record to this rerun file (default: DIR/run.rrd for 3D scenes).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["no_rrd", "rerun_connect"])]
    rrd: Option<PathBuf>,
    /// Write no rerun recording.
    #[arg(long)]
    no_rrd: bool,
    /// Stream live to a running rerun viewer instead of a file.
    #[arg(long, value_name = "ADDR", num_args = 0..=1,
          default_missing_value = "rerun+http://127.0.0.1:9876/proxy", conflicts_with = "no_rrd")]
    rerun_connect: Option<String>,
    /// Particles in the recording every N outputs (default: at most 200 particle frames).
    #[arg(long, allow_negative_numbers = true, value_name = "N", value_parser = count, conflicts_with = "no_rrd")]
    rrd_every: Option<usize>,
}

impl RecordArgs {
    /// What to record; an `--rrd` file that cannot be made, an address
    /// that is not a viewer's, or either in a build without rerun, is bad
    /// input before the run (each failed after the run's folder was
    /// written). The run's folder `out` is made by the run, so a file in it
    /// may be named.
    fn recording(&self, out: &Path) -> Result<Recording, InputError> {
        if !cfg!(feature = "rerun") && !self.no_rrd {
            for (flag, given) in [
                ("--rrd", self.rrd.is_some()),
                ("--rerun-connect", self.rerun_connect.is_some()),
            ] {
                if given {
                    return Err(InputError(format!(
                        "{flag}: this build of shatter has no rerun support (build with the `rerun` feature)"
                    )));
                }
            }
        }
        #[cfg(feature = "rerun")]
        if let (Some(a), false) = (&self.rerun_connect, self.no_rrd) {
            shatter::record::check_viewer_address(a).map_err(|e| {
                InputError(format!(
                    "--rerun-connect {a}: not a viewer's address ({e}); a viewer started with `rerun` listens on rerun+http://127.0.0.1:9876/proxy, the default of a bare --rerun-connect"
                ))
            })?;
        }
        Ok(match (&self.rrd, &self.rerun_connect, self.no_rrd) {
            (_, _, true) => Recording::Off,
            (Some(p), _, _) => {
                let plain = |p: &Path| -> PathBuf {
                    p.components()
                        .filter(|c| *c != std::path::Component::CurDir)
                        .collect()
                };
                let in_new_out =
                    !out.exists() && p.parent().is_some_and(|d| plain(d) == plain(out));
                if !in_new_out {
                    check_file_target("--rrd", p)?;
                }
                Recording::File(p.clone())
            }
            (_, Some(a), _) => Recording::Connect(a.clone()),
            _ => Recording::Default,
        })
    }
}

/// Bad input when `overrides` already set `key`, which `flag` sets too: one
/// of the two would silently win.
fn set_once(overrides: &[String], flag: &str, key: &str) -> Result<(), InputError> {
    match overrides
        .iter()
        .find(|o| o.contains('=') && shatter::scenario::override_key(o) == key)
    {
        Some(o) => Err(InputError(format!(
            "{flag} and --set {o} both set {key}; give one"
        ))),
        None => Ok(()),
    }
}

/// Bad input when two `--set`s name one key: the last would silently win.
fn sets_distinct(overrides: &[String]) -> Result<(), InputError> {
    let keys: Vec<&str> = overrides
        .iter()
        .map(|o| shatter::scenario::override_key(o))
        .collect();
    for (i, k) in keys.iter().enumerate() {
        if let Some(j) = keys[i + 1..].iter().position(|l| l == k) {
            let (o, p) = (&overrides[i], &overrides[i + 1 + j]);
            return Err(InputError(format!(
                "--set {o} and --set {p} both set {k}; give one"
            )));
        }
    }
    Ok(())
}

/// What [`read_scenario`] read: the scenario, its materials, how errors name
/// it, and its text (for a later check to find a key's line in).
struct ReadScenario {
    scenario: shatter::scenario::Scenario,
    materials: Vec<Material>,
    origin: String,
    text: String,
}

/// A scenario file, or an embedded scene by name when no such file exists.
fn read_scenario(scenario: &str, overrides: &[String]) -> anyhow::Result<ReadScenario> {
    sets_distinct(overrides)?;
    let path = PathBuf::from(scenario);
    match shatter::EMBEDDED_SCENARIOS
        .iter()
        .find(|(n, _)| *n == scenario)
    {
        Some((name, text)) if !path.is_file() => {
            let origin = format!("embedded scene `{name}`");
            let (scenario, materials) = parse_scenario(text, &origin, overrides, None)?;
            Ok(ReadScenario {
                scenario,
                materials,
                origin,
                text: text.to_string(),
            })
        }
        // A bare word that names neither, or nothing at all (`''`): say what
        // the embedded scenes are.
        None if !path.exists() && path.components().count() <= 1 && path.extension().is_none() => {
            let names: Vec<&str> = shatter::EMBEDDED_SCENARIOS
                .iter()
                .map(|(n, _)| *n)
                .collect();
            Err(InputError(format!(
                "no scenario file `{scenario}` and no embedded scene of that name; embedded scenes: {}; shipped files: scenarios/*/*.toml",
                names.join(", ")
            ))
            .into())
        }
        _ => {
            let (scenario, materials, text) = load_scenario_keeping_text(&path, overrides)?;
            Ok(ReadScenario {
                scenario,
                materials,
                origin: path.display().to_string(),
                text,
            })
        }
    }
}

/// Evolves a validation scene and measures it against its exact solution.
fn validate(
    s: &shatter::scenario::Scenario,
    materials: &[Material],
    threads: Option<usize>,
) -> anyhow::Result<serde_json::Value> {
    let threads =
        threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let mut out = pool.install(|| shatter::validation::validate_scene(s, materials))?;
    out["threads"] = threads.into();
    out["particles"] = s.setup.particle_count(s.run.dimension).into();
    Ok(out)
}

/// Bad input unless `path` (given by `flag`) can name a file to write: its
/// folder is there and it is not itself a folder. Checked before the work,
/// not found when writing.
fn check_file_target(flag: &str, path: &Path) -> Result<(), InputError> {
    if path.is_dir() {
        return Err(InputError(format!(
            "{flag} {}: is a folder; give the name of a file",
            path.display()
        )));
    }
    match path.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(f) if !f.is_dir() => Err(InputError(format!(
            "{flag} {}: no folder {}",
            path.display(),
            f.display()
        ))),
        _ => Ok(()),
    }
}

/// Input errors (exit code 2) against failures during a run (exit code 1).
fn exit_code(e: &anyhow::Error) -> u8 {
    for cause in e.chain() {
        if cause.is::<ScenarioError>()
            || cause.is::<MaterialError>()
            || cause.is::<InputError>()
            || cause.is::<shatter::plot::PlotError>()
            || cause.is::<shatter::sweep::SweepError>()
            || cli::gui::gui_input_error(cause)
            || cause.is::<shatter::scenario::grid::GridError>()
        {
            return 2;
        }
        if let Some(r) = cause.downcast_ref::<RunError>() {
            return run_exit_code(r);
        }
        if let Some(v) = cause.downcast_ref::<shatter::validation::ValidationError>() {
            return validation_exit_code(v);
        }
        // The bench's wrappers are transparent, so the chain does not show
        // what they hold: its input errors are bad input too.
        if let Some(b) = cause.downcast_ref::<shatter::bench::BenchError>() {
            use shatter::bench::BenchError as B;
            return match b {
                B::Scenario(_)
                | B::Plot(_)
                | B::Model(_)
                | B::Reference { .. }
                | B::State { .. } => 2,
                B::Run(r) => run_exit_code(r),
                B::Validation(v) => validation_exit_code(v),
                B::Sim(_) | B::Pool { .. } | B::NoImpact(_) => 1,
            };
        }
    }
    1
}

/// A run that failed in its physics (1) or on its input (2).
fn run_exit_code(r: &RunError) -> u8 {
    match r {
        RunError::Sim { .. } | RunError::Aim { .. } => 1,
        _ => 2,
    }
}

fn validation_exit_code(v: &shatter::validation::ValidationError) -> u8 {
    match v {
        shatter::validation::ValidationError::Run(r) => run_exit_code(r),
        _ => 2,
    }
}

#[derive(Debug, thiserror::Error)]
#[error("{0}")]
struct InputError(String);

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env().unwrap_or_else(|_| "warn".into()),
        )
        .with_writer(std::io::stderr)
        // Colour only for a terminal: logs of sweeps and CI stay plain text.
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .init();
    let matches = Cli::command().get_matches();
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit());
    match dispatch(cli, &matches) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if e.chain().any(|c| c.is::<StdoutClosed>()) => ExitCode::from(141),
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(exit_code(&e))
        }
    }
}

/// Runs the command; `matches` tells which flags were given.
fn dispatch(cli: Cli, matches: &clap::ArgMatches) -> anyhow::Result<()> {
    let Some(command) = cli.command else {
        return cli::gui::gui(
            None,
            0,
            "free-collision",
            None,
            None,
            None,
            false,
            [1600.0, 1000.0],
        );
    };
    match command {
        Command::Run(args) => run_command(args),
        Command::Resume {
            dir,
            threads,
            t_end_s,
            quiet,
        } => {
            let opts = RunOptions {
                out_dir: dir.clone(),
                threads,
                progress: !quiet,
                ..RunOptions::default()
            };
            let report = shatter::run::resume_to(&opts, t_end_s)?;
            say!(
                "resumed: {} steps in total; outputs in {}",
                report.steps,
                dir.display()
            )?;
            Ok(())
        }
        Command::Validate {
            scenario,
            overrides,
            threads,
            json,
        } => {
            let ReadScenario {
                scenario: scn,
                materials,
                origin,
                text,
            } = read_scenario(&scenario, &overrides)?;
            let report = validate(&scn, &materials, threads).map_err(|e| {
                use shatter::validation::ValidationError as V;
                match e.downcast::<V>() {
                    // Named as the load's checks name a key: file and line.
                    Ok(V::Key { key, message }) => shatter::scenario::invalid_after_load(
                        &text,
                        &origin,
                        &overrides,
                        key.to_string(),
                        message,
                    )
                    .into(),
                    Ok(V::Scene(m)) => V::Scene(format!("{origin}: {m}")).into(),
                    Ok(other) => other.into(),
                    Err(e) => e,
                }
            })?;
            if json {
                say!("{}", serde_json::to_string_pretty(&report)?)?;
            } else {
                for (k, v) in report.as_object().into_iter().flatten() {
                    say!("{k:<28} {v}")?;
                }
            }
            Ok(())
        }
        Command::Plot {
            dirs,
            out,
            frames,
            color,
        } => cli::plot::plot_command(dirs, out, frames, color),
        Command::Bench(args) => {
            let given = matches
                .subcommand_matches("bench")
                .map(cli::bench::given_flags);
            cli::bench::bench(args, &given.unwrap_or_default())
        }
        Command::Sweep(args) => cli::sweep::sweep(args),
        Command::Catalog { dir, csv } => cli::sweep::catalog(dir, csv),
        Command::Gui {
            screenshot,
            frames,
            preset,
            angle_deg,
            speed_vesc,
            particles,
            paused,
            width,
            height,
        } => cli::gui::gui(
            screenshot,
            frames,
            &preset,
            angle_deg,
            speed_vesc,
            particles,
            paused,
            [width, height],
        ),
        Command::Eos(args) => cli::eos::eos(args),
    }
}

/// `shatter run`.
fn run_command(args: RunArgs) -> anyhow::Result<()> {
    let RunArgs {
        scenario,
        out,
        mut overrides,
        t_end_s,
        threads,
        particles,
        snapshots,
        record,
        quiet,
    } = args;
    if let Some(t) = t_end_s {
        set_once(&overrides, "--t-end-s", "time.t_end_s")?;
        // As TOML writes it: `nan` (Rust's `NaN` would read as a string).
        let t = if t.is_nan() {
            "nan".to_string()
        } else {
            format!("{t:e}")
        };
        overrides.push(format!("time.t_end_s={t}"));
    }
    if let Some(n) = particles {
        set_once(&overrides, "--particles", "setup.particles")?;
        overrides.push(format!("setup.particles={n}"));
    }
    let ReadScenario {
        scenario: scn,
        materials,
        origin,
        ..
    } = read_scenario(&scenario, &overrides)?;
    let recording = record.recording(&out)?;
    // The default recording is of 3D scenes only, and only with rerun.
    if record.rrd_every.is_some() && recording == Recording::Default {
        let why = if !cfg!(feature = "rerun") {
            Some(
                "this build of shatter has no rerun support (build with the `rerun` feature)"
                    .to_string(),
            )
        } else if scn.run.dimension != 3 {
            Some(format!(
                "a {}D scene writes no recording unless asked; give --rrd FILE",
                scn.run.dimension
            ))
        } else {
            None
        };
        if let Some(why) = why {
            return Err(InputError(format!("--rrd-every: {why}")).into());
        }
    }
    let opts = RunOptions {
        out_dir: out.clone(),
        threads,
        snapshots,
        progress: !quiet,
        scenario_origin: origin,
        record: recording,
        record_every: record.rrd_every,
        ..RunOptions::default()
    };
    let report = run(&scn, &materials, &opts)?;
    say!(
        "{}: {} particles, h = {:.4e} m, {} steps in {:.2} s; outputs in {}",
        scn.run.name,
        report.n_particles,
        smoothing_length_m(&scn, &materials),
        report.steps,
        report.wall_time_s,
        out.display()
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::Cli;
    use clap::{CommandFactory, Parser};

    /// Every command, argument and flag says what it is in `--help`.
    #[test]
    fn every_argument_has_help() {
        let cli = Cli::command();
        cli.clone().debug_assert();
        let mut missing = Vec::new();
        for cmd in cli.get_subcommands() {
            if cmd.get_about().is_none() {
                missing.push(cmd.get_name().to_string());
            }
            for arg in cmd.get_arguments() {
                if arg.get_help().is_none() && arg.get_id() != "help" {
                    missing.push(format!("{} {}", cmd.get_name(), arg.get_id()));
                }
            }
        }
        assert!(missing.is_empty(), "no help text: {missing:?}");
    }

    /// Every numeric flag takes a negative value, so that our checks (or
    /// its parser) name what is wrong with it: otherwise clap reads `-1` as
    /// an unknown flag ("unexpected argument '-1' found"). A real one also
    /// takes `-inf` and `-nan`, which clap's negative numbers (digits only)
    /// leave out: it takes any value starting with `-`.
    #[test]
    fn every_numeric_flag_takes_a_negative_value() {
        use std::any::TypeId;
        let real = [TypeId::of::<f64>(), TypeId::of::<f32>()];
        let whole = [
            TypeId::of::<usize>(),
            TypeId::of::<u64>(),
            TypeId::of::<u32>(),
        ];
        let cli = Cli::command();
        let mut refused = Vec::new();
        let mut numeric_flags = 0;
        for cmd in std::iter::once(&cli).chain(cli.get_subcommands()) {
            for arg in cmd.get_arguments() {
                let ty = arg.get_value_parser().type_id();
                let takes = if real.iter().any(|t| ty == *t) {
                    arg.is_allow_hyphen_values_set()
                } else if whole.iter().any(|t| ty == *t) {
                    arg.is_allow_negative_numbers_set()
                } else {
                    continue;
                };
                numeric_flags += 1;
                if !takes {
                    refused.push(format!("{} --{}", cmd.get_name(), arg.get_id()));
                }
            }
        }
        assert!(numeric_flags >= 20, "{numeric_flags} numeric flags found");
        assert!(refused.is_empty(), "take no negative value: {refused:?}");
        // A negative time parses, for the resume's own check to refuse.
        for t in ["-1", "-inf", "-NaN"] {
            let parsed = Cli::try_parse_from(["shatter", "resume", "d", "--t-end-s", t]);
            assert!(parsed.is_ok(), "{t}: {:?}", parsed.err());
        }
        let err = Cli::try_parse_from(["shatter", "run", "--out", "d", "--threads", "-1"])
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(err.contains("invalid value '-1' for '--threads"), "{err}");
    }
}

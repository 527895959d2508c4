//! `shatter bench`: the measurements of speed and of speed against error,
//! and which flags each of them reads.

use crate::{InputError, count, emit, threads};
use anyhow::Context as _;
use std::path::PathBuf;

/// `shatter bench`: what to measure and on what.
#[derive(clap::Args)]
pub(crate) struct BenchArgs {
    /// What to measure.
    #[arg(value_enum, default_value_t = BenchWhat::Throughput)]
    what: BenchWhat,
    /// Output folder for the tables and plots.
    #[arg(long, short, default_value = "bench")]
    out: PathBuf,
    /// Particle counts (throughput: default 5000,20000,100000; fragments:
    /// 2000,5000,10000; tree, of the default state: 20000).
    #[arg(long, allow_negative_numbers = true, value_delimiter = ',', value_parser = count)]
    particles: Vec<usize>,
    /// Fragments: the finished high-resolution run to compare with (a
    /// `shatter run` folder with outcome.json); its scene is rerun.
    #[arg(long, value_name = "DIR")]
    reference: Option<PathBuf>,
    /// Models of the throughput runs.
    #[arg(long, value_delimiter = ',', default_values_t = ["hydro".to_string(), "solid".to_string()])]
    models: Vec<String>,
    /// Thread counts (throughput), or the one thread count of the other
    /// measurements (by default the largest, 2).
    #[arg(long, allow_negative_numbers = true, value_delimiter = ',', default_values_t = [1, 2], value_parser = threads)]
    threads: Vec<usize>,
    /// Timed steps per throughput run, at least (after --warmup untimed
    /// ones; with sub-stepped gravity the window holds whole gravity
    /// intervals).
    #[arg(long, allow_negative_numbers = true, default_value_t = 20, value_parser = bench_steps)]
    steps: usize,
    /// Untimed steps before the timed ones (throughput).
    #[arg(long, allow_negative_numbers = true, default_value_t = 3, value_parser = warmup_steps)]
    warmup: u64,
    /// Accuracy: the seconds-long sweep (small problems, few settings).
    #[arg(long)]
    quick: bool,
    /// Accuracy: redraw the tables and plots of a saved accuracy.csv instead of measuring.
    #[arg(long, value_name = "CSV")]
    replot: Option<PathBuf>,
    /// Override a key of the throughput or fragments scene, e.g. --set gravity.substeps=1 (repeatable).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    overrides: Vec<String>,
    /// Tree: the states to measure, snapshot files (DIR/snapshots/NNNNNN.csv)
    /// or run folders (their last snapshot); default: the paper's scene at
    /// its start with each of --particles (default 20000).
    #[arg(long, value_delimiter = ',', value_name = "PATH")]
    state: Vec<PathBuf>,
    /// Tree: the opening angles.
    #[arg(long, allow_hyphen_values = true, value_delimiter = ',', default_values_t = [0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 1.0])]
    thetas: Vec<f64>,
}

/// The most steps `--steps` and `--warmup` take: a whole 2000-minute run
/// of the paper's scene is about 100,000 steps, and a throughput window
/// ten times that long measures nothing a shorter one does not (a typo of
/// a few zeros would otherwise run for days).
const MAX_BENCH_STEPS: u64 = 1_000_000;

/// `--steps`: a [`count`] of at most [`MAX_BENCH_STEPS`].
fn bench_steps(s: &str) -> Result<usize, String> {
    let n = count(s)?;
    if n as u64 > MAX_BENCH_STEPS {
        return Err(steps_over_max());
    }
    Ok(n)
}

/// `--warmup`: 0 to [`MAX_BENCH_STEPS`].
fn warmup_steps(s: &str) -> Result<u64, String> {
    s.parse::<u64>()
        .ok()
        .filter(|&n| n <= MAX_BENCH_STEPS)
        .ok_or_else(|| format!("must be a whole number, {}", steps_over_max()))
}

/// The bound and why, as the errors say it.
fn steps_over_max() -> String {
    format!(
        "at most {MAX_BENCH_STEPS} (a whole 2000-minute run of the paper's scene is about 100,000 steps)"
    )
}

#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum BenchWhat {
    /// Whole solver steps of the paper's scene.
    Throughput,
    /// Error against wall time for each accuracy knob.
    Accuracy,
    /// The largest fragment's mass against a high-resolution run.
    Fragments,
    /// The gravity tree against direct summation, with the walk's work.
    Tree,
}

impl BenchWhat {
    /// Its name on the command line.
    fn name(self) -> &'static str {
        match self {
            BenchWhat::Throughput => "throughput",
            BenchWhat::Accuracy => "accuracy",
            BenchWhat::Fragments => "fragments",
            BenchWhat::Tree => "tree",
        }
    }

    /// The flags (clap ids) this measurement reads, besides `--out`.
    fn reads(self) -> &'static [&'static str] {
        match self {
            BenchWhat::Throughput => &[
                "particles",
                "models",
                "threads",
                "steps",
                "warmup",
                "overrides",
            ],
            BenchWhat::Accuracy => &["threads", "quick", "replot"],
            BenchWhat::Fragments => &["reference", "particles", "threads", "overrides"],
            BenchWhat::Tree => &["particles", "threads", "state", "thetas"],
        }
    }
}

/// Refuses a bench flag that the chosen measurement would not read (or
/// that another given flag makes moot), so that no one reads a table that
/// silently ignored what they asked for. `given`: the ids of the flags on
/// the command line; `n_threads`: how many `--threads` values they hold.
fn bench_flags_apply(
    what: BenchWhat,
    given: &[String],
    n_threads: usize,
) -> Result<(), InputError> {
    use clap::Args as _;
    let bench = BenchArgs::augment_args(clap::Command::new("bench"));
    let flag = |id: &str| {
        bench
            .get_arguments()
            .find(|a| a.get_id() == id)
            .and_then(|a| a.get_long())
            .map_or_else(|| id.to_string(), |l| format!("--{l}"))
    };
    let name = what.name();
    let has = |id: &str| given.iter().any(|g| g == id);
    // Not `what`, `out` or the derive's group of all flags (`BenchArgs`).
    let is_flag = |id: &str| {
        !["what", "out"].contains(&id) && bench.get_arguments().any(|a| a.get_id() == id)
    };
    if let Some(id) = given
        .iter()
        .find(|g| is_flag(g) && !what.reads().contains(&g.as_str()))
    {
        let reads: Vec<String> = what.reads().iter().map(|id| flag(id)).collect();
        return Err(InputError(format!(
            "bench {name} does not use {}; it reads --out, {}",
            flag(id),
            reads.join(", ")
        )));
    }
    if !matches!(what, BenchWhat::Throughput) && has("threads") && n_threads > 1 {
        return Err(InputError(format!(
            "--threads: bench {name} runs on one thread count; give one, not {n_threads}"
        )));
    }
    let moot = match what {
        BenchWhat::Tree if has("state") && has("particles") => Some((
            "particles",
            "--particles sizes the default state, the paper's scene at its start; with --state the states are the given snapshots",
        )),
        BenchWhat::Accuracy if has("replot") => ["quick", "threads"]
            .into_iter()
            .find(|id| has(id))
            .map(|id| {
                (
                    id,
                    "--replot redraws a saved accuracy.csv and measures nothing",
                )
            }),
        _ => None,
    };
    match moot {
        Some((id, why)) => Err(InputError(format!(
            "bench {name}: {} has no effect here: {why}",
            flag(id)
        ))),
        None => Ok(()),
    }
}

/// The ids of the flags given on the command line of `m` (not defaults).
pub(crate) fn given_flags(m: &clap::ArgMatches) -> Vec<String> {
    m.ids()
        .filter(|id| m.value_source(id.as_str()) == Some(clap::parser::ValueSource::CommandLine))
        .map(|id| id.to_string())
        .collect()
}

/// `shatter bench`: runs the measurement and writes its tables and plots.
/// `given`: the flags on its command line ([`given_flags`]).
pub(crate) fn bench(args: BenchArgs, given: &[String]) -> anyhow::Result<()> {
    bench_flags_apply(args.what, given, args.threads.len())?;
    let max_theta = shatter::gravity::MAX_THETA;
    if let Some(t) = args
        .thetas
        .iter()
        .find(|t| !(**t > 0.0 && **t <= max_theta))
    {
        let t = shatter::quote::Num(*t);
        return Err(InputError(format!(
            "--thetas: {t} is not an opening angle; allowed: above 0 and at most {max_theta}, as a scene's gravity.theta"
        ))
        .into());
    }
    crate::sets_distinct(&args.overrides)?;
    // Keys the bench sets from its own flags: a --set of one was ignored
    // (run.model) or made every row the same size under the flag's labels.
    for o in &args.overrides {
        let key = shatter::scenario::override_key(o);
        let why = match (key, args.what) {
            ("setup.particles", _) => "the bench sets it for each measurement; give --particles",
            ("run.model", BenchWhat::Fragments) => {
                "the runs take the reference run's model, to be compared with it"
            }
            ("run.model", _) => "the bench sets it for each measurement; give --models",
            _ => continue,
        };
        return Err(InputError(format!("--set {key}: {why}")).into());
    }
    let out = args.out.as_path();
    shatter::output::into_dir(
        out,
        |e| {
            InputError(format!(
                "--out {}: cannot make this folder: {e}",
                out.display()
            ))
            .into()
        },
        || measure(&args),
    )
}

/// The measurement of `shatter bench`, into `args.out`, which exists.
fn measure(args: &BenchArgs) -> anyhow::Result<()> {
    use shatter::bench;
    let BenchArgs {
        what,
        out,
        particles,
        reference,
        models,
        threads,
        steps,
        warmup,
        quick,
        replot,
        overrides,
        state: states,
        thetas,
    } = args;
    let (what, steps, warmup, quick) = (*what, *steps as u64, *warmup, *quick);
    let (out, reference, replot) = (out.as_path(), reference.as_deref(), replot.as_deref());
    let write = |name: &str, text: &str| -> anyhow::Result<()> {
        let path = out.join(name);
        std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
        say!("wrote {}", path.display())?;
        Ok(())
    };
    let particles = match (particles.is_empty(), what) {
        (false, _) => particles.to_vec(),
        (true, BenchWhat::Fragments) => vec![2000, 5000, 10000],
        (true, BenchWhat::Tree) => vec![20000],
        (true, _) => vec![5000, 20000, 100000],
    };
    // Progress lines: a closed output is reported by the next `write`.
    let print_row = |r: &bench::AccuracyRow| {
        let _ = say!(
            "{:>9} {:>17} = {:<14} {} = {:.3e} in {:.3} s",
            r.problem,
            r.knob,
            r.value,
            r.error_name,
            r.error,
            r.wall_s
        );
    };
    match what {
        BenchWhat::Throughput => {
            let mut rows = Vec::new();
            for &n in &particles {
                for m in models {
                    for &t in threads {
                        let r = bench::throughput(m, n, t, warmup, steps, overrides)?;
                        say!("{r}")?;
                        rows.push(r);
                    }
                }
            }
            write("throughput.csv", &bench::throughput_csv(&rows))?;
            write("throughput.md", &bench::throughput_markdown(&rows))?;
        }
        BenchWhat::Accuracy => {
            let plan = if quick {
                bench::AccuracyPlan::quick()
            } else {
                bench::AccuracyPlan::full()
            };
            let t = threads.iter().copied().max().unwrap_or(1);
            let rows = if let Some(csv) = replot {
                let text = std::fs::read_to_string(csv)
                    .map_err(|e| InputError(format!("cannot read {}: {e}", csv.display())))?;
                bench::accuracy_from_csv(&text)
                    .map_err(|e| InputError(format!("{}: {e}", csv.display())))?
            } else {
                bench::accuracy(&plan, t, &mut |r| print_row(r))?
            };
            write("accuracy.csv", &bench::accuracy_csv(&rows))?;
            write("accuracy.md", &bench::accuracy_markdown(&rows))?;
            for p in bench::accuracy_figures(out, &rows)? {
                say!("wrote {}", p.display())?;
            }
        }
        BenchWhat::Tree => {
            let t = threads.iter().copied().max().unwrap_or(1);
            let rows = bench::tree(states, &particles, thetas, t, &mut |r| {
                let _ = say!(
                    "{} theta {}: RMS rel. force error {:.3e}, max {:.3e}, {:.1} ms",
                    r.state,
                    r.theta,
                    r.rms_error,
                    r.max_error,
                    r.wall_s * 1e3
                );
            })?;
            write("tree.csv", &bench::tree_csv(&rows))?;
            write("tree.md", &bench::tree_markdown(&rows))?;
        }
        BenchWhat::Fragments => {
            let Some(reference) = reference else {
                return Err(InputError(
                    "bench fragments needs --reference DIR: a finished run of the scene at high resolution (shatter run scenarios/maindl2015/base.toml --out DIR)".into(),
                )
                .into());
            };
            let t = threads.iter().copied().max().unwrap_or(1);
            let rows = bench::fragments(reference, &particles, t, out, overrides, &mut |r| {
                print_row(r)
            })?;
            write("fragments.csv", &bench::accuracy_csv(&rows))?;
            write("fragments.md", &bench::accuracy_markdown(&rows))?;
            for p in bench::accuracy_figures(out, &rows)? {
                say!("wrote {}", p.display())?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{BenchWhat, bench_flags_apply, given_flags};
    use crate::Cli;
    use clap::{CommandFactory, ValueEnum};

    /// The bench flags given in `argv` (after `shatter bench`), checked.
    fn check(argv: &[&str]) -> Result<(), String> {
        let m = Cli::command()
            .try_get_matches_from([&["shatter", "bench"], argv].concat())
            .map_err(|e| e.to_string())?;
        let b = m.subcommand_matches("bench").unwrap();
        let what = b.get_one::<BenchWhat>("what").copied().unwrap();
        let threads = b.get_many::<usize>("threads").map_or(0, |t| t.count());
        bench_flags_apply(what, &given_flags(b), threads).map_err(|e| e.0)
    }

    /// The table of what each measurement reads names real flags, and
    /// every flag is read by some measurement.
    #[test]
    fn every_bench_flag_is_read_by_a_measurement() {
        let cmd = Cli::command();
        let bench = cmd.find_subcommand("bench").unwrap();
        let ids: Vec<&str> = bench.get_arguments().map(|a| a.get_id().as_str()).collect();
        for w in BenchWhat::value_variants() {
            assert_eq!(w.to_possible_value().unwrap().get_name(), w.name());
        }
        let read: Vec<&str> = BenchWhat::value_variants()
            .iter()
            .flat_map(|w| w.reads().iter().copied())
            .collect();
        for id in &read {
            assert!(ids.contains(id), "{id} is no bench flag");
        }
        for id in ids {
            assert!(
                ["what", "out", "help"].contains(&id) || read.contains(&id),
                "no measurement reads --{id}"
            );
        }
    }

    /// A flag the chosen measurement ignores is refused with what it reads;
    /// defaults and flags it reads pass.
    #[test]
    fn a_bench_flag_that_does_not_apply_is_refused() {
        for ok in [
            &[][..],
            &[
                "--particles",
                "100,200",
                "--models",
                "hydro",
                "--warmup",
                "1",
            ],
            &["tree", "--particles", "5000,20000", "--thetas", "0.5"],
            &["tree", "--state", "D", "--threads", "1"],
            &["throughput", "--threads", "1,2"],
            &["accuracy", "--quick", "--threads", "1", "--out", "b"],
            &["accuracy", "--replot", "b/accuracy.csv"],
            &[
                "fragments",
                "--reference",
                "R",
                "--set",
                "gravity.theta=0.5",
            ],
        ] {
            assert_eq!(check(ok), Ok(()), "{ok:?}");
        }
        let says = |argv: &[&str], what: &[&str]| {
            let err = check(argv).expect_err(&format!("{argv:?} is refused"));
            for w in what {
                assert!(err.contains(w), "{argv:?}: {err}");
            }
        };
        says(
            &["--thetas", "0.5"],
            &[
                "bench throughput does not use --thetas",
                "it reads --out, --particles, --models, --threads, --steps, --warmup, --set",
            ],
        );
        says(
            &["tree", "--models", "hydro"],
            &["bench tree does not use --models"],
        );
        says(
            &["accuracy", "--set", "a.b=1"],
            &["bench accuracy does not use --set"],
        );
        says(&["fragments", "--quick"], &["does not use --quick"]);
        says(
            &["tree", "--state", "D", "--particles", "5000"],
            &[
                "bench tree: --particles has no effect here",
                "with --state the states are the given snapshots",
            ],
        );
        says(
            &["accuracy", "--replot", "a.csv", "--quick"],
            &[
                "bench accuracy: --quick has no effect here",
                "measures nothing",
            ],
        );
        says(
            &["fragments", "--reference", "R", "--threads", "1,2"],
            &["--threads: bench fragments runs on one thread count; give one, not 2"],
        );
        says(
            &["accuracy", "--replot", "a.csv", "--threads", "1"],
            &["--threads has no effect here"],
        );
    }
}

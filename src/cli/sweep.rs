//! `shatter sweep` and `shatter catalog`: a grid's runs and their outcome
//! catalog.

use crate::{check_file_target, count, emit, set_once, sets_distinct, threads};
use anyhow::Context as _;
use std::path::PathBuf;

/// `shatter sweep`: every run of a grid.
#[derive(clap::Args)]
pub(crate) struct SweepArgs {
    /// Grid file.
    grid: PathBuf,
    /// Sweep folder.
    #[arg(long, short, required_unless_present = "list")]
    out: Option<PathBuf>,
    /// Runs at a time (the cores are shared among them).
    #[arg(long, allow_negative_numbers = true, default_value_t = 1, value_parser = count)]
    jobs: usize,
    /// Worker threads in all (default: all cores).
    #[arg(long, allow_negative_numbers = true, value_parser = threads)]
    threads: Option<usize>,
    /// Override a key of every run, e.g. --set time.t_end_s=3600 (repeatable).
    #[arg(long = "set", value_name = "KEY.PATH=VALUE")]
    overrides: Vec<String>,
    /// Total particle count of every run (same as --set setup.particles=N).
    #[arg(long, allow_negative_numbers = true)]
    particles: Option<usize>,
    /// Print the self-contained `shatter run` command of each run and exit.
    #[arg(long)]
    list: bool,
    /// Rerun the runs that failed before.
    #[arg(long)]
    retry_failed: bool,
    /// Write a rerun recording (run.rrd) in every run folder.
    #[arg(long)]
    rrd: bool,
    /// No progress bars.
    #[arg(long, short)]
    quiet: bool,
}

/// `shatter sweep`, or its plan with `--list`.
pub(crate) fn sweep(args: SweepArgs) -> anyhow::Result<()> {
    let SweepArgs {
        grid,
        out,
        jobs,
        threads,
        mut overrides,
        particles,
        list,
        retry_failed,
        rrd,
        quiet,
    } = args;
    sets_distinct(&overrides)?;
    if let Some(n) = particles {
        set_once(&overrides, "--particles", "setup.particles")?;
        overrides.push(format!("setup.particles={n}"));
    }
    if list {
        let g = shatter::scenario::grid::Grid::load(&grid)?;
        let out = out.unwrap_or_else(|| PathBuf::from("sweep"));
        let runs = shatter::sweep::plan(&g, &out);
        shatter::sweep::check_scenarios(&g, &grid, &runs, &overrides)?;
        for r in runs {
            let mut c = shatter::sweep::command(&grid, &g, &r, &overrides);
            if !rrd {
                c.push_str(" --no-rrd");
            }
            say!("{c}")?;
        }
        return Ok(());
    }
    let out = out.expect("clap requires --out without --list");
    let opts = shatter::sweep::SweepOptions {
        jobs,
        threads,
        overrides,
        retry_failed,
        record: rrd,
        progress: !quiet,
    };
    let r = shatter::sweep::run_sweep(&grid, &out, &opts)?;
    say!(
        "{} run{}: {} done before, {} finished, {} resumed, {} failed; catalog {}",
        r.runs,
        if r.runs == 1 { "" } else { "s" },
        r.skipped,
        r.finished,
        r.resumed,
        r.failed.len(),
        shatter::sweep::Catalog::path(&out).display()
    )?;
    for (name, e) in &r.failed {
        say!("  failed: {name}: {e}")?;
    }
    // A sweep with failed runs is not done: scripts and array jobs see it.
    if r.failed.is_empty() {
        Ok(())
    } else {
        anyhow::bail!(
            "{} of {} runs failed (listed above); --retry-failed runs them again",
            r.failed.len(),
            r.runs
        )
    }
}

/// `shatter catalog`: the catalog of the sweep in `dir` as a table, or all
/// of it as CSV to a file (`-`: standard output).
pub(crate) fn catalog(dir: PathBuf, csv: Option<PathBuf>) -> anyhow::Result<()> {
    if let Some(p) = csv.as_ref().filter(|p| p.as_os_str() != "-") {
        check_file_target("--csv", p)?;
    }
    let (header, rows) = shatter::sweep::read_catalog(&dir)?;
    match csv {
        Some(p) if p.as_os_str() == "-" => {
            emit(&shatter::sweep::catalog_csv(&header, &rows))?;
        }
        Some(p) => {
            shatter::output::write_atomic(
                &p,
                shatter::sweep::catalog_csv(&header, &rows).as_bytes(),
            )
            .with_context(|| format!("writing {}", p.display()))?;
            say!("{} rows to {}", rows.len(), p.display())?;
        }
        None => emit(&catalog_table(&header, &rows))?,
    }
    Ok(())
}

/// The catalog's main columns as an aligned table (the CSV has them all).
fn catalog_table(header: &[String], rows: &[Vec<String>]) -> String {
    let skip = [
        "grid_index",
        "error",
        "impact_t_s",
        "impact_b_km",
        "m1_kg",
        "m2_kg",
        "m3_kg",
        "m1_water_kg",
        "m2_water_kg",
        "m3_water_kg",
        "water_retained_largest_frac",
        "shatter_version",
        "dir",
    ];
    let cols: Vec<usize> = (0..header.len())
        .filter(|&c| !skip.contains(&header[c].as_str()))
        .collect();
    let short = |s: &str| match s.parse::<f64>() {
        Ok(v) if s.contains('.') || s.contains('e') => format!("{v:.4}"),
        _ => s.to_string(),
    };
    let cells: Vec<Vec<String>> = rows
        .iter()
        .map(|r| cols.iter().map(|&c| short(&r[c])).collect())
        .collect();
    let width: Vec<usize> = cols
        .iter()
        .enumerate()
        .map(|(k, &c)| {
            cells
                .iter()
                .map(|r| r[k].len())
                .chain([header[c].len()])
                .max()
                .unwrap_or(0)
        })
        .collect();
    let line = |v: Vec<&str>| {
        let mut s = v
            .iter()
            .zip(&width)
            .map(|(x, w)| format!("{x:<w$}"))
            .collect::<Vec<_>>()
            .join("  ");
        s.truncate(s.trim_end().len());
        s.push('\n');
        s
    };
    let mut out = line(cols.iter().map(|&c| header[c].as_str()).collect());
    for r in &cells {
        out.push_str(&line(r.iter().map(String::as_str).collect()));
    }
    out
}

//! Sweeps: every point of a scenario grid (Table 3 of the paper: 7 v0 by
//! 6 b0, both models) run in its own folder, resumable, with the outcomes
//! gathered in an SQLite catalog.
//!
//! A sweep folder holds `runs/NAME/` (each an ordinary run folder) and
//! `catalog.sqlite` (one row per run, keyed by name). Restarting a sweep
//! with the same command skips finished and failed runs (failures are
//! recorded; `retry_failed` reruns them), continues killed runs from their
//! checkpoints and runs the rest. A catalog row is written in one SQLite
//! transaction once its run folder is complete, and the catalog is brought
//! up to date from the run folders at every start, so a kill at any moment
//! loses nothing and duplicates nothing.
//!
//! A finished or interrupted run is only kept or continued when it is the
//! run this sweep would make: a sweep restarted with another `--particles`
//! or `--set` is refused before anything starts, rather than mixing scenes
//! in one catalog, and so is a folder whose run.json does not read, rather
//! than clearing what it cannot account for. A finished collision run
//! without a readable outcome.json is resumed from its last checkpoint,
//! which writes it again.

use crate::material::Material;
use crate::scenario::Scenario;
use crate::scenario::grid::{Axis, AxisValue, Grid, GridError, GridPoint};
use rusqlite::{Connection, params_from_iter, types::Value};
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error(transparent)]
    Grid(#[from] GridError),
    #[error("catalog {path}")]
    Catalog {
        path: PathBuf,
        source: rusqlite::Error,
    },
    #[error("{path}: {message}")]
    Folder { path: PathBuf, message: String },
    /// A sweep `--set` of a key the grid sets itself: every run would get
    /// the one value under its grid point's name.
    #[error("--set {key}: {why}")]
    Override { key: String, why: String },
    /// A grid point whose scenario does not load: the grid (or the sweep's
    /// own `--set`) is wrong, so nothing is started.
    #[error("run {name} of the grid")]
    Scenario {
        name: String,
        #[source]
        source: Box<crate::scenario::ScenarioError>,
    },
}

/// One run of a sweep.
#[derive(Clone, Debug)]
pub struct PlannedRun {
    /// Position in the grid's order.
    pub index: usize,
    pub point: GridPoint,
    pub dir: PathBuf,
}

/// What is known of a run folder.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RunState {
    /// No run.json, or a run killed before its first checkpoint.
    NotStarted,
    /// Killed or interrupted: has a checkpoint to resume from.
    Interrupted,
    Finished,
    Failed(String),
}

/// The runs of `grid` under `out`, in grid order.
pub fn plan(grid: &Grid, out: &Path) -> Vec<PlannedRun> {
    grid.points()
        .into_iter()
        .enumerate()
        .map(|(index, point)| PlannedRun {
            index,
            dir: out.join("runs").join(&point.name),
            point,
        })
        .collect()
}

/// Loads the scenario of every run (the base with the run's and the
/// sweep's `extra` overrides), so that a bad axis key, value or override is
/// refused before anything starts, rather than failing every run.
pub fn check_scenarios(
    grid: &Grid,
    grid_file: &Path,
    runs: &[PlannedRun],
    extra: &[String],
) -> Result<Vec<(Scenario, Vec<Material>)>, SweepError> {
    for o in extra {
        let key = crate::scenario::override_key(o);
        let why = if key == "run.model" {
            Some("the grid's `models` list sets the model of each run".to_string())
        } else {
            grid.axes.iter().any(|a| a.key == key).then(|| {
                "an axis of the grid sets this key; change its values in the grid".to_string()
            })
        };
        if let Some(why) = why {
            return Err(SweepError::Override {
                key: key.to_string(),
                why,
            });
        }
    }
    let base = grid.base_path(grid_file);
    runs.iter()
        .map(|r| {
            let overrides: Vec<String> = r.point.overrides.iter().chain(extra).cloned().collect();
            crate::scenario::load_scenario(&base, &overrides).map_err(|e| SweepError::Scenario {
                name: r.point.name.clone(),
                source: Box::new(e),
            })
        })
        .collect()
}

fn read_json(path: &Path) -> Option<serde_json::Value> {
    serde_json::from_slice(&std::fs::read(path).ok()?).ok()
}

/// The state of a run folder, from its run.json and checkpoint; why not,
/// when a run.json is there but is not one a run writes.
pub fn state(dir: &Path) -> Result<RunState, String> {
    let bytes = match std::fs::read(dir.join("run.json")) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(RunState::NotStarted),
        Err(e) => return Err(e.to_string()),
    };
    let run: serde_json::Value = serde_json::from_slice(&bytes).map_err(|e| e.to_string())?;
    match run["status"].as_str() {
        Some("finished") => Ok(RunState::Finished),
        Some("failed") => Ok(RunState::Failed(
            run["error"].as_str().unwrap_or("failed").to_string(),
        )),
        Some("running") if dir.join("checkpoint.bin").is_file() => Ok(RunState::Interrupted),
        Some("running") => Ok(RunState::NotStarted),
        _ => Err(format!(
            "its status is {}, not one a run writes (running, finished or failed)",
            run["status"]
        )),
    }
}

/// Why the run recorded in `dir` is not the one `s` and `materials` make:
/// the first key of its scene (run.json) that differs, with both values.
/// `None` when they agree.
fn recorded_difference(dir: &Path, s: &Scenario, materials: &[Material]) -> Option<String> {
    let run = read_json(&dir.join("run.json"))?;
    let Some(recorded) = run["scenario_toml"]
        .as_str()
        .and_then(|t| toml::from_str::<Scenario>(t).ok())
    else {
        return Some("its run.json holds no scene this version of shatter reads".into());
    };
    let Ok(recorded_materials) = serde_json::from_value::<Vec<Material>>(run["materials"].clone())
    else {
        return Some("its run.json holds no materials this version of shatter reads".into());
    };
    // Materials by name, so that a difference names the material.
    let by_name = |m: &[Material]| {
        serde_json::Value::Object(
            m.iter()
                .map(|m| (m.name.clone(), serde_json::to_value(m).unwrap_or_default()))
                .collect(),
        )
    };
    let scene = |s: &Scenario| serde_json::to_value(s).unwrap_or_default();
    let (key, there, here) = first_difference(&scene(&recorded), &scene(s), "").or_else(|| {
        first_difference(
            &by_name(&recorded_materials),
            &by_name(materials),
            "material ",
        )
    })?;
    Some(format!("`{key}` is {there} there, {here} here"))
}

/// The first path (dotted keys) at which `a` and `b` differ, with the two
/// values (`absent` where one has no such key).
fn first_difference(
    a: &serde_json::Value,
    b: &serde_json::Value,
    path: &str,
) -> Option<(String, String, String)> {
    use serde_json::Value as J;
    let join = |k: &str| {
        if path.is_empty() || path.ends_with(' ') {
            format!("{path}{k}")
        } else {
            format!("{path}.{k}")
        }
    };
    match (a, b) {
        (J::Object(x), J::Object(y)) => {
            let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
            keys.into_iter().find_map(|k| match (x.get(k), y.get(k)) {
                (Some(u), Some(v)) => first_difference(u, v, &join(k)),
                (u, v) => {
                    let show = |w: Option<&J>| w.map_or("absent".to_string(), J::to_string);
                    Some((join(k), show(u), show(v)))
                }
            })
        }
        (J::Array(x), J::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (u, v))| first_difference(u, v, &join(&i.to_string()))),
        _ if a == b => None,
        _ => Some((path.to_string(), a.to_string(), b.to_string())),
    }
}

/// The `shatter run` command that makes one run by itself (what a cluster
/// array job runs; `extra` are the sweep's own overrides).
pub fn command(grid_file: &Path, grid: &Grid, run: &PlannedRun, extra: &[String]) -> String {
    let quote = |s: &str| {
        if s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "._-/=+:,".contains(c))
        {
            s.to_string()
        } else {
            format!("'{}'", s.replace('\'', r"'\''"))
        }
    };
    let mut c = format!(
        "shatter run {} --out {} -q",
        quote(&grid.base_path(grid_file).display().to_string()),
        quote(&run.dir.display().to_string())
    );
    for o in run.point.overrides.iter().chain(extra) {
        c.push_str(" --set ");
        c.push_str(&quote(o));
    }
    c
}

/// A catalog column name for a dotted scenario key (`impact.v0_mps` ->
/// `impact_v0_mps`).
pub fn column_name(key: &str) -> String {
    key.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect()
}

/// The outcome columns of the catalog, after the grid's own axis columns.
const OUTCOME_COLUMNS: &[(&str, &str)] = &[
    ("particles", "INTEGER"),
    ("status", "TEXT NOT NULL"),
    ("error", "TEXT"),
    ("impact_t_s", "REAL"),
    ("impact_speed_mps", "REAL"),
    ("impact_speed_vesc", "REAL"),
    ("impact_angle_deg", "REAL"),
    ("impact_b_km", "REAL"),
    // The paper's protocol: contact looked for at output times (Tables 4, 5).
    ("impact_at_output_t_s", "REAL"),
    ("impact_at_output_speed_mps", "REAL"),
    ("impact_at_output_angle_deg", "REAL"),
    ("n_fragments", "INTEGER"),
    ("m1_frac", "REAL"),
    ("m2_frac", "REAL"),
    ("m3_frac", "REAL"),
    ("m1_kg", "REAL"),
    ("m2_kg", "REAL"),
    ("m3_kg", "REAL"),
    ("m1_water_kg", "REAL"),
    ("m2_water_kg", "REAL"),
    ("m3_water_kg", "REAL"),
    ("water_retained_largest_frac", "REAL"),
    ("water_retained_three_largest_frac", "REAL"),
    ("classification", "TEXT"),
    ("wall_time_s", "REAL"),
    ("shatter_version", "TEXT"),
    ("dir", "TEXT NOT NULL"),
];

/// The outcome catalog of a sweep.
pub struct Catalog {
    conn: Connection,
    path: PathBuf,
    axes: Vec<String>,
}

impl Catalog {
    pub fn path(sweep_dir: &Path) -> PathBuf {
        sweep_dir.join("catalog.sqlite")
    }

    /// Opens (or creates) the catalog for a grid with these axes.
    pub fn open(sweep_dir: &Path, grid_axes: &[Axis]) -> Result<Self, SweepError> {
        let path = Self::path(sweep_dir);
        let e = |source| catalog_error(&path, source);
        let conn = Connection::open(&path).map_err(e)?;
        let axes: Vec<String> = grid_axes.iter().map(|a| column_name(&a.key)).collect();
        let mut cols = vec![
            "grid_index INTEGER NOT NULL".to_string(),
            "name TEXT PRIMARY KEY".to_string(),
            "model TEXT NOT NULL".to_string(),
        ];
        cols.extend(
            grid_axes
                .iter()
                .zip(&axes)
                .map(|(a, c)| format!("{c} {}", a.column_type())),
        );
        cols.extend(OUTCOME_COLUMNS.iter().map(|(n, t)| format!("{n} {t}")));
        conn.execute_batch(&format!(
            "PRAGMA busy_timeout = 10000; CREATE TABLE IF NOT EXISTS runs ({});",
            cols.join(", ")
        ))
        .map_err(e)?;
        // A catalog made for another grid is refused rather than mixed.
        let have: Vec<String> = {
            let mut st = conn
                .prepare("SELECT name FROM pragma_table_info('runs')")
                .map_err(e)?;
            st.query_map([], |r| r.get(0))
                .map_err(e)?
                .collect::<Result<_, _>>()
                .map_err(e)?
        };
        if let Some(missing) = axes.iter().find(|a| !have.contains(a)) {
            return Err(SweepError::Folder {
                path: path.clone(),
                message: format!(
                    "this catalog has no column `{missing}`: it belongs to another grid; use another --out"
                ),
            });
        }
        // A catalog of an earlier version lacks the outcome columns added
        // since: add them (every row is rewritten from its run folder at
        // the start of a sweep), rather than fail at the first row.
        for (name, ty) in OUTCOME_COLUMNS {
            if !have.iter().any(|h| h == name) {
                let ty = ty.trim_end_matches(" NOT NULL");
                conn.execute_batch(&format!("ALTER TABLE runs ADD COLUMN {name} {ty}"))
                    .map_err(e)?;
            }
        }
        Ok(Self { conn, path, axes })
    }

    /// Writes (or replaces) the row of one run from its folder, in one transaction.
    pub fn record(&mut self, run: &PlannedRun) -> Result<(), SweepError> {
        let row = row_of(run, &self.axes);
        let names: Vec<&str> = row.iter().map(|(n, _)| n.as_str()).collect();
        let sql = format!(
            "INSERT OR REPLACE INTO runs ({}) VALUES ({})",
            names.join(", "),
            vec!["?"; names.len()].join(", ")
        );
        let e = |source| catalog_error(&self.path, source);
        let tx = self.conn.transaction().map_err(e)?;
        tx.execute(&sql, params_from_iter(row.into_iter().map(|(_, v)| v)))
            .map_err(e)?;
        tx.commit().map_err(e)
    }

    /// Names of the runs in the catalog.
    pub fn names(&self) -> Result<Vec<String>, SweepError> {
        let e = |source| catalog_error(&self.path, source);
        let mut st = self
            .conn
            .prepare("SELECT name FROM runs ORDER BY grid_index")
            .map_err(e)?;
        st.query_map([], |r| r.get(0))
            .map_err(e)?
            .collect::<Result<_, _>>()
            .map_err(e)
    }
}

/// A catalog error; a damaged file is named as such, with what to do: the
/// catalog holds nothing its run folders do not.
fn catalog_error(path: &Path, source: rusqlite::Error) -> SweepError {
    use rusqlite::ErrorCode::{DatabaseCorrupt, NotADatabase};
    match source.sqlite_error_code() {
        Some(DatabaseCorrupt | NotADatabase) => SweepError::Folder {
            path: path.into(),
            message: format!(
                "is damaged ({}); it holds only what the run folders hold: remove it and run the sweep's command again, which writes it anew",
                source
                    .sqlite_error()
                    .map_or_else(|| source.to_string(), |f| f.to_string())
            ),
        },
        _ => SweepError::Catalog {
            path: path.into(),
            source,
        },
    }
}

/// The catalog of a sweep folder as a header and rows of text (grid order).
pub fn read_catalog(sweep_dir: &Path) -> Result<(Vec<String>, Vec<Vec<String>>), SweepError> {
    let path = Catalog::path(sweep_dir);
    if !path.is_file() {
        return Err(SweepError::Folder {
            path,
            message: "no catalog here (is this the --out folder of a sweep?)".into(),
        });
    }
    let e = |source| catalog_error(&path, source);
    let conn = Connection::open_with_flags(&path, rusqlite::OpenFlags::SQLITE_OPEN_READ_ONLY)
        .map_err(e)?;
    // An empty file, or another program's database.
    let has_runs: bool = conn
        .query_row(
            "SELECT count(*) > 0 FROM sqlite_master WHERE type = 'table' AND name = 'runs'",
            [],
            |r| r.get(0),
        )
        .map_err(e)?;
    if !has_runs {
        return Err(SweepError::Folder {
            path: path.clone(),
            message: "holds no sweep catalog (no table `runs`); the sweep's own command writes it from the run folders".into(),
        });
    }
    let mut st = conn
        .prepare("SELECT * FROM runs ORDER BY grid_index")
        .map_err(e)?;
    let header: Vec<String> = st.column_names().iter().map(|s| s.to_string()).collect();
    let n = header.len();
    let rows = st
        .query_map([], |r| {
            (0..n)
                .map(|i| {
                    Ok(match r.get::<_, Value>(i)? {
                        Value::Null => String::new(),
                        Value::Integer(v) => v.to_string(),
                        Value::Real(v) => crate::quote::Num(v).to_string(),
                        Value::Text(t) => t,
                        Value::Blob(_) => "<blob>".into(),
                    })
                })
                .collect::<Result<Vec<String>, _>>()
        })
        .map_err(e)?
        .collect::<Result<Vec<_>, _>>()
        .map_err(e)?;
    Ok((header, rows))
}

/// CSV text of a catalog (fields with commas or quotes quoted).
pub fn catalog_csv(header: &[String], rows: &[Vec<String>]) -> String {
    let field = |s: &String| {
        if s.contains([',', '"', '\n']) {
            format!("\"{}\"", s.replace('"', "\"\""))
        } else {
            s.clone()
        }
    };
    let mut out = header.iter().map(field).collect::<Vec<_>>().join(",");
    out.push('\n');
    for r in rows {
        out.push_str(&r.iter().map(field).collect::<Vec<_>>().join(","));
        out.push('\n');
    }
    out
}

/// The catalog row of a run from its folder: (column, value).
fn row_of(run: &PlannedRun, axes: &[String]) -> Vec<(String, Value)> {
    let real = |v: &serde_json::Value| v.as_f64().map_or(Value::Null, Value::Real);
    let text = |v: &serde_json::Value| v.as_str().map_or(Value::Null, |s| Value::Text(s.into()));
    let mut row = vec![
        ("grid_index".to_string(), Value::Integer(run.index as i64)),
        ("name".into(), Value::Text(run.point.name.clone())),
        ("model".into(), Value::Text(run.point.model.clone())),
    ];
    for (key, v) in &run.point.values {
        let c = column_name(key);
        if axes.contains(&c) {
            let value = match v {
                AxisValue::Integer(i) => Value::Integer(*i),
                AxisValue::Real(x) => Value::Real(*x),
                AxisValue::Text(t) => Value::Text(t.clone()),
                AxisValue::Bool(b) => Value::Integer(i64::from(*b)),
            };
            row.push((c, value));
        }
    }
    let rj = read_json(&run.dir.join("run.json")).unwrap_or_default();
    let (status, error) = match state(&run.dir) {
        Ok(RunState::Finished) => ("finished", None),
        Ok(RunState::Failed(e)) => ("failed", Some(e)),
        Ok(RunState::Interrupted) => ("interrupted", None),
        Ok(RunState::NotStarted) => ("not started", None),
        Err(e) => ("unreadable", Some(format!("run.json: {e}"))),
    };
    let particles = rj["n_particles"]
        .as_i64()
        .or_else(|| rj["scenario"]["setup"]["particles"].as_i64());
    row.push((
        "particles".into(),
        particles.map_or(Value::Null, Value::Integer),
    ));
    row.push(("status".into(), Value::Text(status.into())));
    row.push(("error".into(), error.map_or(Value::Null, Value::Text)));
    let o = read_json(&run.dir.join("outcome.json")).unwrap_or_default();
    for k in ["t_s", "speed_mps", "speed_vesc", "angle_deg", "b_km"] {
        row.push((format!("impact_{k}"), real(&o["impact"][k])));
    }
    for k in ["t_s", "speed_mps", "angle_deg"] {
        row.push((
            format!("impact_at_output_{k}"),
            real(&o["impact_at_output"][k]),
        ));
    }
    row.push((
        "n_fragments".into(),
        o["n_fragments"]
            .as_i64()
            .map_or(Value::Null, Value::Integer),
    ));
    let frags = o["fragments"].as_array().cloned().unwrap_or_default();
    let finished = status == "finished";
    let frag = |k: usize, f: &dyn Fn(&serde_json::Value) -> Option<f64>| {
        match frags.get(k).and_then(f) {
            Some(v) => Value::Real(v),
            // Fewer than k + 1 fragments of at least 20 particles: none there.
            None if finished && !frags.is_empty() => Value::Real(0.0),
            None => Value::Null,
        }
    };
    for k in 0..3 {
        row.push((
            format!("m{}_frac", k + 1),
            frag(k, &|f| f["mass_frac"].as_f64()),
        ));
    }
    for k in 0..3 {
        row.push((
            format!("m{}_kg", k + 1),
            frag(k, &|f| f["mass_kg"].as_f64()),
        ));
    }
    for k in 0..3 {
        row.push((
            format!("m{}_water_kg", k + 1),
            frag(k, &|f| {
                Some(f["water_from_projectile_kg"].as_f64()? + f["water_from_target_kg"].as_f64()?)
            }),
        ));
    }
    row.push((
        "water_retained_largest_frac".into(),
        real(&o["water_retained_largest_frac"]),
    ));
    row.push((
        "water_retained_three_largest_frac".into(),
        real(&o["water_retained_three_largest_frac"]),
    ));
    row.push(("classification".into(), text(&o["classification"])));
    row.push(("wall_time_s".into(), real(&rj["wall_time_s"])));
    row.push(("shatter_version".into(), text(&rj["shatter_version"])));
    row.push(("dir".into(), Value::Text(run.dir.display().to_string())));
    row
}

/// How a sweep runs.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// Runs at a time.
    pub jobs: usize,
    /// Worker threads in all (default: all cores), shared by the jobs.
    pub threads: Option<usize>,
    /// Overrides applied to every run after the grid point's own.
    pub overrides: Vec<String>,
    /// Rerun runs that failed before.
    pub retry_failed: bool,
    /// Write DIR/runs/NAME/run.rrd for each run.
    pub record: bool,
    pub progress: bool,
}

/// What a sweep did.
#[derive(Clone, Debug, Default)]
pub struct SweepReport {
    pub runs: usize,
    /// Finished before this invocation.
    pub skipped: usize,
    pub finished: usize,
    pub resumed: usize,
    /// (name, error) of the runs that failed.
    pub failed: Vec<(String, String)>,
}

/// Runs (or continues) the sweep of `grid_file` in `out`.
pub fn run_sweep(
    grid_file: &Path,
    out: &Path,
    opts: &SweepOptions,
) -> Result<SweepReport, SweepError> {
    use crate::run::{Recording, RunOptions};
    use std::sync::atomic::{AtomicUsize, Ordering};
    let grid = Grid::load(grid_file)?;
    let runs = plan(&grid, out);
    let scenes = check_scenarios(&grid, grid_file, &runs, &opts.overrides)?;
    let folder_err = |path: &Path, e: std::io::Error| SweepError::Folder {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    crate::output::folder_possible(out).map_err(|e| folder_err(out, e))?;
    // Every run folder is read before anything is written or started.
    let mut states = Vec::with_capacity(runs.len());
    let mut differing = Vec::new();
    for (r, (s, m)) in runs.iter().zip(&scenes) {
        let st = state(&r.dir).map_err(|why| SweepError::Folder {
            path: r.dir.join("run.json"),
            message: format!(
                "{why}: the sweep leaves this folder as it is; remove it to run this point again"
            ),
        })?;
        // Only what is reused must match: a finished run's results, an
        // interrupted run's state. A failed run is reported, or rerun.
        if matches!(st, RunState::Finished | RunState::Interrupted)
            && let Some(d) = recorded_difference(&r.dir, s, m)
        {
            differing.push((r, d));
        }
        states.push(st);
    }
    if let Some((r, d)) = differing.first() {
        let more = match differing.len() - 1 {
            0 => String::new(),
            1 => " (1 more run folder differs too)".into(),
            n => format!(" ({n} more run folders differ too)"),
        };
        return Err(SweepError::Folder {
            path: r.dir.clone(),
            message: format!(
                "holds a run of another scene than this sweep gives it: {d}{more}; give another --out, or remove the folder to run this point again"
            ),
        });
    }
    std::fs::create_dir_all(out.join("runs")).map_err(|e| folder_err(out, e))?;
    let mut catalog = Catalog::open(out, &grid.axes)?;
    let mut report = SweepReport {
        runs: runs.len(),
        ..SweepReport::default()
    };
    // The catalog catches up with folders completed before a kill.
    // (run, whether it continues from its checkpoint)
    let mut todo = Vec::new();
    for ((r, st), (s, _)) in runs.iter().zip(states).zip(&scenes) {
        match st {
            RunState::Finished => match outcome_unreadable(&r.dir, s) {
                // Without a checkpoint to resume, the run is made again
                // from its start (the same run: results do not depend on
                // when or how often it is made); resuming failed at every
                // invocation.
                Some(why) if r.dir.join("checkpoint.bin").is_file() => {
                    tracing::warn!(
                        "{}: outcome.json {why}: the finished run is resumed from its last checkpoint to write it again",
                        r.dir.display()
                    );
                    todo.push((r, true));
                }
                Some(why) => {
                    tracing::warn!(
                        "{}: outcome.json {why} and there is no checkpoint.bin to resume: the run is made again from its start",
                        r.dir.display()
                    );
                    todo.push((r, false));
                }
                None => {
                    catalog.record(r)?;
                    report.skipped += 1;
                }
            },
            RunState::Failed(e) if !opts.retry_failed => {
                catalog.record(r)?;
                report.failed.push((r.point.name.clone(), e));
                report.skipped += 1;
            }
            RunState::Failed(_) => {
                tracing::warn!(
                    "{}: failed before; run again from its start (--retry-failed)",
                    r.point.name
                );
                todo.push((r, false));
            }
            RunState::Interrupted => todo.push((r, true)),
            RunState::NotStarted => todo.push((r, false)),
        }
    }
    let cores = opts
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let jobs = opts.jobs.clamp(1, todo.len().max(1));
    let threads = (cores / jobs).max(1);
    let base = grid.base_path(grid_file);
    let bar = if opts.progress {
        indicatif::ProgressBar::new(runs.len() as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:30.cyan/blue} {pos}/{len} runs {msg} | ETA {eta}",
        )
        .expect("static template"),
    );
    bar.set_position(report.skipped as u64);
    bar.reset_eta();
    let slots: Vec<crate::stream::Latest> = (0..jobs)
        .map(|_| crate::stream::Latest::default())
        .collect();
    let current: Vec<std::sync::Mutex<Option<(String, f64)>>> =
        (0..jobs).map(|_| std::sync::Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let (tx, rx) = std::sync::mpsc::channel::<(usize, bool, Result<(), String>)>();
    std::thread::scope(|scope| -> Result<(), SweepError> {
        for w in 0..jobs {
            let (tx, todo, next, slots, current, base) =
                (tx.clone(), &todo, &next, &slots, &current, &base);
            scope.spawn(move || {
                loop {
                    let i = next.fetch_add(1, Ordering::SeqCst);
                    let Some(&(r, resumed)) = todo.get(i) else {
                        break;
                    };
                    let opts_run = RunOptions {
                        out_dir: r.dir.clone(),
                        threads: Some(threads),
                        progress: false,
                        record: if opts.record {
                            Recording::Default
                        } else {
                            Recording::Off
                        },
                        latest: Some((slots[w].clone(), false)),
                        ..RunOptions::default()
                    };
                    if let Ok(mut c) = current[w].lock() {
                        *c = Some((r.point.name.clone(), f64::NAN));
                    }
                    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                        execute(base, r, &opts.overrides, &opts_run, resumed)
                    }))
                    .unwrap_or_else(|_| Err("the run panicked".into()));
                    if let Ok(mut c) = current[w].lock() {
                        *c = None;
                    }
                    if tx.send((i, resumed, result)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(tx);
        let mut done = 0;
        while done < todo.len() {
            match rx.recv_timeout(std::time::Duration::from_millis(300)) {
                Ok((i, resumed, result)) => {
                    done += 1;
                    let (r, _) = todo[i];
                    catalog.record(r)?;
                    match result {
                        Ok(()) if resumed => report.resumed += 1,
                        Ok(()) => report.finished += 1,
                        Err(e) => {
                            bar.println(format!("{}: failed: {e}", r.point.name));
                            report.failed.push((r.point.name.clone(), e));
                        }
                    }
                    bar.inc(1);
                }
                Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
                Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => break,
            }
            // The running runs' simulated times, from their latest frames.
            let msg: Vec<String> = current
                .iter()
                .zip(&slots)
                .filter_map(|(c, s)| {
                    let name = c.lock().ok()?.as_ref()?.0.clone();
                    let t = s.get().map_or(0.0, |(_, f)| f.summary.t_s);
                    Some(format!("{name} t = {:.0} min", t / 60.0))
                })
                .collect();
            bar.set_message(msg.join(", "));
        }
        Ok(())
    })?;
    bar.finish_and_clear();
    Ok(report)
}

/// Why a finished run in `dir` lacks the outcome.json its scene writes
/// (a collision's), if it does.
fn outcome_unreadable(dir: &Path, s: &Scenario) -> Option<String> {
    if !matches!(s.setup, crate::scenario::setup::Setup::Collision(_)) {
        return None;
    }
    match std::fs::read(dir.join("outcome.json")) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Some("is missing".into()),
        Err(e) => Some(format!("does not read ({e})")),
        Ok(b) => serde_json::from_slice::<serde_json::Value>(&b)
            .err()
            .map(|e| format!("does not read ({e})")),
    }
}

/// Makes one run: continues it from its checkpoint, or starts it afresh
/// (the run itself clears what a failed attempt left, and nothing else).
fn execute(
    base: &Path,
    r: &PlannedRun,
    extra: &[String],
    opts: &crate::run::RunOptions,
    resume: bool,
) -> Result<(), String> {
    if resume {
        return crate::run::resume(opts)
            .map(|_| ())
            .map_err(|e| crate::error_chain(&e));
    }
    let overrides: Vec<String> = r.point.overrides.iter().chain(extra).cloned().collect();
    let (s, materials) =
        crate::scenario::load_scenario(base, &overrides).map_err(|e| crate::error_chain(&e))?;
    let mut o = opts.clone();
    o.scenario_origin = format!("{} ({})", base.display(), r.point.name);
    crate::run::run(&s, &materials, &o)
        .map(|_| ())
        .map_err(|e| crate::error_chain(&e))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn column_names_are_sql_identifiers() {
        assert_eq!(column_name("impact.v0_mps"), "impact_v0_mps");
        assert_eq!(column_name("setup.Particles"), "setup_particles");
    }

    #[test]
    fn csv_quotes_what_needs_it() {
        let h = vec!["a".to_string(), "b".to_string()];
        let rows = vec![vec!["1,2".to_string(), "say \"x\"".to_string()]];
        assert_eq!(catalog_csv(&h, &rows), "a,b\n\"1,2\",\"say \"\"x\"\"\"\n");
    }
}

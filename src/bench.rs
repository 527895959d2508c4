//! `shatter bench`: what a run costs and what its accuracy knobs buy.
//!
//! - [`throughput`]: whole solver steps on the paper's scene (the two
//!   Ceres-mass bodies of eq. 12, head-on at v0 = 1 km/s) at a particle count,
//!   model and thread count: ms per step, particle-steps per second, steps
//!   per simulated minute and from those the cost of 2000 simulated minutes
//!   at the approach's step.
//! - [`accuracy`]: each accuracy knob swept on a problem with a known answer
//!   (Sod's exact Riemann solution, the Sedov-Taylor shock radius and the
//!   fit of its whole shell, with and without artificial conduction, the tree
//!   against direct summation, the paper's Table 4 impact speed and the
//!   energy budget of the approach, the last two also in the solid model),
//!   error and wall time per setting, for
//!   docs/speed-vs-error.md.
//!
//! Timings are wall-clock on the current machine; compare them only when
//! they were measured on one machine in one session.

use crate::figures::{SERIES_COLOURS, draw_legend};
use crate::gravity::{Softening, Tree, direct_accelerations};
use crate::material::Material;
use crate::model::Model;
use crate::outcome::escape_speed_mps;
use crate::plot::PlotError;
use crate::quote::Num;
use crate::scenario::{Scenario, ScenarioError, parse_scenario};
use crate::sim::Simulation;
use plotters::prelude::*;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Debug, thiserror::Error)]
pub enum BenchError {
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    #[error(transparent)]
    Run(#[from] crate::run::RunError),
    #[error(transparent)]
    Sim(#[from] crate::sim::SimError),
    #[error(transparent)]
    Validation(#[from] crate::validation::ValidationError),
    #[error("cannot start {threads} worker threads")]
    Pool {
        threads: usize,
        source: rayon::ThreadPoolBuildError,
    },
    #[error("model `{0}`: the benchmark knows `hydro` and `solid`")]
    Model(String),
    #[error("{0}")]
    NoImpact(String),
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error("reference run {dir}: {message}")]
    Reference { dir: PathBuf, message: String },
    #[error("tree state {path}: {message}")]
    State { path: PathBuf, message: String },
}

/// The paper's impact speed for the head-on v0 = 1000 m/s scene (Table 4,
/// hydro) [m/s].
pub const TABLE4_SPEED_MPS: f64 = 1096.0;

fn embedded(name: &str) -> &'static str {
    crate::EMBEDDED_SCENARIOS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
        .expect("embedded scene")
}

/// The paper's bodies head-on at v0 = 1 km/s with `particles` in all and
/// the caller's overrides last.
pub fn paper_scene(
    particles: usize,
    extra: &[String],
) -> Result<(Scenario, Vec<Material>), BenchError> {
    let mut o = vec![
        format!("setup.particles={particles}"),
        "impact.v0_mps=1000".to_string(),
        "impact.b0_km=0".to_string(),
    ];
    o.extend(extra.iter().cloned());
    Ok(parse_scenario(
        embedded("maindl2015"),
        "maindl2015",
        &o,
        None,
    )?)
}

fn pool(threads: usize) -> Result<rayon::ThreadPool, BenchError> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|source| BenchError::Pool { threads, source })
}

/// One throughput measurement.
#[derive(Clone, Debug, Serialize)]
pub struct ThroughputRow {
    pub model: String,
    pub particles: usize,
    pub threads: usize,
    /// Steps timed: at least the asked number, to a gravity interval's end.
    pub steps: u64,
    pub wall_s: f64,
    pub ms_per_step: f64,
    pub particle_steps_per_s: f64,
    /// Mean step of the measured window \[s\] and the steps one simulated
    /// minute takes at it.
    pub mean_dt_s: f64,
    pub steps_per_sim_min: f64,
    /// 2000 simulated minutes at this cost per step and this step \[min\]:
    /// the approach phase's rate (the contact phase takes shorter steps).
    pub est_2000_min_wall_min: f64,
}

/// Times at least `steps` steps after `warmup` untimed ones: (wall [s],
/// simulated time [s], steps timed). With sub-stepped gravity the window
/// starts and ends at a gravity interval's end, so that it holds whole
/// intervals and its share of tree evaluations is the run's, not zero or
/// one by the chance of where `steps` falls.
fn time_steps<M: Model<3>>(
    mut sim: Simulation<'_, 3, M>,
    warmup: u64,
    steps: u64,
) -> Result<(f64, f64, u64), BenchError> {
    for _ in 0..warmup {
        sim.step(f64::INFINITY)?;
    }
    while !sim.gravity_synchronised() {
        sim.step(f64::INFINITY)?;
    }
    let t0 = sim.t_s;
    let start = Instant::now();
    let mut timed = 0;
    while timed < steps || !sim.gravity_synchronised() {
        sim.step(f64::INFINITY)?;
        timed += 1;
    }
    Ok((start.elapsed().as_secs_f64(), sim.t_s - t0, timed))
}

impl std::fmt::Display for ThroughputRow {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:>5} {:>7} particles {} thread(s): {:8.2} ms/step {:10.3e} particle-steps/s, dt {:.3} s, 2000 min ~ {:.0} min",
            self.model,
            self.particles,
            self.threads,
            self.ms_per_step,
            self.particle_steps_per_s,
            self.mean_dt_s,
            self.est_2000_min_wall_min
        )
    }
}

/// Times `steps` solver steps (after `warmup` untimed ones) of the paper's
/// scene in `model` on a pool of `threads`.
pub fn throughput(
    model: &str,
    particles: usize,
    threads: usize,
    warmup: u64,
    steps: u64,
    extra: &[String],
) -> Result<ThroughputRow, BenchError> {
    let (s, m) = paper_scene(particles, extra)?;
    let steps = steps.max(1); // the command line refuses 0
    let (n, (wall_s, sim_s, steps)) = pool(threads)?.install(|| match model {
        "hydro" => {
            let sim = crate::run::simulation::<3>(&s, &m)?;
            Ok((sim.state.len(), time_steps(sim, warmup, steps)?))
        }
        "solid" => {
            let sim = crate::run::solid_simulation::<3>(&s, &m)?;
            Ok((sim.state.len(), time_steps(sim, warmup, steps)?))
        }
        other => Err(BenchError::Model(other.to_string())),
    })?;
    let ms_per_step = 1e3 * wall_s / steps as f64;
    let mean_dt_s = sim_s / steps as f64;
    let steps_per_sim_min = 60.0 / mean_dt_s;
    Ok(ThroughputRow {
        model: model.to_string(),
        particles: n,
        threads,
        steps,
        wall_s,
        ms_per_step,
        particle_steps_per_s: n as f64 * steps as f64 / wall_s,
        mean_dt_s,
        steps_per_sim_min,
        est_2000_min_wall_min: 2000.0 * steps_per_sim_min * ms_per_step / 6.0e4,
    })
}

/// Exponent `k` of `cost ~ N^k` between consecutive particle counts of one
/// model and thread count: (model, threads, N1, N2, k). N log N shows as a
/// `k` a little above 1 that grows slowly with N.
pub fn scaling(rows: &[ThroughputRow]) -> Vec<(String, usize, usize, usize, f64)> {
    let mut out = Vec::new();
    for a in rows {
        let next = rows
            .iter()
            .filter(|b| b.model == a.model && b.threads == a.threads && b.particles > a.particles)
            .min_by_key(|b| b.particles);
        if let Some(b) = next {
            let k = (b.ms_per_step / a.ms_per_step).ln()
                / (b.particles as f64 / a.particles as f64).ln();
            out.push((a.model.clone(), a.threads, a.particles, b.particles, k));
        }
    }
    out
}

pub fn throughput_csv(rows: &[ThroughputRow]) -> String {
    let mut s = String::from(
        "model,particles,threads,steps,wall_s,ms_per_step,particle_steps_per_s,mean_dt_s,steps_per_sim_min,est_2000_min_wall_min\n",
    );
    for r in rows {
        s += &format!(
            "{},{},{},{},{:.4},{:.3},{:.0},{:.4},{:.2},{:.1}\n",
            r.model,
            r.particles,
            r.threads,
            r.steps,
            r.wall_s,
            r.ms_per_step,
            r.particle_steps_per_s,
            r.mean_dt_s,
            r.steps_per_sim_min,
            r.est_2000_min_wall_min
        );
    }
    s
}

pub fn throughput_markdown(rows: &[ThroughputRow]) -> String {
    let mut s = String::from(
        "| model | particles | threads | ms/step | particle-steps/s | dt [s] | steps/sim-min | 2000 min at this rate [min] |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        s += &format!(
            "| {} | {} | {} | {:.2} | {:.3e} | {:.3} | {:.1} | {:.0} |\n",
            r.model,
            r.particles,
            r.threads,
            r.ms_per_step,
            r.particle_steps_per_s,
            r.mean_dt_s,
            r.steps_per_sim_min,
            r.est_2000_min_wall_min
        );
    }
    let sc = scaling(rows);
    if !sc.is_empty() {
        s += "\n| model | threads | N1 | N2 | cost ~ N^k: k |\n|---|---|---|---|---|\n";
        for (m, t, a, b, k) in sc {
            s += &format!("| {m} | {t} | {a} | {b} | {k:.2} |\n");
        }
    }
    let mut speedups = String::new();
    for a in rows.iter().filter(|r| r.threads == 1) {
        for b in rows
            .iter()
            .filter(|b| b.model == a.model && b.particles == a.particles && b.threads > 1)
        {
            speedups += &format!(
                "| {} | {} | {} | {:.2} |\n",
                a.model,
                a.particles,
                b.threads,
                a.ms_per_step / b.ms_per_step
            );
        }
    }
    if !speedups.is_empty() {
        s += "\n| model | particles | threads | speed-up over 1 thread |\n|---|---|---|---|\n";
        s += &speedups;
    }
    s
}

/// One setting of one knob on one problem.
#[derive(Clone, Debug, Serialize)]
pub struct AccuracyRow {
    pub problem: String,
    pub knob: String,
    pub value: String,
    pub error_name: String,
    pub error: f64,
    pub wall_s: f64,
}

/// What [`accuracy`] sweeps; [`AccuracyPlan::quick`] is a seconds-long
/// version for tests.
#[derive(Clone, Debug)]
pub struct AccuracyPlan {
    pub sod_particles: Vec<usize>,
    /// Toro's test 3 with the standard and the corrected pressure gradient.
    pub toro3_particles: Vec<usize>,
    pub sedov_per_side: Vec<usize>,
    pub tree_particles: usize,
    pub thetas: Vec<f64>,
    pub impact_particles: Vec<usize>,
    /// The same approach in the solid model (Table 4's solid column has
    /// the same 1096 m/s at v0 = 1 km/s).
    pub impact_solid_particles: Vec<usize>,
    /// Particle count of the substeps and CFL sweeps.
    pub impact_base_particles: usize,
    pub substeps: Vec<u32>,
    pub cfls: Vec<f64>,
}

impl AccuracyPlan {
    pub fn full() -> Self {
        Self {
            sod_particles: vec![100, 200, 400, 800, 1600],
            toro3_particles: vec![250, 500, 1000, 2000],
            sedov_per_side: vec![12, 16, 20, 24],
            tree_particles: 20000,
            thetas: vec![0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 1.0],
            impact_particles: vec![1000, 2000, 5000, 10000],
            impact_solid_particles: vec![1000, 2000, 5000, 10000],
            impact_base_particles: 5000,
            substeps: vec![1, 2, 4, 8, 16, 32],
            cfls: vec![0.15, 0.3, 0.45],
        }
    }

    pub fn quick() -> Self {
        Self {
            sod_particles: vec![100, 400],
            toro3_particles: vec![250],
            sedov_per_side: vec![8],
            tree_particles: 1500,
            thetas: vec![0.3, 0.7],
            impact_particles: vec![400],
            impact_solid_particles: vec![400],
            impact_base_particles: 400,
            substeps: vec![1, 32],
            cfls: vec![0.3],
        }
    }
}

fn row(
    problem: &str,
    knob: &str,
    value: String,
    error_name: &str,
    error: f64,
    wall_s: f64,
) -> AccuracyRow {
    AccuracyRow {
        problem: problem.into(),
        knob: knob.into(),
        value,
        error_name: error_name.into(),
        error,
        wall_s,
    }
}

fn validation_point(
    scene: &str,
    overrides: &[String],
    key: &str,
) -> Result<(f64, f64), BenchError> {
    let (values, wall_s) = validation_values(scene, overrides, &[key])?;
    Ok((values[0], wall_s))
}

/// [`validation_point`] for several keys of one run's report.
fn validation_values(
    scene: &str,
    overrides: &[String],
    keys: &[&str],
) -> Result<(Vec<f64>, f64), BenchError> {
    let (s, m) = parse_scenario(embedded(scene), scene, overrides, None)?;
    let v = crate::validation::validate_scene(&s, &m)?;
    let num = |k: &str| v[k].as_f64().unwrap_or(f64::NAN);
    Ok((keys.iter().map(|k| num(k)).collect(), num("wall_time_s")))
}

/// The head-on approach to contact at an output time (the paper's
/// protocol, [`crate::outcome::ImpactWatch`]) in the hydro or the `solid`
/// model: |v_0,i / 1096 m/s - 1|, the energy drift to contact as a
/// fraction of |E_grav|, and the wall time (the set-up's included).
fn impact_point(
    particles: usize,
    extra: &[String],
    solid: bool,
) -> Result<(f64, f64, f64), BenchError> {
    let (s, m) = paper_scene(particles, extra)?;
    let start = Instant::now();
    if solid {
        let sim = crate::run::solid_simulation::<3>(&s, &m)?;
        approach_point(sim, &s, particles, start)
    } else {
        let sim = crate::run::simulation::<3>(&s, &m)?;
        approach_point(sim, &s, particles, start)
    }
}

fn approach_point<M: Model<3>>(
    mut sim: Simulation<'_, 3, M>,
    s: &Scenario,
    particles: usize,
    start: Instant,
) -> Result<(f64, f64, f64), BenchError> {
    let mass: f64 = sim.state.mass.iter().sum();
    // R_P + R_T = 946 km (eq. 12); v_esc only scales the ratio, unused here.
    let v_esc = escape_speed_mps(mass, 946.0e3);
    let e0 = sim.budget();
    let t_max_s = 3.0e4;
    let crate::run::Approach::Contact(w) =
        crate::run::until_contact(&mut sim, v_esc, s.time.output_interval_s, t_max_s)?
    else {
        return Err(BenchError::NoImpact(format!(
            "no contact by t = {t_max_s:.0} s at {particles} particles"
        )));
    };
    let i = w.at_output.expect("until_contact returns at contact");
    // The energy is consistent only between gravity intervals (the
    // potential is evaluated at their ends): finish the open one.
    while !sim.gravity_synchronised() {
        sim.step(f64::INFINITY)?;
    }
    let e1 = sim.budget();
    let drift = (e1.e_tot_j() - e0.e_tot_j()).abs() / e0.e_grav_j.abs();
    Ok((
        (i.speed_mps / TABLE4_SPEED_MPS - 1.0).abs(),
        drift,
        start.elapsed().as_secs_f64(),
    ))
}

/// Relative tree force errors against direct summation on the paper's
/// scene at its start: (theta, RMS, wall time of one tree build and walk)
/// per theta, on the current pool.
fn tree_points(particles: usize, thetas: &[f64]) -> Result<Vec<(f64, f64, f64)>, BenchError> {
    let rows = tree_rows(&paper_start(particles)?, thetas, &mut |_| {});
    Ok(rows
        .into_iter()
        .map(|r| (r.theta, r.rms_error, r.wall_s))
        .collect())
}

/// One measurement of the tree against direct summation
/// (`shatter bench tree`).
#[derive(Clone, Debug, Serialize)]
pub struct TreeRow {
    /// Where the particles came from.
    pub state: String,
    pub particles: usize,
    pub theta: f64,
    pub rms_error: f64,
    pub max_error: f64,
    pub walk: crate::gravity::WalkStats,
    /// One tree build and walk, the median of 5 \[s\].
    pub wall_s: f64,
}

/// Particles to measure the tree on, with the softening and the
/// gravitational constant of their scene.
struct TreeState {
    label: String,
    pos: Vec<[f64; 3]>,
    mass: Vec<f64>,
    soft: Softening,
    g: f64,
}

/// The paper's scene at its start (head-on, v0 = 1 km/s).
fn paper_start(particles: usize) -> Result<TreeState, BenchError> {
    let (s, m) = paper_scene(particles, &[])?;
    let sim = crate::run::simulation::<3>(&s, &m)?;
    let gravity = s.gravity.clone().ok_or_else(|| BenchError::State {
        path: "maindl2015".into(),
        message: "the embedded scene has no self-gravity".into(),
    })?;
    Ok(TreeState {
        label: format!("maindl2015 start ({} particles)", sim.state.mass.len()),
        pos: sim.state.pos.iter().map(|p| [p[0], p[1], p[2]]).collect(),
        mass: sim.state.mass.clone(),
        soft: Softening::new(sim.kernel, gravity.softening_length_m.unwrap_or(sim.h_m)),
        g: gravity.constant_si,
    })
}

/// A snapshot of a run: `path` is the snapshot CSV, or a run folder (its
/// last snapshot); the softening comes from the run's `run.json`.
fn snapshot_state(path: &Path) -> Result<TreeState, BenchError> {
    let bad = |message: String| BenchError::State {
        path: path.to_path_buf(),
        message,
    };
    let (run_dir, file) = if path.is_dir() {
        let files = crate::figures::snapshot_files(path)?;
        let Some((_, last)) = files.last() else {
            return Err(bad("no snapshots/*.csv in this run folder".into()));
        };
        (path.to_path_buf(), last.clone())
    } else {
        // DIR/snapshots/NNNNNN.csv
        let dir = path
            .parent()
            .and_then(Path::parent)
            .ok_or_else(|| bad("expected DIR/snapshots/NNNNNN.csv".into()))?;
        (dir.to_path_buf(), path.to_path_buf())
    };
    let run_path = run_dir.join("run.json");
    let run: serde_json::Value = std::fs::read(&run_path)
        .map_err(|e| bad(format!("{}: {e}", run_path.display())))
        .and_then(|b| {
            serde_json::from_slice(&b).map_err(|e| bad(format!("{}: {e}", run_path.display())))
        })?;
    let toml = run["scenario_toml"]
        .as_str()
        .ok_or_else(|| bad(format!("{}: no scenario_toml", run_path.display())))?;
    let (s, m) = parse_scenario(toml, &run_path.display().to_string(), &[], None)?;
    let Some(gravity) = s.gravity.clone() else {
        return Err(bad("the run's scene has no self-gravity ([gravity])".into()));
    };
    let h_m = run["smoothing_length_m"]
        .as_f64()
        .unwrap_or_else(|| crate::run::smoothing_length_m(&s, &m));
    let csv = crate::plot::SnapshotCsv::read(&file)?;
    let cols = [
        csv.column("x")?,
        csv.column("y")?,
        csv.column("z")?,
        csv.column("mass")?,
    ];
    let (mut pos, mut mass) = (Vec::new(), Vec::new());
    for k in 0..csv.len() {
        let mut v = [0.0; 4];
        for (slot, &c) in v.iter_mut().zip(&cols) {
            *slot = csv.number(k, c)?;
        }
        if v[3] <= 0.0 {
            return Err(bad(format!(
                "{}: line {}: `mass` must be positive, got {}",
                file.display(),
                k + 2,
                crate::quote::Num(v[3])
            )));
        }
        pos.push([v[0], v[1], v[2]]);
        mass.push(v[3]);
    }
    if pos.len() < 2 {
        return Err(bad(format!("{}: fewer than two particles", file.display())));
    }
    Ok(TreeState {
        label: format!("{} (t = {} s)", file.display(), t_of(&file, &run_dir)),
        pos,
        mass,
        soft: Softening::new(s.sph.kernel, gravity.softening_length_m.unwrap_or(h_m)),
        g: gravity.constant_si,
    })
}

/// The simulated time of a snapshot, from its run's summary.csv (its row
/// of the same index), or "?" where that cannot be read.
fn t_of(file: &Path, run_dir: &Path) -> String {
    let index: Option<usize> = file
        .file_stem()
        .and_then(|s| s.to_str())
        .and_then(|s| s.parse().ok());
    let t = index.and_then(|k| {
        let data = crate::figures::RunData::load(run_dir).ok()?;
        data.column("t_s")?.get(k).copied()
    });
    t.map_or("?".into(), |t| format!("{t}"))
}

/// The tree against direct summation (same softening) on each state, at
/// each `theta`: RMS and largest relative force error, the walk's work
/// ([`crate::gravity::WalkStats`]) and the wall time of one build and walk
/// on `threads`. `states`: snapshot files or run folders; none measures
/// the paper's scene at its start with each count of `particles`.
pub fn tree(
    states: &[PathBuf],
    particles: &[usize],
    thetas: &[f64],
    threads: usize,
    progress: &mut (dyn FnMut(&TreeRow) + Send),
) -> Result<Vec<TreeRow>, BenchError> {
    pool(threads)?.install(|| {
        let loaded: Vec<TreeState> = if states.is_empty() {
            particles
                .iter()
                .map(|&n| paper_start(n))
                .collect::<Result<_, _>>()?
        } else {
            states
                .iter()
                .map(|p| snapshot_state(p))
                .collect::<Result<_, _>>()?
        };
        Ok(loaded
            .iter()
            .flat_map(|st| tree_rows(st, thetas, progress))
            .collect())
    })
}

/// The rows of [`tree`] for one state, on the current pool.
fn tree_rows(st: &TreeState, thetas: &[f64], progress: &mut dyn FnMut(&TreeRow)) -> Vec<TreeRow> {
    let norm = |a: &[f64; 3]| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    let exact = direct_accelerations(&st.pos, &st.mass, &st.soft, st.g);
    let mut rows = Vec::new();
    for &theta in thetas {
        let mut walls = Vec::new();
        let mut approx = Vec::new();
        for _ in 0..5 {
            let start = Instant::now();
            approx = Tree::build(&st.pos, &st.mass)
                .accelerations_only(&st.pos, &st.mass, &st.soft, theta, st.g);
            walls.push(start.elapsed().as_secs_f64());
        }
        walls.sort_by(f64::total_cmp);
        let errs: Vec<f64> = approx
            .iter()
            .zip(&exact)
            .map(|(a, e)| {
                let d = [a.0[0] - e.0[0], a.0[1] - e.0[1], a.0[2] - e.0[2]];
                norm(&d) / norm(&e.0)
            })
            .collect();
        let r = TreeRow {
            state: st.label.clone(),
            particles: st.pos.len(),
            theta,
            rms_error: (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt(),
            max_error: errs.iter().copied().fold(0.0, f64::max),
            walk: Tree::build(&st.pos, &st.mass).walk_stats(&st.pos, &st.soft, theta),
            wall_s: walls[2],
        };
        progress(&r);
        rows.push(r);
    }
    rows
}

pub fn tree_csv(rows: &[TreeRow]) -> String {
    let mut s = String::from(
        "state,particles,theta,rms_error,max_error,groups,members_per_group,multipole_terms_per_particle,pair_terms_per_particle,wall_s\n",
    );
    for r in rows {
        s += &format!(
            "\"{}\",{},{},{:.4e},{:.4e},{},{:.2},{:.1},{:.1},{:.5}\n",
            r.state.replace('"', "'"),
            r.particles,
            r.theta,
            r.rms_error,
            r.max_error,
            r.walk.groups,
            r.walk.members_per_group,
            r.walk.multipole_terms_per_particle,
            r.walk.pair_terms_per_particle,
            r.wall_s
        );
    }
    s
}

pub fn tree_markdown(rows: &[TreeRow]) -> String {
    let mut s = String::from(
        "| state | particles | theta | RMS rel. force error | max rel. force error | members per group | multipole terms per particle | pair terms per particle | build + walk [ms] |\n|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        s += &format!(
            "| {} | {} | {} | {:.2e} | {:.2e} | {:.1} | {:.0} | {:.0} | {:.1} |\n",
            r.state,
            r.particles,
            r.theta,
            r.rms_error,
            r.max_error,
            r.walk.members_per_group,
            r.walk.multipole_terms_per_particle,
            r.walk.pair_terms_per_particle,
            r.wall_s * 1e3
        );
    }
    s
}

/// Runs the sweeps of `plan` on a pool of `threads`, reporting each point
/// to `progress` as it is measured.
pub fn accuracy(
    plan: &AccuracyPlan,
    threads: usize,
    progress: &mut (dyn FnMut(&AccuracyRow) + Send),
) -> Result<Vec<AccuracyRow>, BenchError> {
    let pool = pool(threads)?;
    pool.install(|| {
        let mut rows = Vec::new();
        let mut push = |r: AccuracyRow, rows: &mut Vec<AccuracyRow>| {
            progress(&r);
            rows.push(r);
        };
        for &n in &plan.sod_particles {
            let (e, w) = validation_point("sod", &[format!("setup.particles={n}")], "l1_density")?;
            push(
                row("sod", "particles", n.to_string(), "L1(rho)", e, w),
                &mut rows,
            );
        }
        let n_sod = plan
            .sod_particles
            .get(plan.sod_particles.len() / 2)
            .copied()
            .unwrap_or(400);
        let integrators = [
            ("leapfrog", vec!["time.integrator=\"leapfrog\"".to_string()]),
            (
                "rk2 rtol 1e-2",
                vec![
                    "time.integrator=\"rk2\"".into(),
                    "time_step.rk_rtol=1e-2".into(),
                ],
            ),
            (
                "rk2 rtol 1e-3",
                vec![
                    "time.integrator=\"rk2\"".into(),
                    "time_step.rk_rtol=1e-3".into(),
                ],
            ),
            (
                "rk2 rtol 1e-4",
                vec![
                    "time.integrator=\"rk2\"".into(),
                    "time_step.rk_rtol=1e-4".into(),
                ],
            ),
        ];
        for (name, mut o) in integrators {
            o.push(format!("setup.particles={n_sod}"));
            let (e, w) = validation_point("sod", &o, "l1_density")?;
            push(
                row("sod", "integrator", name.into(), "L1(rho)", e, w),
                &mut rows,
            );
        }
        for kernel in ["cubic_spline", "wendland_c2"] {
            let o = [
                format!("setup.particles={n_sod}"),
                format!("sph.kernel=\"{kernel}\""),
            ];
            let (e, w) = validation_point("sod", &o, "l1_density")?;
            push(
                row("sod", "kernel", kernel.into(), "L1(rho)", e, w),
                &mut rows,
            );
        }
        // Toro's test 3 with each pressure gradient: L1 (`toro3`) and the
        // rarefaction fan's worst level (`toro3_fan`) from the same runs; the
        // standard gradient's fan stays off at every resolution
        // (docs/validation.md, "Toro's test 3").
        for gradient in ["corrected", "standard"] {
            for &n in &plan.toro3_particles {
                let o = [
                    format!("setup.particles={n}"),
                    format!("sph.pressure_gradient=\"{gradient}\""),
                ];
                let (e, w) =
                    validation_values("toro3", &o, &["l1_density", "rarefaction_fan_error_m"])?;
                let knob = format!("{gradient} gradient: particles");
                push(
                    row("toro3", &knob, n.to_string(), "L1(rho)", e[0], w),
                    &mut rows,
                );
                let fan = "|rarefaction fan error| [m]";
                push(
                    row("toro3_fan", &knob, n.to_string(), fan, e[1].abs(), w),
                    &mut rows,
                );
            }
        }
        // The half-rise radius (`sedov`) and the fit of the smoothed
        // similarity profile to the whole shell (`sedov_fit`, which shows the
        // paper's scheme's lag; docs/validation.md) from the same runs, then
        // the fit with the artificial conductivity's two signal speeds and
        // with the corrected pressure gradient at the finest lattice.
        const FIT: &str = "|shell fit rel. error|";
        let mut paper_fit = None;
        for &n in &plan.sedov_per_side {
            let (e, w) = validation_values(
                "sedov",
                &[format!("setup.particles_per_side={n}")],
                &["relative_error", "fit_relative_error"],
            )?;
            let count = format!("{}", n * n * n);
            let half_rise = "|shock radius rel. error|";
            push(
                row(
                    "sedov",
                    "particles",
                    count.clone(),
                    half_rise,
                    e[0].abs(),
                    w,
                ),
                &mut rows,
            );
            push(
                row("sedov_fit", "particles", count, FIT, e[1].abs(), w),
                &mut rows,
            );
            paper_fit = Some((n, e[1], w));
        }
        if let Some((n, e, w)) = paper_fit {
            push(
                row("sedov_fit", "conduction", "none".into(), FIT, e.abs(), w),
                &mut rows,
            );
            for signal in ["pressure", "velocity"] {
                let o = [
                    format!("setup.particles_per_side={n}"),
                    "sph.conductivity_alpha=1".into(),
                    format!("sph.conductivity_signal=\"{signal}\""),
                ];
                let (e, w) = validation_point("sedov", &o, "fit_relative_error")?;
                push(
                    row("sedov_fit", "conduction", signal.into(), FIT, e.abs(), w),
                    &mut rows,
                );
            }
            // The corrected pressure gradient, without conduction.
            let o = [
                format!("setup.particles_per_side={n}"),
                "sph.pressure_gradient=\"corrected\"".into(),
            ];
            let (e, w) = validation_point("sedov", &o, "fit_relative_error")?;
            push(
                row(
                    "sedov_fit",
                    "pressure gradient",
                    "corrected".into(),
                    FIT,
                    e.abs(),
                    w,
                ),
                &mut rows,
            );
        }
        for (theta, rms, w) in tree_points(plan.tree_particles, &plan.thetas)? {
            push(
                row(
                    "tree",
                    "theta",
                    format!("{theta}"),
                    "RMS rel. force error",
                    rms,
                    w,
                ),
                &mut rows,
            );
        }
        // The hydro model unless the knob is the solid model's.
        const SOLID_PARTICLES: &str = "solid: particles";
        let mut impact = |knob: &str,
                          value: String,
                          n: usize,
                          o: Vec<String>,
                          rows: &mut Vec<AccuracyRow>|
         -> Result<(), BenchError> {
            let (e, drift, w) = impact_point(n, &o, knob == SOLID_PARTICLES)?;
            push(
                row("table4", knob, value.clone(), "|v_i/1096 - 1|", e, w),
                rows,
            );
            push(
                row("energy", knob, value, "|dE|/|E_grav| to contact", drift, w),
                rows,
            );
            Ok(())
        };
        for &n in &plan.impact_particles {
            impact("particles", n.to_string(), n, vec![], &mut rows)?;
        }
        for &n in &plan.impact_solid_particles {
            impact(SOLID_PARTICLES, n.to_string(), n, vec![], &mut rows)?;
        }
        let n = plan.impact_base_particles;
        for &k in &plan.substeps {
            impact(
                "gravity.substeps",
                k.to_string(),
                n,
                vec![format!("gravity.substeps={k}")],
                &mut rows,
            )?;
        }
        for &c in &plan.cfls {
            impact(
                "time_step.cfl",
                c.to_string(),
                n,
                vec![format!("time_step.cfl={c}")],
                &mut rows,
            )?;
        }
        Ok(rows)
    })
}

/// Largest-fragment mass against a high-resolution run: the reference run's
/// own scene (its `run.json`), with `extra` overrides, rerun to its end at
/// each particle count in `work/fragments_N`; the error is
/// `|m1 / m1_ref - 1|`, `m1` the largest fragment's share of the total mass
/// in `outcome.json` (the paper's Figs. 5-6 quantity). The cost is the whole
/// run's wall time.
pub fn fragments(
    reference: &Path,
    particles: &[usize],
    threads: usize,
    work: &Path,
    extra: &[String],
    progress: &mut dyn FnMut(&AccuracyRow),
) -> Result<Vec<AccuracyRow>, BenchError> {
    let bad = |message: String| BenchError::Reference {
        dir: reference.to_path_buf(),
        message,
    };
    let read_json = |path: &Path| -> Result<serde_json::Value, BenchError> {
        let text = std::fs::read(path).map_err(|e| bad(format!("{}: {e}", path.display())))?;
        serde_json::from_slice(&text).map_err(|e| bad(format!("{}: {e}", path.display())))
    };
    let m1_of = |outcome: &serde_json::Value, path: &Path| -> Result<f64, BenchError> {
        outcome["fragments"][0]["mass_frac"]
            .as_f64()
            .ok_or_else(|| bad(format!("{}: no fragments[0].mass_frac", path.display())))
    };
    let run_path = reference.join("run.json");
    let run = read_json(&run_path)?;
    // The reference is the end of a run: a killed or failed one has no
    // final fragments to compare with.
    if run["status"] != "finished" {
        return Err(bad(format!(
            "{}: the run's status is {}: the reference must be a finished run (`shatter resume {}` finishes a killed one)",
            run_path.display(),
            run["status"],
            reference.display()
        )));
    }
    let text = run["scenario_toml"]
        .as_str()
        .ok_or_else(|| bad(format!("{}: no scenario_toml", run_path.display())))?
        .to_string();
    let n_ref = run["n_particles"]
        .as_u64()
        .ok_or_else(|| bad(format!("{}: no n_particles", run_path.display())))?;
    let outcome_path = reference.join("outcome.json");
    let m1_ref = m1_of(&read_json(&outcome_path)?, &outcome_path)?;
    // The error is relative to it.
    if !(m1_ref > 0.0 && m1_ref <= 1.0) {
        return Err(bad(format!(
            "{}: fragments[0].mass_frac is {}: a share of the total mass above 0 and at most 1 is needed",
            outcome_path.display(),
            Num(m1_ref)
        )));
    }
    let mut rows = Vec::new();
    for &n in particles {
        let mut o = vec![format!("setup.particles={n}")];
        o.extend(extra.iter().cloned());
        let (s, m) = parse_scenario(&text, &run_path.display().to_string(), &o, None)?;
        let dir = work.join(format!("fragments_{n}"));
        let opts = crate::run::RunOptions {
            out_dir: dir.clone(),
            threads: Some(threads),
            snapshots: false,
            progress: false,
            scenario_origin: format!("{} (shatter bench fragments)", run_path.display()),
            record: crate::run::Recording::Off,
            record_every: None,
            recording_id: None,
            latest: None,
        };
        let report = crate::run::run(&s, &m, &opts)?;
        let path = dir.join("outcome.json");
        let m1 = m1_of(&read_json(&path)?, &path)?;
        let r = row(
            "fragments",
            "particles",
            n.to_string(),
            &format!("|m1/m1_ref - 1| (ref. {n_ref} particles)"),
            (m1 / m1_ref - 1.0).abs(),
            report.wall_time_s,
        );
        progress(&r);
        rows.push(r);
    }
    Ok(rows)
}

/// The first line of [`accuracy_csv`]'s table.
const ACCURACY_HEADER: &str = "problem,knob,value,error_name,error,wall_s";

pub fn accuracy_csv(rows: &[AccuracyRow]) -> String {
    let mut s = format!("{ACCURACY_HEADER}\n");
    for r in rows {
        s += &format!(
            "{},{},{},\"{}\",{:.6e},{:.4}\n",
            r.problem, r.knob, r.value, r.error_name, r.error, r.wall_s
        );
    }
    s
}

/// Reads a table written by [`accuracy_csv`] back (to redraw its plots).
/// Another file, or one without rows, is an error: redrawn, it gave empty
/// tables and no plots under a success.
pub fn accuracy_from_csv(text: &str) -> Result<Vec<AccuracyRow>, String> {
    match text.lines().next() {
        Some(h) if h.trim_end() == ACCURACY_HEADER => {}
        _ => {
            return Err(format!(
                "line 1: not a `shatter bench accuracy` table (its first line is {ACCURACY_HEADER})"
            ));
        }
    }
    let rows = text
        .lines()
        .skip(1)
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(k, l)| {
            let f: Vec<&str> = l.split(',').collect();
            let bad = || {
                format!(
                    "line {}: expected problem,knob,value,error_name,error,wall_s",
                    k + 2
                )
            };
            if f.len() != 6 {
                return Err(bad());
            }
            Ok(AccuracyRow {
                problem: f[0].into(),
                knob: f[1].into(),
                value: f[2].into(),
                error_name: f[3].trim_matches('"').into(),
                error: f[4].parse().map_err(|_| bad())?,
                wall_s: f[5].parse().map_err(|_| bad())?,
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    if rows.is_empty() {
        return Err("no rows below the header: nothing to draw".into());
    }
    Ok(rows)
}

pub fn accuracy_markdown(rows: &[AccuracyRow]) -> String {
    let mut s = String::new();
    let problems = unique(rows.iter().map(|r| r.problem.as_str()));
    for p in problems {
        let first = rows.iter().find(|r| r.problem == p).expect("listed");
        s += &format!(
            "\n**{p}** ({})\n\n| knob | value | error | wall [s] |\n|---|---|---|---|\n",
            first.error_name
        );
        for r in rows.iter().filter(|r| r.problem == p) {
            s += &format!(
                "| {} | {} | {:.3e} | {:.3} |\n",
                r.knob, r.value, r.error, r.wall_s
            );
        }
    }
    s
}

/// Error against wall time (log-log), one series per knob, each point
/// labelled with its setting: `DIR/speed_vs_error_PROBLEM.png` per problem.
pub fn accuracy_figures(
    dir: &Path,
    rows: &[AccuracyRow],
) -> Result<Vec<std::path::PathBuf>, BenchError> {
    crate::figures::register_font();
    let problems = unique(rows.iter().map(|r| r.problem.as_str()));
    let mut written = Vec::new();
    // What a log axis can show with its half decade of room; an infinite
    // error (a reference mass of zero) sent the axis's tick search into an
    // endless loop.
    let drawable = |x: f64| (1e-300..=1e300).contains(&x);
    for p in problems {
        let of_p = || rows.iter().filter(|r| r.problem == p);
        let pts: Vec<&AccuracyRow> = of_p()
            .filter(|r| drawable(r.error) && drawable(r.wall_s))
            .collect();
        let path = dir.join(format!("speed_vs_error_{p}.png"));
        let left_out = of_p().count() - pts.len();
        if left_out > 0 {
            tracing::warn!(
                "{}: {left_out} of the table's `{p}` rows left out: an error or wall time of zero, below 1e-300, above 1e300 or not a number has no place on a log axis",
                path.display()
            );
        }
        if pts.is_empty() {
            continue;
        }
        let err = |e: String| PlotError::Format {
            path: path.display().to_string(),
            message: e,
        };
        draw_tradeoff(&path, p, &pts).map_err(err)?;
        written.push(path);
    }
    Ok(written)
}

fn draw_tradeoff(path: &Path, p: &str, pts: &[&AccuracyRow]) -> Result<(), String> {
    {
        let (x0, x1) = bounds(pts.iter().map(|r| r.wall_s));
        let (y0, y1) = bounds(pts.iter().map(|r| r.error));
        let root = BitMapBackend::new(path, (720, 480)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let mut chart = ChartBuilder::on(&root)
            .caption(format!("{p}: error against wall time"), ("sans-serif", 18))
            .margin(14)
            .x_label_area_size(42)
            .y_label_area_size(72)
            .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc("wall time [s]")
            .y_desc(pts[0].error_name.as_str())
            .x_label_formatter(&|v| format!("{v:.3}"))
            .y_label_formatter(&|v| format!("{v:.1e}"))
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| e.to_string())?;
        let knobs = unique(pts.iter().map(|r| r.knob.as_str()));
        for (k, knob) in knobs.iter().enumerate() {
            let colour = SERIES_COLOURS[k % SERIES_COLOURS.len()];
            let series: Vec<&&AccuracyRow> = pts.iter().filter(|r| r.knob == *knob).collect();
            chart
                .draw_series(LineSeries::new(
                    series.iter().map(|r| (r.wall_s, r.error)),
                    colour.stroke_width(2),
                ))
                .map_err(|e| e.to_string())?
                .label(*knob)
                .legend(move |(x, y)| {
                    PathElement::new([(x, y), (x + 18, y)], colour.stroke_width(2))
                });
            // Labels above the points of every other series and below
            // those of the rest: two series may share a run (the Sedov
            // shell's finest lattice is its `none` conduction point).
            let label_dy = if k % 2 == 0 { -14 } else { 4 };
            chart
                .draw_series(series.iter().map(|r| {
                    EmptyElement::at((r.wall_s, r.error))
                        + Circle::new((0, 0), 4, colour.filled())
                        + Text::new(r.value.clone(), (6, label_dy), ("sans-serif", 12))
                }))
                .map_err(|e| e.to_string())?;
        }
        let log_fraction = |v: f64, lo: f64, hi: f64| (v / lo).ln() / (hi / lo).ln();
        let fractions: Vec<(f64, f64)> = pts
            .iter()
            .map(|r| {
                (
                    log_fraction(r.wall_s, x0, x1),
                    log_fraction(r.error, y0, y1),
                )
            })
            .collect();
        draw_legend(&mut chart, legend_position(&fractions))?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Where the legend hides the fewest points, given as fractions `(x, y)`
/// of the plot's axes (y up): the middle of the right side where that is
/// free, as before, else the emptiest corner. A one-point series (the
/// Sedov shell's corrected gradient) lay under the legend otherwise.
fn legend_position(points: &[(f64, f64)]) -> SeriesLabelPosition {
    use SeriesLabelPosition::*;
    const LOW: f64 = 0.38;
    const HIGH: f64 = 0.62;
    type Inside = fn(f64, f64) -> bool;
    let regions: [(SeriesLabelPosition, Inside); 5] = [
        (MiddleRight, |x, y| x > HIGH && (0.3..0.7).contains(&y)),
        (UpperRight, |x, y| x > HIGH && y > HIGH),
        (LowerRight, |x, y| x > HIGH && y < LOW),
        (UpperLeft, |x, y| x < LOW && y > HIGH),
        (LowerLeft, |x, y| x < LOW && y < LOW),
    ];
    let mut best = (usize::MAX, MiddleRight);
    for (position, inside) in regions {
        let hidden = points.iter().filter(|&&(x, y)| inside(x, y)).count();
        if hidden < best.0 {
            best = (hidden, position);
        }
    }
    best.1
}

/// A log axis range around positive values, half a decade of room.
fn bounds(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v.fold((f64::INFINITY, 0.0_f64), |(a, b), x| (a.min(x), b.max(x)));
    (lo / 2.0, hi * 2.0)
}

/// The distinct items in order of first appearance.
fn unique<'a>(items: impl Iterator<Item = &'a str>) -> Vec<&'a str> {
    let mut out: Vec<&str> = Vec::new();
    for i in items {
        if !out.contains(&i) {
            out.push(i);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The legend stays at the middle of the right side where that is free
    /// and moves to the emptiest corner where a point lies there.
    #[test]
    fn the_legend_keeps_off_the_points() {
        let pos = |p: &[(f64, f64)]| format!("{:?}", legend_position(p));
        assert_eq!(pos(&[]), pos(&[(0.1, 0.9), (0.5, 0.5)]));
        assert_eq!(pos(&[]), "MiddleRight");
        // The Sedov shell's figure: its corrected-gradient point at the
        // middle right, others in three corners.
        let sedov = [(0.87, 0.43), (0.84, 0.85), (0.76, 0.28), (0.1, 0.85)];
        assert_eq!(pos(&sedov), "LowerLeft");
    }
}

//! The headless runner: sets up a scenario, steps it to the end and writes
//! the outputs. The only place (with the CLI) that does I/O or owns threads.

pub mod aim;
pub(crate) mod analysis;
pub(crate) mod outputs;

pub use aim::{AimReport, aimed_simulation};
pub use analysis::{Approach, until_contact};

use crate::hydro::Hydro;
use crate::material::Material;
use crate::model::Model;
use crate::particles::Particles;
use crate::quote::Num;
use crate::scenario::{ModelKind, Scenario};
use crate::scenario::{SetupError, setup};
use crate::sim::{SimError, Simulation};
use crate::solid::Solid;
use crate::stream::{Latest, SinkError};
use outputs::run_dim;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    pub out_dir: PathBuf,
    /// Worker threads (default: all cores).
    pub threads: Option<usize>,
    /// Force snapshots at every output time.
    pub snapshots: bool,
    pub progress: bool,
    /// Where the scenario came from (recorded in run.json).
    pub scenario_origin: String,
    /// Record to rerun (`.rrd` file or a live viewer).
    pub record: Recording,
    /// Particles in the recording every this many outputs (default: at most
    /// [`crate::record::DEFAULT_PARTICLE_FRAMES`] particle frames per run).
    pub record_every: Option<usize>,
    /// The recording id (a resumed run keeps its run's).
    pub recording_id: Option<String>,
    /// A lossy slot that always holds the newest frame (with particles when
    /// the flag is set: a viewer; without: a progress display).
    pub latest: Option<(Latest, bool)>,
}

/// What to record to rerun.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum Recording {
    /// `DIR/run.rrd` for 3D scenes where the build has rerun, else nothing.
    #[default]
    Default,
    Off,
    File(PathBuf),
    /// Stream to a running viewer (`rerun+http://HOST:PORT/proxy`).
    Connect(String),
}
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("output folder {path}")]
    Output {
        path: PathBuf,
        source: std::io::Error,
    },
    /// (Not a `source`: the message is the set-up error's, said once.)
    #[error("{origin}: {error}")]
    Setup { origin: String, error: SetupError },
    /// `snapshot`: where the last good state went; `None` for an in-memory
    /// run ([`evolve`], `shatter validate`), which writes nothing.
    #[error("run stopped{}", last_state(.snapshot.as_deref()))]
    Sim {
        source: SimError,
        snapshot: Option<PathBuf>,
    },
    /// A shooting aim's approach failed (before the run wrote anything).
    #[error("the shooting aim's approach {attempt} stopped")]
    Aim { attempt: usize, source: SimError },
    #[error("cannot resume the run in {dir}: {message}")]
    Resume { dir: PathBuf, message: String },
    #[error("output stream")]
    Sink { source: SinkError },
    #[error("cannot start {threads} worker threads: {message}")]
    Threads { threads: usize, message: String },
}

/// The tail of [`RunError::Sim`]'s message.
fn last_state(snapshot: Option<&Path>) -> String {
    snapshot.map_or_else(
        || " (an in-memory run: nothing written)".to_string(),
        |p| format!(" (last good state written to {})", p.display()),
    )
}

/// What a finished run reports.
#[derive(Clone, Debug)]
pub struct RunReport {
    pub steps: u64,
    pub evaluations: u64,
    pub wall_time_s: f64,
    pub smoothing_length_m: f64,
    pub n_particles: usize,
    pub final_snapshot: PathBuf,
}

/// The constant smoothing length (kernel support radius) of a scenario \[m\],
/// with reference densities from its resolved material table.
pub fn smoothing_length_m(s: &Scenario, materials: &[Material]) -> f64 {
    s.smoothing_length_m(&s.reference_density(materials))
}

/// Checks that `dir` can be created and written, before any work is done.
/// Returns the folders it made, deepest first, so that a run refused before
/// its first output (an aim that cannot start the bodies apart) can leave
/// the disk as it found it.
pub fn prepare_output(dir: &Path, snapshots: bool) -> Result<MadeDirs, RunError> {
    let err = |source| RunError::Output {
        path: dir.to_path_buf(),
        source,
    };
    let deepest = if snapshots {
        dir.join("snapshots")
    } else {
        dir.to_path_buf()
    };
    let made = MadeDirs(
        deepest
            .ancestors()
            .filter(|a| !a.as_os_str().is_empty() && !a.exists())
            .map(Path::to_path_buf)
            .collect(),
    );
    crate::output::folder_possible(dir).map_err(err)?;
    std::fs::create_dir_all(&deepest).map_err(err)?;
    let probe = dir.join(".write-test");
    std::fs::write(&probe, b"").map_err(err)?;
    std::fs::remove_file(&probe).map_err(err)?;
    Ok(made)
}

/// Removes what an earlier run left in `dir` and this run might not write
/// again: its snapshots (`snapshots/NNNNNN.csv`), checkpoint, outcome and
/// recording. Otherwise a shorter run, or one without snapshots, would sit
/// beside the old run's later snapshots (which `shatter plot` and `bench
/// tree` would take for its own), and a kill before the first checkpoint
/// would resume the old run's state. Called once the new run is built, so a
/// refused run leaves the old one whole.
pub(crate) fn clear_previous_run(dir: &Path) -> Result<(), RunError> {
    let err = |source| RunError::Output {
        path: dir.to_path_buf(),
        source,
    };
    if dir.join("run.json").is_file() {
        tracing::warn!(
            "{} holds an earlier run: this run replaces its snapshots, checkpoint, outcome and recording",
            dir.display()
        );
    }
    let remove = |p: &Path| match std::fs::remove_file(p) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(err(e)),
        _ => Ok(()),
    };
    for name in ["checkpoint.bin", "outcome.json", "run.rrd"] {
        remove(&dir.join(name))?;
    }
    let snapshots = dir.join("snapshots");
    let Ok(entries) = std::fs::read_dir(&snapshots) else {
        return Ok(());
    };
    for e in entries {
        let path = e.map_err(err)?.path();
        if crate::output::snapshot_index(&path).is_some() {
            remove(&path)?;
        }
    }
    Ok(())
}

/// Folders [`prepare_output`] created, deepest first.
#[derive(Debug)]
pub struct MadeDirs(Vec<PathBuf>);

impl MadeDirs {
    /// Removes them where they are still empty: what a refused run leaves
    /// is what was there before it (a folder someone filled meanwhile is
    /// kept).
    pub fn remove_if_empty(self) {
        for d in self.0 {
            let _ = std::fs::remove_dir(d);
        }
    }
}

/// Runs a validated scenario with its material table.
pub fn run(s: &Scenario, materials: &[Material], opts: &RunOptions) -> Result<RunReport, RunError> {
    let threads = opts
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    run_in_pool(s, materials, opts, threads, None)
}

/// [`max_threads`] in words, for the messages that refuse a count above it.
pub const MAX_THREADS_RULE: &str = "1024, or four per core where that is more";

/// The most worker threads a run starts: 1024, or four per core where that
/// is more. Each is an OS thread started before the first step, and since
/// results do not depend on the count, far more than the cores only slow
/// the run (the 0.3-s `sod` scene took 47 s with 512 threads on 2 cores, and
/// did not finish in a minute with 99,999): a count beyond this is a slip,
/// not a choice.
pub fn max_threads() -> usize {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    (4 * cores).max(1024)
}

fn run_in_pool(
    s: &Scenario,
    materials: &[Material],
    opts: &RunOptions,
    threads: usize,
    checkpoint: Option<&[u8]>,
) -> Result<RunReport, RunError> {
    // Results do not depend on the thread count, so threads beyond the
    // cores buy nothing; far beyond them rayon's idle workers swamp the run.
    if let Ok(cores) = std::thread::available_parallelism()
        && threads > cores.get()
    {
        tracing::warn!(
            threads,
            cores = cores.get(),
            "more threads than cores: the results are the same, the run only slower"
        );
    }
    if threads > max_threads() {
        return Err(RunError::Threads {
            threads,
            message: format!("at most {} are started ({MAX_THREADS_RULE})", max_threads()),
        });
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| RunError::Threads {
            threads,
            message: e.to_string(),
        })?;
    let (hydro, solid) = (s.hydro_model(), || s.solid_model(materials));
    pool.install(|| match (s.run.dimension, s.run.model) {
        (1, ModelKind::Hydro) => run_dim::<1, _>(s, materials, opts, threads, hydro, checkpoint),
        (2, ModelKind::Hydro) => run_dim::<2, _>(s, materials, opts, threads, hydro, checkpoint),
        (3, ModelKind::Hydro) => run_dim::<3, _>(s, materials, opts, threads, hydro, checkpoint),
        (1, ModelKind::Solid) => run_dim::<1, _>(s, materials, opts, threads, solid(), checkpoint),
        (2, ModelKind::Solid) => run_dim::<2, _>(s, materials, opts, threads, solid(), checkpoint),
        (3, ModelKind::Solid) => run_dim::<3, _>(s, materials, opts, threads, solid(), checkpoint),
        (d, _) => unreachable!("dimension {d} was validated"),
    })
}

/// Continues the run in `opts.out_dir` from its last checkpoint, with the
/// scenario and materials recorded in its run.json. The result is bit for
/// bit that of an uninterrupted run.
pub fn resume(opts: &RunOptions) -> Result<RunReport, RunError> {
    resume_to(opts, None)
}

/// [`resume`], with the run's end moved to `t_end_s` when given: a finished
/// run is extended (its outputs go on at the same cadence, its recording
/// and summary continue), a killed one continues to the new end. The new
/// end may not lie before the checkpoint.
pub fn resume_to(opts: &RunOptions, t_end_s: Option<f64>) -> Result<RunReport, RunError> {
    let dir = &opts.out_dir;
    let bad = |what: &str, e: String| RunError::Resume {
        dir: dir.clone(),
        message: format!("{what}: {e}"),
    };
    let run: serde_json::Value = serde_json::from_slice(
        &std::fs::read(dir.join("run.json")).map_err(|e| bad("run.json", e.to_string()))?,
    )
    .map_err(|e| bad("run.json", e.to_string()))?;
    let text = run["scenario_toml"]
        .as_str()
        .ok_or_else(|| bad("run.json", "no scenario_toml".into()))?;
    let mut s: Scenario =
        toml::from_str(text).map_err(|e| bad("run.json scenario", e.to_string()))?;
    let materials: Vec<Material> = serde_json::from_value(run["materials"].clone())
        .map_err(|e| bad("run.json materials", e.to_string()))?;
    let bytes = std::fs::read(dir.join("checkpoint.bin"))
        .map_err(|e| bad("checkpoint.bin", e.to_string()))?;
    if let Some(t_end) = t_end_s {
        let t_ckp = crate::checkpoint::peek_t_s(&bytes)
            .map_err(|e| bad("checkpoint.bin", e.to_string()))?;
        if !(t_end.is_finite() && t_end >= t_ckp) {
            return Err(bad(
                "--t-end-s",
                format!(
                    "must be a time at or after the checkpoint's t = {} s, got {}",
                    Num(t_ckp),
                    Num(t_end)
                ),
            ));
        }
        s.time.t_end_s = t_end;
        // The new end must pass what a run's scene is held to (the count
        // of outputs it asks for).
        crate::scenario::setup::validate(&s)
            .map_err(|(k, m)| bad("--t-end-s", format!("key `{k}`: {m}")))?;
    }
    let threads = opts
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let mut o = opts.clone();
    o.scenario_origin = run["scenario_origin"].as_str().unwrap_or("").to_string();
    o.snapshots |= run["snapshots"].as_bool().unwrap_or(false);
    // The continuation records to its own file under the same recording id
    // (the viewer merges the two); a live stream is not resumed.
    let rec = &run["recording"];
    o.record = match rec["rrd"].as_str() {
        Some(p) if o.record == Recording::Default => Recording::File(PathBuf::from(p)),
        _ if o.record == Recording::Default => Recording::Off,
        _ => o.record.clone(),
    };
    o.record_every = o
        .record_every
        .or(rec["particles_every"].as_u64().map(|k| k as usize));
    o.recording_id = rec["recording_id"].as_str().map(str::to_string);
    run_in_pool(&s, &materials, &o, threads, Some(&bytes))
}

fn run_json(
    s: &Scenario,
    materials: &[Material],
    opts: &RunOptions,
    threads: usize,
    status: &str,
    extra: serde_json::Value,
) -> Vec<u8> {
    let mut v = json!({
        "shatter_version": env!("CARGO_PKG_VERSION"),
        "scenario_origin": opts.scenario_origin,
        "scenario": s,
        "scenario_toml": toml::to_string(s).unwrap_or_default(),
        "materials": materials,
        "threads": threads,
        "smoothing_length_m": smoothing_length_m(s, materials),
        "status": status,
    });
    if let (Some(o), serde_json::Value::Object(e)) = (v.as_object_mut(), extra) {
        o.extend(e);
    }
    let mut bytes = serde_json::to_vec_pretty(&v).expect("JSON of plain data");
    bytes.push(b'\n');
    bytes
}
/// The end state of a run evolved without any output.
pub struct Evolved<const D: usize> {
    pub state: Particles<D>,
    pub t_s: f64,
    pub steps: u64,
    pub evaluations: u64,
    pub rejected_steps: u64,
    pub wall_time_s: f64,
    pub initial_budget: crate::sim::Budget,
    pub final_budget: crate::sim::Budget,
}

/// A hydro simulation of a validated scenario at its initial state, for
/// callers that step it themselves.
pub fn simulation<'m, const D: usize>(
    s: &Scenario,
    materials: &'m [Material],
) -> Result<Simulation<'m, D, Hydro>, RunError> {
    simulation_with(s, materials, s.hydro_model(), &s.run.name)
}

/// A solid-model simulation of a validated scenario at its initial state
/// (whatever its `run.model` says), for callers that step it themselves.
pub fn solid_simulation<'m, const D: usize>(
    s: &Scenario,
    materials: &'m [Material],
) -> Result<Simulation<'m, D, Solid>, RunError> {
    simulation_with(s, materials, s.solid_model(materials), &s.run.name)
}

/// A simulation of `model` at the scenario's initial state; `origin` names
/// the scenario in set-up errors.
pub fn simulation_with<'m, const D: usize, M: Model<D>>(
    s: &Scenario,
    materials: &'m [Material],
    model: M,
    origin: &str,
) -> Result<Simulation<'m, D, M>, RunError> {
    let particles =
        initial_particles::<D>(s, materials, None).map_err(|error| RunError::Setup {
            origin: origin.to_string(),
            error,
        })?;
    Ok(simulation_from(s, materials, model, particles))
}

/// The scenario's initial particles, the contact form's orbit replaced by
/// `orbit` where given.
fn initial_particles<const D: usize>(
    s: &Scenario,
    materials: &[Material],
    orbit: Option<&crate::scenario::collision::PointOrbit>,
) -> Result<Particles<D>, SetupError> {
    setup::build_aimed::<D>(s, materials, smoothing_length_m(s, materials), orbit)
}

/// A simulation of `model` from the set-up's `particles`.
fn simulation_from<'m, const D: usize, M: Model<D>>(
    s: &Scenario,
    materials: &'m [Material],
    model: M,
    particles: Particles<D>,
) -> Simulation<'m, D, M> {
    let h_m = smoothing_length_m(s, materials);
    let fields = model.init_fields(&particles, materials);
    let particles = particles.with_fields(fields);
    Simulation::new(
        model,
        materials,
        s.sph.kernel,
        h_m,
        s.sph.balsara,
        s.time.integrator,
        s.time_step.clone(),
        particles,
        s.gravity.clone(),
    )
}

/// Evolves a validated hydro scenario in `D` dimensions to its end time,
/// without I/O, on the current rayon pool.
pub fn evolve<const D: usize>(
    s: &Scenario,
    materials: &[Material],
) -> Result<Evolved<D>, RunError> {
    let start = Instant::now();
    let mut sim = simulation::<D>(s, materials)?;
    let initial_budget = sim.budget();
    let t_end = s.time.t_end_s;
    while sim.t_s < t_end {
        sim.step_toward(t_end).map_err(|source| RunError::Sim {
            source,
            snapshot: None,
        })?;
    }
    Ok(Evolved {
        final_budget: sim.budget(),
        t_s: sim.t_s,
        steps: sim.steps,
        evaluations: sim.evaluations,
        rejected_steps: sim.rejected_steps,
        wall_time_s: start.elapsed().as_secs_f64(),
        initial_budget,
        state: sim.state,
    })
}

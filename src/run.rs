//! The headless runner: sets up a scenario, steps it to the end and writes
//! the outputs. The only place (with the CLI) that does I/O or owns threads.

use crate::fragments::{Fragment, find_fragments};
use crate::hydro::Hydro;
use crate::material::Material;
use crate::model::Model;
use crate::outcome::{
    ImpactRecord, ImpactWatch, MIN_FRAGMENT_PARTICLES, classify, escape_speed_mps, fragment_stats,
};
use crate::output::{SnapshotSink, SummarySink, snapshot_csv, snapshot_path, write_atomic};
use crate::particles::Fields;
use crate::particles::Particles;
use crate::record::{RecordOptions, Target, default_particles_every};
use crate::scenario::setup::Setup;
use crate::scenario::{ModelKind, Scenario};
use crate::scenario::{SetupError, setup};
use crate::sim::{SimError, Simulation};
use crate::solid::Solid;
use crate::stream::{
    FragmentRow, Frame, Latest, ParticleFrame, RunInfo, SinkError, Stream, SummaryRow,
};
use indicatif::{ProgressBar, ProgressStyle};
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

/// The recording a run makes, from its options and output count.
fn recording_for(s: &Scenario, opts: &RunOptions, n_out: usize) -> Option<RecordOptions> {
    let target = match &opts.record {
        Recording::Off => return None,
        Recording::Default if s.run.dimension == 3 && cfg!(feature = "rerun") => {
            Target::File(opts.out_dir.join("run.rrd"))
        }
        Recording::Default => return None,
        Recording::File(p) => Target::File(p.clone()),
        Recording::Connect(url) => Target::Connect(url.clone()),
    };
    let recording_id = opts.recording_id.clone().unwrap_or_else(|| {
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos());
        format!("{}-{nanos:x}", s.run.name)
    });
    Some(RecordOptions {
        target,
        particles_every: opts
            .record_every
            .unwrap_or_else(|| default_particles_every(n_out)),
        recording_id,
    })
}

/// Adds the rerun recorder to the stream.
#[cfg(feature = "rerun")]
fn add_recorder(
    stream: &mut Stream,
    info: &RunInfo,
    r: &RecordOptions,
    resumed_at: Option<usize>,
) -> Result<(), RunError> {
    let rec = crate::record::Recorder::open(info, r, resumed_at)
        .map_err(|source| RunError::Sink { source })?;
    stream.add_sink(rec);
    Ok(())
}

/// Without the `rerun` feature a recording request is an error, not silence.
#[cfg(not(feature = "rerun"))]
fn add_recorder(
    _: &mut Stream,
    _: &RunInfo,
    _: &RecordOptions,
    _: Option<usize>,
) -> Result<(), RunError> {
    Err(RunError::Sink {
        source: SinkError::new(
            "recording",
            "this build of shatter has no rerun support (build with the `rerun` feature)",
        ),
    })
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("output folder {path}")]
    Output {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{origin}: {source}")]
    Setup { origin: String, source: SetupError },
    #[error("run stopped (last good state written to {snapshot})")]
    Sim { source: SimError, snapshot: PathBuf },
    #[error("cannot resume the run in {dir}: {message}")]
    Resume { dir: PathBuf, message: String },
    #[error("output stream")]
    Sink { source: SinkError },
    #[error("cannot start {threads} worker threads: {message}")]
    Threads { threads: usize, message: String },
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

/// The constant smoothing length (kernel support radius) of a scenario [m],
/// with reference densities from its resolved material table.
pub fn smoothing_length_m(s: &Scenario, materials: &[Material]) -> f64 {
    s.smoothing_length_m(&s.reference_density(materials))
}

/// Checks that `dir` can be created and written, before any work is done.
pub fn prepare_output(dir: &Path, snapshots: bool) -> Result<(), RunError> {
    let err = |source| RunError::Output {
        path: dir.to_path_buf(),
        source,
    };
    std::fs::create_dir_all(dir).map_err(err)?;
    if snapshots {
        std::fs::create_dir_all(dir.join("snapshots")).map_err(err)?;
    }
    let probe = dir.join(".write-test");
    std::fs::write(&probe, b"").map_err(err)?;
    std::fs::remove_file(&probe).map_err(err)?;
    Ok(())
}

/// Runs a validated scenario with its material table.
pub fn run(s: &Scenario, materials: &[Material], opts: &RunOptions) -> Result<RunReport, RunError> {
    let threads = opts
        .threads
        .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    run_in_pool(s, materials, opts, threads, None)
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
                format!("must be a time at or after the checkpoint's t = {t_ckp} s, got {t_end}"),
            ));
        }
        s.time.t_end_s = t_end;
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

fn run_dim<const D: usize, M: Model<D>>(
    s: &Scenario,
    materials: &[Material],
    opts: &RunOptions,
    threads: usize,
    model: M,
    checkpoint: Option<&[u8]>,
) -> Result<RunReport, RunError> {
    let start = Instant::now();
    let out = &opts.out_dir;
    let snapshots = opts.snapshots || s.time.snapshots;
    prepare_output(out, true)?;
    let io_err = |source| RunError::Output {
        path: out.clone(),
        source,
    };
    let mut sim = simulation_with::<D, M>(s, materials, model, &opts.scenario_origin)?;
    let n_out = (s.time.t_end_s / s.time.output_interval_s).ceil() as usize;
    let recording = recording_for(s, opts, n_out);
    let rec_json = json!({ "snapshots": snapshots, "recording": recording.as_ref().map(|r| json!({
        "rrd": match &r.target { Target::File(p) => Some(p.clone()), Target::Connect(_) => None },
        "particles_every": r.particles_every, "recording_id": r.recording_id })) });
    let run_json = |status: &str, extra: serde_json::Value| {
        let mut v = rec_json.clone();
        if let (Some(o), serde_json::Value::Object(e)) = (v.as_object_mut(), extra) {
            o.extend(e);
        }
        run_json(s, materials, opts, threads, status, v)
    };
    let h_m = sim.h_m;
    let n = sim.state.len();
    write_atomic(&out.join("run.json"), &run_json("running", json!({}))).map_err(io_err)?;
    let analysis = CollisionAnalysis::new(s, materials, &sim.state);
    let mut impact = ImpactWatch::default();
    let mut resumed_at = None;
    if let Some(bytes) = checkpoint {
        let bad = |e: crate::checkpoint::CheckpointError| RunError::Resume {
            dir: out.clone(),
            message: e.to_string(),
        };
        let progress =
            crate::checkpoint::decode(bytes, &mut sim.state, &mut sim.rates).map_err(bad)?;
        sim.restore_progress(&progress);
        impact = ImpactWatch::from_array(progress.impact);
        resumed_at = Some(progress.output_index as usize);
    }
    let has_damage = sim.state.fields.mean_damage().is_some();
    let names: Vec<String> = materials.iter().map(|m| m.name.clone()).collect();
    let summary_path = out.join("summary.csv");
    let summary = match resumed_at {
        Some(k) => SummarySink::resume(&summary_path, k + 1),
        None => SummarySink::create(&summary_path, analysis.is_some(), has_damage),
    }
    .map_err(io_err)?;
    let mut stream = Stream::new();
    stream.add_sink(summary);
    stream.add_sink(SnapshotSink::new(out, names.clone(), snapshots));
    let info = RunInfo {
        model: sim.model.name(),
        dimension: D,
        material_names: names.clone(),
        smoothing_length_m: h_m,
        t_end_s: s.time.t_end_s,
    };
    if let Some(r) = &recording {
        add_recorder(&mut stream, &info, r, resumed_at)?;
    }
    if let Some((slot, particles)) = &opts.latest {
        stream.add_latest(slot.clone(), *particles);
    }
    let fragments = |sim: &Simulation<'_, D, M>| fragments_of(sim, analysis.as_ref());
    let particles_of =
        |sim: &Simulation<'_, D, M>, frag: &Found| particle_frame(sim, materials, frag, has_damage);
    let frame = |sim: &Simulation<'_, D, M>,
                 index: usize,
                 is_final: bool,
                 frag: &Found,
                 stream: &Stream| {
        let particles = stream.wants_particles(index, is_final);
        frame_of(
            sim,
            materials,
            analysis.as_ref(),
            index,
            is_final,
            frag,
            particles,
            has_damage,
        )
    };
    // A failed run (or a resumed one that had already finished) writes the
    // state it has as a snapshot, outside the stream.
    let write_snapshot = |sim: &Simulation<'_, D, M>, index: usize| -> Result<PathBuf, RunError> {
        let path = snapshot_path(out, index);
        let f = particles_of(sim, &fragments(sim));
        write_atomic(&path, snapshot_csv(&f, &names).as_bytes()).map_err(io_err)?;
        Ok(path)
    };
    let sink_err = |source| RunError::Sink { source };
    let t_end = s.time.t_end_s;
    let every = s.time.output_interval_s;
    let encode_checkpoint = |sim: &Simulation<'_, D, M>, k: usize, impact: &ImpactWatch| {
        let progress = sim.progress(k as u64, impact.to_array());
        (
            k,
            crate::checkpoint::encode(&sim.state, &sim.rates, &progress),
        )
    };
    // The checkpoint of output k is written once every sink has made frame
    // k durable; meanwhile the solver goes on towards output k + 1.
    let commit =
        |stream: &Stream, pending: &mut Option<(usize, Vec<u8>)>| -> Result<(), RunError> {
            if let Some((k, bytes)) = pending.take() {
                stream.wait_done(k).map_err(sink_err)?;
                write_atomic(&out.join("checkpoint.bin"), &bytes).map_err(io_err)?;
            }
            Ok(())
        };
    let mut pending = None;
    let k_start = match resumed_at {
        Some(k) => k + 1,
        None => {
            if let Some(a) = &analysis {
                impact.at_output(&sim.state, sim.neighbours(), sim.t_s, a.v_esc_mps);
            }
            let frag0 = fragments(&sim);
            let f = frame(&sim, 0, n_out == 0, &frag0, &stream);
            stream.publish(f).map_err(sink_err)?;
            pending = Some(encode_checkpoint(&sim, 0, &impact));
            1
        }
    };
    let bar = if opts.progress {
        ProgressBar::new(1000)
    } else {
        ProgressBar::hidden()
    };
    bar.set_style(
        ProgressStyle::with_template("{bar:30.cyan/blue} {percent:>3}% {msg} | ETA {eta}")
            .expect("static template"),
    );
    let mut final_frag = None;
    // Which criterion set each step (before output times and gravity
    // intervals cut it): what limits a run's cost.
    let mut limiters = std::collections::BTreeMap::<&'static str, u64>::new();
    for k in k_start..=n_out {
        let t_out = (k as f64 * every).min(t_end);
        while sim.t_s < t_out {
            let remaining = t_out - sim.t_s;
            *limiters
                .entry(sim.step_limit().limiter.as_str())
                .or_default() += 1;
            match sim.step(remaining) {
                Ok(_) => {
                    // Land exactly on the output time despite rounding.
                    if t_out - sim.t_s < 1e-12 * t_out {
                        sim.t_s = t_out;
                    }
                    if let Some(a) = &analysis {
                        impact.after_step(&sim.state, sim.neighbours(), sim.t_s, a.v_esc_mps);
                    }
                }
                Err(source) => {
                    bar.abandon();
                    commit(&stream, &mut pending)?;
                    stream.close().map_err(sink_err)?;
                    let snapshot = write_snapshot(&sim, k)?;
                    let extra = json!({ "error": source.to_string(), "steps": sim.steps,
                        "t_s": sim.t_s, "wall_time_s": start.elapsed().as_secs_f64() });
                    write_atomic(&out.join("run.json"), &run_json("failed", extra))
                        .map_err(io_err)?;
                    return Err(RunError::Sim { source, snapshot });
                }
            }
            let elapsed = start.elapsed().as_secs_f64();
            bar.set_position((1000.0 * sim.t_s / t_end) as u64);
            bar.set_message(format!(
                "t = {:.4e} s, {} steps, {:.0} steps/s",
                sim.t_s,
                sim.steps,
                sim.steps as f64 / elapsed.max(1e-9)
            ));
        }
        if let Some(a) = &analysis {
            impact.at_output(&sim.state, sim.neighbours(), sim.t_s, a.v_esc_mps);
        }
        let frag = fragments(&sim);
        let f = frame(&sim, k, k == n_out, &frag, &stream);
        stream.publish(f).map_err(sink_err)?;
        commit(&stream, &mut pending)?;
        pending = Some(encode_checkpoint(&sim, k, &impact));
        final_frag = Some(frag);
    }
    commit(&stream, &mut pending)?;
    stream.close().map_err(sink_err)?;
    // A resumed run that had already finished writes its final state again.
    let final_frag = match final_frag {
        Some(f) => f,
        None => {
            if k_start > n_out {
                write_snapshot(&sim, n_out)?;
            }
            fragments(&sim)
        }
    };
    let last_snapshot = snapshot_path(out, n_out);
    bar.finish_and_clear();
    if let (Some(a), Some((_, frags))) = (&analysis, &final_frag) {
        write_atomic(
            &out.join("outcome.json"),
            &a.outcome_json(&impact, frags, materials),
        )
        .map_err(io_err)?;
    }
    let wall = start.elapsed().as_secs_f64();
    let extra = json!({ "steps": sim.steps, "derivative_evaluations": sim.evaluations,
        "rejected_steps": sim.rejected_steps, "wall_time_s": wall, "t_s": sim.t_s, "n_particles": n,
        // Cost counters of this process (a resumed run counts from its resume).
        "tree_evaluations": sim.tree_evaluations(), "neighbour_rebuilds": sim.neighbour_rebuilds(),
        "step_limiters": limiters });
    write_atomic(&out.join("run.json"), &run_json("finished", extra)).map_err(io_err)?;
    tracing::info!(steps = sim.steps, wall_s = wall, "run finished");
    Ok(RunReport {
        steps: sim.steps,
        evaluations: sim.evaluations,
        wall_time_s: wall,
        smoothing_length_m: h_m,
        n_particles: n,
        final_snapshot: last_snapshot,
    })
}

/// Fragments of a collision scene: each particle's fragment and the list.
pub(crate) type Found = Option<(Vec<u32>, Vec<Fragment>)>;

/// Fragments of the current state (found once per output and shared by the
/// frame and, at the end, outcome.json).
pub(crate) fn fragments_of<const D: usize, M: Model<D>>(
    sim: &Simulation<'_, D, M>,
    analysis: Option<&CollisionAnalysis>,
) -> Found {
    analysis.map(|a| find_fragments(&sim.state, sim.neighbours(), a.n_materials, 2))
}

/// The particle state of a frame.
pub(crate) fn particle_frame<const D: usize, M: Model<D>>(
    sim: &Simulation<'_, D, M>,
    materials: &[Material],
    frag: &Found,
    has_damage: bool,
) -> ParticleFrame {
    let p = sim.model.output_pressure(materials, &sim.state);
    let ids = frag.as_ref().map(|f| f.0.as_slice());
    ParticleFrame::of(&sim.state, &p, ids, has_damage)
}

/// The frame of output `index` (with particles when asked).
#[allow(clippy::too_many_arguments)]
pub(crate) fn frame_of<const D: usize, M: Model<D>>(
    sim: &Simulation<'_, D, M>,
    materials: &[Material],
    analysis: Option<&CollisionAnalysis>,
    index: usize,
    is_final: bool,
    frag: &Found,
    particles: bool,
    has_damage: bool,
) -> Frame {
    Frame {
        index,
        is_final,
        summary: SummaryRow {
            t_s: sim.t_s,
            dt_s: if index == 0 {
                0.0
            } else {
                sim.step_limit().dt_s
            },
            steps: sim.steps,
            n_particles: sim.state.len(),
            budget: sim.budget(),
            fragments: match (analysis, frag) {
                (Some(a), Some((_, f))) => {
                    let st = fragment_stats(f, a.water);
                    Some(FragmentRow {
                        n_frag: st.n_frag,
                        m_frac: st.m_frac,
                        water3_frac: st.water3_frac,
                    })
                }
                _ => None,
            },
            mean_damage: sim.state.fields.mean_damage(),
        },
        particles: particles.then(|| particle_frame(sim, materials, frag, has_damage)),
    }
}

/// What the runner tracks in a collision scene.
pub(crate) struct CollisionAnalysis {
    pub(crate) v_esc_mps: f64,
    /// Material index of the water (the target's shell).
    water: Option<usize>,
    n_materials: usize,
    m_projectile_kg: f64,
    m_target_kg: f64,
}

impl CollisionAnalysis {
    pub(crate) fn new<const D: usize, F: Fields>(
        s: &Scenario,
        materials: &[Material],
        p: &Particles<D, F>,
    ) -> Option<Self> {
        let Setup::Collision(c) = &s.setup else {
            return None;
        };
        let index = |name: &str| s.materials.keys().position(|k| k == name);
        let rho = |name: &str| {
            index(name)
                .and_then(|i| materials[i].eos.reference_density())
                .unwrap_or(f64::NAN)
        };
        let radii = c.radii(
            rho(&c.projectile_material),
            rho(&c.core_material),
            rho(&c.shell_material),
        );
        let mass = |b: u16| {
            (0..p.len())
                .filter(|&i| p.body[i] == b)
                .map(|i| p.mass[i])
                .sum::<f64>()
        };
        let (mp, mt) = (mass(0), mass(1));
        Some(Self {
            v_esc_mps: escape_speed_mps(mp + mt, radii.projectile_m + radii.target_m),
            water: index(&c.shell_material),
            n_materials: materials.len(),
            m_projectile_kg: mp,
            m_target_kg: mt,
        })
    }

    fn outcome_json(
        &self,
        impact: &ImpactWatch,
        frags: &[Fragment],
        materials: &[Material],
    ) -> Vec<u8> {
        let total: f64 = frags.iter().map(|f| f.mass_kg).sum();
        let water_total: f64 = self
            .water
            .map_or(0.0, |w| frags.iter().map(|f| f.material_mass_kg[w]).sum());
        let water_in = |k: usize| {
            self.water.map_or(0.0, |w| {
                frags
                    .iter()
                    .take(k)
                    .map(|f| f.material_mass_kg[w])
                    .sum::<f64>()
            }) / water_total.max(f64::MIN_POSITIVE)
        };
        let listed: Vec<serde_json::Value> = frags
            .iter()
            .filter(|f| f.particles >= MIN_FRAGMENT_PARTICLES)
            .map(|f| {
                let by_material: serde_json::Map<String, serde_json::Value> =
                    materials.iter().zip(&f.material_mass_kg).map(|(m, v)| (m.name.clone(), (*v).into())).collect();
                json!({
                    "id": f.id, "particles": f.particles, "mass_kg": f.mass_kg, "mass_frac": f.mass_kg / total,
                    "material_mass_kg": by_material,
                    "water_from_projectile_kg": self.water.map_or(0.0, |w| f.body_material_mass_kg[0][w]),
                    "water_from_target_kg": self.water.map_or(0.0, |w| f.body_material_mass_kg.get(1).map_or(0.0, |b| b[w])),
                    "center_m": f.center_m, "velocity_mps": f.velocity_mps, "spin_kgm2ps": f.spin_kgm2ps,
                })
            })
            .collect();
        let impact_json = |r: &Option<ImpactRecord>| match r {
            Some(i) => json!({ "t_s": i.t_s, "speed_mps": i.speed_mps, "speed_vesc": i.speed_vesc,
                "angle_deg": i.angle_deg, "b_km": i.b_km, "r_km": i.r_km }),
            None => {
                json!({ "t_s": null, "speed_mps": null, "speed_vesc": null, "angle_deg": null, "b_km": null, "r_km": null })
            }
        };
        let v = json!({
            "impact": impact_json(&impact.first),
            // The paper's protocol (Sect. 4.1): contact looked for at the
            // output times only; what its Tables 4 and 5 hold.
            "impact_at_output": impact_json(&impact.at_output),
            "escape_speed_mps": self.v_esc_mps,
            "n_fragments": frags.len(),
            "fragments_min_particles": MIN_FRAGMENT_PARTICLES,
            "fragments": listed,
            "water_retained_largest_frac": water_in(1),
            "water_retained_three_largest_frac": water_in(3),
            "classification": classify(impact.first.is_some(), frags, self.m_projectile_kg, self.m_target_kg),
            "classification_rule": "fly-by: no contact; merging: m1 >= 0.9 M; hit-and-run: m2 >= M_P / 2; partial accretion: m1 > M_T; else erosion/disruption (after Leinhardt & Stewart 2012)",
        });
        let mut bytes = serde_json::to_vec_pretty(&v).expect("plain data");
        bytes.push(b'\n');
        bytes
    }
}

/// How an approach ended ([`until_contact`]).
#[derive(Clone, Copy, Debug)]
pub enum Approach {
    /// In contact at an output time, the paper's protocol; both records
    /// are set.
    Contact(ImpactWatch),
    /// The centres of mass passed their closest approach without any
    /// contact and are receding: a fly-by (Table 5's "-" for b0 = 1892 km
    /// above v_esc). `closest_km` is the smallest centre distance seen
    /// after a step, at `closest_t_s`.
    FlyBy {
        t_s: f64,
        closest_km: f64,
        closest_t_s: f64,
    },
    /// Neither by `t_s` (the caller's limit).
    Undecided { t_s: f64 },
}

/// Steps `sim` as [`run`] does (landing on every output time, `every_s`
/// apart from t = 0) until the bodies touch at an output time, the paper's
/// protocol ([`ImpactWatch`]), recording the first contact on the way; or
/// until, never having touched, they recede (a fly-by); or `t_max_s`. For
/// the impact tables (Tables 4 and 5), which need only the approach.
///
/// Receding means at an output time with the centres moving apart and
/// already two smoothing lengths beyond their closest distance, so that
/// tidal bulges turning with the pair cannot still bring particles within
/// one smoothing length.
pub fn until_contact<const D: usize, M: Model<D>>(
    sim: &mut Simulation<'_, D, M>,
    v_esc_mps: f64,
    every_s: f64,
    t_max_s: f64,
) -> Result<Approach, SimError> {
    let mut watch = ImpactWatch::default();
    let mut k = (sim.t_s / every_s).floor() as u64;
    let mut closest = (f64::INFINITY, sim.t_s);
    let mut note_distance = |sim: &Simulation<'_, D, M>| {
        let (r, rv) = crate::bodies::separation(&sim.state, 0, 1)?;
        if r < closest.0 {
            closest = (r, sim.t_s);
        }
        Some((r, rv, closest))
    };
    loop {
        watch.at_output(&sim.state, sim.neighbours(), sim.t_s, v_esc_mps);
        if watch.at_output.is_some() {
            return Ok(Approach::Contact(watch));
        }
        if let Some((r, rv, (r_min, t_min))) = note_distance(sim)
            && watch.first.is_none()
            && rv > 0.0
            && r > r_min + 2.0 * sim.h_m
        {
            return Ok(Approach::FlyBy {
                t_s: sim.t_s,
                closest_km: r_min / 1e3,
                closest_t_s: t_min,
            });
        }
        if sim.t_s >= t_max_s {
            return Ok(Approach::Undecided { t_s: sim.t_s });
        }
        k += 1;
        let t_out = k as f64 * every_s;
        while sim.t_s < t_out {
            sim.step(t_out - sim.t_s)?;
            if t_out - sim.t_s < 1e-12 * t_out {
                sim.t_s = t_out;
            }
            watch.after_step(&sim.state, sim.neighbours(), sim.t_s, v_esc_mps);
            note_distance(sim);
        }
    }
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
    let h_m = smoothing_length_m(s, materials);
    let particles: Particles<D> =
        setup::build::<D>(s, materials, h_m).map_err(|source| RunError::Setup {
            origin: origin.to_string(),
            source,
        })?;
    let fields = model.init_fields(&particles, materials);
    let particles = particles.with_fields(fields);
    Ok(Simulation::new(
        model,
        materials,
        s.sph.kernel,
        h_m,
        s.sph.balsara,
        s.time.integrator,
        s.time_step.clone(),
        particles,
        s.gravity.clone(),
    ))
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
        sim.step(t_end - sim.t_s).map_err(|source| RunError::Sim {
            source,
            snapshot: PathBuf::new(),
        })?;
        if t_end - sim.t_s < 1e-12 * t_end {
            sim.t_s = t_end;
        }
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

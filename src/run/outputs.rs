//! One run's output loop: steps a simulation from output time to output
//! time and hands each output to the sinks (summary.csv, snapshots, the
//! rerun recording, a viewer's slot), with a checkpoint once each is
//! durable.

use super::analysis::CollisionAnalysis;
use super::{
    Recording, RunError, RunOptions, RunReport, aimed_simulation, prepare_output, run_json,
    simulation_with,
};
use crate::fragments::{Fragment, find_fragments};
use crate::material::Material;
use crate::model::Model;
use crate::outcome::{ImpactWatch, fragment_stats};
use crate::output::{SnapshotSink, SummarySink, snapshot_csv, snapshot_path, write_atomic};
use crate::particles::Fields as _;
use crate::record::{RecordOptions, Target, default_particles_every};
use crate::scenario::Scenario;
use crate::sim::{SimError, Simulation};
use crate::stream::{FragmentRow, Frame, ParticleFrame, RunInfo, SinkError, Stream, SummaryRow};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// One run from its start (or checkpoint) to its end: the output loop.
///
/// Between output times the solver steps freely; at each output time the
/// frame goes to every sink, and its checkpoint is written once they have
/// made it durable, so a killed run loses nothing it had written.
pub(super) fn run_dim<const D: usize, M: Model<D>>(
    s: &Scenario,
    materials: &[Material],
    opts: &RunOptions,
    threads: usize,
    model: M,
    checkpoint: Option<&[u8]>,
) -> Result<RunReport, RunError> {
    let mut progress = Progress::new(opts.progress);
    let made = prepare_output(&opts.out_dir, true)?;
    let origin = &opts.scenario_origin;
    let built = match checkpoint {
        None => {
            let every_s = s.time.output_interval_s;
            aimed_simulation::<D, M>(s, materials, model, origin, every_s, &|| false, &|_| {}).map(
                |(sim, aim)| {
                    (
                        sim,
                        aim.map(|a| serde_json::to_value(a).expect("plain data")),
                    )
                },
            )
        }
        // The checkpoint holds the state; the aim is the first part's.
        Some(_) => simulation_with::<D, M>(s, materials, model, origin)
            .map(|sim| (sim, previous_aim(&opts.out_dir))),
    };
    let (mut sim, aim) = match built {
        Ok(b) => b,
        Err(e) => {
            made.remove_if_empty();
            return Err(e);
        }
    };
    if checkpoint.is_none() {
        super::clear_previous_run(&opts.out_dir)?;
    }
    let n_out = (s.time.t_end_s / s.time.output_interval_s).ceil() as usize;
    let mut out = Outputs::new(s, materials, opts, threads, &sim, n_out);
    if let (Some(a), Some(o)) = (aim, out.outputs_json.as_object_mut()) {
        o.insert("aim".into(), a);
    }
    out.write_run_json("running", json!({}))?;
    let resumed_at = match checkpoint {
        Some(bytes) => Some(out.restore(&mut sim, bytes)?),
        None => None,
    };
    out.open_sinks(&sim, resumed_at)?;
    let k_start = match resumed_at {
        Some(k) => k + 1,
        None => {
            out.output(&sim, 0)?;
            1
        }
    };
    for k in k_start..=n_out {
        let t_out_s = (k as f64 * s.time.output_interval_s).min(s.time.t_end_s);
        while sim.t_s < t_out_s {
            progress.count(&sim);
            if let Err(source) = sim.step_toward(t_out_s) {
                progress.bar.abandon();
                return Err(out.fail(&sim, k, source, progress.wall_s()));
            }
            out.after_step(&sim);
            progress.show(&sim, s.time.t_end_s);
        }
        out.output(&sim, k)?;
    }
    progress.bar.finish_and_clear();
    out.finish(&sim, progress)
}

/// The shooting aim's report in the run.json of the run being resumed.
fn previous_aim(dir: &Path) -> Option<serde_json::Value> {
    let bytes = std::fs::read(dir.join("run.json")).ok()?;
    let run: serde_json::Value = serde_json::from_slice(&bytes).ok()?;
    run.get("aim").filter(|a| !a.is_null()).cloned()
}

/// The progress bar, and which criterion set each step (before output
/// times and gravity intervals cut it): what limits a run's cost.
struct Progress {
    bar: ProgressBar,
    start: Instant,
    limiters: BTreeMap<&'static str, u64>,
}

impl Progress {
    fn new(show: bool) -> Self {
        let bar = if show {
            ProgressBar::new(1000)
        } else {
            ProgressBar::hidden()
        };
        bar.set_style(
            ProgressStyle::with_template("{bar:30.cyan/blue} {percent:>3}% {msg} | ETA {eta}")
                .expect("static template"),
        );
        Self {
            bar,
            start: Instant::now(),
            limiters: BTreeMap::new(),
        }
    }

    fn wall_s(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    /// Counts the criterion that limits the step about to be taken.
    fn count<const D: usize, M: Model<D>>(&mut self, sim: &Simulation<'_, D, M>) {
        *self
            .limiters
            .entry(sim.step_limit().limiter.as_str())
            .or_default() += 1;
    }

    fn show<const D: usize, M: Model<D>>(&self, sim: &Simulation<'_, D, M>, t_end_s: f64) {
        self.bar.set_position((1000.0 * sim.t_s / t_end_s) as u64);
        self.bar.set_message(format!(
            "t = {:.4e} s, {} steps, {:.0} steps/s",
            sim.t_s,
            sim.steps,
            sim.steps as f64 / self.wall_s().max(1e-9)
        ));
    }
}

/// A run's output folder and the stream to its sinks, with what the
/// outputs need from the scene: its material names, its collision analysis
/// and contact watch (collision scenes only).
struct Outputs<'a> {
    s: &'a Scenario,
    materials: &'a [Material],
    opts: &'a RunOptions,
    threads: usize,
    n_out: usize,
    /// Snapshots at every output (asked for, or the scene's setting).
    snapshots: bool,
    recording: Option<RecordOptions>,
    /// What run.json says of the outputs, whatever the run's status.
    outputs_json: serde_json::Value,
    names: Vec<String>,
    has_damage: bool,
    analysis: Option<CollisionAnalysis>,
    impact: ImpactWatch,
    stream: Stream,
    /// The checkpoint of the newest output, written once the sinks have
    /// made its frame durable.
    pending: Option<(usize, Vec<u8>)>,
    /// The fragments of the newest output (for outcome.json).
    last_fragments: Option<Found>,
}

impl<'a> Outputs<'a> {
    fn new<const D: usize, M: Model<D>>(
        s: &'a Scenario,
        materials: &'a [Material],
        opts: &'a RunOptions,
        threads: usize,
        sim: &Simulation<'_, D, M>,
        n_out: usize,
    ) -> Self {
        let snapshots = opts.snapshots || s.time.snapshots;
        let recording = recording_for(s, opts, n_out);
        let outputs_json = json!({ "snapshots": snapshots, "recording": recording.as_ref().map(|r| json!({
            "rrd": match &r.target { Target::File(p) => Some(p.clone()), Target::Connect(_) => None },
            "particles_every": r.particles_every, "recording_id": r.recording_id })) });
        Self {
            s,
            materials,
            opts,
            threads,
            n_out,
            snapshots,
            recording,
            outputs_json,
            names: materials.iter().map(|m| m.name.clone()).collect(),
            has_damage: sim.state.fields.mean_damage().is_some(),
            analysis: CollisionAnalysis::new(s, materials, &sim.state),
            impact: ImpactWatch::default(),
            stream: Stream::new(),
            pending: None,
            last_fragments: None,
        }
    }

    fn dir(&self) -> &Path {
        &self.opts.out_dir
    }

    /// Writes `name` in the output folder, whole or not at all.
    fn write(&self, name: &str, bytes: &[u8]) -> Result<(), RunError> {
        write_atomic(&self.dir().join(name), bytes).map_err(|source| self.io_err(source))
    }

    fn io_err(&self, source: std::io::Error) -> RunError {
        RunError::Output {
            path: self.dir().to_path_buf(),
            source,
        }
    }

    fn write_run_json(&self, status: &str, extra: serde_json::Value) -> Result<(), RunError> {
        let mut v = self.outputs_json.clone();
        if let (Some(o), serde_json::Value::Object(e)) = (v.as_object_mut(), extra) {
            o.extend(e);
        }
        let bytes = run_json(self.s, self.materials, self.opts, self.threads, status, v);
        self.write("run.json", &bytes)
    }

    /// Puts the checkpoint's state into `sim` and the contact watch; the
    /// index of the output it was taken at.
    fn restore<const D: usize, M: Model<D>>(
        &mut self,
        sim: &mut Simulation<'_, D, M>,
        bytes: &[u8],
    ) -> Result<usize, RunError> {
        let progress =
            crate::checkpoint::decode(bytes, &mut sim.state, &mut sim.rates).map_err(|e| {
                RunError::Resume {
                    dir: self.dir().to_path_buf(),
                    message: format!("checkpoint.bin: {e}"),
                }
            })?;
        sim.restore_progress(&progress);
        self.impact = ImpactWatch::from_array(progress.impact);
        let k = progress.output_index as usize;
        if self.snapshots {
            self.warn_missing_snapshots(k);
        }
        Ok(k)
    }

    /// Says which of the snapshots up to output `k` are gone: a resume goes
    /// on without them (they are not needed to continue), but `shatter
    /// plot` and readers of the series would meet the gap unwarned.
    fn warn_missing_snapshots(&self, k: usize) {
        let missing: Vec<usize> = (0..=k)
            .filter(|&i| !snapshot_path(self.dir(), i).is_file())
            .collect();
        if let (Some(first), Some(last)) = (missing.first(), missing.last()) {
            tracing::warn!(
                "{} of the {} snapshots before the checkpoint are missing (the first {}, the last {}); the run goes on without them",
                missing.len(),
                k + 1,
                snapshot_path(self.dir(), *first).display(),
                snapshot_path(self.dir(), *last).display(),
            );
        }
    }

    /// summary.csv (created, or continued after output `resumed_at`),
    /// snapshots, the recording and a viewer's slot.
    fn open_sinks<const D: usize, M: Model<D>>(
        &mut self,
        sim: &Simulation<'_, D, M>,
        resumed_at: Option<usize>,
    ) -> Result<(), RunError> {
        let summary_path = self.dir().join("summary.csv");
        let summary = match resumed_at {
            Some(k) => SummarySink::resume(&summary_path, k + 1),
            None => SummarySink::create(&summary_path, self.analysis.is_some(), self.has_damage),
        }
        .map_err(|source| self.io_err(source))?;
        self.stream.add_sink(summary);
        self.stream.add_sink(SnapshotSink::new(
            self.dir(),
            self.names.clone(),
            self.snapshots,
        ));
        let info = RunInfo {
            model: sim.model.name(),
            dimension: D,
            material_names: self.names.clone(),
            smoothing_length_m: sim.h_m,
            t_end_s: self.s.time.t_end_s,
        };
        if let Some(r) = &self.recording {
            add_recorder(&mut self.stream, &info, r, resumed_at)?;
        }
        if let Some((slot, particles)) = &self.opts.latest {
            self.stream.add_latest(slot.clone(), *particles);
        }
        Ok(())
    }

    /// Watches for the first contact after a step.
    fn after_step<const D: usize, M: Model<D>>(&mut self, sim: &Simulation<'_, D, M>) {
        if let Some(a) = &self.analysis {
            self.impact
                .after_step(&sim.state, sim.neighbours(), sim.t_s, a.v_esc_mps);
        }
    }

    /// Output `k`: its contact check, fragments and frame; the previous
    /// output's checkpoint once its frame is durable; this one's held back.
    fn output<const D: usize, M: Model<D>>(
        &mut self,
        sim: &Simulation<'_, D, M>,
        k: usize,
    ) -> Result<(), RunError> {
        if let Some(a) = &self.analysis {
            self.impact
                .at_output(&sim.state, sim.neighbours(), sim.t_s, a.v_esc_mps);
        }
        let frag = fragments_of(sim, self.analysis.as_ref());
        let is_final = k == self.n_out;
        let particles = self.stream.wants_particles(k, is_final);
        let f = frame_of(
            sim,
            self.materials,
            self.analysis.as_ref(),
            k,
            is_final,
            &frag,
            particles,
            self.has_damage,
        );
        self.stream.publish(f).map_err(sink_err)?;
        self.commit()?;
        let progress = sim.progress(k as u64, self.impact.to_array());
        let bytes = crate::checkpoint::encode(&sim.state, &sim.rates, &progress);
        self.pending = Some((k, bytes));
        self.last_fragments = Some(frag);
        Ok(())
    }

    /// Writes the pending checkpoint once every sink has its frame.
    fn commit(&mut self) -> Result<(), RunError> {
        if let Some((k, bytes)) = self.pending.take() {
            self.stream.wait_done(k).map_err(sink_err)?;
            self.write("checkpoint.bin", &bytes)?;
        }
        Ok(())
    }

    /// A snapshot written outside the stream (the state of a failed run,
    /// or the final state of a resumed run that had already finished).
    fn write_snapshot<const D: usize, M: Model<D>>(
        &self,
        sim: &Simulation<'_, D, M>,
        index: usize,
    ) -> Result<PathBuf, RunError> {
        let path = snapshot_path(self.dir(), index);
        let frag = fragments_of(sim, self.analysis.as_ref());
        let f = particle_frame(sim, self.materials, &frag, self.has_damage);
        write_atomic(&path, snapshot_csv(&f, &self.names).as_bytes())
            .map_err(|source| self.io_err(source))?;
        Ok(path)
    }

    /// A step failed before output `k`: everything written so far is kept,
    /// the last good state is written as snapshot `k`, and run.json says
    /// why. The error to return (an output error if that writing failed).
    fn fail<const D: usize, M: Model<D>>(
        mut self,
        sim: &Simulation<'_, D, M>,
        k: usize,
        source: SimError,
        wall_s: f64,
    ) -> RunError {
        let written = (|| {
            self.commit()?;
            std::mem::take(&mut self.stream).close().map_err(sink_err)?;
            let snapshot = self.write_snapshot(sim, k)?;
            let extra = json!({ "error": source.to_string(), "steps": sim.steps,
                "t_s": sim.t_s, "wall_time_s": wall_s });
            self.write_run_json("failed", extra)?;
            Ok(snapshot)
        })();
        match written {
            Ok(snapshot) => RunError::Sim {
                source,
                snapshot: Some(snapshot),
            },
            Err(e) => e,
        }
    }

    /// The run reached its end: the last checkpoint, outcome.json and the
    /// finished run.json.
    fn finish<const D: usize, M: Model<D>>(
        mut self,
        sim: &Simulation<'_, D, M>,
        progress: Progress,
    ) -> Result<RunReport, RunError> {
        self.commit()?;
        std::mem::take(&mut self.stream).close().map_err(sink_err)?;
        let final_fragments = match self.last_fragments.take() {
            Some(f) => f,
            // A resumed run that had already finished writes its final
            // state again.
            None => {
                self.write_snapshot(sim, self.n_out)?;
                fragments_of(sim, self.analysis.as_ref())
            }
        };
        if let (Some(a), Some((_, frags))) = (&self.analysis, &final_fragments) {
            self.write(
                "outcome.json",
                &a.outcome_json(&self.impact, frags, self.materials),
            )?;
        }
        let wall = progress.wall_s();
        let extra = json!({ "steps": sim.steps, "derivative_evaluations": sim.evaluations,
            "rejected_steps": sim.rejected_steps, "wall_time_s": wall, "t_s": sim.t_s,
            "n_particles": sim.state.len(),
            // Cost counters of this process (a resumed run counts from its resume).
            "tree_evaluations": sim.tree_evaluations(), "neighbour_rebuilds": sim.neighbour_rebuilds(),
            "step_limiters": progress.limiters });
        self.write_run_json("finished", extra)?;
        tracing::info!(steps = sim.steps, wall_s = wall, "run finished");
        Ok(RunReport {
            steps: sim.steps,
            evaluations: sim.evaluations,
            wall_time_s: wall,
            smoothing_length_m: sim.h_m,
            n_particles: sim.state.len(),
            final_snapshot: snapshot_path(self.dir(), self.n_out),
        })
    }
}

fn sink_err(source: SinkError) -> RunError {
    RunError::Sink { source }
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

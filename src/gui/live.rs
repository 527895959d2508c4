//! A simulation on a background thread for the workbench: it steps while
//! playing, publishes a frame (with particles) every `frame_dt_s` of
//! simulated time to a lossy [`Latest`] slot for the viewports, and hands
//! every frame to a recorder when one is attached (lossless: the solver
//! waits for it). The UI never waits for the solver.

use crate::material::Material;
use crate::model::Model;
use crate::outcome::{ImpactRecord, detect_impact};
use crate::particles::Fields as _;
use crate::run::aim::AimTry;
use crate::run::aimed_simulation;
use crate::run::analysis::CollisionAnalysis;
use crate::run::outputs::{fragments_of, frame_of};
use crate::scenario::collision::Aim;
use crate::scenario::{ModelKind, Scenario};
use crate::stream::{Frame, Latest, Sink};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Instant;

/// Commands from the UI.
pub enum Command {
    Play(bool),
    /// Advance by one frame while paused.
    Step,
    /// Simulated seconds per wall second (None: as fast as possible).
    Speed(Option<f64>),
    /// Start (Some) or stop (None) recording every frame.
    Record(Option<Box<dyn Sink>>),
    Stop,
}

/// What the UI shows of a run besides its frames.
#[derive(Clone, Debug, Default)]
pub struct Status {
    pub t_s: f64,
    pub steps: u64,
    pub steps_per_s: f64,
    pub impact: Option<ImpactRecord>,
    pub error: Option<String>,
    pub finished: bool,
    pub recording: bool,
    /// The shooting aim's progress; `None` for a scene without one.
    pub aim: Option<AimStatus>,
}

/// The shooting aim (`impact.aim = "shoot"`) as the workbench shows it.
#[derive(Clone, Debug, Default)]
pub struct AimStatus {
    /// Tries ended so far (approaches, and aims refused as fly-bys).
    pub tries: usize,
    /// `None` while aiming (no frame yet); then whether the start chosen
    /// meets the tolerances, or is only the closest try (near grazing).
    pub converged: Option<bool>,
    pub tolerance_deg: f64,
    pub tolerance_speed: f64,
}

impl Status {
    /// Whether the run is still running its shooting aim's approaches.
    pub fn aiming(&self) -> bool {
        self.aim.as_ref().is_some_and(|a| a.converged.is_none())
    }
}

pub struct LiveRun {
    pub model: ModelKind,
    pub latest: Latest,
    pub status: Arc<Mutex<Status>>,
    commands: Sender<Command>,
    /// Set when the run is dropped: the solver stops within one step, so a
    /// restart waits at most one step of the old run.
    stop: Arc<AtomicBool>,
    handle: Option<JoinHandle<()>>,
}

impl LiveRun {
    /// Starts `s` (already validated) in `model` on its own thread, paused
    /// unless `playing`.
    pub fn start(
        s: Scenario,
        materials: Vec<Material>,
        model: ModelKind,
        frame_dt_s: f64,
        playing: bool,
        threads: usize,
    ) -> Self {
        let latest = Latest::default();
        let status = Arc::new(Mutex::new(Status::default()));
        let (tx, rx) = channel();
        let stop = Arc::new(AtomicBool::new(false));
        let (l2, st2, stop2) = (latest.clone(), Arc::clone(&status), Arc::clone(&stop));
        let handle = std::thread::Builder::new()
            .name(format!("solver {model:?}"))
            .spawn(move || {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build();
                let result = match pool {
                    Ok(pool) => pool.install(|| {
                        // The receiver is not Sync: the solver thread owns it.
                        let rx = std::sync::Mutex::new(rx);
                        let rx = &*rx.lock().unwrap_or_else(|e| e.into_inner());
                        let link = Link {
                            frame_dt_s,
                            playing,
                            commands: rx,
                            latest: &l2,
                            status: &st2,
                            stop: &stop2,
                        };
                        let (s, m, hydro) = (&s, &materials, s.hydro_model());
                        match (s.run.dimension, model) {
                            (1, ModelKind::Hydro) => drive::<1, _>(s, m, hydro, &link),
                            (2, ModelKind::Hydro) => drive::<2, _>(s, m, hydro, &link),
                            (3, ModelKind::Hydro) => drive::<3, _>(s, m, hydro, &link),
                            (1, ModelKind::Solid) => drive::<1, _>(s, m, s.solid_model(m), &link),
                            (2, ModelKind::Solid) => drive::<2, _>(s, m, s.solid_model(m), &link),
                            (3, ModelKind::Solid) => drive::<3, _>(s, m, s.solid_model(m), &link),
                            (d, _) => Err(format!("dimension {d}")),
                        }
                    }),
                    Err(e) => Err(crate::error_chain(&e)),
                };
                if let (Err(e), Ok(mut st)) = (result, st2.lock()) {
                    st.error = Some(e);
                }
            })
            .ok();
        Self {
            model,
            latest,
            status,
            commands: tx,
            stop,
            handle,
        }
    }

    pub fn send(&self, c: Command) {
        let _ = self.commands.send(c);
    }

    pub fn status(&self) -> Status {
        self.status.lock().map(|s| s.clone()).unwrap_or_default()
    }
}

impl Drop for LiveRun {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        let _ = self.commands.send(Command::Stop);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// What connects a solver thread to the UI.
struct Link<'a> {
    frame_dt_s: f64,
    playing: bool,
    commands: &'a Receiver<Command>,
    latest: &'a Latest,
    status: &'a Mutex<Status>,
    stop: &'a AtomicBool,
}

fn drive<const D: usize, M: Model<D>>(
    s: &Scenario,
    materials: &[Material],
    model: M,
    link: &Link<'_>,
) -> Result<(), String> {
    let &Link {
        frame_dt_s,
        mut playing,
        commands: rx,
        latest,
        status,
        stop,
    } = link;
    // A shooting aim runs its approaches here, before the first frame.
    if let (Some(_), Ok(mut st)) = (
        s.impact.as_ref().filter(|i| i.aim == Some(Aim::Shoot)),
        status.lock(),
    ) {
        st.aim = Some(AimStatus::default());
    }
    let cancelled = || stop.load(Ordering::Relaxed);
    let on_try = |tries: &[AimTry]| {
        if let Ok(mut st) = status.lock()
            && let Some(a) = &mut st.aim
        {
            a.tries = tries.len();
        }
    };
    let (mut sim, report) = aimed_simulation::<D, M>(
        s,
        materials,
        model,
        &s.run.name,
        frame_dt_s,
        &cancelled,
        &on_try,
    )
    .map_err(|e| crate::error_chain(&e))?;
    if let Ok(mut st) = status.lock() {
        st.aim = report.map(|r| AimStatus {
            tries: r.tries.len(),
            converged: Some(r.converged),
            tolerance_deg: r.tolerance_deg,
            tolerance_speed: r.tolerance_speed,
        });
    }
    let analysis = CollisionAnalysis::new(s, materials, &sim.state);
    let has_damage = sim.state.fields.mean_damage().is_some();
    let mut impact = None;
    let mut recorder: Option<Box<dyn Sink>> = None;
    let mut speed: Option<f64> = None;
    let mut index = 0;
    let publish = |sim: &crate::sim::Simulation<'_, D, M>,
                   index: usize,
                   recorder: &mut Option<Box<dyn Sink>>|
     -> Result<Arc<Frame>, String> {
        let frag = fragments_of(sim, analysis.as_ref());
        let f = Arc::new(frame_of(
            sim,
            materials,
            analysis.as_ref(),
            index,
            false,
            &frag,
            true,
            has_damage,
        ));
        if let Some(r) = recorder {
            r.frame(&f).map_err(|e| crate::error_chain(&e))?;
        }
        latest.put(Arc::clone(&f));
        Ok(f)
    };
    publish(&sim, 0, &mut recorder)?;
    let start = Instant::now();
    let mut wall_anchor = (Instant::now(), 0.0_f64);
    loop {
        // Commands: wait for one while paused, drain them while playing.
        let mut step_once = false;
        let next = if playing {
            rx.try_recv().ok()
        } else {
            rx.recv().ok().or(Some(Command::Stop))
        };
        let mut pending = next;
        while let Some(c) = pending.take() {
            match c {
                Command::Play(p) => {
                    playing = p;
                    wall_anchor = (Instant::now(), sim.t_s);
                }
                Command::Step => step_once = true,
                Command::Speed(v) => {
                    speed = v;
                    wall_anchor = (Instant::now(), sim.t_s);
                }
                Command::Record(r) => {
                    if let Some(mut old) = recorder.take() {
                        old.finish().map_err(|e| crate::error_chain(&e))?;
                    }
                    recorder = r;
                    if let Ok(mut st) = status.lock() {
                        st.recording = recorder.is_some();
                    }
                }
                Command::Stop => {
                    if let Some(mut r) = recorder.take() {
                        r.finish().map_err(|e| crate::error_chain(&e))?;
                    }
                    return Ok(());
                }
            }
            pending = rx.try_recv().ok();
        }
        if !(playing || step_once) {
            continue;
        }
        if sim.t_s >= s.time.t_end_s {
            if let Ok(mut st) = status.lock() {
                st.finished = true;
            }
            playing = false;
            continue;
        }
        // Throttle to the chosen simulation speed.
        if let (Some(v), true) = (speed, playing) {
            let ahead_s = (sim.t_s - wall_anchor.1) / v - wall_anchor.0.elapsed().as_secs_f64();
            if ahead_s > 0.0 {
                std::thread::sleep(std::time::Duration::from_secs_f64(ahead_s.min(0.05)));
                continue;
            }
        }
        let t_next = ((index + 1) as f64 * frame_dt_s).min(s.time.t_end_s);
        while sim.t_s < t_next {
            if stop.load(Ordering::Relaxed) {
                if let Some(mut r) = recorder.take() {
                    r.finish().map_err(|e| crate::error_chain(&e))?;
                }
                return Ok(());
            }
            sim.step_toward(t_next)
                .map_err(|e| crate::error_chain(&e))?;
            if let (Some(a), None) = (&analysis, &impact) {
                impact = detect_impact(&sim.state, sim.neighbours(), sim.t_s, a.v_esc_mps);
            }
        }
        index += 1;
        publish(&sim, index, &mut recorder)?;
        if let Ok(mut st) = status.lock() {
            st.t_s = sim.t_s;
            st.steps = sim.steps;
            st.steps_per_s = sim.steps as f64 / start.elapsed().as_secs_f64().max(1e-9);
            st.impact = impact;
        }
    }
}

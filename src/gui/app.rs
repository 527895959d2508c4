//! The workbench: hydro (left) and solid (right) runs of one scene side by
//! side, with the scene's controls, linked cameras, colour modes, live plots
//! and recording.

mod controls;
mod plots;
mod view;

pub use view::{hover_text, pick};

use super::colour::{ColorMode, ColorRange};
use super::live::{Command, LiveRun, Status};
use super::presets::{GRID_B0_KM, GRID_V0_MPS, PRESETS, Preset, SceneKind, Settings};
use super::render::{Camera, Instance, ParticleRenderer};
use crate::material::Material;
use crate::scenario::{ModelKind, Scenario, parse_scenario};
use crate::stream::Frame;
use eframe::egui;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Options of the app itself (tests and screenshots use lock-step).
#[derive(Clone, Debug, Default)]
pub struct AppOptions {
    /// Start playing.
    pub playing: bool,
    /// Each UI frame waits (up to a few seconds) until every running model
    /// has published a new frame, so a fixed number of UI frames means a
    /// fixed simulated time.
    pub lockstep: bool,
    /// Worker threads per model.
    pub threads: usize,
    /// Where Record writes its `.rrd` (default: the working directory).
    pub record_dir: Option<std::path::PathBuf>,
    pub settings: Settings,
}

/// One plotted sample.
#[derive(Clone, Copy, Debug)]
struct Sample {
    t_min: f64,
    n_frag: f64,
    m: [f64; 3],
    water3: f64,
    damage: Option<f64>,
}

struct Side {
    model: ModelKind,
    run: Option<LiveRun>,
    /// The contact angle of the scenario the run was started with.
    started_angle_deg: Option<f64>,
    /// Why this model has no run (scene without it, or a set-up error).
    note: Option<String>,
    frame: Option<Arc<Frame>>,
    generation: u64,
    history: Vec<Sample>,
    view: Option<ViewCache>,
}

/// What a viewport drew last: the instances are rebuilt only when a new
/// solver frame, colour mode or colour range arrives, and the particles are
/// re-rendered only when those or the camera or the viewport size change, so
/// a UI frame between solver frames costs no `O(N)` work.
struct ViewCache {
    /// Restart count, frame generation, colour mode and range.
    key: (u64, u64, ColorMode, [u64; 2]),
    centers_km: Vec<[f32; 3]>,
    instances: Vec<Instance>,
    /// Camera, pixel size and texture of the last render.
    drawn: Option<(Camera, [u32; 2], egui::TextureId)>,
}

impl Side {
    fn new(model: ModelKind) -> Self {
        Self {
            model,
            run: None,
            started_angle_deg: None,
            note: None,
            frame: None,
            generation: 0,
            history: Vec::new(),
            view: None,
        }
    }

    fn name(&self) -> &'static str {
        match self.model {
            ModelKind::Hydro => "hydro",
            ModelKind::Solid => "solid",
        }
    }
}

pub struct Workbench {
    pub settings: Settings,
    /// The settings the runs were started with.
    pub applied: Settings,
    /// How often Apply (or Reset) restarted the runs.
    pub restarts: u64,
    pub playing: bool,
    pub color: ColorMode,
    pub camera: Camera,
    /// Simulated minutes per wall second (0: as fast as possible).
    pub speed_min_per_s: f64,
    options: AppOptions,
    sides: [Side; 2],
    renderer: Option<ParticleRenderer>,
    gpu_note: Option<String>,
    materials: Vec<String>,
    v_esc_mps: f64,
    /// The camera follows the particles until the user moves it
    /// (double-click follows again).
    follow: bool,
    /// The frame generations the camera was last fitted to.
    fitted_at: (u64, u64),
    ui_frames: std::collections::VecDeque<Instant>,
    recording: Option<std::path::PathBuf>,
    message: Option<String>,
}

impl Workbench {
    pub fn new(cc: &eframe::CreationContext<'_>, options: AppOptions) -> Self {
        let (renderer, gpu_note) = match &cc.wgpu_render_state {
            Some(rs) => (Some(ParticleRenderer::new(&rs.device, 2)), None),
            None => (
                None,
                Some("no GPU adapter: the viewports are off; headless commands (shatter run, shatter plot) work".to_string()),
            ),
        };
        let mut w = Self {
            settings: options.settings.clone(),
            applied: options.settings.clone(),
            restarts: 0,
            playing: options.playing,
            color: ColorMode::Material,
            camera: Camera::default(),
            speed_min_per_s: 0.0,
            sides: [Side::new(ModelKind::Hydro), Side::new(ModelKind::Solid)],
            renderer,
            gpu_note,
            materials: Vec::new(),
            v_esc_mps: f64::NAN,
            follow: true,
            fitted_at: (u64::MAX, u64::MAX),
            ui_frames: Default::default(),
            recording: None,
            message: None,
            options,
        };
        w.restart();
        w
    }

    pub fn preset(&self) -> &'static Preset {
        &PRESETS[self.settings.preset.min(PRESETS.len() - 1)]
    }

    /// The simulated time \[s\] of each model's newest frame (None: no run).
    pub fn times_s(&self) -> [Option<f64>; 2] {
        [0, 1].map(|k| self.sides[k].frame.as_ref().map(|f| f.summary.t_s))
    }

    /// The contact angle in the scenario each model's run was started with.
    pub fn started_angles_deg(&self) -> [Option<f64>; 2] {
        [0, 1].map(|k| self.sides[k].started_angle_deg)
    }

    /// The mutual escape speed the speed slider's m/s are shown with: that
    /// of the applied scene's bodies as their lattice builds them, the
    /// unit its runs aim and report `speed_vesc` in.
    pub fn escape_speed_mps(&self) -> f64 {
        self.v_esc_mps
    }

    pub fn statuses(&self) -> [Option<Status>; 2] {
        [0, 1].map(|k| self.sides[k].run.as_ref().map(LiveRun::status))
    }

    /// The scenario of the current settings for one model.
    pub fn scenario(&self, model: ModelKind) -> Result<(Scenario, Vec<Material>), String> {
        let p = self.preset();
        let st = &self.settings;
        let mut overrides = vec![format!(
            "run.model={:?}",
            match model {
                ModelKind::Hydro => "hydro",
                ModelKind::Solid => "solid",
            }
        )];
        let text = match p.kind {
            SceneKind::Collision => {
                if let Some(a) = st.accuracy {
                    overrides.push(format!("run.preset={a}"));
                }
                overrides.push(format!("setup.particles={}", st.particles));
                if st.grid_form {
                    overrides.push(format!("impact.v0_mps={:?}", GRID_V0_MPS[st.v0_index]));
                    overrides.push(format!("impact.b0_km={:?}", GRID_B0_KM[st.b0_index]));
                    include_str!("../../scenarios/maindl2015/demo.toml")
                } else {
                    overrides.push(format!("impact.angle_deg={:?}", st.angle_deg));
                    overrides.push(format!("impact.speed_vesc={:?}", st.speed_vesc));
                    include_str!("../../scenarios/maindl2015/live.toml")
                }
            }
            SceneKind::File { text, models } => {
                if !models.contains(&model) {
                    return Err(format!(
                        "{} has no {} model: {}",
                        p.name,
                        match model {
                            ModelKind::Hydro => "hydro",
                            ModelKind::Solid => "solid",
                        },
                        p.why_one_model
                    ));
                }
                text
            }
        };
        if model == ModelKind::Solid && !st.damage {
            overrides.push("solid.damage=false".into());
        }
        let (mut s, m) =
            parse_scenario(text, p.name, &overrides, None).map_err(|e| crate::error_chain(&e))?;
        if !st.gravity {
            s.gravity = None;
        }
        Ok((s, m))
    }

    /// Stops both runs and starts them again with the current settings.
    pub fn restart(&mut self) {
        let threads = if self.options.threads > 0 {
            self.options.threads
        } else {
            (std::thread::available_parallelism().map_or(2, |n| n.get()) / 2).max(1)
        };
        for side in &mut self.sides {
            side.run = None;
            side.started_angle_deg = None;
            side.frame = None;
            side.generation = 0;
            side.view = None;
            side.history.clear();
            side.note = None;
        }
        self.recording = None;
        self.follow = true;
        self.fitted_at = (u64::MAX, u64::MAX);
        for k in 0..2 {
            let model = self.sides[k].model;
            match self.scenario(model) {
                Ok((s, m)) => {
                    self.materials = m.iter().map(|x| x.name.clone()).collect();
                    if let Some(v) = escape_speed(&s, &m) {
                        self.v_esc_mps = v;
                    }
                    self.sides[k].started_angle_deg = s.impact.as_ref().and_then(|i| i.angle_deg);
                    let frame_dt = s.time.output_interval_s;
                    // In lock-step the UI steps the runs one frame at a time.
                    let free = self.playing && !self.options.lockstep;
                    let run = LiveRun::start(s, m, model, frame_dt, free, threads);
                    if self.speed_min_per_s > 0.0 {
                        run.send(Command::Speed(Some(self.speed_min_per_s * 60.0)));
                    }
                    self.sides[k].run = Some(run);
                }
                Err(e) => self.sides[k].note = Some(e),
            }
        }
        self.applied = self.settings.clone();
        self.restarts += 1;
    }

    fn send_all(&self, c: impl Fn() -> Command) {
        for side in &self.sides {
            if let Some(r) = &side.run {
                r.send(c());
            }
        }
    }

    pub fn set_playing(&mut self, playing: bool) {
        self.playing = playing;
        if !self.options.lockstep {
            self.send_all(|| Command::Play(playing));
        }
    }

    /// Takes the newest frames; in lock-step while playing, steps every run
    /// by one frame and waits for it, and in lock-step a run that has shown
    /// no frame yet is waited for too (its first frame, t = 0), so what a
    /// lock-step frame shows never depends on how fast a run started.
    fn poll(&mut self) {
        let deadline = Instant::now() + Duration::from_secs(60);
        let stepping = self.options.lockstep && self.playing;
        for side in &mut self.sides {
            let Some(run) = &side.run else { continue };
            // The first frame (t = 0) arrives without a step.
            if stepping && side.generation > 0 {
                run.send(Command::Step);
            }
            loop {
                let newest = run.latest.get();
                let st = run.status();
                let fresh = newest.as_ref().is_some_and(|(g, _)| *g > side.generation);
                let waiting = self.options.lockstep
                    && (self.playing || side.frame.is_none())
                    && !fresh
                    && st.error.is_none()
                    && !st.finished
                    && Instant::now() < deadline;
                if !waiting {
                    if let Some((g, f)) = newest.filter(|(g, _)| *g > side.generation) {
                        side.generation = g;
                        if let Some(fr) = &f.summary.fragments {
                            side.history.push(Sample {
                                t_min: f.summary.t_s / 60.0,
                                n_frag: fr.n_frag as f64,
                                m: fr.m_frac,
                                water3: fr.water3_frac,
                                damage: f.summary.mean_damage,
                            });
                        }
                        side.frame = Some(f);
                    }
                    break;
                }
                std::thread::sleep(Duration::from_millis(2));
            }
        }
    }

    fn start_recording(&mut self) {
        #[cfg(feature = "rerun")]
        {
            let secs = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs());
            let dir = self.options.record_dir.clone().unwrap_or_default();
            // A second recording in the same second gets its own name
            // rather than overwriting the first.
            let path = (1..)
                .map(|k| match k {
                    1 => dir.join(format!("shatter-{secs}.rrd")),
                    k => dir.join(format!("shatter-{secs}-{k}.rrd")),
                })
                .find(|p| !p.exists())
                .expect("an unused name");
            let rec = match rerun::RecordingStreamBuilder::new("shatter").save(&path) {
                Ok(r) => r,
                Err(e) => {
                    self.message = Some(format!("cannot record: {e}"));
                    return;
                }
            };
            // Both recorders first, so that a failure records neither run
            // and is not hidden by the message that recording started.
            let mut recorders = Vec::new();
            for side in &self.sides {
                let Some(run) = &side.run else { continue };
                let info = crate::stream::RunInfo {
                    model: side.name(),
                    dimension: 3,
                    material_names: self.materials.clone(),
                    smoothing_length_m: f64::NAN,
                    t_end_s: f64::NAN,
                };
                match crate::record::Recorder::with_stream(
                    rec.clone(),
                    path.display().to_string(),
                    &info,
                    1,
                ) {
                    Ok(r) => recorders.push((run, r)),
                    Err(e) => {
                        self.message = Some(format!(
                            "cannot record the {} run: {}",
                            side.name(),
                            crate::error_chain(&e)
                        ));
                        return;
                    }
                }
            }
            for (run, r) in recorders {
                run.send(Command::Record(Some(Box::new(r))));
            }
            self.message = Some(format!("recording both runs to {}", path.display()));
            self.recording = Some(path);
        }
        #[cfg(not(feature = "rerun"))]
        {
            self.message = Some("this build has no rerun support".into());
        }
    }

    fn stop_recording(&mut self) {
        self.send_all(|| Command::Record(None));
        if let Some(p) = self.recording.take() {
            self.message = Some(format!("recording written to {}", p.display()));
        }
    }
}

/// The escape speed of a collision scene's bodies [m/s], of the masses
/// their lattice gives them (what the set-up converts `speed_vesc` with).
fn escape_speed(s: &Scenario, m: &[Material]) -> Option<f64> {
    let crate::scenario::setup::Setup::Collision(c) = &s.setup else {
        return None;
    };
    Some(c.lattice_escape_speed_mps(&s.reference_density(m)))
}

impl eframe::App for Workbench {
    fn logic(&mut self, ctx: &egui::Context, _frame: &mut eframe::Frame) {
        self.poll();
        let now = Instant::now();
        self.ui_frames.push_back(now);
        while self.ui_frames.len() > 60 {
            self.ui_frames.pop_front();
        }
        if self.playing {
            ctx.request_repaint();
        } else {
            ctx.request_repaint_after(Duration::from_millis(250));
        }
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let range = ColorRange::over(&[self.sides[0].frame.clone(), self.sides[1].frame.clone()]);
        let generations = (self.sides[0].generation, self.sides[1].generation);
        if self.follow && generations != self.fitted_at {
            self.fitted_at = generations;
            // One camera for both views, fitted to the particles of both.
            let all: Vec<[f32; 3]> = self
                .sides
                .iter()
                .filter_map(|s| s.frame.as_ref()?.particles.as_ref())
                .flat_map(|p| p.pos_m.iter().map(|x| x.map(|c| (c / 1e3) as f32)))
                .collect();
            self.camera.fit(&all);
        }
        egui::Panel::top("top").show(ui, |ui| {
            ui.horizontal(|ui| {
                ui.heading("shatter workbench");
                ui.label(format!(
                    "{}: hydro (left) and solid (right)",
                    self.preset().name
                ));
                ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                    ui.label(egui::RichText::new(self.overlay_text()).monospace());
                });
            });
            if let Some(note) = &self.gpu_note {
                ui.colored_label(egui::Color32::YELLOW, note);
            }
        });
        egui::Panel::left("controls")
            .resizable(true)
            .default_size(280.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| self.controls(ui));
            });
        egui::Panel::bottom("plots")
            .resizable(true)
            .default_size(230.0)
            .show(ui, |ui| {
                self.legend(ui, range);
                self.plots(ui);
            });
        egui::CentralPanel::default().show(ui, |ui| {
            ui.columns(2, |cols| {
                for (k, col) in cols.iter_mut().enumerate() {
                    self.viewport(col, k, frame, range);
                }
            });
        });
    }
}

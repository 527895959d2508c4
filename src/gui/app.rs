//! The workbench: hydro (left) and solid (right) runs of one scene side by
//! side, with the scene's controls, linked cameras, colour modes, live plots
//! and recording.

use super::live::{Command, LiveRun, Status};
use super::presets::{GRID_B0_KM, GRID_V0_MPS, PRESETS, Preset, SceneKind, Settings};
use super::render::{Camera, Instance, ParticleRenderer, linear};
use crate::material::Material;
use crate::scenario::{ModelKind, Scenario, parse_scenario};
use crate::stream::{Frame, ParticleFrame};
use eframe::egui;
use std::sync::Arc;
use std::time::{Duration, Instant};

/// How particles are coloured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorMode {
    Material,
    Damage,
    Fragment,
    Body,
    Density,
    Pressure,
    Speed,
}

impl ColorMode {
    pub const ALL: [ColorMode; 7] = [
        Self::Material,
        Self::Damage,
        Self::Fragment,
        Self::Body,
        Self::Density,
        Self::Pressure,
        Self::Speed,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Self::Material => "material",
            Self::Damage => "damage",
            Self::Fragment => "fragment",
            Self::Body => "body of origin",
            Self::Density => "density [kg/m^3]",
            Self::Pressure => "pressure [Pa]",
            Self::Speed => "speed [m/s]",
        }
    }
}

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

/// The plotted values of a sample: (legend suffix, value) per line.
type SeriesOf = dyn Fn(&Sample) -> Vec<(&'static str, Option<f64>)>;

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

    /// The simulated time [s] of each model's newest frame (None: no run).
    pub fn times_s(&self) -> [Option<f64>; 2] {
        [0, 1].map(|k| self.sides[k].frame.as_ref().map(|f| f.summary.t_s))
    }

    /// The contact angle in the scenario each model's run was started with.
    pub fn started_angles_deg(&self) -> [Option<f64>; 2] {
        [0, 1].map(|k| self.sides[k].started_angle_deg)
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
            parse_scenario(text, p.name, &overrides, None).map_err(|e| e.to_string())?;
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
            let name = format!(
                "shatter-{}.rrd",
                std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map_or(0, |d| d.as_secs())
            );
            let path = match &self.options.record_dir {
                Some(d) => d.join(name),
                None => std::path::PathBuf::from(name),
            };
            let rec = match rerun::RecordingStreamBuilder::new("shatter").save(&path) {
                Ok(r) => r,
                Err(e) => {
                    self.message = Some(format!("cannot record: {e}"));
                    return;
                }
            };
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
                    Ok(r) => run.send(Command::Record(Some(Box::new(r)))),
                    Err(e) => self.message = Some(e.to_string()),
                }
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

    fn controls(&mut self, ui: &mut egui::Ui) {
        ui.heading("Scene");
        let names: Vec<&str> = PRESETS.iter().map(|p| p.name).collect();
        let before = self.settings.preset;
        egui::ComboBox::from_label("Preset")
            .selected_text(names[self.settings.preset])
            .show_ui(ui, |ui| {
                for (k, n) in names.iter().enumerate() {
                    ui.selectable_value(&mut self.settings.preset, k, *n);
                }
            });
        let p = self.preset();
        // Choosing a preset puts its values into the controls; Apply runs it.
        if self.settings.preset != before
            && let Some(apply) = p.settings
        {
            apply(&mut self.settings);
        }
        ui.label(egui::RichText::new(p.explanation).small());
        ui.separator();
        if matches!(p.kind, SceneKind::Collision) {
            ui.radio_value(
                &mut self.settings.grid_form,
                false,
                "At contact (angle, speed)",
            );
            ui.radio_value(
                &mut self.settings.grid_form,
                true,
                "The paper's grid (v0, b0)",
            );
            if self.settings.grid_form {
                egui::ComboBox::from_label("v0 [m/s]")
                    .selected_text(format!("{}", GRID_V0_MPS[self.settings.v0_index]))
                    .show_ui(ui, |ui| {
                        for (k, v) in GRID_V0_MPS.iter().enumerate() {
                            ui.selectable_value(&mut self.settings.v0_index, k, format!("{v}"));
                        }
                    });
                egui::ComboBox::from_label("b0 [km]")
                    .selected_text(format!("{}", GRID_B0_KM[self.settings.b0_index]))
                    .show_ui(ui, |ui| {
                        for (k, v) in GRID_B0_KM.iter().enumerate() {
                            ui.selectable_value(&mut self.settings.b0_index, k, format!("{v}"));
                        }
                    });
            } else {
                ui.add(
                    egui::Slider::new(&mut self.settings.angle_deg, 0.0..=90.0)
                        .step_by(1.0)
                        .text("Impact angle [deg]"),
                );
                ui.add(
                    egui::Slider::new(&mut self.settings.speed_vesc, 0.5..=10.0)
                        .step_by(0.05)
                        .text("Impact speed [v_esc]"),
                );
                ui.label(format!(
                    "= {:.0} m/s (v_esc = {:.0} m/s)",
                    self.settings.speed_vesc * self.v_esc_mps,
                    self.v_esc_mps
                ));
            }
            ui.add(
                egui::Slider::new(&mut self.settings.particles, 300..=20000)
                    .logarithmic(true)
                    .text("Particles"),
            );
            let before = self.settings.accuracy;
            egui::ComboBox::from_label("Accuracy")
                .selected_text(before.unwrap_or("scene"))
                .show_ui(ui, |ui| {
                    ui.selectable_value(&mut self.settings.accuracy, None, "scene");
                    for (name, _) in crate::scenario::PRESETS {
                        ui.selectable_value(&mut self.settings.accuracy, Some(*name), *name);
                    }
                })
                .response
                .on_hover_text(
                    "Tree opening angle, gravity sub-steps and particle count chosen from the speed-against-error measurements (docs/speed-vs-error.md)",
                );
            if self.settings.accuracy != before
                && let Some(n) = self
                    .settings
                    .accuracy
                    .and_then(crate::scenario::preset)
                    .and_then(|v| v.iter().find(|(k, _)| *k == "setup.particles"))
                    .and_then(|(_, n)| n.parse().ok())
            {
                self.settings.particles = n;
            }
        }
        ui.checkbox(&mut self.settings.gravity, "Self-gravity");
        ui.checkbox(&mut self.settings.damage, "Damage (solid)");
        let changed = self.settings != self.applied;
        if ui
            .add_enabled(
                true,
                egui::Button::new(if changed {
                    "Apply (restart both)"
                } else {
                    "Apply"
                }),
            )
            .clicked()
        {
            self.restart();
        }
        ui.separator();
        ui.heading("Run");
        ui.horizontal(|ui| {
            let label = if self.playing { "Pause" } else { "Play" };
            if ui.button(label).clicked() {
                self.set_playing(!self.playing);
            }
            if ui
                .add_enabled(!self.playing, egui::Button::new("Step"))
                .clicked()
            {
                self.send_all(|| Command::Step);
            }
            if ui.button("Reset").clicked() {
                self.settings = self.applied.clone();
                self.restart();
            }
        });
        let before = self.speed_min_per_s;
        ui.add(
            egui::Slider::new(&mut self.speed_min_per_s, 0.0..=60.0)
                .text("Speed [sim min/s], 0 = max"),
        );
        if self.speed_min_per_s != before {
            let v = (self.speed_min_per_s > 0.0).then_some(self.speed_min_per_s * 60.0);
            self.send_all(|| Command::Speed(v));
        }
        let rec_label = if self.recording.is_some() {
            "Stop recording"
        } else {
            "Record (.rrd)"
        };
        if ui.button(rec_label).clicked() {
            if self.recording.is_some() {
                self.stop_recording();
            } else {
                self.start_recording();
            }
        }
        if let Some(m) = &self.message {
            ui.label(egui::RichText::new(m).small());
        }
        ui.separator();
        ui.heading("View");
        egui::ComboBox::from_label("Colour by")
            .selected_text(self.color.label())
            .show_ui(ui, |ui| {
                for c in ColorMode::ALL {
                    ui.selectable_value(&mut self.color, c, c.label());
                }
            });
        ui.checkbox(
            &mut self.camera.xy,
            "xy projection (as the paper's figures)",
        );
        ui.label(egui::RichText::new("Drag: rotate; scroll: zoom; double-click: fit").small());
    }

    fn overlay_text(&self) -> String {
        let fps = if self.ui_frames.len() > 1 {
            let span = self
                .ui_frames
                .back()
                .unwrap()
                .duration_since(*self.ui_frames.front().unwrap());
            (self.ui_frames.len() - 1) as f64 / span.as_secs_f64().max(1e-9)
        } else {
            0.0
        };
        let mut s = format!("UI {fps:.0} fps");
        for (side, st) in self.sides.iter().zip(self.statuses()) {
            if let Some(st) = st {
                s.push_str(&format!(" | {} {:.0} steps/s", side.name(), st.steps_per_s));
            }
        }
        s
    }

    fn viewport(&mut self, ui: &mut egui::Ui, k: usize, frame: &eframe::Frame, range: ColorRange) {
        let side = &self.sides[k];
        let st = side.run.as_ref().map(LiveRun::status);
        let clock = match (&side.frame, &st) {
            (Some(f), Some(st)) => {
                let t = f.summary.t_s / 60.0;
                match st.impact {
                    Some(i) => format!("t = {t:.0} min, {:.0} min since impact", t - i.t_s / 60.0),
                    None => format!("t = {t:.0} min, before contact"),
                }
            }
            _ => String::new(),
        };
        ui.label(egui::RichText::new(format!("{}   {clock}", side.name())).strong());
        if let Some(note) = side
            .note
            .as_ref()
            .or(st.as_ref().and_then(|s| s.error.as_ref()))
        {
            ui.colored_label(egui::Color32::LIGHT_RED, note);
        }
        let size = ui.available_size() - egui::vec2(0.0, 4.0);
        let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click_and_drag());
        // Camera: drag rotates (3D) or pans (xy), scroll zooms, double-click fits.
        if response.dragged() {
            self.follow = false;
            let d = response.drag_delta();
            if self.camera.xy {
                let per_px = self.camera.distance_km / rect.height();
                self.camera.target_km[0] -= d.x * per_px;
                self.camera.target_km[1] += d.y * per_px;
            } else {
                self.camera.yaw += 0.01 * d.x;
                self.camera.pitch = (self.camera.pitch + 0.01 * d.y).clamp(-1.5, 1.5);
            }
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y);
            if scroll != 0.0 {
                self.follow = false;
                self.camera.distance_km *= (-0.002 * scroll).exp();
            }
        }
        let Some(f) = self.sides[k].frame.clone() else {
            ui.painter()
                .rect_filled(rect, 0.0, egui::Color32::from_gray(10));
            return;
        };
        let Some(p) = &f.particles else { return };
        if response.double_clicked() {
            self.follow = true;
            self.fitted_at = (u64::MAX, u64::MAX);
        }
        let (lo, hi) = range.of(self.color);
        let key = (
            self.restarts,
            self.sides[k].generation,
            self.color,
            [lo.to_bits(), hi.to_bits()],
        );
        let side = &mut self.sides[k];
        if side.view.as_ref().is_none_or(|v| v.key != key) {
            let centers_km: Vec<[f32; 3]> = p
                .pos_m
                .iter()
                .map(|x| x.map(|c| (c / 1e3) as f32))
                .collect();
            let instances = (0..p.len())
                .map(|i| Instance {
                    center_km: centers_km[i],
                    radius_km: (0.5e-3
                        * (p.mass_kg[i] / p.rho_kgm3[i]).powf(1.0 / p.dimension.max(1) as f64))
                        as f32,
                    color: linear(colour_of(self.color, p, i, &self.materials, range)),
                })
                .collect();
            side.view = Some(ViewCache {
                key,
                centers_km,
                instances,
                drawn: None,
            });
        }
        let Some(view) = side.view.as_mut() else {
            return;
        };
        match (&mut self.renderer, frame.wgpu_render_state()) {
            (Some(r), Some(rs)) => {
                let ppp = ui.ctx().pixels_per_point();
                let px = [(rect.width() * ppp) as u32, (rect.height() * ppp) as u32];
                let tex = match view.drawn {
                    Some((cam, size, tex)) if cam == self.camera && size == px => tex,
                    _ => {
                        let tex = r.draw(rs, k, px, &self.camera, &view.instances);
                        view.drawn = Some((self.camera, px, tex));
                        tex
                    }
                };
                ui.painter().image(
                    tex,
                    rect,
                    egui::Rect::from_min_max(egui::pos2(0.0, 0.0), egui::pos2(1.0, 1.0)),
                    egui::Color32::WHITE,
                );
            }
            _ => {
                ui.painter()
                    .rect_filled(rect, 0.0, egui::Color32::from_gray(10));
                if let Some(n) = &self.gpu_note {
                    ui.painter().text(
                        rect.center(),
                        egui::Align2::CENTER_CENTER,
                        n,
                        egui::FontId::proportional(14.0),
                        egui::Color32::WHITE,
                    );
                }
            }
        }
        // Hover: the nearest particle under the pointer, on the CPU.
        if let Some(pointer) = response.hover_pos() {
            let best = pick(&self.camera, rect, &view.centers_km, pointer);
            if let Some(i) = best {
                let text = hover_text(p, i, &self.materials);
                response.on_hover_text_at_pointer(text);
            }
        }
    }

    fn legend(&self, ui: &mut egui::Ui, range: ColorRange) {
        ui.horizontal(|ui| {
            ui.label(format!("Colour: {}", self.color.label()));
            match self.color {
                ColorMode::Material => {
                    for (k, m) in self.materials.iter().enumerate() {
                        swatch(ui, crate::plot::material_rgb(m, k));
                        ui.label(m.as_str());
                    }
                }
                ColorMode::Body => {
                    for (k, name) in ["projectile", "target"].iter().enumerate() {
                        swatch(ui, categorical(k as u32));
                        ui.label(*name);
                    }
                }
                ColorMode::Fragment => {
                    ui.label("fragment IDs, largest first (0 = largest)");
                }
                _ => {
                    let (lo, hi) = range.of(self.color);
                    ui.label(format!("{lo:.3e}"));
                    let (rect, _) =
                        ui.allocate_exact_size(egui::vec2(160.0, 12.0), egui::Sense::hover());
                    let n = 32;
                    for j in 0..n {
                        let x0 = rect.left() + rect.width() * j as f32 / n as f32;
                        let x1 = rect.left() + rect.width() * (j + 1) as f32 / n as f32;
                        let [r, g, b] = ramp(j as f64 / (n - 1) as f64);
                        ui.painter().rect_filled(
                            egui::Rect::from_min_max(
                                egui::pos2(x0, rect.top()),
                                egui::pos2(x1, rect.bottom()),
                            ),
                            0.0,
                            egui::Color32::from_rgb(r, g, b),
                        );
                    }
                    ui.label(format!("{hi:.3e}"));
                }
            }
        });
    }

    fn plots(&self, ui: &mut egui::Ui) {
        use egui_plot::{Legend, Line, Plot, PlotPoints};
        let width = (ui.available_width() / 4.0 - 8.0).max(120.0);
        // A fixed height: the panel sizes itself to its content, so a height
        // taken from the space left would feed back into the layout.
        let height = 190.0;
        ui.horizontal(|ui| {
            let charts: [(&str, &SeriesOf); 4] = [
                ("fragments (Fig. 4)", &|s| vec![("", Some(s.n_frag))]),
                ("m1, m2, m3 / M (Figs. 5/6)", &|s| {
                    vec![
                        (" m1", Some(s.m[0])),
                        (" m2", Some(s.m[1])),
                        (" m3", Some(s.m[2])),
                    ]
                }),
                ("water in m1..m3 (Fig. 11)", &|s| vec![("", Some(s.water3))]),
                ("mean damage (Fig. 2)", &|s| vec![("", s.damage)]),
            ];
            for (title, values) in charts {
                ui.vertical(|ui| {
                    ui.label(title);
                    Plot::new(title)
                        .include_y(0.0)
                        .include_y(if title.starts_with("fragments") {
                            2.0
                        } else {
                            1.0
                        })
                        .width(width)
                        .height(height - 20.0)
                        .legend(Legend::default())
                        .x_axis_label("t [min]")
                        .show(ui, |plot| {
                            for side in &self.sides {
                                let Some(first) = side.history.first() else {
                                    continue;
                                };
                                for (j, (suffix, _)) in values(first).iter().enumerate() {
                                    let pts: PlotPoints = side
                                        .history
                                        .iter()
                                        .filter_map(|s| values(s)[j].1.map(|v| [s.t_min, v]))
                                        .collect();
                                    let colour = match side.model {
                                        ModelKind::Hydro => egui::Color32::from_rgb(230, 126, 34),
                                        ModelKind::Solid => egui::Color32::from_rgb(52, 152, 219),
                                    };
                                    plot.line(
                                        Line::new(format!("{}{suffix}", side.name()), pts)
                                            .color(colour),
                                    );
                                }
                            }
                        });
                });
            }
        });
    }
}

/// A small square of a legend colour.
fn swatch(ui: &mut egui::Ui, [r, g, b]: [u8; 3]) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(12.0, 12.0), egui::Sense::hover());
    ui.painter()
        .rect_filled(rect, 2.0, egui::Color32::from_rgb(r, g, b));
}

/// The escape speed of a collision scene's bodies [m/s].
fn escape_speed(s: &Scenario, m: &[Material]) -> Option<f64> {
    let crate::scenario::setup::Setup::Collision(c) = &s.setup else {
        return None;
    };
    let rho = |name: &str| {
        s.materials
            .keys()
            .position(|k| k == name)
            .and_then(|i| m[i].eos.reference_density())
            .unwrap_or(f64::NAN)
    };
    let r = c.radii(
        rho(&c.projectile_material),
        rho(&c.core_material),
        rho(&c.shell_material),
    );
    Some(crate::outcome::escape_speed_mps(
        2.0 * c.mass_kg,
        r.projectile_m + r.target_m,
    ))
}

/// The state of particle `i` of a frame, as the viewport's hover shows it.
pub fn hover_text(p: &ParticleFrame, i: usize, materials: &[String]) -> String {
    let v = p.vel_mps[i];
    let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    let mut text = format!(
        "particle {}\n{} (body {})\nrho = {:.1} kg/m^3\np = {:.3e} Pa\nu = {:.3e} J/kg\n|v| = {:.1} m/s",
        p.id[i],
        materials
            .get(p.material[i] as usize)
            .map_or("?", String::as_str),
        p.body[i],
        p.rho_kgm3[i],
        p.p_pa[i],
        p.u_jkg[i],
        speed
    );
    if let Some(fr) = &p.fragment {
        text.push_str(&format!("\nfragment {}", fr[i]));
    }
    if let Some(d) = &p.damage {
        text.push_str(&format!("\ndamage {:.3}", d[i]));
    }
    text
}

/// The particle drawn under `pointer` in a viewport `rect` (within 8 points
/// of its centre, the front-most of several), from particle centres [km].
pub fn pick(
    camera: &Camera,
    rect: egui::Rect,
    centers_km: &[[f32; 3]],
    pointer: egui::Pos2,
) -> Option<usize> {
    let (vp, _, _) = camera.matrices(rect.width() / rect.height());
    let mut best: Option<(f32, usize)> = None;
    for (i, c) in centers_km.iter().enumerate() {
        let clip = vp * nalgebra::Vector4::new(c[0], c[1], c[2], 1.0);
        if clip.w <= 0.0 {
            continue;
        }
        let ndc = clip.xyz() / clip.w;
        let sx = rect.left() + (0.5 + 0.5 * ndc.x) * rect.width();
        let sy = rect.top() + (0.5 - 0.5 * ndc.y) * rect.height();
        let d2 = (sx - pointer.x).powi(2) + (sy - pointer.y).powi(2);
        if d2 < 64.0 && best.is_none_or(|(bz, _)| ndc.z < bz) {
            best = Some((ndc.z, i));
        }
    }
    best.map(|(_, i)| i)
}

/// Value ranges of the continuous colour modes over both viewports, so the
/// two models are coloured on one scale.
#[derive(Clone, Copy, Debug)]
struct ColorRange {
    rho: (f64, f64),
    p: (f64, f64),
    speed: (f64, f64),
}

impl ColorRange {
    fn of(&self, mode: ColorMode) -> (f64, f64) {
        match mode {
            ColorMode::Density => self.rho,
            ColorMode::Pressure => self.p,
            ColorMode::Speed => self.speed,
            _ => (0.0, 1.0),
        }
    }

    fn over(frames: &[Option<Arc<Frame>>]) -> Self {
        let mut r = Self {
            rho: (f64::MAX, f64::MIN),
            p: (f64::MAX, f64::MIN),
            speed: (f64::MAX, f64::MIN),
        };
        let widen = |range: &mut (f64, f64), v: f64| {
            if v.is_finite() {
                range.0 = range.0.min(v);
                range.1 = range.1.max(v);
            }
        };
        for p in frames.iter().flatten().filter_map(|f| f.particles.as_ref()) {
            for i in 0..p.len() {
                widen(&mut r.rho, p.rho_kgm3[i]);
                widen(&mut r.p, p.p_pa[i]);
                let v = p.vel_mps[i];
                widen(
                    &mut r.speed,
                    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
                );
            }
        }
        r
    }
}

fn categorical(k: u32) -> [u8; 3] {
    const P: [[u8; 3]; 8] = [
        [230, 126, 34],
        [52, 152, 219],
        [46, 204, 113],
        [155, 89, 182],
        [241, 196, 15],
        [26, 188, 156],
        [231, 76, 60],
        [149, 165, 166],
    ];
    P[(k as usize) % P.len()]
}

/// A perceptual dark-blue to yellow ramp (viridis-like) for t in [0, 1].
fn ramp(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [68.0, 1.0, 84.0],
        [59.0, 82.0, 139.0],
        [33.0, 145.0, 140.0],
        [94.0, 201.0, 98.0],
        [253.0, 231.0, 37.0],
    ];
    let t = t.clamp(0.0, 1.0) * 4.0;
    let k = (t.floor() as usize).min(3);
    let f = t - k as f64;
    let mix = |c: usize| (STOPS[k][c] + (STOPS[k + 1][c] - STOPS[k][c]) * f).round() as u8;
    [mix(0), mix(1), mix(2)]
}

fn colour_of(
    mode: ColorMode,
    p: &crate::stream::ParticleFrame,
    i: usize,
    materials: &[String],
    range: ColorRange,
) -> [u8; 3] {
    let scaled =
        |v: f64, (lo, hi): (f64, f64)| ramp(if hi > lo { (v - lo) / (hi - lo) } else { 0.5 });
    match mode {
        ColorMode::Material => {
            let m = p.material[i] as usize;
            crate::plot::material_rgb(materials.get(m).map_or("", String::as_str), m)
        }
        ColorMode::Damage => {
            let d = p.damage.as_ref().map_or(0.0, |d| d[i]);
            let lerp = |a: f64, b: f64| (a + (b - a) * d).round() as u8;
            [lerp(220.0, 120.0), lerp(220.0, 0.0), lerp(220.0, 0.0)]
        }
        ColorMode::Fragment => p
            .fragment
            .as_ref()
            .map_or([200, 200, 200], |f| categorical(f[i])),
        ColorMode::Body => categorical(u32::from(p.body[i])),
        ColorMode::Density => scaled(p.rho_kgm3[i], range.rho),
        ColorMode::Pressure => scaled(p.p_pa[i], range.p),
        ColorMode::Speed => {
            let v = p.vel_mps[i];
            scaled(
                (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt(),
                range.speed,
            )
        }
    }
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

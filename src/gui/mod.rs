//! The desktop workbench (feature `gui`): eframe/egui with a wgpu particle
//! renderer, hydro and solid runs of one scene side by side.
//!
//! `shatter gui` opens it in a window; `shatter gui --screenshot FILE.png`
//! renders it off-screen (no display needed, any wgpu adapter including
//! Mesa's software lavapipe) after a number of frames in lock-step with the
//! solvers, for docs and tests.

pub mod app;
mod colour;
pub mod live;
pub mod presets;
pub mod render;

pub use app::{AppOptions, Workbench};
pub use colour::ColorMode;
pub use presets::Settings;

use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum GuiError {
    #[error(
        "cannot open the workbench: {0}. Without a display or GPU use the headless commands: `shatter run` (with --rrd for a recording), `shatter plot`, `shatter gui --screenshot FILE.png`"
    )]
    Window(String),
    #[error(
        "no wgpu adapter for off-screen rendering ({0}); on Linux install Mesa's software renderer (apt-get install mesa-vulkan-drivers libvulkan1)"
    )]
    NoAdapter(String),
    #[error("cannot write {path}: {message}")]
    Write { path: String, message: String },
    #[error("unknown preset `{0}`; presets: {1}")]
    Preset(String, String),
}

/// The index of a preset by (case-insensitive) name.
pub fn preset_index(name: &str) -> Result<usize, GuiError> {
    presets::PRESETS
        .iter()
        .position(|p| {
            p.name.eq_ignore_ascii_case(name) || p.name.replace(' ', "-").eq_ignore_ascii_case(name)
        })
        .ok_or_else(|| {
            GuiError::Preset(
                name.into(),
                presets::PRESETS
                    .iter()
                    .map(|p| p.name.replace(' ', "-").to_lowercase())
                    .collect::<Vec<_>>()
                    .join(", "),
            )
        })
}

/// Applies a preset's values to settings.
pub fn settings_for(preset: usize) -> Settings {
    let mut s = Settings {
        preset,
        ..Settings::default()
    };
    if let Some(f) = presets::PRESETS[preset].settings {
        f(&mut s);
    }
    s
}

/// Opens the workbench in a window.
pub fn run_app(options: AppOptions) -> Result<(), GuiError> {
    let native = eframe::NativeOptions {
        viewport: eframe::egui::ViewportBuilder::default()
            .with_inner_size([1600.0, 1000.0])
            .with_title("shatter workbench"),
        renderer: eframe::Renderer::Wgpu,
        ..Default::default()
    };
    eframe::run_native(
        "shatter",
        native,
        Box::new(move |cc| Ok(Box::new(Workbench::new(cc, options)))),
    )
    .map_err(|e| GuiError::Window(e.to_string()))
}

/// Renders the workbench off-screen after `frames` UI frames (each in
/// lock-step with one solver frame) and writes it as PNG.
pub fn screenshot(
    path: &Path,
    options: AppOptions,
    frames: usize,
    size: [f32; 2],
) -> Result<(), GuiError> {
    let setup = egui_kittest::wgpu::default_wgpu_setup();
    let renderer = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        egui_kittest::wgpu::WgpuTestRenderer::from_setup(setup)
    }))
    .map_err(|e| GuiError::NoAdapter(panic_text(&e)))?;
    let mut harness = egui_kittest::Harness::builder()
        .with_size(eframe::egui::vec2(size[0], size[1]))
        .renderer(renderer)
        .build_eframe(|cc| {
            Workbench::new(
                cc,
                AppOptions {
                    lockstep: true,
                    ..options
                },
            )
        });
    for _ in 0..frames.max(1) {
        harness.step();
    }
    let image = harness.render().map_err(GuiError::NoAdapter)?;
    image.save(path).map_err(|e| GuiError::Write {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}

fn panic_text(e: &Box<dyn std::any::Any + Send>) -> String {
    e.downcast_ref::<String>()
        .cloned()
        .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_else(|| "adapter creation failed".into())
}

//! The workbench off-screen, for the GUI tests and the workbench bench
//! (which includes this file by path: a bench and a test crate share no
//! module otherwise).

use egui_kittest::Harness;
use shatter::gui::{AppOptions, Workbench};

/// The workbench in a window of `size` points, rendered with wgpu on
/// whatever adapter there is (Mesa's lavapipe in CI).
pub fn off_screen(size: [f32; 2], options: AppOptions) -> Harness<'static, Workbench> {
    Harness::builder()
        .with_size(size)
        .wgpu()
        .build_eframe(move |cc| Workbench::new(cc, options))
}

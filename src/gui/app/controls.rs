//! The control panel: the scene (preset, contact or grid parameters,
//! resolution, physics), the run (play, step, speed, record) and the view.

use super::Workbench;
use crate::gui::colour::ColorMode;
use crate::gui::live::Command;
use crate::gui::presets::{
    ANGLE_RANGE_DEG, GRID_B0_KM, GRID_V0_MPS, PARTICLES_RANGE, PRESETS, SPEED_RANGE_VESC, SceneKind,
};
use eframe::egui;

impl Workbench {
    pub(super) fn controls(&mut self, ui: &mut egui::Ui) {
        self.scene_controls(ui);
        ui.separator();
        self.run_controls(ui);
        ui.separator();
        self.view_controls(ui);
    }

    /// The scene: a preset, its parameters and Apply, which restarts both
    /// runs with them.
    fn scene_controls(&mut self, ui: &mut egui::Ui) {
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
            self.collision_controls(ui);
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
    }

    /// A collision's contact (sliders) or grid point (the paper's v0, b0),
    /// its resolution and accuracy preset.
    fn collision_controls(&mut self, ui: &mut egui::Ui) {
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
                egui::Slider::new(&mut self.settings.angle_deg, ANGLE_RANGE_DEG)
                    .step_by(1.0)
                    .text("Impact angle [deg]"),
            );
            ui.add(
                egui::Slider::new(&mut self.settings.speed_vesc, SPEED_RANGE_VESC)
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
            egui::Slider::new(&mut self.settings.particles, PARTICLES_RANGE)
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

    /// Play, pause, step, reset, speed and recording.
    fn run_controls(&mut self, ui: &mut egui::Ui) {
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
    }

    /// Colour mode and projection.
    fn view_controls(&mut self, ui: &mut egui::Ui) {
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
}

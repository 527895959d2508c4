//! The two viewports: each model's particles through the shared camera,
//! hover read-out of one particle, the colour legend and the frame rates.

use super::{ViewCache, Workbench};
use crate::gui::colour::{ColorMode, ColorRange, categorical, colour_of, ramp, swatch};
use crate::gui::live::{AimStatus, LiveRun};
use crate::gui::render::{Camera, Instance, linear};
use crate::outcome::ImpactRecord;
use crate::run::aim::MAX_TRIES;
use crate::stream::ParticleFrame;
use eframe::egui;

/// A viewport's clock: the run's time and, once its bodies have touched,
/// the time since and the conditions its run met at first contact (with
/// the contact sliders, theirs within the shooting aim's tolerances, or
/// near grazing its closest try; docs/validation.md).
fn clock_text(t_s: f64, impact: Option<&ImpactRecord>) -> String {
    let t = t_s / 60.0;
    match impact {
        Some(i) => format!(
            "t = {t:.0} min, {:.0} min since impact at {:.1} deg, {:.2} v_esc",
            t - i.t_s / 60.0,
            i.angle_deg,
            i.speed_vesc
        ),
        None => format!("t = {t:.0} min, before contact"),
    }
}

/// The clock while the shooting aim runs its approaches.
fn aiming_text(a: &AimStatus) -> String {
    format!(
        "aiming at the requested contact: approach {} of at most {MAX_TRIES}...",
        a.tries + 1
    )
}

/// Said under the clock when the shooting aim took its closest try, which
/// near grazing can miss the request by a degree or more (the clock shows
/// what the run met).
fn aim_miss_note(a: &AimStatus) -> Option<String> {
    (a.converged == Some(false)).then(|| {
        format!(
            "None of the shooting aim's {} tries met the request within {:.2} deg and \
             {:.2} % of the speed; the run starts from the closest (the clock shows what it \
             met). Near grazing the angle at first contact jumps with which surface \
             particles touch first.",
            a.tries,
            a.tolerance_deg,
            100.0 * a.tolerance_speed,
        )
    })
}

impl Workbench {
    pub(super) fn overlay_text(&self) -> String {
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

    pub(super) fn viewport(
        &mut self,
        ui: &mut egui::Ui,
        k: usize,
        frame: &eframe::Frame,
        range: ColorRange,
    ) {
        let side = &self.sides[k];
        let st = side.run.as_ref().map(LiveRun::status);
        let clock = match (&side.frame, &st) {
            (_, Some(st)) if st.aiming() => st.aim.as_ref().map(aiming_text).unwrap_or_default(),
            (Some(f), Some(st)) => clock_text(f.summary.t_s, st.impact.as_ref()),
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
        if let Some(note) = st
            .as_ref()
            .and_then(|s| s.aim.as_ref())
            .and_then(aim_miss_note)
        {
            ui.colored_label(egui::Color32::from_rgb(230, 180, 60), note);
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

    pub(super) fn legend(&self, ui: &mut egui::Ui, range: ColorRange) {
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
/// of its centre, the front-most of several), from particle centres \[km\].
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_clock_shows_the_contact_its_run_met() {
        assert_eq!(clock_text(1800.0, None), "t = 30 min, before contact");
        let i = ImpactRecord {
            t_s: 660.0,
            r_km: 1030.7,
            speed_mps: 771.1,
            speed_vesc: 1.5213,
            angle_deg: 44.76,
            b_km: 725.7,
        };
        assert_eq!(
            clock_text(1800.0, Some(&i)),
            "t = 30 min, 19 min since impact at 44.8 deg, 1.52 v_esc"
        );
    }

    /// While aiming the clock counts the approaches; afterwards only a
    /// start that is the closest try, not a met request, gets a note.
    #[test]
    fn the_shooting_aim_is_counted_and_a_missed_request_is_said() {
        let mut a = AimStatus {
            tries: 2,
            converged: None,
            tolerance_deg: 0.1,
            tolerance_speed: 1e-3,
        };
        assert_eq!(
            aiming_text(&a),
            "aiming at the requested contact: approach 3 of at most 10..."
        );
        assert_eq!(aim_miss_note(&a), None);
        a.converged = Some(true);
        assert_eq!(aim_miss_note(&a), None);
        a.converged = Some(false);
        a.tries = 10;
        let note = aim_miss_note(&a).unwrap();
        assert!(
            note.starts_with(
                "None of the shooting aim's 10 tries met the request within 0.10 deg and 0.10 %"
            ),
            "{note}"
        );
    }
}

//! Particle colours of the workbench's viewports and legends: by material,
//! damage, fragment, body of origin, or a continuous quantity on one scale
//! for both models.

use crate::stream::{Frame, ParticleFrame};
use eframe::egui;
use std::sync::Arc;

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

/// Value ranges of the continuous colour modes over both viewports, so the
/// two models are coloured on one scale.
#[derive(Clone, Copy, Debug)]
pub(super) struct ColorRange {
    rho: (f64, f64),
    p: (f64, f64),
    speed: (f64, f64),
}

impl ColorRange {
    pub(super) fn of(&self, mode: ColorMode) -> (f64, f64) {
        match mode {
            ColorMode::Density => self.rho,
            ColorMode::Pressure => self.p,
            ColorMode::Speed => self.speed,
            _ => (0.0, 1.0),
        }
    }

    pub(super) fn over(frames: &[Option<Arc<Frame>>]) -> Self {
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

/// One of eight distinct colours (fragments, bodies), cycling.
pub(super) fn categorical(k: u32) -> [u8; 3] {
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
pub(super) fn ramp(t: f64) -> [u8; 3] {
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

/// The colour of particle `i` in `mode`; continuous modes on `range`.
pub(super) fn colour_of(
    mode: ColorMode,
    p: &ParticleFrame,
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

/// A small square of a legend colour.
pub(super) fn swatch(ui: &mut egui::Ui, [r, g, b]: [u8; 3]) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(12.0, 12.0), egui::Sense::hover());
    ui.painter()
        .rect_filled(rect, 2.0, egui::Color32::from_rgb(r, g, b));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ramp_runs_through_its_stops_and_clamps_outside_zero_to_one() {
        assert_eq!(ramp(0.0), [68, 1, 84]);
        assert_eq!(ramp(0.5), [33, 145, 140]);
        assert_eq!(ramp(1.0), [253, 231, 37]);
        assert_eq!(ramp(-3.0), ramp(0.0));
        assert_eq!(ramp(7.0), ramp(1.0));
        // Halfway between the first two stops.
        assert_eq!(ramp(0.125), [64, 42, 112]);
    }

    #[test]
    fn categorical_colours_cycle_through_eight() {
        assert_ne!(categorical(0), categorical(1));
        assert_eq!(categorical(8), categorical(0));
        assert_eq!(categorical(13), categorical(5));
    }
}

//! `shatter gui`: the workbench, or its off-screen screenshot, with the
//! flags held to the sliders' ranges.

use crate::InputError;
#[cfg(feature = "gui")]
use crate::{check_file_target, emit};
#[cfg(feature = "gui")]
use shatter::quote::Num;
use std::path::PathBuf;

/// `v` when `range` holds it, else bad input naming the flag, the range and
/// where the range comes from.
#[cfg(feature = "gui")]
fn within<T: PartialOrd + Copy + Quoted>(
    flag: &str,
    range: &std::ops::RangeInclusive<T>,
    v: T,
    why: &str,
) -> anyhow::Result<T> {
    if range.contains(&v) {
        return Ok(v);
    }
    let [lo, hi, v] = [*range.start(), *range.end(), v].map(Quoted::quoted);
    Err(InputError(format!("{flag} must be in {lo} to {hi} ({why}), got {v}")).into())
}

/// A flag's value as a message quotes it ([`Num`] for real numbers).
#[cfg(feature = "gui")]
trait Quoted {
    fn quoted(self) -> String;
}

#[cfg(feature = "gui")]
impl Quoted for f64 {
    fn quoted(self) -> String {
        Num(self).to_string()
    }
}

#[cfg(feature = "gui")]
impl Quoted for f32 {
    fn quoted(self) -> String {
        Num(self).to_string()
    }
}

#[cfg(feature = "gui")]
impl Quoted for usize {
    fn quoted(self) -> String {
        self.to_string()
    }
}

/// Opens the workbench, or renders it off-screen to a PNG.
#[allow(clippy::too_many_arguments)]
pub(crate) fn gui(
    screenshot: Option<PathBuf>,
    frames: usize,
    preset: &str,
    angle_deg: Option<f64>,
    speed_vesc: Option<f64>,
    particles: Option<usize>,
    paused: bool,
    size: [f32; 2],
) -> anyhow::Result<()> {
    #[cfg(feature = "gui")]
    {
        use shatter::gui::presets::{ANGLE_RANGE_DEG, PARTICLES_RANGE, SPEED_RANGE_VESC};
        let index = shatter::gui::preset_index(preset)?;
        let p = &shatter::gui::presets::PRESETS[index];
        // A file scene runs as shipped: its controls would be ignored.
        if matches!(p.kind, shatter::gui::presets::SceneKind::File { .. }) {
            let given = [
                ("--angle-deg", angle_deg.is_some()),
                ("--speed-vesc", speed_vesc.is_some()),
                ("--particles", particles.is_some()),
            ];
            if let Some((flag, _)) = given.iter().find(|(_, g)| *g) {
                return Err(InputError(format!(
                    "{flag} sets the collision presets; `{preset}` runs its scene ({}) as shipped",
                    p.name
                ))
                .into());
            }
        }
        let mut settings = shatter::gui::settings_for(index);
        // The sliders' ranges (a slider pulls a value into its range), and
        // wgpu's guaranteed texture size (beyond it, or at 0, the off-screen
        // render panicked in wgpu's validation).
        let slider = "the slider's range";
        if let Some(a) = angle_deg {
            settings.angle_deg = within("--angle-deg", &ANGLE_RANGE_DEG, a, slider)?;
            settings.grid_form = false;
        }
        if let Some(v) = speed_vesc {
            settings.speed_vesc = within("--speed-vesc", &SPEED_RANGE_VESC, v, slider)?;
            settings.grid_form = false;
        }
        if let Some(n) = particles {
            settings.particles = within("--particles", &PARTICLES_RANGE, n, slider)?;
        }
        let texture = "wgpu's guaranteed texture size, in points";
        within("--width", &(1.0..=8192.0), size[0], texture)?;
        within("--height", &(1.0..=8192.0), size[1], texture)?;
        let options = shatter::gui::AppOptions {
            playing: !paused,
            lockstep: false,
            threads: 0,
            record_dir: None,
            settings,
        };
        match screenshot {
            Some(path) => {
                // Checked before the render (seconds on a software adapter),
                // not by the PNG encoder after it.
                if !path
                    .extension()
                    .is_some_and(|e| e.eq_ignore_ascii_case("png"))
                {
                    return Err(InputError(format!(
                        "--screenshot {}: the picture is a PNG; give a name ending in .png",
                        path.display()
                    ))
                    .into());
                }
                check_file_target("--screenshot", &path)?;
                shatter::gui::screenshot(&path, options, frames, size)?;
                say!("{}", path.display())?;
            }
            None => shatter::gui::run_app(options)?,
        }
        Ok(())
    }
    #[cfg(not(feature = "gui"))]
    {
        let _ = (
            screenshot, frames, preset, angle_deg, speed_vesc, particles, paused, size,
        );
        Err(InputError(
            "this build of shatter has no workbench (build with the `gui` feature); headless: shatter run, shatter plot".into(),
        )
        .into())
    }
}

/// Whether `e` is bad input to the workbench (an unknown preset).
#[cfg(feature = "gui")]
pub(crate) fn gui_input_error(e: &(dyn std::error::Error + 'static)) -> bool {
    matches!(
        e.downcast_ref::<shatter::gui::GuiError>(),
        Some(shatter::gui::GuiError::Preset(..))
    )
}

/// Without the workbench there is no preset to get wrong.
#[cfg(not(feature = "gui"))]
pub(crate) fn gui_input_error(_: &(dyn std::error::Error + 'static)) -> bool {
    false
}

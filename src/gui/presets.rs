//! What the workbench's controls hold ([`Settings`], with the paper's Table 3
//! grid) and the teaching presets that set them: collision regimes from the
//! paper's parameter space, the colliding rubber rings and the shock tube,
//! each with a paragraph shown in the app.

use crate::scenario::ModelKind;

/// Table 3 of the paper: initial speeds [m/s] and impact parameters \[km\].
pub const GRID_V0_MPS: [f64; 7] = [231.0, 516.0, 537.0, 1000.0, 1500.0, 2000.0, 3000.0];
pub const GRID_B0_KM: [f64; 6] = [0.0, 219.0, 437.0, 819.0, 946.0, 1892.0];

/// The controls' ranges; the command line's `--angle-deg`, `--speed-vesc`
/// and `--particles` are held to them, since a slider pulls a value from
/// outside into its range as soon as it is drawn (the panel would then
/// show another scene than the one running).
pub const ANGLE_RANGE_DEG: std::ops::RangeInclusive<f64> = 0.0..=90.0;
pub const SPEED_RANGE_VESC: std::ops::RangeInclusive<f64> = 0.5..=10.0;
pub const PARTICLES_RANGE: std::ops::RangeInclusive<usize> = 300..=20000;

/// What the controls set; Apply starts both runs with it.
#[derive(Clone, Debug, PartialEq)]
pub struct Settings {
    pub preset: usize,
    /// Contact form (sliders) or the paper's v0/b0 grid.
    pub grid_form: bool,
    pub angle_deg: f64,
    pub speed_vesc: f64,
    pub v0_index: usize,
    pub b0_index: usize,
    pub particles: usize,
    /// An accuracy preset of collision scenes (`run.preset`), or `None` for
    /// the scene's own tree and step settings.
    pub accuracy: Option<&'static str>,
    pub gravity: bool,
    pub damage: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            preset: 0,
            grid_form: false,
            angle_deg: 45.0,
            speed_vesc: 1.5,
            v0_index: 3,
            b0_index: 4,
            particles: 2000,
            accuracy: None,
            gravity: true,
            damage: true,
        }
    }
}

/// What a preset runs.
#[derive(Clone, Copy, Debug)]
pub enum SceneKind {
    /// The paper's bodies with the contact-form or grid controls.
    Collision,
    /// A shipped scenario file, in the models it has.
    File {
        text: &'static str,
        models: &'static [ModelKind],
    },
}

pub struct Preset {
    pub name: &'static str,
    pub explanation: &'static str,
    pub kind: SceneKind,
    /// Values the preset puts into the controls.
    pub settings: Option<fn(&mut Settings)>,
    /// Why a file scene runs in one model only.
    pub why_one_model: &'static str,
}

fn contact(angle_deg: f64, speed_vesc: f64) -> impl Fn(&mut Settings) {
    move |s: &mut Settings| {
        s.grid_form = false;
        s.angle_deg = angle_deg;
        s.speed_vesc = speed_vesc;
    }
}

pub const PRESETS: &[Preset] = &[
    Preset {
        name: "Free collision",
        explanation: "Two Ceres-mass bodies (a basalt projectile; a target with a basalt core and a water-ice shell of 30 % of its mass, eq. 12 of Maindl et al. 2015) started just before contact. Set the angle (0 = head-on) and the speed at contact in units of the mutual escape speed and press Apply; the left view is the strengthless hydro model, the right the solid model with strength and brittle damage.",
        kind: SceneKind::Collision,
        settings: None,
        why_one_model: "",
    },
    Preset {
        name: "Merging",
        explanation: "A slow, nearly head-on meeting at the mutual escape speed: the bodies cannot separate again, and after some sloshing they settle into one body of about the total mass (Leinhardt & Stewart 2012 call it perfect merging). Watch the largest fragment's mass fraction climb towards 1.",
        kind: SceneKind::Collision,
        settings: Some(|s| contact(5.0, 1.0)(s)),
        why_one_model: "",
    },
    Preset {
        name: "Hit-and-run",
        explanation: "An oblique, grazing impact (about 55 degrees at 2 v_esc, close to the paper's underlined Table 5 case): the projectile shears past the target, loses some mantle and escapes. Two large bodies remain; in the solid model the damaged material breaks into many more small fragments than in the hydro model (paper Sect. 4.2).",
        kind: SceneKind::Collision,
        settings: Some(|s| contact(55.0, 2.0)(s)),
        why_one_model: "",
    },
    Preset {
        name: "Erosion",
        explanation: "A fast head-on impact (4 v_esc at contact): the largest remnant keeps less than the target's mass (about 42 % of the total in both models at 2000 particles), the rest leaves as debris. Compare the water retained in the three largest fragments (Fig. 11 of the paper) between the models.",
        kind: SceneKind::Collision,
        settings: Some(|s| contact(0.0, 4.0)(s)),
        why_one_model: "",
    },
    Preset {
        name: "Disruption",
        explanation: "The fastest head-on case of the paper's grid (v0 = 3 km/s, b0 = 0): the impact energy exceeds the binding energy, both bodies are shattered and the largest fragment is a small part of the total mass. Part of the material reaches Tillotson's expanded (vapour) branch.",
        kind: SceneKind::Collision,
        settings: Some(|s| {
            s.grid_form = true;
            s.v0_index = 6;
            s.b0_index = 0;
        }),
        why_one_model: "",
    },
    Preset {
        name: "Fly-by",
        explanation: "The paper's largest impact parameter (b0 = 2 (R_P + R_T) = 1892 km) at v0 = 1 km/s: the bodies never touch. Tidal forces still deform them and, in the solid model, raise their damage during the close encounter (paper Fig. 2f).",
        kind: SceneKind::Collision,
        settings: Some(|s| {
            s.grid_form = true;
            s.v0_index = 3;
            s.b0_index = 5;
        }),
        why_one_model: "",
    },
    Preset {
        name: "Rubber rings",
        explanation: "The colliding rubber rings of Gray, Monaghan & Swift (2001), 2D: with strength (solid model, with the artificial stress against the tensile instability) the rings bounce and separate whole; without strength (hydro) the same rings merge and splash. A standard test that elastic SPH conserves momentum and stays stable in tension.",
        kind: SceneKind::File {
            text: include_str!("../../scenarios/validation/rings.toml"),
            models: &[ModelKind::Hydro, ModelKind::Solid],
        },
        settings: None,
        why_one_model: "",
    },
    Preset {
        name: "Shock tube",
        explanation: "Sod's shock tube (1D ideal gas): a rarefaction runs left, a contact and a shock run right. The exact Riemann solution is what `shatter validate sod` measures the SPH result against; colour by density or pressure to see the waves.",
        kind: SceneKind::File {
            text: include_str!("../../scenarios/validation/sod.toml"),
            models: &[ModelKind::Hydro],
        },
        settings: None,
        why_one_model: "a gas has no strength, so the solid model does not apply",
    },
];

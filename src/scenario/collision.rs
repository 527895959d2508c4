//! The collision scenes of Maindl et al. (2015), Sect. 3: a basalt
//! projectile and a target with a basalt core and an ice shell holding
//! `shell_mass_fraction` of its mass (eq. 12), both of mass `mass_kg`, cut
//! from one cubic lattice spacing; particle masses follow the local material
//! density. Body 0 is the projectile, body 1 the target.
//!
//! Two ways to place them (`[impact]`):
//! - the paper's: projectile `r0` from the target (default `5 (R_P + R_T)`),
//!   impact parameter `b0`, speed `v0` in the target's rest frame, moving
//!   along +y (Fig. 1);
//! - by contact conditions: speed (m/s or in units of the mutual escape speed
//!   `sqrt(2 G M_tot / (R_P + R_T))`) and angle at contact; the start is put
//!   `start_separation` (in units of `R_P + R_T`) apart on the two-body orbit
//!   that reaches contact with exactly those values (energy and angular
//!   momentum of point masses of the lattice's masses), so the approach is
//!   short; below the escape speed the orbit is bound, and where its
//!   apoapsis is nearer, it starts there. Contact is where the run detects
//!   it (Sect. 4.1: particles within `h`), so the orbit is aimed at the
//!   distance where it brings the two undeformed lattices within `h`
//!   (`aim_at_lattice_contact`).
//!   Bodies that deform on the way in (the fluid's tides, the solid's
//!   damaged ice) touch a little earlier, at a smaller angle: 0.1-0.7 deg
//!   for 45 deg at 1.5 v_esc (docs/validation.md). `aim = "shoot"` takes
//!   those out too: the runner runs the approach and re-aims the orbit
//!   ([`PointOrbit`]) until its own first contact meets the request
//!   (`crate::run::aim`).
//!
//! Both are then moved to the barycentric frame.

use super::SetupError;
use super::lattice::{MAX_PARTICLES, cell_centred_ball};
use crate::material::Material;
use crate::math::{G_SI, Vector};
use crate::outcome::escape_speed_mps;
use crate::particles::{NewParticle, Particles};
use crate::quote::Num;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The bodies of a collision scene.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Collision {
    /// Total particle count the lattice spacing is chosen for.
    pub particles: usize,
    /// Mass of each body \[kg\] (Ceres: 9.43e20).
    pub mass_kg: f64,
    /// Mass fraction of the target's ice shell (0.3 in the paper).
    pub shell_mass_fraction: f64,
    pub projectile_material: String,
    pub core_material: String,
    pub shell_material: String,
}

/// Where and how fast the bodies start (`[impact]`).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Impact {
    /// Paper form: initial speed in the target frame [m/s].
    #[serde(default)]
    pub v0_mps: Option<f64>,
    /// Paper form: impact parameter \[km\].
    #[serde(default)]
    pub b0_km: Option<f64>,
    /// Paper form: initial distance \[km\]; default 5 (R_P + R_T).
    #[serde(default)]
    pub r0_km: Option<f64>,
    /// Contact form: angle at contact \[deg\], 0 head-on.
    #[serde(default)]
    pub angle_deg: Option<f64>,
    /// Contact form: speed at contact [m/s].
    #[serde(default)]
    pub speed_mps: Option<f64>,
    /// Contact form: speed at contact in units of the mutual escape speed.
    #[serde(default)]
    pub speed_vesc: Option<f64>,
    /// Contact form: starting distance in units of R_P + R_T (default 1.5);
    /// a bound orbit whose apoapsis lies nearer starts there.
    #[serde(default)]
    pub start_separation: Option<f64>,
    /// Contact form: how the orbit is aimed (default `lattices`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aim: Option<Aim>,
    /// `aim = "shoot"`: the largest accepted miss of the angle \[deg\]
    /// (default [`DEFAULT_AIM_TOLERANCE_DEG`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aim_tolerance_deg: Option<f64>,
    /// `aim = "shoot"`: the largest accepted relative miss of the speed
    /// (default [`DEFAULT_AIM_TOLERANCE_SPEED`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aim_tolerance_speed: Option<f64>,
}

/// The contact form's start distance in units of R_P + R_T.
pub const DEFAULT_START_SEPARATION: f64 = 1.5;
pub const DEFAULT_AIM_TOLERANCE_DEG: f64 = 0.1;
pub const DEFAULT_AIM_TOLERANCE_SPEED: f64 = 1e-3;

impl Impact {
    /// The error for a contact-form request that starts the bodies in
    /// contact, `r_m` apart: a speed at contact so far below escape that
    /// the bound orbit turns back where the lattices already touch.
    /// `tries`: the shooting aim's count (every one started so).
    pub fn starts_in_contact(
        &self,
        speed_mps: f64,
        v_esc_mps: f64,
        r_m: f64,
        tries: Option<usize>,
    ) -> SetupError {
        let key = match self.speed_mps {
            Some(_) => "impact.speed_mps",
            None => "impact.speed_vesc",
        };
        let what = match tries {
            Some(n) => format!("every try ({n}) starts"),
            None => "the run would start".into(),
        };
        SetupError {
            key: key.into(),
            message: format!(
                "{speed_mps:.1} m/s ({:.3} v_esc) at {} deg: the bound orbit turns back {:.0} km \
                 apart, where the lattices already touch, so {what} in contact; allowed: a higher \
                 speed (how slow a start apart can be depends on the lattice and its support \
                 radius)",
                speed_mps / v_esc_mps,
                self.angle_deg.unwrap_or(0.0),
                r_m / 1e3
            ),
        }
    }
}

/// How the contact form aims the orbit.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Aim {
    /// At the first touch of the two undeformed lattices: set-up only.
    /// Bodies that deform on the way in touch a little early.
    #[default]
    Lattices,
    /// Start from `lattices`, run the approach to the first contact and
    /// re-aim until that contact meets the requested angle and speed
    /// within the tolerances: one approach per try.
    Shoot,
}

/// The relative orbit of the two bodies as point masses, per unit reduced
/// mass: what fixes a start state at a given distance (two-body energy and
/// angular momentum; Fig. 1's conservation of `b v`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PointOrbit {
    /// `v^2 / 2 - G M / r` [J/kg].
    pub energy_jkg: f64,
    /// `|r x v|` [m^2/s].
    pub angular_momentum_m2ps: f64,
}

/// Radii of the bodies \[m\]: projectile, target, target core.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Radii {
    pub projectile_m: f64,
    pub target_m: f64,
    pub core_m: f64,
}

impl Collision {
    /// [`Self::radii`] with each material's reference density looked up by
    /// name (NaN where a material has none, as before validation).
    pub fn radii_by_name(&self, density: &dyn Fn(&str) -> Option<f64>) -> Radii {
        let [p, c, s] = self.densities_by_name(density);
        self.radii(p, c, s)
    }

    /// The reference densities of projectile, core and shell, by name (NaN
    /// where a material has none).
    fn densities_by_name(&self, density: &dyn Fn(&str) -> Option<f64>) -> [f64; 3] {
        [
            &self.projectile_material,
            &self.core_material,
            &self.shell_material,
        ]
        .map(|name| density(name).unwrap_or(f64::NAN))
    }

    /// The mutual escape speed of the bodies as the lattice builds them,
    /// `(2 G M / (R_P + R_T))^(1/2)` with `M` their particles' mass (0.8 %
    /// below the nominal 2 M at 20k particles, 3.5 % at 2000): the unit of
    /// the contact form's `speed_vesc` and of the impact's `speed_vesc`.
    /// Densities by name as [`Self::radii_by_name`].
    pub fn lattice_escape_speed_mps(&self, density: &dyn Fn(&str) -> Option<f64>) -> f64 {
        let rho = self.densities_by_name(density);
        let radii = self.radii(rho[0], rho[1], rho[2]);
        let dx = self.spacing_m(&radii);
        let m = lattice_mass_kg(&lattices(&radii, dx), &radii, rho, dx);
        escape_speed_mps(m, radii.projectile_m + radii.target_m)
    }

    /// Eq. (12) for the target, a uniform sphere for the projectile.
    pub fn radii(&self, rho_projectile: f64, rho_core: f64, rho_shell: f64) -> Radii {
        let c = self.shell_mass_fraction;
        let sphere = |m: f64, rho: f64| (3.0 * m / (4.0 * PI * rho)).cbrt();
        Radii {
            projectile_m: sphere(self.mass_kg, rho_projectile),
            target_m: ((c + (1.0 - c) * rho_shell / rho_core) * self.mass_kg * 3.0
                / (4.0 * PI)
                / rho_shell)
                .cbrt(),
            core_m: sphere((1.0 - c) * self.mass_kg, rho_core),
        }
    }

    pub fn spacing_m(&self, r: &Radii) -> f64 {
        let volume = 4.0 / 3.0 * PI * (r.projectile_m.powi(3) + r.target_m.powi(3));
        (volume / self.particles as f64).cbrt()
    }

    /// The particles [`build`] places in the projectile, the target's core
    /// and its shell, counted without storing them. Densities by name as
    /// [`Self::radii_by_name`].
    pub fn layer_counts(&self, density: &dyn Fn(&str) -> Option<f64>) -> [usize; 3] {
        let radii = self.radii_by_name(density);
        let dx = self.spacing_m(&radii);
        let mut n = [0; 3];
        for (body, r) in [radii.projectile_m, radii.target_m].into_iter().enumerate() {
            for o in cell_centred_ball(3, r, dx) {
                n[layer(body, &o, &radii)] += 1;
            }
        }
        n
    }

    /// Refuses a particle count whose lattice leaves a layer of the scene
    /// without particles: a run of such a scene would lose that body or its
    /// water without a word (`--particles 3` gave an empty run that ended
    /// as a "fly-by"). The error says how many particles the scene needs,
    /// where [`MAX_PARTICLES`] allows it.
    pub fn check_layers(
        &self,
        density: &dyn Fn(&str) -> Option<f64>,
    ) -> Result<(), (String, String)> {
        // The shell is asked for only with a mass; the core always is.
        let wanted = [true, true, self.shell_mass_fraction > 0.0];
        let empty = |c: &Self| {
            let n = c.layer_counts(density);
            (0..3).find(|&k| wanted[k] && n[k] == 0)
        };
        let Some(k) = empty(self) else {
            return Ok(());
        };
        let radii = self.radii_by_name(density);
        // Three figures at least, for a shell thinner than a kilometre
        // (metres, in exponent form, for one thinner than a metre).
        let km = |m: f64| {
            if !(1.0..1e15).contains(&m) {
                return format!("{m:.2e} m");
            }
            let decimals = if m >= 1e4 { 1 } else { 3 };
            format!("{:.*} km", decimals, m / 1e3)
        };
        // The layer's material and density: a radius of nothing (a density
        // of 1e308 kg/m^3 in a material file) comes from there.
        let rho = self.densities_by_name(density);
        let names = [
            &self.projectile_material,
            &self.core_material,
            &self.shell_material,
        ];
        let of = format!("{} at {} kg/m^3", names[k], Num(rho[k]));
        let what = match k {
            0 => format!("the projectile (radius {}, {of})", km(radii.projectile_m)),
            1 => format!("the target's core (radius {}, {of})", km(radii.core_m)),
            _ => format!(
                "the target's shell ({} thick, {of})",
                km(radii.target_m - radii.core_m)
            ),
        };
        // The smallest count that fills every layer: double, then bisect
        // (the lattice's count is not strictly monotonic in the spacing, so
        // this is the first such count the search meets).
        let with = |n: usize| Self {
            particles: n,
            ..self.clone()
        };
        let max = MAX_PARTICLES;
        let mut ok = self.particles.max(1);
        while ok <= max && empty(&with(ok)).is_some() {
            ok = ok.saturating_mul(2);
        }
        let advice = if ok > max && empty(&with(max)).is_some() {
            format!("no count up to {max} fills it")
        } else {
            let (mut bad, mut good) = (ok / 2, ok.min(max));
            while good - bad > 1 {
                let mid = bad + (good - bad) / 2;
                if empty(&with(mid)).is_some() {
                    bad = mid;
                } else {
                    good = mid;
                }
            }
            format!("ask for at least {good}")
        };
        let message = if self.particles == 0 {
            format!("gives no particles; {advice}")
        } else {
            format!(
                "{} particles give a lattice spacing of {}, which leaves {what} without a particle; {advice}",
                self.particles,
                km(self.spacing_m(&radii))
            )
        };
        Err(("setup.particles".into(), message))
    }
}

/// Relative position and velocity (projectile minus target) at the start.
pub fn initial_relative_state(
    impact: &Impact,
    radii: &Radii,
    m_tot: f64,
    contact_m: f64,
) -> Result<([f64; 3], [f64; 3]), SetupError> {
    let sum = radii.projectile_m + radii.target_m;
    let err = |key: &str, message: String| SetupError {
        key: format!("impact.{key}"),
        message,
    };
    if let Some(v0) = impact.v0_mps {
        let b0 = impact.b0_km.unwrap_or(0.0) * 1e3;
        let r0 = impact.r0_km.map_or(5.0 * sum, |r| r * 1e3);
        if r0 <= sum {
            return Err(err(
                "r0_km",
                format!(
                    "the bodies overlap at the start: r0 must exceed R_P + R_T = {} km",
                    Num(sum / 1e3)
                ),
            ));
        }
        super::limits::near_enough("impact.r0_km", "starts the bodies", r0 / sum)?;
        if b0 >= r0 {
            return Err(err(
                "b0_km",
                format!(
                    "must be smaller than the start distance r0 = {} km",
                    Num(r0 / 1e3)
                ),
            ));
        }
        return Ok(([b0, -(r0 * r0 - b0 * b0).sqrt(), 0.0], [0.0, v0, 0.0]));
    }
    let v_esc = escape_speed_mps(m_tot, sum);
    let speed = match (impact.speed_mps, impact.speed_vesc) {
        (Some(v), None) => v,
        (None, Some(f)) => {
            super::limits::newtonian("impact.speed_vesc", "gives", f * v_esc)?;
            f * v_esc
        }
        _ => {
            return Err(err(
                "speed_mps",
                "give exactly one of speed_mps and speed_vesc".into(),
            ));
        }
    };
    let alpha = impact.angle_deg.unwrap_or(0.0).to_radians();
    let rs = impact.start_separation.unwrap_or(DEFAULT_START_SEPARATION) * sum;
    if rs <= contact_m {
        return Err(err(
            "start_separation",
            format!(
                "must put the bodies farther apart than contact ({} km)",
                Num(contact_m / 1e3)
            ),
        ));
    }
    // Point-mass orbit: energy and angular momentum at contact, then at rs.
    let orbit = PointOrbit {
        energy_jkg: 0.5 * speed * speed - G_SI * m_tot / contact_m,
        angular_momentum_m2ps: contact_m * speed * alpha.sin(),
    };
    start_on_orbit(&orbit, m_tot, rs, sum)
}

/// The start state on `orbit` at centre distance `rs`, the projectile
/// below the target, moving up (+y) and sideways (+x); `sum` is R_P + R_T.
/// A bound orbit (contact slower than the escape speed) whose apoapsis lies
/// inside `rs` starts at its apoapsis instead, at rest radially: the pair
/// released at its widest, the longest approach the orbit has.
pub fn start_on_orbit(
    orbit: &PointOrbit,
    m_tot: f64,
    rs: f64,
    sum: f64,
) -> Result<([f64; 3], [f64; 3]), SetupError> {
    let (e, l, gm) = (orbit.energy_jkg, orbit.angular_momentum_m2ps, G_SI * m_tot);
    let radial_v2 = |r: f64| 2.0 * (e + gm / r) - (l / r) * (l / r);
    let err = |message: String| SetupError {
        key: "impact.start_separation".into(),
        message,
    };
    // A bound orbit's apoapsis: the larger root of 2 E r^2 + 2 G M r - L^2.
    let apoapsis =
        (e < 0.0).then(|| (gm + (gm * gm + 2.0 * e * l * l).max(0.0).sqrt()) / (-2.0 * e));
    let r = match apoapsis {
        _ if radial_v2(rs) >= 0.0 => rs,
        Some(a) if a < rs && a > sum => a,
        Some(a) if a < rs => {
            return Err(err(format!(
                "this orbit's apoapsis lies within R_P + R_T ({} km): the bodies cannot start apart",
                Num(sum / 1e3)
            )));
        }
        // Its periapsis lies beyond the start distance.
        _ => {
            return Err(err(format!(
                "this orbit never comes within {} (R_P + R_T): start farther out",
                Num(rs / sum)
            )));
        }
    };
    let vt = l / r;
    Ok(([0.0, -r, 0.0], [vt, radial_v2(r).max(0.0).sqrt(), 0.0]))
}

/// Builds the scene: particles of both bodies in the barycentric frame.
/// `orbit`, for the contact form only, replaces its aim (the shooting aim's
/// tries); the start distance stays `impact.start_separation`.
pub fn build(
    c: &Collision,
    impact: &Impact,
    materials: &[Material],
    id_of: &dyn Fn(&str) -> u16,
    h_m: f64,
    orbit: Option<&PointOrbit>,
) -> Result<Particles<3>, SetupError> {
    let (pm, cm, sm) = (
        id_of(&c.projectile_material),
        id_of(&c.core_material),
        id_of(&c.shell_material),
    );
    let rho = |k: u16, key: &str| {
        materials[k as usize]
            .eos
            .reference_density()
            .ok_or_else(|| SetupError {
                key: format!("setup.{key}"),
                message: format!(
                    "material `{}` has no reference density",
                    materials[k as usize].name
                ),
            })
    };
    let (rp, rc, rs) = (
        rho(pm, "projectile_material")?,
        rho(cm, "core_material")?,
        rho(sm, "shell_material")?,
    );
    let radii = c.radii(rp, rc, rs);
    let dx = c.spacing_m(&radii);
    let lattice = lattices(&radii, dx);
    let layers = [(pm, rp), (cm, rc), (sm, rs)];
    let material = |body: usize, o: &[f64; 3]| layers[layer(body, o, &radii)];
    // The lattice's own masses, which the orbit's energy must use.
    let m_tot = lattice_mass_kg(&lattice, &radii, [rp, rc, rs], dx);
    let (rel_x, rel_v) = if impact.v0_mps.is_some() {
        // The paper's form has no contact distance to aim at.
        initial_relative_state(impact, &radii, m_tot, f64::NAN)?
    } else if let Some(o) = orbit {
        let sum = radii.projectile_m + radii.target_m;
        start_on_orbit(
            o,
            m_tot,
            impact.start_separation.unwrap_or(DEFAULT_START_SEPARATION) * sum,
            sum,
        )?
    } else {
        aim_at_lattice_contact(impact, &radii, m_tot, &lattice, h_m, dx)?
    };
    let mut p = Particles::<3>::empty();
    for (body, centre, velocity) in [(0u16, rel_x, rel_v), (1, [0.0; 3], [0.0; 3])] {
        for off in &lattice[body as usize] {
            let (mat, density) = material(body as usize, off);
            p.push(NewParticle {
                pos: Vector::<3>::new(centre[0] + off[0], centre[1] + off[1], centre[2] + off[2]),
                vel: Vector::<3>::new(velocity[0], velocity[1], velocity[2]),
                mass: density * dx * dx * dx,
                rho: density,
                u: 0.0,
                material: mat,
                body,
                frozen: false,
            });
        }
    }
    // Barycentric frame.
    let m: f64 = p.mass.iter().sum();
    let mut com = Vector::<3>::zeros();
    let mut vcom = Vector::<3>::zeros();
    for i in 0..p.len() {
        com += p.pos[i] * (p.mass[i] / m);
        vcom += p.vel[i] * (p.mass[i] / m);
    }
    for i in 0..p.len() {
        p.pos[i] -= com;
        p.vel[i] -= vcom;
    }
    Ok(p)
}

fn norm(o: &[f64; 3]) -> f64 {
    (o[0] * o[0] + o[1] * o[1] + o[2] * o[2]).sqrt()
}

/// Both bodies' lattice offsets from their centres at spacing `dx`:
/// projectile, target.
fn lattices(radii: &Radii, dx: f64) -> [Vec<[f64; 3]>; 2] {
    [radii.projectile_m, radii.target_m].map(|r| cell_centred_ball(3, r, dx).collect())
}

/// The layer a lattice offset `o` of `body` (0: projectile) lies in: 0 the
/// projectile, 1 the target's core, 2 its shell.
fn layer(body: usize, o: &[f64; 3], radii: &Radii) -> usize {
    match body {
        0 => 0,
        _ if norm(o) <= radii.core_m => 1,
        _ => 2,
    }
}

/// The total mass of both lattices, each particle's density (`rho`, by
/// [`layer`]) times the spacing cubed, summed in the set-up's order.
fn lattice_mass_kg(lattice: &[Vec<[f64; 3]>; 2], radii: &Radii, rho: [f64; 3], dx: f64) -> f64 {
    (0..2)
        .flat_map(|b| lattice[b].iter().map(move |o| (b, o)))
        .map(|(b, o)| rho[layer(b, o, radii)] * dx * dx * dx)
        .sum()
}

/// The contact form's start state, aimed so that the two undeformed
/// lattices first come within `h_m` of each other (where the run detects
/// contact, Sect. 4.1) at the requested angle and speed. The orbit is that
/// of point masses; the distance at which it is asked to meet those
/// conditions is iterated to where that orbit brings the lattices' nearest
/// particles within `h_m` (a few km more or less than `R_P + R_T + h`,
/// as the lattice's surface lies in the approach's direction). Bodies that
/// deform before they touch (the fluid's tides) still meet a little
/// earlier, at a smaller angle (docs/validation.md).
fn aim_at_lattice_contact(
    impact: &Impact,
    radii: &Radii,
    m_tot: f64,
    lattice: &[Vec<[f64; 3]>; 2],
    h_m: f64,
    dx: f64,
) -> Result<([f64; 3], [f64; 3]), SetupError> {
    // Only the outermost layers can hold the nearest pair: each body's
    // outer radius and the particles within 1.5 spacings of it.
    let skin = |offsets: &[[f64; 3]]| -> (f64, Vec<[f64; 3]>) {
        let outer = offsets.iter().map(norm).fold(0.0, f64::max);
        let layer = offsets
            .iter()
            .copied()
            .filter(|o| norm(o) > outer - 1.5 * dx)
            .collect();
        (outer, layer)
    };
    let ((outer_p, sp), (outer_t, st)) = (skin(&lattice[0]), skin(&lattice[1]));
    let reach_m = outer_p + outer_t + h_m;
    // Whether the lattices, the projectile's centre at `x` from the
    // target's, hold a pair within `h_m`, among the pairs that face each
    // other. Such a pair has its projectile particle within `outer_t + h_m`
    // of the target's centre and its target particle within `outer_p + h_m`
    // of the projectile's: only those few are paired (with a margin for
    // rounding, so the answer is that of all pairs).
    let touching = |x: [f64; 3]| -> bool {
        let r = norm(&x);
        let n = [x[0] / r, x[1] / r, x[2] / r];
        let dot = |o: &[f64; 3]| o[0] * n[0] + o[1] * n[1] + o[2] * n[2];
        let margin = 1e-6 * dx;
        let near_t: Vec<&[f64; 3]> = st
            .iter()
            .filter(|t| {
                dot(t) > 0.0
                    && norm(&[t[0] - x[0], t[1] - x[1], t[2] - x[2]]) <= outer_p + h_m + margin
            })
            .collect();
        sp.iter()
            .filter(|o| dot(o) < 0.0)
            .map(|o| [x[0] + o[0], x[1] + o[1], x[2] + o[2]])
            .filter(|q| norm(q) <= outer_t + h_m + margin)
            .any(|q| {
                near_t.iter().any(|t| {
                    let d2 = (q[0] - t[0]).powi(2) + (q[1] - t[1]).powi(2) + (q[2] - t[2]).powi(2);
                    d2.sqrt() <= h_m
                })
            })
    };
    let mut contact_m = radii.projectile_m + radii.target_m + (h_m - dx).max(0.0);
    let mut start = initial_relative_state(impact, radii, m_tot, contact_m)?;
    for _ in 0..6 {
        let Some(met_m) = lattice_contact_distance(start, m_tot, reach_m, dx, &touching) else {
            break;
        };
        let converged = (met_m - contact_m).abs() < 1e-4 * dx;
        contact_m = met_m;
        start = initial_relative_state(impact, radii, m_tot, contact_m)?;
        if converged {
            break;
        }
    }
    // A speed so far below escape that the bound orbit turns back where the
    // lattices already touch: the run would start in contact, its "impact"
    // the start state, at rest radially (90 deg), which is what was asked
    // only of a grazing request (the shooting aim tries other orbits first).
    let grazing = (90.0 - impact.angle_deg.unwrap_or(0.0)).abs()
        <= impact
            .aim_tolerance_deg
            .unwrap_or(DEFAULT_AIM_TOLERANCE_DEG);
    if impact.aim != Some(Aim::Shoot) && !grazing && touching(start.0) {
        let v_esc = escape_speed_mps(m_tot, radii.projectile_m + radii.target_m);
        let speed = impact
            .speed_mps
            .unwrap_or(impact.speed_vesc.unwrap_or(0.0) * v_esc);
        return Err(impact.starts_in_contact(speed, v_esc, norm(&start.0), None));
    }
    Ok(start)
}

/// The centre distance at which point masses started at `(x, v)` bring
/// two rigid lattices within `h` of each other (`touching` of the relative
/// position), or `None` where they never do. The orbit is integrated by
/// leapfrog in steps of about a tenth of a spacing of relative motion, the
/// lattices tested once the centres are within `reach_m`, and the crossing
/// bisected.
fn lattice_contact_distance(
    (x0, v0): ([f64; 3], [f64; 3]),
    m_tot: f64,
    reach_m: f64,
    dx: f64,
    touching: &dyn Fn([f64; 3]) -> bool,
) -> Option<f64> {
    let gm = G_SI * m_tot;
    let step = |(x, v): ([f64; 3], [f64; 3]), dt: f64| {
        let acc = |x: &[f64; 3]| {
            let r = norm(x);
            let f = -gm / (r * r * r);
            [f * x[0], f * x[1], f * x[2]]
        };
        let a = acc(&x);
        let vh = [0, 1, 2].map(|d| v[d] + 0.5 * dt * a[d]);
        let x1 = [0, 1, 2].map(|d| x[d] + dt * vh[d]);
        let a1 = acc(&x1);
        (x1, [0, 1, 2].map(|d| vh[d] + 0.5 * dt * a1[d]))
    };
    let mut state = (x0, v0);
    let mut closing = true;
    for _ in 0..1_000_000 {
        let dt = 0.1 * dx / norm(&state.1).max(1e-9);
        let next = step(state, dt);
        let r = norm(&next.0);
        if r < reach_m && touching(next.0) {
            // Bisect the step for the crossing.
            let (mut lo, mut hi) = (0.0, dt);
            for _ in 0..30 {
                let mid = 0.5 * (lo + hi);
                if touching(step(state, mid).0) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Some(norm(&step(state, hi).0));
        }
        // Receding from beyond reach: the orbit misses.
        let receding = r > norm(&state.0);
        if receding && !closing && r > reach_m {
            return None;
        }
        closing = !receding;
        state = next;
    }
    None
}

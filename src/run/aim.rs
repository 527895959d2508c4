//! The contact form's shooting aim (`impact.aim = "shoot"`).
//!
//! The set-up aims the two-body orbit of point masses at the first touch of
//! the undeformed lattices ([`Aim::Lattices`]). Bodies that deform on the
//! way in (the fluid's tides, the solid's damaged ice) touch earlier, on a
//! less bent orbit: at 45 deg and 1.5 v_esc 0.1-0.7 deg low, at 80-89 deg
//! by up to 15 deg (docs/validation.md). Shooting removes that: run the
//! approach to the first contact (Sect. 4.1 of Maindl et al. 2015: a
//! projectile particle within one smoothing length of a target particle),
//! compare the angle and speed met there with the request, re-aim, and
//! repeat until both are met within the tolerances.
//!
//! The aim is the relative orbit's energy `E` and angular momentum `L` per
//! reduced mass ([`PointOrbit`]), not an angle, so a grazing request may
//! ask for an orbit whose point-mass periapsis lies beyond the lattices'
//! touch. The first try is the lattices' aim; each next one is a secant
//! (Broyden) step on the miss of angle and speed (`Secant`), a try that
//! flies by, or makes no contact before the run's end where an earlier
//! one did, halves the step; a run that ends before any contact ends the
//! shooting.
//! Near grazing the angle met rises steeply and not smoothly with `L`
//! (which particles touch first changes), so there the tolerance may not
//! be met in [`MAX_TRIES`]: the closest try is then taken and the report
//! says so.
//!
//! The tries step exactly as the run does afterwards (landing on the same
//! output times), so the run's first contact is the accepted try's, bit
//! for bit.

use super::{RunError, initial_particles, simulation_from};
use crate::bodies::body_centre;
use crate::material::Material;
use crate::math::G_SI;
use crate::model::Model;
use crate::outcome::ImpactRecord;
use crate::particles::{Fields, Particles};
use crate::run::analysis::{Approach, CollisionAnalysis, approach};
use crate::scenario::Scenario;
use crate::scenario::collision::{
    Aim, DEFAULT_AIM_TOLERANCE_DEG, DEFAULT_AIM_TOLERANCE_SPEED, PointOrbit,
};
use crate::sim::Simulation;
use serde::Serialize;

/// At most this many approaches are run; the closest try is taken if none
/// meets the tolerances (and the run's `aim` record says so).
pub const MAX_TRIES: usize = 10;

/// One approach of the shooting.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct AimTry {
    pub orbit: PointOrbit,
    /// The first contact; `None` where the bodies flew by or the run ended
    /// (or was stopped) first.
    pub met: Option<ImpactRecord>,
}

/// What the shooting did (run.json's `aim`).
#[derive(Clone, Debug, Serialize)]
pub struct AimReport {
    /// The request: angle \[deg\] and speed [m/s] at first contact.
    pub angle_deg: f64,
    pub speed_mps: f64,
    pub tolerance_deg: f64,
    pub tolerance_speed: f64,
    pub tries: Vec<AimTry>,
    /// Index into `tries` of the start state the run uses.
    pub chosen: usize,
    /// Whether the chosen try meets both tolerances.
    pub converged: bool,
}

/// The simulation a run starts from: the scenario's own initial state, or
/// for a contact-form collision with `aim = "shoot"` the state of the
/// shooting's accepted try, with the report. `every_s` is the caller's
/// output interval, so that the tries step as its run will; `cancelled` is
/// polled after every step (a workbench restart), and a cancelled shooting
/// returns the closest try so far; `on_try` hears of each try as it ends,
/// with the tries so far (the workbench's progress).
pub fn aimed_simulation<'m, const D: usize, M: Model<D>>(
    s: &Scenario,
    materials: &'m [Material],
    model: M,
    origin: &str,
    every_s: f64,
    cancelled: &dyn Fn() -> bool,
    on_try: &dyn Fn(&[AimTry]),
) -> Result<(Simulation<'m, D, M>, Option<AimReport>), RunError> {
    let setup_err = |error| RunError::Setup {
        origin: origin.to_string(),
        error,
    };
    let first = initial_particles::<D>(s, materials, None).map_err(setup_err)?;
    let shoot = s.impact.as_ref().filter(|i| i.aim == Some(Aim::Shoot));
    let analysis = CollisionAnalysis::new(s, materials, &first);
    // (A lattice too coarse to hold both bodies has nothing to aim.)
    let (Some(impact), Some(v_esc), Some(mut orbit)) =
        (shoot, analysis.map(|a| a.v_esc_mps), point_orbit(&first))
    else {
        return Ok((simulation_from(s, materials, model, first), None));
    };
    let want_deg = impact.angle_deg.unwrap_or(0.0);
    let Some(want_v) = impact.speed_mps.or(impact.speed_vesc.map(|f| f * v_esc)) else {
        unreachable!("validated: the contact form has a speed");
    };
    let tol_deg = impact
        .aim_tolerance_deg
        .unwrap_or(DEFAULT_AIM_TOLERANCE_DEG);
    let tol_v = impact
        .aim_tolerance_speed
        .unwrap_or(DEFAULT_AIM_TOLERANCE_SPEED);
    let miss = |m: &ImpactRecord| {
        ((m.angle_deg - want_deg).abs() / tol_deg).max((m.speed_mps / want_v - 1.0).abs() / tol_v)
    };

    let mut tries: Vec<AimTry> = Vec::new();
    // The first try starts from the lattices' aim; later ones are rebuilt
    // from their orbits (the chosen one again at the end: cheap, and the
    // same bits).
    let mut particles = Some(first.clone());
    let mut newton = Secant::new(want_deg.to_radians(), want_v);
    while tries.len() < MAX_TRIES {
        let p = match particles.take() {
            Some(p) => p,
            None => match initial_particles::<D>(s, materials, Some(&orbit)) {
                Ok(p) => p,
                // An orbit that cannot start apart from the other body, or
                // never comes within the start distance: as a fly-by.
                Err(_) if !tries.is_empty() => {
                    tries.push(AimTry { orbit, met: None });
                    on_try(&tries);
                    orbit = newton.back_off(orbit);
                    continue;
                }
                Err(e) => return Err(setup_err(e)),
            },
        };
        let mut sim = simulation_from(s, materials, model.clone(), p);
        let outcome = approach(&mut sim, v_esc, every_s, s.time.t_end_s, true, cancelled).map_err(
            |source| RunError::Aim {
                attempt: tries.len() + 1,
                source,
            },
        )?;
        let met = match outcome {
            Approach::Contact(w) => w.first,
            // Stopped, or no contact before the run's end while no try has
            // made one: the run ends before any contact there is to aim.
            Approach::Undecided { .. } if cancelled() || tries.iter().all(|t| t.met.is_none()) => {
                tries.push(AimTry { orbit, met: None });
                break;
            }
            // Once a try has touched within the run, one that does not (a
            // slow, near-grazing orbit) is a miss on the side of a fly-by.
            Approach::FlyBy { .. } | Approach::Undecided { .. } => None,
        };
        tries.push(AimTry { orbit, met });
        on_try(&tries);
        tracing::info!(
            model = origin,
            attempt = tries.len(),
            angle_deg = met.map(|m| m.angle_deg),
            speed_vesc = met.map(|m| m.speed_vesc),
            "shooting aim"
        );
        orbit = match met {
            Some(m) if miss(&m) <= 1.0 => break,
            Some(m) => newton.next(orbit, &m),
            None => newton.back_off(orbit),
        };
    }
    // The closest try; the first (the lattices' aim) where none made contact.
    let score = |t: &AimTry| t.met.as_ref().map_or(f64::INFINITY, miss);
    let chosen = (0..tries.len())
        .min_by(|&a, &b| score(&tries[a]).total_cmp(&score(&tries[b])))
        .unwrap_or(0);
    let converged = score(&tries[chosen]) <= 1.0;
    // Touching at the start of the best try: a speed so far below escape
    // that its bound orbit turns back (apoapsis) where the lattices, a
    // support radius wider than the spheres, already touch. Its "contact"
    // is the start state itself, not an impact at the requested angle.
    if let Some(m) = tries[chosen].met.filter(|m| m.t_s == 0.0 && !converged) {
        let tried = Some(tries.len());
        return Err(setup_err(impact.starts_in_contact(
            want_v,
            v_esc,
            m.r_km * 1e3,
            tried,
        )));
    }
    if !converged {
        tracing::warn!(
            model = origin,
            tries = tries.len(),
            angle_deg = tries[chosen].met.map(|m| m.angle_deg),
            speed_mps = tries[chosen].met.map(|m| m.speed_mps),
            want_deg,
            want_v,
            "shooting aim: no try met the tolerances; the run starts from the closest"
        );
    }
    let start = if chosen == 0 {
        first
    } else {
        initial_particles::<D>(s, materials, Some(&tries[chosen].orbit)).map_err(setup_err)?
    };
    let sim = simulation_from(s, materials, model, start);
    let report = AimReport {
        angle_deg: want_deg,
        speed_mps: want_v,
        tolerance_deg: tol_deg,
        tolerance_speed: tol_v,
        tries,
        chosen,
        converged,
    };
    Ok((sim, Some(report)))
}

/// Broyden's secant method on the aim `x = (E / v*^2, L / (r v*))` for
/// the residual `(alpha - alpha*, v / v* - 1)` of the contact met. The
/// first Jacobian is the point-mass one at the first contact's distance
/// (`sin alpha = L / (r v)`, `v^2 = 2 (E + G M / r)`); the secant updates
/// then learn what it leaves out, the distance of contact moving with the
/// aim (near grazing, most of the slope). Steps are capped at 0.05 in
/// these units (5 % of the requested speed squared over two, and of the
/// angular momentum of a grazing contact); a try without contact halves
/// the last step from the last try that made contact.
struct Secant {
    scale: [f64; 2],
    want_rad: f64,
    want_v: f64,
    /// The last try with contact: its aim and residual, and the Jacobian.
    at: Option<([f64; 2], [f64; 2])>,
    jacobian: [[f64; 2]; 2],
    step: [f64; 2],
}

impl Secant {
    const MAX_STEP: f64 = 0.05;

    fn new(want_rad: f64, want_v: f64) -> Self {
        Self {
            // L's scale, r v*, is set at the first contact.
            scale: [want_v * want_v, f64::NAN],
            want_rad,
            want_v,
            at: None,
            jacobian: [[0.0; 2]; 2],
            step: [0.0; 2],
        }
    }

    fn x(&self, o: &PointOrbit) -> [f64; 2] {
        [
            o.energy_jkg / self.scale[0],
            o.angular_momentum_m2ps / self.scale[1],
        ]
    }

    fn orbit(&self, x: [f64; 2]) -> PointOrbit {
        PointOrbit {
            energy_jkg: x[0] * self.scale[0],
            angular_momentum_m2ps: (x[1] * self.scale[1]).max(0.0),
        }
    }

    /// The aim of the next try after `o` met `m`.
    fn next(&mut self, o: PointOrbit, m: &ImpactRecord) -> PointOrbit {
        let (alpha, v, r) = (m.angle_deg.to_radians(), m.speed_mps, m.r_km * 1e3);
        if self.scale[1].is_nan() {
            self.scale[1] = r * self.want_v;
        }
        let x = self.x(&o);
        let res = [alpha - self.want_rad, v / self.want_v - 1.0];
        match self.at {
            None => {
                // Point masses at the contact's distance.
                let cos = alpha.cos().max(0.05);
                self.jacobian = [
                    [
                        -alpha.tan() * self.scale[0] / (v * v),
                        self.scale[1] / (r * v * cos),
                    ],
                    [self.scale[0] / (v * self.want_v), 0.0],
                ];
            }
            Some((x0, r0)) => {
                // Broyden's update along the step taken.
                let s = [x[0] - x0[0], x[1] - x0[1]];
                let ss = s[0] * s[0] + s[1] * s[1];
                if ss > 0.0 {
                    let j = &mut self.jacobian;
                    for (row, (&rk, &r0k)) in j.iter_mut().zip(res.iter().zip(&r0)) {
                        let js = row[0] * s[0] + row[1] * s[1];
                        let c = (rk - r0k - js) / ss;
                        row[0] += c * s[0];
                        row[1] += c * s[1];
                    }
                }
            }
        }
        self.at = Some((x, res));
        let [[a, b], [c, d]] = self.jacobian;
        let det = a * d - b * c;
        let mut step = if self.want_rad == 0.0 {
            // Head-on: the angle is met by symmetry; the speed alone.
            [-res[1] / c, 0.0]
        } else {
            [
                -(d * res[0] - b * res[1]) / det,
                -(a * res[1] - c * res[0]) / det,
            ]
        };
        let big = step[0].abs().max(step[1].abs()) / Self::MAX_STEP;
        if !big.is_finite() {
            step = [-res[1] / c, 0.0];
        } else if big > 1.0 {
            step = step.map(|z| z / big);
        }
        self.step = step;
        self.orbit([x[0] + step[0], x[1] + step[1]])
    }

    /// The aim after `o` made no contact: half the last step from the
    /// last try that did, or, if none did, 5 % less angular momentum.
    fn back_off(&mut self, o: PointOrbit) -> PointOrbit {
        let Some((x0, _)) = self.at else {
            return PointOrbit {
                angular_momentum_m2ps: (1.0 - Self::MAX_STEP) * o.angular_momentum_m2ps,
                ..o
            };
        };
        self.step = self.step.map(|z| 0.5 * z);
        self.orbit([x0[0] + self.step[0], x0[1] + self.step[1]])
    }
}

/// The relative orbit of projectile (body 0) and target (body 1) as point
/// masses of their own masses.
fn point_orbit<const D: usize, F: Fields>(p: &Particles<D, F>) -> Option<PointOrbit> {
    let (a, b) = (body_centre(p, 0)?, body_centre(p, 1)?);
    let (r, v) = (a.position_m - b.position_m, a.velocity_mps - b.velocity_mps);
    let (r2, v2, rv) = (r.norm_squared(), v.norm_squared(), r.dot(&v));
    Some(PointOrbit {
        energy_jkg: 0.5 * v2 - G_SI * (a.mass_kg + b.mass_kg) / r2.sqrt(),
        angular_momentum_m2ps: (r2 * v2 - rv * rv).max(0.0).sqrt(),
    })
}

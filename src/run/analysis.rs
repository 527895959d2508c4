//! What the runner measures in a collision scene (Sect. 4.1 of Maindl et
//! al. 2015): the escape speed and body masses the outcome is judged by,
//! outcome.json, and the approach to first contact that Tables 4 and 5
//! need.

use crate::fragments::Fragment;
use crate::material::Material;
use crate::model::Model;
use crate::outcome::{
    ImpactRecord, ImpactWatch, MIN_FRAGMENT_PARTICLES, classify, escape_speed_mps,
};
use crate::particles::{Fields, Particles};
use crate::scenario::Scenario;
use crate::scenario::setup::Setup;
use crate::sim::{SimError, Simulation};
use serde_json::json;

/// What the runner tracks in a collision scene.
pub(crate) struct CollisionAnalysis {
    pub(crate) v_esc_mps: f64,
    /// Material index of the water (the target's shell).
    pub(super) water: Option<usize>,
    pub(super) n_materials: usize,
    m_projectile_kg: f64,
    m_target_kg: f64,
}

impl CollisionAnalysis {
    pub(crate) fn new<const D: usize, F: Fields>(
        s: &Scenario,
        materials: &[Material],
        p: &Particles<D, F>,
    ) -> Option<Self> {
        let Setup::Collision(c) = &s.setup else {
            return None;
        };
        let index = |name: &str| s.materials.keys().position(|k| k == name);
        let radii = c.radii_by_name(&s.reference_density(materials));
        let mass = |b: u16| {
            (0..p.len())
                .filter(|&i| p.body[i] == b)
                .map(|i| p.mass[i])
                .sum::<f64>()
        };
        let (mp, mt) = (mass(0), mass(1));
        Some(Self {
            v_esc_mps: escape_speed_mps(mp + mt, radii.projectile_m + radii.target_m),
            water: index(&c.shell_material),
            n_materials: materials.len(),
            m_projectile_kg: mp,
            m_target_kg: mt,
        })
    }

    pub(super) fn outcome_json(
        &self,
        impact: &ImpactWatch,
        frags: &[Fragment],
        materials: &[Material],
    ) -> Vec<u8> {
        let total: f64 = frags.iter().map(|f| f.mass_kg).sum();
        let water_total: f64 = self
            .water
            .map_or(0.0, |w| frags.iter().map(|f| f.material_mass_kg[w]).sum());
        let water_in = |k: usize| {
            self.water.map_or(0.0, |w| {
                frags
                    .iter()
                    .take(k)
                    .map(|f| f.material_mass_kg[w])
                    .sum::<f64>()
            }) / water_total.max(f64::MIN_POSITIVE)
        };
        let listed: Vec<serde_json::Value> = frags
            .iter()
            .filter(|f| f.particles >= MIN_FRAGMENT_PARTICLES)
            .map(|f| {
                let by_material: serde_json::Map<String, serde_json::Value> =
                    materials.iter().zip(&f.material_mass_kg).map(|(m, v)| (m.name.clone(), (*v).into())).collect();
                json!({
                    "id": f.id, "particles": f.particles, "mass_kg": f.mass_kg, "mass_frac": f.mass_kg / total,
                    "material_mass_kg": by_material,
                    "water_from_projectile_kg": self.water.map_or(0.0, |w| f.body_material_mass_kg[0][w]),
                    "water_from_target_kg": self.water.map_or(0.0, |w| f.body_material_mass_kg.get(1).map_or(0.0, |b| b[w])),
                    "center_m": f.center_m, "velocity_mps": f.velocity_mps, "spin_kgm2ps": f.spin_kgm2ps,
                })
            })
            .collect();
        let impact_json = |r: &Option<ImpactRecord>| match r {
            Some(i) => json!({ "t_s": i.t_s, "speed_mps": i.speed_mps, "speed_vesc": i.speed_vesc,
                "angle_deg": i.angle_deg, "b_km": i.b_km, "r_km": i.r_km }),
            None => {
                json!({ "t_s": null, "speed_mps": null, "speed_vesc": null, "angle_deg": null, "b_km": null, "r_km": null })
            }
        };
        let v = json!({
            "impact": impact_json(&impact.first),
            // The paper's protocol (Sect. 4.1): contact looked for at the
            // output times only; what its Tables 4 and 5 hold.
            "impact_at_output": impact_json(&impact.at_output),
            "escape_speed_mps": self.v_esc_mps,
            "n_fragments": frags.len(),
            "fragments_min_particles": MIN_FRAGMENT_PARTICLES,
            "fragments": listed,
            "water_retained_largest_frac": water_in(1),
            "water_retained_three_largest_frac": water_in(3),
            "classification": classify(impact.first.is_some(), frags, self.m_projectile_kg, self.m_target_kg),
            "classification_rule": "fly-by: no contact; merging: m1 >= 0.9 M; hit-and-run: m2 >= M_P / 2; partial accretion: m1 > M_T; else erosion/disruption (after Leinhardt & Stewart 2012)",
        });
        let mut bytes = serde_json::to_vec_pretty(&v).expect("plain data");
        bytes.push(b'\n');
        bytes
    }
}

/// How an approach ended ([`until_contact`]).
#[derive(Clone, Copy, Debug)]
pub enum Approach {
    /// In contact at an output time, the paper's protocol; both records
    /// are set.
    Contact(ImpactWatch),
    /// The centres of mass passed their closest approach without any
    /// contact and are receding: a fly-by (Table 5's "-" for b0 = 1892 km
    /// above v_esc). `closest_km` is the smallest centre distance seen
    /// after a step, at `closest_t_s`.
    FlyBy {
        t_s: f64,
        closest_km: f64,
        closest_t_s: f64,
    },
    /// Neither by `t_s` (the caller's limit).
    Undecided { t_s: f64 },
}

/// Steps `sim` as [`run`](super::run) does (landing on every output time, `every_s`
/// apart from t = 0) until the bodies touch at an output time, the paper's
/// protocol ([`ImpactWatch`]), recording the first contact on the way; or
/// until, never having touched, they recede (a fly-by); or `t_max_s`. For
/// the impact tables (Tables 4 and 5), which need only the approach.
///
/// Receding means at an output time with the centres moving apart and
/// already two smoothing lengths beyond their closest distance, so that
/// tidal bulges turning with the pair cannot still bring particles within
/// one smoothing length.
pub fn until_contact<const D: usize, M: Model<D>>(
    sim: &mut Simulation<'_, D, M>,
    v_esc_mps: f64,
    every_s: f64,
    t_max_s: f64,
) -> Result<Approach, SimError> {
    approach(sim, v_esc_mps, every_s, t_max_s, false, &|| false)
}

/// [`until_contact`], returning at the first contact (`watch.first`, after
/// the step that made it) when `at_first`, and as `Undecided` as soon as
/// `cancelled()` says so (checked after every step).
pub(crate) fn approach<const D: usize, M: Model<D>>(
    sim: &mut Simulation<'_, D, M>,
    v_esc_mps: f64,
    every_s: f64,
    t_max_s: f64,
    at_first: bool,
    cancelled: &dyn Fn() -> bool,
) -> Result<Approach, SimError> {
    let mut watch = ImpactWatch::default();
    let mut k = (sim.t_s / every_s).floor() as u64;
    let mut closest = (f64::INFINITY, sim.t_s);
    let mut note_distance = |sim: &Simulation<'_, D, M>| {
        let (r, rv) = crate::bodies::separation(&sim.state, 0, 1)?;
        if r < closest.0 {
            closest = (r, sim.t_s);
        }
        Some((r, rv, closest))
    };
    loop {
        watch.at_output(&sim.state, sim.neighbours(), sim.t_s, v_esc_mps);
        if watch.at_output.is_some() {
            return Ok(Approach::Contact(watch));
        }
        if let Some((r, rv, (r_min, t_min))) = note_distance(sim)
            && watch.first.is_none()
            && rv > 0.0
            && r > r_min + 2.0 * sim.h_m
        {
            return Ok(Approach::FlyBy {
                t_s: sim.t_s,
                closest_km: r_min / 1e3,
                closest_t_s: t_min,
            });
        }
        if sim.t_s >= t_max_s {
            return Ok(Approach::Undecided { t_s: sim.t_s });
        }
        k += 1;
        let t_out = k as f64 * every_s;
        while sim.t_s < t_out {
            sim.step_toward(t_out)?;
            watch.after_step(&sim.state, sim.neighbours(), sim.t_s, v_esc_mps);
            note_distance(sim);
            if at_first && watch.first.is_some() {
                return Ok(Approach::Contact(watch));
            }
            if cancelled() {
                return Ok(Approach::Undecided { t_s: sim.t_s });
            }
        }
    }
}

//! What a collision produced: the impact conditions at first contact
//! (Maindl et al. 2015, Sect. 4.1, Fig. 1), fragment statistics for
//! summary.csv (Figs. 4-6, 11) and a classification of the outcome.

use crate::bodies::{body_centre, in_contact};
use crate::fragments::Fragment;
use crate::math::G_SI;
use crate::neighbour::NeighbourList;
use crate::particles::{Fields, Particles};
use serde::Serialize;

/// Fragments of fewer particles are not reported in outcome.json (the
/// paper's threshold for a significant fragment, Sect. 3).
pub const MIN_FRAGMENT_PARTICLES: usize = 20;

/// The impact conditions at the first contact of projectile (body 0) and
/// target (body 1), from their centres of mass.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ImpactRecord {
    pub t_s: f64,
    /// Distance of the centres r_0,i \[km\].
    pub r_km: f64,
    /// Impact speed v_0,i [m/s] and in units of the mutual escape speed.
    pub speed_mps: f64,
    pub speed_vesc: f64,
    /// Impact angle: cos(alpha) = |r . v| / (r v).
    pub angle_deg: f64,
    /// Impact parameter b_0,i = r sin(alpha) \[km\].
    pub b_km: f64,
}

impl ImpactRecord {
    /// For checkpoints: t, r_km, speed, speed_vesc, angle, b_km.
    pub fn to_array(&self) -> [f64; 6] {
        [
            self.t_s,
            self.r_km,
            self.speed_mps,
            self.speed_vesc,
            self.angle_deg,
            self.b_km,
        ]
    }

    /// The inverse of [`Self::to_array`]; NaN time means no impact.
    pub fn from_array(a: [f64; 6]) -> Option<Self> {
        (!a[0].is_nan()).then_some(Self {
            t_s: a[0],
            r_km: a[1],
            speed_mps: a[2],
            speed_vesc: a[3],
            angle_deg: a[4],
            b_km: a[5],
        })
    }
}

/// Both contact records of a run. `first` is the first step after which a
/// projectile particle lies within one smoothing length of a target
/// particle, the moment of Sect. 4.1's definition. `at_output` is the first
/// *output time* at which they do: the paper looked for contact in its
/// snapshots ("the time interval dt = 30 s between the snapshots used for
/// detecting the collisions", Sect. 4.1), so its Tables 4 and 5 hold this
/// one. It lags `first` by up to one output interval, 30 s or 30-90 km of
/// approach at 1-3 km/s, so its angle and speed are larger.
#[derive(Clone, Copy, Debug, Default)]
pub struct ImpactWatch {
    pub first: Option<ImpactRecord>,
    pub at_output: Option<ImpactRecord>,
}

impl ImpactWatch {
    /// To be called after every step.
    pub fn after_step<const D: usize, F: Fields>(
        &mut self,
        s: &Particles<D, F>,
        nl: &NeighbourList,
        t_s: f64,
        v_esc_mps: f64,
    ) {
        if self.first.is_none() {
            self.first = detect_impact(s, nl, t_s, v_esc_mps);
        }
    }

    /// To be called at every output time (after that step's
    /// [`Self::after_step`]).
    pub fn at_output<const D: usize, F: Fields>(
        &mut self,
        s: &Particles<D, F>,
        nl: &NeighbourList,
        t_s: f64,
        v_esc_mps: f64,
    ) {
        if self.at_output.is_none() {
            self.at_output = detect_impact(s, nl, t_s, v_esc_mps);
            if self.first.is_none() {
                // In contact at an output time with no step before it (the
                // initial state): that is the first contact too.
                self.first = self.at_output;
            }
        }
    }

    /// For checkpoints: both records' arrays (NaN-filled when absent).
    pub fn to_array(&self) -> [f64; 12] {
        let mut a = [f64::NAN; 12];
        for (k, r) in [self.first, self.at_output].iter().enumerate() {
            if let Some(r) = r {
                a[6 * k..6 * k + 6].copy_from_slice(&r.to_array());
            }
        }
        a
    }

    /// The inverse of [`Self::to_array`].
    pub fn from_array(a: [f64; 12]) -> Self {
        let part = |k: usize| {
            let mut b = [0.0; 6];
            b.copy_from_slice(&a[6 * k..6 * k + 6]);
            ImpactRecord::from_array(b)
        };
        Self {
            first: part(0),
            at_output: part(1),
        }
    }
}

/// The mutual escape speed `sqrt(2 G M / (R_P + R_T))` [m/s].
pub fn escape_speed_mps(m_tot_kg: f64, radii_sum_m: f64) -> f64 {
    (2.0 * G_SI * m_tot_kg / radii_sum_m).sqrt()
}

/// Impact conditions now, if the bodies touch.
pub fn detect_impact<const D: usize, F: Fields>(
    s: &Particles<D, F>,
    nl: &NeighbourList,
    t_s: f64,
    v_esc_mps: f64,
) -> Option<ImpactRecord> {
    if !in_contact(s, nl, 0, 1) {
        return None;
    }
    let (p, t) = (body_centre(s, 0)?, body_centre(s, 1)?);
    let r = p.position_m - t.position_m;
    let v = p.velocity_mps - t.velocity_mps;
    let (rn, vn) = (r.norm(), v.norm());
    let cos = if rn > 0.0 && vn > 0.0 {
        (r.dot(&v).abs() / (rn * vn)).min(1.0)
    } else {
        1.0
    };
    let alpha = cos.acos();
    Some(ImpactRecord {
        t_s,
        r_km: rn / 1e3,
        speed_mps: vn,
        speed_vesc: vn / v_esc_mps,
        angle_deg: alpha.to_degrees(),
        b_km: rn * alpha.sin() / 1e3,
    })
}

/// Fragment statistics of one output time.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct FragmentStats {
    pub n_frag: usize,
    /// Masses of the three largest fragments over the total mass.
    pub m_frac: [f64; 3],
    /// Water (the `water` material) in the three largest fragments over all water.
    pub water3_frac: f64,
}

pub fn fragment_stats(frags: &[Fragment], water: Option<usize>) -> FragmentStats {
    let total: f64 = frags.iter().map(|f| f.mass_kg).sum();
    let mut m_frac = [0.0; 3];
    for (k, f) in frags.iter().take(3).enumerate() {
        m_frac[k] = f.mass_kg / total;
    }
    let water3_frac = water.map_or(0.0, |w| {
        let all: f64 = frags.iter().map(|f| f.material_mass_kg[w]).sum();
        if all > 0.0 {
            frags
                .iter()
                .take(3)
                .map(|f| f.material_mass_kg[w])
                .sum::<f64>()
                / all
        } else {
            0.0
        }
    });
    FragmentStats {
        n_frag: frags.len(),
        m_frac,
        water3_frac,
    }
}

/// Outcome classes for bodies of masses `m_projectile <= m_target`, after the
/// regimes of Leinhardt & Stewart (2012) that the paper's grid is laid out to
/// cover, decided in this order:
/// - `fly-by`: the bodies never touched;
/// - `merging`: the largest fragment holds at least 90 % of the total mass;
/// - `hit-and-run`: the second largest holds at least half the projectile's mass;
/// - `partial accretion`: the largest outweighs the target;
/// - `erosion/disruption`: otherwise (the target lost mass).
pub fn classify(
    touched: bool,
    frags: &[Fragment],
    m_projectile: f64,
    m_target: f64,
) -> &'static str {
    let total: f64 = frags.iter().map(|f| f.mass_kg).sum();
    let m1 = frags.first().map_or(0.0, |f| f.mass_kg);
    let m2 = frags.get(1).map_or(0.0, |f| f.mass_kg);
    if !touched {
        "fly-by"
    } else if m1 >= 0.9 * total {
        "merging"
    } else if m2 >= 0.5 * m_projectile.min(m_target) {
        "hit-and-run"
    } else if m1 > m_projectile.max(m_target) {
        "partial accretion"
    } else {
        "erosion/disruption"
    }
}

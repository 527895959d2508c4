//! Per-body quantities of a multi-body state: mass, centre of mass and its
//! velocity, and the first contact between bodies (Maindl et al. 2015,
//! Sect. 4.1: a particle of one body within one smoothing length of a
//! particle of another, i.e. a neighbour pair across bodies).

use crate::math::{Vector, deterministic_sum};
use crate::neighbour::NeighbourList;
use crate::particles::{Fields, Particles};

/// Mass, centre of mass and centre-of-mass velocity of one body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyCentre<const D: usize> {
    pub mass_kg: f64,
    pub position_m: Vector<D>,
    pub velocity_mps: Vector<D>,
}

/// Centre of mass of the particles of `body` (summed in a fixed order).
pub fn body_centre<const D: usize, F: Fields>(
    s: &Particles<D, F>,
    body: u16,
) -> Option<BodyCentre<D>> {
    let idx: Vec<usize> = (0..s.len()).filter(|&i| s.body[i] == body).collect();
    let mass = deterministic_sum(idx.iter().map(|&i| s.mass[i]));
    if idx.is_empty() || mass <= 0.0 {
        return None;
    }
    let mut x = Vector::<D>::zeros();
    let mut v = Vector::<D>::zeros();
    for d in 0..D {
        x[d] = deterministic_sum(idx.iter().map(|&i| s.mass[i] * s.pos[i][d])) / mass;
        v[d] = deterministic_sum(idx.iter().map(|&i| s.mass[i] * s.vel[i][d])) / mass;
    }
    Some(BodyCentre {
        mass_kg: mass,
        position_m: x,
        velocity_mps: v,
    })
}

/// Distance of the centres of mass of bodies `a` and `b` [m] and the rate
/// it grows at times the distance, `r . v` [m^2/s] (positive: receding).
pub fn separation<const D: usize, F: Fields>(
    s: &Particles<D, F>,
    a: u16,
    b: u16,
) -> Option<(f64, f64)> {
    let (ca, cb) = (body_centre(s, a)?, body_centre(s, b)?);
    let r = ca.position_m - cb.position_m;
    let v = ca.velocity_mps - cb.velocity_mps;
    Some((r.norm(), r.dot(&v)))
}

/// Whether any neighbour pair (closer than the smoothing length) joins
/// particles of bodies `a` and `b`.
pub fn in_contact<const D: usize, F: Fields>(
    s: &Particles<D, F>,
    nl: &NeighbourList,
    a: u16,
    b: u16,
) -> bool {
    (0..s.len())
        .filter(|&i| s.body[i] == a)
        .any(|i| nl.of(i).iter().any(|&j| s.body[j as usize] == b))
}

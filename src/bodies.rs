//! Per-body quantities of a multi-body state: mass, centre of mass and its
//! velocity, the first contact between bodies (Maindl et al. 2015,
//! Sect. 4.1: a particle of one body within one smoothing length of a
//! particle of another, i.e. a neighbour pair across bodies), the orbital
//! energy of a pair of bodies with their exact mutual potential, the
//! virial of the self-gravity (hydrostatic equilibrium) and a body's
//! figure and rotation (Maclaurin spheroids).

use crate::gravity::Softening;
use crate::math::{Tensor, Vector, deterministic_sum};
use crate::neighbour::NeighbourList;
use crate::particles::{Fields, Particles};
use rayon::prelude::*;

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

/// Distance of the centres of mass of bodies `a` and `b` \[m\] and the rate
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

/// The mutual gravitational potential energy of bodies `a` and `b` \[J\]:
/// `-G sum_(i in a, j in b) m_i m_j phi(r_ij)`, summed directly over every
/// pair with the solver's kernel softening (Newtonian beyond its length).
///
/// Two spherically symmetric bodies have `-G M_a M_b / r` of their centres
/// (the shell theorem); what a deformed pair has beyond that is the
/// tidal part that a point-mass orbit leaves out. O(N_a N_b): a
/// diagnostic, not for every step. Deterministic: each particle of `a`
/// sums its pairs in index order, and those sums are added in index order.
pub fn mutual_potential_j<const D: usize, F: Fields>(
    s: &Particles<D, F>,
    a: u16,
    b: u16,
    soft: &Softening,
    g_si: f64,
) -> f64 {
    let of_b: Vec<usize> = (0..s.len()).filter(|&j| s.body[j] == b).collect();
    let per_particle: Vec<f64> = (0..s.len())
        .into_par_iter()
        .filter(|&i| s.body[i] == a)
        .map(|i| {
            let sum = deterministic_sum(
                of_b.iter()
                    .map(|&j| s.mass[j] * soft.pair((s.pos[i] - s.pos[j]).norm()).1),
            );
            s.mass[i] * sum
        })
        .collect();
    g_si * deterministic_sum(per_particle)
}

/// The energy of the relative motion of two bodies, from their centres of
/// mass, per unit reduced mass `mu = M_a M_b / (M_a + M_b)` [J/kg].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitEnergy {
    /// Centre distance \[m\].
    pub r_m: f64,
    /// `|v_a - v_b|^2 / 2`.
    pub kinetic_j_kg: f64,
    /// `-G (M_a + M_b) / r`: the bodies as point masses.
    pub point_mass_j_kg: f64,
    /// [`mutual_potential_j`] over `mu`: the bodies as they are.
    pub mutual_j_kg: f64,
}

impl OrbitEnergy {
    /// Orbital energy of point masses at the centres; besides the tides'
    /// work it also changes by what the bodies' deformation adds to their
    /// attraction, which exchanges no energy.
    pub fn point_mass_total_j_kg(&self) -> f64 {
        self.kinetic_j_kg + self.point_mass_j_kg
    }

    /// Orbital energy with the exact mutual potential; before contact it
    /// changes only by the work of the tides (and the gravity solver's own
    /// error), so its fall is the energy the approach gave to the bodies'
    /// deformation.
    pub fn total_j_kg(&self) -> f64 {
        self.kinetic_j_kg + self.mutual_j_kg
    }
}

/// [`OrbitEnergy`] of bodies `a` and `b`, if both have mass.
pub fn orbit_energy<const D: usize, F: Fields>(
    s: &Particles<D, F>,
    a: u16,
    b: u16,
    soft: &Softening,
    g_si: f64,
) -> Option<OrbitEnergy> {
    let (ca, cb) = (body_centre(s, a)?, body_centre(s, b)?);
    let m = ca.mass_kg + cb.mass_kg;
    let mu = ca.mass_kg * cb.mass_kg / m;
    let r_m = (ca.position_m - cb.position_m).norm();
    Some(OrbitEnergy {
        r_m,
        kinetic_j_kg: 0.5 * (ca.velocity_mps - cb.velocity_mps).norm_squared(),
        point_mass_j_kg: -g_si * m / r_m,
        mutual_j_kg: mutual_potential_j(s, a, b, soft, g_si) / mu,
    })
}

/// The virial of the self-gravity, `W = sum_i m_i x_i . g_i` \[J\], summed
/// directly over every pair with the solver's kernel softening: `-(G / 2)
/// sum_(i != j) m_i m_j r_ij^2 f(r_ij)`, where `f(r) = M(r / eps) / r^3`
/// is the softened force per unit `G m r`, so it does not depend on the
/// origin.
///
/// A body at rest in hydrostatic equilibrium, with no pressure on its
/// surface, has `3 int p dV + W = 0` (the scalar virial theorem); with
/// Newtonian pairs `W` is the potential energy, and the softening makes
/// the two differ for pairs closer than its length. O(N^2): a diagnostic.
/// Deterministic as [`mutual_potential_j`].
pub fn gravity_virial_j<const D: usize, F: Fields>(
    s: &Particles<D, F>,
    soft: &Softening,
    g_si: f64,
) -> f64 {
    let per_particle: Vec<f64> = (0..s.len())
        .into_par_iter()
        .map(|i| {
            let sum = deterministic_sum((0..s.len()).filter(|&j| j != i).map(|j| {
                let r2 = (s.pos[i] - s.pos[j]).norm_squared();
                s.mass[j] * soft.pair(r2.sqrt()).0 * r2
            }));
            s.mass[i] * sum
        })
        .collect();
    -0.5 * g_si * deterministic_sum(per_particle)
}

/// A body's shape and rotation as one rigid figure: the homogeneous
/// ellipsoid with its second mass moments and the rigid rotation with its
/// angular momentum.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BodyFigure {
    pub mass_kg: f64,
    /// Semi-axes of the homogeneous ellipsoid with the body's second
    /// moments about its centre of mass (`<x_k^2> = a_k^2 / 5` along each
    /// principal axis), longest first \[m\].
    pub semi_axes_m: [f64; 3],
    /// Spin angular momentum about the centre of mass [kg m^2/s].
    pub spin_kgm2ps: Vector<3>,
    /// The angular velocity `I^-1 L` of the rigid rotation that holds the
    /// spin (`I` the inertia tensor about the centre of mass) [rad/s].
    pub angular_velocity_radps: Vector<3>,
    /// Mass-weighted RMS of the velocity left after the centre of mass's
    /// motion and that rigid rotation [m/s]: zero for a rigid rotator.
    pub nonrigid_rms_mps: f64,
}

/// The figure of the particles of `body` (3D; sums in a fixed order, so
/// deterministic); `None` if it has no mass or a non-finite position or
/// velocity.
pub fn body_figure<F: Fields>(s: &Particles<3, F>, body: u16) -> Option<BodyFigure> {
    let c = body_centre(s, body)?;
    let idx: Vec<usize> = (0..s.len()).filter(|&i| s.body[i] == body).collect();
    let rel = |i: usize| (s.pos[i] - c.position_m, s.vel[i] - c.velocity_mps);
    let mut moments = Tensor::<3>::zeros();
    let mut spin = Vector::<3>::zeros();
    for a in 0..3 {
        spin[a] = deterministic_sum(idx.iter().map(|&i| {
            let (x, v) = rel(i);
            s.mass[i] * x.cross(&v)[a]
        }));
        for b in 0..3 {
            moments[(a, b)] = deterministic_sum(idx.iter().map(|&i| {
                let x = rel(i).0;
                s.mass[i] * x[a] * x[b]
            }));
        }
    }
    // A non-finite state has no figure (and would not let the eigenvalue
    // iteration end).
    if !(moments.iter().all(|x| x.is_finite()) && spin.iter().all(|x| x.is_finite())) {
        return None;
    }
    // I = sum m (|x|^2 1 - x x^T).
    let inertia = Tensor::<3>::identity() * moments.trace() - moments;
    let omega = inertia
        .try_inverse()
        .map_or(Vector::<3>::zeros(), |inv| inv * spin);
    let mut lambda = moments.symmetric_eigenvalues() / c.mass_kg;
    lambda.as_mut_slice().sort_by(|x, y| y.total_cmp(x));
    let residual2 = deterministic_sum(idx.iter().map(|&i| {
        let (x, v) = rel(i);
        s.mass[i] * (v - omega.cross(&x)).norm_squared()
    }));
    Some(BodyFigure {
        mass_kg: c.mass_kg,
        semi_axes_m: [0, 1, 2].map(|k| (5.0 * lambda[k].max(0.0)).sqrt()),
        spin_kgm2ps: spin,
        angular_velocity_radps: omega,
        nonrigid_rms_mps: (residual2 / c.mass_kg).sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::Kernel;
    use crate::particles::NewParticle;

    fn particle(pos: [f64; 3], mass: f64, body: u16) -> NewParticle<3> {
        NewParticle {
            pos: Vector::<3>::from(pos),
            vel: Vector::<3>::zeros(),
            mass,
            rho: 1.0,
            u: 0.0,
            material: 0,
            body,
            frozen: false,
        }
    }

    /// A cubic lattice cut to a ball of `radius`, stretched by `stretch`
    /// along x, centred at `centre`.
    fn ball(p: &mut Particles<3>, centre: f64, radius: f64, stretch: f64, body: u16) {
        let n = 8;
        let dx = radius / n as f64;
        for i in -n..=n {
            for j in -n..=n {
                for k in -n..=n {
                    let x = [i as f64 * dx, j as f64 * dx, k as f64 * dx];
                    if x[0] * x[0] + x[1] * x[1] + x[2] * x[2] <= radius * radius {
                        p.push(particle([centre + stretch * x[0], x[1], x[2]], 1.0, body));
                    }
                }
            }
        }
    }

    /// A lattice ellipsoid of semi-axes 3:2:1 (30, 20, 10 spacings), turned
    /// about z, moving and rotating rigidly: the figure recovers the axes
    /// (to the lattice's surface error), the rotation to round-off, and an
    /// added non-rigid flow's RMS.
    #[test]
    fn a_rigidly_rotating_ellipsoid_has_its_axes_and_angular_velocity() {
        let (n, dx) = (30_i32, 1.0e3);
        let (turn, omega) = (0.3_f64, Vector::<3>::new(1e-4, -2e-4, 3e-4));
        let (drift, centre) = (
            Vector::<3>::new(5.0, 6.0, 7.0),
            Vector::<3>::new(1e6, 0.0, 0.0),
        );
        let (axes, expand) = ([30.0 * dx, 20.0 * dx, 10.0 * dx], 1e-5);
        let mut p = Particles::<3>::empty();
        for i in -n..=n {
            for j in -n..=n {
                for k in -n..=n {
                    let x = Vector::<3>::new(f64::from(i), f64::from(j), f64::from(k)) * dx;
                    if (0..3).map(|d| (x[d] / axes[d]).powi(2)).sum::<f64>() > 1.0 {
                        continue;
                    }
                    let r = Vector::<3>::new(
                        x[0] * turn.cos() - x[1] * turn.sin(),
                        x[0] * turn.sin() + x[1] * turn.cos(),
                        x[2],
                    );
                    let mut q = particle([0.0; 3], 2.0, 4);
                    q.pos = centre + r;
                    q.vel = drift + omega.cross(&r);
                    p.push(q);
                    let mut moving = particle([0.0; 3], 2.0, 5);
                    moving.pos = centre + r;
                    // A uniform vertical stretch: no net spin, not rigid.
                    moving.vel =
                        drift + omega.cross(&r) + Vector::<3>::new(0.0, 0.0, expand * r[2]);
                    p.push(moving);
                }
            }
        }
        assert!(body_figure(&p, 0).is_none());
        let mut broken = p.clone();
        broken.vel[0][1] = f64::NAN;
        assert!(body_figure(&broken, 4).is_none());
        let f = body_figure(&p, 4).unwrap();
        for (got, want) in f.semi_axes_m.iter().zip(axes) {
            assert!(
                (got / want - 1.0).abs() < 0.01,
                "{:?} against {axes:?}",
                f.semi_axes_m
            );
        }
        assert!((f.angular_velocity_radps - omega).norm() < 1e-12 * omega.norm());
        assert!(f.nonrigid_rms_mps < 1e-9, "{}", f.nonrigid_rms_mps);
        // The stretch leaves the spin and adds its own RMS, expand <z^2>^1/2.
        let g = body_figure(&p, 5).unwrap();
        assert!((g.angular_velocity_radps - omega).norm() < 1e-12 * omega.norm());
        let rms = expand * g.semi_axes_m[2] / 5.0_f64.sqrt();
        assert!(
            (g.nonrigid_rms_mps / rms - 1.0).abs() < 1e-9,
            "{} against {rms}",
            g.nonrigid_rms_mps
        );
    }

    #[test]
    fn two_particles_apart_have_the_newtonian_potential() {
        let mut p = Particles::<3>::empty();
        p.push(particle([0.0, 0.0, 0.0], 2.0, 0));
        p.push(particle([3.0, 4.0, 0.0], 5.0, 1));
        let soft = Softening::new(Kernel::CubicSpline, 1.0);
        let w = mutual_potential_j(&p, 0, 1, &soft, 1.5);
        assert!((w - (-1.5 * 2.0 * 5.0 / 5.0)).abs() < 1e-15, "{w}");
        // Inside the softening length the potential is finite and shallower.
        p.pos[1] = Vector::<3>::from([0.3, 0.0, 0.0]);
        let w = mutual_potential_j(&p, 0, 1, &soft, 1.5);
        assert!(w.is_finite() && w > -1.5 * 10.0 / 0.3, "{w}");
    }

    /// A lattice ball has no quadrupole (cubic symmetry), so a point mass
    /// sees it as a point; stretched into a prolate body along the line of
    /// centres it attracts more, by MacCullagh's formula:
    /// `W = -G M m / r (1 + Q / (2 M r^2))`, `Q = sum m (2 x^2 - y^2 - z^2)`.
    #[test]
    fn a_stretched_body_attracts_by_maccullagh_s_formula() {
        let r = 20.0;
        let soft = Softening::new(Kernel::CubicSpline, 0.1);
        for stretch in [1.0, 1.1] {
            let mut p = Particles::<3>::empty();
            ball(&mut p, 0.0, 1.0, stretch, 0);
            p.push(particle([r, 0.0, 0.0], 3.0, 1));
            let e = orbit_energy(&p, 0, 1, &soft, 1.0).unwrap();
            let m: f64 = p.mass[..p.len() - 1].iter().sum();
            let q: f64 = p.pos[..p.len() - 1]
                .iter()
                .map(|x| 2.0 * x[0] * x[0] - x[1] * x[1] - x[2] * x[2])
                .sum();
            let excess = e.mutual_j_kg / e.point_mass_j_kg - 1.0;
            let predicted = q / (2.0 * m * r * r);
            if stretch == 1.0 {
                assert!(excess.abs() < 1e-7, "unstretched: {excess:e}");
            } else {
                assert!(predicted > 5e-5, "{predicted:e}");
                assert!(
                    (excess / predicted - 1.0).abs() < 1e-3,
                    "{excess:e} against {predicted:e}"
                );
            }
            assert!((e.r_m - r).abs() < 1e-12 * r);
        }
    }

    #[test]
    fn the_virial_of_newtonian_pairs_is_their_potential_energy() {
        let mut p = Particles::<3>::empty();
        p.push(particle([0.0, 0.0, 0.0], 2.0, 0));
        p.push(particle([3.0, 4.0, 0.0], 5.0, 0));
        p.push(particle([-6.0, 0.0, 8.0], 7.0, 1));
        let soft = Softening::new(Kernel::CubicSpline, 1.0);
        let pairs = [
            (2.0 * 5.0, 5.0),
            (2.0 * 7.0, 10.0),
            (5.0 * 7.0, 161.0_f64.sqrt()),
        ];
        let e: f64 = pairs.iter().map(|(mm, r)| -1.5 * mm / r).sum();
        let w = gravity_virial_j(&p, &soft, 1.5);
        assert!((w / e - 1.0).abs() < 1e-14, "{w} against {e}");
        // Any origin.
        for x in &mut p.pos {
            x[0] += 1e3;
        }
        assert!((gravity_virial_j(&p, &soft, 1.5) / e - 1.0).abs() < 1e-12);
        // Within the softening length the force, and so the virial, weakens
        // faster than the potential: W above E.
        let mut p = Particles::<3>::empty();
        p.push(particle([0.0, 0.0, 0.0], 2.0, 0));
        p.push(particle([0.3, 0.0, 0.0], 5.0, 1));
        let w = gravity_virial_j(&p, &soft, 1.5);
        let e = mutual_potential_j(&p, 0, 1, &soft, 1.5);
        assert!(w.is_finite() && w > e && w < 0.0, "{w} against {e}");
    }
}

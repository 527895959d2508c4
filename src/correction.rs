//! The tensorial correction of Schäfer et al. (2007), after Bonet & Lok
//! (1999): per particle the matrix `C_i` that makes SPH gradients exact for
//! linear fields. The solid model applies it to the velocity gradient
//! (Maindl et al. 2015, Sect. 3); the hydro model can apply it to the
//! pressure force (`sph.pressure_gradient = "corrected"`).

use crate::kernel::BATCH;
use crate::math::{Tensor, Vector};
use crate::model::SphContext;
use crate::neighbour::NeighbourList;
use crate::particles::{Fields, Particles};
use rayon::prelude::*;

/// Largest Frobenius condition number `|M| |M^-1|` accepted for the
/// correction matrix; beyond it (a particle with too few or collinear
/// neighbours, as on a thin ejecta filament) the uncorrected gradient is
/// used. `D` for the identity; an interior lattice particle gives about `D`,
/// a free-surface one up to about `3 D`.
pub const MAX_CORRECTION_CONDITION: f64 = 1.0e3;

/// Largest gain ([`correction_gain`]) the hydro model's corrected pressure
/// force accepts; a larger `C` is scaled down to it
/// ([`with_gain_at_most`]).
///
/// 8 is the gain of a 3D lattice body's corner, where a particle's
/// neighbours fill one octant of its support (`M` about `I / 8` with the
/// bulk density; a plane free surface, half the kernel, gives 2), so every
/// particle of a compact body keeps its full correction; so do the
/// uniformly spread particles of a 1D gas expanding under a fixed support
/// (equal-spacing Sod's rarefaction needs a gain between 2 and 4). Beyond
/// it the kernel is under-sampled, as in a blast's evacuated centre with a
/// fixed smoothing length, where a particle keeps a few neighbours near the
/// edge of its support. There `C` grows as the inverse of their kernel
/// gradients, and the force and its stiffness grow with it, without bound,
/// while the Courant step still follows the sound speed. Uncapped, a 32^3
/// Sedov blast gains 1.1 % energy with the continuity equation and 70 %
/// with the kernel sum (more at a smaller Courant factor); capped at 8, it
/// drifts -1.2e-4 and +4.4e-4; at 4, 16 and 32 the drift is -2.4e-4, +1.2e-3
/// and +1.9e-3 with the kernel sum (docs/validation.md, Sedov-Taylor
/// blast).
pub const MAX_PRESSURE_CORRECTION_GAIN: f64 = 8.0;

/// The gain of a correction matrix, its RMS singular value `|C|_F /
/// sqrt(D)`: 1 for the identity, the factor by which the correction scales
/// a gradient on average over directions.
pub fn correction_gain<const D: usize>(c: &Tensor<D>) -> f64 {
    c.norm() / (D as f64).sqrt()
}

/// `c` scaled down to the gain `max_gain` where its gain is larger, and
/// unchanged otherwise. Scaling, rather than falling back to the identity,
/// keeps the corrected force continuous as neighbours move, so the step
/// does not see it jump.
pub fn with_gain_at_most<const D: usize>(c: Tensor<D>, max_gain: f64) -> Tensor<D> {
    let gain = correction_gain(&c);
    if gain > max_gain {
        c * (max_gain / gain)
    } else {
        c
    }
}

/// The tensorial correction of Schäfer et al. (2007) (after Bonet & Lok
/// 1999): `C = M^-1` with `M^{ab} = sum_j V_j (x_j - x_i)^a dW_ij/dx_i^b`,
/// so that the corrected gradient `G C` of a linear velocity field is exact
/// (first-order consistency: a rigid rotation gives no strain rate).
/// `None` where `M` is singular or ill-conditioned (see
/// [`MAX_CORRECTION_CONDITION`]).
pub fn correction_matrix<const D: usize>(m: &Tensor<D>) -> Option<Tensor<D>> {
    let inv = m.try_inverse()?;
    let cond = m.norm() * inv.norm();
    (cond.is_finite() && cond <= MAX_CORRECTION_CONDITION).then_some(inv)
}

/// The correction matrices `C_i` of every particle of `s` (one neighbour
/// pass), the identity where `M_i` is singular or ill-conditioned.
pub fn correction_matrices<const D: usize, F: Fields>(
    ctx: &SphContext<'_, D>,
    s: &Particles<D, F>,
    nl: &NeighbourList,
) -> Vec<Tensor<D>> {
    // Positions and volumes packed, as the pair loops' sites.
    let pv: Vec<(Vector<D>, f64)> = (0..s.len())
        .into_par_iter()
        .map(|j| (s.pos[j], s.mass[j] / s.rho[j]))
        .collect();
    (0..s.len())
        .into_par_iter()
        .map(|i| {
            let mut m = Tensor::<D>::zeros();
            let xi = pv[i].0;
            // The kernel factors of up to `BATCH` neighbours at a time, with
            // the kernel's branches as selects (so the square roots and
            // divisions vectorise), then summed in list order with the
            // scalar form's operations: the same bits as pair by pair.
            let (mut dx, mut r, mut w) = ([[0.0; BATCH]; D], [0.0; BATCH], [0.0; BATCH]);
            let mut vol = [0.0; BATCH];
            for js in nl.of(i).chunks(BATCH) {
                let n = js.len();
                for (k, &j) in js.iter().enumerate() {
                    let (xj, vol_j) = pv[j as usize];
                    for a in 0..D {
                        dx[a][k] = xi[a] - xj[a];
                    }
                    vol[k] = vol_j;
                }
                // |dx| as nalgebra's norm: ((x x + y y) + z z).sqrt().
                for k in 0..n {
                    let mut r2 = dx[0][k] * dx[0][k];
                    for a in 1..D {
                        r2 += dx[a][k] * dx[a][k];
                    }
                    r[k] = r2.sqrt();
                }
                ctx.kernel.dw_dr_over_r_batch(&r[..n], &mut w[..n]);
                for k in 0..n {
                    let d = Vector::<D>::from_fn(|a, _| dx[a][k]);
                    let grad = d * w[k];
                    m -= (d * vol[k]) * grad.transpose();
                }
            }
            correction_matrix(&m).unwrap_or_else(Tensor::<D>::identity)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::{Kernel, KernelEval};
    use crate::neighbour::brute_force_neighbours;
    use crate::particles::NewParticle;

    /// A jittered 7^3 lattice of unit spacing with densities that vary, so
    /// volumes differ pair by pair, and its exact lists at `h` = 2.6
    /// spacings: about 70 neighbours inside, so lists span several batches,
    /// and far fewer at the surface and corners.
    fn block(h_m: f64) -> (Particles<3>, NeighbourList) {
        let mut s = Particles::<3>::empty();
        let jitter = |k: usize, salt: usize| {
            // A fixed hash in [-0.2, 0.2): reproducible, no generator needed.
            let x = (k.wrapping_mul(2_654_435_761).wrapping_add(salt * 40_503)) % 10_007;
            0.4 * (x as f64 / 10_007.0) - 0.2
        };
        for k in 0..7 * 7 * 7 {
            let (a, b, c) = (k % 7, (k / 7) % 7, k / 49);
            s.push(NewParticle {
                pos: Vector::<3>::new(
                    a as f64 + jitter(k, 1),
                    b as f64 + jitter(k, 2),
                    c as f64 + jitter(k, 3),
                ),
                vel: Vector::<3>::zeros(),
                mass: 1.0 + 0.5 * jitter(k, 4),
                rho: 1.0 + 0.3 * jitter(k, 5),
                u: 0.0,
                material: 0,
                body: 0,
                frozen: false,
            });
        }
        let lists = brute_force_neighbours(&s.pos, h_m);
        let mut nl = NeighbourList {
            offsets: vec![0],
            indices: Vec::new(),
        };
        for l in &lists {
            nl.indices.extend_from_slice(l);
            nl.offsets.push(nl.indices.len());
        }
        (s, nl)
    }

    fn context(kernel: Kernel, h_m: f64) -> SphContext<'static, 3> {
        SphContext {
            kernel: KernelEval::new(kernel, h_m),
            h_m,
            materials: &[],
            balsara: false,
        }
    }

    /// The block at `h` = 2.6 spacings with the cubic spline, its context
    /// and its correction matrices.
    fn corrected_block() -> (
        Particles<3>,
        NeighbourList,
        SphContext<'static, 3>,
        Vec<Tensor<3>>,
    ) {
        let h_m = 2.6;
        let (s, nl) = block(h_m);
        let ctx = context(Kernel::CubicSpline, h_m);
        let c = correction_matrices(&ctx, &s, &nl);
        (s, nl, ctx, c)
    }

    /// The batched pass gives each matrix the bits of the pair-by-pair sum
    /// (the form before batching), for both kernels.
    #[test]
    fn batched_matrices_have_the_pair_by_pair_bits() {
        let h_m = 2.6;
        let (s, nl) = block(h_m);
        assert!((0..s.len()).any(|i| nl.of(i).len() > 2 * BATCH));
        for kernel in [Kernel::CubicSpline, Kernel::WendlandC2] {
            let ctx = context(kernel, h_m);
            let batched = correction_matrices(&ctx, &s, &nl);
            for (i, c) in batched.iter().enumerate() {
                let mut m = Tensor::<3>::zeros();
                for &j in nl.of(i) {
                    let j = j as usize;
                    let dx = s.pos[i] - s.pos[j];
                    let grad = dx * ctx.kernel.dw_dr_over_r(dx.norm());
                    m -= (dx * (s.mass[j] / s.rho[j])) * grad.transpose();
                }
                let reference = correction_matrix(&m).unwrap_or_else(Tensor::<3>::identity);
                for (x, y) in c.iter().zip(reference.iter()) {
                    assert_eq!(x.to_bits(), y.to_bits(), "{kernel:?}, particle {i}");
                }
            }
        }
    }

    /// What the correction is for (Bonet & Lok 1999): the corrected gradient
    /// `C^T sum_j V_j (f_j - f_i) grad_i W_ij` of a linear field is its exact
    /// gradient, at the surface and the corners as inside.
    #[test]
    fn corrected_gradient_of_a_linear_field_is_exact() {
        let (s, nl, ctx, c) = corrected_block();
        let g = Vector::<3>::new(0.7, -1.9, 0.4);
        let f = |x: &Vector<3>| g.dot(x) + 3.0;
        let (mut worst_corrected, mut worst_plain) = (0.0f64, 0.0f64);
        for i in 0..s.len() {
            let mut plain = Vector::<3>::zeros();
            for &j in nl.of(i) {
                let j = j as usize;
                let dx = s.pos[i] - s.pos[j];
                let grad = dx * ctx.kernel.dw_dr_over_r(dx.norm());
                plain += grad * ((s.mass[j] / s.rho[j]) * (f(&s.pos[j]) - f(&s.pos[i])));
            }
            let corrected = c[i].transpose() * plain;
            worst_corrected = worst_corrected.max((corrected - g).norm() / g.norm());
            worst_plain = worst_plain.max((plain - g).norm() / g.norm());
        }
        assert!(worst_corrected < 1e-12, "corrected: {worst_corrected:e}");
        // The test has teeth: uncorrected, the surface is far off.
        assert!(worst_plain > 0.1, "uncorrected: {worst_plain:e}");
    }

    /// The gain cap leaves a compact body's correction alone, surfaces and
    /// corners included, and bounds that of an under-sampled kernel, whose
    /// gain grows without bound as its few neighbours near the support's
    /// edge.
    #[test]
    fn the_gain_cap_spares_a_body_and_bounds_an_under_sampled_kernel() {
        let (_, _, ctx, c) = corrected_block();
        let h_m = ctx.h_m;
        let gains: Vec<f64> = c.iter().map(correction_gain).collect();
        let cap = MAX_PRESSURE_CORRECTION_GAIN;
        let worst = gains.iter().cloned().fold(0.0, f64::max);
        // The block's corners are its largest gains, above an edge's 4.
        assert!(
            (4.0..cap).contains(&worst),
            "largest gain of the block: {worst}"
        );
        for ci in &c {
            assert_eq!(with_gain_at_most(*ci, cap), *ci);
        }
        // A particle with three neighbours along the axes at a fraction `q`
        // of the support: `M` is diagonal, its gain grows as they near the
        // edge, and the capped matrix has the cap's gain, pointing as `C`.
        let sparse = |q: f64| {
            let mut m = Tensor::<3>::zeros();
            for a in 0..3 {
                let mut dx = Vector::<3>::zeros();
                dx[a] = -q * h_m;
                let grad = dx * ctx.kernel.dw_dr_over_r(dx.norm());
                m -= dx * grad.transpose();
            }
            correction_matrix(&m).expect("diagonal, well conditioned")
        };
        let (near, nearer) = (sparse(0.9), sparse(0.97));
        assert!(correction_gain(&near) > 5.0 * cap);
        assert!(correction_gain(&nearer) > 5.0 * correction_gain(&near));
        let capped = with_gain_at_most(nearer, cap);
        assert!((correction_gain(&capped) - cap).abs() < 1e-12);
        let ratio = capped[(0, 0)] / nearer[(0, 0)];
        assert!((capped - nearer * ratio).norm() < 1e-12 * capped.norm());
    }
}

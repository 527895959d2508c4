//! The tensorial correction of Schäfer et al. (2007), after Bonet & Lok
//! (1999): per particle the matrix `C_i` that makes SPH gradients exact for
//! linear fields. The solid model applies it to the velocity gradient
//! (Maindl et al. 2015, Sect. 3); the hydro model can apply it to the
//! pressure force (`sph.pressure_gradient = "corrected"`).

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
            for &j in nl.of(i) {
                let (xj, vol_j) = pv[j as usize];
                let dx = xi - xj;
                let grad = dx * ctx.kernel.dw_dr_over_r(dx.norm());
                m -= (dx * vol_j) * grad.transpose();
            }
            correction_matrix(&m).unwrap_or_else(Tensor::<D>::identity)
        })
        .collect()
}

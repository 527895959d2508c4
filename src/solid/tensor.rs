//! Tensor algebra of the solid model, as pure functions of one particle's
//! tensors: the rates of Hooke's law with the Jaumann terms (eq. 3), the
//! von Mises limit (eq. 9), principal stresses and the artificial stress (the tensorial correction
//! is [`crate::correction`]).
//!
//! Runs in fewer than three dimensions are plane strain (2D) or uniaxial
//! strain (1D): the deviator is that of the 3D tensor with zero strain rate
//! out of the plane, so the `1/3` of eq. (3) stays `1/3` and a pulse in a 1D
//! bar travels at the longitudinal speed `sqrt((K + 4/3 mu) / rho)`. The
//! out-of-plane deviatoric components that this implies are counted in the
//! von Mises invariant and written to snapshots.

use crate::math::Tensor;
use nalgebra::Matrix3;

/// Hooke's law with the Jaumann rotation terms, eq. (3):
/// `dS/dt = 2 mu (eps_dot - 1/3 tr(eps_dot) I) + S R - R S`, with the
/// strain rate (eq. 4) and rotation rate (eq. 5) from the velocity gradient
/// `grad_v[a][b] = dv^a / dx^b`.
#[inline]
pub fn hooke_jaumann_rate<const D: usize>(
    s: &Tensor<D>,
    grad_v: &Tensor<D>,
    shear_modulus_pa: f64,
) -> Tensor<D> {
    let eps = (grad_v + grad_v.transpose()) * 0.5;
    let rot = (grad_v - grad_v.transpose()) * 0.5;
    let mut dev = eps;
    let third_trace = eps.trace() / 3.0;
    for a in 0..D {
        dev[(a, a)] -= third_trace;
    }
    dev * (2.0 * shear_modulus_pa) + s * rot - rot * s
}

/// `S:S` of the full 3D deviator, counting the out-of-plane components that
/// a traceless 3D tensor implies for `D < 3` (plane strain: `S_zz =
/// -(S_xx + S_yy)`; uniaxial strain: `S_yy = S_zz = -S_xx / 2`).
#[inline]
pub fn deviator_norm2<const D: usize>(s: &Tensor<D>) -> f64 {
    let inplane = s.norm_squared();
    match D {
        1 => inplane + 0.5 * s[(0, 0)] * s[(0, 0)],
        2 => {
            let zz = s[(0, 0)] + s[(1, 1)];
            inplane + zz * zz
        }
        _ => inplane,
    }
}

/// The von Mises factor of eq. (9): `S -> f S` with
/// `f = min(1, 2 Y^2 / (3 S:S))`. This is the Benz & Asphaug (1994) form of
/// the limiter, a scaling by `2 Y^2 / (3 S:S)` (not the radial return
/// `sqrt(2 Y^2 / (3 S:S))`): a state slightly outside the yield surface is
/// brought back to within the same distance of it.
#[inline]
pub fn von_mises_factor<const D: usize>(s: &Tensor<D>, yield_stress_pa: f64) -> f64 {
    let j = deviator_norm2(s);
    let limit = 2.0 * yield_stress_pa * yield_stress_pa / 3.0;
    if j > limit { limit / j } else { 1.0 }
}

/// The six independent components `xx, yy, zz, xy, xz, yz` of a deviator
/// as a 3D tensor (implied out-of-plane components included).
pub fn deviator_components<const D: usize>(s: &Tensor<D>) -> [f64; 6] {
    match D {
        1 => {
            let xx = s[(0, 0)];
            [xx, -0.5 * xx, -0.5 * xx, 0.0, 0.0, 0.0]
        }
        2 => [
            s[(0, 0)],
            s[(1, 1)],
            -(s[(0, 0)] + s[(1, 1)]),
            s[(0, 1)],
            0.0,
            0.0,
        ],
        _ => [
            s[(0, 0)],
            s[(1, 1)],
            s[(2, 2)],
            s[(0, 1)],
            s[(0, 2)],
            s[(1, 2)],
        ],
    }
}

/// The tensor padded to 3x3 with zeros.
#[inline]
fn pad3<const D: usize>(t: &Tensor<D>) -> Matrix3<f64> {
    let mut m = Matrix3::zeros();
    for a in 0..D {
        for b in 0..D {
            m[(a, b)] = t[(a, b)];
        }
    }
    m
}

/// Largest principal value of a symmetric tensor (in the plane for `D < 3`).
#[inline]
pub fn max_principal<const D: usize>(t: &Tensor<D>) -> f64 {
    match D {
        1 => t[(0, 0)],
        2 => {
            let (a, b, c) = (t[(0, 0)], t[(1, 1)], t[(0, 1)]);
            let mean = 0.5 * (a + b);
            let r = (0.25 * (a - b) * (a - b) + c * c).sqrt();
            mean + r
        }
        _ => pad3(t).symmetric_eigenvalues().max(),
    }
}

/// An upper bound of [`max_principal`] that costs a few multiplications
/// where the exact value is an eigenvalue problem (3D): with `m = tr(t) / 3`
/// and `q = |t - m I|^2` (Frobenius), every principal value is at most
/// `m + sqrt(2 q / 3)`, because the deviator's principal values sum to zero
/// and their squares to `q` (equality where the tensor is axisymmetric
/// about its largest principal axis, as a uniaxial tension). It is
/// raised by 1e-10 of the tensor's scale so that it bounds the eigen
/// solver's rounded value too. In fewer dimensions, the exact value.
#[inline]
pub fn max_principal_bound<const D: usize>(t: &Tensor<D>) -> f64 {
    if D < 3 {
        return max_principal(t);
    }
    let m = t.trace() / 3.0;
    let mut q = 0.0;
    for a in 0..D {
        for b in 0..D {
            let x = if a == b { t[(a, b)] - m } else { t[(a, b)] };
            q += x * x;
        }
    }
    let r = (2.0 * q / 3.0).sqrt();
    m + r + 1e-10 * (m.abs() + q.sqrt())
}

/// Artificial stress of Monaghan (2000) and Gray, Monaghan & Swift (2001):
/// in the principal frame of `sigma`, `R'_aa = -epsilon sigma'_aa / rho^2`
/// where `sigma'_aa > 0` (tension) and 0 otherwise, rotated back.
pub fn artificial_stress<const D: usize>(sigma: &Tensor<D>, rho: f64, epsilon: f64) -> Tensor<D> {
    let scale = -epsilon / (rho * rho);
    let mut out = Tensor::<D>::zeros();
    if D == 1 {
        if sigma[(0, 0)] > 0.0 {
            out[(0, 0)] = scale * sigma[(0, 0)];
        }
        return out;
    }
    let eig = pad3(sigma).symmetric_eigen();
    for k in 0..3 {
        let lam = eig.eigenvalues[k];
        if lam <= 0.0 {
            continue;
        }
        let e = eig.eigenvectors.column(k);
        for a in 0..D {
            for b in 0..D {
                out[(a, b)] += scale * lam * e[a] * e[b];
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vector;

    /// A symmetric 3D tensor from six numbers.
    fn sym(xx: f64, yy: f64, zz: f64, xy: f64, xz: f64, yz: f64) -> Tensor<3> {
        Tensor::<3>::new(xx, xy, xz, xy, yy, yz, xz, yz, zz)
    }

    /// The bound lies above the eigen solver's largest value for stresses of
    /// every kind (compression, tension, shear, axisymmetric where it is
    /// tight, a rotated uniaxial tension, scales from a pascal to 100 GPa),
    /// and meets it where the tensor is axisymmetric about its largest
    /// principal axis.
    #[test]
    fn principal_bound_is_above_the_exact_value_and_tight_when_axisymmetric() {
        let mut cases = vec![
            sym(0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
            sym(-1e9, -1e9, -1e9, 0.0, 0.0, 0.0),
            sym(2e6, -1e6, -1e6, 0.0, 0.0, 0.0),
            sym(-2e6, 1e6, 1e6, 0.0, 0.0, 0.0),
            sym(0.0, 0.0, 0.0, 3e7, 0.0, 0.0),
            sym(1.0, 1.0, 1.0, 1.0, 1.0, 1.0),
        ];
        // Uniaxial tension along a tilted axis n: t = s n n^T (axisymmetric).
        let n = Vector::<3>::new(0.3, -0.5, 0.81).normalize();
        cases.push((n * n.transpose()) * 4.2e8);
        // A fixed pseudo-random sweep over six orders of magnitude.
        let mut x = 0.271_828_4_f64 * 1.1;
        let mut next = || {
            x = (x * 997.0 + 0.123).fract();
            2.0 * x - 1.0
        };
        for k in 0..2000 {
            let scale = 10f64.powi(k % 12);
            let (a, b, c, d, e, f) = (next(), next(), next(), next(), next(), next());
            cases.push(sym(a, b, c, d, e, f) * scale);
        }
        for (k, t) in cases.iter().enumerate() {
            let exact = max_principal(t);
            let bound = max_principal_bound(t);
            assert!(
                bound >= exact,
                "case {k}: bound {bound:e} below exact {exact:e}"
            );
        }
        for (t, exact) in [(&cases[2], 2e6), (&cases[6], 4.2e8)] {
            let bound = max_principal_bound(t);
            assert!(
                (bound - exact).abs() <= 1e-9 * exact,
                "{bound:e} against {exact:e}"
            );
        }
    }
}

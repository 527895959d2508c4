//! SPH smoothing kernels with compact support.
//!
//! **Convention:** `h` is the *support radius*: `W(r, h) = 0` for `r >= h`.
//! This is the convention of the paper's code (Maindl et al. 2015, Sect. 3:
//! `h ~ 70 km` at 35 km particle spacing, i.e. about two spacings), and of
//! miluphcuda. Monaghan's classic cubic spline with smoothing length `h_M`
//! is the same function with `h = 2 h_M`.
//!
//! Each kernel is written as `W(r, h) = sigma_D / h^D * f(q)`, `q = r / h`,
//! with `sigma_D` chosen so that the integral over `R^D` is one.

use crate::math::Vector;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// The kernels shatter offers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Kernel {
    /// The cubic B-spline M4 (Monaghan & Lattanzio 1985), as in the paper's code.
    CubicSpline,
    /// Wendland C2 (Wendland 1995; Dehnen & Aly 2012): no pairing instability,
    /// smoother gradient; in 1D the C2 function `(1-q)^3 (1+3q)`.
    WendlandC2,
}

impl Kernel {
    /// Normalisation `sigma_D` for support radius one.
    fn sigma(self, dim: usize) -> f64 {
        match (self, dim) {
            (Kernel::CubicSpline, 1) => 4.0 / 3.0,
            (Kernel::CubicSpline, 2) => 40.0 / (7.0 * PI),
            (Kernel::CubicSpline, 3) => 8.0 / PI,
            (Kernel::WendlandC2, 1) => 5.0 / 4.0,
            (Kernel::WendlandC2, 2) => 7.0 / PI,
            (Kernel::WendlandC2, 3) => 21.0 / (2.0 * PI),
            _ => panic!("kernel dimension must be 1, 2 or 3, got {dim}"),
        }
    }

    /// Shape `f(q)` and its derivative `df/dq` for `0 <= q`.
    #[inline]
    fn shape(self, q: f64, dim: usize) -> (f64, f64) {
        if q >= 1.0 {
            return (0.0, 0.0);
        }
        match self {
            Kernel::CubicSpline => {
                if q < 0.5 {
                    (6.0 * q * q * q - 6.0 * q * q + 1.0, 18.0 * q * q - 12.0 * q)
                } else {
                    let t = 1.0 - q;
                    (2.0 * t * t * t, -6.0 * t * t)
                }
            }
            Kernel::WendlandC2 => {
                let t = 1.0 - q;
                if dim == 1 {
                    // (1-q)^3 (1+3q); derivative -12 q (1-q)^2
                    (t * t * t * (1.0 + 3.0 * q), -12.0 * q * t * t)
                } else {
                    // (1-q)^4 (1+4q); derivative -20 q (1-q)^3
                    let t3 = t * t * t;
                    (t3 * t * (1.0 + 4.0 * q), -20.0 * q * t3)
                }
            }
        }
    }

    /// Second derivative `d2f/dq2` of the shape for `0 <= q < 1` (zero
    /// beyond): only the lattice analysis needs it
    /// (`crate::analytic::lattice`), not the solver.
    fn shape_d2(self, q: f64, dim: usize) -> f64 {
        if q >= 1.0 {
            return 0.0;
        }
        let t = 1.0 - q;
        match self {
            Kernel::CubicSpline if q < 0.5 => 36.0 * q - 12.0,
            Kernel::CubicSpline => 12.0 * t,
            // d/dq of -12 q (1-q)^2 and of -20 q (1-q)^3.
            Kernel::WendlandC2 if dim == 1 => -12.0 * t * (1.0 - 3.0 * q),
            Kernel::WendlandC2 => -20.0 * t * t * (1.0 - 4.0 * q),
        }
    }

    /// Kernel value `W(r, h)` in `dim` dimensions [m^-dim].
    #[inline]
    pub fn w(self, r: f64, h: f64, dim: usize) -> f64 {
        let (f, _) = self.shape(r / h, dim);
        self.sigma(dim) / h.powi(dim as i32) * f
    }

    /// Radial derivative `dW/dr` [m^-(dim+1)].
    #[inline]
    pub fn dw_dr(self, r: f64, h: f64, dim: usize) -> f64 {
        let (_, df) = self.shape(r / h, dim);
        self.sigma(dim) / h.powi(dim as i32 + 1) * df
    }

    /// Second radial derivative `d2W/dr2` [m^-(dim+2)].
    pub fn d2w_dr2(self, r: f64, h: f64, dim: usize) -> f64 {
        self.sigma(dim) / h.powi(dim as i32 + 2) * self.shape_d2(r / h, dim)
    }

    /// Gradient of `W(|x_i - x_j|, h)` with respect to `x_i`, given
    /// `dx = x_i - x_j` and `r = |dx|`. Exactly antisymmetric in `dx`.
    #[inline]
    pub fn grad_w<const D: usize>(self, dx: &Vector<D>, r: f64, h: f64) -> Vector<D> {
        if r <= 0.0 {
            return Vector::<D>::zeros();
        }
        dx * (self.dw_dr(r, h, D) / r)
    }
}

/// Neighbours per batch of the pair loops (`hydro::PairBatch`) and of the
/// correction pass: the slices [`KernelEval::dw_dr_over_r_batch`] is given.
pub const BATCH: usize = 32;

/// Precomputed kernel for a fixed `h` and dimension: the hot loops call this
/// so the normalisation and powers of `h` are evaluated once per step.
#[derive(Clone, Copy, Debug)]
pub struct KernelEval<const D: usize> {
    kernel: Kernel,
    inv_h: f64,
    w_norm: f64,
    grad_norm: f64,
}

impl<const D: usize> KernelEval<D> {
    pub fn new(kernel: Kernel, h: f64) -> Self {
        let sigma = kernel.sigma(D);
        Self {
            kernel,
            inv_h: 1.0 / h,
            w_norm: sigma / h.powi(D as i32),
            grad_norm: sigma / h.powi(D as i32 + 1),
        }
    }

    #[inline]
    pub fn w(&self, r: f64) -> f64 {
        self.w_norm * self.kernel.shape(r * self.inv_h, D).0
    }

    /// `dW/dr / r`, the factor that turns `dx` into the gradient.
    #[inline]
    pub fn dw_dr_over_r(&self, r: f64) -> f64 {
        if r <= 0.0 {
            return 0.0;
        }
        self.grad_norm * self.kernel.shape(r * self.inv_h, D).1 / r
    }

    /// [`Self::dw_dr_over_r`] of every `r[k]` into `out[k]`. The kernel is
    /// chosen once and the branches become selects, so the loop vectorises;
    /// each value is computed with the same operations as the scalar form,
    /// hence has the same bits.
    #[inline]
    pub fn dw_dr_over_r_batch(&self, r: &[f64], out: &mut [f64]) {
        let (g, inv_h) = (self.grad_norm, self.inv_h);
        let n = r.len().min(out.len());
        let (r, out) = (&r[..n], &mut out[..n]);
        match self.kernel {
            Kernel::CubicSpline => {
                for k in 0..n {
                    let q = r[k] * inv_h;
                    let t = 1.0 - q;
                    let inner = 18.0 * q * q - 12.0 * q;
                    let outer = -6.0 * t * t;
                    let df = if q < 0.5 { inner } else { outer };
                    let df = if q >= 1.0 { 0.0 } else { df };
                    out[k] = if r[k] <= 0.0 { 0.0 } else { g * df / r[k] };
                }
            }
            Kernel::WendlandC2 => {
                for k in 0..n {
                    let q = r[k] * inv_h;
                    let t = 1.0 - q;
                    let df = if D == 1 {
                        -12.0 * q * t * t
                    } else {
                        let t3 = t * t * t;
                        -20.0 * q * t3
                    };
                    let df = if q >= 1.0 { 0.0 } else { df };
                    out[k] = if r[k] <= 0.0 { 0.0 } else { g * df / r[k] };
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The batched gradient factor has the scalar one's bits, at the
    /// branch points too.
    #[test]
    fn batch_gradient_matches_scalar_bit_for_bit() {
        let h = 7.0e4;
        let r: Vec<f64> = (0..200)
            .map(|k| k as f64 * 0.006 * h)
            .chain([0.5 * h, h, 0.0, 1.5 * h])
            .collect();
        for kernel in [Kernel::CubicSpline, Kernel::WendlandC2] {
            fn check<const D: usize>(kernel: Kernel, h: f64, r: &[f64]) {
                let k = KernelEval::<D>::new(kernel, h);
                let mut out = vec![f64::NAN; r.len()];
                k.dw_dr_over_r_batch(r, &mut out);
                for (x, y) in r.iter().zip(&out) {
                    assert_eq!(
                        y.to_bits(),
                        k.dw_dr_over_r(*x).to_bits(),
                        "{kernel:?} {D}D r {x}"
                    );
                }
            }
            check::<1>(kernel, h, &r);
            check::<2>(kernel, h, &r);
            check::<3>(kernel, h, &r);
        }
    }

    /// `d2W/dr2` is the derivative of `dW/dr` (central differences, away
    /// from the cubic spline's joint at q = 1/2 where it jumps).
    #[test]
    fn second_derivative_is_the_derivative_of_the_first() {
        let (h, e) = (2.0, 1e-6);
        for k in [Kernel::CubicSpline, Kernel::WendlandC2] {
            for d in 1..=3 {
                for q in [0.05, 0.2, 0.4, 0.6, 0.8, 0.95, 1.2] {
                    let r = q * h;
                    let fd = (k.dw_dr(r + e, h, d) - k.dw_dr(r - e, h, d)) / (2.0 * e);
                    let exact = k.d2w_dr2(r, h, d);
                    assert!((fd - exact).abs() < 1e-7, "{k:?} {d}D q {q}: {fd} {exact}");
                }
            }
        }
    }

    #[test]
    fn support_radius_convention() {
        for k in [Kernel::CubicSpline, Kernel::WendlandC2] {
            for d in 1..=3 {
                assert_eq!(k.w(1.0, 1.0, d), 0.0);
                assert!(k.w(0.999, 1.0, d) > 0.0);
            }
        }
    }
}

//! Kernel properties: normalisation in 1, 2 and 3D, compact support,
//! symmetry, gradient antisymmetry and gradient = derivative of the value.

use nalgebra::SVector;
use proptest::prelude::*;
use shatter::kernel::{Kernel, KernelEval};
use std::f64::consts::PI;

const KERNELS: [Kernel; 2] = [Kernel::CubicSpline, Kernel::WendlandC2];

/// Integral of W over R^d by the radial quadrature `int W(r) S_d r^(d-1) dr`
/// (S_d the surface of the unit sphere), Simpson's rule on 20k intervals.
fn radial_integral(k: Kernel, h: f64, d: usize) -> f64 {
    let surface = match d {
        1 => 2.0,
        2 => 2.0 * PI,
        3 => 4.0 * PI,
        _ => unreachable!(),
    };
    let n = 20_000;
    let dr = h / n as f64;
    let f = |r: f64| k.w(r, h, d) * surface * r.powi(d as i32 - 1);
    let mut s = f(0.0) + f(h);
    for i in 1..n {
        s += f(i as f64 * dr) * if i % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * dr / 3.0
}

#[test]
fn normalised_in_every_dimension() {
    for k in KERNELS {
        for d in 1..=3 {
            for h in [1e-3, 1.0, 7.0e4] {
                let integral = radial_integral(k, h, d);
                assert!(
                    (integral - 1.0).abs() < 1e-9,
                    "{k:?} in {d}D, h = {h}: integral {integral}"
                );
            }
        }
    }
}

#[test]
fn precomputed_kernel_matches_direct_evaluation() {
    for k in KERNELS {
        let e = KernelEval::<3>::new(k, 2.5);
        for r in [0.0, 0.3, 1.2, 1.25, 2.0, 2.49, 2.5, 3.0] {
            assert!((e.w(r) - k.w(r, 2.5, 3)).abs() <= 1e-15 * k.w(0.0, 2.5, 3));
            if r > 0.0 {
                assert!(
                    (e.dw_dr_over_r(r) - k.dw_dr(r, 2.5, 3) / r).abs()
                        <= 1e-14 * k.dw_dr(1.0, 2.5, 3).abs()
                );
            }
        }
    }
}

proptest! {
    #[test]
    fn zero_outside_support_and_non_negative(r in 0.0f64..3.0, h in 0.1f64..2.0, d in 1usize..=3, which in 0usize..2) {
        let k = KERNELS[which];
        let w = k.w(r, h, d);
        prop_assert!(w >= 0.0);
        if r >= h { prop_assert_eq!(w, 0.0); prop_assert_eq!(k.dw_dr(r, h, d), 0.0); }
    }

    #[test]
    fn gradient_is_antisymmetric_and_value_symmetric(
        a in prop::array::uniform3(-1.0f64..1.0), b in prop::array::uniform3(-1.0f64..1.0),
        h in 0.2f64..2.0, which in 0usize..2,
    ) {
        let k = KERNELS[which];
        let (xa, xb) = (SVector::<f64, 3>::from(a), SVector::<f64, 3>::from(b));
        let (dab, dba) = (xa - xb, xb - xa);
        let r = dab.norm();
        prop_assert_eq!(k.w(r, h, 3), k.w(dba.norm(), h, 3));
        let (gab, gba) = (k.grad_w(&dab, r, h), k.grad_w(&dba, dba.norm(), h));
        // Exact in floating point: the pair forces cancel bit for bit.
        prop_assert_eq!(gab, -gba);
    }

    #[test]
    fn derivative_matches_finite_difference(q in 0.02f64..0.98, h in 0.5f64..2.0, d in 1usize..=3, which in 0usize..2) {
        let k = KERNELS[which];
        let r = q * h;
        let eps = 1e-6 * h;
        let fd = (k.w(r + eps, h, d) - k.w(r - eps, h, d)) / (2.0 * eps);
        let an = k.dw_dr(r, h, d);
        let scale = k.dw_dr(0.5 * h, h, d).abs();
        prop_assert!((fd - an).abs() <= 1e-6 * scale, "fd {} analytic {}", fd, an);
    }
}

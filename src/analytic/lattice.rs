//! The speed of sound that standard SPH gives on a lattice: why a fixed
//! support misplaces a rarefaction's states (docs/validation.md, "Toro's
//! test 3" and "Equal spacing's Sod error is the kernel support").
//!
//! Linearise the 1D momentum equation `a_i = -sum_j m (p_i / rho_i^2 +
//! p_j / rho_j^2) dW_ij/dx_i` (the paper's eq. 11 without strength) with
//! the kernel-sum density, or the continuity equation, which has the same
//! linear rate, for an adiabatic gas on an infinite lattice of spacing
//! `dx = m / rho`, displaced by `xi_j ~ exp(i k x_j)`. Writing `V = m /
//! rho`, `y_j = x_i - x_j` and `W'`, `W''` for the radial derivatives:
//!
//! `omega^2 = (c^2 - 2 p / rho) sigma^2 + 2 (p / rho) tau`, with `sigma =
//! sum_j V W'(y_j) sin(k y_j)` and `tau = sum_j V W''(y_j) (1 - cos(k
//! y_j))`,
//!
//! the von Neumann analysis of Swegle, Hicks & Attaway (1995), Balsara (1995)
//! and Morris (1996); Dehnen & Aly (2012) take it to 3D. With `p < 0` the
//! `tau` term is Swegle's tensile instability. For long waves `sigma -> -k
//! S` and `tau -> k^2 T / 2` with the lattice sums
//!
//! `S = -sum_j V y_j W'(y_j)` and `T = sum_j V y_j^2 W''(y_j)`,
//!
//! so `(c_eff / c)^2 = S^2 + (p / (rho c^2)) (T - 2 S^2)`. The continuum has
//! `S = 1` and `T = 2` (integrate by parts), hence `c_eff = c`; a lattice
//! of a few spacings per support does not, and since the term carries the
//! pressure itself, not its perturbation, the error is large: the cubic
//! spline at 3 spacings has `T = 1.58`, and an ideal gas of `gamma = 1.4`
//! (`p / (rho c^2) = 1 / gamma`) sounds at 0.843 c there.
//!
//! The kernel-sum density has a lattice error of its own, the zeroth sum
//! [`kernel_sum_1d`], which the corrected gradient does not touch.

use crate::kernel::Kernel;

/// The lattice sums `S` and `T` of a 1D lattice whose kernel support covers
/// `support_spacings` spacings (1 and 2 in the continuum).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LatticeSums {
    pub s: f64,
    pub t: f64,
}

/// `S` and `T` for `kernel` with a support radius of `support_spacings`
/// lattice spacings (unit spacing and volume; both sums are dimensionless).
pub fn lattice_sums_1d(kernel: Kernel, support_spacings: f64) -> LatticeSums {
    let h = support_spacings;
    let reach = h.ceil() as i64;
    let (mut s, mut t) = (0.0, 0.0);
    // Pairs `j` and `-j` are equal, so sum one side twice.
    for j in 1..=reach {
        let y = j as f64;
        s -= 2.0 * y * kernel.dw_dr(y, h, 1);
        t += 2.0 * y * y * kernel.d2w_dr2(y, h, 1);
    }
    LatticeSums { s, t }
}

/// The kernel sum `N = sum_j V W(y_j)` of a 1D lattice whose kernel support
/// covers `support_spacings` spacings: the kernel-sum density `sum_j m
/// W_ij` over the lattice's `m / dx` (1 in the continuum). A fixed support
/// over a gas that expands or compresses changes the spacings it covers,
/// so the kernel sum reads each uniform state high or low by `N - 1`, at
/// every resolution: +0.41 % at 3 spacings and +0.10 % at 2.3 for the cubic
/// spline (Toro's test 3's star state, docs/validation.md).
pub fn kernel_sum_1d(kernel: Kernel, support_spacings: f64) -> f64 {
    let h = support_spacings;
    let reach = h.ceil() as i64;
    // The self term once, then pairs `j` and `-j`.
    let mut n = kernel.w(0.0, h, 1);
    for j in 1..=reach {
        n += 2.0 * kernel.w(j as f64, h, 1);
    }
    n
}

/// Long-wave sound speed of standard SPH on the lattice over the true one,
/// `c_eff / c`, for a gas with `p / (rho c^2) = p_over_rho_c2` (`1 / gamma`
/// for an ideal gas).
pub fn sound_speed_ratio_1d(kernel: Kernel, support_spacings: f64, p_over_rho_c2: f64) -> f64 {
    let LatticeSums { s, t } = lattice_sums_1d(kernel, support_spacings);
    (s * s + p_over_rho_c2 * (t - 2.0 * s * s)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Many spacings per support approach the continuum's sums and sound.
    #[test]
    fn a_wide_support_has_the_continuum_s_sums() {
        for k in [Kernel::CubicSpline, Kernel::WendlandC2] {
            let LatticeSums { s, t } = lattice_sums_1d(k, 40.37);
            assert!((s - 1.0).abs() < 1e-3, "{k:?} S {s}");
            assert!((t - 2.0).abs() < 1e-2, "{k:?} T {t}");
            let ratio = sound_speed_ratio_1d(k, 40.37, 1.0 / 1.4);
            assert!((ratio - 1.0).abs() < 1e-3, "{k:?} {ratio}");
        }
    }

    /// The cubic B-spline's knots lie half a support apart, so with an even
    /// number of spacings per support they fall on lattice points; the
    /// summands are then polynomials between lattice points, and the sum
    /// equals the integral (Euler-Maclaurin's jump terms telescope to
    /// zero): no error at 2, 4 and 6 spacings, the supports in between
    /// sound off (3 spacings: T = 1.58).
    #[test]
    fn the_cubic_spline_is_exact_at_even_spacings_and_off_between() {
        for n in [2.0, 4.0, 6.0] {
            let LatticeSums { s, t } = lattice_sums_1d(Kernel::CubicSpline, n);
            assert!(
                (s - 1.0).abs() < 1e-12 && (t - 2.0).abs() < 1e-12,
                "{n}: {s} {t}"
            );
        }
        let LatticeSums { s, t } = lattice_sums_1d(Kernel::CubicSpline, 3.0);
        assert!((t - 1.5802).abs() < 1e-4, "{s} {t}");
        let ratio = sound_speed_ratio_1d(Kernel::CubicSpline, 3.0, 1.0 / 1.4);
        assert!((ratio - 0.843).abs() < 1e-3, "{ratio}");
    }

    /// The kernel sum has the continuum's 1 on a wide support, and for the
    /// cubic spline at even spacings (the knots on lattice points, as
    /// above); between them it reads high.
    #[test]
    fn the_kernel_sum_is_one_in_the_continuum_and_off_between_knots() {
        for k in [Kernel::CubicSpline, Kernel::WendlandC2] {
            let n = kernel_sum_1d(k, 40.37);
            assert!((n - 1.0).abs() < 1e-4, "{k:?} {n}");
        }
        for spacings in [2.0, 4.0, 6.0] {
            let n = kernel_sum_1d(Kernel::CubicSpline, spacings);
            assert!((n - 1.0).abs() < 1e-12, "{spacings}: {n}");
        }
        let at = |spacings| kernel_sum_1d(Kernel::CubicSpline, spacings) - 1.0;
        assert!((at(3.0) - 4.12e-3).abs() < 1e-5, "{}", at(3.0));
        assert!((at(2.3) - 1.00e-3).abs() < 1e-5, "{}", at(2.3));
    }
}

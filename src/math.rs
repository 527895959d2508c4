//! Small fixed-size linear algebra, set once for the whole crate.
//!
//! The solver is generic over the spatial dimension `D` (1, 2 or 3) so the
//! classic 1D/2D validation problems run as published while the planetesimal
//! scenes are 3D. All arithmetic is `f64` in SI units.

use nalgebra::{SMatrix, SVector};

/// A position, velocity or acceleration in `D` dimensions.
pub type Vector<const D: usize> = SVector<f64, D>;
/// A rank-2 tensor (strain rate, stress) in `D` dimensions.
pub type Tensor<const D: usize> = SMatrix<f64, D, D>;

/// Newton's gravitational constant [m^3 kg^-1 s^-2] (CODATA 2018).
pub const G_SI: f64 = 6.674_30e-11;

/// Sums `values` in a fixed order of fixed-size chunks so the result is
/// bit-identical whatever the thread count (rayon's own `sum` splits work
/// adaptively, which changes the rounding).
pub fn deterministic_sum<I>(values: I) -> f64
where
    I: IntoIterator<Item = f64>,
{
    // Pairwise-by-chunk summation: exact order fixed by the input order.
    let mut total = 0.0;
    let mut chunk = 0.0;
    for (k, v) in values.into_iter().enumerate() {
        chunk += v;
        if k % 1024 == 1023 {
            total += chunk;
            chunk = 0.0;
        }
    }
    total + chunk
}

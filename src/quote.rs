//! How numbers are written for people: in messages, and in the CSV files a
//! run writes (`summary.csv`, snapshots, a sweep's catalog).
//!
//! Rust prints an `f64` in full positional notation, so an error about
//! `--set time.t_end_s=-1e308` would quote a 309-digit number, and a Ceres-mass
//! body's kinetic energy filled a summary column with 27 digits, most of them
//! zeros. [`Num`] keeps ordinary magnitudes as typed and switches to
//! scientific notation outside them; both forms are the shortest that read
//! back to the same value, so a file read back holds the run's exact bits.

use std::fmt;

/// A real number for a message: `0.3`, `2500`, `1e308`, `1e-320`, `inf`,
/// `NaN`. An `f32` is written in its own digits (`0.1`, not `0.10000000149`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num<T = f64>(pub T);

impl<T> fmt::Display for Num<T>
where
    T: Copy + Into<f64> + fmt::Display + fmt::LowerExp,
{
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let x: f64 = self.0.into();
        let plain = x == 0.0 || !x.is_finite() || (1e-4..1e15).contains(&x.abs());
        if plain {
            write!(f, "{}", self.0)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Num;

    #[test]
    fn ordinary_numbers_read_as_typed_and_extreme_ones_stay_short() {
        let cases = [
            (0.3, "0.3"),
            (2500.0, "2500"),
            (-1.0, "-1"),
            (0.0, "0"),
            (1e-4, "0.0001"),
            (1e308, "1e308"),
            (-1e308, "-1e308"),
            (1e-320, "1e-320"),
            (18446744073709551616.0, "1.8446744073709552e19"),
            (f64::INFINITY, "inf"),
            (f64::NAN, "NaN"),
        ];
        for (x, shown) in cases {
            assert_eq!(Num(x).to_string(), shown, "{x:e}");
            if x.is_finite() {
                assert_eq!(shown.parse::<f64>().unwrap(), x, "{shown} reads back");
            }
        }
        assert_eq!(Num(0.1f32).to_string(), "0.1");
        assert_eq!(Num(1e30f32).to_string(), "1e30");
    }
}

//! Bounds on the starting state that no valid set-up reaches: inputs
//! beyond them (a typo of exponents, most likely) ran with exit 0 and
//! reported infinite energies and NaN momenta.

use crate::quote::Num;

/// `x` to six significant digits, plain where that is short (1e-4 to
/// 1e8), else in exponent form: `1e300` for a typed 1e300, `5.15858e14`
/// for a speed computed from one.
fn short(x: f64) -> String {
    let r: f64 = format!("{x:.5e}").parse().unwrap_or(x);
    if r == 0.0 || !r.is_finite() || (1e-4..1e8).contains(&r.abs()) {
        format!("{r}")
    } else {
        format!("{r:e}")
    }
}

/// Speed of light in vacuum [m/s].
const LIGHT_SPEED_MPS: f64 = 299_792_458.0;

/// Fastest initial speed a set-up may give [m/s]: a tenth of the speed of
/// light. The solver is Newtonian, and at 0.1 c its kinetic energy
/// `m v^2 / 2` is already 0.75 % below the relativistic `(gamma - 1) m c^2`
/// (their ratio is `1 - 3 v^2 / (4 c^2)` to leading order).
pub const MAX_SPEED_MPS: f64 = 0.1 * LIGHT_SPEED_MPS;

/// Farthest start a collision or spheres set-up may give, in units of the
/// bodies' size (the sum of their radii): the paper starts at 5. At 1000
/// the gravity tree's finest cell (its box over 2^21) is a sixth of the
/// spacing of the finest lattice allowed (50 million particles of the
/// paper's bodies); farther, neighbouring particles begin to share cells,
/// and the approach alone outlasts any run.
pub const MAX_START_SEPARATION: f64 = 1000.0;

/// `Ok` where `speed_mps` (what `what` names, at `key`) is below
/// [`MAX_SPEED_MPS`].
pub(super) fn newtonian(key: &str, what: &str, speed_mps: f64) -> Result<(), (String, String)> {
    if speed_mps.abs() < MAX_SPEED_MPS {
        return Ok(());
    }
    Err((
        key.to_string(),
        format!(
            "{what} {} m/s; allowed: below 0.1 c = {} m/s (the solver is Newtonian: at 0.1 c its kinetic energy is already 0.75 % below the relativistic one)",
            short(speed_mps.abs()),
            Num(MAX_SPEED_MPS)
        ),
    ))
}

/// `Ok` where a start `separation` (in units of the bodies' size) is at
/// most [`MAX_START_SEPARATION`].
pub(super) fn near_enough(key: &str, what: &str, separation: f64) -> Result<(), (String, String)> {
    if separation <= MAX_START_SEPARATION {
        return Ok(());
    }
    Err((
        key.to_string(),
        format!(
            "{what} {} times the bodies' size (the sum of their radii); allowed: at most {} (the paper starts at 5): farther, the gravity tree no longer separates neighbouring particles at the largest particle counts, and the approach alone outlasts any run",
            short(separation),
            Num(MAX_START_SEPARATION)
        ),
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_speed_bound_is_a_tenth_of_light_and_names_the_key() {
        assert!(newtonian("k", "gives", 2.99e7).is_ok());
        assert!(newtonian("k", "gives", -2.99e7).is_ok());
        let (key, msg) = newtonian("setup.v", "gives", -3.0e7).unwrap_err();
        assert_eq!(key, "setup.v");
        assert!(
            msg.starts_with("gives 30000000 m/s; allowed: below 0.1 c = 29979245.8 m/s"),
            "{msg}"
        );
        assert!(newtonian("k", "gives", f64::INFINITY).is_err());
        let (_, msg) = newtonian("k", "gives", 5.158581751120586e14).unwrap_err();
        assert!(msg.starts_with("gives 5.15858e14 m/s;"), "{msg}");
        let (_, msg) = newtonian("k", "gives", 4.37e8).unwrap_err();
        assert!(msg.starts_with("gives 4.37e8 m/s;"), "{msg}");
    }

    #[test]
    fn the_separation_bound_allows_1000_sizes() {
        assert!(near_enough("k", "starts", 1000.0).is_ok());
        let (key, msg) = near_enough("impact.r0_km", "starts the bodies", 1000.5).unwrap_err();
        assert_eq!(key, "impact.r0_km");
        assert!(msg.contains("1000.5 times the bodies' size"), "{msg}");
    }
}

//! Maclaurin spheroids: the equilibrium figures of a homogeneous,
//! self-gravitating fluid in rigid rotation (Maclaurin 1742; Chandrasekhar
//! 1969, *Ellipsoidal Figures of Equilibrium*, Ch. 5). What a spinning
//! fluid body must settle into, and so a test of self-gravity, pressure and
//! rotation together that a collision's spinning remnants rely on.
//!
//! An oblate spheroid of equatorial semi-axis `a`, polar semi-axis `c = a
//! sqrt(1 - e^2)`, rotating at `Omega` about its short axis, is in
//! equilibrium when
//!
//! `Omega^2 / (pi G rho) = 2 sqrt(1 - e^2) (3 - 2 e^2) asin(e) / e^3
//!  - 6 (1 - e^2) / e^2`.
//!
//! Its angular momentum `L = 2/5 M a^2 Omega` (with `a^2 c` fixed by the
//! mass and density) grows monotonically along the sequence, so `L`, `M`
//! and `rho` fix the figure: [`MaclaurinSpheroid::with_angular_momentum`].

use std::f64::consts::PI;

/// `Omega^2 / (pi G rho)` of the Maclaurin spheroid of eccentricity `e` in
/// `[0, 1)`. Below `e = 0.2` the closed form cancels (its two terms are
/// `6 / e^2` apart from a result of `8/15 e^2`), so its series in `e^2`
/// is summed there instead (coefficients exact, through `e^18`; the two
/// agree to 1e-12 at the switch, tested).
pub fn omega_sq_over_pi_g_rho(e: f64) -> f64 {
    if e < 0.2 {
        return series(e);
    }
    let s = (1.0 - e * e).sqrt();
    2.0 * s * (3.0 - 2.0 * e * e) * e.asin() / e.powi(3) - 6.0 * (1.0 - e * e) / (e * e)
}

/// The closed form's series, `sum_k c_k e^(2k)` for `k = 1..9`.
fn series(e: f64) -> f64 {
    const C: [f64; 9] = [
        8.0 / 15.0,
        8.0 / 105.0,
        0.0,
        -64.0 / 3465.0,
        -1024.0 / 45045.0,
        -1024.0 / 45045.0,
        -16384.0 / 765_765.0,
        -8192.0 / 415_701.0,
        -262_144.0 / 14_549_535.0,
    ];
    let x = e * e;
    C.iter().rev().fold(0.0, |acc, c| (acc + c) * x)
}

/// A Maclaurin spheroid of given mass, density and eccentricity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MaclaurinSpheroid {
    pub mass_kg: f64,
    pub rho_kgm3: f64,
    pub eccentricity: f64,
    /// The gravitational constant it is in equilibrium with [m^3 kg^-1 s^-2].
    pub g_si: f64,
}

impl MaclaurinSpheroid {
    /// Radius of the sphere of the same volume, `(3 M / (4 pi rho))^(1/3)`
    /// \[m\]: the spheroid has `a^2 c` equal to its cube.
    pub fn volume_radius_m(&self) -> f64 {
        (3.0 * self.mass_kg / (4.0 * PI * self.rho_kgm3)).cbrt()
    }

    /// Equatorial semi-axis `a = R0 (1 - e^2)^(-1/6)` \[m\].
    pub fn equatorial_radius_m(&self) -> f64 {
        self.volume_radius_m() * (1.0 - self.eccentricity.powi(2)).powf(-1.0 / 6.0)
    }

    /// Polar semi-axis `c = a sqrt(1 - e^2)` \[m\].
    pub fn polar_radius_m(&self) -> f64 {
        self.equatorial_radius_m() * (1.0 - self.eccentricity.powi(2)).sqrt()
    }

    /// Angular velocity of the equilibrium rotation [rad/s].
    pub fn angular_velocity_radps(&self) -> f64 {
        (omega_sq_over_pi_g_rho(self.eccentricity) * PI * self.g_si * self.rho_kgm3).sqrt()
    }

    /// `L = 2/5 M a^2 Omega` [kg m^2/s].
    pub fn angular_momentum_kgm2ps(&self) -> f64 {
        0.4 * self.mass_kg * self.equatorial_radius_m().powi(2) * self.angular_velocity_radps()
    }

    /// The spheroid of mass `mass_kg` and density `rho_kgm3` that holds the
    /// angular momentum `l_kgm2ps`, by bisection in `e` (to 1e-14); `None`
    /// for a non-positive mass, density or `G`, or a negative or
    /// non-finite `L`.
    pub fn with_angular_momentum(
        l_kgm2ps: f64,
        mass_kg: f64,
        rho_kgm3: f64,
        g_si: f64,
    ) -> Option<Self> {
        let positive = |x: f64| x.is_finite() && x > 0.0;
        let valid = positive(mass_kg) && positive(rho_kgm3) && positive(g_si);
        if !(valid && l_kgm2ps.is_finite() && l_kgm2ps >= 0.0) {
            return None;
        }
        let at = |eccentricity| MaclaurinSpheroid {
            mass_kg,
            rho_kgm3,
            eccentricity,
            g_si,
        };
        // L grows without bound as e -> 1 (a ~ (1 - e^2)^(-1/6)).
        let (mut lo, mut hi) = (0.0_f64, 1.0 - 1e-15);
        if at(hi).angular_momentum_kgm2ps() < l_kgm2ps {
            return None;
        }
        while hi - lo > 1e-14 {
            let mid = 0.5 * (lo + hi);
            if at(mid).angular_momentum_kgm2ps() < l_kgm2ps {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        Some(at(0.5 * (lo + hi)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = 6.6743e-11;

    #[test]
    fn the_series_and_the_closed_form_agree_where_they_meet() {
        // The closed form is good to about 1e-13 from e = 0.2 on, and the
        // series' first omitted term is below 1e-10 of the sum up to 0.3.
        for e in [0.2, 0.25, 0.3] {
            let (s, c) = (series(e), omega_sq_over_pi_g_rho(e));
            assert!((s / c - 1.0).abs() < 1e-10, "e = {e}: {s} against {c}");
        }
        // The slow-rotation limit: Omega^2 / (pi G rho) = 8/15 e^2.
        let e = 1e-4;
        assert!((omega_sq_over_pi_g_rho(e) / (8.0 / 15.0 * e * e) - 1.0).abs() < 1e-8);
        assert_eq!(omega_sq_over_pi_g_rho(0.0), 0.0);
    }

    /// Chandrasekhar (1969), Ch. 5: the Jacobi ellipsoids branch off at
    /// e = 0.81267 with Omega^2 / (pi G rho) = 0.37423 and L = 0.30375 (G M^3
    /// a_bar)^(1/2); Omega^2 is greatest, 0.449331 pi G rho, at e = 0.92995.
    #[test]
    fn the_sequence_has_chandrasekhar_s_bifurcation_and_maximum() {
        assert!((omega_sq_over_pi_g_rho(0.81267) - 0.37423).abs() < 5e-6);
        assert!((omega_sq_over_pi_g_rho(0.92995) - 0.449331).abs() < 5e-7);
        let h = 1e-4;
        let slope = |e: f64| omega_sq_over_pi_g_rho(e + h) - omega_sq_over_pi_g_rho(e - h);
        assert!(slope(0.9295) > 0.0 && slope(0.9304) < 0.0);
        let (m, rho) = (9.43e20, 2700.0);
        let s = MaclaurinSpheroid {
            mass_kg: m,
            rho_kgm3: rho,
            eccentricity: 0.81267,
            g_si: G,
        };
        let unit = (G * m.powi(3) * s.volume_radius_m()).sqrt();
        assert!((s.angular_momentum_kgm2ps() / unit - 0.30375).abs() < 5e-6);
    }

    #[test]
    fn the_spheroid_of_an_angular_momentum_has_that_angular_momentum() {
        let (m, rho) = (9.43e20, 2700.0);
        for e in [0.05, 0.3, 0.6, 0.9, 0.99] {
            let s = MaclaurinSpheroid {
                mass_kg: m,
                rho_kgm3: rho,
                eccentricity: e,
                g_si: G,
            };
            let back =
                MaclaurinSpheroid::with_angular_momentum(s.angular_momentum_kgm2ps(), m, rho, G)
                    .unwrap();
            assert!((back.eccentricity - e).abs() < 1e-12, "{e}: {back:?}");
            // The volume is the sphere's of the same mass and density.
            let v = s.equatorial_radius_m().powi(2) * s.polar_radius_m();
            assert!((v / s.volume_radius_m().powi(3) - 1.0).abs() < 1e-14);
        }
        let none = MaclaurinSpheroid::with_angular_momentum(0.0, m, rho, G).unwrap();
        assert!(none.eccentricity < 1e-13);
        assert!(MaclaurinSpheroid::with_angular_momentum(-1.0, m, rho, G).is_none());
        assert!(MaclaurinSpheroid::with_angular_momentum(1e28, m, 0.0, G).is_none());
        assert!(MaclaurinSpheroid::with_angular_momentum(f64::NAN, m, rho, G).is_none());
    }
}

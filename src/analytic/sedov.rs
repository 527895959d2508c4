//! The Sedov-Taylor point explosion in a uniform medium of density `rho1`
//! (Sedov 1959; Taylor 1950): shock radius `R(t) = xi0 (E t^2 / rho1)^(1/5)`
//! in 3D.
//!
//! Rather than quote `xi0`, we integrate the similarity equations. With
//! `xi = r / R`, `v = R' phi(xi)`, `rho = rho1 psi(xi)`, `p = rho1 R'^2 pi(xi)`
//! and `R ~ t^(2/5)`, the Euler equations in spherical symmetry become
//!
//! - `(phi - xi) psi' + psi phi' = -2 psi phi / xi`
//! - `(phi - xi) phi' + pi' / psi = 3/2 phi`
//! - `(phi - xi) (pi'/pi - gamma psi'/psi) = 3`
//!
//! integrated from the strong-shock state at `xi = 1`
//! (`psi = (g+1)/(g-1)`, `phi = pi = 2/(g+1)`) towards the centre, and
//! energy conservation `E = 4 pi rho1 R'^2 R^3 I`,
//! `I = int_0^1 xi^2 (psi phi^2/2 + pi/(g-1)) dxi` gives
//! `xi0 = (25 / (16 pi I))^(1/5)`.

use std::f64::consts::PI;

/// The self-similar profile: `(xi, psi, phi, pi)` from the shock inwards.
#[derive(Clone, Debug)]
pub struct SedovSolution {
    pub gamma: f64,
    pub xi0: f64,
    pub profile: Vec<[f64; 4]>,
}

fn derivatives(g: f64, xi: f64, y: [f64; 3]) -> [f64; 3] {
    let [psi, phi, pi_] = y;
    let w = phi - xi;
    // Unknowns a = psi', b = phi', c = pi':
    //   w a + psi b           = -2 psi phi / xi
    //         w b + c / psi   = 1.5 phi
    //  -g w a / psi + w c / pi = 3
    // Eliminate: from eq 1, a = (-2 psi phi / xi - psi b) / w.
    // From eq 2, c = psi (1.5 phi - w b).
    // Into eq 3: -g (-2 psi phi/xi - psi b)/psi + w psi (1.5 phi - w b)/pi = 3
    //   => 2 g phi/xi + g b + 1.5 w psi phi / pi - w^2 psi b / pi = 3
    let b = (3.0 - 2.0 * g * phi / xi - 1.5 * w * psi * phi / pi_) / (g - w * w * psi / pi_);
    let a = (-2.0 * psi * phi / xi - psi * b) / w;
    let c = psi * (1.5 * phi - w * b);
    [a, b, c]
}

impl SedovSolution {
    /// Integrates the profile with `steps` RK4 steps in `ln xi` down to `xi = 1e-6`.
    pub fn new(gamma: f64, steps: usize) -> Self {
        let g = gamma;
        let mut y = [(g + 1.0) / (g - 1.0), 2.0 / (g + 1.0), 2.0 / (g + 1.0)];
        let (s0, s1) = (0.0f64, (1e-6f64).ln());
        let ds = (s1 - s0) / steps as f64;
        let mut profile = vec![[1.0, y[0], y[1], y[2]]];
        // d y / d s = xi * d y / d xi with s = ln xi.
        let f = |s: f64, y: [f64; 3]| {
            let xi = s.exp();
            let d = derivatives(g, xi, y);
            [xi * d[0], xi * d[1], xi * d[2]]
        };
        let integrand =
            |xi: f64, y: &[f64; 3]| xi * xi * (0.5 * y[0] * y[1] * y[1] + y[2] / (g - 1.0));
        // Energy integral by the trapezoidal rule in xi over the RK4 nodes.
        let mut energy = 0.0;
        let mut prev = (1.0, integrand(1.0, &y));
        for k in 0..steps {
            let s = s0 + k as f64 * ds;
            let add = |y: [f64; 3], d: [f64; 3], h: f64| {
                [y[0] + h * d[0], y[1] + h * d[1], y[2] + h * d[2]]
            };
            let k1 = f(s, y);
            let k2 = f(s + 0.5 * ds, add(y, k1, 0.5 * ds));
            let k3 = f(s + 0.5 * ds, add(y, k2, 0.5 * ds));
            let k4 = f(s + ds, add(y, k3, ds));
            for i in 0..3 {
                y[i] += ds / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
            let xi = (s + ds).exp();
            let cur = (xi, integrand(xi, &y));
            energy += 0.5 * (prev.1 + cur.1) * (prev.0 - cur.0);
            prev = cur;
            profile.push([xi, y[0], y[1], y[2]]);
        }
        let xi0 = (25.0 / (16.0 * PI * energy)).powf(0.2);
        Self {
            gamma,
            xi0,
            profile,
        }
    }

    /// Shock radius \[m\] for blast energy `e_j` \[J\] in density `rho1` [kg/m^3].
    pub fn shock_radius_m(&self, e_j: f64, rho1: f64, t_s: f64) -> f64 {
        self.xi0 * (e_j * t_s * t_s / rho1).powf(0.2)
    }

    /// Density [kg/m^3] at radius `r` and time `t`, linear in the profile.
    pub fn density(&self, e_j: f64, rho1: f64, t_s: f64, r: f64) -> f64 {
        rho1 * self.density_ratio(r / self.shock_radius_m(e_j, rho1, t_s))
    }

    /// `psi(xi) = rho / rho1` at `xi = r / R`, linear in the profile; 1
    /// ahead of the shock, the post-shock jump at it (the limit from
    /// inside, which an integral ending at the front needs).
    pub fn density_ratio(&self, xi: f64) -> f64 {
        if xi > 1.0 {
            return 1.0;
        }
        // Profile runs from xi = 1 downwards.
        let k = self.profile.partition_point(|p| p[0] > xi);
        if k == 0 {
            return self.profile[0][1];
        }
        if k >= self.profile.len() {
            return self.profile[self.profile.len() - 1][1];
        }
        let (a, b) = (self.profile[k - 1], self.profile[k]);
        let w = (xi - b[0]) / (a[0] - b[0]);
        b[1] + w * (a[1] - b[1])
    }
}

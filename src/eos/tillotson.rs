//! The Tillotson (1962) equation of state in the form of Melosh (1989), as
//! used by Maindl et al. (2015), Sect. 2.1, eqs. (7) and (8).
//!
//! Domains (Melosh 1989, which the paper follows):
//! - **compressed**, `rho >= rho0`: eq. (7) for any `u`;
//! - **cold expanded**, `rho < rho0` and `u <= E_iv`: eq. (7) as well, which
//!   gives *tension* (`mu_T < 0`). A strengthless material cannot sustain
//!   tension once it has expanded far, so [`Tillotson::evaluate_strengthless`]
//!   sets negative pressures to zero below `rho / rho0 < tension_cutoff_eta`
//!   (default 0.8, the cut Melosh 1989 suggests); between that limit and
//!   `rho0` the small tension that holds a body together at its reference
//!   density is kept;
//! - **expanded**, `rho < rho0` and `u >= E_cv`: eq. (8);
//! - **hybrid** (partial vaporisation), `rho < rho0`, `E_iv < u < E_cv`: the
//!   linear interpolation in `u` between eq. (7) and eq. (8) that the paper
//!   states.
//!
//! The sound speed is the isentropic one consistent with the pressure,
//! `c^2 = dp/drho|_u + p / rho^2 dp/du|_rho`, from analytic derivatives of
//! each branch (the interpolation's weights depend on `u`, which adds
//! `(p_8 - p_7) / (E_cv - E_iv)` to `dp/du`), floored at
//! `sound_speed_floor_mps` so that a particle in tension or in a cold dust
//! cloud still has a signal speed for the time step and the viscosity.

use serde::{Deserialize, Serialize};

/// Tillotson parameters, SI units (Table 1 of the paper gives basalt and ice).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tillotson {
    /// Reference density rho0 [kg/m^3].
    pub rho0_kgm3: f64,
    /// A \[Pa\] (the bulk modulus in Table 1).
    pub bulk_a_pa: f64,
    /// B \[Pa\].
    pub bulk_b_pa: f64,
    /// E_0 [J/kg].
    pub e0_jkg: f64,
    /// Specific energy of incipient vaporisation E_iv [J/kg].
    pub eiv_jkg: f64,
    /// Specific energy of complete vaporisation E_cv [J/kg].
    pub ecv_jkg: f64,
    /// Dimensionless a.
    pub a: f64,
    /// Dimensionless b.
    pub b: f64,
    /// Dimensionless alpha_T.
    pub alpha: f64,
    /// Dimensionless beta_T.
    pub beta: f64,
    /// Below `rho / rho0` = this value a strengthless (hydro) material carries
    /// no tension in the cold expanded state (Melosh 1989: 0.8).
    #[serde(default = "default_cutoff")]
    pub tension_cutoff_eta: f64,
    /// Lower bound of the sound speed [m/s].
    pub sound_speed_floor_mps: f64,
}

fn default_cutoff() -> f64 {
    0.8
}

/// Which branch of the Tillotson EOS applies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Domain {
    Compressed,
    ColdExpanded,
    Hybrid,
    Expanded,
    /// Not Tillotson: the ideal gas of the validation problems.
    IdealGas,
    /// Not Tillotson: the linear elastic EOS of the elastic test problems.
    LinearElastic,
}

impl Domain {
    pub fn as_str(self) -> &'static str {
        match self {
            Domain::Compressed => "compressed",
            Domain::ColdExpanded => "cold-expanded",
            Domain::Hybrid => "hybrid",
            Domain::Expanded => "expanded",
            Domain::IdealGas => "ideal-gas",
            Domain::LinearElastic => "linear-elastic",
        }
    }
}

/// Pressure, its partial derivatives and the domain, before any cut.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Branch {
    pub p: f64,
    pub dp_drho: f64,
    pub dp_du: f64,
}

impl Tillotson {
    /// `omega = 1 + u / (E0 eta^2)` of eqs. (7) and (8). At `u = 0` it is 1
    /// at every density, also where `eta^2` underflows to zero (below about
    /// 1e-320 kg/m^3 for basalt), where the quotient would be 0/0 and the
    /// pressure NaN; elsewhere the two forms have the same bits.
    #[inline]
    fn omega(&self, eta: f64, u: f64) -> f64 {
        if u == 0.0 {
            1.0
        } else {
            1.0 + u / (self.e0_jkg * eta * eta)
        }
    }

    /// Eq. (7): compressed and cold expanded states.
    pub fn eq7(&self, rho: f64, u: f64) -> Branch {
        let eta = rho / self.rho0_kgm3;
        let mu = eta - 1.0;
        let omega = self.omega(eta, u);
        let p =
            (self.a + self.b / omega) * rho * u + self.bulk_a_pa * mu + self.bulk_b_pa * mu * mu;
        // d omega / d rho = -2 (omega - 1) / rho; d omega / d u = 1 / (E0 eta^2)
        let dp_drho = self.a * u
            + self.b * u / omega
            + 2.0 * self.b * u * (omega - 1.0) / (omega * omega)
            + (self.bulk_a_pa + 2.0 * self.bulk_b_pa * mu) / self.rho0_kgm3;
        let dp_du =
            self.a * rho + self.b * rho / omega - self.b * rho * (omega - 1.0) / (omega * omega);
        Branch { p, dp_drho, dp_du }
    }

    /// Eq. (8): expanded (vaporised) states.
    pub fn eq8(&self, rho: f64, u: f64) -> Branch {
        let eta = rho / self.rho0_kgm3;
        let mu = eta - 1.0;
        let omega = self.omega(eta, u);
        let z = self.rho0_kgm3 / rho - 1.0;
        let dz_drho = -self.rho0_kgm3 / (rho * rho);
        let e_beta = (-self.beta * z).exp();
        let e_alpha = (-self.alpha * z * z).exp();
        let t = self.b * rho * u / omega + self.bulk_a_pa * mu * e_beta;
        let p = self.a * rho * u + t * e_alpha;
        let dt_drho = self.b * u / omega
            + 2.0 * self.b * u * (omega - 1.0) / (omega * omega)
            + self.bulk_a_pa / self.rho0_kgm3 * e_beta
            - self.bulk_a_pa * mu * e_beta * self.beta * dz_drho;
        let de_drho = -e_alpha * 2.0 * self.alpha * z * dz_drho;
        let dp_drho = self.a * u + dt_drho * e_alpha + t * de_drho;
        let dp_du = self.a * rho
            + (self.b * rho / omega - self.b * rho * (omega - 1.0) / (omega * omega)) * e_alpha;
        Branch { p, dp_drho, dp_du }
    }

    pub fn domain(&self, rho: f64, u: f64) -> Domain {
        if rho >= self.rho0_kgm3 {
            Domain::Compressed
        } else if u <= self.eiv_jkg {
            Domain::ColdExpanded
        } else if u >= self.ecv_jkg {
            Domain::Expanded
        } else {
            Domain::Hybrid
        }
    }

    /// Pressure and derivatives exactly as eqs. (7) and (8) with the
    /// interpolation of the partial-vaporisation domain.
    ///
    /// Tillotson's energies are non-negative: a specific energy driven below
    /// zero (the round-off of strong cooling by expansion, or a time step
    /// too long for the energy equation) is evaluated as zero, so that
    /// `omega = 1 + u / (E0 eta^2)` cannot reach zero and divide; the
    /// runner counts such particles in `summary.csv` (`n_u_negative`).
    pub fn branch(&self, rho: f64, u: f64) -> (Branch, Domain) {
        let u = u.max(0.0);
        let domain = self.domain(rho, u);
        let b = match domain {
            Domain::Compressed | Domain::ColdExpanded => self.eq7(rho, u),
            Domain::Expanded => self.eq8(rho, u),
            Domain::Hybrid => {
                let c = self.eq7(rho, u);
                let e = self.eq8(rho, u);
                let span = self.ecv_jkg - self.eiv_jkg;
                let we = (u - self.eiv_jkg) / span;
                let wc = (self.ecv_jkg - u) / span;
                Branch {
                    p: (we * e.p + wc * c.p),
                    dp_drho: we * e.dp_drho + wc * c.dp_drho,
                    dp_du: we * e.dp_du + wc * c.dp_du + (e.p - c.p) / span,
                }
            }
            Domain::IdealGas | Domain::LinearElastic => {
                unreachable!("not a Tillotson domain")
            }
        };
        (b, domain)
    }

    fn sound_speed(&self, rho: f64, p: f64, b: &Branch) -> f64 {
        let c2 = b.dp_drho + p / (rho * rho) * b.dp_du;
        let floor = self.sound_speed_floor_mps;
        if c2 > floor * floor { c2.sqrt() } else { floor }
    }

    /// Eqs. (7)/(8) as written: tension kept everywhere (the solid model
    /// reduces it by damage instead).
    pub fn evaluate(&self, rho: f64, u: f64) -> (f64, f64, Domain) {
        let (b, d) = self.branch(rho, u);
        (b.p, self.sound_speed(rho, b.p, &b), d)
    }

    /// The hydro model's pressure: as [`Self::evaluate`], but no tension in the
    /// cold expanded state below `tension_cutoff_eta` (see module docs).
    pub fn evaluate_strengthless(&self, rho: f64, u: f64) -> (f64, f64, Domain) {
        let (b, d) = self.branch(rho, u);
        let mut p = b.p;
        if d == Domain::ColdExpanded && p < 0.0 && rho < self.tension_cutoff_eta * self.rho0_kgm3 {
            p = 0.0;
        }
        (p, self.sound_speed(rho, p, &b), d)
    }
}

//! Equations of state `p = p(rho, u)`, chosen per material.

pub mod tillotson;

use crate::quote::Num;
use serde::{Deserialize, Serialize};
pub use tillotson::{Domain, Tillotson};

/// An equation of state, as written in a material file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Eos {
    /// `p = (gamma - 1) rho u` (the shock-tube and blast-wave tests).
    IdealGas(IdealGas),
    /// Tillotson (1962), eqs. (7) and (8) of the paper.
    Tillotson(Tillotson),
    /// Linear elastic solid, `p = K (rho / rho0 - 1)`, `c = sqrt(K / rho0)`:
    /// the EOS of the elastic test problems (rubber rings, Gray et al. 2001;
    /// elastic waves), where the bulk modulus must be known exactly.
    LinearElastic(LinearElastic),
}

/// The ideal gas's parameter.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IdealGas {
    pub gamma: f64,
}

/// The linear elastic solid's parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LinearElastic {
    pub rho0_kgm3: f64,
    pub bulk_modulus_pa: f64,
}

/// What an EOS evaluation gives a particle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EosState {
    pub pressure_pa: f64,
    pub sound_speed_mps: f64,
    pub domain: Domain,
}

impl Eos {
    /// Pressure and sound speed for the strengthless (hydro) model.
    #[inline]
    pub fn evaluate_strengthless(&self, rho: f64, u: f64) -> EosState {
        self.evaluate_with(rho, u, Tillotson::evaluate_strengthless)
    }

    /// Pressure and sound speed exactly as the EOS formulae, tension kept.
    pub fn evaluate(&self, rho: f64, u: f64) -> EosState {
        self.evaluate_with(rho, u, Tillotson::evaluate)
    }

    /// The two evaluations differ only in Tillotson's treatment of tension;
    /// `tillotson` is the one to use.
    #[inline(always)]
    fn evaluate_with(
        &self,
        rho: f64,
        u: f64,
        tillotson: impl Fn(&Tillotson, f64, f64) -> (f64, f64, Domain),
    ) -> EosState {
        match self {
            Eos::IdealGas(g) => ideal_gas(g.gamma, rho, u),
            Eos::LinearElastic(e) => linear_elastic(e.rho0_kgm3, e.bulk_modulus_pa, rho),
            Eos::Tillotson(t) => {
                let (p, c, d) = tillotson(t, rho, u);
                EosState {
                    pressure_pa: p,
                    sound_speed_mps: c,
                    domain: d,
                }
            }
        }
    }

    /// The error of reading `body`, an EOS table without its `kind`, as the
    /// variant `kind` names (see [`crate::tomltext::place`]); `None` when it
    /// reads or no variant has that name.
    pub fn variant_error(kind: &str, body: &str) -> Option<toml::de::Error> {
        match kind {
            "ideal_gas" => toml::from_str::<IdealGas>(body).err(),
            "tillotson" => toml::from_str::<Tillotson>(body).err(),
            "linear_elastic" => toml::from_str::<LinearElastic>(body).err(),
            _ => None,
        }
    }

    /// Reference density where the EOS has one [kg/m^3].
    pub fn reference_density(&self) -> Option<f64> {
        match self {
            Eos::IdealGas(_) => None,
            Eos::Tillotson(t) => Some(t.rho0_kgm3),
            Eos::LinearElastic(e) => Some(e.rho0_kgm3),
        }
    }

    /// Bulk modulus at the reference state \[Pa\] (Tillotson's `A`, as Table 1
    /// of the paper sets it), which the solid model's Young's modulus and
    /// longitudinal sound speed need; a gas has none.
    pub fn bulk_modulus_pa(&self) -> Option<f64> {
        match self {
            Eos::IdealGas(_) => None,
            Eos::Tillotson(t) => Some(t.bulk_a_pa),
            Eos::LinearElastic(e) => Some(e.bulk_modulus_pa),
        }
    }

    /// Checks parameters, returning the offending key and what is allowed.
    pub fn validate(&self) -> Result<(), (String, String)> {
        let pos = |k: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err((
                    k.to_string(),
                    format!("must be a positive finite number, got {}", Num(v)),
                ))
            }
        };
        match self {
            Eos::IdealGas(IdealGas { gamma }) => {
                if !(*gamma > 1.0 && gamma.is_finite()) {
                    return Err(("gamma".into(), format!("must be > 1, got {}", Num(*gamma))));
                }
                Ok(())
            }
            Eos::LinearElastic(e) => {
                pos("rho0_kgm3", e.rho0_kgm3)?;
                pos("bulk_modulus_pa", e.bulk_modulus_pa)
            }
            Eos::Tillotson(t) => {
                pos("rho0_kgm3", t.rho0_kgm3)?;
                pos("bulk_a_pa", t.bulk_a_pa)?;
                pos("bulk_b_pa", t.bulk_b_pa)?;
                pos("e0_jkg", t.e0_jkg)?;
                pos("eiv_jkg", t.eiv_jkg)?;
                pos("ecv_jkg", t.ecv_jkg)?;
                pos("sound_speed_floor_mps", t.sound_speed_floor_mps)?;
                if t.ecv_jkg <= t.eiv_jkg {
                    return Err((
                        "ecv_jkg".into(),
                        format!(
                            "must exceed eiv_jkg ({}), got {}",
                            Num(t.eiv_jkg),
                            Num(t.ecv_jkg)
                        ),
                    ));
                }
                if !(t.tension_cutoff_eta > 0.0 && t.tension_cutoff_eta <= 1.0) {
                    return Err((
                        "tension_cutoff_eta".into(),
                        format!("must be in (0, 1], got {}", Num(t.tension_cutoff_eta)),
                    ));
                }
                for (k, v) in [("a", t.a), ("b", t.b), ("alpha", t.alpha), ("beta", t.beta)] {
                    if !(v >= 0.0 && v.is_finite()) {
                        return Err((
                            k.into(),
                            format!("must be a non-negative finite number, got {}", Num(v)),
                        ));
                    }
                }
                Ok(())
            }
        }
    }
}

#[inline]
fn linear_elastic(rho0: f64, k: f64, rho: f64) -> EosState {
    EosState {
        pressure_pa: k * (rho / rho0 - 1.0),
        sound_speed_mps: (k / rho0).sqrt(),
        domain: Domain::LinearElastic,
    }
}

#[inline]
fn ideal_gas(gamma: f64, rho: f64, u: f64) -> EosState {
    let p = (gamma - 1.0) * rho * u;
    let c = (gamma * (gamma - 1.0) * u.max(0.0)).sqrt();
    EosState {
        pressure_pa: p,
        sound_speed_mps: c,
        domain: Domain::IdealGas,
    }
}

//! Materials: an equation of state, artificial-viscosity coefficients and
//! (for the solid model) strength parameters, read from TOML files.
//!
//! Built-in materials (`basalt`, `ice`) are the files under
//! `assets/materials/`, embedded in the binary; a user material is any file of
//! the same form, named by path.

use crate::eos::Eos;
use crate::quote::Num;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Monaghan (1992) artificial viscosity coefficients, per material.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Viscosity {
    #[serde(default = "one")]
    pub alpha: f64,
    #[serde(default = "two")]
    pub beta: f64,
}

fn one() -> f64 {
    1.0
}
fn two() -> f64 {
    2.0
}

impl Default for Viscosity {
    fn default() -> Self {
        Self {
            alpha: 1.0,
            beta: 2.0,
        }
    }
}

/// Strength parameters for the solid model (Tables 1 and 2 of the paper).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Strength {
    /// Shear modulus mu of Hooke's law, eq. (3) \[Pa\].
    pub shear_modulus_pa: f64,
    /// Von Mises yield stress Y, eq. (9) \[Pa\].
    pub yield_stress_pa: f64,
    /// Weibull exponent m of eq. (10).
    pub weibull_m: f64,
    /// Weibull coefficient k of eq. (10) [m^-3] (flaws per unit volume at
    /// unit strain).
    pub weibull_k_m3: f64,
    /// Artificial stress against the tensile instability (Monaghan 2000;
    /// Gray, Monaghan & Swift 2001); absent: off.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub artificial_stress: Option<ArtificialStress>,
}

/// Parameters of the artificial stress `R f^n`, `f = W(r) / W(dp)`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArtificialStress {
    /// Fraction epsilon of the tensile principal stress (Gray et al. 2001: 0.3).
    #[serde(default = "default_as_epsilon")]
    pub epsilon: f64,
    /// Exponent n of the kernel ratio (Gray et al. 2001: 4).
    #[serde(default = "default_as_exponent")]
    pub exponent: f64,
}

fn default_as_epsilon() -> f64 {
    0.3
}
fn default_as_exponent() -> f64 {
    4.0
}

/// A material as written in a file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    pub name: String,
    pub eos: Eos,
    #[serde(default)]
    pub viscosity: Viscosity,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub strength: Option<Strength>,
}

/// Names and text of the built-in materials.
pub const BUILTIN: &[(&str, &str)] = &[
    ("basalt", include_str!("../assets/materials/basalt.toml")),
    ("ice", include_str!("../assets/materials/ice.toml")),
];

/// Why a material could not be had.
#[derive(Debug, thiserror::Error)]
pub enum MaterialError {
    #[error(
        "unknown material `{name}`: built-in materials are {known}, or give the path of a material file"
    )]
    Unknown { name: String, known: String },
    #[error("cannot read material file {path}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{origin}: {message}")]
    Parse { origin: String, message: String },
    #[error("{origin}: key `{key}` {message}")]
    Invalid {
        origin: String,
        key: String,
        message: String,
    },
}

impl Material {
    /// Parses a material file's text; `origin` names it in errors.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, MaterialError> {
        let m: Material = toml::from_str(text).map_err(|e| {
            let eos = |table: &str, kind: &str, body: &str| {
                (table == "eos").then(|| Eos::variant_error(kind, body))?
            };
            let reread = |t: &str| toml::from_str::<Material>(t).err();
            let placed = crate::tomltext::place(text, &e, &eos, &reread);
            MaterialError::Parse {
                origin: format!("{origin}:{}", placed.line),
                message: placed.to_string(),
            }
        })?;
        m.validate()
            .map_err(|(key, message)| MaterialError::Invalid {
                origin: origin.to_string(),
                key,
                message,
            })?;
        Ok(m)
    }

    /// A built-in material by name, or a material file by path (relative
    /// paths are taken from `base_dir`).
    pub fn lookup(name_or_path: &str, base_dir: Option<&Path>) -> Result<Self, MaterialError> {
        if let Some((_, text)) = BUILTIN.iter().find(|(n, _)| *n == name_or_path) {
            return Self::from_toml(text, &format!("built-in material `{name_or_path}`"));
        }
        let looks_like_path = name_or_path.ends_with(".toml") || name_or_path.contains('/');
        if !looks_like_path {
            return Err(MaterialError::Unknown {
                name: name_or_path.to_string(),
                known: BUILTIN
                    .iter()
                    .map(|(n, _)| format!("`{n}`"))
                    .collect::<Vec<_>>()
                    .join(", "),
            });
        }
        let mut path = PathBuf::from(name_or_path);
        if let Some(b) = base_dir.filter(|_| path.is_relative()) {
            path = b.join(path);
        }
        let text = std::fs::read_to_string(&path).map_err(|source| MaterialError::Io {
            path: path.clone(),
            source,
        })?;
        Self::from_toml(&text, &path.display().to_string())
    }

    pub fn validate(&self) -> Result<(), (String, String)> {
        self.eos
            .validate()
            .map_err(|(k, m)| (format!("eos.{k}"), m))?;
        for (k, v) in [
            ("viscosity.alpha", self.viscosity.alpha),
            ("viscosity.beta", self.viscosity.beta),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err((
                    k.into(),
                    format!("must be a non-negative finite number, got {}", Num(v)),
                ));
            }
        }
        if let Some(s) = &self.strength {
            for (k, v) in [
                ("strength.shear_modulus_pa", s.shear_modulus_pa),
                ("strength.yield_stress_pa", s.yield_stress_pa),
                ("strength.weibull_m", s.weibull_m),
                ("strength.weibull_k_m3", s.weibull_k_m3),
            ] {
                if !(v > 0.0 && v.is_finite()) {
                    return Err((
                        k.into(),
                        format!("must be a positive finite number, got {}", Num(v)),
                    ));
                }
            }
            if let Some(a) = &s.artificial_stress {
                if !(a.epsilon > 0.0 && a.epsilon < 1.0) {
                    return Err((
                        "strength.artificial_stress.epsilon".into(),
                        format!("must be in (0, 1), got {}", Num(a.epsilon)),
                    ));
                }
                if !(a.exponent >= 1.0 && a.exponent.is_finite()) {
                    return Err((
                        "strength.artificial_stress.exponent".into(),
                        format!("must be a finite number >= 1, got {}", Num(a.exponent)),
                    ));
                }
            }
        }
        Ok(())
    }
}

//! A rectangular block (bar, rod, plate, box) on a lattice of one spacing:
//! the set-up of the elastic-wave and tension-rod tests.

use super::limits::newtonian;
use crate::material::Material;
use crate::math::Vector;
use crate::particles::{NewParticle, Particles};
use crate::quote::Num;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Block {
    pub material: String,
    /// Lattice spacing \[m\].
    pub spacing_m: f64,
    /// Edge lengths \[m\], centred on the origin (components beyond the
    /// run's dimension ignored).
    pub size_m: [f64; 3],
    /// Density [kg/m^3]; default the material's reference density.
    #[serde(default)]
    pub rho_kgm3: Option<f64>,
    #[serde(default)]
    pub u_jkg: f64,
    /// Uniform stretching along x: `v_x = strain_rate_per_s * x`.
    #[serde(default)]
    pub strain_rate_per_s: f64,
    /// A Gaussian velocity pulse along x: `v_x += amplitude exp(-((x - x_c) / w)^2)`.
    #[serde(default)]
    pub pulse: Option<Pulse>,
    /// Lattice layers at each x end that are kinematic grips: they keep
    /// their initial velocity (with `strain_rate_per_s`, the rod is pulled
    /// at both ends at constant speed).
    #[serde(default)]
    pub grip_layers: usize,
}

#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pulse {
    pub amplitude_mps: f64,
    pub width_m: f64,
    #[serde(default)]
    pub center_m: f64,
}

impl Block {
    /// Lattice points per dimension.
    pub fn cells(&self, dim: usize) -> [usize; 3] {
        let mut n = [1; 3];
        for d in 0..dim.min(3) {
            let k = (self.size_m[d] / self.spacing_m).round();
            n[d] = if k.is_finite() && k >= 1.0 {
                k.min(1e9) as usize
            } else {
                0
            };
        }
        n
    }

    pub fn particle_count(&self, dim: usize) -> usize {
        self.cells(dim)
            .iter()
            .fold(1usize, |a, &b| a.saturating_mul(b))
    }

    pub fn validate(&self, dim: usize) -> Result<(), (String, String)> {
        let pos = |k: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err((
                    format!("setup.{k}"),
                    format!("must be a positive finite number, got {}", Num(v)),
                ))
            }
        };
        pos("spacing_m", self.spacing_m)?;
        for d in 0..dim {
            pos(&format!("size_m.{d}"), self.size_m[d])?;
        }
        if let Some(r) = self.rho_kgm3 {
            pos("rho_kgm3", r)?;
        }
        if !(self.u_jkg.is_finite() && self.u_jkg >= 0.0) {
            return Err((
                "setup.u_jkg".into(),
                format!(
                    "must be a non-negative finite number, got {}",
                    Num(self.u_jkg)
                ),
            ));
        }
        if !self.strain_rate_per_s.is_finite() {
            return Err(("setup.strain_rate_per_s".into(), "must be finite".into()));
        }
        // The ends move fastest: v_x = rate x at x = +-size / 2.
        newtonian(
            "setup.strain_rate_per_s",
            "pulls the block's ends at",
            self.strain_rate_per_s * 0.5 * self.size_m[0],
        )?;
        if let Some(p) = &self.pulse {
            pos("pulse.width_m", p.width_m)?;
            if !(p.amplitude_mps.is_finite() && p.center_m.is_finite()) {
                return Err((
                    "setup.pulse.amplitude_mps".into(),
                    "amplitude and centre must be finite".into(),
                ));
            }
            newtonian("setup.pulse.amplitude_mps", "gives", p.amplitude_mps)?;
        }
        let nx = self.cells(dim)[0];
        if 2 * self.grip_layers >= nx {
            return Err((
                "setup.grip_layers".into(),
                format!(
                    "two grips of {} layers leave nothing of a block {nx} layers long",
                    self.grip_layers
                ),
            ));
        }
        Ok(())
    }

    /// The particles (material id `mat`, density `rho`).
    pub fn build<const D: usize>(&self, mat: u16, materials: &[Material]) -> Particles<D> {
        let rho = self
            .rho_kgm3
            .or(materials[mat as usize].eos.reference_density())
            .unwrap_or(1.0);
        let n = self.cells(D);
        let dx = self.spacing_m;
        let mass = rho * dx.powi(D as i32);
        let mut p = Particles::<D>::empty();
        for k in 0..n[2] {
            for j in 0..n[1] {
                for i in 0..n[0] {
                    let idx = [i, j, k];
                    let mut x = Vector::<D>::zeros();
                    for d in 0..D {
                        x[d] = (idx[d] as f64 + 0.5) * dx - 0.5 * n[d] as f64 * dx;
                    }
                    let mut v = Vector::<D>::zeros();
                    v[0] = self.strain_rate_per_s * x[0];
                    if let Some(pl) = &self.pulse {
                        let z = (x[0] - pl.center_m) / pl.width_m;
                        v[0] += pl.amplitude_mps * (-z * z).exp();
                    }
                    let grip = i < self.grip_layers || i + self.grip_layers >= n[0];
                    p.push(NewParticle {
                        pos: x,
                        vel: v,
                        mass,
                        rho,
                        u: self.u_jkg,
                        material: mat,
                        body: 0,
                        frozen: grip,
                    });
                }
            }
        }
        p
    }
}

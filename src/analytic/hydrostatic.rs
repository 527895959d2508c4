//! Hydrostatic equilibrium of a non-rotating self-gravitating sphere of
//! concentric layers: the state a body started at rest, unrelaxed, should
//! settle to (the paper's target settles from its lattice start, Sect. 4.2
//! and Fig. 2).
//!
//! `dp/dr = -rho(r) G m(r) / r^2`, `dm/dr = 4 pi r^2 rho(r)`, `p(R) = 0`:
//! - [`uniform_layers_pressure_pa`]: incompressible layers, in closed form;
//! - [`ColdSphere`]: layers of given mass on their cold Tillotson
//!   compression curves (eq. 7 at `u = 0`: `p = A mu + B mu^2`), integrated
//!   in radius by RK4, the central pressure shot until the surface, where
//!   the mass is complete, has `p = 0`. Its incompressible limit is the
//!   closed form (tested to 1e-6).

use crate::eos::tillotson::Tillotson;
use std::f64::consts::PI;

/// A layer of uniform density from the previous layer's outer radius (or
/// the centre) to `outer_radius_m`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct UniformLayer {
    pub outer_radius_m: f64,
    pub rho_kgm3: f64,
}

/// The pressure \[Pa\] at radius `r_m` of incompressible layers, innermost
/// first. Within a layer of density `rho` between `r_in` and `r_out`, with
/// `m_in` inside `r_in`, `p(r) = p(r_out) + rho G [(m_in - 4/3 pi rho r_in^3)
/// (1/r - 1/r_out) + 2/3 pi rho (r_out^2 - r^2)]`.
pub fn uniform_layers_pressure_pa(layers: &[UniformLayer], r_m: f64, g_si: f64) -> f64 {
    let mut inner_mass = Vec::with_capacity(layers.len());
    let (mut m, mut r_in) = (0.0, 0.0_f64);
    for l in layers {
        inner_mass.push(m);
        m += 4.0 / 3.0 * PI * l.rho_kgm3 * (l.outer_radius_m.powi(3) - r_in.powi(3));
        r_in = l.outer_radius_m;
    }
    let mut p = 0.0;
    for k in (0..layers.len()).rev() {
        let (r_out, rho) = (layers[k].outer_radius_m, layers[k].rho_kgm3);
        if r_m >= r_out {
            break;
        }
        let r_in = if k == 0 {
            0.0
        } else {
            layers[k - 1].outer_radius_m
        };
        let r = r_m.max(r_in);
        let excess = inner_mass[k] - 4.0 / 3.0 * PI * rho * r_in.powi(3);
        let point = if excess == 0.0 {
            0.0
        } else {
            excess * (1.0 / r - 1.0 / r_out)
        };
        p += rho * g_si * (point + 2.0 / 3.0 * PI * rho * (r_out * r_out - r * r));
        if r_m >= r_in {
            break;
        }
    }
    p
}

/// A layer of `mass_kg` on the cold compression curve of `eos`.
#[derive(Clone, Copy, Debug)]
pub struct ColdLayer<'a> {
    pub mass_kg: f64,
    pub eos: &'a Tillotson,
}

/// Density on the cold curve at pressure `p`: the root of `B mu^2 + A mu =
/// p` that is zero at `p = 0`, written without cancellation. Trial central
/// pressures below the solution take the outer layers into tension; there
/// `mu` is held above -0.9 so that the density stays positive.
fn cold_density(eos: &Tillotson, p: f64) -> f64 {
    let (a, b) = (eos.bulk_a_pa, eos.bulk_b_pa);
    let mu = if b == 0.0 {
        p / a
    } else {
        let disc = a * a + 4.0 * b * p;
        if disc > 0.0 {
            2.0 * p / (a + disc.sqrt())
        } else {
            -a / (2.0 * b)
        }
    };
    eos.rho0_kgm3 * (1.0 + mu.max(-0.9))
}

/// The equilibrium of cold layers: pressure and enclosed mass sampled from
/// the centre out.
#[derive(Clone, Debug)]
pub struct ColdSphere {
    r_m: Vec<f64>,
    p_pa: Vec<f64>,
    layer_radii_m: Vec<f64>,
}

/// The surface pressure [Pa] and the samples `(r, p)` and layer radii of one
/// integration out from the centre at central pressure `p_c`.
fn integrate(layers: &[ColdLayer], g: f64, dr: f64, p_c: f64) -> (f64, ColdSphere) {
    let mut out = ColdSphere {
        r_m: vec![0.0],
        p_pa: vec![p_c],
        layer_radii_m: Vec::with_capacity(layers.len()),
    };
    let (mut r, mut y) = (0.0, [0.0, p_c]);
    let mut m_top = 0.0;
    for l in layers {
        m_top += l.mass_kg;
        let f = |r: f64, y: [f64; 2]| {
            let rho = cold_density(l.eos, y[1]);
            let dp = if r > 0.0 {
                -rho * g * y[0] / (r * r)
            } else {
                0.0
            };
            [4.0 * PI * r * r * rho, dp]
        };
        let rk4 = |r: f64, y: [f64; 2], h: f64| {
            let k1 = f(r, y);
            let k2 = f(
                r + 0.5 * h,
                [y[0] + 0.5 * h * k1[0], y[1] + 0.5 * h * k1[1]],
            );
            let k3 = f(
                r + 0.5 * h,
                [y[0] + 0.5 * h * k2[0], y[1] + 0.5 * h * k2[1]],
            );
            let k4 = f(r + h, [y[0] + h * k3[0], y[1] + h * k3[1]]);
            [
                y[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
                y[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
            ]
        };
        loop {
            let next = rk4(r, y, dr);
            if next[0] < m_top {
                r += dr;
                y = next;
            } else {
                // The step that completes the layer's mass, cut to land on it.
                let (mut lo, mut hi) = (0.0, dr);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if rk4(r, y, mid)[0] < m_top {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                y = rk4(r, y, hi);
                r += hi;
                out.r_m.push(r);
                out.p_pa.push(y[1]);
                out.layer_radii_m.push(r);
                break;
            }
            out.r_m.push(r);
            out.p_pa.push(y[1]);
        }
    }
    (y[1], out)
}

impl ColdSphere {
    /// Shoots the central pressure (bisection to a relative 1e-12) with
    /// radial steps `dr_m`. `None` without layers or with a non-positive
    /// mass, step or constant.
    pub fn solve(layers: &[ColdLayer], g_si: f64, dr_m: f64) -> Option<Self> {
        if layers.is_empty()
            || layers
                .iter()
                .any(|l| l.mass_kg.is_nan() || l.mass_kg <= 0.0)
        {
            return None;
        }
        if dr_m.is_nan() || dr_m <= 0.0 || g_si.is_nan() || g_si <= 0.0 {
            return None;
        }
        // Too low a central pressure leaves the surface in tension, too high
        // one in compression: bracket, then bisect.
        let (mut lo, mut hi) = (0.0, 1e5);
        while integrate(layers, g_si, dr_m, hi).0 <= 0.0 {
            lo = hi;
            hi *= 2.0;
            if hi > 1e30 {
                return None;
            }
        }
        while hi - lo > 1e-12 * hi {
            let mid = 0.5 * (lo + hi);
            if integrate(layers, g_si, dr_m, mid).0 > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        Some(integrate(layers, g_si, dr_m, 0.5 * (lo + hi)).1)
    }

    pub fn central_pressure_pa(&self) -> f64 {
        self.p_pa[0]
    }

    /// The outer radius of each layer \[m\], innermost first.
    pub fn layer_radii_m(&self) -> &[f64] {
        &self.layer_radii_m
    }

    pub fn radius_m(&self) -> f64 {
        *self.r_m.last().expect("at least the centre")
    }

    /// The pressure at radius `r_m` \[Pa\], linear between samples; zero
    /// outside the body.
    pub fn pressure_pa(&self, r_m: f64) -> f64 {
        if r_m >= self.radius_m() {
            return 0.0;
        }
        let k = self.r_m.partition_point(|&r| r <= r_m).max(1);
        let (r0, r1) = (self.r_m[k - 1], self.r_m[k]);
        let t = (r_m - r0) / (r1 - r0);
        self.p_pa[k - 1] + t * (self.p_pa[k] - self.p_pa[k - 1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Material;

    const G: f64 = 6.6743e-11;

    fn layers() -> [UniformLayer; 2] {
        [
            UniformLayer {
                outer_radius_m: 387.7e3,
                rho_kgm3: 2700.0,
            },
            UniformLayer {
                outer_radius_m: 509.1e3,
                rho_kgm3: 917.0,
            },
        ]
    }

    #[test]
    fn one_uniform_layer_has_the_textbook_central_pressure() {
        // p_c = 2/3 pi G rho^2 R^2 for a homogeneous sphere.
        let l = [UniformLayer {
            outer_radius_m: 437e3,
            rho_kgm3: 2700.0,
        }];
        let exact = 2.0 / 3.0 * PI * G * 2700.0_f64.powi(2) * 437e3_f64.powi(2);
        let p = uniform_layers_pressure_pa(&l, 0.0, G);
        assert!((p / exact - 1.0).abs() < 1e-14, "{p} against {exact}");
        assert_eq!(uniform_layers_pressure_pa(&l, 437e3, G), 0.0);
        // Half-way out, 3/4 of the centre's.
        let half = uniform_layers_pressure_pa(&l, 218.5e3, G);
        assert!((half / exact - 0.75).abs() < 1e-14);
    }

    #[test]
    fn two_layers_are_continuous_and_fall_to_zero_at_the_surface() {
        let l = layers();
        let below = uniform_layers_pressure_pa(&l, 387.7e3 * (1.0 - 1e-12), G);
        let above = uniform_layers_pressure_pa(&l, 387.7e3 * (1.0 + 1e-12), G);
        assert!((below - above).abs() < 1e-6 * below, "{below} {above}");
        let near_top = uniform_layers_pressure_pa(&l, 509.1e3 * (1.0 - 1e-9), G);
        assert!(near_top.abs() < 1e-3 * below);
        // The paper's target: about 182 MPa at the centre, 29 MPa at the
        // core's surface (a hand integration).
        let pc = uniform_layers_pressure_pa(&l, 0.0, G);
        assert!((pc / 1.8235e8 - 1.0).abs() < 1e-3, "{pc}");
        assert!((below / 2.918e7 - 1.0).abs() < 1e-3, "{below}");
    }

    fn stiff(m: &Material, factor: f64) -> Tillotson {
        let crate::eos::Eos::Tillotson(t) = &m.eos else {
            panic!("{} is not Tillotson", m.name)
        };
        let mut e = t.clone();
        e.bulk_a_pa *= factor;
        e.bulk_b_pa *= factor;
        e
    }

    #[test]
    fn stiff_cold_layers_tend_to_the_closed_form_and_real_ones_are_denser() {
        let basalt = Material::lookup("basalt", None).unwrap();
        let ice = Material::lookup("ice", None).unwrap();
        let l = layers();
        let m_core = 4.0 / 3.0 * PI * 2700.0 * 387.7e3_f64.powi(3);
        let m_shell = 4.0 / 3.0 * PI * 917.0 * (509.1e3_f64.powi(3) - 387.7e3_f64.powi(3));
        // The paper's target with both moduli scaled by `factor`.
        let target = |factor: f64| {
            let (b, i) = (stiff(&basalt, factor), stiff(&ice, factor));
            let layers = [
                ColdLayer {
                    mass_kg: m_core,
                    eos: &b,
                },
                ColdLayer {
                    mass_kg: m_shell,
                    eos: &i,
                },
            ];
            ColdSphere::solve(&layers, G, 250.0).unwrap()
        };
        let s = target(1e6);
        let rel = |a: f64, b: f64| (a / b - 1.0).abs();
        assert!(rel(s.radius_m(), 509.1e3) < 1e-6, "{}", s.radius_m());
        assert!(rel(s.layer_radii_m()[0], 387.7e3) < 1e-6);
        for r in [0.0, 100e3, 300e3, 387e3, 400e3, 480e3] {
            let exact = uniform_layers_pressure_pa(&l, r, G);
            assert!(
                rel(s.pressure_pa(r), exact) < 1e-6,
                "r = {r}: {} against {exact}",
                s.pressure_pa(r)
            );
        }
        // The real moduli compress the body: smaller, so more pressure.
        let real = target(1.0);
        let pc0 = uniform_layers_pressure_pa(&l, 0.0, G);
        assert!(real.radius_m() < 509.1e3 && real.radius_m() > 508e3);
        let excess = real.central_pressure_pa() / pc0 - 1.0;
        eprintln!(
            "cold target: p_c = {:.2} MPa ({:+.2} % of the closed form's {:.2}), p(R_core) = {:.2} MPa, R_core = {:.2} km, R = {:.2} km",
            real.central_pressure_pa() / 1e6,
            100.0 * excess,
            pc0 / 1e6,
            real.pressure_pa(real.layer_radii_m()[0]) / 1e6,
            real.layer_radii_m()[0] / 1e3,
            real.radius_m() / 1e3
        );
        assert!(excess > 0.0 && excess < 0.02, "{excess}");
        assert!(ColdSphere::solve(&[], G, 250.0).is_none());
    }
}

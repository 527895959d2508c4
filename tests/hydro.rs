//! Pieces of the hydro right-hand side checked in isolation.

use nalgebra::SVector;
use shatter::eos::Eos;
use shatter::hydro::{balsara_factors, monaghan_viscosity};
use shatter::kernel::{Kernel, KernelEval};
use shatter::material::Material;
use shatter::model::SphContext;
use shatter::neighbour::CellGrid;
use shatter::particles::{NewParticle, Particles};

fn lattice_2d(n: usize, dx: f64, vel: impl Fn(f64, f64) -> [f64; 2]) -> Particles<2> {
    let mut p = Particles::<2>::empty();
    for i in 0..n {
        for j in 0..n {
            let (x, y) = (
                (i as f64 - 0.5 * n as f64) * dx,
                (j as f64 - 0.5 * n as f64) * dx,
            );
            p.push(NewParticle {
                pos: SVector::from([x, y]),
                vel: SVector::from(vel(x, y)),
                mass: dx * dx,
                rho: 1.0,
                u: 1.0,
                material: 0,
                body: 0,
                frozen: false,
            });
        }
    }
    p
}

#[test]
fn balsara_switch_separates_shear_from_compression() {
    let gas = Material {
        name: "gas".into(),
        eos: Eos::IdealGas { gamma: 1.4 },
        viscosity: Default::default(),
        strength: None,
    };
    let mats = [gas];
    let (n, dx) = (30, 0.1);
    let h = 2.4 * dx;
    let ctx = SphContext {
        kernel: KernelEval::<2>::new(Kernel::CubicSpline, h),
        h_m: h,
        materials: &mats,
        balsara: true,
    };
    // Only interior particles have full neighbourhoods.
    let interior = |p: &Particles<2>, i: usize| p.pos[i].norm() < 0.8;
    let cs = vec![1e-6; n * n];
    for (vel, want_low) in [
        (
            Box::new(|x: f64, y: f64| [-y, x]) as Box<dyn Fn(f64, f64) -> [f64; 2]>,
            true,
        ),
        (Box::new(|x: f64, y: f64| [-x, -y]), false),
    ] {
        let p = lattice_2d(n, dx, vel);
        let nl = CellGrid::build(&p.pos, h).neighbours(&p.pos, h);
        let f = balsara_factors(&ctx, &p, &nl, &cs);
        for i in (0..p.len()).filter(|&i| interior(&p, i)) {
            if want_low {
                assert!(f[i] < 1e-6, "rotation: f = {}", f[i]);
            } else {
                assert!(f[i] > 1.0 - 1e-6, "compression: f = {}", f[i]);
            }
        }
    }
}

#[test]
fn viscosity_acts_on_approaching_pairs_only_and_is_symmetric() {
    let (pi, mu) = monaghan_viscosity(1.0, 1.0, 0.5, 2.0, 1.0, 1.0, 2.0);
    assert_eq!((pi, mu), (0.0, 0.0));
    let (pi, mu) = monaghan_viscosity(-1.0, 1.0, 0.5, 2.0, 1.0, 1.0, 2.0);
    // mu = h vr / (r^2 + 0.01 h^2); Pi = (-alpha c mu + beta mu^2) / rho.
    let want_mu = -0.5 / (1.0 + 0.01 * 0.25);
    assert!((mu - want_mu).abs() < 1e-15);
    assert!((pi - (-2.0 * want_mu + 2.0 * want_mu * want_mu)).abs() < 1e-15);
    assert!(pi > 0.0);
}

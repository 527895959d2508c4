//! Numerical stability on hard cases (scenarios/hard/): each finishes with
//! finite state, conserved linear momentum and a reported energy error, in
//! both models where the scene has solids. Measured figures are in
//! docs/validation.md ("Hard cases").

use crate::common::*;
use shatter::material::Material;
use shatter::math::Vector;
use shatter::model::Model;
use shatter::neighbour::CellGrid;
use shatter::particles::{NewParticle, Particles};
use shatter::sim::{Budget, Simulation};

/// What a hard case reports (printed whole with `--nocapture`).
#[derive(Debug)]
#[allow(dead_code)] // `steps` is read through Debug only
struct Report {
    /// Change of |sum m v| over the scale M_tot v_scale.
    momentum: f64,
    /// Total energy change over the energy scale.
    energy: f64,
    /// Relative change of L_z (where the scene has angular momentum).
    angular: f64,
    n_u_negative: usize,
    steps: u64,
}

fn evolve<M: Model<3>>(mut sim: Simulation<'_, 3, M>, t_end_s: f64, v_scale: f64) -> Report {
    let b0: Budget = sim.budget();
    let mass: f64 = sim.state.mass.iter().sum();
    while sim.t_s < t_end_s {
        sim.step(t_end_s - sim.t_s)
            .unwrap_or_else(|e| panic!("{}: {e}", sim.model.name()));
    }
    assert!(sim.state.first_non_finite().is_none());
    let b1 = sim.budget();
    // The change of momentum (a scene need not start at rest).
    let p: f64 = (0..3)
        .map(|k| (b1.momentum[k] - b0.momentum[k]).powi(2))
        .sum::<f64>()
        .sqrt();
    // Energy scale: the largest of the initial energies.
    let e_scale = b0
        .e_kin_j
        .abs()
        .max(b0.e_grav_j.abs())
        .max(b1.e_kin_j.abs());
    Report {
        momentum: p / (mass * v_scale),
        energy: (b1.e_tot_j() - b0.e_tot_j()) / e_scale,
        angular: if b0.angular_momentum[2] != 0.0 {
            b1.angular_momentum[2] / b0.angular_momentum[2] - 1.0
        } else {
            0.0
        },
        n_u_negative: b1.n_u_negative,
        steps: sim.steps,
    }
}

/// A hard scene in both models: the reports (hydro, solid).
fn both(path: &str, v_scale: f64) -> [Report; 2] {
    let (s, m) = scenario(path, &[]);
    let hydro = evolve(
        shatter::run::simulation::<3>(&s, &m).unwrap(),
        s.time.t_end_s,
        v_scale,
    );
    let solid = evolve(
        shatter::run::solid_simulation::<3>(&s, &m).unwrap(),
        s.time.t_end_s,
        v_scale,
    );
    for (model, r) in [("hydro", &hydro), ("solid", &solid)] {
        println!("{path} {model}: {r:?}");
    }
    [hydro, solid]
}

#[test]
fn fastest_head_on_impact() {
    // 3 km/s head-on: into Tillotson's hybrid and expanded domains.
    for r in both("scenarios/hard/fast_head_on.toml", 3000.0) {
        assert!(r.momentum < 1e-3, "momentum {:e}", r.momentum);
        assert!(r.energy.abs() < 0.02, "energy {:e}", r.energy);
    }
}

#[test]
fn most_grazing_impact() {
    for r in both("scenarios/hard/grazing.toml", 3000.0) {
        assert!(r.momentum < 1e-3, "momentum {:e}", r.momentum);
        assert!(r.energy.abs() < 0.02, "energy {:e}", r.energy);
        assert!(r.angular.abs() < 1e-3, "angular momentum {:e}", r.angular);
    }
}

#[test]
fn slow_rotating_merger() {
    for r in both("scenarios/hard/slow_merger.toml", 231.0) {
        assert!(r.momentum < 1e-3, "momentum {:e}", r.momentum);
        assert!(r.energy.abs() < 0.02, "energy {:e}", r.energy);
        assert!(r.angular.abs() < 1e-3, "angular momentum {:e}", r.angular);
    }
}

#[test]
fn extreme_compression_blows_apart_finitely() {
    // rho = 3 rho0 at u = 0: the expansion drives u below zero, which the
    // EOS evaluates as zero and the budget reports.
    for r in both("scenarios/hard/compressed_ball.toml", 4000.0) {
        assert!(r.momentum < 1e-12, "momentum {:e}", r.momentum);
        assert!(r.energy.abs() < 1e-2, "energy {:e}", r.energy);
        assert!(r.n_u_negative > 0, "u < 0 must be counted");
    }
}

#[test]
fn ejecta_a_thousand_radii_out() {
    let (s, m) = scenario("scenarios/hard/far_ejecta.toml", &[]);
    let sim = shatter::run::simulation::<3>(&s, &m).unwrap();
    let n = sim.state.len();
    let grid = CellGrid::build(&sim.state.pos, sim.h_m);
    // The grid holds occupied cells only: the 1e8 m gap costs nothing.
    assert!(
        grid.occupied_cells() <= n,
        "{} cells",
        grid.occupied_cells()
    );
    let r = evolve(sim, s.time.t_end_s, 2000.0);
    println!(
        "far ejecta: {r:?}, {} occupied cells for {n} particles",
        grid.occupied_cells()
    );
    assert!(r.momentum < 1e-3 && r.energy.abs() < 0.02, "{r:?}");
}

/// A small basalt ball (no gravity) as particles, for cases no set-up makes.
fn ball(extra: &[Vector<3>]) -> (Particles<3>, Vec<Material>) {
    let m = vec![Material::lookup("basalt", None).unwrap()];
    let dx = 1000.0;
    let mut p = Particles::<3>::empty();
    let mut add = |x: Vector<3>| {
        p.push(NewParticle {
            pos: x,
            vel: Vector::<3>::zeros(),
            mass: 2700.0 * dx * dx * dx,
            rho: 2700.0,
            u: 0.0,
            material: 0,
            body: 0,
            frozen: false,
        })
    };
    for i in -4..=4 {
        for j in -4..=4 {
            for k in -4..=4 {
                if i * i + j * j + k * k <= 16 {
                    add(Vector::<3>::new(i as f64, j as f64, k as f64) * dx);
                }
            }
        }
    }
    for &x in extra {
        add(x);
    }
    (p, m)
}

fn sim_of<'m, M: Model<3>>(model: M, p: Particles<3>, m: &'m [Material]) -> Simulation<'m, 3, M> {
    let h = 2000.0;
    let fields = model.init_fields(&p, m);
    let ts = shatter::integrate::TimeStepParams {
        dt_min_s: 1e-9,
        ..Default::default()
    };
    Simulation::new(
        model,
        m,
        shatter::kernel::Kernel::CubicSpline,
        h,
        false,
        shatter::integrate::Integrator::Leapfrog,
        ts,
        p.with_fields(fields),
        None,
    )
}

fn solid() -> shatter::solid::Solid {
    shatter::solid::Solid {
        options: Default::default(),
        spacing_m: 1000.0,
        seed: 1,
    }
}

#[test]
fn coincident_and_isolated_particles_stay_finite() {
    // One particle on top of another (r = 0 in every kernel term), and one
    // with no neighbour at all, 1000 km away.
    let extra = [Vector::<3>::zeros(), Vector::<3>::new(1.0e6, 0.0, 0.0)];
    let (p, m) = ball(&extra);
    let n = p.len();
    let mut h = sim_of(shatter::hydro::Hydro::default(), p.clone(), &m);
    let mut s = sim_of(solid(), p, &m);
    for _ in 0..100 {
        h.step(f64::INFINITY).unwrap();
        s.step(f64::INFINITY).unwrap();
    }
    for (model, st) in [("hydro", &h.state.rho), ("solid", &s.state.rho)] {
        // The isolated particle keeps its density (no neighbour, no rate).
        assert_eq!(st[n - 1], 2700.0, "{model}");
    }
    assert!(h.state.first_non_finite().is_none());
    assert!(s.state.first_non_finite().is_none());
    assert!(h.neighbours().of(n - 1).is_empty());
}

#[test]
fn fully_damaged_body_is_a_fluid_without_tension() {
    let (p, m) = ball(&[]);
    let mut sim = sim_of(solid(), p, &m);
    let n = sim.state.len();
    for i in 0..n {
        sim.state.fields.active_flaws[i] = sim.state.fields.flaws.count(i);
        sim.state.fields.damage_root[i] = 1.0;
    }
    // Stretch it: a uniform expansion puts an intact body in tension.
    for i in 0..n {
        sim.state.vel[i] = sim.state.pos[i] * 0.5;
    }
    for _ in 0..50 {
        sim.step(f64::INFINITY).unwrap();
    }
    let p = sim.model.output_pressure(&m, &sim.state);
    let min_p = p.iter().copied().fold(f64::INFINITY, f64::min);
    let min_rho = sim.state.rho.iter().copied().fold(f64::INFINITY, f64::min);
    println!("fully damaged: smallest pressure {min_p:e} Pa at densities down to {min_rho:.1}");
    assert!(min_rho < 2700.0 * 0.99, "the ball did not expand");
    assert!(
        min_p >= 0.0,
        "a fully damaged body carries tension: {min_p:e}"
    );
    assert!((0..n).all(|i| sim.state.fields.damage(i) == 1.0));
}

#[test]
fn negative_energy_is_evaluated_as_zero() {
    let basalt = Material::lookup("basalt", None).unwrap();
    for rho in [1000.0, 2700.0, 8100.0] {
        let a = basalt.eos.evaluate(rho, -1.0e6);
        let b = basalt.eos.evaluate(rho, 0.0);
        assert_eq!(a, b);
        assert!(a.pressure_pa.is_finite() && a.sound_speed_mps > 0.0);
    }
}

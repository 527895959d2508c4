//! Costs of the solver's parts on the paper's scene (5000 particles, the
//! two Ceres-mass bodies of eq. 12, at their start): `cargo bench`.
//! Every benchmark counts particles, so divan reports particle-evaluations
//! per second; the hydro/solid pair gives the cost of strength per
//! particle-step.

use divan::counter::ItemsCount;
use shatter::fragments::find_fragments;
use shatter::gravity::{Softening, Tree};
use shatter::kernel::KernelEval;
use shatter::material::Material;
use shatter::model::{Model, SphContext};
use shatter::neighbour::{CellGrid, VerletLists};
use shatter::scenario::{Scenario, parse_scenario};
use shatter::sim::Simulation;

const PARTICLES: usize = 5000;

fn scene() -> (Scenario, Vec<Material>) {
    scene_with(&[])
}

fn scene_with(extra: &[&str]) -> (Scenario, Vec<Material>) {
    let text = shatter::EMBEDDED_SCENARIOS
        .iter()
        .find(|(n, _)| *n == "maindl2015")
        .expect("embedded")
        .1;
    parse_scenario(
        text,
        "maindl2015",
        &[
            format!("setup.particles={PARTICLES}"),
            "impact.v0_mps=1000".into(),
            "impact.b0_km=0".into(),
        ]
        .into_iter()
        .chain(extra.iter().map(|e| e.to_string()))
        .collect::<Vec<_>>(),
        None,
    )
    .expect("valid embedded scene")
}

fn main() {
    divan::main();
}

/// One derivative evaluation of a model's SPH right-hand sides (no gravity).
fn rates<M: Model<3>>(bencher: divan::Bencher, sim: Simulation<'_, 3, M>) {
    let ctx = SphContext {
        kernel: KernelEval::new(sim.kernel, sim.h_m),
        h_m: sim.h_m,
        materials: sim.materials,
        balsara: sim.balsara,
    };
    let nl = sim.neighbours().clone();
    let mut out = sim.state.zero_rates();
    bencher
        .counter(ItemsCount::new(sim.state.len()))
        .bench_local(|| sim.model.rates(&ctx, &sim.state, &nl, &mut out));
}

#[divan::bench]
fn hydro_rates(bencher: divan::Bencher) {
    let (s, m) = scene();
    rates(bencher, shatter::run::simulation::<3>(&s, &m).unwrap());
}

#[divan::bench]
fn solid_rates(bencher: divan::Bencher) {
    let (s, m) = scene();
    rates(
        bencher,
        shatter::run::solid_simulation::<3>(&s, &m).unwrap(),
    );
}

/// A whole step of the scene as shipped (gravity every 8 steps) and with
/// the tree evaluated at every step (`gravity.substeps = 1`).
#[divan::bench(args = ["hydro", "solid", "hydro substeps=1", "solid substeps=1"])]
fn whole_step(bencher: divan::Bencher, case: &str) {
    let model = case.split(' ').next().unwrap_or(case);
    let (s, m) = if case.ends_with("substeps=1") {
        scene_with(&["gravity.substeps=1"])
    } else {
        scene()
    };
    if model == "hydro" {
        let mut sim = shatter::run::simulation::<3>(&s, &m).unwrap();
        bencher
            .counter(ItemsCount::new(PARTICLES))
            .bench_local(|| sim.step(f64::INFINITY).unwrap());
    } else {
        let mut sim = shatter::run::solid_simulation::<3>(&s, &m).unwrap();
        bencher
            .counter(ItemsCount::new(PARTICLES))
            .bench_local(|| sim.step(f64::INFINITY).unwrap());
    }
}

#[divan::bench]
fn neighbour_search(bencher: divan::Bencher) {
    let (s, m) = scene();
    let sim = shatter::run::simulation::<3>(&s, &m).unwrap();
    let pos = sim.state.pos.clone();
    let h = sim.h_m;
    bencher
        .counter(ItemsCount::new(pos.len()))
        .bench_local(|| CellGrid::build(&pos, h).neighbours(&pos, h));
}

/// The Verlet lists between rebuilds: filtering the candidates of radius
/// 1.2 h to h into a reused list, as a step does, against the fresh grid
/// search above.
#[divan::bench]
fn neighbour_search_verlet(bencher: divan::Bencher) {
    let (s, m) = scene();
    let sim = shatter::run::simulation::<3>(&s, &m).unwrap();
    let pos = sim.state.pos.clone();
    let h = sim.h_m;
    let mut lists = VerletLists::<3>::new(0.2);
    let mut nl = lists.neighbours(&pos, h);
    bencher
        .counter(ItemsCount::new(pos.len()))
        .bench_local(|| lists.neighbours_into(&pos, h, &mut nl));
}

#[divan::bench]
fn gravity_tree(bencher: divan::Bencher) {
    let (s, m) = scene();
    let sim = shatter::run::simulation::<3>(&s, &m).unwrap();
    let pos: Vec<[f64; 3]> = sim.state.pos.iter().map(|p| [p[0], p[1], p[2]]).collect();
    let mass = sim.state.mass.clone();
    let soft = Softening::new(sim.kernel, sim.h_m);
    bencher.counter(ItemsCount::new(pos.len())).bench_local(|| {
        Tree::build(&pos, &mass).accelerations(&pos, &mass, &soft, 0.5, shatter::math::G_SI)
    });
}

#[divan::bench]
fn friends_of_friends(bencher: divan::Bencher) {
    let (s, m) = scene();
    let sim = shatter::run::simulation::<3>(&s, &m).unwrap();
    bencher
        .counter(ItemsCount::new(sim.state.len()))
        .bench_local(|| find_fragments(&sim.state, sim.neighbours(), m.len(), 2));
}

#[divan::bench]
fn tillotson_eos(bencher: divan::Bencher) {
    let basalt = Material::lookup("basalt", None).unwrap();
    let states: Vec<(f64, f64)> = (0..PARTICLES)
        .map(|k| {
            let f = k as f64 / PARTICLES as f64;
            (2700.0 * (0.5 + f), 2.0e7 * f)
        })
        .collect();
    bencher.counter(ItemsCount::new(PARTICLES)).bench_local(|| {
        states
            .iter()
            .map(|&(rho, u)| basalt.eos.evaluate_strengthless(rho, u).pressure_pa)
            .sum::<f64>()
    });
}

//! Validation of the solid model (Sect. 2.1) against what we did not write:
//! the longitudinal wave speed of elasticity theory, the colliding rubber
//! rings of Monaghan (2000) and Gray, Monaghan & Swift (2001), a rotating
//! body's angular momentum, the von Mises surface, the Weibull distribution
//! of eq. (10) and the onset and growth of damage in a tension rod.
//! Measured figures are in docs/validation.md.

use crate::common::*;
use shatter::fragments::find_fragments;
use shatter::math::Tensor;
use shatter::model::Model;
use shatter::particles::Fields;
use shatter::run::solid_simulation;
use shatter::sim::Simulation;
use shatter::solid::flaws::{Part, seed_flaws, threshold};
use shatter::solid::tensor::deviator_norm2;
use shatter::solid::{CRACK_SPEED_FRACTION, Solid, longitudinal_speed_mps, young_modulus_pa};

/// Position of the right-going pulse's peak (parabola through the largest
/// `v_x` at `x > x_min` and its neighbours; the bar's lattice is ordered).
fn pulse_peak(sim: &Simulation<'_, 1, Solid>, x_min: f64) -> f64 {
    let s = &sim.state;
    let i = (1..s.len() - 1)
        .filter(|&i| s.pos[i][0] > x_min)
        .max_by(|&a, &b| s.vel[a][0].total_cmp(&s.vel[b][0]))
        .unwrap();
    let (y0, y1, y2) = (s.vel[i - 1][0], s.vel[i][0], s.vel[i + 1][0]);
    let d = 0.5 * (y0 - y2) / (y0 - 2.0 * y1 + y2);
    s.pos[i][0] + d * (s.pos[i + 1][0] - s.pos[i][0])
}

#[test]
fn elastic_pulse_travels_at_the_longitudinal_speed() {
    let (s, m) = scenario("scenarios/validation/elastic_wave.toml", &[]);
    let mut sim = solid_simulation::<1>(&s, &m).unwrap();
    advance(&mut sim, 2.0e-5);
    let (t1, x1) = (sim.t_s, pulse_peak(&sim, 0.01));
    advance(&mut sim, s.time.t_end_s);
    let (t2, x2) = (sim.t_s, pulse_peak(&sim, 0.01));
    let speed = (x2 - x1) / (t2 - t1);
    let c_l = longitudinal_speed_mps(26.7e9, 22.7e9, 2700.0);
    let err = speed / c_l - 1.0;
    println!("pulse speed {speed:.1} m/s, c_l {c_l:.1} m/s, error {err:+.4}");
    assert!(err.abs() < 0.02, "pulse speed error {err:+.4} (bound 2 %)");
}

/// Without viscosity the pulse's speed is the lattice's long-wave speed
/// plus a dispersion of order `(k h)^2`. The pressure pair carries the
/// lattice sum `S` twice (continuity and force), the corrected deviatoric
/// stress none, so `c_eff^2 = (K S^2 + 4/3 mu) / rho0`
/// (`shatter::analytic::lattice`): +1.05 % at 2.6 spacings per support,
/// -0.58 % at 3.0, -0.64 % at 3.5, 0 at 2 and 4. Measured from t = 2e-5 to
/// 8e-5 s: -0.29, +0.55, -1.20, -1.48 and -1.04 % at 2, 2.6, 3, 3.5 and 4
/// spacings, which swing with the lattice; less the prediction, -0.29,
/// -0.51, -0.62, -0.84 and -1.04 %, which grow as `h^2` (-0.073 to -0.065
/// points per spacing squared). With the viscosity (the shipped scene) the
/// pulse is slower by a further 0.6-0.9 %, so the shipped -0.28 % at 2.6
/// spacings is the lattice's +1.05 % less the rest (docs/validation.md).
#[test]
fn the_elastic_pulse_s_speed_follows_the_lattice_sums() {
    use shatter::analytic::lattice::lattice_sums_1d;
    use shatter::kernel::Kernel;
    let (k, mu, rho0) = (26.7e9, 22.7e9, 2700.0);
    let c_l = longitudinal_speed_mps(k, mu, rho0);
    let measured = |spacings: f64| {
        let over = [
            format!("sph.h_over_spacing={spacings}"),
            "materials.rock.viscosity={ alpha = 0.0, beta = 0.0 }".to_string(),
        ];
        let over: Vec<&str> = over.iter().map(String::as_str).collect();
        let (s, m) = scenario("scenarios/validation/elastic_wave.toml", &over);
        let mut sim = solid_simulation::<1>(&s, &m).unwrap();
        advance(&mut sim, 2.0e-5);
        let (t1, x1) = (sim.t_s, pulse_peak(&sim, 0.01));
        advance(&mut sim, s.time.t_end_s);
        let (t2, x2) = (sim.t_s, pulse_peak(&sim, 0.01));
        (x2 - x1) / (t2 - t1) / c_l - 1.0
    };
    let predicted = |spacings: f64| {
        let s = lattice_sums_1d(Kernel::CubicSpline, spacings).s;
        ((k * s * s + 4.0 / 3.0 * mu) / (k + 4.0 / 3.0 * mu)).sqrt() - 1.0
    };
    let spacings = [2.0, 2.6, 3.0, 3.5, 4.0];
    let raw: Vec<f64> = spacings.iter().map(|&n| measured(n)).collect();
    // The residual per spacing squared (the lattice spacing is fixed, so
    // `h` goes as the spacings).
    let per_h2: Vec<f64> = spacings
        .iter()
        .zip(&raw)
        .map(|(&n, &e)| (e - predicted(n)) / (n * n))
        .collect();
    eprintln!(
        "raw {raw:?}
residual per spacing^2 {per_h2:?}"
    );
    let mean = per_h2.iter().sum::<f64>() / per_h2.len() as f64;
    assert!(mean < 0.0, "dispersion slows the pulse: {mean}");
    for r in &per_h2 {
        assert!((r / mean - 1.0).abs() < 0.15, "{per_h2:?}");
    }
    // The swing is there to explain: 2.6 spacings run faster than 2.
    assert!(raw[1] > raw[0] + 5e-3, "{raw:?}");
}

/// Centre of mass `x`, mean `v_x`, and the smallest and largest distance of
/// the particles `members` from their centre of mass.
fn ring_state(sim: &Simulation<'_, 2, Solid>, members: &[usize]) -> (f64, f64, f64, f64) {
    let s = &sim.state;
    let idx = members;
    let n = idx.len() as f64;
    let cx = idx.iter().map(|&i| s.pos[i][0]).sum::<f64>() / n;
    let cy = idx.iter().map(|&i| s.pos[i][1]).sum::<f64>() / n;
    let vx = idx.iter().map(|&i| s.vel[i][0]).sum::<f64>() / n;
    let r: Vec<f64> = idx
        .iter()
        .map(|&i| (s.pos[i][0] - cx).hypot(s.pos[i][1] - cy))
        .collect();
    let rmin = r.iter().copied().fold(f64::INFINITY, f64::min);
    let rmax = r.iter().copied().fold(0.0, f64::max);
    (cx, vx, rmin, rmax)
}

#[test]
fn rubber_rings_bounce_and_stay_whole_only_with_artificial_stress() {
    let v0 = 237.9;
    let (s, m) = scenario("scenarios/validation/rings.toml", &[]);
    let mut sim = solid_simulation::<2>(&s, &m).unwrap();
    let p_scale: f64 = (0..sim.state.len())
        .map(|i| sim.state.mass[i] * sim.state.vel[i].norm())
        .sum();
    advance(&mut sim, s.time.t_end_s);
    let b = sim.budget();
    let p_err = b.momentum[0].hypot(b.momentum[1]) / p_scale;
    let (ids, frags) = find_fragments(&sim.state, sim.neighbours(), 1, 2);
    let members = |f: u32| -> Vec<usize> { (0..ids.len()).filter(|&i| ids[i] == f).collect() };
    // Fragment of the ring that started on the left (body 0).
    let left = ids[(0..ids.len()).find(|&i| sim.state.body[i] == 0).unwrap()];
    let (_, vx0, rmin0, rmax0) = ring_state(&sim, &members(left));
    let (_, vx1, rmin1, rmax1) = ring_state(&sim, &members(1 - left.min(1)));
    println!(
        "with artificial stress: vx {vx0:+.1} / {vx1:+.1} m/s (restitution {:.3}), radii [{rmin0:.4}, {rmax0:.4}] m, {} fragments, |p| {p_err:.1e}",
        -vx0 / v0,
        frags.len()
    );
    // Rebound: each ring moves back out with a good part of its speed.
    assert!(vx0 < -0.5 * v0 && vx1 > 0.5 * v0, "rings did not rebound");
    // Whole: one fragment per ring, each holding its own particles (a
    // particle or two may stick to the other ring at contact: SPH has no
    // interface between bodies of one material).
    assert_eq!(frags.len(), 2, "rings broke up");
    let swapped = (0..ids.len())
        .filter(|&i| (ids[i] == ids[0]) != (sim.state.body[i] == sim.state.body[0]))
        .count();
    println!("particles that changed ring: {swapped} of {}", ids.len());
    assert!(
        swapped * 200 <= ids.len(),
        "{swapped} particles changed ring"
    );
    // Ring-shaped: still annuli around the 3-4 cm of the start.
    for (rmin, rmax) in [(rmin0, rmax0), (rmin1, rmax1)] {
        assert!(
            rmin > 0.02 && rmax < 0.05,
            "ring shape lost: [{rmin}, {rmax}]"
        );
    }
    assert!(p_err < 1e-12, "momentum error {p_err:e}");

    // Without the artificial stress the tensile instability takes over: the
    // rings clump and tear instead of bouncing.
    let (s, mut m) = scenario("scenarios/validation/rings.toml", &[]);
    m[0].strength.as_mut().unwrap().artificial_stress = None;
    let mut sim = solid_simulation::<2>(&s, &m).unwrap();
    advance(&mut sim, s.time.t_end_s);
    let body0: Vec<usize> = (0..sim.state.len())
        .filter(|&i| sim.state.body[i] == 0)
        .collect();
    let (_, vx0, rmin, rmax) = ring_state(&sim, &body0);
    println!(
        "without: vx {vx0:+.1} m/s (restitution {:.3}), radii [{rmin:.4}, {rmax:.4}] m",
        -vx0 / v0
    );
    assert!(
        vx0 > -0.25 * v0 && (rmin < 0.01 || rmax > 0.06),
        "the tensile instability should show without artificial stress"
    );
}

#[test]
fn rotating_disc_keeps_its_angular_momentum_with_the_correction() {
    let lz_change = |correction: bool| {
        let set = format!("solid.tensorial_correction={correction}");
        let (s, m) = scenario("scenarios/validation/rotating_disc.toml", &[&set]);
        let mut sim = solid_simulation::<2>(&s, &m).unwrap();
        let l0 = sim.budget().angular_momentum[2];
        let e0 = sim.budget().e_tot_j();
        advance(&mut sim, s.time.t_end_s);
        let b = sim.budget();
        (b.angular_momentum[2] / l0 - 1.0, b.e_tot_j() / e0 - 1.0)
    };
    let (with, e_with) = lz_change(true);
    let (without, _) = lz_change(false);
    println!(
        "three revolutions: dL/L = {with:.2e} with the correction (dE/E {e_with:.1e}), {without:.2e} without"
    );
    assert!(with.abs() < 1e-4, "angular momentum drift {with:e}");
    assert!(e_with.abs() < 1e-4, "energy drift {e_with:e}");
    assert!(
        without.abs() > 100.0 * with.abs().max(1e-6),
        "the uncorrected run should lose angular momentum measurably"
    );
}

/// Von Mises equivalent stress `sqrt(3/2 S:S)` [Pa].
fn von_mises(s: &Tensor<1>) -> f64 {
    (1.5 * deviator_norm2(s)).sqrt()
}

#[test]
fn stress_driven_beyond_yield_ends_on_the_von_mises_surface() {
    // The tension rod in 1D (uniaxial strain), no damage, a low yield stress:
    // S_xx = 4/3 mu strain_rate t until sqrt(3/2 S:S) = 1.5 |S_xx| = Y.
    let y = 2.0e7;
    let (s, m) = scenario(
        "scenarios/validation/tension_rod.toml",
        &[
            "run.dimension=1",
            "solid.damage=false",
            &format!("materials.basalt.strength.yield_stress_pa={y}"),
        ],
    );
    let mut sim = solid_simulation::<1>(&s, &m).unwrap();
    let (mu, rate) = (22.7e9, 10.0);
    let t_yield = y / 1.5 / (4.0 / 3.0 * mu * rate);
    let interior: Vec<usize> = (0..sim.state.len())
        .filter(|&i| sim.state.pos[i][0].abs() < 0.1)
        .collect();
    advance(&mut sim, 0.5 * t_yield);
    let elastic = interior
        .iter()
        .map(|&i| sim.state.fields.stress[i][(0, 0)])
        .sum::<f64>()
        / interior.len() as f64;
    let expect = 4.0 / 3.0 * mu * rate * sim.t_s;
    advance(&mut sim, 4.0 * t_yield);
    let worst = interior
        .iter()
        .map(|&i| (von_mises(&sim.state.fields.stress[i]) / y - 1.0).abs())
        .fold(0.0, f64::max);
    println!(
        "elastic S_xx {elastic:.4e} Pa against 4/3 mu rate t = {expect:.4e}; on yield: largest |sigma_vm / Y - 1| = {worst:.2e}"
    );
    assert!((elastic / expect - 1.0).abs() < 0.02, "elastic loading off");
    assert!(worst < 0.01, "not on the yield surface: {worst:e}");
}

#[test]
fn flaw_thresholds_follow_the_weibull_distribution() {
    let n = 2000;
    let part = Part {
        weibull_k_m3: 1e61,
        weibull_m: 16.0,
        volume_m3: 3.0,
    };
    let part_of = vec![Some(0); n];
    let flaws = seed_flaws(&part_of, &[part], 42);
    let total = flaws.eps.len();
    // Every particle holds at least one flaw.
    assert!((0..n).all(|i| flaws.count(i) >= 1));
    // n(eps) = k V eps^m: the j-th weakest of all flaws is at threshold(j).
    let mut all = flaws.eps.clone();
    all.sort_by(f64::total_cmp);
    for (j, e) in all.iter().enumerate() {
        let expect = threshold(j as u64 + 1, &part);
        assert!((e / expect - 1.0).abs() < 1e-12);
        let n_below = part.weibull_k_m3 * part.volume_m3 * e.powf(part.weibull_m);
        assert!((n_below / (j + 1) as f64 - 1.0).abs() < 1e-9);
    }
    // About N ln N flaws: the coupon collector's N H_N, standard deviation
    // about 1.28 N; averaged over 40 seeds the bound is 4 sigma / sqrt(40).
    let h_n: f64 = (1..=n).map(|k| 1.0 / k as f64).sum();
    let mean = (0..40u64)
        .map(|seed| seed_flaws(&part_of, &[part], seed).eps.len() as f64)
        .sum::<f64>()
        / 40.0;
    let expect = n as f64 * h_n;
    println!(
        "{total} flaws for {n} particles (N ln N = {:.0}); mean over 40 seeds {mean:.0}, N H_N = {expect:.0}",
        n as f64 * (n as f64).ln()
    );
    assert!((mean - expect).abs() < 4.0 * 1.28 * n as f64 / 40f64.sqrt());
    // Flaws land on particles uniformly: chi-square over ten index groups
    // (9 degrees of freedom, 0.1 % critical value 27.88).
    let mut groups = [0f64; 10];
    for i in 0..n {
        groups[i * 10 / n] += f64::from(flaws.count(i));
    }
    let e = total as f64 / 10.0;
    let chi2: f64 = groups.iter().map(|g| (g - e) * (g - e) / e).sum();
    println!("chi-square of flaw counts over ten groups: {chi2:.2}");
    assert!(chi2 < 27.88);
    // Reproducible from the seed, different for another seed.
    assert_eq!(seed_flaws(&part_of, &[part], 42), flaws);
    assert_ne!(seed_flaws(&part_of, &[part], 43), flaws);
}

#[test]
fn damage_starts_at_the_weakest_flaw_and_grows_at_the_crack_speed() {
    // 1D rod (uniaxial strain): sigma_xx = (K + 4/3 mu) strain_rate t, local
    // strain sigma_xx / E, so the weakest flaw eps_1 activates at
    // t_1 = eps_1 E / ((K + 4/3 mu) strain_rate).
    let (s, m) = scenario(
        "scenarios/validation/tension_rod.toml",
        &["run.dimension=1"],
    );
    let mut sim = solid_simulation::<1>(&s, &m).unwrap();
    let (k, mu, rho0, rate) = (26.7e9, 22.7e9, 2700.0, 10.0);
    let young = young_modulus_pa(k, mu);
    let n = sim.state.len();
    // Next to the grips (kinematic, unstressed particles) the stress is not
    // uniform: the comparison is for the interior, two smoothing lengths
    // clear of them.
    let grip_x = 0.25 - 0.03;
    let interior: Vec<usize> = (0..n)
        .filter(|&i| sim.state.pos[i][0].abs() < grip_x - 2.0 * sim.h_m)
        .collect();
    let (eps_1, weakest) = interior
        .iter()
        .map(|&i| (sim.state.fields.flaws.of(i)[0], i))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .unwrap();
    let t_pred = eps_1 * young / ((k + 4.0 / 3.0 * mu) * rate);
    let mut dt = 0.0;
    let first = loop {
        let info = sim.step(f64::INFINITY).unwrap();
        dt = f64::max(dt, info.dt_s);
        if let Some(&i) = interior
            .iter()
            .find(|&&i| sim.state.fields.active_flaws[i] > 0)
        {
            break i;
        }
        assert!(sim.t_s < 10.0 * t_pred, "no flaw activated");
    };
    let t_meas = sim.t_s;
    println!(
        "weakest flaw eps_1 = {eps_1:.4e} on particle {weakest}; first activation on particle {first} at {t_meas:.4e} s, predicted {t_pred:.4e} s (step {dt:.1e} s)"
    );
    assert_eq!(
        first, weakest,
        "the weakest interior flaw must activate first"
    );
    assert!(
        (t_meas - t_pred).abs() < 0.02 * t_pred + dt,
        "activation time off"
    );
    // Growth: d(D^1/3)/dt = n_act c_g / R_s, R_s = h, c_g = 0.4 c_l.
    let c_g = CRACK_SPEED_FRACTION * longitudinal_speed_mps(k, mu, rho0);
    let r0 = sim.state.fields.damage_root[first];
    let n_act = sim.state.fields.active_flaws[first];
    let t0 = sim.t_s;
    sim.step(f64::INFINITY).unwrap();
    let n_act_now = sim.state.fields.active_flaws[first];
    let rate_meas = (sim.state.fields.damage_root[first] - r0) / (sim.t_s - t0);
    let cap = (f64::from(n_act_now) / f64::from(sim.state.fields.flaws.count(first))).cbrt();
    let rate_expect = c_g / sim.h_m;
    println!(
        "growth of D^1/3: {rate_meas:.4e} /s with {n_act}..{n_act_now} active flaws; c_g / h = {rate_expect:.4e} /s, cap {cap:.3}"
    );
    if sim.state.fields.damage_root[first] < cap {
        let lo = f64::from(n_act) * rate_expect;
        let hi = f64::from(n_act_now) * rate_expect;
        assert!(
            rate_meas >= lo * (1.0 - 1e-9) && rate_meas <= hi * (1.0 + 1e-9),
            "growth rate {rate_meas} outside [{lo}, {hi}]"
        );
    } else {
        assert!((sim.state.fields.damage_root[first] - cap).abs() < 1e-12);
    }
}

#[test]
fn cracks_stop_growing_under_compression_only_when_growth_needs_tension() {
    // The 1D rod pulled until an interior flaw activates and its crack has
    // begun to grow, then put at rest under a uniform compression (density
    // 0.2 % above rho0, S = 0): sigma_1 = -p < 0, so no flaw is active at
    // the present strain. `in_tension` stops the crack there; with
    // `once_activated` it keeps growing at n_act c_g / h up to its cap.
    let grown = |growth: &str| {
        let set = format!("solid.crack_growth={growth}");
        let (s, m) = scenario(
            "scenarios/validation/tension_rod.toml",
            &["run.dimension=1", &set],
        );
        let mut sim = solid_simulation::<1>(&s, &m).unwrap();
        // Two smoothing lengths clear of the grips (the outer 0.03 m).
        let interior = |sim: &Simulation<'_, 1, Solid>, i: usize| {
            sim.state.pos[i][0].abs() < 0.25 - 0.03 - 2.0 * sim.h_m
        };
        let i = loop {
            sim.step(f64::INFINITY).unwrap();
            if let Some(i) = (0..sim.state.len())
                .find(|&i| interior(&sim, i) && sim.state.fields.damage_root[i] > 0.0)
            {
                break i;
            }
            assert!(sim.t_s < 1e-4, "no crack grew");
        };
        let rho0 = 2700.0;
        for k in 0..sim.state.len() {
            sim.state.rho[k] = 1.002 * rho0;
            sim.state.vel[k] = shatter::math::Vector::<1>::zeros();
            sim.state.fields.stress[k] = Tensor::<1>::zeros();
        }
        // The first step still half-kicks with the rates from before.
        sim.step(f64::INFINITY).unwrap();
        let before = sim.state.fields.damage_root[i];
        let t0 = sim.t_s;
        sim.step(f64::INFINITY).unwrap();
        let cap = (f64::from(sim.state.fields.active_flaws[i])
            / f64::from(sim.state.fields.flaws.count(i)))
        .cbrt();
        let rate = (sim.state.fields.damage_root[i] - before) / (sim.t_s - t0);
        let n_act = f64::from(sim.state.fields.active_flaws[i]);
        let c_g = CRACK_SPEED_FRACTION * longitudinal_speed_mps(26.7e9, 22.7e9, rho0);
        let expect = n_act * c_g / sim.h_m;
        println!(
            "{growth}: particle {i}, D^1/3 {before:.3e} (cap {cap:.3}), growth under compression {rate:.4e} /s, n_act c_g / h = {expect:.4e} /s"
        );
        assert!(before < cap, "the crack must still be below its cap");
        (rate, expect)
    };
    let (in_tension, _) = grown("in_tension");
    assert_eq!(in_tension, 0.0, "no growth without tension");
    let (once, expect) = grown("once_activated");
    assert!(
        (once - expect).abs() < 1e-9 * expect,
        "growth {once} /s, expected {expect} /s"
    );
}

/// Smallest over x-slices (2 cm) of the central 0.4 m of the mean
/// `sigma_xx = (1 - D) f_Y S_xx - p`: the load the rod still carries [Pa].
fn rod_load(sim: &Simulation<'_, 2, Solid>, materials: &[shatter::material::Material]) -> f64 {
    let s = &sim.state;
    let p = sim.model.output_pressure(materials, s);
    let mut slices = std::collections::BTreeMap::<i64, (f64, f64)>::new();
    for i in 0..s.len() {
        let x = s.pos[i][0];
        if x.abs() < 0.2 {
            let sig = (1.0 - s.fields.damage(i)) * s.fields.stress[i][(0, 0)] - p[i];
            let e = slices.entry((x / 0.02).round() as i64).or_default();
            e.0 += sig;
            e.1 += 1.0;
        }
    }
    slices
        .values()
        .map(|(a, n)| a / n)
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn tension_rod_breaks() {
    let history = |damage: bool| {
        let set = format!("solid.damage={damage}");
        let (s, m) = scenario("scenarios/validation/tension_rod.toml", &[&set]);
        let mut sim = solid_simulation::<2>(&s, &m).unwrap();
        let mut loads = Vec::new();
        for k in 1..=12 {
            advance(&mut sim, k as f64 * 1.0e-5);
            loads.push(rod_load(&sim, &m));
        }
        let md = sim.state.fields.mean_damage();
        (loads, md)
    };
    let (broken, md) = history(true);
    let (intact, _) = history(false);
    let peak = broken.iter().copied().fold(0.0, f64::max);
    let last = *broken.last().unwrap();
    println!(
        "load [MPa] with damage: {:?}; without: {:?}; mean damage {md:?}",
        broken.iter().map(|x| (x / 1e6).round()).collect::<Vec<_>>(),
        intact.iter().map(|x| (x / 1e6).round()).collect::<Vec<_>>()
    );
    // The load rises, then the rod fails and carries (almost) nothing.
    assert!(peak > 0.0 && last < 0.1 * peak, "the rod did not fail");
    // Without damage the same rod keeps carrying a growing load.
    let intact_last = *intact.last().unwrap();
    assert!(
        intact_last > 3.0 * peak,
        "the undamaged rod should carry more"
    );
    assert!(md.unwrap() > 0.2);
}

#[test]
fn solid_snapshots_carry_damage_and_stress_and_hydro_ones_do_not() {
    let dir = tempfile::tempdir().unwrap();
    let run = |model: &str| {
        let out = dir.path().join(model);
        let r = shatter(&[
            "run",
            repo("scenarios/validation/tension_rod.toml")
                .to_str()
                .unwrap(),
            "--out",
            out.to_str().unwrap(),
            "-q",
            "--set",
            &format!("run.model={model}"),
            "--t-end-s",
            "2e-5",
        ]);
        assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
        (
            csv(&out.join("snapshots/000002.csv")).0,
            csv(&out.join("summary.csv")).0,
        )
    };
    let (snap, summary) = run("solid");
    for c in ["damage", "sxx", "syy", "szz", "sxy", "sxz", "syz"] {
        assert!(snap.contains(&c.to_string()), "solid snapshot lacks {c}");
    }
    assert!(summary.contains(&"mean_damage".to_string()));
    let (snap, summary) = run("hydro");
    assert!(!snap.contains(&"damage".to_string()));
    assert!(!summary.contains(&"mean_damage".to_string()));
}

//! The Barnes-Hut tree against direct summation, and the kernel softening
//! against its closed form.

use shatter::gravity::{Softening, Tree, direct_accelerations};
use shatter::kernel::Kernel;

fn uniform(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *seed;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

/// A uniform ball, a dense off-centre clump and a distant small group:
/// mass at cell corners, large density contrasts, a wide extent.
fn configuration(n: usize) -> (Vec<[f64; 3]>, Vec<f64>) {
    let mut seed = 11;
    let mut pos = Vec::new();
    let mut mass = Vec::new();
    let mut ball = |c: [f64; 3],
                    r: f64,
                    count: usize,
                    m: f64,
                    pos: &mut Vec<[f64; 3]>,
                    mass: &mut Vec<f64>| {
        while pos.len() < count {
            let p = [
                2.0 * uniform(&mut seed) - 1.0,
                2.0 * uniform(&mut seed) - 1.0,
                2.0 * uniform(&mut seed) - 1.0,
            ];
            if p[0] * p[0] + p[1] * p[1] + p[2] * p[2] <= 1.0 {
                pos.push([c[0] + r * p[0], c[1] + r * p[1], c[2] + r * p[2]]);
                mass.push(m * (0.5 + uniform(&mut seed)));
            }
        }
    };
    ball([0.0; 3], 5.0e5, n * 7 / 10, 1e18, &mut pos, &mut mass);
    ball(
        [3.0e5, -1.0e5, 2.0e5],
        5.0e4,
        n * 9 / 10,
        1e17,
        &mut pos,
        &mut mass,
    );
    ball([4.0e7, 1.0e7, 0.0], 1.0e5, n, 1e18, &mut pos, &mut mass);
    (pos, mass)
}

fn norm(a: &[f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

#[test]
fn softening_is_the_kernel_mass_fraction() {
    // Closed form for the cubic spline (support radius 1):
    // M(q) = 32 q^6 - 38.4 q^5 + 32/3 q^3 for q <= 1/2.
    let s = Softening::new(Kernel::CubicSpline, 2.0);
    for q in [0.1f64, 0.25, 0.4, 0.5] {
        let want = 32.0 * q.powi(6) - 38.4 * q.powi(5) + 32.0 / 3.0 * q.powi(3);
        let r = 2.0 * q;
        let (f, _) = s.pair(r);
        assert!(
            (f * r * r * r - want).abs() < 1e-6,
            "q = {q}: {} vs {want}",
            f * r * r * r
        );
    }
    for k in [Kernel::CubicSpline, Kernel::WendlandC2] {
        let s = Softening::new(k, 1.0);
        // Continuous with Newton at the softening length, force and potential.
        let (fi, pi) = s.pair(1.0 - 1e-9);
        let (fo, po) = s.pair(1.0 + 1e-9);
        assert!(
            (fi - fo).abs() < 1e-6 && (pi - po).abs() < 1e-6,
            "{k:?}: {fi} {fo} {pi} {po}"
        );
        // The potential is the integral of the force: dphi/dr = M/r^2 (per
        // unit G m), differenced over several table cells.
        for r in [0.2, 0.5, 0.8] {
            let d = 2e-3;
            let fd = (s.pair(r + d).1 - s.pair(r - d).1) / (2.0 * d);
            let want = s.pair(r).0 * r;
            assert!(
                (fd - want).abs() < 1e-4 * want,
                "{k:?} r = {r}: {fd} vs {want}"
            );
        }
    }
}

#[test]
fn tree_force_error_against_direct_summation() {
    let (pos, mass) = configuration(4000);
    let g = 6.674e-11;
    let soft = Softening::new(Kernel::CubicSpline, 2.0e4);
    let direct = direct_accelerations(&pos, &mass, &soft, g);
    let tree = Tree::build(&pos, &mass);
    println!(
        "| theta | RMS rel. force error | max rel. force error | rel. potential energy error |"
    );
    println!("|---|---|---|---|");
    let e_direct: f64 = (0..pos.len()).map(|i| 0.5 * mass[i] * direct[i].1).sum();
    let mut last_rms = 0.0;
    let mut rms_at = std::collections::BTreeMap::new();
    for theta in [0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 1.0] {
        let t = tree.accelerations(&pos, &mass, &soft, theta, g);
        let errs: Vec<f64> = (0..pos.len())
            .map(|i| {
                norm(&[
                    t[i].0[0] - direct[i].0[0],
                    t[i].0[1] - direct[i].0[1],
                    t[i].0[2] - direct[i].0[2],
                ]) / norm(&direct[i].0)
            })
            .collect();
        let rms = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
        let max = errs.iter().cloned().fold(0.0, f64::max);
        let e_tree: f64 = (0..pos.len()).map(|i| 0.5 * mass[i] * t[i].1).sum();
        println!(
            "| {theta} | {rms:.2e} | {max:.2e} | {:.2e} |",
            (e_tree - e_direct).abs() / e_direct.abs()
        );
        assert!(rms >= last_rms, "error must not shrink as theta grows");
        last_rms = rms;
        rms_at.insert((theta * 10.0) as u32, rms);
        // Regression guards at about twice the measured values
        // (docs/validation.md: 1.1e-3 and 1.9e-2 at theta = 0.5).
        if theta == 0.5 {
            assert!(rms < 2e-3 && max < 4e-2, "theta 0.5: rms {rms}, max {max}");
        }
    }
    // The order of the expansion: with the quadrupole the error falls faster
    // than the theta^2 of a monopole-only tree.
    let slope = (rms_at[&6] / rms_at[&3]).ln() / 2f64.ln();
    println!("log-slope of the RMS error between theta 0.3 and 0.6: {slope:.2}");
    assert!(slope > 2.5, "slope {slope}");
}

#[test]
fn tree_conserves_momentum_to_its_accuracy() {
    let (pos, mass) = configuration(3000);
    let soft = Softening::new(Kernel::CubicSpline, 2.0e4);
    let tree = Tree::build(&pos, &mass);
    let t = tree.accelerations(&pos, &mass, &soft, 0.5, 6.674e-11);
    let mut total = [0.0; 3];
    let mut scale = 0.0;
    for i in 0..pos.len() {
        for a in 0..3 {
            total[a] += mass[i] * t[i].0[a];
        }
        scale += mass[i] * norm(&t[i].0);
    }
    let rel = norm(&total) / scale;
    println!("net force / sum |F| = {rel:e}");
    assert!(rel < 1e-3, "{rel}");
}

/// Steps inside a gravity interval skip the potential; their accelerations
/// must be the very bits of a walk that computes it.
#[test]
fn accelerations_without_the_potential_are_the_same_bits() {
    let (pos, mass) = configuration(3000);
    let soft = Softening::new(Kernel::CubicSpline, 2.0e4);
    let tree = Tree::build(&pos, &mass);
    let with = tree.accelerations(&pos, &mass, &soft, 0.5, 6.674e-11);
    let without = tree.accelerations_only(&pos, &mass, &soft, 0.5, 6.674e-11);
    assert!(with.iter().any(|w| w.1 != 0.0));
    for (i, (w, o)) in with.iter().zip(&without).enumerate() {
        assert_eq!(w.0.map(f64::to_bits), o.0.map(f64::to_bits), "particle {i}");
    }
}

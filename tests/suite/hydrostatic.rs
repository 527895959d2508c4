//! The paper's target, started at rest and unrelaxed, settles into
//! hydrostatic equilibrium (scenarios/validation/hydrostatic_target.toml):
//! its pressure against the cold-Tillotson layered sphere of the same
//! layer masses (shatter::analytic::hydrostatic), and the scalar virial
//! theorem `2 K + 3 int p dV + W = 0` with the solver's own gravity.
//!
//! `SHATTER_HYDROSTATIC_PARTICLES=N` runs it at another resolution (the
//! docs give 20k), with the same bounds; `SHATTER_HYDROSTATIC_SET` adds
//! scenario overrides, comma-separated (`sph.pressure_gradient=corrected`).

use crate::common::*;
use shatter::analytic::hydrostatic::{ColdLayer, ColdSphere};
use shatter::eos::Eos;
use shatter::kernel::Kernel;
use shatter::math::deterministic_sum;
use shatter::model::Model;

/// `-sum_j V_j r_ij dW/dr(r_ij)` over a cubic lattice of unit spacing
/// around one of its points: the discrete form of `-int x . grad W dV = 3`.
/// SPH's static equilibrium balances the discrete pressure virial with
/// gravity, so the continuum's `3 int p dV` carries this sum's error: the
/// scale to hold the virial ratio to.
fn lattice_virial_sum(kernel: Kernel, h_over_spacing: f64) -> f64 {
    let n = h_over_spacing.ceil() as i32;
    let mut sum = 0.0;
    for i in -n..=n {
        for j in -n..=n {
            for k in -n..=n {
                let r = f64::from(i * i + j * j + k * k).sqrt();
                if r > 0.0 {
                    sum -= r * kernel.dw_dr(r, h_over_spacing, 3);
                }
            }
        }
    }
    sum
}

fn particles() -> Option<String> {
    std::env::var("SHATTER_HYDROSTATIC_PARTICLES")
        .ok()
        .map(|n| format!("setup.particles={n}"))
}

#[test]
fn the_settled_target_holds_the_hydrostatic_pressure_of_its_layers() {
    let n = particles();
    let extra = env_overrides("SHATTER_HYDROSTATIC_SET");
    let overrides: Vec<&str> = n.iter().chain(&extra).map(String::as_str).collect();
    let (s, m) = scenario("scenarios/validation/hydrostatic_target.toml", &overrides);
    let mut sim = shatter::run::simulation::<3>(&s, &m).unwrap();
    advance(&mut sim, s.time.t_end_s);
    let st = &sim.state;
    let h = sim.h_m;

    // The reference: the same layer masses on their cold curves.
    let mat = |name: &str| m.iter().position(|x| x.name == name).unwrap() as u16;
    let (basalt, ice) = (mat("basalt"), mat("ice"));
    let layer_mass = |k: u16| {
        deterministic_sum(
            (0..st.len())
                .filter(|&i| st.material[i] == k)
                .map(|i| st.mass[i]),
        )
    };
    let tillotson = |k: u16| match &m[k as usize].eos {
        Eos::Tillotson(t) => t.clone(),
        other => panic!("not Tillotson: {other:?}"),
    };
    let (eb, ei) = (tillotson(basalt), tillotson(ice));
    let layers = [
        ColdLayer {
            mass_kg: layer_mass(basalt),
            eos: &eb,
        },
        ColdLayer {
            mass_kg: layer_mass(ice),
            eos: &ei,
        },
    ];
    let g_si = s.gravity.as_ref().unwrap().constant_si;
    let reference = ColdSphere::solve(&layers, g_si, 250.0).unwrap();
    let r_core = reference.layer_radii_m()[0];

    // Pressure as the hydro model has it; radius from the centre of mass
    // (the target is the scene's only body).
    let com = shatter::bodies::body_centre(st, 0).unwrap().position_m;
    let radius = |i: usize| (st.pos[i] - com).norm();
    let p_pa = sim.model.output_pressure(&m, st);
    let pressure = |i: usize| p_pa[i];
    // Mass-weighted mean pressure of a set of particles against the
    // reference's at the same particles.
    let compare = |idx: &[usize]| {
        let p = deterministic_sum(idx.iter().map(|&i| st.mass[i] * pressure(i)));
        let q = deterministic_sum(
            idx.iter()
                .map(|&i| st.mass[i] * reference.pressure_pa(radius(i))),
        );
        p / q - 1.0
    };

    // The core in shells one smoothing length thick, up to one smoothing
    // length below the interface (the kernel straddles it beyond).
    let mut worst_core = 0.0_f64;
    let mut inner = 0.0;
    while inner + 2.0 * h <= r_core {
        let idx: Vec<usize> = (0..st.len())
            .filter(|&i| (inner..inner + h).contains(&radius(i)))
            .collect();
        let e = compare(&idx);
        eprintln!(
            "core {:.0}-{:.0} km: {} particles, mean pressure {:+.2} % of the reference",
            inner / 1e3,
            (inner + h) / 1e3,
            idx.len(),
            100.0 * e
        );
        worst_core = worst_core.max(e.abs());
        inner += h;
    }
    // 50-km radial bins per material (printed, not bounded: the
    // interface's and the surface's errors, docs/validation.md).
    let mut lo = 0.0;
    while lo < reference.radius_m() + 50e3 {
        for (k, name) in [(basalt, "basalt"), (ice, "ice")] {
            let idx: Vec<usize> = (0..st.len())
                .filter(|&i| st.material[i] == k && (lo..lo + 50e3).contains(&radius(i)))
                .collect();
            if !idx.is_empty() {
                eprintln!(
                    "{name} {:.0}-{:.0} km: {} particles, mean pressure {:+.2} % of the reference",
                    lo / 1e3,
                    lo / 1e3 + 50.0,
                    idx.len(),
                    100.0 * compare(&idx)
                );
            }
        }
        lo += 50e3;
    }
    let shell: Vec<usize> = (0..st.len()).filter(|&i| st.material[i] == ice).collect();
    let e_shell = compare(&shell);

    // The virial theorem with the solver's gravity (direct summation).
    let w = sim.gravity_virial_j().unwrap();
    let pv3 = 3.0 * deterministic_sum((0..st.len()).map(|i| st.mass[i] * pressure(i) / st.rho[i]));
    let k = sim.budget().e_kin_j;
    let virial = (2.0 * k + pv3) / -w;
    let lattice = lattice_virial_sum(s.sph.kernel, s.sph.h_over_spacing) / 3.0 - 1.0;
    eprintln!(
        "{} particles, h = {:.1} km, {} steps to {:.0} min: reference p_c = {:.2} MPa, R_core = {:.1} km, R = {:.1} km; \
         core shells within {:.2} %, the ice shell's mean pressure {:+.2} %; (2K + 3 int p dV) / -W = {:.4} \
         (the lattice's kernel sum: {:+.2} %), K / |W| = {:.1e}",
        st.len(),
        h / 1e3,
        sim.steps,
        sim.t_s / 60.0,
        reference.central_pressure_pa() / 1e6,
        r_core / 1e3,
        reference.radius_m() / 1e3,
        100.0 * worst_core,
        100.0 * e_shell,
        virial,
        100.0 * lattice,
        k / w.abs()
    );
    assert!(st.first_non_finite().is_none());
    assert!(worst_core < 0.04, "a core shell is {worst_core} off");
    assert!(e_shell.abs() < 0.08, "the ice shell is {e_shell} off");
    assert!(
        (virial - 1.0).abs() < lattice.abs(),
        "virial ratio {virial}, beyond the lattice's {lattice}"
    );
    assert!(
        k < 1e-4 * w.abs(),
        "still moving: K / |W| = {}",
        k / w.abs()
    );
}

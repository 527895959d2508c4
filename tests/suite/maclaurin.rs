//! A spinning fluid body settles into the Maclaurin spheroid of its own
//! angular momentum (scenarios/validation/maclaurin_spheroid.toml): its
//! flattening, its angular velocity and its rigid rotation against
//! shatter::analytic::maclaurin, and its angular momentum kept.
//!
//! `SHATTER_MACLAURIN_SET` adds scenario overrides, comma-separated
//! (`setup.particles=20000,time.t_end_s=90000`; the docs give other
//! resolutions), with the same bounds.

use crate::common::*;
use shatter::bodies::body_figure;
use shatter::math::Tensor;
use shatter::particles::Particles;
use shatter::validation::maclaurin_report;

/// The mean over the particles within 0.6 of the largest radius of the
/// kernel sum `-sum_j V_j x_ij (x) grad_i W_ij`, the identity for the
/// continuum. SPH's pressure force carries its error along each axis; the
/// start lattice has it isotropic (1.02), and flattening the body deforms
/// the lattice unequally along the axes. Printed, not bounded: how it
/// bears on the figure is in docs/validation.md.
fn kernel_sum_tensor(st: &Particles<3>, kernel: shatter::kernel::Kernel, h: f64) -> Tensor<3> {
    let com = shatter::bodies::body_centre(st, 0).unwrap().position_m;
    let r = |i: usize| (st.pos[i] - com).norm();
    let r_max = (0..st.len()).map(r).fold(0.0, f64::max);
    let inner: Vec<usize> = (0..st.len()).filter(|&i| r(i) < 0.6 * r_max).collect();
    let mut mean = Tensor::<3>::zeros();
    for &i in &inner {
        for j in 0..st.len() {
            let x_ij = st.pos[i] - st.pos[j];
            let d = x_ij.norm();
            if j != i && d < h {
                let grad = x_ij * (kernel.dw_dr(d, h, 3) / d);
                mean -= x_ij * grad.transpose() * (st.mass[j] / st.rho[j]);
            }
        }
    }
    mean / inner.len() as f64
}

#[test]
fn a_spinning_fluid_body_settles_into_its_maclaurin_spheroid() {
    let extra = env_overrides("SHATTER_MACLAURIN_SET");
    let overrides: Vec<&str> = extra.iter().map(String::as_str).collect();
    let (s, m) = scenario("scenarios/validation/maclaurin_spheroid.toml", &overrides);
    let mut sim = shatter::run::simulation::<3>(&s, &m).unwrap();
    let l0 = body_figure(&sim.state, 0).unwrap().spin_kgm2ps;
    advance(&mut sim, s.time.t_end_s);
    let st = &sim.state;
    assert!(st.first_non_finite().is_none());
    let g_si = s.gravity.as_ref().unwrap().constant_si;
    let r = maclaurin_report(st, 0, g_si, sim.t_s).unwrap();
    let dl = (body_figure(st, 0).unwrap().spin_kgm2ps - l0).norm() / l0.norm();
    let k = kernel_sum_tensor(st, sim.kernel, sim.h_m);
    let [a1, a2, c] = r.semi_axes_m;
    eprintln!(
        "{} particles, h = {:.1} km, {} steps to {:.0} min: semi-axes {:.2}, {:.2}, {:.2} km, flattening {:.4} \
         against the spheroid's {:.4} (e = {:.4}; {:+.2} %); Omega {:.5e} against {:.5e} rad/s ({:+.2} %); \
         non-rigid RMS {:.4} of Omega a; |dL| / L = {:.1e}; rho {:.1} kg/m^3; \
         kernel sums K_xx, K_yy, K_zz = {:.4}, {:.4}, {:.4}",
        st.len(),
        sim.h_m / 1e3,
        sim.steps,
        sim.t_s / 60.0,
        a1 / 1e3,
        a2 / 1e3,
        c / 1e3,
        r.flattening,
        r.flattening_exact,
        r.eccentricity_exact,
        100.0 * r.flattening_error_rel,
        r.omega_radps,
        r.omega_exact_radps,
        100.0 * r.omega_error_rel,
        r.nonrigid_rms_rel,
        dl,
        r.mean_density_kgm3,
        k[(0, 0)],
        k[(1, 1)],
        k[(2, 2)],
    );
    // The shape: 5 % of the flattening (a 10 % error in G moves it by 7-9 %;
    // the sphere it started as is 100 % off).
    assert!(r.flattening_error_rel.abs() < 0.05, "{r:?}");
    // The size, through the angular velocity the spin needs: 1 %.
    assert!(r.omega_error_rel.abs() < 0.01, "{r:?}");
    // Settled: the flows that flattened it (19 m/s, 12 % of Omega a, at 30
    // min) have damped into rigid rotation.
    assert!(r.nonrigid_rms_rel < 0.01, "{r:?}");
    // Angular momentum: 1e-3 of L would move the predicted flattening by
    // about 0.2 %, a twentieth of its bound.
    assert!(dl < 1e-3, "angular momentum changed by {dl}");
}

/// `shatter validate` reports the same measures, as JSON (a short, coarse
/// run: what is checked here is the report, not the physics).
#[test]
fn validate_reports_the_figure_against_the_spheroid() {
    let out = shatter_ok(&[
        "validate",
        repo("scenarios/validation/maclaurin_spheroid.toml")
            .to_str()
            .unwrap(),
        "--set",
        "setup.particles=300",
        "--set",
        "time.t_end_s=600",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // The spin was set for e = 0.6 of the nominal sphere.
    let e = v["eccentricity_exact"].as_f64().unwrap();
    assert!((e - 0.6).abs() < 0.01, "{v}");
    for key in [
        "flattening",
        "flattening_error_rel",
        "omega_error_rel",
        "nonrigid_rms_rel",
        "angular_momentum_drift_rel",
        "steps",
    ] {
        assert!(v[key].is_number(), "{key} missing: {v}");
    }
    // Ten minutes into the flattening it is far from the spheroid.
    assert!(v["flattening"].as_f64().unwrap() < 0.5 * v["flattening_exact"].as_f64().unwrap());
    // One material of another kind: refused with a message, exit code 2.
    let out = shatter(&[
        "validate",
        repo("scenarios/validation/hydrostatic_target.toml")
            .to_str()
            .unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
}

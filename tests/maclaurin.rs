//! A spinning fluid body settles into the Maclaurin spheroid of its own
//! angular momentum (scenarios/validation/maclaurin_spheroid.toml): its
//! flattening, its angular velocity and its rigid rotation against
//! shatter::analytic::maclaurin, and its angular momentum kept.
//!
//! `SHATTER_MACLAURIN_SET` adds scenario overrides, comma-separated
//! (`setup.particles=20000,time.t_end_s=90000`; the docs give other
//! resolutions), with the same bounds.

mod common;
use common::*;
use shatter::analytic::maclaurin::MaclaurinSpheroid;
use shatter::bodies::body_figure;
use shatter::math::{Tensor, deterministic_sum};
use shatter::particles::Particles;

fn extra_overrides() -> Vec<String> {
    std::env::var("SHATTER_MACLAURIN_SET")
        .map(|v| {
            v.split(',')
                .filter(|o| !o.is_empty())
                .map(String::from)
                .collect()
        })
        .unwrap_or_default()
}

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
    let extra = extra_overrides();
    let overrides: Vec<&str> = extra.iter().map(String::as_str).collect();
    let (s, m) = scenario("scenarios/validation/maclaurin_spheroid.toml", &overrides);
    let mut sim = shatter::run::simulation::<3>(&s, &m).unwrap();
    let start = body_figure(&sim.state, 0).unwrap();
    advance(&mut sim, s.time.t_end_s);
    let st = &sim.state;
    assert!(st.first_non_finite().is_none());
    let fig = body_figure(st, 0).unwrap();

    // The reference: the spheroid of the body's mass, mean density (mass
    // over its SPH volume) and angular momentum, at the solver's G.
    let volume = deterministic_sum((0..st.len()).map(|i| st.mass[i] / st.rho[i]));
    let rho = fig.mass_kg / volume;
    let l = fig.spin_kgm2ps.norm();
    let g_si = s.gravity.as_ref().unwrap().constant_si;
    let reference = MaclaurinSpheroid::with_angular_momentum(l, fig.mass_kg, rho, g_si).unwrap();

    let [a1, a2, c] = fig.semi_axes_m;
    let a = (a1 * a2).sqrt();
    let flattening = 1.0 - c / a;
    let want = 1.0 - reference.polar_radius_m() / reference.equatorial_radius_m();
    let e_flat = flattening / want - 1.0;
    let omega = fig.angular_velocity_radps.norm();
    let e_omega = omega / reference.angular_velocity_radps() - 1.0;
    let nonrigid = fig.nonrigid_rms_mps / (omega * a);
    let k = kernel_sum_tensor(st, sim.kernel, sim.h_m);
    let dl = (fig.spin_kgm2ps - start.spin_kgm2ps).norm() / start.spin_kgm2ps.norm();
    eprintln!(
        "{} particles, h = {:.1} km, {} steps to {:.0} min: semi-axes {:.2}, {:.2}, {:.2} km, flattening {:.4} \
         against the spheroid's {:.4} (e = {:.4}; {:+.2} %); Omega {:.5e} against {:.5e} rad/s ({:+.2} %); \
         non-rigid RMS {:.3} m/s = {:.4} of Omega a; |dL| / L = {:.1e}; rho {:.1} kg/m^3; \
         kernel sums K_xx, K_yy, K_zz = {:.4}, {:.4}, {:.4}",
        st.len(),
        sim.h_m / 1e3,
        sim.steps,
        sim.t_s / 60.0,
        a1 / 1e3,
        a2 / 1e3,
        c / 1e3,
        flattening,
        want,
        reference.eccentricity,
        100.0 * e_flat,
        omega,
        reference.angular_velocity_radps(),
        100.0 * e_omega,
        fig.nonrigid_rms_mps,
        nonrigid,
        dl,
        rho,
        k[(0, 0)],
        k[(1, 1)],
        k[(2, 2)],
    );
    // The shape: 5 % of the flattening (a 10 % error in G moves it by 7-9 %;
    // the sphere it started as is 100 % off).
    assert!(
        e_flat.abs() < 0.05,
        "flattening {flattening} against {want}"
    );
    // The size, through the angular velocity the spin needs: 1 %.
    assert!(
        e_omega.abs() < 0.01,
        "Omega {omega} against {:?}",
        reference
    );
    // Settled: the flows that flattened it (19 m/s, 12 % of Omega a, at 30
    // min) have damped into rigid rotation.
    assert!(nonrigid < 0.01, "non-rigid motion {nonrigid} of Omega a");
    // Angular momentum: 1e-3 of L would move the predicted flattening by
    // about 0.2 %, a twentieth of its bound.
    assert!(dl < 1e-3, "angular momentum changed by {dl}");
}

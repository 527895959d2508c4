//! What a physical model supplies to the solver: its extra evolved fields and
//! the SPH right-hand sides.
//!
//! The rheology is chosen once per scene by a type parameter, never per
//! particle pair: the hydro model's fields are `()`, so a hydro run allocates
//! no stress, damage or flaw arrays and its loops are specialised at compile
//! time. The solid model implements the same trait with its own fields.

use crate::kernel::KernelEval;
use crate::material::Material;
use crate::neighbour::NeighbourList;
use crate::particles::{Fields, Particles, Rates};
use rayon::prelude::*;

/// Everything constant over one derivative evaluation.
#[derive(Clone, Debug)]
pub struct SphContext<'a, const D: usize> {
    pub kernel: KernelEval<D>,
    /// Kernel support radius `h` \[m\] (see [`crate::kernel`]).
    pub h_m: f64,
    pub materials: &'a [Material],
    /// Balsara (1995) switch on the artificial viscosity.
    pub balsara: bool,
}

impl<const D: usize> SphContext<'_, D> {
    /// Monaghan's smoothing length `h / 2`: the length that the artificial
    /// viscosity's `mu_ij` and the Courant condition are written with, so that
    /// `alpha`, `beta` and the CFL factor keep their usual meaning.
    pub fn h_smooth_m(&self) -> f64 {
        0.5 * self.h_m
    }
}

/// A rheology: the hydro model or the solid model of the paper. Cloned
/// for each of the shooting aim's approaches (`crate::run::aim`).
pub trait Model<const D: usize>: Clone + Send + Sync {
    /// Extra per-particle fields evolved in time.
    type Fields: Fields;
    /// `"hydro"` or `"solid"`.
    fn name(&self) -> &'static str;
    /// The model's fields for particles as set up (zero stress, no damage,
    /// seeded flaws for the solid model).
    fn init_fields(&self, s: &Particles<D>, materials: &[Material]) -> Self::Fields;
    /// Sets the densities of `s` from its positions where the model takes
    /// them from a kernel sum (the hydro model's `sph.density =
    /// "summation"`) and says so; called before [`Self::rates`] at every
    /// evaluation. Nothing, and `false`, where the density is integrated
    /// (eq. 1), the default.
    fn update_density(
        &self,
        _ctx: &SphContext<'_, D>,
        _s: &mut Particles<D, Self::Fields>,
        _nl: &NeighbourList,
    ) -> bool {
        false
    }

    /// Fills `out` with the time derivatives of `s` (all entries overwritten).
    fn rates(
        &self,
        ctx: &SphContext<'_, D>,
        s: &Particles<D, Self::Fields>,
        nl: &NeighbourList,
        out: &mut Rates<D, <Self::Fields as Fields>::Rates>,
    );
    /// Brings a state just advanced by the integrator back to the admissible
    /// set (the solid model's yield surface and damage bounds); nothing for
    /// the hydro model.
    fn project(&self, _materials: &[Material], _s: &mut Particles<D, Self::Fields>) {}
    /// Pressure of every particle of `s` as the model sees it \[Pa\] (for
    /// outputs): the strengthless EOS unless the model says otherwise.
    fn output_pressure(&self, materials: &[Material], s: &Particles<D, Self::Fields>) -> Vec<f64> {
        (0..s.len())
            .into_par_iter()
            .map(|i| {
                materials[s.material[i] as usize]
                    .eos
                    .evaluate_strengthless(s.rho[i], s.u[i])
                    .pressure_pa
            })
            .collect()
    }
}

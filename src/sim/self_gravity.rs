//! The scene's self-gravity as a [`super::Simulation`] drives it: the
//! tree's settings and softening and, when gravity is sub-stepped
//! ([`GravityHistory`], docs/speed-vs-error.md), the field's history and
//! the open interval. A scene without gravity has none of it and builds no
//! tree.

use crate::gravity::{GravityParams, Softening, Tree};
use crate::integrate::{GravityHistory, IntervalCorrection, TimeStepParams};
use crate::kernel::Kernel;
use crate::math::{Vector, deterministic_sum};

pub(super) struct SelfGravity {
    pub params: GravityParams,
    pub soft: Softening,
    /// Potential energy at the last evaluation [J]; `None` where
    /// sub-stepped gravity left it out (an interval that does not end at an
    /// output time: [`Self::e_grav_now`] computes it if asked).
    pub e_grav_j: Option<f64>,
    /// Sub-stepped gravity only: the last evaluations of the field.
    pub history: GravityHistory,
    /// The open interval `(end_s, at_cap)`, `at_cap` when it ends at the
    /// caller's cap (an output time), where the potential energy is wanted.
    pub interval: Option<(f64, bool)>,
    /// Tree builds and walks so far.
    pub evaluations: u64,
}

/// Tree accelerations (3-vectors) at `pos` and, if asked for, the
/// potential energy (the accelerations are the same bits either way).
fn tree_gravity<const D: usize>(
    params: &GravityParams,
    soft: &Softening,
    pos: &[Vector<D>],
    mass: &[f64],
    potential: bool,
) -> (Vec<[f64; 3]>, Option<f64>) {
    let pos: Vec<[f64; 3]> = pos.iter().map(super::to3).collect();
    let tree = Tree::build(&pos, mass);
    let (theta, g) = (params.theta, params.constant_si);
    if !potential {
        let a = tree.accelerations_only(&pos, mass, soft, theta, g);
        return (a.into_iter().map(|(a, _)| a).collect(), None);
    }
    let a = tree.accelerations(&pos, mass, soft, theta, g);
    let e_grav_j = 0.5 * deterministic_sum((0..mass.len()).map(|i| mass[i] * a[i].1));
    (a.into_iter().map(|(a, _)| a).collect(), Some(e_grav_j))
}

impl SelfGravity {
    /// Softening: `softening_length_m`, or the smoothing length.
    pub fn new(params: GravityParams, kernel: Kernel, h_m: f64) -> Self {
        let soft = Softening::new(kernel, params.softening_length_m.unwrap_or(h_m));
        Self {
            params,
            soft,
            e_grav_j: Some(0.0),
            history: GravityHistory::default(),
            interval: None,
            evaluations: 0,
        }
    }

    /// The field at `pos`; records the potential energy if `potential`.
    pub fn field<const D: usize>(
        &mut self,
        pos: &[Vector<D>],
        mass: &[f64],
        potential: bool,
    ) -> Vec<[f64; 3]> {
        let (acc, e_grav_j) = tree_gravity(&self.params, &self.soft, pos, mass, potential);
        self.e_grav_j = e_grav_j;
        self.evaluations += 1;
        acc
    }

    /// The potential energy [J] of the last evaluation, computed from `pos`
    /// where that evaluation left it out (the same positions wherever
    /// gravity is synchronised).
    pub fn e_grav_now<const D: usize>(&self, pos: &[Vector<D>], mass: &[f64]) -> f64 {
        self.e_grav_j.unwrap_or_else(|| {
            tree_gravity(&self.params, &self.soft, pos, mass, true)
                .1
                .expect("asked for")
        })
    }

    /// Adds the predicted field at `t_s` to the accelerations `acc` of the
    /// particles that are not `frozen`.
    pub fn add_predicted<const D: usize>(&self, t_s: f64, frozen: &[bool], acc: &mut [Vector<D>]) {
        for (i, a) in acc.iter_mut().enumerate() {
            if !frozen[i] {
                let g = self.history.predicted(i, t_s);
                for d in 0..D.min(3) {
                    a[d] += g[d];
                }
            }
        }
    }

    /// Opens an interval at `t_s` of at most `substeps` SPH steps of
    /// `next_dt_s`, never past `dt_cap_s` or `dt_max_s` and short enough
    /// for the acceleration criterion on the gravity alone; the time to the
    /// cap is split into equal intervals, so that none is a sliver.
    pub fn open_interval(
        &mut self,
        t_s: f64,
        next_dt_s: f64,
        time_step: &TimeStepParams,
        h_m: f64,
        dt_cap_s: f64,
    ) {
        let n = self.params.substeps;
        let g_max = self
            .history
            .acc
            .iter()
            .map(|g| (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt())
            .fold(0.0, f64::max);
        // A tenth of a step short of n steps, so that the interval still
        // takes n equal steps when the limit shrinks a little inside it.
        let mut span = (next_dt_s * (f64::from(n) - 0.1)).min(time_step.dt_max_s);
        if g_max > 0.0 {
            span = span.min(time_step.acc_factor * (0.5 * h_m / g_max).sqrt());
        }
        let at_cap = dt_cap_s.is_finite() && {
            let k = (dt_cap_s / span).ceil().max(1.0);
            span = dt_cap_s / k;
            k == 1.0
        };
        self.interval = Some((t_s + span, at_cap));
    }

    /// When the SPH steps have reached the open interval's end (`t_s`
    /// within rounding of it), closes it: the field at `pos`, and the
    /// corrections of positions, velocities and accelerations from the
    /// predicted field to it ([`GravityHistory::advance`]), with the
    /// interval's exact end time.
    pub fn close_interval<const D: usize>(
        &mut self,
        t_s: f64,
        pos: &[Vector<D>],
        mass: &[f64],
    ) -> Option<(f64, Vec<IntervalCorrection>)> {
        let (end_s, at_cap) = self.interval?;
        if end_s - t_s > 1e-9 * (end_s - self.history.t_s) {
            return None;
        }
        let acc = self.field(pos, mass, at_cap);
        self.interval = None;
        Some((end_s, self.history.advance(end_s, acc)))
    }
}

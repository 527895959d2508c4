//! Flaws of the Grady & Kipp (1980) brittle-failure model, seeded as Benz &
//! Asphaug (1995, Sect. 3.3) describe.
//!
//! The number of flaws per unit volume that activate at a tensile strain
//! below `eps` is the Weibull distribution of eq. (10), `n(eps) = k eps^m`.
//! A body part of volume `V` (one material of one body) holds its flaws in
//! order of threshold: the `j`-th weakest activates at
//! `eps_j = (j / (k V))^(1/m)`, so that exactly `j` flaws of the part have a
//! threshold at or below `eps_j`. Flaws are handed to particles of the part
//! drawn uniformly at random, one after the other, until every particle
//! holds at least one; that takes about `N ln N` flaws for `N` particles
//! (the coupon collector), the count Benz & Asphaug give.
//!
//! The draw is reproducible: a PCG stream (O'Neill 2014) seeded from the
//! scenario's seed, the body and the material, and the assignment does not
//! depend on the thread count.

use rand_core::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Activation thresholds per particle, ascending, in one flat array.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Flaws {
    /// Particle `i`'s thresholds are `eps[offsets[i]..offsets[i + 1]]`.
    pub offsets: Vec<u32>,
    /// Activation strains (dimensionless).
    pub eps: Vec<f64>,
}

impl Flaws {
    /// Thresholds of particle `i`, ascending.
    #[inline]
    pub fn of(&self, i: usize) -> &[f64] {
        &self.eps[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// Number of flaws of particle `i`.
    #[inline]
    pub fn count(&self, i: usize) -> u32 {
        self.offsets[i + 1] - self.offsets[i]
    }

    /// Flaws of particle `i` that a tensile strain `strain` activates.
    #[inline]
    pub fn activated(&self, i: usize, strain: f64) -> u32 {
        self.of(i).partition_point(|&e| e <= strain) as u32
    }
}

/// One body part's flaws: the Weibull parameters and volume of the part.
#[derive(Clone, Copy, Debug)]
pub struct Part {
    pub weibull_k_m3: f64,
    pub weibull_m: f64,
    pub volume_m3: f64,
}

/// Threshold of the `j`-th weakest flaw (`j >= 1`) of a part, in logarithms
/// so that `k V` (1e61 m^-3 times 1e17 m^3 for Ceres) cannot overflow.
#[inline]
pub fn threshold(j: u64, part: &Part) -> f64 {
    (((j as f64).ln() - part.weibull_k_m3.ln() - part.volume_m3.ln()) / part.weibull_m).exp()
}

/// A uniform index below `n` from one 64-bit draw (Lemire's multiply-shift;
/// the bias, below `n / 2^64`, is far beneath anything a flaw count shows).
#[inline]
fn index(rng: &mut Pcg64Mcg, n: usize) -> usize {
    ((u128::from(rng.next_u64()) * n as u128) >> 64) as usize
}

/// Seeds flaws for particles grouped into parts: `part_of[i]` is particle
/// `i`'s part (`None`: no flaws, as for a material without strength) and
/// `parts[k]` the part's parameters. `seed` and the part index fix the
/// random stream of each part.
pub fn seed_flaws(part_of: &[Option<usize>], parts: &[Part], seed: u64) -> Flaws {
    let n = part_of.len();
    let mut lists: Vec<Vec<f64>> = vec![Vec::new(); n];
    for (k, part) in parts.iter().enumerate() {
        let members: Vec<usize> = (0..n).filter(|&i| part_of[i] == Some(k)).collect();
        if members.is_empty() {
            continue;
        }
        let stream = seed ^ (k as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let mut rng = Pcg64Mcg::seed_from_u64(stream);
        let mut without = members.len();
        let mut j = 0u64;
        while without > 0 {
            j += 1;
            let i = members[index(&mut rng, members.len())];
            if lists[i].is_empty() {
                without -= 1;
            }
            // Thresholds rise with j, so each list stays sorted.
            lists[i].push(threshold(j, part));
        }
    }
    let mut offsets = Vec::with_capacity(n + 1);
    offsets.push(0u32);
    let mut eps = Vec::with_capacity(lists.iter().map(Vec::len).sum());
    for l in lists {
        eps.extend_from_slice(&l);
        offsets.push(eps.len() as u32);
    }
    Flaws { offsets, eps }
}

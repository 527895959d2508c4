//! Fixed-radius neighbour search on a sparse cell grid.
//!
//! The paper uses one constant smoothing length (Sect. 3), so the search
//! radius is the kernel support `h` for every pair. Cells of edge `h` are keyed
//! by their integer coordinates and only *occupied* cells are stored, sorted,
//! so memory is `O(N)` however far the ejecta fly (a thousandfold growth of
//! the extent adds no cells). Cell lookup is a binary search over the sorted
//! occupied cells.
//!
//! Variable `h` would use cells of the largest `h` and the same lists with a
//! per-pair radius `max(h_i, h_j)`; [`NeighbourList`] does not assume a single
//! radius.

use crate::math::Vector;
use rayon::prelude::*;

/// Neighbour lists in compressed sparse row form: the neighbours of particle
/// `i` are `indices[offsets[i]..offsets[i + 1]]`, the particle itself
/// excluded, each pair listed from both sides. The order within a list is
/// fixed by the cell order, so it is the same for every thread count.
#[derive(Clone, Debug, Default)]
pub struct NeighbourList {
    pub offsets: Vec<usize>,
    pub indices: Vec<u32>,
}

impl NeighbourList {
    #[inline]
    pub fn of(&self, i: usize) -> &[u32] {
        &self.indices[self.offsets[i]..self.offsets[i + 1]]
    }

    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Total number of (directed) pairs.
    pub fn pairs(&self) -> usize {
        self.indices.len()
    }
}

/// Occupied cells of a grid with edge `cell_m`, particles sorted by cell.
#[derive(Clone, Debug)]
pub struct CellGrid<const D: usize> {
    cell_m: f64,
    /// Sorted, unique occupied cell coordinates.
    cells: Vec<[i64; D]>,
    /// `order[cell_start[c]..cell_start[c + 1]]` are the particles of cell `c`.
    cell_start: Vec<usize>,
    order: Vec<u32>,
}

impl<const D: usize> CellGrid<D> {
    /// Builds the grid in parallel. All positions must be finite.
    pub fn build(positions: &[Vector<D>], cell_m: f64) -> Self {
        assert!(
            cell_m > 0.0 && cell_m.is_finite(),
            "cell size must be positive"
        );
        let inv = 1.0 / cell_m;
        let mut keyed: Vec<([i64; D], u32)> = positions
            .par_iter()
            .enumerate()
            .map(|(i, x)| {
                let mut c = [0i64; D];
                for d in 0..D {
                    c[d] = (x[d] * inv).floor() as i64;
                }
                (c, i as u32)
            })
            .collect();
        // Keys are unique (index included), so the unstable sort is deterministic.
        keyed.par_sort_unstable();
        let mut cells = Vec::new();
        let mut cell_start = Vec::new();
        for (k, (c, _)) in keyed.iter().enumerate() {
            if cells.last() != Some(c) {
                cells.push(*c);
                cell_start.push(k);
            }
        }
        cell_start.push(keyed.len());
        let order = keyed.into_iter().map(|(_, i)| i).collect();
        Self {
            cell_m,
            cells,
            cell_start,
            order,
        }
    }

    pub fn occupied_cells(&self) -> usize {
        self.cells.len()
    }

    fn find(&self, c: &[i64; D]) -> Option<usize> {
        self.cells.binary_search(c).ok()
    }

    /// Indices of the occupied cells adjacent to (and including) cell `k`.
    fn adjacent(&self, k: usize, out: &mut Vec<usize>) {
        out.clear();
        let base = self.cells[k];
        let n = 3usize.pow(D as u32);
        for code in 0..n {
            let mut c = base;
            let mut rest = code;
            for d in 0..D {
                c[d] += (rest % 3) as i64 - 1;
                rest /= 3;
            }
            if let Some(j) = self.find(&c) {
                out.push(j);
            }
        }
        out.sort_unstable();
    }

    /// All pairs closer than `radius_m` (at most the cell size), each list in
    /// ascending index order.
    pub fn neighbours(&self, positions: &[Vector<D>], radius_m: f64) -> NeighbourList {
        assert!(radius_m <= self.cell_m * (1.0 + 1e-12));
        let r2 = radius_m * radius_m;
        let n = positions.len();
        // Per cell: its particles' list lengths and the lists end to end (one
        // buffer per cell, not one per particle).
        let per_cell: Vec<(Vec<usize>, Vec<u32>)> = (0..self.cells.len())
            .into_par_iter()
            .map_init(Vec::new, |adj, k| {
                self.adjacent(k, adj);
                let mine = &self.order[self.cell_start[k]..self.cell_start[k + 1]];
                let mut counts = Vec::with_capacity(mine.len());
                let mut flat = Vec::new();
                for &i in mine {
                    let before = flat.len();
                    let xi = positions[i as usize];
                    for &c in adj.iter() {
                        for &j in &self.order[self.cell_start[c]..self.cell_start[c + 1]] {
                            if j != i && (positions[j as usize] - xi).norm_squared() < r2 {
                                flat.push(j);
                            }
                        }
                    }
                    flat[before..].sort_unstable();
                    counts.push(flat.len() - before);
                }
                (counts, flat)
            })
            .collect();
        let mut offsets = vec![0usize; n + 1];
        for (k, (counts, _)) in per_cell.iter().enumerate() {
            let mine = &self.order[self.cell_start[k]..self.cell_start[k + 1]];
            for (&i, &c) in mine.iter().zip(counts) {
                offsets[i as usize + 1] = c;
            }
        }
        for i in 0..n {
            offsets[i + 1] += offsets[i];
        }
        let mut indices = vec![0u32; offsets[n]];
        for (k, (counts, flat)) in per_cell.iter().enumerate() {
            let mine = &self.order[self.cell_start[k]..self.cell_start[k + 1]];
            let mut at = 0;
            for (&i, &c) in mine.iter().zip(counts) {
                let s = offsets[i as usize];
                indices[s..s + c].copy_from_slice(&flat[at..at + c]);
                at += c;
            }
        }
        NeighbourList { offsets, indices }
    }
}

/// Neighbour lists with a Verlet skin: candidate lists of radius
/// `radius (1 + skin)` are kept while no particle has moved more than half
/// the skin since they were built, and each evaluation only filters them to
/// the exact radius. The result is the exact fixed-radius list with every
/// list in ascending index order, so it does not depend on when the
/// candidates were last rebuilt (a resumed run gets the same lists as an
/// uninterrupted one) nor on the thread count.
///
/// Cost: a rebuild searches `(1 + skin)^D` times the volume; between rebuilds
/// each particle checks only its candidates instead of `3^D` grid cells. In a
/// collision, where the bulk moves about 1 km per step and the support is
/// 70 km, a skin of 0.2 rebuilds every 5 to 10 steps.
#[derive(Clone, Debug, Default)]
pub struct VerletLists<const D: usize> {
    skin: f64,
    radius_m: f64,
    reference: Vec<Vector<D>>,
    candidates: NeighbourList,
    rebuilds: u64,
}

impl<const D: usize> VerletLists<D> {
    /// `skin` is a fraction of the search radius; 0 rebuilds at every call.
    pub fn new(skin: f64) -> Self {
        assert!(skin >= 0.0 && skin.is_finite(), "skin must be >= 0");
        Self {
            skin,
            ..Self::default()
        }
    }

    /// How many times the candidate lists were built.
    pub fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    fn valid_for(&self, positions: &[Vector<D>], radius_m: f64) -> bool {
        if self.reference.len() != positions.len() || self.radius_m != radius_m || self.skin == 0.0
        {
            return false;
        }
        // Two particles that each moved at most d changed their distance by
        // at most 2 d: the candidates hold every pair while 2 d <= skin.
        let half_skin2 = (0.5 * self.skin * radius_m).powi(2);
        positions
            .par_iter()
            .zip(self.reference.par_iter())
            .all(|(x, r)| (x - r).norm_squared() <= half_skin2)
    }

    /// All pairs closer than `radius_m`, each list in ascending index order.
    pub fn neighbours(&mut self, positions: &[Vector<D>], radius_m: f64) -> NeighbourList {
        if !self.valid_for(positions, radius_m) {
            let outer = radius_m * (1.0 + self.skin);
            self.candidates = CellGrid::build(positions, outer).neighbours(positions, outer);
            self.reference = positions.to_vec();
            self.radius_m = radius_m;
            self.rebuilds += 1;
        }
        let r2 = radius_m * radius_m;
        let c = &self.candidates;
        // One distance test per candidate: blocks of particles filter into
        // their own buffers in parallel, which are then laid end to end.
        let n = positions.len();
        let blocks: Vec<(Vec<usize>, Vec<u32>)> = (0..n.div_ceil(FILTER_BLOCK))
            .into_par_iter()
            .map(|b| {
                let range = b * FILTER_BLOCK..((b + 1) * FILTER_BLOCK).min(n);
                let mut counts = Vec::with_capacity(range.len());
                // Sized for every candidate, then written without a branch
                // per test (a kept index advances the end, a dropped one is
                // overwritten): about half the candidates go, so a branch
                // would be mispredicted half the time.
                let mut kept = vec![0u32; c.offsets[range.end] - c.offsets[range.start]];
                let mut len = 0;
                for i in range {
                    let before = len;
                    let xi = positions[i];
                    for &j in c.of(i) {
                        kept[len] = j;
                        len += usize::from((positions[j as usize] - xi).norm_squared() < r2);
                    }
                    counts.push(len - before);
                }
                kept.truncate(len);
                (counts, kept)
            })
            .collect();
        let mut offsets = Vec::with_capacity(n + 1);
        offsets.push(0);
        for (counts, _) in &blocks {
            for k in counts {
                offsets.push(offsets.last().copied().unwrap_or(0) + k);
            }
        }
        let mut indices = vec![0u32; offsets[n]];
        let mut rest = indices.as_mut_slice();
        let mut dests = Vec::with_capacity(blocks.len());
        for (_, kept) in &blocks {
            let (head, tail) = rest.split_at_mut(kept.len());
            dests.push(head);
            rest = tail;
        }
        dests
            .into_par_iter()
            .zip(blocks.par_iter())
            .for_each(|(d, (_, kept))| d.copy_from_slice(kept));
        NeighbourList { offsets, indices }
    }
}

/// Particles per parallel block of the Verlet filter.
const FILTER_BLOCK: usize = 512;

/// Brute-force reference: all pairs closer than `radius_m`, `O(N^2)`.
pub fn brute_force_neighbours<const D: usize>(
    positions: &[Vector<D>],
    radius_m: f64,
) -> Vec<Vec<u32>> {
    let r2 = radius_m * radius_m;
    (0..positions.len())
        .map(|i| {
            (0..positions.len())
                .filter(|&j| j != i && (positions[j] - positions[i]).norm_squared() < r2)
                .map(|j| j as u32)
                .collect()
        })
        .collect()
}

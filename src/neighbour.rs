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

    /// Each pair of occupied cells at most `reach` cells apart in every axis
    /// (a cell with itself included, the others once) with the squared gap
    /// between the two cells' boxes.
    fn cell_pairs(&self, reach: i64) -> Vec<(u32, u32, f64)> {
        let span = (2 * reach + 1) as usize;
        let codes = span.pow(D as u32);
        let per_cell: Vec<Vec<(u32, u32, f64)>> = (0..self.cells.len())
            .into_par_iter()
            .map(|a| {
                let mut out = Vec::new();
                for code in 0..codes {
                    let (mut c, mut rest, mut gap2) = (self.cells[a], code, 0.0);
                    for d in 0..D {
                        let k = (rest % span) as i64 - reach;
                        rest /= span;
                        c[d] += k;
                        let g = (k.abs() - 1).max(0) as f64 * self.cell_m;
                        gap2 += g * g;
                    }
                    if let Some(b) = self.find(&c).filter(|&b| b >= a) {
                        out.push((a as u32, b as u32, gap2));
                    }
                }
                out
            })
            .collect();
        per_cell.concat()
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
                let reach: usize = adj
                    .iter()
                    .map(|&c| self.cell_start[c + 1] - self.cell_start[c])
                    .sum();
                let mut flat = Vec::new();
                for &i in mine {
                    // Room for every candidate, then compacted.
                    let before = flat.len();
                    flat.resize(before + reach, 0);
                    let mut len = before;
                    for &c in adj.iter() {
                        let cell = &self.order[self.cell_start[c]..self.cell_start[c + 1]];
                        len = keep_within(positions, i, cell, r2, &mut flat, len);
                    }
                    flat.truncate(len);
                    flat[before..].sort_unstable();
                    counts.push(len - before);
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
/// `R = radius (1 + skin)` are kept while they provably hold every pair
/// closer than `radius`, and each evaluation only filters them to the exact
/// radius. The result is the exact fixed-radius list with every list in
/// ascending index order, so it does not depend on when the candidates were
/// last rebuilt (a resumed run gets the same lists as an uninterrupted one)
/// nor on the thread count.
///
/// When are the candidates still complete? A pair missing from them was
/// farther apart than `R` at the last build and is closer than `radius` now
/// only if the two particles' displacements since then differ by more than
/// `skin radius`. The classic test bounds that difference by twice the
/// largest displacement, so a bulk motion of half the skin forces a rebuild
/// although nothing moved relative to its neighbours: in a collision, where
/// the bodies move about 1 km per step and the support is 70 km, every 5 to
/// 10 steps. Where that test fails, [`VerletLists`] bounds the difference
/// cell by cell on the build's grid (cells of edge `R`): with `u_C` the
/// centre and `e_C` the half-diagonal of the box spanned by the
/// displacements in cell `C`, two particles in cells `A` and `B` differ by at
/// most `e_A + e_B + |u_A - u_B|`, and only cells whose boxes were within
/// `radius + 2 max|d|` can hold a pair that closed in. So bodies that move
/// whole, however fast, keep their lists (see `VerletLists::valid_for`).
///
/// Cost: a rebuild searches `(1 + skin)^D` times the volume; between rebuilds
/// each particle checks only its candidates instead of `3^D` grid cells.
#[derive(Clone, Debug, Default)]
pub struct VerletLists<const D: usize> {
    skin: f64,
    radius_m: f64,
    reference: Vec<Vector<D>>,
    candidates: NeighbourList,
    /// The grid of the last build (at `reference`), for the cell-wise test.
    grid: Option<CellGrid<D>>,
    /// Pairs of that grid's cells (each once, a cell with itself included)
    /// within [`CELL_PAIR_REACH`] cells, with their boxes' squared gap;
    /// made when the cell-wise test is first needed after a build.
    cell_pairs: Vec<(u32, u32, f64)>,
    /// The filter's output before it is laid end to end: one slot per
    /// candidate, kept between calls.
    kept: Vec<u32>,
    rebuilds: u64,
}

/// How many cells apart (in each axis) the cell-wise validity test looks:
/// it covers displacements up to `(REACH R - radius) / 2`, beyond which the
/// lists are rebuilt.
const CELL_PAIR_REACH: i64 = 2;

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

    /// Whether the candidates hold every pair closer than `radius_m` at
    /// `positions` (the struct's comment has the argument).
    fn valid_for(&mut self, positions: &[Vector<D>], radius_m: f64) -> bool {
        if self.reference.len() != positions.len() || self.radius_m != radius_m || self.skin == 0.0
        {
            return false;
        }
        // A hair under the skin, so rounding in `R - budget` cannot matter.
        let budget = self.skin * radius_m * (1.0 - 1e-9);
        // The classic test: two particles that each moved at most d changed
        // their distance by at most 2 d.
        let d_max = positions
            .par_iter()
            .zip(self.reference.par_iter())
            .map(|(x, r)| (x - r).norm_squared())
            .reduce(|| 0.0, f64::max)
            .sqrt();
        if 2.0 * d_max <= budget {
            return true;
        }
        let cell_m = radius_m * (1.0 + self.skin);
        let reach_m = radius_m + 2.0 * d_max;
        if reach_m >= CELL_PAIR_REACH as f64 * cell_m {
            return false;
        }
        let Some(grid) = &self.grid else {
            return false;
        };
        if self.cell_pairs.is_empty() {
            self.cell_pairs = grid.cell_pairs(CELL_PAIR_REACH);
        }
        // Per cell: centre and half-diagonal of its displacements' box.
        let spread: Vec<(Vector<D>, f64)> = (0..grid.cells.len())
            .into_par_iter()
            .map(|k| {
                let (mut lo, mut hi) = (
                    Vector::<D>::repeat(f64::INFINITY),
                    Vector::<D>::repeat(f64::NEG_INFINITY),
                );
                for &i in &grid.order[grid.cell_start[k]..grid.cell_start[k + 1]] {
                    let d = positions[i as usize] - self.reference[i as usize];
                    lo = lo.inf(&d);
                    hi = hi.sup(&d);
                }
                (0.5 * (lo + hi), 0.5 * (hi - lo).norm())
            })
            .collect();
        let reach2 = reach_m * reach_m;
        self.cell_pairs.par_iter().all(|&(a, b, gap2)| {
            let ((ua, ea), (ub, eb)) = (&spread[a as usize], &spread[b as usize]);
            gap2 > reach2 || ea + eb + (ua - ub).norm() <= budget
        })
    }

    /// All pairs closer than `radius_m`, each list in ascending index order.
    pub fn neighbours(&mut self, positions: &[Vector<D>], radius_m: f64) -> NeighbourList {
        let mut out = NeighbourList::default();
        self.neighbours_into(positions, radius_m, &mut out);
        out
    }

    /// [`VerletLists::neighbours`] into `out`, reusing its buffers and the
    /// filter's own: between rebuilds a call allocates only a few entries
    /// per block of particles and zeroes only where the lists grew. That
    /// took a 20k-particle approach to 0.95 of its wall time
    /// (docs/speed-vs-error.md, "The approach, fifth pass").
    pub fn neighbours_into(
        &mut self,
        positions: &[Vector<D>],
        radius_m: f64,
        out: &mut NeighbourList,
    ) {
        if !self.valid_for(positions, radius_m) {
            let outer = radius_m * (1.0 + self.skin);
            let grid = CellGrid::build(positions, outer);
            self.candidates = grid.neighbours(positions, outer);
            self.grid = Some(grid);
            self.cell_pairs.clear();
            self.reference = positions.to_vec();
            self.radius_m = radius_m;
            self.rebuilds += 1;
            // Room for every candidate; the filter overwrites what it keeps.
            self.kept.resize(self.candidates.pairs(), 0);
        }
        let r2 = radius_m * radius_m;
        let c = &self.candidates;
        let n = positions.len();
        out.offsets.resize(n + 1, 0);
        out.offsets[0] = 0;
        // One distance test per candidate: blocks of particles filter into
        // their own parts of `kept` (each block's candidates' span), writing
        // each list's length, in parallel.
        let mut spans = Vec::with_capacity(n.div_ceil(FILTER_BLOCK));
        let (mut kept, mut counts) = (self.kept.as_mut_slice(), &mut out.offsets[1..]);
        for b in 0..n.div_ceil(FILTER_BLOCK) {
            let range = b * FILTER_BLOCK..((b + 1) * FILTER_BLOCK).min(n);
            let span = c.offsets[range.end] - c.offsets[range.start];
            let (k, k_rest) = kept.split_at_mut(span);
            let (m, m_rest) = counts.split_at_mut(range.len());
            spans.push((range, k, m));
            (kept, counts) = (k_rest, m_rest);
        }
        let kept_lengths: Vec<usize> = spans
            .par_iter_mut()
            .map(|(range, kept, counts)| {
                let mut len = 0;
                for (i, count) in range.clone().zip(counts.iter_mut()) {
                    let before = len;
                    len = keep_within(positions, i as u32, c.of(i), r2, kept, len);
                    *count = len - before;
                }
                len
            })
            .collect();
        drop(spans);
        for i in 0..n {
            out.offsets[i + 1] += out.offsets[i];
        }
        // The blocks' kept lists end to end; `resize` zeroes only growth.
        out.indices.resize(out.offsets[n], 0);
        let mut rest = out.indices.as_mut_slice();
        let mut dests = Vec::with_capacity(kept_lengths.len());
        for (b, &len) in kept_lengths.iter().enumerate() {
            let (head, tail) = rest.split_at_mut(len);
            let from = c.offsets[b * FILTER_BLOCK];
            dests.push((head, &self.kept[from..from + len]));
            rest = tail;
        }
        dests
            .into_par_iter()
            .for_each(|(d, kept)| d.copy_from_slice(kept));
    }
}

/// Particles per parallel block of the Verlet filter.
const FILTER_BLOCK: usize = 512;

/// Candidates whose distances [`keep_within`] takes before compacting them.
const FILTER_CHUNK: usize = 64;

/// Writes the candidates `js` closer than `sqrt(r2)` to particle `i`, `i`
/// itself left out, to `out` from `len` on, and returns the new end; `out`
/// must have room for all of `js`. The grid search and the Verlet filter
/// both use it.
///
/// Written without a branch per test (a kept index advances the end, a
/// dropped one is overwritten): about half the candidates go, so a branch
/// would be mispredicted half the time. The distances go first into a
/// buffer of their own: with the test inside the compaction, each store's
/// address waits on a gathered position, and the Verlet filter ran 2.7
/// times slower (docs/speed-vs-error.md).
#[inline]
fn keep_within<const D: usize>(
    positions: &[Vector<D>],
    i: u32,
    js: &[u32],
    r2: f64,
    out: &mut [u32],
    mut len: usize,
) -> usize {
    let xi = positions[i as usize];
    let mut d2 = [0.0f64; FILTER_CHUNK];
    for js in js.chunks(FILTER_CHUNK) {
        for (d2, &j) in d2.iter_mut().zip(js) {
            *d2 = (positions[j as usize] - xi).norm_squared();
        }
        for (&d2, &j) in d2.iter().zip(js) {
            out[len] = j;
            len += usize::from(j != i && d2 < r2);
        }
    }
    len
}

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

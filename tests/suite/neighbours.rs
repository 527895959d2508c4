//! The cell grid against brute force, and bounded memory when the extent
//! grows a thousandfold.

use nalgebra::SVector;
use shatter::neighbour::{CellGrid, brute_force_neighbours};

/// Deterministic pseudo-random numbers in [0, 1) (SplitMix64).
fn uniform(seed: &mut u64) -> f64 {
    *seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *seed;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

fn check<const D: usize>(pos: &[SVector<f64, D>], h: f64) {
    let grid = CellGrid::build(pos, h);
    let nl = grid.neighbours(pos, h);
    let brute = brute_force_neighbours(pos, h);
    assert_eq!(nl.len(), pos.len());
    for i in 0..pos.len() {
        let mut got = nl.of(i).to_vec();
        got.sort_unstable();
        assert_eq!(got, brute[i], "particle {i}");
    }
}

#[test]
fn matches_brute_force_in_1d_2d_3d() {
    let mut seed = 7;
    let p1: Vec<SVector<f64, 1>> = (0..800)
        .map(|_| SVector::from([uniform(&mut seed) * 10.0 - 5.0]))
        .collect();
    check(&p1, 0.05);
    let p2: Vec<SVector<f64, 2>> = (0..1500)
        .map(|_| SVector::from([uniform(&mut seed) * 3.0 - 1.5, uniform(&mut seed) * 3.0]))
        .collect();
    check(&p2, 0.1);
    let p3: Vec<SVector<f64, 3>> = (0..2000)
        .map(|_| {
            SVector::from([
                uniform(&mut seed),
                uniform(&mut seed) * 2.0,
                -uniform(&mut seed),
            ])
        })
        .collect();
    check(&p3, 0.12);
}

#[test]
fn lattice_points_on_cell_boundaries() {
    // Points exactly on cell faces and pairs exactly h apart (excluded: r < h).
    let h = 0.5;
    let pos: Vec<SVector<f64, 3>> = (0..6)
        .flat_map(|i| {
            (0..6).flat_map(move |j| {
                (0..6).map(move |k| {
                    SVector::from([i as f64 * 0.25, j as f64 * 0.25, k as f64 * 0.25 - 1.0])
                })
            })
        })
        .collect();
    check(&pos, h);
}

#[test]
fn memory_stays_bounded_when_bodies_fly_apart() {
    // Two clumps whose separation grows from 10 h to 10^4 h: the grid stores
    // occupied cells only, so its size does not depend on the extent.
    let h = 1.0;
    let mut seed = 3;
    let clump: Vec<SVector<f64, 3>> = (0..1000)
        .map(|_| {
            SVector::from([
                uniform(&mut seed) * 5.0,
                uniform(&mut seed) * 5.0,
                uniform(&mut seed) * 5.0,
            ])
        })
        .collect();
    let mut cells = Vec::new();
    for sep in [10.0, 1e4] {
        let mut pos = clump.clone();
        pos.extend(
            clump
                .iter()
                .map(|x| x + SVector::from([sep, sep * 0.5, -sep])),
        );
        let grid = CellGrid::build(&pos, h);
        assert!(grid.occupied_cells() <= pos.len());
        cells.push(grid.occupied_cells());
        check(&pos, h);
    }
    assert_eq!(
        cells[0], cells[1],
        "occupied cells must not grow with the extent"
    );
}

/// The lists are exactly the brute-force ones, in ascending index order.
fn assert_exact(
    nl: &shatter::neighbour::NeighbourList,
    pos: &[SVector<f64, 3>],
    h: f64,
    step: usize,
) {
    let brute = brute_force_neighbours(pos, h);
    for i in 0..pos.len() {
        assert_eq!(nl.of(i), brute[i].as_slice(), "step {step}, particle {i}");
    }
}

/// Verlet lists are the exact fixed-radius lists, in ascending index order,
/// whether or not the candidates were rebuilt since the last call; moving
/// particles by less than half the skin reuses the candidates. The lists
/// are written into one reused `NeighbourList`, as a simulation does, while
/// they grow and shrink.
#[test]
fn verlet_lists_stay_exact_while_particles_move() {
    use shatter::neighbour::VerletLists;
    let mut seed = 11;
    let h = 0.1;
    let mut pos: Vec<SVector<f64, 3>> = (0..1500)
        .map(|_| SVector::from([uniform(&mut seed), uniform(&mut seed), uniform(&mut seed)]))
        .collect();
    let vel: Vec<SVector<f64, 3>> = (0..pos.len())
        .map(|_| {
            SVector::from([uniform(&mut seed), uniform(&mut seed), uniform(&mut seed)])
                - SVector::from([0.5; 3])
        })
        .collect();
    let mut verlet = VerletLists::<3>::new(0.2);
    let mut fresh = VerletLists::<3>::new(0.0);
    let mut nl = shatter::neighbour::NeighbourList::default();
    let mut sizes = Vec::new();
    for step in 0..30 {
        verlet.neighbours_into(&pos, h, &mut nl);
        sizes.push(nl.pairs());
        assert_exact(&nl, &pos, h, step);
        assert_eq!(fresh.neighbours(&pos, h).indices, nl.indices, "step {step}");
        // Up to 0.0025 per step: half the skin (0.01) after 4 steps.
        for (x, v) in pos.iter_mut().zip(&vel) {
            *x += v * 0.005;
        }
    }
    assert!(
        verlet.rebuilds() > 3 && verlet.rebuilds() < 15,
        "{} rebuilds in 30 calls",
        verlet.rebuilds()
    );
    assert_eq!(fresh.rebuilds(), 30);
    // The reused list both grew and shrank between calls.
    assert!(
        sizes.windows(2).any(|w| w[1] > w[0]) && sizes.windows(2).any(|w| w[1] < w[0]),
        "{sizes:?}"
    );
}

/// A blob of `n` random particles in a cube of edge `edge` at `centre`.
fn blob(seed: &mut u64, n: usize, centre: [f64; 3], edge: f64) -> Vec<SVector<f64, 3>> {
    (0..n)
        .map(|_| {
            SVector::from([
                centre[0] + edge * (uniform(seed) - 0.5),
                centre[1] + edge * (uniform(seed) - 0.5),
                centre[2] + edge * (uniform(seed) - 0.5),
            ])
        })
        .collect()
}

/// Bodies that move whole keep their candidate lists: a blob translated by
/// 30 times the half skin is rebuilt a handful of times, where bounding
/// the displacement itself would rebuild at least 30 times.
#[test]
fn verlet_lists_survive_bulk_motion() {
    use shatter::neighbour::VerletLists;
    let mut seed = 5;
    let h = 0.1;
    let mut pos = blob(&mut seed, 1200, [0.0; 3], 0.6);
    let jitter: Vec<SVector<f64, 3>> = (0..pos.len())
        .map(|_| SVector::from([uniform(&mut seed), uniform(&mut seed), uniform(&mut seed)]) * 2e-5)
        .collect();
    let mut verlet = VerletLists::<3>::new(0.2);
    for step in 0..60 {
        let nl = verlet.neighbours(&pos, h);
        assert_exact(&nl, &pos, h, step);
        // 0.005 per step: half the skin (0.01) every 2 steps.
        for (x, j) in pos.iter_mut().zip(&jitter) {
            *x += SVector::from([0.005, 0.0, 0.0]) + j;
        }
    }
    eprintln!(
        "blob moving whole: {} rebuilds in 60 steps",
        verlet.rebuilds()
    );
    assert!(
        verlet.rebuilds() <= 6,
        "{} rebuilds for a blob moving whole",
        verlet.rebuilds()
    );
}

/// Two blobs flying into each other: the lists stay exact (against brute
/// force at every step) through the approach, where each blob keeps its
/// lists, and the interpenetration, where the cell-wise bound fails.
#[test]
fn verlet_lists_stay_exact_when_bodies_collide() {
    use shatter::neighbour::VerletLists;
    let mut seed = 9;
    let h = 0.1;
    let mut pos = blob(&mut seed, 700, [0.0; 3], 0.5);
    pos.extend(blob(&mut seed, 700, [1.1, 0.05, 0.0], 0.5));
    let vel: Vec<SVector<f64, 3>> = (0..pos.len())
        .map(|i| {
            let bulk = if i < 700 { 0.004 } else { -0.004 };
            SVector::from([bulk, 0.0, 0.0])
                + (SVector::from([uniform(&mut seed), uniform(&mut seed), uniform(&mut seed)])
                    - SVector::from([0.5; 3]))
                    * 4e-4
        })
        .collect();
    let mut verlet = VerletLists::<3>::new(0.2);
    for step in 0..100 {
        let nl = verlet.neighbours(&pos, h);
        assert_exact(&nl, &pos, h, step);
        for (x, v) in pos.iter_mut().zip(&vel) {
            *x += v;
        }
    }
    // Bounding the displacement alone: a rebuild at least every 2.5 steps.
    eprintln!(
        "colliding blobs: {} rebuilds in 100 steps",
        verlet.rebuilds()
    );
    assert!(
        verlet.rebuilds() < 40,
        "{} rebuilds in 100 steps",
        verlet.rebuilds()
    );
}

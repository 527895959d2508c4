//! Fragments by friends-of-friends (Maindl et al. 2015, Sect. 3: the
//! smoothing length as linking length), in `O(N log N)`: the neighbour lists
//! already hold every pair closer than `h`, so a union-find over them gives
//! the groups. Fragment IDs are deterministic: by mass, largest first, ties by
//! the smallest particle id.

use crate::math::{Vector, deterministic_sum};
use crate::neighbour::NeighbourList;
use crate::particles::{Fields, Particles};
use serde::Serialize;

/// Union-find with path halving; the root is always the smaller index, so
/// the result does not depend on the order of the unions.
struct Groups {
    parent: Vec<u32>,
}

impl Groups {
    fn new(n: usize) -> Self {
        Self {
            parent: (0..n as u32).collect(),
        }
    }
    fn find(&mut self, mut i: u32) -> u32 {
        while self.parent[i as usize] != i {
            let p = self.parent[i as usize];
            self.parent[i as usize] = self.parent[p as usize];
            i = p;
        }
        i
    }
    fn union(&mut self, a: u32, b: u32) {
        let (ra, rb) = (self.find(a), self.find(b));
        if ra != rb {
            let (lo, hi) = if ra < rb { (ra, rb) } else { (rb, ra) };
            self.parent[hi as usize] = lo;
        }
    }
}

/// One fragment.
#[derive(Clone, Debug, Serialize)]
pub struct Fragment {
    pub id: usize,
    pub particles: usize,
    pub mass_kg: f64,
    /// Mass per material index.
    pub material_mass_kg: Vec<f64>,
    /// Mass per (body of origin, material index): `[body][material]`.
    pub body_material_mass_kg: Vec<Vec<f64>>,
    pub center_m: [f64; 3],
    pub velocity_mps: [f64; 3],
    /// Spin angular momentum about the centre of mass [kg m^2/s].
    pub spin_kgm2ps: [f64; 3],
}

/// Fragment index of every particle and the fragments, largest first.
pub fn find_fragments<const D: usize, F: Fields>(
    s: &Particles<D, F>,
    nl: &NeighbourList,
    n_materials: usize,
    n_bodies: usize,
) -> (Vec<u32>, Vec<Fragment>) {
    let n = s.len();
    let mut g = Groups::new(n);
    for i in 0..n {
        for &j in nl.of(i) {
            if (j as usize) > i {
                g.union(i as u32, j);
            }
        }
    }
    group(s, &mut g, n_materials, n_bodies)
}

/// The same by testing all pairs against `linking_m`: the reference.
pub fn brute_force_fragments<const D: usize, F: Fields>(
    s: &Particles<D, F>,
    linking_m: f64,
    n_materials: usize,
    n_bodies: usize,
) -> (Vec<u32>, Vec<Fragment>) {
    let n = s.len();
    let mut g = Groups::new(n);
    for i in 0..n {
        for j in i + 1..n {
            if (s.pos[i] - s.pos[j]).norm() < linking_m {
                g.union(i as u32, j as u32);
            }
        }
    }
    group(s, &mut g, n_materials, n_bodies)
}

fn to3<const D: usize>(v: &Vector<D>) -> [f64; 3] {
    let mut o = [0.0; 3];
    for d in 0..D.min(3) {
        o[d] = v[d];
    }
    o
}

fn group<const D: usize, F: Fields>(
    s: &Particles<D, F>,
    g: &mut Groups,
    n_materials: usize,
    n_bodies: usize,
) -> (Vec<u32>, Vec<Fragment>) {
    let n = s.len();
    // Members of each root, in particle order.
    let mut members: std::collections::BTreeMap<u32, Vec<usize>> = Default::default();
    for i in 0..n {
        members.entry(g.find(i as u32)).or_default().push(i);
    }
    let mut frags: Vec<(f64, u32, Vec<usize>)> = members
        .into_values()
        .map(|m| {
            (
                deterministic_sum(m.iter().map(|&i| s.mass[i])),
                m.iter().map(|&i| s.id[i]).min().unwrap_or(0),
                m,
            )
        })
        .collect();
    frags.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let mut index = vec![0u32; n];
    let mut out = Vec::with_capacity(frags.len());
    for (k, (mass, _, m)) in frags.into_iter().enumerate() {
        let mut material_mass_kg = vec![0.0; n_materials];
        let mut body_material_mass_kg = vec![vec![0.0; n_materials]; n_bodies.max(1)];
        let (mut com, mut vel) = ([0.0; 3], [0.0; 3]);
        for &i in &m {
            index[i] = k as u32;
            let mat = s.material[i] as usize;
            material_mass_kg[mat] += s.mass[i];
            body_material_mass_kg[(s.body[i] as usize).min(n_bodies.max(1) - 1)][mat] += s.mass[i];
            let (x, v) = (to3(&s.pos[i]), to3(&s.vel[i]));
            for a in 0..3 {
                com[a] += s.mass[i] * x[a] / mass;
                vel[a] += s.mass[i] * v[a] / mass;
            }
        }
        let mut spin = [0.0; 3];
        for &i in &m {
            let (x, v) = (to3(&s.pos[i]), to3(&s.vel[i]));
            let r = [x[0] - com[0], x[1] - com[1], x[2] - com[2]];
            let u = [v[0] - vel[0], v[1] - vel[1], v[2] - vel[2]];
            spin[0] += s.mass[i] * (r[1] * u[2] - r[2] * u[1]);
            spin[1] += s.mass[i] * (r[2] * u[0] - r[0] * u[2]);
            spin[2] += s.mass[i] * (r[0] * u[1] - r[1] * u[0]);
        }
        out.push(Fragment {
            id: k,
            particles: m.len(),
            mass_kg: mass,
            material_mass_kg,
            body_material_mass_kg,
            center_m: com,
            velocity_mps: vel,
            spin_kgm2ps: spin,
        });
    }
    (index, out)
}

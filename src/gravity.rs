//! Self-gravity by a Barnes & Hut (1986) octree with monopole and quadrupole
//! moments, softened consistently with the SPH kernel.
//!
//! - **Tree.** Particles are sorted by a 63-bit Morton key of their position
//!   in the bounding cube, so every octree node is a contiguous range of the
//!   sorted order; the tree is built top-down by splitting ranges on the next
//!   three key bits (in parallel near the root). Leaves hold at most
//!   [`LEAF_SIZE`] particles. Rebuilt every evaluation.
//! - **Moments.** Mass, centre of mass and the traceless quadrupole
//!   `Q_ab = sum m (3 d_a d_b - d^2 delta_ab)` about the centre of mass,
//!   combined upwards by the parallel-axis theorem.
//! - **Opening.** A node of edge `s` is used whole when the particle is farther
//!   from its centre of mass than `s / theta + delta`, `delta` the offset of
//!   the centre of mass from the node centre (this guards the classic failure
//!   of `s / r < theta` when the mass sits at one corner). Default
//!   `theta = 0.5`; `tests/suite/gravity.rs` tabulates the force error from 0.3 to 1.0.
//! - **Softening.** Each particle is a mass distributed like the SPH kernel
//!   of support `eps` (the smoothing length by default): the pair force is
//!   `G m M(r/eps) / r^2` with `M(q)` the kernel's mass fraction inside `q`,
//!   Newtonian beyond `eps`. `M` and the matching potential are tabulated once
//!   from the kernel itself, so the softening follows whichever kernel the
//!   scene uses. Nodes are only accepted beyond `s / theta >= eps` or not at
//!   all, so multipoles never need softening.
//!
//! Walks are shared by groups of nearby particles and gather (no atomics):
//! the result is independent of the thread count. Tree forces are not pairwise antisymmetric, so momentum is
//! conserved to the tree's accuracy, not to round-off (`docs/validation.md`).

use crate::kernel::Kernel;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Most particles in a leaf.
pub const LEAF_SIZE: usize = 8;

/// The largest opening angle a scene's `gravity.theta` and `shatter bench
/// tree --thetas` accept; the error tables stop at 1.0.
pub const MAX_THETA: f64 = 1.5;

/// Most particles in a group that shares one tree walk.
pub const GROUP_SIZE: usize = 32;

/// Gravity settings of a scene (`[gravity]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GravityParams {
    /// Opening angle.
    #[serde(default = "default_theta")]
    pub theta: f64,
    /// Softening length \[m\]: the kernel support of a particle's mass. Default:
    /// the smoothing length `h`.
    #[serde(default)]
    pub softening_length_m: Option<f64>,
    /// The gravitational constant [m^3 kg^-1 s^-2].
    #[serde(default = "default_g")]
    pub constant_si: f64,
    /// Most SPH steps per gravity evaluation (leapfrog only). 1 evaluates
    /// the tree at every step; `n > 1` evaluates it once per interval of at
    /// most `n` SPH steps (and never across an output time), inside which
    /// each step takes the field extrapolated from the last two evaluations
    /// and the interval's end a third-order correction
    /// ([`crate::integrate::GravityHistory`]). Its cost and error against `n`
    /// are in docs/speed-vs-error.md.
    #[serde(default = "default_substeps")]
    pub substeps: u32,
}

fn default_substeps() -> u32 {
    1
}

fn default_theta() -> f64 {
    0.5
}
fn default_g() -> f64 {
    crate::math::G_SI
}

type V3 = [f64; 3];

#[inline]
fn sub(a: &V3, b: &V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline]
fn dot(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Kernel-softened pair interaction, tabulated in `q = r / eps`.
#[derive(Clone, Debug)]
pub struct Softening {
    eps: f64,
    /// `M(q)` at `q = k / (TABLE - 1)`.
    mass: Vec<f64>,
    /// `-phi(q) eps / (G m)`: dimensionless potential depth.
    pot: Vec<f64>,
}

const TABLE: usize = 4097;

impl Softening {
    pub fn new(kernel: Kernel, eps: f64) -> Self {
        let dq = 1.0 / (TABLE - 1) as f64;
        let density = |q: f64| kernel.w(q, 1.0, 3) * 4.0 * std::f64::consts::PI * q * q;
        // M(q) by Simpson's rule on each table interval (midpoint included).
        let mut mass = vec![0.0; TABLE];
        for k in 1..TABLE {
            let (a, b) = ((k - 1) as f64 * dq, k as f64 * dq);
            mass[k] =
                mass[k - 1] + dq / 6.0 * (density(a) + 4.0 * density(0.5 * (a + b)) + density(b));
        }
        // Normalise away the quadrature's tiny error so M(1) = 1 exactly.
        let total = mass[TABLE - 1];
        for m in &mut mass {
            *m /= total;
        }
        // phi(q) = -(1 + int_q^1 M(s)/s^2 ds) in units of G m / eps.
        let mut pot = vec![1.0; TABLE];
        let f = |k: usize| {
            if k == 0 {
                0.0
            } else {
                mass[k] / (k as f64 * dq).powi(2)
            }
        };
        for k in (0..TABLE - 1).rev() {
            pot[k] = pot[k + 1] + 0.5 * dq * (f(k) + f(k + 1));
        }
        Self { eps, mass, pot }
    }

    pub fn length_m(&self) -> f64 {
        self.eps
    }

    #[inline]
    fn lookup(table: &[f64], q: f64) -> f64 {
        let x = q * (TABLE - 1) as f64;
        let k = (x as usize).min(TABLE - 2);
        let f = x - k as f64;
        table[k] + f * (table[k + 1] - table[k])
    }

    /// `(M(r/eps) / r^3, potential per unit G m)` at separation `r`.
    #[inline]
    pub fn pair(&self, r: f64) -> (f64, f64) {
        if r >= self.eps {
            let inv = 1.0 / r;
            (inv * inv * inv, -inv)
        } else if r > 0.0 {
            let q = r / self.eps;
            (
                Self::lookup(&self.mass, q) / (r * r * r),
                -Self::lookup(&self.pot, q) / self.eps,
            )
        } else {
            (0.0, -self.pot[0] / self.eps)
        }
    }
}

#[derive(Clone, Debug)]
struct Node {
    /// Centre of mass.
    com: V3,
    mass: f64,
    /// Traceless quadrupole about the centre of mass: xx, yy, zz, xy, xz, yz.
    quad: [f64; 6],
    /// Edge length and geometric centre.
    size: f64,
    centre: V3,
    /// Range of the Morton order.
    start: u32,
    end: u32,
    /// Children (indices into `nodes`), empty for a leaf.
    children: Vec<u32>,
}

/// The work of one tree walk ([`Tree::walk_stats`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WalkStats {
    /// Groups that share one walk each.
    pub groups: usize,
    pub members_per_group: f64,
    /// Nodes used whole (monopole + quadrupole), per particle.
    pub multipole_terms_per_particle: f64,
    /// Particles summed directly (the self-pair included), per particle.
    pub pair_terms_per_particle: f64,
}

/// An octree over a set of particles.
pub struct Tree {
    nodes: Vec<Node>,
    order: Vec<u32>,
}

/// Spreads the low 21 bits of `x` to every third bit.
fn spread(mut x: u64) -> u64 {
    x &= 0x1f_ffff;
    x = (x | x << 32) & 0x1f00000000ffff;
    x = (x | x << 16) & 0x1f0000ff0000ff;
    x = (x | x << 8) & 0x100f00f00f00f00f;
    x = (x | x << 4) & 0x10c30c30c30c30c3;
    x = (x | x << 2) & 0x1249249249249249;
    x
}

const LEVELS: u32 = 21;

impl Tree {
    /// Builds the tree over `pos` (3-vectors) with masses `mass`.
    pub fn build(pos: &[V3], mass: &[f64]) -> Self {
        let n = pos.len();
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for x in pos {
            for d in 0..3 {
                lo[d] = lo[d].min(x[d]);
                hi[d] = hi[d].max(x[d]);
            }
        }
        let size = (0..3)
            .map(|d| hi[d] - lo[d])
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE)
            * (1.0 + 1e-12);
        let scale = (1u64 << LEVELS) as f64 / size;
        let mut keyed: Vec<(u64, u32)> = pos
            .par_iter()
            .enumerate()
            .map(|(i, x)| {
                let c = |d: usize| (((x[d] - lo[d]) * scale) as u64).min((1 << LEVELS) - 1);
                (
                    spread(c(0)) | spread(c(1)) << 1 | spread(c(2)) << 2,
                    i as u32,
                )
            })
            .collect();
        keyed.par_sort_unstable();
        let keys: Vec<u64> = keyed.iter().map(|k| k.0).collect();
        let order: Vec<u32> = keyed.iter().map(|k| k.1).collect();
        let centre = [lo[0] + 0.5 * size, lo[1] + 0.5 * size, lo[2] + 0.5 * size];
        let mut nodes = Vec::with_capacity(2 * n / LEAF_SIZE + 8);
        let root = build_node(&keys, &order, pos, mass, 0, n, 0, centre, size);
        flatten(root, &mut nodes);
        Self { nodes, order }
    }

    /// Gravitational acceleration and potential at each particle, leaving
    /// out its self-interaction.
    ///
    /// The tree is walked once per *group* (a node of at most
    /// [`GROUP_SIZE`] particles) rather than once per particle: a node is
    /// used whole when the opening criterion holds at the point of the
    /// group's bounding box nearest to it, hence for every member, so each
    /// member's force is at least as accurate as with its own walk; the
    /// interaction list is then applied to every member. The walk's cost is
    /// shared by the group (`docs/speed-vs-error.md`).
    pub fn accelerations(
        &self,
        pos: &[V3],
        mass: &[f64],
        soft: &Softening,
        theta: f64,
        g: f64,
    ) -> Vec<(V3, f64)> {
        self.field::<true>(pos, mass, soft, theta, g)
    }

    /// The accelerations of [`Self::accelerations`], bit for bit, without the
    /// potential (0 in its place): what a step needs, the potential being
    /// only for the energy budget.
    pub fn accelerations_only(
        &self,
        pos: &[V3],
        mass: &[f64],
        soft: &Softening,
        theta: f64,
        g: f64,
    ) -> Vec<(V3, f64)> {
        self.field::<false>(pos, mass, soft, theta, g)
    }

    fn field<const POTENTIAL: bool>(
        &self,
        pos: &[V3],
        mass: &[f64],
        soft: &Softening,
        theta: f64,
        g: f64,
    ) -> Vec<(V3, f64)> {
        let mut groups = Vec::new();
        self.collect_groups(0, &mut groups);
        let per_group: Vec<Vec<(V3, f64)>> = groups
            .par_iter()
            .map(|&k| self.walk_group::<POTENTIAL>(k, pos, mass, soft, theta, g))
            .collect();
        let mut out = vec![([0.0; 3], 0.0); pos.len()];
        for (&k, res) in groups.iter().zip(per_group) {
            let node = &self.nodes[k as usize];
            for (&i, r) in self.order[node.start as usize..node.end as usize]
                .iter()
                .zip(res)
            {
                out[i as usize] = r;
            }
        }
        out
    }

    /// The groups under node `k`, in Morton order.
    fn collect_groups(&self, k: u32, out: &mut Vec<u32>) {
        let node = &self.nodes[k as usize];
        if node.children.is_empty() || (node.end - node.start) as usize <= GROUP_SIZE {
            out.push(k);
        } else {
            for &c in &node.children {
                self.collect_groups(c, out);
            }
        }
    }

    /// The particles of node `k`, in the tree's order.
    fn members(&self, k: u32) -> &[u32] {
        let node = &self.nodes[k as usize];
        &self.order[node.start as usize..node.end as usize]
    }

    /// The interaction lists of a group: the nodes used whole (far) and
    /// the particles summed directly (near), each in Morton order.
    fn interaction_lists(
        &self,
        members: &[u32],
        pos: &[V3],
        soft: &Softening,
        theta: f64,
    ) -> (Vec<u32>, Vec<u32>) {
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for &i in members {
            for a in 0..3 {
                lo[a] = lo[a].min(pos[i as usize][a]);
                hi[a] = hi[a].max(pos[i as usize][a]);
            }
        }
        let (mut far, mut near) = (Vec::new(), Vec::new());
        let mut stack = vec![0u32];
        while let Some(n) = stack.pop() {
            let node = &self.nodes[n as usize];
            let mut d2 = 0.0;
            for a in 0..3 {
                let gap = (lo[a] - node.com[a]).max(node.com[a] - hi[a]).max(0.0);
                d2 += gap * gap;
            }
            let delta = sub(&node.com, &node.centre);
            let open_r = node.size / theta + dot(&delta, &delta).sqrt();
            if d2 > open_r * open_r && open_r >= soft.length_m() {
                far.push(n);
            } else if node.children.is_empty() {
                near.extend_from_slice(&self.order[node.start as usize..node.end as usize]);
            } else {
                // Children in reverse so they are visited in Morton order.
                stack.extend(node.children.iter().rev());
            }
        }
        (far, near)
    }

    /// What a walk at `theta` does, without the arithmetic: the work that
    /// sets the tree's cost (`shatter bench tree`).
    pub fn walk_stats(&self, pos: &[V3], soft: &Softening, theta: f64) -> WalkStats {
        let mut groups = Vec::new();
        self.collect_groups(0, &mut groups);
        let counts: Vec<(usize, usize, usize)> = groups
            .par_iter()
            .map(|&k| {
                let members = self.members(k);
                let (far, near) = self.interaction_lists(members, pos, soft, theta);
                (members.len(), far.len(), near.len())
            })
            .collect();
        let particles: usize = counts.iter().map(|c| c.0).sum();
        let per_particle = |f: fn(&(usize, usize, usize)) -> usize| {
            counts.iter().map(|c| c.0 * f(c)).sum::<usize>() as f64 / particles.max(1) as f64
        };
        WalkStats {
            groups: groups.len(),
            members_per_group: particles as f64 / groups.len().max(1) as f64,
            multipole_terms_per_particle: per_particle(|c| c.1),
            pair_terms_per_particle: per_particle(|c| c.2),
        }
    }

    /// Forces on the members of group node `k`, in the tree's order (with
    /// the potential when `POTENTIAL`).
    fn walk_group<const POTENTIAL: bool>(
        &self,
        k: u32,
        pos: &[V3],
        mass: &[f64],
        soft: &Softening,
        theta: f64,
        g: f64,
    ) -> Vec<(V3, f64)> {
        let members = self.members(k);
        let (far, near) = self.interaction_lists(members, pos, soft, theta);
        // Gather the lists into contiguous arrays once per group, so the
        // loops over them stream through memory.
        let far: Vec<(V3, f64, [f64; 6])> = far
            .iter()
            .map(|&n| {
                let node = &self.nodes[n as usize];
                (node.com, node.mass, node.quad)
            })
            .collect();
        let near: Vec<(V3, f64, u32)> = near
            .iter()
            .map(|&j| (pos[j as usize], mass[j as usize], j))
            .collect();
        let mut sums = GroupSums::new(members, pos);
        sums.add_far::<POTENTIAL>(&far, g);
        sums.add_near::<POTENTIAL>(&near, members, soft, g);
        sums.field()
    }
}

/// A group's member coordinates and their sums, as arrays by component, so
/// that the loops over an interaction list run member-inner and vectorise.
/// Every member still takes its terms in the list's order, so the bits are
/// those of a member-outer loop.
struct GroupSums {
    x: [Vec<f64>; 3],
    acc: [Vec<f64>; 3],
    phi: Vec<f64>,
}

impl GroupSums {
    fn new(members: &[u32], pos: &[V3]) -> Self {
        let nm = members.len();
        let mut x = [vec![0.0; nm], vec![0.0; nm], vec![0.0; nm]];
        for (k, &i) in members.iter().enumerate() {
            for a in 0..3 {
                x[a][k] = pos[i as usize][a];
            }
        }
        Self {
            x,
            acc: [vec![0.0; nm], vec![0.0; nm], vec![0.0; nm]],
            phi: vec![0.0; nm],
        }
    }

    /// Coordinates, accelerations and potentials as slices of one length,
    /// so the member loops over them have no bounds checks.
    #[inline(always)]
    fn lanes(&mut self) -> ([&[f64]; 3], [&mut [f64]; 3], &mut [f64]) {
        let nm = self.phi.len();
        let [x0, x1, x2] = &self.x;
        let [a0, a1, a2] = &mut self.acc;
        (
            [&x0[..nm], &x1[..nm], &x2[..nm]],
            [&mut a0[..nm], &mut a1[..nm], &mut a2[..nm]],
            &mut self.phi[..nm],
        )
    }

    /// The far field: each node's monopole and quadrupole (centre of mass,
    /// mass, traceless quadrupole tensor), node-outer.
    fn add_far<const POTENTIAL: bool>(&mut self, far: &[(V3, f64, [f64; 6])], g: f64) {
        let ([x0, x1, x2], [a0, a1, a2], phi) = self.lanes();
        let nm = phi.len();
        for (com, m, q) in far {
            for k in 0..nm {
                let d = [x0[k] - com[0], x1[k] - com[1], x2[k] - com[2]];
                let r2 = dot(&d, &d);
                let inv_r2 = 1.0 / r2;
                let inv_r = inv_r2.sqrt();
                let inv_r3 = inv_r * inv_r2;
                let inv_r5 = inv_r3 * inv_r2;
                let qd = [
                    q[0] * d[0] + q[3] * d[1] + q[4] * d[2],
                    q[3] * d[0] + q[1] * d[1] + q[5] * d[2],
                    q[4] * d[0] + q[5] * d[1] + q[2] * d[2],
                ];
                let dqd = dot(&d, &qd);
                let radial = -m * inv_r3 - 2.5 * dqd * inv_r5 * inv_r2;
                a0[k] += g * (d[0] * radial + qd[0] * inv_r5);
                a1[k] += g * (d[1] * radial + qd[1] * inv_r5);
                a2[k] += g * (d[2] * radial + qd[2] * inv_r5);
                if POTENTIAL {
                    phi[k] += -g * (m * inv_r + 0.5 * dqd * inv_r5);
                }
            }
        }
    }

    /// The near field: particle pairs, particle-outer. The unsoftened
    /// pairs (the most) in a branch-free loop, then the few inside the
    /// softening length, and the self-pair skipped, one by one.
    fn add_near<const POTENTIAL: bool>(
        &mut self,
        near: &[(V3, f64, u32)],
        members: &[u32],
        soft: &Softening,
        g: f64,
    ) {
        let eps = soft.length_m();
        let ([x0, x1, x2], [a0, a1, a2], phi) = self.lanes();
        let nm = phi.len();
        let mut inside = vec![false; nm];
        for (xj, mj, j) in near {
            let gm = g * mj;
            for k in 0..nm {
                let d = [x0[k] - xj[0], x1[k] - xj[1], x2[k] - xj[2]];
                let r = dot(&d, &d).sqrt();
                let inv = 1.0 / r;
                let outside = r >= eps;
                inside[k] = !outside;
                let f = if outside { inv * inv * inv } else { 0.0 };
                a0[k] -= gm * f * d[0];
                a1[k] -= gm * f * d[1];
                a2[k] -= gm * f * d[2];
                if POTENTIAL {
                    phi[k] += gm * if outside { -inv } else { 0.0 };
                }
            }
            for k in 0..nm {
                if !inside[k] || members[k] == *j {
                    continue;
                }
                let d = [x0[k] - xj[0], x1[k] - xj[1], x2[k] - xj[2]];
                let r = dot(&d, &d).sqrt();
                let (f, pj) = soft.pair(r);
                a0[k] -= gm * f * d[0];
                a1[k] -= gm * f * d[1];
                a2[k] -= gm * f * d[2];
                if POTENTIAL {
                    phi[k] += gm * pj;
                }
            }
        }
    }

    /// Acceleration and potential of each member, in the group's order.
    fn field(self) -> Vec<(V3, f64)> {
        let [a0, a1, a2] = self.acc;
        (0..self.phi.len())
            .map(|k| ([a0[k], a1[k], a2[k]], self.phi[k]))
            .collect()
    }
}

/// A node under construction (children owned, flattened afterwards).
struct Built {
    node: Node,
    children: Vec<Built>,
}

#[allow(clippy::too_many_arguments)]
fn build_node(
    keys: &[u64],
    order: &[u32],
    pos: &[V3],
    mass: &[f64],
    start: usize,
    end: usize,
    level: u32,
    centre: V3,
    size: f64,
) -> Built {
    let leaf = end - start <= LEAF_SIZE || level == LEVELS;
    let mut children = Vec::new();
    if !leaf {
        let shift = 3 * (LEVELS - level - 1);
        let mut ranges = Vec::with_capacity(8);
        let mut s = start;
        for oct in 0..8u64 {
            let e = s + keys[s..end].partition_point(|k| (k >> shift) & 7 <= oct);
            if e > s {
                ranges.push((oct, s, e));
            }
            s = e;
        }
        let make = |&(oct, s, e): &(u64, usize, usize)| {
            let half = 0.5 * size;
            let c = [
                centre[0] + if oct & 1 != 0 { 0.25 } else { -0.25 } * size,
                centre[1] + if oct & 2 != 0 { 0.25 } else { -0.25 } * size,
                centre[2] + if oct & 4 != 0 { 0.25 } else { -0.25 } * size,
            ];
            build_node(keys, order, pos, mass, s, e, level + 1, c, half)
        };
        children = if end - start > 4096 {
            ranges.par_iter().map(make).collect()
        } else {
            ranges.iter().map(make).collect()
        };
    }
    // Moments.
    let (mut m, mut com) = (0.0, [0.0; 3]);
    let mut quad = [0.0; 6];
    if children.is_empty() {
        for &j in &order[start..end] {
            let j = j as usize;
            m += mass[j];
            for a in 0..3 {
                com[a] += mass[j] * pos[j][a];
            }
        }
        for a in 0..3 {
            com[a] /= m;
        }
        for &j in &order[start..end] {
            let j = j as usize;
            add_quad(&mut quad, mass[j], &sub(&pos[j], &com));
        }
    } else {
        for c in &children {
            m += c.node.mass;
            for a in 0..3 {
                com[a] += c.node.mass * c.node.com[a];
            }
        }
        for a in 0..3 {
            com[a] /= m;
        }
        for c in &children {
            for k in 0..6 {
                quad[k] += c.node.quad[k];
            }
            add_quad(&mut quad, c.node.mass, &sub(&c.node.com, &com));
        }
    }
    Built {
        node: Node {
            com,
            mass: m,
            quad,
            size,
            centre,
            start: start as u32,
            end: end as u32,
            children: Vec::new(),
        },
        children,
    }
}

/// Adds `m (3 d d^T - d^2 I)` to a packed quadrupole.
fn add_quad(q: &mut [f64; 6], m: f64, d: &V3) {
    let d2 = dot(d, d);
    q[0] += m * (3.0 * d[0] * d[0] - d2);
    q[1] += m * (3.0 * d[1] * d[1] - d2);
    q[2] += m * (3.0 * d[2] * d[2] - d2);
    q[3] += m * 3.0 * d[0] * d[1];
    q[4] += m * 3.0 * d[0] * d[2];
    q[5] += m * 3.0 * d[1] * d[2];
}

/// Flattens the owned tree into `nodes` (root first, depth first).
fn flatten(b: Built, nodes: &mut Vec<Node>) -> u32 {
    let k = nodes.len() as u32;
    nodes.push(b.node);
    let kids: Vec<u32> = b.children.into_iter().map(|c| flatten(c, nodes)).collect();
    nodes[k as usize].children = kids;
    k
}

/// Direct summation with the same softening: the reference for the tree.
pub fn direct_accelerations(pos: &[V3], mass: &[f64], soft: &Softening, g: f64) -> Vec<(V3, f64)> {
    (0..pos.len())
        .into_par_iter()
        .map(|i| {
            let mut acc = [0.0; 3];
            let mut phi = 0.0;
            for j in 0..pos.len() {
                if j == i {
                    continue;
                }
                let d = sub(&pos[i], &pos[j]);
                let (f, p) = soft.pair(dot(&d, &d).sqrt());
                for a in 0..3 {
                    acc[a] -= g * mass[j] * f * d[a];
                }
                phi += g * mass[j] * p;
            }
            (acc, phi)
        })
        .collect()
}

//! Treecode for the velocity induced by many vortex segments without core (the
//! wake with k_wake = 0): a binary tree of segment clusters, each with the Cartesian
//! multipole moments of its vector potential, evaluated by a Barnes-Hut traversal
//! (Lindsay & Krasny 2001 for vortex sheets, here for straight segments).
//!
//! Far field of a cluster with centre c and radius rho (a ball holding all its
//! segments), seen from x with d = x - c, |d| = R: the vector potential
//! psi(x) = sum_j g_j int dl_j / |x - y| (g = Gamma / 4 pi) expands as
//! psi = sum_k a_k(d) M^k, with the Taylor coefficients a_k of 1/|d - s| in s and the
//! moments M^k = sum_j g_j int (y - c)^k dl_j (exact by 3-point Gauss-Legendre along
//! each segment up to |k| = 5); u = curl psi = sum_k grad a_k x M^k with
//! (grad a_k)_i = -(k_i + 1) a_{k + e_i}. The a_k follow the recurrence
//! |k| R^2 a_k = (2|k| - 1) sum_i d_i a_{k-e_i} - (|k| - 1) sum_i a_{k-2e_i}.
//!
//! A cluster is used when rho < theta R; otherwise its children are visited, and a
//! leaf is summed directly ([`Field`]'s kernel, cut-off included). The truncation
//! error of one accepted cluster is bounded by
//! |du| <= S (P + 2) theta^(P+1) / ((1 - theta) (R - rho)^2),
//! S = sum_j |g_j| L_j its absolute strength (the remainder of the Taylor series of
//! grad 1/|d - s| for |s| <= rho), and is in practice far smaller (closed rings: the
//! low moments of a wake cluster nearly cancel). An accepted cluster well inside
//! the angle, rho / R below theta, is expanded only to the lowest order p whose
//! bound at its own ratio is within that of order P at theta
//! (`coefficients_for`): every accepted cluster keeps the bound the acceptance
//! allows one, and the far ones, the many, cost fewer terms (the coefficients of
//! order p are the first of those of P). [`Tree::induced`] is checked against
//! the direct sum in the tests.
//!
//! Segments with the cores of 3.3.6 ([`Tree::with_core`]: the wing, seen from the
//! wake) are summed with their cores where near; far away the expansion of the law
//! without core stands for them. The core scales the plain law by
//! (c / (c + k eps L))^2, c = |r1 x r2| = L d (d the distance from the segment's
//! line), so the difference is at most 2 k eps / d of the plain velocity
//! g L |cos t1 - cos t2| / d <= g L^2 d / r^3 (r >= R - rho from any point of the
//! segment): |du| <= 2 (k eps)_max S / (R - rho)^3 per cluster. A cored cluster is
//! therefore used only when also R - rho >= 2 (1 - theta) (k eps)_max /
//! ((P + 2) theta^(P+1)), which keeps that difference within the truncation bound
//! above (the total within twice the bound).
//!
//! Segments with the encounter core 2 q(k eps) - q(2 k eps) of 3.3.6
//! ([`Tree::with_encounter_core`]: the wake seen from a surface other than the
//! one that shed it) are one tree: near leaves are summed with the combination
//! in one kernel pass ([`Field::lanes_shared_encounter`]), far clusters go by
//! the plain expansion. The combination scales a segment's plain velocity by
//! F(x) = 2 / (1 + x)^2 - 1 / (1 + 2 x)^2, x = k eps / d, and
//! |1 - F(x)| <= min(6 x^2, 0.73 x) for all x >= 0 (1 - 6 x^2 + O(x^3): the
//! first-order terms of the two cores cancel). Where d is of the order of r the
//! difference is second order, |du| <= 6 (k eps)^2 g L / (d r^3); near the
//! line of a segment it is first order, |du| <= 0.73 k eps g L / r^3, and that
//! case is the common one: a wake's streamwise legs lie in chains along lines
//! that pass another surface within a few k eps (a wing's trailing vortices past
//! its tail), and the far part of such a chain, about g d / (2 R^2) from R on,
//! is then off by a good fraction of itself. Its error falls like (k eps / R)^2
//! relative to the chain's near part, so a clause R - rho >= lambda (k eps)_max
//! makes it second order in 1 / lambda; matching it to the truncation bound
//! (lambda = sqrt(6 (1 - theta) / ((P + 2) theta^(P+1))), 50 at theta 0.2) is
//! not enough, as that bound is pessimistic by orders of magnitude and this one
//! is not: lambda is chosen by measurement against the loads budget
//! ([`ENCOUNTER_REACH`] = 150). On the transport at the FMU's defaults, one step
//! from the same state against the direct sum (tests/validation/fast_vs_direct.rs),
//! lambda 50 / 100 / 120 / 150 / 200 gave loads within 2.4e-4 / 6.5e-5 / 5.0e-5
//! / 3.2e-5 / 1.5e-5 (free and rigid wake alike: 1 / lambda^2), and 400 the
//! 1.3e-6 of the other approximations alone; 150 spends 3e-5 of the 1e-4
//! budget (the first-order clause of one core is about 830 k eps at theta 0.2).
//!
//! For the evaluation, u = sum_c a_c V_c with per-node vectors V_c collecting the
//! moments (`Tree::far`), vectorised over the targets (in AVX-512, or AVX2 and
//! FMA, intrinsics where the processor has them). The traversal is per group of `LANES`
//! targets, consecutive in Morton order of their positions (compact patches), each
//! target's sum in a fixed order, so results do not depend on the thread count.
//! Leaves are summed through their distinct end points ([`Field::lanes_shared`]).

use crate::kernel::{lanes_of, Field, Isa, Scratch, LANES};
use crate::maths::Vec3;
use rayon::prelude::*;
use std::sync::Arc;

/// Expansion order of the moments (|k| <= P).
const P: usize = 4;
/// Segments per leaf.
const LEAF: usize = 48;
/// Number of moments (|k| <= P) and of Taylor coefficients (|k| <= P + 1).
const NM: usize = (P + 1) * (P + 2) * (P + 3) / 6;
const NC: usize = coefficients(P);

/// Number of Taylor coefficients (|k| <= p + 1) of the expansion of order p: in
/// graded order, those of a lower order are the first ones of a higher.
const fn coefficients(p: usize) -> usize {
    (p + 2) * (p + 3) * (p + 4) / 6
}

/// Whether the first `n` coefficients are those of an order below P.
const fn end_of_an_order(n: usize) -> bool {
    let mut p = 1;
    while p < P {
        if n == coefficients(p) {
            return true;
        }
        p += 1;
    }
    false
}

/// (p + 2) ratio^(p+1): the truncation bound of an expansion of order p of a
/// cluster of ratio rho / R, without the factors the module doc's bound shares
/// between orders (S / ((1 - ratio) (R - rho)^2)).
fn truncation(p: usize, ratio: f64) -> f64 {
    (p + 2) as f64 * ratio.powi(p as i32 + 1)
}

/// The coefficients with which an accepted cluster is expanded: those of the
/// lowest order p whose truncation bound at the cluster's own ratio rho / R is
/// within `limit`, that of order P at the opening angle (`truncation(P, theta)`;
/// 1 / (1 - ratio) <= 1 / (1 - theta) of the module doc's bound then holds too),
/// so that no accepted cluster's bound exceeds what the acceptance allows one at
/// order P. A cluster well inside the angle needs fewer terms: at theta 0.3 order
/// 1 from a ratio of 0.07, order 2 from 0.13, order 3 from 0.21.
fn coefficients_for(ratio: f64, limit: f64) -> usize {
    (1..P)
        .find(|&p| truncation(p, ratio) <= limit)
        .map_or(NC, coefficients)
}

/// Multi-indices (kx, ky, kz) with |k| <= P + 1 in graded order (|k| ascending,
/// then kx and ky descending): the first NM are those of the moments.
const INDICES: [[usize; 3]; NC] = indices();

const fn indices() -> [[usize; 3]; NC] {
    let mut list = [[0; 3]; NC];
    let mut n = 0;
    let mut order = 0;
    while order <= P + 1 {
        let mut kx = order + 1;
        while kx > 0 {
            kx -= 1;
            let mut ky = order - kx + 1;
            while ky > 0 {
                ky -= 1;
                list[n] = [kx, ky, order - kx - ky];
                n += 1;
            }
        }
        order += 1;
    }
    list
}

/// Index of `k` in [`INDICES`] (NC if |k| > P + 1).
const fn position(k: [usize; 3]) -> usize {
    let mut q = 0;
    while q < NC {
        let m = INDICES[q];
        if m[0] == k[0] && m[1] == k[1] && m[2] == k[2] {
            return q;
        }
        q += 1;
    }
    NC
}

/// For coefficient q: index of k - by e_i for i = x, y, z (NC, a zero slot, where
/// k_i < by).
const fn shifted(by: usize) -> [[usize; 3]; NC] {
    let mut out = [[NC; 3]; NC];
    let mut q = 0;
    while q < NC {
        let mut i = 0;
        while i < 3 {
            let mut k = INDICES[q];
            if k[i] >= by {
                k[i] -= by;
                out[q][i] = position(k);
            }
            i += 1;
        }
        q += 1;
    }
    out
}
const MINUS1: [[usize; 3]; NC] = shifted(1);
const MINUS2: [[usize; 3]; NC] = shifted(2);

/// The recurrence for coefficient q reads only coefficients below q (lower
/// order) or the zero slot NC: [`expansion_avx512`] relies on it.
const RECURRENCE_READS_BACK: () = {
    let mut q = 1;
    while q < NC {
        let mut i = 0;
        while i < 3 {
            assert!(MINUS1[q][i] < q || MINUS1[q][i] == NC);
            assert!(MINUS2[q][i] < q || MINUS2[q][i] == NC);
            i += 1;
        }
        q += 1;
    }
};

/// For moment q: index of k + e_i in the coefficients, i = x, y, z.
const PLUS1: [[usize; 3]; NM] = {
    let mut out = [[0; 3]; NM];
    let mut q = 0;
    while q < NM {
        let mut i = 0;
        while i < 3 {
            let mut k = INDICES[q];
            k[i] += 1;
            out[q][i] = position(k);
            i += 1;
        }
        q += 1;
    }
    out
};

/// (2|k| - 1) / |k| and (|k| - 1) / |k| of coefficient k (the recurrence).
const FACTORS: [(f64, f64); NC] = factors();

const fn factors() -> [(f64, f64); NC] {
    let mut out = [(0.0, 0.0); NC];
    let mut q = 1;
    while q < NC {
        let k = INDICES[q];
        let n = (k[0] + k[1] + k[2]) as f64;
        out[q] = ((2.0 * n - 1.0) / n, (n - 1.0) / n);
        q += 1;
    }
    out
}

/// For monomial q >= 1: (index of k - e_i, i) with i its first non-zero
/// component, so that s^k = s^(k - e_i) s_i.
const PARENT: [(usize, usize); NM] = parents();

const fn parents() -> [(usize, usize); NM] {
    let mut out = [(0, 0); NM];
    let mut q = 1;
    while q < NM {
        let mut k = INDICES[q];
        let i = if k[0] > 0 {
            0
        } else if k[1] > 0 {
            1
        } else {
            2
        };
        k[i] -= 1;
        out[q] = (position(k), i);
        q += 1;
    }
    out
}

/// The NM monomials s^k (|k| <= P) of `s` in graded order.
fn monomials(s: &Vec3) -> [f64; NM] {
    let mut m = [1.0; NM];
    for q in 1..NM {
        let (p, i) = PARENT[q];
        m[q] = m[p] * s[i];
    }
    m
}

/// Terms of the moment shift (M2M) (s' + delta)^k = sum_{j <= k} C(k, j) s'^j
/// delta^(k - j): (index of k, of j, of k - j, C(k, j) = prod_i C(k_i, j_i)).
const M2M: [(usize, usize, usize, f64); M2M_LEN] = m2m();
const M2M_LEN: usize = {
    let mut n = 0;
    let mut q = 0;
    while q < NM {
        let k = INDICES[q];
        n += (k[0] + 1) * (k[1] + 1) * (k[2] + 1);
        q += 1;
    }
    n
};

const fn binomial(n: usize, k: usize) -> f64 {
    let mut c = 1.0;
    let mut i = 0;
    while i < k {
        c = c * (n - i) as f64 / (i + 1) as f64;
        i += 1;
    }
    c
}

const fn m2m() -> [(usize, usize, usize, f64); M2M_LEN] {
    let mut out = [(0, 0, 0, 0.0); M2M_LEN];
    let mut n = 0;
    let mut q = 0;
    while q < NM {
        let k = INDICES[q];
        let mut jx = 0;
        while jx <= k[0] {
            let mut jy = 0;
            while jy <= k[1] {
                let mut jz = 0;
                while jz <= k[2] {
                    let c = binomial(k[0], jx) * binomial(k[1], jy) * binomial(k[2], jz);
                    let rest = [k[0] - jx, k[1] - jy, k[2] - jz];
                    out[n] = (q, position([jx, jy, jz]), position(rest), c);
                    n += 1;
                    jz += 1;
                }
                jy += 1;
            }
            jx += 1;
        }
        q += 1;
    }
    out
}

/// The far-field vectors V_c = sum over (k, i) with k + e_i = c of
/// -(k_i + 1) e_i x M^k of the moments `m`, so that u = sum_c a_c V_c.
fn far_vectors(m: &[[f64; 3]; NM]) -> [[f64; 3]; NC] {
    let mut far = [[0.0; 3]; NC];
    for (q, k) in INDICES[..NM].iter().enumerate() {
        let mq = m[q];
        for i in 0..3 {
            let f = -((k[i] + 1) as f64);
            // e_i x M
            let cross = [
                [0.0, -mq[2], mq[1]],
                [mq[2], 0.0, -mq[0]],
                [-mq[1], mq[0], 0.0],
            ][i];
            let v = &mut far[PLUS1[q][i]];
            for x in 0..3 {
                v[x] += f * cross[x];
            }
        }
    }
    far
}

/// The law of a tree's cored segments where they are summed directly, and with
/// it the core clause of the acceptance test (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Law {
    /// q(k eps) of Eq. 3.25: it differs from the plain law at first order in
    /// k eps / d.
    Core,
    /// 2 q(k eps) - q(2 k eps): at second order.
    Encounter,
}

/// The factor lambda of the encounter clause R - rho >= lambda (k eps)_max,
/// chosen by measurement against the loads budget (module doc): the loads'
/// difference from the direct sum falls like 1 / lambda^2.
const ENCOUNTER_REACH: f64 = 150.0;

impl Law {
    /// The factor lambda of the core clause R - rho >= lambda (k eps)_max at
    /// opening angle `theta` (module doc).
    fn reach(self, theta: f64) -> f64 {
        match self {
            Law::Core => 2.0 * (1.0 - theta) / truncation(P, theta),
            Law::Encounter => ENCOUNTER_REACH,
        }
    }
}

#[derive(Debug, Clone)]
struct Node {
    start: usize,
    end: usize,
    center: Vec3,
    radius: f64,
    /// The largest core length k eps of its segments (0 without core).
    core: f64,
    /// Children (index of the first; the second follows its subtree), None for a leaf.
    children: Option<(usize, usize)>,
    /// A leaf's range in `Tree::verts`.
    verts: std::ops::Range<usize>,
}

/// Segments sorted into a cluster tree with multipole moments.
#[derive(Debug, Clone)]
pub struct Tree {
    field: Field,
    nodes: Vec<Node>,
    theta: f64,
    /// Core factor of the segments (their cores are k eps; 0: none).
    k: f64,
    /// The law of the cored segments near by: the plain core q(k eps) (Eq. 3.25)
    /// or the encounter core 2 q(k eps) - q(2 k eps) ([`Tree::with_encounter_core`]).
    law: Law,
    /// Per segment (in tree order) its core term k eps L of the kernel, and
    /// with the encounter core that of 2 k eps (`core2`), empty without core.
    core: Vec<f64>,
    core2: Vec<f64>,
    /// Per node: the moments M^k (x, y, z components) for |k| <= P about its centre.
    moments: Vec<[[f64; 3]; NM]>,
    /// The distinct end points of each leaf's segments (bitwise), leaf by leaf
    /// (`Node::verts`), and per segment the indices of its end points there: the
    /// direct sum evaluates each vertex once per target group
    /// ([`Field::lanes_shared`]).
    verts: Vec<Vec3>,
    ends: Vec<[u32; 2]>,
    /// Per node: the far-field vectors V_c = sum over (k, i) with k + e_i = c of
    /// -(k_i + 1) e_i x M^k, so that u = sum_c a_c V_c (c = 0 has none).
    far: Vec<[[f64; 3]; NC]>,
}

impl Tree {
    /// The tree of `field` (segments without core) with opening angle `theta` (< 1).
    pub fn new(field: Field, theta: f64) -> Tree {
        Tree::with_core(field, theta, 0.0)
    }

    /// The tree of `field` whose segments have the cores k eps of 3.3.6 (Eq.
    /// 3.25), summed with them where near; far clusters go by the expansion of
    /// the law without core, within the bound of the module doc.
    pub fn with_core(field: Field, theta: f64, k: f64) -> Tree {
        Tree::build(field, theta, k, Law::Core)
    }

    /// The tree of `field` whose segments take the encounter core 2 q(k eps) -
    /// q(2 k eps) of 3.3.6 (built from Eq. 3.25, [`crate::solver::sources`]'s
    /// `Surfaces::encounter_core`), both cores in one tree: near leaves are
    /// summed with the combination, far clusters go by one expansion of the law
    /// without core, which the combination approaches at second order (module
    /// doc: the encounter clause).
    pub fn with_encounter_core(field: Field, theta: f64, k: f64) -> Tree {
        Tree::build(field, theta, k, Law::Encounter)
    }

    /// The tree [`Tree::with_encounter_core`] builds from this tree's segments
    /// (a tree without core) with every core length set to `eps`, made from this
    /// one: the same segments in the same clusters with the same moments (none
    /// depends on a core), so only the cores are new; bitwise the tree built
    /// from scratch (tested), at a fraction of its cost.
    pub fn encounter_twin(&self, eps: f64, k: f64) -> Tree {
        assert!(
            self.core.is_empty(),
            "a tree with cores has no encounter twin"
        );
        let mut twin = self.clone();
        twin.field.set_eps(eps);
        twin.k = k;
        twin.law = Law::Encounter;
        if !twin.field.is_empty() {
            for node in &mut twin.nodes {
                node.core = k * eps;
            }
            if k != 0.0 {
                twin.core = twin.field.cores(k);
                twin.core2 = twin.field.cores(2.0 * k);
            }
        }
        twin
    }

    fn build(field: Field, theta: f64, k: f64, law: Law) -> Tree {
        let n = field.len();
        let mut order: Vec<usize> = (0..n).collect();
        let mid: Vec<Vec3> = (0..n).map(|j| (field.a(j) + field.b(j)) * 0.5).collect();
        let mut tree = Tree {
            field,
            nodes: Vec::new(),
            theta,
            k,
            law,
            core: Vec::new(),
            core2: Vec::new(),
            moments: Vec::new(),
            verts: Vec::new(),
            ends: Vec::new(),
            far: Vec::new(),
        };
        if n > 0 {
            tree.split(&mut order, 0, &mid);
            tree.field = tree.field.permuted(&order);
            tree.moments = vec![[[0.0; 3]; NM]; tree.nodes.len()];
            tree.finish();
            tree.index_leaves();
            if k != 0.0 {
                tree.core = tree.field.cores(k);
                if law == Law::Encounter {
                    tree.core2 = tree.field.cores(2.0 * k);
                }
            }
        }
        tree
    }

    /// Fills `verts` and `ends`: per leaf, its segments' end points merged where
    /// bitwise equal (a small open-addressing table; a leaf has at most 2 LEAF).
    fn index_leaves(&mut self) {
        const SLOTS: usize = 4 * LEAF;
        let key = |p: &Vec3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
        self.ends = vec![[0; 2]; self.field.len()];
        let mut table = [u32::MAX; SLOTS];
        for node in &mut self.nodes {
            if node.children.is_some() {
                continue;
            }
            table.fill(u32::MAX);
            let first = self.verts.len();
            for j in node.start..node.end {
                for (e, p) in [self.field.a(j), self.field.b(j)].iter().enumerate() {
                    let k = key(p);
                    let h = (k[0] ^ k[1].rotate_left(21) ^ k[2].rotate_left(42))
                        .wrapping_mul(0x9e37_79b9_7f4a_7c15);
                    let mut slot = (h >> 40) as usize % SLOTS;
                    let local = loop {
                        match table[slot] {
                            u32::MAX => {
                                let local = (self.verts.len() - first) as u32;
                                table[slot] = local;
                                self.verts.push(*p);
                                break local;
                            }
                            v if key(&self.verts[first + v as usize]) == k => break v,
                            _ => slot = (slot + 1) % SLOTS,
                        }
                    };
                    self.ends[j][e] = local;
                }
            }
            node.verts = first..self.verts.len();
        }
    }

    /// Builds the node of `order[..]` (segments start.. of the final order) and its
    /// subtree, splitting at the median of the midpoints along the widest axis.
    fn split(&mut self, order: &mut [usize], start: usize, mid: &[Vec3]) -> usize {
        let id = self.nodes.len();
        self.nodes.push(Node {
            start,
            end: start + order.len(),
            center: Vec3::zeros(),
            radius: 0.0,
            core: 0.0,
            children: None,
            verts: 0..0,
        });
        if order.len() > LEAF {
            let mut lo = Vec3::repeat(f64::INFINITY);
            let mut hi = Vec3::repeat(f64::NEG_INFINITY);
            for &j in order.iter() {
                lo = lo.inf(&mid[j]);
                hi = hi.sup(&mid[j]);
            }
            let axis = (hi - lo).imax();
            let half = order.len() / 2;
            // the keys beside the indices (no look-up per comparison); the same
            // comparisons, so the same order as selecting on the indices
            let mut keyed: Vec<(f64, usize)> = order.iter().map(|&j| (mid[j][axis], j)).collect();
            keyed.select_nth_unstable_by(half, |p, q| p.0.total_cmp(&q.0).then(p.1.cmp(&q.1)));
            for (o, (_, j)) in order.iter_mut().zip(keyed) {
                *o = j;
            }
            let (left, right) = order.split_at_mut(half);
            let l = self.split(left, start, mid);
            let r = self.split(right, start + half, mid);
            self.nodes[id].children = Some((l, r));
        }
        id
    }

    /// Centres, radii, moments and far-field vectors of every node. Leaves (their
    /// moments from the segments: the bulk of the work) and the parents' radii are
    /// computed in parallel, each node by itself; boxes, centres and the moment
    /// shifts (M2M) of the parents go bottom-up (nodes are in pre-order, so a
    /// child's index is above its parent's). A parent's bounding box is the union
    /// of its children's.
    fn finish(&mut self) {
        let n = self.nodes.len();
        let empty = (Vec3::repeat(f64::INFINITY), Vec3::repeat(f64::NEG_INFINITY));
        let mut boxes = vec![empty; n];
        let leaves: Vec<usize> = (0..n)
            .filter(|&id| self.nodes[id].children.is_none())
            .collect();
        // (a few leaves or nodes per task: a small tree, as the newest block of a
        // rigid wake, is built in one task instead of being spread over the pool)
        let done: Vec<_> = leaves
            .par_iter()
            .with_min_len(4)
            .map(|&id| self.leaf(id))
            .collect();
        for (&id, (bx, core, m)) in leaves.iter().zip(done) {
            boxes[id] = bx;
            self.nodes[id].center = (bx.0 + bx.1) * 0.5;
            self.nodes[id].core = core;
            self.moments[id] = m;
        }
        for id in (0..n).rev() {
            if let Some((l, r)) = self.nodes[id].children {
                boxes[id] = (boxes[l].0.inf(&boxes[r].0), boxes[l].1.sup(&boxes[r].1));
                self.nodes[id].center = (boxes[id].0 + boxes[id].1) * 0.5;
                self.nodes[id].core = self.nodes[l].core.max(self.nodes[r].core);
            }
        }
        // the largest squared distance, then one root: the same radius as the
        // largest distance (the root is monotonic and correctly rounded)
        let radii: Vec<f64> = self
            .nodes
            .par_iter()
            .with_min_len(16)
            .map(|node| {
                let c = &node.center;
                let (f, mut r2) = (&self.field, 0.0f64);
                for j in node.start..node.end {
                    for p in [f.a(j), f.b(j)] {
                        let d2 = (p - c).norm_squared();
                        if d2 > r2 {
                            r2 = d2;
                        }
                    }
                }
                r2.sqrt()
            })
            .collect();
        for (node, r) in self.nodes.iter_mut().zip(radii) {
            node.radius = r;
        }
        for id in (0..n).rev() {
            let Some((l, r)) = self.nodes[id].children else {
                continue;
            };
            let mut m = [[0.0; 3]; NM];
            for c in [l, r] {
                let delta = monomials(&(self.nodes[c].center - self.nodes[id].center));
                let mc = &self.moments[c];
                for &(q, j, rest, binom) in &M2M {
                    let f = binom * delta[rest];
                    for i in 0..3 {
                        m[q][i] += f * mc[j][i];
                    }
                }
            }
            self.moments[id] = m;
        }
        self.far = self
            .moments
            .par_iter()
            .with_min_len(16)
            .map(far_vectors)
            .collect();
    }

    /// Bounding box, largest core length (k eps) and moments of leaf `id` about
    /// its box centre.
    fn leaf(&self, id: usize) -> ((Vec3, Vec3), f64, [[f64; 3]; NM]) {
        let (start, end) = (self.nodes[id].start, self.nodes[id].end);
        let mut lo = Vec3::repeat(f64::INFINITY);
        let mut hi = Vec3::repeat(f64::NEG_INFINITY);
        for j in start..end {
            for p in [self.field.a(j), self.field.b(j)] {
                lo = lo.inf(&p);
                hi = hi.sup(&p);
            }
        }
        let core = (start..end)
            .map(|j| self.k * self.field.eps(j))
            .fold(0.0, f64::max);
        let center = (lo + hi) * 0.5;
        let m = match Isa::detect() {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: detect() returns Avx512 only where the processor has AVX-512F.
            Isa::Avx512 => unsafe { self.moments_avx512(start..end, &center) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: detect() returns Avx2 only where the processor has AVX2 and FMA.
            Isa::Avx2 => unsafe { self.moments_avx2(start..end, &center) },
            _ => self.moments_of(start..end, &center),
        };
        ((lo, hi), core, m)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn moments_avx512(
        &self,
        range: std::ops::Range<usize>,
        center: &Vec3,
    ) -> [[f64; 3]; NM] {
        self.moments_of(range, center)
    }

    /// [`Tree::moments_of`] compiled for AVX2 (the same operations in wider
    /// registers: bitwise the same moments).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn moments_avx2(&self, range: std::ops::Range<usize>, center: &Vec3) -> [[f64; 3]; NM] {
        self.moments_of(range, center)
    }

    /// Moments about `center` of the segments `range`, by 3-point Gauss-Legendre
    /// along each (exact for |k| <= 5), `W` segments side by side in the lanes.
    #[inline(always)]
    fn moments_of(&self, range: std::ops::Range<usize>, center: &Vec3) -> [[f64; 3]; NM] {
        const W: usize = 8;
        let r = 0.5 * (0.6f64).sqrt();
        let gauss = [
            (0.5 - r, 5.0 / 18.0),
            (0.5, 4.0 / 9.0),
            (0.5 + r, 5.0 / 18.0),
        ];
        let mut acc = [[[0.0; W]; 3]; NM];
        let mut j0 = range.start;
        while j0 < range.end {
            let n = W.min(range.end - j0);
            // per lane: the Gauss points relative to the centre and g dl (zero in
            // unused lanes, which then add nothing)
            let mut s = [[[0.0; W]; 3]; 3];
            let mut dl = [[0.0; W]; 3];
            for l in 0..n {
                let (a, b) = (self.field.a(j0 + l), self.field.b(j0 + l));
                let d = b - a;
                for (g, (t, _)) in gauss.iter().enumerate() {
                    let p = a + d * *t - center;
                    for i in 0..3 {
                        s[g][i][l] = p[i];
                    }
                }
                for i in 0..3 {
                    dl[i][l] = d[i] * self.field.g(j0 + l);
                }
            }
            let mut mono = [[[1.0; W]; 3]; NM];
            for q in 1..NM {
                let (p, i) = PARENT[q];
                for g in 0..3 {
                    for l in 0..W {
                        mono[q][g][l] = mono[p][g][l] * s[g][i][l];
                    }
                }
            }
            for q in 0..NM {
                let mut w = [0.0; W];
                for l in 0..W {
                    w[l] = gauss[0].1 * mono[q][0][l]
                        + gauss[1].1 * mono[q][1][l]
                        + gauss[2].1 * mono[q][2][l];
                }
                for i in 0..3 {
                    for l in 0..W {
                        acc[q][i][l] += w[l] * dl[i][l];
                    }
                }
            }
            j0 += n;
        }
        acc.map(|c| c.map(|lanes| lanes.iter().sum()))
    }

    pub fn is_empty(&self) -> bool {
        self.field.is_empty()
    }

    /// Velocities induced at `points` at the tree's opening angle, within the
    /// bound of the module doc (several trees, or other angles: [`Forest`]).
    pub fn induced(&self, points: &[Vec3]) -> Vec<Vec3> {
        let mut out = vec![Vec3::zeros(); points.len()];
        if self.is_empty() {
            return out;
        }
        self.induced_on(Isa::detect(), points, self.theta, &mut out);
        out
    }

    /// [`Tree::induced`] on the path `isa` (supported by the processor) into `out`.
    ///
    /// The targets are grouped in Morton (Z-curve) order of their positions, so a
    /// group of `LANES` is a compact patch, not a strip along a row of the
    /// caller's list: a smaller group ball opens fewer nodes. The order depends
    /// only on the points (ties by index), not on the thread count.
    fn induced_on(&self, isa: Isa, points: &[Vec3], theta: f64, out: &mut [Vec3]) {
        evaluate(&[self], isa, points, &|_| theta, out);
    }

    /// [`Tree::group_body`] on the path `isa` (supported: asserted by
    /// [`Tree::induced_on`]).
    fn group(&self, isa: Isa, p: &[Vec3], theta: f64, out: &mut [Vec3], work: &mut Work) {
        match isa {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `isa` is supported (asserted in induced_on): AVX-512F is there.
            Isa::Avx512 => unsafe { self.group_avx512(p, theta, out, work) },
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `isa` is supported (asserted in induced_on): AVX2 and FMA are there.
            Isa::Avx2 => unsafe { self.group_avx2(p, theta, out, work) },
            _ => self.group_body(Isa::Generic, p, theta, out, work),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn group_avx512(&self, p: &[Vec3], theta: f64, out: &mut [Vec3], work: &mut Work) {
        self.group_body(Isa::Avx512, p, theta, out, work)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn group_avx2(&self, p: &[Vec3], theta: f64, out: &mut [Vec3], work: &mut Work) {
        self.group_body(Isa::Avx2, p, theta, out, work)
    }

    /// Traversal for up to `LANES` targets together: a cluster far from the group's
    /// bounding ball goes by its expansion at each target, a near leaf by the
    /// vectorised direct sum.
    #[inline(always)]
    fn group_body(&self, isa: Isa, p: &[Vec3], theta: f64, out: &mut [Vec3], work: &mut Work) {
        let (px, py, pz) = lanes_of(p);
        let mut lo = p[0];
        let mut hi = p[0];
        for q in p {
            lo = lo.inf(q);
            hi = hi.sup(q);
        }
        let gc = (lo + hi) * 0.5;
        let gr = p.iter().map(|q| (q - gc).norm()).fold(0.0, f64::max);
        let core_reach = self.law.reach(theta);
        let order_limit = truncation(P, theta);
        let core = (!self.core.is_empty()).then_some(&self.core[..]);
        let mut acc = [[0.0; LANES]; 3];
        let stack = &mut work.stack;
        stack.clear();
        stack.push(0);
        while let Some(id) = stack.pop() {
            let node = &self.nodes[id];
            let dist = (gc - node.center).norm() - gr;
            let far = dist > 0.0
                && node.radius < theta * dist
                && dist - node.radius >= core_reach * node.core;
            let v = if far {
                let n = coefficients_for(node.radius / dist, order_limit);
                let (c, f) = (&node.center, &self.far[id]);
                match isa {
                    #[cfg(target_arch = "x86_64")]
                    // SAFETY: `isa` is Avx512 only where the processor has AVX-512F.
                    Isa::Avx512 => unsafe { expansion_avx512(c, f, n, &px, &py, &pz) },
                    #[cfg(target_arch = "x86_64")]
                    // SAFETY: `isa` is Avx2 only where the processor has AVX2 and FMA.
                    Isa::Avx2 => unsafe { expansion_avx2(c, f, n, &px, &py, &pz) },
                    _ => expansion(c, f, n, &px, &py, &pz),
                }
            } else if let Some((l, r)) = node.children {
                // right first so that the left subtree is summed first
                stack.push(r);
                stack.push(l);
                continue;
            } else {
                let (p, range) = ((&px, &py, &pz), node.start..node.end);
                let (verts, ends) = (&self.verts[node.verts.clone()], &self.ends[range.clone()]);
                let scratch = &mut work.scratch;
                match core {
                    Some(c) if self.law == Law::Encounter => {
                        let cores = (c, &self.core2[..]);
                        let f = &self.field;
                        f.lanes_shared_encounter(isa, p, cores, range, verts, ends, scratch)
                    }
                    _ => self
                        .field
                        .lanes_shared(isa, p, core, range, verts, ends, scratch),
                }
            };
            for i in 0..3 {
                for l in 0..LANES {
                    acc[i][l] += v[i][l];
                }
            }
        }
        for (l, o) in out.iter_mut().enumerate() {
            *o = Vec3::new(acc[0][l], acc[1][l], acc[2][l]);
        }
    }
}

/// The velocities of the segments of all `trees` (at least one, none empty) at
/// `points` into `out`, on the path `isa` (which must be supported). The targets
/// are grouped in Morton order ([`Tree::induced_on`]); each group runs the
/// traversal of every tree in turn and sums their velocities in the order of
/// `trees`; `angle` gives the opening angle of a group from its first point.
fn evaluate(
    trees: &[&Tree],
    isa: Isa,
    points: &[Vec3],
    angle: &(dyn Fn(&Vec3) -> f64 + Sync),
    out: &mut [Vec3],
) {
    assert!(isa.supported());
    assert!(trees.iter().all(|t| !t.is_empty()));
    let Some((first, rest)) = trees.split_first() else {
        panic!("no tree to evaluate");
    };
    let order = morton_order(points);
    let sorted: Vec<Vec3> = order.iter().map(|&i| points[i]).collect();
    let mut v = vec![Vec3::zeros(); points.len()];
    v.par_chunks_mut(4 * LANES)
        .zip(sorted.par_chunks(4 * LANES))
        .for_each_init(Work::default, |work, (o, p)| {
            let mut more = [Vec3::zeros(); LANES];
            for (o, p) in o.chunks_mut(LANES).zip(p.chunks(LANES)) {
                let theta = angle(&p[0]);
                first.group(isa, p, theta, o, work);
                for tree in rest {
                    tree.group(isa, p, theta, &mut more[..p.len()], work);
                    for (o, m) in o.iter_mut().zip(&more) {
                        *o += m;
                    }
                }
            }
        });
    for (&i, v) in order.iter().zip(&v) {
        out[i] = *v;
    }
}

/// Trees of disjoint parts of one set of segments (the blocks of the wake's rows,
/// [`crate::solver::wake::Wake::blocks`]), so that a part that did not change between
/// two steps keeps its tree. Evaluated together ([`evaluate`]).
#[derive(Debug, Clone, Default)]
pub struct Forest {
    trees: Vec<Arc<Tree>>,
}

impl Forest {
    pub fn new(trees: Vec<Arc<Tree>>) -> Forest {
        Forest { trees }
    }

    pub fn is_empty(&self) -> bool {
        self.trees.iter().all(|t| t.is_empty())
    }

    /// Velocities induced at `points` by the segments of all trees, each within
    /// the bound of the module doc at opening angle `theta`.
    pub fn induced_at_angle(&self, points: &[Vec3], theta: f64) -> Vec<Vec3> {
        self.induced_with(points, &|_| theta)
    }

    /// [`Forest::induced_at_angle`] with an opening angle that grows with the
    /// distance r of the targets from `center`: theta (r / r0)^(2/5) beyond r0,
    /// at most `theta_max`.
    pub fn induced_growing(
        &self,
        points: &[Vec3],
        theta: f64,
        center: &Vec3,
        r0: f64,
        theta_max: f64,
    ) -> Vec<Vec3> {
        self.induced_with(points, &|p: &Vec3| {
            let r = (p - center).norm() / r0;
            (theta * r.max(1.0).powf(0.4)).min(theta_max)
        })
    }

    /// The velocities with the opening angle `angle` gives a target group
    /// ([`evaluate`]).
    fn induced_with(&self, points: &[Vec3], angle: &(dyn Fn(&Vec3) -> f64 + Sync)) -> Vec<Vec3> {
        let mut out = vec![Vec3::zeros(); points.len()];
        let trees: Vec<&Tree> = self
            .trees
            .iter()
            .map(|t| &**t)
            .filter(|t| !t.is_empty())
            .collect();
        if !trees.is_empty() {
            evaluate(&trees, Isa::detect(), points, angle, &mut out);
        }
        out
    }
}

/// Indices of `points` in Morton order of their positions quantised to 2^21
/// cells per axis of their bounding box (ties, and non-finite points, by index).
fn morton_order(points: &[Vec3]) -> Vec<usize> {
    let mut lo = Vec3::repeat(f64::INFINITY);
    let mut hi = Vec3::repeat(f64::NEG_INFINITY);
    for p in points.iter().filter(|p| p.iter().all(|x| x.is_finite())) {
        lo = lo.inf(p);
        hi = hi.sup(p);
    }
    let span = (hi - lo).max().max(f64::MIN_POSITIVE);
    let cells = (1u64 << 21) as f64 - 1.0;
    // spreads the 21 low bits of x to every third bit
    let spread = |x: u64| {
        let mut x = x & 0x1f_ffff;
        x = (x | x << 32) & 0x001f_0000_0000_ffff;
        x = (x | x << 16) & 0x001f_0000_ff00_00ff;
        x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
        x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
        (x | x << 2) & 0x1249_2492_4924_9249
    };
    let mut keyed: Vec<(u64, usize)> = points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let q = |x: f64, l: f64| ((x - l) / span * cells).clamp(0.0, cells) as u64;
            let key = if p.iter().all(|x| x.is_finite()) {
                spread(q(p.x, lo.x)) | spread(q(p.y, lo.y)) << 1 | spread(q(p.z, lo.z)) << 2
            } else {
                u64::MAX
            };
            (key, i)
        })
        .collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, i)| i).collect()
}

/// Per-thread work space of the traversal.
#[derive(Debug, Default)]
struct Work {
    stack: Vec<usize>,
    scratch: Scratch,
}

/// Far-field velocity u = sum_c a_c(d) V_c of a cluster with centre `center` and
/// far-field vectors `far` at the `LANES` points (d = x - centre), the Taylor
/// coefficients a_c by the recurrence of the module doc.
#[inline(always)]
fn expansion(
    center: &Vec3,
    far: &[[f64; 3]; NC],
    n: usize,
    px: &[f64; LANES],
    py: &[f64; LANES],
    pz: &[f64; LANES],
) -> [[f64; LANES]; 3] {
    // a[NC] stays zero: the slot of the indices k - e_i with k_i = 0
    let mut a = [[0.0; LANES]; NC + 1];
    let mut d = [[0.0; LANES]; 3];
    let mut inv_r2 = [0.0; LANES];
    for l in 0..LANES {
        d[0][l] = px[l] - center.x;
        d[1][l] = py[l] - center.y;
        d[2][l] = pz[l] - center.z;
        let r2 = d[0][l] * d[0][l] + d[1][l] * d[1][l] + d[2][l] * d[2][l];
        inv_r2[l] = 1.0 / r2;
        a[0][l] = 1.0 / r2.sqrt();
    }
    let (mut ux, mut uy, mut uz) = ([0.0; LANES], [0.0; LANES], [0.0; LANES]);
    for q in 1..n {
        let [m0, m1, m2] = MINUS1[q];
        let [n0, n1, n2] = MINUS2[q];
        let (f1, f2) = FACTORS[q];
        let mut aq = [0.0; LANES];
        for l in 0..LANES {
            let s1 = d[0][l] * a[m0][l] + d[1][l] * a[m1][l] + d[2][l] * a[m2][l];
            let s2 = a[n0][l] + a[n1][l] + a[n2][l];
            aq[l] = (f1 * s1 - f2 * s2) * inv_r2[l];
        }
        a[q] = aq;
        // one lane loop per component (vectorises over the lanes)
        let [w0, w1, w2] = far[q];
        for l in 0..LANES {
            ux[l] += aq[l] * w0;
        }
        for l in 0..LANES {
            uy[l] += aq[l] * w1;
        }
        for l in 0..LANES {
            uz[l] += aq[l] * w2;
        }
    }
    [ux, uy, uz]
}

/// The unrolled recurrence of the Taylor coefficients and their sum with the
/// far-field vectors (module doc) for `expansion_avx512` and `expansion_avx2`,
/// whose operations are the same on their registers: the register type's fused
/// multiply-add, fused multiply-subtract, multiply, add and broadcast. Unrolled by seq!, so the table look-ups become
/// constants; it stops after the first `$n` coefficients where `$n` ends a lower
/// order (graded order: its coefficients are the first ones).
macro_rules! unrolled_far_field {
    (
        $fmadd:ident, $fmsub:ident, $mul:ident, $add:ident, $set1:ident;
        $a:ident, $get:ident, $far:ident, $n:ident, ($dx:ident, $dy:ident, $dz:ident),
        $inv_r2:ident, ($ux:ident, $uy:ident, $uz:ident)
    ) => {
        'orders: {
            seq_macro::seq!(Q in 1..56 {
                let [m0, m1, m2] = const { MINUS1[Q] };
                let [n0, n1, n2] = const { MINUS2[Q] };
                let (f1, f2) = const { FACTORS[Q] };
                let s1 = $fmadd(
                    $dz,
                    $get(&$a, m2),
                    $fmadd($dy, $get(&$a, m1), $mul($dx, $get(&$a, m0))),
                );
                let s2 = $add($add($get(&$a, n0), $get(&$a, n1)), $get(&$a, n2));
                let aq = $mul($fmsub($set1(f1), s1, $mul($set1(f2), s2)), $inv_r2);
                $a[Q].write(aq);
                let [w0, w1, w2] = $far[Q];
                $ux = $fmadd(aq, $set1(w0), $ux);
                $uy = $fmadd(aq, $set1(w1), $uy);
                $uz = $fmadd(aq, $set1(w2), $uz);
                if const { end_of_an_order(Q + 1) } && Q + 1 == $n {
                    break 'orders;
                }
            });
        }
    };
}

/// [`expansion`] with AVX-512 intrinsics, one target per lane (the same
/// operations; the auto-vectorised portable code shuffles the three velocity
/// components between lanes).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn expansion_avx512(
    center: &Vec3,
    far: &[[f64; 3]; NC],
    n: usize,
    px: &[f64; LANES],
    py: &[f64; LANES],
    pz: &[f64; LANES],
) -> [[f64; LANES]; 3] {
    use std::arch::x86_64::*;
    #[allow(clippy::let_unit_value)]
    let () = RECURRENCE_READS_BACK;
    // SAFETY: each array holds LANES = 8 f64, exactly one unaligned 512-bit load.
    let (dx, dy, dz) = unsafe {
        (
            _mm512_sub_pd(_mm512_loadu_pd(px.as_ptr()), _mm512_set1_pd(center.x)),
            _mm512_sub_pd(_mm512_loadu_pd(py.as_ptr()), _mm512_set1_pd(center.y)),
            _mm512_sub_pd(_mm512_loadu_pd(pz.as_ptr()), _mm512_set1_pd(center.z)),
        )
    };
    let r2 = _mm512_add_pd(
        _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)),
        _mm512_mul_pd(dz, dz),
    );
    let inv_r2 = _mm512_div_pd(_mm512_set1_pd(1.0), r2);
    // a[NC] is zero: the slot of the indices k - e_i with k_i = 0; the others are
    // written in order before they are read (not zeroed: 3.6 kB per call)
    let mut a = [std::mem::MaybeUninit::<__m512d>::uninit(); NC + 1];
    a[NC].write(_mm512_setzero_pd());
    a[0].write(_mm512_div_pd(_mm512_set1_pd(1.0), _mm512_sqrt_pd(r2)));
    // SAFETY: MINUS1/MINUS2 of q point below q or to NC (checked at compile
    // time, RECURRENCE_READS_BACK), all written by then.
    let get = |a: &[std::mem::MaybeUninit<__m512d>], i: usize| unsafe { a[i].assume_init() };
    let (mut ux, mut uy, mut uz) = (
        _mm512_setzero_pd(),
        _mm512_setzero_pd(),
        _mm512_setzero_pd(),
    );
    const _: () = assert!(NC == 56, "the unrolled recurrence is written for P = 4");
    unrolled_far_field!(
        _mm512_fmadd_pd, _mm512_fmsub_pd, _mm512_mul_pd, _mm512_add_pd, _mm512_set1_pd;
        a, get, far, n, (dx, dy, dz), inv_r2, (ux, uy, uz)
    );
    let mut u = [[0.0; LANES]; 3];
    // SAFETY: each row of `u` holds LANES = 8 f64, exactly one 512-bit store.
    unsafe {
        _mm512_storeu_pd(u[0].as_mut_ptr(), ux);
        _mm512_storeu_pd(u[1].as_mut_ptr(), uy);
        _mm512_storeu_pd(u[2].as_mut_ptr(), uz);
    }
    u
}

/// [`expansion`] with AVX2 and FMA intrinsics, the `LANES` targets in two
/// registers of four (the operations of [`expansion_avx512`]).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn expansion_avx2(
    center: &Vec3,
    far: &[[f64; 3]; NC],
    n: usize,
    px: &[f64; LANES],
    py: &[f64; LANES],
    pz: &[f64; LANES],
) -> [[f64; LANES]; 3] {
    use std::arch::x86_64::*;
    #[allow(clippy::let_unit_value)]
    let () = RECURRENCE_READS_BACK;
    const _: () = assert!(LANES == 8, "two registers of four lanes");
    let mut u = [[0.0; LANES]; 3];
    for h in 0..2 {
        // SAFETY: each array holds LANES = 8 f64; lanes 4 h .. 4 h + 4 are one
        // unaligned 256-bit load.
        let (dx, dy, dz) = unsafe {
            (
                _mm256_sub_pd(
                    _mm256_loadu_pd(px[4 * h..].as_ptr()),
                    _mm256_set1_pd(center.x),
                ),
                _mm256_sub_pd(
                    _mm256_loadu_pd(py[4 * h..].as_ptr()),
                    _mm256_set1_pd(center.y),
                ),
                _mm256_sub_pd(
                    _mm256_loadu_pd(pz[4 * h..].as_ptr()),
                    _mm256_set1_pd(center.z),
                ),
            )
        };
        let r2 = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)),
            _mm256_mul_pd(dz, dz),
        );
        let inv_r2 = _mm256_div_pd(_mm256_set1_pd(1.0), r2);
        // a[NC] is zero (the slot of the indices k - e_i with k_i = 0); the
        // others are written in order before they are read
        let mut a = [std::mem::MaybeUninit::<__m256d>::uninit(); NC + 1];
        a[NC].write(_mm256_setzero_pd());
        a[0].write(_mm256_div_pd(_mm256_set1_pd(1.0), _mm256_sqrt_pd(r2)));
        // SAFETY: MINUS1/MINUS2 of q point below q or to NC (checked at compile
        // time, RECURRENCE_READS_BACK), all written by then.
        let get = |a: &[std::mem::MaybeUninit<__m256d>], i: usize| unsafe { a[i].assume_init() };
        let (mut ux, mut uy, mut uz) = (
            _mm256_setzero_pd(),
            _mm256_setzero_pd(),
            _mm256_setzero_pd(),
        );
        const _: () = assert!(NC == 56, "the unrolled recurrence is written for P = 4");
        unrolled_far_field!(
            _mm256_fmadd_pd, _mm256_fmsub_pd, _mm256_mul_pd, _mm256_add_pd, _mm256_set1_pd;
            a, get, far, n, (dx, dy, dz), inv_r2, (ux, uy, uz)
        );
        // SAFETY: each row of `u` holds LANES = 8 f64; lanes 4 h .. 4 h + 4 are
        // one 256-bit store.
        unsafe {
            _mm256_storeu_pd(u[0][4 * h..].as_mut_ptr(), ux);
            _mm256_storeu_pd(u[1][4 * h..].as_mut_ptr(), uy);
            _mm256_storeu_pd(u[2][4 * h..].as_mut_ptr(), uz);
        }
    }
    u
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wavy, rolled-up sheet of rings like a wake: rows x strips.
    fn sheet(rows: usize, strips: usize) -> Field {
        let vertex = |k: usize, s: usize| {
            let (x, y) = (0.1 * k as f64, -1.0 + 2.0 * s as f64 / strips as f64);
            Vec3::new(x, y + 0.05 * (3.0 * x).sin(), 0.1 * (2.0 * y).cos() * x)
        };
        let mut f = Field::with_capacity(4 * rows * strips);
        for k in 0..rows {
            for s in 0..strips {
                let g = 1.0
                    + 0.3 * (k as f64 * 0.2).sin()
                    + 0.5 * (1.0 - (s as f64 / strips as f64 - 0.5).abs());
                let c = [
                    vertex(k, s),
                    vertex(k, s + 1),
                    vertex(k + 1, s + 1),
                    vertex(k + 1, s),
                ];
                for e in 0..4 {
                    f.push(&c[e], &c[(e + 1) % 4], g, 0.1);
                }
            }
        }
        f
    }

    #[test]
    fn treecode_equals_the_direct_sum_within_its_bound() {
        let field = sheet(60, 40);
        let points: Vec<Vec3> = (0..300)
            .map(|i| {
                let t = i as f64;
                Vec3::new(-0.5 + 0.025 * t, -1.2 + 0.008 * t, 0.3 * (0.1 * t).sin())
            })
            .collect();
        let direct = field.induced(&points, 0.0);
        let scale = direct.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let error = |theta: f64| {
            let fast = Tree::new(field.clone(), theta).induced(&points);
            let err = fast
                .iter()
                .zip(&direct)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            eprintln!("theta {theta}: max error {err:.3e} of max velocity {scale:.3e}");
            err
        };
        let (e1, e2, e3) = (error(0.1), error(0.2), error(0.3));
        // converges like theta^(P + 1) = theta^5 (allowing for the discrete MAC) ...
        assert!(e1 < e2 / 16.0 && e2 < e3 / 4.0, "{e1:e} {e2:e} {e3:e}");
        // ... and is small at the opening angle the simulation uses
        assert!(e1 < 1e-6 * scale, "theta 0.1: {e1:e}");
    }

    /// Points rising from the sheet of [`sheet`] (z 0.02) to 80 m above it.
    fn rising_points() -> Vec<Vec3> {
        (0..400)
            .map(|i| {
                let t = i as f64;
                Vec3::new(
                    -0.5 + 0.02 * t,
                    -1.1 + 0.0055 * t,
                    0.02 * (1.0 + t * t / 40.0),
                )
            })
            .collect()
    }

    /// With cores: near segments are summed with them (a point close to the
    /// sheet sees the cored law, not the plain one), far clusters go by the
    /// plain expansion only beyond the core clause, and the result converges to
    /// the cored direct sum.
    #[test]
    fn cored_treecode_equals_the_cored_direct_sum() {
        let field = sheet(20, 30);
        let k = 0.05;
        let points = rising_points();
        let cored = field.induced(&points, k);
        let plain = field.induced(&points, 0.0);
        let scale = cored.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let max_diff = |a: &[Vec3], b: &[Vec3]| {
            a.iter()
                .zip(b)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max)
        };
        // the core matters here: the plain law is far off near the sheet
        assert!(max_diff(&plain, &cored) > 1e-2 * scale);
        let error = |theta: f64| {
            max_diff(
                &Tree::with_core(field.clone(), theta, k).induced(&points),
                &cored,
            )
        };
        let (e1, e2, e3) = (error(0.1), error(0.2), error(0.3));
        eprintln!("cored: {e1:.3e} {e2:.3e} {e3:.3e} of {scale:.3e}");
        // the expansion is used (not exact) and converges
        assert!(
            e1 > 0.0 && e1 < e2 / 4.0 && e2 < e3 / 4.0,
            "{e1:e} {e2:e} {e3:e}"
        );
        assert!(e1 < 1e-6 * scale && e3 < 1e-2 * scale, "{e1:e} {e3:e}");
    }

    /// With the encounter core: near leaves are summed with 2 q(k eps) - q(2 k
    /// eps) in one pass, far clusters beyond the encounter clause by the plain
    /// expansion, against the cored direct sums combined the same way.
    #[test]
    fn encounter_treecode_equals_the_encounter_direct_sum() {
        let field = sheet(20, 30);
        let k = 0.2;
        let points = rising_points();
        let (one, two) = (field.induced(&points, k), field.induced(&points, 2.0 * k));
        let direct: Vec<Vec3> = one.iter().zip(&two).map(|(a, b)| a * 2.0 - b).collect();
        let plain = field.induced(&points, 0.0);
        let scale = direct.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let diff = |a: &Vec3, b: &Vec3| (a - b).norm();
        let max_diff =
            |a: &[Vec3], b: &[Vec3]| a.iter().zip(b).map(|(a, b)| diff(a, b)).fold(0.0, f64::max);
        // the core matters near the sheet; far from it the combination is the
        // plain law at second order in k eps / r (factor 1 - 6 (k eps / r)^2),
        // where one core differs from it at first order (1 - 2 k eps / r)
        assert!(max_diff(&plain, &direct) > 1e-2 * scale);
        let reach = ENCOUNTER_REACH * k * 0.1;
        let beyond: Vec<usize> = (0..points.len())
            .filter(|&i| points[i].z > 2.0 * reach)
            .collect();
        assert!(beyond.len() > 50);
        for &i in &beyond {
            let (second, first) = (diff(&plain[i], &direct[i]), diff(&plain[i], &one[i]));
            assert!(second < 0.05 * first, "point {i}: {second:e} {first:e}");
        }
        let error = |theta: f64| {
            let tree = Tree::with_encounter_core(field.clone(), theta, k);
            max_diff(&tree.induced(&points), &direct)
        };
        let (e1, e2, e3) = (error(0.1), error(0.2), error(0.3));
        eprintln!("encounter: {e1:.3e} {e2:.3e} {e3:.3e} of {scale:.3e}");
        // the expansion is used (not exact) and converges, down to the floor
        // of the encounter clause (second order: 9e-6 of the largest velocity
        // here, where the encounter core changes the velocity by 4e-2 of it)
        assert!(e1 > 0.0 && e1 <= e2 && e2 < e3, "{e1:e} {e2:e} {e3:e}");
        assert!(e1 < 2e-5 * scale && e3 < 1e-2 * scale, "{e1:e} {e3:e}");
    }

    /// The growing opening angle is the fixed one for target groups within r0 of
    /// the centre, and beyond it stays within the bound of its larger angle.
    #[test]
    fn growing_angle_is_the_fixed_one_near_the_centre() {
        let field = sheet(60, 40);
        let forest = Forest::new(vec![Arc::new(Tree::new(field.clone(), 0.3))]);
        let center = Vec3::new(0.0, 0.0, 0.0);
        let points: Vec<Vec3> = (0..400)
            .map(|i| Vec3::new(-0.5 + 0.02 * i as f64, -0.9 + 0.0045 * i as f64, 0.05))
            .collect();
        let fixed = forest.induced_at_angle(&points, 0.3);
        let growing = forest.induced_growing(&points, 0.3, &center, 1.0, 0.6);
        let direct = field.induced(&points, 0.0);
        let at_06 = forest.induced_at_angle(&points, 0.6);
        let err = |a: &Vec3, b: &Vec3| (a - b).norm();
        // (a group of LANES consecutive points in Morton order spans well under
        // 0.2 here, so a point within 0.8 has its whole group within r0)
        assert!(points.iter().filter(|p| p.norm() < 0.8).count() > 20);
        assert!(points.iter().filter(|p| p.norm() > 1.5).count() > 20);
        for (i, p) in points.iter().enumerate() {
            if p.norm() < 0.8 {
                assert!(err(&growing[i], &fixed[i]) == 0.0, "point {i}");
            }
        }
        let worst = |v: &[Vec3]| {
            v.iter()
                .zip(&direct)
                .map(|(a, b)| err(a, b))
                .fold(0.0, f64::max)
        };
        let (e_fixed, e_growing, e_06) = (worst(&fixed), worst(&growing), worst(&at_06));
        eprintln!(
            "max error: fixed 0.3 {e_fixed:.2e}, growing {e_growing:.2e}, fixed 0.6 {e_06:.2e}"
        );
        assert!(e_growing <= e_06 && e_growing > 0.0);
    }

    /// The vectorised paths (AVX-512 intrinsics, AVX2 and portable builds)
    /// give the same velocities up to rounding.
    #[test]
    fn treecode_paths_agree() {
        let field = sheet(30, 20);
        let points: Vec<Vec3> = (0..101)
            .map(|i| Vec3::new(-0.2 + 0.04 * i as f64, 0.9 - 0.02 * i as f64, 0.1))
            .collect();
        let plain = Tree::new(field.clone(), 0.3);
        let encounter = Tree::with_encounter_core(field, 0.3, 0.05);
        for tree in [plain, encounter] {
            let mut reference = vec![Vec3::zeros(); points.len()];
            tree.induced_on(Isa::Generic, &points, tree.theta, &mut reference);
            let scale = reference.iter().map(|v| v.norm()).fold(0.0, f64::max);
            for isa in Isa::available() {
                let mut v = vec![Vec3::zeros(); points.len()];
                tree.induced_on(isa, &points, tree.theta, &mut v);
                for (a, b) in v.iter().zip(&reference) {
                    assert!((a - b).norm() < 1e-13 * scale, "{isa:?}: {a} vs {b}");
                }
            }
        }
    }

    /// The encounter twin of a plain tree is the tree built from scratch with
    /// the encounter core and that core length: the same velocities, bitwise.
    #[test]
    fn encounter_twin_is_the_tree_built_with_the_core() {
        let field = sheet(14, 10);
        let (eps, k) = (0.07, 2.0);
        let mut cored = field.clone();
        cored.set_eps(eps);
        let built = Tree::with_encounter_core(cored, 0.3, k);
        let twin = Tree::new(field, 0.3).encounter_twin(eps, k);
        let points = rising_points();
        let bits = |v: Vec<Vec3>| v.iter().map(|p| p.map(f64::to_bits)).collect::<Vec<_>>();
        assert_eq!(bits(twin.induced(&points)), bits(built.induced(&points)));
        assert_eq!(format!("{twin:?}"), format!("{built:?}"));
    }

    /// The leaves' moments compiled for each instruction set are bitwise those
    /// of the portable code (the same operations: trees, and so results, do not
    /// depend on the processor's vector width).
    #[test]
    fn leaf_moments_are_the_same_on_every_path() {
        let tree = Tree::new(sheet(12, 10), 0.3);
        let center = Vec3::new(0.3, -0.2, 0.05);
        for range in [0..tree.field.len(), 3..17, 5..6] {
            let reference = tree.moments_of(range.clone(), &center);
            for isa in Isa::available() {
                let m = match isa {
                    #[cfg(target_arch = "x86_64")]
                    // SAFETY: `isa` is among the processor's available paths.
                    Isa::Avx512 => unsafe { tree.moments_avx512(range.clone(), &center) },
                    #[cfg(target_arch = "x86_64")]
                    // SAFETY: as above.
                    Isa::Avx2 => unsafe { tree.moments_avx2(range.clone(), &center) },
                    _ => tree.moments_of(range.clone(), &center),
                };
                let bits = |m: &[[f64; 3]; NM]| m.map(|c| c.map(f64::to_bits));
                assert_eq!(bits(&m), bits(&reference), "{isa:?}");
            }
        }
    }

    /// The leaves' vertex lists hold each end point once, and the direct sum over
    /// a leaf through them is bitwise the per-segment sum, on every path.
    #[test]
    fn leaf_vertex_lists_give_the_per_segment_sum() {
        let tree = Tree::new(sheet(20, 16), 0.3);
        let points: Vec<Vec3> = (0..13)
            .map(|i| Vec3::new(0.15 * i as f64, -0.6 + 0.1 * i as f64, 0.02))
            .collect();
        let mut scratch = Scratch::default();
        for node in tree.nodes.iter().filter(|n| n.children.is_none()) {
            let verts = &tree.verts[node.verts.clone()];
            let key = |p: &Vec3| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()];
            for (i, v) in verts.iter().enumerate() {
                assert!(verts[..i].iter().all(|w| key(w) != key(v)));
            }
            let ends = &tree.ends[node.start..node.end];
            for (j, [a, b]) in (node.start..node.end).zip(ends) {
                assert_eq!(verts[*a as usize], tree.field.a(j));
                assert_eq!(verts[*b as usize], tree.field.b(j));
            }
            assert!(verts.len() < 2 * (node.end - node.start));
            for isa in Isa::available() {
                for p in points.chunks(LANES) {
                    let (px, py, pz) = lanes_of(p);
                    let range = node.start..node.end;
                    let shared = tree.field.lanes_shared(
                        isa,
                        (&px, &py, &pz),
                        None,
                        range.clone(),
                        verts,
                        ends,
                        &mut scratch,
                    );
                    let direct = tree.field.lanes_on(isa, &px, &py, &pz, None, range);
                    assert_eq!(shared, direct, "{isa:?}");
                }
            }
        }
    }

    /// The Morton order is a permutation that puts non-finite points last and
    /// makes groups of LANES compact: on a long sheet listed row by row (like
    /// wake vertices) their balls are smaller than those of consecutive points.
    #[test]
    fn morton_groups_are_compact_patches() {
        let mut points: Vec<Vec3> = (0..40)
            .flat_map(|k| (0..25).map(move |s| Vec3::new(0.1 * k as f64, 0.16 * s as f64, 0.0)))
            .collect();
        points.push(Vec3::new(f64::NAN, 0.0, 0.0));
        let order = morton_order(&points);
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..points.len()).collect::<Vec<_>>());
        assert_eq!(*order.last().unwrap(), points.len() - 1);
        let radius = |g: &[Vec3]| {
            let c = g.iter().sum::<Vec3>() / g.len() as f64;
            g.iter().map(|p| (p - c).norm()).fold(0.0, f64::max)
        };
        let finite = &points[..points.len() - 1];
        let sorted: Vec<Vec3> = order[..finite.len()].iter().map(|&i| points[i]).collect();
        let mean =
            |p: &[Vec3]| p.chunks(LANES).map(radius).sum::<f64>() / p.chunks(LANES).count() as f64;
        assert!(
            mean(&sorted) < 0.6 * mean(finite),
            "{} {}",
            mean(&sorted),
            mean(finite)
        );
    }

    #[test]
    fn treecode_is_independent_of_the_thread_count() {
        let field = sheet(30, 20);
        let points: Vec<Vec3> = (0..97)
            .map(|i| Vec3::new(0.03 * i as f64, 0.2, 0.05))
            .collect();
        let tree = Tree::new(field, 0.4);
        let many = tree.induced(&points);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| tree.induced(&points));
        assert_eq!(many, one);
    }
}

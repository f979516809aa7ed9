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
//! low moments of a wake cluster nearly cancel). [`Tree::induced`] is checked against
//! the direct sum in the tests.
//!
//! The traversal is per group of `LANES` consecutive targets (consecutive wake
//! vertices and load points are neighbours), each target's sum in a fixed order, so
//! results do not depend on the thread count.

use crate::kernel::{lanes_of, Field, LANES};
use crate::Vec3;
use rayon::prelude::*;

/// Expansion order of the moments (|k| <= P).
const P: usize = 4;
/// Segments per leaf.
const LEAF: usize = 24;
/// Number of moments (|k| <= P) and of Taylor coefficients (|k| <= P + 1).
const NM: usize = (P + 1) * (P + 2) * (P + 3) / 6;
const NC: usize = (P + 2) * (P + 3) * (P + 4) / 6;

/// Multi-indices (kx, ky, kz) with |k| <= n in graded order, with a lookup table.
#[derive(Debug, Clone)]
struct Indices {
    list: Vec<[usize; 3]>,
    /// index of (kx, ky, kz) at kx * m^2 + ky * m + kz, m = n + 1 (usize::MAX if |k| > n)
    table: Vec<usize>,
    m: usize,
}

impl Indices {
    fn new(n: usize) -> Indices {
        let m = n + 1;
        let mut list = Vec::new();
        let mut table = vec![usize::MAX; m * m * m];
        for order in 0..=n {
            for kx in (0..=order).rev() {
                for ky in (0..=order - kx).rev() {
                    let kz = order - kx - ky;
                    table[kx * m * m + ky * m + kz] = list.len();
                    list.push([kx, ky, kz]);
                }
            }
        }
        Indices { list, table, m }
    }
    fn at(&self, k: [usize; 3]) -> usize {
        self.table[k[0] * self.m * self.m + k[1] * self.m + k[2]]
    }
}

#[derive(Debug, Clone)]
struct Node {
    start: usize,
    end: usize,
    center: Vec3,
    radius: f64,
    /// Children (index of the first; the second follows its subtree), None for a leaf.
    children: Option<(usize, usize)>,
    /// Moments M^k (x, y, z components) for |k| <= P about `center`.
    moments: Vec<[f64; 3]>,
}

/// Segments sorted into a cluster tree with multipole moments.
#[derive(Debug, Clone)]
pub struct Tree {
    field: Field,
    nodes: Vec<Node>,
    theta: f64,
    moments: Indices,
    /// For coefficient index k: index of k - e_i for i = x, y, z (NC, a zero slot,
    /// where k_i = 0) ...
    minus1: Vec<[usize; 3]>,
    /// ... and of k - 2 e_i.
    minus2: Vec<[usize; 3]>,
    /// (2|k| - 1) / |k| and (|k| - 1) / |k| of coefficient k.
    factors: Vec<(f64, f64)>,
    /// For moment index k: index of k + e_i in the coefficients, and -(k_i + 1).
    plus1: Vec<[(usize, f64); 3]>,
}

impl Tree {
    /// The tree of `field` (segments without core) with opening angle `theta` (< 1).
    pub fn new(field: Field, theta: f64) -> Tree {
        let moments = Indices::new(P);
        let coefficients = Indices::new(P + 1);
        let shift = |k: &[usize; 3], i: usize, by: usize| {
            if k[i] >= by {
                let mut q = *k;
                q[i] -= by;
                coefficients.at(q)
            } else {
                NC
            }
        };
        let factors = coefficients
            .list
            .iter()
            .map(|k| {
                let n = (k[0] + k[1] + k[2]).max(1) as f64;
                ((2.0 * n - 1.0) / n, (n - 1.0) / n)
            })
            .collect();
        let minus1 = coefficients
            .list
            .iter()
            .map(|k| [0, 1, 2].map(|i| shift(k, i, 1)))
            .collect();
        let minus2 = coefficients
            .list
            .iter()
            .map(|k| [0, 1, 2].map(|i| shift(k, i, 2)))
            .collect();
        let plus1 = moments
            .list
            .iter()
            .map(|k| {
                [0, 1, 2].map(|i| {
                    let mut q = *k;
                    q[i] += 1;
                    (coefficients.at(q), -((k[i] + 1) as f64))
                })
            })
            .collect();
        let n = field.len();
        let mut order: Vec<usize> = (0..n).collect();
        let mid: Vec<Vec3> = (0..n).map(|j| (field.a(j) + field.b(j)) * 0.5).collect();
        let mut tree = Tree {
            field: Field::default(),
            nodes: Vec::new(),
            theta,
            moments,
            minus1,
            minus2,
            factors,
            plus1,
        };
        tree.field = field;
        if n > 0 {
            tree.split(&mut order, 0, &mid);
            tree.field = tree.field.permuted(&order);
            tree.finish(0);
        }
        tree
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
            children: None,
            moments: Vec::new(),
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
            order.select_nth_unstable_by(half, |&p, &q| {
                mid[p][axis].total_cmp(&mid[q][axis]).then(p.cmp(&q))
            });
            let (left, right) = order.split_at_mut(half);
            let l = self.split(left, start, mid);
            let r = self.split(right, start + half, mid);
            self.nodes[id].children = Some((l, r));
        }
        id
    }

    /// Centres, radii and moments, leaves from the segments, parents by shifting
    /// their children's moments (M2M).
    fn finish(&mut self, id: usize) {
        let (start, end) = (self.nodes[id].start, self.nodes[id].end);
        if start == end {
            return;
        }
        let mut lo = Vec3::repeat(f64::INFINITY);
        let mut hi = Vec3::repeat(f64::NEG_INFINITY);
        for j in start..end {
            for p in [self.field.a(j), self.field.b(j)] {
                lo = lo.inf(&p);
                hi = hi.sup(&p);
            }
        }
        let center = (lo + hi) * 0.5;
        let radius = (start..end)
            .map(|j| {
                (self.field.a(j) - center)
                    .norm()
                    .max((self.field.b(j) - center).norm())
            })
            .fold(0.0, f64::max);
        let nm = self.moments.list.len();
        let mut m = vec![[0.0; 3]; nm];
        match self.nodes[id].children {
            None => {
                // 3-point Gauss-Legendre on [0, 1]: exact for |k| <= 5.
                let r = 0.5 * (0.6f64).sqrt();
                let gauss = [
                    (0.5 - r, 5.0 / 18.0),
                    (0.5, 4.0 / 9.0),
                    (0.5 + r, 5.0 / 18.0),
                ];
                for j in start..end {
                    let (a, b) = (self.field.a(j), self.field.b(j));
                    let dl = (b - a) * self.field.g(j);
                    for (t, w) in gauss {
                        let s = a + (b - a) * t - center;
                        let pw = powers(&s);
                        for (q, k) in self.moments.list.iter().enumerate() {
                            let mono = w * pw[k[0]][0] * pw[k[1]][1] * pw[k[2]][2];
                            for i in 0..3 {
                                m[q][i] += mono * dl[i];
                            }
                        }
                    }
                }
            }
            Some((l, r)) => {
                self.finish(l);
                self.finish(r);
                for c in [l, r] {
                    let delta = self.nodes[c].center - center;
                    let pw = powers(&delta);
                    for (q, k) in self.moments.list.iter().enumerate() {
                        // (s' + delta)^k = sum_{j <= k} C(k, j) s'^j delta^(k - j)
                        for jx in 0..=k[0] {
                            for jy in 0..=k[1] {
                                for jz in 0..=k[2] {
                                    let f = binomial(k[0], jx)
                                        * binomial(k[1], jy)
                                        * binomial(k[2], jz)
                                        * pw[k[0] - jx][0]
                                        * pw[k[1] - jy][1]
                                        * pw[k[2] - jz][2];
                                    let mc = self.nodes[c].moments[self.moments.at([jx, jy, jz])];
                                    for i in 0..3 {
                                        m[q][i] += f * mc[i];
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
        let node = &mut self.nodes[id];
        node.center = center;
        node.radius = radius;
        node.moments = m;
    }

    pub fn is_empty(&self) -> bool {
        self.field.is_empty()
    }

    /// Velocities induced at `points` (no core), within the bound of the module doc.
    pub fn induced(&self, points: &[Vec3]) -> Vec<Vec3> {
        let mut out = vec![Vec3::zeros(); points.len()];
        if self.is_empty() {
            return out;
        }
        out.par_chunks_mut(4 * LANES)
            .zip(points.par_chunks(4 * LANES))
            .for_each_init(Vec::new, |stack, (o, p)| {
                for (o, p) in o.chunks_mut(LANES).zip(p.chunks(LANES)) {
                    self.group(p, o, stack);
                }
            });
        out
    }

    /// Traversal for up to `LANES` targets together: a cluster far from the group's
    /// bounding ball goes by its expansion at each target, a near leaf by the
    /// vectorised direct sum.
    fn group(&self, p: &[Vec3], out: &mut [Vec3], stack: &mut Vec<usize>) {
        let (px, py, pz) = lanes_of(p);
        let mut lo = p[0];
        let mut hi = p[0];
        for q in p {
            lo = lo.inf(q);
            hi = hi.sup(q);
        }
        let gc = (lo + hi) * 0.5;
        let gr = p.iter().map(|q| (q - gc).norm()).fold(0.0, f64::max);
        let mut acc = [[0.0; LANES]; 3];
        stack.clear();
        stack.push(0);
        while let Some(id) = stack.pop() {
            let node = &self.nodes[id];
            let dist = (gc - node.center).norm() - gr;
            if dist > 0.0 && node.radius < self.theta * dist {
                let v = self.expansion(node, &px, &py, &pz);
                for i in 0..3 {
                    for l in 0..LANES {
                        acc[i][l] += v[i][l];
                    }
                }
            } else if let Some((l, r)) = node.children {
                // right first so that the left subtree is summed first
                stack.push(r);
                stack.push(l);
            } else {
                let v = self.field.lanes(&px, &py, &pz, None, node.start..node.end);
                for i in 0..3 {
                    for l in 0..LANES {
                        acc[i][l] += v[i][l];
                    }
                }
            }
        }
        for (l, o) in out.iter_mut().enumerate() {
            *o = Vec3::new(acc[0][l], acc[1][l], acc[2][l]);
        }
    }

    /// Far-field velocity of `node` at the `LANES` points.
    #[inline]
    fn expansion(
        &self,
        node: &Node,
        px: &[f64; LANES],
        py: &[f64; LANES],
        pz: &[f64; LANES],
    ) -> [[f64; LANES]; 3] {
        // a[NC] stays zero: the slot of the indices k - e_i with k_i = 0
        let mut a = [[0.0; LANES]; NC + 1];
        let mut d = [[0.0; LANES]; 3];
        let mut inv_r2 = [0.0; LANES];
        for l in 0..LANES {
            d[0][l] = px[l] - node.center.x;
            d[1][l] = py[l] - node.center.y;
            d[2][l] = pz[l] - node.center.z;
            let r2 = d[0][l] * d[0][l] + d[1][l] * d[1][l] + d[2][l] * d[2][l];
            inv_r2[l] = 1.0 / r2;
            a[0][l] = 1.0 / r2.sqrt();
        }
        for q in 1..NC {
            let [m0, m1, m2] = self.minus1[q];
            let [n0, n1, n2] = self.minus2[q];
            let (f1, f2) = self.factors[q];
            for l in 0..LANES {
                let s1 = d[0][l] * a[m0][l] + d[1][l] * a[m1][l] + d[2][l] * a[m2][l];
                let s2 = a[n0][l] + a[n1][l] + a[n2][l];
                a[q][l] = (f1 * s1 - f2 * s2) * inv_r2[l];
            }
        }
        let mut u = [[0.0; LANES]; 3];
        for q in 0..NM {
            let [(i0, c0), (i1, c1), (i2, c2)] = self.plus1[q];
            let m = &node.moments[q];
            for l in 0..LANES {
                let (g0, g1, g2) = (c0 * a[i0][l], c1 * a[i1][l], c2 * a[i2][l]);
                u[0][l] += g1 * m[2] - g2 * m[1];
                u[1][l] += g2 * m[0] - g0 * m[2];
                u[2][l] += g0 * m[1] - g1 * m[0];
            }
        }
        u
    }
}

/// s_i^e for e = 0..=P + 1, i = x, y, z.
fn powers(s: &Vec3) -> [[f64; 3]; P + 2] {
    let mut pw = [[1.0; 3]; P + 2];
    for e in 1..P + 2 {
        for i in 0..3 {
            pw[e][i] = pw[e - 1][i] * s[i];
        }
    }
    pw
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |c, i| c * (n - i) as f64 / (i + 1) as f64)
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

//! Biot-Savart kernel of a straight vortex segment with the cut-off and the vortex
//! core of the thesis (3.3.6, Eq. 3.24-3.26).
//!
//! Everything that induces velocity (wing rings, wake rings, Trefftz legs aside) is
//! reduced to lists of [`Segment`]s (indexed as [`Segments`]); [`induced`]
//! evaluates them at a list of points in parallel (rayon), one independent sum per point, so results do
//! not depend on the thread count (bit-identical state continuations).

use crate::Vec3;
use rayon::prelude::*;
use std::collections::HashMap;

/// Distance [m] below which a point counts as lying on a segment's line (or on one
/// of its end points) and the segment induces nothing: the cut-off of 3.3.6.
pub const CUTOFF: f64 = 1e-8;

const FOUR_PI: f64 = 4.0 * std::f64::consts::PI;

/// Velocity induced at `p` by the straight vortex segment `a -> b` of strength
/// `gamma` with core length `core` (= k * eps of Eq. 3.25; 0 gives the plain
/// Biot-Savart law of Eq. 3.24):
/// q = G/(4 pi) (r1 x r2) / (|r1 x r2| + core |r0|)^2 * r0 . (r1/|r1| - r2/|r2|).
/// Zero within [`CUTOFF`] of the segment's line or of its end points.
#[inline]
pub fn segment(p: &Vec3, a: &Vec3, b: &Vec3, gamma: f64, core: f64) -> Vec3 {
    let r0 = b - a;
    let r1 = p - a;
    let r2 = p - b;
    let cross = r1.cross(&r2);
    let cross_norm = cross.norm();
    let r0_norm = r0.norm();
    let n1 = r1.norm();
    let n2 = r2.norm();
    if n1 < CUTOFF || n2 < CUTOFF || cross_norm < CUTOFF * r0_norm || r0_norm == 0.0 {
        return Vec3::zeros();
    }
    let denom = cross_norm + core * r0_norm;
    let scale = gamma / FOUR_PI * r0.dot(&(r1 / n1 - r2 / n2)) / (denom * denom);
    cross * scale
}

/// Velocity induced at `p` by the closed ring `c0 -> c1 -> c2 -> c3 -> c0`.
pub fn ring(p: &Vec3, c: &[Vec3; 4], gamma: f64, core: f64) -> Vec3 {
    segment(p, &c[0], &c[1], gamma, core)
        + segment(p, &c[1], &c[2], gamma, core)
        + segment(p, &c[2], &c[3], gamma, core)
        + segment(p, &c[3], &c[0], gamma, core)
}

/// A vortex segment with its net strength and the length `eps` of Eq. 3.26 of the
/// panel it belongs to (its core is `k * eps` with the k of the evaluating context).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    pub a: Vec3,
    pub b: Vec3,
    pub gamma: f64,
    pub eps: f64,
}

/// Segments in indexed form for fast evaluation: shared vertices are evaluated
/// once per field point (their distance and unit direction), each edge then costs
/// one cross product and one square root.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Segments {
    vertices: Vec<Vec3>,
    edges: Vec<Edge>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Edge {
    a: usize,
    b: usize,
    gamma: f64,
    eps: f64,
    r0: Vec3,
    r0_norm: f64,
}

impl Segments {
    /// Indexed form of `list` (vertices shared where bitwise equal).
    pub fn from_list(list: &[Segment]) -> Segments {
        let mut out = Segments::default();
        let mut index: HashMap<[u64; 3], usize> = HashMap::new();
        let mut vertex = |p: &Vec3, out: &mut Segments| {
            *index.entry(key(p)).or_insert_with(|| {
                out.vertices.push(*p);
                out.vertices.len() - 1
            })
        };
        for s in list {
            let a = vertex(&s.a, &mut out);
            let b = vertex(&s.b, &mut out);
            let r0 = s.b - s.a;
            out.edges.push(Edge {
                a,
                b,
                gamma: s.gamma,
                eps: s.eps,
                r0,
                r0_norm: r0.norm(),
            });
        }
        out
    }

    /// The same segments with every vertex mapped by `f` (a change of frame).
    pub fn map(&self, f: impl Fn(&Vec3) -> Vec3) -> Segments {
        let vertices: Vec<Vec3> = self.vertices.iter().map(f).collect();
        let edges = self
            .edges
            .iter()
            .map(|e| {
                let r0 = vertices[e.b] - vertices[e.a];
                Edge {
                    r0,
                    r0_norm: r0.norm(),
                    ..*e
                }
            })
            .collect();
        Segments { vertices, edges }
    }

    pub fn len(&self) -> usize {
        self.edges.len()
    }

    pub fn is_empty(&self) -> bool {
        self.edges.is_empty()
    }

    /// Velocity induced at `p`, cores `k * eps`; `buf` is scratch space holding,
    /// per vertex, r = p - v and r/|r| (None within the cut-off of the vertex).
    fn at(&self, p: &Vec3, k: f64, buf: &mut Vec<Option<(Vec3, Vec3)>>) -> Vec3 {
        buf.clear();
        buf.extend(self.vertices.iter().map(|v| {
            let r = p - v;
            let n = r.norm();
            (n >= CUTOFF).then(|| (r, r / n))
        }));
        let mut acc = Vec3::zeros();
        for e in &self.edges {
            let (Some((r1, u1)), Some((r2, u2))) = (buf[e.a], buf[e.b]) else {
                continue;
            };
            let cross = r1.cross(&r2);
            let cross_norm = cross.norm();
            if cross_norm < CUTOFF * e.r0_norm || e.r0_norm == 0.0 {
                continue;
            }
            let denom = cross_norm + k * e.eps * e.r0_norm;
            let scale = e.gamma / FOUR_PI * e.r0.dot(&(u1 - u2)) / (denom * denom);
            acc += cross * scale;
        }
        acc
    }
}

/// Velocities induced at all `points` by `segments`, each with core `k * eps`.
/// Bitwise-equal points (e.g. the shared side-segment midpoints of adjacent rings)
/// are evaluated once.
pub fn induced(points: &[Vec3], segments: &Segments, k: f64) -> Vec<Vec3> {
    if segments.is_empty() {
        return vec![Vec3::zeros(); points.len()];
    }
    let mut index: HashMap<[u64; 3], usize> = HashMap::with_capacity(points.len());
    let mut unique = Vec::with_capacity(points.len());
    let slot: Vec<usize> = points
        .iter()
        .map(|p| {
            *index.entry(key(p)).or_insert_with(|| {
                unique.push(*p);
                unique.len() - 1
            })
        })
        .collect();
    let v: Vec<Vec3> = unique
        .par_iter()
        .map_init(Vec::new, |buf, p| segments.at(p, k, buf))
        .collect();
    slot.iter().map(|&i| v[i]).collect()
}
fn key(p: &Vec3) -> [u64; 3] {
    [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]
}

/// Collects ring edges and merges coincident ones (bitwise-equal end points, either
/// direction) into one segment with the net strength, so a shared edge is
/// evaluated once; segments whose net strength is exactly zero are dropped.
#[derive(Debug, Default)]
pub struct SegmentSet {
    segments: Vec<Segment>,
    index: HashMap<([u64; 3], [u64; 3]), usize>,
}

impl SegmentSet {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds the segment `a -> b` of strength `gamma`; the merged core length is the
    /// larger of the two.
    pub fn add(&mut self, a: Vec3, b: Vec3, gamma: f64, eps: f64) {
        let (ka, kb) = (key(&a), key(&b));
        if let Some(&i) = self.index.get(&(ka, kb)) {
            let s = &mut self.segments[i];
            s.gamma += gamma;
            s.eps = s.eps.max(eps);
        } else if let Some(&i) = self.index.get(&(kb, ka)) {
            let s = &mut self.segments[i];
            s.gamma -= gamma;
            s.eps = s.eps.max(eps);
        } else {
            self.index.insert((ka, kb), self.segments.len());
            self.segments.push(Segment { a, b, gamma, eps });
        }
    }

    /// Adds the four edges of the ring `c0 -> c1 -> c2 -> c3 -> c0`.
    pub fn add_ring(&mut self, c: &[Vec3; 4], gamma: f64, eps: f64) {
        for e in 0..4 {
            self.add(c[e], c[(e + 1) % 4], gamma, eps);
        }
    }

    /// The merged segments with non-zero net strength, indexed.
    pub fn finish(self) -> Segments {
        let list: Vec<Segment> = self
            .segments
            .into_iter()
            .filter(|s| s.gamma != 0.0)
            .collect();
        Segments::from_list(&list)
    }
}

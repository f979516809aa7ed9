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

/// Segments in structure-of-arrays form for the vectorised sum ([`Field::induced`]):
/// end points, strength / (4 pi), length and core length `eps` per segment, in the
/// order they were pushed. Zero-length and zero-strength segments are not stored
/// (they induce nothing).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Field {
    ax: Vec<f64>,
    ay: Vec<f64>,
    az: Vec<f64>,
    bx: Vec<f64>,
    by: Vec<f64>,
    bz: Vec<f64>,
    g: Vec<f64>,
    len: Vec<f64>,
    eps: Vec<f64>,
}

/// Target points evaluated together, one per SIMD lane.
pub(crate) const LANES: usize = 4;

impl Field {
    pub fn with_capacity(n: usize) -> Field {
        let v = || Vec::with_capacity(n);
        Field {
            ax: v(),
            ay: v(),
            az: v(),
            bx: v(),
            by: v(),
            bz: v(),
            g: v(),
            len: v(),
            eps: v(),
        }
    }

    /// Adds the segment `a -> b` of strength `gamma` and core length `eps` (its core
    /// is `k * eps` with the k of the evaluation).
    pub fn push(&mut self, a: &Vec3, b: &Vec3, gamma: f64, eps: f64) {
        let len = (b - a).norm();
        if gamma == 0.0 || len == 0.0 {
            return;
        }
        self.ax.push(a.x);
        self.ay.push(a.y);
        self.az.push(a.z);
        self.bx.push(b.x);
        self.by.push(b.y);
        self.bz.push(b.z);
        self.g.push(gamma / FOUR_PI);
        self.len.push(len);
        self.eps.push(eps);
    }

    /// Adds the segment `a -> b` even when its strength or length is zero (keeps
    /// the positions of [`Field::ring_sums`]; a zero-length segment induces nothing
    /// through the cut-off).
    pub fn push_unchecked(&mut self, a: &Vec3, b: &Vec3, gamma: f64, eps: f64) {
        self.ax.push(a.x);
        self.ay.push(a.y);
        self.az.push(a.z);
        self.bx.push(b.x);
        self.by.push(b.y);
        self.bz.push(b.z);
        self.g.push(gamma / FOUR_PI);
        self.len.push((b - a).norm());
        self.eps.push(eps);
    }

    /// For every point, the velocity of each consecutive group of four segments
    /// (a ring pushed edge by edge), without core: `out[i][j]` = ring j at point i.
    pub fn ring_sums(&self, points: &[Vec3]) -> Vec<Vec<Vec3>> {
        let rings = self.len() / 4;
        let mut out = vec![vec![Vec3::zeros(); rings]; points.len()];
        out.par_chunks_mut(LANES)
            .zip(points.par_chunks(LANES))
            .for_each(|(o, p)| {
                let (px, py, pz) = lanes_of(p);
                for j in 0..rings {
                    let v = self.lanes(&px, &py, &pz, None, 4 * j..4 * j + 4);
                    for (l, o) in o.iter_mut().enumerate() {
                        o[j] = Vec3::new(v[0][l], v[1][l], v[2][l]);
                    }
                }
            });
        out
    }

    /// The segments of `segments` with every vertex mapped by `f` (a change of frame).
    pub fn from_segments(segments: &Segments, f: impl Fn(&Vec3) -> Vec3) -> Field {
        let v: Vec<Vec3> = segments.vertices.iter().map(f).collect();
        let mut out = Field::with_capacity(segments.len());
        for e in &segments.edges {
            out.push(&v[e.a], &v[e.b], e.gamma, e.eps);
        }
        out
    }

    pub fn len(&self) -> usize {
        self.g.len()
    }

    pub(crate) fn a(&self, j: usize) -> Vec3 {
        Vec3::new(self.ax[j], self.ay[j], self.az[j])
    }

    pub(crate) fn b(&self, j: usize) -> Vec3 {
        Vec3::new(self.bx[j], self.by[j], self.bz[j])
    }

    /// Strength / (4 pi) of segment j.
    pub(crate) fn g(&self, j: usize) -> f64 {
        self.g[j]
    }

    /// The segments in the order `order` (a permutation of 0..len).
    pub(crate) fn permuted(&self, order: &[usize]) -> Field {
        let p = |v: &Vec<f64>| order.iter().map(|&j| v[j]).collect();
        Field {
            ax: p(&self.ax),
            ay: p(&self.ay),
            az: p(&self.az),
            bx: p(&self.bx),
            by: p(&self.by),
            bz: p(&self.bz),
            g: p(&self.g),
            len: p(&self.len),
            eps: p(&self.eps),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.g.is_empty()
    }

    /// Velocities induced at all `points`, cores `k * eps`: the same law as
    /// [`segment`] (cut-off included), each point's sum over the segments in their
    /// stored order, so the result does not depend on the thread count.
    pub fn induced(&self, points: &[Vec3], k: f64) -> Vec<Vec3> {
        let mut out = vec![Vec3::zeros(); points.len()];
        if self.is_empty() {
            return out;
        }
        let core: Vec<f64> = self
            .len
            .iter()
            .zip(&self.eps)
            .map(|(l, e)| k * e * l)
            .collect();
        out.par_chunks_mut(16 * LANES)
            .zip(points.par_chunks(16 * LANES))
            .for_each(|(o, p)| {
                for (o, p) in o.chunks_mut(LANES).zip(p.chunks(LANES)) {
                    let (px, py, pz) = lanes_of(p);
                    let core = if k == 0.0 { None } else { Some(&core[..]) };
                    let v = self.lanes(&px, &py, &pz, core, 0..self.len());
                    for (l, o) in o.iter_mut().enumerate() {
                        *o = Vec3::new(v[0][l], v[1][l], v[2][l]);
                    }
                }
            });
        out
    }

    /// Sum over the segments `range` at `LANES` points (dispatches to an AVX2 build
    /// of the same code where the processor has it; same operations, same result).
    pub(crate) fn lanes(
        &self,
        px: &[f64; LANES],
        py: &[f64; LANES],
        pz: &[f64; LANES],
        core: Option<&[f64]>,
        range: std::ops::Range<usize>,
    ) -> [[f64; LANES]; 3] {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the processor supports AVX2 (checked just above).
                return unsafe {
                    match core {
                        Some(c) => self.lanes_avx2::<false>(px, py, pz, c, range),
                        None => self.lanes_avx2::<true>(px, py, pz, &[], range),
                    }
                };
            }
        }
        match core {
            Some(c) => self.lanes_generic::<false>(px, py, pz, c, range),
            None => self.lanes_generic::<true>(px, py, pz, &[], range),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn lanes_avx2<const NO_CORE: bool>(
        &self,
        px: &[f64; LANES],
        py: &[f64; LANES],
        pz: &[f64; LANES],
        core: &[f64],
        range: std::ops::Range<usize>,
    ) -> [[f64; LANES]; 3] {
        self.lanes_generic::<NO_CORE>(px, py, pz, core, range)
    }

    #[inline(always)]
    fn lanes_generic<const NO_CORE: bool>(
        &self,
        px: &[f64; LANES],
        py: &[f64; LANES],
        pz: &[f64; LANES],
        core: &[f64],
        range: std::ops::Range<usize>,
    ) -> [[f64; LANES]; 3] {
        let mut acc = [[0.0; LANES]; 3];
        for j in range {
            let (ax, ay, az) = (self.ax[j], self.ay[j], self.az[j]);
            let (bx, by, bz) = (self.bx[j], self.by[j], self.bz[j]);
            let (rx, ry, rz) = (bx - ax, by - ay, bz - az);
            let (g, len) = (self.g[j], self.len[j]);
            let c = if NO_CORE { 0.0 } else { core[j] };
            for l in 0..LANES {
                let (x1, y1, z1) = (px[l] - ax, py[l] - ay, pz[l] - az);
                let (x2, y2, z2) = (px[l] - bx, py[l] - by, pz[l] - bz);
                let cx = y1 * z2 - z1 * y2;
                let cy = z1 * x2 - x1 * z2;
                let cz = x1 * y2 - y1 * x2;
                let c2 = cx * cx + cy * cy + cz * cz;
                let n1 = (x1 * x1 + y1 * y1 + z1 * z1).sqrt();
                let n2 = (x2 * x2 + y2 * y2 + z2 * z2).sqrt();
                let cn = c2.sqrt();
                let d = if NO_CORE { c2 } else { (cn + c) * (cn + c) };
                let t = (rx * x1 + ry * y1 + rz * z1) * n2 - (rx * x2 + ry * y2 + rz * z2) * n1;
                let s = g * t / (n1 * n2 * d);
                let valid = n1 >= CUTOFF && n2 >= CUTOFF && cn >= CUTOFF * len && len > 0.0;
                let s = if valid { s } else { 0.0 };
                acc[0][l] += cx * s;
                acc[1][l] += cy * s;
                acc[2][l] += cz * s;
            }
        }
        acc
    }
}

/// Coordinates of up to `LANES` points, one per lane; unused lanes repeat the
/// first point (their results are dropped).
pub(crate) fn lanes_of(p: &[Vec3]) -> ([f64; LANES], [f64; LANES], [f64; LANES]) {
    let mut px = [p[0].x; LANES];
    let mut py = [p[0].y; LANES];
    let mut pz = [p[0].z; LANES];
    for (l, q) in p.iter().enumerate() {
        px[l] = q.x;
        py[l] = q.y;
        pz[l] = q.z;
    }
    (px, py, pz)
}

/// Induced-velocity sources in one of the two evaluations: the indexed direct sum
/// ([`induced`], the reference) or the vectorised [`Field`].
#[derive(Debug, Clone)]
pub enum Sources {
    Direct(Segments),
    Fast(Field),
    /// Segments without core (k = 0 only) in a treecode.
    Tree(crate::treecode::Tree),
}

impl Sources {
    pub fn is_empty(&self) -> bool {
        match self {
            Sources::Direct(s) => s.is_empty(),
            Sources::Fast(f) => f.is_empty(),
            Sources::Tree(t) => t.is_empty(),
        }
    }

    /// Velocities induced at `points`, cores `k * eps` (a tree ignores `k`: it is
    /// built only for k = 0).
    pub fn induced(&self, points: &[Vec3], k: f64) -> Vec<Vec3> {
        match self {
            Sources::Direct(s) => induced(points, s, k),
            Sources::Fast(f) => f.induced(points, k),
            Sources::Tree(t) => t.induced(points),
        }
    }
}

//! Biot-Savart kernel of a straight vortex segment with the cut-off and the vortex
//! core of the thesis (3.3.6, Eq. 3.24-3.26).
//!
//! Everything that induces velocity (wing rings, wake rings, Trefftz legs aside) is
//! reduced to lists of [`Segment`]s (indexed as [`Segments`]); [`induced`]
//! evaluates them at a list of points in parallel (rayon), one independent sum per point, so results do
//! not depend on the thread count (bit-identical state continuations).

use crate::maths::Vec3;
use rayon::prelude::*;
use rustc_hash::FxHashMap as HashMap;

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
    match Geometry::of(p, a, b) {
        Some(g) => g.law(gamma, core),
        None => Vec3::zeros(),
    }
}

/// What the encounter core of 3.3.6 changes in the velocity of the unit-strength
/// segment `a -> b` at `p`: 2 q(core) - q(2 core) - q(0) of [`segment`]'s law,
/// bitwise the three calls of [`segment`] combined so (the geometry, its roots
/// and the cut-off are computed once and shared).
#[inline]
pub fn encounter_change(p: &Vec3, a: &Vec3, b: &Vec3, core: f64) -> Vec3 {
    match Geometry::of(p, a, b) {
        Some(g) => g.law(2.0, core) - g.law(1.0, 2.0 * core) - g.law(1.0, 0.0),
        None => Vec3::zeros(),
    }
}

/// The geometry of [`segment`]'s law for one segment and point: r1 x r2, its
/// length, |r0| and r0 . (r1/|r1| - r2/|r2|).
struct Geometry {
    cross: Vec3,
    cross_norm: f64,
    r0_norm: f64,
    t: f64,
}

impl Geometry {
    /// None within [`CUTOFF`] of the segment's line or of its end points.
    #[inline]
    fn of(p: &Vec3, a: &Vec3, b: &Vec3) -> Option<Geometry> {
        let r0 = b - a;
        let r1 = p - a;
        let r2 = p - b;
        let cross = r1.cross(&r2);
        let cross_norm = cross.norm();
        let r0_norm = r0.norm();
        let n1 = r1.norm();
        let n2 = r2.norm();
        if n1 < CUTOFF || n2 < CUTOFF || cross_norm < CUTOFF * r0_norm || r0_norm == 0.0 {
            return None;
        }
        let t = r0.dot(&(r1 / n1 - r2 / n2));
        Some(Geometry {
            cross,
            cross_norm,
            r0_norm,
            t,
        })
    }

    /// The velocity of strength `gamma` with the core term `core`.
    #[inline]
    fn law(&self, gamma: f64, core: f64) -> Vec3 {
        let denom = self.cross_norm + core * self.r0_norm;
        self.cross * (gamma / FOUR_PI * self.t / (denom * denom))
    }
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
        let mut index: HashMap<[u64; 3], usize> = HashMap::default();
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
    let mut index: HashMap<[u64; 3], usize> =
        HashMap::with_capacity_and_hasher(points.len(), Default::default());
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
/// (they induce nothing). Built from indexed [`Segments`], it keeps their shared
/// vertices too ([`Field::lanes_shared`]).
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
    /// The distinct end points and, per segment, the indices of its end points
    /// among them (from [`Field::from_segments`]; None once segments are pushed).
    shared: Option<(Vec<Vec3>, Vec<[u32; 2]>)>,
}

/// Target points evaluated together, one per SIMD lane (one AVX-512 register of
/// f64; two AVX2 registers).
pub(crate) const LANES: usize = 8;

/// Instruction set of the vectorised sums, detected at run time: every path
/// evaluates the same law with the same cut-off and sums each point's segments in
/// their stored order; they differ only in the rounding of the last bits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Isa {
    /// AVX-512F: square roots and the division by reciprocal (square-root)
    /// estimates refined by two Newton-Raphson steps ([`Field::lanes_avx512`]).
    Avx512,
    /// The portable code compiled for AVX2 and FMA, its sums of products fused
    /// ([`madd`]).
    Avx2,
    /// The portable code for the baseline target.
    Generic,
}

impl Isa {
    /// The fastest path the processor supports.
    pub(crate) fn detect() -> Isa {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                return Isa::Avx512;
            }
            if std::arch::is_x86_feature_detected!("avx2")
                && std::arch::is_x86_feature_detected!("fma")
            {
                return Isa::Avx2;
            }
        }
        Isa::Generic
    }

    /// Whether this processor can run the path.
    pub(crate) fn supported(self) -> bool {
        match self {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
            }
            #[cfg(not(target_arch = "x86_64"))]
            Isa::Avx512 | Isa::Avx2 => false,
            Isa::Generic => true,
        }
    }

    /// The paths this processor can run (for the tests that compare them).
    #[cfg(test)]
    pub(crate) fn available() -> Vec<Isa> {
        [Isa::Avx512, Isa::Avx2, Isa::Generic]
            .into_iter()
            .filter(|i| i.supported())
            .collect()
    }
}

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
            shared: None,
        }
    }

    /// Adds the segment `a -> b` of strength `gamma` and core length `eps` (its core
    /// is `k * eps` with the k of the evaluation).
    pub fn push(&mut self, a: &Vec3, b: &Vec3, gamma: f64, eps: f64) {
        let len = (b - a).norm();
        if gamma == 0.0 || len == 0.0 {
            return;
        }
        self.shared = None;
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
        self.shared = None;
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

    /// Every per-segment column, in one fixed order (what [`Field::chain`],
    /// [`Field::same_bits`] and [`Field::permuted`] go through).
    fn columns(&self) -> [&Vec<f64>; 9] {
        [
            &self.ax, &self.ay, &self.az, &self.bx, &self.by, &self.bz, &self.g, &self.len,
            &self.eps,
        ]
    }

    /// [`Field::columns`], writable.
    fn columns_mut(&mut self) -> [&mut Vec<f64>; 9] {
        [
            &mut self.ax,
            &mut self.ay,
            &mut self.az,
            &mut self.bx,
            &mut self.by,
            &mut self.bz,
            &mut self.g,
            &mut self.len,
            &mut self.eps,
        ]
    }

    /// The segments of `self` followed by those of `other`.
    pub fn chain(mut self, other: &Field) -> Field {
        for (v, w) in self.columns_mut().into_iter().zip(other.columns()) {
            v.extend_from_slice(w);
        }
        self.shared = None;
        self
    }

    /// The segments of `segments` with every vertex mapped by `f` (a change of frame).
    pub fn from_segments(segments: &Segments, f: impl Fn(&Vec3) -> Vec3) -> Field {
        let v: Vec<Vec3> = segments.vertices.iter().map(f).collect();
        let mut out = Field::with_capacity(segments.len());
        let mut ends = Vec::with_capacity(segments.len());
        for e in &segments.edges {
            let n = out.len();
            out.push(&v[e.a], &v[e.b], e.gamma, e.eps);
            if out.len() > n {
                ends.push([e.a as u32, e.b as u32]);
            }
        }
        if u32::try_from(v.len()).is_ok() {
            out.shared = Some((v, ends));
        }
        out
    }

    pub fn len(&self) -> usize {
        self.g.len()
    }

    /// Whether `other` holds the same segments bit for bit (so that anything
    /// computed from one holds for the other exactly, signed zeros included).
    pub fn same_bits(&self, other: &Field) -> bool {
        self.columns().iter().zip(other.columns()).all(|(a, b)| {
            a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
        })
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

    /// Core length `eps` of segment j (its core is `k * eps`).
    pub(crate) fn eps(&self, j: usize) -> f64 {
        self.eps[j]
    }

    /// Sets every segment's core length to `eps`.
    pub fn set_eps(&mut self, eps: f64) {
        self.eps.iter_mut().for_each(|e| *e = eps);
    }

    /// Per segment the core term `k * eps * len` of the kernel (Eq. 3.25).
    pub(crate) fn cores(&self, k: f64) -> Vec<f64> {
        self.len
            .iter()
            .zip(&self.eps)
            .map(|(l, e)| k * e * l)
            .collect()
    }

    /// The segments in the order `order` (a permutation of 0..len).
    pub(crate) fn permuted(&self, order: &[usize]) -> Field {
        let mut out = Field::default();
        for (o, v) in out.columns_mut().into_iter().zip(self.columns()) {
            *o = order.iter().map(|&j| v[j]).collect();
        }
        out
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
        let core = self.cores(k);
        let isa = Isa::detect();
        let core = if k == 0.0 { None } else { Some(&core[..]) };
        out.par_chunks_mut(16 * LANES)
            .zip(points.par_chunks(16 * LANES))
            .for_each_init(Scratch::default, |scratch, (o, p)| {
                for (o, p) in o.chunks_mut(LANES).zip(p.chunks(LANES)) {
                    let (px, py, pz) = lanes_of(p);
                    let v = match &self.shared {
                        Some((verts, ends)) => self.lanes_shared(
                            isa,
                            (&px, &py, &pz),
                            core,
                            0..self.len(),
                            verts,
                            ends,
                            scratch,
                        ),
                        None => self.lanes_on(isa, &px, &py, &pz, core, 0..self.len()),
                    };
                    for (l, o) in o.iter_mut().enumerate() {
                        *o = Vec3::new(v[0][l], v[1][l], v[2][l]);
                    }
                }
            });
        out
    }

    /// Sum over the segments `range` at `LANES` points, on the fastest path the
    /// processor has ([`Isa::detect`]); `core` (per segment, `k * eps * len`) is
    /// None for segments without core.
    pub(crate) fn lanes(
        &self,
        px: &[f64; LANES],
        py: &[f64; LANES],
        pz: &[f64; LANES],
        core: Option<&[f64]>,
        range: std::ops::Range<usize>,
    ) -> [[f64; LANES]; 3] {
        self.lanes_on(Isa::detect(), px, py, pz, core, range)
    }

    /// [`Field::lanes`] on the path `isa`, which the processor must support
    /// (panics otherwise).
    pub(crate) fn lanes_on(
        &self,
        isa: Isa,
        px: &[f64; LANES],
        py: &[f64; LANES],
        pz: &[f64; LANES],
        core: Option<&[f64]>,
        range: std::ops::Range<usize>,
    ) -> [[f64; LANES]; 3] {
        assert!(range.end <= self.len() && core.is_none_or(|c| c.len() >= range.end));
        match isa {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => {
                assert!(isa.supported());
                // SAFETY: the processor supports AVX-512F (asserted just above).
                unsafe {
                    match core {
                        Some(c) => self.lanes_avx512::<CORED>(px, py, pz, c, range),
                        None => self.lanes_avx512::<PLAIN>(px, py, pz, &[], range),
                    }
                }
            }
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => {
                assert!(isa.supported());
                // SAFETY: the processor supports AVX2 (asserted just above).
                unsafe {
                    match core {
                        Some(c) => self.lanes_avx2::<false>(px, py, pz, c, range),
                        None => self.lanes_avx2::<true>(px, py, pz, &[], range),
                    }
                }
            }
            _ => match core {
                Some(c) => self.lanes_generic::<false, false>(px, py, pz, c, range),
                None => self.lanes_generic::<true, false>(px, py, pz, &[], range),
            },
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn lanes_avx2<const NO_CORE: bool>(
        &self,
        px: &[f64; LANES],
        py: &[f64; LANES],
        pz: &[f64; LANES],
        core: &[f64],
        range: std::ops::Range<usize>,
    ) -> [[f64; LANES]; 3] {
        self.lanes_generic::<NO_CORE, true>(px, py, pz, core, range)
    }

    /// The portable sum: per segment-point pair two square roots and one division
    /// (a third square root with core). The cut-off tests compare squares
    /// (|r1|^2 >= CUTOFF^2, |r1 x r2|^2 >= (CUTOFF |r0|)^2), so no root is taken
    /// only for them. With `FMA` the sums of products are fused ([`madd`]),
    /// the cross product and t are not (as on the AVX-512 path).
    #[inline(always)]
    fn lanes_generic<const NO_CORE: bool, const FMA: bool>(
        &self,
        px: &[f64; LANES],
        py: &[f64; LANES],
        pz: &[f64; LANES],
        core: &[f64],
        range: std::ops::Range<usize>,
    ) -> [[f64; LANES]; 3] {
        let mut acc = [[0.0; LANES]; 3];
        const CUT2: f64 = CUTOFF * CUTOFF;
        for j in range {
            let (ax, ay, az) = (self.ax[j], self.ay[j], self.az[j]);
            let (bx, by, bz) = (self.bx[j], self.by[j], self.bz[j]);
            let (rx, ry, rz) = (bx - ax, by - ay, bz - az);
            let (g, len) = (self.g[j], self.len[j]);
            if len.is_nan() || len <= 0.0 {
                continue;
            }
            let cut_cross = CUT2 * (len * len);
            let c = if NO_CORE { 0.0 } else { core[j] };
            for l in 0..LANES {
                let (x1, y1, z1) = (px[l] - ax, py[l] - ay, pz[l] - az);
                let (x2, y2, z2) = (px[l] - bx, py[l] - by, pz[l] - bz);
                let cx = y1 * z2 - z1 * y2;
                let cy = z1 * x2 - x1 * z2;
                let cz = x1 * y2 - y1 * x2;
                let c2 = madd::<FMA>(cz, cz, madd::<FMA>(cy, cy, cx * cx));
                let q1 = madd::<FMA>(z1, z1, madd::<FMA>(y1, y1, x1 * x1));
                let q2 = madd::<FMA>(z2, z2, madd::<FMA>(y2, y2, x2 * x2));
                let (n1, n2) = (q1.sqrt(), q2.sqrt());
                let d = if NO_CORE {
                    c2
                } else {
                    let cn = c2.sqrt();
                    (cn + c) * (cn + c)
                };
                let t1 = madd::<FMA>(rz, z1, madd::<FMA>(ry, y1, rx * x1));
                let t2 = madd::<FMA>(rz, z2, madd::<FMA>(ry, y2, rx * x2));
                let t = t1 * n2 - t2 * n1;
                let s = g * t / (n1 * n2 * d);
                let valid = q1 >= CUT2 && q2 >= CUT2 && c2 >= cut_cross;
                let s = if valid { s } else { 0.0 };
                acc[0][l] = madd::<FMA>(cx, s, acc[0][l]);
                acc[1][l] = madd::<FMA>(cy, s, acc[1][l]);
                acc[2][l] = madd::<FMA>(cz, s, acc[2][l]);
            }
        }
        acc
    }

    /// The AVX-512 sum, one target per lane: the same law, cut-off and segment
    /// order as [`Field::lanes_generic`], with 1/|r1|, 1/|r2| (and |r1 x r2| =
    /// c2/sqrt(c2) with core) from `vrsqrt14pd` and the division from `vrcp14pd`,
    /// each estimate (relative error < 2^-14) refined by two Newton-Raphson steps
    /// to about one ulp ([`rsqrt_nr`], [`rcp_nr`]); the square-root and divide
    /// units are the bottleneck of the portable code. The cross product is formed
    /// without fused multiply-adds, rounded exactly like [`segment`]'s, so the
    /// ill-conditioned part of the law (points near a segment's line) agrees
    /// bitwise; the rest is well-conditioned.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn lanes_avx512<const LAW: u8>(
        &self,
        px: &[f64; LANES],
        py: &[f64; LANES],
        pz: &[f64; LANES],
        core: &[f64],
        range: std::ops::Range<usize>,
    ) -> [[f64; LANES]; 3] {
        let p = Targets512::new(px, py, pz);
        let mut u = Sum512::new();
        for j in range {
            let (a, b) = (self.a(j), self.b(j));
            let c = if LAW == PLAIN { 0.0 } else { core[j] };
            // SAFETY: this function runs only where the processor has AVX-512F.
            unsafe { u.add::<LAW>(&p.rel(&a), &p.rel(&b), self, j, (c, 0.0)) };
        }
        u.finish()
    }

    /// [`Field::lanes_on`] for segments `range` whose end points are
    /// `verts[ends[j - range.start]]` (bitwise equal to the stored ones): on the
    /// AVX-512 path each vertex's distance and 1/|r| are evaluated once per
    /// target group (a lattice has about half as many vertices as segments),
    /// and on the portable paths each vertex's distance and |r|
    /// ([`Field::lanes_shared_portable`]): bitwise the same result as
    /// [`Field::lanes_on`] on every path. `scratch` is reused between calls.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn lanes_shared(
        &self,
        isa: Isa,
        p: (&[f64; LANES], &[f64; LANES], &[f64; LANES]),
        core: Option<&[f64]>,
        range: std::ops::Range<usize>,
        verts: &[Vec3],
        ends: &[[u32; 2]],
        scratch: &mut Scratch,
    ) -> [[f64; LANES]; 3] {
        assert!(range.end <= self.len() && ends.len() == range.len());
        assert!(core.is_none_or(|c| c.len() >= range.end));
        #[cfg(target_arch = "x86_64")]
        if isa == Isa::Avx512 {
            assert!(isa.supported());
            // SAFETY: the processor supports AVX-512F (asserted just above).
            return unsafe {
                match core {
                    Some(c) => {
                        self.lanes_shared_avx512::<CORED>(p, (c, &[]), range, verts, ends, scratch)
                    }
                    None => self.lanes_shared_avx512::<PLAIN>(
                        p,
                        (&[], &[]),
                        range,
                        verts,
                        ends,
                        scratch,
                    ),
                }
            };
        }
        match core {
            Some(c) => {
                self.lanes_shared_portable::<CORED>(isa, p, (c, &[]), range, verts, ends, scratch)
            }
            None => {
                self.lanes_shared_portable::<PLAIN>(isa, p, (&[], &[]), range, verts, ends, scratch)
            }
        }
    }

    /// [`Field::lanes_shared`] with the encounter core of 3.3.6, 2 q(c) - q(c2)
    /// of Eq. 3.25 with the core terms `core` (k eps len) and `core2` (2 k eps
    /// len) per segment, in one pass (the two laws share all but the
    /// denominator); on the portable paths the two sums are kept apart and
    /// combined at the end, bitwise as two sums of [`Field::lanes_on`].
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn lanes_shared_encounter(
        &self,
        isa: Isa,
        p: (&[f64; LANES], &[f64; LANES], &[f64; LANES]),
        (core, core2): (&[f64], &[f64]),
        range: std::ops::Range<usize>,
        verts: &[Vec3],
        ends: &[[u32; 2]],
        scratch: &mut Scratch,
    ) -> [[f64; LANES]; 3] {
        assert!(range.end <= self.len() && ends.len() == range.len());
        assert!(core.len() >= range.end && core2.len() >= range.end);
        #[cfg(target_arch = "x86_64")]
        if isa == Isa::Avx512 {
            assert!(isa.supported());
            // SAFETY: the processor supports AVX-512F (asserted just above).
            return unsafe {
                self.lanes_shared_avx512::<ENCOUNTER>(p, (core, core2), range, verts, ends, scratch)
            };
        }
        let cores = (core, core2);
        self.lanes_shared_portable::<ENCOUNTER>(isa, p, cores, range, verts, ends, scratch)
    }

    /// [`Field::lanes_shared`] (and [`Field::lanes_shared_encounter`]) on the
    /// portable paths (`isa` Avx2 or Generic): each vertex's r = p - v, |r|^2 and
    /// |r| once per target group, then per segment exactly the arithmetic of
    /// [`Field::lanes_generic`], so the result is bitwise that of
    /// [`Field::lanes_on`] on the same path;
    /// `LAW` PLAIN (`cores` unused), CORED (the core q(c) of `cores.0`) or
    /// ENCOUNTER (`cores` both): then the two laws share the geometry and |r1 x r2|, and their sums,
    /// kept apart, give 2 q(c) - q(c2) at the end, bitwise the two sums of
    /// [`Field::lanes_on`] combined.
    #[allow(clippy::too_many_arguments)]
    fn lanes_shared_portable<const LAW: u8>(
        &self,
        isa: Isa,
        p: (&[f64; LANES], &[f64; LANES], &[f64; LANES]),
        cores: (&[f64], &[f64]),
        range: std::ops::Range<usize>,
        verts: &[Vec3],
        ends: &[[u32; 2]],
        scratch: &mut Scratch,
    ) -> [[f64; LANES]; 3] {
        let rel = &mut scratch.rel8;
        match isa {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => {
                assert!(isa.supported());
                // SAFETY: the processor supports AVX2 (asserted just above).
                unsafe { self.shared_avx2::<LAW>(p, cores, range, verts, ends, rel) }
            }
            _ => self.shared_generic::<LAW, false>(p, cores, range, verts, ends, rel),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn shared_avx2<const LAW: u8>(
        &self,
        p: (&[f64; LANES], &[f64; LANES], &[f64; LANES]),
        cores: (&[f64], &[f64]),
        range: std::ops::Range<usize>,
        verts: &[Vec3],
        ends: &[[u32; 2]],
        rel: &mut Vec<Rel8>,
    ) -> [[f64; LANES]; 3] {
        self.shared_generic::<LAW, true>(p, cores, range, verts, ends, rel)
    }

    /// The body of [`Field::lanes_shared_portable`] (lane loops over indices:
    /// the compiler vectorises them).
    #[inline(always)]
    #[allow(clippy::needless_range_loop)]
    fn shared_generic<const LAW: u8, const FMA: bool>(
        &self,
        (px, py, pz): (&[f64; LANES], &[f64; LANES], &[f64; LANES]),
        (core, core2): (&[f64], &[f64]),
        range: std::ops::Range<usize>,
        verts: &[Vec3],
        ends: &[[u32; 2]],
        rel: &mut Vec<Rel8>,
    ) -> [[f64; LANES]; 3] {
        rel.clear();
        for v in verts {
            let mut r = Rel8::default();
            for l in 0..LANES {
                let (x, y, z) = (px[l] - v.x, py[l] - v.y, pz[l] - v.z);
                let q = madd::<FMA>(z, z, madd::<FMA>(y, y, x * x));
                (r.x[l], r.y[l], r.z[l], r.q[l], r.n[l]) = (x, y, z, q, q.sqrt());
            }
            rel.push(r);
        }
        let mut acc = [[0.0; LANES]; 3];
        const CUT2: f64 = CUTOFF * CUTOFF;
        for (j, [a, b]) in range.zip(ends) {
            let (r1, r2) = (&rel[*a as usize], &rel[*b as usize]);
            let (rx, ry, rz) = (
                self.bx[j] - self.ax[j],
                self.by[j] - self.ay[j],
                self.bz[j] - self.az[j],
            );
            let (g, len) = (self.g[j], self.len[j]);
            if len.is_nan() || len <= 0.0 {
                continue;
            }
            let cut_cross = CUT2 * (len * len);
            let (c, c2nd) = match LAW {
                PLAIN => (0.0, 0.0),
                CORED => (core[j], 0.0),
                _ => (core[j], core2[j]),
            };
            for l in 0..LANES {
                let (x1, y1, z1) = (r1.x[l], r1.y[l], r1.z[l]);
                let (x2, y2, z2) = (r2.x[l], r2.y[l], r2.z[l]);
                let cx = y1 * z2 - z1 * y2;
                let cy = z1 * x2 - x1 * z2;
                let cz = x1 * y2 - y1 * x2;
                let c2 = madd::<FMA>(cz, cz, madd::<FMA>(cy, cy, cx * cx));
                let (q1, q2) = (r1.q[l], r2.q[l]);
                let (n1, n2) = (r1.n[l], r2.n[l]);
                let t1 = madd::<FMA>(rz, z1, madd::<FMA>(ry, y1, rx * x1));
                let t2 = madd::<FMA>(rz, z2, madd::<FMA>(ry, y2, rx * x2));
                let t = t1 * n2 - t2 * n1;
                let valid = q1 >= CUT2 && q2 >= CUT2 && c2 >= cut_cross;
                let (d, d2) = if LAW == PLAIN {
                    (c2, 0.0)
                } else {
                    let cn = c2.sqrt();
                    ((cn + c) * (cn + c), (cn + c2nd) * (cn + c2nd))
                };
                let s = if LAW == ENCOUNTER {
                    // 2 / d - 1 / d2 with one division
                    g * t * (2.0 * d2 - d) / ((n1 * n2) * (d * d2))
                } else {
                    g * t / (n1 * n2 * d)
                };
                let s = if valid { s } else { 0.0 };
                acc[0][l] = madd::<FMA>(cx, s, acc[0][l]);
                acc[1][l] = madd::<FMA>(cy, s, acc[1][l]);
                acc[2][l] = madd::<FMA>(cz, s, acc[2][l]);
            }
        }
        acc
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn lanes_shared_avx512<const LAW: u8>(
        &self,
        (px, py, pz): (&[f64; LANES], &[f64; LANES], &[f64; LANES]),
        (core, core2): (&[f64], &[f64]),
        range: std::ops::Range<usize>,
        verts: &[Vec3],
        ends: &[[u32; 2]],
        scratch: &mut Scratch,
    ) -> [[f64; LANES]; 3] {
        let p = Targets512::new(px, py, pz);
        let rel = &mut scratch.rel;
        if rel.len() < verts.len() {
            rel.resize(verts.len(), p.rel(&Vec3::zeros()));
        }
        for (r, v) in rel.iter_mut().zip(verts) {
            *r = p.rel(v);
        }
        let mut u = Sum512::new();
        for (j, [a, b]) in range.zip(ends) {
            let c = match LAW {
                PLAIN => (0.0, 0.0),
                CORED => (core[j], 0.0),
                _ => (core[j], core2[j]),
            };
            // SAFETY: this function runs only where the processor has AVX-512F.
            unsafe { u.add::<LAW>(&rel[*a as usize], &rel[*b as usize], self, j, c) };
        }
        u.finish()
    }
}

/// The laws of the sums over shared vertices (their const parameter): the plain
/// law (Eq. 3.24), the cored one (Eq. 3.25) and the encounter core
/// 2 q(c) - q(c2) (3.3.6).
const PLAIN: u8 = 0;
const CORED: u8 = 1;
const ENCOUNTER: u8 = 2;

/// Per-thread scratch space of [`Field::lanes_shared`].
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    #[cfg(target_arch = "x86_64")]
    rel: Vec<Rel512>,
    rel8: Vec<Rel8>,
}

/// A vertex v seen from `LANES` targets on the portable paths: r = p - v, |r|^2
/// and |r| per lane ([`Field::lanes_shared_portable`]).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Rel8 {
    x: [f64; LANES],
    y: [f64; LANES],
    z: [f64; LANES],
    q: [f64; LANES],
    n: [f64; LANES],
}

/// `LANES` target points in AVX-512 registers.
#[cfg(target_arch = "x86_64")]
struct Targets512 {
    x: std::arch::x86_64::__m512d,
    y: std::arch::x86_64::__m512d,
    z: std::arch::x86_64::__m512d,
}

/// A vertex v seen from the targets: r = p - v, |r|^2 and 1/|r| per lane.
#[cfg(target_arch = "x86_64")]
#[derive(Debug, Clone, Copy)]
struct Rel512 {
    x: std::arch::x86_64::__m512d,
    y: std::arch::x86_64::__m512d,
    z: std::arch::x86_64::__m512d,
    q: std::arch::x86_64::__m512d,
    inv: std::arch::x86_64::__m512d,
}

#[cfg(target_arch = "x86_64")]
impl Targets512 {
    #[target_feature(enable = "avx512f")]
    #[inline]
    fn new(px: &[f64; LANES], py: &[f64; LANES], pz: &[f64; LANES]) -> Targets512 {
        use std::arch::x86_64::*;
        // SAFETY: each array holds LANES = 8 f64, exactly one unaligned 512-bit load.
        unsafe {
            Targets512 {
                x: _mm512_loadu_pd(px.as_ptr()),
                y: _mm512_loadu_pd(py.as_ptr()),
                z: _mm512_loadu_pd(pz.as_ptr()),
            }
        }
    }

    #[target_feature(enable = "avx512f")]
    #[inline]
    fn rel(&self, v: &Vec3) -> Rel512 {
        use std::arch::x86_64::*;
        let x = _mm512_sub_pd(self.x, _mm512_set1_pd(v.x));
        let y = _mm512_sub_pd(self.y, _mm512_set1_pd(v.y));
        let z = _mm512_sub_pd(self.z, _mm512_set1_pd(v.z));
        let q = _mm512_fmadd_pd(z, z, _mm512_fmadd_pd(y, y, _mm512_mul_pd(x, x)));
        Rel512 {
            x,
            y,
            z,
            q,
            inv: rsqrt_nr(q),
        }
    }
}

/// The velocity sums of the AVX-512 path, one target per lane.
#[cfg(target_arch = "x86_64")]
struct Sum512([std::arch::x86_64::__m512d; 3]);

#[cfg(target_arch = "x86_64")]
impl Sum512 {
    #[target_feature(enable = "avx512f")]
    #[inline]
    fn new() -> Sum512 {
        use std::arch::x86_64::*;
        Sum512([_mm512_setzero_pd(); 3])
    }

    /// Adds segment j of `f` by the law `LAW` with the core terms `core` (k eps
    /// len; unused by PLAIN) and, for ENCOUNTER, `core2` (2 k eps len), `r1`,
    /// `r2` its end points seen from the targets. Always inlined into the
    /// AVX-512 loops (a call would pass the registers through memory).
    ///
    /// # Safety
    /// The processor must support AVX-512F.
    #[inline(always)]
    unsafe fn add<const LAW: u8>(
        &mut self,
        r1: &Rel512,
        r2: &Rel512,
        f: &Field,
        j: usize,
        (core, core2): (f64, f64),
    ) {
        use std::arch::x86_64::*;
        let len = f.len[j];
        if len.is_nan() || len <= 0.0 {
            return;
        }
        const CUT2: f64 = CUTOFF * CUTOFF;
        let cut2 = _mm512_set1_pd(CUT2);
        let (x1, y1, z1) = (r1.x, r1.y, r1.z);
        let (x2, y2, z2) = (r2.x, r2.y, r2.z);
        let cx = _mm512_sub_pd(_mm512_mul_pd(y1, z2), _mm512_mul_pd(z1, y2));
        let cy = _mm512_sub_pd(_mm512_mul_pd(z1, x2), _mm512_mul_pd(x1, z2));
        let cz = _mm512_sub_pd(_mm512_mul_pd(x1, y2), _mm512_mul_pd(y1, x2));
        let c2 = _mm512_fmadd_pd(cz, cz, _mm512_fmadd_pd(cy, cy, _mm512_mul_pd(cx, cx)));
        let valid = _mm512_cmp_pd_mask::<_CMP_GE_OQ>(r1.q, cut2)
            & _mm512_cmp_pd_mask::<_CMP_GE_OQ>(r2.q, cut2)
            & _mm512_cmp_pd_mask::<_CMP_GE_OQ>(c2, _mm512_set1_pd(CUT2 * (len * len)));
        let rx = _mm512_set1_pd(f.bx[j] - f.ax[j]);
        let ry = _mm512_set1_pd(f.by[j] - f.ay[j]);
        let rz = _mm512_set1_pd(f.bz[j] - f.az[j]);
        let t1 = _mm512_fmadd_pd(rz, z1, _mm512_fmadd_pd(ry, y1, _mm512_mul_pd(rx, x1)));
        let t2 = _mm512_fmadd_pd(rz, z2, _mm512_fmadd_pd(ry, y2, _mm512_mul_pd(rx, x2)));
        // two rounded products, not a fused one: reversing the segment (a <-> b)
        // then negates t exactly, as in the portable code, so a shared edge of two
        // rings cancels like the merged segment
        let t = _mm512_sub_pd(_mm512_mul_pd(t1, r1.inv), _mm512_mul_pd(t2, r2.inv));
        let inv = if LAW == PLAIN {
            rcp_nr(c2)
        } else {
            let cn = _mm512_mul_pd(c2, rsqrt_nr(c2));
            let d = _mm512_add_pd(cn, _mm512_set1_pd(core));
            let inv = rcp_nr(_mm512_mul_pd(d, d));
            if LAW == ENCOUNTER {
                // 2 / (cn + c)^2 - 1 / (cn + c2)^2: both cores from one geometry
                let d2 = _mm512_add_pd(cn, _mm512_set1_pd(core2));
                let inv2 = rcp_nr(_mm512_mul_pd(d2, d2));
                _mm512_fmsub_pd(_mm512_set1_pd(2.0), inv, inv2)
            } else {
                inv
            }
        };
        let s = _mm512_mul_pd(_mm512_mul_pd(_mm512_set1_pd(f.g[j]), t), inv);
        // invalid lanes (cut-off; their estimates may be inf or NaN) add nothing
        let s = _mm512_maskz_mov_pd(valid, s);
        let u = &mut self.0;
        u[0] = _mm512_fmadd_pd(cx, s, u[0]);
        u[1] = _mm512_fmadd_pd(cy, s, u[1]);
        u[2] = _mm512_fmadd_pd(cz, s, u[2]);
    }

    #[target_feature(enable = "avx512f")]
    #[inline]
    fn finish(&self) -> [[f64; LANES]; 3] {
        use std::arch::x86_64::*;
        let mut acc = [[0.0; LANES]; 3];
        for (a, u) in acc.iter_mut().zip(&self.0) {
            // SAFETY: each row of `acc` holds LANES = 8 f64, one 512-bit store.
            unsafe { _mm512_storeu_pd(a.as_mut_ptr(), *u) };
        }
        acc
    }
}

/// a b + c, fused (one rounding) with `FMA` (only where the processor has
/// it and the caller is compiled for it, else a library call), else rounded
/// twice: a b + c as written.
#[inline(always)]
fn madd<const FMA: bool>(a: f64, b: f64, c: f64) -> f64 {
    if FMA {
        a.mul_add(b, c)
    } else {
        a * b + c
    }
}

/// 1/sqrt(x) per lane: the 14-bit estimate and two Newton-Raphson steps
/// y <- y + y/2 (1 - x y^2), each squaring the relative error (2^-14 -> 2^-28 ->
/// below 2^-53), so the result is within about one ulp.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
fn rsqrt_nr(x: std::arch::x86_64::__m512d) -> std::arch::x86_64::__m512d {
    use std::arch::x86_64::*;
    let one = _mm512_set1_pd(1.0);
    let half = _mm512_set1_pd(0.5);
    let mut y = _mm512_rsqrt14_pd(x);
    for _ in 0..2 {
        let e = _mm512_fnmadd_pd(_mm512_mul_pd(x, y), y, one);
        y = _mm512_fmadd_pd(_mm512_mul_pd(y, half), e, y);
    }
    y
}

/// 1/x per lane: the 14-bit estimate and two Newton-Raphson steps
/// y <- y + y (1 - x y) (error 2^-14 -> 2^-28 -> below 2^-53).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
fn rcp_nr(x: std::arch::x86_64::__m512d) -> std::arch::x86_64::__m512d {
    use std::arch::x86_64::*;
    let one = _mm512_set1_pd(1.0);
    let mut y = _mm512_rcp14_pd(x);
    for _ in 0..2 {
        let e = _mm512_fnmadd_pd(x, y, one);
        y = _mm512_fmadd_pd(y, e, y);
    }
    y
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Deterministic pseudo-random numbers in [-1, 1) (xorshift64*).
    struct Random(u64);
    impl Random {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            let r = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
            (r >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
        fn vec(&mut self) -> Vec3 {
            Vec3::new(self.next(), self.next(), self.next())
        }
    }

    /// Segments with target points around each: random ones, near-singular ones
    /// (1e-7 .. 1e-4 from the line, beside the segment and beyond its ends, near an
    /// end point) and the cut-off cases (on the line, on the end points, zero
    /// length).
    fn cases() -> Vec<(Vec3, Vec3, f64, f64, Vec<Vec3>)> {
        let mut rnd = Random(0x9e37_79b9_7f4a_7c15);
        let mut out = Vec::new();
        for n in 0..200 {
            let a = rnd.vec();
            let b = if n % 25 == 0 { a } else { a + rnd.vec() * 0.5 };
            let (gamma, eps) = (2.0 * rnd.next(), 0.05 + 0.05 * rnd.next());
            let r0 = b - a;
            let normal = r0.cross(&rnd.vec()).normalize();
            let mut p: Vec<Vec3> = (0..8).map(|_| a + rnd.vec() * 2.0).collect();
            for h in [1e-7, 1e-6, 1e-5, 1e-4] {
                for t in [-0.7, 0.001, 0.3, 0.999, 1.6] {
                    p.push(a + r0 * t + normal * h);
                }
                p.push(a + normal.cross(&r0).normalize() * h);
            }
            p.extend([a, b, a + r0 * 0.37, a - r0 * 0.5, b + r0 * 2.0]);
            out.push((a, b, gamma, eps, p));
        }
        out
    }

    /// Every path agrees with the scalar law [`segment`] to 1e-14 of the
    /// velocity scale G/(4 pi h) of a segment at distance h from its line (the
    /// law's conditioning there: rounding of r1/|r1| - r2/|r2| is amplified by
    /// 1/h), and is exactly zero in the cut-off cases, with and without core.
    #[test]
    fn all_paths_agree_with_the_scalar_segment_law() {
        let mut worst = 0.0f64;
        for isa in Isa::available() {
            for k in [0.0, 0.7] {
                for (a, b, gamma, eps, points) in cases() {
                    let mut f = Field::default();
                    f.push_unchecked(&a, &b, gamma, eps);
                    let core = [k * eps * (b - a).norm()];
                    let core = (k != 0.0).then_some(&core[..]);
                    for p in points.chunks(LANES) {
                        let (px, py, pz) = lanes_of(p);
                        let v = f.lanes_on(isa, &px, &py, &pz, core, 0..1);
                        for (l, q) in p.iter().enumerate() {
                            let got = Vec3::new(v[0][l], v[1][l], v[2][l]);
                            let want = segment(q, &a, &b, gamma, k * eps);
                            if want == Vec3::zeros() {
                                assert_eq!(got, want, "{isa:?} cut-off at {q} of {a} {b}");
                                continue;
                            }
                            let h = (q - a).cross(&(q - b)).norm() / (b - a).norm();
                            let scale = gamma.abs() / (FOUR_PI * h);
                            let err = (got - want).norm() / scale;
                            worst = worst.max(err);
                            assert!(err < 1e-14, "{isa:?} k {k}: {got} vs {want}, {err:e}");
                        }
                    }
                }
            }
        }
        eprintln!("largest difference {worst:.2e} of the velocity scale");
    }

    /// Reversing a segment negates its velocity exactly on every path (so the
    /// two copies of a ring edge shared by neighbours cancel like the merged
    /// edge), with and without core.
    #[test]
    fn reversed_segments_give_exactly_the_negated_velocity() {
        for isa in Isa::available() {
            for (a, b, gamma, eps, points) in cases() {
                let (mut f, mut r) = (Field::default(), Field::default());
                f.push_unchecked(&a, &b, gamma, eps);
                r.push_unchecked(&b, &a, gamma, eps);
                let core = [0.3 * eps * (b - a).norm()];
                for core in [None, Some(&core[..])] {
                    for p in points.chunks(LANES) {
                        let (px, py, pz) = lanes_of(p);
                        let v = f.lanes_on(isa, &px, &py, &pz, core, 0..1);
                        let w = r.lanes_on(isa, &px, &py, &pz, core, 0..1);
                        for l in 0..p.len() {
                            for i in 0..3 {
                                assert_eq!(v[i][l], -w[i][l], "{isa:?} at {}", p[l]);
                            }
                        }
                    }
                }
            }
        }
    }

    /// The encounter core's change of a segment's velocity in one call is
    /// bitwise that of the three calls of the scalar law, cut-off included.
    #[test]
    fn encounter_change_is_the_three_scalar_calls() {
        for (a, b, _, core, points) in cases() {
            for p in &points {
                let three = segment(p, &a, &b, 2.0, core)
                    - segment(p, &a, &b, 1.0, 2.0 * core)
                    - segment(p, &a, &b, 1.0, 0.0);
                assert_eq!(encounter_change(p, &a, &b, core), three);
            }
        }
    }

    /// A field built from indexed segments (shared vertices evaluated once per
    /// target group) gives bitwise the per-segment sum, with and without core.
    #[test]
    fn shared_vertices_give_the_per_segment_sum() {
        let mut set = SegmentSet::new();
        let v = |i: usize, j: usize| {
            Vec3::new(
                0.3 * i as f64,
                0.2 * j as f64 + 0.01 * (i * i) as f64,
                0.02 * j as f64,
            )
        };
        for i in 0..6 {
            for j in 0..9 {
                let g = 1.0 + 0.1 * (i + 2 * j) as f64;
                set.add_ring(
                    &[v(i, j), v(i, j + 1), v(i + 1, j + 1), v(i + 1, j)],
                    g,
                    0.05,
                );
            }
        }
        let segments = set.finish();
        let shared = Field::from_segments(&segments, |p| *p);
        assert!(shared.shared.as_ref().unwrap().0.len() < segments.len());
        let mut plain = Field::default();
        for e in &segments.edges {
            plain.push(
                &segments.vertices[e.a],
                &segments.vertices[e.b],
                e.gamma,
                e.eps,
            );
        }
        assert!(plain.shared.is_none() && plain.len() == shared.len());
        let mut rnd = Random(7);
        let points: Vec<Vec3> = (0..13)
            .map(|_| Vec3::new(0.9, 0.9, 0.0) + rnd.vec())
            .chain([v(2, 3), (v(2, 3) + v(2, 4)) * 0.5])
            .collect();
        for k in [0.0, 0.4] {
            assert_eq!(shared.induced(&points, k), plain.induced(&points, k));
            let direct = induced(&points, &segments, k);
            for (a, b) in shared.induced(&points, k).iter().zip(&direct) {
                assert!((a - b).norm() <= 1e-13 * (1.0 + b.norm()), "{a} vs {b}");
            }
        }
    }

    /// The sum over many segments (a tail of targets that does not fill the
    /// lanes) equals the sum of the scalar law, is independent of the thread
    /// count and bitwise repeatable.
    #[test]
    fn field_sum_equals_the_scalar_sum_and_is_repeatable() {
        let mut rnd = Random(12345);
        let mut f = Field::default();
        let mut list = Vec::new();
        for _ in 0..300 {
            let a = rnd.vec();
            let b = a + rnd.vec() * 0.3;
            let (g, eps) = (rnd.next(), 0.1);
            f.push(&a, &b, g, eps);
            list.push((a, b, g, eps));
        }
        let points: Vec<Vec3> = (0..37).map(|_| rnd.vec() * 1.5).collect();
        for k in [0.0, 0.5] {
            let fast = f.induced(&points, k);
            for (p, v) in points.iter().zip(&fast) {
                let mut want = Vec3::zeros();
                let mut scale = 0.0;
                for (a, b, g, eps) in &list {
                    want += segment(p, a, b, *g, k * eps);
                    let h = (p - a).cross(&(p - b)).norm() / (b - a).norm();
                    scale += g.abs() / (FOUR_PI * h);
                }
                assert!((v - want).norm() < 1e-14 * scale, "{v} vs {want}");
            }
            let one = rayon::ThreadPoolBuilder::new()
                .num_threads(1)
                .build()
                .unwrap()
                .install(|| f.induced(&points, k));
            assert_eq!(fast, one);
            assert_eq!(fast, f.induced(&points, k));
        }
    }
}

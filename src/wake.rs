//! The unsteady wake (thesis 3.3.5, Katz & Plotkin ch. 13): rows of vertices in the
//! earth frame, row 0 attached to the back corners of the wing's trailing-edge
//! rings, one row of rings per time step; ring (k, s) spans rows k and k+1 behind
//! strip s and keeps the strength the trailing-edge ring had when it was shed
//! (Kelvin, Eq. 2.29). Adjacent strips share their wake vertices where their
//! trailing-edge corners coincide (and move alike), so the sheet has no gaps.

use crate::kernel::{Segment, SegmentSet};
use crate::Vec3;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Wake {
    /// Vertex indices (a, b) of each strip's trailing-edge corners.
    strip_vertices: Vec<[usize; 2]>,
    n_vertices: usize,
    /// eps (Eq. 3.26) of each strip's trailing-edge panel: core of its wake rings.
    eps: Vec<f64>,
    /// Vertex rows, earth frame, newest (attached) first.
    rows: VecDeque<Vec<Vec3>>,
    /// Ring strengths per ring row (between rows k and k+1) and strip.
    gamma: VecDeque<Vec<f64>>,
}

impl Wake {
    /// An empty wake for strips whose trailing-edge corners `(a, b)` (aircraft
    /// axes) are given; `shareable[s]` tells which strip pairs may share a vertex
    /// (the key: strips whose corners move alike, e.g. same control surface).
    pub fn new(te: &[(Vec3, Vec3)], share_key: &[Option<(usize, u64)>], eps: Vec<f64>) -> Wake {
        let mut strip_vertices = Vec::with_capacity(te.len());
        let mut seen: Vec<(Vec3, Option<(usize, u64)>, usize)> = Vec::new();
        let mut n = 0;
        let mut vertex = |p: &Vec3, key: Option<(usize, u64)>| {
            if let Some((_, _, i)) = seen.iter().find(|(q, k, _)| q == p && *k == key) {
                *i
            } else {
                seen.push((*p, key, n));
                n += 1;
                n - 1
            }
        };
        for ((a, b), key) in te.iter().zip(share_key) {
            strip_vertices.push([vertex(a, *key), vertex(b, *key)]);
        }
        Wake {
            strip_vertices,
            n_vertices: n,
            eps,
            rows: VecDeque::new(),
            gamma: VecDeque::new(),
        }
    }

    /// Number of wake rings.
    pub fn rings(&self) -> usize {
        self.gamma.len() * self.strip_vertices.len()
    }

    /// Number of ring rows.
    pub fn ring_rows(&self) -> usize {
        self.gamma.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// All vertices, row by row (earth frame).
    pub fn vertices(&self) -> Vec<Vec3> {
        self.rows.iter().flatten().copied().collect()
    }

    /// Vertex row `k` (earth frame).
    pub fn row(&self, k: usize) -> &[Vec3] {
        &self.rows[k]
    }

    /// Ring strengths of ring row `k`, per strip.
    pub fn strengths(&self, k: usize) -> &[f64] {
        &self.gamma[k]
    }

    /// One vertex row from the strips' trailing-edge corners `(a, b)`.
    pub fn vertex_row(&self, te: &[(Vec3, Vec3)]) -> Vec<Vec3> {
        let mut row = vec![Vec3::zeros(); self.n_vertices];
        for (v, (a, b)) in self.strip_vertices.iter().zip(te).rev() {
            row[v[0]] = *a;
            row[v[1]] = *b;
        }
        row
    }

    /// Moves every vertex by `velocity * dt` (Eq. 3.23); `velocity` in
    /// [`Wake::vertices`] order.
    pub fn convect(&mut self, velocity: &[Vec3], dt: f64) {
        for (p, v) in self.rows.iter_mut().flatten().zip(velocity) {
            *p += v * dt;
        }
    }

    /// Attaches a new vertex row 0; when a previous row exists, the new ring row
    /// between them gets `gamma_te` (the trailing-edge strengths of the last
    /// solution). Keeps at most `max_rows` ring rows (0 = unlimited).
    pub fn shed(&mut self, row0: Vec<Vec3>, gamma_te: Vec<f64>, max_rows: usize) {
        if !self.rows.is_empty() {
            self.gamma.push_front(gamma_te);
        }
        self.rows.push_front(row0);
        if max_rows > 0 {
            while self.gamma.len() > max_rows {
                self.gamma.pop_back();
                self.rows.pop_back();
            }
        }
    }

    /// Replaces the wake by `rows` with uniform strengths `gamma_te` per strip.
    pub fn lay(&mut self, rows: Vec<Vec<Vec3>>, gamma_te: &[f64]) {
        self.gamma = (1..rows.len()).map(|_| gamma_te.to_vec()).collect();
        self.rows = rows.into();
    }

    fn ring(&self, k: usize, s: usize) -> [Vec3; 4] {
        let [a, b] = self.strip_vertices[s];
        [
            self.rows[k][a],
            self.rows[k][b],
            self.rows[k + 1][b],
            self.rows[k + 1][a],
        ]
    }

    /// The rings of strip `s` with unit strength, as segments (for folding a
    /// uniform-strength wake into the influence matrix).
    pub fn strip_unit_segments(&self, s: usize) -> Vec<Segment> {
        let mut set = SegmentSet::new();
        for k in 0..self.gamma.len() {
            set.add_ring(&self.ring(k, s), 1.0, self.eps[s]);
        }
        set.finish()
    }

    /// All wake rings with their strengths, shared edges merged.
    pub fn segments(&self) -> Vec<Segment> {
        let mut set = SegmentSet::new();
        for (k, g) in self.gamma.iter().enumerate() {
            for (s, gs) in g.iter().enumerate() {
                set.add_ring(&self.ring(k, s), *gs, self.eps[s]);
            }
        }
        set.finish()
    }
}

//! Vortex rings of the wing (3.2.3) and the influence matrix (Eq. 3.12-3.13).
//!
//! Ring of panel i of a strip: front (bound) segment at the panel quarter chord (the
//! points 1/4 along each side edge from the front to the back corner), back segment
//! = front segment of panel i+1, so the rings of a strip close exactly; the
//! trailing-edge ring ends at the trailing edge shifted by `te_offset` (zero in the
//! steady solution, where the wake ring of equal strength behind it cancels the
//! back segment; K V dt along +x in the unsteady one, Eq. 3.7). Collocation point
//! at 3/4 chord on the panel mid line, normal n = unit((c2-c0) x (c1-c3)), area
//! |(c2-c0) x (c1-c3)|/2. Ring corners run front_a -> front_b -> back_b -> back_a:
//! a positive strength gives downwash inside the ring and lift along +n.

use crate::error::{Error, Result};
use crate::kernel::{self, Segments};
use crate::kinematics::bilinear;
use crate::lattice::Lattice;
use crate::Vec3;
use nalgebra::{DMatrix, DVector, Dyn, LU};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The wing's vortex rings and collocation data, one entry per panel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Rings {
    /// Panel corners the rings were built from (deflected/deformed).
    pub panel_corners: Vec<[Vec3; 4]>,
    /// Ring corners `[front_a, front_b, back_b, back_a]`.
    pub corners: Vec<[Vec3; 4]>,
    pub colloc: Vec<Vec3>,
    pub normal: Vec<Vec3>,
    pub area: Vec<f64>,
    /// eps of Eq. 3.26: max(panel span, panel chord).
    pub eps: Vec<f64>,
    /// Upstream panel in the same strip (None at the leading edge).
    pub upstream: Vec<Option<usize>>,
    /// Trailing-edge panel of each strip.
    pub te_panel: Vec<usize>,
}

impl Rings {
    /// Rings of `lattice` with panel corners `corners` (the lattice's, or deflected
    /// and deformed ones) and the trailing-edge ring extended by `te_offset`.
    pub fn new(lattice: &Lattice, corners: Vec<[Vec3; 4]>, te_offset: Vec3) -> Result<Rings> {
        let n = lattice.panels.len();
        if corners.len() != n {
            return Err(Error::Geometry(format!(
                "{} panel corner sets for {n} panels",
                corners.len()
            )));
        }
        let mut rings = Rings {
            corners: Vec::with_capacity(n),
            colloc: Vec::with_capacity(n),
            normal: Vec::with_capacity(n),
            area: Vec::with_capacity(n),
            eps: Vec::with_capacity(n),
            upstream: vec![None; n],
            te_panel: Vec::with_capacity(lattice.strips.len()),
            panel_corners: Vec::new(),
        };
        let quarter = |c: &[Vec3; 4]| [c[0] + (c[3] - c[0]) * 0.25, c[1] + (c[2] - c[1]) * 0.25];
        let mut ring_of = vec![[Vec3::zeros(); 4]; n];
        for (s, strip) in lattice.strips.iter().enumerate() {
            if strip.panels.is_empty() || strip.panels.end > n {
                return Err(Error::Geometry(format!(
                    "strip {s} has no valid panel range"
                )));
            }
            for i in strip.panels.clone() {
                let c = &corners[i];
                let [fa, fb] = quarter(c);
                let [bb, ba] = if i + 1 < strip.panels.end {
                    let [na, nb] = quarter(&corners[i + 1]);
                    [nb, na]
                } else {
                    [c[2] + te_offset, c[3] + te_offset]
                };
                ring_of[i] = [fa, fb, bb, ba];
                if i > strip.panels.start {
                    rings.upstream[i] = Some(i - 1);
                }
            }
            rings.te_panel.push(strip.panels.end - 1);
        }
        for (i, c) in corners.iter().enumerate() {
            let cross = (c[2] - c[0]).cross(&(c[1] - c[3]));
            let norm = cross.norm();
            if !(norm > 0.0 && norm.is_finite()) {
                return Err(Error::Geometry(format!(
                    "panel {i} (strip {}, row {}) has zero area",
                    lattice.panels[i].strip, lattice.panels[i].row
                )));
            }
            let span = 0.5 * ((c[1] - c[0]).norm() + (c[2] - c[3]).norm());
            let chord = 0.5 * ((c[3] - c[0]).norm() + (c[2] - c[1]).norm());
            rings.normal.push(cross / norm);
            rings.area.push(0.5 * norm);
            rings.eps.push(span.max(chord));
            rings.colloc.push(bilinear(c, 0.75, 0.5));
        }
        rings.corners = ring_of;
        rings.panel_corners = corners;
        Ok(rings)
    }

    pub fn len(&self) -> usize {
        self.corners.len()
    }

    pub fn is_empty(&self) -> bool {
        self.corners.is_empty()
    }

    /// The wing's ring edges as merged segments with the strengths `gamma`.
    pub fn segments(&self, gamma: &[f64]) -> Segments {
        let mut set = kernel::SegmentSet::new();
        for (j, c) in self.corners.iter().enumerate() {
            set.add_ring(c, gamma[j], self.eps[j]);
        }
        set.finish()
    }

    /// Midpoint and vector of the bound (front) segment and of the two side
    /// segments of ring `i`: `[(front), (side b: front_b -> back_b), (side a:
    /// back_a -> front_a)]`. On a trailing-edge ring the side segments end at the
    /// trailing edge: the part behind it (K V dt, Eq. 3.7) is near wake, free of
    /// force, and laid along +x whatever the flow, so a Kutta-Joukowski force on it
    /// would be spurious (in sideslip at incidence it moved the rolling moment 17 %
    /// off the steady solution's).
    pub fn load_segments(&self, i: usize) -> [(Vec3, Vec3); 3] {
        let c = &self.corners[i];
        let seg = |p: &Vec3, q: &Vec3| ((p + q) * 0.5, q - p);
        let trailing_edge = self.upstream.get(i + 1).is_none_or(|u| *u != Some(i));
        if !trailing_edge {
            return [seg(&c[0], &c[1]), seg(&c[1], &c[2]), seg(&c[3], &c[0])];
        }
        // cut each side segment where it passes the panel's trailing-edge corner
        // (projection on the segment), so that the cut part stays on the vortex line
        // and its midpoint sees the other segments' velocity, not a near-singular one
        let cut = |front: &Vec3, back: &Vec3, te: &Vec3| {
            let d = back - front;
            let t = ((te - front).dot(&d) / d.norm_squared()).clamp(0.0, 1.0);
            front + d * t
        };
        let p = &self.panel_corners[i];
        let back_b = cut(&c[1], &c[2], &p[2]);
        let back_a = cut(&c[0], &c[3], &p[3]);
        [seg(&c[0], &c[1]), seg(&c[1], &back_b), seg(&back_a, &c[0])]
    }
}

/// Influence matrix a_ij = w_ij . n_i (Eq. 3.12): velocity of ring j with unit
/// strength at collocation point i, without core (wing on wing, 3.3.6).
/// Vectorised over the collocation points ([`kernel::Field::ring_sums`]); every
/// entry is the four-segment sum of [`kernel::ring`] (same law and cut-off,
/// rounding of the last bits aside).
pub fn matrix(rings: &Rings) -> DMatrix<f64> {
    let n = rings.len();
    let mut field = kernel::Field::with_capacity(4 * n);
    for c in &rings.corners {
        for e in 0..4 {
            field.push_unchecked(&c[e], &c[(e + 1) % 4], 1.0, 0.0);
        }
    }
    let v = field.ring_sums(&rings.colloc);
    DMatrix::from_fn(n, n, |i, j| v[i][j].dot(&rings.normal[i]))
}

/// Adds to the column of each strip's trailing-edge panel the normal velocity its
/// wake induces per unit strength (the steady wake rings carry the trailing-edge
/// strength, 3.3.5). `strip_wakes[s]` are the unit-strength segments of strip s's
/// wake, evaluated with core `k * eps`.
pub fn add_wake_columns(m: &mut DMatrix<f64>, rings: &Rings, strip_wakes: &[Segments], k: f64) {
    let cols: Vec<Vec<f64>> = strip_wakes
        .par_iter()
        .map(|segs| {
            kernel::induced(&rings.colloc, segs, k)
                .iter()
                .zip(&rings.normal)
                .map(|(v, n)| v.dot(n))
                .collect()
        })
        .collect();
    for (s, col) in cols.iter().enumerate() {
        let j = rings.te_panel[s];
        for (i, a) in col.iter().enumerate() {
            m[(i, j)] += a;
        }
    }
}

/// LU factorisation of the influence matrix (Eq. 3.13), kept while the geometry
/// is rigid.
pub fn factor(m: DMatrix<f64>) -> Result<LU<f64, Dyn, Dyn>> {
    if m.iter().any(|a| !a.is_finite()) {
        return Err(Error::Solver(
            "the influence matrix has non-finite entries".into(),
        ));
    }
    let lu = m.lu();
    if !lu.is_invertible() {
        return Err(Error::Solver(
            "the influence matrix is singular (coincident or degenerate panels?)".into(),
        ));
    }
    Ok(lu)
}

/// Ring strengths for the right-hand side `rhs`.
pub fn solve(lu: &LU<f64, Dyn, Dyn>, rhs: &[f64]) -> Result<Vec<f64>> {
    let g = lu
        .solve(&DVector::from_column_slice(rhs))
        .ok_or_else(|| Error::Solver("the influence matrix is singular".into()))?;
    if g.iter().any(|x| !x.is_finite()) {
        return Err(Error::Solver("the ring strengths are not finite".into()));
    }
    Ok(g.as_slice().to_vec())
}

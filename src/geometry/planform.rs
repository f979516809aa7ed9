//! The planform of a wing: its sections from the partitions of the aircraft file
//! (thesis 3.2.2, Eq. 3.1-3.6; see the lattice builder's module doc for the
//! construction) and the reference values computed from them.

use super::aircraft::{Aircraft, WingFile};
use crate::error::{Error, Result};
use crate::maths::Vec3;
use serde::{Deserialize, Serialize};

/// Reference quantities for coefficients and moments.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    /// S_ref [m^2]
    pub area: f64,
    /// c_ref, mean aerodynamic chord [m]
    pub chord: f64,
    /// b_ref [m]
    pub span: f64,
    /// Moment reference point, aircraft axes [m]
    pub point: Vec3,
}

/// A wing section (one end of a partition).
#[derive(Debug, Clone)]
pub(crate) struct Section {
    /// Leading edge.
    pub le: Vec3,
    /// Trailing edge.
    pub te: Vec3,
    /// Quarter-chord point.
    pub qc: Vec3,
    /// Unit "up" direction of the section, perpendicular to its chord.
    pub up: Vec3,
}

pub(crate) fn lerp(a: f64, b: f64, t: f64) -> f64 {
    // exact at the ends, so that shared sections give bitwise-equal points
    if t == 0.0 {
        a
    } else if t == 1.0 {
        b
    } else {
        a + t * (b - a)
    }
}

pub(crate) fn lerp3(a: &Vec3, b: &Vec3, t: f64) -> Vec3 {
    Vec3::new(lerp(a.x, b.x, t), lerp(a.y, b.y, t), lerp(a.z, b.z, t))
}

/// Unit span direction of a partition of the defined (right-hand) half.
fn span_dir(dihedral_deg: f64) -> Vec3 {
    let g = dihedral_deg.to_radians();
    Vec3::new(0.0, g.cos(), g.sin())
}

/// The sections of a wing's defined half (thesis Eq. 3.1-3.6, see the module docs).
pub(crate) fn sections(w: &WingFile) -> Vec<Section> {
    let n = w.partition.len();
    let dirs: Vec<Vec3> = w.partition.iter().map(|p| span_dir(p.dihedral)).collect();
    let mut out = Vec::with_capacity(n + 1);
    let mut qc = Vec3::new(w.apex[0] + 0.25 * w.root_chord, w.apex[1], w.apex[2]);
    let mut chord = w.root_chord;
    let mut theta = w.incidence;
    for k in 0..=n {
        let s = if k == 0 {
            if w.symmetric {
                Vec3::new(0.0, 1.0, 0.0)
            } else {
                dirs[0]
            }
        } else if k == n {
            dirs[n - 1]
        } else {
            (dirs[k - 1] + dirs[k]).normalize()
        };
        let normal = Vec3::new(0.0, -s.z, s.y).normalize();
        let turned = if w.incidence_in_normals { 0.0 } else { theta };
        let (st, ct) = turned.to_radians().sin_cos();
        let x = Vec3::new(1.0, 0.0, 0.0);
        let d = x * ct - normal * st;
        let up = x * st + normal * ct;
        out.push(Section {
            le: qc - d * (0.25 * chord),
            te: qc + d * (0.75 * chord),
            qc,
            up,
        });
        if k < n {
            let p = &w.partition[k];
            let (l, g) = (p.sweep.to_radians(), p.dihedral.to_radians());
            qc += Vec3::new(l.tan(), g.cos(), g.sin()) * p.span;
            chord *= p.taper;
            theta += p.twist;
        }
    }
    out
}

/// Reference values from a wing when the file has no `[reference]`:
///
/// * S = planform area projected on the x-y plane (both halves of a symmetric wing);
/// * b = projected tip-to-tip span (y extent of the quarter-chord line, twice the
///   half span for a symmetric wing);
/// * c = mean aerodynamic chord by the standard integral `c = int c(y)^2 dy / int c(y) dy`;
/// * point = quarter chord of the MAC: x = x_le(MAC) + c/4 with the chord-weighted mean
///   leading-edge position `x_le(MAC) = int c x_le dy / int c dy`; y = 0 on a symmetric
///   wing, else the chord-weighted mean y; z the chord-weighted mean height of the
///   quarter-chord line.
///
/// Chords are the sections' extents along x, and each partition is integrated exactly as
/// a trapezoid (chord and positions vary linearly with y inside it).
pub(crate) fn reference_from_wing(w: &WingFile) -> std::result::Result<Reference, String> {
    let secs = sections(w);
    let (mut s1, mut s2, mut sx, mut sy, mut sz) = (0.0, 0.0, 0.0, 0.0, 0.0);
    // int over a segment of c * f, with c and f linear: dy (2 c1 f1 + c1 f2 + c2 f1 + 2 c2 f2) / 6
    let cf = |dy: f64, c1: f64, c2: f64, f1: f64, f2: f64| {
        dy * (2.0 * c1 * f1 + c1 * f2 + c2 * f1 + 2.0 * c2 * f2) / 6.0
    };
    for k in 0..secs.len() - 1 {
        let (a, b) = (&secs[k], &secs[k + 1]);
        let (c1, c2) = (a.te.x - a.le.x, b.te.x - b.le.x);
        let dy = (b.qc.y - a.qc.y).abs();
        s1 += dy * (c1 + c2) / 2.0;
        s2 += dy * (c1 * c1 + c1 * c2 + c2 * c2) / 3.0;
        sx += cf(dy, c1, c2, a.le.x, b.le.x);
        sy += cf(dy, c1, c2, a.qc.y, b.qc.y);
        sz += cf(dy, c1, c2, a.qc.z, b.qc.z);
    }
    if s1.is_nan() || s1 <= 1e-12 * w.root_chord * w.root_chord {
        return Err(format!(
            "cannot compute reference values from wing '{}': its planform projected on the x-y plane has no area (a vertical surface?); give a [reference] table",
            w.name
        ));
    }
    let ys: Vec<f64> = secs.iter().map(|s| s.qc.y).collect();
    let (ymin, ymax) = ys
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &y| {
            (lo.min(y), hi.max(y))
        });
    let chord = s2 / s1;
    let (area, span, y) = if w.symmetric {
        (2.0 * s1, 2.0 * ymax, 0.0)
    } else {
        (s1, ymax - ymin, sy / s1)
    };
    Ok(Reference {
        area,
        chord,
        span,
        point: Vec3::new(sx / s1 + 0.25 * chord, y, sz / s1),
    })
}

impl Aircraft {
    /// Reference values computed from wing `wing` alone (the default used when the file
    /// has no `[reference]`: this module has the definitions), for comparing a
    /// model's planform with published reference data.
    pub fn wing_reference(&self, wing: usize) -> Result<Reference> {
        let w = self.file.wing.get(wing).ok_or_else(|| {
            Error::Value(format!("{}: there is no wing number {wing}", self.label()))
        })?;
        reference_from_wing(w).map_err(|e| Error::Geometry(format!("{}: {e}", self.label())))
    }
}

//! The vortex-ring lattice on the mean camber surface (thesis 3.2.3, 3.2.4).
//!
//! This module is the contract between the geometry (which builds it) and the solver
//! (which reads it). All points are in aircraft axes: x aft, y right, z up.
//!
//! A lattice is a list of *panels* grouped in chordwise *strips* (leading edge to
//! trailing edge). Panel corner points are exact copies where panels touch (inside a
//! partition, across partition boundaries and at the symmetry plane), so the vortex
//! rings built from them close without leaks. Vortex rings are derived by the solver:
//! leading segment at the panel quarter chord, trailing segment at the next panel's
//! quarter chord, collocation point at three quarters (thesis 3.2.3), spanwise where the
//! strip's spacing law puts it ([`Strip::colloc_span`]).

mod build;

use crate::error::{Error, Result};
use crate::flight::Inputs;
use crate::geometry::Aircraft;
pub use crate::geometry::Reference;
use crate::maths::{line_distance, Vec3};
use serde::{Deserialize, Serialize};
use std::ops::Range;

/// One panel of the lattice, undeflected.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Panel {
    /// Corner points on the camber surface: `[front_a, front_b, back_b, back_a]`,
    /// where a -> b runs in the strip sequence direction of its wing (from the left
    /// tip towards the right tip on a horizontal wing; upwards on a fin built with
    /// positive dihedral), so that `(c[2]-c[0]) x (c[1]-c[3])` is the upward normal
    /// (+z for a horizontal panel, -y for a vertical fin on the right).
    pub corners: [Vec3; 4],
    /// Index of the strip this panel belongs to.
    pub strip: usize,
    /// Chordwise index inside the strip, 0 at the leading edge.
    pub row: usize,
    /// Present on control-surface panels.
    pub hinge: Option<Hinge>,
    /// Angle [rad] by which the collocation normal is turned from the panel's geometric
    /// normal, leading edge up: the camber line's slope angle at the collocation point
    /// (3/4 of the panel) minus that of the panel's chord. The flat panel between
    /// corners on the camber line has the camber's mean slope over the panel, which the
    /// 3/4 point sees with an error proportional to the panel length (first-order
    /// convergence of the camber lift); the camber's own slope there, as AVL samples
    /// it, makes it second order.
    #[serde(default)]
    pub camber_tilt: f64,
}

/// How a control-surface panel moves with its control inputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Hinge {
    /// The controls that turn this hinge: the panel rotates by `sum gain * delta` of
    /// them (controls sharing a hinge add, as in AVL).
    pub drives: Vec<Drive>,
    /// A point on the hinge line [m].
    pub origin: Vec3,
    /// Unit vector along the hinge line: a positive angle is a right-hand rotation
    /// about it. Oriented by the geometry for its sign convention (trailing edge down;
    /// right-hand one down on an antisymmetric surface; trailing edge left, -y, on a
    /// vertical surface), or along the aircraft file's `hinge_vector`.
    pub axis: Vec3,
}

/// One control input acting on a hinge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Drive {
    /// Index into [`Lattice::controls`].
    pub control: usize,
    /// Rotation per unit deflection: the control's gain, times -1 on the mirrored side
    /// of an antisymmetric surface.
    pub gain: f64,
}

impl Hinge {
    /// Rotation angle [rad] (or rate) for the control deflections (or rates) `d`
    /// (missing entries count as zero).
    pub fn angle(&self, d: &[f64]) -> f64 {
        self.drives
            .iter()
            .map(|k| k.gain * d.get(k.control).copied().unwrap_or(0.0))
            .sum()
    }
}

/// A chordwise column of panels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Strip {
    /// Contiguous panel indices, leading edge first, trailing-edge panel last.
    pub panels: Range<usize>,
    /// Index into [`Lattice::wings`].
    pub wing: usize,
    /// Spanwise position of the strip's collocation points as a fraction of the strip
    /// width (0 at side a, 1 at side b of its panels). With a nonuniform spacing law
    /// `eta = f(t)` between equal steps of `t` the point sits at `f` of the middle
    /// parameter, not at the geometric middle: the discrete vortex sheet then
    /// converges at the rate of a uniform lattice (as AVL places its control points).
    #[serde(default = "half")]
    pub colloc_span: f64,
    /// Chordwise position of the collocation points on each panel of the strip, as a
    /// fraction of the panel (0 front, 1 back): 3/4 (thesis 3.2.3) times nothing else
    /// for a thin airfoil, `1/4 + f/2` for a section lift-slope factor `f` (AVL's
    /// CLAF). One panel in 2-D then has the lift slope `2 pi f` exactly, as the
    /// downwash of the vortex at 1/4 falls off with the distance to the point.
    #[serde(default = "three_quarters")]
    pub colloc_chord: f64,
}

fn half() -> f64 {
    0.5
}

fn three_quarters() -> f64 {
    0.75
}

/// A control surface: one FMU input `delta_<name>` drives all its panels.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Control {
    /// The name of the control in the aircraft file.
    pub name: String,
}

/// A lifting surface (both halves of a symmetric wing are one wing).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Wing {
    /// The wing's name in the aircraft file.
    pub name: String,
    /// Contiguous strip indices in spanwise order.
    pub strips: Range<usize>,
    /// Sees the free stream along x at the airspeed, whatever the flight angles
    /// and rates (a wind tunnel's walls, AVL's NOALBE).
    #[serde(default)]
    pub free_stream_fixed: bool,
    /// Its forces count in the totals (false: a tunnel's walls, AVL's NOLOAD).
    #[serde(default = "counted")]
    pub in_totals: bool,
}

fn counted() -> bool {
    true
}

impl Lattice {
    /// The wing of panel `i`.
    pub fn wing_of(&self, i: usize) -> &Wing {
        &self.wings[self.strips[self.panels[i].strip].wing]
    }
}

/// The whole lattice of an aircraft.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Lattice {
    /// The aircraft's name.
    pub name: String,
    /// Reference values of the coefficients.
    pub reference: Reference,
    /// Every panel, strip by strip.
    pub panels: Vec<Panel>,
    /// Chordwise strips, leading to trailing edge.
    pub strips: Vec<Strip>,
    /// Lifting surfaces.
    pub wings: Vec<Wing>,
    /// Control surfaces, in the order of `Inputs::deflections`.
    pub controls: Vec<Control>,
}

impl Panel {
    /// Vector area `(c2-c0) x (c1-c3) / 2`: its direction is the upward normal, its
    /// length the area of the (possibly non-planar) quadrilateral projected on the plane
    /// normal to it.
    pub fn area_vector(&self) -> Vec3 {
        let c = &self.corners;
        (c[2] - c[0]).cross(&(c[1] - c[3])) * 0.5
    }

    /// Panel area [m^2] (see [`Panel::area_vector`]).
    pub fn area(&self) -> f64 {
        self.area_vector().norm()
    }

    /// Unit upward normal (see [`Panel::area_vector`]).
    pub fn normal(&self) -> Vec3 {
        self.area_vector().normalize()
    }
}

/// Rotation of `p` by `angle` about the line through `origin` along the unit vector
/// `axis` (Rodrigues' formula, right-hand rule).
pub fn rotate_about(p: &Vec3, origin: &Vec3, axis: &Vec3, angle: f64) -> Vec3 {
    let r = p - origin;
    let (s, c) = angle.sin_cos();
    origin + r * c + axis.cross(&r) * s + axis * (axis.dot(&r) * (1.0 - c))
}

impl Lattice {
    /// Corners of panel `panel` with the control surfaces deflected: `deflections[i]` is
    /// the deflection [rad] of `controls[i]` (missing entries count as zero). A
    /// control-surface panel rotates by [`Hinge::angle`] about its hinge (Rodrigues'
    /// formula), its corners on the plane y = 0 kept on it (horizontal surfaces); other
    /// panels are returned unchanged. The corners on the hinge line (the front ones of
    /// a flap's or all-moving surface's first row, the back ones of a leading-edge
    /// device's last row) are kept exactly, so the control stays
    /// attached to the fixed part bitwise. Panics if `panel` is not a panel index.
    pub fn deflected_corners(&self, panel: usize, deflections: &[f64]) -> [Vec3; 4] {
        let p = &self.panels[panel];
        let Some(h) = &p.hinge else {
            return p.corners;
        };
        let angle = h.angle(deflections);
        if angle == 0.0 {
            return p.corners;
        }
        // The corners on the hinge line stay bitwise: the front ones of the first row of
        // a trailing-edge control, the back ones of the last row of a leading-edge one.
        let strip = &self.strips[p.strip].panels;
        let hinged = |k: usize| self.panels[k].hinge.as_ref() == Some(h);
        // A leading-edge device ends ahead of the strip's trailing edge.
        let leading_device = !hinged(strip.end - 1);
        let front_fixed = !leading_device && (panel == strip.start || !hinged(panel - 1));
        let back_fixed = leading_device && !hinged(panel + 1);
        let mut out = p.corners;
        for (i, c) in out.iter_mut().enumerate() {
            if !(if i < 2 { front_fixed } else { back_fixed }) {
                // (a hinge along y more than along z: not a fin in the plane)
                let on_plane = c.y == 0.0 && h.axis.y.abs() > h.axis.z.abs();
                *c = rotate_about(c, &h.origin, &h.axis, angle);
                if on_plane {
                    // A corner on the symmetry plane of a mirrored surface stays on
                    // it: about a swept hinge the rotation moves it sideways by
                    // O(delta), and the two halves' root corners, mirror images
                    // bitwise, would part, leaving two opposite side vortices a
                    // distance O(delta) apart whose mutual velocity ~ 1/delta puts
                    // spurious forces on the root flap panels.
                    c.y = 0.0;
                }
            }
        }
        out
    }
}

/// The planform of a control surface aft of its hinge line (the reference of its
/// hinge moment coefficient).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlPlanform {
    /// Area of its panels [m^2].
    pub area: f64,
    /// Mean chord aft of the hinge line: the area over the span along the hinge
    /// line [m].
    pub chord: f64,
    /// Panels on both sides of the plane y = 0 (a control on a mirrored wing).
    pub mirrored: bool,
}

impl Panel {
    /// On the left side (centroid y < 0).
    pub fn is_left(&self) -> bool {
        self.corners.iter().map(|c| c.y).sum::<f64>() < 0.0
    }
}

/// The trailing-edge vertices that strips share: for each strip, the indices of
/// its trailing-edge corners `(a, b)` among the distinct ones, and their number.
/// Strips share a vertex where these corners are bitwise equal. Given the
/// undeflected corners, the sharing holds in every geometry: a wake sheet stays
/// continuous at the side edge of a deflected control surface, where the
/// neighbours' corners part by the deflection gap, instead of shedding two nearly
/// coincident free vortex lines there, which a free wake without a wake core
/// (k_wake = 0) cannot resolve.
pub fn shared_vertices(te: &[(Vec3, Vec3)]) -> (Vec<[usize; 2]>, usize) {
    let mut index: std::collections::HashMap<[u64; 3], usize> = Default::default();
    let mut vertex = |p: &Vec3| {
        let n = index.len();
        *index
            .entry([p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
            .or_insert(n)
    };
    let strips = te.iter().map(|(a, b)| [vertex(a), vertex(b)]).collect();
    (strips, index.len())
}

/// One point per shared vertex of [`shared_vertices`]' `strips` (`n` of them) from
/// the strips' corner values `(a, b)`: the common value, bitwise, where the strips
/// sharing the vertex agree, else their mean (at the side edge of a deflected
/// control surface the wake joins halfway across the gap, the same on both wings
/// of a symmetric deflection).
pub fn vertex_values(strips: &[[usize; 2]], n: usize, values: &[(Vec3, Vec3)]) -> Vec<Vec3> {
    // (first value, sum, count, all bitwise equal)
    let mut acc: Vec<Option<(Vec3, Vec3, f64, bool)>> = vec![None; n];
    for (v, (a, b)) in strips.iter().zip(values) {
        for (k, p) in [(v[0], a), (v[1], b)] {
            match &mut acc[k] {
                None => acc[k] = Some((*p, *p, 1.0, true)),
                Some((first, sum, count, same)) => {
                    *sum += p;
                    *count += 1.0;
                    *same &= first
                        .iter()
                        .zip(p.iter())
                        .all(|(x, y)| x.to_bits() == y.to_bits());
                }
            }
        }
    }
    acc.into_iter()
        .map(|a| match a {
            Some((first, _, _, true)) => first,
            Some((_, sum, count, false)) => sum / count,
            None => Vec3::zeros(),
        })
        .collect()
}

impl Lattice {
    /// The trailing-edge corners `(a, b)` of every strip, undeflected.
    pub fn te_corners(&self) -> Vec<(Vec3, Vec3)> {
        self.strips
            .iter()
            .map(|s| {
                let c = &self.panels[s.panels.end - 1].corners;
                (c[3], c[2])
            })
            .collect()
    }

    /// How the strips' wakes begin and join in every geometry: the strips'
    /// trailing-edge corners after [`Lattice::te_sources`] and their
    /// [`shared_vertices`], of the undeflected trailing edge.
    pub fn te_vertices(&self) -> TeVertices {
        let sources = self.te_sources();
        let (strips, count) = shared_vertices(&follow(&sources, &self.te_corners()));
        TeVertices {
            strips,
            count,
            sources,
        }
    }

    /// Per strip and trailing-edge corner `[a, b]`, the strip and side (0 a, 1 b)
    /// whose trailing-edge corner its wake begins at: its own, but where the
    /// corner lies on a side edge of another wing's strip ahead of that strip's
    /// trailing edge (a wing's root on a body's side edge, a body's edge ending on
    /// a fin's root chord), that strip's corner at the end of the edge, followed on
    /// where that corner lies on a third wing's edge. The trailing leg then runs
    /// along the edge it leaves on, as the vorticity does (and as AVL's legs,
    /// parallel to x along the strips, do): left along the free stream from the
    /// corner, it would run at the angle of attack from the edge's strips, within
    /// a strip width of their points, where the lattice does not resolve it.
    /// The leg along the edge is the bridge of the strip's trailing-edge ring to
    /// its wake ([`crate::solver::influence::Rings::bridge`]). "On the edge" is
    /// within 1e-9 of the edge's panel side (a corner placed there, as AVL's
    /// sections place a wing's root on a body's edge), not near it.
    pub fn te_sources(&self) -> Vec<[(usize, usize); 2]> {
        let te = self.te_corners();
        // (strip, side) of the edge that `p` lies on, with the edge's corners behind it
        let on_edge = |p: &Vec3, wing: usize| -> Option<((usize, usize), Vec<Vec3>)> {
            self.strips.iter().enumerate().find_map(|(t, strip)| {
                if strip.wing == wing {
                    return None;
                }
                let last = strip.panels.end - 1;
                (0..2).find_map(|side| {
                    let back_of = |i: usize| {
                        let c = &self.panels[i].corners;
                        if side == 0 {
                            (c[0], c[3])
                        } else {
                            (c[1], c[2])
                        }
                    };
                    strip.panels.clone().find_map(|i| {
                        let (front, back) = back_of(i);
                        let edge = back - front;
                        let u = (p - front).dot(&edge) / edge.norm_squared();
                        let end = if i == last { 1.0 - 1e-9 } else { 1.0 };
                        let on = line_distance(p, &front, &back) <= 1e-9 * edge.norm();
                        (on && (0.0..end).contains(&u))
                            .then(|| ((t, side), (i..=last).map(|k| back_of(k).1).collect()))
                    })
                })
            })
        };
        // the leg runs straight from the corner to the end: followed only where the
        // edges it runs along are straight there (a flat body's edge), so that it
        // lies on their side legs, whose load points it then does not disturb
        let straight = |from: &Vec3, path: &[Vec3]| {
            let Some(to) = path.last() else {
                return true;
            };
            let length = (to - from).norm();
            path.iter()
                .all(|p| line_distance(p, from, to) <= 1e-9 * length)
        };
        let corner = |at: (usize, usize)| te_corner(&te, at);
        let source = |own: (usize, usize)| {
            // a chain of edges ends within as many steps as there are wings
            let mut at = own;
            let mut path = Vec::new();
            for _ in 0..self.wings.len() {
                match on_edge(&corner(at), self.strips[at.0].wing) {
                    Some((next, behind)) => {
                        at = next;
                        path.extend(behind);
                    }
                    None => break,
                }
            }
            if straight(&corner(own), &path) {
                at
            } else {
                own
            }
        };
        (0..self.strips.len())
            .map(|s| [source((s, 0)), source((s, 1))])
            .collect()
    }
}

/// How the strips' wakes begin ([`Lattice::te_vertices`]).
#[derive(Debug, Clone, PartialEq)]
pub struct TeVertices {
    /// Per strip, the indices of its wake's first vertices `[a, b]` among the
    /// distinct ones ([`shared_vertices`]).
    pub strips: Vec<[usize; 2]>,
    /// The number of distinct vertices.
    pub count: usize,
    /// [`Lattice::te_sources`].
    pub sources: Vec<[(usize, usize); 2]>,
}

impl TeVertices {
    /// One point per distinct vertex from the strips' trailing-edge corner values
    /// `(a, b)` (positions or velocities, in any geometry): [`vertex_values`] of
    /// those the wakes begin at ([`follow`]).
    pub fn values(&self, te: &[(Vec3, Vec3)]) -> Vec<Vec3> {
        vertex_values(&self.strips, self.count, &follow(&self.sources, te))
    }
}

/// The trailing-edge corner values `te` with each corner's replaced by that of
/// its source ([`Lattice::te_sources`]).
pub fn follow(sources: &[[(usize, usize); 2]], te: &[(Vec3, Vec3)]) -> Vec<(Vec3, Vec3)> {
    sources
        .iter()
        .map(|&[a, b]| (te_corner(te, a), te_corner(te, b)))
        .collect()
}

/// Corner `side` (0 a, 1 b) of strip `s` among the trailing-edge corner values `te`.
fn te_corner(te: &[(Vec3, Vec3)], (s, side): (usize, usize)) -> Vec3 {
    if side == 0 {
        te[s].0
    } else {
        te[s].1
    }
}

impl Lattice {
    /// The planform of control `k` aft of its hinge line.
    pub fn control_planform(&self, k: usize) -> ControlPlanform {
        let (mut area, mut span) = (0.0, 0.0);
        let (mut left, mut right) = (false, false);
        for (i, p) in self.panels.iter().enumerate() {
            let Some(h) = p
                .hinge
                .as_ref()
                .filter(|h| h.drives.iter().any(|d| d.control == k))
            else {
                continue;
            };
            area += p.area();
            let first_flap_row = i == self.strips[p.strip].panels.start
                || self.panels[i - 1].hinge.as_ref() != Some(h);
            if first_flap_row {
                span += (p.corners[1] - p.corners[0]).dot(&h.axis).abs() / h.axis.norm();
            }
            if p.is_left() {
                left = true;
            } else {
                right = true;
            }
        }
        ControlPlanform {
            area,
            chord: area / span,
            mirrored: left && right,
        }
    }

    /// The vortex-ring lattice of an aircraft (thesis 3.2.2-3.2.4; the construction
    /// is in the module doc of `build`).
    pub fn from_aircraft(aircraft: &Aircraft) -> Result<Lattice> {
        build::lattice(aircraft).map_err(|e| Error::Geometry(format!("{}: {e}", aircraft.label())))
    }
}

/// Checks that `inputs` fit `lattice` (one deflection per control) and are finite.
pub fn validate_inputs(lattice: &Lattice, inputs: &Inputs) -> Result<()> {
    if inputs.deflections.len() != lattice.controls.len() {
        return Err(Error::Value(format!(
            "{} control deflections given, the aircraft has {} controls ({})",
            inputs.deflections.len(),
            lattice.controls.len(),
            lattice
                .controls
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    let named = [
        ("u, v, w", &inputs.velocity),
        ("p, q, r", &inputs.rates),
        ("phi, theta, psi", &inputs.attitude),
        ("wind (north, east, down)", &inputs.wind_ned),
        ("gust_u, gust_v, gust_w", &inputs.gust_velocity),
        ("gust_p, gust_q, gust_r", &inputs.gust_rates),
    ];
    for (name, v) in named {
        if v.iter().any(|x| !x.is_finite()) {
            return Err(Error::Value(format!("input {name} = {v:?} is not finite")));
        }
    }
    if !inputs.altitude.is_finite() {
        return Err(Error::Value(format!(
            "input altitude = {} is not finite",
            inputs.altitude
        )));
    }
    for (c, d) in lattice.controls.iter().zip(&inputs.deflections) {
        if !d.is_finite() {
            return Err(Error::Value(format!(
                "input delta_{} = {d} is not finite",
                c.name
            )));
        }
    }
    Ok(())
}

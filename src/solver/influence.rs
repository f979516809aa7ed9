//! Vortex rings of the wing (3.2.3) and the influence matrix (Eq. 3.12-3.13).
//!
//! Ring of panel i of a strip: front (bound) segment at the panel quarter chord (the
//! points 1/4 along each side edge from the front to the back corner), back segment
//! = front segment of panel i+1, so the rings of a strip close exactly; the
//! trailing-edge ring closes at the trailing edge. In the unsteady solution it goes
//! on behind it (Eq. 3.7) by its *near wake*: a quadrilateral of the same strength
//! from the trailing edge to the trailing edge shifted by a per-corner offset (K
//! times the local air velocity times dt), whose front edge cancels the ring's back
//! edge, so the ring's sides stay on the panel and bend into the local flow at the
//! trailing edge ([`Rings::near_wake`]). In the steady solution there is none: the
//! wake ring of equal strength behind the trailing edge cancels the back segment.
//! Either wake begins at the trailing-edge vertices the strips share
//! ([`Rings::te_anchors`], bridged where a deflected control parts them,
//! [`Rings::bridge`]). Collocation point
//! at 3/4 chord on the panel mid line, normal n = unit((c2-c0) x (c1-c3)), area
//! |(c2-c0) x (c1-c3)|/2. Ring corners run front_a -> front_b -> back_b -> back_a:
//! a positive strength gives downwash inside the ring and lift along +n.

use crate::error::{Error, Result};
use crate::kernel::{self, Segments};
use crate::lattice::{Lattice, TeVertices};
use crate::maths::bilinear;
use crate::maths::{line_distance, Vec3};
use crate::solver::sources::{eps_of, segment_distance, Surfaces};
use nalgebra::{DMatrix, DVector, Dyn, LU};
use rayon::prelude::*;
use rustc_hash::FxHashMap as HashMap;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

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
    /// The compressibility stretch the corners and collocation points carry.
    #[serde(default)]
    pub stretch: Stretch,
    /// Near-wake offsets `[a, b]` of each strip's trailing-edge corners (empty:
    /// none, the steady solution and the start of an unsteady one).
    #[serde(default)]
    pub te_offsets: Vec<[Vec3; 2]>,
    /// What the loads leave out of the velocity at each ring's side load points
    /// ([`SideLinks`]): a property of the undeflected lattice, computed once per
    /// lattice and shared by every rebuild of its rings.
    #[serde(default)]
    pub side_links: Arc<SideLinks>,
    /// The encounter core of the near wakes where they act on other surfaces
    /// ([`NearWakeEncounter`]; None: the plain law everywhere).
    #[serde(default)]
    pub encounter: Option<NearWakeEncounter>,
    /// Where each strip's wake begins before its near-wake offset: the shared
    /// trailing-edge vertices `[a, b]` ([`crate::lattice::Lattice::te_vertices`],
    /// placed by [`crate::lattice::TeVertices::values`]). Bitwise the strip's own
    /// corners but at the side edge of a deflected control surface, where the
    /// trailing-edge rings of both neighbours bridge half the deflection gap to
    /// them ([`Rings::bridge`]), so that the steady and the unsteady solutions,
    /// whose wakes join there, shed the same vortex system, symmetric for a
    /// symmetric deflection; and at a corner on another wing's side edge, whose
    /// wake begins where that edge ends ([`crate::lattice::Lattice::te_sources`]):
    /// the bridge is then the trailing leg along the edge.
    #[serde(default)]
    pub te_anchors: Vec<[Vec3; 2]>,
}

/// The encounter core of 3.3.6 on the near wakes ([`Rings::near_wake`]): their
/// two legs along the flow are wake segments, so at the points of a surface other
/// than the one that shed them they take the encounter core 2 q(k eps) - q(2 k
/// eps) of Eq. 3.25 ([`Surfaces::encounter_core`], eps the shedding surface's core
/// length), as the rest of the wake does. Their spanwise edges keep the plain law
/// of the segments they cancel: the front edge the trailing-edge ring's back edge,
/// the back edge the wake's attached row (only the sum, the vorticity shed in the
/// step, is physical; src/solver/wake.rs): cored alone, the back edge left a
/// spanwise vortex of the trailing-edge strength's core difference at the tail
/// (the transport's settled Cn in sideslip 0.21 % off the steady solver's). On
/// its own surface, and on those touching it ([`Surfaces::touch`]), a near wake is
/// plain, as the wing's rings are.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NearWakeEncounter {
    /// Surface of each panel ([`Surfaces::of_panel`]).
    pub surface: Vec<usize>,
    /// Surface of each strip.
    pub strip_surface: Vec<usize>,
    /// Which surfaces touch ([`Surfaces::touch`]): a near wake is plain on
    /// its own surface and on those touching it (empty in states written before:
    /// its own surface only).
    #[serde(default)]
    pub touch: Vec<Vec<bool>>,
    /// Core length of each strip's near wake on the other surfaces: its surface's
    /// [`Surfaces::eps`].
    pub eps: Vec<f64>,
    /// Core factor k_encounter.
    pub k: f64,
}

impl NearWakeEncounter {
    /// The encounter of `surfaces` with core factor `k`; None with one surface or
    /// k = 0 (the plain law).
    pub fn of(surfaces: &Surfaces, k: f64) -> Option<NearWakeEncounter> {
        (surfaces.any_apart() && k > 0.0).then(|| NearWakeEncounter {
            surface: surfaces.of_panel.clone(),
            strip_surface: surfaces.of_strip.clone(),
            touch: surfaces.touch.clone(),
            eps: surfaces.of_strip.iter().map(|&t| surfaces.eps[t]).collect(),
            k,
        })
    }

    /// Whether strip `s`'s near wake acts on surface `on` by the plain law: on its
    /// own surface and on those touching it (its own only in states written
    /// before `touch`).
    fn plain(&self, s: usize, on: usize) -> bool {
        let from = self.strip_surface[s];
        self.touch.get(from).map_or(from == on, |row| row[on])
    }
}

/// The Prandtl-Glauert-Goethert map of the lattice (Goethert's rule): the linear
/// subsonic flow at Mach M about a wing is, to first order in the thickness, camber
/// and angles, the incompressible flow about the wing stretched by 1/beta =
/// 1/sqrt(1 - M^2) along x at the same angles, with the same circulation, so the
/// same forces (each panel's pressure coefficient is 1/beta times the stretched
/// wing's, on an area beta times smaller) and moment arms shortened by beta in x.
/// The solver therefore works on the stretched points and keeps the physical
/// normals (the same angles: the slopes of camber, twist and deflected controls are
/// not flattened by the stretch) and the physical areas; kinematic velocities and
/// moment arms are taken at the physical points ([`Stretch::physical`]).
///
/// The stretch is along the aircraft's x axis, not along the air-relative velocity:
/// the lattice stays fixed while the angles change (the influence matrix is
/// rebuilt only when the Mach number moves), and the two differ by terms of second
/// order in the angles, which the linear theory neglects anyway.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Stretch {
    /// x of the plane that stays in place (the reference point) [m].
    pub origin: f64,
    /// 1 / beta (1: incompressible).
    pub factor: f64,
}

impl Default for Stretch {
    fn default() -> Stretch {
        Stretch::NONE
    }
}

impl Stretch {
    /// No stretch (incompressible flow).
    pub const NONE: Stretch = Stretch {
        origin: 0.0,
        factor: 1.0,
    };

    /// The stretch of `lattice` for compressibility factor `beta` (about the
    /// reference point).
    pub fn of(lattice: &Lattice, beta: f64) -> Stretch {
        if beta == 1.0 {
            return Stretch::NONE;
        }
        Stretch {
            origin: lattice.reference.point.x,
            factor: 1.0 / beta,
        }
    }

    /// Point `p` of the physical aircraft in the stretched space.
    pub fn apply(&self, p: &Vec3) -> Vec3 {
        if self.factor == 1.0 {
            return *p;
        }
        Vec3::new(self.origin + (p.x - self.origin) * self.factor, p.y, p.z)
    }

    /// Point `p` of the stretched space on the physical aircraft.
    pub fn physical(&self, p: &Vec3) -> Vec3 {
        if self.factor == 1.0 {
            return *p;
        }
        Vec3::new(self.origin + (p.x - self.origin) / self.factor, p.y, p.z)
    }
}

impl Rings {
    /// Rings of `lattice` with panel corners `corners` (the lattice's, or deflected
    /// and deformed ones), the trailing-edge ring of strip s continued by a near
    /// wake reaching `te_offsets[s]` behind its trailing-edge corners `[a, b]`
    /// (empty: none).
    pub fn new(
        lattice: &Lattice,
        corners: Vec<[Vec3; 4]>,
        te_offsets: &[[Vec3; 2]],
    ) -> Result<Rings> {
        let te_vertices = lattice.te_vertices();
        Rings::stretched(lattice, corners, te_offsets, Stretch::NONE, &te_vertices)
    }

    /// [`Rings::new`] in the compressibility `stretch`'s space: the panel and ring
    /// corners and the collocation points stretched (the near-wake offsets added
    /// after the stretch), the normals, areas and core sizes eps of the physical
    /// panels; `te_vertices` is the lattice's [`Lattice::te_vertices`] (made
    /// once per lattice by the caller, not at every rebuild).
    pub fn stretched(
        lattice: &Lattice,
        corners: Vec<[Vec3; 4]>,
        te_offsets: &[[Vec3; 2]],
        stretch: Stretch,
        te_vertices: &TeVertices,
    ) -> Result<Rings> {
        let links = Arc::new(SideLinks::of(lattice));
        Rings::stretched_linked(lattice, corners, te_offsets, stretch, te_vertices, links)
    }

    /// [`Rings::stretched`] with the lattice's [`SideLinks`] computed before
    /// (`links` must be `SideLinks::of(lattice)`): what a simulation does on every
    /// rebuild of its rings, e.g. when controls move, with both made once.
    pub fn stretched_linked(
        lattice: &Lattice,
        corners: Vec<[Vec3; 4]>,
        te_offsets: &[[Vec3; 2]],
        stretch: Stretch,
        te_vertices: &TeVertices,
        links: Arc<SideLinks>,
    ) -> Result<Rings> {
        let n = lattice.panels.len();
        if links.twins.len() != n || links.junctions.len() != n {
            return Err(Error::Geometry(format!(
                "side links of {} panels for {n} panels",
                links.twins.len()
            )));
        }
        if corners.len() != n {
            return Err(Error::Geometry(format!(
                "{} panel corner sets for {n} panels",
                corners.len()
            )));
        }
        if !(te_offsets.is_empty() || te_offsets.len() == lattice.strips.len()) {
            return Err(Error::Geometry(format!(
                "{} trailing-edge offsets for {} strips",
                te_offsets.len(),
                lattice.strips.len()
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
            stretch,
            te_offsets: te_offsets.to_vec(),
            side_links: links,
            encounter: None,
            te_anchors: Vec::with_capacity(lattice.strips.len()),
        };
        // ring corners from the stretched panel corners (the quarter points are
        // affine combinations, so this is the stretch of the physical rings)
        let physical = corners;
        let corners: Vec<[Vec3; 4]> = physical
            .iter()
            .map(|c| c.map(|p| stretch.apply(&p)))
            .collect();
        for (s, strip) in lattice.strips.iter().enumerate() {
            if strip.panels.is_empty() || strip.panels.end > n {
                return Err(Error::Geometry(format!(
                    "strip {s} has no valid panel range"
                )));
            }
            for i in strip.panels.clone().skip(1) {
                rings.upstream[i] = Some(i - 1);
            }
            rings.te_panel.push(strip.panels.end - 1);
        }
        let ring_of = ring_corners(lattice, &corners);
        for (i, (c, s)) in physical.iter().zip(&corners).enumerate() {
            let cross = (c[2] - c[0]).cross(&(c[1] - c[3]));
            let norm = cross.norm();
            if !(norm > 0.0 && norm.is_finite()) {
                return Err(Error::Geometry(format!(
                    "panel {i} (strip {}, row {}) has zero area",
                    lattice.panels[i].strip, lattice.panels[i].row
                )));
            }
            let mut normal = cross / norm;
            let tilt = lattice.panels[i].camber_tilt;
            if tilt != 0.0 {
                // Turned about the spanwise axis towards minus the chord direction.
                let aft = (c[3] + c[2]) - (c[0] + c[1]);
                let chord = (aft - normal * normal.dot(&aft)).normalize();
                let (st, ct) = tilt.sin_cos();
                normal = normal * ct - chord * st;
            }
            rings.normal.push(normal);
            rings.area.push(0.5 * norm);
            rings.eps.push(eps_of(c));
            let strip = &lattice.strips[lattice.panels[i].strip];
            rings
                .colloc
                .push(bilinear(s, strip.colloc_chord, strip.colloc_span));
        }
        let te: Vec<(Vec3, Vec3)> = rings
            .te_panel
            .iter()
            .map(|&j| (corners[j][3], corners[j][2]))
            .collect();
        let vertex = te_vertices.values(&te);
        rings.te_anchors = te_vertices
            .strips
            .iter()
            .map(|v| v.map(|k| vertex[k]))
            .collect();
        rings.corners = ring_of;
        rings.panel_corners = corners;
        Ok(rings)
    }

    /// The same rings with the near-wake `encounter` core.
    pub fn with_encounter(mut self, encounter: Option<NearWakeEncounter>) -> Rings {
        self.encounter = encounter;
        self
    }

    /// Surface of each collocation point (empty without encounter core).
    pub fn colloc_surfaces(&self) -> Vec<usize> {
        self.encounter
            .as_ref()
            .map_or_else(Vec::new, |e| e.surface.clone())
    }

    /// Surface of each load point ([`crate::solver::loads::load_points`]: three per
    /// panel; empty without encounter core).
    pub fn load_point_surfaces(&self) -> Vec<usize> {
        self.encounter.as_ref().map_or_else(Vec::new, |e| {
            e.surface.iter().flat_map(|&t| [t; 3]).collect()
        })
    }

    /// What the encounter core changes in the velocity per unit strength of strip
    /// `s`'s near wake at `p`, a point of surface `on`: its legs with the
    /// encounter core minus the same without core ([`NearWakeEncounter`]); zero on
    /// its own surface, without near wake or without encounter core.
    fn near_wake_encounter(&self, s: usize, p: &Vec3, on: usize) -> Vec3 {
        let (Some(e), Some(q)) = (&self.encounter, self.near_wake(s)) else {
            return Vec3::zeros();
        };
        if e.plain(s, on) {
            return Vec3::zeros();
        }
        let core = e.k * e.eps[s];
        [1, 3]
            .into_iter()
            .map(|i| kernel::encounter_change(p, &q[i], &q[(i + 1) % 4], core))
            .sum()
    }

    /// [`Rings::near_wake_encounter`] of the trailing-edge rings among `which`
    /// with the strengths `gamma`, summed at `points` (on the surfaces `on`): the
    /// change the encounter core makes to the velocity of these rings there.
    /// Per target surface, the legs of the near wakes that act on it with the
    /// encounter core form one field, evaluated by the vectorised sums
    /// ([`kernel::Field::induced`], combined by [`Surfaces::encounter_core`]) as
    /// 2 q(k eps) - q(2 k eps) - q(0): the law of
    /// [`kernel::encounter_change`] per leg, rounded differently (the three sums
    /// are formed apart), each point's sum in a fixed order.
    pub fn near_wake_encounter_sum(
        &self,
        which: impl Iterator<Item = usize>,
        gamma: &[f64],
        points: &[Vec3],
        on: &[usize],
    ) -> Vec<Vec3> {
        let mut out = vec![Vec3::zeros(); points.len()];
        let strip = self.te_strips();
        let near: Vec<(usize, f64)> = which.filter_map(|j| Some((strip[j]?, gamma[j]))).collect();
        let Some(e) = &self.encounter else {
            return out;
        };
        if self.te_offsets.is_empty() || near.is_empty() || on.len() != points.len() {
            return out;
        }
        let mut targets: Vec<usize> = on.to_vec();
        targets.sort_unstable();
        targets.dedup();
        for t in targets {
            let mut legs = kernel::Field::default();
            for &(s, g) in &near {
                if let (false, Some(q)) = (e.plain(s, t), self.near_wake(s)) {
                    for i in [1, 3] {
                        legs.push(&q[i], &q[(i + 1) % 4], g, e.eps[s]);
                    }
                }
            }
            if legs.is_empty() {
                continue;
            }
            let index: Vec<usize> = (0..points.len()).filter(|&i| on[i] == t).collect();
            let at: Vec<Vec3> = index.iter().map(|&i| points[i]).collect();
            let cored = Surfaces::encounter_core(e.k, |k| legs.induced(&at, k));
            let plain = legs.induced(&at, 0.0);
            for (n, &i) in index.iter().enumerate() {
                out[i] = cored[n] - plain[n];
            }
        }
        out
    }

    pub fn len(&self) -> usize {
        self.corners.len()
    }

    pub fn is_empty(&self) -> bool {
        self.corners.is_empty()
    }

    /// The wing's ring edges as merged segments with the strengths `gamma`.
    pub fn segments(&self, gamma: &[f64]) -> Segments {
        self.segments_of(0..self.len(), gamma)
    }

    /// The edges of the rings `which` (with their bridges and near wakes) as
    /// merged segments with the strengths `gamma`.
    pub fn segments_of(&self, which: impl Iterator<Item = usize>, gamma: &[f64]) -> Segments {
        let strip = self.te_strips();
        let mut set = kernel::SegmentSet::new();
        for j in which {
            set.add_ring(&self.corners[j], gamma[j], self.eps[j]);
            if let Some(s) = strip[j] {
                for q in self.bridge(s).into_iter().chain(self.near_wake(s)) {
                    set.add_ring(&q, gamma[j], self.eps[j]);
                }
            }
        }
        set.finish()
    }

    /// The bridge of strip `s`'s trailing-edge ring from its own trailing-edge
    /// corners to the shared wake vertices, `[te_a, te_b, anchor_b, anchor_a]` of
    /// the ring's strength, where they differ ([`Rings::te_anchors`]; None
    /// elsewhere). Part of the wing, of its law (no encounter core), free of force
    /// like the wake.
    pub fn bridge(&self, s: usize) -> Option<[Vec3; 4]> {
        let c = &self.corners[self.te_panel[s]];
        let [aa, ab] = self.te_anchors[s];
        (!(same_bits(&aa, &c[3]) && same_bits(&ab, &c[2]))).then_some([c[3], c[2], ab, aa])
    }

    /// The near wake of strip `s`'s trailing-edge ring (module doc), a ring
    /// `[anchor_a, anchor_b, anchor_b + offset_b, anchor_a + offset_a]` of the
    /// trailing-edge ring's strength from where the wake begins
    /// ([`Rings::te_anchors`]); None without offsets.
    pub fn near_wake(&self, s: usize) -> Option<[Vec3; 4]> {
        let [oa, ob] = self.te_offsets.get(s)?;
        let [aa, ab] = self.te_anchors[s];
        Some([aa, ab, ab + ob, aa + oa])
    }

    /// The back corners `(a, b)` of strip `s`'s trailing-edge ring with its
    /// bridge and near wake: where the free wake begins.
    pub fn back_corners(&self, s: usize) -> (Vec3, Vec3) {
        let [aa, ab] = self.te_anchors[s];
        match self.te_offsets.get(s) {
            Some([oa, ob]) => (aa + oa, ab + ob),
            None => (aa, ab),
        }
    }

    /// The strip of each panel that is a trailing-edge panel (None for the others).
    fn te_strips(&self) -> Vec<Option<usize>> {
        let mut strip = vec![None; self.len()];
        for (s, &j) in self.te_panel.iter().enumerate() {
            strip[j] = Some(s);
        }
        strip
    }

    /// The velocity that the loads leave out at the load point of side b (`side`
    /// 0) or a (1) of ring `i` with the strengths `gamma` ([`SideLinks`]): that of
    /// its twins, and of its junction legs the part a Rankine core of their radius
    /// removes, 1 - (d / r)^2 of their plain velocity within r (d the distance of
    /// the point from the leg as it lies now). Zero where the ring has no links.
    pub fn side_excluded(&self, i: usize, side: usize, gamma: &[f64]) -> Vec3 {
        let links = &self.side_links;
        let (Some(twins), Some(junctions)) = (links.twins.get(i), links.junctions.get(i)) else {
            return Vec3::zeros();
        };
        let (point, _) = self.load_segments(i)[side + 1];
        let plain = |j: usize, e: usize| {
            let c = &self.corners[j];
            (
                kernel::segment(&point, &c[e], &c[(e + 1) % 4], gamma[j], 0.0),
                c,
            )
        };
        let twin: Vec3 = twins[side].iter().map(|&(j, e)| plain(j, e).0).sum();
        let junction: Vec3 = junctions[side]
            .iter()
            .map(|&(j, e, r)| {
                let (v, c) = plain(j, e);
                let d = segment_distance(&point, &c[e], &c[(e + 1) % 4]);
                v * (1.0 - (d / r).powi(2)).max(0.0)
            })
            .sum();
        twin + junction
    }

    /// Midpoint and vector of the bound (front) segment and of the two side
    /// segments of ring `i`: `[(front), (side b: front_b -> back_b), (side a:
    /// back_a -> front_a)]`. A trailing-edge ring's sides end at the trailing edge:
    /// its near wake (Eq. 3.7) is free of force, as the steady wake is.
    pub fn load_segments(&self, i: usize) -> [(Vec3, Vec3); 3] {
        let c = &self.corners[i];
        let seg = |p: &Vec3, q: &Vec3| ((p + q) * 0.5, q - p);
        [seg(&c[0], &c[1]), seg(&c[1], &c[2]), seg(&c[3], &c[0])]
    }
}

/// Ring corners `[front_a, front_b, back_b, back_a]` of every panel of `lattice`
/// from the panel corners `corners` (module doc): the front segment on the panel's
/// quarter chord, the back segment on the next panel's, the trailing-edge ring closed
/// at the trailing edge. The strips' panel ranges must be valid.
fn ring_corners(lattice: &Lattice, corners: &[[Vec3; 4]]) -> Vec<[Vec3; 4]> {
    let quarter = |c: &[Vec3; 4]| [c[0] + (c[3] - c[0]) * 0.25, c[1] + (c[2] - c[1]) * 0.25];
    let mut ring_of = vec![[Vec3::zeros(); 4]; corners.len()];
    for strip in &lattice.strips {
        for i in strip.panels.clone() {
            let c = &corners[i];
            let [fa, fb] = quarter(c);
            let [bb, ba] = if i + 1 < strip.panels.end {
                let [na, nb] = quarter(&corners[i + 1]);
                [nb, na]
            } else {
                [c[2], c[3]]
            };
            ring_of[i] = [fa, fb, bb, ba];
        }
    }
    ring_of
}

/// What the loads leave out of the velocity at the side load points of each ring
/// (Katz-Plotkin side-segment forces, [`crate::solver::loads::compute`]), found once
/// in the undeflected lattice: per ring and side (0: side b, 1: side a) the
/// `(ring, edge)` segments of other strips lying on the same vortex line
/// ([`side_twins`], left out entirely), and the `(ring, edge, radius)` side legs of
/// other surfaces' strips that pass within a strip width of the load point
/// ([`junction_legs`], seen through a Rankine core of that radius).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SideLinks {
    pub twins: Vec<[Vec<(usize, usize)>; 2]>,
    pub junctions: Vec<[Vec<(usize, usize, f64)>; 2]>,
}

impl SideLinks {
    /// The links of `lattice` (its strips' panel ranges must be valid).
    pub fn of(lattice: &Lattice) -> SideLinks {
        let reference: Vec<[Vec3; 4]> = lattice.panels.iter().map(|p| p.corners).collect();
        let ring = ring_corners(lattice, &reference);
        let twins = side_twins(lattice, &reference, &ring);
        let junctions = junction_legs(lattice, &reference, &ring, &twins);
        SideLinks { twins, junctions }
    }
}

/// The twins of [`SideLinks`]: the segments that the cut-off of 3.3.6 silences at the side load points of the
/// undeflected lattice, from the rings of the strips that share the edge: per ring,
/// the `(ring, edge)` pairs (edge e runs from corner e to corner e + 1) at the load
/// point of its side b (index 0) and of its side a (index 1). Strips share an edge
/// when their side edges (leading- to trailing-edge point) lie on one line and
/// overlap: neighbours in a wing, the two halves of a symmetric wing at its root, a
/// wing root on a fuselage's side edge. Along a shared edge their side legs are
/// collinear (bitwise equal where both sides have one chordwise layout, on a flat
/// edge at a T-junction), and at a T-junction a load point may sit on a corner of
/// the other side's rings; in the lattice as built each of these segments induces
/// nothing at that point. When a control turns one side and not the other (or both
/// about different hinges) they part by O(delta) and would induce O(1/delta) there
/// (the mutual induction of lines standing for one vortex sheet): the loads leave
/// them out ([`crate::solver::loads::compute`]), so they stay continuous in the
/// deflection.
fn side_twins(
    lattice: &Lattice,
    reference: &[[Vec3; 4]],
    ring: &[[Vec3; 4]],
) -> Vec<[Vec<(usize, usize)>; 2]> {
    let mut twins = vec![[Vec::new(), Vec::new()]; reference.len()];
    // within the cut-off of the segment a -> b and between its end points
    let silenced = |p: &Vec3, a: &Vec3, b: &Vec3| {
        let (r0, r1, r2) = (b - a, p - a, p - b);
        let cut = kernel::CUTOFF;
        r1.norm() < cut
            || r2.norm() < cut
            || (r1.cross(&r2).norm() < cut * r0.norm()
                && (0.0..=r0.norm_squared()).contains(&r1.dot(&r0)))
    };
    // side edges (strip, side, leading-edge point, trailing-edge point); side 0 is
    // b (corners 1 and 2), side 1 is a (corners 0 and 3)
    let edges: Vec<(usize, usize, Vec3, Vec3)> = lattice
        .strips
        .iter()
        .enumerate()
        .flat_map(|(s, strip)| {
            let (first, last) = (
                &reference[strip.panels.start],
                &reference[strip.panels.end - 1],
            );
            [(s, 0, first[1], last[2]), (s, 1, first[0], last[3])]
        })
        .collect();
    let shared = |(_, _, a, b): &(usize, usize, Vec3, Vec3),
                  (_, _, c, d): &(usize, usize, Vec3, Vec3)| {
        let chord = b - a;
        let tol = 1e-9 * chord.norm().max((d - c).norm());
        let off = |x: &Vec3| (x - a).cross(&chord).norm() / chord.norm();
        let t = |x: &Vec3| (x - a).dot(&chord) / chord.norm_squared();
        let (u, v) = (t(c).min(t(d)), t(c).max(t(d)));
        off(c) <= tol && off(d) <= tol && v.min(1.0) - u.max(0.0) > 1e-9
    };
    for x in &edges {
        for y in edges.iter().filter(|y| y.0 != x.0 && shared(x, y)) {
            let (u, v) = if x.1 == 0 { (1, 2) } else { (3, 0) };
            for i in lattice.strips[x.0].panels.clone() {
                let m = (ring[i][u] + ring[i][v]) * 0.5;
                for j in lattice.strips[y.0].panels.clone() {
                    for e in 0..4 {
                        if silenced(&m, &ring[j][e], &ring[j][(e + 1) % 4]) {
                            twins[i][x.1].push((j, e));
                        }
                    }
                }
            }
        }
    }
    twins
}

/// Spanwise width of the panel with corners `c`: the side-to-side distance across
/// its chord (the junction radius is half the narrower of two such widths).
pub(crate) fn spanwise_width(c: &[Vec3; 4]) -> f64 {
    let across = ((c[1] + c[2]) - (c[0] + c[3])) * 0.5;
    let chord = ((c[3] + c[2]) - (c[0] + c[1])).normalize();
    (across - chord * across.dot(&chord)).norm()
}

/// The junction legs of [`SideLinks`]. Where a surface's side edge meets another
/// surface's (a wing root on a lifting fuselage's side edge, a fin on it) without
/// lying on it, e.g. a root chord inclined against a flat body, the two edges'
/// chordwise vortex legs cross or run side by side at a distance that goes to zero
/// where they meet, and a leg passing millimetres from the other's load point
/// induces Gamma / (2 pi d) there (on `b737.avl`, whose inclined wing root meets
/// the flat fuselage's edge at its leading edge, 2 mm): loads that diverge as the
/// inclination goes to zero although the edges then coincide, where the twins of
/// [`side_twins`] silence the pair. Physically the two legs are one line of
/// vorticity, the junction, carrying their net circulation (the forces of both
/// legs, rho Gamma V x dl, add to that of the net strength): a lattice resolves the
/// velocity at a side leg only beyond the spacing of the chordwise vorticity it
/// stands for, spread over the strips beside the leg, and no finer than the
/// narrower of the two strips that meet there. So the side legs of another
/// surface's ring j at a side load point of ring i are seen through a Rankine core
/// of radius r = min(w_i, w_j) / 2, half the narrower of the two panels' spanwise
/// widths (across their chords): the plain law beyond r, within r the plain
/// velocity times (d / r)^2 (d the distance from the point to the segment), which
/// is zero on the leg, as for twins, and continuous in the geometry. The next leg
/// of either strip lies a whole strip width from the point, outside the core. The
/// same holds for the spanwise segments of the other surface's rings that end on
/// the edge, where they join its vorticity: a fin standing on a body's side edge
/// with another chordwise layout puts the ends of its bound segments anywhere along
/// it (on `d81.avl` 3.7e-5 m from a load point of the fuselage's edge, inducing 10
/// 600 m/s there by the plain law). A trailing-edge ring's back segment is left
/// out of the list: the wake's attached edge, not in it, cancels it.
/// Listed per ring and side: the `(ring, edge, r)` legs within 2 r of the load
/// point in the undeflected lattice (so that moved controls stay inside the list's
/// reach), the twins excluded. A lattice whose surfaces meet only along common
/// edges (or not at all) has none, its loads unchanged.
fn junction_legs(
    lattice: &Lattice,
    reference: &[[Vec3; 4]],
    ring: &[[Vec3; 4]],
    twins: &[[Vec<(usize, usize)>; 2]],
) -> Vec<[Vec<(usize, usize, f64)>; 2]> {
    let w: Vec<f64> = reference.iter().map(spanwise_width).collect();
    // per strip: bounding box of its rings and its widest panel
    let boxes: Vec<(Vec3, Vec3, f64)> = lattice
        .strips
        .iter()
        .map(|strip| {
            let mut lo = Vec3::repeat(f64::INFINITY);
            let mut hi = Vec3::repeat(f64::NEG_INFINITY);
            let mut wide = 0.0f64;
            for i in strip.panels.clone() {
                for p in &ring[i] {
                    lo = lo.inf(p);
                    hi = hi.sup(p);
                }
                wide = wide.max(w[i]);
            }
            (lo, hi, wide)
        })
        .collect();
    let near = |s: usize, t: usize| {
        let (a, b) = (&boxes[s], &boxes[t]);
        let reach = a.2 + b.2;
        (0..3).all(|k| a.0[k] <= b.1[k] + reach && b.0[k] <= a.1[k] + reach)
    };
    (0..reference.len())
        .into_par_iter()
        .map(|i| {
            let s = lattice.panels[i].strip;
            let mut out = [Vec::new(), Vec::new()];
            for (side, (u, v)) in [(1, 2), (3, 0)].into_iter().enumerate() {
                let p = (ring[i][u] + ring[i][v]) * 0.5;
                // on the line of this side (within 1e-9 of its length)
                let (a, b) = (&ring[i][u], &ring[i][v]);
                let on_line = |q: &Vec3| line_distance(q, a, b) <= 1e-9 * (b - a).norm();
                let others = lattice
                    .strips
                    .iter()
                    .enumerate()
                    .filter(|&(t, strip)| strip.wing != lattice.strips[s].wing && near(s, t));
                for (_, strip) in others {
                    for j in strip.panels.clone() {
                        let r = 0.5 * w[i].min(w[j]);
                        // the side legs, and the spanwise segments that end on
                        // the side's line (a trailing-edge ring's back edge aside:
                        // the wake's attached edge cancels it)
                        let te = j + 1 == strip.panels.end;
                        for e in 0..4 {
                            let (q0, q1) = (&ring[j][e], &ring[j][(e + 1) % 4]);
                            let spanwise = e % 2 == 0;
                            if spanwise && ((te && e == 2) || !(on_line(q0) || on_line(q1))) {
                                continue;
                            }
                            let d = segment_distance(&p, q0, q1);
                            if d < 2.0 * r && !twins[i][side].contains(&(j, e)) {
                                out[side].push((j, e, r));
                            }
                        }
                    }
                }
            }
            out
        })
        .collect()
}

/// Velocity per unit strength of the rings `cols` (with their near wakes) at
/// `points`, without core: `out[i][c]` = ring `cols[c]` at point i. Vectorised over
/// the points ([`kernel::Field::ring_sums`]); every entry is the four-segment sum of
/// [`kernel::ring`] (same law and cut-off, rounding of the last bits aside), plus
/// that of the near wake, and depends only on its point and its ring, so entries
/// recomputed for a changed part of the geometry are bit-identical to those of a
/// full rebuild.
///
/// With an encounter core ([`NearWakeEncounter`]) the near wakes take it at the
/// points of the other surfaces, `on` giving each point's surface (unused
/// without).
fn ring_block(rings: &Rings, cols: &[usize], points: &[Vec3], on: &[usize]) -> Vec<Vec<Vec3>> {
    let strip = rings.te_strips();
    let near: Vec<(usize, usize, [Vec3; 4])> = cols
        .iter()
        .enumerate()
        .filter_map(|(c, &j)| {
            let s = strip[j]?;
            Some((c, s, rings.near_wake(s)?))
        })
        .collect();
    let bridges: Vec<(usize, [Vec3; 4])> = cols
        .iter()
        .enumerate()
        .filter_map(|(c, &j)| Some((c, rings.bridge(strip[j]?)?)))
        .collect();
    let mut field = kernel::Field::with_capacity(4 * (cols.len() + near.len() + bridges.len()));
    let quads = cols.iter().map(|&j| &rings.corners[j]);
    let extra = near
        .iter()
        .map(|(_, _, q)| q)
        .chain(bridges.iter().map(|(_, q)| q));
    for c in quads.chain(extra) {
        for e in 0..4 {
            field.push_unchecked(&c[e], &c[(e + 1) % 4], 1.0, 0.0);
        }
    }
    let mut out = field.ring_sums(points);
    let encounter = rings.encounter.is_some();
    out.par_iter_mut().enumerate().for_each(|(i, row)| {
        for (k, (c, s, _)) in near.iter().enumerate() {
            let mut v = row[cols.len() + k];
            if encounter {
                v += rings.near_wake_encounter(*s, &points[i], on[i]);
            }
            row[*c] += v;
        }
        for (k, (c, _)) in bridges.iter().enumerate() {
            let v = row[cols.len() + near.len() + k];
            row[*c] += v;
        }
        row.truncate(cols.len());
    });
    out
}

/// Influence matrix a_ij = w_ij . n_i (Eq. 3.12): velocity of ring j with unit
/// strength at collocation point i, without core (wing on wing, 3.3.6).
pub fn matrix(rings: &Rings) -> DMatrix<f64> {
    let all: Vec<usize> = (0..rings.len()).collect();
    let v = ring_block(rings, &all, &rings.colloc, &rings.colloc_surfaces());
    DMatrix::from_fn(rings.len(), rings.len(), |i, j| {
        v[i][j].dot(&rings.normal[i])
    })
}

fn same_bits(a: &Vec3, b: &Vec3) -> bool {
    key(a) == key(b)
}

fn key(p: &Vec3) -> [u64; 3] {
    [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]
}

/// Rings of `new` whose corners or near wakes differ from those of `old` (the same
/// lattice): the columns of every influence that change with the geometry.
pub fn moved_rings(old: &Rings, new: &Rings) -> Vec<usize> {
    let strip = new.te_strips();
    let differ = |a: &[Vec3; 4], b: &[Vec3; 4]| a.iter().zip(b).any(|(a, b)| !same_bits(a, b));
    (0..new.len())
        .filter(|&j| {
            differ(&old.corners[j], &new.corners[j])
                || strip[j].is_some_and(|s| {
                    let changed = |a: Option<[Vec3; 4]>, b: Option<[Vec3; 4]>| match (a, b) {
                        (Some(a), Some(b)) => differ(&a, &b),
                        (a, b) => a.is_some() != b.is_some(),
                    };
                    changed(old.near_wake(s), new.near_wake(s))
                        || changed(old.bridge(s), new.bridge(s))
                })
        })
        .collect()
}

/// Brings `m` = [`matrix`]`(old)` to [`matrix`]`(new)` (the same lattice in a new
/// geometry, e.g. moved control surfaces) by recomputing only what changes: the
/// columns of the rings that moved and the rows of the collocation points that
/// moved or whose normal turned. The result is bit-identical to `matrix(new)`.
pub fn update_matrix(m: &mut DMatrix<f64>, old: &Rings, new: &Rings) {
    let moved = moved_rings(old, new);
    let mut still = vec![true; new.len()];
    for &j in &moved {
        still[j] = false;
    }
    let still: Vec<usize> = (0..new.len()).filter(|&j| still[j]).collect();
    let rows: Vec<usize> = (0..new.len())
        .filter(|&i| {
            !same_bits(&old.colloc[i], &new.colloc[i]) || !same_bits(&old.normal[i], &new.normal[i])
        })
        .collect();
    let on = new.colloc_surfaces();
    let v = ring_block(new, &moved, &new.colloc, &on);
    for (i, v) in v.iter().enumerate() {
        for (v, &j) in v.iter().zip(&moved) {
            m[(i, j)] = v.dot(&new.normal[i]);
        }
    }
    let points: Vec<Vec3> = rows.iter().map(|&i| new.colloc[i]).collect();
    let on: Vec<usize> = rows.iter().filter_map(|&i| on.get(i).copied()).collect();
    let v = ring_block(new, &still, &points, &on);
    for (v, &i) in v.iter().zip(&rows) {
        for (v, &j) in v.iter().zip(&still) {
            m[(i, j)] = v.dot(&new.normal[i]);
        }
    }
}

/// Velocity per unit strength of every ring of a reference geometry at a set of
/// points (the load points of Eq. 3.15), so that the wing-induced velocity there is
/// a matrix-vector product with the ring strengths instead of a Biot-Savart sum over
/// the wing's segments at every step: it is linear in the strengths and the
/// geometry is rigid between control moves. When control surfaces have moved since,
/// [`PointInfluence::velocities`] takes the part of the rings that did not move from
/// the matrix and sums the rest directly (cheaper than updating the matrix:
/// measured in docs/performance.md). Bitwise-equal points (the shared side-segment
/// midpoints of adjacent rings) share one row. Row of point k: its x, y and z
/// velocity per unit strength of rings 0..n, contiguous.
#[derive(Debug, Clone, PartialEq)]
pub struct PointInfluence {
    /// The rings the coefficients are of.
    rings: Rings,
    /// The distinct points, in order of first appearance.
    points: Vec<Vec3>,
    /// Row of each requested point.
    slot: Vec<usize>,
    /// Surface of each requested point (empty without encounter core).
    on: Vec<usize>,
    w: Vec<f64>,
}

impl PointInfluence {
    /// Influence of `rings` at `points`, on the surfaces `on` (per point; used by
    /// the near wakes' encounter core, [`NearWakeEncounter`], empty without it).
    /// Bitwise-equal points are on the same surface (touching wings are one).
    pub fn new(rings: &Rings, points: &[Vec3], on: &[usize]) -> PointInfluence {
        let (unique, slot) = distinct(points);
        let n = rings.len();
        let all: Vec<usize> = (0..n).collect();
        let mut on_unique = vec![0; if on.is_empty() { 0 } else { unique.len() }];
        for (&k, &t) in slot.iter().zip(on) {
            on_unique[k] = t;
        }
        let v = ring_block(rings, &all, &unique, &on_unique);
        let mut w = vec![0.0; 3 * n * unique.len()];
        for (v, row) in v.iter().zip(w.chunks_exact_mut((3 * n).max(1))) {
            for (j, v) in v.iter().enumerate() {
                row[j] = v.x;
                row[n + j] = v.y;
                row[2 * n + j] = v.z;
            }
        }
        PointInfluence {
            rings: rings.clone(),
            points: unique,
            slot,
            on: on.to_vec(),
            w,
        }
    }

    /// Velocities at `points` (those the influence was built for, possibly moved
    /// with the rings since) induced by `rings` (the reference rings, possibly with
    /// moved control surfaces) with strengths `gamma`. Rings that did not move
    /// ([`moved_rings`]) contribute through the coefficients at the points that did
    /// not move; the moved rings there, and every ring at the moved points, by the
    /// direct sum over their merged segments. Per point the terms come in a fixed
    /// order (the dot products with four interleaved partial sums the compiler
    /// vectorises, added in a fixed order), points are split over threads: the
    /// result does not depend on the thread count.
    pub fn velocities(&self, rings: &Rings, points: &[Vec3], gamma: &[f64]) -> Vec<Vec3> {
        let n = self.rings.len();
        if points.len() != self.slot.len() || rings.len() != n {
            return wing_velocities(rings, 0..rings.len(), gamma, points, &[]);
        }
        let moved = moved_rings(&self.rings, rings);
        let mut g = gamma.to_vec();
        for &j in &moved {
            g[j] = 0.0;
        }
        // rows whose point has not moved (bitwise), and the points that have
        let mut kept = vec![false; self.points.len()];
        let mut moved_points = Vec::new();
        let mut direct_slot = vec![usize::MAX; points.len()];
        let mut moved_index: HashMap<[u64; 3], usize> = HashMap::default();
        for (k, p) in points.iter().enumerate() {
            let row = self.slot[k];
            if same_bits(p, &self.points[row]) {
                kept[row] = true;
            } else {
                direct_slot[k] = *moved_index.entry(key(p)).or_insert_with(|| {
                    moved_points.push(*p);
                    moved_points.len() - 1
                });
            }
        }
        let dot = |row: &[f64]| {
            let mut acc = [0.0; 4];
            let (head, tail) = row.split_at(row.len() - row.len() % 4);
            let (gh, gt) = g.split_at(head.len());
            for (r, g) in head.chunks_exact(4).zip(gh.chunks_exact(4)) {
                for l in 0..4 {
                    acc[l] += r[l] * g[l];
                }
            }
            let mut sum = (acc[0] + acc[1]) + (acc[2] + acc[3]);
            for (r, g) in tail.iter().zip(gt) {
                sum += r * g;
            }
            sum
        };
        let mut v: Vec<Vec3> = self
            .w
            .par_chunks((3 * n).max(1))
            .zip(&kept)
            .map(|(row, &kept)| {
                if kept {
                    Vec3::new(dot(&row[..n]), dot(&row[n..2 * n]), dot(&row[2 * n..]))
                } else {
                    Vec3::zeros()
                }
            })
            .collect();
        if !moved.is_empty() {
            let rows: Vec<usize> = (0..kept.len()).filter(|&k| kept[k]).collect();
            let at: Vec<Vec3> = rows.iter().map(|&k| self.points[k]).collect();
            let mut on_row = vec![0; if self.on.is_empty() { 0 } else { kept.len() }];
            for (&k, &t) in self.slot.iter().zip(&self.on) {
                on_row[k] = t;
            }
            let on_at: Vec<usize> = rows
                .iter()
                .filter_map(|&k| on_row.get(k).copied())
                .collect();
            let extra = wing_velocities(rings, moved.iter().copied(), gamma, &at, &on_at);
            for (k, e) in rows.iter().zip(&extra) {
                v[*k] += e;
            }
        }
        let direct = if moved_points.is_empty() {
            Vec::new()
        } else {
            let mut on_moved = vec![
                0;
                if self.on.is_empty() {
                    0
                } else {
                    moved_points.len()
                }
            ];
            for (k, &d) in direct_slot.iter().enumerate() {
                if let (Some(o), Some(&t)) = (on_moved.get_mut(d), self.on.get(k)) {
                    *o = t;
                }
            }
            wing_velocities(rings, 0..n, gamma, &moved_points, &on_moved)
        };
        (0..points.len())
            .map(|k| match direct_slot[k] {
                usize::MAX => v[self.slot[k]],
                d => direct[d],
            })
            .collect()
    }

    /// Number of distinct points (rows of three).
    pub fn distinct_points(&self) -> usize {
        self.points.len()
    }
}

/// Velocities at `points` (on the surfaces `on`, empty without encounter core)
/// of the rings `which` of `rings` with strengths `gamma` (with their near wakes):
/// the vectorised sum over their merged segments ([`Rings::segments_of`]), plus
/// the near wakes' encounter core ([`Rings::near_wake_encounter_sum`]).
pub fn wing_velocities(
    rings: &Rings,
    which: impl Iterator<Item = usize> + Clone,
    gamma: &[f64],
    points: &[Vec3],
    on: &[usize],
) -> Vec<Vec3> {
    let field = kernel::Field::from_segments(&rings.segments_of(which.clone(), gamma), |p| *p);
    let mut v = field.induced(points, 0.0);
    if rings.encounter.is_some() && on.len() == points.len() {
        let e = rings.near_wake_encounter_sum(which, gamma, points, on);
        v.iter_mut().zip(&e).for_each(|(v, e)| *v += e);
    }
    v
}

/// The distinct points of `points` (bitwise) in order of first appearance, and the
/// index among them of each point.
pub(crate) fn distinct(points: &[Vec3]) -> (Vec<Vec3>, Vec<usize>) {
    let mut index: HashMap<[u64; 3], usize> =
        HashMap::with_capacity_and_hasher(points.len(), Default::default());
    let mut unique = Vec::with_capacity(points.len());
    let slot = points
        .iter()
        .map(|p| {
            *index.entry(key(p)).or_insert_with(|| {
                unique.push(*p);
                unique.len() - 1
            })
        })
        .collect();
    (unique, slot)
}

/// Adds to the column of each strip's trailing-edge panel the normal velocity its
/// wake induces per unit strength (the steady wake rings carry the trailing-edge
/// strength, 3.3.5). `strip_wakes[s]` are the unit-strength segments of strip s's
/// wake, evaluated with core `k * eps`, or, with an `encounter` (the surfaces and
/// a core factor), with the encounter core of `k_other`
/// ([`Surfaces::encounter_core`]) at the collocation points of the surfaces other
/// than the strip's own (3.3.6). Summed by the vectorised kernel
/// ([`kernel::Field::induced`]) in both evaluations: the columns are made once,
/// at a steady start.
pub fn add_wake_columns(
    m: &mut DMatrix<f64>,
    rings: &Rings,
    strip_wakes: &[Segments],
    k: f64,
    encounter: Option<(&Surfaces, f64)>,
) {
    let cols: Vec<Vec<f64>> = strip_wakes
        .par_iter()
        .enumerate()
        .map(|(s, segs)| {
            let field = kernel::Field::from_segments(segs, |p| *p);
            let v = match encounter {
                Some((surfaces, k_other)) => surfaces.split_induced(
                    &rings.colloc,
                    &surfaces.of_panel,
                    surfaces.of_strip[s],
                    |p, own| {
                        if own {
                            field.induced(p, k)
                        } else {
                            let mut field = field.clone();
                            field.set_eps(surfaces.eps[surfaces.of_strip[s]]);
                            Surfaces::encounter_core(k_other, |k| field.induced(p, k))
                        }
                    },
                ),
                None => field.induced(&rings.colloc, k),
            };
            v.iter().zip(&rings.normal).map(|(v, n)| v.dot(n)).collect()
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Aircraft;
    use crate::solver::loads::load_points;
    fn transport() -> Lattice {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("aircraft/transport.toml");
        crate::lattice::Lattice::from_aircraft(&Aircraft::from_file(&path).unwrap()).unwrap()
    }

    fn rings_at(l: &Lattice, deflections: &[f64]) -> Rings {
        let corners = (0..l.panels.len())
            .map(|i| l.deflected_corners(i, deflections))
            .collect();
        let offsets = vec![[Vec3::new(0.1, 0.0, 0.0); 2]; l.strips.len()];
        // with the near wakes' encounter core (wing and tail are two surfaces)
        let encounter = NearWakeEncounter::of(&Surfaces::of(l), 2.0);
        assert!(encounter.is_some());
        Rings::new(l, corners, &offsets)
            .unwrap()
            .with_encounter(encounter)
    }

    /// Every control deflected differently, from neutral and from a deflected state.
    fn geometries(l: &Lattice) -> Vec<(Rings, Rings)> {
        let n = l.controls.len();
        let zero = vec![0.0; n];
        let a: Vec<f64> = (0..n).map(|c| (3.0 + c as f64).to_radians()).collect();
        let b: Vec<f64> = (0..n)
            .map(|c| (-2.0 + 0.5 * c as f64).to_radians())
            .collect();
        vec![
            (rings_at(l, &zero), rings_at(l, &a)),
            (rings_at(l, &a), rings_at(l, &b)),
        ]
    }

    #[test]
    fn updated_matrix_is_the_rebuilt_one_bitwise() {
        let l = transport();
        for (old, new) in geometries(&l) {
            let moved = moved_rings(&old, &new);
            // the control panels and the panels just ahead of their hinges
            let flaps = l.panels.iter().filter(|p| p.hinge.is_some()).count();
            assert!(moved.len() > flaps && moved.len() < l.panels.len() / 2);
            let mut m = matrix(&old);
            update_matrix(&mut m, &old, &new);
            assert!(m == matrix(&new));
        }
    }

    /// The load-point influence of one geometry gives, after control moves, the
    /// velocity of the sum over the moved geometry's merged segments (the same
    /// vectorised law, [`kernel::Field`]; the indexed direct sum `kernel::induced`
    /// evaluates it in a different algebraic form and differs by up to 2e-11 of the
    /// peak velocity at the transport's load points).
    #[test]
    fn point_influence_with_moved_controls_equals_the_direct_sum() {
        let l = transport();
        for (old, new) in geometries(&l) {
            let w = PointInfluence::new(&old, &load_points(&old), &old.load_point_surfaces());
            assert!(w.distinct_points() < load_points(&old).len());
            let gamma: Vec<f64> = (0..new.len())
                .map(|j| 1.0 + (0.3 * j as f64).sin())
                .collect();
            for geometry in [&old, &new] {
                let points = load_points(geometry);
                let got = w.velocities(geometry, &points, &gamma);
                let on = geometry.load_point_surfaces();
                let want = wing_velocities(geometry, 0..geometry.len(), &gamma, &points, &on);
                let scale = want.iter().map(|v| v.amax()).fold(0.0, f64::max);
                let err = got
                    .iter()
                    .zip(&want)
                    .map(|(a, b)| (a - b).amax())
                    .fold(0.0, f64::max);
                assert!(err <= 1e-12 * scale, "{err:e} of {scale:e}");
            }
        }
    }

    /// The transport undeflected with near wakes 12 m long (so that the wing's
    /// reach the tail) and the encounter core k = 2: its surfaces, k and rings.
    fn long_near_wakes() -> (Surfaces, f64, Rings) {
        let l = transport();
        let corners: Vec<[Vec3; 4]> = (0..l.panels.len())
            .map(|i| l.deflected_corners(i, &vec![0.0; l.controls.len()]))
            .collect();
        let offsets = vec![[Vec3::new(12.0, 0.0, -0.3); 2]; l.strips.len()];
        let surfaces = Surfaces::of(&l);
        let k = 2.0;
        let rings = Rings::new(&l, corners, &offsets)
            .unwrap()
            .with_encounter(NearWakeEncounter::of(&surfaces, k));
        (surfaces, k, rings)
    }

    /// The near wakes' encounter core (3.3.6) in the influence matrix: every
    /// column of a trailing-edge panel, assembled in the test segment by segment
    /// from the law (Eq. 3.24, 3.25), is the plain ring and the spanwise edges of
    /// its near wake everywhere, the near wake's legs plain on its own surface and
    /// 2 q(k eps) - q(2 k eps) on the others'; near wakes 12 m long, so
    /// the wing's reach the tail.
    #[test]
    fn near_wakes_take_the_encounter_core_on_the_other_surfaces() {
        let (surfaces, k, rings) = long_near_wakes();
        let m = matrix(&rings);
        let plain = matrix(&rings.clone().with_encounter(None));
        let mut changed = 0.0f64;
        for (s, &j) in rings.te_panel.iter().enumerate() {
            let q = rings.near_wake(s).unwrap();
            let t = surfaces.of_strip[s];
            let core = k * surfaces.eps[t];
            for i in 0..rings.len() {
                let p = &rings.colloc[i];
                let mut v = kernel::ring(p, &rings.corners[j], 1.0, 0.0)
                    + kernel::segment(p, &q[0], &q[1], 1.0, 0.0);
                v += kernel::segment(p, &q[2], &q[3], 1.0, 0.0);
                for e in [1, 3] {
                    let (a, b) = (&q[e], &q[(e + 1) % 4]);
                    v += if surfaces.plain(t, surfaces.of_panel[i]) {
                        kernel::segment(p, a, b, 1.0, 0.0)
                    } else {
                        kernel::segment(p, a, b, 2.0, core)
                            - kernel::segment(p, a, b, 1.0, 2.0 * core)
                    };
                }
                let want = v.dot(&rings.normal[i]);
                let scale = 1.0 + want.abs() + plain[(i, j)].abs();
                assert!((m[(i, j)] - want).abs() <= 1e-10 * scale, "{i} {j}");
                let d = (m[(i, j)] - plain[(i, j)]).abs();
                if surfaces.plain(t, surfaces.of_panel[i]) {
                    assert_eq!(d, 0.0, "own surface {i} {j}");
                } else {
                    changed = changed.max(d / want.abs().max(1e-12));
                }
            }
        }
        // the wing's near wakes pass the tail within a few core lengths
        assert!(changed > 1e-3, "{changed:e}");
    }

    /// The near wakes' encounter change summed at the load points (the loads'
    /// part of 3.3.6) against the law assembled leg by leg: strength times
    /// 2 q(k eps) - q(2 k eps) - q(0) of Eq. 3.25 for the legs of near wakes on
    /// another surface, nothing on their own; near wakes 12 m long, strengths
    /// varying, for all rings and for a part of them.
    #[test]
    fn near_wake_encounter_sum_is_the_law_leg_by_leg() {
        let (surfaces, k, rings) = long_near_wakes();
        let points = load_points(&rings);
        let on = rings.load_point_surfaces();
        let gamma: Vec<f64> = (0..rings.len())
            .map(|j| 1.0 + (0.3 * j as f64).sin())
            .collect();
        let strip_of: std::collections::HashMap<usize, usize> = rings
            .te_panel
            .iter()
            .enumerate()
            .map(|(s, &j)| (j, s))
            .collect();
        let mut changed = 0.0f64;
        for which in [0..rings.len(), rings.len() / 3..rings.len()] {
            let got = rings.near_wake_encounter_sum(which.clone(), &gamma, &points, &on);
            for (i, p) in points.iter().enumerate() {
                let (mut want, mut scale) = (Vec3::zeros(), 1.0);
                for j in which.clone() {
                    let Some(&s) = strip_of.get(&j) else { continue };
                    let t = surfaces.of_strip[s];
                    if surfaces.plain(t, on[i]) {
                        continue;
                    }
                    let q = rings.near_wake(s).unwrap();
                    let core = k * surfaces.eps[t];
                    for e in [1, 3] {
                        let (a, b) = (&q[e], &q[(e + 1) % 4]);
                        let plain = kernel::segment(p, a, b, gamma[j], 0.0);
                        want += kernel::segment(p, a, b, 2.0 * gamma[j], core)
                            - kernel::segment(p, a, b, gamma[j], 2.0 * core)
                            - plain;
                        scale += plain.norm();
                    }
                }
                assert!(
                    (got[i] - want).norm() <= 1e-12 * scale,
                    "{i}: {} vs {want}",
                    got[i]
                );
                changed = changed.max(want.norm());
            }
        }
        assert!(changed > 1e-3, "{changed:e}");
    }
}

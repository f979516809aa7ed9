//! Partitions -> lattice (thesis 3.2.2-3.2.4, Eq. 3.1-3.6).
//!
//! Each wing is a chain of partitions, each a quadrilateral between two sections
//! (Tornado's discretisation, thesis 3.2.2). A section k is defined by its quarter-chord
//! point `Q_k`, chord `c_k` and incidence `theta_k`:
//!
//! * `Q_0` = apex + (c_root/4, 0, 0), `theta_0` = the wing's incidence;
//! * `Q_{k+1} = Q_k + b_k (tan Lambda_k, cos Gamma_k, sin Gamma_k)` with the partition's
//!   in-plane span `b_k`, quarter-chord sweep `Lambda_k` and dihedral `Gamma_k` (the
//!   columns of B in Eq. 3.5), `c_{k+1} = lambda_k c_k`, `theta_{k+1} = theta_k + twist_k`;
//! * the section chord is rotated by `theta` about the quarter chord (Eq. 3.1-3.4), about
//!   the section's spanwise axis `s`: the chord direction is `cos(theta) x - sin(theta) n`
//!   with the section normal `n = x X s`, so a positive incidence lifts the leading edge.
//!
//! Unlike Tornado, where each partition rotates its own sections about its own axis, a
//! section shared by two partitions uses one axis, the bisector of both partitions' span
//! directions (the plane y = 0 at the root of a symmetric wing). A section is then a
//! single set of points, so the panels of neighbouring partitions share their edge
//! vertices bitwise and the vortex rings close without leaks at kinks and at the
//! symmetry plane.
//!
//! Inside a partition the leading and trailing edges are straight lines between its
//! sections (a ruled surface, as Tornado's quads); the panel corners are then moved onto
//! the mean camber surface (3.2.4): at span fraction eta and chord fraction xi the camber
//! `(1-eta) z_in(xi) + eta z_out(xi)` (linear interpolation of the camber lines) times the
//! local chord is added along the section's "up" direction.
//!
//! A partition with controls is split at their hinges: a leading-edge device's panels
//! span [0, xi_l], the wing's chordwise panels [xi_l, xi_t], a trailing-edge control's
//! [xi_t, 1], with `xi_t = 1 - chord_fraction` and `xi_l = chord_fraction` (varying
//! linearly to the tip values along the span, so the hinge is one straight line). An
//! all-moving control (`chord_fraction = 1`) takes the whole chord with its own panels,
//! its hinge along the leading edge. When all trailing-edge controls of a wing share one
//! constant chord fraction and panel count, the partitions without one are split in the
//! same way (without a hinge), so that all partition boundaries of that wing share their
//! vertices; where two neighbouring partitions have different chordwise layouts their
//! common edge has T-junctions, as in Tornado (thesis Fig. 3.6a).

use super::{Control, Drive, Hinge, Lattice, Panel, Strip, Wing};
use crate::geometry::planform::{lerp, lerp3, reference_from_wing, sections, Reference, Section};
use crate::geometry::{Aircraft, Camber, ControlFile, PartitionFile, WingFile};
use crate::maths::Vec3;

/// The chordwise layout of a partition: its leading-edge and trailing-edge controls
/// (those sharing a hinge listed together, the first one giving the hinge) and the
/// trailing-edge split without a hinge that a partition without controls copies.
struct Layout<'a> {
    leading: Vec<&'a ControlFile>,
    trailing: Vec<&'a ControlFile>,
    split: Option<(f64, usize)>,
}

impl<'a> Layout<'a> {
    fn new(p: &'a PartitionFile, uniform: Option<(f64, usize)>) -> Layout<'a> {
        let (leading, trailing): (Vec<_>, Vec<_>) = p.control.iter().partition(|c| c.leading_edge);
        let split = if trailing.is_empty() { uniform } else { None };
        Layout {
            leading,
            trailing,
            split,
        }
    }

    /// Edge positions at span fraction `eta` and the edge indices of the two hinges
    /// (leading-edge, trailing-edge).
    fn points(&self, w: &WingFile, eta: f64) -> (Vec<f64>, Option<usize>, Option<usize>) {
        let law = w.chordwise_spacing;
        let mut xs = vec![0.0];
        // Panels of `n` laws between the last edge and `end`.
        let span = |end: f64, n: usize, xs: &mut Vec<f64>| {
            let start = *xs.last().unwrap_or(&0.0);
            xs.extend(law.points(n)[1..].iter().map(|&t| {
                if t == 1.0 {
                    end
                } else {
                    start + t * (end - start)
                }
            }));
        };
        let mut le_hinge = None;
        if let Some(c) = self.leading.first() {
            span(c.hinge_at(eta), c.chordwise_panels, &mut xs);
            le_hinge = Some(xs.len() - 1);
        }
        let te = self
            .trailing
            .first()
            .map(|c| (c.hinge_at(eta), c.chordwise_panels, c.all_moving()))
            .or(self.split.map(|(f, n)| (1.0 - f, n, false)));
        match te {
            None => span(1.0, w.chordwise_panels, &mut xs),
            Some((h, n, all_moving)) => {
                if !all_moving {
                    span(h, w.chordwise_panels, &mut xs);
                }
                let hinge = xs.len() - 1;
                span(1.0, n, &mut xs);
                let te_hinge = Some(hinge).filter(|_| !self.trailing.is_empty());
                return (xs, le_hinge, te_hinge);
            }
        }
        (xs, le_hinge, None)
    }
}

/// Point on the camber surface of a partition at span fraction `eta`, chord fraction `xi`.
fn surface_point(a: &Section, b: &Section, ca: &Camber, cb: &Camber, eta: f64, xi: f64) -> Vec3 {
    let le = lerp3(&a.le, &b.le, eta);
    let te = lerp3(&a.te, &b.te, eta);
    let up = lerp3(&a.up, &b.up, eta).normalize();
    let chord = te - le;
    let z = lerp(ca.z(xi), cb.z(xi), eta);
    le + chord * xi + up * (z * chord.norm())
}

/// Mirror image about y = 0 (never producing -0.0, so mirrored points at y = 0 equal
/// the original bitwise).
fn mirror(p: &Vec3) -> Vec3 {
    Vec3::new(p.x, 0.0 - p.y, p.z)
}

/// Hinge axis oriented for the default sign convention: for positive rotation the
/// moving edge (direction `moving` from the hinge: aft for a flap, forward for a
/// leading-edge device) moves down (-z) on a horizontal surface, to the left (-y) on a
/// vertical one.
fn oriented_axis(line: Vec3, moving: Vec3, vertical: bool) -> Vec3 {
    let axis = line.normalize();
    let motion = axis.cross(&moving);
    let wrong = if vertical {
        motion.y > 0.0
    } else {
        motion.z > 0.0
    };
    if wrong {
        -axis
    } else {
        axis
    }
}

/// One partition of one half, as columns of surface points (station order root -> tip).
struct PartitionGrid {
    columns: Vec<Vec<Vec3>>,
    /// Collocation place of each strip between columns m and m + 1: (span fraction
    /// from m, chordwise fraction of its panels).
    colloc: Vec<(f64, f64)>,
    /// [`Panel::camber_tilt`] of each strip's panels.
    tilts: Vec<Vec<f64>>,
    /// Leading-edge and trailing-edge hinges: (hinge edge index, controls).
    leading: Option<(usize, Vec<HingeDrive>)>,
    trailing: Option<(usize, Vec<HingeDrive>)>,
    vertical: bool,
}

/// A control acting on a partition's hinge: its index, gain, antisymmetry and hinge
/// vector.
#[derive(Clone)]
struct HingeDrive {
    control: usize,
    gain: f64,
    antisymmetric: bool,
    hinge_vector: Option<Vec3>,
}

/// Builds the lattice of an aircraft.
pub(super) fn lattice(ac: &Aircraft) -> Result<Lattice, String> {
    let mut controls: Vec<Control> = Vec::new();
    let mut panels = Vec::new();
    let mut strips = Vec::new();
    let mut wings = Vec::new();
    for (wi, w) in ac.file.wing.iter().enumerate() {
        let secs = sections(w);
        let cambers = &ac.cambers[wi];
        let uniform = uniform_split(w);
        let claf = w.lift_slope_factors();
        let mut grids = Vec::with_capacity(w.partition.len());
        let layouts: Vec<Layout> = w
            .partition
            .iter()
            .map(|p| Layout::new(p, uniform))
            .collect();
        // A section where the neighbouring partitions' chordwise points differ is a
        // T-junction: the ring edges of both sides along it are chords of the camber
        // line between different points, nearly but not exactly collinear, and the
        // load points on one side's legs would sit a camber deviation away from the
        // other side's (a near-singular velocity). There the surface is built flat
        // (corners on the chord line), so all those legs are collinear, and the camber
        // acts through the collocation normals ([`Panel::camber_tilt`]), as in AVL.
        let flat: Vec<bool> = (0..=w.partition.len())
            .map(|k| {
                k > 0
                    && k < w.partition.len()
                    && layouts[k - 1].points(w, 1.0).0 != layouts[k].points(w, 0.0).0
            })
            .collect();
        let shape: Vec<&Camber> = cambers
            .iter()
            .zip(&flat)
            .map(|(c, &f)| if f { &Camber::Flat } else { c })
            .collect();
        for (k, p) in w.partition.iter().enumerate() {
            let layout = &layouts[k];
            let range = p.spanwise_range();
            let etas = p.spanwise_spacing.points_in(p.spanwise_panels, range);
            let mut hinges = (None, None);
            let mut chord_xs = Vec::with_capacity(etas.len());
            let columns = etas
                .iter()
                .map(|&eta| {
                    let (xs, le, te) = layout.points(w, eta);
                    hinges = (le, te);
                    chord_xs.push(xs.clone());
                    xs.iter()
                        .map(|&xi| {
                            surface_point(&secs[k], &secs[k + 1], shape[k], shape[k + 1], eta, xi)
                        })
                        .collect()
                })
                .collect();
            let mut drives = |list: &[&ControlFile]| -> Vec<HingeDrive> {
                list.iter()
                    .map(|c| {
                        let control = match controls.iter().position(|x| x.name == c.name) {
                            Some(i) => i,
                            None => {
                                controls.push(Control {
                                    name: c.name.clone(),
                                });
                                controls.len() - 1
                            }
                        };
                        HingeDrive {
                            control,
                            gain: c.gain,
                            antisymmetric: c.antisymmetric,
                            hinge_vector: c.hinge_vector.map(Vec3::from),
                        }
                    })
                    .collect()
            };
            let leading = hinges.0.map(|h| (h, drives(&layout.leading)));
            let trailing = hinges.1.map(|h| (h, drives(&layout.trailing)));
            let n = p.spanwise_panels;
            let colloc: Vec<f64> = (0..n)
                .map(|m| p.spanwise_spacing.colloc_fraction_in(m, n, range))
                .collect();
            let cam = [(shape[k], shape[k + 1]), (&cambers[k], &cambers[k + 1])];
            // Chordwise collocation place per strip from the lift-slope factor at its
            // collocation span fraction (linear between the sections, as the camber).
            let colloc_chord: Vec<f64> = (0..n)
                .map(|m| {
                    let eta = lerp(etas[m], etas[m + 1], colloc[m]);
                    0.25 + 0.5 * lerp(claf[k], claf[k + 1], eta)
                })
                .collect();
            // the incidence in the normals: linear in the span fraction between the
            // sections, as the twist of turned sections is
            let incidence = if w.incidence_in_normals {
                let root = w.incidence + w.partition[..k].iter().map(|q| q.twist).sum::<f64>();
                [root, root + p.twist].map(f64::to_radians)
            } else {
                [0.0; 2]
            };
            let tilts = (0..n)
                .map(|m| {
                    let place = (colloc[m], colloc_chord[m]);
                    let eta = lerp(etas[m], etas[m + 1], place.0);
                    // leading edge up turns the normal aft: a negative tilt
                    let turn = -lerp(incidence[0], incidence[1], eta);
                    camber_tilts(cam, &etas[m..m + 2], &chord_xs[m..m + 2], place)
                        .into_iter()
                        .map(|t| t + turn)
                        .collect()
                })
                .collect();
            grids.push(PartitionGrid {
                columns,
                colloc: colloc.into_iter().zip(colloc_chord).collect(),
                tilts,
                leading,
                trailing,
                vertical: p.dihedral.abs() > 45.0,
            });
        }
        let first_strip = strips.len();
        if w.symmetric {
            // left half: from the left tip to the root, mirrored
            let root_on_plane = grids[0].columns[0].iter().all(|p| p.y == 0.0);
            for (k, g) in grids.iter().enumerate().rev() {
                let n = g.columns.len();
                for m in (0..n - 1).rev() {
                    let a: Vec<Vec3> = g.columns[m + 1].iter().map(mirror).collect();
                    let b: Vec<Vec3> = if k == 0 && m == 0 && root_on_plane {
                        g.columns[0].clone()
                    } else {
                        g.columns[m].iter().map(mirror).collect()
                    };
                    let (t, s) = g.colloc[m];
                    let strip = (&a[..], &b[..], (1.0 - t, s), &g.tilts[m][..]);
                    push_strip(&mut panels, &mut strips, wings.len(), strip, g, true);
                }
            }
        }
        for g in &grids {
            for m in 0..g.columns.len() - 1 {
                let strip = (
                    &g.columns[m][..],
                    &g.columns[m + 1][..],
                    g.colloc[m],
                    &g.tilts[m][..],
                );
                push_strip(&mut panels, &mut strips, wings.len(), strip, g, false);
            }
        }
        wings.push(Wing {
            name: w.name.clone(),
            strips: first_strip..strips.len(),
            free_stream_fixed: w.free_stream_fixed,
            in_totals: w.in_totals,
        });
    }
    let reference = match &ac.file.reference {
        Some(r) => Reference {
            area: r.area,
            chord: r.chord,
            span: r.span,
            point: Vec3::from(r.point),
        },
        None => reference_from_wing(&ac.file.wing[0])?,
    };
    let r = &reference;
    if ![r.area, r.chord, r.span]
        .iter()
        .all(|v| v.is_finite() && *v > 0.0)
        || !r.point.iter().all(|v| v.is_finite())
    {
        return Err(format!(
            "the reference values are not finite and positive: {r:?}"
        ));
    }
    let lattice = Lattice {
        name: ac.file.name.clone(),
        reference,
        panels,
        strips,
        wings,
        controls,
    };
    for (i, p) in lattice.panels.iter().enumerate() {
        let area = p.area();
        if !(area.is_finite() && area > 0.0)
            || p.corners.iter().any(|c| !c.iter().all(|v| v.is_finite()))
        {
            return Err(format!(
                "panel {i} (wing '{}') is degenerate (area {area})",
                lattice.wings[lattice.strips[p.strip].wing].name
            ));
        }
    }
    Ok(lattice)
}

/// [`Panel::camber_tilt`] of the panels of one strip: between the columns at span
/// fractions `etas` with chordwise edges `xs`, evaluated where the strip's collocation
/// points sit (`t` across the strip, `s` along each panel). `[shape, camber]` are the
/// partition's end-section camber lines as built (flat at a T-junction) and as given,
/// each interpolated linearly between the sections: the panel's chord follows the
/// first, the collocation normal the slope of the second.
fn camber_tilts(
    [shape, cam]: [(&Camber, &Camber); 2],
    etas: &[f64],
    xs: &[Vec<f64>],
    (t, s): (f64, f64),
) -> Vec<f64> {
    let eta = lerp(etas[0], etas[1], t);
    let z = |xi: f64| lerp(shape.0.z(xi), shape.1.z(xi), eta);
    let slope = |xi: f64| lerp(cam.0.slope(xi), cam.1.slope(xi), eta);
    (0..xs[0].len() - 1)
        .map(|r| {
            let a = lerp(xs[0][r], xs[1][r], t);
            let b = lerp(xs[0][r + 1], xs[1][r + 1], t);
            let secant = (z(b) - z(a)) / (b - a);
            slope(a + s * (b - a)).atan() - secant.atan()
        })
        .collect()
}

/// The common (chord fraction, panels) of all trailing-edge controls of a wing, if they
/// agree and are flaps of constant chord fraction (not all-moving).
fn uniform_split(w: &WingFile) -> Option<(f64, usize)> {
    let mut it = w
        .partition
        .iter()
        .flat_map(|p| &p.control)
        .filter(|c| !c.leading_edge);
    let first = it.next()?;
    let key = (first.chord_fraction, first.chordwise_panels);
    let plain = |c: &ControlFile| c.tip_chord_fraction.is_none() && !c.all_moving();
    (plain(first) && it.all(|c| plain(c) && (c.chord_fraction, c.chordwise_panels) == key))
        .then_some(key)
}

/// Appends the panels of one strip `(a, b, (colloc_span, colloc_chord), camber tilts)`
/// between point columns `a` and `b` (a -> b in the wing's strip order).
fn push_strip(
    panels: &mut Vec<Panel>,
    strips: &mut Vec<Strip>,
    wing: usize,
    (a, b, (colloc_span, colloc_chord), tilts): (&[Vec3], &[Vec3], (f64, f64), &[f64]),
    g: &PartitionGrid,
    mirrored: bool,
) {
    let strip = strips.len();
    let start = panels.len();
    // One straight hinge line per partition (from its root to its tip section at the
    // hinge chord fraction), so the whole control of a partition rotates as a rigid body.
    let hinge = |(h, drives): &(usize, Vec<HingeDrive>), moving: usize| {
        let last = g.columns.len() - 1;
        let (mut p0, mut p1) = (g.columns[0][*h], g.columns[last][*h]);
        let mut to_moving = g.columns[0][moving] - p0;
        if mirrored {
            (p0, p1, to_moving) = (mirror(&p0), mirror(&p1), mirror(&to_moving));
        }
        // AVL's rule with a hinge vector: right-hand rotation about it; its mirror image
        // on the other half is the rotation about minus the mirrored vector.
        let axis = match drives[0].hinge_vector {
            Some(v) if mirrored => -mirror(&v).normalize(),
            Some(v) => v.normalize(),
            None => oriented_axis(p1 - p0, to_moving, g.vertical),
        };
        // A control sharing the hinge with its vector the other way turns it the other
        // way.
        let along = |d: &HingeDrive| match (d.hinge_vector, drives[0].hinge_vector) {
            (Some(v), Some(first)) if v.dot(&first) < 0.0 => -1.0,
            _ => 1.0,
        };
        let drives = drives
            .iter()
            .map(|d| Drive {
                control: d.control,
                gain: along(d)
                    * if mirrored && d.antisymmetric {
                        -d.gain
                    } else {
                        d.gain
                    },
            })
            .collect();
        (
            *h,
            Hinge {
                drives,
                origin: p0,
                axis,
            },
        )
    };
    let leading = g.leading.as_ref().map(|l| hinge(l, 0));
    let trailing = g.trailing.as_ref().map(|t| hinge(t, a.len() - 1));
    for row in 0..a.len() - 1 {
        panels.push(Panel {
            corners: [a[row], b[row], b[row + 1], a[row + 1]],
            strip,
            row,
            camber_tilt: tilts[row],
            hinge: match (&leading, &trailing) {
                (Some((h, hg)), _) if row < *h => Some(hg.clone()),
                (_, Some((h, hg))) if row >= *h => Some(hg.clone()),
                _ => None,
            },
        });
    }
    strips.push(Strip {
        panels: start..panels.len(),
        wing,
        colloc_span,
        colloc_chord,
    });
}

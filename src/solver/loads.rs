//! Panel loads and totals (thesis 3.3.3, Eq. 3.15-3.20).
//!
//! Kutta-Joukowski force F = rho Gamma (V x dl) on the bound (front) segment of each
//! ring with the net strength Gamma_ij - Gamma_{i-1,j} (Eq. 3.16), and on the two
//! side segments with the ring's own strength (summed over the rings this gives the
//! net chordwise vorticity, which carries loads in sideslip and roll; Katz & Plotkin
//! 12.3); V is the local air velocity at the segment midpoint (kinematic + wing- +
//! wake-induced, Eq. 3.15). The unsteady term (Eq. 3.17-3.18) adds
//! rho A dSigma/dt n with Sigma = (Gamma_ij + Gamma_{i-1,j})/2. Moments about the
//! reference point (Eq. 3.20). The trailing-edge ring's back segment belongs to the
//! (force-free) wake. The hinge moment of a control is the moment of its panels'
//! pressure loads (bound segment and unsteady term) about its hinge line. A wing
//! that is not `in_totals` (a tunnel's walls) has its panel loads but adds nothing
//! to the totals.

use crate::flight::{g_to_b, FlightCondition};
use crate::flight::{Air, HingeMoment, Loads};
use crate::lattice::Lattice;
use crate::maths::bilinear;
use crate::maths::Vec3;
use crate::solver::influence::Rings;

/// The points where [`compute`] needs the local air velocity: per panel, the
/// midpoints of its bound segment, its side b and its side a (in this order).
pub fn load_points(rings: &Rings) -> Vec<Vec3> {
    (0..rings.len())
        .flat_map(|i| rings.load_segments(i).map(|(m, _)| m))
        .collect()
}

/// Sigma of Eq. 3.17: the mean of the ring's strength and its upstream neighbour's.
pub fn sigma(rings: &Rings, gamma: &[f64]) -> Vec<f64> {
    (0..rings.len())
        .map(|i| 0.5 * (gamma[i] + rings.upstream[i].map_or(0.0, |u| gamma[u])))
        .collect()
}

/// Loads of one solution, with per-panel results.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelLoads {
    pub loads: Loads,
    /// Force on each panel, aircraft axes G [N].
    pub force: Vec<Vec3>,
    /// Pressure jump coefficient (lower minus upper, along +n) of each panel:
    /// (bound-segment force + unsteady term) . n / (q A).
    pub delta_cp: Vec<f64>,
}

/// Loads from ring strengths `gamma`, the local air velocities `velocity` at
/// [`load_points`] (G), and `dsigma_dt` per panel (None in a steady solution), in
/// `air`. On compressibility-stretched rings the forces are those of the stretched
/// space and the moment arms physical ([`crate::solver::influence::Stretch`]).
pub fn compute(
    rings: &Rings,
    gamma: &[f64],
    velocity: &[Vec3],
    dsigma_dt: Option<&[f64]>,
    air: &Air,
    lattice: &Lattice,
    flight: &FlightCondition,
) -> PanelLoads {
    let reference = &lattice.reference;
    let n = rings.len();
    let mut hinges = vec![HingeMoment::default(); lattice.controls.len()];
    let rho = air.rho;
    let q = 0.5 * rho * flight.airspeed * flight.airspeed;
    let mut force = Vec::with_capacity(n);
    let mut delta_cp = Vec::with_capacity(n);
    let mut f_total = Vec3::zeros();
    let mut m_total = Vec3::zeros();
    // Left out of the velocity at the side load points ([`Rings::side_excluded`]):
    // the segments of the neighbouring strip that the cut-off silences there in the
    // lattice as built, nothing while both sides lie as built, left out where a
    // control has moved them apart, since their O(1/delta) induction is an
    // artefact of lines standing for one vortex sheet (it gave control derivatives
    // orders of magnitude off); and other surfaces' legs meeting the side at a
    // junction, through a core of the strip width.
    for i in 0..n {
        let segs = rings.load_segments(i);
        let net = gamma[i] - rings.upstream[i].map_or(0.0, |u| gamma[u]);
        let f_bound = velocity[3 * i].cross(&segs[0].1) * (rho * net);
        let f_b = (velocity[3 * i + 1] - rings.side_excluded(i, 0, gamma)).cross(&segs[1].1)
            * (rho * gamma[i]);
        let f_a = (velocity[3 * i + 2] - rings.side_excluded(i, 1, gamma)).cross(&segs[2].1)
            * (rho * gamma[i]);
        let f_un = match dsigma_dt {
            Some(d) => rings.normal[i] * (rho * rings.area[i] * d[i]),
            None => Vec3::zeros(),
        };
        let centre = bilinear(&rings.panel_corners[i], 0.5, 0.5);
        let r = |p: &Vec3| rings.stretch.physical(p) - reference.point;
        let counted = lattice.wing_of(i).in_totals;
        if counted {
            m_total += r(&segs[0].0).cross(&f_bound)
                + r(&segs[1].0).cross(&f_b)
                + r(&segs[2].0).cross(&f_a)
                + r(&centre).cross(&f_un);
        }
        let panel = &lattice.panels[i];
        if let Some(h) = &panel.hinge {
            // The pressure load of the panel (bound segment and unsteady term, as
            // in delta_cp) about the hinge line, in the sense in which a positive
            // deflection of each control driving the hinge rotates this panel (its
            // gain times the axis, right-hand rule). The side segments are left out: where a deflected control
            // meets a fixed panel (or the other half's control about a swept
            // hinge) their vortex lines part by O(delta), and the velocity each
            // induces on the other, ~ 1/delta, gave the transport's aileron a
            // hinge moment coefficient of -13 at 0.06 deg and -0.76 at 1 deg
            // (forces that cancel in the totals, not on the control alone).
            let arm = |p: &Vec3| rings.stretch.physical(p) - h.origin;
            let m = arm(&segs[0].0).cross(&f_bound) + arm(&centre).cross(&f_un);
            let m = m.dot(&h.axis) / h.axis.norm();
            for d in &h.drives {
                let hinge = &mut hinges[d.control];
                hinge.moment += m * d.gain;
                if panel.is_left() {
                    hinge.left += m * d.gain;
                } else {
                    hinge.right += m * d.gain;
                }
            }
        }
        let f = f_bound + f_b + f_a + f_un;
        if counted {
            f_total += f;
        }
        force.push(f);
        delta_cp.push((f_bound + f_un).dot(&rings.normal[i]) / (q * rings.area[i]));
    }
    for (k, h) in hinges.iter_mut().enumerate() {
        let c = lattice.control_planform(k);
        h.coefficient = h.moment / (q * c.area * c.chord);
    }
    let f_b = g_to_b(&f_total);
    let m_b = g_to_b(&m_total);
    let qs = q * reference.area;
    let loads = Loads {
        force: f_b.into(),
        moment: m_b.into(),
        cl: -f_b.dot(&flight.z_w) / qs,
        cd: -f_b.dot(&flight.x_w) / qs,
        cy: f_b.dot(&flight.y_w) / qs,
        cl_roll: m_b.x / (qs * reference.span),
        cm: m_b.y / (qs * reference.chord),
        cn: m_b.z / (qs * reference.span),
        alpha: flight.alpha,
        beta: flight.beta,
        airspeed: flight.airspeed,
        mach: air.mach,
        hinges,
    };
    PanelLoads {
        loads,
        force,
        delta_cp,
    }
}

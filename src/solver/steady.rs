//! Steady and quasi-steady solution (thesis 3.3.2-3.3.5): the wing's rings, one wake
//! ring per strip straight along the free stream from the trailing edge to 60 b_ref
//! (3.3.5) carrying the trailing-edge strength, the right-hand side with the body
//! rates Omega x r (Eq. 3.10, 3.14), LU solve (Eq. 3.13), Kutta-Joukowski loads
//! (Eq. 3.16, 3.19, 3.20) and a Trefftz-plane induced drag; compressibility by
//! the Prandtl-Glauert-Goethert stretch of the lattice ([`Stretch`]).

use crate::error::Result;
use crate::flight::{b_to_g, FlightCondition};
use crate::flight::{Air, Inputs, Loads};
use crate::kernel::{self, SegmentSet, Segments};
use crate::lattice::validate_inputs;
use crate::lattice::Lattice;
use crate::maths::Vec3;
use crate::solver::influence::{self, spanwise_width, Rings, Stretch};
use crate::solver::loads;
pub use crate::solver::sources::K_ENCOUNTER;
use crate::solver::sources::{segment_distance, Surfaces};
use crate::solver::trefftz;

/// Length of the steady wake in reference spans (3.3.5).
pub const WAKE_SPANS: f64 = 60.0;

/// Result of [`solve`].
#[derive(Debug, Clone, PartialEq)]
pub struct SteadySolution {
    /// Forces, moments and coefficients.
    pub loads: Loads,
    /// Ring strength of every panel [m^2/s].
    pub gamma: Vec<f64>,
    /// Pressure jump coefficient of every panel (along the panel normal).
    pub delta_cp: Vec<f64>,
    /// Induced drag coefficient from the Trefftz plane.
    pub cd_trefftz: f64,
}

/// Downstream unit direction (G) of the air flowing past the aircraft.
pub fn free_stream_direction(flight: &FlightCondition) -> Vec3 {
    b_to_g(&(-flight.x_w))
}

/// The wake ring of each strip, from the trailing edge of `rings` (where its wake
/// begins, [`Rings::back_corners`]) over `length`
/// along `d`, with strength `gamma(trailing-edge panel)` and core length
/// `eps(strip)`, in
/// two parts: its free segments (the trailing legs and the far end) and its
/// attached edge on the trailing edge. The attached edge cancels the back segment
/// of the trailing-edge ring, so it follows the wing rule (no core, 3.3.6) also
/// where the free segments take the encounter core (`src/solver/wake.rs`).
pub fn strip_wakes(
    rings: &Rings,
    d: &Vec3,
    length: f64,
    gamma: impl Fn(usize) -> f64,
    eps: impl Fn(usize) -> f64,
) -> Vec<(Segments, Segments)> {
    rings
        .te_panel
        .iter()
        .enumerate()
        .map(|(s, &j)| {
            let (a, b) = rings.back_corners(s);
            let ring = [a, b, b + d * length, a + d * length];
            let (g, eps) = (gamma(j), eps(s));
            let mut free = SegmentSet::new();
            for e in 1..4 {
                free.add(ring[e], ring[(e + 1) % 4], g, eps);
            }
            let mut attached = SegmentSet::new();
            attached.add(ring[0], ring[1], g, eps);
            (free.finish(), attached.finish())
        })
        .collect()
}

/// The velocity that the two trailing legs of strip `s`'s steady wake (along `d`
/// over `length`, strength `g`) do not induce at points of other wings' panels,
/// `(point index, velocity)` per affected point: `points` are the panels' points,
/// `per_panel` of them per panel in the panels' order (1: collocation points, 3:
/// load points), and the legs are seen there through a Rankine core of radius r,
/// half the narrower of the point's panel and the strip's trailing-edge panel
/// (widths across the chord): within r the plain velocity times (d / r)^2, zero on
/// the leg and continuous in the geometry; beyond r the plain law. This is the rule
/// of the junction legs of the rings ([`crate::solver::influence::SideLinks`]) for
/// the wake: where a wing's root meets a body's side edge and the body runs on
/// behind the wing's trailing edge, the root's trailing leg and the body's edge
/// legs stand for one line of vorticity, and a lattice resolves the velocity near
/// it only beyond its strips' widths. The steady wake, leaving along the free
/// stream, crosses a flat edge at the angle of attack: within the panels'
/// half-length it runs a distance of order (x - x_cross) sin alpha from their side
/// load points, and its plain velocity there, Gamma / (2 pi d), made the loads
/// jump with alpha (AVL's `d81.avl`, wing and fuselage alone: CL 31, 3.0, 1.7 at
/// 1.9, 1.95, 2 deg against AVL's 0.73 at 2). A point half a strip width or more
/// from the leg (a collocation or bound-segment load point beside its own strip's
/// edge, every point of a wing that the wake does not pass) keeps the plain law.
#[allow(clippy::too_many_arguments)]
fn wake_junction_excluded(
    lattice: &Lattice,
    rings: &Rings,
    points: &[Vec3],
    per_panel: usize,
    width: &[f64],
    s: usize,
    d: &Vec3,
    length: f64,
    g: f64,
) -> Vec<(usize, Vec3)> {
    let (a, b) = rings.back_corners(s);
    let legs = [(b, b + d * length), (a + d * length, a)];
    let wing = lattice.strips[s].wing;
    let w_s = width[rings.te_panel[s]];
    let mut out = Vec::new();
    for (i, panel) in lattice.panels.iter().enumerate() {
        if lattice.strips[panel.strip].wing == wing {
            continue;
        }
        let r = 0.5 * width[i].min(w_s);
        let first = per_panel * i;
        for (k, p) in points[first..first + per_panel].iter().enumerate() {
            let k = first + k;
            for (la, lb) in &legs {
                let dist = segment_distance(p, la, lb);
                if dist < r {
                    let v = kernel::segment(p, la, lb, g, 0.0);
                    out.push((k, v * (1.0 - (dist / r).powi(2))));
                }
            }
        }
    }
    out
}

/// The wakes that the steady solution `gamma` of `lattice` for `inputs` does not
/// resolve: a strip's trailing leg that passes another wing's collocation point
/// within the junction radius of [`wake_junction_excluded`] (half the narrower
/// strip width), where it acts by the plain law (the two wings' surfaces touching,
/// so without the encounter core of 3.3.6, [`Surfaces::plain`]), and
/// induces there a velocity normal to the panel larger than the airspeed. The
/// plain law's Gamma / (2 pi d) then dominates that row of the influence matrix
/// and the solution jumps as the wake sweeps past the point with the angle of
/// attack (AVL's `d81.avl`, whose wing root and twin fins stand on the lifting
/// fuselage's side edge, the wing's root leg running 1.6 cm from a collocation
/// point of a fin's root strip at 2 deg: CL -2.9 against AVL's 0.74). A tail whose
/// root leg passes a fin on it closely but weakly (`ow.avl`, 1.7 cm, CL smooth in
/// alpha) is not reported. One message per pair of wings, naming them, with the
/// largest normal velocity over the airspeed and its distance; none in a lattice
/// whose wakes pass the other surfaces farther or take the encounter core there.
/// Distances are those of the physical lattice (no compressibility stretch), with
/// the deflections of `inputs`.
pub fn unresolved_wakes(
    lattice: &Lattice,
    inputs: &Inputs,
    k_encounter: f64,
    gamma: &[f64],
) -> Result<Vec<String>> {
    validate_inputs(lattice, inputs)?;
    let flight = FlightCondition::of(inputs)?;
    let corners = (0..lattice.panels.len())
        .map(|i| lattice.deflected_corners(i, &inputs.deflections))
        .collect();
    let rings = Rings::stretched(
        lattice,
        corners,
        &[],
        Stretch::default(),
        &lattice.te_vertices(),
    )?;
    let surfaces = Surfaces::of(lattice);
    let encounter = surfaces.count > 1 && k_encounter > 0.0;
    let d = free_stream_direction(&flight);
    let length = WAKE_SPANS * lattice.reference.span;
    let width: Vec<f64> = rings.panel_corners.iter().map(spanwise_width).collect();
    // (shedding wing, other wing) -> (largest normal velocity / airspeed, distance)
    let mut worst: std::collections::BTreeMap<(usize, usize), (f64, f64)> = Default::default();
    for s in 0..rings.te_panel.len() {
        let (a, b) = rings.back_corners(s);
        let legs = [(b, b + d * length), (a + d * length, a)];
        let wing = lattice.strips[s].wing;
        let w_s = width[rings.te_panel[s]];
        let g = gamma[rings.te_panel[s]];
        for (i, panel) in lattice.panels.iter().enumerate() {
            let other = lattice.strips[panel.strip].wing;
            if other == wing
                || (encounter && !surfaces.plain(surfaces.of_strip[s], surfaces.of_panel[i]))
            {
                continue;
            }
            let r = 0.5 * width[i].min(w_s);
            let p = &rings.colloc[i];
            for (la, lb) in &legs {
                let dist = segment_distance(p, la, lb);
                if dist < r {
                    let vn = kernel::segment(p, la, lb, g, 0.0)
                        .dot(&rings.normal[i])
                        .abs()
                        / flight.airspeed;
                    let e = worst.entry((wing, other)).or_insert((0.0, dist));
                    if vn > e.0 {
                        *e = (vn, dist);
                    }
                }
            }
        }
    }
    Ok(worst
        .into_iter()
        .filter(|(_, (vn, _))| *vn > 1.0)
        .map(|((w, o), (vn, dist))| {
            format!(
                "the steady wake of wing \"{}\" passes {dist:.2e} m from a collocation point of wing \
                 \"{}\" and induces there {vn:.3} times the airspeed normal to the panel, by the plain \
                 law (the two touch at a junction, without the encounter core): \
                 the lattice does not resolve this crossing, and the loads jump with the angle of \
                 attack; do not use these results (move the surface or its junction, or refine its \
                 strips there)",
                lattice.wings[w].name, lattice.wings[o].name
            )
        })
        .collect())
}

/// Steady (quasi-steady with the rates) solution of `lattice` for `inputs` in
/// `air`: a density [kg/m^3] (incompressible) or an [`Air`] with the Mach number
/// of the compressibility correction; with the default encounter core
/// [`K_ENCOUNTER`].
pub fn solve(lattice: &Lattice, inputs: &Inputs, air: impl Into<Air>) -> Result<SteadySolution> {
    solve_with(lattice, inputs, air, K_ENCOUNTER)
}

/// [`solve`] with the core factor `k_encounter` of wake segments acting on the
/// surfaces other than the one that shed them (Eq. 3.25, [`Surfaces`]); on their
/// own surface, and for the wing's rings, the plain law (3.3.6).
pub fn solve_with(
    lattice: &Lattice,
    inputs: &Inputs,
    air: impl Into<Air>,
    k_encounter: f64,
) -> Result<SteadySolution> {
    let air = air.into();
    let rho = air.rho;
    validate_inputs(lattice, inputs)?;
    crate::flight::validate_positive("air density rho", rho)?;
    if !(k_encounter.is_finite() && k_encounter >= 0.0) {
        return Err(crate::error::Error::Value(format!(
            "k_encounter = {k_encounter} must be finite and >= 0"
        )));
    }
    let flight = FlightCondition::of(inputs)?;
    let r_ref = lattice.reference.point;
    let corners = (0..lattice.panels.len())
        .map(|i| lattice.deflected_corners(i, &inputs.deflections))
        .collect();
    let stretch = Stretch::of(lattice, air.beta());
    let rings = Rings::stretched(lattice, corners, &[], stretch, &lattice.te_vertices())?;
    let moving = |p: &Vec3| crate::flight::air_velocity(inputs, &r_ref, &stretch.physical(p));
    // the air relative to a point of panel i: the free stream along x on a wing fixed
    // to it (a tunnel's walls), else the flight's with its rates
    let fixed = Vec3::new(flight.airspeed, 0.0, 0.0);
    let kinematic = |i: usize, p: &Vec3| {
        if lattice.wing_of(i).free_stream_fixed {
            fixed
        } else {
            moving(p)
        }
    };
    let surfaces = Surfaces::of(lattice);
    let encounter = (surfaces.any_apart() && k_encounter > 0.0).then_some((&surfaces, k_encounter));
    let d = free_stream_direction(&flight);
    let length = WAKE_SPANS * lattice.reference.span;
    let (free, attached): (Vec<Segments>, Vec<Segments>) = strip_wakes(
        &rings,
        &d,
        length,
        |_| 1.0,
        |s| rings.eps[rings.te_panel[s]],
    )
    .into_iter()
    .unzip();
    let mut m = influence::matrix(&rings);
    influence::add_wake_columns(&mut m, &rings, &free, 0.0, encounter);
    influence::add_wake_columns(&mut m, &rings, &attached, 0.0, None);
    let lu = influence::factor(m)?;
    let rhs: Vec<f64> = rings
        .colloc
        .iter()
        .zip(&rings.normal)
        .enumerate()
        .map(|(i, (p, n))| -kinematic(i, p).dot(n))
        .collect();
    let gamma = influence::solve(&lu, &rhs)?;

    let points = loads::load_points(&rings);
    let width: Vec<f64> = rings.panel_corners.iter().map(spanwise_width).collect();
    let wing = kernel::induced(&points, &rings.segments(&gamma), 0.0);
    let on = surfaces.of_load_points();
    let mut wake = vec![Vec3::zeros(); points.len()];
    // without core on their own surface, with that surface's encounter core
    // length elsewhere
    let eps = |s: usize| surfaces.eps[surfaces.of_strip[s]];
    for (s, (free, attached)) in strip_wakes(&rings, &d, length, |j| gamma[j], eps)
        .iter()
        .enumerate()
    {
        let v_free = match encounter {
            Some((surfaces, k)) => {
                surfaces.split_induced(&points, &on, surfaces.of_strip[s], |p, own| {
                    if own {
                        kernel::induced(p, free, 0.0)
                    } else {
                        Surfaces::encounter_core(k, |k| kernel::induced(p, free, k))
                    }
                })
            }
            None => kernel::induced(&points, free, 0.0),
        };
        let v_attached = kernel::induced(&points, attached, 0.0);
        for (w, (a, b)) in wake.iter_mut().zip(v_free.iter().zip(&v_attached)) {
            *w += a + b;
        }
        // the strip's trailing legs at other wings' load points where they act by
        // the plain law (the same surface or one touching it): through the junction
        // core
        let plain = |k: usize| encounter.is_none() || surfaces.plain(surfaces.of_strip[s], on[k]);
        for (k, v) in wake_junction_excluded(
            lattice,
            &rings,
            &points,
            3,
            &width,
            s,
            &d,
            length,
            gamma[rings.te_panel[s]],
        ) {
            if plain(k) {
                wake[k] -= v;
            }
        }
    }
    let velocity: Vec<Vec3> = points
        .iter()
        .zip(wing.iter().zip(&wake))
        .enumerate()
        .map(|(k, (p, (vw, vk)))| kinematic(k / 3, p) + vw + vk)
        .collect();
    let panel = loads::compute(&rings, &gamma, &velocity, None, &air, lattice, &flight);

    let te: Vec<(Vec3, Vec3)> = (0..rings.te_panel.len())
        .map(|s| rings.back_corners(s))
        .collect();
    let g_te: Vec<f64> = rings.te_panel.iter().map(|&j| gamma[j]).collect();
    let q = 0.5 * rho * flight.airspeed * flight.airspeed;
    let cd_trefftz = trefftz::induced_drag(&te, &g_te, &d, rho) / (q * lattice.reference.area);
    crate::flight::check_finite(&panel.loads)?;
    Ok(SteadySolution {
        loads: panel.loads,
        gamma,
        delta_cp: panel.delta_cp,
        cd_trefftz,
    })
}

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
use crate::solver::influence::{self, Rings, Stretch};
use crate::solver::loads;
use crate::solver::sources::Surfaces;
pub use crate::solver::sources::K_ENCOUNTER;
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
    let kinematic = |p: &Vec3| crate::flight::air_velocity(inputs, &r_ref, &stretch.physical(p));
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
        .map(|(p, n)| -kinematic(p).dot(n))
        .collect();
    let gamma = influence::solve(&lu, &rhs)?;

    let points = loads::load_points(&rings);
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
    }
    let velocity: Vec<Vec3> = points
        .iter()
        .zip(wing.iter().zip(&wake))
        .map(|(p, (vw, vk))| kinematic(p) + vw + vk)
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

//! Steady stability and control derivatives by central differences of steady
//! solutions around a flight state (thesis 3.3.4, fderivativesst of appendix A).
//!
//! Rates are nondimensional as in the NASA system the thesis uses: p b/2V, q c/2V,
//! r b/2V; angles and deflections in radians. Coefficients are the solver's: CL, CD
//! (induced), CY in wind axes; Cl, Cm, Cn in body axes about the reference point.

use crate::error::{Error, Result};
use crate::flight::{Air, FlightCondition, Inputs, Loads};
use crate::lattice::Lattice;
use crate::solver::steady;
use crate::unsteady::Simulation;
use rayon::prelude::*;

/// A steady flight state: angle of attack, sideslip [rad], airspeed [m/s], body rates
/// p, q, r [rad/s] and control deflections [rad] (order of `Lattice::controls`).
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Angle of attack [rad].
    pub alpha: f64,
    /// Sideslip [rad].
    pub beta: f64,
    /// Airspeed [m/s].
    pub speed: f64,
    /// Body rates p, q, r [rad/s].
    pub rates: [f64; 3],
    /// One deflection [rad] per control, in the order of `Lattice::controls`.
    pub deflections: Vec<f64>,
}

impl State {
    /// Straight flight at `alpha`, `beta`, `speed`, no rates, controls neutral.
    pub fn new(lattice: &Lattice, alpha: f64, beta: f64, speed: f64) -> State {
        State {
            alpha,
            beta,
            speed,
            rates: [0.0; 3],
            deflections: vec![0.0; lattice.controls.len()],
        }
    }

    /// Simulation inputs (body axes, level attitude, no wind) for this state: the
    /// air comes at the aircraft with `u = V cos a cos b, v = V sin b, w = V sin a cos b`.
    pub fn inputs(&self) -> Inputs {
        let (sa, ca) = self.alpha.sin_cos();
        let (sb, cb) = self.beta.sin_cos();
        Inputs {
            velocity: [self.speed * ca * cb, self.speed * sb, self.speed * sa * cb],
            rates: self.rates,
            attitude: [0.0; 3],
            deflections: self.deflections.clone(),
            ..Inputs::at_rest(self.deflections.len())
        }
    }
}

/// The six coefficients in the order of [`COEFFICIENTS`].
pub fn coefficients(l: &Loads) -> [f64; 6] {
    [l.cl, l.cd, l.cy, l.cl_roll, l.cm, l.cn]
}

/// Coefficient names, as used in derivative names.
pub const COEFFICIENTS: [&str; 6] = ["CL", "CD", "CY", "Cl", "Cm", "Cn"];

/// Step sizes of the central differences: angles and deflections [rad] and
/// nondimensional rates. The steady VLM is nearly linear in these, so the truncation
/// error (order h^2) is far below the round-off of the solve.
pub const ANGLE_STEP: f64 = 1e-3;
/// Step of the nondimensional rates (p b / 2V, q c / 2V, r b / 2V), likewise.
pub const RATE_STEP: f64 = 1e-3;

/// The perturbable variables: name in derivative names and how a step changes the
/// state.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Variable {
    Alpha,
    Beta,
    /// Body rate index 0 = p, 1 = q, 2 = r.
    Rate(usize),
    Control(usize),
}

impl Variable {
    fn step(self) -> f64 {
        match self {
            Variable::Rate(_) => RATE_STEP,
            _ => ANGLE_STEP,
        }
    }

    /// `state` with the variable increased by `h` (nondimensional for rates).
    fn perturbed(self, state: &State, lattice: &Lattice, h: f64) -> State {
        let mut s = state.clone();
        let r = &lattice.reference;
        match self {
            Variable::Alpha => s.alpha += h,
            Variable::Beta => s.beta += h,
            // p b/2V, q c/2V, r b/2V
            Variable::Rate(k) => {
                let length = if k == 1 { r.chord } else { r.span };
                s.rates[k] += h * 2.0 * state.speed / length;
            }
            Variable::Control(k) => s.deflections[k] += h,
        }
        s
    }
}

/// Steady derivatives, named `<coefficient>_<variable>` (CL_alpha, Cn_r, ...), in a
/// stable order.
#[derive(Debug, Clone, PartialEq)]
pub struct Derivatives {
    /// (name, value) in a stable order, named `<coefficient>_<variable>`.
    pub values: Vec<(String, f64)>,
}

impl Derivatives {
    /// The derivative called `name`, if reported.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.values.iter().find(|(n, _)| n == name).map(|(_, v)| *v)
    }
}

/// Which derivatives of each variable are reported: the longitudinal ones
/// for alpha and q, the lateral ones for beta, p, r, all six for controls.
fn reported(v: Variable) -> &'static [usize] {
    match v {
        Variable::Alpha => &[0, 1, 4],   // CL CD Cm
        Variable::Beta => &[2, 3, 5],    // CY Cl Cn
        Variable::Rate(1) => &[0, 4],    // CL Cm
        Variable::Rate(_) => &[2, 3, 5], // CY Cl Cn
        Variable::Control(_) => &[0, 1, 2, 3, 4, 5],
    }
}

/// The six coefficients and the hinge moment coefficient of every control.
fn with_hinges(l: &Loads) -> Vec<f64> {
    let hinges = l.hinges.iter().map(|h| h.coefficient);
    coefficients(l).into_iter().chain(hinges).collect()
}

/// Derivatives of the six coefficients (then of every control's hinge moment
/// coefficient) with respect to `v`: central difference of two steady solutions
/// (solved in parallel) with the encounter core factor `k_encounter`.
fn central(
    lattice: &Lattice,
    state: &State,
    (air, k_encounter): (Air, f64),
    v: Variable,
) -> Result<Vec<f64>> {
    let solve = |h: f64| {
        steady::solve_with(
            lattice,
            &v.perturbed(state, lattice, h).inputs(),
            air,
            k_encounter,
        )
    };
    let (plus, minus) = rayon::join(|| solve(v.step()), || solve(-v.step()));
    let (plus, minus) = (with_hinges(&plus?.loads), with_hinges(&minus?.loads));
    Ok(plus
        .iter()
        .zip(&minus)
        .map(|(p, m)| (p - m) / (2.0 * v.step()))
        .collect())
}

/// How far the steady lift of `lattice` is from smooth in alpha about `state`: the
/// one-sided differences of CL over the [`ANGLE_STEP`] below and above, and their
/// mismatch |d+ - d-| / max(|d+|, |d-|). A lattice whose wakes and junctions it
/// resolves gives loads smooth in alpha: the mismatch is then of the order of
/// ANGLE_STEP times CL''/CL_alpha (below 1e-2 on every aircraft of the AVL
/// comparison, docs/validation.md). A wake leg or a junction passing a collocation
/// point closer than its strips resolve makes CL jump as it sweeps past, and the
/// mismatch is of order one (AVL's `d81.avl`: CL 32.5, 1.09, -0.45 at 1.9, 1.95,
/// 2 deg). Near such a crossing the lift may also be smooth but steep: see
/// [`lift_slope_limit`].
pub fn lift_smoothness(
    lattice: &Lattice,
    state: &State,
    air: impl Into<Air>,
    k_encounter: f64,
) -> Result<(f64, f64, f64)> {
    Ok(smoothness_and_solution(lattice, state, air.into(), k_encounter)?.0)
}

/// [`lift_smoothness`] and the steady circulations at `state` (its middle solve).
fn smoothness_and_solution(
    lattice: &Lattice,
    state: &State,
    air: Air,
    k_encounter: f64,
) -> Result<((f64, f64, f64), Vec<f64>)> {
    let solve = |h: f64| {
        let s = Variable::Alpha.perturbed(state, lattice, h);
        steady::solve_with(lattice, &s.inputs(), air, k_encounter)
    };
    let (mid, (below, above)) = rayon::join(
        || solve(0.0),
        || rayon::join(|| solve(-ANGLE_STEP), || solve(ANGLE_STEP)),
    );
    let (mid, below, above) = (mid?, below?.loads.cl, above?.loads.cl);
    let (down, up) = (mid.loads.cl - below, above - mid.loads.cl);
    let mismatch = (up - down).abs() / up.abs().max(down.abs()).max(f64::MIN_POSITIVE);
    Ok(((down, up, mismatch), mid.gamma))
}

/// The largest mismatch of the one-sided lift differences taken as smooth
/// ([`lift_smoothness`]): 10 times the largest on the AVL comparison's aircraft, a
/// hundredth of d81's jumps.
pub const SMOOTHNESS_LIMIT: f64 = 0.1;

/// The warnings of a steady solution of `lattice` at `state` that the lattice does
/// not resolve, one message per finding (empty for a resolved lattice): a wake by
/// the plain law close to another wing's collocation point
/// ([`steady::unresolved_wakes`]), a lift slope beyond [`lift_slope_limit`] and a
/// lift not smooth in alpha ([`lift_smoothness`] beyond [`SMOOTHNESS_LIMIT`]), both
/// of which whatever passes a collocation point too closely gives. Three steady
/// solves (at alpha and [`ANGLE_STEP`] either side, in parallel). The command line
/// prints these after `steady` and `derivatives`; the FMU logs them once per
/// instance at its initial solution.
pub fn unresolved(
    lattice: &Lattice,
    state: &State,
    air: impl Into<Air>,
    k_encounter: f64,
) -> Result<Vec<String>> {
    let ((down, up, mismatch), gamma) =
        smoothness_and_solution(lattice, state, air.into(), k_encounter)?;
    let mut warnings = steady::unresolved_wakes(lattice, &state.inputs(), k_encounter, &gamma)?;
    let h = ANGLE_STEP;
    let limit = lift_slope_limit(lattice);
    let slope = (up + down) / (2.0 * h);
    if slope.abs() > limit {
        warnings.push(format!(
            "the lift slope here, {slope:.4e} per rad, is beyond what the lattice's \
             planform can carry ({limit:.3e}, twice 2 pi on its area over the reference \
             area): a wake or a junction passes a collocation point closer than the \
             lattice resolves; do not use these results (move the surface or its \
             junction, or refine its strips there)"
        ));
    }
    if mismatch > SMOOTHNESS_LIMIT {
        warnings.push(format!(
            "the lift is not smooth in the angle of attack here: CL changes by {down:.3e} \
             over the {h:e} rad below and by {up:.3e} over the {h:e} rad above (a resolved \
             lattice gives loads smooth in alpha): a wake or a junction passes a \
             collocation point closer than the lattice resolves; do not use these results \
             (move the surface or its junction, or refine its strips there)"
        ));
    }
    Ok(warnings)
}

/// [`unresolved`] at the initial inputs of `sim` (its air-relative angles,
/// airspeed, body rates and deflections; its settings' air and encounter core).
pub fn unresolved_at_start(sim: &Simulation) -> Result<Vec<String>> {
    let inputs = sim.inputs();
    let flight = FlightCondition::of(inputs)?;
    let s = sim.settings();
    let (air, _) = Air::of_flight(
        s.rho,
        s.compressibility,
        inputs.altitude,
        flight.airspeed,
        s.mach,
    );
    let state = State {
        alpha: flight.alpha,
        beta: flight.beta,
        speed: flight.airspeed,
        rates: inputs.rates,
        deflections: inputs.deflections.clone(),
    };
    unresolved(sim.lattice(), &state, air, s.k_encounter)
}

/// An upper bound of |CL_alpha| [1/rad] for `lattice`: twice thin-airfoil theory's
/// 2 pi on all of its planform (the panels' areas projected on the aircraft's x-y
/// plane) over the reference area. A finite wing's slope is below 2 pi on its own
/// area, and wings in each other's downwash lift less, not more; the factor two
/// leaves room for a wall or ground plane (an image of the lattice). A slope beyond
/// it is a crossing the lattice does not resolve, not lift.
pub fn lift_slope_limit(lattice: &Lattice) -> f64 {
    let planform: f64 = lattice.panels.iter().map(|p| p.area_vector().z.abs()).sum();
    4.0 * std::f64::consts::PI * planform / lattice.reference.area
}

/// Quasi-steady derivatives of CL CD CY Cl Cm Cn with respect to the nondimensional
/// body rate `axis` (0: p b/2V, 1: q c/2V, 2: r b/2V) about `state`.
pub fn rate(
    lattice: &Lattice,
    state: &State,
    air: impl Into<Air>,
    axis: usize,
) -> Result<[f64; 6]> {
    if axis > 2 {
        return Err(Error::Value(format!(
            "body rate axis {axis} (0 p, 1 q, 2 r)"
        )));
    }
    let d = central(
        lattice,
        state,
        (air.into(), steady::K_ENCOUNTER),
        Variable::Rate(axis),
    )?;
    Ok(std::array::from_fn(|c| d[c]))
}

/// Central-difference derivatives of the steady solution of `lattice` about `state`
/// in `air` (a density, or an [`Air`] with the Mach number held fixed): CL_alpha CD_alpha Cm_alpha CY_beta Cl_beta Cn_beta CL_q Cm_q CY_p
/// Cl_p Cn_p CY_r Cl_r Cn_r and, per control `name`, CL_delta_name ... Cn_delta_name;
/// per control `name` the hinge moment derivatives Ch_name_alpha, Ch_name_beta and
/// Ch_name_delta_other for every control `other`.
pub fn steady(lattice: &Lattice, state: &State, air: impl Into<Air>) -> Result<Derivatives> {
    steady_with(lattice, state, air, steady::K_ENCOUNTER)
}

/// [`steady`] with the encounter core factor `k_encounter` of the steady solution
/// ([`steady::solve_with`]).
pub fn steady_with(
    lattice: &Lattice,
    state: &State,
    air: impl Into<Air>,
    k_encounter: f64,
) -> Result<Derivatives> {
    let air = air.into();
    if state.deflections.len() != lattice.controls.len() {
        return Err(Error::Value(format!(
            "{} control deflections given for {} controls",
            state.deflections.len(),
            lattice.controls.len()
        )));
    }
    let mut variables = vec![
        ("alpha".to_string(), Variable::Alpha),
        ("beta".to_string(), Variable::Beta),
        ("q".to_string(), Variable::Rate(1)),
        ("p".to_string(), Variable::Rate(0)),
        ("r".to_string(), Variable::Rate(2)),
    ];
    for (k, c) in lattice.controls.iter().enumerate() {
        variables.push((format!("delta_{}", c.name), Variable::Control(k)));
    }
    let results: Vec<Vec<f64>> = variables
        .par_iter()
        .map(|(_, v)| central(lattice, state, (air, k_encounter), *v))
        .collect::<Result<_>>()?;
    let mut values = Vec::new();
    for ((name, v), d) in variables.iter().zip(&results) {
        for &c in reported(*v) {
            values.push((format!("{}_{name}", COEFFICIENTS[c]), d[c]));
        }
        if !matches!(v, Variable::Rate(_)) {
            for (control, ch) in lattice.controls.iter().zip(&d[6..]) {
                values.push((format!("Ch_{}_{name}", control.name), *ch));
            }
        }
    }
    Ok(Derivatives { values })
}

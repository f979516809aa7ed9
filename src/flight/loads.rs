//! The loads a solve returns (the FMU's outputs) and their finiteness check.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Loads and flight condition after a solve.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Loads {
    /// Fx, Fy, Fz [N]: aerodynamic force, body axes.
    pub force: [f64; 3],
    /// Mx, My, Mz [N m]: moment about the reference point, body axes.
    pub moment: [f64; 3],
    /// Lift, (induced) drag and side force coefficients, wind axes.
    pub cl: f64,
    /// Induced drag coefficient.
    pub cd: f64,
    /// Side force coefficient.
    pub cy: f64,
    /// Roll, pitch, yaw moment coefficients, body axes (b_ref, c_ref, b_ref).
    pub cl_roll: f64,
    /// Pitching moment coefficient.
    pub cm: f64,
    /// Yawing moment coefficient.
    pub cn: f64,
    /// Angle of attack and sideslip [rad] of the air relative to the aircraft.
    pub alpha: f64,
    /// Sideslip [rad].
    pub beta: f64,
    /// Airspeed [m/s].
    pub airspeed: f64,
    /// Mach number of the flight (airspeed over the speed of sound; 0 when the
    /// solve was given a density only).
    #[serde(default)]
    pub mach: f64,
    /// Hinge moment of every control, in the order of `Lattice::controls`.
    #[serde(default)]
    pub hinges: Vec<HingeMoment>,
}

/// The aerodynamic moment about a control's hinge line.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct HingeMoment {
    /// H [N m] about the hinge line, positive in the sense of a positive deflection
    /// (trailing edge down): the sum of both sides' on a mirrored wing.
    pub moment: f64,
    /// Ch = H / (q S_c c_c), S_c the control's area aft of the hinge line and c_c
    /// its mean chord there (area over the span along the hinge line).
    pub coefficient: f64,
    /// The left (y < 0) and right side's H [N m], each positive in the sense of a
    /// positive deflection of that side (0 where the control has no such side).
    pub left: f64,
    /// See `left`.
    pub right: f64,
}

/// One of a control's hinge-moment outputs: every writer of loads (the FMU's
/// variables, the CSV histories) names and reads them through this one list.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HingeOutput {
    /// `H_<name>` [N m], both sides' sum on a mirrored wing.
    Moment,
    /// `Ch_<name>`.
    Coefficient,
    /// `H_<name>_left` [N m] (mirrored wings only).
    Left,
    /// `H_<name>_right` [N m] (mirrored wings only).
    Right,
}

impl HingeOutput {
    /// The outputs of a control: with its sides apart on a mirrored wing.
    pub fn of(mirrored: bool) -> &'static [HingeOutput] {
        use HingeOutput::*;
        if mirrored {
            &[Moment, Coefficient, Left, Right]
        } else {
            &[Moment, Coefficient]
        }
    }

    /// The output's name for the control named `control`.
    pub fn name(self, control: &str) -> String {
        match self {
            HingeOutput::Moment => format!("H_{control}"),
            HingeOutput::Coefficient => format!("Ch_{control}"),
            HingeOutput::Left => format!("H_{control}_left"),
            HingeOutput::Right => format!("H_{control}_right"),
        }
    }

    /// The output's value in `h`.
    pub fn value(self, h: &HingeMoment) -> f64 {
        match self {
            HingeOutput::Moment => h.moment,
            HingeOutput::Coefficient => h.coefficient,
            HingeOutput::Left => h.left,
            HingeOutput::Right => h.right,
        }
    }
}

impl Loads {
    /// The scalar outputs by their FMU names, in the FMU's order (the hinge
    /// moments, named after the lattice's controls, apart): one list for every
    /// writer of loads and for the finiteness check.
    pub fn values(&self) -> [(&'static str, f64); 16] {
        let [fx, fy, fz] = self.force;
        let [mx, my, mz] = self.moment;
        [
            ("Fx", fx),
            ("Fy", fy),
            ("Fz", fz),
            ("Mx", mx),
            ("My", my),
            ("Mz", mz),
            ("CL", self.cl),
            ("CD", self.cd),
            ("CY", self.cy),
            ("Cl", self.cl_roll),
            ("Cm", self.cm),
            ("Cn", self.cn),
            ("alpha", self.alpha),
            ("beta", self.beta),
            ("airspeed", self.airspeed),
            ("mach", self.mach),
        ]
    }
}

/// Rejects loads with non-finite numbers (every output of [`Loads::values`] and
/// every hinge moment).
pub fn check_finite(loads: &Loads) -> Result<()> {
    let hinges = loads
        .hinges
        .iter()
        .flat_map(|h| [h.moment, h.coefficient, h.left, h.right]);
    let mut all = loads.values().into_iter().map(|(_, v)| v).chain(hinges);
    if all.any(|x: f64| !x.is_finite()) {
        return Err(Error::Solver(
            "the loads are not finite (a diverging wake? try larger core factors k_wing, k_wake, \
             thesis 3.3.6, or a smaller time step)"
                .into(),
        ));
    }
    Ok(())
}

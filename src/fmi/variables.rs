//! THE variable table of the FMU: one list, built per aircraft (one `delta_<name>`
//! input per control surface), from which the C API resolves value references and
//! from which `modelDescription.xml` and `documentation/index.html` are generated.
//!
//! The value reference of a variable is its index in the table (unique over all
//! types, which FMI 2 allows); a getter or setter checks that the variable has the
//! type of the call.

#[cfg(test)]
use crate::flight::HingeMoment;
use crate::flight::{HingeOutput, Inputs, Loads};

use crate::unsteady::Settings;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_6, TAU};

/// Range of the deflection inputs [rad]: +-30 deg, about the travel of real
/// control surfaces and beyond the small deflections a vortex lattice models
/// (the surface is turned as a flat plate, without separation).
pub const MAX_DEFLECTION: f64 = FRAC_PI_6;

/// Range of the body rates [rad/s]: +-one revolution per second (360 deg/s), past
/// the roll rate of aerobatic aircraft (about 400 deg/s only in snap rolls); a
/// rate given in deg/s instead of rad/s exceeds it from about 6 deg/s... of
/// nothing, so the bound only catches gross unit mistakes above 2 pi.
pub const MAX_RATE: f64 = TAU;

/// FMI base type of a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Type {
    Real,
    Integer,
    Boolean,
    String,
}

impl Type {
    pub fn name(self) -> &'static str {
        match self {
            Type::Real => "Real",
            Type::Integer => "Integer",
            Type::Boolean => "Boolean",
            Type::String => "String",
        }
    }
}

/// FMI causality. Parameters are `fixed` (set before fmi2ExitInitializationMode),
/// inputs and outputs vary with time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
}

impl Causality {
    pub fn name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        }
    }
}

/// Units of the XML `UnitDefinitions` (SI; angles with display unit degrees;
/// `1` for the dimensionless coefficients).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Unit {
    One,
    Metre,
    MetrePerSecond,
    Radian,
    RadianPerSecond,
    Newton,
    NewtonMetre,
    KilogramPerCubicMetre,
}

impl Unit {
    pub const ALL: [Unit; 8] = [
        Unit::One,
        Unit::Metre,
        Unit::MetrePerSecond,
        Unit::Radian,
        Unit::RadianPerSecond,
        Unit::Newton,
        Unit::NewtonMetre,
        Unit::KilogramPerCubicMetre,
    ];

    /// The unit's name as FMI tools print it.
    pub fn name(self) -> &'static str {
        match self {
            Unit::One => "1",
            Unit::Metre => "m",
            Unit::MetrePerSecond => "m/s",
            Unit::Radian => "rad",
            Unit::RadianPerSecond => "rad/s",
            Unit::Newton => "N",
            Unit::NewtonMetre => "N.m",
            Unit::KilogramPerCubicMetre => "kg/m3",
        }
    }

    /// Exponents of the SI base units, `(name, exponent)`, for `<BaseUnit>`.
    pub fn base_units(self) -> &'static [(&'static str, i32)] {
        match self {
            Unit::One => &[],
            Unit::Metre => &[("m", 1)],
            Unit::MetrePerSecond => &[("m", 1), ("s", -1)],
            Unit::Radian => &[("rad", 1)],
            Unit::RadianPerSecond => &[("rad", 1), ("s", -1)],
            Unit::Newton => &[("kg", 1), ("m", 1), ("s", -2)],
            Unit::NewtonMetre => &[("kg", 1), ("m", 2), ("s", -2)],
            Unit::KilogramPerCubicMetre => &[("kg", 1), ("m", -3)],
        }
    }

    /// Display unit `(name, factor)` with display value = factor * value.
    pub fn display_unit(self) -> Option<(&'static str, f64)> {
        match self {
            Unit::Radian => Some(("deg", 180.0 / std::f64::consts::PI)),
            Unit::RadianPerSecond => Some(("deg/s", 180.0 / std::f64::consts::PI)),
            _ => None,
        }
    }
}

/// A value of any FMI type; the instance keeps one per variable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

impl Value {
    pub fn ty(&self) -> Type {
        match self {
            Value::Real(_) => Type::Real,
            Value::Integer(_) => Type::Integer,
            Value::Boolean(_) => Type::Boolean,
            Value::String(_) => Type::String,
        }
    }

    /// The value as written in a `start` attribute.
    pub fn to_xml(&self) -> String {
        match self {
            Value::Real(x) => format_real(*x),
            Value::Integer(i) => i.to_string(),
            Value::Boolean(b) => b.to_string(),
            Value::String(s) => s.clone(),
        }
    }
}

/// Shortest text that reads back to the same f64: Rust's `Debug` for f64 is
/// round-trip exact, keeps a decimal point ("1.0") and uses an exponent for very
/// large or small magnitudes ("1e-300"), all valid `xs:double`.
pub fn format_real(x: f64) -> String {
    format!("{x:?}")
}

/// Solver parameter a variable drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Parameter {
    Rho,
    Compressibility,
    KWing,
    KWake,
    KEncounter,
    MinAirspeed,
    TeFactor,
    MaxWakeRows,
    MaxRowLength,
    FreeWake,
    SteadyStart,
    VtkDir,
    VtkEvery,
    GustShape,
    GustAmplitude,
    GustLength,
    GustStart,
    GustDirection,
}

/// Simulation output a variable publishes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Output {
    Force(usize),
    Moment(usize),
    Lift,
    Drag,
    Side,
    Roll,
    Pitch,
    Yaw,
    Alpha,
    Beta,
    Airspeed,
    Mach,
    WakePanels,
    /// A hinge-moment output of control k.
    Hinge(usize, HingeOutput),
}

/// What a variable is connected to inside the FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Binding {
    Velocity(usize),
    Rate(usize),
    Attitude(usize),
    Deflection(usize),
    Wind(usize),
    Altitude,
    /// gust_u, gust_v, gust_w (0-2) and gust_p, gust_q, gust_r (3-5).
    Turbulence(usize),
    Parameter(Parameter),
    Output(Output),
}

/// One row of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Variable {
    pub name: String,
    pub ty: Type,
    pub causality: Causality,
    pub unit: Option<Unit>,
    pub description: String,
    /// Start value (inputs and parameters; outputs are calculated).
    pub start: Option<Value>,
    /// `min` of the XML. A parameter below it is refused; an input outside
    /// `[min, max]` is accepted with a warning (see [`Variable::out_of_range`]).
    pub min: Option<f64>,
    /// `max` of the XML (inputs only).
    pub max: Option<f64>,
    pub binding: Binding,
}

impl Variable {
    /// FMI variability: parameters are fixed, the Integer output is discrete.
    pub fn variability(&self) -> &'static str {
        match (self.causality, self.ty) {
            (Causality::Parameter, _) => "fixed",
            (_, Type::Real) => "continuous",
            _ => "discrete",
        }
    }

    /// The warning for an input `x` outside `[min, max]`, naming the variable and
    /// its unit: angles and rates outside their range are almost always degrees
    /// given for radians (2 for delta_elevator is 115 deg), which a vortex lattice
    /// would fly silently.
    pub fn out_of_range(&self, x: f64) -> Option<String> {
        if self.causality != Causality::Input {
            return None;
        }
        let (lo, hi) = (
            self.min.unwrap_or(f64::NEG_INFINITY),
            self.max.unwrap_or(f64::INFINITY),
        );
        if (lo..=hi).contains(&x) {
            return None;
        }
        let unit = self.unit.map_or("", Unit::name);
        Some(format!(
            "'{}' = {x} {unit} is outside its range [{lo}, {hi}] {unit}: the value is used as \
             given, but '{}' is in radians{}; was it given in degrees?",
            self.name,
            self.name,
            if unit == "rad/s" { " per second" } else { "" },
        ))
    }

    /// FMI `initial` attribute (inputs carry none).
    pub fn initial(&self) -> Option<&'static str> {
        match self.causality {
            Causality::Parameter => Some("exact"),
            Causality::Input => None,
            Causality::Output => Some("calculated"),
        }
    }
}

/// Static part of the table: every variable except the per-control deflections.
/// `(name, type, causality, unit, binding, description)`.
type StaticRow = (
    &'static str,
    Type,
    Causality,
    Option<Unit>,
    Binding,
    &'static str,
);

const KINEMATIC_INPUTS: &[StaticRow] = &[
    (
        "u",
        Type::Real,
        Causality::Input,
        Some(Unit::MetrePerSecond),
        Binding::Velocity(0),
        "Velocity of the aircraft relative to the earth, body x (forward)",
    ),
    (
        "v",
        Type::Real,
        Causality::Input,
        Some(Unit::MetrePerSecond),
        Binding::Velocity(1),
        "Velocity of the aircraft relative to the earth, body y (right)",
    ),
    (
        "w",
        Type::Real,
        Causality::Input,
        Some(Unit::MetrePerSecond),
        Binding::Velocity(2),
        "Velocity of the aircraft relative to the earth, body z (down)",
    ),
    (
        "p",
        Type::Real,
        Causality::Input,
        Some(Unit::RadianPerSecond),
        Binding::Rate(0),
        "Roll rate about body x (right wing down positive)",
    ),
    (
        "q",
        Type::Real,
        Causality::Input,
        Some(Unit::RadianPerSecond),
        Binding::Rate(1),
        "Pitch rate about body y (nose up positive)",
    ),
    (
        "r",
        Type::Real,
        Causality::Input,
        Some(Unit::RadianPerSecond),
        Binding::Rate(2),
        "Yaw rate about body z (nose right positive)",
    ),
    (
        "phi",
        Type::Real,
        Causality::Input,
        Some(Unit::Radian),
        Binding::Attitude(0),
        "Roll angle (Euler 3-2-1, body relative to north-east-down)",
    ),
    (
        "theta",
        Type::Real,
        Causality::Input,
        Some(Unit::Radian),
        Binding::Attitude(1),
        "Pitch angle (Euler 3-2-1, body relative to north-east-down)",
    ),
    (
        "psi",
        Type::Real,
        Causality::Input,
        Some(Unit::Radian),
        Binding::Attitude(2),
        "Heading angle (Euler 3-2-1, body relative to north-east-down)",
    ),
];

const WIND_INPUTS: &[StaticRow] = &[
    (
        "wind_n",
        Type::Real,
        Causality::Input,
        Some(Unit::MetrePerSecond),
        Binding::Wind(0),
        "Uniform wind (velocity of the air relative to the earth), north component",
    ),
    (
        "wind_e",
        Type::Real,
        Causality::Input,
        Some(Unit::MetrePerSecond),
        Binding::Wind(1),
        "Uniform wind (velocity of the air relative to the earth), east component",
    ),
    (
        "wind_d",
        Type::Real,
        Causality::Input,
        Some(Unit::MetrePerSecond),
        Binding::Wind(2),
        "Uniform wind (velocity of the air relative to the earth), down component",
    ),
    (
        "altitude",
        Type::Real,
        Causality::Input,
        Some(Unit::Metre),
        Binding::Altitude,
        "Geopotential altitude above mean sea level (U.S. Standard Atmosphere 1976 to 32 km, clamped with a warning beyond): the speed of sound of mach, and the density when rho = 0",
    ),
];

/// The turbulence a master's Dryden or von Karman blocks feed in
/// ([`crate::flight::gust`]: the linear wind field about the reference point).
const TURBULENCE_INPUTS: &[StaticRow] = &[
    ("gust_u", Type::Real, Causality::Input, Some(Unit::MetrePerSecond), Binding::Turbulence(0),
     "Turbulence velocity of the air, body x (forward), added to the wind; the wake convects with it"),
    ("gust_v", Type::Real, Causality::Input, Some(Unit::MetrePerSecond), Binding::Turbulence(1),
     "Turbulence velocity of the air, body y (right), added to the wind; the wake convects with it"),
    ("gust_w", Type::Real, Causality::Input, Some(Unit::MetrePerSecond), Binding::Turbulence(2),
     "Turbulence velocity of the air, body z (down), added to the wind; the wake convects with it"),
    ("gust_p", Type::Real, Causality::Input, Some(Unit::RadianPerSecond), Binding::Turbulence(3),
     "Turbulence angular velocity of the air about body x through the reference point (MIL-F-8785C p_g = dw_g/dy): acts on the lattice like a roll rate -gust_p; not on the wake"),
    ("gust_q", Type::Real, Causality::Input, Some(Unit::RadianPerSecond), Binding::Turbulence(4),
     "Turbulence angular velocity of the air about body y through the reference point (q_g = -dw_g/dx, the air's own rate; MIL-F-8785C leaves the sign open): acts on the lattice like a pitch rate -gust_q; not on the wake"),
    ("gust_r", Type::Real, Causality::Input, Some(Unit::RadianPerSecond), Binding::Turbulence(5),
     "Turbulence angular velocity of the air about body z through the reference point (r_g = dv_g/dx, the air's own rate; MIL-F-8785C leaves the sign open): acts on the lattice like a yaw rate -gust_r; not on the wake"),
];

const OUTPUTS: &[StaticRow] = &[
    (
        "Fx",
        Type::Real,
        Causality::Output,
        Some(Unit::Newton),
        Binding::Output(Output::Force(0)),
        "Aerodynamic force, body x (forward), at t",
    ),
    (
        "Fy",
        Type::Real,
        Causality::Output,
        Some(Unit::Newton),
        Binding::Output(Output::Force(1)),
        "Aerodynamic force, body y (right), at t",
    ),
    (
        "Fz",
        Type::Real,
        Causality::Output,
        Some(Unit::Newton),
        Binding::Output(Output::Force(2)),
        "Aerodynamic force, body z (down), at t",
    ),
    (
        "Mx",
        Type::Real,
        Causality::Output,
        Some(Unit::NewtonMetre),
        Binding::Output(Output::Moment(0)),
        "Aerodynamic moment about the reference point, body x (rolling, right wing down positive)",
    ),
    (
        "My",
        Type::Real,
        Causality::Output,
        Some(Unit::NewtonMetre),
        Binding::Output(Output::Moment(1)),
        "Aerodynamic moment about the reference point, body y (pitching, nose up positive)",
    ),
    (
        "Mz",
        Type::Real,
        Causality::Output,
        Some(Unit::NewtonMetre),
        Binding::Output(Output::Moment(2)),
        "Aerodynamic moment about the reference point, body z (yawing, nose right positive)",
    ),
    (
        "CL",
        Type::Real,
        Causality::Output,
        Some(Unit::One),
        Binding::Output(Output::Lift),
        "Lift coefficient, wind axes, on S_ref",
    ),
    (
        "CD",
        Type::Real,
        Causality::Output,
        Some(Unit::One),
        Binding::Output(Output::Drag),
        "Induced drag coefficient, wind axes, on S_ref",
    ),
    (
        "CY",
        Type::Real,
        Causality::Output,
        Some(Unit::One),
        Binding::Output(Output::Side),
        "Side force coefficient, wind axes, on S_ref",
    ),
    (
        "Cl",
        Type::Real,
        Causality::Output,
        Some(Unit::One),
        Binding::Output(Output::Roll),
        "Rolling moment coefficient, body axes, on S_ref b_ref",
    ),
    (
        "Cm",
        Type::Real,
        Causality::Output,
        Some(Unit::One),
        Binding::Output(Output::Pitch),
        "Pitching moment coefficient, body axes, on S_ref c_ref",
    ),
    (
        "Cn",
        Type::Real,
        Causality::Output,
        Some(Unit::One),
        Binding::Output(Output::Yaw),
        "Yawing moment coefficient, body axes, on S_ref b_ref",
    ),
    (
        "alpha",
        Type::Real,
        Causality::Output,
        Some(Unit::Radian),
        Binding::Output(Output::Alpha),
        "Angle of attack atan2(w_a, u_a), with (u_a, v_a, w_a) the velocity of the aircraft relative to the air in body axes",
    ),
    (
        "beta",
        Type::Real,
        Causality::Output,
        Some(Unit::Radian),
        Binding::Output(Output::Beta),
        "Sideslip angle asin(v_a / airspeed), with (u_a, v_a, w_a) the velocity of the aircraft relative to the air in body axes",
    ),
    (
        "airspeed",
        Type::Real,
        Causality::Output,
        Some(Unit::MetrePerSecond),
        Binding::Output(Output::Airspeed),
        "Airspeed (speed of the aircraft relative to the air)",
    ),
    (
        "mach",
        Type::Real,
        Causality::Output,
        None,
        Binding::Output(Output::Mach),
        "Mach number: airspeed over the standard atmosphere's speed of sound at the altitude",
    ),
    (
        "wake_panels",
        Type::Integer,
        Causality::Output,
        None,
        Binding::Output(Output::WakePanels),
        "Number of wake vortex rings currently held",
    ),
];

const PARAMETERS: &[StaticRow] = &[
    ("rho", Type::Real, Causality::Parameter, Some(Unit::KilogramPerCubicMetre),
     Binding::Parameter(Parameter::Rho),
     "Air density; 0 = the standard atmosphere's at the altitude input"),
    ("compressibility", Type::Boolean, Causality::Parameter, None,
     Binding::Parameter(Parameter::Compressibility),
     "true: Prandtl-Glauert-Goethert correction at the Mach number (lattice stretched by 1/beta along x, quasi-steady; warning above Mach 0.7, held at Mach 0.95 above it)"),
    ("k_wing", Type::Real, Causality::Parameter, None, Binding::Parameter(Parameter::KWing),
     "Vortex core factor k of the wing segments (thesis Eq. 3.25); acts on the wake motion only"),
    ("k_wake", Type::Real, Causality::Parameter, None, Binding::Parameter(Parameter::KWake),
     "Vortex core factor k of the wake segments (thesis Eq. 3.25); acts on the surface that shed them and on the wake"),
    ("te_factor", Type::Real, Causality::Parameter, None, Binding::Parameter(Parameter::TeFactor),
     "Trailing-edge ring length factor K of thesis Eq. 3.7 (ring length = K V dt)"),
    ("max_wake_rows", Type::Integer, Causality::Parameter, None,
     Binding::Parameter(Parameter::MaxWakeRows),
     "Wake rows kept; older rows are dropped and the oldest kept row continues as trailing legs along the free stream (0 = unlimited)"),
    ("max_row_length", Type::Real, Causality::Parameter, Some(Unit::Metre),
     Binding::Parameter(Parameter::MaxRowLength),
     "Longest wake row: a doStep whose row (airspeed times step) would be longer is divided into sub-steps that each shed one row (0 disables); also the row length of the wake a steady start lays"),
    ("free_wake", Type::Boolean, Causality::Parameter, None, Binding::Parameter(Parameter::FreeWake),
     "true: force-free wake rolling up with the induced velocity (thesis Eq. 3.23); false: rigid wake convected with the wind"),
    ("steady_start", Type::Boolean, Causality::Parameter, None,
     Binding::Parameter(Parameter::SteadyStart),
     "true: start from the converged steady solution of the initial inputs; false: impulsive start without wake (thesis cases)"),
    ("vtk_dir", Type::String, Causality::Parameter, None, Binding::Parameter(Parameter::VtkDir),
     "Folder for ParaView files of lattice and wake (empty = no output)"),
    ("vtk_every", Type::Integer, Causality::Parameter, None, Binding::Parameter(Parameter::VtkEvery),
     "Write ParaView files every this many steps"),
    ("k_encounter", Type::Real, Causality::Parameter, None,
     Binding::Parameter(Parameter::KEncounter),
     "Vortex core factor k of the wake segments where they act on a surface other than the one that shed them (thesis Eq. 3.25; a wing's wake crossing a tail)"),
    ("min_airspeed", Type::Real, Causality::Parameter, Some(Unit::MetrePerSecond),
     Binding::Parameter(Parameter::MinAirspeed),
     "Below this airspeed, and for air from behind (u <= 0 relative to the air), the aircraft coasts with fmi2Warning: no solve, the last loads scaled by (u/V_last)^2, the wake laid anew when it flies again (default: a tenth of the aircraft file's speed)"),
];

/// The discrete gust frozen in the air mass ([`crate::flight::gust`]).
const GUST_PARAMETERS: &[StaticRow] = &[
    ("gust_shape", Type::String, Causality::Parameter, None, Binding::Parameter(Parameter::GustShape),
     "Discrete gust frozen in the air mass (drifting with wind_n/e/d), seen by every lattice point and free-wake vertex where it is: none, step (sharp-edged), one-minus-cosine (gust_amplitude/2 (1 - cos(2 pi x / gust_length)) over 0 <= x <= gust_length) or sine (gust_amplitude sin(2 pi x / gust_length) from the front on), x the distance a point has penetrated past the front; any other string is refused by the setter"),
    ("gust_amplitude", Type::Real, Causality::Parameter, Some(Unit::MetrePerSecond),
     Binding::Parameter(Parameter::GustAmplitude),
     "Peak gust speed U_ds (the 1-cos gust's peak, the sine's amplitude, the step's value)"),
    ("gust_length", Type::Real, Causality::Parameter, Some(Unit::Metre),
     Binding::Parameter(Parameter::GustLength),
     "Whole length of the 1-cos gust (2 H in CS-25.341 terms), the wavelength of the sine gust (required > 0 for both); unused by step"),
    ("gust_start", Type::Real, Causality::Parameter, Some(Unit::Metre),
     Binding::Parameter(Parameter::GustStart),
     "Distance of the gust front ahead of the reference point at t = 0, along the initial flight path through the air (negative: the aircraft starts inside the gust)"),
    ("gust_direction", Type::Real, Causality::Parameter, Some(Unit::Radian),
     Binding::Parameter(Parameter::GustDirection),
     "Direction of the gust velocity in the plane normal to the initial flight path: 0 upward, positive towards the right wing (pi/2: a lateral gust from the left)"),
];

/// The variable table of one aircraft.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub variables: Vec<Variable>,
}

impl Table {
    /// Table of an aircraft with the given controls (in `Lattice::controls` order,
    /// each with whether it is on a mirrored wing, which gives it the hinge moments
    /// of its left and right side too) and nominal airspeed `speed` (start value of
    /// `u`). Parameter start values are the solver's defaults, but `min_airspeed`,
    /// which starts at a tenth of `speed`.
    pub fn new(controls: &[(String, bool)], speed: f64) -> Table {
        let settings = Settings {
            min_airspeed: 0.1 * speed,
            ..Settings::default()
        };
        let mut variables = Vec::new();
        let row = |r: &StaticRow| {
            let (name, ty, causality, unit, binding, description) = *r;
            let (start, min) = match binding {
                Binding::Velocity(0) => (Some(Value::Real(speed)), None),
                Binding::Output(_) => (None, None),
                Binding::Parameter(p) => parameter_start(p, &settings),
                _ => (Some(Value::Real(0.0)), None),
            };
            let (min, max) = match binding {
                Binding::Rate(_) => (Some(-MAX_RATE), Some(MAX_RATE)),
                Binding::Attitude(1) => (Some(-FRAC_PI_2), Some(FRAC_PI_2)),
                _ => (min, None),
            };
            Variable {
                name: name.to_string(),
                ty,
                causality,
                unit,
                description: description.to_string(),
                start,
                min,
                max,
                binding,
            }
        };
        variables.extend(KINEMATIC_INPUTS.iter().map(row));
        variables.extend(controls.iter().enumerate().map(|(i, (c, _))| Variable {
            name: format!("delta_{c}"),
            ty: Type::Real,
            causality: Causality::Input,
            unit: Some(Unit::Radian),
            description: format!(
                "Deflection of control surface '{c}' (trailing edge down positive; \
                 right surface down on an antisymmetric surface; trailing edge left on a fin)"
            ),
            start: Some(Value::Real(0.0)),
            min: Some(-MAX_DEFLECTION),
            max: Some(MAX_DEFLECTION),
            binding: Binding::Deflection(i),
        }));
        variables.extend(WIND_INPUTS.iter().map(row));
        variables.extend(TURBULENCE_INPUTS.iter().map(row));
        variables.extend(OUTPUTS.iter().map(row));
        for (k, (c, mirrored)) in controls.iter().enumerate() {
            let output = |name: String, unit, output, description: String| Variable {
                name,
                ty: Type::Real,
                causality: Causality::Output,
                unit,
                description,
                start: None,
                min: None,
                max: None,
                binding: Binding::Output(output),
            };
            for &o in HingeOutput::of(*mirrored) {
                let (unit, description) = match o {
                    HingeOutput::Moment => (
                        Unit::NewtonMetre,
                        format!(
                            "Hinge moment of control surface '{c}' about its hinge line, \
                             positive in the sense of a positive deflection{}",
                            if *mirrored {
                                " (sum of both sides)"
                            } else {
                                ""
                            }
                        ),
                    ),
                    HingeOutput::Coefficient => (
                        Unit::One,
                        format!(
                            "Hinge moment coefficient of '{c}': H / (q S c) on the control's \
                             area and mean chord aft of the hinge line"
                        ),
                    ),
                    HingeOutput::Left | HingeOutput::Right => {
                        let side = if o == HingeOutput::Left {
                            "left"
                        } else {
                            "right"
                        };
                        (
                            Unit::NewtonMetre,
                            format!(
                                "Hinge moment of the {side} side of '{c}', positive in the \
                                 sense of a positive deflection of that side"
                            ),
                        )
                    }
                };
                variables.push(output(
                    o.name(c),
                    Some(unit),
                    Output::Hinge(k, o),
                    description,
                ));
            }
        }
        variables.extend(PARAMETERS.iter().map(row));
        variables.extend(GUST_PARAMETERS.iter().map(row));
        Table { variables }
    }

    /// Variable of value reference `vr`.
    pub fn get(&self, vr: u32) -> Option<&Variable> {
        self.variables.get(vr as usize)
    }

    /// Value reference of the independent variable `time`, declared by FMI 3.0
    /// only: the one after the table's last.
    pub fn time_vr(&self) -> u32 {
        self.variables.len() as u32
    }

    /// Value reference of the variable called `name`.
    pub fn vr(&self, name: &str) -> Option<u32> {
        self.variables
            .iter()
            .position(|v| v.name == name)
            .map(|i| i as u32)
    }

    /// Start values, one per variable (outputs start at zero until the first solve).
    pub fn start_values(&self) -> Vec<Value> {
        self.variables
            .iter()
            .map(|v| match (&v.start, v.ty) {
                (Some(s), _) => s.clone(),
                (None, Type::Integer) => Value::Integer(0),
                (None, _) => Value::Real(0.0),
            })
            .collect()
    }

    /// Number of controls (deflection inputs).
    pub fn n_controls(&self) -> usize {
        self.variables
            .iter()
            .filter(|v| matches!(v.binding, Binding::Deflection(_)))
            .count()
    }

    /// Simulation inputs from the current `values`.
    pub fn inputs(&self, values: &[Value]) -> Inputs {
        let mut inputs = Inputs::at_rest(self.n_controls());
        for (v, value) in self.variables.iter().zip(values) {
            let Value::Real(x) = *value else { continue };
            match v.binding {
                Binding::Velocity(i) => inputs.velocity[i] = x,
                Binding::Rate(i) => inputs.rates[i] = x,
                Binding::Attitude(i) => inputs.attitude[i] = x,
                Binding::Deflection(i) => inputs.deflections[i] = x,
                Binding::Wind(i) => inputs.wind_ned[i] = x,
                Binding::Altitude => inputs.altitude = x,
                Binding::Turbulence(i @ 0..3) => inputs.gust_velocity[i] = x,
                Binding::Turbulence(i) => inputs.gust_rates[i - 3] = x,
                _ => {}
            }
        }
        inputs
    }

    /// Solver settings from the current parameter `values`; the VTK parameters
    /// are returned separately as `(vtk_dir, vtk_every)`.
    pub fn settings(&self, values: &[Value]) -> (Settings, String, i32) {
        let mut s = Settings::default();
        let (mut dir, mut every) = (String::new(), 1);
        for (v, value) in self.variables.iter().zip(values) {
            let Binding::Parameter(p) = v.binding else {
                continue;
            };
            match (p, value) {
                (Parameter::Rho, Value::Real(x)) => s.rho = *x,
                (Parameter::KWing, Value::Real(x)) => s.k_wing = *x,
                (Parameter::KWake, Value::Real(x)) => s.k_wake = *x,
                (Parameter::KEncounter, Value::Real(x)) => s.k_encounter = *x,
                (Parameter::MinAirspeed, Value::Real(x)) => s.min_airspeed = *x,
                (Parameter::TeFactor, Value::Real(x)) => s.te_factor = *x,
                (Parameter::MaxWakeRows, Value::Integer(n)) => {
                    s.max_wake_rows = usize::try_from(*n).unwrap_or(0)
                }
                (Parameter::MaxRowLength, Value::Real(x)) => s.max_row_length = *x,
                (Parameter::FreeWake, Value::Boolean(b)) => s.free_wake = *b,
                (Parameter::Compressibility, Value::Boolean(b)) => s.compressibility = *b,
                (Parameter::SteadyStart, Value::Boolean(b)) => s.steady_start = *b,
                (Parameter::VtkDir, Value::String(d)) => dir = d.clone(),
                (Parameter::VtkEvery, Value::Integer(n)) => every = *n,
                // refused by the setter unless it is a shape's name
                (Parameter::GustShape, Value::String(name)) => {
                    s.gust.shape = name.parse().unwrap_or_default()
                }
                (Parameter::GustAmplitude, Value::Real(x)) => s.gust.amplitude = *x,
                (Parameter::GustLength, Value::Real(x)) => s.gust.length = *x,
                (Parameter::GustStart, Value::Real(x)) => s.gust.start = *x,
                (Parameter::GustDirection, Value::Real(x)) => s.gust.direction = *x,
                _ => {}
            }
        }
        (s, dir, every)
    }

    /// Write the loads of a solve and the wake size into the output `values`.
    pub fn publish(&self, values: &mut [Value], loads: &Loads, wake_panels: usize) {
        for (v, value) in self.variables.iter().zip(values.iter_mut()) {
            let Binding::Output(o) = v.binding else {
                continue;
            };
            *value = match o {
                Output::Force(i) => Value::Real(loads.force[i]),
                Output::Moment(i) => Value::Real(loads.moment[i]),
                Output::Lift => Value::Real(loads.cl),
                Output::Drag => Value::Real(loads.cd),
                Output::Side => Value::Real(loads.cy),
                Output::Roll => Value::Real(loads.cl_roll),
                Output::Pitch => Value::Real(loads.cm),
                Output::Yaw => Value::Real(loads.cn),
                Output::Alpha => Value::Real(loads.alpha),
                Output::Beta => Value::Real(loads.beta),
                Output::Airspeed => Value::Real(loads.airspeed),
                Output::Mach => Value::Real(loads.mach),
                Output::Hinge(k, o) => Value::Real(loads.hinges.get(k).map_or(0.0, |h| o.value(h))),
                Output::WakePanels => {
                    Value::Integer(i32::try_from(wake_panels).unwrap_or(i32::MAX))
                }
            };
        }
    }
}

/// Start value and lower bound of a parameter, from the solver defaults.
fn parameter_start(p: Parameter, s: &Settings) -> (Option<Value>, Option<f64>) {
    let (start, min) = match p {
        Parameter::Rho => (Value::Real(s.rho), 0.0),
        Parameter::KWing => (Value::Real(s.k_wing), 0.0),
        Parameter::KWake => (Value::Real(s.k_wake), 0.0),
        Parameter::KEncounter => (Value::Real(s.k_encounter), 0.0),
        Parameter::MinAirspeed => (Value::Real(s.min_airspeed), 0.0),
        Parameter::TeFactor => (Value::Real(s.te_factor), 0.0),
        Parameter::MaxWakeRows => (
            Value::Integer(i32::try_from(s.max_wake_rows).unwrap_or(i32::MAX)),
            0.0,
        ),
        Parameter::MaxRowLength => (Value::Real(s.max_row_length), 0.0),
        Parameter::FreeWake => return (Some(Value::Boolean(s.free_wake)), None),
        Parameter::Compressibility => return (Some(Value::Boolean(s.compressibility)), None),
        Parameter::SteadyStart => return (Some(Value::Boolean(s.steady_start)), None),
        Parameter::VtkDir => return (Some(Value::String(String::new())), None),
        Parameter::VtkEvery => (Value::Integer(1), 1.0),
        Parameter::GustShape => return (Some(Value::String(s.gust.shape.to_string())), None),
        Parameter::GustAmplitude => return (Some(Value::Real(s.gust.amplitude)), None),
        Parameter::GustLength => (Value::Real(s.gust.length), 0.0),
        Parameter::GustStart => return (Some(Value::Real(s.gust.start)), None),
        Parameter::GustDirection => return (Some(Value::Real(s.gust.direction)), None),
    };
    (Some(start), Some(min))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Table {
        Table::new(
            &[("aileron".into(), true), ("elevator".into(), false)],
            42.0,
        )
    }

    #[test]
    fn names_are_unique_and_issue_3_names_present() {
        let t = table();
        let mut names: Vec<&str> = t.variables.iter().map(|v| v.name.as_str()).collect();
        for n in [
            "u",
            "v",
            "w",
            "p",
            "q",
            "r",
            "phi",
            "theta",
            "psi",
            "delta_aileron",
            "delta_elevator",
            "wind_n",
            "wind_e",
            "wind_d",
            "altitude",
            "Fx",
            "Fy",
            "Fz",
            "Mx",
            "My",
            "Mz",
            "CL",
            "CD",
            "CY",
            "Cl",
            "Cm",
            "Cn",
            "alpha",
            "beta",
            "airspeed",
            "mach",
            "H_aileron",
            "Ch_aileron",
            "H_aileron_left",
            "H_aileron_right",
            "H_elevator",
            "Ch_elevator",
            "wake_panels",
            "rho",
            "compressibility",
            "k_wing",
            "k_wake",
            "k_encounter",
            "min_airspeed",
            "te_factor",
            "max_wake_rows",
            "max_row_length",
            "free_wake",
            "steady_start",
            "vtk_dir",
            "vtk_every",
            "gust_u",
            "gust_v",
            "gust_w",
            "gust_p",
            "gust_q",
            "gust_r",
            "gust_shape",
            "gust_amplitude",
            "gust_length",
            "gust_start",
            "gust_direction",
        ] {
            assert!(names.contains(&n), "{n} missing");
        }
        let len = names.len();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), len);
    }

    #[test]
    fn inputs_and_settings_round_trip_through_values() {
        let t = table();
        let mut values = t.start_values();
        assert_eq!(t.inputs(&values).velocity, [42.0, 0.0, 0.0]);
        // min_airspeed starts at a tenth of the file's speed (42 m/s here)
        let expected = Settings {
            min_airspeed: 4.2,
            ..Settings::default()
        };
        assert_eq!(t.settings(&values).0, expected);
        let set = |values: &mut Vec<Value>, name: &str, v: Value| {
            values[t.vr(name).unwrap() as usize] = v;
        };
        set(&mut values, "delta_elevator", Value::Real(0.1));
        set(&mut values, "wind_d", Value::Real(-2.0));
        set(&mut values, "q", Value::Real(0.3));
        set(&mut values, "max_wake_rows", Value::Integer(7));
        set(&mut values, "gust_w", Value::Real(1.5));
        set(&mut values, "gust_q", Value::Real(-0.2));
        set(
            &mut values,
            "gust_shape",
            Value::String("one-minus-cosine".into()),
        );
        set(&mut values, "gust_length", Value::Real(60.0));
        let i = t.inputs(&values);
        assert_eq!(i.gust_velocity, [0.0, 0.0, 1.5]);
        assert_eq!(i.gust_rates, [0.0, -0.2, 0.0]);
        let gust = t.settings(&values).0.gust;
        assert_eq!(gust.shape, crate::flight::GustShape::OneMinusCosine);
        assert_eq!(gust.length, 60.0);
        assert_eq!(i.deflections, vec![0.0, 0.1]);
        assert_eq!(i.wind_ned, [0.0, 0.0, -2.0]);
        assert_eq!(i.rates, [0.0, 0.3, 0.0]);
        assert_eq!(t.settings(&values).0.max_wake_rows, 7);
    }

    #[test]
    fn publish_fills_every_output() {
        let t = table();
        let mut values = t.start_values();
        let loads = Loads {
            force: [1.0, 2.0, 3.0],
            moment: [4.0, 5.0, 6.0],
            cl: 7.0,
            cd: 8.0,
            cy: 9.0,
            cl_roll: 10.0,
            cm: 11.0,
            cn: 12.0,
            alpha: 13.0,
            beta: 14.0,
            airspeed: 15.0,
            mach: 16.0,
            hinges: vec![
                uvlm_hinge(18.0, 19.0, 20.0, 21.0),
                uvlm_hinge(22.0, 23.0, 0.0, 0.0),
            ],
        };
        t.publish(&mut values, &loads, 17);
        let outputs: Vec<f64> = t
            .variables
            .iter()
            .zip(&values)
            .filter(|(v, _)| v.causality == Causality::Output)
            .map(|(_, x)| match x {
                Value::Real(x) => *x,
                Value::Integer(i) => *i as f64,
                _ => panic!("output of unexpected type"),
            })
            .collect();
        // the static outputs in table order, then per control H, Ch (, left, right)
        let expected: Vec<f64> = (1..=17).chain(18..=23).map(f64::from).collect();
        assert_eq!(outputs, expected);
    }

    fn uvlm_hinge(moment: f64, coefficient: f64, left: f64, right: f64) -> HingeMoment {
        HingeMoment {
            moment,
            coefficient,
            left,
            right,
        }
    }

    #[test]
    fn the_model_description_readme_lists_every_variable() {
        let readme = include_str!("../../modelDescription/README.md");
        for v in table().variables {
            let name = match v.binding {
                Binding::Deflection(_) => "delta_<name>".to_string(),
                Binding::Output(Output::Hinge(_, o)) => o.name("<name>"),
                _ => v.name,
            };
            assert!(
                readme.contains(&format!("`{name}`")),
                "{name} missing in the README"
            );
        }
    }

    #[test]
    fn format_real_round_trips() {
        for x in [0.0, 1.0, 1.225, 0.1, 1e-300, 123456789.0, -2.5e17] {
            let s = format_real(x);
            assert!(s.contains(['.', 'e']), "{s}");
            assert_eq!(s.parse::<f64>().unwrap(), x);
        }
    }
}

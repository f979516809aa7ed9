//! The flight state and what a solve returns, shared by every solver layer: the
//! inputs of a step, the loads, the flight condition of the air-relative velocity
//! and the frames they are expressed in (thesis 3.3.1).

mod atmosphere;
mod checks;
mod condition;
mod frames;
pub mod gust;
mod inputs;
mod loads;

pub use atmosphere::{isa, Air, Atmosphere, ALTITUDE_RANGE, MACH_HELD, MACH_WARNING};
pub use checks::validate_positive;
pub use condition::{FlightCondition, MIN_AIRSPEED};
pub use frames::{
    air_relative_velocity, air_velocity, b_to_g, body_to_earth, g_to_b, uniform_wind, Placement,
};
pub use gust::{Gust, GustField, GustShape};
pub use inputs::Inputs;
pub use loads::{check_finite, HingeMoment, HingeOutput, Loads};

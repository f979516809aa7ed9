//! Frames (thesis 3.3.1, Eq. 3.8-3.10).
//!
//! - G, aircraft axes of the lattice: x aft, y right, z up.
//! - B, body axes about the reference point: x forward, y right, z down,
//!   r_B = T (r_G - r_ref) with T = diag(-1, 1, -1) (a proper rotation, so cross
//!   products and moments transform with the same matrix).
//! - E, earth frame (north, east, down): r_E = R0 + A_V r_B, A_V of Eq. 3.9.

use super::Inputs;
use crate::maths::Vec3;
use nalgebra::Matrix3;
use serde::{Deserialize, Serialize};

/// G <-> B: T = diag(-1, 1, -1) (its own inverse).
pub fn g_to_b(v: &Vec3) -> Vec3 {
    Vec3::new(-v.x, v.y, -v.z)
}

/// B <-> G (same matrix as [`g_to_b`]).
pub fn b_to_g(v: &Vec3) -> Vec3 {
    g_to_b(v)
}

/// A_V of Eq. 3.9: body -> earth rotation for the 3-2-1 Euler angles (phi, theta, psi).
pub fn body_to_earth(attitude: &[f64; 3]) -> Matrix3<f64> {
    let (sf, cf) = attitude[0].sin_cos();
    let (st, ct) = attitude[1].sin_cos();
    let (sp, cp) = attitude[2].sin_cos();
    Matrix3::new(
        ct * cp,
        cp * st * sf - cf * sp,
        sf * sp + st * cf * cp,
        ct * sp,
        sp * st * sf + cf * cp,
        st * cf * sp - cp * sf,
        -st,
        sf * ct,
        cf * ct,
    )
}

/// Where the aircraft is: position R0 of the reference point in a frame with earth
/// axes (the earth frame, or one that moves against it without turning: the
/// unsteady simulation's air-mass frame) and the body -> earth rotation; "earth"
/// in the method names below means that frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Placement {
    /// R0: the reference point in that frame.
    pub r0: Vec3,
    /// A_V of Eq. 3.9, body -> earth.
    pub a_v: Matrix3<f64>,
    /// The reference point in aircraft axes.
    pub r_ref: Vec3,
}

impl Placement {
    /// Aircraft point `p` (G) in the earth frame.
    pub fn to_earth(&self, p: &Vec3) -> Vec3 {
        self.r0 + self.a_v * g_to_b(&(p - self.r_ref))
    }
    /// Earth-frame point `p` in aircraft axes G.
    pub fn to_aircraft(&self, p: &Vec3) -> Vec3 {
        self.r_ref + b_to_g(&(self.a_v.transpose() * (p - self.r0)))
    }
    /// Vector `v` (G) in the earth frame.
    pub fn vec_to_earth(&self, v: &Vec3) -> Vec3 {
        self.a_v * g_to_b(v)
    }
    /// Earth-frame vector `v` in aircraft axes G.
    pub fn vec_to_g(&self, v: &Vec3) -> Vec3 {
        b_to_g(&(self.a_v.transpose() * v))
    }
}

/// Velocity (G) of the air relative to the aircraft point `p` (G) moving with the
/// rigid aircraft (Eq. 2.31, 3.10) in the uniform wind and the turbulence's linear
/// field ([`super::gust`]): T (-(V + (Omega - Omega_g) x r_B) + A_V^T wind + w_g),
/// Omega_g the gust rates and w_g the turbulence velocity (body axes).
pub fn air_velocity(inputs: &Inputs, r_ref: &Vec3, p: &Vec3) -> Vec3 {
    let r_b = g_to_b(&(p - r_ref));
    let v = Vec3::from(inputs.velocity);
    let omega = Vec3::from(inputs.rates) - Vec3::from(inputs.gust_rates);
    b_to_g(&(-(v + omega.cross(&r_b)) + wind_body(inputs)))
}

/// The uniform wind in body axes: A_V^T wind plus the turbulence velocity.
fn wind_body(inputs: &Inputs) -> Vec3 {
    body_to_earth(&inputs.attitude).transpose() * Vec3::from(inputs.wind_ned)
        + Vec3::from(inputs.gust_velocity)
}

/// The uniform wind in the earth frame: `wind_n/e/d` plus the turbulence velocity
/// (body axes) turned to the earth frame; it carries a rigid wake.
pub fn uniform_wind(inputs: &Inputs) -> Vec3 {
    Vec3::from(inputs.wind_ned) + body_to_earth(&inputs.attitude) * Vec3::from(inputs.gust_velocity)
}

/// Air-relative velocity of the aircraft in body axes, V_a = V - A_V^T wind - w_g
/// (the uniform wind, turbulence velocity included).
pub fn air_relative_velocity(inputs: &Inputs) -> Vec3 {
    Vec3::from(inputs.velocity) - wind_body(inputs)
}

//! Prescribed harmonic motions on a straight flight path and unsteady derivatives
//! from them (thesis 3.3.4, Eq. 3.21-3.22, split.m of appendix A; conventions of
//! appendix B).
//!
//! Motion: the aircraft flies along a straight horizontal path at speed V (north),
//! trimmed at angle of attack alpha0, and rotates harmonically about one of its body
//! axes through the reference point, `angle(t) = A sin(w t)`, optionally heaving
//! `h(t) = H sin(w_h t)` (h up). Its earth-to-body rotation is
//! `C(t) = R_axis(angle(t)) R_y(alpha0)`, so the body rates are exactly
//! `angle'(t)` about that axis and the body velocity is `C(t) (V, 0, -h'(t))`.
//!
//! What the three rotations do to the flow (small amplitude):
//! - pitch (body y): alpha = alpha0 + A sin wt, q = A w cos wt (alphadot = q);
//! - roll (body x): p = A w cos wt, beta = A sin(alpha0) sin wt;
//! - yaw (body z): r = A w cos wt, beta = -A cos(alpha0) sin wt (sign convention:
//!   a yaw to the right, nose right, on a straight path puts the wind on the left
//!   side, beta = -psi).
//!
//! Splitting (Eq. 3.21-3.22): over whole cycles a coefficient is projected on sin wt
//! (in phase with the angle) and cos wt (in phase with the rate). The in-phase part
//! per radian of alpha (beta) is the static derivative, the quadrature part per unit
//! nondimensional rate the combination of the rate and the alphadot (betadot)
//! derivatives, for example `Cm_q + Cm_alphadot = b_Cm / (A k)` with
//! `k = w c_ref / 2V` (rates per q c/2V; per b/2V for roll and yaw).
//! Appendix B: the DLR-F12 experiments use k = w c/V and rates per q c/V; their rate
//! derivatives are half of ours, reported alongside.

use crate::derivatives::{coefficients, COEFFICIENTS};
use crate::error::{Error, Result};
use crate::lattice::Lattice;
use crate::simulation::{Inputs, Settings, Simulation};
use nalgebra::Matrix3;
use std::f64::consts::PI;

/// Body axis of a rotational oscillation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    Pitch,
    Roll,
    Yaw,
}

impl Mode {
    pub fn name(self) -> &'static str {
        match self {
            Mode::Pitch => "pitch",
            Mode::Roll => "roll",
            Mode::Yaw => "yaw",
        }
    }
}

/// A prescribed motion: straight flight with a harmonic rotation and/or heave.
#[derive(Debug, Clone, PartialEq)]
pub struct Motion {
    /// Trim angle of attack [rad].
    pub alpha: f64,
    /// Flight speed [m/s].
    pub speed: f64,
    pub mode: Mode,
    /// Rotation amplitude [rad] and circular frequency [rad/s].
    pub amplitude: f64,
    pub omega: f64,
    /// Heave amplitude [m] (h up) and circular frequency [rad/s].
    pub heave_amplitude: f64,
    pub heave_omega: f64,
}

/// Earth-to-body rotation of a rotation by `a` about body axis `mode` (DCM).
fn axis_rotation(mode: Mode, a: f64) -> Matrix3<f64> {
    let (s, c) = a.sin_cos();
    match mode {
        Mode::Roll => Matrix3::new(1.0, 0.0, 0.0, 0.0, c, s, 0.0, -s, c),
        Mode::Pitch => Matrix3::new(c, 0.0, -s, 0.0, 1.0, 0.0, s, 0.0, c),
        Mode::Yaw => Matrix3::new(c, s, 0.0, -s, c, 0.0, 0.0, 0.0, 1.0),
    }
}

impl Motion {
    /// Inputs at time `t` (controls neutral).
    pub fn inputs_at(&self, t: f64, n_controls: usize) -> Inputs {
        let angle = self.amplitude * (self.omega * t).sin();
        let rate = self.amplitude * self.omega * (self.omega * t).cos();
        let hdot = self.heave_amplitude * self.heave_omega * (self.heave_omega * t).cos();
        let c = axis_rotation(self.mode, angle) * axis_rotation(Mode::Pitch, self.alpha);
        let v = c * nalgebra::Vector3::new(self.speed, 0.0, -hdot);
        let axis = match self.mode {
            Mode::Roll => 0,
            Mode::Pitch => 1,
            Mode::Yaw => 2,
        };
        let mut rates = [0.0; 3];
        rates[axis] = rate;
        // 3-2-1 Euler angles of C = R_x(phi) R_y(theta) R_z(psi).
        let theta = (-c[(0, 2)]).clamp(-1.0, 1.0).asin();
        let phi = c[(1, 2)].atan2(c[(2, 2)]);
        let psi = c[(0, 1)].atan2(c[(0, 0)]);
        Inputs {
            velocity: [v.x, v.y, v.z],
            rates,
            attitude: [phi, theta, psi],
            deflections: vec![0.0; n_controls],
            wind_ned: [0.0; 3],
        }
    }
}

/// Mean, in-phase (sin) and quadrature (cos) amplitudes of a sampled periodic signal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Split {
    pub mean: f64,
    pub in_phase: f64,
    pub quadrature: f64,
}

/// Fourier projection of `values` sampled at `times` on `sin(w t)` and `cos(w t)`
/// (split.m). The samples must be equally spaced and cover whole periods (first
/// sample at t0, last at t0 + m T - dt): the rectangle rule is then exact for every
/// harmonic below the Nyquist frequency.
pub fn split(times: &[f64], values: &[f64], omega: f64) -> Split {
    let n = values.len() as f64;
    let mut out = Split {
        mean: 0.0,
        in_phase: 0.0,
        quadrature: 0.0,
    };
    for (t, v) in times.iter().zip(values) {
        let (s, c) = (omega * t).sin_cos();
        out.mean += v / n;
        out.in_phase += 2.0 * v * s / n;
        out.quadrature += 2.0 * v * c / n;
    }
    out
}

/// How to run an oscillation.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    pub mode: Mode,
    /// Trim angle of attack [rad].
    pub alpha: f64,
    /// Amplitude [rad].
    pub amplitude: f64,
    /// Frequency [Hz].
    pub frequency: f64,
    /// Speed [m/s].
    pub speed: f64,
    /// Cycles analysed after the discarded first one.
    pub cycles: usize,
    /// Time steps per cycle.
    pub steps_per_cycle: usize,
}

impl Setup {
    /// Steps per cycle: wake rows no longer than an eighth of the reference chord,
    /// `V dt <= c_ref / 8`, but 32 to 200 steps per cycle (at low reduced frequency
    /// the flow is nearly quasi-steady and longer rows do not matter).
    pub fn default_steps_per_cycle(frequency: f64, speed: f64, chord: f64) -> usize {
        let n = (8.0 * speed / (frequency * chord)).ceil();
        if n.is_finite() {
            (n as usize).clamp(32, 200)
        } else {
            200
        }
    }

    /// Wake rows kept: a wake of 5 spans plus 10 chords (its truncated end then
    /// changes the loads by well under 1 %; the induced velocity of the far end of
    /// the trailing vortices falls off as (b / L)^2).
    pub fn default_wake_rows(lattice: &Lattice, speed: f64, dt: f64) -> usize {
        let r = &lattice.reference;
        let n = ((5.0 * r.span + 10.0 * r.chord) / (speed * dt)).ceil();
        if n.is_finite() {
            (n as usize).max(1)
        } else {
            1
        }
    }

    /// Time step [s].
    pub fn dt(&self) -> f64 {
        1.0 / (self.frequency * self.steps_per_cycle as f64)
    }
}

/// Unsteady derivatives of one oscillation.
#[derive(Debug, Clone, PartialEq)]
pub struct UnsteadyDerivatives {
    pub mode: Mode,
    /// Reduced frequency w l / 2V with l = c_ref (pitch) or b_ref (roll, yaw).
    pub k: f64,
    /// In-phase derivatives per radian (static), named as in issue 4.
    pub in_phase: Vec<(String, f64)>,
    /// Quadrature (rate) derivatives per nondimensional rate (rate l / 2V).
    pub rate: Vec<(String, f64)>,
    /// Mean coefficients over the analysed cycles (CL CD CY Cl Cm Cn).
    pub mean: [f64; 6],
}

impl UnsteadyDerivatives {
    /// The rate derivatives per (rate l / V), the convention of appendix B (Eq. B.2).
    pub fn rate_per_v(&self) -> Vec<(String, f64)> {
        self.rate.iter().map(|(n, v)| (n.clone(), 0.5 * v)).collect()
    }
}

/// Run the harmonic motion with the unsteady simulation (impulsive or steady start per
/// `settings`), discard the first cycle, split the following `cycles` whole cycles.
pub fn run(lattice: &Lattice, settings: &Settings, setup: &Setup) -> Result<UnsteadyDerivatives> {
    for (name, v) in [
        ("amplitude", setup.amplitude),
        ("frequency", setup.frequency),
        ("speed", setup.speed),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(Error::Value(format!("the {name} must be positive, got {v}")));
        }
    }
    if setup.cycles == 0 || setup.steps_per_cycle < 8 {
        return Err(Error::Value(
            "an oscillation needs at least one analysed cycle and 8 steps per cycle".into(),
        ));
    }
    let omega = 2.0 * PI * setup.frequency;
    let motion = Motion {
        alpha: setup.alpha,
        speed: setup.speed,
        mode: setup.mode,
        amplitude: setup.amplitude,
        omega,
        heave_amplitude: 0.0,
        heave_omega: 0.0,
    };
    let n = setup.steps_per_cycle;
    let dt = setup.dt();
    let nc = lattice.controls.len();
    let mut sim = Simulation::new(lattice.clone(), settings.clone())?;
    sim.set_inputs(&motion.inputs_at(0.0, nc))?;
    sim.initialize()?;
    let mut times = Vec::new();
    let mut values: Vec<[f64; 6]> = Vec::new();
    for step in 1..=(1 + setup.cycles) * n {
        // The inputs held over a step are those at its end, where its loads are.
        let t = step as f64 * dt;
        sim.set_inputs(&motion.inputs_at(t, nc))?;
        let loads = sim.step(dt)?;
        if step > n {
            times.push(t);
            values.push(coefficients(&loads));
        }
    }
    let reference = &lattice.reference;
    let length = match setup.mode {
        Mode::Pitch => reference.chord,
        _ => reference.span,
    };
    let k = omega * length / (2.0 * setup.speed);
    let splits: Vec<Split> = (0..6)
        .map(|c| {
            let series: Vec<f64> = values.iter().map(|v| v[c]).collect();
            split(&times, &series, omega)
        })
        .collect();
    let a = setup.amplitude;
    let (cos_a, sin_a) = (setup.alpha.cos(), setup.alpha.sin());
    let mut in_phase = Vec::new();
    let mut rate = Vec::new();
    let name = |c: usize| COEFFICIENTS[c];
    match setup.mode {
        Mode::Pitch => {
            for c in [0, 4] {
                in_phase.push((format!("{}_alpha", name(c)), splits[c].in_phase / a));
                rate.push((
                    format!("{0}_q+{0}_alphadot", name(c)),
                    splits[c].quadrature / (a * k),
                ));
            }
        }
        Mode::Roll => {
            // beta = A sin(alpha0) sin wt: the in-phase part is C_beta sin(alpha0).
            for c in [2, 3, 5] {
                if sin_a.abs() > 1e-3 {
                    in_phase.push((
                        format!("{}_beta", name(c)),
                        splits[c].in_phase / (a * sin_a),
                    ));
                }
                rate.push((format!("{}_p", name(c)), splits[c].quadrature / (a * k)));
            }
        }
        Mode::Yaw => {
            // beta = -A cos(alpha0) sin wt.
            for c in [2, 3, 5] {
                in_phase.push((
                    format!("{}_beta", name(c)),
                    -splits[c].in_phase / (a * cos_a),
                ));
                rate.push((
                    format!("{0}_r-{0}_betadot", name(c)),
                    splits[c].quadrature / (a * k),
                ));
            }
        }
    }
    let mut mean = [0.0; 6];
    for (m, s) in mean.iter_mut().zip(&splits) {
        *m = s.mean;
    }
    Ok(UnsteadyDerivatives {
        mode: setup.mode,
        k,
        in_phase,
        rate,
        mean,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::body_to_earth;

    #[test]
    fn split_recovers_a_harmonic_exactly() {
        let w = 2.0 * PI * 3.0;
        let n = 40;
        let dt = 1.0 / (3.0 * n as f64);
        let times: Vec<f64> = (n..3 * n).map(|i| i as f64 * dt).collect();
        let values: Vec<f64> = times
            .iter()
            .map(|t| 0.3 + 1.5 * (w * t).sin() - 0.25 * (w * t).cos() + 0.1 * (2.0 * w * t).sin())
            .collect();
        let s = split(&times, &values, w);
        assert!((s.mean - 0.3).abs() < 1e-13);
        assert!((s.in_phase - 1.5).abs() < 1e-13);
        assert!((s.quadrature + 0.25).abs() < 1e-13);
    }

    /// The Euler angles reproduce the prescribed rotation, and the earth velocity is
    /// the straight path (V, 0, -hdot) whatever the attitude.
    #[test]
    fn motion_is_a_straight_path_with_body_axis_rotation() {
        for mode in [Mode::Pitch, Mode::Roll, Mode::Yaw] {
            let m = Motion {
                alpha: 0.1,
                speed: 30.0,
                mode,
                amplitude: 0.2,
                omega: 5.0,
                heave_amplitude: 0.05,
                heave_omega: 3.0,
            };
            let t = 0.37;
            let inp = m.inputs_at(t, 0);
            let a_v = body_to_earth(&inp.attitude);
            let c = axis_rotation(mode, 0.2 * (5.0 * t).sin()) * axis_rotation(Mode::Pitch, 0.1);
            assert!((a_v.transpose() - c).norm() < 1e-14, "{mode:?}");
            let ve = a_v * nalgebra::Vector3::from(inp.velocity);
            let hdot = 0.05 * 3.0 * (3.0 * t).cos();
            assert!((ve - nalgebra::Vector3::new(30.0, 0.0, -hdot)).norm() < 1e-12);
        }
    }
}

//! The unsteady simulation: the API the FMU and the command line call.
//!
//! CONTRACT (skeleton; the solver fills the bodies, the signatures are what the FMU
//! adapter and the CLI program against):
//!
//! ```ignore
//! let lattice = Aircraft::from_file(path)?.lattice()?;
//! let mut sim = Simulation::new(lattice, Settings::default())?;
//! sim.set_inputs(&Inputs { velocity: [40.0, 0.0, 2.0], ..Inputs::at_rest(n_controls) })?;
//! let loads0 = sim.initialize()?;          // valid outputs for the initial inputs
//! for _ in 0..n { let loads = sim.step(0.01)?; }
//! ```

use serde::{Deserialize, Serialize};

/// Solver settings (FMU parameters).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Free (force-free, Eq. 3.23) or rigid wake (convected with the wind only).
    pub free_wake: bool,
    /// Core factor k of wing segments (Eq. 3.25), acts on wake motion only.
    pub k_wing: f64,
    /// Core factor k of wake segments (Eq. 3.25), acts on wing and wake.
    pub k_wake: f64,
    /// K of Eq. 3.7: trailing-edge ring length = K V dt.
    pub te_factor: f64,
    /// Air density [kg/m^3].
    pub rho: f64,
    /// Oldest wake rows beyond this count are dropped; 0 = unlimited.
    pub max_wake_rows: usize,
    /// Start from the converged steady wake of the initial inputs (true) or
    /// impulsively with no wake (false, the thesis cases).
    pub steady_start: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            free_wake: true,
            k_wing: 0.1,
            k_wake: 0.0,
            te_factor: 0.25,
            rho: 1.225,
            max_wake_rows: 100,
            steady_start: true,
        }
    }
}

/// Flight state inputs, held constant over a step. Body axes (x forward, y right,
/// z down).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Inputs {
    /// u, v, w [m/s]: velocity of the aircraft relative to the earth, body axes.
    pub velocity: [f64; 3],
    /// p, q, r [rad/s]: body rates.
    pub rates: [f64; 3],
    /// phi, theta, psi [rad]: Euler angles (3-2-1).
    pub attitude: [f64; 3],
    /// One deflection [rad] per control, in the order of `Lattice::controls`.
    pub deflections: Vec<f64>,
    /// Uniform wind in the earth frame, north, east, down [m/s].
    pub wind_ned: [f64; 3],
}

/// Loads and flight condition after a solve.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Loads {
    /// Fx, Fy, Fz [N]: aerodynamic force, body axes.
    pub force: [f64; 3],
    /// Mx, My, Mz [N m]: moment about the reference point, body axes.
    pub moment: [f64; 3],
    /// Lift, (induced) drag and side force coefficients, wind axes.
    pub cl: f64,
    pub cd: f64,
    pub cy: f64,
    /// Roll, pitch, yaw moment coefficients, body axes (b_ref, c_ref, b_ref).
    pub cl_roll: f64,
    pub cm: f64,
    pub cn: f64,
    /// Angle of attack and sideslip [rad] of the air relative to the aircraft.
    pub alpha: f64,
    pub beta: f64,
    /// Airspeed [m/s].
    pub airspeed: f64,
}

impl Inputs {
    /// All inputs zero (no motion, no wind, controls neutral).
    pub fn at_rest(n_controls: usize) -> Inputs {
        Inputs {
            velocity: [0.0; 3],
            rates: [0.0; 3],
            attitude: [0.0; 3],
            deflections: vec![0.0; n_controls],
            wind_ned: [0.0; 3],
        }
    }
}

/// The whole state of one unsteady simulation: a plain value (Clone, serde), no
/// global state, so an FMU instance can save, restore and serialise it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Simulation {
    // SKELETON: the solver replaces this with its state.
    lattice: crate::lattice::Lattice,
    settings: Settings,
    inputs: Inputs,
}

// SKELETON: signatures are the contract; the solver writes the bodies.
impl Simulation {
    /// Build a simulation of `lattice` with `settings` (checked: finite, positive
    /// density, non-negative core factors, ...). Inputs start at rest.
    pub fn new(lattice: crate::lattice::Lattice, settings: Settings) -> crate::error::Result<Self> {
        let n = lattice.controls.len();
        Ok(Simulation {
            lattice,
            settings,
            inputs: Inputs::at_rest(n),
        })
    }
    pub fn lattice(&self) -> &crate::lattice::Lattice {
        &self.lattice
    }
    pub fn settings(&self) -> &Settings {
        &self.settings
    }
    /// Set the inputs held over the next step. Rejects non-finite values and a wrong
    /// number of deflections with `Error::Value` naming the input.
    pub fn set_inputs(&mut self, inputs: &Inputs) -> crate::error::Result<()> {
        self.inputs = inputs.clone();
        Ok(())
    }
    pub fn inputs(&self) -> &Inputs {
        &self.inputs
    }
    /// Solve at the current time for the current inputs (steady start or impulsive
    /// start per the settings) and return the loads; call once before `step`.
    pub fn initialize(&mut self) -> crate::error::Result<Loads> {
        todo!("solver")
    }
    /// Advance by `dt` > 0 holding the inputs: move, shed one wake row, solve, loads
    /// at t + dt. Non-finite results are an `Error::Solver`, never returned as loads.
    pub fn step(&mut self, _dt: f64) -> crate::error::Result<Loads> {
        todo!("solver")
    }
    /// Loads of the last solve.
    pub fn loads(&self) -> &Loads {
        todo!("solver")
    }
    /// Simulated time [s] since `initialize`.
    pub fn time(&self) -> f64 {
        todo!("solver")
    }
    /// Number of wake vortex rings currently held.
    pub fn wake_panels(&self) -> usize {
        todo!("solver")
    }
}

//! Unsteady vortex-lattice aerodynamics after the ABSOLUT method (the thesis in
//! `shared/seed`, chapters 2.4 and 3), as a library, a command-line program and an
//! FMI 2.0 Co-Simulation FMU.
//!
//! Layers, each free of the one above it:
//! geometry (aircraft file, airfoils) -> lattice (vortex rings on the camber surface)
//! -> solver (kernel, influence, wake, loads; steady and unsteady) -> FMI adapter.
//!
//! Frames: the aircraft file and the lattice are in aircraft axes (x aft, y right,
//! z up, as Tornado and AVL); inputs and outputs of the simulation API and the FMU
//! are in flight-dynamics body axes (x forward, y right, z down) about the moment
//! reference point. SI units, angles in radians except in the aircraft file.

pub mod error;
pub mod geometry;
pub mod lattice;

pub mod gmres;
pub mod influence;
pub mod kernel;
pub mod kinematics;
pub mod loads;
pub mod motion;
pub mod simulation;
pub mod steady;
pub mod treecode;
pub mod trefftz;
pub mod wake;

pub mod fmi;

pub mod avl;
pub mod derivatives;
pub mod oscillation;
pub mod vtk;

/// 3-vector of f64 used for all geometry and velocities.
pub type Vec3 = nalgebra::Vector3<f64>;

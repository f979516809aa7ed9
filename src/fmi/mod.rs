//! FMI 2.0 Co-Simulation adapter (to be written).

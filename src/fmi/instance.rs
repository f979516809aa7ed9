//! One FMU instance: the FMI 2.0 Co-Simulation state machine around a
//! [`Simulation`], in safe Rust. The C functions in [`super::exports`] check the
//! pointers, turn C arrays into slices and call these methods.
//!
//! Error policy: a call that is wrong (wrong state, unknown value reference, wrong
//! type, NaN or infinite value, bad argument, initial inputs the solver refuses)
//! returns an [`FmiError`] and changes nothing, so the master may correct it and go
//! on. A failure of the computation itself (a step fails, the initial solve
//! diverges) also moves the instance to [`Phase::Error`], from which fmi2Reset,
//! fmi2SetFMUstate or fmi2FreeInstance lead on; the outputs keep the last valid
//! values.

use super::error::FmiError;
use super::logging::Log;
use super::model::{aircraft_in_resources, model_identifier, path_from_uri, Model};
use super::phase::{Phase, Phases};
use super::state::Snapshot;
use super::types::*;
use super::variables::{Binding, Causality, Parameter, Type, Value};
use crate::analysis::derivatives;
use crate::io::vtk;
use crate::unsteady::Simulation;
use std::collections::HashMap;
use std::ffi::CString;
use std::path::Path;

/// Marks a live instance behind an `fmi2Component` pointer.
pub const INSTANCE_MAGIC: u64 = 0x5556_4c4d_464d_5532; // "UVLMFMU2"

/// One instance: the model it was made from, its state (all that an FMU state
/// copies) and what belongs to the running process only (logger, files, C
/// strings). `repr(C)` keeps the magic number at offset 0, so checking a foreign
/// `fmi2Component` reads only its first 8 bytes.
#[repr(C)]
pub struct Instance {
    magic: u64,
    /// The master's logger and the enabled categories.
    pub log: Log,
    /// The aircraft, lattice and variable table (immutable).
    pub model: Model,
    /// Phase, values, simulation and time: fmi2GetFMUstate clones it,
    /// fmi2SetFMUstate replaces it.
    state: Snapshot,
    /// ParaView output (vtk_dir set) and its period in steps. Files are output,
    /// not state: FMU states do not hold them.
    vtk: Option<(vtk::Series, usize)>,
    /// C copies of String values handed out by fmi2GetString, per value reference;
    /// a pointer stays valid until that variable changes or the instance is freed.
    strings: HashMap<u32, CString>,
    /// The lattice's resolution of the initial flight state was checked
    /// ([`Instance::check_resolution`]): once per instance.
    resolution_checked: bool,
}

impl Instance {
    /// fmi2Instantiate: read the resources, build the model and check the GUID.
    pub fn new(
        fmu_type: fmi2Type,
        guid: &str,
        resource_location: Option<&str>,
        log: Log,
    ) -> Result<Instance, (Log, FmiError)> {
        if fmu_type != FMI2_CO_SIMULATION {
            let kind = if fmu_type == FMI2_MODEL_EXCHANGE {
                "Model Exchange".to_string()
            } else {
                format!("fmuType {fmu_type}")
            };
            return Err((
                log,
                format!("{kind} is not supported: this FMU is Co-Simulation only").into(),
            ));
        }
        let Some(location) = resource_location else {
            return Err((log, "fmuResourceLocation is a null pointer".into()));
        };
        let loaded = path_from_uri(location)
            .and_then(|dir| aircraft_in_resources(&dir))
            .and_then(|file| Model::load(&file));
        let model = match loaded {
            Ok(m) => m,
            Err(source) => {
                return Err((
                    log,
                    FmiError::Model {
                        context: "cannot load the aircraft from the resources",
                        source,
                    },
                ))
            }
        };
        if model.guid != guid {
            return Err((
                log,
                format!(
                    "GUID mismatch: the master passed {guid}, but this binary and the resources in \
                     {location} give {}; the modelDescription.xml belongs to another build",
                    model.guid
                )
                .into(),
            ));
        }
        Ok(Instance::from_model(model, log))
    }

    /// A fresh instance of `model` (fmi2Instantiate after the checks).
    pub fn from_model(model: Model, log: Log) -> Instance {
        let values = model.table.start_values();
        Instance {
            magic: INSTANCE_MAGIC,
            log,
            model,
            state: Snapshot::start(values),
            vtk: None,
            strings: HashMap::new(),
            resolution_checked: false,
        }
    }

    /// Mark as freed so that a stale pointer is recognised as long as the memory
    /// has not been reused.
    pub fn invalidate(&mut self) {
        self.magic = 0;
    }

    /// The phase of the state machine.
    pub fn phase(&self) -> Phase {
        self.state.phase
    }

    /// Check the state machine: is the current phase one of `allowed`?
    pub fn check_phase(&self, allowed: Phases) -> Result<(), FmiError> {
        if allowed.contains(self.state.phase) {
            Ok(())
        } else {
            Err(FmiError::State {
                phase: self.state.phase,
                allowed,
            })
        }
    }

    /// After an internal error (a caught panic): the error state, or the fatal
    /// one if `fatal`.
    pub fn fail(&mut self, fatal: bool) {
        self.state.phase = if fatal { Phase::Fatal } else { Phase::Error };
    }

    pub fn setup_experiment(
        &mut self,
        start: f64,
        stop: Option<f64>,
    ) -> Result<fmi2Status, FmiError> {
        if !start.is_finite() {
            return Err(format!("startTime {start} is not finite").into());
        }
        if let Some(stop) = stop {
            if !(stop.is_finite() && stop >= start) {
                return Err(
                    format!("stopTime {stop} must be finite and >= startTime {start}").into(),
                );
            }
        }
        self.state.time = start;
        Ok(FMI2_OK)
    }

    pub fn enter_initialization_mode(&mut self) -> fmi2Status {
        self.state.phase = Phase::InitializationMode;
        self.state.dirty = true;
        FMI2_OK
    }

    pub fn exit_initialization_mode(&mut self) -> Result<fmi2Status, FmiError> {
        self.ensure_initial_solution()?;
        self.check_resolution();
        let (_, vtk_dir, vtk_every) = self.model.table.settings(&self.state.values);
        self.vtk = None;
        if !vtk_dir.is_empty() {
            let stem = model_identifier(&self.log.instance_name());
            let mut series =
                vtk::Series::new(Path::new(&vtk_dir), &stem).map_err(FmiError::model("vtk_dir"))?;
            if let Some(sim) = &self.state.sim {
                series
                    .write_simulation(0, sim)
                    .map_err(FmiError::model("vtk_dir"))?;
            }
            self.vtk = Some((series, vtk_every.max(1) as usize));
        }
        self.state.phase = Phase::StepComplete;
        Ok(FMI2_OK)
    }

    /// Logs a warning for each thing the lattice does not resolve about the initial
    /// flight state ([`derivatives::unresolved`]: a wake or a junction passing a
    /// collocation point closer than its strips resolve, whose loads are not to be
    /// used), once per instance and only when warnings reach the master. Never
    /// fails the initialization: a check that cannot run (a coasting start) is
    /// skipped.
    fn check_resolution(&mut self) {
        if self.resolution_checked || !self.log.wants_warnings() {
            return;
        }
        let Some(sim) = self.state.sim.as_ref().filter(|s| s.coasting().is_none()) else {
            return;
        };
        self.resolution_checked = true;
        match derivatives::unresolved_at_start(sim) {
            Ok(warnings) => {
                for w in warnings {
                    self.log.warning(&format!("the initial solution: {w}"));
                }
            }
            Err(e) => self.log.trace(&format!(
                "the initial solution: the lattice's resolution was not checked: {e}"
            )),
        }
    }

    /// Build the simulation for the current parameters and inputs and publish the
    /// initial loads, unless that was done for the current values already.
    fn ensure_initial_solution(&mut self) -> Result<(), FmiError> {
        if !self.state.dirty && self.state.sim.is_some() {
            return Ok(());
        }
        let table = &self.model.table;
        let (settings, _, _) = table.settings(&self.state.values);
        let mut sim = Simulation::new(self.model.lattice.clone(), settings)
            .map_err(FmiError::model("invalid parameters"))?;
        sim.set_inputs(&table.inputs(&self.state.values))
            .map_err(FmiError::model("invalid inputs"))?;
        let result = sim.initialize();
        for w in sim.take_warnings() {
            self.log.warning(&w);
        }
        match result {
            Ok(loads) => {
                table.publish(&mut self.state.values, &loads, sim.wake_panels());
                Regime::default().report(&Regime::of(&sim), &self.log, "the initial solution");
                self.state.sim = Some(sim);
                self.state.dirty = false;
                Ok(())
            }
            // Inputs the solver refuses (low airspeed and flow from behind coast
            // instead, `Simulation::coasting`) leave the instance as it was, so the master can correct them; a failing solve
            // is an error state. The simulation is discarded either way.
            Err(source) => {
                if !matches!(source, crate::error::Error::Value(_)) {
                    self.state.phase = Phase::Error;
                }
                Err(FmiError::model("the initial solution failed")(source))
            }
        }
    }

    pub fn terminate(&mut self) -> fmi2Status {
        self.state.phase = Phase::Terminated;
        FMI2_OK
    }

    /// fmi2Reset: back to the state right after fmi2Instantiate (start values, no
    /// simulation, time 0); the logging settings are kept.
    pub fn reset(&mut self) -> fmi2Status {
        self.state = Snapshot::start(self.model.table.start_values());
        self.vtk = None;
        self.strings.clear();
        FMI2_OK
    }

    /// Look up `vr` for a getter or setter of type `ty`.
    fn variable(&self, vr: u32, ty: Type) -> Result<usize, FmiError> {
        let v = self.model.table.get(vr).ok_or_else(|| {
            format!(
                "unknown value reference {vr} (this FMU has 0..{})",
                self.model.table.variables.len().saturating_sub(1)
            )
        })?;
        if v.ty != ty {
            return Err(format!(
                "value reference {vr} is the {} variable '{}', not a {} variable",
                v.ty.name(),
                v.name,
                ty.name()
            )
            .into());
        }
        Ok(vr as usize)
    }

    /// Indices of `vrs` for a getter; in initialization mode the outputs are
    /// computed first.
    fn get_indices(&mut self, vrs: &[u32], ty: Type) -> Result<Vec<usize>, FmiError> {
        let idx = vrs
            .iter()
            .map(|&vr| self.variable(vr, ty))
            .collect::<Result<Vec<_>, _>>()?;
        let wants_output = idx
            .iter()
            .any(|&i| self.model.table.variables[i].causality == Causality::Output);
        if self.state.phase == Phase::InitializationMode && wants_output {
            self.ensure_initial_solution()?;
        }
        Ok(idx)
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<fmi2Status, FmiError> {
        for (o, i) in out.iter_mut().zip(self.get_indices(vrs, Type::Real)?) {
            if let Value::Real(x) = self.state.values[i] {
                *o = x;
            }
        }
        Ok(FMI2_OK)
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<fmi2Status, FmiError> {
        for (o, i) in out.iter_mut().zip(self.get_indices(vrs, Type::Integer)?) {
            if let Value::Integer(x) = self.state.values[i] {
                *o = x;
            }
        }
        Ok(FMI2_OK)
    }

    pub fn get_boolean(
        &mut self,
        vrs: &[u32],
        out: &mut [fmi2Boolean],
    ) -> Result<fmi2Status, FmiError> {
        for (o, i) in out.iter_mut().zip(self.get_indices(vrs, Type::Boolean)?) {
            if let Value::Boolean(b) = self.state.values[i] {
                *o = if b { FMI2_TRUE } else { FMI2_FALSE };
            }
        }
        Ok(FMI2_OK)
    }

    pub fn get_string(
        &mut self,
        vrs: &[u32],
        out: &mut [fmi2String],
    ) -> Result<fmi2Status, FmiError> {
        for (o, (i, &vr)) in out
            .iter_mut()
            .zip(self.get_indices(vrs, Type::String)?.into_iter().zip(vrs))
        {
            if let Value::String(s) = &self.state.values[i] {
                let cached = self.strings.entry(vr).or_default();
                if cached.as_bytes() != s.as_bytes() {
                    *cached = super::logging::c_string(s);
                }
                *o = cached.as_ptr();
            }
        }
        Ok(FMI2_OK)
    }

    /// Check and store new values: all or nothing.
    pub fn set(&mut self, vrs: &[u32], values: Vec<Value>) -> Result<fmi2Status, FmiError> {
        let Some(ty) = values.first().map(Value::ty) else {
            return Ok(FMI2_OK);
        };
        let mut idx = Vec::with_capacity(vrs.len());
        for (&vr, value) in vrs.iter().zip(&values) {
            let i = self.variable(vr, ty)?;
            let v = &self.model.table.variables[i];
            match v.causality {
                Causality::Output => {
                    return Err(format!("'{}' is an output and cannot be set", v.name).into())
                }
                Causality::Parameter if self.state.phase == Phase::StepComplete => {
                    return Err(format!(
                        "'{}' is a fixed parameter: set it before fmi2ExitInitializationMode \
                         (or call fmi2Reset)",
                        v.name
                    )
                    .into())
                }
                _ => {}
            }
            let number = match value {
                Value::Real(x) if !x.is_finite() => {
                    return Err(format!("{x} given for '{}': values must be finite", v.name).into())
                }
                Value::Real(x) => Some(*x),
                Value::Integer(n) => Some(f64::from(*n)),
                _ => None,
            };
            if let (Some(x), Some(min), Causality::Parameter) = (number, v.min, v.causality) {
                if x < min {
                    return Err(format!("'{}' = {x} is below its minimum {min}", v.name).into());
                }
            }
            if let (Binding::Parameter(Parameter::GustShape), Value::String(s)) = (v.binding, value)
            {
                s.parse::<crate::flight::GustShape>()
                    .map_err(|e| FmiError::from(e.to_string()))?;
            }
            idx.push(i);
        }
        let mut status = FMI2_OK;
        for (i, value) in idx.into_iter().zip(values) {
            // Accepted, but said: an angle outside its range is most likely degrees.
            if let Some(warning) = match value {
                Value::Real(x) => self.model.table.variables[i].out_of_range(x),
                _ => None,
            } {
                self.log.warning(&warning);
                status = FMI2_WARNING;
            }
            self.state.values[i] = value;
        }
        if self.state.phase == Phase::InitializationMode {
            self.state.dirty = true;
        }
        Ok(status)
    }

    /// fmi2DoStep: hold the inputs over [t, t + h], advance the simulation and
    /// publish the loads at t + h.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<fmi2Status, FmiError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(
                format!("communicationStepSize h = {h} must be positive and finite").into(),
            );
        }
        if !t.is_finite() {
            return Err(format!("currentCommunicationPoint {t} is not finite").into());
        }
        let tolerance = 1e-9 * self.state.time.abs().max(h).max(1e-3);
        if (t - self.state.time).abs() > tolerance {
            return Err(format!(
                "currentCommunicationPoint {t} is not the FMU's time {} (the FMU cannot skip \
                 or repeat time without fmi2SetFMUstate)",
                self.state.time
            )
            .into());
        }
        // A step far below the rounding error the master's clock has collected
        // (t is a sum of steps, each adding up to an ulp) is that noise: OMSimulator
        // ends a run at a stop time that is not a multiple of the step with one more
        // step of h ~ 1e-17 s. The trailing-edge ring it would shed (Eq. 3.7) has no
        // length and dGamma/dt (3.3.3) no meaning, so the clock moves on and state
        // and outputs stay. Cost: the loads lag by dL/dt h, h <= 1e-12 t.
        let noise = 1e-12 * t.abs();
        if h <= noise {
            self.log.trace(&format!(
                "fmi2DoStep: h = {h} is rounding noise of t = {t}; time advanced, state kept"
            ));
            self.state.time = t + h;
            return Ok(FMI2_OK);
        }
        let inputs = self.model.table.inputs(&self.state.values);
        let table = &self.model.table;
        let Some(sim) = self.state.sim.as_mut() else {
            return Err("no simulation: fmi2ExitInitializationMode has not succeeded".into());
        };
        sim.set_inputs(&inputs)
            .map_err(FmiError::model("inputs rejected"))?;
        let before = Regime::of(sim);
        let result = sim.step(h);
        for w in sim.take_warnings() {
            self.log.warning(&w);
        }
        match result {
            Ok(loads) => {
                table.publish(&mut self.state.values, &loads, sim.wake_panels());
                self.state.time = t + h;
                self.state.steps += 1;
                let regime = before.report(&Regime::of(sim), &self.log, "fmi2DoStep");
                let output = match &mut self.vtk {
                    Some((series, every)) if self.state.steps.is_multiple_of(*every) => {
                        match series.write_simulation(self.state.steps, sim) {
                            Ok(()) => Ok(FMI2_OK),
                            Err(e) => {
                                self.log.warning(&format!(
                                    "fmi2DoStep: the step succeeded, but the ParaView output \
                                     failed: {e}"
                                ));
                                Ok(FMI2_WARNING)
                            }
                        }
                    }
                    _ => Ok(FMI2_OK),
                };
                output.map(|status| status.max(regime))
            }
            Err(source) => {
                self.state.phase = Phase::Error;
                Err(FmiError::Step {
                    from: t,
                    to: t + h,
                    kept: self.state.time,
                    source,
                })
            }
        }
    }

    /// Time of the last successful communication point.
    pub fn time(&self) -> f64 {
        self.state.time
    }

    /// fmi2GetFMUstate: a copy of the instance's state.
    pub fn snapshot(&self) -> Snapshot {
        self.state.clone()
    }

    /// fmi2SetFMUstate: the snapshot must fit this model's table. Files being
    /// written (ParaView) go on from the restored step.
    pub fn restore(&mut self, s: &Snapshot) -> Result<fmi2Status, FmiError> {
        s.check(&self.model)?;
        self.state = s.clone();
        Ok(FMI2_OK)
    }
}

/// Angle of attack or sideslip [deg] beyond which the FMU warns: attached flow is
/// all a vortex lattice knows, where real wings stall from about here on.
const METHOD_RANGE_DEG: f64 = 15.0;

/// What the master is told about the flight regime of a solve: why the aircraft
/// coasts ([`Simulation::coasting`]: low airspeed, air from behind) and which
/// angle is beyond [`METHOD_RANGE_DEG`].
#[derive(Debug, Default, PartialEq)]
struct Regime {
    coasting: Option<String>,
    beyond: Option<String>,
}

impl Regime {
    fn of(sim: &Simulation) -> Regime {
        let loads = sim.loads();
        let beyond = [("angle of attack", loads.alpha), ("sideslip", loads.beta)]
            .into_iter()
            .find(|(_, x)| x.to_degrees().abs() > METHOD_RANGE_DEG)
            .map(|(name, x)| {
                format!(
                    "the {name} is {:.1} deg, beyond the method's range of about                      {METHOD_RANGE_DEG} deg (a vortex lattice does not stall: the loads are                      those of attached flow); the FMU keeps flying",
                    x.to_degrees()
                )
            });
        Regime {
            coasting: sim.coasting(),
            beyond,
        }
    }

    /// Logs a warning for a regime `now` enters that `self` (the one before) was
    /// not in, once per entry; fmi2Warning while coasting and when a warning is
    /// logged, else fmi2OK.
    fn report(&self, now: &Regime, log: &super::logging::Log, call: &str) -> fmi2Status {
        let mut status = FMI2_OK;
        if let (None, Some(reason)) = (&self.coasting, &now.coasting) {
            log.warning(&format!(
                "{call}: {reason}: the aircraft coasts (no solve; the loads of the last                  solution fade with (u / V)^2, the wake is laid anew when it flies again)"
            ));
        }
        if now.coasting.is_some() {
            status = FMI2_WARNING;
        }
        if let (None, Some(reason), None) = (&self.beyond, &now.beyond, &now.coasting) {
            log.warning(&format!("{call}: {reason}"));
            status = FMI2_WARNING;
        }
        status
    }
}

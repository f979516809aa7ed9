//! The packaged FMU of the default aircraft, loaded with a Rust importer and driven
//! through the FMI 2.0 Co-Simulation API like a master: the normal sequence (and
//! equality with the Rust library driven with the same inputs), misuse, FMU
//! state rollback and serialisation, reset, logging.

use crate::support::*;
use std::ffi::{CStr, CString};
use uvlm::flight::{Inputs, Loads};
use uvlm::fmi::types::*;
use uvlm::geometry::Aircraft;
use uvlm::unsteady::{Settings, Simulation};
/// Wake rows kept in these tests (short runs; keeps them fast).
pub(crate) const WAKE_ROWS: i32 = 20;

pub(crate) fn initial_inputs(fmu: &Fmu) -> Vec<(&'static str, f64)> {
    let u = fmu.model.table.variables[fmu.vr("u") as usize]
        .start
        .as_ref()
        .map(|s| match s {
            uvlm::fmi::variables::Value::Real(x) => *x,
            _ => panic!("u is Real"),
        })
        .unwrap();
    vec![("u", u), ("w", u * 4f64.to_radians().tan())]
}

/// Instantiated, parameters set for short runs, initialised with `inputs`.
fn ready(fmu: &'static Fmu) -> Slave {
    let s = Slave::new(fmu);
    assert_eq!(s.set_integer("max_wake_rows", WAKE_ROWS), FMI2_OK);
    s.initialise(&initial_inputs(fmu));
    s
}

/// Run `n` doublet steps from step `k0` at time `t0`, returning the outputs after
/// each step.
fn run(s: &Slave, k0: usize, n: usize, t0: f64) -> Vec<Vec<u64>> {
    let h = s.fmu.model.step_size;
    let elevator = s.fmu.elevator();
    (k0..k0 + n)
        .map(|k| {
            let t = t0 + (k - k0) as f64 * h;
            assert_eq!(s.set_real(&[&elevator], &[doublet(k)]), FMI2_OK);
            assert_eq!(s.do_step(t, h), FMI2_OK, "{:?}", s.take_log());
            s.outputs()
        })
        .collect()
}

fn loads_vector(l: &Loads) -> Vec<f64> {
    vec![
        l.force[0],
        l.force[1],
        l.force[2],
        l.moment[0],
        l.moment[1],
        l.moment[2],
        l.cl,
        l.cd,
        l.cy,
        l.cl_roll,
        l.cm,
        l.cn,
        l.alpha,
        l.beta,
        l.airspeed,
    ]
}

fn assert_close(fmu: &[f64], rust: &[f64], what: &str) {
    for ((a, b), name) in fmu.iter().zip(rust).zip(output_names()) {
        let scale = a.abs().max(b.abs()).max(1e-300);
        assert!(
            (a - b).abs() <= 1e-12 * scale || a == b,
            "{what}: {name} FMU {a} vs library {b}"
        );
    }
}

#[test]
fn version_and_platform() {
    let fmu = transport();
    let s = |p: *const std::ffi::c_char| unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_owned();
    assert_eq!(s(unsafe { (fmu.api.get_version)() }), "2.0");
    assert_eq!(s(unsafe { (fmu.api.get_types_platform)() }), "default");
}

#[test]
fn model_description_is_the_table() {
    let fmu = transport();
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu.file).unwrap()).unwrap();
    let mut xml = String::new();
    std::io::Read::read_to_string(&mut zip.by_name("modelDescription.xml").unwrap(), &mut xml)
        .unwrap();
    assert!(xml.contains(&format!("guid=\"{}\"", fmu.model.guid)));
    for flag in [
        "canHandleVariableCommunicationStepSize=\"true\"",
        "canGetAndSetFMUstate=\"true\"",
        "canSerializeFMUstate=\"true\"",
    ] {
        assert!(xml.contains(flag), "{flag}");
    }
    for (vr, v) in fmu.model.table.variables.iter().enumerate() {
        let needle = format!("name=\"{}\" valueReference=\"{vr}\"", v.name);
        assert!(xml.contains(&needle), "{needle}");
    }
    let outputs = xml.matches("<Unknown index=").count();
    let n_out = fmu
        .model
        .table
        .variables
        .iter()
        .filter(|v| v.causality == uvlm::fmi::variables::Causality::Output)
        .count();
    assert_eq!(
        outputs,
        2 * n_out,
        "outputs listed as Outputs and InitialUnknowns"
    );
    // Every control of the aircraft has its input.
    for c in &fmu.model.lattice.controls {
        assert!(fmu.model.table.vr(&format!("delta_{}", c.name)).is_some());
    }
    // The resources hold the aircraft and every file it reads, byte for byte.
    let (aircraft_rel, files) = fmu_build::resource_layout(&fmu.model).unwrap();
    let mut expected = vec![(fmu.model.aircraft_file.clone(), aircraft_rel)];
    expected.extend(files);
    assert_eq!(expected.len(), 1 + fmu.model.resource_files.len());
    for (src, rel) in expected {
        let mut packed = Vec::new();
        std::io::Read::read_to_end(
            &mut zip.by_name(&format!("resources/{rel}")).unwrap(),
            &mut packed,
        )
        .unwrap();
        assert_eq!(packed, std::fs::read(&src).unwrap(), "{rel}");
    }
    let mut html = String::new();
    std::io::Read::read_to_string(
        &mut zip.by_name("documentation/index.html").unwrap(),
        &mut html,
    )
    .unwrap();
    for v in &fmu.model.table.variables {
        assert!(
            html.contains(&format!("<code>{}</code>", v.name)),
            "{} undocumented",
            v.name
        );
    }
    for topic in ["Frames and sign conventions", "Behaviour", "Log categories"] {
        assert!(html.contains(topic), "{topic}");
    }
}

#[test]
fn outputs_equal_the_library_driven_with_the_same_inputs() {
    let fmu = transport();
    let s = ready(fmu);
    let lattice =
        uvlm::lattice::Lattice::from_aircraft(&Aircraft::from_file(&aircraft()).unwrap()).unwrap();
    let settings = Settings {
        max_wake_rows: WAKE_ROWS as usize,
        ..Settings::default()
    };
    let mut sim = Simulation::new(lattice.clone(), settings).unwrap();
    let mut inputs = Inputs::at_rest(lattice.controls.len());
    let init = initial_inputs(fmu);
    inputs.velocity = [init[0].1, 0.0, init[1].1];
    sim.set_inputs(&inputs).unwrap();
    let reference = sim.initialize().unwrap();
    let (status, fmu0) = s.get_real(&output_names());
    assert_eq!(status, FMI2_OK);
    assert_close(&fmu0, &loads_vector(&reference), "after initialisation");

    let h = fmu.model.step_size;
    let elevator_index = lattice
        .controls
        .iter()
        .position(|c| format!("delta_{}", c.name) == fmu.elevator())
        .unwrap();
    let outputs = run(&s, 0, 10, 0.0);
    for (k, out) in outputs.iter().enumerate() {
        inputs.deflections[elevator_index] = doublet(k);
        sim.set_inputs(&inputs).unwrap();
        let loads = sim.step(h).unwrap();
        let fmu_values: Vec<f64> = out[..15].iter().map(|b| f64::from_bits(*b)).collect();
        assert_close(&fmu_values, &loads_vector(&loads), &format!("step {k}"));
        assert_eq!(
            out[15] as usize,
            sim.wake_panels(),
            "wake_panels at step {k}"
        );
        assert!(fmu_values.iter().all(|x| x.is_finite()));
    }
}

#[test]
fn outputs_are_valid_in_initialization_mode_and_after_exit() {
    let fmu = transport();
    let s = Slave::new(fmu);
    assert_eq!(s.set_integer("max_wake_rows", WAKE_ROWS), FMI2_OK);
    assert_eq!(s.setup(0.0), FMI2_OK);
    assert_eq!(s.enter_init(), FMI2_OK);
    let init = initial_inputs(fmu);
    assert_eq!(s.set_real(&["u", "w"], &[init[0].1, init[1].1]), FMI2_OK);
    let (status, in_init) = s.get_real(&output_names());
    assert_eq!(status, FMI2_OK);
    assert_eq!(s.exit_init(), FMI2_OK);
    let (_, after) = s.get_real(&output_names());
    assert_eq!(in_init, after);
    // The flight condition outputs follow from the inputs alone.
    let (_, cond) = s.get_real(&["alpha", "airspeed"]);
    assert!(
        (cond[0] - 4f64.to_radians()).abs() < 1e-12,
        "alpha {}",
        cond[0]
    );
    assert!((cond[1] - init[0].1.hypot(init[1].1)).abs() < 1e-12 * init[0].1);
}

#[test]
fn state_machine_rejects_calls_in_the_wrong_state() {
    let fmu = transport();
    let s = Slave::new(fmu);
    // instantiated: no step, no exit, no terminate, no output
    assert_eq!(s.do_step(0.0, 0.01), FMI2_ERROR);
    s.expect_error("fmi2DoStep: called in state 'instantiated'");
    assert_eq!(s.exit_init(), FMI2_ERROR);
    s.expect_error("fmi2ExitInitializationMode");
    assert_eq!(s.terminate(), FMI2_ERROR);
    s.expect_error("fmi2Terminate");
    assert_eq!(s.get_real(&["Fx"]).0, FMI2_ERROR);
    s.expect_error("fmi2GetReal");
    assert_eq!(unsafe { (fmu.api.cancel_step)(s.c) }, FMI2_ERROR);
    s.expect_error("fmi2CancelStep");
    // initialised: no second setup or init
    assert_eq!(s.set_integer("max_wake_rows", WAKE_ROWS), FMI2_OK);
    s.initialise(&initial_inputs(fmu));
    assert_eq!(s.setup(0.0), FMI2_ERROR);
    s.expect_error("fmi2SetupExperiment: called in state 'step complete'");
    assert_eq!(s.enter_init(), FMI2_ERROR);
    s.expect_error("fmi2EnterInitializationMode");
    // fixed parameters are fixed now
    assert_eq!(s.set_real(&["rho"], &[1.0]), FMI2_ERROR);
    s.expect_error("'rho' is a fixed parameter");
    // terminated: no more steps, but outputs can be read and the instance reset
    assert_eq!(s.terminate(), FMI2_OK);
    assert_eq!(s.do_step(0.0, 0.01), FMI2_ERROR);
    s.expect_error("called in state 'terminated'");
    assert_eq!(s.get_real(&["Fx"]).0, FMI2_OK);
    assert_eq!(s.reset(), FMI2_OK);
}

#[test]
fn bad_values_and_references_are_refused_and_change_nothing() {
    let fmu = transport();
    let s = ready(fmu);
    let h = fmu.model.step_size;
    let before = s.get_real(&["u"]).1;
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert_eq!(s.set_real(&["w", "u"], &[0.0, bad]), FMI2_ERROR);
        s.expect_error("given for 'u': values must be finite");
    }
    assert_eq!(s.get_real(&["u", "w"]).1[0], before[0], "nothing was set");
    assert_ne!(
        s.get_real(&["w"]).1[0],
        0.0,
        "not even the valid first value"
    );
    assert_eq!(s.set_real(&["Fx"], &[1.0]), FMI2_ERROR);
    s.expect_error("'Fx' is an output");

    let n = fmu.model.table.variables.len() as u32;
    let mut x = 0.0;
    let status = unsafe { (fmu.api.get_real)(s.c, &n, 1, &mut x) };
    assert_eq!(status, FMI2_ERROR);
    s.expect_error(&format!("unknown value reference {n}"));
    let status = unsafe { (fmu.api.set_real)(s.c, &u32::MAX, 1, &x) };
    assert_eq!(status, FMI2_ERROR);
    s.expect_error("unknown value reference 4294967295");
    let vr_u = fmu.vr("u");
    let mut i = 0;
    assert_eq!(
        unsafe { (fmu.api.get_integer)(s.c, &vr_u, 1, &mut i) },
        FMI2_ERROR
    );
    s.expect_error("is the Real variable 'u', not a Integer variable");
    assert_eq!(s.set_integer("max_wake_rows", -1), FMI2_ERROR);
    s.expect_error("fixed parameter");

    // null pointers with n > 0; n = 0 with null pointers is a valid no-op
    assert_eq!(
        unsafe { (fmu.api.get_real)(s.c, std::ptr::null(), 1, &mut x) },
        FMI2_ERROR
    );
    s.expect_error("vr[] is a null pointer");
    assert_eq!(
        unsafe { (fmu.api.get_real)(s.c, &vr_u, 1, std::ptr::null_mut()) },
        FMI2_ERROR
    );
    s.expect_error("value[] is a null pointer");
    assert_eq!(
        unsafe { (fmu.api.set_real)(s.c, std::ptr::null(), 0, std::ptr::null()) },
        FMI2_OK
    );
    let null: fmi2String = std::ptr::null();
    let vr_dir = fmu.vr("vtk_dir");
    assert_eq!(s.reset(), FMI2_OK);
    assert_eq!(
        unsafe { (fmu.api.set_string)(s.c, &vr_dir, 1, &null) },
        FMI2_ERROR
    );
    s.expect_error("value[0] is a null pointer");
    // null component: an error, not a crash
    assert_eq!(
        unsafe { (fmu.api.do_step)(std::ptr::null_mut(), 0.0, h, 0) },
        FMI2_ERROR
    );
    assert_eq!(unsafe { (fmu.api.reset)(std::ptr::null_mut()) }, FMI2_ERROR);
    unsafe { (fmu.api.free_instance)(std::ptr::null_mut()) };

    // the instance still works after all that
    assert_eq!(s.set_integer("max_wake_rows", WAKE_ROWS), FMI2_OK);
    s.initialise(&initial_inputs(fmu));
    assert_eq!(s.do_step(0.0, h), FMI2_OK);
}

#[test]
fn step_sizes_and_times_are_checked() {
    let fmu = transport();
    let s = ready(fmu);
    let h = fmu.model.step_size;
    for bad in [0.0, -h, f64::NAN, f64::INFINITY] {
        assert_eq!(s.do_step(0.0, bad), FMI2_ERROR, "h = {bad}");
        s.expect_error("must be positive and finite");
    }
    assert_eq!(s.do_step(5.0, h), FMI2_ERROR);
    s.expect_error("is not the FMU's time");
    assert_eq!(s.do_step(f64::NAN, h), FMI2_ERROR);
    s.expect_error("is not finite");
    // variable step sizes are fine
    assert_eq!(s.do_step(0.0, h), FMI2_OK);
    assert_eq!(s.do_step(h, 0.5 * h), FMI2_OK);
    assert_eq!(s.do_step(1.5 * h, 2.0 * h), FMI2_OK);
    let mut t = 0.0;
    assert_eq!(
        unsafe { (fmu.api.get_real_status)(s.c, FMI2_LAST_SUCCESSFUL_TIME, &mut t) },
        FMI2_OK
    );
    assert!((t - 3.5 * h).abs() < 1e-15, "last successful time {t}");
    let mut status = FMI2_OK;
    assert_eq!(
        unsafe { (fmu.api.get_status)(s.c, FMI2_DO_STEP_STATUS, &mut status) },
        FMI2_DISCARD
    );
    assert_eq!(
        unsafe { (fmu.api.get_status)(s.c, 99, &mut status) },
        FMI2_ERROR
    );
    s.expect_error("99 is not an fmi2StatusKind");
    let mut terminated = FMI2_TRUE;
    assert_eq!(
        unsafe { (fmu.api.get_boolean_status)(s.c, FMI2_TERMINATED, &mut terminated) },
        FMI2_OK
    );
    assert_eq!(terminated, FMI2_FALSE);
}

#[test]
fn unsupported_capabilities_answer_with_an_error() {
    let fmu = transport();
    let s = ready(fmu);
    let vr = fmu.vr("u");
    let (order, x) = (1, 1.0);
    let mut y = 0.0;
    let st = unsafe { (fmu.api.set_real_input_derivatives)(s.c, &vr, 1, &order, &x) };
    assert_eq!(st, FMI2_ERROR);
    s.expect_error("fmi2SetRealInputDerivatives: not supported");
    let vr_fx = fmu.vr("Fx");
    let st = unsafe { (fmu.api.get_real_output_derivatives)(s.c, &vr_fx, 1, &order, &mut y) };
    assert_eq!(st, FMI2_ERROR);
    s.expect_error("fmi2GetRealOutputDerivatives: not supported");
    let st = unsafe { (fmu.api.get_directional_derivative)(s.c, &vr_fx, 1, &vr, 1, &x, &mut y) };
    assert_eq!(st, FMI2_ERROR);
    s.expect_error("fmi2GetDirectionalDerivative: not supported");
}

#[test]
fn instantiate_checks_guid_type_and_resources() {
    let fmu = transport();
    let uri = fmu.resource_uri();
    let log = Slave::try_new(
        fmu,
        "{00000000-0000-0000-0000-000000000000}",
        Some(&uri),
        FMI2_CO_SIMULATION,
        false,
    )
    .err()
    .expect("wrong GUID refused");
    assert!(
        log.iter().any(|m| m.text.contains("GUID mismatch")),
        "{log:?}"
    );
    let log = Slave::try_new(fmu, &fmu.model.guid, Some(&uri), FMI2_MODEL_EXCHANGE, false)
        .err()
        .expect("Model Exchange refused");
    assert!(
        log.iter().any(|m| m.text.contains("Co-Simulation only")),
        "{log:?}"
    );
    let empty = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("no-resources");
    std::fs::create_dir_all(&empty).unwrap();
    let log = Slave::try_new(
        fmu,
        &fmu.model.guid,
        Some(&format!("file://{}", empty.display())),
        FMI2_CO_SIMULATION,
        false,
    )
    .err()
    .expect("missing resources refused");
    assert!(
        log.iter().any(|m| m.text.contains("missing resource")),
        "{log:?}"
    );
    let log = Slave::try_new(fmu, &fmu.model.guid, None, FMI2_CO_SIMULATION, false)
        .err()
        .expect("null resource location refused");
    assert!(log
        .iter()
        .any(|m| m.text.contains("fmuResourceLocation is a null pointer")));
    // a null instance name: NULL and a message
    let sink = std::sync::Mutex::new(Vec::new());
    let cb = callbacks(&sink);
    let guid_c = CString::new(fmu.model.guid.clone()).unwrap();
    let uri_c = CString::new(uri.clone()).unwrap();
    let c = unsafe {
        (fmu.api.instantiate)(
            std::ptr::null(),
            FMI2_CO_SIMULATION,
            guid_c.as_ptr(),
            uri_c.as_ptr(),
            &cb,
            0,
            0,
        )
    };
    assert!(c.is_null());
    let log = sink.lock().unwrap();
    assert!(
        log.iter()
            .any(|m| m.text.contains("instanceName is a null pointer")),
        "{log:?}"
    );
    drop(log);
    // no callbacks at all: NULL, no crash
    let name = CString::new("x").unwrap();
    let guid = CString::new(fmu.model.guid.clone()).unwrap();
    let c = unsafe {
        (fmu.api.instantiate)(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(c.is_null());
}

#[test]
fn get_set_state_and_serialisation_are_bit_identical() {
    let fmu = transport();
    let s = ready(fmu);
    let h = fmu.model.step_size;
    run(&s, 0, 4, 0.0);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(unsafe { (fmu.api.get_fmu_state)(s.c, &mut state) }, FMI2_OK);
    let first = run(&s, 4, 5, 4.0 * h);
    // rollback in the same instance
    assert_eq!(unsafe { (fmu.api.set_fmu_state)(s.c, state) }, FMI2_OK);
    assert_eq!(run(&s, 4, 5, 4.0 * h), first);
    // serialise, restore into a fresh instance
    let mut size = 0usize;
    assert_eq!(
        unsafe { (fmu.api.serialized_size)(s.c, state, &mut size) },
        FMI2_OK
    );
    let mut bytes = vec![0 as fmi2Byte; size];
    assert_eq!(
        unsafe { (fmu.api.serialize)(s.c, state, bytes.as_mut_ptr(), size) },
        FMI2_OK
    );
    assert_eq!(
        unsafe { (fmu.api.serialize)(s.c, state, bytes.as_mut_ptr(), size - 1) },
        FMI2_ERROR
    );
    s.expect_error("is not the serialised size");
    assert_eq!(
        unsafe { (fmu.api.free_fmu_state)(s.c, &mut state) },
        FMI2_OK
    );
    assert!(state.is_null());
    let fresh = Slave::new(fmu);
    let mut restored: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(
        unsafe { (fmu.api.deserialize)(fresh.c, bytes.as_ptr(), size, &mut restored) },
        FMI2_OK,
        "{:?}",
        fresh.take_log()
    );
    assert_eq!(
        unsafe { (fmu.api.set_fmu_state)(fresh.c, restored) },
        FMI2_OK
    );
    assert_eq!(run(&fresh, 4, 5, 4.0 * h), first);
    assert_eq!(
        unsafe { (fmu.api.free_fmu_state)(fresh.c, &mut restored) },
        FMI2_OK
    );
}

#[test]
fn corrupt_or_foreign_serialised_states_are_refused() {
    let fmu = transport();
    let s = ready(fmu);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(unsafe { (fmu.api.get_fmu_state)(s.c, &mut state) }, FMI2_OK);
    let mut size = 0usize;
    unsafe { (fmu.api.serialized_size)(s.c, state, &mut size) };
    let mut good = vec![0 as fmi2Byte; size];
    unsafe { (fmu.api.serialize)(s.c, state, good.as_mut_ptr(), size) };
    unsafe { (fmu.api.free_fmu_state)(s.c, &mut state) };

    let try_bytes = |bytes: &[fmi2Byte], needle: &str| {
        let mut out: fmi2FMUstate = std::ptr::null_mut();
        let st = unsafe { (fmu.api.deserialize)(s.c, bytes.as_ptr(), bytes.len(), &mut out) };
        assert_eq!(st, FMI2_ERROR, "{needle}");
        assert!(out.is_null());
        s.expect_error(needle);
    };
    try_bytes(&[], "truncated");
    try_bytes(&good[..good.len() / 2], "truncated");
    let mut flipped = good.clone();
    let mid = flipped.len() / 2;
    flipped[mid] ^= 0x10;
    try_bytes(&flipped, "checksum mismatch");
    let mut header = good.clone();
    header[0] = b'X' as fmi2Byte;
    try_bytes(&header, "wrong header");
    let mut version = good.clone();
    version[8] = 99;
    try_bytes(&version, "format version 99");
    let mut foreign = good.clone();
    foreign[17] ^= 1; // inside the GUID
    try_bytes(&foreign, "belongs to another FMU");
    let mut longer = good.clone();
    longer.push(0);
    try_bytes(&longer, "bytes after its end");
    let garbage: Vec<fmi2Byte> = (0..4096).map(|i| (i * 7919 % 251) as fmi2Byte).collect();
    try_bytes(&garbage, "wrong header");
    // a foreign pointer as FMU state
    let mut junk = [0u64; 8];
    let st = unsafe { (fmu.api.set_fmu_state)(s.c, junk.as_mut_ptr() as fmi2FMUstate) };
    assert_eq!(st, FMI2_ERROR);
    s.expect_error("not a state created by this FMU");
}

#[test]
fn reset_returns_to_the_instantiated_state() {
    let fmu = transport();
    let s = ready(fmu);
    let first = run(&s, 0, 4, 0.0);
    assert_eq!(s.set_real(&["u"], &[10.0]), FMI2_OK);
    assert_eq!(s.reset(), FMI2_OK);
    assert_eq!(
        s.do_step(4.0 * fmu.model.step_size, fmu.model.step_size),
        FMI2_ERROR
    );
    s.expect_error("called in state 'instantiated'");
    // start values are back
    assert_eq!(s.setup(0.0), FMI2_OK);
    assert_eq!(s.enter_init(), FMI2_OK);
    assert_eq!(s.get_real(&["u"]).1[0], initial_inputs(fmu)[0].1);
    assert_eq!(
        s.get_integer("max_wake_rows").1 as usize,
        Settings::default().max_wake_rows
    );
    // and the same run gives the same outputs
    assert_eq!(s.set_integer("max_wake_rows", WAKE_ROWS), FMI2_OK);
    for (n, x) in initial_inputs(fmu) {
        assert_eq!(s.set_real(&[n], &[x]), FMI2_OK);
    }
    assert_eq!(s.exit_init(), FMI2_OK);
    assert_eq!(run(&s, 0, 4, 0.0), first);
}

#[test]
fn logging_honours_categories_and_debug_switch() {
    let fmu = transport();
    let s = Slave::new(fmu); // loggingOn = false
    assert_eq!(s.do_step(0.0, 1.0), FMI2_ERROR);
    let log = s.take_log();
    assert_eq!(
        log.len(),
        1,
        "errors are logged even without debug logging: {log:?}"
    );
    assert_eq!(s.setup(0.0), FMI2_OK);
    assert!(s.take_log().is_empty(), "no trace without debug logging");
    let on = unsafe { (fmu.api.set_debug_logging)(s.c, FMI2_TRUE, 0, std::ptr::null()) };
    assert_eq!(on, FMI2_OK);
    assert_eq!(s.enter_init(), FMI2_OK);
    let log = s.take_log();
    assert!(
        log.iter()
            .any(|m| m.category == "logAll" && m.text.contains("fmi2EnterInitializationMode")),
        "{log:?}"
    );
    let cat = CString::new("logStatusError").unwrap();
    let cats = [cat.as_ptr()];
    let off = unsafe { (fmu.api.set_debug_logging)(s.c, FMI2_FALSE, 1, cats.as_ptr()) };
    assert_eq!(off, FMI2_OK);
    s.take_log();
    assert_eq!(s.do_step(0.0, 1.0), FMI2_ERROR);
    let log = s.take_log();
    assert!(
        log.iter().all(|m| m.status != FMI2_ERROR),
        "errors switched off by name: {log:?}"
    );
    let bad = CString::new("logNothing").unwrap();
    let cats = [bad.as_ptr()];
    let st = unsafe { (fmu.api.set_debug_logging)(s.c, FMI2_TRUE, 1, cats.as_ptr()) };
    assert_eq!(st, FMI2_ERROR);
    let st = unsafe { (fmu.api.set_debug_logging)(s.c, FMI2_TRUE, 0, std::ptr::null()) };
    assert_eq!(st, FMI2_OK);
    assert_eq!(s.do_step(0.0, 1.0), FMI2_ERROR);
    s.expect_error("fmi2DoStep");
}

#[test]
fn string_and_boolean_parameters() {
    let fmu = transport();
    let s = Slave::new(fmu);
    let vr = fmu.vr("vtk_dir");
    assert_eq!(s.setup(0.0), FMI2_OK);
    assert_eq!(s.enter_init(), FMI2_OK);
    let mut p: fmi2String = std::ptr::null();
    assert_eq!(
        unsafe { (fmu.api.get_string)(s.c, &vr, 1, &mut p) },
        FMI2_OK
    );
    assert_eq!(unsafe { CStr::from_ptr(p) }.to_str().unwrap(), "");
    let dir = CString::new("/tmp/some dir").unwrap();
    let dp = dir.as_ptr();
    assert_eq!(unsafe { (fmu.api.set_string)(s.c, &vr, 1, &dp) }, FMI2_OK);
    assert_eq!(
        unsafe { (fmu.api.get_string)(s.c, &vr, 1, &mut p) },
        FMI2_OK
    );
    assert_eq!(
        unsafe { CStr::from_ptr(p) }.to_str().unwrap(),
        "/tmp/some dir"
    );
    let vr_b = fmu.vr("free_wake");
    let mut b = FMI2_FALSE;
    assert_eq!(
        unsafe { (fmu.api.get_boolean)(s.c, &vr_b, 1, &mut b) },
        FMI2_OK
    );
    assert_eq!(b, FMI2_TRUE, "free_wake defaults to true");
    assert_eq!(s.set_boolean("free_wake", false), FMI2_OK);
    assert_eq!(
        unsafe { (fmu.api.get_boolean)(s.c, &vr_b, 1, &mut b) },
        FMI2_OK
    );
    assert_eq!(b, FMI2_FALSE);
    assert_eq!(s.set_integer("vtk_every", 0), FMI2_ERROR);
    s.expect_error("below its minimum 1");
}

#[test]
fn refused_initial_inputs_can_be_corrected() {
    let fmu = transport();
    let s = Slave::new(fmu);
    assert_eq!(s.set_integer("max_wake_rows", WAKE_ROWS), FMI2_OK);
    assert_eq!(s.setup(0.0), FMI2_OK);
    assert_eq!(s.enter_init(), FMI2_OK);
    // finite inputs whose airspeed is not (low airspeed coasts instead)
    assert_eq!(s.set_real(&["u", "v"], &[1e308, 1e308]), FMI2_OK);
    assert_eq!(s.exit_init(), FMI2_ERROR);
    s.expect_error("fmi2ExitInitializationMode: the initial solution failed");
    let init = initial_inputs(fmu);
    let corrected = [init[0].1, 0.0, init[1].1];
    assert_eq!(s.set_real(&["u", "v", "w"], &corrected), FMI2_OK);
    assert_eq!(s.exit_init(), FMI2_OK, "{:?}", s.take_log());
    assert_eq!(s.do_step(0.0, fmu.model.step_size), FMI2_OK);
}

#[test]
fn a_failing_step_keeps_the_last_outputs_and_rollback_recovers() {
    let fmu = transport();
    let s = ready(fmu);
    let h = fmu.model.step_size;
    run(&s, 0, 3, 0.0);
    let mut state: fmi2FMUstate = std::ptr::null_mut();
    assert_eq!(unsafe { (fmu.api.get_fmu_state)(s.c, &mut state) }, FMI2_OK);
    let before = s.outputs();
    // an airspeed beyond the floating-point range: the solver refuses the step
    // (low airspeed coasts instead)
    assert_eq!(s.set_real(&["u", "v"], &[1e308, 1e308]), FMI2_OK);
    assert_eq!(s.do_step(3.0 * h, h), FMI2_ERROR);
    s.expect_error("fmi2DoStep: step from t = ");
    assert_eq!(s.outputs(), before, "outputs keep the last valid values");
    let mut t = f64::NAN;
    let st = unsafe { (fmu.api.get_real_status)(s.c, FMI2_LAST_SUCCESSFUL_TIME, &mut t) };
    assert_eq!(st, FMI2_OK);
    assert!((t - 3.0 * h).abs() < 1e-15);
    // the instance is in the error state now ...
    assert_eq!(s.do_step(3.0 * h, h), FMI2_ERROR);
    s.expect_error("called in state 'error'");
    // ... and the saved state brings it back, inputs included
    assert_eq!(unsafe { (fmu.api.set_fmu_state)(s.c, state) }, FMI2_OK);
    let again = run(&s, 3, 2, 3.0 * h);
    assert_eq!(unsafe { (fmu.api.set_fmu_state)(s.c, state) }, FMI2_OK);
    assert_eq!(run(&s, 3, 2, 3.0 * h), again);
    assert_eq!(
        unsafe { (fmu.api.free_fmu_state)(s.c, &mut state) },
        FMI2_OK
    );
}

#[test]
fn paraview_files_are_written_every_vtk_every_steps() {
    let fmu = transport();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("fmu-vtk");
    let _ = std::fs::remove_dir_all(&dir);
    let s = Slave::new(fmu);
    assert_eq!(s.set_integer("max_wake_rows", WAKE_ROWS), FMI2_OK);
    assert_eq!(s.set_integer("vtk_every", 2), FMI2_OK);
    let vr = fmu.vr("vtk_dir");
    // a folder that cannot be created (below a file) fails initialisation ...
    let blocker = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("fmu-vtk-file");
    std::fs::write(&blocker, "not a folder").unwrap();
    let bad = CString::new(blocker.join("sub").to_str().unwrap()).unwrap();
    let p = bad.as_ptr();
    assert_eq!(unsafe { (fmu.api.set_string)(s.c, &vr, 1, &p) }, FMI2_OK);
    assert_eq!(s.setup(0.0), FMI2_OK);
    assert_eq!(s.enter_init(), FMI2_OK);
    for (n, x) in initial_inputs(fmu) {
        assert_eq!(s.set_real(&[n], &[x]), FMI2_OK);
    }
    assert_eq!(s.exit_init(), FMI2_ERROR);
    s.expect_error("cannot create the VTK folder");
    // ... and a good one can be given instead
    let good = CString::new(dir.to_str().unwrap()).unwrap();
    let p = good.as_ptr();
    assert_eq!(unsafe { (fmu.api.set_string)(s.c, &vr, 1, &p) }, FMI2_OK);
    assert_eq!(s.exit_init(), FMI2_OK, "{:?}", s.take_log());
    run(&s, 0, 5, 0.0);
    for step in [0, 2, 4] {
        for part in ["lattice", "wake"] {
            let f = dir.join(format!("{part}_{step:06}.vtp"));
            assert!(f.is_file(), "{} missing", f.display());
        }
    }
    for step in [1, 3, 5] {
        assert!(!dir.join(format!("lattice_{step:06}.vtp")).exists());
    }
    let pvd = std::fs::read_to_string(dir.join("test.pvd")).unwrap();
    assert_eq!(pvd.matches("<DataSet").count(), 6, "{pvd}");
    // the lattice file holds one cell per panel
    let lattice = std::fs::read_to_string(dir.join("lattice_000004.vtp")).unwrap();
    assert!(lattice.contains(&format!(
        "NumberOfPolys=\"{}\"",
        fmu.model.lattice.panels.len()
    )));
}

/// The FMU at its nominal speed and the default step of 0.01 s sheds exactly one
/// wake row per doStep; a doStep of 0.05 s (a 2 m row at 40 m/s) is divided into
/// the fewest sub-steps of at most `max_row_length` (0.5 m), one row each. With constant
/// inputs the loads stay those of the steady solver (reference) within 0.5 %.
/// The rows are counted (`wake_panels`) on a second slave started impulsively: its
/// 8 rows (3.2 m) stay within the 2 spans (4.1 m) beyond which the fast
/// evaluation merges old rows, so each row it sheds adds one ring per strip.
#[test]
fn one_wake_row_per_default_step_and_sub_steps_for_long_ones() {
    let fmu = transport();
    let inputs = initial_inputs(fmu);
    let slave = |steady_start: bool| {
        let s = Slave::new(fmu);
        assert_eq!(s.set_integer("max_wake_rows", 0), FMI2_OK);
        assert_eq!(s.set_boolean("free_wake", false), FMI2_OK);
        assert_eq!(s.set_boolean("steady_start", steady_start), FMI2_OK);
        s.initialise(&inputs);
        s
    };
    let (s, counted) = (slave(true), slave(false));
    let lattice =
        uvlm::lattice::Lattice::from_aircraft(&Aircraft::from_file(&aircraft()).unwrap()).unwrap();
    let strips = lattice.strips.len() as i32;
    let panels = |s: &Slave| s.get_integer("wake_panels").1;
    let mut t = 0.0;
    let mut before = panels(&counted);
    let airspeed = inputs.iter().map(|(_, x)| x * x).sum::<f64>().sqrt();
    // 0.05 s at 40.1 m/s: 2.005 m, 5 rows of at most 0.5 m
    let long = (airspeed * 0.05 / Settings::default().max_row_length).ceil() as i32;
    assert_eq!(long, 5);
    for (h, rows) in [(0.01, 1), (0.01, 1), (0.01, 1), (0.05, long)] {
        assert_eq!(s.do_step(t, h), FMI2_OK, "{:?}", s.take_log());
        assert_eq!(counted.do_step(t, h), FMI2_OK, "{:?}", counted.take_log());
        t += h;
        assert_eq!(panels(&counted), before + rows * strips, "step {h}");
        before = panels(&counted);
    }
    let mut i = Inputs::at_rest(lattice.controls.len());
    for (name, x) in &inputs {
        i.velocity[if *name == "u" { 0 } else { 2 }] = *x;
    }
    let steady = uvlm::solver::steady::solve(&lattice, &i, 1.225)
        .unwrap()
        .loads;
    let (_, cl) = s.get_real(&["CL", "Cm"]);
    assert!(
        (cl[0] / steady.cl - 1.0).abs() < 5e-3,
        "{} vs {}",
        cl[0],
        steady.cl
    );
    assert!(
        (cl[1] - steady.cm).abs() < 5e-3 * steady.cl,
        "{} vs {}",
        cl[1],
        steady.cm
    );
}

/// A warning the FMU gives on request: fmi2GetStatus asked for fmi2PendingStatus,
/// which a synchronous doStep never has (fmi2Discard, with the reason).
fn ask_for_a_warning(s: &Slave) -> Vec<Message> {
    let mut status = FMI2_OK;
    let st = unsafe { (s.fmu.api.get_status)(s.c, FMI2_PENDING_STATUS, &mut status) };
    assert_eq!(st, FMI2_DISCARD);
    s.take_log()
}

fn warnings(log: &[Message]) -> Vec<&Message> {
    log.iter()
        .filter(|m| m.status == FMI2_WARNING && m.category == "logStatusWarning")
        .collect()
}

#[test]
fn warnings_reach_the_logger_whenever_logging_is_on_and_the_trace_is_opt_in() {
    let fmu = transport();
    let xml = uvlm::fmi::model_description::generate(&fmu.model, uvlm::fmi::FmiVersion::Fmi2);
    let declared = |m: &Message| xml.contains(&format!("<Category name=\"{}\"", m.category));
    let on = |s: &Slave, on: i32, names: &[&str]| {
        let c: Vec<CString> = names.iter().map(|n| CString::new(*n).unwrap()).collect();
        let p: Vec<*const std::ffi::c_char> = c.iter().map(|c| c.as_ptr()).collect();
        let st = unsafe { (fmu.api.set_debug_logging)(s.c, on, p.len(), p.as_ptr()) };
        assert_eq!(st, FMI2_OK);
    };

    // loggingOn at fmi2Instantiate: the warning with its reason, no trace.
    let s = Slave::logging(fmu);
    assert_eq!(s.set_integer("max_wake_rows", WAKE_ROWS), FMI2_OK);
    s.initialise(&initial_inputs(fmu));
    assert!(s.take_log().is_empty(), "the trace is opt-in");
    let log = ask_for_a_warning(&s);
    assert_eq!(warnings(&log).len(), 1, "{log:?}");
    assert!(log[0].text.contains("fmi2PendingStatus"), "{log:?}");
    assert!(log.iter().all(declared), "{log:?}");
    // Switching the trace off by name leaves the warnings on.
    on(&s, FMI2_FALSE, &["logAll"]);
    assert_eq!(warnings(&ask_for_a_warning(&s)).len(), 1);
    // All categories on (nCategories = 0): the trace too, under its declared name.
    on(&s, FMI2_TRUE, &[]);
    let log = ask_for_a_warning(&s);
    assert!(log.iter().any(|m| m.category == "logAll"), "{log:?}");
    assert!(log.iter().all(declared), "{log:?}");
    // Warnings switched off by name are off.
    on(&s, FMI2_FALSE, &["logStatusWarning", "logAll"]);
    assert!(ask_for_a_warning(&s).is_empty());

    // loggingOn = false: the status only; fmi2SetDebugLogging naming any category
    // switches logging on, and the warnings come with it.
    let s = ready(fmu);
    assert!(ask_for_a_warning(&s).is_empty());
    on(&s, FMI2_TRUE, &["logStatusError"]);
    let log = ask_for_a_warning(&s);
    assert_eq!(warnings(&log).len(), 1, "{log:?}");
    assert_eq!(log.len(), 1, "no trace: {log:?}");
    // Logging off for all categories: errors only, as at the start.
    on(&s, FMI2_FALSE, &[]);
    assert!(ask_for_a_warning(&s).is_empty());
    assert_eq!(s.do_step(0.0, -1.0), FMI2_ERROR);
    s.expect_error("communicationStepSize");
}

#[test]
fn clean_up_after_a_failed_initialisation_does_not_repeat_the_error() {
    let fmu = transport();
    let s = Slave::new(fmu);
    assert_eq!(s.setup(0.0), FMI2_OK);
    assert_eq!(s.enter_init(), FMI2_OK);
    // finite inputs whose airspeed is not (low airspeed coasts instead)
    assert_eq!(s.set_real(&["u", "v", "w"], &[1e308, 1e308, 0.0]), FMI2_OK);
    assert_eq!(s.exit_init(), FMI2_ERROR);
    let log = s.take_log();
    assert_eq!(log.len(), 1, "{log:?}");
    assert!(log[0].text.contains("airspeed is inf"), "{log:?}");
    // A master's clean-up (OMSimulator terminates, then terminates again when the
    // model is deleted, then frees) is answered without a word.
    assert_eq!(s.terminate(), FMI2_OK);
    assert_eq!(s.terminate(), FMI2_OK);
    assert!(s.take_log().is_empty());
    // ... and leaves the instance usable after fmi2Reset.
    assert_eq!(s.reset(), FMI2_OK);
    assert_eq!(s.set_integer("max_wake_rows", WAKE_ROWS), FMI2_OK);
    s.initialise(&initial_inputs(fmu));
    assert_eq!(run(&s, 0, 1, 0.0).len(), 1);
}

#[test]
fn a_step_of_rounding_noise_keeps_state_and_outputs() {
    // OMSimulator ends a fixed-step run at 0.1 s with one more step of 1.4e-17 s
    // (0.1 minus ten additions of 0.01). A step of zero length leaves the aircraft
    // where it is: the run goes on bit for bit as if that step had not been taken.
    let fmu = transport();
    let h = fmu.model.step_size;
    let reference = ready(fmu);
    let expected = run(&reference, 0, 6, 0.0);
    let s = ready(fmu);
    let mut got = run(&s, 0, 3, 0.0);
    let t = 3.0 * h;
    let noise = t * f64::EPSILON;
    assert_eq!(s.do_step(t, noise), FMI2_OK, "{:?}", s.take_log());
    assert_eq!(s.outputs(), got[2], "the state is kept");
    got.extend(run(&s, 3, 3, t + noise));
    assert_eq!(got, expected);
}

/// An angle outside its range (an elevator deflection of 2, i.e. 115 deg if it
/// was meant in degrees) is flown, but the master hears that the FMU speaks
/// radians; a parameter below its minimum stays refused.
#[test]
fn inputs_outside_their_range_are_accepted_with_a_warning_in_radians() {
    let fmu = transport();
    let s = Slave::logging(fmu);
    assert_eq!(s.setup(0.0), FMI2_OK);
    assert_eq!(s.enter_init(), FMI2_OK);
    let elevator = fmu.elevator();
    assert_eq!(s.set_real(&[&elevator], &[0.1]), FMI2_OK);
    assert!(s.take_log().iter().all(|m| m.status != FMI2_WARNING));
    for (name, value) in [(elevator.as_str(), 2.0), ("q", -10.0), ("theta", 1.6)] {
        assert_eq!(s.set_real(&[name], &[value]), FMI2_WARNING, "{name}");
        let log = s.take_log();
        assert!(
            log.iter().any(|m| m.status == FMI2_WARNING
                && m.text.contains(&format!("'{name}' = {value}"))
                && m.text.contains("in radians")),
            "{name}: {log:?}"
        );
        assert_eq!(
            s.get_real(&[name]).1,
            vec![value],
            "{name} is used as given"
        );
    }
    // phi and psi wrap: no range.
    assert_eq!(s.set_real(&["phi", "psi"], &[6.0, -7.0]), FMI2_OK);
    assert_eq!(s.set_real(&["rho"], &[-1.0]), FMI2_ERROR);
    s.expect_error("below its minimum 0");
}

#[test]
fn gust_shape_takes_only_its_names() {
    // the string parameter of the discrete gust: a shape's name is taken, anything
    // else refused with a message naming the shapes, and the value stays as it was
    let fmu = transport();
    let s = Slave::new(fmu);
    let vr = fmu.vr("gust_shape");
    assert_eq!(s.setup(0.0), FMI2_OK);
    assert_eq!(s.enter_init(), FMI2_OK);
    let get = || {
        let mut p: fmi2String = std::ptr::null();
        assert_eq!(
            unsafe { (fmu.api.get_string)(s.c, &vr, 1, &mut p) },
            FMI2_OK
        );
        unsafe { CStr::from_ptr(p) }.to_str().unwrap().to_string()
    };
    assert_eq!(get(), "none");
    let set = |v: &str| {
        let c = CString::new(v).unwrap();
        let p = c.as_ptr();
        unsafe { (fmu.api.set_string)(s.c, &vr, 1, &p) }
    };
    assert_eq!(set("one-minus-cosine"), FMI2_OK);
    assert_eq!(get(), "one-minus-cosine");
    assert_eq!(set("1-cos"), FMI2_ERROR);
    s.expect_error("none, step, one-minus-cosine, sine");
    assert_eq!(get(), "one-minus-cosine");
    // a 1-cos gust without a length is refused when the simulation is built
    assert_eq!(s.set_real(&["gust_amplitude"], &[2.0]), FMI2_OK);
    assert_ne!(s.exit_init(), FMI2_OK);
    s.expect_error("gust_length");
}

//! The FMI 3.0 FMU of the default aircraft (`fmu-build --fmi-version 3` around
//! the cdylib of this build) through its fmi3 functions: the checks of the FMI
//! 2.0 adapter (state machine, pointers, value references and types, values),
//! what FMI 3.0 adds (`time`, `nValues`, fmi3DoStep's answers, dependencies), and
//! outputs equal bit for bit to the FMI 2.0 FMU's for the same inputs.

use crate::support::{cdylib, doublet, output_names, transport, Slave};
use std::ffi::{c_void, CStr, CString};
use std::sync::Mutex;
use uvlm::fmi::fmi3_types::*;
use uvlm::fmi::types::{FMI2_ERROR, FMI2_OK, FMI2_WARNING};
use uvlm::fmi::{FmiVersion, Model};

type Instantiate = unsafe extern "C" fn(
    fmi3String,
    fmi3String,
    fmi3String,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    *const fmi3ValueReference,
    usize,
    fmi3InstanceEnvironment,
    Option<fmi3LogMessageCallback>,
    Option<fmi3IntermediateUpdateCallback>,
) -> fmi3Instance;
type Fn0 = unsafe extern "C" fn(fmi3Instance) -> fmi3Status;
type EnterInit =
    unsafe extern "C" fn(fmi3Instance, fmi3Boolean, f64, f64, fmi3Boolean, f64) -> fmi3Status;
type Get<T> = unsafe extern "C" fn(fmi3Instance, *const u32, usize, *mut T, usize) -> fmi3Status;
type Set<T> = unsafe extern "C" fn(fmi3Instance, *const u32, usize, *const T, usize) -> fmi3Status;
type DoStep = unsafe extern "C" fn(
    fmi3Instance,
    f64,
    f64,
    fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Boolean,
    *mut f64,
) -> fmi3Status;
type Dependencies = unsafe extern "C" fn(fmi3Instance, u32, *mut usize) -> fmi3Status;

/// The functions used here, from the packed FMI 3.0 FMU.
struct Api {
    _lib: libloading::Library,
    model: Model,
    resources: CString,
    instantiate: Instantiate,
    free: unsafe extern "C" fn(fmi3Instance),
    enter_init: EnterInit,
    exit_init: Fn0,
    get_f64: Get<f64>,
    set_f64: Set<f64>,
    get_f32: Get<f32>,
    get_bool: Get<fmi3Boolean>,
    do_step: DoStep,
    dependencies: Dependencies,
}

/// The FMI 3.0 FMU of the default aircraft.
fn api() -> &'static Api {
    static API: std::sync::OnceLock<Api> = std::sync::OnceLock::new();
    API.get_or_init(|| Api::of(&crate::support::aircraft(), "transport"))
}

impl Api {
    /// Packs the FMI 3.0 FMU of `aircraft` around this build's cdylib, unpacks it
    /// into a folder of its own (`tag`) and loads its functions.
    fn of(aircraft: &std::path::Path, tag: &str) -> Api {
        let root = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fmu3-{tag}"));
        let _ = std::fs::remove_dir_all(&root);
        let file = root.join(format!("{tag}3.fmu"));
        let (model, _) = fmu_build::build(aircraft, FmiVersion::Fmi3, Some(&file), Some(&cdylib()))
            .expect("fmu-build --fmi-version 3");
        let dir = root.join("unpacked");
        zip::ZipArchive::new(std::fs::File::open(&file).unwrap())
            .unwrap()
            .extract(&dir)
            .unwrap();
        let so = dir.join(format!(
            "binaries/x86_64-linux/{}.so",
            model.model_identifier
        ));
        // SAFETY: our own library.
        let lib = unsafe { libloading::Library::new(&so) }.expect("load the FMI 3.0 binary");
        macro_rules! sym {
            ($name:literal) => {
                // SAFETY: the field types are the FMI 3.0 signatures of these symbols.
                unsafe { *lib.get(concat!($name, "\0").as_bytes()).expect($name) }
            };
        }
        Api {
            resources: CString::new(format!("{}/resources/", dir.display())).unwrap(),
            instantiate: sym!("fmi3InstantiateCoSimulation"),
            free: sym!("fmi3FreeInstance"),
            enter_init: sym!("fmi3EnterInitializationMode"),
            exit_init: sym!("fmi3ExitInitializationMode"),
            get_f64: sym!("fmi3GetFloat64"),
            set_f64: sym!("fmi3SetFloat64"),
            get_f32: sym!("fmi3GetFloat32"),
            get_bool: sym!("fmi3GetBoolean"),
            do_step: sym!("fmi3DoStep"),
            dependencies: sym!("fmi3GetNumberOfVariableDependencies"),
            model,
            _lib: lib,
        }
    }
}

type Sink = Mutex<Vec<(fmi3Status, String, String)>>;

unsafe extern "C" fn logger(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    let s = |p: fmi3String| CStr::from_ptr(p).to_string_lossy().into_owned();
    let sink = &*(env as *const Sink);
    sink.lock().unwrap().push((status, s(category), s(message)));
}

/// One FMI 3.0 instance with its log, freed on drop.
struct Instance3 {
    api: &'static Api,
    c: fmi3Instance,
    log: Box<Sink>,
}

impl Instance3 {
    fn try_new(token: &str, event_mode: bool) -> Result<Instance3, Vec<String>> {
        Instance3::try_new_of(api(), token, event_mode)
    }

    /// An instance of the FMU `a`, logging on.
    fn try_new_of(
        a: &'static Api,
        token: &str,
        event_mode: bool,
    ) -> Result<Instance3, Vec<String>> {
        let log = Box::<Sink>::default();
        let name = CString::new("fmi3").unwrap();
        let token = CString::new(token).unwrap();
        let c = unsafe {
            (a.instantiate)(
                name.as_ptr(),
                token.as_ptr(),
                a.resources.as_ptr(),
                FMI3_FALSE,
                FMI3_TRUE,
                event_mode as u8,
                FMI3_FALSE,
                std::ptr::null(),
                0,
                &*log as *const Sink as *mut c_void,
                Some(logger),
                None,
            )
        };
        if c.is_null() {
            return Err(log.lock().unwrap().iter().map(|m| m.2.clone()).collect());
        }
        Ok(Instance3 { api: a, c, log })
    }

    fn new() -> Instance3 {
        Instance3::try_new(&api().model.guid, false).expect("fmi3InstantiateCoSimulation")
    }

    /// The last call logged an error containing `needle`.
    fn expect_error(&self, needle: &str) {
        let log = std::mem::take(&mut *self.log.lock().unwrap());
        assert!(
            log.iter()
                .any(|(s, c, m)| *s == FMI2_ERROR && c == "logStatusError" && m.contains(needle)),
            "expected an error containing '{needle}', got {log:?}"
        );
    }

    fn vr(name: &str) -> u32 {
        api().model.table.vr(name).unwrap()
    }

    fn set(&self, names: &[&str], values: &[f64]) -> fmi3Status {
        let vrs: Vec<u32> = names
            .iter()
            .map(|n| self.api.model.table.vr(n).unwrap())
            .collect();
        unsafe {
            (self.api.set_f64)(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        }
    }

    fn get(&self, vrs: &[u32]) -> (fmi3Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        let s = unsafe {
            (self.api.get_f64)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
        };
        (s, out)
    }

    /// fmi3DoStep with all four answers; `(status, event, terminate, early, last)`.
    fn step(&self, t: f64, h: f64) -> (fmi3Status, [u8; 3], f64) {
        let (mut e, mut te, mut er, mut last) = (9u8, 9u8, 9u8, f64::NAN);
        let s = unsafe {
            (self.api.do_step)(
                self.c, t, h, FMI3_FALSE, &mut e, &mut te, &mut er, &mut last,
            )
        };
        (s, [e, te, er], last)
    }
}

impl Drop for Instance3 {
    fn drop(&mut self) {
        unsafe { (self.api.free)(self.c) }
    }
}

#[test]
fn instantiation_checks_the_token_and_refuses_event_mode() {
    let log = Instance3::try_new("{not-the-token}", false)
        .err()
        .expect("refused");
    assert!(log.iter().any(|m| m.contains("GUID mismatch")), "{log:?}");
    let log = Instance3::try_new(&api().model.guid, true)
        .err()
        .expect("refused");
    assert!(log.iter().any(|m| m.contains("no event mode")), "{log:?}");
}

#[test]
fn the_fmi2_checks_hold_and_fmi3_arguments_are_checked() {
    let a = api();
    let s = Instance3::new();
    // state machine: no step before initialisation
    assert_eq!(s.step(0.0, 0.01).0, FMI2_ERROR);
    s.expect_error("called in state 'instantiated'");
    assert_eq!(
        unsafe { (a.enter_init)(s.c, FMI3_FALSE, 0.0, 0.0, FMI3_TRUE, -1.0) },
        FMI2_ERROR
    );
    s.expect_error("stopTime -1 must be finite and >= startTime 0");
    assert_eq!(
        unsafe { (a.enter_init)(s.c, FMI3_FALSE, 0.0, 0.0, FMI3_FALSE, 0.0) },
        FMI2_OK
    );
    // values: finite, of the right type, nValues = nValueReferences, time read only
    assert_eq!(s.set(&["u"], &[f64::NAN]), FMI2_ERROR);
    s.expect_error("values must be finite");
    let u = Instance3::vr("u");
    assert_eq!(
        unsafe { (a.set_f64)(s.c, &u, 1, [40.0, 1.0].as_ptr(), 2) },
        FMI2_ERROR
    );
    s.expect_error("nValues = 2 but nValueReferences = 1");
    let time = a.model.table.time_vr();
    assert_eq!(unsafe { (a.set_f64)(s.c, &time, 1, &1.0, 1) }, FMI2_ERROR);
    s.expect_error("independent variable 'time'");
    let (status, got) = s.get(&[time, u]);
    assert_eq!(status, FMI2_OK);
    assert_eq!(got[0], 0.0, "time at the start");
    assert!(got[1] > 0.0, "u starts at the aircraft's speed");
    let mut f = 0f32;
    assert_eq!(unsafe { (a.get_f32)(s.c, &u, 1, &mut f, 1) }, FMI2_ERROR);
    s.expect_error("no Float32 variables");
    let free_wake = Instance3::vr("free_wake");
    let mut b = 9u8;
    assert_eq!(
        unsafe { (a.get_bool)(s.c, &free_wake, 1, &mut b, 1) },
        FMI2_OK
    );
    assert_eq!(b, FMI3_TRUE);
    assert_eq!(unsafe { (a.get_bool)(s.c, &u, 1, &mut b, 1) }, FMI2_ERROR);
    s.expect_error("not a Boolean variable");
    assert_eq!(unsafe { (a.exit_init)(s.c) }, FMI2_OK);
    // dependencies: none for an output, an error for an input
    let mut n = 9usize;
    let cl = Instance3::vr("CL");
    assert_eq!(unsafe { (a.dependencies)(s.c, cl, &mut n) }, FMI2_OK);
    assert_eq!(n, 0);
    assert_eq!(unsafe { (a.dependencies)(s.c, u, &mut n) }, FMI2_ERROR);
    s.expect_error("is not an output");
    // fmi3DoStep: a null answer pointer refuses the step before it is taken
    let (mut e, mut last) = (0u8, 0.0);
    let status = unsafe {
        (a.do_step)(
            s.c,
            0.0,
            0.01,
            FMI3_FALSE,
            &mut e,
            &mut e,
            std::ptr::null_mut(),
            &mut last,
        )
    };
    assert_eq!(status, FMI2_ERROR);
    s.expect_error("earlyReturn is a null pointer");
    assert_eq!(s.get(&[time]).1, vec![0.0]);
    // the answers of a step that ran to its end
    assert_eq!(s.step(0.0, 0.01), (FMI2_OK, [FMI3_FALSE; 3], 0.01));
    assert_eq!(s.get(&[time]).1, vec![0.01]);
    // a step from the wrong time fails: the last successful time stays
    assert_eq!(s.step(0.5, 0.01), (FMI2_ERROR, [FMI3_FALSE; 3], 0.01));
    s.expect_error("is not the FMU's time");
}

#[test]
fn outputs_equal_the_fmi2_fmu_bit_for_bit() {
    let h = 0.01;
    let inputs = [("u", 40.0), ("w", 1.4), ("theta", 0.035)];
    let names: Vec<&str> = inputs.iter().map(|(n, _)| *n).collect();
    let values: Vec<f64> = inputs.iter().map(|(_, x)| *x).collect();
    let two = Slave::new(transport());
    two.initialise(&inputs);
    let three = Instance3::new();
    let a = api();
    assert_eq!(
        unsafe { (a.enter_init)(three.c, FMI3_FALSE, 0.0, 0.0, FMI3_FALSE, 0.0) },
        FMI2_OK
    );
    assert_eq!(three.set(&names, &values), FMI2_OK);
    assert_eq!(unsafe { (a.exit_init)(three.c) }, FMI2_OK);
    let vrs: Vec<u32> = output_names().iter().map(|n| Instance3::vr(n)).collect();
    let bits = |s: &Instance3| -> Vec<u64> { s.get(&vrs).1.iter().map(|x| x.to_bits()).collect() };
    let elevator = transport().elevator();
    for k in 0..12 {
        let first: Vec<u64> = two.outputs()[..vrs.len()].to_vec();
        assert_eq!(first, bits(&three), "step {k}");
        let t = k as f64 * h;
        assert_eq!(two.set_real(&[&elevator], &[doublet(k)]), FMI2_OK);
        assert_eq!(three.set(&[&elevator], &[doublet(k)]), FMI2_OK);
        assert_eq!(two.do_step(t, h), FMI2_OK);
        assert_eq!(three.step(t, h).0, FMI2_OK);
    }
    assert!(
        three.get(&[Instance3::vr("CL")]).1[0] > 0.05,
        "a flight with lift"
    );
}

/// The initialization's resolution check logs through FMI 3.0's callback as it does
/// through FMI 2.0's (tests/fmu/resolution.rs): `tests/data/tail_crossing.toml` at 4
/// deg with `k_encounter` 0, whose wing's wake passes a collocation point of the fin
/// closer than the strips resolve, warns once, with status fmi3Warning (1, as fmi2Warning) and category
/// logStatusWarning, and still initializes; the default aircraft warns not at all.
#[test]
fn an_unresolved_crossing_is_logged_as_a_warning_through_fmi3() {
    static CROSSING: std::sync::OnceLock<Api> = std::sync::OnceLock::new();
    let file =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tail_crossing.toml");
    let crossing = CROSSING.get_or_init(|| Api::of(&file, "tail_crossing"));
    // 50 m/s at 4 deg, and the given parameters
    let warnings = |a: &'static Api, names: &[&str], values: &[f64]| {
        let s =
            Instance3::try_new_of(a, &a.model.guid, false).expect("fmi3InstantiateCoSimulation");
        let (sa, ca) = 4f64.to_radians().sin_cos();
        assert_eq!(s.set(&["u", "w"], &[50.0 * ca, 50.0 * sa]), FMI2_OK);
        assert_eq!(s.set(names, values), FMI2_OK);
        let init = unsafe { (a.enter_init)(s.c, FMI3_FALSE, 0.0, 0.0, FMI3_FALSE, 0.0) };
        assert_eq!(init, FMI2_OK);
        assert_eq!(unsafe { (a.exit_init)(s.c) }, FMI2_OK);
        let log = std::mem::take(&mut *s.log.lock().unwrap());
        let (status, cl) = s.get(&[a.model.table.vr("CL").unwrap()]);
        assert_eq!(status, FMI2_OK);
        assert!(cl[0].is_finite());
        log.into_iter()
            .filter(|(_, _, m)| {
                m.contains("closer than the lattice resolves")
                    || m.contains("does not resolve this crossing")
            })
            .collect::<Vec<_>>()
    };
    let found = warnings(crossing, &["k_encounter"], &[0.0]);
    assert!(!found.is_empty(), "no warning about the crossing");
    for (status, category, text) in &found {
        assert_eq!(*status, FMI2_WARNING, "{text}");
        assert_eq!(category, "logStatusWarning", "{text}");
    }
    assert!(
        found
            .iter()
            .any(|(_, _, m)| m.contains("\"wing\"") && m.contains("\"fin\"")),
        "{found:?}"
    );
    assert!(
        warnings(api(), &[], &[]).is_empty(),
        "the default aircraft warned"
    );
}

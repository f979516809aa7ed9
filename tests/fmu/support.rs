//! A small FMI 2.0 Co-Simulation importer for the FMU tests: packages the default
//! aircraft with `fmu-build`'s library (the cdylib of this very build), unpacks
//! the `.fmu`, loads `binaries/linux64/<id>.so` with libloading and calls it the
//! way a master does, collecting everything the FMU logs.
#![allow(dead_code, non_snake_case)]

use std::ffi::{c_char, c_void, CStr, CString};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};
use uvlm::fmi::types::*;
use uvlm::fmi::Model;
/// The default aircraft of the FMU.
pub fn aircraft() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("aircraft/transport.toml")
}

/// The cdylib built together with this test (cargo builds every crate type of
/// the library before the integration tests).
pub fn cdylib() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let deps = exe.parent().expect("deps folder");
    for dir in [deps, deps.parent().unwrap_or(deps)] {
        let lib = dir.join("libuvlm.so");
        if lib.is_file() {
            return lib;
        }
    }
    panic!("libuvlm.so not found next to {}", exe.display());
}

type Fn0 = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
type Instantiate = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
type Get<T> =
    unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut T) -> fmi2Status;
type Set<T> =
    unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const T) -> fmi2Status;
type StatusGet<T> = unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut T) -> fmi2Status;

/// The FMU's functions.
pub struct Api {
    _lib: libloading::Library,
    pub instantiate: Instantiate,
    pub free_instance: unsafe extern "C" fn(fmi2Component),
    pub set_debug_logging:
        unsafe extern "C" fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status,
    pub setup_experiment: unsafe extern "C" fn(
        fmi2Component,
        fmi2Boolean,
        fmi2Real,
        fmi2Real,
        fmi2Boolean,
        fmi2Real,
    ) -> fmi2Status,
    pub enter_initialization_mode: Fn0,
    pub exit_initialization_mode: Fn0,
    pub terminate: Fn0,
    pub reset: Fn0,
    pub cancel_step: Fn0,
    pub get_real: Get<fmi2Real>,
    pub get_integer: Get<fmi2Integer>,
    pub get_boolean: Get<fmi2Boolean>,
    pub get_string: Get<fmi2String>,
    pub set_real: Set<fmi2Real>,
    pub set_integer: Set<fmi2Integer>,
    pub set_boolean: Set<fmi2Boolean>,
    pub set_string: Set<fmi2String>,
    pub get_fmu_state: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status,
    pub set_fmu_state: unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status,
    pub free_fmu_state: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status,
    pub serialized_size:
        unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status,
    pub serialize:
        unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status,
    pub deserialize: unsafe extern "C" fn(
        fmi2Component,
        *const fmi2Byte,
        usize,
        *mut fmi2FMUstate,
    ) -> fmi2Status,
    pub get_directional_derivative: unsafe extern "C" fn(
        fmi2Component,
        *const fmi2ValueReference,
        usize,
        *const fmi2ValueReference,
        usize,
        *const fmi2Real,
        *mut fmi2Real,
    ) -> fmi2Status,
    pub set_real_input_derivatives: unsafe extern "C" fn(
        fmi2Component,
        *const fmi2ValueReference,
        usize,
        *const fmi2Integer,
        *const fmi2Real,
    ) -> fmi2Status,
    pub get_real_output_derivatives: unsafe extern "C" fn(
        fmi2Component,
        *const fmi2ValueReference,
        usize,
        *const fmi2Integer,
        *mut fmi2Real,
    ) -> fmi2Status,
    pub do_step: unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status,
    pub get_status: StatusGet<fmi2Status>,
    pub get_real_status: StatusGet<fmi2Real>,
    pub get_integer_status: StatusGet<fmi2Integer>,
    pub get_boolean_status: StatusGet<fmi2Boolean>,
    pub get_string_status: StatusGet<fmi2String>,
    pub get_types_platform: unsafe extern "C" fn() -> *const c_char,
    pub get_version: unsafe extern "C" fn() -> *const c_char,
}

/// A packaged and unpacked FMU, loaded.
pub struct Fmu {
    pub model: Model,
    pub file: PathBuf,
    pub dir: PathBuf,
    pub api: Api,
}

impl Fmu {
    pub fn resource_uri(&self) -> String {
        format!("file://{}/resources", self.dir.display())
    }
    /// Name of the elevator input (`delta_<name>` of the control called elevator).
    pub fn elevator(&self) -> String {
        let c = self
            .model
            .lattice
            .controls
            .iter()
            .find(|c| c.name.contains("elev"))
            .expect("the default aircraft has an elevator");
        format!("delta_{}", c.name)
    }
    pub fn vr(&self, name: &str) -> u32 {
        self.model
            .table
            .vr(name)
            .unwrap_or_else(|| panic!("no variable {name}"))
    }
}

/// Build `aircraft` into an FMU (named `tag`), unpack and load it.
pub fn load(aircraft: &Path, tag: &str) -> Fmu {
    // One folder per test binary and FMU, replaced on each run.
    let exe = std::env::current_exe().expect("test executable path");
    let stem = exe
        .file_stem()
        .map_or("test".into(), |s| s.to_string_lossy());
    let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("fmu-{tag}-{stem}"));
    let _ = std::fs::remove_dir_all(&root);
    let file = root.join(format!("{tag}.fmu"));
    let version = uvlm::fmi::FmiVersion::Fmi2;
    let (model, _) = fmu_build::build(aircraft, version, Some(&file), Some(&cdylib()))
        .unwrap_or_else(|e| panic!("fmu-build failed: {e}"));
    let dir = root.join("unpacked");
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&file).unwrap()).unwrap();
    zip.extract(&dir).unwrap();
    let so = dir.join(format!("binaries/linux64/{}.so", model.model_identifier));
    // SAFETY: loading our own library; its initialisers do nothing unusual.
    let lib = unsafe { libloading::Library::new(&so) }.expect("load the FMU binary");
    macro_rules! sym {
        ($name:literal) => {
            // SAFETY: the field types are the FMI 2.0 signatures of these symbols.
            unsafe { *lib.get(concat!($name, "\0").as_bytes()).expect($name) }
        };
    }
    let api = Api {
        instantiate: sym!("fmi2Instantiate"),
        free_instance: sym!("fmi2FreeInstance"),
        set_debug_logging: sym!("fmi2SetDebugLogging"),
        setup_experiment: sym!("fmi2SetupExperiment"),
        enter_initialization_mode: sym!("fmi2EnterInitializationMode"),
        exit_initialization_mode: sym!("fmi2ExitInitializationMode"),
        terminate: sym!("fmi2Terminate"),
        reset: sym!("fmi2Reset"),
        cancel_step: sym!("fmi2CancelStep"),
        get_real: sym!("fmi2GetReal"),
        get_integer: sym!("fmi2GetInteger"),
        get_boolean: sym!("fmi2GetBoolean"),
        get_string: sym!("fmi2GetString"),
        set_real: sym!("fmi2SetReal"),
        set_integer: sym!("fmi2SetInteger"),
        set_boolean: sym!("fmi2SetBoolean"),
        set_string: sym!("fmi2SetString"),
        get_fmu_state: sym!("fmi2GetFMUstate"),
        set_fmu_state: sym!("fmi2SetFMUstate"),
        free_fmu_state: sym!("fmi2FreeFMUstate"),
        serialized_size: sym!("fmi2SerializedFMUstateSize"),
        serialize: sym!("fmi2SerializeFMUstate"),
        deserialize: sym!("fmi2DeSerializeFMUstate"),
        get_directional_derivative: sym!("fmi2GetDirectionalDerivative"),
        set_real_input_derivatives: sym!("fmi2SetRealInputDerivatives"),
        get_real_output_derivatives: sym!("fmi2GetRealOutputDerivatives"),
        do_step: sym!("fmi2DoStep"),
        get_status: sym!("fmi2GetStatus"),
        get_real_status: sym!("fmi2GetRealStatus"),
        get_integer_status: sym!("fmi2GetIntegerStatus"),
        get_boolean_status: sym!("fmi2GetBooleanStatus"),
        get_string_status: sym!("fmi2GetStringStatus"),
        get_types_platform: sym!("fmi2GetTypesPlatform"),
        get_version: sym!("fmi2GetVersion"),
        _lib: lib,
    };
    Fmu {
        model,
        file,
        dir,
        api,
    }
}

/// The default aircraft's FMU, built once per test process.
pub fn transport() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| load(&aircraft(), "transport"))
}

/// One logged message.
#[derive(Debug, Clone)]
pub struct Message {
    pub status: fmi2Status,
    pub category: String,
    pub text: String,
}

/// The logger a master gives the FMU. Declared without the C varargs (Rust cannot
/// define a variadic function); the FMU passes none, and on x86-64 System V a
/// non-variadic callee with the same fixed arguments is called correctly.
unsafe extern "C" fn logger(
    env: fmi2ComponentEnvironment,
    _instance: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
) {
    let sink = &*(env as *const Mutex<Vec<Message>>);
    let s = |p: fmi2String| CStr::from_ptr(p).to_string_lossy().into_owned();
    sink.lock().unwrap().push(Message {
        status,
        category: s(category),
        text: s(message).replace("%%", "%"),
    });
}

pub fn callbacks(sink: &Mutex<Vec<Message>>) -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        // SAFETY: see `logger`.
        logger: Some(unsafe {
            std::mem::transmute::<
                unsafe extern "C" fn(
                    fmi2ComponentEnvironment,
                    fmi2String,
                    fmi2Status,
                    fmi2String,
                    fmi2String,
                ),
                fmi2CallbackLogger,
            >(logger)
        }),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: sink as *const _ as *mut c_void,
    }
}

/// One instance, freed on drop.
pub struct Slave {
    pub fmu: &'static Fmu,
    pub c: fmi2Component,
    pub log: Box<Mutex<Vec<Message>>>,
    _callbacks: Box<fmi2CallbackFunctions>,
}

// The instance is used by one thread at a time (moved, never shared).
unsafe impl Send for Slave {}

impl Slave {
    /// Bytes of a fresh state of this instance, serialised by the FMU (the state is
    /// taken, serialised and freed; every call must return fmi2OK).
    pub fn serialised_state(&self) -> Vec<u8> {
        let api = &self.fmu.api;
        let mut state: fmi2FMUstate = std::ptr::null_mut();
        assert_eq!(unsafe { (api.get_fmu_state)(self.c, &mut state) }, FMI2_OK);
        let mut size = 0usize;
        assert_eq!(
            unsafe { (api.serialized_size)(self.c, state, &mut size) },
            FMI2_OK
        );
        let mut bytes = vec![0 as fmi2Byte; size];
        assert_eq!(
            unsafe { (api.serialize)(self.c, state, bytes.as_mut_ptr(), size) },
            FMI2_OK
        );
        assert_eq!(unsafe { (api.free_fmu_state)(self.c, &mut state) }, FMI2_OK);
        bytes.into_iter().map(|b| b as u8).collect()
    }

    /// fmi2Instantiate with the FMU's GUID and resources; `None` if it failed
    /// (then the log is returned).
    pub fn try_new(
        fmu: &'static Fmu,
        guid: &str,
        resources: Option<&str>,
        fmu_type: fmi2Type,
        logging_on: bool,
    ) -> Result<Slave, Vec<Message>> {
        let log = Box::new(Mutex::new(Vec::new()));
        let callbacks = Box::new(callbacks(&log));
        let name = CString::new("test").unwrap();
        let guid = CString::new(guid).unwrap();
        let resources = resources.map(|r| CString::new(r).unwrap());
        let c = unsafe {
            (fmu.api.instantiate)(
                name.as_ptr(),
                fmu_type,
                guid.as_ptr(),
                resources.as_ref().map_or(std::ptr::null(), |r| r.as_ptr()),
                &*callbacks,
                FMI2_FALSE,
                if logging_on { FMI2_TRUE } else { FMI2_FALSE },
            )
        };
        if c.is_null() {
            return Err(log.into_inner().unwrap());
        }
        Ok(Slave {
            fmu,
            c,
            log,
            _callbacks: callbacks,
        })
    }

    pub fn new(fmu: &'static Fmu) -> Slave {
        Slave::co_simulation(fmu, false)
    }

    /// A co-simulation instance with logging on from fmi2Instantiate.
    pub fn logging(fmu: &'static Fmu) -> Slave {
        Slave::co_simulation(fmu, true)
    }

    fn co_simulation(fmu: &'static Fmu, logging_on: bool) -> Slave {
        Slave::try_new(
            fmu,
            &fmu.model.guid,
            Some(&fmu.resource_uri()),
            FMI2_CO_SIMULATION,
            logging_on,
        )
        .unwrap_or_else(|log| panic!("fmi2Instantiate failed: {log:?}"))
    }

    /// Messages logged since the last call.
    pub fn take_log(&self) -> Vec<Message> {
        std::mem::take(&mut *self.log.lock().unwrap())
    }

    /// Assert that the last calls logged an error message containing `needle`.
    pub fn expect_error(&self, needle: &str) {
        let log = self.take_log();
        assert!(
            log.iter().any(|m| m.status == FMI2_ERROR
                && m.category == "logStatusError"
                && m.text.contains(needle)),
            "expected an error message containing '{needle}', got {log:?}"
        );
    }

    pub fn setup(&self, start: f64) -> fmi2Status {
        unsafe { (self.fmu.api.setup_experiment)(self.c, FMI2_FALSE, 0.0, start, FMI2_FALSE, 0.0) }
    }
    pub fn enter_init(&self) -> fmi2Status {
        unsafe { (self.fmu.api.enter_initialization_mode)(self.c) }
    }
    pub fn exit_init(&self) -> fmi2Status {
        unsafe { (self.fmu.api.exit_initialization_mode)(self.c) }
    }
    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        unsafe { (self.fmu.api.do_step)(self.c, t, h, FMI2_TRUE) }
    }
    pub fn reset(&self) -> fmi2Status {
        unsafe { (self.fmu.api.reset)(self.c) }
    }
    pub fn terminate(&self) -> fmi2Status {
        unsafe { (self.fmu.api.terminate)(self.c) }
    }

    pub fn set_real(&self, names: &[&str], values: &[f64]) -> fmi2Status {
        let vrs: Vec<u32> = names.iter().map(|n| self.fmu.vr(n)).collect();
        unsafe { (self.fmu.api.set_real)(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }
    pub fn set_integer(&self, name: &str, value: i32) -> fmi2Status {
        let vr = self.fmu.vr(name);
        unsafe { (self.fmu.api.set_integer)(self.c, &vr, 1, &value) }
    }
    pub fn set_boolean(&self, name: &str, value: bool) -> fmi2Status {
        let vr = self.fmu.vr(name);
        let v = if value { FMI2_TRUE } else { FMI2_FALSE };
        unsafe { (self.fmu.api.set_boolean)(self.c, &vr, 1, &v) }
    }
    pub fn get_real(&self, names: &[&str]) -> (fmi2Status, Vec<f64>) {
        let vrs: Vec<u32> = names.iter().map(|n| self.fmu.vr(n)).collect();
        let mut out = vec![f64::NAN; vrs.len()];
        let s =
            unsafe { (self.fmu.api.get_real)(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        (s, out)
    }
    pub fn get_integer(&self, name: &str) -> (fmi2Status, i32) {
        let vr = self.fmu.vr(name);
        let mut out = -1;
        let s = unsafe { (self.fmu.api.get_integer)(self.c, &vr, 1, &mut out) };
        (s, out)
    }

    /// All Real outputs and `wake_panels`, in table order, as bit patterns.
    pub fn outputs(&self) -> Vec<u64> {
        let names = output_names();
        let (s, values) = self.get_real(&names);
        assert_eq!(s, FMI2_OK, "{:?}", self.take_log());
        let (s, wake) = self.get_integer("wake_panels");
        assert_eq!(s, FMI2_OK);
        values
            .iter()
            .map(|x| x.to_bits())
            .chain([wake as u64])
            .collect()
    }

    /// instantiate -> setup -> init (with `inputs`) -> exit, asserting success.
    pub fn initialise(&self, inputs: &[(&str, f64)]) {
        assert_eq!(self.setup(0.0), FMI2_OK);
        assert_eq!(self.enter_init(), FMI2_OK);
        for (n, x) in inputs {
            assert_eq!(self.set_real(&[n], &[*x]), FMI2_OK);
        }
        assert_eq!(self.exit_init(), FMI2_OK, "{:?}", self.take_log());
    }
}

impl Drop for Slave {
    fn drop(&mut self) {
        unsafe { (self.fmu.api.free_instance)(self.c) }
    }
}

/// Names of the Real outputs of the table.
pub fn output_names() -> Vec<&'static str> {
    vec![
        "Fx", "Fy", "Fz", "Mx", "My", "Mz", "CL", "CD", "CY", "Cl", "Cm", "Cn", "alpha", "beta",
        "airspeed",
    ]
}

/// Elevator deflection [rad] at step `k` of a doublet: +2 deg, then -2 deg.
pub fn doublet(k: usize) -> f64 {
    match k {
        3..=5 => 2f64.to_radians(),
        6..=8 => -2f64.to_radians(),
        _ => 0.0,
    }
}

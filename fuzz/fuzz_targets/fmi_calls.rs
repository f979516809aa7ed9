//! FMI call sequences driven by the fuzz bytes, in-process on the four-panel aircraft
//! of fuzz/tiny.toml (so that the FMI adapter is instrumented and every call is
//! cheap): any order of the API calls, any value references (also out of range),
//! NaN, infinite, huge, tiny and negative values and steps, null pointers where a
//! caller could pass them, FMU states taken, restored, serialised, corrupted and
//! deserialised. Every call must return a valid fmi2Status (never fmi2Pending), and
//! every Real that a successful fmi2GetReal returns must be finite.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::ffi::CString;
use std::path::PathBuf;
use std::sync::OnceLock;
use uvlm::fmi::exports::*;
use uvlm::fmi::model::AIRCRAFT_MANIFEST;
use uvlm::fmi::types::*;
use uvlm::fmi::Model;

#[path = "../../tests/robust_oracle/mod.rs"]
mod oracle;

struct Setup {
    guid: CString,
    uri: CString,
    n_vars: u32,
    step: f64,
}

fn setup() -> &'static Setup {
    static S: OnceLock<Setup> = OnceLock::new();
    S.get_or_init(|| {
        let dir: PathBuf =
            std::env::temp_dir().join(format!("uvlm-fuzz-fmi-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("tiny.toml"), include_str!("../tiny.toml")).unwrap();
        std::fs::write(dir.join(AIRCRAFT_MANIFEST), "tiny.toml\n").unwrap();
        let model = Model::load(&dir.join("tiny.toml")).unwrap();
        Setup {
            guid: CString::new(model.guid.clone()).unwrap(),
            uri: CString::new(format!("file://{}", dir.display())).unwrap(),
            n_vars: model.table.variables.len() as u32,
            step: model.step_size,
        }
    })
}

fn valid(status: fmi2Status) {
    assert!((FMI2_OK..=FMI2_FATAL).contains(&status), "status {status}");
}

fuzz_target!(|data: &[u8]| {
    let s = setup();
    let mut b = oracle::Bytes(data);
    let name = CString::new("fuzz").unwrap();
    let callbacks = fmi2CallbackFunctions {
        logger: None,
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    };
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            FMI2_CO_SIMULATION,
            s.guid.as_ptr(),
            s.uri.as_ptr(),
            &callbacks,
            0,
            (b.u8() & 1) as i32,
        )
    };
    assert!(!c.is_null());
    let mut states: Vec<fmi2FMUstate> = Vec::new();
    let mut blobs: Vec<Vec<fmi2Byte>> = Vec::new();
    let mut time = 0.0;
    let empty = CString::new("").unwrap();
    for _ in 0..48 {
        if b.0.is_empty() {
            break;
        }
        let vr = if b.u8() % 8 == 0 {
            s.n_vars + b.below(4) as u32
        } else {
            b.below(s.n_vars as usize) as u32
        };
        let status = unsafe {
            match b.u8() % 22 {
                0 => fmi2SetupExperiment(c, 0, 0.0, b.number(0.0), 0, 0.0),
                1 => fmi2EnterInitializationMode(c),
                2 => fmi2ExitInitializationMode(c),
                3 | 4 => {
                    let x = b.number(20.0);
                    let vrs = [vr, b.below(s.n_vars as usize) as u32];
                    let xs = [x, b.number(1.0)];
                    let n = 1 + b.below(2);
                    if b.u8() % 16 == 0 {
                        fmi2SetReal(c, vrs.as_ptr(), n, std::ptr::null())
                    } else {
                        fmi2SetReal(c, vrs.as_ptr(), n, xs.as_ptr())
                    }
                }
                5 => {
                    let v = [0, 1, 2, 3, -1, 1000, i32::MAX, i32::MIN][b.below(8)];
                    fmi2SetInteger(c, &vr, 1, &v)
                }
                6 => fmi2SetBoolean(c, &vr, 1, &(b.below(3) as i32)),
                7 => fmi2SetString(c, &vr, 1, &empty.as_ptr()),
                8 => {
                    let mut out = [0.0f64; 3];
                    let vrs = [vr, b.below(s.n_vars as usize) as u32, 0];
                    let st = fmi2GetReal(c, vrs.as_ptr(), 3, out.as_mut_ptr());
                    if st == FMI2_OK {
                        assert!(out.iter().all(|x| x.is_finite()), "{out:?}");
                    }
                    st
                }
                9 => {
                    let mut i = 0;
                    let mut bl = 0;
                    let mut st: fmi2String = std::ptr::null();
                    valid(fmi2GetInteger(c, &vr, 1, &mut i));
                    valid(fmi2GetBoolean(c, &vr, 1, &mut bl));
                    fmi2GetString(c, &vr, 1, &mut st)
                }
                10..=13 => {
                    let h = match b.u8() % 6 {
                        0 => b.number(s.step),
                        1 => s.step * (1.0 + b.u8() as f64 / 32.0),
                        _ => s.step,
                    };
                    let t = if b.u8() % 16 == 0 {
                        b.number(time)
                    } else {
                        time
                    };
                    let st = fmi2DoStep(c, t, h, 1);
                    if st == FMI2_OK {
                        time = t + h;
                    }
                    st
                }
                14 => {
                    time = 0.0;
                    fmi2Reset(c)
                }
                15 => fmi2Terminate(c),
                16 => {
                    let mut st: fmi2FMUstate = std::ptr::null_mut();
                    let r = fmi2GetFMUstate(c, &mut st);
                    if r == FMI2_OK {
                        states.push(st);
                    }
                    r
                }
                17 if !states.is_empty() => {
                    let r = fmi2SetFMUstate(c, states[b.below(states.len())]);
                    let mut t = 0.0;
                    if r == FMI2_OK
                        && fmi2GetRealStatus(c, FMI2_LAST_SUCCESSFUL_TIME, &mut t) == FMI2_OK
                    {
                        time = t;
                    }
                    r
                }
                18 if !states.is_empty() => {
                    let st = states[b.below(states.len())];
                    let mut size = 0usize;
                    let r = fmi2SerializedFMUstateSize(c, st, &mut size);
                    if r != FMI2_OK {
                        r
                    } else {
                        let mut bytes = vec![0 as fmi2Byte; size];
                        let r = fmi2SerializeFMUstate(c, st, bytes.as_mut_ptr(), size);
                        blobs.push(bytes);
                        r
                    }
                }
                19 if !blobs.is_empty() => {
                    let mut bytes = blobs[b.below(blobs.len())].clone();
                    match b.u8() % 4 {
                        0 if !bytes.is_empty() => {
                            let i = b.below(bytes.len());
                            bytes[i] ^= b.u8() as fmi2Byte;
                        }
                        1 => bytes.truncate(b.below(bytes.len() + 1)),
                        _ => {}
                    }
                    let mut st: fmi2FMUstate = std::ptr::null_mut();
                    let r = fmi2DeSerializeFMUstate(c, bytes.as_ptr(), bytes.len(), &mut st);
                    if r == FMI2_OK {
                        states.push(st);
                    }
                    r
                }
                20 if !states.is_empty() => {
                    let i = b.below(states.len());
                    let mut st = states.swap_remove(i);
                    fmi2FreeFMUstate(c, &mut st)
                }
                _ => {
                    let mut t = 0.0;
                    let mut st = 0;
                    valid(fmi2GetStatus(c, b.below(5) as i32, &mut st));
                    fmi2GetRealStatus(c, b.below(5) as i32, &mut t)
                }
            }
        };
        valid(status);
    }
    unsafe {
        for mut st in states {
            valid(fmi2FreeFMUstate(c, &mut st));
        }
        fmi2FreeInstance(c);
    }
});

//! The FMI 2.0 co-simulation functions (the standard's names), each behind the panic guard, over
//! [`Instance`](crate::instance::Instance).
#![allow(non_snake_case)] // the standard's function names

use std::any::Any;
use std::ffi::{c_char, c_int, c_void, CString};
use std::panic::catch_unwind;

use crate::instance::{
    prepare, slices, text_of, uri_path, with, Callbacks, Instance, Phase, Status, DISCARD, ERROR, OK,
};
use crate::spec::{self, Role};

// ------------------------------------------------------------------------- the FMI 2.0 functions

static TYPES_PLATFORM: &[u8] = b"default\0";
static VERSION: &[u8] = b"2.0\0";

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    TYPES_PLATFORM.as_ptr() as *const c_char
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    VERSION.as_ptr() as *const c_char
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resources: *const c_char,
    functions: *const Callbacks,
    _visible: c_int,
    logging_on: c_int,
) -> *mut c_void {
    catch_unwind(|| {
        let (logger, environment) = match functions.as_ref() {
            Some(f) => (f.logger, f.environment),
            None => (None, std::ptr::null_mut()),
        };
        let inst_name = CString::new(text_of(name)).unwrap_or_default();
        let say = |msg: &str| {
            if let Some(l) = logger {
                let m = CString::new(msg.replace('%', " percent")).unwrap_or_default();
                l(
                    environment,
                    inst_name.as_ptr(),
                    ERROR,
                    c"logStatusError".as_ptr(),
                    m.as_ptr(),
                );
            }
        };
        if fmu_type != 1 {
            say("this FMU is for co-simulation only (fmi2CoSimulation)");
            return std::ptr::null_mut();
        }
        let dir = uri_path(&text_of(resources));
        let path = std::path::Path::new(&dir).join("frictionlab.cfg");
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) => {
                say(&format!("cannot read {}: {e}", path.display()));
                return std::ptr::null_mut();
            }
        };
        let (spec, list, vars, _) = match prepare(&text) {
            Ok(p) => p,
            Err(e) => {
                say(&e);
                return std::ptr::null_mut();
            }
        };
        let want = spec::guid(&text);
        if text_of(guid) != want {
            say(&format!("invalid fmuGUID {:?}: this FMU's is {want}", text_of(guid)));
            return std::ptr::null_mut();
        }
        let mut values = vec![0.0; vars.len()];
        for v in &vars {
            values[v.value_reference as usize] = v.start.unwrap_or(0.0);
        }
        let inst = Box::new(Instance {
            name: inst_name.clone(),
            logger,
            environment,
            logging: logging_on != 0,
            spec,
            vars,
            values,
            list,
            phase: Phase::Instantiated,
            sim: None,
            t: 0.0,
            outputs: Vec::new(),
        });
        Box::into_raw(inst) as *mut c_void
    })
    .unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    if !c.is_null() {
        let _ = catch_unwind(|| drop(Box::from_raw(c as *mut Instance)));
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: *mut c_void,
    on: c_int,
    _n: usize,
    _categories: *const *const c_char,
) -> Status {
    with(c, |i| {
        i.logging = on != 0;
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: *mut c_void,
    _tolerance_defined: c_int,
    _tolerance: f64,
    start: f64,
    _stop_defined: c_int,
    _stop: f64,
) -> Status {
    with(c, |i| {
        if !start.is_finite() {
            return i.fail(&format!("invalid startTime = {start}"));
        }
        i.t = start;
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> Status {
    with(c, |i| {
        if i.phase == Phase::Error {
            return i.fail("the instance is in error: reset it first");
        }
        i.phase = Phase::Initialisation;
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> Status {
    with(c, |i| {
        if i.phase != Phase::Initialisation {
            return i.fail("fmi2ExitInitializationMode outside initialisation mode");
        }
        i.exit_initialisation()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: *mut c_void) -> Status {
    with(c, |i| {
        i.phase = Phase::Terminated;
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: *mut c_void) -> Status {
    with(c, |i| {
        for v in &i.vars {
            i.values[v.value_reference as usize] = v.start.unwrap_or(0.0);
        }
        i.sim = None;
        i.t = 0.0;
        i.phase = Phase::Instantiated;
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(c: *mut c_void, vr: *const u32, n: usize, value: *mut f64) -> Status {
    with(c, |i| {
        let Some((vrs, out)) = slices(vr, n, value) else {
            return i.fail("fmi2GetReal: a null array");
        };
        for (k, &r) in vrs.iter().enumerate() {
            let Some(v) = i.var(r).filter(|v| !v.integer && !v.boolean) else {
                return i.fail(&format!(
                    "invalid value reference {r}: the FMU has no Real variable with it"
                ));
            };
            out[k] = match v.role {
                Role::Output(j) => i.outputs.get(j).copied().unwrap_or(0.0),
                _ => i.values[r as usize],
            };
        }
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(c: *mut c_void, vr: *const u32, n: usize, value: *mut c_int) -> Status {
    with(c, |i| {
        let Some((vrs, out)) = slices(vr, n, value) else {
            return i.fail("fmi2GetInteger: a null array");
        };
        for (k, &r) in vrs.iter().enumerate() {
            match i.var(r) {
                Some(v) if v.integer => out[k] = i.values[r as usize] as c_int,
                _ => {
                    return i.fail(&format!(
                        "invalid value reference {r}: the FMU has no Integer variable with it"
                    ))
                }
            }
        }
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(c: *mut c_void, vr: *const u32, n: usize, value: *mut c_int) -> Status {
    with(c, |i| {
        let Some((vrs, out)) = slices(vr, n, value) else {
            return i.fail("fmi2GetBoolean: a null array");
        };
        for (k, &r) in vrs.iter().enumerate() {
            match i.var(r) {
                Some(v) if v.boolean => out[k] = (i.values[r as usize] != 0.0) as c_int,
                _ => {
                    return i.fail(&format!(
                        "invalid value reference {r}: the FMU has no Boolean variable with it"
                    ))
                }
            }
        }
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: *mut c_void,
    _vr: *const u32,
    n: usize,
    _value: *mut *const c_char,
) -> Status {
    with(c, |i| {
        if n == 0 {
            OK
        } else {
            i.fail("the FMU has no String variables")
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(c: *mut c_void, vr: *const u32, n: usize, value: *const f64) -> Status {
    with(c, |i| {
        let Some((vrs, vals)) = slices(vr, n, value as *mut f64) else {
            return i.fail("fmi2SetReal: a null array");
        };
        for (&r, &v) in vrs.iter().zip(vals.iter()) {
            let s = i.set_real(r, v);
            if s != OK {
                return s;
            }
        }
        if i.phase == Phase::Stepping {
            i.refresh_outputs(); // a plant's friction output reads the applied force
        }
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(c: *mut c_void, vr: *const u32, n: usize, value: *const c_int) -> Status {
    with(c, |i| {
        let Some((vrs, vals)) = slices(vr, n, value as *mut c_int) else {
            return i.fail("fmi2SetInteger: a null array");
        };
        for (&r, &v) in vrs.iter().zip(vals.iter()) {
            let Some(var) = i.var(r).filter(|v| v.integer) else {
                return i.fail(&format!(
                    "invalid value reference {r}: the FMU has no Integer variable with it"
                ));
            };
            let name = var.name.clone();
            if matches!(i.phase, Phase::Stepping | Phase::Terminated) {
                return i.fail(&format!(
                    "invalid {name}: a parameter of fixed variability cannot be set after initialisation"
                ));
            }
            if v < 0 {
                return i.fail(&format!(
                    "invalid {name} = {v}: it must be the index of a choice (>= 0)"
                ));
            }
            i.values[r as usize] = v as f64;
        }
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(c: *mut c_void, vr: *const u32, n: usize, value: *const c_int) -> Status {
    with(c, |i| {
        let Some((vrs, vals)) = slices(vr, n, value as *mut c_int) else {
            return i.fail("fmi2SetBoolean: a null array");
        };
        for (&r, &v) in vrs.iter().zip(vals.iter()) {
            let Some(var) = i.var(r).filter(|v| v.boolean) else {
                return i.fail(&format!(
                    "invalid value reference {r}: the FMU has no Boolean variable with it"
                ));
            };
            let name = var.name.clone();
            if matches!(i.phase, Phase::Stepping | Phase::Terminated) {
                return i.fail(&format!(
                    "invalid {name}: a parameter of fixed variability cannot be set after initialisation"
                ));
            }
            i.values[r as usize] = if v != 0 { 1.0 } else { 0.0 };
        }
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: *mut c_void,
    _vr: *const u32,
    n: usize,
    _value: *const *const c_char,
) -> Status {
    with(c, |i| {
        if n == 0 {
            OK
        } else {
            i.fail("the FMU has no String variables")
        }
    })
}

/// A saved FMU state: the simulation's, the time and every variable's value.
struct Saved {
    sim: Option<Box<dyn Any + Send>>,
    t: f64,
    values: Vec<f64>,
    phase: Phase,
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: *mut c_void, state: *mut *mut c_void) -> Status {
    with(c, |i| {
        if state.is_null() {
            return i.fail("fmi2GetFMUstate: a null pointer");
        }
        let saved = Saved {
            sim: i.sim.as_mut().map(|s| s.save()),
            t: i.t,
            values: i.values.clone(),
            phase: i.phase,
        };
        let old = *state as *mut Saved;
        if !old.is_null() {
            drop(Box::from_raw(old));
        }
        *state = Box::into_raw(Box::new(saved)) as *mut c_void;
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: *mut c_void, state: *mut c_void) -> Status {
    with(c, |i| {
        let Some(saved) = (state as *const Saved).as_ref() else {
            return i.fail("fmi2SetFMUstate: a null state");
        };
        match (&mut i.sim, &saved.sim) {
            (Some(sim), Some(s)) => {
                if let Err(e) = sim.restore(s.as_ref()) {
                    return i.fail(&e.0);
                }
            }
            (_, None) => i.sim = None,
            (None, Some(s)) => {
                // saved while stepping, restored before initialisation: build the simulation first
                i.values = saved.values.clone();
                match i.build_now() {
                    Ok(mut sim) => {
                        if let Err(e) = sim.restore(s.as_ref()) {
                            return i.fail(&e.0);
                        }
                        i.sim = Some(sim);
                    }
                    Err(e) => return i.fail(&e),
                }
            }
        }
        i.t = saved.t;
        i.values = saved.values.clone();
        i.phase = saved.phase;
        i.refresh_outputs();
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: *mut c_void, state: *mut *mut c_void) -> Status {
    with(c, |_| {
        if !state.is_null() && !(*state).is_null() {
            drop(Box::from_raw(*state as *mut Saved));
            *state = std::ptr::null_mut();
        }
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: *mut c_void, _s: *mut c_void, _size: *mut usize) -> Status {
    with(c, |i| {
        i.fail("the FMU does not serialize its state (canSerializeFMUstate is false)")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(c: *mut c_void, _s: *mut c_void, _b: *mut u8, _n: usize) -> Status {
    with(c, |i| {
        i.fail("the FMU does not serialize its state (canSerializeFMUstate is false)")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: *mut c_void,
    _b: *const u8,
    _n: usize,
    _s: *mut *mut c_void,
) -> Status {
    with(c, |i| {
        i.fail("the FMU does not serialize its state (canSerializeFMUstate is false)")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: *mut c_void,
    _u: *const u32,
    _nu: usize,
    _z: *const u32,
    _nz: usize,
    _dv: *const f64,
    _dz: *mut f64,
) -> Status {
    with(c, |i| i.fail("the FMU provides no directional derivatives"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: *mut c_void,
    _vr: *const u32,
    _n: usize,
    _order: *const c_int,
    _v: *const f64,
) -> Status {
    with(c, |i| {
        i.fail("the FMU holds its input over a step (canInterpolateInputs is false)")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: *mut c_void,
    _vr: *const u32,
    _n: usize,
    _order: *const c_int,
    _v: *mut f64,
) -> Status {
    with(c, |i| {
        i.fail("the FMU provides no output derivatives (maxOutputDerivativeOrder is 0)")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(c: *mut c_void, t: f64, h: f64, _no_prior_state: c_int) -> Status {
    with(c, |i| i.do_step(t, h))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: *mut c_void) -> Status {
    with(c, |i| i.fail("fmi2CancelStep: the FMU's steps are synchronous"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: *mut c_void, _kind: c_int, value: *mut Status) -> Status {
    with(c, |i| {
        if !value.is_null() {
            *value = if i.phase == Phase::Error { ERROR } else { OK };
        }
        DISCARD
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: *mut c_void, kind: c_int, value: *mut f64) -> Status {
    with(c, |i| {
        // fmi2LastSuccessfulTime
        if kind == 2 && !value.is_null() {
            *value = i.t;
            return OK;
        }
        DISCARD
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: *mut c_void, _kind: c_int, _value: *mut c_int) -> Status {
    with(c, |_| DISCARD)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: *mut c_void, kind: c_int, value: *mut c_int) -> Status {
    with(c, |i| {
        // fmi2Terminated
        if kind == 3 && !value.is_null() {
            *value = (i.phase == Phase::Terminated) as c_int;
            return OK;
        }
        DISCARD
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(c: *mut c_void, _kind: c_int, _value: *mut *const c_char) -> Status {
    with(c, |_| DISCARD)
}

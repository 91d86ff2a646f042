//! # frictionlab-fmu
//!
//! The friction models of the core's registry as FMI 2.0 co-simulation FMUs (docs/fmi.md): this
//! crate is the FMU's binary, the FMI 2.0 C functions over [`sim`], and the generator of its
//! `modelDescription.xml` ([`spec`]). `frictionlab fmu` (Python) writes the configuration, asks the
//! binary for the description ([`frictionlab_fmu_describe`]) and zips the three.
//!
//! * **An instance's life.** `fmi2Instantiate` reads `resources/frictionlab.cfg` (the exported
//!   model, its elements and start values) and checks the GUID. Parameters are set before
//!   `fmi2ExitInitializationMode`, which builds the model by the core's own constructor: a
//!   constraint between values (Σα = 1, F_S ≥ F_C, z_ba < F_C/σ₀) fails there with `fmi2Error` and
//!   the core's message. A value invalid on its own (not finite, or negative: no parameter of these
//!   models may be; a term may) fails at `fmi2SetReal`. After an error every `fmi2DoStep` returns `fmi2Error`.
//! * **Messages** go to the importer's logger callback, naming the variable and the value; a run
//!   that blows up says when.
//! * **No panic crosses the boundary**: every entry point catches one and returns `fmi2Fatal`.
//! * **No shared state**: everything lives in the instance.
#![allow(clippy::missing_safety_doc)] // the contract is the FMI 2.0 standard's

use std::any::Any;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

pub mod sim;
pub mod spec;

use sim::{build, parameters_of, terms_of, width, GmsOptions, Integration, Shape, Sim, Values};
use spec::{model_description, variables, Kind, Role, Spec, Var};

type Status = c_int;
const OK: Status = 0;
const WARNING: Status = 1;
const DISCARD: Status = 2;
const ERROR: Status = 3;
const FATAL: Status = 4;

/// The importer's logger: `(environment, instance, status, category, message, ...)`.
type Logger = unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct Callbacks {
    logger: Option<Logger>,
    allocate: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    environment: *mut c_void,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    Instantiated,
    Initialisation,
    Stepping,
    Terminated,
    Error,
}

/// An FMU instance.
pub struct Instance {
    name: CString,
    logger: Option<Logger>,
    environment: *mut c_void,
    logging: bool,
    spec: Spec,
    vars: Vec<Var>,
    /// the current value of every variable, by value reference
    values: Vec<f64>,
    list: &'static [Parameter],
    phase: Phase,
    sim: Option<Box<dyn Sim>>,
    t: f64,
    outputs: Vec<f64>,
}

use frictionlab_core::friction::Parameter;

/// A configuration, checked: the spec, the model's parameter list, the variables, the model's shape.
type Prepared = (Spec, &'static [Parameter], Vec<Var>, Shape);

/// A configuration, checked: the model built from its start values, its variables.
fn prepare(text: &str) -> Result<Prepared, String> {
    let spec = Spec::parse(text)?;
    let list = parameters_of(&spec.model).ok_or_else(|| format!("invalid model {:?}", spec.model))?;
    for (name, _) in &spec.params {
        if !list.iter().any(|p| p.name == name) {
            return Err(format!(
                "invalid configuration: the {} model has no parameter {name}",
                spec.model
            ));
        }
    }
    for (name, _) in &spec.terms {
        if !frictionlab_core::friction::TERMS_PARAMETERS
            .iter()
            .any(|p| p.name == name)
        {
            return Err(format!("invalid configuration: there is no term {name}"));
        }
    }
    let values: Vec<Option<Vec<f64>>> = list
        .iter()
        .map(|p| spec.params.iter().find(|(n, _)| n == p.name).map(|(_, v)| v.clone()))
        .collect();
    let terms: Vec<Option<Vec<f64>>> = frictionlab_core::friction::TERMS_PARAMETERS
        .iter()
        .map(|p| spec.terms.iter().find(|(n, _)| n == p.name).map(|(_, v)| v.clone()))
        .collect();
    let terms = terms_of(&terms).map_err(|e| e.0)?;
    let (_, shape) = build(
        &spec.model,
        spec.kind,
        &Values { list, values: &values },
        terms,
        spec.mass_kg,
        Integration {
            step_s: spec.step_s,
            gms: GmsOptions::default(),
        },
        0.0,
    )
    .map_err(|e| e.0)?;
    let vars = variables(&spec, list, &shape.states)?;
    Ok((spec, list, vars, shape))
}

impl Instance {
    fn log(&self, status: Status, category: &str, message: &str) {
        if let Some(logger) = self.logger {
            // the message is the format string of a printf-style logger: no conversion in it
            let text = CString::new(message.replace('%', " percent").replace('\0', " ")).unwrap_or_default();
            let cat = CString::new(category).unwrap_or_default();
            unsafe {
                logger(
                    self.environment,
                    self.name.as_ptr(),
                    status,
                    cat.as_ptr(),
                    text.as_ptr(),
                )
            };
        }
    }
    fn fail(&mut self, message: &str) -> Status {
        self.log(ERROR, "logStatusError", message);
        ERROR
    }
    fn var(&self, vr: u32) -> Option<&Var> {
        self.vars.get(vr as usize).filter(|v| v.value_reference == vr)
    }
    /// The model's parameter values as the variables hold them now.
    fn parameter_values(&self) -> Vec<Option<Vec<f64>>> {
        let mut out: Vec<Option<Vec<f64>>> = vec![None; self.list.len()];
        for v in &self.vars {
            if let Role::Param { param, offset } = v.role {
                let p = &self.list[param];
                let vals = out[param].get_or_insert_with(|| vec![0.0; width(p, self.spec.elements)]);
                vals[offset] = self.values[v.value_reference as usize];
            }
        }
        out
    }
    /// The terms as the variables hold them now (None: the model has none).
    fn term_values(&self) -> Vec<Option<Vec<f64>>> {
        let list = frictionlab_core::friction::TERMS_PARAMETERS;
        let mut out: Vec<Option<Vec<f64>>> = vec![None; list.len()];
        for v in &self.vars {
            if let Role::Term { param, offset } = v.role {
                let vals = out[param].get_or_insert_with(Vec::new);
                if vals.len() <= offset {
                    vals.resize(offset + 1, 0.0);
                }
                vals[offset] = self.values[v.value_reference as usize];
            }
        }
        out
    }
    /// The simulation of the variables' values now, starting at the instance's time.
    fn build_now(&self) -> Result<Box<dyn Sim>, String> {
        let values = self.parameter_values();
        let terms = terms_of(&self.term_values()).map_err(|e| e.0)?;
        let (mass, step) = self.mass_and_step();
        let option = |i: usize| {
            self.vars
                .iter()
                .find(|v| v.role == Role::GmsOption(i))
                .map(|v| self.values[v.value_reference as usize] != 0.0)
        };
        let defaults = GmsOptions::default();
        let gms = GmsOptions {
            stribeck_series: option(0).unwrap_or(defaults.stribeck_series),
            composed_runs: option(1).unwrap_or(defaults.composed_runs),
        };
        build(
            &self.spec.model,
            self.spec.kind,
            &Values {
                list: self.list,
                values: &values,
            },
            terms,
            mass,
            Integration { step_s: step, gms },
            self.t,
        )
        .map(|(sim, _)| sim)
        .map_err(|e| e.0)
    }
    fn mass_and_step(&self) -> (f64, f64) {
        let of = |r: Role| {
            self.vars
                .iter()
                .find(|v| v.role == r)
                .map(|v| self.values[v.value_reference as usize])
        };
        (of(Role::Mass).unwrap_or(1.0), of(Role::Step).unwrap_or(1e-4))
    }
    fn input(&self) -> f64 {
        self.values[0]
    }
    fn refresh_outputs(&mut self) {
        if let Some(sim) = &self.sim {
            let u = self.input();
            sim.outputs(u, &mut self.outputs);
        }
    }
    fn set_real(&mut self, vr: u32, value: f64) -> Status {
        let Some(v) = self.var(vr) else {
            return self.fail(&format!(
                "invalid value reference {vr}: the FMU has no Real variable with it"
            ));
        };
        let (name, role, integer) = (v.name.clone(), v.role, v.integer);
        if integer {
            return self.fail(&format!(
                "invalid {name}: it is an Integer variable, set it with fmi2SetInteger"
            ));
        }
        if role_is_boolean(role) {
            return self.fail(&format!(
                "invalid {name}: it is a Boolean variable, set it with fmi2SetBoolean"
            ));
        }
        match role {
            Role::Output(_) => return self.fail(&format!("invalid {name}: an output cannot be set")),
            Role::Input => {
                if !value.is_finite() {
                    return self.fail(&format!("invalid {name} = {value}: it must be a finite number"));
                }
            }
            Role::Term { .. } => {
                // a term may be negative (an offset, a coefficient); its range is checked with the rest
                if matches!(self.phase, Phase::Stepping | Phase::Terminated) {
                    return self.fail(&format!(
                        "invalid {name}: a parameter of fixed variability cannot be set after initialisation"
                    ));
                }
                if !value.is_finite() {
                    return self.fail(&format!("invalid {name} = {value}: it must be a finite number"));
                }
            }
            _ => {
                if matches!(self.phase, Phase::Stepping | Phase::Terminated) {
                    return self.fail(&format!(
                        "invalid {name}: a parameter of fixed variability cannot be set after initialisation"
                    ));
                }
                if !(value.is_finite() && value >= 0.0) {
                    return self.fail(&format!("invalid {name} = {value}: it must be a finite number >= 0"));
                }
            }
        }
        self.values[vr as usize] = value;
        OK
    }
    fn exit_initialisation(&mut self) -> Status {
        match self.build_now() {
            Ok(sim) => {
                self.sim = Some(sim);
                self.phase = Phase::Stepping;
                self.refresh_outputs();
                OK
            }
            Err(e) => {
                self.phase = Phase::Error;
                self.fail(&e)
            }
        }
    }
    fn do_step(&mut self, t: f64, h: f64) -> Status {
        if self.phase == Phase::Error {
            return self.fail("fmi2DoStep after an error: the instance must be reset or freed");
        }
        if self.phase != Phase::Stepping {
            return self.fail("fmi2DoStep before fmi2ExitInitializationMode");
        }
        if !(h > 0.0 && h.is_finite()) {
            return self.fail(&format!(
                "invalid communicationStepSize = {h}: it must be a finite number > 0"
            ));
        }
        if (t - self.t).abs() > 1e-9 * (1.0 + t.abs()) {
            return self.fail(&format!(
                "invalid currentCommunicationPoint = {t}: the instance is at t = {} (set an FMU state to go back)",
                self.t
            ));
        }
        let u = self.input();
        let sim = self.sim.as_mut().expect("stepping has a simulation");
        match sim.step(self.t, h, u) {
            Ok(()) => {
                self.t += h;
                self.refresh_outputs();
                OK
            }
            Err(e) => {
                self.phase = Phase::Error;
                self.fail(&e.0)
            }
        }
    }
}

fn role_is_boolean(r: Role) -> bool {
    matches!(r, Role::GmsOption(_))
}

/// The configuration's model description, or why the configuration is not one: for the exporter
/// (Python, through ctypes). `out` gets at most `len` bytes, NUL-terminated; returns the bytes the
/// whole text needs (without the NUL), negative when `ok` is 0 (the text is then the error).
#[no_mangle]
pub unsafe extern "C" fn frictionlab_fmu_describe(
    config: *const c_char,
    out: *mut c_char,
    len: usize,
    ok: *mut c_int,
) -> isize {
    catch_unwind(|| {
        let text = CStr::from_ptr(config).to_str().unwrap_or_default();
        let (result, good) = match prepare(text) {
            Ok((spec, _, vars, shape)) => {
                let feedthrough = spec.kind == Kind::Friction || shape.uses_force;
                (model_description(&spec, text, &vars, feedthrough), 1)
            }
            Err(e) => (e, 0),
        };
        *ok = good;
        if !out.is_null() && len > 0 {
            let bytes = result.as_bytes();
            let n = bytes.len().min(len - 1);
            std::ptr::copy_nonoverlapping(bytes.as_ptr() as *const c_char, out, n);
            *out.add(n) = 0;
        }
        result.len() as isize
    })
    .unwrap_or(-1)
}

// ------------------------------------------------------------------------- the FMI 2.0 functions

unsafe fn instance<'a>(c: *mut c_void) -> Option<&'a mut Instance> {
    (c as *mut Instance).as_mut()
}

/// Runs `f` on the instance behind the panic guard; a null instance is an error.
unsafe fn with(c: *mut c_void, f: impl FnOnce(&mut Instance) -> Status) -> Status {
    match instance(c) {
        None => ERROR,
        Some(i) => catch_unwind(AssertUnwindSafe(|| f(i))).unwrap_or(FATAL),
    }
}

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

/// The path of a `file:` URI (`file:///a/b`, `file:/a/b`, `file://localhost/a/b`), `%XX` decoded.
fn uri_path(uri: &str) -> String {
    let rest = uri
        .strip_prefix("file://localhost")
        .or_else(|| uri.strip_prefix("file://"))
        .or_else(|| uri.strip_prefix("file:"))
        .unwrap_or(uri);
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            if let Ok(b) = u8::from_str_radix(&rest[i + 1..i + 3], 16) {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

unsafe fn text_of(s: *const c_char) -> String {
    if s.is_null() {
        String::new()
    } else {
        CStr::from_ptr(s).to_string_lossy().into_owned()
    }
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

unsafe fn slices<'a, T>(vr: *const u32, n: usize, v: *mut T) -> Option<(&'a [u32], &'a mut [T])> {
    if n == 0 {
        return Some((&[], &mut []));
    }
    if vr.is_null() || v.is_null() {
        return None;
    }
    Some((std::slice::from_raw_parts(vr, n), std::slice::from_raw_parts_mut(v, n)))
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

#[allow(dead_code)]
const _: Status = WARNING;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_become_paths() {
        assert_eq!(uri_path("file:///tmp/a%20b/resources"), "/tmp/a b/resources");
        assert_eq!(uri_path("file:/tmp/x"), "/tmp/x");
        assert_eq!(uri_path("file://localhost/tmp/x"), "/tmp/x");
    }

    #[test]
    fn every_model_of_the_registry_prepares() {
        for model in frictionlab_core::friction::parameters::MODEL_KINDS {
            let list = parameters_of(model).unwrap();
            assert!(!list.is_empty(), "{model}");
        }
        let gms =
            "frictionlab-fmu 1\nkind plant\nmodel gms\nelements 2\np c_n_per_s 24\np stribeck 0.2 1.05 1e-3 0.78\n";
        let text = format!("{gms}p stiffness_n_per_m 1e4 5e3\np alpha 0.5 0.5\n");
        let text = text.as_str();
        let (_, _, vars, shape) = prepare(text).unwrap();
        assert_eq!(shape.states, vec!["F_1", "F_2"]);
        let names: Vec<_> = vars.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(
            &names[..8],
            &["u", "x", "v", "friction", "F_1", "F_2", "mass_kg", "step_s"]
        );
        assert!(names.contains(&"stiffness_n_per_m[2]") && names.contains(&"alpha[1]"));
        let bad = format!("{gms}p stiffness_n_per_m 1e4 5e3\np alpha 0.5 0.6\n");
        let err = prepare(&bad).err().unwrap();
        assert!(err.contains("alpha"), "{err}");
    }
}

//! An FMU instance (what `fmi2Instantiate` returns): its model, its variables, its phase, and the
//! helpers every FMI 2.0 function of [`crate::fmi2`] shares (statuses, callbacks, C strings and slices).
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::sim::{build, parameters_of, terms_of, width, GmsOptions, Integration, Shape, Sim, Values};
use crate::spec::{model_description, variables, Kind, Role, Spec, Var};

pub(crate) type Status = c_int;
pub(crate) const OK: Status = 0;
pub(crate) const WARNING: Status = 1;
pub(crate) const DISCARD: Status = 2;
pub(crate) const ERROR: Status = 3;
pub(crate) const FATAL: Status = 4;

/// The importer's logger: `(environment, instance, status, category, message, ...)`.
pub(crate) type Logger = unsafe extern "C" fn(*mut c_void, *const c_char, Status, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct Callbacks {
    pub(crate) logger: Option<Logger>,
    pub(crate) allocate: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub(crate) free: Option<unsafe extern "C" fn(*mut c_void)>,
    pub(crate) step_finished: Option<unsafe extern "C" fn(*mut c_void, Status)>,
    pub(crate) environment: *mut c_void,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Phase {
    Instantiated,
    Initialisation,
    Stepping,
    Terminated,
    Error,
}

/// An FMU instance.
pub struct Instance {
    pub(crate) name: CString,
    pub(crate) logger: Option<Logger>,
    pub(crate) environment: *mut c_void,
    pub(crate) logging: bool,
    pub(crate) spec: Spec,
    pub(crate) vars: Vec<Var>,
    /// the current value of every variable, by value reference
    pub(crate) values: Vec<f64>,
    pub(crate) list: &'static [Parameter],
    pub(crate) phase: Phase,
    pub(crate) sim: Option<Box<dyn Sim>>,
    pub(crate) t: f64,
    pub(crate) outputs: Vec<f64>,
}

use frictionlab_core::friction::Parameter;

/// A configuration, checked: the spec, the model's parameter list, the variables, the model's shape.
pub(crate) type Prepared = (Spec, &'static [Parameter], Vec<Var>, Shape);

/// A configuration, checked: the model built from its start values, its variables.
pub(crate) fn prepare(text: &str) -> Result<Prepared, String> {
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
    pub(crate) fn log(&self, status: Status, category: &str, message: &str) {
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
    pub(crate) fn fail(&mut self, message: &str) -> Status {
        self.log(ERROR, "logStatusError", message);
        ERROR
    }
    pub(crate) fn var(&self, vr: u32) -> Option<&Var> {
        self.vars.get(vr as usize).filter(|v| v.value_reference == vr)
    }
    /// The model's parameter values as the variables hold them now.
    pub(crate) fn parameter_values(&self) -> Vec<Option<Vec<f64>>> {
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
    pub(crate) fn term_values(&self) -> Vec<Option<Vec<f64>>> {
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
    pub(crate) fn build_now(&self) -> Result<Box<dyn Sim>, String> {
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
    pub(crate) fn mass_and_step(&self) -> (f64, f64) {
        let of = |r: Role| {
            self.vars
                .iter()
                .find(|v| v.role == r)
                .map(|v| self.values[v.value_reference as usize])
        };
        (of(Role::Mass).unwrap_or(1.0), of(Role::Step).unwrap_or(1e-4))
    }
    pub(crate) fn input(&self) -> f64 {
        self.values[0]
    }
    pub(crate) fn refresh_outputs(&mut self) {
        if let Some(sim) = &self.sim {
            let u = self.input();
            sim.outputs(u, &mut self.outputs);
        }
    }
    pub(crate) fn set_real(&mut self, vr: u32, value: f64) -> Status {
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
    pub(crate) fn exit_initialisation(&mut self) -> Status {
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
    pub(crate) fn do_step(&mut self, t: f64, h: f64) -> Status {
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

pub(crate) unsafe fn instance<'a>(c: *mut c_void) -> Option<&'a mut Instance> {
    (c as *mut Instance).as_mut()
}

/// Runs `f` on the instance behind the panic guard; a null instance is an error.
pub(crate) unsafe fn with(c: *mut c_void, f: impl FnOnce(&mut Instance) -> Status) -> Status {
    match instance(c) {
        None => ERROR,
        Some(i) => catch_unwind(AssertUnwindSafe(|| f(i))).unwrap_or(FATAL),
    }
}

/// The path of a `file:` URI (`file:///a/b`, `file:/a/b`, `file://localhost/a/b`), `%XX` decoded.
pub(crate) fn uri_path(uri: &str) -> String {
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

pub(crate) unsafe fn text_of(s: *const c_char) -> String {
    if s.is_null() {
        String::new()
    } else {
        CStr::from_ptr(s).to_string_lossy().into_owned()
    }
}

pub(crate) unsafe fn slices<'a, T>(vr: *const u32, n: usize, v: *mut T) -> Option<(&'a [u32], &'a mut [T])> {
    if n == 0 {
        return Some((&[], &mut []));
    }
    if vr.is_null() || v.is_null() {
        return None;
    }
    Some((std::slice::from_raw_parts(vr, n), std::slice::from_raw_parts_mut(v, n)))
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

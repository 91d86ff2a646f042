//! What an exported FMU is: its configuration (written at export into `resources/frictionlab.cfg`),
//! the variables it derives from the model registry's parameter list, and its
//! `modelDescription.xml`, all generated from the same list, so a new model of the registry needs no
//! FMI code.
//!
//! The configuration, one item a line:
//! ```text
//! frictionlab-fmu 1
//! kind plant                    # or friction
//! model gms                     # a kind of the core's model registry
//! elements 4                    # the length of every per-element parameter
//! mass_kg 1                     # plant: the mass
//! step_s 1e-4                   # plant: the integrator's largest step
//! p stiffness_n_per_m 1e4 7e3 5e3 3e3
//! p stribeck 0.2 1.05 9.8e-4 0.78   # a curve: the exponential curve's F_C, F_S, V_S, shape
//! p slip_law 0                  # a choice: its index
//! t offset_n 0.1                # a term around the model (docs/models.md, "Terms")
//! t map_cos_n 0.01 0.002        # the position map's coefficients, one per harmonic
//! ```
//! A parameter without a `p` line is left out of the model (an optional one) and is no variable of
//! the FMU.

use frictionlab_core::friction::{Parameter, ParameterShape};

/// Which FMU: the mass under the friction, or the friction element alone.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Plant,
    Friction,
}

/// An FMU's configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct Spec {
    pub kind: Kind,
    pub model: String,
    pub elements: usize,
    pub mass_kg: f64,
    pub step_s: f64,
    /// `(name, values)` of every parameter given, in the file's order.
    pub params: Vec<(String, Vec<f64>)>,
    /// `(name, values)` of every term given (none: the model without terms).
    pub terms: Vec<(String, Vec<f64>)>,
}

impl Spec {
    /// Reads a configuration; the error names the line.
    pub fn parse(text: &str) -> Result<Spec, String> {
        let mut lines = text
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'));
        if lines.next() != Some("frictionlab-fmu 1") {
            return Err("the configuration does not start with 'frictionlab-fmu 1'".into());
        }
        let (mut kind, mut model, mut elements, mut mass, mut step) = (None, None, 1usize, 1.0, 1e-4);
        let (mut params, mut terms) = (Vec::new(), Vec::new());
        for line in lines {
            let mut w = line.split_whitespace();
            let key = w.next().unwrap_or("");
            let rest: Vec<&str> = w.collect();
            let one = || -> Result<&str, String> {
                match rest.as_slice() {
                    [v] => Ok(v),
                    _ => Err(format!("invalid configuration line {line:?}: expected one value")),
                }
            };
            let number = |s: &str| -> Result<f64, String> {
                s.parse::<f64>()
                    .map_err(|_| format!("invalid configuration line {line:?}: {s:?} is not a number"))
            };
            match key {
                "kind" => {
                    kind = Some(match one()? {
                        "plant" => Kind::Plant,
                        "friction" => Kind::Friction,
                        other => return Err(format!("invalid kind {other:?}: expected plant or friction")),
                    })
                }
                "model" => model = Some(one()?.to_string()),
                "elements" => {
                    elements = one()?
                        .parse()
                        .map_err(|_| format!("invalid configuration line {line:?}"))?
                }
                "mass_kg" => mass = number(one()?)?,
                "step_s" => step = number(one()?)?,
                "p" | "t" => {
                    let (name, vals) = rest
                        .split_first()
                        .ok_or_else(|| format!("invalid configuration line {line:?}: a parameter needs a name"))?;
                    let vals = vals.iter().map(|s| number(s)).collect::<Result<Vec<_>, _>>()?;
                    if key == "p" { &mut params } else { &mut terms }.push((name.to_string(), vals));
                }
                other => return Err(format!("invalid configuration line {line:?}: unknown key {other:?}")),
            }
        }
        Ok(Spec {
            kind: kind.ok_or("the configuration has no kind")?,
            model: model.ok_or("the configuration has no model")?,
            elements,
            mass_kg: mass,
            step_s: step,
            params,
            terms,
        })
    }
}

/// What a variable is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Role {
    /// The held input: the force (plant) or the relative velocity (friction).
    Input,
    /// Output `i` of the simulation's outputs, in their order.
    Output(usize),
    Mass,
    Step,
    /// Value `offset` of the parameter `param` (an index into the model's parameter list).
    Param {
        param: usize,
        offset: usize,
    },
    /// Value `offset` of the term `param` (an index into the terms' parameter list).
    Term {
        param: usize,
        offset: usize,
    },
    /// One of the GMS integrator's options (a Boolean): 0 the Stribeck series, 1 composed runs.
    GmsOption(usize),
}

/// The GMS integrator's options a plant FMU of a GMS model offers, as `simulate` has them.
pub const GMS_OPTIONS: [(&str, &str); 2] = [
    (
        "gms.stribeck_series",
        "take 1/s from a local series where it is as accurate (simulate's default: on)",
    ),
    (
        "gms.composed_runs",
        "run reduced steps with the blocks composed at the end of each run (default: on)",
    ),
];

/// One variable of the FMU.
#[derive(Debug, Clone, PartialEq)]
pub struct Var {
    pub name: String,
    pub value_reference: u32,
    pub integer: bool,
    pub boolean: bool,
    pub role: Role,
    pub unit: String,
    pub description: String,
    pub start: Option<f64>,
}

/// The curve's four values, as the exponential curve holds them.
const CURVE: [(&str, &str); 4] = [
    ("coulomb_n", "N"),
    ("static_n", "N"),
    ("stribeck_velocity_m_per_s", "m/s"),
    ("shape", "1"),
];

/// What the simulation reports besides its states.
pub fn output_names(kind: Kind) -> &'static [(&'static str, &'static str, &'static str)] {
    match kind {
        Kind::Plant => &[
            ("x", "m", "the position"),
            ("v", "m/s", "the velocity"),
            ("friction", "N", "the friction force"),
        ],
        Kind::Friction => &[
            ("friction", "N", "the friction force at the held velocity"),
            ("x", "m", "the relative displacement, the held velocity integrated"),
        ],
    }
}

/// The variables of an FMU of `spec`, whose model has the parameter list `list` and the states
/// `states` (their names): the input, the outputs, the states, then the parameters. Each
/// parameter's start value is the configuration's.
pub fn variables(spec: &Spec, list: &[Parameter], states: &[String]) -> Result<Vec<Var>, String> {
    let mut vars = Vec::new();
    let mut vr = 0u32;
    let mut push = |vars: &mut Vec<Var>, name: String, integer, role, unit: &str, description: &str, start| {
        vars.push(Var {
            boolean: matches!(role, Role::GmsOption(_)),
            name,
            value_reference: vr,
            integer,
            role,
            unit: unit.to_string(),
            description: description.to_string(),
            start,
        });
        vr += 1;
    };
    match spec.kind {
        Kind::Plant => push(
            &mut vars,
            "u".into(),
            false,
            Role::Input,
            "N",
            "the applied force, held over a step",
            Some(0.0),
        ),
        Kind::Friction => push(
            &mut vars,
            "v".into(),
            false,
            Role::Input,
            "m/s",
            "the relative velocity, held over a step",
            Some(0.0),
        ),
    }
    let outs = output_names(spec.kind);
    for (i, (name, unit, d)) in outs.iter().enumerate() {
        push(&mut vars, name.to_string(), false, Role::Output(i), unit, d, None);
    }
    for (i, s) in states.iter().enumerate() {
        let d = format!("the model's internal state {s}");
        push(&mut vars, s.clone(), false, Role::Output(outs.len() + i), "", &d, None);
    }
    if spec.kind == Kind::Plant {
        push(
            &mut vars,
            "mass_kg".into(),
            false,
            Role::Mass,
            "kg",
            "the mass",
            Some(spec.mass_kg),
        );
        push(
            &mut vars,
            "step_s".into(),
            false,
            Role::Step,
            "s",
            "the integrator's largest step inside a communication step",
            Some(spec.step_s),
        );
    }
    if spec.kind == Kind::Plant && spec.model == "gms" {
        for (i, (name, d)) in GMS_OPTIONS.iter().enumerate() {
            push(&mut vars, name.to_string(), false, Role::GmsOption(i), "", d, Some(1.0));
        }
    }
    for (pi, p) in list.iter().enumerate() {
        let Some((_, vals)) = spec.params.iter().find(|(n, _)| n == p.name) else {
            if p.required {
                return Err(format!(
                    "the configuration has no value of {}, which the model requires",
                    p.name
                ));
            }
            continue;
        };
        let want = match p.shape {
            ParameterShape::Scalar | ParameterShape::Choice => 1,
            ParameterShape::PerElement => spec.elements,
            ParameterShape::Curve => 4,
        };
        if vals.len() != want {
            return Err(format!(
                "invalid configuration: {} has {} values, expected {want}",
                p.name,
                vals.len()
            ));
        }
        for (k, &v) in vals.iter().enumerate() {
            let (name, unit) = match p.shape {
                ParameterShape::Scalar => (p.name.to_string(), p.unit),
                ParameterShape::Choice => (p.name.to_string(), ""),
                ParameterShape::PerElement => (format!("{}[{}]", p.name, k + 1), p.unit),
                ParameterShape::Curve => (format!("{}.{}", p.name, CURVE[k].0), CURVE[k].1),
            };
            let integer = p.shape == ParameterShape::Choice;
            let description = if integer {
                format!("{}: {}", p.description, choice_list(p))
            } else {
                p.description.to_string()
            };
            push(
                &mut vars,
                name,
                integer,
                Role::Param { param: pi, offset: k },
                if unit == "1" { "" } else { unit },
                &description,
                Some(v),
            );
        }
    }
    for (pi, p) in frictionlab_core::friction::TERMS_PARAMETERS.iter().enumerate() {
        let Some((_, vals)) = spec.terms.iter().find(|(n, _)| n == p.name) else {
            continue;
        };
        if p.shape != ParameterShape::PerElement && vals.len() != 1 {
            return Err(format!(
                "invalid configuration: the term {} has {} values, expected 1",
                p.name,
                vals.len()
            ));
        }
        for (k, &v) in vals.iter().enumerate() {
            let name = match p.shape {
                ParameterShape::PerElement => format!("terms.{}[{}]", p.name, k + 1),
                _ => format!("terms.{}", p.name),
            };
            let unit = if p.unit == "1" { "" } else { p.unit };
            push(
                &mut vars,
                name,
                false,
                Role::Term { param: pi, offset: k },
                unit,
                p.description,
                Some(v),
            );
        }
    }
    Ok(vars)
}

fn choice_list(p: &Parameter) -> String {
    p.choices
        .iter()
        .enumerate()
        .map(|(i, c)| format!("{i} {c}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// A GUID for the configuration: two FNV-1a hashes of its text, written as a GUID.
pub fn guid(text: &str) -> String {
    let fnv = |seed: u64| {
        text.bytes()
            .fold(seed, |h, b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
    };
    let (a, b) = (fnv(0xcbf2_9ce4_8422_2325), fnv(0x8422_2325_cbf2_9ce4));
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// `modelDescription.xml` of an FMU of `spec` with the variables `vars`; `feedthrough`: whether the
/// friction output depends on the input at the same instant (the friction element's always does; a
/// plant's where the model reads the applied force).
pub fn model_description(spec: &Spec, text: &str, vars: &[Var], feedthrough: bool) -> String {
    let mut units: Vec<&str> = vars.iter().map(|v| v.unit.as_str()).filter(|u| !u.is_empty()).collect();
    units.sort_unstable();
    units.dedup();
    let what = match spec.kind {
        Kind::Plant => "a mass under",
        Kind::Friction => "the friction element of",
    };
    let mut x = String::new();
    x.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!(
        "<fmiModelDescription fmiVersion=\"2.0\" modelName=\"frictionlab_{kind}_{model}\" guid=\"{guid}\" \
         description=\"frictionlab: {what} {model} friction{n}\" generationTool=\"frictionlab {ver}\" \
         variableNamingConvention=\"structured\" numberOfEventIndicators=\"0\">\n",
        kind = if spec.kind == Kind::Plant { "plant" } else { "friction" },
        model = spec.model.replace('-', "_"),
        guid = guid(text),
        n = if vars.iter().any(|v| v.name.ends_with("[1]")) {
            format!(" ({} elements)", spec.elements)
        } else {
            String::new()
        },
        ver = env!("CARGO_PKG_VERSION"),
    ));
    x.push_str(
        "  <CoSimulation modelIdentifier=\"frictionlab_fmu\" canHandleVariableCommunicationStepSize=\"true\" \
         canGetAndSetFMUstate=\"true\" canSerializeFMUstate=\"false\" canNotUseMemoryManagementFunctions=\"true\" \
         providesDirectionalDerivative=\"false\"/>\n",
    );
    if !units.is_empty() {
        x.push_str("  <UnitDefinitions>\n");
        for u in &units {
            x.push_str(&format!("    <Unit name=\"{}\"/>\n", escape(u)));
        }
        x.push_str("  </UnitDefinitions>\n");
    }
    x.push_str(&format!(
        "  <DefaultExperiment startTime=\"0\" stopTime=\"1\" stepSize=\"{}\"/>\n",
        if spec.kind == Kind::Plant { spec.step_s } else { 1e-4 }
    ));
    x.push_str("  <ModelVariables>\n");
    for (i, v) in vars.iter().enumerate() {
        let (causality, variability, initial) = match v.role {
            Role::Input => ("input", "continuous", None),
            Role::Output(_) => ("output", "continuous", None),
            _ => ("parameter", "fixed", Some("exact")),
        };
        x.push_str(&format!(
            "    <!-- {} -->\n    <ScalarVariable name=\"{}\" valueReference=\"{}\" description=\"{}\" causality=\"{causality}\" \
             variability=\"{}\"{}>\n",
            i + 1,
            escape(&v.name),
            v.value_reference,
            escape(&v.description),
            if v.integer || v.boolean { "fixed" } else { variability },
            initial.map(|s| format!(" initial=\"{s}\"")).unwrap_or_default(),
        ));
        let start = v.start.map(|s| {
            format!(
                " start=\"{}\"",
                if v.integer {
                    format!("{}", s as i64)
                } else {
                    format!("{s:?}")
                }
            )
        });
        if v.boolean {
            let on = if v.start.unwrap_or(0.0) != 0.0 { "true" } else { "false" };
            x.push_str(&format!("      <Boolean start=\"{on}\"/>\n"));
        } else if v.integer {
            x.push_str(&format!("      <Integer{}/>\n", start.unwrap_or_default()));
        } else {
            let unit = if v.unit.is_empty() {
                String::new()
            } else {
                format!(" unit=\"{}\"", escape(&v.unit))
            };
            x.push_str(&format!("      <Real{unit}{}/>\n", start.unwrap_or_default()));
        }
        x.push_str("    </ScalarVariable>\n");
    }
    x.push_str("  </ModelVariables>\n  <ModelStructure>\n    <Outputs>\n");
    let input = vars
        .iter()
        .position(|v| v.role == Role::Input)
        .map(|i| i + 1)
        .unwrap_or(1);
    let friction_output = match spec.kind {
        Kind::Plant => 2,
        Kind::Friction => 0,
    };
    let outputs: Vec<(usize, &Var)> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| matches!(v.role, Role::Output(_)))
        .collect();
    for (i, v) in &outputs {
        let deps = if feedthrough && v.role == Role::Output(friction_output) {
            format!("{input}")
        } else {
            String::new()
        };
        x.push_str(&format!(
            "      <Unknown index=\"{}\" dependencies=\"{deps}\"/>\n",
            i + 1
        ));
    }
    x.push_str("    </Outputs>\n    <InitialUnknowns>\n");
    for (i, _) in &outputs {
        x.push_str(&format!("      <Unknown index=\"{}\"/>\n", i + 1));
    }
    x.push_str("    </InitialUnknowns>\n  </ModelStructure>\n</fmiModelDescription>\n");
    x
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_configuration_is_read_and_its_errors_named() {
        let s = Spec::parse("frictionlab-fmu 1\nkind plant\nmodel gms\nelements 2\np alpha 0.5 0.5\nt offset_n -0.1\n")
            .unwrap();
        assert_eq!(s.terms, vec![("offset_n".to_string(), vec![-0.1])]);
        assert_eq!((s.kind, s.model.as_str(), s.elements), (Kind::Plant, "gms", 2));
        assert_eq!(s.params, vec![("alpha".to_string(), vec![0.5, 0.5])]);
        assert!(Spec::parse("kind plant").unwrap_err().contains("frictionlab-fmu 1"));
        assert!(Spec::parse("frictionlab-fmu 1\nkind valve\n")
            .unwrap_err()
            .contains("valve"));
        assert!(Spec::parse("frictionlab-fmu 1\nkind plant\nmodel gms\np alpha x\n")
            .unwrap_err()
            .contains("\"x\" is not a number"));
    }

    #[test]
    fn the_guid_follows_the_text() {
        assert_eq!(guid("a"), guid("a"));
        assert_ne!(guid("a"), guid("b"));
        assert_eq!(guid("a").len(), 38);
    }
}

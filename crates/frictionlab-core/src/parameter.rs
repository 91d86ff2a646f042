//! One parameter of a model, a curve or a controller, with its unit and shape: the list entries every
//! registry is made of. It names nothing above it (no model, no curve), so every module can list its
//! parameters without importing another's.

/// What a parameter of a friction model holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParameterShape {
    /// One number.
    Scalar,
    /// One number per element (block), the element count fixed by the list's length.
    PerElement,
    /// A Stribeck curve (its own parameters: `CURVE_PARAMETERS` in `stribeck`).
    Curve,
    /// One of a few named choices (GMS's slip law).
    Choice,
}

/// One parameter of a friction model, as parameter files, the docs and the simulation tools'
/// variables name it: **the one place its unit is held**.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Parameter {
    /// The parameter files' key.
    pub name: &'static str,
    /// The SI unit ("1": dimensionless; "" for a curve or a choice).
    pub unit: &'static str,
    /// What it is, in a few words, with its symbol.
    pub description: &'static str,
    pub shape: ParameterShape,
    /// Whether a parameter file must give it (GMS's are all optional: the paper's values).
    pub required: bool,
    /// A choice's names, in the order a C caller numbers them (empty for the other shapes).
    pub choices: &'static [&'static str],
}

impl Parameter {
    /// A required scalar.
    pub const fn scalar(name: &'static str, unit: &'static str, description: &'static str) -> Self {
        Self {
            name,
            unit,
            description,
            shape: ParameterShape::Scalar,
            required: true,
            choices: &[],
        }
    }
    /// The same parameter, optional in a parameter file.
    pub const fn optional(self) -> Self {
        Self {
            required: false,
            ..self
        }
    }
    /// The same parameter, one value per element.
    pub const fn per_element(self) -> Self {
        Self {
            shape: ParameterShape::PerElement,
            ..self
        }
    }
    /// The model's Stribeck curve (required).
    pub const fn curve(description: &'static str) -> Self {
        Self {
            name: "stribeck",
            unit: "",
            description,
            shape: ParameterShape::Curve,
            required: true,
            choices: &[],
        }
    }
    /// An optional choice among `choices` (the first is the default).
    pub const fn choice(name: &'static str, description: &'static str, choices: &'static [&'static str]) -> Self {
        Self {
            name,
            unit: "",
            description,
            shape: ParameterShape::Choice,
            required: false,
            choices,
        }
    }
}

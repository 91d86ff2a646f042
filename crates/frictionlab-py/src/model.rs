//! The friction models the binding knows — the core's registry,
//! [`for_each_model!`](frictionlab_core::for_each_model) — and their
//! Python classes. Everything per model in the binding (the enums of a model, a plant, a
//! model-based compensator over it; the `with_*!` dispatch; the parameter files' kind names; the
//! constructor, [`Friction::of_kind`], over the core's [`FromParameters`]) is generated from that
//! one list: a new model needs nothing here.

use frictionlab_core::control::{AdaptiveModel, AdaptiveModelParams, ModelBased, ModelBasedParams};
use frictionlab_core::error::ParamError;
use frictionlab_core::friction::{
    FromParameters, Parameter, ParameterShape, ParameterSource, Parameters, WithTerms,
};
use frictionlab_core::stribeck::{ExponentialStribeck, PolynomialStribeck, Stribeck, StribeckCurve};
use frictionlab_sim::Plant;
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::vec1;
use crate::error::{param, Failed, InputError};

/// The storages the registry's types are written over (`for_each_model!`'s `E` and `C`): what a
/// parameter file gives, on the heap.
pub(crate) type E = Vec<f64>;
pub(crate) type C = Stribeck<Vec<f64>>;

/// `T` itself: the wrapper of [`Model`], whose variants hold the bare models.
pub type Bare<T> = T;

/// `by_model!{(Name, Wrapper, "doc")}`: an enum with one `Wrapper<Model>` variant per model.
macro_rules! by_model {
    (($name:ident, $wrap:ident, $doc:literal) $($v:ident $vt:ident $k:literal {$t:ty} <$($g:ident),*> $i:ident,)*) => {
        #[doc = $doc]
        #[derive(Debug, Clone)]
        pub enum $name {
            $($v($wrap<$t>), $vt($wrap<WithTerms<$t, frictionlab_sim::MapStore>>),)*
        }
    };
}
frictionlab_core::for_each_model!(by_model!(Model, Bare, "A validated friction model of any kind."));
frictionlab_core::for_each_model!(by_model!(AnyPlant, Plant, "A plant under any friction model."));
frictionlab_core::for_each_model!(by_model!(
    AnyModelBased,
    ModelBased,
    "The model-based compensator over any friction model."
));
frictionlab_core::for_each_model!(by_model!(
    AnyAdaptiveModel,
    AdaptiveModel,
    "The adaptive model-based compensator over any friction model."
));

/// `match_model!{(Enum, value, m => body)}`: `body` with `m` bound to the variant's content.
macro_rules! match_model {
    (($enum:ident, $x:expr, $m:ident => $body:expr) $($v:ident $vt:ident $k:literal {$t:ty} <$($g:ident),*> $i:ident,)*) => {
        match $x {
            $($crate::model::$enum::$v($m) => $body, $crate::model::$enum::$vt($m) => $body,)*
        }
    };
}
/// `map_model!{(From => To, value, m => body)}`: the same variant of `To`, holding `body`.
macro_rules! map_model {
    (($from:ident => $to:ident, $x:expr, $m:ident => $body:expr) $($v:ident $vt:ident $k:literal {$t:ty} <$($g:ident),*> $i:ident,)*) => {
        match $x {
            $(
                $crate::model::$from::$v($m) => $crate::model::$to::$v($body),
                $crate::model::$from::$vt($m) => $crate::model::$to::$vt($body),
            )*
        }
    };
}

/// `with_model!(model, m => body)`: `body` with `m` bound to the concrete model.
macro_rules! with_model {
    ($x:expr, $m:ident => $body:expr) => {
        frictionlab_core::for_each_model!(match_model!(Model, $x, $m => $body))
    };
}
/// `with_plant!(plant, p => body)`: `body` with `p` bound to the concrete `Plant<F>`.
macro_rules! with_plant {
    ($x:expr, $p:ident => $body:expr) => {
        frictionlab_core::for_each_model!(match_model!(AnyPlant, $x, $p => $body))
    };
}
/// `with_model_based!(c, m => body)`: `body` with `m` bound to the concrete `ModelBased<F>`.
macro_rules! with_model_based {
    ($x:expr, $m:ident => $body:expr) => {
        frictionlab_core::for_each_model!(match_model!(AnyModelBased, $x, $m => $body))
    };
}
/// `with_adaptive_model!(c, m => body)`: `body` with `m` bound to the concrete `AdaptiveModel<F>`.
macro_rules! with_adaptive_model {
    ($x:expr, $m:ident => $body:expr) => {
        frictionlab_core::for_each_model!(match_model!(AnyAdaptiveModel, $x, $m => $body))
    };
}
pub(crate) use {match_model, with_adaptive_model, with_model, with_model_based, with_plant};

/// A model type's name in the parameter files.
pub trait Kind {
    const KIND: &'static str;
}
macro_rules! kinds {
    (() $($v:ident $vt:ident $k:literal {$t:ty} <$($g:ident),*> $i:ident,)*) => {
        $(impl Kind for $t {
            const KIND: &'static str = $k;
        })*
        /// Every model's kind, in the registry's order.
        pub const KINDS: &[&str] = &[$($k),*];
    };
}
frictionlab_core::for_each_model!(kinds!());

/// A parameter list as Python reads it: `(name, unit, description, shape, required, choices)` each.
pub(crate) type ParameterRows = Vec<(
    &'static str,
    &'static str,
    &'static str,
    &'static str,
    bool,
    Vec<&'static str>,
)>;

pub(crate) fn rows_of(ps: &[Parameter]) -> ParameterRows {
    ps.iter()
        .map(|p| {
            let shape = match p.shape {
                ParameterShape::Scalar => "scalar",
                ParameterShape::PerElement => "per-element",
                ParameterShape::Curve => "curve",
                ParameterShape::Choice => "choice",
            };
            (p.name, p.unit, p.description, shape, p.required, p.choices.to_vec())
        })
        .collect()
}

macro_rules! parameter_table {
    (() $($v:ident $vt:ident $k:literal {$t:ty} <$($g:ident),*> $i:ident,)*) => {
        /// Every model's parameters (the core's lists, with their units), by kind, in the registry's order.
        #[pyfunction]
        pub fn model_parameters() -> Vec<(&'static str, ParameterRows)> {
            vec![$(($k, rows_of(<$t as Parameters>::PARAMETERS)),)*]
        }
    };
}
frictionlab_core::for_each_model!(parameter_table!());

/// The exponential Stribeck curve's parameters, with their units.
#[pyfunction]
pub fn curve_parameters() -> ParameterRows {
    rows_of(frictionlab_core::stribeck::CURVE_PARAMETERS)
}

impl<F: Kind, M> Kind for WithTerms<F, M> {
    const KIND: &'static str = F::KIND;
}

/// The terms' parameters, with their units (a `[friction.terms]` table).
#[pyfunction]
pub fn terms_parameters() -> ParameterRows {
    rows_of(frictionlab_core::friction::TERMS_PARAMETERS)
}

fn kind_of<F: Kind>(_: &F) -> &'static str {
    F::KIND
}

impl Model {
    /// The parameter files' name of the model.
    pub fn kind(&self) -> &'static str {
        with_model!(self, m => kind_of(m))
    }
    /// The plant of mass `mass_kg` under this model.
    #[allow(clippy::clone_on_copy)] // the registry's models are Clone, some also Copy
    pub fn plant(&self, mass_kg: f64) -> Result<AnyPlant, ParamError> {
        Ok(frictionlab_core::for_each_model!(
            map_model!(Model => AnyPlant, self, m => Plant::new(mass_kg, m.clone())?)
        ))
    }
}

impl AnyModelBased {
    #[allow(clippy::clone_on_copy)]
    pub fn new(model: &Model, p: ModelBasedParams) -> Result<Self, ParamError> {
        Ok(frictionlab_core::for_each_model!(
            map_model!(Model => AnyModelBased, model, m => ModelBased::new(m.clone(), p)?)
        ))
    }
}

impl AnyAdaptiveModel {
    #[allow(clippy::clone_on_copy)]
    pub fn new(model: &Model, p: AdaptiveModelParams) -> Result<Self, ParamError> {
        Ok(frictionlab_core::for_each_model!(
            map_model!(Model => AnyAdaptiveModel, model, m => AdaptiveModel::new(m.clone(), p)?)
        ))
    }
}

/// A validated Stribeck curve (immutable): eq. (5)'s exponential or eq. (12)'s polynomial.
#[pyclass(frozen, name = "StribeckCurve", module = "frictionlab._core")]
pub struct PyStribeck {
    inner: Stribeck<Vec<f64>>,
}

#[pymethods]
impl PyStribeck {
    #[staticmethod]
    fn exponential(coulomb_n: f64, static_n: f64, stribeck_velocity_m_per_s: f64, shape: f64) -> PyResult<Self> {
        let c = ExponentialStribeck::new(coulomb_n, static_n, stribeck_velocity_m_per_s, shape).map_err(param)?;
        Ok(Self {
            inner: Stribeck::Exponential(c),
        })
    }

    #[staticmethod]
    #[pyo3(signature = (coefficients, speed_limits_m_per_s = None))]
    fn polynomial(coefficients: Vec<f64>, speed_limits_m_per_s: Option<(f64, f64)>) -> PyResult<Self> {
        let c = PolynomialStribeck::new(coefficients, speed_limits_m_per_s).map_err(param)?;
        Ok(Self {
            inner: Stribeck::Polynomial(c),
        })
    }

    /// s(|v|) at each speed.
    fn eval<'py>(
        &self,
        py: Python<'py>,
        speed_m_per_s: PyReadonlyArray1<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let c = &self.inner;
        Ok(vec1(
            py,
            speed_m_per_s.as_slice()?.iter().map(|&v| c.eval(v.abs())).collect(),
        ))
    }
}

/// A validated friction model of any kind (immutable): GMS by the constructor, the others by
/// their static methods.
#[pyclass(frozen, module = "frictionlab._core")]
pub struct Friction {
    pub(crate) inner: Model,
}

/// A parameter file's table as the core's models (and parameterised controllers) read it: a dict of
/// the Python classes' fields, a curve as its `StribeckCurve` handle, a choice as its name, `None`
/// or a left-out key as absent. `what` and `kind` name it in messages (`model "lugre"`).
pub(crate) struct DictSource<'a, 'py> {
    pub(crate) what: &'static str,
    pub(crate) kind: &'static str,
    pub(crate) values: &'a Bound<'py, PyDict>,
}

impl DictSource<'_, '_> {
    fn get(&self, p: &Parameter) -> PyResult<Option<Bound<'_, PyAny>>> {
        Ok(self.values.get_item(p.name)?.filter(|v| !v.is_none()))
    }
    fn typed<T>(&self, p: &Parameter, r: PyResult<T>, expected: &str) -> PyResult<T> {
        r.map_err(|_| {
            PyTypeError::new_err(format!(
                "invalid {}: expected {expected} ({} {:?})",
                p.name, self.what, self.kind
            ))
        })
    }
}

impl ParameterSource for DictSource<'_, '_> {
    type Elements = E;
    type Curve = C;
    type Error = Failed;
    fn scalar(&self, p: &Parameter) -> Result<Option<f64>, Failed> {
        Ok(self
            .get(p)?
            .map(|v| self.typed(p, v.extract(), "a number"))
            .transpose()?)
    }
    fn elements(&self, p: &Parameter) -> Result<Option<E>, Failed> {
        Ok(self
            .get(p)?
            .map(|v| self.typed(p, v.extract(), "a list of numbers"))
            .transpose()?)
    }
    fn curve(&self, p: &Parameter) -> Result<Option<C>, Failed> {
        let curve = |v: Bound<'_, PyAny>| -> PyResult<C> { Ok(v.extract::<PyRef<PyStribeck>>()?.inner.clone()) };
        Ok(self
            .get(p)?
            .map(|v| self.typed(p, curve(v), "a StribeckCurve"))
            .transpose()?)
    }
    fn choice(&self, p: &Parameter) -> Result<Option<usize>, Failed> {
        let Some(v) = self.get(p)? else { return Ok(None) };
        let name: String = self.typed(p, v.extract(), "a string")?;
        match p.choices.iter().position(|c| *c == name) {
            Some(i) => Ok(Some(i)),
            None => Err(Failed(InputError::new_err(format!(
                "invalid {} = {name:?}: expected one of {:?}",
                p.name, p.choices
            )))),
        }
    }
    fn missing(&self, p: &Parameter) -> Failed {
        Failed(InputError::new_err(format!(
            "invalid {} {:?}: {} is required",
            self.what, self.kind, p.name
        )))
    }
}

/// A model of the registry built from a dict by the core's [`FromParameters`]: every key one of
/// the kind's parameters.
fn of_kind(kind: &str, values: &Bound<'_, PyDict>) -> PyResult<Model> {
    macro_rules! build {
        (() $($v:ident $vt:ident $k:literal {$t:ty} <$($g:ident),*> $i:ident,)*) => {
            match kind {
                $($k => {
                    let ps = <$t as Parameters>::PARAMETERS;
                    check_keys("model", $k, ps, values)?;
                    let src = DictSource { what: "model", kind: $k, values };
                    Model::$v(<$t as FromParameters<DictSource>>::from_parameters(&src)?)
                })*
                other => Err(InputError::new_err(format!(
                    "invalid model = {other:?}: expected one of {KINDS:?}"
                )))?,
            }
        };
    }
    Ok(frictionlab_core::for_each_model!(build!()))
}

/// Every key of `values` one of `ps`' names.
pub(crate) fn check_keys(what: &str, kind: &str, ps: &[Parameter], values: &Bound<'_, PyDict>) -> PyResult<()> {
    for key in values.keys() {
        let key: String = key.extract()?;
        if !ps.iter().any(|p| p.name == key) {
            let names: Vec<_> = ps.iter().map(|p| p.name).collect();
            return Err(InputError::new_err(format!(
                "invalid parameter {key:?} for {what} {kind:?}: expected one of {names:?}"
            )));
        }
    }
    Ok(())
}

#[pymethods]
impl Friction {
    /// The model of kind `kind` (the parameter files' name) from `parameters`: the core's list of
    /// the kind's parameters, by name (`model_parameters()`); a curve as a `StribeckCurve`.
    #[staticmethod]
    fn of_kind(kind: &str, parameters: &Bound<'_, PyDict>) -> PyResult<Self> {
        Ok(Self {
            inner: of_kind(kind, parameters)?,
        })
    }

    /// This model with terms around it (all zero: none); a map is harmonics (`map_cos_n`, `map_sin_n`:
    /// as many of each, any order) or a periodic table (`map_table_n`, K ≥ 3 points), not both.
    #[pyo3(signature = (*, offset_n = 0.0, viscous_asymmetry_n_s_per_m = 0.0, map_period_m = 0.0, map_cos_n = Vec::new(), map_sin_n = Vec::new(), map_table_n = Vec::new(), drift_amplitude = 0.0, drift_time_constant_s = 0.0, drift_rate_per_s = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn with_terms(
        &self,
        offset_n: f64,
        viscous_asymmetry_n_s_per_m: f64,
        map_period_m: f64,
        map_cos_n: Vec<f64>,
        map_sin_n: Vec<f64>,
        map_table_n: Vec<f64>,
        drift_amplitude: f64,
        drift_time_constant_s: f64,
        drift_rate_per_s: f64,
    ) -> PyResult<Self> {
        let scalars = frictionlab_sim::TermScalars {
            offset_n,
            viscous_asymmetry_n_s_per_m,
            map_period_m,
            drift_amplitude,
            drift_time_constant_s,
            drift_rate_per_s,
        };
        let terms = frictionlab_sim::host_terms(scalars, &map_cos_n, &map_sin_n, &map_table_n).map_err(param)?;
        macro_rules! wrap {
            (() $($v:ident $vt:ident $k:literal {$t:ty} <$($g:ident),*> $i:ident,)*) => {
                match &self.inner {
                    $(
                        Model::$v(m) => Model::$vt(WithTerms::new(m.clone(), terms).map_err(param)?),
                        Model::$vt(m) => Model::$vt(WithTerms::new(m.model().clone(), terms).map_err(param)?),
                    )*
                }
            };
        }
        #[allow(clippy::clone_on_copy)]
        let inner = frictionlab_core::for_each_model!(wrap!());
        Ok(Self { inner })
    }
}

/// A validated plant: mass plus friction (immutable).
#[pyclass(frozen, module = "frictionlab._core")]
pub struct PlantModel {
    pub(crate) inner: AnyPlant,
}

#[pymethods]
impl PlantModel {
    /// `payload`: `(time_s, added_mass_kg)`, the mass's change during a run.
    #[new]
    #[pyo3(signature = (mass_kg, friction, payload = None))]
    fn new(mass_kg: f64, friction: &Friction, payload: Option<(f64, f64)>) -> PyResult<Self> {
        let plant = friction.inner.plant(mass_kg).map_err(param)?;
        Ok(Self {
            inner: match payload {
                None => plant,
                Some((t, dm)) => frictionlab_core::for_each_model!(
                    map_model!(AnyPlant => AnyPlant, plant, p => p.with_payload(t, dm).map_err(param)?)
                ),
            },
        })
    }
}

//! The friction models the binding knows — one registry, [`for_each_model!`] — and their Python
//! classes. Everything per model in the binding (the enums of a model, a plant, a model-based
//! compensator over it; the `with_*!` dispatch; the parameter files' kind names) is generated from
//! that one list: a new model is one line there and its constructor below.

use frictionlab_core::control::{ModelBased, ModelBasedParams};
use frictionlab_core::error::ParamError;
use frictionlab_core::friction::{
    Dahl, ElastoPlastic, LuGre, MaxwellSlip, Parameter, ParameterShape, Parameters, Static, Terms, WithTerms,
    MAX_HARMONICS,
};
use frictionlab_core::stribeck::{ExponentialStribeck, PolynomialStribeck, Stribeck, StribeckCurve};
use frictionlab_sim::{GmsModel, Plant};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;

use crate::convert::{self, vec1};
use crate::error::param;

pub type LuGreModel = LuGre<Stribeck<Vec<f64>>>;
pub type ElastoPlasticModel = ElastoPlastic<Stribeck<Vec<f64>>>;
pub type MaxwellSlipModel = MaxwellSlip<Vec<f64>>;
pub type StaticModel = Static<Stribeck<Vec<f64>>>;

/// **The model registry**: every friction model, one line each, `Variant VariantWithTerms Type
/// "kind"` (the kind is the parameter files' `model = ...`; the second variant holds the model with
/// [`Terms`] around it). `for_each_model!(cb!(args))` calls `cb!{(args) list}`.
macro_rules! for_each_model {
    ($cb:ident!($($args:tt)*)) => {
        $cb! { ($($args)*)
            Gms GmsTerms GmsModel "gms",
            LuGre LuGreTerms LuGreModel "lugre",
            Dahl DahlTerms Dahl "dahl",
            ElastoPlastic ElastoPlasticTerms ElastoPlasticModel "elasto-plastic",
            MaxwellSlip MaxwellSlipTerms MaxwellSlipModel "maxwell-slip",
            Static StaticTerms StaticModel "static",
        }
    };
}

/// `T` itself: the wrapper of [`Model`], whose variants hold the bare models.
pub type Bare<T> = T;

/// `by_model!{(Name, Wrapper, "doc")}`: an enum with one `Wrapper<Model>` variant per model.
macro_rules! by_model {
    (($name:ident, $wrap:ident, $doc:literal) $($v:ident $vt:ident $t:ident $k:literal,)*) => {
        #[doc = $doc]
        #[derive(Debug, Clone)]
        pub enum $name {
            $($v($wrap<$t>), $vt($wrap<WithTerms<$t>>),)*
        }
    };
}
for_each_model!(by_model!(Model, Bare, "A validated friction model of any kind."));
for_each_model!(by_model!(AnyPlant, Plant, "A plant under any friction model."));
for_each_model!(by_model!(
    AnyModelBased,
    ModelBased,
    "The model-based compensator over any friction model."
));

/// `match_model!{(Enum, value, m => body)}`: `body` with `m` bound to the variant's content.
macro_rules! match_model {
    (($enum:ident, $x:expr, $m:ident => $body:expr) $($v:ident $vt:ident $t:ident $k:literal,)*) => {
        match $x {
            $($crate::model::$enum::$v($m) => $body, $crate::model::$enum::$vt($m) => $body,)*
        }
    };
}
/// `map_model!{(From => To, value, m => body)}`: the same variant of `To`, holding `body`.
macro_rules! map_model {
    (($from:ident => $to:ident, $x:expr, $m:ident => $body:expr) $($v:ident $vt:ident $t:ident $k:literal,)*) => {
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
        for_each_model!(match_model!(Model, $x, $m => $body))
    };
}
/// `with_plant!(plant, p => body)`: `body` with `p` bound to the concrete `Plant<F>`.
macro_rules! with_plant {
    ($x:expr, $p:ident => $body:expr) => {
        for_each_model!(match_model!(AnyPlant, $x, $p => $body))
    };
}
/// `with_model_based!(c, m => body)`: `body` with `m` bound to the concrete `ModelBased<F>`.
macro_rules! with_model_based {
    ($x:expr, $m:ident => $body:expr) => {
        for_each_model!(match_model!(AnyModelBased, $x, $m => $body))
    };
}
pub(crate) use {for_each_model, match_model, with_model, with_model_based, with_plant};

/// A model type's name in the parameter files.
pub trait Kind {
    const KIND: &'static str;
}
macro_rules! kinds {
    (() $($v:ident $vt:ident $t:ident $k:literal,)*) => {
        $(impl Kind for $t {
            const KIND: &'static str = $k;
        })*
        /// Every model's kind, in the registry's order.
        pub const KINDS: &[&str] = &[$($k),*];
    };
}
for_each_model!(kinds!());

/// A parameter list as Python reads it: `(name, unit, description, shape, required)` each.
type ParameterRows = Vec<(&'static str, &'static str, &'static str, &'static str, bool)>;

fn rows_of(ps: &[Parameter]) -> ParameterRows {
    ps.iter()
        .map(|p| {
            let shape = match p.shape {
                ParameterShape::Scalar => "scalar",
                ParameterShape::PerElement => "per-element",
                ParameterShape::Curve => "curve",
                ParameterShape::Choice => "choice",
            };
            (p.name, p.unit, p.description, shape, p.required)
        })
        .collect()
}

macro_rules! parameter_table {
    (() $($v:ident $vt:ident $t:ident $k:literal,)*) => {
        /// Every model's parameters (the core's lists, with their units), by kind, in the registry's order.
        #[pyfunction]
        pub fn model_parameters() -> Vec<(&'static str, ParameterRows)> {
            vec![$(($k, rows_of(<$t as Parameters>::PARAMETERS)),)*]
        }
    };
}
for_each_model!(parameter_table!());

/// The exponential Stribeck curve's parameters, with their units.
#[pyfunction]
pub fn curve_parameters() -> ParameterRows {
    rows_of(frictionlab_core::stribeck::CURVE_PARAMETERS)
}

impl<F: Kind> Kind for WithTerms<F> {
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
        Ok(for_each_model!(
            map_model!(Model => AnyPlant, self, m => Plant::new(mass_kg, m.clone())?)
        ))
    }
}

impl AnyModelBased {
    #[allow(clippy::clone_on_copy)]
    pub fn new(model: &Model, p: ModelBasedParams) -> Result<Self, ParamError> {
        Ok(for_each_model!(
            map_model!(Model => AnyModelBased, model, m => ModelBased::new(m.clone(), p)?)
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

#[pymethods]
impl Friction {
    #[new]
    #[pyo3(signature = (stiffness_n_per_m, alpha, c_n_per_s, stribeck, viscous_n_s_per_m = 0.0, slip_law = "paper"))]
    fn new(
        stiffness_n_per_m: Vec<f64>,
        alpha: Vec<f64>,
        c_n_per_s: f64,
        stribeck: &PyStribeck,
        viscous_n_s_per_m: f64,
        slip_law: &str,
    ) -> PyResult<Self> {
        Ok(Self {
            inner: Model::Gms(convert::gms(
                stiffness_n_per_m,
                alpha,
                c_n_per_s,
                stribeck.inner.clone(),
                viscous_n_s_per_m,
                slip_law,
            )?),
        })
    }

    /// LuGre (Canudas de Wit et al. 1995), with Åström & Canudas de Wit's σ₁(v) if `v_d` is given.
    #[staticmethod]
    #[pyo3(signature = (sigma0_n_per_m, sigma1_n_s_per_m, viscous_n_s_per_m, stribeck, micro_damping_velocity_m_per_s = None))]
    fn lugre(
        sigma0_n_per_m: f64,
        sigma1_n_s_per_m: f64,
        viscous_n_s_per_m: f64,
        stribeck: &PyStribeck,
        micro_damping_velocity_m_per_s: Option<f64>,
    ) -> PyResult<Self> {
        let mut m = LuGre::new(
            sigma0_n_per_m,
            sigma1_n_s_per_m,
            viscous_n_s_per_m,
            stribeck.inner.clone(),
        )
        .map_err(param)?;
        if let Some(vd) = micro_damping_velocity_m_per_s {
            m = m.with_micro_damping_velocity(vd).map_err(param)?;
        }
        Ok(Self { inner: Model::LuGre(m) })
    }

    /// Dahl (1968), bristle form.
    #[staticmethod]
    fn dahl(sigma0_n_per_m: f64, coulomb_n: f64, viscous_n_s_per_m: f64) -> PyResult<Self> {
        Ok(Self {
            inner: Model::Dahl(Dahl::new(sigma0_n_per_m, coulomb_n, viscous_n_s_per_m).map_err(param)?),
        })
    }

    /// Elasto-plastic (Dupont et al. 2002).
    #[staticmethod]
    fn elasto_plastic(
        sigma0_n_per_m: f64,
        sigma1_n_s_per_m: f64,
        viscous_n_s_per_m: f64,
        breakaway_deflection_m: f64,
        stribeck: &PyStribeck,
    ) -> PyResult<Self> {
        let m = ElastoPlastic::new(
            sigma0_n_per_m,
            sigma1_n_s_per_m,
            viscous_n_s_per_m,
            breakaway_deflection_m,
            stribeck.inner.clone(),
        )
        .map_err(param)?;
        Ok(Self {
            inner: Model::ElastoPlastic(m),
        })
    }

    /// Maxwell-slip (Lampaert et al. 2003): elasto-slide elements with constant thresholds.
    #[staticmethod]
    fn maxwell_slip(stiffness_n_per_m: Vec<f64>, thresholds_n: Vec<f64>, viscous_n_s_per_m: f64) -> PyResult<Self> {
        Ok(Self {
            inner: Model::MaxwellSlip(
                MaxwellSlip::new(stiffness_n_per_m, thresholds_n, viscous_n_s_per_m).map_err(param)?,
            ),
        })
    }

    /// This model with [`Terms`] around it (all zero: none); the harmonics' lengths must agree.
    #[pyo3(signature = (*, offset_n = 0.0, viscous_asymmetry_n_s_per_m = 0.0, map_period_m = 0.0, map_cos_n = Vec::new(), map_sin_n = Vec::new(), drift_amplitude = 0.0, drift_time_constant_s = 0.0, drift_rate_per_s = 0.0))]
    #[allow(clippy::too_many_arguments)]
    fn with_terms(
        &self,
        offset_n: f64,
        viscous_asymmetry_n_s_per_m: f64,
        map_period_m: f64,
        map_cos_n: Vec<f64>,
        map_sin_n: Vec<f64>,
        drift_amplitude: f64,
        drift_time_constant_s: f64,
        drift_rate_per_s: f64,
    ) -> PyResult<Self> {
        if map_cos_n.len() != map_sin_n.len() {
            return Err(crate::error::InputError::new_err(format!(
                "invalid map_sin_n: {} entries, map_cos_n has {} (one of each per harmonic)",
                map_sin_n.len(),
                map_cos_n.len()
            )));
        }
        if map_cos_n.len() > MAX_HARMONICS {
            return Err(crate::error::InputError::new_err(format!(
                "invalid map_cos_n: {} harmonics, at most {MAX_HARMONICS} are supported",
                map_cos_n.len()
            )));
        }
        let mut terms = Terms {
            offset_n,
            viscous_asymmetry_n_s_per_m,
            map_period_m,
            map_harmonics: map_cos_n.len(),
            drift_amplitude,
            drift_time_constant_s,
            drift_rate_per_s,
            ..Terms::none()
        };
        terms.map_cos_n[..map_cos_n.len()].copy_from_slice(&map_cos_n);
        terms.map_sin_n[..map_sin_n.len()].copy_from_slice(&map_sin_n);
        macro_rules! wrap {
            (() $($v:ident $vt:ident $t:ident $k:literal,)*) => {
                match &self.inner {
                    $(
                        Model::$v(m) => Model::$vt(WithTerms::new(m.clone(), terms).map_err(param)?),
                        Model::$vt(m) => Model::$vt(WithTerms::new(m.model().clone(), terms).map_err(param)?),
                    )*
                }
            };
        }
        #[allow(clippy::clone_on_copy)]
        let inner = for_each_model!(wrap!());
        Ok(Self { inner })
    }

    /// The static model with true stiction: sliding `s(|v|) sgn(v) + σ₂ v`, stuck up to F_S = s(0).
    #[staticmethod]
    fn static_friction(stribeck: &PyStribeck, viscous_n_s_per_m: f64) -> PyResult<Self> {
        Ok(Self {
            inner: Model::Static(Static::new(stribeck.inner.clone(), viscous_n_s_per_m).map_err(param)?),
        })
    }
}

/// A validated plant: mass plus friction (immutable).
#[pyclass(frozen, module = "frictionlab._core")]
pub struct PlantModel {
    pub(crate) inner: AnyPlant,
}

#[pymethods]
impl PlantModel {
    #[new]
    fn new(mass_kg: f64, friction: &Friction) -> PyResult<Self> {
        Ok(Self {
            inner: friction.inner.plant(mass_kg).map_err(param)?,
        })
    }
}

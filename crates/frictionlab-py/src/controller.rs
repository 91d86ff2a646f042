//! **The controller registry** ([`for_each_controller!`]) and the controllers' Python classes.
//!
//! Every controller a closed-loop run or a sweep can take is one line of the registry: its Python
//! class, which hands over the core controller ([`Registered`]), and the variant of
//! [`AnyController`] that holds it. A run takes the controller as one type ([`AnyController::erased`],
//! a virtual call a sample) and dispatches once on the plant's model; a controller over a friction
//! model (the model-based compensator) is generic over every model of the model registry.
use frictionlab_core::control::{
    AdaptiveModelParams, DisturbanceObserver, FrictionDrive, LuGreObserver as CoreLuGreObserver, LuGreObserverParams, ModelBasedParams,
};
use frictionlab_core::friction::{FromParameters, Parameters};
use frictionlab_core::stribeck::Stribeck;
use frictionlab_sim::{Erased, Oracle as CoreOracle};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::adaptive::{AdaptiveGms, StartedAdaptive};
use crate::error::{param, InputError};
use crate::model::{
    check_keys, match_model, rows_of, with_adaptive_model, with_model_based, AnyAdaptiveModel, AnyModelBased, DictSource, Friction, Model, ParameterRows,
};
#[allow(unused_imports)] // the storages a line of the core's controller registry may name
use crate::model::{C, E};

/// A Python controller class that hands over its core controller.
pub trait Registered {
    type Core;
    fn core(&self) -> Self::Core;
}

/// A core controller (or a family of them, over the friction models) as one type, [`Erased`], with
/// the state it starts from: a run is compiled once per plant type over [`Erased`], not once per
/// plant type and controller type (docs/benchmarks.md, "The first build").
pub trait Erase {
    fn erased(&self) -> Erased<'_>;
}

impl Erase for CoreOracle {
    #[allow(clippy::unit_arg)] // its state is ()
    fn erased(&self) -> Erased<'_> {
        Erased::at_start(self)
    }
}
impl Erase for CoreLuGreObserver<Stribeck<Vec<f64>>> {
    fn erased(&self) -> Erased<'_> {
        Erased::at_start(self)
    }
}
impl<T: Erase> Erase for Box<T> {
    fn erased(&self) -> Erased<'_> {
        (**self).erased()
    }
}
impl Erase for AnyModelBased {
    fn erased(&self) -> Erased<'_> {
        with_model_based!(self, m => Erased::at_start(m))
    }
}
impl Erase for AnyAdaptiveModel {
    fn erased(&self) -> Erased<'_> {
        with_adaptive_model!(self, m => Erased::at_start(m))
    }
}
impl Erase for StartedAdaptive {
    fn erased(&self) -> Erased<'_> {
        Erased::new(&self.0 .0, self.0 .1)
    }
}

/// **The controller registry**: `Variant PythonClass`, one line per controller class; the Python
/// class is [`Registered`] and its core type is [`Erase`]. The controllers of the core's own
/// registry ([`frictionlab_core::for_each_controller!`]) are all behind one class, [`Controller`],
/// built from their parameter lists: a new one of those needs no line here.
macro_rules! for_each_controller {
    ($cb:ident!($($args:tt)*)) => {
        $cb! { ($($args)*)
            Oracle Oracle,
            ModelBased ModelBased,
            AdaptiveModel AdaptiveModel,
            LuGreObserver LuGreObserver,
            AdaptiveGms AdaptiveGms,
            Parameterised Controller,
        }
    };
}

macro_rules! any_controller {
    (() $($v:ident $py:ident,)*) => {
        /// A validated controller of any registered type, with the state it starts from.
        #[derive(Debug, Clone)]
        pub enum AnyController {
            $($v(<$py as Registered>::Core),)*
        }

        impl AnyController {
            /// The controller a Python object of a registered class holds; a `TypeError` otherwise.
            pub fn from_py(obj: &Bound<'_, PyAny>) -> PyResult<Self> {
                $(if let Ok(c) = obj.cast::<$py>() {
                    return Ok(AnyController::$v(c.get().core()));
                })*
                Err(PyTypeError::new_err(format!(
                    "invalid controller = {:.60}: expected a core {}",
                    obj.repr()?.to_string(),
                    [$(stringify!($py)),*].join(", ")
                )))
            }

            /// Every registered controller's Python class, added to the module.
            pub fn add_classes(m: &Bound<'_, PyModule>) -> PyResult<()> {
                $(m.add_class::<$py>()?;)*
                Ok(())
            }

            /// The controller as one type, with the state it starts from.
            pub fn erased(&self) -> Erased<'_> {
                match self {
                    $(AnyController::$v(c) => c.erased(),)*
                }
            }
        }
    };
}
for_each_controller!(any_controller!());

impl Registered for Oracle {
    type Core = CoreOracle;
    fn core(&self) -> CoreOracle {
        self.inner
    }
}
impl Registered for ModelBased {
    /// Boxed: with terms around its model it is several times the other controllers' size.
    type Core = Box<AnyModelBased>;
    fn core(&self) -> Box<AnyModelBased> {
        Box::new(self.inner.clone())
    }
}
impl Registered for AdaptiveModel {
    type Core = Box<AnyAdaptiveModel>;
    fn core(&self) -> Box<AnyAdaptiveModel> {
        Box::new(self.inner.clone())
    }
}
impl Registered for LuGreObserver {
    type Core = CoreLuGreObserver<Stribeck<Vec<f64>>>;
    fn core(&self) -> Self::Core {
        self.inner.clone()
    }
}
impl Registered for Controller {
    type Core = Parameterised;
    fn core(&self) -> Parameterised {
        self.inner.clone()
    }
}
impl Registered for AdaptiveGms {
    type Core = StartedAdaptive;
    fn core(&self) -> StartedAdaptive {
        StartedAdaptive(Box::new((self.inner, self.state)))
    }
}

/// Eq. (20) with the plant's true friction and mass (simulation only).
#[pyclass(frozen, module = "frictionlab._core")]
pub struct Oracle {
    inner: CoreOracle,
}

#[pymethods]
impl Oracle {
    #[new]
    fn new(mass_kg: f64, kappa: f64) -> PyResult<Self> {
        Ok(Self {
            inner: CoreOracle::new(mass_kg, kappa).map_err(param)?,
        })
    }
}

/// PD (with an optional integral) plus the friction of an identified model, integrated in the
/// controller along the desired motion, the measured one, or both.
#[pyclass(frozen, module = "frictionlab._core")]
pub struct ModelBased {
    inner: AnyModelBased,
}

#[pymethods]
impl ModelBased {
    #[new]
    #[pyo3(signature = (friction, *, mass_kg, kappa, ki_n_per_m_s, follow, dob_cutoff_rad_per_s=0.0, dob_order=1))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        friction: &Friction,
        mass_kg: f64,
        kappa: f64,
        ki_n_per_m_s: f64,
        follow: &str,
        dob_cutoff_rad_per_s: f64,
        dob_order: u8,
    ) -> PyResult<Self> {
        let drive = match follow {
            "desired" => FrictionDrive::Desired,
            "measured" => FrictionDrive::Measured,
            "both" => FrictionDrive::Both,
            other => {
                return Err(InputError::new_err(format!(
                    "invalid follow = {other:?}: expected 'desired', 'measured' or 'both'"
                )))
            }
        };
        // a cut-off of 0: no observer; otherwise one with the compensator's mass
        let observer = if dob_cutoff_rad_per_s == 0.0 {
            None
        } else {
            Some(DisturbanceObserver::new(mass_kg, dob_cutoff_rad_per_s, dob_order).map_err(param)?)
        };
        let p = ModelBasedParams {
            mass_kg,
            kappa,
            ki_n_per_m_s,
            drive,
            observer,
        };
        Ok(Self {
            inner: AnyModelBased::new(&friction.inner, p).map_err(param)?,
        })
    }
}

/// The adaptive model-based compensator (the core's `control::adaptive_model`): the identified
/// model driven along the desired motion, its mass, levels, offset and map coefficients estimated
/// online by recursive least squares, an observer for the rest.
#[pyclass(frozen, module = "frictionlab._core")]
pub struct AdaptiveModel {
    inner: AnyAdaptiveModel,
}

#[pymethods]
impl AdaptiveModel {
    #[new]
    #[pyo3(signature = (friction, *, mass_kg, kappa, delay_samples, filter_rad_per_s, forgetting, gain,
                        residual_n, mass_bounds_kg, level_bounds, offset_max_n, excitation_m_per_s, error_gate_m,
                        mass_gate_m_per_s2, observer_rad_per_s,
                        u_max_n, map_period_m, map_harmonics, map_max_n))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        friction: &Friction,
        mass_kg: f64,
        kappa: f64,
        delay_samples: u32,
        filter_rad_per_s: f64,
        forgetting: f64,
        gain: f64,
        residual_n: f64,
        mass_bounds_kg: (f64, f64),
        level_bounds: (f64, f64),
        offset_max_n: f64,
        excitation_m_per_s: f64,
        error_gate_m: f64,
        mass_gate_m_per_s2: f64,
        observer_rad_per_s: f64,
        u_max_n: f64,
        map_period_m: f64,
        map_harmonics: u32,
        map_max_n: f64,
    ) -> PyResult<Self> {
        let p = AdaptiveModelParams {
            mass_kg,
            kappa,
            delay_samples,
            filter_rad_per_s,
            forgetting,
            gain,
            residual_n,
            mass_bounds_kg: [mass_bounds_kg.0, mass_bounds_kg.1],
            level_bounds: [level_bounds.0, level_bounds.1],
            offset_max_n,
            excitation_m_per_s,
            error_gate_m,
            mass_gate_m_per_s2,
            observer_rad_per_s,
            u_max_n,
            map_period_m,
            map_harmonics,
            map_max_n,
        };
        Ok(Self {
            inner: AnyAdaptiveModel::new(&friction.inner, p).map_err(param)?,
        })
    }
}

/// The LuGre observer-based compensator (Canudas de Wit et al. 1995) over a LuGre model.
#[pyclass(frozen, module = "frictionlab._core")]
pub struct LuGreObserver {
    inner: CoreLuGreObserver<frictionlab_core::stribeck::Stribeck<Vec<f64>>>,
}

#[pymethods]
impl LuGreObserver {
    #[new]
    #[pyo3(signature = (friction, *, mass_kg, kappa, observer_gain_per_s))]
    fn new(friction: &Friction, mass_kg: f64, kappa: f64, observer_gain_per_s: f64) -> PyResult<Self> {
        let Model::LuGre(model) = &friction.inner else {
            return Err(InputError::new_err(format!(
                "invalid friction: the LuGre observer runs a LuGre model, not {}",
                friction.inner.kind()
            )));
        };
        let p = LuGreObserverParams {
            mass_kg,
            kappa,
            observer_gain_per_s,
        };
        Ok(Self {
            inner: CoreLuGreObserver::new(model.clone(), p).map_err(param)?,
        })
    }
}

macro_rules! parameterised {
    (() $($v:ident $k:literal {$t:ty} <$($g:ident),*>,)*) => {
        /// A controller of the core's registry, built from its parameter list.
        #[derive(Debug, Clone)]
        pub enum Parameterised {
            $($v($t),)*
        }

        impl Erase for Parameterised {
            fn erased(&self) -> Erased<'_> {
                match self {
                    $(Parameterised::$v(c) => Erased::at_start(c),)*
                }
            }
        }

        impl Parameterised {
            fn of_kind(kind: &str, values: &Bound<'_, PyDict>) -> PyResult<(Self, &'static str)> {
                match kind {
                    $($k => {
                        check_keys("controller", $k, <$t as Parameters>::PARAMETERS, values)?;
                        let src = DictSource { what: "controller", kind: $k, values };
                        Ok((Parameterised::$v(<$t as FromParameters<DictSource>>::from_parameters(&src)?), $k))
                    })*
                    other => Err(InputError::new_err(format!(
                        "invalid controller = {other:?}: expected one of {:?}",
                        [$($k),*]
                    ))),
                }
            }
        }

        /// Every parameterised controller's parameters (the core's lists, with their units), by
        /// name, in the registry's order.
        #[pyfunction]
        pub fn controller_parameters() -> Vec<(&'static str, ParameterRows)> {
            vec![$(($k, rows_of(<$t as Parameters>::PARAMETERS)),)*]
        }
    };
}
frictionlab_core::for_each_controller!(parameterised!());

/// A controller of the core's registry by its name and its parameters (the core's list,
/// `controller_parameters()`): one class for all of them.
#[pyclass(frozen, module = "frictionlab._core")]
pub struct Controller {
    inner: Parameterised,
    kind: &'static str,
}

#[pymethods]
impl Controller {
    #[new]
    fn new(kind: &str, parameters: &Bound<'_, PyDict>) -> PyResult<Self> {
        let (inner, kind) = Parameterised::of_kind(kind, parameters)?;
        Ok(Self { inner, kind })
    }
    /// The registry's name of the controller.
    #[getter]
    fn kind(&self) -> &'static str {
        self.kind
    }
}

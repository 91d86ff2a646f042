//! The one place where Rust errors become Python exceptions.
use frictionlab_core::ParamError;
use frictionlab_sim::SimError;
use pyo3::create_exception;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::PyErr;

create_exception!(
    _core,
    ParameterError,
    PyValueError,
    "A model or controller parameter is invalid."
);
create_exception!(
    _core,
    InputError,
    PyValueError,
    "A simulation input (time grid, profile, option) is invalid."
);
create_exception!(
    _core,
    SimulationError,
    PyRuntimeError,
    "A simulation could not finish (it blew up, or chattered)."
);

pub fn param(e: ParamError) -> PyErr {
    ParameterError::new_err(e.to_string())
}

pub fn sim(e: SimError) -> PyErr {
    match e {
        SimError::Param(p) => param(p),
        SimError::Input { .. } => InputError::new_err(e.to_string()),
        _ => SimulationError::new_err(e.to_string()),
    }
}

/// A `PyErr` that a core [`ParamError`] converts into: the error type of the binding's
/// `ParameterSource` (the orphan rule keeps `From<ParamError>` off `PyErr` itself).
pub struct Failed(pub PyErr);

impl From<ParamError> for Failed {
    fn from(e: ParamError) -> Self {
        Failed(param(e))
    }
}
impl From<PyErr> for Failed {
    fn from(e: PyErr) -> Self {
        Failed(e)
    }
}
impl From<Failed> for PyErr {
    fn from(e: Failed) -> Self {
        e.0
    }
}

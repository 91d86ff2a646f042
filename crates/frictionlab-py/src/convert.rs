//! Conversion of Python-side descriptions into core types, and of results into numpy arrays.
use frictionlab_core::friction::{FrictionModel, Gms, SlipLaw};
use frictionlab_core::stribeck::{ExponentialStribeck, PolynomialStribeck, Stribeck};
use frictionlab_sim::GmsModel;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::error::{param, InputError};

/// `d[key]` converted, or an error naming `what.key`.
pub fn get<'py, T: pyo3::conversion::FromPyObjectOwned<'py>>(
    d: &Bound<'py, PyDict>,
    what: &str,
    key: &str,
) -> PyResult<T> {
    match d.get_item(key)? {
        Some(v) => v
            .extract()
            .map_err(|_| InputError::new_err(format!("invalid {what}.{key}: {v} has the wrong type"))),
        None => Err(InputError::new_err(format!("missing {what}.{key}"))),
    }
}

/// `{"kind": "exponential", coulomb_n, static_n, stribeck_velocity_m_per_s, shape}` or
/// `{"kind": "polynomial", coefficients, speed_limits_m_per_s: None | (lo, hi)}`.
pub fn stribeck(d: &Bound<'_, PyDict>) -> PyResult<Stribeck<Vec<f64>>> {
    let kind: String = get(d, "stribeck", "kind")?;
    match kind.as_str() {
        "exponential" => Ok(Stribeck::Exponential(
            ExponentialStribeck::new(
                get(d, "stribeck", "coulomb_n")?,
                get(d, "stribeck", "static_n")?,
                get(d, "stribeck", "stribeck_velocity_m_per_s")?,
                get(d, "stribeck", "shape")?,
            )
            .map_err(param)?,
        )),
        "polynomial" => {
            let limits: Option<(f64, f64)> = get(d, "stribeck", "speed_limits_m_per_s")?;
            Ok(Stribeck::Polynomial(
                PolynomialStribeck::new(get::<Vec<f64>>(d, "stribeck", "coefficients")?, limits).map_err(param)?,
            ))
        }
        other => Err(InputError::new_err(format!(
            "invalid stribeck.kind = {other:?}: expected \"exponential\" or \"polynomial\""
        ))),
    }
}

pub fn slip_law(name: &str) -> PyResult<SlipLaw> {
    match name {
        "paper" => Ok(SlipLaw::Paper),
        "al-bender-2005" => Ok(SlipLaw::AlBender2005),
        other => Err(InputError::new_err(format!(
            "invalid slip_law = {other:?}: expected \"paper\" or \"al-bender-2005\""
        ))),
    }
}

pub fn gms(
    stiffness: Vec<f64>,
    alpha: Vec<f64>,
    c: f64,
    curve: &Bound<'_, PyDict>,
    viscous: f64,
    law: &str,
) -> PyResult<GmsModel> {
    let g = Gms::new(stiffness, alpha, c, stribeck(curve)?).map_err(param)?;
    Ok(g.with_viscous(viscous).map_err(param)?.with_slip_law(slip_law(law)?))
}

pub fn vec1<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}

/// Row-major `(samples, width)` data as a `(samples, width)` array, handed to numpy without a copy
/// (Python takes its columns, or its transpose, as views).
pub fn rows<'py, T: numpy::Element>(py: Python<'py>, data: Vec<T>, width: usize) -> PyResult<Bound<'py, PyArray2<T>>> {
    let n = data.len().checked_div(width).unwrap_or(0);
    PyArray1::from_vec(py, data)
        .reshape([n, width])
        .map_err(|e| InputError::new_err(e.to_string()))
}

/// A friction model's recorded series into `d`: `states` `(samples, n_states)` named by
/// `state_names`, `flags` `(samples, n_modes)` named by `flag_names` (GMS: `F_i`, `stick_i`).
pub fn model_series<'py, F: FrictionModel>(
    d: &Bound<'py, PyDict>,
    model: &F,
    states: Vec<f64>,
    flags: Vec<bool>,
) -> PyResult<()> {
    let py = d.py();
    d.set_item("states", rows(py, states, model.states())?)?;
    d.set_item("flags", rows(py, flags, model.modes())?)?;
    let names = |n: usize, f: &dyn Fn(usize) -> String| (0..n).map(f).collect::<Vec<_>>();
    d.set_item(
        "state_names",
        names(model.states(), &|i| model.state_label(i).to_string()),
    )?;
    d.set_item("flag_names", names(model.modes(), &|i| model.mode_label(i).to_string()))?;
    Ok(())
}

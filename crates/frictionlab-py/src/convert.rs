//! Conversion of Python-side descriptions into core types, and of results into numpy arrays.
use frictionlab_core::friction::FrictionModel;
use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::error::InputError;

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
    model_names(d, model)
}

/// A friction model's `state_names` and `flag_names` into `d`.
pub fn model_names<F: FrictionModel>(d: &Bound<'_, PyDict>, model: &F) -> PyResult<()> {
    let names = |n: usize, f: &dyn Fn(usize) -> String| (0..n).map(f).collect::<Vec<_>>();
    d.set_item(
        "state_names",
        names(model.states(), &|i| model.state_label(i).to_string()),
    )?;
    d.set_item("flag_names", names(model.modes(), &|i| model.mode_label(i).to_string()))?;
    Ok(())
}

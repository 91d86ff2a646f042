//! Errors of the simulation layer.
use frictionlab_core::ParamError;

/// Why a simulation could not be set up or could not finish.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimError {
    /// A model or controller parameter failed validation.
    #[error(transparent)]
    Param(#[from] ParamError),
    /// A simulation input (time grid, profile, option) is invalid.
    #[error("invalid {field}: {message}")]
    Input { field: String, message: String },
    /// The state stopped being finite: the simulation blew up.
    #[error("the simulation blew up: {what} became non-finite at t = {t_s:.9} s (last finite state at t = {last_good_t_s:.9} s)")]
    NonFinite {
        t_s: f64,
        last_good_t_s: f64,
        what: String,
    },
    /// The Stribeck curve was not positive where the model needed it.
    #[error("the Stribeck curve is not positive: s(|v|) = {s_n:e} N at |v| = {speed_m_per_s:e} m/s, t = {t_s:.9} s; the slip law divides by s. A fitted polynomial is only valid on its fit interval: give it speed limits")]
    StribeckNotPositive {
        t_s: f64,
        speed_m_per_s: f64,
        s_n: f64,
    },
    /// The switching logic chattered without making progress.
    #[error("more than {limit} friction-mode switches within one step ending at t = {t_s:.9} s: the model chatters (Zeno behaviour); check the parameters or reduce dt")]
    TooManySwitches { t_s: f64, limit: usize },
}

impl SimError {
    pub fn input(field: impl Into<String>, message: impl Into<String>) -> Self {
        SimError::Input {
            field: field.into(),
            message: message.into(),
        }
    }
}

/// Rejects a non-finite or non-positive time step.
pub fn check_step(field: &str, dt: f64) -> Result<f64, SimError> {
    if !dt.is_finite() || dt <= 0.0 {
        return Err(SimError::input(
            field,
            format!("{dt:e} s; it must be a finite number > 0"),
        ));
    }
    Ok(dt)
}

/// Rejects time grids that are not finite and strictly increasing.
pub fn check_times(field: &str, t: &[f64]) -> Result<(), SimError> {
    if t.len() < 2 {
        return Err(SimError::input(
            field,
            format!("has {} sample(s); at least 2 are needed", t.len()),
        ));
    }
    for (i, w) in t.windows(2).enumerate() {
        if !w[0].is_finite() {
            return Err(SimError::input(
                format!("{field}[{i}]"),
                format!("{:e} is not a finite number", w[0]),
            ));
        }
        if !(w[1] > w[0]) {
            return Err(SimError::input(
                format!("{field}[{}]", i + 1),
                format!(
                    "{:e} s does not exceed the previous time {:e} s; times must strictly increase",
                    w[1], w[0]
                ),
            ));
        }
    }
    let last = t[t.len() - 1];
    if !last.is_finite() {
        return Err(SimError::input(
            format!("{field}[{}]", t.len() - 1),
            format!("{last:e} is not a finite number"),
        ));
    }
    Ok(())
}

/// Rejects non-finite samples.
pub fn check_finite(field: &str, xs: &[f64]) -> Result<(), SimError> {
    match xs.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(SimError::input(
            format!("{field}[{i}]"),
            format!("{:e} is not a finite number", xs[i]),
        )),
        None => Ok(()),
    }
}

//! Errors of the simulation layer.
use frictionlab_core::error::Num;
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
    NonFinite { t_s: f64, last_good_t_s: f64, what: String },
    /// The closed loop ran away: the tracking error grew past [`crate::closed_loop::DIVERGED_ERROR_M`]
    /// while everything was still finite.
    #[error("the simulation blew up: the tracking error reached {} m at t = {t_s:.9} s, beyond {} m: the loop ran away", Num(*error_m), Num(*limit_m))]
    Diverged { t_s: f64, error_m: f64, limit_m: f64 },
    /// The Stribeck curve was not positive where the model needed it.
    #[error("the Stribeck curve is not positive: s(|v|) = {} N at |v| = {} m/s, t = {t_s:.9} s; the slip law divides by s. A fitted polynomial is only valid on its fit interval: give it speed limits", Num(*s_n), Num(*speed_m_per_s))]
    StribeckNotPositive { t_s: f64, speed_m_per_s: f64, s_n: f64 },
    /// The switching logic chattered without making progress.
    #[error("more than {limit} friction-mode switches within one step ending at t = {t_s:.9} s: the model chatters (Zeno behaviour); check the parameters or reduce dt")]
    TooManySwitches { t_s: f64, limit: usize },
    #[error("the friction model is too stiff for the explicit integrator at t = {t_s:.9} s: its internal state's rate {} 1/s needs more than {steps} RK4 steps within one step dt; check sigma0 and the speed", Num(*rate_per_s))]
    TooStiff { t_s: f64, rate_per_s: f64, steps: u64 },
    #[error("the simulation failed: the friction model's state {state} = {} left the set the model keeps it in (|{state}| <= {}) at t = {t_s:.9} s; the integration is not following the model (reduce dt)", Num(*value), Num(*bound))]
    StateOutOfBounds {
        t_s: f64,
        state: String,
        value: f64,
        bound: f64,
    },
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
            format!("{} s; it must be a finite number > 0", Num(dt)),
        ));
    }
    Ok(dt)
}

/// The largest `|λ| h` an explicit step may be given: below RK4's stability limit on a decaying
/// mode (2.785), with a margin.
pub const LARGEST_RATE_TIMES_STEP: f64 = 2.5;

/// Rejects a bound on `|λ| h` (a stiff model's step against its fastest rate) that is not in
/// `(0, LARGEST_RATE_TIMES_STEP]`.
pub fn check_rate_step(value: f64) -> Result<f64, SimError> {
    if !(value > 0.0 && value <= LARGEST_RATE_TIMES_STEP) {
        return Err(SimError::input(
            "max_rate_times_step",
            format!(
                "{}; it must be a number > 0 and <= {LARGEST_RATE_TIMES_STEP} (RK4's stability limit is 2.785)",
                Num(value)
            ),
        ));
    }
    Ok(value)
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
                format!("{} is not a finite number", Num(w[0])),
            ));
        }
        if !(w[1] > w[0]) {
            return Err(SimError::input(
                format!("{field}[{}]", i + 1),
                format!(
                    "{} s does not exceed the previous time {} s; times must strictly increase",
                    Num(w[1]),
                    Num(w[0])
                ),
            ));
        }
    }
    let last = t[t.len() - 1];
    if !last.is_finite() {
        return Err(SimError::input(
            format!("{field}[{}]", t.len() - 1),
            format!("{} is not a finite number", Num(last)),
        ));
    }
    Ok(())
}

/// Rejects non-finite samples.
pub fn check_finite(field: &str, xs: &[f64]) -> Result<(), SimError> {
    match xs.iter().position(|x| !x.is_finite()) {
        Some(i) => Err(SimError::input(
            format!("{field}[{i}]"),
            format!("{} is not a finite number", Num(xs[i])),
        )),
        None => Ok(()),
    }
}

/// Default limit on the RK4 steps of one run: a guard against a time grid that would take years.
pub const DEFAULT_MAX_STEPS: u64 = 1_000_000_000;

/// Rejects a run whose grid needs more than `max_steps` steps of at most `dt` (before events).
pub fn check_budget(t_first: f64, t_last: f64, intervals: usize, dt: f64, max_steps: u64) -> Result<(), SimError> {
    let needed = (t_last - t_first) / dt + intervals as f64;
    if needed > max_steps as f64 {
        return Err(SimError::input(
            "dt",
            format!(
                "the run from t = {} s to {} s needs about {} steps of {} s, more than max_steps = {max_steps}; \
                 raise dt or max_steps",
                Num(t_first),
                Num(t_last),
                Num(needed.ceil()),
                Num(dt)
            ),
        ));
    }
    Ok(())
}

//! Prescribed motion: the friction model alone, driven by a displacement history.
//!
//! This is how friction is characterised on a rig: hysteresis loops in presliding,
//! Stribeck curves from constant-velocity sweeps. The displacement is linear between
//! samples, so the velocity is constant on each segment, where the model advances by
//! [`FrictionModel::advance_at_constant_velocity`] (GMS has a closed-form solution there: the
//! result is exact for that motion).

use frictionlab_core::friction::{FrictionModel, Transition};

use crate::error::{check_finite, check_rate_step, check_times, SimError};
use crate::integrate::SwitchCounts;

/// Friction under a prescribed, piecewise-linear motion.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionOutput {
    /// Velocity of the segment that *ends* at each sample (0 for the first sample).
    pub v: Vec<f64>,
    pub friction: Vec<f64>,
    /// The internal states, row-major `(sample, state)` (GMS: the block forces).
    pub states: Vec<f64>,
    /// The mode flags, row-major `(sample, element)` (GMS: sticking).
    pub flags: Vec<bool>,
    pub counts: SwitchCounts,
}

/// Options of a prescribed-motion run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotionOptions {
    /// The largest `|λ| h` of a numerical sub-step, for a model without a closed form at constant
    /// velocity ([`FrictionModel::advance_at_constant_velocity_bounded`]: the elasto-plastic blend);
    /// the others are exact and ignore it. Default
    /// [`DEFAULT_MAX_RATE_TIMES_STEP`](frictionlab_core::friction::elasto_plastic::DEFAULT_MAX_RATE_TIMES_STEP).
    pub max_rate_times_step: f64,
}

impl Default for MotionOptions {
    fn default() -> Self {
        Self {
            max_rate_times_step: frictionlab_core::friction::elasto_plastic::DEFAULT_MAX_RATE_TIMES_STEP,
        }
    }
}

/// `model`'s internal states from a caller's `initial` (its length and finiteness checked), or zeros.
pub(crate) fn initial_states_of<F: FrictionModel>(model: &F, initial: Option<&[f64]>) -> Result<Vec<f64>, SimError> {
    let n = model.states();
    match initial {
        Some(f) if f.len() != n => Err(SimError::input(
            "initial states",
            format!("has {} entries; the model has {n} states", f.len()),
        )),
        Some(f) => {
            check_finite("initial states", f)?;
            Ok(f.to_vec())
        }
        None => Ok(vec![0.0; n]),
    }
}

/// Drives `model` through `x(t)` (linear between samples), from every element in its rest mode
/// with the internal states `initial_states` (zeros if `None`; GMS: sticking block forces).
pub fn run_motion<F: FrictionModel>(
    model: &F,
    t: &[f64],
    x: &[f64],
    initial_states: Option<&[f64]>,
) -> Result<MotionOutput, SimError> {
    run_motion_with(model, t, x, initial_states, &MotionOptions::default())
}

/// [`run_motion`] with its options.
pub fn run_motion_with<F: FrictionModel>(
    model: &F,
    t: &[f64],
    x: &[f64],
    initial_states: Option<&[f64]>,
    opts: &MotionOptions,
) -> Result<MotionOutput, SimError> {
    check_rate_step(opts.max_rate_times_step)?;
    check_times("t", t)?;
    if x.len() != t.len() {
        return Err(SimError::input(
            "x",
            format!("has {} samples but t has {}", x.len(), t.len()),
        ));
    }
    check_finite("x", x)?;
    let (n, n_modes) = (model.states(), model.modes());
    let mut forces = initial_states_of(model, initial_states)?;
    // the states that follow the position and the time (a WithTerms wrapper's) start at the first sample's
    model.place(t[0], x[0], &mut forces);
    let mut modes = vec![model.rest_mode(); n_modes];
    let mut counts = SwitchCounts::new(n_modes);
    let len = t.len();
    let mut out = MotionOutput {
        v: Vec::with_capacity(len),
        friction: Vec::with_capacity(len),
        states: Vec::with_capacity(len * n),
        flags: Vec::with_capacity(len * n_modes),
        counts: SwitchCounts::new(n_modes),
    };
    let push = |out: &mut MotionOutput, v: f64, z: &[f64], modes: &[F::Mode]| {
        out.v.push(v);
        out.friction.push(model.friction(v, z));
        out.states.extend_from_slice(z);
        out.flags.extend(modes.iter().map(|&m| model.mode_flag(m)));
    };
    push(&mut out, 0.0, &forces, &modes);
    for k in 0..len - 1 {
        let dt = t[k + 1] - t[k];
        let v = (x[k + 1] - x[k]) / dt;
        let count = |i, tr: Transition| match tr {
            Transition::Breakaway => counts.breakaway[i] += 1,
            Transition::Stick => counts.stick[i] += 1,
        };
        model.advance_at_constant_velocity_bounded(v, dt, opts.max_rate_times_step, &mut forces, &mut modes, count);
        if let Some(i) = forces.iter().position(|f| !f.is_finite()) {
            return Err(SimError::NonFinite {
                t_s: t[k + 1],
                last_good_t_s: t[k],
                what: format!("internal state {}", model.state_label(i)),
            });
        }
        push(&mut out, v, &forces, &modes);
    }
    out.counts = counts;
    Ok(out)
}

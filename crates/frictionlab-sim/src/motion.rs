//! Prescribed motion: the friction model alone, driven by a displacement history.
//!
//! This is how friction is characterised on a rig: hysteresis loops in presliding,
//! Stribeck curves from constant-velocity sweeps. The displacement is linear between
//! samples, so the velocity is constant on each segment and the GMS model has a closed-form
//! solution there ([`Gms::advance_at_constant_velocity`]): the result is exact for that motion.
//!
//! [`Gms::advance_at_constant_velocity`]: frictionlab_core::friction::Gms::advance_at_constant_velocity

use frictionlab_core::friction::{BlockMode, Transition};

use crate::error::{check_finite, check_times, SimError};
use crate::integrate::SwitchCounts;
use crate::plant::GmsModel;

/// Friction under a prescribed, piecewise-linear motion.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionOutput {
    /// Velocity of the segment that *ends* at each sample (0 for the first sample).
    pub v: Vec<f64>,
    pub friction: Vec<f64>,
    /// Row-major `(sample, block)`.
    pub forces: Vec<f64>,
    pub stick: Vec<bool>,
    pub counts: SwitchCounts,
}

/// Drives `model` through `x(t)` (linear between samples), from every block sticking with
/// `F_i = initial_forces[i]` (zeros if `None`).
pub fn run_motion(
    model: &GmsModel,
    t: &[f64],
    x: &[f64],
    initial_forces: Option<&[f64]>,
) -> Result<MotionOutput, SimError> {
    check_times("t", t)?;
    if x.len() != t.len() {
        return Err(SimError::input(
            "x",
            format!("has {} samples but t has {}", x.len(), t.len()),
        ));
    }
    check_finite("x", x)?;
    let n = model.blocks();
    let mut forces = match initial_forces {
        Some(f) if f.len() != n => {
            return Err(SimError::input(
                "initial forces",
                format!("has {} entries; the model has {n} blocks", f.len()),
            ))
        }
        Some(f) => {
            check_finite("initial forces", f)?;
            f.to_vec()
        }
        None => vec![0.0; n],
    };
    let mut modes = vec![BlockMode::Stick; n];
    let mut counts = SwitchCounts::new(n);
    let len = t.len();
    let mut out = MotionOutput {
        v: Vec::with_capacity(len),
        friction: Vec::with_capacity(len),
        forces: Vec::with_capacity(len * n),
        stick: Vec::with_capacity(len * n),
        counts: SwitchCounts::new(n),
    };
    let push = |out: &mut MotionOutput, v: f64, forces: &[f64], modes: &[BlockMode]| {
        out.v.push(v);
        out.friction.push(model.friction(v, forces));
        out.forces.extend_from_slice(forces);
        out.stick.extend(modes.iter().map(|m| m.is_stick()));
    };
    push(&mut out, 0.0, &forces, &modes);
    for k in 0..len - 1 {
        let dt = t[k + 1] - t[k];
        let v = (x[k + 1] - x[k]) / dt;
        model.advance_at_constant_velocity(v, dt, &mut forces, &mut modes, |i, tr: Transition| match tr {
            Transition::Breakaway => counts.breakaway[i] += 1,
            Transition::Stick => counts.stick[i] += 1,
        });
        if let Some(i) = forces.iter().position(|f| !f.is_finite()) {
            return Err(SimError::NonFinite {
                t_s: t[k + 1],
                last_good_t_s: t[k],
                what: format!("block force F_{}", i + 1),
            });
        }
        push(&mut out, v, &forces, &modes);
    }
    out.counts = counts;
    Ok(out)
}

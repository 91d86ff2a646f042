//! Replaying a servo's log: the core's [`Servo::step`] run from the log's first state under its
//! recorded goal positions, torque enables and supply voltage, on the log's own clock (a resampled log's
//! fixed step or a recorded log's irregular one), the firmware's control recomputed from the simulated
//! state `substeps` times an interval (BAM recomputes it once a sample).

use frictionlab_core::error::Num;
use frictionlab_core::servo::{Firmware, Integration, Load, Servo, ServoInput, ServoState};

use crate::error::{check_times, SimError};

/// One log's inputs to a replay.
#[derive(Debug, Clone, Copy)]
pub struct ServoLogInputs<'a> {
    /// The entries' timestamps (s), strictly increasing.
    pub t_s: &'a [f64],
    pub goal_rad: &'a [f64],
    pub torque_enable: &'a [bool],
    /// The supply voltage at each entry (V) (> 0).
    pub vin_v: &'a [f64],
    /// An external torque at each entry (N·m) beside the load's gravity, held over the interval (empty:
    /// none).
    pub external_nm: &'a [f64],
    pub kp: f64,
    /// The first state (the log's first position and speed).
    pub q0_rad: f64,
    pub omega0_rad_s: f64,
}

/// How a replay steps.
#[derive(Debug, Clone, Copy)]
pub struct ReplayOptions {
    pub integration: Integration,
    /// Steps (and firmware updates) per interval between entries (≥ 1).
    pub substeps: u32,
}

/// Replays `log` into `q_out` / `omega_out` (one value per entry: the simulated state at the entry's
/// time, before its step, as BAM records it). A state that stops being finite is an error naming when.
pub fn replay_servo_into(
    servo: &Servo,
    fw: &Firmware,
    load: &Load,
    opts: ReplayOptions,
    log: &ServoLogInputs<'_>,
    q_out: &mut [f64],
    omega_out: &mut [f64],
) -> Result<(), SimError> {
    let n = log.t_s.len();
    for (field, len) in [
        ("goal_position", log.goal_rad.len()),
        ("torque_enable", log.torque_enable.len()),
        ("vin", log.vin_v.len()),
        ("q_out", q_out.len()),
        ("omega_out", omega_out.len()),
    ] {
        if len != n {
            return Err(SimError::input(field, format!("{len} values for {n} timestamps")));
        }
    }
    if !log.external_nm.is_empty() && log.external_nm.len() != n {
        return Err(SimError::input(
            "external_torque",
            format!("{} values for {n} timestamps (or none)", log.external_nm.len()),
        ));
    }
    if let Some(i) = log.external_nm.iter().position(|v| !v.is_finite()) {
        return Err(SimError::input(
            format!("external_torque[{i}]"),
            format!("{}; it must be finite", Num(log.external_nm[i])),
        ));
    }
    check_times("timestamp", log.t_s)?;
    if opts.substeps == 0 {
        return Err(SimError::input("substeps", "0; it must be >= 1"));
    }
    if !(log.kp > 0.0) || !log.kp.is_finite() {
        return Err(SimError::input(
            "kp",
            format!("{}; it must be finite and > 0", Num(log.kp)),
        ));
    }
    for (field, v) in [("position[0]", log.q0_rad), ("speed[0]", log.omega0_rad_s)] {
        if !v.is_finite() {
            return Err(SimError::input(field, format!("{}; it must be finite", Num(v))));
        }
    }
    if let Some(i) = log.vin_v.iter().position(|v| !(*v > 0.0) || !v.is_finite()) {
        return Err(SimError::input(
            format!("vin[{i}]"),
            format!("{} V; the supply voltage must be finite and > 0", Num(log.vin_v[i])),
        ));
    }
    if let Some(i) = log.goal_rad.iter().position(|v| !v.is_finite()) {
        return Err(SimError::input(
            format!("goal_position[{i}]"),
            format!("{}; it must be finite", Num(log.goal_rad[i])),
        ));
    }
    let inertia = servo.inertia(load);
    if !(inertia > 0.0) || !inertia.is_finite() {
        return Err(SimError::input(
            "inertia",
            format!(
                "{} kg*m^2 (the load's {} and the armature {}); the total must be finite and > 0",
                Num(inertia),
                Num(load.inertia_kg_m2),
                Num(servo.values()[2])
            ),
        ));
    }
    let mut s = ServoState {
        q_rad: log.q0_rad,
        omega_rad_s: log.omega0_rad_s,
    };
    let m = opts.substeps as f64;
    for i in 0..n {
        q_out[i] = s.q_rad;
        omega_out[i] = s.omega_rad_s;
        if i + 1 == n {
            break;
        }
        let h = (log.t_s[i + 1] - log.t_s[i]) / m;
        let u = ServoInput {
            goal_rad: log.goal_rad[i],
            kp: log.kp,
            vin_v: log.vin_v[i],
            torque_enable: log.torque_enable[i],
            external_nm: log.external_nm.get(i).copied().unwrap_or(0.0),
        };
        for _ in 0..opts.substeps {
            servo.step(fw, load, opts.integration, &mut s, &u, h);
        }
        if !s.q_rad.is_finite() || !s.omega_rad_s.is_finite() {
            return Err(SimError::NonFinite {
                t_s: log.t_s[i + 1],
                last_good_t_s: log.t_s[i],
                what: "the servo's angle or speed".into(),
            });
        }
    }
    Ok(())
}

/// The mean absolute difference of `simulated` and `logged` (BAM's score of a replay).
pub fn mean_absolute_error(simulated: &[f64], logged: &[f64]) -> f64 {
    let n = simulated.len().min(logged.len());
    simulated.iter().zip(logged).map(|(a, b)| (a - b).abs()).sum::<f64>() / n as f64
}

//! The servo actuator's replay (core `servo`, sim `servo`): arrays in, arrays out.

use frictionlab_core::servo::{Firmware, Integration, Load, Servo, ServoInput, ServoState, SERVO_PARAMETERS};
use frictionlab_sim::motion::MotionOptions;
use frictionlab_sim::servo::{
    longest_coupled_step, replay_servo_into, replay_servo_with_model_into, ModelFriction, ReplayOptions, ServoLogInputs,
};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;

use crate::error::{param, sim, InputError};
use crate::model::{match_model, rows_of, with_model, Friction, ParameterRows};

/// The servo's identified parameters, in the order `servo_replay` takes them, with their units.
#[pyfunction]
pub fn servo_parameters() -> ParameterRows {
    rows_of(&SERVO_PARAMETERS)
}

/// The servo of `values` (in `SERVO_PARAMETERS`' order) and the firmware's `(error_gain, max_duty,
/// max_current)`, checked.
fn servo_and_firmware(values: &PyReadonlyArray1<'_, f64>, firmware: (f64, f64, f64)) -> PyResult<(Servo, Firmware)> {
    let v = values.as_slice()?;
    let arr: [f64; 15] = v.try_into().map_err(|_| {
        InputError::new_err(format!(
            "invalid values: {} numbers, the servo has {}",
            v.len(),
            SERVO_PARAMETERS.len()
        ))
    })?;
    let servo = Servo::from_values(arr).map_err(param)?;
    let fw = Firmware::new(firmware.0, firmware.1, firmware.2).map_err(param)?;
    Ok((servo, fw))
}

/// Checks a servo's values and a family's firmware constants (the core's named errors).
#[pyfunction]
pub fn servo_check(values: PyReadonlyArray1<'_, f64>, firmware: (f64, f64, f64)) -> PyResult<()> {
    servo_and_firmware(&values, firmware).map(|_| ())
}

fn integration(name: &str) -> PyResult<Integration> {
    match name {
        "semi-implicit" => Ok(Integration::SemiImplicit),
        "bam" => Ok(Integration::Bam),
        other => Err(InputError::new_err(format!(
            "invalid integration = {other:?}: expected \"semi-implicit\" or \"bam\""
        ))),
    }
}

/// `(q, omega)` at a log's entries.
type Trajectory<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// Replays one log: `(q, omega)` at the entries' times.
#[pyfunction]
#[pyo3(signature = (values, firmware, load, t, goal, torque_enable, vin, kp, q0, omega0, integration_name="semi-implicit", substeps=1, external=None, friction=None, initial_states=None))]
#[allow(clippy::too_many_arguments)]
pub fn servo_replay<'py>(
    py: Python<'py>,
    values: PyReadonlyArray1<'py, f64>,
    firmware: (f64, f64, f64),
    load: (f64, f64),
    t: PyReadonlyArray1<'py, f64>,
    goal: PyReadonlyArray1<'py, f64>,
    torque_enable: PyReadonlyArray1<'py, bool>,
    vin: PyReadonlyArray1<'py, f64>,
    kp: f64,
    q0: f64,
    omega0: f64,
    integration_name: &str,
    substeps: u32,
    external: Option<PyReadonlyArray1<'py, f64>>,
    friction: Option<PyRef<'py, Friction>>,
    initial_states: Option<Vec<f64>>,
) -> PyResult<Trajectory<'py>> {
    let (servo, fw) = servo_and_firmware(&values, firmware)?;
    if load.0.is_nan() || load.0 < 0.0 || !load.0.is_finite() || !load.1.is_finite() {
        return Err(InputError::new_err(format!(
            "invalid load = ({}, {}): inertia >= 0 and gravity torque finite",
            load.0, load.1
        )));
    }
    let load = Load {
        inertia_kg_m2: load.0,
        gravity_nm: load.1,
    };
    let opts = ReplayOptions {
        integration: integration(integration_name)?,
        substeps,
    };
    let log = ServoLogInputs {
        t_s: t.as_slice()?,
        goal_rad: goal.as_slice()?,
        torque_enable: torque_enable.as_slice()?,
        vin_v: vin.as_slice()?,
        external_nm: match &external {
            Some(e) => e.as_slice()?,
            None => &[],
        },
        kp,
        q0_rad: q0,
        omega0_rad_s: omega0,
    };
    let n = log.t_s.len();
    let (mut q, mut w) = (vec![0.0; n], vec![0.0; n]);
    match &friction {
        None => replay_servo_into(&servo, &fw, &load, opts, &log, &mut q, &mut w),
        Some(f) => with_model!(&f.inner, m => {
            let beside = ModelFriction {
                model: m,
                initial_states: initial_states.as_deref(),
                max_rate_times_step: MotionOptions::default().max_rate_times_step,
            };
            replay_servo_with_model_into(&servo, &fw, &load, opts, &beside, &log, &mut q, &mut w)
        }),
    }
    .map_err(sim)?;
    Ok((PyArray1::from_vec(py, q), PyArray1::from_vec(py, w)))
}

/// One step's `(motor torque, friction)` (N·m) at angle `q` and speed `omega` with the external torque
/// and inertia a host computed (MuJoCo's gravity and mass matrix): the core's `Servo::torques_with`.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn servo_torques(
    values: PyReadonlyArray1<'_, f64>,
    firmware: (f64, f64, f64),
    goal: f64,
    kp: f64,
    vin: f64,
    torque_enable: bool,
    q: f64,
    omega: f64,
    external: f64,
    inertia: f64,
    h: f64,
) -> PyResult<(f64, f64)> {
    let (servo, fw) = servo_and_firmware(&values, firmware)?;
    if [inertia, h, vin].iter().any(|x| x.is_nan() || *x <= 0.0) {
        return Err(InputError::new_err(format!(
            "invalid step: inertia = {inertia}, h = {h}, vin = {vin}; each must be > 0"
        )));
    }
    let s = ServoState {
        q_rad: q,
        omega_rad_s: omega,
    };
    let u = ServoInput {
        goal_rad: goal,
        kp,
        vin_v: vin,
        torque_enable,
        external_nm: 0.0,
    };
    let t = servo.torques_with(&fw, &s, &u, external, inertia, h);
    Ok((t.motor_nm, t.friction_nm))
}

/// The longest step (s) at which a joint of inertia `j` explicitly coupled to a friction of presliding
/// stiffness `k` and damping `c` stays stable with a margin of 2 (the sim crate's `longest_coupled_step`).
#[pyfunction]
pub fn servo_coupled_step(k: f64, c: f64, j: f64) -> f64 {
    longest_coupled_step(k, c, j)
}

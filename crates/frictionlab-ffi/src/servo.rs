//! A servo actuator's torques behind the C ABI: what a physics engine that integrates the joint
//! itself (a MuJoCo actuator plugin: `examples/mujoco/`) asks of the core's [`Servo`] each step.
//! The instance holds the checked parameters (no state: the servo's friction is the budget, from
//! the step's torques); the call is the core's `Servo::torques_with`, the code the replay runs.
use core::ffi::{c_int, c_void};
use core::mem::{align_of, size_of};

use frictionlab_core::servo::{Firmware, Servo, ServoInput, ServoState, SERVO_PARAMETERS};

use crate::instance::{guard, FlStatus};

/// The number of a servo's parameters (`fl_servo_init`'s `values`, in the order
/// `fl_servo_parameter_name` gives).
pub const FL_SERVO_PARAMETERS: usize = 15;

/// One step's inputs: the firmware's goal and gain, the supply, whether the torque is on.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlServoInput {
    pub goal_rad: f64,
    /// The firmware's gain (the register's value).
    pub kp: f64,
    pub vin_v: f64,
    /// 0: the torque is off (the servo is limp).
    pub torque_enable: c_int,
}

/// One step's torques at the output (N·m) and the duty the firmware applied.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FlServoTorques {
    pub duty: f64,
    pub motor_nm: f64,
    pub friction_nm: f64,
}

const SERVO_MAGIC: u64 = 0x666c_7365_7276_6f31; // "flservo1"

#[repr(C, align(16))]
struct ServoInstance {
    magic: u64,
    servo: Servo,
    firmware: Firmware,
}

/// Bytes an instance needs (16-byte aligned).
#[no_mangle]
pub extern "C" fn fl_servo_size() -> usize {
    size_of::<ServoInstance>()
}

/// The name of parameter `i` (a NUL-terminated string, static), or null past the last.
#[no_mangle]
pub extern "C" fn fl_servo_parameter_name(i: usize) -> *const core::ffi::c_char {
    const NAMES: [&core::ffi::CStr; FL_SERVO_PARAMETERS] = [
        c"kt",
        c"resistance",
        c"armature",
        c"q_offset",
        c"coulomb",
        c"stribeck",
        c"stribeck_speed",
        c"stribeck_exponent",
        c"viscous",
        c"load_motor",
        c"load_external",
        c"load_motor_stribeck",
        c"load_external_stribeck",
        c"quad_motor",
        c"quad_external",
    ];
    NAMES.get(i).map_or(core::ptr::null(), |n| n.as_ptr())
}

/// A servo family's firmware constants (frictionlab's `MOTORS`: BAM's measurements).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlServoFirmware {
    /// Duty per unit of the firmware's gain per radian of error.
    pub error_gain: f64,
    /// The duty's limit, in (0, 1].
    pub max_duty: f64,
    /// The firmware's current limit (A) (infinity: none).
    pub max_current_a: f64,
}

/// The servo and firmware of the C arguments, or the first refused value's number as
/// `fl_servo_first_invalid` gives it, or a negative status.
unsafe fn servo_of(
    values: *const f64,
    n_values: usize,
    firmware: *const FlServoFirmware,
) -> Result<(Servo, Firmware), c_int> {
    if values.is_null() || firmware.is_null() {
        return Err(FlStatus::NullPointer as c_int);
    }
    if n_values != FL_SERVO_PARAMETERS {
        return Err(FlStatus::InvalidParameter as c_int);
    }
    let mut v = [0.0; FL_SERVO_PARAMETERS];
    v.copy_from_slice(core::slice::from_raw_parts(values, n_values));
    let servo = Servo::from_values(v).map_err(|e| {
        SERVO_PARAMETERS
            .iter()
            .position(|p| p.name == e.field)
            .map_or(0, |i| i as c_int)
    })?;
    let fw = &*firmware;
    let firmware = Firmware::new(fw.error_gain, fw.max_duty, fw.max_current_a).map_err(|e| {
        let which = ["error_gain", "max_duty", "max_current"]
            .iter()
            .position(|f| *f == e.field);
        (FL_SERVO_PARAMETERS + which.unwrap_or(0)) as c_int
    })?;
    Ok((servo, firmware))
}

/// Which value `fl_servo_init` would refuse: the index of the first parameter out of its range (in
/// `fl_servo_parameter_name`'s order), `FL_SERVO_PARAMETERS` + 0, 1, 2 for the firmware's error gain,
/// duty limit and current limit, -1 if none is (a host names the field in its message), or a
/// negative status for a null pointer or a count other than `FL_SERVO_PARAMETERS`.
#[no_mangle]
pub unsafe extern "C" fn fl_servo_first_invalid(
    values: *const f64,
    n_values: usize,
    firmware: *const FlServoFirmware,
) -> c_int {
    guard(FlStatus::Internal as c_int, || {
        match servo_of(values, n_values, firmware) {
            Ok(_) => -1,
            Err(e) => e,
        }
    })
}

/// A servo of the `n_values` (= `FL_SERVO_PARAMETERS`) `values` and its family's `*firmware` into
/// `mem`; `FL_STATUS_INVALID_PARAMETER` for a value the core refuses (its rules: frictionlab's
/// `SERVO_PARAMETERS`; `fl_servo_first_invalid` says which).
#[no_mangle]
pub unsafe extern "C" fn fl_servo_init(
    mem: *mut c_void,
    len: usize,
    values: *const f64,
    n_values: usize,
    firmware: *const FlServoFirmware,
) -> c_int {
    guard(FlStatus::Internal as c_int, || {
        if mem.is_null() {
            return FlStatus::NullPointer as c_int;
        }
        if len < size_of::<ServoInstance>() {
            return FlStatus::MemoryTooSmall as c_int;
        }
        if (mem as usize) % align_of::<ServoInstance>() != 0 {
            return FlStatus::Misaligned as c_int;
        }
        let (servo, firmware) = match servo_of(values, n_values, firmware) {
            Ok(sf) => sf,
            Err(e) if e >= 0 => return FlStatus::InvalidParameter as c_int,
            Err(status) => return status,
        };
        core::ptr::write(
            mem as *mut ServoInstance,
            ServoInstance {
                magic: SERVO_MAGIC,
                servo,
                firmware,
            },
        );
        FlStatus::Ok as c_int
    })
}

/// One step's torques into `*out` at angle `q_rad` and speed `omega_rad_s` under `*input`, with the
/// external torque on the joint `external_nm` (gravity and anything else the host applies: the
/// load-dependent friction grows with it), the joint's total inertia `inertia_kg_m2` and the host's
/// step `h_s` (the friction is the torque that would stop the joint within it, clipped to the
/// budget). Non-finite or non-positive inertia, step or supply: `FL_STATUS_INVALID_PARAMETER`; a
/// non-finite angle, speed, goal, gain or external torque: `FL_STATUS_NON_FINITE_INPUT` (`*out`
/// untouched in both).
#[no_mangle]
#[allow(clippy::too_many_arguments)]
pub unsafe extern "C" fn fl_servo_torques(
    mem: *const c_void,
    q_rad: f64,
    omega_rad_s: f64,
    input: *const FlServoInput,
    external_nm: f64,
    inertia_kg_m2: f64,
    h_s: f64,
    out: *mut FlServoTorques,
) -> c_int {
    guard(FlStatus::Internal as c_int, || {
        if mem.is_null() || input.is_null() || out.is_null() {
            return FlStatus::NullPointer as c_int;
        }
        if (mem as usize) % align_of::<ServoInstance>() != 0 {
            return FlStatus::Misaligned as c_int;
        }
        let inst = &*(mem as *const ServoInstance);
        if inst.magic != SERVO_MAGIC {
            return FlStatus::NotInitialised as c_int;
        }
        let u = &*input;
        let positive = |x: f64| x > 0.0 && x.is_finite();
        if !(positive(inertia_kg_m2) && positive(h_s) && positive(u.vin_v)) {
            return FlStatus::InvalidParameter as c_int;
        }
        if ![q_rad, omega_rad_s, u.goal_rad, u.kp, external_nm]
            .iter()
            .all(|x| x.is_finite())
        {
            return FlStatus::NonFiniteInput as c_int;
        }
        let s = ServoState { q_rad, omega_rad_s };
        let input = ServoInput {
            goal_rad: u.goal_rad,
            kp: u.kp,
            vin_v: u.vin_v,
            torque_enable: u.torque_enable != 0,
            external_nm: 0.0,
        };
        let t = inst
            .servo
            .torques_with(&inst.firmware, &s, &input, external_nm, inertia_kg_m2, h_s);
        *out = FlServoTorques {
            duty: t.duty,
            motor_nm: t.motor_nm,
            friction_nm: t.friction_nm,
        };
        FlStatus::Ok as c_int
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_names_are_the_cores() {
        assert_eq!(SERVO_PARAMETERS.len(), FL_SERVO_PARAMETERS);
        for (i, p) in SERVO_PARAMETERS.iter().enumerate() {
            let name = unsafe { core::ffi::CStr::from_ptr(fl_servo_parameter_name(i)) };
            assert_eq!(name.to_str().unwrap(), p.name);
        }
        assert!(fl_servo_parameter_name(FL_SERVO_PARAMETERS).is_null());
    }

    #[test]
    fn the_first_invalid_value_is_named_by_its_index() {
        let mut v = [0.0; FL_SERVO_PARAMETERS];
        v[0] = 0.4;
        v[1] = 4.0;
        v[6] = 1.0;
        v[7] = 1.0;
        let first = |v: &[f64; FL_SERVO_PARAMETERS], max_duty| {
            let fw = FlServoFirmware {
                error_gain: 0.003,
                max_duty,
                max_current_a: 1.75,
            };
            unsafe { fl_servo_first_invalid(v.as_ptr(), v.len(), &fw) }
        };
        assert_eq!(first(&v, 1.0), -1);
        assert_eq!(first(&v, 1.5), FL_SERVO_PARAMETERS as c_int + 1);
        v[8] = -1.0;
        assert_eq!(first(&v, 1.0), 8);
        v[1] = f64::NAN;
        assert_eq!(first(&v, 1.0), 1);
    }
}

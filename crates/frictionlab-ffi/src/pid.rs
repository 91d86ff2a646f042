//! PD/PID behind the C ABI.
use core::ffi::{c_int, c_void};

use crate::instance::*;

// ------------------------------------------------------------------------------------- PID

/// Bytes of state a PID instance needs (16-byte aligned).
#[no_mangle]
pub extern "C" fn fl_pid_size() -> usize {
    size_of::<Instance<Pid>>()
}

/// PID `u = kp e + ki ∫e dt + kd ė` (kd on the error's rate: the setpoint's velocity minus the
/// measured one), sampled every `sample_s`.
#[no_mangle]
pub unsafe extern "C" fn fl_pid_init(mem: *mut c_void, len: usize, kp: f64, ki: f64, kd: f64, sample_s: f64) -> c_int {
    init_with::<F64, _>(mem, len, sample_s, || {
        Pid::new(kp, ki, kd, None).map_err(|_| FlStatus::InvalidParameter)
    })
}

/// One sample: the force in newtons. On an error the last finite force (0 before the first), with the
/// status in `fl_last_status`.
#[no_mangle]
pub unsafe extern "C" fn fl_pid_step(mem: *mut c_void, m: *const FlMeasurement, r: *const FlSetpoint) -> f64 {
    step_value::<F64, Pid>(mem, m, r)
}

/// One sample, the force into `*u_out` (the last finite one on an error), the status returned.
#[no_mangle]
pub unsafe extern "C" fn fl_pid_step_checked(
    mem: *mut c_void,
    m: *const FlMeasurement,
    r: *const FlSetpoint,
    u_out: *mut f64,
) -> c_int {
    step_checked::<F64, Pid>(mem, m, r, u_out, false)
}

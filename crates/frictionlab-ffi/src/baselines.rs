//! The drives' everyday compensators behind the C ABI: the disturbance observer and the friction
//! feed-forward (the core's `control::dob` and `control::feedforward`), with the same conventions as
//! the PID's: state in caller memory, a status for every misuse, the last finite force on an error.
use core::ffi::{c_int, c_void};

use frictionlab_core::control::{Dob, FrictionFeedforward};
use frictionlab_core::stribeck::ExponentialStribeck;

use crate::instance::*;

// ------------------------------------------------------------------------------- observer

/// Bytes of state a disturbance-observer instance needs (16-byte aligned).
#[no_mangle]
pub extern "C" fn fl_dob_size() -> usize {
    size_of::<Instance<Dob>>()
}

/// The disturbance observer on a PD, `u = kp e + kd ė + mass ẍ_d + d̂`, `d̂ = Q (u − mass s v̂)` with
/// `Q = W/(s+W)` (`order` 1) or `W²/(s+W)²` (`order` 2), `W = cutoff_rad_per_s`, discretised exactly
/// for `sample_s`; the observer's `u` is its own last command. Invalid: a gain < 0, a mass or a cut-off
/// ≤ 0, an order not 1 or 2, or `cutoff_rad_per_s * sample_s` not below π.
#[no_mangle]
#[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN must fail the check too
pub unsafe extern "C" fn fl_dob_init(
    mem: *mut c_void,
    len: usize,
    kp: f64,
    kd: f64,
    mass_kg: f64,
    cutoff_rad_per_s: f64,
    order: c_int,
    sample_s: f64,
) -> c_int {
    init_with::<F64, _>(mem, len, sample_s, || {
        if !(cutoff_rad_per_s * sample_s < core::f64::consts::PI) || !(1..=2).contains(&order) {
            return Err(FlStatus::InvalidParameter);
        }
        Dob::new(kp, kd, mass_kg, cutoff_rad_per_s, order as u8).map_err(|_| FlStatus::InvalidParameter)
    })
}

/// One sample: the force in newtons. On an error the last finite force (0 before the first), with the
/// status in `fl_last_status`.
#[no_mangle]
pub unsafe extern "C" fn fl_dob_step(mem: *mut c_void, m: *const FlMeasurement, r: *const FlSetpoint) -> f64 {
    step_value::<F64, Dob>(mem, m, r)
}

/// One sample, the force into `*u_out` (the last finite one on an error), the status returned.
#[no_mangle]
pub unsafe extern "C" fn fl_dob_step_checked(
    mem: *mut c_void,
    m: *const FlMeasurement,
    r: *const FlSetpoint,
    u_out: *mut f64,
) -> c_int {
    step_checked::<F64, Dob>(mem, m, r, u_out, false)
}

// --------------------------------------------------------------------------- feed-forward

type Feedforward = FrictionFeedforward<ExponentialStribeck>;

/// Bytes of state a friction feed-forward instance needs (16-byte aligned).
#[no_mangle]
pub extern "C" fn fl_feedforward_size() -> usize {
    size_of::<Instance<Feedforward>>()
}

/// Friction feed-forward on a PD, `u = kp e + kd ė + mass ẍ_d + s(|ẋ_d|) σ_δ(ẋ_d) + viscous ẋ_d`, s the
/// exponential Stribeck curve `F_C + (F_S − F_C) e^{−|v/V_S|^shape}`, `σ_δ(v) = clamp(v/δ, −1, 1)` with
/// δ = `band_m_per_s` (0: the bare sign). Invalid: a gain, mass, viscous level or band < 0, a curve the
/// core refuses (F_S < F_C, V_S ≤ 0, …).
#[no_mangle]
pub unsafe extern "C" fn fl_feedforward_init(
    mem: *mut c_void,
    len: usize,
    kp: f64,
    kd: f64,
    mass_kg: f64,
    coulomb_n: f64,
    static_n: f64,
    stribeck_velocity_m_per_s: f64,
    shape: f64,
    viscous_n_s_per_m: f64,
    band_m_per_s: f64,
    sample_s: f64,
) -> c_int {
    init_with::<F64, _>(mem, len, sample_s, || {
        let curve = ExponentialStribeck::new(coulomb_n, static_n, stribeck_velocity_m_per_s, shape)
            .map_err(|_| FlStatus::InvalidParameter)?;
        FrictionFeedforward::new(kp, kd, mass_kg, curve, viscous_n_s_per_m, band_m_per_s)
            .map_err(|_| FlStatus::InvalidParameter)
    })
}

/// One sample: the force in newtons. On an error the last finite force (0 before the first), with the
/// status in `fl_last_status`.
#[no_mangle]
pub unsafe extern "C" fn fl_feedforward_step(mem: *mut c_void, m: *const FlMeasurement, r: *const FlSetpoint) -> f64 {
    step_value::<F64, Feedforward>(mem, m, r)
}

/// One sample, the force into `*u_out` (the last finite one on an error), the status returned.
#[no_mangle]
pub unsafe extern "C" fn fl_feedforward_step_checked(
    mem: *mut c_void,
    m: *const FlMeasurement,
    r: *const FlSetpoint,
    u_out: *mut f64,
) -> c_int {
    step_checked::<F64, Feedforward>(mem, m, r, u_out, false)
}

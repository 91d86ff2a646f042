//! The controllers in single precision end to end behind the C ABI (`fl_X_sp_*`): `float` in and
//! out, the time a sample counter, for a drive whose FPU has no double precision (a Cortex-M4F). A
//! step's call graph holds no double-precision arithmetic (`tests/test_cortex_m.py` checks the
//! disassembly of the thumbv7em build); `init` may convert, once. The core's
//! [`ControllerF32`] twins: [`PidF32`], [`DobF32`],
//! [`FeedforwardF32`] and the adaptive compensator's single-precision law. The conventions are the
//! others' (state in caller memory, a status for every misuse, the last finite force on an error).
use core::ffi::{c_int, c_void};

use frictionlab_core::control::{
    AdaptiveGmsF32, ControllerF32, Dob, DobF32, FeedforwardF32, FrictionFeedforward, MeasurementF32, Pid, PidF32,
    SetpointF32,
};
use frictionlab_core::stribeck::ExponentialStribeck;

use crate::adaptive::{design_params, FlAdaptiveGmsDesign};
use crate::instance::*;

/// What the drive measures at sample `sample` (its time `sample · T_s`), in single precision.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlMeasurementF32 {
    pub sample: u32,
    pub x_m: f32,
    pub v_m_per_s: f32,
}

/// The desired motion at a sample, in single precision.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlSetpointF32 {
    pub x_m: f32,
    pub v_m_per_s: f32,
    pub a_m_per_s2: f32,
}

/// The fields before the controller, as [`Header`]'s first two (so `fl_last_status` reads either).
#[repr(C)]
struct HeaderF32 {
    magic: u64,
    status: c_int,
    faulted: c_int,
    sample_s: f32,
    last_u: f32,
}

#[repr(C, align(16))]
struct InstanceF32<C: ControllerF32> {
    head: HeaderF32,
    ctrl: C,
    state: C::State,
}

/// A single-precision controller the C ABI offers, with its instances' tag.
pub(crate) trait KindF32: ControllerF32 {
    const MAGIC: u64;
}
impl KindF32 for PidF32 {
    const MAGIC: u64 = 0x464c_5f50_4944_0032;
}
impl KindF32 for DobF32 {
    const MAGIC: u64 = 0x464c_5f44_4f42_0032;
}
impl KindF32 for FeedforwardF32 {
    const MAGIC: u64 = 0x464c_5f46_4657_0032;
}
impl KindF32 for AdaptiveGmsF32 {
    const MAGIC: u64 = 0x464c_5f41_4433_0032;
}

/// Every single-precision kind's tag (for `fl_last_status`).
pub(crate) const MAGICS_F32: [u64; 4] = [
    PidF32::MAGIC,
    DobF32::MAGIC,
    FeedforwardF32::MAGIC,
    <AdaptiveGmsF32 as KindF32>::MAGIC,
];

unsafe fn init_f32<C: KindF32>(
    mem: *mut c_void,
    len: usize,
    sample_s: f32,
    build: impl FnOnce() -> Result<C, FlStatus>,
) -> c_int {
    guard(FlStatus::Internal as c_int, || {
        let ctrl = match build() {
            Ok(c) => c,
            Err(e) => return e as c_int,
        };
        if mem.is_null() {
            return FlStatus::NullPointer as c_int;
        }
        if len < size_of::<InstanceF32<C>>() {
            return FlStatus::MemoryTooSmall as c_int;
        }
        if (mem as usize) % align_of::<InstanceF32<C>>() != 0 {
            return FlStatus::Misaligned as c_int;
        }
        if !(sample_s > 0.0 && sample_s.is_finite()) {
            return FlStatus::InvalidParameter as c_int;
        }
        let state = ctrl.initial_state();
        let inst = InstanceF32 {
            head: HeaderF32 {
                magic: C::MAGIC,
                status: FlStatus::Ok as c_int,
                faulted: 0,
                sample_s,
                last_u: 0.0,
            },
            ctrl,
            state,
        };
        core::ptr::write(mem as *mut InstanceF32<C>, inst);
        FlStatus::Ok as c_int
    })
}

/// One checked step behind the panic guard. Inlined, with all it calls, into each `fl_X_sp_step*`
/// entry point: a drive calls one function, not a chain (the compiler's own choice varied with the
/// law's size, by twenty instructions a step on a Cortex-M4F).
#[inline(always)]
unsafe fn step_f32<C: KindF32>(
    mem: *mut c_void,
    m: *const FlMeasurementF32,
    r: *const FlSetpointF32,
    u_out: *mut f32,
) -> c_int {
    guard(FlStatus::Internal as c_int, || {
        step_f32_unguarded::<C>(mem, m, r, u_out)
    })
}

#[inline(always)]
unsafe fn step_f32_unguarded<C: KindF32>(
    mem: *mut c_void,
    m: *const FlMeasurementF32,
    r: *const FlSetpointF32,
    u_out: *mut f32,
) -> c_int {
    if mem.is_null() {
        return FlStatus::NullPointer as c_int;
    }
    if (mem as usize) % align_of::<InstanceF32<C>>() != 0 {
        return FlStatus::Misaligned as c_int;
    }
    let inst = &mut *(mem as *mut InstanceF32<C>);
    if inst.head.magic != C::MAGIC {
        return FlStatus::NotInitialised as c_int;
    }
    let status = if m.is_null() || r.is_null() {
        FlStatus::NullPointer
    } else if inst.head.faulted != 0 {
        FlStatus::Faulted
    } else {
        let (m, r) = (&*m, &*r);
        if !all_finite([m.x_m, m.v_m_per_s, r.x_m, r.v_m_per_s, r.a_m_per_s2]) {
            FlStatus::NonFiniteInput
        } else {
            let meas = MeasurementF32 {
                sample: m.sample,
                x_m: m.x_m,
                v_m_per_s: m.v_m_per_s,
            };
            let sp = SetpointF32 {
                x_m: r.x_m,
                v_m_per_s: r.v_m_per_s,
                a_m_per_s2: r.a_m_per_s2,
            };
            let mut terms = [0.0f32; 8];
            let (u, finite) = inst
                .ctrl
                .step_checked_f32(&mut inst.state, &meas, &sp, inst.head.sample_s, &mut terms);
            #[cfg(feature = "scratch-double")]
            let u = (u as f64 * core::hint::black_box(1.0f64)) as f32;
            if finite {
                inst.head.last_u = u;
                FlStatus::Ok
            } else {
                inst.head.faulted = 1;
                FlStatus::Faulted
            }
        }
    };
    inst.head.status = status as c_int;
    if !u_out.is_null() {
        *u_out = inst.head.last_u;
    }
    status as c_int
}

/// Whether every value is finite, as one sum: `x − x` is 0 for a finite `x` and NaN for an infinite or
/// NaN one, and a sum with a NaN term is NaN (on an M4F, a dozen instructions for five values where
/// five separate tests take twenty).
#[inline(always)]
#[allow(clippy::eq_op)] // x − x is the point: 0 exactly when x is finite
fn all_finite<const N: usize>(values: [f32; N]) -> bool {
    let mut acc = values[0] - values[0];
    for x in &values[1..] {
        acc += x - x;
    }
    acc == 0.0
}

#[inline(always)]
unsafe fn step_value_f32<C: KindF32>(mem: *mut c_void, m: *const FlMeasurementF32, r: *const FlSetpointF32) -> f32 {
    let mut u = 0.0f32;
    step_f32::<C>(mem, m, r, &mut u);
    u
}

/// Bytes of state a single-precision PID instance needs (16-byte aligned).
#[no_mangle]
pub extern "C" fn fl_pid_sp_size() -> usize {
    size_of::<InstanceF32<PidF32>>()
}

/// One sample of the single-precision PID: the force in newtons (the last finite one on an
/// error, with the status in `fl_last_status`).
#[no_mangle]
pub unsafe extern "C" fn fl_pid_sp_step(mem: *mut c_void, m: *const FlMeasurementF32, r: *const FlSetpointF32) -> f32 {
    step_value_f32::<PidF32>(mem, m, r)
}

/// One sample of the single-precision PID, the force into `*u_out` (the last finite one on an
/// error), the status returned.
#[no_mangle]
pub unsafe extern "C" fn fl_pid_sp_step_checked(
    mem: *mut c_void,
    m: *const FlMeasurementF32,
    r: *const FlSetpointF32,
    u_out: *mut f32,
) -> c_int {
    step_f32::<PidF32>(mem, m, r, u_out)
}

/// Bytes of state a single-precision disturbance observer instance needs (16-byte aligned).
#[no_mangle]
pub extern "C" fn fl_dob_sp_size() -> usize {
    size_of::<InstanceF32<DobF32>>()
}

/// One sample of the single-precision disturbance observer: the force in newtons (the last finite one on an
/// error, with the status in `fl_last_status`).
#[no_mangle]
pub unsafe extern "C" fn fl_dob_sp_step(mem: *mut c_void, m: *const FlMeasurementF32, r: *const FlSetpointF32) -> f32 {
    step_value_f32::<DobF32>(mem, m, r)
}

/// One sample of the single-precision disturbance observer, the force into `*u_out` (the last finite one on an
/// error), the status returned.
#[no_mangle]
pub unsafe extern "C" fn fl_dob_sp_step_checked(
    mem: *mut c_void,
    m: *const FlMeasurementF32,
    r: *const FlSetpointF32,
    u_out: *mut f32,
) -> c_int {
    step_f32::<DobF32>(mem, m, r, u_out)
}

/// Bytes of state a single-precision friction feed-forward instance needs (16-byte aligned).
#[no_mangle]
pub extern "C" fn fl_feedforward_sp_size() -> usize {
    size_of::<InstanceF32<FeedforwardF32>>()
}

/// One sample of the single-precision friction feed-forward: the force in newtons (the last finite one on an
/// error, with the status in `fl_last_status`).
#[no_mangle]
pub unsafe extern "C" fn fl_feedforward_sp_step(
    mem: *mut c_void,
    m: *const FlMeasurementF32,
    r: *const FlSetpointF32,
) -> f32 {
    step_value_f32::<FeedforwardF32>(mem, m, r)
}

/// One sample of the single-precision friction feed-forward, the force into `*u_out` (the last finite one on an
/// error), the status returned.
#[no_mangle]
pub unsafe extern "C" fn fl_feedforward_sp_step_checked(
    mem: *mut c_void,
    m: *const FlMeasurementF32,
    r: *const FlSetpointF32,
    u_out: *mut f32,
) -> c_int {
    step_f32::<FeedforwardF32>(mem, m, r, u_out)
}

/// Bytes of state a single-precision adaptive GMS compensator instance needs (16-byte aligned).
#[no_mangle]
pub extern "C" fn fl_adaptive_gms_sp_size() -> usize {
    size_of::<InstanceF32<AdaptiveGmsF32>>()
}

/// One sample of the single-precision adaptive GMS compensator: the force in newtons (the last finite one on an
/// error, with the status in `fl_last_status`).
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_gms_sp_step(
    mem: *mut c_void,
    m: *const FlMeasurementF32,
    r: *const FlSetpointF32,
) -> f32 {
    step_value_f32::<AdaptiveGmsF32>(mem, m, r)
}

/// One sample of the single-precision adaptive GMS compensator, the force into `*u_out` (the last finite one on an
/// error), the status returned.
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_gms_sp_step_checked(
    mem: *mut c_void,
    m: *const FlMeasurementF32,
    r: *const FlSetpointF32,
    u_out: *mut f32,
) -> c_int {
    step_f32::<AdaptiveGmsF32>(mem, m, r, u_out)
}

/// The PID `u = kp e + ki ∫e + kd ė` in single precision, sampled every `sample_s`.
#[no_mangle]
pub unsafe extern "C" fn fl_pid_sp_init(
    mem: *mut c_void,
    len: usize,
    kp: f32,
    ki: f32,
    kd: f32,
    sample_s: f32,
) -> c_int {
    init_f32(mem, len, sample_s, || {
        Pid::new(kp as f64, ki as f64, kd as f64, None)
            .map(|p| p.single())
            .map_err(|_| FlStatus::InvalidParameter)
    })
}

/// The disturbance observer (`fl_dob_init`'s law) in single precision, discretised for `sample_s`.
#[no_mangle]
pub unsafe extern "C" fn fl_dob_sp_init(
    mem: *mut c_void,
    len: usize,
    kp: f32,
    kd: f32,
    mass_kg: f32,
    cutoff_rad_per_s: f32,
    order: c_int,
    sample_s: f32,
) -> c_int {
    init_f32(mem, len, sample_s, || {
        if !(1..=2).contains(&order) {
            return Err(FlStatus::InvalidParameter);
        }
        let dob = Dob::new(
            kp as f64,
            kd as f64,
            mass_kg as f64,
            cutoff_rad_per_s as f64,
            order as u8,
        )
        .map_err(|_| FlStatus::InvalidParameter)?;
        dob.single(sample_s as f64).ok_or(FlStatus::InvalidParameter)
    })
}

/// The friction feed-forward (`fl_feedforward_init`'s law) in single precision.
#[no_mangle]
pub unsafe extern "C" fn fl_feedforward_sp_init(
    mem: *mut c_void,
    len: usize,
    kp: f32,
    kd: f32,
    mass_kg: f32,
    coulomb_n: f32,
    static_n: f32,
    stribeck_velocity_m_per_s: f32,
    shape: f32,
    viscous_n_s_per_m: f32,
    band_m_per_s: f32,
    sample_s: f32,
) -> c_int {
    init_f32(mem, len, sample_s, || {
        let curve = ExponentialStribeck::new(
            coulomb_n as f64,
            static_n as f64,
            stribeck_velocity_m_per_s as f64,
            shape as f64,
        )
        .map_err(|_| FlStatus::InvalidParameter)?;
        FrictionFeedforward::new(
            kp as f64,
            kd as f64,
            mass_kg as f64,
            curve,
            viscous_n_s_per_m as f64,
            band_m_per_s as f64,
        )
        .map(|f| f.single())
        .map_err(|_| FlStatus::InvalidParameter)
    })
}

/// The adaptive GMS compensator in single precision end to end, with the design `design` (as
/// `fl_adaptive_gms_f32_init`'s), sampled every `sample_s`.
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_gms_sp_init(
    mem: *mut c_void,
    len: usize,
    design: *const FlAdaptiveGmsDesign,
    sample_s: f32,
) -> c_int {
    init_f32(mem, len, sample_s, || {
        let p = design_params(design)?;
        AdaptiveGmsF32::new(p).map_err(|_| FlStatus::InvalidParameter)
    })
}

/// The adaptive GMS compensator in single precision with the paper's design.
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_gms_sp_init_paper(mem: *mut c_void, len: usize, sample_s: f32) -> c_int {
    init_f32(mem, len, sample_s, || {
        let p = frictionlab_core::control::AdaptiveGmsDesign::paper()
            .params()
            .map_err(|_| FlStatus::InvalidParameter)?;
        AdaptiveGmsF32::new(p).map_err(|_| FlStatus::InvalidParameter)
    })
}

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

/// A single-precision instance: the same layout, init and step as the double-precision one
/// ([`crate::instance::Inst`]), in `f32`.
pub(crate) type InstanceF32<C> = Inst<F32, C>;

/// A single-precision controller the C ABI offers, with its instances' tag.
pub(crate) trait KindF32: ControllerF32 {
    const MAGIC: u64;
}

impl<C: KindF32> Abi<F32> for C {
    const TAG: u64 = C::MAGIC;
    type State = <C as ControllerF32>::State;
    fn start(&self) -> Self::State {
        ControllerF32::initial_state(self)
    }
    fn term_names(&self) -> &'static [&'static str] {
        ControllerF32::term_names(self)
    }
    #[inline(always)]
    fn advance(&self, state: &mut Self::State, m: &FlMeasurementF32, r: &FlSetpointF32, dt: f32, _deferred: bool,
               terms: &mut [f32; MAX_TERMS]) -> Advanced<f32> {
        if !all_finite([m.x_m, m.v_m_per_s, r.x_m, r.v_m_per_s, r.a_m_per_s2]) {
            return Advanced::NonFiniteInput;
        }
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
        let (u, finite) = self.step_checked_f32(state, &meas, &sp, dt, terms);
        #[cfg(feature = "scratch-double")]
        let u = (u as f64 * core::hint::black_box(1.0f64)) as f32;
        Advanced::Force(u, finite)
    }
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
pub(crate) const MAGICS_F32: [u64; 5] = [
    PidF32::MAGIC,
    DobF32::MAGIC,
    FeedforwardF32::MAGIC,
    <AdaptiveGmsF32 as KindF32>::MAGIC,
    <frictionlab_core::control::adaptive_model::AdaptiveModelF32 as KindF32>::MAGIC,
];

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

/// Bytes of state a single-precision PID instance needs (16-byte aligned).
#[no_mangle]
pub extern "C" fn fl_pid_sp_size() -> usize {
    size_of::<InstanceF32<PidF32>>()
}

/// One sample of the single-precision PID: the force in newtons (the last finite one on an
/// error, with the status in `fl_last_status`).
#[no_mangle]
pub unsafe extern "C" fn fl_pid_sp_step(mem: *mut c_void, m: *const FlMeasurementF32, r: *const FlSetpointF32) -> f32 {
    step_value::<F32, PidF32>(mem, m, r)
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
    step_checked::<F32, PidF32>(mem, m, r, u_out, false)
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
    step_value::<F32, DobF32>(mem, m, r)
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
    step_checked::<F32, DobF32>(mem, m, r, u_out, false)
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
    step_value::<F32, FeedforwardF32>(mem, m, r)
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
    step_checked::<F32, FeedforwardF32>(mem, m, r, u_out, false)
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
    step_value::<F32, AdaptiveGmsF32>(mem, m, r)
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
    step_checked::<F32, AdaptiveGmsF32>(mem, m, r, u_out, false)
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
    init_with::<F32, _>(mem, len, sample_s, || {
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
    init_with::<F32, _>(mem, len, sample_s, || {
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
    init_with::<F32, _>(mem, len, sample_s, || {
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
    init_with::<F32, _>(mem, len, sample_s, || {
        let p = design_params(design)?;
        AdaptiveGmsF32::new(p).map_err(|_| FlStatus::InvalidParameter)
    })
}

/// The adaptive GMS compensator in single precision with the paper's design.
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_gms_sp_init_paper(mem: *mut c_void, len: usize, sample_s: f32) -> c_int {
    init_with::<F32, _>(mem, len, sample_s, || {
        let p = frictionlab_core::control::AdaptiveGmsDesign::paper()
            .params()
            .map_err(|_| FlStatus::InvalidParameter)?;
        AdaptiveGmsF32::new(p).map_err(|_| FlStatus::InvalidParameter)
    })
}

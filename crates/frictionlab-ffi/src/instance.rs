//! What every controller's C entry points share: the status codes, the measurement and setpoint
//! types, the generic instance in caller memory (its header, its checks, its init and step), and
//! the panic guard.
#![allow(clippy::missing_safety_doc)]

pub(crate) use core::ffi::{c_char, c_int, c_void};
pub(crate) use core::mem::{align_of, size_of};

pub(crate) use frictionlab_core::control::{
    AdaptiveGms, AdaptiveGmsDesign, AdaptiveGmsF32, AdaptiveGmsParams, Controller, FrictionDrive, GammaShape,
    Measurement, ModelBased, ModelBasedParams, Pid, Setpoint, StickRegressor, MAX_BLOCKS, MAX_ORDER,
};
pub(crate) use frictionlab_core::stribeck::ExponentialStribeck;

/// What every call returns (or records, for the steps that return a force).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlStatus {
    Ok = 0,
    /// A pointer argument was null.
    NullPointer = -1,
    /// The memory handed to `init` is smaller than `fl_X_size()`.
    MemoryTooSmall = -2,
    /// The memory handed to `init` is not 16-byte aligned.
    Misaligned = -3,
    /// A gain or parameter failed validation (non-finite, out of range, sample period ≤ 0).
    InvalidParameter = -4,
    /// The memory does not hold an instance of this controller (never initialised, or another kind).
    NotInitialised = -5,
    /// A measurement or setpoint value was not finite: the state was left as it was.
    NonFiniteInput = -6,
    /// The controller's output or estimates became non-finite: the instance is faulted until re-initialised.
    Faulted = -7,
    /// An unforeseen panic was caught (a bug; please report it).
    Internal = -8,
}

/// What the drive measures at a sample.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlMeasurement {
    pub t_s: f64,
    pub x_m: f64,
    pub v_m_per_s: f64,
}

/// The desired motion at a sample.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlSetpoint {
    pub x_m: f64,
    pub v_m_per_s: f64,
    pub a_m_per_s2: f64,
}

/// Every field before the controller: the same for every kind, so a status reads from any instance.
#[repr(C)]
pub(crate) struct Header {
    pub(crate) magic: u64,
    pub(crate) status: c_int,
    pub(crate) faulted: c_int,
    pub(crate) sample_s: f64,
    pub(crate) last_u: f64,
}

#[repr(C, align(16))]
pub(crate) struct Instance<C: Controller> {
    pub(crate) head: Header,
    pub(crate) ctrl: C,
    pub(crate) state: C::State,
}

/// A controller the C ABI offers, with the tag its instances carry (what tells an initialised
/// instance of this kind from other memory).
pub(crate) trait Kind: Controller {
    const MAGIC: u64;
}

impl Kind for Pid {
    const MAGIC: u64 = 0x464c_5f50_4944_0001;
}
impl Kind for AdaptiveGms {
    const MAGIC: u64 = 0x464c_5f41_4447_0001;
}
impl Kind for AdaptiveGmsF32 {
    const MAGIC: u64 = 0x464c_5f41_4433_0001;
}
impl Kind for frictionlab_core::control::Dob {
    const MAGIC: u64 = 0x464c_5f44_4f42_0001;
}
impl Kind for frictionlab_core::control::FrictionFeedforward<ExponentialStribeck> {
    const MAGIC: u64 = 0x464c_5f46_4657_0001;
}

/// Up to [`MAX_BLOCKS`] block parameters, the first `len` used.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blocks {
    pub(crate) data: [f64; MAX_BLOCKS],
    pub(crate) len: usize,
}

impl AsRef<[f64]> for Blocks {
    fn as_ref(&self) -> &[f64] {
        &self.data[..self.len]
    }
}

#[cfg_attr(target_os = "none", inline(always))]
pub(crate) fn guard<T>(fallback: T, f: impl FnOnce() -> T) -> T {
    #[cfg(not(target_os = "none"))]
    {
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or(fallback)
    }
    #[cfg(target_os = "none")]
    {
        let _ = fallback;
        f()
    }
}

/// `fl_X_init*`: the controller `build` makes (or why it cannot), then the memory and the sample
/// period checked and the instance written; behind the panic guard.
pub(crate) unsafe fn init_with<C: Kind>(
    mem: *mut c_void,
    len: usize,
    sample_s: f64,
    build: impl FnOnce() -> Result<C, FlStatus>,
) -> c_int {
    guard(FlStatus::Internal as c_int, || match build() {
        Ok(c) => init(mem, len, sample_s, c) as c_int,
        Err(e) => e as c_int,
    })
}

pub(crate) unsafe fn init<C: Kind>(mem: *mut c_void, len: usize, sample_s: f64, ctrl: C) -> FlStatus {
    if mem.is_null() {
        return FlStatus::NullPointer;
    }
    if len < size_of::<Instance<C>>() {
        return FlStatus::MemoryTooSmall;
    }
    if (mem as usize) % align_of::<Instance<C>>() != 0 {
        return FlStatus::Misaligned;
    }
    if !(sample_s > 0.0 && sample_s.is_finite()) {
        return FlStatus::InvalidParameter;
    }
    let state = ctrl.initial_state();
    let inst = Instance {
        head: Header {
            magic: C::MAGIC,
            status: FlStatus::Ok as c_int,
            faulted: 0,
            sample_s,
            last_u: 0.0,
        },
        ctrl,
        state,
    };
    core::ptr::write(mem as *mut Instance<C>, inst);
    FlStatus::Ok
}

pub(crate) unsafe fn instance<'a, C: Kind>(mem: *mut c_void) -> Result<&'a mut Instance<C>, FlStatus> {
    if mem.is_null() {
        return Err(FlStatus::NullPointer);
    }
    if (mem as usize) % align_of::<Instance<C>>() != 0 {
        return Err(FlStatus::Misaligned);
    }
    let inst = &mut *(mem as *mut Instance<C>);
    if inst.head.magic != C::MAGIC {
        return Err(FlStatus::NotInitialised);
    }
    Ok(inst)
}

/// `fl_X_step_checked` (`deferred`: `fl_X_step_deferred_checked`, the controller's learning left
/// pending): one sample behind the panic guard, the status returned.
pub(crate) unsafe fn step_checked<C: Kind>(
    mem: *mut c_void,
    m: *const FlMeasurement,
    r: *const FlSetpoint,
    u_out: *mut f64,
    deferred: bool,
) -> c_int {
    guard(FlStatus::Internal as c_int, || {
        step::<C>(mem, m, r, u_out, deferred) as c_int
    })
}

/// `fl_X_finish`: the pending learning applied, the estimates checked, the status returned.
pub(crate) unsafe fn finish_checked<C: Kind>(mem: *mut c_void) -> c_int {
    guard(FlStatus::Internal as c_int, || {
        let inst = match instance::<C>(mem) {
            Ok(i) => i,
            Err(e) => return e as c_int,
        };
        let status = if inst.head.faulted != 0 {
            FlStatus::Faulted
        } else {
            inst.ctrl.finish_step(&mut inst.state);
            if inst.ctrl.state_is_finite(&inst.state) {
                FlStatus::Ok
            } else {
                inst.head.faulted = 1;
                FlStatus::Faulted
            }
        };
        inst.head.status = status as c_int;
        status as c_int
    })
}

/// `fl_X_step`: one sample, the force returned (the last finite one on an error).
pub(crate) unsafe fn step_value<C: Kind>(mem: *mut c_void, m: *const FlMeasurement, r: *const FlSetpoint) -> f64 {
    let mut u = 0.0;
    step_checked::<C>(mem, m, r, &mut u, false);
    u
}

pub(crate) unsafe fn step<C: Kind>(
    mem: *mut c_void,
    m: *const FlMeasurement,
    r: *const FlSetpoint,
    u_out: *mut f64,
    deferred: bool,
) -> FlStatus {
    let inst = match instance::<C>(mem) {
        Ok(i) => i,
        Err(e) => return e,
    };
    let status = if m.is_null() || r.is_null() {
        FlStatus::NullPointer
    } else if inst.head.faulted != 0 {
        FlStatus::Faulted
    } else {
        let (m, r) = (&*m, &*r);
        if !(m.t_s.is_finite()
            && m.x_m.is_finite()
            && m.v_m_per_s.is_finite()
            && r.x_m.is_finite()
            && r.v_m_per_s.is_finite()
            && r.a_m_per_s2.is_finite())
        {
            FlStatus::NonFiniteInput
        } else {
            let meas = Measurement {
                t_s: m.t_s,
                x_m: m.x_m,
                v_m_per_s: m.v_m_per_s,
            };
            let sp = Setpoint {
                x_m: r.x_m,
                v_m_per_s: r.v_m_per_s,
                a_m_per_s2: r.a_m_per_s2,
            };
            let mut terms = [0.0; 8];
            let (c, dt) = (&inst.ctrl, inst.head.sample_s);
            let u = if deferred {
                c.step_deferred(&mut inst.state, &meas, &sp, dt, &mut terms)
            } else {
                c.step(&mut inst.state, &meas, &sp, dt, &mut terms)
            };
            if u.is_finite() && inst.ctrl.state_is_finite(&inst.state) {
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
    status
}

//! What every controller's C entry points share: the status codes, the measurement and setpoint
//! types, the generic instance in caller memory (its header, its checks, its init and step, one
//! for both precisions: [`Precision`], [`Abi`]), and the panic guard.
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

/// A precision the C ABI offers a controller in: its real type and its measurement and setpoint
/// structs. [`F64`] (`fl_X_*`) and [`F32`] (`fl_X_sp_*`, for an FPU without double precision): one
/// instance layout, one init and one step for both ([`Inst`]).
pub(crate) trait Precision {
    type Real: Copy + PartialOrd + core::ops::AddAssign;
    type Meas;
    type Sp;
    const ZERO: Self::Real;
    fn is_finite(x: Self::Real) -> bool;
}

/// Double precision: `double` in and out, the time in seconds.
pub(crate) struct F64;
/// Single precision: `float` in and out, the time a sample counter (`crate::single`).
pub(crate) struct F32;

impl Precision for F64 {
    type Real = f64;
    type Meas = FlMeasurement;
    type Sp = FlSetpoint;
    const ZERO: f64 = 0.0;
    #[inline(always)]
    fn is_finite(x: f64) -> bool {
        x.is_finite()
    }
}

impl Precision for F32 {
    type Real = f32;
    type Meas = FlMeasurementF32;
    type Sp = FlSetpointF32;
    const ZERO: f32 = 0.0;
    #[inline(always)]
    fn is_finite(x: f32) -> bool {
        x.is_finite()
    }
}

/// What one sample did: the inputs were not finite (the state untouched), or the force and whether
/// the output and the state stayed finite.
pub(crate) enum Advanced<R> {
    NonFiniteInput,
    Force(R, bool),
}

/// A controller as the C ABI runs it in precision `P`: the tag its instances carry (what tells an
/// initialised instance of this kind from other memory), its state, and one sample.
pub(crate) trait Abi<P: Precision> {
    const TAG: u64;
    type State;
    fn start(&self) -> Self::State;
    /// The names of the terms `advance` writes (the core's `term_names`).
    fn term_names(&self) -> &'static [&'static str];
    /// One sample (`deferred`: the learning left pending, where the controller has a finish step),
    /// each term's contribution into `terms`.
    fn advance(&self, state: &mut Self::State, m: &P::Meas, r: &P::Sp, dt: P::Real, deferred: bool,
               terms: &mut [P::Real; MAX_TERMS]) -> Advanced<P::Real>;
}

/// The most terms a controller reports.
pub(crate) const MAX_TERMS: usize = 8;

/// What a term of the command is: 0 feedback on the tracking error (`p`, `i`, `d`, `feedback`), 1
/// the reference's inertia (`feedforward`), 2 what a compensator adds for friction (`friction`,
/// `disturbance`, `robust`): the roles `fl_last_split` sums, as frictionlab's `TERM_ROLES` does.
pub(crate) fn role_of(name: &str) -> u8 {
    match name {
        "p" | "i" | "d" | "feedback" => 0,
        "feedforward" => 1,
        // the adaptive model-based compensator's estimates: reported as terms, not forces
        "mass_estimate_kg" | "level_plus" | "level_minus" | "offset_n" => NOT_A_FORCE,
        _ => 2,
    }
}

/// The role of a term that is not a force (an estimate): left out of the split.
pub(crate) const NOT_A_FORCE: u8 = 3;

/// Every field before the controller: the same for every kind and precision up to the status, so a
/// status reads from any instance (`fl_last_status`).
#[repr(C)]
pub(crate) struct Header<R> {
    pub(crate) magic: u64,
    pub(crate) status: c_int,
    pub(crate) faulted: c_int,
    pub(crate) sample_s: R,
    pub(crate) last_u: R,
    /// The last finite command split by role (feedback, feedforward, compensation: [`role_of`]).
    pub(crate) split: [R; 3],
    /// Each term's role, and how many terms the controller reports.
    pub(crate) roles: [u8; MAX_TERMS],
    pub(crate) n_terms: u32,
}

/// An instance in the caller's memory: the header, the controller, its state.
#[repr(C, align(16))]
pub(crate) struct Inst<P: Precision, C: Abi<P>> {
    pub(crate) head: Header<P::Real>,
    pub(crate) ctrl: C,
    pub(crate) state: C::State,
}

/// A double-precision instance.
pub(crate) type Instance<C> = Inst<F64, C>;

/// A controller the C ABI offers in double precision, with its instances' tag.
pub(crate) trait Kind: Controller {
    const MAGIC: u64;
}

impl<C: Kind> Abi<F64> for C {
    const TAG: u64 = C::MAGIC;
    type State = C::State;
    fn start(&self) -> C::State {
        self.initial_state()
    }
    fn term_names(&self) -> &'static [&'static str] {
        Controller::term_names(self)
    }
    #[inline(always)]
    fn advance(&self, state: &mut C::State, m: &FlMeasurement, r: &FlSetpoint, dt: f64, deferred: bool,
               terms: &mut [f64; MAX_TERMS]) -> Advanced<f64> {
        if !(m.t_s.is_finite()
            && m.x_m.is_finite()
            && m.v_m_per_s.is_finite()
            && r.x_m.is_finite()
            && r.v_m_per_s.is_finite()
            && r.a_m_per_s2.is_finite())
        {
            return Advanced::NonFiniteInput;
        }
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
        let u = if deferred {
            self.step_deferred(state, &meas, &sp, dt, terms)
        } else {
            self.step(state, &meas, &sp, dt, terms)
        };
        Advanced::Force(u, u.is_finite() && self.state_is_finite(state))
    }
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
pub(crate) unsafe fn init_with<P: Precision, C: Abi<P>>(
    mem: *mut c_void,
    len: usize,
    sample_s: P::Real,
    build: impl FnOnce() -> Result<C, FlStatus>,
) -> c_int {
    guard(FlStatus::Internal as c_int, || match build() {
        Ok(c) => init::<P, C>(mem, len, sample_s, c) as c_int,
        Err(e) => e as c_int,
    })
}

pub(crate) unsafe fn init<P: Precision, C: Abi<P>>(mem: *mut c_void, len: usize, sample_s: P::Real, ctrl: C) -> FlStatus {
    if mem.is_null() {
        return FlStatus::NullPointer;
    }
    if len < size_of::<Inst<P, C>>() {
        return FlStatus::MemoryTooSmall;
    }
    if (mem as usize) % align_of::<Inst<P, C>>() != 0 {
        return FlStatus::Misaligned;
    }
    if !(sample_s > P::ZERO && P::is_finite(sample_s)) {
        return FlStatus::InvalidParameter;
    }
    let state = ctrl.start();
    let names = ctrl.term_names();
    let mut roles = [2u8; MAX_TERMS];
    for (role, name) in roles.iter_mut().zip(names) {
        *role = role_of(name);
    }
    let inst = Inst::<P, C> {
        head: Header {
            magic: C::TAG,
            status: FlStatus::Ok as c_int,
            faulted: 0,
            sample_s,
            last_u: P::ZERO,
            split: [P::ZERO; 3],
            roles,
            n_terms: names.len().min(MAX_TERMS) as u32,
        },
        ctrl,
        state,
    };
    core::ptr::write(mem as *mut Inst<P, C>, inst);
    FlStatus::Ok
}

#[inline(always)]
pub(crate) unsafe fn instance<'a, P: Precision, C: Abi<P>>(mem: *mut c_void) -> Result<&'a mut Inst<P, C>, FlStatus> {
    if mem.is_null() {
        return Err(FlStatus::NullPointer);
    }
    if (mem as usize) % align_of::<Inst<P, C>>() != 0 {
        return Err(FlStatus::Misaligned);
    }
    let inst = &mut *(mem as *mut Inst<P, C>);
    if inst.head.magic != C::TAG {
        return Err(FlStatus::NotInitialised);
    }
    Ok(inst)
}

/// `fl_X_step_checked` (`deferred`: `fl_X_step_deferred_checked`, the controller's learning left
/// pending): one sample behind the panic guard, the status returned. Inlined, with all it calls,
/// into each entry point: a drive calls one function, not a chain (the compiler's own choice varied
/// with the law's size, by twenty instructions a step on a Cortex-M4F).
#[inline(always)]
pub(crate) unsafe fn step_checked<P: Precision, C: Abi<P>>(
    mem: *mut c_void,
    m: *const P::Meas,
    r: *const P::Sp,
    u_out: *mut P::Real,
    deferred: bool,
) -> c_int {
    guard(FlStatus::Internal as c_int, || {
        step::<P, C>(mem, m, r, u_out, deferred) as c_int
    })
}

/// `fl_X_finish`: the pending learning applied, the estimates checked, the status returned.
pub(crate) unsafe fn finish_checked<C: Kind>(mem: *mut c_void) -> c_int {
    guard(FlStatus::Internal as c_int, || {
        let inst = match instance::<F64, C>(mem) {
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
#[inline(always)]
pub(crate) unsafe fn step_value<P: Precision, C: Abi<P>>(mem: *mut c_void, m: *const P::Meas, r: *const P::Sp) -> P::Real {
    let mut u = P::ZERO;
    step_checked::<P, C>(mem, m, r, &mut u, false);
    u
}

#[inline(always)]
pub(crate) unsafe fn step<P: Precision, C: Abi<P>>(
    mem: *mut c_void,
    m: *const P::Meas,
    r: *const P::Sp,
    u_out: *mut P::Real,
    deferred: bool,
) -> FlStatus {
    let inst = match instance::<P, C>(mem) {
        Ok(i) => i,
        Err(e) => return e,
    };
    let status = if m.is_null() || r.is_null() {
        FlStatus::NullPointer
    } else if inst.head.faulted != 0 {
        FlStatus::Faulted
    } else {
        let mut terms = [P::ZERO; MAX_TERMS];
        match inst.ctrl.advance(&mut inst.state, &*m, &*r, inst.head.sample_s, deferred, &mut terms) {
            Advanced::NonFiniteInput => FlStatus::NonFiniteInput,
            Advanced::Force(u, true) => {
                inst.head.last_u = u;
                let mut split = [P::ZERO; 3];
                for (t, &role) in terms.iter().zip(&inst.head.roles).take(inst.head.n_terms as usize) {
                    if role != NOT_A_FORCE {
                        split[role as usize] += *t;
                    }
                }
                inst.head.split = split;
                FlStatus::Ok
            }
            Advanced::Force(_, false) => {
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

//! The adaptive GMS compensator behind the C ABI, in double and in single precision.
use core::ffi::{c_int, c_void};

use crate::instance::*;

// --------------------------------------------------------------------------------- adaptive

/// The adaptive compensator's design, as `AdaptiveGmsDesign` in the core (normalised gains; Γ_slip,
/// Γ_stick and σ_θ are derived from them at init). `fl_adaptive_gms_design_paper` fills the
/// defaults of `fl.AdaptiveGMS.paper()`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlAdaptiveGmsDesign {
    pub blocks: u32,
    pub order: u32,
    pub kappa: f64,
    pub eta_delta: f64,
    pub robust_a: f64,
    pub robust_b: f64,
    pub robust_gain_max: f64,
    pub robust_slope_ratio: f64,
    pub gamma_m: f64,
    pub sigma_m: f64,
    pub gamma_delta: f64,
    pub sigma_delta: f64,
    pub gamma_slip: f64,
    /// 0: whitened, 1: diagonal.
    pub gamma_slip_shape: u32,
    pub gamma_stick: f64,
    pub deflection_ref_m: f64,
    pub theta_leak_per_s: f64,
    pub speed_lo_m_per_s: f64,
    pub speed_hi_m_per_s: f64,
    /// 0: displacement since stick, 1: estimated deflection.
    pub stick_regressor: u32,
    pub mass_lo_kg: f64,
    pub mass_hi_kg: f64,
    pub delta_max_n: f64,
    pub stiffness_max_n_per_m: f64,
    pub slip_force_max_n: f64,
    /// The drive's force limit (infinity: none); the laws pause while the command exceeds it.
    pub u_max_n: f64,
    pub initial_mass_kg: f64,
    pub initial_delta_n: f64,
    pub initial_stiffness_n_per_m: [f64; 8],
    pub initial_beta: [f64; 10],
    /// The noise mend: the measured velocity's low-pass bandwidth [rad/s] (0: none, the paper's).
    pub velocity_filter_rad_per_s: f64,
}

const _: () = assert!(MAX_BLOCKS == 8 && MAX_ORDER == 10);

impl FlAdaptiveGmsDesign {
    pub(crate) fn from_core(d: &AdaptiveGmsDesign) -> Self {
        Self {
            blocks: d.blocks as u32,
            order: d.order as u32,
            kappa: d.kappa,
            eta_delta: d.eta_delta,
            robust_a: d.robust_a,
            robust_b: d.robust_b,
            robust_gain_max: d.robust_gain_max,
            robust_slope_ratio: d.robust_slope_ratio,
            gamma_m: d.gamma_m,
            sigma_m: d.sigma_m,
            gamma_delta: d.gamma_delta,
            sigma_delta: d.sigma_delta,
            gamma_slip: d.gamma_slip,
            gamma_slip_shape: match d.gamma_slip_shape {
                GammaShape::Whitened => 0,
                GammaShape::Diagonal => 1,
            },
            gamma_stick: d.gamma_stick,
            deflection_ref_m: d.deflection_ref_m,
            theta_leak_per_s: d.theta_leak_per_s,
            speed_lo_m_per_s: d.speed_interval_m_per_s.0,
            speed_hi_m_per_s: d.speed_interval_m_per_s.1,
            stick_regressor: match d.stick_regressor {
                StickRegressor::DisplacementSinceStick => 0,
                StickRegressor::EstimatedDeflection => 1,
            },
            mass_lo_kg: d.mass_range_kg.0,
            mass_hi_kg: d.mass_range_kg.1,
            delta_max_n: d.delta_max_n,
            stiffness_max_n_per_m: d.stiffness_max_n_per_m,
            slip_force_max_n: d.slip_force_max_n,
            u_max_n: d.u_max_n,
            initial_mass_kg: d.initial_mass_kg,
            initial_delta_n: d.initial_delta_n,
            initial_stiffness_n_per_m: d.initial_stiffness_n_per_m,
            initial_beta: d.initial_beta,
            velocity_filter_rad_per_s: d.velocity_filter_rad_per_s,
        }
    }

    pub(crate) fn core_design(&self) -> Option<AdaptiveGmsDesign> {
        Some(AdaptiveGmsDesign {
            blocks: self.blocks as usize,
            order: self.order as usize,
            kappa: self.kappa,
            eta_delta: self.eta_delta,
            robust_a: self.robust_a,
            robust_b: self.robust_b,
            robust_gain_max: self.robust_gain_max,
            robust_slope_ratio: self.robust_slope_ratio,
            gamma_m: self.gamma_m,
            sigma_m: self.sigma_m,
            gamma_delta: self.gamma_delta,
            sigma_delta: self.sigma_delta,
            gamma_slip: self.gamma_slip,
            gamma_slip_shape: match self.gamma_slip_shape {
                0 => GammaShape::Whitened,
                1 => GammaShape::Diagonal,
                _ => return None,
            },
            gamma_stick: self.gamma_stick,
            deflection_ref_m: self.deflection_ref_m,
            theta_leak_per_s: self.theta_leak_per_s,
            speed_interval_m_per_s: (self.speed_lo_m_per_s, self.speed_hi_m_per_s),
            stick_regressor: match self.stick_regressor {
                0 => StickRegressor::DisplacementSinceStick,
                1 => StickRegressor::EstimatedDeflection,
                _ => return None,
            },
            mass_range_kg: (self.mass_lo_kg, self.mass_hi_kg),
            delta_max_n: self.delta_max_n,
            stiffness_max_n_per_m: self.stiffness_max_n_per_m,
            slip_force_max_n: self.slip_force_max_n,
            u_max_n: self.u_max_n,
            initial_mass_kg: self.initial_mass_kg,
            initial_delta_n: self.initial_delta_n,
            initial_stiffness_n_per_m: self.initial_stiffness_n_per_m,
            initial_beta: self.initial_beta,
            velocity_filter_rad_per_s: self.velocity_filter_rad_per_s,
        })
    }
}

/// The adaptive compensator's estimates, as Table I reads them.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlAdaptiveGmsEstimates {
    pub blocks: u32,
    pub order: u32,
    pub mass_kg: f64,
    pub delta_n: f64,
    /// k̂_i (the first `blocks`).
    pub stiffness_n_per_m: [f64; 8],
    /// β̂_j = Σ_i θ̂_{i,j} (the first `order`).
    pub beta: [f64; 10],
}

/// Bytes of state an adaptive compensator needs (16-byte aligned).
#[no_mangle]
pub extern "C" fn fl_adaptive_gms_size() -> usize {
    size_of::<Instance<AdaptiveGms>>()
}

/// The design of `fl.AdaptiveGMS.paper()` into `*out` (to change a field, then `fl_adaptive_gms_init`).
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_gms_design_paper(out: *mut FlAdaptiveGmsDesign) -> c_int {
    if out.is_null() {
        return FlStatus::NullPointer as c_int;
    }
    *out = FlAdaptiveGmsDesign::from_core(&AdaptiveGmsDesign::paper());
    FlStatus::Ok as c_int
}

/// The compensator of a design, sampled every `sample_s`.
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_gms_init(
    mem: *mut c_void,
    len: usize,
    design: *const FlAdaptiveGmsDesign,
    sample_s: f64,
) -> c_int {
    init_with::<F64, _>(mem, len, sample_s, || {
        AdaptiveGms::new(design_params(design)?).map_err(|_| FlStatus::InvalidParameter)
    })
}

/// The compensator of `fl.AdaptiveGMS.paper()`: Table I's initial estimates, the documented gains.
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_gms_init_paper(mem: *mut c_void, len: usize, sample_s: f64) -> c_int {
    init_with::<F64, _>(mem, len, sample_s, || {
        AdaptiveGms::new(AdaptiveGmsParams::paper()).map_err(|_| FlStatus::InvalidParameter)
    })
}

/// One sample: the force in newtons. On an error the last finite force, with the status in `fl_last_status`.
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_gms_step(mem: *mut c_void, m: *const FlMeasurement, r: *const FlSetpoint) -> f64 {
    step_value::<F64, AdaptiveGms>(mem, m, r)
}

/// One sample, the force into `*u_out` (the last finite one on an error), the status returned.
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_gms_step_checked(
    mem: *mut c_void,
    m: *const FlMeasurement,
    r: *const FlSetpoint,
    u_out: *mut f64,
) -> c_int {
    step_checked::<F64, AdaptiveGms>(mem, m, r, u_out, false)
}

/// The force first, the learning later, for a drive that writes its output before the rest of the
/// sample's work: `fl_adaptive_gms_step_checked`'s force and status, with the sample's adaptation
/// laws left pending until `fl_adaptive_gms_finish` (or the next step, which applies them first).
/// The estimates evolve exactly as under `fl_adaptive_gms_step_checked`. The check of this call
/// covers the force and the estimates as the last sample's learning left them; this sample's
/// learning is checked by `fl_adaptive_gms_finish`, after the force has gone out: a measurement
/// that would overflow the learning (which `fl_adaptive_gms_step_checked` reports at once) is
/// reported there, and the instance is faulted from then on.
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_gms_step_deferred_checked(
    mem: *mut c_void,
    m: *const FlMeasurement,
    r: *const FlSetpoint,
    u_out: *mut f64,
) -> c_int {
    step_checked::<F64, AdaptiveGms>(mem, m, r, u_out, true)
}

/// Applies the learning `fl_adaptive_gms_step_deferred_checked` left pending (nothing if none is)
/// and checks the estimates: the status returned (`FL_STATUS_FAULTED` if one is not finite).
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_gms_finish(mem: *mut c_void) -> c_int {
    finish_checked::<AdaptiveGms>(mem)
}

/// The current estimates into `*out` (after `fl_adaptive_gms_finish`, if a step was deferred).
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_gms_estimates(mem: *mut c_void, out: *mut FlAdaptiveGmsEstimates) -> c_int {
    guard(FlStatus::Internal as c_int, || {
        if out.is_null() {
            return FlStatus::NullPointer as c_int;
        }
        let inst = match instance::<F64, AdaptiveGms>(mem) {
            Ok(i) => i,
            Err(e) => return e as c_int,
        };
        let p = inst.ctrl.params();
        let betas = inst.ctrl.betas(&inst.state);
        let mut k = [0.0; 8];
        k[..p.blocks].copy_from_slice(&inst.state.stiffness_n_per_m[..p.blocks]);
        *out = FlAdaptiveGmsEstimates {
            blocks: p.blocks as u32,
            order: p.order as u32,
            mass_kg: inst.state.mass_kg,
            delta_n: inst.state.delta_n,
            stiffness_n_per_m: k,
            beta: betas,
        };
        FlStatus::Ok as c_int
    })
}

// ------------------------------------------------------------------- adaptive, single precision

/// Bytes of state the single-precision adaptive compensator needs (16-byte aligned). Its law runs in
/// `float` (for an FPU without double precision); its design is derived in double once, at init;
/// measurements and setpoints cross the interface as doubles, as for every controller here.
#[no_mangle]
pub extern "C" fn fl_adaptive_gms_f32_size() -> usize {
    size_of::<Instance<AdaptiveGmsF32>>()
}

/// The single-precision compensator of a design (`fl_adaptive_gms_design_paper` fills the paper's).
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_gms_f32_init(
    mem: *mut c_void,
    len: usize,
    design: *const FlAdaptiveGmsDesign,
    sample_s: f64,
) -> c_int {
    init_with::<F64, _>(mem, len, sample_s, || {
        AdaptiveGmsF32::new(design_params(design)?).map_err(|_| FlStatus::InvalidParameter)
    })
}

/// One sample, the force into `*u_out` (the last finite one on an error), the status returned.
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_gms_f32_step_checked(
    mem: *mut c_void,
    m: *const FlMeasurement,
    r: *const FlSetpoint,
    u_out: *mut f64,
) -> c_int {
    step_checked::<F64, AdaptiveGmsF32>(mem, m, r, u_out, false)
}

/// `fl_adaptive_gms_step_deferred_checked` in single precision.
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_gms_f32_step_deferred_checked(
    mem: *mut c_void,
    m: *const FlMeasurement,
    r: *const FlSetpoint,
    u_out: *mut f64,
) -> c_int {
    step_checked::<F64, AdaptiveGmsF32>(mem, m, r, u_out, true)
}

/// `fl_adaptive_gms_finish` in single precision.
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_gms_f32_finish(mem: *mut c_void) -> c_int {
    finish_checked::<AdaptiveGmsF32>(mem)
}

/// One sample: the force in newtons. On an error the last finite force, with the status in `fl_last_status`.
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_gms_f32_step(
    mem: *mut c_void,
    m: *const FlMeasurement,
    r: *const FlSetpoint,
) -> f64 {
    step_value::<F64, AdaptiveGmsF32>(mem, m, r)
}

/// The gains of a design from C: null and invalid designs told apart.
pub(crate) unsafe fn design_params(design: *const FlAdaptiveGmsDesign) -> Result<AdaptiveGmsParams, FlStatus> {
    if design.is_null() {
        return Err(FlStatus::NullPointer);
    }
    match (*design).core_design().map(|d| d.params()) {
        Some(Ok(p)) => Ok(p),
        _ => Err(FlStatus::InvalidParameter),
    }
}

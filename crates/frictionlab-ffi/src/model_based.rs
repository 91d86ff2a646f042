//! The model-based compensator behind the C ABI (a GMS model of up to eight blocks).
use core::ffi::{c_int, c_void};

use crate::*;

// ------------------------------------------------------------------------------ model-based

/// The model-based compensator: its gains and an exponential-Stribeck GMS model of up to 8 blocks.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlModelBasedParams {
    pub mass_kg: f64,
    pub kappa: f64,
    pub ki_n_per_m_s: f64,
    /// 0: the desired motion, 1: the measured one, 2: both.
    pub drive: u32,
    pub blocks: u32,
    pub stiffness_n_per_m: [f64; 8],
    pub alpha: [f64; 8],
    pub c_n_per_s: f64,
    pub viscous_n_s_per_m: f64,
    pub coulomb_n: f64,
    pub static_n: f64,
    pub stribeck_velocity_m_per_s: f64,
    pub shape: f64,
}

/// Bytes of state a model-based compensator needs (16-byte aligned).
#[no_mangle]
pub extern "C" fn fl_model_based_size() -> usize {
    size_of::<Instance<ModelBased<FixedGms>>>()
}

/// The compensator of `params`, sampled every `sample_s`.
#[no_mangle]
pub unsafe extern "C" fn fl_model_based_init(
    mem: *mut c_void,
    len: usize,
    params: *const FlModelBasedParams,
    sample_s: f64,
) -> c_int {
    init_with(mem, len, sample_s, || {
        if params.is_null() {
            return Err(FlStatus::NullPointer);
        }
        model_based(&*params).ok_or(FlStatus::InvalidParameter)
    })
}

fn model_based(p: &FlModelBasedParams) -> Option<ModelBased<FixedGms>> {
    let n = p.blocks as usize;
    if n == 0 || n > MAX_BLOCKS {
        return None;
    }
    let k = Blocks {
        data: p.stiffness_n_per_m,
        len: n,
    };
    let a = Blocks { data: p.alpha, len: n };
    let curve = ExponentialStribeck::new(p.coulomb_n, p.static_n, p.stribeck_velocity_m_per_s, p.shape).ok()?;
    let gms = Gms::new(k, a, p.c_n_per_s, curve)
        .ok()?
        .with_viscous(p.viscous_n_s_per_m)
        .ok()?;
    let drive = match p.drive {
        0 => FrictionDrive::Desired,
        1 => FrictionDrive::Measured,
        2 => FrictionDrive::Both,
        _ => return None,
    };
    ModelBased::new(
        gms,
        ModelBasedParams {
            mass_kg: p.mass_kg,
            kappa: p.kappa,
            ki_n_per_m_s: p.ki_n_per_m_s,
            drive,
        },
    )
    .ok()
}

/// One sample: the force in newtons. On an error the last finite force, with the status in `fl_last_status`.
#[no_mangle]
pub unsafe extern "C" fn fl_model_based_step(mem: *mut c_void, m: *const FlMeasurement, r: *const FlSetpoint) -> f64 {
    step_value::<ModelBased<FixedGms>>(mem, m, r)
}

/// One sample, the force into `*u_out` (the last finite one on an error), the status returned.
#[no_mangle]
pub unsafe extern "C" fn fl_model_based_step_checked(
    mem: *mut c_void,
    m: *const FlMeasurement,
    r: *const FlSetpoint,
    u_out: *mut f64,
) -> c_int {
    step_checked::<ModelBased<FixedGms>>(mem, m, r, u_out, false)
}

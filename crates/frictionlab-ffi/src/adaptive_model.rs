//! The adaptive model-based compensator behind the C ABI (core `control::adaptive_model`), in
//! double precision over every friction model of the registry, as the model-based compensator's
//! entry points take them ([`FlModel`], [`FlTerms`]). The step is the core's: the same bits as the
//! simulation's (`tests/adaptive_model.rs`).
use frictionlab_core::control::adaptive_model::AdaptiveModelF32;
use frictionlab_core::control::{AdaptiveModel, AdaptiveModelParams};
use frictionlab_core::friction::{FromParameters, Parameters, Terms, WithTerms};

use crate::instance::*;

/// The storages the registry's types are written over here (the model-based entry points' own).
type E = Blocks;
type C = ExponentialStribeck;
use crate::model_based::{over_models, terms_of, FlModel, FlTerms, Flat, Source};

/// The compensator's rule (every field as the core's `AdaptiveModelParams`, docs/controllers.md)
/// and its model.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlAdaptiveModelParams {
    pub mass_kg: f64,
    pub kappa: f64,
    pub delay_samples: u32,
    pub filter_rad_per_s: f64,
    /// λ a sample, in (0, 1].
    pub forgetting: f64,
    /// The initial covariance's scale, > 0.
    pub gain: f64,
    pub residual_n: f64,
    pub mass_lo_kg: f64,
    pub mass_hi_kg: f64,
    pub level_lo: f64,
    pub level_hi: f64,
    pub offset_max_n: f64,
    pub excitation_m_per_s: f64,
    pub error_gate_m: f64,
    pub mass_gate_m_per_s2: f64,
    /// 0: no observer.
    pub observer_rad_per_s: f64,
    /// Infinity: no limit.
    pub u_max_n: f64,
    pub map_period_m: f64,
    pub map_harmonics: u32,
    pub map_max_n: f64,
    pub model: FlModel,
}

impl FlAdaptiveModelParams {
    fn core(&self) -> AdaptiveModelParams {
        AdaptiveModelParams {
            mass_kg: self.mass_kg,
            kappa: self.kappa,
            delay_samples: self.delay_samples,
            filter_rad_per_s: self.filter_rad_per_s,
            forgetting: self.forgetting,
            gain: self.gain,
            residual_n: self.residual_n,
            mass_bounds_kg: [self.mass_lo_kg, self.mass_hi_kg],
            level_bounds: [self.level_lo, self.level_hi],
            offset_max_n: self.offset_max_n,
            excitation_m_per_s: self.excitation_m_per_s,
            error_gate_m: self.error_gate_m,
            mass_gate_m_per_s2: self.mass_gate_m_per_s2,
            observer_rad_per_s: self.observer_rad_per_s,
            u_max_n: self.u_max_n,
            map_period_m: self.map_period_m,
            map_harmonics: self.map_harmonics,
            map_max_n: self.map_max_n,
        }
    }
}

macro_rules! estimates_of {
    (($c:expr, $s:expr) $($v:ident $vt:ident $k:literal {$t:ty} <$($g:ident),*> $i:ident,)*) => {
        match ($c, $s) {
            $((AnyAdaptiveModel::$v(m), AnyAdaptiveModelState::$v(s)) => (*s.estimates(), m.params().estimates()),
              (AnyAdaptiveModel::$vt(m), AnyAdaptiveModelState::$vt(s)) => (*s.estimates(), m.params().estimates()),)*
            #[allow(unreachable_patterns)]
            _ => ([f64::NAN; frictionlab_core::control::adaptive_model::MAX_ESTIMATES], 0),
        }
    };
}

frictionlab_core::for_each_model!(over_models!(
    AnyAdaptiveModel,
    AnyAdaptiveModelState,
    AdaptiveModel,
    AdaptiveModelParams,
    build,
    "The adaptive model-based compensator over any model of the registry."
));

impl Kind for AnyAdaptiveModel {
    const MAGIC: u64 = 0x464c_5f41_4d42_0001;
}

/// Bytes of state the adaptive model-based compensator needs, over any model (16-byte aligned).
#[no_mangle]
pub extern "C" fn fl_adaptive_model_size() -> usize {
    size_of::<Instance<AnyAdaptiveModel>>()
}

/// The compensator of `params` with `terms` around its model (null: none; the map's `map_len`
/// values read in place, as `fl_model_based_init_model_terms` does), sampled every `sample_s`.
/// `FL_INVALID_PARAMETER` for a rule the core refuses (a forgetting factor outside (0, 1], a gain
/// ≤ 0, a bandwidth at or beyond π/T, …).
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_model_init(
    mem: *mut c_void,
    len: usize,
    params: *const FlAdaptiveModelParams,
    terms: *const FlTerms,
    map_values: *const f64,
    map_len: usize,
    sample_s: f64,
) -> c_int {
    init_with::<F64, _>(mem, len, sample_s, || {
        let p = params.as_ref().ok_or(FlStatus::NullPointer)?;
        let rule = p.core();
        if !rule.discretisable(sample_s) {
            return Err(FlStatus::InvalidParameter);
        }
        build(&p.model, rule, terms_of(terms, map_values, map_len)?)
    })
}

/// One sample: the force in newtons. On an error the last finite force, with the status in
/// `fl_last_status`.
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_model_step(
    mem: *mut c_void,
    m: *const FlMeasurement,
    r: *const FlSetpoint,
) -> f64 {
    step_value::<F64, AnyAdaptiveModel>(mem, m, r)
}

/// One sample, the force into `*u_out` (the last finite one on an error), the status returned.
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_model_step_checked(
    mem: *mut c_void,
    m: *const FlMeasurement,
    r: *const FlSetpoint,
    u_out: *mut f64,
) -> c_int {
    step_checked::<F64, AnyAdaptiveModel>(mem, m, r, u_out, false)
}

/// The estimates into `out` (`mass_kg`, `level_plus`, `level_minus`, `offset_n`, then the map's
/// cosine and sine coefficients: `4 + 2 × map_harmonics` values), up to `len`; how many were written,
/// or a negative status (`FL_NOT_INITIALISED` for another kind of instance).
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_model_estimates(mem: *const c_void, out: *mut f64, len: usize) -> c_int {
    guard(FlStatus::Internal as c_int, || {
        let inst = match instance::<F64, AnyAdaptiveModel>(mem as *mut c_void) {
            Ok(i) => i,
            Err(e) => return e as c_int,
        };
        if out.is_null() {
            return FlStatus::NullPointer as c_int;
        }
        let (theta, n) = frictionlab_core::for_each_model!(estimates_of!(&inst.ctrl, &inst.state));
        let k = n.min(len);
        core::ptr::copy_nonoverlapping(theta.as_ptr(), out, k);
        k as c_int
    })
}

/// The single-precision form's tag.
impl crate::single::KindF32 for AdaptiveModelF32 {
    const MAGIC: u64 = 0x464c_5f41_4d42_0032;
}

/// Bytes of state the single-precision adaptive model-based compensator needs (16-byte aligned).
#[no_mangle]
pub extern "C" fn fl_adaptive_model_sp_size() -> usize {
    size_of::<crate::single::InstanceF32<AdaptiveModelF32>>()
}

/// The adaptive model-based compensator in single precision (a Cortex-M4F's), sampled every
/// `sample_s`: `params` as `fl_adaptive_model_init` takes them, its model a GMS (registry index 0)
/// of up to 8 blocks with the paper's slip law, no terms and no map harmonics
/// (`FL_INVALID_PARAMETER` otherwise). The constants are derived in double once, here; a step runs
/// in single precision only.
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_model_sp_init(
    mem: *mut c_void,
    len: usize,
    params: *const FlAdaptiveModelParams,
    sample_s: f32,
) -> c_int {
    init_with::<F32, _>(mem, len, sample_s, || {
        let p = params.as_ref().ok_or(FlStatus::NullPointer)?;
        if p.model.kind != 0 {
            return Err(FlStatus::InvalidParameter);
        }
        type G = frictionlab_core::friction::Gms<E, C>;
        let list = <G as Parameters>::PARAMETERS;
        let src = Source {
            flat: Flat::new(&p.model, list)?,
            list,
        };
        let gms = <G as FromParameters<Source>>::from_parameters(&src)?;
        AdaptiveModelF32::new(&gms, p.core(), sample_s as f64).map_err(|_| FlStatus::InvalidParameter)
    })
}

/// One sample in single precision: the force in newtons (the last finite one on an error, with the
/// status in `fl_last_status`).
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_model_sp_step(
    mem: *mut c_void,
    m: *const FlMeasurementF32,
    r: *const FlSetpointF32,
) -> f32 {
    step_value::<F32, AdaptiveModelF32>(mem, m, r)
}

/// One sample in single precision, the force into `*u_out`, the status returned.
#[no_mangle]
pub unsafe extern "C" fn fl_adaptive_model_sp_step_checked(
    mem: *mut c_void,
    m: *const FlMeasurementF32,
    r: *const FlSetpointF32,
    u_out: *mut f32,
) -> c_int {
    step_checked::<F32, AdaptiveModelF32>(mem, m, r, u_out, false)
}

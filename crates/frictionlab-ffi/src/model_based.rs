//! The model-based compensator behind the C ABI, over every friction model of the core's registry
//! ([`frictionlab_core::for_each_model!`]): the model is read from a flat array of values in the
//! core's parameter order by the core's own [`FromParameters`], so a new model needs no code here.
//! The earlier GMS-only entry point ([`fl_model_based_init`]) builds the same instance.
use core::ffi::{c_int, c_void};

use frictionlab_core::friction::{
    FromParameters, MapKind, Parameter, ParameterShape, ParameterSource, Parameters, Terms, WithTerms,
};
use frictionlab_core::ParamError;

use crate::instance::*;

/// The storages the registry's types are written over here: fixed, a drive has no heap.
type E = Blocks;
type C = ExponentialStribeck;

/// The most values an [`FlModel`] holds.
pub const FL_MODEL_VALUES: usize = 32;

/// A friction model of any kind, as C hands it over.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlModel {
    /// The model: its index in the core's registry, in the order of `fl_model_kind_name(kind)`
    /// (0 is GMS).
    pub kind: u32,
    /// The length of each per-element parameter (GMS's blocks, Maxwell-slip's elements), 1 to 8.
    pub elements: u32,
    /// The model's parameters in the core's order (`fl_model_parameter`), one after another: a
    /// scalar one value; a per-element parameter `elements` values; a Stribeck curve four (the
    /// exponential curve's F_C, F_S, V_S, shape); a choice its index. NaN for an optional
    /// parameter left out.
    pub values: [f64; FL_MODEL_VALUES],
}

/// The terms around a model (`fl_model_based_init_model_terms`): every one 0 adds nothing. The
/// position map's values are not here but in the caller's storage, handed over beside this.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlTerms {
    pub offset_n: f64,
    pub viscous_asymmetry_n_s_per_m: f64,
    /// The map's period (> 0 where it has values).
    pub map_period_m: f64,
    /// How the map's values are read: 0 a harmonic series, `a_1 … a_n` then `b_1 … b_n` (an even
    /// count); 1 a periodic table of K ≥ 3 values at `x_j = j L/K` (the periodic Catmull-Rom cubic).
    pub map_kind: u32,
    pub drift_amplitude: f64,
    pub drift_time_constant_s: f64,
    pub drift_rate_per_s: f64,
}

/// One parameter of a model, as `fl_model_parameter` describes it.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlParameterInfo {
    /// The parameter files' name (UTF-8, `name_len` bytes, not NUL-terminated).
    pub name: *const u8,
    pub name_len: usize,
    /// 0 scalar, 1 per-element, 2 curve, 3 choice.
    pub shape: u32,
    /// 1 if it must be given.
    pub required: u32,
}

/// The model-based compensator over any model: its gains and the model.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlModelBasedModelParams {
    pub mass_kg: f64,
    pub kappa: f64,
    pub ki_n_per_m_s: f64,
    /// What drives the model: 0 the desired motion, 1 the measured one, 2 both.
    pub follow: u32,
    pub model: FlModel,
}

/// The model-based compensator: its gains and an exponential-Stribeck GMS model of up to 8 blocks
/// (the first interface; [`FlModelBasedModelParams`] takes any model).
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

/// An [`FlModel`]'s values read in the order of one model's parameter list.
pub(crate) struct Flat<'a> {
    model: &'a FlModel,
    /// Where each parameter of the list starts in `values`.
    offsets: [usize; 16],
}

/// Each parameter's values.
fn width(p: &Parameter, elements: usize) -> usize {
    match p.shape {
        ParameterShape::Scalar | ParameterShape::Choice => 1,
        ParameterShape::PerElement => elements,
        ParameterShape::Curve => 4,
    }
}

impl<'a> Flat<'a> {
    pub(crate) fn new(model: &'a FlModel, ps: &[Parameter]) -> Result<Self, FlStatus> {
        let n = model.elements as usize;
        if n == 0 || n > MAX_BLOCKS || ps.len() > 16 {
            return Err(FlStatus::InvalidParameter);
        }
        let mut offsets = [0; 16];
        let mut at = 0;
        for (i, p) in ps.iter().enumerate() {
            offsets[i] = at;
            at += width(p, n);
        }
        if at > FL_MODEL_VALUES {
            return Err(FlStatus::InvalidParameter);
        }
        Ok(Self { model, offsets })
    }
    /// The values of `p` (a parameter of the list `Flat` was made for), `None` if the first is NaN.
    fn values(&self, p: &Parameter, ps: &[Parameter]) -> Option<&'a [f64]> {
        let i = ps.iter().position(|q| q.name == p.name)?;
        let v = &self.model.values[self.offsets[i]..self.offsets[i] + width(p, self.model.elements as usize)];
        (!v[0].is_nan()).then_some(v)
    }
}

/// A `Flat` over the list of the model being built.
pub(crate) struct Source<'a> {
    pub(crate) flat: Flat<'a>,
    pub(crate) list: &'static [Parameter],
}

impl From<ParamError> for FlStatus {
    fn from(_: ParamError) -> Self {
        FlStatus::InvalidParameter
    }
}

impl ParameterSource for Source<'_> {
    type Elements = E;
    type Curve = C;
    type Error = FlStatus;
    fn scalar(&self, p: &Parameter) -> Result<Option<f64>, FlStatus> {
        Ok(self.flat.values(p, self.list).map(|v| v[0]))
    }
    fn elements(&self, p: &Parameter) -> Result<Option<E>, FlStatus> {
        Ok(self.flat.values(p, self.list).map(|v| {
            let mut data = [0.0; MAX_BLOCKS];
            data[..v.len()].copy_from_slice(v);
            Blocks { data, len: v.len() }
        }))
    }
    fn curve(&self, p: &Parameter) -> Result<Option<C>, FlStatus> {
        match self.flat.values(p, self.list) {
            Some(v) => Ok(Some(ExponentialStribeck::new(v[0], v[1], v[2], v[3])?)),
            None => Ok(None),
        }
    }
    fn choice(&self, p: &Parameter) -> Result<Option<usize>, FlStatus> {
        match self.flat.values(p, self.list) {
            Some(&[i, ..]) if i >= 0.0 && (i as usize) as f64 == i && (i as usize) < p.choices.len() => {
                Ok(Some(i as usize))
            }
            Some(_) => Err(FlStatus::InvalidParameter),
            None => Ok(None),
        }
    }
    fn missing(&self, _: &Parameter) -> FlStatus {
        FlStatus::InvalidParameter
    }
}

/// A compensator generic over the friction model, as one type over every model of the registry:
/// `over_models!{((Any, AnyState, Controller, Params, build, "doc")) registry}`.
macro_rules! over_models {
    (($any:ident, $state:ident, $ctl:ident, $params:ty, $build:ident, $doc:literal) $($v:ident $vt:ident $k:literal {$t:ty} <$($g:ident),*> $i:ident,)*) => {
        #[doc = $doc]
        #[derive(Debug, Clone)]
        pub enum $any {
            $($v($ctl<$t>), $vt($ctl<WithTerms<$t>>),)*
        }
        /// Its state.
        #[derive(Debug, Clone)]
        pub enum $state {
            $($v(<$ctl<$t> as Controller>::State), $vt(<$ctl<WithTerms<$t>> as Controller>::State),)*
        }

        /// The model of `m` by the registry's constructor, with `terms` around it if given.
        pub(crate) fn $build(m: &FlModel, p: $params, terms: Option<Terms>) -> Result<$any, FlStatus> {
            let kind = frictionlab_core::friction::parameters::MODEL_KINDS
                .get(m.kind as usize)
                .ok_or(FlStatus::InvalidParameter)?;
            match *kind {
                $($k => {
                    let list = <$t as Parameters>::PARAMETERS;
                    let src = Source { flat: Flat::new(m, list)?, list };
                    let model = <$t as FromParameters<Source>>::from_parameters(&src)?;
                    Ok(match terms {
                        None => $any::$v($ctl::new(model, p)?),
                        Some(t) => $any::$vt($ctl::new(WithTerms::new(model, t)?, p)?),
                    })
                })*
                _ => Err(FlStatus::InvalidParameter),
            }
        }

        impl Controller for $any {
            type State = $state;
            fn initial_state(&self) -> $state {
                match self {
                    $($any::$v(c) => $state::$v(c.initial_state()),
                      $any::$vt(c) => $state::$vt(c.initial_state()),)*
                }
            }
            fn term_names(&self) -> &'static [&'static str] {
                match self {
                    $($any::$v(c) => c.term_names(), $any::$vt(c) => c.term_names(),)*
                }
            }
            #[inline]
            fn step(&self, s: &mut $state, m: &Measurement, r: &Setpoint, dt: f64, terms: &mut [f64]) -> f64 {
                match (self, s) {
                    $(($any::$v(c), $state::$v(s)) => c.step(s, m, r, dt, terms),
                      ($any::$vt(c), $state::$vt(s)) => c.step(s, m, r, dt, terms),)*
                    #[allow(unreachable_patterns)]
                    _ => f64::NAN,
                }
            }
            fn state_is_finite(&self, s: &$state) -> bool {
                match (self, s) {
                    $(($any::$v(c), $state::$v(s)) => c.state_is_finite(s),
                      ($any::$vt(c), $state::$vt(s)) => c.state_is_finite(s),)*
                    #[allow(unreachable_patterns)]
                    _ => false,
                }
            }
        }
    };
}
pub(crate) use over_models;

macro_rules! model_lists {
    (() $($v:ident $vt:ident $k:literal {$t:ty} <$($g:ident),*> $i:ident,)*) => {
        /// The parameter list of the model of registry index `kind`.
        fn parameters_of(kind: u32) -> Option<&'static [Parameter]> {
            let k = *frictionlab_core::friction::parameters::MODEL_KINDS.get(kind as usize)?;
            match k {
                $($k => Some(<$t as Parameters>::PARAMETERS),)*
                _ => None,
            }
        }

        /// A registry index's kind, NUL-terminated.
        fn kind_name(kind: u32) -> Option<&'static [u8]> {
            let k = *frictionlab_core::friction::parameters::MODEL_KINDS.get(kind as usize)?;
            match k {
                $($k => Some(concat!($k, "\0").as_bytes()),)*
                _ => None,
            }
        }
    };
}
frictionlab_core::for_each_model!(over_models!(
    AnyModelBased,
    AnyModelBasedState,
    ModelBased,
    ModelBasedParams,
    build,
    "The model-based compensator over any model of the registry."
));
frictionlab_core::for_each_model!(model_lists!());

/// The compensator's gains from C, `follow` coded 0 desired, 1 measured, 2 both.
fn gains(mass_kg: f64, kappa: f64, ki_n_per_m_s: f64, follow: u32) -> Result<ModelBasedParams, FlStatus> {
    let drive = match follow {
        0 => FrictionDrive::Desired,
        1 => FrictionDrive::Measured,
        2 => FrictionDrive::Both,
        _ => return Err(FlStatus::InvalidParameter),
    };
    Ok(ModelBasedParams {
        mass_kg,
        kappa,
        ki_n_per_m_s,
        drive,
        observer: None,
    })
}

/// Bytes of state a model-based compensator needs, over any model (16-byte aligned).
#[no_mangle]
pub extern "C" fn fl_model_based_size() -> usize {
    size_of::<Instance<AnyModelBased>>()
}

/// The compensator over any model of the registry, sampled every `sample_s`.
#[no_mangle]
pub unsafe extern "C" fn fl_model_based_init_model(
    mem: *mut c_void,
    len: usize,
    params: *const FlModelBasedModelParams,
    sample_s: f64,
) -> c_int {
    init_with::<F64, _>(mem, len, sample_s, || {
        let p = params.as_ref().ok_or(FlStatus::NullPointer)?;
        build(&p.model, gains(p.mass_kg, p.kappa, p.ki_n_per_m_s, p.follow)?, None)
    })
}

/// The compensator over any model of the registry with `terms` around it (null: none), sampled every
/// `sample_s`. The position map's `map_len` values are read from `map_values` on every step, not
/// copied: that storage (a `static const double[]` on a drive) must outlive the instance and stay
/// unchanged while it runs. `map_values` may be null when `map_len` is 0 (no map).
#[no_mangle]
pub unsafe extern "C" fn fl_model_based_init_model_terms(
    mem: *mut c_void,
    len: usize,
    params: *const FlModelBasedModelParams,
    terms: *const FlTerms,
    map_values: *const f64,
    map_len: usize,
    sample_s: f64,
) -> c_int {
    init_with::<F64, _>(mem, len, sample_s, || {
        let p = params.as_ref().ok_or(FlStatus::NullPointer)?;
        let t = terms_of(terms, map_values, map_len)?;
        build(&p.model, gains(p.mass_kg, p.kappa, p.ki_n_per_m_s, p.follow)?, t)
    })
}

/// The terms C hands over (null: none), the map's values read in place from the caller's storage.
pub(crate) unsafe fn terms_of(
    terms: *const FlTerms,
    map_values: *const f64,
    map_len: usize,
) -> Result<Option<Terms>, FlStatus> {
    Ok(match terms.as_ref() {
        None => None,
        Some(t) => {
            let values: &'static [f64] = if map_len == 0 {
                &[]
            } else if map_values.is_null() {
                return Err(FlStatus::NullPointer);
            } else {
                // SAFETY: the caller's storage of map_len values, which outlives the instance
                core::slice::from_raw_parts(map_values, map_len)
            };
            let kind = match t.map_kind {
                0 => MapKind::Harmonics,
                1 => MapKind::Table,
                _ => return Err(FlStatus::InvalidParameter),
            };
            Some(Terms {
                offset_n: t.offset_n,
                viscous_asymmetry_n_s_per_m: t.viscous_asymmetry_n_s_per_m,
                map_period_m: t.map_period_m,
                map_kind: kind,
                map_values: values,
                drift_amplitude: t.drift_amplitude,
                drift_time_constant_s: t.drift_time_constant_s,
                drift_rate_per_s: t.drift_rate_per_s,
            })
        }
    })
}

/// The GMS compensator of `params`, sampled every `sample_s` (the same instance as
/// `fl_model_based_init_model` with a GMS model builds).
#[no_mangle]
pub unsafe extern "C" fn fl_model_based_init(
    mem: *mut c_void,
    len: usize,
    params: *const FlModelBasedParams,
    sample_s: f64,
) -> c_int {
    init_with::<F64, _>(mem, len, sample_s, || {
        let p = params.as_ref().ok_or(FlStatus::NullPointer)?;
        let n = p.blocks as usize;
        if n == 0 || n > MAX_BLOCKS {
            return Err(FlStatus::InvalidParameter);
        }
        let mut values = [f64::NAN; FL_MODEL_VALUES];
        values[..n].copy_from_slice(&p.stiffness_n_per_m[..n]);
        values[n..2 * n].copy_from_slice(&p.alpha[..n]);
        let rest = [
            p.c_n_per_s,
            p.viscous_n_s_per_m,
            0.0, // the paper's slip law
            p.coulomb_n,
            p.static_n,
            p.stribeck_velocity_m_per_s,
            p.shape,
        ];
        values[2 * n..2 * n + 7].copy_from_slice(&rest);
        let model = FlModel {
            kind: 0,
            elements: p.blocks,
            values,
        };
        build(&model, gains(p.mass_kg, p.kappa, p.ki_n_per_m_s, p.drive)?, None)
    })
}

/// The name of the registry's model `kind` (a static NUL-terminated string), or null past the end.
#[no_mangle]
pub extern "C" fn fl_model_kind_name(kind: u32) -> *const c_char {
    kind_name(kind).map_or(core::ptr::null(), |s| s.as_ptr() as *const c_char)
}

/// The `index`-th parameter of model `kind` into `*out`: `FL_OK`, or `FL_INVALID_PARAMETER` past
/// the end of the list.
#[no_mangle]
pub unsafe extern "C" fn fl_model_parameter(kind: u32, index: u32, out: *mut FlParameterInfo) -> c_int {
    let Some(out) = out.as_mut() else {
        return FlStatus::NullPointer as c_int;
    };
    let Some(p) = parameters_of(kind).and_then(|ps| ps.get(index as usize)) else {
        return FlStatus::InvalidParameter as c_int;
    };
    *out = FlParameterInfo {
        name: p.name.as_ptr(),
        name_len: p.name.len(),
        shape: match p.shape {
            ParameterShape::Scalar => 0,
            ParameterShape::PerElement => 1,
            ParameterShape::Curve => 2,
            ParameterShape::Choice => 3,
        },
        required: p.required as u32,
    };
    FlStatus::Ok as c_int
}

/// One sample: the force in newtons. On an error the last finite force, with the status in `fl_last_status`.
#[no_mangle]
pub unsafe extern "C" fn fl_model_based_step(mem: *mut c_void, m: *const FlMeasurement, r: *const FlSetpoint) -> f64 {
    step_value::<F64, AnyModelBased>(mem, m, r)
}

/// One sample, the force into `*u_out` (the last finite one on an error), the status returned.
#[no_mangle]
pub unsafe extern "C" fn fl_model_based_step_checked(
    mem: *mut c_void,
    m: *const FlMeasurement,
    r: *const FlSetpoint,
    u_out: *mut f64,
) -> c_int {
    step_checked::<F64, AnyModelBased>(mem, m, r, u_out, false)
}

impl Kind for AnyModelBased {
    const MAGIC: u64 = 0x464c_5f4d_4442_0001;
}

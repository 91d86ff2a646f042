//! Motion controllers: one allocation-free `step` per sample, as a drive runs them.
//!
//! Every controller implements [`Controller`]: immutable parameters (`&self`), a separate
//! state, the sampled measurement and reference, the sample period; it returns the force and
//! writes what each term contributed into `terms` (named by [`Controller::term_names`]).
//!
//! Sign convention: `e = x_d − x` (eq. 18), `u` pushes in +x.

/// **The controller registry** of the controllers built from a parameter list (a new one is its
/// file, its `mod` line below and its line here): `Variant "name" {Type} <generics>,`, the type over
/// the storages `E` and `C` as in [`for_each_model!`](crate::for_each_model) (a controller that
/// carries a Stribeck curve names `C`). Each type implements [`Controller`],
/// [`Parameters`](crate::friction::Parameters) and
/// [`FromParameters`](crate::friction::FromParameters); the binding offers every line as
/// `_core.Controller(name, parameters)`, with no code of its own per controller.
///
/// `for_each_controller!(cb!(args))` calls `cb!{(args) lines}`.
#[macro_export]
macro_rules! for_each_controller {
    ($cb:ident!($($args:tt)*)) => {
        $cb! { ($($args)*)
            Pid "pid" {$crate::control::Pid} <>,
            Dob "dob" {$crate::control::Dob} <>,
            FrictionFeedforward "feedforward" {$crate::control::FrictionFeedforward<C>} <C>,
            FriedlandPark "friedland-park" {$crate::control::FriedlandPark} <>,
        }
    };
}

/// The paper's PD with the mass feed-forward plus one compensation term `c`,
/// `k_P e + k_D ė + m ẍ_d + c` on the errors `e`, `ė` (`gains = [k_P, k_D, m]`), its four terms into
/// `terms`: what the disturbance observer, the friction feed-forward and the Friedland–Park
/// observer add their estimates to, in either float type.
#[inline(always)]
pub(crate) fn pd_plus<T: crate::math::Real>(gains: [T; 3], e: T, de: T, a_ref: T, c: T, terms: &mut [T]) -> T {
    let [kp, kd, mass_kg] = gains;
    let (p, d, ff) = (kp * e, kd * de, mass_kg * a_ref);
    terms[0] = p;
    terms[1] = d;
    terms[2] = ff;
    terms[3] = c;
    p + d + ff + c
}

pub mod adaptive_gms;
pub mod adaptive_model;
pub mod dob;
pub mod feedforward;
pub mod friedland_park;
pub mod lugre_observer;
pub mod model_based;
pub mod pid;
pub mod single;

pub use adaptive_gms::{
    AdaptiveGms, AdaptiveGmsDesign, AdaptiveGmsF32, AdaptiveGmsParams, AdaptiveGmsState, AdaptiveGmsStateOf,
    DesignField, GammaShape, StickRegressor, DESIGN_FIELDS, MAX_BLOCKS, MAX_ORDER,
};
pub use adaptive_model::{AdaptiveModel, AdaptiveModelParams, AdaptiveModelState, ESTIMATE_NAMES};
pub use dob::{DisturbanceObserver, Dob, DobOrder, DobState, ObserverConstants, ObserverState};
pub use feedforward::FrictionFeedforward;
pub use friedland_park::{FriedlandPark, FriedlandParkState};
pub use lugre_observer::{LuGreObserver, LuGreObserverParams, LuGreObserverState};
pub use model_based::{FrictionDrive, ModelBased, ModelBasedParams, ModelBasedState, MAX_MODEL_STATES};
pub use pid::{Pid, PidState};
pub use single::{ControllerF32, DobF32, DobF32State, FeedforwardF32, MeasurementF32, PidF32, SetpointF32};

/// What the controller measures at a sample: what a drive has, and nothing a simulation alone
/// knows (the true friction lives in the simulation layer).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    pub t_s: f64,
    pub x_m: f64,
    pub v_m_per_s: f64,
}

/// The desired motion at a sample: `x_d`, `ẋ_d`, `ẍ_d`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Setpoint {
    pub x_m: f64,
    pub v_m_per_s: f64,
    pub a_m_per_s2: f64,
}

/// Eq. (20)'s feedforward `m (ẍ_d + κ ė₁)` and feedback `κ e₂ + e₁` with `e₁ = x_d − x`,
/// `e₂ = ė₁ + κ e₁`, returned with e₁: the part of the law the oracle, the model-based and the
/// LuGre-observer compensators share (they differ only in their friction term).
#[inline]
pub fn eq20_feedback(mass_kg: f64, kappa: f64, m: &Measurement, r: &Setpoint) -> (f64, f64, f64) {
    let e1 = r.x_m - m.x_m;
    let de1 = r.v_m_per_s - m.v_m_per_s;
    let e2 = de1 + kappa * e1;
    let ff = mass_kg * (r.a_m_per_s2 + kappa * de1);
    let fb = kappa * e2 + e1;
    (ff, fb, e1)
}

/// A sampled-data controller.
pub trait Controller {
    type State: Clone;
    /// The state at the start of a run.
    fn initial_state(&self) -> Self::State;
    /// Names of the entries `step` writes into `terms`.
    fn term_names(&self) -> &'static [&'static str];
    /// One sample: returns the force \[N\], the terms' contributions in `terms`.
    fn step(&self, state: &mut Self::State, m: &Measurement, r: &Setpoint, dt_s: f64, terms: &mut [f64]) -> f64;
    /// [`Controller::step`] split in two, for a loop with other work to do between the force and
    /// the rest of the sample: this returns the same force (and terms) as `step`, and may leave part
    /// of the sample's update of `state` (a learning law's) pending until [`Controller::finish_step`]
    /// or the next `step_deferred`, which applies it first. The state evolves exactly as under
    /// `step`; read it only after `finish_step`. By default, `step`.
    ///
    /// A simulated loop calls it to put the force before the plant step in program order and the
    /// pending update after it, which the CPU then overlaps (docs/benchmarks.md).
    #[inline(always)]
    fn step_deferred(
        &self,
        state: &mut Self::State,
        m: &Measurement,
        r: &Setpoint,
        dt_s: f64,
        terms: &mut [f64],
    ) -> f64 {
        self.step(state, m, r, dt_s, terms)
    }
    /// Applies what [`Controller::step_deferred`] left pending (nothing if nothing is).
    #[inline(always)]
    fn finish_step(&self, _state: &mut Self::State) {}
    /// Whether every internal estimate is finite (a run stops when not).
    fn state_is_finite(&self, _state: &Self::State) -> bool {
        true
    }
}

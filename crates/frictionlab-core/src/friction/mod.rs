//! Friction models, behind one trait.
//!
//! A friction model is a (possibly hybrid) dynamical system driven by the sliding velocity `v`:
//! continuous internal states `z` (GMS: the block forces; a bristle model: the deflection), a
//! discrete mode per element (GMS: whether each block sticks or slips; a smooth model has none),
//! and an output, the friction force. [`FrictionModel`] is what every layer above is written
//! over: the plant and its integrators, prescribed-motion runs, recording, batches and the
//! binding. A new model is one file here implementing it (with its parameter list and
//! `FromParameters`), its `mod` line and its line in [`for_each_model!`](crate::for_each_model).
//!
//! # The hybrid hooks
//! Within a mode the rates are smooth ([`FrictionModel::rates`]). Each element `i` has a
//! *switching function* ([`FrictionModel::switching_value`]) whose sign change, as judged by
//! [`FrictionModel::fires`], marks the instant its mode must change; an integrator locates that
//! instant inside its step and then calls [`FrictionModel::update_modes`], which applies the
//! model's switching rules. At a switch the states and the velocity are continuous: only the
//! mode, and with it `ż`, jumps.

/// The trait items every bristle model shares (one state z; its one mode the direction of motion,
/// switched where v passes through zero): expands inside `impl FrictionModel`. Defined before the
/// model modules, which use it.
macro_rules! bristle_mode_items {
    () => {
        /// The direction of motion, switched where the velocity passes through zero (located by the
        /// integrator), so that |v| is smooth within a step and RK4 keeps its order.
        type Mode = $crate::friction::Direction;
        fn states(&self) -> usize {
            1
        }
        fn modes(&self) -> usize {
            1
        }
        fn rest_mode(&self) -> $crate::friction::Direction {
            $crate::friction::Direction::Positive
        }
        fn switching_value(&self, _: usize, d: $crate::friction::Direction, v: f64, _: &[f64]) -> f64 {
            d.sign() * v
        }
        /// A reversal (counted as a `Transition::Stick`, the velocity through zero) sets the direction.
        fn update_modes(
            &self,
            v: f64,
            _: &[f64],
            modes: &mut [$crate::friction::Direction],
            mut on_switch: impl FnMut(usize, $crate::friction::Transition),
        ) -> usize {
            $crate::friction::reverse_if_needed(v, modes, &mut on_switch)
        }
        fn state_label(&self, _: usize) -> $crate::friction::Label {
            $crate::friction::Label {
                stem: "z",
                index: None,
            }
        }
        fn mode_label(&self, _: usize) -> $crate::friction::Label {
            $crate::friction::Label {
                stem: "moving_positive",
                index: None,
            }
        }
        fn mode_flag(&self, d: $crate::friction::Direction) -> bool {
            d == $crate::friction::Direction::Positive
        }
    };
}

/// The trait items of a wrapper that appends states of its own after its `model`'s (`WithTerms`
/// here, the simulation crate's `WithFeedback`): every hook that sees only the model's modes and its
/// leading `self.n()` states, delegated. Expands inside `impl FrictionModel`; the wrapper has a
/// field `model` and a method `n()`, the model's state count.
#[macro_export]
macro_rules! leading_states_items {
    () => {
        fn modes(&self) -> usize {
            self.model.modes()
        }
        fn rest_mode(&self) -> Self::Mode {
            self.model.rest_mode()
        }
        #[inline]
        fn fastest_rate(&self, v: f64, z: &[f64]) -> f64 {
            self.model.fastest_rate(v, &z[..self.n()])
        }
        #[inline]
        fn switching_value(&self, i: usize, mode: Self::Mode, v: f64, z: &[f64]) -> f64 {
            self.model.switching_value(i, mode, v, &z[..self.n()])
        }
        #[inline]
        fn fires(&self, mode: Self::Mode, g: f64) -> bool {
            self.model.fires(mode, g)
        }
        fn update_modes(
            &self,
            v: f64,
            z: &[f64],
            modes: &mut [Self::Mode],
            on_switch: impl FnMut(usize, $crate::friction::Transition),
        ) -> usize {
            self.model.update_modes(v, &z[..self.n()], modes, on_switch)
        }
        fn mode_label(&self, i: usize) -> $crate::friction::Label {
            self.model.mode_label(i)
        }
        fn mode_flag(&self, mode: Self::Mode) -> bool {
            self.model.mode_flag(mode)
        }
    };
}

/// **The model registry**: every friction model, one line each (a new model is its file, its `mod`
/// line below and its line here), `Variant VariantWithTerms "kind" {Type} <generics> integrator,`
///
/// * `Variant`/`VariantWithTerms`: the names of its enum variants, bare and inside [`Terms`];
/// * `"kind"`: the parameter files' `model = ...`;
/// * `{Type}`: the model's type over the storages `E` (a per-element list) and `C` (a Stribeck
///   curve), which each consumer names (`E`, `C` resolve where the callback expands: type aliases
///   there, or the generics of an impl);
/// * `<generics>`: which of `E`, `C` the type uses;
/// * `integrator`: `hybrid` (the simulation crate's generic event-locating RK4) or `own` (the model
///   brings its own integrator and its `Simulate` impl).
///
/// `for_each_model!(cb!(args))` calls `cb!{(args) lines}`.
#[macro_export]
macro_rules! for_each_model {
    ($cb:ident!($($args:tt)*)) => {
        $cb! { ($($args)*)
            Gms GmsTerms "gms" {$crate::friction::Gms<E, C>} <E, C> own,
            LuGre LuGreTerms "lugre" {$crate::friction::LuGre<C>} <C> hybrid,
            Dahl DahlTerms "dahl" {$crate::friction::Dahl} <> hybrid,
            ElastoPlastic ElastoPlasticTerms "elasto-plastic" {$crate::friction::ElastoPlastic<C>} <C> hybrid,
            MaxwellSlip MaxwellSlipTerms "maxwell-slip" {$crate::friction::MaxwellSlip<E>} <E> hybrid,
            Static StaticTerms "static" {$crate::friction::Static<C>} <C> hybrid,
        }
    };
}

pub mod dahl;
pub mod elasto_plastic;
pub mod gms;
pub mod lugre;
pub mod maxwell_slip;
pub mod parameters;
pub mod stiction;
pub mod terms;
pub use dahl::Dahl;
pub use elasto_plastic::{ElastoPlastic, EpMode, Zone};
pub use gms::{BlockMode, Direction, Gms, InverseS, SlipLaw, Transition};
pub use lugre::LuGre;
pub use maxwell_slip::MaxwellSlip;
pub use parameters::{
    FromParameters, Parameter, ParameterShape, ParameterSource, Parameters, TERMS_PARAMETERS, VISCOUS,
};
pub use stiction::Static;
pub use terms::{MapKind, Terms, WithTerms};

use core::fmt;

use crate::error::{self, ParamError};

/// The name of one recorded column: a stem and, for per-element quantities, a 1-based index
/// (`F_3`, `stick_3`), or the stem alone (`z`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Label {
    pub stem: &'static str,
    /// 1-based element number, if the quantity is one of several.
    pub index: Option<usize>,
}

impl fmt::Display for Label {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.index {
            Some(i) => write!(f, "{}_{}", self.stem, i),
            None => f.write_str(self.stem),
        }
    }
}

/// The single-mode bookkeeping of the bristle models: the direction of motion flips where the
/// velocity passes through zero, counted as [`Transition::Stick`].
#[inline]
pub(crate) fn reverse_if_needed(
    v: f64,
    modes: &mut [Direction],
    mut on_switch: impl FnMut(usize, Transition),
) -> usize {
    if modes[0].sign() * v < 0.0 {
        modes[0] = Direction::of(v);
        on_switch(0, Transition::Stick);
        1
    } else {
        0
    }
}

/// A bristle model's initial deflection: finite and within `limit` (`rule` says which limit).
pub(crate) fn check_bristle(z: f64, limit: f64, rule: &'static str) -> Result<(), ParamError> {
    error::check::finite("initial bristle deflection z", z)?;
    if z.abs() > limit {
        return Err(ParamError::new("initial bristle deflection z", z, rule));
    }
    Ok(())
}

/// A bristle deflection beyond `bound` (with a margin for round-off), as `state_out_of_bounds` reports it.
#[inline]
pub(crate) fn bristle_out_of_bounds(z: f64, bound: f64) -> Option<(usize, f64, f64)> {
    (z.abs() > bound * (1.0 + 1e-9)).then_some((0, z, bound))
}

/// The exact solution of `ż = v − σ₀|v| z / g` at constant v and g over `dt`:
/// `z_ss + (z − z_ss) e^{−σ₀|v|dt/g}` with `z_ss = g sgn(v)/σ₀`.
#[inline]
pub(crate) fn relax_bristle(z: f64, v: f64, dt: f64, sigma0: f64, g: f64) -> f64 {
    if v == 0.0 {
        return z;
    }
    let z_ss = g * v.signum() / sigma0;
    z_ss + (z - z_ss) * crate::math::exp(-sigma0 * v.abs() / g * dt)
}

/// A friction model: states, rates, force, and the hooks a hybrid (switching) model needs.
///
/// Parameters are `&self` and immutable; the states `z` and modes live in caller-owned slices of
/// lengths [`FrictionModel::states`] and [`FrictionModel::modes`], so nothing allocates.
///
/// ```
/// use frictionlab_core::friction::{BlockMode, FrictionModel, Gms};
/// use frictionlab_core::stribeck::ExponentialStribeck;
/// let gms = Gms::new([1e4, 7e3], [0.5; 2], 24.0, ExponentialStribeck::paper()).unwrap();
/// assert_eq!((gms.states(), gms.modes()), (2, 2));
/// let (z, modes) = ([0.01, -0.02], [BlockMode::Stick; 2]);
/// let mut rates = [0.0; 2];
/// gms.rates(1e-3, &z, &modes, &mut rates); // sticking blocks are springs: k_i v
/// assert_eq!(rates, [10.0, 7.0]);
/// assert!((gms.friction(1e-3, &z) - (-0.01)).abs() < 1e-15);
/// assert_eq!(gms.state_label(1).to_string(), "F_2");
/// ```
pub trait FrictionModel {
    /// The discrete mode of one element.
    type Mode: Copy + PartialEq + fmt::Debug + Send + Sync;

    /// How many continuous internal states the model has.
    fn states(&self) -> usize;
    /// How many elements have a discrete mode (0 for a smooth model).
    fn modes(&self) -> usize;
    /// The mode every element starts in, at rest.
    fn rest_mode(&self) -> Self::Mode;

    /// The friction force \[N\] at velocity `v` with internal states `z`.
    fn friction(&self, v: f64, z: &[f64]) -> f64;
    /// The friction force with the modes known: what the integrator differentiates. A model whose
    /// force has a kink a mode resolves (a bristle model's |v|, smooth within one direction of
    /// motion) uses the mode's branch; the default is [`FrictionModel::friction`].
    #[inline]
    fn friction_in_modes(&self, v: f64, z: &[f64], _modes: &[Self::Mode]) -> f64 {
        self.friction(v, z)
    }
    /// `ż` with the modes held fixed, into `out`.
    fn rates(&self, v: f64, z: &[f64], modes: &[Self::Mode], out: &mut [f64]);

    /// [`FrictionModel::friction_in_modes`] and [`FrictionModel::rates`] at once: what one stage of
    /// an integrator needs. A model whose force and rates share work (a bristle model's g(v))
    /// overrides it to do that work once; the result must equal the two calls'.
    #[inline]
    fn friction_and_rates(&self, v: f64, z: &[f64], modes: &[Self::Mode], out: &mut [f64]) -> f64 {
        self.rates(v, z, modes, out);
        self.friction_in_modes(v, z, modes)
    }

    /// An estimate of the fastest rate \[1/s\] of the internal states at `(v, z)`: the magnitude of
    /// the largest eigenvalue of `∂ż/∂z` (a bristle model: `σ₀|v|/g(v)`). An explicit integrator
    /// bounds its step by it (the simulation crate's `HybridRk4`); 0 (the
    /// default) means the model sets no bound (GMS: its slip law's rate `C/s(v)` is far below the
    /// steps used).
    #[inline]
    fn fastest_rate(&self, _v: f64, _z: &[f64]) -> f64 {
        0.0
    }

    /// A state outside the set the model keeps it in, as `(index, value, bound)`: a bristle
    /// deflection beyond `sup g / σ₀` (where the curve's bound is known), which only a numerical
    /// failure produces. The integrator checks it after every step and reports the time. Default:
    /// none.
    #[inline]
    fn state_out_of_bounds(&self, _v: f64, _z: &[f64]) -> Option<(usize, f64, f64)> {
        None
    }

    /// Whether the model's force and switching depend on the applied force (a stuck body's friction
    /// is the force that holds it: the static model). If so, the integrator calls the `*_with_force`
    /// hooks below with the applied force; their defaults ignore it.
    const USES_FORCE: bool = false;
    /// The force the plant feels with the applied force `u` known (default: [`FrictionModel::friction`]).
    #[inline]
    fn friction_with_force(&self, v: f64, z: &[f64], _modes: &[Self::Mode], _u: f64) -> f64 {
        self.friction(v, z)
    }
    /// [`FrictionModel::friction_and_rates`] with the applied force known.
    #[inline]
    fn friction_and_rates_with_force(&self, v: f64, z: &[f64], modes: &[Self::Mode], _u: f64, out: &mut [f64]) -> f64 {
        self.friction_and_rates(v, z, modes, out)
    }
    /// [`FrictionModel::switching_value`] with the applied force known.
    #[inline]
    fn switching_value_with_force(&self, i: usize, mode: Self::Mode, v: f64, z: &[f64], _u: f64) -> f64 {
        self.switching_value(i, mode, v, z)
    }
    /// [`FrictionModel::update_modes`] with the applied force known.
    #[inline]
    fn update_modes_with_force(
        &self,
        v: f64,
        z: &[f64],
        modes: &mut [Self::Mode],
        _u: f64,
        on_switch: impl FnMut(usize, Transition),
    ) -> usize {
        self.update_modes(v, z, modes, on_switch)
    }

    /// Element `i`'s switching function in `mode` at `(v, z)`; see [`FrictionModel::fires`].
    fn switching_value(&self, i: usize, mode: Self::Mode, v: f64, z: &[f64]) -> f64;
    /// Whether switching value `g` of an element in `mode` calls for a mode change (default: `g < 0`).
    #[inline]
    fn fires(&self, _mode: Self::Mode, g: f64) -> bool {
        g < 0.0
    }
    /// Brings every mode in line with the model's switching rules at `(v, z)`, calling
    /// `on_switch(i, transition)` for each change; returns how many there were.
    fn update_modes(
        &self,
        v: f64,
        z: &[f64],
        modes: &mut [Self::Mode],
        on_switch: impl FnMut(usize, Transition),
    ) -> usize;

    /// Checks that `z` is a state the model can be in at velocity `v` with every element in its
    /// rest mode (for example: a sticking block not past its threshold); the error names the state.
    fn check_initial(&self, v: f64, z: &[f64]) -> Result<(), ParamError>;

    /// Advances `z` and the modes exactly (or as accurately as the model allows) over `dt` at the
    /// constant velocity `v`: prescribed motion that is linear in time.
    fn advance_at_constant_velocity(
        &self,
        v: f64,
        dt: f64,
        z: &mut [f64],
        modes: &mut [Self::Mode],
        on_switch: impl FnMut(usize, Transition),
    );

    /// [`FrictionModel::advance_at_constant_velocity`] for a model that integrates numerically at
    /// constant v (the elasto-plastic blend), with the largest `|λ| h` its sub-steps may take, λ the
    /// states' fastest rate, which must be > 0 (`run_motion` checks it); a model with a closed form
    /// ignores it (the default).
    #[inline]
    fn advance_at_constant_velocity_bounded(
        &self,
        v: f64,
        dt: f64,
        _max_rate_times_step: f64,
        z: &mut [f64],
        modes: &mut [Self::Mode],
        on_switch: impl FnMut(usize, Transition),
    ) {
        self.advance_at_constant_velocity(v, dt, z, modes, on_switch)
    }

    /// Sets the states that follow the position and the time (a [`WithTerms`] wrapper's) to where
    /// a run starts: `t_s` and `x_m`. The prescribed-motion path calls it at the first sample and a
    /// plant's state at its position; the default (a model whose force depends on `v` and `z` alone)
    /// does nothing.
    #[inline]
    fn place(&self, _t_s: f64, _x_m: f64, _z: &mut [f64]) {}

    /// The name of state `i` (`F_1…F_N` for GMS, `z` for a bristle model).
    fn state_label(&self, i: usize) -> Label;
    /// The name of element `i`'s mode flag (`stick_1…stick_N` for GMS).
    fn mode_label(&self, i: usize) -> Label;
    /// The value recorded for a mode (GMS: whether the block sticks).
    fn mode_flag(&self, mode: Self::Mode) -> bool;
}

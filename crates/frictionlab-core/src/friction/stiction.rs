//! The static model with true stiction: Coulomb, viscous and Stribeck friction while sliding, and a
//! stuck body held by whatever force it takes up to the static force (Armstrong-Hélouvry, Dupont &
//! Canudas de Wit, "A survey of models, analysis tools and compensation methods for the control of
//! machines with friction", Automatica 30(7), 1994; the stick set exact, not Karnopp's 1985 band).
//!
//! Sliding in direction d: `F = d s(|v|) + σ₂ v`, s any Stribeck curve of the project, F_S = s(0).
//! Stuck (v = 0): `F = u`, the applied force, so the body does not accelerate, as long as
//! `|u| ≤ F_S`. Both transitions are located as events by the integrator: breakaway where |u|
//! reaches F_S (`F_S(1 + tol) − |u|` through zero), and the stop where v passes through zero while
//! `|u| ≤ F_S`; with |u| > F_S there the body reverses without stopping. The one mode is GMS's
//! [`BlockMode`] (stick, or slip in a direction); there are no internal states.
//!
//! The model needs the applied force ([`FrictionModel::USES_FORCE`]): without it (prescribed
//! motion, [`FrictionModel::friction`]) a stuck body's friction is indeterminate and reported as 0,
//! and the mode follows the velocity (stuck where v = 0). At a stop the velocity is the located
//! crossing's, within round-off of zero (the states are continuous at a switch), and stays there.

use super::gms::{Direction, BREAKAWAY_TOLERANCE};
use super::{BlockMode, FrictionModel, Label, Transition};
use crate::error::{check, ParamError};
use crate::friction::{FromParameters, Parameter, ParameterSource, Parameters, VISCOUS};
use crate::stribeck::StribeckCurve;

/// The static model over a Stribeck curve `C`.
#[derive(Debug, Clone, PartialEq)]
pub struct Static<C> {
    curve: C,
    viscous_n_s_per_m: f64,
    static_n: f64,
}

impl<C: StribeckCurve> Static<C> {
    /// Validates: σ₂ ≥ 0 finite, and the curve positive everywhere (a sliding friction that
    /// vanished or pushed would not be friction).
    pub fn new(curve: C, viscous_n_s_per_m: f64) -> Result<Self, ParamError> {
        check::non_negative("viscous_n_s_per_m", viscous_n_s_per_m)?;
        if !curve.is_positive_everywhere() {
            return Err(ParamError::new(
                "stribeck",
                curve.lower_bound(),
                "must be positive at every speed: it is the sliding friction",
            ));
        }
        let static_n = curve.eval(0.0);
        Ok(Self {
            curve,
            viscous_n_s_per_m,
            static_n,
        })
    }
    pub fn curve(&self) -> &C {
        &self.curve
    }
    pub fn viscous_n_s_per_m(&self) -> f64 {
        self.viscous_n_s_per_m
    }
    /// F_S = s(0).
    pub fn static_n(&self) -> f64 {
        self.static_n
    }
    #[inline]
    fn sliding(&self, d: f64, v: f64) -> f64 {
        d * self.curve.eval(v.abs()) + self.viscous_n_s_per_m * v
    }
    /// `F_S(1 + tol) − |u|`: how far the applied force is from breaking the body away.
    #[inline]
    fn breakaway_margin(&self, u: f64) -> f64 {
        self.static_n * (1.0 + BREAKAWAY_TOLERANCE) - u.abs()
    }
}

impl<C: StribeckCurve> FrictionModel for Static<C> {
    type Mode = BlockMode;
    const USES_FORCE: bool = true;

    fn states(&self) -> usize {
        0
    }
    fn modes(&self) -> usize {
        1
    }
    fn rest_mode(&self) -> BlockMode {
        BlockMode::Stick
    }
    /// `s(|v|) sgn(v) + σ₂ v`: 0 at rest, where the force that holds the body is unknown here.
    fn friction(&self, v: f64, _: &[f64]) -> f64 {
        if v == 0.0 {
            0.0
        } else {
            self.sliding(v.signum(), v)
        }
    }
    fn friction_in_modes(&self, v: f64, _: &[f64], modes: &[BlockMode]) -> f64 {
        match modes[0] {
            BlockMode::Slip(d) => self.sliding(d.sign(), v),
            BlockMode::Stick => 0.0,
        }
    }
    fn rates(&self, _: f64, _: &[f64], _: &[BlockMode], _: &mut [f64]) {}
    /// Stuck: the applied force itself (the body does not accelerate).
    #[inline]
    fn friction_with_force(&self, v: f64, z: &[f64], modes: &[BlockMode], u: f64) -> f64 {
        match modes[0] {
            BlockMode::Stick => u,
            BlockMode::Slip(_) => self.friction_in_modes(v, z, modes),
        }
    }
    #[inline]
    fn friction_and_rates_with_force(&self, v: f64, z: &[f64], modes: &[BlockMode], u: f64, _: &mut [f64]) -> f64 {
        self.friction_with_force(v, z, modes, u)
    }
    /// Without the force: sliding `dir·v`; stuck, nothing to watch.
    fn switching_value(&self, _: usize, mode: BlockMode, v: f64, _: &[f64]) -> f64 {
        match mode {
            BlockMode::Slip(d) => d.sign() * v,
            BlockMode::Stick => 1.0,
        }
    }
    /// Sliding: `dir·v` (fires at ≤ 0, the velocity through zero); stuck: `F_S(1 + tol) − |u|`
    /// (fires below 0, breakaway).
    fn switching_value_with_force(&self, _: usize, mode: BlockMode, v: f64, _: &[f64], u: f64) -> f64 {
        match mode {
            BlockMode::Slip(d) => d.sign() * v,
            BlockMode::Stick => self.breakaway_margin(u),
        }
    }
    fn fires(&self, mode: BlockMode, g: f64) -> bool {
        mode.fires(g)
    }
    /// Without the force (prescribed motion): stuck where v = 0, sliding in v's direction elsewhere.
    fn update_modes(
        &self,
        v: f64,
        _: &[f64],
        modes: &mut [BlockMode],
        mut on_switch: impl FnMut(usize, Transition),
    ) -> usize {
        let want = if v == 0.0 {
            BlockMode::Stick
        } else {
            BlockMode::Slip(Direction::of(v))
        };
        if modes[0] == want {
            return 0;
        }
        let mut n = 0;
        if !modes[0].is_stick() {
            on_switch(0, Transition::Stick);
            n += 1;
        }
        if !want.is_stick() {
            on_switch(0, Transition::Breakaway);
            n += 1;
        }
        modes[0] = want;
        n
    }
    /// With the force: a sliding body whose velocity has reached zero stops if `|u| ≤ F_S` and else
    /// reverses; a stuck body breaks away once `|u| > F_S`, in the direction of u.
    fn update_modes_with_force(
        &self,
        v: f64,
        _: &[f64],
        modes: &mut [BlockMode],
        u: f64,
        mut on_switch: impl FnMut(usize, Transition),
    ) -> usize {
        let mut n = 0;
        if let BlockMode::Slip(d) = modes[0] {
            if d.sign() * v <= 0.0 {
                modes[0] = BlockMode::Stick;
                on_switch(0, Transition::Stick);
                n += 1;
            }
        }
        if modes[0].is_stick() && !(self.breakaway_margin(u) >= 0.0) {
            modes[0] = BlockMode::Slip(Direction::of(u));
            on_switch(0, Transition::Breakaway);
            n += 1;
        }
        n
    }
    fn check_initial(&self, _: f64, _: &[f64]) -> Result<(), ParamError> {
        Ok(())
    }
    fn advance_at_constant_velocity(
        &self,
        v: f64,
        _: f64,
        z: &mut [f64],
        modes: &mut [BlockMode],
        on_switch: impl FnMut(usize, Transition),
    ) {
        self.update_modes(v, z, modes, on_switch);
    }
    fn state_label(&self, _: usize) -> Label {
        Label { stem: "", index: None }
    }
    fn mode_label(&self, _: usize) -> Label {
        Label {
            stem: "stuck",
            index: None,
        }
    }
    fn mode_flag(&self, mode: BlockMode) -> bool {
        mode.is_stick()
    }
}

impl<C> Parameters for Static<C> {
    const PARAMETERS: &'static [Parameter] = &[VISCOUS, Parameter::curve("s(v), the Stribeck curve (F_S = s(0))")];
}

impl<P: ParameterSource> FromParameters<P> for Static<P::Curve> {
    fn from_parameters(src: &P) -> Result<Self, P::Error> {
        let ps = Self::PARAMETERS;
        Ok(Static::new(
            src.need_curve(&ps[1])?,
            src.scalar(&ps[0])?.unwrap_or(0.0),
        )?)
    }
}

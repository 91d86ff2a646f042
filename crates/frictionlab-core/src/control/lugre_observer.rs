//! The observer-based friction compensator of Canudas de Wit, Olsson, Åström & Lischinsky (IEEE TAC
//! 40(3), 1995, Section V): the LuGre model's bristle state is not measured, so it is estimated by an
//! observer driven by the measured velocity and corrected by the position error,
//!
//! `ż̂ = v − σ₀ |v| ẑ / g(v) − k e`,   `F̂ = σ₀ ẑ + σ₁(v) ż̂ + σ₂ v`,   `e = x − x_d`,
//!
//! and `F̂` is added to the feedback. The feedback here is the one every compensator of this crate
//! uses (eq. 20 of Nilkhamhang & Sano: `m (ẍ_d + κ ė₁) + κ e₂ + e₁`, e₁ = −e), so that the
//! compensators differ only in their friction term. The paper shows the error dynamics passive for
//! k > 0; with k = 0 the observer is the model run open loop on the measured velocity.
//!
//! Sampled: at each sample F̂ is read from ẑ and the measured v, then ẑ is carried to the next sample
//! by the bristle equation's exact solution at that v ([`FrictionModel::advance_at_constant_velocity`])
//! plus the correction `−k e T_s` for the error held over the sample.

use super::{eq20_feedback, Controller, Measurement, Setpoint};
use crate::error::{check, ParamError};
use crate::friction::{Direction, FrictionModel, LuGre};
use crate::stribeck::StribeckCurve;

/// Gains of the observer-based compensator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LuGreObserverParams {
    /// m, the mass the feedforward uses \[kg\].
    pub mass_kg: f64,
    /// κ of the feedback \[1/s\].
    pub kappa: f64,
    /// k, the observer's gain on the position error \[1/s\].
    pub observer_gain_per_s: f64,
}

impl LuGreObserverParams {
    /// m = 1 kg, κ = 200, k = 1000 1/s (k T_s = 0.1 at 10 kHz; chosen in docs/models.md).
    pub fn paper() -> Self {
        Self {
            mass_kg: 1.0,
            kappa: 200.0,
            observer_gain_per_s: 1000.0,
        }
    }
}

/// The compensator: its gains and the LuGre model its observer runs.
#[derive(Debug, Clone, PartialEq)]
pub struct LuGreObserver<C> {
    p: LuGreObserverParams,
    model: LuGre<C>,
}

/// The observer's state: ẑ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LuGreObserverState {
    pub z_hat_m: f64,
}

impl<C: StribeckCurve + Clone + core::fmt::Debug> LuGreObserver<C> {
    /// Validates: m > 0, κ > 0, k ≥ 0, all finite.
    pub fn new(model: LuGre<C>, p: LuGreObserverParams) -> Result<Self, ParamError> {
        check::positive("mass_kg", p.mass_kg)?;
        check::positive("kappa", p.kappa)?;
        check::non_negative("observer_gain_per_s", p.observer_gain_per_s)?;
        Ok(Self { p, model })
    }
    pub fn params(&self) -> &LuGreObserverParams {
        &self.p
    }
    pub fn model(&self) -> &LuGre<C> {
        &self.model
    }
}

impl<C: StribeckCurve + Clone + core::fmt::Debug> Controller for LuGreObserver<C> {
    type State = LuGreObserverState;

    fn initial_state(&self) -> Self::State {
        LuGreObserverState { z_hat_m: 0.0 }
    }

    fn term_names(&self) -> &'static [&'static str] {
        &["feedforward", "feedback", "friction"]
    }

    /// F̂ from ẑ at this sample, then ẑ carried over the sample (see the module docs).
    fn step(&self, s: &mut Self::State, m: &Measurement, r: &Setpoint, dt: f64, terms: &mut [f64]) -> f64 {
        let p = &self.p;
        let v = m.v_m_per_s;
        let e = m.x_m - r.x_m;
        let z = s.z_hat_m;
        let zdot = self.model.bristle_rate(v, z) - p.observer_gain_per_s * e;
        let friction = self.model.force_with_rate(v, z, zdot);
        // carry ẑ to the next sample: the bristle equation at the measured v (its exact solution
        // does not depend on the direction mode, which only an integrator needs), and the correction
        let mut zs = [z];
        self.model
            .advance_at_constant_velocity(v, dt, &mut zs, &mut [Direction::of(v)], |_, _| {});
        s.z_hat_m = zs[0] - p.observer_gain_per_s * e * dt;
        let (ff, fb, _) = eq20_feedback(p.mass_kg, p.kappa, m, r);
        terms[0] = ff;
        terms[1] = fb;
        terms[2] = friction;
        ff + fb + friction
    }

    fn state_is_finite(&self, s: &Self::State) -> bool {
        s.z_hat_m.is_finite()
    }
}

//! Model-based friction compensation: the feedback of eq. (20) with a known mass, an optional
//! integral, and a friction estimate from an identified dynamic friction model, integrated inside
//! the controller:
//!
//! `u = m (ẍ_d + κ ė₁) + κ e₂ + e₁ + k_I ∫e₁ dt + F̂`,   `e₁ = x_d − x`, `e₂ = ė₁ + κ e₁`.
//!
//! The feedback is the oracle's and the adaptive compensator's (with κ = 200 on 1 kg it is a PD with
//! k_P = κ² + 1 and k_D = κ(1 + m)), so the three differ only in the friction term. `F̂` comes from
//! the model's own states, advanced once a sample by the exact solution at constant velocity
//! ([`FrictionModel::advance_at_constant_velocity`]), driven by ([`FrictionDrive`]):
//! * the **desired** motion (feedforward): over the coming sample at `v̄ = ẋ_d + ẍ_d T_s/2`, the
//!   mean desired velocity of a constant-acceleration sample, and `F̂` read at the sample's middle
//!   (the zero-order hold applies one force over the sample; its middle is the best single point).
//!   Free of sensor noise and delay; right as long as the stage follows the reference;
//! * the **measured** motion: over the last sample at `(x_k − x_{k−1})/T_s`, the measured
//!   displacement; `F̂` at its end. It follows what the stage did, a sample late, with the encoder's
//!   quantisation in it;
//! * **both**: the states follow the measured motion, and `F̂` is predicted from them half a sample
//!   ahead along the desired velocity.
//!
//! **With a disturbance observer** ([`ModelBasedParams::observer`]): the stack a careful drive
//! engineer builds, the identified model as feed-forward and an observer
//! ([`DisturbanceObserver`]) for what it misses. The observer sees the force the model does not
//! account for, `u − F̂`, so its estimate is the residual `d̂ = Q (u − F̂ − m s v̂)` (the model's error
//! and any load), not the friction the model already supplies: `u_k = … + F̂_k + d̂_k`, the observer
//! fed `u_{k−1} − F̂_{k−1}` and the measured velocity, its nominal mass the compensator's `m`.

use super::dob::{DisturbanceObserver, ObserverState};
use super::{eq20_feedback, Controller, Measurement, Setpoint};
use crate::error::{check, ParamError};
use crate::friction::FrictionModel;

/// The most states and modes a model may have here (the state lives in fixed arrays).
pub const MAX_MODEL_STATES: usize = 16;

/// Advances a model's states (its first `states()` of `z`, `modes()` of `modes`) by `dt` at the
/// constant velocity `v`: how a compensator that carries a model integrates it.
#[inline]
pub(crate) fn advance_model<F: FrictionModel>(
    model: &F,
    z: &mut [f64; MAX_MODEL_STATES],
    modes: &mut [F::Mode; MAX_MODEL_STATES],
    v: f64,
    dt: f64,
) {
    let (n, nm) = (model.states(), model.modes());
    model.advance_at_constant_velocity(v, dt, &mut z[..n], &mut modes[..nm], |_, _| {});
}

/// Which motion drives the compensator's friction model (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrictionDrive {
    #[default]
    Desired,
    Measured,
    Both,
}

/// Gains of the model-based compensator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelBasedParams {
    /// m, the mass the feedforward uses \[kg\].
    pub mass_kg: f64,
    /// κ of eqs. (19)–(20) \[1/s\].
    pub kappa: f64,
    /// k_I of the optional integral \[N/(m s)\] (0: none).
    pub ki_n_per_m_s: f64,
    pub drive: FrictionDrive,
    /// A disturbance observer for what the model misses (module docs); None: the model alone.
    pub observer: Option<DisturbanceObserver>,
}

impl ModelBasedParams {
    /// κ = 200 (the paper's), m = 1 kg, no integral, driven by the desired motion.
    pub fn paper() -> Self {
        Self {
            mass_kg: 1.0,
            kappa: 200.0,
            ki_n_per_m_s: 0.0,
            drive: FrictionDrive::Desired,
            observer: None,
        }
    }
}

/// The compensator: its gains and the friction model it carries.
#[derive(Debug, Clone, PartialEq)]
pub struct ModelBased<F> {
    p: ModelBasedParams,
    model: F,
}

/// The model's states and modes, the integral, and the last measured position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelBasedState<M> {
    pub z: [f64; MAX_MODEL_STATES],
    pub modes: [M; MAX_MODEL_STATES],
    pub integral_m_s: f64,
    /// the observer's state and the last command less its friction term, `u_{k−1} − F̂_{k−1}`
    pub observer: ObserverState,
    pub residual_prev_n: f64,
    x_prev_m: f64,
    started: bool,
}

impl<F: FrictionModel> ModelBased<F> {
    /// Validates the gains (m > 0, κ > 0, k_I ≥ 0, all finite) and the model's size.
    pub fn new(model: F, p: ModelBasedParams) -> Result<Self, ParamError> {
        check::positive("mass_kg", p.mass_kg)?;
        check::positive("kappa", p.kappa)?;
        check::non_negative("ki_n_per_m_s", p.ki_n_per_m_s)?;
        let size = model.states().max(model.modes());
        if size > MAX_MODEL_STATES {
            return Err(ParamError::new(
                "friction model",
                size as f64,
                "has more states or modes than the compensator holds (16)",
            ));
        }
        Ok(Self { p, model })
    }

    pub fn params(&self) -> &ModelBasedParams {
        &self.p
    }

    pub fn model(&self) -> &F {
        &self.model
    }

    /// Advances the model's states by `dt` at velocity `v`.
    #[inline]
    fn advance(&self, z: &mut [f64; MAX_MODEL_STATES], modes: &mut [F::Mode; MAX_MODEL_STATES], v: f64, dt: f64) {
        advance_model(&self.model, z, modes, v, dt)
    }
}

impl<F: FrictionModel> Controller for ModelBased<F> {
    type State = ModelBasedState<F::Mode>;

    fn initial_state(&self) -> Self::State {
        ModelBasedState {
            z: [0.0; MAX_MODEL_STATES],
            modes: [self.model.rest_mode(); MAX_MODEL_STATES],
            integral_m_s: 0.0,
            observer: ObserverState::default(),
            residual_prev_n: 0.0,
            x_prev_m: 0.0,
            started: false,
        }
    }

    fn term_names(&self) -> &'static [&'static str] {
        match self.p.observer {
            None => &["feedforward", "feedback", "friction"],
            Some(_) => &["feedforward", "feedback", "friction", "disturbance"],
        }
    }

    fn step(&self, s: &mut Self::State, m: &Measurement, r: &Setpoint, dt: f64, terms: &mut [f64]) -> f64 {
        let p = &self.p;
        let n = self.model.states();
        if !s.started {
            s.x_prev_m = m.x_m;
            s.started = true;
            // a model with terms sees the position and the time where the loop starts (its map is
            // read at the motion it follows, not at a copy integrated from 0)
            let x0 = match p.drive {
                FrictionDrive::Desired => r.x_m,
                FrictionDrive::Measured | FrictionDrive::Both => m.x_m,
            };
            self.model.place(m.t_s, x0, &mut s.z[..n]);
        }
        let v_meas = (m.x_m - s.x_prev_m) / dt;
        s.x_prev_m = m.x_m;
        let v_bar = r.v_m_per_s + 0.5 * r.a_m_per_s2 * dt;
        let friction = match p.drive {
            FrictionDrive::Desired => {
                self.advance(&mut s.z, &mut s.modes, v_bar, 0.5 * dt);
                let f = self.model.friction(v_bar, &s.z[..n]);
                self.advance(&mut s.z, &mut s.modes, v_bar, 0.5 * dt);
                f
            }
            FrictionDrive::Measured => {
                self.advance(&mut s.z, &mut s.modes, v_meas, dt);
                self.model.friction(v_meas, &s.z[..n])
            }
            FrictionDrive::Both => {
                self.advance(&mut s.z, &mut s.modes, v_meas, dt);
                let (mut z, mut modes) = (s.z, s.modes);
                self.advance(&mut z, &mut modes, v_bar, 0.5 * dt);
                self.model.friction(v_bar, &z[..n])
            }
        };
        let (ff, fb, e1) = eq20_feedback(p.mass_kg, p.kappa, m, r);
        s.integral_m_s += e1 * dt;
        let fb = fb + p.ki_n_per_m_s * s.integral_m_s;
        terms[0] = ff;
        terms[1] = fb;
        terms[2] = friction;
        match &p.observer {
            None => ff + fb + friction,
            Some(obs) => {
                let d_hat = obs.estimate(&mut s.observer, m.v_m_per_s, s.residual_prev_n, dt);
                terms[3] = d_hat;
                let residual = ff + fb + d_hat;
                s.residual_prev_n = residual;
                residual + friction
            }
        }
    }

    fn state_is_finite(&self, s: &Self::State) -> bool {
        s.z[..self.model.states()].iter().all(|v| v.is_finite())
            && s.integral_m_s.is_finite()
            && s.observer.xi.is_finite()
            && s.observer.x2.is_finite()
            && s.residual_prev_n.is_finite()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::friction::Gms;
    use crate::stribeck::ExponentialStribeck;

    fn gms() -> Gms<[f64; 2], ExponentialStribeck> {
        Gms::new([1e4, 5e3], [0.6, 0.4], 24.0, ExponentialStribeck::paper()).unwrap()
    }

    /// Driven by the desired motion, the compensator's friction is the model's along that motion,
    /// read at each sample's middle: the same as advancing a copy of the model by hand.
    #[test]
    fn desired_drive_reads_the_model_at_each_samples_middle() {
        let c = ModelBased::new(gms(), ModelBasedParams::paper()).unwrap();
        let mut s = c.initial_state();
        let model = gms();
        let (mut z, mut modes) = ([0.0; 2], [model.rest_mode(); 2]);
        let dt = 1e-4;
        let mut terms = [0.0; 3];
        for k in 0..10_000 {
            let t = k as f64 * dt;
            // a 2 mm/s² ramp up from rest (1 mm in 1 s): presliding, then breakaway, then slip
            let r = Setpoint {
                x_m: 1e-3 * t * t,
                v_m_per_s: 2e-3 * t,
                a_m_per_s2: 2e-3,
            };
            let m = Measurement {
                t_s: t,
                x_m: r.x_m,
                v_m_per_s: r.v_m_per_s,
            };
            let u = c.step(&mut s, &m, &r, dt, &mut terms);
            let v_bar = r.v_m_per_s + 0.5 * r.a_m_per_s2 * dt;
            model.advance_at_constant_velocity(v_bar, 0.5 * dt, &mut z, &mut modes, |_, _| {});
            let f = model.friction(v_bar, &z);
            model.advance_at_constant_velocity(v_bar, 0.5 * dt, &mut z, &mut modes, |_, _| {});
            assert_eq!(terms[2].to_bits(), f.to_bits(), "sample {k}");
            // on the reference: only the feedforward m ẍ_d and the friction
            assert!((u - (2e-3 + f)).abs() < 1e-12);
        }
        assert!(
            modes.iter().all(|m| !m.is_stick()),
            "both blocks slip by the end: {modes:?}"
        );
        assert!(terms[2] > 0.2, "{}", terms[2]);
    }

    /// The measured drive follows the measured displacement; "both" predicts half a sample along the
    /// desired velocity from the measured states. On a constant-velocity motion that the stage
    /// follows exactly, the three agree once the blocks slip at steady state.
    #[test]
    fn the_three_drives_agree_on_a_steady_slip() {
        let dt = 1e-4;
        let v = 2e-3;
        let mut last = [0.0; 3];
        for (j, drive) in [FrictionDrive::Desired, FrictionDrive::Measured, FrictionDrive::Both]
            .into_iter()
            .enumerate()
        {
            let c = ModelBased::new(
                gms(),
                ModelBasedParams {
                    drive,
                    ..ModelBasedParams::paper()
                },
            )
            .unwrap();
            let mut s = c.initial_state();
            let mut terms = [0.0; 3];
            for k in 0..20_000 {
                let t = k as f64 * dt;
                let r = Setpoint {
                    x_m: v * t,
                    v_m_per_s: v,
                    a_m_per_s2: 0.0,
                };
                let m = Measurement {
                    t_s: t,
                    x_m: v * t,
                    v_m_per_s: v,
                };
                c.step(&mut s, &m, &r, dt, &mut terms);
            }
            last[j] = terms[2];
        }
        let s_v = ExponentialStribeck::paper();
        let steady = crate::stribeck::StribeckCurve::eval(&s_v, v);
        for f in last {
            assert!((f - steady).abs() < 1e-9 * steady, "{f} vs s(v) = {steady}");
        }
    }

    #[test]
    fn rejects_bad_gains_by_name() {
        for (field, p) in [
            (
                "mass_kg",
                ModelBasedParams {
                    mass_kg: 0.0,
                    ..ModelBasedParams::paper()
                },
            ),
            (
                "kappa",
                ModelBasedParams {
                    kappa: f64::NAN,
                    ..ModelBasedParams::paper()
                },
            ),
            (
                "ki_n_per_m_s",
                ModelBasedParams {
                    ki_n_per_m_s: -1.0,
                    ..ModelBasedParams::paper()
                },
            ),
        ] {
            assert_eq!(ModelBased::new(gms(), p).unwrap_err().field, field);
        }
    }
}

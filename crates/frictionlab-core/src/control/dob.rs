//! The disturbance observer (DOB): the compensator drives ship against friction.
//!
//! The law: the paper's PD with the mass feed-forward plus the estimated disturbance,
//! `u_k = k_P e_k + k_D ė_k + m_n ẍ_d,k + d̂_k`, `e = x_d − x̂`. The observer estimates what the
//! nominal mass `m_n` does not explain, `d = u − m_n ẍ` (friction and any load force), through a
//! low-pass `Q` of bandwidth `W`, `d̂ = Q (u − m_n s v̂)`, written without differentiating the
//! velocity: `Q s = W − W Q` for the first order.
//!
//! * **First order**, `Q = W/(s + W)`: `ξ_k = e^{−W T} ξ_{k−1} + (1 − e^{−W T}) (u_{k−1} + m_n W v̂_k)`,
//!   `d̂_k = ξ_k − m_n W v̂_k`, with `ξ_0 = 0`, `u_{−1} = 0`.
//! * **Second order**, the binomial `Q = W²/(s + W)²`: the first-order stage's output
//!   `p = ξ − m_n W v̂` filtered once more, `ẋ₂ = −W x₂ + W p`, `d̂ = x₂`. As a state space in
//!   `(ξ, x₂)` with the inputs `(u, v̂)`: `A = [[−W, 0], [W, −W]]`, `B = [[W, m_n W²], [0, −m_n W²]]`,
//!   discretised exactly under a zero-order hold of both inputs over the sample:
//!   `Φ = e^{−WT} [[1, 0], [WT, 1]]`, `Γ = [[g₁ W, g₁ m_n W²], [g₂ W, (g₂ − g₁) m_n W²]]` with
//!   `g₁ = (1 − e^{−WT})/W` and `g₂ = (1 − e^{−WT} − WT e^{−WT})/W`, so that `d̂_k = x₂,k`.
//!
//! `u_{k−1}` is the controller's own last command (what it knows was applied; behind a saturating or
//! delaying drive the plant felt something else, and the observer sees the difference as disturbance).
//! `W` must lie in `(0, π/T_s)`: a step whose sample period breaks that is an error value (NaN), which
//! every loop reports. The discretisation's constants are computed once per sample period (kept in
//! the state), so a step is a handful of multiply-adds.

use super::{Controller, Measurement, Setpoint};
use crate::error::{check, ParamError};
use crate::friction::{FromParameters, Parameter, ParameterSource, Parameters};
use crate::math::Real;

/// The observer's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DobOrder {
    First,
    Second,
}

/// The observer alone: the estimate `d̂ = Q (u − m_n s v̂)` from the measured velocity and the force
/// known to have been applied over the last sample (see the module docs). [`Dob`] puts it on the
/// paper's PD; the model-based compensator puts it beside its model, for what the model misses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisturbanceObserver {
    mass_kg: f64,
    cutoff_rad_per_s: f64,
    order: DobOrder,
}

/// The observer's filter states and the discretisation for the sample period it was computed at.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ObserverState {
    pub xi: f64,
    pub x2: f64,
    /// the sample period `constants` belong to (0: not computed yet)
    pub sample_s: f64,
    pub constants: ObserverConstants<f64>,
}

/// The observer's discretisation for one sample period (module docs), in the law's float type: the
/// `f64` observer keeps it in its state, the single-precision one ([`super::DobF32`]) in itself.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ObserverConstants<T> {
    /// `m_n W`
    pub mw: T,
    /// `e^{−W T}`, `1 − e^{−W T}`, and the second order's `Γ` and `Φ₂₁`
    pub decay: T,
    pub gain: T,
    pub g21: T,
    pub g22: T,
    pub phi21: T,
}

impl<T: Real> ObserverConstants<T> {
    /// One sample of the filter: `(ξ, x₂)` advanced on the measured velocity `v` and the force
    /// `u_prev` applied over the last sample; the estimate `d̂` returned.
    #[inline(always)]
    pub fn estimate(&self, order: DobOrder, xi: &mut T, x2: &mut T, v: T, u_prev: T) -> T {
        let mwv = self.mw * v;
        let xi_next = self.decay * *xi + self.gain * (u_prev + mwv);
        let d_hat = match order {
            DobOrder::First => xi_next - mwv,
            DobOrder::Second => {
                *x2 = self.phi21 * *xi + self.decay * *x2 + self.g21 * u_prev + self.g22 * v;
                *x2
            }
        };
        *xi = xi_next;
        d_hat
    }
}

impl DisturbanceObserver {
    /// Validates: the mass and the cut-off finite and > 0; the order 1 or 2.
    pub fn new(mass_kg: f64, cutoff_rad_per_s: f64, order: u8) -> Result<Self, ParamError> {
        check::positive("dob_mass_kg", mass_kg)?;
        check::positive("dob_cutoff_rad_per_s", cutoff_rad_per_s)?;
        let order = match order {
            1 => DobOrder::First,
            2 => DobOrder::Second,
            _ => return Err(ParamError::new("dob_order", order as f64, "it must be 1 or 2")),
        };
        Ok(Self {
            mass_kg,
            cutoff_rad_per_s,
            order,
        })
    }
    /// The observer's bandwidth W \[rad/s\].
    pub fn cutoff_rad_per_s(&self) -> f64 {
        self.cutoff_rad_per_s
    }
    /// The nominal mass m_n \[kg\].
    pub fn mass_kg(&self) -> f64 {
        self.mass_kg
    }
    pub fn order(&self) -> DobOrder {
        self.order
    }

    /// The discretisation's constants for the sample period `t` (module docs), formed in `f64` and
    /// then converted.
    pub fn constants<T: Real>(&self, t: f64) -> ObserverConstants<T> {
        let w = self.cutoff_rad_per_s;
        let decay = crate::math::exp(-w * t);
        let gain = 1.0 - decay;
        let g1 = gain / w;
        let g2 = (gain - w * t * decay) / w;
        let mw2 = self.mass_kg * w * w;
        ObserverConstants {
            mw: T::of(self.mass_kg * w),
            decay: T::of(decay),
            gain: T::of(gain),
            g21: T::of(g2 * w),
            g22: T::of((g2 - g1) * mw2),
            phi21: T::of(w * t * decay),
        }
    }

    /// Whether the sample period `t` can carry the bandwidth: `W t` in `(0, π)`.
    pub fn discretisable(&self, t: f64) -> bool {
        t > 0.0 && self.cutoff_rad_per_s * t < core::f64::consts::PI
    }

    #[cold]
    fn discretise(&self, s: &mut ObserverState, t: f64) {
        s.sample_s = t;
        s.constants = self.constants(t);
    }

    /// One sample: the estimate `d̂_k` from the measured velocity `v̂_k` and the force `u_prev_n`
    /// applied over the last sample; NaN where `W T` is not in `(0, π)`.
    #[inline]
    pub fn estimate(&self, s: &mut ObserverState, v_m_per_s: f64, u_prev_n: f64, dt: f64) -> f64 {
        if dt != s.sample_s {
            if !self.discretisable(dt) {
                // W beyond the Nyquist rate of this sample period: no estimate (the loop reports it)
                return f64::NAN;
            }
            self.discretise(s, dt);
        }
        let ObserverState { xi, x2, constants, .. } = s;
        constants.estimate(self.order, xi, x2, v_m_per_s, u_prev_n)
    }

    pub fn state_is_finite(&self, s: &ObserverState) -> bool {
        s.xi.is_finite() && s.x2.is_finite()
    }
}

/// A disturbance observer on the paper's PD (see the module docs).
///
/// ```
/// use frictionlab_core::control::{Controller, Dob, Measurement, Setpoint};
/// let dob = Dob::new(4e4, 200.0, 1.0, 3000.0, 1).unwrap();
/// let mut s = dob.initial_state();
/// let m = Measurement { t_s: 0.0, x_m: 0.0, v_m_per_s: 0.0 };
/// let r = Setpoint { x_m: 1e-5, v_m_per_s: 0.0, a_m_per_s2: 0.0 };
/// let mut terms = [0.0; 4];
/// // at rest, nothing applied yet: the estimate is 0 and the force the PD's
/// assert!((dob.step(&mut s, &m, &r, 1e-4, &mut terms) - 0.4).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dob {
    kp: f64,
    kd: f64,
    observer: DisturbanceObserver,
}

/// The observer's state and the last command.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DobState {
    pub observer: ObserverState,
    pub u_prev_n: f64,
}

impl Dob {
    /// Validates: `kp`, `kd` finite and ≥ 0; the mass and the cut-off finite and > 0; the order 1 or 2.
    pub fn new(kp: f64, kd: f64, mass_kg: f64, cutoff_rad_per_s: f64, order: u8) -> Result<Self, ParamError> {
        check::non_negative("kp", kp)?;
        check::non_negative("kd", kd)?;
        Ok(Self {
            kp,
            kd,
            observer: DisturbanceObserver::new(mass_kg, cutoff_rad_per_s, order)?,
        })
    }
    /// `(k_P, k_D)`.
    pub fn gains(&self) -> (f64, f64) {
        (self.kp, self.kd)
    }
    /// The observer alone.
    pub fn observer(&self) -> &DisturbanceObserver {
        &self.observer
    }
    /// The observer's bandwidth W \[rad/s\].
    pub fn cutoff_rad_per_s(&self) -> f64 {
        self.observer.cutoff_rad_per_s
    }
    /// The nominal mass m_n \[kg\].
    pub fn mass_kg(&self) -> f64 {
        self.observer.mass_kg
    }
    pub fn order(&self) -> DobOrder {
        self.observer.order
    }
}

impl Controller for Dob {
    type State = DobState;
    fn initial_state(&self) -> DobState {
        DobState::default()
    }
    fn term_names(&self) -> &'static [&'static str] {
        &["p", "d", "feedforward", "disturbance"]
    }
    #[inline]
    fn step(&self, s: &mut DobState, m: &Measurement, r: &Setpoint, dt: f64, terms: &mut [f64]) -> f64 {
        let d_hat = self.observer.estimate(&mut s.observer, m.v_m_per_s, s.u_prev_n, dt);
        let (e, de) = (r.x_m - m.x_m, r.v_m_per_s - m.v_m_per_s);
        let gains = [self.kp, self.kd, self.observer.mass_kg];
        let u = super::pd_plus(gains, e, de, r.a_m_per_s2, d_hat, terms);
        s.u_prev_n = u;
        u
    }
    fn state_is_finite(&self, s: &DobState) -> bool {
        self.observer.state_is_finite(&s.observer) && s.u_prev_n.is_finite()
    }
}

impl Parameters for Dob {
    const PARAMETERS: &'static [Parameter] = &[
        Parameter::scalar("kp", "N/m", "k_P, the PD's proportional gain"),
        Parameter::scalar("kd", "N s/m", "k_D, the PD's derivative gain"),
        Parameter::scalar("dob_mass_kg", "kg", "m_n, the observer's nominal mass"),
        Parameter::scalar(
            "dob_cutoff_rad_per_s",
            "rad/s",
            "W, the observer's bandwidth, below pi/T_s",
        ),
        Parameter::scalar("dob_order", "", "1: Q = W/(s+W); 2: Q = W^2/(s+W)^2").optional(),
    ];
}

impl<P: ParameterSource> FromParameters<P> for Dob {
    fn from_parameters(src: &P) -> Result<Self, P::Error> {
        let ps = Self::PARAMETERS;
        let order = src.scalar(&ps[4])?.unwrap_or(1.0);
        if !(order == 1.0 || order == 2.0) {
            return Err(ParamError::new("dob_order", order, "it must be 1 or 2").into());
        }
        Ok(Dob::new(
            src.need_scalar(&ps[0])?,
            src.need_scalar(&ps[1])?,
            src.need_scalar(&ps[2])?,
            src.need_scalar(&ps[3])?,
            order as u8,
        )?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(dob: &Dob, t: f64, vs: &[f64]) -> Vec<f64> {
        let mut s = dob.initial_state();
        let r = Setpoint::default();
        let mut terms = [0.0; 4];
        vs.iter()
            .map(|&v| {
                let m = Measurement {
                    t_s: 0.0,
                    x_m: 0.0,
                    v_m_per_s: v,
                };
                dob.step(&mut s, &m, &r, t, &mut terms);
                terms[3]
            })
            .collect()
    }

    #[test]
    fn the_first_order_observer_is_its_recursion() {
        let (w, t, mn) = (3000.0, 1e-4, 2.0);
        let dob = Dob::new(0.0, 0.0, mn, w, 1).unwrap();
        let vs = [0.0, 1e-3, 3e-3, 2e-3, -1e-3];
        let got = run(&dob, t, &vs);
        // by hand: u is the estimate itself here (no PD), xi_0 = 0, u_-1 = 0
        let e = (-w * t).exp();
        let (mut xi, mut u) = (0.0, 0.0);
        for (k, &v) in vs.iter().enumerate() {
            xi = e * xi + (1.0 - e) * (u + mn * w * v);
            let d = xi - mn * w * v;
            assert!((got[k] - d).abs() <= 1e-12 * (1.0 + d.abs()), "{k}: {} {}", got[k], d);
            u = d;
        }
    }

    #[test]
    fn the_second_order_observer_is_the_exact_zoh_of_its_state_space() {
        // integrate the continuous state space with the inputs held, finely, and compare
        let (w, t, mn) = (2000.0, 1e-4, 1.5);
        let dob = Dob::new(0.0, 0.0, mn, w, 2).unwrap();
        let vs = [0.0, 1e-3, 3e-3, 2e-3, -1e-3, 0.0];
        let got = run(&dob, t, &vs);
        let (mut xi, mut x2, mut u) = (0.0f64, 0.0f64, 0.0f64);
        for (k, &v) in vs.iter().enumerate() {
            let n = 20000;
            let h = t / n as f64;
            for _ in 0..n {
                // RK4 of xi' = -W xi + W (u + mn W v), x2' = -W x2 + W (xi - mn W v)
                let f = |xi: f64, x2: f64| (-w * xi + w * (u + mn * w * v), -w * x2 + w * (xi - mn * w * v));
                let (a1, b1) = f(xi, x2);
                let (a2, b2) = f(xi + 0.5 * h * a1, x2 + 0.5 * h * b1);
                let (a3, b3) = f(xi + 0.5 * h * a2, x2 + 0.5 * h * b2);
                let (a4, b4) = f(xi + h * a3, x2 + h * b3);
                xi += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
                x2 += h / 6.0 * (b1 + 2.0 * b2 + 2.0 * b3 + b4);
            }
            assert!((got[k] - x2).abs() <= 1e-9 * (1.0 + x2.abs()), "{k}: {} {}", got[k], x2);
            u = x2;
        }
    }

    #[test]
    fn a_constant_disturbance_is_found_and_cancelled() {
        // a mass m a = u - d under the PD and the observer, sampled exactly (zero-order hold): the
        // estimate converges to d and the position error to 0 (a PD alone keeps d/k_P)
        let (m, d, t) = (1.0, 0.7, 1e-4);
        for order in [1, 2] {
            let dob = Dob::new(4e4, 200.0, m, 1000.0, order).unwrap();
            let mut s = dob.initial_state();
            let (mut x, mut v) = (0.0f64, 0.0f64);
            let mut terms = [0.0; 4];
            for _ in 0..4000 {
                let meas = Measurement {
                    t_s: 0.0,
                    x_m: x,
                    v_m_per_s: v,
                };
                let u = dob.step(&mut s, &meas, &Setpoint::default(), t, &mut terms);
                let a = (u - d) / m;
                x += v * t + 0.5 * a * t * t;
                v += a * t;
            }
            assert!((terms[3] - d).abs() < 1e-6, "order {order}: estimate {}", terms[3]);
            assert!(x.abs() < 1e-10, "order {order}: x {x}");
        }
    }

    #[test]
    fn bad_values_are_named() {
        assert!(Dob::new(1.0, 1.0, 0.0, 100.0, 1)
            .unwrap_err()
            .to_string()
            .contains("dob_mass_kg"));
        assert!(Dob::new(1.0, 1.0, 1.0, -1.0, 1)
            .unwrap_err()
            .to_string()
            .contains("dob_cutoff_rad_per_s"));
        assert!(Dob::new(1.0, 1.0, 1.0, 1.0, 3)
            .unwrap_err()
            .to_string()
            .contains("dob_order"));
        // W beyond the Nyquist rate of the sample period (W T > pi): NaN, which the loops report
        let dob = Dob::new(1.0, 1.0, 1.0, 40000.0, 1).unwrap();
        let m = Measurement {
            t_s: 0.0,
            x_m: 0.0,
            v_m_per_s: 0.0,
        };
        let u = dob.step(&mut dob.initial_state(), &m, &Setpoint::default(), 1e-4, &mut [0.0; 4]);
        assert!(u.is_nan());
        assert!(dob.step(&mut dob.initial_state(), &m, &Setpoint::default(), 1e-5, &mut [0.0; 4]) == 0.0);
    }
}

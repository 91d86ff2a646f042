//! The Friedland–Park Coulomb-friction observer (B. Friedland and Y.-J. Park, "On adaptive friction
//! compensation", IEEE Trans. Automatic Control 37(10), 1992): the classic observer baseline of the
//! friction literature, on the paper's PD with the mass feed-forward.
//!
//! The plant as the observer sees it: `m v̇ = u − a σ(v)`, a friction of unknown magnitude `a` (the
//! Coulomb level; here whatever the friction is at the current speed, so a drifting or
//! speed-dependent level is tracked as it changes). The observer, with exponent μ = 1:
//!
//! `â = z − k h(v)`,  `ż = (k/m) σ(v) (u − â σ(v))`,
//!
//! so that `d(â − a)/dt = −(k/m) σ(v)² (â − a)` for a constant `a`, whatever the motion: the
//! estimate converges at the rate `k/m` while the stage moves, and holds while it rests. Friedland
//! and Park write `σ = sgn` and `h = |v|^μ`; here the sign is smoothed over a band δ as drives do,
//! `σ(v) = clamp(v/δ, −1, 1)`, and `h` is its integral (`h(v) = v²/2δ` within the band,
//! `|v| − δ/2` beyond; δ = 0: `sgn` and `|v|`), which keeps the identity above exact. μ = 1 makes the
//! rate independent of the speed (μ > 1 slows it near rest, where the friction matters most).
//!
//! The sampled law, with the measured velocity `v̂_k`, the last command `u_{k−1}` and `T` the sample
//! period (forward Euler over the sample, the force held):
//! `z_k = z_{k−1} + T (k/m) σ_k (u_{k−1} − â_{k−1} σ_k)`, `â_k = z_k − k h(v̂_k)`, and
//! `u_k = k_P e + k_D ė + m ẍ_d + â_k σ_k`, `e = x_d − x̂`. At the first sample `â_0` is the initial
//! estimate. `T k/m` must lie below 1 (the discrete error's factor `1 − T k σ²/m` stays in [0, 1)):
//! a step whose sample period breaks that is an error value (NaN), which every loop reports.

use super::{Controller, Measurement, Setpoint};
use crate::error::{check, ParamError};
use crate::friction::{FromParameters, Parameter, ParameterSource, Parameters};
use crate::math::smoothed_sign;

/// The Friedland–Park observer on the paper's PD (see the module docs).
///
/// ```
/// use frictionlab_core::control::{Controller, FriedlandPark, Measurement, Setpoint};
/// let c = FriedlandPark::new(4e4, 200.0, 1.0, 1000.0, 0.0, 0.5).unwrap();
/// let mut s = c.initial_state();
/// let m = Measurement { t_s: 0.0, x_m: 0.0, v_m_per_s: 1e-3 };
/// let r = Setpoint { x_m: 0.0, v_m_per_s: 1e-3, a_m_per_s2: 0.0 };
/// let mut terms = [0.0; 4];
/// // on the reference, at the first sample: the initial estimate times sgn v
/// assert_eq!(c.step(&mut s, &m, &r, 1e-4, &mut terms), 0.5);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FriedlandPark {
    kp: f64,
    kd: f64,
    mass_kg: f64,
    gain_n_s_per_m: f64,
    band_m_per_s: f64,
    initial_n: f64,
}

/// The observer's state: `z`, the last estimate and command.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FriedlandParkState {
    pub z_n: f64,
    pub a_hat_n: f64,
    pub u_prev_n: f64,
    started: bool,
}

impl FriedlandPark {
    /// Validates: `kp`, `kd`, the band and the initial estimate finite and ≥ 0; the mass and the
    /// gain finite and > 0.
    pub fn new(
        kp: f64,
        kd: f64,
        mass_kg: f64,
        gain_n_s_per_m: f64,
        band_m_per_s: f64,
        initial_n: f64,
    ) -> Result<Self, ParamError> {
        check::non_negative("kp", kp)?;
        check::non_negative("kd", kd)?;
        check::positive("fp_mass_kg", mass_kg)?;
        check::positive("fp_gain_n_s_per_m", gain_n_s_per_m)?;
        check::non_negative("smoothing_band_m_per_s", band_m_per_s)?;
        check::non_negative("fp_initial_n", initial_n)?;
        Ok(Self {
            kp,
            kd,
            mass_kg,
            gain_n_s_per_m,
            band_m_per_s,
            initial_n,
        })
    }

    /// `(σ(v), h(v))`: the smoothed sign and its integral (module docs).
    #[inline]
    fn sign_and_integral(&self, v: f64) -> (f64, f64) {
        let (d, a) = (self.band_m_per_s, v.abs());
        let h = if a < d { 0.5 * v * v / d } else { a - 0.5 * d };
        (smoothed_sign(v, d), h)
    }
}

impl Controller for FriedlandPark {
    type State = FriedlandParkState;
    fn initial_state(&self) -> FriedlandParkState {
        FriedlandParkState::default()
    }
    fn term_names(&self) -> &'static [&'static str] {
        &["p", "d", "feedforward", "friction"]
    }
    #[inline]
    fn step(&self, s: &mut FriedlandParkState, m: &Measurement, r: &Setpoint, dt: f64, terms: &mut [f64]) -> f64 {
        let rate = self.gain_n_s_per_m / self.mass_kg;
        if !(dt > 0.0 && rate * dt < 1.0) {
            return f64::NAN; // the discrete observer's factor leaves [0, 1): the loop reports it
        }
        let (sigma, h) = self.sign_and_integral(m.v_m_per_s);
        if s.started {
            s.z_n += dt * rate * sigma * (s.u_prev_n - s.a_hat_n * sigma);
        } else {
            s.z_n = self.initial_n + self.gain_n_s_per_m * h;
            s.started = true;
        }
        let a_hat = s.z_n - self.gain_n_s_per_m * h;
        s.a_hat_n = a_hat;
        let (e, de) = (r.x_m - m.x_m, r.v_m_per_s - m.v_m_per_s);
        let u = super::pd_plus(
            [self.kp, self.kd, self.mass_kg],
            e,
            de,
            r.a_m_per_s2,
            a_hat * sigma,
            terms,
        );
        s.u_prev_n = u;
        u
    }
    fn state_is_finite(&self, s: &FriedlandParkState) -> bool {
        s.z_n.is_finite() && s.a_hat_n.is_finite() && s.u_prev_n.is_finite()
    }
}

impl Parameters for FriedlandPark {
    const PARAMETERS: &'static [Parameter] = &[
        Parameter::scalar("kp", "N/m", "k_P, the PD's proportional gain"),
        Parameter::scalar("kd", "N s/m", "k_D, the PD's derivative gain"),
        Parameter::scalar("fp_mass_kg", "kg", "m, the observer's and the feed-forward's mass"),
        Parameter::scalar(
            "fp_gain_n_s_per_m",
            "N s/m",
            "k: the estimate converges at k/m, below 1/T_s",
        ),
        Parameter::scalar(
            "smoothing_band_m_per_s",
            "m/s",
            "delta: the sign is v/delta within |v| < delta (0: the bare sign)",
        )
        .optional(),
        Parameter::scalar("fp_initial_n", "N", "the initial estimate of the friction level").optional(),
    ];
}

impl<P: ParameterSource> FromParameters<P> for FriedlandPark {
    fn from_parameters(src: &P) -> Result<Self, P::Error> {
        let ps = Self::PARAMETERS;
        Ok(FriedlandPark::new(
            src.need_scalar(&ps[0])?,
            src.need_scalar(&ps[1])?,
            src.need_scalar(&ps[2])?,
            src.need_scalar(&ps[3])?,
            src.scalar(&ps[4])?.unwrap_or(0.0),
            src.scalar(&ps[5])?.unwrap_or(0.0),
        )?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A mass under a Coulomb friction of level `a` (sampled exactly while it slides one way): the
    /// estimate converges to `a` at the rate k/m, and the position error to 0.
    #[test]
    fn a_coulomb_level_is_found_at_the_rate_k_over_m() {
        let (m, a, t, v0) = (1.0, 0.8, 1e-4, 1e-2);
        let c = FriedlandPark::new(4e4, 200.0, m, 500.0, 1e-5, 0.0).unwrap();
        let mut s = c.initial_state();
        let (mut x, mut v) = (0.0f64, v0);
        let mut terms = [0.0; 4];
        let mut errors = vec![];
        for k in 0..4000 {
            let tk = k as f64 * t;
            let r = Setpoint {
                x_m: v0 * tk,
                v_m_per_s: v0,
                a_m_per_s2: 0.0,
            };
            let meas = Measurement {
                t_s: tk,
                x_m: x,
                v_m_per_s: v,
            };
            let u = c.step(&mut s, &meas, &r, t, &mut terms);
            let acc = (u - a) / m; // sliding forward throughout
            x += v * t + 0.5 * acc * t * t;
            v += acc * t;
            errors.push(s.a_hat_n - a);
        }
        assert!(v > 0.0);
        assert!(errors[3999].abs() < 1e-6, "{}", errors[3999]);
        // after 0.01 s at k/m = 500/s the error has shrunk by about e^-5 (within the PD's transient)
        let ratio = errors[100].abs() / a;
        assert!(ratio < 0.02 && ratio > 1e-4, "{ratio}");
        assert!((x - v0 * 4000.0 * t).abs() < 1e-9, "{}", x - v0 * 4000.0 * t);
    }

    #[test]
    fn the_smoothed_sign_and_its_integral() {
        let c = FriedlandPark::new(0.0, 0.0, 1.0, 1.0, 2e-3, 0.0).unwrap();
        assert_eq!(c.sign_and_integral(1e-3), (0.5, 0.25e-3));
        assert_eq!(c.sign_and_integral(-3e-3), (-1.0, 2e-3));
        let bare = FriedlandPark::new(0.0, 0.0, 1.0, 1.0, 0.0, 0.0).unwrap();
        assert_eq!(bare.sign_and_integral(0.0), (0.0, 0.0));
        assert_eq!(bare.sign_and_integral(-2.0), (-1.0, 2.0));
    }

    #[test]
    fn bad_values_are_named() {
        for (field, e) in [
            ("fp_mass_kg", FriedlandPark::new(1.0, 1.0, 0.0, 1.0, 0.0, 0.0)),
            (
                "fp_gain_n_s_per_m",
                FriedlandPark::new(1.0, 1.0, 1.0, f64::NAN, 0.0, 0.0),
            ),
            (
                "smoothing_band_m_per_s",
                FriedlandPark::new(1.0, 1.0, 1.0, 1.0, -1.0, 0.0),
            ),
            ("fp_initial_n", FriedlandPark::new(1.0, 1.0, 1.0, 1.0, 0.0, -1.0)),
        ] {
            assert_eq!(e.unwrap_err().field, field);
        }
        // k T / m >= 1: NaN, which the loops report
        let c = FriedlandPark::new(1.0, 1.0, 1.0, 2e4, 0.0, 0.0).unwrap();
        let m = Measurement {
            t_s: 0.0,
            x_m: 0.0,
            v_m_per_s: 0.0,
        };
        assert!(c
            .step(&mut c.initial_state(), &m, &Setpoint::default(), 1e-4, &mut [0.0; 4])
            .is_nan());
    }
}

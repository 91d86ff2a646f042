//! Friction feed-forward from a static curve: the other compensator drives ship.
//!
//! The paper's PD with the mass feed-forward plus the static friction curve evaluated at the
//! reference velocity,
//!
//! `u = k_P e + k_D ė + m_n ẍ_d + F̂(ẋ_d)`, `F̂(v) = s(|v|) σ_δ(v) + σ₂ v`,
//!
//! with `s` a Stribeck curve (Coulomb and Stribeck levels), σ₂ the viscous level and `σ_δ` the sign
//! smoothed over a band δ around v = 0, `σ_δ(v) = clamp(v/δ, −1, 1)` (exactly `sgn v` for `|v| ≥ δ`;
//! δ = 0 is the bare sign, 0 at v = 0): a drive's table of friction against speed, here evaluated
//! exactly from the curve, never tabulated. Driven by the reference, not the measurement, it adds no
//! noise and no loop; what the curve misses (presliding, the frictional lag, a drifting level) the PD
//! alone must hold.

use super::{Controller, Measurement, Setpoint};
use crate::error::{check, ParamError};
use crate::friction::{FromParameters, Parameter, ParameterSource, Parameters, VISCOUS};
use crate::math::smoothed_sign;
use crate::stribeck::StribeckCurve;

/// Friction feed-forward on the paper's PD (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct FrictionFeedforward<C> {
    kp: f64,
    kd: f64,
    mass_kg: f64,
    curve: C,
    viscous_n_s_per_m: f64,
    band_m_per_s: f64,
}

impl<C: StribeckCurve> FrictionFeedforward<C> {
    /// Validates: the gains, the mass, the viscous level and the band finite and ≥ 0.
    pub fn new(
        kp: f64,
        kd: f64,
        mass_kg: f64,
        curve: C,
        viscous_n_s_per_m: f64,
        band_m_per_s: f64,
    ) -> Result<Self, ParamError> {
        check::non_negative("kp", kp)?;
        check::non_negative("kd", kd)?;
        check::non_negative("ff_mass_kg", mass_kg)?;
        check::non_negative("viscous_n_s_per_m", viscous_n_s_per_m)?;
        check::non_negative("smoothing_band_m_per_s", band_m_per_s)?;
        Ok(Self {
            kp,
            kd,
            mass_kg,
            curve,
            viscous_n_s_per_m,
            band_m_per_s,
        })
    }

    /// `(k_P, k_D, m_n, the curve, σ₂, δ)`.
    pub fn parts(&self) -> (f64, f64, f64, &C, f64, f64) {
        (
            self.kp,
            self.kd,
            self.mass_kg,
            &self.curve,
            self.viscous_n_s_per_m,
            self.band_m_per_s,
        )
    }

    /// `F̂(v)`, the feed-forward's friction at the velocity `v`.
    #[inline]
    pub fn friction(&self, v: f64) -> f64 {
        self.curve.eval(v.abs()) * smoothed_sign(v, self.band_m_per_s) + self.viscous_n_s_per_m * v
    }
}

impl<C: StribeckCurve + Clone> Controller for FrictionFeedforward<C> {
    type State = ();
    fn initial_state(&self) {}
    fn term_names(&self) -> &'static [&'static str] {
        &["p", "d", "feedforward", "friction"]
    }
    #[inline]
    fn step(&self, _: &mut (), m: &Measurement, r: &Setpoint, _dt: f64, terms: &mut [f64]) -> f64 {
        let (e, de) = (r.x_m - m.x_m, r.v_m_per_s - m.v_m_per_s);
        let f = self.friction(r.v_m_per_s);
        super::pd_plus([self.kp, self.kd, self.mass_kg], e, de, r.a_m_per_s2, f, terms)
    }
}

impl<C> Parameters for FrictionFeedforward<C> {
    const PARAMETERS: &'static [Parameter] = &[
        Parameter::scalar("kp", "N/m", "k_P, the PD's proportional gain"),
        Parameter::scalar("kd", "N s/m", "k_D, the PD's derivative gain"),
        Parameter::scalar("ff_mass_kg", "kg", "m_n, the mass of the acceleration feed-forward"),
        Parameter::curve("s(v), the static curve's Coulomb and Stribeck levels"),
        VISCOUS,
        Parameter::scalar(
            "smoothing_band_m_per_s",
            "m/s",
            "delta: the sign is v/delta within |v| < delta (0: the bare sign)",
        )
        .optional(),
    ];
}

impl<P: ParameterSource> FromParameters<P> for FrictionFeedforward<P::Curve>
where
    P::Curve: StribeckCurve,
{
    fn from_parameters(src: &P) -> Result<Self, P::Error> {
        let ps = Self::PARAMETERS;
        Ok(FrictionFeedforward::new(
            src.need_scalar(&ps[0])?,
            src.need_scalar(&ps[1])?,
            src.need_scalar(&ps[2])?,
            src.need_curve(&ps[3])?,
            src.scalar(&ps[4])?.unwrap_or(0.0),
            src.scalar(&ps[5])?.unwrap_or(0.0),
        )?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stribeck::ExponentialStribeck;

    #[test]
    fn the_law_by_hand() {
        let curve = ExponentialStribeck::paper();
        let ff = FrictionFeedforward::new(4e4, 200.0, 1.0, curve, 0.5, 1e-5).unwrap();
        let m = Measurement {
            t_s: 0.0,
            x_m: 1e-6,
            v_m_per_s: 1e-3,
        };
        let r = Setpoint {
            x_m: 2e-6,
            v_m_per_s: 2e-3,
            a_m_per_s2: 0.1,
        };
        let mut t = [0.0; 4];
        let u = ff.step(&mut (), &m, &r, 1e-4, &mut t);
        let f = curve.eval(2e-3) + 0.5 * 2e-3;
        assert_eq!(t[3], f);
        assert!((u - (4e4 * 1e-6 + 200.0 * 1e-3 + 0.1 + f)).abs() < 1e-14);
        // within the band the sign is linear, outside it the sign itself; odd in v
        assert_eq!(ff.friction(5e-6), curve.eval(5e-6) * 0.5 + 0.5 * 5e-6);
        assert_eq!(ff.friction(-2e-3), -ff.friction(2e-3));
        let bare = FrictionFeedforward::new(0.0, 0.0, 0.0, curve, 0.0, 0.0).unwrap();
        assert_eq!(bare.friction(0.0), 0.0);
        assert_eq!(bare.friction(1e-12), curve.eval(1e-12));
    }

    #[test]
    fn bad_values_are_named() {
        let c = ExponentialStribeck::paper();
        let e = FrictionFeedforward::new(1.0, 1.0, -1.0, c, 0.0, 0.0).unwrap_err();
        assert!(e.to_string().contains("ff_mass_kg"));
        let e = FrictionFeedforward::new(1.0, 1.0, 1.0, c, 0.0, f64::NAN).unwrap_err();
        assert!(e.to_string().contains("smoothing_band_m_per_s"));
    }
}

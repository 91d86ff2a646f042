//! The LuGre model (Canudas de Wit, Olsson, Åström & Lischinsky, "A new model for control of
//! systems with friction", IEEE TAC 40(3), 1995):
//!
//! `ż = v − σ₀ |v| z / g(v)`,   `F = σ₀ z + σ₁(v) ż + σ₂ v`,
//!
//! one bristle state z \[m\], g(v) any Stribeck curve of the project (the 1995 benchmark's is the
//! exponential curve with shape 2). With `micro_damping_velocity_m_per_s = v_d` the micro-damping
//! is velocity dependent, `σ₁(v) = σ₁ exp(−(v/v_d)²)` (Åström & Canudas de Wit, "Revisiting the LuGre
//! friction model", IEEE Control Systems Magazine 28(6), 2008), which makes the model dissipative;
//! without it σ₁ is constant, as in 1995.
//!
//! Facts the tests check: at constant velocity the bristle equation is linear in z, so its exact
//! solution is `z(t) = z_ss + (z₀ − z_ss) e^{−a t}` with `a = σ₀|v|/g(v)` and `z_ss = g(v) sgn(v)/σ₀`;
//! in steady sliding `F = g(v) sgn(v) + σ₂ v`; for a curve that falls with speed `|z| ≤ g(0)/σ₀` is invariant. There are no modes:
//! the model is smooth (stiff, though: the bristle's rate `σ₀|v|/g(v)` reaches 3.7e4 s⁻¹ at
//! 0.37 m/s in the benchmark).

use super::{check_bristle, relax_bristle, reverse_if_needed, Direction, FrictionModel, Transition};
use crate::error::{check, ParamError};
use crate::friction::{FromParameters, Parameter, ParameterSource, Parameters, VISCOUS};
use crate::math::exp;
use crate::stribeck::StribeckCurve;

/// The rule an initial deflection beyond `max(g(0), g(v))/σ₀` breaks (LuGre and elasto-plastic).
pub(crate) const LARGEST_STEADY_DEFLECTION: &str =
    "exceeds the bristles' largest steady deflection max(g(0), g(v))/sigma0";

/// The checks LuGre and the elasto-plastic model share: σ₀ > 0, σ₁ ≥ 0, σ₂ ≥ 0, all finite, and the
/// curve positive everywhere (it divides the bristle equation).
pub(crate) fn check_bristle_gains<C: StribeckCurve>(
    sigma0_n_per_m: f64,
    sigma1_n_s_per_m: f64,
    viscous_n_s_per_m: f64,
    curve: &C,
) -> Result<(), ParamError> {
    check::positive("sigma0_n_per_m", sigma0_n_per_m)?;
    check::non_negative("sigma1_n_s_per_m", sigma1_n_s_per_m)?;
    check::non_negative("viscous_n_s_per_m", viscous_n_s_per_m)?;
    if !curve.is_positive_everywhere() {
        return Err(ParamError::new(
            "stribeck",
            curve.lower_bound(),
            "must be positive at every speed: the bristle equation divides by g(v)",
        ));
    }
    Ok(())
}

/// The LuGre model over a Stribeck curve `C`.
#[derive(Debug, Clone, PartialEq)]
pub struct LuGre<C> {
    sigma0_n_per_m: f64,
    sigma1_n_s_per_m: f64,
    viscous_n_s_per_m: f64,
    micro_damping_velocity_m_per_s: Option<f64>,
    curve: C,
}

impl<C: StribeckCurve> LuGre<C> {
    /// Validates: σ₀ > 0, σ₁ ≥ 0, σ₂ ≥ 0, all finite; v_d > 0 when given; the curve positive
    /// everywhere (it divides the bristle equation).
    pub fn new(
        sigma0_n_per_m: f64,
        sigma1_n_s_per_m: f64,
        viscous_n_s_per_m: f64,
        curve: C,
    ) -> Result<Self, ParamError> {
        check_bristle_gains(sigma0_n_per_m, sigma1_n_s_per_m, viscous_n_s_per_m, &curve)?;
        Ok(Self {
            sigma0_n_per_m,
            sigma1_n_s_per_m,
            viscous_n_s_per_m,
            micro_damping_velocity_m_per_s: None,
            curve,
        })
    }

    /// The dissipative variant: `σ₁(v) = σ₁ exp(−(v/v_d)²)`.
    pub fn with_micro_damping_velocity(mut self, v_d_m_per_s: f64) -> Result<Self, ParamError> {
        check::positive("micro_damping_velocity_m_per_s", v_d_m_per_s)?;
        self.micro_damping_velocity_m_per_s = Some(v_d_m_per_s);
        Ok(self)
    }

    pub fn sigma0_n_per_m(&self) -> f64 {
        self.sigma0_n_per_m
    }
    pub fn curve(&self) -> &C {
        &self.curve
    }

    /// σ₁(v).
    #[inline]
    fn sigma1(&self, v: f64) -> f64 {
        match self.micro_damping_velocity_m_per_s {
            None => self.sigma1_n_s_per_m,
            Some(vd) => {
                let r = v / vd;
                self.sigma1_n_s_per_m * exp(-r * r)
            }
        }
    }

    /// ż at velocity v and bristle deflection z.
    #[inline]
    pub fn bristle_rate(&self, v: f64, z: f64) -> f64 {
        self.rate_at_speed(v, v.abs(), z)
    }

    /// ż with |v| given as `speed` (within a direction of motion, `d·v`: smooth in v).
    #[inline]
    fn rate_at_speed(&self, v: f64, speed: f64, z: f64) -> f64 {
        self.rate_with_curve(v, speed, z, self.curve.eval(v.abs()))
    }

    /// ż with `g = g(|v|)` given.
    #[inline]
    fn rate_with_curve(&self, v: f64, speed: f64, z: f64, g: f64) -> f64 {
        v - self.sigma0_n_per_m * speed * z / g
    }

    /// `σ₀ z + σ₁(v) ż + σ₂ v` for a given ż (an observer's, say, with its correction in it).
    #[inline]
    pub fn force_with_rate(&self, v: f64, z: f64, zdot: f64) -> f64 {
        self.sigma0_n_per_m * z + self.sigma1(v) * zdot + self.viscous_n_s_per_m * v
    }

    #[inline]
    fn force_at_speed(&self, v: f64, speed: f64, z: f64) -> f64 {
        let zdot = self.rate_at_speed(v, speed, z);
        self.sigma0_n_per_m * z + self.sigma1(v) * zdot + self.viscous_n_s_per_m * v
    }
}

impl<C: StribeckCurve + Clone + core::fmt::Debug> FrictionModel for LuGre<C> {
    bristle_mode_items!();

    /// `|z| ≤ sup g/σ₀` is invariant: beyond it only a numerical failure goes.
    #[inline]
    fn state_out_of_bounds(&self, _: f64, z: &[f64]) -> Option<(usize, f64, f64)> {
        super::bristle_out_of_bounds(z[0], self.curve.upper_bound() / self.sigma0_n_per_m)
    }

    fn friction(&self, v: f64, z: &[f64]) -> f64 {
        self.force_at_speed(v, v.abs(), z[0])
    }
    #[inline]
    fn friction_in_modes(&self, v: f64, z: &[f64], modes: &[Direction]) -> f64 {
        self.force_at_speed(v, modes[0].sign() * v, z[0])
    }

    fn rates(&self, v: f64, z: &[f64], modes: &[Direction], out: &mut [f64]) {
        out[0] = self.rate_at_speed(v, modes[0].sign() * v, z[0]);
    }
    /// One evaluation of g(v) for both.
    #[inline]
    fn friction_and_rates(&self, v: f64, z: &[f64], modes: &[Direction], out: &mut [f64]) -> f64 {
        let zdot = self.rate_with_curve(v, modes[0].sign() * v, z[0], self.curve.eval(v.abs()));
        out[0] = zdot;
        self.force_with_rate(v, z[0], zdot)
    }

    /// `σ₀|v|/g(v)`: the bristle equation's eigenvalue.
    #[inline]
    fn fastest_rate(&self, v: f64, _: &[f64]) -> f64 {
        self.sigma0_n_per_m * v.abs() / self.curve.eval(v.abs())
    }

    /// `|z| ≤ max(g(0), g(v))/σ₀`: no steady sliding deflects the bristles further (for a curve
    /// that falls with speed, `g(0)/σ₀` bounds an invariant set).
    fn check_initial(&self, v: f64, z: &[f64]) -> Result<(), ParamError> {
        let limit = self.curve.eval(0.0).max(self.curve.eval(v.abs())) / self.sigma0_n_per_m;
        check_bristle(z[0], limit, LARGEST_STEADY_DEFLECTION)
    }

    /// The exact solution at constant velocity (see the module docs).
    fn advance_at_constant_velocity(
        &self,
        v: f64,
        dt: f64,
        z: &mut [f64],
        modes: &mut [Direction],
        mut on_switch: impl FnMut(usize, Transition),
    ) {
        reverse_if_needed(v, modes, &mut on_switch);
        if v != 0.0 {
            z[0] = relax_bristle(z[0], v, dt, self.sigma0_n_per_m, self.curve.eval(v.abs()));
        }
    }
}

impl<C> Parameters for LuGre<C> {
    const PARAMETERS: &'static [Parameter] = &[
        Parameter::scalar("sigma0_n_per_m", "N/m", "sigma0, the bristle stiffness"),
        Parameter::scalar("sigma1_n_s_per_m", "N s/m", "sigma1, the micro-damping"),
        VISCOUS,
        Parameter::curve("g(v), the Stribeck curve"),
        Parameter::scalar(
            "micro_damping_velocity_m_per_s",
            "m/s",
            "v_d: sigma1(v) = sigma1 exp(-(v/v_d)^2) (absent: constant sigma1)",
        )
        .optional(),
    ];
}

impl<P: ParameterSource> FromParameters<P> for LuGre<P::Curve> {
    fn from_parameters(src: &P) -> Result<Self, P::Error> {
        let ps = Self::PARAMETERS;
        let m = LuGre::new(
            src.need_scalar(&ps[0])?,
            src.need_scalar(&ps[1])?,
            src.scalar(&ps[2])?.unwrap_or(0.0),
            src.need_curve(&ps[3])?,
        )?;
        Ok(match src.scalar(&ps[4])? {
            Some(vd) => m.with_micro_damping_velocity(vd)?,
            None => m,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stribeck::ExponentialStribeck;

    /// The 1995 benchmark: σ₀ = 1e5, σ₁ = √1e5, σ₂ = 0.4, F_C = 1, F_S = 1.5, v_s = 1e-3, shape 2.
    fn benchmark() -> LuGre<ExponentialStribeck> {
        LuGre::new(
            1e5,
            1e5f64.sqrt(),
            0.4,
            ExponentialStribeck::new(1.0, 1.5, 1e-3, 2.0).unwrap(),
        )
        .unwrap()
    }

    #[test]
    fn steady_sliding_gives_the_stribeck_curve_plus_viscous() {
        let m = benchmark();
        for v in [-3e-3, -1e-4, 2e-5, 1e-3, 0.1] {
            let mut z = [0.0];
            // ten time constants at the slowest of these speeds
            m.advance_at_constant_velocity(
                v,
                10.0 * 1.5 / (1e5 * v.abs()),
                &mut z,
                &mut [Direction::Positive],
                |_, _| {},
            );
            let f = m.friction(v, &z);
            let want = m.curve.eval(v.abs()) * v.signum() + 0.4 * v;
            assert!((f - want).abs() < 1e-3 * want.abs(), "v = {v}: {f} vs {want}");
        }
    }

    #[test]
    fn the_exact_step_matches_a_fine_rk4_of_the_bristle_equation() {
        let m = benchmark();
        let (v, t) = (3e-4, 2e-3);
        let mut z = [2e-6];
        m.advance_at_constant_velocity(v, t, &mut z, &mut [Direction::Positive], |_, _| {});
        let mut y = 2e-6;
        let n = 20_000;
        let h = t / n as f64;
        for _ in 0..n {
            let k1 = m.bristle_rate(v, y);
            let k2 = m.bristle_rate(v, y + 0.5 * h * k1);
            let k3 = m.bristle_rate(v, y + 0.5 * h * k2);
            let k4 = m.bristle_rate(v, y + h * k3);
            y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        assert!((z[0] - y).abs() < 1e-15, "{} vs {y}", z[0]);
    }

    #[test]
    fn micro_damping_fades_with_speed_and_bad_parameters_are_named() {
        let m = benchmark().with_micro_damping_velocity(1e-4).unwrap();
        assert!((m.sigma1(0.0) - 1e5f64.sqrt()).abs() < 1e-12);
        assert!(m.sigma1(1e-3) < 1e-40 * 316.0);
        let c = ExponentialStribeck::new(1.0, 1.5, 1e-3, 2.0).unwrap();
        assert_eq!(LuGre::new(0.0, 1.0, 0.0, c).unwrap_err().field, "sigma0_n_per_m");
        assert_eq!(LuGre::new(1e5, -1.0, 0.0, c).unwrap_err().field, "sigma1_n_s_per_m");
        assert_eq!(
            LuGre::new(1e5, 1.0, f64::NAN, c).unwrap_err().field,
            "viscous_n_s_per_m"
        );
        assert_eq!(
            benchmark().with_micro_damping_velocity(0.0).unwrap_err().field,
            "micro_damping_velocity_m_per_s"
        );
        assert_eq!(
            benchmark().check_initial(0.0, &[1e-4]).unwrap_err().field,
            "initial bristle deflection z"
        );
    }
}

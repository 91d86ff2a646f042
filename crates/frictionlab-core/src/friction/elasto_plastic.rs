//! The elasto-plastic model (Dupont, Hayward, Armstrong & Altpeter, "Single state elastoplastic
//! friction models", IEEE TAC 47(5), 2002):
//!
//! `ż = v (1 − α(z, v) σ₀ z sgn(v) / g(v))`,   `F = σ₀ z + σ₁ ż + σ₂ v`,
//!
//! LuGre with the bristle drift switched off below a breakaway deflection z_ba: presliding is purely
//! elastic (no creep under a force below breakaway, no drift under vibration). With
//! `z_max(v) = g(v)/σ₀` (the steady-sliding deflection):
//!
//! * α = 0 for |z| ≤ z_ba, and whenever sgn(z) ≠ sgn(v) (unloading is elastic);
//! * α = ½ sin(π (|z| − (z_max + z_ba)/2) / (z_max − z_ba)) + ½ for z_ba < |z| < z_max, the
//!   paper's smooth blend (C¹ at both ends);
//! * α = 1 for |z| ≥ z_max.
//!
//! Validated with `0 ≤ z_ba < min_v g(v)/σ₀`, so that z_ba < z_max at every speed. With z_ba = 0 the
//! loading branch is LuGre's only once |z| ≥ z_max; see the tests.
//!
//! The model is smooth in time but stiff (rate σ₀|v|/g(v), as LuGre); its constant-velocity step is
//! RK4 in sub-steps of at most 0.05 time constants ([`ElastoPlastic::advance_at_constant_velocity`]).

use super::{check_bristle, reverse_if_needed, Direction, FrictionModel, Transition};
use crate::error::{check, ParamError};
use crate::math::{ceil, sin};
use crate::stribeck::StribeckCurve;

/// Largest sub-step of the constant-velocity step, in time constants `g/(σ₀|v|)`.
const SUB_STEP_TIME_CONSTANTS: f64 = 0.05;

/// The elasto-plastic model over a Stribeck curve `C`.
#[derive(Debug, Clone, PartialEq)]
pub struct ElastoPlastic<C> {
    sigma0_n_per_m: f64,
    sigma1_n_s_per_m: f64,
    viscous_n_s_per_m: f64,
    breakaway_deflection_m: f64,
    curve: C,
}

impl<C: StribeckCurve> ElastoPlastic<C> {
    /// Validates: σ₀ > 0, σ₁ ≥ 0, σ₂ ≥ 0, the curve positive everywhere, and
    /// `0 ≤ z_ba < min g / σ₀` (below the smallest steady deflection).
    pub fn new(
        sigma0_n_per_m: f64,
        sigma1_n_s_per_m: f64,
        viscous_n_s_per_m: f64,
        breakaway_deflection_m: f64,
        curve: C,
    ) -> Result<Self, ParamError> {
        super::lugre::check_bristle_gains(sigma0_n_per_m, sigma1_n_s_per_m, viscous_n_s_per_m, &curve)?;
        check::non_negative("breakaway_deflection_m", breakaway_deflection_m)?;
        if !(breakaway_deflection_m < curve.lower_bound() / sigma0_n_per_m) {
            return Err(ParamError::new(
                "breakaway_deflection_m",
                breakaway_deflection_m,
                "must be below the smallest steady deflection min g(v)/sigma0 (z_ba < z_max)",
            ));
        }
        Ok(Self {
            sigma0_n_per_m,
            sigma1_n_s_per_m,
            viscous_n_s_per_m,
            breakaway_deflection_m,
            curve,
        })
    }
    pub fn sigma0_n_per_m(&self) -> f64 {
        self.sigma0_n_per_m
    }
    pub fn sigma1_n_s_per_m(&self) -> f64 {
        self.sigma1_n_s_per_m
    }
    pub fn viscous_n_s_per_m(&self) -> f64 {
        self.viscous_n_s_per_m
    }
    pub fn breakaway_deflection_m(&self) -> f64 {
        self.breakaway_deflection_m
    }
    pub fn curve(&self) -> &C {
        &self.curve
    }

    /// α(z, v) given `g = g(|v|)`.
    #[inline]
    pub fn alpha(&self, v: f64, z: f64, g: f64) -> f64 {
        self.alpha_in(v.signum(), z, g)
    }

    /// α with the direction of motion `d` (±1) given.
    #[inline]
    fn alpha_in(&self, d: f64, z: f64, g: f64) -> f64 {
        if z * d <= 0.0 {
            return 0.0; // unloading, or no motion: elastic
        }
        let (a, zba) = (z.abs(), self.breakaway_deflection_m);
        let zmax = g / self.sigma0_n_per_m;
        if a <= zba {
            0.0
        } else if a >= zmax {
            1.0
        } else {
            0.5 * sin(core::f64::consts::PI * (a - 0.5 * (zmax + zba)) / (zmax - zba)) + 0.5
        }
    }

    /// ż at velocity v and deflection z.
    #[inline]
    pub fn bristle_rate(&self, v: f64, z: f64) -> f64 {
        let g = self.curve.eval(v.abs());
        self.rate_with(v, z, g)
    }

    #[inline]
    fn rate_with(&self, v: f64, z: f64, g: f64) -> f64 {
        self.rate_in(v, v.signum(), z, g)
    }

    /// ż in the direction of motion `d` (±1): `v − α σ₀ z (d·v) / g`, smooth in v within d.
    #[inline]
    fn rate_in(&self, v: f64, d: f64, z: f64, g: f64) -> f64 {
        v - self.alpha_in(d, z, g) * self.sigma0_n_per_m * z * (d * v) / g
    }
}

impl<C: StribeckCurve + Clone + core::fmt::Debug> FrictionModel for ElastoPlastic<C> {
    bristle_mode_items!();

    /// `|z| ≤ sup g/σ₀` is invariant: beyond it only a numerical failure goes.
    #[inline]
    fn state_out_of_bounds(&self, _: f64, z: &[f64]) -> Option<(usize, f64, f64)> {
        super::bristle_out_of_bounds(z[0], self.curve.upper_bound() / self.sigma0_n_per_m)
    }

    #[inline]
    fn friction(&self, v: f64, z: &[f64]) -> f64 {
        let zdot = self.bristle_rate(v, z[0]);
        self.sigma0_n_per_m * z[0] + self.sigma1_n_s_per_m * zdot + self.viscous_n_s_per_m * v
    }
    #[inline]
    fn friction_in_modes(&self, v: f64, z: &[f64], modes: &[Direction]) -> f64 {
        let zdot = self.rate_in(v, modes[0].sign(), z[0], self.curve.eval(v.abs()));
        self.sigma0_n_per_m * z[0] + self.sigma1_n_s_per_m * zdot + self.viscous_n_s_per_m * v
    }
    #[inline]
    fn rates(&self, v: f64, z: &[f64], modes: &[Direction], out: &mut [f64]) {
        out[0] = self.rate_in(v, modes[0].sign(), z[0], self.curve.eval(v.abs()));
    }
    /// One evaluation of g(v) for both.
    #[inline]
    fn friction_and_rates(&self, v: f64, z: &[f64], modes: &[Direction], out: &mut [f64]) -> f64 {
        let zdot = self.rate_in(v, modes[0].sign(), z[0], self.curve.eval(v.abs()));
        out[0] = zdot;
        self.sigma0_n_per_m * z[0] + self.sigma1_n_s_per_m * zdot + self.viscous_n_s_per_m * v
    }
    /// `σ₀|v|/g(v)`: the rate of the plastic branch, the fastest the bristle has.
    #[inline]
    fn fastest_rate(&self, v: f64, _: &[f64]) -> f64 {
        self.sigma0_n_per_m * v.abs() / self.curve.eval(v.abs())
    }
    /// `|z| ≤ max(g(0), g(v))/σ₀`, as LuGre.
    fn check_initial(&self, v: f64, z: &[f64]) -> Result<(), ParamError> {
        let limit = self.curve.eval(0.0).max(self.curve.eval(v.abs())) / self.sigma0_n_per_m;
        check_bristle(z[0], limit, super::lugre::LARGEST_STEADY_DEFLECTION)
    }
    /// RK4 at the constant v in sub-steps of at most 0.05 time constants g/(σ₀|v|).
    fn advance_at_constant_velocity(
        &self,
        v: f64,
        dt: f64,
        z: &mut [f64],
        modes: &mut [Direction],
        mut on_switch: impl FnMut(usize, Transition),
    ) {
        reverse_if_needed(v, modes, &mut on_switch);
        if v == 0.0 || !(dt > 0.0) {
            return;
        }
        let g = self.curve.eval(v.abs());
        let tau = g / (self.sigma0_n_per_m * v.abs());
        let n = ceil(dt / (SUB_STEP_TIME_CONSTANTS * tau)).max(1.0);
        let h = dt / n;
        let mut y = z[0];
        for _ in 0..n as u64 {
            let k1 = self.rate_with(v, y, g);
            let k2 = self.rate_with(v, y + 0.5 * h * k1, g);
            let k3 = self.rate_with(v, y + 0.5 * h * k2, g);
            let k4 = self.rate_with(v, y + h * k3, g);
            y += h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4);
        }
        z[0] = y;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stribeck::ExponentialStribeck;

    fn curve() -> ExponentialStribeck {
        ExponentialStribeck::new(1.0, 1.5, 1e-3, 2.0).unwrap()
    }

    #[test]
    fn presliding_below_breakaway_is_elastic_and_sliding_is_lugres_steady_state() {
        let m = ElastoPlastic::new(1e5, 0.0, 0.4, 0.5e-5, curve()).unwrap();
        let mut d = [Direction::Positive];
        // below z_ba the bristle follows the motion exactly: ż = v
        let mut z = [0.0];
        m.advance_at_constant_velocity(1e-4, 0.04, &mut z, &mut d, |_, _| {});
        assert!((z[0] - 4e-6).abs() < 1e-18, "{z:?}");
        // and in steady sliding it rests at g(v)/σ₀, the force g(v) + σ₂ v
        m.advance_at_constant_velocity(1e-3, 1.0, &mut z, &mut d, |_, _| {});
        let g = curve().eval(1e-3);
        assert!((m.friction(1e-3, &z) - (g + 0.4e-3)).abs() < 1e-9);
        // the blend is continuous at both ends
        let zmax = g / 1e5;
        assert_eq!(m.alpha(1e-3, 0.5e-5, g), 0.0);
        assert!(m.alpha(1e-3, 0.5e-5 + 1e-15, g) < 1e-12);
        assert!(1.0 - m.alpha(1e-3, zmax - 1e-15, g) < 1e-12);
        assert_eq!(m.alpha(-1e-3, zmax, g), 0.0, "unloading is elastic");
    }

    #[test]
    fn bad_parameters_are_named() {
        let e = |r: Result<ElastoPlastic<ExponentialStribeck>, ParamError>| r.unwrap_err().field;
        assert_eq!(e(ElastoPlastic::new(0.0, 0.0, 0.0, 0.0, curve())), "sigma0_n_per_m");
        assert_eq!(e(ElastoPlastic::new(1e5, -1.0, 0.0, 0.0, curve())), "sigma1_n_s_per_m");
        assert_eq!(
            e(ElastoPlastic::new(1e5, 0.0, 0.0, -1e-6, curve())),
            "breakaway_deflection_m"
        );
        // z_ba must stay below the smallest steady deflection F_C/σ₀ = 1e-5 m
        assert_eq!(
            e(ElastoPlastic::new(1e5, 0.0, 0.0, 1e-5, curve())),
            "breakaway_deflection_m"
        );
    }
}

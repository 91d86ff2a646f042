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
//! # Integration: the blend's edges are mode switches
//!
//! The right-hand side is smooth within each of three zones of the loading deflection
//! `a = sgn(v) z` (elastic `a ≤ z_ba`, blend `z_ba < a < z_max`, plastic `a ≥ z_max`) and only C¹
//! across their edges, where α'' jumps by `(π/Δ)²/2` with `Δ = z_max − z_ba`. Inside the blend the
//! state's rate `|∂ż/∂z| = (σ₀|v|/g)(α + a α')` peaks near `(σ₀|v|/g)(½ + z_max π/(2Δ))`: about 80
//! times the plastic rate at z_ba = 0.99 F_C/σ₀. So the model's mode is the direction of motion *and*
//! the zone ([`EpMode`]): an integrator locates every edge as a switch and runs each zone's own
//! smooth formula, and [`FrictionModel::fastest_rate`] reports the blend's rate (the peak until it is
//! passed, then the local, decreasing rate), so RK4 keeps its order at every z_ba the parameters
//! allow.
//!
//! At constant velocity ([`FrictionModel::advance_at_constant_velocity`]) the elastic zone
//! (ż = v) and the plastic zone (LuGre's exponential relaxation towards z_max, never crossing it)
//! are advanced in closed form, the entry into the blend at z_ba is located exactly, and the blend
//! (where `a` rises monotonically towards z_max without reaching it) is integrated by RK4 in
//! sub-steps of at most `|λ| h ≤ DEFAULT_MAX_RATE_TIMES_STEP` with λ the bound above
//! ([`FrictionModel::advance_at_constant_velocity_bounded`] takes the bound).

use super::{check_bristle, Direction, FrictionModel, Label, Transition};
use crate::error::{check, ParamError};
use crate::friction::{FromParameters, Parameter, ParameterSource, Parameters, VISCOUS};
use crate::math::{sin, sqrt};
use crate::stribeck::StribeckCurve;

/// The default largest `|λ| h` of a sub-step in the blend at constant velocity, λ the state's
/// fastest rate there. Measured (docs/models.md): the force within 1e-10 of its scale at this bound on
/// the 30-reversal motion of `tests/test_elasto_plastic.py`, at every z_ba tested.
pub const DEFAULT_MAX_RATE_TIMES_STEP: f64 = 0.025;

/// The relative margin by which the loading deflection must pass z_max before a mode switches
/// between blend and plastic. Over the margin the other branch's α
/// differs from 1 by about `(π ε z_max/Δ)²/8`: below 1e-20 for any z_ba the model accepts.
pub const Z_MAX_HYSTERESIS: f64 = 1e-12;

/// Where the loading deflection `a = sgn(v) z` lies, for the direction of motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Zone {
    /// `a ≤ z_ba` (unloading included): α = 0, ż = v.
    Elastic,
    /// `z_ba < a < z_max`: the sine blend.
    Blend,
    /// `a ≥ z_max`: α = 1, LuGre's bristle.
    Plastic,
}

/// The elasto-plastic model's mode: the direction of motion (switched where v passes through zero)
/// and the zone of α (switched at its edges z_ba and z_max(v)). Only the direction is recorded (the
/// `moving_positive` flag) and counted (a reversal, as [`Transition::Stick`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EpMode {
    pub direction: Direction,
    pub zone: Zone,
}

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
        let d = v.signum();
        match self.zone_of(d, z, g) {
            Zone::Elastic => 0.0,
            Zone::Blend => self.blend(d * z, g / self.sigma0_n_per_m).0,
            Zone::Plastic => 1.0,
        }
    }

    /// The zone a mode in `zone` goes to at `z` in the direction `d` (±1) with `g = g(|v|)`: that of
    /// [`ElastoPlastic::zone_of`], but between blend and plastic only once `a` is past z_max by
    /// [`Z_MAX_HYSTERESIS`] relative. In steady sliding above the Stribeck speeds g(v) is constant to
    /// the last bit and the bristle settles onto z_max itself, where the two branches agree in value
    /// and slope (α = 1, α' = 0); without the margin every round-off there would be a located switch.
    #[inline]
    fn zone_after(&self, zone: Zone, d: f64, z: f64, g: f64) -> Zone {
        let (a, zmax) = (d * z, g / self.sigma0_n_per_m);
        match zone {
            Zone::Blend if a > self.breakaway_deflection_m && a <= zmax * (1.0 + Z_MAX_HYSTERESIS) => Zone::Blend,
            Zone::Plastic if a >= zmax * (1.0 - Z_MAX_HYSTERESIS) => Zone::Plastic,
            _ => self.zone_of(d, z, g),
        }
    }

    /// The zone of `z` in the direction `d` (±1) with `g = g(|v|)`.
    #[inline]
    fn zone_of(&self, d: f64, z: f64, g: f64) -> Zone {
        let a = d * z;
        if a <= self.breakaway_deflection_m {
            Zone::Elastic
        } else if a < g / self.sigma0_n_per_m {
            Zone::Blend
        } else {
            Zone::Plastic
        }
    }

    /// The sine blend at the loading deflection `a` (unclamped: smooth past both edges, so a stage
    /// of a step that a located switch ends is still evaluated on one smooth branch), as
    /// `(α, sin θ, π/Δ)` with `θ = π (a − (z_max + z_ba)/2)/Δ` and `Δ = z_max − z_ba`.
    #[inline]
    fn blend(&self, a: f64, zmax: f64) -> (f64, f64, f64) {
        let zba = self.breakaway_deflection_m;
        let k = core::f64::consts::PI / (zmax - zba);
        let s = sin(k * (a - 0.5 * (zmax + zba)));
        (0.5 * s + 0.5, s, k)
    }

    /// ż at velocity v and deflection z.
    #[inline]
    pub fn bristle_rate(&self, v: f64, z: f64) -> f64 {
        let g = self.curve.eval(v.abs());
        let d = v.signum();
        self.rate_in(v, d, self.zone_of(d, z, g), z, g)
    }

    /// ż on the branch of `zone` in the direction of motion `d` (±1): `v − α σ₀ z (d·v) / g`, smooth
    /// in (v, z) within the mode.
    #[inline]
    fn rate_in(&self, v: f64, d: f64, zone: Zone, z: f64, g: f64) -> f64 {
        match zone {
            Zone::Elastic => v,
            Zone::Blend => {
                let alpha = self.blend(d * z, g / self.sigma0_n_per_m).0;
                v - alpha * self.sigma0_n_per_m * z * (d * v) / g
            }
            Zone::Plastic => v - self.sigma0_n_per_m * z * (d * v) / g,
        }
    }

    /// A bound on `|∂ż/∂z|` over the rest of a loading excursion from `a` in the blend at speed
    /// `s = |v|`: `(σ₀ s/g)(α + a α')` rises to one peak and falls to the plastic rate at z_max, and `a`
    /// only rises there; so the local value once past the peak, an upper bound of the peak before it.
    #[inline]
    fn blend_rate(&self, a: f64, s: f64, g: f64) -> f64 {
        let zmax = g / self.sigma0_n_per_m;
        let (alpha, sin_t, k) = self.blend(a, zmax);
        let cos_t = sqrt((1.0 - sin_t * sin_t).max(0.0));
        let plastic = self.sigma0_n_per_m * s / g;
        // d/da (α + a α') = k cos θ − (a k²/2) sin θ: past the peak once it is ≤ 0
        if cos_t < 0.5 * a * k * sin_t {
            plastic * (alpha + 0.5 * a * k * cos_t)
        } else {
            plastic * (1.0 + 0.5 * zmax * k)
        }
    }

    /// The loading deflection `a` advanced over `dt` in the blend at the constant speed `s`, by RK4 on
    /// `ȧ = s (1 − α(a) a / z_max)` in sub-steps of `|λ| h ≤ max_rate_times_step`.
    fn advance_in_blend(&self, mut a: f64, s: f64, g: f64, dt: f64, max_rate_times_step: f64) -> f64 {
        let zmax = g / self.sigma0_n_per_m;
        let f = |a: f64| s * (1.0 - self.blend(a, zmax).0 * a / zmax);
        let mut rem = dt;
        while rem > 0.0 {
            let bound = max_rate_times_step / self.blend_rate(a, s, g);
            let h = if bound < rem { bound } else { rem };
            let k1 = f(a);
            let k2 = f(a + 0.5 * h * k1);
            let k3 = f(a + 0.5 * h * k2);
            let k4 = f(a + h * k3);
            a += h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4);
            rem = if bound < rem { rem - h } else { 0.0 };
        }
        a
    }
}

impl<C: StribeckCurve + Clone + core::fmt::Debug> FrictionModel for ElastoPlastic<C> {
    type Mode = EpMode;
    fn states(&self) -> usize {
        1
    }
    fn modes(&self) -> usize {
        1
    }
    fn rest_mode(&self) -> EpMode {
        EpMode {
            direction: Direction::Positive,
            zone: Zone::Elastic,
        }
    }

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
    fn friction_in_modes(&self, v: f64, z: &[f64], modes: &[EpMode]) -> f64 {
        let m = modes[0];
        let zdot = self.rate_in(v, m.direction.sign(), m.zone, z[0], self.curve.eval(v.abs()));
        self.sigma0_n_per_m * z[0] + self.sigma1_n_s_per_m * zdot + self.viscous_n_s_per_m * v
    }
    #[inline]
    fn rates(&self, v: f64, z: &[f64], modes: &[EpMode], out: &mut [f64]) {
        let m = modes[0];
        out[0] = self.rate_in(v, m.direction.sign(), m.zone, z[0], self.curve.eval(v.abs()));
    }
    /// One evaluation of g(v) for both.
    #[inline]
    fn friction_and_rates(&self, v: f64, z: &[f64], modes: &[EpMode], out: &mut [f64]) -> f64 {
        let m = modes[0];
        let zdot = self.rate_in(v, m.direction.sign(), m.zone, z[0], self.curve.eval(v.abs()));
        out[0] = zdot;
        self.sigma0_n_per_m * z[0] + self.sigma1_n_s_per_m * zdot + self.viscous_n_s_per_m * v
    }
    /// The plastic branch's `σ₀|v|/g(v)` in the elastic and plastic zones; in the blend, the bound of
    /// its steeper rate over the rest of the excursion (see the module's docs).
    #[inline]
    fn fastest_rate(&self, v: f64, z: &[f64]) -> f64 {
        let (s, d) = (v.abs(), v.signum());
        let g = self.curve.eval(s);
        match self.zone_of(d, z[0], g) {
            Zone::Blend => self.blend_rate(d * z[0], s, g),
            _ => self.sigma0_n_per_m * s / g,
        }
    }
    /// `|z| ≤ max(g(0), g(v))/σ₀`, as LuGre.
    fn check_initial(&self, v: f64, z: &[f64]) -> Result<(), ParamError> {
        let limit = self.curve.eval(0.0).max(self.curve.eval(v.abs())) / self.sigma0_n_per_m;
        check_bristle(z[0], limit, super::lugre::LARGEST_STEADY_DEFLECTION)
    }

    /// The smaller of the direction's `d·v` and the distance \[m\] to the zone's edge(s): it fires
    /// (goes negative) at a reversal or where the loading deflection leaves its zone.
    fn switching_value(&self, _: usize, mode: EpMode, v: f64, z: &[f64]) -> f64 {
        let d = mode.direction.sign();
        let a = d * z[0];
        let zba = self.breakaway_deflection_m;
        let edge = match mode.zone {
            Zone::Elastic => zba - a,
            Zone::Blend => {
                let zmax = self.curve.eval(v.abs()) / self.sigma0_n_per_m;
                (a - zba).min(zmax * (1.0 + Z_MAX_HYSTERESIS) - a)
            }
            Zone::Plastic => a - self.curve.eval(v.abs()) / self.sigma0_n_per_m * (1.0 - Z_MAX_HYSTERESIS),
        };
        (d * v).min(edge)
    }
    /// A reversal (counted as a `Transition::Stick`) sets the direction; the zone follows the state
    /// (its changes are not transitions: not counted). Returns the number of reversals.
    fn update_modes(
        &self,
        v: f64,
        z: &[f64],
        modes: &mut [EpMode],
        mut on_switch: impl FnMut(usize, Transition),
    ) -> usize {
        let m = &mut modes[0];
        let mut reversals = 0;
        if m.direction.sign() * v < 0.0 {
            m.direction = Direction::of(v);
            on_switch(0, Transition::Stick);
            reversals = 1;
        }
        m.zone = self.zone_after(m.zone, m.direction.sign(), z[0], self.curve.eval(v.abs()));
        reversals
    }
    fn state_label(&self, _: usize) -> Label {
        Label { stem: "z", index: None }
    }
    fn mode_label(&self, _: usize) -> Label {
        Label {
            stem: "moving_positive",
            index: None,
        }
    }
    fn mode_flag(&self, m: EpMode) -> bool {
        m.direction == Direction::Positive
    }

    fn advance_at_constant_velocity(
        &self,
        v: f64,
        dt: f64,
        z: &mut [f64],
        modes: &mut [EpMode],
        on_switch: impl FnMut(usize, Transition),
    ) {
        self.advance_at_constant_velocity_bounded(v, dt, DEFAULT_MAX_RATE_TIMES_STEP, z, modes, on_switch)
    }
    /// Closed form in the elastic zone (ż = v, its exit at z_ba located exactly) and the plastic
    /// zone (exponential relaxation towards z_max); RK4 in sub-steps of `|λ| h ≤ max_rate_times_step`
    /// in the blend.
    fn advance_at_constant_velocity_bounded(
        &self,
        v: f64,
        dt: f64,
        max_rate_times_step: f64,
        z: &mut [f64],
        modes: &mut [EpMode],
        on_switch: impl FnMut(usize, Transition),
    ) {
        self.update_modes(v, z, modes, on_switch);
        if v == 0.0 || !(dt > 0.0) {
            return;
        }
        let (s, d) = (v.abs(), modes[0].direction.sign());
        let g = self.curve.eval(s);
        let zmax = g / self.sigma0_n_per_m;
        let zba = self.breakaway_deflection_m;
        let mut a = d * z[0];
        let mut rem = dt;
        if a <= zba {
            let to_edge = (zba - a) / s;
            if to_edge >= rem {
                z[0] += v * rem;
                return;
            }
            a = zba;
            rem -= to_edge;
        }
        a = if a >= zmax {
            super::relax_bristle(a, s, rem, self.sigma0_n_per_m, g)
        } else {
            self.advance_in_blend(a, s, g, rem, max_rate_times_step)
        };
        z[0] = d * a;
        modes[0].zone = self.zone_after(modes[0].zone, d, z[0], g);
    }
}

impl<C> Parameters for ElastoPlastic<C> {
    const PARAMETERS: &'static [Parameter] = &[
        Parameter::scalar("sigma0_n_per_m", "N/m", "sigma0, the bristle stiffness"),
        Parameter::scalar("sigma1_n_s_per_m", "N s/m", "sigma1, the micro-damping"),
        VISCOUS,
        Parameter::scalar(
            "breakaway_deflection_m",
            "m",
            "z_ba, the breakaway deflection (below min g/sigma0)",
        ),
        Parameter::curve("g(v), the Stribeck curve"),
    ];
}

impl<P: ParameterSource> FromParameters<P> for ElastoPlastic<P::Curve> {
    fn from_parameters(src: &P) -> Result<Self, P::Error> {
        let ps = Self::PARAMETERS;
        Ok(ElastoPlastic::new(
            src.need_scalar(&ps[0])?,
            src.need_scalar(&ps[1])?,
            src.scalar(&ps[2])?.unwrap_or(0.0),
            src.need_scalar(&ps[3])?,
            src.need_curve(&ps[4])?,
        )?)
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
        let mut d = [m.rest_mode()];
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
        assert_eq!(d[0].zone, Zone::Blend, "z_max is approached from below, never reached");
    }

    /// The blend's step bound is a bound: at every deflection of the zone it is at least
    /// `|∂ż/∂z|` there and at every deflection above it (where a loading excursion goes next).
    #[test]
    fn the_blend_rate_bounds_the_jacobian_over_the_rest_of_the_excursion() {
        for frac in [0.0, 0.5, 0.9, 0.99, 0.999] {
            let m = ElastoPlastic::new(1e5, 0.0, 0.0, frac * 1e-5, curve()).unwrap();
            for v in [1e-4, 1e-3, 3.8e-2] {
                let g = curve().eval(v);
                let (zba, zmax) = (frac * 1e-5, g / 1e5);
                let n = 2000;
                let jac = |a: f64| {
                    let h = 1e-7 * (zmax - zba);
                    let r = |a: f64| m.rate_in(v, 1.0, Zone::Blend, a, g);
                    ((r(a + h) - r(a - h)) / (2.0 * h)).abs()
                };
                let grid: Vec<f64> = (1..n).map(|i| zba + (zmax - zba) * i as f64 / n as f64).collect();
                let mut worst_ahead = 0.0f64;
                for &a in grid.iter().rev() {
                    worst_ahead = worst_ahead.max(jac(a));
                    let bound = m.blend_rate(a, v, g);
                    assert!(
                        bound >= worst_ahead * (1.0 - 1e-6),
                        "{frac} {v} {a}: {bound} < {worst_ahead}"
                    );
                }
            }
        }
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

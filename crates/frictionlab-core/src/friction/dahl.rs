//! The Dahl model (Dahl, "A solid friction model", Aerospace Corp. TOR-0158, 1968; exponent 1), in
//! the bristle form of Åström & Canudas de Wit (IEEE Control Systems Magazine 28(6), 2008):
//!
//! `ż = v − σ₀ |v| z / F_C`,   `F = σ₀ z + σ₂ v`,
//!
//! one state z \[m\]. No stiction and no Stribeck effect: the force approaches ±F_C exponentially in
//! the *distance* travelled (length constant F_C/σ₀), so the hysteresis is rate independent. σ₂ is
//! an optional viscous term (Dahl has none; 0 by default in the parameter files).
//!
//! At constant velocity the bristle equation is linear in z: `z(t) = z_ss + (z₀ − z_ss) e^{−a t}`,
//! `a = σ₀|v|/F_C`, `z_ss = F_C sgn(v)/σ₀`; `|z| ≤ F_C/σ₀` is invariant.

use super::{check_bristle, relax_bristle, reverse_if_needed, Direction, FrictionModel, Transition};
use crate::error::{check, ParamError};
use crate::friction::{FromParameters, Parameter, ParameterSource, Parameters, VISCOUS};

/// The Dahl model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dahl {
    sigma0_n_per_m: f64,
    coulomb_n: f64,
    viscous_n_s_per_m: f64,
}

impl Dahl {
    /// Validates: σ₀ > 0, F_C > 0, σ₂ ≥ 0, all finite.
    pub fn new(sigma0_n_per_m: f64, coulomb_n: f64, viscous_n_s_per_m: f64) -> Result<Self, ParamError> {
        check::positive("sigma0_n_per_m", sigma0_n_per_m)?;
        check::positive("coulomb_n", coulomb_n)?;
        check::non_negative("viscous_n_s_per_m", viscous_n_s_per_m)?;
        Ok(Self {
            sigma0_n_per_m,
            coulomb_n,
            viscous_n_s_per_m,
        })
    }
    pub fn sigma0_n_per_m(&self) -> f64 {
        self.sigma0_n_per_m
    }
    pub fn coulomb_n(&self) -> f64 {
        self.coulomb_n
    }
    pub fn viscous_n_s_per_m(&self) -> f64 {
        self.viscous_n_s_per_m
    }

    /// ż at velocity v and deflection z.
    #[inline]
    pub fn bristle_rate(&self, v: f64, z: f64) -> f64 {
        v - self.sigma0_n_per_m * v.abs() * z / self.coulomb_n
    }
}

impl FrictionModel for Dahl {
    bristle_mode_items!();

    /// `|z| ≤ sup g/σ₀` is invariant: beyond it only a numerical failure goes.
    #[inline]
    fn state_out_of_bounds(&self, _: f64, z: &[f64]) -> Option<(usize, f64, f64)> {
        super::bristle_out_of_bounds(z[0], self.coulomb_n / self.sigma0_n_per_m)
    }

    #[inline]
    fn friction(&self, v: f64, z: &[f64]) -> f64 {
        self.sigma0_n_per_m * z[0] + self.viscous_n_s_per_m * v
    }
    #[inline]
    fn rates(&self, v: f64, z: &[f64], modes: &[Direction], out: &mut [f64]) {
        out[0] = v - self.sigma0_n_per_m * modes[0].sign() * v * z[0] / self.coulomb_n;
    }
    /// `σ₀|v|/F_C`: the bristle equation's eigenvalue.
    #[inline]
    fn fastest_rate(&self, v: f64, _: &[f64]) -> f64 {
        self.sigma0_n_per_m * v.abs() / self.coulomb_n
    }
    /// `|z| ≤ F_C/σ₀`, the invariant set.
    fn check_initial(&self, _: f64, z: &[f64]) -> Result<(), ParamError> {
        check_bristle(
            z[0],
            self.coulomb_n / self.sigma0_n_per_m,
            "exceeds the largest deflection F_C/sigma0",
        )
    }
    fn advance_at_constant_velocity(
        &self,
        v: f64,
        dt: f64,
        z: &mut [f64],
        modes: &mut [Direction],
        mut on_switch: impl FnMut(usize, Transition),
    ) {
        reverse_if_needed(v, modes, &mut on_switch);
        z[0] = relax_bristle(z[0], v, dt, self.sigma0_n_per_m, self.coulomb_n);
    }
}

impl Parameters for Dahl {
    const PARAMETERS: &'static [Parameter] = &[
        Parameter::scalar("sigma0_n_per_m", "N/m", "sigma0, the rest stiffness"),
        Parameter::scalar("coulomb_n", "N", "F_C, the Coulomb level"),
        VISCOUS,
    ];
}

impl<P: ParameterSource> FromParameters<P> for Dahl {
    fn from_parameters(src: &P) -> Result<Self, P::Error> {
        let ps = Self::PARAMETERS;
        let v = src.scalar(&ps[2])?.unwrap_or(0.0);
        Ok(Dahl::new(src.need_scalar(&ps[0])?, src.need_scalar(&ps[1])?, v)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steady_sliding_is_coulomb_and_bad_parameters_are_named() {
        let m = Dahl::new(1e5, 1.0, 0.0).unwrap();
        let mut z = [0.0];
        m.advance_at_constant_velocity(1e-3, 1.0, &mut z, &mut [Direction::Positive], |_, _| {});
        assert!((m.friction(1e-3, &z) - 1.0).abs() < 1e-12);
        // rate independent: the force after a given distance does not depend on the speed
        let (mut a, mut b) = ([0.0], [0.0]);
        m.advance_at_constant_velocity(1e-3, 1e-2, &mut a, &mut [Direction::Positive], |_, _| {});
        m.advance_at_constant_velocity(1e-1, 1e-4, &mut b, &mut [Direction::Positive], |_, _| {});
        assert!((a[0] - b[0]).abs() < 1e-18, "{a:?} vs {b:?}");
        assert_eq!(Dahl::new(0.0, 1.0, 0.0).unwrap_err().field, "sigma0_n_per_m");
        assert_eq!(Dahl::new(1e5, -1.0, 0.0).unwrap_err().field, "coulomb_n");
        assert_eq!(Dahl::new(1e5, 1.0, f64::NAN).unwrap_err().field, "viscous_n_s_per_m");
        assert_eq!(
            m.check_initial(0.0, &[2e-5]).unwrap_err().field,
            "initial bristle deflection z"
        );
    }
}

//! Stribeck curves s(|v|): the velocity-dependent slip threshold of a friction model.
//!
//! Two curves share one interface, [`StribeckCurve`]:
//! * [`ExponentialStribeck`], eq. (5): `s(v) = F_C + (F_S − F_C)·exp(−(|v|/V_S)^σ_S)`;
//! * [`PolynomialStribeck`], eq. (12): `s*(v) = Σ_j β_j |v|^(j−1)`, linear in its parameters,
//!   optionally with |v| saturated to a fit interval Ω (outside Ω a fitted polynomial is
//!   meaningless and soon changes sign).

use crate::error::{check, ParamError};
use crate::math;

/// A Stribeck curve: the slip threshold in newtons as a function of the sliding speed.
pub trait StribeckCurve {
    /// s at the given speed `speed_m_per_s` (= |v|, never negative), in newtons.
    fn eval(&self, speed_m_per_s: f64) -> f64;

    /// The curve's non-smooth onset, if any: `s(|v|) ≈ s(0) + c·(|v|/scale)^exponent` with a
    /// non-integer exponent. Integrators need it: a slip phase ends at v = 0, where such a term
    /// has an unbounded derivative and costs a fixed-step method its order unless the steps are
    /// graded towards that instant. Integer powers of |v| are smooth one-sided and return `None`.
    fn onset_singularity(&self) -> Option<OnsetSingularity> {
        None
    }

    /// Whether s > 0 at every speed by construction. When false, simulators check s where it is
    /// used: the slip law divides by s, and a non-positive s gives meaningless forces.
    fn is_positive_everywhere(&self) -> bool {
        false
    }

    /// A value no evaluation falls below (`−∞` when none is known). Lets a simulator skip
    /// evaluating s where any value of it gives the same decision (a sticking block far from
    /// its threshold).
    fn lower_bound(&self) -> f64 {
        f64::NEG_INFINITY
    }
}

/// A `(|v|/speed_scale)^exponent` term at the onset of sliding (see [`StribeckCurve::onset_singularity`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OnsetSingularity {
    pub exponent: f64,
    pub speed_scale_m_per_s: f64,
}

/// Eq. (5): `s(v) = F_C + (F_S − F_C)·exp(−(|v|/V_S)^σ_S)`.
///
/// ```
/// use frictionlab_core::stribeck::{ExponentialStribeck, StribeckCurve};
/// let s = ExponentialStribeck::paper();
/// assert_eq!(s.eval(0.0), 1.05);                 // F_S at rest
/// assert!((s.eval(1.0) - 0.2).abs() < 1e-12);    // → F_C far above V_S
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExponentialStribeck {
    coulomb_n: f64,
    static_n: f64,
    stribeck_velocity_m_per_s: f64,
    shape: f64,
}

impl ExponentialStribeck {
    /// Validates: all finite, `F_C > 0` (s appears as a divisor in the slip law),
    /// `F_S ≥ F_C`, `V_S > 0`, `σ_S > 0`.
    pub fn new(coulomb_n: f64, static_n: f64, stribeck_velocity_m_per_s: f64, shape: f64) -> Result<Self, ParamError> {
        check::positive("coulomb_n", coulomb_n)?;
        check::finite("static_n", static_n)?;
        if static_n < coulomb_n {
            return Err(ParamError::new(
                "static_n",
                static_n,
                "static friction F_S must be >= Coulomb friction F_C",
            ));
        }
        check::positive("stribeck_velocity_m_per_s", stribeck_velocity_m_per_s)?;
        check::positive("shape", shape)?;
        Ok(Self {
            coulomb_n,
            static_n,
            stribeck_velocity_m_per_s,
            shape,
        })
    }

    /// The paper's curve, eq. (46): F_S = 1.05 N, F_C = 0.2 N, V_S = 9.8e-4 m/s, σ_S = 0.78.
    pub fn paper() -> Self {
        Self {
            coulomb_n: 0.2,
            static_n: 1.05,
            stribeck_velocity_m_per_s: 98e-5,
            shape: 0.78,
        }
    }

    pub fn coulomb_n(&self) -> f64 {
        self.coulomb_n
    }
    pub fn static_n(&self) -> f64 {
        self.static_n
    }
    pub fn stribeck_velocity_m_per_s(&self) -> f64 {
        self.stribeck_velocity_m_per_s
    }
    pub fn shape(&self) -> f64 {
        self.shape
    }
}

impl StribeckCurve for ExponentialStribeck {
    #[inline]
    fn eval(&self, speed: f64) -> f64 {
        let r = speed / self.stribeck_velocity_m_per_s;
        // r^σ as exp(σ ln r): one log and one exp are cheaper than pow, and r = 0 gives exp(-∞) = 0
        let rs = if r > 0.0 {
            math::exp(self.shape * math::ln(r))
        } else {
            0.0
        };
        self.coulomb_n + (self.static_n - self.coulomb_n) * math::exp(-rs)
    }

    fn is_positive_everywhere(&self) -> bool {
        true // F_C > 0 and F_S ≥ F_C are validated
    }

    fn lower_bound(&self) -> f64 {
        // s = F_C + (F_S − F_C)·exp(·) with both terms of the sum ≥ 0, so no rounding goes below F_C
        self.coulomb_n
    }

    fn onset_singularity(&self) -> Option<OnsetSingularity> {
        let integer = self.shape == (self.shape as u64) as f64;
        (!integer && self.static_n > self.coulomb_n).then_some(OnsetSingularity {
            exponent: self.shape,
            speed_scale_m_per_s: self.stribeck_velocity_m_per_s,
        })
    }
}

/// Eq. (12): `s*(v) = Σ_{j=1..n} β_j |v|^(j−1)`, evaluated by Horner's rule.
///
/// `S` is any storage of the coefficients (`[f64; 4]` on a drive, `Vec<f64>` on a host).
/// With `speed_limits_m_per_s = Some((lo, hi))` the speed is clamped to `[lo, hi]` before
/// evaluation: the curve is then constant outside the fit interval Ω.
///
/// ```
/// use frictionlab_core::stribeck::{PolynomialStribeck, StribeckCurve};
/// let s = PolynomialStribeck::new([1.0, -2.0, 3.0], None).unwrap();
/// assert_eq!(s.eval(2.0), 1.0 - 4.0 + 12.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PolynomialStribeck<S> {
    coefficients: S,
    speed_limits_m_per_s: Option<(f64, f64)>,
}

impl<S: AsRef<[f64]>> PolynomialStribeck<S> {
    /// Validates: at least one coefficient, all finite, limits finite with `0 ≤ lo < hi`.
    pub fn new(coefficients: S, speed_limits_m_per_s: Option<(f64, f64)>) -> Result<Self, ParamError> {
        let c = coefficients.as_ref();
        if c.is_empty() {
            return Err(ParamError::new(
                "coefficients",
                0.0,
                "needs at least one coefficient (order n >= 1)",
            ));
        }
        for (i, &b) in c.iter().enumerate() {
            if !b.is_finite() {
                return Err(ParamError::at("coefficients", i, b, "must be a finite number"));
            }
        }
        if let Some((lo, hi)) = speed_limits_m_per_s {
            check::non_negative("speed_limits_m_per_s.lo", lo)?;
            check::finite("speed_limits_m_per_s.hi", hi)?;
            if hi <= lo {
                return Err(ParamError::new(
                    "speed_limits_m_per_s.hi",
                    hi,
                    "must be > the lower limit (interval is empty)",
                ));
            }
        }
        Ok(Self {
            coefficients,
            speed_limits_m_per_s,
        })
    }

    pub fn coefficients(&self) -> &[f64] {
        self.coefficients.as_ref()
    }
    pub fn speed_limits_m_per_s(&self) -> Option<(f64, f64)> {
        self.speed_limits_m_per_s
    }
    /// The order n (number of coefficients).
    pub fn order(&self) -> usize {
        self.coefficients.as_ref().len()
    }
    /// The speed actually used for evaluation: |v| clamped to the limits when there are any.
    #[inline]
    pub fn effective_speed(&self, speed: f64) -> f64 {
        match self.speed_limits_m_per_s {
            Some((lo, hi)) => speed.max(lo).min(hi),
            None => speed,
        }
    }
}

impl<S: AsRef<[f64]>> StribeckCurve for PolynomialStribeck<S> {
    #[inline]
    fn eval(&self, speed: f64) -> f64 {
        let w = self.effective_speed(speed);
        self.coefficients.as_ref().iter().rev().fold(0.0, |acc, &b| acc * w + b)
    }

    fn is_positive_everywhere(&self) -> bool {
        let c = self.coefficients.as_ref();
        c[0] > 0.0 && c.iter().all(|&b| b >= 0.0)
    }
}

/// Either curve, for code that chooses at run time.
#[derive(Debug, Clone, PartialEq)]
pub enum Stribeck<S> {
    Exponential(ExponentialStribeck),
    Polynomial(PolynomialStribeck<S>),
}

impl<S: AsRef<[f64]>> StribeckCurve for Stribeck<S> {
    #[inline]
    fn eval(&self, speed: f64) -> f64 {
        match self {
            Stribeck::Exponential(c) => c.eval(speed),
            Stribeck::Polynomial(c) => c.eval(speed),
        }
    }
    fn onset_singularity(&self) -> Option<OnsetSingularity> {
        match self {
            Stribeck::Exponential(c) => c.onset_singularity(),
            Stribeck::Polynomial(c) => c.onset_singularity(),
        }
    }
    fn is_positive_everywhere(&self) -> bool {
        match self {
            Stribeck::Exponential(c) => c.is_positive_everywhere(),
            Stribeck::Polynomial(c) => c.is_positive_everywhere(),
        }
    }
    fn lower_bound(&self) -> f64 {
        match self {
            Stribeck::Exponential(c) => c.lower_bound(),
            Stribeck::Polynomial(c) => c.lower_bound(),
        }
    }
}

impl<S> From<ExponentialStribeck> for Stribeck<S> {
    fn from(c: ExponentialStribeck) -> Self {
        Stribeck::Exponential(c)
    }
}
impl<S> From<PolynomialStribeck<S>> for Stribeck<S> {
    fn from(c: PolynomialStribeck<S>) -> Self {
        Stribeck::Polynomial(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponential_hand_values() {
        let s = ExponentialStribeck::paper();
        // at v = V_S: F_C + (F_S − F_C)/e
        let want = 0.2 + 0.85 * (-1.0f64).exp();
        assert!((s.eval(98e-5) - want).abs() < 1e-15);
    }

    #[test]
    fn exponential_rejects_bad_values() {
        let e = ExponentialStribeck::new(0.5, 0.4, 1e-3, 1.0).unwrap_err();
        assert_eq!(e.field, "static_n");
        assert_eq!(
            ExponentialStribeck::new(f64::NAN, 1.0, 1e-3, 1.0).unwrap_err().field,
            "coulomb_n"
        );
        assert_eq!(
            ExponentialStribeck::new(0.2, 1.0, 0.0, 1.0).unwrap_err().field,
            "stribeck_velocity_m_per_s"
        );
        assert_eq!(
            ExponentialStribeck::new(0.2, 1.0, 1e-3, -1.0).unwrap_err().field,
            "shape"
        );
        assert_eq!(
            ExponentialStribeck::new(0.2, f64::INFINITY, 1e-3, 1.0)
                .unwrap_err()
                .field,
            "static_n"
        );
    }

    #[test]
    fn polynomial_clamps_to_limits() {
        let s = PolynomialStribeck::new([1.0, 1.0], Some((0.0, 2.0))).unwrap();
        assert_eq!(s.eval(5.0), 3.0);
        assert!(PolynomialStribeck::new([1.0], Some((2.0, 1.0))).is_err());
        assert!(PolynomialStribeck::new([0.0f64; 0], None).is_err());
        assert_eq!(
            PolynomialStribeck::new([1.0, f64::NAN], None).unwrap_err().index,
            Some(1)
        );
    }
}

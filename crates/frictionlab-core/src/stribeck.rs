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

    /// A value no evaluation exceeds (default +∞: not known). A bristle model's invariant set is
    /// `|z| ≤ upper_bound/σ₀`.
    fn upper_bound(&self) -> f64 {
        f64::INFINITY
    }

    /// A value no evaluation at a speed up to `speed_m_per_s` falls below; at least
    /// [`StribeckCurve::lower_bound`] (the default). A curve that falls with speed can do better:
    /// a sticking block loaded past `α_i lower_bound` is then still known to hold while the speed
    /// stays small.
    fn lower_bound_up_to(&self, _speed_m_per_s: f64) -> f64 {
        self.lower_bound()
    }

    /// A local expansion of 1/s about `speed_m_per_s`, for integrators that need s at several
    /// nearby speeds (the stages of an RK4 step, and the next steps). `None` (the default) where
    /// evaluating the curve is as cheap as the series, or where no expansion is available there.
    fn reciprocal_series(&self, _speed_m_per_s: f64) -> Option<ReciprocalSeries> {
        None
    }

    /// Whether `series` was made by this curve (a simulator keeps one across steps and must not
    /// reuse it for another curve).
    fn made_series(&self, _series: &ReciprocalSeries) -> bool {
        false
    }
}

/// The degree of [`ReciprocalSeries`].
const SERIES_DEGREE: usize = 5;

/// The truncation allowed in a [`ReciprocalSeries`], relative: half an ulp.
const SERIES_TOLERANCE: f64 = 0.5 * f64::EPSILON;

/// 1/s about a speed `w₀`, as a polynomial of degree 5 in `ε = w/w₀ − 1`, used only where its
/// truncation is below half an ulp of 1/s: within that radius it is as accurate as evaluating s
/// (tested against it over the speed range), for a few multiply-adds instead of exp + ln + exp.
///
/// ```
/// use frictionlab_core::stribeck::{ExponentialStribeck, StribeckCurve};
/// let s = ExponentialStribeck::paper();
/// let series = s.reciprocal_series(2e-3).unwrap();
/// let w = 2e-3 * (1.0 + 1e-4);
/// let q = series.eval(w).unwrap();
/// assert!((q * s.eval(w) - 1.0).abs() < 4.0 * f64::EPSILON);
/// assert!(series.eval(4e-3).is_none()); // outside its radius
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReciprocalSeries {
    inv_center: f64,
    /// `|ε|⁶` must not exceed this for the truncation to stay below [`SERIES_TOLERANCE`]
    eps6_max: f64,
    /// its sixth root
    radius: f64,
    q: [f64; SERIES_DEGREE + 1],
    /// the parameters of the curve that made it ([`StribeckCurve::made_series`])
    key: [f64; 4],
}

impl ReciprocalSeries {
    /// `(ε, ε²)` at the speed `w`, or `None` outside the radius.
    #[inline(always)]
    fn offset(&self, speed_m_per_s: f64) -> Option<(f64, f64)> {
        let e = speed_m_per_s * self.inv_center - 1.0;
        let e2 = e * e;
        // `!(… <= …)` also rejects NaN
        if !(e2 * e2 * e2 <= self.eps6_max) {
            return None;
        }
        Some((e, e2))
    }

    /// Whether `w` is inside the radius (where [`ReciprocalSeries::eval`] gives a value).
    #[inline(always)]
    pub fn covers(&self, speed_m_per_s: f64) -> bool {
        self.offset(speed_m_per_s).is_some()
    }

    /// 1/s(w), or `None` if `w` is outside the radius where the series is accurate.
    #[inline(always)]
    pub fn eval(&self, speed_m_per_s: f64) -> Option<f64> {
        let (e, e2) = self.offset(speed_m_per_s)?;
        let q = &self.q;
        // Estrin's scheme: in an RK4 step this sits on the dependency chain from one stage to the
        // next, and its depth is 4 multiply-adds where Horner's is 5 mul + 5 add in sequence
        let (p01, p23, p45) = (q[0] + q[1] * e, q[2] + q[3] * e, q[4] + q[5] * e);
        Some(p01 + e2 * (p23 + e2 * p45))
    }

    /// The largest `|w/w₀ − 1|` it is used for.
    pub fn radius(&self) -> f64 {
        self.radius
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
    fn key(&self) -> [f64; 4] {
        [
            self.coulomb_n,
            self.static_n,
            self.stribeck_velocity_m_per_s,
            self.shape,
        ]
    }
}

impl StribeckCurve for ExponentialStribeck {
    #[inline]
    fn eval(&self, speed: f64) -> f64 {
        let r = speed / self.stribeck_velocity_m_per_s;
        // r^σ as exp(σ ln r): one log and one exp are cheaper than pow, and r = 0 gives exp(-∞) = 0;
        // the Gaussian σ = 2 (the LuGre benchmark's) exactly, as r·r
        let rs = if self.shape == 2.0 {
            r * r
        } else if r > 0.0 {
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

    /// F_S = s(0), the curve's largest value (F_S ≥ F_C and exp(·) ≤ 1).
    fn upper_bound(&self) -> f64 {
        self.static_n
    }

    /// s falls with speed (F_S ≥ F_C), so s(w) bounds it up to w; less 1e-12 of it, far more than
    /// the few ulps by which two evaluations could be out of order.
    fn lower_bound_up_to(&self, speed: f64) -> f64 {
        if !(speed >= 0.0) {
            return self.coulomb_n;
        }
        (self.eval(speed) * (1.0 - 1e-12)).max(self.coulomb_n)
    }

    /// With `u₀ = (w₀/V_S)^σ`: `u(ε) = u₀ (1+ε)^σ` is a binomial series, `exp(−u)` the exponential
    /// of a series (`h_n = (1/n) Σ k g_k h_{n−k}`), and 1/s its reciprocal
    /// (`q_n = −q₀ Σ c_k q_{n−k}`). Its radius: with `R = min_{n≤7} (q₀/|q_n|)^(1/n)` and
    /// `|q_n| ≤ q₀ R^(−n)` beyond, the tail past degree 5 is at most `2 q₀ (|ε|/R)⁶` for
    /// `|ε| ≤ R/2`, kept under `q₀ ε_mach/2`; also `σ u₀ |ε| ≤ 1/2` (below) and `|ε| ≤ 1/4`.
    fn reciprocal_series(&self, speed: f64) -> Option<ReciprocalSeries> {
        const K: usize = SERIES_DEGREE + 2;
        if !(speed > 0.0 && speed.is_finite()) {
            return None;
        }
        let r = speed / self.stribeck_velocity_m_per_s;
        let u0 = math::exp(self.shape * math::ln(r));
        let a = (self.static_n - self.coulomb_n) * math::exp(-u0);
        // c: the series of s; c₀ exactly as `eval` computes s
        let mut c = [0.0; K + 1];
        c[0] = self.coulomb_n + a;
        if a > 0.0 {
            // g: of −u (binomial coefficients of σ), h: of exp(−u + u₀)
            let mut g = [0.0; K + 1];
            let mut b = 1.0;
            for k in 1..=K {
                b *= (self.shape - (k - 1) as f64) / k as f64;
                g[k] = -u0 * b;
            }
            let mut h = [0.0; K + 1];
            h[0] = 1.0;
            for n in 1..=K {
                let mut acc = 0.0;
                for k in 1..=n {
                    acc += k as f64 * g[k] * h[n - k];
                }
                h[n] = acc / n as f64;
                c[n] = a * h[n];
            }
        }
        let mut q = [0.0; K + 1];
        q[0] = 1.0 / c[0];
        for n in 1..=K {
            let mut acc = 0.0;
            for k in 1..=n {
                acc += c[k] * q[n - k];
            }
            q[n] = -q[0] * acc;
        }
        if q.iter().any(|x| !x.is_finite()) {
            return None;
        }
        // R = min_n (q₀/|q_n|)^(1/n): the coefficients are taken to stay under q₀ R^(−n)
        let mut ln_r = f64::INFINITY;
        for n in 1..=K {
            if q[n] != 0.0 {
                ln_r = ln_r.min(math::ln(q[0] / q[n].abs()) / n as f64);
            }
        }
        let r_coef = math::exp(ln_r);
        // |σ u₀ ε| ≤ 1/2: exp(−u) changes by at most a factor e^(1/2) across the radius, so the
        // terms of its series fall from the first (they rise up to n ≈ σu₀|ε| otherwise, and the
        // first seven would not show it) — unless exp(−u) stays below half an ulp of F_C over
        // |ε| ≤ 1/4 (s is F_C there; a above that bound rules it out without the power)
        let half_ulp = 0.5 * SERIES_TOLERANCE * self.coulomb_n;
        let negligible = a <= half_ulp
            && (self.static_n - self.coulomb_n) * math::exp(-u0 * math::powf(0.75, self.shape)) <= half_ulp;
        let z = if negligible {
            0.25
        } else {
            0.5 / (1.0 + self.shape * u0)
        };
        // the tail 2 q₀ (|ε|/R)⁶ ≤ SERIES_TOLERANCE q₀ = 2⁻⁵³ q₀ where |ε| ≤ R/2⁹
        let radius = (r_coef / 512.0).min(z).min(0.25);
        let r3 = radius * radius * radius;
        let eps6_max = r3 * r3;
        let mut kept = [0.0; SERIES_DEGREE + 1];
        kept.copy_from_slice(&q[..=SERIES_DEGREE]);
        Some(ReciprocalSeries {
            inv_center: 1.0 / speed,
            eps6_max,
            radius,
            q: kept,
            key: self.key(),
        })
    }

    fn made_series(&self, series: &ReciprocalSeries) -> bool {
        series.key == self.key()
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
    fn upper_bound(&self) -> f64 {
        match self {
            Stribeck::Exponential(c) => c.upper_bound(),
            Stribeck::Polynomial(c) => c.upper_bound(),
        }
    }
    fn lower_bound_up_to(&self, speed: f64) -> f64 {
        match self {
            Stribeck::Exponential(c) => c.lower_bound_up_to(speed),
            Stribeck::Polynomial(c) => c.lower_bound_up_to(speed),
        }
    }
    fn reciprocal_series(&self, speed: f64) -> Option<ReciprocalSeries> {
        match self {
            Stribeck::Exponential(c) => c.reciprocal_series(speed),
            Stribeck::Polynomial(c) => c.reciprocal_series(speed),
        }
    }
    fn made_series(&self, series: &ReciprocalSeries) -> bool {
        match self {
            Stribeck::Exponential(c) => c.made_series(series),
            Stribeck::Polynomial(c) => c.made_series(series),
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

/// The exponential curve's parameters (eq. 5), in the order parameter files write them; the
/// polynomial curve's are its coefficients and its optional speed limits.
pub const CURVE_PARAMETERS: &[crate::parameter::Parameter] = &[
    crate::parameter::Parameter::scalar("coulomb_n", "N", "F_C, the Coulomb level"),
    crate::parameter::Parameter::scalar("static_n", "N", "F_S, the static level s(0)"),
    crate::parameter::Parameter::scalar("stribeck_velocity_m_per_s", "m/s", "V_S, the Stribeck velocity"),
    crate::parameter::Parameter::scalar("shape", "1", "sigma_S, the Stribeck shape exponent"),
];

#[cfg(test)]
mod tests {
    use super::*;

    /// Exponential curves from σ = 0.3 to 3 and F_S/F_C from 1 to 1000, the paper's first.
    fn curves() -> [ExponentialStribeck; 6] {
        [
            ExponentialStribeck::paper(),
            ExponentialStribeck::new(0.2, 1.05, 98e-5, 2.0).unwrap(),
            ExponentialStribeck::new(0.01, 1.0, 1e-3, 0.3).unwrap(),
            ExponentialStribeck::new(1.0, 1.5, 1e-2, 3.0).unwrap(),
            ExponentialStribeck::new(0.5, 0.5, 1e-3, 1.0).unwrap(),
            ExponentialStribeck::new(0.001, 1.0, 1e-3, 1.7).unwrap(),
        ]
    }

    #[test]
    fn lower_bound_up_to_a_speed_holds_below_it() {
        for c in curves() {
            for i in 0..=80 {
                let w = 1e-9 * 10f64.powf(i as f64 / 8.0); // 1 nm/s to 10 m/s
                let bound = c.lower_bound_up_to(w);
                assert!(bound >= c.lower_bound() && bound <= c.eval(w), "{c:?} at {w:e}");
                for k in 0..=64 {
                    let v = w * k as f64 / 64.0;
                    assert!(
                        c.eval(v) >= bound,
                        "{c:?}: s({v:e}) = {} < {bound} (bound up to {w:e})",
                        c.eval(v)
                    );
                }
            }
            assert_eq!(c.lower_bound_up_to(f64::NAN), c.lower_bound());
            assert_eq!(c.lower_bound_up_to(f64::INFINITY), c.lower_bound());
        }
        // a curve that need not fall with speed keeps the global bound
        let p = PolynomialStribeck::new([1.0, -2.0, 3.0], None).unwrap();
        assert_eq!(p.lower_bound_up_to(1e-3), p.lower_bound());
    }

    #[test]
    fn exponential_hand_values() {
        let s = ExponentialStribeck::paper();
        // at v = V_S: F_C + (F_S − F_C)/e
        let want = 0.2 + 0.85 * (-1.0f64).exp();
        assert!((s.eval(98e-5) - want).abs() < 1e-15);
    }

    /// Within its radius the series agrees with evaluating s to the accuracy of evaluating s itself
    /// (a few ulp: exp(σ ln r) rounds too), at every centre from 1e-7 to 10 m/s, on curves from
    /// σ = 0.3 to 3 and F_S/F_C up to 1000; and on the paper's curve between 1 µm/s and 1 m/s its
    /// radius is over 1e-3, more than the relative change of v over an ordinary step.
    #[test]
    fn reciprocal_series_matches_evaluation() {
        let curves = curves();
        let mut worst: f64 = 0.0;
        let mut smallest_radius = f64::INFINITY;
        for c in &curves {
            for i in 0..=800 {
                let w0 = 10f64.powf(-7.0 + 8.0 * i as f64 / 800.0);
                let series = c.reciprocal_series(w0).expect("a series at every positive speed");
                assert!(c.made_series(&series));
                let radius = series.radius();
                if *c == ExponentialStribeck::paper() && w0 > 1e-6 && w0 < 1.0 {
                    smallest_radius = smallest_radius.min(radius);
                }
                for j in -20..=20 {
                    let eps = radius * j as f64 / 20.0 * 0.999;
                    let w = w0 * (1.0 + eps);
                    let got = series.eval(w).expect("inside the radius");
                    let want = 1.0 / c.eval(w);
                    worst = worst.max(((got - want) / want).abs());
                }
                assert!(series.eval(w0 * (1.0 + 1.01 * radius)).is_none());
            }
        }
        // both sides carry the evaluation's own rounding: against 40-digit values (mpmath) the
        // series and the evaluation err alike, up to 6–7 ulp on the last curve
        assert!(worst < 16.0 * f64::EPSILON, "worst relative difference {worst:e}");
        assert!(smallest_radius > 1e-3, "smallest radius {smallest_radius:e}");
        // another curve does not take a series it did not make
        let other = ExponentialStribeck::new(0.2, 1.05, 98e-5, 2.0).unwrap();
        assert!(!other.made_series(&curves[0].reciprocal_series(1e-3).unwrap()));
        assert!(curves[0].reciprocal_series(0.0).is_none());
        assert!(curves[0].reciprocal_series(f64::NAN).is_none());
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

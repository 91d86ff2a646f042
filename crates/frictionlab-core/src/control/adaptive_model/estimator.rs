//! The adaptive model-based compensator's pieces that know nothing of friction: the regression's
//! low-pass filter, recursive least squares with forgetting, projection and a covariance cap, and
//! the ring of what each sample slot was given.

use super::MAX_ESTIMATES;

/// A discrete second-order low-pass of unit DC gain, two first-order stages with the pole
/// `p = e^{−ω T}`: `s₁ ← p s₁ + (1 − p) in`, `s₂ ← p s₂ + (1 − p) s₁`, the output `s₂`
/// (`((1 − p)/(1 − p z⁻¹))²`, the binomial `ω²/(s + ω)²` sampled).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LowPass2 {
    pub s1: f64,
    pub s2: f64,
}

impl LowPass2 {
    /// A filter at rest on `x` (so a run's first value is no step from zero).
    #[inline]
    pub fn at(x: f64) -> Self {
        Self { s1: x, s2: x }
    }
    /// One sample of input `x` with pole `p`; the output.
    #[inline(always)]
    pub fn push(&mut self, x: f64, p: f64) -> f64 {
        let g = 1.0 - p;
        self.s1 = p * self.s1 + g * x;
        self.s2 = p * self.s2 + g * self.s1;
        self.s2
    }
}

/// Recursive least squares on `y = θᵀφ` over the first `n` of [`MAX_ESTIMATES`] entries: the
/// estimate, its covariance (the full symmetric matrix, row-major).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rls {
    pub theta: [f64; MAX_ESTIMATES],
    pub p: [[f64; MAX_ESTIMATES]; MAX_ESTIMATES],
}

/// What [`Rls::update`] keeps to: the forgetting factor, the bounds each estimate is projected
/// into, and the covariance's diagonal cap (the initial covariance's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RlsRule<'a> {
    pub n: usize,
    pub forgetting: f64,
    /// σ², the variance of the regression's residual \[N²\]: the scale the covariance is in
    pub residual_variance: f64,
    pub lo: &'a [f64; MAX_ESTIMATES],
    pub hi: &'a [f64; MAX_ESTIMATES],
    pub p_max: &'a [f64; MAX_ESTIMATES],
}

impl Rls {
    /// The estimate `theta` with the diagonal covariance `p0`.
    pub fn new(theta: [f64; MAX_ESTIMATES], p0: &[f64; MAX_ESTIMATES]) -> Self {
        let mut p = [[0.0; MAX_ESTIMATES]; MAX_ESTIMATES];
        for i in 0..MAX_ESTIMATES {
            p[i][i] = p0[i];
        }
        Self { theta, p }
    }

    /// `θᵀφ` over the first `n` entries.
    #[inline(always)]
    pub fn predict(&self, phi: &[f64; MAX_ESTIMATES], n: usize) -> f64 {
        let mut s = 0.0;
        for i in 0..n {
            s += self.theta[i] * phi[i];
        }
        s
    }

    /// One update on the pair `(φ, y)`: `ε = y − θᵀφ`, `k = P φ / (λ σ² + φᵀ P φ)`, `θ ← Π(θ + k ε)`
    /// (each entry clipped into its bounds), `P ← (P − k (P φ)ᵀ)/λ`, then `P ← D P D` with
    /// `D = diag(min(1, √(P_max,i / P_ii)))`, which keeps `P` symmetric and positive semi-definite and
    /// its diagonal at most the initial covariance's (no wind-up where the data are poor).
    ///
    /// With `from = 1` the first estimate is held: the update runs on the others alone, on
    /// `y − θ₀ φ₀`, over the covariance's block of the others (the first's row and column are left
    /// as they are, unforgotten, its cross-covariance with the others zeroed): the mass where the
    /// acceleration carries no information.
    #[inline]
    pub fn update(&mut self, phi: &[f64; MAX_ESTIMATES], y: f64, r: &RlsRule<'_>, from: usize) {
        let n = r.n;
        let y = if from == 1 {
            // held: decoupled from the others, so that what they learn alone does not reach it
            // through a stale cross-covariance at its next update
            for i in 1..n {
                self.p[0][i] = 0.0;
                self.p[i][0] = 0.0;
            }
            y - self.theta[0] * phi[0]
        } else {
            y
        };
        let mut pphi = [0.0; MAX_ESTIMATES];
        let mut den = r.forgetting * r.residual_variance;
        for i in from..n {
            let mut s = 0.0;
            for j in from..n {
                s += self.p[i][j] * phi[j];
            }
            pphi[i] = s;
            den += phi[i] * s;
        }
        let mut eps = y;
        for i in from..n {
            eps -= self.theta[i] * phi[i];
        }
        let inv = 1.0 / den;
        for i in from..n {
            let t = self.theta[i] + pphi[i] * inv * eps;
            self.theta[i] = t.max(r.lo[i]).min(r.hi[i]);
        }
        let inv_l = 1.0 / r.forgetting;
        let mut d = [1.0; MAX_ESTIMATES];
        for i in from..n {
            for j in i..n {
                let v = (self.p[i][j] - pphi[i] * pphi[j] * inv) * inv_l;
                self.p[i][j] = v;
                self.p[j][i] = v;
            }
            let pii = self.p[i][i];
            if pii > r.p_max[i] {
                d[i] = crate::math::sqrt(r.p_max[i] / pii);
            }
        }
        for i in from..n {
            for j in from..n {
                self.p[i][j] *= d[i] * d[j];
            }
        }
    }

    /// Whether every estimate and covariance entry over the first `n` is finite.
    pub fn is_finite(&self, n: usize) -> bool {
        (0..n).all(|i| self.theta[i].is_finite() && (0..n).all(|j| self.p[i][j].is_finite()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On noise-free data from a fixed θ the estimate converges to it, and stays inside its
    /// bounds when the truth lies outside them.
    #[test]
    fn rls_converges_and_projects() {
        let truth = [1.5, 0.7, -0.2];
        let lo = [0.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let mut hi = [10.0, 10.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let p0 = [1.0; MAX_ESTIMATES];
        for (case, bound) in [(0, 10.0), (1, 1.2)] {
            hi[0] = bound;
            let rule = RlsRule {
                n: 3,
                forgetting: 0.999,
                residual_variance: 1.0,
                lo: &lo,
                hi: &hi,
                p_max: &p0,
            };
            let mut e = Rls::new([1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], &p0);
            for k in 0..5000 {
                let t = k as f64 * 1e-2;
                let phi = [t.sin(), (2.3 * t).cos(), 1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
                let y = truth[0] * phi[0] + truth[1] * phi[1] + truth[2] * phi[2];
                e.update(&phi, y, &rule, 0);
                assert!(e.theta[0] <= hi[0] && e.theta[0] >= lo[0]);
                assert!((0..3).all(|i| e.p[i][i] <= p0[i] * (1.0 + 1e-12)));
            }
            if case == 0 {
                for i in 0..3 {
                    assert!((e.theta[i] - truth[i]).abs() < 1e-4, "{i}: {:?}", e.theta);
                }
            } else {
                assert_eq!(e.theta[0], 1.2);
            }
        }
    }

    /// The filter has unit DC gain and is at rest on its starting value.
    #[test]
    fn low_pass_unit_dc_gain() {
        let mut f = LowPass2::at(3.0);
        assert_eq!(f.push(3.0, 0.9), 3.0);
        let mut g = LowPass2::default();
        let mut y = 0.0;
        for _ in 0..2000 {
            y = g.push(2.0, 0.99);
        }
        assert!((y - 2.0).abs() < 1e-6);
    }
}

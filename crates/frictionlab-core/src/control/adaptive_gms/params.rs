//! The compensator's gains, constants and initial estimates, and their validation.

use super::linalg::spd_inverse;
use super::AdaptiveGmsDesign;
use crate::error::{check, ParamError};

/// Largest number of estimator blocks N.
pub const MAX_BLOCKS: usize = 8;
/// Largest polynomial order n.
pub const MAX_ORDER: usize = 10;

/// Gains, constants and initial estimates of the compensator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveGmsParams {
    /// N, the estimator's number of blocks.
    pub blocks: usize,
    /// n, the polynomial order.
    pub order: usize,
    /// κ of eqs. (19)–(20) [1/s].
    pub kappa: f64,
    /// η_Δ of eq. (25), > 1.
    pub eta_delta: f64,
    /// a, b of the robust gain `a + b t` [s/m, s/m/s], and its cap.
    pub robust_a: f64,
    pub robust_b: f64,
    pub robust_gain_max: f64,
    /// ρ: the largest velocity-feedback gain the loop may have near e₂ = 0, feedback and robust term
    /// together, as a fraction of m̂/T_s (see [`AdaptiveGms::robust_gain_at`](super::AdaptiveGms::robust_gain_at));
    /// infinite leaves g(t) uncapped, the paper's law as written.
    pub robust_slope_ratio: f64,
    /// γ_m, σ_m of eq. (29).
    pub gamma_m: f64,
    pub sigma_m: f64,
    /// γ_Δ, σ_Δ of eq. (31).
    pub gamma_delta: f64,
    pub sigma_delta: f64,
    /// σ_θ of eq. (30).
    pub sigma_theta: f64,
    /// Γ_θ entries for the stick parameters k̂_i.
    pub gamma_theta_stick: f64,
    /// Γ_θ block for each block's slip parameters: a symmetric positive-definite n×n matrix
    /// (the leading n×n corner is used). Diagonal gives one gain per component.
    pub gamma_theta_slip: [[f64; MAX_ORDER]; MAX_ORDER],
    /// Ω = [lo, hi]: the speed interval the polynomial is valid on; |v| is saturated to it.
    pub speed_interval_m_per_s: (f64, f64),
    /// What a re-sticking block's k̂_i multiplies (see [`StickRegressor`]).
    pub stick_regressor: StickRegressor,
    /// The known set the estimates are projected onto after every update of (29)–(31): m̂ in
    /// `[lo, hi]` \[kg\] (lo > 0; hi may be infinite).
    ///
    /// σ-modification bounds the estimates only where the regressor is persistently exciting and
    /// the errors are unbiased; a quantised, differenced velocity biases the mass law's gradient
    /// (κ times the squared velocity noise) and drives the unexcited directions of θ̂ on a random
    /// walk. Projection onto a convex set that holds the true parameters, in the metric of the
    /// Lyapunov function (32), never increases the parameter part of V, so the stability argument
    /// stands and the estimates stay bounded outright (docs/paper-notes.md, "Long-run stability").
    pub mass_range_kg: (f64, f64),
    /// Δ̂ ≤ this \[N\] (may be infinite).
    pub delta_max_n: f64,
    /// 0 ≤ k̂_i ≤ this \[N/m\] (may be infinite).
    pub stiffness_max_n_per_m: f64,
    /// Each block's `θ̂_{i,slip}` stays in the ball `θᵀ Γ_slip⁻¹ θ ≤ r²` (may be infinite). With the
    /// whitened Γ_slip of [`AdaptiveGmsDesign`], `r √γ_slip` is the block's RMS slip force over Ω.
    pub theta_slip_radius: f64,
    /// The actuator's limit |u| ≤ u_max \[N\] as the compensator knows it (infinite: none). While the
    /// command exceeds it the laws (29)–(31) pause: the error a clipped command leaves is the missing
    /// force's, and learning from it winds the estimates up.
    pub u_max_n: f64,
    /// Initial estimates: m̂(0), Δ̂(0), k̂_i(0), β̂_j(0) (split equally over the blocks: θ̂_{i,j} = β̂_j/N).
    pub initial_mass_kg: f64,
    pub initial_delta_n: f64,
    pub initial_stiffness_n_per_m: [f64; MAX_BLOCKS],
    pub initial_beta: [f64; MAX_ORDER],
    /// The noise mend behind an encoder (docs/controllers.md, "The paper's compensator behind a noisy
    /// encoder"): the bandwidth \[rad/s\] of a first-order low-pass the compensator puts on the
    /// measured velocity before anything reads it (e₂ of the feedback, the robust term and the laws;
    /// the slip regressor), by backward Euler, `v_f ← v_f + ωT/(1 + ωT) (v̂ − v_f)` (rational: the
    /// single-precision law stays in single precision). 0 (the paper's): none.
    pub velocity_filter_rad_per_s: f64,
}

impl AdaptiveGmsParams {
    /// The paper's compensator with the documented gains: [`AdaptiveGmsDesign::paper`]'s derived
    /// gains, the same as the Python front's `AdaptiveGMS.paper()`.
    pub fn paper() -> Self {
        AdaptiveGmsDesign::paper()
            .params()
            .expect("the paper's design is valid")
    }

    /// Validates every gain: finite; κ, γ's, Γ's > 0; σ's ≥ 0; η_Δ > 1; a > 0, b ≥ 0, cap ≥ a;
    /// 1 ≤ N ≤ 8, 1 ≤ n ≤ 10; Ω non-empty with lo ≥ 0; the known set non-empty (0 < m_lo < m_hi,
    /// bounds > 0, the upper ones possibly infinite); m̂(0) > 0, Δ̂(0) ≥ 0, k̂(0) > 0, β̂(0) finite,
    /// each inside the known set (checked by [`AdaptiveGms::new`](super::AdaptiveGms::new) for θ̂(0)).
    pub fn validate(&self) -> Result<(), ParamError> {
        if self.blocks == 0 || self.blocks > MAX_BLOCKS {
            return Err(ParamError::new("blocks", self.blocks as f64, "must be between 1 and 8"));
        }
        check_order(self.order)?;
        check::positive("kappa", self.kappa)?;
        check::finite("eta_delta", self.eta_delta)?;
        if self.eta_delta <= 1.0 {
            return Err(ParamError::new(
                "eta_delta",
                self.eta_delta,
                "must be > 1 (eq. 41 needs it)",
            ));
        }
        check::positive("robust_a", self.robust_a)?;
        check::non_negative("robust_b", self.robust_b)?;
        check::finite("robust_gain_max", self.robust_gain_max)?;
        if !(self.robust_slope_ratio > 0.0) {
            return Err(ParamError::new(
                "robust_slope_ratio",
                self.robust_slope_ratio,
                "must be > 0 (infinite for the uncapped law)",
            ));
        }
        if self.robust_gain_max < self.robust_a {
            return Err(ParamError::new(
                "robust_gain_max",
                self.robust_gain_max,
                "must be >= robust_a",
            ));
        }
        check::positive("gamma_m", self.gamma_m)?;
        check::non_negative("sigma_m", self.sigma_m)?;
        check::positive("gamma_delta", self.gamma_delta)?;
        check::non_negative("sigma_delta", self.sigma_delta)?;
        check::non_negative("sigma_theta", self.sigma_theta)?;
        check::positive("gamma_theta_stick", self.gamma_theta_stick)?;
        for i in 0..self.order {
            for j in 0..self.order {
                let g = self.gamma_theta_slip[i][j];
                if !g.is_finite() {
                    return Err(ParamError::at(
                        "gamma_theta_slip",
                        i * self.order + j,
                        g,
                        "must be a finite number",
                    ));
                }
                if (g - self.gamma_theta_slip[j][i]).abs() > 1e-12 * g.abs().max(self.gamma_theta_slip[j][i].abs()) {
                    return Err(ParamError::at(
                        "gamma_theta_slip",
                        i * self.order + j,
                        g,
                        "must be symmetric",
                    ));
                }
            }
        }
        spd_inverse(&self.gamma_theta_slip, self.order).ok_or(ParamError::new(
            "gamma_theta_slip",
            self.gamma_theta_slip[0][0],
            "must be positive definite",
        ))?;
        check_speed_interval(self.speed_interval_m_per_s)?;
        check::positive("initial_mass_kg", self.initial_mass_kg)?;
        check::non_negative("initial_delta_n", self.initial_delta_n)?;
        check::each_positive(
            "initial_stiffness_n_per_m",
            &self.initial_stiffness_n_per_m[..self.blocks],
        )?;
        check::non_negative("velocity_filter_rad_per_s", self.velocity_filter_rad_per_s)?;
        for (j, &b) in self.initial_beta[..self.order].iter().enumerate() {
            if !b.is_finite() {
                return Err(ParamError::at("initial_beta", j, b, "must be a finite number"));
            }
        }
        let (m_lo, m_hi) = self.mass_range_kg;
        check::positive("mass_range_kg.lo", m_lo)?;
        if !(m_hi > m_lo) {
            return Err(ParamError::new(
                "mass_range_kg.hi",
                m_hi,
                "must exceed the lower end (infinite for no upper bound)",
            ));
        }
        for (field, bound) in [
            ("delta_max_n", self.delta_max_n),
            ("stiffness_max_n_per_m", self.stiffness_max_n_per_m),
            ("theta_slip_radius", self.theta_slip_radius),
            ("u_max_n", self.u_max_n),
        ] {
            if !(bound > 0.0) {
                return Err(ParamError::new(field, bound, "must be > 0 (infinite for no bound)"));
            }
        }
        if !(m_lo..=m_hi).contains(&self.initial_mass_kg) {
            return Err(ParamError::new(
                "initial_mass_kg",
                self.initial_mass_kg,
                "must lie in mass_range_kg",
            ));
        }
        if self.initial_delta_n > self.delta_max_n {
            return Err(ParamError::new(
                "initial_delta_n",
                self.initial_delta_n,
                "must not exceed delta_max_n",
            ));
        }
        for (i, &k) in self.initial_stiffness_n_per_m[..self.blocks].iter().enumerate() {
            if k > self.stiffness_max_n_per_m {
                return Err(ParamError::at(
                    "initial_stiffness_n_per_m",
                    i,
                    k,
                    "must not exceed stiffness_max_n_per_m",
                ));
            }
        }
        Ok(())
    }
}

/// 1 ≤ n ≤ [`MAX_ORDER`].
pub(super) fn check_order(order: usize) -> Result<(), ParamError> {
    if order == 0 || order > MAX_ORDER {
        return Err(ParamError::new("order", order as f64, "must be between 1 and 10"));
    }
    Ok(())
}

/// Ω = [lo, hi] with 0 ≤ lo < hi, both finite.
pub(super) fn check_speed_interval((lo, hi): (f64, f64)) -> Result<(), ParamError> {
    check::non_negative("speed_interval_m_per_s.lo", lo)?;
    check::finite("speed_interval_m_per_s.hi", hi)?;
    if hi <= lo {
        return Err(ParamError::new(
            "speed_interval_m_per_s.hi",
            hi,
            "must exceed the lower end (Ω is empty)",
        ));
    }
    Ok(())
}

/// The stick part of the linear parameterisation, `F̂_i = c_i + k̂_i ω_i` while block i sticks.
///
/// Both keep the estimated force continuous when a block re-sticks with force `F̂_i(t_s)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum StickRegressor {
    /// `ω_i = ∫_{t_s}^t ẋ dτ` (eq. 14 literally) and `c_i = F̂_i(t_s)`: a spring that starts from
    /// the force it stuck with. The true force is then `F_i(t_s) + k_i ω_i`, linear in k_i on the
    /// estimator's own regressor, so the k̂ law sees an unbiased gradient (default).
    #[default]
    DisplacementSinceStick,
    /// `ω_i = F̂_i(t_s)/k̂_i + ∫ ẋ dτ` and `c_i = 0`: the other natural reading of eq. (14), an estimated deflection.
    /// The regressor then depends on k̂ itself, and the gradient `ω_i e₂` is biased: with k̂ > k it
    /// pushes k̂ further up (measured; docs/paper-notes.md).
    EstimatedDeflection,
}

//! The robust adaptive GMS friction compensator, eqs. (18)–(31).
//!
//! * errors (18)–(19): `e_1 = x_d − x`, `e_2 = ė_1 + κ e_1`;
//! * control law (20): `u = m̂ ẍ_d + κ e_2 + e_1 + m̂ κ ė_1 + F̂_f + λ`;
//! * friction estimate (21): `F̂_f = θ̂ᵀ ω̂`, per block either the stick entry `c_i + k̂_i ω_i` or the
//!   slip entries `θ̂_{i,slip}ᵀ sgn(v)[1, w, …, w^(n−1)]`, `w = |v|` saturated to Ω;
//! * the estimator's own block states χ̂: a block breaks away when its estimated force *in the
//!   direction of motion*, `sgn(v) F̂_i`, exceeds its estimated threshold `θ̂_{i,slip}ᵀ[1, w, …]`,
//!   and re-sticks when the velocity changes sign;
//! * robust term (25): `λ = Δ̂ η_Δ tanh(g(t) e_2)` with `g(t) = min(a + b t, g_max)`;
//! * σ-modified laws (29)–(31), integrated by forward Euler at the sample period.
//!
//! Readings of the paper (docs/paper-notes.md):
//! * ω_stick (eq. 14) is kept per block as the displacement since the block last stuck, and the
//!   sticking force is `F̂_i = c_i + k̂_i ω_i` with `c_i` the force it stuck with, so the estimate
//!   is continuous at re-sticking and linear in k̂ on the estimator's own regressor
//!   ([`StickRegressor`]; the estimated-deflection reading is kept as an option).
//! * `g(t)` is capped: a sampled controller cannot realise `a + b t → ∞` (the tanh becomes a
//!   relay that chatters at the sample rate).
//! * An estimated slip force is clamped at zero rather than pointing along the motion
//!   (`F̂_i = sgn(v)·max(θ̂ᵢᵀω, 0)`); the adaptive law itself is unchanged. Without it, learned
//!   estimates whose polynomial dips below zero on Ω drove the loop unstable (measured).
//! * Γ_θ is block diagonal: one gain for the k̂_i, and for each block's slip parameters a
//!   symmetric positive-definite n×n matrix (diagonal, or the inverse Gram matrix of the
//!   monomials on Ω, which equalises the convergence rates of β_1..β_n); σ_θ is one scalar, so the
//!   leakage is `σ_θ Γ_θ θ̂`, as eq. (30) is written.

use super::{Controller, Measurement, Setpoint};
use crate::error::{check, ParamError};
use crate::math::tanh;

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
    /// γ_m, σ_m of eq. (29).
    pub gamma_m: f64,
    pub sigma_m: f64,
    /// γ_Δ, σ_Δ of eq. (31).
    pub gamma_delta: f64,
    pub sigma_delta: f64,
    /// σ_θ of eq. (30).
    pub sigma_theta: f64,
    /// Γ_θ entries for the stick parameters k̂_i.
    pub gamma_stick: f64,
    /// Γ_θ block for each block's slip parameters: a symmetric positive-definite n×n matrix
    /// (the leading n×n corner is used). Diagonal gives one gain per component.
    pub gamma_slip: [[f64; MAX_ORDER]; MAX_ORDER],
    /// Ω = [lo, hi]: the speed interval the polynomial is valid on; |v| is saturated to it.
    pub speed_interval_m_per_s: (f64, f64),
    /// What a re-sticking block's k̂_i multiplies (see [`StickRegressor`]).
    pub stick_regressor: StickRegressor,
    /// Initial estimates: m̂(0), Δ̂(0), k̂_i(0), β̂_j(0) (split equally over the blocks: θ̂_{i,j} = β̂_j/N).
    pub initial_mass_kg: f64,
    pub initial_delta_n: f64,
    pub initial_stiffness_n_per_m: [f64; MAX_BLOCKS],
    pub initial_beta: [f64; MAX_ORDER],
}

impl AdaptiveGmsParams {
    /// The paper's κ = 200 and η_Δ = 2000 (48), Table I's initial estimates (k̂ = 1.5 k, β̂ = [0.3, 0, 0, 0],
    /// N = n = 4, m̂ = 1 kg) and simple gains: a diagonal Γ_slip `1e3 / 5.3e-3^(2j)`, γ_stick = 1e11.
    /// The Rust benches, profiles and tests use it; the Python front's defaults (whitened Γ) differ.
    pub fn paper_diagonal() -> Self {
        let mut gamma_slip = [[0.0; MAX_ORDER]; MAX_ORDER];
        let mut scale = 1e3; // 1e3 / (5.3e-3)^(2j), by repeated division (no powi without std)
        for (j, row) in gamma_slip.iter_mut().enumerate().take(4) {
            row[j] = scale;
            scale /= 5.3e-3 * 5.3e-3;
        }
        let mut k0 = [0.0; MAX_BLOCKS];
        k0[..4].copy_from_slice(&[1.5e4, 1.05e4, 0.75e4, 0.45e4]);
        let mut b0 = [0.0; MAX_ORDER];
        b0[0] = 0.3;
        Self {
            blocks: 4,
            order: 4,
            kappa: 200.0,
            eta_delta: 2000.0,
            robust_a: 1000.0,
            robust_b: 100.0,
            robust_gain_max: 1e4,
            gamma_m: 1e3,
            sigma_m: 1e-7,
            gamma_delta: 1e3,
            sigma_delta: 1e-2,
            sigma_theta: 1e-20,
            gamma_stick: 1e11,
            gamma_slip,
            speed_interval_m_per_s: (1.7e-5, 5.3e-3),
            stick_regressor: StickRegressor::DisplacementSinceStick,
            initial_mass_kg: 1.0,
            initial_delta_n: 0.0,
            initial_stiffness_n_per_m: k0,
            initial_beta: b0,
        }
    }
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
    /// `ω_i = F̂_i(t_s)/k̂_i + ∫ ẋ dτ` and `c_i = 0`: the estimated deflection of READING-NOTES.
    /// The regressor then depends on k̂ itself, and the gradient `ω_i e₂` is biased: with k̂ > k it
    /// pushes k̂ further up (measured; docs/paper-notes.md).
    EstimatedDeflection,
}

/// The estimates and the estimator's block states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveGmsState {
    pub mass_kg: f64,
    pub delta_n: f64,
    /// θ̂_{i,stick} = k̂_i.
    pub stiffness_n_per_m: [f64; MAX_BLOCKS],
    /// θ̂_{i,slip} in the eigenbasis of Γ_slip, `ψ_i = Qᵀ θ̂_{i,slip}` (row i = block): the laws are
    /// then diagonal. Read and write θ̂ with [`AdaptiveGms::theta_slip`] and
    /// [`AdaptiveGms::set_theta_slip`].
    psi: [[f64; MAX_ORDER]; MAX_BLOCKS],
    /// ω_i, the stick regressor of each sticking block \[m\] (see [`StickRegressor`]).
    pub deflection_m: [f64; MAX_BLOCKS],
    /// c_i, the constant part of each sticking block's estimated force \[N\].
    pub stick_offset_n: [f64; MAX_BLOCKS],
    /// χ̂_i: 0 sticking, ±1 slipping in that direction.
    pub slip_direction: [i8; MAX_BLOCKS],
    /// F̂_i at the last sample \[N\].
    pub block_force_n: [f64; MAX_BLOCKS],
    x_prev_m: f64,
    started: bool,
}

/// The compensator (immutable parameters).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveGms {
    p: AdaptiveGmsParams,
    /// Γ_slip = Q Λ Qᵀ: `q[j][l]` is component j of eigenvector l, `lambda[l]` its eigenvalue.
    q: [[f64; MAX_ORDER]; MAX_ORDER],
    lambda: [f64; MAX_ORDER],
}

/// Eigen-decomposition of the leading n×n block of a symmetric matrix by cyclic Jacobi rotations:
/// `(Q, λ)` with `a = Q diag(λ) Qᵀ`. A pair is rotated while `|a_ij| > ε √|a_ii a_jj|`, the
/// criterion that keeps the small eigenvalues of a graded matrix (Γ_slip spans ~17 decades)
/// accurate relative to themselves.
fn symmetric_eigen(a: &[[f64; MAX_ORDER]; MAX_ORDER], n: usize) -> ([[f64; MAX_ORDER]; MAX_ORDER], [f64; MAX_ORDER]) {
    let mut a = *a;
    let mut q = [[0.0; MAX_ORDER]; MAX_ORDER];
    for (i, row) in q.iter_mut().enumerate().take(n) {
        row[i] = 1.0;
    }
    for _sweep in 0..64 {
        let mut rotated = false;
        for i in 0..n {
            for j in i + 1..n {
                let aij = a[i][j];
                if aij.abs() <= f64::EPSILON * crate::math::sqrt((a[i][i] * a[j][j]).abs()) {
                    continue;
                }
                rotated = true;
                let theta = (a[j][j] - a[i][i]) / (2.0 * aij);
                let t = theta.signum() / (theta.abs() + crate::math::sqrt(theta * theta + 1.0));
                let c = 1.0 / crate::math::sqrt(t * t + 1.0);
                let sn = t * c;
                for row in a.iter_mut().take(n) {
                    let (ki, kj) = (row[i], row[j]);
                    row[i] = c * ki - sn * kj;
                    row[j] = sn * ki + c * kj;
                }
                for k in 0..n {
                    let (ik, jk) = (a[i][k], a[j][k]);
                    a[i][k] = c * ik - sn * jk;
                    a[j][k] = sn * ik + c * jk;
                }
                a[i][j] = 0.0;
                a[j][i] = 0.0;
                for row in q.iter_mut().take(n) {
                    let (ki, kj) = (row[i], row[j]);
                    row[i] = c * ki - sn * kj;
                    row[j] = sn * ki + c * kj;
                }
            }
        }
        if !rotated {
            break;
        }
    }
    let mut lambda = [0.0; MAX_ORDER];
    for (l, v) in lambda.iter_mut().enumerate().take(n) {
        *v = a[l][l];
    }
    (q, lambda)
}

/// Inverse of the leading n×n block of a symmetric matrix by Cholesky; `None` unless positive definite.
fn spd_inverse(a: &[[f64; MAX_ORDER]; MAX_ORDER], n: usize) -> Option<[[f64; MAX_ORDER]; MAX_ORDER]> {
    let mut l = [[0.0; MAX_ORDER]; MAX_ORDER];
    for i in 0..n {
        for j in 0..=i {
            let mut sum = a[i][j];
            for k in 0..j {
                sum -= l[i][k] * l[j][k];
            }
            if i == j {
                if !(sum > 0.0) {
                    return None;
                }
                l[i][i] = crate::math::sqrt(sum);
            } else {
                l[i][j] = sum / l[j][j];
            }
        }
    }
    // solve L Lᵀ X = I column by column
    let mut inv = [[0.0; MAX_ORDER]; MAX_ORDER];
    for c in 0..n {
        let mut y = [0.0; MAX_ORDER];
        for i in 0..n {
            let mut sum = if i == c { 1.0 } else { 0.0 };
            for k in 0..i {
                sum -= l[i][k] * y[k];
            }
            y[i] = sum / l[i][i];
        }
        for i in (0..n).rev() {
            let mut sum = y[i];
            for k in i + 1..n {
                sum -= l[k][i] * inv[k][c];
            }
            inv[i][c] = sum / l[i][i];
        }
    }
    Some(inv)
}

impl AdaptiveGms {
    /// Validates every gain: finite; κ, γ's, Γ's > 0; σ's ≥ 0; η_Δ > 1; a > 0, b ≥ 0, cap ≥ a;
    /// 1 ≤ N ≤ 8, 1 ≤ n ≤ 10; Ω non-empty with lo ≥ 0; m̂(0) > 0, Δ̂(0) ≥ 0, k̂(0) > 0, β̂(0) finite.
    pub fn new(p: AdaptiveGmsParams) -> Result<Self, ParamError> {
        if p.blocks == 0 || p.blocks > MAX_BLOCKS {
            return Err(ParamError::new("blocks", p.blocks as f64, "must be between 1 and 8"));
        }
        if p.order == 0 || p.order > MAX_ORDER {
            return Err(ParamError::new("order", p.order as f64, "must be between 1 and 10"));
        }
        check::positive("kappa", p.kappa)?;
        check::finite("eta_delta", p.eta_delta)?;
        if p.eta_delta <= 1.0 {
            return Err(ParamError::new(
                "eta_delta",
                p.eta_delta,
                "must be > 1 (eq. 41 needs it)",
            ));
        }
        check::positive("robust_a", p.robust_a)?;
        check::non_negative("robust_b", p.robust_b)?;
        check::finite("robust_gain_max", p.robust_gain_max)?;
        if p.robust_gain_max < p.robust_a {
            return Err(ParamError::new(
                "robust_gain_max",
                p.robust_gain_max,
                "must be >= robust_a",
            ));
        }
        check::positive("gamma_m", p.gamma_m)?;
        check::non_negative("sigma_m", p.sigma_m)?;
        check::positive("gamma_delta", p.gamma_delta)?;
        check::non_negative("sigma_delta", p.sigma_delta)?;
        check::non_negative("sigma_theta", p.sigma_theta)?;
        check::positive("gamma_stick", p.gamma_stick)?;
        for i in 0..p.order {
            for j in 0..p.order {
                let g = p.gamma_slip[i][j];
                if !g.is_finite() {
                    return Err(ParamError::at(
                        "gamma_slip",
                        i * p.order + j,
                        g,
                        "must be a finite number",
                    ));
                }
                if (g - p.gamma_slip[j][i]).abs() > 1e-12 * g.abs().max(p.gamma_slip[j][i].abs()) {
                    return Err(ParamError::at("gamma_slip", i * p.order + j, g, "must be symmetric"));
                }
            }
        }
        spd_inverse(&p.gamma_slip, p.order).ok_or(ParamError::new(
            "gamma_slip",
            p.gamma_slip[0][0],
            "must be positive definite",
        ))?;
        let (lo, hi) = p.speed_interval_m_per_s;
        check::non_negative("speed_interval_m_per_s.lo", lo)?;
        check::finite("speed_interval_m_per_s.hi", hi)?;
        if hi <= lo {
            return Err(ParamError::new(
                "speed_interval_m_per_s.hi",
                hi,
                "must exceed the lower end (Ω is empty)",
            ));
        }
        check::positive("initial_mass_kg", p.initial_mass_kg)?;
        check::non_negative("initial_delta_n", p.initial_delta_n)?;
        check::each_positive("initial_stiffness_n_per_m", &p.initial_stiffness_n_per_m[..p.blocks])?;
        for (j, &b) in p.initial_beta[..p.order].iter().enumerate() {
            if !b.is_finite() {
                return Err(ParamError::at("initial_beta", j, b, "must be a finite number"));
            }
        }
        let (q, lambda) = symmetric_eigen(&p.gamma_slip, p.order);
        Ok(Self { p, q, lambda })
    }

    pub fn params(&self) -> &AdaptiveGmsParams {
        &self.p
    }

    /// θ̂_{i,slip} of every block (row i = block, column j = component).
    pub fn theta_slip(&self, s: &AdaptiveGmsState) -> [[f64; MAX_ORDER]; MAX_BLOCKS] {
        let n = self.p.order;
        let mut out = [[0.0; MAX_ORDER]; MAX_BLOCKS];
        for (o, psi) in out.iter_mut().zip(&s.psi).take(self.p.blocks) {
            for (j, oj) in o.iter_mut().enumerate().take(n) {
                *oj = (0..n).map(|l| self.q[j][l] * psi[l]).sum();
            }
        }
        out
    }

    /// Sets θ̂_{i,slip} of block `i` (its first n entries; entries beyond are ignored).
    pub fn set_theta_slip(&self, s: &mut AdaptiveGmsState, i: usize, theta: &[f64]) {
        s.psi[i] = self.eigen_coordinates(theta);
    }

    /// `Qᵀθ` for one block's slip parameters (the first n entries of `theta`).
    fn eigen_coordinates(&self, theta: &[f64]) -> [f64; MAX_ORDER] {
        let n = self.p.order.min(theta.len());
        let mut psi = [0.0; MAX_ORDER];
        for (l, p) in psi.iter_mut().enumerate().take(self.p.order) {
            *p = (0..n).map(|j| self.q[j][l] * theta[j]).sum();
        }
        psi
    }

    /// β̂_j = Σ_i θ̂_{i,j} (Table I's read-out, since Σ α_i = 1).
    pub fn beta(&self, s: &AdaptiveGmsState, j: usize) -> f64 {
        self.betas(s)[j]
    }

    /// Every β̂_j at once (the first n entries; the rest are 0): what [`AdaptiveGms::beta`] gives for
    /// each j, summing the blocks once instead of once per j.
    pub fn betas(&self, s: &AdaptiveGmsState) -> [f64; MAX_ORDER] {
        let n = self.p.order;
        let mut psi_sum = [0.0; MAX_ORDER];
        for (l, ps) in psi_sum.iter_mut().enumerate().take(n) {
            *ps = s.psi[..self.p.blocks].iter().map(|psi| psi[l]).sum::<f64>();
        }
        let mut out = [0.0; MAX_ORDER];
        for (j, o) in out.iter_mut().enumerate().take(n) {
            *o = (0..n).map(|l| self.q[j][l] * psi_sum[l]).sum();
        }
        out
    }

    /// The robust gain g(t) = min(a + b t, g_max).
    #[inline]
    pub fn robust_gain(&self, t: f64) -> f64 {
        (self.p.robust_a + self.p.robust_b * t).min(self.p.robust_gain_max)
    }

    /// `[1, w, …, w^(N−1)]` with `w = |v|` saturated to Ω; the first n are the slip regressor's.
    #[inline(always)]
    fn powers<const N: usize>(&self, v: f64) -> [f64; N] {
        let (lo, hi) = self.p.speed_interval_m_per_s;
        let w = v.abs().max(lo).min(hi);
        let mut out = [1.0; N];
        for j in 1..N {
            out[j] = out[j - 1] * w;
        }
        out
    }

    /// The regressor ω̂ for the given state and velocity: stick entries (N) then slip entries (N·n),
    /// as in eq. (21).
    pub fn regressor(&self, s: &AdaptiveGmsState, v: f64, out_stick: &mut [f64], out_slip: &mut [[f64; MAX_ORDER]]) {
        let p: [f64; MAX_ORDER] = self.powers(v);
        for i in 0..self.p.blocks {
            let d = s.slip_direction[i];
            out_stick[i] = if d == 0 { s.deflection_m[i] } else { 0.0 };
            for j in 0..self.p.order {
                out_slip[i][j] = if d == 0 { 0.0 } else { d as f64 * p[j] };
            }
        }
    }
}

/// The true parameters of the linear parameterisation, known in simulation: m, k_i and
/// θ_{i,j} = α_i β_j (β the least-squares polynomial). For the Lyapunov function (32).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveTruth {
    pub mass_kg: f64,
    pub stiffness_n_per_m: [f64; MAX_BLOCKS],
    pub theta_slip: [[f64; MAX_ORDER]; MAX_BLOCKS],
}

/// Eq. (32) without its last term, `½e₁² + ½m e₂² + ½γ_m⁻¹ m̃² + ½θ̃ᵀΓ_θ⁻¹θ̃`, for one compensator
/// and one set of true parameters ([`AdaptiveGms::lyapunov_without_delta`]). The true slip
/// parameters are put in Γ's eigenbasis once, here, not at every sample.
///
/// The Δ̃ term needs the bound Δ of eq. (24), which is not known a priori; add `½γ_Δ⁻¹(Δ̂ − Δ)²`
/// once Δ is fixed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LyapunovWithoutDelta {
    blocks: usize,
    order: usize,
    gamma_m: f64,
    gamma_stick: f64,
    lambda: [f64; MAX_ORDER],
    mass_kg: f64,
    stiffness_n_per_m: [f64; MAX_BLOCKS],
    /// `Qᵀθ_i`: each block's true slip parameters in Γ's eigenbasis
    truth_psi: [[f64; MAX_ORDER]; MAX_BLOCKS],
}

impl LyapunovWithoutDelta {
    /// Its value at the estimates `s` and the errors `e1`, `e2` (eqs. 18–19).
    pub fn eval(&self, s: &AdaptiveGmsState, e1: f64, e2: f64) -> f64 {
        let mt = s.mass_kg - self.mass_kg;
        let mut v = 0.5 * e1 * e1 + 0.5 * self.mass_kg * e2 * e2 + 0.5 * mt * mt / self.gamma_m;
        for i in 0..self.blocks {
            let kt = s.stiffness_n_per_m[i] - self.stiffness_n_per_m[i];
            v += 0.5 * kt * kt / self.gamma_stick;
            // θ̃ᵀΓ⁻¹θ̃ = Σ_l ψ̃_l² / λ_l in Γ's eigenbasis
            for l in 0..self.order {
                let d = s.psi[i][l] - self.truth_psi[i][l];
                v += 0.5 * d * d / self.lambda[l];
            }
        }
        v
    }
}

impl AdaptiveGms {
    /// Eq. (32) without its last term for the true parameters `truth` ([`LyapunovWithoutDelta`]).
    pub fn lyapunov_without_delta(&self, truth: &AdaptiveTruth) -> LyapunovWithoutDelta {
        let mut truth_psi = [[0.0; MAX_ORDER]; MAX_BLOCKS];
        for (tp, theta) in truth_psi.iter_mut().zip(&truth.theta_slip).take(self.p.blocks) {
            *tp = self.eigen_coordinates(&theta[..self.p.order]);
        }
        LyapunovWithoutDelta {
            blocks: self.p.blocks,
            order: self.p.order,
            gamma_m: self.p.gamma_m,
            gamma_stick: self.p.gamma_stick,
            lambda: self.lambda,
            mass_kg: truth.mass_kg,
            stiffness_n_per_m: truth.stiffness_n_per_m,
            truth_psi,
        }
    }

    /// `θᵀω̂`: the true parameters on the estimator's regressor (eq. 22), so that
    /// `δ = F_f − θᵀω̂` is the uncertainty the robust term must cover.
    pub fn true_model_on_regressor(&self, s: &AdaptiveGmsState, truth: &AdaptiveTruth, v: f64) -> f64 {
        let pw: [f64; MAX_ORDER] = self.powers(v);
        let mut f = 0.0;
        for i in 0..self.p.blocks {
            match s.slip_direction[i] {
                0 => f += s.stick_offset_n[i] + truth.stiffness_n_per_m[i] * s.deflection_m[i],
                d => f += d as f64 * (0..self.p.order).map(|j| truth.theta_slip[i][j] * pw[j]).sum::<f64>(),
            }
        }
        f
    }
}

impl AdaptiveGms {
    /// One sample of the compensator for polynomial order `NO` (= `self.p.order`).
    #[inline(always)]
    fn step_order<const NO: usize>(
        &self,
        s: &mut AdaptiveGmsState,
        m: &Measurement,
        r: &Setpoint,
        dt: f64,
        terms: &mut [f64],
    ) -> f64 {
        let p = &self.p;
        let n_b = p.blocks;
        let v = m.v_m_per_s;
        if !s.started {
            s.x_prev_m = m.x_m;
            s.started = true;
        }
        let dx = m.x_m - s.x_prev_m;
        s.x_prev_m = m.x_m;
        let pw: [f64; NO] = self.powers(v);
        // Qᵀ[1, w, …]: the regressor in Γ's eigenbasis, shared by every block up to its sign
        let mut w_eig = [0.0; NO];
        for (j, &pj) in pw.iter().enumerate() {
            for (ul, &qjl) in w_eig.iter_mut().zip(&self.q[j][..NO]) {
                *ul += qjl * pj;
            }
        }
        let dotn = |a: &[f64; MAX_ORDER], b: &[f64; NO]| -> f64 {
            let mut acc = 0.0;
            for j in 0..NO {
                acc += a[j] * b[j];
            }
            acc
        };

        // errors (18)-(19); the laws below need only these and the regressor
        let e1 = r.x_m - m.x_m;
        let de1 = r.v_m_per_s - v;
        let e2 = de1 + p.kappa * e1;
        // σ-modified law (30) for the slip parameters, forward Euler over one sample:
        // θ̂_i += dt Γ (ω_i e₂ − σ_θ θ̂_i) is, in Γ's eigenbasis, ψ_i ← (1 − dt σ_θ Λ) ψ_i ± dt e₂ Λ Qᵀ[1, w, …]:
        // diagonal, and the same for every slipping block up to its sign.
        let mut gain_w = [0.0; NO];
        let mut keep = [0.0; NO];
        for l in 0..NO {
            gain_w[l] = dt * e2 * self.lambda[l] * w_eig[l];
            keep[l] = 1.0 - dt * p.sigma_theta * self.lambda[l];
        }
        let k_gain = dt * p.gamma_stick;
        let k_keep = 1.0 - dt * p.gamma_stick * p.sigma_theta;

        // per block: the estimator's state χ̂, the estimated force (21), then the block's laws, which
        // use this sample's regressor (each block's parameters enter only its own force)
        let mut friction = 0.0;
        for i in 0..n_b {
            let d = s.slip_direction[i];
            if d != 0 && (d as f64) * v <= 0.0 {
                // velocity through zero: re-stick, keeping the estimated force
                s.slip_direction[i] = 0;
                match p.stick_regressor {
                    StickRegressor::DisplacementSinceStick => {
                        s.stick_offset_n[i] = s.block_force_n[i];
                        s.deflection_m[i] = 0.0;
                    }
                    StickRegressor::EstimatedDeflection => {
                        let k = s.stiffness_n_per_m[i];
                        s.stick_offset_n[i] = 0.0;
                        s.deflection_m[i] = if k > 0.0 { s.block_force_n[i] / k } else { 0.0 };
                    }
                }
            } else if d == 0 {
                s.deflection_m[i] += dx; // ω_stick = ∫ ẋ dt, from the measured displacement
            }
            // θ̂_{i,slip}ᵀ[1, w, …]: the slip force and, for a sticking block, its breakaway threshold
            let psi = &mut s.psi[i];
            let slip_force = dotn(psi, &w_eig);
            let f_i = if s.slip_direction[i] == 0 {
                let f_stick = s.stick_offset_n[i] + s.stiffness_n_per_m[i] * s.deflection_m[i];
                // breakaway when *loaded*: the force in the direction of motion exceeds the threshold.
                // (The literal |F̂_i| > threshold fires right after every re-stick: the static slip
                // model leaves F̂_i exactly at the threshold, which falls as |v| grows again.)
                if v != 0.0 && f_stick * v.signum() > slip_force {
                    s.slip_direction[i] = if v > 0.0 { 1 } else { -1 };
                    v.signum() * slip_force.max(0.0)
                } else {
                    f_stick
                }
            } else {
                // safeguard: an estimated slip force never pushes along the motion (a learned
                // polynomial may dip below zero on Ω; uncorrected, that runs the loop away)
                (s.slip_direction[i] as f64) * slip_force.max(0.0)
            };
            s.block_force_n[i] = f_i;
            friction += f_i;
            // law (30): the stick entry k̂_i (regressor ω_i while sticking), then the slip entries
            let d = s.slip_direction[i];
            let w_stick = if d == 0 { s.deflection_m[i] } else { 0.0 };
            s.stiffness_n_per_m[i] = k_keep * s.stiffness_n_per_m[i] + k_gain * w_stick * e2;
            let sign = d as f64;
            for l in 0..NO {
                psi[l] = keep[l] * psi[l] + sign * gain_w[l];
            }
        }

        // control law (20) with the robust term (25)
        let lambda = s.delta_n * p.eta_delta * tanh(self.robust_gain(m.t_s) * e2);
        let ff = s.mass_kg * (r.a_m_per_s2 + p.kappa * de1);
        let fb = p.kappa * e2 + e1;
        let u = ff + fb + friction + lambda;
        terms[0] = ff;
        terms[1] = fb;
        terms[2] = friction;
        terms[3] = lambda;

        // laws (29) and (31)
        s.mass_kg += dt * p.gamma_m * ((r.a_m_per_s2 + p.kappa * de1) * e2 - p.sigma_m * s.mass_kg);
        s.delta_n += dt * p.gamma_delta * (e2.abs() - p.sigma_delta * s.delta_n);
        u
    }
}

impl Controller for AdaptiveGms {
    type State = AdaptiveGmsState;

    fn initial_state(&self) -> AdaptiveGmsState {
        let p = &self.p;
        let mut theta = [0.0; MAX_ORDER];
        for (t, b) in theta.iter_mut().zip(&p.initial_beta).take(p.order) {
            *t = b / p.blocks as f64;
        }
        let mut state = AdaptiveGmsState {
            mass_kg: p.initial_mass_kg,
            delta_n: p.initial_delta_n,
            stiffness_n_per_m: p.initial_stiffness_n_per_m,
            psi: [[0.0; MAX_ORDER]; MAX_BLOCKS],
            deflection_m: [0.0; MAX_BLOCKS],
            stick_offset_n: [0.0; MAX_BLOCKS],
            slip_direction: [0; MAX_BLOCKS],
            block_force_n: [0.0; MAX_BLOCKS],
            x_prev_m: 0.0,
            started: false,
        };
        for i in 0..p.blocks {
            self.set_theta_slip(&mut state, i, &theta[..p.order]);
        }
        state
    }

    fn term_names(&self) -> &'static [&'static str] {
        &["feedforward", "feedback", "friction", "robust"]
    }

    fn step(&self, s: &mut AdaptiveGmsState, m: &Measurement, r: &Setpoint, dt: f64, terms: &mut [f64]) -> f64 {
        // The order is fixed at compile time in the body, so its vectors live in registers.
        match self.p.order {
            1 => self.step_order::<1>(s, m, r, dt, terms),
            2 => self.step_order::<2>(s, m, r, dt, terms),
            3 => self.step_order::<3>(s, m, r, dt, terms),
            4 => self.step_order::<4>(s, m, r, dt, terms),
            5 => self.step_order::<5>(s, m, r, dt, terms),
            6 => self.step_order::<6>(s, m, r, dt, terms),
            7 => self.step_order::<7>(s, m, r, dt, terms),
            8 => self.step_order::<8>(s, m, r, dt, terms),
            9 => self.step_order::<9>(s, m, r, dt, terms),
            _ => self.step_order::<MAX_ORDER>(s, m, r, dt, terms), // `new` allows 1..=10 only
        }
    }

    /// The estimates the laws use (N blocks, n coefficients; the rest of the arrays stays 0). Runs
    /// every sample, so without a branch per value: `0·v` is ±0 for a finite v and NaN for ±∞ or
    /// NaN, and one NaN makes the sum NaN.
    fn state_is_finite(&self, s: &AdaptiveGmsState) -> bool {
        let zero = |v: f64| 0.0 * v;
        let mut acc = zero(s.mass_kg) + zero(s.delta_n);
        for i in 0..self.p.blocks {
            acc += zero(s.stiffness_n_per_m[i]) + zero(s.deflection_m[i]) + zero(s.stick_offset_n[i]);
            acc += s.psi[i][..self.p.order].iter().map(|&v| zero(v)).sum::<f64>();
        }
        acc == 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> AdaptiveGmsParams {
        let mut gamma_slip = [[0.0; MAX_ORDER]; MAX_ORDER];
        for (j, row) in gamma_slip.iter_mut().enumerate().take(2) {
            row[j] = 10.0 * (j + 1) as f64;
        }
        let mut k0 = [0.0; MAX_BLOCKS];
        k0[0] = 2e4;
        k0[1] = 1e4;
        let mut b0 = [0.0; MAX_ORDER];
        b0[0] = 0.4;
        b0[1] = -20.0;
        AdaptiveGmsParams {
            blocks: 2,
            order: 2,
            kappa: 200.0,
            eta_delta: 2000.0,
            robust_a: 10.0,
            robust_b: 1.0,
            robust_gain_max: 1e3,
            gamma_m: 5.0,
            sigma_m: 0.1,
            gamma_delta: 3.0,
            sigma_delta: 0.5,
            sigma_theta: 1e-3,
            gamma_stick: 1e6,
            gamma_slip,
            speed_interval_m_per_s: (0.0, 5e-3),
            stick_regressor: StickRegressor::DisplacementSinceStick,
            initial_mass_kg: 0.9,
            initial_delta_n: 0.01,
            initial_stiffness_n_per_m: k0,
            initial_beta: b0,
        }
    }

    /// A NaN or an infinity in any estimate the laws use is caught; the unused tail is not read.
    #[test]
    fn state_is_finite_catches_each_estimate() {
        let c = AdaptiveGms::new(params()).unwrap();
        let s0 = c.initial_state();
        assert!(c.state_is_finite(&s0));
        let mut tail = s0;
        tail.psi[MAX_BLOCKS - 1][MAX_ORDER - 1] = f64::NAN;
        assert!(c.state_is_finite(&tail));
        let spoil: [fn(&mut AdaptiveGmsState, f64); 6] = [
            |s, v| s.mass_kg = v,
            |s, v| s.delta_n = v,
            |s, v| s.stiffness_n_per_m[1] = v,
            |s, v| s.psi[1][1] = v,
            |s, v| s.deflection_m[0] = v,
            |s, v| s.stick_offset_n[1] = v,
        ];
        for (k, f) in spoil.iter().enumerate() {
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                let mut s = s0;
                f(&mut s, bad);
                assert!(!c.state_is_finite(&s), "field {k} = {bad}");
            }
            let mut s = s0;
            f(&mut s, f64::MAX);
            assert!(c.state_is_finite(&s), "field {k} = MAX is finite");
        }
    }

    #[test]
    fn first_step_by_hand() {
        let c = AdaptiveGms::new(params()).unwrap();
        let mut s = c.initial_state();
        assert!((c.theta_slip(&s)[0][0] - 0.2).abs() < 1e-15); // β̂_1(0)/N
        let m = Measurement {
            t_s: 0.5,
            x_m: 1e-6,
            v_m_per_s: 1e-3,
            true_friction_n: f64::NAN,
        };
        let r = Setpoint {
            x_m: 3e-6,
            v_m_per_s: 2e-3,
            a_m_per_s2: 0.05,
        };
        let mut terms = [0.0; 4];
        let dt = 1e-4;
        let u = c.step(&mut s, &m, &r, dt, &mut terms);
        // every block sticks with zero deflection (the first sample has no displacement yet)
        let (e1, de1): (f64, f64) = (2e-6, 1e-3);
        let e2 = de1 + 200.0 * e1;
        let lam = 0.01 * 2000.0 * (10.5 * e2).tanh();
        let want = 0.9 * 0.05 + 200.0 * e2 + e1 + 0.9 * 200.0 * de1 + 0.0 + lam;
        assert!((u - want).abs() < 1e-13, "{u} vs {want}");
        assert_eq!(terms[2], 0.0);
        assert!((terms[3] - lam).abs() < 1e-15);
        // laws (29)–(31), forward Euler
        let m_want = 0.9 + dt * 5.0 * ((0.05 + 200.0 * de1) * e2 - 0.1 * 0.9);
        assert!((s.mass_kg - m_want).abs() < 1e-15);
        let d_want = 0.01 + dt * 3.0 * (e2.abs() - 0.5 * 0.01);
        assert!((s.delta_n - d_want).abs() < 1e-15);
        // sticking: slip parameters only leak, θ̂ += −dt Γ σ θ̂ (Γ diagonal here)
        assert!((c.theta_slip(&s)[0][1] - (-10.0 - dt * 20.0 * 1e-3 * -10.0)).abs() < 1e-12);
        // k̂ with zero deflection only leaks
        assert!((s.stiffness_n_per_m[0] - (2e4 - dt * 1e6 * 1e-3 * 2e4)).abs() < 1e-9);
    }

    #[test]
    fn estimator_breaks_away_on_its_own_threshold_and_resticks_at_reversal() {
        let mut p = params();
        p.gamma_stick = 1e-30;
        p.gamma_slip[0][0] = 1e-30;
        p.gamma_slip[1][1] = 1e-30;
        p.gamma_m = 1e-30;
        p.gamma_delta = 1e-30;
        p.sigma_theta = 0.0;
        let c = AdaptiveGms::new(p).unwrap();
        let mut s = c.initial_state();
        let mut terms = [0.0; 4];
        let r = Setpoint::default();
        let v = 1e-3;
        // threshold of each block: θ_1 + θ_2 |v| = 0.2 − 10·1e-3 = 0.19 N; block 0 (k̂ = 2e4) needs 9.5 µm
        let mut x = 0.0;
        let mut broke_at = None;
        for k in 0..200 {
            let m = Measurement {
                t_s: k as f64 * 1e-4,
                x_m: x,
                v_m_per_s: v,
                true_friction_n: 0.0,
            };
            c.step(&mut s, &m, &r, 1e-4, &mut terms);
            if broke_at.is_none() && s.slip_direction[0] == 1 {
                broke_at = Some(x);
            }
            x += v * 1e-4;
        }
        let xb = broke_at.unwrap();
        assert!(xb > 0.19 / 2e4 && xb < 0.19 / 2e4 + 2e-7, "breakaway at {xb}");
        assert_eq!(s.slip_direction[1], 1, "block 1 (needs 19 µm) broke away too by 20 µm");
        let f0 = s.block_force_n[0];
        assert!((f0 - 0.19).abs() < 1e-12, "slipping: F̂ = threshold");
        // reversal: re-stick with the force kept, then unload as a spring
        let m = Measurement {
            t_s: 0.1,
            x_m: x - 1e-7,
            v_m_per_s: -v,
            true_friction_n: 0.0,
        };
        c.step(&mut s, &m, &r, 1e-4, &mut terms);
        assert_eq!(s.slip_direction[0], 0);
        assert_eq!(s.stick_offset_n[0], f0, "re-sticks with the force it had");
        assert!(s.deflection_m[0].abs() < 1e-18);
        assert!((s.block_force_n[0] - f0).abs() < 1e-12, "continuous at the re-stick");
    }

    /// The whitened Γ of the Python front for n = 4 on Ω = [1.7e-5, 5.3e-3] m/s, γ = 1e3:
    /// `γ D G⁻¹ D` with G the Gram matrix of (w/v_ref)^j on 2001 points (eigenvalues ~1e4 … 1.3e20).
    fn whitened_gamma() -> [[f64; MAX_ORDER]; MAX_ORDER] {
        let (lo, vref) = (1.7e-5, 5.3e-3);
        let mut gram = [[0.0; MAX_ORDER]; MAX_ORDER];
        for k in 0..2001 {
            let w = lo / vref + (1.0 - lo / vref) * k as f64 / 2000.0;
            for (j, row) in gram.iter_mut().enumerate().take(4) {
                for (l, g) in row.iter_mut().enumerate().take(4) {
                    *g += w.powi((j + l) as i32) / 2001.0;
                }
            }
        }
        let inv = spd_inverse(&gram, 4).unwrap();
        let mut g = [[0.0; MAX_ORDER]; MAX_ORDER];
        for j in 0..4 {
            for l in 0..4 {
                g[j][l] = 1e3 * inv[j][l] / vref.powi((j + l) as i32);
            }
        }
        for j in 0..4 {
            for l in 0..j {
                let m = 0.5 * (g[j][l] + g[l][j]);
                g[j][l] = m;
                g[l][j] = m;
            }
        }
        g
    }

    /// `params` with n = 4, the whitened (full) Γ_slip and the paper's Ω.
    fn full_gamma_params() -> AdaptiveGmsParams {
        let mut p = params();
        p.order = 4;
        p.gamma_slip = whitened_gamma();
        p.speed_interval_m_per_s = (1.7e-5, 5.3e-3);
        p
    }

    #[test]
    fn eigen_decomposition_reconstructs_a_graded_matrix() {
        let g = whitened_gamma();
        let (q, lam) = symmetric_eigen(&g, 4);
        for i in 0..4 {
            for j in 0..4 {
                let qtq: f64 = (0..4).map(|k| q[k][i] * q[k][j]).sum();
                assert!(
                    (qtq - if i == j { 1.0 } else { 0.0 }).abs() < 1e-14,
                    "QᵀQ[{i}][{j}] = {qtq}"
                );
                let back: f64 = (0..4).map(|l| q[i][l] * lam[l] * q[j][l]).sum();
                let scale = (g[i][i] * g[j][j]).sqrt();
                assert!(
                    (back - g[i][j]).abs() < 1e-13 * scale,
                    "QΛQᵀ[{i}][{j}] = {back} vs {}",
                    g[i][j]
                );
            }
        }
        assert!(lam[..4].iter().all(|&l| l > 0.0));
    }

    #[test]
    fn slip_law_in_the_eigenbasis_is_the_law_as_written() {
        // θ̂_i(k+1) = θ̂_i + dt Γ (ω_i e₂ − σ θ̂_i) with a full Γ, for a slipping and a sticking block
        let mut p = full_gamma_params();
        p.sigma_theta = 1e-3 / 1.3e20;
        p.initial_beta[..4].copy_from_slice(&[0.9, -500.0, 1.3e5, -1.2e7]);
        let c = AdaptiveGms::new(p).unwrap();
        let mut s = c.initial_state();
        s.slip_direction[0] = 1; // block 0 slipping forwards, block 1 sticking
        let before = c.theta_slip(&s);
        let (v, dt) = (2e-3, 1e-4);
        let m = Measurement {
            t_s: 1.0,
            x_m: 0.0,
            v_m_per_s: v,
            true_friction_n: f64::NAN,
        };
        let r = Setpoint {
            x_m: 1e-7,
            v_m_per_s: 2.1e-3,
            a_m_per_s2: 0.0,
        };
        c.step(&mut s, &m, &r, dt, &mut [0.0; 4]);
        let e2 = (2.1e-3 - v) + 200.0 * 1e-7;
        let after = c.theta_slip(&s);
        for (i, sign) in [(0usize, 1.0), (1, 0.0)] {
            for j in 0..4 {
                let g: f64 = (0..4)
                    .map(|l| p.gamma_slip[j][l] * (sign * v.powi(l as i32) * e2 - p.sigma_theta * before[i][l]))
                    .sum();
                let want = before[i][j] + dt * g;
                assert!(
                    (after[i][j] - want).abs() < 1e-12 * want.abs().max(1.0),
                    "block {i}, θ_{j}: {} vs {want}",
                    after[i][j]
                );
            }
        }
    }

    /// The compensator of `full_gamma_params`, with a different θ̂ in each of its two blocks.
    fn full_gamma_with_two_thetas() -> (AdaptiveGms, AdaptiveGmsState, [[f64; 4]; 2]) {
        let c = AdaptiveGms::new(full_gamma_params()).unwrap();
        let mut s = c.initial_state();
        let thetas = [[0.5, -300.0, 1.1e5, -1.0e7], [0.4, -150.0, 0.2e5, -0.3e7]];
        for (i, th) in thetas.iter().enumerate() {
            c.set_theta_slip(&mut s, i, th);
        }
        (c, s, thetas)
    }

    #[test]
    fn betas_are_the_block_sums_of_theta() {
        let (c, s, thetas) = full_gamma_with_two_thetas();
        let betas = c.betas(&s);
        for j in 0..4 {
            let want = thetas[0][j] + thetas[1][j];
            assert!(
                (betas[j] - want).abs() < 1e-12 * want.abs(),
                "β_{j}: {} vs {want}",
                betas[j]
            );
            assert_eq!(c.beta(&s, j), betas[j]);
        }
        assert!(betas[4..].iter().all(|&b| b == 0.0));
    }

    /// Eq. (32) without Δ̃, written out with Γ_slip⁻¹ in the original coordinates.
    #[test]
    fn lyapunov_is_eq_32_with_the_inverse_gains() {
        let (c, mut s, thetas) = full_gamma_with_two_thetas();
        let p = *c.params();
        s.mass_kg = 1.3;
        s.stiffness_n_per_m[..2].copy_from_slice(&[2e4 + 10.0, 2e4 - 10.0]);
        let mut truth = AdaptiveTruth {
            mass_kg: 1.0,
            stiffness_n_per_m: [0.0; MAX_BLOCKS],
            theta_slip: [[0.0; MAX_ORDER]; MAX_BLOCKS],
        };
        truth.stiffness_n_per_m[..2].copy_from_slice(&[2e4, 2e4]);
        truth.theta_slip[0][..4].copy_from_slice(&[0.45, -250.0, 1.0e5, -0.9e7]);
        truth.theta_slip[1][..4].copy_from_slice(&[0.35, -120.0, 0.3e5, -0.2e7]);
        let (e1, e2) = (3e-6, -2e-4);
        let inv = spd_inverse(&p.gamma_slip, 4).unwrap();
        let mut want = 0.5 * e1 * e1 + 0.5 * truth.mass_kg * e2 * e2 + 0.5 * (1.3 - 1.0) * (1.3 - 1.0) / p.gamma_m;
        let mut slip = 0.0;
        for i in 0..2 {
            let kt = s.stiffness_n_per_m[i] - truth.stiffness_n_per_m[i];
            want += 0.5 * kt * kt / p.gamma_stick;
            let d: [f64; 4] = core::array::from_fn(|j| thetas[i][j] - truth.theta_slip[i][j]);
            slip += 0.5
                * (0..4)
                    .map(|j| (0..4).map(|l| d[j] * inv[j][l] * d[l]).sum::<f64>())
                    .sum::<f64>();
        }
        want += slip;
        let got = c.lyapunov_without_delta(&truth).eval(&s, e1, e2);
        // Γ_slip spans ~17 decades; its explicit inverse is good to about 1e-9 of the slip term here
        assert!((got - want).abs() < 1e-8 * slip, "{got} vs {want}");
        assert!(slip > 1e-3 * want, "the slip term is tested: {slip} of {want}");
    }

    #[test]
    #[allow(clippy::type_complexity)]
    fn rejects_bad_gains() {
        let ok = params();
        let cases: [(&str, fn(&mut AdaptiveGmsParams)); 9] = [
            ("eta_delta", |p| p.eta_delta = 1.0),
            ("kappa", |p| p.kappa = f64::NAN),
            ("gamma_m", |p| p.gamma_m = -1.0),
            ("blocks", |p| p.blocks = 0),
            ("order", |p| p.order = 0),
            ("speed_interval_m_per_s.hi", |p| p.speed_interval_m_per_s = (1e-3, 1e-3)),
            ("gamma_slip", |p| p.gamma_slip[0][1] = 5.0),
            ("gamma_slip", |p| p.gamma_slip[1][1] = -1.0),
            ("sigma_delta", |p| p.sigma_delta = -1.0),
        ];
        for (field, f) in cases {
            let mut p = ok;
            f(&mut p);
            assert_eq!(AdaptiveGms::new(p).unwrap_err().field, field);
        }
    }
}

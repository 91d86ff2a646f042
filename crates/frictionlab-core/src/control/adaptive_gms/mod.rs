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
//! * σ-modified laws (29)–(31), integrated by forward Euler at the sample period, each estimate
//!   then projected onto a known set (m̂ in a range, Δ̂ and k̂_i below bounds, each block's θ̂_slip in
//!   a ball of Γ_slip⁻¹; [`AdaptiveGmsParams::mass_range_kg`]).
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

/// `$body` with `$n` a `const usize` equal to the polynomial order `$order` (1 to
/// [`MAX_ORDER`](crate::control::MAX_ORDER), which [`AdaptiveGms::new`] allows; anything else is
/// taken as `MAX_ORDER`): for code that keeps its vectors of the order's length in registers, as
/// the law, its read-outs and the simulation's record of them do.
#[macro_export]
macro_rules! with_order {
    ($order:expr, $n:ident => $body:expr) => {
        match $order {
            1 => {
                const $n: usize = 1;
                $body
            }
            2 => {
                const $n: usize = 2;
                $body
            }
            3 => {
                const $n: usize = 3;
                $body
            }
            4 => {
                const $n: usize = 4;
                $body
            }
            5 => {
                const $n: usize = 5;
                $body
            }
            6 => {
                const $n: usize = 6;
                $body
            }
            7 => {
                const $n: usize = 7;
                $body
            }
            8 => {
                const $n: usize = 8;
                $body
            }
            9 => {
                const $n: usize = 9;
                $body
            }
            _ => {
                const $n: usize = $crate::control::MAX_ORDER;
                $body
            }
        }
    };
}

mod design;
pub(crate) mod law;
mod linalg;
mod params;
#[cfg(test)]
mod tests;

pub use design::{AdaptiveGmsDesign, DesignField, GammaShape, DESIGN_FIELDS};
pub use law::AdaptiveGmsF32;
pub use params::{AdaptiveGmsParams, StickRegressor, MAX_BLOCKS, MAX_ORDER};

use law::Law;

use crate::error::ParamError;

/// The estimates and the estimator's block states, in the law's float type (`f64`:
/// [`AdaptiveGmsState`]; `f32`: the state of [`AdaptiveGmsF32`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveGmsStateOf<T> {
    pub mass_kg: T,
    pub delta_n: T,
    /// θ̂_{i,stick} = k̂_i.
    pub stiffness_n_per_m: [T; MAX_BLOCKS],
    /// θ̂_{i,slip} in the eigenbasis of Γ_slip, `ψ_i = Qᵀ θ̂_{i,slip}` (row i = block): the laws are
    /// then diagonal. Read and write θ̂ with [`AdaptiveGms::theta_slip`] and
    /// [`AdaptiveGms::set_theta_slip`].
    psi: [[T; MAX_ORDER]; MAX_BLOCKS],
    /// ω_i, the stick regressor of each sticking block \[m\] (see [`StickRegressor`]).
    pub deflection_m: [T; MAX_BLOCKS],
    /// c_i, the constant part of each sticking block's estimated force \[N\].
    pub stick_offset_n: [T; MAX_BLOCKS],
    /// χ̂_i: 0 sticking, ±1 slipping in that direction.
    pub slip_direction: [i8; MAX_BLOCKS],
    /// F̂_i at the last sample \[N\].
    pub block_force_n: [T; MAX_BLOCKS],
    x_prev_m: T,
    /// the low-passed velocity of the noise mend ([`AdaptiveGmsParams::velocity_filter_rad_per_s`])
    v_filtered: T,
    started: bool,
    /// The adaptation laws of the last sample, not yet applied ([`Controller::step_deferred`]):
    /// their dt, e₂, `ẍ_d + κ ė₁` and `dt e₂ Λ Qᵀ[1, w, …]`.
    pending: Option<PendingUpdate<T>>,
}

/// What the laws (29)–(31) of one sample read that the next sample's estimator changes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct PendingUpdate<T> {
    pub(super) dt: T,
    pub(super) e2: T,
    pub(super) accel: T,
    pub(super) gain_w: [T; MAX_ORDER],
}

/// The compensator's state in double precision.
pub type AdaptiveGmsState = AdaptiveGmsStateOf<f64>;

impl<T> AdaptiveGmsStateOf<T> {
    /// Each block's θ̂_{i,slip} in Γ_slip's eigenbasis (row i = block): ψ_i = Qᵀ θ̂_{i,slip}.
    pub fn slip_coordinates(&self) -> &[[T; MAX_ORDER]; MAX_BLOCKS] {
        &self.psi
    }
}

/// The compensator (immutable parameters).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveGms {
    p: AdaptiveGmsParams,
    /// What one sample reads, Γ_slip's eigen-decomposition among it.
    law: Law<f64>,
}

impl AdaptiveGms {
    /// Validates the parameters ([`AdaptiveGmsParams::validate`]), puts Γ_slip in its eigenbasis
    /// and checks that the initial θ̂_slip (β̂(0)/N per block) lies in its known set.
    pub fn new(p: AdaptiveGmsParams) -> Result<Self, ParamError> {
        p.validate()?;
        let (q, lambda) = linalg::symmetric_eigen(&p.gamma_theta_slip, p.order);
        let c = Self {
            p,
            law: Law::new(&p, &q, &lambda),
        };
        if c.law.slip_norm_squared(&c.initial_psi()) > p.theta_slip_radius * p.theta_slip_radius {
            return Err(ParamError::new(
                "initial_beta",
                p.initial_beta[0],
                "puts each block's slip parameters beta/N outside the known set (theta_slip_radius)",
            ));
        }
        Ok(c)
    }

    /// Each block's initial slip parameters, β̂(0)/N, in Γ_slip's eigenbasis.
    pub(super) fn initial_psi(&self) -> [f64; MAX_ORDER] {
        let p = &self.p;
        let mut theta = [0.0; MAX_ORDER];
        for (t, b) in theta.iter_mut().zip(&p.initial_beta).take(p.order) {
            *t = b / p.blocks as f64;
        }
        self.eigen_coordinates(&theta[..p.order])
    }

    /// Checks that estimates (a previous run's, say) are finite and lie in the known set the laws
    /// project onto; names the first that does not.
    pub fn check_estimates(&self, s: &AdaptiveGmsState) -> Result<(), ParamError> {
        let p = &self.p;
        if !self.law.state_is_finite(s) {
            return Err(ParamError::new("estimates", f64::NAN, "must all be finite numbers"));
        }
        if !(p.mass_range_kg.0..=p.mass_range_kg.1).contains(&s.mass_kg) {
            return Err(ParamError::new("mass_kg", s.mass_kg, "must lie in mass_range_kg"));
        }
        if !(0.0..=p.delta_max_n).contains(&s.delta_n) {
            return Err(ParamError::new("delta_n", s.delta_n, "must lie in [0, delta_max_n]"));
        }
        for i in 0..p.blocks {
            let k = s.stiffness_n_per_m[i];
            if !(0.0..=p.stiffness_max_n_per_m).contains(&k) {
                return Err(ParamError::at(
                    "stiffness_n_per_m",
                    i,
                    k,
                    "must lie in [0, stiffness_max_n_per_m]",
                ));
            }
            let r2 = self.law.slip_norm_squared(&s.psi[i]);
            if r2 > p.theta_slip_radius * p.theta_slip_radius * (1.0 + 1e-12) {
                return Err(ParamError::at(
                    "theta_slip",
                    i,
                    crate::math::sqrt(r2),
                    "(its norm in Gamma_slip^-1) exceeds theta_slip_radius",
                ));
            }
        }
        Ok(())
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
                *oj = (0..n).map(|l| self.law.q[j][l] * psi[l]).sum();
            }
        }
        out
    }

    /// Sets θ̂_{i,slip} of block `i` (its first n entries; entries beyond are ignored).
    pub fn set_theta_slip(&self, s: &mut AdaptiveGmsState, i: usize, theta: &[f64]) {
        s.psi[i] = self.eigen_coordinates(theta);
    }

    /// `Qᵀθ` for one block's slip parameters (the first n entries of `theta`): θ in Γ_slip's
    /// eigenbasis, the coordinates the laws run in ([`AdaptiveGmsState::slip_coordinates`]).
    pub fn eigen_coordinates(&self, theta: &[f64]) -> [f64; MAX_ORDER] {
        let n = self.p.order.min(theta.len());
        let mut psi = [0.0; MAX_ORDER];
        for (l, p) in psi.iter_mut().enumerate().take(self.p.order) {
            *p = (0..n).map(|j| self.law.q[j][l] * theta[j]).sum();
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
        let mut out = [0.0; MAX_ORDER];
        crate::with_order!(self.p.order, N => out[..N].copy_from_slice(&self.betas_of_order::<N>(s)));
        out
    }

    /// [`Self::betas`] as an array of the order, `N` = n (for a caller that dispatches on n,
    /// [`with_order!`](crate::with_order)): `β̂ = Q Σ_i ψ_i`.
    #[inline(always)]
    pub fn betas_of_order<const N: usize>(&self, s: &AdaptiveGmsState) -> [f64; N] {
        let mut psi_sum = [0.0; N];
        for (l, ps) in psi_sum.iter_mut().enumerate() {
            *ps = s.psi[..self.p.blocks].iter().map(|psi| psi[l]).sum::<f64>();
        }
        let mut out = [0.0; N];
        for (j, o) in out.iter_mut().enumerate() {
            *o = (0..N).map(|l| self.law.q[j][l] * psi_sum[l]).sum();
        }
        out
    }

    /// Γ_slip's eigenvalues λ_l (the first n; Γ_slip = Q diag(λ) Qᵀ).
    pub fn gain_eigenvalues(&self) -> &[f64; MAX_ORDER] {
        &self.law.lambda
    }

    /// [`Self::slip_powers`] as an array of the order, `N` = n (for a caller that dispatches on n).
    #[inline(always)]
    pub fn slip_powers_of_order<const N: usize>(&self, v: f64) -> [f64; N] {
        self.law.powers(v)
    }

    /// `[1, w, …, w^(n−1)]` (then zeros) with `w = |v|` saturated to Ω: the slip regressor up to its sign.
    pub fn slip_powers(&self, v: f64) -> [f64; MAX_ORDER] {
        let mut p: [f64; MAX_ORDER] = self.law.powers(v);
        p[self.p.order..].fill(0.0);
        p
    }

    /// The robust gain g(t) = min(a + b t, g_max).
    #[inline]
    pub fn robust_gain(&self, t: f64) -> f64 {
        self.law.robust_gain(t)
    }

    /// The robust gain the law uses at time `t` with estimates `s`, sampled every `sample_s`: g(t),
    /// capped so that the loop's velocity-feedback gain near e₂ = 0 stays within the sampled loop's
    /// stability limit.
    ///
    /// Near e₂ = 0 the robust term `λ = Δ̂ η_Δ tanh(g e₂)` is a velocity feedback of gain `Δ̂ η_Δ g`,
    /// on top of the feedback's own `κ (1 + m̂)` (eq. 20: `κ e₂ + m̂ κ ė₁`). A velocity feedback K on a
    /// mass m sampled every T_s through a zero-order hold and d samples of delay has the
    /// characteristic polynomial `z^d (z − 1) + K T_s/m`, stable only while
    /// `K T_s/m < 2 sin(π/(2(2d + 1)))`: 2 without delay, 1 with one sample, 0.618 with two. The
    /// adaptive law drives Δ̂ up with |e₂| (eq. 31) and g(t) grows with time, so without a cap the
    /// slope crosses that limit (with a quantised, differenced velocity within a second; with exact
    /// sensing after minutes) and the loop runs away. The cap keeps
    /// `κ (1 + m̂) + Δ̂ η_Δ g ≤ ρ m / T_s` ([`AdaptiveGmsParams::robust_slope_ratio`]); the term's
    /// bound Δ̂ η_Δ, which the robustness argument of eq. (41) rests on, is unchanged.
    ///
    /// The limit scales with the *true* mass, which the compensator does not know. It takes
    /// `m = min(m̂, m̂(0))`: the estimate, but never above the mass it was given. Under a quantised,
    /// differenced velocity the mass law's gradient `(ẍ_d + κ ė₁) e₂` has a positive bias (κ times
    /// the squared velocity noise), m̂ drifts up, and a cap scaled by m̂ would loosen with it until the
    /// loop ran away (measured: m̂ 1.0 → 1.49 kg over 1085 s before a blow-up, 10 nm encoder).
    #[inline]
    pub fn robust_gain_at(&self, t: f64, s: &AdaptiveGmsState, sample_s: f64) -> f64 {
        self.law.robust_gain_at(t, s, sample_s)
    }

    /// The regressor ω̂ for the given state and velocity: stick entries (N) then slip entries (N·n),
    /// as in eq. (21).
    pub fn regressor(&self, s: &AdaptiveGmsState, v: f64, out_stick: &mut [f64], out_slip: &mut [[f64; MAX_ORDER]]) {
        let p: [f64; MAX_ORDER] = self.law.powers(v);
        for i in 0..self.p.blocks {
            let d = s.slip_direction[i];
            out_stick[i] = if d == 0 { s.deflection_m[i] } else { 0.0 };
            for j in 0..self.p.order {
                out_slip[i][j] = if d == 0 { 0.0 } else { d as f64 * p[j] };
            }
        }
    }
}

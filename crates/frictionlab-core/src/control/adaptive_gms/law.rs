//! One sample of the compensator: the estimator's block states, the friction estimate (21), the
//! control law (20) with the robust term (25), and the σ-modified laws (29)–(31), each estimate
//! projected onto its known set.
//!
//! Written once over [`Real`], so the same law runs in `f64` ([`AdaptiveGms`], what the simulation
//! and a double-precision drive run) and in `f32` ([`AdaptiveGmsF32`], for a drive whose FPU is
//! single precision). The design, Γ_slip's eigen-decomposition and the validation stay in `f64`,
//! once, at construction; only the per-sample arithmetic changes type.

use super::{AdaptiveGms, AdaptiveGmsParams, AdaptiveGmsStateOf, PendingUpdate, StickRegressor, MAX_BLOCKS, MAX_ORDER};
use crate::control::{Controller, Measurement, Setpoint};
use crate::error::ParamError;
use crate::math::Real;

/// Everything one sample of the law reads, in the law's float type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Law<T> {
    pub(super) blocks: usize,
    pub(super) order: usize,
    kappa: T,
    eta_delta: T,
    robust_a: T,
    robust_b: T,
    robust_gain_max: T,
    robust_slope_ratio: T,
    gamma_m: T,
    sigma_m: T,
    gamma_delta: T,
    sigma_delta: T,
    sigma_theta: T,
    gamma_theta_stick: T,
    speed_lo: T,
    speed_hi: T,
    stick_regressor: StickRegressor,
    initial_mass_kg: T,
    mass_lo: T,
    mass_hi: T,
    delta_max: T,
    stiffness_max: T,
    theta_slip_radius: T,
    u_max: T,
    /// the measured velocity's low-pass bandwidth (0: none)
    velocity_filter: T,
    /// Γ_slip = Q Λ Qᵀ: `q[j][l]` is component j of eigenvector l, `lambda[l]` its eigenvalue.
    pub(super) q: [[T; MAX_ORDER]; MAX_ORDER],
    pub(super) lambda: [T; MAX_ORDER],
    /// `1/λ_l`: `θᵀ Γ_slip⁻¹ θ = Σ ψ_l²/λ_l`, the norm of the slip parameters' known set.
    pub(super) inv_lambda: [T; MAX_ORDER],
}

impl<T: Real> Law<T> {
    pub(super) fn new(p: &AdaptiveGmsParams, q: &[[f64; MAX_ORDER]; MAX_ORDER], lambda: &[f64; MAX_ORDER]) -> Self {
        let c = T::of;
        let mut inv_lambda = [T::ZERO; MAX_ORDER];
        for (il, &l) in inv_lambda.iter_mut().zip(lambda).take(p.order) {
            *il = c(1.0 / l);
        }
        Self {
            blocks: p.blocks,
            order: p.order,
            kappa: c(p.kappa),
            eta_delta: c(p.eta_delta),
            robust_a: c(p.robust_a),
            robust_b: c(p.robust_b),
            robust_gain_max: c(p.robust_gain_max),
            velocity_filter: c(p.velocity_filter_rad_per_s),
            robust_slope_ratio: c(p.robust_slope_ratio),
            gamma_m: c(p.gamma_m),
            sigma_m: c(p.sigma_m),
            gamma_delta: c(p.gamma_delta),
            sigma_delta: c(p.sigma_delta),
            sigma_theta: c(p.sigma_theta),
            gamma_theta_stick: c(p.gamma_theta_stick),
            speed_lo: c(p.speed_interval_m_per_s.0),
            speed_hi: c(p.speed_interval_m_per_s.1),
            stick_regressor: p.stick_regressor,
            initial_mass_kg: c(p.initial_mass_kg),
            mass_lo: c(p.mass_range_kg.0),
            mass_hi: c(p.mass_range_kg.1),
            delta_max: c(p.delta_max_n),
            stiffness_max: c(p.stiffness_max_n_per_m),
            theta_slip_radius: c(p.theta_slip_radius),
            u_max: c(p.u_max_n),
            q: q.map(|row| row.map(c)),
            lambda: lambda.map(c),
            inv_lambda,
        }
    }

    /// The state at the start of a run: the initial estimates, every block sticking undeflected;
    /// each block's slip parameters are β̂(0)/N, in Γ_slip's eigenbasis (`psi0`, from the f64 design).
    pub(super) fn initial_state(&self, p: &AdaptiveGmsParams, psi0: &[f64; MAX_ORDER]) -> AdaptiveGmsStateOf<T> {
        let mut psi = [[T::ZERO; MAX_ORDER]; MAX_BLOCKS];
        for row in psi.iter_mut().take(self.blocks) {
            *row = psi0.map(T::of);
        }
        AdaptiveGmsStateOf {
            mass_kg: T::of(p.initial_mass_kg),
            delta_n: T::of(p.initial_delta_n),
            stiffness_n_per_m: p.initial_stiffness_n_per_m.map(T::of),
            psi,
            deflection_m: [T::ZERO; MAX_BLOCKS],
            stick_offset_n: [T::ZERO; MAX_BLOCKS],
            slip_direction: [0; MAX_BLOCKS],
            block_force_n: [T::ZERO; MAX_BLOCKS],
            x_prev_m: T::ZERO,
            v_filtered: T::ZERO,
            started: false,
            pending: None,
        }
    }

    /// `[1, w, …, w^(N−1)]` with `w = |v|` saturated to Ω; the first n are the slip regressor's.
    #[inline(always)]
    pub(super) fn powers<const N: usize>(&self, v: T) -> [T; N] {
        let w = v.abs().max(self.speed_lo).min(self.speed_hi);
        let mut out = [T::ONE; N];
        for j in 1..N {
            out[j] = out[j - 1] * w;
        }
        out
    }

    /// The robust gain g(t) = min(a + b t, g_max).
    #[inline(always)]
    pub(super) fn robust_gain(&self, t: T) -> T {
        (self.robust_a + self.robust_b * t).min(self.robust_gain_max)
    }

    /// See [`AdaptiveGms::robust_gain_at`].
    #[inline(always)]
    pub(super) fn robust_gain_at(&self, t: T, s: &AdaptiveGmsStateOf<T>, sample_s: T) -> T {
        let g = self.robust_gain(t);
        let amplitude = s.delta_n * self.eta_delta;
        if !(amplitude > T::ZERO) || self.robust_slope_ratio == T::INFINITY {
            return g;
        }
        let m = s.mass_kg.min(self.initial_mass_kg).max(T::ZERO);
        let budget =
            (self.robust_slope_ratio * m / sample_s - self.kappa * (T::ONE + s.mass_kg.max(T::ZERO))).max(T::ZERO);
        g.min(budget / amplitude)
    }

    /// `θᵀ Γ_slip⁻¹ θ` for one block's slip parameters in Γ_slip's eigenbasis, `ψ = Qᵀθ`.
    #[inline(always)]
    pub(super) fn slip_norm_squared(&self, psi: &[T; MAX_ORDER]) -> T {
        let mut acc = T::ZERO;
        for l in 0..self.order {
            acc += psi[l] * psi[l] * self.inv_lambda[l];
        }
        acc
    }

    /// Dispatches on the polynomial order: it is fixed at compile time in the body, so its vectors
    /// live in registers. `defer`: leave the adaptation laws pending ([`Controller::step_deferred`]).
    /// Everything in `T`: the `f64` interface converts at the boundary ([`Sample::of`]), the
    /// single-precision one hands `f32`s straight in (`control::single`).
    ///
    /// `W`: also return a *witness* of the estimates' finiteness, the sum of every estimate this
    /// step wrote (the slip parameters through each block's `θᵀΓ⁻¹θ`, which the projection computes
    /// anyway), so that a C entry point need not read the whole state again ([`Self::witness_holds`]);
    /// `T::ZERO` without it, and the arithmetic of the force the same either way.
    #[inline(always)]
    pub(crate) fn step<const W: bool>(
        &self,
        s: &mut AdaptiveGmsStateOf<T>,
        q: &Sample<T>,
        terms: &mut [T; 4],
        defer: bool,
    ) -> (T, T) {
        crate::with_order!(self.order, NO => self.step_order::<NO, W>(s, q, terms, defer))
    }

    /// [`Self::step`] through the `f64` interface: the sample converted in, the force and the terms
    /// converted out.
    #[inline(always)]
    pub(super) fn step_f64(
        &self,
        s: &mut AdaptiveGmsStateOf<T>,
        m: &Measurement,
        r: &Setpoint,
        dt: f64,
        terms: &mut [f64],
        defer: bool,
    ) -> f64 {
        let mut t = [T::ZERO; 4];
        let (u, _) = self.step::<false>(s, &Sample::of(m, r, dt), &mut t, defer);
        for (o, v) in terms.iter_mut().zip(t) {
            *o = v.to_f64();
        }
        u.to_f64()
    }

    /// Whether the estimates are finite after a step that returned `witness` (its `W` form): a finite
    /// witness proves every estimate the step wrote finite (a sum with a NaN or infinite term never
    /// is), the others unchanged since the step before; a non-finite one is settled value by value.
    /// Holds for a state every step of which was checked so from a finite start (a C instance's).
    #[inline(always)]
    pub(crate) fn witness_holds(&self, s: &AdaptiveGmsStateOf<T>, witness: T) -> bool {
        witness.is_finite() || self.each_is_finite(s)
    }

    /// Applies the adaptation laws left pending by a deferred step, if any.
    #[inline(always)]
    pub(super) fn finish(&self, s: &mut AdaptiveGmsStateOf<T>) {
        if let Some(p) = s.pending.take() {
            crate::with_order!(self.order, NO => {
                self.adapt::<NO, false>(s, &p);
            })
        }
    }

    /// One sample of the compensator for polynomial order `NO` (= `self.order`).
    #[inline(always)]
    fn step_order<const NO: usize, const W: bool>(
        &self,
        s: &mut AdaptiveGmsStateOf<T>,
        q: &Sample<T>,
        terms: &mut [T; 4],
        defer: bool,
    ) -> (T, T) {
        let mut witness = T::ZERO;
        // the last sample's laws first, if a deferred step left them
        if let Some(p) = s.pending.take() {
            witness += self.adapt::<NO, W>(s, &p);
        }
        // (`blocks ≤ MAX_BLOCKS` holds by construction; saying so spares the arrays' bounds checks)
        let n_b = self.blocks.min(MAX_BLOCKS);
        let (dt, mut v, x) = (q.dt, q.v_m_per_s, q.x_m);
        if self.velocity_filter > T::ZERO {
            // the noise mend: every reader of the velocity below reads it low-passed (backward Euler:
            // rational, so the single-precision step stays in single precision)
            let wt = self.velocity_filter * dt;
            let gain = wt / (T::ONE + wt);
            s.v_filtered = if s.started { s.v_filtered + gain * (v - s.v_filtered) } else { v };
            v = s.v_filtered;
        }
        if !s.started {
            s.x_prev_m = x;
            s.started = true;
        }
        let dx = x - s.x_prev_m;
        s.x_prev_m = x;
        let pw: [T; NO] = self.powers(v);
        // Qᵀ[1, w, …]: the regressor in Γ's eigenbasis, shared by every block up to its sign
        let mut w_eig = [T::ZERO; NO];
        for (j, &pj) in pw.iter().enumerate() {
            for (ul, &qjl) in w_eig.iter_mut().zip(&self.q[j][..NO]) {
                *ul += qjl * pj;
            }
        }
        let dotn = |a: &[T; MAX_ORDER], b: &[T; NO]| -> T {
            let mut acc = T::ZERO;
            for j in 0..NO {
                acc += a[j] * b[j];
            }
            acc
        };

        // errors (18)-(19); the laws below need only these and the regressor
        let e1 = q.x_ref_m - x;
        let de1 = q.v_ref_m_per_s - v;
        let e2 = de1 + self.kappa * e1;
        // σ-modified law (30) for the slip parameters, forward Euler over one sample:
        // θ̂_i += dt Γ (ω_i e₂ − σ_θ θ̂_i) is, in Γ's eigenbasis, ψ_i ← (1 − dt σ_θ Λ) ψ_i ± dt e₂ Λ Qᵀ[1, w, …]:
        // diagonal, and the same for every slipping block up to its sign.
        let mut gain_w = [T::ZERO; MAX_ORDER];
        for l in 0..NO {
            gain_w[l] = dt * e2 * self.lambda[l] * w_eig[l];
        }

        // per block: the estimator's state χ̂ and the estimated force (21)
        let mut friction = T::ZERO;
        for i in 0..n_b {
            let d = s.slip_direction[i];
            if d != 0 && T::of_i8(d) * v <= T::ZERO {
                // velocity through zero: re-stick, keeping the estimated force
                s.slip_direction[i] = 0;
                match self.stick_regressor {
                    StickRegressor::DisplacementSinceStick => {
                        s.stick_offset_n[i] = s.block_force_n[i];
                        s.deflection_m[i] = T::ZERO;
                    }
                    StickRegressor::EstimatedDeflection => {
                        let k = s.stiffness_n_per_m[i];
                        s.stick_offset_n[i] = T::ZERO;
                        s.deflection_m[i] = if k > T::ZERO { s.block_force_n[i] / k } else { T::ZERO };
                    }
                }
            } else if d == 0 {
                s.deflection_m[i] += dx; // ω_stick = ∫ ẋ dt, from the measured displacement
            }
            if W {
                // what the estimator writes; its forces are the force's terms, checked with it
                witness += s.deflection_m[i] + s.stick_offset_n[i];
            }
            // θ̂_{i,slip}ᵀ[1, w, …]: the slip force and, for a sticking block, its breakaway threshold
            let slip_force = dotn(&s.psi[i], &w_eig);
            let f_i = if s.slip_direction[i] == 0 {
                let f_stick = s.stick_offset_n[i] + s.stiffness_n_per_m[i] * s.deflection_m[i];
                // breakaway when *loaded*: the force in the direction of motion exceeds the threshold.
                // (The literal |F̂_i| > threshold fires right after every re-stick: the static slip
                // model leaves F̂_i exactly at the threshold, which falls as |v| grows again.)
                if v != T::ZERO && f_stick * v.signum() > slip_force {
                    s.slip_direction[i] = if v > T::ZERO { 1 } else { -1 };
                    v.signum() * slip_force.max(T::ZERO)
                } else {
                    f_stick
                }
            } else {
                // safeguard: an estimated slip force never pushes along the motion (a learned
                // polynomial may dip below zero on Ω; uncorrected, that runs the loop away)
                T::of_i8(s.slip_direction[i]) * slip_force.max(T::ZERO)
            };
            s.block_force_n[i] = f_i;
            friction += f_i;
        }

        // control law (20) with the robust term (25)
        let lambda = s.delta_n * self.eta_delta * (self.robust_gain_at(q.t_s, s, dt) * e2).tanh();
        let ff = s.mass_kg * (q.a_ref_m_per_s2 + self.kappa * de1);
        let fb = self.kappa * e2 + e1;
        let u = ff + fb + friction + lambda;
        *terms = [ff, fb, friction, lambda];

        if !(u.abs() <= self.u_max) {
            // the actuator clips this command: the error it leaves is the missing force's, not the
            // estimates', and learning from it winds them up; the laws pause (a NaN u falls through
            // to the laws and is caught as non-finite)
            if u.is_finite() {
                return (u, witness);
            }
        }
        let pending = PendingUpdate {
            dt,
            e2,
            accel: q.a_ref_m_per_s2 + self.kappa * de1,
            gain_w,
        };
        if defer {
            s.pending = Some(pending);
        } else {
            witness += self.adapt::<NO, W>(s, &pending);
        }
        (u, witness)
    }

    /// The adaptation laws (29)–(31) of one sample, from what that sample's step left in `p`; with
    /// `W`, the sum of what they wrote (each block's `θᵀΓ⁻¹θ` before the projection standing for its
    /// slip parameters: finite exactly when they are, barring an overflow), else `T::ZERO`.
    #[inline(always)]
    fn adapt<const NO: usize, const W: bool>(&self, s: &mut AdaptiveGmsStateOf<T>, p: &PendingUpdate<T>) -> T {
        let mut witness = T::ZERO;
        let (n_b, dt, e2, gain_w) = (self.blocks.min(MAX_BLOCKS), p.dt, p.e2, &p.gain_w);
        let mut keep = [T::ZERO; NO];
        for l in 0..NO {
            keep[l] = T::ONE - dt * self.sigma_theta * self.lambda[l];
        }
        let k_gain = dt * self.gamma_theta_stick;
        let k_keep = T::ONE - dt * self.gamma_theta_stick * self.sigma_theta;
        let radius2 = self.theta_slip_radius * self.theta_slip_radius;
        // law (30), block by block on this sample's regressor (each block's parameters enter only its
        // own force): the stick entry k̂_i (regressor ω_i while sticking), then the slip entries
        for i in 0..n_b {
            let d = s.slip_direction[i];
            let w_stick = if d == 0 { s.deflection_m[i] } else { T::ZERO };
            s.stiffness_n_per_m[i] = k_keep * s.stiffness_n_per_m[i] + k_gain * w_stick * e2;
            s.stiffness_n_per_m[i] = s.stiffness_n_per_m[i].clamp(T::ZERO, self.stiffness_max);
            let sign = T::of_i8(d);
            let psi = &mut s.psi[i];
            let mut norm2 = T::ZERO;
            for l in 0..NO {
                psi[l] = keep[l] * psi[l] + sign * gain_w[l];
                norm2 += psi[l] * psi[l] * self.inv_lambda[l];
            }
            if W {
                witness += norm2 + s.stiffness_n_per_m[i];
            }
            // projection onto the ball θᵀΓ⁻¹θ ≤ r² in Γ⁻¹'s own metric: a radial scaling
            if norm2 > radius2 {
                let scale = self.theta_slip_radius / norm2.sqrt();
                for l in 0..NO {
                    psi[l] = psi[l] * scale;
                }
            }
        }
        // laws (29) and (31), each projected onto its interval (for a scalar, clamping is the projection)
        let m_next = s.mass_kg + dt * self.gamma_m * (p.accel * e2 - self.sigma_m * s.mass_kg);
        s.mass_kg = m_next.clamp(self.mass_lo, self.mass_hi);
        let delta_next = s.delta_n + dt * self.gamma_delta * (e2.abs() - self.sigma_delta * s.delta_n);
        s.delta_n = delta_next.clamp(T::ZERO, self.delta_max);
        if W {
            witness += s.mass_kg + s.delta_n;
        }
        witness
    }

    /// The estimates the laws use (N blocks, n coefficients; the rest of the arrays stays 0). Runs
    /// every sample, so it adds them up rather than testing each: a sum with a NaN or infinite term
    /// is never finite, so a finite sum proves every term finite; a non-finite one (every term finite
    /// but the sum overflowing, or a term not finite) is settled value by value.
    #[inline(always)]
    pub(super) fn state_is_finite(&self, s: &AdaptiveGmsStateOf<T>) -> bool {
        // the order a compile-time constant inside (as in the step): the inner loop unrolled
        crate::with_order!(self.order, NO => self.state_is_finite_order::<NO>(s))
    }

    #[inline(always)]
    fn state_is_finite_order<const NO: usize>(&self, s: &AdaptiveGmsStateOf<T>) -> bool {
        let mut acc = [s.mass_kg, s.delta_n, T::ZERO, T::ZERO];
        for i in 0..self.blocks {
            acc[0] += s.stiffness_n_per_m[i];
            acc[1] += s.deflection_m[i];
            acc[2] += s.stick_offset_n[i];
            for l in 0..NO {
                acc[3] += s.psi[i][l];
            }
        }
        ((acc[0] + acc[1]) + (acc[2] + acc[3])).is_finite() || self.each_is_finite(s)
    }

    /// [`Self::state_is_finite`] value by value.
    #[cold]
    fn each_is_finite(&self, s: &AdaptiveGmsStateOf<T>) -> bool {
        let blocks = 0..self.blocks;
        s.mass_kg.is_finite()
            && s.delta_n.is_finite()
            && blocks.clone().all(|i| {
                s.stiffness_n_per_m[i].is_finite()
                    && s.deflection_m[i].is_finite()
                    && s.stick_offset_n[i].is_finite()
                    && s.psi[i][..self.order].iter().all(|p| p.is_finite())
            })
    }
}

/// One sample's inputs in the law's float type: the time (for the robust gain's ramp), the measured
/// position and velocity, the setpoint, the sample period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample<T> {
    pub t_s: T,
    pub x_m: T,
    pub v_m_per_s: T,
    pub x_ref_m: T,
    pub v_ref_m_per_s: T,
    pub a_ref_m_per_s2: T,
    pub dt: T,
}

impl<T: Real> Sample<T> {
    /// The `f64` interface's sample, converted.
    #[inline(always)]
    pub fn of(m: &Measurement, r: &Setpoint, dt: f64) -> Self {
        Self {
            t_s: T::of(m.t_s),
            x_m: T::of(m.x_m),
            v_m_per_s: T::of(m.v_m_per_s),
            x_ref_m: T::of(r.x_m),
            v_ref_m_per_s: T::of(r.v_m_per_s),
            a_ref_m_per_s2: T::of(r.a_m_per_s2),
            dt: T::of(dt),
        }
    }
}

/// The `Controller` of a compensator over its law in float type `T`: the same four methods for both.
macro_rules! controller_over_law {
    ($ty:ty, $t:ty) => {
        impl Controller for $ty {
            type State = AdaptiveGmsStateOf<$t>;

            fn initial_state(&self) -> Self::State {
                self.law.initial_state(&self.p, &self.initial_psi())
            }

            fn term_names(&self) -> &'static [&'static str] {
                &["feedforward", "feedback", "friction", "robust"]
            }

            #[inline(always)]
            fn step(&self, s: &mut Self::State, m: &Measurement, r: &Setpoint, dt: f64, terms: &mut [f64]) -> f64 {
                self.law.step_f64(s, m, r, dt, terms, false)
            }

            #[inline(always)]
            fn step_deferred(
                &self,
                s: &mut Self::State,
                m: &Measurement,
                r: &Setpoint,
                dt: f64,
                terms: &mut [f64],
            ) -> f64 {
                self.law.step_f64(s, m, r, dt, terms, true)
            }

            #[inline(always)]
            fn finish_step(&self, s: &mut Self::State) {
                self.law.finish(s)
            }

            #[inline(always)]
            fn state_is_finite(&self, s: &Self::State) -> bool {
                self.law.state_is_finite(s)
            }
        }
    };
}

controller_over_law!(AdaptiveGms, f64);
controller_over_law!(AdaptiveGmsF32, f32);

/// The compensator in single precision: [`AdaptiveGms`]'s law with every per-sample quantity an
/// `f32` (the design derived and validated in `f64` once, then converted). For a drive whose FPU is
/// single precision; its accuracy against `f64` is in docs/embedded.md.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveGmsF32 {
    p: AdaptiveGmsParams,
    law: Law<f32>,
    psi0: [f64; MAX_ORDER],
}

impl AdaptiveGmsF32 {
    /// Validates as [`AdaptiveGms::new`] does.
    pub fn new(p: AdaptiveGmsParams) -> Result<Self, ParamError> {
        let c = AdaptiveGms::new(p)?;
        Ok(Self {
            p,
            law: Law::new(&p, &c.law.q, &c.law.lambda),
            psi0: c.initial_psi(),
        })
    }

    pub fn params(&self) -> &AdaptiveGmsParams {
        &self.p
    }
}

impl AdaptiveGmsF32 {
    fn initial_psi(&self) -> [f64; MAX_ORDER] {
        self.psi0
    }
    /// One sample of the single-precision law on `f32` inputs (what `control::single` steps), with
    /// the witness of [`Law::step`]'s `W` form when `W`.
    #[inline(always)]
    pub(crate) fn step_sample<const W: bool>(
        &self,
        s: &mut AdaptiveGmsStateOf<f32>,
        q: &Sample<f32>,
        terms: &mut [f32; 4],
    ) -> (f32, f32) {
        self.law.step::<W>(s, q, terms, false)
    }

    /// See [`Law::witness_holds`].
    #[inline(always)]
    pub(crate) fn witness_holds(&self, s: &AdaptiveGmsStateOf<f32>, witness: f32) -> bool {
        self.law.witness_holds(s, witness)
    }
}

//! One sample of the compensator: the estimator's block states, the friction estimate (21), the
//! control law (20) with the robust term (25), and the σ-modified laws (29)–(31).

use super::{AdaptiveGms, AdaptiveGmsState, StickRegressor, MAX_BLOCKS, MAX_ORDER};
use crate::control::{Controller, Measurement, Setpoint};
use crate::math::{sqrt, tanh};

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
        let k_gain = dt * p.gamma_theta_stick;
        let k_keep = 1.0 - dt * p.gamma_theta_stick * p.sigma_theta;
        let radius2 = p.theta_slip_radius * p.theta_slip_radius;

        // per block: the estimator's state χ̂ and the estimated force (21)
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
            let slip_force = dotn(&s.psi[i], &w_eig);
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
        }

        // control law (20) with the robust term (25)
        let lambda = s.delta_n * p.eta_delta * tanh(self.robust_gain_at(m.t_s, s, dt) * e2);
        let ff = s.mass_kg * (r.a_m_per_s2 + p.kappa * de1);
        let fb = p.kappa * e2 + e1;
        let u = ff + fb + friction + lambda;
        terms[0] = ff;
        terms[1] = fb;
        terms[2] = friction;
        terms[3] = lambda;

        if !(u.abs() <= p.u_max_n) {
            // the actuator clips this command: the error it leaves is the missing force's, not the
            // estimates', and learning from it winds them up; the laws pause (a NaN u falls through
            // to the laws and is caught as non-finite)
            if u.is_finite() {
                return u;
            }
        }
        // law (30), block by block on this sample's regressor (each block's parameters enter only its
        // own force): the stick entry k̂_i (regressor ω_i while sticking), then the slip entries
        for i in 0..n_b {
            let d = s.slip_direction[i];
            let w_stick = if d == 0 { s.deflection_m[i] } else { 0.0 };
            s.stiffness_n_per_m[i] = k_keep * s.stiffness_n_per_m[i] + k_gain * w_stick * e2;
            s.stiffness_n_per_m[i] = s.stiffness_n_per_m[i].clamp(0.0, p.stiffness_max_n_per_m);
            let sign = d as f64;
            let psi = &mut s.psi[i];
            let mut norm2 = 0.0;
            for l in 0..NO {
                psi[l] = keep[l] * psi[l] + sign * gain_w[l];
                norm2 += psi[l] * psi[l] * self.inv_lambda[l];
            }
            // projection onto the ball θᵀΓ⁻¹θ ≤ r² in Γ⁻¹'s own metric: a radial scaling
            if norm2 > radius2 {
                let scale = p.theta_slip_radius / sqrt(norm2);
                for l in 0..NO {
                    psi[l] *= scale;
                }
            }
        }
        // laws (29) and (31), each projected onto its interval (for a scalar, clamping is the projection)
        let (m_lo, m_hi) = p.mass_range_kg;
        let m_next = s.mass_kg + dt * p.gamma_m * ((r.a_m_per_s2 + p.kappa * de1) * e2 - p.sigma_m * s.mass_kg);
        s.mass_kg = m_next.clamp(m_lo, m_hi);
        let delta_next = s.delta_n + dt * p.gamma_delta * (e2.abs() - p.sigma_delta * s.delta_n);
        s.delta_n = delta_next.clamp(0.0, p.delta_max_n);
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
        self.state_is_finite_inner(s)
    }
}

impl AdaptiveGms {
    /// [`Controller::state_is_finite`], callable without the trait in scope.
    #[inline]
    pub(super) fn state_is_finite_inner(&self, s: &AdaptiveGmsState) -> bool {
        let zero = |v: f64| 0.0 * v;
        let mut acc = zero(s.mass_kg) + zero(s.delta_n);
        for i in 0..self.p.blocks {
            acc += zero(s.stiffness_n_per_m[i]) + zero(s.deflection_m[i]) + zero(s.stick_offset_n[i]);
            acc += s.psi[i][..self.p.order].iter().map(|&v| zero(v)).sum::<f64>();
        }
        acc == 0.0
    }
}

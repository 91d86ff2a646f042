//! What only a simulation can compute about the adaptive compensator, because it needs the true
//! parameters: the Lyapunov function of eq. (32) and the model error `δ = F_f − θᵀω̂` of eq. (22).
//!
//! The compensator in the drive crate cannot see any of this; these functions read its estimates
//! through its public read-outs ([`AdaptiveGms::eigen_coordinates`],
//! [`AdaptiveGmsState::slip_coordinates`], [`AdaptiveGms::slip_powers`]).
// Index loops read like eq. (32) and the hand-written expectations.
#![allow(clippy::needless_range_loop)]

use frictionlab_core::control::{AdaptiveGms, AdaptiveGmsState, Measurement, Setpoint, MAX_BLOCKS, MAX_ORDER};

use crate::closed_loop::Truth;

/// The true parameters of the linear parameterisation, known in simulation: m, k_i and
/// θ_{i,j} = α_i β_j (β the least-squares polynomial). For the Lyapunov function (32).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveTruth {
    pub mass_kg: f64,
    pub stiffness_n_per_m: [f64; MAX_BLOCKS],
    pub theta_slip: [[f64; MAX_ORDER]; MAX_BLOCKS],
}

/// Eq. (32) without its last term, `½e₁² + ½m e₂² + ½γ_m⁻¹ m̃² + ½θ̃ᵀΓ_θ⁻¹θ̃`, for one compensator
/// and one set of true parameters. The true slip parameters are put in Γ's eigenbasis once, here,
/// not at every sample.
///
/// The Δ̃ term needs the bound Δ of eq. (24), which is not known a priori; add `½γ_Δ⁻¹(Δ̂ − Δ)²`
/// once Δ is fixed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LyapunovWithoutDelta {
    blocks: usize,
    order: usize,
    gamma_m: f64,
    gamma_theta_stick: f64,
    lambda: [f64; MAX_ORDER],
    mass_kg: f64,
    stiffness_n_per_m: [f64; MAX_BLOCKS],
    /// `Qᵀθ_i`: each block's true slip parameters in Γ's eigenbasis
    truth_psi: [[f64; MAX_ORDER]; MAX_BLOCKS],
}

impl LyapunovWithoutDelta {
    /// Eq. (32) without its last term for `compensator` and the true parameters `truth`.
    pub fn new(compensator: &AdaptiveGms, truth: &AdaptiveTruth) -> Self {
        let p = compensator.params();
        let mut truth_psi = [[0.0; MAX_ORDER]; MAX_BLOCKS];
        for (tp, theta) in truth_psi.iter_mut().zip(&truth.theta_slip).take(p.blocks) {
            *tp = compensator.eigen_coordinates(&theta[..p.order]);
        }
        Self {
            blocks: p.blocks,
            order: p.order,
            gamma_m: p.gamma_m,
            gamma_theta_stick: p.gamma_theta_stick,
            lambda: *compensator.gain_eigenvalues(),
            mass_kg: truth.mass_kg,
            stiffness_n_per_m: truth.stiffness_n_per_m,
            truth_psi,
        }
    }

    /// Its value at the estimates `s` and the errors `e1`, `e2` (eqs. 18–19).
    pub fn eval(&self, s: &AdaptiveGmsState, e1: f64, e2: f64) -> f64 {
        let mt = s.mass_kg - self.mass_kg;
        let mut v = 0.5 * e1 * e1 + 0.5 * self.mass_kg * e2 * e2 + 0.5 * mt * mt / self.gamma_m;
        let psi = s.slip_coordinates();
        for i in 0..self.blocks {
            let kt = s.stiffness_n_per_m[i] - self.stiffness_n_per_m[i];
            v += 0.5 * kt * kt / self.gamma_theta_stick;
            // θ̃ᵀΓ⁻¹θ̃ = Σ_l ψ̃_l² / λ_l in Γ's eigenbasis
            for l in 0..self.order {
                let d = psi[i][l] - self.truth_psi[i][l];
                v += 0.5 * d * d / self.lambda[l];
            }
        }
        v
    }
}

/// `θᵀω̂`: the true parameters on the estimator's regressor (eq. 22), so that
/// `δ = F_f − θᵀω̂` is the uncertainty the robust term must cover.
pub fn true_model_on_regressor(c: &AdaptiveGms, s: &AdaptiveGmsState, truth: &AdaptiveTruth, v: f64) -> f64 {
    let p = c.params();
    let pw = c.slip_powers(v);
    let mut f = 0.0;
    for i in 0..p.blocks {
        match s.slip_direction[i] {
            0 => f += s.stick_offset_n[i] + truth.stiffness_n_per_m[i] * s.deflection_m[i],
            d => f += d as f64 * (0..p.order).map(|j| truth.theta_slip[i][j] * pw[j]).sum::<f64>(),
        }
    }
    f
}

/// What a closed-loop run records of the adaptive compensator at each sample, for
/// [`run_closed_loop`](crate::run_closed_loop)'s `extra`: `beta_1…n`, `k_1…N`, `m`, `delta`,
/// `est_stick_1…N` (the estimator's own block states, 1 = sticking) and, with the true parameters
/// known, `V0` (eq. 32 without its Δ̃ term) and `model_error` (δ of eq. 22).
#[derive(Debug, Clone)]
pub struct AdaptiveRecord<'a> {
    compensator: &'a AdaptiveGms,
    truth: Option<(AdaptiveTruth, LyapunovWithoutDelta)>,
}

impl<'a> AdaptiveRecord<'a> {
    pub fn new(compensator: &'a AdaptiveGms, truth: Option<AdaptiveTruth>) -> Self {
        Self {
            compensator,
            truth: truth.map(|t| (t, LyapunovWithoutDelta::new(compensator, &t))),
        }
    }

    /// The recorded columns' names, in the order [`AdaptiveRecord::record`] appends them.
    pub fn names(&self) -> Vec<String> {
        let p = self.compensator.params();
        let mut names: Vec<String> = (1..=p.order).map(|j| format!("beta_{j}")).collect();
        names.extend((1..=p.blocks).map(|i| format!("k_{i}")));
        names.extend(["m".to_string(), "delta".to_string()]);
        names.extend((1..=p.blocks).map(|i| format!("est_stick_{i}")));
        if self.truth.is_some() {
            names.extend(["V0".to_string(), "model_error".to_string()]);
        }
        names
    }

    /// Appends one sample's values to `out`.
    pub fn record(&self, s: &AdaptiveGmsState, m: &Measurement, truth: &Truth, r: &Setpoint, out: &mut Vec<f64>) {
        let c = self.compensator;
        let p = c.params();
        out.extend_from_slice(&c.betas(s)[..p.order]);
        out.extend_from_slice(&s.stiffness_n_per_m[..p.blocks]);
        out.push(s.mass_kg);
        out.push(s.delta_n);
        out.extend(
            s.slip_direction[..p.blocks]
                .iter()
                .map(|&d| if d == 0 { 1.0 } else { 0.0 }),
        );
        if let Some((tr, lyapunov)) = &self.truth {
            // the errors of eqs. (18)-(19), as the compensator forms them
            let e1 = r.x_m - m.x_m;
            let e2 = (r.v_m_per_s - m.v_m_per_s) + p.kappa * e1;
            out.push(lyapunov.eval(s, e1, e2));
            out.push(truth.friction_n - true_model_on_regressor(c, s, tr, m.v_m_per_s));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use frictionlab_core::control::{AdaptiveGmsParams, Controller};

    /// Eq. (32) without Δ̃, written out with Γ_slip⁻¹ in the original coordinates, for a full
    /// (non-diagonal) 2×2 Γ_slip: the eigenbasis the compensator keeps θ̂ in is undone correctly.
    #[test]
    fn lyapunov_is_eq_32_with_the_inverse_gains() {
        let mut p = AdaptiveGmsParams::paper();
        p.blocks = 2;
        p.order = 2;
        let g = [[3e3, 1.2e5], [1.2e5, 2e7]];
        for j in 0..2 {
            p.gamma_theta_slip[j][..2].copy_from_slice(&g[j]);
        }
        let c = AdaptiveGms::new(p).unwrap();
        let mut s = c.initial_state();
        let thetas = [[0.5, -300.0], [0.4, -150.0]];
        for (i, th) in thetas.iter().enumerate() {
            c.set_theta_slip(&mut s, i, th);
        }
        s.mass_kg = 1.3;
        s.stiffness_n_per_m[..2].copy_from_slice(&[1.5e4 + 10.0, 1.05e4 - 10.0]);
        let mut truth = AdaptiveTruth {
            mass_kg: 1.0,
            stiffness_n_per_m: [0.0; MAX_BLOCKS],
            theta_slip: [[0.0; MAX_ORDER]; MAX_BLOCKS],
        };
        truth.stiffness_n_per_m[..2].copy_from_slice(&[1.5e4, 1.05e4]);
        truth.theta_slip[0][..2].copy_from_slice(&[0.45, -250.0]);
        truth.theta_slip[1][..2].copy_from_slice(&[0.35, -120.0]);
        let (e1, e2) = (3e-6, -2e-4);
        let det = g[0][0] * g[1][1] - g[0][1] * g[1][0];
        let inv = [[g[1][1] / det, -g[0][1] / det], [-g[1][0] / det, g[0][0] / det]];
        let mut want = 0.5 * e1 * e1 + 0.5 * e2 * e2 + 0.5 * 0.3 * 0.3 / p.gamma_m + 0.5 * 200.0 / p.gamma_theta_stick;
        let mut slip = 0.0;
        for i in 0..2 {
            let d = [
                thetas[i][0] - truth.theta_slip[i][0],
                thetas[i][1] - truth.theta_slip[i][1],
            ];
            slip += 0.5
                * (0..2)
                    .map(|j| (0..2).map(|l| d[j] * inv[j][l] * d[l]).sum::<f64>())
                    .sum::<f64>();
        }
        want += slip;
        let got = LyapunovWithoutDelta::new(&c, &truth).eval(&s, e1, e2);
        assert!((got - want).abs() < 1e-12 * want, "{got} vs {want}");
        assert!(slip > 1e-3 * want, "the slip term is tested: {slip} of {want}");
    }

    /// On the estimator's own regressor the true model is the estimate with the true parameters: a
    /// sticking block gives `c_i + k_i ω_i`, a slipping one `sgn θ_iᵀ[1, w, …]`.
    #[test]
    fn true_model_on_regressor_by_hand() {
        let c = AdaptiveGms::new(AdaptiveGmsParams::paper()).unwrap();
        let mut s = c.initial_state();
        s.slip_direction[..4].copy_from_slice(&[0, 1, -1, 0]);
        s.stick_offset_n[0] = 0.01;
        s.deflection_m[0] = 2e-6;
        let mut truth = AdaptiveTruth {
            mass_kg: 1.0,
            stiffness_n_per_m: [0.0; MAX_BLOCKS],
            theta_slip: [[0.0; MAX_ORDER]; MAX_BLOCKS],
        };
        truth.stiffness_n_per_m[..4].copy_from_slice(&[1e4, 7e3, 5e3, 3e3]);
        for i in 0..4 {
            truth.theta_slip[i][..4].copy_from_slice(&[0.25, -40.0, 1e4, -1e6]);
        }
        let v = 1e-3;
        let slip: f64 = [0.25, -40.0 * v, 1e4 * v * v, -1e6 * v * v * v].iter().sum();
        let want = (0.01 + 1e4 * 2e-6) + slip - slip;
        let got = true_model_on_regressor(&c, &s, &truth, v);
        assert!((got - want).abs() < 1e-15, "{got} vs {want}");
        s.slip_direction[2] = 1;
        let got = true_model_on_regressor(&c, &s, &truth, v);
        assert!((got - (want + 2.0 * slip)).abs() < 1e-14, "{got}");
    }
}

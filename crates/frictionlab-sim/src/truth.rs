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
use crate::columns::Columns;
use crate::plant::{GmsModel, Plant};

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
    /// 1/γ_m, 1/Γ_stick and 1/λ_l (Γ_slip's eigenvalues): the function is evaluated every recorded
    /// sample, and multiplying by these is a tenth of the cost of dividing.
    inv_gamma_m: f64,
    inv_gamma_theta_stick: f64,
    inv_lambda: [f64; MAX_ORDER],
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
        let lambda = compensator.gain_eigenvalues();
        let mut inv_lambda = [0.0; MAX_ORDER];
        for l in 0..p.order {
            inv_lambda[l] = 1.0 / lambda[l];
        }
        Self {
            blocks: p.blocks,
            order: p.order,
            inv_gamma_m: 1.0 / p.gamma_m,
            inv_gamma_theta_stick: 1.0 / p.gamma_theta_stick,
            inv_lambda,
            mass_kg: truth.mass_kg,
            stiffness_n_per_m: truth.stiffness_n_per_m,
            truth_psi,
        }
    }

    /// Its value at the estimates `s` and the errors `e1`, `e2` (eqs. 18–19). Each block's terms are
    /// summed apart and the ½ taken out (exact in binary), so the blocks' sums run side by side.
    pub fn eval(&self, s: &AdaptiveGmsState, e1: f64, e2: f64) -> f64 {
        frictionlab_core::with_order!(self.order, NO => {
            let mut per_block = [0.0; MAX_BLOCKS];
            for (i, b) in per_block.iter_mut().enumerate().take(self.blocks) {
                *b = self.block_term::<NO>(s, i);
            }
            self.combine(s, e1, e2, &per_block)
        })
    }

    /// Block i's part of twice the function: `k̃_i²/Γ_stick + θ̃_iᵀΓ_slip⁻¹θ̃_i`, for the order `NO`
    /// (= the compensator's, fixed at compile time as in the law: the sum unrolled).
    #[inline(always)]
    fn block_term<const NO: usize>(&self, s: &AdaptiveGmsState, i: usize) -> f64 {
        let kt = s.stiffness_n_per_m[i] - self.stiffness_n_per_m[i];
        let mut b = kt * kt * self.inv_gamma_theta_stick;
        // θ̃ᵀΓ⁻¹θ̃ = Σ_l ψ̃_l² / λ_l in Γ's eigenbasis
        let (psi, truth) = (&s.slip_coordinates()[i], &self.truth_psi[i]);
        for l in 0..NO {
            let d = psi[l] - truth[l];
            b += d * d * self.inv_lambda[l];
        }
        b
    }

    /// The function from the blocks' [`Self::block_term`]s (zero beyond the blocks).
    #[inline(always)]
    fn combine(&self, s: &AdaptiveGmsState, e1: f64, e2: f64, per_block: &[f64; MAX_BLOCKS]) -> f64 {
        let mt = s.mass_kg - self.mass_kg;
        const _: () = assert!(MAX_BLOCKS == 8, "the sum below adds eight blocks");
        let b = per_block;
        let blocks = ((b[0] + b[1]) + (b[2] + b[3])) + ((b[4] + b[5]) + (b[6] + b[7]));
        0.5 * ((e1 * e1 + self.mass_kg * e2 * e2 + mt * mt * self.inv_gamma_m) + blocks)
    }
}

/// `θᵀω̂`: the true parameters on the estimator's regressor (eq. 22), so that
/// `δ = F_f − θᵀω̂` is the uncertainty the robust term must cover.
pub fn true_model_on_regressor(c: &AdaptiveGms, s: &AdaptiveGmsState, truth: &AdaptiveTruth, v: f64) -> f64 {
    let p = c.params();
    let pw = c.slip_powers(v);
    (0..p.blocks)
        .map(|i| true_block_force(s, truth, i, &pw[..p.order]))
        .sum()
}

/// Block i's part of [`true_model_on_regressor`] on the slip regressor's powers `pw` (n of them): a
/// sticking block `c_i + k_i ω_i`, a slipping one `sgn θ_iᵀ[1, w, …]`.
#[inline(always)]
fn true_block_force(s: &AdaptiveGmsState, truth: &AdaptiveTruth, i: usize, pw: &[f64]) -> f64 {
    match s.slip_direction[i] {
        0 => s.stick_offset_n[i] + truth.stiffness_n_per_m[i] * s.deflection_m[i],
        d => d as f64 * pw.iter().zip(&truth.theta_slip[i]).map(|(p, t)| t * p).sum::<f64>(),
    }
}

impl AdaptiveTruth {
    /// The true parameters of a GMS plant in the compensator's parameterisation: the plant's mass
    /// and stiffnesses, and `θ_{i,j} = α_i β_j` with `beta` the least-squares polynomial of the
    /// plant's Stribeck curve on Ω (what eq. 12 fits; the fit itself is the front's
    /// `fit_polynomial`, which Table I prints). `None` where the plant's block count or `beta`'s
    /// length is not the compensator's: the parameterisation has no true value then.
    pub fn of_gms_plant(plant: &Plant<GmsModel>, compensator: &AdaptiveGms, beta: &[f64]) -> Option<Self> {
        let p = compensator.params();
        let g = plant.friction();
        if g.blocks() != p.blocks || beta.len() != p.order {
            return None;
        }
        let mut truth = AdaptiveTruth {
            mass_kg: plant.mass_kg(),
            stiffness_n_per_m: [0.0; MAX_BLOCKS],
            theta_slip: [[0.0; MAX_ORDER]; MAX_BLOCKS],
        };
        for i in 0..p.blocks {
            truth.stiffness_n_per_m[i] = g.stiffness_n_per_m()[i];
            for j in 0..p.order {
                truth.theta_slip[i][j] = g.alpha()[i] * beta[j];
            }
        }
        Some(truth)
    }
}

/// Completes eq. (32)'s V in a closed loop's record, in place: the column `V0` (V without its Δ̃
/// term) becomes `V = V0 + (Δ̂ − Δ)²/(2γ_Δ)`, Δ the tightest bound (24) holds with over the run,
/// the largest |δ| of the `model_error` column. Returns Δ, or `None` if the record has no such
/// columns (no truth). `names` are the extra columns' names; the first extra column is `first`.
pub fn complete_lyapunov(cols: &mut Columns, first: usize, names: &mut [String], gamma_delta: f64) -> Option<f64> {
    let at = |n: &str| names.iter().position(|m| m == n).map(|k| first + k);
    let (v0, err, delta) = (at("V0")?, at("model_error")?, at("delta")?);
    let bound = cols.column(err).iter().fold(0.0f64, |b, &e| b.max(e.abs()));
    let rows = cols.layout.rows;
    let c = 0.5 / gamma_delta;
    let (d_at, v_at) = (delta * rows, v0 * rows);
    for k in 0..rows {
        let d = cols.data[d_at + k] - bound;
        cols.data[v_at + k] += d * d * c;
    }
    names[v0 - first] = "V".to_string();
    Some(bound)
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

    /// How many values [`AdaptiveRecord::record`] writes per sample.
    pub fn width(&self) -> usize {
        let p = self.compensator.params();
        2 * p.blocks + p.order + 2 + if self.truth.is_some() { 2 } else { 0 }
    }

    /// Writes one sample's values, named by [`AdaptiveRecord::names`], to `out[..self.width()]`.
    ///
    /// Runs at every recorded sample, so it is compiled for each polynomial order (as the law is):
    /// β̂ by [`AdaptiveGms::betas_of_order`], V₀ and the model error block by block as
    /// [`LyapunovWithoutDelta::eval`] and [`true_model_on_regressor`] sum them.
    #[inline]
    pub fn record(&self, s: &AdaptiveGmsState, m: &Measurement, truth: &Truth, r: &Setpoint, out: &mut [f64]) {
        frictionlab_core::with_order!(self.compensator.params().order, NO => self.record_order::<NO>(s, m, truth, r, out))
    }

    #[inline(always)]
    fn record_order<const NO: usize>(
        &self,
        s: &AdaptiveGmsState,
        m: &Measurement,
        truth: &Truth,
        r: &Setpoint,
        out: &mut [f64],
    ) {
        let c = self.compensator;
        let p = c.params();
        let nb = p.blocks;
        let out = &mut out[..NO + 2 * nb + 2 + if self.truth.is_some() { 2 } else { 0 }];
        out[..NO].copy_from_slice(&c.betas_of_order::<NO>(s));
        out[NO + nb] = s.mass_kg;
        out[NO + nb + 1] = s.delta_n;
        for i in 0..nb {
            out[NO + i] = s.stiffness_n_per_m[i];
            out[NO + nb + 2 + i] = if s.slip_direction[i] == 0 { 1.0 } else { 0.0 };
        }
        let Some((tr, lyapunov)) = &self.truth else {
            return;
        };
        // the errors of eqs. (18)-(19), as the compensator forms them
        let e1 = r.x_m - m.x_m;
        let e2 = (r.v_m_per_s - m.v_m_per_s) + p.kappa * e1;
        // per block: its terms of V₀ (`LyapunovWithoutDelta::eval`'s) and of θᵀω̂
        // (`true_model_on_regressor`'s), in one pass over the blocks on the order's powers: 189-196
        // ns a recorded sample against 208-212 calling the two (profile_record, interleaved)
        let pw: [f64; NO] = c.slip_powers_of_order(m.v_m_per_s);
        let mut per_block = [0.0; MAX_BLOCKS];
        let mut model = 0.0;
        for (i, b) in per_block.iter_mut().enumerate().take(nb) {
            *b = lyapunov.block_term::<NO>(s, i);
            model += true_block_force(s, tr, i, &pw);
        }
        out[NO + 2 * nb + 2] = lyapunov.combine(s, e1, e2, &per_block);
        out[NO + 2 * nb + 3] = truth.friction_n - model;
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

    /// What a sample records equals the read-outs it is made of: β̂ to the last bit
    /// ([`AdaptiveGms::betas`]), V₀ and the model error to round-off (their sums are grouped
    /// differently), for every order the record is compiled for.
    #[test]
    fn record_is_the_read_outs() {
        for order in 1..=MAX_ORDER {
            let mut p = AdaptiveGmsParams::paper();
            p.order = order;
            p.gamma_theta_slip = [[0.0; MAX_ORDER]; MAX_ORDER];
            for j in 0..order {
                p.gamma_theta_slip[j][j] = 10f64.powi(3 + 2 * j as i32);
                p.initial_beta[j] = 0.0;
            }
            let c = AdaptiveGms::new(p).unwrap();
            let mut s = c.initial_state();
            let nb = p.blocks;
            for i in 0..nb {
                let theta: Vec<f64> = (0..order).map(|j| 0.1 * (i + 1) as f64 / (j + 1) as f64).collect();
                c.set_theta_slip(&mut s, i, &theta);
                s.stiffness_n_per_m[i] = 1e4 + 100.0 * i as f64;
                s.stick_offset_n[i] = 0.01 * i as f64;
                s.deflection_m[i] = 1e-6 * (i + 1) as f64;
            }
            s.slip_direction[..4].copy_from_slice(&[0, 1, -1, 0]);
            s.mass_kg = 1.2;
            s.delta_n = 0.03;
            let mut truth = AdaptiveTruth {
                mass_kg: 1.0,
                stiffness_n_per_m: [9e3; MAX_BLOCKS],
                theta_slip: [[0.0; MAX_ORDER]; MAX_BLOCKS],
            };
            for i in 0..nb {
                for j in 0..order {
                    truth.theta_slip[i][j] = 0.09 * (i + 1) as f64 / (j + 2) as f64;
                }
            }
            let m = Measurement {
                t_s: 0.1,
                x_m: 1e-4,
                v_m_per_s: 2e-3,
            };
            let r = Setpoint {
                x_m: 1.02e-4,
                v_m_per_s: 2.1e-3,
                a_m_per_s2: 0.0,
            };
            let tr = Truth { friction_n: 0.3 };
            let rec = AdaptiveRecord::new(&c, Some(truth));
            let mut out = vec![f64::NAN; rec.width() + 1];
            rec.record(&s, &m, &tr, &r, &mut out);
            assert_eq!(rec.names().len(), rec.width());
            assert!(out[rec.width()].is_nan(), "writes no more than its width");
            let b = c.betas(&s);
            assert_eq!(&out[..order], &b[..order], "order {order}");
            assert_eq!(&out[order..order + nb], &s.stiffness_n_per_m[..nb]);
            assert_eq!(out[order + nb..order + nb + 2], [1.2, 0.03]);
            assert_eq!(out[order + nb + 2..order + nb + 6], [1.0, 0.0, 0.0, 1.0]);
            let e1 = r.x_m - m.x_m;
            let e2 = (r.v_m_per_s - m.v_m_per_s) + p.kappa * e1;
            let v0 = LyapunovWithoutDelta::new(&c, &truth).eval(&s, e1, e2);
            let model_error = 0.3 - true_model_on_regressor(&c, &s, &truth, m.v_m_per_s);
            let (got_v0, got_err) = (out[order + 2 * nb + 2], out[order + 2 * nb + 3]);
            assert!(
                (got_v0 - v0).abs() <= 1e-14 * v0.abs(),
                "order {order}: {got_v0} vs {v0}"
            );
            assert!(
                (got_err - model_error).abs() <= 1e-14,
                "order {order}: {got_err} vs {model_error}"
            );
            // without the truth: the estimates only
            let rec = AdaptiveRecord::new(&c, None);
            let mut short = vec![f64::NAN; rec.width()];
            rec.record(&s, &m, &tr, &r, &mut short);
            assert_eq!(&short[..], &out[..rec.width()]);
        }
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

//! The adaptive model-based compensator in single precision, for a drive whose FPU has no double
//! (a Cortex-M4F): [`AdaptiveModelF32`], over a GMS model with the exponential Stribeck curve and
//! the paper's slip law (the league's identified model), without terms or map harmonics.
//!
//! Its law is the `f64` one ([`super::AdaptiveModel`]) step for step, with the GMS advance written
//! for the drive: at the constant mean velocity of the slot every slipping block relaxes with the
//! same time constant `s(v̄)/C` (the paper's slip law), so a step evaluates the Stribeck curve once
//! (an `expf` and, for a shape other than 2, a `logf` and an `expf`) and the relaxation once (an
//! `expf`) for the two half-slots, whatever the number of blocks. Every constant that needs `f64`
//! (the filters' poles at the sample period, the bounds, the covariance's cap) is derived once,
//! when it is made; a step reaches no double-precision routine (`tests/test_cortex_m.py`). The
//! results differ from the `f64` law's by the rounding of `f32` (the stated tolerance:
//! `tests::the_single_precision_law_follows_the_double_one`).

use super::{AdaptiveModel, AdaptiveModelParams, Slot, RING, TERM_NAMES};
use crate::control::single::{exponential_curve_f32, ControllerF32, MeasurementF32, SetpointF32};
use crate::error::ParamError;
use crate::friction::{Gms, SlipLaw};
use crate::stribeck::ExponentialStribeck;

const N: usize = 4;
const BLOCKS: usize = 8;

/// The compensator's constants in `f32` (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveModelF32 {
    blocks: usize,
    k: [f32; BLOCKS],
    alpha: [f32; BLOCKS],
    c: f32,
    viscous: f32,
    coulomb: f32,
    excess: f32,
    inv_vs: f32,
    shape: f32,
    mass: f32,
    kappa: f32,
    d: usize,
    dt: f32,
    inv_dt2: f32,
    pole_f: f32,
    pole_o: f32,
    observer: bool,
    forgetting: f32,
    inv_forgetting: f32,
    residual_variance: f32,
    gain_v: f32,
    gain_e: f32,
    gain_a: f32,
    u_max: f32,
    settle: u32,
    offset: bool,
    lo: [f32; N],
    hi: [f32; N],
    p0: [f32; N],
}

/// Its state: the blocks' forces and modes, the estimator's and the observer's filters, the ring.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveModelF32State {
    pub forces: [f32; BLOCKS],
    pub stick: [bool; BLOCKS],
    pub theta: [f32; N],
    pub p: [[f32; N]; N],
    phi_f: [[f32; 2]; N],
    y_f: [f32; 2],
    obs: [f32; 2],
    ring: [Slot<f32>; RING],
    k: u32,
    x1: f32,
    x2: f32,
}

/// `e^{−x}` for `x ≥ 0`: below 0.03 (a slot's relaxation at 10 kHz is about 0.006) by its Taylor
/// polynomial to the fourth power (the next term, `x⁵/120`, below 2e-10: under half an `f32` ulp of
/// 1), above it `expf`.
#[inline(always)]
fn exp_neg(x: f32) -> f32 {
    if x < 0.03 {
        1.0 - x * (1.0 - 0.5 * x * (1.0 - x * (1.0 / 3.0) * (1.0 - 0.25 * x)))
    } else {
        libm::expf(-x)
    }
}

#[inline(always)]
fn push(s: &mut [f32; 2], x: f32, p: f32) -> f32 {
    let g = 1.0 - p;
    s[0] = p * s[0] + g * x;
    s[1] = p * s[1] + g * s[0];
    s[1]
}

impl AdaptiveModelF32 {
    /// The compensator over `model` with the rule `p` at the sample period `sample_s`, validated as
    /// [`AdaptiveModel::new`] validates it; a model with more than 8 blocks, the Al-Bender slip law,
    /// map harmonics or a bandwidth beyond π/T are refused by name.
    pub fn new<S: AsRef<[f64]> + Clone>(
        model: &Gms<S, ExponentialStribeck>,
        p: AdaptiveModelParams,
        sample_s: f64,
    ) -> Result<Self, ParamError> {
        let full = AdaptiveModel::new(model.clone(), p)?;
        let n = model.blocks();
        if n > BLOCKS {
            return Err(ParamError::new(
                "blocks",
                n as f64,
                "the single-precision form holds at most 8",
            ));
        }
        if model.slip_law() != SlipLaw::Paper {
            return Err(ParamError::new(
                "slip_law",
                1.0,
                "the single-precision form runs the paper's slip law",
            ));
        }
        if p.map_harmonics != 0 {
            return Err(ParamError::new(
                "map_harmonics",
                p.map_harmonics as f64,
                "the single-precision form adapts no map",
            ));
        }
        if !full.discretisable(sample_s) {
            return Err(ParamError::new(
                "sample_s",
                sample_s,
                "must be > 0 with the filter's and the observer's bandwidths below pi/T",
            ));
        }
        let (mut k, mut alpha) = ([0.0f32; BLOCKS], [0.0f32; BLOCKS]);
        for i in 0..n {
            k[i] = model.stiffness_n_per_m()[i] as f32;
            alpha[i] = model.alpha()[i] as f32;
        }
        let c = model.curve();
        let (mut lo, mut hi, mut p0) = ([0.0f32; N], [0.0f32; N], [0.0f32; N]);
        for i in 0..N {
            lo[i] = full.lo[i] as f32;
            hi[i] = full.hi[i] as f32;
            p0[i] = full.p0[i] as f32;
        }
        Ok(Self {
            blocks: n,
            k,
            alpha,
            c: model.c_n_per_s() as f32,
            viscous: model.viscous_n_s_per_m() as f32,
            coulomb: c.coulomb_n() as f32,
            excess: (c.static_n() - c.coulomb_n()) as f32,
            inv_vs: (1.0 / c.stribeck_velocity_m_per_s()) as f32,
            shape: c.shape() as f32,
            mass: p.mass_kg as f32,
            kappa: p.kappa as f32,
            d: p.delay_samples as usize,
            dt: sample_s as f32,
            inv_dt2: (1.0 / (sample_s * sample_s)) as f32,
            pole_f: crate::math::exp(-p.filter_rad_per_s * sample_s) as f32,
            pole_o: crate::math::exp(-p.observer_rad_per_s * sample_s) as f32,
            observer: p.observer_rad_per_s > 0.0,
            forgetting: p.forgetting as f32,
            inv_forgetting: (1.0 / p.forgetting) as f32,
            residual_variance: (p.residual_n * p.residual_n) as f32,
            gain_v: p.excitation_m_per_s as f32,
            gain_e: p.error_gate_m as f32,
            gain_a: p.mass_gate_m_per_s2 as f32,
            u_max: p.u_max_n as f32,
            settle: crate::math::ceil(5.0 / (p.filter_rad_per_s * sample_s)) as u32,
            offset: p.offset_max_n > 0.0,
            lo,
            hi,
            p0,
        })
    }

    /// The Stribeck curve at `v`.
    #[inline(always)]
    fn stribeck(&self, v: f32) -> f32 {
        exponential_curve_f32(v.abs() * self.inv_vs, self.coulomb, self.excess, self.shape)
    }

    /// The blocks over half a slot at the constant `v` (the f64 advance, its relaxation `decay`
    /// shared by the slipping blocks); the sum of their forces after it.
    #[inline(always)]
    fn advance(&self, st: &mut AdaptiveModelF32State, v: f32, h: f32, s: f32, decay: f32) -> f32 {
        let dir = if v > 0.0 { 1.0 } else { -1.0 };
        let mut sum = 0.0;
        for i in 0..self.blocks.min(BLOCKS) {
            let mut f = st.forces[i];
            let w = self.alpha[i] * s;
            // modes in line with v: a reversal re-sticks, a block over its threshold breaks away
            if !st.stick[i] && f * v <= 0.0 {
                st.stick[i] = true;
            }
            if st.stick[i] && v != 0.0 && w - f.abs() < 0.0 {
                st.stick[i] = false;
            }
            if v == 0.0 {
                sum += f;
                continue;
            }
            let f_ss = w * dir;
            if st.stick[i] {
                let t_b = (f_ss - f) / (self.k[i] * v);
                if t_b < h {
                    // breakaway within the half-slot at the slip force, where the relaxation
                    // towards it leaves it for the rest of the half-slot
                    f = f_ss;
                    st.stick[i] = false;
                } else {
                    f += self.k[i] * v * h;
                }
            } else {
                f = f_ss + (f - f_ss) * decay;
            }
            st.forces[i] = f;
            sum += f;
        }
        sum
    }

    /// The RLS update (the `f64` law's [`super::Rls::update`]), over all four estimates with fixed
    /// bounds so that the loops unroll; with `hold` the mass is held as the `f64` law holds it: its
    /// row and column of `P` zeroed for the update (so it gains nothing and reaches nothing), `P₀₀`
    /// restored after it, unforgotten.
    #[inline(always)]
    fn update(&self, st: &mut AdaptiveModelF32State, phi: &[f32; N], y: f32, hold: bool) {
        let p00 = st.p[0][0];
        if hold {
            for i in 0..N {
                st.p[0][i] = 0.0;
                st.p[i][0] = 0.0;
            }
        }
        let mut pphi = [0.0f32; N];
        let mut den = self.forgetting * self.residual_variance;
        let mut eps = y;
        for i in 0..N {
            let mut s = 0.0;
            for j in 0..N {
                s += st.p[i][j] * phi[j];
            }
            pphi[i] = s;
            den += phi[i] * s;
            eps -= st.theta[i] * phi[i];
        }
        let inv = 1.0 / den;
        let g = inv * eps;
        for i in 0..N {
            let t = st.theta[i] + pphi[i] * g;
            st.theta[i] = t.max(self.lo[i]).min(self.hi[i]);
        }
        let mut dd = [1.0f32; N];
        let mut capped = false;
        for i in 0..N {
            let ki = pphi[i] * inv;
            for j in i..N {
                let v = (st.p[i][j] - ki * pphi[j]) * self.inv_forgetting;
                st.p[i][j] = v;
                st.p[j][i] = v;
            }
            if st.p[i][i] > self.p0[i] {
                dd[i] = libm::sqrtf(self.p0[i] / st.p[i][i]);
                capped = true;
            }
        }
        if capped {
            for i in 0..N {
                for j in 0..N {
                    st.p[i][j] *= dd[i] * dd[j];
                }
            }
        }
        if hold {
            st.p[0][0] = p00;
        }
    }
}

impl ControllerF32 for AdaptiveModelF32 {
    type State = AdaptiveModelF32State;

    fn initial_state(&self) -> AdaptiveModelF32State {
        let mut p = [[0.0f32; N]; N];
        for i in 0..N {
            p[i][i] = self.p0[i];
        }
        AdaptiveModelF32State {
            forces: [0.0; BLOCKS],
            stick: [true; BLOCKS],
            theta: [self.mass, 1.0, 1.0, 0.0],
            p,
            phi_f: [[0.0; 2]; N],
            y_f: [0.0; 2],
            obs: [0.0; 2],
            ring: [Slot::default(); RING],
            k: 0,
            x1: 0.0,
            x2: 0.0,
        }
    }

    fn term_names(&self) -> &'static [&'static str] {
        &TERM_NAMES
    }

    fn step_f32(&self, st: &mut Self::State, m: &MeasurementF32, r: &SetpointF32, _dt: f32, terms: &mut [f32]) -> f32 {
        let (d, dt) = (self.d, self.dt);
        let k = st.k as usize;
        if k == 0 {
            st.x1 = m.x_m;
            st.x2 = m.x_m;
        }
        let mut d_hat = 0.0;
        if k >= d + 2 {
            let a = st.ring[(k - 2 - d) % RING];
            let b = st.ring[(k - 1 - d) % RING];
            let y = 0.5 * (a.u_n + b.u_n);
            let phi = [
                (m.x_m - 2.0 * st.x1 + st.x2) * self.inv_dt2,
                0.5 * (a.f_plus_n + b.f_plus_n),
                0.5 * (a.f_minus_n + b.f_minus_n),
                if self.offset { 1.0 } else { 0.0 },
            ];
            if k == d + 2 {
                for i in 0..N {
                    st.phi_f[i] = [phi[i]; 2];
                }
                st.y_f = [y; 2];
            }
            let mut phi_f = [0.0f32; N];
            for i in 0..N {
                phi_f[i] = push(&mut st.phi_f[i], phi[i], self.pole_f);
            }
            let y_f = push(&mut st.y_f, y, self.pole_f);
            let settled = (k - d - 2) as u32 >= self.settle;
            if settled && a.moving && b.moving && !a.saturated && !b.saturated {
                let hold = a.accel_m_per_s2.min(b.accel_m_per_s2) < self.gain_a;
                self.update(st, &phi_f, y_f, hold);
            }
            if self.observer {
                let mut pred = 0.0;
                for i in 0..N {
                    pred += st.theta[i] * phi[i];
                }
                d_hat = push(&mut st.obs, y - pred, self.pole_o);
            }
        }
        st.x2 = st.x1;
        st.x1 = m.x_m;

        // the model along the desired motion over the slot the command acts in
        let v_bar = r.v_m_per_s + (d as f32 + 0.5) * r.a_m_per_s2 * dt;
        let s = self.stribeck(v_bar);
        let decay = exp_neg(0.5 * dt * self.c / s);
        let f = self.advance(st, v_bar, 0.5 * dt, s, decay) + self.viscous * v_bar;
        self.advance(st, v_bar, 0.5 * dt, s, decay);
        let (fp, fm) = (f.max(0.0), f.min(0.0));
        let th = st.theta;
        let friction = th[1] * fp + th[2] * fm + th[3];
        let e1 = r.x_m - m.x_m;
        let de1 = r.v_m_per_s - m.v_m_per_s;
        let e2 = de1 + self.kappa * e1;
        let ff = th[0] * (r.a_m_per_s2 + self.kappa * de1);
        let fb = self.kappa * e2 + e1;
        let u = ff + fb + friction + d_hat;
        let applied = u.max(-self.u_max).min(self.u_max);
        st.ring[k % RING] = Slot {
            u_n: applied,
            f_plus_n: fp,
            f_minus_n: fm,
            moving: r.v_m_per_s.abs() > self.gain_v && e1.abs() <= self.gain_e,
            saturated: applied != u,
            accel_m_per_s2: r.a_m_per_s2.abs(),
        };
        st.k = st.k.saturating_add(1);
        let out = [ff, fb, friction, d_hat, th[0], th[1], th[2], th[3]];
        let n = terms.len().min(8);
        terms[..n].copy_from_slice(&out[..n]);
        u
    }

    fn state_is_finite(&self, s: &Self::State) -> bool {
        s.forces.iter().all(|v| v.is_finite())
            && s.theta.iter().all(|v| v.is_finite())
            && s.obs[1].is_finite()
            && s.y_f[1].is_finite()
    }
}

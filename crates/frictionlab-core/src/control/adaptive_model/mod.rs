//! The adaptive model-based compensator: the identified dynamic model run as the model-based
//! compensator runs it, with the few parameters a machine changes estimated online, and an
//! observer for what remains (docs/controllers.md, "The adaptive model-based compensator").
//!
//! `u_k = m̂ (ẍ_d + κ ė₁) + κ e₂ + e₁ + λ̂⁺ F⁺ + λ̂⁻ F⁻ + F̂₀ + Σ_h â_h cos(2πh x/L) + b̂_h sin(2πh x/L) + d̂`
//!
//! * `F = F⁺ + F⁻` is the identified model's force (any registry model, with its terms), its states
//!   advanced along the **desired** motion over the sample slot the command will be applied in:
//!   with `d` samples of delay between the command and the plant, the slot `k + d`, at the
//!   extrapolated mean velocity `v̄ = ẋ_d + ẍ_d (d + ½) T` (d = 0: the model-based compensator's
//!   desired drive, bit for bit). `F⁺ = max(F, 0)`, `F⁻ = min(F, 0)`: a level per direction.
//! * **The regression** is the zero-order-hold plant's exact identity: with the force `U_j` held over
//!   the slot `[t_j, t_{j+1}]`, `x_{k+1} − 2x_k + x_{k−1} = T²/(2m) (U_{k−1} + U_k) − (T²/m) F̄_k`, `F̄_k`
//!   the triangle-weighted mean of the friction around `t_k`. So at sample `k` (`x_k` measured)
//!   `y = (U_{k−2} + U_{k−1})/2 = θᵀφ`, `φ = [Δ²x_{k−1}/T², F̄⁺, F̄⁻, 1, cos, sin …]`, `F̄±` the mean
//!   of the two slots' model forces, the map's regressors at the measured `x_{k−1}`. No velocity
//!   enters: the second difference of the measured position, and only after both sides pass the
//!   same low-pass `H` (second order, bandwidth `ω_f`), which takes the encoder's noise from
//!   `q √6/T²` to about `q ω_f²`.
//! * **The law**: recursive least squares on the filtered pair with forgetting `λ` a sample,
//!   projection of each estimate into its physical bounds, the covariance's diagonal capped at its
//!   initial value (no wind-up where the data carry no information), and **learning gated**: no
//!   update unless both slots of the pair moved (`|ẋ_d| > v_gate`) with the stage following
//!   (`|e₁| ≤ e_gate`) and neither was saturated, once the filters have run five time constants; the mass is held (the others learned alone, on
//!   `y − m̂ φ₀`) while the desired acceleration is below `a_gate`, the position's noise after the filter.
//! * **The observer** for what the adapted model misses: `d̂ = Q r`, `r = y − θ̂ᵀφ` (unfiltered), `Q`
//!   the same second-order low-pass at bandwidth `W`. Its input is what the plant felt (the
//!   command `d` samples back, clipped at `u_max` if the drive clips), so it sees no disturbance
//!   where there is none: neither the delay nor the sampling enter it as a false residual.
//!
//! The step is allocation-free; its state is fixed arrays.

mod estimator;
mod single;

pub use estimator::{LowPass2, Rls, RlsRule};
pub use single::{AdaptiveModelF32, AdaptiveModelF32State};

use super::model_based::{advance_model, MAX_MODEL_STATES};
use super::{eq20_feedback, Controller, Measurement, Setpoint};
use crate::error::{check, ParamError};
use crate::friction::FrictionModel;
use crate::math;

/// The most estimates: the mass, two levels, the offset, and [`MAX_HARMONICS`] harmonics' two
/// coefficients each.
pub const MAX_ESTIMATES: usize = 4 + 2 * MAX_HARMONICS;
/// The most harmonics of the position map the estimator adapts.
pub const MAX_HARMONICS: usize = 2;
/// The most samples of delay between the command and the plant the compensator accounts for.
pub const MAX_DELAY: usize = 8;
const RING: usize = MAX_DELAY + 2;

/// The estimates' order in [`AdaptiveModelState::estimates`].
pub const ESTIMATE_NAMES: [&str; MAX_ESTIMATES] = [
    "mass_kg",
    "level_plus",
    "level_minus",
    "offset_n",
    "map_cos_1_n",
    "map_cos_2_n",
    "map_sin_1_n",
    "map_sin_2_n",
];

/// The compensator's gains and the estimator's rule (module docs). Every field is validated by
/// [`AdaptiveModel::new`], named in its error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveModelParams {
    /// m₀, the identified mass the mass estimate starts from \[kg\].
    pub mass_kg: f64,
    /// κ of eqs. (19)–(20) \[1/s\].
    pub kappa: f64,
    /// d, the samples of delay between the command and the plant (≤ [`MAX_DELAY`]).
    pub delay_samples: u32,
    /// ω_f, the regression filter's bandwidth \[rad/s\] (< π/T).
    pub filter_rad_per_s: f64,
    /// λ, the forgetting factor a sample, in (0, 1].
    pub forgetting: f64,
    /// The initial covariance's scale (> 0): the estimates' initial standard deviations are `gain`
    /// times `m₀`, 1 (each level), the offset's bound and the map's bound.
    pub gain: f64,
    /// σ, the regression's residual the estimator expects (its noise and the model's misfit) \[N\]
    /// (> 0): the scale of the law's denominator `λ σ² + φᵀ P φ`; a smaller σ learns faster.
    pub residual_n: f64,
    /// The mass estimate's bounds \[kg\], `0 < lo ≤ m₀ ≤ hi`.
    pub mass_bounds_kg: [f64; 2],
    /// Each level's bounds, `0 ≤ lo ≤ 1 ≤ hi`.
    pub level_bounds: [f64; 2],
    /// |F̂₀| ≤ this \[N\] (0: no offset estimated).
    pub offset_max_n: f64,
    /// v_gate: nothing is learned unless the desired speed exceeds it \[m/s\] (≥ 0).
    pub excitation_m_per_s: f64,
    /// e_gate: nothing is learned while the tracking error exceeds it \[m\] (> 0): the friction
    /// regressor is the model along the *desired* motion, the plant's only while the stage follows.
    pub error_gate_m: f64,
    /// a_gate: the mass is held (the others learned alone) while the desired acceleration of either
    /// slot is below it \[m/s²\] (≥ 0): where the acceleration is within the position's noise and
    /// quantisation after the filter (about `ω_f² δ`), it carries no information on the mass. (The
    /// desired acceleration, not the measured one: a quantisation spike would pass a gate on that.)
    pub mass_gate_m_per_s2: f64,
    /// W, the observer's bandwidth \[rad/s\] (0: no observer; < π/T).
    pub observer_rad_per_s: f64,
    /// The drive's force limit \[N\] (infinite: none): the command is clipped to it in what the
    /// estimator and the observer take as applied, and no sample that hit it is learned from.
    pub u_max_n: f64,
    /// L, the position map's period \[m\] (with `map_harmonics` > 0).
    pub map_period_m: f64,
    /// How many harmonics of the map are adapted (≤ [`MAX_HARMONICS`]; 0: none).
    pub map_harmonics: u32,
    /// Each map coefficient's bound \[N\].
    pub map_max_n: f64,
}

impl AdaptiveModelParams {
    /// κ = 200 and m₀ = 1 kg with the rule's other values at a 10 kHz loop without delay.
    pub fn paper() -> Self {
        Self {
            mass_kg: 1.0,
            kappa: 200.0,
            delay_samples: 0,
            filter_rad_per_s: 1000.0,
            forgetting: 1.0 - 1e-4 / 2.0,
            gain: 0.5,
            residual_n: 0.05,
            mass_bounds_kg: [0.5, 3.0],
            level_bounds: [0.25, 4.0],
            offset_max_n: 0.5,
            excitation_m_per_s: 1e-5,
            error_gate_m: 1e-6,
            mass_gate_m_per_s2: 0.0,
            observer_rad_per_s: 0.0,
            u_max_n: f64::INFINITY,
            map_period_m: 0.0,
            map_harmonics: 0,
            map_max_n: 0.0,
        }
    }

    /// How many estimates the rule adapts: the mass, two levels, the offset, 2 per harmonic.
    pub fn estimates(&self) -> usize {
        4 + 2 * self.map_harmonics as usize
    }

    /// Whether the sample period `t` carries the filter's and the observer's bandwidths (`ω T < π`).
    pub fn discretisable(&self, t: f64) -> bool {
        t > 0.0
            && self.filter_rad_per_s * t < core::f64::consts::PI
            && self.observer_rad_per_s * t < core::f64::consts::PI
    }
}

/// The terms both forms report: four forces (summing to the command), then the estimates.
pub(crate) const TERM_NAMES: [&str; 8] = [
    "feedforward",
    "feedback",
    "friction",
    "disturbance",
    "mass_estimate_kg",
    "level_plus",
    "level_minus",
    "offset_n",
];

/// The compensator: its rule and the friction model it carries.
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptiveModel<F> {
    p: AdaptiveModelParams,
    model: F,
    lo: [f64; MAX_ESTIMATES],
    hi: [f64; MAX_ESTIMATES],
    p0: [f64; MAX_ESTIMATES],
}

/// What one sample slot was given: the force applied (clipped), the model's force split by
/// direction, whether it may be learned from (the desired motion moved and the stage followed it)
/// and whether the command saturated; in the law's float type (`f32` for [`AdaptiveModelF32`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Slot<T = f64> {
    pub u_n: T,
    pub f_plus_n: T,
    pub f_minus_n: T,
    pub moving: bool,
    pub saturated: bool,
    /// |ẍ_d| of the slot \[m/s²\]
    pub accel_m_per_s2: T,
}

/// The model's states and modes, the estimator's and the observer's filters, the slots' ring and
/// the last two measured positions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveModelState<M> {
    pub z: [f64; MAX_MODEL_STATES],
    pub modes: [M; MAX_MODEL_STATES],
    pub rls: Rls,
    /// the filtered regressors and the filtered force
    pub phi_f: [LowPass2; MAX_ESTIMATES],
    pub y_f: LowPass2,
    pub observer: LowPass2,
    pub ring: [Slot; RING],
    /// samples since the start
    pub k: u64,
    x1: f64,
    x2: f64,
    /// the sample period the poles were computed for, and `(e^{−ω_f T}, e^{−W T})`
    sample_s: f64,
    poles: (f64, f64),
}

impl<M> AdaptiveModelState<M> {
    /// The estimates, in [`ESTIMATE_NAMES`]' order.
    pub fn estimates(&self) -> &[f64; MAX_ESTIMATES] {
        &self.rls.theta
    }
}

fn bounds(field: &'static str, b: [f64; 2], at: f64, min: f64) -> Result<(), ParamError> {
    check::finite(field, b[0])?;
    check::finite(field, b[1])?;
    if !(b[0] >= min) {
        return Err(ParamError::at(
            field,
            0,
            b[0],
            "the lower bound is below the least physical value",
        ));
    }
    if !(b[0] <= at && at <= b[1]) {
        return Err(ParamError::at(
            field,
            1,
            b[1],
            "the bounds must hold the starting value (lo <= start <= hi)",
        ));
    }
    Ok(())
}

impl<F: FrictionModel> AdaptiveModel<F> {
    /// Validates every field (the error names it) and the model's size.
    pub fn new(model: F, p: AdaptiveModelParams) -> Result<Self, ParamError> {
        check::positive("mass_kg", p.mass_kg)?;
        check::positive("kappa", p.kappa)?;
        if p.delay_samples as usize > MAX_DELAY {
            return Err(ParamError::new("delay_samples", p.delay_samples as f64, "at most 8"));
        }
        check::positive("filter_rad_per_s", p.filter_rad_per_s)?;
        if !(p.forgetting > 0.0 && p.forgetting <= 1.0) {
            return Err(ParamError::new("forgetting", p.forgetting, "must lie in (0, 1]"));
        }
        check::positive("gain", p.gain)?;
        check::positive("residual_n", p.residual_n)?;
        bounds("mass_bounds_kg", p.mass_bounds_kg, p.mass_kg, f64::MIN_POSITIVE)?;
        bounds("level_bounds", p.level_bounds, 1.0, 0.0)?;
        check::non_negative("offset_max_n", p.offset_max_n)?;
        check::non_negative("excitation_m_per_s", p.excitation_m_per_s)?;
        check::positive("error_gate_m", p.error_gate_m)?;
        check::non_negative("mass_gate_m_per_s2", p.mass_gate_m_per_s2)?;
        check::non_negative("observer_rad_per_s", p.observer_rad_per_s)?;
        if !(p.u_max_n > 0.0) {
            return Err(ParamError::new(
                "u_max_n",
                p.u_max_n,
                "must be > 0 (infinite: no limit)",
            ));
        }
        if p.map_harmonics as usize > MAX_HARMONICS {
            return Err(ParamError::new("map_harmonics", p.map_harmonics as f64, "at most 2"));
        }
        if p.map_harmonics > 0 {
            check::positive("map_period_m", p.map_period_m)?;
            check::positive("map_max_n", p.map_max_n)?;
        }
        let size = model.states().max(model.modes());
        if size > MAX_MODEL_STATES {
            return Err(ParamError::new(
                "friction model",
                size as f64,
                "has more states or modes than the compensator holds (16)",
            ));
        }
        let (mut lo, mut hi, mut p0) = ([0.0; MAX_ESTIMATES], [0.0; MAX_ESTIMATES], [0.0; MAX_ESTIMATES]);
        let h = p.map_harmonics as usize;
        lo[..4].copy_from_slice(&[
            p.mass_bounds_kg[0],
            p.level_bounds[0],
            p.level_bounds[0],
            -p.offset_max_n,
        ]);
        hi[..4].copy_from_slice(&[
            p.mass_bounds_kg[1],
            p.level_bounds[1],
            p.level_bounds[1],
            p.offset_max_n,
        ]);
        let sd = [p.gain * p.mass_kg, p.gain, p.gain, p.gain * p.offset_max_n];
        for i in 0..4 {
            p0[i] = sd[i] * sd[i];
        }
        for i in 4..4 + 2 * h {
            lo[i] = -p.map_max_n;
            hi[i] = p.map_max_n;
            p0[i] = (p.gain * p.map_max_n) * (p.gain * p.map_max_n);
        }
        Ok(Self { p, model, lo, hi, p0 })
    }

    pub fn params(&self) -> &AdaptiveModelParams {
        &self.p
    }

    pub fn model(&self) -> &F {
        &self.model
    }

    #[inline]
    fn advance(&self, z: &mut [f64; MAX_MODEL_STATES], modes: &mut [F::Mode; MAX_MODEL_STATES], v: f64, dt: f64) {
        advance_model(&self.model, z, modes, v, dt)
    }

    /// The map's regressors at `x` into `phi[4..]`.
    #[inline]
    fn map_regressors(&self, x: f64, phi: &mut [f64; MAX_ESTIMATES]) {
        let h = self.p.map_harmonics as usize;
        if h == 0 {
            return;
        }
        let w = 2.0 * core::f64::consts::PI * x / self.p.map_period_m;
        let (c1, s1) = (math::cos(w), math::sin(w));
        let (mut c, mut s) = (c1, s1);
        for i in 0..h {
            phi[4 + i] = c;
            phi[4 + h + i] = s;
            let c_next = c * c1 - s * s1;
            s = s * c1 + c * s1;
            c = c_next;
        }
    }

    /// Whether the sample period `t` carries the filter's and the observer's bandwidths (`ω T < π`).
    pub fn discretisable(&self, t: f64) -> bool {
        self.p.discretisable(t)
    }
}

impl<F: FrictionModel> Controller for AdaptiveModel<F> {
    type State = AdaptiveModelState<F::Mode>;

    fn initial_state(&self) -> Self::State {
        let mut theta = [0.0; MAX_ESTIMATES];
        theta[..3].copy_from_slice(&[self.p.mass_kg, 1.0, 1.0]);
        AdaptiveModelState {
            z: [0.0; MAX_MODEL_STATES],
            modes: [self.model.rest_mode(); MAX_MODEL_STATES],
            rls: Rls::new(theta, &self.p0),
            phi_f: [LowPass2::default(); MAX_ESTIMATES],
            y_f: LowPass2::default(),
            observer: LowPass2::default(),
            ring: [Slot::default(); RING],
            k: 0,
            x1: 0.0,
            x2: 0.0,
            sample_s: 0.0,
            poles: (0.0, 0.0),
        }
    }

    fn term_names(&self) -> &'static [&'static str] {
        &TERM_NAMES
    }

    fn step(&self, s: &mut Self::State, m: &Measurement, r: &Setpoint, dt: f64, terms: &mut [f64]) -> f64 {
        let p = &self.p;
        let n = self.model.states();
        let ne = p.estimates();
        let d = p.delay_samples as usize;
        if dt != s.sample_s {
            if !self.discretisable(dt) {
                return f64::NAN; // a bandwidth beyond the Nyquist rate of this sample period
            }
            s.sample_s = dt;
            s.poles = (
                math::exp(-p.filter_rad_per_s * dt),
                math::exp(-p.observer_rad_per_s * dt),
            );
        }
        if s.k == 0 {
            // the model sees the position and the time of the slot the first command is applied in
            self.model.place(
                m.t_s + d as f64 * dt,
                r.x_m + r.v_m_per_s * d as f64 * dt,
                &mut s.z[..n],
            );
            s.x1 = m.x_m;
            s.x2 = m.x_m;
        }

        // the regression at t_{k−1}, once both slots around it were given commands
        let mut d_hat = 0.0;
        if s.k >= d as u64 + 2 {
            let a = s.ring[(s.k as usize - 2 - d) % RING];
            let b = s.ring[(s.k as usize - 1 - d) % RING];
            let y = 0.5 * (a.u_n + b.u_n);
            let mut phi = [0.0; MAX_ESTIMATES];
            phi[0] = (m.x_m - 2.0 * s.x1 + s.x2) / (dt * dt);
            phi[1] = 0.5 * (a.f_plus_n + b.f_plus_n);
            phi[2] = 0.5 * (a.f_minus_n + b.f_minus_n);
            phi[3] = if p.offset_max_n > 0.0 { 1.0 } else { 0.0 };
            self.map_regressors(s.x1, &mut phi);
            let (pf, po) = s.poles;
            if s.k == d as u64 + 2 {
                for i in 0..ne {
                    s.phi_f[i] = LowPass2::at(phi[i]);
                }
                s.y_f = LowPass2::at(y);
            }
            let mut phi_f = [0.0; MAX_ESTIMATES];
            for i in 0..ne {
                phi_f[i] = s.phi_f[i].push(phi[i], pf);
            }
            let y_f = s.y_f.push(y, pf);
            // the filters start on the first pair, not on its history: five of their time constants
            // pass before they are learned from
            let settled = (s.k - d as u64 - 2) as f64 * dt * p.filter_rad_per_s >= 5.0;
            if settled && a.moving && b.moving && !a.saturated && !b.saturated {
                let rule = RlsRule {
                    n: ne,
                    forgetting: p.forgetting,
                    residual_variance: p.residual_n * p.residual_n,
                    lo: &self.lo,
                    hi: &self.hi,
                    p_max: &self.p0,
                };
                let from = usize::from(a.accel_m_per_s2.min(b.accel_m_per_s2) < p.mass_gate_m_per_s2);
                s.rls.update(&phi_f, y_f, &rule, from);
            }
            if p.observer_rad_per_s > 0.0 {
                d_hat = s.observer.push(y - s.rls.predict(&phi, ne), po);
            }
        }
        s.x2 = s.x1;
        s.x1 = m.x_m;

        // the model along the desired motion, over the slot this command is applied in
        let v_bar = r.v_m_per_s + (d as f64 + 0.5) * r.a_m_per_s2 * dt;
        self.advance(&mut s.z, &mut s.modes, v_bar, 0.5 * dt);
        let f = self.model.friction(v_bar, &s.z[..n]);
        self.advance(&mut s.z, &mut s.modes, v_bar, 0.5 * dt);
        let (fp, fm) = (f.max(0.0), f.min(0.0));
        let th = &s.rls.theta;
        let mut friction = th[1] * fp + th[2] * fm + th[3];
        if p.map_harmonics > 0 {
            let mut phi = [0.0; MAX_ESTIMATES];
            self.map_regressors(r.x_m + r.v_m_per_s * (d as f64 + 0.5) * dt, &mut phi);
            for i in 4..ne {
                friction += th[i] * phi[i];
            }
        }
        let (ff, fb, _) = eq20_feedback(th[0], p.kappa, m, r);
        let u = ff + fb + friction + d_hat;
        let applied = u.max(-p.u_max_n).min(p.u_max_n);
        s.ring[s.k as usize % RING] = Slot {
            u_n: applied,
            f_plus_n: fp,
            f_minus_n: fm,
            moving: r.v_m_per_s.abs() > p.excitation_m_per_s && (r.x_m - m.x_m).abs() <= p.error_gate_m,
            saturated: applied != u,
            accel_m_per_s2: r.a_m_per_s2.abs(),
        };
        s.k += 1;
        terms[0] = ff;
        terms[1] = fb;
        terms[2] = friction;
        terms[3] = d_hat;
        terms[4] = th[0];
        terms[5] = th[1];
        terms[6] = th[2];
        terms[7] = th[3];
        u
    }

    fn state_is_finite(&self, s: &Self::State) -> bool {
        s.z[..self.model.states()].iter().all(|v| v.is_finite())
            && s.rls.is_finite(self.p.estimates())
            && s.observer.s2.is_finite()
            && s.y_f.s2.is_finite()
    }
}

#[cfg(test)]
mod tests;

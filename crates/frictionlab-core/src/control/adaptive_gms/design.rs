//! The compensator as a user designs it: normalised gains, from which the gains the laws use
//! (Γ_slip, Γ_stick, σ_θ) are derived here, once, for every layer above (the simulation, the Python
//! front, a drive).
//!
//! * Γ_slip, per block, is `γ_slip · D G⁻¹ D` ([`GammaShape::Whitened`], the default) with G the
//!   Gram matrix of the normalised monomials `(w/v_ref)^(j−1)` on 2001 evenly spaced speeds of Ω,
//!   `v_ref` the top of Ω and `D = diag(v_ref^−(j−1))`: every direction of β then adapts at about
//!   `γ_slip/κ` per second of slipping. Or `γ_slip · D²` ([`GammaShape::Diagonal`]).
//! * Γ_stick = `γ_stick / deflection_ref²`.
//! * σ_θ is set so that the fastest leakage, `σ_θ · max(Γ_stick, λ_max(Γ_slip))`, equals
//!   `theta_leak_per_s`.

use super::linalg::{spd_inverse, symmetric_eigen};
use super::params::{check_order, check_speed_interval};
use super::{AdaptiveGmsParams, StickRegressor, MAX_BLOCKS, MAX_ORDER};
use crate::error::{check, ParamError};

/// How Γ_slip is shaped from the normalised gain `γ_slip` (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GammaShape {
    /// `γ_slip · D G⁻¹ D`: equal convergence rates in every direction of β.
    #[default]
    Whitened,
    /// `γ_slip · D²`: one gain per component.
    Diagonal,
}

/// The default ρ: below 2 sin(π/10) = 0.618, the limit of a velocity feedback through two samples of
/// delay (see [`AdaptiveGms::robust_gain_at`](super::AdaptiveGms::robust_gain_at)).
pub const ROBUST_SLOPE_RATIO: f64 = 0.5;

/// How many evenly spaced speeds of Ω the whitening Gram matrix is taken over.
const GRAM_POINTS: usize = 2001;

/// The compensator's design: [`AdaptiveGmsParams`] with the adaptation gains given normalised.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveGmsDesign {
    pub blocks: usize,
    pub order: usize,
    pub kappa: f64,
    pub eta_delta: f64,
    pub robust_a: f64,
    pub robust_b: f64,
    pub robust_gain_max: f64,
    /// ρ of [`AdaptiveGmsParams::robust_slope_ratio`].
    pub robust_slope_ratio: f64,
    pub gamma_m: f64,
    pub sigma_m: f64,
    pub gamma_delta: f64,
    pub sigma_delta: f64,
    /// γ_slip: about the rate [1/s] at which each direction of β adapts, times κ.
    pub gamma_slip: f64,
    pub gamma_slip_shape: GammaShape,
    /// γ_stick, normalised by `deflection_ref_m²`.
    pub gamma_stick: f64,
    pub deflection_ref_m: f64,
    /// The fastest leakage rate of θ̂ [1/s] (sets σ_θ).
    pub theta_leak_per_s: f64,
    pub speed_interval_m_per_s: (f64, f64),
    pub stick_regressor: StickRegressor,
    /// The known set ([`AdaptiveGmsParams::mass_range_kg`] and the fields after it): m̂'s range,
    /// Δ̂'s and k̂_i's upper bounds, and each block's largest slip force \[N\], which sets
    /// `theta_slip_radius = slip_force_max_n / √γ_slip` (with the whitened Γ_slip: the block's RMS
    /// slip force over Ω; with the diagonal one: the root sum of squares of the monomials' terms at
    /// the top of Ω).
    pub mass_range_kg: (f64, f64),
    pub delta_max_n: f64,
    pub stiffness_max_n_per_m: f64,
    pub slip_force_max_n: f64,
    /// [`AdaptiveGmsParams::u_max_n`].
    pub u_max_n: f64,
    pub initial_mass_kg: f64,
    pub initial_delta_n: f64,
    pub initial_stiffness_n_per_m: [f64; MAX_BLOCKS],
    pub initial_beta: [f64; MAX_ORDER],
    /// [`AdaptiveGmsParams::velocity_filter_rad_per_s`] (0: none, the paper's).
    pub velocity_filter_rad_per_s: f64,
}

impl AdaptiveGmsDesign {
    /// The paper's κ = 200 and η_Δ = 2000 (48), Table I's initial estimates (k̂ = 1.5 k,
    /// β̂ = [0.3, 0, 0, 0], N = n = 4, m̂ = 1 kg), Ω = [1.7e-5, 5.3e-3] m/s, and the documented gains:
    /// γ_slip = γ_stick = γ_m = γ_Δ = 1e3 with whitened Γ_slip, deflection_ref = 0.1 mm, leakage
    /// 1e-3 /s, σ_m = 1e-7, σ_Δ = 1e-2, robust gain `1000 + 100 t` capped at 1e4 and by the sampled
    /// loop's slope limit with ρ = 0.5; the known set: m̂ ∈ [0.5, 2] kg (a factor of two either way
    /// of the mass it is given), Δ̂ ≤ 1 N and each block's slip force ≤ 1 N (about the stage's whole
    /// static friction, four times a block's), k̂_i ≤ 1e5 N/m (ten times the stiffest initial estimate).
    pub fn paper() -> Self {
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
            robust_slope_ratio: ROBUST_SLOPE_RATIO,
            gamma_m: 1e3,
            sigma_m: 1e-7,
            gamma_delta: 1e3,
            sigma_delta: 1e-2,
            gamma_slip: 1e3,
            gamma_slip_shape: GammaShape::Whitened,
            gamma_stick: 1e3,
            deflection_ref_m: 1e-4,
            theta_leak_per_s: 1e-3,
            speed_interval_m_per_s: (1.7e-5, 5.3e-3),
            stick_regressor: StickRegressor::DisplacementSinceStick,
            mass_range_kg: (0.5, 2.0),
            delta_max_n: 1.0,
            stiffness_max_n_per_m: 1e5,
            slip_force_max_n: 1.0,
            u_max_n: f64::INFINITY,
            initial_mass_kg: 1.0,
            initial_delta_n: 0.0,
            initial_stiffness_n_per_m: k0,
            initial_beta: b0,
            velocity_filter_rad_per_s: 0.0,
        }
    }

    /// The gains the laws use, derived as the module docs say, and validated
    /// ([`AdaptiveGmsParams::validate`]).
    ///
    /// ```
    /// use frictionlab_core::control::{AdaptiveGmsDesign, GammaShape};
    /// let mut d = AdaptiveGmsDesign::paper();
    /// d.gamma_slip_shape = GammaShape::Diagonal;
    /// let p = d.params().unwrap();
    /// assert_eq!(p.gamma_theta_stick, 1e3 / 1e-8);
    /// assert!((p.gamma_theta_slip[1][1] - 1e3 / 5.3e-3f64.powi(2)).abs() < 1e-9 * p.gamma_theta_slip[1][1]);
    /// // the fastest leakage is theta_leak_per_s
    /// assert!((p.sigma_theta * p.gamma_theta_slip[3][3] - 1e-3).abs() < 1e-15);
    /// ```
    pub fn params(&self) -> Result<AdaptiveGmsParams, ParamError> {
        check_order(self.order)?;
        check::positive("gamma_slip", self.gamma_slip)?;
        check::positive("gamma_stick", self.gamma_stick)?;
        check::positive("deflection_ref_m", self.deflection_ref_m)?;
        check::non_negative("theta_leak_per_s", self.theta_leak_per_s)?;
        check_speed_interval(self.speed_interval_m_per_s)?;
        if !(self.slip_force_max_n > 0.0) {
            return Err(ParamError::new(
                "slip_force_max_n",
                self.slip_force_max_n,
                "must be > 0 (infinite for no bound)",
            ));
        }
        let (lo, vref) = self.speed_interval_m_per_s;
        let n = self.order;
        // D = diag(v_ref^-(j-1)), by repeated division (no powi without std)
        let mut d = [0.0; MAX_ORDER];
        d[0] = 1.0;
        for j in 1..n {
            d[j] = d[j - 1] / vref;
        }
        let mut gamma_slip = [[0.0; MAX_ORDER]; MAX_ORDER];
        match self.gamma_slip_shape {
            GammaShape::Diagonal => {
                for j in 0..n {
                    gamma_slip[j][j] = self.gamma_slip * d[j] * d[j];
                }
            }
            GammaShape::Whitened => {
                let inv = spd_inverse(&gram_of_monomials(lo / vref, n), n).ok_or(ParamError::new(
                    "order",
                    n as f64,
                    "the monomials' Gram matrix on Ω is not invertible at this order",
                ))?;
                for j in 0..n {
                    for l in 0..n {
                        gamma_slip[j][l] = self.gamma_slip * d[j] * inv[j][l] * d[l];
                    }
                }
                for j in 0..n {
                    for l in 0..j {
                        let m = 0.5 * (gamma_slip[j][l] + gamma_slip[l][j]);
                        gamma_slip[j][l] = m;
                        gamma_slip[l][j] = m;
                    }
                }
            }
        }
        let gamma_stick = self.gamma_stick / (self.deflection_ref_m * self.deflection_ref_m);
        let (_, lambda) = symmetric_eigen(&gamma_slip, n);
        let fastest = lambda[..n].iter().fold(gamma_stick, |a, &b| a.max(b));
        let p = AdaptiveGmsParams {
            blocks: self.blocks,
            order: self.order,
            kappa: self.kappa,
            eta_delta: self.eta_delta,
            robust_a: self.robust_a,
            robust_b: self.robust_b,
            robust_gain_max: self.robust_gain_max,
            robust_slope_ratio: self.robust_slope_ratio,
            gamma_m: self.gamma_m,
            sigma_m: self.sigma_m,
            gamma_delta: self.gamma_delta,
            sigma_delta: self.sigma_delta,
            sigma_theta: self.theta_leak_per_s / fastest,
            gamma_theta_stick: gamma_stick,
            gamma_theta_slip: gamma_slip,
            speed_interval_m_per_s: self.speed_interval_m_per_s,
            stick_regressor: self.stick_regressor,
            mass_range_kg: self.mass_range_kg,
            delta_max_n: self.delta_max_n,
            stiffness_max_n_per_m: self.stiffness_max_n_per_m,
            theta_slip_radius: self.slip_force_max_n / crate::math::sqrt(self.gamma_slip),
            u_max_n: self.u_max_n,
            initial_mass_kg: self.initial_mass_kg,
            initial_delta_n: self.initial_delta_n,
            initial_stiffness_n_per_m: self.initial_stiffness_n_per_m,
            initial_beta: self.initial_beta,
            velocity_filter_rad_per_s: self.velocity_filter_rad_per_s,
        };
        p.validate()?;
        Ok(p)
    }
}

/// One field of a design, as the layers above read and set it by name (the Python front's defaults
/// and keywords, the C ABI's layout check): the design's fields are listed once, in
/// [`AdaptiveGmsDesign::fields`].
#[derive(Debug)]
pub enum DesignField<'a> {
    /// A count (`blocks`, `order`).
    Count(&'a mut usize),
    /// A real number (`f64::INFINITY` where unbounded).
    Real(&'a mut f64),
    /// A `(low, high)` pair.
    Range(&'a mut (f64, f64)),
    Shape(&'a mut GammaShape),
    Regressor(&'a mut StickRegressor),
    /// One value per block (the first `blocks` are used).
    PerBlock(&'a mut [f64; MAX_BLOCKS]),
    /// One value per polynomial coefficient (the first `order` are used).
    PerOrder(&'a mut [f64; MAX_ORDER]),
}

/// How many fields a design has.
pub const DESIGN_FIELDS: usize = 29;

macro_rules! design_fields {
    ($d:expr; $($f:ident: $kind:ident),* $(,)?) => {{
        // every field named: a field added to the struct and not here does not compile
        let AdaptiveGmsDesign { $($f),* } = $d;
        [$((stringify!($f), DesignField::$kind($f))),*]
    }};
}

impl AdaptiveGmsDesign {
    /// Every field, in the struct's order, by name: the one list the Python front and the C ABI's
    /// check read the design's names, kinds and defaults (of [`paper`](Self::paper)) from.
    pub fn fields(&mut self) -> [(&'static str, DesignField<'_>); DESIGN_FIELDS] {
        design_fields!(self;
            blocks: Count, order: Count, kappa: Real, eta_delta: Real, robust_a: Real, robust_b: Real,
            robust_gain_max: Real, robust_slope_ratio: Real, gamma_m: Real, sigma_m: Real, gamma_delta: Real,
            sigma_delta: Real, gamma_slip: Real, gamma_slip_shape: Shape, gamma_stick: Real,
            deflection_ref_m: Real, theta_leak_per_s: Real, speed_interval_m_per_s: Range,
            stick_regressor: Regressor, mass_range_kg: Range, delta_max_n: Real, stiffness_max_n_per_m: Real,
            slip_force_max_n: Real, u_max_n: Real, initial_mass_kg: Real, initial_delta_n: Real,
            initial_stiffness_n_per_m: PerBlock, initial_beta: PerOrder, velocity_filter_rad_per_s: Real,
        )
    }
}

impl GammaShape {
    /// The name the Python front and the docs use.
    pub const fn name(self) -> &'static str {
        match self {
            GammaShape::Whitened => "whitened",
            GammaShape::Diagonal => "diagonal",
        }
    }
    /// The shape of a name, or `None`.
    pub fn from_name(name: &str) -> Option<Self> {
        [GammaShape::Whitened, GammaShape::Diagonal]
            .into_iter()
            .find(|s| s.name() == name)
    }
}

impl StickRegressor {
    /// The name the Python front and the docs use.
    pub const fn name(self) -> &'static str {
        match self {
            StickRegressor::DisplacementSinceStick => "displacement",
            StickRegressor::EstimatedDeflection => "deflection",
        }
    }
    /// The regressor of a name, or `None`.
    pub fn from_name(name: &str) -> Option<Self> {
        [
            StickRegressor::DisplacementSinceStick,
            StickRegressor::EstimatedDeflection,
        ]
        .into_iter()
        .find(|s| s.name() == name)
    }
}

/// `G = AᵀA / M` with `A[k][j] = w_k^j`, `w_k` evenly spaced over `[w_lo, 1]` (M = [`GRAM_POINTS`]).
fn gram_of_monomials(w_lo: f64, n: usize) -> [[f64; MAX_ORDER]; MAX_ORDER] {
    let mut g = [[0.0; MAX_ORDER]; MAX_ORDER];
    let last = (GRAM_POINTS - 1) as f64;
    for k in 0..GRAM_POINTS {
        let w = w_lo + (1.0 - w_lo) * (k as f64 / last);
        let mut pw = [1.0; 2 * MAX_ORDER];
        for j in 1..2 * n {
            pw[j] = pw[j - 1] * w;
        }
        for j in 0..n {
            for l in 0..n {
                g[j][l] += pw[j + l];
            }
        }
    }
    for row in g.iter_mut().take(n) {
        for x in row.iter_mut().take(n) {
            *x /= GRAM_POINTS as f64;
        }
    }
    g
}

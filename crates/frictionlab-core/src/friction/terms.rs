//! Friction that depends on where and when, around any model: [`WithTerms`].
//!
//! `F = λ(t) F_model(v, z) + F₀ + δ_σ |v| + P(x)`, with
//! * `F₀`, a constant **force offset** (a cable, an inclined axis: a force on the plant, present at
//!   rest too, which the friction must hold);
//! * `δ_σ |v|`, the **viscous asymmetry**: the viscous level `σ₂ + δ_σ` moving forward and `σ₂ − δ_σ`
//!   backward. (An asymmetric *Coulomb* level is, while moving, a constant: `F_C⁺ sgn⁺ − F_C⁻ sgn⁻ =
//!   F̄_C sgn v + (F_C⁺ − F_C⁻)/2`, the same as an offset, so it is not a separate term: the offset is
//!   the parameterisation, and identification never fits both.)
//! * `P(x)`, a **position map** of period `L` (ripple, cogging, a screw's pitch error): either a
//!   harmonic series of any order, `Σ_k a_k cos(2πk x/L) + b_k sin(2πk x/L)`, or a periodic table of
//!   K ≥ 3 values at `x_j = j L/K`, interpolated by the periodic Catmull-Rom cubic (see [`MapKind`]);
//!   its values are in storage the caller provides (`M`: a `&'static [f64]` on a drive, a shared
//!   vector on a host), so the terms never allocate;
//! * `λ(t) = 1 + A (1 − e^{−t/τ}) + r t`, a **level that drifts** (warm-up: A < 0; wear: r), which
//!   scales every friction level of the model at once. For a bristle model that is σ₀, σ₁ and g(v)
//!   scaled together (the deflection's dynamics unchanged); for GMS the k_i, C and s(v).
//!
//! # Why a wrapper that carries the position and the time as states
//! The terms need the position and the time, which [`FrictionModel`]'s hooks do not see. Rather
//! than add them to every hook of every model, integrator and compensator, the wrapper keeps two
//! states of its own after the model's: the position it sees (rate `v`) and the time (rate 1).
//! Every integrator then runs it unchanged, and exactly: the position state integrates the same
//! velocity as the plant's own position, and RK4 and the constant-velocity advance integrate a
//! constant rate without error. [`FrictionModel::place`] sets both where a run starts (the
//! prescribed-motion path at its first sample, a plant's state at its position). The model-based
//! compensator, which integrates its model along the motion it follows, evaluates the map at that
//! motion's position. The terms add no mode and no switching: the map and the drift are smooth; the
//! asymmetry's kink at v = 0 is where every model already switches (a reversal).
use super::{FrictionModel, Label, Transition};
use crate::error::{check, ParamError};
use crate::math;

/// How a position map's values are read ([`Terms::map_values`]).
///
/// * `Harmonics`: `2n` values, `a_1 … a_n` then `b_1 … b_n`; evaluated by the angle-addition
///   recurrence (one sine and one cosine an evaluation, whatever the order; the recurrence's rounding
///   grows as k ε, 1e-13 relative at order 1000).
/// * `Table`: K ≥ 3 values `P_j = P(j L/K)`, j = 0 … K − 1, interpolated by the periodic
///   Catmull-Rom cubic: on `[x_j, x_{j+1}]`, with `s` the fraction of the interval,
///   `P = w₀ P_{j−1} + w₁ P_j + w₂ P_{j+1} + w₃ P_{j+2}`, `w₀ = (−s + 2s² − s³)/2`,
///   `w₁ = (2 − 5s² + 3s³)/2`, `w₂ = (s + 4s² − 3s³)/2`, `w₃ = (s³ − s²)/2` (indices modulo K). It
///   passes through every value, is linear in them (identification's least squares) and local (four
///   values a point), and has a continuous slope: the force on the plant is C¹ in the position, so
///   the RK4 step, whose error constant needs the force's derivatives, loses at most one order at a
///   knot it crosses (a kink would cost two), and no event is needed. Linear interpolation (what a
///   drive does with its table) would put a kink at every knot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapKind {
    Harmonics,
    Table,
}

/// The terms' parameters (see the module docs); [`Terms::none`] adds nothing. `M` holds the position
/// map's values ([`MapKind`]): any storage that reads as a slice.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Terms<M = &'static [f64]> {
    /// F₀ \[N\].
    pub offset_n: f64,
    /// δ_σ \[N s/m\].
    pub viscous_asymmetry_n_s_per_m: f64,
    /// L \[m\] (> 0 where the map has values).
    pub map_period_m: f64,
    /// How [`Self::map_values`] are read.
    pub map_kind: MapKind,
    /// The map's values \[N\] (none: no map).
    pub map_values: M,
    /// A (dimensionless; > −1).
    pub drift_amplitude: f64,
    /// τ \[s\] (> 0 where A ≠ 0).
    pub drift_time_constant_s: f64,
    /// r \[1/s\].
    pub drift_rate_per_s: f64,
}

impl Terms<&'static [f64]> {
    /// No term: the model alone.
    pub const fn none() -> Self {
        Self {
            offset_n: 0.0,
            viscous_asymmetry_n_s_per_m: 0.0,
            map_period_m: 0.0,
            map_kind: MapKind::Harmonics,
            map_values: &[],
            drift_amplitude: 0.0,
            drift_time_constant_s: 0.0,
            drift_rate_per_s: 0.0,
        }
    }
}

impl<M: AsRef<[f64]>> Terms<M> {
    /// These terms' scalars with `map_values` as the map's storage (no map: an empty one).
    pub fn with_map_values<N: AsRef<[f64]>>(&self, map_kind: MapKind, map_values: N) -> Terms<N> {
        Terms {
            offset_n: self.offset_n,
            viscous_asymmetry_n_s_per_m: self.viscous_asymmetry_n_s_per_m,
            map_period_m: self.map_period_m,
            map_kind,
            map_values,
            drift_amplitude: self.drift_amplitude,
            drift_time_constant_s: self.drift_time_constant_s,
            drift_rate_per_s: self.drift_rate_per_s,
        }
    }

    /// The harmonics of a series map (0 for a table or no map).
    pub fn map_harmonics(&self) -> usize {
        match self.map_kind {
            MapKind::Harmonics => self.map_values.as_ref().len() / 2,
            MapKind::Table => 0,
        }
    }

    /// Every value finite, the map's period > 0 and finite if it has values, a series an even count
    /// of values, a table at least 3, τ > 0 if A ≠ 0, A > −1.
    pub fn validate(&self) -> Result<(), ParamError> {
        check::finite("offset_n", self.offset_n)?;
        check::finite("viscous_asymmetry_n_s_per_m", self.viscous_asymmetry_n_s_per_m)?;
        check::finite("drift_rate_per_s", self.drift_rate_per_s)?;
        check::finite("drift_amplitude", self.drift_amplitude)?;
        let values = self.map_values.as_ref();
        let field = match self.map_kind {
            MapKind::Harmonics => "map_values",
            MapKind::Table => "map_table_n",
        };
        for (k, &v) in values.iter().enumerate() {
            check::finite(field, v).map_err(|e| ParamError::at(e.field, k, e.value, e.rule))?;
        }
        match self.map_kind {
            MapKind::Harmonics if values.len() % 2 != 0 => {
                return Err(ParamError::new(
                    "map_values",
                    values.len() as f64,
                    "a harmonic series holds a_1..a_n then b_1..b_n: an even count of values",
                ))
            }
            MapKind::Table if !values.is_empty() && values.len() < 3 => {
                return Err(ParamError::new(
                    "map_table_n",
                    values.len() as f64,
                    "a periodic table needs at least 3 points",
                ))
            }
            _ => {}
        }
        if !values.is_empty() {
            check::positive("map_period_m", self.map_period_m)?;
        }
        if self.drift_amplitude != 0.0 {
            check::positive("drift_time_constant_s", self.drift_time_constant_s)?;
        }
        if !(self.drift_amplitude > -1.0) {
            return Err(ParamError::new(
                "drift_amplitude",
                self.drift_amplitude,
                "must be > -1 (the drift factor f = 1 + A, the level's final scale, must be > 0)",
            ));
        }
        Ok(())
    }

    /// λ(t), the factor on the model's friction.
    #[inline]
    pub fn level(&self, t_s: f64) -> f64 {
        let mut l = 1.0 + self.drift_rate_per_s * t_s;
        if self.drift_amplitude != 0.0 {
            l += self.drift_amplitude * (1.0 - math::exp(-t_s / self.drift_time_constant_s));
        }
        l
    }

    /// P(x), the position map \[N\].
    #[inline]
    pub fn map(&self, x_m: f64) -> f64 {
        let values = self.map_values.as_ref();
        if values.is_empty() {
            return 0.0;
        }
        match self.map_kind {
            MapKind::Harmonics => harmonic_series(values, 2.0 * core::f64::consts::PI * x_m / self.map_period_m),
            MapKind::Table => periodic_catmull_rom(values, x_m / self.map_period_m),
        }
    }

    /// The force the terms add besides the scaled model: `F₀ + δ_σ|v| + P(x)`.
    #[inline]
    pub fn added(&self, v: f64, x_m: f64) -> f64 {
        self.offset_n + self.viscous_asymmetry_n_s_per_m * v.abs() + self.map(x_m)
    }

    /// Whether the terms add nothing.
    pub fn is_none(&self) -> bool {
        self.offset_n == 0.0
            && self.viscous_asymmetry_n_s_per_m == 0.0
            && self.map_values.as_ref().is_empty()
            && self.drift_amplitude == 0.0
            && self.drift_rate_per_s == 0.0
    }
}

/// `Σ_k a_k cos(k w) + b_k sin(k w)` over `values = a_1..a_n, b_1..b_n`, by angle addition.
#[inline]
fn harmonic_series(values: &[f64], w: f64) -> f64 {
    let n = values.len() / 2;
    let (c1, s1) = (math::cos(w), math::sin(w));
    let (mut c, mut s) = (c1, s1);
    let mut p = 0.0;
    for k in 0..n {
        p += values[k] * c + values[n + k] * s;
        let c_next = c * c1 - s * s1;
        s = s * c1 + c * s1;
        c = c_next;
    }
    p
}

/// The periodic Catmull-Rom cubic through `values` at `u` periods ([`MapKind::Table`]).
#[inline]
fn periodic_catmull_rom(values: &[f64], u: f64) -> f64 {
    let k = values.len();
    let pos = (u - math::floor(u)) * k as f64;
    let j0 = math::floor(pos);
    let s = pos - j0;
    // (u − ⌊u⌋)·K can round to K itself for u just below a whole number
    let j = (j0 as usize) % k;
    let at = |i: usize| values[(j + k + i - 1) % k];
    let (s2, s3) = (s * s, s * s * s);
    let w0 = 0.5 * (-s + 2.0 * s2 - s3);
    let w1 = 0.5 * (2.0 - 5.0 * s2 + 3.0 * s3);
    let w2 = 0.5 * (s + 4.0 * s2 - 3.0 * s3);
    let w3 = 0.5 * (s3 - s2);
    w0 * at(0) + w1 * at(1) + w2 * at(2) + w3 * at(3)
}

/// A friction model with [`Terms`] around it; two states after the model's: the position and the
/// time the terms see.
#[derive(Debug, Clone, PartialEq)]
pub struct WithTerms<F, M = &'static [f64]> {
    model: F,
    terms: Terms<M>,
}

impl<F: FrictionModel, M: AsRef<[f64]>> WithTerms<F, M> {
    /// `model` with `terms` (validated).
    pub fn new(model: F, terms: Terms<M>) -> Result<Self, ParamError> {
        terms.validate()?;
        Ok(Self { model, terms })
    }
    pub fn model(&self) -> &F {
        &self.model
    }
    pub fn terms(&self) -> &Terms<M> {
        &self.terms
    }
    /// The model's own states' count (the position and the time follow).
    #[inline]
    fn n(&self) -> usize {
        self.model.states()
    }
    /// (the model's states, the position, the time) of `z`.
    #[inline]
    fn split<'a>(&self, z: &'a [f64]) -> (&'a [f64], f64, f64) {
        let n = self.n();
        (&z[..n], z[n], z[n + 1])
    }
    /// `λ F + added` at the position and time of `z`.
    #[inline]
    fn total(&self, f_model: f64, v: f64, x: f64, t: f64) -> f64 {
        self.terms.level(t) * f_model + self.terms.added(v, x)
    }
    /// The applied force as the model sees it: `(u − added)/λ` (a stuck static model holds it).
    #[inline]
    fn model_force(&self, u: f64, v: f64, x: f64, t: f64) -> f64 {
        (u - self.terms.added(v, x)) / self.terms.level(t)
    }
}

impl<F: FrictionModel, M: AsRef<[f64]>> FrictionModel for WithTerms<F, M> {
    type Mode = F::Mode;
    crate::leading_states_items!();

    fn states(&self) -> usize {
        self.model.states() + 2
    }
    #[inline]
    fn friction(&self, v: f64, z: &[f64]) -> f64 {
        let (zm, x, t) = self.split(z);
        self.total(self.model.friction(v, zm), v, x, t)
    }
    #[inline]
    fn friction_in_modes(&self, v: f64, z: &[f64], modes: &[F::Mode]) -> f64 {
        let (zm, x, t) = self.split(z);
        self.total(self.model.friction_in_modes(v, zm, modes), v, x, t)
    }
    #[inline]
    fn rates(&self, v: f64, z: &[f64], modes: &[F::Mode], out: &mut [f64]) {
        let n = self.n();
        self.model.rates(v, &z[..n], modes, &mut out[..n]);
        out[n] = v;
        out[n + 1] = 1.0;
    }
    #[inline]
    fn friction_and_rates(&self, v: f64, z: &[f64], modes: &[F::Mode], out: &mut [f64]) -> f64 {
        let (zm, x, t) = self.split(z);
        let n = zm.len();
        let f = self.model.friction_and_rates(v, zm, modes, &mut out[..n]);
        out[n] = v;
        out[n + 1] = 1.0;
        self.total(f, v, x, t)
    }
    #[inline]
    fn state_out_of_bounds(&self, v: f64, z: &[f64]) -> Option<(usize, f64, f64)> {
        self.model.state_out_of_bounds(v, &z[..self.n()])
    }

    const USES_FORCE: bool = F::USES_FORCE;
    #[inline]
    fn friction_with_force(&self, v: f64, z: &[f64], modes: &[F::Mode], u: f64) -> f64 {
        let (zm, x, t) = self.split(z);
        self.total(
            self.model
                .friction_with_force(v, zm, modes, self.model_force(u, v, x, t)),
            v,
            x,
            t,
        )
    }
    #[inline]
    fn friction_and_rates_with_force(&self, v: f64, z: &[f64], modes: &[F::Mode], u: f64, out: &mut [f64]) -> f64 {
        let (zm, x, t) = self.split(z);
        let n = zm.len();
        let uf = self.model_force(u, v, x, t);
        let f = self
            .model
            .friction_and_rates_with_force(v, zm, modes, uf, &mut out[..n]);
        out[n] = v;
        out[n + 1] = 1.0;
        self.total(f, v, x, t)
    }
    #[inline]
    fn switching_value_with_force(&self, i: usize, mode: F::Mode, v: f64, z: &[f64], u: f64) -> f64 {
        let (zm, x, t) = self.split(z);
        self.model
            .switching_value_with_force(i, mode, v, zm, self.model_force(u, v, x, t))
    }
    #[inline]
    fn update_modes_with_force(
        &self,
        v: f64,
        z: &[f64],
        modes: &mut [F::Mode],
        u: f64,
        on_switch: impl FnMut(usize, Transition),
    ) -> usize {
        let (zm, x, t) = self.split(z);
        self.model
            .update_modes_with_force(v, zm, modes, self.model_force(u, v, x, t), on_switch)
    }

    fn check_initial(&self, v: f64, z: &[f64]) -> Result<(), ParamError> {
        let (zm, x, t) = self.split(z);
        check::finite("terms_x", x)?;
        check::finite("terms_t", t)?;
        self.model.check_initial(v, zm)
    }
    fn advance_at_constant_velocity(
        &self,
        v: f64,
        dt: f64,
        z: &mut [f64],
        modes: &mut [F::Mode],
        on_switch: impl FnMut(usize, Transition),
    ) {
        let n = self.n();
        self.model
            .advance_at_constant_velocity(v, dt, &mut z[..n], modes, on_switch);
        z[n] += v * dt;
        z[n + 1] += dt;
    }
    fn advance_at_constant_velocity_bounded(
        &self,
        v: f64,
        dt: f64,
        max_rate_times_step: f64,
        z: &mut [f64],
        modes: &mut [F::Mode],
        on_switch: impl FnMut(usize, Transition),
    ) {
        let n = self.n();
        self.model
            .advance_at_constant_velocity_bounded(v, dt, max_rate_times_step, &mut z[..n], modes, on_switch);
        z[n] += v * dt;
        z[n + 1] += dt;
    }
    fn place(&self, t_s: f64, x_m: f64, z: &mut [f64]) {
        let n = self.n();
        self.model.place(t_s, x_m, &mut z[..n]);
        z[n] = x_m;
        z[n + 1] = t_s;
    }
    fn state_label(&self, i: usize) -> Label {
        match i.checked_sub(self.n()) {
            None => self.model.state_label(i),
            Some(0) => Label {
                stem: "terms_x",
                index: None,
            },
            Some(_) => Label {
                stem: "terms_t",
                index: None,
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::friction::{Dahl, Direction};

    fn terms() -> Terms {
        let mut t = Terms::none();
        t.offset_n = -3.0;
        t.viscous_asymmetry_n_s_per_m = 2.0;
        t.map_period_m = 0.01;
        // a_1, a_2, b_1, b_2
        t.map_values = &[0.5, 0.0, 0.0, 0.25];
        t.drift_amplitude = -0.2;
        t.drift_time_constant_s = 10.0;
        t.drift_rate_per_s = 1e-3;
        t
    }

    #[test]
    fn the_force_is_the_scaled_model_plus_the_terms_at_the_states_position_and_time() {
        let d = Dahl::new(1e5, 1.0, 0.5).unwrap();
        let w = WithTerms::new(d, terms()).unwrap();
        let (v, zd, x, t) = (-0.02, 4e-6, 0.0031, 7.0);
        let z = [zd, x, t];
        let lam = 1.0 - 0.2 * (1.0 - (-0.7f64).exp()) + 7e-3;
        let map = 0.5 * (2.0 * core::f64::consts::PI * 0.31).cos() + 0.25 * (4.0 * core::f64::consts::PI * 0.31).sin();
        let want = lam * d.friction(v, &[zd]) - 3.0 + 2.0 * 0.02 + map;
        assert!((w.friction(v, &z) - want).abs() < 1e-12 * want.abs().max(1.0));
        let mut out = [0.0; 3];
        let mut inner = [0.0; 1];
        let f = w.friction_and_rates(v, &z, &[Direction::Negative], &mut out);
        d.rates(v, &[zd], &[Direction::Negative], &mut inner);
        assert_eq!((out[0], out[1], out[2]), (inner[0], v, 1.0));
        assert_eq!(f, w.friction_in_modes(v, &z, &[Direction::Negative]));
    }

    #[test]
    fn no_terms_is_the_model_bit_for_bit_and_placing_sets_the_position_and_time() {
        let d = Dahl::new(1e5, 1.0, 0.5).unwrap();
        let w = WithTerms::new(d, Terms::none()).unwrap();
        let mut z = [3e-6, 0.0, 0.0];
        w.place(2.5, 0.125, &mut z);
        assert_eq!(z, [3e-6, 0.125, 2.5]);
        assert_eq!(w.friction(0.01, &z).to_bits(), d.friction(0.01, &[3e-6]).to_bits());
        let mut m = [Direction::Positive];
        w.advance_at_constant_velocity(0.01, 0.5, &mut z, &mut m, |_, _| {});
        assert_eq!((z[1], z[2]), (0.125 + 0.005, 3.0));
    }

    #[test]
    fn invalid_terms_are_named() {
        let d = Dahl::new(1e5, 1.0, 0.5).unwrap();
        let mut t = terms();
        t.map_period_m = 0.0;
        assert_eq!(WithTerms::new(d, t).unwrap_err().field, "map_period_m");
        let mut t = terms();
        t.drift_amplitude = -1.0;
        assert_eq!(WithTerms::new(d, t).unwrap_err().field, "drift_amplitude");
        let mut t = terms();
        t.offset_n = f64::NAN;
        assert_eq!(WithTerms::new(d, t).unwrap_err().field, "offset_n");
        let mut t = terms();
        t.map_values = &[0.5, 0.25, 0.1];
        assert_eq!(WithTerms::new(d, t).unwrap_err().field, "map_values");
        let mut t = terms();
        t.map_kind = MapKind::Table;
        t.map_values = &[0.5, 0.25];
        assert_eq!(WithTerms::new(d, t).unwrap_err().field, "map_table_n");
        t.map_values = &[0.5, f64::INFINITY, 0.0];
        let e = WithTerms::new(d, t).unwrap_err();
        assert_eq!((e.field, e.index), ("map_table_n", Some(1)));
        let mut t = terms();
        t.map_period_m = f64::NAN;
        assert_eq!(WithTerms::new(d, t).unwrap_err().field, "map_period_m");
    }

    #[test]
    fn a_long_series_by_recurrence_is_the_direct_sum() {
        let n = 400;
        let mut values = [0.0; 800];
        for k in 0..n {
            values[k] = 1.0 / (k + 1) as f64;
            values[n + k] = -0.5 / (k + 2) as f64;
        }
        let leaked: &'static [f64] = std::boxed::Box::leak(std::boxed::Box::new(values));
        let mut t = Terms::none();
        t.map_period_m = 0.7;
        t.map_values = leaked;
        for &x in &[-3.3, 0.0, 0.123, 0.69999, 12.5] {
            let w = 2.0 * core::f64::consts::PI * x / 0.7;
            let want: f64 = (0..n)
                .map(|k| leaked[k] * (w * (k + 1) as f64).cos() + leaked[n + k] * (w * (k + 1) as f64).sin())
                .sum();
            assert!((t.map(x) - want).abs() < 1e-11, "{x}: {} against {want}", t.map(x));
        }
    }

    #[test]
    fn a_table_passes_through_its_points_periodically_with_a_continuous_slope() {
        static V: [f64; 5] = [1.0, -2.0, 0.5, 3.0, 0.0];
        let mut t = Terms::none();
        t.map_period_m = 2.0;
        t.map_kind = MapKind::Table;
        t.map_values = &V;
        for (j, &v) in V.iter().enumerate() {
            let x = 2.0 * j as f64 / 5.0;
            assert!((t.map(x) - v).abs() < 1e-12);
            assert!((t.map(x + 6.0) - v).abs() < 1e-12, "periodic");
            assert!((t.map(x - 2.0) - v).abs() < 1e-12, "periodic below 0");
            // the slope on each side of a knot: the central difference of its neighbours
            let h = 1e-6;
            let (left, right) = ((t.map(x) - t.map(x - h)) / h, (t.map(x + h) - t.map(x)) / h);
            let want = (V[(j + 1) % 5] - V[(j + 4) % 5]) / 2.0 / 0.4;
            assert!((left - want).abs() < 1e-4 && (right - want).abs() < 1e-4, "{j}: {left} {right} {want}");
        }
        // just below a whole period: the last interval, not an index past the end
        assert!((t.map(2.0 - 1e-17) - 1.0).abs() < 1e-9);
    }
}

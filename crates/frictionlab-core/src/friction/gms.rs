//! The generalized Maxwell-slip (GMS) model, eqs. (2)–(4).
//!
//! `F_f = Σ_i F_i (+ f_v·v)`; each elementary block i is either
//! * **sticking**: `Ḟ_i = k_i v` (eq. 3), until `|F_i| > α_i s(v)`;
//! * **slipping**: `Ḟ_i = C (α_i sgn(v) − F_i / s(v))` (eq. 4, [`SlipLaw::Paper`]),
//!   until the velocity goes through zero.
//!
//! Parameters are immutable ([`Gms`]); the state (`forces`, `modes`) lives in caller-owned
//! slices, so one model serves many simulations and nothing allocates.
//!
//! # Switching conventions
//! * A slipping block remembers the direction it slips in ([`Direction`]); while it slips
//!   `sgn(v)` equals that direction, and the block re-sticks as soon as `dir·v ≤ 0`.
//! * A sticking block breaks away when `|F_i| − α_i s(|v|) > BREAKAWAY_TOLERANCE · α_i s(|v|)`.
//!   The tiny relative tolerance keeps round-off from re-breaking a block that has just
//!   stuck at `v = 0` with `|F_i| = α_i F_S` (Lemma 1 makes that the largest value possible).
//! * It slips in the direction of v, or of F_i when v is exactly 0.
//! * At a switch the forces and the velocity are continuous; only the mode, and with it
//!   `Ḟ_i`, jumps.

use crate::error::{check, ParamError};
use crate::friction::{FromParameters, Parameter, ParameterSource, Parameters, VISCOUS};
use crate::math::{exp, sgn};
use crate::stribeck::{ReciprocalSeries, StribeckCurve};

/// Relative tolerance on the breakaway condition (see the module docs).
pub const BREAKAWAY_TOLERANCE: f64 = 1e-12;

/// The direction a slipping block moves in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    Positive,
    Negative,
}

impl Direction {
    #[inline(always)]
    pub fn sign(self) -> f64 {
        match self {
            Direction::Positive => 1.0,
            Direction::Negative => -1.0,
        }
    }
    #[inline(always)]
    pub fn of(x: f64) -> Self {
        if x < 0.0 {
            Direction::Negative
        } else {
            Direction::Positive
        }
    }
}

/// The regime of one elementary block.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BlockMode {
    Stick,
    Slip(Direction),
}

impl BlockMode {
    #[inline(always)]
    pub fn is_stick(self) -> bool {
        matches!(self, BlockMode::Stick)
    }
    /// Whether a block's switching value `g` calls for a switch: a sliding block's `dir·v` at ≤ 0
    /// (the velocity through zero), a sticking block's breakaway margin below 0 (GMS and
    /// Maxwell-slip alike).
    #[inline(always)]
    pub fn fires(self, g: f64) -> bool {
        match self {
            BlockMode::Slip(_) => g <= 0.0,
            BlockMode::Stick => g < 0.0,
        }
    }
}

/// The switching rules of elasto-slide blocks (GMS, Maxwell-slip) at velocity `v`: a sliding
/// block with `dir·v ≤ 0` sticks; then a sticking block whose `margin(i)` is below 0 breaks away in
/// the direction of motion (never at v = 0: nothing moves it). `on_switch(i, transition)` for each
/// change; returns how many there were.
#[inline]
pub(crate) fn update_block_modes(
    v: f64,
    modes: &mut [BlockMode],
    mut margin: impl FnMut(usize) -> f64,
    mut on_switch: impl FnMut(usize, Transition),
) -> usize {
    let mut changes = 0;
    for i in 0..modes.len() {
        if let BlockMode::Slip(d) = modes[i] {
            if d.sign() * v <= 0.0 {
                modes[i] = BlockMode::Stick;
                on_switch(i, Transition::Stick);
                changes += 1;
            }
        }
        if modes[i].is_stick() && v != 0.0 && margin(i) < 0.0 {
            modes[i] = BlockMode::Slip(Direction::of(v));
            on_switch(i, Transition::Breakaway);
            changes += 1;
        }
    }
    changes
}

/// A change of regime of one block.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Transition {
    /// sticking → slipping (breakaway).
    Breakaway,
    /// slipping → sticking (velocity through zero).
    Stick,
}

/// Where [`Gms::frozen_rates`] takes 1/s(v) from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InverseS<'a> {
    /// No block slips: s is not needed.
    Unused,
    /// Evaluate the curve.
    Evaluate,
    /// A local series of 1/s ([`StribeckCurve::reciprocal_series`]) where it covers |v|; the curve
    /// elsewhere.
    Series(&'a ReciprocalSeries),
}

/// The slipping-state law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SlipLaw {
    /// Eq. (4) of the paper: `Ḟ_i = C (α_i sgn(v) − F_i/s(v))`; time constant `s(v)/C`.
    #[default]
    Paper,
    /// Al-Bender et al. (2005): `Ḟ_i = sgn(v) C (1 − F_i/(α_i s(v)))` with their *signed* Stribeck
    /// function `s(v) = sgn(v) s(|v|)`, that is `Ḟ_i = C (sgn(v) − F_i/(α_i s(|v|)))`: the same
    /// steady state `α_i s sgn(v)` as eq. (4), time constant `α_i s(v)/C`. (Read with an unsigned s,
    /// the formula would drive a block slipping backwards away from its steady state.)
    AlBender2005,
}

/// GMS parameters: `N` blocks with stiffnesses `k_i` [N/m] and fractions `α_i` (Σα_i = 1),
/// the lag constant `C` [N/s], a Stribeck curve and an optional viscous coefficient [N·s/m].
///
/// ```
/// use frictionlab_core::friction::{BlockMode, Gms};
/// use frictionlab_core::stribeck::ExponentialStribeck;
/// let gms = Gms::new([1e4, 7e3, 5e3, 3e3], [0.25; 4], 24.0, ExponentialStribeck::paper()).unwrap();
/// let mut forces = [0.0; 4];
/// let mut modes = [BlockMode::Stick; 4];
/// // sticking blocks are springs: 1 µm at 1 mm/s takes 1 ms
/// gms.advance_at_constant_velocity(1e-3, 1e-3, &mut forces, &mut modes, |_, _| {});
/// assert!((forces[0] - 1e-2).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Gms<S, C> {
    stiffness_n_per_m: S,
    alpha: S,
    c_n_per_s: f64,
    curve: C,
    viscous_n_s_per_m: f64,
    law: SlipLaw,
}

/// How far from 1 the sum of the α_i may be (absolute), to allow decimal inputs such as 0.1 + 0.2 + 0.7.
pub const ALPHA_SUM_TOLERANCE: f64 = 1e-9;

impl<S: AsRef<[f64]>, C: StribeckCurve> Gms<S, C> {
    /// Validates: N ≥ 1, equal lengths, every `k_i > 0` and `α_i > 0` and finite,
    /// `|Σα_i − 1| ≤ 1e-9`, `C > 0`.
    pub fn new(stiffness_n_per_m: S, alpha: S, c_n_per_s: f64, curve: C) -> Result<Self, ParamError> {
        let k = stiffness_n_per_m.as_ref();
        let a = alpha.as_ref();
        check::each_positive("stiffness_n_per_m", k)?;
        check::each_positive("alpha", a)?;
        if a.len() != k.len() {
            return Err(ParamError::new(
                "alpha",
                a.len() as f64,
                "must have one entry per block (as many as stiffness_n_per_m)",
            ));
        }
        let sum: f64 = a.iter().sum();
        if (sum - 1.0).abs() > ALPHA_SUM_TOLERANCE {
            return Err(ParamError::new(
                "sum(alpha)",
                sum,
                "the fractions alpha_i must sum to 1",
            ));
        }
        check::positive("c_n_per_s", c_n_per_s)?;
        Ok(Self {
            stiffness_n_per_m,
            alpha,
            c_n_per_s,
            curve,
            viscous_n_s_per_m: 0.0,
            law: SlipLaw::Paper,
        })
    }

    /// Adds a viscous term `f_v·v` to the total friction (default 0, the paper's case).
    pub fn with_viscous(mut self, viscous_n_s_per_m: f64) -> Result<Self, ParamError> {
        self.viscous_n_s_per_m = check::non_negative("viscous_n_s_per_m", viscous_n_s_per_m)?;
        Ok(self)
    }

    pub fn with_slip_law(mut self, law: SlipLaw) -> Self {
        self.law = law;
        self
    }

    #[inline(always)]
    pub fn blocks(&self) -> usize {
        self.stiffness_n_per_m.as_ref().len()
    }
    pub fn stiffness_n_per_m(&self) -> &[f64] {
        self.stiffness_n_per_m.as_ref()
    }
    pub fn alpha(&self) -> &[f64] {
        self.alpha.as_ref()
    }
    pub fn c_n_per_s(&self) -> f64 {
        self.c_n_per_s
    }
    pub fn curve(&self) -> &C {
        &self.curve
    }
    pub fn viscous_n_s_per_m(&self) -> f64 {
        self.viscous_n_s_per_m
    }
    pub fn slip_law(&self) -> SlipLaw {
        self.law
    }

    /// s(|v|), the Stribeck curve at the current speed.
    #[inline(always)]
    pub fn stribeck(&self, v: f64) -> f64 {
        self.curve.eval(v.abs())
    }

    /// Total friction force (eq. 2) plus the optional viscous term.
    #[inline]
    pub fn friction(&self, v: f64, forces: &[f64]) -> f64 {
        self.friction_of_sum(v, forces.iter().sum::<f64>())
    }

    /// [`Gms::friction`] from the sum of the block forces (an integrator may hold only the sum).
    #[inline(always)]
    pub fn friction_of_sum(&self, v: f64, force_sum: f64) -> f64 {
        force_sum + self.viscous_n_s_per_m * v
    }

    /// Writes `Ḟ_i` for every block into `out`. s(v) is evaluated once, and only if a block slips.
    #[inline]
    pub fn force_rates(&self, v: f64, forces: &[f64], modes: &[BlockMode], out: &mut [f64]) {
        let k = self.stiffness_n_per_m.as_ref();
        let a = self.alpha.as_ref();
        let c = self.c_n_per_s;
        let mut inv_s = f64::NAN;
        let mut s = f64::NAN;
        for ((((o, &f), &m), &ki), &ai) in out.iter_mut().zip(forces).zip(modes).zip(k).zip(a) {
            *o = match m {
                BlockMode::Stick => ki * v, // eq. (3)
                BlockMode::Slip(d) => {
                    if s.is_nan() {
                        s = self.stribeck(v);
                        inv_s = 1.0 / s;
                    }
                    match self.law {
                        SlipLaw::Paper => c * (ai * d.sign() - f * inv_s), // eq. (4)
                        SlipLaw::AlBender2005 => c * (d.sign() - f * inv_s / ai),
                    }
                }
            };
        }
    }

    /// The rate law of [`Gms::force_rates`] with the modes held fixed, as per-block coefficients
    /// `[A, B, C, E]` with `Ḟ_i = A v + C (B − E F_i / s(v))`: sticking `[k_i, 0, 0, 0]`, slipping
    /// `[0, α_i d, C, 1]` (eq. 4) or `[0, d, C, 1/α_i]` (Al-Bender). Returns whether any block
    /// slips (only then is s needed). An integrator freezes the modes once per step and calls
    /// [`Gms::frozen_rates`] at every stage: no mode or law dispatch in the inner loop.
    pub fn freeze(&self, modes: &[BlockMode], coef: &mut [[f64; 4]]) -> bool {
        let mut any_slip = false;
        for (((o, &m), &ki), &ai) in coef
            .iter_mut()
            .zip(modes)
            .zip(self.stiffness_n_per_m.as_ref())
            .zip(self.alpha.as_ref())
        {
            *o = match m {
                BlockMode::Stick => [ki, 0.0, 0.0, 0.0],
                BlockMode::Slip(d) => {
                    any_slip = true;
                    match self.law {
                        SlipLaw::Paper => [0.0, ai * d.sign(), self.c_n_per_s, 1.0],
                        SlipLaw::AlBender2005 => [0.0, d.sign(), self.c_n_per_s, 1.0 / ai],
                    }
                }
            };
        }
        any_slip
    }

    /// `Ḟ_i` from coefficients made by [`Gms::freeze`]; the same values as [`Gms::force_rates`]
    /// (bit for bit with the paper's law and [`InverseS::Evaluate`]; within an ulp with Al-Bender's,
    /// which divides by α_i there; as accurate as evaluating s with [`InverseS::Series`]).
    #[inline]
    pub fn frozen_rates(&self, v: f64, forces: &[f64], coef: &[[f64; 4]], inv_s: InverseS<'_>, out: &mut [f64]) {
        let inv_s = self.reciprocal_s(v, inv_s);
        for ((o, &f), &[a, b, c, e]) in out.iter_mut().zip(forces).zip(coef) {
            *o = a * v + c * (b - e * f * inv_s);
        }
    }

    /// 1/s(|v|) taken as `inv_s` says (0 for [`InverseS::Unused`]).
    #[inline(always)]
    pub fn reciprocal_s(&self, v: f64, inv_s: InverseS<'_>) -> f64 {
        match inv_s {
            InverseS::Unused => 0.0,
            InverseS::Evaluate => 1.0 / self.stribeck(v),
            InverseS::Series(series) => match series.eval(v.abs()) {
                Some(q) => q,
                None => 1.0 / self.stribeck(v),
            },
        }
    }

    /// Breakaway margin of block i: `α_i s − |F_i|` (negative once over the threshold), given `s = s(|v|)`.
    #[inline(always)]
    pub fn breakaway_margin(&self, i: usize, s: f64, f: f64) -> f64 {
        let w = self.alpha.as_ref()[i] * s;
        w * (1.0 + BREAKAWAY_TOLERANCE) - f.abs()
    }

    /// Brings every mode in line with the switching rules at velocity `v`.
    ///
    /// Slipping blocks with `dir·v ≤ 0` stick; then sticking blocks over their threshold break
    /// away. `on_switch(i, transition)` is called for each change. Returns the number of changes.
    pub fn update_modes(
        &self,
        v: f64,
        forces: &[f64],
        modes: &mut [BlockMode],
        on_switch: impl FnMut(usize, Transition),
    ) -> usize {
        let mut s = f64::NAN;
        update_block_modes(
            v,
            modes,
            |i| {
                if s.is_nan() {
                    s = self.stribeck(v);
                }
                self.breakaway_margin(i, s, forces[i])
            },
            on_switch,
        )
    }

    /// Advances the friction state exactly over `dt` at the constant velocity `v`
    /// (prescribed motion that is linear in time).
    ///
    /// At constant v every block is independent and has a closed-form solution: a ramp
    /// `F_0 + k v t` while it sticks, an exponential approach to `α_i s(v) sgn(v)` while it
    /// slips; the breakaway instant is solved exactly. Modes are first brought in line with
    /// `v` (a velocity reversal re-sticks slipping blocks).
    pub fn advance_at_constant_velocity(
        &self,
        v: f64,
        dt: f64,
        forces: &mut [f64],
        modes: &mut [BlockMode],
        mut on_switch: impl FnMut(usize, Transition),
    ) {
        self.update_modes(v, forces, modes, &mut on_switch);
        if v == 0.0 {
            return; // nothing moves: sticking blocks hold, and slipping ones have just stuck
        }
        let s = self.stribeck(v);
        let dir = sgn(v);
        let k = self.stiffness_n_per_m.as_ref();
        let a = self.alpha.as_ref();
        for i in 0..k.len() {
            let mut f = forces[i];
            let mut remaining = dt;
            if modes[i].is_stick() {
                // |F| reaches the threshold in the direction of motion at t_b
                let w = a[i] * s * (1.0 + BREAKAWAY_TOLERANCE);
                let t_b = (w * dir - f) / (k[i] * v);
                if t_b < remaining {
                    f = a[i] * s * dir;
                    remaining -= t_b.max(0.0);
                    modes[i] = BlockMode::Slip(Direction::of(v));
                    on_switch(i, Transition::Breakaway);
                } else {
                    f += k[i] * v * remaining;
                    remaining = 0.0;
                }
            }
            if remaining > 0.0 {
                let f_ss = a[i] * s * dir;
                let tau = match self.law {
                    SlipLaw::Paper => s / self.c_n_per_s,
                    SlipLaw::AlBender2005 => a[i] * s / self.c_n_per_s,
                };
                f = f_ss + (f - f_ss) * exp(-remaining / tau);
            }
            forces[i] = f;
        }
    }
}

/// GMS behind the common trait: the states are the block forces `F_1…F_N`, one mode per block.
impl<S: AsRef<[f64]>, C: StribeckCurve> super::FrictionModel for Gms<S, C> {
    type Mode = BlockMode;

    #[inline(always)]
    fn states(&self) -> usize {
        self.blocks()
    }
    #[inline(always)]
    fn modes(&self) -> usize {
        self.blocks()
    }
    #[inline(always)]
    fn rest_mode(&self) -> BlockMode {
        BlockMode::Stick
    }
    #[inline]
    fn friction(&self, v: f64, z: &[f64]) -> f64 {
        Gms::friction(self, v, z)
    }
    #[inline]
    fn rates(&self, v: f64, z: &[f64], modes: &[BlockMode], out: &mut [f64]) {
        self.force_rates(v, z, modes, out)
    }
    /// Slipping: `dir·v` (fires at ≤ 0, the velocity through zero); sticking: the breakaway margin
    /// `α_i s(|v|)(1 + tol) − |F_i|` (fires below 0).
    #[inline]
    fn switching_value(&self, i: usize, mode: BlockMode, v: f64, z: &[f64]) -> f64 {
        match mode {
            BlockMode::Slip(d) => d.sign() * v,
            BlockMode::Stick => self.breakaway_margin(i, self.stribeck(v), z[i]),
        }
    }
    #[inline]
    fn fires(&self, mode: BlockMode, g: f64) -> bool {
        mode.fires(g)
    }
    fn update_modes(
        &self,
        v: f64,
        z: &[f64],
        modes: &mut [BlockMode],
        on_switch: impl FnMut(usize, Transition),
    ) -> usize {
        Gms::update_modes(self, v, z, modes, on_switch)
    }
    fn check_initial(&self, v: f64, z: &[f64]) -> Result<(), ParamError> {
        let s = self.stribeck(v);
        for (i, &f) in z.iter().enumerate() {
            if !f.is_finite() {
                return Err(ParamError::at("initial forces", i, f, "must be a finite number"));
            }
            if self.breakaway_margin(i, s, f) < 0.0 {
                return Err(ParamError::at(
                    "initial forces",
                    i,
                    f,
                    "exceeds the block's sticking threshold alpha_i*s(v) at the initial velocity",
                ));
            }
        }
        Ok(())
    }
    fn advance_at_constant_velocity(
        &self,
        v: f64,
        dt: f64,
        z: &mut [f64],
        modes: &mut [BlockMode],
        on_switch: impl FnMut(usize, Transition),
    ) {
        Gms::advance_at_constant_velocity(self, v, dt, z, modes, on_switch)
    }
    fn state_label(&self, i: usize) -> super::Label {
        super::Label {
            stem: "F",
            index: Some(i + 1),
        }
    }
    fn mode_label(&self, i: usize) -> super::Label {
        super::Label {
            stem: "stick",
            index: Some(i + 1),
        }
    }
    #[inline(always)]
    fn mode_flag(&self, mode: BlockMode) -> bool {
        mode.is_stick()
    }
}

impl<S, C> Parameters for Gms<S, C> {
    const PARAMETERS: &'static [Parameter] = &[
        Parameter::scalar("stiffness_n_per_m", "N/m", "k_i, each block's stiffness")
            .per_element()
            .optional(),
        Parameter::scalar(
            "alpha",
            "1",
            "alpha_i, each block's share of the Stribeck curve (they sum to 1)",
        )
        .per_element()
        .optional(),
        Parameter::scalar("c_n_per_s", "N/s", "C, the slip law's frictional-lag constant").optional(),
        VISCOUS,
        Parameter::choice(
            "slip_law",
            "the slip law: \"paper\" (eq. 4) or \"al-bender-2005\"",
            &["paper", "al-bender-2005"],
        ),
        Parameter {
            required: false,
            ..Parameter::curve("s(v), the Stribeck curve")
        },
    ];
}

impl<P: ParameterSource> FromParameters<P> for Gms<P::Elements, P::Curve> {
    fn from_parameters(src: &P) -> Result<Self, P::Error> {
        let ps = Self::PARAMETERS;
        let law = match src.choice(&ps[4])? {
            Some(1) => SlipLaw::AlBender2005,
            _ => SlipLaw::Paper,
        };
        let (k, a) = (src.need_elements(&ps[0])?, src.need_elements(&ps[1])?);
        Ok(Gms::new(k, a, src.need_scalar(&ps[2])?, src.need_curve(&ps[5])?)?
            .with_viscous(src.scalar(&ps[3])?.unwrap_or(0.0))?
            .with_slip_law(law))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stribeck::ExponentialStribeck;

    fn paper() -> Gms<[f64; 4], ExponentialStribeck> {
        Gms::new([1e4, 7e3, 5e3, 3e3], [0.25; 4], 24.0, ExponentialStribeck::paper()).unwrap()
    }

    /// Both laws relax a slipping block towards `α_i s sgn(v)`, forwards and backwards, with time
    /// constants s/C and α_i s/C; the exact constant-velocity solution relaxes the same way.
    #[test]
    fn both_slip_laws_are_stable_in_both_directions() {
        for law in [SlipLaw::Paper, SlipLaw::AlBender2005] {
            let g = paper().with_slip_law(law);
            for d in [Direction::Positive, Direction::Negative] {
                let v = 2e-3 * d.sign();
                let s = g.stribeck(v);
                let modes = [BlockMode::Slip(d); 4];
                let f_ss: [f64; 4] = core::array::from_fn(|i| g.alpha()[i] * s * d.sign());
                let mut rates = [0.0; 4];
                g.force_rates(v, &f_ss, &modes, &mut rates);
                assert!(rates.iter().all(|r| r.abs() < 1e-12), "{law:?} {d:?}: {rates:?}");
                // displaced by δ, each block returns at the rate δ/τ
                let delta = 0.01;
                let f: [f64; 4] = core::array::from_fn(|i| f_ss[i] + delta);
                g.force_rates(v, &f, &modes, &mut rates);
                for (i, r) in rates.iter().enumerate() {
                    let tau = match law {
                        SlipLaw::Paper => s / g.c_n_per_s(),
                        SlipLaw::AlBender2005 => g.alpha()[i] * s / g.c_n_per_s(),
                    };
                    assert!(
                        (r + delta / tau).abs() < 1e-12 * delta / tau,
                        "{law:?} {d:?} block {i}: {r} vs {}",
                        -delta / tau
                    );
                }
                let (mut exact, mut m) = (f, modes);
                g.advance_at_constant_velocity(v, 1.0, &mut exact, &mut m, |_, _| {});
                assert!(
                    exact.iter().zip(&f_ss).all(|(a, b)| (a - b).abs() < 1e-9),
                    "{law:?} {d:?}: {exact:?}"
                );
            }
        }
    }

    #[test]
    fn rejects_bad_parameters() {
        let s = ExponentialStribeck::paper();
        let e = Gms::new([1e4, 1e4], [0.5, 0.6], 24.0, s).unwrap_err();
        assert_eq!(e.field, "sum(alpha)");
        assert!((e.value - 1.1).abs() < 1e-12);
        let e = Gms::new([1e4, -1.0], [0.5, 0.5], 24.0, s).unwrap_err();
        assert_eq!((e.field, e.index), ("stiffness_n_per_m", Some(1)));
        assert_eq!(
            Gms::new([0.0f64; 0], [0.0; 0], 24.0, s).unwrap_err().field,
            "stiffness_n_per_m"
        );
        assert_eq!(Gms::new([1e4], [1.0], 0.0, s).unwrap_err().field, "c_n_per_s");
        assert_eq!(Gms::new([1e4], [f64::NAN], 1.0, s).unwrap_err().field, "alpha");
        assert_eq!(
            Gms::new(&[1e4, 1.0][..], &[1.0][..], 1.0, s).unwrap_err().field,
            "alpha"
        );
        assert!(Gms::new([1e4], [1.0], 1.0, s).unwrap().with_viscous(-1.0).is_err());
    }

    #[test]
    fn rates_by_hand() {
        let g = paper();
        let forces = [0.1, -0.05, 0.0, 0.2];
        let modes = [
            BlockMode::Stick,
            BlockMode::Slip(Direction::Positive),
            BlockMode::Stick,
            BlockMode::Slip(Direction::Positive),
        ];
        let v = 2e-3;
        let mut out = [0.0; 4];
        g.force_rates(v, &forces, &modes, &mut out);
        let s = 0.2 + 0.85 * (-(v / 98e-5f64).powf(0.78)).exp();
        assert_eq!(out[0], 1e4 * v);
        assert!((out[1] - 24.0 * (0.25 + 0.05 / s)).abs() < 1e-12);
        assert_eq!(out[2], 5e3 * v);
        assert!((out[3] - 24.0 * (0.25 - 0.2 / s)).abs() < 1e-12);
    }

    #[test]
    fn reversal_resticks_and_breakaway_is_exact() {
        let g = paper();
        let mut f = [0.0; 4];
        let mut m = [BlockMode::Stick; 4];
        let mut switches = 0;
        // 20 µm at 1 mm/s: block 1 (k = 1e4) breaks at F = 0.25 s(1e-3) ≈ 0.128 N, i.e. after ≈ 12.8 µm
        g.advance_at_constant_velocity(1e-3, 2e-2, &mut f, &mut m, |_, _| switches += 1);
        let w = 0.25 * g.stribeck(1e-3);
        assert_eq!(m[0], BlockMode::Slip(Direction::Positive));
        assert!((f[0] - w).abs() < 1e-15, "slipping at constant v holds the threshold");
        assert!(switches >= 1);
        g.advance_at_constant_velocity(-1e-3, 1e-6, &mut f, &mut m, |_, _| {});
        assert!(m.iter().all(|m| m.is_stick()), "a reversal re-sticks every block");
    }
}

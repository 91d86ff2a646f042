//! The Maxwell-slip model (Lampaert, Al-Bender & Swevers, "A generalized Maxwell-slip friction model
//! appropriate for control purposes", PhysCon 2003; after Iwan, J. Appl. Mech. 33, 1966): N
//! elasto-slide elements in parallel, element i a spring k_i in series with a Coulomb slider of
//! threshold W_i.
//!
//! Element i sticks, its force following the motion (`Ḟ_i = k_i v`), until `|F_i|` reaches W_i; it
//! then slides with its force held at `±W_i` (`Ḟ_i = 0`) until the velocity passes through zero,
//! when it sticks again. `F = Σ F_i + σ₂ v` (σ₂ optional, 0 by default). Rate-independent
//! hysteresis with non-local (return-point) memory; GMS generalises it with thresholds α_i s(v)
//! and a slip law with lag.
//!
//! The states are the element forces `F_1…F_N` and the modes are GMS's [`BlockMode`], so
//! switching, counting and recording are those of GMS. Breakaway fires at
//! `W_i (1 + BREAKAWAY_TOLERANCE) − F_i sgn(v) < 0`: as in GMS, but only in the direction of motion,
//! since a sliding element's force is held at the threshold (GMS relaxes it towards the new
//! direction's; here an element stuck again at +W_i while moving back must unload, not break away
//! with its force pushing along the motion).

use super::gms::{update_block_modes, Direction, BREAKAWAY_TOLERANCE};
use super::{BlockMode, FrictionModel, Label, Transition};
use crate::error::{check, ParamError};
use crate::friction::{FromParameters, Parameter, ParameterSource, Parameters, VISCOUS};

/// The Maxwell-slip model with per-element stiffnesses and thresholds in `S` (an array, a `Vec`).
#[derive(Debug, Clone, PartialEq)]
pub struct MaxwellSlip<S> {
    stiffness_n_per_m: S,
    thresholds_n: S,
    viscous_n_s_per_m: f64,
}

impl<S: AsRef<[f64]>> MaxwellSlip<S> {
    /// Validates: at least one element, as many thresholds as stiffnesses, each k_i > 0 and
    /// W_i > 0 finite, σ₂ ≥ 0.
    pub fn new(stiffness_n_per_m: S, thresholds_n: S, viscous_n_s_per_m: f64) -> Result<Self, ParamError> {
        let (k, w) = (stiffness_n_per_m.as_ref(), thresholds_n.as_ref());
        if k.is_empty() {
            return Err(ParamError::new("stiffness_n_per_m", 0.0, "needs at least one element"));
        }
        if w.len() != k.len() {
            return Err(ParamError::new(
                "thresholds_n",
                w.len() as f64,
                "must have one threshold per element (as many as stiffness_n_per_m)",
            ));
        }
        check::each_positive("stiffness_n_per_m", k)?;
        check::each_positive("thresholds_n", w)?;
        check::non_negative("viscous_n_s_per_m", viscous_n_s_per_m)?;
        Ok(Self {
            stiffness_n_per_m,
            thresholds_n,
            viscous_n_s_per_m,
        })
    }
    pub fn elements(&self) -> usize {
        self.stiffness_n_per_m.as_ref().len()
    }
    pub fn stiffness_n_per_m(&self) -> &[f64] {
        self.stiffness_n_per_m.as_ref()
    }
    pub fn thresholds_n(&self) -> &[f64] {
        self.thresholds_n.as_ref()
    }
    pub fn viscous_n_s_per_m(&self) -> f64 {
        self.viscous_n_s_per_m
    }
    #[inline]
    fn margin(&self, i: usize, f: f64) -> f64 {
        self.thresholds_n.as_ref()[i] * (1.0 + BREAKAWAY_TOLERANCE) - f.abs()
    }
    /// The margin in the direction of motion, `W_i(1 + tol) − F_i sgn(v)`: an element that has just
    /// stuck again, its force at the threshold of the old direction, is unloading, not breaking away.
    #[inline]
    fn loading_margin(&self, i: usize, v: f64, f: f64) -> f64 {
        if v == 0.0 {
            self.margin(i, f)
        } else {
            self.thresholds_n.as_ref()[i] * (1.0 + BREAKAWAY_TOLERANCE) - f * v.signum()
        }
    }
}

impl<S: AsRef<[f64]>> FrictionModel for MaxwellSlip<S> {
    type Mode = BlockMode;

    fn states(&self) -> usize {
        self.elements()
    }
    fn modes(&self) -> usize {
        self.elements()
    }
    fn rest_mode(&self) -> BlockMode {
        BlockMode::Stick
    }
    #[inline]
    fn friction(&self, v: f64, z: &[f64]) -> f64 {
        z.iter().sum::<f64>() + self.viscous_n_s_per_m * v
    }
    #[inline]
    fn rates(&self, v: f64, _: &[f64], modes: &[BlockMode], out: &mut [f64]) {
        for ((o, &k), m) in out.iter_mut().zip(self.stiffness_n_per_m.as_ref()).zip(modes) {
            *o = if m.is_stick() { k * v } else { 0.0 };
        }
    }
    /// Sliding: `dir·v` (fires at ≤ 0); sticking: `W_i(1 + tol) − F_i sgn(v)` (fires below 0).
    #[inline]
    fn switching_value(&self, i: usize, mode: BlockMode, v: f64, z: &[f64]) -> f64 {
        match mode {
            BlockMode::Slip(d) => d.sign() * v,
            BlockMode::Stick => self.loading_margin(i, v, z[i]),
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
        update_block_modes(v, modes, |i| self.loading_margin(i, v, z[i]), on_switch)
    }
    fn check_initial(&self, _: f64, z: &[f64]) -> Result<(), ParamError> {
        for (i, &f) in z.iter().enumerate() {
            if !f.is_finite() {
                return Err(ParamError::at("initial forces", i, f, "must be a finite number"));
            }
            if self.margin(i, f) < 0.0 {
                return Err(ParamError::at(
                    "initial forces",
                    i,
                    f,
                    "exceeds the element's threshold W_i",
                ));
            }
        }
        Ok(())
    }
    /// Exact: a sticking element ramps at `k_i v` until `|F_i| = W_i`, then holds `W_i sgn(v)`.
    fn advance_at_constant_velocity(
        &self,
        v: f64,
        dt: f64,
        z: &mut [f64],
        modes: &mut [BlockMode],
        mut on_switch: impl FnMut(usize, Transition),
    ) {
        self.update_modes(v, z, modes, &mut on_switch);
        if v == 0.0 {
            return;
        }
        let dir = v.signum();
        let (k, w) = (self.stiffness_n_per_m.as_ref(), self.thresholds_n.as_ref());
        for i in 0..self.elements() {
            if !modes[i].is_stick() {
                continue;
            }
            let limit = w[i] * (1.0 + BREAKAWAY_TOLERANCE);
            let t_b = (limit * dir - z[i]) / (k[i] * v);
            if t_b < dt {
                z[i] = w[i] * dir;
                modes[i] = BlockMode::Slip(Direction::of(v));
                on_switch(i, Transition::Breakaway);
            } else {
                z[i] += k[i] * v * dt;
            }
        }
    }
    fn state_label(&self, i: usize) -> Label {
        Label {
            stem: "F",
            index: Some(i + 1),
        }
    }
    fn mode_label(&self, i: usize) -> Label {
        Label {
            stem: "stick",
            index: Some(i + 1),
        }
    }
    fn mode_flag(&self, mode: BlockMode) -> bool {
        mode.is_stick()
    }
}

impl<S> Parameters for MaxwellSlip<S> {
    const PARAMETERS: &'static [Parameter] = &[
        Parameter::scalar("stiffness_n_per_m", "N/m", "k_i, each element's stiffness").per_element(),
        Parameter::scalar("thresholds_n", "N", "W_i, each element's slip threshold").per_element(),
        VISCOUS,
    ];
}

impl<P: ParameterSource> FromParameters<P> for MaxwellSlip<P::Elements> {
    fn from_parameters(src: &P) -> Result<Self, P::Error> {
        let ps = Self::PARAMETERS;
        let (k, w) = (src.need_elements(&ps[0])?, src.need_elements(&ps[1])?);
        Ok(MaxwellSlip::new(k, w, src.scalar(&ps[2])?.unwrap_or(0.0))?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elements_stick_then_hold_their_threshold_and_bad_parameters_are_named() {
        let m = MaxwellSlip::new([1e4, 5e3], [0.2, 0.3], 0.0).unwrap();
        let (mut z, mut modes) = ([0.0; 2], [BlockMode::Stick; 2]);
        // 30 µm: element 1 (threshold at 20 µm) slides, element 2 (60 µm) still sticks
        m.advance_at_constant_velocity(1e-4, 0.3, &mut z, &mut modes, |_, _| {});
        assert_eq!(modes, [BlockMode::Slip(Direction::Positive), BlockMode::Stick]);
        assert!((z[0] - 0.2).abs() < 1e-15 && (z[1] - 0.15).abs() < 1e-12, "{z:?}");
        // reversing: both stick and unload elastically (no breakaway at the old threshold)
        m.advance_at_constant_velocity(-1e-4, 0.1, &mut z, &mut modes, |_, _| {});
        assert_eq!(modes, [BlockMode::Stick; 2]);
        assert!((z[0] - 0.1).abs() < 1e-12 && (z[1] - 0.1).abs() < 1e-12, "{z:?}");
        assert_eq!(
            MaxwellSlip::new(vec![], vec![], 0.0).unwrap_err().field,
            "stiffness_n_per_m"
        );
        assert_eq!(
            MaxwellSlip::new(vec![1.0], vec![1.0, 2.0], 0.0).unwrap_err().field,
            "thresholds_n"
        );
        let e = MaxwellSlip::new([1.0, 1.0], [1.0, -1.0], 0.0).unwrap_err();
        assert_eq!((e.field, e.index), ("thresholds_n", Some(1)));
        assert_eq!(m.check_initial(0.0, &[0.3, 0.0]).unwrap_err().field, "initial forces");
    }
}

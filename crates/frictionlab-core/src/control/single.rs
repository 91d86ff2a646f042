//! The controllers in single precision end to end, for a drive whose FPU has no double precision
//! (a Cortex-M4F): [`ControllerF32`], the twin of [`Controller`] whose every
//! per-sample quantity is an `f32`, and whose time is a sample counter (an `f32` time loses a 20 kHz
//! sample after minutes). A step's call graph holds no double-precision arithmetic (checked from
//! the disassembly of the thumbv7em build, `tests/test_cortex_m.py`); the gains and the discretised
//! constants are derived in `f64` once, when the controller is made.
//!
//! * [`PidF32`] (from a [`Pid`]), [`DobF32`] (a [`Dob`] at a sample period), [`FeedforwardF32`] (a
//!   [`FrictionFeedforward`] over the exponential Stribeck curve, evaluated in `f32` with `libm`'s
//!   `expf`/`logf`), and the adaptive compensator's single-precision law ([`AdaptiveGmsF32`]).
//! * Their laws are the `f64` ones term for term; the results differ by the rounding of `f32`.

use super::adaptive_gms::law::Sample;
use super::dob::ObserverConstants;
use super::pd_plus;
use super::pid::PidLaw;
use super::{AdaptiveGmsF32, AdaptiveGmsStateOf, Controller, Dob, DobOrder, FrictionFeedforward, Pid};
use crate::math::smoothed_sign;
use crate::stribeck::ExponentialStribeck;

/// What a single-precision controller measures at sample `sample` (its time `sample · T_s`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MeasurementF32 {
    pub sample: u32,
    pub x_m: f32,
    pub v_m_per_s: f32,
}

/// The desired motion at a sample, in single precision.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SetpointF32 {
    pub x_m: f32,
    pub v_m_per_s: f32,
    pub a_m_per_s2: f32,
}

/// A sampled controller in single precision (the twin of [`Controller`]).
pub trait ControllerF32 {
    type State: Clone;
    fn initial_state(&self) -> Self::State;
    /// Names of the entries `step_f32` writes into `terms` (its `f64` twin's).
    fn term_names(&self) -> &'static [&'static str];
    /// One sample at the sample period `dt_s`: the force \[N\], the terms in `terms`.
    fn step_f32(&self, s: &mut Self::State, m: &MeasurementF32, r: &SetpointF32, dt_s: f32, terms: &mut [f32]) -> f32;
    /// Whether every internal estimate is finite.
    fn state_is_finite(&self, _s: &Self::State) -> bool {
        true
    }
    /// [`Self::step_f32`], and whether its force and the state after it are finite: what a C entry
    /// point checks after every step. A controller may answer from what the step computed rather
    /// than by reading its state again; the answer is the same for a state every step of which was
    /// checked so from a finite start.
    #[inline(always)]
    fn step_checked_f32(
        &self,
        s: &mut Self::State,
        m: &MeasurementF32,
        r: &SetpointF32,
        dt_s: f32,
        terms: &mut [f32],
    ) -> (f32, bool) {
        let u = self.step_f32(s, m, r, dt_s, terms);
        (u, u.is_finite() && self.state_is_finite(s))
    }
}

/// [`Pid`] in single precision: the same law ([`Pid`]'s `PidLaw`) over `f32`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PidF32 {
    law: PidLaw<f32>,
}

impl Pid {
    /// This PID in single precision.
    pub fn single(&self) -> PidF32 {
        PidF32 { law: self.law() }
    }
}

impl ControllerF32 for PidF32 {
    type State = f32;
    fn initial_state(&self) -> f32 {
        0.0
    }
    fn term_names(&self) -> &'static [&'static str] {
        &["p", "i", "d"]
    }
    #[inline]
    fn step_f32(&self, s: &mut f32, m: &MeasurementF32, r: &SetpointF32, dt: f32, terms: &mut [f32]) -> f32 {
        self.law.step(s, [m.x_m, m.v_m_per_s, r.x_m, r.v_m_per_s], dt, terms)
    }
    fn state_is_finite(&self, s: &f32) -> bool {
        s.is_finite()
    }
    /// The force alone settles it: it holds `ki · ∫e`, which is infinite or NaN (`0 · ∞`) when the
    /// integral is not finite, and a sum with such a term is never finite.
    #[inline(always)]
    fn step_checked_f32(
        &self,
        s: &mut f32,
        m: &MeasurementF32,
        r: &SetpointF32,
        dt: f32,
        terms: &mut [f32],
    ) -> (f32, bool) {
        let u = self.step_f32(s, m, r, dt, terms);
        (u, u.is_finite())
    }
}

/// [`Dob`] in single precision, its discretisation computed once for one sample period: the same
/// filter ([`ObserverConstants::estimate`]) and force over `f32`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DobF32 {
    kp: f32,
    kd: f32,
    mass_kg: f32,
    order: DobOrder,
    constants: ObserverConstants<f32>,
}

/// The observer's filter states and the last command.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DobF32State {
    pub xi: f32,
    pub x2: f32,
    pub u_prev_n: f32,
}

impl Dob {
    /// This observer in single precision at the sample period `sample_s` (None: W·T_s not in (0, π)).
    pub fn single(&self, sample_s: f64) -> Option<DobF32> {
        if !self.observer().discretisable(sample_s) {
            return None;
        }
        let (kp, kd) = self.gains();
        Some(DobF32 {
            kp: kp as f32,
            kd: kd as f32,
            mass_kg: self.mass_kg() as f32,
            order: self.order(),
            constants: self.observer().constants(sample_s),
        })
    }
}

impl ControllerF32 for DobF32 {
    type State = DobF32State;
    fn initial_state(&self) -> DobF32State {
        DobF32State::default()
    }
    fn term_names(&self) -> &'static [&'static str] {
        &["p", "d", "feedforward", "disturbance"]
    }
    #[inline]
    fn step_f32(&self, s: &mut DobF32State, m: &MeasurementF32, r: &SetpointF32, _dt: f32, terms: &mut [f32]) -> f32 {
        let d_hat = self
            .constants
            .estimate(self.order, &mut s.xi, &mut s.x2, m.v_m_per_s, s.u_prev_n);
        let (e, de) = (r.x_m - m.x_m, r.v_m_per_s - m.v_m_per_s);
        let u = pd_plus([self.kp, self.kd, self.mass_kg], e, de, r.a_m_per_s2, d_hat, terms);
        s.u_prev_n = u;
        u
    }
    fn state_is_finite(&self, s: &DobF32State) -> bool {
        s.xi.is_finite() && s.x2.is_finite() && s.u_prev_n.is_finite()
    }
}

/// [`FrictionFeedforward`] over the exponential Stribeck curve, in single precision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FeedforwardF32 {
    kp: f32,
    kd: f32,
    mass_kg: f32,
    coulomb_n: f32,
    excess_n: f32,
    inv_stribeck_velocity: f32,
    shape: f32,
    viscous: f32,
    band: f32,
}

impl FrictionFeedforward<ExponentialStribeck> {
    /// This feed-forward in single precision.
    pub fn single(&self) -> FeedforwardF32 {
        let (kp, kd, m, c, viscous, band) = self.parts();
        FeedforwardF32 {
            kp: kp as f32,
            kd: kd as f32,
            mass_kg: m as f32,
            coulomb_n: c.coulomb_n() as f32,
            excess_n: (c.static_n() - c.coulomb_n()) as f32,
            inv_stribeck_velocity: (1.0 / c.stribeck_velocity_m_per_s()) as f32,
            shape: c.shape() as f32,
            viscous: viscous as f32,
            band: band as f32,
        }
    }
}

/// The exponential Stribeck curve in single precision, `F_C + (F_S − F_C) e^{−r^σ}` at the scaled speed
/// `r = |v|/V_S` (`excess = F_S − F_C`): `r²` by a multiplication for σ = 2, else `expf(σ logf r)`.
#[inline(always)]
pub(crate) fn exponential_curve_f32(r: f32, coulomb: f32, excess: f32, shape: f32) -> f32 {
    let rs = if shape == 2.0 {
        r * r
    } else if r > 0.0 {
        libm::expf(shape * libm::logf(r))
    } else {
        0.0
    };
    coulomb + excess * libm::expf(-rs)
}

impl FeedforwardF32 {
    /// `F̂(v)` in single precision: `F_C + (F_S − F_C) e^{−(|v|/V_S)^σ}` times the smoothed sign, plus
    /// the viscous term.
    #[inline]
    pub fn friction(&self, v: f32) -> f32 {
        let sign = smoothed_sign(v, self.band);
        let r = v.abs() * self.inv_stribeck_velocity;
        exponential_curve_f32(r, self.coulomb_n, self.excess_n, self.shape) * sign + self.viscous * v
    }
}

impl ControllerF32 for FeedforwardF32 {
    type State = ();
    fn initial_state(&self) {}
    fn term_names(&self) -> &'static [&'static str] {
        &["p", "d", "feedforward", "friction"]
    }
    #[inline]
    fn step_f32(&self, _: &mut (), m: &MeasurementF32, r: &SetpointF32, _dt: f32, terms: &mut [f32]) -> f32 {
        let (e, de) = (r.x_m - m.x_m, r.v_m_per_s - m.v_m_per_s);
        let f = self.friction(r.v_m_per_s);
        pd_plus([self.kp, self.kd, self.mass_kg], e, de, r.a_m_per_s2, f, terms)
    }
}

/// The samples after which the adaptive compensator's time stops growing in `f32` (2²⁴: beyond it an
/// `f32` no longer counts every sample); its robust gain has long reached its cap by then.
const TIME_SAMPLES_MAX: u32 = 1 << 24;

impl ControllerF32 for AdaptiveGmsF32 {
    type State = <AdaptiveGmsF32 as Controller>::State;
    fn initial_state(&self) -> Self::State {
        Controller::initial_state(self)
    }
    fn term_names(&self) -> &'static [&'static str] {
        Controller::term_names(self)
    }
    #[inline]
    fn step_f32(&self, s: &mut Self::State, m: &MeasurementF32, r: &SetpointF32, dt: f32, terms: &mut [f32]) -> f32 {
        self.step_witnessed::<false>(s, m, r, dt, terms).0
    }
    fn state_is_finite(&self, s: &Self::State) -> bool {
        Controller::state_is_finite(self, s)
    }
    /// From the law's witness (the sum of the estimates the step wrote), not a second pass over the
    /// state: about 150 instructions a step less on a Cortex-M4F.
    #[inline]
    fn step_checked_f32(
        &self,
        s: &mut Self::State,
        m: &MeasurementF32,
        r: &SetpointF32,
        dt: f32,
        terms: &mut [f32],
    ) -> (f32, bool) {
        let (u, witness) = self.step_witnessed::<true>(s, m, r, dt, terms);
        (u, u.is_finite() && self.witness_holds(s, witness))
    }
}

impl AdaptiveGmsF32 {
    #[inline(always)]
    fn step_witnessed<const W: bool>(
        &self,
        s: &mut AdaptiveGmsStateOf<f32>,
        m: &MeasurementF32,
        r: &SetpointF32,
        dt: f32,
        terms: &mut [f32],
    ) -> (f32, f32) {
        let q = Sample {
            t_s: m.sample.min(TIME_SAMPLES_MAX) as f32 * dt,
            x_m: m.x_m,
            v_m_per_s: m.v_m_per_s,
            x_ref_m: r.x_m,
            v_ref_m_per_s: r.v_m_per_s,
            a_ref_m_per_s2: r.a_m_per_s2,
            dt,
        };
        let mut t = [0.0f32; 4];
        let out = self.step_sample::<W>(s, &q, &mut t);
        terms[..4].copy_from_slice(&t);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{Measurement, Setpoint};

    fn stream(n: usize) -> Vec<(MeasurementF32, SetpointF32)> {
        (0..n)
            .map(|k| {
                let t = k as f32 * 1e-4;
                let x = 1e-3 * libm::sinf(3.0 * t);
                let v = 3e-3 * libm::cosf(3.0 * t);
                let m = MeasurementF32 {
                    sample: k as u32,
                    x_m: x - 2e-7,
                    v_m_per_s: v * 0.99,
                };
                let r = SetpointF32 {
                    x_m: x,
                    v_m_per_s: v,
                    a_m_per_s2: -9e-3 * libm::sinf(3.0 * t),
                };
                (m, r)
            })
            .collect()
    }

    /// The f32 twin against the f64 law on the same samples: the same force to f32's rounding.
    fn close<C: Controller, S: ControllerF32>(c64: &C, c32: &S, rel: f64) {
        let (mut s64, mut s32) = (c64.initial_state(), c32.initial_state());
        let (mut t64, mut t32) = ([0.0f64; 4], [0.0f32; 4]);
        let mut worst = 0.0f64;
        let mut scale = 0.0f64;
        for (m, r) in stream(20_000) {
            let m64 = Measurement {
                t_s: m.sample as f64 * 1e-4,
                x_m: m.x_m as f64,
                v_m_per_s: m.v_m_per_s as f64,
            };
            let r64 = Setpoint {
                x_m: r.x_m as f64,
                v_m_per_s: r.v_m_per_s as f64,
                a_m_per_s2: r.a_m_per_s2 as f64,
            };
            let u64 = c64.step(&mut s64, &m64, &r64, 1e-4, &mut t64);
            let u32 = c32.step_f32(&mut s32, &m, &r, 1e-4, &mut t32) as f64;
            worst = worst.max((u64 - u32).abs());
            scale = scale.max(u64.abs());
        }
        assert!(worst <= rel * scale, "worst {worst:e} of {scale:e}");
    }

    /// The f32 error's floor is the position's: x ≈ 1 mm carries 1e-10 m of rounding in `f32`, which
    /// `k_P = 4e4` turns into 4e-6 N of the 0.17 N the stream needs (2.5e-5 of it).
    #[test]
    fn the_twins_are_the_f64_laws_to_f32_rounding() {
        close(&Pid::paper_pid(), &Pid::paper_pid().single(), 2e-4);
        for order in [1, 2] {
            let dob = Dob::new(4e4, 200.0, 1.0, 3000.0, order).unwrap();
            // open loop, the observer integrates the stream's PD error (its command grows to 33 N): its
            // f32 rounding with it
            close(&dob, &dob.single(1e-4).unwrap(), 1e-3);
        }
        let ff = FrictionFeedforward::new(4e4, 200.0, 1.0, ExponentialStribeck::paper(), 0.1, 1e-5).unwrap();
        close(&ff, &ff.single(), 2e-4);
        let ad = AdaptiveGmsF32::new(super::super::AdaptiveGmsDesign::paper().params().unwrap()).unwrap();
        let ad64 = super::super::AdaptiveGms::new(super::super::AdaptiveGmsDesign::paper().params().unwrap()).unwrap();
        close(&ad64, &ad, 1e-3);
    }

    /// `step_checked_f32`'s answer (the adaptive law's witness, the PID's force) against the plain
    /// step followed by `state_is_finite` on a copy of the same state: on the stream, and on samples
    /// so large that single precision overflows and the estimates become infinite or NaN.
    fn checked_agrees<C: ControllerF32>(c: &C) -> usize
    where
        C::State: Clone,
    {
        let (mut a, mut b) = (c.initial_state(), c.initial_state());
        let (mut ta, mut tb) = ([0.0f32; 4], [0.0f32; 4]);
        let mut faults = 0;
        let samples = stream(3000);
        for (k, (m, r)) in samples.into_iter().enumerate() {
            // from sample 2000 on the reference runs off past 1e36 m, to where f32 overflows
            let r = if k >= 2000 {
                SetpointF32 {
                    x_m: 1e36 * (k - 1999) as f32,
                    ..r
                }
            } else {
                r
            };
            let (u, finite) = c.step_checked_f32(&mut a, &m, &r, 1e-4, &mut ta);
            let u_b = c.step_f32(&mut b, &m, &r, 1e-4, &mut tb);
            assert_eq!(u.to_bits(), u_b.to_bits(), "sample {k}");
            assert_eq!(finite, u_b.is_finite() && c.state_is_finite(&b), "sample {k}");
            if !finite {
                faults += 1;
                break; // a C instance stops here (faulted)
            }
        }
        faults
    }

    #[test]
    fn the_checked_step_says_what_the_state_says() {
        let ad = AdaptiveGmsF32::new(super::super::AdaptiveGmsDesign::paper().params().unwrap()).unwrap();
        assert_eq!(checked_agrees(&ad), 1, "the run-off must fault");
        assert_eq!(checked_agrees(&Pid::paper_pid().single()), 1);
        // and a state made non-finite by hand is found however it got there
        let (m, r) = stream(1)[0];
        for field in 0..4 {
            let mut s = ControllerF32::initial_state(&ad);
            match field {
                0 => s.stiffness_n_per_m[2] = f32::NAN,
                1 => s.deflection_m[1] = f32::INFINITY,
                2 => s.mass_kg = f32::NAN,
                _ => s.delta_n = f32::NEG_INFINITY,
            }
            let (_, finite) = ad.step_checked_f32(&mut s, &m, &r, 1e-4, &mut [0.0; 4]);
            assert!(!finite, "field {field}");
        }
    }

    #[test]
    fn a_dob_beyond_nyquist_has_no_single_precision_twin() {
        let dob = Dob::new(4e4, 200.0, 1.0, 40_000.0, 1).unwrap();
        assert!(dob.single(1e-4).is_none());
        assert!(dob.single(1e-5).is_some());
    }
}

//! The oracle compensator: the feedback of eq. (20) with the plant's *true* friction and mass.
//! Simulation only: it reads the [`Truth`], so it lives here and not in the drive crate.
//!
//! `u = m ẍ_d + κ e_2 + e_1 + m κ ė_1 + F_f(true)`. It cannot exist on hardware (friction is not
//! measured); in simulation it shows how much room friction leaves, the yardstick for the
//! adaptive compensator. Sampled with a zero-order hold it is not perfect: F_f moves within a sample.

use frictionlab_core::control::{eq20_feedback, Measurement, Setpoint};
use frictionlab_core::error::{check, ParamError};

use crate::closed_loop::{LoopController, Truth};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oracle {
    mass_kg: f64,
    kappa: f64,
}

impl Oracle {
    pub fn new(mass_kg: f64, kappa: f64) -> Result<Self, ParamError> {
        check::positive("mass_kg", mass_kg)?;
        check::positive("kappa", kappa)?;
        Ok(Self { mass_kg, kappa })
    }
}

impl LoopController for Oracle {
    type State = ();
    fn initial_state(&self) {}
    fn term_names(&self) -> &'static [&'static str] {
        &["feedforward", "feedback", "friction"]
    }
    fn state_is_finite(&self, _: &()) -> bool {
        true
    }
    #[inline]
    fn step(&self, _: &mut (), m: &Measurement, truth: &Truth, r: &Setpoint, _dt: f64, terms: &mut [f64]) -> f64 {
        let (ff, fb, _) = eq20_feedback(self.mass_kg, self.kappa, m, r);
        terms[0] = ff;
        terms[1] = fb;
        terms[2] = truth.friction_n;
        ff + fb + truth.friction_n
    }
}

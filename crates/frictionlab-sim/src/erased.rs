//! A controller of any type behind one type, for the code that would otherwise be compiled once per
//! pair of plant model and controller type.
//!
//! The closed loop is generic over the plant's friction model (its integrator is the hot loop) and
//! over the controller. A front that runs every registered controller on every registered model
//! (the Python binding: 12 plant types × 19 controller types × three kinds of run) compiles the
//! loop once per triple when both stay generic. [`Erased`] cuts the product: the loop is compiled
//! once per plant type over `Erased`, and each controller's step once, behind one virtual call a
//! sample (the plant's integration is tens of nanoseconds a sample; a call through a pointer is about
//! one). The controller's finiteness check runs inside the same call, so a sample costs one.
//! docs/benchmarks.md measures what it costs.

use frictionlab_core::control::{Measurement, Setpoint};

use crate::closed_loop::{LoopController, Truth};

/// One controller and its state, stepped through one virtual call a sample.
trait Step {
    /// `step` or `step_deferred`: the force, and whether the state is finite after it (two registers).
    fn step(
        &mut self,
        m: &Measurement,
        truth: &Truth,
        r: &Setpoint,
        dt_s: f64,
        terms: &mut [f64],
        defer: bool,
    ) -> (f64, bool);
    fn clone_box<'s>(&self) -> Box<dyn Step + 's>
    where
        Self: 's;
}

/// A controller `c` with its state.
struct With<'c, C: LoopController> {
    c: &'c C,
    state: C::State,
}

impl<'c, C: LoopController> Step for With<'c, C> {
    #[inline(always)]
    fn step(
        &mut self,
        m: &Measurement,
        truth: &Truth,
        r: &Setpoint,
        dt_s: f64,
        terms: &mut [f64],
        defer: bool,
    ) -> (f64, bool) {
        let u = if defer {
            self.c.step_deferred(&mut self.state, m, truth, r, dt_s, terms)
        } else {
            self.c.step(&mut self.state, m, truth, r, dt_s, terms)
        };
        (u, self.c.state_is_finite(&self.state))
    }
    fn clone_box<'s>(&self) -> Box<dyn Step + 's>
    where
        Self: 's,
    {
        Box::new(With {
            c: self.c,
            state: self.state.clone(),
        })
    }
}

/// A controller of any type with the state it starts from, as one [`LoopController`].
pub struct Erased<'c> {
    names: &'static [&'static str],
    start: Box<dyn Step + 'c>,
}

/// [`Erased`]'s state: the controller's own, behind the pointer, and whether its last step left it
/// finite.
pub struct ErasedState<'c> {
    inner: Box<dyn Step + 'c>,
    finite: bool,
}

impl core::fmt::Debug for ErasedState<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("ErasedState")
            .field("finite", &self.finite)
            .finish_non_exhaustive()
    }
}

impl core::fmt::Debug for Erased<'_> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Erased")
            .field("terms", &self.names)
            .finish_non_exhaustive()
    }
}

impl Clone for ErasedState<'_> {
    fn clone(&self) -> Self {
        Self {
            inner: self.inner.clone_box(),
            finite: self.finite,
        }
    }
}

impl<'c> Erased<'c> {
    /// `controller` from its own initial state.
    pub fn at_start<C: LoopController + 'c>(controller: &'c C) -> Self
    where
        C::State: 'c,
    {
        Self::new(controller, controller.initial_state())
    }

    /// `controller` from `start`.
    pub fn new<C: LoopController + 'c>(controller: &'c C, start: C::State) -> Self
    where
        C::State: 'c,
    {
        Self {
            names: controller.term_names(),
            start: Box::new(With {
                c: controller,
                state: start,
            }),
        }
    }
}

impl ErasedState<'_> {
    #[inline(always)]
    fn step(&mut self, m: &Measurement, truth: &Truth, r: &Setpoint, dt_s: f64, terms: &mut [f64], defer: bool) -> f64 {
        let (u, finite) = self.inner.step(m, truth, r, dt_s, terms, defer);
        self.finite = finite;
        u
    }
}

impl<'c> LoopController for Erased<'c> {
    type State = ErasedState<'c>;
    fn initial_state(&self) -> Self::State {
        ErasedState {
            inner: self.start.clone_box(),
            finite: true,
        }
    }
    fn term_names(&self) -> &'static [&'static str] {
        self.names
    }
    #[inline(always)]
    fn step(
        &self,
        state: &mut Self::State,
        m: &Measurement,
        truth: &Truth,
        r: &Setpoint,
        dt_s: f64,
        terms: &mut [f64],
    ) -> f64 {
        state.step(m, truth, r, dt_s, terms, false)
    }
    #[inline(always)]
    fn step_deferred(
        &self,
        state: &mut Self::State,
        m: &Measurement,
        truth: &Truth,
        r: &Setpoint,
        dt_s: f64,
        terms: &mut [f64],
    ) -> f64 {
        state.step(m, truth, r, dt_s, terms, true)
    }
    #[inline(always)]
    fn state_is_finite(&self, state: &Self::State) -> bool {
        state.finite
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::closed_loop::{run_closed_loop, LoopOptions, LoopOutput};
    use crate::error::SimError;
    use crate::plant::Plant;
    use crate::reference::Reference;
    use crate::sensing::Sensing;
    use frictionlab_core::control::{AdaptiveGms, AdaptiveGmsParams, Pid};

    fn run<C: LoopController>(c: &C, start: C::State, opts: &LoopOptions) -> Result<LoopOutput<C::State>, SimError> {
        let plant = Plant::paper();
        let r = Reference::triangle(2e-3, 0.5, 0.1, opts.t_end_s).unwrap();
        let extra = |_: &_, m: &Measurement, _: &Truth, sp: &Setpoint, out: &mut Vec<f64>| out.push(sp.x_m - m.x_m);
        run_closed_loop(&plant, plant.rest_state(), c, start, &r, opts, extra, |_| true)
    }

    /// Behind [`Erased`], a controller gives the same run to the bit: the PID, and the adaptive
    /// compensator, whose unrecorded samples are deferred steps, behind a 10 nm encoder.
    #[test]
    fn an_erased_controller_runs_bit_for_bit_as_itself() {
        let opts = LoopOptions {
            record_every: 7,
            sensing: Sensing {
                encoder_resolution_m: 1e-8,
                ..Sensing::ideal()
            },
            ..LoopOptions::new(0.6)
        };
        let pid = Pid::paper_pid();
        let adaptive = AdaptiveGms::new(AdaptiveGmsParams::paper()).unwrap();
        let want = run(&pid, pid.initial_state(), &opts).unwrap();
        let e = Erased::new(&pid, LoopController::initial_state(&pid));
        let got = run(&e, e.initial_state(), &opts).unwrap();
        assert_eq!(got.recording, want.recording);
        assert_eq!(got.steps, want.steps);

        let direct = run(&adaptive, LoopController::initial_state(&adaptive), &opts).unwrap();
        let e = Erased::new(&adaptive, LoopController::initial_state(&adaptive));
        let got = run(&e, e.initial_state(), &opts).unwrap();
        assert_eq!(got.recording, direct.recording);
        assert!(
            direct.recording.terms.iter().any(|&t| t != 0.0),
            "the compensator's terms are recorded"
        );
        // a clone starts where the original starts
        let again = run(&e, e.initial_state().clone(), &opts).unwrap();
        assert_eq!(again.recording, direct.recording);
    }

    fn blow_up<S>(r: Result<LoopOutput<S>, SimError>) -> String {
        match r {
            Ok(out) => panic!("no blow-up: {} samples", out.recording.x_ref.len()),
            Err(e) => e.to_string(),
        }
    }

    /// A run that blows up says so at the same sample behind [`Erased`] as without it.
    #[test]
    fn an_erased_controller_blows_up_when_it_does() {
        // the paper's gains sampled at 20 Hz: unstable
        let opts = LoopOptions {
            sample_s: 5e-2,
            ..LoopOptions::new(20.0)
        };
        let pid = Pid::paper_pd();
        let want = blow_up(run(&pid, pid.initial_state(), &opts));
        let e = Erased::new(&pid, LoopController::initial_state(&pid));
        let got = blow_up(run(&e, e.initial_state(), &opts));
        assert_eq!(got, want);
        assert!(want.contains("t = "), "{want}");
    }
}

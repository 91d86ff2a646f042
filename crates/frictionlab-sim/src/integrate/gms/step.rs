//! One pass of [`Integrator::advance`]'s loop, in its three parts: the step's choice (the modes
//! frozen, the step's start, the step graded towards the Stribeck curve's onset singularity), a
//! composed run where one can be taken, the trial step (RK4 with its checks), and the resolution of
//! the switches the trial step crossed (accepted, a switch located and applied, or a velocity zero
//! approached by a shorter step).
use frictionlab_core::stribeck::OnsetSingularity;

use super::rk4::{rk4_from_start, StepStart};
use super::series::inverse_s;
use super::Integrator;
use crate::error::SimError;
use crate::integrate::{non_finite, Stepper, SubSteps, SwitchHandling};
use crate::plant::{Plant, PlantState};

/// What a composed run's attempt came to.
pub(super) enum RunOutcome {
    /// No run (it could not open, or took no step): take the step one at a time.
    NotTaken,
    /// A run took this many sub-steps and was closed.
    Took(u64),
    /// A run took every remaining sub-step and stays open into the next call.
    LeftOpen,
}

/// Which buffer [`Integrator::step_from_start`] writes: the trial step's end, or an event probe's.
#[derive(Debug, Clone, Copy)]
pub(super) enum StepBuffer {
    Trial,
    Probe,
}

/// The located switches and the refinements towards a velocity zero in one sub-step, each bounded.
#[derive(Debug, Default)]
pub(super) struct SwitchTally {
    switches: usize,
    refinements: usize,
}

impl Integrator {
    /// RK4 over `h` from the current step's start (`self.start`, its first stage already taken) at
    /// `(t, y)` with the modes frozen into `self.coef`: the trial step, and each probe of event
    /// location (so that a probe at `h` reproduces the trial step).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn step_from_start(
        &mut self,
        plant: &Plant,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
        t: f64,
        h: f64,
        y: &[f64],
        into: StepBuffer,
    ) {
        let out = match into {
            StepBuffer::Trial => &mut self.buf.trial,
            StepBuffer::Probe => &mut self.buf.probe,
        };
        rk4_from_start(
            plant,
            (&self.coef, inverse_s(&self.cache.series, self.any_slip)),
            &self.start,
            u,
            t,
            h,
            y,
            out,
            [
                &mut self.buf.k1,
                &mut self.buf.k2,
                &mut self.buf.k3,
                &mut self.buf.k4,
                &mut self.buf.tmp,
            ],
        );
    }

    /// Freezes the modes, starts the step at `(t, state)` under `u` and returns its length: to the
    /// sub-step's end `tb`, or shorter where it is graded towards the Stribeck curve's onset
    /// singularity or a located velocity zero (`located_zero`).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn choose_step(
        &mut self,
        plant: &Plant,
        state: &PlantState,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
        t: f64,
        tb: f64,
        sing: Option<OnsetSingularity>,
        located_zero: Option<f64>,
    ) -> f64 {
        let mut h = tb - t;
        self.any_slip = plant.friction().freeze(&state.modes, &mut self.coef);
        let stale = self.any_slip && !self.series_covers(plant, state.y[1]);
        if stale {
            self.cache.series = None;
        }
        let inv_s = inverse_s(&self.cache.series, self.any_slip);
        let u0 = u(t, state.y[0], state.y[1]);
        self.start = StepStart::new(
            plant,
            &self.coef,
            inv_s,
            u0,
            &state.y,
            &mut self.buf.k1,
            self.opts.use_reduction,
        );
        self.stats.reduced_steps += self.start.reduced as u64;
        if stale {
            self.renew_series(plant, state.y[1], self.start.accel);
        }
        self.stats.series_steps += (self.any_slip && self.cache.series.is_some()) as u64;
        if self.opts.handling == SwitchHandling::Locate {
            if let Some(s) = self.graded_step(sing, state.y[1], self.start.accel, t, located_zero.map(|tz| tz - t)) {
                h = h.min(s);
            }
        }
        h
    }

    /// A composed run from sub-step `j` (the step chosen covers it whole): the sub-steps it took, or
    /// that it stays open; if it cannot be taken, runs are blocked until the next call.
    #[inline]
    pub(super) fn try_run(
        &mut self,
        plant: &Plant,
        state: &mut PlantState,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
        grid: &SubSteps,
        j: u64,
        sing: Option<OnsetSingularity>,
    ) -> RunOutcome {
        if self.open_run(plant, state, grid, j) {
            let done = self.run_steps(plant, u, grid, j, sing, true);
            if done > 0 {
                if j + done == grid.n && self.opts.defer_blocks {
                    self.write_run_xv(state);
                    self.composed.open = true;
                    return RunOutcome::LeftOpen;
                }
                self.close_run(state);
                return RunOutcome::Took(done);
            }
        }
        self.composed.blocked = true;
        RunOutcome::NotTaken
    }

    /// The trial step of length `h` from `(t, state)` into the trial buffer, checked (finite; the
    /// curve positive where it may not be); returns where it ends (exactly `tb` when it reaches the
    /// sub-step's end).
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn trial_step(
        &mut self,
        plant: &Plant,
        state: &PlantState,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
        t: f64,
        h: f64,
        tb: f64,
        check_curve: bool,
    ) -> Result<f64, SimError> {
        self.step_from_start(plant, u, t, h, &state.y, StepBuffer::Trial);
        self.stats.steps += 1;
        if let Some(bad) = self.buf.trial.iter().position(|v| !v.is_finite()) {
            return Err(non_finite(plant.friction(), bad, t + h, t));
        }
        let t_next = if h == tb - t { tb } else { t + h };
        if check_curve && self.any_slip {
            for v in [state.y[1], self.buf.trial[1]] {
                let s = plant.friction().stribeck(v);
                if !(s > 0.0) {
                    return Err(SimError::StribeckNotPositive {
                        t_s: t_next,
                        speed_m_per_s: v.abs(),
                        s_n: s,
                    });
                }
            }
        }
        Ok(t_next)
    }

    /// The switches the trial step crossed, resolved: the state advanced to the step's end (no
    /// switch) or to the earliest located switch with the modes updated, and the new time; or
    /// `None`, a velocity zero too far to jump to, approached by the next (graded) step.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub(super) fn resolve(
        &mut self,
        plant: &Plant,
        state: &mut PlantState,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
        t: f64,
        h: f64,
        t_next: f64,
        tb: f64,
        sing: Option<OnsetSingularity>,
        limit: usize,
        located_zero: &mut Option<f64>,
        tally: &mut SwitchTally,
    ) -> Result<Option<f64>, SimError> {
        match self.opts.handling {
            SwitchHandling::StepEnd => {
                state.y.copy_from_slice(&self.buf.trial);
                self.t_now = t_next;
                self.settle_modes(plant, state);
                Ok(Some(t_next))
            }
            SwitchHandling::Locate => match self.earliest_switch(plant, state, u, t, h) {
                None => {
                    state.y.copy_from_slice(&self.buf.trial);
                    *located_zero = located_zero.filter(|&tz| tz > t_next);
                    Ok(Some(t_next))
                }
                Some((tau, slip_end)) => {
                    // The zero as graded_step will see it, (t + τ) − t, which may round below τ:
                    // deciding on τ itself could refine towards a zero that graded_step then deems
                    // close enough to jump, without progress.
                    let zero_at = t + tau;
                    if slip_end && zero_at - t > self.jump_distance(sing, self.start.accel, t) {
                        // too far to jump to the zero in one step: approach it
                        *located_zero = Some(zero_at);
                        tally.refinements += 1;
                        if tally.refinements > 64 * limit {
                            return Err(SimError::TooManySwitches { t_s: tb, limit });
                        }
                        return Ok(None);
                    }
                    state.y.copy_from_slice(&self.buf.best);
                    let t_new = if tau >= h { t_next } else { t + tau };
                    *located_zero = None;
                    self.t_now = t_new;
                    self.settle_modes(plant, state);
                    tally.switches += 1;
                    if tally.switches > limit {
                        return Err(SimError::TooManySwitches { t_s: tb, limit });
                    }
                    Ok(Some(t_new))
                }
            },
        }
    }
}

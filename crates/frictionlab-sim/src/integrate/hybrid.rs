//! Fixed-step RK4 with located mode switches, for any [`FrictionModel`].
//!
//! The method of the GMS integrator without its specialisations: within a step the modes are
//! frozen, so the right-hand side ([`Plant::rhs`]) is smooth and RK4 keeps its order; after each
//! trial step every element's switching function ([`FrictionModel::switching_value`]) is checked,
//! and the earliest one that fires ([`FrictionModel::fires`]) is located by Illinois regula falsi
//! on `τ ↦ g(RK4_τ(y_0))`. The step is redone to that instant (the first representable point past
//! the crossing), the model's rules update the modes ([`FrictionModel::update_modes`]) and
//! integration restarts from there; the grid of step ends is kept. The states are continuous at a
//! switch. Nothing in the step loop allocates.
//!
//! A model without modes (`modes() == 0`) is plain RK4.

use frictionlab_core::friction::FrictionModel;

use super::{
    non_finite, Stepper, StepperOptions, SubSteps, SwitchCounts, SwitchEvent, SwitchHandling, Switches,
    MAX_SWITCHES_PER_STEP_PER_BLOCK,
};
use crate::error::{check_step, SimError};
use crate::plant::{Plant, PlantState};

/// RK4 with located switches over [`FrictionModel`]'s hooks alone.
#[derive(Debug, Clone)]
pub struct HybridRk4 {
    max_step_s: f64,
    /// The largest `|λ| h` of a step, λ the model's fastest rate ([`StepperOptions::max_rate_times_step`]).
    max_rate_times_step: f64,
    handling: SwitchHandling,
    steps: u64,
    switches: Switches,
    t_now: f64,
    buf: Buffers,
}

/// RK4's stages and trial states, each `2 + states` long.
#[derive(Debug, Clone)]
struct Buffers {
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
    trial: Vec<f64>,
    probe: Vec<f64>,
    best: Vec<f64>,
}

impl HybridRk4 {
    /// An integrator for a model with `states` internal states and `modes` switching elements.
    pub fn new(states: usize, modes: usize, max_step_s: f64, handling: SwitchHandling) -> Result<Self, SimError> {
        check_step("dt", max_step_s)?;
        let n = 2 + states;
        Ok(Self {
            max_step_s,
            max_rate_times_step: MAX_RATE_TIMES_STEP,
            handling,
            steps: 0,
            switches: Switches::new(modes),
            t_now: 0.0,
            buf: Buffers {
                k: [vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]],
                tmp: vec![0.0; n],
                trial: vec![0.0; n],
                probe: vec![0.0; n],
                best: vec![0.0; n],
            },
        })
    }

    /// The earliest switch in the trial step `[t, t+h]` (its end in `buf.trial`): its offset, with
    /// the state there left in `buf.best`; `None` if no switching function fired.
    fn earliest_switch<F: FrictionModel>(
        &mut self,
        plant: &Plant<F>,
        state: &PlantState<F::Mode>,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
        t: f64,
        h: f64,
    ) -> Option<f64> {
        let g = plant.friction();
        let mut best = f64::INFINITY;
        // the applied force at the step's ends, for a model whose switching depends on it
        let (u0, u1) = if F::USES_FORCE {
            let end = &self.buf.trial;
            (u(t, state.y[0], state.y[1]), u(t + h, end[0], end[1]))
        } else {
            (0.0, 0.0)
        };
        for i in 0..g.modes() {
            let mode = state.modes[i];
            let end = &self.buf.trial;
            let g1 = g.switching_value_with_force(i, mode, end[1], &end[2..], u1);
            if !g.fires(mode, g1) {
                continue;
            }
            let g0 = g.switching_value_with_force(i, mode, state.y[1], &state.y[2..], u0);
            let tau = self.locate(plant, state, u, t, h, i, g0, g1, best);
            best = best.min(tau);
        }
        best.is_finite().then_some(best)
    }

    /// Illinois regula falsi over `[0, h]` for element `i`'s switching function; returns the first
    /// τ at which it fires, the state there left in `buf.best` if τ < `best_so_far`.
    #[allow(clippy::too_many_arguments)]
    fn locate<F: FrictionModel>(
        &mut self,
        plant: &Plant<F>,
        state: &PlantState<F::Mode>,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
        t: f64,
        h: f64,
        i: usize,
        ga: f64,
        gb: f64,
        best_so_far: f64,
    ) -> f64 {
        let g = plant.friction();
        let mode = state.modes[i];
        let (b, b_is_trial) = super::first_firing(t, h, ga, gb, |c| {
            let Buffers {
                k, tmp, probe, best, ..
            } = &mut self.buf;
            rk4(plant, &state.modes, u, t, c, &state.y, probe, k, tmp);
            let uc = if F::USES_FORCE {
                u(t + c, probe[0], probe[1])
            } else {
                0.0
            };
            let gc = g.switching_value_with_force(i, mode, probe[1], &probe[2..], uc);
            let fired = g.fires(mode, gc);
            if fired && c < best_so_far {
                best.copy_from_slice(probe);
            }
            (gc, fired)
        });
        if b_is_trial && b < best_so_far {
            self.buf.best.copy_from_slice(&self.buf.trial);
        }
        b
    }
}

impl<F: FrictionModel> Stepper<F> for HybridRk4 {
    fn for_plant(plant: &Plant<F>, max_step_s: f64, handling: SwitchHandling) -> Result<Self, SimError> {
        let g = plant.friction();
        Self::new(g.states(), g.modes(), max_step_s, handling)
    }

    fn configure(&mut self, opts: &StepperOptions) {
        self.switches.log_first(opts.log_switches);
        self.max_rate_times_step = opts.max_rate_times_step;
    }

    fn settle_modes(&mut self, plant: &Plant<F>, state: &mut PlantState<F::Mode>) {
        self.switches.settle(plant.friction(), self.t_now, state);
    }

    fn advance(
        &mut self,
        plant: &Plant<F>,
        state: &mut PlantState<F::Mode>,
        t0_s: f64,
        t1_s: f64,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
    ) -> Result<(), SimError> {
        if !plant.fits(state) || self.buf.trial.len() != state.y.len() {
            return Err(SimError::input(
                "state",
                format!(
                    "has {} values and {} modes; the integrator was made for {} values and the model has {} modes",
                    state.y.len(),
                    state.modes.len(),
                    self.buf.trial.len(),
                    plant.friction().modes()
                ),
            ));
        }
        self.t_now = t0_s;
        let span = t1_s - t0_s;
        if !(span > 0.0) {
            return Ok(());
        }
        let n = ((span / self.max_step_s) * (1.0 - 1e-9)).ceil().max(1.0) as u64;
        let grid = SubSteps { t0_s, t1_s, n };
        if F::USES_FORCE {
            // the force may have jumped at t0 (a held input's new sample): a stuck body breaks away now
            let u0 = u(t0_s, state.y[0], state.y[1]);
            self.switches.settle_under(plant.friction(), t0_s, state, Some(u0));
        }
        let limit = MAX_SWITCHES_PER_STEP_PER_BLOCK * plant.friction().modes().max(1);
        for j in 0..n {
            let (ta, tb) = grid.bounds(j);
            let mut t = ta;
            let mut switches = 0usize;
            let mut bounded_steps = 0u64;
            while t < tb {
                // a stiff model's step is bounded by its fastest rate (see `MAX_RATE_TIMES_STEP`)
                let rate = plant.friction().fastest_rate(state.y[1], &state.y[2..]);
                let (h, end) = match bounded_step(rate, tb - t, self.max_rate_times_step) {
                    Some(hb) => {
                        bounded_steps += 1;
                        if bounded_steps > MAX_BOUNDED_STEPS {
                            return Err(SimError::TooStiff {
                                t_s: t,
                                rate_per_s: rate,
                                steps: MAX_BOUNDED_STEPS,
                            });
                        }
                        (hb, t + hb)
                    }
                    None => (tb - t, tb),
                };
                {
                    let Buffers { k, tmp, trial, .. } = &mut self.buf;
                    rk4(plant, &state.modes, u, t, h, &state.y, trial, k, tmp);
                }
                self.steps += 1;
                if let Some(bad) = self.buf.trial.iter().position(|v| !v.is_finite()) {
                    return Err(non_finite(plant.friction(), bad, t + h, t));
                }
                let located = match self.handling {
                    SwitchHandling::Locate => self.earliest_switch(plant, state, u, t, h),
                    SwitchHandling::StepEnd => None,
                };
                match located {
                    Some(tau) if tau < h => {
                        state.y.copy_from_slice(&self.buf.best);
                        t += tau;
                        switches += 1;
                        if switches > limit {
                            return Err(SimError::TooManySwitches { t_s: tb, limit });
                        }
                    }
                    Some(_) => {
                        state.y.copy_from_slice(&self.buf.best);
                        t = end;
                    }
                    None => {
                        state.y.copy_from_slice(&self.buf.trial);
                        t = end;
                    }
                }
                self.t_now = t;
                if let Some((i, value, bound)) = plant.friction().state_out_of_bounds(state.y[1], &state.y[2..]) {
                    return Err(SimError::StateOutOfBounds {
                        t_s: t,
                        state: plant.friction().state_label(i).to_string(),
                        value,
                        bound,
                    });
                }
                // the modes change only where a switching function fired (or, checking at step ends,
                // wherever the step ended)
                if located.is_some() || self.handling == SwitchHandling::StepEnd {
                    let force = F::USES_FORCE.then(|| u(t, state.y[0], state.y[1]));
                    self.switches.settle_under(plant.friction(), t, state, force);
                }
            }
        }
        Ok(())
    }

    fn counts(&self) -> &SwitchCounts {
        &self.switches.counts
    }
    fn steps(&self) -> u64 {
        self.steps
    }
    fn switch_log(&self) -> &[SwitchEvent] {
        self.switches.log()
    }
}

/// The default largest `|λ| h` a step may take ([`StepperOptions::max_rate_times_step`]), with λ the
/// model's [`FrictionModel::fastest_rate`] at the step's start. RK4's stability limit on a decaying mode is 2.785; at 0.5 its amplification
/// `R(−0.5) = 0.60677` is within 3e-4 of `e^{−0.5}`, so the bristle's transients are followed, not
/// merely kept stable (the convergence study is in docs/models.md).
pub const MAX_RATE_TIMES_STEP: f64 = 0.5;

/// More bounded sub-steps than this within one step of the grid is reported as too stiff.
pub const MAX_BOUNDED_STEPS: u64 = 1 << 20;

/// The step a rate `rate` allows under the bound `rate_step` on `|λ| h`, if it is shorter than `span`.
#[inline]
fn bounded_step(rate: f64, span: f64, rate_step: f64) -> Option<f64> {
    (rate.is_finite() && rate * span > rate_step).then(|| rate_step / rate)
}

/// One classical RK4 step of size `h` from `(t, y0)` into `out`, modes frozen; `u(t, x, v)` at
/// every stage.
#[allow(clippy::too_many_arguments)]
#[inline]
fn rk4<F: FrictionModel>(
    plant: &Plant<F>,
    modes: &[F::Mode],
    u: &mut impl FnMut(f64, f64, f64) -> f64,
    t: f64,
    h: f64,
    y0: &[f64],
    out: &mut [f64],
    [k1, k2, k3, k4]: &mut [Vec<f64>; 4],
    tmp: &mut [f64],
) {
    plant.rhs(modes, u(t, y0[0], y0[1]), y0, k1);
    super::rk4_after_k1(
        |uc, y, dy| plant.rhs(modes, uc, y, dy),
        u,
        t,
        h,
        y0,
        out,
        k1,
        [k2, k3, k4, tmp],
    );
}

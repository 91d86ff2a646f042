//! Fixed-step RK4 for the plant with located friction-mode switches.
//!
//! Within a step the modes (and each slipping block's direction) are frozen, so the
//! right-hand side is smooth and RK4 keeps its order. After each trial step the switching
//! functions are checked:
//! * a slipping block: `g = dir·v`, switches when `g ≤ 0` (velocity through zero);
//! * a sticking block: `g = α_i s(|v|)(1 + tol) − |F_i|`, switches when `g < 0` (breakaway).
//!
//! When one fires, the switch instant τ* is found by Illinois regula falsi on the map
//! `τ ↦ g(RK4_τ(y_0))`, the step is redone to τ*, the modes are updated and integration
//! restarts from there; the grid of step ends is kept. The located instant is the first
//! representable point *past* the crossing, so the new modes are consistent with the state.
//!
//! **State at a switch.** `x`, `v` and every `F_i` are continuous: the state just after a
//! switch (x⁺) equals the state just before (x⁻); only the modes change, and with them `Ḟ_i`
//! (and so the jerk). Nothing in the step loop allocates: buffers are sized once.

mod composed;
mod events;
mod grading;
mod rk4;
mod series;
mod step;

use frictionlab_core::friction::{BlockMode, InverseS};
use frictionlab_core::stribeck::{ReciprocalSeries, StribeckCurve};

use self::composed::Run;
use self::rk4::StepStart;
use self::series::inverse_s;
use self::step::{RunOutcome, SwitchTally};
use super::{
    Stepper, StepperOptions, SubSteps, SwitchCounts, SwitchEvent, SwitchHandling, Switches,
    MAX_SWITCHES_PER_STEP_PER_BLOCK,
};
use crate::error::{check_step, SimError};
use crate::plant::{Plant, PlantState};

/// Integrates a GMS [`Plant`] over intervals with steps of at most `max_step_s`.
#[derive(Debug, Clone)]
pub struct Integrator {
    /// what the caller chose
    opts: Options,
    /// what was counted
    stats: Stats,
    switches: Switches,
    /// RK4's work buffers
    buf: Buffers,
    /// time of the state being advanced (for the switch log)
    t_now: f64,
    // the current step: the modes as rate coefficients (Gms::freeze), refreshed at every step
    // start, and its first stage with the modes reduced to four scalars where they can be
    coef: Vec<[f64; 4]>,
    any_slip: bool,
    start: StepStart,
    /// the local series of 1/s
    cache: SeriesCache,
    /// the run of composed steps
    composed: Composed,
}

/// The integrator's settings.
#[derive(Debug, Clone, Copy)]
struct Options {
    max_step_s: f64,
    handling: SwitchHandling,
    /// 1/s from a local series ([`Integrator::set_stribeck_series`])
    use_series: bool,
    /// steps on four sums ([`Integrator::set_reduced_steps`])
    use_reduction: bool,
    /// runs of reduced steps with the blocks composed at the end ([`Integrator::set_composed_runs`])
    use_composition: bool,
    /// a run may stay open from one call into the next ([`Integrator::set_defer_blocks`])
    defer_blocks: bool,
}

/// Steps counted, by kind.
#[derive(Debug, Clone, Copy, Default)]
struct Stats {
    steps: u64,
    series_steps: u64,
    reduced_steps: u64,
    composed_steps: u64,
}

/// RK4's stages and trial states, each `2 + N` long, sized once.
#[derive(Debug, Clone)]
struct Buffers {
    k1: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    tmp: Vec<f64>,
    /// the trial step's end
    trial: Vec<f64>,
    /// a probe of event location
    probe: Vec<f64>,
    /// the state at the earliest switch found so far
    best: Vec<f64>,
}

/// A local series of 1/s, kept across steps while the step's start speed is inside its radius.
#[derive(Debug, Clone, Default)]
struct SeriesCache {
    series: Option<ReciprocalSeries>,
    /// the radius of the last series built (relative), to centre the next one ahead of the motion
    last_radius: f64,
}

/// The GMS integrator's own options (the generic run, loop and stepper options carry them as their
/// `gms` field, read by this integrator alone; every other model's ignores them).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GmsOptions {
    /// Take 1/s from a local series where it is as accurate as evaluating s
    /// ([`Integrator::set_stribeck_series`]); default true.
    pub stribeck_series: bool,
    /// Run reduced steps on the four sums with the blocks composed at the end of each run, runs
    /// going on from call to call ([`Integrator::set_composed_runs`]); default true. The two agree
    /// to round-off; off is there to check that.
    pub composed_runs: bool,
}

impl Default for GmsOptions {
    fn default() -> Self {
        Self {
            stribeck_series: true,
            composed_runs: true,
        }
    }
}

/// A run of composed steps ([`Integrator::set_composed_runs`]).
#[derive(Debug, Clone)]
struct Composed {
    run: Run,
    /// a run left open at the end of a call, the blocks in the state not yet brought up to date
    /// (only with `defer_blocks`)
    open: bool,
    /// the block forces the run opened with
    f0: Vec<f64>,
    /// a run could not start (its first step would switch, or a sticking block is past the lower
    /// bound's band): not tried again until the modes change or the next call
    blocked: bool,
}

impl Integrator {
    /// `max_step_s` must be finite and > 0.
    pub fn new(blocks: usize, max_step_s: f64, handling: SwitchHandling) -> Result<Self, SimError> {
        check_step("dt", max_step_s)?;
        let n = 2 + blocks;
        Ok(Self {
            opts: Options {
                max_step_s,
                handling,
                use_series: true,
                use_reduction: true,
                use_composition: true,
                defer_blocks: false,
            },
            stats: Stats::default(),
            switches: Switches::new(blocks),
            buf: Buffers {
                k1: vec![0.0; n],
                k2: vec![0.0; n],
                k3: vec![0.0; n],
                k4: vec![0.0; n],
                tmp: vec![0.0; n],
                trial: vec![0.0; n],
                probe: vec![0.0; n],
                best: vec![0.0; n],
            },
            t_now: 0.0,
            coef: vec![[0.0; 4]; blocks],
            any_slip: false,
            start: StepStart::default(),
            cache: SeriesCache::default(),
            composed: Composed {
                run: Run::default(),
                open: false,
                f0: vec![0.0; blocks],
                blocked: false,
            },
        })
    }

    /// Whether slipping steps take 1/s from a local series ([`StribeckCurve::reciprocal_series`],
    /// the default) or evaluate the curve at every stage. The series is used only within the
    /// radius where it is as accurate as the evaluation, so the two agree to round-off; this
    /// switch is there to check that, and to measure what the series saves.
    pub fn set_stribeck_series(&mut self, on: bool) {
        self.opts.use_series = on;
        self.cache.series = None;
    }

    /// Whether steps whose slipping blocks share one time constant are taken on four sums instead of
    /// block by block (the default; see `StepStart` in the source). The two agree to round-off; this
    /// switch is there to check that, and to measure what the reduction saves.
    pub fn set_reduced_steps(&mut self, on: bool) {
        self.opts.use_reduction = on;
    }

    /// Whether consecutive reduced steps run on the four sums alone, with the blocks brought up to
    /// date once at the end of each run (the default; see `open_run` in the source). The two agree
    /// to round-off; this switch is there to check that, and to measure what it saves. It has no
    /// effect when reduced steps are off.
    pub fn set_composed_runs(&mut self, on: bool) {
        self.opts.use_composition = on;
    }

    /// Lets a run of reduced steps that reaches the end of a call stay open into the next call: the
    /// state's x and v are written at the end of every call, its block forces only when the run
    /// ends, [`Stepper::sync`] is called, or a call's first step could switch a mode. For
    /// a caller that steps one sample per call and needs only x, v and the total friction between
    /// calls ([`Stepper::friction_now`]), syncs before it reads the blocks, and passes the same
    /// plant and state every time.
    pub fn set_defer_blocks(&mut self, on: bool) {
        self.opts.defer_blocks = on;
    }

    pub fn max_step_s(&self) -> f64 {
        self.opts.max_step_s
    }

    /// Of those, the steps that had a local series of 1/s for their stages
    /// ([`Integrator::set_stribeck_series`]).
    pub fn series_steps(&self) -> u64 {
        self.stats.series_steps
    }

    /// Of those, the steps taken on four sums ([`Integrator::set_reduced_steps`]).
    pub fn reduced_steps(&self) -> u64 {
        self.stats.reduced_steps
    }

    /// Of those, the steps taken in composed runs ([`Integrator::set_composed_runs`]).
    pub fn composed_steps(&self) -> u64 {
        self.stats.composed_steps
    }

    /// Keeps a log of the first `capacity` switches (time, block, kind, v, F_i).
    pub fn log_switches(&mut self, capacity: usize) {
        self.switches.log_first(capacity);
    }
}

impl Stepper<crate::plant::GmsModel> for Integrator {
    fn for_plant(plant: &Plant, max_step_s: f64, handling: SwitchHandling) -> Result<Self, SimError> {
        Self::new(plant.blocks(), max_step_s, handling)
    }

    fn configure(&mut self, opts: &StepperOptions) {
        if opts.log_switches > 0 {
            self.log_switches(opts.log_switches);
        }
        self.set_stribeck_series(opts.gms.stribeck_series);
        self.set_composed_runs(opts.gms.composed_runs);
        self.set_defer_blocks(opts.defer_states);
    }

    /// Brings the modes in line with the state (used at the start of a run and after switches).
    fn settle_modes(&mut self, plant: &Plant, state: &mut PlantState) {
        self.composed.blocked = false;
        self.switches.settle(plant.friction(), self.t_now, state);
    }

    /// Advances `state` from `t0_s` to `t1_s` under the force `u(t)`.
    ///
    /// The interval is split into equal steps no longer than `max_step_s`. `u(t, x, v)` is evaluated
    /// at every RK4 stage with the stage's position and velocity: return a held value for a
    /// zero-order hold, a function of t, or a continuous state-feedback law. (It sees no block force:
    /// a reduced step has no per-block stage values; see `StepStart` in the source.)
    fn advance(
        &mut self,
        plant: &Plant,
        state: &mut PlantState,
        t0_s: f64,
        t1_s: f64,
        u: &mut impl FnMut(f64, f64, f64) -> f64,
    ) -> Result<(), SimError> {
        let blocks = plant.blocks();
        let made_for = self.coef.len();
        if state.y.len() != 2 + blocks || state.modes.len() != blocks || made_for != blocks {
            return Err(SimError::input(
                "state",
                format!(
                    "is for {} blocks and the integrator for {made_for}; the plant has {blocks}",
                    state.modes.len()
                ),
            ));
        }
        let span = t1_s - t0_s;
        self.t_now = t0_s;
        self.composed.blocked = false;
        if !(span > 0.0) {
            return Ok(());
        }
        // equal sub-steps; the 1e-9 slack keeps an interval of exactly k·dt from becoming k+1 steps
        let n_sub = ((span / self.opts.max_step_s) * (1.0 - 1e-9)).ceil().max(1.0) as u64;
        let limit = MAX_SWITCHES_PER_STEP_PER_BLOCK * plant.blocks().max(1);
        let check_curve = !plant.friction().curve().is_positive_everywhere();
        // the curve's onset singularity, once per interval (it grades the steps towards v = 0)
        let sing = plant.friction().curve().onset_singularity();
        let grid = SubSteps { t0_s, t1_s, n: n_sub };
        let compose = self.opts.use_composition
            && self.opts.use_reduction
            && !check_curve
            && self.opts.handling == SwitchHandling::Locate;
        let mut j = 0;
        if self.composed.open {
            // the run left open by the last call goes on, with this call's u
            let done = self.run_steps(plant, u, &grid, 0, sing, false);
            if done == n_sub {
                self.write_run_xv(state);
                return Ok(());
            }
            self.composed.open = false;
            self.close_run(state);
            j = done;
        }
        'sub: while j < n_sub {
            let (ta, tb) = grid.bounds(j);
            let mut t = ta;
            let mut sw = SwitchTally::default();
            // time to a located velocity zero that ends a slip phase, approached by graded steps
            let mut located_zero: Option<f64> = None;
            while t < tb {
                let h = self.choose_step(plant, state, u, t, tb, sing, located_zero);
                // a run saves nothing on one sub-step, unless it may stay open into the next call
                if compose
                    && (j + 1 < n_sub || self.opts.defer_blocks)
                    && !self.composed.blocked
                    && self.start.reduced
                    && t == ta
                    && h == tb - t
                    && located_zero.is_none()
                {
                    match self.try_run(plant, state, u, &grid, j, sing) {
                        RunOutcome::LeftOpen => return Ok(()),
                        RunOutcome::Took(done) => {
                            j += done;
                            continue 'sub;
                        }
                        RunOutcome::NotTaken => {}
                    }
                }
                let t_next = self.trial_step(plant, state, u, t, h, tb, check_curve)?;
                match self.resolve(
                    plant,
                    state,
                    u,
                    t,
                    h,
                    t_next,
                    tb,
                    sing,
                    limit,
                    &mut located_zero,
                    &mut sw,
                )? {
                    Some(t_new) => t = t_new,
                    None => continue, // refine towards a located velocity zero
                }
            }
            j += 1;
        }
        Ok(())
    }

    /// Brings the state's block forces up to date (a no-op unless a run was left open). The run
    /// stays open and goes on from the forces it opened with, so when and how often this is called
    /// changes no result.
    fn sync(&mut self, state: &mut PlantState) {
        if self.composed.open {
            self.close_run(state);
        }
    }

    /// The total friction `Σ F_i + f_v v` of `state` (as the open run holds it, if one is).
    fn friction_now(&self, plant: &Plant, state: &PlantState, _u: f64) -> f64 {
        if self.composed.open {
            let r = &self.composed.run.start.r0;
            plant.friction().friction_of_sum(r[1], r[2] + r[3])
        } else {
            plant.friction().friction(state.v(), state.forces())
        }
    }

    /// Switches counted so far.
    fn counts(&self) -> &SwitchCounts {
        &self.switches.counts
    }

    /// RK4 steps taken so far (event-location probes not included).
    fn steps(&self) -> u64 {
        self.stats.steps
    }

    /// The switches logged so far (empty unless [`Integrator::log_switches`] was called).
    fn switch_log(&self) -> &[SwitchEvent] {
        self.switches.log()
    }
}

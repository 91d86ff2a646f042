//! Open-loop runs: a force input applied to the plant.

use frictionlab_core::friction::{BlockMode, FrictionModel};

use crate::error::{check_budget, check_finite, check_rate_step, check_step, check_times, SimError, DEFAULT_MAX_STEPS};
use crate::integrate::{refuse_payload, Simulate, Stepper, StepperOptions, SwitchCounts, SwitchEvent, SwitchHandling};
use crate::plant::{Plant, PlantState};
use crate::record::{Recorder, Recording};

/// Options of an open-loop run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunOptions {
    /// Largest integration step \[s\].
    pub dt_s: f64,
    /// Keep every k-th sample (k ≥ 1); the last sample is always kept.
    pub record_every: usize,
    pub handling: SwitchHandling,
    /// Refuse runs that would take more RK4 steps than this (before events).
    pub max_steps: u64,
    /// Keep a log of the first this-many switches in [`RunOutput::switches`] (0: none).
    pub log_switches: usize,
    /// The GMS integrator's own options ([`GmsOptions`](crate::GmsOptions)); every other model's
    /// integrator ignores them.
    pub gms: crate::GmsOptions,
    /// The largest `|λ| h` of a step where a stiff model bounds it by its fastest rate
    /// ([`StepperOptions::max_rate_times_step`]); default
    /// [`MAX_RATE_TIMES_STEP`](crate::integrate::hybrid::MAX_RATE_TIMES_STEP).
    pub max_rate_times_step: f64,
}

/// Default step: measured to keep |x − x_ref| near 1e-12 m (≤ 3e-12 m) on force profiles of the
/// paper's plant (see `tests/integration/convergence.rs` and docs/numerics.md).
pub const DEFAULT_DT_S: f64 = 1e-4;

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            dt_s: DEFAULT_DT_S,
            record_every: 1,
            handling: SwitchHandling::Locate,
            max_steps: DEFAULT_MAX_STEPS,
            log_switches: 0,
            gms: crate::GmsOptions::default(),
            max_rate_times_step: crate::integrate::hybrid::MAX_RATE_TIMES_STEP,
        }
    }
}

/// The outcome of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOutput<M = BlockMode> {
    pub recording: Recording,
    pub counts: SwitchCounts,
    pub steps: u64,
    pub final_state: PlantState<M>,
    /// The logged switches (see [`RunOptions::log_switches`]).
    pub switches: Vec<SwitchEvent>,
}

/// The integrator of a run, with the modes of `state` brought in line with it.
fn start<F: Simulate>(
    plant: &Plant<F>,
    state: &mut PlantState<F::Mode>,
    opts: &RunOptions,
) -> Result<F::Stepper, SimError> {
    let mut integ = F::Stepper::for_plant(plant, opts.dt_s, opts.handling)?;
    integ.configure(&StepperOptions {
        max_rate_times_step: opts.max_rate_times_step,
        log_switches: opts.log_switches,
        gms: opts.gms,
        // the loops below sync the states before every sample they record, and at the end
        defer_states: true,
    });
    integ.settle_modes(plant, state);
    Ok(integ)
}

/// Offers the sample at `t` to the recorder, the states brought up to date first if it will be kept
/// (the integrator may defer them).
fn offer<F: Simulate>(
    rec: &mut Recorder,
    integ: &mut F::Stepper,
    t: f64,
    plant: &Plant<F>,
    state: &mut PlantState<F::Mode>,
    force: f64,
) {
    if rec.is_due() {
        integ.sync(state);
    }
    rec.offer(t, plant, state, force);
}

/// The run's output, with its last sample (at `t`, input `force`) kept whether it is due or not.
fn finish<F: Simulate>(
    mut rec: Recorder,
    mut integ: F::Stepper,
    mut state: PlantState<F::Mode>,
    plant: &Plant<F>,
    t: f64,
    force: f64,
) -> RunOutput<F::Mode> {
    integ.sync(&mut state);
    rec.offer(t, plant, &state, force);
    if !rec.last_was_kept() {
        rec.push(t, plant, &state, force);
    }
    RunOutput {
        recording: rec.rec,
        counts: integ.counts().clone(),
        steps: integ.steps(),
        final_state: state,
        switches: integ.switch_log().to_vec(),
    }
}

fn check_options(opts: &RunOptions) -> Result<(), SimError> {
    check_step("dt", opts.dt_s)?;
    check_rate_step(opts.max_rate_times_step)?;
    if opts.record_every == 0 {
        return Err(SimError::input("record_every", "0; it must be >= 1"));
    }
    Ok(())
}

fn check_state<F: FrictionModel>(plant: &Plant<F>, state: &PlantState<F::Mode>) -> Result<(), SimError> {
    if !plant.fits(state) {
        let g = plant.friction();
        return Err(SimError::input(
            "initial state",
            format!(
                "has {} values and {} modes; the model has {} states and {} modes",
                state.y.len(),
                state.modes.len(),
                g.states(),
                g.modes()
            ),
        ));
    }
    check_finite("initial state", &state.y)
}

/// Applies the force profile `u[k]` held from `t[k]` to `t[k+1]` (zero-order hold); the run ends at
/// the last `t`. A sample is offered to the recorder at every `t[k]`, with `u[k]` as its input.
pub fn run_zoh<F: Simulate>(
    plant: &Plant<F>,
    initial: PlantState<F::Mode>,
    t: &[f64],
    u: &[f64],
    opts: &RunOptions,
) -> Result<RunOutput<F::Mode>, SimError> {
    check_options(opts)?;
    check_times("t", t)?;
    if u.len() != t.len() {
        return Err(SimError::input(
            "u",
            format!("has {} samples but t has {}", u.len(), t.len()),
        ));
    }
    check_finite("u", u)?;
    check_state(plant, &initial)?;
    refuse_payload(plant)?;
    check_budget(t[0], t[t.len() - 1], t.len() - 1, opts.dt_s, opts.max_steps)?;
    let mut state = initial;
    let mut integ = start(plant, &mut state, opts)?;
    let mut rec = Recorder::new(plant.friction(), opts.record_every, t.len() / opts.record_every + 2);
    for k in 0..t.len() - 1 {
        offer::<F>(&mut rec, &mut integ, t[k], plant, &mut state, u[k]);
        let uk = u[k];
        integ.advance(plant, &mut state, t[k], t[k + 1], &mut |_, _, _| uk)?;
    }
    let last = t.len() - 1;
    Ok(finish(rec, integ, state, plant, t[last], u[last]))
}

/// Applies a force `u(t)` given as a function (evaluated at the RK4 stage times), from 0 to
/// `t_end_s`, recording every `record_every`-th step of `dt_s`.
pub fn run_function<F: Simulate>(
    plant: &Plant<F>,
    initial: PlantState<F::Mode>,
    t_end_s: f64,
    u: &mut impl FnMut(f64) -> f64,
    opts: &RunOptions,
) -> Result<RunOutput<F::Mode>, SimError> {
    run_on_grid(plant, initial, t_end_s, &mut |t, _, _| u(t), opts)
}

/// Applies a continuous state-feedback law `u = law(t, x, v)`, evaluated at every RK4 stage (no
/// sample-and-hold), from 0 to `t_end_s`, recording every `record_every`-th step of `dt_s`.
/// Switches are located as always. For benchmarks against solvers that put the controller inside
/// the right-hand side; a drive runs controllers sampled (see [`crate::run_closed_loop`]).
pub fn run_state_feedback<F: Simulate>(
    plant: &Plant<F>,
    initial: PlantState<F::Mode>,
    t_end_s: f64,
    law: &mut impl FnMut(f64, f64, f64) -> f64,
    opts: &RunOptions,
) -> Result<RunOutput<F::Mode>, SimError> {
    run_on_grid(plant, initial, t_end_s, law, opts)
}

/// The grid `0, dt, …, t_end` with `u(t, x, v)` evaluated at every stage; recorded with the input at each grid time.
fn run_on_grid<F: Simulate>(
    plant: &Plant<F>,
    initial: PlantState<F::Mode>,
    t_end_s: f64,
    u: &mut impl FnMut(f64, f64, f64) -> f64,
    opts: &RunOptions,
) -> Result<RunOutput<F::Mode>, SimError> {
    check_options(opts)?;
    check_step("t_end", t_end_s)?;
    check_state(plant, &initial)?;
    refuse_payload(plant)?;
    check_budget(0.0, t_end_s, 1, opts.dt_s, opts.max_steps)?;
    let n = (t_end_s / opts.dt_s * (1.0 - 1e-12)).ceil().max(1.0) as u64;
    let mut state = initial;
    let mut integ = start(plant, &mut state, opts)?;
    let mut rec = Recorder::new(
        plant.friction(),
        opts.record_every,
        (n as usize) / opts.record_every + 2,
    );
    let mut t0 = 0.0;
    for k in 0..n {
        let t1 = if k + 1 == n {
            t_end_s
        } else {
            t_end_s * ((k + 1) as f64) / (n as f64)
        };
        let u0 = u(t0, state.y[0], state.y[1]);
        if !u0.is_finite() {
            return Err(SimError::input("u(t)", format!("returned {u0:e} at t = {t0:e} s")));
        }
        offer::<F>(&mut rec, &mut integ, t0, plant, &mut state, u0);
        integ.advance(plant, &mut state, t0, t1, u)?;
        t0 = t1;
    }
    let u_end = u(t_end_s, state.y[0], state.y[1]);
    Ok(finish(rec, integ, state, plant, t_end_s, u_end))
}

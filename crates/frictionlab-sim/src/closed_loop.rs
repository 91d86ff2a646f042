//! Closed loop: a sampled controller with a zero-order hold on u, the plant integrated exactly
//! (switches located) between samples.

use frictionlab_core::control::{Controller, Measurement, Setpoint};
use frictionlab_core::friction::{BlockMode, FrictionModel};

use crate::error::{check_budget, check_step, SimError, DEFAULT_MAX_STEPS};
use crate::integrate::{
    check_payload, Advance, Payloaded, Plain, Simulate, Stepper, StepperOptions, SwitchCounts, SwitchHandling,
};
use crate::plant::{Plant, PlantState};
use crate::record::{Recorder, Recording};
use crate::reference::Reference;
use crate::sensing::{Actuation, Actuator, Sensing, Sensor};

/// What the simulation knows at a sample and a drive does not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truth {
    /// The plant's friction force at the sample \[N\].
    pub friction_n: f64,
}

/// A controller as the simulated loop runs it. Every drive controller ([`Controller`], which sees
/// only the [`Measurement`]) is one; a simulation-only yardstick such as the
/// [`Oracle`](crate::Oracle) also reads the [`Truth`].
pub trait LoopController {
    type State: Clone;
    fn initial_state(&self) -> Self::State;
    fn term_names(&self) -> &'static [&'static str];
    fn step(
        &self,
        state: &mut Self::State,
        m: &Measurement,
        truth: &Truth,
        r: &Setpoint,
        dt_s: f64,
        terms: &mut [f64],
    ) -> f64;
    /// [`Controller::step_deferred`]: `step`, with part of the state's update possibly left for
    /// the next step to apply first. By default, `step`.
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
        self.step(state, m, truth, r, dt_s, terms)
    }
    fn state_is_finite(&self, state: &Self::State) -> bool;
}

impl<C: Controller> LoopController for C {
    type State = C::State;
    fn initial_state(&self) -> C::State {
        Controller::initial_state(self)
    }
    fn term_names(&self) -> &'static [&'static str] {
        Controller::term_names(self)
    }
    #[inline(always)]
    fn step(
        &self,
        state: &mut C::State,
        m: &Measurement,
        _: &Truth,
        r: &Setpoint,
        dt_s: f64,
        terms: &mut [f64],
    ) -> f64 {
        Controller::step(self, state, m, r, dt_s, terms)
    }
    #[inline(always)]
    fn step_deferred(
        &self,
        state: &mut C::State,
        m: &Measurement,
        _: &Truth,
        r: &Setpoint,
        dt_s: f64,
        terms: &mut [f64],
    ) -> f64 {
        Controller::step_deferred(self, state, m, r, dt_s, terms)
    }
    #[inline(always)]
    fn state_is_finite(&self, state: &C::State) -> bool {
        Controller::state_is_finite(self, state)
    }
}

/// Timing of a closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopOptions {
    /// Controller sample period Ts \[s\].
    pub sample_s: f64,
    /// Largest plant integration step \[s\] (the sample period is split into equal steps).
    pub dt_s: f64,
    pub t_end_s: f64,
    /// Record every k-th sample (the last is always kept).
    pub record_every: usize,
    pub max_steps: u64,
    /// The GMS integrator's own options ([`GmsOptions`](crate::GmsOptions)); every other model's
    /// integrator ignores them.
    pub gms: crate::GmsOptions,
    /// What the controller measures (default: the true position and velocity).
    pub sensing: Sensing,
    /// What the plant feels of the command (default: all of it, at once).
    pub actuation: Actuation,
}

/// A tracking error beyond this \[m\] ends a closed-loop run as blown up, though still finite: no
/// stage has a kilometre of travel, and an exponentially growing loop takes a long while to overflow
/// (the paper's gains sampled at 100 Hz reached 1e73 m in one simulated second).
pub const DIVERGED_ERROR_M: f64 = 1e3;

/// Default controller sample period: 10 kHz, a common position-loop rate (docs/paper-notes.md).
pub const DEFAULT_SAMPLE_S: f64 = 1e-4;

impl LoopOptions {
    pub fn new(t_end_s: f64) -> Self {
        Self {
            sample_s: DEFAULT_SAMPLE_S,
            dt_s: crate::DEFAULT_DT_S,
            t_end_s,
            record_every: 1,
            max_steps: DEFAULT_MAX_STEPS,
            gms: crate::GmsOptions::default(),
            sensing: Sensing::ideal(),
            actuation: Actuation::ideal(),
        }
    }
}

/// Recorded closed-loop signals: the plant's, as an open-loop run records them (t, x, v, u, friction
/// and the model's states and flags, by the same [`Recorder`]), and the loop's own; `terms` and
/// `extra` are row-major per recorded sample.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LoopRecording {
    /// The plant's signals; its `u` is the force the plant felt (after the actuation chain).
    pub plant: Recording,
    pub x_ref: Vec<f64>,
    pub v_ref: Vec<f64>,
    pub a_ref: Vec<f64>,
    /// What the controller measured (after the sensing chain).
    pub x_measured: Vec<f64>,
    pub v_measured: Vec<f64>,
    /// The force the controller commanded (before the actuation chain).
    pub u_command: Vec<f64>,
    pub terms: Vec<f64>,
    pub extra: Vec<f64>,
}

/// What a closed-loop run returns.
#[derive(Debug, Clone)]
pub struct LoopOutput<S, M = BlockMode> {
    pub recording: LoopRecording,
    pub counts: SwitchCounts,
    pub final_plant: PlantState<M>,
    pub final_controller: S,
    pub steps: u64,
}

/// One recorded sample of a closed-loop run, as a [`LoopSink`] receives it: everything the loop
/// knows at `t_s`, the plant's states brought up to date.
#[derive(Debug, Clone, Copy)]
pub struct LoopSample<'a, M, S> {
    pub t_s: f64,
    pub plant: &'a PlantState<M>,
    /// The force the plant feels from `t_s` on (after the actuation chain) \[N\].
    pub u_n: f64,
    /// The plant's friction as the controller saw it \[N\].
    pub friction_n: f64,
    pub setpoint: &'a Setpoint,
    /// What the controller measured (after the sensing chain).
    pub measurement: &'a Measurement,
    pub truth: &'a Truth,
    /// The force the controller commanded (before the actuation chain) \[N\].
    pub u_command_n: f64,
    /// The controller's terms, named by [`LoopController::term_names`].
    pub terms: &'a [f64],
    /// The controller's state after this sample's step.
    pub controller: &'a S,
}

/// Where a closed-loop run's recorded samples go: [`LoopRecording`] (one `Vec` per signal, what
/// [`run_closed_loop`] returns) or [`LoopColumns`](crate::columns::LoopColumns) (every signal in
/// one buffer, what the Python front receives).
pub trait LoopSink<F: FrictionModel, S> {
    /// Called once, before the first sample: exactly `rows` samples will be recorded if the run
    /// completes, each with `n_terms` controller terms.
    fn begin(&mut self, plant: &Plant<F>, rows: usize, n_terms: usize);
    /// One recorded sample.
    fn record(&mut self, plant: &Plant<F>, sample: &LoopSample<'_, F::Mode, S>);
}

/// A closed-loop run without its recording (which went to a [`LoopSink`]).
#[derive(Debug, Clone)]
pub struct LoopRun<S, M = BlockMode> {
    pub counts: SwitchCounts,
    pub final_plant: PlantState<M>,
    pub final_controller: S,
    pub steps: u64,
}

/// How many samples a run of `samples` sample periods records with `record_every`: every k-th
/// from the first, and the last.
pub fn recorded_rows(samples: u64, record_every: usize) -> usize {
    let every = record_every.max(1) as u64;
    (samples / every + 1 + u64::from(samples % every != 0)) as usize
}

/// [`LoopRecording`] as a [`LoopSink`], with the caller's `extra` values appended per sample.
struct VecSink<X> {
    rows: usize,
    plant: Option<Recorder>,
    rec: LoopRecording,
    extra: X,
}

impl<F, S, X> LoopSink<F, S> for VecSink<X>
where
    F: FrictionModel,
    X: FnMut(&S, &Measurement, &Truth, &Setpoint, &mut Vec<f64>),
{
    fn begin(&mut self, plant: &Plant<F>, rows: usize, n_terms: usize) {
        // every recorded sample is pushed (the loop decides which are due)
        self.rows = rows;
        self.plant = Some(Recorder::new(plant.friction(), 1, rows));
        self.rec = LoopRecording {
            plant: Recording::default(),
            x_ref: Vec::with_capacity(rows),
            v_ref: Vec::with_capacity(rows),
            a_ref: Vec::with_capacity(rows),
            x_measured: Vec::with_capacity(rows),
            v_measured: Vec::with_capacity(rows),
            u_command: Vec::with_capacity(rows),
            terms: Vec::with_capacity(rows * n_terms),
            extra: Vec::new(),
        };
    }

    fn record(&mut self, plant: &Plant<F>, s: &LoopSample<'_, F::Mode, S>) {
        let rec = &mut self.rec;
        if let Some(p) = self.plant.as_mut() {
            p.push_with_friction(s.t_s, plant, s.plant, s.u_n, s.friction_n);
        }
        rec.x_ref.push(s.setpoint.x_m);
        rec.v_ref.push(s.setpoint.v_m_per_s);
        rec.a_ref.push(s.setpoint.a_m_per_s2);
        rec.x_measured.push(s.measurement.x_m);
        rec.v_measured.push(s.measurement.v_m_per_s);
        rec.u_command.push(s.u_command_n);
        rec.terms.extend_from_slice(s.terms);
        (self.extra)(s.controller, s.measurement, s.truth, s.setpoint, &mut rec.extra);
        if rec.x_ref.len() == 1 {
            // as many values for every recorded sample as for the first
            rec.extra.reserve(rec.extra.len() * self.rows.saturating_sub(1));
        }
    }
}

/// Runs `controller` against `plant` following `reference`.
///
/// At each sample `t_k = k·Ts` the controller sees `(t_k, x, v)` as [`LoopOptions::sensing`] measures
/// them (and the [`Truth`], if it is a simulation-only [`LoopController`]) and returns `u_k`; the
/// force [`LoopOptions::actuation`] makes of it is held until `t_{k+1}`.
/// `extra(state, meas, truth, setpoint, out)` may append per-sample values to record (estimates, a
/// Lyapunov function); `progress(fraction)`
/// is called about every 1% and may return `false` to stop the run.
#[allow(clippy::too_many_arguments)]
pub fn run_closed_loop<F: Simulate, C: LoopController>(
    plant: &Plant<F>,
    initial: PlantState<F::Mode>,
    controller: &C,
    initial_controller: C::State,
    reference: &Reference,
    opts: &LoopOptions,
    extra: impl FnMut(&C::State, &Measurement, &Truth, &Setpoint, &mut Vec<f64>),
    progress: impl FnMut(f64) -> bool,
) -> Result<LoopOutput<C::State, F::Mode>, SimError> {
    let mut sink = VecSink {
        rows: 0,
        plant: None,
        rec: LoopRecording::default(),
        extra,
    };
    let run = run_closed_loop_into(
        plant,
        initial,
        controller,
        initial_controller,
        reference,
        opts,
        &mut sink,
        progress,
    )?;
    let mut recording = sink.rec;
    recording.plant = sink.plant.map(|p| p.rec).unwrap_or_default();
    Ok(LoopOutput {
        recording,
        counts: run.counts,
        final_plant: run.final_plant,
        final_controller: run.final_controller,
        steps: run.steps,
    })
}

/// [`run_closed_loop`] with the recorded samples handed to `sink` (which [`LoopSink::begin`] tells
/// how many there will be) instead of kept in a [`LoopRecording`].
#[allow(clippy::too_many_arguments)]
pub fn run_closed_loop_into<F: Simulate, C: LoopController, K: LoopSink<F, C::State>>(
    plant: &Plant<F>,
    initial: PlantState<F::Mode>,
    controller: &C,
    initial_controller: C::State,
    reference: &Reference,
    opts: &LoopOptions,
    sink: &mut K,
    progress: impl FnMut(f64) -> bool,
) -> Result<LoopRun<C::State, F::Mode>, SimError> {
    check_payload(plant, 0.0, opts.t_end_s)?;
    let (c, c0, r) = (controller, initial_controller, reference);
    match Payloaded::new(plant) {
        None => closed_loop(plant, &Plain(plant), initial, c, c0, r, opts, sink, progress),
        Some(p) => closed_loop(plant, &p, initial, c, c0, r, opts, sink, progress),
    }
}

/// [`run_closed_loop_into`] with the plant advanced by `advance`. (Kept inline: out of line, with
/// `#[inline(never)]`, the recorded adaptive loop ran 12% slower, docs/benchmarks.md.)
#[allow(clippy::too_many_arguments)]
fn closed_loop<F: Simulate, C: LoopController, K: LoopSink<F, C::State>, A: Advance<F>>(
    plant: &Plant<F>,
    advance: &A,
    initial: PlantState<F::Mode>,
    controller: &C,
    initial_controller: C::State,
    reference: &Reference,
    opts: &LoopOptions,
    sink: &mut K,
    mut progress: impl FnMut(f64) -> bool,
) -> Result<LoopRun<C::State, F::Mode>, SimError> {
    check_step("sample period", opts.sample_s)?;
    check_step("dt", opts.dt_s)?;
    check_step("t_end", opts.t_end_s)?;
    if opts.record_every == 0 {
        return Err(SimError::input("record_every", "0; it must be >= 1"));
    }
    let samples = (opts.t_end_s / opts.sample_s * (1.0 - 1e-12)).ceil().max(1.0) as u64;
    check_budget(
        0.0,
        opts.t_end_s,
        samples as usize,
        opts.dt_s.min(opts.sample_s),
        opts.max_steps,
    )?;
    let mut state = initial;
    let mut integ = F::Stepper::for_plant(plant, opts.dt_s.min(opts.sample_s), SwitchHandling::Locate)?;
    integ.configure(&StepperOptions {
        gms: opts.gms,
        // one sample per call, and only x, v and the total friction read between calls
        defer_states: true,
        ..StepperOptions::default()
    });
    integ.settle_modes(plant, &mut state);
    let mut cstate = initial_controller;
    let n_terms = controller.term_names().len();
    let mut terms = vec![0.0; n_terms];
    let mut sensor = Sensor::new(opts.sensing, opts.sample_s)?;
    let mut actuator = Actuator::new(opts.actuation)?;
    sink.begin(plant, recorded_rows(samples, opts.record_every), n_terms);
    // the next sample recorded and the next progress report, counted rather than found by a
    // remainder each sample (a 64-bit division is tens of cycles)
    let (every, tick) = (opts.record_every as u64, (samples / 100).max(1));
    let (mut next_record, mut next_tick) = (0u64, tick);
    let mut k = 0u64;
    let mut ref_cursor = usize::MAX;
    // the force held over the last sample: a stuck static model's friction is that force
    let mut u_held = 0.0;
    loop {
        let t = if k == samples {
            opts.t_end_s
        } else {
            opts.sample_s * k as f64
        };
        let friction = integ.friction_now(plant, &state, u_held);
        let meas: Measurement = sensor.measure(t, state.x(), state.v());
        let truth = Truth { friction_n: friction };
        let sp = reference.at_from(t, &mut ref_cursor);
        // a sample not recorded: the force now, the rest of the controller's sample (a learning law's
        // update) left to the start of its next step, after this plant step, so that the CPU
        // overlaps the two (docs/benchmarks.md); the states are the same. The check covers the
        // estimates as the step left them: a deferred update's non-finite result is found a sample
        // later. A recorded sample is stepped whole (the record reads its state).
        let due = k == next_record || k == samples;
        if k == next_record {
            next_record += every;
        }
        let u_command = if due {
            controller.step(&mut cstate, &meas, &truth, &sp, opts.sample_s, &mut terms)
        } else {
            controller.step_deferred(&mut cstate, &meas, &truth, &sp, opts.sample_s, &mut terms)
        };
        if !u_command.is_finite() || !controller.state_is_finite(&cstate) {
            return Err(SimError::NonFinite {
                t_s: t,
                last_good_t_s: (t - opts.sample_s).max(0.0),
                what: "the controller's output or estimates".to_string(),
            });
        }
        let error_m = sp.x_m - state.x();
        if !(error_m.abs() <= DIVERGED_ERROR_M) {
            return Err(SimError::Diverged {
                t_s: t,
                error_m,
                limit_m: DIVERGED_ERROR_M,
            });
        }
        let u = actuator.apply(u_command);
        u_held = u;
        if due {
            // the states brought up to date for the record; the friction as the controller saw it
            integ.sync(&mut state);
            sink.record(
                plant,
                &LoopSample {
                    t_s: t,
                    plant: &state,
                    u_n: u,
                    friction_n: friction,
                    setpoint: &sp,
                    measurement: &meas,
                    truth: &truth,
                    u_command_n: u_command,
                    terms: &terms,
                    controller: &cstate,
                },
            );
        }
        if k == samples {
            break;
        }
        let t_next = if k + 1 == samples {
            opts.t_end_s
        } else {
            opts.sample_s * (k + 1) as f64
        };
        advance.advance(&mut integ, &mut state, t, t_next, &mut |_, _, _| u)?;
        k += 1;
        if k == next_tick {
            next_tick += tick;
            if !progress(k as f64 / samples as f64) {
                return Err(SimError::input("run", format!("stopped at t = {t_next} s")));
            }
        }
    }
    integ.sync(&mut state);
    Ok(LoopRun {
        counts: integ.counts().clone(),
        final_plant: state,
        final_controller: cstate,
        steps: integ.steps(),
    })
}

//! Closed-loop runs from Python: the loop's parts (reference, sensing, actuation) as classes, a
//! registered controller ([`AnyController`]) in, arrays or a sweep's metrics out. What is recorded,
//! and every derived gain, comes from the Rust crates.
use frictionlab_core::control::AdaptiveGmsState;
use frictionlab_core::friction::FrictionModel;
use frictionlab_sim::columns::SIGNALS;
use frictionlab_sim::{
    complete_lyapunov, run_closed_loop_into, run_indexed, run_metrics, Actuation as CoreActuation, AdaptiveRecord,
    Columns, Erased, ErasedState, LoopColumns, LoopController, LoopOptions, LoopRun, Plant, PlantState,
    Reference as CoreReference, Sensing as CoreSensing, SimError, Simulate, SweepOptions, VelocityEstimate,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::adaptive::{estimates, AdaptiveTruth};
use crate::controller::AnyController;
use crate::convert::{model_names, rows};
use crate::error::{sim, InputError};
use crate::initial::{initial_state, PyInitialState};
use crate::model::{match_model, with_plant, AnyPlant, PlantModel};

/// What the controller measures: encoder resolution, position noise, how the velocity is obtained.
#[pyclass(frozen, module = "frictionlab._core")]
pub struct Sensing {
    pub(crate) inner: CoreSensing,
}

#[pymethods]
impl Sensing {
    #[new]
    #[pyo3(signature = (*, encoder_resolution_m = 0.0, position_noise_m = 0.0, velocity = "exact", velocity_cutoff_hz = 1000.0, seed = 0))]
    fn new(
        encoder_resolution_m: f64,
        position_noise_m: f64,
        velocity: &str,
        velocity_cutoff_hz: f64,
        seed: u64,
    ) -> PyResult<Self> {
        let velocity = match velocity {
            "exact" => VelocityEstimate::Exact,
            "difference" => VelocityEstimate::Difference,
            "averaged" => VelocityEstimate::Averaged,
            "filtered" => VelocityEstimate::Filtered {
                cutoff_hz: velocity_cutoff_hz,
            },
            other => {
                return Err(InputError::new_err(format!(
                    "invalid velocity = {other:?}: expected 'exact', 'difference', 'averaged' or 'filtered'"
                )))
            }
        };
        let inner = CoreSensing {
            encoder_resolution_m,
            position_noise_m,
            velocity,
            seed,
        };
        inner.validate().map_err(sim)?;
        Ok(Self { inner })
    }
}

/// What the plant feels of the command: computation delay, saturation, force resolution.
#[pyclass(frozen, module = "frictionlab._core")]
pub struct Actuation {
    pub(crate) inner: CoreActuation,
}

#[pymethods]
impl Actuation {
    #[new]
    #[pyo3(signature = (*, delay_samples = 0, u_max_n = f64::INFINITY, force_resolution_n = 0.0))]
    fn new(delay_samples: usize, u_max_n: f64, force_resolution_n: f64) -> PyResult<Self> {
        let inner = CoreActuation {
            delay_samples,
            u_max_n,
            force_resolution_n,
        };
        inner.validate().map_err(sim)?;
        Ok(Self { inner })
    }
}

/// A validated reference trajectory.
#[pyclass(frozen, module = "frictionlab._core")]
pub struct Reference {
    pub(crate) inner: CoreReference,
}

fn reference(r: Result<CoreReference, SimError>) -> PyResult<Reference> {
    Ok(Reference { inner: r.map_err(sim)? })
}

#[pymethods]
impl Reference {
    #[staticmethod]
    fn step(amplitude_m: f64, at_s: f64) -> PyResult<Self> {
        reference(CoreReference::step(amplitude_m, at_s))
    }
    #[staticmethod]
    fn random_steps(amplitude_m: f64, hold_s: f64, t_end_s: f64, seed: u64) -> PyResult<Self> {
        reference(CoreReference::random_steps(amplitude_m, hold_s, t_end_s, seed))
    }
    #[staticmethod]
    fn moves(levels_m: Vec<f64>, hold_s: f64, max_speed_m_per_s: f64, accel_m_per_s2: f64) -> PyResult<Self> {
        reference(CoreReference::moves(
            &levels_m,
            hold_s,
            max_speed_m_per_s,
            accel_m_per_s2,
        ))
    }
    #[staticmethod]
    fn random_moves(
        amplitude_m: f64,
        hold_s: f64,
        t_end_s: f64,
        seed: u64,
        max_speed_m_per_s: f64,
        accel_m_per_s2: f64,
    ) -> PyResult<Self> {
        reference(CoreReference::random_moves(
            amplitude_m,
            hold_s,
            t_end_s,
            seed,
            max_speed_m_per_s,
            accel_m_per_s2,
        ))
    }
    #[staticmethod]
    fn ramp(speed_m_per_s: f64, accel_m_per_s2: f64) -> PyResult<Self> {
        reference(CoreReference::ramp(speed_m_per_s, accel_m_per_s2))
    }
    #[staticmethod]
    fn triangle(speed_m_per_s: f64, half_period_s: f64, accel_m_per_s2: f64, t_end_s: f64) -> PyResult<Self> {
        reference(CoreReference::triangle(
            speed_m_per_s,
            half_period_s,
            accel_m_per_s2,
            t_end_s,
        ))
    }
    #[staticmethod]
    fn velocity_knots(t: Vec<f64>, v: Vec<f64>) -> PyResult<Self> {
        reference(CoreReference::velocity_knots(t, v))
    }
    #[staticmethod]
    fn multisine(frequencies_hz: Vec<f64>, speed_each_m_per_s: f64, fade_s: f64, seed: u64) -> PyResult<Self> {
        reference(CoreReference::multisine(
            &frequencies_hz,
            speed_each_m_per_s,
            fade_s,
            seed,
        ))
    }
    #[staticmethod]
    fn samples(t: Vec<f64>, x: Vec<f64>, v: Vec<f64>, a: Vec<f64>) -> PyResult<Self> {
        reference(CoreReference::samples(t, x, v, a))
    }
}

/// A run of a controller that records nothing of its own, from the state it starts from.
fn plain_run<'py, F: Simulate>(
    py: Python<'py>,
    plant: &Plant<F>,
    initial: PlantState<F::Mode>,
    controller: &Erased<'_>,
    reference: &CoreReference,
    opts: &LoopOptions,
    report: &mut impl FnMut(f64) -> bool,
) -> Result<PyResult<Bound<'py, PyDict>>, SimError> {
    let mut sink = LoopColumns::new(0, |_: &ErasedState<'_>, _: &_, _: &_, _: &_, _: &mut [f64]| {});
    let start = controller.initial_state();
    run_closed_loop_into(plant, initial, controller, start, reference, opts, &mut sink, report)
        .map(|run| package(py, plant, run, sink.finish(), controller.term_names(), &[]))
}

/// A closed-loop record as numpy receives it, without a copy: the one buffer of [`Columns`] as a
/// `(columns, samples)` array, and every signal a view of it (`x`, …; `states`, `terms` and `extra`
/// `(width, samples)` blocks of rows); the flags a second `(modes, samples)` array.
fn package<'py, F: FrictionModel, S, M>(
    py: Python<'py>,
    plant: &Plant<F>,
    run: LoopRun<S, M>,
    columns: Option<Columns>,
    names: &[&str],
    extra_names: &[String],
) -> PyResult<Bound<'py, PyDict>> {
    let Some(cols) = columns else {
        return Err(pyo3::exceptions::PyRuntimeError::new_err(
            "internal error: the closed loop recorded fewer or more samples than it announced",
        ));
    };
    let l = cols.layout;
    let all = rows(py, cols.data, l.rows)?; // (width, rows): one row per column
    let block = |a: usize, n: usize| all.get_item(pyo3::types::PySlice::new(py, a as isize, (a + n) as isize, 1));
    let d = PyDict::new(py);
    for (c, name) in SIGNALS.iter().enumerate() {
        d.set_item(*name, all.get_item(c)?)?;
    }
    d.set_item("states", block(l.states_at(), l.n_states)?)?;
    d.set_item("terms", block(l.terms_at(), l.n_terms)?)?;
    d.set_item("extra", block(l.extra_at(), l.n_extra)?)?;
    d.set_item("flags", rows(py, cols.flags, l.rows)?)?;
    d.set_item("term_names", names.to_vec())?;
    d.set_item("extra_names", extra_names.to_vec())?;
    model_names(&d, plant.friction())?;
    d.set_item("breakaway_counts", run.counts.breakaway)?;
    d.set_item("stick_counts", run.counts.stick)?;
    d.set_item("steps", run.steps)?;
    Ok(d)
}

/// Runs a closed loop (from `initial`, at rest at 0 if none is given). Returns arrays plus, for the
/// adaptive controller, the final estimates.
#[pyfunction]
#[pyo3(signature = (plant, controller, reference, *, t_end, sample, dt, record_every = 1, truth = None, sensing = None, actuation = None, progress = None, max_steps = frictionlab_sim::error::DEFAULT_MAX_STEPS, initial = None))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_closed_loop<'py>(
    py: Python<'py>,
    plant: &PlantModel,
    controller: &Bound<'py, PyAny>,
    reference: &Reference,
    t_end: f64,
    sample: f64,
    dt: f64,
    record_every: usize,
    truth: Option<&AdaptiveTruth>,
    sensing: Option<&Sensing>,
    actuation: Option<&Actuation>,
    progress: Option<&Bound<'py, PyAny>>,
    max_steps: u64,
    initial: Option<&PyInitialState>,
) -> PyResult<Bound<'py, PyDict>> {
    frictionlab_sim::error::check_step("t_end", t_end).map_err(sim)?;
    let opts = LoopOptions {
        sample_s: sample,
        dt_s: dt,
        t_end_s: t_end,
        record_every,
        max_steps,
        sensing: sensing.map_or(CoreSensing::ideal(), |s| s.inner),
        actuation: actuation.map_or(CoreActuation::ideal(), |a| a.inner),
        ..LoopOptions::new(t_end)
    };
    let r = &reference.inner;
    let mut py_err: Option<PyErr> = None;
    let mut report = |f: f64| -> bool {
        if let Err(e) = py.check_signals() {
            py_err = Some(e);
            return false;
        }
        if let Some(cb) = progress {
            if let Err(e) = cb.call1((f,)) {
                py_err = Some(e);
                return false;
            }
        }
        true
    };
    let controller = AnyController::from_py(controller)?;
    let result = with_plant!(&plant.inner, p => match initial_state(p, initial) {
        Ok(start) => closed_loop_on(py, p, start, &controller, r, &opts, truth, &mut report)?,
        Err(e) => Err(e),
    });
    if let Some(e) = py_err {
        return Err(e);
    }
    result.map_err(sim)?
}

/// [`simulate_closed_loop`] on one plant type: the adaptive compensator records its estimates,
/// every other controller only its terms.
#[allow(clippy::type_complexity)]
#[allow(clippy::too_many_arguments)]
fn closed_loop_on<'py, F: Simulate>(
    py: Python<'py>,
    plant: &Plant<F>,
    initial: PlantState<F::Mode>,
    controller: &AnyController,
    reference: &CoreReference,
    opts: &LoopOptions,
    truth: Option<&AdaptiveTruth>,
    report: &mut impl FnMut(f64) -> bool,
) -> PyResult<Result<PyResult<Bound<'py, PyDict>>, SimError>> {
    let AnyController::AdaptiveGms(a) = controller else {
        return Ok(plain_run(
            py,
            plant,
            initial,
            &controller.erased(),
            reference,
            opts,
            report,
        ));
    };
    let (c, start) = (&a.0 .0, a.0 .1);
    let p = c.params();
    let truth = match truth {
        Some(t) if (t.blocks, t.order) != (p.blocks, p.order) => {
            return Err(InputError::new_err(
                "invalid truth: its shape does not match the estimator's blocks and order",
            ))
        }
        Some(t) => Some(t.inner),
        None => None,
    };
    let record = AdaptiveRecord::new(c, truth);
    let names = record.names();
    let mut sink = LoopColumns::new(
        record.width(),
        |s: &AdaptiveGmsState, m: &_, tr: &_, sp: &_, out: &mut [f64]| record.record(s, m, tr, sp, out),
    );
    Ok(
        run_closed_loop_into(plant, initial, c, start, reference, opts, &mut sink, report).map(|run| {
            let fin = run.final_controller;
            let mut names = names;
            // eq. (32)'s V completed with the run's bound Δ (the truth room's), where the truth is known
            let mut cols = sink.finish();
            let bound = cols.as_mut().and_then(|cols| {
                let first = cols.layout.extra_at();
                complete_lyapunov(cols, first, &mut names, p.gamma_delta)
            });
            let d = package(py, plant, run, cols, c.term_names(), &names)?;
            d.set_item("estimates", estimates(py, c, &fin)?)?;
            d.set_item("delta_bound_n", bound)?;
            Ok(d)
        }),
    )
}

/// A run's metrics as Python receives them: RMS, max and final error, blow-up time, message.
type MetricsRow = (f64, f64, f64, f64, Option<String>);

/// One sweep job from Python: (plant, controller, reference, sensing or None, actuation or None).
type PyJob<'py> = (
    PyRef<'py, PlantModel>,
    Bound<'py, PyAny>,
    PyRef<'py, Reference>,
    Option<PyRef<'py, Sensing>>,
    Option<PyRef<'py, Actuation>>,
);

/// A sweep's job: a plant under any model, any registered controller, and the loop.
struct Job {
    plant: AnyPlant,
    controller: AnyController,
    reference: CoreReference,
    sensing: CoreSensing,
    actuation: CoreActuation,
}

impl Job {
    fn run(&self, opts: &SweepOptions) -> frictionlab_sim::RunMetrics {
        let (j, c) = (self, self.controller.erased());
        with_plant!(&self.plant, p => run_metrics(p, &c, c.initial_state(), &j.reference, j.sensing, j.actuation, opts))
    }
}

/// Closed-loop runs in parallel without the GIL, each reduced to
/// `(rms_error_m, max_error_m, final_error_m, blew_up_at_s, message or None)`; a run that blows up
/// is a row with NaN errors and its time, never an exception.
#[pyfunction]
#[pyo3(signature = (jobs, *, sample, t_end, metrics_from, record_every, threads))]
pub fn track_batch(
    py: Python<'_>,
    jobs: Vec<PyJob<'_>>,
    sample: f64,
    t_end: f64,
    metrics_from: f64,
    record_every: usize,
    threads: usize,
) -> PyResult<Vec<MetricsRow>> {
    frictionlab_sim::error::check_step("t_end", t_end).map_err(sim)?;
    frictionlab_sim::error::check_step("sample", sample).map_err(sim)?;
    let mut built = Vec::with_capacity(jobs.len());
    for (i, (plant, controller, reference, sensing, actuation)) in jobs.iter().enumerate() {
        let controller = AnyController::from_py(controller)
            .map_err(|e| pyo3::exceptions::PyTypeError::new_err(format!("invalid job {i}: {}", e.value(py))))?;
        built.push(Job {
            plant: plant.inner.clone(),
            controller,
            reference: reference.inner.clone(),
            sensing: sensing.as_ref().map_or(CoreSensing::ideal(), |s| s.inner),
            actuation: actuation.as_ref().map_or(CoreActuation::ideal(), |a| a.inner),
        });
    }
    let opts = SweepOptions {
        sample_s: sample,
        t_end_s: t_end,
        metrics_from_s: metrics_from,
        record_every,
        threads,
    };
    let out = py
        .detach(|| run_indexed(built.len(), opts.threads, |i| built[i].run(&opts)))
        .map_err(sim)?;
    Ok(out
        .into_iter()
        .map(|m| (m.rms_error_m, m.max_error_m, m.final_error_m, m.blew_up_at_s, m.message))
        .collect())
}

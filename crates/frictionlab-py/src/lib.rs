// Index loops mirror the equations they copy shapes for.
#![allow(clippy::needless_range_loop)]
//! PyO3 binding of frictionlab: converts arrays and maps errors; the numerics live in the
//! `frictionlab-core` and `frictionlab-sim` crates.

use frictionlab_core::friction::{FrictionModel, Transition};
use frictionlab_sim::motion::{run_motion, run_motion_with, MotionOptions};
use frictionlab_sim::{Plant, PlantState, RunOptions, RunOutput, SwitchHandling};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::prelude::*;
use pyo3::types::PyDict;

mod adaptive;
mod closed_loop;
mod controller;
mod convert;
mod error;
mod initial;
mod model;
mod servo;

use convert::{model_series, vec1};
use error::{param, sim, InputError, ParameterError, SimulationError};
use initial::{initial_state, PyInitialState};
use model::{match_model, with_model, with_plant, AnyPlant, Friction, Model, PlantModel, PyStribeck};

fn handling(name: &str) -> PyResult<SwitchHandling> {
    match name {
        "locate" => Ok(SwitchHandling::Locate),
        "step-end" => Ok(SwitchHandling::StepEnd),
        other => Err(InputError::new_err(format!(
            "invalid switching = {other:?}: expected \"locate\" or \"step-end\""
        ))),
    }
}

/// A run's output as the dict the Python layer reads.
fn output<'py, F: FrictionModel>(
    py: Python<'py>,
    plant: &Plant<F>,
    out: RunOutput<F::Mode>,
) -> PyResult<Bound<'py, PyDict>> {
    let r = out.recording;
    let d = PyDict::new(py);
    model_series(&d, plant.friction(), r.states, r.flags)?;
    for (name, v) in [("t", r.t), ("x", r.x), ("v", r.v), ("u", r.u), ("friction", r.friction)] {
        d.set_item(name, vec1(py, v))?;
    }
    d.set_item("switches", out.counts.total())?;
    d.set_item("breakaway_counts", out.counts.breakaway)?;
    d.set_item("stick_counts", out.counts.stick)?;
    d.set_item("steps", out.steps)?;
    let log = &out.switches;
    d.set_item("switch_t", vec1(py, log.iter().map(|e| e.t_s).collect()))?;
    d.set_item("switch_block", log.iter().map(|e| e.block).collect::<Vec<_>>())?;
    d.set_item(
        "switch_kind",
        log.iter()
            .map(|e| {
                if e.transition == Transition::Breakaway {
                    "breakaway"
                } else {
                    "stick"
                }
            })
            .collect::<Vec<_>>(),
    )?;
    d.set_item("switch_v", vec1(py, log.iter().map(|e| e.v_m_per_s).collect()))?;
    d.set_item("switch_force", vec1(py, log.iter().map(|e| e.force_n).collect()))?;
    Ok(d)
}

/// The options of an open-loop run, validated.
#[pyclass(frozen, name = "RunOptions", module = "frictionlab._core")]
struct PyRunOptions {
    inner: RunOptions,
}

#[pymethods]
impl PyRunOptions {
    #[new]
    #[pyo3(signature = (*, dt, record_every = 1, switching = "locate", log_switches = 0, max_steps = frictionlab_sim::error::DEFAULT_MAX_STEPS, max_rate_times_step = frictionlab_sim::integrate::hybrid::MAX_RATE_TIMES_STEP))]
    fn new(
        dt: f64,
        record_every: usize,
        switching: &str,
        log_switches: usize,
        max_steps: u64,
        max_rate_times_step: f64,
    ) -> PyResult<Self> {
        frictionlab_sim::error::check_step("dt", dt).map_err(sim)?;
        frictionlab_sim::error::check_rate_step(max_rate_times_step).map_err(sim)?;
        if record_every == 0 {
            return Err(InputError::new_err("invalid record_every = 0: it must be >= 1"));
        }
        Ok(Self {
            inner: RunOptions {
                dt_s: dt,
                record_every,
                handling: handling(switching)?,
                max_steps,
                log_switches,
                max_rate_times_step,
                ..RunOptions::default()
            },
        })
    }
}

/// Open-loop run under a zero-order-hold force profile `u[k]` on `[t[k], t[k+1])`.
#[pyfunction]
#[pyo3(signature = (plant, t, u, options, initial = None))]
fn simulate_zoh<'py>(
    py: Python<'py>,
    plant: &PlantModel,
    t: PyReadonlyArray1<'py, f64>,
    u: PyReadonlyArray1<'py, f64>,
    options: &PyRunOptions,
    initial: Option<PyRef<'py, PyInitialState>>,
) -> PyResult<Bound<'py, PyDict>> {
    let (t, u) = (t.as_slice()?.to_vec(), u.as_slice()?.to_vec());
    let opts = options.inner;
    with_plant!(&plant.inner, p => {
        let state = initial_state(p, initial.as_deref()).map_err(sim)?;
        let out = py
            .detach(|| frictionlab_sim::run_zoh(p, state, &t, &u, &opts))
            .map_err(sim)?;
        output(py, p, out)
    })
}

/// Open-loop run under a force `u(t)` given as a Python callable, on the grid `0, dt, …, t_end`.
#[pyfunction]
#[pyo3(signature = (plant, force, t_end, options, initial = None))]
fn simulate_callable<'py>(
    plant: &PlantModel,
    force: &Bound<'py, PyAny>,
    t_end: f64,
    options: &PyRunOptions,
    initial: Option<PyRef<'py, PyInitialState>>,
) -> PyResult<Bound<'py, PyDict>> {
    let opts = options.inner;
    if !force.is_callable() {
        return Err(InputError::new_err("invalid force: it is not callable"));
    }
    with_plant!(&plant.inner, p => simulate_callable_on(p, force, t_end, &opts, initial.as_deref()))
}

fn simulate_callable_on<'py, F: frictionlab_sim::Simulate>(
    plant: &Plant<F>,
    force: &Bound<'py, PyAny>,
    t_end: f64,
    opts: &RunOptions,
    initial: Option<&PyInitialState>,
) -> PyResult<Bound<'py, PyDict>> {
    let py = force.py();
    let state = initial_state(plant, initial).map_err(sim)?;
    // A Python error (or a non-finite value) is kept and the run is stopped with NaN; the kept error
    // is raised in preference to whatever the stopped run reports.
    let mut err: Option<PyErr> = None;
    let mut u = |t: f64| -> f64 {
        if err.is_some() {
            return f64::NAN;
        }
        match force.call1((t,)).and_then(|r| r.extract::<f64>()) {
            Ok(u) if u.is_finite() => u,
            Ok(u) => {
                err = Some(InputError::new_err(format!(
                    "invalid force: u(t) returned {u} at t = {t:e} s"
                )));
                f64::NAN
            }
            Err(e) => {
                err = Some(e);
                f64::NAN
            }
        }
    };
    let result = frictionlab_sim::run_function(plant, state, t_end, &mut u, opts);
    if let Some(e) = err {
        return Err(e);
    }
    output(py, plant, result.map_err(sim)?)
}

/// Friction under a prescribed motion x(t), linear between samples (exact for that motion).
#[pyfunction]
#[pyo3(signature = (friction, t, x, *, forces0 = None, max_rate_times_step = None))]
fn simulate_motion<'py>(
    py: Python<'py>,
    friction: &Friction,
    t: PyReadonlyArray1<'py, f64>,
    x: PyReadonlyArray1<'py, f64>,
    forces0: Option<Vec<f64>>,
    max_rate_times_step: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let (t, x) = (t.as_slice()?.to_vec(), x.as_slice()?.to_vec());
    let mut opts = MotionOptions::default();
    if let Some(c) = max_rate_times_step {
        opts.max_rate_times_step = c;
    }
    let d = PyDict::new(py);
    let out = with_model!(&friction.inner, m => {
        let out = py.detach(|| run_motion_with(m, &t, &x, forces0.as_deref(), &opts)).map_err(sim)?;
        model_series(&d, m, out.states.clone(), out.flags.clone())?;
        out
    });
    d.set_item("v", vec1(py, out.v))?;
    d.set_item("friction", vec1(py, out.friction))?;
    d.set_item("breakaway_counts", out.counts.breakaway)?;
    d.set_item("stick_counts", out.counts.stick)?;
    Ok(d)
}

/// Friction of many models under one prescribed motion, in parallel without the GIL (for
/// identification: one model per particle). Returns one friction array per model; a model whose run
/// fails gives an array of NaN (the optimiser treats it as infeasible) rather than an error.
#[pyfunction]
fn simulate_motion_batch<'py>(
    py: Python<'py>,
    frictions: Vec<PyRef<'py, Friction>>,
    t: PyReadonlyArray1<'py, f64>,
    x: PyReadonlyArray1<'py, f64>,
) -> PyResult<Vec<Bound<'py, PyArray1<f64>>>> {
    let (t, x) = (t.as_slice()?.to_vec(), x.as_slice()?.to_vec());
    frictionlab_sim::error::check_times("t", &t).map_err(sim)?;
    if x.len() != t.len() {
        return Err(InputError::new_err(format!(
            "invalid x: it has {} samples but t has {}",
            x.len(),
            t.len()
        )));
    }
    frictionlab_sim::error::check_finite("x", &x).map_err(sim)?;
    let models: Vec<Model> = frictions.iter().map(|f| f.inner.clone()).collect();
    let n = t.len();
    let out = py.detach(|| {
        frictionlab_sim::run_batch(
            models.len(),
            |i| with_model!(&models[i], m => run_motion(m, &t, &x, None).map(|o| o.friction)),
            |_, _| true,
        )
    });
    Ok(out
        .into_iter()
        .map(|r| match r {
            Some(Ok(f)) => vec1(py, f),
            _ => vec1(py, vec![f64::NAN; n]),
        })
        .collect())
}

/// Continuous-time PD, `u = kp (x_ref − x) − kd v`, evaluated at every RK4 stage (benchmarks).
#[pyfunction]
#[pyo3(signature = (plant, kp, kd, x_ref, t_end, options))]
fn simulate_pd_continuous<'py>(
    py: Python<'py>,
    plant: &PlantModel,
    kp: f64,
    kd: f64,
    x_ref: f64,
    t_end: f64,
    options: &PyRunOptions,
) -> PyResult<Bound<'py, PyDict>> {
    for (name, v) in [("kp", kp), ("kd", kd), ("x_ref", x_ref)] {
        if !v.is_finite() {
            return Err(InputError::new_err(format!(
                "invalid {name} = {v}: must be a finite number"
            )));
        }
    }
    let opts = options.inner;
    with_plant!(&plant.inner, p => {
        let out = py
            .detach(|| {
                frictionlab_sim::run_state_feedback(
                    p,
                    p.rest_state(),
                    t_end,
                    &mut |_, x, v| kp * (x_ref - x) - kd * v,
                    &opts,
                )
            })
            .map_err(sim)?;
        output(py, p, out)
    })
}

/// The plant under a continuous-time PID `u = kp (x_d + s t − x) − kv v − ki ∫(x − x_d − s t)`, from
/// rest (a spring pulled at s when kv = ki = 0); the integral is returned as `xi`.
#[pyfunction]
#[pyo3(signature = (plant, *, kp, kv, ki, target_m, target_speed_m_per_s, t_end, options))]
#[allow(clippy::too_many_arguments)]
fn simulate_feedback<'py>(
    py: Python<'py>,
    plant: &PlantModel,
    kp: f64,
    kv: f64,
    ki: f64,
    target_m: f64,
    target_speed_m_per_s: f64,
    t_end: f64,
    options: &PyRunOptions,
) -> PyResult<Bound<'py, PyDict>> {
    let pid = frictionlab_sim::ContinuousPid::new(kp, kv, ki, target_m, target_speed_m_per_s).map_err(param)?;
    let opts = options.inner;
    with_plant!(&plant.inner, p => {
        let (out, xi) = py
            .detach(|| frictionlab_sim::run_feedback(p, pid, t_end, &opts))
            .map_err(sim)?;
        let d = output(py, p, out)?;
        d.set_item("xi", vec1(py, xi))?;
        Ok(d)
    })
}

/// Open-loop runs of many (plant, held-force profile) scenarios in parallel, without the GIL.
/// Returns one result dict per scenario, or raises the first error with its scenario index.
#[pyfunction]
#[pyo3(signature = (plants, profiles, options, progress = None))]
fn simulate_batch<'py>(
    py: Python<'py>,
    plants: Vec<PyRef<'py, PlantModel>>,
    profiles: Vec<(Vec<f64>, Vec<f64>)>,
    options: &PyRunOptions,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Vec<Bound<'py, PyDict>>> {
    if plants.len() != profiles.len() {
        return Err(InputError::new_err(format!(
            "invalid batch: {} plants but {} profiles (one of each per scenario)",
            plants.len(),
            profiles.len()
        )));
    }
    let opts = RunOptions {
        handling: SwitchHandling::Locate,
        log_switches: 0,
        ..options.inner
    };
    let plants: Vec<AnyPlant> = plants.iter().map(|p| p.inner.clone()).collect();
    let n = plants.len();
    let mut py_err: Option<PyErr> = None;
    let progress: Option<Py<PyAny>> = progress.map(|p| p.clone().unbind());
    let results = py.detach(|| {
        frictionlab_sim::run_batch(
            n,
            |i| {
                let (t, u) = &profiles[i];
                with_plant!(&plants[i], p => frictionlab_sim::run_zoh(p, p.rest_state(), t, u, &opts).map(BatchRun::from))
            },
            |done, total| {
                Python::attach(|py| {
                    if let Err(e) = py.check_signals() {
                        py_err = Some(e);
                        return false;
                    }
                    if let Some(cb) = &progress {
                        if let Err(e) = cb.bind(py).call1((done, total)) {
                            py_err = Some(e);
                            return false;
                        }
                    }
                    true
                })
            },
        )
    });
    if let Some(e) = py_err {
        return Err(e);
    }
    let mut out = Vec::with_capacity(n);
    for (i, r) in results.into_iter().enumerate() {
        let r = r.ok_or_else(|| InputError::new_err(format!("batch stopped before scenario {i}")))?;
        let r = r.map_err(|e| {
            let err = sim(e);
            let msg = format!("scenario {i}: {}", err.value(py));
            match err.is_instance_of::<SimulationError>(py) {
                true => SimulationError::new_err(msg),
                false => InputError::new_err(msg),
            }
        })?;
        let d = with_plant!(&plants[i], p => output(py, p, r.into_output(p)))?;
        out.push(d);
    }
    Ok(out)
}

/// An open-loop run's output with its final modes dropped, so that runs under different models fit
/// one batch.
struct BatchRun(RunOutput<()>);

impl<M> From<RunOutput<M>> for BatchRun {
    fn from(o: RunOutput<M>) -> Self {
        BatchRun(RunOutput {
            recording: o.recording,
            counts: o.counts,
            steps: o.steps,
            final_state: PlantState {
                y: o.final_state.y,
                modes: Vec::new(),
            },
            switches: o.switches,
        })
    }
}

impl BatchRun {
    /// Back to the output type `output` takes for `plant` (the final modes are not read there).
    fn into_output<F: FrictionModel>(self, plant: &Plant<F>) -> RunOutput<F::Mode> {
        let o = self.0;
        RunOutput {
            recording: o.recording,
            counts: o.counts,
            steps: o.steps,
            final_state: PlantState {
                y: o.final_state.y,
                modes: vec![plant.friction().rest_mode(); plant.friction().modes()],
            },
            switches: o.switches,
        }
    }
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyStribeck>()?;
    m.add_class::<Friction>()?;
    m.add_class::<PlantModel>()?;
    m.add_class::<PyRunOptions>()?;
    m.add_class::<PyInitialState>()?;
    m.add_function(wrap_pyfunction!(simulate_zoh, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_callable, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_motion, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_batch, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_motion_batch, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_pd_continuous, m)?)?;
    m.add_function(wrap_pyfunction!(simulate_feedback, m)?)?;
    m.add_function(wrap_pyfunction!(closed_loop::simulate_closed_loop, m)?)?;
    m.add_function(wrap_pyfunction!(closed_loop::track_batch, m)?)?;
    m.add_function(wrap_pyfunction!(adaptive::adaptive_design_defaults, m)?)?;
    controller::AnyController::add_classes(m)?; // every class of the controller registry
    m.add_class::<adaptive::AdaptiveTruth>()?;
    m.add_class::<closed_loop::Reference>()?;
    m.add_class::<closed_loop::Sensing>()?;
    m.add_class::<closed_loop::Actuation>()?;
    m.add("MODEL_KINDS", model::KINDS.to_vec())?;
    m.add_function(wrap_pyfunction!(model::model_parameters, m)?)?;
    m.add_function(wrap_pyfunction!(servo::servo_parameters, m)?)?;
    m.add_function(wrap_pyfunction!(servo::servo_check, m)?)?;
    m.add_function(wrap_pyfunction!(servo::servo_replay, m)?)?;
    m.add_function(wrap_pyfunction!(servo::servo_torques, m)?)?;
    m.add_function(wrap_pyfunction!(servo::servo_coupled_step, m)?)?;
    m.add_function(wrap_pyfunction!(controller::controller_parameters, m)?)?;
    m.add_function(wrap_pyfunction!(model::curve_parameters, m)?)?;
    m.add_function(wrap_pyfunction!(model::terms_parameters, m)?)?;
    m.add("DEFAULT_SAMPLE_S", frictionlab_sim::DEFAULT_SAMPLE_S)?;
    m.add("ParameterError", m.py().get_type::<ParameterError>())?;
    m.add("InputError", m.py().get_type::<InputError>())?;
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    m.add("DEFAULT_DT_S", frictionlab_sim::DEFAULT_DT_S)?;
    m.add(
        "MAX_RATE_TIMES_STEP",
        frictionlab_sim::integrate::hybrid::MAX_RATE_TIMES_STEP,
    )?;
    Ok(())
}

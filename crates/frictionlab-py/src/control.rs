//! Closed-loop runs from Python: typed controller and reference objects in, arrays out.
//!
//! Each controller, reference and truth is a validated core value wrapped in a class; a run takes
//! them as they are. What is recorded, and every derived gain, comes from the Rust crates.
use frictionlab_core::control::{
    AdaptiveGms as CoreAdaptive, AdaptiveGmsDesign, AdaptiveGmsState, FrictionDrive, GammaShape,
    LuGreObserver as CoreLuGreObserver, LuGreObserverParams, ModelBasedParams, Pid as CorePid, StickRegressor,
    MAX_BLOCKS, MAX_ORDER,
};
use frictionlab_sim::columns::SIGNALS;
use frictionlab_sim::{
    run_closed_loop_into, Actuation as CoreActuation, AdaptiveRecord, AdaptiveTruth as CoreTruth, Columns, LoopColumns,
    LoopController, LoopOptions, LoopRun, Oracle as CoreOracle, Plant, Reference as CoreReference,
    Sensing as CoreSensing, SimError, VelocityEstimate,
};
use frictionlab_sim::{run_indexed, Simulate, SweepController, SweepOptions};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{model_names, rows};
use crate::error::{param, sim, InputError};
use crate::model::{with_model_based, with_plant, AnyJob, AnyModelBased};
use frictionlab_core::friction::FrictionModel;

/// The first `len` of `M` entries from `v`, or an error naming `field`.
fn fixed<const M: usize>(field: &str, v: &[f64]) -> PyResult<[f64; M]> {
    if v.len() > M {
        return Err(InputError::new_err(format!(
            "invalid {field}: {} entries, at most {M} are supported",
            v.len()
        )));
    }
    let mut out = [0.0; M];
    out[..v.len()].copy_from_slice(v);
    Ok(out)
}

/// `u = kp e + ki ∫e + kd ė` (PD with `ki = 0`).
#[pyclass(frozen, module = "frictionlab._core")]
pub struct Pid {
    inner: CorePid,
}

#[pymethods]
impl Pid {
    #[new]
    #[pyo3(signature = (kp, ki, kd, integral_limit_n = None))]
    fn new(kp: f64, ki: f64, kd: f64, integral_limit_n: Option<f64>) -> PyResult<Self> {
        Ok(Self {
            inner: CorePid::new(kp, ki, kd, integral_limit_n).map_err(param)?,
        })
    }
}

/// Eq. (20) with the plant's true friction and mass (simulation only).
#[pyclass(frozen, module = "frictionlab._core")]
pub struct Oracle {
    inner: CoreOracle,
}

#[pymethods]
impl Oracle {
    #[new]
    fn new(mass_kg: f64, kappa: f64) -> PyResult<Self> {
        Ok(Self {
            inner: CoreOracle::new(mass_kg, kappa).map_err(param)?,
        })
    }
}

/// PD (with an optional integral) plus the friction of an identified model, integrated in the
/// controller along the desired motion, the measured one, or both.
#[pyclass(frozen, module = "frictionlab._core")]
pub struct ModelBased {
    inner: AnyModelBased,
}

#[pymethods]
impl ModelBased {
    #[new]
    #[pyo3(signature = (friction, *, mass_kg, kappa, ki_n_per_m_s, drive))]
    fn new(friction: &crate::Friction, mass_kg: f64, kappa: f64, ki_n_per_m_s: f64, drive: &str) -> PyResult<Self> {
        let drive = match drive {
            "desired" => FrictionDrive::Desired,
            "measured" => FrictionDrive::Measured,
            "both" => FrictionDrive::Both,
            other => {
                return Err(InputError::new_err(format!(
                    "invalid drive = {other:?}: expected 'desired', 'measured' or 'both'"
                )))
            }
        };
        let p = ModelBasedParams {
            mass_kg,
            kappa,
            ki_n_per_m_s,
            drive,
        };
        Ok(Self {
            inner: AnyModelBased::new(&friction.inner, p).map_err(param)?,
        })
    }
}

/// The LuGre observer-based compensator (Canudas de Wit et al. 1995) over a LuGre model.
#[pyclass(frozen, module = "frictionlab._core")]
pub struct LuGreObserver {
    inner: CoreLuGreObserver<frictionlab_core::stribeck::Stribeck<Vec<f64>>>,
}

#[pymethods]
impl LuGreObserver {
    #[new]
    #[pyo3(signature = (friction, *, mass_kg, kappa, observer_gain_per_s))]
    fn new(friction: &crate::Friction, mass_kg: f64, kappa: f64, observer_gain_per_s: f64) -> PyResult<Self> {
        let crate::model::Model::LuGre(model) = &friction.inner else {
            return Err(InputError::new_err(format!(
                "invalid friction: the LuGre observer runs a LuGre model, not {}",
                friction.inner.kind()
            )));
        };
        let p = LuGreObserverParams {
            mass_kg,
            kappa,
            observer_gain_per_s,
        };
        Ok(Self {
            inner: CoreLuGreObserver::new(model.clone(), p).map_err(param)?,
        })
    }
}

/// The adaptive GMS compensator from its design (normalised gains), with its initial estimates.
#[pyclass(frozen, module = "frictionlab._core")]
pub struct AdaptiveGms {
    inner: CoreAdaptive,
    state: AdaptiveGmsState,
}

fn gamma_shape(name: &str) -> PyResult<GammaShape> {
    match name {
        "whitened" => Ok(GammaShape::Whitened),
        "diagonal" => Ok(GammaShape::Diagonal),
        other => Err(InputError::new_err(format!(
            "invalid gamma_slip_shape = {other:?}: expected 'diagonal' or 'whitened'"
        ))),
    }
}

fn stick_regressor(name: &str) -> PyResult<StickRegressor> {
    match name {
        "displacement" => Ok(StickRegressor::DisplacementSinceStick),
        "deflection" => Ok(StickRegressor::EstimatedDeflection),
        other => Err(InputError::new_err(format!(
            "invalid stick_regressor = {other:?}: expected 'displacement' or 'deflection'"
        ))),
    }
}

#[pymethods]
impl AdaptiveGms {
    #[new]
    #[pyo3(signature = (*, blocks, order, kappa, eta_delta, robust_a, robust_b, robust_gain_max, robust_slope_ratio, gamma_m, sigma_m,
                        gamma_delta, sigma_delta, gamma_slip, gamma_slip_shape, gamma_stick, deflection_ref_m,
                        theta_leak_per_s, speed_interval_m_per_s, stick_regressor, mass_range_kg, delta_max_n,
                        stiffness_max_n_per_m, slip_force_max_n, u_max_n, initial_mass_kg, initial_delta_n,
                        initial_stiffness_n_per_m, initial_beta))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        blocks: usize,
        order: usize,
        kappa: f64,
        eta_delta: f64,
        robust_a: f64,
        robust_b: f64,
        robust_gain_max: f64,
        robust_slope_ratio: f64,
        gamma_m: f64,
        sigma_m: f64,
        gamma_delta: f64,
        sigma_delta: f64,
        gamma_slip: f64,
        gamma_slip_shape: &str,
        gamma_stick: f64,
        deflection_ref_m: f64,
        theta_leak_per_s: f64,
        speed_interval_m_per_s: (f64, f64),
        stick_regressor: &str,
        mass_range_kg: (f64, f64),
        delta_max_n: f64,
        stiffness_max_n_per_m: f64,
        slip_force_max_n: f64,
        u_max_n: f64,
        initial_mass_kg: f64,
        initial_delta_n: f64,
        initial_stiffness_n_per_m: Vec<f64>,
        initial_beta: Vec<f64>,
    ) -> PyResult<Self> {
        if initial_stiffness_n_per_m.len() != blocks {
            return Err(InputError::new_err(format!(
                "invalid initial_stiffness_n_per_m: {} entries for {blocks} blocks",
                initial_stiffness_n_per_m.len()
            )));
        }
        if initial_beta.len() != order {
            return Err(InputError::new_err(format!(
                "invalid initial_beta: {} entries for order {order}",
                initial_beta.len()
            )));
        }
        let design = AdaptiveGmsDesign {
            blocks,
            order,
            kappa,
            eta_delta,
            robust_a,
            robust_b,
            robust_gain_max,
            robust_slope_ratio,
            gamma_m,
            sigma_m,
            gamma_delta,
            sigma_delta,
            gamma_slip,
            gamma_slip_shape: self::gamma_shape(gamma_slip_shape)?,
            gamma_stick,
            deflection_ref_m,
            theta_leak_per_s,
            speed_interval_m_per_s,
            stick_regressor: self::stick_regressor(stick_regressor)?,
            mass_range_kg,
            delta_max_n,
            stiffness_max_n_per_m,
            slip_force_max_n,
            u_max_n,
            initial_mass_kg,
            initial_delta_n,
            initial_stiffness_n_per_m: fixed::<MAX_BLOCKS>("initial_stiffness_n_per_m", &initial_stiffness_n_per_m)?,
            initial_beta: fixed::<MAX_ORDER>("initial_beta", &initial_beta)?,
        };
        let inner = CoreAdaptive::new(design.params().map_err(param)?).map_err(param)?;
        let state = inner.initial_state();
        Ok(Self { inner, state })
    }

    /// The same compensator starting from learned estimates (a run's final estimates).
    fn with_estimates(
        &self,
        mass_kg: f64,
        delta_n: f64,
        stiffness_n_per_m: Vec<f64>,
        theta_slip: Vec<Vec<f64>>,
    ) -> PyResult<Self> {
        let p = self.inner.params();
        if stiffness_n_per_m.len() != p.blocks
            || theta_slip.len() != p.blocks
            || theta_slip.iter().any(|r| r.len() != p.order)
        {
            return Err(InputError::new_err(format!(
                "invalid estimates: stiffness_n_per_m needs {} entries and theta_slip {} rows of {}",
                p.blocks, p.blocks, p.order
            )));
        }
        let mut s = self.state;
        s.mass_kg = mass_kg;
        s.delta_n = delta_n;
        s.stiffness_n_per_m[..p.blocks].copy_from_slice(&stiffness_n_per_m);
        for (i, th) in theta_slip.iter().enumerate() {
            self.inner.set_theta_slip(&mut s, i, th);
        }
        // finite, and inside the known set the laws project onto (else the error names the estimate)
        self.inner
            .check_estimates(&s)
            .map_err(|e| InputError::new_err(format!("invalid estimates: {e}")))?;
        Ok(Self {
            inner: self.inner,
            state: s,
        })
    }

    /// Γ_θ's slip block (n × n) as the laws use it.
    #[getter]
    fn gamma_theta_slip(&self) -> Vec<Vec<f64>> {
        let p = self.inner.params();
        (0..p.order)
            .map(|j| p.gamma_theta_slip[j][..p.order].to_vec())
            .collect()
    }
    /// Γ_θ's stick entry as the laws use it.
    #[getter]
    fn gamma_theta_stick(&self) -> f64 {
        self.inner.params().gamma_theta_stick
    }
    /// σ_θ as the laws use it.
    #[getter]
    fn sigma_theta(&self) -> f64 {
        self.inner.params().sigma_theta
    }
}

/// The true parameters of the adaptive compensator's parameterisation (simulation only).
#[pyclass(frozen, module = "frictionlab._core")]
pub struct AdaptiveTruth {
    inner: CoreTruth,
    blocks: usize,
    order: usize,
}

#[pymethods]
impl AdaptiveTruth {
    #[new]
    fn new(mass_kg: f64, stiffness_n_per_m: Vec<f64>, theta_slip: Vec<Vec<f64>>) -> PyResult<Self> {
        let order = theta_slip.first().map_or(0, |r| r.len());
        if theta_slip.len() != stiffness_n_per_m.len() || theta_slip.iter().any(|r| r.len() != order) {
            return Err(InputError::new_err(
                "invalid truth: theta_slip needs one row per block, all of the same length",
            ));
        }
        let mut inner = CoreTruth {
            mass_kg,
            stiffness_n_per_m: fixed::<MAX_BLOCKS>("truth.stiffness_n_per_m", &stiffness_n_per_m)?,
            theta_slip: [[0.0; MAX_ORDER]; MAX_BLOCKS],
        };
        for (row, th) in inner.theta_slip.iter_mut().zip(&theta_slip) {
            *row = fixed::<MAX_ORDER>("truth.theta_slip", th)?;
        }
        Ok(Self {
            inner,
            blocks: theta_slip.len(),
            order,
        })
    }
}

/// What the controller measures: encoder resolution, position noise, how the velocity is obtained.
#[pyclass(frozen, module = "frictionlab._core")]
pub struct Sensing {
    inner: CoreSensing,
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
            "filtered" => VelocityEstimate::Filtered {
                cutoff_hz: velocity_cutoff_hz,
            },
            other => {
                return Err(InputError::new_err(format!(
                    "invalid velocity = {other:?}: expected 'exact', 'difference' or 'filtered'"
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
    inner: CoreActuation,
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
    inner: CoreReference,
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

/// A closed-loop run's arrays as the dict the Python layer reads.
/// A run of a controller that records nothing of its own, from its initial state.
fn run_plain<'py, F: Simulate, C: LoopController>(
    py: Python<'py>,
    plant: &Plant<F>,
    c: &C,
    r: &CoreReference,
    opts: &LoopOptions,
    report: &mut impl FnMut(f64) -> bool,
) -> Result<PyResult<Bound<'py, PyDict>>, SimError> {
    let mut sink = LoopColumns::new(0, |_: &C::State, _: &_, _: &_, _: &_, _: &mut [f64]| {});
    run_closed_loop_into(
        plant,
        plant.rest_state(),
        c,
        c.initial_state(),
        r,
        opts,
        &mut sink,
        report,
    )
    .map(|run| package(py, plant, run, sink.finish(), c.term_names(), &[]))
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

/// The adaptive compensator's final estimates, in the form [`AdaptiveGms::with_estimates`] takes.
fn estimates<'py>(py: Python<'py>, c: &CoreAdaptive, s: &AdaptiveGmsState) -> PyResult<Bound<'py, PyDict>> {
    let p = c.params();
    let est = PyDict::new(py);
    est.set_item("mass_kg", s.mass_kg)?;
    est.set_item("delta_n", s.delta_n)?;
    est.set_item("stiffness_n_per_m", s.stiffness_n_per_m[..p.blocks].to_vec())?;
    let th = c.theta_slip(s);
    est.set_item(
        "theta_slip",
        (0..p.blocks).map(|i| th[i][..p.order].to_vec()).collect::<Vec<_>>(),
    )?;
    Ok(est)
}

/// Runs a closed loop. Returns arrays plus, for the adaptive controller, the final estimates.
#[pyfunction]
#[pyo3(signature = (plant, controller, reference, *, t_end, sample, dt, record_every = 1, truth = None, sensing = None, actuation = None, progress = None, max_steps = frictionlab_sim::error::DEFAULT_MAX_STEPS))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_closed_loop<'py>(
    py: Python<'py>,
    plant: &crate::PlantModel,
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
    let result = with_plant!(&plant.inner, p => closed_loop_on(py, p, controller, r, &opts, truth, &mut report))?;
    if let Some(e) = py_err {
        return Err(e);
    }
    result.map_err(sim)?
}

/// [`simulate_closed_loop`] on one plant type: the controller's type decides the run.
#[allow(clippy::type_complexity)]
fn closed_loop_on<'py, F: Simulate>(
    py: Python<'py>,
    plant: &Plant<F>,
    controller: &Bound<'py, PyAny>,
    r: &CoreReference,
    opts: &LoopOptions,
    truth: Option<&AdaptiveTruth>,
    report: &mut impl FnMut(f64) -> bool,
) -> PyResult<Result<PyResult<Bound<'py, PyDict>>, SimError>> {
    let result = if let Ok(c) = controller.cast::<Pid>() {
        run_plain(py, plant, &c.get().inner, r, opts, report)
    } else if let Ok(c) = controller.cast::<ModelBased>() {
        with_model_based!(&c.get().inner, m => run_plain(py, plant, m, r, opts, report))
    } else if let Ok(c) = controller.cast::<LuGreObserver>() {
        run_plain(py, plant, &c.get().inner, r, opts, report)
    } else if let Ok(c) = controller.cast::<Oracle>() {
        run_plain(py, plant, &c.get().inner, r, opts, report)
    } else if let Ok(a) = controller.cast::<AdaptiveGms>() {
        let a = a.get();
        let c = &a.inner;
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
        run_closed_loop_into(plant, plant.rest_state(), c, a.state, r, opts, &mut sink, report).map(|run| {
            let fin = run.final_controller;
            let d = package(py, plant, run, sink.finish(), c.term_names(), &names)?;
            d.set_item("estimates", estimates(py, c, &fin)?)?;
            Ok(d)
        })
    } else {
        return Err(InputError::new_err(format!(
            "invalid controller = {:.60}: expected a core Pid, ModelBased, LuGreObserver, Oracle or AdaptiveGms",
            controller.repr()?.to_string()
        )));
    };
    Ok(result)
}

/// A run's metrics as Python receives them: RMS, max and final error, blow-up time, message.
type MetricsRow = (f64, f64, f64, f64, Option<String>);

/// One sweep job from Python: (plant, controller, reference, sensing or None, actuation or None).
type PyJob<'py> = (
    PyRef<'py, crate::PlantModel>,
    Bound<'py, PyAny>,
    PyRef<'py, Reference>,
    Option<PyRef<'py, Sensing>>,
    Option<PyRef<'py, Actuation>>,
);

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
        let controller = if let Ok(c) = controller.cast::<Pid>() {
            SweepController::Pid(c.get().inner)
        } else if let Ok(c) = controller.cast::<AdaptiveGms>() {
            let a = c.get();
            SweepController::Adaptive(Box::new((a.inner, a.state)))
        } else if let Ok(c) = controller.cast::<ModelBased>() {
            match &c.get().inner {
                AnyModelBased::Gms(m) => SweepController::ModelBased(m.clone()),
                other => {
                    return Err(InputError::new_err(format!(
                        "invalid job {i}: a sweep's model-based compensator must use a GMS model, not {}",
                        other.kind()
                    )))
                }
            }
        } else if let Ok(c) = controller.cast::<LuGreObserver>() {
            SweepController::LuGreObserver(c.get().inner.clone())
        } else if let Ok(c) = controller.cast::<Oracle>() {
            SweepController::Oracle(c.get().inner)
        } else {
            return Err(InputError::new_err(format!(
                "invalid job {i}: the controller is not a frictionlab controller"
            )));
        };
        built.push(AnyJob::new(
            &plant.inner,
            controller,
            reference.inner.clone(),
            sensing.as_ref().map_or(CoreSensing::ideal(), |s| s.inner),
            actuation.as_ref().map_or(CoreActuation::ideal(), |a| a.inner),
        ));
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

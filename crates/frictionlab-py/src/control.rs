//! Closed-loop runs from Python: controller and reference descriptions in, arrays out.
use frictionlab_core::control::{
    AdaptiveGms, AdaptiveGmsParams, AdaptiveGmsState, Controller, Pid, StickRegressor, MAX_BLOCKS, MAX_ORDER,
};
use frictionlab_sim::{
    run_closed_loop, true_model_on_regressor, AdaptiveTruth, LoopOptions, LoopOutput, LyapunovWithoutDelta, Oracle,
    Plant, PlantState, Reference,
};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::convert::{get, per_block, vec1};
use crate::error::{param, sim, InputError};

fn fixed<const M: usize>(what: &str, key: &str, v: Vec<f64>) -> PyResult<[f64; M]> {
    if v.len() > M {
        return Err(InputError::new_err(format!(
            "invalid {what}.{key}: {} entries, at most {M} are supported",
            v.len()
        )));
    }
    let mut out = [0.0; M];
    out[..v.len()].copy_from_slice(&v);
    Ok(out)
}

pub fn reference(d: &Bound<'_, PyDict>, t_end: f64) -> PyResult<Reference> {
    let kind: String = get(d, "reference", "kind")?;
    let r = match kind.as_str() {
        "step" => Ok(Reference::Step {
            amplitude_m: get(d, "reference", "amplitude_m")?,
            at_s: get(d, "reference", "at_s")?,
        }),
        "random-step" => Reference::random_steps(
            get(d, "reference", "amplitude_m")?,
            get(d, "reference", "hold_s")?,
            t_end,
            get(d, "reference", "seed")?,
        ),
        "moves" => Reference::moves(
            &get::<Vec<f64>>(d, "reference", "levels_m")?,
            get(d, "reference", "hold_s")?,
            get(d, "reference", "max_speed_m_per_s")?,
            get(d, "reference", "accel_m_per_s2")?,
        ),
        "random-moves" => Reference::random_moves(
            get(d, "reference", "amplitude_m")?,
            get(d, "reference", "hold_s")?,
            t_end,
            get(d, "reference", "seed")?,
            get(d, "reference", "max_speed_m_per_s")?,
            get(d, "reference", "accel_m_per_s2")?,
        ),
        "velocity-knots" => Reference::velocity_knots(get(d, "reference", "t")?, get(d, "reference", "v")?),
        "ramp" => Reference::ramp(
            get(d, "reference", "speed_m_per_s")?,
            get(d, "reference", "accel_m_per_s2")?,
        ),
        "triangle" => Reference::triangle(
            get(d, "reference", "speed_m_per_s")?,
            get(d, "reference", "half_period_s")?,
            get(d, "reference", "accel_m_per_s2")?,
            t_end,
        ),
        "multisine" => Reference::multisine(
            &get::<Vec<f64>>(d, "reference", "frequencies_hz")?,
            get(d, "reference", "speed_each_m_per_s")?,
            get(d, "reference", "fade_s")?,
            get(d, "reference", "seed")?,
        ),
        "samples" => Reference::samples(
            get(d, "reference", "t")?,
            get(d, "reference", "x")?,
            get(d, "reference", "v")?,
            get(d, "reference", "a")?,
        ),
        other => {
            return Err(InputError::new_err(format!(
                "invalid reference.kind = {other:?}: expected step, random-step, ramp, triangle, multisine or samples"
            )))
        }
    };
    r.map_err(sim)
}

pub fn adaptive(d: &Bound<'_, PyDict>) -> PyResult<(AdaptiveGms, AdaptiveGmsState)> {
    let w = "controller";
    let p = AdaptiveGmsParams {
        blocks: get(d, w, "blocks")?,
        order: get(d, w, "order")?,
        kappa: get(d, w, "kappa")?,
        eta_delta: get(d, w, "eta_delta")?,
        robust_a: get(d, w, "robust_a")?,
        robust_b: get(d, w, "robust_b")?,
        robust_gain_max: get(d, w, "robust_gain_max")?,
        gamma_m: get(d, w, "gamma_m")?,
        sigma_m: get(d, w, "sigma_m")?,
        gamma_delta: get(d, w, "gamma_delta")?,
        sigma_delta: get(d, w, "sigma_delta")?,
        sigma_theta: get(d, w, "sigma_theta")?,
        gamma_stick: get(d, w, "gamma_stick")?,
        gamma_slip: {
            let rows: Vec<Vec<f64>> = get(d, w, "gamma_slip")?;
            let mut m = [[0.0; MAX_ORDER]; MAX_ORDER];
            for (i, r) in rows.iter().enumerate().take(MAX_ORDER) {
                m[i] = fixed::<MAX_ORDER>(w, "gamma_slip", r.clone())?;
            }
            m
        },
        speed_interval_m_per_s: get(d, w, "speed_interval_m_per_s")?,
        stick_regressor: match get::<String>(d, w, "stick_regressor")?.as_str() {
            "displacement" => StickRegressor::DisplacementSinceStick,
            "deflection" => StickRegressor::EstimatedDeflection,
            other => {
                return Err(InputError::new_err(format!(
                    "invalid controller.stick_regressor = {other:?}: expected 'displacement' or 'deflection'"
                )))
            }
        },
        initial_mass_kg: get(d, w, "initial_mass_kg")?,
        initial_delta_n: get(d, w, "initial_delta_n")?,
        initial_stiffness_n_per_m: fixed::<MAX_BLOCKS>(
            w,
            "initial_stiffness_n_per_m",
            get(d, w, "initial_stiffness_n_per_m")?,
        )?,
        initial_beta: fixed::<MAX_ORDER>(w, "initial_beta", get(d, w, "initial_beta")?)?,
    };
    let n_k: Vec<f64> = get(d, w, "initial_stiffness_n_per_m")?;
    let n_b: Vec<f64> = get(d, w, "initial_beta")?;
    let ng: Vec<Vec<f64>> = get(d, w, "gamma_slip")?;
    if ng.iter().any(|r| r.len() != ng.len()) {
        return Err(InputError::new_err(
            "invalid controller.gamma_slip: expected a square n x n matrix",
        ));
    }
    if n_k.len() != p.blocks {
        return Err(InputError::new_err(format!(
            "invalid controller.initial_stiffness_n_per_m: {} entries for {} blocks",
            n_k.len(),
            p.blocks
        )));
    }
    if n_b.len() != p.order || ng.len() != p.order {
        return Err(InputError::new_err(format!(
            "invalid controller: initial_beta and gamma_slip need {} entries / rows (the order), got {} and {}",
            p.order,
            n_b.len(),
            ng.len()
        )));
    }
    let c = AdaptiveGms::new(p).map_err(param)?;
    let mut s = c.initial_state();
    // continue from learned estimates (e.g. after --adapt-first)
    if let Some(est) = d.get_item("estimates")? {
        let est = est
            .cast_into::<PyDict>()
            .map_err(|_| InputError::new_err("invalid controller.estimates: expected a dict"))?;
        s.mass_kg = get(&est, "estimates", "mass_kg")?;
        s.delta_n = get(&est, "estimates", "delta_n")?;
        let k: Vec<f64> = get(&est, "estimates", "stiffness_n_per_m")?;
        let th: Vec<Vec<f64>> = get(&est, "estimates", "theta_slip")?;
        if k.len() != p.blocks || th.len() != p.blocks || th.iter().any(|r| r.len() != p.order) {
            return Err(InputError::new_err(
                "invalid controller.estimates: shapes do not match blocks and order",
            ));
        }
        s.stiffness_n_per_m[..p.blocks].copy_from_slice(&k);
        for i in 0..p.blocks {
            c.set_theta_slip(&mut s, i, &th[i]);
        }
    }
    Ok((c, s))
}

fn truth(d: &Bound<'_, PyDict>, blocks: usize, order: usize) -> PyResult<AdaptiveTruth> {
    let k: Vec<f64> = get(d, "truth", "stiffness_n_per_m")?;
    let th: Vec<Vec<f64>> = get(d, "truth", "theta_slip")?;
    if k.len() != blocks || th.len() != blocks || th.iter().any(|r| r.len() != order) {
        return Err(InputError::new_err(
            "invalid truth: shapes do not match the estimator's blocks and order",
        ));
    }
    let mut t = AdaptiveTruth {
        mass_kg: get(d, "truth", "mass_kg")?,
        stiffness_n_per_m: fixed::<MAX_BLOCKS>("truth", "stiffness_n_per_m", k)?,
        theta_slip: [[0.0; MAX_ORDER]; MAX_BLOCKS],
    };
    for i in 0..blocks {
        t.theta_slip[i][..order].copy_from_slice(&th[i]);
    }
    Ok(t)
}

fn package<'py, S>(
    py: Python<'py>,
    out: LoopOutput<S>,
    names: &[&str],
    extra_names: &[String],
    blocks: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let r = out.recording;
    let d = PyDict::new(py);
    let n = r.t.len();
    let terms = PyDict::new(py);
    for (j, name) in names.iter().enumerate() {
        terms.set_item(*name, vec1(py, (0..n).map(|k| r.terms[k * names.len() + j]).collect()))?;
    }
    d.set_item("terms", terms)?;
    let extra = PyDict::new(py);
    if !extra_names.is_empty() {
        for (j, name) in extra_names.iter().enumerate() {
            extra.set_item(
                name,
                vec1(py, (0..n).map(|k| r.extra[k * extra_names.len() + j]).collect()),
            )?;
        }
    }
    d.set_item("extra", extra)?;
    d.set_item("flags", per_block(py, &r.flags, blocks)?)?;
    for (name, v) in [
        ("t", r.t),
        ("x_ref", r.x_ref),
        ("v_ref", r.v_ref),
        ("x", r.x),
        ("v", r.v),
        ("u", r.u),
        ("friction", r.friction),
    ] {
        d.set_item(name, vec1(py, v))?;
    }
    d.set_item("breakaway_counts", out.counts.breakaway)?;
    d.set_item("stick_counts", out.counts.stick)?;
    d.set_item("steps", out.steps)?;
    Ok(d)
}

/// Runs a closed loop. Returns arrays plus, for the adaptive controller, the final estimates.
#[pyfunction]
#[pyo3(signature = (plant, controller, reference, *, t_end, sample, dt, record_every = 1, truth = None, progress = None, max_steps = frictionlab_sim::error::DEFAULT_MAX_STEPS))]
#[allow(clippy::too_many_arguments)]
pub fn simulate_closed_loop<'py>(
    py: Python<'py>,
    plant: &crate::PlantModel,
    controller: &Bound<'py, PyDict>,
    reference: &Bound<'py, PyDict>,
    t_end: f64,
    sample: f64,
    dt: f64,
    record_every: usize,
    truth: Option<&Bound<'py, PyDict>>,
    progress: Option<&Bound<'py, PyAny>>,
    max_steps: u64,
) -> PyResult<Bound<'py, PyDict>> {
    frictionlab_sim::error::check_step("t_end", t_end).map_err(sim)?;
    let r = self::reference(reference, t_end)?;
    let opts = LoopOptions {
        sample_s: sample,
        dt_s: dt,
        t_end_s: t_end,
        record_every,
        max_steps,
        ..LoopOptions::new(t_end)
    };
    let plant: &Plant = &plant.inner;
    let blocks = plant.blocks();
    let state0 = PlantState::at_rest(blocks);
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
    let kind: String = get(controller, "controller", "kind")?;
    let result = match kind.as_str() {
        "pid" => {
            let lim: Option<f64> = get(controller, "controller", "integral_limit_n")?;
            let c = Pid::new(
                get(controller, "controller", "kp")?,
                get(controller, "controller", "ki")?,
                get(controller, "controller", "kd")?,
                lim,
            )
            .map_err(param)?;
            run_closed_loop(
                plant,
                state0,
                &c,
                c.initial_state(),
                &r,
                &opts,
                |_, _, _, _, _| {},
                &mut report,
            )
            .map(|o| package(py, o, c.term_names(), &[], blocks))
        }
        "oracle" => {
            let c = Oracle::new(
                get(controller, "controller", "mass_kg")?,
                get(controller, "controller", "kappa")?,
            )
            .map_err(param)?;
            run_closed_loop(plant, state0, &c, (), &r, &opts, |_, _, _, _, _| {}, &mut report)
                .map(|o| package(py, o, frictionlab_sim::LoopController::term_names(&c), &[], blocks))
        }
        "adaptive" => {
            let (c, s0) = adaptive(controller)?;
            let (nb, no) = (c.params().blocks, c.params().order);
            let tr = match truth {
                Some(t) => Some(self::truth(t, nb, no)?),
                None => None,
            };
            let mut names: Vec<String> = (1..=no).map(|j| format!("beta_{j}")).collect();
            names.extend((1..=nb).map(|i| format!("k_{i}")));
            names.extend(["m".to_string(), "delta".to_string()]);
            names.extend((1..=nb).map(|i| format!("est_stick_{i}")));
            if tr.is_some() {
                names.extend(["V0".to_string(), "model_error".to_string()]);
            }
            let kappa = c.params().kappa;
            // the truth with its Lyapunov function, prepared once
            let truth_v = tr.map(|t| (t, LyapunovWithoutDelta::new(&c, &t)));
            let out = run_closed_loop(
                plant,
                state0,
                &c,
                s0,
                &r,
                &opts,
                |s: &AdaptiveGmsState, m, truth, sp, out| {
                    out.extend_from_slice(&c.betas(s)[..no]);
                    out.extend_from_slice(&s.stiffness_n_per_m[..nb]);
                    out.push(s.mass_kg);
                    out.push(s.delta_n);
                    out.extend(s.slip_direction[..nb].iter().map(|&d| if d == 0 { 1.0 } else { 0.0 }));
                    if let Some((tr, lyapunov)) = &truth_v {
                        let e1 = sp.x_m - m.x_m;
                        let e2 = (sp.v_m_per_s - m.v_m_per_s) + kappa * e1;
                        out.push(lyapunov.eval(s, e1, e2));
                        out.push(truth.friction_n - true_model_on_regressor(&c, s, tr, m.v_m_per_s));
                    }
                },
                &mut report,
            );
            out.map(|o| {
                let fin = o.final_controller;
                let d = package(py, o, c.term_names(), &names, blocks)?;
                let est = PyDict::new(py);
                est.set_item("mass_kg", fin.mass_kg)?;
                est.set_item("delta_n", fin.delta_n)?;
                est.set_item("stiffness_n_per_m", fin.stiffness_n_per_m[..nb].to_vec())?;
                est.set_item("theta_slip", {
                    let th = c.theta_slip(&fin);
                    (0..nb).map(|i| th[i][..no].to_vec()).collect::<Vec<_>>()
                })?;
                d.set_item("estimates", est)?;
                Ok(d)
            })
        }
        other => {
            return Err(InputError::new_err(format!(
                "invalid controller.kind = {other:?}: expected pid, oracle or adaptive"
            )))
        }
    };
    if let Some(e) = py_err {
        return Err(e);
    }
    result.map_err(sim)?
}

//! The adaptive GMS compensator's Python classes: its design, its truth (simulation only) and
//! its estimates.
use frictionlab_core::control::{
    AdaptiveGms as CoreAdaptive, AdaptiveGmsDesign, AdaptiveGmsState, GammaShape, StickRegressor, MAX_BLOCKS, MAX_ORDER,
};
use frictionlab_sim::AdaptiveTruth as CoreTruth;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::controller::{Accept, Visit};
use crate::error::{param, InputError};

/// The compensator and the estimates it starts from; boxed, it is twenty times the other
/// controllers' size.
#[derive(Debug, Clone)]
pub struct StartedAdaptive(pub Box<(CoreAdaptive, AdaptiveGmsState)>);

impl Accept for StartedAdaptive {
    fn accept<V: Visit>(&self, v: V) -> V::Out {
        v.visit(&self.0 .0, self.0 .1)
    }
}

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

/// The adaptive GMS compensator from its design (normalised gains), with its initial estimates.
#[pyclass(frozen, module = "frictionlab._core")]
pub struct AdaptiveGms {
    pub(crate) inner: CoreAdaptive,
    pub(crate) state: AdaptiveGmsState,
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
        let state = frictionlab_core::control::Controller::initial_state(&inner);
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
    pub(crate) inner: CoreTruth,
    pub(crate) blocks: usize,
    pub(crate) order: usize,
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

/// The adaptive compensator's final estimates, in the form [`AdaptiveGms::with_estimates`] takes.
pub(crate) fn estimates<'py>(py: Python<'py>, c: &CoreAdaptive, s: &AdaptiveGmsState) -> PyResult<Bound<'py, PyDict>> {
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

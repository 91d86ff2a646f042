//! The adaptive GMS compensator's Python classes: its design, its truth (simulation only) and
//! its estimates.
use frictionlab_core::control::{
    AdaptiveGms as CoreAdaptive, AdaptiveGmsDesign, AdaptiveGmsState, DesignField, GammaShape, StickRegressor,
    MAX_BLOCKS, MAX_ORDER,
};
use frictionlab_sim::AdaptiveTruth as CoreTruth;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::error::{param, InputError};

/// The compensator and the estimates it starts from; boxed, it is twenty times the other
/// controllers' size.
#[derive(Debug, Clone)]
pub struct StartedAdaptive(pub Box<(CoreAdaptive, AdaptiveGmsState)>);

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

/// A design field's value as Python sees it (the per-block and per-coefficient arrays cut to
/// `blocks` and `order`).
fn field_value<'py>(py: Python<'py>, f: &DesignField<'_>, blocks: usize, order: usize) -> PyResult<Bound<'py, PyAny>> {
    Ok(match f {
        DesignField::Count(v) => (**v).into_pyobject(py)?.into_any(),
        DesignField::Real(v) => (**v).into_pyobject(py)?.into_any(),
        DesignField::Range(v) => (**v).into_pyobject(py)?.into_any(),
        DesignField::Shape(v) => v.name().into_pyobject(py)?.into_any(),
        DesignField::Regressor(v) => v.name().into_pyobject(py)?.into_any(),
        DesignField::PerBlock(v) => pyo3::types::PyTuple::new(py, &v[..blocks.min(MAX_BLOCKS)])?.into_any(),
        DesignField::PerOrder(v) => pyo3::types::PyTuple::new(py, &v[..order.min(MAX_ORDER)])?.into_any(),
    })
}

/// Sets one design field from a Python value, or an error naming the field.
fn set_field(name: &str, f: DesignField<'_>, value: &Bound<'_, PyAny>) -> PyResult<()> {
    let wrong = |what: &str| {
        pyo3::exceptions::PyTypeError::new_err(format!(
            "invalid {name} = {:.60}: expected {what}",
            value.repr().map_or_else(|_| "?".to_string(), |r| r.to_string())
        ))
    };
    match f {
        DesignField::Count(v) => *v = value.extract().map_err(|_| wrong("a whole number"))?,
        DesignField::Real(v) => *v = value.extract().map_err(|_| wrong("a number"))?,
        DesignField::Range(v) => *v = value.extract().map_err(|_| wrong("a (low, high) pair of numbers"))?,
        DesignField::Shape(v) => {
            let s: String = value.extract().map_err(|_| wrong("'whitened' or 'diagonal'"))?;
            *v = GammaShape::from_name(&s).ok_or_else(|| {
                InputError::new_err(format!("invalid {name} = {s:?}: expected 'whitened' or 'diagonal'"))
            })?
        }
        DesignField::Regressor(v) => {
            let s: String = value.extract().map_err(|_| wrong("'displacement' or 'deflection'"))?;
            *v = StickRegressor::from_name(&s).ok_or_else(|| {
                InputError::new_err(format!(
                    "invalid {name} = {s:?}: expected 'displacement' or 'deflection'"
                ))
            })?
        }
        DesignField::PerBlock(v) => {
            let x: Vec<f64> = value.extract().map_err(|_| wrong("a sequence of numbers"))?;
            *v = fixed::<MAX_BLOCKS>(name, &x)?;
        }
        DesignField::PerOrder(v) => {
            let x: Vec<f64> = value.extract().map_err(|_| wrong("a sequence of numbers"))?;
            *v = fixed::<MAX_ORDER>(name, &x)?;
        }
    }
    Ok(())
}

/// The design's fields in order, each with its default (the paper's design): the one list the
/// Python class takes its fields and defaults from.
#[pyfunction]
pub fn adaptive_design_defaults(py: Python<'_>) -> PyResult<Vec<(&'static str, Bound<'_, PyAny>)>> {
    let mut d = AdaptiveGmsDesign::paper();
    let (blocks, order) = (d.blocks, d.order);
    d.fields()
        .iter()
        .map(|(name, f)| Ok((*name, field_value(py, f, blocks, order)?)))
        .collect()
}

#[pymethods]
impl AdaptiveGms {
    /// The compensator of the paper's design with the given fields changed (any of
    /// [`adaptive_design_defaults`]'s names); the per-block and per-coefficient arrays must have
    /// `blocks` and `order` entries.
    #[new]
    #[pyo3(signature = (**design))]
    fn new(design: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let paper = AdaptiveGmsDesign::paper();
        let mut d = paper;
        let mut lengths = (None, None);
        for (key, value) in design.into_iter().flat_map(|g| g.iter()) {
            let key: String = key.extract()?;
            let Some((name, f)) = d.fields().into_iter().find(|(n, _)| *n == key) else {
                let names: Vec<&str> = AdaptiveGmsDesign::paper().fields().iter().map(|(n, _)| *n).collect();
                return Err(pyo3::exceptions::PyTypeError::new_err(format!(
                    "invalid design field {key:?}: the design's fields are {}",
                    names.join(", ")
                )));
            };
            // the arrays' lengths are checked against blocks and order once every field is set
            match f {
                DesignField::PerBlock(_) => lengths.0 = Some(value.len()?),
                DesignField::PerOrder(_) => lengths.1 = Some(value.len()?),
                _ => {}
            }
            set_field(name, f, &value)?;
        }
        for (len, want, default, field, what) in [
            (lengths.0, d.blocks, paper.blocks, "initial_stiffness_n_per_m", "blocks"),
            (lengths.1, d.order, paper.order, "initial_beta", "order"),
        ] {
            match len {
                Some(n) if n != want => {
                    return Err(InputError::new_err(format!(
                        "invalid {field}: {n} entries for {what} = {want}"
                    )))
                }
                None if want != default => {
                    return Err(InputError::new_err(format!(
                        "invalid {field}: not given, and {what} = {want} differs from the default's {default}"
                    )))
                }
                _ => {}
            }
        }
        let inner = CoreAdaptive::new(d.params().map_err(param)?).map_err(param)?;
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

    /// The true parameters of a plain GMS plant in `controller`'s parameterisation (the simulation
    /// crate's truth), `beta` the least-squares polynomial of the plant's curve on Ω; None where the
    /// plant is not plain GMS or its shape is not the compensator's.
    #[staticmethod]
    fn of_plant(plant: &crate::model::PlantModel, controller: &AdaptiveGms, beta: Vec<f64>) -> Option<Self> {
        let crate::model::AnyPlant::Gms(p) = &plant.inner else {
            return None;
        };
        let c = &controller.inner;
        CoreTruth::of_gms_plant(p, c, &beta).map(|inner| Self {
            inner,
            blocks: c.params().blocks,
            order: c.params().order,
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

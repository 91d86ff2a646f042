//! Where a run starts: the Python class ([`PyInitialState`]) and the plant state it gives.
use frictionlab_core::friction::FrictionModel;
use frictionlab_sim::{Plant, PlantState, SimError};
use pyo3::prelude::*;

/// The initial state a run starts from (at rest at 0 if none is given).
pub(crate) fn initial_state<F: FrictionModel>(
    plant: &Plant<F>,
    initial: Option<&PyInitialState>,
) -> Result<PlantState<F::Mode>, SimError> {
    match initial {
        Some(i) => i.state(plant),
        None => Ok(plant.rest_state()),
    }
}

/// Where a run starts: position, velocity and the model's internal states (None: zeros), every
/// element in its rest mode; checked against the plant when a run starts.
#[pyclass(frozen, name = "InitialState", module = "frictionlab._core")]
pub(crate) struct PyInitialState {
    x_m: f64,
    v_m_per_s: f64,
    states: Option<Vec<f64>>,
}

#[pymethods]
impl PyInitialState {
    #[new]
    #[pyo3(signature = (x_m = 0.0, v_m_per_s = 0.0, states = None))]
    fn new(x_m: f64, v_m_per_s: f64, states: Option<Vec<f64>>) -> Self {
        Self { x_m, v_m_per_s, states }
    }
}

impl PyInitialState {
    pub(crate) fn state<F: FrictionModel>(&self, plant: &Plant<F>) -> Result<PlantState<F::Mode>, SimError> {
        let zeros;
        let g = plant.friction();
        let z = match &self.states {
            Some(z) if z.len() != g.states() => {
                // named as the model names its states: GMS's and Maxwell-slip's are forces
                let (field, what) = match g.state_label(0).stem {
                    "F" => ("initial forces", "elements"),
                    _ => ("initial states", "states"),
                };
                return Err(SimError::input(
                    field,
                    format!("has {} entries; the model has {} {what}", z.len(), g.states()),
                ));
            }
            Some(z) => z.as_slice(),
            None => {
                zeros = vec![0.0; plant.friction().states()];
                &zeros
            }
        };
        plant.state(self.x_m, self.v_m_per_s, z)
    }
}

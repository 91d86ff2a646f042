//! Recording of time series, with decimation so long runs use bounded memory.

use frictionlab_core::friction::FrictionModel;

use crate::plant::{Plant, PlantState};

/// Recorded signals. The friction model's own series are row-major: sample `k`, state (or
/// element) `i` at `k·n + i`, named by [`FrictionModel::state_label`] and
/// [`FrictionModel::mode_label`] (GMS: `F_i`, `stick_i`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    /// How many internal states each sample has.
    pub n_states: usize,
    /// How many mode flags each sample has.
    pub n_modes: usize,
    pub t: Vec<f64>,
    pub x: Vec<f64>,
    pub v: Vec<f64>,
    pub u: Vec<f64>,
    pub friction: Vec<f64>,
    /// The internal states (GMS: the block forces).
    pub states: Vec<f64>,
    /// Each element's [`FrictionModel::mode_flag`] (GMS: whether the block sticks).
    pub flags: Vec<bool>,
}

impl Recording {
    pub fn len(&self) -> usize {
        self.t.len()
    }
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// Keeps every `every`-th offered sample (the first always).
#[derive(Debug, Clone)]
pub struct Recorder {
    every: usize,
    offered: u64,
    pub rec: Recording,
}

impl Recorder {
    /// A recorder for `model`'s states; `every ≥ 1`; `capacity` is a hint of how many samples will
    /// be kept.
    pub fn new<F: FrictionModel>(model: &F, every: usize, capacity: usize) -> Self {
        let c = capacity;
        let (n_states, n_modes) = (model.states(), model.modes());
        Self {
            every: every.max(1),
            offered: 0,
            rec: Recording {
                n_states,
                n_modes,
                t: Vec::with_capacity(c),
                x: Vec::with_capacity(c),
                v: Vec::with_capacity(c),
                u: Vec::with_capacity(c),
                friction: Vec::with_capacity(c),
                states: Vec::with_capacity(c * n_states),
                flags: Vec::with_capacity(c * n_modes),
            },
        }
    }

    /// Whether the next sample offered will be kept.
    #[inline]
    pub fn is_due(&self) -> bool {
        self.offered % self.every as u64 == 0
    }

    /// Offers a sample; it is kept if it is due. `force` is the input applied from `t` on.
    #[inline]
    pub fn offer<F: FrictionModel>(&mut self, t: f64, plant: &Plant<F>, state: &PlantState<F::Mode>, force: f64) {
        let due = self.is_due();
        self.offered += 1;
        if due {
            self.push(t, plant, state, force);
        }
    }

    /// Keeps a sample unconditionally (e.g. the last one of a run).
    pub fn push<F: FrictionModel>(&mut self, t: f64, plant: &Plant<F>, state: &PlantState<F::Mode>, force: f64) {
        let friction = plant
            .friction()
            .friction_with_force(state.v(), state.z(), &state.modes, force);
        self.push_with_friction(t, plant, state, force, friction);
    }

    /// Keeps a sample unconditionally, with its total friction as the caller has it (the closed loop
    /// records the friction its controller saw).
    pub fn push_with_friction<F: FrictionModel>(
        &mut self,
        t: f64,
        plant: &Plant<F>,
        state: &PlantState<F::Mode>,
        force: f64,
        friction_n: f64,
    ) {
        let r = &mut self.rec;
        let g = plant.friction();
        r.t.push(t);
        r.x.push(state.x());
        r.v.push(state.v());
        r.u.push(force);
        r.friction.push(friction_n);
        r.states.extend_from_slice(state.z());
        r.flags.extend(state.modes.iter().map(|&m| g.mode_flag(m)));
    }

    /// Whether the most recently offered sample was kept.
    pub fn last_was_kept(&self) -> bool {
        (self.offered - 1) % self.every as u64 == 0
    }
}

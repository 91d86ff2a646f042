//! Recording of time series, with decimation so long runs use bounded memory.

use crate::plant::{Plant, PlantState};

/// Recorded signals. Per-block series are row-major: sample `k`, block `i` at `k·N + i`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    pub blocks: usize,
    pub t: Vec<f64>,
    pub x: Vec<f64>,
    pub v: Vec<f64>,
    pub u: Vec<f64>,
    pub friction: Vec<f64>,
    pub forces: Vec<f64>,
    pub stick: Vec<bool>,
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
    /// `every ≥ 1`; `capacity` is a hint of how many samples will be kept.
    pub fn new(blocks: usize, every: usize, capacity: usize) -> Self {
        let c = capacity;
        Self {
            every: every.max(1),
            offered: 0,
            rec: Recording {
                blocks,
                t: Vec::with_capacity(c),
                x: Vec::with_capacity(c),
                v: Vec::with_capacity(c),
                u: Vec::with_capacity(c),
                friction: Vec::with_capacity(c),
                forces: Vec::with_capacity(c * blocks),
                stick: Vec::with_capacity(c * blocks),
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
    pub fn offer(&mut self, t: f64, plant: &Plant, state: &PlantState, force: f64) {
        let due = self.is_due();
        self.offered += 1;
        if due {
            self.push(t, plant, state, force);
        }
    }

    /// Keeps a sample unconditionally (e.g. the last one of a run).
    pub fn push(&mut self, t: f64, plant: &Plant, state: &PlantState, force: f64) {
        let r = &mut self.rec;
        r.t.push(t);
        r.x.push(state.x());
        r.v.push(state.v());
        r.u.push(force);
        r.friction.push(plant.friction().friction(state.v(), state.forces()));
        r.forces.extend_from_slice(state.forces());
        r.stick.extend(state.modes.iter().map(|m| m.is_stick()));
    }

    /// Whether the most recently offered sample was kept.
    pub fn last_was_kept(&self) -> bool {
        (self.offered - 1) % self.every as u64 == 0
    }
}

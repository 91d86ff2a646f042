//! # frictionlab-sim
//!
//! Simulation of a mass under friction, for any [`FrictionModel`](frictionlab_core::friction::FrictionModel):
//! the plant ([`plant`]), RK4 integrators that locate friction-mode switches ([`integrate`]),
//! open-loop runs ([`run`]), prescribed motion ([`motion`]), the sampled closed loop
//! ([`closed_loop`]; a controller of any type behind one type, [`erased`]), recording ([`record`]; a closed loop's into one buffer, [`columns`]), references ([`mod@reference`]), batches ([`batch`],
//! and of closed loops reduced to their metrics, [`sweep`]),
//! and what only a simulation knows: the oracle compensator ([`oracle`]) and the adaptive
//! compensator's Lyapunov function and model error ([`truth`]).

// `!(x > 0.0)` is how a NaN is rejected along with the non-positive values; keep it.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::too_many_arguments)]

pub mod batch;
pub mod closed_loop;
pub mod columns;
pub mod erased;
pub mod error;
pub mod feedback;
pub mod integrate;
pub mod motion;
pub mod oracle;
pub mod plant;
pub mod record;
pub mod reference;
pub mod run;
pub mod sensing;
pub mod servo;
pub mod sweep;
pub mod terms;
pub mod truth;

pub use batch::run_batch;
pub use closed_loop::{
    recorded_rows, run_closed_loop, run_closed_loop_into, LoopController, LoopOptions, LoopOutput, LoopRecording,
    LoopRun, LoopSample, LoopSink, Truth, DEFAULT_SAMPLE_S,
};
pub use columns::{ColumnLayout, Columns, LoopColumns};
pub use erased::{Erased, ErasedState};
pub use error::SimError;
pub use feedback::{run_feedback, ContinuousPid, WithFeedback};
pub use integrate::{
    GmsOptions, HybridRk4, Integrator, Simulate, Stepper, StepperOptions, SwitchCounts, SwitchEvent, SwitchHandling,
};
pub use oracle::Oracle;
pub use plant::{paper_friction, GmsModel, Payload, Plant, PlantState};
pub use record::{Recorder, Recording};
pub use reference::Reference;
pub use run::{run_function, run_state_feedback, run_zoh, RunOptions, RunOutput, DEFAULT_DT_S};
pub use sensing::{Actuation, Sensing, VelocityEstimate};
pub use sweep::{run_indexed, run_job, run_metrics, run_sweep, RunMetrics, SweepJob, SweepOptions};
pub use terms::{host_terms, MapStore, TermScalars};
pub use truth::{complete_lyapunov, true_model_on_regressor, AdaptiveRecord, AdaptiveTruth, LyapunovWithoutDelta};

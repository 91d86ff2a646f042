//! The simulation crate's integration tests in one binary: one link and one copy of the generics they
//! instantiate, instead of eight (the test build's time: docs/benchmarks.md, "The test command").
//! `allocation.rs` stays a binary of its own: its counting global allocator must see no other test.
#[macro_use]
#[path = "../common/mod.rs"]
mod common;
#[path = "../common/workloads.rs"]
mod workloads;

mod convergence;
mod friction_model;
mod integrator;
mod lugre;
mod models;
mod payload;
mod physics;
mod single_precision;

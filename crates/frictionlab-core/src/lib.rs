//! # frictionlab-core
//!
//! `no_std`, allocation-free building blocks for friction simulation and compensation:
//! Stribeck curves ([`stribeck`]), friction models ([`friction`]) and motion controllers
//! ([`control`]), each a set of immutable parameters plus a `step` that mutates
//! caller-owned state.
//!
//! Units are SI throughout (m, s, N, kg) and appear in names where a value has one.
#![cfg_attr(not(feature = "std"), no_std)]
// Index loops read like the equations in the numerical kernels; `!(x > 0.0)` also rejects NaN.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod control;
pub mod error;
pub mod friction;
pub mod math;
pub mod stribeck;

pub use error::ParamError;

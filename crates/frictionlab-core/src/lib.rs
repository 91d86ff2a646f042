//! # frictionlab-core
//!
//! `no_std`, allocation-free building blocks for friction simulation and compensation:
//! Stribeck curves ([`stribeck`]), friction models ([`friction`]) and motion controllers
//! ([`control`]), each a set of immutable parameters plus a `step` that mutates
//! caller-owned state.
//!
//! Units are SI throughout (m, s, N, kg) and appear in names where a value has one.
// `no_std` without the `std` feature, and on a bare-metal target (`target_os = "none"`) whatever the
// features say, so that `cargo build --target thumbv7em-none-eabihf` needs no flag
#![cfg_attr(any(not(feature = "std"), target_os = "none"), no_std)]
// Index loops read like the equations in the numerical kernels; `!(x > 0.0)` also rejects NaN.
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

pub mod control;
pub mod error;
pub mod friction;
pub mod math;
pub mod parameter;
pub mod servo;
pub mod stribeck;

pub use error::ParamError;

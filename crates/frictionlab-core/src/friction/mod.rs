//! Friction models.
pub mod gms;
pub use gms::{BlockMode, Direction, Gms, InverseS, SlipLaw, Transition};

//! # frictionlab-fmu
//!
//! The friction models of the core's registry as FMI 2.0 co-simulation FMUs (docs/fmi.md): this
//! crate is the FMU's binary, the FMI 2.0 C functions over [`sim`], and the generator of its
//! `modelDescription.xml` ([`spec`]). `frictionlab fmu` (Python) writes the configuration, asks the
//! binary for the description ([`frictionlab_fmu_describe`]) and zips the three.
//!
//! * **An instance's life.** `fmi2Instantiate` reads `resources/frictionlab.cfg` (the exported
//!   model, its elements and start values) and checks the GUID. Parameters are set before
//!   `fmi2ExitInitializationMode`, which builds the model by the core's own constructor: a
//!   constraint between values (Σα = 1, F_S ≥ F_C, z_ba < F_C/σ₀) fails there with `fmi2Error` and
//!   the core's message. A value invalid on its own (not finite, or negative: no parameter of these
//!   models may be; a term may) fails at `fmi2SetReal`, and an invalid step size at `fmi2DoStep`:
//!   refused with `fmi2Error`, the instance left as it was. After an error of the model (a constraint
//!   at the end of initialisation, a run that blows up) every `fmi2DoStep` returns `fmi2Error`.
//! * **Messages** go to the importer's logger callback, naming the variable and the value; a run
//!   that blows up says when.
//! * **No panic crosses the boundary**: every entry point catches one and returns `fmi2Fatal`.
//! * **No shared state**: everything lives in the instance.
#![allow(clippy::missing_safety_doc)] // the contract is the FMI 2.0 standard's

mod fmi2;
mod instance;
pub mod sim;
pub mod spec;

pub use fmi2::*;
pub use instance::{frictionlab_fmu_describe, Callbacks, Instance};

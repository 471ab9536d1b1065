//! FMI 2.0 co-simulation FMUs of multiaxle's controller and of its vehicle, so that the
//! paper's direct-yaw-moment controller can run inside another tool's vehicle model
//! (Simulink, OpenModelica, dSPACE, FMPy), and another tool's controller can drive the
//! 38-DOF plant.
//!
//! - [`ffi`]: the 34 C functions of FMI 2.0 co-simulation that the shared library exports;
//!   no panic crosses them (see its doc).
//! - [`instance::Instance`]: one instance in safe Rust, the FMI state machine and the
//!   variable store; [`models`]: the controller and the vehicle behind it, thin adapters
//!   over `multiaxle_control::Controller` and `multiaxle_sim::Simulation`.
//! - [`variables`]: the variable tables, generated per vehicle (the wheel count is fixed at
//!   export), named as the CSV columns of `multiaxle simulate`; [`description`]: the
//!   modelDescription.xml written from them, with a GUID that hashes its content.
//! - [`resources`]: the vehicle, scenario and their referenced files in `resources/`;
//!   [`export`](mod@export): the `.fmu` archive ([`archive`]: a small ZIP writer).
//!
//! The crate is built twice over by cargo: as a `cdylib`, the library that goes inside the
//! FMU, and as an `rlib`, the export code the CLI links and the tests call.
#![warn(missing_docs)]
#![deny(unsafe_op_in_unsafe_fn)]

pub mod archive;
pub mod description;
pub mod export;
pub mod ffi;
pub mod instance;
pub mod models;
pub mod resources;
pub mod variables;

pub use export::{export, ExportRequest, Exported};
pub use variables::FmuKind;

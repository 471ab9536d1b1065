//! The `multiaxle` Python package (native part, `multiaxle._multiaxle`): closed-loop runs of
//! multi-axle vehicles with numpy in and out, a steppable `Simulation` for a caller's
//! own controller in the loop, and the gains and tire-curve tables.
//!
//! Everything a caller hands in is read by the same readers as the CLI's files (a dict is
//! written out as TOML text first, see `source`), so that checks and messages are the
//! CLI's; every refusal is a `ValueError` naming the file and the field, never a panic.
//! Outputs are the CLI's: the same column names, the same summary fields, bit-identical
//! values.
//!
//! Built with maturin (`pip install ./crates/python`), which turns on the `python` feature
//! (pyo3 and numpy) and sets `PYO3_BUILD_EXTENSION_MODULE`. Without the feature the crate is
//! [`rules`] alone, the decisions that need no interpreter: `cargo build/test/clippy
//! --workspace` then compile no pyo3 and need no Python (lint the bindings with
//! `cargo clippy -p multiaxle-python --features python`, as `scripts/python-test.sh` does).

#![warn(missing_docs)]

pub mod rules;

#[cfg(feature = "python")]
pub mod bindings;
#[cfg(feature = "python")]
pub mod data;
#[cfg(feature = "python")]
pub mod results;
#[cfg(feature = "python")]
pub mod sim;
#[cfg(feature = "python")]
pub mod source;
#[cfg(feature = "python")]
pub mod toml_value;

//! Atomic file output, below everything that writes: a file ([`write_atomic`]) or a whole
//! folder of files ([`StagedDir`]) appears complete or not at all, and a failure names the
//! file ([`OutputError`]).
//!
//! The report, the paper, the sweeps and the front ends write through it, so that an
//! interrupted run never leaves a half-written file that looks whole.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod atomic;

pub use atomic::{write_atomic, OutputError, StagedDir};

//! Atomic file output, below everything that writes: a file ([`write_atomic`]) or a whole
//! folder of files ([`StagedDir`]) appears complete or not at all, and a failure names the
//! file ([`OutputError`]).
//!
//! A folder is also durable once [`StagedDir::commit`] returns: its files (written whole
//! with [`StagedDir::write`] or piece by piece through a [`StagedFile`], each synced on
//! threads of its own while the next is produced) and the staging folder are on the disk
//! before the rename into place, and the parent folder after it. A lone [`write_atomic`]
//! file is synced before its rename, but its folder is not.
//!
//! The report, the paper, the sweeps and the front ends write through it, so that an
//! interrupted run never leaves a half-written file that looks whole.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod atomic;

pub use atomic::{write_atomic, OutputError, StagedDir, StagedFile, SYNC_EVERY_BYTES};

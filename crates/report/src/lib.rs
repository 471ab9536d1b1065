//! Rendering building blocks of multiaxle's outputs: SVG line and bar charts ([`plot`], drawn
//! by plotters into plotters' own SVG document, written by [`svg`]), the
//! CSV tables and plots of one run ([`run_outputs`]), the gains table against speed and the
//! fuzzy surface ([`gains`]), tire force curves ([`tire_curves`]) and the animated replay of
//! a run ([`replay`]). Files are written through `multiaxle-output`; the paper's report that
//! uses these blocks is the paper crate.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod gains;
pub mod plot;
pub mod replay;
pub mod run_outputs;
pub mod svg;
pub mod tire_curves;

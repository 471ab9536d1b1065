//! The `multiaxle` Python package (native part, `multiaxle._multiaxle`): closed-loop runs of
//! multi-axle vehicles with numpy in and out, a steppable [`sim::PySimulation`] for a caller's
//! own controller in the loop, and the gains and tire-curve tables.
//!
//! Everything a caller hands in is read by the same readers as the CLI's files (a dict is
//! written out as TOML text first, see [`source`]), so that checks and messages are the
//! CLI's; every refusal is a `ValueError` naming the file and the field, never a panic.
//! Outputs are the CLI's: the same column names, the same summary fields, bit-identical
//! values.
//!
//! Built with maturin (`pip install ./crates/python`); maturin sets
//! `PYO3_BUILD_EXTENSION_MODULE`, so the plain cargo build here links like any library.

#![warn(missing_docs)]

use multiaxle_sim::run::{run, FailureKind, RunOptions, MIN_PLANT_STEP_S};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

pub mod data;
pub mod names;
pub mod results;
pub mod sim;
pub mod source;
pub mod toml_value;

/// Run options from the keyword arguments; `plant_step_s` is checked as the CLI checks
/// `--plant-step` (the simulation checks the rest: the smallest step, that it divides the
/// sample periods, and the vehicle's fastest mode).
pub fn run_options(plant_step_s: Option<f64>) -> PyResult<RunOptions> {
    if let Some(h) = plant_step_s {
        if !(h.is_finite() && h > 0.0) {
            return Err(PyValueError::new_err(format!(
                "plant_step_s: must be a positive number of seconds (at least \
                 {MIN_PLANT_STEP_S}), got {h}"
            )));
        }
    }
    Ok(RunOptions {
        plant_step_s,
        ..RunOptions::default()
    })
}

/// The name of a failure kind, as `summary.json` writes it (`spin`, `left_course`,
/// `non_finite`).
pub fn failure_name(kind: FailureKind) -> &'static str {
    match kind {
        FailureKind::Spin => "spin",
        FailureKind::LeftCourse => "left_course",
        FailureKind::NonFinite => "non_finite",
    }
}

/// Runs a scenario closed-loop (driver, controller, 38-DOF plant) to its end and returns a
/// :class:`multiaxle.RunResult`.
///
/// ``scenario``: a file path, the name of a shipped scenario (``multiaxle.SCENARIOS``) or a
/// dict with the fields of a scenario file. ``vehicle``: a built-in name
/// (``multiaxle.VEHICLES``; default ``"paper-8x8"``), a file path or a dict with the fields of
/// a vehicle file. ``controller``: one of ``multiaxle.CONTROLLERS`` (``"edrive"``: the
/// paper's direct-yaw-moment control; ``"mdrive"``: the mechanical-driveline baseline).
/// ``plant_step_s``: the plant's integration step [s] instead of 0.002 (it must divide 0.01).
/// Any other keyword overrides the scenario field of that name; a dict value merges into the
/// table (``road={"mu": 0.6}``). Bad input raises ``ValueError`` naming the file and field.
/// A run that spins or leaves the course is a result (see ``summary["outcome"]``), not an
/// error.
#[pyfunction]
#[pyo3(signature = (scenario, vehicle=None, controller="edrive", *, plant_step_s=None, **overrides))]
fn simulate<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    vehicle: Option<&Bound<'py, PyAny>>,
    controller: &str,
    plant_step_s: Option<f64>,
    overrides: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let kind = names::controller(controller)?;
    let options = run_options(plant_step_s)?;
    let sc = source::scenario(scenario, overrides)?;
    let v = source::vehicle(vehicle)?;
    let result = py
        .detach(|| run(&sc, &v, kind, &options))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    results::run_result(py, &result)
}

/// The gains table against speed (what ``multiaxle gains`` writes as ``gains.csv``): a dict
/// of numpy arrays keyed by its columns, SI units: ``speed_kmh`` [km/h], the uncontrolled
/// linear model's ``yaw_gain`` [1/s] and ``sideslip_gain`` [–], ``yaw_gain_neutral`` [1/s],
/// the feed-forward gains ``g_ff1``, ``g_ff2`` [N·m/rad], ``stable`` (bool), and the
/// controller's ``r12`` [–], ``weight_a`` [–], ``g_ff`` [N·m/rad], ``yaw_gain_ff`` [1/s],
/// ``sideslip_gain_ff`` [–], ``lqr_k_beta`` [N·m/rad], ``lqr_k_r`` [N·m·s/rad].
///
/// ``vehicle`` as in :func:`simulate`; ``speeds`` [km/h]: a sequence or array of speeds
/// (each > 0) or ``"START:STOP:STEP"``; default ``"5:120:1"``. A speed where the linear model
/// has no steady state is left out of the table.
#[pyfunction]
#[pyo3(signature = (vehicle=None, speeds=None))]
fn gains<'py>(
    py: Python<'py>,
    vehicle: Option<&Bound<'py, PyAny>>,
    speeds: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    data::gains(py, vehicle, speeds)
}

/// Force curves of a tire (what ``multiaxle tire curves`` writes as ``tire_curves.csv``):
/// per load the pure longitudinal sweep (κ −1…1), the pure lateral sweep (α −20°…20°) and a
/// combined κ × α grid, as a dict with ``sweep`` (list of ``"pure_longitudinal"``,
/// ``"pure_lateral"``, ``"combined"``) and numpy arrays ``fz_n`` [N], ``kappa`` [–],
/// ``alpha_rad`` [rad], ``fx_n`` [N], ``fy_n`` [N], ``mz_nm`` [N·m].
///
/// ``tire``: a built-in tire name (default ``"heavy-ua"``), a TOML tire file, a Magic Formula
/// ``.tir`` file or a dict with the fields of a TOML tire file; ``fz``: vertical loads [N]
/// (a number or up to 16; default 20, 40 and 60 kN); ``mu``: road friction in (0, 1.5].
#[pyfunction]
#[pyo3(signature = (tire=None, fz=None, mu=0.8))]
fn tire_curves<'py>(
    py: Python<'py>,
    tire: Option<&Bound<'py, PyAny>>,
    fz: Option<&Bound<'py, PyAny>>,
    mu: f64,
) -> PyResult<Bound<'py, PyDict>> {
    data::tire_curves(py, tire, fz, mu)
}

#[pymodule]
fn _multiaxle(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("CONTROLLERS", names::controller_names())?;
    let vehicles: Vec<&str> = multiaxle_vehicle::BUILTINS.iter().map(|b| b.name).collect();
    m.add("VEHICLES", vehicles)?;
    m.add("SCENARIOS", source::scenario_names())?;
    m.add("TIRES", multiaxle_tire::builtin_names())?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(gains, m)?)?;
    m.add_function(wrap_pyfunction!(tire_curves, m)?)?;
    m.add_class::<sim::PySimulation>()?;
    Ok(())
}

//! The Python-facing functions and the module `multiaxle._multiaxle`.

use multiaxle_control::ControllerParams;
use multiaxle_sim::assemble::{controller_params, DriveVariant};
use multiaxle_sim::run::run_with_params;
use multiaxle_vehicle::Vehicle;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::{data, results, rules, sim, source};

/// `Err(message)` of [`rules`] as a `ValueError`.
pub fn value_error(message: String) -> PyErr {
    PyValueError::new_err(message)
}

/// Runs a scenario closed-loop (driver, controller, 38-DOF plant) to its end and returns a
/// :class:`multiaxle.RunResult`.
///
/// ``scenario``: a file path, the name of a shipped scenario (``multiaxle.SCENARIOS``) or a
/// dict with the fields of a scenario file. ``vehicle``: a built-in name
/// (``multiaxle.VEHICLES``; default ``"paper-8x8"``), a file path or a dict with the fields of
/// a vehicle file. ``controller``: one of ``multiaxle.CONTROLLERS`` (``"edrive"``: the
/// paper's direct-yaw-moment control with its rule-based allocation; ``"edrive-wls"``: the
/// optimal allocation bounded by the friction ellipse; ``"edrive-wls-grip"``: the same bounded
/// by the whole grip; ``"edrive-wear"``: the wear-aware optimal allocation; ``"mdrive"``: the
/// mechanical-driveline baseline). ``reference``: one of ``multiaxle.REFERENCES``
/// (``"paper"`` or ``"friction-limited"``). ``wear_weight`` [–]: the wear weight of
/// ``"edrive-wear"`` (default 0.1). ``plant_step_s``: the plant's integration step [s] instead of 0.002 (it must divide 0.01).
/// Any other keyword overrides the scenario field of that name; a dict value merges into the
/// table (``road={"mu": 0.6}``). Bad input raises ``ValueError`` naming the file and field.
/// A run that spins or leaves the course is a result (see ``summary["outcome"]``), not an
/// error.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
#[pyo3(signature = (scenario, vehicle=None, controller="edrive", *, reference="paper", wear_weight=None, plant_step_s=None, **overrides))]
fn simulate<'py>(
    py: Python<'py>,
    scenario: &Bound<'py, PyAny>,
    vehicle: Option<&Bound<'py, PyAny>>,
    controller: &str,
    reference: &str,
    wear_weight: Option<f64>,
    plant_step_s: Option<f64>,
    overrides: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let variant = rules::controller(controller, reference, wear_weight).map_err(value_error)?;
    let options = rules::run_options(plant_step_s).map_err(value_error)?;
    let sc = source::scenario(scenario, overrides)?;
    let v = source::vehicle(vehicle)?;
    let params = variant_params(&variant, &v)?;
    let result = py
        .detach(|| run_with_params(&sc, &v, &params, variant.kind, &options, &mut |_| {}))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    results::run_result(py, &result)
}

/// The controller parameters of `vehicle` with the allocation and reference of `variant`.
pub fn variant_params(variant: &DriveVariant, vehicle: &Vehicle) -> PyResult<ControllerParams> {
    controller_params(vehicle)
        .map(|p| variant.apply(&p))
        .map_err(|e| PyValueError::new_err(e.to_string()))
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

/// The native module.
#[pymodule]
pub fn _multiaxle(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("CONTROLLERS", rules::controller_names())?;
    m.add("REFERENCES", rules::reference_names())?;
    let vehicles: Vec<&str> = multiaxle_vehicle::BUILTINS.iter().map(|b| b.name).collect();
    m.add("VEHICLES", vehicles)?;
    m.add("SCENARIOS", rules::scenario_names())?;
    m.add("TIRES", multiaxle_tire::builtin_names())?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(gains, m)?)?;
    m.add_function(wrap_pyfunction!(tire_curves, m)?)?;
    m.add_class::<sim::PySimulation>()?;
    Ok(())
}

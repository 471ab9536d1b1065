//! The tables behind `multiaxle gains` and `multiaxle tire curves`, as dicts of numpy arrays
//! keyed by the CSV column names.

use std::path::{Path, PathBuf};

use multiaxle_report::gains::{gains_table, parse_speed_range, ControlGains, GainsRow};
use multiaxle_tire::curves::CurvePoint;
use multiaxle_tire::{Tire, TireSpec};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::results::{set_columns, Column};
use crate::rules::{self, DEFAULT_LOADS_N, DEFAULT_SPEEDS, DEFAULT_TIRE};
use crate::source::{self, file_error, DICT_FILE};
use crate::toml_value;

/// Speeds from `START:STOP:STEP` text or a sequence of numbers \[km/h\], each finite and > 0.
fn speeds(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<f64>> {
    let values = match obj.filter(|o| !o.is_none()) {
        None => parse_speed_range(DEFAULT_SPEEDS).map_err(PyValueError::new_err)?,
        Some(o) if o.is_instance_of::<PyString>() => {
            parse_speed_range(&o.extract::<String>()?).map_err(PyValueError::new_err)?
        }
        Some(o) => numbers(o, "speeds", "km/h")?,
    };
    rules::check_speeds(&values).map_err(PyValueError::new_err)?;
    Ok(values)
}

/// A number or a sequence of numbers (numpy arrays included).
fn numbers(obj: &Bound<'_, PyAny>, what: &str, unit: &str) -> PyResult<Vec<f64>> {
    if let Ok(x) = obj.extract::<f64>() {
        return Ok(vec![x]);
    }
    obj.extract::<Vec<f64>>().map_err(|_| {
        PyValueError::new_err(format!(
            "{what}: expected a number or a sequence of numbers [{unit}], got {}",
            toml_value::type_name(obj)
        ))
    })
}

/// `multiaxle.gains`: the linear model's steady-state gains and the controller's
/// feed-forward and feedback gains against speed.
pub fn gains<'py>(
    py: Python<'py>,
    vehicle: Option<&Bound<'py, PyAny>>,
    speeds_kmh: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    let v = source::vehicle(vehicle)?;
    let speeds = speeds(speeds_kmh)?;
    let params = multiaxle_sim::assemble::controller_params(&v)
        .map_err(|e| PyValueError::new_err(format!("{}: {e}", v.name())))?;
    let controller = multiaxle_control::Controller::new(&params)
        .map_err(|e| PyValueError::new_err(format!("{}: controller: {e:?}", v.name())))?;
    let rows = gains_table(&v.linear(), Some(&controller), &speeds);
    let out = PyDict::new(py);
    let plain: [Column<GainsRow>; 6] = [
        ("speed_kmh", |r| r.speed_kmh),
        ("yaw_gain", |r| r.yaw_gain),
        ("sideslip_gain", |r| r.sideslip_gain),
        ("yaw_gain_neutral", |r| r.yaw_gain_neutral),
        ("g_ff1", |r| r.g_ff1),
        ("g_ff2", |r| r.g_ff2),
    ];
    set_columns(py, &out, &rows, &plain)?;
    let stable: Vec<bool> = rows.iter().map(|r| r.stable).collect();
    out.set_item("stable", PyArray1::from_vec(py, stable))?;
    // A speed where the controller has no gains (none expected in its scheduled range) is NaN.
    let control: [Column<ControlGains>; 7] = [
        ("r12", |c| c.r12),
        ("weight_a", |c| c.weight_a),
        ("g_ff", |c| c.g_ff),
        ("yaw_gain_ff", |c| c.yaw_gain_ff),
        ("sideslip_gain_ff", |c| c.sideslip_gain_ff),
        ("lqr_k_beta", |c| c.lqr_k_beta),
        ("lqr_k_r", |c| c.lqr_k_r),
    ];
    for (name, f) in control {
        let values = rows
            .iter()
            .map(|r| r.control.as_ref().map_or(f64::NAN, f))
            .collect();
        out.set_item(name, PyArray1::from_vec(py, values))?;
    }
    Ok(out)
}

/// `multiaxle.tire_curves`: pure-slip and combined-slip force curves of a tire.
pub fn tire_curves<'py>(
    py: Python<'py>,
    tire: Option<&Bound<'py, PyAny>>,
    fz: Option<&Bound<'py, PyAny>>,
    mu: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let model = match tire.filter(|t| !t.is_none()) {
        Some(t) => load_tire(t)?,
        None => builtin_tire(DEFAULT_TIRE)?,
    };
    let fz = match fz.filter(|o| !o.is_none()) {
        None => DEFAULT_LOADS_N.to_vec(),
        Some(o) => numbers(o, "fz", "N")?,
    };
    rules::check_curve_inputs(&fz, mu).map_err(PyValueError::new_err)?;
    let points = multiaxle_tire::curves::sweep(&model, &fz, mu);
    let out = PyDict::new(py);
    let sweep: Vec<&str> = points.iter().map(|p| p.sweep.name()).collect();
    out.set_item("sweep", sweep)?;
    let columns: [Column<CurvePoint>; 8] = [
        ("fz_n", |p| p.fz_n),
        ("kappa", |p| p.kappa),
        ("alpha_rad", |p| p.alpha_rad),
        ("gamma_rad", |p| p.gamma_rad),
        ("mu", |p| p.mu),
        ("fx_n", |p| p.fx_n),
        ("fy_n", |p| p.fy_n),
        ("mz_nm", |p| p.mz_nm),
    ];
    set_columns(py, &out, &points, &columns)?;
    Ok(out)
}

fn builtin_tire(name: &str) -> PyResult<Tire> {
    multiaxle_tire::builtin(name).ok_or_else(|| {
        PyValueError::new_err(format!(
            "tire `{name}`: no built-in tire of that name and no such file (built-ins: {})",
            multiaxle_tire::builtin_names().join(", ")
        ))
    })
}

/// A tire by built-in name, TOML tire file, Magic Formula `.tir` file, or a dict with the
/// fields of a TOML tire file (the rules of the CLI's `tire curves --tire`).
fn load_tire(obj: &Bound<'_, PyAny>) -> PyResult<Tire> {
    let build = |spec: TireSpec, file: &str, base: &Path| {
        spec.build(base)
            .map_err(|e| PyValueError::new_err(format!("{file}: {e}")))
    };
    if obj.is_instance_of::<PyDict>() {
        let table = toml_value::table(obj, DICT_FILE, "")?;
        let text = toml::to_string(&table).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let spec = multiaxle_vehicle::load::from_toml_str(DICT_FILE, &text)
            .map_err(|e| file_error(e, false))?;
        return build(spec, DICT_FILE, Path::new("."));
    }
    let name: String = match obj.cast::<PyString>() {
        Ok(s) => s.to_cow()?.into_owned(),
        Err(_) => obj.extract::<PathBuf>()?.display().to_string(),
    };
    let path = Path::new(&name);
    let is_file = path.exists() || name.ends_with(".toml") || name.ends_with(".tir");
    if !is_file {
        return builtin_tire(&name);
    }
    let base = path.parent().unwrap_or(Path::new("."));
    let spec = if name.ends_with(".tir") {
        TireSpec::MagicFormula {
            file: path.file_name().map(PathBuf::from).unwrap_or_default(),
            friction_circle_clamp: false,
        }
    } else {
        let (file, text) =
            multiaxle_vehicle::load::read_source(path).map_err(|e| file_error(e, true))?;
        multiaxle_vehicle::load::from_toml_str(&file, &text).map_err(|e| file_error(e, true))?
    };
    build(spec, &name, base)
}

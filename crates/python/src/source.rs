//! Vehicles and scenarios from what a Python caller hands in: a built-in name, a file path or
//! a dict with the fields of the TOML file. A dict is written out as TOML text and read by the
//! same reader as a file (under the name `<dict>`), so that the checks and the messages are
//! the CLI's; every problem is a `ValueError` that names the file and the field.

use std::path::{Path, PathBuf};

use multiaxle_scenario::Scenario;
use multiaxle_vehicle::{FileError, Vehicle};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::{rules, toml_value};

/// The name a dict input goes by in error messages.
pub const DICT_FILE: &str = "<dict>";

/// A reader's error as a `ValueError` (see [`rules::file_error_message`]).
pub fn file_error(e: FileError, positioned: bool) -> PyErr {
    PyValueError::new_err(rules::file_error_message(e, positioned))
}

/// Where an input's TOML text comes from.
enum Text {
    /// A file or a built-in: (name in messages, text, folder for relative paths).
    File(String, String, PathBuf),
    /// A dict, already a table.
    Dict(toml::Table),
}

/// A path, or a built-in name when the string names no existing file and does not end in
/// `.toml` (the rule of the CLI's `--vehicle`).
fn as_path_or_name(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(String, bool)> {
    if let Ok(s) = obj.cast::<PyString>() {
        let s = s.to_cow()?.into_owned();
        let is_path = Path::new(&s).exists() || s.ends_with(".toml");
        return Ok((s, is_path));
    }
    if let Ok(p) = obj.extract::<PathBuf>() {
        return Ok((p.display().to_string(), true));
    }
    Err(PyValueError::new_err(format!(
        "{what}: expected a built-in name, a file path or a dict, got {}",
        toml_value::type_name(obj)
    )))
}

/// A vehicle from a built-in name, a file path or a dict, checked as `simulate` checks it
/// (the controller and the plant's static equilibrium build). `None` is the default vehicle.
pub fn vehicle(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vehicle> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Vehicle::builtin(multiaxle_vehicle::DEFAULT_VEHICLE)
            .map_err(|e| file_error(e, true));
    };
    let (label, vehicle, positioned) = if obj.is_instance_of::<PyDict>() {
        let text = toml_text(&toml_value::table(obj, DICT_FILE, "")?, DICT_FILE)?;
        let cwd = Path::new(".");
        let v = Vehicle::from_source(DICT_FILE, &text, cwd).map_err(|e| file_error(e, false))?;
        (DICT_FILE.to_string(), v, false)
    } else {
        let (name, is_path) = as_path_or_name(obj, "vehicle")?;
        let v = if is_path {
            Vehicle::from_file(Path::new(&name))
        } else {
            Vehicle::builtin(&name)
        };
        (name, v.map_err(|e| file_error(e, true))?, true)
    };
    multiaxle_sim::assemble::check_buildable(&label, &vehicle)
        .map_err(|e| file_error(e, positioned))?;
    Ok(vehicle)
}

/// A scenario from a built-in name, a file path or a dict, with `overrides` (top-level
/// fields; a dict value merges into the table of that name) applied and the result read by
/// the scenario reader. Without overrides a file is read exactly as the CLI reads it.
pub fn scenario(
    obj: &Bound<'_, PyAny>,
    overrides: Option<&Bound<'_, PyDict>>,
) -> PyResult<Scenario> {
    let overrides = match overrides.filter(|o| !o.is_empty()) {
        Some(o) => Some(toml_value::table(o.as_any(), "overrides", "")?),
        None => None,
    };
    let (label, mut table, base) = match scenario_text(obj)? {
        Text::File(label, text, base) => {
            // The file as written first, so that a mistake in it is reported with its line.
            let sc =
                Scenario::from_source(&label, &text, &base).map_err(|e| file_error(e, true))?;
            let Some(over) = overrides else {
                return Ok(sc);
            };
            let mut table: toml::Table = toml::from_str(&text).map_err(|e| {
                PyValueError::new_err(format!("{label}: not valid TOML: {}", e.message()))
            })?;
            rules::merge(&mut table, over);
            (format!("{label} (with overrides)"), table, base)
        }
        Text::Dict(mut table) => {
            let label = match overrides {
                Some(over) => {
                    rules::merge(&mut table, over);
                    format!("{DICT_FILE} (with overrides)")
                }
                None => DICT_FILE.to_string(),
            };
            (label, table, PathBuf::from("."))
        }
    };
    let text = toml_text(&std::mem::take(&mut table), &label)?;
    Scenario::from_source(&label, &text, &base).map_err(|e| file_error(e, false))
}

fn scenario_text(obj: &Bound<'_, PyAny>) -> PyResult<Text> {
    if obj.is_instance_of::<PyDict>() {
        return toml_value::table(obj, DICT_FILE, "").map(Text::Dict);
    }
    let (name, is_path) = as_path_or_name(obj, "scenario")?;
    if is_path {
        let path = Path::new(&name);
        let (label, text) =
            multiaxle_vehicle::load::read_source(path).map_err(|e| file_error(e, true))?;
        let base = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        return Ok(Text::File(label, text, base));
    }
    let (text, base) = rules::shipped_scenario(&name).map_err(PyValueError::new_err)?;
    Ok(Text::File(
        format!("builtin:{name}"),
        text.to_string(),
        base.to_path_buf(),
    ))
}

/// The TOML text of a table this package assembled.
fn toml_text(table: &toml::Table, label: &str) -> PyResult<String> {
    toml::to_string(table)
        .map_err(|e| PyValueError::new_err(format!("{label}: cannot be written as TOML: {e}")))
}

//! Python values as TOML values, so that a vehicle or scenario given as a Python dict is
//! written out as TOML text and read by the same reader as a file: one set of checks, one set
//! of error messages.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// Deepest nesting of dicts and lists taken: far beyond any input file's, and a dict that
/// contains itself stops here instead of overflowing the stack.
pub const MAX_DEPTH: usize = 32;

/// A Python dict as a TOML table. Errors read like the reader's: `file: field `a.b`: ...`,
/// with `file` the name the dict goes by (`<dict>`) and `path` the table's own field path
/// (empty at the top).
pub fn table(obj: &Bound<'_, PyAny>, file: &str, path: &str) -> PyResult<toml::Table> {
    table_at(obj, file, path, 0)
}

fn table_at(obj: &Bound<'_, PyAny>, file: &str, path: &str, depth: usize) -> PyResult<toml::Table> {
    let dict = obj.cast::<PyDict>().map_err(|_| {
        error(
            file,
            path,
            format!("expected a dict, got {}", type_name(obj)),
        )
    })?;
    let mut out = toml::Table::new();
    for (k, v) in dict.iter() {
        let key: String = k.extract().map_err(|_| {
            let repr = k.repr().map(|r| r.to_string()).unwrap_or_default();
            let message = format!("every key must be a str, got {repr} ({})", type_name(&k));
            error(file, path, message)
        })?;
        let here = join(path, &key);
        out.insert(key, value_at(&v, file, &here, depth + 1)?);
    }
    Ok(out)
}

/// A `ValueError` in the reader's format.
fn error(file: &str, path: &str, message: String) -> PyErr {
    if path.is_empty() {
        PyValueError::new_err(format!("{file}: {message}"))
    } else {
        PyValueError::new_err(format!("{file}: field `{path}`: {message}"))
    }
}

/// One Python value as a TOML value. bool, int, float, str, dict, list and tuple map
/// directly; numpy scalars and arrays (anything with `tolist`) and paths (`os.PathLike`)
/// are converted first. `None` has no TOML form: the field must be left out.
fn value_at(obj: &Bound<'_, PyAny>, file: &str, path: &str, depth: usize) -> PyResult<toml::Value> {
    if depth > MAX_DEPTH {
        let message =
            format!("nested more than {MAX_DEPTH} levels deep (a dict that contains itself?)");
        return Err(error(file, path, message));
    }
    // bool before int: Python's bool is an int subclass.
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(toml::Value::Boolean(b.is_true()));
    }
    if obj.is_instance_of::<PyInt>() {
        return obj
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| error(file, path, format!("integer {obj} does not fit in 64 bits")));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        return Ok(toml::Value::Float(f.value()));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(toml::Value::String(s.to_cow()?.into_owned()));
    }
    if obj.is_instance_of::<PyDict>() {
        return table_at(obj, file, path, depth).map(toml::Value::Table);
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let items = obj
            .try_iter()?
            .enumerate()
            .map(|(i, item)| value_at(&item?, file, &format!("{path}[{i}]"), depth + 1))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(toml::Value::Array(items));
    }
    if obj.is_none() {
        let message = "None has no TOML form; leave the field out to use its default";
        return Err(error(file, path, message.into()));
    }
    // numpy scalars (np.float64 is a float, but np.int64 and np.bool_ are not) and arrays.
    if obj.hasattr("tolist")? {
        return value_at(&obj.call_method0("tolist")?, file, path, depth + 1);
    }
    if let Ok(p) = obj.call_method0("__fspath__") {
        return value_at(&p, file, path, depth + 1);
    }
    let message = format!(
        "a {} has no TOML form (use bool, int, float, str, list or dict)",
        type_name(obj)
    );
    Err(error(file, path, message))
}

/// `a.b` or `b` at the top level.
fn join(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// The Python type name of `obj`, for messages.
pub fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "object".into())
}

//! A finished run as Python values: the time series as numpy arrays by column name, the
//! summary as the dict `summary.json` holds, the tire wear as arrays.

use multiaxle_analysis::WearReport;
use multiaxle_sim::run::{RunResult, TimeSeries};
use numpy::PyArray1;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::Serialize;

/// A named column of a table of `T` rows: (name with unit, reader).
pub type Column<T> = (&'static str, fn(&T) -> f64);

/// Puts each of `columns`, read from every row of `rows`, into `out` as a float64 array.
pub fn set_columns<T>(
    py: Python<'_>,
    out: &Bound<'_, PyDict>,
    rows: &[T],
    columns: &[Column<T>],
) -> PyResult<()> {
    for (name, read) in columns {
        let values: Vec<f64> = rows.iter().map(read).collect();
        out.set_item(*name, PyArray1::from_vec(py, values))?;
    }
    Ok(())
}

/// `multiaxle.RunResult(timeseries, summary, wear)` of a finished run.
pub fn run_result<'py>(py: Python<'py>, r: &RunResult) -> PyResult<Bound<'py, PyAny>> {
    let class = py.import("multiaxle._result")?.getattr("RunResult")?;
    class.call1((
        timeseries(py, &r.timeseries)?,
        json(py, &r.summary)?,
        wear(py, &r.wear)?,
    ))
}

/// The columns of `ts` as float64 arrays, keyed (in column order) by the CSV column names.
pub fn timeseries<'py>(py: Python<'py>, ts: &TimeSeries) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    for (i, name) in ts.columns.iter().enumerate() {
        let column: Vec<f64> = ts.rows.iter().map(|row| row[i]).collect();
        out.set_item(name, PyArray1::from_vec(py, column))?;
    }
    Ok(out)
}

/// `value` as the Python object its JSON form reads back as (the fields, names and nesting of
/// the CLI's JSON files; a non-finite float becomes `None`, as JSON's `null`).
pub fn json<'py, T: Serialize>(py: Python<'py>, value: &T) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

/// The columns of `wear.csv`: axle (1-based), side (`L`/`R`, a list), friction work \[J\],
/// wear index \[N²·m²\], mean vertical load \[N\], distance \[m\], one entry per wheel.
fn wear<'py>(py: Python<'py>, reports: &[WearReport]) -> PyResult<Bound<'py, PyDict>> {
    let out = PyDict::new(py);
    let axle: Vec<i64> = reports.iter().map(|w| w.axle as i64).collect();
    out.set_item("axle", PyArray1::from_vec(py, axle))?;
    let side: Vec<&str> = reports.iter().map(|w| w.side.letter()).collect();
    out.set_item("side", side)?;
    let columns: [Column<WearReport>; 4] = [
        ("friction_work_j", |w| w.friction_work_j),
        ("wear_index", |w| w.wear_index),
        ("mean_fz_n", |w| w.mean_fz_n),
        ("distance_m", |w| w.distance_m),
    ];
    set_columns(py, &out, reports, &columns)?;
    Ok(out)
}

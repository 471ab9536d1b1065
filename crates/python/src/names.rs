//! The one table of controller names a Python caller can give (`controller="edrive"`): a new
//! drive is added here and nowhere else in the package.

use multiaxle_sim::run::ControllerKind;
use pyo3::exceptions::PyValueError;
use pyo3::PyResult;

/// The drives a run can use, by [`ControllerKind::name`].
pub const CONTROLLERS: &[ControllerKind] = &[ControllerKind::Edrive, ControllerKind::Mdrive];

/// The names of [`CONTROLLERS`], in order.
pub fn controller_names() -> Vec<&'static str> {
    CONTROLLERS.iter().map(|k| k.name()).collect()
}

/// The drive called `name`; a `ValueError` that lists the names otherwise.
pub fn controller(name: &str) -> PyResult<ControllerKind> {
    CONTROLLERS
        .iter()
        .copied()
        .find(|k| k.name() == name)
        .ok_or_else(|| {
            PyValueError::new_err(format!(
                "controller `{name}`: unknown (one of: {})",
                controller_names().join(", ")
            ))
        })
}

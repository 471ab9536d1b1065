//! `multiaxle.Simulation`: the steppable closed loop for a Python caller, one controller
//! period per `step()` or `step_with()`, its outputs readable between periods.

use std::collections::HashMap;

use multiaxle_control::WheelMeasurement;
use multiaxle_sim::signals::wheel_label;
use multiaxle_sim::{ExternalInputs, InputError, Simulation, Status};
use numpy::{PyArray1, PyReadonlyArray1};
use pyo3::exceptions::{PyKeyError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::bindings::{value_error, variant_params};
use crate::results::{set_columns, Column};
use crate::rules::{self, status_name};
use crate::{results, source};

/// A closed-loop run (driver, controller, 38-DOF plant) that the caller steps one controller
/// period at a time, optionally with its own steering angle and/or wheel torques.
///
/// ``Simulation(scenario, vehicle="paper-8x8", controller="edrive", *, plant_step_s=None,
/// **overrides)`` takes the same arguments as :func:`multiaxle.simulate`. Between calls it
/// rests at a controller sample: :attr:`outputs` and :attr:`measurements` describe the
/// instant the next period starts at.
#[pyclass(name = "Simulation", module = "multiaxle")]
pub struct PySimulation {
    /// `None` once finished.
    sim: Option<Simulation>,
    /// Column names as Python strings, made once: `outputs` builds a dict every period.
    names: Vec<Py<PyString>>,
    index: HashMap<String, usize>,
    /// Scratch row of the current instant's signals.
    row: Vec<f64>,
    /// The controller's name as given (one of `multiaxle.CONTROLLERS`).
    controller: &'static str,
}

impl PySimulation {
    fn sim(&self) -> PyResult<&Simulation> {
        self.sim.as_ref().ok_or_else(finished)
    }

    fn sim_mut(&mut self) -> PyResult<&mut Simulation> {
        self.sim.as_mut().ok_or_else(finished)
    }

    /// The signals of the current instant, in column order, into `self.row`.
    fn fill_row(&mut self) -> PyResult<()> {
        let sim = self.sim.as_ref().ok_or_else(finished)?;
        self.row.clear();
        sim.signals().write_row(&mut self.row);
        Ok(())
    }
}

fn finished() -> PyErr {
    PyRuntimeError::new_err("the simulation has been finished; start a new Simulation")
}

#[pymethods]
impl PySimulation {
    #[new]
    #[allow(clippy::too_many_arguments)]
    #[pyo3(signature = (scenario, vehicle=None, controller="edrive", *, reference="paper", wear_weight=None, plant_step_s=None, **overrides))]
    fn new(
        py: Python<'_>,
        scenario: &Bound<'_, PyAny>,
        vehicle: Option<&Bound<'_, PyAny>>,
        controller: &str,
        reference: &str,
        wear_weight: Option<f64>,
        plant_step_s: Option<f64>,
        overrides: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<Self> {
        let variant = rules::controller(controller, reference, wear_weight).map_err(value_error)?;
        let options = rules::run_options(plant_step_s).map_err(value_error)?;
        let sc = source::scenario(scenario, overrides)?;
        let v = source::vehicle(vehicle)?;
        let params = variant_params(&variant, &v)?;
        let sim = Simulation::with_params(&sc, &v, &params, variant.kind, &options)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        let name = rules::controller_names()
            .into_iter()
            .find(|n| *n == controller)
            .unwrap_or("edrive");
        let columns = sim.timeseries().columns.clone();
        Ok(Self {
            names: columns
                .iter()
                .map(|c| PyString::intern(py, c).unbind())
                .collect(),
            index: columns
                .iter()
                .enumerate()
                .map(|(i, c)| (c.clone(), i))
                .collect(),
            row: Vec::with_capacity(columns.len()),
            controller: name,
            sim: Some(sim),
        })
    }

    /// Advances one controller period (:attr:`period` seconds) with the built-in driver and
    /// controller; returns :attr:`status`. After the run has ended it does nothing.
    fn step(&mut self) -> PyResult<&'static str> {
        Ok(status_name(self.sim_mut()?.step()))
    }

    /// Advances one controller period with the caller's inputs; returns :attr:`status`.
    ///
    /// ``steer``: first-axle road-wheel angle command δ₁ [rad] (ISO: + left) to the steering
    /// actuator, instead of the driver's. ``torques``: one wheel torque per wheel [N·m],
    /// + driving forward, in the order 1l, 1r, 2l, … (a float64 numpy array is read without
    /// a copy; any sequence of numbers works), instead of the controller's. ``None`` leaves
    /// that input to the built-in driver or controller. The built-in controller still runs
    /// on the same measurements, so its reference and yaw-moment channels stay recorded; the
    /// plant's motor model still limits the torques. A non-finite value or a wrong number of
    /// torques raises ``ValueError`` and nothing advances; after the end of the run,
    /// ``RuntimeError``.
    #[pyo3(signature = (steer=None, torques=None))]
    fn step_with(
        &mut self,
        steer: Option<f64>,
        torques: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<&'static str> {
        let sim = self.sim.as_mut().ok_or_else(finished)?;
        let wheels = sim.wheel_count();
        let status = match torques {
            None => sim.step_with(&ExternalInputs {
                steer_rad: steer,
                torques_nm: None,
            }),
            Some(obj) => {
                // A float64 vector is read in place; anything else is copied through the
                // sequence protocol (ints, float32, lists, tuples).
                if let Ok(array) = obj.extract::<PyReadonlyArray1<'_, f64>>() {
                    if let Ok(slice) = array.as_slice() {
                        sim.step_with(&ExternalInputs {
                            steer_rad: steer,
                            torques_nm: Some(slice),
                        })
                    } else {
                        let copy = array.as_array().to_vec();
                        sim.step_with(&ExternalInputs {
                            steer_rad: steer,
                            torques_nm: Some(&copy),
                        })
                    }
                } else {
                    let values = torque_values(obj, wheels)?;
                    sim.step_with(&ExternalInputs {
                        steer_rad: steer,
                        torques_nm: Some(&values),
                    })
                }
            }
        };
        status.map(status_name).map_err(input_error)
    }

    /// Steps with the built-in driver and controller until scenario time ``t_s`` [s] or the
    /// end of the run; returns :attr:`status`.
    fn advance_to(&mut self, py: Python<'_>, t_s: f64) -> PyResult<&'static str> {
        let sim = self.sim_mut()?;
        Ok(py.detach(|| status_name(sim.advance_to(t_s))))
    }

    /// ``"running"``, ``"completed"``, or how the run stopped early: ``"spin"``,
    /// ``"left_course"`` (both results of the experiment) or ``"non_finite"`` (a numerical
    /// failure). :attr:`outcome` has the time and the reason.
    #[getter]
    fn status(&self) -> PyResult<&'static str> {
        Ok(status_name(self.sim()?.status()))
    }

    /// ``None`` while running, else the ``outcome`` of the summary: ``{"status":
    /// "completed"}`` or ``{"status": "failed", "kind": ..., "time_s": ..., "reason": ...}``.
    #[getter]
    fn outcome<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        match self.sim()?.status() {
            Status::Running => Ok(None),
            Status::Ended(o) => results::json(py, o).map(Some),
        }
    }

    /// Whether more periods are to come (``status == "running"``).
    #[getter]
    fn running(&self) -> PyResult<bool> {
        Ok(self.sim()?.status() == &Status::Running)
    }

    /// Scenario time of the current instant [s].
    #[getter]
    fn time(&self) -> PyResult<f64> {
        Ok(self.sim()?.time_s())
    }

    /// The controller period, the time one step advances [s] (0.01 by default).
    #[getter]
    fn period(&self) -> PyResult<f64> {
        Ok(self.sim()?.period_s())
    }

    /// Fraction of the scenario's duration simulated, 0 to 1.
    #[getter]
    fn progress(&self) -> PyResult<f64> {
        Ok(self.sim()?.progress())
    }

    /// Number of wheels (the length ``torques`` must have).
    #[getter]
    fn wheel_count(&self) -> PyResult<usize> {
        Ok(self.sim()?.wheel_count())
    }

    /// Wheel labels in torque order: ``["1l", "1r", "2l", …]``.
    #[getter]
    fn wheel_labels(&self) -> PyResult<Vec<String>> {
        Ok((0..self.sim()?.wheel_count()).map(wheel_label).collect())
    }

    /// The built-in controller, as named when the simulation was made (one of
    /// ``multiaxle.CONTROLLERS``, e.g. ``"edrive-wls"``).
    #[getter]
    fn controller(&self) -> PyResult<&'static str> {
        self.sim()?;
        Ok(self.controller)
    }

    /// The names of :attr:`outputs`, in the order of :attr:`output_vector`: the columns of
    /// ``timeseries.csv`` (SI units in the names).
    #[getter]
    fn output_names(&self, py: Python<'_>) -> Vec<Py<PyString>> {
        self.names.iter().map(|n| n.clone_ref(py)).collect()
    }

    /// Every signal of the current instant, name → value (the columns of
    /// ``timeseries.csv``; SI units in the names, e.g. ``yaw_rate_radps``, ``fz_n_3l``). The
    /// built-in controller's channels (``yaw_rate_ref_radps``, ``beta_ref_rad``, ``mz_*``,
    /// ``weight_a``) are those of its last sample, taken at the start of the period just
    /// stepped: the next step samples it again before the plant moves.
    #[getter]
    fn outputs<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.fill_row()?;
        let out = PyDict::new(py);
        for (name, value) in self.names.iter().zip(&self.row) {
            out.set_item(name.bind(py), *value)?;
        }
        Ok(out)
    }

    /// :attr:`outputs` as one float64 array in the order of :attr:`output_names` (cheaper
    /// than the dict inside a loop).
    #[getter]
    fn output_vector<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.fill_row()?;
        Ok(PyArray1::from_slice(py, &self.row))
    }

    /// One signal of the current instant by its name in :attr:`output_names`.
    fn output(&mut self, name: &str) -> PyResult<f64> {
        let i = *self.index.get(name).ok_or_else(|| {
            PyKeyError::new_err(format!(
                "no output `{name}` (see Simulation.output_names, e.g. yaw_rate_radps, fz_n_1l)"
            ))
        })?;
        self.fill_row()?;
        Ok(self.row[i])
    }

    /// What the built-in controller measures at the current instant: ``speed_mps``,
    /// ``sideslip_rad``, ``yaw_rate_radps``, ``steer_rad`` (the delivered first-axle angle),
    /// ``drive_force_demand_n`` (the driver's) and per wheel (arrays in torque order)
    /// ``wheel_steer_rad``, ``normal_load_n``, ``lateral_force_n``, ``spin_radps``,
    /// ``road_mu``.
    #[getter]
    fn measurements<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = self.sim()?.measurements();
        let out = PyDict::new(py);
        out.set_item("speed_mps", m.speed_mps)?;
        out.set_item("sideslip_rad", m.sideslip_rad)?;
        out.set_item("yaw_rate_radps", m.yaw_rate_rad_s)?;
        out.set_item("steer_rad", m.steer_rad)?;
        out.set_item("drive_force_demand_n", m.drive_force_demand_n)?;
        let wheels = &m.wheels[..m.wheel_count];
        let per_wheel: [Column<WheelMeasurement>; 5] = [
            ("wheel_steer_rad", |w| w.steer_rad),
            ("normal_load_n", |w| w.normal_load_n),
            ("lateral_force_n", |w| w.lateral_force_n),
            ("spin_radps", |w| w.spin_rad_s),
            ("road_mu", |w| w.road_mu),
        ];
        set_columns(py, &out, wheels, &per_wheel)?;
        Ok(out)
    }

    /// The wheel torques commanded for the last period [N·m] (the caller's in a
    /// ``step_with(torques=...)`` period, else the built-in controller's).
    #[getter]
    fn torques<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_slice(py, self.sim()?.torques_nm()))
    }

    /// Ends the run where it stands and returns its :class:`multiaxle.RunResult` (time series,
    /// summary, wear), the same as :func:`multiaxle.simulate` gives for a run stepped to the
    /// end. The simulation cannot be used afterwards.
    fn finish<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let sim = self.sim.take().ok_or_else(finished)?;
        let result = py.detach(|| sim.finish());
        results::run_result(py, &result)
    }

    fn __repr__(&self) -> String {
        match &self.sim {
            Some(s) => format!(
                "Simulation(controller={:?}, time={:.3} s, status={:?})",
                self.controller,
                s.time_s(),
                status_name(s.status())
            ),
            None => "Simulation(finished)".into(),
        }
    }
}

/// Torques from any sequence of numbers.
fn torque_values(obj: &Bound<'_, PyAny>, wheels: usize) -> PyResult<Vec<f64>> {
    obj.extract::<Vec<f64>>().map_err(|_| {
        PyValueError::new_err(format!(
            "step_with: torques must be {wheels} numbers [N·m] (a 1-D numpy array or a \
             sequence), got {}",
            crate::toml_value::type_name(obj)
        ))
    })
}

/// A refused input (see [`rules::input_error_message`]); the simulation has not advanced.
fn input_error(e: InputError) -> PyErr {
    let message = rules::input_error_message(&e);
    match e {
        InputError::Ended(_) => PyRuntimeError::new_err(message),
        _ => PyValueError::new_err(message),
    }
}

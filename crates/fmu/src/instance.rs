//! One FMU instance in safe Rust: the FMI 2.0 co-simulation state machine, the variable
//! store and the calls of the C API, each returning `Result`. The C functions in
//! [`crate::ffi`] are a thin layer over this type that turns a `Failure` (or a panic) into
//! an `fmi2Status` and a logged message.

use std::path::Path;
use std::sync::Arc;

use crate::models::{Failure, Model, Severity};
use crate::resources::Resources;
use crate::variables::{Causality, VarType};

/// `fmi2Status`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Fmi2Status {
    /// `fmi2OK`.
    Ok = 0,
    /// `fmi2Warning`.
    Warning = 1,
    /// `fmi2Discard`.
    Discard = 2,
    /// `fmi2Error`.
    Error = 3,
    /// `fmi2Fatal`.
    Fatal = 4,
    /// `fmi2Pending`.
    Pending = 5,
}

impl From<Severity> for Fmi2Status {
    fn from(s: Severity) -> Self {
        match s {
            Severity::Discard => Fmi2Status::Discard,
            Severity::Error => Fmi2Status::Error,
        }
    }
}

/// Where the instance stands in the FMI 2.0 co-simulation state machine.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// After `fmi2Instantiate` or `fmi2Reset`.
    Instantiated,
    /// Between `fmi2EnterInitializationMode` and `fmi2ExitInitializationMode`.
    Initialization,
    /// Stepping (FMI "slaveInitialized"/"stepComplete").
    Stepping,
    /// After `fmi2Terminate`.
    Terminated,
    /// After a call returned `fmi2Error`: only reading, `fmi2Reset`, `fmi2SetFMUstate` and
    /// `fmi2FreeInstance` remain.
    Error,
}

/// A saved instance state (`fmi2GetFMUstate`): a copy of everything that changes.
#[derive(Clone, Debug)]
pub struct Snapshot {
    phase: Phase,
    values: Vec<f64>,
    model: Model,
    start_s: f64,
    stop_s: Option<f64>,
}

/// One FMU instance.
#[derive(Debug)]
pub struct Instance {
    res: Arc<Resources>,
    phase: Phase,
    /// Parameter and input values by value reference (outputs' slots unused).
    values: Vec<f64>,
    model: Model,
    start_s: f64,
    stop_s: Option<f64>,
}

/// What a call returns: `Ok` or a failure to log.
pub type CallResult = Result<(), Failure>;

impl Instance {
    /// Reads the resources folder `resource_dir` and checks that its modelDescription has
    /// GUID `guid` (the importer's copy of modelDescription.xml).
    pub fn new(resource_dir: &Path, guid: &str) -> Result<Self, String> {
        let res = Resources::load(resource_dir)?;
        if res.guid() != guid {
            return Err(format!(
                "fmuGUID {guid} does not match the GUID {} of these resources: the \
                 modelDescription.xml and resources/ come from different exports",
                res.guid()
            ));
        }
        Ok(Self::from_resources(Arc::new(res)))
    }

    /// An instance of already loaded resources.
    pub fn from_resources(res: Arc<Resources>) -> Self {
        let values = res.variables.iter().map(|v| v.start).collect();
        let model = Model::new(&res);
        Self {
            res,
            phase: Phase::Instantiated,
            values,
            model,
            start_s: 0.0,
            stop_s: None,
        }
    }

    /// The resources the instance was built from.
    pub fn resources(&self) -> &Resources {
        &self.res
    }

    /// Where the instance stands.
    pub fn phase(&self) -> Phase {
        self.phase
    }

    /// Puts the instance into the error state (after a failed call or a caught panic).
    pub fn enter_error(&mut self) {
        self.phase = Phase::Error;
    }

    fn expect(&self, allowed: &[Phase], call: &str) -> CallResult {
        if allowed.contains(&self.phase) {
            Ok(())
        } else if self.phase == Phase::Error {
            Err(Failure::error(format!(
                "{call} is not allowed after an error; call fmi2Reset or fmi2FreeInstance"
            )))
        } else {
            Err(Failure::error(format!(
                "{call} is not allowed in state {:?}",
                self.phase
            )))
        }
    }

    /// `fmi2SetupExperiment`: the start time and, if given, the stop time \[s\]; the
    /// tolerance is not used (fixed-step models).
    pub fn setup_experiment(&mut self, start_s: f64, stop_s: Option<f64>) -> CallResult {
        self.expect(&[Phase::Instantiated], "fmi2SetupExperiment")?;
        if !start_s.is_finite() {
            return Err(Failure::error(format!(
                "startTime = {start_s} is not finite"
            )));
        }
        if let Some(stop) = stop_s {
            if !(stop.is_finite() && stop > start_s) {
                return Err(Failure::error(format!(
                    "stopTime = {stop} must be finite and after startTime = {start_s}"
                )));
            }
        }
        self.start_s = start_s;
        self.stop_s = stop_s;
        Ok(())
    }

    /// `fmi2EnterInitializationMode`.
    pub fn enter_initialization(&mut self) -> CallResult {
        self.expect(&[Phase::Instantiated], "fmi2EnterInitializationMode")?;
        self.phase = Phase::Initialization;
        Ok(())
    }

    /// `fmi2ExitInitializationMode`: builds the model from the parameters.
    pub fn exit_initialization(&mut self) -> CallResult {
        self.expect(&[Phase::Initialization], "fmi2ExitInitializationMode")?;
        self.ensure_built()?;
        self.phase = Phase::Stepping;
        Ok(())
    }

    fn ensure_built(&mut self) -> CallResult {
        if !self.model.is_built() {
            self.model
                .build(&self.res, &self.values, self.start_s, self.stop_s)
                .map_err(Failure::error)?;
        }
        Ok(())
    }

    /// `fmi2Terminate`.
    pub fn terminate(&mut self) -> CallResult {
        self.expect(&[Phase::Stepping], "fmi2Terminate")?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    /// `fmi2Reset`: back to the state after instantiation, with the start values.
    pub fn reset(&mut self) -> CallResult {
        *self = Self::from_resources(self.res.clone());
        Ok(())
    }

    /// `fmi2DoStep`.
    pub fn do_step(&mut self, t_s: f64, h_s: f64) -> CallResult {
        self.expect(&[Phase::Stepping], "fmi2DoStep")?;
        self.model.do_step(&self.values, t_s, h_s)
    }

    /// `fmi2GetReal`, `fmi2GetInteger`, `fmi2GetBoolean`: the values of `vrs` of type `ty`,
    /// as `f64`, into `out`.
    pub fn get(&mut self, ty: VarType, vrs: &[u32], out: &mut [f64]) -> CallResult {
        let allowed = [
            Phase::Instantiated,
            Phase::Initialization,
            Phase::Stepping,
            Phase::Terminated,
            Phase::Error,
        ];
        self.expect(&allowed, "fmi2Get")?;
        for (&vr, slot) in vrs.iter().zip(out.iter_mut()) {
            let i = self.lookup(vr, ty)?;
            *slot = if self.res.variables[i].causality == Causality::Output {
                if self.phase == Phase::Instantiated {
                    return Err(Failure::error(format!(
                        "output {} is computed from fmi2EnterInitializationMode on",
                        self.res.variables[i].name
                    )));
                }
                // In initialization mode the model is built on first use from the current
                // parameters (and rebuilt if one changes), so initial outputs can be read.
                self.ensure_built()?;
                self.model.output(i, &self.values)
            } else {
                self.values[i]
            };
        }
        Ok(())
    }

    /// `fmi2SetReal`, `fmi2SetInteger`, `fmi2SetBoolean`: sets `vrs` of type `ty` to
    /// `values`. Parameters can be set until initialization ends, inputs at any time;
    /// outputs never.
    pub fn set(&mut self, ty: VarType, vrs: &[u32], values: &[f64]) -> CallResult {
        let allowed = [Phase::Instantiated, Phase::Initialization, Phase::Stepping];
        self.expect(&allowed, "fmi2Set")?;
        for (&vr, &value) in vrs.iter().zip(values) {
            let i = self.lookup(vr, ty)?;
            let var = &self.res.variables[i];
            match var.causality {
                Causality::Output => {
                    return Err(Failure::error(format!("{} is an output: it cannot be set", var.name)))
                }
                Causality::Parameter if self.phase == Phase::Stepping => {
                    return Err(Failure::error(format!(
                        "{} is a fixed parameter: it can only be set before fmi2ExitInitializationMode",
                        var.name
                    )))
                }
                Causality::Parameter => {
                    if self.values[i].to_bits() != value.to_bits() {
                        self.model.unbuild();
                    }
                }
                Causality::Input => {
                    if !value.is_finite() && !self.model.accepts_non_finite_inputs() {
                        return Err(Failure::error(format!("{} = {value} is not finite", var.name)));
                    }
                }
            }
            self.values[i] = value;
        }
        self.model.inputs_changed();
        Ok(())
    }

    fn lookup(&self, vr: u32, ty: VarType) -> Result<usize, Failure> {
        let i = vr as usize;
        match self.res.variables.get(i) {
            Some(v) if v.ty == ty => Ok(i),
            Some(v) => Err(Failure::error(format!(
                "valueReference {vr} ({}) is of type {:?}, not {ty:?}",
                v.name, v.ty
            ))),
            None => Err(Failure::error(format!(
                "no variable has valueReference {vr} (this FMU has {})",
                self.res.variables.len()
            ))),
        }
    }

    /// `fmi2GetRealStatus(fmi2LastSuccessfulTime)` \[s\].
    pub fn last_successful_time_s(&self) -> f64 {
        self.model.time_s().unwrap_or(self.start_s)
    }

    /// `fmi2GetBooleanStatus(fmi2Terminated)`: the model wants the simulation to end.
    pub fn terminated(&self) -> bool {
        self.model.terminated()
    }

    /// `fmi2GetFMUstate`.
    pub fn snapshot(&self) -> Result<Snapshot, Failure> {
        self.expect(
            &[
                Phase::Instantiated,
                Phase::Initialization,
                Phase::Stepping,
                Phase::Terminated,
                Phase::Error,
            ],
            "fmi2GetFMUstate",
        )?;
        Ok(Snapshot {
            phase: self.phase,
            values: self.values.clone(),
            model: self.model.clone(),
            start_s: self.start_s,
            stop_s: self.stop_s,
        })
    }

    /// `fmi2SetFMUstate`.
    pub fn restore(&mut self, s: &Snapshot) -> CallResult {
        if s.values.len() != self.values.len() {
            return Err(Failure::error("the FMU state belongs to another FMU"));
        }
        self.phase = s.phase;
        self.values.clone_from(&s.values);
        self.model = s.model.clone();
        self.start_s = s.start_s;
        self.stop_s = s.stop_s;
        Ok(())
    }
}

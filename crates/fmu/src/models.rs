//! What the two FMUs compute: thin adapters from the FMI variables to a
//! [`multiaxle_control::Controller`] and to a [`multiaxle_sim::Simulation`]. Each is built
//! from its parameters when initialization ends (FMI `fixed` parameters), then advanced by
//! `do_step` to the next communication point.

use multiaxle_control::{Controller, Measurements, WheelTorques, MAX_WHEELS};
use multiaxle_scenario::{MAX_DURATION_S, MIN_SPEED_KMH};
use multiaxle_sim::run::{ControllerKind, FailureKind, Outcome, RunOptions};
use multiaxle_sim::{ExternalInputs, Simulation, Status};
use multiaxle_world::Road;

use crate::resources::Resources;
use crate::variables::{ControllerLayout, FmuKind, VehicleLayout, CONTROLLER_SCALAR_OUTPUTS};

/// The FMI status a failed call returns, with the message it logs.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Failure {
    /// `Discard` (the step could not be completed; the run is over) or `Error`.
    pub severity: Severity,
    /// What went wrong, for the logger.
    pub message: String,
}

/// How bad a failure is, in FMI terms.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Severity {
    /// `fmi2Discard`: the step was not completed; the instance stays usable for reading.
    Discard,
    /// `fmi2Error`: this call failed; the instance is in the error state.
    Error,
}

impl Failure {
    /// An `fmi2Error` with `message`.
    pub fn error(message: impl Into<String>) -> Self {
        Self {
            severity: Severity::Error,
            message: message.into(),
        }
    }

    fn discard(message: impl Into<String>) -> Self {
        Self {
            severity: Severity::Discard,
            message: message.into(),
        }
    }
}

/// The computing part of an instance.
#[derive(Clone, Debug)]
pub enum Model {
    /// The controller FMU.
    Controller(ControllerModel),
    /// The vehicle FMU.
    Vehicle(VehicleModel),
}

impl Model {
    /// An unbuilt model for `res`.
    pub fn new(res: &Resources) -> Self {
        let n = res.params.wheel_count;
        match (res.kind, &res.scenario) {
            (FmuKind::Vehicle, Some(sc)) => Model::Vehicle(VehicleModel {
                layout: VehicleLayout::new(n, matches!(sc.road, Road::Uniform { .. })),
                run: None,
            }),
            _ => Model::Controller(ControllerModel {
                layout: ControllerLayout { n },
                run: None,
            }),
        }
    }

    /// Builds the model from the parameters in `values`, starting at `start_s` \[s\] and
    /// ending at `stop_s` if given.
    pub fn build(
        &mut self,
        res: &Resources,
        values: &[f64],
        start_s: f64,
        stop_s: Option<f64>,
    ) -> Result<(), String> {
        match self {
            Model::Controller(m) => m.build(res, values, start_s),
            Model::Vehicle(m) => m.build(res, values, start_s, stop_s),
        }
    }

    /// Whether [`Model::build`] has run (since the last [`Model::unbuild`]).
    pub fn is_built(&self) -> bool {
        match self {
            Model::Controller(m) => m.run.is_some(),
            Model::Vehicle(m) => m.run.is_some(),
        }
    }

    /// Forgets the built model (a parameter changed, or a reset).
    pub fn unbuild(&mut self) {
        match self {
            Model::Controller(m) => m.run = None,
            Model::Vehicle(m) => m.run = None,
        }
    }

    /// The inputs in `values` changed.
    pub fn inputs_changed(&mut self) {
        if let Model::Controller(ControllerModel { run: Some(r), .. }) = self {
            r.pending = None;
        }
    }

    /// Whether an input may be set to a value that is not finite: the controller treats it
    /// as a faulty measurement (its safe mode), the vehicle refuses it.
    pub fn accepts_non_finite_inputs(&self) -> bool {
        matches!(self, Model::Controller(_))
    }

    /// The value of output `vr` (the model is built).
    pub fn output(&mut self, vr: usize, values: &[f64]) -> f64 {
        match self {
            Model::Controller(m) => m.output(vr, values),
            Model::Vehicle(m) => m.output(vr),
        }
    }

    /// Advances from communication point `t_s` by `h_s` \[s\].
    pub fn do_step(&mut self, values: &[f64], t_s: f64, h_s: f64) -> Result<(), Failure> {
        if !(h_s.is_finite() && h_s > 0.0) {
            return Err(Failure::error(format!(
                "communicationStepSize = {h_s}: it must be a positive number of seconds"
            )));
        }
        match self {
            Model::Controller(m) => m.do_step(values, t_s, h_s),
            Model::Vehicle(m) => m.do_step(values, t_s, h_s),
        }
    }

    /// The model's time \[s\]: the last communication point reached.
    pub fn time_s(&self) -> Option<f64> {
        match self {
            Model::Controller(m) => m.run.as_ref().map(|r| r.t),
            Model::Vehicle(m) => m.run.as_ref().map(|r| r.t0 + r.sim.time_s()),
        }
    }

    /// Whether the model has ended its run (the vehicle FMU after a spin, leaving the
    /// course or reaching the end).
    pub fn terminated(&self) -> bool {
        match self {
            Model::Controller(_) => false,
            Model::Vehicle(m) => m.run.as_ref().is_some_and(|r| r.terminated),
        }
    }
}

/// Whether communication point `t` \[s\] is the model's time `now` \[s\] within the
/// tolerance of a step `period` \[s\] long.
fn same_time(t: f64, now: f64, period: f64) -> bool {
    (t - now).abs() <= 1e-6 * period
}

fn wrong_time(t: f64, now: f64) -> Failure {
    Failure::error(format!(
        "currentCommunicationPoint = {t} s, but the FMU stands at {now} s"
    ))
}

/// The controller FMU: a sampled [`Controller`]. Sample k is taken at t_start + k·T_s with
/// the inputs of that instant; its outputs hold until the next sample. A sample due at a
/// communication point uses the inputs set there (direct feedthrough): reading the outputs
/// evaluates it on a copy, and `do_step` commits it.
#[derive(Clone, Debug)]
pub struct ControllerModel {
    layout: ControllerLayout,
    run: Option<Box<ControllerRun>>,
}

#[derive(Clone, Debug)]
struct ControllerRun {
    controller: Controller,
    period_s: f64,
    t0: f64,
    /// Samples taken (committed).
    taken: u64,
    /// Current communication point \[s\].
    t: f64,
    /// Outputs of the last committed sample.
    held: ControllerOutputs,
    /// The sample due now, evaluated with the current inputs but not committed.
    pending: Option<Box<(Controller, ControllerOutputs)>>,
}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct ControllerOutputs {
    torques: [f64; MAX_WHEELS],
    scalars: [f64; CONTROLLER_SCALAR_OUTPUTS.len()],
    faults: u32,
}

impl ControllerOutputs {
    fn of(c: &Controller, t: &WheelTorques) -> Self {
        let r = c.last_step();
        Self {
            torques: t.torque_nm,
            scalars: [
                r.m_z_nm,
                r.m_ff_nm(),
                r.m_fb_nm(),
                r.r_d_rad_s(),
                r.beta_d_rad(),
                r.weight_a(),
            ],
            faults: t.faults.0,
        }
    }
}

impl ControllerModel {
    fn build(&mut self, res: &Resources, values: &[f64], start_s: f64) -> Result<(), String> {
        let mut params = res.params;
        params.sample_time_s = values[ControllerLayout::SAMPLE_TIME];
        params.upper.weights.q_beta = values[ControllerLayout::Q_BETA];
        params.upper.weights.q_r = values[ControllerLayout::Q_R];
        params.upper.weights.r = values[ControllerLayout::R];
        let controller = Controller::new(&params).map_err(|e| {
            format!(
                "the controller rejected its parameters (sample_time_s = {}, lqr_q_beta = {}, \
                 lqr_q_r = {}, lqr_r = {}): {e}",
                params.sample_time_s,
                params.upper.weights.q_beta,
                params.upper.weights.q_r,
                params.upper.weights.r
            )
        })?;
        self.run = Some(Box::new(ControllerRun {
            controller,
            period_s: params.sample_time_s,
            t0: start_s,
            taken: 0,
            t: start_s,
            held: ControllerOutputs::default(),
            pending: None,
        }));
        Ok(())
    }

    fn measurements(&self, values: &[f64]) -> Measurements {
        let l = self.layout;
        let mut m = Measurements::new(l.n);
        m.speed_mps = values[ControllerLayout::SPEED];
        m.sideslip_rad = values[ControllerLayout::SIDESLIP];
        m.yaw_rate_rad_s = values[ControllerLayout::YAW_RATE];
        m.steer_rad = values[ControllerLayout::STEER];
        m.drive_force_demand_n = values[ControllerLayout::DEMAND];
        for (j, w) in m.wheels.iter_mut().take(l.n).enumerate() {
            w.steer_rad = values[l.wheel_input(0, j)];
            w.normal_load_n = values[l.wheel_input(1, j)];
            w.lateral_force_n = values[l.wheel_input(2, j)];
            w.spin_rad_s = values[l.wheel_input(3, j)];
            w.road_mu = values[l.wheel_input(4, j)];
        }
        m
    }

    /// The outputs at the current point: of the sample due now (evaluated on a copy), or
    /// of the last one taken.
    fn current(&mut self, values: &[f64]) -> ControllerOutputs {
        let m = self.measurements(values);
        let Some(run) = self.run.as_mut() else {
            return ControllerOutputs::default();
        };
        if !run.sample_due_at(run.t) {
            return run.held;
        }
        let pending = run.pending.get_or_insert_with(|| {
            let mut c = run.controller.clone();
            let t = c.step(&m);
            let out = ControllerOutputs::of(&c, &t);
            Box::new((c, out))
        });
        pending.1
    }

    fn output(&mut self, vr: usize, values: &[f64]) -> f64 {
        let l = self.layout;
        let out = self.current(values);
        if vr >= l.torque(0) && vr < l.torque(l.n) {
            out.torques[vr - l.torque(0)]
        } else if vr >= l.scalar_outputs() && vr < l.faults() {
            out.scalars[vr - l.scalar_outputs()]
        } else if vr == l.faults() {
            f64::from(out.faults)
        } else {
            // safe_mode
            f64::from(u8::from(out.faults & 0xFFFF != 0))
        }
    }

    fn do_step(&mut self, values: &[f64], t: f64, h: f64) -> Result<(), Failure> {
        let m = self.measurements(values);
        let Some(run) = self.run.as_mut() else {
            return Err(Failure::error("the controller is not built"));
        };
        if !same_time(t, run.t, run.period_s) {
            return Err(wrong_time(t, run.t));
        }
        let end = t + h;
        // Every sample in [t, t + h): the one at t (if due) with the inputs set at t, the
        // later ones with the same inputs, which the master holds over the step.
        while run.sample_time(run.taken) < end - 1e-6 * run.period_s {
            match run.pending.take() {
                Some(p) if run.sample_due_at(t) => {
                    let (c, out) = *p;
                    run.controller = c;
                    run.held = out;
                }
                _ => {
                    let torques = run.controller.step(&m);
                    run.held = ControllerOutputs::of(&run.controller, &torques);
                }
            }
            run.taken += 1;
        }
        run.pending = None;
        run.t = end;
        Ok(())
    }
}

impl ControllerRun {
    /// Time of sample `k` \[s\].
    fn sample_time(&self, k: u64) -> f64 {
        self.t0 + k as f64 * self.period_s
    }

    /// Whether the next sample falls at time `t` \[s\] (or is overdue).
    fn sample_due_at(&self, t: f64) -> bool {
        self.sample_time(self.taken) <= t + 1e-6 * self.period_s
    }
}

/// The vehicle FMU: the closed loop of the scenario ([`Simulation`], E-drive) with the
/// steering and/or the wheel torques taken from the inputs. Its time advances one
/// controller period at a time, so a communication step must be a whole number of periods.
#[derive(Clone, Debug)]
pub struct VehicleModel {
    layout: VehicleLayout,
    run: Option<Box<VehicleRun>>,
}

#[derive(Clone, Debug)]
struct VehicleRun {
    sim: Simulation,
    /// FMU time of scenario time 0 \[s\].
    t0: f64,
    steer_from_input: bool,
    torques_from_input: bool,
    /// The time-series row of the current instant.
    row: Vec<f64>,
    terminated: bool,
}

impl VehicleModel {
    fn build(
        &mut self,
        res: &Resources,
        values: &[f64],
        start_s: f64,
        stop_s: Option<f64>,
    ) -> Result<(), String> {
        let l = self.layout;
        let mut sc = res
            .scenario
            .clone()
            .ok_or("the vehicle FMU has no scenario")?;
        if let Some(i) = l.road_mu {
            let mu = values[i];
            if !(mu.is_finite() && mu > 0.0 && mu <= 1.5) {
                return Err(format!("road_mu = {mu}: it must be in (0, 1.5]"));
            }
            sc.road = Road::Uniform { mu };
        }
        let u0 = values[l.initial_speed];
        let kmh = u0 * 3.6;
        if !(kmh.is_finite() && (kmh == 0.0 || (MIN_SPEED_KMH..=250.0).contains(&kmh))) {
            return Err(format!(
                "initial_speed_mps = {u0}: it must be 0 or from {MIN_SPEED_KMH} to 250 km/h"
            ));
        }
        sc.initial_speed_mps = u0;
        let duration = stop_s.map_or(MAX_DURATION_S, |stop| stop - start_s);
        if !(duration > 0.0 && duration <= MAX_DURATION_S) {
            return Err(format!(
                "stopTime - startTime = {duration} s: a vehicle FMU runs for more than 0 and at \
                 most {MAX_DURATION_S} s"
            ));
        }
        sc.duration_s = duration;
        // The FMU's outputs are its record: the simulation keeps no time series of its own.
        sc.output_interval_s = duration;
        let sim = Simulation::new(
            &sc,
            &res.vehicle,
            ControllerKind::Edrive,
            &RunOptions::default(),
        )
        .map_err(|e| e.to_string())?;
        let mut run = VehicleRun {
            sim,
            t0: start_s,
            steer_from_input: values[l.steer_from_input] != 0.0,
            torques_from_input: values[l.torques_from_input] != 0.0,
            row: Vec::new(),
            terminated: false,
        };
        run.refresh();
        self.run = Some(Box::new(run));
        Ok(())
    }

    fn output(&self, vr: usize) -> f64 {
        let l = self.layout;
        let Some(run) = &self.run else { return 0.0 };
        if vr >= l.columns && vr < l.mu {
            // The row starts with t_s, which is not an output.
            run.row[1 + vr - l.columns]
        } else {
            run.sim.plant().outputs().wheels[vr - l.mu].mu
        }
    }

    fn do_step(&mut self, values: &[f64], t: f64, h: f64) -> Result<(), Failure> {
        let l = self.layout;
        let Some(run) = self.run.as_mut() else {
            return Err(Failure::error("the vehicle is not built"));
        };
        let period = run.sim.period_s();
        let now = run.t0 + run.sim.time_s();
        if !same_time(t, now, period) {
            return Err(wrong_time(t, now));
        }
        if run.terminated {
            return Err(Failure::discard(
                "the run has ended; no further step is possible",
            ));
        }
        if matches!(run.sim.status(), Status::Ended(Outcome::Completed)) {
            run.terminated = true;
            return Err(Failure::discard(
                "the run has reached its stop time; no further step is possible",
            ));
        }
        let periods = (h / period).round();
        if periods < 1.0 || (periods * period - h).abs() > 1e-6 * period {
            return Err(Failure::error(format!(
                "communicationStepSize = {h} s: the vehicle FMU advances in whole controller \
                 periods of {period} s (use a multiple of it)"
            )));
        }
        let torques = &values[l.torques..l.torques + l.n];
        let inputs = ExternalInputs {
            steer_rad: run.steer_from_input.then(|| values[l.steer]),
            torques_nm: run.torques_from_input.then_some(torques),
        };
        let mut result = Ok(());
        for _ in 0..periods as u64 {
            let before = run.sim.time_s();
            let status = match run.sim.step_with(&inputs) {
                Ok(s) => s.clone(),
                Err(e) => return Err(Failure::error(e.to_string())),
            };
            if let Err(f) = ended(&status, run.sim.time_s() > before) {
                run.terminated = true;
                result = Err(f);
                break;
            }
        }
        run.refresh();
        result
    }
}

/// The failure a status after a step means, if any; `advanced`: the step moved time on.
fn ended(status: &Status, advanced: bool) -> Result<(), Failure> {
    match status {
        Status::Running => Ok(()),
        Status::Ended(Outcome::Completed) if advanced => Ok(()),
        Status::Ended(Outcome::Completed) => Err(Failure::discard(
            "the run has reached its stop time; no further step is possible",
        )),
        Status::Ended(Outcome::Stopped { time_s }) => Err(Failure::discard(format!(
            "the run was stopped at scenario time {time_s} s"
        ))),
        Status::Ended(Outcome::Failed {
            kind,
            time_s,
            reason,
        }) => {
            let message = format!("the run ended at scenario time {time_s} s: {reason}");
            Err(match kind {
                FailureKind::NonFinite => Failure::error(message),
                _ => Failure::discard(message),
            })
        }
    }
}

impl VehicleRun {
    fn refresh(&mut self) {
        self.row.clear();
        self.sim.signals().write_row(&mut self.row);
    }
}

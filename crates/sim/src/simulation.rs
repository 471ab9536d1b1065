//! The closed loop as one steppable value: plant, drive controller, driver and their
//! zero-order holds. [`Simulation::new`] does all the checking and assembly; after that the
//! caller owns the loop, one controller period per [`Simulation::step`] (or
//! [`Simulation::step_with`], where the caller supplies the steering and/or the wheel torques
//! of the period), and [`Simulation::finish`] turns the record into a [`RunResult`].
//! [`crate::run::run`] is a loop over it; the CLI, sweeps, the paper, Python and the FMU all
//! drive this type.
//!
//! The loop at the plant's fixed step h (SPEC §7–§8), at each tick k (time k·h):
//!
//! 1. every [`DRIVER_SAMPLE_S`] the driver reads the vehicle's pose and speed and gives δ₁ and
//!    the drive-force demand, held until its next sample (driver and controller read the
//!    plant's outputs, which describe the current instant, not the start of the last step);
//! 2. at the controller's own sample time, the controller (E-drive or M-drive) turns the
//!    measurements into wheel torques, held between samples (zero-order hold, as an ECU);
//! 3. every `output_interval_s` the instant goes to the recorder (a row of the time series by
//!    default), and every controller period to the metric samples of the summary; at every
//!    tick the state is checked (numerical failure, spin, leaving the course);
//! 4. the plant steps; the tire-wear integrals are fed from its per-wheel outputs.
//!
//! Between calls the simulation rests at a controller tick with step 1 done, so that
//! [`Simulation::measurements`] shows what the controller is about to see.

use multiaxle_analysis::{VehicleWear, WearParams, WearSample};
use multiaxle_control::{
    Controller, ControllerParams, DriveController, MDrive, Measurements, MotorHealth, WheelTorques,
};
use multiaxle_driver::driver::angle_for_lateral_accel_rad;
use multiaxle_driver::optimal::{MAX_DESIGN_SPEED_MPS, MAX_FEEDFORWARD_POINTS};
use multiaxle_driver::{
    Driver, DriverInputs, DriverOutput, SpeedController, SpeedMode, SpeedParams, TimeTable,
    YawFeedForward,
};
use multiaxle_plant::{MotorCondition, MotorFault, Plant, PlantInputs, PlantOutputs, PlantParams};
use multiaxle_scenario::{DriverContext, Scenario};
use multiaxle_scenario::{FaultEvent, FaultKind};
use multiaxle_tire::TireModel;
use multiaxle_vehicle::Vehicle;

use crate::assemble::{controller_params, AssembleError};
use crate::record::{MetricSamples, Recorder};
use crate::run::{
    implausible_state, judges_sideslip, summarize, ControllerKind, DriverSetupError, FailureKind,
    FaultError, LimitError, Outcome, PlantStepError, RunError, RunOptions, RunResult, TimeSeries,
    COURSE_LIMIT_M, DRIVER_SAMPLE_S, MIN_PLANT_STEP_S, SPIN_SIDESLIP_RAD,
};
use crate::signals::{ControlSignals, Signals};

/// Where a simulation stands.
#[derive(Clone, Debug, PartialEq)]
pub enum Status {
    /// More controller periods to go.
    Running,
    /// The run has ended: its full duration, or a failure.
    Ended(Outcome),
}

/// What the caller supplies for one controller period in [`Simulation::step_with`]; `None`
/// leaves that input to the built-in driver or controller.
#[derive(Clone, Copy, Debug, Default)]
pub struct ExternalInputs<'a> {
    /// First-axle road-wheel angle command δ₁ to the steering actuator \[rad\].
    pub steer_rad: Option<f64>,
    /// Wheel torques \[N·m\], + driving forward, one per wheel (1L, 1R, 2L, …). The plant's
    /// motor model still applies its envelope to them.
    pub torques_nm: Option<&'a [f64]>,
}

/// Why [`Simulation::step_with`] refused its inputs (the simulation did not advance).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum InputError {
    /// A steering angle that is not finite.
    #[error("steer_rad = {0} is not finite")]
    SteerNotFinite(f64),
    /// A torque array of the wrong length.
    #[error("{given} wheel torques given; the vehicle has {wheels} wheels")]
    TorqueCount {
        /// Length given.
        given: usize,
        /// Wheels of the vehicle.
        wheels: usize,
    },
    /// A torque that is not finite.
    #[error("torques_nm[{wheel}] = {value} is not finite")]
    TorqueNotFinite {
        /// Wheel index.
        wheel: usize,
        /// The value.
        value: f64,
    },
    /// The run has already ended.
    #[error("the run has ended ({0:?})")]
    Ended(Outcome),
}

/// Tick periods of the multi-rate loop, in plant steps.
#[derive(Clone, Copy, Debug)]
struct Rates {
    /// Plant step h \[s\].
    dt: f64,
    controller: usize,
    driver: usize,
    output: usize,
    /// Last tick (the scenario's duration).
    steps: usize,
}

/// The closed loop of one run (see the module doc); `R` receives the recorded instants (the
/// time series by default, `()` for none).
#[derive(Clone, Debug)]
pub struct Simulation<R = TimeSeries> {
    scenario: Scenario,
    vehicle_name: String,
    rated_load_n: f64,
    kind: ControllerKind,
    params: ControllerParams,
    plant: Plant,
    drive: DriveController,
    /// The M-drive run keeps an E-drive controller as observer of the reference model, so
    /// that both runs are judged against the same reference.
    observer: Option<Controller>,
    driver: Driver,
    rates: Rates,
    tick: usize,
    /// Plant time at scenario time 0 \[s\] (after the static equilibrium).
    t0: f64,
    follows_path: bool,
    driver_out: DriverOutput,
    torques: WheelTorques,
    control: ControlSignals,
    inputs: PlantInputs,
    recorder: R,
    /// What the summary is computed from, every controller period.
    metrics: MetricSamples,
    wear: VehicleWear,
    wear_samples: Vec<WearSample>,
    status: Status,
    simulated_s: f64,
    /// The caller's steering command of the current period (`step_with`), which replaces the
    /// driver's for the plant and the record during that period only.
    steer_override: Option<f64>,
    /// The scenario's motor faults not yet applied, in time order.
    pending_faults: Vec<FaultEvent>,
    /// What the controller is told of each wheel's motor.
    health: [MotorHealth; multiaxle_core::MAX_WHEELS],
}

impl Simulation {
    /// Builds the closed loop of `scenario` on `vehicle` with `controller`, the controller
    /// assembled from the vehicle file.
    pub fn new(
        scenario: &Scenario,
        vehicle: &Vehicle,
        controller: ControllerKind,
        options: &RunOptions,
    ) -> Result<Self, RunError> {
        let params = controller_params(vehicle)?;
        Self::with_params(scenario, vehicle, &params, controller, options)
    }

    /// [`Simulation::new`] with controller parameters given instead of assembled from the
    /// vehicle file (e.g. a sweep that edits the fuzzy table). `params` should come from
    /// [`controller_params`]`(vehicle)`, edited.
    pub fn with_params(
        scenario: &Scenario,
        vehicle: &Vehicle,
        params: &ControllerParams,
        controller: ControllerKind,
        options: &RunOptions,
    ) -> Result<Self, RunError> {
        let ts = TimeSeries::default();
        Simulation::with_recorder(scenario, vehicle, params, controller, options, ts)
    }

    /// The time series recorded so far.
    pub fn timeseries(&self) -> &TimeSeries {
        &self.recorder
    }
}

impl<R: Recorder> Simulation<R> {
    /// [`Simulation::with_params`] with the recorder given: `()` to keep only the summary and
    /// the wear, or the caller's own [`Recorder`].
    pub fn with_recorder(
        scenario: &Scenario,
        vehicle: &Vehicle,
        params: &ControllerParams,
        controller: ControllerKind,
        options: &RunOptions,
        mut recorder: R,
    ) -> Result<Self, RunError> {
        let (drive, observer) = drive_controllers(params, controller)?;
        check_sizes(scenario)?;
        let mut plant = Plant::with_road(plant_params(vehicle, options)?, scenario.road.clone())?;
        let rates = rates(scenario, params, plant.step_s())?;
        let mut driver = build_driver(scenario, vehicle, &drive, options, rates.dt)?;
        let u0 = scenario.initial_speed_mps;
        driver.speed.preset_force(holding_force_n(vehicle, u0));
        plant.set_forward_speed(u0);
        let n_wheels = plant.outputs().wheels.len();
        let pending_faults = check_faults(scenario, n_wheels)?;
        let t0 = plant.time_s();
        let mut sim = Self {
            scenario: scenario.clone(),
            vehicle_name: vehicle.name().to_string(),
            rated_load_n: vehicle.tire(0).properties().rated_load_n,
            kind: controller,
            params: *params,
            drive,
            observer,
            driver,
            rates,
            tick: 0,
            t0,
            follows_path: scenario.is_closed_loop_steering(),
            driver_out: DriverOutput {
                steering_wheel_rad: 0.0,
                road_wheel_rad: 0.0,
                drive_force_n: 0.0,
                lateral_error_m: 0.0,
                target_speed_mps: u0,
                pedal_held: false,
            },
            torques: WheelTorques {
                count: n_wheels,
                torque_nm: [0.0; multiaxle_core::MAX_WHEELS],
                faults: Default::default(),
            },
            control: ControlSignals::default(),
            inputs: PlantInputs {
                steer_rad: 0.0,
                wheel_torque_nm: vec![0.0; n_wheels],
            },
            recorder: {
                let rows = (rates.steps / rates.output).min(multiaxle_scenario::MAX_OUTPUT_ROWS);
                recorder.begin(n_wheels, rows + 2);
                recorder
            },
            metrics: {
                let mut m = MetricSamples::default();
                // Reserved up to the time series' row limit only (a hint, not a bound): a
                // 600 s run at a 0.1 ms period would otherwise reserve ~0.6 GB before its
                // first step; such a run still grows its samples to that size as it goes.
                let periods = rates.steps / rates.controller;
                m.begin(
                    n_wheels,
                    periods.min(multiaxle_scenario::MAX_OUTPUT_ROWS) + 2,
                );
                m
            },
            wear: VehicleWear::new(vehicle.axles.len()),
            wear_samples: vec![WearSample::default(); n_wheels],
            status: Status::Running,
            simulated_s: 0.0,
            steer_override: None,
            pending_faults,
            health: [MotorHealth::Healthy; multiaxle_core::MAX_WHEELS],
            plant,
        };
        sim.apply_due_faults();
        sim.sample_driver();
        Ok(sim)
    }

    /// Advances one controller period with the built-in driver and controller (nothing once
    /// the run has ended).
    pub fn step(&mut self) -> &Status {
        if self.status == Status::Running {
            self.steer_override = None;
            self.sample_controller();
            self.run_period();
        }
        &self.status
    }

    /// Advances one controller period with the steering and/or the wheel torques supplied by
    /// the caller ("bring your own controller"). The built-in controller still runs on the
    /// same measurements, so that the reference channels stay recorded (the `mz_*` channels
    /// are then what it would have applied); its torques are used only where `inputs` has
    /// none. Inputs that are not finite or of the wrong size
    /// are refused before anything advances.
    pub fn step_with(&mut self, inputs: &ExternalInputs) -> Result<&Status, InputError> {
        if let Status::Ended(o) = &self.status {
            return Err(InputError::Ended(o.clone()));
        }
        check_external(inputs, self.inputs.wheel_torque_nm.len())?;
        self.steer_override = inputs.steer_rad;
        self.sample_controller();
        if let Some(t) = inputs.torques_nm {
            self.torques.torque_nm[..t.len()].copy_from_slice(t);
        }
        self.run_period();
        Ok(&self.status)
    }

    /// Steps whole controller periods until scenario time `t_s` \[s\] is reached or the run
    /// ends (a communication point of a co-simulation): it stops at the first period boundary
    /// at or after `t_s`, which [`Simulation::time_s`] then gives.
    pub fn advance_to(&mut self, t_s: f64) -> &Status {
        while self.status == Status::Running && self.time_s() < t_s - 0.5 * self.rates.dt {
            self.step();
        }
        &self.status
    }

    /// Where the run stands.
    pub fn status(&self) -> &Status {
        &self.status
    }

    /// Scenario time of the current instant \[s\].
    pub fn time_s(&self) -> f64 {
        self.tick as f64 * self.rates.dt
    }

    /// The controller period: the time one [`Simulation::step`] advances \[s\].
    pub fn period_s(&self) -> f64 {
        self.rates.controller as f64 * self.rates.dt
    }

    /// Number of wheels.
    pub fn wheel_count(&self) -> usize {
        self.inputs.wheel_torque_nm.len()
    }

    /// What the controller measures at the current instant: the plant's outputs, the
    /// delivered first-axle angle and the driver's drive-force demand.
    pub fn measurements(&self) -> Measurements {
        // The ECU measures the angle the actuator has delivered, not the driver's command
        // (SPEC §7): the feed-forward and the reference model must not run ahead of the
        // wheels by the actuator's lag.
        let mut m = measurements(
            self.plant.outputs(),
            self.plant.state().steer_rad,
            self.driver_out.drive_force_n,
        );
        for (w, h) in m.wheels.iter_mut().zip(&self.health) {
            w.motor = *h;
        }
        m
    }

    /// What the controller is told of each wheel's motor (1L, 1R, 2L, …): healthy unless a
    /// detected fault of the scenario has happened.
    pub fn motor_health(&self) -> &[MotorHealth] {
        &self.health[..self.wheel_count()]
    }

    /// The signals of the current instant (the controller's as of its last sample).
    pub fn signals(&self) -> Signals<'_> {
        signals_of(
            self.time_s(),
            &self.plant,
            self.steer_command(),
            self.control,
            &self.driver_out,
        )
    }

    /// The wheel torques commanded for the last period \[N·m\].
    pub fn torques_nm(&self) -> &[f64] {
        self.torques.as_slice()
    }

    /// The plant (read-only): its full outputs and state.
    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    /// The recorder, with what it has kept so far.
    pub fn recorder(&self) -> &R {
        &self.recorder
    }

    /// The metric samples taken so far (every controller period), from which
    /// [`Simulation::finish`] computes the summary.
    pub fn metric_samples(&self) -> &MetricSamples {
        &self.metrics
    }

    /// Which drive controls the wheels.
    pub fn controller_kind(&self) -> ControllerKind {
        self.kind
    }

    /// Ends the run and computes its summary and tire wear. A run that has not ended is
    /// stopped where it stands: the current instant is recorded (with the built-in
    /// controller's sample there) and the outcome is [`Outcome::Stopped`].
    pub fn finish(mut self) -> RunResult<R> {
        let outcome = match &self.status {
            Status::Ended(o) => o.clone(),
            Status::Running => {
                // The instant reached is recorded as `run()` records it: after the
                // controller's sample there (the simulation rests at a controller tick).
                self.sample_controller();
                self.record_and_check();
                match &self.status {
                    Status::Ended(o) => o.clone(),
                    Status::Running => Outcome::Stopped {
                        time_s: self.time_s(),
                    },
                }
            }
        };
        let wear = self.wear.reports(&WearParams::belted(self.rated_load_n));
        let summary = summarize(
            &self.scenario,
            &self.vehicle_name,
            self.kind,
            &self.params,
            outcome,
            self.simulated_s,
            &self.metrics,
            &wear,
            &self.driver,
        );
        RunResult {
            summary,
            timeseries: self.recorder,
            wear,
            metric_samples: self.metrics,
        }
    }

    /// Fraction of the scenario's duration simulated (0 to 1).
    pub fn progress(&self) -> f64 {
        self.tick as f64 / self.rates.steps.max(1) as f64
    }

    fn observe(&mut self, m: &Measurements) {
        if let Some(obs) = self.observer.as_mut() {
            // The M-drive applies no yaw moment; its observer only needs the reference, which
            // `step_reference` gives bit-identical to a full E-drive step at a fraction of
            // the cost.
            let up = obs.step_reference(m);
            self.control = ControlSignals {
                beta_ref_rad: up.beta_d_rad,
                yaw_rate_ref_radps: up.r_d_rad_s,
                mz_nm: 0.0,
                mz_ff_nm: 0.0,
                mz_fb_nm: 0.0,
                weight_a: up.feed_forward.weight_a,
            };
            return;
        }
        if let Some(r) = self.drive.last_step() {
            let edrive = self.kind == ControllerKind::Edrive;
            let only_edrive = |x: f64| if edrive { x } else { 0.0 };
            self.control = ControlSignals {
                beta_ref_rad: r.upper.beta_d_rad,
                yaw_rate_ref_radps: r.upper.r_d_rad_s,
                mz_nm: only_edrive(r.m_z_nm),
                mz_ff_nm: only_edrive(r.m_ff_nm()),
                mz_fb_nm: only_edrive(r.m_fb_nm()),
                weight_a: r.weight_a(),
            };
        }
    }

    /// The built-in controller's sample on the current measurements.
    fn sample_controller(&mut self) {
        let m = self.measurements();
        self.torques = self.drive.step(&m);
        self.observe(&m);
    }

    /// The first-axle command to the steering actuator this period \[rad\].
    fn steer_command(&self) -> f64 {
        self.steer_override
            .unwrap_or(self.driver_out.road_wheel_rad)
    }

    /// Records and checks the current tick, steps the plant, then does the same for the
    /// ticks up to the next controller sample, where it stops with the driver sampled. The
    /// last tick of the scenario is handled in full (controller sample if due, record,
    /// check), so that the run has ended when the period that reaches it returns.
    fn run_period(&mut self) {
        loop {
            if !self.record_and_check() {
                return;
            }
            if self.tick >= self.rates.steps {
                self.status = Status::Ended(Outcome::Completed);
                return;
            }
            if !self.advance_plant() {
                return;
            }
            self.tick += 1;
            self.apply_due_faults();
            self.sample_driver();
            let sample_due = self.tick % self.rates.controller == 0;
            if self.tick == self.rates.steps {
                // The final instant belongs to no period: it shows the driver's own command
                // and the controller's sample there (for the record), and `torques_nm()`
                // keeps the torques applied in the period that reached it.
                self.steer_override = None;
                if sample_due {
                    let m = self.measurements();
                    self.drive.step(&m);
                    self.observe(&m);
                }
                continue;
            }
            if sample_due {
                return;
            }
        }
    }

    /// Applies the faults due at the current tick: to the plant always, and to what the
    /// controller is told when the event is detected.
    fn apply_due_faults(&mut self) {
        let now = self.time_s() + 0.5 * self.rates.dt;
        while let Some(e) = self
            .pending_faults
            .first()
            .copied()
            .filter(|e| e.at_s < now)
        {
            self.pending_faults.remove(0);
            let fault = match e.kind {
                FaultKind::ZeroTorque => MotorFault::Failed,
                FaultKind::Stuck => MotorFault::Stuck,
                FaultKind::Derated { fraction } => MotorFault::Derated { fraction },
            };
            // The wheel index and fraction were checked when the simulation was built.
            let applied = self.plant.set_motor_fault(e.wheel, Some(fault));
            if let (true, Ok(c)) = (e.detected, applied) {
                self.health[e.wheel] = match c {
                    MotorCondition::Healthy => MotorHealth::Healthy,
                    MotorCondition::Failed => MotorHealth::Failed,
                    MotorCondition::Stuck { torque_nm } => MotorHealth::Stuck { torque_nm },
                    MotorCondition::Derated { fraction } => MotorHealth::Derated { fraction },
                };
            }
        }
    }

    fn sample_driver(&mut self) {
        if self.tick % self.rates.driver != 0 {
            return;
        }
        let b = &self.plant.outputs().body;
        self.driver_out = self.driver.step(
            self.rates.dt * self.rates.driver as f64,
            &DriverInputs {
                t_s: self.time_s(),
                x_m: b.cg_position_m[0],
                y_m: b.cg_position_m[1],
                psi_rad: b.yaw_rad,
                u_mps: b.u_mps,
                yaw_rate_radps: b.r_radps,
                v_mps: b.v_mps,
            },
        );
    }

    /// Records the current tick where due (to the recorder every output interval, to the
    /// metric samples every controller period) and checks its state; `false` if the run
    /// ended.
    fn record_and_check(&mut self) -> bool {
        let t = self.time_s();
        let output_due = self.tick % self.rates.output == 0;
        let metric_due = self.tick % self.rates.controller == 0;
        if output_due || metric_due {
            let s = signals_of(
                t,
                &self.plant,
                self.steer_command(),
                self.control,
                &self.driver_out,
            );
            if output_due {
                self.recorder.record(&s);
            }
            if metric_due {
                self.metrics.record(&s);
            }
        }
        self.simulated_s = t;
        match self.failure(t) {
            Some(outcome) => {
                self.status = Status::Ended(outcome);
                false
            }
            None => true,
        }
    }

    fn failure(&self, t: f64) -> Option<Outcome> {
        let b = &self.plant.outputs().body;
        let lateral_error = self.driver_out.lateral_error_m;
        let failed = |kind, reason| {
            Some(Outcome::Failed {
                kind,
                time_s: t,
                reason,
            })
        };
        // A state that is non-finite or beyond anything a vehicle does is a numerical
        // failure, checked before the spin test so that a blow-up is never reported as a spin.
        if let Some(reason) = implausible_state(b, lateral_error) {
            return failed(FailureKind::NonFinite, reason);
        }
        // The sideslip first: the planar speed (a `hypot` per tick) only matters in a spin.
        if b.beta_rad.abs() > SPIN_SIDESLIP_RAD && judges_sideslip(b.u_mps, b.v_mps) {
            let reason = format!("the vehicle spun: |β| = {:.2} rad", b.beta_rad.abs());
            return failed(FailureKind::Spin, reason);
        }
        // Only a path-following run has a course to leave; an open-loop step steer turns away
        // from its start line by design.
        if self.follows_path && lateral_error.abs() > COURSE_LIMIT_M {
            let reason = format!("the vehicle left the course: {lateral_error:.1} m from the path");
            return failed(FailureKind::LeftCourse, reason);
        }
        None
    }

    /// Steps the plant with the held inputs and feeds the wear integrals; `false` if the
    /// plant refused (a non-finite state).
    fn advance_plant(&mut self) -> bool {
        let n = self.inputs.wheel_torque_nm.len();
        self.inputs.steer_rad = self.steer_command();
        self.inputs
            .wheel_torque_nm
            .copy_from_slice(&self.torques.torque_nm[..n]);
        if let Err(e) = self.plant.step(&self.inputs) {
            self.status = Status::Ended(Outcome::Failed {
                kind: FailureKind::NonFinite,
                time_s: self.plant.time_s() - self.t0,
                reason: e.to_string(),
            });
            return false;
        }
        for (s, w) in self
            .wear_samples
            .iter_mut()
            .zip(&self.plant.outputs().wheels)
        {
            *s = WearSample {
                fx_n: w.fx_n,
                fy_n: w.fy_n,
                vsx_mps: w.slip_velocity_x_mps,
                vsy_mps: w.slip_velocity_y_mps,
                fz_n: w.fz_n,
                kappa: w.kappa,
                alpha_rad: w.alpha_rad,
                vx_mps: w.vx_mps,
            };
        }
        self.wear.add(self.rates.dt, &self.wear_samples);
        true
    }
}

/// The signals of the instant at scenario time `t` \[s\], borrowed from the parts of a
/// simulation (so that its recorder can be borrowed mutably beside them).
fn signals_of<'a>(
    t: f64,
    plant: &'a Plant,
    steer_command_rad: f64,
    control: ControlSignals,
    driver_out: &DriverOutput,
) -> Signals<'a> {
    let o = plant.outputs();
    Signals {
        t_s: t,
        body: &o.body,
        wheels: &o.wheels,
        delta1_command_rad: steer_command_rad,
        delta1_delivered_rad: plant.state().steer_rad,
        control,
        lateral_error_m: driver_out.lateral_error_m,
        drive_force_demand_n: driver_out.drive_force_n,
    }
}

fn check_external(inputs: &ExternalInputs, wheels: usize) -> Result<(), InputError> {
    if let Some(s) = inputs.steer_rad {
        if !s.is_finite() {
            return Err(InputError::SteerNotFinite(s));
        }
    }
    if let Some(t) = inputs.torques_nm {
        if t.len() != wheels {
            return Err(InputError::TorqueCount {
                given: t.len(),
                wheels,
            });
        }
        if let Some((wheel, &value)) = t.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(InputError::TorqueNotFinite { wheel, value });
        }
    }
    Ok(())
}

fn measurements(o: &PlantOutputs, delta1: f64, demand: f64) -> Measurements {
    let mut m = Measurements::new(o.wheels.len());
    m.speed_mps = o.body.u_mps;
    m.sideslip_rad = o.body.beta_rad;
    m.yaw_rate_rad_s = o.body.r_radps;
    m.steer_rad = delta1;
    m.drive_force_demand_n = demand;
    for (w, pw) in m.wheels.iter_mut().zip(&o.wheels) {
        w.steer_rad = pw.steer_rad;
        w.normal_load_n = pw.fz_n;
        w.lateral_force_n = pw.fy_n;
        w.spin_rad_s = pw.omega_radps;
        w.road_mu = pw.mu;
    }
    m
}

/// The drive controller, and for the M-drive the E-drive that observes the reference model.
fn drive_controllers(
    params: &ControllerParams,
    kind: ControllerKind,
) -> Result<(DriveController, Option<Controller>), RunError> {
    let edrive = Controller::new(params).map_err(AssembleError::Controller)?;
    Ok(match kind {
        ControllerKind::Edrive => (DriveController::EDrive(edrive), None),
        ControllerKind::Mdrive => (
            DriveController::MDrive(MDrive::new(params).map_err(AssembleError::Controller)?),
            Some(edrive),
        ),
    })
}

/// The scenario's faults in time order (file order among equal times), each naming a wheel
/// the vehicle has.
fn check_faults(scenario: &Scenario, wheels: usize) -> Result<Vec<FaultEvent>, RunError> {
    for (i, e) in scenario.faults.iter().enumerate() {
        if e.wheel >= wheels {
            return Err(FaultError::NoSuchWheel {
                file: scenario.file.clone(),
                index: i,
                wheel: e.wheel,
                wheels,
            }
            .into());
        }
    }
    let mut faults = scenario.faults.clone();
    faults.sort_by(|a, b| a.at_s.total_cmp(&b.at_s));
    Ok(faults)
}

/// Sizes are bounded before any work (issue 17): the scenario reader enforces these for
/// files, this guards scenarios built or edited in code.
fn check_sizes(scenario: &Scenario) -> Result<(), RunError> {
    let duration = scenario.duration_s;
    if !(duration.is_finite() && duration > 0.0 && duration <= multiaxle_scenario::MAX_DURATION_S) {
        return Err(LimitError::Duration {
            scenario: scenario.name.clone(),
            duration_s: duration,
            max_s: multiaxle_scenario::MAX_DURATION_S,
        }
        .into());
    }
    let interval = scenario.output_interval_s;
    if !(interval > 0.0 && duration / interval <= multiaxle_scenario::MAX_OUTPUT_ROWS as f64) {
        return Err(LimitError::OutputRows {
            scenario: scenario.name.clone(),
            interval_s: interval,
            max_rows: multiaxle_scenario::MAX_OUTPUT_ROWS,
        }
        .into());
    }
    Ok(())
}

/// The plant's parameters, with the step override checked against the vehicle's fastest mode.
fn plant_params(vehicle: &Vehicle, options: &RunOptions) -> Result<PlantParams, RunError> {
    let mut params = PlantParams::from_vehicle(vehicle);
    if let Some(h) = options.plant_step_s {
        if !(h.is_finite() && h >= MIN_PLANT_STEP_S) {
            return Err(PlantStepError::TooSmall { step_s: h }.into());
        }
        params.integration.step_s = h;
    }
    let h = params.integration.step_s;
    let fastest = vehicle.fastest_mode();
    let ratio = fastest.rate_per_s * h;
    if ratio.is_nan() || ratio > multiaxle_vehicle::MAX_RATE_TIMES_STEP {
        return Err(PlantStepError::TooCoarse {
            step_s: h,
            vehicle: vehicle.name().to_string(),
            mode: fastest.mode,
            rate_per_s: fastest.rate_per_s,
            rate_times_step: ratio,
        }
        .into());
    }
    Ok(params)
}

/// The tick periods; the plant step must divide the driver's and the controller's periods.
fn rates(scenario: &Scenario, params: &ControllerParams, dt: f64) -> Result<Rates, RunError> {
    let controller = ((params.sample_time_s / dt).round() as usize).max(1);
    let driver = ((DRIVER_SAMPLE_S / dt).round() as usize).max(1);
    for (what, period) in [
        ("controller sample time", params.sample_time_s),
        ("driver sample time", DRIVER_SAMPLE_S),
    ] {
        if !multiaxle_plant::step_divides(dt, period) {
            return Err(PlantStepError::NotADivisor {
                step_s: dt,
                what,
                period_s: period,
            }
            .into());
        }
    }
    Ok(Rates {
        dt,
        controller,
        driver,
        output: ((scenario.output_interval_s / dt).round() as usize).max(1),
        steps: (scenario.duration_s / dt).round() as usize,
    })
}

/// The scenario's driver, with its model of the vehicle, and the speed-trace override.
fn build_driver(
    scenario: &Scenario,
    vehicle: &Vehicle,
    drive: &DriveController,
    options: &RunOptions,
    dt: f64,
) -> Result<Driver, RunError> {
    let yaw_feedforward = match drive {
        DriveController::EDrive(c) => {
            Some(yaw_feedforward(c).ok_or(DriverSetupError::FeedForward)?)
        }
        DriveController::MDrive(_) => None,
    };
    let u0 = scenario.initial_speed_mps;
    let lin = vehicle.linear();
    let angle_at_0_3g = lin
        .state_space(u0.max(1.0))
        .and_then(|ss| {
            angle_for_lateral_accel_rad(
                0.3 * vehicle.spec.gravity_mps2,
                u0.max(1.0),
                ss.yaw_gain(0.0),
            )
        })
        .map(f64::abs);
    let ctx = DriverContext {
        linear: lin,
        steering_lag_s: vehicle.spec.steering.actuator_time_constant_s,
        mass_kg: vehicle.total_mass_kg,
        wheelbase_m: vehicle.wheelbase_to_reference_m(),
        max_road_wheel_rad: vehicle.spec.steering.max_angle_deg.to_radians(),
        min_step_s: dt,
        angle_at_0_3g_rad: angle_at_0_3g,
        yaw_feedforward,
    };
    let mut driver = scenario
        .build_driver_sharing(&ctx, options.design_cache.clone())
        .map_err(DriverSetupError::Scenario)?;
    if let Some(trace) = &options.speed_trace {
        let table = TimeTable::new(trace).map_err(DriverSetupError::SpeedTrace)?;
        let mode = SpeedMode::Trace {
            speed: table,
            feedforward_mass_kg: Some(vehicle.total_mass_kg),
        };
        driver.speed = SpeedController::new(mode, SpeedParams::for_mass(vehicle.total_mass_kg))
            .map_err(DriverSetupError::SpeedController)?;
    }
    Ok(driver)
}

/// The drive force that holds speed `u0` \[m/s\] against drag and rolling resistance \[N\]: the
/// run starts with it, so the paper's "pedal held" procedure does not start from a standstill
/// pedal.
fn holding_force_n(vehicle: &Vehicle, u0: f64) -> f64 {
    let drag = 0.5 * vehicle.spec.aero.air_density_kg_m3 * vehicle.spec.aero.drag_area_m2 * u0 * u0;
    let rolling: f64 = (0..vehicle.axles.len())
        .map(|i| {
            2.0 * vehicle.tire(i).properties().rolling_resistance
                * vehicle.axles[i].static_wheel_load_n
        })
        .sum();
    drag + rolling
}

/// The E-drive's feed-forward yaw moment per unit first-axle angle against speed, as the
/// controller applies it (G_ff of eqs. (9), (12), (13), faded to zero at standstill like
/// M_z), up to the driver's highest design speed: what a driver whose model is the
/// controller's reference model expects it to add. `None` if a gain is not finite.
fn yaw_feedforward(c: &Controller) -> Option<YawFeedForward> {
    let u_min = c.upper().params().min_speed_mps;
    YawFeedForward::sample(MAX_DESIGN_SPEED_MPS, MAX_FEEDFORWARD_POINTS, |u| {
        let fade = (u / u_min).clamp(0.0, 1.0);
        c.gains_at(u.max(u_min))
            .map_or(f64::NAN, |g| fade * g.feed_forward.g_ff)
    })
}

//! What a run keeps of its instants: a [`Recorder`] is handed the [`Signals`] of every
//! recorded instant (every `output_interval_s`), and [`MetricSamples`] are the quantities the
//! summary is computed from, sampled at every controller period whatever the output interval.
//!
//! The time series ([`TimeSeries`], rows in the column order of
//! [`crate::signals::CHANNELS`]) is one recorder; `()` records nothing, for runs that need
//! only the summary (sweeps, the speed benchmark). A recorder is a type parameter of
//! [`crate::Simulation`], so the per-tick call is static, not through a `dyn` pointer.

use crate::run::TimeSeries;
use crate::signals::{columns, Signals};

/// Receives the signals of each recorded instant of a run, in time order.
pub trait Recorder {
    /// Called once when the simulation is built, before the first instant, with the number of
    /// wheels and an upper bound on the number of instants to come (a capacity hint).
    fn begin(&mut self, wheels: usize, instants: usize) {
        let _ = (wheels, instants);
    }

    /// Called with the signals of one recorded instant.
    fn record(&mut self, signals: &Signals);
}

/// Records nothing: a run whose caller needs only the summary and the wear.
impl Recorder for () {
    fn record(&mut self, _: &Signals) {}
}

impl<R: Recorder + ?Sized> Recorder for &mut R {
    fn begin(&mut self, wheels: usize, instants: usize) {
        (**self).begin(wheels, instants);
    }

    fn record(&mut self, signals: &Signals) {
        (**self).record(signals);
    }
}

impl<R: Recorder + ?Sized> Recorder for Box<R> {
    fn begin(&mut self, wheels: usize, instants: usize) {
        (**self).begin(wheels, instants);
    }

    fn record(&mut self, signals: &Signals) {
        (**self).record(signals);
    }
}

/// The time series: one row per recorded instant, in the column order of
/// [`crate::signals::columns`].
impl Recorder for TimeSeries {
    fn begin(&mut self, wheels: usize, instants: usize) {
        self.columns = columns(wheels);
        self.rows.reserve(instants);
    }

    fn record(&mut self, signals: &Signals) {
        let mut row = Vec::with_capacity(self.columns.len());
        signals.write_row(&mut row);
        self.rows.push(row);
    }
}

/// The quantities the summary of a run is computed from, one entry per sample: every
/// controller period from scenario time 0 (the controller's sample time, 10 ms by default),
/// independent of the output interval, so that the metrics of a run do not depend on how
/// densely its time series is written. With the output interval equal to the controller
/// period the samples are exactly the recorded rows, and the summary is the one computed from
/// the time series.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MetricSamples {
    /// Scenario time \[s\].
    pub t_s: Vec<f64>,
    /// Centre-of-mass position x, earth-fixed (ISO 8855) \[m\].
    pub x_m: Vec<f64>,
    /// Centre-of-mass position y, earth-fixed \[m\].
    pub y_m: Vec<f64>,
    /// Yaw angle ψ \[rad\].
    pub psi_rad: Vec<f64>,
    /// Longitudinal speed u \[m/s\].
    pub u_mps: Vec<f64>,
    /// Lateral speed v \[m/s\].
    pub v_mps: Vec<f64>,
    /// Yaw rate r \[rad/s\].
    pub yaw_rate_radps: Vec<f64>,
    /// Reference yaw rate r_d \[rad/s\].
    pub yaw_rate_ref_radps: Vec<f64>,
    /// Sideslip β \[rad\].
    pub beta_rad: Vec<f64>,
    /// Reference sideslip β_d \[rad\].
    pub beta_ref_rad: Vec<f64>,
    /// Lateral acceleration a_y \[m/s²\].
    pub ay_mps2: Vec<f64>,
    /// Lateral distance from the reference path \[m\] (0 without a path).
    pub lateral_error_m: Vec<f64>,
    /// First-axle road-wheel angle commanded δ₁ \[rad\].
    pub delta1_rad: Vec<f64>,
}

impl MetricSamples {
    /// The (t \[s\], u \[m/s\]) trace of the samples.
    pub fn speed_trace(&self) -> Vec<(f64, f64)> {
        self.t_s
            .iter()
            .copied()
            .zip(self.u_mps.iter().copied())
            .collect()
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }
}

/// The samples of the summary; each is read as the time-series channel of the same name reads
/// it, so that the two agree bit for bit.
impl Recorder for MetricSamples {
    fn begin(&mut self, _: usize, instants: usize) {
        for v in self.columns_mut() {
            v.reserve(instants);
        }
    }

    fn record(&mut self, s: &Signals) {
        let values = [
            s.t_s,
            s.body.cg_position_m[0],
            s.body.cg_position_m[1],
            s.body.yaw_rad,
            s.body.u_mps,
            s.body.v_mps,
            s.body.r_radps,
            s.control.yaw_rate_ref_radps,
            s.body.beta_rad,
            s.control.beta_ref_rad,
            s.body.ay_mps2,
            s.lateral_error_m,
            s.delta1_command_rad,
        ];
        for (v, x) in self.columns_mut().into_iter().zip(values) {
            v.push(x);
        }
    }
}

impl MetricSamples {
    /// The vectors, in the order [`Recorder::record`] fills them.
    fn columns_mut(&mut self) -> [&mut Vec<f64>; 13] {
        [
            &mut self.t_s,
            &mut self.x_m,
            &mut self.y_m,
            &mut self.psi_rad,
            &mut self.u_mps,
            &mut self.v_mps,
            &mut self.yaw_rate_radps,
            &mut self.yaw_rate_ref_radps,
            &mut self.beta_rad,
            &mut self.beta_ref_rad,
            &mut self.ay_mps2,
            &mut self.lateral_error_m,
            &mut self.delta1_rad,
        ]
    }
}

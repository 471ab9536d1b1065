//! Response metrics computed from recorded time series: ISO 7401 step-steer metrics,
//! FMVSS 126 yaw-rate ratios and max / RMS of error series. Pure functions on slices.

/// Why a metric cannot be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum MetricsError {
    /// Series of different lengths.
    #[error("the series have different lengths ({0} and {1})")]
    LengthMismatch(usize, usize),
    /// Too few samples.
    #[error("at least {0} samples are needed")]
    TooShort(usize),
    /// Time does not increase strictly or is not finite.
    #[error("time must increase strictly and be finite (sample {0})")]
    BadTime(usize),
    /// No samples in the steady-state window.
    #[error("no samples at or after t = {0} s for the steady state")]
    NoSteadyWindow(f64),
    /// The steady input or response is zero or not finite: no step to measure.
    #[error("the steady {0} is zero or not finite")]
    NoStep(&'static str),
    /// The response never reaches the level asked.
    #[error("the response never reaches {0} % of its steady value")]
    NeverReaches(f64),
    /// The steering never changes sign, or no yaw-rate peak follows it.
    #[error("{0}")]
    NoPeak(&'static str),
    /// A time asked for lies outside the series.
    #[error("t = {0} s lies outside the recorded series")]
    OutsideSeries(f64),
}

fn check_series(t: &[f64], others: &[&[f64]], min: usize) -> Result<(), MetricsError> {
    for o in others {
        if o.len() != t.len() {
            return Err(MetricsError::LengthMismatch(t.len(), o.len()));
        }
    }
    if t.len() < min {
        return Err(MetricsError::TooShort(min));
    }
    for (i, w) in t.windows(2).enumerate() {
        if !(w[0].is_finite() && w[1].is_finite() && w[1] > w[0]) {
            return Err(MetricsError::BadTime(i + 1));
        }
    }
    Ok(())
}

/// Linear interpolation of series `y` at time `tq` (must lie within `t`).
pub fn interpolate(t: &[f64], y: &[f64], tq: f64) -> Result<f64, MetricsError> {
    let n = t.len().min(y.len());
    if n == 0 || !(tq >= t[0] && tq <= t[n - 1]) {
        return Err(MetricsError::OutsideSeries(tq));
    }
    let i = t[..n].partition_point(|&x| x <= tq);
    if i >= n {
        return Ok(y[n - 1]);
    }
    let (t0, t1) = (t[i - 1], t[i]);
    Ok(y[i - 1] + (y[i] - y[i - 1]) * (tq - t0) / (t1 - t0))
}

/// First time at which `level` is reached by `y` (scanning from sample `from`), linearly
/// interpolated between the samples that straddle it.
fn first_crossing(t: &[f64], y: &[f64], level: f64, from: usize) -> Option<f64> {
    if from >= t.len() {
        return None;
    }
    if y[from] >= level {
        return Some(t[from]);
    }
    for k in from + 1..t.len() {
        if y[k] >= level {
            let w = (level - y[k - 1]) / (y[k] - y[k - 1]);
            return Some(t[k - 1] + w * (t[k] - t[k - 1]));
        }
    }
    None
}

/// ISO 7401 step-steer response metrics.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepMetrics {
    /// Time at which the input reached 50 % of its steady value: the time origin \[s\].
    pub t50_s: f64,
    /// Steady input (mean over the steady window) \[input unit\].
    pub steady_input: f64,
    /// Steady response (mean over the steady window) \[response unit\].
    pub steady_response: f64,
    /// Steady gain: steady response / steady input \[response unit per input unit\].
    pub steady_gain: f64,
    /// Response time: from t50 to the first time the response reaches 90 % of its steady
    /// value \[s\].
    pub response_time_s: f64,
    /// Peak response time: from t50 to the response peak \[s\]; `None` when the largest
    /// response lies in the steady window (no overshoot peak: an overdamped response).
    pub peak_response_time_s: Option<f64>,
    /// The largest response after t50, signed like the steady response \[response unit\].
    pub peak_response: f64,
    /// Overshoot (peak − steady) / steady × 100 \[%\], ≥ 0.
    pub overshoot_pct: f64,
}

/// ISO 7401 step metrics of `response` (e.g. yaw rate) to `input` (e.g. δ₁ or the
/// steering-wheel angle), both sampled at times `t` \[s\]. The steady state is the mean over
/// samples with t ≥ `steady_from_s`. Works for steps of either sign (both are normalised
/// by the sign of their steady values).
pub fn iso7401_step(
    t: &[f64],
    input: &[f64],
    response: &[f64],
    steady_from_s: f64,
) -> Result<StepMetrics, MetricsError> {
    check_series(t, &[input, response], 3)?;
    let start = t.partition_point(|&x| x < steady_from_s);
    if start >= t.len() {
        return Err(MetricsError::NoSteadyWindow(steady_from_s));
    }
    let mean = |y: &[f64]| y[start..].iter().sum::<f64>() / (t.len() - start) as f64;
    let (u_ss, y_ss) = (mean(input), mean(response));
    if !(u_ss.is_finite() && u_ss != 0.0) {
        return Err(MetricsError::NoStep("input"));
    }
    if !(y_ss.is_finite() && y_ss != 0.0) {
        return Err(MetricsError::NoStep("response"));
    }
    // Normalised series: 1 at the steady state.
    let un: Vec<f64> = input.iter().map(|v| v / u_ss).collect();
    let yn: Vec<f64> = response.iter().map(|v| v / y_ss).collect();
    let t50 = first_crossing(t, &un, 0.5, 0).ok_or(MetricsError::NeverReaches(50.0))?;
    let k50 = t.partition_point(|&x| x < t50);
    let t90 = first_crossing(t, &yn, 0.9, 0).ok_or(MetricsError::NeverReaches(90.0))?;
    let (mut kmax, mut ymax) = (k50.min(t.len() - 1), f64::NEG_INFINITY);
    for (k, &v) in yn.iter().enumerate().skip(k50) {
        if v > ymax {
            ymax = v;
            kmax = k;
        }
    }
    let peak_time = (kmax < start).then(|| t[kmax] - t50);
    Ok(StepMetrics {
        t50_s: t50,
        steady_input: u_ss,
        steady_response: y_ss,
        steady_gain: y_ss / u_ss,
        response_time_s: t90 - t50,
        peak_response_time_s: peak_time,
        peak_response: ymax * y_ss,
        overshoot_pct: ((ymax - 1.0) * 100.0).max(0.0),
    })
}

/// FMVSS 126 yaw-rate ratios of a sine-with-dwell run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct YawRatios {
    /// Time the steering changed sign between its first and second peaks \[s\].
    pub sign_change_s: f64,
    /// First local peak of the yaw rate after that sign change \[rad/s\] (signed).
    pub peak_yaw_rate_radps: f64,
    /// Time of that peak \[s\].
    pub peak_time_s: f64,
    /// Yaw rate 1.0 s after completion of steer / peak \[–\] (the rule: ≤ 0.35).
    pub ratio_at_1_00_s: f64,
    /// Yaw rate 1.75 s after completion of steer / peak \[–\] (the rule: ≤ 0.20).
    pub ratio_at_1_75_s: f64,
}

/// FMVSS 126 (S5.2) yaw-rate ratios from the steering series `steer` and `yaw_rate`
/// \[rad/s\] at times `t` \[s\], with the completion of steer at `completion_s` \[s\]. The peak is
/// the first local peak of the yaw rate in the direction of the second (dwell) lobe after
/// the steering changes sign; the ratios are the yaw rate at completion + 1.0 s and + 1.75 s
/// divided by it (positive while the vehicle still yaws the peak's way).
pub fn fmvss126_yaw_ratios(
    t: &[f64],
    steer: &[f64],
    yaw_rate: &[f64],
    completion_s: f64,
) -> Result<YawRatios, MetricsError> {
    check_series(t, &[steer, yaw_rate], 3)?;
    let big = steer.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    if !(big > 0.0 && big.is_finite()) {
        return Err(MetricsError::NoPeak("the steering is zero"));
    }
    // First lobe: the first sample clearly away from zero.
    let k1 = steer
        .iter()
        .position(|v| v.abs() > 1e-3 * big)
        .ok_or(MetricsError::NoPeak("the steering is zero"))?;
    let s1 = steer[k1].signum();
    let ksc = (k1..steer.len())
        .find(|&k| steer[k] * s1 < 0.0)
        .ok_or(MetricsError::NoPeak("the steering never changes sign"))?;
    let w = steer[ksc - 1] / (steer[ksc - 1] - steer[ksc]);
    let t_sc = t[ksc - 1] + w * (t[ksc] - t[ksc - 1]);
    let s2 = -s1;
    let mut peak = None;
    for k in ksc..yaw_rate.len().saturating_sub(1) {
        let v = s2 * yaw_rate[k];
        if v > 0.0 && v >= s2 * yaw_rate[k - 1] && v > s2 * yaw_rate[k + 1] {
            peak = Some(k);
            break;
        }
    }
    // No local peak (e.g. a spin that keeps growing): the largest value of that sign.
    let kp = match peak {
        Some(k) => k,
        None => {
            let (k, v) = (ksc..yaw_rate.len()).map(|k| (k, s2 * yaw_rate[k])).fold(
                (ksc, f64::NEG_INFINITY),
                |a, b| if b.1 > a.1 { b } else { a },
            );
            if v.is_nan() || v <= 0.0 {
                return Err(MetricsError::NoPeak(
                    "no yaw-rate peak after the steering changes sign",
                ));
            }
            k
        }
    };
    let rp = yaw_rate[kp];
    let r1 = interpolate(t, yaw_rate, completion_s + 1.0)?;
    let r175 = interpolate(t, yaw_rate, completion_s + 1.75)?;
    Ok(YawRatios {
        sign_change_s: t_sc,
        peak_yaw_rate_radps: rp,
        peak_time_s: t[kp],
        ratio_at_1_00_s: r1 / rp,
        ratio_at_1_75_s: r175 / rp,
    })
}

/// Largest |x| of a series (0 for an empty one; NaN if any sample is NaN, so a failed run
/// cannot look clean).
pub fn max_abs(x: &[f64]) -> f64 {
    x.iter().fold(0.0f64, |m, &v| {
        if v.is_nan() || m.is_nan() {
            f64::NAN
        } else {
            m.max(v.abs())
        }
    })
}

/// Root mean square of equally spaced samples (0 for an empty series).
pub fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        return 0.0;
    }
    (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
}

/// Root mean square over time of samples `x` at times `t` (trapezoid rule), for unequal
/// spacing.
pub fn rms_over_time(t: &[f64], x: &[f64]) -> Result<f64, MetricsError> {
    check_series(t, &[x], 2)?;
    let mut acc = 0.0;
    for k in 1..t.len() {
        acc += 0.5 * (x[k] * x[k] + x[k - 1] * x[k - 1]) * (t[k] - t[k - 1]);
    }
    Ok((acc / (t[t.len() - 1] - t[0])).sqrt())
}

/// Max |e| and RMS of an error series.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorStats {
    /// Largest |e|.
    pub max_abs: f64,
    /// RMS of e.
    pub rms: f64,
}

/// Error statistics of `actual − reference`, sample by sample (the shorter length wins).
pub fn error_stats(actual: &[f64], reference: &[f64]) -> ErrorStats {
    let e: Vec<f64> = actual.iter().zip(reference).map(|(a, r)| a - r).collect();
    ErrorStats {
        max_abs: max_abs(&e),
        rms: rms(&e),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(dt: f64, n: usize) -> Vec<f64> {
        (0..n).map(|k| k as f64 * dt).collect()
    }

    /// A step input from 0 to 2 between the samples either side of t = 1 s: the 50 %
    /// crossing interpolates to half a step before 1 s.
    fn step_input(t: &[f64]) -> (Vec<f64>, f64) {
        let dt = t[1] - t[0];
        let u = t
            .iter()
            .map(|&x| if x >= 1.0 - 1e-12 { 2.0 } else { 0.0 })
            .collect();
        (u, 1.0 - 0.5 * dt)
    }

    #[test]
    fn first_order_step() {
        let tau = 0.4;
        let t = grid(0.001, 8000);
        let (u, t50) = step_input(&t);
        let y: Vec<f64> = t
            .iter()
            .map(|&x| {
                if x > t50 {
                    -3.0 * (1.0 - (-(x - t50) / tau).exp())
                } else {
                    0.0
                }
            })
            .collect();
        let m = iso7401_step(&t, &u, &y, 6.0).unwrap();
        assert!((m.t50_s - t50).abs() < 1e-12);
        assert!(
            (m.response_time_s - tau * 10f64.ln()).abs() < 1e-4,
            "{}",
            m.response_time_s
        );
        assert!((m.steady_gain + 1.5).abs() < 1e-5);
        assert!(m.overshoot_pct < 0.01);
        assert_eq!(m.peak_response_time_s, None);
    }

    #[test]
    fn second_order_step() {
        let (zeta, wn) = (0.3f64, 4.0f64);
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let s = |tt: f64| {
            1.0 - (-zeta * wn * tt).exp()
                * ((wd * tt).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * tt).sin())
        };
        let t = grid(0.0005, 30000);
        let (u, t50) = step_input(&t);
        let y: Vec<f64> = t
            .iter()
            .map(|&x| if x > t50 { 0.5 * s(x - t50) } else { 0.0 })
            .collect();
        let m = iso7401_step(&t, &u, &y, 10.0).unwrap();
        // Closed forms: peak at π/ω_d, overshoot exp(−πζ/√(1−ζ²)); 90 % by bisection.
        let tp = std::f64::consts::PI / wd;
        let os = (-std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt()).exp() * 100.0;
        let (mut a, mut b) = (0.0, tp);
        for _ in 0..100 {
            let c = 0.5 * (a + b);
            if s(c) < 0.9 {
                a = c
            } else {
                b = c
            }
        }
        assert!(
            (m.response_time_s - a).abs() < 1e-4,
            "{} vs {a}",
            m.response_time_s
        );
        assert!((m.peak_response_time_s.unwrap() - tp).abs() < 1e-3);
        assert!(
            (m.overshoot_pct - os).abs() < 0.01,
            "{} vs {os}",
            m.overshoot_pct
        );
        assert!((m.steady_gain - 0.25).abs() < 1e-6);
    }

    #[test]
    fn yaw_ratios_of_a_known_signal() {
        // Steering: +lobe then −lobe; yaw rate r = −sin over the second lobe then an
        // exponential decay e^{−t/0.5} from the peak value: ratios known in closed form.
        let t = grid(0.001, 8000);
        let steer: Vec<f64> = t
            .iter()
            .map(|&x| {
                if x < 1.0 {
                    (std::f64::consts::PI * x).sin()
                } else if x < 2.0 {
                    -0.5
                } else {
                    0.0
                }
            })
            .collect();
        let yaw: Vec<f64> = t
            .iter()
            .map(|&x| {
                if x < 1.0 {
                    0.0
                } else if x < 1.5 {
                    -(std::f64::consts::PI * (x - 1.0)).sin()
                } else {
                    -(-(x - 1.5) / 0.5).exp()
                }
            })
            .collect();
        let r = fmvss126_yaw_ratios(&t, &steer, &yaw, 2.0).unwrap();
        assert!((r.sign_change_s - 1.0).abs() < 2e-3);
        assert!((r.peak_yaw_rate_radps + 1.0).abs() < 1e-6);
        assert!((r.ratio_at_1_00_s - (-1.5f64 / 0.5).exp()).abs() < 1e-3);
        assert!((r.ratio_at_1_75_s - (-2.25f64 / 0.5).exp()).abs() < 1e-3);
        assert!(fmvss126_yaw_ratios(&t, &steer, &yaw, 7.0).is_err());
    }

    #[test]
    fn error_series_stats() {
        assert_eq!(max_abs(&[1.0, -3.0, 2.0]), 3.0);
        assert!(max_abs(&[1.0, f64::NAN]).is_nan());
        assert!((rms(&[3.0, -3.0, 3.0, -3.0]) - 3.0).abs() < 1e-12);
        let t = grid(0.001, 10001);
        let x: Vec<f64> = t
            .iter()
            .map(|&v| (2.0 * std::f64::consts::PI * v).sin())
            .collect();
        assert!((rms_over_time(&t, &x).unwrap() - 0.5f64.sqrt()).abs() < 1e-6);
        let e = error_stats(&[1.0, 2.0], &[0.0, 4.0]);
        assert_eq!(e.max_abs, 2.0);
        assert!(iso7401_step(&[0.0, 1.0], &[0.0, 1.0], &[0.0, 1.0], 0.5).is_err());
    }
}

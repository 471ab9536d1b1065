//! The paper's claims E1–E6 (SPEC §9) judged against the experiments. Each test below is
//! fixed from the paper's wording before looking at any result (the thresholds are written
//! into each claim's `reason`), and a claim that fails is reported with what was measured.

use serde::Serialize;
use serde_json::{json, Value};

use multiaxle_report::run_outputs::outer_tires;
use multiaxle_sim::run::{Outcome, RunResult};

use crate::experiments::{Experiments, StepCase};

/// One claim of SPEC §9 as measured.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Claim {
    /// E1 … E6.
    pub id: String,
    /// The paper's figure(s).
    pub figure: String,
    /// What the paper states.
    pub paper: String,
    /// The numbers we measured.
    pub measured: Value,
    /// Whether the statement holds for our model.
    pub reproduced: bool,
    /// Why (the test applied, and what we saw).
    pub reason: String,
}

/// "E ≈ M": outer-tire friction work within ±10 % (Fig. 12a, 20 km/h μ 0.8).
pub const ABOUT_EQUAL: f64 = 0.10;
/// "E slightly above M": E/M in (1, 1.25] (Fig. 12b, 20 km/h μ 0.4).
pub const SLIGHTLY_ABOVE_MAX: f64 = 1.25;
/// "E well (much) below M": E/M ≤ 0.85 (Fig. 13b, 60 km/h μ 0.8).
pub const WELL_BELOW_MAX: f64 = 0.85;

fn r4(v: f64) -> Value {
    if v.is_finite() {
        json!((v * 1e4).round() / 1e4)
    } else {
        Value::Null
    }
}

fn sig(v: f64) -> Value {
    if v.is_finite() {
        // Four significant digits, enough to read and compare.
        let s = format!("{v:.4e}");
        s.parse::<f64>().map_or(Value::Null, |x| json!(x))
    } else {
        Value::Null
    }
}

fn outcome_text(o: &Outcome) -> String {
    o.text()
}

/// Lowest speed from which the uncontrolled yaw gain stays above u/L_1k up to the table's end.
pub fn above_neutral_from_kmh(ex: &Experiments) -> Option<f64> {
    let mut from = None;
    for r in &ex.gains {
        if r.yaw_gain > r.yaw_gain_neutral {
            from.get_or_insert(r.speed_kmh);
        } else {
            from = None;
        }
    }
    from
}

/// Speed where the uncontrolled β/δ₁ changes sign (first crossing in the table).
fn sideslip_zero_kmh(ex: &Experiments) -> Option<f64> {
    ex.gains.windows(2).find_map(|w| {
        let (a, b) = (w[0].sideslip_gain, w[1].sideslip_gain);
        ((a < 0.0) != (b < 0.0))
            .then(|| w[0].speed_kmh + (w[1].speed_kmh - w[0].speed_kmh) * a / (a - b))
    })
}

fn gain_at(ex: &Experiments, kmh: f64) -> Option<&multiaxle_report::gains::GainsRow> {
    ex.gains.iter().find(|r| (r.speed_kmh - kmh).abs() < 1e-9)
}

fn e1(ex: &Experiments) -> Claim {
    let lin = ex.vehicle.linear();
    let k = lin.stability_factor_s2_per_m2();
    let crit = lin.critical_speed_mps().map(|u| u * 3.6);
    let above = above_neutral_from_kmh(ex);
    let zero = sideslip_zero_kmh(ex);
    let at = |kmh: f64| gain_at(ex, kmh).map_or(f64::NAN, |r| r.sideslip_gain);
    // "Growing fast": above its zero crossing |β/δ| rises with every step of speed, and at
    // 120 km/h it is at least twice its 80 km/h value.
    let start = zero.unwrap_or(5.0) + 5.0;
    let rising = ex
        .gains
        .windows(2)
        .filter(|w| w[0].speed_kmh >= start)
        .all(|w| w[1].sideslip_gain.abs() > w[0].sideslip_gain.abs());
    let fast = at(120.0).abs() >= 2.0 * at(80.0).abs();
    // The plant: every measured point from 50 km/h on lies above u/L_1k, its |β/δ| rises
    // with speed there, and no point failed.
    let neutral = |kmh: f64| lin.neutral_yaw_gain(kmh / 3.6);
    let hi: Vec<_> = ex
        .plant_points
        .iter()
        .filter(|p| p.speed_kmh >= 50.0)
        .collect();
    let plant_above = !hi.is_empty() && hi.iter().all(|p| p.yaw_gain > neutral(p.speed_kmh));
    let plant_rising = hi
        .windows(2)
        .all(|w| w[1].sideslip_gain.abs() > w[0].sideslip_gain.abs());
    let plant_ok = ex
        .plant_points
        .iter()
        .all(|p| p.outcome == Outcome::Completed);
    let max_dev = ex
        .plant_points
        .iter()
        .map(|p| (p.yaw_gain / p.linear_yaw_gain - 1.0).abs())
        .fold(0.0, f64::max);
    let points: Vec<Value> = ex
        .plant_points
        .iter()
        .map(|p| {
            json!({
                "speed_kmh": p.speed_kmh,
                "delta1_deg": r4(p.delta1_rad.to_degrees()),
                "yaw_gain_per_s": r4(p.yaw_gain),
                "linear_yaw_gain_per_s": r4(p.linear_yaw_gain),
                "neutral_yaw_gain_per_s": r4(neutral(p.speed_kmh)),
                "sideslip_gain": r4(p.sideslip_gain),
                "linear_sideslip_gain": r4(p.linear_sideslip_gain),
                "ay_mps2": r4(p.ay_mps2),
            })
        })
        .collect();
    let linear_ok = k < 0.0 && above.is_some_and(|s| s <= 60.0) && rising && fast;
    let reproduced = linear_ok && plant_above && plant_rising && plant_ok;
    let reason = format!(
        "Test: linear model oversteers (K < 0), its yaw gain exceeds u/L_1k from some speed ≤ 60 km/h on, \
         |β/δ1| rises at every speed step above its zero crossing and |β/δ1|(120) ≥ 2·|β/δ1|(80); \
         on the plant every point ≥ 50 km/h lies above u/L_1k and its |β/δ1| rises with speed. \
         Seen: K = {k:.3e} s²/m² ({}), critical speed {}, yaw gain above neutral from {} km/h, \
         β/δ1 crosses zero at {} km/h, |β/δ1| = {:.3} at 80 and {:.3} at 120 km/h ({}); \
         plant points ≥ 50 km/h above neutral: {plant_above}, |β/δ1| rising: {plant_rising}; \
         largest plant-vs-linear yaw-gain difference {:.1} % (the plant has the nonlinear UA tire, roll and load transfer).",
        if k < 0.0 { "oversteer" } else { "understeer" },
        crit.map_or("none".into(), |c| format!("{c:.0} km/h")),
        above.map_or("—".into(), |s| format!("{s:.0}")),
        zero.map_or("—".into(), |s| format!("{s:.1}")),
        at(80.0).abs(),
        at(120.0).abs(),
        if rising && fast { "growing fast" } else { "not growing fast by this test" },
        100.0 * max_dev,
    );
    Claim {
        id: "E1".into(),
        figure: "Fig. 2".into(),
        paper: "Uncontrolled steady-state yaw-rate gain above neutral steer (oversteer); sideslip gain growing fast with speed.".into(),
        measured: json!({
            "stability_factor_s2_per_m2": sig(k),
            "critical_speed_kmh": crit.map_or(Value::Null, r4),
            "yaw_gain_above_neutral_from_kmh": above.map_or(Value::Null, r4),
            "sideslip_gain_zero_crossing_kmh": zero.map_or(Value::Null, r4),
            "sideslip_gain_at": {
                "20_kmh": r4(at(20.0)), "40_kmh": r4(at(40.0)), "60_kmh": r4(at(60.0)),
                "80_kmh": r4(at(80.0)), "100_kmh": r4(at(100.0)), "120_kmh": r4(at(120.0)),
            },
            "plant_points": points,
            "plant_max_yaw_gain_deviation_from_linear": r4(max_dev),
        }),
        reproduced,
        reason,
    }
}

fn e2(ex: &Experiments) -> Claim {
    let crossings = &ex.gff_sign_changes_kmh;
    let (first, last) = (crossings.first().copied(), crossings.last().copied());
    let below_opposite = first.is_some_and(|c| {
        ex.gains
            .iter()
            .filter(|r| r.speed_kmh < c)
            .all(|r| r.g_ff1 * r.g_ff2 < 0.0)
    });
    let above_same = last.is_some_and(|c| {
        ex.gains
            .iter()
            .filter(|r| r.speed_kmh > c)
            .all(|r| r.g_ff1 * r.g_ff2 > 0.0)
    });
    let near = crossings.len() == 1 && first.is_some_and(|c| (c - 33.0).abs() <= 5.0);
    let g = |kmh: f64| gain_at(ex, kmh).map_or((f64::NAN, f64::NAN), |r| (r.g_ff1, r.g_ff2));
    let (g20, g60) = (g(20.0), g(60.0));
    let reproduced = near && below_opposite && above_same;
    Claim {
        id: "E2".into(),
        figure: "Fig. 5".into(),
        paper: "G_ff1 and G_ff2 opposite in sign below ≈ 33 km/h, same sign above.".into(),
        measured: json!({
            "sign_change_speeds_kmh": crossings.iter().map(|c| r4(*c)).collect::<Vec<_>>(),
            "opposite_sign_below": below_opposite,
            "same_sign_above": above_same,
            "g_ff1_at_20_kmh_nm_per_rad": sig(g20.0), "g_ff2_at_20_kmh_nm_per_rad": sig(g20.1),
            "g_ff1_at_60_kmh_nm_per_rad": sig(g60.0), "g_ff2_at_60_kmh_nm_per_rad": sig(g60.1),
        }),
        reproduced,
        reason: format!(
            "Test: exactly one sign change of G_ff1·G_ff2 in 1–120 km/h, within 33 ± 5 km/h, opposite signs at every tabulated speed below it and the same sign above. \
             Seen: sign change(s) at {} km/h; opposite below: {below_opposite}; same above: {above_same}. \
             The default vehicle file was calibrated (CG position, tire load sensitivity) with this crossover as a target (SPEC §4), so this checks the calibration rather than an independent prediction.",
            if crossings.is_empty() { "none".into() } else {
                crossings.iter().map(|c| format!("{c:.2}")).collect::<Vec<_>>().join(", ")
            }
        ),
    }
}

fn e3(ex: &Experiments) -> Claim {
    let f = &ex.fuzzy;
    let a = |r12: f64, kmh: f64| {
        f.iter()
            .find(|(r, s, _)| (r - r12).abs() < 1e-9 && (s - kmh).abs() < 1e-9)
            .map_or(f64::NAN, |p| p.2)
    };
    let mut r12s: Vec<f64> = f.iter().map(|p| p.0).collect();
    r12s.dedup_by(|x, y| (*x - *y).abs() < 1e-9);
    let mut speeds: Vec<f64> = f.iter().map(|p| p.1).collect();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup_by(|x, y| (*x - *y).abs() < 1e-9);
    let (s0, s1) = (speeds[0], speeds[speeds.len() - 1]);
    let (q0, q1) = (r12s[0], r12s[r12s.len() - 1]);
    let rise_speed = r12s
        .iter()
        .map(|&r| a(r, s1) - a(r, s0))
        .fold(f64::INFINITY, f64::min);
    let rise_r12 = speeds
        .iter()
        .map(|&s| a(q1, s) - a(q0, s))
        .fold(f64::INFINITY, f64::min);
    let (mut steps, mut down) = (0usize, 0usize);
    let mut worst_dip: f64 = 0.0;
    for &r in &r12s {
        for w in speeds.windows(2) {
            steps += 1;
            let d = a(r, w[1]) - a(r, w[0]);
            if d < -1e-12 {
                down += 1;
                worst_dip = worst_dip.min(d);
            }
        }
    }
    for &s in &speeds {
        for w in r12s.windows(2) {
            steps += 1;
            let d = a(w[1], s) - a(w[0], s);
            if d < -1e-12 {
                down += 1;
                worst_dip = worst_dip.min(d);
            }
        }
    }
    let reproduced = rise_speed > 0.0 && rise_r12 > 0.0;
    Claim {
        id: "E3".into(),
        figure: "Fig. 7".into(),
        paper: "The fuzzy weight a(r12, u) rises with speed and with r12.".into(),
        measured: json!({
            "a_at": {
                "r12_-1_0_kmh": r4(a(q0, s0)), "r12_-1_120_kmh": r4(a(q0, s1)),
                "r12_+1_0_kmh": r4(a(q1, s0)), "r12_+1_120_kmh": r4(a(q1, s1)),
                "r12_0_60_kmh": r4(a(0.0, 60.0)),
            },
            "min_rise_0_to_120_kmh": r4(rise_speed),
            "min_rise_r12_-1_to_+1": r4(rise_r12),
            "grid_steps": steps,
            "grid_steps_decreasing": down,
            "largest_dip": r4(worst_dip),
        }),
        reproduced,
        reason: format!(
            "Test: for every r12 on the grid a(r12, 120 km/h) > a(r12, 0), and for every speed a(+1, u) > a(−1, u) (overall rise; SPEC §4 says the surface is not strictly monotone). \
             Seen: smallest rise over speed {rise_speed:.3}, over r12 {rise_r12:.3}; {down} of {steps} grid steps go down, the largest dip {:.4}. \
             This follows from the rule table and membership functions of SPEC §4; it checks the implementation of the inference.",
            worst_dip
        ),
    }
}

fn e4(ex: &Experiments) -> Claim {
    let rows: Vec<_> = ex
        .gains
        .iter()
        .filter(|r| r.speed_kmh >= 40.0 && r.control.is_some())
        .collect();
    let under = !rows.is_empty()
        && rows.iter().all(|r| {
            r.control
                .is_some_and(|c| c.yaw_gain_ff < r.yaw_gain_neutral)
        });
    let reduced = !rows.is_empty()
        && rows.iter().all(|r| {
            r.control
                .is_some_and(|c| c.sideslip_gain_ff.abs() < r.sideslip_gain.abs())
        });
    let at = |kmh: f64| {
        gain_at(ex, kmh).and_then(|r| {
            r.control.map(|c| {
                json!({
                    "yaw_gain_ff_per_s": r4(c.yaw_gain_ff),
                    "yaw_gain_uncontrolled_per_s": r4(r.yaw_gain),
                    "yaw_gain_neutral_per_s": r4(r.yaw_gain_neutral),
                    "sideslip_gain_ff": r4(c.sideslip_gain_ff),
                    "sideslip_gain_uncontrolled": r4(r.sideslip_gain),
                    "weight_a": r4(c.weight_a),
                })
            })
        })
    };
    let first_not_under = rows
        .iter()
        .find(|r| {
            r.control
                .is_some_and(|c| c.yaw_gain_ff >= r.yaw_gain_neutral)
        })
        .map(|r| r.speed_kmh);
    let first_not_reduced = rows
        .iter()
        .find(|r| {
            r.control
                .is_some_and(|c| c.sideslip_gain_ff.abs() >= r.sideslip_gain.abs())
        })
        .map(|r| r.speed_kmh);
    Claim {
        id: "E4".into(),
        figure: "Fig. 8".into(),
        paper: "With feed-forward, an understeer yaw-rate gain and a reduced sideslip gain.".into(),
        measured: json!({
            "at_40_kmh": at(40.0), "at_60_kmh": at(60.0), "at_80_kmh": at(80.0), "at_120_kmh": at(120.0),
            "understeer_40_to_120_kmh": under,
            "sideslip_reduced_40_to_120_kmh": reduced,
            "first_speed_not_understeer_kmh": first_not_under,
            "first_speed_sideslip_not_reduced_kmh": first_not_reduced,
        }),
        reproduced: under && reduced,
        reason: format!(
            "Test: at every speed 40–120 km/h the reference model's yaw gain with G_ff lies below the neutral-steer u/L_1k (understeer relative to the reference the paper uses in Fig. 2) \
             and its |β/δ1| is below the uncontrolled |β/δ1|. Seen: understeer at every speed: {under}{}; sideslip reduced at every speed: {reduced}{}.",
            first_not_under.map_or(String::new(), |s| format!(" (fails first at {s:.0} km/h)")),
            first_not_reduced.map_or(String::new(), |s| format!(" (fails first at {s:.0} km/h)")),
        ),
    }
}

/// The numbers of one DLC comparison (E5).
pub fn dlc_numbers(e: &RunResult, m: &RunResult) -> Value {
    let one = |r: &RunResult| {
        let s = &r.summary;
        json!({
            "outcome": outcome_text(&s.outcome),
            "max_yaw_rate_error_radps": r4(s.max_yaw_rate_error_radps),
            "rms_yaw_rate_error_radps": r4(s.rms_yaw_rate_error_radps),
            "max_abs_sideslip_deg": r4(s.max_abs_sideslip_rad.to_degrees()),
            "max_lateral_error_m": s.max_lateral_error_m.map(r4),
            "rms_lateral_error_m": s.rms_lateral_error_m.map(r4),
            "min_speed_kmh": r4(s.min_speed_mps * 3.6),
            "simulated_s": r4(s.simulated_s),
        })
    };
    json!({ "edrive": one(e), "mdrive": one(m) })
}

/// Whether the E-drive beat the M-drive: the runner's one definition
/// ([`multiaxle_sim::run::Comparison`]): the E-drive completed the course, and the M-drive
/// either did not (a spin or leaving the course is the worse result) or had larger errors on
/// every E5 number.
pub fn edrive_better(e: &RunResult, m: &RunResult) -> bool {
    multiaxle_sim::run::Comparison::of(&e.summary, &m.summary).edrive_better
}

/// Which of the five E5 counts the E-drive wins, as text ("yaw max, yaw RMS, …").
pub fn counts_won(e: &RunResult, m: &RunResult) -> String {
    let c = multiaxle_sim::run::Comparison::of(&e.summary, &m.summary);
    let won: Vec<&str> = [
        (c.smaller_max_yaw_rate_error, "max yaw-rate error"),
        (c.smaller_rms_yaw_rate_error, "RMS yaw-rate error"),
        (c.smaller_max_sideslip, "max |β|"),
        (
            c.smaller_max_lateral_error == Some(true),
            "max lateral error",
        ),
        (
            c.smaller_rms_lateral_error == Some(true),
            "RMS lateral error",
        ),
    ]
    .iter()
    .filter_map(|(w, name)| w.then_some(*name))
    .collect();
    if won.is_empty() {
        "none".into()
    } else {
        won.join(", ")
    }
}

/// Whether the CG stayed within half the lane width of the path (the lane edges of
/// Fig. 11 (e)); the body, 3.4 m wide in a 3.5 m lane, has far less room than its CG.
fn in_lane(r: &RunResult, half_width_m: Option<f64>) -> Option<bool> {
    half_width_m.map(|h| {
        r.summary.outcome == multiaxle_sim::run::Outcome::Completed
            && r.summary.max_lateral_error_m.is_some_and(|e| e <= h)
    })
}

fn e5(ex: &Experiments) -> Claim {
    let Some(d) = ex.dlc.iter().find(|d| d.default_driver) else {
        return Claim {
            id: "E5".into(),
            figure: "Fig. 11".into(),
            paper: String::new(),
            measured: Value::Null,
            reproduced: false,
            reason: "the default-driver run is missing".into(),
        };
    };
    let better = edrive_better(&d.edrive, &d.mdrive);
    let lane = multiaxle_report::run_outputs::lane_half_width_m(&ex.dlc_scenario);
    let sens: Vec<Value> = ex
        .dlc
        .iter()
        .map(|r| {
            json!({
                "setting": r.variant.label,
                "preview_time_s": r.preview_time_s,
                "motor_factor": r.variant.motor_factor,
                "driver_internal_model": format!("{:?}", r.variant.internal_model),
                "default_driver": r.default_driver,
                "edrive_better_on_every_count": edrive_better(&r.edrive, &r.mdrive),
                "edrive_smaller_on": counts_won(&r.edrive, &r.mdrive),
                "edrive_cg_within_half_lane": in_lane(&r.edrive, lane),
                "mdrive_cg_within_half_lane": in_lane(&r.mdrive, lane),
                "runs": dlc_numbers(&r.edrive, &r.mdrive),
            })
        })
        .collect();
    let verdict = |r: &crate::experiments::DlcRun| {
        format!(
            "{}: {} (E-drive smaller on: {}; E {}, M {})",
            r.variant.label,
            if edrive_better(&r.edrive, &r.mdrive) {
                "E-drive better on every count"
            } else {
                "E-drive not better on every count"
            },
            counts_won(&r.edrive, &r.mdrive),
            outcome_text(&r.edrive.summary.outcome),
            outcome_text(&r.mdrive.summary.outcome)
        )
    };
    let preview_runs: Vec<_> = ex
        .dlc
        .iter()
        .filter(|r| r.variant.is_preview_only())
        .collect();
    let preview_stable = preview_runs
        .iter()
        .all(|r| edrive_better(&r.edrive, &r.mdrive) == better);
    let sens_text = ex.dlc.iter().map(verdict).collect::<Vec<_>>().join("; ");
    let s = (&d.edrive.summary, &d.mdrive.summary);
    let st = &ex.dlc_scenario.steering;
    let o = &ex.dlc_scenario.optimal;
    Claim {
        id: "E5".into(),
        figure: "Fig. 11".into(),
        paper: "Double lane change at 80 km/h on μ 0.4: the E-drive has smaller yaw-rate error, sideslip and lateral path error than the M-drive at the same speed.".into(),
        measured: json!({
            "driver": format!("the scenario's default driver, {:?} law (preview horizon {} s, reaction delay {} s, neuromuscular lag {} s, steering ratio {}, lateral-acceleration weight {} s⁴/m², hand-rate weight {} s², internal model: the vehicle's own linear model), chosen against the uncontrolled vehicles' sanity criteria; the M-drive follows the E-drive's speed trace",
                ex.dlc_scenario.steering_law, crate::experiments::driver_preview_s(&ex.dlc_scenario),
                st.reaction_delay_s, st.neuromuscular_lag_s, st.steering_ratio,
                o.accel_weight_s4_per_m2, o.hand_rate_weight_s2),
            "optimal_preview_accel_weight_s4_per_m2": o.accel_weight_s4_per_m2,
            "lane_half_width_m": lane,
            "default_driver": dlc_numbers(&d.edrive, &d.mdrive),
            "edrive_smaller_on": counts_won(&d.edrive, &d.mdrive),
            "verdict_same_over_preview_plus_minus_30_pct": preview_stable,
            "sensitivity": sens,
        }),
        reproduced: better,
        reason: format!(
            "Test (default setting): the E-drive completes the course and has smaller max and RMS yaw-rate error (vs the reference model), max |β| and max and RMS lateral path error than the M-drive; a run that spins or leaves the course (> 10 m off the path) stops there and counts as a result. \
             Seen: max yaw-rate error E {:.3} vs M {:.3} rad/s, max |β| {:.2}° vs {:.2}°, max lateral error {:.2} vs {:.2} m (lane half-width {}); E-drive {}, M-drive {}; the E-drive is smaller on: {}. \
             The verdict {} when the preview horizon moves ±30 %. One parameter at a time: {sens_text}.",
            s.0.max_yaw_rate_error_radps, s.1.max_yaw_rate_error_radps,
            s.0.max_abs_sideslip_rad.to_degrees(), s.1.max_abs_sideslip_rad.to_degrees(),
            s.0.max_lateral_error_m.unwrap_or(f64::NAN), s.1.max_lateral_error_m.unwrap_or(f64::NAN),
            lane.map_or("n/a".into(), |h| format!("{h:.2} m")),
            outcome_text(&s.0.outcome), outcome_text(&s.1.outcome),
            counts_won(&d.edrive, &d.mdrive),
            if preview_stable { "is the same" } else { "changes" },
        ),
    }
}

/// Outer-tire friction work per axle \[J\] of a step-steer run.
pub fn outer_work(r: &RunResult) -> Vec<f64> {
    outer_tires(r).iter().map(|w| w.friction_work_j).collect()
}

/// Outer-tire wear index per axle of a step-steer run.
pub fn outer_index(r: &RunResult) -> Vec<f64> {
    outer_tires(r).iter().map(|w| w.wear_index).collect()
}

fn argmax(v: &[f64]) -> Option<usize> {
    v.iter()
        .enumerate()
        .filter(|(_, x)| x.is_finite())
        .max_by(|a, b| a.1.total_cmp(b.1))
        .map(|(i, _)| i + 1)
}

/// E-drive over M-drive outer-tire friction work summed over the axles.
pub fn outer_ratio(c: &StepCase) -> f64 {
    let e: f64 = outer_work(&c.edrive).iter().sum();
    let m: f64 = outer_work(&c.mdrive).iter().sum();
    e / m
}

fn e6(ex: &Experiments) -> Claim {
    let find = |kmh: f64, mu: f64| {
        ex.steps
            .iter()
            .find(|c| (c.speed_kmh - kmh).abs() < 1e-9 && (c.mu - mu).abs() < 1e-9)
    };
    let mut cases = Vec::new();
    let mut axle6_everywhere = true;
    // The four cases the paper plots (Figs. 12 (a)(b), 13 (a)(b)): 20 km/h on both μ and
    // 40, 60 km/h on μ 0.8.
    let mut axle6_in_figures = true;
    let mut where_max = Vec::new();
    for c in &ex.steps {
        let (we, wm) = (outer_work(&c.edrive), outer_work(&c.mdrive));
        let (ae, am) = (argmax(&we), argmax(&wm));
        let six = ae == Some(6) && am == Some(6);
        axle6_everywhere &= six;
        if c.speed_kmh < 30.0 || c.mu > 0.6 {
            axle6_in_figures &= six;
        }
        where_max.push(format!(
            "{} km/h μ {}: E axle {}, M axle {}",
            c.speed_kmh,
            c.mu,
            ae.map_or("—".into(), |a| a.to_string()),
            am.map_or("—".into(), |a| a.to_string())
        ));
        cases.push(json!({
            "speed_kmh": c.speed_kmh,
            "mu": c.mu,
            "edrive_outcome": outcome_text(&c.edrive.summary.outcome),
            "mdrive_outcome": outcome_text(&c.mdrive.summary.outcome),
            "edrive_outer_friction_work_kj": we.iter().map(|w| r4(w / 1e3)).collect::<Vec<_>>(),
            "mdrive_outer_friction_work_kj": wm.iter().map(|w| r4(w / 1e3)).collect::<Vec<_>>(),
            "edrive_max_axle": ae,
            "mdrive_max_axle": am,
            "edrive_over_mdrive_outer_total": r4(outer_ratio(c)),
            "edrive_min_speed_kmh": r4(c.edrive.summary.min_speed_mps * 3.6),
            "mdrive_min_speed_kmh": r4(c.mdrive.summary.min_speed_mps * 3.6),
        }));
    }
    let ratio = |kmh, mu| find(kmh, mu).map_or(f64::NAN, outer_ratio);
    let (r20_08, r20_04, r60_08) = (ratio(20.0, 0.8), ratio(20.0, 0.4), ratio(60.0, 0.8));
    let equal_20 = (r20_08 - 1.0).abs() <= ABOUT_EQUAL;
    let above_20 = r20_04 > 1.0 && r20_04 <= SLIGHTLY_ABOVE_MAX;
    let below_60 = r60_08 <= WELL_BELOW_MAX;
    let parts = [
        (
            "outer tire of axle 6 wears most in every run",
            axle6_everywhere,
        ),
        ("20 km/h μ 0.8: E ≈ M", equal_20),
        ("20 km/h μ 0.4: E slightly above M", above_20),
        ("60 km/h μ 0.8: E well below M", below_60),
    ];
    let slow = ex
        .steps
        .iter()
        .map(|c| {
            format!(
                "{} km/h μ {}: E {:.1}, M {:.1}",
                c.speed_kmh,
                c.mu,
                c.edrive.summary.min_speed_mps * 3.6,
                c.mdrive.summary.min_speed_mps * 3.6
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    let holds: Vec<&str> = parts.iter().filter(|p| p.1).map(|p| p.0).collect();
    let fails: Vec<&str> = parts.iter().filter(|p| !p.1).map(|p| p.0).collect();
    Claim {
        id: "E6".into(),
        figure: "Figs. 12–13".into(),
        paper: "Step steers (30° at 20 km/h, 15° at 40 km/h, 10° at 60 km/h; μ 0.8 and 0.4): the outer tire of axle 6 wears most in every case; at 20 km/h E ≈ M (μ 0.8) and E slightly above M (μ 0.4); at 60 km/h E well below M.".into(),
        measured: json!({
            "cases": cases,
            "edrive_over_mdrive_20_kmh_mu_0_8": r4(r20_08),
            "edrive_over_mdrive_20_kmh_mu_0_4": r4(r20_04),
            "edrive_over_mdrive_60_kmh_mu_0_8": r4(r60_08),
            "axle_6_most_worn_in_every_run": axle6_everywhere,
            "axle_6_most_worn_in_the_four_cases_the_paper_plots": axle6_in_figures,
            "parts_holding": holds,
            "parts_failing": fails,
        }),
        reproduced: parts.iter().all(|p| p.1),
        reason: format!(
            "Test, on the outer-tire friction work (SPEC §8, eq. (31)) summed over the axles, E-drive over M-drive, each run with its own held pedal (the paper explains the 60 km/h result by the E-drive losing speed): \
             ≈ means within ±{:.0} %, slightly above means in (1, {SLIGHTLY_ABOVE_MAX}], well below means ≤ {WELL_BELOW_MAX}. \
             Seen: E/M = {r20_08:.3} (20 km/h μ 0.8), {r20_04:.3} (20 km/h μ 0.4), {r60_08:.3} (60 km/h μ 0.8); most-worn outer tire: {}. Holding: {}. Not holding: {}. (Axle 6 most worn in the four cases the paper plots: {axle6_in_figures}.) Lowest speed in each run [km/h] (the paper attributes the E-drive's lower wear at speed to its loss of speed): {slow}.",
            100.0 * ABOUT_EQUAL,
            where_max.join("; "),
            if holds.is_empty() { "none".into() } else { holds.join("; ") },
            if fails.is_empty() { "none".into() } else { fails.join("; ") },
        ),
    }
}

/// The six claims of SPEC §9, in order.
pub fn evaluate(ex: &Experiments) -> Vec<Claim> {
    vec![e1(ex), e2(ex), e3(ex), e4(ex), e5(ex), e6(ex)]
}

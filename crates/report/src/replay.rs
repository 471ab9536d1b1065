//! The animated top-view replay of a run: one self-contained HTML page (inline SVG, inline
//! CSS, one hand-written script, no network) that draws the vehicle body and every wheel at
//! its steer angle along the recorded path, the reference path, the lane edges or the
//! ISO 3888-1 cones (hit cones marked), a tire-force arrow and a drive/brake colour per wheel,
//! and two drives overlaid (the second as a ghost).
//!
//! World axes are ISO 8855 (x forward, y left); the page draws y up. The data are written
//! with a fixed number of decimals per quantity (1 mm, 10⁻⁴ rad, 1 N), so the page is
//! deterministic (same run, same bytes) and small; if it would still exceed
//! [`MAX_REPLAY_BYTES`], every k-th sample is kept (and always the last one), k estimated
//! from the bytes one sample takes; a page that does not fit even so is an error.

use std::fmt::Write as _;
use std::path::Path;

use multiaxle_scenario::Scenario;
use multiaxle_sim::run::TimeSeries;
use multiaxle_vehicle::Vehicle;

use crate::run_outputs::lane_half_width_m;
use multiaxle_output::{write_atomic, OutputError};

/// Size budget of a replay page \[bytes\] (the issue's 2 MB for the 14 s DLC of the 8-axle
/// vehicle, less a margin for the page around the data).
pub const MAX_REPLAY_BYTES: usize = 1_950_000;

/// Width of a drawn wheel \[m\]: the vehicle file gives the rolling radius, not the tire
/// width; 0.4 m is a heavy-vehicle tire's section width.
pub const WHEEL_WIDTH_M: f64 = 0.4;

/// Overhang of the drawn body beyond the first and the last axle \[m\] when the scenario gives
/// no body (only the ISO 3888-1 course has one, for its cone check).
pub const BODY_OVERHANG_M: f64 = 1.2;

const SCRIPT: &str = include_str!("replay.js");

/// One recorded run to replay.
#[derive(Clone, Copy, Debug)]
pub struct ReplayRun<'a> {
    /// Label on the page, e.g. `E-drive`.
    pub label: &'a str,
    /// The recorded time series (the columns of `multiaxle simulate`'s `timeseries*.csv`).
    pub timeseries: &'a TimeSeries,
    /// Time the run stopped early \[s\] and why (`None` if it completed).
    pub stopped: Option<(f64, &'a str)>,
    /// Indices of the ISO 3888-1 cones this run hit (empty for other courses).
    pub cones_hit: &'a [usize],
}

/// The columns of one run as the page needs them, per wheel in vehicle order (1l, 1r, 2l …).
struct Columns {
    t: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    psi: Vec<f64>,
    u: Vec<f64>,
    r: Vec<f64>,
    beta: Vec<f64>,
    ay: Vec<f64>,
    mz: Vec<f64>,
    fx: Vec<Vec<f64>>,
    fy: Vec<Vec<f64>>,
    torque: Vec<Vec<f64>>,
    steer: Vec<Vec<f64>>,
}

fn wheel_label(i: usize) -> String {
    format!("{}{}", i / 2 + 1, if i % 2 == 0 { "l" } else { "r" })
}

fn required(ts: &TimeSeries, name: &str) -> Result<Vec<f64>, String> {
    ts.column(name)
        .ok_or_else(|| format!("no column `{name}` in the time series"))
}

impl Columns {
    fn from_timeseries(ts: &TimeSeries, vehicle: &Vehicle) -> Result<Self, String> {
        let wheels = 2 * vehicle.axles.len();
        let per_wheel = |q: &str| -> Result<Vec<Vec<f64>>, String> {
            (0..wheels)
                .map(|i| required(ts, &format!("{q}_{}", wheel_label(i))))
                .collect()
        };
        if ts.rows.is_empty() {
            return Err("the time series has no rows".into());
        }
        if ts
            .column(&format!("fx_n_{}", wheel_label(wheels)))
            .is_some()
        {
            return Err(format!(
                "the time series has more wheels than the vehicle {} ({wheels})",
                vehicle.name()
            ));
        }
        let mut c = Self {
            t: required(ts, "t_s")?,
            x: required(ts, "x_m")?,
            y: required(ts, "y_m")?,
            psi: required(ts, "psi_rad")?,
            u: required(ts, "u_mps")?,
            r: required(ts, "yaw_rate_radps")?,
            beta: required(ts, "beta_rad")?,
            ay: required(ts, "ay_mps2")?,
            mz: required(ts, "mz_nm")?,
            fx: per_wheel("fx_n")?,
            fy: per_wheel("fy_n")?,
            torque: per_wheel("torque_nm")?,
            steer: Vec::new(),
        };
        c.steer = if ts.column("steer_rad_1l").is_some() {
            per_wheel("steer_rad")?
        } else {
            // Time series written before the per-wheel steer columns existed: the linear
            // steering law δ_i = ρ_i·δ₁ of the vehicle (paper eq. (3)), the same angle left and
            // right, from the delivered first-axle angle.
            let d1 = required(ts, "delta1_delivered_rad")?;
            (0..wheels)
                .map(|i| {
                    let rho = vehicle.axles[i / 2].steer_ratio;
                    d1.iter().map(|d| rho * d).collect()
                })
                .collect()
        };
        Ok(c)
    }
}

/// A number with at most `decimals` decimals, trailing zeros dropped; `null` if not finite.
fn num(out: &mut String, v: f64, decimals: usize) {
    if !v.is_finite() {
        out.push_str("null");
        return;
    }
    let mut s = format!("{v:.decimals$}");
    if s.contains('.') {
        while s.ends_with('0') {
            s.pop();
        }
        if s.ends_with('.') {
            s.pop();
        }
    }
    if s == "-0" {
        s = "0".into();
    }
    out.push_str(&s);
}

/// `"key":[v0,v1,…]` of the kept samples.
fn array(out: &mut String, key: &str, v: &[f64], keep: &[usize], decimals: usize) {
    let _ = write!(out, "\"{key}\":[");
    for (n, &i) in keep.iter().enumerate() {
        if n > 0 {
            out.push(',');
        }
        num(out, v[i], decimals);
    }
    out.push(']');
}

fn nested(out: &mut String, key: &str, v: &[Vec<f64>], keep: &[usize], decimals: usize) {
    let _ = write!(out, "\"{key}\":[");
    for (n, w) in v.iter().enumerate() {
        if n > 0 {
            out.push(',');
        }
        out.push('{');
        array(out, "v", w, keep, decimals);
        out.push('}');
    }
    out.push(']');
}

/// JSON string literal (also safe inside a `<script>`: `<` is escaped).
fn string(out: &mut String, s: &str) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '<' => out.push_str("\\u003c"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
}

/// The data of one run, samples `keep` only.
fn run_json(out: &mut String, run: &ReplayRun, c: &Columns, keep: &[usize]) {
    out.push_str("{\"label\":");
    string(out, run.label);
    out.push_str(",\"stopped\":");
    match run.stopped {
        Some((t, why)) => {
            out.push('[');
            num(out, t, 3);
            out.push(',');
            string(out, why);
            out.push(']');
        }
        None => out.push_str("null"),
    }
    let _ = write!(out, ",\"cones_hit\":{:?},", run.cones_hit);
    array(out, "t", &c.t, keep, 4);
    for (key, v, d) in [
        ("x", &c.x, 3),
        ("y", &c.y, 3),
        ("psi", &c.psi, 5),
        ("u", &c.u, 3),
        ("r", &c.r, 4),
        ("beta", &c.beta, 4),
        ("ay", &c.ay, 3),
        ("mz", &c.mz, 0),
    ] {
        out.push(',');
        array(out, key, v, keep, d);
    }
    for (key, v, d) in [
        ("fx", &c.fx, 0),
        ("fy", &c.fy, 0),
        ("tq", &c.torque, 0),
        ("st", &c.steer, 4),
    ] {
        out.push(',');
        nested(out, key, v, keep, d);
    }
    out.push('}');
}

/// A polyline `[[x,y],…]` in metres.
fn points(out: &mut String, pts: &[(f64, f64)]) {
    out.push('[');
    for (n, (x, y)) in pts.iter().enumerate() {
        if n > 0 {
            out.push(',');
        }
        out.push('[');
        num(out, *x, 3);
        out.push(',');
        num(out, *y, 3);
        out.push(']');
    }
    out.push(']');
}

/// Vehicle geometry for the page: axles (x from the CG, positive ahead, and track \[m\]),
/// wheel size and the body rectangle (front and rear face from the CG, width \[m\]).
fn vehicle_json(out: &mut String, vehicle: &Vehicle, scenario: Option<&Scenario>) {
    out.push_str("{\"axles\":[");
    for (i, a) in vehicle.axles.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        out.push('[');
        num(out, a.x_m, 4);
        out.push(',');
        num(out, a.spec.track_m, 4);
        out.push(',');
        num(out, 2.0 * vehicle.rolling_radius_m(i), 4);
        out.push(']');
    }
    let first = vehicle.axles.first().map_or(0.0, |a| a.x_m);
    let last = vehicle.axles.last().map_or(0.0, |a| a.x_m);
    let track = vehicle
        .axles
        .iter()
        .map(|a| a.spec.track_m)
        .fold(0.0, f64::max);
    // The ISO 3888-1 course carries the body its cones are checked against, placed by the
    // CG pose: draw that one, so that a drawn touch is a counted hit.
    let (front, rear, width) = match scenario.map(|s| &s.maneuver) {
        Some(multiaxle_scenario::Maneuver::Iso3888 { body, .. }) => {
            (body.front_m, body.front_m - body.length_m, body.width_m)
        }
        _ => (
            first + BODY_OVERHANG_M,
            last - BODY_OVERHANG_M,
            track + WHEEL_WIDTH_M,
        ),
    };
    out.push_str("],\"body\":[");
    num(out, front, 4);
    out.push(',');
    num(out, rear, 4);
    out.push(',');
    num(out, width, 4);
    out.push_str("],\"wheel_width\":");
    num(out, WHEEL_WIDTH_M, 3);
    out.push('}');
}

/// The course: reference path, lane edges (± half the lane width along the normal) and
/// cones, over the stations the runs covered.
fn course_json(out: &mut String, scenario: Option<&Scenario>, cols: &[Columns]) {
    let Some(sc) = scenario else {
        out.push_str("{\"path\":[],\"edges\":[],\"half_width\":null,\"cones\":[],\"cone_r\":0}");
        return;
    };
    // Graph paths (lane changes) are parametrised by world x, lines and circles by arc
    // length: cover both by the x range and the distance driven.
    let (mut lo, mut hi) = (0.0f64, 0.0f64);
    for c in cols {
        let mut driven = 0.0;
        for i in 0..c.x.len() {
            if c.x[i].is_finite() {
                lo = lo.min(c.x[i]);
                hi = hi.max(c.x[i]);
            }
            if i > 0 {
                let d = (c.x[i] - c.x[i - 1]).hypot(c.y[i] - c.y[i - 1]);
                if d.is_finite() {
                    driven += d;
                }
            }
        }
        hi = hi.max(driven);
    }
    let (lo, hi) = (lo - 20.0, hi + 20.0);
    let n = (((hi - lo) / 0.5).ceil() as usize).clamp(2, 4000);
    let path = sc.reference_path();
    let samples: Vec<_> = (0..=n)
        .map(|i| path.point_at(lo + (hi - lo) * i as f64 / n as f64))
        .collect();
    let centre: Vec<(f64, f64)> = samples.iter().map(|p| (p.x_m, p.y_m)).collect();
    out.push_str("{\"path\":");
    points(out, &centre);
    out.push_str(",\"edges\":[");
    let half = lane_half_width_m(sc);
    if let Some(hw) = half {
        for (k, side) in [1.0, -1.0].into_iter().enumerate() {
            let edge: Vec<(f64, f64)> = samples
                .iter()
                .map(|p| {
                    let (s, c) = p.heading_rad.sin_cos();
                    (p.x_m - side * hw * s, p.y_m + side * hw * c)
                })
                .collect();
            if k > 0 {
                out.push(',');
            }
            points(out, &edge);
        }
    }
    out.push_str("],\"half_width\":");
    match half {
        Some(h) => num(out, h, 4),
        None => out.push_str("null"),
    }
    let cones: Vec<(f64, f64)> = sc.cones().iter().map(|c| (c.x_m, c.y_m)).collect();
    out.push_str(",\"cones\":");
    points(out, &cones);
    let cone_r = match &sc.maneuver {
        multiaxle_scenario::Maneuver::Iso3888 { layout, .. } => layout.cone_radius_m,
        _ => 0.0,
    };
    out.push_str(",\"cone_r\":");
    num(out, cone_r, 3);
    out.push('}');
}

/// Sample indices kept with every `step`-th sample (and the last one).
fn decimated(len: usize, step: usize) -> Vec<usize> {
    let mut keep: Vec<usize> = (0..len).step_by(step.max(1)).collect();
    if len > 0 && keep.last() != Some(&(len - 1)) {
        keep.push(len - 1);
    }
    keep
}

/// The `DATA` object of the page with every `step`-th sample.
fn data_json(
    title: &str,
    runs: &[ReplayRun],
    cols: &[Columns],
    vehicle: &Vehicle,
    scenario: Option<&Scenario>,
    step: usize,
) -> String {
    let mut out = String::with_capacity(1 << 20);
    out.push_str("{\"title\":");
    string(&mut out, title);
    out.push_str(",\"vehicle\":");
    vehicle_json(&mut out, vehicle, scenario);
    out.push_str(",\"course\":");
    course_json(&mut out, scenario, cols);
    let _ = write!(out, ",\"decimation\":{step},\"runs\":[");
    for (n, (run, c)) in runs.iter().zip(cols).enumerate() {
        if n > 0 {
            out.push(',');
        }
        run_json(&mut out, run, c, &decimated(c.t.len(), step));
    }
    out.push_str("]}");
    out
}

/// The replay page of `runs` (the first drawn solid on top of the others, drawn as ghosts;
/// the view follows the first run that has data at the time shown) on `vehicle`, with the course of `scenario` if given. Errors name what is missing
/// from a time series or which run is empty.
pub fn replay_html(
    title: &str,
    runs: &[ReplayRun],
    vehicle: &Vehicle,
    scenario: Option<&Scenario>,
) -> Result<String, String> {
    if runs.is_empty() {
        return Err("no run to replay".into());
    }
    let cols = runs
        .iter()
        .map(|r| {
            Columns::from_timeseries(r.timeseries, vehicle).map_err(|e| format!("{}: {e}", r.label))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let build = |step: usize| {
        page(
            title,
            &data_json(title, runs, &cols, vehicle, scenario, step),
        )
    };
    let full = build(1);
    if full.len() <= MAX_REPLAY_BYTES {
        return Ok(full);
    }
    // Too large: keep every k-th sample, k from the bytes one sample takes (the full page less
    // the page with only the first and last sample of each run).
    let (longest, n) = runs
        .iter()
        .zip(&cols)
        .map(|(r, c)| (r.label, c.t.len()))
        .max_by_key(|(_, n)| *n)
        .unwrap_or(("", 1));
    let too_large = |bytes: usize, step: usize| {
        Err(format!(
            "{longest}: the replay page would be {bytes} bytes ({n} samples, one in {step} kept), over the bound of {MAX_REPLAY_BYTES} bytes"
        ))
    };
    let bare = build(n.max(2));
    if bare.len() > MAX_REPLAY_BYTES || n <= 2 {
        return too_large(bare.len(), n.max(2));
    }
    let per_sample = (full.len() - bare.len()) as f64 / (n - 2) as f64;
    let budget = (MAX_REPLAY_BYTES - bare.len()) as f64;
    let mut step = ((n as f64 * per_sample / budget).ceil() as usize).clamp(2, n);
    let mut last = full.len();
    // The estimate is close (numbers differ in length); correct it a few times if need be.
    for _ in 0..8 {
        let page = build(step);
        if page.len() <= MAX_REPLAY_BYTES {
            return Ok(page);
        }
        last = page.len();
        if step >= n {
            break;
        }
        step = (step + step.div_ceil(20)).min(n);
    }
    too_large(last, step)
}

fn page(title: &str, data: &str) -> String {
    let mut esc_title = String::new();
    for c in title.chars() {
        match c {
            '&' => esc_title.push_str("&amp;"),
            '<' => esc_title.push_str("&lt;"),
            '>' => esc_title.push_str("&gt;"),
            c => esc_title.push(c),
        }
    }
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\
<title>Replay: {esc_title}</title><style>{CSS}</style></head><body>\
<h1>{esc_title}</h1>{BODY}<script>\"use strict\";\nconst DATA = {data};\n{SCRIPT}</script></body></html>\n"
    )
}

const CSS: &str = "body{font-family:system-ui,sans-serif;margin:8px;color:#222;background:#fff}\
h1{font-size:16px;margin:4px 0}#view{border:1px solid #999;background:#f4f4ee;display:block}\
#controls{margin:6px 0;display:flex;gap:10px;align-items:center;flex-wrap:wrap}\
#slider{width:420px}#readouts{font:13px monospace;white-space:pre;margin:4px 0}\
#status{font-weight:bold;min-height:1.2em}.off{color:#c00}#legend{font-size:12px;color:#555}\
#errors{color:#c00}";

const BODY: &str = "<svg id=\"view\" xmlns=\"http://www.w3.org/2000/svg\" width=\"1000\" height=\"440\" viewBox=\"0 0 1000 440\">\
<g id=\"world\"><g id=\"course\"></g><g id=\"traces\"></g><g id=\"vehicles\"></g></g>\
<text id=\"scalebar\" x=\"10\" y=\"430\" font-size=\"12\"></text></svg>\
<div id=\"controls\"><button id=\"play\" type=\"button\">Play</button>\
<label>speed <select id=\"speed\"><option value=\"0.25\">0.25×</option><option value=\"0.5\">0.5×</option>\
<option value=\"1\" selected>1×</option><option value=\"2\">2×</option><option value=\"4\">4×</option></select></label>\
<input id=\"slider\" type=\"range\" step=\"any\" aria-label=\"time\"><span id=\"time\"></span></div>\
<div id=\"readouts\"></div><div id=\"status\"></div>\
<div id=\"legend\">Top view, x forward, y left (up on screen). Wheels: green drive torque, red brake torque \
(darker is larger); arrows: tire force in the ground plane. A second drive is drawn as a ghost under the first. \
A run without data at the time shown (a non-finite sample) is hidden and its readout says \
&quot;no data&quot;. \
Keys: space play/pause, ←/→ one sample (Shift: 1 s), ↑/↓ speed. \
Open a given time with <code>#t=SECONDS</code> after the file name.</div><div id=\"errors\"></div>";

/// Writes a replay page to `path` (atomically).
pub fn write_replay(path: &Path, html: &str) -> Result<(), OutputError> {
    write_atomic(path, html.as_bytes())
}

/// Reads a `timeseries*.csv` as written by `multiaxle simulate`. Errors name the file and the
/// line: a missing file, an empty file, a row with a different number of fields than the
/// header (ragged), a field that is not a number.
pub fn read_timeseries_csv(path: &Path) -> Result<TimeSeries, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read the time series: {e}", path.display()))?;
    let mut lines = text.lines();
    let header = lines
        .next()
        .filter(|h| !h.trim().is_empty())
        .ok_or_else(|| format!("{}: empty file, no header row", path.display()))?;
    let columns: Vec<String> = header.split(',').map(|s| s.trim().to_string()).collect();
    let mut rows = Vec::new();
    for (n, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let row = line
            .split(',')
            .map(|f| f.trim().parse::<f64>())
            .collect::<Result<Vec<f64>, _>>()
            .map_err(|e| format!("{}: line {}: not a number: {e}", path.display(), n + 2))?;
        if row.len() != columns.len() {
            return Err(format!(
                "{}: line {}: {} fields, the header has {} (ragged or truncated file)",
                path.display(),
                n + 2,
                row.len(),
                columns.len()
            ));
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(format!("{}: no data rows", path.display()));
    }
    Ok(TimeSeries { columns, rows })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_never_negative_zero() {
        let mut s = String::new();
        for (v, d) in [
            (1.2300, 3),
            (-0.0001, 3),
            (2.0, 3),
            (f64::NAN, 2),
            (-12.4, 0),
        ] {
            num(&mut s, v, d);
            s.push(' ');
        }
        assert_eq!(s, "1.23 0 2 null -12 ");
    }

    #[test]
    fn decimation_keeps_the_last_sample() {
        assert_eq!(decimated(10, 3), [0, 3, 6, 9]);
        assert_eq!(decimated(11, 3), [0, 3, 6, 9, 10]);
        assert_eq!(decimated(3, 1), [0, 1, 2]);
    }

    /// The columns of a 2-axle time series without steer columns.
    fn car_columns() -> Vec<String> {
        let mut columns: Vec<String> = [
            "t_s",
            "x_m",
            "y_m",
            "psi_rad",
            "u_mps",
            "yaw_rate_radps",
            "beta_rad",
            "ay_mps2",
            "mz_nm",
            "delta1_delivered_rad",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        for q in ["fx_n", "fy_n", "torque_nm"] {
            for w in ["1l", "1r", "2l", "2r"] {
                columns.push(format!("{q}_{w}"));
            }
        }
        columns
    }

    /// A 2-axle time series without steer columns, `rows` samples at 1 ms.
    fn car_series(rows: usize) -> TimeSeries {
        let columns = car_columns();
        let width = columns.len();
        let rows = (0..rows)
            .map(|i| {
                let t = i as f64 * 0.001;
                (0..width)
                    .map(|k| {
                        if k == 0 {
                            t
                        } else {
                            1000.0 * (t + k as f64).sin()
                        }
                    })
                    .collect()
            })
            .collect();
        TimeSeries { columns, rows }
    }

    #[test]
    fn a_long_run_is_decimated_to_fit_and_an_oversized_page_is_an_error() {
        let v = Vehicle::builtin("car-2axle").unwrap();
        let ts = car_series(60_000);
        let run = ReplayRun {
            label: "E-drive",
            timeseries: &ts,
            stopped: None,
            cones_hit: &[],
        };
        let html = replay_html("long", &[run], &v, None).unwrap();
        assert!(html.len() <= MAX_REPLAY_BYTES, "{} bytes", html.len());
        let from = html.find("\"decimation\":").unwrap() + "\"decimation\":".len();
        let step: usize = html[from..from + html[from..].find(',').unwrap()]
            .parse()
            .unwrap();
        assert!(step > 1, "decimated");
        // Not more than needed: one sample in 20 more would have fit too, but not 20 % fewer.
        let cols = [Columns::from_timeseries(&ts, &v).unwrap()];
        let smaller = page(
            "long",
            &data_json("long", &[run], &cols, &v, None, step * 4 / 5),
        );
        assert!(
            smaller.len() > MAX_REPLAY_BYTES,
            "step {step} is far larger than needed"
        );
        assert!(html.contains("59.999"), "the last sample is kept");
        // A page that cannot fit whatever is dropped: an error naming the run and the size.
        let title = "x".repeat(MAX_REPLAY_BYTES);
        let e = replay_html(&title, &[run], &v, None).unwrap_err();
        assert!(
            e.contains("E-drive") && e.contains("bytes") && e.contains("over the bound"),
            "{e}"
        );
    }

    #[test]
    fn without_steer_columns_the_linear_steering_law_is_drawn() {
        let v = Vehicle::builtin("car-2axle").unwrap();
        let columns = car_columns();
        let mut row = vec![0.0; columns.len()];
        row[9] = 0.1;
        let ts = TimeSeries {
            columns,
            rows: vec![row],
        };
        let run = ReplayRun {
            label: "E-drive",
            timeseries: &ts,
            stopped: None,
            cones_hit: &[],
        };
        let html = replay_html("t", &[run], &v, None).unwrap();
        let rho: Vec<f64> = v.axles.iter().map(|a| a.steer_ratio).collect();
        let mut expect = String::from("\"st\":[");
        for (i, r) in rho.iter().flat_map(|r| [r, r]).enumerate() {
            if i > 0 {
                expect.push(',');
            }
            expect.push_str("{\"v\":[");
            num(&mut expect, 0.1 * r, 4);
            expect.push_str("]}");
        }
        assert!(html.contains(&expect), "{expect} not in the page");
        assert!(rho[0] != 0.0, "the first axle steers");
    }
}

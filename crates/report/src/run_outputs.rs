//! Files of a closed-loop run: `timeseries.csv`, `summary.json`, `wear.csv` and the plots in
//! the form of the paper's Fig. 11 (a)–(e) and Figs. 12–13 (outer-tire wear per axle).

use std::path::Path;

use multiaxle_analysis::wear::{outer_wheels, Turn};
use multiaxle_analysis::{write_wear_csv, WearReport};
use multiaxle_scenario::{Maneuver, Scenario};
use multiaxle_sim::run::{RunResult, TimeSeries};

use crate::plot::{render_bars_svg, render_panels_svg, BarChart, Chart, Series};
use multiaxle_output::OutputError;

/// The CSV text of a time series: shortest round-trip decimal of every value, so that a
/// value read back is bit-identical to the one simulated.
pub fn timeseries_csv(ts: &TimeSeries) -> String {
    let mut csv = TimeSeriesCsv::new(&ts.columns, ts.rows.len());
    for row in &ts.rows {
        csv.push_row(row);
    }
    csv.finish()
}

/// The text of [`timeseries_csv`] built a row at a time, for a writer that formats the rows
/// as a run records them (on another thread) rather than after it: the same bytes, as long
/// as the rows come in order.
pub struct TimeSeriesCsv {
    text: String,
    float: ryu::Buffer,
    fast: zmij::Buffer,
}

/// The shortest round-trip decimal of a finite `v`, as `ryu` writes it (the format of the
/// time series since its first version), found by `zmij` where the two agree: the same
/// digits, about twice as fast. They differ only in the exponent of large values (`1e+20`
/// against `1e20`), where `ryu` writes it.
fn shortest<'a>(v: f64, fast: &'a mut zmij::Buffer, float: &'a mut ryu::Buffer) -> &'a str {
    let s = fast.format_finite(v);
    // A `+` can only be the exponent's sign, within the last five bytes (`e+308`).
    if s.as_bytes()[s.len().saturating_sub(5)..].contains(&b'+') {
        float.format_finite(v)
    } else {
        s
    }
}

impl std::fmt::Debug for TimeSeriesCsv {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TimeSeriesCsv")
            .field("bytes", &self.text.len())
            .finish_non_exhaustive()
    }
}

/// Most bytes [`TimeSeriesCsv::new`] reserves up front \[B\] (a 14 s lane change of the
/// 8-axle vehicle at the 10 ms output period is about 4 MB).
const MAX_RESERVED_CSV_BYTES: usize = 32 << 20;

impl TimeSeriesCsv {
    /// Starts the text with the header line of `columns`, with room for about `rows` rows.
    pub fn new(columns: &[String], rows: usize) -> Self {
        // About 19 bytes a value in a simulated series (17 significant digits, sign, point,
        // comma): one allocation, no copy as the text grows. Capped, so that a long run at
        // the row limit does not reserve hundreds of MB before its first row (the text
        // grows by doubling past the cap).
        let estimate = rows.saturating_mul(columns.len()).saturating_mul(20);
        let mut text = String::with_capacity(estimate.min(MAX_RESERVED_CSV_BYTES) + 1024);
        text.push_str(&columns.join(","));
        text.push('\n');
        Self {
            text,
            float: ryu::Buffer::new(),
            fast: zmij::Buffer::new(),
        }
    }

    /// Appends one row (its values in the column order of the header).
    pub fn push_row(&mut self, row: &[f64]) {
        for (i, v) in row.iter().enumerate() {
            if i > 0 {
                self.text.push(',');
            }
            if v.is_finite() {
                self.text
                    .push_str(shortest(*v, &mut self.fast, &mut self.float));
            } else {
                self.text.push_str("NaN");
            }
        }
        self.text.push('\n');
    }

    /// The text formatted since the last [`TimeSeriesCsv::clear`] (from the header on, at
    /// first).
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Forgets the text formatted so far, keeping its room: for a writer that passes the
    /// text on as it grows rather than at the end.
    pub fn clear(&mut self) {
        self.text.clear();
    }

    /// The text.
    pub fn finish(self) -> String {
        self.text
    }
}

/// The `wear.csv` text.
pub fn wear_csv(reports: &[WearReport]) -> String {
    let mut out = Vec::new();
    // Writing into a Vec cannot fail.
    let _ = write_wear_csv(&mut out, reports);
    String::from_utf8_lossy(&out).into_owned()
}

/// Whether the plots of a run ([`run_plots`], [`outer_tires`]) read time-series column
/// `name`: a series of these columns alone draws the same plots as the whole one (tested),
/// so that `simulate` need keep only these in memory while the CSV gets every column.
pub fn plotted(name: &str) -> bool {
    matches!(
        name,
        "t_s"
            | "u_mps"
            | "yaw_rate_radps"
            | "yaw_rate_ref_radps"
            | "beta_rad"
            | "beta_ref_rad"
            | "x_m"
            | "y_m"
            | "delta1_rad"
    ) || name.starts_with("torque_nm_")
}

fn col(r: &RunResult, name: &str) -> Vec<f64> {
    debug_assert!(
        plotted(name),
        "{name} is read by the plots but not `plotted`"
    );
    r.timeseries.column(name).unwrap_or_default()
}

fn xy(r: &RunResult, x: &str, y: &str, scale: f64) -> Vec<(f64, f64)> {
    col(r, x)
        .into_iter()
        .zip(col(r, y))
        .map(|(a, b)| (a, b * scale))
        .collect()
}

/// Fig. 11 (a)–(e) for one or more runs (labelled): speed, yaw rate with reference,
/// sideslip with reference, wheel torques, trajectory against the reference path.
pub fn fig11_charts(runs: &[(&str, &RunResult)], scenario: &Scenario) -> Vec<Chart> {
    let mut speed = Vec::new();
    let mut yaw = Vec::new();
    let mut beta = Vec::new();
    let mut traj = Vec::new();
    let mut torque = Vec::new();
    for (i, (label, r)) in runs.iter().enumerate() {
        speed.push(Series::line(label.to_string(), xy(r, "t_s", "u_mps", 3.6)));
        yaw.push(Series::line(
            format!("{label} r"),
            xy(r, "t_s", "yaw_rate_radps", 1.0f64.to_degrees()),
        ));
        beta.push(Series::line(
            format!("{label} β"),
            xy(r, "t_s", "beta_rad", 1.0f64.to_degrees()),
        ));
        traj.push(Series::line(label.to_string(), xy(r, "x_m", "y_m", 1.0)));
        if i == 0 {
            yaw.push(Series::dashed(
                "reference r_d",
                xy(r, "t_s", "yaw_rate_ref_radps", 1.0f64.to_degrees()),
            ));
            beta.push(Series::dashed(
                "reference β_d",
                xy(r, "t_s", "beta_ref_rad", 1.0f64.to_degrees()),
            ));
        }
        // Torques of the first and last axle's wheels show the yaw-moment split best.
        let n = r
            .timeseries
            .columns
            .iter()
            .filter(|c| c.starts_with("torque_nm_"))
            .count();
        let last_axle = n / 2;
        for w in ["1l", "1r"]
            .into_iter()
            .map(String::from)
            .chain([format!("{last_axle}l"), format!("{last_axle}r")])
        {
            torque.push(Series::line(
                format!("{label} {w}"),
                xy(r, "t_s", &format!("torque_nm_{w}"), 1e-3),
            ));
        }
    }
    // The reference path over the x range driven.
    let xs = runs.first().map(|(_, r)| col(r, "x_m")).unwrap_or_default();
    let (x0, x1) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    if x0.is_finite() && x1 > x0 {
        let path = scenario.reference_path();
        let pts = (0..=400)
            .map(|i| {
                let p = path.point_at(x0 + (x1 - x0) * i as f64 / 400.0);
                (p.x_m, p.y_m)
            })
            .collect();
        traj.push(Series::dashed("reference path", pts));
        // The lane edges the centre of mass must stay within: the path offset along its
        // normal by ± half the lane width.
        if let Some(hw) = lane_half_width_m(scenario) {
            for (name, side) in [("lane edge (left)", 1.0), ("lane edge (right)", -1.0)] {
                let edge = (0..=400)
                    .map(|i| {
                        let p = path.point_at(x0 + (x1 - x0) * i as f64 / 400.0);
                        let (s, c) = p.heading_rad.sin_cos();
                        (p.x_m - side * hw * s, p.y_m + side * hw * c)
                    })
                    .collect();
                traj.push(Series::dashed(name, edge));
            }
        }
    }
    vec![
        Chart {
            title: "(a) Speed".into(),
            x_label: "time [s]".into(),
            y_label: "u [km/h]".into(),
            series: speed,
            y_range: None,
        },
        Chart {
            title: "(b) Yaw rate".into(),
            x_label: "time [s]".into(),
            y_label: "r [deg/s]".into(),
            series: yaw,
            y_range: None,
        },
        Chart {
            title: "(c) Sideslip angle".into(),
            x_label: "time [s]".into(),
            y_label: "β [deg]".into(),
            series: beta,
            y_range: None,
        },
        Chart {
            title: "(d) Wheel torques, axle 1 and last axle".into(),
            x_label: "time [s]".into(),
            y_label: "T [kN·m]".into(),
            series: torque,
            y_range: None,
        },
        Chart {
            title: "(e) Trajectory".into(),
            x_label: "x [m]".into(),
            y_label: "y [m]".into(),
            series: traj,
            y_range: None,
        },
    ]
}

/// Half the lane width of a path-following course \[m\], for the lane edges of Fig. 11 (e)
/// and the "stayed in its lane" verdict: the smooth double lane change moves the vehicle by
/// one lane, so its lane is as wide as the offset (3.5 m, a motorway lane). `None` for other
/// maneuvers: the ISO 3888-1 course is judged by its cones against the vehicle body, not by
/// the path of the centre of mass.
pub fn lane_half_width_m(scenario: &Scenario) -> Option<f64> {
    match &scenario.maneuver {
        Maneuver::DoubleLaneChange(d) => Some(0.5 * d.lateral_offset_m.abs()),
        _ => None,
    }
}

/// The wear of the outer tire of each axle of a run, axle 1 first: outer to the turn the
/// first-axle steering made on the whole (left when it never steered).
pub fn outer_tires(r: &RunResult) -> Vec<WearReport> {
    let turn = Turn::from_sign(col(r, "delta1_rad").iter().sum::<f64>()).unwrap_or(Turn::Left);
    outer_wheels(&r.wear, turn)
}

/// Figs. 12–13 form: friction work of the outer tire of each axle, one bar per run.
pub fn wear_bars(runs: &[(&str, &RunResult)], title: &str) -> BarChart {
    let mut categories = Vec::new();
    let mut series = Vec::new();
    for (label, r) in runs {
        let outer = outer_tires(r);
        if categories.is_empty() {
            categories = outer.iter().map(|w| format!("axle {}", w.axle)).collect();
        }
        series.push((
            label.to_string(),
            outer.iter().map(|w| w.friction_work_j / 1e3).collect(),
        ));
    }
    BarChart {
        title: title.into(),
        x_label: "outer tire of".into(),
        y_label: "friction work [kJ]".into(),
        categories,
        series,
    }
}

/// The file names of one run's tables, with `suffix` in the names (empty for a single
/// run): the time series (`timeseries.csv`, `timeseries_SUFFIX.csv`), then the wear.
pub fn run_file_names(suffix: &str) -> [String; 2] {
    ["timeseries", "wear"].map(|base| {
        if suffix.is_empty() {
            format!("{base}.csv")
        } else {
            format!("{base}_{suffix}.csv")
        }
    })
}

/// The file names and texts of one run's tables, named as [`run_file_names`] says: the time
/// series, then the wear.
pub fn run_files(r: &RunResult, suffix: &str) -> [(String, String); 2] {
    let [series, wear] = run_file_names(suffix);
    [
        (series, timeseries_csv(&r.timeseries)),
        (wear, wear_csv(&r.wear)),
    ]
}

/// The file names and texts of the plots of one or more runs: `fig11.svg` and
/// `wear_outer.svg`. A plot that cannot be drawn is an
/// error naming its file in `dir`.
pub fn run_plots(
    dir: &Path,
    runs: &[(&str, &RunResult)],
    scenario: &Scenario,
) -> Result<[(String, String); 2], OutputError> {
    let content = |name: &str| {
        let path = dir.join(name);
        move |message| OutputError::Content { path, message }
    };
    let fig = "fig11.svg";
    let fig_svg =
        render_panels_svg(&fig11_charts(runs, scenario), 1, 900, 2300).map_err(content(fig))?;
    let bars = "wear_outer.svg";
    let bars_svg = render_bars_svg(
        &wear_bars(
            runs,
            &format!("Outer-tire friction work per axle, {}", scenario.name),
        ),
        900,
        480,
    )
    .map_err(content(bars))?;
    Ok([(fig.into(), fig_svg), (bars.into(), bars_svg)])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The time-series text has been `ryu`'s since its first version; the faster formatter
    /// must give the same bytes for every finite value: the boundaries of the plain and the
    /// exponent form, exact integers, subnormals, the extremes and a spread of bit patterns.
    #[test]
    fn the_fast_shortest_decimal_is_ryus() {
        let (mut fast, mut float) = (zmij::Buffer::new(), ryu::Buffer::new());
        let mut values = vec![
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 3.0,
            5e-324,
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            0.1,
            1.0 / 3.0,
        ];
        for e in -30..=30 {
            let p = 10f64.powi(e);
            values.extend([p, -p, p * 1.5, p.next_up(), p.next_down(), 123456789.0 * p]);
        }
        // A reproducible spread over all exponents (a 64-bit LCG over the bit patterns).
        let mut bits: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..200_000 {
            bits = bits
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            values.push(f64::from_bits(bits));
            // Values of simulation size: a few digits' magnitude either side of 1.
            values.push(f64::from_bits(bits >> 12 | 0x3F00_0000_0000_0000));
        }
        for v in values.into_iter().filter(|v| v.is_finite()) {
            let expected = ryu::Buffer::new().format_finite(v).to_string();
            assert_eq!(shortest(v, &mut fast, &mut float), expected, "{v:e}");
        }
    }
}

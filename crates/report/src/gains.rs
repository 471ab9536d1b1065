//! The gains table against speed: steady-state gains of the uncontrolled linear model (paper
//! Fig. 2, eqs. (7), (10), (11)) and the feed-forward gains G_ff1, G_ff2 (Fig. 5, eqs. (9),
//! (12)); written as `gains.csv` and plotted as `gains.svg`.

use std::path::{Path, PathBuf};

use multiaxle_control::Controller;
use multiaxle_core::LinearVehicle;

use crate::plot::{render_panels_svg, Chart, Series};
use multiaxle_output::{write_atomic, OutputError};

/// One row of the gains table (SI units; speed also in km/h).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GainsRow {
    /// Speed \[km/h\].
    pub speed_kmh: f64,
    /// Uncontrolled steady yaw-rate gain r/δ_f \[1/s\], eq. (10) with G = 0.
    pub yaw_gain: f64,
    /// Uncontrolled steady sideslip gain β/δ_f \[–\], eq. (7) with G = 0.
    pub sideslip_gain: f64,
    /// Kinematic ("neutral steer") reference u / L_1k \[1/s\], eq. (11).
    pub yaw_gain_neutral: f64,
    /// G_ff1 \[N·m/rad\], eq. (9).
    pub g_ff1: f64,
    /// G_ff2 \[N·m/rad\], eq. (12).
    pub g_ff2: f64,
    /// Whether the free linear motion is stable at this speed.
    pub stable: bool,
    /// The controller's feed-forward and feedback gains at this speed, when a controller
    /// was given.
    pub control: Option<ControlGains>,
}

/// The controller's gains at one speed (SPEC §4; Figs. 7–8 and the LQR schedule).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlGains {
    /// Gain relation r12 of G_ff1 and G_ff2 \[–\].
    pub r12: f64,
    /// Fuzzy weight a \[–\], eq. (13).
    pub weight_a: f64,
    /// Blended feed-forward gain G_ff = a G_ff1 + (1 − a) G_ff2 \[N·m/rad\] (G_ff1 guarded).
    pub g_ff: f64,
    /// Steady yaw-rate gain of the reference model with G_ff \[1/s\] (Fig. 8).
    pub yaw_gain_ff: f64,
    /// Steady sideslip gain of the reference model with G_ff \[–\] (Fig. 8).
    pub sideslip_gain_ff: f64,
    /// Scheduled LQR gain on Δβ \[N·m/rad\].
    pub lqr_k_beta: f64,
    /// Scheduled LQR gain on Δr \[N·m·s/rad\].
    pub lqr_k_r: f64,
}

/// Parses a speed range `START:STOP:STEP` in km/h (inclusive of STOP within rounding).
pub fn parse_speed_range(text: &str) -> Result<Vec<f64>, String> {
    let parts: Vec<&str> = text.split(':').collect();
    let [a, b, c] = parts.as_slice() else {
        return Err(format!(
            "speed range `{text}`: expected START:STOP:STEP in km/h, e.g. 5:120:1"
        ));
    };
    let num = |s: &str, what: &str| -> Result<f64, String> {
        s.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("speed range `{text}`: {what} `{s}` is not a number"))
    };
    let (start, stop, step) = (num(a, "START")?, num(b, "STOP")?, num(c, "STEP")?);
    if start <= 0.0 {
        return Err(format!(
            "speed range `{text}`: START must be > 0 km/h (the linear model divides by speed)"
        ));
    }
    if stop < start {
        return Err(format!("speed range `{text}`: STOP must be ≥ START"));
    }
    if step <= 0.0 {
        return Err(format!("speed range `{text}`: STEP must be > 0"));
    }
    let n = ((stop - start) / step + 1e-9).floor() as usize;
    if n > 100_000 {
        return Err(format!("speed range `{text}`: more than 100000 speeds"));
    }
    Ok((0..=n).map(|i| start + i as f64 * step).collect())
}

/// Computes the table at the given speeds \[km/h\] (each > 0), with the controller's columns
/// when `controller` is given.
pub fn gains_table(
    vehicle: &LinearVehicle,
    controller: Option<&Controller>,
    speeds_kmh: &[f64],
) -> Vec<GainsRow> {
    speeds_kmh
        .iter()
        .filter_map(|&kmh| {
            let u = kmh / 3.6;
            let ss = vehicle.state_space(u)?;
            Some(GainsRow {
                speed_kmh: kmh,
                yaw_gain: ss.yaw_gain(0.0),
                sideslip_gain: ss.sideslip_gain(0.0),
                yaw_gain_neutral: vehicle.neutral_yaw_gain(u),
                g_ff1: vehicle.g_ff1(u)?,
                g_ff2: vehicle.g_ff2(u)?,
                stable: ss.is_stable(),
                control: controller
                    .and_then(|c| c.gains_at(u))
                    .map(|g| ControlGains {
                        r12: g.feed_forward.r12,
                        weight_a: g.feed_forward.weight_a,
                        g_ff: g.feed_forward.g_ff,
                        yaw_gain_ff: g.yaw_gain_ff,
                        sideslip_gain_ff: g.sideslip_gain_ff,
                        lqr_k_beta: g.lqr_k_beta,
                        lqr_k_r: g.lqr_k_r,
                    }),
            })
        })
        .collect()
}

/// The CSV text of the table; the controller's columns follow when the rows have them.
pub fn gains_csv(rows: &[GainsRow]) -> Result<String, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec![
        "speed_kmh",
        "yaw_gain",
        "sideslip_gain",
        "yaw_gain_neutral",
        "g_ff1",
        "g_ff2",
        "stable",
    ];
    let with_control = rows.iter().all(|r| r.control.is_some()) && !rows.is_empty();
    if with_control {
        header.extend([
            "r12",
            "weight_a",
            "g_ff",
            "yaw_gain_ff",
            "sideslip_gain_ff",
            "lqr_k_beta",
            "lqr_k_r",
        ]);
    }
    w.write_record(&header).map_err(|e| e.to_string())?;
    let f = |v: f64| format!("{v:.9e}");
    for r in rows {
        let mut rec = vec![
            format!("{}", r.speed_kmh),
            f(r.yaw_gain),
            f(r.sideslip_gain),
            f(r.yaw_gain_neutral),
            f(r.g_ff1),
            f(r.g_ff2),
            (r.stable as u8).to_string(),
        ];
        if let (true, Some(c)) = (with_control, r.control) {
            rec.extend(
                [
                    c.r12,
                    c.weight_a,
                    c.g_ff,
                    c.yaw_gain_ff,
                    c.sideslip_gain_ff,
                    c.lqr_k_beta,
                    c.lqr_k_r,
                ]
                .map(f),
            );
        }
        w.write_record(&rec).map_err(|e| e.to_string())?;
    }
    String::from_utf8(w.into_inner().map_err(|e| e.to_string())?).map_err(|e| e.to_string())
}

/// The fuzzy weight surface a(r12, speed) on the grid r12 = −1, −0.9, …, 1 and speed 0, 5,
/// …, 120 km/h (Fig. 7): rows of (r12, speed_kmh, weight_a).
pub fn fuzzy_surface(controller: &Controller) -> Vec<(f64, f64, f64)> {
    let mut out = Vec::new();
    for i in 0..=20 {
        let r12 = -1.0 + 0.1 * i as f64;
        for j in 0..=24 {
            let kmh = 5.0 * j as f64;
            out.push((r12, kmh, controller.fuzzy_weight(r12, kmh)));
        }
    }
    out
}

/// `fuzzy_surface.csv` text.
pub fn fuzzy_surface_csv(surface: &[(f64, f64, f64)]) -> String {
    let mut s = String::from("r12,speed_kmh,weight_a\n");
    for (r12, kmh, a) in surface {
        s.push_str(&format!("{r12:.1},{kmh},{a:.9}\n"));
    }
    s
}

/// Fig. 7 as lines: a against speed for r12 = −1, −0.25, 0, 0.25, 1.
pub fn fuzzy_surface_chart(controller: &Controller) -> Chart {
    let series = [-1.0, -0.25, 0.0, 0.25, 1.0]
        .iter()
        .map(|&r12| {
            Series::line(
                format!("r12 = {r12:+.1}"),
                (0..=120)
                    .map(|kmh| (kmh as f64, controller.fuzzy_weight(r12, kmh as f64)))
                    .collect(),
            )
        })
        .collect();
    Chart {
        title: "Fuzzy weight a(r12, speed) (Fig. 7)".into(),
        x_label: "speed [km/h]".into(),
        y_label: "weight a [–]".into(),
        series,
        y_range: Some((0.0, 1.0)),
    }
}

/// The charts of Fig. 2 (yaw and sideslip gains with the neutral-steer line) and Fig. 5
/// (G_ff1, G_ff2).
pub fn gains_charts(rows: &[GainsRow], vehicle_name: &str) -> Vec<Chart> {
    let col =
        |f: fn(&GainsRow) -> f64| rows.iter().map(|r| (r.speed_kmh, f(r))).collect::<Vec<_>>();
    let mut charts = vec![
        Chart {
            title: format!("Steady yaw-rate gain, {vehicle_name} (Fig. 2)"),
            x_label: "speed [km/h]".into(),
            y_label: "r / δ1 [1/s]".into(),
            series: vec![
                Series::line("uncontrolled (2-DOF)", col(|r| r.yaw_gain)),
                Series::dashed("neutral steer u/L1k", col(|r| r.yaw_gain_neutral)),
            ],
            y_range: None,
        },
        Chart {
            title: format!("Steady sideslip gain, {vehicle_name} (Fig. 2)"),
            x_label: "speed [km/h]".into(),
            y_label: "β / δ1 [–]".into(),
            series: vec![Series::line(
                "uncontrolled (2-DOF)",
                col(|r| r.sideslip_gain),
            )],
            y_range: None,
        },
        Chart {
            title: format!("Feed-forward gains, {vehicle_name} (Fig. 5)"),
            x_label: "speed [km/h]".into(),
            y_label: "G_ff [MN·m/rad]".into(),
            series: vec![
                Series::line("G_ff1 (sideslip target)", col(|r| r.g_ff1 / 1e6)),
                Series::line("G_ff2 (yaw-rate target)", col(|r| r.g_ff2 / 1e6)),
            ],
            y_range: None,
        },
    ];
    if rows.iter().all(|r| r.control.is_some()) && !rows.is_empty() {
        let ctl = |f: fn(&ControlGains) -> f64| {
            rows.iter()
                .filter_map(|r| r.control.as_ref().map(|c| (r.speed_kmh, f(c))))
                .collect::<Vec<_>>()
        };
        charts.push(Chart {
            title: format!("Yaw-rate gain with feed-forward, {vehicle_name} (Fig. 8)"),
            x_label: "speed [km/h]".into(),
            y_label: "r / δ1 [1/s]".into(),
            series: vec![
                Series::line("with feed-forward G_ff", ctl(|c| c.yaw_gain_ff)),
                Series::line("uncontrolled", col(|r| r.yaw_gain)),
                Series::dashed("neutral steer u/L1k", col(|r| r.yaw_gain_neutral)),
            ],
            y_range: None,
        });
        charts.push(Chart {
            title: format!("Sideslip gain with feed-forward, {vehicle_name} (Fig. 8)"),
            x_label: "speed [km/h]".into(),
            y_label: "β / δ1 [–]".into(),
            series: vec![
                Series::line("with feed-forward G_ff", ctl(|c| c.sideslip_gain_ff)),
                Series::line("uncontrolled", col(|r| r.sideslip_gain)),
            ],
            y_range: None,
        });
    }
    charts
}

/// Writes `dir/gains.csv` and `dir/gains.svg`, and with a controller `dir/fuzzy_surface.csv`
/// and `dir/fuzzy_surface.svg`; returns the paths written.
pub fn write_gains(
    dir: &Path,
    rows: &[GainsRow],
    controller: Option<&Controller>,
    vehicle_name: &str,
) -> Result<Vec<PathBuf>, OutputError> {
    let content = |path: &Path| {
        let path = path.to_path_buf();
        move |message| OutputError::Content { path, message }
    };
    let csv_path = dir.join("gains.csv");
    write_atomic(
        &csv_path,
        gains_csv(rows).map_err(content(&csv_path))?.as_bytes(),
    )?;
    let svg_path = dir.join("gains.svg");
    let charts = gains_charts(rows, vehicle_name);
    let svg = render_panels_svg(&charts, 1, 900, 500 * charts.len() as u32)
        .map_err(content(&svg_path))?;
    write_atomic(&svg_path, svg.as_bytes())?;
    let mut written = vec![csv_path, svg_path];
    if let Some(c) = controller {
        let path = dir.join("fuzzy_surface.csv");
        write_atomic(&path, fuzzy_surface_csv(&fuzzy_surface(c)).as_bytes())?;
        written.push(path);
        let path = dir.join("fuzzy_surface.svg");
        let svg =
            crate::plot::render_svg(&fuzzy_surface_chart(c), 900, 520).map_err(content(&path))?;
        write_atomic(&path, svg.as_bytes())?;
        written.push(path);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_ranges() {
        assert_eq!(parse_speed_range("5:7:1").unwrap(), vec![5.0, 6.0, 7.0]);
        assert_eq!(
            parse_speed_range("10:10.5:0.25").unwrap(),
            vec![10.0, 10.25, 10.5]
        );
        for bad in ["5:120", "0:10:1", "10:5:1", "5:10:0", "a:10:1"] {
            assert!(parse_speed_range(bad).is_err(), "{bad}");
        }
    }
}

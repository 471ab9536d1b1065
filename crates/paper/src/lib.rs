//! The paper's experiments and claims (SPEC §9), apart from rendering: every experiment
//! E1–E6 on a vehicle ([`run_experiments`] giving [`Experiments`], the runs shared out to
//! every core), the allocation and fault study beyond the paper ([`allocation`]), the claims
//! judged against the paper's text ([`claims`], [`Claim`]), and [`build`], which writes a
//! self-contained `report.html` (claims table first, then the figures in the paper's
//! order, assembled in [`html`]), `claims.json` and the CSV behind every figure in `data/`,
//! atomically. Charts and tables come from `multiaxle-report`.
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod allocation;
pub mod claims;
pub mod experiments;
pub mod html;
mod jobs;

use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::Arc;

use multiaxle_scenario::Scenario;
use multiaxle_sim::run::Outcome;
use multiaxle_sim::DesignCache;
use multiaxle_vehicle::{Vehicle, BUILTINS};

use multiaxle_output::{write_atomic, OutputError};
use multiaxle_report::gains::{fuzzy_surface_csv, gains_charts, gains_csv, GainsRow};
use multiaxle_report::plot::{
    render_bars_svg, render_svg_with_legend, BarChart, Chart, Legend, Series,
};
use multiaxle_report::run_outputs::{fig11_charts, timeseries_csv, wear_bars, wear_csv};

pub use claims::Claim;
pub use experiments::{run_experiments, ExperimentOptions, Experiments};
use html::{esc, table, Figure, Section};

/// Options of [`build`].
#[derive(Clone, Debug, PartialEq)]
pub struct PaperOptions {
    /// Output folder.
    pub out: PathBuf,
    /// Built-in vehicle name or vehicle file; the paper's vehicle by default.
    pub vehicle: String,
    /// Which runs.
    pub experiments: ExperimentOptions,
}

impl PaperOptions {
    /// The full report of the default vehicle into `out`.
    pub fn new(out: impl Into<PathBuf>) -> Self {
        Self {
            out: out.into(),
            vehicle: multiaxle_vehicle::DEFAULT_VEHICLE.to_string(),
            experiments: ExperimentOptions::default(),
        }
    }
}

/// What [`build`] produced.
#[derive(Clone, Debug)]
pub struct PaperOutput {
    /// The claims as judged.
    pub claims: Vec<Claim>,
    /// Every file written.
    pub written: Vec<PathBuf>,
}

/// Why the report could not be built.
#[derive(Debug, thiserror::Error)]
pub enum PaperError {
    /// The vehicle could not be loaded.
    #[error("vehicle: {0}")]
    Vehicle(String),
    /// An experiment could not run.
    #[error("{0}")]
    Experiment(#[from] experiments::ExperimentError),
    /// A file could not be written or drawn.
    #[error("{0}")]
    Output(#[from] OutputError),
}

/// Quotes a CSV field when it needs it.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The points of a line chart, long format: series, x, y.
pub fn chart_csv(c: &Chart) -> String {
    let mut s = format!(
        "series,{},{}\n",
        csv_field(&c.x_label),
        csv_field(&c.y_label)
    );
    for se in &c.series {
        let name = csv_field(&se.name);
        for (x, y) in &se.points {
            let _ = writeln!(s, "{name},{x:e},{y:e}");
        }
    }
    s
}

/// The values of a bar chart: category, then one column per series.
pub fn bars_csv(c: &BarChart) -> String {
    let mut s = csv_field(&c.x_label);
    for (name, _) in &c.series {
        s.push(',');
        s.push_str(&csv_field(&format!("{name} {}", c.y_label)));
    }
    s.push('\n');
    for (i, cat) in c.categories.iter().enumerate() {
        s.push_str(&csv_field(cat));
        for (_, v) in &c.series {
            let _ = write!(s, ",{:e}", v.get(i).copied().unwrap_or(f64::NAN));
        }
        s.push('\n');
    }
    s
}

/// Collects files to write and figures to show.
struct Writer {
    out: PathBuf,
    written: Vec<PathBuf>,
}

impl Writer {
    fn file(&mut self, rel: &str, text: &str) -> Result<String, OutputError> {
        let path = self.out.join(rel);
        write_atomic(&path, text.as_bytes())?;
        self.written.push(path);
        Ok(rel.to_string())
    }

    fn content(&self, rel: &str, message: String) -> OutputError {
        OutputError::Content {
            path: self.out.join(rel),
            message,
        }
    }

    /// A line-chart figure with its CSV in `data/<id>.csv`.
    fn line(
        &mut self,
        id: &str,
        chart: &Chart,
        caption: String,
        mut extra: Vec<String>,
    ) -> Result<Figure, OutputError> {
        let rel = format!("data/{id}.csv");
        let svg = render_svg_with_legend(chart, 1100, 460, Legend::Auto)
            .map_err(|m| self.content(&rel, m))?;
        let mut data = vec![self.file(&rel, &chart_csv(chart))?];
        data.append(&mut extra);
        Ok(Figure {
            id: id.into(),
            svg: strip_xml_prolog(&svg),
            caption,
            data,
        })
    }

    /// A bar-chart figure with its CSV in `data/<id>.csv`.
    fn bars(
        &mut self,
        id: &str,
        chart: &BarChart,
        caption: String,
        mut extra: Vec<String>,
    ) -> Result<Figure, OutputError> {
        let rel = format!("data/{id}.csv");
        let svg = render_bars_svg(chart, 1100, 430).map_err(|m| self.content(&rel, m))?;
        let mut data = vec![self.file(&rel, &bars_csv(chart))?];
        data.append(&mut extra);
        Ok(Figure {
            id: id.into(),
            svg: strip_xml_prolog(&svg),
            caption,
            data,
        })
    }
}

/// Inline SVG must not carry an XML declaration.
fn strip_xml_prolog(svg: &str) -> String {
    match svg.find("<svg") {
        Some(i) => svg[i..].to_string(),
        None => svg.to_string(),
    }
}

fn outcome_text(o: &Outcome) -> String {
    o.text()
}

fn f3(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.3}")
    } else {
        "—".into()
    }
}

fn f2(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.2}")
    } else {
        "—".into()
    }
}

/// Runs every experiment and writes the report into `options.out`. `progress` hears which
/// experiment starts (from several threads).
pub fn build(
    options: &PaperOptions,
    progress: &(dyn Fn(&str) + Sync),
) -> Result<PaperOutput, PaperError> {
    let vehicle = Vehicle::from_name_or_path(&options.vehicle)
        .map_err(|e| PaperError::Vehicle(e.to_string()))?;
    // One cache of driver gain designs for the experiments and the allocation study: their
    // lane changes are of one vehicle and one driver, so the study reuses the experiments'
    // designs (each bit for bit a fresh one: the report does not depend on the sharing).
    let designs = Arc::new(DesignCache::default());
    let ex = run_experiments(&vehicle, &options.experiments, &designs, progress)?;
    let study = allocation::run(&ex, &designs, progress)?;
    progress("judging the claims and writing the report");
    let claims = claims::evaluate(&ex);
    let mut w = Writer {
        out: options.out.clone(),
        written: Vec::new(),
    };
    let mut sections = sections(&ex, &mut w)?;
    // Beyond the paper's own experiments, before the vehicle's description.
    let at = sections.len().saturating_sub(1);
    sections.insert(at, allocation::section(&study, &mut w)?);
    let text = serde_json::to_string_pretty(&serde_json::json!({
        "vehicle": vehicle.name(),
        "claims": claims,
    }))
    .map_err(|e| w.content("claims.json", e.to_string()))?;
    w.file("claims.json", &text)?;
    let intro = vec![
        format!(
            "Reproduction of Shen, Gao and Xu, “Multi-axle vehicle dynamics stability control algorithm with all independent drive wheel”, on the vehicle {} ({}).",
            vehicle.name(),
            vehicle.spec.description
        ),
        "Each claim of the paper is tested as stated in the table; a claim that our model does not reproduce is reported as such, with what we saw. No experiment was changed to make a claim pass.".into(),
    ];
    let page = html::page(
        "multiaxle — the paper, figure by figure",
        &intro,
        &claims,
        &sections,
    );
    w.file("report.html", &page)?;
    Ok(PaperOutput {
        claims,
        written: w.written,
    })
}

fn gains_col(rows: &[GainsRow], f: impl Fn(&GainsRow) -> Option<f64>) -> Vec<(f64, f64)> {
    rows.iter()
        .filter_map(|r| f(r).map(|y| (r.speed_kmh, y)))
        .collect()
}

fn sections(ex: &Experiments, w: &mut Writer) -> Result<Vec<Section>, OutputError> {
    let name = ex.vehicle.name().to_string();
    let gains_file = w.file(
        "data/gains.csv",
        &gains_csv(&ex.gains).map_err(|m| w.content("data/gains.csv", m))?,
    )?;
    let base = gains_charts(&ex.gains, &name);
    Ok(vec![
        fig2_section(ex, w, &base, &gains_file)?,
        fig5_section(ex, w, &base, &gains_file)?,
        fig7_section(ex, w)?,
        fig8_section(ex, w, &base, &gains_file)?,
        fig11_section(ex, w)?,
        // Figs. 12–13.
        wear_section(ex, w)?,
        beyond_section(ex, w)?,
        vehicle_section(&ex.vehicle),
    ])
}

/// Fig. 2: the linear model's steady-state gains with the plant's measured points.
fn fig2_section(
    ex: &Experiments,
    w: &mut Writer,
    base: &[Chart],
    gains_file: &str,
) -> Result<Section, OutputError> {
    let lin = ex.vehicle.linear();
    let mut plant_csv = String::from(
        "speed_kmh,delta1_rad,yaw_gain_per_s,sideslip_gain,ay_mps2,yaw_drift,linear_yaw_gain_per_s,linear_sideslip_gain,outcome\n",
    );
    for p in &ex.plant_points {
        let _ = writeln!(
            plant_csv,
            "{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{}",
            p.speed_kmh,
            p.delta1_rad,
            p.yaw_gain,
            p.sideslip_gain,
            p.ay_mps2,
            p.yaw_drift,
            p.linear_yaw_gain,
            p.linear_sideslip_gain,
            csv_field(&outcome_text(&p.outcome))
        );
    }
    let plant_file = w.file("data/fig02_plant_points.csv", &plant_csv)?;
    let plant_pts = |f: fn(&experiments::PlantPoint) -> f64| {
        ex.plant_points
            .iter()
            .map(|p| (p.speed_kmh, f(p)))
            .collect::<Vec<_>>()
    };
    let mut fig2a = base[0].clone();
    fig2a.title = "Fig. 2 (a) Steady yaw-rate gain, uncontrolled".into();
    fig2a.series.push(Series::points(
        "plant, measured (constant δ1, M-drive)",
        plant_pts(|p| p.yaw_gain),
    ));
    let mut fig2b = base[1].clone();
    fig2b.title = "Fig. 2 (b) Steady sideslip gain, uncontrolled".into();
    fig2b.series.push(Series::points(
        "plant, measured (constant δ1, M-drive)",
        plant_pts(|p| p.sideslip_gain),
    ));
    let above = claims::above_neutral_from_kmh(ex);
    let k = lin.stability_factor_s2_per_m2();
    let pts_text = ex
        .plant_points
        .iter()
        .map(|p| format!("{:.0}", p.speed_kmh))
        .collect::<Vec<_>>()
        .join(", ");
    let max_ay = ex
        .plant_points
        .iter()
        .map(|p| p.ay_mps2.abs())
        .fold(0.0, f64::max);
    let max_drift = ex
        .plant_points
        .iter()
        .map(|p| p.yaw_drift)
        .fold(0.0, f64::max);
    Ok(Section {
        id: "fig2".into(),
        title: "Fig. 2 — steady-state gains of the uncontrolled vehicle".into(),
        paragraphs: vec![
            format!(
                "Lines: the linear 2-DOF model (SPEC §3, eqs. (7), (10)) with the neutral-steer reference u/L_1k (eq. (11)). Stability factor K = {k:.3e} s²/m² ({}); the yaw gain lies above u/L_1k from {} km/h on.",
                if k < 0.0 { "oversteer" } else { "understeer" },
                above.map_or("—".into(), |s| format!("{s:.0}"))
            ),
            format!(
                "Points: the nonlinear plant (UA tires, suspension, load transfer) measured at {pts_text} km/h: a constant first-axle angle δ1 (at most 1°, aiming at 0.05 g) held open loop at constant speed with the M-drive for {:.0} s; the values are means over the last {:.0} s divided by the mean δ1. Largest |a_y| {:.2} m/s², largest change of r between the two halves of the window {:.2} %.",
                12.0, 3.0, max_ay, 100.0 * max_drift
            ),
        ],
        figures: vec![
            w.line(
                "fig02a",
                &fig2a,
                "Yaw-rate gain r/δ1 against speed: model, neutral steer and plant points.".into(),
                vec![gains_file.to_string(), plant_file.clone()],
            )?,
            w.line(
                "fig02b",
                &fig2b,
                "Sideslip gain β/δ1 against speed: model and plant points.".into(),
                vec![gains_file.to_string(), plant_file.clone()],
            )?,
        ],
        html: String::new(),
    })
}

/// Fig. 5: the feed-forward gains with the speeds where their product changes sign.
fn fig5_section(
    ex: &Experiments,
    w: &mut Writer,
    base: &[Chart],
    gains_file: &str,
) -> Result<Section, OutputError> {
    let mut fig5 = base[2].clone();
    fig5.title =
        "Fig. 5 Feed-forward gains G_ff1 (sideslip target) and G_ff2 (yaw-rate target)".into();
    let ys: Vec<f64> = fig5
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .filter(|v| v.is_finite())
        .collect();
    let (lo, hi) = ys
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    for c in &ex.gff_sign_changes_kmh {
        fig5.series.push(Series::dashed(
            format!("G_ff1·G_ff2 changes sign at {c:.1} km/h"),
            vec![(*c, lo), (*c, hi)],
        ));
    }
    Ok(Section {
        id: "fig5".into(),
        title: "Fig. 5 — feed-forward gains".into(),
        paragraphs: vec![format!(
            "G_ff1 (eq. (9)) makes the steady sideslip gain l_k/L_1k, G_ff2 (eq. (12)) makes the steady yaw gain u/L_1k. Their product changes sign at {} km/h (the paper: about 33 km/h).",
            if ex.gff_sign_changes_kmh.is_empty() {
                "no speed in 1–120".to_string()
            } else {
                ex.gff_sign_changes_kmh
                    .iter()
                    .map(|c| format!("{c:.2}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        )],
        figures: vec![w.line(
            "fig05",
            &fig5,
            "G_ff1 and G_ff2 in MN·m per rad of δ1 against speed.".into(),
            vec![gains_file.to_string()],
        )?],
        html: String::new(),
    })
}

/// Fig. 7: the fuzzy weight of the two feed-forward targets.
fn fig7_section(ex: &Experiments, w: &mut Writer) -> Result<Section, OutputError> {
    let fuzzy_file = w.file(
        "data/fig07_fuzzy_surface.csv",
        &fuzzy_surface_csv(&ex.fuzzy),
    )?;
    let fig7 = Chart {
        title: "Fig. 7 Fuzzy weight a(r12, speed), one line per r12".into(),
        x_label: "speed [km/h]".into(),
        y_label: "weight a [–]".into(),
        series: [-1.0, -0.3, 0.0, 0.3, 1.0]
            .iter()
            .map(|&q| {
                Series::line(
                    format!("r12 = {q:+.1}"),
                    ex.fuzzy
                        .iter()
                        .filter(|p| (p.0 - q).abs() < 1e-9)
                        .map(|p| (p.1, p.2))
                        .collect(),
                )
            })
            .collect(),
        y_range: Some((0.0, 1.0)),
    };
    Ok(Section {
        id: "fig7".into(),
        title: "Fig. 7 — fuzzy weight of the two feed-forward targets".into(),
        paragraphs: vec!["Mamdani inference of Table 1 (SPEC §4) on the grid r12 = −1 … 1 (step 0.1) × 0 … 120 km/h (step 5); a weights G_ff1 (sideslip) against G_ff2 (yaw rate). The full grid is in the CSV.".into()],
        figures: vec![w.line(
            "fig07",
            &fig7,
            "a against speed for five values of the gain relation r12.".into(),
            vec![fuzzy_file],
        )?],
        html: String::new(),
    })
}

/// Fig. 8: the steady-state gains with the feed-forward yaw moment.
fn fig8_section(
    ex: &Experiments,
    w: &mut Writer,
    base: &[Chart],
    gains_file: &str,
) -> Result<Section, OutputError> {
    let mut fig8a = base[3].clone();
    fig8a.title = "Fig. 8 (a) Steady yaw-rate gain with feed-forward".into();
    let mut fig8b = base[4].clone();
    fig8b.title = "Fig. 8 (b) Steady sideslip gain with feed-forward".into();
    let weight = gains_col(&ex.gains, |r| r.control.map(|c| c.weight_a));
    let _ = weight;
    Ok(Section {
        id: "fig8".into(),
        title: "Fig. 8 — steady-state gains with the feed-forward yaw moment".into(),
        paragraphs: vec!["The reference model (eqs. (14)–(16)): the 2-DOF model with M_z = G_ff·δ1, G_ff = a·G_ff1 + (1 − a)·G_ff2 with the fuzzy a at each speed.".into()],
        figures: vec![
            w.line("fig08a", &fig8a, "Yaw-rate gain with and without feed-forward, and the neutral-steer reference.".into(), vec![gains_file.to_string()])?,
            w.line("fig08b", &fig8b, "Sideslip gain with and without feed-forward.".into(), vec![gains_file.to_string()])?,
        ],
        html: String::new(),
    })
}

/// The settings where the E-drive wins a different set of E5 counts than by default, as text.
fn counts_moved(ex: &Experiments) -> String {
    let base = ex
        .dlc
        .iter()
        .find(|d| d.default_driver)
        .map(|d| claims::counts_won(&d.edrive, &d.mdrive));
    let moved: Vec<String> = ex
        .dlc
        .iter()
        .filter(|d| !d.default_driver)
        .filter(|d| Some(claims::counts_won(&d.edrive, &d.mdrive)) != base)
        .map(|d| {
            format!(
                "{} (smaller on: {}; E-drive {})",
                d.variant.label,
                claims::counts_won(&d.edrive, &d.mdrive),
                outcome_text(&d.edrive.summary.outcome)
            )
        })
        .collect();
    if moved.is_empty() {
        "in no setting".into()
    } else {
        moved.join("; ")
    }
}

fn fig11_section(ex: &Experiments, w: &mut Writer) -> Result<Section, OutputError> {
    let (mut figures, mut paragraphs, mut html) = (Vec::new(), Vec::new(), String::new());
    if let Some(d) = ex.dlc.iter().find(|d| d.default_driver) {
        fig11_default_run(ex, d, w, &mut figures, &mut paragraphs, &mut html)?;
    }
    html.push_str(&fig11_numbers(ex, w)?);
    Ok(Section {
        id: "fig11".into(),
        title: "Fig. 11 — double lane change, 80 km/h, μ 0.4".into(),
        paragraphs,
        figures,
        html,
    })
}

/// The default driver's lane change of Fig. 11: its time series, the five panels, the
/// setting in words and the replay.
fn fig11_default_run(
    ex: &Experiments,
    d: &experiments::DlcRun,
    w: &mut Writer,
    figures: &mut Vec<Figure>,
    paragraphs: &mut Vec<String>,
    html: &mut String,
) -> Result<(), OutputError> {
    let sc: &Scenario = &ex.dlc_scenario;
    let te = w.file(
        "data/fig11_timeseries_edrive.csv",
        &timeseries_csv(&d.edrive.timeseries),
    )?;
    let tm = w.file(
        "data/fig11_timeseries_mdrive.csv",
        &timeseries_csv(&d.mdrive.timeseries),
    )?;
    let charts = fig11_charts(&[("E-drive", &d.edrive), ("M-drive", &d.mdrive)], sc);
    let captions = [
        "Forward speed: the M-drive follows the E-drive's speed trace (Fig. 11 (a)).",
        "Yaw rate of both drives and the reference model's r_d (from the E-drive run).",
        "Body sideslip angle β of both drives and the reference β_d.",
        "Wheel torques of axle 1 and axle 8, left and right: the E-drive splits them to make the yaw moment; the M-drive drives every wheel with the same torque, so its four lines lie on top of each other (the last drawn, 8r, shows).",
        "Path of the CG against the reference path and the lane edges (the path ± half the lane width, 1.75 m: the lane change moves the vehicle by one 3.5 m lane), y to the left.",
    ];
    let letters = ["a", "b", "c", "d", "e"];
    for (i, mut c) in charts.into_iter().enumerate() {
        c.title = format!("Fig. 11 {c_title}", c_title = c.title);
        figures.push(w.line(
            &format!("fig11{}", letters[i]),
            &c,
            captions[i].into(),
            vec![te.clone(), tm.clone()],
        )?);
    }
    let st = &sc.steering;
    paragraphs.push(format!(
        "{}: μ = 0.4, lane offset 3.5 m, the paper's speed procedure (pedal until 80 km/h, then held). Driver: the model-based optimal preview driver (linear-quadratic preview control after Sharp, Casanova & Symonds 2000 and Sharp & Valtetsiotis 2001; its gains come from the vehicle's own linear model at the current speed), with one set of human parameters for every vehicle, chosen on the uncontrolled vehicles' lane change on μ 0.8 before any E/M comparison — preview horizon {} s, reaction delay {} s, neuromuscular lag {} s, steering ratio {}. The M-drive run follows the E-drive run's speed trace so that both are compared at the same speed (the paper's Fig. 11 (a)). A run that spins (|β| > 0.5 rad) or leaves the course (more than 10 m from the path) stops there: that is a result, not an error.",
        sc.description, experiments::driver_preview_s(sc), st.reaction_delay_s, st.neuromuscular_lag_s, st.steering_ratio
    ));
    paragraphs.push(format!(
        "E-drive: {}. M-drive: {}.",
        outcome_text(&d.edrive.summary.outcome),
        outcome_text(&d.mdrive.summary.outcome)
    ));
    html.push_str(&fig11_replay(ex, d, w)?);
    Ok(())
}

/// The numbers of every E5 driver and motor setting: the table, its CSV and the verdicts.
fn fig11_numbers(ex: &Experiments, w: &mut Writer) -> Result<String, OutputError> {
    let mut rows = Vec::new();
    let mut sens_csv = String::from("setting,preview_time_s,motor_factor,driver_internal_model,default_driver,controller,outcome,max_yaw_rate_error_radps,rms_yaw_rate_error_radps,max_abs_sideslip_deg,max_lateral_error_m,rms_lateral_error_m,min_speed_kmh,edrive_better_on_every_count\n");
    for d in &ex.dlc {
        let better = claims::edrive_better(&d.edrive, &d.mdrive);
        for (label, r) in [("E-drive", &d.edrive), ("M-drive", &d.mdrive)] {
            let s = &r.summary;
            rows.push(vec![
                d.variant.label.clone(),
                label.into(),
                outcome_text(&s.outcome),
                f3(s.max_yaw_rate_error_radps),
                f3(s.rms_yaw_rate_error_radps),
                f2(s.max_abs_sideslip_rad.to_degrees()),
                f2(s.max_lateral_error_m.unwrap_or(f64::NAN)),
                f2(s.rms_lateral_error_m.unwrap_or(f64::NAN)),
                f2(s.min_speed_mps * 3.6),
                if label == "E-drive" {
                    if better { "yes" } else { "no" }.into()
                } else {
                    String::new()
                },
            ]);
            let _ = writeln!(
                sens_csv,
                "{},{},{},{:?},{},{},{},{:e},{:e},{:e},{:e},{:e},{:e},{}",
                csv_field(&d.variant.label),
                d.preview_time_s,
                d.variant.motor_factor,
                d.variant.internal_model,
                d.default_driver,
                label,
                csv_field(&outcome_text(&s.outcome)),
                s.max_yaw_rate_error_radps,
                s.rms_yaw_rate_error_radps,
                s.max_abs_sideslip_rad.to_degrees(),
                s.max_lateral_error_m.unwrap_or(f64::NAN),
                s.rms_lateral_error_m.unwrap_or(f64::NAN),
                s.min_speed_mps * 3.6,
                better
            );
        }
    }
    let sens_file = w.file("data/fig11_driver_preview_sensitivity.csv", &sens_csv)?;
    let verdicts: Vec<String> = ex
        .dlc
        .iter()
        .map(|d| {
            format!(
                "{}: {} (smaller on: {})",
                d.variant.label,
                if claims::edrive_better(&d.edrive, &d.mdrive) {
                    "E-drive better on every count"
                } else {
                    "E-drive not better on every count"
                },
                claims::counts_won(&d.edrive, &d.mdrive)
            )
        })
        .collect();
    let changes = |only_preview: bool| {
        let v: Vec<bool> = ex
            .dlc
            .iter()
            .filter(|d| !only_preview || d.variant.is_preview_only())
            .map(|d| claims::edrive_better(&d.edrive, &d.mdrive))
            .collect();
        v.iter().any(|b| *b) && v.iter().any(|b| !*b)
    };
    let mut html = String::new();
    let _ = write!(
        html,
        "<h3 id=\"fig11-numbers\">E-drive against M-drive, and what nobody published</h3>\
         <div class=\"note\">{}</div>{}<p>Errors are against the reference model (eq. (16)); the lateral error is the CG's distance from the reference path. Data: <a href=\"{f}\"><code>{f}</code></a>.</p>",
        esc(&format!(
            "The same lane change with one unpublished parameter changed at a time (the driver's preview horizon ±30 %, a driver whose internal model is the E-drive's reference model — the vehicle as if the controller's whole feed-forward were delivered, which the motors cannot do at 80 km/h — instead of the vehicle itself, motors of half and twice the peak torque and power): {}. {} {}",
            verdicts.join("; "),
            if changes(true) {
                "The verdict of E5 changes with the preview horizon: it is a property of driver and controller together, not of the controller alone."
            } else {
                "The verdict is the same over the preview horizons; the numbers move with it."
            },
            if changes(false) {
                "Some other setting changes the verdict: read it as conditional on that parameter.".to_string()
            } else {
                format!("No setting tried turns the verdict into \"better on every count\"; what the E-drive wins does move: {}.", counts_moved(ex))
            }
        )),
        table(
            &["setting", "drive", "outcome", "max |r − r_d| [rad/s]", "RMS r − r_d [rad/s]", "max |β| [deg]", "max lateral error [m]", "RMS lateral error [m]", "min speed [km/h]", "E-drive better on every count"],
            &rows
        ),
        f = esc(&sens_file),
    );
    Ok(html)
}

/// The animated replay of the Fig. 11 lane change (both drives) as its own page in `data/`,
/// shown in a frame beside Fig. 11 (e) and linked: the report page itself stays free of
/// scripts, the replay page carries its own.
fn fig11_replay(
    ex: &Experiments,
    d: &experiments::DlcRun,
    w: &mut Writer,
) -> Result<String, OutputError> {
    use multiaxle_report::replay::{replay_html, ReplayRun};
    const REL: &str = "data/fig11_replay.html";
    let stopped = |r: &multiaxle_sim::run::RunResult| {
        r.summary
            .outcome
            .stopped_at()
            .map(|(t, why)| (t, why.to_string()))
    };
    let (se, sm) = (stopped(&d.edrive), stopped(&d.mdrive));
    let runs = [
        ReplayRun {
            label: "E-drive",
            timeseries: &d.edrive.timeseries,
            stopped: se.as_ref().map(|(t, s)| (*t, s.as_str())),
            cones_hit: &d.edrive.summary.cones_hit,
        },
        ReplayRun {
            label: "M-drive",
            timeseries: &d.mdrive.timeseries,
            stopped: sm.as_ref().map(|(t, s)| (*t, s.as_str())),
            cones_hit: &d.mdrive.summary.cones_hit,
        },
    ];
    let title = format!(
        "Fig. 11 double lane change on {}: E-drive (solid) and M-drive (ghost)",
        ex.vehicle.name()
    );
    let page = replay_html(&title, &runs, &ex.vehicle, Some(&ex.dlc_scenario))
        .map_err(|m| w.content(REL, m))?;
    let rel = w.file(REL, &page)?;
    Ok(format!(
        "<h3 id=\"fig11-replay\">Replay of the lane change</h3>\
         <iframe title=\"Replay of the Fig. 11 lane change\" src=\"{r}\" width=\"1120\" height=\"720\" style=\"border:1px solid #ccc\"></iframe>\
         <p>The lane change of Fig. 11 (e) from above, both drives at once (the M-drive as a ghost): wheels at their steer angles, green for drive and red for brake torque, arrows for the tire forces. Press Play or space; ←/→ step one sample, ↑/↓ change the speed. If the frame stays empty (some browsers block local frames), open <a href=\"{r}\"><code>{r}</code></a> on its own. Any run folder of <code>multiaxle simulate</code> gets the same page with <code>multiaxle replay RUN_DIR</code>.</p>",
        r = esc(&rel)
    ))
}

fn case_name(c: &experiments::StepCase) -> String {
    format!("{:.0} km/h, μ {}", c.speed_kmh, c.mu)
}

fn wear_section(ex: &Experiments, w: &mut Writer) -> Result<Section, OutputError> {
    let mut figures = Vec::new();
    let ids = [
        ("fig12a", "Fig. 12 (a)"),
        ("fig12b", "Fig. 12 (b)"),
        ("fig13a", "Fig. 13 (a)"),
        ("fig13b", "Fig. 13 (b)"),
        ("wear_40kmh_mu04", "Not in the paper"),
        ("wear_60kmh_mu04", "Not in the paper"),
    ];
    let mut rows = Vec::new();
    for (c, (id, label)) in ex.steps.iter().zip(ids) {
        let tag = format!("step_{:.0}kmh_mu{:02.0}", c.speed_kmh, c.mu * 10.0);
        let we = w.file(
            &format!("data/{tag}_wear_edrive.csv"),
            &wear_csv(&c.edrive.wear),
        )?;
        let wm = w.file(
            &format!("data/{tag}_wear_mdrive.csv"),
            &wear_csv(&c.mdrive.wear),
        )?;
        let mut chart = wear_bars(
            &[("E-drive", &c.edrive), ("M-drive", &c.mdrive)],
            &format!(
                "{label}: outer-tire friction work per axle, step steer {}",
                case_name(c)
            ),
        );
        chart.x_label = "outer tire of axle".into();
        let ratio = claims::outer_ratio(c);
        figures.push(w.bars(
            id,
            &chart,
            format!(
                "Step steer {} ({} first-axle inner angle), {} s. Outer tire = right (left turn). E-drive total / M-drive total = {:.3}. E-drive {}; M-drive {}.",
                case_name(c),
                match &c.scenario.maneuver {
                    multiaxle_scenario::Maneuver::StepSteer { angle_rad, .. } => format!("{:.0}°", angle_rad.to_degrees()),
                    _ => "?".into(),
                },
                c.scenario.duration_s,
                ratio,
                outcome_text(&c.edrive.summary.outcome),
                outcome_text(&c.mdrive.summary.outcome),
            ),
            vec![we, wm],
        )?);
        let (e, m) = (claims::outer_work(&c.edrive), claims::outer_work(&c.mdrive));
        let mut row = vec![case_name(c)];
        for (a, b) in e.iter().zip(&m) {
            row.push(format!("{:.0} / {:.0} ({:.2})", a / 1e3, b / 1e3, a / b));
        }
        row.push(format!("{ratio:.3}"));
        rows.push(row);
    }
    let n = ex.vehicle.axles.len();
    let mut header: Vec<String> = vec!["case".into()];
    header.extend((1..=n).map(|i| format!("axle {i}")));
    header.push("E/M total".into());
    let header_ref: Vec<&str> = header.iter().map(String::as_str).collect();
    let html = format!(
        "<h3 id=\"wear-table\">E-drive against M-drive, outer tire per axle</h3><p>Each cell: E-drive / M-drive friction work [kJ] (E/M).</p>{}",
        table(&header_ref, &rows)
    );
    Ok(Section {
        id: "fig12-13".into(),
        title: "Figs. 12–13 — tire wear in step steers".into(),
        paragraphs: vec![
            "The paper's step steers: first-axle inner wheel 30° at 20 km/h, 15° at 40 km/h, 10° at 60 km/h, on μ 0.8 and 0.4 (Fig. 12: 20 km/h, (a) μ 0.8, (b) μ 0.4; Fig. 13: μ 0.8, (a) 40 km/h, (b) 60 km/h; the two μ 0.4 cases at 40 and 60 km/h are shown too). Open-loop steering, each drive with its own held pedal (the paper attributes the E-drive's lower wear at 60 km/h to its loss of speed, so the M-drive does not follow the E-drive's speed here).".into(),
            "Bars: friction work of the outer tire of each axle over the run, W_f = ∫|F_x V_sx + F_y V_sy| dt (SPEC §8, eq. (31)); the per-wheel CSVs also give the wear index of eq. (32).".into(),
        ],
        figures,
        html,
    })
}

fn beyond_section(ex: &Experiments, w: &mut Writer) -> Result<Section, OutputError> {
    let mut html = iso7401_html(ex, w)?;
    html.push_str(&sine_with_dwell_html(ex, w)?);
    html.push_str(&wear_comparison_html(ex, w)?);
    Ok(Section {
        id: "beyond".into(),
        title: "Beyond the paper: standard test metrics".into(),
        paragraphs: Vec::new(),
        figures: Vec::new(),
        html,
    })
}

/// The ISO 7401 step-steer metrics of every step steer: table and CSV.
fn iso7401_html(ex: &Experiments, w: &mut Writer) -> Result<String, OutputError> {
    let mut html = String::new();
    let mut rows = Vec::new();
    let mut csv = String::from("case,controller,outcome,response_time_s,peak_response_time_s,overshoot_pct,steady_yaw_gain_per_s\n");
    for c in &ex.steps {
        for (label, r) in [("E-drive", &c.edrive), ("M-drive", &c.mdrive)] {
            let s = &r.summary;
            match &s.step_response {
                Some(m) => {
                    rows.push(vec![
                        case_name(c),
                        label.into(),
                        outcome_text(&s.outcome),
                        f3(m.response_time_s),
                        m.peak_response_time_s.map_or("no peak".into(), f3),
                        format!("{:.1}", m.overshoot_pct),
                        f3(m.steady_yaw_gain_per_s),
                    ]);
                    let _ = writeln!(
                        csv,
                        "{},{label},{},{:e},{},{:e},{:e}",
                        csv_field(&case_name(c)),
                        csv_field(&outcome_text(&s.outcome)),
                        m.response_time_s,
                        m.peak_response_time_s
                            .map_or(String::new(), |v| format!("{v:e}")),
                        m.overshoot_pct,
                        m.steady_yaw_gain_per_s
                    );
                }
                None => {
                    rows.push(vec![
                        case_name(c),
                        label.into(),
                        outcome_text(&s.outcome),
                        "not measurable".into(),
                        String::new(),
                        String::new(),
                        String::new(),
                    ]);
                    let _ = writeln!(
                        csv,
                        "{},{label},{},,,,",
                        csv_field(&case_name(c)),
                        csv_field(&outcome_text(&s.outcome))
                    );
                }
            }
        }
    }
    let f = w.file("data/iso7401_step_metrics.csv", &csv)?;
    let _ = write!(
        html,
        "<h3 id=\"iso7401\">ISO 7401 step-steer metrics of the yaw rate</h3><p>Response time: from 50 % of the steer to 90 % of the steady yaw rate; peak response time: to the yaw-rate peak; overshoot over the steady value. Data: <a href=\"{f}\"><code>{f}</code></a>.</p>{}",
        table(&["case", "drive", "outcome", "response time [s]", "peak response time [s]", "overshoot [%]", "steady r/δ1 [1/s]"], &rows),
        f = esc(&f)
    );
    Ok(html)
}

/// The sine with dwell's FMVSS 126 yaw-stability ratios: table and CSV.
fn sine_with_dwell_html(ex: &Experiments, w: &mut Writer) -> Result<String, OutputError> {
    let mut html = String::new();
    let mut rows = Vec::new();
    let mut csv = String::from("controller,outcome,peak_yaw_rate_radps,ratio_at_1_00_s,ratio_at_1_75_s,passes_fmvss126_yaw_stability\n");
    for (label, r) in [("E-drive", &ex.sine.0), ("M-drive", &ex.sine.1)] {
        let s = &r.summary;
        match &s.sine_with_dwell {
            Some(m) => {
                let pass = m.ratio_at_1_00_s <= 0.35 && m.ratio_at_1_75_s <= 0.20;
                rows.push(vec![
                    label.into(),
                    outcome_text(&s.outcome),
                    f3(m.peak_yaw_rate_radps),
                    f3(m.ratio_at_1_00_s),
                    f3(m.ratio_at_1_75_s),
                    if pass { "yes" } else { "no" }.into(),
                ]);
                let _ = writeln!(
                    csv,
                    "{label},{},{:e},{:e},{:e},{pass}",
                    csv_field(&outcome_text(&s.outcome)),
                    m.peak_yaw_rate_radps,
                    m.ratio_at_1_00_s,
                    m.ratio_at_1_75_s
                );
            }
            None => {
                rows.push(vec![
                    label.into(),
                    outcome_text(&s.outcome),
                    "not measurable".into(),
                    String::new(),
                    String::new(),
                    "no".into(),
                ]);
                let _ = writeln!(
                    csv,
                    "{label},{},,,,false",
                    csv_field(&outcome_text(&s.outcome))
                );
            }
        }
    }
    let f = w.file("data/sine_with_dwell.csv", &csv)?;
    let _ = write!(
        html,
        "<h3 id=\"sine-with-dwell\">Sine with dwell (FMVSS 126 yaw-stability ratios)</h3><p>{}. Amplitude: 5 × the first-axle angle that gives 0.3 g in the 2-DOF model. The ratios are the yaw rate 1.0 s and 1.75 s after the end of steer over the peak yaw rate after the steer reversal; the rule's limits are 0.35 and 0.20. Each drive with its own held pedal. Data: <a href=\"{f}\"><code>{f}</code></a>.</p>{}",
        esc(&ex.sine_scenario.description),
        table(&["drive", "outcome", "peak yaw rate [rad/s]", "ratio at 1.00 s", "ratio at 1.75 s", "within the limits"], &rows),
        f = esc(&f)
    );
    Ok(html)
}

/// The E-drive's outer-tire wear against the M-drive's, per axle: the CSV and its note.
fn wear_comparison_html(ex: &Experiments, w: &mut Writer) -> Result<String, OutputError> {
    let mut html = String::new();
    let mut csv = String::from("case,axle,edrive_outer_friction_work_j,mdrive_outer_friction_work_j,edrive_over_mdrive,edrive_outer_wear_index,mdrive_outer_wear_index\n");
    for c in &ex.steps {
        let (we, wm) = (claims::outer_work(&c.edrive), claims::outer_work(&c.mdrive));
        let (ie, im) = (
            claims::outer_index(&c.edrive),
            claims::outer_index(&c.mdrive),
        );
        for i in 0..we.len().min(wm.len()) {
            let _ = writeln!(
                csv,
                "{},{},{:e},{:e},{:e},{:e},{:e}",
                csv_field(&case_name(c)),
                i + 1,
                we[i],
                wm[i],
                we[i] / wm[i],
                ie.get(i).copied().unwrap_or(f64::NAN),
                im.get(i).copied().unwrap_or(f64::NAN)
            );
        }
    }
    let f = w.file("data/wear_edrive_vs_mdrive_per_axle.csv", &csv)?;
    let _ = write!(
        html,
        "<h3 id=\"wear-comparison\">E-drive against M-drive tire wear, per axle</h3><p>The table under Figs. 12–13 gives the outer-tire friction work per axle for every case; the CSV <a href=\"{f}\"><code>{f}</code></a> adds the wear index of eq. (32) (belted tire, n = 1.88, P the mean load over the run).</p>",
        f = esc(&f)
    );
    Ok(html)
}

fn vehicle_section(v: &Vehicle) -> Section {
    let lin = v.linear();
    let mut html = String::new();
    let k = lin.stability_factor_s2_per_m2();
    let rows = vec![
        vec![
            "whole-vehicle mass m".into(),
            format!("{:.0} kg", v.total_mass_kg),
            "derived: sprung mass + unsprung masses".into(),
        ],
        vec![
            "sprung mass".into(),
            format!("{:.0} kg", v.spec.body.mass_kg),
            "file [body]".into(),
        ],
        vec![
            "yaw inertia I_z (whole vehicle, about its CG)".into(),
            format!("{:.0} kg·m²", v.yaw_inertia_kg_m2),
            "derived: body + Σ m_u (x² + y²)".into(),
        ],
        vec![
            "CG behind axle 1 (whole vehicle)".into(),
            format!("{:.3} m", v.cg_behind_first_axle_m),
            "derived from the sprung CG of the file".into(),
        ],
        vec![
            "CG height (whole vehicle)".into(),
            format!("{:.3} m", v.cg_height_m),
            "derived".into(),
        ],
        vec![
            "reference axle k, L_1k".into(),
            format!(
                "axle {}, {:.3} m",
                v.reference_axle + 1,
                v.wheelbase_to_reference_m()
            ),
            "file [steering]".into(),
        ],
        vec![
            "stability factor K".into(),
            format!("{k:.3e} s²/m²"),
            "derived, SPEC §3".into(),
        ],
        vec![
            "critical speed".into(),
            lin.critical_speed_mps()
                .map_or("none (understeer)".into(), |u| {
                    format!("{:.0} km/h", u * 3.6)
                }),
            "derived".into(),
        ],
        vec![
            "drag area, air density".into(),
            format!(
                "{} m², {} kg/m³",
                v.spec.aero.drag_area_m2, v.spec.aero.air_density_kg_m3
            ),
            "file [aero]".into(),
        ],
    ];
    let _ = write!(html, "{}", table(&["quantity", "value", "source"], &rows));
    html.push_str(&axles_table(v));
    if let Some(m) = v.motor(0) {
        let _ = write!(
            html,
            "<p>In-wheel motor: peak torque {} N·m, peak power {} kW, max {} rpm, hub reducer {}:1 at {} efficiency, torque time constant {} s.</p>",
            m.peak_torque_nm, m.peak_power_kw, m.max_speed_rpm, m.reducer_ratio, m.reducer_efficiency, m.time_constant_s
        );
    }
    if let Some(b) = BUILTINS.iter().find(|b| b.name == v.name()) {
        let _ = write!(
            html,
            "<details><summary>The vehicle file <code>vehicles/{}.toml</code>, with the comment that explains each number</summary><pre>{}</pre></details>",
            esc(b.name),
            esc(b.source)
        );
    }
    Section {
        id: "vehicle".into(),
        title: "The vehicle and where its numbers come from".into(),
        paragraphs: vec![
            format!("{}: {}.", v.name(), v.spec.description),
            "The paper publishes no parameter table. The default vehicle file gives representative values for a heavy 16×16 special chassis (48 t, 3.4 m wide, 80 km/h); two of them — the CG position (0.70 m behind the centroid of the axles) and the tires' load sensitivity of cornering stiffness (exponent 0.3) — were calibrated openly so that the linear model shows the paper's Fig. 2 oversteer and Fig. 5 crossover near 33 km/h. Every other number is engineering judgement, explained by the comment beside it in the file (below). E1 and E2 therefore check that calibration; E3 follows from the paper's fuzzy rules; E4–E6 are predictions of the model.".into(),
        ],
        figures: Vec::new(),
        html,
    }
}

/// The vehicle's axles, one row each.
fn axles_table(v: &Vehicle) -> String {
    let mut html = String::new();
    let mut axles = Vec::new();
    for (i, a) in v.axles.iter().enumerate() {
        axles.push(vec![
            format!("{}", i + 1),
            format!("{:.2}", a.spec.position_m),
            format!("{:+.3}", a.x_m),
            if a.spec.steered { "yes" } else { "no" }.into(),
            format!("{:+.3}", a.steer_ratio),
            format!("{:.2}", a.spec.track_m),
            format!("{:.1}", a.static_wheel_load_n / 1e3),
            format!("{:.0}", a.cornering_stiffness_n_per_rad / 1e3),
            a.spec.tire.clone(),
            a.spec.motor.clone().unwrap_or_else(|| "none".into()),
        ]);
    }
    let _ = write!(
        html,
        "{}",
        table(
            &[
                "axle",
                "position behind axle 1 [m]",
                "x_i from CG [m] (+ ahead)",
                "steers",
                "δ_i/δ1",
                "track [m]",
                "static wheel load [kN]",
                "axle cornering stiffness [kN/rad]",
                "tire",
                "motor"
            ],
            &axles
        )
    );
    html
}

/// The report's expected files (relative), for tests and users.
pub const MAIN_FILES: [&str; 2] = ["report.html", "claims.json"];

/// Ids of the figures of the paper the report contains, in order.
pub const FIGURE_IDS: [&str; 17] = [
    "fig02a",
    "fig02b",
    "fig05",
    "fig07",
    "fig08a",
    "fig08b",
    "fig11a",
    "fig11b",
    "fig11c",
    "fig11d",
    "fig11e",
    "fig12a",
    "fig12b",
    "fig13a",
    "fig13b",
    "wear_40kmh_mu04",
    "wear_60kmh_mu04",
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_fields_are_quoted_when_needed() {
        assert_eq!(csv_field("a"), "a");
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
    }

    #[test]
    fn chart_csv_has_every_point() {
        let c = Chart {
            title: "t".into(),
            x_label: "x [m]".into(),
            y_label: "y [m]".into(),
            series: vec![Series::line("a, b", vec![(0.0, 1.0), (1.0, 2.0)])],
            y_range: None,
        };
        let s = chart_csv(&c);
        assert_eq!(s.lines().count(), 3);
        assert!(s.starts_with("series,x [m],y [m]\n\"a, b\",0e0,1e0\n"));
    }

    #[test]
    fn prolog_is_stripped() {
        assert_eq!(
            strip_xml_prolog("<?xml version=\"1.0\"?>\n<svg/>"),
            "<svg/>"
        );
    }

    #[test]
    fn unknown_vehicle_is_an_error_not_a_panic() {
        let mut o = PaperOptions::new(std::env::temp_dir().join("multiaxle-paper-never"));
        o.vehicle = "no-such-vehicle".into();
        assert!(matches!(build(&o, &|_| {}), Err(PaperError::Vehicle(_))));
    }
}

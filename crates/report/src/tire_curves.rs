//! Tire characteristic curves: `tire_curves.csv` and the plots Fx–κ, Fy–α and the
//! combined-slip force envelope, from [`multiaxle_tire::curves::sweep_grid`].

use std::path::Path;

use multiaxle_tire::curves::{CurvePoint, SweepKind};

use crate::plot::{render_panels_svg, Chart, Series};
use multiaxle_output::OutputError;

/// The CSV header of [`curves_csv`].
pub const CURVES_HEADER: &str = "sweep,fz_n,kappa,alpha_rad,gamma_rad,mu,fx_n,fy_n,mz_nm";

/// The CSV text: `sweep, fz_n, kappa, alpha_rad, gamma_rad, mu, fx_n, fy_n, mz_nm` (SI; γ in
/// ISO sign, μ the friction the model was evaluated at).
pub fn curves_csv(points: &[CurvePoint]) -> String {
    let mut s = String::from(CURVES_HEADER);
    s.push('\n');
    for p in points {
        s.push_str(&format!(
            "{},{},{:.6},{:.6},{:.6},{},{:.6e},{:.6e},{:.6e}\n",
            p.sweep.name(),
            p.fz_n,
            p.kappa,
            p.alpha_rad,
            p.gamma_rad,
            p.mu,
            p.fx_n,
            p.fy_n,
            p.mz_nm
        ));
    }
    s
}

/// The distinct (load, inclination) pairs in the order they first appear.
fn curve_sets(points: &[CurvePoint]) -> Vec<(f64, f64)> {
    let mut l: Vec<(f64, f64)> = Vec::new();
    for p in points {
        if !l.contains(&(p.fz_n, p.gamma_rad)) {
            l.push((p.fz_n, p.gamma_rad));
        }
    }
    l
}

/// The three charts: pure longitudinal, pure lateral, combined envelope (F_y against F_x).
/// `friction` says how the road friction was set, e.g. `as written (μ₀ = 0.93)` or
/// `road μ = 0.6`; it goes into every title.
pub fn curves_charts(points: &[CurvePoint], tire_name: &str, friction: &str) -> Vec<Chart> {
    let sets = curve_sets(points);
    let several_cambers = sets.iter().any(|s| s.1 != sets[0].1);
    let label = |(fz, gamma): (f64, f64)| {
        if several_cambers {
            format!(
                "F_z = {:.0} kN, γ = {:.1}°",
                fz / 1000.0,
                gamma.to_degrees()
            )
        } else {
            format!("F_z = {:.0} kN", fz / 1000.0)
        }
    };
    let of = |kind: SweepKind, set: (f64, f64)| {
        points
            .iter()
            .filter(move |p| p.sweep == kind && (p.fz_n, p.gamma_rad) == set)
    };
    let series = |kind: SweepKind, f: fn(&CurvePoint) -> (f64, f64)| -> Vec<Series> {
        sets.iter()
            .map(|&set| Series::line(label(set), of(kind, set).map(f).collect()))
            .collect()
    };
    let envelope: Vec<Series> = sets
        .iter()
        .map(|&set| {
            let pts = of(SweepKind::Combined, set)
                .map(|p| (p.fx_n / 1000.0, p.fy_n / 1000.0))
                .collect();
            Series::points(label(set), pts)
        })
        .collect();
    vec![
        Chart {
            title: format!("{tire_name}: longitudinal force, pure slip ({friction})"),
            x_label: "slip ratio κ [–]".into(),
            y_label: "F_x [kN]".into(),
            series: series(SweepKind::PureLongitudinal, |p| (p.kappa, p.fx_n / 1000.0)),
            y_range: None,
        },
        Chart {
            title: format!("{tire_name}: lateral force, pure slip ({friction})"),
            x_label: "slip angle α [deg]".into(),
            y_label: "F_y [kN]".into(),
            series: series(SweepKind::PureLateral, |p| {
                (p.alpha_rad.to_degrees(), p.fy_n / 1000.0)
            }),
            y_range: None,
        },
        Chart {
            title: format!("{tire_name}: combined-slip forces ({friction})"),
            x_label: "F_x [kN]".into(),
            y_label: "F_y [kN]".into(),
            series: envelope,
            y_range: None,
        },
    ]
}

/// The file names and texts of the curves: `tire_curves.csv` and `tire_curves.svg`.
/// `friction` as for [`curves_charts`]. A plot that cannot be drawn is an error naming its
/// file in `dir` (the folder the files are for).
pub fn curves_files(
    dir: &Path,
    points: &[CurvePoint],
    tire_name: &str,
    friction: &str,
) -> Result<[(String, String); 2], OutputError> {
    let svg = "tire_curves.svg";
    let text = render_panels_svg(&curves_charts(points, tire_name, friction), 1, 900, 1500)
        .map_err(|message| OutputError::Content {
            path: dir.join(svg),
            message,
        })?;
    Ok([
        ("tire_curves.csv".into(), curves_csv(points)),
        (svg.into(), text),
    ])
}

//! SVG line charts: a plain description of a chart ([`Chart`]) and one function that draws
//! it ([`render_svg`]). Several charts can share one SVG as panels ([`render_panels_svg`]).

use plotters::prelude::*;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    /// A solid line.
    Line,
    /// A dashed line (references, targets).
    Dashed,
    /// Markers only (measured points).
    Points,
}

/// One named series of (x, y) points.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// The points; non-finite ones are skipped (they break the line).
    pub points: Vec<(f64, f64)>,
    /// Line or markers.
    pub style: Style,
}

impl Series {
    /// A solid line.
    pub fn line(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.into(),
            points,
            style: Style::Line,
        }
    }
    /// A dashed line.
    pub fn dashed(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.into(),
            points,
            style: Style::Dashed,
        }
    }
    /// Markers.
    pub fn points(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Self {
            name: name.into(),
            points,
            style: Style::Points,
        }
    }
}

/// A chart: title, axis labels with units, series.
#[derive(Clone, Debug, PartialEq)]
pub struct Chart {
    /// Title above the plot.
    pub title: String,
    /// x-axis label, with unit.
    pub x_label: String,
    /// y-axis label, with unit.
    pub y_label: String,
    /// The data.
    pub series: Vec<Series>,
    /// Fixed y range; `None` fits the data.
    pub y_range: Option<(f64, f64)>,
}

// Ten distinguishable colours (the usual "tab10" set), so that a chart with up to ten
// series never repeats one.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
];

/// Where a line chart's legend goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Legend {
    /// Top left of the plot area (the default of [`render_svg`]).
    UpperLeft,
    /// Top right.
    UpperRight,
    /// Bottom left.
    LowerLeft,
    /// Bottom right.
    LowerRight,
    /// The corner or edge middle that covers the fewest data points.
    Auto,
}

/// Picks the legend position that covers the least data: the legend's box is estimated from
/// its text, the data are sampled along every segment (so a sparse line counts too).
fn auto_legend(chart: &Chart, area_px: (u32, u32)) -> SeriesLabelPosition {
    let ((x0, x1), (y0, y1)) = bounds(chart);
    // Plot area: the panel less the label areas, margins and caption of `draw`.
    let plot_w =
        (f64::from(area_px.0) - 78.0 - 12.0 - f64::from(right_margin_px(x0, x1))).max(50.0);
    let plot_h = (f64::from(area_px.1) - 44.0 - 24.0 - 30.0).max(50.0);
    let chars = chart
        .series
        .iter()
        .map(|s| s.name.chars().count())
        .max()
        .unwrap_or(0) as f64;
    let fw = ((40.0 + 7.5 * chars + 16.0) / plot_w).min(1.0);
    let fh = ((12.0 + 20.0 * chart.series.len() as f64 + 10.0) / plot_h).min(1.0);
    let mut pts = Vec::new();
    for s in &chart.series {
        let norm: Vec<(f64, f64)> = s
            .points
            .iter()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(|(x, y)| ((x - x0) / (x1 - x0), (y - y0) / (y1 - y0)))
            .collect();
        for w in norm.windows(2) {
            for k in 0..8 {
                let t = f64::from(k) / 8.0;
                pts.push((
                    w[0].0 + t * (w[1].0 - w[0].0),
                    w[0].1 + t * (w[1].1 - w[0].1),
                ));
            }
        }
        pts.extend(norm.last().copied());
    }
    let candidates = [
        (SeriesLabelPosition::UpperLeft, (0.0, fw), (1.0 - fh, 1.0)),
        (
            SeriesLabelPosition::UpperRight,
            (1.0 - fw, 1.0),
            (1.0 - fh, 1.0),
        ),
        (SeriesLabelPosition::LowerRight, (1.0 - fw, 1.0), (0.0, fh)),
        (SeriesLabelPosition::LowerLeft, (0.0, fw), (0.0, fh)),
        (
            SeriesLabelPosition::UpperMiddle,
            (0.5 - fw / 2.0, 0.5 + fw / 2.0),
            (1.0 - fh, 1.0),
        ),
        (
            SeriesLabelPosition::LowerMiddle,
            (0.5 - fw / 2.0, 0.5 + fw / 2.0),
            (0.0, fh),
        ),
    ];
    let mut best = (usize::MAX, SeriesLabelPosition::UpperLeft);
    for (pos, (a, b), (c, d)) in candidates {
        let n = pts
            .iter()
            .filter(|(x, y)| *x >= a && *x <= b && *y >= c && *y <= d)
            .count();
        if n < best.0 {
            best = (n, pos);
        }
    }
    best.1
}

fn bounds(chart: &Chart) -> ((f64, f64), (f64, f64)) {
    let finite = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter())
        .filter(|(x, y)| x.is_finite() && y.is_finite());
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y) in finite {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !x0.is_finite() {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    if let Some(r) = chart.y_range {
        (y0, y1) = r;
    } else {
        let pad = 0.05 * (y1 - y0).abs().max(1e-12 * y1.abs().max(1.0));
        y0 -= pad;
        y1 += pad;
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    if y1 <= y0 {
        y1 = y0 + 1.0;
    }
    ((x0, x1), (y0, y1))
}

/// Size of the x tick labels \[px\] (`label_style` of [`draw`]).
const TICK_LABEL_PX: f64 = 14.0;
/// Width of one tick-label character over the font size, an upper bound for the digits of
/// common sans-serif fonts (DejaVu Sans digits are 0.636 em, Liberation Sans 0.556 em).
const CHAR_WIDTH_EM: f64 = 0.64;

/// The right margin of a plot over x in \[`x0`, `x1`\] \[px\]: the tick label at the right end of
/// the axis is centred on it, so the margin must hold half of that label (plus 2 px), or the
/// label is clipped at the edge of the image (issue 17: Figs. 2, 5, 8 lost the last digits of
/// "120.0"). At least the 12 px of the other sides.
fn right_margin_px(x0: f64, x1: f64) -> u32 {
    use plotters::coord::ranged1d::{Ranged, ValueFormatter};
    use plotters::coord::types::RangedCoordf64;
    // The same key points and formatting as the mesh: 11 bold labels (plotters' default).
    let coord = RangedCoordf64::from(x0..x1);
    let widest_last = coord
        .key_points(11usize)
        .last()
        .map(|v| RangedCoordf64::format(v).chars().count())
        .unwrap_or(0);
    let half = 0.5 * widest_last as f64 * CHAR_WIDTH_EM * TICK_LABEL_PX;
    ((half + 2.0).ceil() as u32).max(12)
}

fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    chart: &Chart,
    legend: Legend,
) -> Result<(), String> {
    let position = match legend {
        Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
        Legend::UpperRight => SeriesLabelPosition::UpperRight,
        Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
        Legend::LowerRight => SeriesLabelPosition::LowerRight,
        Legend::Auto => auto_legend(chart, area.dim_in_pixel()),
    };
    let ((x0, x1), (y0, y1)) = bounds(chart);
    let mut ctx = ChartBuilder::on(area)
        .caption(&chart.title, ("sans-serif", 20))
        .margin(12)
        .margin_right(right_margin_px(x0, x1))
        .x_label_area_size(44)
        .y_label_area_size(78)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    ctx.configure_mesh()
        .x_desc(&chart.x_label)
        .y_desc(&chart.y_label)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 15))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(|e| e.to_string())?;
    for (i, s) in chart.series.iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        // Split at non-finite points so a gap shows as a gap.
        let mut runs: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
        for &(x, y) in &s.points {
            if x.is_finite() && y.is_finite() && y >= y0 && y <= y1 {
                runs.last_mut().expect("runs is never empty").push((x, y));
            } else if !runs.last().expect("runs is never empty").is_empty() {
                runs.push(Vec::new());
            }
        }
        let mut labelled = false;
        for run in runs.into_iter().filter(|r| !r.is_empty()) {
            let style = ShapeStyle::from(&color).stroke_width(2);
            let anno = match s.style {
                Style::Line => ctx.draw_series(LineSeries::new(run, style)),
                Style::Dashed => ctx.draw_series(DashedLineSeries::new(run, 8, 5, style)),
                Style::Points => {
                    ctx.draw_series(run.into_iter().map(|p| Circle::new(p, 4, color.filled())))
                }
            }
            .map_err(|e| e.to_string())?;
            if !labelled {
                labelled = true;
                // The legend shows a marker for points and a line for lines.
                let points = s.style == Style::Points;
                anno.label(&s.name)
                    .legend(move |(x, y)| -> DynElement<'static, DB, (i32, i32)> {
                        if points {
                            Circle::new((x + 10, y), 4, color.filled()).into_dyn()
                        } else {
                            PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3))
                                .into_dyn()
                        }
                    });
            }
        }
    }
    ctx.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .label_font(("sans-serif", 14))
        .position(position)
        .draw()
        .map_err(|e| e.to_string())?;
    Ok(())
}

/// Draws one chart as an SVG document of `width` × `height` pixels.
pub fn render_svg(chart: &Chart, width: u32, height: u32) -> Result<String, String> {
    render_panels_svg(std::slice::from_ref(chart), 1, width, height)
}

/// [`render_svg`] with the legend where `legend` says.
pub fn render_svg_with_legend(
    chart: &Chart,
    width: u32,
    height: u32,
    legend: Legend,
) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = crate::svg::SvgString::new(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        draw(&root, chart, legend)?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

/// Draws several charts in a grid of `columns` panels as one SVG document.
pub fn render_panels_svg(
    charts: &[Chart],
    columns: usize,
    width: u32,
    height: u32,
) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = crate::svg::SvgString::new(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let columns = columns.max(1);
        let rows = charts.len().div_ceil(columns).max(1);
        let areas = root.split_evenly((rows, columns));
        for (area, chart) in areas.iter().zip(charts) {
            draw(area, chart, Legend::UpperLeft)?;
        }
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

/// A grouped bar chart: one group per category, one bar per series.
#[derive(Clone, Debug, PartialEq)]
pub struct BarChart {
    /// Title above the plot.
    pub title: String,
    /// Category axis label.
    pub x_label: String,
    /// Value axis label, with unit.
    pub y_label: String,
    /// Category names, left to right.
    pub categories: Vec<String>,
    /// (legend name, one value per category).
    pub series: Vec<(String, Vec<f64>)>,
}

/// Draws a grouped bar chart as an SVG document.
pub fn render_bars_svg(chart: &BarChart, width: u32, height: u32) -> Result<String, String> {
    let mut svg = String::new();
    {
        let root = crate::svg::SvgString::new(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        let n = chart.categories.len().max(1);
        let top = chart
            .series
            .iter()
            .flat_map(|(_, v)| v.iter())
            .filter(|v| v.is_finite())
            .fold(0.0f64, |m, v| m.max(*v));
        // Headroom above the tallest bar leaves the legend room.
        let top = if top > 0.0 { top * 1.25 } else { 1.0 };
        let mut ctx = ChartBuilder::on(&root)
            .caption(&chart.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(90)
            .build_cartesian_2d(-0.5..n as f64 - 0.5, 0.0..top)
            .map_err(|e| e.to_string())?;
        let cats = chart.categories.clone();
        ctx.configure_mesh()
            .disable_x_mesh()
            .x_labels(n)
            // Category i is centred on x = i, where the mesh puts its ticks.
            .x_label_formatter(&|x| {
                let i = x.round();
                if (x - i).abs() < 0.05 && i >= 0.0 {
                    cats.get(i as usize).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .x_desc(&chart.x_label)
            .y_desc(&chart.y_label)
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 15))
            .draw()
            .map_err(|e| e.to_string())?;
        let k = chart.series.len().max(1) as f64;
        let width_each = 0.8 / k;
        // The legend goes over the lower end group of bars.
        let group_max = |i: usize| {
            chart
                .series
                .iter()
                .filter_map(|(_, v)| v.get(i).copied())
                .filter(|v| v.is_finite())
                .fold(0.0f64, f64::max)
        };
        let legend_side = if n > 1 && group_max(n - 1) < group_max(0) {
            SeriesLabelPosition::UpperRight
        } else {
            SeriesLabelPosition::UpperLeft
        };
        for (j, (name, values)) in chart.series.iter().enumerate() {
            let color = PALETTE[j % PALETTE.len()];
            let bars = values
                .iter()
                .enumerate()
                .filter(|(_, v)| v.is_finite())
                .map(move |(i, v)| {
                    let x0 = i as f64 - 0.4 + j as f64 * width_each;
                    Rectangle::new([(x0, 0.0), (x0 + width_each * 0.92, *v)], color.filled())
                });
            ctx.draw_series(bars)
                .map_err(|e| e.to_string())?
                .label(name)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 5), (x + 14, y + 5)], color.filled())
                });
        }
        ctx.configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .label_font(("sans-serif", 14))
            .position(legend_side)
            .draw()
            .map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn svg_has_title_labels_and_data() {
        let chart = Chart {
            title: "Yaw gain".into(),
            x_label: "speed [km/h]".into(),
            y_label: "r/δ [1/s]".into(),
            series: vec![Series::line(
                "plant",
                vec![(0.0, 0.0), (1.0, 2.0), (2.0, f64::NAN), (3.0, 1.0)],
            )],
            y_range: None,
        };
        let svg = render_svg(&chart, 640, 480).unwrap();
        assert!(svg.starts_with("<svg"));
        for text in ["Yaw gain", "speed [km/h]", "plant"] {
            assert!(svg.contains(text), "missing {text}");
        }
        assert!(svg.contains("<polyline"));
    }
}

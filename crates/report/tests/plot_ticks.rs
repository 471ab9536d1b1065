//! Every text of a chart lies inside its SVG (issue 17: the last x-tick label of Figs. 2, 5
//! and 8, "120.0", was centred 13 px from the right edge and lost its last digits).
//!
//! The SVG gives each text's anchor point, anchor kind and font size; its width is bounded by
//! 0.64 em per character (DejaVu Sans digits are 0.636 em wide, Liberation Sans 0.556 em).

use multiaxle_report::gains::{gains_charts, gains_table};
use multiaxle_report::plot::{render_panels_svg, render_svg_with_legend, Chart, Legend, Series};

/// A quoted attribute of an SVG element.
fn attr<'a>(element: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = element.find(&key)? + key.len();
    let len = element[start..].find('"')?;
    Some(&element[start..start + len])
}

/// (left, right, text) of every unrotated `<text>` of `svg` \[px\], and the SVG's width.
fn text_extents(svg: &str) -> (f64, Vec<(f64, f64, String)>) {
    let head_end = svg.find('>').unwrap();
    let width: f64 = attr(&svg[..head_end], "width").unwrap().parse().unwrap();
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(i) = rest.find("<text") {
        rest = &rest[i..];
        let open_end = rest.find('>').unwrap();
        let element = &rest[..open_end];
        let close = rest.find("</text>").unwrap();
        let text = rest[open_end + 1..close].trim().to_string();
        rest = &rest[close..];
        if element.contains("transform=") || text.is_empty() {
            continue;
        }
        let x: f64 = attr(element, "x").unwrap().parse().unwrap();
        let size: f64 = attr(element, "font-size").unwrap().parse().unwrap();
        let w = 0.64 * size * text.chars().count() as f64;
        let (l, r) = match attr(element, "text-anchor").unwrap_or("start") {
            "middle" => (x - w / 2.0, x + w / 2.0),
            "end" => (x - w, x),
            _ => (x, x + w),
        };
        out.push((l, r, text));
    }
    (width, out)
}

fn assert_inside(svg: &str, what: &str) {
    let (width, texts) = text_extents(svg);
    assert!(
        texts.iter().any(|t| t.2.parse::<f64>().is_ok()),
        "{what}: no tick labels found"
    );
    for (l, r, text) in &texts {
        assert!(
            *l >= 0.0 && *r <= width,
            "{what}: `{text}` spans {l:.1}…{r:.1} px, outside 0…{width} px"
        );
    }
}

#[test]
fn the_gains_figures_keep_their_last_tick_label() {
    let v = multiaxle_vehicle::Vehicle::builtin(multiaxle_vehicle::DEFAULT_VEHICLE).unwrap();
    let params = multiaxle_sim::assemble::controller_params(&v).unwrap();
    let controller = multiaxle_control::Controller::new(&params).unwrap();
    let speeds: Vec<f64> = (5..=120).map(f64::from).collect();
    let rows = gains_table(&v.linear(), Some(&controller), &speeds);
    let charts = gains_charts(&rows, v.name());
    assert_eq!(charts.len(), 5, "Figs. 2 (a, b), 5, 8 (a, b)");
    // As `gains` writes them (one column of panels) and as the paper report draws each.
    let panels = render_panels_svg(&charts, 1, 900, 500 * charts.len() as u32).unwrap();
    assert_inside(&panels, "gains.svg");
    for c in &charts {
        let svg = render_svg_with_legend(c, 1100, 460, Legend::Auto).unwrap();
        assert_inside(&svg, &c.title);
    }
}

#[test]
fn long_last_labels_get_room_too() {
    // Fig. 11's time axis (0–14 s) and an axis whose last label is long.
    for (x1, what) in [
        (14.0, "0–14 s"),
        (123.456_789, "0–123.456789"),
        (-0.5, "negative"),
    ] {
        let x0 = if x1 > 0.0 { 0.0 } else { -1.75 };
        let chart = Chart {
            title: format!("axis {what}"),
            x_label: "x".into(),
            y_label: "y".into(),
            series: vec![Series::line("s", vec![(x0, 0.0), (x1, 1.0)])],
            y_range: None,
        };
        for width in [400, 1100] {
            let svg = render_svg_with_legend(&chart, width, 300, Legend::Auto).unwrap();
            assert_inside(&svg, &format!("{what} at {width} px"));
        }
    }
}

//! The SVG drawing backend of the charts: the document of `plotters`' own `SVGBackend`
//! (plotters-svg 0.3.7, which the workspace pins), byte for byte, written with fewer steps.
//!
//! Why a second writer of the same bytes: `SVGBackend` formats every coordinate through
//! `format!` into a `String` of its own, builds the `points` list of a line in another one
//! and then copies it character by character through its XML escape. For the 8-axle lane
//! change's Fig. 11 (about 14 000 line points and 1 000 grid lines) that was 90 % of the
//! plots' cost and most of what `multiaxle simulate` spends beyond the run. Here integers go
//! through `itoa` straight into the document, and only text that can hold `<`, `>`, `&` or
//! quotes is escaped. The test `the_document_is_plotters_own` draws every kind of element
//! with both backends and compares the bytes, so an upgrade of plotters that changed its
//! output would show there.

use std::fmt::Write as _;

use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
    FontStyle, FontTransform,
};

/// An SVG document drawn into a `String` (the counterpart of `SVGBackend::with_string`).
pub struct SvgString<'a> {
    buf: &'a mut String,
    size: (u32, u32),
    /// The tags opened and not yet closed, innermost last.
    open: Vec<&'static str>,
    saved: bool,
}

impl<'a> SvgString<'a> {
    /// A document of `size` = (width, height) \[px\] drawn into `buf` (appended).
    pub fn new(buf: &'a mut String, size: (u32, u32)) -> Self {
        let mut svg = Self {
            buf,
            size,
            open: Vec::new(),
            saved: false,
        };
        let b = &mut *svg.buf;
        b.push_str("<svg width=\"");
        int(b, size.0);
        b.push_str("\" height=\"");
        int(b, size.1);
        b.push_str("\" viewBox=\"0 0 ");
        int(b, size.0);
        b.push(' ');
        int(b, size.1);
        b.push_str("\" xmlns=\"http://www.w3.org/2000/svg\">\n");
        svg.open.push("svg");
        svg
    }

    /// Starts an element: `<tag`, then the `opacity`/`fill`/`stroke` attributes follow.
    fn start(&mut self, tag: &str) -> &mut String {
        self.buf.push('<');
        self.buf.push_str(tag);
        &mut *self.buf
    }
}

/// Appends `v` in decimal (what `format!("{v}")` gives for an integer).
fn int(buf: &mut String, v: impl itoa::Integer) {
    buf.push_str(itoa::Buffer::new().format(v));
}

/// Appends ` name="v"` for an integer `v`.
fn int_attr(buf: &mut String, name: &str, v: impl itoa::Integer) {
    buf.push(' ');
    buf.push_str(name);
    buf.push_str("=\"");
    int(buf, v);
    buf.push('"');
}

/// Appends ` name="text"` with `text` escaped as `SVGBackend` escapes attribute values.
fn text_attr(buf: &mut String, name: &str, text: &str) {
    buf.push(' ');
    buf.push_str(name);
    buf.push_str("=\"");
    escape(buf, text);
    buf.push('"');
}

/// Appends `text` with the five XML special characters as entities (`SVGBackend`'s
/// `escape_and_push`).
fn escape(buf: &mut String, text: &str) {
    for c in text.chars() {
        match c {
            '<' => buf.push_str("&lt;"),
            '>' => buf.push_str("&gt;"),
            '&' => buf.push_str("&amp;"),
            '"' => buf.push_str("&quot;"),
            '\'' => buf.push_str("&apos;"),
            other => buf.push(other),
        }
    }
}

/// Appends ` opacity="α"` (`f64`'s `Display`, as `SVGBackend` writes it; `1` for opaque).
fn opacity(buf: &mut String, color: BackendColor) {
    buf.push_str(" opacity=\"");
    if color.alpha == 1.0 {
        buf.push('1');
    } else {
        let _ = write!(buf, "{}", color.alpha);
    }
    buf.push('"');
}

/// Appends `#RRGGBB` in upper-case hexadecimal.
fn hex_color(buf: &mut String, color: BackendColor) {
    const DIGITS: &[u8; 16] = b"0123456789ABCDEF";
    let (r, g, b) = color.rgb;
    buf.push('#');
    for v in [r, g, b] {
        buf.push(char::from(DIGITS[usize::from(v >> 4)]));
        buf.push(char::from(DIGITS[usize::from(v & 15)]));
    }
}

/// Appends ` name="#RRGGBB"`.
fn color_attr(buf: &mut String, name: &str, color: BackendColor) {
    buf.push(' ');
    buf.push_str(name);
    buf.push_str("=\"");
    hex_color(buf, color);
    buf.push('"');
}

/// Appends ` fill="#RRGGBB" stroke="none"` for a filled shape, ` fill="none"
/// stroke="#RRGGBB"` for an outline (rectangles and circles).
fn fill_or_stroke(buf: &mut String, color: BackendColor, fill: bool) {
    if fill {
        color_attr(buf, "fill", color);
        buf.push_str(" stroke=\"none\"");
    } else {
        buf.push_str(" fill=\"none\"");
        color_attr(buf, "stroke", color);
    }
}

/// Appends ` points="x,y x,y … "` (every pair followed by a space, as `SVGBackend` does).
fn points_attr(buf: &mut String, points: impl IntoIterator<Item = BackendCoord>) {
    buf.push_str(" points=\"");
    let mut digits = itoa::Buffer::new();
    for (x, y) in points {
        buf.push_str(digits.format(x));
        buf.push(',');
        buf.push_str(digits.format(y));
        buf.push(' ');
    }
    buf.push('"');
}

/// Ends an element without content.
const CLOSED: &str = "/>\n";

impl DrawingBackend for SvgString<'_> {
    type ErrorType = std::convert::Infallible;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }

    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        Ok(())
    }

    fn present(&mut self) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if !self.saved {
            while let Some(tag) = self.open.pop() {
                self.buf.push_str("</");
                self.buf.push_str(tag);
                self.buf.push_str(">\n");
            }
            self.saved = true;
        }
        Ok(())
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        if color.alpha == 0.0 {
            return Ok(());
        }
        let b = self.start("rect");
        int_attr(b, "x", point.0);
        int_attr(b, "y", point.1);
        b.push_str(" width=\"1\" height=\"1\" stroke=\"none\"");
        opacity(b, color);
        color_attr(b, "fill", color);
        b.push_str(CLOSED);
        Ok(())
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let b = self.start("line");
        opacity(b, color);
        color_attr(b, "stroke", color);
        int_attr(b, "stroke-width", style.stroke_width());
        int_attr(b, "x1", from.0);
        int_attr(b, "y1", from.1);
        int_attr(b, "x2", to.0);
        int_attr(b, "y2", to.1);
        b.push_str(CLOSED);
        Ok(())
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let b = self.start("rect");
        int_attr(b, "x", upper_left.0);
        int_attr(b, "y", upper_left.1);
        int_attr(b, "width", bottom_right.0 - upper_left.0);
        int_attr(b, "height", bottom_right.1 - upper_left.1);
        opacity(b, color);
        fill_or_stroke(b, color, fill);
        b.push_str(CLOSED);
        Ok(())
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let b = self.start("polyline");
        b.push_str(" fill=\"none\"");
        opacity(b, color);
        color_attr(b, "stroke", color);
        int_attr(b, "stroke-width", style.stroke_width());
        points_attr(b, path);
        b.push_str(CLOSED);
        Ok(())
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let b = self.start("polygon");
        opacity(b, color);
        color_attr(b, "fill", color);
        points_attr(b, path);
        b.push_str(CLOSED);
        Ok(())
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let b = self.start("circle");
        int_attr(b, "cx", center.0);
        int_attr(b, "cy", center.1);
        int_attr(b, "r", radius);
        opacity(b, color);
        fill_or_stroke(b, color, fill);
        int_attr(b, "stroke-width", style.stroke_width());
        b.push_str(CLOSED);
        Ok(())
    }

    fn draw_text<TStyle: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &TStyle,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<Self::ErrorType>> {
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        let anchor = style.anchor();
        let b = self.start("text");
        int_attr(b, "x", pos.0);
        int_attr(b, "y", pos.1);
        b.push_str(match anchor.v_pos {
            VPos::Top => " dy=\"0.76em\"",
            VPos::Center => " dy=\"0.5ex\"",
            VPos::Bottom => " dy=\"-0.5ex\"",
        });
        b.push_str(match anchor.h_pos {
            HPos::Left => " text-anchor=\"start\"",
            HPos::Right => " text-anchor=\"end\"",
            HPos::Center => " text-anchor=\"middle\"",
        });
        text_attr(b, "font-family", style.family().as_str());
        // plotters sizes fonts in pixels; SVG's font-size is 1.24 times smaller for the same look.
        let _ = write!(b, " font-size=\"{}\"", style.size() / 1.24);
        opacity(b, color);
        color_attr(b, "fill", color);
        match style.style() {
            FontStyle::Normal => {}
            FontStyle::Bold => b.push_str(" font-weight=\"bold\""),
            other => text_attr(b, "font-style", other.as_str()),
        }
        let degrees = match style.transform() {
            FontTransform::None => None,
            FontTransform::Rotate90 => Some(90),
            FontTransform::Rotate180 => Some(180),
            FontTransform::Rotate270 => Some(270),
        };
        if let Some(d) = degrees {
            let _ = write!(b, " transform=\"rotate({d}, {}, {})\"", pos.0, pos.1);
        }
        b.push_str(">\n");
        escape(b, text);
        b.push_str("\n</text>\n");
        Ok(())
    }
}

/// A document dropped without `present` is closed as `SVGBackend` closes it.
impl Drop for SvgString<'_> {
    fn drop(&mut self) {
        let _ = self.present();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::*;
    use plotters::style::text_anchor::Pos;

    /// Draws every kind of element the backend writes, with the styles and corner cases
    /// that change its text (transparent colours, both fills, negative coordinates, every
    /// anchor, rotation and font style, characters that need escaping), on `backend`.
    fn draw_everything<DB: DrawingBackend>(backend: DB) {
        let root = backend.into_drawing_area();
        root.fill(&WHITE).unwrap();
        let t = RGBColor(31, 119, 180);
        root.draw(&Rectangle::new([(-3, 4), (50, 60)], t.mix(0.85).filled()))
            .unwrap();
        root.draw(&Rectangle::new([(5, 6), (7, 9)], ShapeStyle::from(&RED)))
            .unwrap();
        root.draw(&Rectangle::new([(5, 6), (7, 9)], TRANSPARENT.filled()))
            .unwrap();
        root.draw(&Circle::new((10, -20), 4, t.filled())).unwrap();
        root.draw(&Circle::new(
            (10, 20),
            7,
            ShapeStyle::from(&BLUE).stroke_width(3),
        ))
        .unwrap();
        root.draw(&PathElement::new(
            vec![(0, 0), (-1, 2), (300, 400), (1_000_000, -1_000_000)],
            ShapeStyle::from(&GREEN).stroke_width(2),
        ))
        .unwrap();
        root.draw(&PathElement::new(vec![(1, 1)], TRANSPARENT))
            .unwrap();
        root.draw(&Circle::new((1, 1), 2, TRANSPARENT.filled()))
            .unwrap();
        root.draw(&Polygon::new(vec![(0, 0), (1, 1), (0, 1)], TRANSPARENT))
            .unwrap();
        let hidden = TextStyle::from(("sans-serif", 9).into_font()).color(&TRANSPARENT);
        root.draw_text("hidden", &hidden, (0, 0)).unwrap();
        // Lines of several widths and opacities, a transparent one skipped.
        for (width, color) in [(1, BLACK.mix(1.0)), (3, t.mix(0.25)), (2, TRANSPARENT)] {
            root.draw(&PathElement::new(
                vec![(-7, 3), (8, -9)],
                ShapeStyle::from(&color).stroke_width(width),
            ))
            .unwrap();
        }
        root.draw(&Rectangle::new([(1, 2), (3, 4)], t.mix(0.0).filled()))
            .unwrap();
        root.draw(&Polygon::new(vec![(0, 0), (9, 3), (-4, 8)], t.mix(0.3)))
            .unwrap();
        root.draw_pixel((3, 4), &BLACK).unwrap();
        root.draw_pixel((3, 4), &TRANSPARENT).unwrap();
        let texts = [
            ("plain", FontStyle::Normal, FontTransform::None),
            ("<β & 'r' \"x\">", FontStyle::Bold, FontTransform::Rotate90),
            ("italic", FontStyle::Italic, FontTransform::Rotate180),
            ("oblique", FontStyle::Oblique, FontTransform::Rotate270),
        ];
        let anchors = [
            (HPos::Left, VPos::Top),
            (HPos::Center, VPos::Center),
            (HPos::Right, VPos::Bottom),
        ];
        for (i, (text, font_style, transform)) in texts.into_iter().enumerate() {
            for (j, (h, v)) in anchors.into_iter().enumerate() {
                let font = ("sans-serif", 13.5 + i as f64, font_style)
                    .into_font()
                    .transform(transform.clone());
                let color = t.mix(0.5 + 0.1 * j as f64);
                let style = TextStyle::from(font).pos(Pos::new(h, v)).color(&color);
                root.draw_text(text, &style, (i as i32 * 7, -(j as i32)))
                    .unwrap();
            }
        }
        root.draw_text(
            "x",
            &TextStyle::from(("serif & <mono>", 10).into_font()),
            (1, 1),
        )
        .unwrap();
        root.present().unwrap();
    }

    /// A whole chart as `crate::plot` draws one: caption, mesh with axis labels, a solid,
    /// a dashed and a marker series, a legend on a translucent box.
    fn draw_chart<DB: DrawingBackend>(backend: DB) {
        let root = backend.into_drawing_area();
        root.fill(&WHITE).unwrap();
        let mut chart = ChartBuilder::on(&root)
            .caption("(b) Yaw rate & <β>", ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(78)
            .build_cartesian_2d(-1.0..14.0, -3.5..2.25)
            .unwrap();
        chart
            .configure_mesh()
            .x_desc("time [s]")
            .y_desc("r [deg/s]")
            .light_line_style(RGBColor(235, 235, 235))
            .draw()
            .unwrap();
        let wave: Vec<(f64, f64)> = (0..300)
            .map(|i| (0.05 * f64::from(i), (0.3 * f64::from(i)).sin() * 3.0))
            .collect();
        chart
            .draw_series(LineSeries::new(
                wave.clone(),
                ShapeStyle::from(&RED).stroke_width(2),
            ))
            .unwrap()
            .label("r")
            .legend(|(x, y)| {
                PathElement::new(
                    vec![(x, y), (x + 20, y)],
                    ShapeStyle::from(&RED).stroke_width(3),
                )
            });
        chart
            .draw_series(DashedLineSeries::new(
                wave.iter().map(|&(x, y)| (x, 0.5 * y)),
                8,
                5,
                ShapeStyle::from(&BLUE).stroke_width(2),
            ))
            .unwrap()
            .label("reference r_d");
        chart
            .draw_series(
                wave.iter()
                    .step_by(25)
                    .map(|&p| Circle::new(p, 4, GREEN.filled())),
            )
            .unwrap()
            .label("points")
            .legend(|(x, y)| Circle::new((x + 10, y), 4, GREEN.filled()));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .unwrap();
        root.present().unwrap();
    }

    /// Both backends' documents of [`draw_everything`], and of a whole chart with a legend.
    #[test]
    fn the_document_is_plotters_own() {
        let (mut ours, mut theirs) = (String::new(), String::new());
        draw_everything(SvgString::new(&mut ours, (640, 480)));
        draw_everything(SVGBackend::with_string(&mut theirs, (640, 480)));
        assert!(ours.len() > 2000, "{ours}");
        assert_eq!(ours, theirs);
        let (mut ours, mut theirs) = (String::new(), String::new());
        draw_chart(SvgString::new(&mut ours, (900, 460)));
        draw_chart(SVGBackend::with_string(&mut theirs, (900, 460)));
        assert!(
            ours.contains("<polyline") && ours.contains("<circle"),
            "{ours}"
        );
        assert_eq!(ours, theirs);
    }

    /// A document dropped without `present` ends as plotters' does.
    #[test]
    fn a_dropped_document_is_closed() {
        let (mut ours, mut theirs) = (String::new(), String::new());
        {
            let mut b = SvgString::new(&mut ours, (10, 20));
            b.draw_line((0, 0), (5, 5), &BLACK.to_backend_color())
                .unwrap();
        }
        {
            let mut b = SVGBackend::with_string(&mut theirs, (10, 20));
            b.draw_line((0, 0), (5, 5), &BLACK.to_backend_color())
                .unwrap();
        }
        assert!(ours.ends_with("</svg>\n"), "{ours}");
        assert_eq!(ours, theirs);
    }
}

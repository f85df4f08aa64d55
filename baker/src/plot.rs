//! Plots for reports, drawn by the `plotters` crate as SVG: line and scatter series on linear or
//! logarithmic axes, optional vertical error bars, axis labels, a title, and a legend in its own
//! panel to the right of the axes, so it never covers data. SVG text is drawn by the viewer, so
//! a fresh machine needs no fonts to write the files.

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;

/// An RGB colour.
pub type Rgb = [u8; 3];

/// Distinguishable series colours.
pub const PALETTE: [Rgb; 6] = [
    [31, 119, 180],
    [214, 39, 40],
    [44, 160, 44],
    [148, 103, 189],
    [255, 127, 14],
    [23, 190, 207],
];

/// How a series is drawn.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Style {
    /// Joined by straight lines.
    #[default]
    Line,
    /// Dots only, of this radius in pixels.
    Points(i32),
}

/// One series.
#[derive(Clone, Debug, Default)]
pub struct Series {
    /// Legend text (empty: not in the legend).
    pub label: String,
    /// Colour.
    pub color: Rgb,
    /// Drawing style.
    pub style: Style,
    /// `(x, y)` points; non-finite points (and non-positive ones on a log axis) are skipped.
    pub points: Vec<(f64, f64)>,
    /// One standard error per point (`y ± e` drawn as a vertical bar), or empty for none.
    pub errors: Vec<f64>,
}

/// A plot: axes, labels, series.
#[derive(Clone, Debug)]
pub struct Plot {
    /// Title above the plot.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// Logarithmic x axis.
    pub x_log: bool,
    /// Logarithmic y axis.
    pub y_log: bool,
    /// x range; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
    /// y range; `None` fits the data.
    pub y_range: Option<(f64, f64)>,
    /// The series, drawn in order.
    pub series: Vec<Series>,
}

/// Width of the legend panel, pixels.
const LEGEND_WIDTH: u32 = 230;

fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

fn err(e: impl std::fmt::Display) -> String {
    format!("plot: {e}")
}

impl Plot {
    /// The axis range: the fixed one, or the data's padded (by a factor of 1.5 on a log axis).
    fn range(&self, axis_x: bool) -> (f64, f64) {
        let (fixed, log) = if axis_x {
            (self.x_range, self.x_log)
        } else {
            (self.y_range, self.y_log)
        };
        if let Some(r) = fixed {
            return r;
        }
        let vals = self
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .map(|&(x, y)| if axis_x { x } else { y })
            .filter(|v| v.is_finite() && (!log || *v > 0.0));
        let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        if !lo.is_finite() {
            return if log { (1.0, 10.0) } else { (0.0, 1.0) };
        }
        if log {
            (lo / 1.5, hi * 1.5)
        } else if hi > lo {
            let pad = 0.05 * (hi - lo);
            (lo - pad, hi + pad)
        } else {
            (lo - 1.0, hi + 1.0)
        }
    }

    /// Whether a point can be drawn on these axes.
    fn drawable(&self, (x, y): (f64, f64)) -> bool {
        x.is_finite() && y.is_finite() && (!self.x_log || x > 0.0) && (!self.y_log || y > 0.0)
    }

    /// Renders the plot as an SVG document, `width × height` pixels (the legend panel
    /// included).
    pub fn svg(&self, width: u32, height: u32) -> Result<String, String> {
        let mut out = String::new();
        {
            let root = SVGBackend::with_string(&mut out, (width, height)).into_drawing_area();
            root.fill(&WHITE).map_err(err)?;
            let (chart, legend) = root.split_horizontally(width.saturating_sub(LEGEND_WIDTH));
            let (xr, yr) = (self.range(true), self.range(false));
            let (x, y) = (xr.0..xr.1, yr.0..yr.1);
            // Ticks closer to zero than this are zero (rounding of a linear axis's steps).
            let span = |r: (f64, f64), log: bool| if log { 0.0 } else { (r.1 - r.0).abs() };
            let spans = (span(xr, self.x_log), span(yr, self.y_log));
            match (self.x_log, self.y_log) {
                (false, false) => self.draw(&chart, x, y, spans)?,
                (true, false) => self.draw(&chart, log_axis(xr), y, spans)?,
                (false, true) => self.draw(&chart, x, log_axis(yr), spans)?,
                (true, true) => self.draw(&chart, log_axis(xr), log_axis(yr), spans)?,
            }
            self.draw_legend(&legend)?;
            root.present().map_err(err)?;
        }
        Ok(out)
    }

    fn draw<X, Y>(
        &self,
        area: &DrawingArea<SVGBackend, Shift>,
        x: X,
        y: Y,
        (x_span, y_span): (f64, f64),
    ) -> Result<(), String>
    where
        X: AsRangedCoord<Value = f64>,
        Y: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        let mut chart = ChartBuilder::on(area)
            .caption(&self.title, ("sans-serif", 17))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(78)
            .build_cartesian_2d(x, y)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 15))
            .light_line_style(RGBColor(235, 235, 235))
            .bold_line_style(RGBColor(210, 210, 210))
            .x_labels(10)
            .y_labels(10)
            .x_label_formatter(&|v| tick(*v, x_span))
            .y_label_formatter(&|v| tick(*v, y_span))
            .draw()
            .map_err(err)?;
        for s in &self.series {
            let color = rgb(s.color);
            match s.style {
                Style::Line => {
                    // A gap in the data (a skipped point) breaks the line.
                    let mut run: Vec<(f64, f64)> = Vec::new();
                    for &p in &s.points {
                        if self.drawable(p) {
                            run.push(p);
                        } else if !run.is_empty() {
                            chart
                                .draw_series(LineSeries::new(
                                    std::mem::take(&mut run),
                                    color.stroke_width(2),
                                ))
                                .map_err(err)?;
                        }
                    }
                    chart
                        .draw_series(LineSeries::new(run, color.stroke_width(2)))
                        .map_err(err)?;
                }
                Style::Points(r) => {
                    chart
                        .draw_series(
                            s.points
                                .iter()
                                .copied()
                                .filter(|&p| self.drawable(p))
                                .map(|p| Circle::new(p, r.max(1) as u32, color.filled())),
                        )
                        .map_err(err)?;
                }
            }
            if s.errors.len() == s.points.len() {
                let bars = s
                    .points
                    .iter()
                    .zip(&s.errors)
                    .filter_map(|(&(px, py), &e)| {
                        let (lo, hi) = (py - e, py + e);
                        let lo = if self.y_log && lo <= 0.0 {
                            py / 10.0
                        } else {
                            lo
                        };
                        (self.drawable((px, py)) && e.is_finite() && e > 0.0).then(|| {
                            ErrorBar::new_vertical(px, lo, py, hi, color.stroke_width(1), 6)
                        })
                    });
                chart.draw_series(bars).map_err(err)?;
            }
        }
        Ok(())
    }

    /// The legend in its own panel: one row per labelled series, its mark and its text.
    fn draw_legend(&self, area: &DrawingArea<SVGBackend, Shift>) -> Result<(), String> {
        let text = ("sans-serif", 13).into_font().color(&BLACK);
        let mut y = 48;
        for s in self.series.iter().filter(|s| !s.label.is_empty()) {
            let color = rgb(s.color);
            match s.style {
                Style::Line => area
                    .draw(&PathElement::new(
                        vec![(6, y + 7), (30, y + 7)],
                        color.stroke_width(2),
                    ))
                    .map_err(err)?,
                Style::Points(r) => area
                    .draw(&Circle::new((18, y + 7), r.max(2) as u32, color.filled()))
                    .map_err(err)?,
            }
            // Long labels wrap onto a second line at a word boundary.
            let (first, rest) = wrap(&s.label, 28);
            area.draw(&Text::new(first, (38, y), text.clone()))
                .map_err(err)?;
            if !rest.is_empty() {
                y += 16;
                area.draw(&Text::new(rest, (38, y), text.clone()))
                    .map_err(err)?;
            }
            y += 24;
        }
        Ok(())
    }
}

/// A logarithmic axis over `(lo, hi)` with ticks at `1, 2, 5 × 10^k` (every integer multiple
/// within a decade and a half; powers of ten only beyond three and a half decades, every other
/// one beyond twelve).
fn log_axis(
    (lo, hi): (f64, f64),
) -> plotters::coord::combinators::WithKeyPoints<plotters::coord::combinators::LogCoord<f64>> {
    (lo..hi).log_scale().with_key_points(log_ticks(lo, hi))
}

fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return Vec::new();
    }
    let decades = (hi / lo).log10();
    let mantissas: &[f64] = if decades <= 1.5 {
        &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]
    } else if decades <= 3.5 {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0]
    };
    let step = if decades > 12.0 { 2 } else { 1 };
    let (k0, k1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let mut out = Vec::new();
    for k in (k0..=k1).filter(|k| (k - k0) % step == 0) {
        for &m in mantissas {
            // Divided for negative k, so 0.3 is the double nearest 0.3.
            let v = if k < 0 {
                m / 10f64.powi(-k)
            } else {
                m * 10f64.powi(k)
            };
            if v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9) {
                out.push(v);
            }
        }
    }
    out
}

/// A tick label: plain for moderate magnitudes, scientific otherwise; `0` within `1e−9` of
/// the axis span `span` of zero (0 for a log axis).
fn tick(v: f64, span: f64) -> String {
    let a = v.abs();
    if v == 0.0 || a < 1e-9 * span {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.0e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.3}");
        let s = s.trim_end_matches('0');
        s.trim_end_matches('.').to_string()
    }
}

/// `label` split after at most `width` characters at a space (the rest unsplit).
fn wrap(label: &str, width: usize) -> (String, String) {
    if label.chars().count() <= width {
        return (label.to_string(), String::new());
    }
    let cut = label
        .char_indices()
        .take_while(|&(i, _)| label[..i].chars().count() <= width)
        .filter(|&(_, c)| c == ' ')
        .map(|(i, _)| i)
        .last();
    match cut {
        Some(i) => (label[..i].to_string(), label[i + 1..].to_string()),
        None => (label.to_string(), String::new()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plot(x_log: bool, y_log: bool) -> Plot {
        Plot {
            title: "t".into(),
            x_label: "x".into(),
            y_label: "y".into(),
            x_log,
            y_log,
            x_range: None,
            y_range: None,
            series: vec![
                Series {
                    label: "a line with a rather long label that wraps".into(),
                    color: PALETTE[0],
                    style: Style::Line,
                    points: vec![(1.0, 2.0), (f64::NAN, 1.0), (2.0, 3.0), (3.0, 5.0)],
                    errors: Vec::new(),
                },
                Series {
                    label: "points".into(),
                    color: PALETTE[1],
                    style: Style::Points(3),
                    points: vec![(1.5, 2.5), (-1.0, 0.0), (2.5, 4.0)],
                    errors: vec![0.1, 0.2, 5.0],
                },
            ],
        }
    }

    #[test]
    fn every_axis_combination_renders_a_document_with_its_labels() {
        for (xl, yl) in [(false, false), (true, false), (false, true), (true, true)] {
            let svg = plot(xl, yl).svg(640, 400).unwrap();
            assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
            assert!(svg.contains("a line with a rather long") && svg.contains("points"));
        }
    }

    #[test]
    fn log_ticks_follow_the_span() {
        assert_eq!(
            log_ticks(0.3, 3.0),
            vec![0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 2.0, 3.0]
        );
        assert_eq!(
            log_ticks(1.0, 1000.0),
            vec![1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0]
        );
        assert_eq!(log_ticks(1e-3, 1e3).len(), 7);
        assert!(log_ticks(0.0, 1.0).is_empty());
    }

    #[test]
    fn ticks_and_wrapping() {
        assert_eq!(tick(0.0, 1.0), "0");
        assert_eq!(tick(-6e-17, 1.5), "0");
        assert_eq!(tick(0.25, 1.0), "0.25");
        assert_eq!(tick(1000.0, 0.0), "1000");
        assert_eq!(tick(1e-6, 0.0), "1e-6");
        assert_eq!(wrap("short", 28), ("short".into(), String::new()));
        let (a, b) = wrap("one two three four five six seven eight", 12);
        assert_eq!(
            (a.as_str(), b.as_str()),
            ("one two", "three four five six seven eight")
        );
    }
}

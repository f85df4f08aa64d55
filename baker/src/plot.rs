//! Small PNG plots for reports: line and scatter series on linear or logarithmic axes, with
//! ticks, axis labels, a title and a legend. Pixels are drawn here; `png` encodes them and
//! `font8x8` supplies the glyphs (Latin and Greek), so a fresh machine needs no fonts.

use font8x8::{BASIC_FONTS, GREEK_FONTS, LATIN_FONTS, UnicodeFonts};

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
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    /// Joined by straight lines, with a dot at each point.
    Line,
    /// Dots only, of this radius in pixels.
    Points(i32),
}

/// One series.
#[derive(Clone, Debug)]
pub struct Series {
    /// Legend text (empty: not in the legend).
    pub label: String,
    /// Colour.
    pub color: Rgb,
    /// Drawing style.
    pub style: Style,
    /// `(x, y)` points; non-finite points (and non-positive ones on a log axis) are skipped.
    pub points: Vec<(f64, f64)>,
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

struct Canvas {
    w: i32,
    h: i32,
    px: Vec<u8>,
}

impl Canvas {
    fn new(w: i32, h: i32) -> Self {
        Self {
            w,
            h,
            px: vec![255; (w * h * 3) as usize],
        }
    }

    fn set(&mut self, x: i32, y: i32, c: Rgb) {
        if x >= 0 && y >= 0 && x < self.w && y < self.h {
            let i = ((y * self.w + x) * 3) as usize;
            self.px[i..i + 3].copy_from_slice(&c);
        }
    }

    fn line(&mut self, (x0, y0): (i32, i32), (x1, y1): (i32, i32), c: Rgb) {
        let (dx, dy) = ((x1 - x0).abs(), -(y1 - y0).abs());
        let (sx, sy) = (if x0 < x1 { 1 } else { -1 }, if y0 < y1 { 1 } else { -1 });
        let (mut x, mut y, mut err) = (x0, y0, dx + dy);
        // Long lines from far outside the canvas are clipped by the step limit.
        for _ in 0..4 * (self.w + self.h) {
            self.set(x, y, c);
            if x == x1 && y == y1 {
                break;
            }
            let e2 = 2 * err;
            if e2 >= dy {
                err += dy;
                x += sx;
            }
            if e2 <= dx {
                err += dx;
                y += sy;
            }
        }
    }

    fn dot(&mut self, x: i32, y: i32, r: i32, c: Rgb) {
        for dy in -r..=r {
            for dx in -r..=r {
                if dx * dx + dy * dy <= r * r {
                    self.set(x + dx, y + dy, c);
                }
            }
        }
    }

    fn glyph(c: char) -> [u8; 8] {
        BASIC_FONTS
            .get(c)
            .or_else(|| GREEK_FONTS.get(c))
            .or_else(|| LATIN_FONTS.get(c))
            .unwrap_or([0; 8])
    }

    /// Text with its top-left corner at `(x, y)`; `vertical` runs bottom to top.
    fn text(&mut self, x: i32, y: i32, s: &str, c: Rgb, vertical: bool) {
        for (k, ch) in s.chars().enumerate() {
            let g = Self::glyph(ch);
            for (row, bits) in g.iter().enumerate() {
                for col in 0..8 {
                    if bits >> col & 1 == 1 {
                        let (u, v) = (k as i32 * 8 + col, row as i32);
                        if vertical {
                            self.set(x + v, y - u, c);
                        } else {
                            self.set(x + u, y + v, c);
                        }
                    }
                }
            }
        }
    }
}

fn text_width(s: &str) -> i32 {
    8 * s.chars().count() as i32
}

/// Tick positions for `[lo, hi]`: 1–2–5 steps on a linear axis, decades on a log axis.
fn ticks(lo: f64, hi: f64, log: bool) -> Vec<f64> {
    if log {
        let (a, b) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
        let step = ((b - a) / 8).max(1);
        return (a..=b)
            .step_by(step as usize)
            .map(|e| 10f64.powi(e))
            .filter(|&t| t >= lo * 0.999 && t <= hi * 1.001)
            .collect();
    }
    let raw = (hi - lo) / 6.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * mag);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + 1e-9 * step && out.len() < 50 {
        out.push(if t.abs() < 1e-12 * step { 0.0 } else { t });
        t += step;
    }
    out
}

fn tick_label(t: f64, log: bool) -> String {
    if log {
        let e = t.log10().round() as i32;
        return if (-2..=3).contains(&e) {
            format!("{t}")
        } else {
            format!("1e{e}")
        };
    }
    let s = format!("{t:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

impl Plot {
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

    /// Renders the plot as PNG bytes, `width × height` pixels.
    pub fn png(&self, width: u32, height: u32) -> Result<Vec<u8>, String> {
        let (w, h) = (width as i32, height as i32);
        let mut c = Canvas::new(w, h);
        let (left, right, top, bottom) = (80, 20, 36, 56);
        let (pw, ph) = (w - left - right, h - top - bottom);
        let (xr, yr) = (self.range(true), self.range(false));
        let map = |v: f64, (lo, hi): (f64, f64), log: bool| {
            if log {
                (v.ln() - lo.ln()) / (hi.ln() - lo.ln())
            } else {
                (v - lo) / (hi - lo)
            }
        };
        let to_px = |x: f64, y: f64| -> Option<(i32, i32)> {
            if !x.is_finite()
                || !y.is_finite()
                || (self.x_log && x <= 0.0)
                || (self.y_log && y <= 0.0)
            {
                return None;
            }
            let (u, v) = (map(x, xr, self.x_log), map(y, yr, self.y_log));
            if !(-0.01..=1.01).contains(&u) || !(-0.01..=1.01).contains(&v) {
                return None;
            }
            Some((
                left + (u * pw as f64).round() as i32,
                top + ph - (v * ph as f64).round() as i32,
            ))
        };
        let grey = [215, 215, 215];
        let black = [0, 0, 0];
        for t in ticks(xr.0, xr.1, self.x_log) {
            if let Some((x, _)) = to_px(t, yr.0) {
                c.line((x, top), (x, top + ph), grey);
                c.line((x, top + ph), (x, top + ph + 4), black);
                let l = tick_label(t, self.x_log);
                c.text(x - text_width(&l) / 2, top + ph + 8, &l, black, false);
            }
        }
        for t in ticks(yr.0, yr.1, self.y_log) {
            if let Some((_, y)) = to_px(xr.0, t) {
                c.line((left, y), (left + pw, y), grey);
                c.line((left - 4, y), (left, y), black);
                let l = tick_label(t, self.y_log);
                c.text(left - 8 - text_width(&l), y - 4, &l, black, false);
            }
        }
        c.line((left, top), (left, top + ph), black);
        c.line((left, top + ph), (left + pw, top + ph), black);
        c.line((left, top), (left + pw, top), black);
        c.line((left + pw, top), (left + pw, top + ph), black);
        c.text(
            left + (pw - text_width(&self.x_label)) / 2,
            h - 20,
            &self.x_label,
            black,
            false,
        );
        c.text(
            12,
            top + (ph + text_width(&self.y_label)) / 2,
            &self.y_label,
            black,
            true,
        );
        c.text(
            left + (pw - text_width(&self.title)) / 2,
            12,
            &self.title,
            black,
            false,
        );
        for s in &self.series {
            let mut prev: Option<(i32, i32)> = None;
            for &(x, y) in &s.points {
                let p = to_px(x, y);
                match (s.style, p) {
                    (Style::Line, Some(p)) => {
                        if let Some(q) = prev {
                            c.line(q, p, s.color);
                        }
                        c.dot(p.0, p.1, 2, s.color);
                    }
                    (Style::Points(r), Some(p)) => c.dot(p.0, p.1, r, s.color),
                    _ => {}
                }
                prev = p;
            }
        }
        // Legend, top-left inside the plot.
        let mut y = top + 8;
        for s in self.series.iter().filter(|s| !s.label.is_empty()) {
            c.dot(left + 14, y + 4, 3, s.color);
            if s.style == Style::Line {
                c.line((left + 6, y + 4), (left + 22, y + 4), s.color);
            }
            c.text(left + 28, y, &s.label, black, false);
            y += 12;
        }
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, width, height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut wr = enc.write_header().map_err(|e| e.to_string())?;
            wr.write_image_data(&c.px).map_err(|e| e.to_string())?;
        }
        Ok(out)
    }
}

//! PNG figures with plotters: line plots (linear or log axes with value ticks, distinct colours
//! and markers, failed runs marked in the legend) and particle snapshots with a colour bar.
//!
//! Text is drawn with the bundled DejaVu Sans (`fonts/`, its licence beside it), so a figure
//! looks the same on every machine and needs no system fonts.

use plotters::coord::combinators::LogCoord;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, KeyPointWeight, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::error::Error;
use std::ops::Range;
use std::path::Path;
use std::sync::Once;

/// The colour type of [`Style`], re-exported so that users need not depend on plotters.
pub use plotters::style::RGBColor;

/// Any error of a plot (I/O, drawing, font).
pub type PlotResult = Result<(), Box<dyn Error>>;

const FONT: &str = "sans-serif";

fn register_font() -> PlotResult {
    static ONCE: Once = Once::new();
    let mut result = Ok(());
    ONCE.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../fonts/DejaVuSans.ttf");
        if plotters::style::register_font(FONT, FontStyle::Normal, bytes).is_err() {
            result = Err("the bundled font DejaVuSans.ttf could not be read".into());
        }
    });
    result
}

/// A qualitative palette whose colours stay distinct for colour-blind readers (Okabe & Ito).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

/// Marker shapes, cycled independently of the colours.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    /// A filled circle.
    Circle,
    /// A filled triangle.
    Triangle,
    /// A filled square.
    Square,
    /// A cross.
    Cross,
    /// No marker (a plain line).
    None,
}

const MARKERS: [Marker; 4] = [
    Marker::Circle,
    Marker::Triangle,
    Marker::Square,
    Marker::Cross,
];

/// How one series is drawn.
#[derive(Clone, Copy, Debug)]
pub struct Style {
    /// Line and marker colour.
    pub colour: RGBColor,
    /// Marker at every point.
    pub marker: Marker,
    /// Whether the points are joined.
    pub line: bool,
}

impl Style {
    /// The `k`-th style of a figure: colours and markers cycle at different periods, so
    /// neighbouring series differ in both.
    pub fn nth(k: usize) -> Style {
        Style {
            colour: PALETTE[k % PALETTE.len()],
            marker: MARKERS[k % MARKERS.len()],
            line: true,
        }
    }

    /// Markers only (reference data, such as experiments or a benchmark table).
    pub fn points(self) -> Style {
        Style {
            line: false,
            ..self
        }
    }

    /// A line without markers.
    pub fn plain(self) -> Style {
        Style {
            marker: Marker::None,
            ..self
        }
    }
}

/// One series of a line plot. A series with no points is listed in the legend as failed
/// (`label (failed)`), so that a reader sees it was run.
pub struct Series<'a> {
    /// Legend entry.
    pub label: String,
    /// (x, y) points; non-finite values are left out.
    pub points: &'a [(f64, f64)],
    /// Colour, marker, line.
    pub style: Style,
}

/// One axis of a line plot.
#[derive(Clone, Debug)]
pub struct Axis {
    /// Label.
    pub label: String,
    /// Logarithmic scale.
    pub log: bool,
    /// Tick values (labelled with their value); `None` picks them.
    pub ticks: Option<Vec<f64>>,
}

impl Axis {
    /// A linear axis with automatic ticks.
    pub fn linear(label: &str) -> Axis {
        Axis {
            label: label.into(),
            log: false,
            ticks: None,
        }
    }
    /// A logarithmic axis with automatic ticks (decades, or 1-2-5 within a decade).
    pub fn log(label: &str) -> Axis {
        Axis {
            label: label.into(),
            log: true,
            ticks: None,
        }
    }
    /// These tick values.
    pub fn ticks(mut self, ticks: &[f64]) -> Axis {
        self.ticks = Some(ticks.to_vec());
        self
    }
}

/// A line plot.
pub struct Figure<'a> {
    /// Title above the plot.
    pub title: String,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// The series, drawn in order.
    pub series: Vec<Series<'a>>,
}

/// Formats a tick value briefly: 20, 0.5, 1e-3, 2.5e4.
pub fn tick_label(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-2..1e4).contains(&a) {
        let s = format!("{v:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        let s = format!("{v:.1e}");
        s.replace(".0e", "e")
    }
}

/// Ticks for [lo, hi]: 1-2-5 steps on a linear axis, decades (or 1-2-5 within one) on a log axis.
fn auto_ticks(lo: f64, hi: f64, log: bool) -> Vec<f64> {
    let mut out = Vec::new();
    if log {
        let (d0, d1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
        let mults: &[f64] = if d1 - d0 <= 2 {
            &[1.0, 2.0, 5.0]
        } else {
            &[1.0]
        };
        let step = ((d1 - d0) / 8).max(1);
        let mut d = d0;
        while d <= d1 {
            for m in mults {
                let v = m * 10f64.powi(d);
                if v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9) {
                    out.push(v);
                }
            }
            d += step;
        }
    } else {
        let raw = (hi - lo) / 6.0;
        let mag = 10f64.powf(raw.log10().floor());
        let step = [1.0, 2.0, 5.0, 10.0]
            .iter()
            .map(|m| m * mag)
            .find(|s| *s >= raw)
            .unwrap_or(10.0 * mag);
        let mut v = (lo / step).ceil() * step;
        while v <= hi + 1e-9 * step {
            out.push(if v.abs() < 1e-12 * step { 0.0 } else { v });
            v += step;
        }
    }
    out
}

/// The data range of an axis with a margin (multiplicative on a log axis).
fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return if log { (0.1, 10.0) } else { (0.0, 1.0) };
    }
    if log {
        let (a, b) = (lo.log10(), hi.log10());
        let m = ((b - a) * 0.06).max(0.05);
        (10f64.powf(a - m), 10f64.powf(b + m))
    } else {
        let m = ((hi - lo) * 0.05).max(1e-12 * hi.abs().max(1.0));
        (lo - m, hi + m)
    }
}

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

/// The legend: one row per series (its line and marker, then its label), top to bottom.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    entries: &[(String, Style)],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let text = TextStyle::from((FONT, 15).into_font()).color(&BLACK);
    for (k, (label, style)) in entries.iter().enumerate() {
        let y = 60 + 26 * k as i32;
        if style.line {
            area.draw(&PathElement::new(
                vec![(6, y), (36, y)],
                style.colour.stroke_width(2),
            ))?;
        }
        let c = style.colour.filled();
        let m = (21, y);
        match style.marker {
            Marker::Circle => area.draw(&Circle::new(m, 4, c))?,
            Marker::Triangle => area.draw(&TriangleMarker::new(m, 5, c))?,
            Marker::Square => {
                area.draw(&Rectangle::new([(m.0 - 4, m.1 - 4), (m.0 + 4, m.1 + 4)], c))?
            }
            Marker::Cross => area.draw(&Cross::new(m, 5, style.colour.stroke_width(2)))?,
            Marker::None => {}
        }
        area.draw(&Text::new(label.clone(), (44, y - 8), text.clone()))?;
    }
    Ok(())
}

/// An axis with exactly the given ticks (bold lines and labels) and the inner coordinate's map.
struct Ticked<R> {
    inner: R,
    ticks: Vec<f64>,
}

impl<R: Ranged<ValueType = f64>> Ranged for Ticked<R> {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;
    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(v, limit)
    }
    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        match hint.weight() {
            KeyPointWeight::Bold => self.ticks.clone(),
            KeyPointWeight::Any => Vec::new(),
        }
    }
    fn range(&self) -> Range<f64> {
        self.inner.range()
    }
    fn axis_pixel_range(&self, limit: (i32, i32)) -> Range<i32> {
        self.inner.axis_pixel_range(limit)
    }
}

fn ticked<R: Ranged<ValueType = f64>>(inner: R, ticks: Vec<f64>) -> Ticked<R> {
    Ticked { inner, ticks }
}

fn draw_lines<X, Y>(path: &Path, fig: &Figure<'_>, x: X, y: Y) -> Result<(), String>
where
    X: Ranged<ValueType = f64, FormatOption = DefaultFormatting>,
    Y: Ranged<ValueType = f64, FormatOption = DefaultFormatting>,
{
    let legend_width = 40
        + 8 * fig
            .series
            .iter()
            .map(|s| s.label.len() + 9)
            .max()
            .unwrap_or(0) as u32;
    let legend_width = legend_width.clamp(120, 420);
    let size = (820 + legend_width, 620);
    let mut pixels = canvas(size);
    draw_lines_on(&mut pixels, size, fig, x, y)?;
    write_png(path, &pixels, size).map_err(err)
}

fn draw_lines_on<X, Y>(
    pixels: &mut [u8],
    size: (u32, u32),
    fig: &Figure<'_>,
    x: X,
    y: Y,
) -> Result<(), String>
where
    X: Ranged<ValueType = f64, FormatOption = DefaultFormatting>,
    Y: Ranged<ValueType = f64, FormatOption = DefaultFormatting>,
{
    let root = BitMapBackend::with_buffer(pixels, size).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let (main, side) = root.split_horizontally(820);
    let mut chart = ChartBuilder::on(&main)
        .caption(&fig.title, (FONT, 22))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(80)
        .build_cartesian_2d(x, y)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(&fig.x.label)
        .y_desc(&fig.y.label)
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| tick_label(*v))
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(err)?;
    let mut legend = Vec::new();
    for s in &fig.series {
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|(a, b)| {
                a.is_finite()
                    && b.is_finite()
                    && (!fig.x.log || *a > 0.0)
                    && (!fig.y.log || *b > 0.0)
            })
            .collect();
        let style = s.style;
        let label = if pts.is_empty() {
            format!("{} (failed)", s.label)
        } else {
            s.label.clone()
        };
        let anno = if style.line && pts.len() > 1 {
            chart
                .draw_series(LineSeries::new(pts.clone(), style.colour.stroke_width(2)))
                .map_err(err)?
        } else {
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(err)?
        };
        let _ = anno;
        legend.push((label, style));
        let c = style.colour.filled();
        let at = pts.iter().copied();
        match style.marker {
            Marker::Circle => {
                chart
                    .draw_series(at.map(|p| Circle::new(p, 4, c)))
                    .map_err(err)?;
            }
            Marker::Triangle => {
                chart
                    .draw_series(at.map(|p| TriangleMarker::new(p, 5, c)))
                    .map_err(err)?;
            }
            Marker::Square => {
                chart
                    .draw_series(
                        at.map(|p| EmptyElement::at(p) + Rectangle::new([(-4, -4), (4, 4)], c)),
                    )
                    .map_err(err)?;
            }
            Marker::Cross => {
                chart
                    .draw_series(at.map(|p| Cross::new(p, 5, style.colour.stroke_width(2))))
                    .map_err(err)?;
            }
            Marker::None => {}
        }
    }
    draw_legend(&side, &legend).map_err(err)?;
    root.present().map_err(err)
}

/// Writes a line plot as PNG, with the legend to the right of the plot.
pub fn lines(path: &Path, fig: &Figure<'_>) -> PlotResult {
    register_font()?;
    let all = || fig.series.iter().flat_map(|s| s.points.iter());
    let (x0, x1) = range(all().map(|p| p.0), fig.x.log);
    let (y0, y1) = range(all().map(|p| p.1), fig.y.log);
    let xt = fig
        .x
        .ticks
        .clone()
        .unwrap_or_else(|| auto_ticks(x0, x1, fig.x.log));
    let yt = fig
        .y
        .ticks
        .clone()
        .unwrap_or_else(|| auto_ticks(y0, y1, fig.y.log));
    // The four axis combinations are four coordinate types.
    let lin = |a: f64, b: f64| RangedCoordf64::from(a..b);
    let lg = |a: f64, b: f64| -> LogCoord<f64> { (a..b).log_scale().into() };
    let drawn = match (fig.x.log, fig.y.log) {
        (false, false) => draw_lines(path, fig, ticked(lin(x0, x1), xt), ticked(lin(y0, y1), yt)),
        (true, false) => draw_lines(path, fig, ticked(lg(x0, x1), xt), ticked(lin(y0, y1), yt)),
        (false, true) => draw_lines(path, fig, ticked(lin(x0, x1), xt), ticked(lg(y0, y1), yt)),
        (true, true) => draw_lines(path, fig, ticked(lg(x0, x1), xt), ticked(lg(y0, y1), yt)),
    };
    drawn.map_err(Into::into)
}

/// A perceptually ordered colour map (viridis control points, linearly interpolated), t ∈ [0, 1].
pub fn viridis(t: f64) -> RGBColor {
    const P: [[f64; 3]; 6] = [
        [68.0, 1.0, 84.0],
        [65.0, 68.0, 135.0],
        [42.0, 120.0, 142.0],
        [34.0, 168.0, 132.0],
        [122.0, 209.0, 81.0],
        [253.0, 231.0, 37.0],
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    } * (P.len() - 1) as f64;
    let k = (t.floor() as usize).min(P.len() - 2);
    let f = t - k as f64;
    let c = |i: usize| (P[k][i] + f * (P[k + 1][i] - P[k][i])).round() as u8;
    RGBColor(c(0), c(1), c(2))
}

/// A particle snapshot: every particle a dot coloured by `value` (walls grey), with a colour
/// bar labelled `quantity`, in the box `lo`–`hi` at its aspect ratio.
pub fn snapshot(
    path: &Path,
    x: &[[f64; 2]],
    value: &[f64],
    wall: &[bool],
    box_: ([f64; 2], [f64; 2]),
    title: &str,
    quantity: &str,
) -> PlotResult {
    register_font()?;
    let (lo, hi) = box_;
    let (w, h) = (hi[0] - lo[0], hi[1] - lo[1]);
    let side = 760.0;
    let (pw, ph) = if w >= h {
        (side, side * h / w)
    } else {
        (side * w / h, side)
    };
    let size = ((pw + 230.0) as u32, (ph + 110.0) as u32);
    let mut pixels = canvas(size);
    draw_snapshot(
        &mut pixels,
        size,
        (pw, x, value, wall),
        box_,
        title,
        quantity,
    )?;
    write_png(path, &pixels, size)
}

/// The drawing of [`snapshot`] into `pixels`: the plot width and the particles, then as there.
fn draw_snapshot(
    pixels: &mut [u8],
    size: (u32, u32),
    (pw, x, value, wall): (f64, &[[f64; 2]], &[f64], &[bool]),
    (lo, hi): ([f64; 2], [f64; 2]),
    title: &str,
    quantity: &str,
) -> PlotResult {
    let root = BitMapBackend::with_buffer(pixels, size).into_drawing_area();
    root.fill(&WHITE)?;
    let (plot, bar) = root.split_horizontally(size.0 - 130);
    let fluid = || {
        value
            .iter()
            .zip(wall)
            .filter(|(_, w)| !**w)
            .map(|(v, _)| *v)
    };
    let vmin = fluid()
        .filter(|v| v.is_finite())
        .fold(f64::INFINITY, f64::min);
    let vmax = fluid()
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    let (vmin, vmax) = if vmin.is_finite() && vmax > vmin {
        (vmin, vmax)
    } else {
        (0.0, 1.0)
    };
    let mut chart = ChartBuilder::on(&plot)
        .caption(title, (FONT, 20))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(lo[0]..hi[0], lo[1]..hi[1])?;
    chart
        .configure_mesh()
        .disable_mesh()
        .label_style((FONT, 14))
        .x_label_formatter(&|v| tick_label(*v))
        .y_label_formatter(&|v| tick_label(*v))
        .draw()?;
    let radius = ((pw / (x.len().max(1) as f64).sqrt()) * 0.45).clamp(1.0, 6.0) as i32;
    let grey = RGBColor(170, 170, 170);
    chart.draw_series(x.iter().zip(value).zip(wall).map(|((p, v), w)| {
        let c = if *w {
            grey
        } else {
            viridis((v - vmin) / (vmax - vmin))
        };
        Circle::new((p[0], p[1]), radius, c.filled())
    }))?;
    // The colour bar.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(44)
        .margin_bottom(46)
        .margin_right(64)
        .y_label_area_size(0)
        .right_y_label_area_size(56)
        .build_cartesian_2d(0.0..1.0, vmin..vmax)?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(quantity)
        .label_style((FONT, 13))
        .axis_desc_style((FONT, 15))
        .y_label_formatter(&|v| tick_label(*v))
        .draw()?;
    let steps = 200;
    cb.draw_series((0..steps).map(|k| {
        let a = vmin + (vmax - vmin) * k as f64 / steps as f64;
        let b = vmin + (vmax - vmin) * (k + 1) as f64 / steps as f64;
        Rectangle::new(
            [(0.0, a), (1.0, b)],
            viridis((k as f64 + 0.5) / steps as f64).filled(),
        )
    }))?;
    root.present()?;
    Ok(())
}

/// An RGB pixel buffer of `size` for plotters' bitmap backend.
fn canvas(size: (u32, u32)) -> Vec<u8> {
    vec![255; 3 * size.0 as usize * size.1 as usize]
}

/// Encodes an RGB buffer as PNG (with the `png` crate: plotters' own encoder pulls in the whole
/// `image` crate, which doubled the drivers' first build).
fn write_png(path: &Path, pixels: &[u8], (w, h): (u32, u32)) -> PlotResult {
    let file = std::io::BufWriter::new(std::fs::File::create(path)?);
    let mut enc = png::Encoder::new(file, w, h);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut writer = enc.write_header()?;
    writer.write_image_data(pixels)?;
    writer.finish()?;
    Ok(())
}

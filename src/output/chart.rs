//! Charts as data, drawn to SVG and PNG with plotters. This module knows no
//! model and no physics: a [`Figure`] is panels of lines, points, shaded bands
//! and labels with labelled axes.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::Error;

/// The font every figure uses: DejaVu Sans, bundled (assets/fonts, with its licence)
/// so that PNG text renders the same on every machine. SVG names the family only.
const FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
const FONT: &str = "sans-serif";

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bundled file is a valid TrueType font; a failure would show as missing text.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES);
    });
}

/// Okabe–Ito colours (distinguishable with colour-blindness), then grey.
const PALETTE: [(u8, u8, u8); 8] = [
    (0, 114, 178),
    (213, 94, 0),
    (0, 158, 115),
    (204, 121, 167),
    (230, 159, 0),
    (86, 180, 233),
    (0, 0, 0),
    (120, 120, 120),
];

pub fn color(i: usize) -> RGBColor {
    let (r, g, b) = PALETTE[i % PALETTE.len()];
    RGBColor(r, g, b)
}

#[derive(Clone, Debug, Default)]
pub struct Axis {
    pub label: String,
    pub log: bool,
    /// Fixed range; else from the data (with a margin on linear axes).
    pub range: Option<(f64, f64)>,
}

impl Axis {
    pub fn new(label: impl Into<String>) -> Axis {
        Axis {
            label: label.into(),
            ..Axis::default()
        }
    }
    pub fn log(mut self, log: bool) -> Axis {
        self.log = log;
        self
    }
    pub fn range(mut self, lo: f64, hi: f64) -> Axis {
        self.range = Some((lo, hi));
        self
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    Line,
    Dashed,
    Points,
    LinePoints,
    /// A closed outline, lightly filled.
    Polygon,
}

/// Points in data coordinates; a NaN point breaks the line.
#[derive(Clone, Debug)]
pub struct Series {
    pub name: Option<String>,
    pub points: Vec<(f64, f64)>,
    pub mark: Mark,
    pub color: usize,
}

/// A shaded rectangle in data coordinates.
#[derive(Clone, Debug)]
pub struct Band {
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub color: usize,
}

#[derive(Clone, Debug)]
pub struct Label {
    pub at: (f64, f64),
    pub text: String,
    pub color: usize,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Legend {
    #[default]
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
    None,
}

#[derive(Clone, Debug, Default)]
pub struct Chart {
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    pub series: Vec<Series>,
    pub bands: Vec<Band>,
    pub labels: Vec<Label>,
    pub legend: Legend,
}

#[derive(Clone, Debug)]
pub struct Figure {
    pub title: String,
    /// Pixels (SVG user units).
    pub size: (u32, u32),
    /// Rows and columns of panels, filled row by row.
    pub grid: (usize, usize),
    pub charts: Vec<Chart>,
    /// One line under the panels (parameters, sources).
    pub note: String,
}

fn data_range(vals: impl Iterator<Item = f64>, log: bool) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    (lo <= hi).then_some((lo, hi))
}

fn axis_range(axis: &Axis, vals: Vec<f64>) -> (f64, f64) {
    if let Some(r) = axis.range {
        return r;
    }
    let (lo, hi) = data_range(vals.into_iter(), axis.log).unwrap_or(if axis.log {
        (1.0, 10.0)
    } else {
        (0.0, 1.0)
    });
    if axis.log {
        let (lo, hi) = if hi / lo < 1.0001 {
            (lo / 2.0, hi * 2.0)
        } else {
            (lo, hi)
        };
        (lo / 1.1, hi * 1.1)
    } else {
        let span = hi - lo;
        let pad = if span > 0.0 {
            0.05 * span
        } else {
            0.5 * lo.abs().max(1.0)
        };
        (lo - pad, hi + pad)
    }
}

#[doc(hidden)] // public for the unit tests in tests/it
pub fn segments(points: &[(f64, f64)]) -> Vec<Vec<(f64, f64)>> {
    let mut out = vec![Vec::new()];
    for p in points {
        if p.0.is_finite() && p.1.is_finite() {
            out.last_mut().expect("one segment").push(*p);
        } else if !out.last().expect("one segment").is_empty() {
            out.push(Vec::new());
        }
    }
    out.retain(|s| !s.is_empty());
    out
}

/// A tick at `v` on a linear axis spanning `span`: 0 where it is zero but for
/// the rounding of the tick arithmetic (`-2.78e-17` on an axis of 0.3).
#[doc(hidden)] // public for the unit tests in tests/it
pub fn snap(v: f64, span: f64) -> f64 {
    if v.abs() < 1e-9 * span.abs() { 0.0 } else { v }
}

#[doc(hidden)] // public for the unit tests in tests/it
pub fn tick_text(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        // Three significant figures, trailing zeros dropped: 1.2e6, 2e-4.
        let t = format!("{v:.2e}");
        return match t.split_once('e') {
            Some((m, e)) => {
                let m = if m.contains('.') {
                    m.trim_end_matches('0').trim_end_matches('.')
                } else {
                    m
                };
                format!("{m}e{e}")
            }
            None => t,
        };
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

fn draw_err<E: std::fmt::Display>(e: E) -> Error {
    Error::new(format!("drawing a figure failed: {e}"))
}

macro_rules! draw_chart {
    ($area:expr, $c:expr, $xr:expr, $yr:expr, $xs:expr, $ys:expr) => {{
        let c: &Chart = $c;
        let mut chart = ChartBuilder::on($area)
            .caption(&c.title, (FONT, 17))
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d($xr, $yr)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc(c.x.label.as_str())
            .y_desc(c.y.label.as_str())
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14))
            .x_label_formatter(&|v| tick_text(snap(*v, $xs)))
            .y_label_formatter(&|v| tick_text(snap(*v, $ys)))
            .light_line_style(RGBColor(235, 235, 235))
            .bold_line_style(RGBColor(210, 210, 210))
            .draw()
            .map_err(draw_err)?;
        for b in &c.bands {
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(b.x.0, b.y.0), (b.x.1, b.y.1)],
                    color(b.color).mix(0.18).filled(),
                )))
                .map_err(draw_err)?;
        }
        let mut any_legend = false;
        for s in &c.series {
            let col = color(s.color);
            let segs = segments(&s.points);
            let anno = match s.mark {
                Mark::Line | Mark::LinePoints => chart
                    .draw_series(
                        segs.iter()
                            .map(|seg| PathElement::new(seg.clone(), col.stroke_width(2))),
                    )
                    .map_err(draw_err)?,
                Mark::Dashed => {
                    let mut last = None;
                    for seg in &segs {
                        last = Some(
                            chart
                                .draw_series(DashedLineSeries::new(
                                    seg.clone(),
                                    6,
                                    4,
                                    col.stroke_width(2),
                                ))
                                .map_err(draw_err)?,
                        );
                    }
                    match last {
                        Some(a) => a,
                        None => chart
                            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
                            .map_err(draw_err)?,
                    }
                }
                Mark::Points => chart
                    .draw_series(
                        segs.iter()
                            .flatten()
                            .map(|p| Circle::new(*p, 3, col.filled())),
                    )
                    .map_err(draw_err)?,
                Mark::Polygon => {
                    for seg in &segs {
                        chart
                            .draw_series(std::iter::once(Polygon::new(
                                seg.clone(),
                                col.mix(0.15).filled(),
                            )))
                            .map_err(draw_err)?;
                    }
                    chart
                        .draw_series(segs.iter().map(|seg| {
                            let mut closed = seg.clone();
                            closed.push(seg[0]);
                            PathElement::new(closed, col.stroke_width(2))
                        }))
                        .map_err(draw_err)?
                }
            };
            if let Some(name) = &s.name {
                any_legend = true;
                let mark = s.mark;
                anno.label(name.as_str()).legend(move |(x, y)| {
                    let style = col.stroke_width(2);
                    match mark {
                        Mark::Points => {
                            EmptyElement::at((x, y))
                                + Circle::new((10, 0), 3, col.filled())
                                + PathElement::new(vec![], style)
                        }
                        _ => {
                            EmptyElement::at((x, y))
                                + Circle::new((10, 0), 0, col.filled())
                                + PathElement::new(vec![(0, 0), (20, 0)], style)
                        }
                    }
                });
            }
            if s.mark == Mark::LinePoints {
                chart
                    .draw_series(
                        segs.iter()
                            .flatten()
                            .map(|p| Circle::new(*p, 2, col.filled())),
                    )
                    .map_err(draw_err)?;
            }
        }
        for l in &c.labels {
            chart
                .draw_series(std::iter::once(Text::new(
                    l.text.clone(),
                    l.at,
                    (FONT, 12).into_font().color(&color(l.color)),
                )))
                .map_err(draw_err)?;
        }
        let pos = match c.legend {
            Legend::UpperRight => Some(SeriesLabelPosition::UpperRight),
            Legend::UpperLeft => Some(SeriesLabelPosition::UpperLeft),
            Legend::LowerRight => Some(SeriesLabelPosition::LowerRight),
            Legend::LowerLeft => Some(SeriesLabelPosition::LowerLeft),
            Legend::None => None,
        };
        if let (true, Some(pos)) = (any_legend, pos) {
            chart
                .configure_series_labels()
                .position(pos)
                .label_font((FONT, 13))
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(150, 150, 150))
                .draw()
                .map_err(draw_err)?;
        }
        Ok::<(), Error>(())
    }};
}

fn draw_one<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, c: &Chart) -> Result<(), Error>
where
    DB::ErrorType: 'static,
{
    let xs: Vec<f64> = c
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .chain(c.labels.iter().map(|l| l.at.0))
        .collect();
    let ys: Vec<f64> = c
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .collect();
    let (x0, x1) = axis_range(&c.x, xs);
    let (y0, y1) = axis_range(&c.y, ys);
    // plotters does not clip to the plotting area: points outside it break lines,
    // bands are cut to it and labels outside it are left out.
    let inside = |p: &(f64, f64)| (x0..=x1).contains(&p.0) && (y0..=y1).contains(&p.1);
    let mut clipped = c.clone();
    for s in &mut clipped.series {
        for p in &mut s.points {
            if !inside(p) {
                *p = (f64::NAN, f64::NAN);
            }
        }
    }
    clipped.bands.retain_mut(|b| {
        b.x = (b.x.0.max(x0), b.x.1.min(x1));
        b.y = (b.y.0.max(y0), b.y.1.min(y1));
        b.x.0 < b.x.1 && b.y.0 < b.y.1
    });
    clipped.labels.retain(|l| inside(&l.at));
    let c = &clipped;
    match (c.x.log, c.y.log) {
        (false, false) => draw_chart!(area, c, x0..x1, y0..y1, x1 - x0, y1 - y0),
        (true, false) => draw_chart!(area, c, (x0..x1).log_scale(), y0..y1, 0.0, y1 - y0),
        (false, true) => draw_chart!(area, c, x0..x1, (y0..y1).log_scale(), x1 - x0, 0.0),
        (true, true) => draw_chart!(
            area,
            c,
            (x0..x1).log_scale(),
            (y0..y1).log_scale(),
            0.0,
            0.0
        ),
    }
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, f: &Figure) -> Result<(), Error>
where
    DB::ErrorType: 'static,
{
    root.fill(&WHITE).map_err(draw_err)?;
    let (w, h) = f.size;
    let title_h = if f.title.is_empty() { 0 } else { 34 };
    let note_h = if f.note.is_empty() { 0 } else { 26 };
    let (top, rest) = root.split_vertically(title_h);
    // A long title or note shrinks to fit the width (about 0.55 em per character).
    let fit = |text: &str, size: f64| {
        let n = text.chars().count().max(1) as f64;
        size.min((w as f64 - 24.0) / (0.56 * n)).max(8.0)
    };
    if title_h > 0 {
        top.draw(&Text::new(
            f.title.clone(),
            (12, 8),
            (FONT, fit(&f.title, 19.0)).into_font().color(&BLACK),
        ))
        .map_err(draw_err)?;
    }
    let (body, bottom) = rest.split_vertically(h.saturating_sub(title_h + note_h));
    if note_h > 0 {
        bottom
            .draw(&Text::new(
                f.note.clone(),
                (12, 4),
                (FONT, fit(&f.note, 12.0))
                    .into_font()
                    .color(&RGBColor(80, 80, 80)),
            ))
            .map_err(draw_err)?;
    }
    let panels = body.split_evenly((f.grid.0.max(1), f.grid.1.max(1)));
    for (area, c) in panels.iter().zip(&f.charts) {
        draw_one(area, c)?;
    }
    root.present().map_err(draw_err)?;
    Ok(())
}

/// The figure as an SVG document.
pub fn svg(f: &Figure) -> Result<String, Error> {
    register_font();
    let mut s = String::new();
    draw(
        SVGBackend::with_string(&mut s, f.size).into_drawing_area(),
        f,
    )?;
    Ok(s)
}

/// The figure as a PNG image (8-bit RGB).
pub fn png(f: &Figure) -> Result<Vec<u8>, Error> {
    register_font();
    let (w, h) = f.size;
    let mut buf = vec![255u8; w as usize * h as usize * 3];
    draw(
        BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area(),
        f,
    )?;
    let mut out = Vec::new();
    {
        let mut enc = ::png::Encoder::new(&mut out, w, h);
        enc.set_color(::png::ColorType::Rgb);
        enc.set_depth(::png::BitDepth::Eight);
        let mut wr = enc.write_header().map_err(draw_err)?;
        wr.write_image_data(&buf).map_err(draw_err)?;
        wr.finish().map_err(draw_err)?;
    }
    Ok(out)
}

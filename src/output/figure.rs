//! Figures of stability studies in the report's conventions (speed in mph,
//! frequency in Hz, stiffnesses as ratios to nominal where given so), and their
//! data as tables: root loci, stability boundaries, frequency and damping against
//! speed, mode shapes. This module knows no particular model: bodies in mode-shape
//! pictures and how they move come from the generated kinematics
//! (`Model::body_motion`), and it draws with `plot`.

use crate::model::Model;
use crate::model::params::Values;
use crate::numeric::analysis::{Direction, Mode, ModeKind, Stability};
use crate::numeric::sweep::{BoundaryCurve, Locus};
use crate::output::chart::{Axis, Band, Chart, Figure, Label, Legend, Mark, Series};
use crate::output::table::{Cell, Column, Table};
use crate::speed::fps_to_mph;

/// One curve of a locus figure: its legend text and the tracked locus.
#[derive(Clone, Debug)]
pub struct LocusCurve {
    pub name: String,
    pub locus: Locus,
}

/// How a locus's steps are labelled on the figure and in the CSV.
#[derive(Clone, Debug)]
pub struct StepAxis {
    /// Column name in the CSV, e.g. `speed_mph` or `k_ax/k_ax0`.
    pub column: String,
    /// Converts a step's value for labels and the CSV (ft/s → mph for speeds).
    pub convert: fn(f64) -> f64,
    /// Unit text after a label's number (`mph`, or empty).
    pub unit: String,
}

fn fmt_num(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-4..1e5).contains(&a) {
        format!("{v:.2e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}

/// Root locus: Im s (rad/s) against Re s (1/s), oscillatory modes only, each branch
/// labelled with the sweep value at its ends; branches whose whole path lies beyond
/// `max_hz` are left out of the picture (not the CSV).
pub fn locus_figure(
    title: &str,
    note: &str,
    curves: &[LocusCurve],
    axis: &StepAxis,
    max_hz: Option<f64>,
) -> Figure {
    let mut series = Vec::new();
    let mut labels = Vec::new();
    let many = curves.len() > 1;
    let mut colour_index = 0;
    for (ci, c) in curves.iter().enumerate() {
        let mut named = false;
        for b in &c.locus.branches {
            let pts: Vec<(f64, f64, f64)> = b
                .steps()
                .map(|(k, i)| {
                    let m = &c.locus.modes[k][i];
                    if m.kind == ModeKind::Oscillatory {
                        (m.re, m.im, c.locus.steps[k])
                    } else {
                        (f64::NAN, f64::NAN, c.locus.steps[k])
                    }
                })
                .collect();
            let osc: Vec<&(f64, f64, f64)> = pts.iter().filter(|p| p.0.is_finite()).collect();
            if osc.len() < 2 {
                continue;
            }
            if let Some(mx) = max_hz
                && osc.iter().all(|p| p.1 / (2.0 * std::f64::consts::PI) > mx)
            {
                continue;
            }
            let colour = if many { ci } else { colour_index };
            colour_index += 1;
            let name = if many {
                (!named).then(|| c.name.clone())
            } else {
                let p = osc[0];
                let at = if axis.unit.is_empty() {
                    format!("{} = {}", axis.column, fmt_num((axis.convert)(p.2)))
                } else {
                    format!("{} {}", fmt_num((axis.convert)(p.2)), axis.unit)
                };
                Some(format!(
                    "mode with {:.2} Hz at {at}",
                    p.1 / (2.0 * std::f64::consts::PI)
                ))
            };
            named = true;
            series.push(Series {
                name,
                points: pts.iter().map(|p| (p.0, p.1)).collect(),
                mark: Mark::LinePoints,
                color: colour,
            });
            for p in [osc[0], osc[osc.len() - 1]] {
                labels.push(Label {
                    at: (p.0, p.1),
                    text: format!("{} {}", fmt_num((axis.convert)(p.2)), axis.unit)
                        .trim()
                        .to_string(),
                    color: colour,
                });
            }
        }
    }
    // A second panel near the imaginary axis, where stability changes: Re s from a
    // tenth of the widest real part to the right of the axis.
    let pts: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().copied())
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    let span = pts.iter().map(|p| p.0.abs()).fold(0.0, f64::max).max(1e-9);
    let right = pts.iter().map(|p| p.0).fold(0.0, f64::max);
    let zx0 = -0.1 * span;
    let zx1 = right + 0.08 * (right - zx0);
    let near: Vec<f64> = pts
        .iter()
        .filter(|p| (zx0..=zx1).contains(&p.0))
        .map(|p| p.1)
        .collect();
    let (zy0, zy1) = near
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &y| {
            (a.0.min(y), a.1.max(y))
        });
    let full = Chart {
        title: "all oscillatory modes".into(),
        x: Axis::new("real part of eigenvalue, Re s (1/s)"),
        y: Axis::new("imaginary part, Im s (rad/s)"),
        series: series.clone(),
        bands: vec![],
        labels: labels.clone(),
        legend: Legend::UpperLeft,
    };
    let mut charts = vec![full];
    if zy0 < zy1 {
        let pad = 0.05 * (zy1 - zy0);
        charts.push(Chart {
            title: "near the imaginary axis (Re s > 0: unstable)".into(),
            x: Axis::new("real part of eigenvalue, Re s (1/s)").range(zx0, zx1),
            y: Axis::new("imaginary part, Im s (rad/s)").range((zy0 - pad).max(0.0), zy1 + pad),
            series: {
                let mut s = series;
                s.push(Series {
                    name: None,
                    points: vec![(0.0, (zy0 - pad).max(0.0)), (0.0, zy1 + pad)],
                    mark: Mark::Dashed,
                    color: 7,
                });
                s
            },
            bands: vec![],
            labels,
            legend: Legend::None,
        });
    }
    Figure {
        title: title.into(),
        size: (1000, 560 * charts.len() as u32),
        grid: (charts.len(), 1),
        charts,
        note: note.into(),
    }
}

/// The locus as a table: one row per tracked point.
pub fn locus_table(curves: &[LocusCurve], axis: &StepAxis) -> Table {
    let step_unit = (!axis.unit.is_empty()).then_some(axis.unit.as_str());
    let mut t = Table::new(vec![
        Column::plain("curve"),
        Column::plain("branch"),
        Column::new(axis.column.clone(), step_unit),
        Column::new("re_per_s", Some("1/s")),
        Column::new("im_rad_per_s", Some("rad/s")),
        Column::new("frequency_hz", Some("Hz")),
        Column::plain("damping_ratio"),
        Column::plain("kind"),
        Column::plain("reference"),
        Column::plain("shape"),
    ]);
    for c in curves {
        for (bi, b) in c.locus.branches.iter().enumerate() {
            for (k, i) in b.steps() {
                let m = &c.locus.modes[k][i];
                t.push(vec![
                    c.name.as_str().into(),
                    bi.into(),
                    (axis.convert)(c.locus.steps[k]).into(),
                    m.re.into(),
                    m.im.into(),
                    m.frequency_hz.into(),
                    m.damping_ratio.into(),
                    kind_text(m.kind).into(),
                    m.reference().into(),
                    shape_text(m).into(),
                ]);
            }
        }
    }
    t
}

fn kind_text(k: ModeKind) -> &'static str {
    match k {
        ModeKind::Oscillatory => "oscillatory",
        ModeKind::Real => "real",
        ModeKind::Zero => "zero",
    }
}

fn shape_text(m: &Mode) -> String {
    m.shape()
        .iter()
        .map(|s| format!("{} {:.4}@{:.1}", s.coordinate, s.amplitude, s.phase_deg))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Unstable speed intervals (mph) from a stability result: where the count of
/// unstable eigenvalues is positive.
pub fn unstable_intervals(st: &Stability) -> Vec<(f64, f64)> {
    let mut level = st.unstable_at_lo as i64;
    let mut start = (level > 0).then_some(st.lo_fps);
    let mut out = Vec::new();
    for c in &st.crossings {
        let d = if c.frequency_hz > 0.0 { 2 } else { 1 };
        level += if c.direction == Direction::Unstable {
            d
        } else {
            -d
        };
        match (start, level > 0) {
            (None, true) => start = Some(c.speed_fps),
            (Some(s), false) => {
                out.push((fps_to_mph(s), fps_to_mph(c.speed_fps)));
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start {
        out.push((fps_to_mph(s), fps_to_mph(st.hi_fps)));
    }
    out
}

/// Stability boundary: every crossing speed (mph) against the parameter, unstable
/// regions shaded, one colour per family value; `extra` series (reference lines)
/// drawn on top.
pub fn boundary_figure(
    title: &str,
    note: &str,
    x_label: &str,
    log: bool,
    curves: &[(String, BoundaryCurve)],
    extra: Vec<Series>,
) -> Figure {
    let mut series = Vec::new();
    let mut bands = Vec::new();
    let mut hi_mph: f64 = 0.0;
    for (ci, (name, c)) in curves.iter().enumerate() {
        let xs: Vec<f64> = c.points.iter().map(|p| p.0).collect();
        let edges = |i: usize| -> (f64, f64) {
            let mid = |a: f64, b: f64| if log { (a * b).sqrt() } else { 0.5 * (a + b) };
            let l = if i > 0 { mid(xs[i - 1], xs[i]) } else { xs[i] };
            let r = if i + 1 < xs.len() {
                mid(xs[i], xs[i + 1])
            } else {
                xs[i]
            };
            (l, r)
        };
        for (i, (_, _, st)) in c.points.iter().enumerate() {
            hi_mph = hi_mph.max(fps_to_mph(st.hi_fps));
            for (a, b) in unstable_intervals(st) {
                bands.push(Band {
                    x: edges(i),
                    y: (a, b),
                    color: ci,
                });
            }
        }
        // Crossing k at consecutive points joins into a line where both points have
        // the same sequence of directions; else the line breaks.
        let most = c
            .points
            .iter()
            .map(|p| p.2.crossings.len())
            .max()
            .unwrap_or(0);
        let mut named = false;
        for k in 0..most {
            let mut pts = Vec::new();
            let mut prev_dirs: Option<Vec<Direction>> = None;
            for (x, _, st) in &c.points {
                let dirs: Vec<Direction> = st.crossings.iter().map(|c| c.direction).collect();
                if prev_dirs.as_ref().is_some_and(|p| *p != dirs) {
                    pts.push((f64::NAN, f64::NAN));
                }
                match st.crossings.get(k) {
                    Some(cr) => pts.push((*x, fps_to_mph(cr.speed_fps))),
                    None => pts.push((f64::NAN, f64::NAN)),
                }
                prev_dirs = Some(dirs);
            }
            series.push(Series {
                name: (!named).then(|| name.clone()),
                points: pts,
                mark: Mark::LinePoints,
                color: ci,
            });
            named = true;
        }
    }
    series.extend(extra);
    Figure {
        title: title.into(),
        size: (1000, 680),
        grid: (1, 1),
        charts: vec![Chart {
            title: String::new(),
            x: Axis::new(x_label).log(log),
            y: Axis::new("crossing speed, V (mph)").range(0.0, hi_mph.max(1.0)),
            series,
            bands,
            labels: vec![],
            legend: Legend::UpperLeft,
        }],
        note: note.into(),
    }
}

/// The boundary as a table: one row per crossing; a point without crossings has
/// one row with empty crossing fields; `unstable_at_lower_end` says whether the
/// range starts unstable. `x_column` names the axis as given (a ratio, or the value
/// in `unit`); `value_<unit>` holds the parameter's value in its unit.
pub fn boundary_table(x_column: &str, unit: &str, curves: &[(String, BoundaryCurve)]) -> Table {
    let mut t = Table::new(vec![
        Column::plain("curve"),
        Column::plain(x_column),
        Column::new(
            format!("value_{}", unit.replace(['*', '/', '^'], "_")),
            Some(unit),
        ),
        Column::plain("unstable_at_lower_end"),
        Column::new("speed_mph", Some("mph")),
        Column::new("speed_fps", Some("ft/s")),
        Column::plain("direction"),
        Column::new("frequency_hz", Some("Hz")),
    ]);
    for (name, c) in curves {
        for (x, abs, st) in &c.points {
            let head = |t: &mut Table, rest: [Cell; 4]| {
                let mut row: Vec<Cell> = vec![
                    name.as_str().into(),
                    (*x).into(),
                    (*abs).into(),
                    (st.unstable_at_lo > 0).into(),
                ];
                row.extend(rest);
                t.push(row);
            };
            if st.crossings.is_empty() {
                head(&mut t, [Cell::Empty, Cell::Empty, Cell::Empty, Cell::Empty]);
            }
            for cr in &st.crossings {
                head(
                    &mut t,
                    [
                        fps_to_mph(cr.speed_fps).into(),
                        cr.speed_fps.into(),
                        cr.direction.as_str().into(),
                        cr.frequency_hz.into(),
                    ],
                );
            }
        }
    }
    t
}

/// Frequency and damping ratio of the least-damped mode against speed, one curve per set.
pub fn speed_sweep_figure(
    title: &str,
    note: &str,
    names: &[String],
    speeds_fps: &[f64],
    modes: &[Vec<Option<Mode>>],
) -> Figure {
    let mph: Vec<f64> = speeds_fps.iter().map(|v| fps_to_mph(*v)).collect();
    let curve = |f: &dyn Fn(&Mode) -> Option<f64>| -> Vec<Series> {
        names
            .iter()
            .zip(modes)
            .enumerate()
            .map(|(i, (n, ms))| Series {
                name: Some(n.clone()),
                points: mph
                    .iter()
                    .zip(ms)
                    .map(|(v, m)| (*v, m.as_ref().and_then(f).unwrap_or(f64::NAN)))
                    .collect(),
                mark: Mark::Line,
                color: i,
            })
            .collect()
    };
    let mut zeta = curve(&|m| m.damping_ratio);
    zeta.push(Series {
        name: None,
        points: vec![
            (mph[0], 0.0),
            (*mph.last().expect("at least one speed"), 0.0),
        ],
        mark: Mark::Dashed,
        color: 7,
    });
    Figure {
        title: title.into(),
        size: (1000, 900),
        grid: (2, 1),
        charts: vec![
            Chart {
                title: "frequency of the least-damped mode".into(),
                x: Axis::new("speed, V (mph)"),
                y: Axis::new("frequency, f (Hz)"),
                series: curve(&|m| m.frequency_hz),
                bands: vec![],
                labels: vec![],
                legend: Legend::UpperLeft,
            },
            Chart {
                title: "damping ratio of the least-damped mode (negative: unstable)".into(),
                x: Axis::new("speed, V (mph)"),
                y: Axis::new("damping ratio, ζ"),
                series: zeta,
                bands: vec![],
                labels: vec![],
                legend: Legend::UpperRight,
            },
        ],
        note: note.into(),
    }
}

/// The least-damped mode against speed as a table, one row per curve and speed
/// (empty where no mode oscillates).
pub fn speed_sweep_table(
    names: &[String],
    speeds_fps: &[f64],
    modes: &[Vec<Option<Mode>>],
) -> Table {
    let mut t = Table::new(vec![
        Column::plain("curve"),
        Column::new("speed_mph", Some("mph")),
        Column::new("speed_fps", Some("ft/s")),
        Column::new("frequency_hz", Some("Hz")),
        Column::plain("damping_ratio"),
        Column::new("re_per_s", Some("1/s")),
        Column::new("im_rad_per_s", Some("rad/s")),
    ]);
    for (n, ms) in names.iter().zip(modes) {
        for (v, m) in speeds_fps.iter().zip(ms) {
            let mut row: Vec<Cell> = vec![n.as_str().into(), fps_to_mph(*v).into(), (*v).into()];
            row.extend(match m {
                Some(m) => [
                    m.frequency_hz.unwrap_or(f64::NAN).into(),
                    m.damping_ratio.unwrap_or(f64::NAN).into(),
                    m.re.into(),
                    m.im.into(),
                ],
                None => [Cell::Empty, Cell::Empty, Cell::Empty, Cell::Empty],
            });
            t.push(row);
        }
    }
    t
}

struct Body {
    name: String,
    lateral: Option<(f64, f64)>,
    yaw: Option<(f64, f64)>,
    roll: Option<(f64, f64)>,
}

/// Each body with mass and its motion in the mode, from the model's
/// kinematics (`Model::body_motion`): absolute lateral displacement, yaw and roll at
/// its origin as phasors (amplitude, phase), None where it does not move so.
fn bodies(model: &Model, values: &Values, mode: &Mode) -> Vec<Body> {
    let x = mode.relative();
    let nb = model.bodies.len();
    let mut z = vec![[(0.0f64, 0.0f64); 6]; nb];
    let mut moves = vec![[false; 6]; nb];
    model.body_motion(&values.values, &mut |b, c, q, coef| {
        z[b][c].0 += coef * x[q].0;
        z[b][c].1 += coef * x[q].1;
        moves[b][c] = true;
    });
    model
        .bodies
        .iter()
        .enumerate()
        .map(|(b, name)| {
            let phasor = |c: usize| {
                moves[b][c].then(|| {
                    let (re, im) = z[b][c];
                    (re.hypot(im), im.atan2(re))
                })
            };
            Body {
                name: name.replace('_', " "),
                lateral: phasor(0),
                yaw: phasor(4),
                roll: phasor(5),
            }
        })
        .collect()
}

/// Moves labels down, in order, until none is within `dy` (vertically) of an
/// earlier one that is within `dx` horizontally, so that close phasor tips keep
/// legible labels.
#[doc(hidden)] // public for the unit tests in tests/it
pub fn separate_labels(labels: &mut [Label], dy: f64, dx: f64) {
    for i in 1..labels.len() {
        for _ in 0..labels.len() {
            let (x, y) = labels[i].at;
            let clash = labels[..i]
                .iter()
                .any(|l| (l.at.0 - x).abs() < dx && (l.at.1 - y).abs() < dy);
            if !clash {
                break;
            }
            labels[i].at.1 -= dy;
        }
    }
}

/// A box of half sizes `half` (in x units; its height in y units) centred at `c`,
/// turned by `th` radians as seen on a plot whose y unit is `aspect` times its x unit
/// per pixel.
fn rotated_box(c: (f64, f64), half: (f64, f64), th: f64, aspect: f64) -> Vec<(f64, f64)> {
    let (hw, hh) = half;
    [(-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh)]
        .iter()
        .map(|&(dx, dy)| {
            let dy_px = dy / aspect;
            let rx = dx * th.cos() - dy_px * th.sin();
            let ry = dx * th.sin() + dy_px * th.cos();
            (c.0 + rx, c.1 + ry * aspect)
        })
        .collect()
}

/// The instantaneous value Re(A e^{i(φ + ωt)}) of a phasor at phase `wt`.
fn at(z: Option<(f64, f64)>, wt: f64) -> f64 {
    z.map(|(a, p)| a * (p + wt).cos()).unwrap_or(0.0)
}

/// Mode shape pictures: per-coordinate phasors (displacements and angles, each
/// relative to the largest of its unit) and plan and rear views of the bodies at
/// quarter-cycle steps. Each body with mass (in the model file's order) is a box
/// moved by its absolute lateral displacement and turned by its absolute yaw (plan)
/// or roll (rear), from the model's kinematics; motions are exaggerated to a
/// common scale.
pub fn mode_figure(title: &str, note: &str, model: &Model, values: &Values, mode: &Mode) -> Figure {
    let mut charts = Vec::new();
    for (unit, what) in [("ft", "displacements (ft)"), ("rad", "angles (rad)")] {
        let idx: Vec<usize> = (0..model.n())
            .filter(|&i| model.coordinates[i].unit == unit)
            .collect();
        let shape = mode.shape();
        let rel = mode.relative();
        let big = idx
            .iter()
            .map(|&i| shape[i].amplitude)
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE);
        let mut series = Vec::new();
        let mut labels = Vec::new();
        let mut small = Vec::new();
        for (k, &i) in idx.iter().enumerate() {
            let s = &shape[i];
            let a = s.amplitude / big;
            let tip = (rel[i].0 / big, rel[i].1 / big);
            series.push(Series {
                name: None,
                points: vec![(0.0, 0.0), tip],
                mark: Mark::LinePoints,
                color: k,
            });
            if a >= 0.08 {
                labels.push(Label {
                    at: (tip.0, tip.1),
                    text: format!("{} {:.2}∠{:+.0}°", s.coordinate, a, s.phase_deg),
                    color: k,
                });
            } else {
                small.push(format!("{} {:.3}∠{:+.0}°", s.coordinate, a, s.phase_deg));
            }
        }
        separate_labels(&mut labels, 0.09, 0.6);
        for (j, t) in small.chunks(3).enumerate() {
            labels.push(Label {
                at: (-1.25, -1.0 - 0.1 * j as f64),
                text: format!("small: {}", t.join(", ")),
                color: 6,
            });
        }
        charts.push(Chart {
            title: format!("phasors: {what}, relative to the largest"),
            x: Axis::new(format!("in phase with {}", mode.reference())).range(-1.3, 1.3),
            y: Axis::new("quadrature (leading)").range(-1.3, 1.3),
            series,
            bands: vec![],
            labels,
            legend: Legend::None,
        });
    }
    let bs = bodies(model, values, mode);
    let big = |f: &dyn Fn(&Body) -> Option<(f64, f64)>| {
        bs.iter()
            .filter_map(|b| f(b).map(|z| z.0))
            .fold(0.0, f64::max)
            .max(f64::MIN_POSITIVE)
    };
    let (lat_max, yaw_max, roll_max) = (big(&|b| b.lateral), big(&|b| b.yaw), big(&|b| b.roll));
    let steps: [f64; 4] = [0.0, 90.0, 180.0, 270.0];
    let mut plan = Vec::new();
    let mut plan_labels = Vec::new();
    let mut rear = Vec::new();
    let mut rear_labels = Vec::new();
    let plan_bodies: Vec<&Body> = bs
        .iter()
        .filter(|b| b.lateral.is_some() || b.yaw.is_some())
        .collect();
    let roll_bodies: Vec<&Body> = bs.iter().filter(|b| b.roll.is_some()).collect();
    // Boxes turn in pixel space, so that a turned box keeps its shape: the panels'
    // plotting areas are about 672 × 497 pixels (see the figure's size below).
    let (plot_w, plot_h) = (672.0, 497.0);
    let (y_lo, y_hi) = (-5.3, 1.2);
    let n_plan = plan_bodies.len().max(1) as f64;
    let n_roll = roll_bodies.len() as f64 * 1.2;
    let plan_aspect = ((y_hi - y_lo) / plot_h) / ((n_plan + 1.0) / plot_w);
    let rear_aspect = ((y_hi - y_lo) / plot_h) / ((n_roll + 1.0) / plot_w);
    for (row, deg) in steps.iter().enumerate() {
        let wt = deg.to_radians();
        let y0 = -(row as f64) * 1.5;
        plan_labels.push(Label {
            at: (-0.9, y0 + 0.55),
            text: format!("ωt = {deg:.0}°"),
            color: 6,
        });
        rear_labels.push(Label {
            at: (-0.9, y0 + 0.55),
            text: format!("ωt = {deg:.0}°"),
            color: 6,
        });
        for (j, b) in plan_bodies.iter().enumerate() {
            let cx = j as f64;
            let cy = y0 + 0.4 * at(b.lateral, wt) / lat_max;
            let th = 0.35 * at(b.yaw, wt) / yaw_max;
            let (hw, hh) = (0.38, 0.18);
            let pts = rotated_box((cx, cy), (hw, hh), th, plan_aspect);
            plan.push(Series {
                name: None,
                points: pts,
                mark: Mark::Polygon,
                color: j,
            });
            plan.push(Series {
                name: None,
                points: vec![(cx - 0.45, y0), (cx + 0.45, y0)],
                mark: Mark::Dashed,
                color: 7,
            });
            if row == 0 {
                // Staggered, so that neighbours' names do not overlap.
                plan_labels.push(Label {
                    at: (cx - 0.4, if j % 2 == 0 { 0.98 } else { 0.74 }),
                    text: b.name.clone(),
                    color: j,
                });
            }
        }
        for (j, b) in roll_bodies.iter().enumerate() {
            let cx = j as f64 * 1.2;
            let cy = y0;
            let dx0 = 0.3 * at(b.lateral, wt) / lat_max;
            let th = 0.35 * at(b.roll, wt) / roll_max;
            let (hw, hh) = (0.45, 0.2);
            let pts = rotated_box((cx + dx0, cy), (hw, hh), th, rear_aspect);
            rear.push(Series {
                name: None,
                points: pts,
                mark: Mark::Polygon,
                color: j,
            });
            if row == 0 {
                rear_labels.push(Label {
                    at: (cx - 0.4, if j % 2 == 0 { 0.98 } else { 0.74 }),
                    text: b.name.clone(),
                    color: j,
                });
            }
        }
    }
    charts.push(Chart {
        title: "plan view, quarter-cycle steps (lateral up, exaggerated)".into(),
        x: Axis::new("bodies in the model file's order").range(-1.0, n_plan),
        y: Axis::new("quarter-cycle steps").range(y_lo, y_hi),
        series: plan,
        bands: vec![],
        labels: plan_labels,
        legend: Legend::None,
    });
    if !roll_bodies.is_empty() {
        charts.push(Chart {
            title: "rear view: bodies with roll, quarter-cycle steps".into(),
            x: Axis::new("bodies that roll").range(-1.0, n_roll),
            y: Axis::new("quarter-cycle steps").range(y_lo, y_hi),
            series: rear,
            bands: vec![],
            labels: rear_labels,
            legend: Legend::None,
        });
    }
    let n = charts.len();
    Figure {
        title: title.into(),
        size: (760 * 2, 620 * n.div_ceil(2) as u32),
        grid: (n.div_ceil(2), 2),
        charts,
        note: note.into(),
    }
}

/// The mode as a table: each coordinate's amplitude and phase, and its value at
/// the quarter-cycle steps.
pub fn mode_table(model: &Model, mode: &Mode) -> Table {
    let mut t = Table::new(vec![
        Column::plain("coordinate"),
        Column::plain("unit"),
        Column::plain("amplitude"),
        Column::new("phase_deg", Some("deg")),
        Column::plain("at_0deg"),
        Column::plain("at_90deg"),
        Column::plain("at_180deg"),
        Column::plain("at_270deg"),
        Column::plain("description"),
    ]);
    for ((c, s), z) in model
        .coordinates
        .iter()
        .zip(mode.shape())
        .zip(mode.relative())
    {
        // Re(z e^{iωt}) at the quarter-cycle steps.
        let at = |wt: f64| z.0 * wt.cos() - z.1 * wt.sin();
        t.push(vec![
            c.name.as_str().into(),
            c.unit.as_str().into(),
            s.amplitude.into(),
            s.phase_deg.into(),
            at(0.0).into(),
            at(std::f64::consts::FRAC_PI_2).into(),
            at(std::f64::consts::PI).into(),
            at(1.5 * std::f64::consts::PI).into(),
            c.description.as_str().into(),
        ]);
    }
    t
}

//! A simulated history as people and scripts read it: the JSON scripts rely
//! on, the CSV table, the text summary and the figure (coordinates against
//! time, and over the run's second half the phase plane of the first lateral
//! coordinate against the first angle after it: the leading wheelset's lateral
//! and yaw in the models whose coordinates begin with a wheelset's).

use serde_json::{Map, Value, json};

use super::History;
use crate::model::Model;
use crate::model::lateral::Lateral;
use crate::output::chart::{Axis, Chart, Figure, Legend, Mark, Series};
use crate::output::table::{Cell, Column, Table};
use crate::speed::fps_to_mph;

/// `{"time_s": [...], "coordinates": {"NAME": [...], ...}, "speed_mph": [...],
/// "lateral_to_rails": {"measure": "...", "ft": [...]}, "steps": {...}}` in
/// report units, `lateral_to_rails` the leading wheelset's lateral relative to
/// the rails (`crate::model::lateral`; null for a model without a wheel-rail
/// contact); keys in sorted order (deterministic bytes).
pub fn json(model: &Model, h: &History, lateral: Option<&Lateral>) -> Value {
    let mut coords = Map::new();
    for (i, c) in model.coordinates.iter().enumerate() {
        coords.insert(
            c.name.clone(),
            Value::from(h.q.iter().map(|q| q[i]).collect::<Vec<f64>>()),
        );
    }
    json!({
        "time_s": h.time,
        "coordinates": coords,
        "speed_mph": h.speed.iter().map(|v| fps_to_mph(*v)).collect::<Vec<f64>>(),
        "lateral_to_rails": lateral.map(|l| json!({
            "measure": l.name,
            "ft": h.q.iter().map(|q| l.at(q)).collect::<Vec<f64>>(),
        })),
        "steps": {
            "accepted": h.steps.accepted,
            "rejected": h.steps.rejected,
            "evaluations": h.steps.evaluations,
            "jacobians": h.steps.jacobians,
        },
    })
}

/// One row per sample: time, speed, every coordinate (report units).
pub fn table(model: &Model, h: &History) -> Table {
    let mut columns = vec![
        Column::new("time_s", Some("s")),
        Column::new("speed_mph", Some("mph")),
    ];
    columns.extend(
        model
            .coordinates
            .iter()
            .map(|c| Column::new(c.name.clone(), Some(&c.unit))),
    );
    let mut t = Table::new(columns);
    for ((time, v), q) in h.time.iter().zip(&h.speed).zip(&h.q) {
        let mut row: Vec<Cell> = vec![(*time).into(), fps_to_mph(*v).into()];
        row.extend(q.iter().map(|x| Cell::Num(*x)));
        t.push(row);
    }
    t
}

/// The largest |q_i| over the samples from `from` on.
fn peak(h: &History, i: usize, from: usize) -> f64 {
    h.q[from..].iter().fold(0.0f64, |m, q| m.max(q[i].abs()))
}

/// The first sample of the run's last second (or last tenth, if shorter).
fn tail_start(h: &History) -> usize {
    let end = h.time.last().copied().unwrap_or(0.0);
    let window = 1.0f64.min(0.1 * end);
    h.time.iter().position(|t| *t >= end - window).unwrap_or(0)
}

/// The text summary: the run, the integrator's work, for every coordinate its
/// largest excursion and its amplitude at the end, and the same of the leading
/// wheelset's lateral relative to the rails (`lateral`, when the model has a
/// wheel-rail contact; with its half peak-to-peak at the end, the amplitude
/// `limit-cycles` reports).
pub fn summary(
    model: &Model,
    set: &str,
    h: &History,
    what: &str,
    lateral: Option<&Lateral>,
) -> String {
    let end = h.time.last().copied().unwrap_or(0.0);
    let from = tail_start(h);
    let mut out = format!(
        "{} ({set}) {what}, {end} s: {} samples\n",
        model.name,
        h.time.len()
    );
    out.push_str(&format!(
        "RADAU5: {} steps accepted, {} rejected, {} evaluations, {} Jacobians\n",
        h.steps.accepted, h.steps.rejected, h.steps.evaluations, h.steps.jacobians
    ));
    let mut t = Table::new(vec![
        Column::plain("coordinate"),
        Column::plain("unit"),
        Column::plain("max |q|"),
        Column::plain(format!("max |q| over the last {:.3} s", end - h.time[from])),
        Column::plain("final"),
    ]);
    for (i, c) in model.coordinates.iter().enumerate() {
        t.push(vec![
            c.name.as_str().into(),
            c.unit.as_str().into(),
            format!("{:.4e}", peak(h, i, 0)).into(),
            format!("{:.4e}", peak(h, i, from)).into(),
            format!("{:.4e}", h.q.last().map_or(0.0, |q| q[i])).into(),
        ]);
    }
    out.push_str(&t.text());
    if let Some(l) = lateral {
        let y: Vec<f64> = h.q.iter().map(|q| l.at(q)).collect();
        let (lo, hi) = y[from..]
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(*x), b.max(*x))
            });
        out.push_str(&format!(
            "{}: max |y| {:.4e} ft, over the last {:.3} s max |y| {:.4e} ft and half peak-to-peak {:.4e} ft\n",
            l.name,
            y.iter().fold(0.0f64, |m, x| m.max(x.abs())),
            end - h.time[from],
            y[from..].iter().fold(0.0f64, |m, x| m.max(x.abs())),
            0.5 * (hi - lo)
        ));
    }
    out
}

/// At most this many points of a series are drawn (every k-th sample).
const DRAWN: usize = 2000;

/// The coordinates against time (lateral ones in ft and angles in rad, each
/// panel its largest eight) and, over the second half of the run, the phase
/// plane of the first lateral coordinate against the first angle after it.
pub fn figure(model: &Model, h: &History, title: &str) -> Figure {
    let every = h.time.len().div_ceil(DRAWN).max(1);
    let series_of = |i: usize, k: usize| Series {
        name: Some(model.coordinates[i].name.clone()),
        points: h
            .time
            .iter()
            .zip(&h.q)
            .step_by(every)
            .map(|(t, q)| (*t, q[i]))
            .collect(),
        mark: Mark::Line,
        color: k,
    };
    let panel = |unit: &str, label: &str| {
        let mut idx: Vec<usize> = (0..model.n())
            .filter(|&i| model.coordinates[i].unit == unit)
            .collect();
        idx.sort_by(|&a, &b| peak(h, b, 0).total_cmp(&peak(h, a, 0)));
        idx.truncate(8);
        idx.sort();
        Chart {
            title: format!("{label} against time"),
            x: Axis::new("time (s)"),
            y: Axis::new(format!("{label} ({unit})")),
            series: idx
                .iter()
                .enumerate()
                .map(|(k, &i)| series_of(i, k))
                .collect(),
            legend: Legend::UpperRight,
            ..Chart::default()
        }
    };
    let mut charts = vec![panel("ft", "displacements"), panel("rad", "angles")];
    let lateral = model.coordinates.iter().position(|c| c.unit == "ft");
    let angle =
        lateral.and_then(|l| (l + 1..model.n()).find(|&i| model.coordinates[i].unit == "rad"));
    if let (Some(x), Some(y)) = (lateral, angle) {
        let (xn, yn) = (&model.coordinates[x].name, &model.coordinates[y].name);
        // The second half: the motion the run settles into, not its start.
        let half = h.q.len() / 2;
        let every = (h.q.len() - half).div_ceil(DRAWN).max(1);
        charts.push(Chart {
            title: format!("phase plane over the second half of the run: {yn} against {xn}"),
            x: Axis::new(format!("{xn} (ft)")),
            y: Axis::new(format!("{yn} (rad)")),
            series: vec![Series {
                name: None,
                points: h.q[half..]
                    .iter()
                    .step_by(every)
                    .map(|q| (q[x], q[y]))
                    .collect(),
                mark: Mark::Line,
                color: 0,
            }],
            legend: Legend::None,
            ..Chart::default()
        });
    }
    let rows = charts.len();
    Figure {
        title: title.to_string(),
        size: (1000, 360 * rows as u32),
        grid: (rows, 1),
        charts,
        note: format!(
            "{} samples at {} s; drawn every {every}; RADAU5, {} steps ({} rejected)",
            h.time.len(),
            h.time.get(1).map_or(0.0, |t| *t),
            h.steps.accepted,
            h.steps.rejected
        ),
    }
}

//! The bifurcation diagram of a speed branch ([`super::vehicle::limit_cycles`])
//! as data: its points, the table (CSV/JSON) and the figure that
//! `limit-cycles --out` and `reproduce --figures` draw. The one place the
//! cycles meet the output layer (as `simulate::view` and `response::view`);
//! the rest of `src/cycles` knows no output.

use serde::Serialize;

use super::collocation::{self, Crossing};
use super::continuation::Change;
use super::vehicle::{Diagram, Settings};
use crate::model::Model;
use crate::output::chart::{Axis, Chart, Figure, Label, Legend, Mark, Series};
use crate::output::table::{Cell, Column, Table};
use crate::speed::{self, fps_to_mph};

#[derive(Serialize)]
/// One point of a branch as reported (JSON, CSV, the diagram).
pub struct PointOut {
    pub speed_mph: f64,
    pub amplitude: f64,
    pub period_s: f64,
    pub frequency_hz: f64,
    pub stable: bool,
    pub unstable_multipliers: usize,
    /// The largest non-trivial multiplier's modulus, and the multiplier
    /// (re, im).
    pub largest_multiplier: f64,
    pub leading_multiplier: [f64; 2],
    pub fold: bool,
}

/// The branch's points as reported.
pub fn points(d: &Diagram) -> Vec<PointOut> {
    (0..d.branch.points.len())
        .map(|i| {
            let p = &d.branch.points[i];
            // The largest non-trivial multiplier.
            let lead = collocation::nontrivial(&p.multipliers)
                .max_by(|a, b| a.0.hypot(a.1).total_cmp(&b.0.hypot(b.1)))
                .unwrap_or((0.0, 0.0));
            PointOut {
                speed_mph: fps_to_mph(p.orbit.parameter),
                amplitude: d.amplitude(i),
                period_s: p.orbit.period,
                frequency_hz: 1.0 / p.orbit.period,
                stable: p.stable,
                unstable_multipliers: p.unstable_multipliers,
                largest_multiplier: lead.0.hypot(lead.1),
                leading_multiplier: [lead.0, lead.1],
                fold: p.fold,
            }
        })
        .collect()
}

#[derive(Serialize)]
/// A change of the branch's stability as reported: where a Floquet
/// multiplier crosses the unit circle, and what that bifurcation is.
pub struct ChangeOut {
    /// `fold` (through +1 where the branch turns), `branch_point` (through
    /// +1 where it does not), `period_doubling` (through −1), `torus` (a
    /// complex pair).
    pub kind: &'static str,
    pub speed_mph: f64,
    /// The two points of the branch it lies between.
    pub between_mph: [f64; 2],
    pub gains_stability: bool,
}

/// Every change of the branch's stability ([`Branch::stability_changes`]).
///
/// [`Branch::stability_changes`]: super::continuation::Branch::stability_changes
pub fn changes(d: &Diagram) -> Vec<ChangeOut> {
    let pts = &d.branch.points;
    d.branch
        .stability_changes()
        .iter()
        .map(|c| ChangeOut {
            kind: kind(c),
            speed_mph: fps_to_mph(c.parameter),
            between_mph: [
                fps_to_mph(pts[c.between.0].orbit.parameter),
                fps_to_mph(pts[c.between.1].orbit.parameter),
            ],
            gains_stability: c.gains,
        })
        .collect()
}

/// A change's name as reported.
pub fn kind(c: &Change) -> &'static str {
    match (c.crossing, c.fold) {
        (Crossing::Plus, true) => "fold",
        (Crossing::Plus, false) => "branch_point",
        (Crossing::Minus, _) => "period_doubling",
        (Crossing::Pair, _) => "torus",
    }
}

fn table(unit: &str, pts: &[PointOut]) -> Table {
    let mut t = Table::new(vec![
        Column::new("speed", Some("mph")),
        Column::new("amplitude", Some(unit)),
        Column::new("period", Some("s")),
        Column::new("frequency", Some("Hz")),
        Column::plain("stable"),
        Column::plain("unstable_multipliers"),
        Column::plain("fold"),
    ]);
    for p in pts {
        t.push(vec![
            Cell::Num(p.speed_mph),
            Cell::Num(p.amplitude),
            Cell::Num(p.period_s),
            Cell::Num(p.frequency_hz),
            Cell::Bool(p.stable),
            Cell::Int(p.unstable_multipliers as i64),
            Cell::Bool(p.fold),
        ]);
    }
    t
}

/// The bifurcation diagram: amplitude against speed, stable cycles solid,
/// unstable dashed; the equilibrium along the axis (solid where stable,
/// dashed above the Hopf point); the Hopf point and folds marked.
fn figure(title: &str, d: &Diagram, pts: &[PointOut], lo: f64, hi: f64, note: String) -> Figure {
    let mut series = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    let mut stable = None;
    let flush = |series: &mut Vec<Series>, run: &mut Vec<(f64, f64)>, s: bool| {
        if run.len() > 1 {
            series.push(Series {
                name: None,
                points: std::mem::take(run),
                mark: if s { Mark::Line } else { Mark::Dashed },
                color: 0,
            });
        }
        run.clear();
    };
    let start = d.hopf.as_ref().map(|h| (fps_to_mph(h.parameter), 0.0));
    if let Some(s) = start {
        run.push(s);
    }
    for p in pts {
        if stable.is_some_and(|s| s != p.stable) {
            let last = *run.last().expect("a point");
            flush(&mut series, &mut run, stable.expect("set"));
            run.push(last);
        }
        stable = Some(p.stable);
        run.push((p.speed_mph, p.amplitude));
    }
    flush(&mut series, &mut run, stable.unwrap_or(false));
    if let Some(s) = series.first_mut() {
        s.name = Some("cycles (solid stable, dashed unstable)".into());
    }
    let (lo, hi) = (fps_to_mph(lo), fps_to_mph(hi));
    let hopf = d.hopf.as_ref().map(|h| fps_to_mph(h.parameter));
    let split = hopf.unwrap_or(hi).clamp(lo, hi);
    series.push(Series {
        name: Some("equilibrium".into()),
        points: vec![(lo, 0.0), (split, 0.0)],
        mark: Mark::Line,
        color: 1,
    });
    if split < hi {
        series.push(Series {
            name: None,
            points: vec![(split, 0.0), (hi, 0.0)],
            mark: Mark::Dashed,
            color: 1,
        });
    }
    let mut labels = Vec::new();
    let mut marks = Vec::new();
    if let Some(h) = hopf {
        marks.push((h, 0.0));
        labels.push(Label {
            at: (h, 0.0),
            text: format!("Hopf {h:.1} mph"),
            color: 2,
        });
    }
    for (i, v) in d.folds().into_iter().zip(d.fold_speeds()) {
        let (v, a) = (fps_to_mph(v), pts[i].amplitude);
        marks.push((v, a));
        labels.push(Label {
            at: (v, a),
            text: format!("fold {v:.1} mph"),
            color: 2,
        });
    }
    if let Some(v) = d.linear_critical_fps.map(fps_to_mph) {
        labels.push(Label {
            at: (v, 0.0),
            text: format!("linear critical {v:.1} mph"),
            color: 3,
        });
    }
    if !d.describing.is_empty() {
        series.push(Series {
            name: Some("describing-function estimate".into()),
            points: d
                .describing
                .iter()
                .map(|p| (fps_to_mph(p.speed), p.amplitude))
                .collect(),
            mark: Mark::LinePoints,
            color: 4,
        });
    }
    series.push(Series {
        name: Some("Hopf point, folds".into()),
        points: marks,
        mark: Mark::Points,
        color: 2,
    });
    Figure {
        title: title.into(),
        size: (900, 560),
        grid: (1, 1),
        charts: vec![Chart {
            title: String::new(),
            x: Axis::new("speed (mph)").range(lo, hi),
            y: Axis::new("leading wheelset lateral amplitude relative to the rails (ft)"),
            series,
            bands: Vec::new(),
            labels,
            legend: Legend::UpperLeft,
        }],
        note,
    }
}

/// The bifurcation diagram of a computed branch and its data, titled and
/// noted: what `--out` writes.
pub fn drawn(
    m: &Model,
    set: &str,
    d: &Diagram,
    pts: &[PointOut],
    range: &speed::Range,
    settings: &Settings,
) -> (Figure, Table) {
    let note = format!(
        "{} with {}: collocation {}×{} (Gauss-Legendre), pseudo-arclength; linear critical {}, nonlinear critical {}",
        m.name,
        set,
        settings.mesh.intervals,
        settings.mesh.degree,
        d.linear_critical_fps
            .map_or("none".into(), |x| format!("{:.1} mph", fps_to_mph(x))),
        d.nonlinear_critical_fps()
            .map_or("none".into(), |x| format!("{:.1} mph", fps_to_mph(x))),
    );
    let title = format!("Limit cycles of {} ({})", m.name, set);
    (
        figure(&title, d, pts, range.lo, range.hi, note),
        table(&d.measure.unit, pts),
    )
}

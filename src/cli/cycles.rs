//! `limit-cycles`: the branch of cycles of a nonlinear vehicle
//! ([`crate::cycles::vehicle::limit_cycles`]) as text, JSON, or a bifurcation
//! diagram with its data beside it.

use std::fmt::Write as _;

use serde::Serialize;

use crate::Error;
use crate::command::args::{ModelArgs, OutArgs, describe_values};
use crate::cycles::vehicle::{self, Settings};
use crate::cycles::view::{self, ChangeOut, PointOut};
use crate::output::chart::{Axis, Chart, Figure, Legend, Mark, Series};
use crate::output::table::{Cell, Column, Table};
use crate::speed::{self, fps_to_mph};

#[derive(Serialize)]
struct DiagramOut<'a> {
    model: &'a str,
    params: String,
    speed_range_mph: [f64; 2],
    /// What the amplitude is half the peak-to-peak of (ft).
    amplitude_measure: &'a str,
    amplitude_unit: &'a str,
    linear_critical_speed_mph: Option<f64>,
    linear_frequency_hz: Option<f64>,
    hopf_speed_mph: Option<f64>,
    hopf_frequency_hz: Option<f64>,
    nonlinear_critical_speed_mph: Option<f64>,
    fold_speeds_mph: Vec<f64>,
    stability_changes: Vec<ChangeOut>,
    mesh: [usize; 2],
    regularisation: f64,
    end: &'a str,
    branch: Vec<PointOut>,
    describing_function_critical_speed_mph: Option<f64>,
    describing_function: Vec<DfOut>,
}

#[derive(Serialize)]
struct DfOut {
    amplitude: f64,
    speed_mph: f64,
    frequency_hz: f64,
}

pub fn limit_cycles(
    a: &ModelArgs,
    range: &speed::Range,
    settings: &Settings,
    o: &OutArgs,
) -> Result<String, Error> {
    o.check()?;
    let (m, v) = a.resolve()?;
    let d = vehicle::limit_cycles(m, &v, range.lo, range.hi, settings)?;
    let pts = view::points(&d);
    let folds: Vec<f64> = d.fold_speeds().into_iter().map(fps_to_mph).collect();
    if o.out.is_some() {
        let (fig, t) = view::drawn(m, &describe_values(&v), &d, &pts, range, settings);
        return o.emit(&fig, &t);
    }
    if o.json {
        return Ok(crate::cli::stability::json_text(&DiagramOut {
            model: &m.name,
            params: describe_values(&v),
            speed_range_mph: [fps_to_mph(range.lo), fps_to_mph(range.hi)],
            amplitude_measure: &d.measure.name,
            amplitude_unit: &d.measure.unit,
            linear_critical_speed_mph: d.linear_critical_fps.map(fps_to_mph),
            linear_frequency_hz: d.linear_frequency_hz,
            hopf_speed_mph: d.hopf.as_ref().map(|h| fps_to_mph(h.parameter)),
            hopf_frequency_hz: d
                .hopf
                .as_ref()
                .map(|h| h.omega / (2.0 * std::f64::consts::PI)),
            nonlinear_critical_speed_mph: d.nonlinear_critical_fps().map(fps_to_mph),
            fold_speeds_mph: folds,
            stability_changes: view::changes(&d),
            mesh: [settings.mesh.intervals, settings.mesh.degree],
            regularisation: settings.regularisation,
            end: &d.branch.end,
            branch: pts,
            describing_function_critical_speed_mph: vehicle::describing_critical_fps(&d.describing)
                .map(fps_to_mph),
            describing_function: d
                .describing
                .iter()
                .map(|p| DfOut {
                    amplitude: p.amplitude,
                    speed_mph: fps_to_mph(p.speed),
                    frequency_hz: p.omega / (2.0 * std::f64::consts::PI),
                })
                .collect(),
        }));
    }
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} with {}, {:.2}..{:.2} mph",
        m.name,
        describe_values(&v),
        fps_to_mph(range.lo),
        fps_to_mph(range.hi)
    );
    let mph = |x: Option<f64>| {
        x.map_or("none in the range".into(), |x| {
            format!("{:.2} mph", fps_to_mph(x))
        })
    };
    let _ = writeln!(
        out,
        "  linear critical speed:    {}",
        mph(d.linear_critical_fps)
    );
    if let Some(h) = &d.hopf {
        let _ = writeln!(
            out,
            "  Hopf point of the centre: {:.2} mph, {:.3} Hz (where the branch starts)",
            fps_to_mph(h.parameter),
            h.omega / (2.0 * std::f64::consts::PI)
        );
    }
    let _ = writeln!(
        out,
        "  nonlinear critical speed: {}",
        mph(d.nonlinear_critical_fps())
    );
    for f in &folds {
        let _ = writeln!(out, "  fold of cycles at {f:.2} mph");
    }
    for c in view::changes(&d) {
        let _ = writeln!(
            out,
            "  stability {} at {:.2} mph (between {:.2} and {:.2}): {}",
            if c.gains_stability { "gained" } else { "lost" },
            c.speed_mph,
            c.between_mph[0],
            c.between_mph[1],
            c.kind.replace('_', " ")
        );
    }
    let _ = writeln!(
        out,
        "  describing-function estimate of the nonlinear critical speed: {} ({} amplitudes)",
        mph(vehicle::describing_critical_fps(&d.describing)),
        d.describing.len()
    );
    let _ = writeln!(
        out,
        "  branch: {} points; ended: {}",
        pts.len(),
        d.branch.end
    );
    let _ = writeln!(
        out,
        "  amplitude: half the peak-to-peak of {}",
        d.measure.name
    );
    let _ = writeln!(
        out,
        "  {:>9} {:>12} {:>9} {:>8}",
        "mph", "amplitude ft", "Hz", "stable"
    );
    for p in &pts {
        let _ = writeln!(
            out,
            "  {:>9.3} {:>12.6} {:>9.4} {:>8}{}",
            p.speed_mph,
            p.amplitude,
            p.frequency_hz,
            p.stable,
            if p.fold { "  fold" } else { "" }
        );
    }
    Ok(out)
}

#[derive(Serialize)]
struct ParamPointOut {
    parameter: f64,
    amplitude: f64,
    period_s: f64,
    frequency_hz: f64,
    stable: bool,
    unstable_multipliers: usize,
    fold: bool,
}

#[derive(Serialize)]
struct ParamBranchOut {
    start: String,
    end: String,
    points: Vec<ParamPointOut>,
}

#[derive(Serialize)]
struct ParamDiagramOut<'a> {
    model: &'a str,
    params: String,
    speed_mph: f64,
    parameter: String,
    parameter_unit: String,
    parameter_range: [f64; 2],
    set_value: f64,
    amplitude_measure: &'a str,
    amplitude_unit: &'a str,
    hopf_parameter: Option<f64>,
    hopf_frequency_hz: Option<f64>,
    fold_parameters: Vec<f64>,
    mesh: [usize; 2],
    regularisation: f64,
    branches: Vec<ParamBranchOut>,
}

fn unit_of(m: &crate::model::Model, vary: &crate::numeric::sweep::Vary) -> String {
    if vary.ratio {
        return "1".into();
    }
    m.parameter_index(vary.first())
        .map(|i| m.parameters[i].unit.clone())
        .unwrap_or_default()
}

/// `limit-cycles --vary NAME=LO..HI --speed V`: the cycles at one speed
/// against a parameter ([`crate::cycles::parameter::parameter_branches`]),
/// seeded from the speed branch over `range` at the set's value.
pub fn parameter_cycles(
    a: &ModelArgs,
    range: &speed::Range,
    speed_fps: f64,
    vary: &crate::numeric::sweep::Vary,
    settings: &Settings,
    o: &OutArgs,
) -> Result<String, Error> {
    use crate::cycles::parameter::{self, Origin};
    o.check()?;
    let (m, v) = a.resolve()?;
    let d = vehicle::limit_cycles(m, &v, range.lo, range.hi, settings)?;
    let field = vehicle::VehicleField::new(m, &v.values, settings.regularisation)?;
    let seeds = parameter::cycles_at_speed(&field, &d, speed_fps);
    let pd = parameter::parameter_branches(m, &v, vary, speed_fps, &seeds, 100, settings)?;
    let unit = unit_of(m, vary);
    let branches: Vec<ParamBranchOut> = pd
        .branches
        .iter()
        .map(|(origin, b)| ParamBranchOut {
            start: match origin {
                Origin::Hopf => "Hopf point".into(),
                Origin::SpeedBranch { direction } => format!(
                    "speed branch's cycle at {:.2} mph, towards {} {}",
                    fps_to_mph(speed_fps),
                    if *direction > 0.0 {
                        "larger"
                    } else {
                        "smaller"
                    },
                    vary.label()
                ),
            },
            end: b.end.clone(),
            points: b
                .points
                .iter()
                .map(|p| ParamPointOut {
                    parameter: p.orbit.parameter,
                    amplitude: p.orbit.amplitude_along(&pd.measure.coefficients),
                    period_s: p.orbit.period,
                    frequency_hz: 1.0 / p.orbit.period,
                    stable: p.stable,
                    unstable_multipliers: p.unstable_multipliers,
                    fold: p.fold,
                })
                .collect(),
        })
        .collect();
    if o.out.is_some() {
        let mut series = Vec::new();
        for (k, b) in branches.iter().enumerate() {
            let mut run: Vec<(f64, f64)> = Vec::new();
            let mut stable = None;
            for p in &b.points {
                if stable.is_some_and(|s| s != p.stable) {
                    let last = *run.last().expect("a point");
                    series.push(Series {
                        name: None,
                        points: std::mem::take(&mut run),
                        mark: if stable == Some(true) {
                            Mark::Line
                        } else {
                            Mark::Dashed
                        },
                        color: k,
                    });
                    run.push(last);
                }
                stable = Some(p.stable);
                run.push((p.parameter, p.amplitude));
            }
            series.push(Series {
                name: Some(b.start.clone()),
                points: run,
                mark: if stable == Some(true) {
                    Mark::Line
                } else {
                    Mark::Dashed
                },
                color: k,
            });
        }
        let fig = Figure {
            title: format!(
                "Limit cycles of {} at {:.1} mph against {}",
                m.name,
                fps_to_mph(speed_fps),
                vary.label()
            ),
            size: (900, 560),
            grid: (1, 1),
            charts: vec![Chart {
                title: String::new(),
                x: Axis::new(format!("{} ({unit})", vary.label())).range(vary.lo, vary.hi),
                y: Axis::new(format!("amplitude ({})", pd.measure.unit)),
                series,
                bands: Vec::new(),
                labels: Vec::new(),
                legend: Legend::UpperLeft,
            }],
            note: format!(
                "{} with {}: solid stable, dashed unstable; collocation {}×4",
                m.name,
                describe_values(&v),
                settings.mesh.intervals
            ),
        };
        let mut t = Table::new(vec![
            Column::plain("branch"),
            Column::new("parameter", Some(&unit)),
            Column::new("amplitude", Some(&pd.measure.unit)),
            Column::new("period", Some("s")),
            Column::plain("stable"),
            Column::plain("fold"),
        ]);
        for (k, b) in branches.iter().enumerate() {
            for p in &b.points {
                t.push(vec![
                    Cell::Int(k as i64),
                    Cell::Num(p.parameter),
                    Cell::Num(p.amplitude),
                    Cell::Num(p.period_s),
                    Cell::Bool(p.stable),
                    Cell::Bool(p.fold),
                ]);
            }
        }
        return o.emit(&fig, &t);
    }
    let out = ParamDiagramOut {
        model: &m.name,
        params: describe_values(&v),
        speed_mph: fps_to_mph(speed_fps),
        parameter: vary.label(),
        parameter_unit: unit,
        parameter_range: [vary.lo, vary.hi],
        set_value: pd.set_value,
        amplitude_measure: &pd.measure.name,
        amplitude_unit: &pd.measure.unit,
        hopf_parameter: pd.hopf.as_ref().map(|h| h.parameter),
        hopf_frequency_hz: pd
            .hopf
            .as_ref()
            .map(|h| h.omega / (2.0 * std::f64::consts::PI)),
        fold_parameters: pd.folds(),
        mesh: [settings.mesh.intervals, settings.mesh.degree],
        regularisation: settings.regularisation,
        branches,
    };
    if o.json {
        return Ok(crate::cli::stability::json_text(&out));
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} with {} at {:.2} mph against {} ({}), {}..{}",
        out.model, out.params, out.speed_mph, out.parameter, out.parameter_unit, vary.lo, vary.hi
    );
    let _ = writeln!(
        s,
        "  Hopf point of the centre: {}",
        out.hopf_parameter
            .map_or("none in the range".into(), |p| format!("{p}"))
    );
    let _ = writeln!(s, "  folds at {:?}", out.fold_parameters);
    for b in &out.branches {
        let _ = writeln!(
            s,
            "  branch from the {}: {} points; ended: {}",
            b.start,
            b.points.len(),
            b.end
        );
        for p in &b.points {
            let _ = writeln!(
                s,
                "    {:>12.6} {:>12.6} {:>9.4} {:>8}{}",
                p.parameter,
                p.amplitude,
                p.frequency_hz,
                p.stable,
                if p.fold { "  fold" } else { "" }
            );
        }
    }
    Ok(s)
}

#[derive(Serialize)]
struct FoldPointOut {
    parameter: f64,
    linear_critical_speed_mph: Option<f64>,
    hopf_speed_mph: Option<f64>,
    fold_speeds_mph: Vec<f64>,
    fold_amplitudes: Vec<f64>,
    nonlinear_critical_speed_mph: Option<f64>,
    branch_points: usize,
    end: String,
}

/// `limit-cycles --fold-curve NAME=LO..HI --points N`: the speed branch's
/// folds and nonlinear critical speed against a parameter.
pub fn fold_curve(
    a: &ModelArgs,
    range: &speed::Range,
    vary: &crate::numeric::sweep::Vary,
    points: usize,
    settings: &Settings,
    o: &OutArgs,
) -> Result<String, Error> {
    o.check()?;
    let (m, v) = a.resolve()?;
    let at = vary.points(points);
    let curve =
        crate::cycles::parameter::fold_curve(m, &v, vary, &at, range.lo, range.hi, settings)?;
    let unit = unit_of(m, vary);
    let pts: Vec<FoldPointOut> = curve
        .iter()
        .map(|c| FoldPointOut {
            parameter: c.parameter,
            linear_critical_speed_mph: c.linear_critical_fps.map(fps_to_mph),
            hopf_speed_mph: c.hopf_fps.map(fps_to_mph),
            fold_speeds_mph: c.fold_fps.iter().copied().map(fps_to_mph).collect(),
            fold_amplitudes: c.fold_amplitudes.clone(),
            nonlinear_critical_speed_mph: c.nonlinear_critical_fps.map(fps_to_mph),
            branch_points: c.points,
            end: c.end.clone(),
        })
        .collect();
    if o.out.is_some() {
        let line = |f: &dyn Fn(&FoldPointOut) -> Option<f64>| -> Vec<(f64, f64)> {
            pts.iter()
                .filter_map(|p| f(p).map(|y| (p.parameter, y)))
                .collect()
        };
        let series = vec![
            Series {
                name: Some("linear critical speed".into()),
                points: line(&|p| p.linear_critical_speed_mph),
                mark: Mark::LinePoints,
                color: 1,
            },
            Series {
                name: Some("Hopf point of the centre".into()),
                points: line(&|p| p.hopf_speed_mph),
                mark: Mark::Dashed,
                color: 2,
            },
            Series {
                name: Some("nonlinear critical speed".into()),
                points: line(&|p| p.nonlinear_critical_speed_mph),
                mark: Mark::LinePoints,
                color: 0,
            },
        ];
        let fig = Figure {
            title: format!(
                "Nonlinear critical speed of {} against {}",
                m.name,
                vary.label()
            ),
            size: (900, 560),
            grid: (1, 1),
            charts: vec![Chart {
                title: String::new(),
                x: Axis::new(format!("{} ({unit})", vary.label())),
                y: Axis::new("speed (mph)"),
                series,
                bands: Vec::new(),
                labels: Vec::new(),
                legend: Legend::UpperLeft,
            }],
            note: format!(
                "{} with {}: the speed branch at each value, collocation {}×4",
                m.name,
                describe_values(&v),
                settings.mesh.intervals
            ),
        };
        let mut t = Table::new(vec![
            Column::new("parameter", Some(&unit)),
            Column::new("linear_critical", Some("mph")),
            Column::new("hopf", Some("mph")),
            Column::new("nonlinear_critical", Some("mph")),
        ]);
        let num = |x: Option<f64>| x.map_or(Cell::Text(String::new()), Cell::Num);
        for p in &pts {
            t.push(vec![
                Cell::Num(p.parameter),
                num(p.linear_critical_speed_mph),
                num(p.hopf_speed_mph),
                num(p.nonlinear_critical_speed_mph),
            ]);
        }
        return o.emit(&fig, &t);
    }
    if o.json {
        #[derive(Serialize)]
        struct Out<'a> {
            model: &'a str,
            params: String,
            parameter: String,
            parameter_unit: String,
            speed_range_mph: [f64; 2],
            points: Vec<FoldPointOut>,
        }
        return Ok(crate::cli::stability::json_text(&Out {
            model: &m.name,
            params: describe_values(&v),
            parameter: vary.label(),
            parameter_unit: unit,
            speed_range_mph: [fps_to_mph(range.lo), fps_to_mph(range.hi)],
            points: pts,
        }));
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} with {}: fold curve in {} ({unit})",
        m.name,
        describe_values(&v),
        vary.label()
    );
    let mph = |x: Option<f64>| x.map_or("none".into(), |x| format!("{x:.2}"));
    let _ = writeln!(
        s,
        "  {:>12} {:>10} {:>10} {:>10}  folds (mph)",
        "parameter", "linear", "Hopf", "nonlinear"
    );
    for p in &pts {
        let _ = writeln!(
            s,
            "  {:>12.6} {:>10} {:>10} {:>10}  {:?}",
            p.parameter,
            mph(p.linear_critical_speed_mph),
            mph(p.hopf_speed_mph),
            mph(p.nonlinear_critical_speed_mph),
            p.fold_speeds_mph
        );
    }
    Ok(s)
}

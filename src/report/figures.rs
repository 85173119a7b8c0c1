//! The report's figure set for `railstab reproduce --figures DIR`: each figure
//! declared in src/report/cases.txt as the command that computes it, built into
//! a [`Study`] by the command line's own parser ([`crate::command::parse`]), drawn,
//! and written as SVG, PNG and CSV; and an index.html that shows each figure
//! beside the `reproduce` cases it illustrates. Which model, set and values make
//! which figure is the declarations' knowledge; this module knows how the
//! report's figures are laid out and worded (its parameter studies' titles,
//! axes and dashed references).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;
use std::sync::Arc;

use crate::Error;
use crate::command;
use crate::model::{self, params};
use crate::numeric::sweep::Family;
use crate::output::{chart, files};
use crate::report::decl::{self, Figure};
use crate::report::eval::{Ctx, Env, Value};
use crate::report::lang::Template;
use crate::report::reproduce::{self, Case};
use crate::speed::fps_to_mph;
use crate::study::{Computed, Curve, Group, Reference, Study};

/// One figure written: the files and what the report says about it.
pub struct Written {
    pub id: String,
    pub title: String,
    pub files: Vec<String>,
    /// Words under the figure in index.html: what was computed and how.
    pub about: String,
    /// The cases this figure shows: a case's id, a part of its reference, or the end
    /// of its quantity (`k_AX/k_AX0 = 0.07`).
    pub references: Vec<String>,
}

/// The name of a parameter study's curve for a set (and a family value): the CSV's
/// `curve` column.
pub fn study_curve_name(label: &str, set: &str, family: Option<(&str, f64)>) -> String {
    match family {
        None => format!("{label} ({set})"),
        Some((name, v)) => {
            let v = if v == 0.0 {
                "0".to_string()
            } else {
                format!("{v:e}")
            };
            format!("{label} ({set}), {name} = {v}")
        }
    }
}

/// A speed in mph as words show it (`200`, not a rounding off it).
fn mph_words(fps: f64) -> String {
    let v = fps_to_mph(fps);
    format!("{}", (v * 1e9).round() / 1e9)
}

/// A declared figure's study, as its command builds it, with the declaration's
/// curves, groups and references; and the title, note and x-label its kind
/// gives (a parameter study's are worded here, the others' are declared).
fn study_of(f: &Figure, env: &Env) -> Result<(Study, String, String), Error> {
    let words: Vec<&str> = f.command.iter().map(String::as_str).collect();
    let command::Cli { command } = command::parse(&words).map_err(|e| e.at(&f.id))?;
    let built = command
        .study()?
        .ok_or_else(|| Error::new(format!("{}: `{}` draws no figure", f.id, f.command[0])))?;
    let (mut study, mut title, mut note) = (built.study, built.title, built.note);
    let names: Vec<String> = f
        .curves
        .iter()
        .map(|t| env.render(t, 0))
        .collect::<Result<_, _>>()?;
    let rename = |curves: &mut Vec<Curve>| {
        for (c, n) in curves.iter_mut().zip(&names) {
            c.name = n.clone();
        }
    };
    match &mut study {
        Study::Locus(l) => rename(&mut l.curves),
        Study::SpeedSweep(s) => rename(&mut s.curves),
        Study::ModeShape(_) => {}
        Study::Boundary(b) => {
            let command::Command::Boundary { m: args, .. } = &command else {
                unreachable!("a boundary study comes from `boundary`")
            };
            let m = b.model;
            let reference = f.reference.as_deref().map(model::find).transpose()?;
            if let Some((number, what)) = &f.study {
                // A parameter study: one group per set, the critical speed only.
                b.groups = f
                    .sets
                    .iter()
                    .map(|(set, label)| {
                        let values = args.values(m, Some(set))?;
                        let names = match &b.family {
                            Some(fam) => fam
                                .values
                                .iter()
                                .map(|x| study_curve_name(label, set, Some((&fam.name, *x))))
                                .collect(),
                            None => vec![study_curve_name(label, set, None)],
                        };
                        Ok(Group {
                            values,
                            names,
                            reference: reference.map(|r| Reference {
                                model: r,
                                name_prefix: format!("{label}: {}, ", r.name),
                            }),
                        })
                    })
                    .collect::<Result<_, Error>>()?;
                b.critical_only = true;
                let unit = m
                    .parameter_index(b.vary.first())
                    .map(|i| m.parameters[i].unit.clone())
                    .unwrap_or_default();
                b.x_label = if b.vary.ratio {
                    format!("{what}, ratio to the set's value ({})", b.vary.label())
                } else {
                    format!("{what} ({unit})")
                };
                title = format!(
                    "Figure {number}: critical speed against {what} ({})",
                    m.name
                );
                note = format!(
                    "Critical speed (the lowest speed at which an eigenvalue's real part turns positive), 1..{} mph; every crossing is in the CSV.",
                    mph_words(b.speeds.1)
                );
            } else if let Some(param) = &f.family_from_sets {
                // One curve per set through the first, differing in `param` only.
                let i = m
                    .parameter_index(param)
                    .ok_or_else(|| Error::new(format!("{}: {} has no `{param}`", f.id, m.name)))?;
                let sets: Vec<params::Values> = f
                    .sets
                    .iter()
                    .map(|(set, _)| args.values(m, Some(set)))
                    .collect::<Result<_, _>>()?;
                b.family = Some(Family {
                    name: param.clone(),
                    ratio: false,
                    values: sets.iter().map(|v| v.values[i]).collect(),
                });
                let symbol = &m.parameters[i].symbol;
                b.groups[0].names = f
                    .sets
                    .iter()
                    .map(|(set, label)| format!("{symbol} of {label} ({set})"))
                    .collect();
                if f.marks {
                    b.marks = f
                        .sets
                        .iter()
                        .zip(sets)
                        .map(|((_, label), values)| Curve {
                            name: label.clone(),
                            values,
                        })
                        .collect();
                }
                b.critical_only = true;
            } else {
                if !names.is_empty() {
                    b.groups[0].names = names.clone();
                }
                if let Some(r) = reference {
                    b.groups[0].reference = Some(Reference {
                        model: r,
                        name_prefix: format!(
                            "{}: ",
                            f.reference_label.as_deref().unwrap_or(&r.name)
                        ),
                    });
                }
            }
            if let Some(x) = &f.x_label {
                b.x_label = env.render(x, 0)?;
            }
        }
    }
    Ok((study, title, note))
}

/// What a computed figure's texts may name.
fn facts(study: &Study, c: &Computed) -> BTreeMap<String, Value> {
    let mut f: BTreeMap<String, Value> = BTreeMap::new();
    let num = |x: f64| Value::Num(x);
    match (study, c) {
        (Study::Locus(l), Computed::Locus { curves, .. }) => {
            let n = match &l.axis {
                crate::study::LocusAxis::Speed(s) => s.len(),
                crate::study::LocusAxis::Param { xs, .. } => xs.len(),
            };
            f.insert("points".into(), num(n as f64));
            f.insert(
                "curves".into(),
                Value::List(curves.iter().map(|c| Value::Text(c.name.clone())).collect()),
            );
        }
        (Study::Boundary(b), Computed::Boundary(r)) => {
            f.insert("points".into(), num(b.xs.len() as f64));
            f.insert(
                "curves".into(),
                Value::List(r.curves.iter().map(|c| Value::Text(c.0.clone())).collect()),
            );
            f.insert(
                "reference".into(),
                num(r
                    .references
                    .first()
                    .copied()
                    .flatten()
                    .unwrap_or(f64::INFINITY)),
            );
            let marks = b
                .marks
                .iter()
                .zip(&r.marks)
                .filter_map(|(m, at)| {
                    let (x, mph) = (*at)?;
                    let rec: BTreeMap<String, Value> = [
                        ("label", Value::Text(m.name.clone())),
                        ("set", Value::Text(m.values.set.clone())),
                        ("x", num(x)),
                        ("mph", num(mph)),
                    ]
                    .into_iter()
                    .map(|(k, v)| (k.to_string(), v))
                    .collect();
                    Some(Value::Record(Arc::new(rec)))
                })
                .collect();
            f.insert("marks".into(), Value::List(marks));
        }
        (Study::SpeedSweep(s), _) => {
            f.insert("points".into(), num(s.speeds.len() as f64));
        }
        (_, Computed::ModeShape(Some(r))) => {
            f.insert("mph".into(), num(fps_to_mph(r.speed_fps)));
            f.insert("hz".into(), num(r.mode.frequency_hz.unwrap_or(0.0)));
            f.insert("zeta".into(), num(r.mode.damping_ratio.unwrap_or(0.0)));
            f.insert("share".into(), num(r.share.unwrap_or(f64::NAN)));
            f.insert(
                "relative_to".into(),
                Value::Text(r.mode.reference().to_string()),
            );
        }
        _ => {}
    }
    f
}

/// A parameter study's words under the figure: its axis, the search, the changes
/// every curve shares, the dashed references.
fn study_about(f: &Figure, study: &Study, c: &Computed) -> Result<String, Error> {
    let (Study::Boundary(b), Computed::Boundary(r)) = (study, c) else {
        return Ok(String::new());
    };
    let words: Vec<&str> = f.command.iter().map(String::as_str).collect();
    let base = match command::parse(&words)?.command {
        command::Command::Boundary { m, .. } => m.overrides(m.model()?)?,
        _ => vec![],
    };
    let base_text = if base.is_empty() {
        String::new()
    } else {
        let b: Vec<String> = base
            .iter()
            .map(|o| match o {
                params::Override::Scale(n, r) => format!("{n} × {r}"),
                params::Override::Set(n, v) => format!("{n} = {v}"),
            })
            .collect();
        format!(" Every curve with {}.", b.join(", "))
    };
    let dashed: Vec<String> = b
        .groups
        .iter()
        .zip(&f.sets)
        .zip(&r.references)
        .filter_map(|((g, (_, label)), mph)| {
            let (rf, mph) = (g.reference.as_ref()?, (*mph)?);
            Some(format!("{label}, {}: {mph:.2} mph", rf.model.name))
        })
        .collect();
    Ok(format!(
        "{} {} from {} to {} (logarithmic), each a full crossing search over 1..{} mph.{base_text}{}",
        b.xs.len(),
        if b.vary.ratio { "ratios" } else { "values" },
        b.vary.lo,
        b.vary.hi,
        mph_words(b.speeds.1),
        if dashed.is_empty() {
            String::new()
        } else {
            format!(" Dashed: {}.", dashed.join("; "))
        }
    ))
}

/// Draws one declared figure into `dir`; None when there is nothing to draw (a
/// mode at a critical speed the range does not hold).
fn draw(dir: &Path, f: &Figure, ctx: &Ctx) -> Result<Option<Written>, Error> {
    let plain = Env::with_facts(ctx, BTreeMap::new());
    // A command that draws its own figure (`frf`, `response`, `limit-cycles`):
    // what its `--out` writes, no study.
    let words: Vec<&str> = f.command.iter().map(String::as_str).collect();
    let parsed = command::parse(&words).map_err(|e| e.at(&f.id))?;
    if let Some((fig, table)) = parsed.command.response_figure().map_err(|e| e.at(&f.id))? {
        return write_figure(dir, f, &plain, fig, table, String::new(), String::new()).map(Some);
    }
    let (study, title, note) = study_of(f, &plain).map_err(|e| e.at(&f.id))?;
    let computed = study.compute(&f.id)?;
    let (Some(fig), Some(table)) = (computed.figure("", ""), computed.table()) else {
        return Ok(None);
    };
    let env = Env::with_facts(ctx, facts(&study, &computed));
    let text = |t: &Option<Template>, default: &str| -> Result<String, Error> {
        match t {
            Some(t) => env.render(t, 0).map_err(|e| e.at(&f.id)),
            None => Ok(default.to_string()),
        }
    };
    let about = match (&f.about, &f.study) {
        (None, Some(_)) => study_about(f, &study, &computed)?,
        _ => text(&f.about, "")?,
    };
    write_figure(dir, f, &env, fig, table, title, note).map(|mut w| {
        w.about = about;
        Some(w)
    })
}

/// Writes a declared figure's SVG, PNG and CSV: its declared title, note and
/// about over the defaults given.
fn write_figure(
    dir: &Path,
    f: &Figure,
    env: &Env,
    fig: chart::Figure,
    table: crate::output::table::Table,
    title: String,
    note: String,
) -> Result<Written, Error> {
    let text = |t: &Option<Template>, default: &str| -> Result<String, Error> {
        match t {
            Some(t) => env.render(t, 0).map_err(|e| e.at(&f.id)),
            None => Ok(default.to_string()),
        }
    };
    let title = text(&f.title, if title.is_empty() { &fig.title } else { &title })?;
    let note = text(&f.note, if note.is_empty() { &fig.note } else { &note })?;
    let about = text(&f.about, "")?;
    let fig = chart::Figure {
        title: title.clone(),
        note,
        ..fig
    };
    let names = [
        format!("{}.svg", f.id),
        format!("{}.png", f.id),
        format!("{}.csv", f.id),
    ];
    let (svg, png, csv) = (chart::svg(&fig)?, chart::png(&fig)?, table.csv());
    let paths: Vec<std::path::PathBuf> = names.iter().map(|n| dir.join(n)).collect();
    files::write_files_atomic(&[
        (&paths[0], svg.as_bytes()),
        (&paths[1], &png),
        (&paths[2], csv.as_bytes()),
    ])?;
    let references = match (&f.study, f.cases.is_empty()) {
        (Some((number, _)), true) => vec![format!("Figure {number}")],
        _ => f.cases.clone(),
    };
    Ok(Written {
        id: f.id.clone(),
        title,
        files: names.to_vec(),
        about,
        references,
    })
}

fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn index_html(written: &[Written], cases: &[Case]) -> String {
    let mut o = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>railstab: the report's figures</title>\n<style>\nbody { font-family: sans-serif; margin: 2em; max-width: 1500px; }\nsection { display: flex; gap: 2em; margin-bottom: 3em; border-top: 1px solid #ccc; padding-top: 1em; }\nsection img { width: 900px; max-width: 60vw; border: 1px solid #ddd; }\ntable { border-collapse: collapse; font-size: 90%; }\ntd, th { border: 1px solid #ccc; padding: 0.3em 0.5em; vertical-align: top; text-align: left; }\n</style>\n</head>\n<body>\n<h1>Figures of FRA/ORD-77/36 reproduced by railstab</h1>\n<p>Each figure is computed from the built-in models and parameter sets (nothing tuned); beside it the report's numbers for the cases it shows, from <code>railstab reproduce</code>. Files: SVG (shown), PNG and CSV (the data).</p>\n",
    );
    for w in written {
        let _ = writeln!(o, "<section id=\"{}\">", html_escape(&w.id));
        let svg = w.files.iter().find(|f| f.ends_with(".svg"));
        if let Some(svg) = svg {
            let _ = writeln!(
                o,
                "<div><img src=\"{}\" alt=\"{}\"></div>",
                html_escape(svg),
                html_escape(&w.title)
            );
        }
        let _ = writeln!(o, "<div>\n<h2>{}</h2>", html_escape(&w.title));
        let _ = writeln!(o, "<p>{}</p>", html_escape(&w.about));
        let links: Vec<String> = w
            .files
            .iter()
            .map(|f| format!("<a href=\"{0}\">{0}</a>", html_escape(f)))
            .collect();
        let _ = writeln!(o, "<p>{}</p>", links.join(" · "));
        let rel: Vec<&Case> = cases
            .iter()
            .filter(|c| {
                w.references.iter().any(|r| {
                    c.id == *r
                        || c.reference.contains(r.as_str())
                        || c.quantity.ends_with(r.as_str())
                })
            })
            .collect();
        if !rel.is_empty() {
            o.push_str(
                "<table>\n<tr><th>case</th><th>report</th><th>railstab</th><th>verdict</th></tr>\n",
            );
            for c in rel {
                let _ = writeln!(
                    o,
                    "<tr><td>{} ({})</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                    html_escape(&c.quantity),
                    html_escape(&c.reference),
                    html_escape(&c.report),
                    html_escape(&c.ours),
                    html_escape(c.verdict.as_str())
                );
            }
            o.push_str("</table>\n");
        }
        o.push_str("</div>\n</section>\n");
    }
    o.push_str("</body>\n</html>\n");
    o
}

/// Writes the figure set into `dir` (created if missing) as one step: a failure
/// midway leaves `dir` as it was (`output::files::write_dir_atomic`). Returns the list of
/// files written, one per line.
pub fn write_all(dir: &Path) -> Result<String, Error> {
    let files = files::write_dir_atomic(dir, write_into)?;
    let mut o = String::new();
    for f in files {
        let _ = writeln!(o, "{}", dir.join(f).display());
    }
    Ok(o)
}

/// Writes the figure set into `dir` (a staging directory); the file names written.
fn write_into(dir: &Path) -> Result<Vec<String>, Error> {
    use rayon::prelude::*;
    let ctx = Ctx::new(decl::decls());
    // The figures in parallel (each writes its own files), taken from a
    // queue by whichever thread is free: first the continuations
    // (`limit-cycles`, from seconds to most of a minute each, against a few
    // seconds for any other command), the largest model first, so that none
    // ends the run alone; the results kept in declaration order, and the
    // first error in that order is the one reported.
    let figures = &ctx.decls.figures;
    let weight = |i: usize| {
        let c = &figures[i].command;
        match (c.first().map(String::as_str), c.get(1)) {
            (Some("limit-cycles"), Some(m)) => 1 + crate::model::find(m).map_or(0, |m| m.n()),
            _ => 0,
        }
    };
    let mut order: Vec<usize> = (0..figures.len()).collect();
    order.sort_by_key(|&i| std::cmp::Reverse(weight(i)));
    let mut drawn: Vec<(usize, Result<Option<Written>, Error>)> = order
        .into_iter()
        .par_bridge()
        .map(|i| (i, draw(dir, &figures[i], &ctx)))
        .collect();
    drawn.sort_by_key(|x| x.0);
    let drawn = drawn.into_iter().map(|x| x.1);
    let mut written = Vec::new();
    for w in drawn {
        written.extend(w?);
    }
    let mut cases = Vec::new();
    reproduce::evaluate_each(&ctx, |c| {
        cases.push(c);
        Ok(())
    })?;
    files::write_atomic(
        &dir.join("index.html"),
        index_html(&written, &cases).as_bytes(),
    )?;
    let mut names: Vec<String> = written.iter().flat_map(|w| w.files.clone()).collect();
    names.push("index.html".into());
    Ok(names)
}

//! `railstab reproduce`: the report's cases, declared in src/report/cases.txt,
//! worked out ([`super::eval`]) and shown beside the report's figures, as text
//! or JSON; the one renderer of a case. Nothing is tuned: every value comes from
//! a model file and a parameter set with provenance; where a figure does not
//! follow, the hypotheses tested are model variants, other sets or parameter
//! changes declared with the case, and their results are shown beside it.
//!
//! The text streams: what is compared first (the cases per chapter, from the
//! declarations), then each case as soon as it and the ones before it are
//! computed (in parallel, each critical-speed search done once), then the tally.

use std::fmt::Write as _;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;

use serde_json::{Value, json};

use crate::Error;
use crate::output::table::{Cell, Column, Table};
use crate::report::decl::{self, Decls};
use crate::report::eval::{self, Ctx};

pub use crate::report::decl::Verdict;
/// A case worked out.
pub use crate::report::eval::Outcome as Case;

/// Works out every case on every core (rayon's threads, each taking the next
/// case in order), handing each to `done` in the declarations' order as soon as
/// it and the cases before it are computed. The first error in case order stops
/// it.
pub fn evaluate_each(
    ctx: &Ctx,
    mut done: impl FnMut(Case) -> Result<(), Error>,
) -> Result<(), Error> {
    let cases = &ctx.decls.cases;
    let next = AtomicUsize::new(0);
    let stop = || next.store(cases.len(), Ordering::SeqCst);
    let (tx, rx) = mpsc::channel::<(usize, Result<Case, Error>)>();
    let workers = rayon::current_num_threads().clamp(1, cases.len().max(1));
    std::thread::scope(|s| {
        let next = &next;
        s.spawn(move || {
            rayon::scope(|rs| {
                for _ in 0..workers {
                    let tx = tx.clone();
                    rs.spawn(move |_| {
                        loop {
                            let i = next.fetch_add(1, Ordering::SeqCst);
                            if i >= cases.len() {
                                break;
                            }
                            let r = eval::evaluate(ctx, &cases[i]);
                            let failed = r.is_err();
                            if tx.send((i, r)).is_err() || failed {
                                next.store(cases.len(), Ordering::SeqCst);
                                break;
                            }
                        }
                    });
                }
            })
        });
        // Results in case order, on this thread, while the workers compute.
        let mut waiting: Vec<Option<Result<Case, Error>>> =
            (0..cases.len()).map(|_| None).collect();
        let mut at = 0;
        for (i, r) in rx.iter() {
            waiting[i] = Some(r);
            while let Some(r) = waiting.get_mut(at).and_then(Option::take) {
                at += 1;
                if let Err(e) = r.and_then(&mut done) {
                    stop();
                    return Err(e);
                }
            }
        }
        Ok(())
    })
}

/// Every case, in the declarations' order.
pub fn all_cases() -> Result<Vec<Case>, Error> {
    let ctx = Ctx::new(decl::decls());
    let mut out = Vec::new();
    evaluate_each(&ctx, |c| {
        out.push(c);
        Ok(())
    })?;
    Ok(out)
}

pub fn cases_json(cases: &[Case]) -> Value {
    json!({
        "cases": cases.iter().map(|c| json!({
            "id": c.id, "reference": c.reference, "quantity": c.quantity, "report": c.report, "ours": c.ours,
            "difference": c.difference, "tolerance": c.tolerance, "verdict": c.verdict.as_str(),
            "hypotheses": c.hypotheses.iter().map(|(name, result)| json!({"name": name, "result": result})).collect::<Vec<_>>(),
            "note": c.note,
        })).collect::<Vec<_>>(),
    })
}

/// `reproduce --json`'s document: [`cases_json`] pretty-printed, one line feed.
pub fn json_text(cases: &[Case]) -> String {
    format!(
        "{}\n",
        serde_json::to_string_pretty(&cases_json(cases)).expect("json")
    )
}

/// What is compared: the cases per chapter, from the declarations.
pub fn summary(d: &Decls) -> String {
    let mut t = Table::new(vec![
        Column::plain("chapter"),
        Column::plain("cases"),
        Column::plain("models and tables"),
    ]);
    for ch in &d.chapters {
        let n = d.cases.iter().filter(|c| c.chapter == ch.number).count();
        let what = ch
            .title
            .split_once(": ")
            .map_or(ch.title.as_str(), |(_, w)| w);
        t.push(vec![Cell::Int(ch.number.into()), n.into(), what.into()]);
    }
    format!(
        "railstab reproduce: the report (FRA/ORD-77/36) beside railstab, case by case\n\n{} cases, each the report's value beside ours with the printed parameters, the difference against the report's reading precision, and the hypotheses tested:\n{}\n",
        d.cases.len(),
        t.text()
    )
}

/// One case as text, headed by its chapter's title when it opens one.
pub fn case_text(d: &Decls, c: &Case, previous_chapter: Option<u8>) -> String {
    let mut o = String::new();
    if previous_chapter != Some(c.chapter) {
        let title = d.chapter(c.chapter).map_or("", |ch| ch.title.as_str());
        let _ = writeln!(o, "{title}\n");
    }
    let _ = writeln!(
        o,
        "[{}] {} ({})",
        c.verdict.as_str(),
        c.quantity,
        c.reference
    );
    let _ = writeln!(o, "    report:     {}", c.report);
    let _ = writeln!(o, "    railstab:   {}", c.ours);
    let _ = writeln!(
        o,
        "    difference: {} (tolerance {})",
        c.difference, c.tolerance
    );
    for (name, result) in &c.hypotheses {
        let _ = writeln!(o, "    hypothesis {name}: {result}");
    }
    if !c.note.is_empty() {
        let _ = writeln!(o, "    note: {}", c.note);
    }
    let _ = writeln!(o);
    o
}

/// The verdicts counted.
pub fn tally(cases: &[Case]) -> String {
    let n = |v: Verdict| cases.iter().filter(|c| c.verdict == v).count();
    format!(
        "{} cases: {} reproduced, {} explained by a hypothesis, {} answered, {} not reproduced (each with its hypotheses above)\n",
        cases.len(),
        n(Verdict::Reproduced),
        n(Verdict::Explained),
        n(Verdict::Answered),
        n(Verdict::NotReproduced)
    )
}

/// The whole text, as `reproduce` streams it.
pub fn cases_text(cases: &[Case]) -> String {
    let d = decl::decls();
    let mut o = summary(d);
    let mut chapter = None;
    for c in cases {
        o.push_str(&case_text(d, c, chapter));
        chapter = Some(c.chapter);
    }
    o.push_str(&tally(cases));
    o
}

/// `reproduce`: the text streamed to `out` (or, with `json`, one JSON document
/// once every case is computed).
pub fn stream(json: bool, out: &mut dyn std::io::Write) -> Result<(), Error> {
    let d = decl::decls();
    let ctx = Ctx::new(d);
    if json {
        let mut cases = Vec::new();
        evaluate_each(&ctx, |c| {
            cases.push(c);
            Ok(())
        })?;
        return crate::output::files::write_stdout(out, json_text(&cases).as_bytes());
    }
    crate::output::files::write_stdout(out, summary(d).as_bytes())?;
    let mut cases: Vec<Case> = Vec::new();
    evaluate_each(&ctx, |c| {
        let text = case_text(d, &c, cases.last().map(|p| p.chapter));
        cases.push(c);
        crate::output::files::write_stdout(out, text.as_bytes())
    })?;
    crate::output::files::write_stdout(out, tally(&cases).as_bytes())
}

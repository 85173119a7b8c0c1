//! Transcriptions of the report's matrix tables (Tables A.1, B.1, C.1), kept in
//! `appendix/` for the audit. A transcription is never an input of the
//! derivation; it is what the derived matrices are compared with.
//!
//! Format: `#` comments; header lines `table NAME`, `model NAME`,
//! `coordinates c1 c2 …`; then one element a line,
//! `m11 | expression | page | OCR text | note` (`m10,11` past index 9; the
//! expression `missing` for an element this copy lacks).

use crate::diag::{Diagnostic, Span};
use crate::expr::Expr;

#[derive(Clone, Debug)]
pub struct Entry {
    /// 'M', 'C' or 'K'.
    pub matrix: char,
    /// 0-based row and column.
    pub row: usize,
    pub col: usize,
    /// `None` when the element is missing from this copy.
    pub expr: Option<Expr>,
    pub printed: String,
    pub page: String,
    pub ocr: String,
    pub note: String,
    pub line: usize,
}

#[derive(Clone, Debug)]
pub struct Table {
    pub name: String,
    pub model: String,
    pub coordinates: Vec<String>,
    pub entries: Vec<Entry>,
}

fn parse_element(name: &str) -> Option<(char, usize, usize)> {
    let mut chars = name.chars();
    let m = chars.next()?.to_ascii_uppercase();
    if !"MCK".contains(m) {
        return None;
    }
    let rest: String = chars.collect();
    let digits: Vec<char> = rest.chars().collect();
    let (i, j) = if let Some((a, b)) = rest.split_once(',') {
        (a.parse::<usize>().ok()?, b.parse::<usize>().ok()?)
    } else if digits.len() == 2 && digits.iter().all(char::is_ascii_digit) {
        (
            digits[0].to_digit(10)? as usize,
            digits[1].to_digit(10)? as usize,
        )
    } else {
        return None;
    };
    (i >= 1 && j >= 1).then(|| (m, i - 1, j - 1))
}

/// Parses a transcription; `symbols` are the parameter names expressions may use.
pub fn parse(file: &str, text: &str, symbols: &[&str]) -> Result<Table, Vec<Diagnostic>> {
    let mut t = Table {
        name: String::new(),
        model: String::new(),
        coordinates: Vec::new(),
        entries: Vec::new(),
    };
    let mut diags = Vec::new();
    for (ln, raw) in text.lines().enumerate() {
        let line = ln + 1;
        let l = raw.trim();
        if l.is_empty() || l.starts_with('#') {
            continue;
        }
        let span = |col: usize| Span {
            file: file.to_string(),
            line,
            col,
        };
        if let Some(v) = l.strip_prefix("table ") {
            t.name = v.trim().to_string();
            continue;
        }
        if let Some(v) = l.strip_prefix("model ") {
            t.model = v.trim().to_string();
            continue;
        }
        if let Some(v) = l.strip_prefix("coordinates ") {
            t.coordinates = v.split_whitespace().map(str::to_string).collect();
            continue;
        }
        let fields: Vec<&str> = l.split(" | ").map(str::trim).collect();
        if fields.len() < 4 {
            diags.push(Diagnostic::new(
                span(1),
                format!(
                    "found {} field(s), expected `element | expression | page | OCR text | note`",
                    fields.len()
                ),
            ));
            continue;
        }
        let Some((matrix, row, col)) = parse_element(fields[0]) else {
            diags.push(Diagnostic::new(
                span(1),
                format!(
                    "found `{}`, expected an element name such as m11, c23 or k10,11",
                    fields[0]
                ),
            ));
            continue;
        };
        let expr = if fields[1] == "missing" {
            None
        } else {
            match crate::model::parse_expression(file, line, fields[1], symbols) {
                Ok(e) => Some(e),
                Err(d) => {
                    diags.extend(d);
                    continue;
                }
            }
        };
        t.entries.push(Entry {
            matrix,
            row,
            col,
            expr,
            printed: fields[1].to_string(),
            page: fields[2].to_string(),
            ocr: fields[3].to_string(),
            note: fields.get(4).map(|s| s.to_string()).unwrap_or_default(),
            line,
        });
    }
    if diags.is_empty() { Ok(t) } else { Err(diags) }
}

/// How one element of a derived model compares with its transcription.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Status {
    Match,
    Mismatch,
    /// Derived, but zero (not printed) in the table.
    DerivedOnly,
    /// Printed in the table, zero in the derivation.
    AppendixOnly,
    /// Printed but lost from this copy.
    MissingInSource,
}

impl Status {
    pub fn as_str(&self) -> &'static str {
        match self {
            Status::Match => "match",
            Status::Mismatch => "mismatch",
            Status::DerivedOnly => "derived only",
            Status::AppendixOnly => "appendix only",
            Status::MissingInSource => "missing in source",
        }
    }
}

#[derive(Clone, Debug)]
pub struct Compared {
    pub matrix: char,
    pub row: usize,
    pub col: usize,
    pub status: Status,
    pub derived: Expr,
    /// The table's element after the row scale (None where missing or absent).
    pub appendix: Option<Expr>,
    pub note: String,
}

/// The comparison of one derived model with one table.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// Per row: the factor the derived row is multiplied by to stand as printed.
    pub row_scale: Vec<crate::expr::Rational>,
    pub elements: Vec<Compared>,
}

/// Compares derived M, C, K with a transcription element by element (exact,
/// canonical equality), after finding for each row the constant factor (from 1,
/// 2, 1/2 and their negatives) under which most of its elements agree: the
/// report writes some rows as multiples of the Lagrange rows.
pub fn compare(d: &crate::derive::Derived, table: &Table) -> Comparison {
    use crate::expr::Rational;
    use std::collections::BTreeMap;
    let n = table.coordinates.len();
    let mats = [('M', &d.m), ('C', &d.c), ('K', &d.k)];
    let printed: BTreeMap<(char, usize, usize), &Entry> = table
        .entries
        .iter()
        .map(|e| ((e.matrix, e.row, e.col), e))
        .collect();
    let candidates = [
        Rational::ONE,
        Rational::int(2),
        Rational::new(1, 2),
        -Rational::ONE,
        Rational::int(-2),
        Rational::new(-1, 2),
    ];
    let mut row_scale = vec![Rational::ONE; n];
    for (i, scale) in row_scale.iter_mut().enumerate() {
        let mut best = (0usize, Rational::ONE);
        for f in candidates {
            let hits = mats
                .iter()
                .flat_map(|(name, m)| {
                    m.iter()
                        .filter(move |((r, _), _)| *r == i)
                        .map(move |((_, c), e)| (*name, *c, e))
                })
                .filter(|(name, c, e)| {
                    printed.get(&(*name, i, *c)).and_then(|p| p.expr.as_ref()) == Some(&e.scale(f))
                })
                .count();
            if hits > best.0 {
                best = (hits, f);
            }
        }
        *scale = best.1;
    }
    let mut keys: Vec<(char, usize, usize)> = printed.keys().copied().collect();
    for (name, m) in mats {
        keys.extend(m.keys().map(|(r, c)| (name, *r, *c)));
    }
    let order = |m: char| "MCK".find(m).unwrap_or(3);
    keys.sort_by_key(|k| (order(k.0), k.1, k.2));
    keys.dedup();
    let mut elements = Vec::new();
    for (name, r, c) in keys {
        let m = mats.iter().find(|x| x.0 == name).expect("M, C or K").1;
        let derived = m
            .get(&(r, c))
            .map(|e| e.scale(row_scale[r]))
            .unwrap_or_default();
        let entry = printed.get(&(name, r, c));
        let (status, appendix) = match entry {
            None => (Status::DerivedOnly, None),
            Some(e) => match &e.expr {
                None => (Status::MissingInSource, None),
                Some(x) if derived.is_zero() => (Status::AppendixOnly, Some(x.clone())),
                Some(x) if *x == derived => (Status::Match, Some(x.clone())),
                Some(x) => (Status::Mismatch, Some(x.clone())),
            },
        };
        elements.push(Compared {
            matrix: name,
            row: r,
            col: c,
            status,
            derived,
            appendix,
            note: entry.map(|e| e.note.clone()).unwrap_or_default(),
        });
    }
    Comparison {
        row_scale,
        elements,
    }
}

/// A side-by-side listing of a comparison, in the report's notation.
pub fn side_by_side(
    model: &crate::model::Model,
    d: &crate::derive::Derived,
    table: &Table,
    file: &str,
    cmp: &Comparison,
) -> String {
    use crate::expr::to_report_text;
    let spell = |s: &str| crate::emit::spell(model, s);
    let mut out = format!(
        "# {}\n# Derived: models/{}; transcription: {file}\n\n",
        crate::emit::HEADER,
        model.file
    );
    out.push_str(&format!(
        "{} AGAINST TABLE {} (as transcribed)\n\n",
        d.name, table.name
    ));
    let scaled: Vec<String> = cmp
        .row_scale
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.is_one())
        .map(|(i, s)| format!("row {} ({}) × {s}", i + 1, model.coords[i].name))
        .collect();
    out.push_str(&format!(
        "Row scales (derived row × factor = printed row): {}\n",
        if scaled.is_empty() {
            "none".to_string()
        } else {
            scaled.join(", ")
        }
    ));
    let count = |s: Status| cmp.elements.iter().filter(|e| e.status == s).count();
    out.push_str(&format!(
        "Counts: {} match, {} mismatch, {} derived only, {} appendix only, {} missing in source\n",
        count(Status::Match),
        count(Status::Mismatch),
        count(Status::DerivedOnly),
        count(Status::AppendixOnly),
        count(Status::MissingInSource)
    ));
    for e in &cmp.elements {
        let name = crate::emit::element_name(e.matrix, e.row, e.col);
        out.push_str(&format!(
            "\n{name} [{}]\n  derived:   {}\n",
            e.status.as_str(),
            to_report_text(&e.derived, &spell)
        ));
        if let Some(a) = &e.appendix {
            out.push_str(&format!(
                "  Table {}: {}\n",
                table.name,
                to_report_text(a, &spell)
            ));
            if e.status == Status::Mismatch {
                let diff = e.derived.sub(a);
                out.push_str(&format!(
                    "  derived - table: {}\n",
                    to_report_text(&diff, &spell)
                ));
            }
        }
        if !e.note.is_empty() {
            out.push_str(&format!("  note: {}\n", e.note));
        }
    }
    out
}

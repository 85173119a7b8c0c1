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
    let (i, j) = if let Some((a, b)) = rest.split_once(',') {
        (a.parse::<usize>().ok()?, b.parse::<usize>().ok()?)
    } else if rest.len() == 2 {
        (rest[..1].parse().ok()?, rest[1..].parse().ok()?)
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

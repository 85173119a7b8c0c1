//! Tables: named columns with units, and rows of typed cells, rendered to CSV,
//! JSON and aligned text. Every data file and data listing railstab writes is a
//! [`Table`]; nothing is written as CSV and parsed back. Knows no model and no
//! physics.

use serde_json::{Map, Value, json};

/// A column: its name as it heads a CSV (`speed_mph`, `frequency_hz`) and the
/// unit of its values, if it has one (`mph`, `Hz`, `1/s`).
#[derive(Clone, Debug, PartialEq)]
pub struct Column {
    pub name: String,
    pub unit: Option<String>,
}

impl Column {
    pub fn new(name: impl Into<String>, unit: Option<&str>) -> Column {
        Column {
            name: name.into(),
            unit: unit.map(str::to_string),
        }
    }
    /// A column without a unit (names, kinds, flags, counts).
    pub fn plain(name: impl Into<String>) -> Column {
        Column::new(name, None)
    }
}

/// One value of a table.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    Num(f64),
    Int(i64),
    Text(String),
    Bool(bool),
    /// No value (a point without a crossing, a mode without a frequency).
    Empty,
}

impl From<f64> for Cell {
    fn from(x: f64) -> Cell {
        Cell::Num(x)
    }
}
impl From<Option<f64>> for Cell {
    fn from(x: Option<f64>) -> Cell {
        x.map_or(Cell::Empty, Cell::Num)
    }
}
impl From<usize> for Cell {
    fn from(x: usize) -> Cell {
        Cell::Int(x as i64)
    }
}
impl From<bool> for Cell {
    fn from(x: bool) -> Cell {
        Cell::Bool(x)
    }
}
impl From<&str> for Cell {
    fn from(x: &str) -> Cell {
        Cell::Text(x.to_string())
    }
}
impl From<String> for Cell {
    fn from(x: String) -> Cell {
        Cell::Text(x)
    }
}

impl Cell {
    /// The cell as text: numbers as Rust prints them (the shortest form that reads
    /// back to the same value), nothing for an empty cell.
    pub fn text(&self) -> String {
        match self {
            Cell::Num(x) => x.to_string(),
            Cell::Int(x) => x.to_string(),
            Cell::Text(s) => s.clone(),
            Cell::Bool(b) => b.to_string(),
            Cell::Empty => String::new(),
        }
    }

    /// The cell in JSON: a number, a string, a boolean, or null (empty, and numbers
    /// that are not finite, which JSON cannot hold).
    pub fn json(&self) -> Value {
        match self {
            Cell::Num(x) => serde_json::Number::from_f64(*x).map_or(Value::Null, Value::Number),
            Cell::Int(x) => json!(x),
            Cell::Text(s) => json!(s),
            Cell::Bool(b) => json!(b),
            Cell::Empty => Value::Null,
        }
    }
}

/// A CSV field: quoted (with inner quotes doubled) when it holds a comma, a quote
/// or a line break.
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Named columns and rows of cells, one cell per column.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    pub columns: Vec<Column>,
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    pub fn new(columns: Vec<Column>) -> Table {
        Table {
            columns,
            rows: Vec::new(),
        }
    }

    /// Adds a row; it must have one cell per column.
    pub fn push(&mut self, row: Vec<Cell>) {
        assert_eq!(
            row.len(),
            self.columns.len(),
            "a table row needs one cell per column"
        );
        self.rows.push(row);
    }

    /// CSV: a header of the column names, then one record per row (LF endings).
    pub fn csv(&self) -> String {
        let mut o = String::new();
        let line = |cells: Vec<String>| cells.join(",") + "\n";
        o.push_str(&line(
            self.columns.iter().map(|c| csv_field(&c.name)).collect(),
        ));
        for r in &self.rows {
            o.push_str(&line(r.iter().map(|c| csv_field(&c.text())).collect()));
        }
        o
    }

    /// JSON: `{"columns": [names], "units": [unit or null], "rows": [{name: value}]}`.
    pub fn json(&self) -> Value {
        let rows: Vec<Value> = self
            .rows
            .iter()
            .map(|r| {
                let mut m = Map::new();
                for (c, v) in self.columns.iter().zip(r) {
                    m.insert(c.name.clone(), v.json());
                }
                Value::Object(m)
            })
            .collect();
        json!({
            "columns": self.columns.iter().map(|c| c.name.as_str()).collect::<Vec<_>>(),
            "units": self.columns.iter().map(|c| c.unit.as_deref()).collect::<Vec<_>>(),
            "rows": rows,
        })
    }

    /// Aligned text: a header (each column's name, with its unit in brackets), then
    /// the rows; numbers right-aligned, text left-aligned.
    pub fn text(&self) -> String {
        let head: Vec<String> = self
            .columns
            .iter()
            .map(|c| match &c.unit {
                Some(u) => format!("{} [{u}]", c.name),
                None => c.name.clone(),
            })
            .collect();
        let cells: Vec<Vec<String>> = self
            .rows
            .iter()
            .map(|r| r.iter().map(Cell::text).collect())
            .collect();
        let width: Vec<usize> = (0..self.columns.len())
            .map(|j| {
                cells
                    .iter()
                    .map(|r| r[j].chars().count())
                    .chain([head[j].chars().count()])
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        let numeric = |j: usize| {
            self.rows
                .iter()
                .all(|r| matches!(r[j], Cell::Num(_) | Cell::Int(_) | Cell::Empty))
                && !self.rows.is_empty()
        };
        let pad = |s: &str, j: usize, right: bool| {
            let fill = " ".repeat(width[j] - s.chars().count());
            if right {
                format!("{fill}{s}")
            } else {
                format!("{s}{fill}")
            }
        };
        let mut o = String::new();
        let last = self.columns.len().saturating_sub(1);
        let mut line = |row: &[String], header: bool| {
            let parts: Vec<String> = row
                .iter()
                .enumerate()
                .map(|(j, s)| {
                    let right = !header && numeric(j);
                    if j == last && !right {
                        s.clone()
                    } else {
                        pad(s, j, right)
                    }
                })
                .collect();
            o.push_str(parts.join("  ").trim_end());
            o.push('\n');
        };
        line(&head, true);
        for r in &cells {
            line(r, false);
        }
        o
    }
}

//! The report's cases and figures as declared in src/report/cases.txt, read
//! once: the file's blocks and fields, with templates (`like NAME`) and their
//! `given` words substituted (`$word`), and every expression and text parsed
//! ([`super::lang`]). What the fields mean is [`super::eval`]'s (cases) and
//! [`super::figures`]'s (figures); the file's own comments document its syntax.

use std::collections::BTreeMap;
use std::sync::OnceLock;

use crate::Error;
use crate::model::params::Override;
use crate::report::lang::{self, Expr, Template};

/// The declarations, compiled in.
pub const SOURCE: &str = include_str!("cases.txt");

/// A verdict: whether our value agrees with the report's within the stated tolerance.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Verdict {
    Reproduced,
    /// Not reproduced with the printed parameters, but reproduced under a named
    /// hypothesis about the report's own runs (shown with the case).
    Explained,
    NotReproduced,
    /// A question the report leaves open, answered with evidence.
    Answered,
}

impl Verdict {
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Reproduced => "reproduced",
            Verdict::Explained => "explained by a hypothesis",
            Verdict::NotReproduced => "not reproduced",
            Verdict::Answered => "answered",
        }
    }
    fn parse(text: &str) -> Option<Verdict> {
        [
            Verdict::Reproduced,
            Verdict::Explained,
            Verdict::NotReproduced,
            Verdict::Answered,
        ]
        .into_iter()
        .find(|v| v.as_str() == text || v.as_str().starts_with(&format!("{text} ")))
    }
}

#[derive(Clone, Debug)]
pub struct Chapter {
    pub number: u8,
    pub title: String,
    /// The parameter set of runs that name none.
    pub set: Option<String>,
    /// The speed range (mph) of runs that give none.
    pub speeds: Option<(f64, f64)>,
}

/// What a hypothesis changes in the case's runs (or values).
#[derive(Clone, Debug)]
pub enum Change {
    /// Every run's model becomes its variant (`variant consistent`).
    Variant(String),
    /// Runs with this set use that one (`set mft -> rbt`).
    Set(String, String),
    /// Runs of this model use that one (`model vehicle_23dof -> vehicle_19dof`).
    Model(String, String),
    /// Parameter changes added to every run whose model has the parameter
    /// (`k_ax*=1000`: the axles made rigid where they can twist).
    Overrides(Vec<Override>),
    /// A value of the case declared anew (`let uniform = critical(…)`).
    Let(String, Expr),
}

#[derive(Clone, Debug)]
pub struct Hypothesis {
    pub key: String,
    /// Computed (other fields may refer to it as `key.value`) but not shown.
    pub hidden: bool,
    pub changes: Vec<Change>,
    pub name: Template,
    pub result: Template,
}

#[derive(Clone, Debug)]
pub struct Case {
    pub id: String,
    pub chapter: u8,
    pub reference: Template,
    pub quantity: Template,
    pub report: Template,
    pub tolerance: Template,
    /// Named values, in declaration order.
    pub lets: Vec<(String, Expr)>,
    pub reproduced: Option<Expr>,
    pub explained: Option<Expr>,
    /// A fixed verdict (`verdict answered`) instead of the two conditions.
    pub verdict: Option<Verdict>,
    pub ours: Template,
    pub difference: Template,
    pub hypotheses: Vec<Hypothesis>,
    /// The note, and the verdict it is shown for (always when None).
    pub note: Option<(Option<Verdict>, Template)>,
    /// The words a template was filled with (`given name = …`).
    pub givens: BTreeMap<String, String>,
    pub set: Option<String>,
    pub speeds: Option<(f64, f64)>,
}

#[derive(Clone, Debug)]
pub struct Figure {
    pub id: String,
    /// The command line that computes it, as a user would type it after `railstab`.
    pub command: Vec<String>,
    pub title: Option<Template>,
    pub note: Option<Template>,
    pub about: Option<Template>,
    /// Curve names replacing the command's, in order.
    pub curves: Vec<Template>,
    /// The cases it shows: an id, a part of a reference, or the end of a quantity.
    pub cases: Vec<String>,
    /// A parameter study: the figure's number and its axis in words.
    pub study: Option<(String, String)>,
    /// (set, label) of each curve group.
    pub sets: Vec<(String, String)>,
    /// The model whose critical speed is drawn dashed beside each group.
    pub reference: Option<String>,
    /// Its legend when the figure is no parameter study.
    pub reference_label: Option<String>,
    pub x_label: Option<Template>,
    /// One curve per set, the sets differing in this parameter only.
    pub family_from_sets: Option<String>,
    /// Each set marked at its own value of the varied parameter.
    pub marks: bool,
}

#[derive(Clone, Debug)]
pub struct Decls {
    pub chapters: Vec<Chapter>,
    pub cases: Vec<Case>,
    pub figures: Vec<Figure>,
}

impl Decls {
    pub fn chapter(&self, n: u8) -> Option<&Chapter> {
        self.chapters.iter().find(|c| c.number == n)
    }
    pub fn case(&self, id: &str) -> Option<&Case> {
        self.cases.iter().find(|c| c.id == id)
    }
    pub fn figure(&self, id: &str) -> Option<&Figure> {
        self.figures.iter().find(|f| f.id == id)
    }
}

/// The compiled-in declarations (a malformed file is a bug, caught by the tests).
pub fn decls() -> &'static Decls {
    static D: OnceLock<Decls> = OnceLock::new();
    D.get_or_init(|| read(SOURCE).unwrap_or_else(|e| panic!("src/report/cases.txt: {e}")))
}

/// One line of the file and the lines indented under it.
#[derive(Clone, Debug)]
struct Node {
    line: usize,
    text: String,
    children: Vec<Node>,
}

impl Node {
    fn key(&self) -> (&str, &str) {
        match self.text.split_once(char::is_whitespace) {
            Some((k, r)) => (k, r.trim()),
            None => (self.text.as_str(), ""),
        }
    }
    /// The line's value and the lines under it, joined by spaces.
    fn value(&self) -> String {
        let mut parts = vec![self.key().1.to_string()];
        parts.extend(self.children.iter().map(Node::flat));
        parts
            .into_iter()
            .filter(|p| !p.is_empty())
            .collect::<Vec<_>>()
            .join(" ")
    }
    fn flat(&self) -> String {
        let mut parts = vec![self.text.clone()];
        parts.extend(self.children.iter().map(Node::flat));
        parts.join(" ")
    }
    fn substitute(&mut self, givens: &BTreeMap<String, String>) -> Result<(), Error> {
        self.text =
            substitute(&self.text, givens).map_err(|e| e.at(format!("line {}", self.line)))?;
        for c in &mut self.children {
            c.substitute(givens)?;
        }
        Ok(())
    }
}

/// Replaces each `$word` by its given.
fn substitute(text: &str, givens: &BTreeMap<String, String>) -> Result<String, Error> {
    let mut out = String::new();
    let mut rest = text;
    while let Some(k) = rest.find('$') {
        out.push_str(&rest[..k]);
        let after = &rest[k + 1..];
        let end = after
            .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .unwrap_or(after.len());
        let word = &after[..end];
        let value = givens
            .get(word)
            .ok_or_else(|| Error::new(format!("`${word}` is not given")))?;
        out.push_str(value);
        rest = &after[end..];
    }
    out.push_str(rest);
    Ok(out)
}

fn tree(text: &str) -> Result<Vec<Node>, Error> {
    let mut roots: Vec<Node> = Vec::new();
    // The open nodes, with their indentation.
    let mut stack: Vec<(usize, Node)> = Vec::new();
    fn close(stack: &mut Vec<(usize, Node)>, roots: &mut Vec<Node>, indent: usize) {
        while stack.last().is_some_and(|(i, _)| *i >= indent) {
            let (_, n) = stack.pop().expect("open node");
            match stack.last_mut() {
                Some((_, parent)) => parent.children.push(n),
                None => roots.push(n),
            }
        }
    }
    for (k, raw) in text.lines().enumerate() {
        let trimmed = raw.trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        if raw.contains('\t') {
            return Err(Error::new(format!(
                "line {}: a tab (indent with spaces)",
                k + 1
            )));
        }
        let indent = raw.len() - raw.trim_start().len();
        close(&mut stack, &mut roots, indent);
        stack.push((
            indent,
            Node {
                line: k + 1,
                text: trimmed.to_string(),
                children: vec![],
            },
        ));
    }
    close(&mut stack, &mut roots, 0);
    Ok(roots)
}

fn range(text: &str) -> Result<(f64, f64), Error> {
    let bad = || Error::new(format!("bad range `{text}` (expected LO..HI in mph)"));
    let (a, b) = text.split_once("..").ok_or_else(bad)?;
    Ok((
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    ))
}

fn expr(text: &str, line: usize) -> Result<Expr, Error> {
    lang::parse(text).map_err(|e| e.at(format!("line {line}")))
}

fn template(text: &str, line: usize) -> Result<Template, Error> {
    Template::parse(text).map_err(|e| e.at(format!("line {line}")))
}

/// `NAME = rest` (a `let`, a `given`).
fn binding(text: &str, line: usize) -> Result<(String, String), Error> {
    let (n, v) = text
        .split_once('=')
        .ok_or_else(|| Error::new(format!("line {line}: expected NAME = …, found `{text}`")))?;
    Ok((n.trim().to_string(), v.trim().to_string()))
}

fn change(text: &str, line: usize) -> Result<Change, Error> {
    let (k, rest) = text.split_once(char::is_whitespace).unwrap_or((text, ""));
    let rest = rest.trim();
    let arrow = || -> Result<(String, String), Error> {
        let (a, b) = rest
            .split_once("->")
            .ok_or_else(|| Error::new(format!("line {line}: expected `A -> B` in `{text}`")))?;
        Ok((a.trim().to_string(), b.trim().to_string()))
    };
    Ok(match k {
        "variant" => Change::Variant(rest.to_string()),
        "set" => {
            let (a, b) = arrow()?;
            Change::Set(a, b)
        }
        "model" => {
            let (a, b) = arrow()?;
            Change::Model(a, b)
        }
        "let" => {
            let (n, e) = binding(rest, line)?;
            Change::Let(n, expr(&e, line)?)
        }
        _ => Change::Overrides(
            text.split(',')
                .map(|o| {
                    let o = o.trim();
                    match o.split_once("*=") {
                        Some(_) => Override::parse(&o.replacen("*=", "=", 1), true),
                        None => Override::parse(o, false),
                    }
                    .map_err(|e| e.at(format!("line {line}")))
                })
                .collect::<Result<_, _>>()?,
        ),
    })
}

/// Merges a template's fields with a case's: the case's replace the template's
/// of the same key, except `let` (by name), `hypothesis` (by key), `given` and
/// `curve`, which add to them.
fn merge(base: &[Node], own: &[Node]) -> Vec<Node> {
    let ident = |n: &Node| -> (String, String) {
        let (k, r) = n.key();
        match k {
            "let" | "given" => (
                k.to_string(),
                r.split('=').next().unwrap_or("").trim().into(),
            ),
            "hypothesis" => (
                k.to_string(),
                r.split_whitespace().next().unwrap_or("").into(),
            ),
            "curve" | "set" | "change" => (format!("{k}{}", n.line), String::new()),
            _ => (k.to_string(), String::new()),
        }
    };
    let mut out: Vec<Node> = base.to_vec();
    for n in own {
        let id = ident(n);
        match out.iter().position(|m| ident(m) == id) {
            Some(i) => out[i] = n.clone(),
            None => out.push(n.clone()),
        }
    }
    out
}

fn hypothesis(n: &Node) -> Result<Hypothesis, Error> {
    let (_, rest) = n.key();
    let mut words = rest.split_whitespace();
    let key = words
        .next()
        .ok_or_else(|| Error::new(format!("line {}: a hypothesis needs a key", n.line)))?
        .to_string();
    let hidden = words.next() == Some("hidden");
    let mut h = Hypothesis {
        key,
        hidden,
        changes: vec![],
        name: Template::default(),
        result: Template::default(),
    };
    for c in &n.children {
        let (k, _) = c.key();
        let v = c.value();
        match k {
            "change" => h.changes.push(change(&v, c.line)?),
            "name" => h.name = template(&v, c.line)?,
            "result" => h.result = template(&v, c.line)?,
            _ => {
                return Err(Error::new(format!(
                    "line {}: unknown hypothesis field `{k}`",
                    c.line
                )));
            }
        }
    }
    Ok(h)
}

fn case(
    id: &str,
    chapter: u8,
    fields: &[Node],
    givens: BTreeMap<String, String>,
) -> Result<Case, Error> {
    let mut c = Case {
        id: id.to_string(),
        chapter,
        reference: Template::default(),
        quantity: Template::default(),
        report: Template::default(),
        tolerance: Template::default(),
        lets: vec![],
        reproduced: None,
        explained: None,
        verdict: None,
        ours: Template::default(),
        difference: Template::default(),
        hypotheses: vec![],
        note: None,
        givens,
        set: None,
        speeds: None,
    };
    for n in fields {
        let (k, rest) = n.key();
        let v = n.value();
        let line = n.line;
        match k {
            "given" => {}
            "reference" => c.reference = template(&v, line)?,
            "quantity" => c.quantity = template(&v, line)?,
            "report" => c.report = template(&v, line)?,
            "tolerance" => c.tolerance = template(&v, line)?,
            "ours" => c.ours = template(&v, line)?,
            "difference" => c.difference = template(&v, line)?,
            "let" => {
                let (name, e) = binding(&v, line)?;
                c.lets.push((name, expr(&e, line)?));
            }
            "reproduced" => c.reproduced = Some(expr(&v, line)?),
            "explained" => c.explained = Some(expr(&v, line)?),
            "verdict" => {
                c.verdict = Some(
                    Verdict::parse(&v)
                        .ok_or_else(|| Error::new(format!("line {line}: unknown verdict `{v}`")))?,
                )
            }
            "hypothesis" => c.hypotheses.push(hypothesis(n)?),
            "note" => {
                let (when, text) = match rest.strip_prefix("if ") {
                    Some(w) => (
                        Some(Verdict::parse(w.trim()).ok_or_else(|| {
                            Error::new(format!("line {line}: unknown verdict `{w}`"))
                        })?),
                        n.children
                            .iter()
                            .map(Node::flat)
                            .collect::<Vec<_>>()
                            .join(" "),
                    ),
                    None => (None, v),
                };
                c.note = Some((when, template(&text, line)?));
            }
            "set" => c.set = Some(v),
            "speeds" => c.speeds = Some(range(&v).map_err(|e| e.at(format!("line {line}")))?),
            _ => return Err(Error::new(format!("line {line}: unknown case field `{k}`"))),
        }
    }
    if c.verdict.is_none() && c.reproduced.is_none() {
        return Err(Error::new(format!("case {id}: no `reproduced` condition")));
    }
    Ok(c)
}

fn figure(id: &str, fields: &[Node]) -> Result<Figure, Error> {
    let mut f = Figure {
        id: id.to_string(),
        command: vec![],
        title: None,
        note: None,
        about: None,
        curves: vec![],
        cases: vec![],
        study: None,
        sets: vec![],
        reference: None,
        reference_label: None,
        x_label: None,
        family_from_sets: None,
        marks: false,
    };
    let pair = |v: &str, line: usize| -> Result<(String, String), Error> {
        let (a, b) = v
            .split_once(':')
            .ok_or_else(|| Error::new(format!("line {line}: expected `A: B`, found `{v}`")))?;
        Ok((a.trim().to_string(), b.trim().to_string()))
    };
    for n in fields {
        let (k, _) = n.key();
        let v = n.value();
        let line = n.line;
        match k {
            "given" => {}
            "command" => f.command = v.split_whitespace().map(str::to_string).collect(),
            "title" => f.title = Some(template(&v, line)?),
            "note" => f.note = Some(template(&v, line)?),
            "about" => f.about = Some(template(&v, line)?),
            "curve" => f.curves.push(template(&v, line)?),
            "cases" => f.cases = v.split(';').map(|s| s.trim().to_string()).collect(),
            "study" => f.study = Some(pair(&v, line)?),
            "set" => f.sets.push(pair(&v, line)?),
            "reference" => f.reference = Some(v),
            "reference-label" => f.reference_label = Some(v),
            "x-label" => f.x_label = Some(template(&v, line)?),
            "family-from-sets" => f.family_from_sets = Some(v),
            "marks" => f.marks = true,
            _ => {
                return Err(Error::new(format!(
                    "line {line}: unknown figure field `{k}`"
                )));
            }
        }
    }
    if f.command.is_empty() {
        return Err(Error::new(format!("figure {id}: no `command`")));
    }
    Ok(f)
}

/// Reads the declarations.
pub fn read(text: &str) -> Result<Decls, Error> {
    let mut d = Decls {
        chapters: vec![],
        cases: vec![],
        figures: vec![],
    };
    let mut templates: BTreeMap<String, Vec<Node>> = BTreeMap::new();
    let mut chapter = 0u8;
    for block in tree(text)? {
        let (kind, rest) = block.key();
        let mut words = rest.split_whitespace();
        let name = words.next().unwrap_or("").to_string();
        let like = match (words.next(), words.next()) {
            (Some("like"), Some(t)) => Some(t.to_string()),
            (None, _) => None,
            _ => {
                return Err(Error::new(format!(
                    "line {}: expected `{kind} NAME [like TEMPLATE]`",
                    block.line
                )));
            }
        };
        let fields = match &like {
            Some(t) => merge(
                templates
                    .get(t)
                    .ok_or_else(|| Error::new(format!("line {}: no template `{t}`", block.line)))?,
                &block.children,
            ),
            None => block.children.clone(),
        };
        let mut givens = BTreeMap::new();
        for n in fields.iter().filter(|n| n.key().0 == "given") {
            let (k, v) = binding(n.key().1, n.line)?;
            givens.insert(k, v);
        }
        let mut fields = fields;
        if kind != "template" {
            for n in &mut fields {
                n.substitute(&givens)?;
            }
        }
        let at = |e: Error| e.at(format!("{kind} {name}"));
        match kind {
            "chapter" => {
                chapter = name.parse().map_err(|_| {
                    Error::new(format!("line {}: bad chapter `{name}`", block.line))
                })?;
                let mut c = Chapter {
                    number: chapter,
                    title: String::new(),
                    set: None,
                    speeds: None,
                };
                for n in &fields {
                    match n.key().0 {
                        "title" => c.title = n.value(),
                        "set" => c.set = Some(n.value()),
                        "speeds" => c.speeds = Some(range(&n.value()).map_err(at)?),
                        k => return Err(at(Error::new(format!("unknown chapter field `{k}`")))),
                    }
                }
                d.chapters.push(c);
            }
            "template" => {
                templates.insert(name, fields);
            }
            "case" => d
                .cases
                .push(case(&name, chapter, &fields, givens).map_err(at)?),
            "figure" => d.figures.push(figure(&name, &fields).map_err(at)?),
            _ => {
                return Err(Error::new(format!(
                    "line {}: unknown block `{kind}` (expected chapter, template, case or figure)",
                    block.line
                )));
            }
        }
    }
    Ok(d)
}

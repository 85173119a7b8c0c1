//! Resolution: syntax trees (a model file and what it includes) to a typed
//! [`Model`].
//!
//! 1. **Files** ([`load`]): the model file, each included file in place, each
//!    read once however often it is included; includes confined to the model's
//!    folder (and the built-in blocks).
//! 2. **Declarations** ([`Resolver::declare`]): the model's name, options,
//!    variants, parameters, coordinates, gravity, blocks; then sets, neglects
//!    and checks, which refer to them.
//! 3. **Instances** ([`Resolver::instantiate`]): the model's top level is the
//!    root scope; each `use BLOCK as NAME` makes a named instance of the block
//!    whose bodies are scoped (`NAME.body`; a block's `self` body takes the
//!    instance's own name), with its inputs given at the use site (checked
//!    there against the block's declaration) and its parameters bound per
//!    instance. Every body is named before any expression is read, so a body
//!    may refer to one declared after it.
//! 4. **Statements** ([`Resolver::statements`]): bodies, elements, contacts
//!    and `each` loops of every instance, expressions evaluated in their
//!    instance's scope ([`Value`]): a parameter expression, a linear
//!    combination of coordinates and other bodies' motions, a body, or a list.
//!
//! Nothing here knows what a wheelset or a truck is.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use crate::diag::{Diagnostic, Span, has_errors};
use crate::expr::{Expr, Monomial, Rational};
use crate::lin::{Atom, Component, Lin};
use crate::model::{
    Attach, Body, CONTACT_FIELDS, Check, Contact, Coord, Element, Friction, Guarded, Includes,
    Model, Neglect, Param, ParamSet, SPEED, SetValue, Spanned, Variant,
};
use crate::syntax::{self, Ast, BlockAst, InputKind, Item, Name, UnitAst};
use crate::units::Unit;

mod outputs;

/// Names the model language reserves.
const RESERVED: &[&str] = &["V", "track", "self"];

/// Model names that would collide with the generated files' own names.
const RESERVED_MODELS: &[&str] = &["audit", "sets", "mod", "builtin", "generated"];

/// The most instances a model may create (blocks using blocks); past it a
/// file is refused rather than expanded without end.
pub const MAX_INSTANCES: usize = 10_000;

/// One file read: its name as diagnostics show it, and its statements.
pub struct Source {
    pub file: String,
    pub items: Vec<Item>,
}

/// Reads a built-in file (a path relative to the built-in models folder).
pub type Builtin<'a> = &'a dyn Fn(&str) -> Option<String>;

fn normalize(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            std::path::Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            std::path::Component::CurDir => {}
            other => out.push(other),
        }
    }
    out
}

/// Reads the model file `rel` (relative to `root`) and, in place, each file it
/// includes (each once). Paths in diagnostics are relative to `root`; a
/// built-in file shows as `railstab:PATH`.
pub fn load(
    root: &Path,
    rel: &str,
    includes: &Includes,
    builtin: Option<Builtin>,
    diags: &mut Vec<Diagnostic>,
) -> Vec<Source> {
    let mut out = Vec::new();
    let mut seen = BTreeSet::new();
    let text = match read_text(&root.join(rel), rel) {
        Ok(t) => t,
        Err(d) => {
            diags.push(d);
            return out;
        }
    };
    seen.insert(rel.to_string());
    load_text(
        root, rel, &text, includes, builtin, &mut seen, diags, &mut out,
    );
    out
}

fn read_text(path: &Path, shown: &str) -> Result<String, Diagnostic> {
    let bytes = std::fs::read(path).map_err(|e| {
        Diagnostic::new(
            Span::file_start(shown),
            format!("cannot read the file: {e}"),
        )
    })?;
    String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let text = String::from_utf8_lossy(good);
        let line = text.matches('\n').count() + 1;
        let col = text.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        Diagnostic::new(
            Span {
                file: shown.to_string(),
                line,
                col,
            },
            format!(
                "found a byte that is not UTF-8 (at byte {}), expected text in UTF-8",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

#[allow(clippy::too_many_arguments)]
fn load_text(
    root: &Path,
    rel: &str,
    text: &str,
    includes: &Includes,
    builtin: Option<Builtin>,
    seen: &mut BTreeSet<String>,
    diags: &mut Vec<Diagnostic>,
    out: &mut Vec<Source>,
) {
    let toks = syntax::lex(rel, text, diags);
    let items = syntax::parse(&toks, diags);
    let mut own = Vec::new();
    let flush = |own: &mut Vec<Item>, out: &mut Vec<Source>| {
        if !own.is_empty() {
            out.push(Source {
                file: rel.to_string(),
                items: std::mem::take(own),
            });
        }
    };
    for item in items {
        let Item::Include(path, span) = &item else {
            own.push(item);
            continue;
        };
        flush(&mut own, out);
        let Some((shown, text)) = find_include(root, rel, path, span, includes, builtin, diags)
        else {
            continue;
        };
        if seen.insert(shown.clone()) {
            load_text(root, &shown, &text, includes, builtin, seen, diags, out);
        }
    }
    flush(&mut own, out);
}

/// The file an `include` names, as (name shown, text).
fn find_include(
    root: &Path,
    from: &str,
    path: &str,
    span: &Span,
    includes: &Includes,
    builtin: Option<Builtin>,
    diags: &mut Vec<Diagnostic>,
) -> Option<(String, String)> {
    let (from_builtin, from_rel) = match from.strip_prefix("railstab:") {
        Some(r) => (true, r),
        None => (false, from),
    };
    let dir = Path::new(from_rel).parent().unwrap_or(Path::new(""));
    let joined = normalize(&dir.join(path));
    let rel_text = joined.to_string_lossy().replace('\\', "/");
    let inside = !Path::new(path).is_absolute() && !rel_text.starts_with("..");
    if !from_builtin {
        let on_disk = root.join(&joined);
        let allowed = includes.anywhere
            || (inside
                && on_disk
                    .canonicalize()
                    .ok()
                    .zip(root.canonicalize().ok())
                    .is_some_and(|(f, r)| f.starts_with(r)))
            || includes.roots.iter().any(|r| {
                on_disk
                    .canonicalize()
                    .ok()
                    .zip(r.canonicalize().ok())
                    .is_some_and(|(f, r)| f.starts_with(r))
            });
        if on_disk.is_file() && allowed {
            let shown = if inside {
                rel_text.clone()
            } else {
                on_disk.to_string_lossy().into_owned()
            };
            return match read_text(&on_disk, &shown) {
                Ok(t) => Some((shown, t)),
                Err(d) => {
                    diags.push(d);
                    None
                }
            };
        }
        if on_disk.is_file() {
            diags.push(Diagnostic::new(
                span.clone(),
                format!("found include \"{path}\" outside the model's folder, expected a file in it or a built-in block (a model given at run time may include other files with --allow-any-include)"),
            ));
            return None;
        }
    }
    if let Some(read) = builtin {
        let key = if from_builtin {
            rel_text.clone()
        } else {
            normalize(Path::new(path))
                .to_string_lossy()
                .replace('\\', "/")
        };
        if let Some(text) = read(&key).or_else(|| read(&rel_text)) {
            let key = if read(&key).is_some() { key } else { rel_text };
            return Some((format!("railstab:{key}"), text));
        }
    }
    let looked = if builtin.is_some() {
        format!("{rel_text} and the built-in blocks")
    } else {
        rel_text
    };
    diags.push(Diagnostic::new(
        span.clone(),
        format!("found include \"{path}\", expected a file that exists (looked for {looked})"),
    ));
    None
}

fn unit_text(u: &UnitAst) -> String {
    crate::units::powers_text(u.factors.iter().map(|(a, p)| (a.text.as_str(), *p)))
}

fn is_identifier(s: &str) -> bool {
    syn::parse_str::<syn::Ident>(s).is_ok()
}

/// The closest of `options` to `word`, if close enough to be a likely misspelling.
fn suggestion<'s>(word: &str, options: impl IntoIterator<Item = &'s str>) -> Option<&'s str> {
    fn distance(a: &str, b: &str) -> usize {
        let b: Vec<char> = b.chars().collect();
        let mut prev: Vec<usize> = (0..=b.len()).collect();
        for (i, ca) in a.chars().enumerate() {
            let mut cur = vec![i + 1];
            for (j, cb) in b.iter().enumerate() {
                cur.push(
                    (prev[j] + usize::from(ca != *cb))
                        .min(prev[j + 1] + 1)
                        .min(cur[j] + 1),
                );
            }
            prev = cur;
        }
        prev[b.len()]
    }
    options
        .into_iter()
        .map(|o| (distance(word, o), o))
        .filter(|(d, o)| *d <= 1.max(o.len() / 3) && *d < o.len().max(word.len()))
        .min()
        .map(|(_, o)| o)
}

fn did_you_mean<'s>(word: &str, options: impl IntoIterator<Item = &'s str>) -> String {
    suggestion(word, options)
        .map(|s| format!(" (did you mean `{s}`?)"))
        .unwrap_or_default()
}

/// A block as declared.
struct BlockDef<'a> {
    name: String,
    span: Span,
    ast: &'a BlockAst,
    inputs: Vec<&'a syntax::InputAst>,
    /// The parameters it declares it uses, with where.
    params: BTreeMap<String, Span>,
}

/// A name local to an instance's scope.
#[derive(Clone, Copy, Debug)]
enum Local {
    Body(usize),
    Instance(usize),
}

/// One use of a block (or the model's top level, instance 0).
struct Instance<'a> {
    /// The prefix of its names: `` at the top, `front`, `front.ws1`.
    path: String,
    block: Option<usize>,
    /// The instance whose scope its arguments are read in.
    parent: Option<usize>,
    /// `self` uses share their parent's names.
    merged_into: Option<usize>,
    args: Vec<(&'a Name, &'a Ast)>,
    names: BTreeMap<String, Local>,
    /// Bound parameters: name → value in the model's parameters.
    env: BTreeMap<String, Expr>,
    /// Input values once read.
    inputs: BTreeMap<String, Option<Value>>,
    /// Inputs being read (a cycle guard).
    reading: BTreeSet<String>,
    context: Vec<String>,
}

/// What an expression stands for.
#[derive(Clone, Debug)]
enum Value {
    /// A linear combination of coordinates and motions plus a parameter part.
    Quantity(Lin, Expr),
    Body(usize),
    /// The track: the frame moving with the track at speed V, which does not move.
    Track,
    Instance(usize),
    List(Vec<Value>),
}

impl Value {
    fn describe(&self) -> &'static str {
        match self {
            Value::Quantity(..) => "an expression",
            Value::Body(_) => "a body",
            Value::Track => "the track",
            Value::Instance(_) => "an instance",
            Value::List(_) => "a list",
        }
    }
}

/// What an expression may be where it stands.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Want {
    /// Parameters only (masses, stiffnesses, points).
    Params,
    /// Parameters and the speed `V`.
    ParamsSpeed,
    /// A linear combination of coordinates and motions (a motion statement).
    Motion,
}

/// The scope an expression is read in: an instance, and the names an `each`
/// loop binds.
#[derive(Clone)]
struct Scope {
    inst: usize,
    bound: Vec<(String, Value)>,
}

impl Scope {
    fn of(inst: usize) -> Scope {
        Scope {
            inst,
            bound: Vec::new(),
        }
    }
}

struct Resolver<'a> {
    diags: Vec<Diagnostic>,
    model: Model,
    params: BTreeMap<String, usize>,
    coords: BTreeMap<String, usize>,
    options: BTreeSet<String>,
    blocks: Vec<BlockDef<'a>>,
    block_index: BTreeMap<String, usize>,
    instances: Vec<Instance<'a>>,
    /// Per block: its parameters and those of the blocks it uses.
    block_params: BTreeMap<usize, BTreeSet<String>>,
    /// Per body: the statement that declares it and the instance it is in.
    body_decl: Vec<(&'a syntax::BodyAst, usize)>,
    /// Names declared at the top level (for duplicates across kinds).
    declared: BTreeMap<String, Span>,
    /// What the expression being read should be, for messages about unknown names.
    expect: Expect,
    /// How many inputs are being read, one through another (bounded).
    input_depth: usize,
}

/// What an unknown name was expected to be.
#[derive(Clone, Copy, PartialEq)]
enum Expect {
    Anything,
    Body { track: bool },
    Params,
    Motion,
}

/// Resolves the model file `rel` of `root`.
pub fn resolve(root: &Path, rel: &str, includes: &Includes) -> Result<Model, Vec<Diagnostic>> {
    resolve_with(root, rel, includes, None)
}

/// [`resolve`] where includes may also name built-in files (`builtin`).
pub fn resolve_with(
    root: &Path,
    rel: &str,
    includes: &Includes,
    builtin: Option<Builtin>,
) -> Result<Model, Vec<Diagnostic>> {
    let mut diags = Vec::new();
    let sources = load(root, rel, includes, builtin, &mut diags);
    if sources.is_empty() && has_errors(&diags) {
        // The file itself could not be read: nothing else to say about it.
        return Err(diags);
    }
    let mut r = Resolver {
        diags,
        model: Model {
            name: String::new(),
            title: String::new(),
            source: String::new(),
            file: rel.to_string(),
            options: Vec::new(),
            variants: Vec::new(),
            params: Vec::new(),
            coords: Vec::new(),
            sets: Vec::new(),
            gravity: None,
            defaults: Vec::new(),
            bodies: Vec::new(),
            elements: Vec::new(),
            contacts: Vec::new(),
            neglects: Vec::new(),
            checks: Vec::new(),
            outputs: Vec::new(),
            warnings: Vec::new(),
        },
        params: BTreeMap::new(),
        coords: BTreeMap::new(),
        options: BTreeSet::new(),
        blocks: Vec::new(),
        block_index: BTreeMap::new(),
        instances: Vec::new(),
        block_params: BTreeMap::new(),
        body_decl: Vec::new(),
        declared: BTreeMap::new(),
        expect: Expect::Anything,
        input_depth: 0,
    };
    let items: Vec<(&str, &Item)> = sources
        .iter()
        .flat_map(|s| s.items.iter().map(move |i| (s.file.as_str(), i)))
        .collect();
    r.declare(rel, &items);
    r.later_declarations(&items);
    let top: Vec<&Item> = items.iter().map(|(_, i)| *i).collect();
    r.instantiate(&top);
    r.statements(&top);
    r.outputs(&top);
    r.unused_inputs();
    let Resolver {
        diags, mut model, ..
    } = r;
    // The same problem in a block used several times is one problem: report it
    // once, with the chain of the first use that met it.
    let mut seen = BTreeSet::new();
    let diags: Vec<Diagnostic> = diags
        .into_iter()
        .filter(|d| seen.insert((d.span.clone(), d.severity, d.message.clone())))
        .collect();
    let (errors, warnings): (Vec<Diagnostic>, Vec<Diagnostic>) =
        diags.into_iter().partition(Diagnostic::is_error);
    if errors.is_empty() {
        model.warnings = warnings;
        Ok(model)
    } else {
        let mut all = errors;
        all.extend(warnings);
        Err(all)
    }
}

impl<'a> Resolver<'a> {
    fn err(&mut self, span: &Span, msg: impl Into<String>) {
        self.diags.push(Diagnostic::new(span.clone(), msg));
    }

    fn err_in(&mut self, inst: usize, span: &Span, msg: impl Into<String>) {
        let context = self.instances[inst].context.clone();
        self.diags
            .push(Diagnostic::new(span.clone(), msg).in_context(&context));
    }

    /// Records a top-level name; `false` (with a diagnostic) when it is taken,
    /// reserved or not a valid name.
    fn declare_name(&mut self, n: &Name, kind: &str) -> bool {
        if RESERVED.contains(&n.text.as_str()) {
            self.err(
                &n.span,
                format!(
                    "found reserved name `{}`, expected another {kind} name",
                    n.text
                ),
            );
            return false;
        }
        if !is_identifier(&n.text) {
            self.err(
                &n.span,
                format!(
                    "found `{}`, expected a {kind} name that is not a Rust keyword",
                    n.text
                ),
            );
            return false;
        }
        if let Some(prev) = self.declared.get(&n.text) {
            let prev = prev.clone();
            self.err(&n.span, format!("found duplicate name `{}`, expected a new {kind} name (first declared at {prev})", n.text));
            return false;
        }
        self.declared.insert(n.text.clone(), n.span.clone());
        true
    }

    // ---- 2. Declarations -------------------------------------------------

    fn declare(&mut self, rel: &str, items: &[(&str, &'a Item)]) {
        let mut model_decl: Option<Span> = None;
        for (_, item) in items {
            match item {
                Item::Model { name, title } => {
                    if let Some(prev) = &model_decl {
                        let prev = prev.clone();
                        self.err(&name.span, format!("found a second `model` statement, expected one per file (first at {prev})"));
                        continue;
                    }
                    model_decl = Some(name.span.clone());
                    if !is_identifier(&name.text) || name.text.contains("__") {
                        self.err(&name.span, format!("found model name `{}`, expected a name that is not a Rust keyword and has no `__`", name.text));
                    } else if RESERVED_MODELS.contains(&name.text.as_str()) {
                        self.err(&name.span, format!("found model name `{}`, expected a name other than {} (the generated files' own names)", name.text, RESERVED_MODELS.join(", ")));
                    } else {
                        self.model.name = name.text.clone();
                        self.model.title = title.clone();
                    }
                }
                Item::Source(s) => self.model.source = s.clone(),
                Item::Option {
                    name,
                    default_on,
                    doc,
                } if self.declare_name(name, "option") => {
                    self.options.insert(name.text.clone());
                    self.model
                        .options
                        .push((name.text.clone(), *default_on, doc.clone()));
                }
                Item::Parameter {
                    name,
                    symbol,
                    unit,
                    doc,
                } => {
                    let u = match Unit::from_ast(unit) {
                        Ok(u) => u,
                        Err((span, msg)) => {
                            self.err(&span, msg);
                            continue;
                        }
                    };
                    if self.declare_name(name, "parameter") {
                        self.params
                            .insert(name.text.clone(), self.model.params.len());
                        self.model.params.push(Param {
                            name: name.text.clone(),
                            symbol: symbol.clone(),
                            unit_text: unit_text(unit),
                            unit: u,
                            doc: doc.clone(),
                            span: name.span.clone(),
                        });
                    }
                }
                Item::Coordinate { name, unit, doc } => {
                    let u = match Unit::from_ast(unit) {
                        Ok(u) => u,
                        Err((span, msg)) => {
                            self.err(&span, msg);
                            continue;
                        }
                    };
                    if self.declare_name(name, "coordinate") {
                        self.coords
                            .insert(name.text.clone(), self.model.coords.len());
                        self.model.coords.push(Coord {
                            name: name.text.clone(),
                            unit_text: unit_text(unit),
                            unit: u,
                            doc: doc.clone(),
                            span: name.span.clone(),
                        });
                    }
                }
                Item::Block(b) => {
                    if let Some(&prev) = self.block_index.get(&b.name.text) {
                        let prev = self.blocks[prev].span.clone();
                        self.err(
                            &b.name.span,
                            format!(
                                "found a second block `{}`, expected a new block name (first declared at {prev})",
                                b.name.text
                            ),
                        );
                        continue;
                    }
                    let mut inputs: Vec<&syntax::InputAst> = Vec::new();
                    let mut params = BTreeMap::new();
                    for it in &b.items {
                        match it {
                            Item::Input(i) => {
                                if RESERVED.contains(&i.name.text.as_str()) {
                                    self.err(
                                        &i.name.span,
                                        format!(
                                            "found reserved name `{}`, expected another input name",
                                            i.name.text
                                        ),
                                    );
                                } else if let Some(prev) =
                                    inputs.iter().find(|x| x.name.text == i.name.text)
                                {
                                    let prev = prev.name.span.clone();
                                    self.err(&i.name.span, format!("found input `{}` a second time, expected each input once (first at {prev})", i.name.text));
                                } else {
                                    inputs.push(i);
                                }
                            }
                            Item::Parameters(ns) => {
                                for n in ns {
                                    if params.insert(n.text.clone(), n.span.clone()).is_some() {
                                        self.err(&n.span, format!("found parameter `{}` listed twice in block `{}`, expected it once", n.text, b.name.text));
                                    }
                                }
                            }
                            _ => {}
                        }
                    }
                    self.block_index
                        .insert(b.name.text.clone(), self.blocks.len());
                    self.blocks.push(BlockDef {
                        name: b.name.text.clone(),
                        span: b.name.span.clone(),
                        ast: b,
                        inputs,
                        params,
                    });
                }
                _ => {}
            }
        }
        if model_decl.is_none() {
            self.err(
                &Span::file_start(rel),
                "found no `model NAME \"title\"` statement, expected one",
            );
        }
        // Block statements that only blocks may hold, and what blocks may not hold.
        for (_, item) in items {
            match item {
                Item::Input(i) => self.err(&i.name.span, "found `input` outside a block, expected it in a `block NAME \"…\" { … }`"),
                Item::Parameters(ns) => self.err(&ns[0].span, "found `parameters` outside a block, expected it in a `block NAME \"…\" { … }` (at the top level every declared parameter may be used)"),
                Item::Each(e) => self.err(&e.span, "found `each` at the top level, expected it in a block (it repeats statements for the items of a list input)"),
                _ => {}
            }
        }
        for bi in 0..self.blocks.len() {
            let (ast, name) = (self.blocks[bi].ast, self.blocks[bi].name.clone());
            self.check_block_items(&ast.items, &name);
            let declared: Vec<(String, Span)> = self.blocks[bi]
                .params
                .iter()
                .map(|(n, s)| (n.clone(), s.clone()))
                .collect();
            for (p, span) in declared {
                if !self.params.contains_key(&p) {
                    let hint = did_you_mean(&p, self.params.keys().map(String::as_str));
                    self.err(&span, format!("found `{p}` in block `{name}`'s parameters, expected a declared parameter{hint}"));
                }
            }
        }
    }

    /// Statements a block (or an `each` in one) may not hold.
    fn check_block_items(&mut self, items: &'a [Item], block: &str) {
        for it in items {
            let bad = match it {
                Item::Model { name, .. } => Some(("model", name.span.clone())),
                Item::Parameter { name, .. } => Some(("parameter", name.span.clone())),
                Item::Coordinate { name, .. } => Some(("coordinate", name.span.clone())),
                Item::Set { name, .. } => Some(("set", name.span.clone())),
                Item::Option { name, .. } => Some(("option", name.span.clone())),
                Item::Variant { name, .. } => Some(("variant", name.span.clone())),
                Item::Gravity(name) => Some(("gravity", name.span.clone())),
                Item::Default(e) => Some(("default", e.name.span.clone())),
                Item::Block(b) => Some(("block", b.name.span.clone())),
                Item::Include(_, span) => Some(("include", span.clone())),
                Item::Neglect { small, .. } => Some(("neglect", small.span().clone())),
                Item::Check { name, .. } => Some(("check", name.span.clone())),
                Item::Source(_) => None,
                Item::Each(e) => {
                    for inner in &e.items {
                        match inner {
                            Item::Element(_) | Item::Contact(_) => {}
                            Item::Body(b) => self.err(&b.name.span, format!("found `body` in an `each` of block `{block}`, expected only `element` and `contact` there (bodies need names of their own: declare them in the block)")),
                            Item::Use(u) => self.err(&u.name.span, format!("found `use` in an `each` of block `{block}`, expected only `element` and `contact` there")),
                            _ => self.err(&e.span, format!("found a statement other than `element` or `contact` in an `each` of block `{block}`, expected only those")),
                        }
                    }
                    None
                }
                _ => None,
            };
            if let Some((kw, span)) = bad {
                self.err(&span, format!("found `{kw}` in block `{block}`, expected it at the top level of a file (a block holds inputs, parameters, bodies, elements, contacts, uses and each)"));
            }
        }
    }

    /// Declarations that refer to others: variants, sets, defaults, gravity,
    /// neglects, checks.
    fn later_declarations(&mut self, items: &[(&'a str, &'a Item)]) {
        let mut set_index: BTreeMap<String, usize> = BTreeMap::new();
        let mut defaults: BTreeMap<String, (SetValue, Span)> = BTreeMap::new();
        for (file, item) in items {
            match item {
                Item::Default(e) => {
                    let Some(&pi) = self.params.get(&e.name.text) else {
                        let hint =
                            did_you_mean(&e.name.text, self.params.keys().map(String::as_str));
                        self.err(
                            &e.name.span,
                            format!(
                                "found unknown parameter `{}`, expected a declared parameter{hint}",
                                e.name.text
                            ),
                        );
                        continue;
                    };
                    if let Some((_, prev)) = defaults.get(&e.name.text) {
                        let prev = prev.clone();
                        self.err(
                            &e.name.span,
                            format!(
                                "found a second default for `{}`, expected one (first at {prev})",
                                e.name.text
                            ),
                        );
                        continue;
                    }
                    if let Some(v) = self.entry_value(pi, e, "") {
                        defaults.insert(e.name.text.clone(), (v, e.name.span.clone()));
                    }
                }
                Item::Variant {
                    name,
                    on,
                    options,
                    doc,
                } => {
                    for o in options {
                        if !self.options.contains(&o.text) {
                            self.err(
                                &o.span,
                                format!("found `{}`, expected a declared option", o.text),
                            );
                        }
                    }
                    if !is_identifier(&name.text) {
                        self.err(&name.span, format!("found variant name `{}`, expected a name that is not a Rust keyword", name.text));
                    } else if self.model.variants.iter().any(|v| v.name == name.text) {
                        self.err(
                            &name.span,
                            format!(
                                "found duplicate variant `{}`, expected a new variant name",
                                name.text
                            ),
                        );
                    } else {
                        self.model.variants.push(Variant {
                            name: name.text.clone(),
                            on: *on,
                            options: options.iter().map(|o| o.text.clone()).collect(),
                            doc: doc.clone(),
                        });
                    }
                }
                Item::Gravity(n) => match self.params.get(&n.text) {
                    Some(&p) if self.model.gravity.is_none() => {
                        if self.model.params[p].unit.dim != [0, 1, -2] {
                            self.err(&n.span, format!("found `gravity {}` in `{}`, expected a parameter in ft/s^2 (an acceleration)", n.text, self.model.params[p].unit_text));
                        }
                        self.model.gravity = Some(p);
                    }
                    Some(_) => self.err(
                        &n.span,
                        "found a second `gravity` statement, expected one per model",
                    ),
                    None => self.err(
                        &n.span,
                        format!(
                            "found unknown parameter `{}`, expected a declared parameter",
                            n.text
                        ),
                    ),
                },
                Item::Set {
                    name,
                    partial,
                    base,
                    source,
                    entries,
                } => self.set(
                    file,
                    name,
                    *partial,
                    base.as_ref(),
                    source,
                    entries,
                    &mut set_index,
                ),
                Item::Neglect {
                    small,
                    against,
                    guard,
                    why,
                } => {
                    let option = self.guard(guard);
                    let root = Scope::of(usize::MAX);
                    if let (Some(s), Some(a)) =
                        (self.monomial(small, &root), self.monomial(against, &root))
                    {
                        self.model.neglects.push(Guarded {
                            option,
                            item: Neglect {
                                small: s,
                                against: a,
                                why: why.clone(),
                                span: small.span().clone(),
                            },
                        });
                    }
                }
                Item::Check {
                    name,
                    expected,
                    within,
                    doc,
                } => {
                    let Some(&param) = self.params.get(&name.text) else {
                        self.err(
                            &name.span,
                            format!(
                                "found unknown parameter `{}`, expected a declared parameter",
                                name.text
                            ),
                        );
                        continue;
                    };
                    let tol = Rational::parse_decimal(&within.0).map(|x| x.to_f64());
                    let e = self.param_expr(expected, &Scope::of(usize::MAX), Want::Params);
                    match (e, tol) {
                        (Some(e), Some(tol)) => self.model.checks.push(Check {
                            param,
                            expected: e,
                            within: tol,
                            doc: doc.clone(),
                        }),
                        (_, None) => self.err(
                            &within.1,
                            format!(
                                "found `{}`, expected a relative tolerance such as 0.01",
                                within.0
                            ),
                        ),
                        _ => {}
                    }
                }
                _ => {}
            }
        }
        // A default fills every set that gives the parameter no value.
        for set in &mut self.model.sets {
            for (name, (v, _)) in &defaults {
                set.values.entry(name.clone()).or_insert_with(|| v.clone());
            }
        }
        self.model.defaults = defaults.into_iter().map(|(n, (v, _))| (n, v)).collect();
    }

    #[allow(clippy::too_many_arguments)]
    fn set(
        &mut self,
        file: &str,
        name: &Name,
        partial: bool,
        base: Option<&Name>,
        source: &str,
        entries: &[syntax::SetEntry],
        set_index: &mut BTreeMap<String, usize>,
    ) {
        if let Some(&prev) = set_index.get(&name.text) {
            let prev = self.model.sets[prev].span.clone();
            self.err(
                &name.span,
                format!(
                    "found duplicate set `{}`, expected a new set name (first declared at {prev})",
                    name.text
                ),
            );
            return;
        }
        let mut values = BTreeMap::new();
        if let Some(b) = base {
            match set_index.get(&b.text) {
                Some(&i) => values = self.model.sets[i].values.clone(),
                None => self.err(
                    &b.span,
                    format!(
                        "found unknown set `{}`, expected a set declared above this one",
                        b.text
                    ),
                ),
            }
        }
        let mut seen = BTreeSet::new();
        let mut own = Vec::new();
        for e in entries {
            let Some(&pi) = self.params.get(&e.name.text) else {
                let hint = did_you_mean(&e.name.text, self.params.keys().map(String::as_str));
                self.err(
                    &e.name.span,
                    format!(
                        "found unknown parameter `{}`, expected a declared parameter{hint}",
                        e.name.text
                    ),
                );
                continue;
            };
            if !seen.insert(e.name.text.clone()) {
                self.err(
                    &e.name.span,
                    format!(
                        "found `{}` twice in set `{}`, expected each parameter once",
                        e.name.text, name.text
                    ),
                );
                continue;
            }
            let Some(value) = self.entry_value(pi, e, source) else {
                continue;
            };
            values.insert(e.name.text.clone(), value.clone());
            own.push((e.name.text.clone(), value));
        }
        set_index.insert(name.text.clone(), self.model.sets.len());
        self.model.sets.push(ParamSet {
            name: name.text.clone(),
            file: file.to_string(),
            partial,
            base: base.map(|b| b.text.clone()),
            source: source.to_string(),
            values,
            entries: own,
            span: name.span.clone(),
        });
    }

    /// A set entry's value in its parameter's unit, with its source (`source`
    /// when it gives none); `None` after a diagnostic.
    fn entry_value(&mut self, pi: usize, e: &syntax::SetEntry, source: &str) -> Option<SetValue> {
        let p = &self.model.params[pi];
        let Some(v) = e.value.0.parse::<f64>().ok().filter(|v| v.is_finite()) else {
            self.err(
                &e.value.1,
                format!("found `{}`, expected a decimal number", e.value.0),
            );
            return None;
        };
        let v = if e.negative { -v } else { v };
        let factor = match &e.unit {
            Some(u) => match Unit::from_ast(u) {
                Ok(u) if u.dim == p.unit.dim => u.factor / p.unit.factor,
                Ok(_) => {
                    let (pu, span) = (p.unit_text.clone(), u.span.clone());
                    self.err(&span, format!("found unit `{}` for `{}`, expected a unit of the same dimension as `{pu}`", unit_text(u), e.name.text));
                    return None;
                }
                Err((span, msg)) => {
                    self.err(&span, msg);
                    return None;
                }
            },
            None if p.unit.dim == [0; 3] && p.unit.rad == 0 => 1.0,
            None => {
                let (pu, span) = (p.unit_text.clone(), e.value.1.clone());
                self.err(&span, format!("found `{}` with no unit, expected a value in `{pu}` (for example `{} {pu}`)", e.value.0, e.value.0));
                return None;
            }
        };
        let value = v * factor;
        if !value.is_finite() {
            self.err(
                &e.value.1,
                format!(
                    "found `{}` that is not finite in `{}`, expected a finite value",
                    e.value.0, p.unit_text
                ),
            );
            return None;
        }
        Some(SetValue {
            value,
            source: e.source.clone().unwrap_or_else(|| source.to_string()),
        })
    }

    fn guard(&mut self, g: &syntax::Guard) -> Option<String> {
        let n = g.0.as_ref()?;
        if !self.options.contains(n.text.trim_start_matches('!')) {
            let hint = did_you_mean(
                n.text.trim_start_matches('!'),
                self.options.iter().map(String::as_str),
            );
            self.err(
                &n.span,
                format!(
                    "found `{}`, expected a declared option{hint}",
                    n.text.trim_start_matches('!')
                ),
            );
        }
        Some(n.text.clone())
    }

    fn monomial(&mut self, ast: &Ast, scope: &Scope) -> Option<Monomial> {
        let e = self.param_expr(ast, scope, Want::Params)?;
        match e.as_single_term() {
            Some((c, m)) if c.is_one() => Some(m.clone()),
            _ if e == Expr::int(1) => Some(Monomial::one()),
            _ => {
                self.err(ast.span(), format!("found `{e}`, expected a product of parameters with coefficient 1, such as `r0*a1/a` or `1`"));
                None
            }
        }
    }

    // ---- 3. Instances ----------------------------------------------------

    /// Creates the instance tree and names every body, from the top level down.
    fn instantiate(&mut self, top: &[&'a Item]) {
        self.instances.push(Instance {
            path: String::new(),
            block: None,
            parent: None,
            merged_into: None,
            args: Vec::new(),
            names: BTreeMap::new(),
            env: BTreeMap::new(),
            inputs: BTreeMap::new(),
            reading: BTreeSet::new(),
            context: Vec::new(),
        });
        self.names(0, top.iter().copied(), &mut vec![]);
    }

    /// Names the bodies and instances of `items` in instance `inst`; `stack`
    /// holds the blocks being expanded (a block that uses itself is an error).
    fn names(
        &mut self,
        inst: usize,
        items: impl Iterator<Item = &'a Item>,
        stack: &mut Vec<usize>,
    ) {
        for item in items {
            match item {
                Item::Body(b) => {
                    let local = b.name.text.clone();
                    if local != "self" && RESERVED.contains(&local.as_str()) {
                        self.err_in(
                            inst,
                            &b.name.span,
                            format!("found reserved name `{local}`, expected another body name"),
                        );
                        continue;
                    }
                    let path = &self.instances[inst].path;
                    let full = match (path.is_empty(), local == "self") {
                        (true, true) => {
                            self.err(&b.name.span, "found `body self` at the top level, expected it in a block (it is the body that takes the instance's name)");
                            continue;
                        }
                        (_, true) => path.clone(),
                        (true, false) => local.clone(),
                        (false, false) => format!("{path}.{local}"),
                    };
                    if inst == 0 && !self.declare_name(&b.name, "body") {
                        continue;
                    }
                    let id = self.model.bodies.len();
                    self.model.bodies.push(Body {
                        name: full,
                        span: b.name.span.clone(),
                        context: self.instances[inst].context.clone(),
                        parent: None,
                        mass: None,
                        inertia: [None, None, None],
                        spin_rate: None,
                        weight: None,
                        motion: Vec::new(),
                        equation: Vec::new(),
                    });
                    self.body_decl.push((b, inst));
                    self.add_local(inst, &b.name, Local::Body(id));
                }
                Item::Use(u) => self.use_block(inst, u, stack),
                _ => {}
            }
        }
    }

    fn add_local(&mut self, inst: usize, name: &Name, local: Local) {
        let mut target = Some(inst);
        while let Some(t) = target {
            if let Some(_prev) = self.instances[t].names.get(&name.text) {
                let what = match self.instances[t].names[&name.text] {
                    Local::Body(b) => format!("body `{}`", self.model.bodies[b].name),
                    Local::Instance(i) => format!("instance `{}`", self.instances[i].path),
                };
                self.err_in(inst, &name.span, format!("found `{}` a second time in one scope, expected a new name (it is already {what})", name.text));
                return;
            }
            self.instances[t].names.insert(name.text.clone(), local);
            target = self.instances[t].merged_into;
        }
    }

    fn use_block(&mut self, inst: usize, u: &'a syntax::UseAst, stack: &mut Vec<usize>) {
        let Some(&bi) = self.block_index.get(&u.block.text) else {
            let hint = did_you_mean(&u.block.text, self.block_index.keys().map(String::as_str));
            self.err_in(
                inst,
                &u.block.span,
                format!("found `{}`, expected a declared block{hint}", u.block.text),
            );
            return;
        };
        if stack.len() >= crate::syntax::MAX_DEPTH {
            self.err_in(inst, &u.block.span, format!("found blocks used inside blocks more than {} deep, expected a shallower nesting", crate::syntax::MAX_DEPTH));
            return;
        }
        if let Some(pos) = stack.iter().position(|b| *b == bi) {
            let chain: Vec<&str> = stack[pos..]
                .iter()
                .map(|b| self.blocks[*b].name.as_str())
                .collect();
            self.err_in(
                inst,
                &u.block.span,
                format!(
                    "found block `{}` used inside itself ({} → {}), expected no cycle of uses",
                    u.block.text,
                    chain.join(" → "),
                    u.block.text
                ),
            );
            return;
        }
        if self.instances.len() >= MAX_INSTANCES {
            self.err_in(inst, &u.name.span, format!("found more than {MAX_INSTANCES} instances of blocks, expected fewer (blocks that use blocks multiply)"));
            return;
        }
        let selfish = u.name.text == "self";
        if !selfish && (RESERVED.contains(&u.name.text.as_str()) || !is_identifier(&u.name.text)) {
            self.err_in(
                inst,
                &u.name.span,
                format!(
                    "found `{}`, expected an instance name that is a plain name",
                    u.name.text
                ),
            );
            return;
        }
        if inst == 0 && selfish {
            self.err(
                &u.name.span,
                "found `use … as self` at the top level, expected it in a block",
            );
            return;
        }
        if inst == 0 && !self.declare_name(&u.name, "instance") {
            return;
        }
        let parent_path = self.instances[inst].path.clone();
        let path = match (selfish, parent_path.is_empty()) {
            (true, _) => parent_path,
            (false, true) => u.name.text.clone(),
            (false, false) => format!("{parent_path}.{}", u.name.text),
        };
        let block = &self.blocks[bi];
        let mut context = vec![format!(
            "in block `{}` used as `{}` at {}",
            block.name,
            if selfish { "self" } else { &u.name.text },
            u.name.span
        )];
        context.extend(self.instances[inst].context.iter().cloned());
        let id = self.instances.len();
        self.instances.push(Instance {
            path,
            block: Some(bi),
            parent: Some(inst),
            merged_into: selfish.then_some(inst),
            args: u.args.iter().map(|(n, a)| (n, a)).collect(),
            names: BTreeMap::new(),
            env: BTreeMap::new(),
            inputs: BTreeMap::new(),
            reading: BTreeSet::new(),
            context,
        });
        if !selfish {
            self.add_local(inst, &u.name, Local::Instance(id));
        }
        self.check_arguments(id, bi, u);
        stack.push(bi);
        let items = &self.blocks[bi].ast.items;
        self.names(id, items.iter(), stack);
        stack.pop();
    }

    /// The parameters a block uses, its own and those of the blocks it uses.
    fn parameters_of(&mut self, bi: usize, depth: usize) -> BTreeSet<String> {
        if let Some(p) = self.block_params.get(&bi) {
            return p.clone();
        }
        let mut out: BTreeSet<String> = self.blocks[bi].params.keys().cloned().collect();
        if depth < 64 {
            let uses: Vec<usize> = self.blocks[bi]
                .ast
                .items
                .iter()
                .filter_map(|it| match it {
                    Item::Use(u) => self.block_index.get(&u.block.text).copied(),
                    _ => None,
                })
                .collect();
            for b in uses {
                if b != bi {
                    out.extend(self.parameters_of(b, depth + 1));
                }
            }
        }
        self.block_params.insert(bi, out.clone());
        out
    }

    /// Checks a use's arguments against the block's inputs and parameters, at
    /// the use site: misspelled, unknown, repeated or missing ones.
    fn check_arguments(&mut self, id: usize, bi: usize, u: &syntax::UseAst) {
        let params = self.parameters_of(bi, 0);
        let block_span = self.blocks[bi].span.clone();
        let block_name = self.blocks[bi].name.clone();
        let inputs: Vec<String> = self.blocks[bi]
            .inputs
            .iter()
            .map(|i| i.name.text.clone())
            .collect();
        let outer = self.instances[id].parent.expect("a use has a parent");
        let mut seen = BTreeSet::new();
        for (key, _) in &u.args {
            if !seen.insert(key.text.clone()) {
                self.err_in(outer, &key.span, format!("found argument `{}` twice for block `{block_name}`, expected each argument once", key.text));
                continue;
            }
            if inputs.contains(&key.text) || params.contains(&key.text) {
                continue;
            }
            let hint = did_you_mean(
                &key.text,
                inputs.iter().chain(params.iter()).map(String::as_str),
            );
            let input_list = if inputs.is_empty() {
                "none".to_string()
            } else {
                inputs.join(", ")
            };
            self.err_in(outer, &key.span, format!("found argument `{}` for block `{block_name}` (declared at {block_span}), expected one of its inputs ({input_list}) or a parameter it uses{hint}", key.text));
        }
        let missing: Vec<String> = self.blocks[bi]
            .inputs
            .iter()
            .filter(|i| i.default.is_none() && !seen.contains(&i.name.text))
            .map(|i| format!("`{}` ({})", i.name.text, i.doc))
            .collect();
        if !missing.is_empty() {
            self.err_in(outer, &u.name.span, format!("found `use {block_name} as {}` without {}, expected every input without a default (block declared at {block_span})", u.name.text, missing.join(", ")));
        }
    }

    // ---- 4. Statements ---------------------------------------------------

    fn statements(&mut self, top: &[&'a Item]) {
        // Parameter bindings first (top-down: an instance's bindings are read in its parent's scope).
        for id in 1..self.instances.len() {
            self.bind_parameters(id);
        }
        let bodies: Vec<(&'a syntax::BodyAst, usize)> = self.body_decl.clone();
        for (id, (ast, inst)) in bodies.into_iter().enumerate() {
            self.body(id, ast, &Scope::of(inst));
        }
        for item in top {
            self.statement(item, &Scope::of(0));
        }
        for id in 1..self.instances.len() {
            let Some(bi) = self.instances[id].block else {
                continue;
            };
            let items = &self.blocks[bi].ast.items;
            for item in items {
                self.statement(item, &Scope::of(id));
            }
            // Inputs nobody read are read now, so a bad argument is still reported.
            let inputs: Vec<String> = self.blocks[bi]
                .inputs
                .iter()
                .map(|i| i.name.text.clone())
                .collect();
            for name in inputs {
                let _ = self.input(id, &name);
            }
        }
    }

    fn bind_parameters(&mut self, id: usize) {
        let parent = self.instances[id].parent.expect("instances have parents");
        let mut env = self.instances[parent].env.clone();
        let Some(bi) = self.instances[id].block else {
            return;
        };
        let inputs: BTreeSet<String> = self.blocks[bi]
            .inputs
            .iter()
            .map(|i| i.name.text.clone())
            .collect();
        let params = self.parameters_of(bi, 0);
        let args = self.instances[id].args.clone();
        for (key, value) in args {
            if inputs.contains(&key.text) || !params.contains(&key.text) {
                continue;
            }
            if let Some(v) = self.param_expr(value, &Scope::of(parent), Want::Params) {
                env.insert(key.text.clone(), v);
            }
        }
        self.instances[id].env = env;
    }

    fn statement(&mut self, item: &'a Item, scope: &Scope) {
        match item {
            Item::Element(e) => self.element(e, scope),
            Item::Contact(c) => self.contact(c, scope),
            Item::Each(e) => self.each(e, scope),
            _ => {}
        }
    }

    fn each(&mut self, e: &'a syntax::EachAst, scope: &Scope) {
        let Some(list) = self.eval(&e.list, scope) else {
            return;
        };
        let Value::List(items) = list else {
            self.err_in(
                scope.inst,
                e.list.span(),
                format!(
                    "found {}, expected a list to repeat over (a list input or `[a, b, …]`)",
                    list.describe()
                ),
            );
            return;
        };
        let tuples: Vec<Vec<Value>> = if e.consecutive {
            items.windows(2).map(|w| w.to_vec()).collect()
        } else {
            items.iter().map(|v| vec![v.clone()]).collect()
        };
        for (k, tuple) in tuples.into_iter().enumerate() {
            let mut inner = scope.clone();
            for (var, v) in e.vars.iter().zip(tuple) {
                inner.bound.push((var.text.clone(), v));
            }
            for item in &e.items {
                match item {
                    Item::Element(el) => self.element_named(el, &inner, Some(k + 1)),
                    Item::Contact(c) => self.contact(c, &inner),
                    _ => {}
                }
            }
        }
    }

    fn full_name(&self, inst: usize, local: &str) -> String {
        let path = &self.instances[inst].path;
        if path.is_empty() {
            local.to_string()
        } else {
            format!("{path}.{local}")
        }
    }

    fn body(&mut self, id: usize, b: &'a syntax::BodyAst, scope: &Scope) {
        let inst = scope.inst;
        if let Some((pn, at)) = &b.parent {
            let parent = self.body_of(pn, scope, false);
            let at = self.point(at.as_ref(), scope);
            if let (Some(Some(p)), Some(at)) = (parent, at) {
                if p == id {
                    self.err_in(
                        inst,
                        pn.span(),
                        format!(
                            "found body `{}` on itself, expected another parent",
                            self.model.bodies[id].name
                        ),
                    );
                } else {
                    self.model.bodies[id].parent = Some((p, at));
                }
            }
        }
        let mut seen: BTreeMap<String, Span> = BTreeMap::new();
        for s in &b.stmts {
            let key = match s {
                syntax::BodyStmt::Mass(kw, _) => Some((kw.text.clone(), kw.span.clone())),
                syntax::BodyStmt::Inertia(_, axis, _) => {
                    Some((format!("inertia {}", axis.text), axis.span.clone()))
                }
                syntax::BodyStmt::SpinRate(kw, _) | syntax::BodyStmt::Weight(kw, _) => {
                    Some((kw.text.clone(), kw.span.clone()))
                }
                _ => None,
            };
            if let Some((k, span)) = key {
                if let Some(prev) = seen.get(&k) {
                    let prev = prev.clone();
                    self.err_in(inst, &span, format!("found `{k}` a second time in body `{}`, expected it once (first at {prev})", b.name.text));
                    continue;
                }
                seen.insert(k, span);
            }
            match s {
                syntax::BodyStmt::Mass(kw, e) => {
                    self.model.bodies[id].mass =
                        self.param_expr(e, scope, Want::Params)
                            .map(|value| Spanned {
                                value,
                                span: kw.span.clone(),
                            })
                }
                syntax::BodyStmt::Inertia(_, axis, e) => {
                    let slot = match axis.text.as_str() {
                        "spin" => 0,
                        "yaw" => 1,
                        "roll" => 2,
                        other => {
                            self.err_in(
                                inst,
                                &axis.span,
                                format!(
                                    "found `{other}`, expected an inertia axis (spin, yaw or roll)"
                                ),
                            );
                            continue;
                        }
                    };
                    self.model.bodies[id].inertia[slot] = self
                        .param_expr(e, scope, Want::Params)
                        .map(|value| Spanned {
                            value,
                            span: axis.span.clone(),
                        });
                }
                syntax::BodyStmt::SpinRate(kw, e) => {
                    self.model.bodies[id].spin_rate = self
                        .param_expr(e, scope, Want::ParamsSpeed)
                        .map(|value| Spanned {
                            value,
                            span: kw.span.clone(),
                        })
                }
                syntax::BodyStmt::Weight(kw, e) => {
                    self.model.bodies[id].weight =
                        self.param_expr(e, scope, Want::Params)
                            .map(|value| Spanned {
                                value,
                                span: kw.span.clone(),
                            })
                }
                syntax::BodyStmt::Motion(c, e, g) | syntax::BodyStmt::Equation(c, e, g) => {
                    let Some(comp) = Component::parse(&c.text) else {
                        self.err_in(
                            inst,
                            &c.span,
                            format!(
                                "found `{}`, expected a motion component ({})",
                                c.text,
                                Component::names()
                            ),
                        );
                        continue;
                    };
                    let option = self.guard_in(inst, g);
                    if let Some(l) = self.lin(e, scope) {
                        let g = Guarded {
                            option,
                            item: (comp, l, c.span.clone()),
                        };
                        if matches!(s, syntax::BodyStmt::Motion(..)) {
                            self.model.bodies[id].motion.push(g);
                        } else {
                            self.model.bodies[id].equation.push(g);
                        }
                    }
                }
            }
        }
    }

    fn guard_in(&mut self, inst: usize, g: &syntax::Guard) -> Option<String> {
        let n = g.0.as_ref()?;
        if !self.options.contains(n.text.trim_start_matches('!')) {
            let hint = did_you_mean(
                n.text.trim_start_matches('!'),
                self.options.iter().map(String::as_str),
            );
            self.err_in(
                inst,
                &n.span,
                format!(
                    "found `{}`, expected a declared option{hint}",
                    n.text.trim_start_matches('!')
                ),
            );
        }
        Some(n.text.clone())
    }

    fn element(&mut self, e: &'a syntax::ElementAst, scope: &Scope) {
        self.element_named(e, scope, None)
    }

    fn element_named(&mut self, e: &'a syntax::ElementAst, scope: &Scope, index: Option<usize>) {
        let inst = scope.inst;
        let mut name = self.full_name(inst, &e.name.text);
        if let Some(k) = index {
            name = format!("{name}[{k}]");
        }
        let mut seen: BTreeMap<&str, &Span> = BTreeMap::new();
        for kw in &e.keywords {
            if let Some(prev) = seen.insert(kw.text.as_str(), &kw.span) {
                let prev = prev.clone();
                self.err_in(inst, &kw.span, format!("found `{}` a second time in element `{}`, expected it once (first at {prev})", kw.text, e.name.text));
            }
        }
        let option = self.guard_in(inst, &e.guard);
        let dir = match &e.direction {
            None => {
                self.err_in(
                    inst,
                    &e.name.span,
                    format!(
                        "found element `{}` with no `direction`, expected one of {}",
                        e.name.text,
                        Component::names()
                    ),
                );
                None
            }
            Some(d) => match Component::parse(&d.text) {
                Some(c) => Some(c),
                None => {
                    self.err_in(
                        inst,
                        &d.span,
                        format!(
                            "found `{}`, expected a direction ({})",
                            d.text,
                            Component::names()
                        ),
                    );
                    None
                }
            },
        };
        let ends = match &e.between {
            None => {
                self.err_in(
                    inst,
                    &e.name.span,
                    format!(
                        "found element `{}` with no `between A and B`, expected one",
                        e.name.text
                    ),
                );
                None
            }
            Some((a, b)) => {
                let (ba, pa) = (
                    self.body_of(&a.body, scope, true),
                    self.point(a.at.as_ref(), scope),
                );
                let (bb, pb) = (
                    self.body_of(&b.body, scope, true),
                    self.point(b.at.as_ref(), scope),
                );
                match (ba, pa, bb, pb) {
                    (Some(ba), Some(pa), Some(bb), Some(pb)) => {
                        if ba == bb && pa == pb {
                            self.err_in(inst, a.body.span(), format!("found element `{}` between a point and itself, expected two different points (or bodies)", e.name.text));
                            None
                        } else {
                            Some((Attach { body: ba, at: pa }, Attach { body: bb, at: pb }))
                        }
                    }
                    _ => None,
                }
            }
        };
        let spring = e
            .spring
            .as_ref()
            .and_then(|x| self.param_expr(x, scope, Want::Params));
        let damper = e
            .damper
            .as_ref()
            .and_then(|x| self.param_expr(x, scope, Want::Params));
        let preload = e
            .preload
            .as_ref()
            .and_then(|x| self.param_expr(x, scope, Want::Params));
        if e.spring.is_none()
            && e.damper.is_none()
            && e.preload.is_none()
            && e.friction.is_none()
            && !e.support
        {
            self.err_in(inst, &e.name.span, format!("found element `{}` with neither `spring`, `damper`, `preload`, `friction` nor `support`, expected at least one", e.name.text));
        }
        let clearance = e
            .clearance
            .as_ref()
            .and_then(|x| self.param_expr(x, scope, Want::Params));
        if e.clearance.is_some() && e.spring.is_none() {
            self.err_in(inst, &e.name.span, format!("found `clearance` in element `{}` without a `spring`, expected the spring that acts beyond the clearance", e.name.text));
        }
        let friction = e.friction.as_ref().and_then(|f| {
            let level = self.param_expr(&f.level, scope, Want::Params);
            let amplitude = self.param_expr(&f.amplitude, scope, Want::Params);
            let frequency = self.param_expr(&f.frequency, scope, Want::Params);
            let of = match &f.of {
                None => None,
                Some(path) => match path.path_text() {
                    Some(t) => Some((self.full_name(inst, &t), path.span().clone())),
                    None => {
                        self.err_in(inst, path.span(), "found an expression after `of`, expected the name of an element (its force is the normal force)".to_string());
                        return None;
                    }
                },
            };
            if f.damping && of.is_some() {
                self.err_in(inst, path_span(f), "found `friction damping … of ELEMENT`, expected one of the two: an equivalent damping, or a ratio of an element's force".to_string());
                return None;
            }
            Some(Friction {
                damping: f.damping,
                level: level?,
                of,
                amplitude: amplitude?,
                frequency: frequency?,
            })
        });
        let guards: Vec<(String, String)> = e
            .guards
            .iter()
            .filter_map(|(kw, g)| Some((kw.clone(), self.guard_in(inst, g)?)))
            .collect();
        if e.preload.is_some() && dir.is_some_and(|d| d != Component::Vertical) {
            self.err_in(inst, &e.name.span, format!("found `preload` on the non-vertical element `{}`, expected it on a vertical element (the gravitational stiffness is derived for vertical forces)", e.name.text));
        }
        if e.support
            && dir.is_some_and(|d| {
                !matches!(d, Component::Vertical | Component::Spin | Component::Roll)
            })
        {
            self.err_in(inst, &e.name.span, format!("found `support` on element `{}` of direction {}, expected a vertical, spin (pitch) or roll support (the static equilibrium is vertical)", e.name.text, dir.expect("some")));
        }
        let count = match &e.count {
            Some(c) => match self.param_expr(c, scope, Want::Params) {
                Some(x) => match x.as_single_term() {
                    Some((r, m)) if m.is_one() && (r.is_negative() || r.is_zero()) => {
                        self.err_in(inst, c.span(), format!("found `count {x}`, expected a positive number of identical elements"));
                        None
                    }
                    _ => Some(x),
                },
                None => None,
            },
            None => Some(Expr::int(1)),
        };
        if let (Some(direction), Some((a, b)), Some(count)) = (dir, ends, count) {
            self.model.elements.push(Guarded {
                option,
                item: Element {
                    name,
                    span: e.name.span.clone(),
                    context: self.instances[inst].context.clone(),
                    direction,
                    a,
                    b,
                    spring,
                    damper,
                    count,
                    pair: e.pair,
                    preload,
                    support: e.support,
                    clearance,
                    friction,
                    guards,
                },
            });
        }
    }

    fn contact(&mut self, c: &'a syntax::ContactAst, scope: &Scope) {
        let inst = scope.inst;
        let Some(Some(body)) = self.body_of(&c.body, scope, false) else {
            return;
        };
        let wheels = match &c.wheels {
            None => None,
            Some((l, rr)) => match (
                self.body_of(l, scope, false).flatten(),
                self.body_of(rr, scope, false).flatten(),
            ) {
                (Some(l), Some(rr)) => Some((l, rr)),
                _ => None,
            },
        };
        let mut fields: BTreeMap<String, Vec<Expr>> = BTreeMap::new();
        let mut ok = true;
        let mut rails = None;
        for (key, args) in &c.fields {
            if key.text == "rails" {
                match args.as_slice() {
                    [a] => match self.body_of(a, scope, true) {
                        Some(b) => rails = b,
                        None => ok = false,
                    },
                    _ => {
                        self.err_in(
                            inst,
                            &key.span,
                            format!(
                                "found {} values for `rails`, expected one body (or `track`)",
                                args.len()
                            ),
                        );
                        ok = false;
                    }
                }
                continue;
            }
            let Some(&(_, n, _)) = CONTACT_FIELDS.iter().find(|f| f.0 == key.text) else {
                let names: Vec<&str> = CONTACT_FIELDS
                    .iter()
                    .map(|f| f.0)
                    .chain(["wheels", "rails"])
                    .collect();
                let hint = did_you_mean(&key.text, names.iter().copied());
                self.err_in(
                    inst,
                    &key.span,
                    format!(
                        "found `{}`, expected a contact statement ({}){hint}",
                        key.text,
                        names.join(", ")
                    ),
                );
                ok = false;
                continue;
            };
            if fields.contains_key(&key.text) {
                self.err_in(
                    inst,
                    &key.span,
                    format!(
                        "found `{}` a second time in a contact, expected it once",
                        key.text
                    ),
                );
                ok = false;
                continue;
            }
            if args.len() != n {
                self.err_in(
                    inst,
                    &key.span,
                    format!(
                        "found {} value(s) for `{}`, expected {n}",
                        args.len(),
                        key.text
                    ),
                );
                ok = false;
                continue;
            }
            let vals: Vec<Option<Expr>> = args
                .iter()
                .map(|a| self.param_expr(a, scope, Want::Params))
                .collect();
            if vals.iter().all(Option::is_some) {
                fields.insert(key.text.clone(), vals.into_iter().flatten().collect());
            } else {
                ok = false;
            }
        }
        for (f, _, what) in CONTACT_FIELDS {
            // `position` may be left out: a contact at the origin (one wheelset alone).
            if !matches!(*f, "position" | "saturation")
                && !fields.contains_key(*f)
                && !c.fields.iter().any(|(k, _)| k.text == *f)
            {
                let shown = c.body.path_text().unwrap_or_default();
                self.err_in(
                    inst,
                    c.body.span(),
                    format!("found contact on `{shown}` without `{f}`, expected `{f}` ({what})"),
                );
                ok = false;
            }
        }
        if !ok {
            return;
        }
        let mut take = |k: &str| fields.remove(k).expect("checked above");
        let (gauge, radius, creep, conicity, delta1, load, position) = (
            take("gauge").remove(0),
            take("radius").remove(0),
            take("creep"),
            take("conicity").remove(0),
            take("contact_angle_difference").remove(0),
            take("load").remove(0),
            fields
                .remove("position")
                .map_or_else(Expr::zero, |mut v| v.remove(0)),
        );
        let saturation = fields.remove("saturation").map(|mut v| v.remove(0));
        let saturation_guard = c
            .guards
            .iter()
            .find(|(k, _)| k == "saturation")
            .and_then(|(_, g)| self.guard_in(inst, g));
        let creep: [Expr; 4] = creep.try_into().expect("four creep coefficients");
        for (what, e) in [("gauge", &gauge), ("radius", &radius)] {
            if e.as_single_term().is_none() {
                self.err_in(inst, c.body.span(), format!("found {what} `{e}`, expected a single non-zero term (a parameter or a product of parameters): the creepages divide by it"));
                return;
            }
        }
        self.model.contacts.push(Contact {
            span: c.body.span().clone(),
            context: self.instances[inst].context.clone(),
            body,
            wheels,
            rails,
            gauge,
            radius,
            creep,
            conicity,
            contact_angle_difference: delta1,
            load,
            position,
            saturation,
            saturation_guard,
        });
    }

    fn point(&mut self, p: Option<&syntax::PointAst>, scope: &Scope) -> Option<[Expr; 3]> {
        match p {
            None => Some([Expr::zero(), Expr::zero(), Expr::zero()]),
            Some([a, b, c]) => {
                let (a, b, c) = (
                    self.param_expr(a, scope, Want::Params),
                    self.param_expr(b, scope, Want::Params),
                    self.param_expr(c, scope, Want::Params),
                );
                Some([a?, b?, c?])
            }
        }
    }

    /// A body (`Some(None)` for `track` when allowed); `None` after a diagnostic.
    fn body_of(&mut self, ast: &Ast, scope: &Scope, allow_track: bool) -> Option<Option<usize>> {
        let saved = std::mem::replace(&mut self.expect, Expect::Body { track: allow_track });
        let v = self.eval(ast, scope);
        self.expect = saved;
        let v = v?;
        if allow_track && matches!(v, Value::Track) {
            return Some(None);
        }
        match self.as_body(&v) {
            Some(b) => Some(Some(b)),
            None => {
                let also = if allow_track { " or `track`" } else { "" };
                let shown = ast.path_text().unwrap_or_else(|| "this".into());
                self.err_in(
                    scope.inst,
                    ast.span(),
                    format!("found {} `{shown}`, expected a body{also}", v.describe()),
                );
                None
            }
        }
    }

    /// A body, or an instance's `self` body.
    fn as_body(&self, v: &Value) -> Option<usize> {
        match v {
            Value::Body(b) => Some(*b),
            Value::Instance(i) => self.self_body(*i),
            _ => None,
        }
    }

    fn self_body(&self, inst: usize) -> Option<usize> {
        match self.instances[inst].names.get("self") {
            Some(Local::Body(b)) => Some(*b),
            _ => None,
        }
    }

    // ---- Expressions -----------------------------------------------------

    /// An expression of parameters only (or with `V`, `want` = ParamsSpeed).
    fn param_expr(&mut self, ast: &Ast, scope: &Scope, want: Want) -> Option<Expr> {
        let v = self.eval_quantity(ast, scope, want)?;
        let (lin, konst) = v;
        if !lin.is_zero() {
            let what = if want == Want::ParamsSpeed {
                "parameters and the speed `V`"
            } else {
                "parameters"
            };
            self.err_in(
                scope.inst,
                ast.span(),
                format!(
                    "found an expression of coordinates or motions, expected one of {what} only"
                ),
            );
            return None;
        }
        if want != Want::ParamsSpeed && konst.symbols().any(|s| s == SPEED) {
            self.err_in(scope.inst, ast.span(), "found the speed `V`, expected parameters only (the speed may stand in `spin_rate`)");
            return None;
        }
        Some(konst)
    }

    /// A linear combination of coordinates and motions, every term holding one.
    fn lin(&mut self, ast: &Ast, scope: &Scope) -> Option<Lin> {
        let (lin, konst) = self.eval_quantity(ast, scope, Want::Motion)?;
        if !konst.is_zero() {
            self.err_in(scope.inst, ast.span(), format!("found a term with no coordinate ({konst}), expected a linear combination of coordinates such as `a1/a*x`"));
            return None;
        }
        if lin.terms().any(|(_, e)| e.symbols().any(|s| s == SPEED)) {
            self.err_in(
                scope.inst,
                ast.span(),
                "found the speed `V` in a motion, expected parameters as coefficients",
            );
            return None;
        }
        Some(lin)
    }

    fn eval_quantity(&mut self, ast: &Ast, scope: &Scope, want: Want) -> Option<(Lin, Expr)> {
        let e = if want == Want::Motion {
            Expect::Motion
        } else {
            Expect::Params
        };
        let saved = std::mem::replace(&mut self.expect, e);
        let v = self.eval(ast, scope);
        self.expect = saved;
        let v = v?;
        match v {
            Value::Quantity(l, k) => Some((l, k)),
            other => {
                let expected = match want {
                    Want::Motion => "a linear combination of coordinates and motions",
                    _ => "an expression of parameters",
                };
                self.err_in(
                    scope.inst,
                    ast.span(),
                    format!("found {}, expected {expected}", other.describe()),
                );
                None
            }
        }
    }

    /// The value of input `name` of instance `inst`: its argument, read in the
    /// using scope, or its default, read in the block's own.
    fn input(&mut self, inst: usize, name: &str) -> Option<Value> {
        if let Some(v) = self.instances[inst].inputs.get(name) {
            return v.clone();
        }
        let bi = self.instances[inst].block?;
        let decl = self.blocks[bi]
            .inputs
            .iter()
            .find(|i| i.name.text == name)
            .copied()?;
        if self.input_depth >= 256 {
            self.err_in(inst, &decl.name.span, format!("found input `{name}` read through a chain of more than 256 inputs, expected a shorter chain"));
            return None;
        }
        if !self.instances[inst].reading.insert(name.to_string()) {
            self.err_in(inst, &decl.name.span, format!("found input `{name}` defined through itself, expected a value that does not depend on it"));
            return None;
        }
        let arg = self.instances[inst]
            .args
            .iter()
            .find(|(k, _)| k.text == name)
            .map(|(_, a)| *a);
        let parent = self.instances[inst]
            .parent
            .expect("a block instance has a parent");
        self.input_depth += 1;
        let value = match (arg, &decl.default) {
            (Some(a), _) => self.eval(a, &Scope::of(parent)),
            (None, Some(d)) => self.eval(d, &Scope::of(inst)),
            (None, None) => None,
        };
        self.input_depth -= 1;
        let value = value.and_then(|v| self.check_input_kind(inst, decl, arg, v));
        self.instances[inst].reading.remove(name);
        self.instances[inst]
            .inputs
            .insert(name.to_string(), value.clone());
        value
    }

    fn check_input_kind(
        &mut self,
        inst: usize,
        decl: &syntax::InputAst,
        arg: Option<&Ast>,
        v: Value,
    ) -> Option<Value> {
        let ok = match decl.kind {
            InputKind::Expr => matches!(v, Value::Quantity(..)),
            InputKind::Body => self.as_body(&v).is_some() || matches!(v, Value::Track),
            InputKind::List => matches!(v, Value::List(_)),
            InputKind::Instance => matches!(v, Value::Instance(_)),
        };
        if ok {
            return Some(v);
        }
        let expected = match decl.kind {
            InputKind::Expr => "an expression",
            InputKind::Body => "a body (an instance with a `self` body, or `track`)",
            InputKind::List => "a list `[a, b, …]`",
            InputKind::Instance => "an instance of a block",
        };
        let (span, at) = match arg {
            Some(a) => (
                a.span().clone(),
                self.instances[inst].parent.expect("parent"),
            ),
            None => (decl.name.span.clone(), inst),
        };
        self.err_in(
            at,
            &span,
            format!(
                "found {} for input `{}`, expected {expected}",
                v.describe(),
                decl.name.text
            ),
        );
        None
    }

    /// The value of a name in `scope`: a loop variable, an input, a local body
    /// or instance, at the top level a coordinate, a parameter (bound in this
    /// instance), or the speed.
    fn name_value(&mut self, n: &Name, scope: &Scope) -> Option<Value> {
        if let Some((_, v)) = scope.bound.iter().rev().find(|(k, _)| *k == n.text) {
            return Some(v.clone());
        }
        let inst = scope.inst;
        if inst == usize::MAX {
            // Model-level declarations (neglect, check): parameters only.
            return match self.params.get(&n.text) {
                Some(_) => Some(Value::Quantity(Lin::zero(), Expr::symbol(&n.text))),
                None if n.text == SPEED => Some(Value::Quantity(Lin::zero(), Expr::symbol(SPEED))),
                None => {
                    self.err(
                        &n.span,
                        format!("found unknown name `{}`, expected a parameter", n.text),
                    );
                    None
                }
            };
        }
        let block = self.instances[inst].block;
        if let Some(bi) = block
            && self.blocks[bi].inputs.iter().any(|i| i.name.text == n.text)
        {
            return self.input(inst, &n.text);
        }
        if let Some(local) = self.instances[inst].names.get(&n.text) {
            return Some(match local {
                Local::Body(b) => Value::Body(*b),
                Local::Instance(i) => Value::Instance(*i),
            });
        }
        if n.text == SPEED {
            return Some(Value::Quantity(Lin::zero(), Expr::symbol(SPEED)));
        }
        if n.text == "track" {
            return Some(Value::Track);
        }
        if block.is_none()
            && let Some(&ci) = self.coords.get(&n.text)
        {
            return Some(Value::Quantity(Lin::coord(ci), Expr::zero()));
        }
        if self.params.contains_key(&n.text) {
            if let Some(bi) = block
                && !self.blocks[bi].params.contains_key(&n.text)
            {
                let b = &self.blocks[bi];
                let msg = format!(
                    "found parameter `{}` in block `{}`, expected an input or one of the parameters the block declares it uses (add it to its `parameters` at {})",
                    n.text, b.name, b.span
                );
                self.err_in(inst, &n.span, msg);
                return None;
            }
            let e = self.instances[inst]
                .env
                .get(&n.text)
                .cloned()
                .unwrap_or_else(|| Expr::symbol(&n.text));
            return Some(Value::Quantity(Lin::zero(), e));
        }
        let kind = if self.coords.contains_key(&n.text) {
            "coordinate"
        } else if matches!(self.expect, Expect::Body { .. }) {
            "unknown body"
        } else {
            "unknown name"
        };
        let mut names: Vec<&str> = self.instances[inst]
            .names
            .keys()
            .map(String::as_str)
            .collect();
        let in_block = block.map(|bi| self.blocks[bi].name.clone());
        if let Some(bi) = block {
            names.extend(self.blocks[bi].inputs.iter().map(|i| i.name.text.as_str()));
            if !matches!(self.expect, Expect::Body { .. }) {
                names.extend(self.blocks[bi].params.keys().map(String::as_str));
            }
        } else if !matches!(self.expect, Expect::Body { .. }) {
            if self.expect != Expect::Params {
                names.extend(self.coords.keys().map(String::as_str));
            }
            names.extend(self.params.keys().map(String::as_str));
        }
        let hint = did_you_mean(&n.text, names);
        let base = match self.expect {
            Expect::Body { track: true } => "a declared body or `track`",
            Expect::Body { track: false } => "a declared body",
            Expect::Params => "a parameter",
            Expect::Motion => "a parameter or a coordinate",
            Expect::Anything => "a parameter, a coordinate, a body or an instance",
        };
        let expected = match in_block {
            Some(b) => format!(
                "{base} (in block `{b}`: an input, a body or instance of the block, or a parameter it declares; a block sees coordinates only through its inputs)"
            ),
            None => base.to_string(),
        };
        self.err_in(
            inst,
            &n.span,
            format!("found {kind} `{}`, expected {expected}{hint}", n.text),
        );
        None
    }

    /// The member `n` of value `v` (`front.frame`, `frame.roll`, `ws.at`).
    fn member(&mut self, v: Value, n: &Name, scope: &Scope) -> Option<Value> {
        if let Some(c) = Component::parse(&n.text) {
            if let Some(b) = self.as_body(&v) {
                return Some(Value::Quantity(Lin::atom(Atom::Motion(b, c)), Expr::zero()));
            }
            if matches!(v, Value::Track) {
                // The track's irregularity under a contact (crate::inputs).
                return Some(Value::Quantity(Lin::atom(Atom::Track(c)), Expr::zero()));
            }
        }
        match v {
            Value::Instance(i) => {
                if let Some(local) = self.instances[i].names.get(&n.text) {
                    return Some(match local {
                        Local::Body(b) => Value::Body(*b),
                        Local::Instance(j) => Value::Instance(*j),
                    });
                }
                if let Some(bi) = self.instances[i].block
                    && self.blocks[bi].inputs.iter().any(|x| x.name.text == n.text)
                {
                    return self.input(i, &n.text);
                }
                let mut names: Vec<String> = self.instances[i].names.keys().cloned().collect();
                if let Some(bi) = self.instances[i].block {
                    names.extend(self.blocks[bi].inputs.iter().map(|x| x.name.text.clone()));
                }
                let hint = did_you_mean(&n.text, names.iter().map(String::as_str));
                self.err_in(
                    scope.inst,
                    &n.span,
                    format!(
                        "found `{}`, expected a body, instance or input of instance `{}`{hint}",
                        n.text, self.instances[i].path
                    ),
                );
                None
            }
            Value::List(items) => items
                .into_iter()
                .map(|x| self.member(x, n, scope))
                .collect::<Option<Vec<_>>>()
                .map(Value::List),
            Value::Body(b) => {
                self.err_in(
                    scope.inst,
                    &n.span,
                    format!(
                        "found `{}` after body `{}`, expected a motion component ({})",
                        n.text,
                        self.model.bodies[b].name,
                        Component::names()
                    ),
                );
                None
            }
            Value::Track => {
                self.err_in(
                    scope.inst,
                    &n.span,
                    format!(
                        "found `{}` after `track`, expected a motion component ({}): the track's irregularity under a contact",
                        n.text,
                        Component::names()
                    ),
                );
                None
            }
            Value::Quantity(..) => {
                self.err_in(scope.inst, &n.span, format!("found `.{}` after an expression, expected it after a body, an instance or a list", n.text));
                None
            }
        }
    }

    /// The value of `ast`; exact arithmetic that overflows (or grows past the
    /// limits of [`crate::expr`]) is an error at the operation that did it.
    fn eval(&mut self, ast: &Ast, scope: &Scope) -> Option<Value> {
        let v = self.eval_inner(ast, scope);
        if let Some(t) = crate::expr::take_trouble() {
            let span = match ast {
                Ast::Sum(_, rest) | Ast::Product(_, rest) => {
                    rest.last().map(|(_, _, s)| s).unwrap_or(ast.span())
                }
                _ => ast.span(),
            };
            self.err_at(scope, span, format!("found an expression whose exact value has {}, expected one the generator can hold exactly (a smaller number or power, fewer terms)", t.describe()));
            return None;
        }
        v
    }

    fn eval_inner(&mut self, ast: &Ast, scope: &Scope) -> Option<Value> {
        let q = |l: Lin, k: Expr| Some(Value::Quantity(l, k));
        match ast {
            Ast::Num(text, span) => match Rational::parse_decimal(text) {
                Some(r) => q(Lin::zero(), Expr::constant(r)),
                None => {
                    self.err_at(scope, span, format!("found `{text}`, expected a decimal number (at most 30 digits and a power of ten within ±30)"));
                    None
                }
            },
            Ast::Path(parts) => {
                let mut v = self.name_value(&parts[0], scope)?;
                for n in &parts[1..] {
                    v = self.member(v, n, scope)?;
                }
                Some(v)
            }
            Ast::List(items, _) => items
                .iter()
                .map(|a| self.eval(a, scope))
                .collect::<Option<Vec<_>>>()
                .map(Value::List),
            Ast::Call(f, args) => self.call(f, args, scope),
            Ast::Neg(a, _) => match self.eval(a, scope)? {
                Value::Quantity(l, k) => q(-&l, k.neg()),
                other => {
                    self.err_at(
                        scope,
                        a.span(),
                        format!(
                            "found `-` before {}, expected an expression",
                            other.describe()
                        ),
                    );
                    None
                }
            },
            Ast::Sum(first, rest) => {
                let (mut l, mut k) = self.operand(first, scope)?;
                let mut ok = true;
                for (op, term, _) in rest {
                    match self.operand(term, scope) {
                        Some((tl, tk)) if *op == '+' => {
                            if !tl.is_zero() {
                                l = &l + &tl;
                            }
                            k.add_assign(&tk);
                        }
                        Some((tl, tk)) => {
                            if !tl.is_zero() {
                                l = &l - &tl;
                            }
                            k.add_assign(&tk.neg());
                        }
                        None => ok = false,
                    }
                }
                ok.then_some(Value::Quantity(l, k))
            }
            Ast::Product(first, rest) => {
                let (mut l, mut k) = self.operand(first, scope)?;
                let mut ok = true;
                for (op, factor, span) in rest {
                    let Some((fl, fk)) = self.operand(factor, scope) else {
                        ok = false;
                        continue;
                    };
                    if *op == '*' {
                        match (l.is_zero(), fl.is_zero()) {
                            (_, true) => {
                                l = &l * &fk;
                                k = k.mul(&fk);
                            }
                            (true, false) => {
                                l = &fl * &k;
                                k = fk.mul(&k);
                            }
                            (false, false) => {
                                self.err_at(scope, span, "found a product of two coordinates or motions, expected a linear combination of coordinates such as `a1/a*x`");
                                ok = false;
                            }
                        }
                    } else {
                        if !fl.is_zero() {
                            self.err_at(scope, span, "found division by a coordinate or motion, expected a linear combination");
                            ok = false;
                            continue;
                        }
                        match Expr::int(1).div(&fk) {
                            Some(inv) => {
                                l = &l * &inv;
                                k = k.mul(&inv);
                            }
                            None => {
                                self.err_at(scope, span, "found division by a sum or by zero, expected a single-term denominator");
                                ok = false;
                            }
                        }
                    }
                }
                ok.then_some(Value::Quantity(l, k))
            }
            Ast::Pow(a, p, span) => {
                let (l, k) = self.operand(a, scope)?;
                if !l.is_zero() {
                    if *p == 1 {
                        return q(l, k);
                    }
                    self.err_at(
                        scope,
                        span,
                        "found a power of a coordinate or motion, expected a linear combination",
                    );
                    return None;
                }
                match k.pow(*p) {
                    Some(e) => q(Lin::zero(), e),
                    None => {
                        self.err_at(
                            scope,
                            span,
                            "found a negative power of a sum, expected a power of a single term",
                        );
                        None
                    }
                }
            }
        }
    }

    fn err_at(&mut self, scope: &Scope, span: &Span, msg: impl Into<String>) {
        if scope.inst == usize::MAX {
            self.err(span, msg);
        } else {
            self.err_in(scope.inst, span, msg);
        }
    }

    fn operand(&mut self, ast: &Ast, scope: &Scope) -> Option<(Lin, Expr)> {
        match self.eval(ast, scope)? {
            Value::Quantity(l, k) => Some((l, k)),
            other => {
                let shown = ast
                    .path_text()
                    .map(|t| format!(" `{t}`"))
                    .unwrap_or_default();
                self.err_at(scope, ast.span(), format!("found {}{shown} in arithmetic, expected an expression (a body's motion is `BODY.lateral`, `BODY.roll`, …)", other.describe()));
                None
            }
        }
    }

    fn call(&mut self, f: &Name, args: &[Ast], scope: &Scope) -> Option<Value> {
        let [arg] = args else {
            self.err_at(
                scope,
                &f.span,
                format!(
                    "found {} argument(s) to `{}`, expected one",
                    args.len(),
                    f.text
                ),
            );
            return None;
        };
        let v = self.eval(arg, scope)?;
        let items = match v {
            Value::List(items) => items,
            other => vec![other],
        };
        match f.text.as_str() {
            "count" => Some(Value::Quantity(Lin::zero(), Expr::int(items.len() as i128))),
            "sum" | "mean" => {
                let n = items.len() as i128;
                if items.is_empty() {
                    self.err_at(
                        scope,
                        arg.span(),
                        format!(
                            "found an empty list in `{}`, expected at least one item",
                            f.text
                        ),
                    );
                    return None;
                }
                let (mut l, mut k) = (Lin::zero(), Expr::zero());
                for it in items {
                    match it {
                        Value::Quantity(il, ik) => {
                            l = &l + &il;
                            k = k.add(&ik);
                        }
                        other => {
                            self.err_at(scope, arg.span(), format!("found {} in `{}`, expected expressions (a body's motion is `BODY.roll`)", other.describe(), f.text));
                            return None;
                        }
                    }
                }
                if f.text == "mean" {
                    let share = Expr::constant(Rational::new(1, n));
                    l = &l * &share;
                    k = k.mul(&share);
                }
                Some(Value::Quantity(l, k))
            }
            other => {
                let hint = did_you_mean(other, ["mean", "sum", "count"]);
                self.err_at(
                    scope,
                    &f.span,
                    format!("found function `{other}`, expected mean, sum or count{hint}"),
                );
                None
            }
        }
    }

    // ---- Warnings --------------------------------------------------------

    fn unused_inputs(&mut self) {
        for bi in 0..self.blocks.len() {
            let used = self.instances.iter().any(|i| i.block == Some(bi));
            if !used {
                continue;
            }
            let unread: Vec<(String, Span)> = self.blocks[bi]
                .inputs
                .iter()
                .filter(|i| !self.input_referenced(bi, &i.name.text))
                .map(|i| (i.name.text.clone(), i.name.span.clone()))
                .collect();
            for (name, span) in unread {
                let block = self.blocks[bi].name.clone();
                self.diags.push(Diagnostic::warning(
                    span,
                    format!("found input `{name}` of block `{block}` that the block never uses, expected every input to be used (remove it, or use it)"),
                ));
            }
        }
    }

    /// Whether the block's own statements refer to input `name` (an input read
    /// only to report a bad argument does not count).
    fn input_referenced(&self, bi: usize, name: &str) -> bool {
        fn in_ast(a: &Ast, name: &str) -> bool {
            match a {
                Ast::Num(..) => false,
                Ast::Path(p) => p[0].text == name,
                Ast::Call(_, args) | Ast::List(args, _) => args.iter().any(|x| in_ast(x, name)),
                Ast::Neg(x, _) | Ast::Pow(x, _, _) => in_ast(x, name),
                Ast::Sum(f, rest) | Ast::Product(f, rest) => {
                    in_ast(f, name) || rest.iter().any(|(_, x, _)| in_ast(x, name))
                }
            }
        }
        fn in_point(p: &Option<syntax::PointAst>, name: &str) -> bool {
            p.as_ref()
                .is_some_and(|p| p.iter().any(|x| in_ast(x, name)))
        }
        fn in_items(items: &[Item], name: &str) -> bool {
            items.iter().any(|it| match it {
                Item::Input(i) => i.default.as_ref().is_some_and(|d| in_ast(d, name)),
                Item::Body(b) => {
                    b.parent
                        .as_ref()
                        .is_some_and(|(p, at)| in_ast(p, name) || in_point(at, name))
                        || b.stmts.iter().any(|s| match s {
                            syntax::BodyStmt::Mass(_, e)
                            | syntax::BodyStmt::Inertia(_, _, e)
                            | syntax::BodyStmt::SpinRate(_, e)
                            | syntax::BodyStmt::Weight(_, e)
                            | syntax::BodyStmt::Motion(_, e, _)
                            | syntax::BodyStmt::Equation(_, e, _) => in_ast(e, name),
                        })
                }
                Item::Element(e) => {
                    e.between.as_ref().is_some_and(|(a, b)| {
                        in_ast(&a.body, name)
                            || in_point(&a.at, name)
                            || in_ast(&b.body, name)
                            || in_point(&b.at, name)
                    }) || [&e.spring, &e.damper, &e.count, &e.preload]
                        .iter()
                        .any(|x| x.as_ref().is_some_and(|x| in_ast(x, name)))
                }
                Item::Contact(c) => {
                    in_ast(&c.body, name)
                        || c.wheels
                            .as_ref()
                            .is_some_and(|(l, r)| in_ast(l, name) || in_ast(r, name))
                        || c.fields
                            .iter()
                            .any(|(_, a)| a.iter().any(|x| in_ast(x, name)))
                }
                Item::Use(u) => u.args.iter().any(|(_, a)| in_ast(a, name)),
                Item::Each(e) => in_ast(&e.list, name) || in_items(&e.items, name),
                Item::Output(o) => in_ast(&o.of, name) || in_point(&o.at, name),
                _ => false,
            })
        }
        in_items(&self.blocks[bi].ast.items, name)
    }
}

/// Parses one expression in model-file syntax over the given symbols (and `V`),
/// e.g. a matrix element transcribed from the report for the audit.
pub fn parse_expression(
    file: &str,
    line: usize,
    text: &str,
    symbols: &[&str],
) -> Result<Expr, Vec<Diagnostic>> {
    let mut diags = Vec::new();
    let mut toks = syntax::lex(file, text, &mut diags);
    for t in &mut toks {
        t.span.line = line;
    }
    let ast = syntax::parse_expr(&toks, &mut diags);
    let mut r = Resolver {
        diags,
        model: Model {
            name: String::new(),
            title: String::new(),
            source: String::new(),
            file: file.to_string(),
            options: Vec::new(),
            variants: Vec::new(),
            params: Vec::new(),
            coords: Vec::new(),
            sets: Vec::new(),
            gravity: None,
            defaults: Vec::new(),
            bodies: Vec::new(),
            elements: Vec::new(),
            contacts: Vec::new(),
            neglects: Vec::new(),
            checks: Vec::new(),
            outputs: Vec::new(),
            warnings: Vec::new(),
        },
        params: symbols
            .iter()
            .enumerate()
            .map(|(i, s)| (s.to_string(), i))
            .collect(),
        coords: BTreeMap::new(),
        options: BTreeSet::new(),
        blocks: Vec::new(),
        block_index: BTreeMap::new(),
        instances: Vec::new(),
        block_params: BTreeMap::new(),
        body_decl: Vec::new(),
        declared: BTreeMap::new(),
        expect: Expect::Anything,
        input_depth: 0,
    };
    let e = ast.and_then(|a| r.param_expr(&a, &Scope::of(usize::MAX), Want::ParamsSpeed));
    match e {
        Some(e) if r.diags.is_empty() => Ok(e),
        _ => Err(r.diags),
    }
}

/// Where a `friction … of ELEMENT` statement names its element.
fn path_span(f: &syntax::FrictionAst) -> &Span {
    f.of.as_ref().map_or(f.level.span(), |p| p.span())
}

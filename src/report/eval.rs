//! The evaluator of the declared cases: the vocabulary of quantities the
//! report's cases are made of, computed from the built-in models, and the one
//! place a case's values, verdict and texts are worked out.
//!
//! A case's `let` values are computed on demand, once per scope: the case as
//! declared, and each hypothesis, whose changes (a variant, another set or model,
//! parameter changes, a value declared anew) apply to every run computed in its
//! scope. `KEY.name` is the value `name` under hypothesis `KEY`.
//!
//! The quantities:
//! - `critical(RUN)`: the critical speed (mph; 0 when unstable from the range's
//!   lower end, +inf when stable over it); fields `hz` (the crossing's frequency),
//!   `fps`; shown as `79.95 mph, 1.600 Hz`, or in words when there is no crossing.
//! - `crossings(RUN, spin=COORD)`: every crossing, each a spin mode (most of its
//!   kinetic energy in COORD) or a hunting mode; `matches(x, "65 unstable, 146
//!   stable", tol)` compares the spin-mode ones with the report's.
//! - `phase(CRITICAL, COORD, REFERENCE)`: the critical mode's phase of COORD
//!   relative to REFERENCE (degrees, in (-180, 180]).
//! - `unstable_hz(RUN, mph)`: frequencies of the unstable oscillatory modes.
//! - `param(RUN, NAME)`: a parameter's value.
//! - `elasticity(RUN, NAME)`: the critical speed's sensitivity to one parameter
//!   at the run's critical crossing (`numeric::design::rates_of`, the
//!   implicit-function theorem of `railstab sensitivity`, every parameter's at
//!   once from the run's cached search); fields `elasticity` (p/V_c · ∂V_c/∂p),
//!   `derivative` (mph per unit of p), `value` (p), `mph` (V_c), and `why` (the
//!   reason there is no derivative, "" when there is; both numbers are then NaN).
//! - `box_load(MODEL, empty, tofc_uniform, tofc_top, cofc_bottom, cofc_uniform)`:
//!   Figure 5.10's reconstruction (`super::reconstruct`).
//! - `bisect(r in LO..HI, CONDITION)`: where CONDITION turns true (geometric
//!   bisection, 20 steps; fields `lo`, `hi`, `mid`; NaN unless false at LO and
//!   true at HI).
//! - `each(x in LIST, EXPR)` (or `k in 0..24`, whole numbers, both ends included),
//!   `min`, `max`, `argmax(xs, ys)` (the x of the first largest y), `all`, `any`,
//!   `len`, `join(list, sep)`, `flatten`, `if(c, a, b)`, `pct(a, b)` =
//!   100 (a/b − 1), `abs`, `sqrt`, `log10`, `wrap` (degrees into (-180, 180]),
//!   `fps(mph)`, `pi`, `case(ID)` (a case's givens and report).
//!
//! RUN is `MODEL[, SET][, NAME=VALUE | NAME*=FACTOR …][, speeds=LO..HI]` (the
//! chapter's set and speed range by default), or `run(…)`/`study(FIGURE, x)` (the
//! runs of a declared parameter-study figure at axis value x) with changes after it.

use std::cell::RefCell;
use std::collections::{BTreeMap, HashMap, HashSet};
use std::sync::{Arc, Mutex, OnceLock};

use crate::Error;
use crate::command;
use crate::model::params::{self, Override, Values};
use crate::model::{self, Model};
use crate::numeric::analysis::{self, Direction, ModeKind, Stability};
use crate::numeric::design::{self, CriticalRates};
use crate::report::decl::{Case, Change, Decls, Verdict};
use crate::report::lang::{Arg, Bind, Cmp, Expr, Op, Piece, Spec, Template};
use crate::report::reconstruct;
use crate::speed::{fps_to_mph, mph_to_fps};

/// A run: a model with a set, changes, and the speed range of its crossing search.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    pub model: String,
    pub set: String,
    pub overrides: Vec<Override>,
    pub lo_fps: f64,
    pub hi_fps: f64,
    /// The range in mph as written, for words.
    pub mph: (f64, f64),
}

impl Run {
    fn key(&self) -> String {
        let ov: Vec<String> = self
            .overrides
            .iter()
            .map(|o| match o {
                Override::Set(n, v) => format!("{n}={:x}", v.to_bits()),
                Override::Scale(n, v) => format!("{n}*{:x}", v.to_bits()),
            })
            .collect();
        format!(
            "{}|{}|{}|{:x}|{:x}",
            self.model,
            self.set,
            ov.join(","),
            self.lo_fps.to_bits(),
            self.hi_fps.to_bits()
        )
    }

    fn values(&self) -> Result<(&'static Model, Values), Error> {
        let m = model::find(&self.model)?;
        Ok((m, params::resolve(m, Some(&self.set), &self.overrides)?))
    }
}

/// A critical-speed search's result.
#[derive(Clone, Debug)]
pub struct Critical {
    pub run: Run,
    pub st: Arc<Stability>,
}

impl Critical {
    /// The critical speed as a number to compare (mph): 0 when unstable from the
    /// lowest speed, +∞ when stable over the whole range (so a maximum search keeps
    /// it and a threshold counts it as above).
    pub fn mph(&self) -> f64 {
        if self.st.unstable_at_lo > 0 {
            0.0
        } else {
            self.st
                .critical()
                .map_or(f64::INFINITY, |c| fps_to_mph(c.speed_fps))
        }
    }
    fn text(&self) -> String {
        if self.st.unstable_at_lo > 0 {
            return format!(
                "unstable at {:.0} mph already (critical speed zero)",
                fps_to_mph(self.st.lo_fps)
            );
        }
        match self.st.critical() {
            Some(c) => format!(
                "{:.2} mph, {:.3} Hz",
                fps_to_mph(c.speed_fps),
                c.frequency_hz
            ),
            None => "stable over the range".into(),
        }
    }
}

/// The crossings of a run, each labelled spin mode or hunting mode.
#[derive(Clone, Debug)]
pub struct Crossings {
    pub mph: (f64, f64),
    /// (speed mph, direction, frequency Hz, spin mode).
    pub list: Vec<(f64, Direction, f64, bool)>,
}

impl Crossings {
    fn text(&self) -> String {
        if self.list.is_empty() {
            return format!("no crossing in {}..{} mph", self.mph.0, self.mph.1);
        }
        self.list
            .iter()
            .map(|(v, d, f, spin)| {
                format!(
                    "{v:.2} mph {} ({}, {f:.2} Hz)",
                    d.as_str(),
                    if *spin { "spin mode" } else { "hunting mode" }
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    }
}

#[derive(Clone, Debug)]
pub enum Value {
    Num(f64),
    Bool(bool),
    Text(String),
    List(Vec<Value>),
    Record(Arc<BTreeMap<String, Value>>),
    Run(Arc<Run>),
    Critical(Arc<Critical>),
    Crossings(Arc<Crossings>),
}

impl Value {
    fn kind(&self) -> &'static str {
        match self {
            Value::Num(_) => "a number",
            Value::Bool(_) => "a condition",
            Value::Text(_) => "a text",
            Value::List(_) => "a list",
            Value::Record(_) => "a record",
            Value::Run(_) => "a run",
            Value::Critical(_) => "a critical speed",
            Value::Crossings(_) => "crossings",
        }
    }
    pub fn num(&self) -> Result<f64, Error> {
        match self {
            Value::Num(x) => Ok(*x),
            Value::Critical(c) => Ok(c.mph()),
            v => Err(Error::new(format!("expected a number, found {}", v.kind()))),
        }
    }
    fn bool(&self) -> Result<bool, Error> {
        match self {
            Value::Bool(b) => Ok(*b),
            v => Err(Error::new(format!(
                "expected a condition, found {}",
                v.kind()
            ))),
        }
    }
    fn list(&self) -> Result<&[Value], Error> {
        match self {
            Value::List(l) => Ok(l),
            v => Err(Error::new(format!("expected a list, found {}", v.kind()))),
        }
    }
    /// The value in a text, formatted by `spec`.
    pub fn format(&self, spec: &Spec) -> Result<String, Error> {
        Ok(match self {
            Value::Num(x) => spec.number(*x),
            Value::Bool(b) => b.to_string(),
            Value::Text(s) => s.clone(),
            Value::Critical(c) if spec.is_plain() => c.text(),
            Value::Critical(c) => spec.number(c.mph()),
            Value::Crossings(c) => c.text(),
            Value::List(l) => l
                .iter()
                .map(|v| v.format(spec))
                .collect::<Result<Vec<_>, _>>()?
                .join(", "),
            v => {
                return Err(Error::new(format!(
                    "{} cannot be shown in a text",
                    v.kind()
                )));
            }
        })
    }
}

/// One critical-speed search, done once by whichever case needs it first.
type Search = OnceLock<Result<Arc<Stability>, Error>>;

/// One run's parameter derivatives at its critical speed, likewise once.
type Rates = OnceLock<Result<Arc<CriticalRates>, Error>>;

/// What cases share while they are evaluated: the declarations and every
/// critical-speed search done so far (cases run in parallel and each search is
/// done once, whichever case needs it first).
pub struct Ctx {
    pub decls: &'static Decls,
    runs: Mutex<HashMap<String, Arc<Search>>>,
    rates: Mutex<HashMap<String, Arc<Rates>>>,
}

impl Ctx {
    pub fn new(decls: &'static Decls) -> Ctx {
        Ctx {
            decls,
            runs: Mutex::new(HashMap::new()),
            rates: Mutex::new(HashMap::new()),
        }
    }

    /// Every parameter's derivatives at the run's critical speed, from its
    /// (shared) search.
    fn rates(&self, run: &Run) -> Result<Arc<CriticalRates>, Error> {
        let cell = self
            .rates
            .lock()
            .expect("rates cache")
            .entry(run.key())
            .or_default()
            .clone();
        cell.get_or_init(|| {
            let st = self.stability(run)?;
            let (m, v) = run.values()?;
            design::rates_of(m, &v, (*st).clone()).map(Arc::new)
        })
        .clone()
    }

    fn stability(&self, run: &Run) -> Result<Arc<Stability>, Error> {
        let cell = self
            .runs
            .lock()
            .expect("run cache")
            .entry(run.key())
            .or_default()
            .clone();
        cell.get_or_init(|| {
            let (m, v) = run.values()?;
            analysis::stability(m, &v, run.lo_fps, run.hi_fps).map(Arc::new)
        })
        .clone()
    }

    /// A declared figure's command, parsed as the command line parses it.
    fn figure_command(&self, id: &str) -> Result<command::Command, Error> {
        let f = self
            .decls
            .figure(id)
            .ok_or_else(|| Error::new(format!("no figure `{id}` declared")))?;
        let words: Vec<&str> = f.command.iter().map(String::as_str).collect();
        Ok(command::parse(&words)?.command)
    }
}

/// One case worked out: every text as `reproduce` shows it, and the verdict.
#[derive(Clone, Debug)]
pub struct Outcome {
    pub chapter: u8,
    pub id: String,
    pub reference: String,
    pub quantity: String,
    pub report: String,
    pub ours: String,
    pub difference: String,
    pub tolerance: String,
    pub verdict: Verdict,
    /// (name, result) of each hypothesis shown.
    pub hypotheses: Vec<(String, String)>,
    pub note: String,
}

/// Where names are looked up: a case's values (in its scopes), or fixed facts
/// (a figure's computed values).
pub struct Env<'a> {
    ctx: &'a Ctx,
    case: Option<&'a Case>,
    facts: BTreeMap<String, Value>,
    memo: RefCell<HashMap<(usize, String), Value>>,
    busy: RefCell<HashSet<(usize, String)>>,
}

type Locals = Vec<(String, Value)>;

impl<'a> Env<'a> {
    pub fn for_case(ctx: &'a Ctx, case: &'a Case) -> Env<'a> {
        Env {
            ctx,
            case: Some(case),
            facts: BTreeMap::new(),
            memo: RefCell::default(),
            busy: RefCell::default(),
        }
    }

    pub fn with_facts(ctx: &'a Ctx, facts: BTreeMap<String, Value>) -> Env<'a> {
        Env {
            ctx,
            case: None,
            facts,
            memo: RefCell::default(),
            busy: RefCell::default(),
        }
    }

    /// The scope of hypothesis `key` (0 is the case as declared).
    fn scope_of(&self, key: &str) -> Option<usize> {
        self.case?
            .hypotheses
            .iter()
            .position(|h| h.key == key)
            .map(|i| i + 1)
    }

    fn changes(&self, scope: usize) -> &[Change] {
        match (self.case, scope) {
            (Some(c), s) if s > 0 => &c.hypotheses[s - 1].changes,
            _ => &[],
        }
    }

    fn let_expr(&self, name: &str, scope: usize) -> Option<&'a Expr> {
        let case = self.case?;
        if scope > 0 {
            let own = case.hypotheses[scope - 1]
                .changes
                .iter()
                .rev()
                .find_map(|c| match c {
                    Change::Let(n, e) if n == name => Some(e),
                    _ => None,
                });
            if own.is_some() {
                return own;
            }
        }
        case.lets
            .iter()
            .rev()
            .find(|(n, _)| n == name)
            .map(|(_, e)| e)
    }

    fn bound(&self, name: &str, scope: usize, locals: &Locals) -> bool {
        locals.iter().any(|(n, _)| n == name)
            || self.facts.contains_key(name)
            || self.let_expr(name, scope).is_some()
    }

    /// A `let` value in a scope, computed once.
    fn value(&self, name: &str, scope: usize) -> Result<Option<Value>, Error> {
        let key = (scope, name.to_string());
        if let Some(v) = self.memo.borrow().get(&key) {
            return Ok(Some(v.clone()));
        }
        let Some(e) = self.let_expr(name, scope) else {
            return Ok(None);
        };
        if !self.busy.borrow_mut().insert(key.clone()) {
            return Err(Error::new(format!("`{name}` depends on itself")));
        }
        let v = self
            .eval(e, scope, &mut Vec::new())
            .map_err(|e| e.at(format!("`{name}`")));
        self.busy.borrow_mut().remove(&key);
        let v = v?;
        self.memo.borrow_mut().insert(key, v.clone());
        Ok(Some(v))
    }

    fn lookup(&self, name: &str, scope: usize, locals: &Locals) -> Result<Value, Error> {
        if let Some((_, v)) = locals.iter().rev().find(|(n, _)| n == name) {
            return Ok(v.clone());
        }
        if let Some(v) = self.facts.get(name) {
            return Ok(v.clone());
        }
        if let Some(v) = self.value(name, scope)? {
            return Ok(v);
        }
        match name {
            "pi" => Ok(Value::Num(std::f64::consts::PI)),
            "true" => Ok(Value::Bool(true)),
            "false" => Ok(Value::Bool(false)),
            _ => Err(Error::new(format!(
                "unknown name `{name}` (a division is written with spaces: `a / b`)"
            ))),
        }
    }

    /// Renders a template in a scope.
    pub fn render(&self, t: &Template, scope: usize) -> Result<String, Error> {
        self.render_with(t, scope, &mut Vec::new())
    }

    fn render_with(
        &self,
        t: &Template,
        scope: usize,
        locals: &mut Locals,
    ) -> Result<String, Error> {
        let mut o = String::new();
        for p in &t.pieces {
            match p {
                Piece::Text(s) => o.push_str(s),
                Piece::Hole(e, spec) => o.push_str(&self.eval(e, scope, locals)?.format(spec)?),
            }
        }
        Ok(o)
    }

    pub fn eval(&self, e: &Expr, scope: usize, locals: &mut Locals) -> Result<Value, Error> {
        Ok(match e {
            Expr::Num(x) => Value::Num(*x),
            Expr::Str(t) => Value::Text(self.render_with(t, scope, locals)?),
            Expr::Name(n) => self.lookup(n, scope, locals)?,
            Expr::Field(base, field) => {
                if let Expr::Name(h) = base.as_ref()
                    && !self.bound(h, scope, locals)
                    && let Some(s) = self.scope_of(h)
                {
                    return self.value(field, s)?.ok_or_else(|| {
                        Error::new(format!("hypothesis `{h}` has no value `{field}`"))
                    });
                }
                let v = self.eval(base, scope, locals)?;
                field_of(&v, field)?
            }
            Expr::Neg(a) => Value::Num(-self.eval(a, scope, locals)?.num()?),
            Expr::Not(a) => Value::Bool(!self.eval(a, scope, locals)?.bool()?),
            Expr::Bin(op, a, b) => {
                let (x, y) = (
                    self.eval(a, scope, locals)?.num()?,
                    self.eval(b, scope, locals)?.num()?,
                );
                Value::Num(match op {
                    Op::Add => x + y,
                    Op::Sub => x - y,
                    Op::Mul => x * y,
                    Op::Div => x / y,
                    Op::Pow => x.powf(y),
                })
            }
            Expr::Cmp(terms, ops) => {
                let mut vals = Vec::new();
                for t in terms {
                    vals.push(self.eval(t, scope, locals)?.num()?);
                }
                Value::Bool(ops.iter().enumerate().all(|(i, op)| {
                    let (a, b) = (vals[i], vals[i + 1]);
                    match op {
                        Cmp::Lt => a < b,
                        Cmp::Le => a <= b,
                        Cmp::Gt => a > b,
                        Cmp::Ge => a >= b,
                        Cmp::Eq => a == b,
                        Cmp::Ne => a != b,
                    }
                }))
            }
            Expr::And(a, b) => Value::Bool(
                self.eval(a, scope, locals)?.bool()? && self.eval(b, scope, locals)?.bool()?,
            ),
            Expr::Or(a, b) => Value::Bool(
                self.eval(a, scope, locals)?.bool()? || self.eval(b, scope, locals)?.bool()?,
            ),
            Expr::List(items) => Value::List(
                items
                    .iter()
                    .map(|i| self.eval(i, scope, locals))
                    .collect::<Result<_, _>>()?,
            ),
            Expr::Call(f, args) => self
                .call(f, args, scope, locals)
                .map_err(|e| e.at(format!("{f}(…)")))?,
        })
    }

    fn pos(
        &self,
        args: &[Arg],
        i: usize,
        scope: usize,
        locals: &mut Locals,
    ) -> Result<Value, Error> {
        match args.iter().filter(|a| matches!(a, Arg::Pos(_))).nth(i) {
            Some(Arg::Pos(e)) => self.eval(e, scope, locals),
            _ => Err(Error::new(format!("argument {} is missing", i + 1))),
        }
    }

    fn nums(&self, args: &[Arg], scope: usize, locals: &mut Locals) -> Result<Vec<f64>, Error> {
        let vals: Vec<Value> = args
            .iter()
            .map(|a| match a {
                Arg::Pos(e) => self.eval(e, scope, locals),
                Arg::Key { name, .. } => Err(Error::new(format!("unexpected `{name}=`"))),
            })
            .collect::<Result<_, _>>()?;
        let vals = match vals.as_slice() {
            [Value::List(l)] => l.clone(),
            _ => vals,
        };
        vals.iter().map(Value::num).collect()
    }

    /// A name given literally (a coordinate, a model, a figure).
    fn word(args: &[Arg], i: usize) -> Result<&str, Error> {
        match args.iter().filter(|a| matches!(a, Arg::Pos(_))).nth(i) {
            Some(Arg::Pos(Expr::Name(n))) => Ok(n),
            _ => Err(Error::new(format!("argument {} must be a name", i + 1))),
        }
    }

    /// The values a bound variable takes: a list, or whole numbers LO..HI.
    fn domain(
        &self,
        value: &Expr,
        to: &Option<Expr>,
        scope: usize,
        locals: &mut Locals,
    ) -> Result<Vec<Value>, Error> {
        match to {
            Some(hi) => {
                let (a, b) = (
                    self.eval(value, scope, locals)?.num()?,
                    self.eval(hi, scope, locals)?.num()?,
                );
                Ok((a as i64..=b as i64)
                    .map(|k| Value::Num(k as f64))
                    .collect())
            }
            None => Ok(self.eval(value, scope, locals)?.list()?.to_vec()),
        }
    }

    fn binding(args: &[Arg]) -> Result<(&str, &Expr, &Option<Expr>, &Expr), Error> {
        match args {
            [
                Arg::Key {
                    name,
                    bind: Bind::In,
                    value,
                    to,
                },
                Arg::Pos(body),
            ] => Ok((name, value, to, body)),
            _ => Err(Error::new("expected (VAR in LIST, EXPR)")),
        }
    }

    /// The run an argument list describes, with the scope's changes applied.
    fn run_of(&self, args: &[Arg], scope: usize, locals: &mut Locals) -> Result<Run, Error> {
        let mut pos = args.iter().filter_map(|a| match a {
            Arg::Pos(e) => Some(e),
            _ => None,
        });
        let first = pos
            .next()
            .ok_or_else(|| Error::new("a run needs a model"))?;
        let case = self.case;
        let chapter = case.and_then(|c| self.ctx.decls.chapter(c.chapter));
        let mut run = match first {
            Expr::Name(m) if !self.bound(m, scope, locals) => {
                let set = match pos.next() {
                    Some(Expr::Name(s)) => s.clone(),
                    Some(_) => return Err(Error::new("a set is a name")),
                    None => case
                        .and_then(|c| c.set.clone())
                        .or_else(|| chapter.and_then(|c| c.set.clone()))
                        .ok_or_else(|| Error::new(format!("no set for `{m}`")))?,
                };
                let mph = case
                    .and_then(|c| c.speeds)
                    .or_else(|| chapter.and_then(|c| c.speeds))
                    .ok_or_else(|| Error::new("no speed range"))?;
                Run {
                    model: m.clone(),
                    set,
                    overrides: vec![],
                    lo_fps: mph_to_fps(mph.0),
                    hi_fps: mph_to_fps(mph.1),
                    mph,
                }
            }
            e => match self.eval(e, scope, locals)? {
                Value::Run(r) => (*r).clone(),
                v => {
                    return Err(Error::new(format!(
                        "expected a model or a run, found {}",
                        v.kind()
                    )));
                }
            },
        };
        for a in args {
            if let Arg::Key {
                name,
                bind,
                value,
                to,
            } = a
            {
                match (name.as_str(), bind, to) {
                    ("speeds", Bind::Set, Some(hi)) => {
                        let mph = (
                            self.eval(value, scope, locals)?.num()?,
                            self.eval(hi, scope, locals)?.num()?,
                        );
                        run.lo_fps = mph_to_fps(mph.0);
                        run.hi_fps = mph_to_fps(mph.1);
                        run.mph = mph;
                    }
                    ("spin", ..) => {}
                    (_, Bind::Set, None) => run.overrides.push(Override::Set(
                        name.clone(),
                        self.eval(value, scope, locals)?.num()?,
                    )),
                    (_, Bind::Scale, None) => run.overrides.push(Override::Scale(
                        name.clone(),
                        self.eval(value, scope, locals)?.num()?,
                    )),
                    _ => return Err(Error::new(format!("unexpected argument `{name}`"))),
                }
            }
        }
        Ok(run)
    }

    /// A run with the scope's changes.
    fn changed(&self, mut run: Run, scope: usize) -> Result<Run, Error> {
        for c in self.changes(scope) {
            match c {
                Change::Variant(v) => {
                    if run.model.contains('/') {
                        return Err(Error::new(format!(
                            "`{}` is a variant already: no variant {v} of it",
                            run.model
                        )));
                    }
                    run.model = format!("{}/{v}", run.model);
                }
                Change::Set(a, b) if run.set == *a => run.set = b.clone(),
                Change::Model(a, b) => {
                    let (base, variant) = match run.model.split_once('/') {
                        Some((m, v)) => (m, Some(v)),
                        None => (run.model.as_str(), None),
                    };
                    if base == a {
                        run.model = match variant {
                            Some(v) => format!("{b}/{v}"),
                            None => b.clone(),
                        };
                    }
                }
                _ => {}
            }
        }
        let m = model::find(&run.model)?;
        for c in self.changes(scope) {
            if let Change::Overrides(list) = c {
                run.overrides.extend(
                    list.iter()
                        .filter(|o| m.used_index(o.name()).is_some())
                        .cloned(),
                );
            }
        }
        Ok(run)
    }

    fn critical(&self, run: Run) -> Result<Value, Error> {
        let st = self.ctx.stability(&run)?;
        Ok(Value::Critical(Arc::new(Critical { run, st })))
    }

    fn call(
        &self,
        f: &str,
        args: &[Arg],
        scope: usize,
        locals: &mut Locals,
    ) -> Result<Value, Error> {
        let num = |this: &Self, i: usize, locals: &mut Locals| -> Result<f64, Error> {
            this.pos(args, i, scope, locals)?.num()
        };
        Ok(match f {
            "critical" => {
                let run = self.changed(self.run_of(args, scope, locals)?, scope)?;
                self.critical(run)?
            }
            "run" => Value::Run(Arc::new(self.run_of(args, scope, locals)?)),
            "study" => {
                let fig = Self::word(args, 0)?;
                let x = num(self, 1, locals)?;
                let family = match args.iter().filter(|a| matches!(a, Arg::Pos(_))).nth(2) {
                    Some(_) => Some(num(self, 2, locals)?),
                    None => None,
                };
                Value::Run(Arc::new(self.study_run(fig, x, family)?))
            }
            "crossings" => {
                let run = self.changed(self.run_of(args, scope, locals)?, scope)?;
                let coord = args.iter().find_map(|a| match a {
                    Arg::Key {
                        name,
                        value: Expr::Name(c),
                        ..
                    } if name == "spin" => Some(c.clone()),
                    _ => None,
                });
                let st = self.ctx.stability(&run)?;
                let (m, v) = run.values()?;
                let list = st
                    .crossings
                    .iter()
                    .map(|c| {
                        let spin = coord.as_ref().is_some_and(|coord| {
                            analysis::energy_shares(m, &v, c.speed_fps, &c.mode)
                                .iter()
                                .find(|s| s.0 == coord)
                                .is_some_and(|s| s.1 > 0.5)
                        });
                        (fps_to_mph(c.speed_fps), c.direction, c.frequency_hz, spin)
                    })
                    .collect();
                Value::Crossings(Arc::new(Crossings { mph: run.mph, list }))
            }
            "matches" => {
                let Value::Crossings(x) = self.pos(args, 0, scope, locals)? else {
                    return Err(Error::new("expected crossings"));
                };
                let Value::Text(want) = self.pos(args, 1, scope, locals)? else {
                    return Err(Error::new("expected the report's crossings as text"));
                };
                let tol = num(self, 2, locals)?;
                let want: Vec<(f64, &str)> = want
                    .split(',')
                    .map(str::trim)
                    .filter(|w| !w.is_empty())
                    .map(|w| {
                        let (v, d) = w.split_once(' ').unwrap_or((w, ""));
                        Ok((
                            v.parse::<f64>()
                                .map_err(|_| Error::new(format!("bad crossing `{w}`")))?,
                            d.trim(),
                        ))
                    })
                    .collect::<Result<_, Error>>()?;
                let spin: Vec<_> = x.list.iter().filter(|c| c.3).collect();
                Value::Bool(
                    spin.len() == want.len()
                        && spin
                            .iter()
                            .zip(&want)
                            .all(|(a, b)| (a.0 - b.0).abs() <= tol && a.1.as_str() == b.1),
                )
            }
            "phase" => {
                let Value::Critical(c) = self.pos(args, 0, scope, locals)? else {
                    return Err(Error::new("expected a critical speed"));
                };
                let (a, b) = (Self::word(args, 1)?, Self::word(args, 2)?);
                let ph = |coord: &str| {
                    c.st.critical()
                        .filter(|_| c.st.unstable_at_lo == 0)
                        .and_then(|x| x.mode.phase_deg(coord))
                        .unwrap_or(f64::NAN)
                };
                Value::Num(wrap_deg(ph(a) - ph(b)))
            }
            "unstable_hz" => {
                let Value::Run(r) = self.pos(args, 0, scope, locals)? else {
                    return Err(Error::new("expected a run"));
                };
                let run = self.changed((*r).clone(), scope)?;
                let fps = mph_to_fps(num(self, 1, locals)?);
                let (m, v) = run.values()?;
                Value::List(
                    analysis::modes(m, &v, fps)?
                        .iter()
                        .filter(|md| {
                            md.kind == ModeKind::Oscillatory
                                && md.damping_ratio.is_some_and(|z| z < -1e-9)
                        })
                        .filter_map(|md| md.frequency_hz)
                        .map(Value::Num)
                        .collect(),
                )
            }
            "param" => {
                let Value::Run(r) = self.pos(args, 0, scope, locals)? else {
                    return Err(Error::new("expected a run"));
                };
                let run = self.changed((*r).clone(), scope)?;
                let name = Self::word(args, 1)?;
                let (m, v) = run.values()?;
                let i = m
                    .parameter_index(name)
                    .ok_or_else(|| Error::new(format!("{} has no parameter `{name}`", m.name)))?;
                Value::Num(v.values[i])
            }
            "elasticity" => {
                let Value::Run(r) = self.pos(args, 0, scope, locals)? else {
                    return Err(Error::new("expected a run"));
                };
                let run = self.changed((*r).clone(), scope)?;
                let name = Self::word(args, 1)?;
                let rates = self.ctx.rates(&run)?;
                let rate = rates.rates.iter().find(|r| r.name == name).ok_or_else(|| {
                    Error::new(format!("{} does not use a parameter `{name}`", run.model))
                })?;
                let (elasticity, derivative) = match rate.rate {
                    Some(d) => (
                        rate.elasticity(rates.speed_fps).unwrap_or(f64::NAN),
                        fps_to_mph(d.speed),
                    ),
                    None => (f64::NAN, f64::NAN),
                };
                let why = rate.none.as_ref().map_or(String::new(), |n| n.0.clone());
                Value::Record(Arc::new(BTreeMap::from([
                    ("elasticity".to_string(), Value::Num(elasticity)),
                    ("derivative".to_string(), Value::Num(derivative)),
                    ("value".to_string(), Value::Num(rate.value)),
                    ("mph".to_string(), Value::Num(fps_to_mph(rates.speed_fps))),
                    ("why".to_string(), Value::Text(why)),
                ])))
            }
            "box_load" => {
                let model = Self::word(args, 0)?;
                let body = |i: usize| -> Result<reconstruct::Body, Error> {
                    reconstruct::Body::of(model, Self::word(args, i)?)
                };
                let r = reconstruct::figure_5_10(body(1)?, body(2)?, body(3)?, body(4)?, body(5)?);
                Value::Record(Arc::new(
                    r.fields()
                        .into_iter()
                        .map(|(k, v)| (k.to_string(), Value::Num(v)))
                        .collect(),
                ))
            }
            "case" => {
                let id = match self.pos(args, 0, scope, locals)? {
                    Value::Text(t) => t,
                    v => {
                        return Err(Error::new(format!(
                            "expected a case id, found {}",
                            v.kind()
                        )));
                    }
                };
                let c = self
                    .ctx
                    .decls
                    .case(&id)
                    .ok_or_else(|| Error::new(format!("no case `{id}`")))?;
                let mut rec: BTreeMap<String, Value> = c
                    .givens
                    .iter()
                    .map(|(k, v)| (k.clone(), Value::Text(v.clone())))
                    .collect();
                let plain = Env::with_facts(self.ctx, BTreeMap::new());
                rec.insert("report".into(), Value::Text(plain.render(&c.report, 0)?));
                Value::Record(Arc::new(rec))
            }
            "each" => {
                let (var, value, to, body) = Self::binding(args)?;
                let mut out = Vec::new();
                for x in self.domain(value, to, scope, locals)? {
                    locals.push((var.to_string(), x));
                    let v = self.eval(body, scope, locals);
                    locals.pop();
                    out.push(v?);
                }
                Value::List(out)
            }
            "bisect" => {
                let (var, lo, hi, cond) = match Self::binding(args)? {
                    (v, lo, Some(hi), c) => (v, lo, hi, c),
                    _ => return Err(Error::new("expected (VAR in LO..HI, CONDITION)")),
                };
                let (mut lo, mut hi) = (
                    self.eval(lo, scope, locals)?.num()?,
                    self.eval(hi, scope, locals)?.num()?,
                );
                let test = |x: f64, locals: &mut Locals| -> Result<bool, Error> {
                    locals.push((var.to_string(), Value::Num(x)));
                    let v = self.eval(cond, scope, locals).and_then(|v| v.bool());
                    locals.pop();
                    v
                };
                if !test(lo, locals)? && test(hi, locals)? {
                    for _ in 0..20 {
                        let mid = (lo * hi).sqrt();
                        if test(mid, locals)? {
                            hi = mid;
                        } else {
                            lo = mid;
                        }
                    }
                } else {
                    (lo, hi) = (f64::NAN, f64::NAN);
                }
                Value::Record(Arc::new(
                    [("lo", lo), ("hi", hi), ("mid", (lo * hi).sqrt())]
                        .into_iter()
                        .map(|(k, v)| (k.to_string(), Value::Num(v)))
                        .collect(),
                ))
            }
            "if" => {
                let c = self.pos(args, 0, scope, locals)?.bool()?;
                self.pos(args, if c { 1 } else { 2 }, scope, locals)?
            }
            "min" => Value::Num(
                self.nums(args, scope, locals)?
                    .into_iter()
                    .fold(f64::INFINITY, f64::min),
            ),
            "max" => Value::Num(
                self.nums(args, scope, locals)?
                    .into_iter()
                    .fold(f64::NEG_INFINITY, f64::max),
            ),
            "argmax" => {
                let xs = self.pos(args, 0, scope, locals)?;
                let ys = self.pos(args, 1, scope, locals)?;
                let mut best = (f64::NAN, f64::NEG_INFINITY);
                for (x, y) in xs.list()?.iter().zip(ys.list()?) {
                    let y = y.num()?;
                    if y > best.1 {
                        best = (x.num()?, y);
                    }
                }
                Value::Num(best.0)
            }
            "all" | "any" => {
                let l = self.pos(args, 0, scope, locals)?;
                let bs: Vec<bool> = l
                    .list()?
                    .iter()
                    .map(Value::bool)
                    .collect::<Result<_, _>>()?;
                Value::Bool(if f == "all" {
                    bs.iter().all(|b| *b)
                } else {
                    bs.iter().any(|b| *b)
                })
            }
            "len" => Value::Num(self.pos(args, 0, scope, locals)?.list()?.len() as f64),
            "flatten" => Value::List(
                self.pos(args, 0, scope, locals)?
                    .list()?
                    .iter()
                    .map(|l| l.list().map(<[Value]>::to_vec))
                    .collect::<Result<Vec<_>, _>>()?
                    .concat(),
            ),
            "join" => {
                let l = self.pos(args, 0, scope, locals)?;
                let sep = match args.iter().filter(|a| matches!(a, Arg::Pos(_))).nth(1) {
                    Some(_) => match self.pos(args, 1, scope, locals)? {
                        Value::Text(t) => t,
                        v => {
                            return Err(Error::new(format!(
                                "expected a separator, found {}",
                                v.kind()
                            )));
                        }
                    },
                    None => ", ".to_string(),
                };
                Value::Text(
                    l.list()?
                        .iter()
                        .map(|v| v.format(&Spec::default()))
                        .collect::<Result<Vec<_>, _>>()?
                        .join(&sep),
                )
            }
            "pct" => {
                let (a, b) = (num(self, 0, locals)?, num(self, 1, locals)?);
                Value::Num(100.0 * (a / b - 1.0))
            }
            "abs" => Value::Num(num(self, 0, locals)?.abs()),
            "sqrt" => Value::Num(num(self, 0, locals)?.sqrt()),
            "log10" => Value::Num(num(self, 0, locals)?.log10()),
            "wrap" => Value::Num(wrap_deg(num(self, 0, locals)?)),
            "fps" => Value::Num(mph_to_fps(num(self, 0, locals)?)),
            _ => return Err(Error::new(format!("unknown function `{f}`"))),
        })
    }

    /// The run of a declared parameter study at axis value `x` (and family value):
    /// its model, its first set, the command's changes, the family's, the axis's.
    fn study_run(&self, fig: &str, x: f64, family: Option<f64>) -> Result<Run, Error> {
        let decl = self
            .ctx
            .decls
            .figure(fig)
            .ok_or_else(|| Error::new(format!("no figure `{fig}` declared")))?;
        let command::Command::Boundary {
            m,
            vary,
            family: fam,
            speeds,
            ..
        } = self.ctx.figure_command(fig)?
        else {
            return Err(Error::new(format!(
                "figure `{fig}` is not a boundary study"
            )));
        };
        let set = decl
            .sets
            .first()
            .map(|s| s.0.clone())
            .or(m.set.clone())
            .ok_or_else(|| Error::new(format!("figure `{fig}` names no set")))?;
        let mut overrides = m.overrides(m.model()?)?;
        if let (Some(f), Some(v)) = (fam, family) {
            overrides.extend(f.overrides_at(v));
        }
        overrides.extend(vary.overrides_at(x));
        Ok(Run {
            model: m.model()?.name.clone(),
            set,
            overrides,
            lo_fps: speeds.lo,
            hi_fps: speeds.hi,
            mph: (fps_to_mph(speeds.lo), fps_to_mph(speeds.hi)),
        })
    }
}

fn field_of(v: &Value, field: &str) -> Result<Value, Error> {
    Ok(match (v, field) {
        (Value::Critical(c), "hz") => Value::Num(
            c.st.critical()
                .filter(|_| c.st.unstable_at_lo == 0)
                .map_or(f64::NAN, |x| x.frequency_hz),
        ),
        (Value::Critical(c), "fps") => Value::Num(
            c.st.critical()
                .filter(|_| c.st.unstable_at_lo == 0)
                .map_or(f64::NAN, |x| x.speed_fps),
        ),
        (Value::Critical(c), "mph") => Value::Num(c.mph()),
        (Value::Record(r), f) => r
            .get(f)
            .cloned()
            .ok_or_else(|| Error::new(format!("no field `{f}`")))?,
        (v, f) => return Err(Error::new(format!("{} has no field `{f}`", v.kind()))),
    })
}

/// Degrees into (-180, 180].
pub fn wrap_deg(x: f64) -> f64 {
    let mut y = x % 360.0;
    if y > 180.0 {
        y -= 360.0;
    }
    if y <= -180.0 {
        y += 360.0;
    }
    y
}

/// Works out one case: its values, verdict and texts.
pub fn evaluate(ctx: &Ctx, case: &Case) -> Result<Outcome, Error> {
    let env = Env::for_case(ctx, case);
    let at = |e: Error| e.at(&case.id);
    let verdict = match case.verdict {
        Some(v) => v,
        None => {
            let holds = |e: &Option<Expr>| -> Result<bool, Error> {
                match e {
                    Some(e) => env.eval(e, 0, &mut Vec::new())?.bool(),
                    None => Ok(false),
                }
            };
            if holds(&case.reproduced).map_err(at)? {
                Verdict::Reproduced
            } else if holds(&case.explained).map_err(at)? {
                Verdict::Explained
            } else {
                Verdict::NotReproduced
            }
        }
    };
    let text = |t: &Template, scope: usize| env.render(t, scope).map_err(at);
    let mut hypotheses = Vec::new();
    for (i, h) in case.hypotheses.iter().enumerate() {
        if !h.hidden {
            hypotheses.push((text(&h.name, i + 1)?, text(&h.result, i + 1)?));
        }
    }
    let note = match &case.note {
        Some((when, t)) if when.is_none_or(|w| w == verdict) => text(t, 0)?,
        _ => String::new(),
    };
    Ok(Outcome {
        chapter: case.chapter,
        id: case.id.clone(),
        reference: text(&case.reference, 0)?,
        quantity: text(&case.quantity, 0)?,
        report: text(&case.report, 0)?,
        ours: text(&case.ours, 0)?,
        difference: text(&case.difference, 0)?,
        tolerance: text(&case.tolerance, 0)?,
        verdict,
        hypotheses,
        note,
    })
}

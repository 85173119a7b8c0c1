//! The model-file language (version 2): lexer, syntax tree and parser.
//!
//! Model files are line oriented: every statement is one line that starts with a
//! keyword, blocks are `{ … }` with the opening brace at the end of a line, and
//! `#` starts a comment. The parser keeps going after an error (it skips to the
//! end of the line, or past a block it could not read) so that one run reports
//! every error of a file. Nothing here is recursive beyond the nesting a file
//! writes, and that nesting is limited ([`MAX_DEPTH`]): a sum of ten thousand
//! terms is one node, not ten thousand. The language is documented with an
//! example per construct in `models/README.md`.

use crate::diag::{Diagnostic, Span};

mod output;
pub use output::OutputAst;

/// The largest power a model file may write (`x^8`); higher powers are no physics
/// of these models and would only risk overflow in exact arithmetic.
pub const MAX_EXPONENT: i32 = 8;

/// The deepest nesting a file may write: parentheses, unary minus, calls and
/// `{ … }` blocks together.
pub const MAX_DEPTH: usize = 64;

#[derive(Clone, Debug, PartialEq)]
pub enum Tok {
    Ident(String),
    Number(String),
    Str(String),
    Punct(char),
    Newline,
    Eof,
}

impl Tok {
    fn describe(&self) -> String {
        match self {
            Tok::Ident(s) => format!("`{s}`"),
            Tok::Number(s) => format!("number `{s}`"),
            Tok::Str(s) => format!("string \"{s}\""),
            Tok::Punct(c) => format!("`{c}`"),
            Tok::Newline => "end of line".into(),
            Tok::Eof => "end of file".into(),
        }
    }
}

#[derive(Clone, Debug)]
pub struct Token {
    pub tok: Tok,
    pub span: Span,
}

/// Splits `text` into tokens; lexical errors go to `diags`.
pub fn lex(file: &str, text: &str, diags: &mut Vec<Diagnostic>) -> Vec<Token> {
    let mut out = Vec::new();
    let chars: Vec<char> = text.chars().collect();
    let (mut i, mut line, mut col) = (0usize, 1usize, 1usize);
    let span = |line, col| Span {
        file: file.to_string(),
        line,
        col,
    };
    while i < chars.len() {
        let c = chars[i];
        let (l0, c0) = (line, col);
        let advance = |i: &mut usize, col: &mut usize| {
            *i += 1;
            *col += 1;
        };
        if c == '\n' {
            out.push(Token {
                tok: Tok::Newline,
                span: span(l0, c0),
            });
            i += 1;
            line += 1;
            col = 1;
        } else if c.is_whitespace() {
            advance(&mut i, &mut col);
        } else if c == '#' {
            while i < chars.len() && chars[i] != '\n' {
                advance(&mut i, &mut col);
            }
        } else if c.is_alphabetic() || c == '_' {
            let start = i;
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                advance(&mut i, &mut col);
            }
            out.push(Token {
                tok: Tok::Ident(chars[start..i].iter().collect()),
                span: span(l0, c0),
            });
        } else if c.is_ascii_digit()
            || (c == '.' && chars.get(i + 1).is_some_and(|d| d.is_ascii_digit()))
        {
            let start = i;
            while i < chars.len() && (chars[i].is_ascii_digit() || chars[i] == '.') {
                advance(&mut i, &mut col);
            }
            if i < chars.len() && (chars[i] == 'e' || chars[i] == 'E') {
                let save = (i, col);
                advance(&mut i, &mut col);
                if i < chars.len() && (chars[i] == '-' || chars[i] == '+') {
                    advance(&mut i, &mut col);
                }
                if i < chars.len() && chars[i].is_ascii_digit() {
                    while i < chars.len() && chars[i].is_ascii_digit() {
                        advance(&mut i, &mut col);
                    }
                } else {
                    (i, col) = save;
                }
            }
            out.push(Token {
                tok: Tok::Number(chars[start..i].iter().collect()),
                span: span(l0, c0),
            });
        } else if c == '"' {
            advance(&mut i, &mut col);
            let start = i;
            while i < chars.len() && chars[i] != '"' && chars[i] != '\n' {
                advance(&mut i, &mut col);
            }
            if i < chars.len() && chars[i] == '"' {
                out.push(Token {
                    tok: Tok::Str(chars[start..i].iter().collect()),
                    span: span(l0, c0),
                });
                advance(&mut i, &mut col);
            } else {
                diags.push(Diagnostic::new(
                    span(l0, c0),
                    "found an unterminated string, expected a closing `\"` on the same line",
                ));
            }
        } else if "{}()[],=:+-*/^~.".contains(c) {
            out.push(Token {
                tok: Tok::Punct(c),
                span: span(l0, c0),
            });
            advance(&mut i, &mut col);
        } else {
            diags.push(Diagnostic::new(
                span(l0, c0),
                format!(
                    "found unexpected character `{c}`, expected a name, number, string or operator"
                ),
            ));
            advance(&mut i, &mut col);
        }
    }
    out.push(Token {
        tok: Tok::Eof,
        span: span(line, col),
    });
    out
}

/// A name with the place it was written.
#[derive(Clone, Debug, PartialEq)]
pub struct Name {
    pub text: String,
    pub span: Span,
}

/// An algebraic expression as written: `a1/a*x`, `-1/2*beta`, `front.frame.roll`,
/// `mean(wheelsets.roll)`, `[w1, w2]`. Sums and products are n-ary, so their
/// length costs no depth.
#[derive(Clone, Debug)]
pub enum Ast {
    Num(String, Span),
    /// `a` or `a.b.c`: a parameter, coordinate, input, body, instance, or a
    /// body's motion component (`frame.roll`).
    Path(Vec<Name>),
    /// `mean(…)`, `sum(…)`, `count(…)`.
    Call(Name, Vec<Ast>),
    /// `[a, b, …]`
    List(Vec<Ast>, Span),
    Neg(Box<Ast>, Span),
    /// The first term, then each further term with its sign (`+` or `-`).
    Sum(Box<Ast>, Vec<(char, Ast, Span)>),
    /// The first factor, then each further factor with its operator (`*` or `/`).
    Product(Box<Ast>, Vec<(char, Ast, Span)>),
    Pow(Box<Ast>, i32, Span),
}

impl Ast {
    pub fn span(&self) -> &Span {
        match self {
            Ast::Num(_, s) | Ast::List(_, s) | Ast::Neg(_, s) | Ast::Pow(_, _, s) => s,
            Ast::Path(p) => &p[0].span,
            Ast::Call(n, _) => &n.span,
            Ast::Sum(a, _) | Ast::Product(a, _) => a.span(),
        }
    }

    /// The dotted text of a path (`front.frame`), if this is one.
    pub fn path_text(&self) -> Option<String> {
        match self {
            Ast::Path(p) => Some(
                p.iter()
                    .map(|n| n.text.as_str())
                    .collect::<Vec<_>>()
                    .join("."),
            ),
            _ => None,
        }
    }
}

/// A unit as written: `slug*ft^2`, `lb*s/ft`, `1`.
#[derive(Clone, Debug)]
pub struct UnitAst {
    /// (atom, power) with the power's sign already applied for `/`.
    pub factors: Vec<(Name, i32)>,
    pub span: Span,
}

/// `(lateral, vertical, longitudinal)` offsets in ft.
pub type PointAst = [Ast; 3];

/// A statement that may be switched by a model option: `… if report_rows`,
/// or off by one: `… if not wedges` (the name's text is then `!wedges`).
#[derive(Clone, Debug)]
pub struct Guard(pub Option<Name>);

#[derive(Clone, Debug)]
pub enum BodyStmt {
    /// `mass EXPR`
    Mass(Name, Ast),
    /// `inertia AXIS EXPR` with AXIS one of roll, yaw, spin.
    Inertia(Name, Name, Ast),
    /// `spin_rate EXPR`: nominal rolling rate about the lateral axis (e.g. `V/r0`).
    SpinRate(Name, Ast),
    /// `weight EXPR`: a constant downward force at the body's origin.
    Weight(Name, Ast),
    /// `motion COMPONENT = EXPR [if OPTION]`
    Motion(Name, Ast, Guard),
    /// `equation COMPONENT = EXPR [if OPTION]`
    Equation(Name, Ast, Guard),
}

#[derive(Clone, Debug)]
pub struct BodyAst {
    pub name: Name,
    /// `on PARENT [at (…)]`
    pub parent: Option<(Ast, Option<PointAst>)>,
    pub stmts: Vec<BodyStmt>,
}

#[derive(Clone, Debug)]
pub struct Attach {
    /// A body path, or `track`.
    pub body: Ast,
    pub at: Option<PointAst>,
}

#[derive(Clone, Debug)]
pub struct ElementAst {
    pub name: Name,
    pub direction: Option<Name>,
    pub between: Option<(Attach, Attach)>,
    pub spring: Option<Ast>,
    pub damper: Option<Ast>,
    pub count: Option<Ast>,
    pub pair: bool,
    /// `preload EXPR`: the element pushes its first body along `direction`, its second against it.
    pub preload: Option<Ast>,
    /// `support`: a rigid connection that carries load in the static
    /// equilibrium and adds nothing to M, C or K.
    pub support: bool,
    /// `clearance EXPR`: the spring acts only beyond ±EXPR (a deadband).
    pub clearance: Option<Ast>,
    /// `friction …`: Coulomb friction along the direction.
    pub friction: Option<FrictionAst>,
    pub guard: Guard,
    /// Each statement keyword with where it stands, for duplicate checks.
    pub keywords: Vec<Name>,
    /// The statements switched by an option (`damper d_y if not wedges`):
    /// (keyword, guard).
    pub guards: Vec<(String, Guard)>,
}

/// `friction [damping] LEVEL [of ELEMENT] at AMPLITUDE, FREQUENCY`.
#[derive(Clone, Debug)]
pub struct FrictionAst {
    /// LEVEL is the viscous damping the friction is equivalent to, not a force.
    pub damping: bool,
    pub level: Ast,
    /// The element whose force is the normal force (LEVEL is then a ratio).
    pub of: Option<Ast>,
    pub amplitude: Ast,
    pub frequency: Ast,
}

#[derive(Clone, Debug)]
pub struct ContactAst {
    /// The wheelset body (a path).
    pub body: Ast,
    /// `key EXPR…` lines in the order written.
    pub fields: Vec<(Name, Vec<Ast>)>,
    /// `wheels LEFT RIGHT`
    pub wheels: Option<(Ast, Ast)>,
    /// `saturation MU if OPTION`: the statements switched by an option.
    pub guards: Vec<(String, Guard)>,
}

#[derive(Clone, Debug)]
pub struct SetEntry {
    pub name: Name,
    pub value: (String, Span),
    pub negative: bool,
    pub unit: Option<UnitAst>,
    pub source: Option<String>,
}

/// What a block input takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputKind {
    /// An expression: a coordinate, a combination of coordinates and motions,
    /// or a parameter expression.
    Expr,
    /// A body (or an instance, meaning its `self` body).
    Body,
    /// A list of instances or bodies, `[a, b, …]`.
    List,
    /// An instance of a block (its bodies, instances and inputs are its members).
    Instance,
}

#[derive(Clone, Debug)]
pub struct InputAst {
    pub kind: InputKind,
    pub name: Name,
    pub default: Option<Ast>,
    pub doc: String,
}

/// `block NAME "doc" { … }`: a reusable piece with a declared interface.
#[derive(Clone, Debug)]
pub struct BlockAst {
    pub name: Name,
    pub doc: String,
    pub items: Vec<Item>,
}

/// `use BLOCK as NAME [with KEY = VALUE, …] [{ KEY = VALUE … }]`.
#[derive(Clone, Debug)]
pub struct UseAst {
    pub block: Name,
    pub name: Name,
    pub args: Vec<(Name, Ast)>,
}

/// `each A in LIST { … }` or `each A, B in consecutive LIST { … }`.
#[derive(Clone, Debug)]
pub struct EachAst {
    pub vars: Vec<Name>,
    pub consecutive: bool,
    pub list: Ast,
    pub items: Vec<Item>,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub enum Item {
    Model {
        name: Name,
        title: String,
    },
    Source(String),
    /// `include "file"`: the file's statements, read once per model however
    /// often it is included.
    Include(String, Span),
    /// `option NAME [off] "doc"`: on by default unless `off`.
    Option {
        name: Name,
        default_on: bool,
        doc: String,
    },
    /// `variant NAME on|off OPTION, … "doc"`: the model derived again with those options switched.
    Variant {
        name: Name,
        on: bool,
        options: Vec<Name>,
        doc: String,
    },
    Parameter {
        name: Name,
        symbol: String,
        unit: UnitAst,
        doc: String,
    },
    Coordinate {
        name: Name,
        unit: UnitAst,
        doc: String,
    },
    /// `set NAME [partial] [: BASE] "source" { … }`; a partial set only serves as a base.
    Set {
        name: Name,
        partial: bool,
        base: Option<Name>,
        source: String,
        entries: Vec<SetEntry>,
    },
    /// `gravity NAME`: the parameter that is the acceleration of gravity; each
    /// body's mass then has a weight in the model's static equilibrium.
    Gravity(Name),
    /// `default NAME = VALUE [UNIT] "source"`: the value every set that gives
    /// none takes (a parameter the report's tables lack, with its provenance).
    Default(SetEntry),
    Body(Box<BodyAst>),
    Element(Box<ElementAst>),
    Contact(Box<ContactAst>),
    Neglect {
        small: Ast,
        against: Ast,
        guard: Guard,
        why: String,
    },
    /// `check NAME = EXPR within FRACTION "doc"`: a consistency relation between
    /// parameters that `railstab params` verifies for every set.
    Check {
        name: Name,
        expected: Ast,
        within: (String, Span),
        doc: String,
    },
    Block(Box<BlockAst>),
    Use(Box<UseAst>),
    Each(Box<EachAst>),
    /// `input [body|list|instance] NAME [= DEFAULT] "doc"` (in a block).
    Input(Box<InputAst>),
    /// `parameters a, b, …` (in a block): the parameters the block uses.
    Parameters(Vec<Name>),
    /// `output NAME = QUANTITY … of PATH [at (…)] "doc"`: a quantity the
    /// response to the track reports.
    Output(Box<OutputAst>),
}

/// The statement keywords, for messages.
const KEYWORDS: &str = "model, source, include, parameter, coordinate, set, default, gravity, option, variant, neglect, check, body, element, contact, output, block, use, each, input, parameters";

struct Parser<'a> {
    toks: &'a [Token],
    pos: usize,
    depth: usize,
    diags: &'a mut Vec<Diagnostic>,
}

type PResult<T> = Result<T, ()>;

impl Parser<'_> {
    fn peek(&self) -> &Tok {
        &self.toks[self.pos].tok
    }
    fn peek_at(&self, k: usize) -> &Tok {
        &self.toks[(self.pos + k).min(self.toks.len() - 1)].tok
    }
    fn span(&self) -> Span {
        self.toks[self.pos].span.clone()
    }
    fn bump(&mut self) -> Token {
        let t = self.toks[self.pos].clone();
        if !matches!(t.tok, Tok::Eof) {
            self.pos += 1;
        }
        t
    }
    fn error<T>(&mut self, expected: &str) -> PResult<T> {
        let t = &self.toks[self.pos];
        self.diags.push(Diagnostic::new(
            t.span.clone(),
            format!("found {}, expected {expected}", t.tok.describe()),
        ));
        Err(())
    }
    /// Enters one level of nesting; an error past [`MAX_DEPTH`].
    fn enter(&mut self) -> PResult<()> {
        self.depth += 1;
        if self.depth > MAX_DEPTH {
            let span = self.span();
            self.diags.push(Diagnostic::new(
                span,
                format!("found nesting deeper than {MAX_DEPTH} levels (parentheses, signs, calls, blocks), expected at most {MAX_DEPTH}"),
            ));
            return Err(());
        }
        Ok(())
    }
    fn leave(&mut self) {
        self.depth -= 1;
    }
    fn skip_newlines(&mut self) {
        while matches!(self.peek(), Tok::Newline) {
            self.bump();
        }
    }
    fn is_punct(&self, c: char) -> bool {
        matches!(self.peek(), Tok::Punct(p) if *p == c)
    }
    fn is_keyword(&self, k: &str) -> bool {
        matches!(self.peek(), Tok::Ident(s) if s == k)
    }
    fn punct(&mut self, c: char) -> PResult<()> {
        if self.is_punct(c) {
            self.bump();
            Ok(())
        } else {
            self.error(&format!("`{c}`"))
        }
    }
    fn keyword(&mut self, k: &str) -> PResult<()> {
        if self.is_keyword(k) {
            self.bump();
            Ok(())
        } else {
            self.error(&format!("`{k}`"))
        }
    }
    fn name(&mut self, what: &str) -> PResult<Name> {
        match self.peek().clone() {
            Tok::Ident(text) => {
                let span = self.bump().span;
                Ok(Name { text, span })
            }
            _ => self.error(what),
        }
    }
    fn string(&mut self, what: &str) -> PResult<String> {
        match self.peek().clone() {
            Tok::Str(s) => {
                self.bump();
                Ok(s)
            }
            _ => self.error(what),
        }
    }
    fn end_of_line(&mut self) -> PResult<()> {
        match self.peek() {
            Tok::Newline => {
                self.bump();
                Ok(())
            }
            Tok::Eof => Ok(()),
            _ => self.error("end of line"),
        }
    }
    fn guard(&mut self) -> PResult<Guard> {
        if self.is_keyword("if") {
            self.bump();
            if self.is_keyword("not") {
                self.bump();
                let mut n = self.name("an option name after `if not`")?;
                n.text = format!("!{}", n.text);
                return Ok(Guard(Some(n)));
            }
            Ok(Guard(Some(self.name("an option name after `if`")?)))
        } else {
            Ok(Guard(None))
        }
    }

    // Expressions: sum := product (('+'|'-') product)*; product := unary (('*'|'/') unary)*;
    // unary := '-' unary | power; power := atom ('^' ['-'] INT)?;
    // atom := NUM | path | NAME '(' args ')' | '(' sum ')' | '[' list ']'; path := NAME ('.' NAME)*.
    fn expr(&mut self) -> PResult<Ast> {
        let first = self.product()?;
        let mut rest = Vec::new();
        while self.is_punct('+') || self.is_punct('-') {
            let op_span = self.span();
            let Tok::Punct(op) = self.bump().tok else {
                unreachable!("checked")
            };
            rest.push((op, self.product()?, op_span));
        }
        Ok(if rest.is_empty() {
            first
        } else {
            Ast::Sum(Box::new(first), rest)
        })
    }
    fn product(&mut self) -> PResult<Ast> {
        let first = self.unary()?;
        let mut rest = Vec::new();
        while self.is_punct('*') || self.is_punct('/') {
            let op_span = self.span();
            let Tok::Punct(op) = self.bump().tok else {
                unreachable!("checked")
            };
            rest.push((op, self.unary()?, op_span));
        }
        Ok(if rest.is_empty() {
            first
        } else {
            Ast::Product(Box::new(first), rest)
        })
    }
    fn unary(&mut self) -> PResult<Ast> {
        if self.is_punct('-') {
            let span = self.span();
            self.bump();
            self.enter()?;
            let inner = self.unary();
            self.leave();
            return Ok(Ast::Neg(Box::new(inner?), span));
        }
        self.power()
    }
    fn power(&mut self) -> PResult<Ast> {
        let base = self.atom()?;
        if self.is_punct('^') {
            let span = self.span();
            self.bump();
            let p = self.int_exponent()?;
            return Ok(Ast::Pow(Box::new(base), p, span));
        }
        Ok(base)
    }
    fn int_exponent(&mut self) -> PResult<i32> {
        let neg = if self.is_punct('-') {
            self.bump();
            true
        } else {
            false
        };
        match self.peek().clone() {
            Tok::Number(n) if n.parse::<i32>().is_ok_and(|v| v <= MAX_EXPONENT) => {
                self.bump();
                let v: i32 = n.parse().expect("checked");
                Ok(if neg { -v } else { v })
            }
            _ => self.error(&format!(
                "an integer exponent from -{MAX_EXPONENT} to {MAX_EXPONENT}"
            )),
        }
    }
    fn path(&mut self, what: &str) -> PResult<Ast> {
        let mut parts = vec![self.name(what)?];
        while self.is_punct('.') {
            self.bump();
            parts.push(self.name("a name after `.`")?);
        }
        Ok(Ast::Path(parts))
    }
    fn atom(&mut self) -> PResult<Ast> {
        match self.peek().clone() {
            Tok::Number(n) => {
                let span = self.bump().span;
                Ok(Ast::Num(n, span))
            }
            Tok::Ident(_) if matches!(self.peek_at(1), Tok::Punct('(')) => {
                let name = self.name("a function name")?;
                self.bump();
                self.enter()?;
                let args = self.comma_list(')');
                self.leave();
                Ok(Ast::Call(name, args?))
            }
            Tok::Ident(_) => self.path("a name"),
            Tok::Punct('(') => {
                self.bump();
                self.enter()?;
                let e = self.expr();
                self.leave();
                let e = e?;
                self.punct(')')?;
                Ok(e)
            }
            Tok::Punct('[') => {
                let span = self.bump().span;
                self.enter()?;
                let items = self.comma_list(']');
                self.leave();
                Ok(Ast::List(items?, span))
            }
            _ => self.error("an expression (a number, a name, `(` or `[`)"),
        }
    }
    /// Expressions separated by commas up to the closing `close` (consumed).
    fn comma_list(&mut self, close: char) -> PResult<Vec<Ast>> {
        let mut items = Vec::new();
        if self.is_punct(close) {
            self.bump();
            return Ok(items);
        }
        loop {
            items.push(self.expr()?);
            if self.is_punct(',') {
                self.bump();
                continue;
            }
            self.punct(close)?;
            return Ok(items);
        }
    }
    fn point(&mut self) -> PResult<PointAst> {
        self.punct('(')?;
        let a = self.expr()?;
        self.punct(',')?;
        let b = self.expr()?;
        self.punct(',')?;
        let c = self.expr()?;
        self.punct(')')?;
        Ok([a, b, c])
    }
    fn unit(&mut self) -> PResult<UnitAst> {
        let span = self.span();
        let mut factors = Vec::new();
        let mut sign = 1;
        loop {
            let atom = match self.peek().clone() {
                Tok::Ident(text) => {
                    let span = self.bump().span;
                    Name { text, span }
                }
                Tok::Number(n) if n == "1" => {
                    let span = self.bump().span;
                    Name {
                        text: "1".into(),
                        span,
                    }
                }
                _ => return self.error("a unit (for example `lb*s/ft`, `slug*ft^2` or `1`)"),
            };
            let p = if self.is_punct('^') {
                self.bump();
                self.int_exponent()?
            } else {
                1
            };
            factors.push((atom, sign * p));
            if self.is_punct('*') {
                self.bump();
                sign = 1;
            } else if self.is_punct('/') {
                self.bump();
                sign = -1;
            } else {
                break;
            }
        }
        Ok(UnitAst { factors, span })
    }

    fn block_open(&mut self) -> PResult<()> {
        self.punct('{')?;
        self.end_of_line()
    }

    /// Runs `stmt` for each line of a `{ … }` block until the closing brace.
    fn block(&mut self, mut stmt: impl FnMut(&mut Self) -> PResult<()>) -> PResult<()> {
        self.enter()?;
        let r = loop {
            self.skip_newlines();
            if self.is_punct('}') {
                self.bump();
                break self.end_of_line();
            }
            if matches!(self.peek(), Tok::Eof) {
                break self.error("`}` closing the block");
            }
            if stmt(self).is_err() {
                self.recover();
            }
        };
        self.leave();
        r
    }

    /// Skips the rest of a statement that failed: its line, and a whole block
    /// if the line opened one.
    fn recover(&mut self) {
        let mut depth = 0i32;
        loop {
            match self.peek() {
                Tok::Eof => break,
                Tok::Punct('{') => depth += 1,
                Tok::Punct('}') if depth == 0 => break,
                Tok::Punct('}') => depth -= 1,
                Tok::Newline if depth <= 0 => break,
                _ => {}
            }
            self.bump();
        }
    }

    /// A sequence of items until `}` (a block's body) or the end of the file.
    fn items(&mut self, nested: bool) -> Vec<Item> {
        let mut items = Vec::new();
        loop {
            self.skip_newlines();
            match self.peek() {
                Tok::Eof if nested => {
                    let _ = self.error::<()>("`}` closing the block");
                    break;
                }
                Tok::Eof => break,
                Tok::Punct('}') if nested => {
                    self.bump();
                    let _ = self.end_of_line();
                    break;
                }
                _ => {}
            }
            match self.item() {
                Ok(item) => items.push(item),
                Err(()) => {
                    self.recover();
                    if !nested && self.is_punct('}') {
                        let _ = self.error::<()>("a statement (this `}` closes no block)");
                        self.bump();
                    }
                }
            }
        }
        items
    }

    fn item(&mut self) -> PResult<Item> {
        let kw = self.name(&format!("a statement keyword ({KEYWORDS})"))?;
        let item = match kw.text.as_str() {
            "model" => {
                let name = self.name("the model's name")?;
                let title = self.string("the model's title in quotes")?;
                Item::Model { name, title }
            }
            "source" => Item::Source(self.string("the source in quotes")?),
            "include" => {
                let span = self.span();
                let path = self.string("a file name in quotes")?;
                if self.is_keyword("with") {
                    return self.error("end of line (`include … with` substitution is language version 1: declare a `block` with inputs and `use` it)");
                }
                Item::Include(path, span)
            }
            "option" => {
                let name = self.name("the option's name")?;
                let default_on = if self.is_keyword("off") {
                    self.bump();
                    false
                } else {
                    true
                };
                let doc = self.string("the option's description in quotes")?;
                Item::Option {
                    name,
                    default_on,
                    doc,
                }
            }
            "variant" => {
                let name = self.name("the variant's name")?;
                let on = if self.is_keyword("on") {
                    self.bump();
                    true
                } else {
                    self.keyword("off")?;
                    false
                };
                let mut options = vec![self.name("an option name")?];
                while self.is_punct(',') {
                    self.bump();
                    options.push(self.name("an option name")?);
                }
                let doc = self.string("the variant's description in quotes")?;
                Item::Variant {
                    name,
                    on,
                    options,
                    doc,
                }
            }
            "parameter" => {
                let name = self.name("the parameter's name")?;
                let symbol = self.string("the report's symbol in quotes, e.g. \"I_W1\"")?;
                let unit = self.unit()?;
                let doc = self.string("the parameter's description in quotes")?;
                Item::Parameter {
                    name,
                    symbol,
                    unit,
                    doc,
                }
            }
            "coordinate" => {
                let name = self.name("the coordinate's name")?;
                let unit = self.unit()?;
                let doc = self.string("the coordinate's description in quotes")?;
                Item::Coordinate { name, unit, doc }
            }
            "gravity" => {
                Item::Gravity(self.name("the parameter that is the acceleration of gravity")?)
            }
            "default" => {
                let entry = self.set_entry()?;
                if entry.source.is_none() {
                    return self
                        .error("the default's source in quotes (where the value comes from)");
                }
                return Ok(Item::Default(entry));
            }
            "set" => return self.set(),
            "body" => return self.body(),
            "element" => return self.element(),
            "contact" => return self.contact(),
            "output" => self.output()?,
            "block" => return self.block_def(),
            "use" => return self.use_stmt(),
            "each" => return self.each(kw.span.clone()),
            "input" => {
                let kind = if self.is_keyword("body") && matches!(self.peek_at(1), Tok::Ident(_)) {
                    self.bump();
                    InputKind::Body
                } else if self.is_keyword("list") && matches!(self.peek_at(1), Tok::Ident(_)) {
                    self.bump();
                    InputKind::List
                } else if self.is_keyword("instance") && matches!(self.peek_at(1), Tok::Ident(_)) {
                    self.bump();
                    InputKind::Instance
                } else {
                    InputKind::Expr
                };
                let name = self.name("the input's name")?;
                let default = if self.is_punct('=') {
                    self.bump();
                    Some(self.expr()?)
                } else {
                    None
                };
                let doc = self.string("the input's description in quotes")?;
                Item::Input(Box::new(InputAst {
                    kind,
                    name,
                    default,
                    doc,
                }))
            }
            "parameters" => {
                let mut names = vec![self.name("a parameter name")?];
                while self.is_punct(',') {
                    self.bump();
                    names.push(self.name("a parameter name")?);
                }
                Item::Parameters(names)
            }
            "check" => {
                let name = self.name("the parameter to check")?;
                self.punct('=')?;
                let expected = self.expr()?;
                self.keyword("within")?;
                let within = match self.peek().clone() {
                    Tok::Number(n) => (n, self.bump().span),
                    _ => return self.error("a relative tolerance such as 0.01"),
                };
                let doc = self.string("the relation's source in quotes")?;
                Item::Check {
                    name,
                    expected,
                    within,
                    doc,
                }
            }
            "neglect" => {
                let small = self.expr()?;
                self.keyword("against")?;
                let against = self.expr()?;
                let guard = self.guard()?;
                let why = self.string("the reason in quotes")?;
                Item::Neglect {
                    small,
                    against,
                    guard,
                    why,
                }
            }
            other => {
                self.diags.push(Diagnostic::new(
                    kw.span.clone(),
                    format!("found `{other}`, expected a statement keyword ({KEYWORDS})"),
                ));
                return Err(());
            }
        };
        self.end_of_line()?;
        Ok(item)
    }

    fn block_def(&mut self) -> PResult<Item> {
        let name = self.name("the block's name")?;
        let doc = self.string("the block's description in quotes")?;
        self.block_open()?;
        self.enter()?;
        let items = self.items(true);
        self.leave();
        Ok(Item::Block(Box::new(BlockAst { name, doc, items })))
    }

    fn use_stmt(&mut self) -> PResult<Item> {
        let block = self.name("the block to use")?;
        self.keyword("as")?;
        let name = self.name("the instance's name")?;
        let mut args = Vec::new();
        if self.is_keyword("with") {
            self.bump();
            loop {
                let key = self.name("an input or parameter name")?;
                self.punct('=')?;
                args.push((key, self.expr()?));
                if !self.is_punct(',') {
                    break;
                }
                self.bump();
                self.skip_newlines();
            }
        }
        if self.is_punct('{') {
            self.block_open()?;
            self.block(|p| {
                let key = p.name("an input or parameter name")?;
                p.punct('=')?;
                args.push((key, p.expr()?));
                p.end_of_line()
            })?;
        } else {
            self.end_of_line()?;
        }
        Ok(Item::Use(Box::new(UseAst { block, name, args })))
    }

    fn each(&mut self, span: Span) -> PResult<Item> {
        let mut vars = vec![self.name("a name for each item")?];
        if self.is_punct(',') {
            self.bump();
            vars.push(self.name("a name for the next item")?);
        }
        self.keyword("in")?;
        let consecutive = if self.is_keyword("consecutive") {
            self.bump();
            true
        } else {
            false
        };
        if vars.len() == 2 && !consecutive {
            return self.error(
                "`consecutive` (two names take consecutive items: `each a, b in consecutive LIST`)",
            );
        }
        if vars.len() == 1 && consecutive {
            return self.error("`,` and a second name (`each a, b in consecutive LIST`)");
        }
        let list = self.expr()?;
        self.block_open()?;
        self.enter()?;
        let items = self.items(true);
        self.leave();
        Ok(Item::Each(Box::new(EachAst {
            vars,
            consecutive,
            list,
            items,
            span,
        })))
    }

    fn set(&mut self) -> PResult<Item> {
        let name = self.name("the set's name")?;
        let partial = if self.is_keyword("partial") {
            self.bump();
            true
        } else {
            false
        };
        let base = if self.is_punct(':') {
            self.bump();
            Some(self.name("the base set's name")?)
        } else {
            None
        };
        let source = self.string("the set's source in quotes (table and page)")?;
        self.block_open()?;
        let mut entries = Vec::new();
        self.block(|p| {
            let entry = p.set_entry()?;
            entries.push(entry);
            Ok(())
        })?;
        Ok(Item::Set {
            name,
            partial,
            base,
            source,
            entries,
        })
    }

    /// `NAME = [-]NUMBER [UNIT] ["source"]` to the end of the line.
    fn set_entry(&mut self) -> PResult<SetEntry> {
        let name = self.name("a parameter name")?;
        self.punct('=')?;
        let negative = if self.is_punct('-') {
            self.bump();
            true
        } else {
            false
        };
        let value = match self.peek().clone() {
            Tok::Number(n) => (n, self.bump().span),
            _ => return self.error("a number"),
        };
        let unit = if matches!(self.peek(), Tok::Ident(_))
            || matches!(self.peek(), Tok::Number(n) if n == "1")
        {
            Some(self.unit()?)
        } else {
            None
        };
        let source = match self.peek().clone() {
            Tok::Str(s) => {
                self.bump();
                Some(s)
            }
            _ => None,
        };
        self.end_of_line()?;
        Ok(SetEntry {
            name,
            value,
            negative,
            unit,
            source,
        })
    }

    fn body(&mut self) -> PResult<Item> {
        let name = self.name("the body's name")?;
        let parent = if self.is_keyword("on") {
            self.bump();
            let parent = self.path("the parent body's name")?;
            let at = if self.is_keyword("at") {
                self.bump();
                Some(self.point()?)
            } else {
                None
            };
            Some((parent, at))
        } else {
            None
        };
        self.block_open()?;
        let mut stmts = Vec::new();
        self.block(|p| {
            let kw = p.name("a body statement (mass, inertia, spin_rate, weight, motion, equation)")?;
            let stmt = match kw.text.as_str() {
                "mass" => BodyStmt::Mass(kw.clone(), p.expr()?),
                "inertia" => {
                    let axis = p.name("an axis (roll, yaw or spin)")?;
                    BodyStmt::Inertia(kw.clone(), axis, p.expr()?)
                }
                "spin_rate" => BodyStmt::SpinRate(kw.clone(), p.expr()?),
                "weight" => BodyStmt::Weight(kw.clone(), p.expr()?),
                "motion" | "equation" => {
                    let comp = p.name("a motion component (lateral, vertical, longitudinal, roll, yaw, spin)")?;
                    p.punct('=')?;
                    let e = p.expr()?;
                    let g = p.guard()?;
                    if kw.text == "motion" {
                        BodyStmt::Motion(comp, e, g)
                    } else {
                        BodyStmt::Equation(comp, e, g)
                    }
                }
                other => {
                    p.diags.push(Diagnostic::new(
                        kw.span.clone(),
                        format!("found `{other}`, expected a body statement (mass, inertia, spin_rate, weight, motion, equation)"),
                    ));
                    return Err(());
                }
            };
            p.end_of_line()?;
            stmts.push(stmt);
            Ok(())
        })?;
        Ok(Item::Body(Box::new(BodyAst {
            name,
            parent,
            stmts,
        })))
    }

    fn attach(&mut self) -> PResult<Attach> {
        let body = self.path("a body name (or `track`)")?;
        let at = if self.is_keyword("at") {
            self.bump();
            Some(self.point()?)
        } else {
            None
        };
        Ok(Attach { body, at })
    }

    fn element(&mut self) -> PResult<Item> {
        let name = self.name("the element's name")?;
        let guard = self.guard()?;
        self.block_open()?;
        let mut el = ElementAst {
            name,
            direction: None,
            between: None,
            spring: None,
            damper: None,
            count: None,
            pair: false,
            preload: None,
            support: false,
            clearance: None,
            friction: None,
            guard,
            keywords: Vec::new(),
            guards: Vec::new(),
        };
        self.block(|p| {
            let kw = p.name("an element statement (direction, between, spring, damper, count, pair, preload, support, clearance, friction)")?;
            match kw.text.as_str() {
                "direction" => el.direction = Some(p.name("a direction (lateral, vertical, longitudinal, roll, yaw, spin)")?),
                "between" => {
                    let a = p.attach()?;
                    p.keyword("and")?;
                    let b = p.attach()?;
                    el.between = Some((a, b));
                }
                "spring" => el.spring = Some(p.expr()?),
                "damper" => el.damper = Some(p.expr()?),
                "count" => el.count = Some(p.expr()?),
                "preload" => el.preload = Some(p.expr()?),
                "pair" => el.pair = true,
                "support" => el.support = true,
                "clearance" => el.clearance = Some(p.expr()?),
                "friction" => {
                    let damping = p.is_keyword("damping");
                    if damping {
                        p.bump();
                    }
                    let level = p.expr()?;
                    let of = if p.is_keyword("of") {
                        p.bump();
                        Some(p.path("the element whose force is the normal force")?)
                    } else {
                        None
                    };
                    p.keyword("at")?;
                    let amplitude = p.expr()?;
                    if !p.is_punct(',') {
                        return p.error("`,` and the frequency (Hz) of the equivalent viscous damping");
                    }
                    p.bump();
                    let frequency = p.expr()?;
                    el.friction = Some(FrictionAst {
                        damping,
                        level,
                        of,
                        amplitude,
                        frequency,
                    });
                }
                other => {
                    p.diags.push(Diagnostic::new(
                        kw.span.clone(),
                        format!("found `{other}`, expected an element statement (direction, between, spring, damper, count, pair, preload, support, clearance, friction)"),
                    ));
                    return Err(());
                }
            }
            if matches!(
                kw.text.as_str(),
                "spring" | "damper" | "preload" | "clearance" | "friction"
            ) {
                let g = p.guard()?;
                if g.0.is_some() {
                    el.guards.push((kw.text.clone(), g));
                }
            }
            el.keywords.push(kw);
            p.end_of_line()
        })?;
        Ok(Item::Element(Box::new(el)))
    }

    fn contact(&mut self) -> PResult<Item> {
        let body = self.path("the wheelset body's name")?;
        self.block_open()?;
        let mut c = ContactAst {
            body,
            fields: Vec::new(),
            wheels: None,
            guards: Vec::new(),
        };
        self.block(|p| {
            let key = p.name("a contact statement")?;
            if key.text == "wheels" {
                let l = p.path("the left wheel body")?;
                let r = p.path("the right wheel body")?;
                c.wheels = Some((l, r));
            } else {
                let mut args = vec![p.expr()?];
                while p.is_punct(',') {
                    p.bump();
                    args.push(p.expr()?);
                }
                if key.text == "saturation" {
                    let g = p.guard()?;
                    if g.0.is_some() {
                        c.guards.push((key.text.clone(), g));
                    }
                }
                c.fields.push((key, args));
            }
            p.end_of_line()
        })?;
        Ok(Item::Contact(Box::new(c)))
    }
}

/// Parses one file's tokens into items; every syntax error goes to `diags`.
pub fn parse(tokens: &[Token], diags: &mut Vec<Diagnostic>) -> Vec<Item> {
    let mut p = Parser {
        toks: tokens,
        pos: 0,
        depth: 0,
        diags,
    };
    p.items(false)
}

/// Parses a whole token list as one expression (for transcribed elements).
pub fn parse_expr(tokens: &[Token], diags: &mut Vec<Diagnostic>) -> Option<Ast> {
    let mut p = Parser {
        toks: tokens,
        pos: 0,
        depth: 0,
        diags,
    };
    let e = p.expr().ok()?;
    p.skip_newlines();
    if !matches!(p.peek(), Tok::Eof) {
        let _ = p.error::<()>("the end of the expression");
        return None;
    }
    Some(e)
}

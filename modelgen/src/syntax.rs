//! The model-file language: lexer, syntax tree and parser.
//!
//! Model files are line oriented: every statement is one line that starts with a
//! keyword, blocks are `{ … }` with the opening brace at the end of a line, and
//! `#` starts a comment. The parser keeps going after an error (it skips to the
//! end of the line) so that one run reports every error of a file. The language
//! is documented with an example per construct in `models/README.md`.

use crate::diag::{Diagnostic, Span};

/// The largest power a model file may write (`x^8`); higher powers are no physics
/// of these models and would only risk overflow in exact arithmetic.
pub const MAX_EXPONENT: i32 = 8;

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
        } else if "{}()[],=:+-*/^~".contains(c) {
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
#[derive(Clone, Debug)]
pub struct Name {
    pub text: String,
    pub span: Span,
}

/// An algebraic expression as written: `a1/a*x`, `-1/2*beta`, `2*k_zp*d^2`.
#[derive(Clone, Debug)]
pub enum Ast {
    Num(String, Span),
    Sym(Name),
    Neg(Box<Ast>),
    Bin(char, Box<Ast>, Box<Ast>, Span),
    Pow(Box<Ast>, i32, Span),
}

impl Ast {
    pub fn span(&self) -> &Span {
        match self {
            Ast::Num(_, s) | Ast::Bin(_, _, _, s) | Ast::Pow(_, _, s) => s,
            Ast::Sym(n) => &n.span,
            Ast::Neg(a) => a.span(),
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

/// A statement that may be switched by a model option: `… if report_rows`.
#[derive(Clone, Debug)]
pub struct Guard(pub Option<Name>);

#[derive(Clone, Debug)]
pub enum BodyStmt {
    /// `mass EXPR`
    Mass(Ast),
    /// `inertia AXIS EXPR` with AXIS one of roll, yaw, spin.
    Inertia(Name, Ast),
    /// `spin_rate EXPR`: nominal rolling rate about the lateral axis (e.g. `V/r0`).
    SpinRate(Ast),
    /// `weight EXPR`: a constant downward force at the body's origin.
    Weight(Ast),
    /// `motion COMPONENT = EXPR [if OPTION]`
    Motion(Name, Ast, Guard),
    /// `equation COMPONENT = EXPR [if OPTION]`
    Equation(Name, Ast, Guard),
}

#[derive(Clone, Debug)]
pub struct BodyAst {
    pub name: Name,
    pub parent: Option<(Name, Option<PointAst>)>,
    pub stmts: Vec<BodyStmt>,
}

#[derive(Clone, Debug)]
pub struct Attach {
    pub body: Name,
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
    pub guard: Guard,
}

#[derive(Clone, Debug)]
pub struct ContactAst {
    pub body: Name,
    /// `key EXPR…` lines in the order written.
    pub fields: Vec<(Name, Vec<Ast>)>,
    /// `wheels LEFT RIGHT`
    pub wheels: Option<(Name, Name)>,
}

#[derive(Clone, Debug)]
pub struct SetEntry {
    pub name: Name,
    pub value: (String, Span),
    pub negative: bool,
    pub unit: Option<UnitAst>,
    pub source: Option<String>,
}

#[derive(Clone, Debug)]
pub enum Item {
    Model {
        name: Name,
        title: String,
    },
    Source(String),
    /// `include "file" [with NAME = VALUE, …]`: the file's statements in place, each
    /// NAME token replaced by VALUE (a name, a number, or a quoted expression).
    Include(String, Span, Vec<(Name, Vec<Token>)>),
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
}

struct Parser<'a> {
    toks: &'a [Token],
    pos: usize,
    diags: &'a mut Vec<Diagnostic>,
}

type PResult<T> = Result<T, ()>;

impl Parser<'_> {
    fn peek(&self) -> &Tok {
        &self.toks[self.pos].tok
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
    fn skip_line(&mut self) {
        while !matches!(self.peek(), Tok::Newline | Tok::Eof) {
            self.bump();
        }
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
            Ok(Guard(Some(self.name("an option name after `if`")?)))
        } else {
            Ok(Guard(None))
        }
    }

    // Expressions: sum := product (('+'|'-') product)*; product := unary (('*'|'/') unary)*;
    // unary := '-' unary | power; power := atom ('^' ['-'] INT)?; atom := NUM | NAME | '(' sum ')'.
    fn expr(&mut self) -> PResult<Ast> {
        let mut lhs = self.product()?;
        while self.is_punct('+') || self.is_punct('-') {
            let op_span = self.span();
            let Tok::Punct(op) = self.bump().tok else {
                unreachable!()
            };
            let rhs = self.product()?;
            lhs = Ast::Bin(op, Box::new(lhs), Box::new(rhs), op_span);
        }
        Ok(lhs)
    }
    fn product(&mut self) -> PResult<Ast> {
        let mut lhs = self.unary()?;
        while self.is_punct('*') || self.is_punct('/') {
            let op_span = self.span();
            let Tok::Punct(op) = self.bump().tok else {
                unreachable!()
            };
            let rhs = self.unary()?;
            lhs = Ast::Bin(op, Box::new(lhs), Box::new(rhs), op_span);
        }
        Ok(lhs)
    }
    fn unary(&mut self) -> PResult<Ast> {
        if self.is_punct('-') {
            self.bump();
            return Ok(Ast::Neg(Box::new(self.unary()?)));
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
    fn atom(&mut self) -> PResult<Ast> {
        match self.peek().clone() {
            Tok::Number(n) => {
                let span = self.bump().span;
                Ok(Ast::Num(n, span))
            }
            Tok::Ident(_) => Ok(Ast::Sym(self.name("a name")?)),
            Tok::Punct('(') => {
                self.bump();
                let e = self.expr()?;
                self.punct(')')?;
                Ok(e)
            }
            _ => self.error("an expression (a number, a name or `(`)"),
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
        loop {
            self.skip_newlines();
            if self.is_punct('}') {
                self.bump();
                return self.end_of_line();
            }
            if matches!(self.peek(), Tok::Eof) {
                return self.error("`}` closing the block");
            }
            if stmt(self).is_err() {
                self.skip_line();
            }
        }
    }

    fn item(&mut self) -> PResult<Item> {
        let kw = self.name("a statement keyword (model, parameter, coordinate, set, body, element, contact, option, variant, neglect, check, include, source)")?;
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
                let mut subst = Vec::new();
                if self.is_keyword("with") {
                    self.bump();
                    loop {
                        let name = self.name("a name to replace")?;
                        self.punct('=')?;
                        let value = match self.peek().clone() {
                            Tok::Ident(_) | Tok::Number(_) => vec![self.bump()],
                            Tok::Str(s) => {
                                let t = self.bump();
                                let mut toks = lex(&t.span.file, &s, self.diags);
                                toks.retain(|x| !matches!(x.tok, Tok::Eof | Tok::Newline));
                                for x in &mut toks {
                                    x.span = t.span.clone();
                                }
                                toks
                            }
                            // A parenthesised group: a placeholder the including block substituted.
                            Tok::Punct('(') => {
                                let mut depth = 0i32;
                                let mut group = Vec::new();
                                loop {
                                    let t = self.bump();
                                    match t.tok {
                                        Tok::Punct('(') => depth += 1,
                                        Tok::Punct(')') => depth -= 1,
                                        Tok::Newline | Tok::Eof => {
                                            return self.error("`)` closing the expression");
                                        }
                                        _ => {}
                                    }
                                    group.push(t);
                                    if depth == 0 {
                                        break;
                                    }
                                }
                                group
                            }
                            _ => return self.error("a name, a number or a quoted expression"),
                        };
                        subst.push((name, value));
                        if !self.is_punct(',') {
                            break;
                        }
                        self.bump();
                        self.skip_newlines();
                    }
                }
                Item::Include(path, span, subst)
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
            "set" => return self.set(),
            "body" => return self.body(),
            "element" => return self.element(),
            "contact" => return self.contact(),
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
                    format!("found `{other}`, expected a statement keyword (model, parameter, coordinate, set, body, element, contact, option, variant, neglect, check, include, source)"),
                ));
                return Err(());
            }
        };
        self.end_of_line()?;
        Ok(item)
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
            let name = p.name("a parameter name")?;
            p.punct('=')?;
            let negative = if p.is_punct('-') {
                p.bump();
                true
            } else {
                false
            };
            let value = match p.peek().clone() {
                Tok::Number(n) => (n, p.bump().span),
                _ => return p.error("a number"),
            };
            let unit = if matches!(p.peek(), Tok::Ident(_))
                || matches!(p.peek(), Tok::Number(n) if n == "1")
            {
                Some(p.unit()?)
            } else {
                None
            };
            let source = match p.peek().clone() {
                Tok::Str(s) => {
                    p.bump();
                    Some(s)
                }
                _ => None,
            };
            p.end_of_line()?;
            entries.push(SetEntry {
                name,
                value,
                negative,
                unit,
                source,
            });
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

    fn body(&mut self) -> PResult<Item> {
        let name = self.name("the body's name")?;
        let parent = if self.is_keyword("on") {
            self.bump();
            let parent = self.name("the parent body's name")?;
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
                "mass" => BodyStmt::Mass(p.expr()?),
                "inertia" => {
                    let axis = p.name("an axis (roll, yaw or spin)")?;
                    BodyStmt::Inertia(axis, p.expr()?)
                }
                "spin_rate" => BodyStmt::SpinRate(p.expr()?),
                "weight" => BodyStmt::Weight(p.expr()?),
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
        let body = self.name("a body name (or `track`)")?;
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
            guard,
        };
        self.block(|p| {
            let kw = p.name("an element statement (direction, between, spring, damper, count, pair, preload)")?;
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
                other => {
                    p.diags.push(Diagnostic::new(
                        kw.span.clone(),
                        format!("found `{other}`, expected an element statement (direction, between, spring, damper, count, pair, preload)"),
                    ));
                    return Err(());
                }
            }
            p.end_of_line()
        })?;
        Ok(Item::Element(Box::new(el)))
    }

    fn contact(&mut self) -> PResult<Item> {
        let body = self.name("the wheelset body's name")?;
        self.block_open()?;
        let mut c = ContactAst {
            body,
            fields: Vec::new(),
            wheels: None,
        };
        self.block(|p| {
            let key = p.name("a contact statement")?;
            if key.text == "wheels" {
                let l = p.name("the left wheel body")?;
                let r = p.name("the right wheel body")?;
                c.wheels = Some((l, r));
            } else {
                let mut args = vec![p.expr()?];
                while p.is_punct(',') {
                    p.bump();
                    args.push(p.expr()?);
                }
                c.fields.push((key, args));
            }
            p.end_of_line()
        })?;
        Ok(Item::Contact(Box::new(c)))
    }
}

/// Replaces every name token that `subst` maps; a replacement of several tokens is
/// parenthesised so it keeps its meaning inside an expression. The names being
/// defined by a nested `include … with NAME = …` are left alone, so a block can
/// pass its own placeholders on under the same names.
pub fn substitute(tokens: Vec<Token>, subst: &[(String, Vec<Token>)]) -> Vec<Token> {
    if subst.is_empty() {
        return tokens;
    }
    let is_with_key = |i: usize| -> bool {
        if !matches!(tokens.get(i + 1).map(|t| &t.tok), Some(Tok::Punct('='))) {
            return false;
        }
        let mut j = i;
        while j > 0 {
            j -= 1;
            match &tokens[j].tok {
                Tok::Newline => continue,
                Tok::Punct(',') => return true,
                Tok::Ident(k) => return k == "with",
                _ => return false,
            }
        }
        false
    };
    let keys: Vec<bool> = (0..tokens.len()).map(is_with_key).collect();
    let mut out = Vec::with_capacity(tokens.len());
    for (i, t) in tokens.into_iter().enumerate() {
        let rep = match &t.tok {
            Tok::Ident(s) if !keys[i] => subst.iter().find(|(n, _)| n == s).map(|(_, v)| v),
            _ => None,
        };
        match rep {
            Some(v) if v.len() == 1 => out.push(Token {
                tok: v[0].tok.clone(),
                span: t.span.clone(),
            }),
            Some(v) => {
                out.push(Token {
                    tok: Tok::Punct('('),
                    span: t.span.clone(),
                });
                out.extend(v.iter().map(|x| Token {
                    tok: x.tok.clone(),
                    span: t.span.clone(),
                }));
                out.push(Token {
                    tok: Tok::Punct(')'),
                    span: t.span.clone(),
                });
            }
            None => out.push(t),
        }
    }
    out
}

/// Parses one file's tokens into items; every syntax error goes to `diags`.
pub fn parse(tokens: &[Token], diags: &mut Vec<Diagnostic>) -> Vec<Item> {
    let mut p = Parser {
        toks: tokens,
        pos: 0,
        diags,
    };
    let mut items = Vec::new();
    loop {
        p.skip_newlines();
        if matches!(p.peek(), Tok::Eof) {
            break;
        }
        match p.item() {
            Ok(item) => items.push(item),
            Err(()) => {
                // Recover: skip the rest of the line, and a whole block if one was opened.
                let mut depth = 0i32;
                loop {
                    match p.peek() {
                        Tok::Eof => break,
                        Tok::Punct('{') => depth += 1,
                        Tok::Punct('}') => depth -= 1,
                        Tok::Newline if depth <= 0 => break,
                        _ => {}
                    }
                    p.bump();
                }
            }
        }
    }
    items
}

/// Parses a whole token list as one expression (for transcribed elements).
pub fn parse_expr(tokens: &[Token], diags: &mut Vec<Diagnostic>) -> Option<Ast> {
    let mut p = Parser {
        toks: tokens,
        pos: 0,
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

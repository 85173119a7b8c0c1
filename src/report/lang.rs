//! The small language the report's cases are declared in (src/report/cases.txt):
//! expressions over the quantities of [`super::eval`] and text templates
//! with `{expression:format}` holes. This module only parses and formats; it
//! knows no quantity.
//!
//! Expressions: numbers (`1.67e6`), strings (`"…"`, themselves templates), names
//! (`flex`, model names with a variant, `half_car_11dof/consistent`: a `/`
//! between two name characters belongs to the name, so division is written with
//! spaces), lists `[a, b]`, calls `f(a, NAME=x, NAME*=x, VAR in lo..hi)`, fields
//! `x.hz`, `- + * / ^`, comparisons (chained: `0 <= d < 1`), `and`, `or`, `not`.
//!
//! Formats: `{x}` as the value shows itself, `{x:.2}` two decimals, `{x:+.1}`
//! with a sign, `{x:e}` / `{x:.1e}` in exponent form: Rust's own formatting.

use crate::Error;

#[derive(Clone, Debug, PartialEq)]
pub enum Op {
    Add,
    Sub,
    Mul,
    Div,
    Pow,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Cmp {
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Expr {
    Num(f64),
    Str(Template),
    Name(String),
    Field(Box<Expr>, String),
    Neg(Box<Expr>),
    Not(Box<Expr>),
    Bin(Op, Box<Expr>, Box<Expr>),
    /// `a < b <= c`: every neighbouring pair holds.
    Cmp(Vec<Expr>, Vec<Cmp>),
    And(Box<Expr>, Box<Expr>),
    Or(Box<Expr>, Box<Expr>),
    List(Vec<Expr>),
    Call(String, Vec<Arg>),
}

/// How a keyword argument binds its name.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bind {
    /// `NAME=x`: a parameter set to x (or a keyword).
    Set,
    /// `NAME*=x`: a parameter scaled by x.
    Scale,
    /// `VAR in list` or `VAR in lo..hi`: a variable taking each value.
    In,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Arg {
    Pos(Expr),
    Key {
        name: String,
        bind: Bind,
        value: Expr,
        /// The upper end of `lo..hi`.
        to: Option<Expr>,
    },
}

/// How a hole formats its value.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Spec {
    pub plus: bool,
    pub precision: Option<usize>,
    pub exp: bool,
}

impl Spec {
    pub fn is_plain(&self) -> bool {
        *self == Spec::default()
    }

    /// A number as Rust formats it with this spec.
    pub fn number(&self, x: f64) -> String {
        match (self.plus, self.precision, self.exp) {
            (false, None, false) => format!("{x}"),
            (true, None, false) => format!("{x:+}"),
            (false, Some(p), false) => format!("{x:.p$}"),
            (true, Some(p), false) => format!("{x:+.p$}"),
            (false, None, true) => format!("{x:e}"),
            (true, None, true) => format!("{x:+e}"),
            (false, Some(p), true) => format!("{x:.p$e}"),
            (true, Some(p), true) => format!("{x:+.p$e}"),
        }
    }

    /// A hole's format: `+`, `.N` and `e`, in that order (`+.1`, `.2e`).
    pub fn parse(text: &str) -> Result<Spec, Error> {
        let bad = || {
            Error::new(format!(
                "bad format `{text}` (expected e.g. .2, +.1, e, .1e)"
            ))
        };
        let mut s = Spec::default();
        let mut rest = text;
        if let Some(r) = rest.strip_prefix('+') {
            s.plus = true;
            rest = r;
        }
        if let Some(r) = rest.strip_suffix('e') {
            s.exp = true;
            rest = r;
        }
        if let Some(r) = rest.strip_prefix('.') {
            s.precision = Some(r.parse().map_err(|_| bad())?);
        } else if !rest.is_empty() {
            return Err(bad());
        }
        Ok(s)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum Piece {
    Text(String),
    Hole(Expr, Spec),
}

/// Text with `{expression}` and `{expression:format}` holes (`{{` and `}}` are
/// braces).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Template {
    pub pieces: Vec<Piece>,
}

impl Template {
    pub fn parse(text: &str) -> Result<Template, Error> {
        let chars: Vec<char> = text.chars().collect();
        let mut pieces = Vec::new();
        let mut lit = String::new();
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i];
            if (c == '{' || c == '}') && chars.get(i + 1) == Some(&c) {
                lit.push(c);
                i += 2;
                continue;
            }
            if c == '}' {
                return Err(Error::new(format!("unmatched `}}` in `{text}`")));
            }
            if c != '{' {
                lit.push(c);
                i += 1;
                continue;
            }
            // A hole: up to the matching brace, skipping strings and nesting.
            let (mut depth, mut j, mut colon) = (0usize, i + 1, None);
            loop {
                let Some(&d) = chars.get(j) else {
                    return Err(Error::new(format!("unclosed `{{` in `{text}`")));
                };
                match d {
                    '"' => {
                        j += 1;
                        while chars.get(j).is_some_and(|&e| e != '"') {
                            j += 1;
                        }
                    }
                    '(' | '[' | '{' => depth += 1,
                    ')' | ']' => depth = depth.saturating_sub(1),
                    '}' if depth > 0 => depth -= 1,
                    '}' => break,
                    ':' if depth == 0 => colon = Some(j),
                    _ => {}
                }
                j += 1;
            }
            let end = colon.unwrap_or(j);
            let expr: String = chars[i + 1..end].iter().collect();
            let spec = match colon {
                Some(k) => Spec::parse(&chars[k + 1..j].iter().collect::<String>())?,
                None => Spec::default(),
            };
            if !lit.is_empty() {
                pieces.push(Piece::Text(std::mem::take(&mut lit)));
            }
            pieces.push(Piece::Hole(
                parse(&expr).map_err(|e| e.at(format!("in `{text}`")))?,
                spec,
            ));
            i = j + 1;
        }
        if !lit.is_empty() {
            pieces.push(Piece::Text(lit));
        }
        Ok(Template { pieces })
    }

    /// A template without holes.
    pub fn text(s: &str) -> Template {
        Template {
            pieces: vec![Piece::Text(s.to_string())],
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Tok {
    Num(f64),
    Str(String),
    Name(String),
    P(&'static str),
}

const PUNCT: [&str; 20] = [
    "..", "<=", ">=", "==", "!=", "*=", "(", ")", "[", "]", ",", ".", "+", "-", "*", "/", "^", "<",
    ">", "=",
];

fn lex(text: &str) -> Result<Vec<Tok>, Error> {
    let c: Vec<char> = text.chars().collect();
    let name_start = |x: char| x.is_ascii_alphabetic() || x == '_';
    let name_char = |x: char| x.is_ascii_alphanumeric() || x == '_';
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        let x = c[i];
        if x.is_whitespace() {
            i += 1;
        } else if x.is_ascii_digit() {
            let s = i;
            while i < c.len() && c[i].is_ascii_digit() {
                i += 1;
            }
            if i + 1 < c.len() && c[i] == '.' && c[i + 1].is_ascii_digit() {
                i += 1;
                while i < c.len() && c[i].is_ascii_digit() {
                    i += 1;
                }
            }
            if i < c.len() && (c[i] == 'e' || c[i] == 'E') {
                let mut j = i + 1;
                if j < c.len() && (c[j] == '+' || c[j] == '-') {
                    j += 1;
                }
                if j < c.len() && c[j].is_ascii_digit() {
                    i = j;
                    while i < c.len() && c[i].is_ascii_digit() {
                        i += 1;
                    }
                }
            }
            let t: String = c[s..i].iter().collect();
            out.push(Tok::Num(t.parse().map_err(|_| {
                Error::new(format!("bad number `{t}` in `{text}`"))
            })?));
        } else if name_start(x) {
            let s = i;
            while i < c.len() && name_char(c[i]) {
                i += 1;
            }
            // `model/variant`: a slash between name characters.
            while i + 1 < c.len() && c[i] == '/' && name_start(c[i + 1]) && name_char(c[i - 1]) {
                i += 1;
                while i < c.len() && name_char(c[i]) {
                    i += 1;
                }
            }
            out.push(Tok::Name(c[s..i].iter().collect()));
        } else if x == '"' {
            let s = i + 1;
            i = s;
            while i < c.len() && c[i] != '"' {
                i += 1;
            }
            if i == c.len() {
                return Err(Error::new(format!("unclosed string in `{text}`")));
            }
            out.push(Tok::Str(c[s..i].iter().collect()));
            i += 1;
        } else {
            let rest: String = c[i..c.len().min(i + 2)].iter().collect();
            let Some(p) = PUNCT.iter().find(|p| rest.starts_with(**p)) else {
                return Err(Error::new(format!("unexpected `{x}` in `{text}`")));
            };
            out.push(Tok::P(p));
            i += p.chars().count();
        }
    }
    Ok(out)
}

struct Parser<'a> {
    toks: Vec<Tok>,
    at: usize,
    text: &'a str,
}

/// Parses an expression.
pub fn parse(text: &str) -> Result<Expr, Error> {
    let mut p = Parser {
        toks: lex(text)?,
        at: 0,
        text,
    };
    let e = p.expr()?;
    if p.at != p.toks.len() {
        return Err(p.error("the end"));
    }
    Ok(e)
}

impl Parser<'_> {
    fn peek(&self) -> Option<&Tok> {
        self.toks.get(self.at)
    }
    fn peek_at(&self, k: usize) -> Option<&Tok> {
        self.toks.get(self.at + k)
    }
    fn is(&self, p: &str) -> bool {
        matches!(self.peek(), Some(Tok::P(q)) if *q == p)
    }
    fn is_word(&self, w: &str) -> bool {
        matches!(self.peek(), Some(Tok::Name(n)) if n == w)
    }
    fn eat(&mut self, p: &str) -> bool {
        let yes = self.is(p);
        if yes {
            self.at += 1;
        }
        yes
    }
    fn error(&self, expected: &str) -> Error {
        let found = match self.peek() {
            None => "the end".to_string(),
            Some(Tok::Num(x)) => format!("{x}"),
            Some(Tok::Str(s)) => format!("\"{s}\""),
            Some(Tok::Name(n)) => n.clone(),
            Some(Tok::P(p)) => p.to_string(),
        };
        Error::new(format!(
            "in `{}`: expected {expected}, found `{found}`",
            self.text
        ))
    }
    fn expect(&mut self, p: &str) -> Result<(), Error> {
        if self.eat(p) {
            Ok(())
        } else {
            Err(self.error(&format!("`{p}`")))
        }
    }
    fn name(&mut self) -> Result<String, Error> {
        match self.peek().cloned() {
            Some(Tok::Name(n)) => {
                self.at += 1;
                Ok(n)
            }
            _ => Err(self.error("a name")),
        }
    }

    fn expr(&mut self) -> Result<Expr, Error> {
        let mut a = self.and()?;
        while self.is_word("or") {
            self.at += 1;
            a = Expr::Or(Box::new(a), Box::new(self.and()?));
        }
        Ok(a)
    }
    fn and(&mut self) -> Result<Expr, Error> {
        let mut a = self.not()?;
        while self.is_word("and") {
            self.at += 1;
            a = Expr::And(Box::new(a), Box::new(self.not()?));
        }
        Ok(a)
    }
    fn not(&mut self) -> Result<Expr, Error> {
        if self.is_word("not") {
            self.at += 1;
            return Ok(Expr::Not(Box::new(self.not()?)));
        }
        self.cmp()
    }
    fn cmp(&mut self) -> Result<Expr, Error> {
        let first = self.add()?;
        let mut terms = vec![first];
        let mut ops = Vec::new();
        loop {
            let op = match self.peek() {
                Some(Tok::P("<")) => Cmp::Lt,
                Some(Tok::P("<=")) => Cmp::Le,
                Some(Tok::P(">")) => Cmp::Gt,
                Some(Tok::P(">=")) => Cmp::Ge,
                Some(Tok::P("==")) => Cmp::Eq,
                Some(Tok::P("!=")) => Cmp::Ne,
                _ => break,
            };
            self.at += 1;
            ops.push(op);
            terms.push(self.add()?);
        }
        Ok(if ops.is_empty() {
            terms.pop().expect("one term")
        } else {
            Expr::Cmp(terms, ops)
        })
    }
    fn add(&mut self) -> Result<Expr, Error> {
        let mut a = self.mul()?;
        loop {
            let op = if self.eat("+") {
                Op::Add
            } else if self.eat("-") {
                Op::Sub
            } else {
                break;
            };
            a = Expr::Bin(op, Box::new(a), Box::new(self.mul()?));
        }
        Ok(a)
    }
    fn mul(&mut self) -> Result<Expr, Error> {
        let mut a = self.unary()?;
        loop {
            let op = if self.eat("*") {
                Op::Mul
            } else if self.eat("/") {
                Op::Div
            } else {
                break;
            };
            a = Expr::Bin(op, Box::new(a), Box::new(self.unary()?));
        }
        Ok(a)
    }
    fn unary(&mut self) -> Result<Expr, Error> {
        if self.eat("-") {
            return Ok(Expr::Neg(Box::new(self.unary()?)));
        }
        let base = self.postfix()?;
        if self.eat("^") {
            return Ok(Expr::Bin(Op::Pow, Box::new(base), Box::new(self.unary()?)));
        }
        Ok(base)
    }
    fn postfix(&mut self) -> Result<Expr, Error> {
        let mut e = self.primary()?;
        while self.is(".") {
            self.at += 1;
            e = Expr::Field(Box::new(e), self.name()?);
        }
        Ok(e)
    }
    fn primary(&mut self) -> Result<Expr, Error> {
        match self.peek().cloned() {
            Some(Tok::Num(x)) => {
                self.at += 1;
                Ok(Expr::Num(x))
            }
            Some(Tok::Str(s)) => {
                self.at += 1;
                Ok(Expr::Str(Template::parse(&s)?))
            }
            Some(Tok::P("(")) => {
                self.at += 1;
                let e = self.expr()?;
                self.expect(")")?;
                Ok(e)
            }
            Some(Tok::P("[")) => {
                self.at += 1;
                let mut items = Vec::new();
                if !self.eat("]") {
                    loop {
                        items.push(self.expr()?);
                        if self.eat("]") {
                            break;
                        }
                        self.expect(",")?;
                    }
                }
                Ok(Expr::List(items))
            }
            Some(Tok::Name(n)) => {
                self.at += 1;
                if !self.eat("(") {
                    return Ok(Expr::Name(n));
                }
                let mut args = Vec::new();
                if !self.eat(")") {
                    loop {
                        args.push(self.arg()?);
                        if self.eat(")") {
                            break;
                        }
                        self.expect(",")?;
                    }
                }
                Ok(Expr::Call(n, args))
            }
            _ => Err(self.error("a value")),
        }
    }
    fn arg(&mut self) -> Result<Arg, Error> {
        let bind = match (self.peek(), self.peek_at(1)) {
            (Some(Tok::Name(_)), Some(Tok::P("="))) => Some(Bind::Set),
            (Some(Tok::Name(_)), Some(Tok::P("*="))) => Some(Bind::Scale),
            (Some(Tok::Name(_)), Some(Tok::Name(w))) if w == "in" => Some(Bind::In),
            _ => None,
        };
        let Some(bind) = bind else {
            return Ok(Arg::Pos(self.expr()?));
        };
        let name = self.name()?;
        self.at += 1;
        let value = self.expr()?;
        let to = if self.eat("..") {
            Some(self.expr()?)
        } else {
            None
        };
        Ok(Arg::Key {
            name,
            bind,
            value,
            to,
        })
    }
}

//! Exact canonical expressions for matrix elements.
//!
//! Every element of the report's matrices is a sum of terms, each a rational
//! coefficient times a product of symbols raised to integer powers, for example
//! `2 f12/V - I_W1 V δ0/(r0 a)`. [`Expr`] holds exactly that shape in a canonical
//! form: monomials are sorted maps from symbol to non-zero exponent, terms are a
//! sorted map from monomial to non-zero coefficient, so two expressions are equal
//! exactly when they are structurally equal, and printing is deterministic.
//!
//! Symbols are the model's own names (parameters, coordinates, and the speed `V`).
//!
//! The arithmetic is checked: a coefficient beyond i128, a power beyond
//! [`MAX_DEGREE`] or an expression of more than [`MAX_TERMS`] terms does not
//! panic or run away; it records a [`Trouble`] (read with [`take_trouble`]) and
//! yields zero, and the caller reports it at the place the expression was
//! written. A model file cannot crash the generator through its arithmetic.

use std::cell::Cell;
use std::collections::BTreeMap;
use std::fmt;

/// The largest power of a symbol an expression may reach.
pub const MAX_DEGREE: i32 = 64;

/// The most terms an expression may have (the largest element of the built-in
/// models has about 20).
pub const MAX_TERMS: usize = 10_000;

/// What went wrong in exact arithmetic.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trouble {
    /// A rational coefficient beyond i128 (about 1.7e38).
    Overflow,
    /// A symbol's power beyond ±MAX_DEGREE.
    Degree,
    /// More than MAX_TERMS terms.
    Size,
}

impl Trouble {
    /// What it means, for a diagnostic.
    pub fn describe(self) -> String {
        match self {
            Trouble::Overflow => "a coefficient beyond the exact range (about 1.7e38)".into(),
            Trouble::Degree => format!("a power beyond ±{MAX_DEGREE}"),
            Trouble::Size => format!("more than {MAX_TERMS} terms"),
        }
    }
}

thread_local! {
    static TROUBLE: Cell<Option<Trouble>> = const { Cell::new(None) };
}

fn trouble(t: Trouble) {
    TROUBLE.with(|c| {
        if c.get().is_none() {
            c.set(Some(t));
        }
    });
}

/// The first trouble since the last call, cleared.
pub fn take_trouble() -> Option<Trouble> {
    TROUBLE.with(|c| c.take())
}

/// An exact rational number, always reduced, denominator positive.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Rational {
    num: i128,
    den: i128,
}

fn gcd(mut a: i128, mut b: i128) -> i128 {
    a = a.abs();
    b = b.abs();
    while b != 0 {
        let t = a % b;
        a = b;
        b = t;
    }
    a
}

impl Rational {
    pub const ZERO: Rational = Rational { num: 0, den: 1 };
    pub const ONE: Rational = Rational { num: 1, den: 1 };

    /// `num/den`, reduced; a zero denominator or i128::MIN records an overflow
    /// and gives zero (callers check for zero first).
    pub fn new(num: i128, den: i128) -> Rational {
        if den == 0 || num == i128::MIN || den == i128::MIN {
            trouble(Trouble::Overflow);
            return Rational::ZERO;
        }
        let g = gcd(num, den).max(1);
        let s = if den < 0 { -1 } else { 1 };
        Rational {
            num: s * (num / g),
            den: s * (den / g),
        }
    }
    pub fn int(n: i128) -> Rational {
        Rational { num: n, den: 1 }
    }
    pub fn num(self) -> i128 {
        self.num
    }
    pub fn den(self) -> i128 {
        self.den
    }
    pub fn is_zero(self) -> bool {
        self.num == 0
    }
    pub fn is_one(self) -> bool {
        self.num == 1 && self.den == 1
    }
    pub fn is_negative(self) -> bool {
        self.num < 0
    }
    pub fn abs(self) -> Rational {
        Rational {
            num: checked(self.num.checked_abs()),
            den: self.den,
        }
    }
    pub fn recip(self) -> Option<Rational> {
        (self.num != 0).then(|| Rational::new(self.den, self.num))
    }
    pub fn to_f64(self) -> f64 {
        self.num as f64 / self.den as f64
    }
    /// Parses a decimal literal such as `2.5`, `1e-3` or `0.0015` exactly.
    pub fn parse_decimal(text: &str) -> Option<Rational> {
        let (mantissa, exp) = match text.find(['e', 'E']) {
            Some(i) => (&text[..i], text[i + 1..].parse::<i32>().ok()?),
            None => (text, 0),
        };
        let (int_part, frac_part) = match mantissa.find('.') {
            Some(i) => (&mantissa[..i], &mantissa[i + 1..]),
            None => (mantissa, ""),
        };
        if int_part.is_empty() && frac_part.is_empty() {
            return None;
        }
        if !int_part
            .chars()
            .chain(frac_part.chars())
            .all(|c| c.is_ascii_digit())
        {
            return None;
        }
        let digits: i128 = format!("{int_part}{frac_part}").parse().ok()?;
        let exp10 = exp.checked_sub(frac_part.len() as i32)?;
        if exp10.unsigned_abs() > 30 {
            return None;
        }
        let p = 10i128.checked_pow(exp10.unsigned_abs())?;
        Some(if exp10 >= 0 {
            Rational::int(digits.checked_mul(p)?)
        } else {
            Rational::new(digits, p)
        })
    }
}

fn checked(x: Option<i128>) -> i128 {
    x.unwrap_or_else(|| {
        trouble(Trouble::Overflow);
        0
    })
}

impl std::ops::Add for Rational {
    type Output = Rational;
    fn add(self, o: Rational) -> Rational {
        // a/b + c/d = (a (d/g) + c (b/g)) / (b (d/g)), g = gcd(b, d).
        let g = gcd(self.den, o.den).max(1);
        let (bg, dg) = (self.den / g, o.den / g);
        let num = self
            .num
            .checked_mul(dg)
            .zip(o.num.checked_mul(bg))
            .and_then(|(x, y)| x.checked_add(y));
        let den = self.den.checked_mul(dg);
        match (num, den) {
            (Some(n), Some(d)) => Rational::new(n, d),
            _ => checked(None).into(),
        }
    }
}
impl std::ops::Mul for Rational {
    type Output = Rational;
    fn mul(self, o: Rational) -> Rational {
        // Cancel across first: (a/g1)(c/g2) / ((b/g2)(d/g1)).
        let g1 = gcd(self.num, o.den).max(1);
        let g2 = gcd(o.num, self.den).max(1);
        let num = (self.num / g1).checked_mul(o.num / g2);
        let den = (self.den / g2).checked_mul(o.den / g1);
        match (num, den) {
            (Some(n), Some(d)) => Rational::new(n, d),
            _ => checked(None).into(),
        }
    }
}
impl std::ops::Neg for Rational {
    type Output = Rational;
    fn neg(self) -> Rational {
        Rational {
            num: checked(self.num.checked_neg()),
            den: self.den,
        }
    }
}

impl From<i128> for Rational {
    fn from(n: i128) -> Rational {
        Rational::int(n)
    }
}

impl fmt::Display for Rational {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.den == 1 {
            write!(f, "{}", self.num)
        } else {
            write!(f, "{}/{}", self.num, self.den)
        }
    }
}

/// A product of symbols to non-zero integer powers, sorted by symbol name.
#[derive(Clone, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Monomial(BTreeMap<String, i32>);

impl Monomial {
    pub fn one() -> Monomial {
        Monomial::default()
    }
    pub fn symbol(name: &str) -> Monomial {
        Monomial(BTreeMap::from([(name.to_string(), 1)]))
    }
    pub fn is_one(&self) -> bool {
        self.0.is_empty()
    }
    pub fn powers(&self) -> impl Iterator<Item = (&str, i32)> {
        self.0.iter().map(|(s, p)| (s.as_str(), *p))
    }
    pub fn power_of(&self, name: &str) -> i32 {
        self.0.get(name).copied().unwrap_or(0)
    }
    pub fn mul(&self, other: &Monomial) -> Monomial {
        let mut out = self.0.clone();
        for (s, p) in &other.0 {
            let e = out.entry(s.clone()).or_insert(0);
            *e += p;
            if e.abs() > MAX_DEGREE {
                trouble(Trouble::Degree);
                *e = 0;
            }
            if *e == 0 {
                out.remove(s);
            }
        }
        Monomial(out)
    }
    pub fn pow(&self, n: i32) -> Monomial {
        if n == 0 {
            return Monomial::one();
        }
        Monomial(
            self.0
                .iter()
                .filter_map(
                    |(s, p)| match p.checked_mul(n).filter(|x| x.abs() <= MAX_DEGREE) {
                        Some(x) => Some((s.clone(), x)),
                        None => {
                            trouble(Trouble::Degree);
                            None
                        }
                    },
                )
                .collect(),
        )
    }
    pub fn recip(&self) -> Monomial {
        self.pow(-1)
    }
    /// This monomial without `name`.
    pub fn without(&self, name: &str) -> Monomial {
        let mut out = self.0.clone();
        out.remove(name);
        Monomial(out)
    }
}

/// A sum of rational multiples of monomials, like terms collected.
#[derive(Clone, Debug, Default, PartialEq, Eq, Hash)]
pub struct Expr(BTreeMap<Monomial, Rational>);

impl Expr {
    pub fn zero() -> Expr {
        Expr::default()
    }
    pub fn constant(r: Rational) -> Expr {
        Expr::term(r, Monomial::one())
    }
    pub fn int(n: i128) -> Expr {
        Expr::constant(Rational::int(n))
    }
    pub fn symbol(name: &str) -> Expr {
        Expr::term(Rational::ONE, Monomial::symbol(name))
    }
    pub fn term(c: Rational, m: Monomial) -> Expr {
        let mut e = Expr::zero();
        e.add_term(c, m);
        e
    }
    pub fn is_zero(&self) -> bool {
        self.0.is_empty()
    }
    pub fn terms(&self) -> impl Iterator<Item = (&Monomial, Rational)> {
        self.0.iter().map(|(m, c)| (m, *c))
    }
    pub fn len(&self) -> usize {
        self.0.len()
    }
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
    /// The single term of a one-term expression.
    pub fn as_single_term(&self) -> Option<(Rational, &Monomial)> {
        (self.0.len() == 1).then(|| {
            let (m, c) = self.0.iter().next().expect("one term");
            (*c, m)
        })
    }
    pub fn add_term(&mut self, c: Rational, m: Monomial) {
        if c.is_zero() {
            return;
        }
        let sum = self.0.get(&m).copied().unwrap_or(Rational::ZERO) + c;
        if sum.is_zero() {
            self.0.remove(&m);
        } else if self.0.len() >= MAX_TERMS && !self.0.contains_key(&m) {
            trouble(Trouble::Size);
        } else {
            self.0.insert(m, sum);
        }
    }
    /// Adds `other` in place.
    pub fn add_assign(&mut self, other: &Expr) {
        for (m, c) in &other.0 {
            self.add_term(*c, m.clone());
        }
    }
    pub fn add(&self, other: &Expr) -> Expr {
        let mut out = self.clone();
        for (m, c) in &other.0 {
            out.add_term(*c, m.clone());
        }
        out
    }
    pub fn sub(&self, other: &Expr) -> Expr {
        self.add(&other.neg())
    }
    pub fn neg(&self) -> Expr {
        Expr(self.0.iter().map(|(m, c)| (m.clone(), -*c)).collect())
    }
    pub fn scale(&self, r: Rational) -> Expr {
        let mut out = Expr::zero();
        for (m, c) in &self.0 {
            out.add_term(*c * r, m.clone());
        }
        out
    }
    pub fn mul(&self, other: &Expr) -> Expr {
        let mut out = Expr::zero();
        if self.0.len().saturating_mul(other.0.len()) > 4 * MAX_TERMS {
            trouble(Trouble::Size);
            return out;
        }
        for (m1, c1) in &self.0 {
            for (m2, c2) in &other.0 {
                out.add_term(*c1 * *c2, m1.mul(m2));
            }
        }
        out
    }
    /// Division by a single term; `None` when `other` is zero or a sum.
    pub fn div(&self, other: &Expr) -> Option<Expr> {
        let (c, m) = other.as_single_term()?;
        let inv = Expr::term(c.recip()?, m.recip());
        Some(self.mul(&inv))
    }
    pub fn pow(&self, n: i32) -> Option<Expr> {
        if n >= 0 {
            let mut out = Expr::int(1);
            for _ in 0..n {
                out = out.mul(self);
                if out.is_zero() {
                    break;
                }
            }
            Some(out)
        } else {
            let (c, m) = self.as_single_term()?;
            let c = c.recip()?;
            let mut r = Rational::ONE;
            for _ in 0..-n {
                r = r * c;
            }
            Some(Expr::term(r, m.pow(n)))
        }
    }
    /// Symbols that occur in this expression (any power).
    pub fn symbols(&self) -> impl Iterator<Item = &str> {
        self.0.keys().flat_map(|m| m.0.keys().map(String::as_str))
    }
    /// Splits this expression by the power of `name` in each term.
    pub fn split_by_power(&self, name: &str) -> BTreeMap<i32, Expr> {
        let mut out: BTreeMap<i32, Expr> = BTreeMap::new();
        for (m, c) in &self.0 {
            out.entry(m.power_of(name))
                .or_default()
                .add_term(*c, m.without(name));
        }
        out
    }
    /// Drops every term `t` for which `t = x·u` (some monomial `u`) and a term
    /// `y·u` also stands in the original expression: "x is neglected against y".
    /// Repeated factors are covered because the test runs against the original
    /// terms: in `1 + 2ε + ε²`, `2ε` is dropped against `1` and `ε²` against `2ε`.
    pub fn neglect(&self, x: &Monomial, y: &Monomial) -> Expr {
        let mut out = Expr::zero();
        for (m, c) in &self.0 {
            let u = m.mul(&x.recip());
            if !self.0.contains_key(&y.mul(&u)) {
                out.add_term(*c, m.clone());
            }
        }
        out
    }
    /// Evaluates with `value(symbol)`.
    pub fn eval(&self, value: &dyn Fn(&str) -> f64) -> f64 {
        self.0
            .iter()
            .map(|(m, c)| c.to_f64() * m.0.iter().map(|(s, p)| value(s).powi(*p)).product::<f64>())
            .sum()
    }
}

/// Prints an expression in the report's style with the given symbol spelling,
/// e.g. `2 f12/V - I_W1 V δ0/(r0 a)`. Terms come in canonical order.
pub fn to_report_text(e: &Expr, spell: &dyn Fn(&str) -> String) -> String {
    if e.is_zero() {
        return "0".into();
    }
    let mut out = String::new();
    for (i, (m, c)) in e.terms().enumerate() {
        let neg = c.is_negative();
        if i == 0 {
            if neg {
                out.push('-');
            }
        } else {
            out.push_str(if neg { " - " } else { " + " });
        }
        let c = c.abs();
        let mut num: Vec<String> = Vec::new();
        let mut den: Vec<String> = Vec::new();
        if c.num() != 1 {
            num.push(c.num().to_string());
        }
        if c.den() != 1 {
            den.push(c.den().to_string());
        }
        for (s, p) in m.powers() {
            let name = spell(s);
            let (list, p) = if p > 0 { (&mut num, p) } else { (&mut den, -p) };
            list.push(if p == 1 { name } else { format!("{name}^{p}") });
        }
        if num.is_empty() {
            num.push("1".into());
        }
        out.push_str(&num.join(" "));
        match den.len() {
            0 => {}
            1 => {
                out.push('/');
                out.push_str(&den[0]);
            }
            _ => {
                out.push_str("/(");
                out.push_str(&den.join(" "));
                out.push(')');
            }
        }
    }
    out
}

impl fmt::Display for Expr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&to_report_text(self, &|s| s.to_string()))
    }
}

//! Exact parameter derivatives of M, C and K: each derived element part (the
//! matrices split by powers of V, as the kernels write them) as data, a list
//! of terms c·Π p_i^e_i with c an exact rational, from which the value of the
//! part and its derivative with respect to any parameter are evaluated.
//!
//! Why data and not more generated code: the derivative of a term with
//! respect to p_j is the term with e_j lowered by one and multiplied by e_j,
//! so the derivative of every part with respect to every parameter is a
//! function of the same terms the matrices are made of. Emitting ∂X/∂p_j as
//! Rust would store each term once per parameter in it (three to four times the
//! kernels); this stores each term once (`<model>.partials.txt` beside the
//! kernels in generated/) and differentiates it when evaluated. Nothing is
//! approximated: ∂(c Π p^e)/∂p_j = c e_j p_j^(e_j−1) Π_{i≠j} p^e is evaluated as
//! written (no division by p_j, so a parameter at zero has its derivative too),
//! with the rounding of a product of a few factors and nothing else, the same
//! as the matrices' own. Forward-mode dual numbers through the flat program of
//! [`crate::program`] would give the same numbers; the term list is simpler.
//!
//! The text form is a stream of whitespace-separated tokens in four sections
//! (`parts`, `index`, `monomials`, `values`), wrapped at 100 characters; the
//! same function writes it at build time and reads it at run time.

use std::collections::BTreeMap;
use std::fmt::Write;

use crate::derive::Derived;
use crate::expr::Monomial;
use crate::model::Model;

/// The element parts of one derived model (or variant), as terms.
#[derive(Clone, Debug, PartialEq)]
pub struct Partials {
    /// Number of coordinates.
    pub n: usize,
    /// Number of parameters values are given for (the model file's union of
    /// used parameters, as the kernels take them).
    pub params: usize,
    /// (matrix `M`/`C`/`K`, power of V, number of values) of each part: the kernels' layout.
    pub parts: Vec<(char, i32, usize)>,
    /// The row-major index of each value, part after part.
    pub index: Vec<u32>,
    /// Distinct monomials: (parameter, power) factors, parameters increasing.
    #[doc(hidden)] // public for the unit tests in modelgen/tests/unit.rs
    pub monomials: Vec<Vec<(u32, i32)>>,
    /// Each value's terms: (coefficient, monomial).
    #[doc(hidden)] // public for the unit tests in modelgen/tests/unit.rs
    pub values: Vec<Vec<(f64, u32)>>,
    /// The exact coefficients, for the text form.
    #[doc(hidden)] // public for the unit tests in modelgen/tests/unit.rs
    pub exact: Vec<Vec<(i128, i128)>>,
}

/// The derivatives of every value with respect to one parameter: (value, ∂value/∂p)
/// for every value whose terms contain p (structurally: an entry may be 0 at a point).
pub type Sparse = Vec<(usize, f64)>;

impl Partials {
    /// The parts of variant `d` of `model`; `params` are the indices (into
    /// `model.params`) of the parameters values will be given for.
    pub fn compile(model: &Model, d: &Derived, params: &[usize]) -> Partials {
        let index_of: BTreeMap<&str, u32> = params
            .iter()
            .enumerate()
            .map(|(k, &i)| (model.params[i].name.as_str(), k as u32))
            .collect();
        let n = model.coords.len();
        let grouped = crate::program::parts_by_power(model, d);
        let mut known: BTreeMap<Monomial, u32> = BTreeMap::new();
        let mut out = Partials {
            n,
            params: params.len(),
            parts: Vec::new(),
            index: Vec::new(),
            monomials: Vec::new(),
            values: Vec::new(),
            exact: Vec::new(),
        };
        for ((mi, p), entries) in grouped {
            out.parts.push((['M', 'C', 'K'][mi], p, entries.len()));
            for (idx, e) in entries {
                out.index.push(idx as u32);
                let mut terms = Vec::new();
                let mut exact = Vec::new();
                for (m, c) in e.terms() {
                    let id = *known.entry(m.clone()).or_insert_with(|| {
                        let mut f: Vec<(u32, i32)> = m
                            .powers()
                            .map(|(s, p)| (*index_of.get(s).expect("a used parameter"), p))
                            .collect();
                        f.sort_unstable();
                        out.monomials.push(f);
                        out.monomials.len() as u32 - 1
                    });
                    terms.push((c.to_f64(), id));
                    exact.push((c.num(), c.den()));
                }
                out.values.push(terms);
                out.exact.push(exact);
            }
        }
        out
    }

    /// Number of values (non-zero element parts).
    pub fn len(&self) -> usize {
        self.values.len()
    }

    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The value of every part at `p` (what the kernels compute).
    pub fn values(&self, p: &[f64]) -> Vec<f64> {
        assert_eq!(
            p.len(),
            self.params,
            "Partials::values: wrong number of values"
        );
        let mono: Vec<f64> = self
            .monomials
            .iter()
            .map(|f| f.iter().map(|&(i, e)| p[i as usize].powi(e)).product())
            .collect();
        self.values
            .iter()
            .map(|t| t.iter().map(|&(c, m)| c * mono[m as usize]).sum())
            .collect()
    }

    /// ∂(every part)/∂p_j at `p`, for every parameter j (in `p`'s order).
    pub fn derivatives(&self, p: &[f64]) -> Vec<Sparse> {
        assert_eq!(
            p.len(),
            self.params,
            "Partials::derivatives: wrong number of values"
        );
        // Each monomial's derivative with respect to each of its factors.
        let dmono: Vec<Vec<(u32, f64)>> = self
            .monomials
            .iter()
            .map(|f| {
                f.iter()
                    .enumerate()
                    .map(|(k, &(j, e))| {
                        let mut x = e as f64 * p[j as usize].powi(e - 1);
                        for (l, &(i, ei)) in f.iter().enumerate() {
                            if l != k {
                                x *= p[i as usize].powi(ei);
                            }
                        }
                        (j, x)
                    })
                    .collect()
            })
            .collect();
        let mut out: Vec<BTreeMap<usize, f64>> = vec![BTreeMap::new(); self.params];
        for (v, terms) in self.values.iter().enumerate() {
            for &(c, m) in terms {
                for &(j, d) in &dmono[m as usize] {
                    *out[j as usize].entry(v).or_insert(0.0) += c * d;
                }
            }
        }
        out.into_iter().map(|m| m.into_iter().collect()).collect()
    }

    /// The text form (see the module's documentation), after `header` lines.
    pub fn to_text(&self, header: &str) -> String {
        let mut w = Wrap::default();
        w.line(&format!(
            "partials n {} params {} values {} monomials {}",
            self.n,
            self.params,
            self.values.len(),
            self.monomials.len()
        ));
        w.token("parts");
        for (m, p, c) in &self.parts {
            w.token(&format!("{m} {p} {c}"));
        }
        w.end();
        w.token("index");
        for i in &self.index {
            w.token(&i.to_string());
        }
        w.end();
        w.token("monomials");
        for f in &self.monomials {
            let mut t = f.len().to_string();
            for (i, e) in f {
                let _ = write!(t, " {i} {e}");
            }
            w.token(&t);
        }
        w.end();
        w.token("values");
        for (terms, exact) in self.values.iter().zip(&self.exact) {
            let mut t = terms.len().to_string();
            for (&(_, m), &(num, den)) in terms.iter().zip(exact) {
                if den == 1 {
                    let _ = write!(t, " {num} {m}");
                } else {
                    let _ = write!(t, " {num}/{den} {m}");
                }
            }
            w.token(&t);
        }
        w.end();
        format!("{header}{}", w.text)
    }

    /// Reads the text form (lines starting with `#` are comments).
    pub fn parse(text: &str) -> Result<Partials, String> {
        let mut t = Tokens(Box::new(
            text.lines()
                .filter(|l| !l.starts_with('#'))
                .flat_map(str::split_whitespace),
        ));
        t.word("partials")?;
        t.word("n")?;
        let n: usize = t.num("a count")?;
        t.word("params")?;
        let params: usize = t.num("a count")?;
        t.word("values")?;
        let nv: usize = t.num("a count")?;
        t.word("monomials")?;
        let nm: usize = t.num("a count")?;
        t.word("parts")?;
        let mut parts = Vec::new();
        let mut total = 0;
        while total < nv {
            let m = match t.next("a part")? {
                "M" => 'M',
                "C" => 'C',
                "K" => 'K',
                x => return Err(format!("found `{x}`, expected M, C or K")),
            };
            let p: i32 = t.num("a power of V")?;
            let c: usize = t.num("a count")?;
            total += c;
            parts.push((m, p, c));
        }
        t.word("index")?;
        let mut index = Vec::with_capacity(nv);
        for _ in 0..nv {
            let i: u32 = t.num("an index")?;
            if i as usize >= n * n {
                return Err(format!("found index {i}, expected one below {}", n * n));
            }
            index.push(i);
        }
        t.word("monomials")?;
        let mut monomials = Vec::with_capacity(nm);
        for _ in 0..nm {
            let k: usize = t.num("a factor count")?;
            let mut f = Vec::with_capacity(k);
            for _ in 0..k {
                let i: u32 = t.num("a parameter index")?;
                if i as usize >= params {
                    return Err(format!("found parameter {i}, expected one below {params}"));
                }
                f.push((i, t.num("a power")?));
            }
            monomials.push(f);
        }
        t.word("values")?;
        let (mut values, mut exact) = (Vec::with_capacity(nv), Vec::with_capacity(nv));
        for _ in 0..nv {
            let k: usize = t.num("a term count")?;
            let (mut v, mut x) = (Vec::with_capacity(k), Vec::with_capacity(k));
            for _ in 0..k {
                let c = t.next("a coefficient")?;
                let (a, b) = c.split_once('/').unwrap_or((c, "1"));
                let (a, b): (i128, i128) =
                    (parse_num(a, "an integer")?, parse_num(b, "an integer")?);
                if b == 0 {
                    return Err(format!("found `{c}`, expected a rational"));
                }
                let m: u32 = t.num("a monomial index")?;
                if m as usize >= nm {
                    return Err(format!("found monomial {m}, expected one below {nm}"));
                }
                v.push((a as f64 / b as f64, m));
                x.push((a, b));
            }
            values.push(v);
            exact.push(x);
        }
        if let Ok(x) = t.next("the end") {
            return Err(format!("found `{x}` after the last value"));
        }
        Ok(Partials {
            n,
            params,
            parts,
            index,
            monomials,
            values,
            exact,
        })
    }
}

fn parse_num<T: std::str::FromStr>(t: &str, what: &str) -> Result<T, String> {
    t.parse()
        .map_err(|_| format!("found `{t}`, expected {what}"))
}

struct Tokens<'a>(Box<dyn Iterator<Item = &'a str> + 'a>);

impl<'a> Tokens<'a> {
    fn next(&mut self, what: &str) -> Result<&'a str, String> {
        self.0.next().ok_or_else(|| format!("ends before {what}"))
    }
    fn word(&mut self, word: &str) -> Result<(), String> {
        match self.next(word)? {
            t if t == word => Ok(()),
            t => Err(format!("found `{t}`, expected `{word}`")),
        }
    }
    fn num<T: std::str::FromStr>(&mut self, what: &str) -> Result<T, String> {
        parse_num(self.next(what)?, what)
    }
}

/// Tokens joined by spaces into lines of at most 100 characters.
#[derive(Default)]
struct Wrap {
    text: String,
    line: String,
}

impl Wrap {
    fn token(&mut self, t: &str) {
        if !self.line.is_empty() && self.line.len() + 1 + t.len() > 100 {
            self.end();
        }
        if !self.line.is_empty() {
            self.line.push(' ');
        }
        self.line.push_str(t);
    }
    fn end(&mut self) {
        if !self.line.is_empty() {
            self.text.push_str(&self.line);
            self.text.push('\n');
            self.line.clear();
        }
    }
    fn line(&mut self, t: &str) {
        self.end();
        self.text.push_str(t);
        self.text.push('\n');
    }
}

/// The `<variant>.partials.txt` file of each of `derived` (the model, then its variants).
pub fn files(model: &Model, derived: &[Derived]) -> Vec<(String, String)> {
    let used = crate::catalog::union_of_used(derived);
    derived
        .iter()
        .map(|d| {
            let header = format!(
                "# {}\n# Source: models/{}: the element parts of M, C, K by powers of V as terms (modelgen::partials)\n",
                crate::listing::HEADER,
                model.file
            );
            (
                format!("{}.partials.txt", crate::emit::module_name(d)),
                Partials::compile(model, d, &used).to_text(&header),
            )
        })
        .collect()
}

/// The Rust registry of the partials files: `PARTIALS`, (model name, text) for
/// every model and variant, in the order of `files`.
pub fn registry(files: &[(&Model, &[Derived])]) -> String {
    let mut s = format!(
        "// {}\n\n/// Every built-in model's (and variant's) element parts as terms (`modelgen::partials`).\npub static PARTIALS: &[(&str, &str)] = &[\n",
        crate::listing::HEADER
    );
    for (_, derived) in files {
        for d in derived.iter() {
            let _ = writeln!(
                s,
                "    ({:?}, include_str!(concat!(env!(\"OUT_DIR\"), \"/modelgen/{}.partials.txt\"))),",
                d.name,
                crate::emit::module_name(d)
            );
        }
    }
    s.push_str("];\n");
    s
}

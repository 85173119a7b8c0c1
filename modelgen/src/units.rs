//! Units and dimensions.
//!
//! The report works in slug, ft, lb, s and rad. A [`Unit`] is a conversion factor
//! to those units and a dimension: exponents of force (lb), length (ft) and time
//! (s), plus the exponent of rad, which is kept for printing but is dimensionless
//! when dimensions are compared (a yaw stiffness in lb·ft/rad times an angle in
//! rad is a moment in lb·ft).

use crate::syntax::UnitAst;

/// Exponents of lb, ft, s.
pub type Dim = [i32; 3];

#[derive(Clone, Debug, PartialEq)]
pub struct Unit {
    /// Multiply a value in this unit by `factor` to get report units.
    pub factor: f64,
    pub dim: Dim,
    pub rad: i32,
}

/// The atoms a unit may be built from: report units first, then the SI and
/// customary units that Table 3.1 and 4.1 print beside them.
const ATOMS: &[(&str, f64, Dim, i32)] = &[
    ("1", 1.0, [0, 0, 0], 0),
    ("lb", 1.0, [1, 0, 0], 0),
    ("ft", 1.0, [0, 1, 0], 0),
    ("s", 1.0, [0, 0, 1], 0),
    ("rad", 1.0, [0, 0, 0], 1),
    ("slug", 1.0, [1, -1, 2], 0),
    ("in", 1.0 / 12.0, [0, 1, 0], 0),
    ("mph", 5280.0 / 3600.0, [0, 1, -1], 0),
    ("fps", 1.0, [0, 1, -1], 0),
    ("m", 1.0 / 0.3048, [0, 1, 0], 0),
    ("kg", 1.0 / 14.593_902_937_206_364, [1, -1, 2], 0),
    ("N", 1.0 / 4.448_221_615_260_5, [1, 0, 0], 0),
];

/// Names of the accepted unit atoms, for messages.
pub fn atom_names() -> String {
    ATOMS.iter().map(|a| a.0).collect::<Vec<_>>().join(", ")
}

impl Unit {
    pub fn one() -> Unit {
        Unit {
            factor: 1.0,
            dim: [0; 3],
            rad: 0,
        }
    }
    /// Resolves a written unit; `Err` names the first atom that is not a unit.
    pub fn from_ast(u: &UnitAst) -> Result<Unit, (crate::diag::Span, String)> {
        let mut out = Unit::one();
        for (atom, p) in &u.factors {
            let Some((_, f, d, r)) = ATOMS.iter().find(|a| a.0 == atom.text) else {
                return Err((
                    atom.span.clone(),
                    format!("found `{}`, expected a unit ({})", atom.text, atom_names()),
                ));
            };
            out.factor *= f.powi(*p);
            for (o, di) in out.dim.iter_mut().zip(d) {
                *o += di * p;
            }
            out.rad += r * p;
        }
        Ok(out)
    }
    pub fn mul(&self, o: &Unit, p: i32) -> Unit {
        let mut out = self.clone();
        out.factor *= o.factor.powi(p);
        for (d, od) in out.dim.iter_mut().zip(o.dim) {
            *d += od * p;
        }
        out.rad += o.rad * p;
        out
    }
}

/// Prints a product of named factors to integer powers as a unit, e.g.
/// `lb*s/ft` or `slug*ft^2`; `1` when there is none.
pub fn powers_text<'a>(factors: impl IntoIterator<Item = (&'a str, i32)>) -> String {
    let mut num = Vec::new();
    let mut den = Vec::new();
    for (name, p) in factors {
        let (list, p) = if p > 0 { (&mut num, p) } else { (&mut den, -p) };
        if p == 0 {
            continue;
        }
        list.push(if p == 1 {
            name.to_string()
        } else {
            format!("{name}^{p}")
        });
    }
    let n = if num.is_empty() {
        "1".to_string()
    } else {
        num.join("*")
    };
    if den.is_empty() {
        n
    } else {
        format!("{n}/{}", den.join("/"))
    }
}

/// Prints a dimension in report units, e.g. `lb*s/ft`.
pub fn dim_text(d: &Dim) -> String {
    powers_text(["lb", "ft", "s"].into_iter().zip(d.iter().copied()))
}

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

/// Metres in a foot (exact, by definition).
pub const M_PER_FT: f64 = 0.3048;
/// Kilograms in a slug.
pub const KG_PER_SLUG: f64 = 14.593_902_937_206_364;
/// Newtons in a pound-force (exact, by definition).
pub const N_PER_LB: f64 = 4.448_221_615_260_5;
/// Feet per second in a mile per hour.
pub const FPS_PER_MPH: f64 = 5280.0 / 3600.0;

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
    ("mph", FPS_PER_MPH, [0, 1, -1], 0),
    ("fps", 1.0, [0, 1, -1], 0),
    ("m", 1.0 / M_PER_FT, [0, 1, 0], 0),
    ("kg", 1.0 / KG_PER_SLUG, [1, -1, 2], 0),
    ("N", 1.0 / N_PER_LB, [1, 0, 0], 0),
];

/// The speed units a user may write (the report's mph and ft/s, and SI), with
/// feet per second in each; longest name first, so that a suffix match finds
/// `ft/s` before `s`.
pub const SPEED_UNITS: [(&str, f64); 5] = [
    ("km/h", 1000.0 / 3600.0 / M_PER_FT),
    ("m/s", 1.0 / M_PER_FT),
    ("ft/s", 1.0),
    ("mph", FPS_PER_MPH),
    ("fps", 1.0),
];

/// The SI atom for each report atom and how many of it make one of the report's.
const SI: &[(&str, &str, f64)] = &[
    ("slug", "kg", KG_PER_SLUG),
    ("ft", "m", M_PER_FT),
    ("in", "m", M_PER_FT / 12.0),
    ("lb", "N", N_PER_LB),
    ("s", "s", 1.0),
    ("rad", "rad", 1.0),
];

/// The factors of a unit as [`powers_text`] writes it (`lb*ft/rad`,
/// `slug*ft^2`, `1/s`): each atom with its power; None if it is not one.
pub fn parse_powers(text: &str) -> Option<Vec<(&str, i32)>> {
    let mut out = Vec::new();
    for (k, part) in text.split('/').enumerate() {
        let sign = if k == 0 { 1 } else { -1 };
        for f in part.split('*') {
            let (name, p) = match f.split_once('^') {
                Some((n, p)) => (n, p.parse::<i32>().ok()?),
                None => (f, 1),
            };
            if name.is_empty() {
                return None;
            }
            if name != "1" {
                out.push((name, sign * p));
            }
        }
    }
    Some(out)
}

/// The SI twin of a report unit: the factor that takes a value in it to SI, and
/// the SI unit (`lb*ft/rad` → 1.3558…, `N*m/rad`). None when the unit is already
/// SI (dimensionless, seconds, radians) or is not built of the report's atoms.
pub fn si(unit: &str) -> Option<(f64, String)> {
    let mut factor = 1.0;
    let mut atoms = Vec::new();
    let mut converts = false;
    for (name, p) in parse_powers(unit)? {
        let (_, si, f) = SI.iter().find(|a| a.0 == name)?;
        factor *= f.powi(p);
        converts |= *f != 1.0;
        atoms.push((*si, p));
    }
    converts.then(|| (factor, powers_text(atoms)))
}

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

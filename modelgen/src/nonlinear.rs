//! The nonlinear elements: what a simulation needs beyond M, C and K.
//!
//! A nonlinear element is one whose force is not linear in its deflection and
//! rate: a spring with a `clearance` (a deadband: no force within ±gap), an
//! element with `friction` (Coulomb: a force of constant magnitude against the
//! rate), a contact with `saturation` (creep forces bounded by μ N). The
//! generator derives, from the same kinematic and test maps as the linear
//! elements, for each of them:
//!
//! * **channels**, linear maps of the coordinates and their rates,
//!   `c = G0·(q, u) + G1·(q̇, u̇)` (columns the coordinates, then the track
//!   inputs of [`crate::inputs`]): an element's deflection or rate (its first
//!   point's motion less its second's, along its direction), a wheel's three
//!   creepages (exactly the linear ones of [`crate::contact`], G1 carrying the
//!   1/V);
//! * **forces**, the test maps the element's forces act through: a force F_f
//!   adds T[·, f]·F_f to the left-hand side M q̈ + C q̇ + K q (for an element
//!   its test map: its spring adds k·T⊗J there; for a wheel the negated test
//!   map of the contact point, the rail's force acting on it);
//! * **values**, the law's parameters as expressions (spring × count, gap, …).
//!
//! The runtime (`railstab::nonlinear`) evaluates the law on the channels and
//! applies it through the forces. What enters M, C and K: a clearance spring
//! nothing (its linearisation about the centred position, for a gap > 0; the
//! runtime adds k for a zero gap), a friction element nothing (the runtime adds
//! its equivalent viscous damping, Den Hartog's c = 4F/(πωA) at the stated
//! amplitude A and frequency ω/2π: π is not in the generator's exact
//! arithmetic), a saturating contact its linear Kalker terms as before (the
//! law's slope at zero creepage). Layouts, per law:
//!
//! | law       | channels                         | forces                     | values |
//! |-----------|----------------------------------|----------------------------|--------|
//! | clearance | deflection                       | 1                          | k·count, gap |
//! | friction  | rate [, normal element's deflection] | 1                      | level·count, amplitude, frequency [, preload, spring of the normal element] |
//! | contact   | per wheel ξ_lat, ξ_long, ξ_spin, y | per wheel F_lat, F_long, M_spin | f11, f12, f22, f33, μ, W_APP/2, σ, λ1, Δ1, a, r0 |
//!
//! (y: the wheelset centre's lateral displacement relative to the rails, the
//! argument of a contact geometry table; σ = +1 left, −1 right.)
//!
//! A `pair` element is two nonlinear elements (as written, and its mirror).
//! This module knows the laws' layouts, no particular model.

use serde::{Deserialize, Serialize};

use crate::assembly::Sparse;
use crate::expr::Expr;
use crate::lin::Lin;

/// What a law is, as the runtime reads it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Law {
    /// A spring acting beyond ±gap.
    Clearance,
    /// Coulomb friction; `damping`: the level is an equivalent viscous damping;
    /// `normal`: the level is a ratio of another element's force.
    Friction { damping: bool, normal: bool },
    /// Creep forces saturating at μ N (Shen, Hedrick and Elkins).
    Contact,
}

/// One nonlinear element as the runtime needs it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ElementInfo {
    /// `front.secondary_lateral`, `front.secondary_lateral (mirror)`, `wheelset.contact`.
    pub name: String,
    pub law: Law,
    /// Its first channel, force and value (the rest follow, as the module's table says).
    pub channel: usize,
    pub force: usize,
    pub value: usize,
    /// The unit of its deflection (`ft`, `rad`); creepages are dimensionless.
    pub unit: String,
}

/// The nonlinear elements of one variant.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Nonlinear {
    /// G0, G1: channel × (coordinates, inputs).
    pub g: [Sparse; 2],
    /// Row (coordinate) × force.
    pub t: Sparse,
    pub values: Vec<Expr>,
    pub elements: Vec<ElementInfo>,
    /// How many channels and forces there are.
    pub channels: usize,
    pub forces: usize,
}

impl Nonlinear {
    /// Every expression, for the parameters they use.
    pub fn expressions(&self) -> impl Iterator<Item = &Expr> {
        self.g
            .iter()
            .chain(std::iter::once(&self.t))
            .flat_map(|m| m.values())
            .chain(&self.values)
    }
}

/// Collects the nonlinear elements while the derivation runs.
#[derive(Default)]
pub struct Builder {
    out: Nonlinear,
    channels: usize,
    forces: usize,
}

impl Builder {
    /// Starts element `name` of law `law`; returns its index.
    pub fn element(&mut self, name: String, law: Law, unit: &str) -> usize {
        self.out.elements.push(ElementInfo {
            name,
            law,
            channel: self.channels,
            force: self.forces,
            value: self.out.values.len(),
            unit: unit.to_string(),
        });
        self.out.elements.len() - 1
    }
    /// A channel G0·(q, u) + G1·(q̇, u̇).
    pub fn channel(&mut self, g0: &Lin, g1: &Lin) {
        for (g, lin) in self.out.g.iter_mut().zip([g0, g1]) {
            for (j, e) in lin.coords() {
                if !e.is_zero() {
                    g.insert((self.channels, j), e.clone());
                }
            }
        }
        self.channels += 1;
    }
    /// A force acting through `t` (times `sign`) on the left-hand side.
    pub fn force(&mut self, t: &Lin, sign: i128) {
        for (i, e) in t.coords() {
            if !e.is_zero() {
                self.out.t.insert((i, self.forces), e.mul(&Expr::int(sign)));
            }
        }
        self.forces += 1;
    }
    pub fn value(&mut self, v: Expr) {
        self.out.values.push(v);
    }
    pub fn finish(self) -> Nonlinear {
        let mut out = self.out;
        out.channels = self.channels;
        out.forces = self.forces;
        out
    }
}

/// The listing's section of the nonlinear elements (empty without any): each
/// element's law and values, then G0, G1 and T element by element.
pub fn listing_section(model: &crate::model::Model, d: &crate::derive::Derived) -> String {
    use crate::expr::to_report_text;
    use crate::listing::{element_name, spell};
    let nl = &d.response.nonlinear;
    if nl.elements.is_empty() {
        return String::new();
    }
    let spell = |s: &str| spell(model, s);
    let n = model.coords.len();
    let mut out = format!(
        "\nNONLINEAR ELEMENTS: M q'' + C q' + K q + [T] {{F(c)}} = 0, channels {{c}} = [G0] {{x; u}} + [G1] {{x'; u'}} (columns 1-{n} the coordinates, then the inputs)\n\nElement  Name [law]: channels, forces, values\n"
    );
    for (k, e) in nl.elements.iter().enumerate() {
        let next = nl.elements.get(k + 1);
        let values: Vec<String> = nl.values[e.value..next.map_or(nl.values.len(), |x| x.value)]
            .iter()
            .map(|v| to_report_text(v, &spell))
            .collect();
        let law = match &e.law {
            Law::Clearance => "clearance: k·count, gap".to_string(),
            Law::Friction { damping, normal } => format!(
                "friction: {}, amplitude, frequency{}",
                if *damping {
                    "equivalent damping·count"
                } else if *normal {
                    "ratio·count"
                } else {
                    "force·count"
                },
                if *normal {
                    ", normal element's preload, spring"
                } else {
                    ""
                }
            ),
            Law::Contact => {
                "contact: f11, f12, f22, f33, mu, W/2, side, lambda1, Delta1, a, r0".to_string()
            }
        };
        out.push_str(&format!(
            "{:>3}  {} [{law}]: from channel {}, force {}: {}\n",
            k + 1,
            e.name,
            e.channel + 1,
            e.force + 1,
            values.join("; ")
        ));
    }
    for (p, mat) in nl.g.iter().enumerate() {
        out.push_str(&format!("\nELEMENTS OF CHANNEL MATRIX G{p}\n"));
        for ((i, j), e) in mat {
            out.push_str(&format!(
                "  {} = {}\n",
                element_name('G', *i, *j),
                to_report_text(e, &spell)
            ));
        }
    }
    out.push_str("\nELEMENTS OF FORCE MATRIX T\n");
    for ((i, j), e) in &nl.t {
        out.push_str(&format!(
            "  {} = {}\n",
            element_name('T', *i, *j),
            to_report_text(e, &spell)
        ));
    }
    out
}

/// Every term of every nonlinear statement of `model`'s elements has its
/// dimension (the clearance and amplitude the deflection's, the friction level
/// a force, a ratio, or the damper's, the frequency 1/s, a clearance spring
/// the spring's), or a diagnostic at the element: the linear matrices, which
/// check the linear elements' terms, do not see these.
pub fn check_dims(model: &crate::model::Model) -> Vec<crate::diag::Diagnostic> {
    use crate::outputs::unit_of;
    use crate::units::{Dim, dim_text};
    let mut out = Vec::new();
    for g in &model.elements {
        let e = &g.item;
        let (defl, _) = unit_of(e.direction, 0, false);
        let (force, _) = unit_of(e.direction, 0, true);
        let per = |a: Dim, b: Dim| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        let mut want: Vec<(&str, &Expr, Dim)> = Vec::new();
        if let (Some(k), Some(gap)) = (&e.spring, &e.clearance) {
            want.push(("spring", k, per(force, defl)));
            want.push(("clearance", gap, defl));
        }
        if let Some(f) = &e.friction {
            let level = if f.damping {
                per(force, [defl[0], defl[1], defl[2] - 1])
            } else if let Some((name, _)) = &f.of {
                // A ratio of the named element's force to this one's.
                match model.elements.iter().find(|x| &x.item.name == name) {
                    Some(other) => per(force, unit_of(other.item.direction, 0, true).0),
                    None => [0, 0, 0],
                }
            } else {
                force
            };
            want.push(("friction", &f.level, level));
            want.push(("amplitude", &f.amplitude, defl));
            want.push(("frequency", &f.frequency, [0, 0, -1]));
        }
        for (what, x, d) in want {
            let bad = x
                .terms()
                .find(|(m, _)| crate::dims::monomial_dim(model, m) != Some(d));
            if let Some((m, r)) = bad {
                let t = Expr::term(r, m.clone());
                let got = crate::dims::monomial_dim(model, m)
                    .map(|d| dim_text(&d))
                    .unwrap_or_else(|| "a symbol that is not a parameter".into());
                out.push(
                    crate::diag::Diagnostic::new(
                        e.span.clone(),
                        format!(
                            "found a term of dimension {got} (`{t}`) in the {what} of element `{}`, expected {}",
                            e.name,
                            dim_text(&d)
                        ),
                    )
                    .in_context(&e.context),
                );
            }
        }
    }
    out
}

//! The resolved model: what a model file and the files it includes describe,
//! with every name looked up, every block instantiated, units converted and
//! expressions exact. Nothing here knows what a wheelset or a truck is; the
//! resolution itself is in [`crate::resolve`].

use std::collections::BTreeMap;
use std::path::Path;

use crate::diag::{Diagnostic, Span};
use crate::expr::{Expr, Monomial};
use crate::lin::{Component, Lin};
use crate::units::Unit;

/// The speed symbol, reserved in every model.
pub const SPEED: &str = "V";

#[derive(Clone, Debug)]
pub struct Param {
    pub name: String,
    pub symbol: String,
    pub unit_text: String,
    pub unit: Unit,
    pub doc: String,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct Coord {
    pub name: String,
    pub unit_text: String,
    pub unit: Unit,
    pub doc: String,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SetValue {
    /// In the parameter's declared unit.
    pub value: f64,
    pub source: String,
}

#[derive(Clone, Debug)]
pub struct ParamSet {
    pub name: String,
    /// The file that declares the set, relative to the models directory.
    pub file: String,
    /// A base for other sets only: not checked for completeness, not offered.
    pub partial: bool,
    pub base: Option<String>,
    pub source: String,
    /// Every value, the base's included.
    pub values: BTreeMap<String, SetValue>,
    /// The values as the set writes them (without its base's), in order.
    pub entries: Vec<(String, SetValue)>,
    pub span: Span,
}

/// A statement switched by an option (`None`: always on).
#[derive(Clone, Debug)]
pub struct Guarded<T> {
    pub option: Option<String>,
    pub item: T,
}

/// A value with the place it was written.
#[derive(Clone, Debug)]
pub struct Spanned<T> {
    pub value: T,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct Body {
    /// The full name: `car_body`, `front.bolster`, `front_ws1` (an instance's `self`).
    pub name: String,
    pub span: Span,
    /// The uses that created it (empty at the model's top level).
    pub context: Vec<String>,
    /// Parent body and this body's origin in the parent's frame (ft).
    pub parent: Option<(usize, [Expr; 3])>,
    pub mass: Option<Spanned<Expr>>,
    /// Moments of inertia about the spin, yaw and roll axes through the body's origin.
    pub inertia: [Option<Spanned<Expr>>; 3],
    pub spin_rate: Option<Spanned<Expr>>,
    pub weight: Option<Spanned<Expr>>,
    /// Own motion per component (relative to the parent, if any); a term may
    /// be another body's motion, which the kinematics resolves.
    pub motion: Vec<Guarded<(Component, Lin, Span)>>,
    /// Weights with which this body's equation of each component enters the rows.
    pub equation: Vec<Guarded<(Component, Lin, Span)>>,
}

/// Where an element attaches: a body (or the track when `None`) and a point.
#[derive(Clone, Debug)]
pub struct Attach {
    pub body: Option<usize>,
    pub at: [Expr; 3],
}

#[derive(Clone, Debug)]
pub struct Element {
    pub name: String,
    pub span: Span,
    pub context: Vec<String>,
    pub direction: Component,
    pub a: Attach,
    pub b: Attach,
    pub spring: Option<Expr>,
    pub damper: Option<Expr>,
    pub count: Expr,
    pub pair: bool,
    /// Compressive force: +preload along the direction on `a`, −preload on `b`.
    pub preload: Option<Expr>,
    /// Carries load in the static equilibrium; adds nothing to M, C, K.
    pub support: bool,
    /// The spring acts only beyond ±clearance (a deadband, nonlinear).
    pub clearance: Option<Expr>,
    /// Coulomb friction along the direction (nonlinear).
    pub friction: Option<Friction>,
    /// Statements switched by an option (keyword, option; `!name` for `if not`).
    pub guards: Vec<(String, String)>,
}

/// Coulomb friction in an element: a force of constant magnitude against the
/// element's rate, |F| = `level` (or `level` × the normal force of element
/// `of`), whose linear stand-in is the viscous damper that dissipates as much
/// per cycle at `amplitude` and `frequency` (Den Hartog: c = 4F/(πωA)).
#[derive(Clone, Debug)]
pub struct Friction {
    /// `level` is the equivalent viscous damping (the force is then
    /// (π/4)·ω·A·level), not a force.
    pub damping: bool,
    pub level: Expr,
    /// The element (full name, where written) whose force is the normal force.
    pub of: Option<(String, Span)>,
    pub amplitude: Expr,
    /// Hz.
    pub frequency: Expr,
}

impl Element {
    /// The element with the statements `on` switches off removed.
    pub fn switched(&self, on: &dyn Fn(&Option<String>) -> bool) -> Element {
        let mut e = self.clone();
        for (kw, opt) in &self.guards {
            if on(&Some(opt.clone())) {
                continue;
            }
            match kw.as_str() {
                "spring" => e.spring = None,
                "damper" => e.damper = None,
                "preload" => e.preload = None,
                "clearance" => e.clearance = None,
                "friction" => e.friction = None,
                _ => {}
            }
        }
        e
    }
    /// Whether the element has a nonlinear law (a clearance on its spring, friction).
    pub fn is_nonlinear(&self) -> bool {
        (self.clearance.is_some() && self.spring.is_some()) || self.friction.is_some()
    }
}

/// Wheel/rail contact on a wheelset: every field the derivation needs, typed.
#[derive(Clone, Debug)]
pub struct Contact {
    pub span: Span,
    pub context: Vec<String>,
    pub body: usize,
    /// The left and right wheel bodies (their spin is the wheels' torsion), or
    /// none for a rigid axle written as one body.
    pub wheels: Option<(usize, usize)>,
    /// The body the wheels roll on (flexible track: the rails move and roll),
    /// its origin at the track centre at the level of the contact points; none
    /// for the rigid track.
    pub rails: Option<usize>,
    /// Half the distance between the contact points, a.
    pub gauge: Expr,
    /// Centred rolling radius, r0.
    pub radius: Expr,
    /// Kalker's coefficients per wheel: f11, f12, f22, f33.
    pub creep: [Expr; 4],
    /// Effective conicity, λ1.
    pub conicity: Expr,
    /// Contact-angle-difference coefficient, Δ1.
    pub contact_angle_difference: Expr,
    /// Axle load carried by the wheelset, W_APP.
    pub load: Expr,
    /// Where the wheelset meets the track along the vehicle (ft, forward): each
    /// wheelset sees the track's irregularities as they pass under it.
    pub position: Expr,
    /// The friction coefficient μ at which the creep forces saturate
    /// (nonlinear; none: Kalker's linear law at every amplitude).
    pub saturation: Option<Expr>,
    /// The option that switches `saturation` (`!name`: off by it).
    pub saturation_guard: Option<String>,
}

impl Contact {
    /// The contact with the statements `on` switches off removed.
    pub fn switched(&self, on: &dyn Fn(&Option<String>) -> bool) -> Contact {
        let mut c = self.clone();
        if !on(&self.saturation_guard) {
            c.saturation = None;
        }
        c
    }
}

/// The fields a contact statement takes, with the number of values each takes.
pub const CONTACT_FIELDS: &[(&str, usize, &str)] = &[
    (
        "gauge",
        1,
        "half the distance between the contact points, a",
    ),
    ("radius", 1, "centred rolling radius, r0"),
    (
        "creep",
        4,
        "Kalker coefficients per wheel: f11, f12, f22, f33",
    ),
    ("conicity", 1, "effective conicity, λ1"),
    (
        "contact_angle_difference",
        1,
        "contact-angle-difference coefficient, Δ1",
    ),
    ("load", 1, "axle load carried by the wheelset, W_APP"),
    (
        "position",
        1,
        "the contact's longitudinal position in the vehicle (ft, forward), where the track's irregularities reach it (optional: 0)",
    ),
    (
        "saturation",
        1,
        "the friction coefficient μ at which the creep forces saturate in a simulation (optional: linear creep)",
    ),
];

#[derive(Clone, Debug)]
pub struct Check {
    /// Index of the parameter checked.
    pub param: usize,
    pub expected: Expr,
    pub within: f64,
    pub doc: String,
}

#[derive(Clone, Debug)]
pub struct Neglect {
    pub small: Monomial,
    pub against: Monomial,
    pub why: String,
    pub span: Span,
}

#[derive(Clone, Debug)]
pub struct Variant {
    pub name: String,
    /// Whether the variant switches `options` on (else off).
    pub on: bool,
    pub options: Vec<String>,
    pub doc: String,
}

#[derive(Clone, Debug)]
pub struct Model {
    pub name: String,
    pub title: String,
    pub source: String,
    /// Path of the model file relative to the models directory.
    pub file: String,
    /// (name, on by default, description).
    pub options: Vec<(String, bool, String)>,
    pub variants: Vec<Variant>,
    pub params: Vec<Param>,
    pub coords: Vec<Coord>,
    pub sets: Vec<ParamSet>,
    /// The parameter that is the acceleration of gravity (`gravity g`).
    pub gravity: Option<usize>,
    /// `default` values: what a set that gives a parameter no value takes.
    pub defaults: Vec<(String, SetValue)>,
    pub bodies: Vec<Body>,
    pub elements: Vec<Guarded<Element>>,
    pub contacts: Vec<Contact>,
    pub neglects: Vec<Guarded<Neglect>>,
    pub checks: Vec<Check>,
    /// The quantities the response to the track reports (`output` statements).
    pub outputs: Vec<crate::outputs::Output>,
    /// Warnings found while resolving (the model resolved all the same).
    pub warnings: Vec<Diagnostic>,
}

impl Model {
    pub fn param(&self, name: &str) -> Option<usize> {
        self.params.iter().position(|p| p.name == name)
    }
}

/// Where include paths may lead: the folder of the model file (and below it)
/// and the extra folders listed (the built-in blocks, for a model file given at
/// run time), unless any path is allowed.
#[derive(Clone, Debug, Default)]
pub struct Includes {
    /// Further folders (absolute or relative to the models directory) whose
    /// files may be included.
    pub roots: Vec<std::path::PathBuf>,
    /// Any file may be included (`--allow-any-include`).
    pub anywhere: bool,
}

/// Reads and resolves one model file (`rel` is relative to `root`, the models
/// directory); includes stay inside `root`.
pub fn resolve(root: &Path, rel: &str) -> Result<Model, Vec<Diagnostic>> {
    crate::resolve::resolve(root, rel, &Includes::default())
}

/// Parses one expression in model-file syntax over the given symbols (and `V`),
/// e.g. a matrix element transcribed from the report for the audit.
pub fn parse_expression(
    file: &str,
    line: usize,
    text: &str,
    symbols: &[&str],
) -> Result<Expr, Vec<Diagnostic>> {
    crate::resolve::parse_expression(file, line, text, symbols)
}

//! Outputs: the quantities the response to the track reports, declared in the
//! model files (`output NAME = QUANTITY … "description"`), each a linear map
//! y = (Y0 + s Y1 + s² Y2)·(q, u) of the coordinates q and the track inputs u
//! (columns past the coordinates, see [`crate::inputs`]):
//!
//! * `displacement|velocity|acceleration COMPONENT of BODY [at (x, y, z)]`: the
//!   absolute motion of a body point (the body's kinematic map carried to the
//!   point), Y_p for p = 0, 1, 2;
//! * `deflection|rate|force of ELEMENT`: an element's deflection along its
//!   direction (its first point's motion less its second's), its rate, or the
//!   force it carries (spring × deflection + damper × rate, times its `count`;
//!   for a `pair` element the one as written);
//! * `rail_force lateral [left|right] of BODY`: the lateral force of the rails
//!   on one wheel of the contact on BODY (or on both), its creep forces and
//!   the lateral component of its normal load (−f11 ξx − f12 ξsp − W_APP/2 ·
//!   tilt, [`crate::contact::lateral_force`]);
//! * `rail_displacement lateral of BODY`: the lateral displacement of the
//!   contact points relative to the rails (x + r0 φ − y_rail).
//!
//! Every coefficient is dimension-checked against the output's unit.

use crate::assembly::Sparse;
use crate::derive::Kinematics;
use crate::diag::{Diagnostic, Span};
use crate::expr::Expr;
use crate::lin::{Component, Lin};
use crate::model::Model;
use crate::units::{Dim, dim_text};

/// An `output` statement, resolved.
#[derive(Clone, Debug)]
pub struct Output {
    /// The full name (`floor_front`, `front_ws1.rail_force_left`).
    pub name: String,
    pub doc: String,
    pub span: Span,
    pub context: Vec<String>,
    pub quantity: Quantity,
    /// The output's unit in report units (`ft/s^2`, `lb`).
    pub unit: String,
    /// The quantity as written, with names resolved (for listings).
    pub text: String,
}

#[derive(Clone, Debug)]
pub enum Quantity {
    /// Derivative `order` (0, 1, 2) of `component` of the point `at` of `body`.
    Point {
        order: usize,
        component: Component,
        body: usize,
        at: [Expr; 3],
    },
    /// Of element `element` (an index into `Model::elements`).
    Element {
        what: ElementQuantity,
        element: usize,
    },
    /// The lateral force of the rails on the wheels `sides` (0 left, 1 right)
    /// of contact `contact`.
    RailForce { contact: usize, sides: Vec<usize> },
    /// The lateral displacement of contact `contact`'s points relative to the rails.
    RailDisplacement { contact: usize },
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ElementQuantity {
    Deflection,
    Rate,
    Force,
}

impl Output {
    /// For a body point: (order, component name).
    pub fn point(&self) -> Option<(usize, String)> {
        match &self.quantity {
            Quantity::Point {
                order, component, ..
            } => Some((*order, component.name().to_string())),
            _ => None,
        }
    }
}

fn is_translation(c: Component) -> bool {
    Component::TRANSLATIONS.contains(&c)
}

/// The output's dimension and its unit text, for a quantity along `component`
/// differentiated `order` times (`force`: a force or moment instead).
pub fn unit_of(component: Component, order: usize, force: bool) -> (Dim, String) {
    let t = is_translation(component);
    let (mut d, base) = match (force, t) {
        (true, true) => ([1, 0, 0], "lb"),
        (true, false) => ([1, 1, 0], "lb*ft"),
        (false, true) => ([0, 1, 0], "ft"),
        (false, false) => ([0, 0, 0], "rad"),
    };
    d[2] -= order as i32;
    let text = match order {
        0 => base.to_string(),
        1 => format!("{base}/s"),
        p => format!("{base}/s^{p}"),
    };
    (d, text)
}

/// The output's dimension.
fn dim_of(model: &Model, q: &Quantity) -> Dim {
    match q {
        Quantity::Point {
            order, component, ..
        } => unit_of(*component, *order, false).0,
        Quantity::Element { what, element } => {
            let d = model.elements[*element].item.direction;
            match what {
                ElementQuantity::Deflection => unit_of(d, 0, false).0,
                ElementQuantity::Rate => unit_of(d, 1, false).0,
                ElementQuantity::Force => unit_of(d, 0, true).0,
            }
        }
        Quantity::RailForce { .. } => [1, 0, 0],
        Quantity::RailDisplacement { .. } => [0, 1, 0],
    }
}

/// Y0, Y1, Y2 of output `o` as maps of the extended coordinates.
fn maps(
    model: &Model,
    kin: &mut Kinematics,
    on: &dyn Fn(&Option<String>) -> bool,
    q: &Quantity,
) -> [Lin; 3] {
    let mut y: [Lin; 3] = Default::default();
    match q {
        Quantity::Point {
            order,
            component,
            body,
            at,
        } => y[*order] = kin.j(*body).at_point(at)[*component].clone(),
        Quantity::Element { what, element } => {
            let g = &model.elements[*element];
            if !on(&g.option) {
                return y;
            }
            let e = &g.item.switched(on);
            let (ja, _) = crate::derive::attach_maps(kin, &e.a, e.b.body, false);
            let (jb, _) = crate::derive::attach_maps(kin, &e.b, e.a.body, false);
            let delta = &ja[e.direction] - &jb[e.direction];
            let scaled = |x: &Option<Expr>| {
                delta.map(|c| c.mul(&x.clone().unwrap_or_default().mul(&e.count)))
            };
            match what {
                ElementQuantity::Deflection => y[0] = delta,
                ElementQuantity::Rate => y[1] = delta,
                ElementQuantity::Force => {
                    y[0] = scaled(&e.spring);
                    y[1] = scaled(&e.damper);
                }
            }
        }
        Quantity::RailForce { contact, sides } => {
            let c = &model.contacts[*contact];
            for &side in sides {
                let w = crate::contact::wheel(c, *contact, kin, side);
                let (rate, disp) = crate::contact::lateral_force(c, &w);
                y[1] = &y[1] + &rate;
                y[0] = &y[0] + &disp;
            }
        }
        Quantity::RailDisplacement { contact } => {
            let c = &model.contacts[*contact];
            y[0] = crate::contact::wheel(c, *contact, kin, 0).lateral;
        }
    }
    y
}

/// Y0, Y1, Y2 of every output of `model` (rows the outputs), each term's
/// dimension checked.
pub fn derive(
    model: &Model,
    kin: &mut Kinematics,
    on: &dyn Fn(&Option<String>) -> bool,
) -> ([Sparse; 3], Vec<Diagnostic>) {
    let n = model.coords.len();
    let mut out: [Sparse; 3] = Default::default();
    let mut diags = Vec::new();
    for (o, decl) in model.outputs.iter().enumerate() {
        let want = dim_of(model, &decl.quantity);
        let y = maps(model, kin, on, &decl.quantity);
        let mut reported = false;
        for (p, lin) in y.iter().enumerate() {
            for (j, e) in lin.coords() {
                let col = if j < n {
                    model.coords[j].unit.dim
                } else {
                    crate::inputs::unit_dim(j - n)
                };
                let expect = [
                    want[0] - col[0],
                    want[1] - col[1],
                    want[2] - col[2] + p as i32,
                ];
                let bad = e
                    .terms()
                    .find(|(m, _)| crate::dims::monomial_dim(model, m) != Some(expect));
                if let (Some((m, r)), false) = (bad, reported) {
                    reported = true;
                    let t = Expr::term(r, m.clone());
                    let got = crate::dims::monomial_dim(model, m)
                        .map(|d| dim_text(&d))
                        .unwrap_or_else(|| "a symbol that is not a parameter".into());
                    diags.push(
                        Diagnostic::new(
                            decl.span.clone(),
                            format!(
                                "found a term of dimension {got} (`{t}`) in output `{}`, expected {} (a unit slip in a point or a parameter?)",
                                decl.name,
                                dim_text(&expect)
                            ),
                        )
                        .in_context(&decl.context),
                    );
                }
                out[p].insert((o, j), e.clone());
            }
        }
    }
    (out, diags)
}

//! The track's irregularities as inputs: the right-hand side of
//! (s²M + sC + K) x = (s²B2 + sB1 + B0) u, derived, not written.
//!
//! Each wheel/rail contact `k` has two inputs: the track's lateral alignment
//! under it (`BODY.alignment`, ft, to the left) and its cross-level
//! (`BODY.cross_level`, rad: the rails' roll about the track centre at the level
//! of the contact points, positive as the report's roll). They are the motion
//! of the rails, prescribed:
//!
//! * on rigid track the rails are the track itself: the contact's relative
//!   kinematics ([`crate::contact`]) take the rails' motion as these inputs,
//!   and `track.lateral` / `track.roll` in the motion of the body that carries
//!   the contact (the wheelset's roll follows the rails:
//!   `motion roll = a1/a*(x - rails.lateral) + rails.roll`) stand for them;
//! * on flexible track (`rails BODY`) the rails body moves on its bed, and the
//!   bed is what is irregular: every element between the rails body and
//!   `track` has its track end moving with the inputs (equivalently, the rails'
//!   unloaded position is irregular and the rails' coordinates are absolute).
//!
//! The inputs enter the derivation as coordinates numbered past the model's
//! own, so every term that a moving track would add to M, C or K lands in
//! those columns; moved to the right-hand side (negated) they are B2, B1, B0.
//! Test maps carry no input (a prescribed motion has no virtual
//! displacement), so the inputs add no rows.
//!
//! Delays: each contact has a `position` along the vehicle (ft, forward). The
//! track passes under the foremost contact first and under contact k a time
//! τ_k = (position_max − position_k)/V later, so in the frequency domain each
//! of its inputs is the track's irregularity times e^(−iωτ_k), exactly.
//!
//! Gauge (`BODY.gauge`, ft, the rails' spacing wider than nominal): on rigid
//! track each rail's contact point moves outward by half of it (the left rail
//! by +gauge/2, the right by −gauge/2), the rails' centre staying put. It is
//! derived like the others, and in these linear models, whose wheels are
//! mirror images, its effects on the wheelset cancel between the two wheels
//! (equal rolling-radius changes give equal longitudinal creep forces, which
//! make no yaw moment and do not twist the axle; the lateral creep and normal
//! forces change by equal and opposite amounts): its columns of B0, B1, B2 are
//! identically zero, and only outputs of one wheel (its lateral rail force)
//! feel it. On flexible track the rails body moves as one, so no gauge input
//! reaches it.
//!
//! Outputs ([`crate::outputs`]) are maps of the same extended coordinates.

use std::collections::BTreeMap;

use proc_macro2::{Literal, TokenStream};
use quote::quote;
use serde::{Deserialize, Serialize};

use crate::assembly::{Assembly, Sparse};
use crate::derive::Derived;
use crate::diag::Diagnostic;
use crate::expr::{Expr, Monomial, to_report_text};
use crate::lin::{Component, Lin, Motion6};
use crate::listing::{element_name, spell};
use crate::model::{Model, SPEED};
use crate::units::Dim;

/// The three inputs of every contact, in order: (name, unit).
pub const KINDS: [(&str, &str); 3] = [("alignment", "ft"), ("cross_level", "rad"), ("gauge", "ft")];

/// The number of inputs of `model`.
pub fn count(model: &Model) -> usize {
    KINDS.len() * model.contacts.len()
}

/// The extended coordinate of input `kind` (0 alignment, 1 cross-level, 2 gauge) of contact `k`.
pub fn coord(model: &Model, k: usize, kind: usize) -> usize {
    model.coords.len() + KINDS.len() * k + kind
}

/// The dimension of input `i` (ft or rad).
pub fn unit_dim(i: usize) -> Dim {
    if i % KINDS.len() != 1 {
        [0, 1, 0]
    } else {
        [0, 0, 0]
    }
}

/// The prescribed motion of the rails under contact `k` (origin at the track
/// centre, at the level of the contact points): lateral the alignment, roll
/// the cross-level.
pub fn rails_motion(model: &Model, k: usize) -> Motion6 {
    let mut m = Motion6::default();
    m[Component::Lateral] = Lin::coord(coord(model, k, 0));
    m[Component::Roll] = Lin::coord(coord(model, k, 1));
    m
}

/// The prescribed motion of the rail under wheel `side` (0 left, 1 right) of
/// contact `k`: the rails' motion and half the gauge's widening outward.
pub fn rail_motion(model: &Model, k: usize, side: usize) -> Motion6 {
    let mut m = rails_motion(model, k);
    let half = Expr::constant(crate::expr::Rational::new(
        if side == 0 { 1 } else { -1 },
        2,
    ));
    m[Component::Lateral] = &m[Component::Lateral] + &(&Lin::coord(coord(model, k, 2)) * &half);
    m
}

/// What `track.COMPONENT` stands for in the motion of body `b`: the
/// irregularity under the contact on `b`, or zero (the track as the reference
/// frame) for a body that carries no contact.
pub fn track_motion(model: &Model, b: usize, c: Component) -> Lin {
    match model.contacts.iter().position(|x| x.body == b) {
        Some(k) => rails_motion(model, k)[c].clone(),
        None => Lin::zero(),
    }
}

/// The motion of the `track` end of an element whose other end is on
/// `other`: the irregularity under the contact whose rails `other` is (the bed
/// of flexible track), else none (the reference frame).
pub fn track_end(model: &Model, other: Option<usize>) -> Option<Motion6> {
    let r = other?;
    let k = model.contacts.iter().position(|c| c.rails == Some(r))?;
    Some(rails_motion(model, k))
}

/// The derived right-hand side and outputs of one variant.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Response {
    /// B0, B1, B2 (by the power of s they go with): row a coordinate, column an input.
    pub b: [Sparse; 3],
    /// Each contact's position along the vehicle (ft, forward).
    pub positions: Vec<Expr>,
    /// Y0, Y1, Y2: output o = Σ_p s^p Y_p[o, ·] (q, u), columns the
    /// coordinates and then the inputs.
    pub y: [Sparse; 3],
    /// The nonlinear elements' channels, forces and law values ([`crate::nonlinear`]).
    pub nonlinear: crate::nonlinear::Nonlinear,
}

impl Response {
    /// Every expression, for the parameters they use.
    pub fn expressions(&self) -> impl Iterator<Item = &Expr> {
        self.b
            .iter()
            .chain(&self.y)
            .flat_map(|m| m.values())
            .chain(&self.positions)
            .chain(self.nonlinear.expressions())
    }
}

/// Moves the input columns (≥ n) of M, C and K out: the matrices keep the
/// model's own columns, and the rest is the right-hand side, negated (B2 from
/// M, B1 from C, B0 from K).
pub fn split(asm: Assembly, n: usize) -> (Assembly, [Sparse; 3]) {
    let mut rhs: [Sparse; 3] = Default::default();
    let mut out = Assembly::default();
    for (p, (src, dst)) in [
        (2, (asm.m, &mut out.m)),
        (1, (asm.c, &mut out.c)),
        (0, (asm.k, &mut out.k)),
    ] {
        for ((i, j), e) in src {
            if j < n {
                dst.insert((i, j), e);
            } else {
                rhs[p].insert((i, j - n), e.neg());
            }
        }
    }
    (out, rhs)
}

/// Applies the model's neglect rules to every element, dropping zeros.
pub fn neglect(m: &mut Sparse, rules: &[(&Monomial, &Monomial)]) {
    let old = std::mem::take(m);
    for (ij, mut e) in old {
        for (x, y) in rules {
            e = e.neglect(x, y);
        }
        if !e.is_zero() {
            m.insert(ij, e);
        }
    }
}

/// Checks each contact's position is a length (ft), or zero.
pub fn check_positions(model: &Model) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for c in &model.contacts {
        let bad = c
            .position
            .terms()
            .find(|(m, _)| crate::dims::monomial_dim(model, m) != Some([0, 1, 0]));
        if let Some((m, r)) = bad {
            let t = Expr::term(r, m.clone());
            out.push(
                Diagnostic::new(
                    c.span.clone(),
                    format!("found `{t}` in the contact's `position`, expected a length in ft (parameters of unit ft, or 0)"),
                )
                .in_context(&c.context),
            );
        }
    }
    out
}

/// Each input's name: `BODY.alignment`, `BODY.cross_level`.
pub fn names(model: &Model) -> Vec<String> {
    model
        .contacts
        .iter()
        .flat_map(|c| {
            KINDS
                .iter()
                .map(move |(k, _)| format!("{}.{k}", model.bodies[c.body].name))
        })
        .collect()
}

/// What the runtime needs to know of the inputs and outputs (the same for every variant).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ResponseInfo {
    /// (name, kind `alignment` or `cross_level`, unit, contact index).
    pub inputs: Vec<(String, String, String, usize)>,
    pub outputs: Vec<OutputInfo>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OutputInfo {
    pub name: String,
    pub doc: String,
    /// The output's unit (report units).
    pub unit: String,
    /// What it is: `acceleration lateral of car_body.front at (…)`.
    pub quantity: String,
    /// For a body point: 0, 1, 2 (displacement, velocity, acceleration) and
    /// the component (`lateral`…); none for the other quantities.
    pub point: Option<(usize, String)>,
}

pub fn describe(model: &Model) -> ResponseInfo {
    ResponseInfo {
        inputs: names(model)
            .into_iter()
            .enumerate()
            .map(|(i, n)| {
                let (kind, unit) = KINDS[i % KINDS.len()];
                (n, kind.to_string(), unit.to_string(), i / KINDS.len())
            })
            .collect(),
        outputs: model
            .outputs
            .iter()
            .map(|o| OutputInfo {
                name: o.name.clone(),
                doc: o.doc.clone(),
                unit: o.unit.clone(),
                quantity: o.text.clone(),
                point: o.point(),
            })
            .collect(),
    }
}

/// The listing's last section: the inputs, B0..B2, the outputs and Y0..Y2.
pub fn listing_section(model: &Model, d: &Derived) -> String {
    let r = &d.response;
    let spell = |s: &str| spell(model, s);
    let n = model.coords.len();
    let names = names(model);
    let mut out = String::new();
    out.push_str("\nTRACK INPUTS: (s^2 [M] + s [C] + [K]) {x} = (s^2 [B2] + s [B1] + [B0]) {u}; each contact sees the track (position_max - position)/V after the foremost\n\nInput  Name [unit]: position (ft, forward)\n");
    for (i, name) in names.iter().enumerate() {
        let pos = &r.positions[i / KINDS.len()];
        out.push_str(&format!(
            "{:>3}  {name} [{}]: {}\n",
            i + 1,
            KINDS[i % KINDS.len()].1,
            to_report_text(pos, &spell)
        ));
    }
    for (p, mat) in r.b.iter().enumerate() {
        out.push_str(&format!("\nELEMENTS OF INPUT MATRIX B{p}\n"));
        for ((i, j), e) in mat {
            out.push_str(&format!(
                "  {} = {}\n",
                element_name('B', *i, *j),
                to_report_text(e, &spell)
            ));
        }
    }
    if !model.outputs.is_empty() {
        out.push_str(&format!("\nOUTPUTS: {{y}} = ([Y0] + s [Y1] + s^2 [Y2]) {{x; u}}, columns 1-{n} the coordinates, then the inputs\n\nOutput  Name [unit]: quantity: description\n"));
        for (o, out_decl) in model.outputs.iter().enumerate() {
            out.push_str(&format!(
                "{:>3}  {} [{}]: {}: {}\n",
                o + 1,
                out_decl.name,
                out_decl.unit,
                out_decl.text,
                out_decl.doc
            ));
        }
        for (p, mat) in r.y.iter().enumerate() {
            out.push_str(&format!("\nELEMENTS OF OUTPUT MATRIX Y{p}\n"));
            for ((i, j), e) in mat {
                out.push_str(&format!(
                    "  {} = {}\n",
                    element_name('Y', *i, *j),
                    to_report_text(e, &spell)
                ));
            }
        }
    }
    out
}

/// The letters of the response kernel's parts: B0, B1, B2, Y0, Y1, Y2,
/// positions, then the nonlinear elements' G0, G1 (channel × (n + m)), T
/// (coordinate × force) and law values ([`crate::nonlinear`]).
pub const LETTERS: [char; 11] = ['F', 'G', 'H', 'P', 'Q', 'R', 'L', 'S', 'U', 'T', 'W'];

/// Where the response's values go: parts (letter, power of V, count) of
/// entries, each with its place (B_p[i, j] at i·m + j for m inputs, Y_p[o, j]
/// at o·(n + m) + j, a position at its contact) and the distinct value it
/// takes (`value` k ≥ 1: `distinct[k − 1]`; −k: its negative), so that a
/// value that stands in many places (every wheelset's) is computed once.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Layout {
    pub parts: Vec<(char, i32, usize)>,
    pub index: Vec<u32>,
    pub value: Vec<i32>,
    pub distinct: Vec<Expr>,
}

/// The layout of the response `r` of `model`.
pub fn layout(model: &Model, r: &Response) -> Layout {
    let (n, m) = (model.coords.len(), count(model));
    let mut grouped: BTreeMap<(usize, i32), Vec<(usize, Expr)>> = BTreeMap::new();
    let nl = &r.nonlinear;
    let mats =
        r.b.iter()
            .map(|x| (x, m))
            .chain(r.y.iter().map(|x| (x, n + m)))
            .enumerate()
            .chain(
                nl.g.iter()
                    .map(|x| (x, n + m))
                    .enumerate()
                    .map(|(k, x)| (7 + k, x)),
            )
            .chain(std::iter::once((9, (&nl.t, nl.forces))));
    for (li, (mat, width)) in mats {
        for ((i, j), e) in mat {
            for (p, part) in e.split_by_power(SPEED) {
                grouped
                    .entry((li, p))
                    .or_default()
                    .push((i * width + j, part));
            }
        }
    }
    for (k, e) in r.positions.iter().enumerate() {
        if !e.is_zero() {
            grouped.entry((6, 0)).or_default().push((k, e.clone()));
        }
    }
    for (k, e) in nl.values.iter().enumerate() {
        for (p, part) in e.split_by_power(SPEED) {
            grouped.entry((10, p)).or_default().push((k, part));
        }
    }
    let mut out = Layout::default();
    let mut known: BTreeMap<String, i32> = BTreeMap::new();
    for ((li, p), entries) in grouped {
        out.parts.push((LETTERS[li], p, entries.len()));
        for (idx, e) in entries {
            out.index.push(idx as u32);
            // One of ±e stands for both: the one whose first term is positive.
            let neg = e.terms().next().is_some_and(|(_, c)| c.is_negative());
            let rep = if neg { e.neg() } else { e };
            let key = format!("{rep}");
            let k = *known.entry(key).or_insert_with(|| {
                out.distinct.push(rep);
                out.distinct.len() as i32
            });
            out.value.push(if neg { -k } else { k });
        }
    }
    out
}

/// The response kernel of a derived model (`RESPONSE_PARTS`, `RESPONSE_INDEX`,
/// `RESPONSE_VALUE` and `response`, which writes the distinct values), or a
/// `pub use` of the module whose response it shares.
pub fn kernel_tokens(
    model: &Model,
    d: &Derived,
    shared: Option<TokenStream>,
    expr_tokens: &dyn Fn(&Expr) -> TokenStream,
) -> TokenStream {
    if let Some(path) = shared {
        return quote! {
            pub use #path::{RESPONSE_INDEX, RESPONSE_PARTS, RESPONSE_VALUE, response};
        };
    }
    let l = layout(model, &d.response);
    let list: Vec<TokenStream> = l
        .parts
        .iter()
        .map(|(c, p, k)| quote!((#c, #p, #k)))
        .collect();
    let index = l.index.iter().map(|i| Literal::u32_unsuffixed(*i));
    let value = l.value.iter().map(|v| Literal::i32_unsuffixed(*v));
    let assign: Vec<TokenStream> = l
        .distinct
        .iter()
        .enumerate()
        .map(|(k, e)| {
            let v = expr_tokens(e);
            quote!(x[#k] = #v;)
        })
        .collect();
    let (count, distinct) = (l.index.len(), l.distinct.len());
    quote! {
        /// The track inputs' matrices B0, B1, B2 ('F', 'G', 'H'), the outputs'
        /// Y0, Y1, Y2 ('P', 'Q', 'R') and the contacts' positions ('L'), by
        /// powers of V: (letter, power, number of entries).
        pub const RESPONSE_PARTS: &[(char, i32, usize)] = &[#(#list),*];

        /// Where each entry goes (`modelgen::inputs::Layout`).
        pub const RESPONSE_INDEX: [u32; #count] = [#(#index),*];

        /// Each entry's value: k ≥ 1 the k-th that `response` writes, −k its negative.
        pub const RESPONSE_VALUE: [i32; #count] = [#(#value),*];

        /// The distinct values of the response.
        #[allow(unused_variables)]
        pub fn response(p: &Params, x: &mut [f64]) {
            assert_eq!(x.len(), #distinct, "response: wrong number of values");
            #(#assign)*
        }
    }
}

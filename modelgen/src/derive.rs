//! The generic derivation: a resolved model to sparse symbolic M, C and K.
//!
//! Rows are formed by virtual work. Each body has, per motion component c, a
//! kinematic map J_c (its displacement as a linear combination of the
//! coordinates) and a test map T_c (the weights with which the body's equation
//! for c enters each row). T_c = J_c gives Lagrange's equations in the model's
//! coordinates; a model may declare other weights (`equation …`) to form the rows
//! as the report does (a torsion row that is the difference of two wheel
//! equations, a lateral row into which the roll equation was eliminated through
//! the normal forces). Every contribution is then `T ⊗ (coefficient · J)`:
//!
//! * inertia: mass and moments of inertia of each body about its origin;
//! * gyroscopics of a body spinning at its `spin_rate` Ω about its lateral axis:
//!   yaw equation + I Ω ω_roll, roll equation − I Ω ω_yaw;
//! * spring/damper elements along a direction between points of two bodies (or a
//!   body and the track), with a count and left/right pairing;
//! * wheel/rail contact on a wheelset (see [`crate::contact`]).
//!
//! A body's motion may name another body's (`frame.roll`): the maps are
//! computed per (body, component) on demand, so only a true cycle is an error.
//! Every contribution's dimension is checked against its element's (see
//! [`crate::dims`]). Finally the model's `neglect` rules drop terms the report
//! treats as small.

use std::collections::BTreeSet;

use crate::assembly::{Assembly, Matrix, Sparse};
use crate::diag::{Diagnostic, Span};
use crate::expr::{Expr, Rational};
use crate::lin::{Component, Lin, Motion6};
use crate::model::{Attach, Model};

/// The derived equations of one model variant.
#[derive(Clone, Debug)]
pub struct Derived {
    /// `model` or `model/variant`.
    pub name: String,
    pub variant: Option<String>,
    /// Options that were on.
    pub options_on: Vec<String>,
    pub m: Sparse,
    pub c: Sparse,
    pub k: Sparse,
    /// Parameters that occur in M, C or K, in declaration order (indices into model.params).
    pub used_params: Vec<usize>,
    /// The neglect rules applied, as (small, against, why).
    pub neglects: Vec<(Expr, Expr, String)>,
    /// Each body with mass and how it moves: what mode-shape pictures draw (a wheel,
    /// with spin inertia only, moves with its wheelset).
    pub bodies: Vec<BodyMotion>,
    /// Warnings about this variant (elements that contribute nothing, bodies
    /// that do nothing).
    pub warnings: Vec<Diagnostic>,
    /// The static equilibrium (the model as declared only; none without
    /// `gravity` or contact).
    pub statics: Option<crate::statics::Statics>,
    /// The track inputs' matrices and the outputs ([`crate::inputs`]).
    pub response: crate::inputs::Response,
}

/// A body's displacement at its origin, per component, linear in the
/// coordinates: its kinematic map J, parent motion included.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyMotion {
    pub name: String,
    pub j: Motion6,
}

/// Whether a statement guarded by `option` is on (`!name`: `if not name`).
pub fn on(option: &Option<String>, options_on: &BTreeSet<String>) -> bool {
    option.as_ref().is_none_or(|o| match o.strip_prefix('!') {
        Some(name) => !options_on.contains(name),
        None => options_on.contains(o),
    })
}

#[derive(Clone, Copy, PartialEq)]
enum State {
    Todo,
    Busy,
    Done,
}

/// Each body's kinematic and test maps, computed per (body, component) on demand.
pub struct Kinematics<'m> {
    model: &'m Model,
    options_on: &'m BTreeSet<String>,
    j: Vec<Motion6>,
    t: Vec<Motion6>,
    j_state: Vec<[State; 6]>,
    t_state: Vec<[State; 6]>,
    offset: Vec<Option<[Expr; 3]>>,
    offset_busy: Vec<bool>,
    /// How deep the maps being computed refer to each other (bounded: a file
    /// cannot drive the recursion past MAX_CHAIN).
    depth: usize,
    pub diags: Vec<Diagnostic>,
}

/// The longest chain of bodies whose motions refer to one another (parents,
/// motion references) that the derivation follows.
pub const MAX_CHAIN: usize = 256;

impl<'m> Kinematics<'m> {
    pub fn model(&self) -> &'m Model {
        self.model
    }

    pub fn new(model: &'m Model, options_on: &'m BTreeSet<String>) -> Kinematics<'m> {
        let n = model.bodies.len();
        Kinematics {
            model,
            options_on,
            j: vec![Motion6::default(); n],
            t: vec![Motion6::default(); n],
            j_state: vec![[State::Todo; 6]; n],
            t_state: vec![[State::Todo; 6]; n],
            offset: vec![None; n],
            offset_busy: vec![false; n],
            depth: 0,
            diags: Vec::new(),
        }
    }

    fn cycle(&mut self, b: usize, c: Component, what: &str) {
        let body = &self.model.bodies[b];
        self.diags.push(
            Diagnostic::new(
                body.span.clone(),
                format!("found the {what} of body `{}` ({c}) defined through itself, expected motions that do not refer back to their own body", body.name),
            )
            .in_context(&body.context),
        );
    }

    /// The body's own motion of component `c` (not its parent's), with the
    /// motions it names resolved.
    fn own_motion(&mut self, b: usize, c: Component) -> Lin {
        let model = self.model;
        let mut out = Lin::zero();
        for g in model.bodies[b]
            .motion
            .iter()
            .filter(|g| on(&g.option, self.options_on) && g.item.0 == c)
        {
            let l = g.item.1.substitute(&mut |b2, c2| Some(self.jc(b2, c2)));
            out = &out + &l;
        }
        out.substitute_track(&|c| crate::inputs::track_motion(model, b, c))
    }

    /// Enters one level of maps referring to maps; false past MAX_CHAIN (reported).
    fn deeper(&mut self, b: usize) -> bool {
        if self.depth >= MAX_CHAIN {
            let body = &self.model.bodies[b];
            self.diags.push(
                Diagnostic::new(
                    body.span.clone(),
                    format!("found body `{}` at the end of a chain of more than {MAX_CHAIN} bodies moving with one another, expected a shorter chain", body.name),
                )
                .in_context(&body.context),
            );
            return false;
        }
        self.depth += 1;
        true
    }

    /// J of body `b`, component `c`.
    pub fn jc(&mut self, b: usize, c: Component) -> Lin {
        match self.j_state[b][c.index()] {
            State::Done => return self.j[b][c].clone(),
            State::Busy => {
                self.cycle(b, c, "motion");
                return Lin::zero();
            }
            State::Todo => {}
        }
        self.j_state[b][c.index()] = State::Busy;
        let mut out = Lin::zero();
        if self.deeper(b) {
            out = self.transported(b, c, true);
            out = &out + &self.own_motion(b, c);
            self.depth -= 1;
        }
        if let Some(tr) = crate::expr::take_trouble() {
            let body = &self.model.bodies[b];
            self.diags.push(
                Diagnostic::new(
                    body.span.clone(),
                    format!("found the {c} motion of body `{}` with {}, expected one the generator can hold exactly", body.name, tr.describe()),
                )
                .in_context(&body.context),
            );
            out = Lin::zero();
        }
        self.j[b][c] = out.clone();
        self.j_state[b][c.index()] = State::Done;
        out
    }

    /// T of body `b`, component `c`.
    pub fn tc(&mut self, b: usize, c: Component) -> Lin {
        match self.t_state[b][c.index()] {
            State::Done => return self.t[b][c].clone(),
            State::Busy => {
                self.cycle(b, c, "equation weights");
                return Lin::zero();
            }
            State::Todo => {}
        }
        self.t_state[b][c.index()] = State::Busy;
        let mut out = Lin::zero();
        if self.deeper(b) {
            let model = self.model;
            out = self.transported(b, c, false);
            let equations: Vec<&Lin> = model.bodies[b]
                .equation
                .iter()
                .filter(|g| on(&g.option, self.options_on) && g.item.0 == c)
                .map(|g| &g.item.1)
                .collect();
            let own = if equations.is_empty() {
                self.own_motion(b, c)
            } else {
                let mut sum = Lin::zero();
                for l in equations {
                    let l = l.substitute(&mut |b2, c2| Some(self.jc(b2, c2)));
                    sum = &sum + &l;
                }
                sum
            };
            // A prescribed motion (the track's) has no virtual displacement.
            out = (&out + &own).below(model.coords.len());
            self.depth -= 1;
        }
        self.t[b][c] = out.clone();
        self.t_state[b][c.index()] = State::Done;
        out
    }

    /// The parent's map carried rigidly to this body's origin (zero for a root body).
    fn transported(&mut self, b: usize, c: Component, kinematic: bool) -> Lin {
        let Some((p, at)) = self.model.bodies[b].parent.clone() else {
            return Lin::zero();
        };
        let get = |s: &mut Self, comp: Component| {
            if kinematic {
                s.jc(p, comp)
            } else {
                s.tc(p, comp)
            }
        };
        let own = get(self, c);
        // Translations pick up θ × at from the parent's rotations.
        let i = match c {
            Component::Lateral => 0,
            Component::Vertical => 1,
            Component::Longitudinal => 2,
            _ => return own,
        };
        let (spin, yaw, roll) = (
            get(self, Component::Spin),
            get(self, Component::Yaw),
            get(self, Component::Roll),
        );
        let cross = match i {
            0 => &(&yaw * &at[2]) - &(&roll * &at[1]),
            1 => &(&roll * &at[0]) - &(&spin * &at[2]),
            _ => &(&spin * &at[1]) - &(&yaw * &at[0]),
        };
        &own + &cross
    }

    pub fn j(&mut self, b: usize) -> Motion6 {
        Motion6(Component::ALL.map(|c| self.jc(b, c)))
    }

    pub fn t(&mut self, b: usize) -> Motion6 {
        Motion6(Component::ALL.map(|c| self.tc(b, c)))
    }

    /// The body's origin from the origin of the root body it moves with: the
    /// lever arm of second-order (geometric) effects of rotation.
    pub fn root_offset(&mut self, b: usize) -> [Expr; 3] {
        if let Some(o) = &self.offset[b] {
            return o.clone();
        }
        let o = match self.model.bodies[b].parent.clone() {
            None => Default::default(),
            Some((p, at)) => {
                if self.offset_busy[b] {
                    let body = &self.model.bodies[b];
                    self.diags.push(
                        Diagnostic::new(
                            body.span.clone(),
                            format!("found body `{}` carried by itself (a cycle of `on`), expected a chain of parents that ends", body.name),
                        )
                        .in_context(&body.context),
                    );
                    return Default::default();
                }
                if !self.deeper(b) {
                    return Default::default();
                }
                self.offset_busy[b] = true;
                let po = self.root_offset(p);
                self.offset_busy[b] = false;
                self.depth -= 1;
                [po[0].add(&at[0]), po[1].add(&at[1]), po[2].add(&at[2])]
            }
        };
        self.offset[b] = Some(o.clone());
        o
    }
}

/// Adds `scale · T ⊗ J`, each contribution's dimension checked.
pub struct Builder<'m> {
    pub asm: Assembly,
    model: &'m Model,
    pub diags: Vec<Diagnostic>,
    /// (statement span, matrix) pairs already reported, one message each.
    reported: BTreeSet<(Span, char)>,
}

impl<'m> Builder<'m> {
    pub fn new(model: &'m Model) -> Builder<'m> {
        Builder {
            asm: Assembly::default(),
            model,
            diags: Vec::new(),
            reported: BTreeSet::new(),
        }
    }

    /// Adds `scale · T ⊗ J` to `which`; `span` and `context` name the statement
    /// the contribution comes from (for the dimensional check).
    pub fn add(
        &mut self,
        which: Matrix,
        scale: &Expr,
        t: &Lin,
        j: &Lin,
        span: &Span,
        context: &[String],
    ) {
        for (r, tr) in t.coords() {
            let ts = tr.mul(scale);
            for (c, jc) in j.coords() {
                let v = ts.mul(jc);
                if !self.reported.contains(&(span.clone(), which.letter())) {
                    let bad = crate::dims::first_mismatch(self.model, which.letter(), r, c, &v);
                    if let Some((term, got, want)) = bad {
                        self.reported.insert((span.clone(), which.letter()));
                        let got = got.unwrap_or_else(|| "a symbol that is not a parameter".into());
                        self.diags.push(
                            Diagnostic::new(
                                span.clone(),
                                format!(
                                    "found a term of dimension {got} (`{term}`) in {}[{}, {}], expected {want} (a unit slip in a parameter or a point?)",
                                    which.letter(),
                                    self.model.coords[r].name,
                                    self.model.coords[c].name
                                ),
                            )
                            .in_context(context),
                        );
                    }
                }
            }
        }
        self.asm.add_outer(which, scale, t, j);
        if let Some(tr) = crate::expr::take_trouble() {
            self.diags.push(
                Diagnostic::new(
                    span.clone(),
                    format!("found a contribution to {} whose exact value has {}, expected one the generator can hold exactly", which.letter(), tr.describe()),
                )
                .in_context(context),
            );
        }
    }
}

/// The kinematic and test maps of an element's end `a` (the other end on
/// `other`): the track end is the reference frame, or the irregular bed of a
/// flexible track's rails ([`crate::inputs::track_end`]).
pub fn attach_maps(
    kin: &mut Kinematics,
    a: &Attach,
    other: Option<usize>,
    mirror: bool,
) -> (Motion6, Motion6) {
    let mut p = a.at.clone();
    if mirror {
        p[0] = p[0].neg();
    }
    match a.body {
        None => match crate::inputs::track_end(kin.model(), other) {
            Some(m) => (m.at_point(&p), Motion6::default()),
            None => (Motion6::default(), Motion6::default()),
        },
        Some(b) => (kin.j(b).at_point(&p), kin.t(b).at_point(&p)),
    }
}

/// Geometric (gravitational) stiffness of a vertical force `fy` (fixed in
/// space, positive up) acting at point `p` of body `body`, which moves with the
/// chain of bodies it is `on`: link 0 the root, each link turning by its own
/// (relative) rotation θ_k about its origin. Yaw is about the vertical and taken
/// first (as the report's angles are), so it changes no height; the horizontal
/// rotations (spin, i.e. pitch, and roll) raise the point to second order by
/// y₂ = Σ_k ½ [θ_k×(θ_k×s_k)]_y + Σ_{k<m} [θ_k×(θ_m×s_m)]_y with s_k the point
/// from link k's origin; for horizontal θ, [a×(b×c)]_y = −c_y (a·b). So
/// U = −fy y₂ = Σ_{k,m} ½ fy s_{max(k,m),y} θ_k·θ_m and
/// K = Σ_{k,m} fy s_{max(k,m),y} θ_k ⊗ θ_m (test maps on the left). For a body
/// that turns only with its root this is fy r_y θ⊗θ, r from the root's origin:
/// the weight of a car body acting below its centroid, −m g h; for a body that
/// turns on a pivot of its own (a car body rocking on its bolster) each link's
/// rotation acts about its own origin.
#[allow(clippy::too_many_arguments)]
fn add_gravity(
    b: &mut Builder,
    kin: &mut Kinematics,
    body: usize,
    p: &[Expr; 3],
    fy: &Expr,
    span: &Span,
    context: &[String],
) {
    let model = kin.model();
    let mut chain = vec![body];
    while let Some((parent, _)) = &model.bodies[*chain.last().expect("non-empty")].parent {
        if chain.contains(parent) {
            break; // a cycle of `on`, reported by root_offset
        }
        chain.push(*parent);
    }
    chain.reverse();
    let point_y = kin.root_offset(body)[1].add(&p[1]);
    // Each link's relative horizontal rotation (test and kinematic) and the
    // point's height above its origin.
    let mut links = Vec::new();
    for (i, &k) in chain.iter().enumerate() {
        let parent = (i > 0).then(|| chain[i - 1]);
        let rel = |kin: &mut Kinematics, c: Component, test: bool| {
            let get =
                |kin: &mut Kinematics, x: usize| if test { kin.tc(x, c) } else { kin.jc(x, c) };
            let own = get(kin, k);
            match parent {
                Some(q) => &own - &get(kin, q),
                None => own,
            }
        };
        let horizontal = [Component::Spin, Component::Roll];
        let t: Vec<Lin> = horizontal.iter().map(|&c| rel(kin, c, true)).collect();
        let j: Vec<Lin> = horizontal.iter().map(|&c| rel(kin, c, false)).collect();
        let s_y = point_y.sub(&kin.root_offset(k)[1]);
        links.push((t, j, s_y));
    }
    for (ki, (tk, _, _)) in links.iter().enumerate() {
        for (mi, (_, jm, _)) in links.iter().enumerate() {
            let s_y = &links[ki.max(mi)].2;
            let coef = fy.mul(s_y);
            if coef.is_zero() {
                continue;
            }
            for (t, j) in tk.iter().zip(jm) {
                b.add(Matrix::K, &coef, t, j, span, context);
            }
        }
    }
}

/// The options on in `variant` (None: every option in its default state).
pub fn options_on(model: &Model, variant: Option<&str>) -> BTreeSet<String> {
    let mut on: BTreeSet<String> = model
        .options
        .iter()
        .filter(|o| o.1)
        .map(|o| o.0.clone())
        .collect();
    if let Some(v) = variant.and_then(|v| model.variants.iter().find(|x| x.name == v)) {
        for o in &v.options {
            if v.on {
                on.insert(o.clone());
            } else {
                on.remove(o);
            }
        }
    }
    on
}

/// Derives one variant (`variant` = None: every option in its default state).
pub fn derive(model: &Model, variant: Option<&str>) -> Result<Derived, Vec<Diagnostic>> {
    let options_on = options_on(model, variant);
    let mut kin = Kinematics::new(model, &options_on);
    let mut b = Builder::new(model);
    let mut warnings = Vec::new();

    for (bi, body) in model.bodies.iter().enumerate() {
        let (j, t) = (kin.j(bi), kin.t(bi));
        let ctx = &body.context;
        if let Some(m) = &body.mass {
            for c in Component::TRANSLATIONS {
                b.add(Matrix::M, &m.value, &t[c], &j[c], &m.span, ctx);
            }
        }
        for (slot, comp) in Component::ROTATIONS.into_iter().enumerate() {
            if let Some(i) = &body.inertia[slot] {
                b.add(Matrix::M, &i.value, &t[comp], &j[comp], &i.span, ctx);
            }
        }
        if let Some(w) = &body.weight {
            let origin = [Expr::zero(), Expr::zero(), Expr::zero()];
            add_gravity(&mut b, &mut kin, bi, &origin, &w.value.neg(), &w.span, ctx);
        }
        if let Some(omega) = &body.spin_rate {
            match &body.inertia[0] {
                Some(i_spin) => {
                    let h = i_spin.value.mul(&omega.value);
                    b.add(Matrix::C, &h, &t[Component::Yaw], &j[Component::Roll], &omega.span, ctx);
                    b.add(Matrix::C, &h.neg(), &t[Component::Roll], &j[Component::Yaw], &omega.span, ctx);
                }
                None => warnings.push(
                    Diagnostic::warning(
                        omega.span.clone(),
                        format!("found `spin_rate` on body `{}` without `inertia spin`, expected a spin inertia for it to act on (it adds nothing)", body.name),
                    )
                    .in_context(ctx),
                ),
            }
        }
        let moves = Component::ALL.iter().any(|c| !j[*c].is_zero());
        let has_inertia = body.mass.is_some()
            || body.inertia.iter().any(Option::is_some)
            || body.weight.is_some();
        if !moves && !has_inertia && variant.is_none() {
            warnings.push(
                Diagnostic::warning(
                    body.span.clone(),
                    format!("found body `{}` with no inertia that no coordinate moves, expected a body to move or to carry inertia (it adds nothing)", body.name),
                )
                .in_context(ctx),
            );
        }
    }

    let mut nl = crate::nonlinear::Builder::default();
    let switch = |o: &Option<String>| on(o, &options_on);
    for g in model.elements.iter().filter(|g| on(&g.option, &options_on)) {
        let e = &g.item.switched(&switch);
        let sides: &[bool] = if e.pair { &[false, true] } else { &[false] };
        for &mirror in sides {
            let (ja, ta) = attach_maps(&mut kin, &e.a, e.b.body, mirror);
            let (jb, tb) = attach_maps(&mut kin, &e.b, e.a.body, mirror);
            let d = e.direction;
            let (jr, tr) = (&ja[d] - &jb[d], &ta[d] - &tb[d]);
            let name = match (e.pair, mirror) {
                (false, _) => e.name.clone(),
                (true, false) => format!("{} (as written)", e.name),
                (true, true) => format!("{} (mirror)", e.name),
            };
            let unit = if Component::TRANSLATIONS.contains(&d) {
                "ft"
            } else {
                "rad"
            };
            match (&e.spring, &e.clearance) {
                (Some(k), Some(gap)) => {
                    nl.element(name.clone(), crate::nonlinear::Law::Clearance, unit);
                    nl.channel(&jr, &Lin::zero());
                    nl.force(&tr, 1);
                    nl.value(k.mul(&e.count));
                    nl.value(gap.clone());
                }
                (Some(k), None) => {
                    b.add(Matrix::K, &k.mul(&e.count), &tr, &jr, &e.span, &e.context)
                }
                _ => {}
            }
            if let Some(f) = &e.friction {
                let normal = f.of.as_ref().and_then(|(n, span)| {
                    let found = model
                        .elements
                        .iter()
                        .find(|x| &x.item.name == n && on(&x.option, &options_on))
                        .map(|x| x.item.switched(&switch));
                    if found.is_none() {
                        b.diags.push(Diagnostic::new(span.clone(), format!("found `of {n}` in the friction of element `{}`, expected an element (in this variant) whose force is the normal force", e.name)).in_context(&e.context));
                    }
                    found
                });
                let law = crate::nonlinear::Law::Friction {
                    damping: f.damping,
                    normal: normal.is_some(),
                };
                nl.element(name, law, unit);
                nl.channel(&Lin::zero(), &jr);
                if let Some(ne) = &normal {
                    let (na, _) = attach_maps(&mut kin, &ne.a, ne.b.body, false);
                    let (nb, _) = attach_maps(&mut kin, &ne.b, ne.a.body, false);
                    nl.channel(&(&na[ne.direction] - &nb[ne.direction]), &Lin::zero());
                }
                nl.force(&tr, 1);
                nl.value(f.level.mul(&e.count));
                nl.value(f.amplitude.clone());
                nl.value(f.frequency.clone());
                if let Some(ne) = &normal {
                    nl.value(ne.preload.clone().unwrap_or_default());
                    nl.value(ne.spring.clone().unwrap_or_default());
                }
            }
            if let Some(c) = &e.damper {
                b.add(Matrix::C, &c.mul(&e.count), &tr, &jr, &e.span, &e.context);
            }
            if let Some(p) = &e.preload {
                for (end, sign) in [(&e.a, 1), (&e.b, -1)] {
                    let Some(body) = end.body else { continue };
                    let fy = p.mul(&e.count).mul(&Expr::int(sign));
                    let mut at = end.at.clone();
                    if mirror {
                        at[0] = at[0].neg();
                    }
                    add_gravity(&mut b, &mut kin, body, &at, &fy, &e.span, &e.context);
                }
            }
        }
        let zero = |x: &Option<Expr>| x.as_ref().is_none_or(Expr::is_zero);
        if !e.support
            && variant.is_none()
            && zero(&e.spring)
            && zero(&e.damper)
            && zero(&e.preload)
            && e.friction.is_none()
        {
            warnings.push(
                Diagnostic::warning(
                    e.span.clone(),
                    format!("found element `{}` whose every coefficient is zero, expected a spring, damper or preload that acts (it adds nothing)", e.name),
                )
                .in_context(&e.context),
            );
        }
    }

    for (k, c) in model.contacts.iter().enumerate() {
        crate::contact::assemble(&c.switched(&switch), k, &mut kin, &mut b, &mut nl);
    }
    let on_here = |o: &Option<String>| on(o, &options_on);
    let (y, output_diags) = crate::outputs::derive(model, &mut kin, &on_here);
    b.diags.extend(output_diags);
    if variant.is_none() {
        b.diags.extend(crate::inputs::check_positions(model));
        b.diags.extend(crate::nonlinear::check_dims(model));
    }
    let statics = if variant.is_none() {
        crate::statics::derive(model, &mut kin, &|o| on(o, &options_on))
    } else {
        None
    };

    let mut diags = std::mem::take(&mut kin.diags);
    diags.append(&mut b.diags);
    let neglects: Vec<_> = model
        .neglects
        .iter()
        .filter(|g| on(&g.option, &options_on))
        .map(|g| &g.item)
        .collect();
    let bodies: Vec<BodyMotion> = model
        .bodies
        .iter()
        .enumerate()
        .filter(|(_, body)| body.mass.is_some())
        .map(|(i, body)| BodyMotion {
            name: body.name.clone(),
            // The bodies' motion in the coordinates (what pictures draw); the
            // track's part of it is the response's.
            j: Motion6(kin.j(i).0.map(|l| l.below(model.coords.len()))),
        })
        .collect();
    let mut out = Derived {
        name: match variant {
            Some(v) => format!("{}/{v}", model.name),
            None => model.name.clone(),
        },
        variant: variant.map(str::to_string),
        options_on: options_on.iter().cloned().collect(),
        m: Sparse::new(),
        c: Sparse::new(),
        k: Sparse::new(),
        used_params: Vec::new(),
        bodies,
        neglects: neglects
            .iter()
            .map(|n| {
                (
                    Expr::term(Rational::ONE, n.small.clone()),
                    Expr::term(Rational::ONE, n.against.clone()),
                    n.why.clone(),
                )
            })
            .collect(),
        warnings,
        statics,
        response: crate::inputs::Response {
            positions: model.contacts.iter().map(|c| c.position.clone()).collect(),
            y,
            nonlinear: nl.finish(),
            ..Default::default()
        },
    };
    let (asm, rhs) = crate::inputs::split(b.asm, model.coords.len());
    out.response.b = rhs;
    let rules: Vec<(&crate::expr::Monomial, &crate::expr::Monomial)> =
        neglects.iter().map(|n| (&n.small, &n.against)).collect();
    let nonlinear = &mut out.response.nonlinear;
    for m in out
        .response
        .b
        .iter_mut()
        .chain(out.response.y.iter_mut())
        .chain(nonlinear.g.iter_mut())
        .chain(std::iter::once(&mut nonlinear.t))
    {
        crate::inputs::neglect(m, &rules);
    }
    for (src, dst) in [
        (asm.m, &mut out.m),
        (asm.c, &mut out.c),
        (asm.k, &mut out.k),
    ] {
        for (ij, mut e) in src {
            for n in &neglects {
                e = e.neglect(&n.small, &n.against);
            }
            if !e.is_zero() {
                dst.insert(ij, e);
            }
        }
        let _ = crate::expr::take_trouble();
    }

    for (i, coord) in model.coords.iter().enumerate() {
        if !out.m.keys().any(|&(r, c)| r == i || c == i) {
            diags.push(Diagnostic::new(
                coord.span.clone(),
                format!("found coordinate `{}` with no inertia (no body with mass or inertia moves with it{}), expected every coordinate to carry inertia", coord.name, variant.map(|v| format!(" in variant `{v}`")).unwrap_or_default()),
            ));
        }
    }
    if model.coords.is_empty() {
        diags.push(Diagnostic::new(
            Span::file_start(&model.file),
            "found a model with no coordinates, expected at least one `coordinate NAME UNIT \"description\"`",
        ));
    }
    let mut used: BTreeSet<&str> = out
        .m
        .values()
        .chain(out.c.values())
        .chain(out.k.values())
        .flat_map(|e| e.symbols())
        .collect();
    // The bodies' motion is evaluated with the same parameters.
    used.extend(
        out.bodies
            .iter()
            .flat_map(|b| b.j.0.iter())
            .flat_map(|l| l.symbols()),
    );
    // So do the bodies' inertias, which the runtime checks stay positive.
    for b in &model.bodies {
        used.extend(
            b.mass
                .iter()
                .chain(b.inertia.iter().flatten())
                .flat_map(|x| x.value.symbols()),
        );
    }
    // So does the static equilibrium (weights, positions, loads).
    if let Some(st) = &out.statics {
        used.extend(st.expressions().flat_map(|e| e.symbols()));
    }
    // And the response to the track (input matrices, outputs, positions).
    used.extend(out.response.expressions().flat_map(|e| e.symbols()));
    // A check of a used parameter brings the parameters it is checked against.
    for ch in &model.checks {
        if used.contains(model.params[ch.param].name.as_str()) {
            used.extend(ch.expected.symbols());
        }
    }
    out.used_params = model
        .params
        .iter()
        .enumerate()
        .filter(|(_, p)| used.contains(p.name.as_str()))
        .map(|(i, _)| i)
        .collect();
    for set in model.sets.iter().filter(|s| !s.partial) {
        let missing: Vec<&str> = out
            .used_params
            .iter()
            .map(|&i| model.params[i].name.as_str())
            .filter(|p| !set.values.contains_key(*p))
            .collect();
        if !missing.is_empty() {
            diags.push(Diagnostic::new(set.span.clone(), format!("found set `{}` without {}, expected a value for every parameter the model uses", set.name, missing.join(", "))));
        }
    }
    if diags.is_empty() {
        Ok(out)
    } else {
        Err(diags)
    }
}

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
//! * wheel/rail contact on a wheelset (see [`contact`]).
//!
//! Finally the model's `neglect` rules drop terms the report treats as small.

use std::collections::{BTreeMap, BTreeSet};

use crate::diag::Diagnostic;
use crate::expr::Expr;
use crate::model::{Attach, Lin, Model, lin_add, lin_scale};

/// A sparse symbolic matrix: (row, column) → non-zero element.
pub type Sparse = BTreeMap<(usize, usize), Expr>;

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
}

/// A body's displacement at its origin, per component (lateral, vertical,
/// longitudinal, spin, yaw, roll), linear in the coordinates: its kinematic map J,
/// parent motion included.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyMotion {
    pub name: String,
    pub j: [Lin; 6],
}

/// Per-body maps, 6 components each: lateral, vertical, longitudinal, spin, yaw, roll.
struct Kin {
    j: Vec<[Lin; 6]>,
    t: Vec<[Lin; 6]>,
    /// Each body's origin from the origin of the root body it moves with: the
    /// lever arm of second-order (geometric) effects of rotation.
    root_offset: Vec<[Expr; 3]>,
}

fn empty6() -> [Lin; 6] {
    Default::default()
}

/// Moves a rigid motion to a point offset `p` (lateral, vertical, longitudinal):
/// translation += θ × p.
fn at_point(m: &[Lin; 6], p: &[Expr; 3]) -> [Lin; 6] {
    let mut out = m.clone();
    let (th_x, th_y, th_z) = (&m[3], &m[4], &m[5]);
    // (θ × p)_x = θ_y p_z − θ_z p_y, (θ × p)_y = θ_z p_x − θ_x p_z, (θ × p)_z = θ_x p_y − θ_y p_x
    let cross = [
        lin_add(&lin_scale(th_y, &p[2]), &lin_scale(th_z, &p[1].neg())),
        lin_add(&lin_scale(th_z, &p[0]), &lin_scale(th_x, &p[2].neg())),
        lin_add(&lin_scale(th_x, &p[1]), &lin_scale(th_y, &p[0].neg())),
    ];
    for i in 0..3 {
        out[i] = lin_add(&out[i], &cross[i]);
    }
    out
}

fn on(option: &Option<String>, options_on: &BTreeSet<String>) -> bool {
    option.as_ref().is_none_or(|o| options_on.contains(o))
}

fn kinematics(model: &Model, options_on: &BTreeSet<String>) -> Kin {
    let mut kin = Kin {
        j: Vec::new(),
        t: Vec::new(),
        root_offset: Vec::new(),
    };
    for b in &model.bodies {
        let offset = match &b.parent {
            Some((pi, at)) => {
                let po = &kin.root_offset[*pi];
                [po[0].add(&at[0]), po[1].add(&at[1]), po[2].add(&at[2])]
            }
            None => Default::default(),
        };
        kin.root_offset.push(offset);
        let (mut j, mut t) = match &b.parent {
            Some((pi, at)) => (at_point(&kin.j[*pi], at), at_point(&kin.t[*pi], at)),
            None => (empty6(), empty6()),
        };
        let mut own_j = empty6();
        for g in b.motion.iter().filter(|g| on(&g.option, options_on)) {
            own_j[g.item.0] = lin_add(&own_j[g.item.0], &g.item.1);
        }
        let mut own_t = own_j.clone();
        let mut overridden = [false; 6];
        for g in b.equation.iter().filter(|g| on(&g.option, options_on)) {
            let c = g.item.0;
            if !overridden[c] {
                own_t[c] = Lin::new();
                overridden[c] = true;
            }
            own_t[c] = lin_add(&own_t[c], &g.item.1);
        }
        for c in 0..6 {
            j[c] = lin_add(&j[c], &own_j[c]);
            t[c] = lin_add(&t[c], &own_t[c]);
        }
        kin.j.push(j);
        kin.t.push(t);
    }
    kin
}

/// Adds `scale · T ⊗ J` to a sparse matrix.
pub fn add_outer(mat: &mut Sparse, scale: &Expr, t: &Lin, j: &Lin) {
    for (r, tr) in t {
        let ts = tr.mul(scale);
        for (c, jc) in j {
            let v = ts.mul(jc);
            let e = mat.entry((*r, *c)).or_default();
            *e = e.add(&v);
        }
    }
}

/// The matrices being assembled, with the kinematics they are assembled from.
pub struct Assembly {
    pub m: Sparse,
    pub c: Sparse,
    pub k: Sparse,
}

fn attach_maps(kin: &Kin, a: &Attach, mirror: bool) -> ([Lin; 6], [Lin; 6]) {
    match a.body {
        None => (empty6(), empty6()),
        Some(b) => {
            let mut p = a.at.clone();
            if mirror {
                p[0] = p[0].neg();
            }
            (at_point(&kin.j[b], &p), at_point(&kin.t[b], &p))
        }
    }
}

/// Geometric stiffness of a vertical force `f` (fixed in space) acting at `r`
/// (from the root origin) on a body with rotation maps `t` (test) and `j`
/// (kinematic). Yaw is about the vertical and taken first (as the report's
/// angles are), so it changes no height; roll and spin (pitch) about the yawed
/// body axes raise the point by ½ θh×(θh×r) with θh their horizontal rotation:
/// U = -f·(½ θh×(θh×r)), K = -½[(f·θh)⊗(r·θh) + (r·θh)⊗(f·θh)] + (f·r) θh⊗θh.
fn add_geometric(k: &mut Sparse, f: &[Expr; 3], r: &[Expr; 3], t: &[Lin; 6], j: &[Lin; 6]) {
    let horizontal = |m: &[Lin; 6]| -> [Lin; 6] {
        let mut h = m.clone();
        h[4] = Lin::new();
        h
    };
    let (t, j) = (horizontal(t), horizontal(j));
    let dot = |v: &[Expr; 3], m: &[Lin; 6]| -> Lin {
        (0..3).fold(Lin::new(), |acc, c| {
            lin_add(&acc, &lin_scale(&m[3 + c], &v[c]))
        })
    };
    let half = Expr::constant(crate::expr::Rational::new(-1, 2));
    add_outer(k, &half, &dot(f, &t), &dot(r, &j));
    add_outer(k, &half, &dot(r, &t), &dot(f, &j));
    let fr = f[0].mul(&r[0]).add(&f[1].mul(&r[1])).add(&f[2].mul(&r[2]));
    for c in 3..6 {
        add_outer(k, &fr, &t[c], &j[c]);
    }
}

fn lin_sub(a: &Lin, b: &Lin) -> Lin {
    lin_add(a, &lin_scale(b, &Expr::int(-1)))
}

/// Derives one variant (`variant` = None: every option in its default state).
pub fn derive(model: &Model, variant: Option<&str>) -> Result<Derived, Vec<Diagnostic>> {
    let mut options_on: BTreeSet<String> = model
        .options
        .iter()
        .filter(|o| o.1)
        .map(|o| o.0.clone())
        .collect();
    if let Some(v) = variant.and_then(|v| model.variants.iter().find(|x| x.name == v)) {
        for o in &v.options {
            if v.on {
                options_on.insert(o.clone());
            } else {
                options_on.remove(o);
            }
        }
    }
    let kin = kinematics(model, &options_on);
    let mut asm = Assembly {
        m: Sparse::new(),
        c: Sparse::new(),
        k: Sparse::new(),
    };

    for (bi, b) in model.bodies.iter().enumerate() {
        let (j, t) = (&kin.j[bi], &kin.t[bi]);
        if let Some(m) = &b.mass {
            for c in 0..3 {
                add_outer(&mut asm.m, m, &t[c], &j[c]);
            }
        }
        for (slot, comp) in [(0usize, 3usize), (1, 4), (2, 5)] {
            if let Some(i) = &b.inertia[slot] {
                add_outer(&mut asm.m, i, &t[comp], &j[comp]);
            }
        }
        if let Some(w) = &b.weight {
            let f = [Expr::zero(), w.neg(), Expr::zero()];
            add_geometric(&mut asm.k, &f, &kin.root_offset[bi], t, j);
        }
        if let (Some(omega), Some(i_spin)) = (&b.spin_rate, &b.inertia[0]) {
            let h = i_spin.mul(omega);
            add_outer(&mut asm.c, &h, &t[4], &j[5]);
            add_outer(&mut asm.c, &h.neg(), &t[5], &j[4]);
        }
    }

    for g in model.elements.iter().filter(|g| on(&g.option, &options_on)) {
        let e = &g.item;
        let sides: &[bool] = if e.pair { &[false, true] } else { &[false] };
        for &mirror in sides {
            let (ja, ta) = attach_maps(&kin, &e.a, mirror);
            let (jb, tb) = attach_maps(&kin, &e.b, mirror);
            let d = e.direction;
            let (jr, tr) = (lin_sub(&ja[d], &jb[d]), lin_sub(&ta[d], &tb[d]));
            if let Some(k) = &e.spring {
                add_outer(&mut asm.k, &k.mul(&e.count), &tr, &jr);
            }
            if let Some(c) = &e.damper {
                add_outer(&mut asm.c, &c.mul(&e.count), &tr, &jr);
            }
            if let Some(p) = &e.preload {
                for (end, sign) in [(&e.a, 1), (&e.b, -1)] {
                    let Some(body) = end.body else { continue };
                    let mut f = [Expr::zero(), Expr::zero(), Expr::zero()];
                    f[d] = p.mul(&e.count).mul(&Expr::int(sign));
                    let mut at = end.at.clone();
                    if mirror {
                        at[0] = at[0].neg();
                    }
                    let o = &kin.root_offset[body];
                    let r = [o[0].add(&at[0]), o[1].add(&at[1]), o[2].add(&at[2])];
                    add_geometric(&mut asm.k, &f, &r, &kin.t[body], &kin.j[body]);
                }
            }
        }
    }

    for c in &model.contacts {
        crate::contact::assemble(c, &kin.j, &kin.t, &mut asm);
    }

    let neglects: Vec<_> = model
        .neglects
        .iter()
        .filter(|g| on(&g.option, &options_on))
        .map(|g| &g.item)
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
        bodies: model
            .bodies
            .iter()
            .zip(&kin.j)
            .filter(|(b, _)| b.mass.is_some())
            .map(|(b, j)| BodyMotion {
                name: b.name.clone(),
                j: j.clone(),
            })
            .collect(),
        neglects: neglects
            .iter()
            .map(|n| {
                (
                    Expr::term(crate::expr::Rational::ONE, n.small.clone()),
                    Expr::term(crate::expr::Rational::ONE, n.against.clone()),
                    n.why.clone(),
                )
            })
            .collect(),
    };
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
    }

    let mut diags = Vec::new();
    for (i, coord) in model.coords.iter().enumerate() {
        if !out.m.keys().any(|&(r, c)| r == i || c == i) {
            diags.push(Diagnostic::new(
                coord.span.clone(),
                format!("found coordinate `{}` with no inertia (no body with mass or inertia moves with it{}), expected every coordinate to carry inertia", coord.name, variant.map(|v| format!(" in variant `{v}`")).unwrap_or_default()),
            ));
        }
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
            .flat_map(|b| b.j.iter())
            .flat_map(|l| l.values())
            .flat_map(|e| e.symbols()),
    );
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

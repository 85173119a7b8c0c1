//! The model's static equilibrium: the vertical loads its weights put on each
//! wheelset, from the model itself, for any number of wheelsets.
//!
//! Each body with mass m weighs m·g (`gravity g` names g) at its origin. Bodies
//! joined by `on` form one rigid cluster; clusters carry each other through
//! their vertical elements (springs, preloaded springs, `support`s: one
//! unknown force each, pushing the first body up and the second down) and
//! moment `support`s (spin: pitch, roll), and the rails carry the wheelsets
//! (one unknown reaction under each wheel, at (±a, −r0, 0) from the wheelset's
//! origin). Each cluster gives three equations about its root body's origin:
//! vertical forces, the moment about the lateral axis (pitch: −z F) and about
//! the longitudinal axis (roll: x F). The equations are linear in the unknown
//! forces with coefficients in the parameters; the runtime solves them at the
//! parameters' values (least squares, minimum norm: a statically indeterminate
//! support, such as a sideframe on two journals of a truck with four, shares
//! its load as equally stiff supports would) and compares each wheelset's load
//! with its contact's `load`, and each preload with the force that element
//! carries.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::derive::Kinematics;
use crate::expr::Expr;
use crate::lin::Component;
use crate::model::Model;

/// The equations, as expressions (derived) and as what they mean.
#[derive(Clone, Debug)]
pub struct Statics {
    pub info: StaticsInfo,
    /// The non-zero coefficients A[row][col], in `info.a` order.
    pub a: Vec<Expr>,
    /// The right-hand side, one per row: A f = b.
    pub b: Vec<Expr>,
    /// Each contact's `load`, in `info.loads` order.
    pub loads: Vec<Expr>,
    /// Each preload, in `info.preloads` order.
    pub preloads: Vec<Expr>,
}

/// What the runtime needs to solve and report the equilibrium.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StaticsInfo {
    /// Each row: `vertical`, `pitch` or `roll` of a cluster, named by its root body.
    pub rows: Vec<String>,
    /// Each unknown force or moment, by element or wheel.
    pub unknowns: Vec<String>,
    /// The (row, column) of each non-zero coefficient.
    pub a: Vec<(usize, usize)>,
    /// (wheelset body, the two rail reactions under it).
    pub loads: Vec<(String, [usize; 2])>,
    /// (element, the unknown that is its force).
    pub preloads: Vec<(String, usize)>,
}

impl Statics {
    /// The expressions the kernel evaluates, in order: A's coefficients, b,
    /// the loads, the preloads.
    pub fn expressions(&self) -> impl Iterator<Item = &Expr> {
        self.a
            .iter()
            .chain(&self.b)
            .chain(&self.loads)
            .chain(&self.preloads)
    }
}

fn find(parent: &mut [usize], i: usize) -> usize {
    let mut r = i;
    while parent[r] != r {
        r = parent[r];
    }
    let mut j = i;
    while parent[j] != r {
        let next = parent[j];
        parent[j] = r;
        j = next;
    }
    r
}

/// The static equilibrium of `model` with the options of `kin`, or `None` when
/// the model names no gravity (`gravity g`) or has no wheel/rail contact.
pub fn derive(
    model: &Model,
    kin: &mut Kinematics,
    on: &dyn Fn(&Option<String>) -> bool,
) -> Option<Statics> {
    let g = Expr::symbol(&model.params[model.gravity?].name);
    if model.contacts.is_empty() {
        return None;
    }
    let nb = model.bodies.len();
    let mut parent: Vec<usize> = (0..nb).collect();
    for (i, b) in model.bodies.iter().enumerate() {
        if let Some((p, _)) = &b.parent {
            let (ri, rp) = (find(&mut parent, i), find(&mut parent, *p));
            parent[ri] = rp;
        }
    }
    // Clusters in body order, each named by its first body (a root).
    let mut cluster_of = vec![0usize; nb];
    let mut roots: BTreeMap<usize, usize> = BTreeMap::new();
    let mut names = Vec::new();
    for (i, slot) in cluster_of.iter_mut().enumerate() {
        let r = find(&mut parent, i);
        let next = roots.len();
        *slot = *roots.entry(r).or_insert_with(|| {
            names.push(model.bodies[i].name.clone());
            next
        });
    }
    let rows: Vec<String> = names
        .iter()
        .flat_map(|n| ["vertical", "pitch", "roll"].map(|k| format!("{k} of {n}")))
        .collect();
    let mut a: BTreeMap<(usize, usize), Expr> = BTreeMap::new();
    let mut b = vec![Expr::zero(); rows.len()];
    let mut unknowns = Vec::new();
    // A force F up at r (from the cluster's root): vertical F, pitch −z F, roll x F.
    let force = |a: &mut BTreeMap<(usize, usize), Expr>,
                 body: usize,
                 r: &[Expr; 3],
                 col: usize,
                 sign: i128| {
        let row = 3 * cluster_of[body];
        let s = Expr::int(sign);
        for (k, e) in [s.clone(), r[2].neg().mul(&s), r[0].mul(&s)]
            .into_iter()
            .enumerate()
        {
            let x = a.entry((row + k, col)).or_default();
            *x = x.add(&e);
        }
    };
    let at = |kin: &mut Kinematics, body: usize, p: &[Expr; 3]| -> [Expr; 3] {
        let o = kin.root_offset(body);
        [o[0].add(&p[0]), o[1].add(&p[1]), o[2].add(&p[2])]
    };
    // Weights, moved to the right-hand side: A f = −w.
    for (i, body) in model.bodies.iter().enumerate() {
        let Some(m) = &body.mass else { continue };
        let w = m.value.mul(&g);
        let r = at(kin, i, &Default::default());
        let row = 3 * cluster_of[i];
        b[row] = b[row].add(&w);
        b[row + 1] = b[row + 1].sub(&r[2].mul(&w));
        b[row + 2] = b[row + 2].add(&r[0].mul(&w));
    }
    let mut preloads = Vec::new();
    let mut preload_info = Vec::new();
    for el in model.elements.iter().filter(|e| on(&e.option)) {
        let e = &el.item.switched(on);
        let carries = match e.direction {
            Component::Vertical => e.support || e.spring.is_some() || e.preload.is_some(),
            Component::Spin | Component::Roll => e.support,
            _ => false,
        };
        if !carries {
            continue;
        }
        let sides: &[bool] = if e.pair { &[false, true] } else { &[false] };
        for &mirror in sides {
            let col = unknowns.len();
            unknowns.push(if e.pair {
                format!(
                    "{} ({})",
                    e.name,
                    if mirror { "mirror" } else { "as written" }
                )
            } else {
                e.name.clone()
            });
            for (end, sign) in [(&e.a, 1), (&e.b, -1)] {
                let Some(body) = end.body else { continue };
                if e.direction == Component::Vertical {
                    let mut p = end.at.clone();
                    if mirror {
                        p[0] = p[0].neg();
                    }
                    let r = at(kin, body, &p);
                    force(&mut a, body, &r, col, sign);
                } else {
                    let row =
                        3 * cluster_of[body] + if e.direction == Component::Spin { 1 } else { 2 };
                    let x = a.entry((row, col)).or_default();
                    *x = x.add(&Expr::int(sign));
                }
            }
            if let Some(p) = &e.preload {
                preloads.push(p.mul(&e.count));
                preload_info.push((unknowns[col].clone(), col));
            }
        }
    }
    let mut loads = Vec::new();
    let mut load_info = Vec::new();
    for c in &model.contacts {
        let mut cols = [0usize; 2];
        for (k, sigma) in [1i128, -1].into_iter().enumerate() {
            let col = unknowns.len();
            unknowns.push(format!(
                "rail under {} ({})",
                model.bodies[c.body].name,
                if sigma > 0 { "left" } else { "right" }
            ));
            let p = [c.gauge.mul(&Expr::int(sigma)), c.radius.neg(), Expr::zero()];
            let r = at(kin, c.body, &p);
            force(&mut a, c.body, &r, col, 1);
            // On flexible track the rails carry the wheel: the reaction pushes them down.
            if let Some(rails) = c.rails {
                let p = [c.gauge.mul(&Expr::int(sigma)), Expr::zero(), Expr::zero()];
                let r = at(kin, rails, &p);
                force(&mut a, rails, &r, col, -1);
            }
            cols[k] = col;
        }
        loads.push(c.load.clone());
        load_info.push((model.bodies[c.body].name.clone(), cols));
    }
    let a: Vec<((usize, usize), Expr)> = a.into_iter().filter(|(_, e)| !e.is_zero()).collect();
    Some(Statics {
        info: StaticsInfo {
            rows,
            unknowns,
            a: a.iter().map(|(k, _)| *k).collect(),
            loads: load_info,
            preloads: preload_info,
        },
        a: a.into_iter().map(|(_, e)| e).collect(),
        b,
        loads,
        preloads,
    })
}

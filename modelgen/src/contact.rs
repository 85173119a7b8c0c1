//! Wheel/rail contact on a wheelset: linear Kalker creep and the gravitational
//! stiffness, derived from the wheelset's kinematic and test maps.
//!
//! For each wheel, side σ = +1 (left) or −1 (right), the contact point lies at
//! (σa, −r0, 0) from the wheelset centre. With x, ψ, φ the wheelset's absolute
//! lateral, yaw and roll maps and β_σ the wheel's spin perturbation (Appendix A):
//!
//! * creepages (× V): lateral ξx V = ẋ + r0 φ̇ − V ψ (A.22);
//!   longitudinal ξz V = −σ a ψ̇ − r0 β̇_σ + V (1 − r_σ/r0) with r_σ = r0 + σ λ1 x;
//!   spin ξsp V = ψ̇ − σ Ω δ_σ with Ω = V/r0 and δ_σ = δ0 + σ Δ1 x/a, whose
//!   constant part σ Ω δ0 cancels between the wheels and is left out (A.47);
//! * Kalker's linear law per wheel: F_lat = −f11 ξx − f12 ξsp,
//!   M_spin = f12 ξx − f22 ξsp, F_long = −f33 ξz (A.18–A.21; the signs of the
//!   f12 coupling are the ones under which A.48 and A.49 follow);
//! * the forces act at the contact point: they enter the rows through the test
//!   displacement of that point (lateral x + r0 φ, longitudinal −σ a ψ − r0 β_σ)
//!   and the spin moment through the yaw test map;
//! * gravitational stiffness: each wheel carries W_APP/2 on a normal tilted by
//!   δ_σ + σ φ, whose lateral component adds −W_APP (Δ1 x/a + φ) (A.51–A.58).
//!
//! On flexible track (`rails BODY`, Wickens' model: the rails move laterally and
//! roll together) every creepage and the contact geometry use the wheel's motion
//! relative to the rail's contact point (at (σa, 0, 0) from the rails' origin, the
//! track centre at contact level), the forces act on the rails too, equal and
//! opposite, and the normal tilt is the wheelset's absolute roll (which includes
//! the rails'), so a rolled track pushes the wheelset down its slope.
//!
//! On rigid track the rails are the track itself, and their motion is the
//! track's irregularity under the contact (alignment laterally, cross-level in
//! roll, each rail half the gauge's widening outward: the inputs of
//! [`crate::inputs`]); it moves nothing in M, C and K but
//! the terms it makes are the input matrices.
//!
//! This is the only module that knows what a wheel is; it knows no truck.

use crate::assembly::Matrix;
use crate::derive::{Builder, Kinematics};
use crate::expr::{Expr, Rational};
use crate::lin::{Component, Lin, Motion6};
use crate::model::{Contact, SPEED};

/// One wheel's contact, σ = +1 (left) or −1 (right): its creepages as (rate
/// part, displacement part), both divided by V, the tilt of its normal, and
/// the test maps its forces act through.
pub struct Wheel {
    /// Lateral displacement of the wheel's contact point relative to the rail's.
    pub lateral: Lin,
    /// Lateral displacement of the wheelset's centre relative to the rails
    /// (what the contact geometry is a function of).
    pub centre: Lin,
    pub xi_lat: (Lin, Lin),
    pub xi_long: (Lin, Lin),
    pub xi_spin: (Lin, Lin),
    /// The normal's tilt, Δ1 x/a + φ (relative lateral x, absolute roll φ).
    pub tilt: Lin,
    pub t_lat: Lin,
    pub t_long: Lin,
    pub t_yaw: Lin,
}

/// The terms of wheel `side` (0 left, 1 right) of contact `k` (`c`).
pub fn wheel(c: &Contact, k: usize, kin: &mut Kinematics, side: usize) -> Wheel {
    let (a, r0) = (&c.gauge, &c.radius);
    let (lambda1, delta1) = (&c.conicity, &c.contact_angle_difference);
    let inv_v = Expr::int(1)
        .div(&Expr::symbol(SPEED))
        .expect("V is a symbol");
    let (j, t) = (kin.j(c.body), kin.t(c.body));
    let s = Expr::int(if side == 0 { 1 } else { -1 });
    let (jbeta, tbeta) = match c.wheels {
        Some((l, r)) => {
            let wb = if side == 0 { l } else { r };
            (kin.jc(wb, Component::Spin), kin.tc(wb, Component::Spin))
        }
        None => (Lin::zero(), Lin::zero()),
    };
    // The rail's contact point: on a rails body, or on the track, whose motion
    // is the irregularity (prescribed: no test map).
    let p = [s.mul(a), Expr::zero(), Expr::zero()];
    let (jr, tr) = match c.rails {
        Some(r) => (kin.j(r).at_point(&p), kin.t(r).at_point(&p)),
        None => (
            crate::inputs::rail_motion(kin.model(), k, side).at_point(&p),
            Motion6::default(),
        ),
    };
    let (lat, yaw, long) = (Component::Lateral, Component::Yaw, Component::Longitudinal);
    let jx = &j[lat] - &jr[lat];
    let jc_lat = &(&j[lat] + &(&j[Component::Roll] * r0)) - &jr[lat];
    let tc_lat = &(&t[lat] + &(&t[Component::Roll] * r0)) - &tr[lat];
    let (jpsi, tpsi) = (&j[yaw] - &jr[yaw], &t[yaw] - &tr[yaw]);
    let sa = s.mul(a).neg();
    let jc_long = &(&(&jpsi * &sa) - &(&jbeta * r0)) - &jr[long];
    let tc_long = &(&(&tpsi * &sa) - &(&tbeta * r0)) - &tr[long];
    let xi_long_disp = s.mul(lambda1).div(r0).map(|e| e.neg()).unwrap_or_default();
    let xi_spin_disp = delta1.div(&r0.mul(a)).map(|e| e.neg()).unwrap_or_default();
    Wheel {
        xi_lat: (&jc_lat * &inv_v, -&jpsi),
        xi_long: (&jc_long * &inv_v, &jx * &xi_long_disp),
        xi_spin: (&jpsi * &inv_v, &jx * &xi_spin_disp),
        tilt: &(&jx * &delta1.div(a).unwrap_or_default()) + &j[Component::Roll],
        centre: jx.clone(),
        lateral: jc_lat,
        t_lat: tc_lat,
        t_long: tc_long,
        t_yaw: tpsi,
    }
}

/// The lateral force of the rail on a wheel, −f11 ξx − f12 ξsp − (W_APP/2)·tilt,
/// as (coefficients of the rates, of the displacements).
pub fn lateral_force(c: &Contact, w: &Wheel) -> (Lin, Lin) {
    let [f11, f12, ..] = &c.creep;
    let half_w = c.load.mul(&Expr::constant(Rational::new(1, 2)));
    let rate = &(&w.xi_lat.0 * &f11.neg()) - &(&w.xi_spin.0 * f12);
    let disp = &(&(&w.xi_lat.1 * &f11.neg()) - &(&w.xi_spin.1 * f12)) - &(&w.tilt * &half_w);
    (rate, disp)
}

/// Adds contact `k` (`c`) to the matrices, and, with `saturation`, each
/// wheel's creepages and force maps to the nonlinear elements (the law's
/// linear part stays in the matrices: see [`crate::nonlinear`]).
pub fn assemble(
    c: &Contact,
    k: usize,
    kin: &mut Kinematics,
    b: &mut Builder,
    nl: &mut crate::nonlinear::Builder,
) {
    let [f11, f12, f22, f33] = &c.creep;
    let (span, ctx) = (&c.span, &c.context);
    let (a, r0) = (&c.gauge, &c.radius);
    let (lambda1, delta1) = (&c.conicity, &c.contact_angle_difference);
    for side in 0..2 {
        let w = wheel(c, k, kin, side);
        let s = Expr::int(if side == 0 { 1 } else { -1 });
        if let Some(mu) = &c.saturation {
            let body = &kin.model().bodies[c.body].name;
            let wheel_side = ["left", "right"][side];
            nl.element(
                format!("{body}.contact ({wheel_side})"),
                crate::nonlinear::Law::Contact,
                "1",
            );
            for xi in [&w.xi_lat, &w.xi_long, &w.xi_spin] {
                nl.channel(&xi.1, &xi.0);
            }
            nl.channel(&w.centre, &Lin::zero());
            // The rail's forces on the wheel: the equation reads … − tm·F = 0.
            for tm in [&w.t_lat, &w.t_long, &w.t_yaw] {
                nl.force(tm, -1);
            }
            for v in [f11, f12, f22, f33, mu] {
                nl.value(v.clone());
            }
            nl.value(c.load.mul(&Expr::constant(Rational::new(1, 2))));
            nl.value(s.clone());
            for v in [lambda1, delta1, a, r0] {
                nl.value(v.clone());
            }
        }
        // Row contribution of a force F = Σ coef·ξ acting through test map `tm`:
        // the equation reads … − tm·F = 0, so C += −coef tm ⊗ rate, K += −coef tm ⊗ disp.
        let mut apply = |tm: &Lin, coef: Expr, xi: &(Lin, Lin)| {
            b.add(Matrix::C, &coef.neg(), tm, &xi.0, span, ctx);
            b.add(Matrix::K, &coef.neg(), tm, &xi.1, span, ctx);
        };
        apply(&w.t_lat, f11.neg(), &w.xi_lat);
        apply(&w.t_lat, f12.neg(), &w.xi_spin);
        apply(&w.t_yaw, f12.clone(), &w.xi_lat);
        apply(&w.t_yaw, f22.neg(), &w.xi_spin);
        apply(&w.t_long, f33.neg(), &w.xi_long);

        // Gravitational stiffness: lateral force −(W/2)(Δ1/a x + φ) per wheel.
        let half_w = c.load.mul(&Expr::constant(Rational::new(1, 2)));
        b.add(Matrix::K, &half_w, &w.t_lat, &w.tilt, span, ctx);
    }
}

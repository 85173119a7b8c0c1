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

use crate::derive::{Assembly, add_outer};
use crate::expr::Expr;
use crate::model::{Contact, Lin, SPEED, lin_add, lin_scale};

fn field(c: &Contact, name: &str, i: usize) -> Expr {
    c.fields
        .get(name)
        .and_then(|v| v.get(i))
        .cloned()
        .unwrap_or_default()
}

pub fn assemble(c: &Contact, j: &[[Lin; 6]], t: &[[Lin; 6]], asm: &mut Assembly) {
    let (a, r0) = (field(c, "gauge", 0), field(c, "radius", 0));
    let (f11, f12, f22, f33) = (
        field(c, "creep", 0),
        field(c, "creep", 1),
        field(c, "creep", 2),
        field(c, "creep", 3),
    );
    let (lambda1, delta1, load) = (
        field(c, "conicity", 0),
        field(c, "contact_angle_difference", 0),
        field(c, "load", 0),
    );
    let v = Expr::symbol(SPEED);
    let inv_v = Expr::int(1).div(&v).expect("V is a symbol");
    let w = c.body;
    let (jx, jpsi, jphi) = (&j[w][0], &j[w][4], &j[w][5]);
    let (tx, tpsi, tphi) = (&t[w][0], &t[w][4], &t[w][5]);

    // Lateral displacement of the contact point (same for both wheels).
    let jc_lat = lin_add(jx, &lin_scale(jphi, &r0));
    let tc_lat = lin_add(tx, &lin_scale(tphi, &r0));

    for (side, sigma) in [(0usize, 1i128), (1, -1)] {
        let s = Expr::int(sigma);
        let (jbeta, tbeta) = match c.wheels {
            Some((l, r)) => {
                let wb = if side == 0 { l } else { r };
                (j[wb][3].clone(), t[wb][3].clone())
            }
            None => (Lin::new(), Lin::new()),
        };
        let jc_long = lin_add(
            &lin_scale(jpsi, &s.mul(&a).neg()),
            &lin_scale(&jbeta, &r0.neg()),
        );
        let tc_long = lin_add(
            &lin_scale(tpsi, &s.mul(&a).neg()),
            &lin_scale(&tbeta, &r0.neg()),
        );

        // Each creepage as (rate part, displacement part), both already divided by V.
        let xi_lat = (lin_scale(&jc_lat, &inv_v), lin_scale(jpsi, &Expr::int(-1)));
        let xi_long = (
            lin_scale(&jc_long, &inv_v),
            lin_scale(
                jx,
                &s.mul(&lambda1)
                    .div(&r0)
                    .map(|e| e.neg())
                    .unwrap_or_default(),
            ),
        );
        let xi_spin = (
            lin_scale(jpsi, &inv_v),
            lin_scale(
                jx,
                &delta1.div(&r0.mul(&a)).map(|e| e.neg()).unwrap_or_default(),
            ),
        );

        // Row contribution of a force F = Σ coef·ξ acting through test map `tm`:
        // the equation reads … − tm·F = 0, so C += −coef tm ⊗ rate, K += −coef tm ⊗ disp.
        let mut apply = |tm: &Lin, coef: Expr, xi: &(Lin, Lin)| {
            add_outer(&mut asm.c, &coef.neg(), tm, &xi.0);
            add_outer(&mut asm.k, &coef.neg(), tm, &xi.1);
        };
        apply(&tc_lat, f11.neg(), &xi_lat);
        apply(&tc_lat, f12.neg(), &xi_spin);
        apply(tpsi, f12.clone(), &xi_lat);
        apply(tpsi, f22.neg(), &xi_spin);
        apply(&tc_long, f33.neg(), &xi_long);

        // Gravitational stiffness: lateral force −(W/2)(Δ1/a x + φ) per wheel.
        let half_w = load.mul(&Expr::constant(crate::expr::Rational::new(1, 2)));
        let tilt = lin_add(&lin_scale(jx, &delta1.div(&a).unwrap_or_default()), jphi);
        add_outer(&mut asm.k, &half_w, &tc_lat, &tilt);
    }
}

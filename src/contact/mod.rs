//! Wheel/rail contact from profiles: contact geometry, the report's linear contact
//! parameters (λ1, δ0, Δ1, a1), equivalent conicity by EN 15302, Hertz ellipses and
//! Kalker's creep coefficients (f11, f12, f22, f33) in the report's convention.
//!
//! This module knows profiles and contact mechanics and no vehicle model: what it
//! computes reaches a model only as parameter values with their units (`params`).

pub mod cli;
pub mod conicity;
pub mod geometry;
pub mod hertz;
pub mod kalker;
pub mod params;
pub mod profile;
pub mod units;

use crate::Error;
use geometry::{Geometry, State};

/// The report's kinematic coefficients (Appendix A, Eq. A.47, with x the wheelset's
/// lateral displacement, positive to the left, and a half the distance between the
/// contact points): r_L,R = r0 ± λ1 x, δ_L,R = δ0 ± Δ1 x/a, φ = a1 x/a.
#[derive(Clone, Debug)]
pub struct Linear {
    pub lambda1: f64,
    pub delta0: f64,
    pub delta1: f64,
    pub a1: f64,
    /// Centred rolling radius (mm).
    pub r0_mm: f64,
    /// Half the lateral distance between the centred contact points (mm).
    pub a_mm: f64,
    /// How the coefficients were taken: the derivative at y = 0 or a describing
    /// function at an amplitude.
    pub method: String,
    pub centred: State,
}

/// Step of the finite differences at y = 0 (mm): a fourth-order central difference
/// over ±0.1 and ±0.2 mm, whose truncation error is (0.1 mm)⁴ times the fifth
/// derivative, below 1e-8 of λ1 for the profiles' curvatures.
pub const DIFF_STEP_MM: f64 = 0.1;

/// The coefficients as the derivatives at y = 0 (the report's MacLaurin series).
/// A contact point that jumps within ±0.2 mm of the centre has no derivative: then
/// it is an error that suggests a describing function at an amplitude.
pub fn linear(g: &Geometry) -> Result<Linear, Error> {
    let h = DIFF_STEP_MM;
    let c = g.state(0.0)?;
    let st: Vec<State> = [-2.0, -1.0, 1.0, 2.0]
        .iter()
        .map(|k| g.state(k * h))
        .collect::<Result<_, _>>()?;
    for s in &st {
        for (a, b) in [(&s.left, &c.left), (&s.right, &c.right)] {
            if (a.wheel_y_mm - b.wheel_y_mm).abs() > 1.0 {
                return Err(Error::new(format!(
                    "the contact point jumps within {:.1} mm of the centre (from {:.3} to {:.3} mm on the wheel): \
                     the coefficients have no derivative at y = 0; give --amplitude MM for describing functions",
                    2.0 * h,
                    b.wheel_y_mm,
                    a.wheel_y_mm
                )));
            }
        }
    }
    let d = |f: &dyn Fn(&State) -> f64| {
        (8.0 * (f(&st[2]) - f(&st[1])) - (f(&st[3]) - f(&st[0]))) / (12.0 * h)
    };
    let a_mm = 0.5 * (c.left.track_y_mm - c.right.track_y_mm);
    Ok(Linear {
        lambda1: d(&|s| s.left.radius_mm),
        delta0: 0.5 * (c.left.angle_rad + c.right.angle_rad),
        delta1: a_mm * d(&|s| s.left.angle_rad),
        a1: a_mm * d(&|s| s.roll_rad),
        r0_mm: 0.5 * (c.left.radius_mm + c.right.radius_mm),
        a_mm,
        method: "derivatives at y = 0 (4th-order central differences over ±0.1, ±0.2 mm)".into(),
        centred: c,
    })
}

/// The coefficients as describing functions at amplitude `amp` (mm): for
/// y = amp sin t, the first harmonics of r_L − r0, δ_L − δ0 and φ divided by amp
/// (times a for Δ1 and a1), as the report obtains its Heumann-wheel parameters
/// (Chapter 2 and p. 175: sinusoidal describing functions).
pub fn describing(g: &Geometry, amp: f64) -> Result<Linear, Error> {
    if !(amp.is_finite() && amp > 0.0) {
        return Err(Error::new(format!("--amplitude {amp} mm must be positive")));
    }
    let c = g.state(0.0)?;
    let n = 128;
    let mut sums = [0.0f64; 3];
    let r0 = 0.5 * (c.left.radius_mm + c.right.radius_mm);
    let d0 = 0.5 * (c.left.angle_rad + c.right.angle_rad);
    for k in 0..n {
        let t = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
        let s = g.state(amp * t.sin())?;
        sums[0] += (s.left.radius_mm - r0) * t.sin();
        sums[1] += (s.left.angle_rad - d0) * t.sin();
        sums[2] += s.roll_rad * t.sin();
    }
    // (1/(π amp)) ∫ f(amp sin t) sin t dt by the periodic trapezoid rule.
    let df = |x: f64| x * 2.0 / (n as f64 * amp);
    let a_mm = 0.5 * (c.left.track_y_mm - c.right.track_y_mm);
    Ok(Linear {
        lambda1: df(sums[0]),
        delta0: d0,
        delta1: a_mm * df(sums[1]),
        a1: a_mm * df(sums[2]),
        r0_mm: r0,
        a_mm,
        method: format!("describing functions at amplitude {amp} mm (first harmonics, 128 points)"),
        centred: c,
    })
}

/// Material of wheel and rail (one steel).
#[derive(Clone, Copy, Debug)]
pub struct Material {
    /// Young's modulus (lb/in², psi).
    pub modulus_psi: f64,
    pub poisson: f64,
}

/// 30e6 psi (206.8 GPa) and ν = 0.25: steel, with Poisson's ratio at a column of
/// Kalker's table (no interpolation in ν).
pub const DEFAULT_MATERIAL: Material = Material {
    modulus_psi: 30.0e6,
    poisson: 0.25,
};

pub const LB_TO_N: f64 = 4.448_221_615_260_5;
pub const PSI_TO_MPA: f64 = 0.006_894_757_293_168;
pub const FT_TO_MM: f64 = 304.8;

/// Creep coefficients at the centred contact.
#[derive(Clone, Debug)]
pub struct Creep {
    /// Normal load on one wheel (lb): half the axle load over cos δ0.
    pub normal_lb: f64,
    /// Relative curvatures (1/mm): A along the rolling direction, B lateral.
    pub a_curv: f64,
    pub b_curv: f64,
    pub ellipse: hertz::Ellipse,
    /// C11, C22, C23, C33.
    pub kalker: [f64; 4],
    /// f11 (lb), f12 (lb·ft), f22 (lb·ft²), f33 (lb), per wheel.
    pub f: [f64; 4],
}

/// The Hertz ellipse and Kalker coefficients of the centred left contact under an
/// axle load `axle_lb` (lb).
pub fn creep(lin: &Linear, axle_lb: f64, m: Material) -> Result<Creep, Error> {
    if !(axle_lb.is_finite() && axle_lb > 0.0) {
        return Err(Error::new(format!("--load {axle_lb} lb must be positive")));
    }
    if !(m.modulus_psi.is_finite() && m.modulus_psi > 0.0) {
        return Err(Error::new(format!(
            "--modulus {} psi must be positive",
            m.modulus_psi
        )));
    }
    let c = &lin.centred.left;
    if !c.rail_curvature.is_finite() {
        return Err(Error::new(
            "a knife-edge rail has no Hertz contact: creep coefficients need a rail with a crown radius",
        ));
    }
    let normal_lb = 0.5 * axle_lb / c.angle_rad.cos();
    let a_curv = 0.5 * c.angle_rad.cos() / c.radius_mm;
    let b_curv = 0.5 * (c.wheel_curvature + c.rail_curvature);
    let e_mpa = m.modulus_psi * PSI_TO_MPA;
    let e_star = e_mpa / (2.0 * (1.0 - m.poisson * m.poisson));
    let el = hertz::ellipse(a_curv, b_curv, normal_lb * LB_TO_N, e_star)?;
    let k = kalker::coefficients(el.a_mm, el.b_mm, m.poisson)?;
    let g_psf = m.modulus_psi / (2.0 * (1.0 + m.poisson)) * 144.0;
    let f = kalker::report_coefficients(el.a_mm / FT_TO_MM, el.b_mm / FT_TO_MM, g_psf, k);
    Ok(Creep {
        normal_lb,
        a_curv,
        b_curv,
        ellipse: el,
        kalker: k,
        f,
    })
}

/// What a set of creep coefficients says of the contact that made them, by Kalker's
/// table and Hertz read backwards: the axis ratio from f12²/(f11 f22) =
/// C23²/(C22 C33) (no modulus needed), c² = ab from f22/f11 = c² C33/C22, then the
/// modulus-and-scale factor G k from f11 = k G c² C22 (k = 1 for full Kalker), and
/// the relative curvatures A, B that give that ellipse under the load.
#[derive(Clone, Debug)]
pub struct Inverse {
    /// a/b of the ellipse (a along the rolling direction).
    pub a_over_b: f64,
    pub a_mm: f64,
    pub b_mm: f64,
    /// f33/f11 predicted from the ratio found (C11/C22), against the set's.
    pub f33_over_f11_predicted: f64,
    pub f33_over_f11_given: f64,
    /// k G (lb/ft²) from f11 and the ellipse; the ratio to the material's G.
    pub kg_psf: f64,
    pub fraction_of_kalker: f64,
    /// A and B (1/mm) of that ellipse under the load.
    pub a_curv: f64,
    pub b_curv: f64,
    /// The wheel radius A implies (mm, for a contact angle δ0 and a straight rail:
    /// r = cos δ0 / (2A)), and the lateral radius 1/(2B) (mm: the rail's crown
    /// radius if the tread is straight).
    pub wheel_radius_mm: f64,
    pub lateral_radius_mm: f64,
}

pub fn invert(f: [f64; 4], axle_lb: f64, delta0: f64, m: Material) -> Result<Inverse, Error> {
    let [f11, f12, f22, f33] = f;
    if f.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
        return Err(Error::new(
            "the creep coefficients must be positive to be read back",
        ));
    }
    let target = f12 * f12 / (f11 * f22);
    // Scan a/b over the table (0.1 … 10) for C23²/(C22 C33) = target.
    let q = |g: f64| -> Result<f64, Error> {
        let (a, b) = if g <= 1.0 { (g, 1.0) } else { (1.0, 1.0 / g) };
        let c = kalker::coefficients(a, b, m.poisson)?;
        Ok(c[2] * c[2] / (c[1] * c[3]))
    };
    let gs: Vec<f64> = (0..=200)
        .map(|i| 10f64.powf(-1.0 + 2.0 * i as f64 / 200.0))
        .collect();
    let mut root = None;
    for w in gs.windows(2) {
        let (qa, qb) = (q(w[0])? - target, q(w[1])? - target);
        if qa == 0.0 {
            root = Some(w[0]);
            break;
        }
        if qa * qb < 0.0 {
            let (mut lo, mut hi, mut flo) = (w[0], w[1], qa);
            for _ in 0..100 {
                let mid = 0.5 * (lo + hi);
                let fm = q(mid)? - target;
                if fm * flo <= 0.0 {
                    hi = mid;
                } else {
                    lo = mid;
                    flo = fm;
                }
            }
            root = Some(0.5 * (lo + hi));
            break;
        }
    }
    let g = root.ok_or_else(|| {
        Error::new(format!(
            "no axis ratio in Kalker's table gives f12²/(f11 f22) = {target:.4}"
        ))
    })?;
    let (ga, gb) = if g <= 1.0 { (g, 1.0) } else { (1.0, 1.0 / g) };
    let c = kalker::coefficients(ga, gb, m.poisson)?;
    let c2_ft2 = f22 / f11 * c[1] / c[3];
    let ab_mm2 = c2_ft2 * FT_TO_MM * FT_TO_MM;
    let a_mm = (ab_mm2 * g).sqrt();
    let b_mm = (ab_mm2 / g).sqrt();
    let kg = f11 / (c2_ft2 * c[1]);
    let g_psf = m.modulus_psi / (2.0 * (1.0 + m.poisson)) * 144.0;
    // Hertz backwards: e from the axes; then A_min from L³, A_max from the ratio.
    let (long, short) = (a_mm.max(b_mm), a_mm.min(b_mm));
    let e = (1.0 - (short / long).powi(2)).max(0.0).sqrt();
    let (kk, _, kme) = hertz::elliptic(e);
    let n = 0.5 * axle_lb / delta0.cos() * LB_TO_N;
    let e_star = m.modulus_psi * PSI_TO_MPA / (2.0 * (1.0 - m.poisson * m.poisson));
    let amin = 3.0 * n * kme / (2.0 * std::f64::consts::PI * e_star * long.powi(3));
    let ratio = if e < 1e-9 {
        1.0
    } else {
        (kk - kme) / ((1.0 - e * e) * kme)
    };
    let amax = amin * ratio;
    let (a_curv, b_curv) = if a_mm >= b_mm {
        (amin, amax)
    } else {
        (amax, amin)
    };
    Ok(Inverse {
        a_over_b: g,
        a_mm,
        b_mm,
        f33_over_f11_predicted: c[0] / c[1],
        f33_over_f11_given: f33 / f11,
        kg_psf: kg,
        fraction_of_kalker: kg / g_psf,
        a_curv,
        b_curv,
        wheel_radius_mm: delta0.cos() / (2.0 * a_curv),
        lateral_radius_mm: 1.0 / (2.0 * b_curv),
    })
}

/// The contact geometry table of a wheel and rail profile pair, every
/// `step_mm` over ±`range_mm`, for a simulation's profile contact
/// ([`crate::nonlinear::ContactTable`]).
pub fn table(
    g: &geometry::Geometry,
    range_mm: f64,
    step_mm: f64,
    source: String,
) -> Result<crate::nonlinear::ContactTable, Error> {
    let count = (range_mm / step_mm).round() as i64;
    let ys: Vec<f64> = (-count..=count).map(|k| k as f64 * step_mm).collect();
    let states = g.sweep(&ys)?;
    let centre = g.state(0.0)?;
    const MM: f64 = 1.0 / 304.8;
    let mut t = crate::nonlinear::ContactTable {
        y: ys.iter().map(|y| y * MM).collect(),
        radius: [Vec::new(), Vec::new()],
        angle: [Vec::new(), Vec::new()],
        source,
    };
    for s in &states {
        for (k, (w, c)) in [(&s.left, &centre.left), (&s.right, &centre.right)]
            .into_iter()
            .enumerate()
        {
            t.radius[k].push((w.radius_mm - c.radius_mm) * MM);
            t.angle[k].push(w.angle_rad - c.angle_rad);
        }
    }
    Ok(t)
}

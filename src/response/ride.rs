//! Ride quality: the ISO 2631-1:1997 frequency weighting Wd (horizontal whole-body
//! vibration, seated, standing or recumbent x/y axes; ISO 2631-1:1997, §6.4 and
//! Annex A, Table A.2: band limits f1 = 0.4 Hz, f2 = 100 Hz, Q1 = Q2 = 1/√2;
//! acceleration–velocity transition f3 = f4 = 2 Hz, Q4 = 0.63; no upward step).
//! The weighted RMS acceleration a_w = (∫ |Wd(f)|² S_a(f) df)^½ (§6.4.2) is what
//! [`super::rms`] reports beside a lateral acceleration's RMS.

use std::f64::consts::{FRAC_1_SQRT_2, PI};

use faer::c64;

/// |Wd(f)|² at frequency `f` (Hz).
pub fn wd_squared(f: f64) -> f64 {
    wd(f).norm_sqr()
}

/// Wd(f) = H_h · H_l · H_t (ISO 2631-1:1997, Annex A).
pub fn wd(f: f64) -> c64 {
    let s = c64::new(0.0, 2.0 * PI * f);
    let (w1, w2, w3, w4) = (
        2.0 * PI * 0.4,
        2.0 * PI * 100.0,
        2.0 * PI * 2.0,
        2.0 * PI * 2.0,
    );
    let (q1, q2, q4) = (FRAC_1_SQRT_2, FRAC_1_SQRT_2, 0.63);
    let one = c64::new(1.0, 0.0);
    let hh = (s * s) / (s * s + s * (w1 / q1) + one * (w1 * w1));
    let hl = one * (w2 * w2) / (s * s + s * (w2 / q2) + one * (w2 * w2));
    let ht = (one + s * (1.0 / w3)) / (one + s * (1.0 / (q4 * w4)) + s * s * (1.0 / (w4 * w4)));
    hh * hl * ht
}

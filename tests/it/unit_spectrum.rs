//! Unit tests of src/response/spectrum.rs, through the public API (here, not in the library, so
//! that `cargo test` compiles the library once).

use std::f64::consts::PI;

use railstab::response::Kind;
use railstab::response::spectrum::*;

/// ORE B176's high-level alignment spectrum against the table GENSYS's
/// manual prints of it (program TRC_IPSD, "ORE B176 high level", PSD_LAT in
/// m²/(1/m) against the wavenumber in 1/m; www.gensys.se/doc_html/trc_ipsd.html),
/// an independent transcription: to its five printed figures.
#[test]
fn ore_high_alignment_matches_a_published_table() {
    let t = Track::parse("ore-high").expect("ore-high");
    for (f, published) in [
        (1.0 / 314.16, 4.6657e-3), // printed as 0.00318, "314.16m waves"
        (0.0200, 2.3194e-4),
        (0.1000, 6.1608e-6),
        (0.2000, 7.3333e-7),
    ] {
        // f in cycles/m → Ω in rad/ft; S per rad/ft (ft²) → per cycle/m (m²).
        let om = 2.0 * PI * f * M_PER_FT;
        let s = t.psd(Kind::Alignment, om) * M_PER_FT * 2.0 * PI;
        assert!(
            (s / published - 1.0).abs() < 1e-4,
            "at {f} 1/m: {s:e} against {published:e}"
        );
    }
}

#[test]
fn welch_of_a_sine_holds_its_variance() {
    let dx = 0.25;
    let x: Vec<f64> = (0..8192)
        .map(|i| 2.0 * (0.7 * i as f64 * dx).sin())
        .collect();
    let p = welch(&x, dx);
    let dk = p[1].0 - p[0].0;
    let var: f64 = p.iter().map(|(_, s)| s * dk).sum();
    assert!((var - 2.0).abs() < 0.02, "{var}");
}

#[test]
fn bad_headers_name_the_field() {
    let e = Track::from_text("wavenumber, alignment [m^2/(1/m)]\n", "t.csv").unwrap_err();
    assert!(e.0.contains("`wavenumber`"), "{e}");
    let e = Track::from_text(
        "wavenumber [1/m], alignment [m^3/(1/m)]\n1, 1\n2, 1\n",
        "t.csv",
    )
    .unwrap_err();
    assert!(e.0.contains("`m^3/(1/m)`"), "{e}");
}

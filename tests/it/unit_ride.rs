//! Unit tests of src/response/ride.rs, through the public API (here, not in the library, so
//! that `cargo test` compiles the library once).

use railstab::response::ride::*;

#[test]
fn wd_is_about_one_below_two_hz_and_falls_as_one_over_f_above() {
    // ISO 2631-1 Table 3 (Wd): 1.0 Hz ≈ 1.011 (factor 1011/1000), 8 Hz ≈ 0.253, 16 Hz ≈ 0.125.
    assert!((wd(1.0).norm() - 1.011).abs() < 0.01, "{}", wd(1.0).norm());
    assert!((wd(8.0).norm() - 0.253).abs() < 0.01, "{}", wd(8.0).norm());
    assert!(
        (wd(16.0).norm() - 0.125).abs() < 0.005,
        "{}",
        wd(16.0).norm()
    );
}

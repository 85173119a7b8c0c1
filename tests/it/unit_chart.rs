//! Unit tests of src/output/chart.rs, through the public API (here, not in the library, so
//! that `cargo test` compiles the library once).

use railstab::output::chart::*;

fn fig() -> Figure {
    Figure {
        title: "t".into(),
        size: (400, 300),
        grid: (1, 1),
        charts: vec![Chart {
            title: "c".into(),
            x: Axis::new("x (mph)"),
            y: Axis::new("y (Hz)").log(true),
            series: vec![Series {
                name: Some("a".into()),
                points: vec![(0.0, 1.0), (1.0, 10.0), (f64::NAN, f64::NAN), (2.0, 5.0)],
                mark: Mark::LinePoints,
                color: 0,
            }],
            bands: vec![Band {
                x: (0.0, 1.0),
                y: (1.0, 2.0),
                color: 1,
            }],
            labels: vec![],
            legend: Legend::UpperLeft,
        }],
        note: "n".into(),
    }
}

#[test]
fn renders_deterministically() {
    let f = fig();
    assert_eq!(svg(&f).unwrap(), svg(&f).unwrap());
    let p = png(&f).unwrap();
    assert_eq!(&p[1..4], b"PNG");
    assert_eq!(p, png(&f).unwrap());
}

#[test]
fn tick_texts() {
    assert_eq!(tick_text(1.2e6), "1.2e6");
    assert_eq!(tick_text(2e6), "2e6");
    assert_eq!(tick_text(2.5e-4), "2.5e-4");
    assert_eq!(tick_text(0.25), "0.25");
    assert_eq!(tick_text(100.0), "100");
    assert_eq!(tick_text(snap(-2.78e-17, 0.3)), "0");
    assert_eq!(tick_text(snap(1e-6, 3e-5)), "1e-6");
}

#[test]
fn breaks_lines_at_nan() {
    let s = segments(&[(0.0, 0.0), (f64::NAN, 0.0), (1.0, 1.0), (2.0, 2.0)]);
    assert_eq!(s.len(), 2);
    assert_eq!(s[1].len(), 2);
}

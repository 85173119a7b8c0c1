//! Unit tests of src/numeric/sweep.rs, through the public API (here, not in the library, so
//! that `cargo test` compiles the library once).

use railstab::Error;
use railstab::model::params::Override;
use railstab::numeric::sweep::*;

#[test]
fn several_parameters_vary_together() {
    let v = Vary::parse("k_flex+k_tor*=0.01..10:log").unwrap();
    assert_eq!(v.first(), "k_flex");
    assert_eq!(v.label(), "(k_flex+k_tor)/nominal");
    assert_eq!(
        v.overrides_at(0.5),
        [
            Override::Scale("k_flex".into(), 0.5),
            Override::Scale("k_tor".into(), 0.5)
        ]
    );
    let f = Family::parse("f11+f22=1,2").unwrap();
    assert_eq!(f.overrides_at(2.0).len(), 2);
    for bad in [
        "k_flex+=1..2",
        "+k_tor=1..2",
        "k flex+k_tor=1..2",
        "k_ax+k_ax*=0.5..1",
    ] {
        assert!(Vary::parse(bad).is_err(), "{bad}");
    }
}

#[test]
fn vary_parses() {
    let v = Vary::parse("k_ax*=0.001..10:log").unwrap();
    assert!(v.ratio && v.log && v.lo == 0.001 && v.hi == 10.0 && v.name == "k_ax");
    let p = v.points(5);
    assert!((p[2] - 0.1).abs() < 1e-12 && p[4] == 10.0);
    assert!(Vary::parse("k_ax=1..2").is_ok());
    for bad in [
        "k_ax",
        "k_ax=1",
        "k_ax=2..1",
        "k_ax=0..1:log",
        "k_ax=1..x",
        "=1..2",
        "k_ax=1..2:sqrt",
    ] {
        assert!(Vary::parse(bad).is_err(), "{bad}");
    }
}

#[test]
fn family_parses() {
    let f = Family::parse("lambda1=0,0.033,0.05,0.1").unwrap();
    assert_eq!(f.values, vec![0.0, 0.033, 0.05, 0.1]);
    assert!(Family::parse("lambda1=0,,1").is_err());
    assert!(Family::parse("lambda1").is_err());
}

#[test]
fn par_map_keeps_order_and_first_error() {
    let xs: Vec<u32> = (0..100).collect();
    assert_eq!(par_map(&xs, "t", |x| Ok(x * 2)).unwrap()[99], 198);
    let e = par_map(&xs, "t", |&x| {
        if x % 10 == 3 {
            Err(Error::new(format!("bad {x}")))
        } else {
            Ok(x)
        }
    });
    assert_eq!(e.unwrap_err().0, "bad 3");
}

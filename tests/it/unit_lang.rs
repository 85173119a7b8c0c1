//! Unit tests of src/report/lang.rs, through the public API (here, not in the library, so
//! that `cargo test` compiles the library once).

use railstab::report::lang::*;

#[test]
fn expressions_parse() {
    assert_eq!(
        parse("0 <= d < 1").unwrap(),
        Expr::Cmp(
            vec![Expr::Num(0.0), Expr::Name("d".into()), Expr::Num(1.0)],
            vec![Cmp::Le, Cmp::Lt]
        )
    );
    assert!(matches!(
        parse("6 * r ^ 0.25").unwrap(),
        Expr::Bin(Op::Mul, _, _)
    ));
    assert!(matches!(
        parse("-2 + k / 8").unwrap(),
        Expr::Bin(Op::Add, _, _)
    ));
    let e = parse("critical(half_car_11dof/consistent, rbt, k_ax*=1000, speeds=1..300)").unwrap();
    let Expr::Call(f, args) = e else { panic!() };
    assert_eq!(f, "critical");
    assert_eq!(
        args[0],
        Arg::Pos(Expr::Name("half_car_11dof/consistent".into()))
    );
    assert!(matches!(
        &args[2],
        Arg::Key {
            bind: Bind::Scale,
            ..
        }
    ));
    assert!(matches!(&args[3], Arg::Key { to: Some(_), .. }));
    assert!(parse("a / b").is_ok() && parse("a +").is_err() && parse("f(").is_err());
    assert!(matches!(parse("rigid.ours.hz").unwrap(), Expr::Field(_, _)));
}

#[test]
fn templates_parse_and_format() {
    let t = Template::parse("x {a:+.2} % ({if(ok, \"a: {b}\", \"c\")}) {{}}").unwrap();
    assert_eq!(t.pieces.len(), 5);
    assert_eq!(t.pieces[4], Piece::Text(") {}".into()));
    let s = Spec::parse("+.1").unwrap();
    assert_eq!(s.number(12.345), "+12.3");
    assert_eq!(Spec::parse(".1e").unwrap().number(74989.4), "7.5e4");
    assert_eq!(Spec::default().number(87.0), "87");
    assert_eq!(Spec::parse("e").unwrap().number(1.67e6), "1.67e6");
    assert!(Template::parse("{a").is_err() && Template::parse("a}").is_err());
}

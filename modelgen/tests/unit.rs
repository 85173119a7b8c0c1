//! The generator's unit tests, through the public API (here, not in the library,
//! so that `cargo test` compiles it once): one module per source file.

/// modelgen/src/units.rs
mod units {
    use modelgen::units::*;

    #[test]
    fn si_twins_of_report_units() {
        let (f, u) = si("lb*ft/rad").expect("converts");
        assert_eq!(u, "N*m/rad");
        assert!((f - 1.355_817_948).abs() < 1e-9);
        assert_eq!(si("slug*ft^2").expect("converts").1, "kg*m^2");
        assert_eq!(si("lb*s/ft").expect("converts").1, "N*s/m");
        assert_eq!(si("ft/s^2").expect("converts").1, "m/s^2");
        assert!(si("1").is_none() && si("rad").is_none() && si("s").is_none());
        assert!(si("furlong").is_none());
        assert_eq!(parse_powers("1/s"), Some(vec![("s", -1)]));
    }
}

/// modelgen/src/expr.rs
mod expr {
    use modelgen::expr::*;

    fn s(n: &str) -> Expr {
        Expr::symbol(n)
    }

    #[test]
    fn canonical_collects_like_terms() {
        let e = s("b")
            .mul(&s("a"))
            .add(&s("a").mul(&s("b")).scale(Rational::int(2)));
        assert_eq!(e.to_string(), "3 a b");
        assert!(e.sub(&e).is_zero());
    }

    #[test]
    fn prints_report_style() {
        // 2 f12/V - I_W1 V δ0/(r0 a)
        let e = Expr::int(2).mul(&s("f12")).div(&s("V")).unwrap().sub(
            &s("I_W1")
                .mul(&s("V"))
                .mul(&s("δ0"))
                .div(&s("r0").mul(&s("a")))
                .unwrap(),
        );
        assert_eq!(e.to_string(), "-I_W1 V δ0/(a r0) + 2 f12/V");
    }

    #[test]
    fn decimal_literals_are_exact() {
        assert_eq!(
            Rational::parse_decimal("0.0015"),
            Some(Rational::new(3, 2000))
        );
        assert_eq!(
            Rational::parse_decimal("2.26e6"),
            Some(Rational::int(2_260_000))
        );
        assert_eq!(
            Rational::parse_decimal("1e-3"),
            Some(Rational::new(1, 1000))
        );
        assert_eq!(Rational::parse_decimal("x"), None);
    }

    #[test]
    fn neglect_small_against_unity() {
        // f (1 + e)^2 with e = r a1/a: only f survives.
        let eps = s("r").mul(&s("a1")).div(&s("a")).unwrap();
        let e = s("f").mul(&Expr::int(1).add(&eps).pow(2).unwrap());
        let x = eps.as_single_term().unwrap().1.clone();
        assert_eq!(e.neglect(&x, &Monomial::one()).to_string(), "f");
        // Nothing to neglect against: the term stays.
        assert_eq!(eps.neglect(&x, &Monomial::one()).to_string(), "a1 r/a");
    }

    #[test]
    fn split_by_power_of_speed() {
        let e = s("f")
            .div(&s("V"))
            .unwrap()
            .add(&s("g"))
            .add(&s("h").mul(&s("V")));
        let parts = e.split_by_power("V");
        assert_eq!(parts.keys().copied().collect::<Vec<_>>(), vec![-1, 0, 1]);
        assert_eq!(parts[&-1].to_string(), "f");
    }
}

/// modelgen/src/partials.rs
mod partials {
    use modelgen::partials::*;

    #[test]
    fn derivative_of_a_term_at_zero() {
        // x = 3 a^2 b / c: ∂x/∂a = 6 a b / c, ∂x/∂b = 3 a²/c, ∂x/∂c = −3 a² b/c².
        let p = Partials {
            n: 1,
            params: 3,
            parts: vec![('K', 0, 1)],
            index: vec![0],
            monomials: vec![vec![(0, 2), (1, 1), (2, -1)]],
            values: vec![vec![(3.0, 0)]],
            exact: vec![vec![(3, 1)]],
        };
        let d = p.derivatives(&[2.0, 0.0, 4.0]);
        assert_eq!(d[0], vec![(0, 0.0)]);
        assert_eq!(d[1], vec![(0, 3.0)]);
        assert_eq!(d[2], vec![(0, -0.0)]);
        assert_eq!(Partials::parse(&p.to_text("# h\n")), Ok(p));
    }
}

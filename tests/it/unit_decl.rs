//! Unit tests of src/report/decl.rs, through the public API (here, not in the library, so
//! that `cargo test` compiles the library once).

use railstab::report::decl::*;
use railstab::report::lang::Template;

#[test]
fn templates_fill_their_givens() {
    let d = read(
        "chapter 3\n  title T\ntemplate t\n  quantity q $x\n  reproduced a > $x\n  let a = 1\ncase c1 like t\n  given x = 2\n  let b = 3\n",
    )
    .unwrap();
    let c = &d.cases[0];
    assert_eq!(c.quantity, Template::text("q 2"));
    assert_eq!(c.lets.len(), 2);
    assert_eq!(c.chapter, 3);
    assert!(read("case c1 like nope\n").is_err());
    assert!(read("case c2\n  quantity $y\n  reproduced 1 > 0\n").is_err());
}

#[test]
fn the_declarations_read() {
    let d = decls();
    assert!(d.cases.len() >= 58, "{} cases", d.cases.len());
    assert!(!d.figures.is_empty());
}

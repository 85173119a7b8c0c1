//! The derived matrices against the report's tables as transcribed from this
//! copy (appendix/): every element equal exactly, or a known discrepancy listed
//! here with the physics or the evidence that justifies it.

use modelgen::appendix::{self, Status};

/// (element, status, justification) of each element that is not a match.
type Known = &'static [(&'static str, &'static str, &'static str)];

fn check(table_file: &str, model_file: &str, known: Known) -> (usize, usize) {
    let dir = crate::root().join("models");
    let (model, derived) = modelgen::derive_file(&dir, model_file).expect("derives");
    let symbols: Vec<&str> = model.params.iter().map(|p| p.name.as_str()).collect();
    let text = std::fs::read_to_string(crate::root().join(table_file)).expect("transcription");
    let table = appendix::parse(table_file, &text, &symbols)
        .unwrap_or_else(|e| panic!("{}", modelgen::diag::render(&e)));
    assert_eq!(table.model, derived[0].name);
    assert_eq!(
        table.coordinates,
        model
            .coords
            .iter()
            .map(|c| c.name.clone())
            .collect::<Vec<_>>(),
        "coordinates in the table's order"
    );
    let cmp = appendix::compare(&derived[0], &table);
    let odd: Vec<(String, &'static str)> = cmp
        .elements
        .iter()
        .filter(|e| e.status != Status::Match)
        .map(|e| {
            (
                modelgen::emit::element_name(e.matrix, e.row, e.col),
                e.status.as_str(),
            )
        })
        .collect();
    let expected: Vec<(String, &'static str)> =
        known.iter().map(|k| (k.0.to_string(), k.1)).collect();
    assert_eq!(odd, expected, "non-matching elements of {table_file}");
    for k in known {
        assert!(
            k.2.len() > 40,
            "{}: a known discrepancy needs its justification",
            k.0
        );
    }
    let matches = cmp
        .elements
        .iter()
        .filter(|e| e.status == Status::Match)
        .count();
    (matches, cmp.elements.len())
}

#[test]
fn wheelset_reproduces_table_a1() {
    let (matches, total) = check("appendix/table_a1.txt", "wheelset_3dof.model", &[]);
    assert_eq!((matches, total), (16, 16));
}

const NO_BENDING_DAMPER: &str = "the report's truck has no interconnection bending damper: Table 4.1 prints none and Table B.1 has D_θL in no element; railstab declares D_θL beside k_θL (zero in every set, so no result changes)";

#[test]
fn half_car_reproduces_table_b1() {
    let known: Known = &[
        (
            "m66",
            "missing in source",
            "m66's value and subscript are lost from this copy's OCR; the derivation gives I_W1/2, as m33 and Table C.1's m66 read",
        ),
        ("c22", "mismatch", NO_BENDING_DAMPER),
        ("c25", "derived only", NO_BENDING_DAMPER),
        ("c52", "derived only", NO_BENDING_DAMPER),
        ("c55", "mismatch", NO_BENDING_DAMPER),
        (
            "k41",
            "derived only",
            "the printed line holding k41 = -k_XL and k42 = k_XL ℓ is lost from the OCR (page 191's elements pair two to a line from k44); k14 and k15, the shear spring's reciprocal terms, are printed, as are both in Table C.1",
        ),
        (
            "k42",
            "derived only",
            "lost with k41 (see there): the shear spring between the wheelsets' arms gives k42 = k_XL ℓ, the reciprocal of k24",
        ),
    ];
    let (matches, total) = check("appendix/table_b1.txt", "half_car_11dof.model", known);
    assert_eq!((matches, total), (130, 137));
}

/// Dimensional analysis: every term of every derived element of every built-in
/// model, and of every transcribed element, has the element's dimension.
#[test]
fn every_element_is_dimensionally_consistent() {
    let dir = crate::root().join("models");
    let mut checked = 0;
    for file in modelgen::model_files(&dir).expect("models") {
        let (model, derived) = modelgen::derive_file(&dir, &file).expect("derives");
        for d in &derived {
            for (name, mat) in [('M', &d.m), ('C', &d.c), ('K', &d.k)] {
                for ((i, j), e) in mat {
                    let bad = modelgen::dims::check(&model, name, *i, *j, e);
                    assert!(
                        bad.is_empty(),
                        "{} {}: {bad:?}",
                        d.name,
                        modelgen::emit::element_name(name, *i, *j)
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked > 1000, "{checked}");
    for (table, model_file) in [
        ("appendix/table_a1.txt", "wheelset_3dof.model"),
        ("appendix/table_b1.txt", "half_car_11dof.model"),
        ("appendix/table_c1.txt", "vehicle_23dof.model"),
    ] {
        let model = modelgen::model::resolve(&dir, model_file).expect("resolves");
        let symbols: Vec<&str> = model.params.iter().map(|p| p.name.as_str()).collect();
        let text = std::fs::read_to_string(crate::root().join(table)).expect("transcription");
        let t = appendix::parse(table, &text, &symbols).expect("parses");
        for e in &t.entries {
            if let Some(x) = &e.expr {
                let bad = modelgen::dims::check(&model, e.matrix, e.row, e.col, x);
                assert!(
                    bad.is_empty(),
                    "{table}:{} {}: {bad:?}",
                    e.line,
                    modelgen::emit::element_name(e.matrix, e.row, e.col)
                );
            }
        }
    }
}

/// A unit slip in a model file is caught: a stiffness given where a mass belongs.
#[test]
fn a_unit_slip_is_flagged() {
    let dir = crate::root().join("tests/models/pass");
    let (model, derived) = modelgen::derive_file(&dir, "oscillator.model").expect("derives");
    let m11 = derived[0].m[&(0, 0)].clone();
    assert!(modelgen::dims::check(&model, 'M', 0, 0, &m11).is_empty());
    let slip = m11.add(&modelgen::expr::Expr::symbol("k"));
    let bad = modelgen::dims::check(&model, 'M', 0, 0, &slip);
    assert_eq!(bad, ["k: lb/ft where lb*s^2/ft is expected"]);
}

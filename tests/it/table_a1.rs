//! The derived wheelset matrices against Table A.1 as transcribed from this copy
//! (appendix/table_a1.txt): every element equal exactly, none extra.

use std::collections::BTreeSet;

#[test]
fn wheelset_listing_reproduces_table_a1() {
    let dir = crate::root().join("models");
    let (model, derived) = modelgen::derive_file(&dir, "wheelset_3dof.model").expect("derives");
    let d = &derived[0];
    assert_eq!(d.name, "wheelset_3dof");
    let symbols: Vec<&str> = model.params.iter().map(|p| p.name.as_str()).collect();
    let text = std::fs::read_to_string(crate::root().join("appendix/table_a1.txt"))
        .expect("transcription");
    let table = modelgen::appendix::parse("appendix/table_a1.txt", &text, &symbols)
        .unwrap_or_else(|e| panic!("{}", modelgen::diag::render(&e)));
    assert_eq!(table.model, "wheelset_3dof");
    assert_eq!(
        table.coordinates,
        model
            .coords
            .iter()
            .map(|c| c.name.clone())
            .collect::<Vec<_>>(),
        "Table A.1's order (x, ψ, β)"
    );
    let mut seen = BTreeSet::new();
    let mut mismatches = Vec::new();
    for e in &table.entries {
        let mat = match e.matrix {
            'M' => &d.m,
            'C' => &d.c,
            _ => &d.k,
        };
        seen.insert((e.matrix, e.row, e.col));
        let derived = mat.get(&(e.row, e.col)).cloned().unwrap_or_default();
        let printed = e.expr.clone().expect("Table A.1 has no missing element");
        if derived != printed {
            mismatches.push(format!(
                "{}{}{}: derived {derived}, Table A.1 {printed}",
                e.matrix,
                e.row + 1,
                e.col + 1
            ));
        }
    }
    for (name, mat) in [('M', &d.m), ('C', &d.c), ('K', &d.k)] {
        for (i, j) in mat.keys() {
            if !seen.contains(&(name, *i, *j)) {
                mismatches.push(format!("{name}{}{}: derived only", i + 1, j + 1));
            }
        }
    }
    assert!(
        mismatches.is_empty(),
        "differences from Table A.1:\n{}",
        mismatches.join("\n")
    );
    assert_eq!(table.entries.len(), 16);
}

//! Unit tests of src/output/table.rs, through the public API (here, not in the library, so
//! that `cargo test` compiles the library once).

use serde_json::{Value, json};

use railstab::output::table::*;

fn sample() -> Table {
    let mut t = Table::new(vec![
        Column::plain("curve"),
        Column::new("speed_mph", Some("mph")),
        Column::plain("stable"),
        Column::plain("branch"),
    ]);
    t.push(vec!["a, b".into(), 12.5.into(), true.into(), 3usize.into()]);
    t.push(vec!["c".into(), Cell::Empty, false.into(), 10usize.into()]);
    t.push(vec![
        "d".into(),
        f64::NAN.into(),
        false.into(),
        0usize.into(),
    ]);
    t
}

#[test]
fn csv_quotes_and_leaves_empty_cells_empty() {
    assert_eq!(
        sample().csv(),
        "curve,speed_mph,stable,branch\n\"a, b\",12.5,true,3\nc,,false,10\nd,NaN,false,0\n"
    );
}

#[test]
fn json_is_typed_without_reading_text_back() {
    let j = sample().json();
    assert_eq!(j["units"], json!([null, "mph", null, null]));
    assert_eq!(j["rows"][0]["speed_mph"], json!(12.5));
    assert_eq!(j["rows"][0]["branch"], json!(3));
    assert_eq!(j["rows"][0]["stable"], json!(true));
    assert_eq!(j["rows"][1]["speed_mph"], Value::Null);
    assert_eq!(j["rows"][2]["speed_mph"], Value::Null, "NaN is null");
}

#[test]
fn text_aligns_columns() {
    let t = sample().text();
    let lines: Vec<&str> = t.lines().collect();
    assert_eq!(lines[0], "curve  speed_mph [mph]  stable  branch");
    assert_eq!(lines[1], "a, b              12.5  true         3");
    assert_eq!(lines[2], "c                       false       10");
}

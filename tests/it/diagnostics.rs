//! Bad model files: every error of a file, each with file:line:column, what was
//! found and what was expected (ISLE-style pass/fail fixture folders).

use std::path::{Path, PathBuf};

/// Runs `check` on each `*.model` of tests/models/`folder`, in name order, with
/// the snapshot suffix and input file `insta::glob!` would set (the same
/// snapshot files; glob! needs insta's `glob` feature, which brings globset
/// and the regex crates: some 50 s of CPU on a clean build of the tests).
fn each_fixture(folder: &str, check: impl Fn(&Path)) {
    let dir = crate::root().join("tests/models").join(folder);
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("fixture folder")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "model"))
        .collect();
    paths.sort();
    assert!(!paths.is_empty(), "no fixtures in {}", dir.display());
    for path in &paths {
        let mut settings = insta::Settings::clone_current();
        // As glob!: no suffix when the folder holds one file.
        if paths.len() > 1 {
            settings.set_snapshot_suffix(path.file_name().expect("name").to_string_lossy());
        }
        settings.set_input_file(path);
        settings.bind(|| check(path));
    }
}

#[test]
fn fail_fixtures_report_every_error() {
    each_fixture("fail", |path| {
        let dir = path.parent().expect("dir");
        let file = path
            .file_name()
            .expect("name")
            .to_string_lossy()
            .to_string();
        let diags = match modelgen::derive_file(dir, &file) {
            Ok(_) => panic!("{file} should not generate"),
            Err(d) => d,
        };
        let text = modelgen::diag::render(&diags);
        for line in text.lines() {
            assert!(
                line.starts_with(&format!("{file}:")),
                "diagnostic without file:line:col: {line}"
            );
            assert!(
                line.contains("found") && line.contains("expected"),
                "diagnostic without found/expected: {line}"
            );
        }
        insta::assert_snapshot!(text);
    });
}

#[test]
fn pass_fixtures_generate() {
    each_fixture("pass", |path| {
        let dir = path.parent().expect("dir");
        let file = path
            .file_name()
            .expect("name")
            .to_string_lossy()
            .to_string();
        let (model, derived) = modelgen::derive_file(dir, &file)
            .unwrap_or_else(|d| panic!("{}", modelgen::diag::render(&d)));
        let listing: String = derived
            .iter()
            .map(|d| modelgen::listing::listing(&model, d))
            .collect();
        insta::assert_snapshot!(listing);
    });
}

/// A unit given in SI converts to the parameter's report unit.
#[test]
fn si_values_convert_to_report_units() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models/pass");
    let model = modelgen::model::resolve(&dir, "oscillator.model").expect("resolves");
    let metric = model.sets.iter().find(|s| s.name == "metric").expect("set");
    assert!(
        (metric.values["m"].value - 2.0).abs() < 1e-9,
        "29.19 kg is 2 slug"
    );
    assert!(
        (metric.values["k"].value - 50.0).abs() < 1e-3,
        "729.7 N/m is 50 lb/ft"
    );
    assert_eq!(metric.values["c"].value, 0.4, "inherited from `nominal`");
}

/// build.rs reports a broken models directory as diagnostics and a non-zero
/// exit, without a panic.
#[test]
fn generate_collects_errors_of_every_file() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/models/fail");
    let diags = modelgen::generate(&dir).expect_err("fixtures fail");
    let files: std::collections::BTreeSet<&str> =
        diags.iter().map(|d| d.span.file.as_str()).collect();
    assert_eq!(files.len(), 20, "errors from every failing file: {files:?}");
}

/// Files that derive but do something pointless: each pointless statement is a
/// warning with file:line:col, found and expected.
#[test]
fn warn_fixtures_derive_with_warnings() {
    each_fixture("warn", |path| {
        let dir = path.parent().expect("dir");
        let file = path
            .file_name()
            .expect("name")
            .to_string_lossy()
            .to_string();
        let (model, derived) = modelgen::derive_file(dir, &file)
            .unwrap_or_else(|d| panic!("{}", modelgen::diag::render(&d)));
        let warnings = modelgen::warnings(&model, &derived);
        assert!(!warnings.is_empty(), "{file} should warn");
        let text = modelgen::diag::render(&warnings);
        for line in text.lines() {
            assert!(line.starts_with(&format!("{file}:")) && line.contains(": warning: "));
            assert!(
                line.contains("found") && line.contains("expected"),
                "{line}"
            );
        }
        insta::assert_snapshot!(text);
    });
}

//! railstab's integration tests: one binary, one module per concern.

mod audit;
mod chapter3;
mod chapter4;
mod chapter5;
mod cli;
mod contact;
mod cycles;
mod cycles_parameter;
mod diagnostics;
mod figures;
mod generator;
mod golden;
mod hopf;
mod invariants;
mod montecarlo;
mod nonlinear;
mod response;
mod runtime;
mod sensitivity;
mod simulate;
mod structure;
mod unit_chart;
mod unit_decl;
mod unit_eigen;
mod unit_figure;
mod unit_lang;
mod unit_montecarlo;
mod unit_ride;
mod unit_spectrum;
mod unit_speed;
mod unit_stiff;
mod unit_sweep;
mod unit_table;
mod unit_track;
mod unit_verdict;
mod verdicts;

use std::path::{Path, PathBuf};

/// Every `reproduce` case, evaluated once for the tests that read them (the
/// golden JSON and the chapter snapshot).
pub fn cases() -> &'static [railstab::report::reproduce::Case] {
    static CASES: std::sync::OnceLock<Vec<railstab::report::reproduce::Case>> =
        std::sync::OnceLock::new();
    CASES.get_or_init(|| railstab::report::reproduce::all_cases().expect("cases"))
}

/// The repository root.
pub fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Runs the built `railstab` with `args`: (exit code, stdout, stderr).
pub fn run(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_railstab"))
        .args(args)
        .output()
        .expect("run railstab");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into(),
        String::from_utf8_lossy(&out.stderr).into(),
    )
}

/// A fresh scratch directory under the target directory, unique per test.
pub fn scratch(name: &str) -> PathBuf {
    let d = root().join("target").join("test-scratch").join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create scratch dir");
    d
}

/// Copies the models directory (with blocks/) to `dst`.
pub fn copy_models(dst: &Path) {
    fn copy(src: &Path, dst: &Path) {
        std::fs::create_dir_all(dst).expect("mkdir");
        let mut entries: Vec<_> = std::fs::read_dir(src)
            .expect("read models")
            .map(|e| e.expect("entry").path())
            .collect();
        entries.sort();
        for p in entries {
            let to = dst.join(p.file_name().expect("name"));
            if p.is_dir() {
                copy(&p, &to);
            } else {
                std::fs::copy(&p, &to).expect("copy");
            }
        }
    }
    copy(&root().join("models"), dst);
}

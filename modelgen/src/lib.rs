//! modelgen: railstab's build-time model generator.
//!
//! ```text
//! models/*.model ──parse──▶ syntax tree (with spans)      syntax.rs
//!                ──resolve─▶ typed model                  model.rs
//!                ──derive──▶ sparse symbolic M, C, K      derive.rs, contact.rs, expr.rs
//!                ──emit────▶ Rust + Appendix-style listing emit.rs
//! ```
//! Each arrow is a pure function. [`generate`] runs the whole pipeline over a
//! models directory and returns the files to write; `build.rs` writes them to
//! `OUT_DIR` and the test suite compares them with the checked-in `generated/`.

pub mod appendix;
pub mod assembly;
pub mod catalog;
pub mod contact;
pub mod derive;
pub mod diag;
pub mod dims;
pub mod emit;
pub mod expr;
pub mod inputs;
pub mod lin;
pub mod listing;
pub mod model;
pub mod nonlinear;
pub mod outputs;
pub mod partials;
pub mod physical;
pub mod program;
pub mod resolve;
pub mod statics;
pub mod syntax;
pub mod units;

use std::path::Path;

pub use derive::Derived;
pub use diag::Diagnostic;
pub use model::Model;

/// Every file under `dir` (models and the blocks they include), as paths
/// relative to it with `/` separators, sorted: what the runtime embeds so that a
/// model file given at run time can include the built-in blocks.
pub fn source_files(dir: &Path) -> Vec<String> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<String>) {
        let Ok(rd) = std::fs::read_dir(dir) else {
            return;
        };
        for e in rd.flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(root, &p, out);
            } else if p.extension().is_some_and(|x| x == "model" || x == "inc")
                && let Ok(rel) = p.strip_prefix(root)
            {
                out.push(rel.to_string_lossy().replace('\\', "/"));
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

/// The model files of a directory (`*.model`, not recursive), sorted by name.
pub fn model_files(dir: &Path) -> std::io::Result<Vec<String>> {
    let mut out: Vec<String> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok())
        .filter_map(|e| e.file_name().into_string().ok())
        .filter(|n| n.ends_with(".model"))
        .collect();
    out.sort();
    Ok(out)
}

/// Resolves and derives one model file and each of its variants. On success
/// the warnings are in `model.warnings` and each `Derived::warnings`; on
/// failure every error and warning is returned.
pub fn derive_file(dir: &Path, rel: &str) -> Result<(Model, Vec<Derived>), Vec<Diagnostic>> {
    derive_model(model::resolve(dir, rel)?)
}

/// Derives a resolved model and each of its variants.
pub fn derive_model(model: Model) -> Result<(Model, Vec<Derived>), Vec<Diagnostic>> {
    let mut derived = Vec::new();
    let mut diags = Vec::new();
    let variants: Vec<Option<&str>> = std::iter::once(None)
        .chain(model.variants.iter().map(|v| Some(v.name.as_str())))
        .collect();
    for v in variants {
        match derive::derive(&model, v) {
            Ok(d) => derived.push(d),
            Err(e) => diags.extend(e),
        }
    }
    if diags.is_empty() {
        diags.extend(physical::check(&model, &derived));
    }
    if diags.is_empty() {
        Ok((model, derived))
    } else {
        diags.extend(model.warnings.iter().cloned());
        diags.extend(derived.iter().flat_map(|d| d.warnings.iter().cloned()));
        Err(diags)
    }
}

/// Every warning of a derived model file.
pub fn warnings(model: &Model, derived: &[Derived]) -> Vec<Diagnostic> {
    let mut w: Vec<Diagnostic> = model.warnings.clone();
    w.extend(derived.iter().flat_map(|d| d.warnings.iter().cloned()));
    w.sort();
    w.dedup();
    w
}

/// Runs the pipeline on every model of `dir`; returns (file name, contents) pairs
/// in a fixed order, or every diagnostic of every file. With `appendix`, each
/// transcription there (`*.txt`) is also compared with its model: an audit
/// report (`<model>.audit.md`) and the audit data (`audit.rs`, read by
/// `railstab audit`) are added. The transcription never feeds the derivation.
pub fn generate_with(
    dir: &Path,
    appendix: Option<&Path>,
) -> Result<Vec<(String, String)>, Vec<Diagnostic>> {
    generate_reporting(dir, appendix).map(|(files, _)| files)
}

/// Generated files: (file name, contents), in name order.
pub type Files = Vec<(String, String)>;

/// [`generate_with`], also returning every warning of every model.
pub fn generate_reporting(
    dir: &Path,
    appendix: Option<&Path>,
) -> Result<(Files, Vec<Diagnostic>), Vec<Diagnostic>> {
    let files = model_files(dir).map_err(|e| {
        vec![Diagnostic::new(
            diag::Span {
                file: ".".into(),
                line: 1,
                col: 1,
            },
            format!("cannot list the models directory: {e}"),
        )]
    })?;
    let mut diags = Vec::new();
    let mut out = Vec::new();
    let mut resolved: Vec<(Model, Vec<Derived>)> = Vec::new();
    let mut names = std::collections::BTreeMap::new();
    let mut set_files = Vec::new();
    let mut warnings = Vec::new();
    for f in &files {
        match derive_file(dir, f) {
            Ok((model, derived)) => {
                if let Some(prev) = names.insert(model.name.clone(), f.clone()) {
                    diags.push(Diagnostic::new(
                        diag::Span {
                            file: f.clone(),
                            line: 1,
                            col: 1,
                        },
                        format!(
                            "found model name `{}` again, expected a name not used by {prev}",
                            model.name
                        ),
                    ));
                }
                out.push((
                    format!("{}.rs", model.name),
                    emit::rust_module(&model, &derived),
                ));
                out.push((
                    format!("{}.json", model.name),
                    catalog::to_json(&catalog::describe(&model, &derived)),
                ));
                for d in &derived {
                    out.push((
                        format!("{}.listing.txt", emit::module_name(d)),
                        listing::listing(&model, d),
                    ));
                }
                out.extend(partials::files(&model, &derived));
                set_files.push((f.clone(), catalog::set_files(&model)));
                warnings.extend(crate::warnings(&model, &derived));
                resolved.push((model, derived));
            }
            Err(e) => diags.extend(e),
        }
    }
    match catalog::merge_set_files(&set_files) {
        Ok(sets) => out.push(("sets.json".into(), catalog::to_json(&sets))),
        Err(e) => diags.extend(e),
    }
    if !diags.is_empty() {
        diags.sort();
        return Err(diags);
    }
    let mut audits = Vec::new();
    if let Some(app) = appendix {
        let mut tables: Vec<String> = std::fs::read_dir(app)
            .map(|rd| {
                rd.filter_map(|e| e.ok())
                    .filter_map(|e| e.file_name().into_string().ok())
                    .filter(|n| n.ends_with(".txt"))
                    .collect()
            })
            .unwrap_or_default();
        tables.sort();
        for t in tables {
            let rel = format!("appendix/{t}");
            let span = diag::Span {
                file: rel.clone(),
                line: 1,
                col: 1,
            };
            let text = match std::fs::read_to_string(app.join(&t)) {
                Ok(x) => x,
                Err(e) => {
                    diags.push(Diagnostic::new(
                        span,
                        format!("cannot read the transcription: {e}"),
                    ));
                    continue;
                }
            };
            let model_name = text
                .lines()
                .find_map(|l| l.trim().strip_prefix("model "))
                .map(str::trim)
                .unwrap_or("");
            let Some((model, derived)) = resolved.iter().find(|(m, _)| m.name == model_name) else {
                diags.push(Diagnostic::new(
                    span,
                    format!("found model `{model_name}`, expected the name of a built-in model"),
                ));
                continue;
            };
            let symbols: Vec<&str> = model.params.iter().map(|p| p.name.as_str()).collect();
            match appendix::parse(&rel, &text, &symbols) {
                Ok(table)
                    if table.coordinates.len() != model.coords.len()
                        || table.entries.iter().any(|e| {
                            e.row >= model.coords.len() || e.col >= model.coords.len()
                        }) =>
                {
                    diags.push(Diagnostic::new(span, format!("found {} coordinates (or an element beyond them), expected the {} coordinates of `{}`", table.coordinates.len(), model.coords.len(), model.name)));
                }
                Ok(table) => {
                    let cmp = appendix::compare(&derived[0], &table);
                    out.push((
                        format!("{}.audit.md", model.name),
                        appendix::report_markdown(model, &derived[0], &table, &rel, &cmp),
                    ));
                    audits.push(catalog::audit(model, &derived[0], &table, &rel, &cmp));
                }
                Err(e) => diags.extend(e),
            }
        }
        if !diags.is_empty() {
            diags.sort();
            return Err(diags);
        }
    }
    out.push(("audit.json".into(), catalog::to_json(&audits)));
    let files: Vec<(&Model, &[Derived])> =
        resolved.iter().map(|(m, d)| (m, d.as_slice())).collect();
    out.push(("mod.rs".into(), emit::registry(&files, &source_files(dir))));
    out.push(("partials.rs".into(), partials::registry(&files)));
    let mut manifest: Vec<&str> = out.iter().map(|(n, _)| n.as_str()).collect();
    manifest.sort();
    let manifest = format!("# {}\n{}\n", listing::HEADER, manifest.join("\n"));
    out.push(("MANIFEST".into(), manifest));
    out.sort_by(|a, b| a.0.cmp(&b.0));
    Ok((out, warnings))
}

/// [`generate_with`] without transcriptions.
pub fn generate(dir: &Path) -> Result<Vec<(String, String)>, Vec<Diagnostic>> {
    generate_with(dir, None)
}

/// Replaces the contents of `dir` with `files`, each written to a temporary name
/// and renamed, so no file is left half-written.
pub fn write_dir(dir: &Path, files: &[(String, String)]) -> std::io::Result<()> {
    if dir.exists() {
        std::fs::remove_dir_all(dir)?;
    }
    std::fs::create_dir_all(dir)?;
    for (name, text) in files {
        let tmp = dir.join(format!(".{name}.tmp"));
        std::fs::write(&tmp, text)?;
        std::fs::rename(&tmp, dir.join(name))?;
    }
    Ok(())
}

//! The structure ARCHITECTURE.md claims ("What each module may not know"),
//! checked by reading the sources, so that it stays true: what each module
//! imports (`use crate::…`, `use super::…` and `crate::…` paths in code, unit
//! tests left out), no import circle between files or between folders, the
//! report's case knowledge (which model and set) in src/report/cases.txt only,
//! and no unit tests in the libraries' sources (they would not run).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use crate::root;

/// A module's path below the crate root (`["numeric", "sweep"]`); the root is empty.
type Module = Vec<String>;

fn module_of(rel: &Path) -> Module {
    let mut parts: Vec<String> = rel
        .with_extension("")
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts.last().is_some_and(|p| p == "mod" || p == "lib") {
        parts.pop();
    }
    parts
}

fn name(m: &Module) -> String {
    if m.is_empty() {
        "lib".into()
    } else {
        m.join("/")
    }
}

/// Every .rs file under src/ but main.rs: (module, code without comments and
/// without the unit tests at its end).
fn sources() -> BTreeMap<Module, String> {
    fn walk(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(dir).expect("read src") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let src = root().join("src");
    let mut files = Vec::new();
    walk(&src, &mut files);
    files
        .into_iter()
        .filter(|p| !p.ends_with("main.rs"))
        .map(|p| {
            let text = std::fs::read_to_string(&p).expect("read source");
            (
                module_of(p.strip_prefix(&src).expect("under src")),
                code(&text),
            )
        })
        .collect()
}

/// The code of a file: comments dropped, and the unit tests (`#[cfg(test)]`,
/// by convention at the end of a file) left out.
fn code(text: &str) -> String {
    let mut out = String::new();
    for line in text.lines() {
        if line.trim_start().starts_with("#[cfg(test)]") {
            break;
        }
        // A comment starts at `//` outside a string.
        let mut quoted = false;
        let mut prev = ' ';
        let mut end = line.len();
        for (i, c) in line.char_indices() {
            if c == '"' && prev != '\\' {
                quoted = !quoted;
            }
            if c == '/' && prev == '/' && !quoted {
                end = i - 1;
                break;
            }
            prev = c;
        }
        out.push_str(&line[..end]);
        out.push('\n');
    }
    out
}

/// `a::b::{c, d::{e, f}}` as paths.
fn expand(tree: &str, prefix: &[String]) -> Vec<Vec<String>> {
    let tree = tree.trim();
    let Some(open) = tree.find('{') else {
        let mut p = prefix.to_vec();
        p.extend(
            tree.split("::")
                .map(|s| s.split(" as ").next().unwrap_or(s).trim().to_string())
                .filter(|s| !s.is_empty() && s != "self" && s != "*"),
        );
        return vec![p];
    };
    let mut head = prefix.to_vec();
    head.extend(
        tree[..open]
            .split("::")
            .map(|s| s.trim().to_string())
            .filter(|s| !s.is_empty()),
    );
    let inner = &tree[open + 1..tree.rfind('}').expect("matching brace")];
    let (mut parts, mut cur, mut depth) = (Vec::new(), String::new(), 0);
    for c in inner.chars() {
        match c {
            '{' => depth += 1,
            '}' => depth -= 1,
            ',' if depth == 0 => {
                parts.push(std::mem::take(&mut cur));
                continue;
            }
            _ => {}
        }
        cur.push(c);
    }
    parts.push(cur);
    parts
        .iter()
        .filter(|p| !p.trim().is_empty())
        .flat_map(|p| expand(p, &head))
        .collect()
}

/// The modules a file imports, each resolved to the deepest module the path
/// names (`crate::numeric::sweep::Vary` → numeric/sweep).
fn imports(me: &Module, code: &str, modules: &BTreeSet<Module>) -> BTreeSet<Module> {
    let resolve = |path: &[String]| -> Module {
        (0..=path.len())
            .rev()
            .map(|k| path[..k].to_vec())
            .find(|p| modules.contains(p))
            .unwrap_or_default()
    };
    let mut out = BTreeSet::new();
    // `use crate::…;` and `use super::…;`.
    let mut rest = code;
    while let Some(i) = rest.find("use ") {
        let after = &rest[i + 4..];
        let before_ok = i == 0 || !rest[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_');
        rest = after;
        if !before_ok {
            continue;
        }
        let (base, tail) = if let Some(t) = after.strip_prefix("crate::") {
            (Vec::new(), t)
        } else if let Some(t) = after.strip_prefix("super::") {
            (me[..me.len().saturating_sub(1)].to_vec(), t)
        } else {
            continue;
        };
        let end = tail.find(';').expect("a use ends with ;");
        for p in expand(&tail[..end], &base) {
            out.insert(resolve(&p));
        }
    }
    // `crate::a::b::f(…)` in code.
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        let tail = &rest[i + 7..];
        let path: Vec<String> = tail
            .split(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
            .next()
            .unwrap_or("")
            .split("::")
            .filter(|s| !s.is_empty())
            .map(str::to_string)
            .collect();
        out.insert(resolve(&path));
        rest = tail;
    }
    out.remove(me);
    out
}

fn graph() -> BTreeMap<Module, BTreeSet<Module>> {
    let src = sources();
    let modules: BTreeSet<Module> = src.keys().cloned().collect();
    src.iter()
        .map(|(m, code)| (m.clone(), imports(m, code, &modules)))
        .collect()
}

fn starts_with(m: &Module, prefix: &str) -> bool {
    let p: Vec<&str> = prefix.split('/').collect();
    m.len() >= p.len() && m.iter().zip(&p).all(|(a, b)| a == b)
}

/// "What each module may not know" (ARCHITECTURE.md): (modules, what they may
/// not import, the claim).
const RULES: &[(&str, &[&str], &str)] = &[
    (
        "numeric",
        &["report", "output", "study", "command", "cli"],
        "the numeric core knows no output, study, report or command line",
    ),
    (
        "numeric/hopf",
        &["model", "numeric/analysis"],
        "hopf knows only matrices",
    ),
    ("numeric/track", &["model"], "track knows no model"),
    ("numeric/eigen", &["model"], "eigen knows only matrices"),
    (
        "numeric/follow",
        &["model", "numeric/analysis", "numeric/spectrum"],
        "follow knows only matrices",
    ),
    (
        "model",
        &["numeric", "output", "study", "report", "command", "cli"],
        "the models are below everything that analyses them",
    ),
    (
        "matrices",
        &[
            "model", "numeric", "output", "study", "report", "command", "cli",
        ],
        "matrices knows no model",
    ),
    (
        "output/chart",
        &[
            "model", "numeric", "study", "report", "command", "cli", "speed",
        ],
        "chart knows no model and no physics",
    ),
    (
        "output/table",
        &["model", "numeric", "study", "report", "command", "cli"],
        "tables know no model",
    ),
    (
        "output/files",
        &[
            "model",
            "numeric",
            "study",
            "report",
            "command",
            "cli",
            "output/chart",
            "output/table",
        ],
        "files know no model and no format",
    ),
    (
        "output",
        &["study", "report", "command", "cli"],
        "output draws what it is given",
    ),
    (
        "study",
        &["report", "command", "cli"],
        "a study knows no case and no command line",
    ),
    (
        "command",
        &["report", "cli"],
        "the command line's arguments know no case",
    ),
    (
        "report/lang",
        &["model", "numeric", "study", "output", "command", "cli"],
        "the case language knows no quantity",
    ),
    (
        "report/reconstruct",
        &[
            "report/reproduce",
            "report/eval",
            "report/decl",
            "report/figures",
        ],
        "the reconstruction is arithmetic on bodies the case names",
    ),
    (
        "simulate",
        &["report", "study", "command", "cli", "response"],
        "the simulation knows the models, matrices and forces, no command line and no case",
    ),
    (
        "cycles/collocation",
        &[
            "model",
            "nonlinear",
            "numeric",
            "output",
            "study",
            "report",
            "command",
            "cli",
        ],
        "collocation knows only a vector field",
    ),
    (
        "cycles/continuation",
        &[
            "model",
            "nonlinear",
            "numeric",
            "output",
            "study",
            "report",
            "command",
            "cli",
        ],
        "continuation knows only a vector field",
    ),
    (
        "cycles/vehicle",
        &["output", "study", "report", "command", "cli"],
        "the cycles know no output, study, report or command line",
    ),
    (
        "cycles/parameter",
        &["output", "study", "report", "command", "cli"],
        "the cycles know no output, study, report or command line",
    ),
    (
        "cycles/view",
        &["study", "report", "command", "cli"],
        "the cycles' view draws what they computed: no study, report or command line",
    ),
    ("report", &["cli"], "the report does not run commands"),
];

#[test]
fn modules_import_only_what_the_architecture_allows() {
    let g = graph();
    let mut broken = Vec::new();
    for (m, deps) in &g {
        for (scope, forbidden, claim) in RULES {
            if !starts_with(m, scope) {
                continue;
            }
            for d in deps {
                if forbidden.iter().any(|f| starts_with(d, f)) {
                    broken.push(format!("{} imports {} ({claim})", name(m), name(d)));
                }
            }
        }
    }
    assert!(broken.is_empty(), "{}", broken.join("\n"));
    // The graph is read: the checks above see real edges.
    assert!(
        g[&vec!["report".to_string(), "eval".to_string()]]
            .contains(&vec!["report".to_string(), "decl".to_string()])
    );
}

/// A circle in `g`, if any (as the modules along it).
fn circle(g: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        n: &str,
        g: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for d in g.get(n).into_iter().flatten() {
            match state.get(d.as_str()) {
                Some(1) => {
                    let k = stack.iter().position(|s| s == d).expect("on the stack");
                    let mut c = stack[k..].to_vec();
                    c.push(d.clone());
                    return Some(c);
                }
                Some(_) => {}
                None => {
                    if let Some(c) = visit(d, g, state, stack) {
                        return Some(c);
                    }
                }
            }
        }
        stack.pop();
        state.insert(n.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for n in g.keys() {
        if !state.contains_key(n)
            && let Some(c) = visit(n, g, &mut state, &mut Vec::new())
        {
            return Some(c);
        }
    }
    None
}

#[test]
fn no_import_circle_between_files_or_folders() {
    let g = graph();
    let files: BTreeMap<String, BTreeSet<String>> = g
        .iter()
        .map(|(m, d)| (name(m), d.iter().map(name).collect()))
        .collect();
    if let Some(c) = circle(&files) {
        panic!("an import circle between files: {}", c.join(" → "));
    }
    // Folders (and the files at the top of src/): the first component.
    let top = |m: &Module| m.first().cloned().unwrap_or_else(|| "lib".into());
    let mut folders: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (m, deps) in &g {
        let e = folders.entry(top(m)).or_default();
        e.extend(deps.iter().map(top).filter(|d| *d != top(m)));
    }
    if let Some(c) = circle(&folders) {
        panic!("an import circle between folders: {}", c.join(" → "));
    }
}

/// String literals in code.
fn literals(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut chars = code.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '\'' {
            // A char literal ('"') or a lifetime: skip the quote and what follows it.
            if chars.peek() == Some(&'"') {
                chars.next();
            }
            continue;
        }
        if c != '"' {
            continue;
        }
        let mut s = String::new();
        while let Some(d) = chars.next() {
            match d {
                '\\' => {
                    if let Some(e) = chars.next() {
                        s.push(e);
                    }
                }
                '"' => break,
                _ => s.push(d),
            }
        }
        out.push(s);
    }
    out
}

/// Which model, set and values reproduce which of the report's statements and
/// figures is declared in src/report/cases.txt and nowhere else: no Rust source
/// names a built-in model or parameter set (the evaluator, the renderer, the
/// figure set and the reconstruction take them from the declarations).
#[test]
fn case_knowledge_is_only_in_the_declarations() {
    let mut names: BTreeSet<String> = BTreeSet::new();
    for m in railstab::model::models() {
        names.insert(m.name.clone());
        names.insert(m.name.split('/').next().unwrap_or(&m.name).to_string());
        names.extend(m.sets.iter().map(|s| s.name.clone()));
    }
    let mut found = Vec::new();
    for (m, code) in sources() {
        if starts_with(&m, "model") {
            continue; // the registry loads the models by name
        }
        for l in literals(&code) {
            if names.contains(&l) {
                found.push(format!("{} names `{l}`", name(&m)));
            }
        }
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
    // And the declarations do name them.
    let decls = railstab::report::decl::SOURCE;
    assert!(decls.contains("half_car_11dof") && decls.contains("table_3_1"));
}

/// No unit tests in the libraries' sources: their `[lib]` has `test = false`
/// (Cargo.toml, modelgen/Cargo.toml: one compilation of each library), so a test
/// there would never run. Unit tests live in tests/it/unit_*.rs and
/// modelgen/tests/unit.rs, through the public API.
#[test]
fn no_unit_tests_in_the_libraries() {
    fn walk(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        for e in std::fs::read_dir(dir).expect("read sources") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let mut files = Vec::new();
    walk(&root().join("src"), &mut files);
    walk(&root().join("modelgen").join("src"), &mut files);
    files.sort();
    let mut found = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).expect("read source");
        for (i, line) in text.lines().enumerate() {
            let l = line.trim_start();
            if l.starts_with("#[test]") || l.starts_with("#[cfg(test)]") {
                let rel = f.strip_prefix(root()).expect("under the root");
                found.push(format!("{}:{}", rel.display(), i + 1));
            }
        }
    }
    assert!(
        found.is_empty(),
        "unit tests in the libraries would not run (move them to tests/): {found:?}"
    );
}

/// The checks see what they look for: an import through a `use` tree, a path in
/// code, a circle, a literal.
#[test]
fn the_checks_see_violations() {
    let m = |s: &str| -> Module { s.split('/').map(str::to_string).collect() };
    let modules: BTreeSet<Module> = [m("numeric/track"), m("report/decl"), m("output/chart")]
        .into_iter()
        .collect();
    let code = code(
        "use crate::report::{decl::{Verdict, self}, x};\n// use crate::output::chart;\nfn f() { crate::output::chart::svg(); }\n#[cfg(test)]\nuse crate::numeric::track;\n",
    );
    let found = imports(&m("numeric/track"), &code, &modules);
    assert!(found.contains(&m("report/decl")) && found.contains(&m("output/chart")));
    assert!(!found.contains(&m("numeric/track")), "{found:?}");
    let g: BTreeMap<String, BTreeSet<String>> = [
        ("a".to_string(), ["b".to_string()].into_iter().collect()),
        ("b".to_string(), ["a".to_string()].into_iter().collect()),
    ]
    .into_iter()
    .collect();
    assert_eq!(circle(&g), Some(vec!["a".into(), "b".into(), "a".into()]));
    assert_eq!(
        literals(r#"let c = '"'; f("rbt", "a\"b")"#),
        ["rbt", "a\"b"]
    );
}

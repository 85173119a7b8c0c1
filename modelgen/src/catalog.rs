//! The description of a derived model that the runtime needs beside its
//! numeric kernels: names, units, parameter sets, the symbolic elements and the
//! bodies, as plain data.
//!
//! One [`ModelFile`] describes a model file and all its variants: what they
//! share (title, coordinates, parameters, sets, checks) is said once; each
//! [`VariantInfo`] holds only what differs (options, elements, bodies).
//! Parameter sets are described once per file that defines them
//! ([`SetFile`]), however many models include that file. The build writes
//! these as JSON (`generated/*.json`, one item a line, reviewable) and the
//! runtime reads them back with serde; a model file given at run time gets the
//! same description straight from the derivation.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::derive::Derived;
use crate::diag::{Diagnostic, Span};
use crate::expr::to_report_text;
use crate::listing::spell;
use crate::model::Model;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelFile {
    /// The model's name (`half_car_11dof`); a variant is `NAME/VARIANT`.
    pub name: String,
    pub title: String,
    /// Where the report gives the model.
    pub source: String,
    /// The model file, relative to the models directory.
    pub file: String,
    pub options: Vec<OptionInfo>,
    pub coordinates: Vec<CoordinateInfo>,
    /// The parameters any variant's matrices, body motions or checks use, in
    /// declaration order: the order kernels take their values in.
    pub parameters: Vec<ParameterInfo>,
    /// The files whose sets this model offers, in include order.
    pub set_files: Vec<String>,
    /// The sets offered (not partial), in declaration order.
    pub sets: Vec<String>,
    /// (parameter, value, source) a set that gives the parameter no value takes.
    pub defaults: Vec<(String, f64, String)>,
    pub checks: Vec<CheckInfo>,
    /// The model's static equilibrium (what its weights put on each wheelset).
    pub statics: Option<crate::statics::StaticsInfo>,
    /// The track inputs and the outputs (the same for every variant).
    pub response: crate::inputs::ResponseInfo,
    /// Each body's mass and moments of inertia, which must stay positive:
    /// (body, `mass` or `inertia yaw`…, the expression, the parameters in it).
    /// Their values follow the static equilibrium's in the checks kernel.
    pub inertias: Vec<(String, String, String, Vec<String>)>,
    /// The model as declared first, then each variant.
    pub variants: Vec<VariantInfo>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OptionInfo {
    pub name: String,
    pub doc: String,
    pub default_on: bool,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CoordinateInfo {
    pub name: String,
    pub unit: String,
    pub description: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ParameterInfo {
    /// The report's symbol in snake case (`f11`, `k_psi`, `w_app`).
    pub name: String,
    /// The report's symbol as printed (`f11`, `k_ψ`, `W_APP`).
    pub symbol: String,
    /// The report's unit (`lb*ft/rad`).
    pub unit: String,
    /// Exponents of lb, ft, s.
    pub dim: [i32; 3],
    pub rad: i32,
    pub description: String,
}

/// `parameter ≈ expected` within a relative tolerance; the expected value comes
/// from the model's `checks` kernel, in this order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CheckInfo {
    pub parameter: String,
    pub doc: String,
    pub within: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VariantInfo {
    /// `None` for the model as declared.
    pub name: Option<String>,
    pub doc: String,
    /// The options that are on.
    pub options_on: Vec<String>,
    /// The bodies with mass, in the model file's order (what `body_motion` numbers).
    pub bodies: Vec<String>,
    /// The model's parameters this variant does not use (their values are ignored).
    pub unused: Vec<String>,
    /// Every non-zero element, in the report's notation; for a variant, only
    /// those that differ from the model as declared (see [`VariantInfo::removed`]).
    pub elements: Vec<ElementInfo>,
    /// For a variant: the elements of the model as declared that are zero in it.
    pub removed: Vec<(char, usize, usize)>,
    /// The nonlinear elements (friction, clearance, saturating contact).
    #[serde(default, skip_serializing_if = "NonlinearInfo::is_empty")]
    pub nonlinear: NonlinearInfo,
}

/// A variant's nonlinear elements ([`crate::nonlinear`]): how many channels
/// and forces, and each element's law and where its channels, forces and
/// values start.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct NonlinearInfo {
    pub channels: usize,
    pub forces: usize,
    pub values: usize,
    pub elements: Vec<crate::nonlinear::ElementInfo>,
}

impl NonlinearInfo {
    pub fn is_empty(&self) -> bool {
        self.elements.is_empty()
    }
}

impl VariantInfo {
    /// Every non-zero element of this variant, given the model as declared.
    pub fn all_elements(&self, base: &VariantInfo) -> Vec<ElementInfo> {
        if self.name.is_none() {
            return self.elements.clone();
        }
        let mut all: std::collections::BTreeMap<(usize, usize, usize), ElementInfo> = base
            .elements
            .iter()
            .map(|e| (element_key(e), e.clone()))
            .collect();
        for (m, i, j) in &self.removed {
            all.remove(&(matrix_order(*m), *i, *j));
        }
        for e in &self.elements {
            all.insert(element_key(e), e.clone());
        }
        all.into_values().collect()
    }
}

fn matrix_order(m: char) -> usize {
    "MCK".find(m).unwrap_or(3)
}

fn element_key(e: &ElementInfo) -> (usize, usize, usize) {
    (matrix_order(e.0), e.1, e.2)
}

/// (matrix `M`, `C` or `K`, 0-based row, 0-based column, the expression in the
/// report's notation).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ElementInfo(pub char, pub usize, pub usize, pub String);

/// The sets one file defines, each as written (a set that starts from another
/// lists only its own values).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SetFile {
    /// Relative to the models directory.
    pub file: String,
    pub sets: Vec<SetInfo>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SetInfo {
    pub name: String,
    /// A base for other sets only.
    pub partial: bool,
    pub base: Option<String>,
    pub source: String,
    /// (parameter, value in the parameter's unit, the value's own source when
    /// it has one; otherwise the set's).
    pub values: Vec<(String, f64, Option<String>)>,
}

/// The description of `model` and its derived variants (`derived[0]` the model
/// as declared).
pub fn describe(model: &Model, derived: &[Derived]) -> ModelFile {
    let used = union_of_used(derived);
    let base = elements(model, &derived[0]);
    let mut set_files: Vec<String> = Vec::new();
    for s in &model.sets {
        if !set_files.contains(&s.file) {
            set_files.push(s.file.clone());
        }
    }
    ModelFile {
        name: model.name.clone(),
        title: model.title.clone(),
        source: model.source.clone(),
        file: model.file.clone(),
        options: model
            .options
            .iter()
            .map(|(name, on, doc)| OptionInfo {
                name: name.clone(),
                doc: doc.clone(),
                default_on: *on,
            })
            .collect(),
        coordinates: model
            .coords
            .iter()
            .map(|c| CoordinateInfo {
                name: c.name.clone(),
                unit: c.unit_text.clone(),
                description: c.doc.clone(),
            })
            .collect(),
        parameters: used
            .iter()
            .map(|&i| {
                let p = &model.params[i];
                ParameterInfo {
                    name: p.name.clone(),
                    symbol: p.symbol.clone(),
                    unit: p.unit_text.clone(),
                    dim: p.unit.dim,
                    rad: p.unit.rad,
                    description: p.doc.clone(),
                }
            })
            .collect(),
        set_files,
        sets: model
            .sets
            .iter()
            .filter(|s| !s.partial)
            .map(|s| s.name.clone())
            .collect(),
        defaults: model
            .defaults
            .iter()
            .filter(|(n, _)| used.iter().any(|&i| model.params[i].name == *n))
            .map(|(n, v)| (n.clone(), v.value, v.source.clone()))
            .collect(),
        checks: checks_used(model, &used)
            .map(|c| CheckInfo {
                parameter: model.params[c.param].name.clone(),
                doc: c.doc.clone(),
                within: c.within,
            })
            .collect(),
        statics: derived[0].statics.as_ref().map(|s| s.info.clone()),
        response: crate::inputs::describe(model),
        inertias: crate::physical::inertia_info(model),
        variants: derived
            .iter()
            .map(|d| VariantInfo {
                name: d.variant.clone(),
                doc: d
                    .variant
                    .as_ref()
                    .and_then(|v| model.variants.iter().find(|x| &x.name == v))
                    .map(|x| x.doc.clone())
                    .unwrap_or_default(),
                options_on: d.options_on.clone(),
                bodies: d.bodies.iter().map(|b| b.name.clone()).collect(),
                unused: used
                    .iter()
                    .filter(|i| !d.used_params.contains(i))
                    .map(|&i| model.params[i].name.clone())
                    .collect(),
                elements: elements(model, d)
                    .into_iter()
                    .filter(|e| d.variant.is_none() || !base.contains(e))
                    .collect(),
                removed: if d.variant.is_none() {
                    Vec::new()
                } else {
                    let own: std::collections::BTreeSet<(usize, usize, usize)> =
                        elements(model, d).iter().map(element_key).collect();
                    base.iter()
                        .filter(|e| !own.contains(&element_key(e)))
                        .map(|e| (e.0, e.1, e.2))
                        .collect()
                },
                nonlinear: NonlinearInfo {
                    channels: d.response.nonlinear.channels,
                    forces: d.response.nonlinear.forces,
                    values: d.response.nonlinear.values.len(),
                    elements: d.response.nonlinear.elements.clone(),
                },
            })
            .collect(),
    }
}

/// Every non-zero element of `d`, in the report's notation.
fn elements(model: &Model, d: &Derived) -> Vec<ElementInfo> {
    [('M', &d.m), ('C', &d.c), ('K', &d.k)]
        .iter()
        .flat_map(|(name, mat)| {
            mat.iter().map(|((i, j), e)| {
                ElementInfo(*name, *i, *j, to_report_text(e, &|s| spell(model, s)))
            })
        })
        .collect()
}

/// The parameters any variant uses, as indices into `model.params`, in
/// declaration order.
pub fn union_of_used(derived: &[Derived]) -> Vec<usize> {
    let mut used: Vec<usize> = derived
        .iter()
        .flat_map(|d| d.used_params.iter().copied())
        .collect();
    used.sort_unstable();
    used.dedup();
    used
}

/// The expressions a model's `checks` kernel evaluates, in order: each check's
/// expected value, the static equilibrium's ([`crate::statics::Statics::expressions`]),
/// then each body's inertias ([`crate::physical::inertias`]).
pub fn check_expressions(
    model: &Model,
    used: &[usize],
    derived: &[Derived],
) -> Vec<crate::expr::Expr> {
    checks_used(model, used)
        .map(|c| c.expected.clone())
        .chain(
            derived[0]
                .statics
                .iter()
                .flat_map(|s| s.expressions().cloned()),
        )
        .chain(
            crate::physical::inertias(model)
                .into_iter()
                .map(|(_, _, e)| e),
        )
        .collect()
}

/// The checks whose parameter is among `used`, in declaration order.
pub fn checks_used<'a>(
    model: &'a Model,
    used: &'a [usize],
) -> impl Iterator<Item = &'a crate::model::Check> + 'a {
    model.checks.iter().filter(|c| used.contains(&c.param))
}

/// The sets of `model`, grouped by the file that defines them, each as written.
pub fn set_files(model: &Model) -> Vec<SetFile> {
    let mut files: Vec<SetFile> = Vec::new();
    for s in &model.sets {
        let info = SetInfo {
            name: s.name.clone(),
            partial: s.partial,
            base: s.base.clone(),
            source: s.source.clone(),
            values: s
                .entries
                .iter()
                .map(|(n, v)| {
                    let own = (v.source != s.source).then(|| v.source.clone());
                    (n.clone(), v.value, own)
                })
                .collect(),
        };
        match files.iter_mut().find(|f| f.file == s.file) {
            Some(f) => f.sets.push(info),
            None => files.push(SetFile {
                file: s.file.clone(),
                sets: vec![info],
            }),
        }
    }
    files
}

/// Merges the set files of several models into one list, one entry per file in
/// name order. A file that two models read differently (a parameter declared
/// with another unit, say) is an error: a set file means one thing.
pub fn merge_set_files(all: &[(String, Vec<SetFile>)]) -> Result<Vec<SetFile>, Vec<Diagnostic>> {
    let mut out: BTreeMap<String, (SetFile, &str)> = BTreeMap::new();
    let mut diags = Vec::new();
    for (model_file, files) in all {
        for f in files {
            match out.get(&f.file) {
                None => {
                    out.insert(f.file.clone(), (f.clone(), model_file));
                }
                Some((prev, by)) if prev != f => diags.push(Diagnostic::new(
                    Span {
                        file: f.file.clone(),
                        line: 1,
                        col: 1,
                    },
                    format!("found the sets of this file read differently by {model_file} and by {by} (a parameter declared with another unit?), expected one reading"),
                )),
                Some(_) => {}
            }
        }
    }
    if diags.is_empty() {
        Ok(out.into_values().map(|(f, _)| f).collect())
    } else {
        Err(diags)
    }
}

/// The flattened values of set `name` of a model described by `info`, in
/// `info.parameters` order, each with its source: a set that starts from
/// another takes the other's values first. `None` when the set is unknown or
/// lacks a value for a parameter the model uses.
pub fn flatten(
    info: &ModelFile,
    files: &[SetFile],
    name: &str,
) -> Result<Vec<(f64, String)>, String> {
    let find = |n: &str| -> Option<&SetInfo> {
        info.set_files
            .iter()
            .filter_map(|f| files.iter().find(|x| &x.file == f))
            .flat_map(|f| f.sets.iter())
            .find(|s| s.name == n)
    };
    let mut chain = Vec::new();
    let mut next = Some(name.to_string());
    while let Some(n) = next {
        let s = find(&n).ok_or_else(|| format!("set `{n}` is not described"))?;
        if chain.len() > 64 {
            return Err(format!("set `{name}` starts from itself"));
        }
        next = s.base.clone();
        chain.push(s);
    }
    let mut values: BTreeMap<&str, (f64, String)> = info
        .defaults
        .iter()
        .map(|(n, v, src)| (n.as_str(), (*v, src.clone())))
        .collect();
    for s in chain.iter().rev() {
        for (p, v, src) in &s.values {
            values.insert(p, (*v, src.clone().unwrap_or_else(|| s.source.clone())));
        }
    }
    info.parameters
        .iter()
        .map(|p| {
            values
                .get(p.name.as_str())
                .cloned()
                .ok_or_else(|| format!("set `{name}` has no value for `{}`", p.name))
        })
        .collect()
}

/// The audit of one model against one transcribed table, as `railstab audit`
/// renders it: computed at build time, so the runtime runs no algebra.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Audit {
    pub model: String,
    /// The report's table, e.g. `C.1`.
    pub table: String,
    /// The transcription, relative to the repository root.
    pub transcription: String,
    /// Per row: the factor the derived row is multiplied by to stand as printed.
    pub row_scale: Vec<f64>,
    /// Per coordinate: -1 where the table measures it the other way.
    pub coordinate_sign: Vec<i8>,
    /// Runs of elements lost from this copy of the report.
    pub lost: Vec<String>,
    /// Known-discrepancy lines that no longer apply.
    pub stale: Vec<String>,
    pub elements: Vec<AuditElement>,
}

impl Audit {
    /// The number of elements of `status` (`match`, `mismatch`, …).
    pub fn count(&self, status: &str) -> usize {
        self.elements.iter().filter(|e| e.status == status).count()
    }

    /// Non-matching elements with no justification.
    pub fn unexplained(&self) -> impl Iterator<Item = &AuditElement> {
        self.elements
            .iter()
            .filter(|e| e.status != "match" && e.justification.is_none())
    }
}

/// One element of M, C or K, in either the derivation or the table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AuditElement {
    /// The report's name, e.g. `m11` or `k19,16`.
    pub name: String,
    pub matrix: char,
    /// 1-based row and column, as the report numbers them.
    pub i: usize,
    pub j: usize,
    /// `match`, `mismatch`, `derived only`, `appendix only` or `missing in source`.
    pub status: String,
    /// The derived element (after the row scale and coordinate sign), in the report's notation.
    pub derived: String,
    pub appendix: Option<String>,
    /// derived − table, for a mismatch.
    pub difference: Option<String>,
    /// The transcription's note on how the element was read.
    pub note: String,
    /// Why a non-matching element is accepted (a known discrepancy).
    pub justification: Option<String>,
}

/// The audit of `d` (the model as declared) against `table`.
pub fn audit(
    model: &Model,
    d: &Derived,
    table: &crate::appendix::Table,
    file: &str,
    cmp: &crate::appendix::Comparison,
) -> Audit {
    use crate::appendix::Status;
    use crate::listing::element_name;
    let text = |e: &crate::expr::Expr| to_report_text(e, &|s| spell(model, s));
    Audit {
        model: d.name.clone(),
        table: table.name.clone(),
        transcription: file.to_string(),
        row_scale: cmp.row_scale.iter().map(|r| r.to_f64()).collect(),
        coordinate_sign: cmp.coordinate_sign.clone(),
        lost: table
            .lost
            .iter()
            .map(|(x, y)| {
                format!(
                    "{} .. {}",
                    element_name(x.0, x.1, x.2),
                    element_name(y.0, y.1, y.2)
                )
            })
            .collect(),
        stale: cmp.stale.clone(),
        elements: cmp
            .elements
            .iter()
            .map(|e| AuditElement {
                name: element_name(e.matrix, e.row, e.col),
                matrix: e.matrix,
                i: e.row + 1,
                j: e.col + 1,
                status: e.status.as_str().to_string(),
                derived: text(&e.derived),
                appendix: e.appendix.as_ref().map(text),
                difference: e
                    .appendix
                    .as_ref()
                    .filter(|_| e.status == Status::Mismatch)
                    .map(|x| text(&e.derived.sub(x))),
                note: e.note.clone(),
                justification: e.justification.clone(),
            })
            .collect(),
    }
}

/// JSON as the generated files hold it: one record a line (an element, a
/// parameter, a set value: a container whose items are all scalars, or tiny
/// arrays of them, stands on one line however long), other containers on one
/// line when that line is short and otherwise one item a line, indented; keys
/// sorted. Stable, diffable, and read back exactly (shortest round-trip floats).
pub fn to_json<T: Serialize>(value: &T) -> String {
    let v = serde_json::to_value(value).expect("catalog types serialize");
    let mut out = String::new();
    write_json(&v, 0, &mut out);
    out.push('\n');
    out
}

fn is_record(v: &serde_json::Value) -> bool {
    use serde_json::Value;
    let small_scalars = |c: &Value| match c {
        Value::Array(a) => {
            a.iter().all(|x| !x.is_array() && !x.is_object())
                && serde_json::to_string(c).is_ok_and(|s| s.len() <= 30)
        }
        Value::Object(_) => false,
        _ => true,
    };
    match v {
        Value::Array(a) => a.iter().all(small_scalars),
        Value::Object(m) => m.values().all(small_scalars),
        _ => true,
    }
}

fn write_json(v: &serde_json::Value, depth: usize, out: &mut String) {
    use serde_json::Value;
    let compact = serde_json::to_string(v).expect("serializes");
    if compact.len() + 2 * depth <= 100 || is_record(v) {
        out.push_str(&compact);
        return;
    }
    let pad = "  ".repeat(depth + 1);
    match v {
        Value::Array(items) => {
            out.push_str("[\n");
            for (i, item) in items.iter().enumerate() {
                out.push_str(&pad);
                write_json(item, depth + 1, out);
                out.push_str(if i + 1 < items.len() { ",\n" } else { "\n" });
            }
            out.push_str(&"  ".repeat(depth));
            out.push(']');
        }
        Value::Object(map) => {
            out.push_str("{\n");
            for (i, (k, item)) in map.iter().enumerate() {
                out.push_str(&pad);
                out.push_str(&serde_json::to_string(k).expect("key"));
                out.push_str(": ");
                write_json(item, depth + 1, out);
                out.push_str(if i + 1 < map.len() { ",\n" } else { "\n" });
            }
            out.push_str(&"  ".repeat(depth));
            out.push('}');
        }
        _ => out.push_str(&compact),
    }
}

//! The vehicle models at run time: each model (or variant) with its
//! description and the kernels that evaluate its matrices. This module only
//! describes and evaluates; it knows no equation: every matrix element comes
//! from a kernel the generator derived from a model file (the compiled-in
//! code of `builtin`).

pub mod builtin;
pub mod file;
pub mod lateral;
pub mod params;

use std::borrow::Cow;
use std::fmt;
use std::sync::Arc;

use modelgen::catalog::{ModelFile, SetFile};
use modelgen::partials::Partials;

use crate::Error;
use crate::matrices::{Layout, Matrices, Split};

pub use modelgen::catalog::{
    CheckInfo as Check, CoordinateInfo as Coordinate, ParameterInfo as Parameter,
};

/// A derived model (or a variant of one) with its description and kernels.
pub struct Model {
    /// `wheelset_3dof`, or `wheelset_3dof/consistent` for a variant.
    pub name: String,
    pub title: String,
    /// Where the report gives the model.
    pub source: String,
    /// The model file, relative to the repository root.
    pub file: String,
    pub variant: Option<Variant>,
    pub options: Vec<ModelOption>,
    pub coordinates: Vec<Coordinate>,
    /// The parameters the model's kernels take, in declaration order (the same
    /// for every variant of a model file).
    pub parameters: Vec<Parameter>,
    /// Per parameter: whether this variant's matrices, motions or checks use it
    /// (a variant may drop a term the model as declared has).
    pub used: Vec<bool>,
    pub sets: Vec<ParamSet>,
    /// Every non-zero symbolic element, in the report's notation.
    pub elements: Vec<Element>,
    /// The Appendix-style listing.
    pub listing: Cow<'static, str>,
    /// Consistency relations between parameters (e.g. the axle load and the
    /// masses); the expected values come from [`Model::expected`].
    pub checks: Vec<Check>,
    /// The model's static equilibrium: its coefficients follow the checks'
    /// expected values in [`Model::expected_checks`].
    pub statics: Option<modelgen::statics::StaticsInfo>,
    /// Each body's mass and moments of inertia: (body, what, expression, parameters);
    /// their values follow the static equilibrium's in [`Model::expected_checks`].
    pub inertias: Vec<(String, String, String, Vec<String>)>,
    /// The bodies with mass, in the model file's order.
    pub bodies: Vec<String>,
    /// The track inputs and the outputs of the response ([`crate::response`]).
    pub response: modelgen::inputs::ResponseInfo,
    /// The nonlinear elements (friction, clearance, saturating contact) of this variant.
    pub nonlinear: modelgen::catalog::NonlinearInfo,
    kernel: Kernel,
}

/// How a model's numbers are computed.
#[derive(Clone)]
pub enum Kernel {
    /// Generated Rust, compiled in (the built-in models).
    Builtin {
        layout: Arc<Layout>,
        split: SplitFn,
        body_motion: MotionFn,
        checks: ChecksFn,
        /// The response to the track: its layout and kernel.
        response: (Arc<ResponseLayout>, SplitFn),
    },
    /// The same derivation as flat programs, for a model file given at run time.
    Interpreted {
        layout: Arc<Layout>,
        program: Arc<modelgen::program::Program>,
        response: (Arc<ResponseLayout>, Arc<modelgen::program::Program>),
        partials: Arc<Partials>,
    },
}

/// Where the values of a model's response to the track go
/// (`modelgen::inputs::Layout`, its distinct values computed by the kernel).
#[derive(Clone, Debug, PartialEq)]
pub struct ResponseLayout {
    /// (letter, power of V, number of entries): B0, B1, B2 ('F', 'G', 'H'),
    /// Y0, Y1, Y2 ('P', 'Q', 'R'), positions ('L').
    pub parts: Vec<(char, i32, usize)>,
    pub index: Vec<u32>,
    /// k ≥ 1: the k-th distinct value; −k: its negative.
    pub value: Vec<i32>,
    /// How many distinct values the kernel writes.
    pub distinct: usize,
}

impl ResponseLayout {
    pub fn new(parts: &[(char, i32, usize)], index: &[u32], value: &[i32]) -> ResponseLayout {
        ResponseLayout {
            parts: parts.to_vec(),
            index: index.to_vec(),
            value: value.to_vec(),
            distinct: value
                .iter()
                .map(|v| v.unsigned_abs() as usize)
                .max()
                .unwrap_or(0),
        }
    }
}

impl ResponseLayout {
    /// Every entry as (letter, power of V, index, value) for the kernel's
    /// distinct values `x` (each entry ±one of them).
    pub fn entries<'a>(
        &'a self,
        x: &'a [f64],
    ) -> impl Iterator<Item = (char, i32, usize, f64)> + 'a {
        self.parts
            .iter()
            .flat_map(|&(letter, p, count)| std::iter::repeat_n((letter, p), count))
            .zip(self.index.iter().zip(&self.value))
            .map(move |((letter, p), (&idx, &v))| {
                let val = x[v.unsigned_abs() as usize - 1];
                (letter, p, idx as usize, if v < 0 { -val } else { val })
            })
    }
}

impl Kernel {
    /// The interpreter of `program`, of `response` (its response to the track), and
    /// the same derivation's terms (`partials`) for its parameter derivatives.
    pub fn interpreted(
        program: modelgen::program::Program,
        response: (modelgen::inputs::Layout, modelgen::program::Program),
        partials: Partials,
    ) -> Kernel {
        let layout = |p: &modelgen::program::Program| {
            Arc::new(Layout {
                n: p.n,
                parts: p.parts.clone(),
                index: p.index.clone(),
            })
        };
        Kernel::Interpreted {
            layout: layout(&program),
            program: Arc::new(program),
            response: (
                Arc::new(ResponseLayout::new(
                    &response.0.parts,
                    &response.0.index,
                    &response.0.value,
                )),
                Arc::new(response.1),
            ),
            partials: Arc::new(partials),
        }
    }
}

/// Writes the value of each non-zero part of each element (in the layout's
/// order) for parameter values in `Model::parameters` order.
pub type SplitFn = fn(&[f64], &mut [f64]);
/// Calls `out(body, component, coordinate, coefficient)` for every term of each
/// body's displacement; components are lateral, vertical, longitudinal, spin, yaw, roll.
pub type MotionFn = fn(&[f64], &mut dyn FnMut(usize, usize, usize, f64));
/// The expected value of each check.
pub type ChecksFn = fn(&[f64]) -> Vec<f64>;

impl fmt::Debug for Model {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Model").field("name", &self.name).finish()
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct Variant {
    pub name: String,
    pub doc: String,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ModelOption {
    pub name: String,
    pub doc: String,
    pub on: bool,
}

#[derive(Clone, Debug, PartialEq)]
pub struct ParamSet {
    pub name: String,
    pub base: Option<String>,
    pub source: String,
    /// One value per parameter, in `Model::parameters` order, in the parameter's unit.
    pub values: Vec<SetValue>,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SetValue {
    pub value: f64,
    pub source: String,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Element {
    /// 'M', 'C' or 'K'.
    pub matrix: char,
    pub row: usize,
    pub col: usize,
    pub text: String,
}

impl Model {
    pub fn n(&self) -> usize {
        self.coordinates.len()
    }
    pub fn set(&self, name: &str) -> Option<&ParamSet> {
        self.sets.iter().find(|s| s.name == name)
    }
    pub fn parameter_index(&self, name: &str) -> Option<usize> {
        self.parameters.iter().position(|p| p.name == name)
    }
    /// The index of parameter `name` if this variant uses it.
    pub fn used_index(&self, name: &str) -> Option<usize> {
        self.parameter_index(name).filter(|&i| self.used[i])
    }
    /// The parameters this variant uses, with their indices.
    pub fn used_parameters(&self) -> impl Iterator<Item = (usize, &Parameter)> {
        self.parameters
            .iter()
            .enumerate()
            .filter(|(i, _)| self.used[*i])
    }

    /// M, C, K split by powers of the speed, for parameter values in
    /// `parameters` order.
    ///
    /// With nonlinear elements these are the linearised matrices: the
    /// generated ones (the linear elements) plus each nonlinear element's
    /// linear stand-in ([`crate::nonlinear::Elements::linear_equivalents`]),
    /// which every analysis sees; a parameter set under which a law cannot
    /// act leaves the generated matrices alone (the simulation reports it).
    pub fn split(&self, values: &[f64]) -> Split {
        let split = self.generated_split(values);
        if self.nonlinear.is_empty() {
            return split;
        }
        let Ok(elements) = self.nonlinear_elements(values) else {
            return split;
        };
        let extra = elements.linear_equivalents();
        if extra.is_empty() {
            return split;
        }
        let mut parts = split.parts();
        for (key, add) in extra {
            let part = parts.entry(key).or_insert_with(|| vec![0.0; add.len()]);
            for (x, a) in part.iter_mut().zip(add) {
                *x += a;
            }
        }
        Split::from_parts(self.n(), &parts)
    }

    /// M, C, K of the linear elements only, as generated (no nonlinear
    /// element's stand-in): what a simulation integrates beside the forces of
    /// [`Model::nonlinear_elements`].
    pub fn generated_split(&self, values: &[f64]) -> Split {
        let layout = match &self.kernel {
            Kernel::Builtin { layout, .. } | Kernel::Interpreted { layout, .. } => layout.clone(),
        };
        let mut x = vec![0.0; layout.len()];
        match &self.kernel {
            Kernel::Builtin { split, .. } => split(values, &mut x),
            Kernel::Interpreted { program, .. } => program.split(values, &mut x),
        }
        Split { layout, values: x }
    }

    /// The nonlinear elements at `values` (none for a linear model).
    pub fn nonlinear_elements(&self, values: &[f64]) -> Result<crate::nonlinear::Elements, Error> {
        let (layout, x) = self.response_values(values);
        crate::nonlinear::Elements::new(
            &self.nonlinear,
            self.n(),
            self.response.inputs.len(),
            layout.entries(&x),
        )
        .map_err(|e| e.at(format!("model {}", self.name)))
    }

    /// M, C, K at `speed` (ft/s).
    pub fn matrices(&self, values: &[f64], speed: f64) -> Matrices {
        self.split(values).at(speed)
    }

    /// M, C, K at `speed` (ft/s) into `m`, `c`, `k` (row-major n × n).
    pub fn assemble(
        &self,
        values: &[f64],
        speed: f64,
        m: &mut [f64],
        c: &mut [f64],
        k: &mut [f64],
    ) {
        self.split(values).write_at(speed, m, c, k);
    }

    /// How the bodies move: see [`MotionFn`].
    pub fn body_motion(&self, values: &[f64], out: &mut dyn FnMut(usize, usize, usize, f64)) {
        match &self.kernel {
            Kernel::Builtin { body_motion, .. } => body_motion(values, out),
            Kernel::Interpreted { program, .. } => program.body_motion(values, out),
        }
    }

    /// The expected value of each of `checks` at `values`.
    pub fn expected_checks(&self, values: &[f64]) -> Vec<f64> {
        match &self.kernel {
            Kernel::Builtin { checks, .. } => checks(values),
            Kernel::Interpreted { program, .. } => program.checks(values),
        }
    }

    /// The distinct values of the response to the track (B0, B1, B2, Y0, Y1,
    /// Y2 split by powers of V, the contacts' positions) and where they go, for
    /// parameter values in `parameters` order.
    pub fn response_values(&self, values: &[f64]) -> (Arc<ResponseLayout>, Vec<f64>) {
        match &self.kernel {
            Kernel::Builtin { response, .. } => {
                let mut x = vec![0.0; response.0.distinct];
                (response.1)(values, &mut x);
                (response.0.clone(), x)
            }
            Kernel::Interpreted { response, .. } => {
                let mut x = vec![0.0; response.0.distinct];
                response.1.split(values, &mut x);
                (response.0.clone(), x)
            }
        }
    }

    /// Where the bodies' inertias start in [`Model::expected_checks`].
    pub fn inertias_start(&self) -> usize {
        self.checks.len()
            + self.statics.as_ref().map_or(0, |s| {
                s.a.len() + s.rows.len() + s.loads.len() + s.preloads.len()
            })
    }

    /// The element parts as terms, for exact parameter derivatives (the
    /// generator's `<model>.partials.txt` for a built-in model, the run-time
    /// derivation's for a model file).
    pub fn partials(&self) -> Result<&Partials, Error> {
        let p: &Partials = match &self.kernel {
            Kernel::Builtin { .. } => builtin::partials(&self.name).ok_or_else(|| {
                Error::new(format!("model {}: no partials were generated", self.name))
            })?,
            Kernel::Interpreted { partials, .. } => partials,
        };
        let layout = self.layout();
        if p.parts != layout.parts || p.index != layout.index || p.params != self.parameters.len() {
            return Err(Error::new(format!(
                "model {}: the generated partials do not match its kernels' layout",
                self.name
            )));
        }
        Ok(p)
    }

    fn layout(&self) -> &Arc<Layout> {
        match &self.kernel {
            Kernel::Builtin { layout, .. } | Kernel::Interpreted { layout, .. } => layout,
        }
    }

    /// ∂M/∂p, ∂C/∂p, ∂K/∂p for every parameter p (in `parameters` order), each
    /// split by powers of V like the matrices ([`Split`], the same layout; an
    /// unused parameter's is all zero), exact: see `modelgen::partials`.
    pub fn derivatives(&self, values: &[f64]) -> Result<Vec<Split>, Error> {
        if !self.nonlinear.is_empty() {
            return Err(Error::new(format!(
                "model {}: the exact derivatives are of the generated matrices, and this variant's linear matrices also hold its nonlinear elements' stand-ins (friction's equivalent damping); take the sensitivities of the linear model instead",
                self.name
            )));
        }
        let p = self.partials()?;
        let layout = self.layout();
        Ok(p.derivatives(values)
            .into_iter()
            .map(|sparse| {
                let mut x = vec![0.0; layout.len()];
                for (i, d) in sparse {
                    x[i] = d;
                }
                Split {
                    layout: layout.clone(),
                    values: x,
                }
            })
            .collect())
    }

    /// Whether the model's matrices come from generated code (not an interpreter).
    pub fn is_builtin(&self) -> bool {
        matches!(self.kernel, Kernel::Builtin { .. })
    }
}

/// The models a description holds (the model, then each variant), with their
/// sets flattened from `sets` and the kernels and listings given per variant;
/// `file` is the model file as users see it.
pub fn from_description(
    desc: &ModelFile,
    sets: &[SetFile],
    file: &str,
    variants: Vec<(Cow<'static, str>, Kernel)>,
) -> Result<Vec<Model>, Error> {
    if variants.len() != desc.variants.len() {
        return Err(Error::new(format!(
            "model {}: {} kernels for {} variants",
            desc.name,
            variants.len(),
            desc.variants.len()
        )));
    }
    let flat: Vec<ParamSet> = desc
        .sets
        .iter()
        .map(|name| {
            let values = modelgen::catalog::flatten(desc, sets, name)
                .map_err(|e| Error::new(format!("model {}: {e}", desc.name)))?;
            let info = desc
                .set_files
                .iter()
                .filter_map(|f| sets.iter().find(|x| &x.file == f))
                .flat_map(|f| f.sets.iter())
                .find(|s| &s.name == name)
                .expect("flatten found it");
            Ok(ParamSet {
                name: name.clone(),
                base: info.base.clone(),
                source: info.source.clone(),
                values: values
                    .into_iter()
                    .map(|(value, source)| SetValue { value, source })
                    .collect(),
            })
        })
        .collect::<Result<_, Error>>()?;
    Ok(desc
        .variants
        .iter()
        .zip(variants)
        .map(|(v, (listing, kernel))| Model {
            name: match &v.name {
                Some(n) => format!("{}/{n}", desc.name),
                None => desc.name.clone(),
            },
            title: desc.title.clone(),
            source: desc.source.clone(),
            file: file.to_string(),
            variant: v.name.as_ref().map(|n| Variant {
                name: n.clone(),
                doc: v.doc.clone(),
            }),
            options: desc
                .options
                .iter()
                .map(|o| ModelOption {
                    name: o.name.clone(),
                    doc: o.doc.clone(),
                    on: v.options_on.contains(&o.name),
                })
                .collect(),
            coordinates: desc.coordinates.clone(),
            parameters: desc.parameters.clone(),
            used: desc
                .parameters
                .iter()
                .map(|p| !v.unused.contains(&p.name))
                .collect(),
            sets: flat.clone(),
            elements: v
                .all_elements(&desc.variants[0])
                .iter()
                .map(|e| Element {
                    matrix: e.0,
                    row: e.1,
                    col: e.2,
                    text: e.3.clone(),
                })
                .collect(),
            listing,
            checks: desc.checks.clone(),
            statics: desc.statics.clone(),
            inertias: desc.inertias.clone(),
            bodies: v.bodies.clone(),
            response: desc.response.clone(),
            nonlinear: v.nonlinear.clone(),
            kernel,
        })
        .collect())
}

/// Every built-in model, in file-name order, each variant after its model.
pub fn models() -> &'static [Model] {
    builtin::models()
}

/// Looks a model up by name; the error names it and lists the models there are.
pub fn find(name: &str) -> Result<&'static Model, Error> {
    models().iter().find(|m| m.name == name).ok_or_else(|| {
        let names: Vec<&str> = models().iter().map(|m| m.name.as_str()).collect();
        Error::new(format!(
            "unknown model `{name}` (built-in models: {})",
            names.join(", ")
        ))
    })
}

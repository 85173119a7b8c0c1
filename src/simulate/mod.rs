//! Time-domain simulation of a model from its generated matrices:
//!
//! ```text
//! M(V) q̈ + C(V) q̇ + K(V) q + f(V, q, q̇) = 0
//! ```
//!
//! M, C, K are the model's matrices split by powers of V (the linear
//! elements), f the generalised force of its nonlinear elements
//! ([`crate::nonlinear::Forces`]; [`forces_of`] is where a model's own
//! elements come in). The speed is constant or a ramp linear in time
//! ([`Speed`]); the first-order system is [`System`].
//!
//! # The integrator
//!
//! RADAU5 (Hairer and Wanner, *Solving Ordinary Differential Equations II*,
//! 2nd ed., Springer 1996, IV.8): the 3-stage Radau IIA collocation method of
//! order 5, implicit and L-stable, with embedded error control and the
//! collocation polynomial as dense output, from the `differential-equations`
//! crate (0.7; default features off, so its state is a `Vec<f64>` and it
//! brings in no linear-algebra crate of its own: its `simba` 0.10 is the one
//! nalgebra 0.35 already uses). Why this one:
//!
//! - **Stiffness.** These models are stiff before any nonlinear element: at
//!   20 mph the creep forces give real eigenvalues to −3700 s⁻¹, and the
//!   wheelsets' torsion modes ring at 410 Hz, while hunting is 1 to 10 Hz. An
//!   explicit method runs at its stability limit there (steps of about 1.6 ms
//!   for DOP853 where accuracy alone allows 10 ms), and regularised friction
//!   and clearance laws, steep by construction, make it worse. An L-stable
//!   implicit method takes the steps that accuracy asks for. (The steps are
//!   capped at the output step, below: on the linear models that cap, not
//!   stability, binds; the steep force laws are where it matters.)
//! - **No second nalgebra.** `ode_solvers` (0.6.2, the newest; DOPRI5 and
//!   DOP853 after Hairer's codes) was evaluated first: it needs nalgebra 0.34
//!   and simba 0.9 beside the project's nalgebra 0.35 and simba 0.10: 45 s of
//!   new compile units in a release build, against 12.5 s for
//!   `differential-equations` (README, "Simulation", says how measured).
//! - **Not the explicit methods of `differential-equations`:** its
//!   Dormand–Prince codes stop with a "stiffness detected" error after 15
//!   detections (tested every 100 steps, the count reset only when a test
//!   finds no derivative change at all): a run at the stability limit ends
//!   there (read in its source, not run here).
//!
//! The Jacobian is exact for a linear model ([[0, I], −M⁻¹[K | C]] at the
//! speed of the moment), by forward differences with nonlinear forces.
//!
//! Two defects of `differential-equations` 0.7's RADAU5 are worked around
//! here: it starts its first Newton iteration from `State::zeros()`, empty
//! for a dynamically sized state (the state type `Y` here has the run's
//! length), and it may keep the Newton matrices of a longer step when it
//! rejects one (Hairer's code factors them anew), so that a cascade of
//! rejections on stale matrices ends in a step-size underflow (a falling ramp
//! through the stiff start did, at 0.016 s): a rejected step is retried by a
//! new method at the same state.
//!
//! # Output
//!
//! Samples at exactly k · `output_step` (k = 0, 1, …, up to the duration),
//! from the accepted steps' collocation polynomials. Steps are at most the
//! output step: the collocation polynomial is of order 3 between the steps'
//! ends, and at the 70 ms steps the tolerance alone allows on the 11-DOF car
//! its samples were 10⁻³ off; at 2 ms they are as good as the steps.
//! Tolerances: `rtol` relative, and `atol` = `rtol` × 10⁻³ × the largest
//! initial displacement or rate (so a linear run scaled by any factor gives
//! the same history scaled: the results do not depend on the disturbance's
//! units).

mod system;
pub mod view;

use std::io::IsTerminal as _;

use differential_equations::prelude::{ImplicitRungeKutta, Interpolation, Matrix, ODE};
use differential_equations::traits::State;

use crate::Error;
use crate::model::Model;
use crate::nonlinear::{Forces, NoForces};
use crate::speed::fps_to_mph;

pub use system::System;

/// The nonlinear elements' forces of `model` at `values` (its laws less their
/// linear stand-ins, which `Model::split` holds: see `crate::nonlinear`), with
/// the contact geometry `geometry` in every saturating contact when given;
/// `NoForces` for a linear model. A law that cannot act at these values
/// (a friction's amplitude zero, a negative clearance) is an error naming it.
pub fn forces_of(
    model: &Model,
    values: &[f64],
    geometry: Option<crate::nonlinear::ContactTable>,
    regularisation: f64,
) -> Result<Box<dyn Forces>, Error> {
    if model.nonlinear.is_empty() {
        if geometry.is_some() {
            return Err(Error::new(format!(
                "model {} has no saturating contact for a contact geometry to act in (its variant `nonlinear`, where there is one, has)",
                model.name
            )));
        }
        return Ok(Box::new(NoForces));
    }
    let mut elements = model.nonlinear_elements(values)?;
    elements.geometry = geometry;
    elements.regularisation = regularisation;
    Ok(Box::new(elements))
}

/// The speed during a run (ft/s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Speed {
    Constant(f64),
    /// From `from` to `to`, linear in time over `over` seconds, then `to`.
    Ramp {
        from: f64,
        to: f64,
        over: f64,
    },
}

impl Speed {
    /// The speed at time `t` (s).
    pub fn at(&self, t: f64) -> f64 {
        match *self {
            Speed::Constant(v) => v,
            Speed::Ramp { from, to, over } => {
                let s = (t / over).clamp(0.0, 1.0);
                from + (to - from) * s
            }
        }
    }

    /// The lowest and the highest speed of the run.
    pub fn ends(&self) -> [f64; 2] {
        match *self {
            Speed::Constant(v) => [v, v],
            Speed::Ramp { from, to, .. } => [from.min(to), from.max(to)],
        }
    }
}

/// How long, how finely, how accurately.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Seconds simulated (from t = 0).
    pub duration: f64,
    /// Seconds between output samples.
    pub output_step: f64,
    /// The integrator's relative tolerance.
    pub rtol: f64,
    /// A progress bar on stderr when it is a terminal.
    pub progress: bool,
    /// The wheel and rail profiles' contact geometry for the saturating
    /// contacts (none: their linear geometry, λ1 and Δ1).
    pub geometry: Option<crate::nonlinear::ContactTable>,
    /// The friction laws' regularisation ε (`crate::nonlinear::FRICTION_REGULARISATION`).
    pub regularisation: f64,
}

impl Options {
    /// The default output step: 2 ms, ten samples a cycle at 50 Hz.
    pub const OUTPUT_STEP: f64 = 0.002;
    /// The default relative tolerance.
    pub const RTOL: f64 = 1e-8;
}

/// What the integrator did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Steps {
    pub accepted: usize,
    pub rejected: usize,
    /// Evaluations of the right-hand side (those of the Jacobian's forward
    /// differences included).
    pub evaluations: usize,
    pub jacobians: usize,
}

/// A simulated history: samples at k · output step.
#[derive(Clone, Debug, PartialEq)]
pub struct History {
    pub time: Vec<f64>,
    /// The speed at each sample (ft/s).
    pub speed: Vec<f64>,
    /// The displacements at each sample (n each, report units).
    pub q: Vec<Vec<f64>>,
    /// The rates at each sample.
    pub qdot: Vec<Vec<f64>>,
    pub steps: Steps,
}

/// An initial displacement `NAME=VALUE` or rate `NAME'=VALUE` (report units:
/// ft, rad; per second for rates).
#[derive(Clone, Debug, PartialEq)]
pub struct Initial {
    pub coordinate: String,
    pub rate: bool,
    pub value: f64,
}

impl Initial {
    pub fn parse(text: &str) -> Result<Initial, Error> {
        let bad = || {
            Error::new(format!(
                "malformed --initial `{text}` (expected COORD=VALUE or COORD'=VALUE in ft, rad (per second for a rate), e.g. x_w1=0.01)"
            ))
        };
        let (name, value) = text.split_once('=').ok_or_else(bad)?;
        let name = name.trim();
        let (name, rate) = match name.strip_suffix('\'') {
            Some(n) => (n.trim_end(), true),
            None => (name, false),
        };
        let value: f64 = value.trim().parse().map_err(|_| bad())?;
        if name.is_empty() || !value.is_finite() {
            return Err(bad());
        }
        Ok(Initial {
            coordinate: name.to_string(),
            rate,
            value,
        })
    }

    /// How it was written.
    pub fn as_argument(&self) -> String {
        format!(
            "{}{}={}",
            self.coordinate,
            if self.rate { "'" } else { "" },
            self.value
        )
    }
}

/// The initial state y = (q, q̇) of `model` from `initial` (zero elsewhere):
/// an unknown coordinate, or one given twice, is an error naming it.
pub fn initial_state(model: &Model, initial: &[Initial]) -> Result<Vec<f64>, Error> {
    let n = model.n();
    let mut y = vec![0.0; 2 * n];
    let mut given: Vec<Option<&Initial>> = vec![None; 2 * n];
    for i in initial {
        let k = model
            .coordinates
            .iter()
            .position(|c| c.name == i.coordinate)
            .ok_or_else(|| {
                let names: Vec<&str> = model.coordinates.iter().map(|c| c.name.as_str()).collect();
                Error::new(format!(
                    "unknown coordinate `{}` in --initial `{}` (model {} has {})",
                    i.coordinate,
                    i.as_argument(),
                    model.name,
                    names.join(", ")
                ))
            })?;
        let k = if i.rate { n + k } else { k };
        if let Some(first) = given[k] {
            return Err(Error::new(format!(
                "--initial gives {} twice (`{}` and `{}`)",
                i.coordinate,
                first.as_argument(),
                i.as_argument()
            )));
        }
        given[k] = Some(i);
        y[k] = i.value;
    }
    Ok(y)
}

/// Checks the options: a positive, finite duration and output step, no more
/// than 10⁷ samples, a tolerance in (0, 0.01].
pub fn check(options: &Options) -> Result<(), Error> {
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if !positive(options.duration) {
        return Err(Error::new(format!(
            "--duration {} is not a positive number of seconds",
            options.duration
        )));
    }
    if !positive(options.output_step) {
        return Err(Error::new(format!(
            "--output-step {} is not a positive number of seconds",
            options.output_step
        )));
    }
    if options.duration / options.output_step > 1e7 {
        return Err(Error::new(format!(
            "--duration {} s at --output-step {} s is more than 10^7 samples",
            options.duration, options.output_step
        )));
    }
    if !(options.rtol > 0.0 && options.rtol <= 1e-2) {
        return Err(Error::new(format!(
            "--tolerance {} is not in (0, 0.01]",
            options.rtol
        )));
    }
    Ok(())
}

thread_local! {
    /// The state's length in the run on this thread ([`Y::zeros`]).
    static DIM: std::cell::Cell<usize> = const { std::cell::Cell::new(0) };
}

/// The integrator's state: a `Vec<f64>` whose `zeros()` has the run's length.
/// `differential-equations` 0.7's RADAU5 starts its first Newton iteration
/// from `State::zeros()`, which for `Vec` (a dynamically sized state) is
/// empty, and then panics on the length mismatch; a run sets the length
/// here for its thread (runs on other threads have their own).
#[derive(Clone, Debug, PartialEq)]
struct Y(Vec<f64>);

impl State<f64> for Y {
    fn len(&self) -> usize {
        self.0.len()
    }
    fn get_component(&self, i: usize) -> f64 {
        self.0[i]
    }
    fn set_component(&mut self, i: usize, value: f64) {
        self.0[i] = value;
    }
    fn map_components_mut<F: FnMut(usize, &mut f64)>(&mut self, mut f: F) {
        for (i, x) in self.0.iter_mut().enumerate() {
            f(i, x);
        }
    }
    fn zeros_like(&self) -> Y {
        Y(vec![0.0; self.0.len()])
    }
    fn zeros() -> Y {
        Y(vec![0.0; DIM.with(|d| d.get())])
    }
    fn mul_add_assign(&mut self, alpha: f64, other: &Y) {
        self.0
            .iter_mut()
            .zip(&other.0)
            .for_each(|(s, o)| *s += alpha * o);
    }
    fn scale_mut(&mut self, alpha: f64) {
        self.0.iter_mut().for_each(|s| *s *= alpha);
    }
}

/// The ODE as the integrator sees it.
struct Rhs<'a> {
    system: &'a System<'a>,
}

impl ODE<f64, Y> for Rhs<'_> {
    fn diff(&self, t: f64, y: &Y, dydt: &mut Y) {
        self.system.derivative(t, &y.0, &mut dydt.0);
    }

    fn jacobian(&self, t: f64, y: &Y, j: &mut Matrix<f64>) {
        let y = &y.0;
        let n2 = y.len();
        let mut a = vec![0.0; n2 * n2];
        if self.system.is_linear() {
            self.system.linear_jacobian(t, &mut a);
        } else {
            // Forward differences of the whole right-hand side.
            let mut f0 = vec![0.0; n2];
            self.system.derivative(t, y, &mut f0);
            let (mut yp, mut fp) = (y.clone(), vec![0.0; n2]);
            for c in 0..n2 {
                let h = f64::EPSILON.sqrt() * y[c].abs().max(1e-6);
                yp[c] = y[c] + h;
                self.system.derivative(t, &yp, &mut fp);
                yp[c] = y[c];
                for r in 0..n2 {
                    a[r * n2 + c] = (fp[r] - f0[r]) / h;
                }
            }
        }
        for r in 0..n2 {
            for c in 0..n2 {
                j[(r, c)] = a[r * n2 + c];
            }
        }
    }
}

/// Samples the solution at k · `step`, k = `next`, … up to `last`, from each
/// accepted step's dense output, and moves the progress bar.
struct Grid {
    step: f64,
    next: usize,
    last: usize,
    bar: indicatif::ProgressBar,
    samples: Vec<(f64, Y)>,
}

impl Grid {
    /// The samples in (`t_prev`, `t_curr`] (at t = 0: t = 0 itself); Err at
    /// the first sample that is not finite (its time).
    fn take<I>(
        &mut self,
        t_curr: f64,
        t_prev: f64,
        y_curr: &Y,
        y_prev: &Y,
        interpolator: &mut I,
    ) -> Result<(), (f64, String)>
    where
        I: Interpolation<f64, Y> + ?Sized,
    {
        // The last sample may lie a rounding past the end of the run.
        let slack = 1e-9 * self.step;
        while self.next <= self.last {
            let t = self.next as f64 * self.step;
            if t > t_curr + slack {
                break;
            }
            let y = if t >= t_curr {
                y_curr.clone()
            } else if t <= t_prev {
                y_prev.clone()
            } else {
                interpolator
                    .interpolate(t)
                    .map_err(|e| (t, format!("its dense output failed: {e:?}")))?
            };
            if !y.0.iter().all(|x| x.is_finite()) {
                return Err((
                    t,
                    "the state is no longer finite (a force law gave a non-finite value, or the motion is unbounded)".into(),
                ));
            }
            self.samples.push((t, y));
            self.next += 1;
        }
        self.bar.set_position(self.next as u64);
        Ok(())
    }
}

/// Simulates `system` from `y0` (2n entries: q then q̇) over the options'
/// duration: the history sampled at k · output step. An integrator failure
/// is an error naming the time and speed where it happened.
pub fn simulate(system: &System, y0: &[f64], options: &Options) -> Result<History, Error> {
    use differential_equations::error::Error as E;
    use differential_equations::ode::OrdinaryNumericalMethod as _;
    use differential_equations::status::Status;

    check(options)?;
    let n = system.n();
    if y0.len() != 2 * n {
        return Err(Error::new(format!(
            "an initial state of {} entries for {n} coordinates",
            y0.len()
        )));
    }
    let tf = options.duration;
    let last = (tf / options.output_step * (1.0 + 1e-12)).floor() as usize;
    let scale = y0.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let atol = options.rtol * 1e-3 * if scale > 0.0 { scale } else { 1.0 };
    let bar = if options.progress && std::io::stderr().is_terminal() && last >= 5000 {
        let b = indicatif::ProgressBar::new(last as u64 + 1);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "simulating {bar:40} {pos}/{len} samples, {elapsed} ({eta} left)",
        ) {
            b.set_style(style);
        }
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let mut grid = Grid {
        step: options.output_step,
        next: 0,
        last,
        bar,
        samples: Vec::with_capacity(last + 1),
    };
    let rhs = Rhs { system };
    let failure = |t: f64, why: &str| {
        Error::new(format!(
            "the integration failed at t = {t:.6} s ({:.2} mph): {why}",
            fps_to_mph(system.speed().at(t))
        ))
    };
    let from_crate = |e: E<f64, Y>| match e {
        E::StepSize { t, .. } => failure(
            t,
            "the step size underflowed (a force law too steep, or the motion unbounded)",
        ),
        E::MaxSteps { t, .. } => failure(t, "too many steps"),
        E::Stiffness { t, .. } => failure(t, "stiffness detected"),
        E::LinearAlgebra { t, msg, .. } => failure(t, &msg),
        other => Error::new(format!("the integration failed: {other:?}")),
    };
    // Before the method is made: it makes states too.
    let previous = DIM.with(|d| d.replace(2 * n));
    let make = || {
        ImplicitRungeKutta::radau5()
            .rtol(options.rtol)
            .atol(atol)
            .max_steps(usize::MAX)
            .max_rejects(1000)
            .h_max(options.output_step)
    };
    let mut solver = make();
    let mut steps = Steps::default();
    let result = (|| -> Result<(), Error> {
        let mut count = |e: differential_equations::stats::Evals| {
            steps.evaluations += e.function;
            steps.jacobians += e.jacobian;
        };
        count(
            solver
                .init(&rhs, 0.0, tf, &Y(y0.to_vec()))
                .map_err(from_crate)?,
        );
        let (t, y) = (solver.t(), solver.y().clone());
        grid.take(t, t, &y, &y, &mut solver)
            .map_err(|(t, w)| failure(t, &w))?;
        while tf - solver.t() > 10.0 * f64::EPSILON * tf.max(1.0) {
            if solver.t() + solver.h() > tf {
                solver.set_h(tf - solver.t());
            }
            count(solver.step(&rhs).map_err(from_crate)?);
            if let Status::RejectedStep = solver.status() {
                steps.rejected += 1;
                // differential-equations 0.7 may keep the Newton matrices of a
                // longer step on a rejection (Hairer's RADAU5 factors them anew
                // for the shorter one), and a cascade of rejections on stale
                // matrices ends in a step-size underflow: a new method at the
                // same state, whose first step factors them (its `init` alone
                // clears the matrices without asking for them again).
                let (t, y, h) = (solver.t(), solver.y().clone(), solver.h());
                solver = make();
                count(solver.init(&rhs, t, tf, &y).map_err(from_crate)?);
                solver.set_h(h);
                continue;
            }
            steps.accepted += 1;
            let (t, tp) = (solver.t(), solver.t_prev());
            let (y, yp) = (solver.y().clone(), solver.y_prev().clone());
            grid.take(t, tp, &y, &yp, &mut solver)
                .map_err(|(t, w)| failure(t, &w))?;
        }
        Ok(())
    })();
    DIM.with(|d| d.set(previous));
    grid.bar.finish_and_clear();
    result?;
    if grid.samples.len() != last + 1 {
        return Err(failure(
            grid.samples.last().map_or(0.0, |s| s.0),
            "it stopped before the end of the run",
        ));
    }
    let time: Vec<f64> = grid.samples.iter().map(|s| s.0).collect();
    let speed = time.iter().map(|&t| system.speed().at(t)).collect();
    let (q, qdot) = grid
        .samples
        .iter()
        .map(|(_, y)| (y.0[..n].to_vec(), y.0[n..].to_vec()))
        .unzip();
    Ok(History {
        time,
        speed,
        q,
        qdot,
        steps,
    })
}

/// A whole run of a model: its matrices at `values`, its nonlinear forces
/// ([`forces_of`]), from `initial`.
pub fn run(
    model: &Model,
    values: &[f64],
    speed: Speed,
    initial: &[Initial],
    options: &Options,
) -> Result<History, Error> {
    check(options)?;
    for (p, v) in model.parameters.iter().zip(values) {
        if !v.is_finite() {
            return Err(Error::new(format!(
                "parameter `{}` = {v} is not finite",
                p.name
            )));
        }
    }
    let y0 = initial_state(model, initial)?;
    let forces = forces_of(
        model,
        values,
        options.geometry.clone(),
        options.regularisation,
    )?;
    let split = model.split(values);
    let system = System::new(&split, forces.as_ref(), speed)?;
    simulate(&system, &y0, options)
}

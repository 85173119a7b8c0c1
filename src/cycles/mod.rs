//! Periodic orbits (limit cycles) of a vector field y' = F(y; p) and their
//! continuation in the parameter p, as AUTO and MATCONT compute them:
//!
//! - [`collocation`]: orthogonal collocation on a mesh over one period
//!   (piecewise polynomials of degree m on N intervals, the equations at the m
//!   Gauss–Legendre points of each interval), the period an unknown, an
//!   integral phase condition; Newton's method with the block structure
//!   condensed interval by interval, which gives the monodromy matrix and so
//!   the Floquet multipliers as a by-product. Unstable orbits are found as
//!   readily as stable ones, and no time integrator is needed.
//! - [`continuation`]: pseudo-arclength continuation of the orbits in p from a
//!   Hopf point (folds are passed), the branch's stability from the multipliers.
//! - [`vehicle`]: the thin layer that makes a vector field of a model
//!   (M q̈ + C q̇ + K q + f(V, q, q̇) = 0 with y = (q, q̇), p = V), the Hopf point
//!   where the branch starts, and the describing-function estimate.
//!
//! `collocation` and `continuation` know only a [`VectorField`]: no model, no
//! output.

pub mod collocation;
pub mod continuation;
pub mod parameter;
pub mod vehicle;
pub mod view;

/// A smooth (or piecewise smooth) vector field y' = F(y; p) of dimension
/// [`VectorField::dim`] with one parameter p.
pub trait VectorField: Sync {
    fn dim(&self) -> usize;

    /// F(y; p) into `out`.
    fn eval(&self, p: f64, y: &[f64], out: &mut [f64]);

    /// The Jacobian ∂F/∂y (row-major dim × dim) into `jy` and ∂F/∂p into
    /// `jp`, given `f` = F(y; p). By default forward differences of F (steps
    /// √ε relative to each entry, with a floor of [`FD_FLOOR`]); a field with
    /// an exact Jacobian may override it.
    fn jacobian(&self, p: f64, y: &[f64], f: &[f64], jy: &mut [f64], jp: &mut [f64]) {
        let d = self.dim();
        let mut yy = y.to_vec();
        let mut g = vec![0.0; d];
        for j in 0..d {
            let h = FD_STEP * (y[j].abs() + FD_FLOOR);
            yy[j] = y[j] + h;
            self.eval(p, &yy, &mut g);
            yy[j] = y[j];
            for i in 0..d {
                jy[i * d + j] = (g[i] - f[i]) / h;
            }
        }
        let h = FD_STEP * (p.abs() + 1.0);
        self.eval(p + h, y, &mut g);
        for i in 0..d {
            jp[i] = (g[i] - f[i]) / h;
        }
    }
}

/// The relative step of the forward differences.
pub const FD_STEP: f64 = 1.5e-8;
/// The absolute floor (in the state's units) of a difference step.
pub const FD_FLOOR: f64 = 1e-3;

//! The nonlinear elements of a model (friction, clearance, profile contact)
//! at run time: the force laws, evaluated on the channels (deflections, rates,
//! creepages) the generator derived, and applied through the elements' test
//! maps. No equation of motion is written here: the maps come from the
//! generator; this module knows only the laws.
//!
//! The equations a simulation integrates are
//!
//! ```text
//! M(V) q̈ + C(V) q̇ + K(V) q + f(V, q, q̇) = 0
//! ```
//!
//! with M, C, K the model's generated matrices (the linear elements only) and
//! f the generalised force [`Forces::add`] adds.

/// The generalised forces of a model's nonlinear elements at one instant.
pub trait Forces: Sync {
    /// Adds the nonlinear elements' generalised force f(V, q, q̇) (one entry per
    /// coordinate, in the rows of M, C and K; report units) to `out`, at speed
    /// `speed` (ft/s).
    fn add(&self, speed: f64, q: &[f64], qdot: &[f64], out: &mut [f64]);

    /// True when the model has no nonlinear element (f is identically zero).
    fn is_empty(&self) -> bool;
}

/// The forces of a model with no nonlinear element.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoForces;

impl Forces for NoForces {
    fn add(&self, _speed: f64, _q: &[f64], _qdot: &[f64], _out: &mut [f64]) {}
    fn is_empty(&self) -> bool {
        true
    }
}

//! The numeric core: eigenvalues of the quadratic problem, the Hopf condition,
//! mode tracking, critical speeds, continuation and sweeps. Knows no particular
//! model: matrices and parameter values only.

pub mod analysis;
pub mod continuation;
pub mod design;
pub mod eigen;
pub mod follow;
pub mod hopf;
pub mod montecarlo;
pub mod optimize;
pub mod sensitivity;
pub mod spectrum;
pub mod stiff;
pub mod sweep;
pub mod track;
pub mod verdict;

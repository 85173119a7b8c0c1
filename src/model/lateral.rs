//! The leading wheelset's lateral displacement relative to the rails: the
//! one measure of a hunting motion's size that the limit cycles
//! (`crate::cycles::vehicle`) and the simulation's summary
//! (`crate::simulate::view`) report. It is derived from the model, not from
//! coordinate names (in a truck model `x_w1` is the wheelset's lateral
//! relative to its truck, while the flange acts on its lateral relative to
//! the rails):
//!
//! - with a saturating contact (the `nonlinear` variants), the lateral channel
//!   y of the first wheel's contact law (`modelgen::nonlinear`: the wheelset
//!   centre's lateral displacement relative to the rails, the argument of the
//!   contact geometry; the same map as the flange's deflection);
//! - otherwise, the lateral displacement of the body of the model's first
//!   wheel-rail contact (the body its first track input acts on) from the
//!   kinematics ([`Model::body_motion`]): relative to the track centreline,
//!   which is the rails when they are rigid.
//!
//! The track's inputs are not simulated (u = 0), so neither measure has an
//! input term.

use super::Model;
use crate::Error;

/// A linear measure of the coordinates: Σ_j coefficients_j q_j (ft).
#[derive(Clone, Debug, PartialEq)]
pub struct Lateral {
    /// What it is, for people: `y of wheelset1.contact (left), …`.
    pub name: String,
    /// One per coordinate.
    pub coefficients: Vec<f64>,
    /// The unit of the measure (ft for a lateral displacement).
    pub unit: String,
}

impl Lateral {
    /// The measure at displacements `q` (the first n entries of a state
    /// (q, q̇) serve as well).
    pub fn at(&self, q: &[f64]) -> f64 {
        self.coefficients.iter().zip(q).map(|(c, x)| c * x).sum()
    }
}

impl Model {
    /// The leading wheelset's lateral displacement relative to the rails at
    /// parameter values `values` (see the module's doc); None for a model
    /// without a wheel-rail contact.
    pub fn leading_lateral(&self, values: &[f64]) -> Result<Option<Lateral>, Error> {
        if !self.nonlinear.is_empty()
            && let Some((element, c)) = self.nonlinear_elements(values)?.contact_lateral()
        {
            return Ok(Some(Lateral {
                name: format!(
                    "y of {element}: the wheelset's lateral displacement relative to the rails"
                ),
                coefficients: c,
                unit: "ft".into(),
            }));
        }
        // The body of the first contact: its track inputs are named after it.
        let Some((input, ..)) = self.response.inputs.first() else {
            return Ok(None);
        };
        let body = input.rsplit_once('.').map_or(input.as_str(), |b| b.0);
        let Some(b) = self.bodies.iter().position(|x| x == body) else {
            return Ok(None);
        };
        let mut c = vec![0.0; self.n()];
        self.body_motion(values, &mut |bb, component, q, coef| {
            if bb == b && component == 0 {
                c[q] += coef;
            }
        });
        Ok(Some(Lateral {
            name: format!(
                "lateral displacement of {body} (its first contact's body) relative to the track"
            ),
            coefficients: c,
            unit: "ft".into(),
        }))
    }
}

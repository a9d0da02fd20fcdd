//! The model database: what a deck describes, as plain typed data with the deck span of
//! every entity. No solver state lives here; the solver builds its own structures from it.
//!
//! Areas, one module each: [`mesh`] (nodes, elements, sets), [`element_type`] (the Abaqus
//! element catalogue), [`surface`] (element, node and analytic surfaces), [`constraint`]
//! (rigid bodies, couplings, equations, embedded elements), [`material`] (materials and
//! their behaviours), [`section`] (sections, rebar, springs, dashpots, masses),
//! [`interaction`] (contact pairs, surface interactions), [`cavity`] (fluid cavities),
//! [`part`] (parts and the assembly as given), [`amplitude`], [`step`] (steps, procedures,
//! boundary conditions, loads, output requests),
//! and [`validate`] (cross-reference checks).

pub mod amplitude;
pub mod cavity;
pub mod constraint;
pub mod element_type;
pub mod faces;
pub mod interaction;
pub mod label_index;
pub mod load;
pub mod material;
pub mod mesh;
pub mod orientation;
pub mod output;
pub mod part;
pub mod section;
pub mod step;
pub mod surface;
pub mod validate;
pub mod write;

use crate::deck::parameter::Value;

/// Everything a deck defines, flattened (parts and instances resolved into one mesh).
#[derive(Clone, Debug, Default)]
pub struct Model {
    /// `*HEADING` text.
    pub heading: String,
    /// `*PARAMETER` values in force (after command-line overrides), in definition order.
    pub parameters: Vec<(String, Value)>,
    pub mesh: mesh::Mesh,
    /// The parts and the assembly as the deck gave them (the mesh holds their instances).
    pub parts: part::Parts,
    pub surfaces: surface::Surfaces,
    pub orientations: orientation::Orientations,
    pub constraints: constraint::Constraints,
    pub materials: material::Materials,
    pub sections: section::Sections,
    pub interactions: interaction::Interactions,
    pub cavities: cavity::Cavities,
    pub amplitudes: amplitude::Amplitudes,
    /// Model-level conditions (initial conditions, boundary conditions given before the
    /// first step) and the steps.
    pub history: step::History,
}

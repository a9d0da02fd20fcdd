//! Constraints: rigid bodies, couplings, linear equations, embedded elements, mesh ties (Abaqus
//! Analysis User's Guide, "Rigid body definition", "Coupling constraints", "Linear
//! constraint equations", "Embedded elements", "Mesh tie constraints").
//!
//! References are dense indices; a reference the deck got wrong is `None` (and was
//! reported), so the solver can skip it.

use super::mesh::{ElemRef, NodeIx, NodeRef};
use crate::deck::source::Span;

/// `POSITION=` of `*RIGID BODY`: where the reference node sits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RefNodePosition {
    /// INPUT (default): where the deck puts it.
    Input,
    /// CENTER OF MASS: moved to the body's centre of mass.
    CenterOfMass,
}

/// One `*RIGID BODY`.
#[derive(Clone, Debug, PartialEq)]
pub struct RigidBody {
    pub ref_node: Option<NodeIx>,
    /// CalculiX `ROT NODE=`: a second node carrying the rotations.
    pub rot_node: Option<NodeIx>,
    /// `ELSET=`: elements made rigid (index into `mesh.elsets`).
    pub elset: Option<usize>,
    /// `TIE NSET=` (or CalculiX `NSET=`): nodes tied in all degrees of freedom.
    pub tie_nset: Option<usize>,
    /// `PIN NSET=`: nodes tied in translation only.
    pub pin_nset: Option<usize>,
    /// `ANALYTICAL SURFACE=`: index into `surfaces.list`.
    pub analytical_surface: Option<usize>,
    pub position: RefNodePosition,
    pub isothermal: bool,
    pub origin: Span,
}

/// How a coupling constrains its surface nodes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CouplingKind {
    /// No `*KINEMATIC` (or `*DISTRIBUTING`) followed.
    Undefined,
    /// `*KINEMATIC`: the constrained degrees of freedom (1..6) of the surface nodes follow
    /// the reference node rigidly.
    Kinematic { dofs: Vec<u8> },
    /// `*DISTRIBUTING`: the reference node moves with the weighted average motion of the
    /// coupling nodes, and its loads are spread over them by their weights. Translations
    /// are always coupled (Abaqus releases rotations only); `dofs` lists the coupled dofs.
    Distributing {
        dofs: Vec<u8>,
        weighting: DistributingWeight,
    },
}

/// `WEIGHTING METHOD=` of `*DISTRIBUTING` (Abaqus Keywords Reference): the weight of a
/// coupling node as a function of ρ = r / r₀, its distance r from the reference node over
/// the influence radius r₀ (the distance of the farthest coupling node when no INFLUENCE
/// RADIUS is given).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DistributingWeight {
    /// w = 1 (default).
    Uniform,
    /// w = 1 − ρ.
    Linear,
    /// w = 1 − ρ².
    Quadratic,
    /// w = 1 − 3ρ² + 2ρ³.
    Cubic,
}

impl DistributingWeight {
    /// The weight at ρ = r / r₀ (0 ≤ ρ ≤ 1).
    pub fn at(self, rho: f64) -> f64 {
        match self {
            DistributingWeight::Uniform => 1.0,
            DistributingWeight::Linear => 1.0 - rho,
            DistributingWeight::Quadratic => 1.0 - rho * rho,
            DistributingWeight::Cubic => 1.0 - 3.0 * rho * rho + 2.0 * rho * rho * rho,
        }
    }
}

/// One `*COUPLING`.
#[derive(Clone, Debug, PartialEq)]
pub struct Coupling {
    pub name: String,
    pub key: String,
    pub ref_node: Option<NodeIx>,
    /// Index into `surfaces.list`.
    pub surface: Option<usize>,
    /// `INFLUENCE RADIUS=`: only surface nodes this close to the reference node (length).
    pub influence_radius: Option<f64>,
    /// `ORIENTATION=`: index into `orientations.list`.
    pub orientation: Option<usize>,
    pub kind: CouplingKind,
    /// `*DISTRIBUTING COUPLING` (DCOUP3D element): the coupling nodes with their weight
    /// factors, instead of a surface.
    pub weighted_nodes: Vec<(NodeRef, f64)>,
    pub origin: Span,
}

/// One term of a linear equation: coefficient × u(node, dof).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EquationTerm {
    pub node: NodeRef,
    pub dof: u8,
    pub coefficient: f64,
}

/// One `*EQUATION`: Σ coefficient_i u_i = 0; the first term's degree of freedom is
/// eliminated.
#[derive(Clone, Debug, PartialEq)]
pub struct Equation {
    pub terms: Vec<EquationTerm>,
    /// The line giving the number of terms.
    pub origin: Span,
}

/// One `*EMBEDDED ELEMENT`.
#[derive(Clone, Debug, PartialEq)]
pub struct Embedded {
    /// `HOST ELSET=` (None: the whole model hosts).
    pub host: Option<usize>,
    pub embedded: Vec<ElemRef>,
    pub roundoff_tolerance: f64,
    pub exterior_tolerance: f64,
    pub absolute_exterior_tolerance: Option<f64>,
    pub origin: Span,
}

/// One `*TIE` (Abaqus Analysis User's Guide, "Mesh tie constraints"): every node of the slave
/// surface is tied to the master surface point nearest to it.
#[derive(Clone, Debug, PartialEq)]
pub struct Tie {
    pub name: String,
    /// Indices into `surfaces.list` (None: not found, reported).
    pub slave: Option<usize>,
    pub master: Option<usize>,
    /// `POSITION TOLERANCE=`: slave nodes farther from the master surface are not tied
    /// (length; None: the default, a fraction of the master faces' size).
    pub position_tolerance: Option<f64>,
    /// `ADJUST=YES` (default): slave nodes are moved onto the master surface.
    pub adjust: bool,
    /// `TYPE=` as given (`SURFACE TO SURFACE` or `NODE TO SURFACE`; None: not given). tread
    /// ties node to surface whatever it says (a warning for SURFACE TO SURFACE); kept so
    /// that a written deck asks Abaqus for the same formulation.
    pub formulation: Option<String>,
    /// `NO ROTATION`, `NO THICKNESS`: no effect on solid nodes (no rotations, no shells);
    /// kept to be written back.
    pub no_rotation: bool,
    pub no_thickness: bool,
    /// The `*TIE` line.
    pub origin: Span,
    /// The data line naming the surfaces.
    pub data: Span,
}

/// All constraints of the model.
#[derive(Clone, Debug, Default)]
pub struct Constraints {
    pub rigid_bodies: Vec<RigidBody>,
    pub couplings: Vec<Coupling>,
    pub equations: Vec<Equation>,
    pub embedded: Vec<Embedded>,
    pub ties: Vec<Tie>,
}

impl Constraints {
    /// The coupling with this `CONSTRAINT NAME` key.
    pub fn coupling(&self, key: &str) -> Option<&Coupling> {
        self.couplings.iter().find(|c| c.key == key)
    }

    /// Summary for `tread check` (counts and names; JSON so that `--json` and the text
    /// report share it).
    pub fn summary(&self) -> serde_json::Value {
        serde_json::json!({
            "rigid_bodies": self.rigid_bodies.len(),
            "couplings": self.couplings.iter().map(|c| c.name.as_str()).collect::<Vec<_>>(),
            "equations": self.equations.len(),
            "embedded_elements": self.embedded.len(),
            "ties": self.ties.iter().map(|t| t.name.as_str()).collect::<Vec<_>>(),
        })
    }
}

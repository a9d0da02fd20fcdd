//! Sections: solid, membrane, surface; rebar; spring, dashpot and mass properties.
//!
//! A section assigns properties to the elements of an element set (Abaqus Keywords
//! Reference: `*SOLID SECTION`, `*MEMBRANE SECTION`, `*SURFACE SECTION`, `*REBAR`,
//! `*REBAR LAYER`, `*SPRING`, `*DASHPOT`, `*MASS`, `*ROTARY INERTIA`). Names are resolved
//! after decoding (`keywords::section::validate`), which fills the `*_ix` fields and
//! [`Sections::by_element`].

use super::material::{Constant, NameRef};
use super::mesh::ElemIx;
use crate::deck::source::Span;

/// All section definitions of the model.
#[derive(Clone, Debug, Default)]
pub struct Sections {
    /// In definition order.
    pub list: Vec<Section>,
    /// `*REBAR` definitions (element-based rebar).
    pub rebar: Vec<Rebar>,
    /// For each element (dense index), the index into `list` of its section, filled after
    /// decoding; empty until then.
    pub by_element: Vec<Option<u32>>,
}

impl Sections {
    /// The section of an element, once resolved.
    pub fn section_of(&self, e: ElemIx) -> Option<&Section> {
        self.by_element
            .get(e as usize)
            .copied()
            .flatten()
            .map(|i| &self.list[i as usize])
    }

    /// Summary for `tread check` (counts and names; JSON so that `--json` and the text
    /// report share it).
    pub fn summary(&self) -> serde_json::Value {
        let list: Vec<serde_json::Value> = self
            .list
            .iter()
            .map(|s| {
                serde_json::json!({
                    "keyword": s.kind.keyword(),
                    "elset": s.elset.name,
                    "material": s.kind.material().map(|m| m.name.name.clone()),
                    "rebar_layers": s.rebar_layers.len(),
                })
            })
            .collect();
        serde_json::json!({
            "count": self.list.len(),
            "rebar": self.rebar.len(),
            "sections": list,
        })
    }
}

/// One section block.
#[derive(Clone, Debug)]
pub struct Section {
    /// `ELSET=`.
    pub elset: NameRef,
    /// Index into `mesh.elsets`, once resolved.
    pub elset_ix: Option<usize>,
    pub kind: SectionKind,
    /// `*REBAR LAYER` options of membrane and surface sections.
    pub rebar_layers: Vec<RebarLayer>,
    /// The keyword line.
    pub origin: Span,
}

/// What a section assigns.
#[derive(Clone, Debug)]
pub enum SectionKind {
    /// `*SOLID SECTION`: continuum elements; thickness for plane-stress/strain elements.
    Solid {
        material: MaterialRef,
        orientation: Option<NameRef>,
        controls: Option<NameRef>,
        /// Out-of-plane thickness (length), planar elements only; default 1.
        thickness: Option<Constant>,
    },
    /// `*MEMBRANE SECTION`: membrane elements with their thickness (length, default 1).
    Membrane {
        material: MaterialRef,
        orientation: Option<NameRef>,
        thickness: Constant,
        /// `POISSON=`: the effective Poisson's ratio of the thickness change; used by
        /// elastic membranes (`element::membrane`), refused with hyperelastic laws.
        poisson: Option<f64>,
    },
    /// `*SURFACE SECTION`: surface elements, optionally with an areal density
    /// (mass/length²), typically carrying rebar layers.
    Surface { density: Option<f64> },
    /// `*SPRING`: SPRING1/SPRING2/SPRINGA elements.
    Spring(Discrete),
    /// `*DASHPOT`: DASHPOT1/DASHPOT2/DASHPOTA elements.
    Dashpot(Discrete),
    /// `*MASS`: point mass (mass).
    Mass { mass: Constant },
    /// `*ROTARY INERTIA`: I11, I22, I33, I12, I13, I23 (mass·length²).
    RotaryInertia {
        inertia: [Constant; 6],
        orientation: Option<NameRef>,
    },
}

impl SectionKind {
    /// The keyword that defined it.
    pub fn keyword(&self) -> &'static str {
        match self {
            SectionKind::Solid { .. } => "SOLID SECTION",
            SectionKind::Membrane { .. } => "MEMBRANE SECTION",
            SectionKind::Surface { .. } => "SURFACE SECTION",
            SectionKind::Spring(_) => "SPRING",
            SectionKind::Dashpot(_) => "DASHPOT",
            SectionKind::Mass { .. } => "MASS",
            SectionKind::RotaryInertia { .. } => "ROTARY INERTIA",
        }
    }

    /// The material it names, if any.
    pub fn material(&self) -> Option<&MaterialRef> {
        match self {
            SectionKind::Solid { material, .. } | SectionKind::Membrane { material, .. } => {
                Some(material)
            }
            _ => None,
        }
    }
}

/// A material named by a section, with its index once resolved.
#[derive(Clone, Debug)]
pub struct MaterialRef {
    pub name: NameRef,
    /// Index into `materials.list`.
    pub index: Option<usize>,
}

/// Springs and dashpots (`*SPRING`, `*DASHPOT`).
#[derive(Clone, Debug)]
pub struct Discrete {
    /// First line: degrees of freedom (SPRING1: one; SPRING2: at each node); none for the
    /// axial SPRINGA/DASHPOTA.
    pub dofs: Vec<u8>,
    pub orientation: Option<NameRef>,
    pub law: DiscreteLaw,
}

/// A spring or dashpot characteristic.
#[derive(Clone, Debug)]
pub enum DiscreteLaw {
    /// Stiffness (force/length) or dashpot coefficient (force·time/length).
    Linear(Constant),
    /// `NONLINEAR`: (force, relative displacement or velocity) pairs.
    Nonlinear(Vec<(f64, f64)>),
}

/// `GEOMETRY=` of `*REBAR`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RebarGeometry {
    Isoparametric,
    Skew,
}

impl RebarGeometry {
    /// The `GEOMETRY=` value as a deck spells it.
    pub fn keyword(self) -> &'static str {
        match self {
            RebarGeometry::Isoparametric => "ISOPARAMETRIC",
            RebarGeometry::Skew => "SKEW",
        }
    }
}

/// `ELEMENT=` of `*REBAR`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RebarHost {
    Continuum,
    Shell,
    Membrane,
}

impl RebarHost {
    /// The `ELEMENT=` value as a deck spells it.
    pub fn keyword(self) -> &'static str {
        match self {
            RebarHost::Continuum => "CONTINUUM",
            RebarHost::Shell => "SHELL",
            RebarHost::Membrane => "MEMBRANE",
        }
    }
}

/// `*REBAR`: element-based rebar, one layer per data line (Abaqus Keywords Reference,
/// *REBAR; layouts by host element and geometry, see `keywords::section`).
#[derive(Clone, Debug)]
pub struct Rebar {
    /// `NAME=`.
    pub name: String,
    pub host: RebarHost,
    pub geometry: RebarGeometry,
    pub material: MaterialRef,
    pub orientation: Option<NameRef>,
    pub layers: Vec<RebarLine>,
    pub origin: Span,
}

/// One data line of `*REBAR`.
#[derive(Clone, Debug)]
pub struct RebarLine {
    /// Element label or element set name.
    pub elements: NameRef,
    /// Cross-sectional area of each bar (length²).
    pub area: Constant,
    /// Spacing of the bars (length; default 1).
    pub spacing: Constant,
    /// Angle of the bars in degrees (continuum and skew shell/membrane rebar).
    pub angle: Option<Constant>,
    /// Isoparametric position: fractional distance from the edge (continuum), or distance
    /// from the mid-surface (shell).
    pub position: Option<Constant>,
    /// Edge number the bars are measured from or parallel to (isoparametric).
    pub edge: Option<u8>,
    /// Isoparametric direction (three-dimensional continuum).
    pub isodirection: Option<u8>,
    pub origin: Span,
}

/// `*REBAR LAYER`: one layer of bars in a membrane, shell or surface section.
#[derive(Clone, Debug)]
pub struct RebarLayer {
    pub name: String,
    /// Cross-sectional area of each bar (length²).
    pub area: Constant,
    /// Spacing in the plane of the section (length).
    pub spacing: Constant,
    /// Position in the thickness: distance from the mid-surface (length).
    pub position: Constant,
    pub material: MaterialRef,
    /// Angle to the local 1-direction of `orientation`, degrees.
    pub angle: Constant,
    /// Orientation name (blank: the default local directions).
    pub orientation: Option<NameRef>,
    pub origin: Span,
}

//! Parts and the assembly as the deck gave them (`*PART`, `*ASSEMBLY`, `*INSTANCE`).
//!
//! The analysis sees only the flattened model (every instance copied into [`Model::mesh`]
//! with its own labels, [`super::mesh::Instance`]); what is kept here is what writing the
//! model back as a deck with the same parts and instances needs: each part's own mesh, sets,
//! surfaces, sections, rebar and orientations in part coordinates and labels, the assembly's
//! name, and (in each `Instance`) the placement data lines as read.
//!
//! [`Model::mesh`]: super::Model::mesh

use super::mesh::{Mesh, RigidMotion};
use super::orientation::Orientation;
use super::section::{Rebar, Section};
use super::surface::Surfaces;
use crate::deck::source::Span;
use std::ops::Range;

/// A `*PART ... *END PART` as read: everything in the part's own labels and coordinates.
/// References between its definitions are by name (resolved in each instance's copy).
#[derive(Clone, Debug, Default)]
pub struct Part {
    /// Name as written.
    pub name: String,
    /// Lookup key of the name.
    pub key: String,
    /// The `*PART` keyword line.
    pub origin: Span,
    pub mesh: Mesh,
    pub surfaces: Surfaces,
    /// Sections defined inside the part (Abaqus/CAE writes them there).
    pub sections: Vec<Section>,
    /// `*REBAR` defined inside the part.
    pub rebar: Vec<Rebar>,
    /// `*ORIENTATION`s defined inside the part, in part coordinates.
    pub orientations: Vec<Orientation>,
}

/// The parts of a deck, in definition order, and its assembly.
#[derive(Clone, Debug, Default)]
pub struct Parts {
    pub list: Vec<Part>,
    /// `*ASSEMBLY, NAME=` as written (None for a deck without an assembly).
    pub assembly: Option<String>,
}

impl Parts {
    pub fn index_of(&self, key: &str) -> Option<usize> {
        self.list.iter().position(|p| p.key == key)
    }

    pub fn is_empty(&self) -> bool {
        self.list.is_empty() && self.assembly.is_none()
    }
}

/// The `*INSTANCE` data lines as read (Abaqus Keywords Reference, `*INSTANCE`): line 1 the
/// translation t, line 2 the rotation about the axis from a to b by an angle in degrees.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Placement {
    pub translation: [f64; 3],
    /// `[a_x, a_y, a_z, b_x, b_y, b_z, angle°]`; a ≠ b (checked when read).
    pub rotation: Option<[f64; 7]>,
}

impl Placement {
    /// x ↦ R (x + t − a) + a, R the rotation about the unit axis (b − a)/|b − a| by the
    /// angle (right-hand rule), applied after the translation.
    pub fn motion(&self) -> RigidMotion {
        let mut m = RigidMotion {
            translation: self.translation,
            ..RigidMotion::default()
        };
        if let Some(v) = self.rotation {
            let axis = [v[3] - v[0], v[4] - v[1], v[5] - v[2]];
            let len = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
            m.rotation = super::mesh::axis_angle(axis.map(|c| c / len), v[6].to_radians());
            m.axis_point = [v[0], v[1], v[2]];
        }
        m
    }
}

/// Index ranges in the six lists of the model that parts and instances add to: node and
/// element sets, surfaces, orientations, sections and rebar. An instance's copies of its
/// part ([`super::mesh::Instance::copies`], the entries its `*INSTANCE` added) and the
/// writer's window (the entries an area writer writes, `model::write::Window`) are both
/// such ranges; the three constructors below are the only arithmetic either needs.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ListRanges {
    pub nsets: Range<usize>,
    pub elsets: Range<usize>,
    pub surfaces: Range<usize>,
    pub orientations: Range<usize>,
    pub sections: Range<usize>,
    pub rebar: Range<usize>,
}

impl ListRanges {
    /// Every entry of each list of the model.
    pub fn whole(model: &super::Model) -> Self {
        ListRanges {
            nsets: 0..model.mesh.nsets.sets.len(),
            elsets: 0..model.mesh.elsets.sets.len(),
            surfaces: 0..model.surfaces.list.len(),
            orientations: 0..model.orientations.list.len(),
            sections: 0..model.sections.list.len(),
            rebar: 0..model.sections.rebar.len(),
        }
    }

    /// The empty ranges just past these: where entries added after them begin.
    pub fn past(&self) -> Self {
        self.zip(self, |r, _| r.end..r.end)
    }

    /// From the start of each of these ranges up to the start of the other's.
    pub fn up_to(&self, other: &ListRanges) -> Self {
        self.zip(other, |r, o| r.start..o.start)
    }

    /// Each pair of corresponding ranges combined by `f`.
    fn zip(
        &self,
        other: &ListRanges,
        f: impl Fn(&Range<usize>, &Range<usize>) -> Range<usize>,
    ) -> Self {
        ListRanges {
            nsets: f(&self.nsets, &other.nsets),
            elsets: f(&self.elsets, &other.elsets),
            surfaces: f(&self.surfaces, &other.surfaces),
            orientations: f(&self.orientations, &other.orientations),
            sections: f(&self.sections, &other.sections),
            rebar: f(&self.rebar, &other.rebar),
        }
    }
}

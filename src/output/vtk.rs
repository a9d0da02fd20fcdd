//! Abaqus element types → VTK cell types and node orderings, for the `/VTKHDF` group.
//!
//! VTK numbers its cells in `vtkCellType.h` and fixes each cell's node order in the class
//! documentation (`vtkWedge`, `vtkQuadraticHexahedron`, …); the VTKHDF specification
//! ("VTKHDF File Format", UnstructuredGrid: `Types`, `Connectivity`, `Offsets`) stores those
//! numbers and orders verbatim. Abaqus fixes its orders in the element library of the
//! Analysis User's Guide. Where the two differ a permutation is given here, as
//! `vtk_connectivity[i] = abaqus_connectivity[permutation[i]]`:
//!
//! * **Wedges** (`C3D6`, `C3D15`): Abaqus numbers the first triangle so that its right-hand
//!   normal points into the element (towards nodes 4–6), like the faces of `C3D8`; VTK's
//!   `vtkWedge` wants it pointing away from the opposite triangle. Nodes 2 and 3 (and 5 and 6)
//!   swap, and the mid-edge nodes of `C3D15` follow their edges.
//! * **Three-node lines** (`B32`, `T3D3`): Abaqus puts the middle node second, VTK's
//!   `vtkQuadraticEdge` last.
//! * **Fluid elements** (`F3D3`, `F3D4`): the first node is the cavity reference node, not a
//!   vertex of the face; it is dropped and the face written.
//!
//! The 20-node hexahedron (`C3D20*`) needs no permutation: Abaqus nodes 9–20 lie on the
//! edges 1-2, 2-3, 3-4, 4-1, 5-6, 6-7, 7-8, 8-5, 1-5, 2-6, 3-7, 4-8, which is exactly the
//! edge list of `vtkQuadraticHexahedron` (points 8–19). (The well-known swap of the last
//! two edge groups belongs to CalculiX's `.frd` format, not to VTK.) The same holds for
//! `C3D10` (`vtkQuadraticTetra`) and the 6- and 8-node triangles and quadrilaterals. The
//! tests check every quadratic mapping geometrically: each mid-edge node must sit at the
//! midpoint of the VTK edge it is assigned to.

use crate::model::element_type::ElementType;

/// A VTK cell type, named as in `vtkCellType.h`; the value is the number VTK stores in
/// the VTKHDF `Types` dataset.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum VtkCellType {
    Vertex = 1,
    Line = 3,
    Triangle = 5,
    Quad = 9,
    Tetra = 10,
    Hexahedron = 12,
    Wedge = 13,
    QuadraticEdge = 21,
    QuadraticTriangle = 22,
    QuadraticQuad = 23,
    QuadraticTetra = 24,
    QuadraticHexahedron = 25,
    QuadraticWedge = 26,
}

impl VtkCellType {
    /// The number stored in the VTKHDF `Types` dataset.
    pub fn code(self) -> u8 {
        self as u8
    }

    /// Number of points of the VTK cell.
    pub fn point_count(self) -> usize {
        match self {
            VtkCellType::Vertex => 1,
            VtkCellType::Line => 2,
            VtkCellType::Triangle => 3,
            VtkCellType::Quad => 4,
            VtkCellType::Tetra => 4,
            VtkCellType::Hexahedron => 8,
            VtkCellType::Wedge => 6,
            VtkCellType::QuadraticEdge => 3,
            VtkCellType::QuadraticTriangle => 6,
            VtkCellType::QuadraticQuad => 8,
            VtkCellType::QuadraticTetra => 10,
            VtkCellType::QuadraticHexahedron => 20,
            VtkCellType::QuadraticWedge => 15,
        }
    }
}

/// How one Abaqus element type becomes a VTK cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VtkCellMapping {
    pub cell_type: VtkCellType,
    /// `vtk_node[i] = abaqus_node[abaqus_position[i]]` (0-based positions in the Abaqus
    /// connectivity). Its length is the VTK point count; positions not listed (the cavity
    /// reference node of `F3D*`) are dropped.
    pub abaqus_position: &'static [usize],
}

const IDENTITY: [usize; 20] = [
    0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19,
];
/// `vtkWedge`: swap the 2nd/3rd and 5th/6th nodes (see the module docs).
const WEDGE6_FROM_ABAQUS: [usize; 6] = [0, 2, 1, 3, 5, 4];
/// `vtkQuadraticWedge`: corners as for `vtkWedge`; mid-edge nodes follow their edges.
const WEDGE15_FROM_ABAQUS: [usize; 15] = [0, 2, 1, 3, 5, 4, 8, 7, 6, 11, 10, 9, 12, 14, 13];
/// `vtkQuadraticEdge`: end, end, middle; Abaqus `B32`/`T3D3`: end, middle, end.
const LINE3_FROM_ABAQUS: [usize; 3] = [0, 2, 1];
/// `F3D3`/`F3D4`: drop the cavity reference node (first node).
const FLUID_FACE_FROM_ABAQUS: [usize; 4] = [1, 2, 3, 4];

fn identity(cell_type: VtkCellType) -> VtkCellMapping {
    VtkCellMapping {
        cell_type,
        abaqus_position: &IDENTITY[..cell_type.point_count()],
    }
}

/// The VTK cell for an Abaqus element type, or `None` when VTK has no equivalent (the
/// element is then left out of `/VTKHDF` but kept in `/odb/model`). Every type of the
/// present catalogue has an equivalent; the `Option` keeps the writer honest when types
/// are added (the match is exhaustive, so a new type must be decided here).
pub fn vtk_cell_for(element_type: ElementType) -> Option<VtkCellMapping> {
    use ElementType as E;
    use VtkCellType as V;
    let mapping = match element_type {
        E::C3D4 | E::C3D4H => identity(V::Tetra),
        E::C3D10 | E::C3D10H | E::C3D10M => identity(V::QuadraticTetra),
        E::C3D6 | E::C3D6H => VtkCellMapping {
            cell_type: V::Wedge,
            abaqus_position: &WEDGE6_FROM_ABAQUS,
        },
        E::C3D15 => VtkCellMapping {
            cell_type: V::QuadraticWedge,
            abaqus_position: &WEDGE15_FROM_ABAQUS,
        },
        E::C3D8 | E::C3D8R | E::C3D8H | E::C3D8RH | E::C3D8I => identity(V::Hexahedron),
        E::C3D20 | E::C3D20R | E::C3D20H | E::C3D20RH => identity(V::QuadraticHexahedron),
        E::CAX3 | E::CPS3 | E::CPE3 | E::M3D3 | E::SFM3D3 | E::S3 | E::S3R | E::R3D3 => {
            identity(V::Triangle)
        }
        E::CAX6 | E::CPS6 | E::CPE6 | E::M3D6 | E::SFM3D6 | E::S6 => identity(V::QuadraticTriangle),
        E::CAX4
        | E::CAX4H
        | E::CAX4R
        | E::CGAX4H
        | E::CPS4
        | E::CPS4R
        | E::CPE4
        | E::CPE4R
        | E::M3D4
        | E::M3D4R
        | E::SFM3D4
        | E::SFM3D4R
        | E::S4
        | E::S4R
        | E::R3D4 => identity(V::Quad),
        E::CAX8
        | E::CAX8R
        | E::CPS8
        | E::CPS8R
        | E::CPE8
        | E::CPE8R
        | E::M3D8
        | E::M3D8R
        | E::SFM3D8
        | E::SFM3D8R
        | E::S8
        | E::S8R => identity(V::QuadraticQuad),
        E::SFMGAX1
        | E::MGAX1
        | E::MAX1
        | E::B31
        | E::B31R
        | E::T3D2
        | E::SPRINGA
        | E::SPRING2
        | E::DASHPOTA
        | E::DASHPOT2
        | E::RAX2
        | E::R2D2 => identity(V::Line),
        E::B32 | E::B32R | E::T3D3 => VtkCellMapping {
            cell_type: V::QuadraticEdge,
            abaqus_position: &LINE3_FROM_ABAQUS,
        },
        E::F3D3 => VtkCellMapping {
            cell_type: V::Triangle,
            abaqus_position: &FLUID_FACE_FROM_ABAQUS[..3],
        },
        E::F3D4 => VtkCellMapping {
            cell_type: V::Quad,
            abaqus_position: &FLUID_FACE_FROM_ABAQUS,
        },
        E::SPRING1 | E::DASHPOT1 | E::MASS | E::ROTARYI | E::DCOUP3D => identity(V::Vertex),
    };
    Some(mapping)
}

/// Abaqus symmetric-tensor component order (`11, 22, 33, 12, 13, 23`), as stored in `/odb`.
pub const ABAQUS_TENSOR_COMPONENTS: [&str; 6] = ["11", "22", "33", "12", "13", "23"];

/// VTK's symmetric-tensor order is `XX, YY, ZZ, XY, YZ, XZ` (`vtkMath::TensorFromSymmetric`,
/// ParaView's 6-component tensors): `vtk[i] = abaqus[VTK_FROM_ABAQUS_TENSOR[i]]`.
pub const VTK_FROM_ABAQUS_TENSOR: [usize; 6] = [0, 1, 2, 3, 5, 4];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::element_type::Family;

    /// The edges of each quadratic VTK cell as (end, end, mid-edge point), from the VTK class
    /// documentation (vtkQuadraticEdge, -Triangle, -Quad, -Tetra, -Hexahedron, -Wedge).
    fn vtk_quadratic_edges(cell_type: VtkCellType) -> Vec<(usize, usize, usize)> {
        match cell_type {
            VtkCellType::QuadraticEdge => vec![(0, 1, 2)],
            VtkCellType::QuadraticTriangle => vec![(0, 1, 3), (1, 2, 4), (2, 0, 5)],
            VtkCellType::QuadraticQuad => vec![(0, 1, 4), (1, 2, 5), (2, 3, 6), (3, 0, 7)],
            VtkCellType::QuadraticTetra => vec![
                (0, 1, 4),
                (1, 2, 5),
                (2, 0, 6),
                (0, 3, 7),
                (1, 3, 8),
                (2, 3, 9),
            ],
            VtkCellType::QuadraticHexahedron => vec![
                (0, 1, 8),
                (1, 2, 9),
                (2, 3, 10),
                (3, 0, 11),
                (4, 5, 12),
                (5, 6, 13),
                (6, 7, 14),
                (7, 4, 15),
                (0, 4, 16),
                (1, 5, 17),
                (2, 6, 18),
                (3, 7, 19),
            ],
            VtkCellType::QuadraticWedge => vec![
                (0, 1, 6),
                (1, 2, 7),
                (2, 0, 8),
                (3, 4, 9),
                (4, 5, 10),
                (5, 3, 11),
                (0, 3, 12),
                (1, 4, 13),
                (2, 5, 14),
            ],
            _ => vec![],
        }
    }

    /// Abaqus reference-node coordinates (element library figures), used to check the
    /// orderings geometrically.
    fn abaqus_reference_nodes(element_type: ElementType) -> Vec<[f64; 3]> {
        use crate::element::shape::Shape;
        let hex_corners = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
            [0.0, 1.0, 1.0],
        ];
        let mid = |a: [f64; 3], b: [f64; 3]| {
            [
                (a[0] + b[0]) / 2.0,
                (a[1] + b[1]) / 2.0,
                (a[2] + b[2]) / 2.0,
            ]
        };
        let with_edges = |corners: &[[f64; 3]], edges: &[(usize, usize)]| {
            let mut nodes = corners.to_vec();
            nodes.extend(edges.iter().map(|&(a, b)| mid(corners[a], corners[b])));
            nodes
        };
        match element_type.node_count() {
            // Quadratic solids: the element library's reference nodes (Abaqus order).
            20 => Shape::Hex20.natural_nodes(),
            15 => Shape::Wedge15.natural_nodes(),
            10 => Shape::Tet10.natural_nodes(),
            // 8-node quadrilaterals: nodes 5-8 on edges 1-2, 2-3, 3-4, 4-1.
            8 => with_edges(&hex_corners[..4], &[(0, 1), (1, 2), (2, 3), (3, 0)]),
            // 6-node triangles: nodes 4-6 on edges 1-2, 2-3, 3-1.
            6 => with_edges(
                &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
                &[(0, 1), (1, 2), (2, 0)],
            ),
            // B32/T3D3: end, middle, end.
            3 => vec![[0.0, 0.0, 0.0], [0.5, 0.0, 0.0], [1.0, 0.0, 0.0]],
            n => vec![[0.0; 3]; n],
        }
    }

    #[test]
    #[allow(clippy::needless_range_loop)]
    fn every_quadratic_mapping_puts_mid_edge_nodes_at_the_midpoint_of_their_vtk_edge() {
        // Requirement: ParaView draws quadratic cells with the nodes we give it; a wrong
        // permutation shows as twisted faces. Checked for every catalogue type with a
        // quadratic VTK cell, against Abaqus reference coordinates.
        let mut checked = 0;
        for &element_type in ElementType::ALL {
            let Some(mapping) = vtk_cell_for(element_type) else {
                continue;
            };
            let edges = vtk_quadratic_edges(mapping.cell_type);
            if edges.is_empty() {
                continue;
            }
            let abaqus = abaqus_reference_nodes(element_type);
            let vtk: Vec<[f64; 3]> = mapping.abaqus_position.iter().map(|&p| abaqus[p]).collect();
            for (a, b, m) in edges {
                for k in 0..3 {
                    let midpoint = (vtk[a][k] + vtk[b][k]) / 2.0;
                    assert!(
                        (vtk[m][k] - midpoint).abs() < 1e-12,
                        "{element_type}: VTK point {m} is not the midpoint of edge {a}-{b}"
                    );
                }
            }
            checked += 1;
        }
        assert!(checked >= 20, "only {checked} quadratic types checked");
    }

    #[test]
    fn c3d20_is_written_in_abaqus_order_because_vtk_uses_the_same_edge_list() {
        let mapping = vtk_cell_for(ElementType::C3D20R).expect("C3D20R maps");
        assert_eq!(mapping.cell_type.code(), 25);
        assert_eq!(mapping.abaqus_position, &IDENTITY[..20]);
    }

    #[test]
    fn linear_wedge_points_its_first_triangle_away_from_the_second_as_vtk_wants() {
        // Abaqus C3D6 reference element: 1-2-3 at z = 0 counter-clockwise seen from +z,
        // 4-5-6 above. vtkWedge: normal of (0,1,2) by the right-hand rule points away from
        // (3,4,5), i.e. towards -z here.
        let abaqus = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 1.0],
            [0.0, 1.0, 1.0],
        ];
        let mapping = vtk_cell_for(ElementType::C3D6).expect("C3D6 maps");
        let p: Vec<[f64; 3]> = mapping.abaqus_position.iter().map(|&i| abaqus[i]).collect();
        let (u, v) = (
            [p[1][0] - p[0][0], p[1][1] - p[0][1]],
            [p[2][0] - p[0][0], p[2][1] - p[0][1]],
        );
        let normal_z = u[0] * v[1] - u[1] * v[0];
        assert!(
            normal_z < 0.0,
            "first VTK triangle must face away from the second"
        );
    }

    #[test]
    fn fluid_elements_drop_the_cavity_reference_node() {
        let f3d4 = vtk_cell_for(ElementType::F3D4).expect("F3D4 maps");
        assert_eq!(f3d4.cell_type, VtkCellType::Quad);
        assert_eq!(f3d4.abaqus_position, &[1, 2, 3, 4]);
        let f3d3 = vtk_cell_for(ElementType::F3D3).expect("F3D3 maps");
        assert_eq!(f3d3.abaqus_position, &[1, 2, 3]);
    }

    #[test]
    fn every_mapping_uses_valid_positions_and_the_vtk_point_count() {
        for &element_type in ElementType::ALL {
            let Some(mapping) = vtk_cell_for(element_type) else {
                continue;
            };
            assert_eq!(
                mapping.abaqus_position.len(),
                mapping.cell_type.point_count(),
                "{element_type}"
            );
            assert!(
                mapping
                    .abaqus_position
                    .iter()
                    .all(|&p| p < element_type.node_count()),
                "{element_type}"
            );
            if element_type.family() == Family::Solid {
                assert!(
                    matches!(mapping.cell_type.code(), 10 | 12 | 13 | 24 | 25 | 26),
                    "{element_type}"
                );
            }
        }
    }
}

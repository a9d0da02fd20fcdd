//! Element types by their Abaqus names, with node counts and families.
//!
//! A closed set: the compiler checks that every match over it is exhaustive. The `TYPE=` of
//! `*ELEMENT` is looked up here; the physics of each family lives in `src/element/`.

use std::fmt;

macro_rules! element_types {
    ($( $variant:ident = $name:literal, $nodes:expr, $family:ident, $dim:expr; )*) => {
        /// An Abaqus element type.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub enum ElementType { $( $variant, )* }

        impl ElementType {
            /// All known types.
            pub const ALL: &'static [ElementType] = &[ $( ElementType::$variant, )* ];

            /// The Abaqus name (`C3D8RH`).
            pub fn name(self) -> &'static str {
                match self { $( ElementType::$variant => $name, )* }
            }

            /// Number of nodes in the connectivity.
            pub fn node_count(self) -> usize {
                match self { $( ElementType::$variant => $nodes, )* }
            }

            pub fn family(self) -> Family {
                match self { $( ElementType::$variant => Family::$family, )* }
            }

            /// Spatial dimension of the element's reference shape (0 point, 1 line, 2
            /// surface, 3 solid).
            pub fn dimension(self) -> u8 {
                match self { $( ElementType::$variant => $dim, )* }
            }

            /// Look up a `TYPE=` value (upper case, blanks removed).
            pub fn from_name(key: &str) -> Option<ElementType> {
                match key { $( $name => Some(ElementType::$variant), )* _ => None }
            }
        }
    };
}

/// What kind of element a type is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Family {
    /// 3D continuum.
    Solid,
    /// Axisymmetric and plane continuum.
    Planar,
    /// Membranes and surface elements (cavity walls, rebar hosts).
    Membrane,
    /// Shells.
    Shell,
    /// Beams and trusses.
    Line,
    /// Hydrostatic fluid elements (cavity boundaries).
    Fluid,
    /// Springs and dashpots.
    Connector,
    /// Point masses, rotary inertias and distributing coupling elements (DCOUP3D: the
    /// reference node of a `*DISTRIBUTING COUPLING`).
    Point,
    /// Rigid elements (discrete rigid surfaces).
    Rigid,
}

element_types! {
    C3D4 = "C3D4", 4, Solid, 3;
    C3D4H = "C3D4H", 4, Solid, 3;
    C3D6 = "C3D6", 6, Solid, 3;
    C3D6H = "C3D6H", 6, Solid, 3;
    C3D8 = "C3D8", 8, Solid, 3;
    C3D8R = "C3D8R", 8, Solid, 3;
    C3D8H = "C3D8H", 8, Solid, 3;
    C3D8RH = "C3D8RH", 8, Solid, 3;
    C3D8I = "C3D8I", 8, Solid, 3;
    C3D10 = "C3D10", 10, Solid, 3;
    C3D10H = "C3D10H", 10, Solid, 3;
    C3D10M = "C3D10M", 10, Solid, 3;
    C3D15 = "C3D15", 15, Solid, 3;
    C3D20 = "C3D20", 20, Solid, 3;
    C3D20R = "C3D20R", 20, Solid, 3;
    C3D20H = "C3D20H", 20, Solid, 3;
    C3D20RH = "C3D20RH", 20, Solid, 3;
    CAX3 = "CAX3", 3, Planar, 2;
    CAX4 = "CAX4", 4, Planar, 2;
    CAX4H = "CAX4H", 4, Planar, 2;
    CAX4R = "CAX4R", 4, Planar, 2;
    CAX6 = "CAX6", 6, Planar, 2;
    CAX8 = "CAX8", 8, Planar, 2;
    CAX8R = "CAX8R", 8, Planar, 2;
    CGAX4H = "CGAX4H", 4, Planar, 2;
    CPS3 = "CPS3", 3, Planar, 2;
    CPS4 = "CPS4", 4, Planar, 2;
    CPS4R = "CPS4R", 4, Planar, 2;
    CPS6 = "CPS6", 6, Planar, 2;
    CPS8 = "CPS8", 8, Planar, 2;
    CPS8R = "CPS8R", 8, Planar, 2;
    CPE3 = "CPE3", 3, Planar, 2;
    CPE4 = "CPE4", 4, Planar, 2;
    CPE4R = "CPE4R", 4, Planar, 2;
    CPE6 = "CPE6", 6, Planar, 2;
    CPE8 = "CPE8", 8, Planar, 2;
    CPE8R = "CPE8R", 8, Planar, 2;
    M3D3 = "M3D3", 3, Membrane, 2;
    M3D4 = "M3D4", 4, Membrane, 2;
    M3D4R = "M3D4R", 4, Membrane, 2;
    M3D6 = "M3D6", 6, Membrane, 2;
    M3D8 = "M3D8", 8, Membrane, 2;
    M3D8R = "M3D8R", 8, Membrane, 2;
    SFM3D3 = "SFM3D3", 3, Membrane, 2;
    SFM3D4 = "SFM3D4", 4, Membrane, 2;
    SFM3D4R = "SFM3D4R", 4, Membrane, 2;
    SFM3D6 = "SFM3D6", 6, Membrane, 2;
    SFM3D8 = "SFM3D8", 8, Membrane, 2;
    SFM3D8R = "SFM3D8R", 8, Membrane, 2;
    SFMGAX1 = "SFMGAX1", 2, Membrane, 1;
    MGAX1 = "MGAX1", 2, Membrane, 1;
    MAX1 = "MAX1", 2, Membrane, 1;
    S3 = "S3", 3, Shell, 2;
    S3R = "S3R", 3, Shell, 2;
    S4 = "S4", 4, Shell, 2;
    S4R = "S4R", 4, Shell, 2;
    S6 = "S6", 6, Shell, 2;
    S8 = "S8", 8, Shell, 2;
    S8R = "S8R", 8, Shell, 2;
    B31 = "B31", 2, Line, 1;
    B31R = "B31R", 2, Line, 1;
    B32 = "B32", 3, Line, 1;
    B32R = "B32R", 3, Line, 1;
    T3D2 = "T3D2", 2, Line, 1;
    T3D3 = "T3D3", 3, Line, 1;
    F3D3 = "F3D3", 4, Fluid, 2;
    F3D4 = "F3D4", 5, Fluid, 2;
    SPRINGA = "SPRINGA", 2, Connector, 1;
    SPRING1 = "SPRING1", 1, Connector, 0;
    SPRING2 = "SPRING2", 2, Connector, 1;
    DASHPOTA = "DASHPOTA", 2, Connector, 1;
    DASHPOT1 = "DASHPOT1", 1, Connector, 0;
    DASHPOT2 = "DASHPOT2", 2, Connector, 1;
    MASS = "MASS", 1, Point, 0;
    ROTARYI = "ROTARYI", 1, Point, 0;
    DCOUP3D = "DCOUP3D", 1, Point, 0;
    R3D3 = "R3D3", 3, Rigid, 2;
    R3D4 = "R3D4", 4, Rigid, 2;
    RAX2 = "RAX2", 2, Rigid, 1;
    R2D2 = "R2D2", 2, Rigid, 1;
}

impl fmt::Display for ElementType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn node_counts_of_the_deck_language_issue() {
        // Abaqus Analysis User's Guide, element libraries: node counts of each type. F3D3 and
        // F3D4 carry the cavity reference node as their first node (Abaqus hydrostatic fluid
        // element library).
        let expected = [
            ("C3D4", 4),
            ("C3D6", 6),
            ("C3D8", 8),
            ("C3D8R", 8),
            ("C3D8H", 8),
            ("C3D8RH", 8),
            ("C3D10", 10),
            ("C3D20", 20),
            ("C3D20R", 20),
            ("SFM3D4", 4),
            ("SFM3D4R", 4),
            ("M3D4", 4),
            ("F3D3", 4),
            ("F3D4", 5),
            ("CAX4", 4),
            ("CAX4H", 4),
            ("CGAX4H", 4),
            ("SFMGAX1", 2),
            ("MGAX1", 2),
            ("SPRINGA", 2),
            ("SPRING1", 1),
            ("SPRING2", 2),
            ("DASHPOTA", 2),
            ("DASHPOT1", 1),
            ("DASHPOT2", 2),
            ("MASS", 1),
            ("ROTARYI", 1),
        ];
        for (name, n) in expected {
            let t = ElementType::from_name(name).unwrap_or_else(|| panic!("{name} missing"));
            assert_eq!(t.node_count(), n, "{name}");
            assert_eq!(t.name(), name);
        }
    }
}

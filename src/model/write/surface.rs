//! `*SURFACE` (element faces one per line, node surfaces with their area weights,
//! analytical SEGMENTS/CYLINDER/REVOLUTION with their axis lines and profile) and
//! `*ORIENTATION`.
//!
//! An element surface given without face identifiers (the free faces of a set) is written
//! with the faces it resolved to, which reads back to the same faces.

use super::{name, num, nums, push_line, Writer};
use crate::model::orientation::OrientationPoints;
use crate::model::surface::{AnalyticShape, Segment, SurfaceKind};
use std::fmt::Write;

pub fn write_surfaces(w: &Writer<'_>, s: &mut String) {
    for surface in &w.model.surfaces.list[w.window.lists.surfaces.clone()] {
        let n = name(&surface.name, &surface.key);
        match &surface.kind {
            SurfaceKind::Element(faces) => {
                let _ = writeln!(s, "*SURFACE, NAME={n}, TYPE=ELEMENT");
                for &(e, face) in faces {
                    let _ = writeln!(s, "{}, {}", w.element(e), face.name());
                }
            }
            SurfaceKind::Node(nodes) => {
                let _ = writeln!(s, "*SURFACE, NAME={n}, TYPE=NODE");
                for &(node, area) in nodes {
                    let _ = writeln!(s, "{}, {}", w.node(node), num(area));
                }
            }
            SurfaceKind::Analytic(a) => {
                let _ = write!(s, "*SURFACE, NAME={n}, TYPE={}", surface.kind.type_name());
                if a.fillet_radius != 0.0 {
                    let _ = write!(s, ", FILLET RADIUS={}", num(a.fillet_radius));
                }
                s.push('\n');
                let p3 = |p: [f64; 3]| nums(&p);
                match a.shape {
                    AnalyticShape::Segments => {}
                    AnalyticShape::Cylinder {
                        origin,
                        x_point,
                        generator_point,
                    } => {
                        push_line(s, &[p3(origin), p3(x_point)].concat());
                        push_line(s, &p3(generator_point));
                    }
                    AnalyticShape::Revolution { origin, axis_point } => {
                        push_line(s, &[p3(origin), p3(axis_point)].concat());
                    }
                }
                for seg in &a.profile {
                    let p2 = |p: [f64; 2]| format!("{}, {}", num(p[0]), num(p[1]));
                    let _ = match seg {
                        Segment::Start(p) => writeln!(s, "START, {}", p2(*p)),
                        Segment::Line(p) => writeln!(s, "LINE, {}", p2(*p)),
                        Segment::Circle { end, centre } => {
                            writeln!(s, "CIRCL, {}, {}", p2(*end), p2(*centre))
                        }
                        Segment::Parabola { middle, end } => {
                            writeln!(s, "PARAB, {}, {}", p2(*middle), p2(*end))
                        }
                    };
                }
            }
        }
    }
}

pub fn write_orientations(w: &Writer<'_>, s: &mut String) {
    for o in &w.model.orientations.list[w.window.lists.orientations.clone()] {
        let definition = match o.points {
            OrientationPoints::Coordinates { .. } => "COORDINATES",
            OrientationPoints::Nodes { .. } => "NODES",
            OrientationPoints::OffsetToNodes { .. } => "OFFSET TO NODES",
        };
        let _ = writeln!(
            s,
            "*ORIENTATION, NAME={}, SYSTEM={}, DEFINITION={definition}",
            name(&o.name, &o.key),
            o.system.name()
        );
        match o.points {
            OrientationPoints::Coordinates { a, b, c } => {
                push_line(s, &nums(&[a, b, c].concat()));
            }
            OrientationPoints::Nodes { a, b, c } => {
                let mut f = vec![w.node(a).to_string(), w.node(b).to_string()];
                f.extend(c.map(|c| w.node(c).to_string()));
                push_line(s, &f);
            }
            OrientationPoints::OffsetToNodes { a, b, c } => {
                let mut f = vec![a.to_string(), b.to_string()];
                if c != 0 {
                    f.push(c.to_string());
                }
                push_line(s, &f);
            }
        }
        let (axis, angle) = o.additional_rotation;
        let _ = writeln!(s, "{axis}, {}", num(angle));
    }
}

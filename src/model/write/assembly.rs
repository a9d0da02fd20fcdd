//! `*PART ... *END PART`, `*ASSEMBLY`, `*INSTANCE ... *END INSTANCE` and `*END ASSEMBLY`:
//! a model read from parts and instances written with the same parts and instances.
//!
//! Each part is written from what the model keeps of it ([`crate::model::part::Part`]: its
//! own labels, coordinates, sets, surfaces, orientations, sections and rebar), with the same
//! area writers as a flat model. The assembly then repeats the order the model's lists were
//! filled in: the definitions made before an instance (nodes, elements, sets, surfaces,
//! orientations, sections and rebar outside any part, in each list's window up to the
//! instance's copies), then the `*INSTANCE` with its data lines as read (which copies the part
//! again, with the same generated labels), and so on; what follows the last instance is
//! written before `*END ASSEMBLY`, except sections and rebar, which keep their usual place
//! after the materials. Nodes and elements of instances are written `Instance.label`.

use super::{name, num, section, write_mesh_level, Window, Writer};
use crate::deck::normalize::label_key;
use crate::model::orientation::Orientations;
use crate::model::part::{ListRanges, Part};
use crate::model::section::Sections;
use crate::model::Model;
use std::fmt::Write;

/// The part's definitions as a model of their own, for the area writers.
fn part_model(part: &Part) -> Model {
    let mut orientations = Orientations::default();
    for o in &part.orientations {
        // Keys are unique within a part (a second definition was refused when read).
        let _ = orientations.add(o.clone());
    }
    Model {
        mesh: part.mesh.clone(),
        surfaces: part.surfaces.clone(),
        orientations,
        sections: Sections {
            list: part.sections.clone(),
            rebar: part.rebar.clone(),
            by_element: Vec::new(),
        },
        ..Model::default()
    }
}

/// Every part, in definition order.
pub fn write_parts(w: &Writer<'_>, s: &mut String) {
    for part in &w.model.parts.list {
        let _ = writeln!(s, "*PART, NAME={}", name(&part.name, &part.key));
        let model = part_model(part);
        let pw = Writer::new(&model);
        write_mesh_level(&pw, s);
        section::write_sections(&pw, s);
        s.push_str("*END PART\n");
    }
}

/// The assembly: instances and the definitions between them; leaves the writer's window
/// on the sections and rebar that follow the last instance.
pub fn write_assembly(w: &mut Writer<'_>, s: &mut String) {
    let model = w.model;
    let all = Window::all(model);
    if let Some(a) = &model.parts.assembly {
        let _ = writeln!(s, "*ASSEMBLY, NAME={}", name(a, &label_key(a)));
    }
    // Where the definitions not yet written begin, in each list.
    let mut from = Window::default();
    for (k, inst) in model.mesh.instances.list.iter().enumerate() {
        let c = &inst.copies;
        w.window = Window {
            nodes: from.nodes.start..inst.nodes.start as usize,
            elements: from.elements.start..inst.elements.start as usize,
            lists: from.lists.up_to(c),
        };
        write_mesh_level(w, s);
        section::write_sections(w, s);
        let part = model.parts.list.iter().find(|p| p.name == inst.part);
        let part_name = part.map_or_else(|| inst.part.clone(), |p| name(&p.name, &p.key));
        let _ = writeln!(
            s,
            "*INSTANCE, NAME={}, PART={part_name}",
            w.instance_names[k]
        );
        let p = &inst.placement;
        let _ = writeln!(s, "{}", super::nums(&p.translation).join(", "));
        if let Some(r) = p.rotation {
            let f: Vec<String> = r.iter().map(|&x| num(x)).collect();
            let _ = writeln!(s, "{}", f.join(", "));
        }
        s.push_str("*END INSTANCE\n");
        from = Window {
            nodes: inst.nodes.end as usize..inst.nodes.end as usize,
            elements: inst.elements.end as usize..inst.elements.end as usize,
            lists: c.past(),
        };
    }
    let rest = from.lists.up_to(&all.lists.past());
    w.window = Window {
        nodes: from.nodes.start..all.nodes.end,
        elements: from.elements.start..all.elements.end,
        lists: ListRanges {
            sections: 0..0,
            rebar: 0..0,
            ..rest.clone()
        },
    };
    write_mesh_level(w, s);
    if model.parts.assembly.is_some() {
        s.push_str("*END ASSEMBLY\n");
    }
    w.window = Window {
        lists: ListRanges {
            sections: rest.sections,
            rebar: rest.rebar,
            ..ListRanges::default()
        },
        ..Window::default()
    };
}

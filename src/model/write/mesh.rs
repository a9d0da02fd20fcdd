//! Heading, `*PARAMETER` table, nodes, elements (one `*ELEMENT` block per run of equal
//! types) and node and element sets (members listed, in set order).
//!
//! Only the writer's window is written: the whole mesh of a flat model; the definitions
//! between two instances when the [`super::assembly`] writer calls it. [`write_mesh_deck`]
//! writes part instances flat (renumbered labels, [`super::Writer::flat`]).

use super::{name, Label, Writer};
use crate::model::mesh::Set;
use crate::model::Model;
use std::fmt::Write;

/// Deck text of the model's heading and mesh. Coordinates are written with 17 significant
/// digits, so that they read back bit for bit.
pub fn write_mesh_deck(model: &Model) -> String {
    let w = Writer::flat(model);
    let mut s = String::new();
    write_heading(&w, &mut s);
    write_mesh(&w, &mut s);
    s
}

pub fn write_heading(w: &Writer<'_>, s: &mut String) {
    s.push_str("*HEADING\n");
    for line in w.model.heading.lines() {
        let _ = writeln!(s, "{line}");
    }
}

/// The parameter values in force, as constants (nothing in the written deck refers to
/// them: every value is already substituted).
pub fn write_parameters(w: &Writer<'_>, s: &mut String) {
    use crate::deck::parameter::Value;
    if w.model.parameters.is_empty() {
        return;
    }
    s.push_str("*PARAMETER\n");
    for (n, v) in &w.model.parameters {
        match v {
            Value::Number(x) => {
                let _ = writeln!(s, "{n} = {}", super::num(*x));
            }
            Value::Text(t) => {
                let _ = writeln!(s, "{n} = '{t}'");
            }
        }
    }
}

pub fn write_mesh(w: &Writer<'_>, s: &mut String) {
    let mesh = &w.model.mesh;
    let win = &w.window;
    if !win.nodes.is_empty() {
        s.push_str("*NODE\n");
        for i in win.nodes.clone() {
            let x = mesh.nodes.coords[i];
            let _ = writeln!(
                s,
                "{}, {:?}, {:?}, {:?}",
                w.node(i as u32),
                x[0],
                x[1],
                x[2]
            );
        }
    }
    // One *ELEMENT block per run of equal types, in definition order.
    let els = &mesh.elements;
    let mut e = win.elements.start;
    while e < win.elements.end {
        let ty = els.types[e];
        let _ = writeln!(s, "*ELEMENT, TYPE={}", ty.name());
        while e < win.elements.end && els.types[e] == ty {
            let _ = write!(s, "{}", w.element(e as u32));
            for (k, &n) in els.nodes(e as u32).iter().enumerate() {
                // Abaqus data lines hold at most 16 entries: continue after a comma.
                if k > 0 && k % 15 == 0 {
                    s.push_str(",\n");
                    let _ = write!(s, "{}", w.node(n));
                } else {
                    let _ = write!(s, ", {}", w.node(n));
                }
            }
            s.push('\n');
            e += 1;
        }
    }
    write_sets(s, "NSET", &mesh.nsets.sets[win.lists.nsets.clone()], |m| {
        w.node(m)
    });
    write_sets(
        s,
        "ELSET",
        &mesh.elsets.sets[win.lists.elsets.clone()],
        |m| w.element(m),
    );
}

fn write_sets<'w>(s: &mut String, kw: &str, sets: &[Set], label: impl Fn(u32) -> Label<'w>) {
    for set in sets {
        let _ = writeln!(s, "*{kw}, {kw}={}", name(&set.name, &set.key));
        for chunk in set.members.chunks(16) {
            let line: Vec<String> = chunk.iter().map(|&m| label(m).to_string()).collect();
            let _ = writeln!(s, "{}", line.join(", "));
        }
    }
}

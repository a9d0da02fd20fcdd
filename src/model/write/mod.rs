//! Writing a model back as a deck: [`write_deck`] writes the whole flattened model (every
//! definition the model database keeps) as an Abaqus deck that tread reads back to the same
//! model; [`write_mesh_deck`] writes the heading and the mesh only.
//!
//! One file per area, in the order the deck is written: [`mesh`] (heading, parameters,
//! nodes, elements, sets), [`surface`] (surfaces, orientations), [`constraint`],
//! [`material`], [`section`], [`interaction`], [`cavity`], [`amplitude`], [`step`] (model
//! history data and the steps with their boundaries and loads) and [`output`] (a step's
//! output requests). [`compare`] renders a model with its deck spans masked, which is what
//! "the same model" means for the round trip.
//!
//! Numbers are written with Rust's shortest round-trip formatting (`{:?}`), so every f64
//! reads back bit for bit. Names are written as the deck gave them, quoted where the lookup
//! key kept case or blanks ([`Writer::name`]). `*PARAMETER` references are not written:
//! the model holds substituted values; the parameter table itself is written as
//! `*PARAMETER` definitions, unused by the rest of the deck.
//!
//! What the model does not keep cannot be written; each area's module names its losses in
//! its doc comment (e.g. CONTACT OUTPUT's SURFACE=, *DSLOAD's FOLLOWER, *AMPLITUDE's
//! SMOOTH=). The written deck reads back to the same model nevertheless, because the model
//! never held them.

pub mod amplitude;
pub mod assembly;
pub mod cavity;
pub mod compare;
pub mod constraint;
pub mod interaction;
pub mod material;
pub mod mesh;
pub mod output;
pub mod section;
pub mod step;
pub mod surface;

pub use mesh::write_mesh_deck;

use super::mesh::{ElemIx, ElemRef, NodeIx, NodeRef};
use super::part::ListRanges;
use super::Model;
use crate::deck::normalize::label_key;

/// Deck text of the whole model: heading, parameters, mesh, surfaces, orientations,
/// constraints, materials, sections, interactions, fluid cavities, amplitudes, model history
/// data and the steps. A model read from parts and instances is written with the same
/// `*PART`s, `*ASSEMBLY` and `*INSTANCE`s ([`assembly`]), so that its labels and instance
/// table read back as they were.
pub fn write_deck(model: &Model) -> String {
    let mut w = Writer::new(model);
    let mut s = String::new();
    mesh::write_heading(&w, &mut s);
    mesh::write_parameters(&w, &mut s);
    if model.parts.is_empty() {
        write_mesh_level(&w, &mut s);
    } else {
        assembly::write_parts(&w, &mut s);
        assembly::write_assembly(&mut w, &mut s);
    }
    constraint::write_constraints(&w, &mut s);
    material::write_materials(&w, &mut s);
    section::write_sections(&w, &mut s);
    interaction::write_interactions(&w, &mut s);
    cavity::write_cavities(&w, &mut s);
    amplitude::write_amplitudes(&w, &mut s);
    step::write_model_history(&w, &mut s);
    step::write_steps(&w, &mut s);
    s
}

/// The definitions whose order among each other the model keeps, and which part instances
/// interleave: nodes, elements, sets, surfaces, orientations (within the writer's window).
fn write_mesh_level(w: &Writer<'_>, s: &mut String) {
    mesh::write_mesh(w, s);
    surface::write_surfaces(w, s);
    surface::write_orientations(w, s);
}

/// [`write_deck`], checked: the text is read back (as the file `path`, which names it in
/// diagnostics) and must give the same model ([`compare::same_model`]). The error says why
/// not: the diagnostics of the written text or where the two models first differ.
pub fn write_verified_deck(model: &Model, path: &std::path::Path) -> Result<String, String> {
    let text = write_deck(model);
    let (deck, again, diags) = crate::load_text(path, &text, &crate::ReadOptions::default());
    if diags.has_errors() {
        let sorted = diags.sorted();
        return Err(crate::diag::render(&sorted, &deck.sources, false));
    }
    let (a, b) = (compare::span_free(model), compare::span_free(&again));
    match compare::first_difference(&a, &b) {
        None => Ok(text),
        Some(d) => Err(d),
    }
}

/// The model being written: the labels the written deck gives its nodes and elements, and
/// the window of the model's lists the area writers write (all of each list, except while
/// the [`assembly`] writer writes the definitions between two instances).
pub struct Writer<'m> {
    pub model: &'m Model,
    /// For each instance, its name as written (`Name.17` refers to its nodes and elements).
    instance_names: Vec<String>,
    /// Labels of a flat deck: instance nodes and elements renumbered ([`Writer::flat`]).
    flat: Option<(Vec<u32>, Vec<u32>)>,
    pub window: Window,
}

/// Index ranges of the model's lists an area writer writes: nodes, elements and the six
/// lists parts add to ([`ListRanges`], which also records an instance's copies).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Window {
    pub nodes: std::ops::Range<usize>,
    pub elements: std::ops::Range<usize>,
    pub lists: ListRanges,
}

impl Window {
    /// Every entry of every list.
    pub fn all(model: &Model) -> Self {
        Window {
            nodes: 0..model.mesh.nodes.len(),
            elements: 0..model.mesh.elements.len(),
            lists: ListRanges::whole(model),
        }
    }
}

/// A node or element label as a data field: a label, or `Instance.label` for one of a part
/// instance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Label<'w> {
    Plain(u32),
    Qualified(&'w str, u32),
}

impl std::fmt::Display for Label<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Label::Plain(l) => write!(f, "{l}"),
            Label::Qualified(instance, l) => write!(f, "{instance}.{l}"),
        }
    }
}

impl<'m> Writer<'m> {
    /// The model's own labels; nodes and elements of part instances as `Instance.label`.
    pub fn new(model: &'m Model) -> Self {
        Writer {
            model,
            instance_names: model
                .mesh
                .instances
                .list
                .iter()
                .map(|i| name(&i.name, &i.key))
                .collect(),
            flat: None,
            window: Window::all(model),
        }
    }

    /// Labels for a flat deck (no `*INSTANCE`): those of part instances (generated labels
    /// above `INSTANCE_LABEL_BASE`, which a deck cannot hold) are renumbered after the
    /// largest assembly-level label, in index order.
    pub fn flat(model: &'m Model) -> Self {
        Writer {
            flat: Some((
                flat_labels(&model.mesh.nodes.labels),
                flat_labels(&model.mesh.elements.labels),
            )),
            ..Writer::new(model)
        }
    }

    pub fn node(&self, n: NodeIx) -> Label<'_> {
        let mesh = &self.model.mesh;
        if let Some((nodes, _)) = &self.flat {
            return Label::Plain(nodes[n as usize]);
        }
        self.label(
            mesh.nodes.labels[n as usize],
            mesh.instances.position_of_node(n),
        )
    }

    pub fn element(&self, e: ElemIx) -> Label<'_> {
        let mesh = &self.model.mesh;
        if let Some((_, elements)) = &self.flat {
            return Label::Plain(elements[e as usize]);
        }
        self.label(
            mesh.elements.labels[e as usize],
            mesh.instances.position_of_element(e),
        )
    }

    fn label(&self, label: u32, instance: Option<usize>) -> Label<'_> {
        match instance {
            Some(k) => Label::Qualified(
                &self.instance_names[k],
                self.model.mesh.instances.list[k].local_label(label),
            ),
            None => Label::Plain(label),
        }
    }

    /// A node reference as a data field: the label or the set's name.
    pub fn node_ref(&self, r: NodeRef) -> String {
        match r {
            NodeRef::Node(n) => self.node(n).to_string(),
            NodeRef::Set(i) => self.nset(i),
        }
    }

    /// An element reference as a data field.
    pub fn elem_ref(&self, r: ElemRef) -> String {
        match r {
            ElemRef::Element(e) => self.element(e).to_string(),
            ElemRef::Set(i) => self.elset(i),
        }
    }

    pub fn nset(&self, i: usize) -> String {
        let s = &self.model.mesh.nsets.sets[i];
        name(&s.name, &s.key)
    }

    pub fn elset(&self, i: usize) -> String {
        let s = &self.model.mesh.elsets.sets[i];
        name(&s.name, &s.key)
    }
}

fn flat_labels(labels: &[u32]) -> Vec<u32> {
    use super::mesh::INSTANCE_LABEL_BASE;
    let mut next = labels
        .iter()
        .copied()
        .filter(|&l| l < INSTANCE_LABEL_BASE)
        .max()
        .unwrap_or(0);
    labels
        .iter()
        .map(|&l| {
            if l < INSTANCE_LABEL_BASE {
                l
            } else {
                next += 1;
                next
            }
        })
        .collect()
}

/// A name as a parameter value or data field that reads back to the same display name and
/// lookup key: as written when its key is what reading it gives, else quoted (the key kept
/// case or blanks, so the deck quoted it).
pub fn name(display: &str, key: &str) -> String {
    let quoted = display.len() >= 2 && display.starts_with('"') && display.ends_with('"');
    if (reads_back_unquoted(display) || quoted) && label_key(display) == key {
        display.to_string()
    } else {
        format!("\"{key}\"")
    }
}

/// A name the model keeps only as written (no lookup key): plain when that is safe, else
/// quoted (quotes keep the text as it is).
pub fn text_name(display: &str) -> String {
    if reads_back_unquoted(display) && !display.contains(['=', '*', '<', '>']) {
        display.to_string()
    } else {
        format!("\"{display}\"")
    }
}

/// Whether the text reads back as itself unquoted: a `bare_value` of `grammar/deck.pest`
/// (no comma, quote or line break, blanks only inside; `=`, `*`, `<` and anything else
/// allowed). A name read unquoted is such a text, and only unquoted does it read back:
/// quoted, the key would keep the case of the display name. (`<` is substituted again only
/// if the display holds a `<name>` of a defined parameter, which substitution itself
/// cannot leave behind unless a parameter's text does; the read-back check would say so.)
fn reads_back_unquoted(display: &str) -> bool {
    !display.is_empty()
        && display.trim_matches([' ', '\t']) == display
        && !display.contains([',', '"', '\n', '\r'])
}

/// A name given only by its lookup key (upper case unless it was quoted).
pub fn key_name(key: &str) -> String {
    name(key, key)
}

/// An f64 in the shortest text that reads back bit for bit.
pub fn num(x: f64) -> String {
    format!("{x:?}")
}

/// Numbers as data fields.
pub fn nums(xs: &[f64]) -> Vec<String> {
    xs.iter().map(|&x| num(x)).collect()
}

/// Data fields joined by ", ", at most `per_line` to a line (lines continue as separate
/// data lines: for keywords whose data stream over line ends).
pub fn push_stream(s: &mut String, fields: &[String], per_line: usize) {
    for chunk in fields.chunks(per_line.max(1)) {
        s.push_str(&chunk.join(", "));
        s.push('\n');
    }
}

/// One data line.
pub fn push_line(s: &mut String, fields: &[String]) {
    s.push_str(&fields.join(", "));
    s.push('\n');
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The model of `deck` written back reads back to the same model.
    fn round_trips(deck: &str) {
        let path = std::path::Path::new("fuzz.inp");
        let (_, model, diags) = crate::load_text(path, deck, &crate::ReadOptions::default());
        assert!(!diags.has_errors(), "{deck:?} does not build a model");
        if let Err(why) = write_verified_deck(&model, path) {
            panic!("{deck:?} does not round-trip: {why}");
        }
    }

    /// Requirement: names read unquoted keep their spelling through the writer, whatever
    /// the grammar accepts unquoted (found by `fuzz/fuzz_targets/deck.rs`, minimised).
    #[test]
    fn unquoted_names_with_equals_or_star_round_trip() {
        round_trips("*MATERIAL,NAME==a");
        round_trips("*MATERIAL, NAME=b=c\n*MATERIAL, NAME=x*y\n*MATERIAL, NAME=\"Tread Rubber\"");
        round_trips("*MATERIAL, NAME=*x\n*MATERIAL, NAME=a<b\n*MATERIAL, NAME=c\u{a0}");
        assert_eq!(name("b=c", "B=C"), "b=c");
        assert_eq!(text_name("b=c"), "\"b=c\"");
    }
}

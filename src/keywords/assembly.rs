//! `*PART`, `*END PART`, `*ASSEMBLY`, `*END ASSEMBLY`, `*INSTANCE`, `*END INSTANCE`.
//!
//! Parts and instances are flattened into one model (Abaqus Analysis User's Guide, "Defining
//! an assembly"): while a `*PART` is open the model's mesh and surfaces are set aside and
//! the part's own are read into their place, so `*NODE`, `*ELEMENT`, `*NSET`, `*ELSET` and
//! `*SURFACE` decode a part exactly as they decode a flat deck. Each `*INSTANCE` then copies
//! its part into the model with fresh global labels (see [`INSTANCE_LABEL_BASE`]),
//! transformed coordinates, and sets and surfaces renamed `Instance.NAME`.
//!
//! `*INSTANCE` data lines (Abaqus Keywords Reference, `*INSTANCE`):
//! - first line (optional): translation `x, y, z`;
//! - second line (optional): rotation `a_x, a_y, a_z, b_x, b_y, b_z, angle` about the axis
//!   from point a to point b, angle in degrees (right-hand rule), applied after the
//!   translation.

use super::decode::Decoder;
use super::registry::{required, KeywordSpec, ParamKind::*, Placement, Support};
use crate::deck::block::Block;
use crate::deck::source::Span;
use crate::diag::{did_you_mean, Diagnostic};
use crate::model::material::NameRef;
use crate::model::mesh::{Instance, Mesh, INSTANCE_LABEL_BASE};
use crate::model::orientation::OrientationPoints;
use crate::model::part::{ListRanges, Part, Placement as InstancePlacement};
use crate::model::section::SectionKind;
use crate::model::surface::Surfaces;

pub const SPECS: &[KeywordSpec] = &[
    KeywordSpec {
        name: "PART",
        placement: Placement::Model,
        params: &[required("NAME", Label, "name of the part")],
        open_params: false,
        data: "none",
        doc: "Begins a part definition: nodes, elements, sets and surfaces up to *END PART belong to the part and enter the model only through *INSTANCE.",
        support: Support::Model,
        decode: part,
    },
    KeywordSpec {
        name: "END PART",
        placement: Placement::Model,
        params: &[],
        open_params: false,
        data: "none",
        doc: "Ends a part definition.",
        support: Support::Model,
        decode: end_part,
    },
    KeywordSpec {
        name: "ASSEMBLY",
        placement: Placement::Model,
        params: &[required("NAME", Label, "name of the assembly")],
        open_params: false,
        data: "none",
        doc: "Begins the assembly: instances of parts, and assembly-level nodes, sets and constraints.",
        support: Support::Model,
        decode: assembly,
    },
    KeywordSpec {
        name: "END ASSEMBLY",
        placement: Placement::Model,
        params: &[],
        open_params: false,
        data: "none",
        doc: "Ends the assembly.",
        support: Support::Model,
        decode: end_assembly,
    },
    KeywordSpec {
        name: "INSTANCE",
        placement: Placement::Model,
        params: &[
            required("NAME", Label, "name of the instance, used as `Name.label` and `Name.SET`"),
            required("PART", Label, "the part to place"),
        ],
        open_params: false,
        data: "optional: translation x, y, z; optional second line: a_x, a_y, a_z, b_x, b_y, b_z, angle (degrees) of a rotation about the axis a→b",
        doc: "Places a copy of a part in the assembly.",
        support: Support::Model,
        decode: instance,
    },
    KeywordSpec {
        name: "END INSTANCE",
        placement: Placement::Model,
        params: &[],
        open_params: false,
        data: "none",
        doc: "Ends an instance.",
        support: Support::Model,
        decode: end_instance,
    },
];

/// Decoding bookkeeping of one part (the part itself is in `model.parts`, same index).
#[derive(Debug)]
pub struct PartBook {
    /// Lengths of the model's section, rebar and orientation lists when the part opened
    /// (what the part defines follows).
    section_start: usize,
    rebar_start: usize,
    orientation_start: usize,
    pub instanced: bool,
}

/// What the model held before a `*PART` opened, restored at `*END PART`.
#[derive(Debug, Default)]
struct SetAside {
    mesh: Mesh,
    surfaces: Surfaces,
    pending: super::mesh::MeshPending,
}

/// Parts read so far and which of `*PART`, `*ASSEMBLY`, `*INSTANCE` is open.
#[derive(Debug, Default)]
pub struct AssemblyState {
    pub parts: Vec<PartBook>,
    open_part: Option<usize>,
    set_aside: Option<SetAside>,
    assembly: Option<Span>,
    instance: Option<Span>,
    next_label_offset: u32,
}

fn part(b: &Block, cx: &mut Decoder<'_>) {
    close_open_part(cx, b.span, "a new *PART");
    let Some(v) = b.value("NAME") else { return };
    let key = v.label_key();
    if let Some(i) = cx.model.parts.index_of(&key) {
        let first = cx.model.parts.list[i].origin;
        cx.emit(
            Diagnostic::error(
                "tread::deck::duplicate_part",
                format!("part {} is defined twice", v.text),
            )
            .with_label(v.span, "second definition")
            .with_note(first, "first defined here")
            .with_help("give every part its own name"),
        );
        return;
    }
    if let Some(asm) = cx.pending.assembly.assembly {
        cx.emit(
            Diagnostic::error(
                "tread::deck::part_in_assembly",
                format!("part {} is defined inside *ASSEMBLY", v.text),
            )
            .with_label(b.name.span, "inside the assembly")
            .with_note(asm, "the assembly opened here")
            .with_help("define parts before *ASSEMBLY"),
        );
    }
    let set_aside = SetAside {
        mesh: std::mem::take(&mut cx.model.mesh),
        surfaces: std::mem::take(&mut cx.model.surfaces),
        pending: std::mem::take(&mut cx.pending.mesh),
    };
    cx.model.parts.list.push(Part {
        name: v.text.clone(),
        key: key.clone(),
        origin: b.span,
        ..Part::default()
    });
    let st = &mut cx.pending.assembly;
    st.set_aside = Some(set_aside);
    st.parts.push(PartBook {
        section_start: cx.model.sections.list.len(),
        rebar_start: cx.model.sections.rebar.len(),
        orientation_start: cx.model.orientations.list.len(),
        instanced: false,
    });
    st.open_part = Some(st.parts.len() - 1);
    cx.scope.part = Some(key);
}

/// Close the open part (if any): resolve its own references, store it, give the model back.
fn finish_part(cx: &mut Decoder<'_>) {
    let Some(i) = cx.pending.assembly.open_part.take() else {
        return;
    };
    super::mesh::resolve_mesh_pending(cx);
    let mesh = std::mem::take(&mut cx.model.mesh);
    let surfaces = std::mem::take(&mut cx.model.surfaces);
    let aside = cx.pending.assembly.set_aside.take().unwrap_or_default();
    cx.model.mesh = aside.mesh;
    cx.model.surfaces = aside.surfaces;
    cx.pending.mesh = aside.pending;
    let Some(p) = cx.pending.assembly.parts.get(i) else {
        return;
    };
    let (section_start, rebar_start, orientation_start) =
        (p.section_start, p.rebar_start, p.orientation_start);
    let sections = &mut cx.model.sections;
    let part_sections = sections
        .list
        .split_off(section_start.min(sections.list.len()));
    let part_rebar = sections
        .rebar
        .split_off(rebar_start.min(sections.rebar.len()));
    let part_orientations = cx.model.orientations.split_off(orientation_start);
    if let Some(p) = cx.model.parts.list.get_mut(i) {
        p.mesh = mesh;
        p.surfaces = surfaces;
        p.sections = part_sections;
        p.rebar = part_rebar;
        p.orientations = part_orientations;
    }
    cx.scope.part = None;
}

/// A part left open where something else begins: report, then close it.
fn close_open_part(cx: &mut Decoder<'_>, at: Span, what: &str) {
    if let Some(i) = cx.pending.assembly.open_part {
        let name = cx.model.parts.list[i].name.clone();
        let origin = cx.model.parts.list[i].origin;
        cx.emit(
            Diagnostic::error(
                "tread::deck::unclosed_part",
                format!("part {name} has no *END PART before {what}"),
            )
            .with_label(at, "the part is still open here")
            .with_note(origin, "the part begins here")
            .with_help("end every part with *END PART"),
        );
        finish_part(cx);
    }
}

fn end_part(b: &Block, cx: &mut Decoder<'_>) {
    if cx.pending.assembly.open_part.is_none() {
        cx.emit(unmatched_end(b, "*PART"));
        return;
    }
    finish_part(cx);
}

fn unmatched_end(b: &Block, opener: &str) -> Diagnostic {
    Diagnostic::error(
        "tread::deck::unmatched_end",
        format!("{} without {opener}", b.display()),
    )
    .with_label(b.name.span, format!("no open {opener}"))
    .with_help(format!("remove it, or add the {opener} it closes"))
}

fn assembly(b: &Block, cx: &mut Decoder<'_>) {
    close_open_part(cx, b.span, "*ASSEMBLY");
    if let Some(first) = cx.pending.assembly.assembly {
        cx.emit(
            Diagnostic::error(
                "tread::deck::duplicate_assembly",
                "a model has one assembly; this is the second *ASSEMBLY",
            )
            .with_label(b.name.span, "second assembly")
            .with_note(first, "the first assembly opened here")
            .with_help("put all instances in one *ASSEMBLY ... *END ASSEMBLY"),
        );
    }
    cx.pending.assembly.assembly = Some(b.span);
    if let Some(v) = b.value("NAME") {
        cx.model
            .parts
            .assembly
            .get_or_insert_with(|| v.text.clone());
    }
    cx.scope.in_assembly = true;
}

fn end_assembly(b: &Block, cx: &mut Decoder<'_>) {
    if cx.pending.assembly.assembly.is_none() {
        cx.emit(unmatched_end(b, "*ASSEMBLY"));
    }
    // The span stays recorded so that a second *ASSEMBLY is reported.
    cx.scope.in_assembly = false;
}

fn end_instance(b: &Block, cx: &mut Decoder<'_>) {
    if cx.pending.assembly.instance.take().is_none() {
        cx.emit(unmatched_end(b, "*INSTANCE"));
    }
}

fn read_placement(b: &Block, cx: &mut Decoder<'_>) -> Option<InstancePlacement> {
    let mut p = InstancePlacement::default();
    let sources = cx.sources;
    let mut lines = b.data.iter();
    if let Some(line) = lines.next() {
        let f = line.fields(sources);
        for k in 0..3 {
            p.translation[k] = cx.real_or(f.get(k), "translation", 0.0);
        }
    }
    if let Some(line) = lines.next() {
        let f = line.fields(sources);
        let mut v = [0.0; 7];
        for (k, vk) in v.iter_mut().enumerate() {
            *vk = cx.real(f.get(k), "rotation (a, b, angle)", line.span)?;
        }
        let axis = [v[3] - v[0], v[4] - v[1], v[5] - v[2]];
        let len = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
        if len == 0.0 {
            cx.emit(
                Diagnostic::error(
                    "tread::deck::degenerate_axis",
                    "rotation axis: points a and b coincide",
                )
                .with_label(line.span, "a = b")
                .with_help(
                    "give two distinct points a, b on the rotation axis, then the angle in degrees",
                ),
            );
            return None;
        }
        p.rotation = Some(v);
    }
    if let Some(extra) = lines.next() {
        cx.emit(
            Diagnostic::warning(
                "tread::deck::extra_data_line",
                "*INSTANCE reads at most two data lines; this one is ignored",
            )
            .with_label(extra.span, "ignored")
            .with_help("line 1: translation x, y, z; line 2: a, b, angle of a rotation"),
        );
    }
    Some(p)
}

fn instance(b: &Block, cx: &mut Decoder<'_>) {
    close_open_part(cx, b.span, "*INSTANCE");
    if let Some(open) = cx.pending.assembly.instance {
        cx.emit(
            Diagnostic::error(
                "tread::deck::unclosed_instance",
                "the previous *INSTANCE has no *END INSTANCE",
            )
            .with_label(b.name.span, "a new instance begins here")
            .with_note(open, "the previous instance")
            .with_help("end every instance with *END INSTANCE"),
        );
    }
    cx.pending.assembly.instance = Some(b.span);
    if cx.pending.assembly.assembly.is_none() || !cx.scope.in_assembly {
        cx.emit(
            Diagnostic::error(
                "tread::deck::instance_outside_assembly",
                "*INSTANCE belongs inside *ASSEMBLY",
            )
            .with_label(b.name.span, "outside the assembly")
            .with_help("put instances between *ASSEMBLY, NAME=... and *END ASSEMBLY"),
        );
    }
    let (Some(nv), Some(pv)) = (b.value("NAME"), b.value("PART")) else {
        return;
    };
    let key = nv.label_key();
    if let Some(first) = cx.model.mesh.instances.get(&key) {
        let first = first.origin;
        cx.emit(
            Diagnostic::error(
                "tread::deck::duplicate_instance",
                format!("instance {} is defined twice", nv.text),
            )
            .with_label(nv.span, "second definition")
            .with_note(first, "first defined here")
            .with_help("give every instance its own name"),
        );
        return;
    }
    let Some(pi) = cx.model.parts.index_of(&pv.label_key()) else {
        let hint = did_you_mean(
            &pv.text,
            cx.model.parts.list.iter().map(|p| p.name.as_str()),
        )
        .map(|s| format!("did you mean {s}?"))
        .unwrap_or_else(|| "define the part with *PART ... *END PART before the assembly".into());
        cx.emit(
            Diagnostic::error(
                "tread::deck::undefined_part",
                format!("part {} is not defined", pv.text),
            )
            .with_label(pv.span, "no such part")
            .with_help(hint),
        );
        return;
    };
    let Some(placement) = read_placement(b, cx) else {
        return;
    };
    // Taken out while its copy goes into the model, put back below.
    let part = std::mem::take(&mut cx.model.parts.list[pi]);
    let span_of_labels = part
        .mesh
        .nodes
        .max_label()
        .max(part.mesh.elements.labels.iter().copied().max().unwrap_or(0));
    let offset = cx.pending.assembly.next_label_offset;
    let fits = INSTANCE_LABEL_BASE
        .checked_add(offset)
        .and_then(|x| x.checked_add(span_of_labels))
        .is_some();
    if !fits {
        cx.emit(
            Diagnostic::error(
                "tread::deck::too_many_instance_labels",
                format!(
                    "instance {}: the instances' labels exceed 2^31 in total",
                    nv.text
                ),
            )
            .with_label(nv.span, "labels run out here")
            .with_help("renumber the parts' nodes and elements from 1 without large gaps"),
        );
    } else {
        cx.pending.assembly.next_label_offset = offset + span_of_labels;
        place_instance(cx, &part, &key, &nv.text, offset, placement, b.span);
    }
    cx.model.parts.list[pi] = part;
    if let Some(book) = cx.pending.assembly.parts.get_mut(pi) {
        book.instanced = true;
    }
}

fn place_instance(
    cx: &mut Decoder<'_>,
    part: &Part,
    key: &str,
    name: &str,
    label_offset: u32,
    as_read: InstancePlacement,
    origin: Span,
) {
    let placement = &as_read.motion();
    let global = |l: u32| INSTANCE_LABEL_BASE + label_offset + l;
    // Where the copies begin in each list; they end where the lists end once copied.
    let before = ListRanges::whole(&cx.model).past();
    let mesh = &mut cx.model.mesh;
    let node_base = mesh.nodes.len() as u32;
    let elem_base = mesh.elements.len() as u32;
    let pm = &part.mesh;
    mesh.nodes.reserve(pm.nodes.len());
    for i in 0..pm.nodes.len() {
        let x = placement.apply(pm.nodes.coords[i]);
        // Generated labels are unique by construction, so `add` cannot fail.
        let _ = mesh
            .nodes
            .add(global(pm.nodes.labels[i]), x, pm.nodes.origin[i]);
    }
    let mut conn: Vec<u32> = Vec::with_capacity(32);
    for e in 0..pm.elements.len() {
        conn.clear();
        conn.extend(pm.elements.nodes(e as u32).iter().map(|&n| n + node_base));
        let _ = mesh.elements.add(
            global(pm.elements.labels[e]),
            pm.elements.types[e],
            &conn,
            pm.elements.origin[e],
        );
    }
    for (sets, psets, base) in [
        (&mut mesh.nsets, &pm.nsets, node_base),
        (&mut mesh.elsets, &pm.elsets, elem_base),
    ] {
        for s in &psets.sets {
            let i = sets.entry(
                &format!("{key}.{}", s.key),
                &format!("{name}.{}", s.name),
                origin,
            );
            sets.add_members(i, s.members.iter().map(|m| m + base));
        }
    }
    cx.model
        .surfaces
        .add_instance_copy(&part.surfaces, key, name, node_base, elem_base, placement);
    // References from the part's definitions to its own sets and orientations become
    // references to the instance's copies; those to model-level orientations stay.
    let qualify = |r: &NameRef| NameRef {
        name: format!("{name}.{}", r.name),
        key: format!("{key}.{}", r.key),
        span: r.span,
    };
    let own_orientation = |r: &Option<NameRef>| -> Option<NameRef> {
        r.as_ref().map(|r| {
            if part.orientations.iter().any(|o| o.key == r.key) {
                qualify(r)
            } else {
                r.clone()
            }
        })
    };
    for orientation in &part.orientations {
        let mut copy = orientation.clone();
        copy.name = format!("{name}.{}", orientation.name);
        copy.key = format!("{key}.{}", orientation.key);
        copy.points = match orientation.points {
            OrientationPoints::Coordinates { a, b, c } => OrientationPoints::Coordinates {
                a: placement.apply(a),
                b: placement.apply(b),
                c: placement.apply(c),
            },
            OrientationPoints::Nodes { a, b, c } => OrientationPoints::Nodes {
                a: a + node_base,
                b: b + node_base,
                c: c.map(|c| c + node_base),
            },
            local @ OrientationPoints::OffsetToNodes { .. } => local,
        };
        // The qualified name is new unless the deck defines the same name at model level.
        if cx.model.orientations.add(copy).is_err() {
            cx.emit(
                Diagnostic::error(
                    "tread::deck::duplicate_orientation",
                    format!("orientation {name}.{} is defined twice", orientation.name),
                )
                .with_label(orientation.origin, "in the part")
                .with_help("rename one of the two orientations"),
            );
        }
    }
    for section in &part.sections {
        let mut copy = section.clone();
        copy.elset = qualify(&section.elset);
        match &mut copy.kind {
            SectionKind::Solid { orientation, .. }
            | SectionKind::Membrane { orientation, .. }
            | SectionKind::RotaryInertia { orientation, .. } => {
                *orientation = own_orientation(orientation)
            }
            SectionKind::Spring(d) | SectionKind::Dashpot(d) => {
                d.orientation = own_orientation(&d.orientation)
            }
            SectionKind::Surface { .. } | SectionKind::Mass { .. } => {}
        }
        for layer in &mut copy.rebar_layers {
            layer.orientation = own_orientation(&layer.orientation);
        }
        cx.model.sections.list.push(copy);
    }
    for rebar in &part.rebar {
        let mut copy = rebar.clone();
        copy.name = format!("{name}.{}", rebar.name);
        copy.orientation = own_orientation(&rebar.orientation);
        for line in &mut copy.layers {
            // An element label (`Instance.label`) or an element set of the part.
            line.elements = qualify(&line.elements);
        }
        cx.model.sections.rebar.push(copy);
    }
    let copies = before.up_to(&ListRanges::whole(&cx.model).past());
    let mesh = &mut cx.model.mesh;
    mesh.instances.add(Instance {
        name: name.to_string(),
        key: key.to_string(),
        part: part.name.clone(),
        nodes: node_base..mesh.nodes.len() as u32,
        elements: elem_base..mesh.elements.len() as u32,
        label_offset,
        placement: as_read,
        copies,
        origin,
    });
}

/// End of the deck: a part still open is closed; parts never instanced are reported.
pub fn finish(cx: &mut Decoder<'_>) {
    if let Some(i) = cx.pending.assembly.open_part {
        let at = cx.model.parts.list[i].origin;
        close_open_part(cx, at, "the end of the deck");
    }
    let uninstanced: Vec<(String, Span)> = cx
        .pending
        .assembly
        .parts
        .iter()
        .zip(&cx.model.parts.list)
        .filter(|(book, _)| !book.instanced)
        .map(|(_, p)| (p.name.clone(), p.origin))
        .collect();
    for (name, origin) in uninstanced {
        cx.emit(
            Diagnostic::warning(
                "tread::deck::uninstanced_part",
                format!("part {name} is never instanced, so it is not in the model"),
            )
            .with_label(origin, "defined here")
            .with_help(format!(
                "add *INSTANCE, NAME={name}-1, PART={name} inside *ASSEMBLY, or remove the part"
            )),
        );
    }
}

/// Cross-reference checks of this family, after every block is decoded.
pub fn validate(cx: &mut Decoder<'_>) {
    let _ = cx;
}

/// Summary for `tread check`: the instances and their parts.
pub fn summary(mesh: &Mesh) -> serde_json::Value {
    serde_json::json!(mesh
        .instances
        .list
        .iter()
        .map(|i| serde_json::json!({
            "name": i.name,
            "part": i.part,
            "nodes": i.nodes.len(),
            "elements": i.elements.len(),
        }))
        .collect::<Vec<_>>())
}

#[cfg(test)]
mod tests {

    // Meshes here have no sections on purpose: that warning is not what these tests check.
    use crate::keywords::test_support::load_mesh as load;

    const TWO_INSTANCES: &str = "\
*PART, NAME=Block
*NODE
1, 0, 0, 0
2, 1, 0, 0
3, 1, 1, 0
4, 0, 1, 0
*ELEMENT, TYPE=M3D4, ELSET=SKIN
1, 1, 2, 3, 4
*NSET, NSET=Edge
1, 2
*END PART
*ASSEMBLY, NAME=A
*INSTANCE, NAME=Left, PART=Block
*END INSTANCE
*INSTANCE, NAME=Right, PART=block
10, 0, 0
0, 0, 0, 0, 0, 1, 90
*END INSTANCE
*NODE
1, 5, 5, 5
*NSET, NSET=Both
Left.1, Right.Edge
*NSET, NSET=Local, INSTANCE=Right
3, Edge
*END ASSEMBLY
";

    #[test]
    fn instances_copy_parts_with_unique_labels_and_qualified_names() {
        let (m, codes) = load(TWO_INSTANCES);
        assert!(codes.is_empty(), "{codes:?}");
        let mesh = &m.mesh;
        assert_eq!(mesh.nodes.len(), 9);
        assert_eq!(mesh.elements.len(), 2);
        assert_eq!(mesh.instances.list.len(), 2);
        let r3 = mesh.instance_node("RIGHT", 3).expect("Right.3");
        assert_eq!(mesh.node_display(r3), "Right.3");
        // (1,1,0) translated to (11,1,0), then turned 90° about z: (-1, 11, 0).
        let x = mesh.nodes.coords[r3 as usize];
        assert!(
            (x[0] + 1.0).abs() < 1e-12 && (x[1] - 11.0).abs() < 1e-12,
            "{x:?}"
        );
        // The assembly-level node 1 keeps its label, distinct from Left.1.
        let a1 = mesh.nodes.index_of(1).expect("assembly node 1");
        assert_eq!(mesh.node_display(a1), "1");
        assert_ne!(Some(a1), mesh.instance_node("LEFT", 1));
        let skin = mesh.elsets.get("RIGHT.SKIN").expect("Right.SKIN");
        assert_eq!(skin.name, "Right.SKIN");
        assert_eq!(mesh.element_display(skin.members[0]), "Right.1");
        let both = mesh.nsets.get("BOTH").expect("Both");
        assert_eq!(both.members.len(), 3);
        let local = mesh.nsets.get("LOCAL").expect("Local");
        assert_eq!(local.members.len(), 3);
        assert!(local.members.contains(&r3));
    }

    /// A part as Abaqus/CAE writes it: its section inside `*PART`, on the part's own set.
    const PART_WITH_SECTION: &str = "\
*PART, NAME=Block
*NODE
1, 0, 0, 0
2, 1, 0, 0
3, 1, 1, 0
4, 0, 1, 0
5, 0, 0, 1
6, 1, 0, 1
7, 1, 1, 1
8, 0, 1, 1
*ELEMENT, TYPE=C3D8, ELSET=Body
1, 1, 2, 3, 4, 5, 6, 7, 8
*SOLID SECTION, ELSET=Body, MATERIAL=Rubber
*END PART
*ASSEMBLY, NAME=A
*INSTANCE, NAME=Left, PART=Block
*END INSTANCE
*INSTANCE, NAME=Right, PART=Block
3, 0, 0
*END INSTANCE
*END ASSEMBLY
*MATERIAL, NAME=Rubber
*HYPERELASTIC, NEO HOOKE
0.5, 0.02
";

    /// Requirement (sections inside a part): every instance gets the part's section on its
    /// own copy of the set, so every element of every instance has a section.
    #[test]
    fn sections_inside_a_part_apply_to_every_instance() {
        let (m, d) = crate::keywords::test_support::load(PART_WITH_SECTION);
        let codes = crate::keywords::test_support::codes(&d);
        assert!(codes.is_empty(), "{codes:?}");
        let elsets: Vec<&str> = m
            .sections
            .list
            .iter()
            .map(|s| s.elset.key.as_str())
            .collect();
        assert_eq!(elsets, ["LEFT.BODY", "RIGHT.BODY"]);
        for (s, instance) in m.sections.list.iter().zip(["LEFT", "RIGHT"]) {
            let set = &m.mesh.elsets.sets[s.elset_ix.expect("resolved")];
            let range = &m.mesh.instances.get(instance).unwrap().elements;
            assert_eq!(set.members, range.clone().collect::<Vec<u32>>());
        }
    }

    /// Requirement (rebar and orientations inside a part, as Abaqus/CAE writes them): every
    /// instance gets its own copy of the part's `*REBAR` on its own elements and sets, and of
    /// the part's `*ORIENTATION`, moved with the instance; the part's section and rebar name
    /// the instance's copy, a model-level orientation stays shared.
    #[test]
    fn rebar_and_orientations_inside_a_part_follow_every_instance() {
        let deck = PART_WITH_SECTION
            .replace(
                "*SOLID SECTION, ELSET=Body, MATERIAL=Rubber\n*END PART",
                "*ORIENTATION, NAME=Plies\n1, 0, 0, 0, 1, 0\n\
                 *SOLID SECTION, ELSET=Body, MATERIAL=Rubber, ORIENTATION=Plies\n\
                 *REBAR, ELEMENT=CONTINUUM, MATERIAL=Steel, GEOMETRY=ISOPARAMETRIC, NAME=Cords, ORIENTATION=Shared\n\
                 1, 0.1, 1.0, 0.5, 1\nBody, 0.2, 1.0, 0.25, 1\n*END PART",
            )
            .replace(
                "3, 0, 0\n*END INSTANCE",
                "3, 0, 0\n0, 0, 0, 0, 0, 1, 90\n*END INSTANCE",
            )
            + "*ORIENTATION, NAME=Shared\n0, 1, 0, -1, 0, 0\n*MATERIAL, NAME=Steel\n*ELASTIC\n2e5, 0.3\n";
        let (m, d) = crate::keywords::test_support::load(&deck);
        let codes = crate::keywords::test_support::codes(&d);
        assert!(codes.is_empty(), "{codes:?}");
        let names: Vec<&str> = m.orientations.names().collect();
        assert_eq!(names, ["Left.Plies", "Right.Plies", "Shared"]);
        // Right: translated by (3, 0, 0), then turned 90° about z: a = (1,0,0) → (0, 4, 0).
        let right = m.orientations.get("RIGHT.PLIES").expect("Right.Plies");
        let crate::model::orientation::OrientationPoints::Coordinates { a, b, c } = right.points
        else {
            panic!("{:?}", right.points)
        };
        let close = |x: [f64; 3], y: [f64; 3]| (0..3).all(|i| (x[i] - y[i]).abs() < 1e-12);
        assert!(close(a, [0.0, 4.0, 0.0]), "{a:?}");
        assert!(close(b, [-1.0, 3.0, 0.0]), "{b:?}");
        assert!(close(c, [0.0, 3.0, 0.0]), "{c:?}");
        for (s, instance) in m.sections.list.iter().zip(["LEFT", "RIGHT"]) {
            let crate::model::section::SectionKind::Solid { orientation, .. } = &s.kind else {
                panic!()
            };
            assert_eq!(
                orientation.as_ref().map(|o| o.key.as_str()),
                Some(format!("{instance}.PLIES").as_str())
            );
        }
        let rebar: Vec<(&str, Vec<&str>, Option<&str>)> = m
            .sections
            .rebar
            .iter()
            .map(|r| {
                (
                    r.name.as_str(),
                    r.layers.iter().map(|l| l.elements.key.as_str()).collect(),
                    r.orientation.as_ref().map(|o| o.key.as_str()),
                )
            })
            .collect();
        assert_eq!(rebar.len(), 2);
        assert_eq!(rebar[0].0, "Left.Cords");
        assert_eq!(rebar[0].1, ["LEFT.1", "LEFT.BODY"]);
        assert_eq!(rebar[1].0, "Right.Cords");
        assert_eq!(rebar[1].1, ["RIGHT.1", "RIGHT.BODY"]);
        assert!(rebar.iter().all(|r| r.2 == Some("SHARED")));
    }

    #[test]
    fn element_connectivity_follows_the_instance() {
        let (m, _) = load(TWO_INSTANCES);
        let mesh = &m.mesh;
        let e = mesh.instance_element("RIGHT", 1).expect("Right.1");
        let first = mesh.elements.nodes(e)[0];
        assert_eq!(mesh.node_display(first), "Right.1");
    }

    #[test]
    fn unknown_part_and_uninstanced_part_are_reported() {
        let (_, codes) = load(
            "*PART, NAME=P\n*NODE\n1, 0, 0, 0\n*END PART\n*ASSEMBLY, NAME=A\n*INSTANCE, NAME=I, PART=Q\n*END INSTANCE\n*END ASSEMBLY\n",
        );
        assert!(codes.contains(&"tread::deck::undefined_part"), "{codes:?}");
        assert!(
            codes.contains(&"tread::deck::uninstanced_part"),
            "{codes:?}"
        );
    }

    #[test]
    fn unknown_instance_qualified_references_are_reported() {
        let (_, codes) = load(&TWO_INSTANCES.replace("Left.1, Right.Edge", "Lft.1, Right.Edg"));
        assert!(
            codes.contains(&"tread::deck::undefined_instance"),
            "{codes:?}"
        );
        assert!(codes.contains(&"tread::deck::undefined_nset"), "{codes:?}");
    }

    #[test]
    fn unclosed_part_and_stray_end_are_reported() {
        let (_, codes) = load("*END PART\n*PART, NAME=P\n*NODE\n1, 0, 0, 0\n");
        assert!(codes.contains(&"tread::deck::unmatched_end"), "{codes:?}");
        assert!(codes.contains(&"tread::deck::unclosed_part"), "{codes:?}");
    }

    #[test]
    fn decks_without_parts_are_unchanged() {
        let (m, codes) = load("*NODE\n1, 0, 0, 0\n2, 1, 0, 0\n*NSET, NSET=A\n1, 2\n");
        assert!(codes.is_empty(), "{codes:?}");
        assert!(m.mesh.instances.is_empty());
        assert_eq!(m.mesh.nodes.labels, vec![1, 2]);
    }
}

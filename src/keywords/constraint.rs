//! `*RIGID BODY`, `*COUPLING` with `*KINEMATIC`, `*EQUATION`, `*EMBEDDED ELEMENT`, `*TIE`.
//!
//! Data lines (Abaqus Keywords Reference):
//! - `*RIGID BODY`: none (everything is in parameters);
//! - `*KINEMATIC`: `first dof, last dof` per line; no data line constrains all six;
//! - `*EQUATION`: the number of terms N, then N triplets `node or node set, dof,
//!   coefficient`, four per line, continuing on as many lines as needed; repeated for
//!   further equations;
//! - `*EMBEDDED ELEMENT`: embedded element sets or labels, many per line;
//! - `*TIE`: `slave surface, master surface`, one pair per line.
//!
//! Parameters naming nodes, sets and surfaces are resolved in [`validate`], once every
//! block is decoded, because Abaqus allows a surface or node to be defined after the
//! constraint that uses it.

use super::decode::Decoder;
use super::mesh::{resolve_elem_ref, resolve_node_ref, resolve_set_param};
use super::registry::{param, required, KeywordSpec, ParamKind::*, Placement, Support};
use crate::deck::block::{Block, Field};
use crate::deck::syntax::ParamValue;
use crate::diag::{did_you_mean, Diagnostic};
use crate::model::constraint::{
    Coupling, CouplingKind, DistributingWeight, Embedded, Equation, EquationTerm, RefNodePosition,
    RigidBody, Tie,
};
use crate::model::mesh::NodeRef;

pub const SPECS: &[KeywordSpec] = &[
    KeywordSpec {
        name: "RIGID BODY",
        placement: Placement::Model,
        params: &[
            param("REF NODE", Label, "reference node (label, Instance.label, or a node set of one node)"),
            param("ELSET", Label, "elements made rigid"),
            param("TIE NSET", Label, "nodes tied to the body in all degrees of freedom"),
            param("PIN NSET", Label, "nodes tied to the body in translation"),
            param("NSET", Label, "CalculiX: nodes tied to the body"),
            param("ANALYTICAL SURFACE", Label, "analytical rigid surface carried by the body"),
            param("POSITION", Choice(&["INPUT", "CENTER OF MASS"]), "where the reference node is (default INPUT)"),
            param("ISOTHERMAL", Choice(&["YES", "NO"]), "the body has one temperature"),
            param("ROT NODE", Label, "CalculiX: node carrying the body's rotations"),
        ],
        open_params: false,
        data: "none",
        doc: "Makes elements, nodes or an analytical surface move with a reference node.",
        support: Support::Model,
        decode: rigid_body,
    },
    KeywordSpec {
        name: "COUPLING",
        placement: Placement::Model,
        params: &[
            required("CONSTRAINT NAME", Label, "name of the coupling"),
            required("REF NODE", Label, "reference node"),
            required("SURFACE", Label, "surface whose nodes are coupled"),
            param("INFLUENCE RADIUS", Real, "couple only nodes within this distance of the reference node (length)"),
            param("ORIENTATION", Label, "local system of the constrained degrees of freedom"),
        ],
        open_params: false,
        data: "none; follow with *KINEMATIC",
        doc: "Couples the motion of a surface's nodes to a reference node.",
        support: Support::Model,
        decode: coupling,
    },
    KeywordSpec {
        name: "KINEMATIC",
        placement: Placement::OptionOf(&["COUPLING"]),
        params: &[],
        open_params: false,
        data: "first dof, last dof (no data line: all six)",
        doc: "Kinematic coupling: the listed degrees of freedom of the surface nodes follow the reference node rigidly. Couplings of all of dofs 1-3 run as a rigid body tie of the surface nodes (any procedure); couplings of some translations tie those components to the reference node, whose rotations the step must hold.",
        support: Support::Model,
        decode: kinematic,
    },
    KeywordSpec {
        name: "DISTRIBUTING",
        placement: Placement::OptionOf(&["COUPLING"]),
        params: &[
            param("COUPLING", Choice(&["CONTINUUM", "STRUCTURAL"]), "CONTINUUM (default): the coupling nodes' translations drive the reference node; STRUCTURAL (nodes with rotations) is not supported"),
            param("WEIGHTING METHOD", Choice(&["UNIFORM", "LINEAR", "QUADRATIC", "CUBIC"]), "weight of a coupling node against its distance from the reference node (default UNIFORM)"),
        ],
        open_params: false,
        data: "first dof, last dof (no data line: all six; translations are always coupled)",
        doc: "Distributing coupling: the reference node follows the weighted mean motion of the surface nodes, and its forces and moments are spread over them by their weights (small-rotation form). Rotations of the reference node (moments, UR boundary conditions) are not supported yet.",
        support: Support::Model,
        decode: distributing,
    },
    KeywordSpec {
        name: "DISTRIBUTING COUPLING",
        placement: Placement::Model,
        params: &[required("ELSET", Label, "the DCOUP3D element whose node is the reference node")],
        open_params: false,
        data: "coupling node or node set, weight factor",
        doc: "Distributing coupling element (Abaqus DCOUP3D, CalculiX): a force on the element's node is spread over the coupling nodes by their weights; the node moves with their weighted mean translation (its position does not matter).",
        support: Support::Model,
        decode: distributing_coupling,
    },
    KeywordSpec {
        name: "EQUATION",
        // Model data in Abaqus; CalculiX also accepts it in a step (with REMOVE / REMOVE ALL),
        // which tread reports as not supported rather than as misplaced.
        placement: Placement::Anywhere,
        params: &[
            param("INPUT", File, "read the data lines from this file (not read)"),
            param("REMOVE", Flag, "CalculiX: remove equations (not supported)"),
            param("REMOVE ALL", Flag, "CalculiX: remove all equations (not supported)"),
        ],
        open_params: false,
        data: "number of terms N; then N × (node or node set, dof, coefficient), four terms per line",
        doc: "A linear constraint Σ a_i u_i = 0 between degrees of freedom.",
        support: Support::Model,
        decode: equation,
    },
    KeywordSpec {
        name: "EMBEDDED ELEMENT",
        placement: Placement::Model,
        params: &[
            param("HOST ELSET", Label, "host elements (default: the whole model)"),
            param("ROUNDOFF TOLERANCE", Real, "fraction of the host size within which an embedded node snaps to a face (default 1e-6)"),
            param("EXTERIOR TOLERANCE", Real, "fraction of the host size an embedded node may lie outside (default 0.05)"),
            param("ABSOLUTE EXTERIOR TOLERANCE", Real, "absolute distance an embedded node may lie outside (length)"),
        ],
        open_params: false,
        data: "embedded element sets or labels",
        doc: "Embeds elements (rebar, cords) in host elements.",
        support: Support::Model,
        decode: embedded,
    },
    KeywordSpec {
        name: "TIE",
        placement: Placement::Model,
        params: &[
            required("NAME", Label, "name of the tie"),
            param("POSITION TOLERANCE", Real, "slave nodes farther than this from the master surface are not tied (length; default 5 % of the master faces' mean diagonal)"),
            param("ADJUST", Choice(&["YES", "NO"]), "move the tied slave nodes onto the master surface (default YES)"),
            param("TYPE", Choice(&["SURFACE TO SURFACE", "NODE TO SURFACE"]), "tie formulation (tread ties node to surface)"),
            param("NO ROTATION", Flag, "do not tie rotations (solid nodes have none)"),
            param("NO THICKNESS", Flag, "ignore shell thickness (no shells in tread)"),
            param("TIED NSET", Label, "tie only these slave nodes (not supported)"),
            param("CONSTRAINT RATIO", Real, "tie slave nodes within this fraction of the master face (not supported)"),
            param("CYCLIC SYMMETRY", Flag, "CalculiX: cyclic symmetry (not supported)"),
            param("MULTISTAGE", Flag, "CalculiX: multistage cyclic symmetry (not supported)"),
            param("FLUID CYCLIC", Flag, "CalculiX: fluid cyclic symmetry (not supported)"),
        ],
        open_params: false,
        data: "slave surface, master surface (one pair per line)",
        doc: "Ties every node of a slave surface to the nearest point of a master surface (mesh tie constraint).",
        support: Support::Model,
        decode: tie,
    },
];

/// Blocks whose references are resolved in [`validate`].
#[derive(Debug, Default)]
pub struct ConstraintPending {
    /// (index into `constraints.rigid_bodies`, block index).
    rigid_bodies: Vec<(usize, usize)>,
    /// (index into `constraints.couplings`, block index).
    couplings: Vec<(usize, usize)>,
    /// (index into `constraints.ties`, slave and master fields as parameter values).
    ties: Vec<(usize, ParamValue, ParamValue)>,
}

fn block_index(cx: &Decoder<'_>, b: &Block) -> usize {
    cx.deck
        .blocks
        .iter()
        .position(|x| std::ptr::eq(x, b))
        .unwrap_or(usize::MAX)
}

fn rigid_body(b: &Block, cx: &mut Decoder<'_>) {
    if !["REFNODE", "ROTNODE"].iter().any(|k| b.has(k)) {
        cx.emit(
            Diagnostic::error(
                "tread::deck::missing_parameter",
                "*RIGID BODY needs REF NODE",
            )
            .with_label(b.name.span, "REF NODE missing")
            .with_help("REF NODE=label of the node the body moves with"),
        );
    }
    let members = ["ELSET", "TIENSET", "PINNSET", "NSET", "ANALYTICALSURFACE"];
    if !members.iter().any(|k| b.has(k)) {
        cx.emit(
            Diagnostic::error(
                "tread::deck::empty_rigid_body",
                "*RIGID BODY names nothing to make rigid",
            )
            .with_label(
                b.name.span,
                "no ELSET, TIE NSET, PIN NSET or ANALYTICAL SURFACE",
            )
            .with_help("give ELSET=, TIE NSET=, PIN NSET= or ANALYTICAL SURFACE="),
        );
    }
    let position = match cx.param_choice(b, "POSITION").as_deref() {
        Some("CENTEROFMASS") => RefNodePosition::CenterOfMass,
        _ => RefNodePosition::Input,
    };
    let isothermal = cx.param_choice(b, "ISOTHERMAL").as_deref() == Some("YES");
    let c = &mut cx.model.constraints;
    c.rigid_bodies.push(RigidBody {
        ref_node: None,
        rot_node: None,
        elset: None,
        tie_nset: None,
        pin_nset: None,
        analytical_surface: None,
        position,
        isothermal,
        origin: b.span,
    });
    let i = c.rigid_bodies.len() - 1;
    let block = block_index(cx, b);
    cx.pending.constraint.rigid_bodies.push((i, block));
}

fn coupling(b: &Block, cx: &mut Decoder<'_>) {
    let Some(nv) = b.value("CONSTRAINTNAME") else {
        return;
    };
    if let Some(first) = cx.model.constraints.coupling(&nv.label_key()) {
        let first = first.origin;
        cx.emit(
            Diagnostic::error(
                "tread::deck::duplicate_constraint",
                format!("coupling {} is defined twice", nv.text),
            )
            .with_label(nv.span, "second definition")
            .with_note(first, "first defined here")
            .with_help("give every constraint its own CONSTRAINT NAME"),
        );
    }
    let radius = cx.param_real(b, "INFLUENCERADIUS");
    if radius.is_some_and(|r| r <= 0.0) {
        if let Some(v) = b.value("INFLUENCERADIUS") {
            cx.emit(
                Diagnostic::error(
                    "tread::deck::bad_parameter_value",
                    "INFLUENCE RADIUS must be positive",
                )
                .with_label(v.span, "not > 0")
                .with_help("omit INFLUENCE RADIUS to couple every node of the surface"),
            );
        }
    }
    let c = &mut cx.model.constraints;
    c.couplings.push(Coupling {
        name: nv.text.clone(),
        key: nv.label_key(),
        ref_node: None,
        surface: None,
        influence_radius: radius,
        orientation: None,
        kind: CouplingKind::Undefined,
        weighted_nodes: Vec::new(),
        origin: b.span,
    });
    let i = c.couplings.len() - 1;
    let block = block_index(cx, b);
    cx.pending.constraint.couplings.push((i, block));
}

fn kinematic(b: &Block, cx: &mut Decoder<'_>) {
    let dofs = coupling_dofs(b, cx);
    if let Some(c) = cx.model.constraints.couplings.last_mut() {
        c.kind = CouplingKind::Kinematic { dofs };
    }
}

fn distributing(b: &Block, cx: &mut Decoder<'_>) {
    if let Some(v) = b.value("COUPLING") {
        if v.label_key() == "STRUCTURAL" {
            cx.error_at(
                v.span,
                "tread::deck::not_supported",
                "not supported yet: *DISTRIBUTING, COUPLING=STRUCTURAL",
                "structural coupling uses the rotations of the coupling nodes, which solid-element nodes do not have",
                "use COUPLING=CONTINUUM (the default)",
            );
        }
    }
    let weighting = match b.value("WEIGHTINGMETHOD").map(|v| v.label_key()).as_deref() {
        Some("LINEAR") => DistributingWeight::Linear,
        Some("QUADRATIC") => DistributingWeight::Quadratic,
        Some("CUBIC") => DistributingWeight::Cubic,
        _ => DistributingWeight::Uniform,
    };
    let mut dofs = coupling_dofs(b, cx);
    // Abaqus releases rotations only: the translations are always coupled.
    for d in 1..=3 {
        if !dofs.contains(&d) {
            dofs.push(d);
        }
    }
    dofs.sort_unstable();
    if let Some(c) = cx.model.constraints.couplings.last_mut() {
        c.kind = CouplingKind::Distributing { dofs, weighting };
    }
}

fn distributing_coupling(b: &Block, cx: &mut Decoder<'_>) {
    let Some(elset) = b.value("ELSET") else {
        return;
    };
    let c = &mut cx.model.constraints;
    c.couplings.push(Coupling {
        name: format!("DISTRIBUTING COUPLING {}", elset.text),
        key: format!("DISTRIBUTING COUPLING {}", elset.label_key()),
        ref_node: None,
        surface: None,
        influence_radius: None,
        orientation: None,
        // The element's node carries no rotations: the translations are its whole motion.
        kind: CouplingKind::Distributing {
            dofs: vec![1, 2, 3],
            weighting: DistributingWeight::Uniform,
        },
        weighted_nodes: Vec::new(),
        origin: b.span,
    });
    let i = c.couplings.len() - 1;
    let block = block_index(cx, b);
    cx.pending.constraint.couplings.push((i, block));
}

/// `*DISTRIBUTING COUPLING`, once every block is decoded (the sets may follow it): the
/// reference node from the DCOUP3D element of ELSET, the weighted coupling nodes from the
/// data lines.
fn resolve_distributing_coupling(cx: &mut Decoder<'_>, b: &Block, i: usize) {
    use crate::model::element_type::ElementType;
    let sources = cx.sources;
    let elset = with_value(cx, b, "ELSET", |cx, v| resolve_set_param(cx, v, false));
    let ref_node = elset.and_then(|s| {
        let mesh = &cx.model.mesh;
        let element = mesh.elsets.sets[s]
            .members
            .iter()
            .copied()
            .find(|&e| mesh.elements.types[e as usize] == ElementType::DCOUP3D);
        element.map(|e| mesh.elements.nodes(e)[0])
    });
    if elset.is_some() && ref_node.is_none() {
        if let Some(v) = b.value("ELSET") {
            cx.emit(
                Diagnostic::error(
                    "tread::deck::no_coupling_element",
                    format!("element set {} holds no DCOUP3D element", v.text),
                )
                .with_label(v.span, "no distributing coupling element")
                .with_help(
                    "define the reference node as *ELEMENT, TYPE=DCOUP3D and name its set in ELSET",
                ),
            );
        }
    }
    let mut weighted = Vec::new();
    for line in &b.data {
        let f = line.fields(sources);
        let Some(first) = f.first() else {
            continue;
        };
        let Some(target) = resolve_node_ref(cx, first) else {
            continue;
        };
        let Some(w) = cx.real(f.get(1), "weight factor", line.span) else {
            continue;
        };
        if w.is_nan() || w <= 0.0 {
            cx.emit(
                Diagnostic::error("tread::deck::bad_weight", format!("weight factor {w} is not positive"))
                    .with_label(line.span, "node, weight")
                    .with_help("weight factors are positive (CalculiX and Abaqus spread the force in proportion to them)"),
            );
            continue;
        }
        weighted.push((target, w));
    }
    if let Some(c) = cx.model.constraints.couplings.get_mut(i) {
        c.ref_node = ref_node;
        c.weighted_nodes = weighted;
    }
}

/// The data lines of `*KINEMATIC` and `*DISTRIBUTING`: `first dof, last dof` ranges, sorted;
/// no data line is all six.
fn coupling_dofs(b: &Block, cx: &mut Decoder<'_>) -> Vec<u8> {
    let sources = cx.sources;
    let mut dofs: Vec<u8> = Vec::new();
    for line in &b.data {
        let f = line.fields(sources);
        let Some(first) = cx.int(f.first(), "first degree of freedom", line.span) else {
            continue;
        };
        let last = cx.int_or(f.get(1), "last degree of freedom", first);
        if !(1..=6).contains(&first) || !(first..=6).contains(&last) {
            cx.emit(
                Diagnostic::error(
                    "tread::deck::bad_dof",
                    format!("degrees of freedom {first} to {last} are not 1..6 in order"),
                )
                .with_label(line.span, "first, last")
                .with_help("a kinematic coupling constrains displacements 1-3 and rotations 4-6: first <= last, both in 1..6"),
            );
            continue;
        }
        for d in first..=last {
            if !dofs.contains(&(d as u8)) {
                dofs.push(d as u8);
            }
        }
    }
    if b.data.is_empty() {
        dofs = (1..=6).collect();
    }
    dofs.sort_unstable();
    dofs
}

fn equation(b: &Block, cx: &mut Decoder<'_>) {
    if b.has("REMOVE") || b.has("REMOVEALL") || cx.scope.step.is_some() {
        cx.error_at(
            b.name.span,
            "tread::deck::not_supported",
            "not supported: *EQUATION inside a step (CalculiX REMOVE)",
            "tread does not change equations between steps",
            "define only the equations that hold throughout the analysis",
        );
        return;
    }
    let sources = cx.sources;
    let mut lines = b.data.iter();
    while let Some(head) = lines.next() {
        let hf = head.fields(sources);
        let Some(n) = cx.int(hf.first(), "number of terms", head.span) else {
            return;
        };
        if n < 1 {
            cx.emit(
                Diagnostic::error(
                    "tread::deck::bad_equation",
                    format!("an equation of {n} terms"),
                )
                .with_label(
                    hf.first().map(|f| f.span).unwrap_or(head.span),
                    "number of terms",
                )
                .with_help("the first line of an equation gives its number of terms (at least 1)"),
            );
            return;
        }
        let mut fields: Vec<Field<'_>> = Vec::new();
        let mut last_span = head.span;
        while fields.len() < 3 * n as usize {
            let Some(line) = lines.next() else {
                cx.emit(
                    Diagnostic::error(
                        "tread::deck::bad_equation",
                        format!(
                            "the equation announces {n} terms but has {}",
                            fields.len() / 3
                        ),
                    )
                    .with_label(head.span.join(last_span), "too few terms")
                    .with_help("give node, dof, coefficient for every term, four terms per line"),
                );
                return;
            };
            line.push_fields(sources, &mut fields);
            last_span = line.span;
        }
        let mut terms = Vec::with_capacity(n as usize);
        let mut ok = true;
        for t in fields.chunks(3).take(n as usize) {
            let node = resolve_node_ref(cx, &t[0]);
            let dof = cx.int(t.get(1), "degree of freedom", last_span);
            let coefficient = cx.real(t.get(2), "coefficient", last_span);
            match (node, dof, coefficient) {
                (Some(node), Some(dof), Some(coefficient)) if (1..=11).contains(&dof) => terms
                    .push(EquationTerm {
                        node,
                        dof: dof as u8,
                        coefficient,
                    }),
                (_, Some(dof), _) if !(1..=11).contains(&dof) => {
                    ok = false;
                    cx.emit(
                        Diagnostic::error(
                            "tread::deck::bad_dof",
                            format!("degree of freedom {dof} does not exist"),
                        )
                        .with_label(t[1].span, "not 1..11")
                        .with_help("1-3 displacements, 4-6 rotations, 8 pressure, 11 temperature"),
                    );
                }
                _ => ok = false,
            }
        }
        if fields.len() > 3 * n as usize {
            cx.emit(
                Diagnostic::error(
                    "tread::deck::bad_equation",
                    format!("the equation announces {n} terms but its lines hold more"),
                )
                .with_label(last_span, "extra fields")
                .with_help("correct the number of terms on the equation's first line"),
            );
            ok = false;
        }
        if ok {
            if terms[0].coefficient == 0.0 {
                cx.emit(
                    Diagnostic::error(
                        "tread::deck::bad_equation",
                        "the first coefficient of an equation is zero",
                    )
                    .with_label(
                        fields[2].span,
                        "eliminates this term's dof, so it cannot be 0",
                    )
                    .with_help("put a term with a non-zero coefficient first"),
                );
            } else {
                cx.model.constraints.equations.push(Equation {
                    terms,
                    origin: head.span,
                });
            }
        }
    }
}

fn tie(b: &Block, cx: &mut Decoder<'_>) {
    let Some(nv) = b.value("NAME") else {
        return;
    };
    for (key, what) in [
        ("TIEDNSET", "TIED NSET"),
        ("CONSTRAINTRATIO", "CONSTRAINT RATIO"),
        ("CYCLICSYMMETRY", "CYCLIC SYMMETRY"),
        ("MULTISTAGE", "MULTISTAGE"),
        ("FLUIDCYCLIC", "FLUID CYCLIC"),
    ] {
        if let Some(span) = b.param(key).map(|p| p.span) {
            cx.error_at(
                span,
                "tread::deck::not_supported",
                format!("not supported yet: *TIE, {what}"),
                "this parameter",
                "tread ties every slave node within POSITION TOLERANCE of the master surface",
            );
            return;
        }
    }
    let formulation = b.value("TYPE").map(|v| {
        if crate::deck::normalize::name_key(&v.text) == "SURFACETOSURFACE" {
            cx.emit(
                Diagnostic::warning(
                    "tread::deck::tie_node_to_surface",
                    "*TIE, TYPE=SURFACE TO SURFACE is computed node to surface by tread",
                )
                .with_label(v.span, "tied node to surface")
                .with_help(
                    "the tie holds the same nodes; stresses near the tie may differ from Abaqus's surface-to-surface averaging",
                ),
            );
            "SURFACE TO SURFACE".to_string()
        } else {
            "NODE TO SURFACE".to_string()
        }
    });
    let tolerance = cx.param_real(b, "POSITIONTOLERANCE");
    if let (Some(t), Some(v)) = (tolerance, b.value("POSITIONTOLERANCE")) {
        if t <= 0.0 {
            cx.emit(
                Diagnostic::error(
                    "tread::deck::bad_parameter_value",
                    "POSITION TOLERANCE must be positive",
                )
                .with_label(v.span, "not > 0")
                .with_help("omit POSITION TOLERANCE for the default (5 % of the master faces' mean diagonal)"),
            );
            return;
        }
    }
    if let Some(v) = b.value("TYPE") {
        if v.value_key() == "SURFACETOSURFACE" {
            cx.emit(
                Diagnostic::warning(
                    "tread::deck::tie_node_to_surface",
                    "*TIE, TYPE=SURFACE TO SURFACE is executed as NODE TO SURFACE",
                )
                .with_label(v.span, "tied node to surface")
                .with_help("each slave node is tied to its projection on the master surface (CalculiX's formulation); on matching or finer slave meshes the two agree"),
            );
        }
    }
    let adjust = cx.param_choice(b, "ADJUST").as_deref() != Some("NO");
    let sources = cx.sources;
    let mut pairs = 0;
    for line in &b.data {
        let f = line.fields(sources);
        let names: Vec<&Field<'_>> = f.iter().filter(|x| !x.is_blank()).collect();
        if names.len() != 2 {
            cx.emit(
                Diagnostic::error(
                    "tread::deck::bad_tie",
                    format!("a *TIE data line names {} surface(s), not two", names.len()),
                )
                .with_label(line.span, "expected: slave surface, master surface")
                .with_help("give the slave surface first, then the master surface"),
            );
            continue;
        }
        // Data fields as parameter values, so that surfaces resolve (with "did you mean")
        // like SURFACE= parameters; `label_key` strips quotes of quoted names itself.
        let value = |x: &Field<'_>| ParamValue {
            text: x.text.to_string(),
            quoted: false,
            span: x.span,
        };
        let c = &mut cx.model.constraints;
        c.ties.push(Tie {
            name: nv.text.clone(),
            slave: None,
            master: None,
            position_tolerance: tolerance,
            adjust,
            formulation: formulation.clone(),
            no_rotation: b.has("NOROTATION"),
            no_thickness: b.has("NOTHICKNESS"),
            origin: b.span,
            data: line.span,
        });
        let i = c.ties.len() - 1;
        cx.pending
            .constraint
            .ties
            .push((i, value(names[0]), value(names[1])));
        pairs += 1;
    }
    if pairs == 0 && b.data.is_empty() {
        cx.emit(
            Diagnostic::error("tread::deck::missing_data_line", "*TIE names no surfaces")
                .with_label(b.name.span, "no data line")
                .with_help("add a data line: slave surface, master surface"),
        );
    }
}

fn embedded(b: &Block, cx: &mut Decoder<'_>) {
    let host = match b.value("HOSTELSET") {
        Some(v) => match resolve_set_param(cx, v, false) {
            Some(i) => Some(i),
            None => return,
        },
        None => None,
    };
    let sources = cx.sources;
    let mut members = Vec::new();
    for line in &b.data {
        for f in line.fields(sources) {
            if f.is_blank() {
                continue;
            }
            if let Some(r) = resolve_elem_ref(cx, &f) {
                members.push(r);
            }
        }
    }
    if members.is_empty() {
        cx.emit(
            Diagnostic::error(
                "tread::deck::missing_data_line",
                "*EMBEDDED ELEMENT lists no embedded elements",
            )
            .with_label(b.name.span, "no data lines")
            .with_help("list the embedded element sets (or labels) on the data lines"),
        );
        return;
    }
    let embedded = Embedded {
        host,
        embedded: members,
        roundoff_tolerance: cx.param_real(b, "ROUNDOFFTOLERANCE").unwrap_or(1e-6),
        exterior_tolerance: cx.param_real(b, "EXTERIORTOLERANCE").unwrap_or(0.05),
        absolute_exterior_tolerance: cx.param_real(b, "ABSOLUTEEXTERIORTOLERANCE"),
        origin: b.span,
    };
    cx.model.constraints.embedded.push(embedded);
}

/// A single node named by a parameter: a label, `Instance.label`, or a node set holding
/// exactly one node (Abaqus accepts all three for REF NODE).
pub fn resolve_single_node(cx: &mut Decoder<'_>, v: &ParamValue) -> Option<u32> {
    let f = Field {
        text: v.text.as_str(),
        span: v.span,
    };
    match resolve_node_ref(cx, &f)? {
        NodeRef::Node(n) => Some(n),
        NodeRef::Set(s) => {
            let members = &cx.model.mesh.nsets.sets[s].members;
            if members.len() == 1 {
                Some(members[0])
            } else {
                let n = members.len();
                cx.emit(
                    Diagnostic::error(
                        "tread::deck::expected_node",
                        format!(
                            "node set {} holds {n} nodes; a reference node is one node",
                            v.text
                        ),
                    )
                    .with_label(v.span, "not a single node")
                    .with_help("give a node label, or a node set of exactly one node"),
                );
                None
            }
        }
    }
}

/// A surface named by a parameter, with "did you mean".
pub fn resolve_surface_param(cx: &mut Decoder<'_>, v: &ParamValue) -> Option<usize> {
    match cx.model.surfaces.index_of(&v.label_key()) {
        Some(i) => Some(i),
        None => {
            let hint = did_you_mean(&v.text, cx.model.surfaces.names())
                .map(|s| format!("did you mean {s}?"))
                .unwrap_or_else(|| "define it with *SURFACE, NAME=...".into());
            cx.emit(
                Diagnostic::error(
                    "tread::deck::undefined_surface",
                    format!("surface {} is not defined", v.text),
                )
                .with_label(v.span, "no such surface")
                .with_help(hint),
            );
            None
        }
    }
}

fn with_value<T>(
    cx: &mut Decoder<'_>,
    b: &Block,
    key: &str,
    f: impl FnOnce(&mut Decoder<'_>, &ParamValue) -> Option<T>,
) -> Option<T> {
    b.value(key).and_then(|v| f(cx, v))
}

/// Cross-reference checks of this family, after every block is decoded: reference nodes,
/// sets and surfaces of rigid bodies and couplings.
pub fn validate(cx: &mut Decoder<'_>) {
    let pending = std::mem::take(&mut cx.pending.constraint);
    let deck = cx.deck;
    for (i, bi) in pending.rigid_bodies {
        let Some(b) = deck.blocks.get(bi) else {
            continue;
        };
        let ref_node = with_value(cx, b, "REFNODE", resolve_single_node);
        let rot_node = with_value(cx, b, "ROTNODE", resolve_single_node);
        let elset = with_value(cx, b, "ELSET", |cx, v| resolve_set_param(cx, v, false));
        let tie = with_value(cx, b, "TIENSET", |cx, v| resolve_set_param(cx, v, true))
            .or_else(|| with_value(cx, b, "NSET", |cx, v| resolve_set_param(cx, v, true)));
        let pin = with_value(cx, b, "PINNSET", |cx, v| resolve_set_param(cx, v, true));
        let surface = with_value(cx, b, "ANALYTICALSURFACE", resolve_surface_param);
        if let (Some(s), Some(v)) = (surface, b.value("ANALYTICALSURFACE")) {
            let kind = &cx.model.surfaces.list[s].kind;
            if !matches!(kind, crate::model::surface::SurfaceKind::Analytic(_)) {
                let t = kind.type_name();
                cx.emit(
                    Diagnostic::error(
                        "tread::deck::not_analytical",
                        format!("surface {} is TYPE={t}, not an analytical surface", v.text),
                    )
                    .with_label(v.span, "not analytical")
                    .with_help("ANALYTICAL SURFACE names a TYPE=SEGMENTS, CYLINDER or REVOLUTION surface; for element surfaces use ELSET="),
                );
            }
        }
        if let Some(r) = cx.model.constraints.rigid_bodies.get_mut(i) {
            r.ref_node = ref_node;
            r.rot_node = rot_node;
            r.elset = elset;
            r.tie_nset = tie;
            r.pin_nset = pin;
            r.analytical_surface = surface;
        }
    }
    for (i, bi) in pending.couplings {
        let Some(b) = deck.blocks.get(bi) else {
            continue;
        };
        if b.key == "DISTRIBUTINGCOUPLING" {
            resolve_distributing_coupling(cx, b, i);
            continue;
        }
        let ref_node = with_value(cx, b, "REFNODE", resolve_single_node);
        let surface = with_value(cx, b, "SURFACE", resolve_surface_param);
        let orientation = with_value(cx, b, "ORIENTATION", |cx, v| {
            let found = cx.model.orientations.index_of(&v.label_key());
            if found.is_none() {
                let hint = did_you_mean(&v.text, cx.model.orientations.names())
                    .map(|s| format!("did you mean {s}?"))
                    .unwrap_or_else(|| "define it with *ORIENTATION, NAME=...".into());
                cx.emit(
                    Diagnostic::error(
                        "tread::deck::undefined_orientation",
                        format!("orientation {} is not defined", v.text),
                    )
                    .with_label(v.span, "no such orientation")
                    .with_help(hint),
                );
            }
            found
        });
        let undefined = cx
            .model
            .constraints
            .couplings
            .get(i)
            .is_some_and(|c| c.kind == CouplingKind::Undefined);
        if undefined {
            cx.emit(
                Diagnostic::error(
                    "tread::deck::incomplete_coupling",
                    "*COUPLING is not followed by *KINEMATIC or *DISTRIBUTING",
                )
                .with_label(b.name.span, "coupling without its kind")
                .with_help("add *KINEMATIC or *DISTRIBUTING (with dof ranges, or no data line for all six) right after *COUPLING"),
            );
        }
        if let Some(c) = cx.model.constraints.couplings.get_mut(i) {
            c.ref_node = ref_node;
            c.surface = surface;
            c.orientation = orientation;
        }
    }
    for (i, slave, master) in pending.ties {
        let slave = resolve_surface_param(cx, &slave);
        let master_index = resolve_surface_param(cx, &master);
        if let Some(m) = master_index {
            let kind = &cx.model.surfaces.list[m].kind;
            if !matches!(kind, crate::model::surface::SurfaceKind::Element(_)) {
                let t = kind.type_name();
                cx.emit(
                    Diagnostic::error(
                        "tread::deck::tie_master_not_element_based",
                        format!("the master surface {} of a *TIE is TYPE={t}", master.text),
                    )
                    .with_label(master.span, "not made of element faces")
                    .with_help("the master surface of a tie is element-based (*SURFACE, TYPE=ELEMENT); a node-based surface can be the slave"),
                );
            }
        }
        if let Some(t) = cx.model.constraints.ties.get_mut(i) {
            t.slave = slave;
            t.master = master_index;
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::model::constraint::{CouplingKind, RefNodePosition};
    use crate::model::mesh::NodeRef;

    // Meshes here have no sections on purpose: that warning is not what these tests check.
    use crate::keywords::test_support::load_mesh as load;

    const MESH: &str = "\
*NODE
1, 0, 0, 0
2, 1, 0, 0
3, 1, 1, 0
4, 0, 1, 0
100, 0.5, 0.5, 1
*ELEMENT, TYPE=M3D4, ELSET=SKIN
1, 1, 2, 3, 4
*NSET, NSET=RP
100
*SURFACE, NAME=Face
SKIN, SPOS
";

    #[test]
    fn rigid_body_and_coupling_resolve_their_references() {
        let deck = format!(
            "{MESH}*RIGID BODY, REF NODE=RP, ELSET=SKIN, POSITION=CENTER OF MASS\n\
             *COUPLING, CONSTRAINT NAME=Hub, REF NODE=100, SURFACE=Face\n*KINEMATIC\n1, 3\n6\n\
             *RIGID BODY, REF NODE=100, ANALYTICAL SURFACE=Road\n\
             *SURFACE, NAME=Road, TYPE=SEGMENTS\nSTART, 0, 0\nLINE, 1, 0\n"
        );
        let (m, codes) = load(&deck);
        assert!(codes.is_empty(), "{codes:?}");
        let rb = &m.constraints.rigid_bodies[0];
        assert_eq!(rb.ref_node, m.mesh.nodes.index_of(100));
        assert_eq!(rb.position, RefNodePosition::CenterOfMass);
        assert!(rb.elset.is_some());
        assert_eq!(
            m.constraints.rigid_bodies[1].analytical_surface,
            m.surfaces.index_of("ROAD")
        );
        let hub = m.constraints.coupling("HUB").expect("Hub");
        assert_eq!(
            hub.kind,
            CouplingKind::Kinematic {
                dofs: vec![1, 2, 3, 6]
            }
        );
        assert_eq!(hub.surface, Some(0));
    }

    #[test]
    fn wrong_references_get_did_you_mean() {
        let deck = format!(
            "{MESH}*RIGID BODY, REF NODE=7, ELSET=SKN\n\
             *COUPLING, CONSTRAINT NAME=Hub, REF NODE=100, SURFACE=Fac\n*KINEMATIC\n\
             *COUPLING, CONSTRAINT NAME=Bare, REF NODE=100, SURFACE=Face\n*KINEMATIC\n7, 9\n\
             *RIGID BODY, REF NODE=100, ANALYTICAL SURFACE=Face\n"
        );
        let (_, codes) = load(&deck);
        for c in [
            "tread::deck::undefined_node",
            "tread::deck::undefined_elset",
            "tread::deck::undefined_surface",
            "tread::deck::bad_dof",
            "tread::deck::not_analytical",
        ] {
            assert!(codes.contains(&c), "{c} missing from {codes:?}");
        }
        let (_, codes) = load(&format!("{MESH}*KINEMATIC\n"));
        assert!(
            codes.contains(&"tread::deck::misplaced_option"),
            "{codes:?}"
        );
        let (_, codes) = load(&format!(
            "{MESH}*COUPLING, CONSTRAINT NAME=C, REF NODE=100, SURFACE=Face\n*STEP\n*STATIC\n*END STEP\n"
        ));
        assert!(
            codes.contains(&"tread::deck::incomplete_coupling"),
            "{codes:?}"
        );
        let (_, codes) = load(&format!(
            "{MESH}*COUPLING, CONSTRAINT NAME=C, REF NODE=100, SURFACE=Face\n*DISTRIBUTING, COUPLING=STRUCTURAL\n"
        ));
        assert!(codes.contains(&"tread::deck::not_supported"), "{codes:?}");
    }

    /// Requirement (*DISTRIBUTING): the weighting method is read, and a data line that
    /// releases rotations still couples every translation (Abaqus releases rotations only).
    #[test]
    fn distributing_coupling_keeps_the_translations_and_reads_its_weighting() {
        let deck = format!(
            "{MESH}*COUPLING, CONSTRAINT NAME=Hub, REF NODE=100, SURFACE=Face\n\
             *DISTRIBUTING, WEIGHTING METHOD=CUBIC\n4, 6\n"
        );
        let (m, codes) = load(&deck);
        assert!(codes.is_empty(), "{codes:?}");
        assert_eq!(
            m.constraints.coupling("HUB").expect("Hub").kind,
            CouplingKind::Distributing {
                dofs: vec![1, 2, 3, 4, 5, 6],
                weighting: crate::model::constraint::DistributingWeight::Cubic
            }
        );
    }

    #[test]
    fn equations_wrap_four_terms_per_line() {
        let deck = format!(
            "{MESH}*EQUATION\n2\n3, 1, 1., 4, 1, -1.\n5\n1, 2, 1., 2, 2, -.25, 3, 2, -.25, 4, 2, -.25\nRP, 2, -.25\n"
        );
        let (m, codes) = load(&deck);
        assert!(codes.is_empty(), "{codes:?}");
        let eqs = &m.constraints.equations;
        assert_eq!(eqs.len(), 2);
        assert_eq!(eqs[1].terms.len(), 5);
        assert_eq!(eqs[1].terms[4].node, NodeRef::Set(0));
        assert_eq!(eqs[0].terms[1].coefficient, -1.0);
    }

    #[test]
    fn bad_equations_are_reported() {
        let (_, codes) = load(&format!(
            "{MESH}*EQUATION\n2\n3, 1, 0., 4, 1, -1.\n*EQUATION\n3\n1, 1, 1.\n"
        ));
        assert_eq!(
            codes
                .iter()
                .filter(|c| **c == "tread::deck::bad_equation")
                .count(),
            2,
            "{codes:?}"
        );
        let (_, codes) = load(&format!("{MESH}*EQUATION\n1\n1, 13, 1.\n"));
        assert!(codes.contains(&"tread::deck::bad_dof"), "{codes:?}");
    }

    #[test]
    fn embedded_elements_name_host_and_guests() {
        let deck = format!(
            "{MESH}*ELEMENT, TYPE=M3D4, ELSET=CORD\n2, 1, 2, 3, 4\n*EMBEDDED ELEMENT, HOST ELSET=SKIN, ROUNDOFF TOLERANCE=1e-5\nCORD\n*EMBEDDED ELEMENT, HOST ELSET=SKINN\nCORD\n"
        );
        let (m, codes) = load(&deck);
        assert_eq!(codes, vec!["tread::deck::undefined_elset"]);
        let e = &m.constraints.embedded[0];
        assert_eq!(e.roundoff_tolerance, 1e-5);
        assert_eq!(e.exterior_tolerance, 0.05);
        assert_eq!(e.embedded.len(), 1);
    }
}

//! `*SOLID SECTION`, `*MEMBRANE SECTION`, `*SURFACE SECTION`, `*REBAR`, `*REBAR LAYER`,
//! `*SPRING`, `*DASHPOT`, `*MASS`, `*ROTARY INERTIA`.
//!
//! Data-line layouts (Abaqus Keywords Reference):
//! - `*SOLID SECTION`: optional line: thickness (plane elements);
//! - `*MEMBRANE SECTION`: thickness;
//! - `*REBAR`, by `ELEMENT=` and `GEOMETRY=`, one layer per line:
//!   CONTINUUM/ISOPARAMETRIC: elements, area, spacing, angle, fractional distance from the
//!   edge, edge number, isoparametric direction;
//!   CONTINUUM/SKEW: elements, area, spacing, angle, radial position, isoparametric
//!   direction, then a second line with the fractional distances along edges 1 to 4;
//!   SHELL/ISOPARAMETRIC: elements, area, spacing, position in the thickness, edge number;
//!   MEMBRANE/ISOPARAMETRIC: elements, area, spacing, edge number;
//!   SHELL/SKEW: elements, area, spacing, position, angle; MEMBRANE/SKEW: elements, area,
//!   spacing, angle;
//! - `*REBAR LAYER`: layer name, area per bar, spacing, position, material, angle,
//!   orientation name;
//! - `*SPRING`/`*DASHPOT`: a line of degrees of freedom (SPRING1: one; SPRING2: two; none
//!   for SPRINGA, where CalculiX decks leave it blank), then stiffness (coefficient), or
//!   with NONLINEAR: force, relative displacement (velocity) pairs;
//! - `*MASS`: mass; `*ROTARY INERTIA`: I11, I22, I33, I12, I13, I23.

use super::decode::{key_of_label, parse_f64, parse_i64, Decoder};
use super::registry::{param, required, KeywordSpec, ParamKind::*, Placement, Support};
use crate::deck::block::{Block, Field};
use crate::diag::{did_you_mean, Diagnostic};
use crate::model::element_type::{ElementType, Family};
use crate::model::material::{Constant, NameRef};
use crate::model::section::*;

pub const SPECS: &[KeywordSpec] = &[
    KeywordSpec {
        name: "SOLID SECTION",
        placement: Placement::Model,
        params: &[
            required("ELSET", Label, "element set the section applies to"),
            required("MATERIAL", Label, "name of the material"),
            param("ORIENTATION", Label, "local material directions (*ORIENTATION name)"),
            param("CONTROLS", Label, "section controls (hourglass, distortion) name"),
            param("OFFSET", Real, "CalculiX: offset of the mid-plane of expanded plane elements (only 0, the default, is supported)"),
        ],
        open_params: false,
        data: "thickness (length; plane elements only, default 1)",
        doc: "Properties of continuum elements (Abaqus Keywords Reference, *SOLID SECTION).",
        support: Support::Model,
        decode: solid_section,
    },
    KeywordSpec {
        name: "MEMBRANE SECTION",
        placement: Placement::Model,
        params: &[
            required("ELSET", Label, "element set the section applies to"),
            required("MATERIAL", Label, "name of the material"),
            param("ORIENTATION", Label, "local material directions (*ORIENTATION name)"),
            param("POISSON", Real, "effective Poisson's ratio for the thickness change"),
        ],
        open_params: false,
        data: "thickness (length, default 1)",
        doc: "Properties of membrane elements (Abaqus Keywords Reference, *MEMBRANE SECTION).",
        support: Support::Model,
        decode: membrane_section,
    },
    KeywordSpec {
        name: "SURFACE SECTION",
        placement: Placement::Model,
        params: &[
            required("ELSET", Label, "element set the section applies to"),
            param("DENSITY", Real, "mass per unit area (mass/length^2)"),
        ],
        open_params: false,
        data: "none",
        doc: "Properties of surface elements, e.g. hosts of *REBAR LAYER (Abaqus Keywords Reference, *SURFACE SECTION).",
        support: Support::Model,
        decode: surface_section,
    },
    KeywordSpec {
        name: "REBAR LAYER",
        placement: Placement::OptionOf(&["SURFACE SECTION", "MEMBRANE SECTION", "SHELL SECTION"]),
        params: &[],
        open_params: false,
        data: "layer name, area per bar (length^2), spacing (length), position (length), material, angle (deg), orientation",
        doc: "A layer of reinforcing bars in the section above (Abaqus Keywords Reference, *REBAR LAYER).",
        support: Support::Model,
        decode: rebar_layer,
    },
    KeywordSpec {
        name: "REBAR",
        placement: Placement::Model,
        params: &[
            required("ELEMENT", Choice(&["CONTINUUM", "SHELL", "MEMBRANE", "BEAM", "AXISHELL", "AXIMEMBRANE"]), "kind of host element"),
            required("MATERIAL", Label, "material of the bars"),
            required("NAME", Label, "name of this rebar set"),
            param("GEOMETRY", Choice(&["ISOPARAMETRIC", "SKEW"]), "bars parallel to an isoparametric direction (default) or skew"),
            param("ORIENTATION", Label, "orientation of skew bars in shells and membranes"),
            param("ISODIRECTION", Int, "isoparametric direction the angle output is measured from"),
            param("SINGLE", Flag, "one bar per line in continuum elements (not supported yet)"),
        ],
        open_params: false,
        data: "by ELEMENT and GEOMETRY; e.g. MEMBRANE, ISOPARAMETRIC: elements, area, spacing, edge",
        doc: "Element-based reinforcing bars (Abaqus Keywords Reference, *REBAR).",
        support: Support::Model,
        decode: rebar,
    },
    KeywordSpec {
        name: "SPRING",
        placement: Placement::Model,
        params: &[
            required("ELSET", Label, "element set of SPRING1/SPRING2/SPRINGA elements"),
            param("ORIENTATION", Label, "local directions of the degrees of freedom"),
            param("NONLINEAR", Flag, "force-displacement table instead of a stiffness"),
        ],
        open_params: false,
        data: "dofs (SPRING1: dof; SPRING2: dof1, dof2; SPRINGA: none), then stiffness (force/length)",
        doc: "Spring properties (Abaqus Keywords Reference, *SPRING).",
        support: Support::Model,
        decode: spring,
    },
    KeywordSpec {
        name: "DASHPOT",
        placement: Placement::Model,
        params: &[
            required("ELSET", Label, "element set of DASHPOT1/DASHPOT2/DASHPOTA elements"),
            param("ORIENTATION", Label, "local directions of the degrees of freedom"),
            param("NONLINEAR", Flag, "force-velocity table instead of a coefficient"),
        ],
        open_params: false,
        data: "dofs (DASHPOT1: dof; DASHPOT2: dof1, dof2; DASHPOTA: none), then coefficient (force*time/length)",
        doc: "Dashpot properties (Abaqus Keywords Reference, *DASHPOT).",
        support: Support::Model,
        decode: dashpot,
    },
    KeywordSpec {
        name: "MASS",
        placement: Placement::Model,
        params: &[required("ELSET", Label, "element set of MASS elements")],
        open_params: false,
        data: "mass",
        doc: "Point mass of MASS elements (Abaqus Keywords Reference, *MASS).",
        support: Support::Model,
        decode: mass,
    },
    KeywordSpec {
        name: "ROTARY INERTIA",
        placement: Placement::Model,
        params: &[
            required("ELSET", Label, "element set of ROTARYI elements"),
            param("ORIENTATION", Label, "local directions of the inertia tensor"),
        ],
        open_params: false,
        data: "I11, I22, I33, I12, I13, I23 (mass*length^2)",
        doc: "Rotary inertia of ROTARYI elements (Abaqus Keywords Reference, *ROTARY INERTIA).",
        support: Support::Model,
        decode: rotary_inertia,
    },
];

// ----- helpers ------------------------------------------------------------------------------

fn name_ref(b: &Block, key: &str) -> Option<NameRef> {
    b.value(key).map(|v| NameRef {
        name: v.text.clone(),
        key: v.label_key(),
        span: v.span,
    })
}

fn material_ref(b: &Block, key: &str) -> Option<MaterialRef> {
    name_ref(b, key).map(|name| MaterialRef { name, index: None })
}

/// A real field that may be blank (then `default`, without span).
fn real_field(
    cx: &mut Decoder<'_>,
    f: Option<&Field<'_>>,
    what: &str,
    default: f64,
) -> Option<Constant> {
    match f {
        Some(f) if !f.is_blank() => cx
            .real(Some(f), what, f.span)
            .map(|v| Constant::at(v, f.span)),
        Some(f) => Some(Constant::at(default, f.span)),
        None => Some(Constant::implied(default)),
    }
}

fn push(cx: &mut Decoder<'_>, b: &Block, elset: NameRef, kind: SectionKind) {
    cx.model.sections.list.push(Section {
        elset,
        elset_ix: None,
        kind,
        rebar_layers: Vec::new(),
        origin: b.span,
    });
}

fn positive(cx: &mut Decoder<'_>, c: &Constant, b: &Block, what: &str) {
    if c.value <= 0.0 {
        cx.emit(
            Diagnostic::error(
                "tread::deck::constant_out_of_range",
                format!("{} {what} = {} must be > 0", b.display(), c.value),
            )
            .with_label(c.span.unwrap_or(b.name.span), "must be > 0")
            .with_help(format!("give a positive {what}")),
        );
    }
}

// ----- sections -----------------------------------------------------------------------------

fn solid_section(b: &Block, cx: &mut Decoder<'_>) {
    let (Some(elset), Some(material)) = (name_ref(b, "ELSET"), material_ref(b, "MATERIAL")) else {
        return;
    };
    // CalculiX: OFFSET moves the mid-plane of plane elements expanded into solids; zero is
    // the default and changes nothing, any other value moves the elements.
    if let Some(v) = b.value("OFFSET") {
        if cx.param_real(b, "OFFSET") != Some(0.0) {
            cx.error_at(
                v.span,
                "tread::deck::not_supported",
                "not supported yet: *SOLID SECTION, OFFSET= other than 0",
                "tread does not offset the section's mid-plane",
                "remove OFFSET (or give 0), and place the nodes where the elements are",
            );
            return;
        }
    }
    let sources = cx.sources;
    let fields = b.all_fields(sources);
    let thickness = match fields.first() {
        Some(f) if !f.is_blank() => {
            let Some(t) = real_field(cx, Some(f), "*SOLID SECTION thickness", 1.0) else {
                return;
            };
            positive(cx, &t, b, "thickness");
            Some(t)
        }
        _ => None,
    };
    push(
        cx,
        b,
        elset,
        SectionKind::Solid {
            material,
            orientation: name_ref(b, "ORIENTATION"),
            controls: name_ref(b, "CONTROLS"),
            thickness,
        },
    );
}

fn membrane_section(b: &Block, cx: &mut Decoder<'_>) {
    let (Some(elset), Some(material)) = (name_ref(b, "ELSET"), material_ref(b, "MATERIAL")) else {
        return;
    };
    let sources = cx.sources;
    let fields = b.all_fields(sources);
    let Some(thickness) = real_field(cx, fields.first(), "*MEMBRANE SECTION thickness", 1.0) else {
        return;
    };
    positive(cx, &thickness, b, "thickness");
    push(
        cx,
        b,
        elset,
        SectionKind::Membrane {
            material,
            orientation: name_ref(b, "ORIENTATION"),
            thickness,
            poisson: b.value("POISSON").and_then(|v| parse_f64(&v.text)),
        },
    );
}

fn surface_section(b: &Block, cx: &mut Decoder<'_>) {
    let Some(elset) = name_ref(b, "ELSET") else {
        return;
    };
    let density = b.value("DENSITY").and_then(|v| parse_f64(&v.text));
    push(cx, b, elset, SectionKind::Surface { density });
}

fn rebar_layer(b: &Block, cx: &mut Decoder<'_>) {
    // The parent is the group before this one; under an unsupported *SHELL SECTION (already
    // reported) the layers are skipped.
    let groups = &cx.scope.groups;
    let parent = groups.iter().rev().nth(1).cloned().unwrap_or_default();
    if parent != "SURFACESECTION" && parent != "MEMBRANESECTION" {
        return;
    }
    let Some(section) = cx.model.sections.list.len().checked_sub(1) else {
        return;
    };
    if cx.model.sections.list[section].origin.start > b.span.start
        && cx.model.sections.list[section].origin.file == b.span.file
    {
        return;
    }
    let sources = cx.sources;
    let mut layers = Vec::new();
    for (f, line) in b.records(sources, false) {
        let Some(name) = f.first().filter(|f| !f.is_blank()) else {
            cx.missing_field("*REBAR LAYER layer name", line);
            continue;
        };
        let Some(area) = cx
            .real(f.get(1), "*REBAR LAYER area per bar", line)
            .map(|v| Constant::at(v, f[1].span))
        else {
            continue;
        };
        let Some(spacing) = cx
            .real(f.get(2), "*REBAR LAYER spacing", line)
            .map(|v| Constant::at(v, f[2].span))
        else {
            continue;
        };
        let Some(position) = real_field(cx, f.get(3), "*REBAR LAYER position", 0.0) else {
            continue;
        };
        let Some(mat) = f.get(4).filter(|f| !f.is_blank()) else {
            cx.missing_field("*REBAR LAYER material", line);
            continue;
        };
        let Some(angle) = real_field(cx, f.get(5), "*REBAR LAYER angle", 0.0) else {
            continue;
        };
        let orientation = f.get(6).filter(|f| !f.is_blank()).map(field_ref);
        positive(cx, &area, b, "area per bar");
        positive(cx, &spacing, b, "spacing");
        layers.push(RebarLayer {
            name: name.text.to_string(),
            area,
            spacing,
            position,
            material: MaterialRef {
                name: field_ref(mat),
                index: None,
            },
            angle,
            orientation,
            origin: line,
        });
    }
    cx.model.sections.list[section].rebar_layers.extend(layers);
}

fn field_ref(f: &Field<'_>) -> NameRef {
    NameRef {
        name: f.text.to_string(),
        key: key_of_label(f.text),
        span: f.span,
    }
}

fn rebar(b: &Block, cx: &mut Decoder<'_>) {
    let (Some(ev), Some(material), Some(name)) = (
        b.value("ELEMENT"),
        material_ref(b, "MATERIAL"),
        b.value("NAME"),
    ) else {
        return;
    };
    let host = match ev.value_key().as_str() {
        "CONTINUUM" => RebarHost::Continuum,
        "SHELL" => RebarHost::Shell,
        "MEMBRANE" => RebarHost::Membrane,
        _ => {
            cx.error_at(
                ev.span,
                "tread::deck::not_supported",
                format!("not supported yet: *REBAR, ELEMENT={}", ev.text),
                "tread reads rebar in CONTINUUM, SHELL and MEMBRANE elements",
                "use *EMBEDDED ELEMENT or rebar in continuum, shell or membrane hosts",
            );
            return;
        }
    };
    if let Some(p) = b.param("SINGLE") {
        cx.error_at(
            p.span,
            "tread::deck::not_supported",
            "not supported yet: *REBAR, SINGLE",
            "single bars are not read yet",
            "define a layer of uniformly spaced bars instead",
        );
        return;
    }
    let geometry = match b.value("GEOMETRY").map(|v| v.value_key()).as_deref() {
        Some("SKEW") => RebarGeometry::Skew,
        _ => RebarGeometry::Isoparametric,
    };
    let sources = cx.sources;
    let records = b.records(sources, false);
    let mut layers = Vec::new();
    let two_lines = host == RebarHost::Continuum && geometry == RebarGeometry::Skew;
    let mut i = 0;
    while i < records.len() {
        let (f, line) = &records[i];
        i += 1;
        let Some(el) = f.first().filter(|f| !f.is_blank()) else {
            cx.missing_field("*REBAR element or element set", *line);
            continue;
        };
        let Some(area) = cx
            .real(f.get(1), "*REBAR area per bar", *line)
            .map(|v| Constant::at(v, f[1].span))
        else {
            continue;
        };
        let Some(spacing) = real_field(cx, f.get(2), "*REBAR spacing", 1.0) else {
            continue;
        };
        positive(cx, &area, b, "area per bar");
        positive(cx, &spacing, b, "spacing");
        let small = |cx: &mut Decoder<'_>, k: usize, what: &str| -> Option<u8> {
            f.get(k)
                .filter(|f| !f.is_blank())
                .and_then(|ff| cx.int(Some(ff), what, ff.span))
                .map(|v| v.clamp(0, 255) as u8)
        };
        let mut layer = RebarLine {
            elements: field_ref(el),
            area,
            spacing,
            angle: None,
            position: None,
            edge: None,
            isodirection: None,
            origin: *line,
        };
        match (host, geometry) {
            (RebarHost::Continuum, RebarGeometry::Isoparametric) => {
                layer.angle = real_field(cx, f.get(3), "*REBAR angle", 0.0);
                layer.position = real_field(cx, f.get(4), "*REBAR fractional distance", 0.0);
                layer.edge = small(cx, 5, "*REBAR edge number");
                layer.isodirection = small(cx, 6, "*REBAR isoparametric direction");
            }
            (RebarHost::Continuum, RebarGeometry::Skew) => {
                layer.angle = real_field(cx, f.get(3), "*REBAR angle", 0.0);
                layer.isodirection = small(cx, 5, "*REBAR isoparametric direction");
                if two_lines {
                    // Second line: fractional distances along edges 1..4; the first nonzero
                    // one is kept with its edge.
                    match records.get(i) {
                        Some((g, _)) => {
                            i += 1;
                            for (k, gf) in g.iter().enumerate().take(4) {
                                let v = cx.real_or(Some(gf), "*REBAR fractional distance", 0.0);
                                if v != 0.0 && layer.edge.is_none() {
                                    layer.edge = Some(k as u8 + 1);
                                    layer.position = Some(Constant::at(v, gf.span));
                                }
                            }
                        }
                        None => cx.missing_field(
                            "*REBAR second line (fractional distances along edges 1 to 4)",
                            *line,
                        ),
                    }
                }
            }
            (RebarHost::Shell, RebarGeometry::Isoparametric) => {
                layer.position = real_field(cx, f.get(3), "*REBAR position", 0.0);
                layer.edge = small(cx, 4, "*REBAR edge number");
            }
            (RebarHost::Shell, RebarGeometry::Skew) => {
                layer.position = real_field(cx, f.get(3), "*REBAR position", 0.0);
                layer.angle = real_field(cx, f.get(4), "*REBAR angle", 0.0);
            }
            (RebarHost::Membrane, RebarGeometry::Isoparametric) => {
                layer.edge = small(cx, 3, "*REBAR edge number");
            }
            (RebarHost::Membrane, RebarGeometry::Skew) => {
                layer.angle = real_field(cx, f.get(3), "*REBAR angle", 0.0);
            }
        }
        if let Some(e) = layer.edge.filter(|e| *e == 0 || *e > 4) {
            let span = f
                .iter()
                .find(|x| parse_i64(x.text) == Some(e as i64))
                .map_or(*line, |x| x.span);
            cx.error_at(
                span,
                "tread::deck::constant_out_of_range",
                format!("*REBAR edge number {e} is out of range"),
                "edge 1 to 4",
                "give the isoparametric edge number 1, 2, 3 or 4",
            );
        }
        layers.push(layer);
    }
    cx.model.sections.rebar.push(Rebar {
        name: name.text.clone(),
        host,
        geometry,
        material,
        orientation: name_ref(b, "ORIENTATION"),
        layers,
        origin: b.span,
    });
}

fn spring(b: &Block, cx: &mut Decoder<'_>) {
    discrete(b, cx, true)
}

fn dashpot(b: &Block, cx: &mut Decoder<'_>) {
    discrete(b, cx, false)
}

/// Springs and dashpots are stored with an empty law here; their data are read in
/// [`validate`], when the element set's members (and so SPRING1/SPRING2/SPRINGA) are known.
fn discrete(b: &Block, cx: &mut Decoder<'_>, spring: bool) {
    let Some(elset) = name_ref(b, "ELSET") else {
        return;
    };
    if b.data.is_empty() {
        cx.emit(
            Diagnostic::error(
                "tread::deck::missing_data",
                format!("{} has no data line", b.display()),
            )
            .with_label(b.name.span, "data expected below")
            .with_help(if spring {
                "give the degrees of freedom (SPRING1/SPRING2), then the stiffness"
            } else {
                "give the degrees of freedom (DASHPOT1/DASHPOT2), then the coefficient"
            }),
        );
        return;
    }
    let d = Discrete {
        dofs: Vec::new(),
        orientation: name_ref(b, "ORIENTATION"),
        law: DiscreteLaw::Linear(Constant::implied(0.0)),
    };
    push(
        cx,
        b,
        elset,
        if spring {
            SectionKind::Spring(d)
        } else {
            SectionKind::Dashpot(d)
        },
    );
}

/// Read a spring/dashpot block's data, knowing how many degree-of-freedom fields its first
/// line holds (`None`: axial element, no such line).
fn read_discrete(cx: &mut Decoder<'_>, b: &Block, dof_count: Option<usize>, out: &mut Discrete) {
    let sources = cx.sources;
    // Blank lines (CalculiX leaves the SPRINGA degree-of-freedom line empty) carry nothing.
    let records: Vec<_> = b
        .records(sources, false)
        .into_iter()
        .filter(|(f, _)| !f.iter().all(Field::is_blank))
        .collect();
    let mut rest = &records[..];
    if let Some(n) = dof_count {
        let Some((f, line)) = records.first() else {
            return;
        };
        rest = &records[1..];
        for k in 0..n {
            if let Some(v) = cx.int(f.get(k), "degree of freedom", *line) {
                if !(1..=6).contains(&v) {
                    let span = f.get(k).map_or(*line, |x| x.span);
                    cx.error_at(span, "tread::deck::bad_dof", format!("degree of freedom {v} is out of range"), "1 to 6", "springs and dashpots act on displacement (1-3) or rotation (4-6) degrees of freedom");
                } else {
                    out.dofs.push(v as u8);
                }
            }
        }
    }
    let what = if b.key == "SPRING" {
        "stiffness"
    } else {
        "dashpot coefficient"
    };
    if b.has("NONLINEAR") {
        let variable = if b.key == "SPRING" {
            "relative displacement"
        } else {
            "relative velocity"
        };
        let mut table = Vec::new();
        let mut previous: Option<f64> = None;
        for (f, line) in rest {
            let (Some(force), Some(x)) = (
                cx.real(f.first(), "force", *line),
                cx.real(f.get(1), variable, *line),
            ) else {
                continue;
            };
            if previous.is_some_and(|p| x <= p) {
                cx.error_at(
                    f.get(1).map_or(*line, |x| x.span),
                    "tread::deck::bad_discrete_table",
                    format!("the {variable} {x} does not increase along the *{}, NONLINEAR table", b.key),
                    "not larger than the line before",
                    "give the (force, relative displacement or velocity) points in increasing order of the second value",
                );
            }
            previous = Some(x);
            table.push((force, x));
        }
        if table.len() < 2 {
            cx.error_at(
                b.name.span,
                "tread::deck::bad_discrete_table",
                format!("*{}, NONLINEAR needs at least two (force, {variable}) points, found {}", b.key, table.len()),
                "too few table points",
                "give the force at two or more values; beyond the ends the force continues with the end slopes",
            );
        }
        out.law = DiscreteLaw::Nonlinear(table);
    } else {
        match rest.first() {
            Some((f, line)) => {
                if let Some(v) = cx.real(f.first(), what, *line) {
                    if b.key == "DASHPOT" && v < 0.0 {
                        cx.error_at(
                            f[0].span,
                            "tread::deck::bad_value",
                            format!("the dashpot coefficient {v} is negative"),
                            "a dashpot coefficient is >= 0",
                            "a negative coefficient would feed energy into the model; give c >= 0 (force*time/length)",
                        );
                    }
                    out.law = DiscreteLaw::Linear(Constant::at(v, f[0].span));
                }
            }
            None => cx.missing_field(what, b.data.last().map_or(b.span, |d| d.span)),
        }
    }
}

fn mass(b: &Block, cx: &mut Decoder<'_>) {
    let Some(elset) = name_ref(b, "ELSET") else {
        return;
    };
    let sources = cx.sources;
    let fields = b.all_fields(sources);
    let Some(m) = cx
        .real(fields.first(), "mass", b.span)
        .map(|v| Constant::at(v, fields[0].span))
    else {
        return;
    };
    positive(cx, &m, b, "mass");
    push(cx, b, elset, SectionKind::Mass { mass: m });
}

fn rotary_inertia(b: &Block, cx: &mut Decoder<'_>) {
    let Some(elset) = name_ref(b, "ELSET") else {
        return;
    };
    let sources = cx.sources;
    let fields = b.all_fields(sources);
    if fields.is_empty() {
        cx.missing_field("I11", b.span);
        return;
    }
    let names = ["I11", "I22", "I33", "I12", "I13", "I23"];
    let mut inertia = [Constant::implied(0.0); 6];
    for (k, name) in names.iter().enumerate() {
        let Some(c) = real_field(cx, fields.get(k), name, 0.0) else {
            return;
        };
        inertia[k] = c;
    }
    for c in &inertia[..3] {
        if c.value < 0.0 {
            cx.emit(
                Diagnostic::error(
                    "tread::deck::constant_out_of_range",
                    format!("*ROTARY INERTIA principal value {} is negative", c.value),
                )
                .with_label(c.span.unwrap_or(b.name.span), "must be >= 0")
                .with_help(
                    "I11, I22 and I33 are moments of inertia (mass*length^2), never negative",
                ),
            );
        }
    }
    push(
        cx,
        b,
        elset,
        SectionKind::RotaryInertia {
            inertia,
            orientation: name_ref(b, "ORIENTATION"),
        },
    );
}

// ----- after decoding ---------------------------------------------------------------------------

/// Whether an orientation exists (Some: orientations are decoded before validation runs).
fn orientation_exists(cx: &Decoder<'_>, key: &str) -> Option<bool> {
    Some(cx.model.orientations.get(key).is_some())
}

/// Report a reference to a material that does not exist; returns its index if it does.
pub(crate) fn resolve_material(cx: &mut Decoder<'_>, m: &NameRef) -> Option<usize> {
    if let Some(i) = cx.model.materials.index_of(&m.key) {
        return Some(i);
    }
    let hint = did_you_mean(&m.name, cx.model.materials.names())
        .map(|s| format!("did you mean {s}?"))
        .unwrap_or_else(|| "define it with *MATERIAL, NAME=... or correct the name".to_string());
    cx.emit(
        Diagnostic::error(
            "tread::deck::undefined_material",
            format!("material {} is not defined", m.name),
        )
        .with_label(m.span, "no such material")
        .with_help(hint),
    );
    None
}

fn resolve_elset(cx: &mut Decoder<'_>, r: &NameRef) -> Option<usize> {
    if let Some(i) = cx.model.mesh.elsets.index_of(&r.key) {
        return Some(i);
    }
    let hint =
        did_you_mean(&r.name, cx.model.mesh.elsets.names()).map(|s| format!("did you mean {s}?"));
    cx.emit(super::mesh::undefined_set(r.span, &r.name, false, hint));
    None
}

fn check_orientation(cx: &mut Decoder<'_>, o: &Option<NameRef>) {
    let Some(o) = o else { return };
    if orientation_exists(cx, &o.key) == Some(false) {
        cx.emit(
            Diagnostic::error(
                "tread::deck::undefined_orientation",
                format!("orientation {} is not defined", o.name),
            )
            .with_label(o.span, "no such orientation")
            .with_help("define it with *ORIENTATION, NAME=... or correct the name"),
        );
    }
}

/// Resolve sections' names, read spring/dashpot data, assign elements to sections, and
/// report: missing materials and sets, elements with two sections, solid and membrane
/// elements without a section, materials no section uses.
pub fn validate(cx: &mut Decoder<'_>) {
    let mut sections = std::mem::take(&mut cx.model.sections);
    let mut material_used = vec![false; cx.model.materials.len()];
    for s in &mut sections.list {
        s.elset_ix = resolve_elset(cx, &s.elset);
        match &mut s.kind {
            SectionKind::Solid {
                material,
                orientation,
                ..
            }
            | SectionKind::Membrane {
                material,
                orientation,
                ..
            } => {
                material.index = resolve_material(cx, &material.name);
                check_orientation(cx, orientation);
            }
            SectionKind::RotaryInertia { orientation, .. } => check_orientation(cx, orientation),
            SectionKind::Spring(d) | SectionKind::Dashpot(d) => {
                check_orientation(cx, &d.orientation);
                let types: Vec<ElementType> = s
                    .elset_ix
                    .map(|i| {
                        let mut t: Vec<ElementType> = cx.model.mesh.elsets.sets[i]
                            .members
                            .iter()
                            .map(|&e| cx.model.mesh.elements.types[e as usize])
                            .collect();
                        t.sort_by_key(|t| t.name());
                        t.dedup();
                        t
                    })
                    .unwrap_or_default();
                let dof_count = match types.first().map(|t| t.name()) {
                    Some("SPRING1" | "DASHPOT1") => Some(1),
                    Some("SPRING2" | "DASHPOT2") => Some(2),
                    Some(_) => None,
                    // Unknown members: a first line with small integers and more lines after
                    // it is read as degrees of freedom.
                    None => None,
                };
                let origin = s.origin;
                let deck = cx.deck;
                if let Some(b) = deck.blocks.iter().find(|b| b.span == origin) {
                    read_discrete(cx, b, dof_count, d);
                }
            }
            _ => {}
        }
        for l in &mut s.rebar_layers {
            l.material.index = resolve_material(cx, &l.material.name);
            check_orientation(cx, &l.orientation);
        }
        if let Some(i) = s.kind.material().and_then(|m| m.index) {
            material_used[i] = true;
        }
        for l in &s.rebar_layers {
            if let Some(i) = l.material.index {
                material_used[i] = true;
            }
        }
    }
    for r in &mut sections.rebar {
        r.material.index = resolve_material(cx, &r.material.name);
        if let Some(i) = r.material.index {
            material_used[i] = true;
        }
        check_orientation(cx, &r.orientation);
        for l in &r.layers {
            let f = Field {
                text: &l.elements.name,
                span: l.elements.span,
            };
            let _ = super::mesh::resolve_elem_ref(cx, &f);
        }
    }
    // Elements → section.
    let n = cx.model.mesh.elements.len();
    let mut by_element: Vec<Option<u32>> = vec![None; n];
    let mut clashes: Vec<(usize, usize, u32)> = Vec::new();
    for (si, s) in sections.list.iter().enumerate() {
        let Some(set) = s.elset_ix else { continue };
        for &e in &cx.model.mesh.elsets.sets[set].members {
            match by_element[e as usize] {
                Some(first) if first as usize != si => {
                    if !clashes.iter().any(|c| c.0 == first as usize && c.1 == si) {
                        clashes.push((
                            first as usize,
                            si,
                            cx.model.mesh.elements.labels[e as usize],
                        ));
                    }
                }
                _ => by_element[e as usize] = Some(si as u32),
            }
        }
    }
    for (first, second, label) in clashes {
        cx.emit(
            Diagnostic::error(
                "tread::deck::two_sections",
                format!(
                    "element {label} gets a second section from *{}",
                    sections.list[second].kind.keyword()
                ),
            )
            .with_label(
                sections.list[second].elset.span,
                "second section for elements of this set",
            )
            .with_note(sections.list[first].origin, "first section")
            .with_help(
                "give every element one section; split the element sets so they do not overlap",
            ),
        );
    }
    let mut without: Vec<u32> = Vec::new();
    for (e, s) in by_element.iter().enumerate() {
        let ty = cx.model.mesh.elements.types[e];
        if s.is_none()
            && matches!(
                ty.family(),
                Family::Solid | Family::Planar | Family::Membrane
            )
        {
            without.push(e as u32);
        }
    }
    if let Some(&first) = without.first() {
        let label = cx.model.mesh.elements.labels[first as usize];
        let span = cx.model.mesh.elements.origin[first as usize];
        cx.emit(
            Diagnostic::warning("tread::deck::element_without_section", format!("{} solid or membrane element(s) have no section, e.g. element {label}", without.len()))
                .with_label(span, "no *SOLID SECTION or *MEMBRANE SECTION covers this element")
                .with_help("assign a section to their element set; elements without a section carry no stiffness"),
        );
    }
    // A deck with no section at all is a material library: nothing to advise.
    let any_section = !sections.list.is_empty() || !sections.rebar.is_empty();
    for (i, used) in material_used.iter().enumerate() {
        if !used && any_section {
            let m = &cx.model.materials.list[i];
            cx.emit(
                Diagnostic::advice(
                    "tread::deck::unused_material",
                    format!("material {} is used by no section", m.name),
                )
                .with_label(m.origin, "defined here")
                .with_help("remove it, or name it in a section's MATERIAL="),
            );
        }
    }
    sections.by_element = by_element;
    cx.model.sections = sections;
}

#[cfg(test)]
mod tests {
    use crate::model::section::*;

    use crate::keywords::test_support::{codes, load};

    const MESH: &str = "*NODE\n1,0,0,0\n2,1,0,0\n3,1,1,0\n4,0,1,0\n5,0,0,1\n6,1,0,1\n7,1,1,1\n8,0,1,1\n*ELEMENT, TYPE=C3D8H, ELSET=TREAD\n1, 1,2,3,4,5,6,7,8\n*ELEMENT, TYPE=M3D4, ELSET=PLY\n2, 1,2,3,4\n*MATERIAL, NAME=Rubber\n*HYPERELASTIC, NEO HOOKE\n0.5, 0.01\n*MATERIAL, NAME=Cord\n*ELASTIC\n4000., 0.3\n";

    #[test]
    fn solid_and_membrane_sections_with_rebar_layer() {
        let deck = format!("{MESH}*SOLID SECTION, ELSET=TREAD, MATERIAL=RUBBER\n*MEMBRANE SECTION, ELSET=PLY, MATERIAL=Rubber\n0.8\n*REBAR LAYER\nBelt1, 0.2, 1.1, 0.0, CORD, 22.\n");
        let (m, d) = load(&deck);
        assert!(d.diagnostics.is_empty(), "{:?}", codes(&d));
        assert_eq!(m.sections.list.len(), 2);
        assert_eq!(
            m.sections.section_of(0).unwrap().kind.keyword(),
            "SOLID SECTION"
        );
        let ply = m.sections.section_of(1).unwrap();
        assert!(
            matches!(ply.kind, SectionKind::Membrane { thickness, .. } if thickness.value == 0.8)
        );
        let layer = &ply.rebar_layers[0];
        assert_eq!(
            (
                layer.name.as_str(),
                layer.area.value,
                layer.spacing.value,
                layer.angle.value
            ),
            ("Belt1", 0.2, 1.1, 22.0)
        );
        assert_eq!(layer.material.index, Some(1));
    }

    #[test]
    fn missing_names_and_overlaps() {
        let deck = format!("{MESH}*SOLID SECTION, ELSET=TREAD, MATERIAL=Rubbr\n*SOLID SECTION, ELSET=TREAD, MATERIAL=RUBBER\n*MEMBRANE SECTION, ELSET=PLYY, MATERIAL=RUBBER\n1.\n");
        let (_, d) = load(&deck);
        let c = codes(&d);
        for code in [
            "tread::deck::undefined_material",
            "tread::deck::two_sections",
            "tread::deck::undefined_elset",
            "tread::deck::element_without_section",
            "tread::deck::unused_material",
        ] {
            assert!(c.contains(&code), "{code} in {c:?}");
        }
        let m = d
            .diagnostics
            .iter()
            .find(|x| x.code == "tread::deck::undefined_material")
            .unwrap();
        assert_eq!(m.help.as_deref(), Some("did you mean Rubber?"));
    }

    #[test]
    fn springs_dashpots_masses() {
        let deck = "*NODE\n1,0,0,0\n2,1,0,0\n*ELEMENT, TYPE=SPRINGA, ELSET=ESPRING\n1, 1, 2\n*ELEMENT, TYPE=SPRING2, ELSET=S2\n2, 1, 2\n*ELEMENT, TYPE=DASHPOTA, ELSET=EDASH\n3, 1, 2\n*ELEMENT, TYPE=MASS, ELSET=M\n4, 1\n*ELEMENT, TYPE=ROTARYI, ELSET=RI\n5, 2\n*SPRING,ELSET=ESPRING\n\n10.\n*SPRING, ELSET=S2, NONLINEAR\n1, 3\n0., 0.\n10., 1.\n*DASHPOT,ELSET=EDASH\n\n1.E-7,63711.56\n*MASS, ELSET=M\n0.5\n*ROTARY INERTIA, ELSET=RI\n1., 2., 3.\n";
        let (m, d) = load(deck);
        assert!(d.diagnostics.is_empty(), "{:?}", codes(&d));
        let kinds: Vec<&SectionKind> = m.sections.list.iter().map(|s| &s.kind).collect();
        assert!(
            matches!(kinds[0], SectionKind::Spring(Discrete { law: DiscreteLaw::Linear(k), dofs, .. }) if k.value == 10.0 && dofs.is_empty())
        );
        assert!(
            matches!(kinds[1], SectionKind::Spring(Discrete { law: DiscreteLaw::Nonlinear(t), dofs, .. }) if t.len() == 2 && dofs == &vec![1, 3])
        );
        assert!(
            matches!(kinds[2], SectionKind::Dashpot(Discrete { law: DiscreteLaw::Linear(c), .. }) if c.value == 1e-7)
        );
        assert!(matches!(kinds[3], SectionKind::Mass { mass } if mass.value == 0.5));
        assert!(
            matches!(kinds[4], SectionKind::RotaryInertia { inertia, .. } if inertia[2].value == 3.0 && inertia[5].value == 0.0)
        );
    }

    #[test]
    fn rebar_membrane_isoparametric() {
        let deck = format!("{MESH}*SOLID SECTION, ELSET=TREAD, MATERIAL=RUBBER\n*MEMBRANE SECTION, ELSET=PLY, MATERIAL=RUBBER\n*REBAR, ELEMENT=MEMBRANE, MATERIAL=CORD, NAME=Carcass\nPLY, 0.3, 1.2, 2\n*REBAR, ELEMENT=MEMBRANE, MATERIAL=CORD, NAME=Bad, GEOMETRY=SKEW\n2, 0.3, 1.2, 45.\n");
        let (m, d) = load(&deck);
        assert!(d.diagnostics.is_empty(), "{:?}", codes(&d));
        let r = &m.sections.rebar[0];
        assert_eq!(r.layers[0].edge, Some(2));
        assert_eq!(m.sections.rebar[1].layers[0].angle.unwrap().value, 45.0);
    }
}

//! The rebar of a model as assembly entries: one [`RebarInstance`] per `*REBAR` data line
//! and host element, holding the cord points of that layer (`element::rebar`). The cords
//! act on the host element's nodes, so an instance is assembled like an extra element on
//! the host's dofs (after the continuum elements and springs).
//!
//! Executed: `*REBAR, ELEMENT=CONTINUUM, GEOMETRY=ISOPARAMETRIC` in hexahedral hosts (C3D8,
//! C3D8H, C3D8R, C3D20, C3D20R) and `*REBAR LAYER` in a `*SURFACE SECTION` on SFM3D4/SFM3D4R
//! surface elements or in a `*MEMBRANE SECTION` on M3D4 membranes (which add their own
//! stiffness, `element::membrane`), their nodes embedded in hexahedra by `*EMBEDDED ELEMENT`
//! (see [`embedded_constraints`]) or shared with the solid, with an `*ELASTIC` cord material. Everything else that
//! `*REBAR` can say is refused here with a "not supported yet" diagnostic at its line.

use super::system::LinearConstraints;
use crate::deck::source::Span;
use crate::diag::Diagnostic;
use crate::element::rebar::{
    surface_layer_points, CordLaw, CordPoint, CordResult, IsoparametricLayer, LayerAxes, LayerError,
};
use crate::element::shape::Shape;
use crate::model::element_type::ElementType;
use crate::model::mesh::{ElemIx, Mesh};
use crate::model::section::{RebarGeometry, RebarHost, SectionKind};
use crate::model::Model;
use nalgebra::Vector3;

/// One rebar layer in one host element.
#[derive(Clone, Debug)]
pub struct RebarInstance {
    /// Host element (dense index).
    pub element: ElemIx,
    /// Index into `model.sections.rebar` and the data line within it; for a `*REBAR LAYER`,
    /// index into `model.sections.list` and the layer within the section.
    pub rebar: usize,
    pub line: usize,
    /// Area of one bar.
    pub area: f64,
    /// Cord law (`*ELASTIC` E, or `*HYPERELASTIC` in uniaxial stress).
    pub law: CordLaw,
    pub points: Vec<CordPoint>,
    /// Global dofs: the host element's, `3·node + component`.
    pub dofs: Vec<u32>,
    /// Offset of the instance's points in [`Rebars::results`].
    pub result_offset: usize,
    /// Position of the instance's first point among the rebar points of its host element
    /// (output slot of RBFOR/RBANG).
    pub slot: usize,
}

impl RebarInstance {
    /// RBANG of the instance's points, in point order, at the global displacements `u`
    /// (`element::rebar::cord_angle`: output only, not computed by the force path).
    pub fn angles<'a>(&'a self, u: &[[f64; 3]]) -> impl Iterator<Item = f64> + 'a {
        let mut ue = [[0.0; 3]; crate::element::MAX_ELEMENT_NODES];
        let n = self.dofs.len() / 3;
        for (a, d) in self.dofs.chunks_exact(3).enumerate() {
            ue[a] = u[d[0] as usize / 3];
        }
        self.points
            .iter()
            .map(move |p| crate::element::rebar::cord_angle(p, &ue[..n]))
    }
}

/// All rebar of the system and the cord results of the last evaluation.
#[derive(Clone, Debug, Default)]
pub struct Rebars {
    pub instances: Vec<RebarInstance>,
    /// Cord results per point, `instances[i].result_offset + q`.
    pub results: Vec<CordResult>,
    /// Largest number of rebar points in one element (output slots of RBFOR/RBANG).
    pub max_points_per_element: usize,
}

impl Rebars {
    pub fn is_empty(&self) -> bool {
        self.instances.is_empty()
    }

    /// The rebar of `model`, or why the solver cannot run them.
    pub fn build(model: &Model) -> Result<Rebars, Vec<Diagnostic>> {
        let mesh = &model.mesh;
        let mut out = Rebars::default();
        let mut errors = Vec::new();
        let mut slots = vec![0usize; mesh.elements.len()];
        let refuse = |what: String, span| {
            Diagnostic::error(
                "tread::run::not_supported",
                format!("not supported yet: {what}"),
            )
            .with_label(span, "defined here")
        };
        for (ri, rebar) in model.sections.rebar.iter().enumerate() {
            if rebar.host != RebarHost::Continuum || rebar.geometry != RebarGeometry::Isoparametric
            {
                let (host, geometry) = (rebar.host.keyword(), rebar.geometry.keyword());
                errors.push(
                    refuse(
                        format!("*REBAR, ELEMENT={host}, GEOMETRY={geometry} in the solver"),
                        rebar.origin,
                    )
                    .with_help("the solver runs *REBAR, ELEMENT=CONTINUUM, GEOMETRY=ISOPARAMETRIC in hexahedra"),
                );
                continue;
            }
            if let Some(o) = &rebar.orientation {
                // Abaqus Keywords Reference, *REBAR: ORIENTATION "is meaningful only for skew
                // rebar in shell and membrane elements"; isoparametric continuum rebar take
                // their angle in the element's isoparametric space.
                errors.push(
                    Diagnostic::error(
                        "tread::run::rebar_orientation",
                        "ORIENTATION has no meaning on *REBAR, ELEMENT=CONTINUUM, GEOMETRY=ISOPARAMETRIC (Abaqus reads it only for skew rebar in shells and membranes)",
                    )
                    .with_label(o.span, "this orientation")
                    .with_help(
                        "remove ORIENTATION (the angle is given in the element's isoparametric space), or carry the ply as a *REBAR LAYER on SFM3D4 surface elements embedded in the solid, whose data line names the orientation",
                    ),
                );
                continue;
            }
            let Some(mi) = rebar.material.index else {
                continue; // reported by the deck reader
            };
            let law = match cord_law(model, mi, rebar.material.name.span) {
                Ok(law) => law,
                Err(d) => {
                    errors.push(d);
                    continue;
                }
            };
            for (li, line) in rebar.layers.iter().enumerate() {
                let area = line.area.value;
                let spacing = line.spacing.value;
                if !(area > 0.0 && spacing > 0.0 && area.is_finite() && spacing.is_finite()) {
                    errors.push(
                        Diagnostic::error(
                            "tread::run::rebar_geometry",
                            format!("rebar area {area:e} and spacing {spacing:e} must be positive"),
                        )
                        .with_label(line.origin, "this layer")
                        .with_help(
                            "give the cross-section area of one bar and the distance between bars",
                        ),
                    );
                    continue;
                }
                let (Some(edge), Some(direction)) = (line.edge, line.isodirection) else {
                    errors.push(
                        Diagnostic::error(
                            "tread::run::rebar_geometry",
                            "isoparametric continuum rebar need an edge number and an isoparametric direction",
                        )
                        .with_label(line.origin, "this layer")
                        .with_help("data line: elements, area, spacing, angle, fractional distance, edge number (1-4), isoparametric direction (1-3)"),
                    );
                    continue;
                };
                let layer = IsoparametricLayer {
                    direction,
                    edge,
                    fraction: line.position.map_or(0.0, |p| p.value),
                    angle: line.angle.map_or(0.0, |a| a.value),
                };
                let Some(elements) = elements_named(model, &line.elements.name) else {
                    errors.push(
                        Diagnostic::error(
                            "tread::run::rebar_geometry",
                            format!(
                                "no element or element set {} for this rebar layer",
                                line.elements.name
                            ),
                        )
                        .with_label(line.elements.span, "not defined")
                        .with_help("name an element label or an *ELSET defined in the deck"),
                    );
                    continue;
                };
                let mut reported = false;
                for e in elements {
                    let ty = mesh.elements.types[e as usize];
                    let Some(shape) = hexahedron(ty) else {
                        if !reported {
                            reported = true;
                            errors.push(
                                Diagnostic::error(
                                    "tread::run::rebar_host",
                                    format!(
                                        "not supported yet: rebar in {} elements (element {})",
                                        ty.name(),
                                        mesh.elements.labels[e as usize]
                                    ),
                                )
                                .with_label(line.origin, "this layer")
                                .with_label(mesh.elements.origin[e as usize], "host element")
                                .with_help("continuum rebar run in hexahedra: C3D8, C3D8H, C3D8R, C3D20, C3D20R"),
                            );
                        }
                        continue;
                    };
                    let nodes = mesh.elements.nodes(e);
                    let reference: Vec<[f64; 3]> = nodes
                        .iter()
                        .map(|&n| mesh.nodes.coords[n as usize])
                        .collect();
                    let points = match layer.points(shape, &reference, area, spacing) {
                        Ok(p) => p,
                        Err(err) => {
                            if !reported {
                                reported = true;
                                errors.push(
                                    Diagnostic::error(
                                        "tread::run::rebar_geometry",
                                        format!(
                                            "rebar layer in element {}: {err}",
                                            mesh.elements.labels[e as usize]
                                        ),
                                    )
                                    .with_label(line.origin, "this layer")
                                    .with_help("data line: elements, area, spacing, angle, fractional distance (0-1), edge number (1-4), isoparametric direction (1-3)"),
                                );
                            }
                            continue;
                        }
                    };
                    out.push_instance(e, ri, li, area, law.clone(), points, mesh, &mut slots);
                }
            }
        }
        // *REBAR LAYER in a *SURFACE SECTION on SFM3D4/SFM3D4R surface elements.
        for (si, section) in model.sections.list.iter().enumerate() {
            if section.rebar_layers.is_empty() {
                continue;
            }
            match &section.kind {
                // Membranes add their own stiffness (element::membrane); the cords add to it.
                SectionKind::Surface { density: None } | SectionKind::Membrane { .. } => {}
                SectionKind::Surface { density: Some(_) } => {
                    errors.push(
                        refuse(
                            "*SURFACE SECTION, DENSITY on rebar surfaces in the solver (they carry no mass)".into(),
                            section.origin,
                        )
                        .with_help("remove DENSITY; the host carries the mass"),
                    );
                    continue;
                }
                other => {
                    errors.push(
                        refuse(
                            format!("*REBAR LAYER in a *{} in the solver (the section's own stiffness)", other.keyword()),
                            section.origin,
                        )
                        .with_help("carry plies as *REBAR LAYER in a *SURFACE SECTION on SFM3D4 elements embedded in the solid"),
                    );
                    continue;
                }
            }
            let Some(set) = section.elset_ix else {
                continue; // reported by the deck reader
            };
            let members = &mesh.elsets.sets[set].members;
            for (li, layer) in section.rebar_layers.iter().enumerate() {
                // The orientation the angle is measured from (blank: the default projected
                // directions); an undefined name is reported by the deck reader.
                let orientation = match &layer.orientation {
                    None => None,
                    Some(o) => match model.orientations.get(&o.key) {
                        Some(orientation) => Some((orientation, o.span)),
                        None => continue,
                    },
                };
                if layer.position.value != 0.0 {
                    errors.push(
                        refuse(
                            "a *REBAR LAYER off the surface (position ≠ 0) in the solver".into(),
                            layer.position.span.unwrap_or(layer.origin),
                        )
                        .with_help(
                            "surface elements carry their layer in their plane: give position 0",
                        ),
                    );
                    continue;
                }
                let Some(mi) = layer.material.index else {
                    continue;
                };
                let law = match cord_law(model, mi, layer.material.name.span) {
                    Ok(law) => law,
                    Err(d) => {
                        errors.push(d);
                        continue;
                    }
                };
                let (area, spacing) = (layer.area.value, layer.spacing.value);
                if !(area > 0.0 && spacing > 0.0 && area.is_finite() && spacing.is_finite()) {
                    errors.push(
                        Diagnostic::error(
                            "tread::run::rebar_geometry",
                            format!("rebar area {area:e} and spacing {spacing:e} must be positive"),
                        )
                        .with_label(layer.origin, "this layer")
                        .with_help(
                            "give the cross-section area of one bar and the distance between bars",
                        ),
                    );
                    continue;
                }
                let mut reported = false;
                for &e in members {
                    let ty = mesh.elements.types[e as usize];
                    let label = mesh.elements.labels[e as usize];
                    let points = if matches!(
                        ty,
                        ElementType::SFM3D4 | ElementType::SFM3D4R | ElementType::M3D4
                    ) {
                        let reference: Vec<[f64; 3]> = mesh
                            .elements
                            .nodes(e)
                            .iter()
                            .map(|&n| mesh.nodes.coords[n as usize])
                            .collect();
                        let basis = |x: [f64; 3]| {
                            orientation.and_then(|(o, _)| o.basis_in_element(mesh, &reference, x))
                        };
                        let axes = match orientation {
                            None => LayerAxes::Default,
                            Some((o, _)) => LayerAxes::Oriented {
                                basis: &basis,
                                normal_axis: o.additional_rotation.0,
                            },
                        };
                        surface_layer_points(&reference, area, spacing, layer.angle.value, &axes)
                            .map_err(|err| match (err, orientation) {
                                (
                                    err @ (LayerError::Orientation | LayerError::AxisInSurface(_)),
                                    Some((o, span)),
                                ) => Diagnostic::error(
                                    "tread::run::rebar_orientation",
                                    format!("element {label}: orientation {}: {err}", o.name),
                                )
                                .with_label(span, "the layer's orientation")
                                .with_label(o.origin, "defined here")
                                .with_help("on the orientation's second data line give the local axis (1, 2 or 3) closest to the surface normal: the next axis (1 → 2, 2 → 3, 3 → 1) projected onto the surface is the direction the rebar angle is measured from; a cylindrical or spherical system must not have its axis or centre on the layer"),
                                (err, _) => Diagnostic::error(
                                    "tread::run::rebar_geometry",
                                    format!("element {label}: {err}"),
                                )
                                .with_help("give the surface element four distinct corner nodes"),
                            })
                    } else {
                        Err(Diagnostic::error(
                            "tread::run::rebar_host",
                            format!(
                                "element {label}: not supported yet: *REBAR LAYER on {} elements",
                                ty.name()
                            ),
                        )
                        .with_help("rebar layers run on SFM3D4/SFM3D4R surface elements with a *SURFACE SECTION and on M3D4 membranes with a *MEMBRANE SECTION"))
                    };
                    let points = match points {
                        Ok(p) => p,
                        Err(d) => {
                            if !reported {
                                reported = true;
                                errors.push(
                                    d.with_label(layer.origin, "this layer").with_label(
                                        mesh.elements.origin[e as usize],
                                        "this element",
                                    ),
                                );
                            }
                            continue;
                        }
                    };
                    out.push_instance(e, si, li, area, law.clone(), points, mesh, &mut slots);
                }
            }
        }
        if errors.is_empty() {
            Ok(out)
        } else {
            Err(errors)
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn push_instance(
        &mut self,
        e: ElemIx,
        rebar: usize,
        line: usize,
        area: f64,
        law: CordLaw,
        points: Vec<CordPoint>,
        mesh: &Mesh,
        slots: &mut [usize],
    ) {
        let dofs = mesh
            .elements
            .nodes(e)
            .iter()
            .flat_map(|&n| (0..3).map(move |i| 3 * n + i))
            .collect();
        let slot = slots[e as usize];
        slots[e as usize] += points.len();
        self.max_points_per_element = self.max_points_per_element.max(slots[e as usize]);
        let result_offset = self.results.len();
        self.results
            .resize(result_offset + points.len(), CordResult::default());
        self.instances.push(RebarInstance {
            element: e,
            rebar,
            line,
            area,
            law,
            points,
            dofs,
            result_offset,
            slot,
        });
    }

    /// RBFOR (`force`, from the last force evaluation) or RBANG (computed here at the
    /// displacements `u`, [`RebarInstance::angles`]) per element and rebar slot, NaN where an
    /// element has fewer rebar points: `values[element · max_points_per_element + slot]`.
    pub fn element_values(&self, element_count: usize, force: bool, u: &[[f64; 3]]) -> Vec<f64> {
        let slots = self.max_points_per_element;
        let mut values = vec![f64::NAN; element_count * slots];
        for inst in &self.instances {
            let at = inst.element as usize * slots + inst.slot;
            let target = &mut values[at..at + inst.points.len()];
            if force {
                let results = &self.results[inst.result_offset..][..inst.points.len()];
                for (v, r) in target.iter_mut().zip(results) {
                    *v = r.force;
                }
            } else {
                for (v, angle) in target.iter_mut().zip(inst.angles(u)) {
                    *v = angle;
                }
            }
        }
        values
    }

    /// Cord forces of every instance at displacements `u` added to `force` (length
    /// dof_count); returns the cord strain energy. For the explicit force loop.
    pub fn add_forces(
        &mut self,
        u: &[[f64; 3]],
        kinematics: crate::element::Kinematics,
        force: &mut [f64],
    ) -> f64 {
        let mut energy = 0.0;
        let mut local = Vec::new();
        let mut ue = Vec::new();
        for inst in &self.instances {
            ue.clear();
            ue.extend(inst.dofs.chunks_exact(3).map(|d| u[d[0] as usize / 3]));
            local.clear();
            local.resize(inst.dofs.len(), 0.0);
            for (q, p) in inst.points.iter().enumerate() {
                let r = crate::element::rebar::cord_point(
                    p, inst.area, &inst.law, &ue, kinematics, &mut local, None,
                );
                energy += r.energy;
                self.results[inst.result_offset + q] = r;
            }
            for (&d, f) in inst.dofs.iter().zip(&local) {
                force[d as usize] += f;
            }
        }
        energy
    }

    /// Stable-increment bound of the cords alone, 2/ω with ω² ≤ max_m k_m/m_m: Gershgorin
    /// rows k_m of the assembled cord stiffness over the lumped nodal mass `mass` (per dof),
    /// so that cords of several elements sharing a node add up. The cord wave speed √(E/ρ)
    /// enters through the host's mass, since rebar carry no mass of their own.
    ///
    /// Cords on eliminated nodes (the embedded nodes of `*EMBEDDED ELEMENT`, u_d = Σ c_m u_m)
    /// act on the masters through the reduced stiffness Tᵀ K T, whose rows are bounded by
    /// Σ_a |c_am| Σ_b |K_ab| s_b with s_b = Σ_n |c_bn| (1 for an independent node): the row
    /// of a dependent node is spread over its masters with |c|, after each column is weighted
    /// with the s of its node.
    pub fn stable_increment(&self, mass: &[f64], constraints: &LinearConstraints) -> f64 {
        let mut rows = vec![0.0; mass.len() / 3];
        let mut local = Vec::new();
        let mut weights = Vec::new();
        let spread = |d: u32| -> Option<&Vec<(u32, f64)>> { constraints.dependent.get(&d) };
        for inst in &self.instances {
            let nodes = inst.dofs.len() / 3;
            weights.clear();
            weights.extend((0..nodes).map(|b| {
                spread(inst.dofs[3 * b]).map_or(1.0, |m| m.iter().map(|x| x.1.abs()).sum())
            }));
            local.clear();
            local.resize(nodes, 0.0);
            // The small-strain axial modulus (E, or E₀ of a hyperelastic cord), as for the
            // elements' wave speeds.
            let modulus = inst.law.initial_modulus();
            for p in &inst.points {
                crate::element::rebar::row_stiffness(p, modulus, &weights, &mut local);
            }
            for (a, k) in local.iter().enumerate() {
                let d = inst.dofs[3 * a];
                match spread(d) {
                    None => rows[d as usize / 3] += k,
                    Some(masters) => {
                        for &(m, c) in masters {
                            rows[m as usize / 3] += c.abs() * k;
                        }
                    }
                }
            }
        }
        // Masters of different components of one node are the same nodes (embedding and
        // ties act on all three components alike); ω² per node with its x-dof mass.
        let mut omega2: f64 = 0.0;
        for (node, k) in rows.iter().enumerate() {
            let m = mass[3 * node];
            if *k > 0.0 && m > 0.0 {
                omega2 = omega2.max(k / m);
            }
        }
        if omega2 > 0.0 {
            2.0 / omega2.sqrt()
        } else {
            f64::INFINITY
        }
    }
}

/// Force (into `force`, the instance's local dofs), tangent (into `stiffness`, when given)
/// and cord results of one instance at the global displacements `u`; returns its energy.
pub fn assemble_instance(
    inst: &RebarInstance,
    u: &[[f64; 3]],
    kinematics: crate::element::Kinematics,
    force: &mut [f64],
    stiffness: Option<&mut [f64]>,
    results: &mut [CordResult],
) -> f64 {
    let mut ue = [[0.0; 3]; crate::element::MAX_ELEMENT_NODES];
    let n = inst.dofs.len() / 3;
    for (a, d) in inst.dofs.chunks_exact(3).enumerate() {
        ue[a] = u[d[0] as usize / 3];
    }
    force.fill(0.0);
    let mut stiffness = stiffness;
    if let Some(k) = stiffness.as_deref_mut() {
        k.fill(0.0);
    }
    let mut energy = 0.0;
    for (p, r) in inst.points.iter().zip(results.iter_mut()) {
        *r = crate::element::rebar::cord_point(
            p,
            inst.area,
            &inst.law,
            &ue[..n],
            kinematics,
            force,
            stiffness.as_deref_mut(),
        );
        energy += r.energy;
    }
    energy
}

/// The combined stable increment of two parts of the stiffness acting on the same masses:
/// ω² ≤ ω₁² + ω₂², so Δt = 1/√(1/Δt₁² + 1/Δt₂²).
pub fn combined_increment(a: f64, b: f64) -> f64 {
    if !b.is_finite() {
        return a;
    }
    if !a.is_finite() {
        return b;
    }
    1.0 / (1.0 / (a * a) + 1.0 / (b * b)).sqrt()
}

fn hexahedron(ty: ElementType) -> Option<Shape> {
    use ElementType as T;
    match ty {
        T::C3D8 | T::C3D8H | T::C3D8R => Some(Shape::Hex8),
        T::C3D20 | T::C3D20R => Some(Shape::Hex20),
        _ => None,
    }
}

/// The elements an element label or element set name stands for.
fn elements_named(model: &Model, name: &str) -> Option<Vec<ElemIx>> {
    let mesh = &model.mesh;
    if name.as_bytes().first().is_some_and(|b| b.is_ascii_digit()) {
        let label: u32 = name.trim().parse().ok()?;
        return mesh.elements.index_of(label).map(|e| vec![e]);
    }
    // `Instance.label`: an element of a part instance (rebar defined inside a *PART).
    if let Some((instance, label)) = name.rsplit_once('.') {
        if let Ok(local) = label.trim().parse::<u32>() {
            let instance = crate::keywords::decode::key_of_label(instance);
            return mesh.instance_element(&instance, local).map(|e| vec![e]);
        }
    }
    let key = crate::keywords::decode::key_of_label(name);
    mesh.elsets
        .get(&key)
        .map(|s| s.members.clone())
        .filter(|m| !m.is_empty())
}

/// True for a surface element (SFM3D4/SFM3D4R with a `*SURFACE SECTION`): it has no
/// stiffness of its own (Abaqus Analysis User's Guide, "Surface elements": they carry only
/// their rebar layers), so it has no continuum formulation; its cords, if it has
/// `*REBAR LAYER`s, are [`RebarInstance`]s on its own nodes. Without layers it still serves
/// as a face: a rim closing a fluid cavity, a surface for loads.
pub fn is_surface_element(model: &Model, e: ElemIx) -> bool {
    let ty = model.mesh.elements.types[e as usize];
    matches!(ty, ElementType::SFM3D4 | ElementType::SFM3D4R)
        && model
            .sections
            .section_of(e)
            .is_some_and(|s| matches!(s.kind, SectionKind::Surface { .. }))
}

/// True for a membrane with a stiffness of its own (M3D3/M3D4 with a `*MEMBRANE SECTION`,
/// `element::membrane`): it may be embedded and carry `*REBAR LAYER`s on its nodes.
pub fn is_membrane_element(model: &Model, e: ElemIx) -> bool {
    let ty = model.mesh.elements.types[e as usize];
    matches!(
        ty,
        ElementType::M3D3 | ElementType::M3D4 | ElementType::M3D4R
    ) && model
        .sections
        .section_of(e)
        .is_some_and(|s| matches!(s.kind, SectionKind::Membrane { .. }))
}

/// The cord law of a rebar material, or the diagnostic: `*ELASTIC` (E; ν unused) or a
/// `*HYPERELASTIC` form in uniaxial stress (`material::cord`). Stateful behaviours and
/// `*ELASTIC` together with `*HYPERELASTIC` are refused.
fn cord_law(model: &Model, mi: usize, named_at: Span) -> Result<CordLaw, Diagnostic> {
    let material = &model.materials.list[mi];
    let refuse = |message: String, help: &str| {
        Diagnostic::error("tread::run::rebar_material", message)
            .with_label(named_at, "the cord material")
            .with_label(material.origin, "defined here")
            .with_help(help.to_string())
    };
    let stateful = [
        (material.hysteresis.is_some(), "*HYSTERESIS"),
        (material.viscoelastic.is_some(), "*VISCOELASTIC"),
        (material.mullins.is_some(), "*MULLINS EFFECT"),
        (material.plastic_network.is_some(), "*PLASTIC NETWORK"),
    ];
    if let Some((_, what)) = stateful.iter().find(|(present, _)| *present) {
        return Err(refuse(
            format!(
                "not supported yet: rebar material {} with {what}: cords take a stateless law",
                material.name
            ),
            "give the cords a material of their own with *ELASTIC or *HYPERELASTIC only (cords carry axial force only; their history is not tracked)",
        ));
    }
    match (&material.elastic, &material.hyperelastic) {
        (Some(e), None) => {
            let modulus = e.youngs_modulus.value;
            if !(modulus > 0.0 && modulus.is_finite()) {
                return Err(Diagnostic::error(
                    "tread::run::rebar_material",
                    format!(
                        "the cord modulus of material {} must be positive (E = {modulus:e})",
                        material.name
                    ),
                )
                .with_label(e.origin, "these constants")
                .with_help("give a positive Young's modulus on *ELASTIC"));
            }
            Ok(CordLaw::Linear { modulus })
        }
        (None, Some(h)) => {
            let law = crate::material::registry::hyperelastic_law(&h.form)
                .and_then(|law| crate::material::cord::UniaxialStress::new(law.into()))
                .map_err(|message| {
                    Diagnostic::error(
                        "tread::run::rebar_material",
                        format!("cord material {}: {message}", material.name),
                    )
                    .with_label(h.origin, "these constants")
                    .with_help("check the *HYPERELASTIC constants")
                })?;
            Ok(CordLaw::Hyperelastic(law))
        }
        (Some(_), Some(_)) => Err(refuse(
            format!(
                "not supported yet: rebar material {} has both *ELASTIC and *HYPERELASTIC (which one the cords follow is ambiguous)",
                material.name
            ),
            "keep one of them: *ELASTIC (E) for a cord linear in the log strain, or *HYPERELASTIC for a rubber-like cord in uniaxial stress",
        )),
        (None, None) => Err(refuse(
            format!(
                "rebar material {} has no *ELASTIC or *HYPERELASTIC behaviour",
                material.name
            ),
            "give the cords *ELASTIC (E; ν is not used) or *HYPERELASTIC",
        )),
    }
}

/// `*EMBEDDED ELEMENT`: every node of the embedded elements that is not a node of a host
/// element follows the host element containing it, u_s = Σ_a N_a(ξ_s) u_a (ξ_s found by
/// Newton's method on the host's isoparametric map), as (dependent dof, [(master dof,
/// coefficient)]) for `LinearConstraints`. Hosts: hexahedra of `HOST ELSET` (all hexahedra
/// without it); embedded elements: rebar surfaces ([`is_surface_element`]).
#[allow(clippy::type_complexity)]
pub fn embedded_constraints(model: &Model) -> Result<Vec<(u32, Vec<(u32, f64)>)>, Vec<Diagnostic>> {
    let mesh = &model.mesh;
    let mut out = Vec::new();
    let mut errors = Vec::new();
    for embedded in &model.constraints.embedded {
        let hosts: Vec<(ElemIx, Shape)> = match embedded.host {
            Some(set) => mesh.elsets.sets[set].members.clone(),
            None => (0..mesh.elements.len() as ElemIx).collect(),
        }
        .into_iter()
        .filter_map(|e| hexahedron(mesh.elements.types[e as usize]).map(|s| (e, s)))
        .collect();
        if hosts.is_empty() {
            errors.push(
                Diagnostic::error(
                    "tread::run::embedded",
                    "no hexahedral host element for *EMBEDDED ELEMENT",
                )
                .with_label(embedded.origin, "this constraint")
                .with_help("HOST ELSET must contain C3D8, C3D8H, C3D8R, C3D20 or C3D20R elements"),
            );
            continue;
        }
        let host_nodes: std::collections::HashSet<u32> = hosts
            .iter()
            .flat_map(|&(e, _)| mesh.elements.nodes(e).iter().copied())
            .collect();
        let mut nodes = Vec::new();
        let mut seen = std::collections::HashSet::new();
        for &r in &embedded.embedded {
            for e in mesh.elements_of(r) {
                if !is_surface_element(model, e) && !is_membrane_element(model, e) {
                    let ty = mesh.elements.types[e as usize];
                    errors.push(
                        Diagnostic::error(
                            "tread::run::not_supported",
                            format!(
                                "not supported yet: embedding {} elements (element {})",
                                ty.name(),
                                mesh.elements.labels[e as usize]
                            ),
                        )
                        .with_label(embedded.origin, "this constraint")
                        .with_label(mesh.elements.origin[e as usize], "embedded element")
                        .with_help("the solver embeds SFM3D4/SFM3D4R surface elements with a *SURFACE SECTION carrying *REBAR LAYER, and M3D3/M3D4/M3D4R membranes"),
                    );
                    break;
                }
                for &n in mesh.elements.nodes(e) {
                    if !host_nodes.contains(&n) && seen.insert(n) {
                        nodes.push(n);
                    }
                }
            }
        }
        if embedded.absolute_exterior_tolerance.is_some() {
            errors.push(
                Diagnostic::error(
                    "tread::run::not_supported",
                    "not supported yet: *EMBEDDED ELEMENT, ABSOLUTE EXTERIOR TOLERANCE",
                )
                .with_label(embedded.origin, "this constraint")
                .with_help("give EXTERIOR TOLERANCE (a fraction of the host element size) instead"),
            );
            continue;
        }
        let tolerance = embedded.exterior_tolerance.max(1e-6);
        for n in nodes {
            let x = Vector3::from(mesh.nodes.coords[n as usize]);
            let mut best: Option<(f64, ElemIx, Vec<f64>)> = None;
            for &(e, shape) in &hosts {
                let reference: Vec<[f64; 3]> = mesh
                    .elements
                    .nodes(e)
                    .iter()
                    .map(|&m| mesh.nodes.coords[m as usize])
                    .collect();
                if let Some((xi, values)) = locate(shape, &reference, x, tolerance) {
                    let size = xi.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
                    if best.as_ref().is_none_or(|b| size < b.0) {
                        best = Some((size, e, values));
                    }
                }
            }
            let Some((_, host, values)) = best else {
                errors.push(
                    Diagnostic::error(
                        "tread::run::embedded_outside",
                        format!(
                            "embedded node {} at ({}, {}, {}) lies outside every host element",
                            mesh.nodes.labels[n as usize], x[0], x[1], x[2]
                        ),
                    )
                    .with_label(embedded.origin, "this constraint")
                    .with_label(mesh.nodes.origin[n as usize], "this node")
                    .with_help("move the node into the host mesh, add the elements around it to HOST ELSET, or raise EXTERIOR TOLERANCE"),
                );
                continue;
            };
            let host_nodes = mesh.elements.nodes(host);
            for i in 0..3 {
                let masters: Vec<(u32, f64)> = host_nodes
                    .iter()
                    .zip(&values)
                    .filter(|(_, w)| w.abs() > 1e-13)
                    .map(|(&m, &w)| (3 * m + i, w))
                    .collect();
                out.push((3 * n + i, masters));
            }
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(errors)
    }
}

/// Natural coordinates of the point `x` in a host element and its shape-function values
/// there, when it lies inside (max |ξ_i| ≤ 1 + tolerance); Newton's method on
/// x(ξ) = Σ N_a(ξ) X_a from the centre.
fn locate(
    shape: Shape,
    reference: &[[f64; 3]],
    x: Vector3<f64>,
    tolerance: f64,
) -> Option<([f64; 3], Vec<f64>)> {
    let n = shape.node_count();
    // Bounding box with the tolerance as a fraction of its size.
    let mut lo = Vector3::repeat(f64::INFINITY);
    let mut hi = Vector3::repeat(f64::NEG_INFINITY);
    for p in reference {
        let p = Vector3::from(*p);
        lo = lo.inf(&p);
        hi = hi.sup(&p);
    }
    let pad = (hi - lo) * tolerance;
    if (0..3).any(|i| x[i] < lo[i] - pad[i] || x[i] > hi[i] + pad[i]) {
        return None;
    }
    let mut values = vec![0.0; n];
    let mut natural = vec![[0.0; 3]; n];
    let mut xi = Vector3::zeros();
    let size = (hi - lo).norm();
    for _ in 0..30 {
        shape.eval([xi[0], xi[1], xi[2]], &mut values, &mut natural);
        let mut r = -x;
        let mut j = nalgebra::Matrix3::<f64>::zeros();
        for ((p, v), d) in reference.iter().zip(&values).zip(&natural) {
            let p = Vector3::from(*p);
            r += p * *v;
            for i in 0..3 {
                for k in 0..3 {
                    j[(i, k)] += p[i] * d[k];
                }
            }
        }
        if r.norm() <= 1e-12 * size {
            break;
        }
        let step = j.try_inverse()? * r;
        xi -= step;
        if xi.iter().any(|v| !v.is_finite() || v.abs() > 10.0) {
            return None;
        }
    }
    shape.eval([xi[0], xi[1], xi[2]], &mut values, &mut natural);
    let inside = xi.iter().all(|v| v.abs() <= 1.0 + tolerance);
    inside.then_some(([xi[0], xi[1], xi[2]], values))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::cord::UniaxialStress;
    use crate::material::hyperelastic::ReducedPolynomial;

    fn instance(law: CordLaw) -> Rebars {
        let reference: Vec<[f64; 3]> = Shape::Hex8
            .natural_nodes()
            .iter()
            .map(|xi| xi.map(|v| 0.5 * (v + 1.0)))
            .collect();
        let layer = IsoparametricLayer {
            direction: 3,
            edge: 1,
            fraction: 0.5,
            angle: 0.0,
        };
        let points = layer.points(Shape::Hex8, &reference, 0.01, 0.1).unwrap();
        Rebars {
            instances: vec![RebarInstance {
                element: 0,
                rebar: 0,
                line: 0,
                area: 0.01,
                law,
                points,
                dofs: (0..24).collect(),
                result_offset: 0,
                slot: 0,
            }],
            results: vec![CordResult::default(); 4],
            max_points_per_element: 4,
        }
    }

    /// Requirement (explicit stable increment): a hyperelastic cord enters the bound with its
    /// small-strain axial modulus, E₀ = 3 μ₀ incompressible and 9 K₀ μ₀/(3 K₀ + μ₀) with
    /// D1 > 0: the same increment as a linear cord of that modulus.
    #[test]
    fn hyperelastic_cords_bound_the_increment_with_their_initial_modulus() {
        let mass = vec![1e-3; 24];
        let constraints = LinearConstraints::default();
        for (d1, e0) in [(0.0, 150.0), (0.01, 9.0 * 200.0 * 50.0 / (600.0 + 50.0))] {
            let law = ReducedPolynomial::neo_hooke(25.0, d1).unwrap();
            let hyper =
                CordLaw::Hyperelastic(UniaxialStress::new(std::sync::Arc::new(law)).unwrap());
            let a = instance(hyper).stable_increment(&mass, &constraints);
            let b = instance(CordLaw::Linear { modulus: e0 }).stable_increment(&mass, &constraints);
            assert!(
                a.is_finite() && (a - b).abs() < 1e-12 * b,
                "D1 = {d1}: {a} vs {b}"
            );
        }
    }

    /// A 2 × 2 × 2 neo-Hooke C3D8 block of side 1 (nodes 1 + i + 3 (j + 3 k)) with the cord
    /// definitions `cords` (a `*REBAR` block, or surface elements with their section and
    /// `*EMBEDDED ELEMENT`) and `*ELASTIC` cords of modulus 1000.
    fn block_with(cords: &str) -> Model {
        let mut text = String::from("*NODE\n");
        for k in 0..3 {
            for j in 0..3 {
                for i in 0..3 {
                    let id = 1 + i + 3 * (j + 3 * k);
                    text += &format!(
                        "{id}, {}, {}, {}\n",
                        0.5 * i as f64,
                        0.5 * j as f64,
                        0.5 * k as f64
                    );
                }
            }
        }
        text += "*ELEMENT, TYPE=C3D8, ELSET=BLOCK\n";
        let mut e = 1;
        for k in 0..2 {
            for j in 0..2 {
                for i in 0..2 {
                    let id = |a: usize, b: usize, c: usize| 1 + a + 3 * (b + 3 * c);
                    text += &format!(
                        "{e}, {}, {}, {}, {}, {}, {}, {}, {}\n",
                        id(i, j, k),
                        id(i + 1, j, k),
                        id(i + 1, j + 1, k),
                        id(i, j + 1, k),
                        id(i, j, k + 1),
                        id(i + 1, j, k + 1),
                        id(i + 1, j + 1, k + 1),
                        id(i, j + 1, k + 1)
                    );
                    e += 1;
                }
            }
        }
        text += "*MATERIAL, NAME=RUBBER\n*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n\
                 *MATERIAL, NAME=CORD\n*ELASTIC\n1000., 0.3\n\
                 *SOLID SECTION, ELSET=BLOCK, MATERIAL=RUBBER\n";
        text += cords;
        let (_, model, diags) = crate::load_text(
            std::path::Path::new("block.inp"),
            &text,
            &Default::default(),
        );
        assert!(!diags.has_errors(), "{:?}", diags.diagnostics);
        model
    }

    /// Requirement (issue 7, Newton with angled cords): the assembled global tangent of a
    /// block with an angled ply of linear cords, through the host's scatter, the symmetric
    /// (lower) storage and, for the embedded layer, the elimination u_s = Σ N_a u_a, is the
    /// derivative of the assembled residual: every column K e_j against a central difference
    /// of the residual over the independent dofs, at a finite stretch and shear where the
    /// cords carry force (so that their geometric term counts), within 1e-6 of the largest
    /// entry. Continuum `*REBAR` at 20° and a ±20° pair, and an embedded SFM3D4 layer at
    /// 20° off the element faces.
    #[test]
    fn assembled_tangent_of_angled_cords_matches_finite_differences() {
        use crate::analysis::sparsity::PatternKind;
        use crate::analysis::system::System;
        use crate::element::registry::Convention;
        use crate::element::Kinematics;
        let embedded =
            "*NODE\n101, 0., 0.3, 0.\n102, 1., 0.3, 0.\n103, 1., 0.3, 1.\n104, 0., 0.3, 1.\n\
             *ELEMENT, TYPE=SFM3D4, ELSET=PLY\n101, 101, 102, 103, 104\n\
             *SURFACE SECTION, ELSET=PLY\n*REBAR LAYER\nL1, 0.01, 0.1, 0., CORD, 20.\n\
             *EMBEDDED ELEMENT, HOST ELSET=BLOCK\nPLY\n";
        let cases = [
            (
                "continuum 20°",
                "*REBAR, ELEMENT=CONTINUUM, MATERIAL=CORD, GEOMETRY=ISOPARAMETRIC, NAME=P\n\
                 BLOCK, 0.01, 0.1, 20., 0.5, 1, 3\n"
                    .to_string(),
            ),
            (
                "continuum ±20°",
                "*REBAR, ELEMENT=CONTINUUM, MATERIAL=CORD, GEOMETRY=ISOPARAMETRIC, NAME=P\n\
                 BLOCK, 0.01, 0.1, 20., 0.3, 1, 3\nBLOCK, 0.01, 0.1, -20., 0.7, 1, 3\n"
                    .to_string(),
            ),
            ("embedded 20°", embedded.to_string()),
        ];
        for (name, cords) in &cases {
            let model = block_with(cords);
            let mut system = System::build(&model, Convention::Abaqus, PatternKind::SymmetricLower)
                .unwrap_or_else(|d| panic!("{d:?}"));
            assert!(!system.rebar.is_empty());
            let nodes = system.node_count;
            let dofs = 3 * nodes;
            // Stretch 1.2 along X, shear 0.15 in XZ, and a smooth non-affine part.
            let coords = model.mesh.nodes.coords.clone();
            let mut u: Vec<[f64; 3]> = coords
                .iter()
                .map(|x| {
                    [
                        0.2 * x[0] + 0.15 * x[2] + 0.02 * (3.0 * x[1]).sin(),
                        -0.05 * x[1] + 0.01 * (2.0 * x[0]).cos(),
                        -0.04 * x[2] + 0.02 * x[0] * x[1],
                    ]
                })
                .collect();
            system.constraints.apply(&mut u);
            let start = vec![[0.0; 3]; nodes];
            let entries = system.plan.pattern.stored_entries();
            let mut values = vec![0.0; entries];
            let mut residual = vec![0.0; dofs];
            system
                .assemble(
                    &start,
                    &u,
                    1.0,
                    1.0,
                    Kinematics::Finite,
                    Some(&mut values[..]),
                    &mut residual,
                    None,
                )
                .unwrap();
            let free: Vec<usize> = (0..dofs)
                .filter(|&d| !system.constraints.is_dependent(d))
                .collect();
            assert_eq!(free.len() < dofs, name.starts_with("embedded"), "{name}");
            let scale = values.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let h = 1e-6;
            let mut worst: f64 = 0.0;
            for &j in &free {
                let mut column = vec![0.0; dofs];
                let mut unit = vec![0.0; dofs];
                unit[j] = 1.0;
                crate::solve::newton::multiply_add(
                    &system.plan.pattern,
                    &values,
                    &unit,
                    &mut column,
                );
                let mut at = |delta: f64| {
                    let mut v = u.clone();
                    v[j / 3][j % 3] += delta;
                    system.constraints.apply(&mut v);
                    let mut r = vec![0.0; dofs];
                    system
                        .assemble(&start, &v, 1.0, 1.0, Kinematics::Finite, None, &mut r, None)
                        .unwrap();
                    r
                };
                let (plus, minus) = (at(h), at(-h));
                for &i in &free {
                    let fd = (plus[i] - minus[i]) / (2.0 * h);
                    worst = worst.max((fd - column[i]).abs());
                }
            }
            assert!(
                worst < 1e-6 * scale,
                "{name}: |K − FD| = {worst:e} of {scale:e}"
            );
            println!(
                "{name}: {} free dofs, |K − FD| = {worst:.2e} of max |K| {scale:.3e}",
                free.len()
            );
        }
    }
}

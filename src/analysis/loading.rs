//! Prescribed displacements and loads of one step as functions of the step time (Abaqus
//! Analysis User's Guide, "Amplitude curves" and "Prescribed conditions").
//!
//! - Without an amplitude a condition follows the step's default (`*STEP, AMPLITUDE=`,
//!   RAMP for static steps): linear from its value at the start of the step to its new value;
//!   STEP applies the new value at once.
//! - With an amplitude the value is magnitude × A(t) (`VALUE=RELATIVE`) or A(t) (ABSOLUTE),
//!   t the step time unless the amplitude says `TIME=TOTAL TIME`.
//! - A displacement condition starts from the node's displacement at the start of the step;
//!   `FIXED` holds it there. A load not redefined in a step keeps its value.

use super::system::{FacePressure, System};
use crate::deck::source::Span;
use crate::diag::Diagnostic;
use crate::model::amplitude::{Amplitude, AmplitudeTime, AmplitudeValue};
use crate::model::faces::FaceId;
use crate::model::load::{AmplitudeRef, BoundaryKind, DistributedLoadKind, Load};
use crate::model::step::StepAmplitude;

/// How a value moves from `start` to `target` over the step.
#[derive(Clone, Copy, Debug)]
pub struct Variation<'a> {
    start: f64,
    target: f64,
    amplitude: Option<&'a Amplitude>,
    default: StepAmplitude,
}

impl Variation<'_> {
    /// True when an amplitude gives the time dependence.
    pub fn has_amplitude(&self) -> bool {
        self.amplitude.is_some()
    }

    pub fn at(&self, step_time: f64, period: f64, step_start_total: f64) -> f64 {
        match self.amplitude {
            Some(a) => {
                let t = match a.time {
                    AmplitudeTime::StepTime => step_time,
                    AmplitudeTime::TotalTime => step_start_total + step_time,
                };
                match a.value {
                    AmplitudeValue::Relative => self.target * a.value_at(t),
                    AmplitudeValue::Absolute => a.value_at(t),
                }
            }
            None => match self.default {
                StepAmplitude::Step => self.target,
                StepAmplitude::Ramp => {
                    let f = if period > 0.0 {
                        (step_time / period).clamp(0.0, 1.0)
                    } else {
                        1.0
                    };
                    self.start + (self.target - self.start) * f
                }
            },
        }
    }
}

/// One prescribed dof.
#[derive(Clone, Copy, Debug)]
pub struct PrescribedDof<'a> {
    pub dof: usize,
    /// What is prescribed: the displacement, or (`*BOUNDARY, TYPE=VELOCITY/ACCELERATION`)
    /// its rate, which the procedure integrates into the displacement.
    pub kind: BoundaryKind,
    variation: Variation<'a>,
    /// The `*BOUNDARY` data line.
    pub origin: Span,
    /// A reference or tied node of a prescribed rigid body: the value is the body's motion
    /// (`analysis::rigid_body`), not `variation`.
    pub rigid: Option<RigidDof>,
}

/// A dof that follows a prescribed rigid body.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RigidDof {
    /// Index into [`StepLoading::rigid_motions`].
    pub motion: usize,
    /// Index into the body's tied nodes (None: the reference node).
    pub tied: Option<u32>,
    pub component: u8,
}

#[derive(Clone, Copy, Debug)]
struct NodalLoad<'a> {
    dof: usize,
    variation: Variation<'a>,
}

#[derive(Clone, Copy, Debug)]
struct PressureLoad<'a> {
    instance: usize,
    face: FaceId,
    variation: Variation<'a>,
}

/// Body force per unit reference volume (gravity: ρ g) applied through node volumes.
#[derive(Clone, Debug)]
struct BodyLoad<'a> {
    /// Force per node at unit magnitude.
    unit_force: Vec<[f64; 3]>,
    variation: Variation<'a>,
}

/// The loading of one step.
#[derive(Clone, Debug)]
pub struct StepLoading<'a> {
    pub period: f64,
    pub step_start_total: f64,
    pub prescribed: Vec<PrescribedDof<'a>>,
    nodal: Vec<NodalLoad<'a>>,
    pressures: Vec<PressureLoad<'a>>,
    bodies: Vec<BodyLoad<'a>>,
    /// Pressure of each fluid cavity given by `*BOUNDARY` on dof 8 of its reference node
    /// (None: the cavity is closed in this step).
    cavity_pressures: Vec<Option<Variation<'a>>>,
    /// Rigid bodies whose reference node has all six dofs prescribed (their tied nodes are
    /// in `prescribed`).
    pub rigid_motions: Vec<super::rigid_body::BodyMotion<'a>>,
    /// Rigid bodies with no dof prescribed (explicit steps: free motion).
    pub free_bodies: Vec<usize>,
    /// Rigid bodies with some dofs of the reference node prescribed and the others free
    /// (explicit steps: `analysis::rigid_mixed`; implicit: `analysis::rigid_elimination`).
    pub partial_bodies: Vec<super::rigid_body::BodyDrives<'a>>,
    /// `*CLOAD` moments on dofs 4-6 of rigid-body reference nodes.
    moments: Vec<BodyMoment<'a>>,
    /// `*CLOAD, FOLLOWER` forces on reference nodes whose rotation the step prescribes.
    followers: Vec<FollowerForce<'a>>,
    /// `*BOUNDARY` on dofs 4-6 of the reference nodes of analytical rigid surfaces: the
    /// surface turns with them (`crate::contact`, [`Self::surface_rotations_at`]).
    pub surface_rotations: Vec<SurfaceRotation<'a>>,
}

/// Where the prescribed rotation of a body comes from.
#[derive(Clone, Copy, Debug)]
enum RotationSource {
    /// Index into [`StepLoading::rigid_motions`] (all six dofs prescribed).
    Motion(usize),
    /// Index into [`StepLoading::partial_bodies`] (dofs 4-6 prescribed, some of 1-3 free).
    Partial(usize),
}

/// A follower force (`*CLOAD, FOLLOWER` on dof 1, 2 or 3) on a rigid-body reference node
/// (Abaqus Keywords Reference, *CLOAD: "the load rotates with the rotation at the node"):
/// F(t) = R(t) f(t) e_component with R the node's finite rotation. The rotation is prescribed
/// in the step, so the force does not depend on the unknowns and adds no load stiffness.
#[derive(Clone, Copy, Debug)]
struct FollowerForce<'a> {
    ref_node: u32,
    component: usize,
    rotation: RotationSource,
    variation: Variation<'a>,
}

/// A prescribed rotation component (dof 4 + `component`) of an analytical surface's
/// reference node: the total rotation vector's component, or its rate (`TYPE=VELOCITY`).
#[derive(Clone, Copy, Debug)]
pub struct SurfaceRotation<'a> {
    pub node: u32,
    pub component: usize,
    pub kind: BoundaryKind,
    variation: Variation<'a>,
    pub origin: Span,
}

/// A concentrated moment (`*CLOAD` on dof 4, 5 or 6) on a rigid-body reference node.
#[derive(Clone, Copy, Debug)]
struct BodyMoment<'a> {
    body: usize,
    component: usize,
    variation: Variation<'a>,
}

/// How a `*BOUNDARY` value varies over the step, from `start` (the value at the start of the
/// step). A condition carried over from an earlier step (`carried`) keeps its value; FIXED
/// holds the value at the start of the step (or a zero rate). A prescribed velocity or
/// acceleration without an amplitude holds its value over the whole step (applied at once).
fn boundary_variation<'m>(
    system: &System<'m>,
    bc: &crate::model::load::Boundary,
    start: f64,
    carried: bool,
    default: StepAmplitude,
) -> Variation<'m> {
    let rate = bc.kind != BoundaryKind::Displacement;
    let target = if bc.fixed && !rate {
        start
    } else if bc.fixed {
        0.0
    } else {
        bc.magnitude
    };
    Variation {
        start: if rate { target } else { start },
        target,
        amplitude: if bc.fixed {
            None
        } else {
            amplitude(system, bc.amplitude.as_ref())
        },
        default: if carried && bc.amplitude.is_none() {
            StepAmplitude::Step
        } else {
            default
        },
    }
}

fn amplitude<'m>(system: &System<'m>, r: Option<&AmplitudeRef>) -> Option<&'m Amplitude> {
    r.and_then(|r| system.model.amplitudes.get(&r.key))
}

impl<'m> StepLoading<'m> {
    /// The loading of step `step` (0-based), starting from displacements `u_start`. Warnings
    /// (ignored rotational dofs) go to `warnings`; errors are returned.
    pub fn build(
        system: &System<'m>,
        step: usize,
        u_start: &[[f64; 3]],
        step_start_total: f64,
        warnings: &mut Vec<Diagnostic>,
    ) -> Result<StepLoading<'m>, Vec<Diagnostic>> {
        let model = system.model;
        let history = &model.history;
        let this = &history.steps[step];
        let period = this.procedure.as_ref().map_or(1.0, |p| p.time_period());
        let default = this.effective_amplitude();
        let mesh = &model.mesh;
        let mut errors = Vec::new();

        // One kind of condition per dof and step (Abaqus: a velocity and a displacement on
        // the same dof conflict).
        let mut kinds: std::collections::HashMap<(u32, u8), &crate::model::load::Boundary> =
            std::collections::HashMap::new();
        for bc in &this.boundaries {
            for dof in bc.dofs().filter(|&d| d <= 3) {
                for node in mesh.nodes_of(bc.target) {
                    match kinds.get(&(node, dof)) {
                        Some(first) if first.kind != bc.kind => {
                            errors.push(
                                Diagnostic::error(
                                    "tread::run::conflicting_boundary",
                                    format!(
                                        "node {} dof {dof} has a {} and a {} boundary condition in the same step",
                                        mesh.nodes.labels[node as usize],
                                        kind_name(first.kind),
                                        kind_name(bc.kind)
                                    ),
                                )
                                .with_label(bc.origin, format!("{} here", kind_name(bc.kind)))
                                .with_label(first.origin, format!("{} here", kind_name(first.kind)))
                                .with_help("prescribe either the displacement or its rate on a degree of freedom in a step (a later step may switch)"),
                            );
                        }
                        Some(_) => {}
                        None => {
                            kinds.insert((node, dof), bc);
                        }
                    }
                }
            }
        }
        if step_is_static(this) {
            if let Some(bc) = this
                .boundaries
                .iter()
                .find(|b| b.kind == BoundaryKind::Acceleration)
            {
                errors.push(
                    Diagnostic::error(
                        "tread::run::acceleration_in_static",
                        "*BOUNDARY, TYPE=ACCELERATION in a static step: a static step has no accelerations",
                    )
                    .with_label(bc.origin, "this boundary condition")
                    .with_help("prescribe a displacement (or TYPE=VELOCITY, which a static step integrates over time)"),
                );
            }
        }
        let mut prescribed: Vec<PrescribedDof<'m>> = Vec::new();
        let mut warned = std::collections::HashSet::new();
        let mut held_rotations: std::collections::HashSet<(u32, u8)> =
            std::collections::HashSet::new();
        let mut cavity_pressures: Vec<Option<Variation<'m>>> =
            vec![None; system.cavities.list.len()];
        type Drive<'b> = Option<(&'b crate::model::load::Boundary, bool)>;
        let mut rigid_drives: Vec<[Drive<'m>; 6]> = vec![[None; 6]; system.rigid.bodies.len()];
        let mut surface_rotations: Vec<SurfaceRotation<'m>> = Vec::new();
        for active in history.effective_boundaries(step) {
            let bc = active.condition;
            let cavity = mesh
                .nodes_of(active.target)
                .into_iter()
                .find_map(|n| system.cavities.by_ref_node(n));
            if let (8, Some(c)) = (active.dof, cavity) {
                // Abaqus: degree of freedom 8 of the cavity reference node is the pressure.
                if bc.kind != BoundaryKind::Displacement {
                    errors.push(not_supported(
                        "a cavity pressure given by TYPE=VELOCITY or ACCELERATION",
                        bc.origin,
                    ));
                    continue;
                }
                let carried = active.defined_in != Some(step);
                let start = system.cavities.list[c].converged.pressure;
                cavity_pressures[c] = Some(Variation {
                    start,
                    target: if bc.fixed { start } else { bc.magnitude },
                    amplitude: if bc.fixed {
                        None
                    } else {
                        amplitude(system, bc.amplitude.as_ref())
                    },
                    default: if carried && bc.amplitude.is_none() {
                        StepAmplitude::Step
                    } else {
                        default
                    },
                });
                continue;
            }
            if active.dof == 8 {
                errors.push(
                    Diagnostic::error(
                        "tread::run::not_a_cavity_node",
                        "degree of freedom 8 is a fluid-cavity pressure, but this node is no *FLUID CAVITY reference node",
                    )
                    .with_label(bc.origin, "this boundary condition")
                    .with_help("prescribe the pressure at the REF NODE= of the *FLUID CAVITY"),
                );
                continue;
            }
            // A distributing coupling's reference node follows its coupling nodes (its
            // translations are eliminated, it has no rotation dofs of its own).
            if let Some(coupling) = system
                .distributing
                .iter()
                .find(|c| mesh.nodes_of(active.target).contains(&c.ref_node))
            {
                errors.push(
                    not_supported(
                        "a *BOUNDARY on the reference node of a *DISTRIBUTING coupling (its motion is the coupling nodes' weighted mean; only loads are applied to it)",
                        bc.origin,
                    )
                    .with_label(coupling.origin, "this coupling"),
                );
                continue;
            }
            // Rigid bodies (analysis::rigid_body): dofs 1-6 of a reference node drive its
            // body; a tied node takes no condition of its own.
            if !system.rigid.is_empty() {
                let nodes = mesh.nodes_of(active.target);
                if let Some((n, b)) = nodes
                    .iter()
                    .find_map(|&n| system.rigid.body_of_tied(n).map(|b| (n, b)))
                {
                    if warned.insert(bc.origin) {
                        errors.push(super::rigid_body::tied_boundary_error(
                            model,
                            n,
                            bc.origin,
                            &system.rigid.bodies[b],
                        ));
                    }
                    continue;
                }
                if let Some(b) = nodes.iter().find_map(|&n| system.rigid.by_ref_node(n)) {
                    if nodes.len() > 1 || active.dof > 6 {
                        errors.push(not_supported(
                            "a *BOUNDARY on a rigid-body reference node together with other nodes, or on a dof above 6",
                            bc.origin,
                        ));
                    } else {
                        rigid_drives[b][active.dof as usize - 1] =
                            Some((bc, active.defined_in != Some(step)));
                    }
                    // The rotations of a discrete rigid body that is a contact master also
                    // turn its faceted surface (below); everything else is the body's.
                    let turns_a_surface = nodes.len() == 1
                        && (4..=6).contains(&active.dof)
                        && system
                            .contact
                            .as_ref()
                            .is_some_and(|c| c.reference_nodes().contains(&nodes[0]));
                    if !turns_a_surface {
                        continue;
                    }
                }
            }
            if active.dof > 3 {
                // The rotations of an analytical surface's reference node turn the surface
                // (docs/contact.md): not ignored.
                let analytical_reference = system.contact.as_ref().is_some_and(|c| {
                    let references = c.reference_nodes();
                    mesh.nodes_of(active.target)
                        .iter()
                        .all(|n| references.contains(n))
                });
                if let (true, Some(c), true) = (
                    analytical_reference,
                    system.contact.as_ref(),
                    active.dof <= 6,
                ) {
                    if bc.kind == BoundaryKind::Acceleration {
                        errors.push(not_supported(
                            "TYPE=ACCELERATION on the rotations of an analytical surface's reference node (give the rotation, or its rate with TYPE=VELOCITY)",
                            bc.origin,
                        ));
                        continue;
                    }
                    let component = (active.dof - 4) as usize;
                    let carried = active.defined_in != Some(step);
                    for node in mesh.nodes_of(active.target) {
                        let start = c.rotation_vector_of(node)[component];
                        let rotation = SurfaceRotation {
                            node,
                            component,
                            kind: bc.kind,
                            variation: boundary_variation(system, bc, start, carried, default),
                            origin: bc.origin,
                        };
                        match surface_rotations
                            .iter_mut()
                            .find(|r: &&mut SurfaceRotation<'_>| {
                                r.node == node && r.component == component
                            }) {
                            Some(r) => *r = rotation,
                            None => surface_rotations.push(rotation),
                        }
                    }
                    continue;
                }
                // The held rotations of a partial kinematic coupling's reference node (it
                // has no rotation dofs; held at zero they are what the coupling assumes).
                let nodes = mesh.nodes_of(active.target);
                if active.dof <= 6
                    && !nodes.is_empty()
                    && nodes
                        .iter()
                        .all(|n| system.partial_kinematic.iter().any(|c| c.ref_node == *n))
                {
                    if bc.kind == BoundaryKind::Displacement && (bc.fixed || bc.magnitude == 0.0) {
                        held_rotations.extend(nodes.iter().map(|&n| (n, active.dof)));
                    } else {
                        errors.push(not_supported(
                            "a rotation of a partial *KINEMATIC coupling's reference node other than held at zero",
                            bc.origin,
                        ));
                    }
                    continue;
                }
                if !analytical_reference && warned.insert(bc.origin) {
                    warnings.push(
                        Diagnostic::warning(
                            "tread::run::inactive_dof",
                            format!(
                                "degree of freedom {} is not active on solid-element nodes; it is ignored",
                                active.dof
                            ),
                        )
                        .with_label(bc.origin, "this boundary condition"),
                    );
                }
                continue;
            }
            let component = (active.dof - 1) as usize;
            if let Some(node) = mesh
                .nodes_of(active.target)
                .into_iter()
                .find(|&n| system.constraints.is_dependent(3 * n as usize + component))
            {
                errors.push(
                    Diagnostic::error(
                        "tread::run::prescribed_dependent_dof",
                        format!(
                            "node {} dof {} is both eliminated by a constraint (*EQUATION, *TIE, *EMBEDDED ELEMENT) and prescribed by a *BOUNDARY",
                            mesh.nodes.labels[node as usize],
                            active.dof
                        ),
                    )
                    .with_label(bc.origin, "this boundary condition")
                    .with_help("prescribe one of the equation's other dofs, or reorder the equation so that a free dof comes first"),
                );
                continue;
            }
            let carried = active.defined_in != Some(step);
            for node in mesh.nodes_of(active.target) {
                let dof = 3 * node as usize + component;
                let start = u_start[node as usize][component];
                let variation = boundary_variation(system, bc, start, carried, default);
                match prescribed.iter_mut().find(|p| p.dof == dof) {
                    Some(p) => {
                        p.variation = variation;
                        p.origin = bc.origin;
                        p.kind = bc.kind;
                    }
                    None => prescribed.push(PrescribedDof {
                        dof,
                        kind: bc.kind,
                        variation,
                        origin: bc.origin,
                        rigid: None,
                    }),
                }
            }
        }
        for coupling in &system.partial_kinematic {
            if (4..=6).any(|d| !held_rotations.contains(&(coupling.ref_node, d))) {
                errors.push(
                    not_supported(
                        "a *KINEMATIC coupling of some translations whose reference node's rotations are free (the coupled components would turn with them)",
                        coupling.origin,
                    )
                    .with_help(format!(
                        "hold the reference node's rotations in this step (*BOUNDARY: {}, 4, 6), or couple all translations (data line `1, 3`)",
                        mesh.nodes.labels[coupling.ref_node as usize]
                    )),
                );
            }
        }
        // Rigid bodies: all six dofs given (prescribed motion), none (free, explicit) or some
        // (mixed: the free ones follow the body's equations of motion, explicit).
        let mut rigid_motions = Vec::new();
        let mut free_bodies = Vec::new();
        let mut partial_bodies = Vec::new();
        let explicit = matches!(
            this.procedure.as_ref(),
            Some(crate::model::step::Procedure::ExplicitDynamic(_))
        );
        for (b, drives) in rigid_drives.iter().enumerate() {
            let body = &system.rigid.bodies[b];
            let given = drives.iter().filter(|d| d.is_some()).count();
            if given == 0 && explicit {
                free_bodies.push(b);
                continue;
            }
            let mut dofs: [Option<super::rigid_body::DofDrive<'m>>; 6] = [None; 6];
            let mut origin = body.origin;
            let mut refused = false;
            for (k, drive) in drives.iter().enumerate() {
                let Some((bc, carried)) = *drive else {
                    continue;
                };
                origin = bc.origin;
                let start = if k < 3 {
                    u_start[body.ref_node as usize][k]
                } else {
                    system.rigid.results[b].rotation[k - 3]
                };
                let rate = bc.kind != BoundaryKind::Displacement;
                if bc.kind == BoundaryKind::Acceleration {
                    errors.push(not_supported(
                        "TYPE=ACCELERATION on a rigid-body reference node",
                        bc.origin,
                    ));
                    refused = true;
                    continue;
                }
                let variation = boundary_variation(system, bc, start, carried, default);
                dofs[k] = Some(if rate {
                    super::rigid_body::DofDrive::Rate {
                        rate: variation,
                        start,
                    }
                } else {
                    super::rigid_body::DofDrive::Value(variation)
                });
            }
            if refused {
                continue;
            }
            if given < 6 {
                partial_bodies.push(super::rigid_body::BodyDrives {
                    body: b,
                    dofs,
                    period,
                    step_start_total,
                });
                continue;
            }
            let Ok(dofs) = <[super::rigid_body::DofDrive<'m>; 6]>::try_from(
                dofs.into_iter().flatten().collect::<Vec<_>>(),
            ) else {
                continue;
            };
            let motion = rigid_motions.len();
            rigid_motions.push(super::rigid_body::BodyMotion::new(
                b,
                body.arms.clone(),
                dofs,
                period,
                step_start_total,
            ));
            let nodes = std::iter::once((body.ref_node, None)).chain(
                body.tied
                    .iter()
                    .enumerate()
                    .map(|(i, &n)| (n, Some(i as u32))),
            );
            for (node, tied) in nodes {
                for component in 0..3u8 {
                    prescribed.push(PrescribedDof {
                        dof: 3 * node as usize + component as usize,
                        kind: BoundaryKind::Displacement,
                        variation: Variation {
                            start: 0.0,
                            target: 0.0,
                            amplitude: None,
                            default,
                        },
                        origin,
                        rigid: Some(RigidDof {
                            motion,
                            tied,
                            component,
                        }),
                    });
                }
            }
        }

        // Value of a load at the end of the previous step (0 if it was not active).
        let previous_loads = if step == 0 {
            Vec::new()
        } else {
            history.effective_loads(step - 1)
        };
        let previous = |load: &Load| -> f64 {
            previous_loads
                .iter()
                .find(|a| a.load.identity() == load.identity())
                .map_or(0.0, |a| {
                    let magnitude = match a.load {
                        Load::Concentrated(l) => l.magnitude,
                        Load::Distributed(l) => l.magnitude,
                        Load::Surface(l) => l.magnitude,
                    };
                    match amplitude(system, a.load.amplitude()) {
                        Some(amp) => {
                            let prev_period = history.steps[step - 1]
                                .procedure
                                .as_ref()
                                .map_or(1.0, |p| p.time_period());
                            Variation {
                                start: 0.0,
                                target: magnitude,
                                amplitude: Some(amp),
                                default,
                            }
                            .at(
                                prev_period,
                                prev_period,
                                step_start_total - prev_period,
                            )
                        }
                        None => magnitude,
                    }
                })
        };

        let instance_of = &system.instance_of;
        let mut nodal = Vec::new();
        let mut moments = Vec::new();
        let mut pressures = Vec::new();
        let mut bodies = Vec::new();
        let mut followers = Vec::new();
        for active in history.effective_loads(step) {
            let load = active.load;
            let carried = active.defined_in != step;
            let start = previous(load);
            let variation = |target: f64| Variation {
                start,
                target,
                amplitude: amplitude(system, load.amplitude()),
                default: if carried && load.amplitude().is_none() {
                    StepAmplitude::Step
                } else {
                    default
                },
            };
            match load {
                Load::Concentrated(c) if c.follower => {
                    for node in mesh.nodes_of(c.target) {
                        let body = system.rigid.by_ref_node(node);
                        let rotation = body.and_then(|b| {
                            if let Some(m) = rigid_motions
                                .iter()
                                .position(|m: &super::rigid_body::BodyMotion<'_>| m.body == b)
                            {
                                return Some(RotationSource::Motion(m));
                            }
                            partial_bodies
                                .iter()
                                .position(|p: &super::rigid_body::BodyDrives<'_>| {
                                    p.body == b && (3..6).all(|k| !p.is_free(k))
                                })
                                .map(RotationSource::Partial)
                        });
                        let Some(rotation) = rotation.filter(|_| c.dof <= 3) else {
                            errors.push(not_supported(
                                "*CLOAD, FOLLOWER other than a force (dofs 1-3) on a rigid-body reference node whose rotations (dofs 4-6) the step prescribes",
                                c.origin,
                            ));
                            break;
                        };
                        followers.push(FollowerForce {
                            ref_node: node,
                            component: (c.dof - 1) as usize,
                            rotation,
                            variation: variation(c.magnitude),
                        });
                    }
                }
                Load::Concentrated(c) => {
                    if c.dof > 3 {
                        let nodes = mesh.nodes_of(c.target);
                        // Moments on a distributing coupling's reference node: the forces
                        // Σ_k M_k ∂θ_k/∂u on its coupling nodes (analysis::coupling).
                        let couplings: Vec<_> = nodes
                            .iter()
                            .filter_map(|&n| system.distributing.iter().find(|d| d.ref_node == n))
                            .collect();
                        if c.dof <= 6 && !couplings.is_empty() {
                            if couplings.len() != nodes.len() {
                                errors.push(not_supported(
                                    "*CLOAD on rotational degrees of freedom of nodes that are no rigid-body or distributing-coupling reference node (solid-element nodes have none)",
                                    c.origin,
                                ));
                                continue;
                            }
                            for coupling in couplings {
                                let Some(rotation) = &coupling.rotation else {
                                    errors.push(
                                        Diagnostic::error(
                                            "tread::run::moment_on_released_rotation",
                                            "a moment on the reference node of a *DISTRIBUTING coupling whose rotations are released",
                                        )
                                        .with_label(c.origin, "this moment")
                                        .with_label(coupling.origin, "rotations released by its data line")
                                        .with_help("couple the rotations too (a *DISTRIBUTING data line `1, 6`, or none)"),
                                    );
                                    continue;
                                };
                                for &(dof, coefficient) in &rotation[(c.dof - 4) as usize] {
                                    nodal.push(NodalLoad {
                                        dof: dof as usize,
                                        variation: variation(c.magnitude * coefficient),
                                    });
                                }
                            }
                            continue;
                        }
                        // Moments on rigid-body reference nodes (analysis::rigid_body); solid
                        // nodes have no rotations.
                        let on_bodies: Vec<usize> = nodes
                            .iter()
                            .filter_map(|&n| system.rigid.by_ref_node(n))
                            .collect();
                        if c.dof > 6 || on_bodies.is_empty() || on_bodies.len() != nodes.len() {
                            errors.push(not_supported(
                                "*CLOAD on rotational degrees of freedom of nodes that are no rigid-body reference node (solid-element nodes have none)",
                                c.origin,
                            ));
                            continue;
                        }
                        for body in on_bodies {
                            moments.push(BodyMoment {
                                body,
                                component: (c.dof - 4) as usize,
                                variation: variation(c.magnitude),
                            });
                        }
                        continue;
                    }
                    for node in mesh.nodes_of(c.target) {
                        let dof = 3 * node as usize + (c.dof - 1) as usize;
                        // A rigid-body reference node carries its body's dofs even without
                        // an element of its own.
                        if !system.active[dof]
                            && system.rigid.by_ref_node(node).is_none()
                            && !system.constraints.is_dependent(dof)
                        {
                            errors.push(
                                Diagnostic::error(
                                    "tread::run::unconnected_node",
                                    format!(
                                        "node {} carries a load but no element connects it",
                                        mesh.nodes.labels[node as usize]
                                    ),
                                )
                                .with_label(c.origin, "this load"),
                            );
                            continue;
                        }
                        nodal.push(NodalLoad {
                            dof,
                            variation: variation(c.magnitude),
                        });
                    }
                }
                Load::Distributed(d) => match d.kind {
                    DistributedLoadKind::FacePressure(face) => {
                        let face = match face {
                            1 => FaceId::S1,
                            2 => FaceId::S2,
                            3 => FaceId::S3,
                            4 => FaceId::S4,
                            5 => FaceId::S5,
                            _ => FaceId::S6,
                        };
                        for e in mesh.elements_of(d.target) {
                            if let Some(instance) = instance_of[e as usize] {
                                pressures.push(PressureLoad {
                                    instance,
                                    face,
                                    variation: variation(d.magnitude),
                                });
                            }
                        }
                    }
                    DistributedLoadKind::Gravity | DistributedLoadKind::BodyForce(_) => {
                        let direction = match d.kind {
                            DistributedLoadKind::BodyForce(k) => {
                                let mut v = [0.0; 3];
                                v[(k as usize - 1).min(2)] = 1.0;
                                v
                            }
                            _ => {
                                let v = d.vector.unwrap_or([0.0, 0.0, -1.0]);
                                let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
                                if norm == 0.0 {
                                    errors.push(
                                        Diagnostic::error(
                                            "tread::run::bad_load",
                                            "GRAV needs a nonzero direction vector",
                                        )
                                        .with_label(d.origin, "this load"),
                                    );
                                    continue;
                                }
                                v.map(|c| c / norm)
                            }
                        };
                        let targets: std::collections::HashSet<u32> =
                            mesh.elements_of(d.target).into_iter().collect();
                        let gravity = matches!(d.kind, DistributedLoadKind::Gravity);
                        let missing_density = std::cell::Cell::new(false);
                        let mut volumes = vec![0.0; system.node_count];
                        system.node_volumes(
                            |inst| {
                                if !targets.contains(&inst.element) {
                                    return 0.0;
                                }
                                if gravity {
                                    match system.density(inst) {
                                        Some(rho) => rho,
                                        None => {
                                            missing_density.set(true);
                                            0.0
                                        }
                                    }
                                } else {
                                    1.0
                                }
                            },
                            &mut volumes,
                        );
                        if gravity {
                            // Point masses carry their weight too.
                            for m in &system.masses {
                                if targets.contains(&m.element) {
                                    volumes[m.node as usize] += m.mass;
                                }
                            }
                        }
                        if missing_density.get() {
                            warnings.push(
                                Diagnostic::warning(
                                    "tread::run::no_density",
                                    "GRAV on elements whose material has no *DENSITY: they carry no weight",
                                )
                                .with_label(d.origin, "this load"),
                            );
                        }
                        bodies.push(BodyLoad {
                            unit_force: volumes.iter().map(|v| direction.map(|c| c * v)).collect(),
                            variation: variation(d.magnitude),
                        });
                    }
                    DistributedLoadKind::Pressure => {
                        // P on membranes: the shells' convention, a positive pressure pushes
                        // along the element normal (Abaqus Analysis User's Guide,
                        // "Distributed loads": "for conventional shell elements, the force
                        // vector points along the element SPOS normal"), which is the face
                        // pressure on SNEG (docs/membrane.md).
                        let elements = mesh.elements_of(d.target);
                        if elements.iter().any(|&e| {
                            mesh.elements.types[e as usize].family()
                                != crate::model::element_type::Family::Membrane
                        }) {
                            errors.push(not_supported(
                                "*DLOAD, P on elements other than membranes (give the face: P1..P6 on solids)",
                                d.origin,
                            ));
                            continue;
                        }
                        for e in elements {
                            if let Some(instance) = instance_of[e as usize] {
                                pressures.push(PressureLoad {
                                    instance,
                                    face: FaceId::SNeg,
                                    variation: variation(d.magnitude),
                                });
                            }
                        }
                    }
                    DistributedLoadKind::Centrifugal => {
                        errors.push(not_supported(
                            &format!("*DLOAD, {} on solid elements", d.kind.abaqus_label()),
                            d.origin,
                        ));
                    }
                },
                Load::Surface(s) => {
                    let Some(surface) = model.surfaces.get(&s.surface) else {
                        continue;
                    };
                    match &surface.kind {
                        crate::model::surface::SurfaceKind::Element(faces) => {
                            for &(e, face) in faces {
                                if let Some(instance) = instance_of[e as usize] {
                                    pressures.push(PressureLoad {
                                        instance,
                                        face,
                                        variation: variation(s.magnitude),
                                    });
                                }
                            }
                        }
                        _ => errors.push(not_supported(
                            "*DSLOAD on a surface that is not element-based",
                            s.origin,
                        )),
                    }
                }
            }
        }
        if !errors.is_empty() {
            return Err(errors);
        }
        Ok(StepLoading {
            period,
            step_start_total,
            prescribed,
            nodal,
            pressures,
            bodies,
            cavity_pressures,
            rigid_motions,
            free_bodies,
            partial_bodies,
            moments,
            followers,
            surface_rotations,
        })
    }

    /// The rotation of a follower force's body at step time `t`.
    fn follower_rotation(&self, source: RotationSource, t: f64) -> super::rigid_body::Mat3 {
        match source {
            RotationSource::Motion(m) => self.rigid_motions[m].pose(t).rotation,
            RotationSource::Partial(p) => {
                let drives = &self.partial_bodies[p];
                let theta = [3, 4, 5].map(|k| drives.value(k, t).unwrap_or(0.0));
                super::rigid_body::rotation_matrix(theta)
            }
        }
    }

    /// The total rotation vectors of the turning analytical surfaces at step time `t_end`,
    /// from their vectors `start(node)` at `t_end − dt`: a prescribed component is its value
    /// at `t_end`, a prescribed rate (`TYPE=VELOCITY`) is integrated at mid-increment, exact
    /// for a constant spin about a fixed axis.
    pub fn surface_rotations_at(
        &self,
        start: impl Fn(u32) -> [f64; 3],
        t_end: f64,
        dt: f64,
    ) -> Vec<(u32, [f64; 3])> {
        let mut out: Vec<(u32, [f64; 3])> = Vec::new();
        for r in &self.surface_rotations {
            let index = match out.iter().position(|(n, _)| *n == r.node) {
                Some(i) => i,
                None => {
                    out.push((r.node, start(r.node)));
                    out.len() - 1
                }
            };
            let theta = &mut out[index].1[r.component];
            *theta = match r.kind {
                BoundaryKind::Velocity => {
                    *theta + dt * self.surface_rotation_value(r, t_end - 0.5 * dt)
                }
                _ => self.surface_rotation_value(r, t_end),
            };
        }
        out
    }

    /// VR of the turning analytical surfaces at step time `t`: a prescribed rate
    /// (`TYPE=VELOCITY`) as given, a prescribed rotation's derivative (central differences,
    /// as [`super::rigid_body::DofDrive::rate`]); components not prescribed are zero.
    pub fn surface_rotation_rates_at(&self, t: f64) -> Vec<(u32, [f64; 3])> {
        let mut out: Vec<(u32, [f64; 3])> = Vec::new();
        for r in &self.surface_rotations {
            let index = match out.iter().position(|(n, _)| *n == r.node) {
                Some(i) => i,
                None => {
                    out.push((r.node, [0.0; 3]));
                    out.len() - 1
                }
            };
            out[index].1[r.component] = match r.kind {
                BoundaryKind::Velocity => self.surface_rotation_value(r, t),
                _ => {
                    let h = 1e-6 * self.period.max(1e-12);
                    let (before, after) = ((t - h).max(0.0), (t + h).min(self.period));
                    (self.surface_rotation_value(r, after) - self.surface_rotation_value(r, before))
                        / (after - before)
                }
            };
        }
        out
    }

    /// The prescribed quantity (rotation-vector component, or its rate) of an analytical
    /// surface's rotation at `step_time`.
    pub fn surface_rotation_value(&self, r: &SurfaceRotation<'_>, step_time: f64) -> f64 {
        r.variation
            .at(step_time, self.period, self.step_start_total)
    }

    /// Whether each fluid cavity has its pressure prescribed in this step.
    pub fn cavity_prescribed(&self) -> Vec<bool> {
        self.cavity_pressures.iter().map(Option::is_some).collect()
    }

    /// The prescribed pressure of each fluid cavity at `step_time` (None: closed).
    pub fn cavity_pressures(&self, step_time: f64) -> Vec<Option<f64>> {
        self.cavity_pressures
            .iter()
            .map(|v| v.map(|v| v.at(step_time, self.period, self.step_start_total)))
            .collect()
    }

    /// Prescribed displacement of each dof with a displacement condition at `step_time`
    /// (dofs with a prescribed velocity or acceleration are in [`Self::prescribed_rates`]).
    pub fn prescribed_values(&self, step_time: f64) -> impl Iterator<Item = (usize, f64)> + '_ {
        self.prescribed
            .iter()
            .filter(|p| p.kind == BoundaryKind::Displacement)
            .map(move |p| (p.dof, self.value(p, step_time)))
    }

    /// Prescribed velocity or acceleration of each dof with such a condition at `step_time`.
    pub fn prescribed_rates(
        &self,
        step_time: f64,
    ) -> impl Iterator<Item = (usize, BoundaryKind, f64)> + '_ {
        self.prescribed
            .iter()
            .filter(|p| p.kind != BoundaryKind::Displacement)
            .map(move |p| (p.dof, p.kind, self.value(p, step_time)))
    }

    /// The prescribed quantity (displacement, velocity or acceleration) of `p` at `step_time`.
    pub fn value(&self, p: &PrescribedDof<'_>, step_time: f64) -> f64 {
        if let Some(r) = p.rigid {
            return self.rigid_motions[r.motion].displacement(
                r.tied,
                r.component as usize,
                step_time,
            );
        }
        p.variation
            .at(step_time, self.period, self.step_start_total)
    }

    /// The velocity each dof starts the step with: prescribed velocities, and the rigid
    /// velocity v_ref + ω × (x_i − x_ref) of the nodes of prescribed rigid bodies.
    pub fn start_velocities(&self) -> Vec<(usize, f64)> {
        let mut out: Vec<(usize, f64)> = self
            .prescribed_rates(0.0)
            .filter(|p| p.1 == BoundaryKind::Velocity)
            .map(|p| (p.0, p.2))
            .collect();
        for p in &self.prescribed {
            let Some(r) = p.rigid else { continue };
            let motion = &self.rigid_motions[r.motion];
            let k = r.component as usize;
            let mut v = motion.dof_rate(k, 0.0);
            if let Some(i) = r.tied {
                let pose = motion.pose(0.0);
                let arm = super::rigid_body::mat_vec(&pose.rotation, motion.arms[i as usize]);
                let omega = [3, 4, 5].map(|j| motion.dof_rate(j, 0.0));
                v += super::rigid_body::cross(omega, arm)[k];
            }
            out.push((p.dof, v));
        }
        out
    }

    /// The acceleration of the nodes of prescribed rigid bodies at the start of the step,
    /// a_i = a_ref + α × r_i + ω × (ω × r_i) with r_i = R (X_i − X_ref) (rates of the
    /// reference dofs differentiated by central differences).
    pub fn rigid_start_accelerations(&self) -> Vec<(usize, f64)> {
        let mut out = Vec::new();
        for p in &self.prescribed {
            let Some(r) = p.rigid else { continue };
            let motion = &self.rigid_motions[r.motion];
            let h = 1e-6 * self.period.max(1e-12);
            let rate_derivative = |k: usize| (motion.dof_rate(k, h) - motion.dof_rate(k, 0.0)) / h;
            let k = r.component as usize;
            let mut a = rate_derivative(k);
            if let Some(i) = r.tied {
                let pose = motion.pose(0.0);
                let arm = super::rigid_body::mat_vec(&pose.rotation, motion.arms[i as usize]);
                let omega = [3, 4, 5].map(|j| motion.dof_rate(j, 0.0));
                let alpha = [3, 4, 5].map(rate_derivative);
                let centripetal =
                    super::rigid_body::cross(omega, super::rigid_body::cross(omega, arm));
                a += super::rigid_body::cross(alpha, arm)[k] + centripetal[k];
            }
            out.push((p.dof, a));
        }
        out
    }

    /// Record the rigid bodies at step time `step_time`: rotation (UR), angular velocity
    /// (VR), and the tied nodes' reactions moved to the reference node (RF, RM).
    pub fn record_rigid_bodies(
        &self,
        system: &mut System<'_>,
        step_time: f64,
        u: &[[f64; 3]],
        reactions: &mut [f64],
    ) {
        if system.rigid.is_empty() {
            return;
        }
        for motion in &self.rigid_motions {
            let r = &mut system.rigid.results[motion.body];
            r.rotation = motion.pose(step_time).rotation_vector;
            r.angular_velocity = [3, 4, 5].map(|k| motion.dof_rate(k, step_time));
        }
        let model = system.model;
        system.rigid.gather_reactions(model, u, reactions);
        // RM is the moment the constraints add to the applied ones (*CLOAD, dofs 4-6).
        for (b, results) in system.rigid.results.iter_mut().enumerate() {
            let applied = self.applied_moment(b, step_time);
            for (m, a) in results.moment.iter_mut().zip(applied) {
                *m -= a;
            }
        }
    }

    /// External nodal forces (CLOAD, body forces) at `step_time` into `out` (length
    /// 3·nodes, overwritten). Concentrated forces alone go to `concentrated` if given.
    pub fn external_force(
        &self,
        step_time: f64,
        out: &mut [f64],
        concentrated: Option<&mut [f64]>,
    ) {
        out.fill(0.0);
        let (p, t0) = (self.period, self.step_start_total);
        for load in &self.nodal {
            out[load.dof] += load.variation.at(step_time, p, t0);
        }
        for f in &self.followers {
            let magnitude = f.variation.at(step_time, p, t0);
            let r = self.follower_rotation(f.rotation, step_time);
            for i in 0..3 {
                out[3 * f.ref_node as usize + i] += r[i][f.component] * magnitude;
            }
        }
        if let Some(c) = concentrated {
            c.copy_from_slice(out);
        }
        for body in &self.bodies {
            let m = body.variation.at(step_time, p, t0);
            if m != 0.0 {
                for (node, f) in body.unit_force.iter().enumerate() {
                    for i in 0..3 {
                        out[3 * node + i] += m * f[i];
                    }
                }
            }
        }
    }

    /// The moment `*CLOAD` applies on dofs 4-6 of the reference node of `body` at
    /// `step_time` (global axes).
    pub fn applied_moment(&self, body: usize, step_time: f64) -> [f64; 3] {
        let mut m = [0.0; 3];
        for l in self.moments.iter().filter(|l| l.body == body) {
            m[l.component] += l
                .variation
                .at(step_time, self.period, self.step_start_total);
        }
        m
    }

    /// Follower pressures at `step_time`.
    pub fn pressures(&self, step_time: f64) -> Vec<FacePressure> {
        self.pressures
            .iter()
            .map(|l| FacePressure {
                instance: l.instance,
                face: l.face,
                pressure: l
                    .variation
                    .at(step_time, self.period, self.step_start_total),
            })
            .collect()
    }
}

fn kind_name(kind: BoundaryKind) -> &'static str {
    match kind {
        BoundaryKind::Displacement => "displacement",
        BoundaryKind::Velocity => "TYPE=VELOCITY",
        BoundaryKind::Acceleration => "TYPE=ACCELERATION",
    }
}

/// True for a `*STATIC` step (no inertia).
fn step_is_static(step: &crate::model::step::Step) -> bool {
    matches!(
        step.procedure.as_ref(),
        Some(crate::model::step::Procedure::Static(_))
    )
}

fn not_supported(what: &str, origin: Span) -> Diagnostic {
    Diagnostic::error(
        "tread::run::not_supported",
        format!("not supported yet: {what}"),
    )
    .with_label(origin, "here")
}

//! Rigid bodies on a reference node (`*RIGID BODY, REF NODE=, TIE NSET= | PIN NSET=`, Abaqus
//! Analysis User's Guide, "Rigid body definition"): the tied nodes follow the rigid motion of
//! the reference node,
//!
//! ```text
//! x_i(t) = x_ref(t) + R(t) (X_i − X_ref),      u_i = u_ref + (R − I)(X_i − X_ref)
//! R = exp(θ̂) = I + sin|θ|/|θ| θ̂ + (1 − cos|θ|)/|θ|² θ̂²        (Rodrigues)
//! ```
//!
//! θ is the total rotation vector of the reference node: the rotation dofs 4-6 of the
//! reference node report it as UR1-3 (Abaqus's convention). Solid nodes carry no rotations,
//! so TIE NSET and PIN NSET constrain them alike.
//!
//! Where the motion comes from (docs/rigid_body.md):
//! - *Prescribed* bodies (all six dofs of the reference node given by `*BOUNDARY`, any
//!   procedure): every tied node becomes a prescribed dof whose value is the rigid motion at
//!   the time asked for ([`BodyMotion::pose`]), so a constant `TYPE=VELOCITY` on dof 6 spins
//!   the body exactly (positions on the circle, no drift). A rotation velocity is integrated
//!   component-wise into the rotation vector, which is the angular velocity when the axis is
//!   fixed.
//! - *Free* bodies (no dof of the reference node given, `*DYNAMIC, EXPLICIT` only): the
//!   Newton-Euler equations of the body with its mass m and inertia J about its centre of
//!   mass, from the tied nodes' lumped masses and the reference node's `*MASS` and
//!   `*ROTARY INERTIA` ([`FreeBody`]).
//!
//! Reaction force and moment at the reference node: the constraint forces r_i of the tied
//! nodes (internal + inertia − applied) are moved to it, RF = Σ r_i, RM = Σ (x_i − x_ref) × r_i.

use crate::deck::source::Span;
use crate::diag::Diagnostic;
use crate::model::section::SectionKind;
use crate::model::Model;

/// 3 × 3 matrices, row-major.
pub type Mat3 = [[f64; 3]; 3];

const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// The skew matrix θ̂ with θ̂ v = θ × v.
pub fn skew(t: [f64; 3]) -> Mat3 {
    [[0.0, -t[2], t[1]], [t[2], 0.0, -t[0]], [-t[1], t[0], 0.0]]
}

pub fn mat_vec(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

pub fn transpose_vec(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| m[0][i] * v[0] + m[1][i] * v[1] + m[2][i] * v[2])
}

pub fn mat_mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Rodrigues' formula: the rotation exp(θ̂) of the rotation vector θ (series near 0).
pub fn rotation_matrix(theta: [f64; 3]) -> Mat3 {
    let a2 = dot(theta, theta);
    let a = a2.sqrt();
    let (s, c) = if a < 1e-4 {
        // sin a / a and (1 − cos a)/a² to O(a⁶).
        (
            1.0 - a2 / 6.0 + a2 * a2 / 120.0,
            0.5 - a2 / 24.0 + a2 * a2 / 720.0,
        )
    } else {
        (a.sin() / a, (1.0 - a.cos()) / a2)
    };
    let w = skew(theta);
    let w2 = mat_mul(&w, &w);
    let mut r = IDENTITY;
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] += s * w[i][j] + c * w2[i][j];
        }
    }
    r
}

/// The rotation vector of a rotation matrix (the inverse of [`rotation_matrix`], angle in
/// [0, π]); from the skew part, with the symmetric part near π.
pub fn rotation_vector(r: &Mat3) -> [f64; 3] {
    let trace = r[0][0] + r[1][1] + r[2][2];
    let cos = ((trace - 1.0) / 2.0).clamp(-1.0, 1.0);
    let angle = cos.acos();
    let axial = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]];
    if angle < 1e-6 {
        return axial.map(|a| 0.5 * a);
    }
    if angle < std::f64::consts::PI - 1e-6 {
        let f = angle / (2.0 * angle.sin());
        return axial.map(|a| f * a);
    }
    // Near π: R ≈ 2 n nᵀ − I; the column of the largest diagonal term.
    let k = (0..3)
        .max_by(|&a, &b| r[a][a].total_cmp(&r[b][b]))
        .unwrap_or(0);
    let mut n = [0, 1, 2].map(|i| 0.5 * (r[i][k] + r[k][i]));
    n[k] = ((r[k][k] + 1.0) / 2.0).max(0.0).sqrt();
    let norm = dot(n, n).sqrt();
    let sign = if dot(n, axial) < 0.0 { -1.0 } else { 1.0 };
    n.map(|x| sign * angle * x / norm)
}

/// The Cayley transform cay(ŵ) = (I − ŵ/2)⁻¹ (I + ŵ/2), a rotation (by 2 atan(|w|/2) about w).
pub fn cayley(w: [f64; 3]) -> Mat3 {
    // Closed form: I + 4/(4 + |w|²) (ŵ + ŵ²/2).
    let f = 4.0 / (4.0 + dot(w, w));
    let s = skew(w);
    let s2 = mat_mul(&s, &s);
    let mut r = IDENTITY;
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] += f * (s[i][j] + 0.5 * s2[i][j]);
        }
    }
    r
}

fn invert(m: &Mat3) -> Option<Mat3> {
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    if det.abs() < 1e-300 || !det.is_finite() {
        return None;
    }
    // Adjugate over det: inv_ij = cofactor_ji / det (cyclic indices carry the signs).
    Some(std::array::from_fn(|i| {
        std::array::from_fn(|j| {
            let (a, b) = ((j + 1) % 3, (j + 2) % 3);
            let (c, d) = ((i + 1) % 3, (i + 2) % 3);
            (m[a][c] * m[b][d] - m[a][d] * m[b][c]) / det
        })
    }))
}

/// The nodes of a `*RIGID BODY, ELSET=` (a discrete rigid body: Abaqus makes every node of
/// the element set follow the reference node, "Defining rigid bodies"), each once, or None
/// for a body without ELSET. Its elements must be rigid elements (R3D3, R3D4: no stiffness,
/// no mass; the mass of the body is a `*MASS` on the reference node); deformable elements
/// made rigid are refused.
pub fn discrete_rigid_nodes(
    model: &Model,
    body: &crate::model::constraint::RigidBody,
) -> Option<Result<Vec<u32>, Diagnostic>> {
    let set = body.elset?;
    let mesh = &model.mesh;
    let mut nodes = Vec::new();
    let mut seen = std::collections::HashSet::new();
    for &e in &mesh.elsets.sets[set].members {
        let ty = mesh.elements.types[e as usize];
        if ty.family() != crate::model::element_type::Family::Rigid {
            return Some(Err(Diagnostic::error(
                "tread::run::not_supported",
                format!(
                    "not supported yet: *RIGID BODY, ELSET with a deformable element (element {} is a {}): only rigid elements R3D3 and R3D4 can form a discrete rigid body",
                    mesh.elements.labels[e as usize],
                    ty.name()
                ),
            )
            .with_label(body.origin, "this rigid body")
            .with_label(mesh.elements.origin[e as usize], "deformable element")
            .with_help("mesh the rigid part with R3D3 / R3D4 elements, or tie its nodes with TIE NSET=")));
        }
        for &n in mesh.elements.nodes(e) {
            if seen.insert(n) {
                nodes.push(n);
            }
        }
    }
    Some(Ok(nodes))
}

/// The rigid elements of every `*RIGID BODY, ELSET=` (no stiffness, no mass: their nodes
/// follow the body).
pub fn discrete_rigid_elements(model: &Model) -> std::collections::HashSet<u32> {
    model
        .constraints
        .rigid_bodies
        .iter()
        .filter_map(|b| b.elset)
        .flat_map(|s| model.mesh.elsets.sets[s].members.iter().copied())
        .collect()
}

/// One rigid body of the system.
#[derive(Clone, Debug)]
pub struct RigidBody {
    pub ref_node: u32,
    /// The tied nodes (TIE NSET ∪ PIN NSET), each once.
    pub tied: Vec<u32>,
    /// X_i − X_ref of each tied node.
    pub arms: Vec<[f64; 3]>,
    /// `*ROTARY INERTIA` on the reference node (global axes, about the reference node).
    pub rotary_inertia: Mat3,
    /// The `*RIGID BODY` line.
    pub origin: Span,
}

/// Rotational results of a body at the last recorded increment (history output).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RigidResults {
    /// UR: total rotation vector.
    pub rotation: [f64; 3],
    /// VR: angular velocity.
    pub angular_velocity: [f64; 3],
    /// RM: reaction moment about the reference node.
    pub moment: [f64; 3],
    /// J_r α + ω × J_r ω of the reference node's rotary inertia at the recorded time (mixed
    /// bodies, `analysis::rigid_mixed`): part of RM that no nodal reaction carries.
    pub rotary_moment: [f64; 3],
    /// Angular acceleration (implicit free rotations with rotary inertia: Newmark on θ).
    pub angular_acceleration: [f64; 3],
}

/// The rigid bodies of a model.
#[derive(Clone, Debug, Default)]
pub struct RigidBodies {
    pub bodies: Vec<RigidBody>,
    /// Per body: results of the last recorded increment (the rotation at the end of a step
    /// starts the next one).
    pub results: Vec<RigidResults>,
    /// Per body: the motion of a free body (explicit steps), carried across steps.
    pub free: Vec<Option<FreeBody>>,
    /// Body of each tied node (node → body), for the loading checks.
    tied_body: std::collections::HashMap<u32, usize>,
}

impl RigidBodies {
    /// The `*RIGID BODY, TIE NSET / PIN NSET` definitions of `model` (analytical surfaces and
    /// discrete rigid elements are `crate::contact`'s).
    pub fn build(model: &Model) -> Result<RigidBodies, Vec<Diagnostic>> {
        let mesh = &model.mesh;
        let mut errors = Vec::new();
        let mut out = RigidBodies::default();
        let mut ref_body = std::collections::HashMap::new();
        // (reference node, tied nodes, defining line) of every body, checked alike below.
        let mut definitions: Vec<(u32, Vec<u32>, Span)> = Vec::new();
        for body in &model.constraints.rigid_bodies {
            let discrete = discrete_rigid_nodes(model, body);
            if body.tie_nset.is_none() && body.pin_nset.is_none() && discrete.is_none() {
                continue;
            }
            let Some(ref_node) = body.ref_node else {
                errors.push(
                    Diagnostic::error(
                        "tread::run::rigid_body_without_ref_node",
                        "this *RIGID BODY has no reference node",
                    )
                    .with_label(body.origin, "REF NODE= missing or not found")
                    .with_help("REF NODE=label of the node whose six dofs carry the body"),
                );
                continue;
            };
            let discrete = match discrete {
                Some(Ok(nodes)) => Some(nodes),
                Some(Err(d)) => {
                    errors.push(d);
                    continue;
                }
                None => None,
            };
            if (discrete.is_some() && (body.tie_nset.is_some() || body.pin_nset.is_some()))
                || body.analytical_surface.is_some()
            {
                errors.push(
                    Diagnostic::error(
                        "tread::run::not_supported",
                        "not supported yet: TIE NSET / PIN NSET together with ELSET or ANALYTICAL SURFACE on one *RIGID BODY",
                    )
                    .with_label(body.origin, "this rigid body")
                    .with_help("define the analytical surface on a *RIGID BODY of its own"),
                );
                continue;
            }
            if body.rot_node.is_some()
                || body.position != crate::model::constraint::RefNodePosition::Input
            {
                errors.push(
                    Diagnostic::error(
                        "tread::run::not_supported",
                        "not supported yet: ROT NODE= or POSITION=CENTER OF MASS on a *RIGID BODY with TIE NSET / PIN NSET",
                    )
                    .with_label(body.origin, "this rigid body")
                    .with_help("the reference node carries the rotations (dofs 4-6) itself; leave ROT NODE and POSITION out"),
                );
                continue;
            }
            let mut tied = discrete.unwrap_or_default();
            for set in [body.tie_nset, body.pin_nset].into_iter().flatten() {
                for &n in &mesh.nsets.sets[set].members {
                    if !tied.contains(&n) {
                        tied.push(n);
                    }
                }
            }
            definitions.push((ref_node, tied, body.origin));
        }
        // *COUPLING, *KINEMATIC on all translations: the same tie (analysis::coupling).
        match super::coupling::kinematic_couplings(model) {
            Ok(list) => {
                definitions.extend(list.into_iter().map(|c| (c.ref_node, c.nodes, c.origin)))
            }
            Err(d) => errors.extend(d),
        }
        for (ref_node, tied, origin) in definitions {
            let b = out.bodies.len();
            if let Some(&other) = ref_body.get(&ref_node) {
                let other: &RigidBody = &out.bodies[other];
                errors.push(
                    Diagnostic::error(
                        "tread::run::rigid_body_ref_node_twice",
                        format!(
                            "node {} is the reference node of two rigid bodies",
                            mesh.nodes.labels[ref_node as usize]
                        ),
                    )
                    .with_label(origin, "second rigid body")
                    .with_label(other.origin, "first rigid body")
                    .with_help("give each *RIGID BODY its own REF NODE, or merge the node sets"),
                );
                continue;
            }
            let mut ok = true;
            for &n in &tied {
                let label = mesh.nodes.labels[n as usize];
                if n == ref_node {
                    errors.push(
                        Diagnostic::error(
                            "tread::run::rigid_body_ref_node_tied",
                            format!("the reference node {label} is among the nodes it ties (TIE / PIN NSET, or the coupling surface)"),
                        )
                        .with_label(origin, "this rigid body")
                        .with_help("use a separate node (off the mesh) as REF NODE"),
                    );
                    ok = false;
                } else if let Some(&other) = out.tied_body.get(&n) {
                    errors.push(
                        Diagnostic::error(
                            "tread::run::node_in_two_rigid_bodies",
                            format!("node {label} is tied to two rigid bodies"),
                        )
                        .with_label(origin, "second rigid body")
                        .with_label(out.bodies[other].origin, "first rigid body")
                        .with_help("a node can follow one rigid body only: remove it from one of the node sets"),
                    );
                    ok = false;
                } else if ref_body.contains_key(&n) {
                    errors.push(
                        Diagnostic::error(
                            "tread::run::node_in_two_rigid_bodies",
                            format!(
                                "node {label} is tied to a rigid body and the reference node of another"
                            ),
                        )
                        .with_label(origin, "this rigid body")
                        .with_help("rigid bodies cannot be chained: tie the nodes to one body"),
                    );
                    ok = false;
                }
            }
            if !ok {
                continue;
            }
            let xr = mesh.nodes.coords[ref_node as usize];
            let arms = tied
                .iter()
                .map(|&n| {
                    let x = mesh.nodes.coords[n as usize];
                    [x[0] - xr[0], x[1] - xr[1], x[2] - xr[2]]
                })
                .collect();
            for &n in &tied {
                out.tied_body.insert(n, b);
            }
            ref_body.insert(ref_node, b);
            out.bodies.push(RigidBody {
                ref_node,
                tied,
                arms,
                rotary_inertia: [[0.0; 3]; 3],
                origin,
            });
        }
        // *ROTARY INERTIA (ROTARYI elements) on reference nodes.
        for e in 0..mesh.elements.len() {
            if mesh.elements.types[e] != crate::model::element_type::ElementType::ROTARYI {
                continue;
            }
            let node = mesh.elements.nodes(e as u32)[0];
            let origin = mesh.elements.origin[e];
            if out.tied_body.contains_key(&node) {
                errors.push(
                    Diagnostic::error(
                        "tread::run::not_supported",
                        format!(
                            "not supported yet: a *ROTARY INERTIA on node {}, which is tied to a rigid body",
                            mesh.nodes.labels[node as usize]
                        ),
                    )
                    .with_label(origin, "this ROTARYI element")
                    .with_help("put the rotary inertia on the body's reference node"),
                );
                continue;
            }
            // A node with rotary inertia and no *RIGID BODY is a body of its own (six dofs,
            // nothing tied).
            let b = *ref_body.entry(node).or_insert_with(|| {
                out.bodies.push(RigidBody {
                    ref_node: node,
                    tied: Vec::new(),
                    arms: Vec::new(),
                    rotary_inertia: [[0.0; 3]; 3],
                    origin,
                });
                out.bodies.len() - 1
            });
            let Some(section) = model.sections.section_of(e as u32) else {
                continue;
            };
            if let SectionKind::RotaryInertia {
                inertia,
                orientation,
            } = &section.kind
            {
                if orientation.is_some() {
                    errors.push(
                        Diagnostic::error(
                            "tread::run::not_supported",
                            "not supported yet: *ROTARY INERTIA with ORIENTATION= (give the components in global axes)",
                        )
                        .with_label(section.origin, "this rotary inertia"),
                    );
                    continue;
                }
                let i = inertia.each_ref().map(|c| c.value);
                let m = &mut out.bodies[b].rotary_inertia;
                m[0][0] += i[0];
                m[1][1] += i[1];
                m[2][2] += i[2];
                m[0][1] += i[3];
                m[1][0] += i[3];
                m[0][2] += i[4];
                m[2][0] += i[4];
                m[1][2] += i[5];
                m[2][1] += i[5];
            }
        }
        out.results = vec![RigidResults::default(); out.bodies.len()];
        out.free = vec![None; out.bodies.len()];
        if errors.is_empty() {
            Ok(out)
        } else {
            Err(errors)
        }
    }

    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }

    /// The body whose reference node is `node`.
    pub fn by_ref_node(&self, node: u32) -> Option<usize> {
        self.bodies.iter().position(|b| b.ref_node == node)
    }

    /// The body `node` is tied to.
    pub fn body_of_tied(&self, node: u32) -> Option<usize> {
        self.tied_body.get(&node).copied()
    }

    /// True for a ROTARYI element on a reference node (its inertia is the body's).
    pub fn owns_rotary_element(&self, model: &Model, e: u32) -> bool {
        model.mesh.elements.types[e as usize] == crate::model::element_type::ElementType::ROTARYI
            && self.by_ref_node(model.mesh.elements.nodes(e)[0]).is_some()
    }

    /// Move the constraint forces of the tied nodes to the reference nodes (RF) and compute
    /// the reaction moments RM = Σ (x_i − x_ref) × r_i about the current reference position;
    /// `reactions` is per dof (3 per node), `u` the displacements.
    pub fn gather_reactions(&mut self, model: &Model, u: &[[f64; 3]], reactions: &mut [f64]) {
        let x = |n: u32| {
            let (x0, un) = (model.mesh.nodes.coords[n as usize], u[n as usize]);
            [x0[0] + un[0], x0[1] + un[1], x0[2] + un[2]]
        };
        for (body, results) in self.bodies.iter().zip(&mut self.results) {
            let xr = x(body.ref_node);
            let mut moment = [0.0; 3];
            let r0 = 3 * body.ref_node as usize;
            for &n in &body.tied {
                let k = 3 * n as usize;
                let f = [reactions[k], reactions[k + 1], reactions[k + 2]];
                let xi = x(n);
                let m = cross([xi[0] - xr[0], xi[1] - xr[1], xi[2] - xr[2]], f);
                for i in 0..3 {
                    moment[i] += m[i];
                    reactions[r0 + i] += f[i];
                    reactions[k + i] = 0.0;
                }
            }
            results.moment = [0, 1, 2].map(|i| moment[i] + results.rotary_moment[i]);
        }
    }
}

/// How one dof (1-6) of a reference node is driven in a step.
#[derive(Clone, Copy, Debug)]
pub enum DofDrive<'a> {
    /// A displacement or rotation, as a function of the step time.
    Value(crate::analysis::loading::Variation<'a>),
    /// A velocity or angular velocity; the value is `start` + ∫₀ᵗ v.
    Rate {
        rate: crate::analysis::loading::Variation<'a>,
        start: f64,
    },
}

impl DofDrive<'_> {
    /// The value at step time `t` (step `period`, total time `t0` at its start): the
    /// prescribed value, or the start value plus the integral of the prescribed rate (exact
    /// for a rate without amplitude, which holds over the step; composite Simpson with
    /// [`RATE_SUBINTERVALS`] otherwise).
    pub fn value(&self, t: f64, period: f64, t0: f64) -> f64 {
        let p = period;
        match *self {
            DofDrive::Value(v) => v.at(t, p, t0),
            DofDrive::Rate { rate, start } => {
                if !rate.has_amplitude() || t == 0.0 {
                    return start + rate.at(t, p, t0) * t;
                }
                let n = RATE_SUBINTERVALS;
                let h = t / n as f64;
                let mut sum = rate.at(0.0, p, t0) + rate.at(t, p, t0);
                for i in 1..n {
                    let w = if i % 2 == 1 { 4.0 } else { 2.0 };
                    sum += w * rate.at(i as f64 * h, p, t0);
                }
                start + sum * h / 3.0
            }
        }
    }

    /// The rate at step time `t`: the prescribed rate, or the derivative of the prescribed
    /// value by central differences.
    pub fn rate(&self, t: f64, period: f64, t0: f64) -> f64 {
        let p = period;
        match *self {
            DofDrive::Rate { rate, .. } => rate.at(t, p, t0),
            DofDrive::Value(v) => {
                // Within the step: at its end an amplitude holds its last value, and a
                // difference across the end would halve the rate.
                let h = 1e-6 * p.max(1e-12);
                let (before, after) = ((t - h).max(0.0), (t + h).min(p));
                (v.at(after, p, t0) - v.at(before, p, t0)) / (after - before)
            }
        }
    }
}

/// The drives of a body with some dofs of its reference node free in a step (None: free);
/// the free dofs follow the body's equations of motion (`analysis::rigid_mixed`).
#[derive(Clone, Debug)]
pub struct BodyDrives<'a> {
    pub body: usize,
    pub dofs: [Option<DofDrive<'a>>; 6],
    pub period: f64,
    pub step_start_total: f64,
}

impl BodyDrives<'_> {
    /// True when dof `k` (0-5) is free.
    pub fn is_free(&self, k: usize) -> bool {
        self.dofs[k].is_none()
    }

    /// The prescribed value of dof `k` at step time `t` (None: free).
    pub fn value(&self, k: usize, t: f64) -> Option<f64> {
        self.dofs[k].map(|d| d.value(t, self.period, self.step_start_total))
    }

    /// The prescribed rate of dof `k` at step time `t` (None: free).
    pub fn rate(&self, k: usize, t: f64) -> Option<f64> {
        self.dofs[k].map(|d| d.rate(t, self.period, self.step_start_total))
    }
}

/// The prescribed motion of one body in one step: all six dofs of its reference node.
#[derive(Debug)]
pub struct BodyMotion<'a> {
    pub body: usize,
    /// X_i − X_ref of the body's tied nodes.
    pub arms: Vec<[f64; 3]>,
    pub dofs: [DofDrive<'a>; 6],
    /// Step period and total time at the start of the step (for the amplitudes).
    pub period: f64,
    pub step_start_total: f64,
    /// The last pose asked for (time, u_ref, θ, R): the tied nodes of one increment share it.
    cache: std::sync::Mutex<Option<(f64, Pose)>>,
}

impl Clone for BodyMotion<'_> {
    fn clone(&self) -> Self {
        BodyMotion::new(
            self.body,
            self.arms.clone(),
            self.dofs,
            self.period,
            self.step_start_total,
        )
    }
}

/// The rigid motion at one time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    pub translation: [f64; 3],
    pub rotation_vector: [f64; 3],
    pub rotation: Mat3,
}

/// Subintervals of the Simpson rule that integrates a velocity given by an amplitude.
const RATE_SUBINTERVALS: usize = 256;

impl<'a> BodyMotion<'a> {
    pub fn new(
        body: usize,
        arms: Vec<[f64; 3]>,
        dofs: [DofDrive<'a>; 6],
        period: f64,
        step_start_total: f64,
    ) -> Self {
        BodyMotion {
            body,
            arms,
            dofs,
            period,
            step_start_total,
            cache: std::sync::Mutex::new(None),
        }
    }

    /// The value of dof `k` (0-5) at step time `t` ([`DofDrive::value`]).
    pub fn dof_value(&self, k: usize, t: f64) -> f64 {
        self.dofs[k].value(t, self.period, self.step_start_total)
    }

    /// The rate of dof `k` at step time `t` (VR output, [`DofDrive::rate`]).
    pub fn dof_rate(&self, k: usize, t: f64) -> f64 {
        self.dofs[k].rate(t, self.period, self.step_start_total)
    }

    /// The pose at step time `t`.
    pub fn pose(&self, t: f64) -> Pose {
        let mut cache = self.cache.lock().unwrap_or_else(|p| p.into_inner());
        if let Some((time, pose)) = *cache {
            if time == t {
                return pose;
            }
        }
        let v = |k: usize| self.dof_value(k, t);
        let rotation_vector = [v(3), v(4), v(5)];
        let pose = Pose {
            translation: [v(0), v(1), v(2)],
            rotation_vector,
            rotation: rotation_matrix(rotation_vector),
        };
        *cache = Some((t, pose));
        pose
    }

    /// Displacement component `component` of tied node `tied` (index into the body's tied
    /// nodes; None: the reference node itself) at step time `t`.
    pub fn displacement(&self, tied: Option<u32>, component: usize, t: f64) -> f64 {
        let pose = self.pose(t);
        let Some(arm) = tied.map(|i| self.arms[i as usize]) else {
            return pose.translation[component];
        };
        let turned = mat_vec(&pose.rotation, arm);
        pose.translation[component] + turned[component] - arm[component]
    }
}

/// The motion of a free rigid body in an explicit step: centre of mass c, its velocity,
/// orientation R (x_i = c + R (X_i − C)) and spatial angular momentum L about c.
///
/// One increment (Strang splitting of the central-difference kick–drift):
/// ```text
/// kick:   v_c += Δt̄ F / m,     L += Δt̄ M          (Δt̄ = ½(Δt_prev + Δt), forces at t_n)
/// drift:  c += Δt v_c
///         Π_n = Rᵀ L (body frame);  implicit midpoint for the torque-free Euler equations
///         Π_{n+1} = Π_n + Δt Π_m × J₀⁻¹ Π_m,  Π_m = ½(Π_n + Π_{n+1})   (fixed point)
///         R_{n+1} = R_n cay(Δt J₀⁻¹ Π_m)
/// ```
/// The implicit midpoint rule keeps the quadratic invariants of the Euler equations, the
/// kinetic energy ½ Πᵀ J₀⁻¹ Π and |Π|, exactly; the Cayley update gives
/// R_{n+1} Π_{n+1} = R_n Π_n, so L is conserved exactly in the drift (Austin, Krishnaprasad
/// and Wang, "Almost Poisson integration of rigid body systems", J. Comput. Phys. 107, 1993).
#[derive(Clone, Debug, PartialEq)]
pub struct FreeBody {
    pub mass: f64,
    /// Inertia about the centre of mass in the reference orientation.
    pub inertia: Mat3,
    pub inertia_inverse: Mat3,
    /// Centre of mass in the reference configuration.
    pub centre_reference: [f64; 3],
    pub centre: [f64; 3],
    pub velocity: [f64; 3],
    pub orientation: Mat3,
    pub angular_momentum: [f64; 3],
    /// Positions of the body's nodes (reference node first) when it started moving freely.
    pub anchors: Vec<[f64; 3]>,
}

impl FreeBody {
    /// The body of `points` (reference position, mass) and a rotary inertia `extra` about the
    /// reference node `x_ref`, moving with translational velocity `v` (of the centre) and
    /// angular velocity `omega`. None without mass or with a singular inertia.
    pub fn new(
        points: &[([f64; 3], f64)],
        x_ref: [f64; 3],
        extra: &Mat3,
        v: [f64; 3],
        omega: [f64; 3],
    ) -> Option<FreeBody> {
        let mass: f64 = points.iter().map(|p| p.1).sum();
        if mass <= 0.0 {
            return None;
        }
        let mut c = [0.0; 3];
        for (x, m) in points {
            for i in 0..3 {
                c[i] += m * x[i] / mass;
            }
        }
        // J = Σ m (|r|² I − r rᵀ) about c, plus the rotary inertia (about the reference
        // node; a point rotary inertia does not depend on the point).
        let mut inertia = *extra;
        let _ = x_ref;
        for (x, m) in points {
            let r = [x[0] - c[0], x[1] - c[1], x[2] - c[2]];
            let r2 = dot(r, r);
            for i in 0..3 {
                for j in 0..3 {
                    inertia[i][j] += m * (if i == j { r2 } else { 0.0 } - r[i] * r[j]);
                }
            }
        }
        let inertia_inverse = invert(&inertia)?;
        Some(FreeBody {
            mass,
            inertia,
            inertia_inverse,
            centre_reference: c,
            centre: c,
            velocity: v,
            orientation: IDENTITY,
            angular_momentum: mat_vec(&inertia, omega),
            anchors: points.iter().map(|p| p.0).collect(),
        })
    }

    /// Spatial angular velocity ω = R J₀⁻¹ Rᵀ L.
    pub fn angular_velocity(&self) -> [f64; 3] {
        let body = transpose_vec(&self.orientation, self.angular_momentum);
        mat_vec(&self.orientation, mat_vec(&self.inertia_inverse, body))
    }

    /// Rotational kinetic energy ½ ω·L.
    pub fn rotational_energy(&self) -> f64 {
        0.5 * dot(self.angular_velocity(), self.angular_momentum)
    }

    /// Current position of the material point with reference position `x0`.
    pub fn position(&self, x0: [f64; 3]) -> [f64; 3] {
        let r = [
            x0[0] - self.centre_reference[0],
            x0[1] - self.centre_reference[1],
            x0[2] - self.centre_reference[2],
        ];
        let turned = mat_vec(&self.orientation, r);
        [0, 1, 2].map(|i| self.centre[i] + turned[i])
    }

    /// Apply force `f` and moment `m` (about the centre) over `impulse_time`.
    pub fn kick(&mut self, f: [f64; 3], m: [f64; 3], impulse_time: f64) {
        for i in 0..3 {
            self.velocity[i] += impulse_time * f[i] / self.mass;
            self.angular_momentum[i] += impulse_time * m[i];
        }
    }

    /// Free motion over `dt` (see the type's doc).
    pub fn drift(&mut self, dt: f64) {
        for i in 0..3 {
            self.centre[i] += dt * self.velocity[i];
        }
        let pi_n = transpose_vec(&self.orientation, self.angular_momentum);
        let mut pi_next = pi_n;
        let scale = dot(pi_n, pi_n).sqrt().max(f64::MIN_POSITIVE);
        for _ in 0..100 {
            let mid = [0, 1, 2].map(|i| 0.5 * (pi_n[i] + pi_next[i]));
            let omega_mid = mat_vec(&self.inertia_inverse, mid);
            let turn = cross(mid, omega_mid);
            let new = [0, 1, 2].map(|i| pi_n[i] + dt * turn[i]);
            let change = (0..3)
                .map(|i| (new[i] - pi_next[i]).abs())
                .fold(0.0, f64::max);
            pi_next = new;
            if change <= 1e-15 * scale {
                break;
            }
        }
        let mid = [0, 1, 2].map(|i| 0.5 * (pi_n[i] + pi_next[i]));
        let omega_mid = mat_vec(&self.inertia_inverse, mid);
        let step = cayley(omega_mid.map(|w| dt * w));
        self.orientation = mat_mul(&self.orientation, &step);
    }
}

/// The free bodies of an explicit step: each body's dofs (reference node, then tied nodes)
/// move with its [`FreeBody`]; the procedure treats them like prescribed dofs whose next
/// values [`FreeBodies::advance`] computes from the forces at t_n.
#[derive(Clone, Debug, Default)]
pub struct FreeBodies {
    /// (body, its nodes: reference node first).
    list: Vec<(usize, Vec<u32>)>,
    /// Bodies with some reference dofs prescribed (`analysis::rigid_mixed`).
    mixed: Vec<super::rigid_mixed::MixedBody>,
    /// Next displacement of each dof of the free bodies (after [`FreeBodies::advance`]).
    pub next: Vec<(usize, f64)>,
}

impl FreeBodies {
    /// Start the free bodies (`StepLoading::free_bodies`) and the mixed ones
    /// (`StepLoading::partial_bodies`) of an explicit step at displacements `u` and (flat)
    /// velocities `v`, with the lumped mass per dof `mass`; a free body keeps the motion it
    /// had at the end of an earlier explicit step. The velocities of a mixed body's nodes are
    /// set to its rigid velocity field.
    pub fn start(
        rigid: &mut RigidBodies,
        model: &Model,
        loading: &super::loading::StepLoading<'_>,
        u: &[[f64; 3]],
        v: &mut [f64],
        mass: &[f64],
    ) -> Result<FreeBodies, Vec<Diagnostic>> {
        let free = &loading.free_bodies;
        let mut errors = Vec::new();
        let mut out = FreeBodies::default();
        for (i, drives) in loading.partial_bodies.iter().enumerate() {
            match super::rigid_mixed::MixedBody::start(rigid, model, drives, i, u, v, mass) {
                Ok(body) => out.mixed.push(body),
                Err(d) => errors.push(d),
            }
        }
        let coords = &model.mesh.nodes.coords;
        for &b in free {
            let body = &rigid.bodies[b];
            let nodes: Vec<u32> = std::iter::once(body.ref_node)
                .chain(body.tied.iter().copied())
                .collect();
            if rigid.free[b].is_none() {
                // Reference positions of the mass points are the current ones (the body
                // starts from its present pose with R = I in the current configuration).
                let x = |n: u32| {
                    let (x0, un) = (coords[n as usize], u[n as usize]);
                    [x0[0] + un[0], x0[1] + un[1], x0[2] + un[2]]
                };
                let points: Vec<([f64; 3], f64)> = nodes
                    .iter()
                    .map(|&n| (x(n), mass[3 * n as usize]))
                    .collect();
                let total: f64 = points.iter().map(|p| p.1).sum();
                // Velocity of the centre and angular velocity from the nodal velocities
                // (momentum and angular momentum of the points, plus the rotary inertia at
                // rest).
                let mut p = [0.0; 3];
                for &n in &nodes {
                    for i in 0..3 {
                        p[i] += mass[3 * n as usize] * v[3 * n as usize + i];
                    }
                }
                let vc = p.map(|pi| if total > 0.0 { pi / total } else { 0.0 });
                let label = model.mesh.nodes.labels[body.ref_node as usize];
                let Some(mut state) = FreeBody::new(
                    &points,
                    x(body.ref_node),
                    &body.rotary_inertia,
                    vc,
                    [0.0; 3],
                ) else {
                    errors.push(
                        Diagnostic::error(
                            "tread::run::rigid_body_without_inertia",
                            format!(
                                "the free rigid body of reference node {label} has no mass or a singular rotary inertia, so an explicit step cannot move it"
                            ),
                        )
                        .with_label(body.origin, "this rigid body")
                        .with_help("give its reference node a *MASS and a *ROTARY INERTIA (MASS and ROTARYI elements), tie nodes with mass to it, or prescribe dofs 1-6 of the reference node"),
                    );
                    continue;
                };
                // Angular momentum of the points about the centre, L = Σ m (x − c) × v, or
                // J ω from an initial angular velocity of the reference node.
                let mut l = [0.0; 3];
                for (&n, (xp, m)) in nodes.iter().zip(&points) {
                    let r = [0, 1, 2].map(|i| xp[i] - state.centre[i]);
                    let vn = [0, 1, 2].map(|i| v[3 * n as usize + i]);
                    let lp = cross(r, vn);
                    for i in 0..3 {
                        l[i] += m * lp[i];
                    }
                }
                state.angular_momentum = match initial_angular_velocity(model, body.ref_node) {
                    Some(omega) => mat_vec(&state.inertia, omega),
                    None => l,
                };
                rigid.free[b] = Some(state);
            }
            out.list.push((b, nodes));
        }
        if errors.is_empty() {
            Ok(out)
        } else {
            Err(errors)
        }
    }

    pub fn is_empty(&self) -> bool {
        self.list.is_empty() && self.mixed.is_empty()
    }

    /// Mark the free and mixed bodies' dofs as driven (not integrated node by node).
    pub fn mark(&self, driven: &mut [bool]) {
        let mixed = self.mixed.iter().map(|b| &b.nodes);
        for nodes in self.list.iter().map(|(_, nodes)| nodes).chain(mixed) {
            for &n in nodes {
                for i in 0..3 {
                    driven[3 * n as usize + i] = true;
                }
            }
        }
    }

    /// One central-difference increment of every free body: the resultant force and moment
    /// about the centre of f_ext − f_int on its nodes at t_n kick it over ½(Δt_n + Δt_{n+1}),
    /// then it drifts over Δt_{n+1} = `dt`; [`Self::next`] receives the dofs' displacements
    /// at t_{n+1}, the body's results (UR, VR) are those at t_n.
    #[allow(clippy::too_many_arguments)]
    pub fn advance(
        &mut self,
        rigid: &mut RigidBodies,
        model: &Model,
        loading: &super::loading::StepLoading<'_>,
        forces: (&[f64], &[f64]),
        time: f64,
        dt_previous: f64,
        dt: f64,
    ) {
        let (external, internal) = forces;
        let coords = &model.mesh.nodes.coords;
        self.next.clear();
        for body in &mut self.mixed {
            body.advance(
                &loading.partial_bodies[body.drive],
                model,
                forces,
                loading.applied_moment(body.body, time),
                time,
                dt_previous,
                dt,
                &mut rigid.results[body.body],
                &mut self.next,
            );
        }
        for (b, nodes) in &self.list {
            let Some(state) = rigid.free[*b].as_mut() else {
                continue;
            };
            let x0 = |n: u32| coords[n as usize];
            let mut f = [0.0; 3];
            let mut m = loading.applied_moment(*b, time);
            for (k, &n) in nodes.iter().enumerate() {
                let fn_ =
                    [0, 1, 2].map(|i| external[3 * n as usize + i] - internal[3 * n as usize + i]);
                let body_point = state.position(state.anchors[k]);
                let r = [0, 1, 2].map(|i| body_point[i] - state.centre[i]);
                let mn = cross(r, fn_);
                for i in 0..3 {
                    f[i] += fn_[i];
                    m[i] += mn[i];
                }
            }
            // Half kicks: the angular velocity at t_n lies between them (output).
            state.kick(f, m, 0.5 * dt_previous);
            let results = &mut rigid.results[*b];
            results.rotation = rotation_vector(&state.orientation);
            results.angular_velocity = state.angular_velocity();
            results.moment = [0.0; 3];
            state.kick(f, m, 0.5 * dt);
            state.drift(dt);
            for (k, &n) in nodes.iter().enumerate() {
                let x = state.position(state.anchors[k]);
                for (i, (xi, x0i)) in x.iter().zip(x0(n)).enumerate() {
                    self.next.push((3 * n as usize + i, xi - x0i));
                }
            }
        }
    }

    /// Kinetic energy of the rotary inertias (`*ROTARY INERTIA`), ½ ω·(R J_r Rᵀ) ω, which the
    /// nodal masses do not carry.
    pub fn rotary_energy(&self, rigid: &RigidBodies) -> f64 {
        let mixed: f64 = self.mixed.iter().map(|b| b.rotary_energy()).sum();
        let free: f64 = self
            .list
            .iter()
            .filter_map(|(b, _)| {
                let state = rigid.free[*b].as_ref()?;
                let omega = transpose_vec(&state.orientation, state.angular_velocity());
                Some(0.5 * dot(omega, mat_vec(&rigid.bodies[*b].rotary_inertia, omega)))
            })
            .sum();
        mixed + free
    }
}

/// The angular velocity `*INITIAL CONDITIONS` give a reference node: TYPE=VELOCITY on dofs
/// 4-6, or TYPE=ROTATING VELOCITY (ω about the axis a → b) on a set holding it.
pub(crate) fn initial_angular_velocity(model: &Model, node: u32) -> Option<[f64; 3]> {
    use crate::model::load::InitialCondition;
    let mut omega = None;
    for condition in &model.history.initial_conditions {
        match condition {
            InitialCondition::Velocity {
                target, dof, value, ..
            } if (4..=6).contains(dof) && model.mesh.nodes_of(*target).contains(&node) => {
                omega.get_or_insert([0.0; 3])[*dof as usize - 4] = *value;
            }
            InitialCondition::RotatingVelocity {
                target,
                omega: w,
                axis_a,
                axis_b,
                ..
            } if model.mesh.nodes_of(*target).contains(&node) => {
                let axis = [0, 1, 2].map(|i| axis_b[i] - axis_a[i]);
                let length = dot(axis, axis).sqrt();
                if length > 0.0 {
                    omega = Some(axis.map(|a| w * a / length));
                }
            }
            _ => {}
        }
    }
    omega
}

/// Diagnostics for `*BOUNDARY` conditions on tied nodes of rigid bodies.
pub fn tied_boundary_error(model: &Model, node: u32, origin: Span, body: &RigidBody) -> Diagnostic {
    let labels = &model.mesh.nodes.labels;
    // A discrete body (ELSET=) ties every node of its rigid elements.
    let discrete = model
        .constraints
        .rigid_bodies
        .iter()
        .any(|b| b.origin == body.origin && b.elset.is_some());
    let help = if discrete {
        "prescribe the motion on the reference node (dofs 1-6): every node of the body's R3D3 / R3D4 elements follows it"
    } else {
        "prescribe the motion on the reference node (dofs 1-6), or take the node out of the TIE / PIN NSET"
    };
    Diagnostic::error(
        "tread::run::boundary_on_tied_node",
        format!(
            "node {} is tied to the rigid body of reference node {}, so a *BOUNDARY cannot move it",
            labels[node as usize], labels[body.ref_node as usize]
        ),
    )
    .with_label(origin, "this boundary condition")
    .with_label(body.origin, "the rigid body")
    .with_help(help)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Mat3, b: &Mat3, tol: f64) -> bool {
        (0..3).all(|i| (0..3).all(|j| (a[i][j] - b[i][j]).abs() < tol))
    }

    #[test]
    fn rodrigues_turns_x_into_y_by_a_quarter_turn_about_z() {
        let r = rotation_matrix([0.0, 0.0, std::f64::consts::FRAC_PI_2]);
        let y = mat_vec(&r, [1.0, 0.0, 0.0]);
        assert!((y[0]).abs() < 1e-15 && (y[1] - 1.0).abs() < 1e-15);
    }

    #[test]
    fn rotation_vector_inverts_rodrigues_up_to_pi() {
        for theta in [
            [1e-9, -2e-9, 3e-9],
            [0.3, -0.2, 0.1],
            [1.0, 2.0, -0.5],
            [0.0, 0.0, std::f64::consts::PI - 1e-9],
            [0.0, std::f64::consts::PI, 0.0],
        ] {
            let back = rotation_vector(&rotation_matrix(theta));
            let err = (0..3)
                .map(|i| (back[i] - theta[i]).abs())
                .fold(0.0, f64::max);
            assert!(err < 1e-7, "{theta:?} -> {back:?}");
        }
    }

    #[test]
    fn rotation_matrices_are_orthogonal_and_cayley_is_a_rotation() {
        for r in [rotation_matrix([0.7, -1.1, 2.3]), cayley([0.7, -1.1, 2.3])] {
            let rt = [0, 1, 2].map(|i| [0, 1, 2].map(|j| r[j][i]));
            assert!(close(&mat_mul(&rt, &r), &IDENTITY, 1e-14));
        }
        // cay(w) turns by 2 atan(|w|/2) about w.
        let w = [0.0, 0.0, 0.5];
        let angle = rotation_vector(&cayley(w))[2];
        assert!((angle - 2.0 * (0.25f64).atan()).abs() < 1e-14);
    }

    #[test]
    fn inverse_of_a_full_inertia() {
        let j = [[4.0, 1.0, -0.5], [1.0, 3.0, 0.2], [-0.5, 0.2, 2.0]];
        let inv = invert(&j).unwrap();
        assert!(close(&mat_mul(&j, &inv), &IDENTITY, 1e-15));
    }

    #[test]
    fn free_body_keeps_energy_and_angular_momentum_about_an_unstable_axis() {
        // Box-like inertia 1, 2, 3 spinning near the intermediate axis (tumbling).
        let mut body = FreeBody {
            mass: 1.0,
            inertia: [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.0]],
            inertia_inverse: [[1.0, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, 0.0, 1.0 / 3.0]],
            centre_reference: [0.0; 3],
            centre: [0.0; 3],
            velocity: [0.0; 3],
            orientation: IDENTITY,
            angular_momentum: [0.01, 2.0, 0.01],
            anchors: Vec::new(),
        };
        let (e0, l0) = (body.rotational_energy(), body.angular_momentum);
        let mut body_spin_min = f64::MAX;
        for _ in 0..20000 {
            body.drift(1e-2);
            let pi = transpose_vec(&body.orientation, body.angular_momentum);
            body_spin_min = body_spin_min.min(pi[1]);
        }
        let e = body.rotational_energy();
        assert!(((e - e0) / e0).abs() < 1e-12, "energy {e0} -> {e}");
        assert_eq!(body.angular_momentum, l0);
        // It tumbles: the body-frame momentum about the intermediate axis turns over.
        assert!(body_spin_min < -1.9, "{body_spin_min}");
    }
}

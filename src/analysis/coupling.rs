//! `*COUPLING` with `*KINEMATIC` (Abaqus Analysis User's Guide, "Kinematic coupling
//! constraints"): the constrained dofs of the coupling nodes follow the rigid motion of the
//! reference node,
//!
//! ```text
//! u_i = u_ref + (R − I)(X_i − X_ref)     for the constrained components of u_i
//! ```
//!
//! with R the finite rotation of the reference node's dofs 4-6. Coupling nodes of solid
//! elements carry translations only, so a kinematic coupling that constrains all three
//! translations (dofs 1-3, with or without 4-6) is exactly a rigid body tying those nodes
//! (`*RIGID BODY, TIE NSET=`): this module turns each such coupling into the node list that
//! [`super::rigid_body::RigidBodies`] ties, so every procedure (prescribed, free implicit,
//! free explicit reference nodes) runs it through the one rigid-body machinery.
//!
//! The coupling nodes are the surface's nodes: the nodes of a TYPE=NODE surface, or every
//! node of the faces of a TYPE=ELEMENT surface; `INFLUENCE RADIUS=` keeps those within that
//! distance of the reference node (Abaqus: the default, no radius, takes them all).
//! `ORIENTATION=` only turns the constrained components into a local system, which does not
//! matter when all three translations are constrained.
//!
//! `*COUPLING` with `*DISTRIBUTING` (Abaqus Theory Manual, "Distributing coupling
//! elements"): the reference node moves with the weighted mean motion of the coupling nodes,
//! as a point of a rigid body through their weighted centroid X_c that has their linear and
//! angular momentum when the weights are read as masses. With normalised weights ŵ_i,
//! r_i = X_i − X_c, d = X_ref − X_c and the arrangement's inertia tensor
//! T = Σ ŵ_i (|r_i|² I − r_i r_iᵀ):
//!
//! ```text
//! θ_ref = T⁻¹ Σ ŵ_i r_i × u_i
//! u_ref = Σ ŵ_i u_i + θ_ref × d  =  Σ ŵ_i (I − [d]× T⁻¹ [r_i]×) u_i
//! ```
//!
//! linear in the coupling nodes' displacements, so the reference translations are dependent
//! dofs of [`crate::analysis::system::LinearConstraints`] (symmetric elimination, every
//! procedure). Its transpose is the Abaqus load distribution: a force F and moment M at the
//! reference node become f_i = ŵ_i (F + (T⁻¹ (M + d × F)) × r_i) on the coupling nodes. The
//! rotation part is the small-rotation form; the translation part is exact for any motion
//! of the coupling nodes that is a mean translation. With rotations released (data line
//! `1, 3`), u_ref = Σ ŵ_i u_i and a force is spread as ŵ_i F.

use crate::deck::source::Span;
use crate::diag::Diagnostic;
use crate::model::constraint::{Coupling, CouplingKind, DistributingWeight};
use crate::model::faces;
use crate::model::surface::SurfaceKind;
use crate::model::Model;

/// One kinematic coupling, resolved to nodes.
#[derive(Clone, Debug, PartialEq)]
pub struct KinematicCoupling {
    pub ref_node: u32,
    /// The coupling nodes, each once, in surface order.
    pub nodes: Vec<u32>,
    /// The `*COUPLING` line.
    pub origin: Span,
}

/// The kinematic couplings of `model`, or why the solver cannot execute them.
pub fn kinematic_couplings(model: &Model) -> Result<Vec<KinematicCoupling>, Vec<Diagnostic>> {
    let mut out = Vec::new();
    let mut errors = Vec::new();
    for c in &model.constraints.couplings {
        let refuse = |what: String, help: &str| {
            Diagnostic::error(
                "tread::run::not_supported",
                format!("not supported yet: {what}"),
            )
            .with_label(c.origin, "this coupling")
            .with_help(help.to_string())
        };
        // A missing reference node or surface was reported when the deck was read.
        let (Some(ref_node), Some(surface)) = (c.ref_node, c.surface) else {
            continue;
        };
        let CouplingKind::Kinematic { dofs } = &c.kind else {
            continue;
        };
        let translations: Vec<u8> = dofs.iter().copied().filter(|d| *d <= 3).collect();
        if translations.is_empty() {
            errors.push(refuse(
                "*KINEMATIC constraining rotations only (solid-element nodes have none, so it would constrain nothing)".into(),
                "constrain translations too (a data line `1, 3`, or none for all six)",
            ));
            continue;
        }
        if translations.len() != 3 {
            // Some translations only: partial_kinematic_couplings.
            continue;
        }
        let nodes = match coupling_nodes(model, c, surface) {
            Ok(n) => n.into_iter().map(|(n, _)| n).collect(),
            Err(d) => {
                errors.push(d);
                continue;
            }
        };
        out.push(KinematicCoupling {
            ref_node,
            nodes,
            origin: c.origin,
        });
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(errors)
    }
}

/// A kinematic coupling of some translations only (e.g. a `*KINEMATIC` data line `2, 2`):
/// the constrained components follow the reference node, u_i,k = u_ref,k, and the others
/// stay free. This is the kinematic coupling u_i = u_ref + (R − I)(X_i − X_ref) with R = I,
/// so the reference node's rotations must be held (`*BOUNDARY` on its dofs 4-6, checked
/// per step by `analysis::loading`): with free rotations the components would also turn.
#[derive(Clone, Debug, PartialEq)]
pub struct PartialKinematicCoupling {
    pub ref_node: u32,
    /// The coupling nodes (without the reference node), each once.
    pub nodes: Vec<u32>,
    /// The constrained translations, 0-based (0, 1, 2).
    pub components: Vec<u8>,
    pub origin: Span,
}

/// The kinematic couplings of `model` that constrain some but not all translations.
pub fn partial_kinematic_couplings(
    model: &Model,
) -> Result<Vec<PartialKinematicCoupling>, Vec<Diagnostic>> {
    let mut out = Vec::new();
    let mut errors = Vec::new();
    for c in &model.constraints.couplings {
        let (Some(ref_node), Some(surface)) = (c.ref_node, c.surface) else {
            continue;
        };
        let CouplingKind::Kinematic { dofs } = &c.kind else {
            continue;
        };
        let components: Vec<u8> = dofs.iter().filter(|d| **d <= 3).map(|d| d - 1).collect();
        if components.is_empty() || components.len() == 3 {
            continue;
        }
        match coupling_nodes(model, c, surface) {
            Ok(nodes) => out.push(PartialKinematicCoupling {
                ref_node,
                nodes: nodes
                    .into_iter()
                    .map(|(n, _)| n)
                    .filter(|&n| n != ref_node)
                    .collect(),
                components,
                origin: c.origin,
            }),
            Err(d) => errors.push(d),
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(errors)
    }
}

/// The coupling nodes of `c` on surface `surface` with their areas: the nodes of a TYPE=NODE
/// surface with their area weights, or every node of the faces of a TYPE=ELEMENT surface
/// with its tributary area Σ_q w_q N_a |x,ξ × x,η| (each node once, in surface order);
/// `INFLUENCE RADIUS=` keeps those within it.
fn coupling_nodes(
    model: &Model,
    c: &Coupling,
    surface: usize,
) -> Result<Vec<(u32, f64)>, Diagnostic> {
    let mesh = &model.mesh;
    let surface = &model.surfaces.list[surface];
    let mut nodes: Vec<(u32, f64)> = Vec::new();
    let add = |n: u32, area: f64, nodes: &mut Vec<(u32, f64)>| match nodes
        .iter_mut()
        .find(|(m, _)| *m == n)
    {
        Some(e) => e.1 += area,
        None => nodes.push((n, area)),
    };
    match &surface.kind {
        SurfaceKind::Node(list) => {
            for &(n, area) in list {
                add(n, area, &mut nodes);
            }
        }
        SurfaceKind::Element(list) => {
            for &(e, face) in list {
                let ty = mesh.elements.types[e as usize];
                let conn = mesh.elements.nodes(e);
                let local = faces::face_nodes(ty, face).unwrap_or(&[]);
                let face_nodes: Vec<u32> = local.iter().map(|&a| conn[a as usize]).collect();
                let x: Vec<[f64; 3]> = face_nodes
                    .iter()
                    .map(|&n| mesh.nodes.coords[n as usize])
                    .collect();
                let areas = tributary_areas(&x);
                for (&n, area) in face_nodes.iter().zip(areas) {
                    add(n, area, &mut nodes);
                }
            }
        }
        SurfaceKind::Analytic(_) => {
            return Err(Diagnostic::error(
                "tread::run::coupling_on_analytical_surface",
                format!(
                    "the coupling surface {} is an analytical surface, which has no nodes",
                    surface.name
                ),
            )
            .with_label(c.origin, "this coupling")
            .with_label(surface.origin, "analytical surface")
            .with_help("couple a TYPE=ELEMENT or TYPE=NODE surface; carry an analytical surface with *RIGID BODY, ANALYTICAL SURFACE="));
        }
    }
    if let (Some(radius), Some(ref_node)) = (c.influence_radius, c.ref_node) {
        let xr = mesh.nodes.coords[ref_node as usize];
        nodes.retain(|&(n, _)| distance(mesh.nodes.coords[n as usize], xr) <= radius);
    }
    if nodes.is_empty() {
        return Err(Diagnostic::error(
            "tread::run::coupling_without_nodes",
            format!("the coupling {} constrains no node", c.name),
        )
        .with_label(c.origin, "this coupling")
        .with_help(if c.influence_radius.is_some() {
            "no surface node lies within INFLUENCE RADIUS of the reference node: enlarge it or leave it out"
        } else {
            "the surface has no nodes"
        }));
    }
    Ok(nodes)
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt()
}

/// The consistent nodal areas ∫ N_a dA of a facet with nodes at `x` (3, 4, 6 or 8 nodes;
/// another count gives each node an equal share of nothing, i.e. zeros).
fn tributary_areas(x: &[[f64; 3]]) -> Vec<f64> {
    use crate::element::facet::{tangents, FacetShape};
    let Some(shape) = FacetShape::from_node_count(x.len()) else {
        return vec![0.0; x.len()];
    };
    let (points, weights) = shape.rule();
    let mut n = vec![0.0; x.len()];
    let mut dn = vec![[0.0; 2]; x.len()];
    let mut areas = vec![0.0; x.len()];
    for (p, w) in points.iter().zip(&weights) {
        shape.eval(*p, &mut n, &mut dn);
        let (a, b) = tangents(&dn, x);
        let normal = [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ];
        let jacobian = (0..3).map(|i| normal[i] * normal[i]).sum::<f64>().sqrt();
        for (area, na) in areas.iter_mut().zip(&n) {
            *area += w * na * jacobian;
        }
    }
    areas
}

/// A linear combination Σ c u of dofs (`3·node + component`, coefficient).
pub type DofCombination = Vec<(u32, f64)>;

/// One distributing coupling, resolved to linear forms in the coupling nodes' displacements.
#[derive(Clone, Debug, PartialEq)]
pub struct DistributingCoupling {
    pub ref_node: u32,
    /// u_ref,k = Σ c u for k = 0, 1, 2: the dependent translations of the reference node.
    pub translation: [DofCombination; 3],
    /// θ_ref,k = Σ c u when the coupling constrains the rotations (4-6); a moment M on the
    /// reference node is the force Σ_k M_k c on each dof (the transpose).
    pub rotation: Option<[DofCombination; 3]>,
    /// The coupling nodes and their normalised weights ŵ_i (sum 1).
    pub weights: Vec<(u32, f64)>,
    /// The `*COUPLING` line.
    pub origin: Span,
}

/// The distributing couplings of `model`, or why the solver cannot execute them.
pub fn distributing_couplings(model: &Model) -> Result<Vec<DistributingCoupling>, Vec<Diagnostic>> {
    let mesh = &model.mesh;
    let mut out = Vec::new();
    let mut errors = Vec::new();
    for c in &model.constraints.couplings {
        let Some(ref_node) = c.ref_node else {
            continue;
        };
        let CouplingKind::Distributing { dofs, weighting } = &c.kind else {
            continue;
        };
        if c.surface.is_none() && c.weighted_nodes.is_empty() {
            continue;
        }
        let rotations = dofs.iter().filter(|d| **d >= 4).count();
        if rotations != 0 && rotations != 3 {
            errors.push(
                Diagnostic::error(
                    "tread::run::not_supported",
                    "not supported yet: *DISTRIBUTING coupling some but not all rotations (4-6)",
                )
                .with_label(c.origin, "this coupling")
                .with_help("couple all six dofs (no data line) or release all rotations (data line `1, 3`)"),
            );
            continue;
        }
        let nodes = match c.surface {
            Some(surface) => match coupling_nodes(model, c, surface) {
                Ok(n) => n,
                Err(d) => {
                    errors.push(d);
                    continue;
                }
            },
            // *DISTRIBUTING COUPLING: the listed nodes and weight factors.
            None => {
                let mut nodes: Vec<(u32, f64)> = Vec::new();
                for &(target, w) in &c.weighted_nodes {
                    for n in mesh.nodes_of(target) {
                        match nodes.iter_mut().find(|(m, _)| *m == n) {
                            Some(e) => e.1 = w,
                            None => nodes.push((n, w)),
                        }
                    }
                }
                nodes
            }
        };
        let xr = mesh.nodes.coords[ref_node as usize];
        let x = |n: u32| mesh.nodes.coords[n as usize];
        let r0 = c.influence_radius.unwrap_or_else(|| {
            nodes
                .iter()
                .map(|&(n, _)| distance(x(n), xr))
                .fold(0.0, f64::max)
        });
        let raw: Vec<f64> = nodes
            .iter()
            .map(|&(n, area)| {
                let rho = if r0 > 0.0 {
                    distance(x(n), xr) / r0
                } else {
                    0.0
                };
                area * weighting.at(rho.min(1.0))
            })
            .collect();
        let total: f64 = raw.iter().sum();
        if total.is_nan() || total <= 0.0 || raw.iter().any(|w| *w < 0.0) {
            errors.push(
                Diagnostic::error(
                    "tread::run::bad_coupling_weights",
                    format!(
                        "the weights of the distributing coupling {} are not positive (sum {total:e})",
                        c.name
                    ),
                )
                .with_label(c.origin, "this coupling")
                .with_help(if *weighting == DistributingWeight::Uniform {
                    "check the surface: its faces have no area, or a node-based surface gives zero or negative weights"
                } else {
                    "with a decreasing WEIGHTING METHOD only the farthest nodes get zero weight; couple more nodes or use UNIFORM"
                }),
            );
            continue;
        }
        let weights: Vec<(u32, f64)> = nodes
            .iter()
            .zip(&raw)
            .map(|(&(n, _), w)| (n, w / total))
            .collect();
        match distributing_forms(&weights, &x, xr, rotations == 3) {
            Some((translation, rotation)) => out.push(DistributingCoupling {
                ref_node,
                translation,
                rotation,
                weights,
                origin: c.origin,
            }),
            None => errors.push(
                Diagnostic::error(
                    "tread::run::collinear_coupling_nodes",
                    format!(
                        "the nodes of the distributing coupling {} lie on one line: the rotation about it is not defined",
                        c.name
                    ),
                )
                .with_label(c.origin, "this coupling")
                .with_help("release the rotations (data line `1, 3`) or couple a surface that is not a line"),
            ),
        }
    }
    if errors.is_empty() {
        Ok(out)
    } else {
        Err(errors)
    }
}

/// The linear forms of u_ref and (with `rotations`) θ_ref in the coupling nodes'
/// displacements (module doc); `None` when T is singular (collinear nodes).
#[allow(
    clippy::needless_range_loop,
    reason = "index loops mirror the tensor index notation of the module doc"
)]
fn distributing_forms(
    weights: &[(u32, f64)],
    x: &dyn Fn(u32) -> [f64; 3],
    xr: [f64; 3],
    rotations: bool,
) -> Option<([DofCombination; 3], Option<[DofCombination; 3]>)> {
    let mut translation: [DofCombination; 3] = Default::default();
    if !rotations {
        for &(n, w) in weights {
            for k in 0..3 {
                translation[k].push((3 * n + k as u32, w));
            }
        }
        return Some((translation, None));
    }
    let mut xc = [0.0; 3];
    for &(n, w) in weights {
        for k in 0..3 {
            xc[k] += w * x(n)[k];
        }
    }
    let r = |n: u32| -> [f64; 3] { std::array::from_fn(|k| x(n)[k] - xc[k]) };
    let mut t = [[0.0; 3]; 3];
    let mut scale = 0.0;
    for &(n, w) in weights {
        let ri = r(n);
        let rr: f64 = ri.iter().map(|v| v * v).sum();
        scale += w * rr;
        for a in 0..3 {
            t[a][a] += w * rr;
            for b in 0..3 {
                t[a][b] -= w * ri[a] * ri[b];
            }
        }
    }
    let det = t[0][0] * (t[1][1] * t[2][2] - t[1][2] * t[2][1])
        - t[0][1] * (t[1][0] * t[2][2] - t[1][2] * t[2][0])
        + t[0][2] * (t[1][0] * t[2][1] - t[1][1] * t[2][0]);
    // Collinear nodes: T has a zero eigenvalue (the axis); relative to its scale³.
    if det.is_nan() || det.abs() <= 1e-10 * scale.powi(3) {
        return None;
    }
    let mut t_inv = [[0.0; 3]; 3];
    for a in 0..3 {
        for b in 0..3 {
            let (a1, a2) = ((b + 1) % 3, (b + 2) % 3);
            let (b1, b2) = ((a + 1) % 3, (a + 2) % 3);
            t_inv[a][b] = (t[a1][b1] * t[a2][b2] - t[a1][b2] * t[a2][b1]) / det;
        }
    }
    let skew = |v: [f64; 3]| [[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]];
    let d: [f64; 3] = std::array::from_fn(|k| xr[k] - xc[k]);
    let d_skew = skew(d);
    let mut rotation: [DofCombination; 3] = Default::default();
    for &(n, w) in weights {
        let ri_skew = skew(r(n));
        // θ block: G = ŵ T⁻¹ [r_i]×; u_ref block: ŵ I − [d]× G.
        let mut g = [[0.0; 3]; 3];
        for a in 0..3 {
            for b in 0..3 {
                g[a][b] = w * (0..3).map(|m| t_inv[a][m] * ri_skew[m][b]).sum::<f64>();
            }
        }
        for a in 0..3 {
            for b in 0..3 {
                let dof = 3 * n + b as u32;
                if g[a][b] != 0.0 {
                    rotation[a].push((dof, g[a][b]));
                }
                let coupling = (0..3).map(|m| d_skew[a][m] * g[m][b]).sum::<f64>();
                let c = if a == b { w } else { 0.0 } - coupling;
                if c != 0.0 {
                    translation[a].push((dof, c));
                }
            }
        }
    }
    Some((translation, Some(rotation)))
}

#[cfg(test)]
mod tests {
    use super::distributing_forms;

    /// Requirement (distributing coupling, module doc): the forms reproduce a rigid motion of
    /// the coupling nodes, u_i = a + ω × r_i: θ_ref = ω and u_ref = a + ω × (X_ref − X_c),
    /// for an off-centre reference node and unequal weights.
    #[test]
    fn the_forms_reproduce_a_rigid_motion() {
        let coords = [
            [0.0, 0.0, 1.0],
            [2.0, 0.0, 1.0],
            [2.0, 1.0, 1.5],
            [0.0, 1.5, 1.0],
        ];
        let weights: Vec<(u32, f64)> = [0.1, 0.2, 0.3, 0.4]
            .iter()
            .enumerate()
            .map(|(i, &w)| (i as u32, w))
            .collect();
        let x = |n: u32| coords[n as usize];
        let xr = [0.3, -2.0, 5.0];
        let (translation, rotation) = distributing_forms(&weights, &x, xr, true).expect("forms");
        let rotation = rotation.expect("rotations coupled");
        let (a, omega) = ([0.01, -0.02, 0.03], [0.002, 0.003, -0.001]);
        let xc: [f64; 3] =
            std::array::from_fn(|k| weights.iter().map(|&(n, w)| w * x(n)[k]).sum::<f64>());
        let cross = |p: [f64; 3], q: [f64; 3]| {
            [
                p[1] * q[2] - p[2] * q[1],
                p[2] * q[0] - p[0] * q[2],
                p[0] * q[1] - p[1] * q[0],
            ]
        };
        let u: Vec<[f64; 3]> = coords
            .iter()
            .map(|xi| {
                let w = cross(omega, std::array::from_fn(|k| xi[k] - xc[k]));
                std::array::from_fn(|k| a[k] + w[k])
            })
            .collect();
        let eval = |form: &Vec<(u32, f64)>| -> f64 {
            form.iter()
                .map(|&(d, c)| c * u[d as usize / 3][d as usize % 3])
                .sum()
        };
        let offset = cross(omega, std::array::from_fn(|k| xr[k] - xc[k]));
        for k in 0..3 {
            assert!((eval(&rotation[k]) - omega[k]).abs() < 1e-15, "θ{k}");
            assert!(
                (eval(&translation[k]) - (a[k] + offset[k])).abs() < 1e-15,
                "u{k}"
            );
        }
        // Collinear nodes have no rotation about their line.
        let line = |n: u32| [n as f64, 0.0, 0.0];
        assert!(distributing_forms(&weights, &line, xr, true).is_none());
        assert!(distributing_forms(&weights, &line, xr, false).is_some());
    }
}

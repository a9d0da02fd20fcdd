//! Rebar: layers of uniformly spaced cords smeared over a surface inside a host element
//! (Abaqus Theory Manual, "Rebar modeling in three dimensions"; Analysis User's Guide,
//! "Defining rebar as an element property"). The cords carry axial force only; their
//! kinematics come from the host element's displacement field, so a cord point is a set of
//! weights on the host nodes and the cords rotate with the material.
//!
//! At a cord point with reference cord direction a₀ (unit), reference gradients ∇_X N_a
//! of the host shape functions and g_a = a₀ · ∇_X N_a (total Lagrangian):
//!
//! ```text
//! t = F a₀ = a₀ + Σ_a u_a g_a,   λ = |t|,   ε = ln λ          (Abaqus: ε = ½ ln(g/G))
//! σ = τ(λ),  m = dτ/dε            (the cord law, `material::cord`: *ELASTIC σ = E ε, m = E;
//!                                 *HYPERELASTIC in uniaxial stress, τ = λ P)
//! ΔV = (A/s) |X,r₁ × X,r₂| W     (reference volume of the smeared layer at the point)
//! δW = ΔV σ δε,   δε = t·δt/λ²
//! f_a  = ΔV σ g_a t/λ²
//! K_ab = ΔV g_a g_b [ m t⊗t/λ⁴ + σ (I − 2 t⊗t/λ²)/λ² ]
//! RBFOR = A σ / λ = A P          (the force the cord transmits: nominal stress times the
//!                                 reference bar area; for the linear cord, whose volume is
//!                                 conserved, the current area is A/λ)
//! ```
//!
//! Under small kinematics (`NLGEOM=NO`): ε = a₀ · ∇u a₀, σ = σ(ε), m = dσ/dε,
//! f_a = ΔV σ g_a a₀, K_ab = ΔV m g_a g_b a₀⊗a₀, RBFOR = A σ.
//!
//! The cord energy per unit reference volume is the law's W (½ E ε² for `*ELASTIC`; it adds
//! to SENER's total ALLSE).
//! RBANG is the angle, in degrees, of the current cord t from the current image F e₁ of
//! the layer's local 1-direction e₁, measured in the current layer plane spanned by F e₁
//! and F e₂ (positive from F e₁ towards F e₂); it is output only, computed by [`cord_angle`]
//! where it is written.

#![allow(
    clippy::needless_range_loop,
    reason = "index loops mirror the index notation of the formulas above"
)]

use super::shape::Shape;
use super::{Kinematics, MAX_ELEMENT_NODES};
pub use crate::material::cord::{AxialResponse, CordLaw};
use nalgebra::{Matrix3, Vector3};

/// One integration point of a rebar layer inside a host element.
#[derive(Clone, Debug, PartialEq)]
pub struct CordPoint {
    /// ∇_X N_a of the host element's nodes at the point (reference configuration).
    pub gradients: Vec<[f64; 3]>,
    /// Reference cord direction a₀ (unit).
    pub direction: [f64; 3],
    /// Reference local 1- and 2-directions of the layer (unit, orthogonal, in the layer).
    pub local: [[f64; 3]; 2],
    /// ΔV = (A/s) |X,r₁ × X,r₂| W: reference volume of the smeared layer at the point.
    pub volume: f64,
}

/// What a cord point reports from the force evaluation. The current cord angle (RBANG) is
/// output only, so it is not part of it: [`cord_angle`] computes it when it is written.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CordResult {
    /// Cord force (Abaqus RBFOR), force.
    pub force: f64,
    /// Cord stretch λ.
    pub stretch: f64,
    /// Strain energy of the point (absolute: ΔV W, ΔV ½ E ε² for a linear cord).
    pub energy: f64,
}

/// Force (added to `force`, local dof `3·node + component`) and tangent (added to
/// `stiffness`, column-major, when given) of one cord point with bar area `area` and cord
/// law `law`, at nodal displacements `u` of the host element.
pub fn cord_point(
    point: &CordPoint,
    area: f64,
    law: &CordLaw,
    u: &[[f64; 3]],
    kinematics: Kinematics,
    force: &mut [f64],
    stiffness: Option<&mut [f64]>,
) -> CordResult {
    let n = point.gradients.len();
    let ndof = 3 * n;
    let f = deformation_gradient(point, u);
    let a0 = Vector3::from(point.direction);
    let mut ga = [0.0; MAX_ELEMENT_NODES];
    for (a, g) in point.gradients.iter().enumerate() {
        ga[a] = a0.dot(&Vector3::from(*g));
    }
    let t = f * a0;
    let dv = point.volume;
    match kinematics {
        Kinematics::Finite => {
            let lambda = t.norm().max(f64::MIN_POSITIVE);
            let l2 = lambda * lambda;
            let AxialResponse {
                stress: sigma,
                modulus,
                energy,
            } = law.finite(lambda);
            for a in 0..n {
                for i in 0..3 {
                    force[3 * a + i] += dv * sigma * ga[a] * t[i] / l2;
                }
            }
            if let Some(k) = stiffness {
                let mut d = Matrix3::<f64>::identity() * (sigma / l2);
                d += t * t.transpose() * ((modulus - 2.0 * sigma) / (l2 * l2));
                for b in 0..n {
                    for a in 0..n {
                        let w = dv * ga[a] * ga[b];
                        if w == 0.0 {
                            continue;
                        }
                        for j in 0..3 {
                            for i in 0..3 {
                                k[(3 * a + i) + (3 * b + j) * ndof] += w * d[(i, j)];
                            }
                        }
                    }
                }
            }
            CordResult {
                force: area * sigma / lambda,
                stretch: lambda,
                energy: dv * energy,
            }
        }
        Kinematics::Small => {
            let strain = a0.dot(&((f - Matrix3::identity()) * a0));
            let AxialResponse {
                stress: sigma,
                modulus,
                energy,
            } = law.small(strain);
            for a in 0..n {
                for i in 0..3 {
                    force[3 * a + i] += dv * sigma * ga[a] * a0[i];
                }
            }
            if let Some(k) = stiffness {
                for b in 0..n {
                    for a in 0..n {
                        let w = dv * modulus * ga[a] * ga[b];
                        for j in 0..3 {
                            for i in 0..3 {
                                k[(3 * a + i) + (3 * b + j) * ndof] += w * a0[i] * a0[j];
                            }
                        }
                    }
                }
            }
            CordResult {
                force: area * sigma,
                stretch: 1.0 + strain,
                energy: dv * energy,
            }
        }
    }
}

/// F = I + Σ_a u_a ⊗ ∇_X N_a: the host's deformation gradient at a cord point.
fn deformation_gradient(point: &CordPoint, u: &[[f64; 3]]) -> Matrix3<f64> {
    let mut f = Matrix3::<f64>::identity();
    for (ua, g) in u.iter().zip(&point.gradients) {
        for i in 0..3 {
            for k in 0..3 {
                f[(i, k)] += ua[i] * g[k];
            }
        }
    }
    f
}

/// RBANG of a cord point at the host's nodal displacements `u`: the angle (degrees) of the
/// current cord t = F a₀ from F e₁ in the current layer plane (NaN where F maps the layer
/// plane to a line). Output only: the force path ([`cord_point`]) does not compute it, so an
/// explicit run pays for it at the frames and samples that write it, not at every increment.
pub fn cord_angle(point: &CordPoint, u: &[[f64; 3]]) -> f64 {
    let f = deformation_gradient(point, u);
    let t = f * Vector3::from(point.direction);
    current_angle(&f, &t, &point.local)
}

/// Angle (degrees) of `t` from F e₁ in the plane of F e₁, F e₂.
fn current_angle(f: &Matrix3<f64>, t: &Vector3<f64>, local: &[[f64; 3]; 2]) -> f64 {
    let c1 = f * Vector3::from(local[0]);
    let c2 = f * Vector3::from(local[1]);
    let normal = c1.cross(&c2);
    let (n1, nn) = (c1.norm(), normal.norm());
    if n1 == 0.0 || nn == 0.0 {
        return f64::NAN;
    }
    let e1 = c1 / n1;
    let e2 = normal.cross(&e1) / nn;
    t.dot(&e2).atan2(t.dot(&e1)).to_degrees()
}

/// Stiffness of a cord point along its own direction for the explicit stable increment:
/// ΔV E |g_a| Σ_b |g_b| w_b per host node a (a Gershgorin bound on the rows of its tangent
/// at the reference state; `weights` w_b scale the columns, 1 for plain nodes, see
/// `analysis::rebar::Rebars::stable_increment` for eliminated ones).
pub fn row_stiffness(point: &CordPoint, modulus: f64, weights: &[f64], out: &mut [f64]) {
    let a0 = Vector3::from(point.direction);
    let g: Vec<f64> = point
        .gradients
        .iter()
        .map(|g| a0.dot(&Vector3::from(*g)))
        .collect();
    let sum: f64 = g.iter().zip(weights).map(|(x, w)| x.abs() * w).sum();
    for (o, ga) in out.iter_mut().zip(&g) {
        *o += point.volume * modulus * ga.abs() * sum;
    }
}

/// Where a layer of `*REBAR, ELEMENT=CONTINUUM, GEOMETRY=ISOPARAMETRIC` lies in a
/// hexahedron (Abaqus Analysis User's Guide, "Defining rebar as an element property",
/// isoparametric rebar in three-dimensional solids).
///
/// The isoparametric direction d (1, 2, 3) names the face ξ_d = −1 the layer is measured on:
/// d = 1: nodes 1-4-8-5, d = 2: nodes 1-5-6-2 (the User's Guide example), d = 3: nodes
/// 1-2-3-4; edge k of that face runs from its k-th to its (k+1)-th corner. The layer is
/// the surface parallel to edge `edge` at the fractional distance `fraction` from it
/// (towards the opposite edge), extended through the element along ξ_d. Its isoparametric
/// coordinates are r₁ along the line of intersection (in the direction of the edge) and
/// r₂ = ξ_d; the cords make the angle α with r₁ in the mapped cube,
/// d_ξ = cos α ∂ξ/∂r₁ + sin α e_d, so that a₀ ∝ J₀ d_ξ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IsoparametricLayer {
    pub direction: u8,
    pub edge: u8,
    pub fraction: f64,
    /// α, degrees.
    pub angle: f64,
}

/// Why a layer cannot be placed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LayerError {
    #[error("the isoparametric direction must be 1, 2 or 3 (got {0})")]
    Direction(u8),
    #[error("the edge number must be 1, 2, 3 or 4 (got {0})")]
    Edge(u8),
    #[error("the fractional distance must lie in [0, 1] (got {0})")]
    Fraction(f64),
    #[error("the host element is degenerate at a rebar point (reference Jacobian {0:e})")]
    Jacobian(f64),
    #[error("the orientation has no local directions at a rebar point (a point on the axis of a cylindrical system, at the centre of a spherical one, or coincident points)")]
    Orientation,
    #[error("local axis {0} of the orientation, named on its second data line as the one nearest the surface normal, lies in the rebar surface")]
    AxisInSurface(u8),
}

impl IsoparametricLayer {
    /// Natural coordinates of the four corners of the face ξ_d = −1, in the order given
    /// above, and the two in-face axes (the coordinate that varies first, then second).
    fn face(self) -> ([[f64; 2]; 4], usize, usize, usize) {
        // The face's first edge runs along ξ_{d+1}, the second along ξ_{d+2} (cyclic).
        let d = (self.direction - 1) as usize;
        let p = (d + 1) % 3;
        let q = (d + 2) % 3;
        (
            [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]],
            d,
            p,
            q,
        )
    }

    /// The cord points of the layer in a host of shape `shape` with reference nodal
    /// coordinates `reference`, bar area `area` and spacing `spacing`: 2 × 2 Gauss points
    /// in (r₁, r₂).
    pub fn points(
        self,
        shape: Shape,
        reference: &[[f64; 3]],
        area: f64,
        spacing: f64,
    ) -> Result<Vec<CordPoint>, LayerError> {
        if !(1..=3).contains(&self.direction) {
            return Err(LayerError::Direction(self.direction));
        }
        if !(1..=4).contains(&self.edge) {
            return Err(LayerError::Edge(self.edge));
        }
        if !(0.0..=1.0).contains(&self.fraction) {
            return Err(LayerError::Fraction(self.fraction));
        }
        let (corners, d, p, q) = self.face();
        let e = (self.edge - 1) as usize;
        let c = |k: usize| Vector3::new(0.0, corners[k % 4][0], corners[k % 4][1]);
        // In-face point at edge parameter s ∈ [0, 1]: on edge e and on the opposite edge
        // (run backwards), blended by the fractional distance.
        let line = |s: f64| -> Vector3<f64> {
            let on_edge = c(e) + (c(e + 1) - c(e)) * s;
            let opposite = c(e + 3) + (c(e + 2) - c(e + 3)) * s;
            on_edge * (1.0 - self.fraction) + opposite * self.fraction
        };
        let along = (c(e + 1) - c(e)) * 0.5; // ∂(in-face point)/∂r₁, unit length
        let to_natural = |v: Vector3<f64>, r2: f64| -> [f64; 3] {
            let mut xi = [0.0; 3];
            xi[d] = r2;
            xi[p] = v[1];
            xi[q] = v[2];
            xi
        };
        let direction_natural = |v: Vector3<f64>| -> Vector3<f64> {
            let mut x = Vector3::zeros();
            x[p] = v[1];
            x[q] = v[2];
            x
        };
        let r1_axis = direction_natural(along);
        let mut r2_axis = Vector3::zeros();
        r2_axis[d] = 1.0;
        let alpha = self.angle.to_radians();
        let cord_natural = r1_axis * alpha.cos() + r2_axis * alpha.sin();
        let g = 1.0 / 3.0_f64.sqrt();
        let n = shape.node_count();
        let mut values = vec![0.0; n];
        let mut natural = vec![[0.0; 3]; n];
        let mut out = Vec::with_capacity(4);
        for r2 in [-g, g] {
            for r1 in [-g, g] {
                let xi = to_natural(line(0.5 * (r1 + 1.0)), r2);
                shape.eval(xi, &mut values, &mut natural);
                let mut jacobian = Matrix3::<f64>::zeros();
                for (x, dn) in reference.iter().zip(&natural) {
                    for i in 0..3 {
                        for k in 0..3 {
                            jacobian[(i, k)] += x[i] * dn[k];
                        }
                    }
                }
                let det = jacobian.determinant();
                let Some(inverse) = jacobian.try_inverse().filter(|_| det > 0.0) else {
                    return Err(LayerError::Jacobian(det));
                };
                let inverse_transpose = inverse.transpose();
                let gradients = natural
                    .iter()
                    .map(|dn| {
                        let v = inverse_transpose * Vector3::from(*dn);
                        [v[0], v[1], v[2]]
                    })
                    .collect();
                let x_r1 = jacobian * r1_axis;
                let x_r2 = jacobian * r2_axis;
                let a0 = (jacobian * cord_natural).normalize();
                let normal = x_r1.cross(&x_r2);
                let e1 = x_r1.normalize();
                let e2 = normal.normalize().cross(&e1);
                out.push(CordPoint {
                    gradients,
                    direction: [a0[0], a0[1], a0[2]],
                    local: [[e1[0], e1[1], e1[2]], [e2[0], e2[1], e2[2]]],
                    volume: area / spacing * normal.norm(),
                });
            }
        }
        Ok(out)
    }
}

/// What the angle of a surface rebar layer is measured from.
pub enum LayerAxes<'a> {
    /// Abaqus's default projected local surface directions (Analysis User's Guide,
    /// "Conventions"): local 1 is the projection of the global X axis onto the surface, or
    /// of the global Z axis when the normal is within 0.1° of X.
    Default,
    /// A user-defined orientation (`*ORIENTATION`, named on the `*REBAR LAYER` line):
    /// `basis(x)` is its local system at the reference point x (rows: local 1, 2, 3, after
    /// its additional rotation), `normal_axis` (1, 2 or 3, the first field of its second data
    /// line) the local axis nearest the surface normal. As for shells and membranes, the
    /// next axis in cyclic order (1 → 2, 2 → 3, 3 → 1) projected onto the surface is the
    /// layer's local 1-direction (Abaqus/CAE User's Guide, "Assigning a material
    /// orientation to a shell": "Abaqus follows a cyclic permutation (1, 2, 3) of the axes and
    /// projects the axis following your selection onto the shell region to form the material
    /// 1-direction"; Keywords Reference, `*ORIENTATION`: that axis "should have a nonzero
    /// component in the direction of the normal").
    Oriented {
        basis: &'a dyn Fn([f64; 3]) -> Option<[[f64; 3]; 3]>,
        normal_axis: u8,
    },
}

/// Smallest |cos| between the surface normal and the axis named nearest to it: the axis
/// must not lie in the surface (within 0.1°, the tolerance of Abaqus's default rule).
const AXIS_OFF_SURFACE: f64 = 1.745_329_252_0e-3; // sin 0.1°

impl LayerAxes<'_> {
    /// The layer's local 1-direction (unit, in the surface) at reference point `x` with unit
    /// normal `n`.
    fn local_one(&self, x: Vector3<f64>, n: Vector3<f64>) -> Result<Vector3<f64>, LayerError> {
        let project = |a: Vector3<f64>| (a - n * n.dot(&a)).normalize();
        match self {
            LayerAxes::Default => {
                let axis = if n.x.abs() > (0.1_f64).to_radians().cos() {
                    Vector3::z()
                } else {
                    Vector3::x()
                };
                Ok(project(axis))
            }
            LayerAxes::Oriented { basis, normal_axis } => {
                let e = basis([x[0], x[1], x[2]]).ok_or(LayerError::Orientation)?;
                let i = (normal_axis.clamp(&1, &3) - 1) as usize;
                if Vector3::from(e[i]).dot(&n).abs() < AXIS_OFF_SURFACE {
                    return Err(LayerError::AxisInSurface(i as u8 + 1));
                }
                // |P a_next| ≥ |a_i · n| for orthonormal a_i, a_next: never degenerate here.
                Ok(project(Vector3::from(e[(i + 1) % 3])))
            }
        }
    }
}

/// The cord points of a `*REBAR LAYER` on a 4-node surface element (SFM3D4) with reference
/// nodal coordinates `reference`, bar area `area`, spacing `spacing` and bar angle `angle`
/// (degrees) from the layer's local 1-direction (`axes`, evaluated at each point): 2 × 2
/// Gauss points of the bilinear quadrilateral. Local 2 = n × local 1, with n the normal of
/// the node order; the bars point along a₀ = cos θ e₁ + sin θ e₂. The gradients are the
/// surface gradients ∇_S N_a = Σ_α ∂N_a/∂ξ_α G^α (G^α the dual tangent basis), so that
/// F v = v + Σ_a u_a (∇_S N_a · v) for every tangent vector v, which is all the cords need.
pub fn surface_layer_points(
    reference: &[[f64; 3]],
    area: f64,
    spacing: f64,
    angle: f64,
    axes: &LayerAxes<'_>,
) -> Result<Vec<CordPoint>, LayerError> {
    const CORNERS: [[f64; 2]; 4] = [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]];
    let g = 1.0 / 3.0_f64.sqrt();
    let mut out = Vec::with_capacity(4);
    let theta = angle.to_radians();
    for eta in [-g, g] {
        for xi in [-g, g] {
            let mut dn = [[0.0; 2]; 4];
            let mut shape = [0.0; 4];
            for (a, c) in CORNERS.iter().enumerate() {
                dn[a] = [
                    0.25 * c[0] * (1.0 + eta * c[1]),
                    0.25 * c[1] * (1.0 + xi * c[0]),
                ];
                shape[a] = 0.25 * (1.0 + xi * c[0]) * (1.0 + eta * c[1]);
            }
            let mut t1 = Vector3::zeros();
            let mut t2 = Vector3::zeros();
            let mut position = Vector3::zeros();
            for ((x, d), w) in reference.iter().zip(&dn).zip(&shape) {
                let x = Vector3::from(*x);
                t1 += x * d[0];
                t2 += x * d[1];
                position += x * *w;
            }
            let normal = t1.cross(&t2);
            let jacobian = normal.norm();
            if !(jacobian > 0.0 && jacobian.is_finite()) {
                return Err(LayerError::Jacobian(jacobian));
            }
            let n = normal / jacobian;
            let e1 = axes.local_one(position, n)?;
            let e2 = n.cross(&e1);
            let a0 = e1 * theta.cos() + e2 * theta.sin();
            // Dual basis: G^α = M⁻¹_αβ G_β with M the metric of (t1, t2).
            let (m11, m12, m22) = (t1.dot(&t1), t1.dot(&t2), t2.dot(&t2));
            let det = m11 * m22 - m12 * m12;
            let d1 = (t1 * m22 - t2 * m12) / det;
            let d2 = (t2 * m11 - t1 * m12) / det;
            let gradients = dn
                .iter()
                .map(|d| {
                    let v = d1 * d[0] + d2 * d[1];
                    [v[0], v[1], v[2]]
                })
                .collect();
            out.push(CordPoint {
                gradients,
                direction: [a0[0], a0[1], a0[2]],
                local: [[e1[0], e1[1], e1[2]], [e2[0], e2[1], e2[2]]],
                volume: area / spacing * jacobian,
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn box_nodes(shape: Shape, size: [f64; 3]) -> Vec<[f64; 3]> {
        shape
            .natural_nodes()
            .iter()
            .map(|xi| {
                [
                    0.5 * (xi[0] + 1.0) * size[0],
                    0.5 * (xi[1] + 1.0) * size[1],
                    0.5 * (xi[2] + 1.0) * size[2],
                ]
            })
            .collect()
    }

    fn layer(direction: u8, edge: u8, angle: f64) -> IsoparametricLayer {
        IsoparametricLayer {
            direction,
            edge,
            fraction: 0.25,
            angle,
        }
    }

    /// Requirement: the layer's cord points carry the layer's volume (A/s × layer area),
    /// lie in the plane the fractional distance names and point along the edge for α = 0
    /// and along the isoparametric direction for α = 90°.
    #[test]
    fn layer_geometry_in_a_box() {
        let size = [2.0, 3.0, 5.0];
        for shape in [Shape::Hex8, Shape::Hex20] {
            let x = box_nodes(shape, size);
            // Direction 2, edge 4 (nodes 2-1, along −ξ₁): the layer is ξ₃ = −1 + 2·0.25,
            // spanning X and Y: area 2 × 3.
            let points = layer(2, 4, 0.0).points(shape, &x, 0.04, 2.5).unwrap();
            assert_eq!(points.len(), 4);
            let volume: f64 = points.iter().map(|p| p.volume).sum();
            assert!((volume - 0.04 / 2.5 * 6.0).abs() < 1e-12, "{volume}");
            for p in &points {
                assert!((p.direction[0] + 1.0).abs() < 1e-12, "{:?}", p.direction);
            }
            let points = layer(2, 4, 90.0).points(shape, &x, 0.04, 2.5).unwrap();
            for p in &points {
                assert!((p.direction[1] - 1.0).abs() < 1e-12, "{:?}", p.direction);
            }
            // Direction 3, edge 1 (nodes 1-2, along ξ₁): the layer is ξ₂ = −0.5 (area 2 × 5).
            let points = layer(3, 1, 30.0).points(shape, &x, 1.0, 1.0).unwrap();
            let volume: f64 = points.iter().map(|p| p.volume).sum();
            assert!((volume - 10.0).abs() < 1e-12, "{volume}");
            // Direction 1, edge 2 (nodes 4-8, along ξ₃): the layer is ξ₂ = 1 − 2·0.25, the
            // line runs along Z and the layer extends along X (area 5 × 2).
            let points = layer(1, 2, 0.0).points(shape, &x, 1.0, 1.0).unwrap();
            let volume: f64 = points.iter().map(|p| p.volume).sum();
            assert!((volume - 10.0).abs() < 1e-12, "{volume}");
            for p in &points {
                assert!((p.direction[2] - 1.0).abs() < 1e-12, "{:?}", p.direction);
            }
        }
    }

    /// Requirement: bad layer data are errors, not panics.
    #[test]
    fn bad_layers_are_errors() {
        let x = box_nodes(Shape::Hex8, [1.0; 3]);
        assert_eq!(
            layer(4, 1, 0.0).points(Shape::Hex8, &x, 1.0, 1.0),
            Err(LayerError::Direction(4))
        );
        assert_eq!(
            layer(1, 5, 0.0).points(Shape::Hex8, &x, 1.0, 1.0),
            Err(LayerError::Edge(5))
        );
        let mut l = layer(1, 1, 0.0);
        l.fraction = 1.5;
        assert_eq!(
            l.points(Shape::Hex8, &x, 1.0, 1.0),
            Err(LayerError::Fraction(1.5))
        );
    }

    fn cords(shape: Shape) -> (Vec<[f64; 3]>, Vec<CordPoint>) {
        let x = box_nodes(shape, [1.0, 1.2, 0.9]);
        let mut x = x;
        // Distort a little so that the gradients are general.
        for (k, p) in x.iter_mut().enumerate() {
            p[0] += 0.03 * (k as f64).sin();
            p[1] += 0.02 * (k as f64).cos();
        }
        let points = layer(3, 1, 35.0).points(shape, &x, 0.3, 0.7).unwrap();
        (x, points)
    }

    fn displacement(n: usize, scale: f64) -> Vec<[f64; 3]> {
        (0..n)
            .map(|k| {
                let k = k as f64;
                [
                    scale * (0.3 * k).sin(),
                    scale * (0.7 * k).cos(),
                    scale * (1.1 * k + 0.2).sin(),
                ]
            })
            .collect()
    }

    /// A linear cord, an incompressible and a compressible hyperelastic one (moduli of the
    /// order of the linear one's, so that one tolerance fits all).
    fn laws() -> Vec<CordLaw> {
        use crate::material::cord::UniaxialStress;
        use crate::material::hyperelastic::ReducedPolynomial;
        let neo = |d1| {
            let law = ReducedPolynomial::yeoh(150.0, 20.0, 3.0, &[d1]).unwrap();
            CordLaw::Hyperelastic(UniaxialStress::new(std::sync::Arc::new(law)).unwrap())
        };
        vec![CordLaw::Linear { modulus: 1000.0 }, neo(0.0), neo(0.004)]
    }

    /// Requirement: the cord tangent is the derivative of the cord forces (finite
    /// differences, relative error < 1e-6), under finite and small kinematics, for linear
    /// and hyperelastic cords.
    #[test]
    fn tangent_matches_finite_differences() {
        for (shape, law) in [Shape::Hex8, Shape::Hex20]
            .into_iter()
            .flat_map(|s| laws().into_iter().map(move |l| (s, l)))
        {
            let law = &law;
            let (_, points) = cords(shape);
            let n = shape.node_count();
            let ndof = 3 * n;
            let u = displacement(n, 0.08);
            for kinematics in [Kinematics::Finite, Kinematics::Small] {
                let eval = |u: &[[f64; 3]], k: Option<&mut [f64]>| -> Vec<f64> {
                    let mut f = vec![0.0; ndof];
                    let mut k = k;
                    for p in &points {
                        cord_point(p, 0.3, law, u, kinematics, &mut f, k.as_deref_mut());
                    }
                    f
                };
                let mut k = vec![0.0; ndof * ndof];
                eval(&u, Some(&mut k));
                let scale = k.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
                let h = 1e-6;
                for col in 0..ndof {
                    let mut up = u.clone();
                    let mut um = u.clone();
                    up[col / 3][col % 3] += h;
                    um[col / 3][col % 3] -= h;
                    let (fp, fm) = (eval(&up, None), eval(&um, None));
                    for row in 0..ndof {
                        let fd = (fp[row] - fm[row]) / (2.0 * h);
                        let err = (fd - k[row + col * ndof]).abs();
                        assert!(
                            err < 1e-6 * scale,
                            "{shape:?} {kinematics:?} K[{row},{col}] = {} vs {fd}",
                            k[row + col * ndof]
                        );
                    }
                }
                // Symmetric (hyperelastic cord law).
                for a in 0..ndof {
                    for b in 0..ndof {
                        assert!((k[a + b * ndof] - k[b + a * ndof]).abs() < 1e-9 * scale);
                    }
                }
            }
        }
    }

    /// Requirement: the forces are the derivative of the cord energy (finite differences),
    /// for linear and hyperelastic cords.
    #[test]
    fn forces_are_the_gradient_of_the_energy() {
        for law in &laws() {
            energy_gradient(law);
        }
    }

    fn energy_gradient(law: &CordLaw) {
        let (_, points) = cords(Shape::Hex8);
        let u = displacement(8, 0.1);
        let energy = |u: &[[f64; 3]]| -> f64 {
            let mut f = vec![0.0; 24];
            points
                .iter()
                .map(|p| cord_point(p, 0.3, law, u, Kinematics::Finite, &mut f, None).energy)
                .sum()
        };
        let mut f = vec![0.0; 24];
        for p in &points {
            cord_point(p, 0.3, law, &u, Kinematics::Finite, &mut f, None);
        }
        let h = 1e-6;
        for dof in 0..24 {
            let mut up = u.clone();
            let mut um = u.clone();
            up[dof / 3][dof % 3] += h;
            um[dof / 3][dof % 3] -= h;
            let fd = (energy(&up) - energy(&um)) / (2.0 * h);
            assert!((fd - f[dof]).abs() < 1e-6 * f[dof].abs().max(1.0), "{dof}");
        }
    }

    /// Requirement: a rigid rotation leaves the cords unstrained and their angle unchanged;
    /// a stretch along the cords gives RBFOR = A E ln λ / λ.
    #[test]
    fn rotation_and_stretch() {
        let x = box_nodes(Shape::Hex8, [1.0; 3]);
        let points = layer(3, 1, 0.0).points(Shape::Hex8, &x, 0.2, 1.0).unwrap();
        let rotation = nalgebra::Rotation3::from_euler_angles(0.3, -0.4, 0.9);
        let u: Vec<[f64; 3]> = x
            .iter()
            .map(|p| {
                let v = rotation * Vector3::from(*p) - Vector3::from(*p);
                [v[0], v[1], v[2]]
            })
            .collect();
        let mut f = vec![0.0; 24];
        for p in &points {
            let r = cord_point(
                p,
                0.2,
                &CordLaw::Linear { modulus: 500.0 },
                &u,
                Kinematics::Finite,
                &mut f,
                None,
            );
            let angle = cord_angle(p, &u);
            assert!(r.force.abs() < 1e-12 && angle.abs() < 1e-9, "{r:?} {angle}");
        }
        assert!(f.iter().all(|v| v.abs() < 1e-12));
        let lambda = 1.3;
        let u: Vec<[f64; 3]> = x
            .iter()
            .map(|p| [(lambda - 1.0) * p[0], 0.0, 0.0])
            .collect();
        for p in &points {
            let r = cord_point(
                p,
                0.2,
                &CordLaw::Linear { modulus: 500.0 },
                &u,
                Kinematics::Finite,
                &mut f,
                None,
            );
            let exact = 0.2 * 500.0 * lambda.ln() / lambda;
            assert!((r.force - exact).abs() < 1e-12 * exact, "{r:?}");
            assert!((r.stretch - lambda).abs() < 1e-12);
        }
    }

    /// A cylindrical system about global Z (local 1 radial, 2 circumferential, 3 axial) at
    /// reference point x; None on the axis.
    fn cylindrical(x: [f64; 3]) -> Option<[[f64; 3]; 3]> {
        let r = (x[0] * x[0] + x[1] * x[1]).sqrt();
        (r > 1e-12).then(|| {
            let (c, s) = (x[0] / r, x[1] / r);
            [[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]]
        })
    }

    /// Requirement (Abaqus's projection rule for oriented layers): on a flat facet of a
    /// cylinder r = 2 spanning 0°–20° about Z, a cylindrical orientation with axis 1 (radial)
    /// named nearest the normal gives local 1 = the circumferential axis projected onto the
    /// facet, (−sin 10°, cos 10°, 0) at every point, local 2 = n × local 1 = Z; the axial
    /// axis named instead lies in the facet and is refused; a system undefined at a point is
    /// an error, not a NaN.
    #[test]
    fn oriented_layer_projects_the_next_axis() {
        let at = |deg: f64, z: f64| {
            let a = deg.to_radians();
            [2.0 * a.cos(), 2.0 * a.sin(), z]
        };
        let facet = [at(0.0, 0.0), at(20.0, 0.0), at(20.0, 1.0), at(0.0, 1.0)];
        let axes = LayerAxes::Oriented {
            basis: &cylindrical,
            normal_axis: 1,
        };
        let hoop = Vector3::new(-(10f64.to_radians().sin()), 10f64.to_radians().cos(), 0.0);
        for (angle, expected) in [(0.0, hoop), (90.0, Vector3::z())] {
            let points = surface_layer_points(&facet, 0.01, 0.1, angle, &axes).expect("layer");
            assert_eq!(points.len(), 4);
            for p in &points {
                let a0 = Vector3::from(p.direction);
                assert!((a0 - expected).norm() < 1e-12, "{a0:?} vs {expected:?}");
                assert!((Vector3::from(p.local[0]) - hoop).norm() < 1e-12);
                assert!((Vector3::from(p.local[1]) - Vector3::z()).norm() < 1e-12);
            }
        }
        let axial = LayerAxes::Oriented {
            basis: &cylindrical,
            normal_axis: 3,
        };
        assert_eq!(
            surface_layer_points(&facet, 0.01, 0.1, 0.0, &axial),
            Err(LayerError::AxisInSurface(3))
        );
        let undefined = |_: [f64; 3]| None;
        let nowhere = LayerAxes::Oriented {
            basis: &undefined,
            normal_axis: 1,
        };
        assert_eq!(
            surface_layer_points(&facet, 0.01, 0.1, 0.0, &nowhere),
            Err(LayerError::Orientation)
        );
        // The default directions: global X projected onto the facet is −hoop.
        let default =
            surface_layer_points(&facet, 0.01, 0.1, 0.0, &LayerAxes::Default).expect("layer");
        let projected = -hoop;
        assert!((Vector3::from(default[0].direction) - projected).norm() < 1e-12);
    }
}

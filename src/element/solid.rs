//! Isoparametric continuum elements in the total Lagrangian form (Abaqus Theory Manual,
//! "Solid isoparametric quadrilaterals and hexahedra"; Bonet & Wood, *Nonlinear Continuum
//! Mechanics for Finite Element Analysis*, 2nd ed., ch. 9).
//!
//! ```text
//! F = I + Σ_a u_a ⊗ ∇_X N_a              E = ½ (FᵀF − I)
//! f_a = Σ_q  B_aᵀ S  w_q det J₀          (δE = Σ_a B_a δu_a, Voigt 11 22 33 12 13 23)
//! K_ab = Σ_q [ B_aᵀ 𝔻 B_b + (∇N_a · S ∇N_b) I ] w_q det J₀
//! ```
//!
//! Two volume treatments:
//! - [`VolumeTreatment::Pointwise`]: the material's full stress at every point (C3D4, C3D10,
//!   C3D6, C3D15, C3D20, C3D20R; also every element whose law has no volumetric split).
//! - [`VolumeTreatment::MeanDilatation`]: the mixed Q1/P0 form of Simo, Taylor and Pister
//!   (CMAME 51, 1985), which is what Abaqus's fully integrated C3D8 ("selectively reduced
//!   integration") and the constant-pressure hybrid C3D8H amount to for a compressible law:
//!   the isochoric stress is integrated at the 2×2×2 points, the pressure is constant over the
//!   element and follows the element's volume ratio θ̄ = v/V:
//!
//! ```text
//! p̄ = −U'(θ̄),   S = S_iso + U'(θ̄) J C⁻¹
//! K += U''(θ̄)/V · G Gᵀ,   G_a = Σ_q J F⁻ᵀ ∇_X N_a w_q det J₀   (G_a = ∂v/∂u_a)
//! ```
//!
//! so that nearly incompressible rubber (K/μ in the thousands) does not lock. The tangent stays
//! symmetric (unlike F-bar), so the symmetric sparse Cholesky/LDLᵀ applies.
//!
//! Under [`Kinematics::Small`] the strain is ε = sym ∇u; the material is evaluated at the
//! stretch U = √(I + 2ε) (so that its Green strain is exactly ε), the stress is taken as the
//! Cauchy stress and there is no geometric stiffness. The volume is then integrated point by
//! point whatever the treatment (a small-strain B-bar is not implemented yet; rubber is
//! analysed with NLGEOM).

#![allow(
    clippy::needless_range_loop,
    reason = "index loops mirror the tensor index notation of the formulas above"
)]

use super::quadrature::Rule;
use super::shape::Shape;
use super::stiffness::MaterialStiffness;
use super::{
    Element, ElementError, ElementInput, ElementOutput, ElementRequest, Kinematics, PointResult,
    MAX_ELEMENT_NODES, MAX_INTEGRATION_POINTS,
};
use crate::material::kinematics::{volumetric_tangent, VOIGT};
use crate::material::{Material, MaterialInput, MaterialResponse, Outcome};
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// How the volumetric response is integrated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VolumeTreatment {
    Pointwise,
    MeanDilatation,
}

/// A continuum element: shape, quadrature rule and volume treatment.
#[derive(Clone, Debug)]
pub struct Continuum {
    name: &'static str,
    shape: Shape,
    weights: Vec<f64>,
    /// ∂N_a/∂ξ at each integration point, `[point][node]`.
    natural_gradients: Vec<Vec<[f64; 3]>>,
    /// N_a at each integration point.
    shape_values: Vec<Vec<f64>>,
    volume: VolumeTreatment,
}

/// Reference gradients and volume weights of one element at its integration points.
struct Geometry {
    /// ∇_X N_a, `[point * nodes + node]`.
    gradients: [[f64; 3]; MAX_ELEMENT_NODES * MAX_INTEGRATION_POINTS],
    /// w_q det J₀.
    volumes: [f64; MAX_INTEGRATION_POINTS],
}

impl Continuum {
    pub fn new(name: &'static str, shape: Shape, rule: Rule, volume: VolumeTreatment) -> Self {
        let n = shape.node_count();
        assert!(n <= MAX_ELEMENT_NODES && rule.len() <= MAX_INTEGRATION_POINTS);
        let mut natural_gradients = Vec::with_capacity(rule.len());
        let mut shape_values = Vec::with_capacity(rule.len());
        for &xi in &rule.points {
            let mut values = vec![0.0; n];
            let mut gradients = vec![[0.0; 3]; n];
            shape.eval(xi, &mut values, &mut gradients);
            natural_gradients.push(gradients);
            shape_values.push(values);
        }
        Continuum {
            name,
            shape,
            weights: rule.weights,
            natural_gradients,
            shape_values,
            volume,
        }
    }

    pub fn shape(&self) -> Shape {
        self.shape
    }

    pub fn volume_treatment(&self) -> VolumeTreatment {
        self.volume
    }

    /// Reference gradients ∇_X N_a at every integration point (`[point · nodes + node]`) and
    /// the point volumes w_q det J₀, for loops that keep them for a whole step (explicit
    /// dynamics).
    pub fn reference_gradients(
        &self,
        reference: &[[f64; 3]],
    ) -> Result<(Vec<[f64; 3]>, Vec<f64>), ElementError> {
        let geometry = self.geometry(reference)?;
        let points = self.weights.len();
        let n = self.shape.node_count();
        Ok((
            geometry.gradients[..points * n].to_vec(),
            geometry.volumes[..points].to_vec(),
        ))
    }

    fn geometry(&self, reference: &[[f64; 3]]) -> Result<Geometry, ElementError> {
        let mut geometry = Geometry::zeroed();
        self.fill_geometry(reference, &mut geometry)?;
        Ok(geometry)
    }

    /// [`Continuum::geometry`] into a buffer that is reused: the arrays are sized for the
    /// largest element (13 kB), so zeroing and moving a fresh one costs a C3D8 as much as
    /// its geometry.
    fn fill_geometry(
        &self,
        reference: &[[f64; 3]],
        geometry: &mut Geometry,
    ) -> Result<(), ElementError> {
        let n = self.shape.node_count();
        for (q, natural) in self.natural_gradients.iter().enumerate() {
            // J₀[i][k] = ∂X_i/∂ξ_k
            let mut jacobian = Matrix3::<f64>::zeros();
            for (x, dn) in reference.iter().zip(natural) {
                for i in 0..3 {
                    for k in 0..3 {
                        jacobian[(i, k)] += x[i] * dn[k];
                    }
                }
            }
            let det = jacobian.determinant();
            if !(det > 0.0 && det.is_finite()) {
                return Err(ElementError::ReferenceJacobian { point: q + 1, det });
            }
            let inverse_transpose = jacobian
                .try_inverse()
                .ok_or(ElementError::ReferenceJacobian { point: q + 1, det })?
                .transpose();
            for (a, dn) in natural.iter().enumerate() {
                let g = inverse_transpose * Vector3::new(dn[0], dn[1], dn[2]);
                geometry.gradients[q * n + a] = [g[0], g[1], g[2]];
            }
            geometry.volumes[q] = self.weights[q] * det;
        }
        Ok(())
    }
}

impl Geometry {
    fn zeroed() -> Self {
        Geometry {
            gradients: [[0.0; 3]; MAX_ELEMENT_NODES * MAX_INTEGRATION_POINTS],
            volumes: [0.0; MAX_INTEGRATION_POINTS],
        }
    }
}

/// Buffers of [`Element::evaluate`] kept per thread between calls: the reference geometry
/// and the material responses of the points (about 0.5 kB each).
struct EvaluationScratch {
    geometry: Geometry,
    evaluations: Vec<PointEvaluation>,
    material_stiffness: MaterialStiffness,
}

thread_local! {
    static EVALUATION_SCRATCH: std::cell::Cell<Option<Box<EvaluationScratch>>> =
        const { std::cell::Cell::new(None) };
}

impl EvaluationScratch {
    /// This thread's buffers (new ones when an evaluation that failed did not give them back).
    fn take() -> Box<Self> {
        EVALUATION_SCRATCH.take().unwrap_or_else(|| {
            Box::new(EvaluationScratch {
                geometry: Geometry::zeroed(),
                evaluations: Vec::with_capacity(MAX_INTEGRATION_POINTS),
                material_stiffness: MaterialStiffness::default(),
            })
        })
    }

    fn give_back(self: Box<Self>) {
        EVALUATION_SCRATCH.set(Some(self));
    }
}

/// H = Σ_a u_a ⊗ ∇N_a.
pub(super) fn displacement_gradient(u: &[[f64; 3]], gradients: &[[f64; 3]]) -> Matrix3<f64> {
    let mut h = Matrix3::<f64>::zeros();
    for (ua, g) in u.iter().zip(gradients) {
        for i in 0..3 {
            for k in 0..3 {
                h[(i, k)] += ua[i] * g[k];
            }
        }
    }
    h
}

/// Hooke's law σ = λ tr ε I + 2 μ ε in the small strain ε = sym H (its tangent if asked), for
/// laws linear in the Green strain under small kinematics.
pub(super) fn hooke_response(
    lambda: f64,
    mu: f64,
    h: &Matrix3<f64>,
    with_stiffness: bool,
) -> MaterialResponse {
    let strain = (h + h.transpose()) * 0.5;
    let mut response = MaterialResponse {
        stress_iso: Matrix3::identity() * (lambda * strain.trace()) + strain * (2.0 * mu),
        ..MaterialResponse::default()
    };
    response.tangent_iso = with_stiffness.then(|| {
        let mut t = Matrix6::zeros();
        for a in 0..3 {
            for b in 0..3 {
                t[(a, b)] = lambda;
            }
            t[(a, a)] += 2.0 * mu;
            t[(a + 3, a + 3)] = mu;
        }
        t
    });
    response.energy.stored = 0.5 * response.stress_iso.dot(&strain);
    response
}

/// The stretch whose Green strain is the small strain ε: U = √(I + 2ε).
pub(super) fn small_strain_stretch(h: &Matrix3<f64>) -> Matrix3<f64> {
    let strain = (h + h.transpose()) * 0.5;
    let c = Matrix3::identity() + strain * 2.0;
    symmetric_function(&c, |l| l.max(0.0).sqrt())
}

pub(crate) fn symmetric_function(a: &Matrix3<f64>, f: impl Fn(f64) -> f64) -> Matrix3<f64> {
    crate::material::eigen3::symmetric_eigen3(a).function(f)
}

/// The cofactor cof F = det F · F⁻ᵀ (defined for any F; ∂ det F/∂F = cof F).
pub(crate) fn cofactor(f: &Matrix3<f64>) -> Matrix3<f64> {
    Matrix3::new(
        f[(1, 1)] * f[(2, 2)] - f[(1, 2)] * f[(2, 1)],
        f[(1, 2)] * f[(2, 0)] - f[(1, 0)] * f[(2, 2)],
        f[(1, 0)] * f[(2, 1)] - f[(1, 1)] * f[(2, 0)],
        f[(0, 2)] * f[(2, 1)] - f[(0, 1)] * f[(2, 2)],
        f[(0, 0)] * f[(2, 2)] - f[(0, 2)] * f[(2, 0)],
        f[(0, 1)] * f[(2, 0)] - f[(0, 0)] * f[(2, 1)],
        f[(0, 1)] * f[(1, 2)] - f[(0, 2)] * f[(1, 1)],
        f[(0, 2)] * f[(1, 0)] - f[(0, 0)] * f[(1, 2)],
        f[(0, 0)] * f[(1, 1)] - f[(0, 1)] * f[(1, 0)],
    )
}

pub(crate) fn voigt(a: &Matrix3<f64>) -> [f64; 6] {
    let mut v = [0.0; 6];
    for (k, &(i, j)) in VOIGT.iter().enumerate() {
        v[k] = a[(i, j)];
    }
    v
}

/// Material point evaluation, shared by both volume treatments.
struct PointEvaluation {
    deformation: Matrix3<f64>,
    jacobian: f64,
    response: MaterialResponse,
}

impl Element for Continuum {
    fn name(&self) -> &'static str {
        self.name
    }

    fn node_count(&self) -> usize {
        self.shape.node_count()
    }

    fn integration_points(&self) -> usize {
        self.weights.len()
    }

    fn evaluate(
        &self,
        input: &ElementInput<'_>,
        material: &dyn Material,
        state_start: &[f64],
        state: &mut [f64],
        request: ElementRequest,
        out: &mut ElementOutput,
    ) -> Result<(), ElementError> {
        let with_stiffness = request.stiffness;
        let n = self.shape.node_count();
        let ndof = 3 * n;
        let points = self.weights.len();
        let state_size = material.state_layout().size();
        let mut scratch = EvaluationScratch::take();
        let EvaluationScratch {
            geometry,
            evaluations,
            material_stiffness,
        } = &mut *scratch;
        self.fill_geometry(input.reference, geometry)?;
        let geometry = &*geometry;
        let finite = input.kinematics == Kinematics::Finite;

        out.force.clear();
        out.force.resize(ndof, 0.0);
        out.stiffness.clear();
        if with_stiffness {
            out.stiffness.resize(ndof * ndof, 0.0);
        }
        out.points.clear();
        out.dt_factor = 1.0;
        out.unreliable = None;
        out.artificial_energy = 0.0;

        // Pass 1: kinematics and material at every point.
        let tangent_request = request.tangent_request();
        evaluations.clear();
        let mut current_volume = 0.0;
        let mut reference_volume = 0.0;
        for q in 0..points {
            let gradients = &geometry.gradients[q * n..(q + 1) * n];
            let h = displacement_gradient(input.displacement, gradients);
            let h0 = displacement_gradient(input.displacement_start, gradients);
            let (f, f0) = if finite {
                (Matrix3::identity() + h, Matrix3::identity() + h0)
            } else {
                (small_strain_stretch(&h), small_strain_stretch(&h0))
            };
            if let (false, Some((lambda, mu))) = (finite, material.lame_constants()) {
                // Hooke's law in the small strain: no stretch, no determinant to check.
                reference_volume += geometry.volumes[q];
                current_volume += geometry.volumes[q];
                evaluations.push(PointEvaluation {
                    deformation: Matrix3::identity(),
                    jacobian: 1.0,
                    response: hooke_response(lambda, mu, &h, with_stiffness),
                });
                continue;
            }
            let det = f.determinant();
            if !(det > 0.0 && det.is_finite()) {
                return Err(ElementError::Inverted { point: q + 1, det });
            }
            let material_input = MaterialInput {
                f0: &f0,
                f1: &f,
                dt: input.dt,
                time: input.time,
            };
            let range = q * state_size..(q + 1) * state_size;
            // The response is written in place (a move of it costs as much as its update).
            evaluations.push(PointEvaluation {
                deformation: if finite { f } else { Matrix3::identity() },
                jacobian: det,
                response: MaterialResponse::default(),
            });
            let response = &mut evaluations[q].response;
            match material.update(
                &material_input,
                &state_start[range.clone()],
                &mut state[range],
                tangent_request,
                response,
            ) {
                Outcome::Converged => {}
                Outcome::Unreliable { reason } => out.unreliable = Some(reason),
                Outcome::Failed { reason } => {
                    return Err(ElementError::Material {
                        point: q + 1,
                        reason,
                    })
                }
            }
            out.dt_factor = out.dt_factor.min(response.dt_factor);
            current_volume += det * geometry.volumes[q];
            reference_volume += geometry.volumes[q];
        }

        // The element's mean volumetric response, when the treatment and the law allow it.
        let mean = match self.volume {
            VolumeTreatment::MeanDilatation if finite => {
                let ratio = current_volume / reference_volume;
                material.volumetric_potential(ratio).map(|u| (ratio, u))
            }
            _ => None,
        };

        // Pass 2: stresses, forces and stiffness.
        material_stiffness.start(ndof);
        let mut volume_gradient = [0.0; 3 * MAX_ELEMENT_NODES];
        let mut b = [[[0.0; 3]; 6]; MAX_ELEMENT_NODES];
        for (q, eval) in evaluations.iter().enumerate() {
            let gradients = &geometry.gradients[q * n..(q + 1) * n];
            let dv = geometry.volumes[q];
            let response = &eval.response;
            let c = response.right_cauchy_green;
            let (stress, tangent) = match mean {
                Some((_, u_mean)) => {
                    let c_inv = c.try_inverse().unwrap_or_else(Matrix3::identity);
                    let stress = response.stress_iso + c_inv * (eval.jacobian * u_mean.du_dj);
                    let tangent = response
                        .tangent_iso
                        .map(|t| t + volumetric_tangent(&c, eval.jacobian, u_mean.du_dj, 0.0));
                    (stress, tangent)
                }
                None => (response.full_stress(), response.full_tangent()),
            };
            let f = eval.deformation;
            let stress_voigt = Vector6::from(voigt(&stress));

            // B_a (6 x 3): δE_KL = ½(F_iK g_L + F_iL g_K) δu_i, engineering shears.
            for (a, g) in gradients.iter().enumerate() {
                for (v, &(k, l)) in VOIGT.iter().enumerate() {
                    for i in 0..3 {
                        b[a][v][i] = if k == l {
                            f[(i, k)] * g[k]
                        } else {
                            f[(i, k)] * g[l] + f[(i, l)] * g[k]
                        };
                    }
                }
                for i in 0..3 {
                    let mut sum = 0.0;
                    for v in 0..6 {
                        sum += b[a][v][i] * stress_voigt[v];
                    }
                    out.force[3 * a + i] += sum * dv;
                }
            }

            if with_stiffness {
                let tangent: Matrix6<f64> = tangent.unwrap_or_else(Matrix6::zeros);
                material_stiffness.add_point(&b[..n], &tangent, dv);
                if finite {
                    material_stiffness.add_geometric(gradients, &stress, dv);
                }
                if mean.is_some() {
                    let f_inv_t = f
                        .try_inverse()
                        .unwrap_or_else(Matrix3::identity)
                        .transpose();
                    for (a, g) in gradients.iter().enumerate() {
                        let ga = f_inv_t * Vector3::from(*g) * (eval.jacobian * dv);
                        for i in 0..3 {
                            volume_gradient[3 * a + i] += ga[i];
                        }
                    }
                }
            }

            // Output at the point, when asked for: the logarithmic strain's
            // eigen-decomposition costs about as much as the force itself.
            if !request.point_results {
                continue;
            }
            // SENER: the mean dilatation replaces the point's volumetric energy by the
            // element's.
            let energy = match mean {
                Some((_, u_mean)) => {
                    let pointwise_volumetric = material
                        .volumetric_potential(eval.jacobian)
                        .map_or(0.0, |u| u.energy);
                    response.energy.stored - pointwise_volumetric + u_mean.energy
                }
                None => response.energy.stored,
            };
            let (cauchy, log_strain) = if finite {
                let cauchy = f * stress * f.transpose() / eval.jacobian;
                let left = f * f.transpose();
                (cauchy, symmetric_function(&left, |l| 0.5 * l.ln()))
            } else {
                let h = displacement_gradient(input.displacement, gradients);
                (stress, (h + h.transpose()) * 0.5)
            };
            out.points.push(PointResult {
                stress: voigt(&cauchy),
                log_strain: voigt(&log_strain),
                strain_energy_density: energy,
                creep_energy_increment: response.energy.creep_dissipated,
                creep_energy_density: response.energy.creep_dissipated_total,
                volume: dv,
            });
        }

        if with_stiffness {
            material_stiffness.add_to(&mut out.stiffness);
            if let Some((_, u_mean)) = mean {
                let factor = u_mean.d2u_dj2 / reference_volume;
                for col in 0..ndof {
                    for row in 0..ndof {
                        out.stiffness[row + col * ndof] +=
                            factor * volume_gradient[row] * volume_gradient[col];
                    }
                }
            }
        }
        scratch.give_back();
        Ok(())
    }

    fn node_volumes(&self, reference: &[[f64; 3]], out: &mut [f64]) -> Result<(), ElementError> {
        let geometry = self.geometry(reference)?;
        out.iter_mut().for_each(|v| *v = 0.0);
        for (q, values) in self.shape_values.iter().enumerate() {
            for (o, n) in out.iter_mut().zip(values) {
                *o += n * geometry.volumes[q];
            }
        }
        Ok(())
    }

    fn consistent_mass(&self, reference: &[[f64; 3]], out: &mut [f64]) -> Result<(), ElementError> {
        super::mass::consistent_mass(self.shape, reference, out)
    }

    fn second_order(&self) -> bool {
        super::mass::second_order(self.shape)
    }

    /// v = Σ_q det F_q w_q det J₀ and ∂v/∂u_a = Σ_q cof(F_q) ∇_X N_a w_q det J₀, point by
    /// point whatever the volume treatment (the mean-dilatation volume is the same sum).
    fn volume_gradient(
        &self,
        reference: &[[f64; 3]],
        displacement: &[[f64; 3]],
        gradient: &mut [f64],
    ) -> Result<Option<f64>, ElementError> {
        let n = self.shape.node_count();
        let geometry = self.geometry(reference)?;
        gradient[..3 * n].iter_mut().for_each(|g| *g = 0.0);
        let mut volume = 0.0;
        for q in 0..self.weights.len() {
            let gradients = &geometry.gradients[q * n..(q + 1) * n];
            let f = Matrix3::identity() + displacement_gradient(displacement, gradients);
            let det = f.determinant();
            if !(det > 0.0 && det.is_finite()) {
                return Err(ElementError::Inverted { point: q + 1, det });
            }
            let dv = geometry.volumes[q];
            volume += det * dv;
            let cof = cofactor(&f) * dv;
            for (a, g) in gradients.iter().enumerate() {
                let ga = cof * Vector3::from(*g);
                for i in 0..3 {
                    gradient[3 * a + i] += ga[i];
                }
            }
        }
        Ok(Some(volume))
    }

    fn lumped_mass(&self, reference: &[[f64; 3]], out: &mut [f64]) -> Result<(), ElementError> {
        self.node_volumes(reference, out)?;
        if out.iter().all(|&v| v > 0.0) {
            return Ok(());
        }
        // HRZ: diagonal of the consistent mass, scaled so that the element keeps its mass.
        let geometry = self.geometry(reference)?;
        let volume: f64 = geometry.volumes.iter().sum();
        out.iter_mut().for_each(|v| *v = 0.0);
        for (q, values) in self.shape_values.iter().enumerate() {
            for (o, n) in out.iter_mut().zip(values) {
                *o += n * n * geometry.volumes[q];
            }
        }
        let diagonal: f64 = out.iter().sum();
        out.iter_mut().for_each(|v| *v *= volume / diagonal);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::element::quadrature;
    use crate::element::test_support::{evaluate, rubber};
    use crate::material::hyperelastic::StVenantKirchhoff;

    fn unit_cube() -> Vec<[f64; 3]> {
        Shape::Hex8
            .natural_nodes()
            .iter()
            .map(|x| [0.5 * (x[0] + 1.0), 0.5 * (x[1] + 1.0), 0.5 * (x[2] + 1.0)])
            .collect()
    }

    /// A distorted reference element, so that tests do not pass by symmetry.
    fn distorted(shape: Shape) -> Vec<[f64; 3]> {
        shape
            .natural_nodes()
            .iter()
            .map(|x| {
                [
                    1.1 * x[0] + 0.1 * x[1] + 0.05 * x[2] * x[0] + 0.3,
                    0.9 * x[1] + 0.08 * x[0] * x[1] - 0.04 * x[2],
                    1.2 * x[2] + 0.06 * x[0] + 0.03 * x[1] * x[2],
                ]
            })
            .collect()
    }

    fn elements() -> Vec<Continuum> {
        vec![
            Continuum::new(
                "C3D8",
                Shape::Hex8,
                quadrature::hexahedron(2),
                VolumeTreatment::MeanDilatation,
            ),
            Continuum::new(
                "C3D8-full",
                Shape::Hex8,
                quadrature::hexahedron(2),
                VolumeTreatment::Pointwise,
            ),
            Continuum::new(
                "C3D4",
                Shape::Tet4,
                quadrature::tetrahedron(1),
                VolumeTreatment::Pointwise,
            ),
            Continuum::new(
                "C3D10",
                Shape::Tet10,
                quadrature::tetrahedron(4),
                VolumeTreatment::Pointwise,
            ),
            Continuum::new(
                "C3D6",
                Shape::Wedge6,
                quadrature::wedge(1, 2),
                VolumeTreatment::Pointwise,
            ),
            Continuum::new(
                "C3D15",
                Shape::Wedge15,
                quadrature::wedge(3, 3),
                VolumeTreatment::Pointwise,
            ),
            Continuum::new(
                "C3D20",
                Shape::Hex20,
                quadrature::hexahedron(3),
                VolumeTreatment::Pointwise,
            ),
            Continuum::new(
                "C3D20R",
                Shape::Hex20,
                quadrature::hexahedron(2),
                VolumeTreatment::Pointwise,
            ),
        ]
    }

    /// Requirement: the tangent is the derivative of the internal force (central FD, relative
    /// error < 1e-6) for every element, both volume treatments and both kinematics.
    #[test]
    fn tangent_matches_finite_difference_of_internal_force() {
        let material = rubber();
        for element in elements() {
            let reference = distorted(element.shape());
            for kinematics in [Kinematics::Finite, Kinematics::Small] {
                let u: Vec<[f64; 3]> = reference
                    .iter()
                    .enumerate()
                    .map(|(a, x)| {
                        let s = a as f64;
                        [
                            0.05 * x[1] + 0.01 * (s * 0.7).sin(),
                            -0.04 * x[0] + 0.02 * x[2] + 0.01 * (s * 1.3).cos(),
                            0.08 * x[2] - 0.01 * (s * 0.4).sin(),
                        ]
                    })
                    .collect();
                let out = evaluate(&element, &reference, &u, &material, kinematics);
                let ndof = 3 * u.len();
                let h = 1e-6;
                let mut worst: f64 = 0.0;
                let scale = out.stiffness.iter().fold(0.0f64, |m, k| m.max(k.abs()));
                for col in 0..ndof {
                    let mut up = u.clone();
                    let mut down = u.clone();
                    up[col / 3][col % 3] += h;
                    down[col / 3][col % 3] -= h;
                    let fp = evaluate(&element, &reference, &up, &material, kinematics).force;
                    let fm = evaluate(&element, &reference, &down, &material, kinematics).force;
                    for row in 0..ndof {
                        let fd = (fp[row] - fm[row]) / (2.0 * h);
                        worst = worst.max((fd - out.stiffness[row + col * ndof]).abs() / scale);
                    }
                }
                assert!(
                    worst < 1e-6,
                    "{} {kinematics:?}: tangent error {worst:e}",
                    element.name()
                );
                // Symmetry (the symmetric solvers rely on it).
                for col in 0..ndof {
                    for row in 0..col {
                        let (a, b) = (
                            out.stiffness[row + col * ndof],
                            out.stiffness[col + row * ndof],
                        );
                        assert!(
                            (a - b).abs() <= 1e-9 * scale,
                            "{} asymmetric",
                            element.name()
                        );
                    }
                }
            }
        }
    }

    /// Requirement (patch test): a homogeneous deformation X ↦ F X gives zero residual at the
    /// interior of a patch and, on one element, the exact homogeneous stress at every point.
    #[test]
    fn homogeneous_deformation_gives_exact_stress_in_every_element() {
        let material = rubber();
        let f = Matrix3::new(1.2, 0.1, 0.0, 0.05, 0.9, 0.02, 0.0, -0.03, 1.1);
        let mut expected = MaterialResponse::default();
        material.update(
            &MaterialInput {
                f0: &Matrix3::identity(),
                f1: &f,
                dt: 1.0,
                time: 1.0,
            },
            &[],
            &mut [],
            crate::material::TangentRequest::None,
            &mut expected,
        );
        let s = expected.full_stress();
        let cauchy = voigt(&(f * s * f.transpose() / f.determinant()));
        for element in elements() {
            let reference = distorted(element.shape());
            let u: Vec<[f64; 3]> = reference
                .iter()
                .map(|x| {
                    let y = f * Vector3::from(*x) - Vector3::from(*x);
                    [y[0], y[1], y[2]]
                })
                .collect();
            let out = evaluate(&element, &reference, &u, &material, Kinematics::Finite);
            for p in &out.points {
                for k in 0..6 {
                    assert!(
                        (p.stress[k] - cauchy[k]).abs() < 1e-10,
                        "{}: S{k} {} vs {}",
                        element.name(),
                        p.stress[k],
                        cauchy[k]
                    );
                }
            }
            // Internal forces of a homogeneous stress sum to zero (equilibrium of the element).
            for i in 0..3 {
                let sum: f64 = (0..u.len()).map(|a| out.force[3 * a + i]).sum();
                assert!(sum.abs() < 1e-10, "{}: net force {sum:e}", element.name());
            }
        }
    }

    /// Requirement (patch test, multi-element): a 2x2x2 patch of distorted C3D8 under a
    /// linear displacement field has zero residual at the interior node.
    #[test]
    fn interior_node_of_a_distorted_patch_is_in_equilibrium() {
        let material = rubber();
        let element = &elements()[0];
        // 3 x 3 x 3 grid with the centre node moved off-centre.
        let mut grid = vec![[0.0; 3]; 27];
        for k in 0..3 {
            for j in 0..3 {
                for i in 0..3 {
                    grid[i + 3 * j + 9 * k] = [i as f64, j as f64, k as f64];
                }
            }
        }
        grid[13] = [1.15, 0.9, 1.1];
        let f = Matrix3::new(1.1, 0.05, 0.0, 0.0, 0.95, 0.1, 0.02, 0.0, 1.05);
        let mut residual = [0.0; 3];
        for (ek, ej, ei) in (0..8).map(|e| (e / 4, (e / 2) % 2, e % 2)) {
            let corner =
                |di: usize, dj: usize, dk: usize| (ei + di) + 3 * (ej + dj) + 9 * (ek + dk);
            let nodes = [
                corner(0, 0, 0),
                corner(1, 0, 0),
                corner(1, 1, 0),
                corner(0, 1, 0),
                corner(0, 0, 1),
                corner(1, 0, 1),
                corner(1, 1, 1),
                corner(0, 1, 1),
            ];
            let reference: Vec<[f64; 3]> = nodes.iter().map(|&n| grid[n]).collect();
            let u: Vec<[f64; 3]> = reference
                .iter()
                .map(|x| {
                    let y = f * Vector3::from(*x) - Vector3::from(*x);
                    [y[0], y[1], y[2]]
                })
                .collect();
            let out = evaluate(element, &reference, &u, &material, Kinematics::Finite);
            for (a, &node) in nodes.iter().enumerate() {
                if node == 13 {
                    for i in 0..3 {
                        residual[i] += out.force[3 * a + i];
                    }
                }
            }
        }
        for r in residual {
            assert!(r.abs() < 1e-10, "interior residual {r:e}");
        }
    }

    /// Requirement (objectivity): a rigid rotation superposed on a stretch rotates the Cauchy
    /// stress and leaves the strain energy unchanged.
    #[test]
    fn superposed_rotation_rotates_the_stress() {
        let material = rubber();
        let stretch = Matrix3::new(1.3, 0.05, 0.0, 0.05, 0.85, 0.0, 0.0, 0.0, 1.0);
        let rotation = *nalgebra::Rotation3::from_euler_angles(0.4, -0.7, 1.1).matrix();
        for element in elements() {
            let reference = distorted(element.shape());
            let displaced = |f: Matrix3<f64>| -> Vec<[f64; 3]> {
                reference
                    .iter()
                    .map(|x| {
                        let y = f * Vector3::from(*x) - Vector3::from(*x);
                        [y[0], y[1], y[2]]
                    })
                    .collect()
            };
            let plain = evaluate(
                &element,
                &reference,
                &displaced(stretch),
                &material,
                Kinematics::Finite,
            );
            let rotated = evaluate(
                &element,
                &reference,
                &displaced(rotation * stretch),
                &material,
                Kinematics::Finite,
            );
            for (p, r) in plain.points.iter().zip(&rotated.points) {
                let to_matrix = |v: &[f64; 6]| {
                    Matrix3::new(v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2])
                };
                let expected = rotation * to_matrix(&p.stress) * rotation.transpose();
                assert!((expected - to_matrix(&r.stress)).norm() < 1e-10);
                assert!((p.strain_energy_density - r.strain_energy_density).abs() < 1e-12);
            }
        }
    }

    /// Requirement: under small kinematics a linear elastic element reproduces Hooke's law
    /// exactly (σ = λ tr ε I + 2 μ ε), whatever the size of ε.
    #[test]
    fn small_kinematics_is_hookes_law() {
        let material = StVenantKirchhoff::new(210_000.0, 0.3).unwrap();
        let (lambda, mu) = (material.lame_lambda, material.shear_modulus);
        let element = &elements()[1];
        let reference = unit_cube();
        let grad = Matrix3::new(0.01, 0.002, 0.0, 0.004, -0.003, 0.001, 0.0, 0.002, 0.005);
        let u: Vec<[f64; 3]> = reference
            .iter()
            .map(|x| {
                let y = grad * Vector3::from(*x);
                [y[0], y[1], y[2]]
            })
            .collect();
        let out = evaluate(element, &reference, &u, &material, Kinematics::Small);
        let eps = (grad + grad.transpose()) * 0.5;
        let sigma = voigt(&(Matrix3::identity() * (lambda * eps.trace()) + eps * (2.0 * mu)));
        for p in &out.points {
            for k in 0..6 {
                assert!((p.stress[k] - sigma[k]).abs() < 1e-9 * sigma[0].abs());
            }
        }
    }

    /// Requirement: an inverted reference element is reported, not evaluated.
    #[test]
    fn inverted_reference_element_is_an_error() {
        let element = &elements()[0];
        let mut reference = unit_cube();
        reference.swap(0, 1);
        reference.swap(2, 3);
        reference.swap(4, 5);
        reference.swap(6, 7);
        let u = vec![[0.0; 3]; 8];
        let zero = u.clone();
        let mut out = ElementOutput::default();
        let input = ElementInput {
            reference: &reference,
            displacement_start: &zero,
            displacement: &u,
            dt: 1.0,
            time: 1.0,
            kinematics: Kinematics::Finite,
        };
        let err = element
            .compute(&input, &rubber(), &[], &mut [], true, &mut out)
            .unwrap_err();
        assert!(
            matches!(err, ElementError::ReferenceJacobian { .. }),
            "{err}"
        );
    }

    /// Requirement: the node volumes sum to the element volume and are exact for a cube.
    #[test]
    fn node_volumes_sum_to_the_element_volume() {
        for element in elements() {
            let reference: Vec<[f64; 3]> = element
                .shape()
                .natural_nodes()
                .iter()
                .map(|x| [2.0 * x[0], 3.0 * x[1], 0.5 * x[2]])
                .collect();
            let natural_volume = match element.shape() {
                Shape::Hex8 | Shape::Hex20 => 8.0,
                Shape::Tet4 | Shape::Tet10 => 1.0 / 6.0,
                Shape::Wedge6 | Shape::Wedge15 => 1.0,
            };
            let v = element.volume(&reference).unwrap();
            assert!(
                (v - 3.0 * natural_volume).abs() < 1e-12,
                "{}: {v}",
                element.name()
            );
        }
    }

    /// Requirement: lumped masses are positive and keep the element's mass, for every
    /// element including the quadratic ones (whose row sums have negative corners).
    #[test]
    fn lumped_masses_are_positive_and_sum_to_the_volume() {
        for element in elements() {
            let reference = distorted(element.shape());
            let n = element.node_count();
            let mut m = vec![0.0; n];
            element.lumped_mass(&reference, &mut m).unwrap();
            let v = element.volume(&reference).unwrap();
            assert!(m.iter().all(|&x| x > 0.0), "{}: {m:?}", element.name());
            let sum: f64 = m.iter().sum();
            assert!(
                (sum - v).abs() < 1e-12 * v,
                "{}: {sum} vs {v}",
                element.name()
            );
        }
    }
}

//! C3D8R: the 8-node brick with one-point (reduced) integration and stiffness hourglass
//! control, total Lagrangian.
//!
//! # Centroid part: the uniform strain formulation
//!
//! Abaqus's first-order reduced-integration elements do not sample the gradient at the Gauss
//! point but use its element average, the "uniform strain formulation" of Flanagan and
//! Belytschko (IJNME 17, 1981; Abaqus Theory Manual, "Solid isoparametric quadrilaterals and
//! hexahedra"), so that they pass the patch test when skewed. In the total Lagrangian form the
//! average is taken on the reference configuration, once per element:
//!
//! ```text
//! b̄_a = (1/V) ∫_V ∇_X N_a dV,    F̄ = I + Σ_a u_a ⊗ b̄_a   (= the volume average of F)
//! f_a = V B̄_aᵀ S(F̄),            K_ab = V [ B̄_aᵀ 𝔻 B̄_b + (b̄_a · S b̄_b) I ]
//! ```
//!
//! (B̄_a as in [`solid`](super::solid), built from F̄ and b̄_a). `∫ ∇N_a dV` and V are
//! polynomials of degree ≤ 3 per natural coordinate, so the 2×2×2 Gauss rule integrates them
//! exactly. The element's single material point sits at the centroid with weight 8 (all of V);
//! its J̄ = det F̄ is already constant over the element, so nearly incompressible laws do not
//! lock the volume (the element is not hybrid: a fully incompressible law needs C3D8RH).
//!
//! # Hourglass control
//!
//! One point sees only F̄; per displacement component, 4 of the 8 nodal patterns — the
//! hourglass modes — produce no F̄. With the base vectors of Flanagan & Belytschko,
//! Γ_α = (ηζ, ξζ, ξη, ξηζ) evaluated at the nodes, the hourglass shape vectors
//!
//! ```text
//! g_α = Γ_α − Σ_i (Γ_α · X_i) b̄_i          (FB's γ_α = g_α / 8)
//! ```
//!
//! are orthogonal to every linear field on any trilinear element (b̄_i · X_j = δ_ij and
//! Σ_a b̄_a = 0), so constant-strain states and rigid motions carry no hourglass force and the
//! patch test holds. The control is an energy:
//!
//! ```text
//! q_α = Σ_a g_αa u_a  (a vector: one hourglass amplitude per direction)
//! W_hg = ½ k Σ_α |q_α|²,    f_a = k Σ_α g_αa q_α,    K_ab = k (Σ_α g_αa g_αb) I
//! k = r μ₀ Σ_a |B_a|² / V,   B_a = ∫ ∇_X N_a dV = V b̄_a
//! ```
//!
//! linear in u, so the tangent is exact, constant and symmetric. The stiffness is the
//! "total stiffness" form, proportional to the initial shear modulus μ₀
//! ([`Material::initial_moduli`]) as Abaqus documents it (Analysis User's Guide, "Section
//! controls": the default hourglass stiffness is scaled from the initial shear modulus G, and
//! `*HOURGLASS STIFFNESS` takes r_F G when no G is defined, e.g. for a UMAT). The geometric
//! factor Σ|B_a|²/V is the one of Flanagan & Belytschko (1981) and Belytschko, Ong, Liu &
//! Kennedy (CMAME 43, 1984); CalculiX uses it for its C3D8R (`shape8hr.f`, `hgstiffness.f`:
//! k = 0.0005 · elas(1) · Σ|B|²/V, elas(1) = E for isotropic elasticity). The scale
//! r = [`DEFAULT_HOURGLASS_SCALE`] = 0.005 is the default that `shape8hr.f` attributes to
//! Abaqus ("in ABAQUS, a 0.005 is used as default value"); the Abaqus pages read give the form
//! r_F G but neither the number nor how Abaqus turns r_F G into element forces, so the
//! absolute hourglass stiffness may differ from Abaqus's. For a cube of side L and u_x = A·ξη
//! at the nodes (the in-plane bending pattern), W_hg = 48 r μ₀ L A², i.e. 24 r = 12 % of
//! that mode's physical bending energy 2 μ₀ L A² (incompressible, E = 3μ₀). Coarse meshes are
//! therefore soft in bending, as with Abaqus's total-stiffness control.
//!
//! # Objectivity and limits
//!
//! Since g_α ⊥ X, q_α = Σ_a g_αa x_a: a superposed rigid motion x ↦ R x + c maps q_α ↦ R q_α,
//! so W_hg is invariant and the hourglass forces rotate with the element even for large
//! rotations of a deformed, hourglassed element — the total (not incremental) form needs no
//! co-rotational frame. Its limits:
//! - The stiffness is fixed on the reference configuration: it does not follow the element's
//!   current shape (a stretched element resists the same nodal pattern with the same k; the
//!   hourglass amplitude is not pulled back by F̄) nor the material's current stiffness
//!   (stiffening rubber, softening, viscous relaxation): μ₀ only.
//! - It is isotropic in the hourglass direction and mode, not the "enhanced" (assumed strain,
//!   physically derived) control that Abaqus/Standard offers (`*SECTION CONTROLS,
//!   HOURGLASS=ENHANCED`), which makes bending of coarse meshes nearly exact: here bending with
//!   one element through the thickness is much too soft; use several.
//! - W_hg is reported as [`ElementOutput::artificial_energy`] (the element's ALLAE); it is
//!   recoverable energy stored in the control, not part of the material's SENER.
//!
//! Under [`Kinematics::Small`] the centroid part follows [`solid`](super::solid) (strain sym ∇̄u,
//! no geometric stiffness) and the hourglass part is unchanged (it is linear anyway).

#![allow(
    clippy::needless_range_loop,
    reason = "index loops mirror the tensor index notation of the formulas above"
)]

use super::quadrature;
use super::shape::Shape;
use super::solid::{
    cofactor, displacement_gradient, hooke_response, small_strain_stretch, symmetric_function,
    voigt,
};
use super::{
    Element, ElementError, ElementInput, ElementOutput, ElementRequest, Kinematics, PointResult,
};
use crate::material::kinematics::VOIGT;
use crate::material::{Material, MaterialInput, MaterialResponse, Outcome};
use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

/// Abaqus's default hourglass scale factor r_F for the displacement degrees of freedom of
/// solid elements (the hourglass stiffness is r_F times the initial shear modulus, times the
/// geometric factor Σ|B_a|²/V).
pub const DEFAULT_HOURGLASS_SCALE: f64 = 0.005;

const NODES: usize = 8;
const DOFS: usize = 3 * NODES;
const MODES: usize = 4;

/// The one-point brick with hourglass control.
#[derive(Clone, Debug)]
pub struct ReducedHex {
    name: &'static str,
    hourglass_scale: f64,
    /// Γ_α at the nodes: ηζ, ξζ, ξη, ξηζ.
    base: [[f64; NODES]; MODES],
    /// ∂N_a/∂ξ at the 2×2×2 Gauss points (exact integration of B_a, V and ∫N_a dV).
    natural_gradients: Vec<[[f64; 3]; NODES]>,
    shape_values: Vec<[f64; NODES]>,
    weights: Vec<f64>,
    /// ∂N_a/∂ξ at the centroid (the Jacobian check of the integration point).
    centroid_gradients: [[f64; 3]; NODES],
}

/// Reference quantities of one element.
#[derive(Clone, Debug)]
struct Geometry {
    volume: f64,
    /// b̄_a = (1/V) ∫ ∇_X N_a dV.
    gradients: [[f64; 3]; NODES],
    /// Hourglass shape vectors g_α, `[α][a]`.
    hourglass: [[f64; NODES]; MODES],
    /// Σ_a |B_a|² / V (a length).
    gradient_factor: f64,
}

impl ReducedHex {
    /// The element with Abaqus's default hourglass scale.
    pub fn new(name: &'static str) -> Self {
        Self::with_hourglass_scale(name, DEFAULT_HOURGLASS_SCALE)
    }

    /// The element with hourglass stiffness `scale · μ₀ · Σ|B_a|²/V` (0 switches the control
    /// off, leaving the 12 hourglass modes free).
    pub fn with_hourglass_scale(name: &'static str, scale: f64) -> Self {
        let nodes = Shape::Hex8.natural_nodes();
        let mut base = [[0.0; NODES]; MODES];
        for (a, x) in nodes.iter().enumerate() {
            base[0][a] = x[1] * x[2];
            base[1][a] = x[0] * x[2];
            base[2][a] = x[0] * x[1];
            base[3][a] = x[0] * x[1] * x[2];
        }
        let eval = |xi: [f64; 3]| {
            let mut n = [0.0; NODES];
            let mut dn = [[0.0; 3]; NODES];
            Shape::Hex8.eval(xi, &mut n, &mut dn);
            (n, dn)
        };
        let rule = quadrature::hexahedron(2);
        let (shape_values, natural_gradients) = rule.points.iter().map(|&xi| eval(xi)).unzip();
        ReducedHex {
            name,
            hourglass_scale: scale,
            base,
            natural_gradients,
            shape_values,
            weights: rule.weights,
            centroid_gradients: eval([0.0; 3]).1,
        }
    }

    pub fn hourglass_scale(&self) -> f64 {
        self.hourglass_scale
    }

    fn geometry(&self, reference: &[[f64; 3]]) -> Result<Geometry, ElementError> {
        let jacobian = |natural: &[[f64; 3]; NODES]| {
            // J₀[i][k] = ∂X_i/∂ξ_k
            let mut j = Matrix3::<f64>::zeros();
            for (x, dn) in reference.iter().zip(natural) {
                for i in 0..3 {
                    for k in 0..3 {
                        j[(i, k)] += x[i] * dn[k];
                    }
                }
            }
            j
        };
        // The integration point is the centroid; the sampling points of the averages must not
        // be inverted either (a corner folded over makes the averages meaningless).
        let mut worst = jacobian(&self.centroid_gradients).determinant();
        let mut integrals = [[0.0; 3]; NODES];
        let mut volume = 0.0;
        for (natural, w) in self.natural_gradients.iter().zip(&self.weights) {
            let j = jacobian(natural);
            let det = j.determinant();
            worst = worst.min(det);
            // ∇_X N_a det J = cof(J) ∇_ξ N_a, with cof(J) = det J · J⁻ᵀ.
            let Some(inverse) = j.try_inverse() else {
                worst = worst.min(0.0);
                continue;
            };
            let cofactor = inverse.transpose() * det;
            for (a, dn) in natural.iter().enumerate() {
                let g = cofactor * Vector3::from(*dn) * *w;
                for i in 0..3 {
                    integrals[a][i] += g[i];
                }
            }
            volume += w * det;
        }
        if !(worst > 0.0 && worst.is_finite() && volume > 0.0) {
            return Err(ElementError::ReferenceJacobian {
                point: 1,
                det: worst,
            });
        }
        let mut gradients = [[0.0; 3]; NODES];
        let mut gradient_factor = 0.0;
        for a in 0..NODES {
            for i in 0..3 {
                gradients[a][i] = integrals[a][i] / volume;
                gradient_factor += integrals[a][i] * integrals[a][i];
            }
        }
        gradient_factor /= volume;
        // g_α = Γ_α − Σ_i (Γ_α · X_i) b̄_i
        let mut hourglass = self.base;
        for (g, base) in hourglass.iter_mut().zip(&self.base) {
            for i in 0..3 {
                let projection: f64 = (0..NODES).map(|a| base[a] * reference[a][i]).sum();
                for a in 0..NODES {
                    g[a] -= projection * gradients[a][i];
                }
            }
        }
        Ok(Geometry {
            volume,
            gradients,
            hourglass,
            gradient_factor,
        })
    }

    /// Hourglass stiffness k of one element.
    fn hourglass_stiffness(&self, geometry: &Geometry, material: &dyn Material) -> f64 {
        let (mu0, _) = material.initial_moduli();
        let mu0 = if mu0.is_finite() { mu0.max(0.0) } else { 0.0 };
        self.hourglass_scale * mu0 * geometry.gradient_factor
    }
}

impl Element for ReducedHex {
    fn name(&self) -> &'static str {
        self.name
    }

    fn node_count(&self) -> usize {
        NODES
    }

    fn integration_points(&self) -> usize {
        1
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
        let geometry = self.geometry(input.reference)?;
        let finite = input.kinematics == Kinematics::Finite;
        let volume = geometry.volume;
        let gradients = &geometry.gradients;

        out.force.clear();
        out.force.resize(DOFS, 0.0);
        out.stiffness.clear();
        if with_stiffness {
            out.stiffness.resize(DOFS * DOFS, 0.0);
        }
        out.points.clear();
        out.dt_factor = 1.0;
        out.unreliable = None;
        out.artificial_energy = 0.0;

        // The centroid point: kinematics and material.
        let h = displacement_gradient(input.displacement, gradients);
        let h0 = displacement_gradient(input.displacement_start, gradients);
        let (response, f, jacobian) = match (finite, material.lame_constants()) {
            (false, Some((lambda, mu))) => (
                hooke_response(lambda, mu, &h, with_stiffness),
                Matrix3::identity(),
                1.0,
            ),
            _ => {
                let (f, f0) = if finite {
                    (Matrix3::identity() + h, Matrix3::identity() + h0)
                } else {
                    (small_strain_stretch(&h), small_strain_stretch(&h0))
                };
                let det = f.determinant();
                if !(det > 0.0 && det.is_finite()) {
                    return Err(ElementError::Inverted { point: 1, det });
                }
                let tangent_request = request.tangent_request();
                let mut response = MaterialResponse::default();
                let material_input = MaterialInput {
                    f0: &f0,
                    f1: &f,
                    dt: input.dt,
                    time: input.time,
                };
                match material.update(
                    &material_input,
                    state_start,
                    state,
                    tangent_request,
                    &mut response,
                ) {
                    Outcome::Converged => {}
                    Outcome::Unreliable { reason } => out.unreliable = Some(reason),
                    Outcome::Failed { reason } => {
                        return Err(ElementError::Material { point: 1, reason })
                    }
                }
                out.dt_factor = response.dt_factor;
                let deformation = if finite { f } else { Matrix3::identity() };
                (response, deformation, det)
            }
        };
        let stress = response.full_stress();
        let stress_voigt = Vector6::from(voigt(&stress));

        // B̄_a (6 x 3): δĒ_KL = ½(F̄_iK b̄_L + F̄_iL b̄_K) δu_i, engineering shears.
        let mut b = [[[0.0; 3]; 6]; NODES];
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
                out.force[3 * a + i] += sum * volume;
            }
        }
        if with_stiffness {
            let tangent: Matrix6<f64> = response.full_tangent().unwrap_or_else(Matrix6::zeros);
            let mut db = [[[0.0; 3]; 6]; NODES];
            for bb in 0..NODES {
                for v in 0..6 {
                    for j in 0..3 {
                        let mut sum = 0.0;
                        for w in 0..6 {
                            sum += tangent[(v, w)] * b[bb][w][j];
                        }
                        db[bb][v][j] = sum * volume;
                    }
                }
            }
            for bb in 0..NODES {
                let sgb = stress * Vector3::from(gradients[bb]);
                for a in 0..NODES {
                    let geometric = if finite {
                        Vector3::from(gradients[a]).dot(&sgb) * volume
                    } else {
                        0.0
                    };
                    for j in 0..3 {
                        let col = (3 * bb + j) * DOFS;
                        for i in 0..3 {
                            let mut sum = 0.0;
                            for v in 0..6 {
                                sum += b[a][v][i] * db[bb][v][j];
                            }
                            if i == j {
                                sum += geometric;
                            }
                            out.stiffness[col + 3 * a + i] += sum;
                        }
                    }
                }
            }
        }

        // Hourglass control: W = ½ k Σ_α |q_α|², q_α = Σ_a g_αa u_a.
        let k = self.hourglass_stiffness(&geometry, material);
        if k > 0.0 {
            let mut energy = 0.0;
            for g in &geometry.hourglass {
                let mut q = [0.0; 3];
                for (ga, ua) in g.iter().zip(input.displacement) {
                    for i in 0..3 {
                        q[i] += ga * ua[i];
                    }
                }
                energy += 0.5 * k * (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
                for a in 0..NODES {
                    for i in 0..3 {
                        out.force[3 * a + i] += k * g[a] * q[i];
                    }
                }
                if with_stiffness {
                    for bb in 0..NODES {
                        for a in 0..NODES {
                            let kab = k * g[a] * g[bb];
                            for i in 0..3 {
                                out.stiffness[(3 * bb + i) * DOFS + 3 * a + i] += kab;
                            }
                        }
                    }
                }
            }
            out.artificial_energy = energy;
        }

        // Output at the centroid, when asked for.
        if !request.point_results {
            return Ok(());
        }
        let (cauchy, log_strain) = if finite {
            let cauchy = f * stress * f.transpose() / jacobian;
            (
                cauchy,
                symmetric_function(&(f * f.transpose()), |l| 0.5 * l.ln()),
            )
        } else {
            (stress, (h + h.transpose()) * 0.5)
        };
        out.points.push(PointResult {
            stress: voigt(&cauchy),
            log_strain: voigt(&log_strain),
            strain_energy_density: response.energy.stored,
            creep_energy_increment: response.energy.creep_dissipated,
            creep_energy_density: response.energy.creep_dissipated_total,
            volume,
        });
        Ok(())
    }

    /// The consistent mass of the 8-node brick, fully integrated (the one-point rule of the
    /// stiffness would make it rank-deficient).
    fn consistent_mass(&self, reference: &[[f64; 3]], out: &mut [f64]) -> Result<(), ElementError> {
        super::mass::consistent_mass(Shape::Hex8, reference, out)
    }

    fn second_order(&self) -> bool {
        false
    }

    fn node_volumes(&self, reference: &[[f64; 3]], out: &mut [f64]) -> Result<(), ElementError> {
        // Checks the element like `compute` does.
        self.geometry(reference)?;
        out.iter_mut().for_each(|v| *v = 0.0);
        for ((natural, values), w) in self
            .natural_gradients
            .iter()
            .zip(&self.shape_values)
            .zip(&self.weights)
        {
            let mut j = Matrix3::<f64>::zeros();
            for (x, dn) in reference.iter().zip(natural) {
                for i in 0..3 {
                    for k in 0..3 {
                        j[(i, k)] += x[i] * dn[k];
                    }
                }
            }
            let dv = w * j.determinant();
            for (o, n) in out.iter_mut().zip(values) {
                *o += n * dv;
            }
        }
        Ok(())
    }

    fn volume(&self, reference: &[[f64; 3]]) -> Result<f64, ElementError> {
        Ok(self.geometry(reference)?.volume)
    }

    /// v = V det F̄ and ∂v/∂u_a = V cof(F̄) b̄_a: the uniform-strain element's volume is the
    /// exact volume of its current shape (Flanagan & Belytschko 1981).
    fn volume_gradient(
        &self,
        reference: &[[f64; 3]],
        displacement: &[[f64; 3]],
        gradient: &mut [f64],
    ) -> Result<Option<f64>, ElementError> {
        let geometry = self.geometry(reference)?;
        let f = Matrix3::identity() + displacement_gradient(displacement, &geometry.gradients);
        let det = f.determinant();
        if !(det > 0.0 && det.is_finite()) {
            return Err(ElementError::Inverted { point: 1, det });
        }
        let cof = cofactor(&f) * geometry.volume;
        for (a, g) in geometry.gradients.iter().enumerate() {
            let ga = cof * Vector3::from(*g);
            gradient[3 * a..3 * a + 3].copy_from_slice(ga.as_slice());
        }
        Ok(Some(geometry.volume * det))
    }
}

/// Reference quantities of one C3D8R element, for the explicit internal-force loop (which
/// keeps them for the whole step instead of recomputing them at every increment).
#[derive(Clone, Copy, Debug)]
pub struct ReducedReference {
    /// Reference volume V.
    pub volume: f64,
    /// b̄_a = (1/V) ∫ ∇_X N_a dV.
    pub gradients: [[f64; 3]; NODES],
    /// Hourglass shape vectors g_α, `[α][a]`.
    pub hourglass: [[f64; NODES]; MODES],
    /// Hourglass stiffness k of the element with its material.
    pub hourglass_stiffness: f64,
}

impl ReducedHex {
    /// The reference quantities of one element with its material.
    pub fn reference(
        &self,
        reference: &[[f64; 3]],
        material: &dyn Material,
    ) -> Result<ReducedReference, ElementError> {
        let geometry = self.geometry(reference)?;
        Ok(ReducedReference {
            volume: geometry.volume,
            gradients: geometry.gradients,
            hourglass: geometry.hourglass,
            hourglass_stiffness: self.hourglass_stiffness(&geometry, material),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::element::solid::{Continuum, VolumeTreatment};
    use crate::element::test_support::{evaluate, rubber};
    use crate::material::hyperelastic::StVenantKirchhoff;
    use nalgebra::{DMatrix, DVector, Rotation3, SymmetricEigen};

    /// A general trilinear reference element (curved faces), so that tests do not pass by
    /// symmetry.
    fn distorted() -> Vec<[f64; 3]> {
        Shape::Hex8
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

    /// An affine image of the cube (a skewed parallelepiped).
    fn parallelepiped() -> Vec<[f64; 3]> {
        let a = Matrix3::new(1.3, 0.2, -0.1, 0.1, 0.8, 0.15, 0.05, -0.2, 1.1);
        Shape::Hex8
            .natural_nodes()
            .iter()
            .map(|x| {
                let y = a * Vector3::from(*x) + Vector3::new(0.5, -0.2, 1.0);
                [y[0], y[1], y[2]]
            })
            .collect()
    }

    fn affine(reference: &[[f64; 3]], f: &Matrix3<f64>, c: Vector3<f64>) -> Vec<[f64; 3]> {
        reference
            .iter()
            .map(|x| {
                let x = Vector3::from(*x);
                let y = f * x + c - x;
                [y[0], y[1], y[2]]
            })
            .collect()
    }

    /// `u` plus `amplitude` times the nodal pattern Γ_α in direction `i`.
    fn with_pattern(u: &[[f64; 3]], alpha: usize, i: usize, amplitude: f64) -> Vec<[f64; 3]> {
        let base = ReducedHex::new("C3D8R").base;
        let mut u = u.to_vec();
        for (a, ua) in u.iter_mut().enumerate() {
            ua[i] += amplitude * base[alpha][a];
        }
        u
    }

    fn norm(v: &[f64]) -> f64 {
        v.iter().map(|x| x * x).sum::<f64>().sqrt()
    }

    /// Requirement: the hourglass shape vectors are orthogonal to the constant and linear
    /// fields on a general trilinear element, and b̄ reproduces the gradient of linear fields.
    #[test]
    fn hourglass_vectors_are_orthogonal_to_linear_fields() {
        let element = ReducedHex::new("C3D8R");
        for reference in [distorted(), parallelepiped()] {
            let geometry = element.geometry(&reference).unwrap();
            for g in &geometry.hourglass {
                assert!(g.iter().sum::<f64>().abs() < 1e-14);
                for i in 0..3 {
                    let dot: f64 = (0..NODES).map(|a| g[a] * reference[a][i]).sum();
                    assert!(dot.abs() < 1e-13, "g · X_{i} = {dot:e}");
                }
            }
            for i in 0..3 {
                for j in 0..3 {
                    let dot: f64 = (0..NODES)
                        .map(|a| geometry.gradients[a][i] * reference[a][j])
                        .sum();
                    let expected = if i == j { 1.0 } else { 0.0 };
                    assert!((dot - expected).abs() < 1e-13);
                }
            }
            // The averaged volume is the element's volume.
            let full = Continuum::new(
                "C3D8",
                Shape::Hex8,
                quadrature::hexahedron(2),
                VolumeTreatment::Pointwise,
            );
            assert!((geometry.volume - full.volume(&reference).unwrap()).abs() < 1e-13);
        }
    }

    /// Requirement (the constant of the module documentation): on a cube of side L the
    /// bending pattern u_x = A·ξη stores W_hg = 48 r μ₀ L A².
    #[test]
    fn hourglass_energy_of_the_cube_bending_pattern() {
        let material = rubber();
        let (mu0, _) = material.initial_moduli();
        let side = 2.5;
        let reference: Vec<[f64; 3]> = Shape::Hex8
            .natural_nodes()
            .iter()
            .map(|x| [0.5 * side * x[0], 0.5 * side * x[1], 0.5 * side * x[2]])
            .collect();
        let amplitude = 0.1;
        let u = with_pattern(&[[0.0; 3]; NODES], 2, 0, amplitude);
        let element = ReducedHex::new("C3D8R");
        let out = evaluate(&element, &reference, &u, &material, Kinematics::Small);
        let expected = 48.0 * DEFAULT_HOURGLASS_SCALE * mu0 * side * amplitude * amplitude;
        assert!((out.artificial_energy - expected).abs() < 1e-14 * expected);
    }

    /// Requirement: the tangent is the derivative of the internal force (central FD, relative
    /// error < 1e-6) and symmetric, on a distorted element under a general displacement, for
    /// both kinematics, with the hourglass control at its default and at a large scale.
    #[test]
    fn tangent_matches_finite_difference_of_internal_force() {
        let reference = distorted();
        let rubber = rubber();
        let elastic = StVenantKirchhoff::new(3.0, 0.3).unwrap();
        let materials: [&dyn Material; 2] = [&rubber, &elastic];
        let u: Vec<[f64; 3]> = reference
            .iter()
            .enumerate()
            .map(|(a, x)| {
                let s = a as f64;
                [
                    0.05 * x[1] + 0.03 * (s * 0.7).sin(),
                    -0.04 * x[0] + 0.02 * x[2] + 0.02 * (s * 1.3).cos(),
                    0.08 * x[2] - 0.03 * (s * 0.4).sin(),
                ]
            })
            .collect();
        for element in [
            ReducedHex::new("C3D8R"),
            ReducedHex::with_hourglass_scale("C3D8R-stiff", 2.0),
        ] {
            for material in materials {
                for kinematics in [Kinematics::Finite, Kinematics::Small] {
                    let out = evaluate(&element, &reference, &u, material, kinematics);
                    assert!(out.artificial_energy > 0.0);
                    let h = 1e-6;
                    let scale = out.stiffness.iter().fold(0.0f64, |m, k| m.max(k.abs()));
                    let mut worst: f64 = 0.0;
                    for col in 0..DOFS {
                        let mut up = u.clone();
                        let mut down = u.clone();
                        up[col / 3][col % 3] += h;
                        down[col / 3][col % 3] -= h;
                        let fp = evaluate(&element, &reference, &up, material, kinematics);
                        let fm = evaluate(&element, &reference, &down, material, kinematics);
                        for row in 0..DOFS {
                            let fd = (fp.force[row] - fm.force[row]) / (2.0 * h);
                            worst = worst.max((fd - out.stiffness[row + col * DOFS]).abs() / scale);
                        }
                        // The force is the derivative of the hourglass energy too.
                        let de = (fp.artificial_energy - fm.artificial_energy) / (2.0 * h);
                        let hourglass_force = out.force[col]
                            - evaluate(
                                &ReducedHex::with_hourglass_scale("C3D8R-free", 0.0),
                                &reference,
                                &u,
                                material,
                                kinematics,
                            )
                            .force[col];
                        assert!((de - hourglass_force).abs() < 1e-7 * scale);
                    }
                    assert!(
                        worst < 1e-6,
                        "{} {} {kinematics:?}: tangent error {worst:e}",
                        element.name(),
                        material.name()
                    );
                    for col in 0..DOFS {
                        for row in 0..col {
                            let (a, b) = (
                                out.stiffness[row + col * DOFS],
                                out.stiffness[col + row * DOFS],
                            );
                            assert!((a - b).abs() <= 1e-9 * scale, "asymmetric");
                        }
                    }
                }
            }
        }
    }

    /// Requirement (patch test): a homogeneous deformation gives the exact stress at the
    /// centroid and no hourglass force or energy, on a parallelepiped and on a general
    /// trilinear element; the element's internal forces are then in equilibrium.
    #[test]
    fn homogeneous_deformation_gives_exact_stress_and_no_hourglass_force() {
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
        let cauchy = voigt(&(f * expected.full_stress() * f.transpose() / f.determinant()));
        let element = ReducedHex::with_hourglass_scale("C3D8R", 1.0);
        let free = ReducedHex::with_hourglass_scale("C3D8R-free", 0.0);
        for reference in [parallelepiped(), distorted()] {
            let u = affine(&reference, &f, Vector3::new(0.3, -0.1, 0.2));
            let out = evaluate(&element, &reference, &u, &material, Kinematics::Finite);
            let bare = evaluate(&free, &reference, &u, &material, Kinematics::Finite);
            assert_eq!(out.points.len(), 1);
            for k in 0..6 {
                assert!((out.points[0].stress[k] - cauchy[k]).abs() < 1e-10);
            }
            assert!(
                out.artificial_energy.abs() < 1e-26,
                "{:e}",
                out.artificial_energy
            );
            for (a, b) in out.force.iter().zip(&bare.force) {
                assert!((a - b).abs() < 1e-12, "hourglass force {:e}", a - b);
            }
            for i in 0..3 {
                let sum: f64 = (0..NODES).map(|a| out.force[3 * a + i]).sum();
                assert!(sum.abs() < 1e-12, "net force {sum:e}");
            }
        }
    }

    /// Requirement: without control, the one-point element has 12 hourglass modes besides the
    /// 6 rigid-body modes; the control leaves exactly the 6 rigid-body modes. A pure hourglass
    /// pattern (u_x = ξη) on a parallelepiped strains nothing at the centroid and is resisted
    /// by the control alone, while a large rigid motion produces no force at all.
    #[test]
    fn hourglass_modes_are_resisted_and_rigid_modes_are_free() {
        let material = rubber();
        let zero_count = |element: &ReducedHex, reference: &[[f64; 3]]| {
            let u = vec![[0.0; 3]; NODES];
            let out = evaluate(element, reference, &u, &material, Kinematics::Finite);
            let k = DMatrix::from_column_slice(DOFS, DOFS, &out.stiffness);
            let eigen = SymmetricEigen::new(k);
            let max = eigen.eigenvalues.amax();
            assert!(eigen.eigenvalues.iter().all(|&l| l > -1e-10 * max));
            eigen
                .eigenvalues
                .iter()
                .filter(|&&l| l.abs() < 1e-10 * max)
                .count()
        };
        let default = ReducedHex::new("C3D8R");
        let free = ReducedHex::with_hourglass_scale("C3D8R-free", 0.0);
        for reference in [distorted(), parallelepiped()] {
            assert_eq!(zero_count(&free, &reference), 18);
            assert_eq!(zero_count(&default, &reference), 6);
        }

        let reference = parallelepiped();
        let zero = vec![[0.0; 3]; NODES];
        for alpha in 0..MODES {
            let u = with_pattern(&zero, alpha, 0, 0.2);
            let bare = evaluate(&free, &reference, &u, &material, Kinematics::Finite);
            assert!(
                norm(&bare.force) < 1e-13,
                "centroid sees the hourglass mode"
            );
            assert!(bare.points[0].stress.iter().all(|s| s.abs() < 1e-13));
            let out = evaluate(&default, &reference, &u, &material, Kinematics::Finite);
            assert!(out.artificial_energy > 0.0);
            // W is quadratic in u: f · u = 2 W.
            let work: f64 = out
                .force
                .iter()
                .zip(u.iter().flatten())
                .map(|(f, u)| f * u)
                .sum();
            assert!((work - 2.0 * out.artificial_energy).abs() < 1e-12 * work.abs());
        }

        let rotation = *Rotation3::from_euler_angles(0.9, -0.6, 1.4).matrix();
        for reference in [distorted(), parallelepiped()] {
            let u = affine(&reference, &rotation, Vector3::new(1.0, -2.0, 0.5));
            let out = evaluate(&default, &reference, &u, &material, Kinematics::Finite);
            assert!(
                norm(&out.force) < 1e-12,
                "rigid motion force {:e}",
                norm(&out.force)
            );
            assert!(out.artificial_energy.abs() < 1e-24);
        }
    }

    /// Requirement (objectivity): a rigid rotation superposed on a homogeneous stretch with
    /// hourglass deformation rotates the centroid stress and every nodal force, and leaves the
    /// strain and hourglass energies unchanged.
    #[test]
    fn superposed_rotation_rotates_stress_and_hourglass_forces() {
        let material = rubber();
        let element = ReducedHex::with_hourglass_scale("C3D8R", 0.5);
        let stretch = Matrix3::new(1.3, 0.05, 0.0, 0.05, 0.85, 0.0, 0.0, 0.0, 1.0);
        let rotation = *Rotation3::from_euler_angles(0.4, -0.7, 1.1).matrix();
        let reference = distorted();
        let u = affine(&reference, &stretch, Vector3::zeros());
        let u = with_pattern(&u, 2, 0, 0.08);
        let u = with_pattern(&u, 0, 2, -0.05);
        let u = with_pattern(&u, 3, 1, 0.03);
        let rotated: Vec<[f64; 3]> = reference
            .iter()
            .zip(&u)
            .map(|(x, ua)| {
                let x = Vector3::from(*x);
                let y = rotation * (x + Vector3::from(*ua)) - x;
                [y[0], y[1], y[2]]
            })
            .collect();
        let plain = evaluate(&element, &reference, &u, &material, Kinematics::Finite);
        let turned = evaluate(
            &element,
            &reference,
            &rotated,
            &material,
            Kinematics::Finite,
        );
        assert!(plain.artificial_energy > 1e-4);
        assert!((plain.artificial_energy - turned.artificial_energy).abs() < 1e-13);
        let to_matrix =
            |v: &[f64; 6]| Matrix3::new(v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2]);
        let expected = rotation * to_matrix(&plain.points[0].stress) * rotation.transpose();
        assert!((expected - to_matrix(&turned.points[0].stress)).norm() < 1e-12);
        assert!(
            (plain.points[0].strain_energy_density - turned.points[0].strain_energy_density).abs()
                < 1e-13
        );
        for a in 0..NODES {
            let f = Vector3::from_column_slice(&plain.force[3 * a..3 * a + 3]);
            let g = Vector3::from_column_slice(&turned.force[3 * a..3 * a + 3]);
            assert!((rotation * f - g).norm() < 1e-12, "node {a}");
        }
    }

    /// Requirement: for a homogeneous uniaxial stretch, C3D8R and the fully integrated C3D8
    /// (either volume treatment) give the same internal forces, also on a distorted element.
    #[test]
    fn homogeneous_uniaxial_stretch_gives_the_forces_of_c3d8() {
        let material = rubber();
        let reduced = ReducedHex::new("C3D8R");
        for treatment in [VolumeTreatment::MeanDilatation, VolumeTreatment::Pointwise] {
            let full = Continuum::new("C3D8", Shape::Hex8, quadrature::hexahedron(2), treatment);
            for reference in [distorted(), parallelepiped()] {
                for stretch in [1.4, 0.8] {
                    let f = Matrix3::from_diagonal(&Vector3::new(stretch, 0.95, 0.95));
                    let u = affine(&reference, &f, Vector3::zeros());
                    let r = evaluate(&reduced, &reference, &u, &material, Kinematics::Finite);
                    let c = evaluate(&full, &reference, &u, &material, Kinematics::Finite);
                    let scale = norm(&c.force);
                    assert!(scale > 1e-3);
                    for (a, b) in r.force.iter().zip(&c.force) {
                        assert!((a - b).abs() < 1e-12 * scale, "{a} vs {b}");
                    }
                    // The same stress and strain energy too.
                    for k in 0..6 {
                        assert!((r.points[0].stress[k] - c.points[3].stress[k]).abs() < 1e-12);
                    }
                    assert!(r.artificial_energy.abs() < 1e-26);
                }
            }
        }
    }

    /// Requirement: under small kinematics a linear elastic C3D8R reproduces Hooke's law.
    #[test]
    fn small_kinematics_is_hookes_law() {
        let material = StVenantKirchhoff::new(210_000.0, 0.3).unwrap();
        let (lambda, mu) = (material.lame_lambda, material.shear_modulus);
        let reference = distorted();
        let grad = Matrix3::new(0.01, 0.002, 0.0, 0.004, -0.003, 0.001, 0.0, 0.002, 0.005);
        let u = affine(&reference, &(Matrix3::identity() + grad), Vector3::zeros());
        let out = evaluate(
            &ReducedHex::new("C3D8R"),
            &reference,
            &u,
            &material,
            Kinematics::Small,
        );
        let eps = (grad + grad.transpose()) * 0.5;
        let sigma = voigt(&(Matrix3::identity() * (lambda * eps.trace()) + eps * (2.0 * mu)));
        for k in 0..6 {
            assert!((out.points[0].stress[k] - sigma[k]).abs() < 1e-9 * sigma[0].abs());
        }
    }

    /// Requirement: the force does not depend on whether the tangent is requested, and a
    /// fully integrated element sharing the output buffer reports no artificial energy.
    #[test]
    fn force_without_stiffness_and_buffer_reuse() {
        let material = rubber();
        let reference = distorted();
        let u = with_pattern(
            &affine(&reference, &Matrix3::identity(), Vector3::zeros()),
            1,
            1,
            0.1,
        );
        let element = ReducedHex::new("C3D8R");
        let with = evaluate(&element, &reference, &u, &material, Kinematics::Finite);
        let zero = vec![[0.0; 3]; NODES];
        let input = ElementInput {
            reference: &reference,
            displacement_start: &zero,
            displacement: &u,
            dt: 1.0,
            time: 1.0,
            kinematics: Kinematics::Finite,
        };
        let mut out = ElementOutput::default();
        element
            .compute(&input, &material, &[], &mut [], false, &mut out)
            .unwrap();
        assert!(out.stiffness.is_empty());
        assert_eq!(out.force, with.force);
        assert_eq!(out.artificial_energy, with.artificial_energy);
        assert!(out.artificial_energy > 0.0);
        let full = Continuum::new(
            "C3D8",
            Shape::Hex8,
            quadrature::hexahedron(2),
            VolumeTreatment::MeanDilatation,
        );
        full.compute(&input, &material, &[], &mut [], false, &mut out)
            .unwrap();
        assert_eq!(out.artificial_energy, 0.0);
    }

    /// Requirement: an inverted reference element is reported, not evaluated; an inverted
    /// current configuration is reported at the element's point.
    #[test]
    fn inverted_elements_are_errors() {
        let element = ReducedHex::new("C3D8R");
        let mut reference = parallelepiped();
        reference.swap(0, 1);
        reference.swap(2, 3);
        reference.swap(4, 5);
        reference.swap(6, 7);
        let zero = vec![[0.0; 3]; NODES];
        let mut out = ElementOutput::default();
        let mut input = ElementInput {
            reference: &reference,
            displacement_start: &zero,
            displacement: &zero,
            dt: 1.0,
            time: 1.0,
            kinematics: Kinematics::Finite,
        };
        let err = element
            .compute(&input, &rubber(), &[], &mut [], true, &mut out)
            .unwrap_err();
        assert!(
            matches!(err, ElementError::ReferenceJacobian { point: 1, .. }),
            "{err}"
        );
        assert!(element.volume(&reference).is_err());

        let reference = parallelepiped();
        let flipped = affine(
            &reference,
            &Matrix3::from_diagonal(&Vector3::new(-1.0, 1.0, 1.0)),
            Vector3::zeros(),
        );
        input.reference = &reference;
        input.displacement = &flipped;
        let err = element
            .compute(&input, &rubber(), &[], &mut [], true, &mut out)
            .unwrap_err();
        assert!(
            matches!(err, ElementError::Inverted { point: 1, .. }),
            "{err}"
        );
    }

    /// Requirement: the node volumes sum to the element volume and are V/8 for a box.
    #[test]
    fn node_volumes_sum_to_the_element_volume() {
        let element = ReducedHex::new("C3D8R");
        let reference: Vec<[f64; 3]> = Shape::Hex8
            .natural_nodes()
            .iter()
            .map(|x| [2.0 * x[0], 3.0 * x[1], 0.5 * x[2]])
            .collect();
        let mut v = [0.0; NODES];
        element.node_volumes(&reference, &mut v).unwrap();
        for vi in v {
            assert!((vi - 3.0).abs() < 1e-12);
        }
        assert!((element.volume(&reference).unwrap() - 24.0).abs() < 1e-12);
        let reference = distorted();
        element.node_volumes(&reference, &mut v).unwrap();
        let sum: f64 = v.iter().sum();
        assert!((sum - element.volume(&reference).unwrap()).abs() < 1e-12);
    }

    /// Tip deflection of a cantilever (length 10, square section 1 x 1, clamped at x = 0,
    /// transverse tip load, linear elastic, small kinematics) on an nx × ny × nz mesh, divided
    /// by the Timoshenko beam value.
    fn cantilever_ratio(element: &dyn Element, nx: usize, ny: usize, nz: usize) -> f64 {
        let (length, height, width) = (10.0, 1.0, 1.0);
        let material = StVenantKirchhoff::new(1000.0, 0.3).unwrap();
        let node = |i: usize, j: usize, k: usize| i + (nx + 1) * (j + (ny + 1) * k);
        let count = (nx + 1) * (ny + 1) * (nz + 1);
        let mut coordinates = vec![[0.0; 3]; count];
        for k in 0..=nz {
            for j in 0..=ny {
                for i in 0..=nx {
                    coordinates[node(i, j, k)] = [
                        length * i as f64 / nx as f64,
                        height * j as f64 / ny as f64,
                        width * k as f64 / nz as f64,
                    ];
                }
            }
        }
        let ndof = 3 * count;
        let mut stiffness = DMatrix::<f64>::zeros(ndof, ndof);
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let nodes = [
                        node(i, j, k),
                        node(i + 1, j, k),
                        node(i + 1, j + 1, k),
                        node(i, j + 1, k),
                        node(i, j, k + 1),
                        node(i + 1, j, k + 1),
                        node(i + 1, j + 1, k + 1),
                        node(i, j + 1, k + 1),
                    ];
                    let reference: Vec<[f64; 3]> = nodes.iter().map(|&n| coordinates[n]).collect();
                    let u = vec![[0.0; 3]; NODES];
                    let out = evaluate(element, &reference, &u, &material, Kinematics::Small);
                    for (a, &na) in nodes.iter().enumerate() {
                        for (b, &nb) in nodes.iter().enumerate() {
                            for p in 0..3 {
                                for q in 0..3 {
                                    stiffness[(3 * na + p, 3 * nb + q)] +=
                                        out.stiffness[(3 * a + p) + (3 * b + q) * DOFS];
                                }
                            }
                        }
                    }
                }
            }
        }
        // Consistent nodal loads of a uniform shear traction on the tip face (total 1, -y).
        let mut load = DVector::<f64>::zeros(ndof);
        for k in 0..=nz {
            for j in 0..=ny {
                let wj = if j == 0 || j == ny { 0.5 } else { 1.0 };
                let wk = if k == 0 || k == nz { 0.5 } else { 1.0 };
                load[3 * node(nx, j, k) + 1] = -wj * wk / (ny * nz) as f64;
            }
        }
        let free: Vec<usize> = (0..ndof).filter(|&d| coordinates[d / 3][0] > 0.0).collect();
        let reduced_k = stiffness.select_rows(&free).select_columns(&free);
        let reduced_f = load.select_rows(&free);
        let solution = reduced_k
            .cholesky()
            .expect("singular stiffness")
            .solve(&reduced_f);
        let mut tip = 0.0;
        let mut tip_nodes = 0.0;
        for (s, &d) in solution.iter().zip(&free) {
            if d % 3 == 1 && coordinates[d / 3][0] == length {
                tip -= s;
                tip_nodes += 1.0;
            }
        }
        let (e, nu) = (1000.0, 0.3);
        let g = e / (2.0 * (1.0 + nu));
        let inertia = width * height.powi(3) / 12.0;
        let area = width * height;
        let beam = length.powi(3) / (3.0 * e * inertia) + length / (5.0 / 6.0 * g * area);
        tip / tip_nodes / beam
    }

    /// Benchmark (documents the limits): a cantilever meshed with C3D8R is too soft with one
    /// element through the thickness (the bending is carried by the hourglass control) and
    /// converges to beam theory as the thickness is refined; the fully integrated C3D8 is too
    /// stiff (shear locking) with one element.
    #[test]
    fn cantilever_bending_with_reduced_integration() {
        let reduced = ReducedHex::new("C3D8R");
        let full = Continuum::new(
            "C3D8",
            Shape::Hex8,
            quadrature::hexahedron(2),
            VolumeTreatment::MeanDilatation,
        );
        let coarse = cantilever_ratio(&reduced, 10, 1, 1);
        let medium = cantilever_ratio(&reduced, 20, 4, 1);
        let fine = cantilever_ratio(&reduced, 40, 8, 2);
        let locked = cantilever_ratio(&full, 10, 1, 1);
        eprintln!("cantilever δ/δ_beam: C3D8R 10x1x1 {coarse:.3}, 20x4x1 {medium:.3}, 40x8x2 {fine:.3}; C3D8 10x1x1 {locked:.3}");
        assert!(
            coarse > 2.0,
            "one element through the thickness is hourglass-soft"
        );
        assert!(locked < 0.9, "fully integrated C3D8 locks in bending");
        assert!((medium - 1.0).abs() < 0.1);
        assert!((fine - 1.0).abs() < 0.05);
    }
}

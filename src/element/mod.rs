//! Finite elements: reference shapes ([`shape`]), quadrature rules ([`quadrature`]), the
//! continuum formulations ([`solid`], and the reduced-integration brick with hourglass control
//! in [`reduced`]) and the map from Abaqus element types to formulations ([`registry`]).
//!
//! An element sees only its own nodes: reference coordinates, displacements at the start and
//! end of the increment, the material of its section and that material's state at each
//! integration point. It returns its internal force vector and (on request) its tangent
//! stiffness, in the local dof order `3·node + component`, plus what the output database
//! needs per integration point. Solver-wide concerns (dofs, constraints, assembly) live in
//! `analysis`.

pub mod dashpot;
pub mod facet;
pub mod mass;
pub mod membrane;
pub mod quadrature;
pub mod rebar;
pub mod reduced;
pub mod registry;
pub mod shape;
pub mod solid;
pub mod spring;
mod stiffness;
#[cfg(test)]
mod test_support;

use crate::material::Material;

/// Largest node count of a supported element (C3D20).
pub const MAX_ELEMENT_NODES: usize = 20;
/// Largest integration-point count of a supported element (C3D20, 3 x 3 x 3).
pub const MAX_INTEGRATION_POINTS: usize = 27;

/// Kinematic assumption of the step (`*STEP, NLGEOM`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kinematics {
    /// Total Lagrangian, finite strains and rotations (`NLGEOM=YES`).
    Finite,
    /// Small displacements and strains (`NLGEOM=NO`): the strain is sym ∇u, equilibrium is
    /// written on the reference configuration and there is no geometric stiffness.
    Small,
}

/// What an element is given.
#[derive(Clone, Copy, Debug)]
pub struct ElementInput<'a> {
    /// Reference (undeformed) nodal coordinates.
    pub reference: &'a [[f64; 3]],
    /// Nodal displacements at the start of the increment.
    pub displacement_start: &'a [[f64; 3]],
    /// Nodal displacements at the end of the increment (the current Newton iterate).
    pub displacement: &'a [[f64; 3]],
    /// Time increment.
    pub dt: f64,
    /// Total time at the end of the increment.
    pub time: f64,
    pub kinematics: Kinematics,
}

/// Results at one integration point, for the output database.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PointResult {
    /// Cauchy stress (Abaqus S), Voigt order 11, 22, 33, 12, 13, 23.
    pub stress: [f64; 6],
    /// Logarithmic strain (Abaqus LE) ln V, same order, tensor (not engineering) shears.
    /// Under small kinematics the small strain (Abaqus E).
    pub log_strain: [f64; 6],
    /// Recoverable strain energy per unit reference volume (Abaqus SENER).
    pub strain_energy_density: f64,
    /// Creep-dissipated energy per unit reference volume in this increment (adds to ALLCD).
    pub creep_energy_increment: f64,
    /// Creep-dissipated energy per unit reference volume so far (Abaqus CENER).
    pub creep_energy_density: f64,
    /// Reference volume the point represents (weight · det J₀).
    pub volume: f64,
}

/// What an element evaluation computes besides the internal force.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ElementRequest {
    /// The tangent stiffness ∂force/∂u.
    pub stiffness: bool,
    /// The [`PointResult`]s (Cauchy stress, logarithmic strain by an eigen-decomposition,
    /// SENER, creep energy). Newton iterations need only the force and tangent; the output
    /// values are computed once, for the converged iterate.
    pub point_results: bool,
    /// The material's implicit update (backward Euler for laws with internal state, as in
    /// the Newton iterations) when no tangent is asked for: the residual-only assemblies of
    /// implicit procedures (quasi-Newton, the half-increment residual, the point results of
    /// the converged iterate). False: the explicit update ([`TangentRequest::None`]).
    pub implicit: bool,
}

impl ElementRequest {
    /// What the material is asked for.
    pub fn tangent_request(&self) -> crate::material::TangentRequest {
        use crate::material::TangentRequest;
        if self.stiffness {
            TangentRequest::Consistent
        } else if self.implicit {
            TangentRequest::StressOnly
        } else {
            TangentRequest::None
        }
    }
}

/// What an element returns. Buffers are reused between calls; [`Element::compute`] sizes
/// and overwrites them.
#[derive(Clone, Debug, Default)]
pub struct ElementOutput {
    /// Internal force vector, local dof `3·node + component`.
    pub force: Vec<f64>,
    /// Tangent stiffness ∂force/∂u, column-major (`stiffness[row + col·ndof]`), when requested.
    pub stiffness: Vec<f64>,
    pub points: Vec<PointResult>,
    /// Smallest time-increment factor suggested by the material updates (MGIS `rdt`).
    pub dt_factor: f64,
    /// Set when a material update produced an untrusted result.
    pub unreliable: Option<String>,
    /// Artificial strain energy of the element at the end of the increment: the energy stored
    /// by its hourglass control, absolute (not per unit volume). The element's contribution
    /// to Abaqus ALLAE; zero for elements without hourglass control.
    pub artificial_energy: f64,
}

/// Why an element could not be evaluated. The driver turns these into diagnostics naming the
/// element label and its deck line, or into a cut-back when they arise during iterations.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ElementError {
    /// The undeformed element is inverted or degenerate (node order, collapsed nodes).
    #[error("the undeformed element has a non-positive Jacobian ({det:e}) at integration point {point}: check the node order and coincident nodes")]
    ReferenceJacobian { point: usize, det: f64 },
    /// The deformed element turned inside out (det F ≤ 0).
    #[error("the element is inverted at integration point {point} (det F = {det:e})")]
    Inverted { point: usize, det: f64 },
    /// The material update failed.
    #[error("the material update failed at integration point {point}: {reason}")]
    Material { point: usize, reason: String },
}

/// One element formulation, shared by every element of its type.
pub trait Element: Send + Sync + std::fmt::Debug {
    /// Abaqus type name of the formulation (`C3D8H`).
    fn name(&self) -> &'static str;
    fn node_count(&self) -> usize;
    fn integration_points(&self) -> usize;

    /// Internal force, and what `request` asks for besides (tangent, point results), at the
    /// end of the increment. `state_start` (read) and `state` (written) hold the material
    /// state of the integration points one after the other,
    /// `material.state_layout().size()` values each. Without point results `out.points` is
    /// left empty; the force, tangent, material state and artificial energy do not depend
    /// on the request's `point_results`.
    fn evaluate(
        &self,
        input: &ElementInput<'_>,
        material: &dyn Material,
        state_start: &[f64],
        state: &mut [f64],
        request: ElementRequest,
        out: &mut ElementOutput,
    ) -> Result<(), ElementError>;

    /// [`Element::evaluate`] with the point results: internal force, tangent (if
    /// `with_stiffness`) and the output-database values of every integration point.
    fn compute(
        &self,
        input: &ElementInput<'_>,
        material: &dyn Material,
        state_start: &[f64],
        state: &mut [f64],
        with_stiffness: bool,
        out: &mut ElementOutput,
    ) -> Result<(), ElementError> {
        let request = ElementRequest {
            stiffness: with_stiffness,
            point_results: true,
            implicit: with_stiffness,
        };
        self.evaluate(input, material, state_start, state, request, out)
    }

    /// ∫ N_a dV over the reference element, per node: the consistent weights of a uniform
    /// body force (GRAV) and the row-sum lumped mass per unit density.
    fn node_volumes(&self, reference: &[[f64; 3]], out: &mut [f64]) -> Result<(), ElementError>;

    /// Lumped (diagonal) mass per unit density, per node. The row sum ∫ N_a dV where every
    /// entry is positive (first-order elements); elements whose row sums are not all positive
    /// (C3D20, C3D10: negative corner weights) override this with HRZ lumping (Hinton, Rock
    /// and Zienkiewicz 1976: the diagonal ∫ N_a² dV scaled to the element volume).
    fn lumped_mass(&self, reference: &[[f64; 3]], out: &mut [f64]) -> Result<(), ElementError> {
        self.node_volumes(reference, out)
    }

    /// Consistent mass per unit density m_ab = ∫ N_a N_b dV (n × n, symmetric,
    /// `out[a·n + b]`; [`mass::consistent_mass`]), integrated exactly on undistorted elements
    /// whatever rule the stiffness uses.
    fn consistent_mass(&self, reference: &[[f64; 3]], out: &mut [f64]) -> Result<(), ElementError>;

    /// Quadratic interpolation (C3D10, C3D15, C3D20, C3D20R): the elements to which
    /// Abaqus/Standard gives a consistent mass in implicit dynamics.
    fn second_order(&self) -> bool;

    /// Current volume v = ∫ J dV of the element at nodal displacements `displacement`, and its
    /// gradient ∂v/∂u_a = ∫ J F⁻ᵀ ∇_X N_a dV written to `gradient` (3 per node, local dof order
    /// `3·node + component`): the nodal forces of a unit hydrostatic Cauchy stress. Explicit
    /// dynamics takes the volumetric strain rate and the bulk-viscosity forces from it.
    /// `Ok(None)` for formulations that do not provide it (no bulk viscosity on them).
    fn volume_gradient(
        &self,
        reference: &[[f64; 3]],
        displacement: &[[f64; 3]],
        gradient: &mut [f64],
    ) -> Result<Option<f64>, ElementError> {
        let _ = (reference, displacement, gradient);
        Ok(None)
    }

    /// The current in-plane size of an element whose v/A_max is not its size (membranes:
    /// v/A is the thickness), for the explicit stable increment: the distance across the
    /// element in its plane. `None` for continua (the caller uses v/A_max).
    fn in_plane_length(&self, reference: &[[f64; 3]], displacement: &[[f64; 3]]) -> Option<f64> {
        let _ = (reference, displacement);
        None
    }

    /// Reference volume of the element.
    fn volume(&self, reference: &[[f64; 3]]) -> Result<f64, ElementError> {
        let mut v = [0.0; MAX_ELEMENT_NODES];
        self.node_volumes(reference, &mut v[..self.node_count()])?;
        Ok(v[..self.node_count()].iter().sum())
    }
}

#[cfg(test)]
mod request_tests {
    //! What an [`ElementRequest`] changes: the implicit force-only evaluation of a material
    //! with internal state must be the Newton iteration's (same creep update), with or
    //! without the point results.

    use super::*;
    use crate::material::hysteresis::{BergstromBoyce, EffectiveStress, HysteresisConstants};
    use crate::model::element_type::ElementType;

    /// Requirement (residual-only assemblies of implicit procedures): force and material
    /// state equal the tangent evaluation's to round-off for C3D8H and C3D8R with
    /// `*HYSTERESIS` at a creeping state, the point results leave force and state alone,
    /// and the explicit request (forward Euler) differs, so the check can fail.
    #[test]
    fn implicit_force_only_evaluation_is_the_newton_iterations() {
        let law = BergstromBoyce::new(
            Box::new(test_support::rubber()),
            HysteresisConstants {
                scaling: 1.6,
                creep_parameter: 5.0 / 3f64.sqrt().powi(4),
                stress_exponent: 4.0,
                creep_strain_exponent: -1.0,
                regularisation: 0.01,
                effective_stress: EffectiveStress::Mises,
            },
        )
        .unwrap();
        let size = law.state_layout().size();
        // The unit cube in Abaqus node order.
        let reference: Vec<[f64; 3]> = [0, 1, 3, 2, 4, 5, 7, 6]
            .iter()
            .map(|&i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
            .collect();
        let start = vec![[0.0; 3]; 8];
        let u: Vec<[f64; 3]> = reference
            .iter()
            .map(|x| [0.1 * x[2], -0.05 * x[1], 0.3 * x[2]])
            .collect();
        let input = ElementInput {
            reference: &reference,
            displacement_start: &start,
            displacement: &u,
            dt: 0.5,
            time: 0.5,
            kinematics: Kinematics::Finite,
        };
        for name in ["C3D8H", "C3D8R"] {
            let element = registry::formulation(ElementType::from_name(name).unwrap()).unwrap();
            let points = element.integration_points();
            let mut state_start = vec![0.0; size * points];
            for p in 0..points {
                law.init_state(&mut state_start[p * size..(p + 1) * size]);
            }
            let run = |request: ElementRequest| {
                let mut state = state_start.clone();
                let mut out = ElementOutput::default();
                element
                    .evaluate(&input, &law, &state_start, &mut state, request, &mut out)
                    .unwrap();
                (out.force, state)
            };
            let request = |stiffness, point_results, implicit| ElementRequest {
                stiffness,
                point_results,
                implicit,
            };
            let (newton_force, newton_state) = run(request(true, false, true));
            let scale = newton_force.iter().fold(0.0f64, |m, f| m.max(f.abs()));
            let creep = newton_state
                .iter()
                .zip(&state_start)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            assert!(creep > 1e-3, "{name}: the state must creep ({creep})");
            for (what, (force, state)) in [
                ("force only", run(request(false, false, true))),
                ("point results", run(request(false, true, true))),
            ] {
                for (a, b) in force.iter().zip(&newton_force) {
                    assert!((a - b).abs() <= 1e-12 * scale, "{name} {what}: {a} vs {b}");
                }
                for (a, b) in state.iter().zip(&newton_state) {
                    assert!((a - b).abs() <= 1e-12, "{name} {what} state: {a} vs {b}");
                }
            }
            let (_, explicit_state) = run(request(false, false, false));
            let differs = explicit_state
                .iter()
                .zip(&newton_state)
                .any(|(a, b)| (a - b).abs() > 1e-6);
            assert!(
                differs,
                "{name}: the explicit update is another integration"
            );
        }
    }
}

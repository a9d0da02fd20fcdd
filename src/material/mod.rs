//! Constitutive laws behind one small trait, following the MGIS contract: the state at the
//! start of the increment is read-only, the end state is written; internal variables are
//! named; the caller says which tangent it needs; the outcome is three-way with a suggested
//! time-step factor; stored and dissipated energies are reported.
//!
//! Stress measure (crate-wide): second Piola-Kirchhoff stress `S` in the reference
//! configuration, with the material tangent `dS/dE` (E Green-Lagrange strain). Voigt order
//! is Abaqus's: 11, 22, 33, 12, 13, 23, with engineering shear strains (2 E12).
//!
//! The response is split into an isochoric part and the volumetric potential U(J), so that
//! hybrid (u-p) elements can replace the material's pressure by their own pressure field
//! (Abaqus Theory Manual, "Hybrid incompressible solid element formulation"). Elements that
//! are not hybrid use [`MaterialResponse::full_stress`] and [`MaterialResponse::full_tangent`].

use nalgebra::{Matrix3, Matrix6};

/// What the solver needs back besides the stress.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TangentRequest {
    /// Stress only (explicit dynamics).
    None,
    /// The consistent (algorithmic) tangent of the update (implicit procedures).
    Consistent,
    /// The stress of the implicit update (as for `Consistent`), without the tangent: an
    /// iteration that reuses an earlier tangent (the material-point driver's modified
    /// Newton). Laws with internal state integrate as for `Consistent`, not `None`.
    StressOnly,
}

/// Kinematics of one increment at one material point.
#[derive(Clone, Copy, Debug)]
pub struct MaterialInput<'a> {
    /// Deformation gradient at the start of the increment.
    pub f0: &'a Matrix3<f64>,
    /// Deformation gradient at the end of the increment.
    pub f1: &'a Matrix3<f64>,
    /// Time increment.
    pub dt: f64,
    /// Total time at the end of the increment.
    pub time: f64,
}

/// Energies per unit reference volume.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energies {
    /// Recoverable strain energy density (Abaqus SENER).
    pub stored: f64,
    /// Energy dissipated by creep in this increment (contributes to Abaqus CENER).
    pub creep_dissipated: f64,
    /// Energy dissipated by other inelastic mechanisms in this increment.
    pub other_dissipated: f64,
    /// Creep energy dissipated so far, at the end of the increment (Abaqus CENER).
    pub creep_dissipated_total: f64,
}

/// The stress response at the end of the increment.
#[derive(Clone, Debug)]
pub struct MaterialResponse {
    /// Isochoric (deviatoric) part of the PK2 stress, plus any part of the stress not derived
    /// from the volumetric potential U(J).
    pub stress_iso: Matrix3<f64>,
    /// dS_iso/dE (Voigt, Abaqus order), if requested.
    pub tangent_iso: Option<Matrix6<f64>>,
    /// J at the end of the increment.
    pub jacobian: f64,
    /// dU/dJ: minus the hydrostatic pressure of the material (Cauchy p = -dU/dJ).
    pub du_dj: f64,
    /// d²U/dJ².
    pub d2u_dj2: f64,
    /// Right Cauchy-Green tensor at the end of the increment (kept for the volumetric
    /// assembly helpers).
    pub right_cauchy_green: Matrix3<f64>,
    pub energy: Energies,
    /// Suggested factor for the next time increment (MGIS `rdt`): < 1 asks for a cut-back,
    /// > 1 allows growth. 1 by default.
    pub dt_factor: f64,
}

impl Default for MaterialResponse {
    fn default() -> Self {
        MaterialResponse {
            stress_iso: Matrix3::zeros(),
            tangent_iso: None,
            jacobian: 1.0,
            du_dj: 0.0,
            d2u_dj2: 0.0,
            right_cauchy_green: Matrix3::identity(),
            energy: Energies::default(),
            dt_factor: 1.0,
        }
    }
}

impl MaterialResponse {
    /// Full PK2 stress: S = S_iso + J U'(J) C⁻¹.
    pub fn full_stress(&self) -> Matrix3<f64> {
        let c_inv = self
            .right_cauchy_green
            .try_inverse()
            .unwrap_or_else(Matrix3::identity);
        self.stress_iso + c_inv * (self.jacobian * self.du_dj)
    }

    /// Full material tangent: dS_iso/dE plus the volumetric part
    /// (J U' + J² U'') C⁻¹⊗C⁻¹ − 2 J U' C⁻¹⊙C⁻¹ (Holzapfel, Nonlinear Solid Mechanics, 6.166).
    pub fn full_tangent(&self) -> Option<Matrix6<f64>> {
        let iso = self.tangent_iso?;
        Some(
            iso + kinematics::volumetric_tangent(
                &self.right_cauchy_green,
                self.jacobian,
                self.du_dj,
                self.d2u_dj2,
            ),
        )
    }
}

/// Result of a material update.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    Converged,
    /// A result was produced but should not be trusted (e.g. a local iteration stopped
    /// short); the driver may cut back.
    Unreliable {
        reason: String,
    },
    /// No result: the driver must cut back (e.g. J <= 0, local Newton diverged).
    Failed {
        reason: String,
    },
}

/// Names and sizes of a law's internal variables (for the ODB and diagnosis).
#[derive(Clone, Copy, Debug, Default)]
pub struct StateLayout {
    pub names: &'static [(&'static str, usize)],
}

impl StateLayout {
    /// Total number of state values.
    pub fn size(&self) -> usize {
        self.names.iter().map(|(_, n)| n).sum()
    }
}

/// A constitutive law at one material point.
pub trait Material: Send + Sync + std::fmt::Debug {
    /// Short name of the law (`NEO HOOKE`, `BERGSTROM-BOYCE`).
    fn name(&self) -> &'static str;

    /// Layout of the internal state (empty for hyperelastic laws).
    fn state_layout(&self) -> StateLayout {
        StateLayout::default()
    }

    /// Initial values of the internal state.
    fn init_state(&self, state: &mut [f64]) {
        let _ = state;
    }

    /// Integrate from `s0` (read-only, start of increment) to `s1` (written, end).
    /// A pure function of its inputs: the driver may call it again after a cut-back.
    fn update(
        &self,
        input: &MaterialInput<'_>,
        s0: &[f64],
        s1: &mut [f64],
        request: TangentRequest,
        out: &mut MaterialResponse,
    ) -> Outcome;

    /// Small-strain shear and bulk moduli at the reference state (for the explicit stable
    /// increment, hourglass stiffness and penalty scaling).
    fn initial_moduli(&self) -> (f64, f64);

    /// True for a fully incompressible law (all D_i = 0): U(J) is absent and the element
    /// must supply the pressure (hybrid elements); `initial_moduli` then reports K0 = ∞.
    fn incompressible(&self) -> bool {
        false
    }

    /// The volumetric potential (U, U', U'') at `j`, for laws whose stress splits into an
    /// isochoric part and −p J C⁻¹ with p = −U'(J). Mean-dilatation and hybrid elements
    /// evaluate it at the element's mean volume ratio instead of the point's J. `None` for
    /// laws without that split (St Venant-Kirchhoff): those elements then integrate the
    /// material's full stress point by point.
    fn volumetric_potential(&self, j: f64) -> Option<hyperelastic::VolumetricResponse> {
        let _ = j;
        None
    }

    /// The isochoric Kirchhoff stress τ_iso = F S_iso Fᵀ and the isochoric energy W̄ at `f`
    /// (det F = `j` > 0) of a stateless law with a volumetric split, without the tangent and
    /// the reference-configuration machinery of [`Material::update`]: force-only loops
    /// (explicit dynamics) add the volumetric part from [`Material::volumetric_potential`],
    /// P = (τ_iso/J + U'(J) I) cof F. `None` when the law has no such shortcut (callers then
    /// use `update` with [`TangentRequest::None`]).
    fn isochoric_kirchhoff_stress(&self, f: &Matrix3<f64>, j: f64) -> Option<(Matrix3<f64>, f64)> {
        let _ = (f, j);
        None
    }

    /// [`Material::isochoric_kirchhoff_stress`] for the first `batch.len` points of a batch
    /// (one call per block of elements in the explicit force kernel). The default goes point
    /// by point; laws with a cheap spatial form override it with a loop over the lanes.
    /// False when the law has no shortcut (the batch is then left unspecified).
    fn isochoric_kirchhoff_batch(&self, batch: &mut batch::KirchhoffBatch) -> bool {
        batch::kirchhoff_point_by_point(self, batch)
    }

    /// U'(J) and U(J) of [`Material::volumetric_potential`] at each `jacobian[p]`; false for
    /// laws without a volumetric split.
    fn volumetric_batch(&self, jacobian: &[f64], du_dj: &mut [f64], energy: &mut [f64]) -> bool {
        batch::volumetric_point_by_point(self, jacobian, du_dj, energy)
    }

    /// True when the law has internal state and a batched force-only (explicit) update,
    /// [`Material::stateful_kirchhoff_batch`].
    fn has_stateful_kirchhoff_batch(&self) -> bool {
        false
    }

    /// The explicit (force-only, [`TangentRequest::None`]) update of a law with internal
    /// state for the first `batch.len` points: as [`Material::isochoric_kirchhoff_batch`],
    /// with `state.values[k][p]` (component k of the law's [`StateLayout`] at point p) the
    /// state at the start of the increment `dt` on entry and at its end on return, and
    /// `state.dissipated[p]` the energy dissipated in the increment per unit reference
    /// volume. The result is [`Material::update`]'s with `TangentRequest::None`, to
    /// rounding. `None` for laws without it; `Some(Err(..))` names the point that failed.
    fn stateful_kirchhoff_batch(
        &self,
        batch: &mut batch::KirchhoffBatch,
        state: &mut batch::StateBatch,
        dt: f64,
    ) -> Option<Result<(), batch::PointFailure>> {
        let _ = (batch, state, dt);
        None
    }

    /// Lamé constants (λ, μ) of a law that is linear in the Green strain (`*ELASTIC`). Under
    /// small kinematics such a law is Hooke's law in the small strain whatever the size of
    /// the displacement gradient, and elements evaluate it directly.
    fn lame_constants(&self) -> Option<(f64, f64)> {
        None
    }
}

pub mod batch;
pub mod check;
pub mod cord;
pub mod eigen3;
pub mod exponential_map;
pub mod fit;
pub mod homogeneous;
pub mod hyperelastic;
pub mod hysteresis;
pub mod instruction_set;
pub mod kinematics;
pub mod lanes;
pub mod mullins;
pub mod plastic_network;
pub mod registry;
pub mod stability;
pub mod viscoelastic;

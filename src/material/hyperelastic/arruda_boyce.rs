//! `*HYPERELASTIC, ARRUDA-BOYCE` (eight-chain model).
//!
//! Abaqus Theory Manual, "Hyperelastic material behavior", Arruda-Boyce form:
//!
//! ```text
//! U  = μ Σ_{i=1..5} C_i / λm^{2i−2} (Ī1^i − 3^i) + 1/D ((J² − 1)/2 − ln J)
//! C  = 1/2, 1/20, 11/1050, 19/7000, 519/673750
//! W1 = μ Σ i C_i Ī1^{i−1} / λm^{2i−2},   W11 = μ Σ i (i − 1) C_i Ī1^{i−2} / λm^{2i−2}
//! μ0 = μ (1 + 3/(5 λm²) + 99/(175 λm⁴) + 513/(875 λm⁶) + 42039/(67375 λm⁸)),   K0 = 2/D
//! ```
//!
//! (μ0 = 2 W1 at Ī1 = 3 reproduces the Abaqus series term by term.) Stress and tangent:
//! [`isochoric_from_invariants`].

use nalgebra::{Matrix3, Vector3};

use super::{
    isochoric_from_invariants, principal_from_invariants, Hyperelastic, InvariantDerivatives,
    IsochoricResponse, PrincipalIsochoric, VolumetricPotential, VolumetricResponse,
};

/// Coefficients C_i of the inverse-Langevin series.
pub const SERIES: [f64; 5] = [
    1.0 / 2.0,
    1.0 / 20.0,
    11.0 / 1050.0,
    19.0 / 7000.0,
    519.0 / 673750.0,
];

/// The Arruda-Boyce form.
#[derive(Clone, Debug, PartialEq)]
pub struct ArrudaBoyce {
    /// μ (not the initial shear modulus μ0).
    pub mu: f64,
    /// Locking stretch λm.
    pub locking_stretch: f64,
    volumetric: VolumetricPotential,
}

impl ArrudaBoyce {
    /// From μ > 0, λm > 1 and D >= 0.
    pub fn new(mu: f64, locking_stretch: f64, d: f64) -> Result<Self, String> {
        if !(mu.is_finite() && mu > 0.0) {
            return Err(format!("ARRUDA-BOYCE: μ = {mu} must be > 0"));
        }
        if !(locking_stretch.is_finite() && locking_stretch > 1.0) {
            return Err(format!(
                "ARRUDA-BOYCE: locking stretch λm = {locking_stretch} must be > 1"
            ));
        }
        Ok(ArrudaBoyce {
            mu,
            locking_stretch,
            volumetric: VolumetricPotential::logarithmic(d)?,
        })
    }

    /// W(Ī1) and its derivatives.
    pub fn invariant_derivatives(&self, i1_bar: f64) -> InvariantDerivatives {
        let inverse_lm2 = 1.0 / (self.locking_stretch * self.locking_stretch);
        let mut d = InvariantDerivatives::default();
        let mut scale = self.mu; // μ / λm^{2i−2}
        let mut i1_power_lower = 0.0; // Ī1^{i−2}
        let mut i1_power = 1.0; // Ī1^{i−1}
        let mut three_power = 1.0; // 3^{i−1}
        for (index, &ci) in SERIES.iter().enumerate() {
            let i = index as f64 + 1.0;
            d.w += scale * ci * (i1_power * i1_bar - three_power * 3.0);
            d.w1 += scale * ci * i * i1_power;
            d.w11 += scale * ci * i * (i - 1.0) * i1_power_lower;
            i1_power_lower = i1_power;
            i1_power *= i1_bar;
            three_power *= 3.0;
            scale *= inverse_lm2;
        }
        d
    }
}

impl Hyperelastic for ArrudaBoyce {
    fn abaqus_name(&self) -> &'static str {
        "ARRUDA-BOYCE"
    }

    fn isochoric(&self, c: &Matrix3<f64>, with_tangent: bool) -> IsochoricResponse {
        isochoric_from_invariants(c, with_tangent, |i1, _| self.invariant_derivatives(i1))
    }

    fn isochoric_principal(&self, c: &Vector3<f64>) -> PrincipalIsochoric {
        principal_from_invariants(c, |i1, _| self.invariant_derivatives(i1))
    }

    fn volumetric(&self, j: f64) -> VolumetricResponse {
        self.volumetric.evaluate(j)
    }

    /// μ0 = 2 W1(3) = μ (1 + 3/(5λm²) + 99/(175λm⁴) + 513/(875λm⁶) + 42039/(67375λm⁸)).
    fn initial_shear_modulus(&self) -> f64 {
        let x = 1.0 / (self.locking_stretch * self.locking_stretch);
        self.mu
            * (1.0
                + 3.0 / 5.0 * x
                + 99.0 / 175.0 * x * x
                + 513.0 / 875.0 * x * x * x
                + 42039.0 / 67375.0 * x * x * x * x)
    }

    fn initial_bulk_modulus(&self) -> f64 {
        self.volumetric.initial_bulk_modulus()
    }

    fn fully_incompressible(&self) -> bool {
        self.volumetric.is_incompressible()
    }
}

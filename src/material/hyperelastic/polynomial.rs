//! `*HYPERELASTIC, POLYNOMIAL, N=n` (n <= 3) and `MOONEY-RIVLIN` (N = 1).
//!
//! Abaqus Theory Manual, "Hyperelastic material behavior", polynomial form:
//!
//! ```text
//! U = Σ_{1<=i+j<=N} C_ij (Ī1 − 3)^i (Ī2 − 3)^j + Σ_{i=1..N} 1/D_i (J − 1)^{2i}
//! μ0 = 2 (C10 + C01),   K0 = 2/D1
//! ```
//!
//! Stress and tangent follow from W1 = ∂W/∂Ī1, W2, W11, W12, W22 through
//! [`isochoric_from_invariants`] (Holzapfel, Nonlinear Solid Mechanics, eqs. 6.32–6.34).

use nalgebra::{Matrix3, Vector3};

use super::{
    isochoric_from_invariants, principal_from_invariants, Hyperelastic, InvariantDerivatives,
    IsochoricResponse, PrincipalIsochoric, VolumetricPotential, VolumetricResponse,
};

/// The polynomial form; `coefficients[i][j]` is C_ij.
#[derive(Clone, Debug, PartialEq)]
pub struct Polynomial {
    coefficients: [[f64; 4]; 4],
    volumetric: VolumetricPotential,
    name: &'static str,
}

impl Polynomial {
    /// From (i, j, C_ij) triples with 1 <= i + j <= 3 and D1..DN (N <= 3). Errors: indices out of range, repeated terms, non-finite values,
    /// μ0 = 2 (C10 + C01) <= 0, more D_i than the order, D_i < 0.
    pub fn new(terms: &[(usize, usize, f64)], d: &[f64]) -> Result<Self, String> {
        let mut coefficients = [[0.0; 4]; 4];
        let mut seen = [[false; 4]; 4];
        for &(i, j, value) in terms {
            if i + j == 0 || i + j > 3 {
                return Err(format!(
                    "POLYNOMIAL: C{i}{j} has order {} outside 1..3",
                    i + j
                ));
            }
            if !value.is_finite() {
                return Err(format!("POLYNOMIAL: C{i}{j} = {value} is not finite"));
            }
            if seen[i][j] {
                return Err(format!("POLYNOMIAL: C{i}{j} given twice"));
            }
            seen[i][j] = true;
            coefficients[i][j] = value;
        }
        if d.len() > 3 {
            return Err(format!(
                "POLYNOMIAL: at most 3 constants D_i, got {}",
                d.len()
            ));
        }
        let law = Polynomial {
            coefficients,
            volumetric: VolumetricPotential::polynomial(d)?,
            name: "POLYNOMIAL",
        };
        let mu0 = law.initial_shear_modulus();
        if mu0.is_nan() || mu0 <= 0.0 {
            return Err(format!(
                "POLYNOMIAL: initial shear modulus 2 (C10 + C01) = {mu0} must be > 0"
            ));
        }
        Ok(law)
    }

    /// Mooney-Rivlin: U = C10 (Ī1 − 3) + C01 (Ī2 − 3) + 1/D1 (J − 1)².
    pub fn mooney_rivlin(c10: f64, c01: f64, d1: f64) -> Result<Self, String> {
        Ok(Polynomial::new(&[(1, 0, c10), (0, 1, c01)], &[d1])?.named("MOONEY-RIVLIN"))
    }

    /// The same law under another Abaqus name.
    pub(crate) fn named(mut self, name: &'static str) -> Self {
        self.name = name;
        self
    }

    /// W(Ī1, Ī2) and its partial derivatives.
    pub fn invariant_derivatives(&self, i1_bar: f64, i2_bar: f64) -> InvariantDerivatives {
        let x = i1_bar - 3.0;
        let y = i2_bar - 3.0;
        // powers[k] = x^k, with the convention 0^0 = 1.
        let px = [1.0, x, x * x, x * x * x];
        let py = [1.0, y, y * y, y * y * y];
        let mut d = InvariantDerivatives::default();
        for (i, row) in self.coefficients.iter().enumerate() {
            for (j, &cij) in row.iter().enumerate() {
                if cij == 0.0 {
                    continue;
                }
                let (fi, fj) = (i as f64, j as f64);
                d.w += cij * px[i] * py[j];
                if i >= 1 {
                    d.w1 += cij * fi * px[i - 1] * py[j];
                }
                if j >= 1 {
                    d.w2 += cij * fj * px[i] * py[j - 1];
                }
                if i >= 2 {
                    d.w11 += cij * fi * (fi - 1.0) * px[i - 2] * py[j];
                }
                if i >= 1 && j >= 1 {
                    d.w12 += cij * fi * fj * px[i - 1] * py[j - 1];
                }
                if j >= 2 {
                    d.w22 += cij * fj * (fj - 1.0) * px[i] * py[j - 2];
                }
            }
        }
        d
    }
}

impl Hyperelastic for Polynomial {
    fn abaqus_name(&self) -> &'static str {
        self.name
    }

    fn isochoric(&self, c: &Matrix3<f64>, with_tangent: bool) -> IsochoricResponse {
        isochoric_from_invariants(c, with_tangent, |i1, i2| self.invariant_derivatives(i1, i2))
    }

    fn isochoric_principal(&self, c: &Vector3<f64>) -> PrincipalIsochoric {
        principal_from_invariants(c, |i1, i2| self.invariant_derivatives(i1, i2))
    }

    fn volumetric(&self, j: f64) -> VolumetricResponse {
        self.volumetric.evaluate(j)
    }

    fn initial_shear_modulus(&self) -> f64 {
        2.0 * (self.coefficients[1][0] + self.coefficients[0][1])
    }

    fn initial_bulk_modulus(&self) -> f64 {
        self.volumetric.initial_bulk_modulus()
    }

    fn fully_incompressible(&self) -> bool {
        self.volumetric.is_incompressible()
    }
}

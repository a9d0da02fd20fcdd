//! `*HYPERELASTIC, OGDEN, N=n` (n <= 6).
//!
//! Abaqus Theory Manual, "Hyperelastic material behavior", Ogden form, with the deviatoric
//! principal stretches λ̄_a = J^{-1/3} λ_a:
//!
//! ```text
//! U  = Σ_p 2μ_p/α_p² (λ̄1^α_p + λ̄2^α_p + λ̄3^α_p − 3) + Σ_i 1/D_i (J − 1)^{2i}
//! μ0 = Σ μ_p,   K0 = 2/D1
//! ```
//!
//! With c_a = λ_a² the eigenvalues of C and N_a its eigenvectors (Holzapfel, Nonlinear Solid
//! Mechanics, §6.5 and eqs. 6.196–6.200):
//!
//! ```text
//! τ_a  = λ_a ∂W/∂λ_a        = Σ_p 2μ_p/α_p (λ̄_a^α_p − s_p/3),      s_p = Σ_b λ̄_b^α_p
//! G_ab = λ_b ∂τ_a/∂λ_b      = Σ_p 2μ_p (δ_ab λ̄_a^α_p − λ̄_a^α_p/3 − λ̄_b^α_p/3 + s_p/9)
//! S_iso = Σ_a S_a N_a⊗N_a,   S_a = τ_a / c_a
//! H_ab = (1/λ_b) ∂S_a/∂λ_b  = G_ab/(c_a c_b) − 2 δ_ab τ_a/c_a²
//! dS_iso/dE = Σ_ab H_ab (N_a⊗N_a)⊗(N_b⊗N_b) + Σ_{a<b} Θ_ab M_ab⊗M_ab,
//!             M_ab = N_a⊗N_b + N_b⊗N_a,   Θ_ab = (S_b − S_a)/(c_b − c_a)
//! ```
//!
//! Coincident stretches: when |c_b − c_a| <= 1e-5 max(c_a, c_b) the quotient Θ_ab is replaced
//! by its limit (Holzapfel eq. 6.200), ½(H_bb − H_ab), averaged with the a↔b form:
//! Θ_ab ≈ ¼(H_aa + H_bb) − ½ H_ab, which is second-order accurate in c_b − c_a; the
//! eigenvectors of a repeated eigenvalue may then be any orthonormal basis. Tested at F = I,
//! equibiaxial and nearly equibiaxial states.

use nalgebra::{Matrix3, Matrix6};

use super::{
    voigt_vector, Hyperelastic, IsochoricResponse, VolumetricPotential, VolumetricResponse,
};

/// Relative eigenvalue gap below which the coincident-stretch limit is used.
pub const COINCIDENT_STRETCH_TOLERANCE: f64 = 1e-5;

/// The Ogden form with up to six (μ_p, α_p) terms.
#[derive(Clone, Debug, PartialEq)]
pub struct Ogden {
    terms: [(f64, f64); 6],
    order: usize,
    volumetric: VolumetricPotential,
}

impl Ogden {
    /// From (μ_p, α_p) pairs (1..6 of them) and D1..DN. Errors: α_p = 0, non-finite values,
    /// μ0 = Σ μ_p <= 0, more D_i than terms, D_i < 0.
    pub fn new(terms: &[(f64, f64)], d: &[f64]) -> Result<Self, String> {
        if terms.is_empty() || terms.len() > 6 {
            return Err(format!(
                "OGDEN: 1 to 6 terms (μ_i, α_i), got {}",
                terms.len()
            ));
        }
        if d.len() > terms.len() {
            return Err(format!(
                "OGDEN: {} constants D_i for order {}",
                d.len(),
                terms.len()
            ));
        }
        let mut stored = [(0.0, 1.0); 6];
        for (index, &(mu, alpha)) in terms.iter().enumerate() {
            if !(mu.is_finite() && alpha.is_finite()) || alpha == 0.0 {
                return Err(format!(
                    "OGDEN: term {} (μ = {mu}, α = {alpha}) needs finite values and α ≠ 0",
                    index + 1
                ));
            }
            stored[index] = (mu, alpha);
        }
        let law = Ogden {
            terms: stored,
            order: terms.len(),
            volumetric: VolumetricPotential::polynomial(d)?,
        };
        let mu0 = law.initial_shear_modulus();
        if mu0.is_nan() || mu0 <= 0.0 {
            return Err(format!(
                "OGDEN: initial shear modulus Σ μ_i = {mu0} must be > 0"
            ));
        }
        Ok(law)
    }

    /// The (μ_p, α_p) terms.
    pub fn terms(&self) -> &[(f64, f64)] {
        &self.terms[..self.order]
    }

    /// W̄, the Kirchhoff-like principal values τ_a and G_ab (see the module docs) at the
    /// principal values c_a of C.
    fn principal(&self, c: &[f64; 3]) -> (f64, [f64; 3], [[f64; 3]; 3]) {
        let j = (c[0] * c[1] * c[2]).sqrt();
        let j_m23 = j.powf(-2.0 / 3.0);
        let c_bar = [c[0] * j_m23, c[1] * j_m23, c[2] * j_m23];
        let mut energy = 0.0;
        let mut tau = [0.0; 3];
        let mut g = [[0.0; 3]; 3];
        for &(mu, alpha) in self.terms() {
            let p = [
                c_bar[0].powf(0.5 * alpha),
                c_bar[1].powf(0.5 * alpha),
                c_bar[2].powf(0.5 * alpha),
            ];
            let s = p[0] + p[1] + p[2];
            energy += 2.0 * mu / (alpha * alpha) * (s - 3.0);
            for a in 0..3 {
                tau[a] += 2.0 * mu / alpha * (p[a] - s / 3.0);
                for b in 0..3 {
                    let diagonal = if a == b { p[a] } else { 0.0 };
                    g[a][b] += 2.0 * mu * (diagonal - p[a] / 3.0 - p[b] / 3.0 + s / 9.0);
                }
            }
        }
        (energy, tau, g)
    }
}

impl Hyperelastic for Ogden {
    fn abaqus_name(&self) -> &'static str {
        "OGDEN"
    }

    fn isochoric(&self, c: &Matrix3<f64>, with_tangent: bool) -> IsochoricResponse {
        let eigen = crate::material::eigen3::symmetric_eigen3(c);
        let cv = [
            eigen.eigenvalues[0],
            eigen.eigenvalues[1],
            eigen.eigenvalues[2],
        ];
        let (energy, tau, g) = self.principal(&cv);
        let directions = [
            eigen.eigenvectors.column(0).into_owned(),
            eigen.eigenvectors.column(1).into_owned(),
            eigen.eigenvectors.column(2).into_owned(),
        ];
        let principal_stress = [tau[0] / cv[0], tau[1] / cv[1], tau[2] / cv[2]];
        let mut stress = Matrix3::zeros();
        for a in 0..3 {
            stress += directions[a] * directions[a].transpose() * principal_stress[a];
        }
        let tangent = with_tangent.then(|| {
            let mut h = [[0.0; 3]; 3];
            for a in 0..3 {
                for b in 0..3 {
                    h[a][b] = g[a][b] / (cv[a] * cv[b]);
                }
                h[a][a] -= 2.0 * tau[a] / (cv[a] * cv[a]);
            }
            let projections = directions.map(|n| voigt_vector(&(n * n.transpose())));
            let mut tangent = Matrix6::zeros();
            for a in 0..3 {
                for b in 0..3 {
                    tangent += projections[a] * projections[b].transpose() * h[a][b];
                }
            }
            for (a, b) in [(0, 1), (0, 2), (1, 2)] {
                let gap = cv[b] - cv[a];
                let theta = if gap.abs() > COINCIDENT_STRETCH_TOLERANCE * cv[a].max(cv[b]) {
                    (principal_stress[b] - principal_stress[a]) / gap
                } else {
                    0.25 * (h[a][a] + h[b][b]) - 0.5 * h[a][b]
                };
                let na_nb = directions[a] * directions[b].transpose();
                let m = voigt_vector(&(na_nb + na_nb.transpose()));
                tangent += m * m.transpose() * theta;
            }
            tangent
        });
        IsochoricResponse {
            energy,
            stress,
            tangent,
        }
    }

    fn volumetric(&self, j: f64) -> VolumetricResponse {
        self.volumetric.evaluate(j)
    }

    fn initial_shear_modulus(&self) -> f64 {
        self.terms().iter().map(|&(mu, _)| mu).sum()
    }

    fn initial_bulk_modulus(&self) -> f64 {
        self.volumetric.initial_bulk_modulus()
    }

    fn fully_incompressible(&self) -> bool {
        self.volumetric.is_incompressible()
    }
}

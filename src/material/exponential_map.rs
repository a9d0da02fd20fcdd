//! The principal frame of a trial elastic stretch, shared by the inelastic networks that
//! integrate F = F_e F_i with the exponential map (`*HYSTERESIS` network B's creep, the
//! plastic network's flow): over one increment the eigenvectors of
//! b_e^tr = F C_i,n⁻¹ Fᵀ stay fixed and the update is a problem in the three principal
//! logarithmic elastic strains ε (Simo, CMAME 99, 1992, "Algorithms for static and dynamic
//! multiplicative plasticity that preserve the classical return mapping schemes of the
//! infinitesimal theory"; Reese and Govindjee, IJSS 35, 1998).

use nalgebra::{Matrix3, Vector3};

use super::hyperelastic::Hyperelastic;

/// What stays fixed in the principal frame over one increment.
pub struct Frame {
    /// Principal logarithmic strains of b_e^tr.
    pub trial: Vector3<f64>,
    /// Eigenvectors of b_e^tr (columns).
    pub axes: Matrix3<f64>,
    /// n_iᵀ (F Fᵀ) n_i: with ε they give tr C_i = Σ exp(−2ε_i) b_ii.
    pub b_diagonal: Vector3<f64>,
    pub jacobian: f64,
}

impl Frame {
    /// The frame of b_e^tr = F C_i⁻¹ Fᵀ at deformation `f` and inelastic right Cauchy-Green
    /// tensor `c_inelastic` (None unless b_e^tr is positive definite).
    pub fn of(f: &Matrix3<f64>, c_inelastic: &Matrix3<f64>) -> Option<Frame> {
        let c_inv = c_inelastic.try_inverse()?;
        let be = f * c_inv * f.transpose();
        let eigen = super::eigen3::symmetric_eigen3(&(0.5 * (be + be.transpose())));
        if eigen.eigenvalues.iter().any(|&l| l.is_nan() || l <= 0.0) {
            return None;
        }
        let b = f * f.transpose();
        let axes = eigen.eigenvectors;
        let b_diagonal = Vector3::from_fn(|i, _| {
            let n = axes.column(i);
            n.dot(&(b * n))
        });
        Some(Frame {
            trial: eigen.eigenvalues.map(|l| 0.5 * l.ln()),
            axes,
            b_diagonal,
            jacobian: f.determinant(),
        })
    }

    /// At the converged elastic strains `eps`: the network's PK2 stress from its principal
    /// Kirchhoff stresses `kirchhoff`, and the new inelastic tensor
    /// C_i = Fᵀ b_e⁻¹ F, made unimodular (the flows are isochoric: the round-off drift of
    /// det C_i is removed).
    pub fn end_state(
        &self,
        f: &Matrix3<f64>,
        eps: &Vector3<f64>,
        kirchhoff: &Vector3<f64>,
    ) -> (Matrix3<f64>, Matrix3<f64>) {
        let axes = &self.axes;
        let tau = axes * Matrix3::from_diagonal(kirchhoff) * axes.transpose();
        let be_inv =
            axes * Matrix3::from_diagonal(&eps.map(|e| (-2.0 * e).exp())) * axes.transpose();
        let mut c_inelastic = f.transpose() * be_inv * f;
        c_inelastic = 0.5 * (c_inelastic + c_inelastic.transpose());
        let det = c_inelastic.determinant();
        if det > 0.0 {
            c_inelastic /= det.cbrt();
        }
        let f_inv = f.try_inverse().unwrap_or_else(Matrix3::identity);
        (f_inv * tau * f_inv.transpose(), c_inelastic)
    }
}

/// A network's response in the principal frame: Kirchhoff principal stresses, their
/// derivatives with respect to the logarithmic elastic strains, and the isochoric energy.
pub struct PrincipalResponse {
    pub kirchhoff: Vector3<f64>,
    pub stiffness: Matrix3<f64>,
    pub energy: f64,
}

/// `scale` times the isochoric response of `law` at logarithmic elastic strains `eps`
/// (the network shares network A's potential, scaled by its stiffness ratio).
pub fn principal_response(
    law: &dyn Hyperelastic,
    scale: f64,
    eps: &Vector3<f64>,
) -> PrincipalResponse {
    let stretch2 = eps.map(|e| (2.0 * e).exp());
    let iso = law.isochoric_principal(&stretch2);
    let tangent = iso.tangent;
    let kirchhoff = Vector3::from_fn(|i, _| scale * stretch2[i] * iso.stress[i]);
    // τ_i = λ_i² S_ii, dE_jj/dε_j = λ_j²: dτ_i/dε_j = 2 δ_ij τ_i + λ_i² D_ij λ_j².
    let stiffness = Matrix3::from_fn(|i, j| {
        let diagonal = if i == j { 2.0 * kirchhoff[i] } else { 0.0 };
        diagonal + scale * stretch2[i] * tangent[(i, j)] * stretch2[j]
    });
    PrincipalResponse {
        kirchhoff,
        stiffness,
        energy: scale * iso.energy,
    }
}

/// P_dev A: the deviatoric part of each column of `a` (its column mean removed), the
/// derivative of a principal deviator, dev τ, from that of τ (dτ/dε → d dev τ/dε).
pub fn deviatoric_columns(a: &Matrix3<f64>) -> Matrix3<f64> {
    let mut out = *a;
    for j in 0..3 {
        let column_mean = (0..3).map(|i| a[(i, j)]).sum::<f64>() / 3.0;
        for i in 0..3 {
            out[(i, j)] -= column_mean;
        }
    }
    out
}

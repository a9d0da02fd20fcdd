//! Tensor helpers shared by the constitutive laws: Voigt conversion (Abaqus order 11, 22,
//! 33, 12, 13, 23) and the volumetric tangent.

use nalgebra::{Matrix3, Matrix6};

/// Voigt index pairs in Abaqus order.
pub const VOIGT: [(usize, usize); 6] = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];

/// Fourth-order tensor component builder: `A[I][J] = f(i,j,k,l)` over Voigt pairs
/// (symmetrised in the minor indices by the caller's `f`).
/// J^{-1/3} for J > 0 without a libm call: a bit-level first guess (within 10 %) refined by
/// five Newton steps y ← y (4 − J y³)/3 on y⁻³ = J (quadratic convergence, then rounding). On targets without hardware FMA the library `cbrt` is a software routine
/// that costs more than a whole neo-Hookean stress; this is what the force loops use.
#[inline]
pub fn inverse_cube_root(j: f64) -> f64 {
    if !(j > 0.0 && j.is_finite()) {
        return j.powf(-1.0 / 3.0);
    }
    inverse_cube_root_refine(j, inverse_cube_root_guess(j))
}

/// The first guess of [`inverse_cube_root`] (J > 0 finite): the bits of J^{-1/3}, exponent
/// and mantissa scaled by −1/3 around the bias (within 10 %). Split from the Newton steps so
/// that batched loops run the integer part in one pass and the floating-point part in SIMD
/// lanes.
#[inline(always)]
pub fn inverse_cube_root_guess(j: f64) -> f64 {
    const BIAS: u64 = 0x3FF0_0000_0000_0000;
    let bits = j.to_bits() as i64 - BIAS as i64;
    f64::from_bits((BIAS as i64 - bits / 3) as u64)
}

/// The five Newton steps y ← y (4 − J y³)/3 of [`inverse_cube_root`] from the guess `y`.
#[inline(always)]
pub fn inverse_cube_root_refine(j: f64, mut y: f64) -> f64 {
    for _ in 0..5 {
        y *= (4.0 - j * y * y * y) * (1.0 / 3.0);
    }
    y
}

pub fn voigt_from(f: impl Fn(usize, usize, usize, usize) -> f64) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    for (a, &(i, j)) in VOIGT.iter().enumerate() {
        for (b, &(k, l)) in VOIGT.iter().enumerate() {
            m[(a, b)] = f(i, j, k, l);
        }
    }
    m
}

/// Volumetric material tangent of S_vol = J U'(J) C⁻¹:
/// (J U' + J² U'') C⁻¹⊗C⁻¹ − 2 J U' C⁻¹⊙C⁻¹, with (C⁻¹⊙C⁻¹)_ijkl = ½(C⁻¹_ik C⁻¹_jl + C⁻¹_il C⁻¹_jk)
/// (Holzapfel, Nonlinear Solid Mechanics, eq. 6.166).
pub fn volumetric_tangent(c: &Matrix3<f64>, j: f64, du: f64, d2u: f64) -> Matrix6<f64> {
    let ci = c.try_inverse().unwrap_or_else(Matrix3::identity);
    let p_tilde = j * du + j * j * d2u;
    voigt_from(|i, jj, k, l| {
        p_tilde * ci[(i, jj)] * ci[(k, l)]
            - j * du * (ci[(i, k)] * ci[(jj, l)] + ci[(i, l)] * ci[(jj, k)])
    })
}

/// U = √C (None unless C is positive definite).
pub fn stretch_tensor(c: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let eigen = super::eigen3::symmetric_eigen3(c);
    if eigen.eigenvalues.iter().any(|&l| l.is_nan() || l <= 0.0) {
        return None;
    }
    let v = eigen.eigenvectors;
    Some(v * Matrix3::from_diagonal(&eigen.eigenvalues.map(f64::sqrt)) * v.transpose())
}

/// A symmetric tensor from its six Voigt components (tensor components, Abaqus order): the
/// internal variables C_cr, C_p of the inelastic networks.
pub fn read_symmetric(v: &[f64]) -> Matrix3<f64> {
    let mut m = Matrix3::zeros();
    for (k, &(i, j)) in VOIGT.iter().enumerate() {
        m[(i, j)] = v[k];
        m[(j, i)] = v[k];
    }
    m
}

/// The six Voigt components (tensor components, Abaqus order) of a symmetric tensor.
pub fn write_symmetric(m: &Matrix3<f64>, v: &mut [f64]) {
    for (k, &(i, j)) in VOIGT.iter().enumerate() {
        v[k] = m[(i, j)];
    }
}

/// dS/dE (Voigt, engineering shear) of a stress that depends on the deformation through C
/// only, by central differences of `stress_at(U)` at U = √(C ± δC) (Miehe 1996, "Numerical
/// computation of algorithmic (consistent) tangent moduli in large-strain computational
/// inelasticity", CMAME 134): the algorithmic tangent of an inelastic update when
/// `stress_at` is the converged update from the increment's fixed start state. `h` is the
/// perturbation of the Green strain. Objectivity makes F = U a valid representative.
pub fn tangent_by_perturbation(
    c: &Matrix3<f64>,
    h: f64,
    mut stress_at: impl FnMut(&Matrix3<f64>) -> Result<Matrix3<f64>, String>,
) -> Result<Matrix6<f64>, String> {
    let mut tangent = Matrix6::zeros();
    for (column, &(k, l)) in VOIGT.iter().enumerate() {
        let mut stresses = [Matrix3::zeros(); 2];
        for (side, sign) in [1.0, -1.0].into_iter().enumerate() {
            // Engineering shear: γ_kl = 2 E_kl, so C_kl and C_lk move by h each.
            let mut perturbed = *c;
            if k == l {
                perturbed[(k, k)] += sign * 2.0 * h;
            } else {
                perturbed[(k, l)] += sign * h;
                perturbed[(l, k)] += sign * h;
            }
            let u = stretch_tensor(&perturbed)
                .ok_or_else(|| "a perturbed state is not positive definite".to_string())?;
            stresses[side] = stress_at(&u)?;
        }
        let derivative = (stresses[0] - stresses[1]) / (2.0 * h);
        for (row, &(i, j)) in VOIGT.iter().enumerate() {
            tangent[(row, column)] = derivative[(i, j)];
        }
    }
    Ok(tangent)
}

#[cfg(test)]
mod cube_root_tests {
    use super::inverse_cube_root;

    /// Requirement: J^{-1/3} to 4 ulp over the range of volume ratios an analysis meets and far
    /// beyond (1e-12 … 1e12), and the exact value at 1.
    #[test]
    fn inverse_cube_root_is_exact_to_rounding() {
        assert_eq!(inverse_cube_root(1.0), 1.0);
        let mut x: f64 = 1e-12;
        while x < 1e12 {
            let exact = 1.0 / x.cbrt();
            let y = inverse_cube_root(x);
            assert!(
                (y - exact).abs() <= 4.0 * f64::EPSILON * exact,
                "{x}: {y} vs {exact}"
            );
            x *= 1.0137;
        }
    }
}

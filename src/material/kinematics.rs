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

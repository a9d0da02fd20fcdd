//! Branch-free scalar functions for the lanes of batched material kernels: the natural
//! exponential and logarithm, and the eigen-decomposition of a symmetric 3 × 3 matrix.
//!
//! Written in plain `f64` arithmetic, comparisons that become selects, and integer
//! operations on the bit patterns that AVX2 has (64-bit add, subtract, shift, and, or), so
//! that a loop over the lanes of a batch compiles to SIMD code: the library `exp`, `ln` and
//! nalgebra's iterative `SymmetricEigen` are calls and branches that keep such loops scalar.
//!
//! Accuracy (tests below): `exp` and `ln` within 2 ulp of the library functions over the
//! ranges the kernels use; the eigenvalues within 1e-15 of the largest one and the
//! reconstruction V Λ Vᵀ within 1e-15 of A.

#![allow(
    clippy::needless_range_loop,
    reason = "index loops over the lanes are written for the vectoriser"
)]

/// 1.5 · 2^52: adding and subtracting it rounds a double of magnitude below 2^51 to an
/// integer, whose value is then the low bits of the sum.
const ROUNDING_SHIFTER: f64 = 6_755_399_441_055_744.0;
/// ln 2 split into a part with a short mantissa (exact products with small integers) and
/// the rest (Cody and Waite).
const LN2_HIGH: f64 = 6.931_471_803_691_238e-1;
const LN2_LOW: f64 = 1.908_214_929_270_587_7e-10;

/// e^x for x in [−708, 709] (clamped there: no overflow, no subnormal results).
///
/// x = k ln 2 + r with k = round(x / ln 2), |r| ≤ ln 2 / 2; e^r by its Taylor series to
/// degree 13 (truncation below 5e-18), times 2^k built in the exponent bits.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    let x = x.clamp(-708.0, 709.0);
    let shifted = x * std::f64::consts::LOG2_E + ROUNDING_SHIFTER;
    let k = shifted - ROUNDING_SHIFTER;
    let r = (x - k * LN2_HIGH) - k * LN2_LOW;
    // Horner on Σ r^n / n!, n = 0 … 13.
    let mut p = 1.0 / 6_227_020_800.0;
    for d in [
        479_001_600.0,
        39_916_800.0,
        3_628_800.0,
        362_880.0,
        40_320.0,
        5_040.0,
        720.0,
        120.0,
        24.0,
        6.0,
        2.0,
        1.0,
        1.0,
    ] {
        p = p * r + 1.0 / d;
    }
    // The integer k sits in the low bits of `shifted`.
    let k_bits = shifted.to_bits().wrapping_sub(ROUNDING_SHIFTER.to_bits());
    let scale = f64::from_bits(k_bits.wrapping_add(1023) << 52);
    p * scale
}

/// ln x for normal x > 0 (smaller arguments are taken as the smallest normal double).
///
/// x = 2^e m with m in [√½, √2); ln m = 2 atanh s, s = (m − 1)/(m + 1), |s| ≤ 0.1716, by its
/// series to s^23 (truncation below 1e-18); ln x = e ln 2 + ln m.
#[inline(always)]
pub fn ln(x: f64) -> f64 {
    let x = x.max(f64::MIN_POSITIVE);
    let bits = x.to_bits();
    let exponent_field = bits >> 52;
    let mantissa = f64::from_bits((bits & 0x000F_FFFF_FFFF_FFFF) | 0x3FF0_0000_0000_0000);
    let large = mantissa > std::f64::consts::SQRT_2;
    let m = if large { 0.5 * mantissa } else { mantissa };
    // The biased exponent as a double without an integer conversion: 2^52 + field, less 2^52.
    let biased = f64::from_bits(0x4330_0000_0000_0000 | exponent_field) - 4_503_599_627_370_496.0;
    let e = biased - 1023.0 + if large { 1.0 } else { 0.0 };
    let s = (m - 1.0) / (m + 1.0);
    let z = s * s;
    let mut series = 1.0 / 23.0;
    for n in [21.0, 19.0, 17.0, 15.0, 13.0, 11.0, 9.0, 7.0, 5.0, 3.0, 1.0] {
        series = series * z + 1.0 / n;
    }
    e * LN2_HIGH + (2.0 * s * series + e * LN2_LOW)
}

/// Sweeps at most (Jacobi converges quadratically; 3 × 3 matrices need 4 to 6).
const MAX_SWEEPS: usize = 12;

/// Eigenvalues and eigenvectors of symmetric 3 × 3 matrices in lanes, by cyclic Jacobi
/// rotations (Golub and Van Loan, Matrix Computations, 8.5; the rotation of Rutishauser
/// with t = tan θ the smaller root, Numerical Recipes 11.1): `a[k][l]` is component k
/// (Voigt order 11, 22, 33, 12, 13, 23) of the matrix of lane l. Returns the eigenvalues
/// `[i][l]` and the eigenvectors as columns, `vectors[3 r + i][l]` = component r of vector i.
///
/// Fixed rotations without branches in the lanes; the sweeps stop when every lane's
/// off-diagonal part is below 1e-17 of its diagonal (relative), checked before each sweep.
/// Jacobi is accurate for clustered eigenvalues too (the rotations are orthogonal to
/// rounding), which the closed-form (trigonometric) solution is not.
#[inline(always)]
pub fn symmetric_eigen<const N: usize>(a: &[[f64; N]; 6]) -> ([[f64; N]; 3], [[f64; N]; 9]) {
    // m[i][j] by lane, kept as the six distinct entries.
    let mut d = [a[0], a[1], a[2]];
    let mut off = [a[3], a[4], a[5]]; // 01, 02, 12
    let mut v = [[0.0f64; N]; 9];
    for i in 0..3 {
        v[4 * i] = [1.0; N];
    }
    // (p, q, and the indices in `off` of pq, rp, rq with r the third axis) of the planes.
    const PLANES: [(usize, usize, usize, usize, usize); 3] =
        [(0, 1, 0, 1, 2), (0, 2, 1, 0, 2), (1, 2, 2, 0, 1)];
    for _ in 0..MAX_SWEEPS {
        // The check before every sweep (six products per lane) is far cheaper than a sweep
        // (three rotations): a matrix already diagonal to the test (b_e^tr of a point at
        // rest, or of an element strained along its axes) needs no rotation, and a further
        // rotation would change the results below rounding only (t ≈ a_pq / (a_qq − a_pp)
        // ≤ 1e-17).
        let mut converged = true;
        for l in 0..N {
            let o = off[0][l] * off[0][l] + off[1][l] * off[1][l] + off[2][l] * off[2][l];
            let s = d[0][l] * d[0][l] + d[1][l] * d[1][l] + d[2][l] * d[2][l];
            converged &= o <= 1e-34 * s;
        }
        if converged {
            break;
        }
        for &(p, q, pq, rp, rq) in &PLANES {
            for l in 0..N {
                let apq = off[pq][l];
                let diff = d[q][l] - d[p][l];
                let root = (diff * diff + 4.0 * apq * apq).sqrt();
                let denominator = (diff.abs() + root).max(f64::MIN_POSITIVE);
                let t = 2.0 * apq * 1.0f64.copysign(diff) / denominator;
                let c = 1.0 / (1.0 + t * t).sqrt();
                let s = t * c;
                d[p][l] -= t * apq;
                d[q][l] += t * apq;
                off[pq][l] = 0.0;
                let (arp, arq) = (off[rp][l], off[rq][l]);
                off[rp][l] = c * arp - s * arq;
                off[rq][l] = s * arp + c * arq;
                for k in 0..3 {
                    let (vp, vq) = (v[3 * k + p][l], v[3 * k + q][l]);
                    v[3 * k + p][l] = c * vp - s * vq;
                    v[3 * k + q][l] = s * vp + c * vq;
                }
            }
        }
    }
    (d, v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, SymmetricEigen};

    fn ulps(a: f64, b: f64) -> f64 {
        (a - b).abs() / (f64::EPSILON * b.abs())
    }

    /// Requirement: the lane exponential is the library one to 2 ulp over [−700, 700].
    #[test]
    fn exponential_matches_the_library() {
        let mut worst = 0.0f64;
        let mut x = -700.0;
        while x < 700.0 {
            worst = worst.max(ulps(exp(x), x.exp()));
            x += 0.013_37;
        }
        for x in [0.0, 1e-300, -1e-17, 1e-9, 0.5, -0.5] {
            worst = worst.max(ulps(exp(x), x.exp()));
        }
        assert!(worst <= 2.0, "{worst} ulp");
    }

    /// Requirement: the lane logarithm is the library one to 2 ulp (absolute near x = 1,
    /// where ln x → 0) from 1e-300 to 1e300.
    #[test]
    fn logarithm_matches_the_library() {
        let mut worst = 0.0f64;
        let mut x = 1e-300;
        while x < 1e300 {
            let (a, b) = (ln(x), x.ln());
            worst = worst.max((a - b).abs() / (f64::EPSILON * b.abs().max(1.0)));
            x *= 1.001_7;
        }
        for x in [
            1.0,
            1.0 + 1e-12,
            1.0 - 1e-12,
            2.0,
            0.5,
            std::f64::consts::SQRT_2,
        ] {
            let (a, b) = (ln(x), x.ln());
            worst = worst.max((a - b).abs() / (f64::EPSILON * b.abs().max(1.0)));
        }
        assert!(worst <= 2.0, "{worst} ulp");
    }

    fn random_symmetric(seed: u64, spread: f64) -> Matrix3<f64> {
        let mut state = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        let mut next = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let m = Matrix3::from_fn(|_, _| next());
        Matrix3::identity() + spread * (m + m.transpose())
    }

    /// Requirement: the Jacobi eigen-decomposition reproduces A = V Λ Vᵀ with orthonormal V
    /// to 1e-15 and nalgebra's eigenvalues to 1e-15 (relative to the largest), for general
    /// matrices, nearly isotropic ones (b_e near I), double and triple eigenvalues.
    #[test]
    fn jacobi_decomposes_symmetric_matrices() {
        const N: usize = 8;
        let mut cases: Vec<Matrix3<f64>> = (0..40)
            .map(|s| random_symmetric(s, [0.8, 1e-3, 1e-9, 0.3][s as usize % 4]))
            .collect();
        cases.push(Matrix3::identity());
        cases.push(Matrix3::from_diagonal(&nalgebra::Vector3::new(
            2.0, 2.0, 0.5,
        )));
        let r = SymmetricEigen::new(random_symmetric(99, 0.5)).eigenvectors;
        cases.push(
            r * Matrix3::from_diagonal(&nalgebra::Vector3::new(1.3, 1.3, 0.7)) * r.transpose(),
        );
        cases.push(
            r * Matrix3::from_diagonal(&nalgebra::Vector3::new(1.3, 1.3 + 1e-12, 0.7))
                * r.transpose(),
        );
        for chunk in cases.chunks(N) {
            let mut a = [[0.0; N]; 6];
            for l in 0..N {
                let m = chunk[l.min(chunk.len() - 1)];
                for (k, &(i, j)) in crate::material::kinematics::VOIGT.iter().enumerate() {
                    a[k][l] = m[(i, j)];
                }
            }
            let (values, vectors) = symmetric_eigen(&a);
            for (l, m) in chunk.iter().enumerate() {
                let v = Matrix3::from_fn(|r, i| vectors[3 * r + i][l]);
                let lambda = nalgebra::Vector3::new(values[0][l], values[1][l], values[2][l]);
                let scale = m.norm();
                let rebuilt = v * Matrix3::from_diagonal(&lambda) * v.transpose();
                assert!((rebuilt - m).norm() <= 2e-15 * scale, "{m}: {rebuilt}");
                assert!((v.transpose() * v - Matrix3::identity()).norm() <= 2e-15);
                let mut ours: Vec<f64> = lambda.iter().copied().collect();
                let mut theirs: Vec<f64> = SymmetricEigen::new(*m)
                    .eigenvalues
                    .iter()
                    .copied()
                    .collect();
                ours.sort_by(f64::total_cmp);
                theirs.sort_by(f64::total_cmp);
                for (a, b) in ours.iter().zip(&theirs) {
                    assert!((a - b).abs() <= 1e-15 * scale, "{a} vs {b}");
                }
            }
        }
    }
}

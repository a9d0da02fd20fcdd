//! Eigenvalues and eigenvectors of one symmetric 3 × 3 matrix, by cyclic Jacobi rotations.
//!
//! The principal values of strain and stretch tensors (logarithmic strain output, U = √C,
//! Ogden's principal stretches, the exponential map of the inelastic networks) need this
//! decomposition once per point. nalgebra's general `SymmetricEigen` (Householder
//! tridiagonalisation, then implicit QR) costs about 0.5 µs for a 3 × 3; Kopp ("Efficient
//! numerical diagonalization of hermitian 3 × 3 matrices", Int. J. Mod. Phys. C 19, 2008)
//! compares the methods: the closed-form (trigonometric) eigenvalues are fastest but lose
//! half the digits of nearly equal eigenvalues and their eigenvectors, while Jacobi is
//! accurate to a few ulps in every case and, for 3 × 3, as fast as QL.
//!
//! Cyclic Jacobi (Golub and Van Loan, Matrix Computations, 4th ed., 8.5.2): sweeps of the
//! rotations in the planes (0, 1), (0, 2), (1, 2), each zeroing its off-diagonal entry,
//! A ← Jᵀ A J, V ← V J. With θ = (a_qq − a_pp)/(2 a_pq), the rotation is t = tan φ the
//! smaller root of t² + 2θt − 1 = 0, t = sgn θ/(|θ| + √(θ² + 1)), c = 1/√(1 + t²),
//! s = t c, τ = s/(1 + c), and (Rutishauser's form, Numerical Recipes 3rd ed., 11.1)
//!   a_pp ← a_pp − t a_pq, a_qq ← a_qq + t a_pq, a_pq ← 0,
//!   a_rp ← a_rp − s (a_rq + τ a_rp), a_rq ← a_rq + s (a_rp − τ a_rq),
//! and the same update for the columns p, q of V. An off-diagonal entry that can no longer
//! change the diagonal entries in floating point (100 |a_pq| below half an ulp of both
//! |a_pp| and |a_qq|) is set to zero without a rotation, and the sweeps end when all three
//! are zero: convergence is quadratic, so a general matrix needs three or four sweeps with
//! rotations, and a diagonal matrix none.
//!
//! The matrix is first scaled by a power of two (exact) so that its largest entry is of
//! order one: the squares of the rotation formulas neither overflow for entries near 1e300
//! nor underflow for entries near 1e-300.

use nalgebra::{Matrix3, Vector3};

/// Sweeps at most: convergence is quadratic, 3 × 3 matrices need at most 6 (a safety net
/// against a non-finite input, which never converges).
const MAX_SWEEPS: usize = 16;

/// The planes (p, q) of the rotations in a sweep, with r the third axis.
const PLANES: [(usize, usize, usize); 3] = [(0, 1, 2), (0, 2, 1), (1, 2, 0)];

/// Eigen-decomposition A = V diag(λ) Vᵀ of a symmetric 3 × 3 matrix.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SymmetricEigen3 {
    /// The eigenvalues λ_k, in no particular order.
    pub eigenvalues: Vector3<f64>,
    /// The orthonormal eigenvectors, column k for λ_k.
    pub eigenvectors: Matrix3<f64>,
}

impl SymmetricEigen3 {
    /// f(A) = Σ_k f(λ_k) v_k v_kᵀ, the isotropic tensor function of A.
    pub fn function(&self, f: impl Fn(f64) -> f64) -> Matrix3<f64> {
        let v = &self.eigenvectors;
        let g = self.eigenvalues.map(f);
        Matrix3::from_fn(|i, j| {
            g[0] * v[(i, 0)] * v[(j, 0)]
                + g[1] * v[(i, 1)] * v[(j, 1)]
                + g[2] * v[(i, 2)] * v[(j, 2)]
        })
    }
}

/// The eigenvalues and eigenvectors of the symmetric matrix `a` (only its lower triangle,
/// diagonal included, is read, as nalgebra's `SymmetricEigen::new` does). A zero matrix
/// gives zero eigenvalues and V = I; a matrix with a non-finite entry gives NaN
/// eigenvalues.
pub fn symmetric_eigen3(a: &Matrix3<f64>) -> SymmetricEigen3 {
    let entries = [
        a[(0, 0)],
        a[(1, 1)],
        a[(2, 2)],
        a[(1, 0)],
        a[(2, 0)],
        a[(2, 1)],
    ];
    let largest = entries.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if !largest.is_finite() || entries.iter().any(|x| x.is_nan()) {
        return SymmetricEigen3 {
            eigenvalues: Vector3::repeat(f64::NAN),
            eigenvectors: Matrix3::repeat(f64::NAN),
        };
    }
    if largest == 0.0 {
        return SymmetricEigen3 {
            eigenvalues: Vector3::zeros(),
            eigenvectors: Matrix3::identity(),
        };
    }
    let scale = power_of_two_near_reciprocal(largest);
    // m[i][j] of the scaled matrix, kept symmetric.
    let mut m = [[0.0f64; 3]; 3];
    for i in 0..3 {
        for j in 0..=i {
            m[i][j] = a[(i, j)] * scale;
            m[j][i] = m[i][j];
        }
    }
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    if m[0][1] != 0.0 || m[0][2] != 0.0 || m[1][2] != 0.0 {
        v = starting_frame(&m);
        m = rotated(&m, &v);
    }
    for _ in 0..MAX_SWEEPS {
        if m[0][1] == 0.0 && m[0][2] == 0.0 && m[1][2] == 0.0 {
            break;
        }
        for &(p, q, r) in &PLANES {
            rotate(&mut m, &mut v, p, q, r);
        }
    }
    SymmetricEigen3 {
        eigenvalues: Vector3::new(m[0][0] / scale, m[1][1] / scale, m[2][2] / scale),
        eigenvectors: Matrix3::new(
            v[0][0], v[0][1], v[0][2], v[1][0], v[1][1], v[1][2], v[2][0], v[2][1], v[2][2],
        ),
    }
}

/// An orthonormal frame (rows: components, columns: vectors) whose first column is close
/// to the eigenvector of the eigenvalue farthest from the other two, so that the Jacobi
/// sweeps that follow have one full rotation to do (in the plane of the other two) and
/// round-off to remove.
///
/// That eigenvalue in closed form (Smith, "Eigenvalues of a symmetric 3 × 3 matrix",
/// Commun. ACM 4, 1961): with the deviator S = M − (tr M/3) I, p = √(tr S²/6) and
/// cos 3φ = det(S/p)/2, the eigenvalues are tr M/3 + 2p cos(φ + 2πk/3); the largest
/// (k = 0) is the isolated one when cos 3φ ≥ 0, else the smallest (k = 1), and both are
/// well conditioned in φ there. Its eigenvector is the largest cross product of two rows
/// of S/p − 2cos(φ + 2πk/3) I (Kopp 2008, section 3.2); the other two columns complete it
/// to a right-handed frame. A poor start (round-off in φ) costs sweeps, never accuracy.
fn starting_frame(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mean = (m[0][0] + m[1][1] + m[2][2]) / 3.0;
    let mut dev = *m;
    for (i, row) in dev.iter_mut().enumerate() {
        row[i] -= mean;
    }
    let j2 = 0.5 * (dev[0][0] * dev[0][0] + dev[1][1] * dev[1][1] + dev[2][2] * dev[2][2])
        + dev[0][1] * dev[0][1]
        + dev[0][2] * dev[0][2]
        + dev[1][2] * dev[1][2];
    // Entries are of order one: a deviator below 1e-100 is nothing to resolve.
    if j2 < 1e-200 {
        return identity;
    }
    let inverse_p = 1.0 / (j2 / 3.0).sqrt();
    for row in dev.iter_mut() {
        for x in row.iter_mut() {
            *x *= inverse_p;
        }
    }
    let det = dev[0][0] * (dev[1][1] * dev[2][2] - dev[1][2] * dev[1][2])
        - dev[0][1] * (dev[0][1] * dev[2][2] - dev[1][2] * dev[0][2])
        + dev[0][2] * (dev[0][1] * dev[1][2] - dev[1][1] * dev[0][2]);
    let cos_3phi = (0.5 * det).clamp(-1.0, 1.0);
    let phi = cos_3phi.acos() / 3.0;
    let (sin_phi, cos_phi) = phi.sin_cos();
    // cos(φ + 2π/3) = −½ cos φ − (√3/2) sin φ.
    let shift = if cos_3phi >= 0.0 {
        2.0 * cos_phi
    } else {
        -cos_phi - 3.0f64.sqrt() * sin_phi
    };
    for (i, row) in dev.iter_mut().enumerate() {
        row[i] -= shift;
    }
    let cross = |a: &[f64; 3], b: &[f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let norm2 = |a: &[f64; 3]| a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
    let candidates = [
        cross(&dev[0], &dev[1]),
        cross(&dev[0], &dev[2]),
        cross(&dev[1], &dev[2]),
    ];
    let mut first = candidates[0];
    for c in &candidates[1..] {
        if norm2(c) > norm2(&first) {
            first = *c;
        }
    }
    let n2 = norm2(&first);
    if n2 < 1e-200 || !n2.is_finite() {
        return identity;
    }
    let inverse = 1.0 / n2.sqrt();
    let first = first.map(|x| x * inverse);
    // A unit vector normal to the first: its cross product with the axis it is least along.
    let axis = (0..3)
        .min_by(|&i, &j| first[i].abs().total_cmp(&first[j].abs()))
        .unwrap_or(0);
    let mut e = [0.0; 3];
    e[axis] = 1.0;
    let second = cross(&first, &e);
    let inverse = 1.0 / norm2(&second).sqrt();
    let second = second.map(|x| x * inverse);
    let third = cross(&first, &second);
    let mut v = [[0.0; 3]; 3];
    for i in 0..3 {
        v[i] = [first[i], second[i], third[i]];
    }
    v
}

/// Vᵀ M V, symmetric.
fn rotated(m: &[[f64; 3]; 3], v: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut mv = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            mv[i][j] = m[i][0] * v[0][j] + m[i][1] * v[1][j] + m[i][2] * v[2][j];
        }
    }
    let mut b = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..=i {
            b[i][j] = v[0][i] * mv[0][j] + v[1][i] * mv[1][j] + v[2][i] * mv[2][j];
            b[j][i] = b[i][j];
        }
    }
    b
}

/// The Jacobi rotation in the plane (p, q) that zeroes m_pq (see the module comment).
///
/// With d = a_qq − a_pp, σ = sgn d, r = √(d² + 4a_pq²) and w = |d| + r, the smaller root is
/// t = 2σ a_pq / w, and since w² + 4a_pq² = 2rw, c = w/√(2rw), s = 2σ a_pq/√(2rw),
/// t = 4σ a_pq r/(2rw): two square roots and one division, where the textbook form takes
/// four divisions. Below |a_pq| = 1e-8 |d| (the last sweeps) t = a_pq/d (relative error
/// (a_pq/d)² < 1e-16) and c = 1: one division.
#[inline(always)]
fn rotate(m: &mut [[f64; 3]; 3], v: &mut [[f64; 3]; 3], p: usize, q: usize, r: usize) {
    let apq = m[p][q];
    if apq == 0.0 {
        return;
    }
    let (app, aqq) = (m[p][p], m[q][q]);
    let g = 100.0 * apq.abs();
    // Negligible against both diagonal entries (Numerical Recipes' test), or against the
    // scaled matrix's largest entry (of order one), where the squares below would underflow.
    if (app.abs() + g == app.abs() && aqq.abs() + g == aqq.abs()) || apq.abs() < 1e-150 {
        m[p][q] = 0.0;
        m[q][p] = 0.0;
        return;
    }
    let d = aqq - app;
    let (t, c, s) = if apq.abs() < 1e-8 * d.abs() {
        let t = apq / d;
        (t, 1.0, t)
    } else {
        let root = (d * d + 4.0 * apq * apq).sqrt();
        let w = d.abs() + root;
        let two_sigma_apq = 2.0 * apq * 1.0f64.copysign(d);
        let inverse = 1.0 / (2.0 * root * w).sqrt();
        let s = two_sigma_apq * inverse;
        (
            2.0 * two_sigma_apq * root * inverse * inverse,
            w * inverse,
            s,
        )
    };
    m[p][p] = app - t * apq;
    m[q][q] = aqq + t * apq;
    m[p][q] = 0.0;
    m[q][p] = 0.0;
    let (arp, arq) = (m[r][p], m[r][q]);
    m[r][p] = c * arp - s * arq;
    m[r][q] = s * arp + c * arq;
    m[p][r] = m[r][p];
    m[q][r] = m[r][q];
    for row in v.iter_mut() {
        let (vp, vq) = (row[p], row[q]);
        row[p] = c * vp - s * vq;
        row[q] = s * vp + c * vq;
    }
}

/// 2^k with 2^k · x in [1, 2) for a positive finite x, k limited to the normal range
/// (a subnormal x ends below 1, which the rotations do not mind).
fn power_of_two_near_reciprocal(x: f64) -> f64 {
    let biased_exponent = ((x.to_bits() >> 52) & 0x7ff) as i64;
    let k = (1023 - biased_exponent).clamp(-1022, 1023);
    f64::from_bits(((k + 1023) as u64) << 52)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Rotation3, SymmetricEigen};

    /// A reproducible stream of numbers in [−1, 1) (64-bit LCG, Knuth's MMIX constants).
    struct Numbers(u64);

    impl Numbers {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }

        fn symmetric(&mut self) -> Matrix3<f64> {
            let mut a = Matrix3::zeros();
            for i in 0..3 {
                for j in 0..=i {
                    a[(i, j)] = self.next();
                    a[(j, i)] = a[(i, j)];
                }
            }
            a
        }

        fn rotation(&mut self) -> Matrix3<f64> {
            let axis = Vector3::new(self.next(), self.next(), self.next());
            Rotation3::new(axis * 3.0).into_inner()
        }
    }

    fn sorted(v: &Vector3<f64>) -> [f64; 3] {
        let mut s = [v[0], v[1], v[2]];
        s.sort_by(f64::total_cmp);
        s
    }

    /// The checks every decomposition must pass: ‖A v_k − λ_k v_k‖ ≤ 1e-13 ‖A‖ for each
    /// pair and ‖VᵀV − I‖ ≤ 1e-14 (Frobenius norms).
    fn assert_eigen_pairs(a: &Matrix3<f64>, eigen: &SymmetricEigen3) {
        let norm = a.norm();
        for k in 0..3 {
            let v = eigen.eigenvectors.column(k);
            let residual = (a * v - v * eigen.eigenvalues[k]).norm();
            assert!(
                residual <= 1e-13 * norm,
                "pair {k} of {a}: residual {residual:e}, ‖A‖ {norm:e}"
            );
        }
        let orthonormality =
            (eigen.eigenvectors.transpose() * eigen.eigenvectors - Matrix3::identity()).norm();
        assert!(
            orthonormality <= 1e-14,
            "VᵀV − I: {orthonormality:e} for {a}"
        );
    }

    fn assert_eigenvalues(eigen: &SymmetricEigen3, expected: [f64; 3], relative: f64) {
        let got = sorted(&eigen.eigenvalues);
        let mut want = expected;
        want.sort_by(f64::total_cmp);
        let size = want.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for k in 0..3 {
            assert!(
                (got[k] - want[k]).abs() <= relative * size,
                "eigenvalues {got:?}, expected {want:?}"
            );
        }
    }

    /// Requirement: on random symmetric matrices the eigenvalues agree with nalgebra's to
    /// 1e-12 of the largest, the eigenvectors of eigenvalues separated by more than 1e-3 ‖A‖
    /// agree with nalgebra's up to sign to 1e-12, and the eigen-pairs and V are accurate.
    #[test]
    fn random_matrices_agree_with_nalgebra() {
        let mut numbers = Numbers(7);
        for _ in 0..2000 {
            let a = numbers.symmetric();
            let ours = symmetric_eigen3(&a);
            assert_eigen_pairs(&a, &ours);
            let theirs = SymmetricEigen::new(a);
            assert_eigenvalues(&ours, sorted(&theirs.eigenvalues), 1e-12);
            let norm = a.norm();
            for k in 0..3 {
                let lambda = ours.eigenvalues[k];
                let gap = (0..3)
                    .filter(|&j| j != k)
                    .map(|j| (ours.eigenvalues[j] - lambda).abs())
                    .fold(f64::INFINITY, f64::min);
                if gap < 1e-3 * norm {
                    continue;
                }
                let j = (0..3)
                    .min_by(|&i, &j| {
                        (theirs.eigenvalues[i] - lambda)
                            .abs()
                            .total_cmp(&(theirs.eigenvalues[j] - lambda).abs())
                    })
                    .unwrap_or(0);
                let (v, w) = (ours.eigenvectors.column(k), theirs.eigenvectors.column(j));
                let difference = (v - w).norm().min((v + w).norm());
                assert!(difference < 1e-12, "eigenvector {k} of {a}: {difference:e}");
            }
        }
    }

    /// Requirement: exact and nearly repeated eigenvalues (I, uniaxial diag(a, b, b),
    /// diag(1, 1 + 1e-10, 2)), as given and rotated, come out to a few ulps with accurate
    /// eigen-pairs; a diagonal matrix is returned as it is.
    #[test]
    fn repeated_and_nearly_repeated_eigenvalues() {
        let cases = [
            [1.0, 1.0, 1.0],
            [2.5, 0.7, 0.7],
            [0.7, 2.5, 0.7],
            [1.0, 1.0 + 1e-10, 2.0],
            [3.0, 3.0 * (1.0 + 1e-15), 3.0 * (1.0 - 1e-15)],
            [-4.0, 1e-8, 1e-8],
        ];
        let mut numbers = Numbers(11);
        for values in cases {
            let d = Matrix3::from_diagonal(&Vector3::from(values));
            let diagonal = symmetric_eigen3(&d);
            assert_eq!(diagonal.eigenvalues, Vector3::from(values));
            assert_eq!(diagonal.eigenvectors, Matrix3::identity());
            for _ in 0..50 {
                let q = numbers.rotation();
                let a = q * d * q.transpose();
                let a = (a + a.transpose()) * 0.5;
                let eigen = symmetric_eigen3(&a);
                assert_eigen_pairs(&a, &eigen);
                // Q D Qᵀ in floating point is D rotated to within a few ulps already.
                assert_eigenvalues(&eigen, values, 5e-15);
            }
        }
        // diag(1, 1 + 1e-10, 2) rotated: the close pair resolved to 1e-15, not 1e-8 as the
        // closed-form solution would.
        let q = numbers.rotation();
        let a = q * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0 + 1e-10, 2.0)) * q.transpose();
        let got = sorted(&symmetric_eigen3(&a).eigenvalues);
        assert!((got[1] - got[0] - 1e-10).abs() < 1e-15, "{got:?}");
    }

    /// Requirement: the zero matrix gives zero eigenvalues and V = I; tiny (1e-300, and
    /// subnormal) and huge (1e300) matrices are decomposed as their unit-scale copies, with
    /// no overflow or underflow; a NaN or infinite entry gives NaN eigenvalues.
    #[test]
    fn zero_tiny_huge_and_non_finite_matrices() {
        let zero = symmetric_eigen3(&Matrix3::zeros());
        assert_eq!(zero.eigenvalues, Vector3::zeros());
        assert_eq!(zero.eigenvectors, Matrix3::identity());
        let mut numbers = Numbers(5);
        for _ in 0..200 {
            let a = numbers.symmetric();
            let unit = sorted(&symmetric_eigen3(&a).eigenvalues);
            for scale in [1e-300, 1e300, 1e-20, 1e20, 2.0f64.powi(-1060)] {
                let scaled = a * scale;
                let eigen = symmetric_eigen3(&scaled);
                assert!(eigen.eigenvalues.iter().all(|l| l.is_finite()));
                let expected = unit.map(|l| l * scale);
                // A subnormal matrix has lost digits in its entries already.
                let tolerance = if scale < 1e-307 { 1e-2 } else { 1e-14 };
                assert_eigenvalues(&eigen, expected, tolerance);
                let orthonormality = (eigen.eigenvectors.transpose() * eigen.eigenvectors
                    - Matrix3::identity())
                .norm();
                assert!(orthonormality <= 1e-14);
                if (1e-300..=1e300).contains(&scale) {
                    let a_unit = scaled / scale;
                    assert_eigen_pairs(
                        &a_unit,
                        &SymmetricEigen3 {
                            eigenvalues: eigen.eigenvalues / scale,
                            eigenvectors: eigen.eigenvectors,
                        },
                    );
                }
            }
        }
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut a = Matrix3::identity();
            a[(2, 1)] = bad;
            assert!(symmetric_eigen3(&a).eigenvalues.iter().all(|l| l.is_nan()));
        }
    }

    /// Not a test: the cost of one decomposition, ours and nalgebra's, over the same 10,000
    /// random matrices (best of 20 passes each). For instruction counts per decomposition:
    /// `valgrind --tool=callgrind --toggle-collect='*decompose_all*'` on
    /// `cargo test --release --lib decomposition_cost -- --ignored --nocapture`, then
    /// `callgrind_annotate --inclusive=yes` (each `decompose_all_*` runs 20 × 10,000).
    #[test]
    #[ignore]
    fn decomposition_cost() {
        let mut numbers = Numbers(17);
        let matrices: Vec<Matrix3<f64>> = (0..10_000).map(|_| numbers.symmetric()).collect();
        let ours = best_time(|| decompose_all_ours(&matrices));
        let theirs = best_time(|| decompose_all_nalgebra(&matrices));
        let each = |t: f64| 1e9 * t / matrices.len() as f64;
        eprintln!(
            "symmetric 3 × 3 eigen-decomposition: symmetric_eigen3 {:.1} ns, nalgebra \
             SymmetricEigen {:.1} ns (best of 20 passes over 10,000 random matrices)",
            each(ours),
            each(theirs)
        );
    }

    fn best_time(mut pass: impl FnMut() -> f64) -> f64 {
        let mut best = f64::INFINITY;
        for _ in 0..20 {
            let start = std::time::Instant::now();
            std::hint::black_box(pass());
            best = best.min(start.elapsed().as_secs_f64());
        }
        best
    }

    #[inline(never)]
    fn decompose_all_ours(matrices: &[Matrix3<f64>]) -> f64 {
        matrices
            .iter()
            .map(|a| symmetric_eigen3(std::hint::black_box(a)).eigenvalues[0])
            .sum()
    }

    #[inline(never)]
    fn decompose_all_nalgebra(matrices: &[Matrix3<f64>]) -> f64 {
        matrices
            .iter()
            .map(|a| SymmetricEigen::new(*std::hint::black_box(a)).eigenvalues[0])
            .sum()
    }

    /// Requirement: only the lower triangle is read (nalgebra's convention), and f(A) is
    /// Σ f(λ_k) v_k v_kᵀ: √ of C = Uᵀ U for a symmetric positive U gives U back.
    #[test]
    fn lower_triangle_and_tensor_function() {
        let mut numbers = Numbers(3);
        for _ in 0..100 {
            let g = numbers.symmetric();
            let u = g * 0.3 + Matrix3::identity() * 1.5;
            let c = u * u;
            let mut upper_garbage = c;
            upper_garbage[(0, 1)] = 9.0;
            upper_garbage[(0, 2)] = -9.0;
            upper_garbage[(1, 2)] = 7.0;
            let eigen = symmetric_eigen3(&upper_garbage);
            assert_eq!(eigen, symmetric_eigen3(&c));
            let root = eigen.function(f64::sqrt);
            assert!((root - u).norm() < 1e-14 * u.norm(), "{root} against {u}");
        }
    }
}

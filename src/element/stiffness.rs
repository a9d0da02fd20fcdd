//! The material part of a continuum element's tangent stiffness,
//! K = Σ_q B_qᵀ D_q B_q dV_q (Abaqus Theory Manual, "Solid isoparametric elements";
//! Bathe, *Finite Element Procedures*, 6.3: the total Lagrangian K_L with the material
//! tangent D = ∂S/∂E in Voigt form and B_q the Green-strain operator of point q).
//!
//! Why a module of its own: the product is the largest cost of an implicit iteration's
//! assembly (24 × 24 × 48 multiply-adds for a C3D8), and laid out as one matrix product over
//! the points' stacked strain operators it runs as contiguous column updates that the
//! compiler vectorizes (AVX2 and FMA where the CPU has them), on the lower triangle only
//! when D is symmetric.

use nalgebra::Matrix6;

/// The points' strain operators and their products with D dV, stacked column by column:
/// column k = 6 q + v of Lᵀ is row v of B_q (one value per element dof), and the same column
/// of Rᵀ is row v of D_q B_q dV_q, so that K = L Rᵀ = Σ_q B_qᵀ D_q B_q dV_q.
#[derive(Debug, Default)]
pub(super) struct MaterialStiffness {
    dofs: usize,
    /// Lᵀ by columns of `dofs` values.
    strain: Vec<f64>,
    /// Rᵀ by columns of `dofs` values.
    weighted: Vec<f64>,
    /// Whether every D_q seen is symmetric (then only the lower triangle is computed).
    symmetric: bool,
    /// G_ab = Σ_q g_a · S_q g_b dV_q by nodes (lower triangle), the initial-stress
    /// stiffness, the same for each displacement component (empty under small kinematics).
    geometric: Vec<f64>,
}

impl MaterialStiffness {
    /// Start an element of `dofs` dofs (its B_a rows come with [`Self::add_point`]).
    pub(super) fn start(&mut self, dofs: usize) {
        self.dofs = dofs;
        self.strain.clear();
        self.weighted.clear();
        self.symmetric = true;
        self.geometric.clear();
    }

    /// Add point q's initial-stress stiffness: `gradients` ∇₀N_a, `stress` S_q (second
    /// Piola-Kirchhoff), `volume` dV_q.
    pub(super) fn add_geometric(
        &mut self,
        gradients: &[[f64; 3]],
        stress: &nalgebra::Matrix3<f64>,
        volume: f64,
    ) {
        let nodes = gradients.len();
        if self.geometric.is_empty() {
            self.geometric.resize(nodes * nodes, 0.0);
        }
        for (b, gb) in gradients.iter().enumerate() {
            let sgb = stress * nalgebra::Vector3::from(*gb) * volume;
            for (a, ga) in gradients.iter().enumerate().skip(b) {
                self.geometric[b * nodes + a] += ga[0] * sgb[0] + ga[1] * sgb[1] + ga[2] * sgb[2];
            }
        }
    }

    /// Add one integration point: `b[a][v][i]` is entry (v, 3a + i) of B_q (Voigt rows
    /// 11, 22, 33, 12, 13, 23 with engineering shears), `tangent` D_q, `volume` dV_q.
    pub(super) fn add_point(&mut self, b: &[[[f64; 3]; 6]], tangent: &Matrix6<f64>, volume: f64) {
        let n = self.dofs;
        let first = self.strain.len();
        for v in 0..6 {
            for rows in &b[..n / 3] {
                self.strain.extend_from_slice(&rows[v]);
            }
        }
        // R_q = L_q (D_q dV_q)ᵀ, the n × 6 block of point q.
        let offset = self.weighted.len();
        self.weighted.resize(offset + 6 * n, 0.0);
        faer::linalg::matmul::matmul(
            faer::MatMut::from_column_major_slice_mut(&mut self.weighted[offset..], n, 6),
            faer::Accum::Replace,
            faer::MatRef::from_column_major_slice(&self.strain[first..], n, 6),
            faer::MatRef::from_column_major_slice(tangent.as_slice(), 6, 6).transpose(),
            volume,
            faer::Par::Seq,
        );
        // A tangent symmetric to round-off (hyperelastic laws) gives a symmetric K: half of
        // the product suffices. Others (perturbed tangents of inelastic laws) keep both.
        let scale = tangent.amax();
        for v in 0..6 {
            for w in 0..v {
                if (tangent[(v, w)] - tangent[(w, v)]).abs() > 1e-12 * scale {
                    self.symmetric = false;
                }
            }
        }
    }

    /// K += L Rᵀ into the column-major `ndof × ndof` matrix `stiffness`: the lower triangle
    /// mirrored into the upper one when every D_q was symmetric, both triangles otherwise.
    /// faer's matrix product (its register-blocked kernels, in the best instruction set the
    /// CPU has).
    pub(super) fn add_to(&self, stiffness: &mut [f64]) {
        use faer::linalg::matmul::triangular::{matmul, BlockStructure};
        use faer::{Accum, MatMut, MatRef, Par};
        let n = self.dofs;
        let columns = self.strain.len() / n;
        let lhs = MatRef::from_column_major_slice(&self.strain, n, columns);
        let rhs = MatRef::from_column_major_slice(&self.weighted, n, columns).transpose();
        let dst = MatMut::from_column_major_slice_mut(&mut stiffness[..n * n], n, n);
        let structure = if self.symmetric {
            BlockStructure::TriangularLower
        } else {
            BlockStructure::Rectangular
        };
        matmul(
            dst,
            structure,
            Accum::Add,
            lhs,
            BlockStructure::Rectangular,
            rhs,
            BlockStructure::Rectangular,
            1.0,
            Par::Seq,
        );
        if self.symmetric {
            for col in 0..n {
                for row in 0..col {
                    stiffness[col * n + row] = stiffness[row * n + col];
                }
            }
        }
        let nodes = n / 3;
        if self.geometric.len() == nodes * nodes {
            for b in 0..nodes {
                for a in b..nodes {
                    let g = self.geometric[b * nodes + a];
                    for i in 0..3 {
                        stiffness[(3 * b + i) * n + 3 * a + i] += g;
                        if a != b {
                            stiffness[(3 * a + i) * n + 3 * b + i] += g;
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn operator(seed: usize, nodes: usize) -> Vec<[[f64; 3]; 6]> {
        (0..nodes)
            .map(|a| {
                let mut rows = [[0.0; 3]; 6];
                for (v, row) in rows.iter_mut().enumerate() {
                    for (i, x) in row.iter_mut().enumerate() {
                        *x =
                            (((seed + 7 * a + 3 * v + i) * 2654435761) % 1000) as f64 / 500.0 - 1.0;
                    }
                }
                rows
            })
            .collect()
    }

    /// One integration point: B_q by nodes, D_q, dV_q.
    type Point = (Vec<[[f64; 3]; 6]>, Matrix6<f64>, f64);

    fn reference(points: &[Point], n: usize) -> Vec<f64> {
        let mut k = vec![0.0; n * n];
        for (b, d, dv) in points {
            for row in 0..n {
                for col in 0..n {
                    let mut sum = 0.0;
                    for v in 0..6 {
                        for w in 0..6 {
                            sum += b[row / 3][v][row % 3] * d[(v, w)] * b[col / 3][w][col % 3];
                        }
                    }
                    k[col * n + row] += sum * dv;
                }
            }
        }
        k
    }

    /// Requirement: the stacked product equals Σ_q B_qᵀ D_q B_q dV_q term by term, for a
    /// symmetric D (lower triangle, mirrored) and an unsymmetric one (both triangles).
    #[test]
    fn stacked_product_equals_the_sum_over_points() {
        for symmetric in [true, false] {
            let nodes = 8;
            let n = 3 * nodes;
            let points: Vec<_> = (0..8)
                .map(|q| {
                    let mut d = Matrix6::from_fn(|v, w| 1.0 + ((7 * v + 3 * w + q) % 5) as f64);
                    if symmetric {
                        d = (d + d.transpose()) * 0.5;
                    }
                    (operator(q, nodes), d, 0.1 + 0.01 * q as f64)
                })
                .collect();
            let mut stiffness = MaterialStiffness::default();
            stiffness.start(n);
            for (b, d, dv) in &points {
                stiffness.add_point(b, d, *dv);
            }
            assert_eq!(stiffness.symmetric, symmetric);
            let mut k = vec![0.0; n * n];
            stiffness.add_to(&mut k);
            let expected = reference(&points, n);
            let scale = expected.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for (got, want) in k.iter().zip(&expected) {
                assert!((got - want).abs() <= 1e-13 * scale, "{got} vs {want}");
            }
        }
    }
}

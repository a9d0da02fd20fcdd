//! Newton-Raphson building blocks shared by the implicit procedures: Abaqus's convergence
//! criteria, symmetric elimination of prescribed dofs, and the iteration record.
//!
//! Convergence (Abaqus Analysis User's Guide, "Convergence criteria for nonlinear problems";
//! defaults of `*CONTROLS, PARAMETERS=FIELD`): with q̃ the time-averaged force magnitude of the
//! step, r_max the largest residual and c_max the largest correction of the iteration,
//! Δu_max the largest displacement increment,
//!
//! ```text
//! converged  ⇔  r_max ≤ R_n q̃  and  c_max ≤ C_n Δu_max        R_n = 5·10⁻³, C_n = 10⁻²
//!           or  r_max ≤ ε_ℓ q̃                                  ε_ℓ = 10⁻⁸ (linear increment)
//! ```
//!
//! and the time-incrementation constants (`*CONTROLS, PARAMETERS=TIME INCREMENTATION`):
//! I_0 = 4 (iterations before the divergence check), I_R = 8 (more iterations make the next
//! increment smaller), I_C = 16 (iteration limit), I_G = 4 (two consecutive increments
//! converging within I_G iterations let the increment grow by 1.5), I_A = 5 (cut-backs per
//! increment), D_f = 0.25 (cut-back factor), D_B = 0.75 (reduction after a hard increment).

use crate::analysis::sparsity::SparsityPattern;

/// Abaqus's default solution controls.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Controls {
    pub residual_ratio: f64,
    pub correction_ratio: f64,
    pub linear_ratio: f64,
    pub iterations_before_divergence_check: u32,
    pub hard_increment_iterations: u32,
    pub iteration_limit: u32,
    pub easy_increment_iterations: u32,
    pub cutbacks: u32,
    pub cutback_factor: f64,
    pub hard_increment_factor: f64,
    pub growth_factor: f64,
    /// `*CONTROLS, PARAMETERS=LINE SEARCH` (off by default, as in Abaqus/Standard).
    pub line_search: super::line_search::LineSearchSettings,
}

impl Default for Controls {
    fn default() -> Self {
        Controls {
            residual_ratio: 5e-3,
            correction_ratio: 1e-2,
            linear_ratio: 1e-8,
            iterations_before_divergence_check: 4,
            hard_increment_iterations: 8,
            iteration_limit: 16,
            easy_increment_iterations: 4,
            cutbacks: 5,
            cutback_factor: 0.25,
            hard_increment_factor: 0.75,
            growth_factor: 1.5,
            line_search: Default::default(),
        }
    }
}

/// Norms of one Newton iteration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IterationNorms {
    /// Largest residual over the free dofs and where.
    pub residual_max: f64,
    pub residual_dof: usize,
    /// Largest correction of the previous solve.
    pub correction_max: f64,
    /// Largest displacement increment so far in the increment.
    pub increment_max: f64,
    /// q̃, the time-averaged force magnitude.
    pub force_scale: f64,
}

impl Controls {
    /// Abaqus's test for an iteration after at least one correction.
    pub fn converged(&self, n: &IterationNorms) -> bool {
        if !(n.residual_max.is_finite()) {
            return false;
        }
        // A correction at round-off of the increment: the displacements have converged
        // even where every force is round-off and q̃ with it (a rigid-body motion of the
        // whole model), so the residual test has no scale.
        if n.correction_max <= 1e-12 * n.increment_max {
            return true;
        }
        if n.force_scale <= f64::MIN_POSITIVE {
            // Zero-flux problem: only the corrections can tell.
            return n.correction_max <= self.correction_ratio * n.increment_max
                || n.correction_max <= 1e-12;
        }
        n.residual_max <= self.linear_ratio * n.force_scale
            || (n.residual_max <= self.residual_ratio * n.force_scale
                && n.correction_max
                    <= self.correction_ratio * n.increment_max.max(f64::MIN_POSITIVE))
    }

    /// The test before any correction: only a residual already at round-off passes.
    pub fn already_in_equilibrium(&self, n: &IterationNorms) -> bool {
        n.residual_max.is_finite()
            && (n.residual_max <= self.linear_ratio * n.force_scale
                || (n.force_scale <= f64::MIN_POSITIVE && n.residual_max == 0.0))
    }
}

/// y += A x for a symmetric matrix stored as its lower triangle in `pattern`.
pub fn symmetric_multiply_add(pattern: &SparsityPattern, values: &[f64], x: &[f64], y: &mut [f64]) {
    let col_ptr = pattern.col_ptr();
    let row_idx = pattern.row_idx();
    for j in 0..pattern.dof_count() {
        let xj = x[j];
        for k in col_ptr[j] as usize..col_ptr[j + 1] as usize {
            let i = row_idx[k] as usize;
            let a = values[k];
            y[i] += a * xj;
            if i != j {
                y[j] += a * x[i];
            }
        }
    }
}

/// y += A x for a matrix stored with both triangles (unsymmetric pattern).
pub fn full_multiply_add(pattern: &SparsityPattern, values: &[f64], x: &[f64], y: &mut [f64]) {
    let col_ptr = pattern.col_ptr();
    let row_idx = pattern.row_idx();
    for j in 0..pattern.dof_count() {
        let xj = x[j];
        for k in col_ptr[j] as usize..col_ptr[j + 1] as usize {
            y[row_idx[k] as usize] += values[k] * xj;
        }
    }
}

/// y += A x for either storage kind.
pub fn multiply_add(pattern: &SparsityPattern, values: &[f64], x: &[f64], y: &mut [f64]) {
    match pattern.kind() {
        crate::analysis::sparsity::PatternKind::SymmetricLower => {
            symmetric_multiply_add(pattern, values, x, y)
        }
        crate::analysis::sparsity::PatternKind::Full => full_multiply_add(pattern, values, x, y),
    }
}

/// A += diag(d), for either storage kind (the diagonal is stored in both).
pub fn add_diagonal(pattern: &SparsityPattern, values: &mut [f64], d: &[f64]) {
    let col_ptr = pattern.col_ptr();
    let row_idx = pattern.row_idx();
    for (j, &dj) in d.iter().enumerate().take(pattern.dof_count()) {
        if dj == 0.0 {
            continue;
        }
        let range = col_ptr[j] as usize..col_ptr[j + 1] as usize;
        if let Some(k) = range.clone().find(|&k| row_idx[k] as usize == j) {
            values[k] += dj;
        }
    }
}

/// Replace the rows and columns of the `fixed` dofs by identity rows scaled by `scale`
/// (symmetric elimination; the caller moves the known column terms to the right-hand side
/// first with [`symmetric_multiply_add`]).
pub fn eliminate_fixed(pattern: &SparsityPattern, values: &mut [f64], fixed: &[bool], scale: f64) {
    let col_ptr = pattern.col_ptr();
    let row_idx = pattern.row_idx();
    for j in 0..pattern.dof_count() {
        for k in col_ptr[j] as usize..col_ptr[j + 1] as usize {
            let i = row_idx[k] as usize;
            if fixed[i] || fixed[j] {
                values[k] = if i == j { scale } else { 0.0 };
            }
        }
    }
}

/// Mean magnitude of the diagonal over the dofs that are not fixed (scale of the identity
/// rows, so that pivots stay comparable).
pub fn diagonal_scale(pattern: &SparsityPattern, values: &[f64], fixed: &[bool]) -> f64 {
    let col_ptr = pattern.col_ptr();
    let row_idx = pattern.row_idx();
    let (mut sum, mut count) = (0.0, 0usize);
    for j in 0..pattern.dof_count() {
        if fixed[j] {
            continue;
        }
        for k in col_ptr[j] as usize..col_ptr[j + 1] as usize {
            if row_idx[k] as usize == j {
                sum += values[k].abs();
                count += 1;
            }
        }
    }
    if count > 0 && sum > 0.0 {
        sum / count as f64
    } else {
        1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::sparsity::{AssemblyPlan, ElementDofTable, PatternKind};

    fn plan() -> AssemblyPlan {
        let mut table = ElementDofTable::new();
        table.push(&[0, 1]);
        table.push(&[1, 2]);
        AssemblyPlan::build(table, 3, PatternKind::SymmetricLower).unwrap()
    }

    /// Requirement: the lower-triangle product equals the dense symmetric product.
    #[test]
    #[allow(
        clippy::needless_range_loop,
        reason = "(row, column) of a dense matrix"
    )]
    fn symmetric_product_uses_both_triangles() {
        let plan = plan();
        let dense = [[2.0, -1.0, 0.0], [-1.0, 3.0, -2.0], [0.0, -2.0, 4.0]];
        let mut values = vec![0.0; plan.pattern.stored_entries()];
        for j in 0..3 {
            for i in j..3 {
                if let Some(p) = plan.pattern.position(i, j) {
                    values[p] = dense[i][j];
                }
            }
        }
        let x = [1.0, 2.0, 3.0];
        let mut y = [0.0; 3];
        symmetric_multiply_add(&plan.pattern, &values, &x, &mut y);
        assert_eq!(y, [0.0, -1.0, 8.0]);
        eliminate_fixed(&plan.pattern, &mut values, &[false, true, false], 5.0);
        let dense_after = plan.pattern.to_dense(&values);
        assert_eq!(dense_after[1][1], 5.0);
        assert_eq!(dense_after[2][1], 0.0);
        assert_eq!(dense_after[0][0], 2.0);
    }

    /// Requirement: the Abaqus criteria accept a small residual only with a small correction.
    #[test]
    fn residual_and_correction_must_both_be_small() {
        let c = Controls::default();
        let mut n = IterationNorms {
            residual_max: 1e-3,
            residual_dof: 0,
            correction_max: 1e-4,
            increment_max: 1.0,
            force_scale: 1.0,
        };
        assert!(c.converged(&n));
        n.correction_max = 0.1;
        assert!(!c.converged(&n));
        n.residual_max = 1e-9;
        assert!(
            c.converged(&n),
            "a residual at round-off converges whatever the correction"
        );
        n.residual_max = f64::NAN;
        assert!(!c.converged(&n));
    }
}

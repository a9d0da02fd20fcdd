//! Sparse direct solvers: faer's Cholesky (LLᵀ, LDLᵀ) and LU behind a small API whose
//! symbolic analysis is computed once per sparsity pattern and reused for every numeric
//! refactorization (each Newton iteration, each increment).
//!
//! ```text
//! SparsityPattern ──analyze──▶ SymmetricSolver   (ordering + elimination tree + supernodes)
//!                                 │ factor(values)      ← every Newton iteration
//!                                 │ solve_in_place(rhs)
//!                                 ▼
//!                  Err(LinearSolveError::ZeroPivot { dof })   dof = original, un-permuted index
//! ```
//!
//! Failure reporting. faer reports `NonPositivePivot { index }` (LLᵀ) and `ZeroPivot { index }`
//! (LDLᵀ) in the *permuted* numbering, and only for exactly non-positive / zero pivots. A rigid
//! body mode of an under-constrained FE model produces a round-off pivot (≈ 1e-16 · ‖K‖), not an
//! exact zero, so after factorization the pivots `d_k` are also compared with the matrix
//! diagonal: `|d_k| ≤ pivot_tolerance · |A_kk|` is reported as [`LinearSolveError::ZeroPivot`]
//! (for LDLᵀ) or [`LinearSolveError::NonPositivePivot`] (for LLᵀ), at the original dof
//! `perm_fwd[k]`. The same scan counts negative pivots, which by Sylvester's law of inertia is
//! the number of negative eigenvalues of the tangent (Abaqus prints it as "negative
//! eigenvalues": a sign of buckling or material instability).
//!
//! Fill-reducing ordering: see [`FillOrdering`] and docs/linear_solvers.md for the measurements
//! behind the default.

use crate::analysis::sparsity::{PatternKind, SparsityPattern};
use faer::dyn_stack::{MemBuffer, MemStack, StackReq};
use faer::linalg::cholesky::ldlt::factor::{LdltError, LdltRegularization};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LdltRef, LltRef, SymbolicCholesky,
    SymbolicCholeskyRaw, SymmetricOrdering,
};
use faer::sparse::linalg::lu::{
    factorize_symbolic_lu, LuRef, LuSymbolicParams, NumericLu, SymbolicLu,
};
use faer::sparse::linalg::{LuError, SupernodalThreshold};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, MatMut, Par};
use std::sync::Arc;
use thiserror::Error;

/// Failures of the linear solvers. Dof indices are global equation numbers in the caller's
/// (un-permuted) numbering, ready to be mapped to node and component.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum LinearSolveError {
    /// LLᵀ met a pivot that is not safely positive: the tangent is not positive definite
    /// (instability, or a rigid-body mode when `pivot` ≈ 0).
    #[error("non-positive pivot {pivot:e} at dof {dof}: matrix is not positive definite")]
    NonPositivePivot { dof: usize, pivot: f64 },
    /// LDLᵀ or LU met a (numerically) zero pivot: the matrix is singular, typically an
    /// unconstrained rigid-body mode or a dof without stiffness.
    #[error("zero pivot {pivot:e} at dof {dof}: matrix is singular")]
    ZeroPivot { dof: usize, pivot: f64 },
    /// LU found no structurally nonzero pivot for a dof (empty row/column).
    #[error("structurally singular matrix at dof {dof}")]
    StructurallySingular { dof: usize },
    /// LU produced a non-finite solution (a numerically zero pivot that faer's partial pivoting
    /// does not report); the dof is the first non-finite solution entry.
    #[error("singular matrix: non-finite solution at dof {dof}")]
    SingularSolution { dof: usize },
    /// `values` or `rhs` length, or the pattern, does not match the analysis.
    #[error("{what}: expected {expected}, found {found}")]
    DimensionMismatch {
        what: &'static str,
        expected: usize,
        found: usize,
    },
    /// The pattern kind does not fit the solver (symmetric solvers need the lower triangle,
    /// LU the full pattern).
    #[error("pattern kind {found:?} given, {expected:?} needed")]
    WrongPatternKind {
        expected: PatternKind,
        found: PatternKind,
    },
    /// `solve_in_place` called before a successful `factor`.
    #[error("solve requested without a valid numeric factorization")]
    NotFactored,
    /// A custom ordering is not a permutation of `0..n`.
    #[error("custom ordering is not a permutation of 0..{dof_count}")]
    InvalidOrdering { dof_count: usize },
    /// faer could not allocate or overflowed an index.
    #[error("sparse factorization resources: {0}")]
    Resources(String),
}

/// Fill-reducing ordering for the symmetric factorization.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum FillOrdering {
    /// faer's approximate minimum degree (Amestoy, Davis, Duff 1996) on the dof graph.
    #[default]
    Amd,
    /// AMD on the quotient graph of *supervariables* (runs of consecutive dofs with identical
    /// column structure, i.e. the components of one node), expanded back to dofs with the
    /// node's dofs kept adjacent. Faster ordering, same fill, and supernodes aligned with nodes.
    NodeAmd,
    /// METIS nested dissection on the node (supervariable) graph, expanded to dofs: the
    /// best fill for 3D solid meshes.
    NodeNestedDissection,
    /// No reordering (banded meshes, tests).
    Identity,
    /// Caller-supplied permutation: `new_to_old[k]` is the original dof eliminated k-th (e.g. a
    /// METIS nested dissection computed elsewhere).
    Custom(Vec<u32>),
}

/// Whether faer uses the supernodal (dense blocks, BLAS-3) or simplicial (column by column)
/// numeric kernel; faer's own choice compares flops per factor entry with a threshold.
#[derive(Copy, Clone, Debug, Default, PartialEq)]
pub enum KernelChoice {
    /// faer decides (`SupernodalThreshold::AUTO`).
    #[default]
    Auto,
    /// Always supernodal: best for 3D solid meshes.
    Supernodal,
    /// Always simplicial: best for very sparse factors (1D/2D chains).
    Simplicial,
}

/// Options of the symbolic analysis and numeric factorization.
#[derive(Clone, Debug)]
pub struct SolverOptions {
    pub ordering: FillOrdering,
    pub kernel: KernelChoice,
    /// Pivot `d_k` with `|d_k| ≤ pivot_tolerance · |A_kk|` counts as zero (see module docs).
    pub pivot_tolerance: f64,
    /// faer parallelism: `Par::Seq` or `Par::rayon(threads)`.
    pub parallelism: Par,
    /// Arithmetic of the stored factor (symmetric solver only).
    pub precision: FactorPrecision,
}

/// Arithmetic of a symmetric factorization.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub enum FactorPrecision {
    /// Factor and solve in f64.
    #[default]
    Double,
    /// Factor in f32 and solve by iterative refinement in f64 (Langou, Luszczek, Kurzak,
    /// Buttari, Dongarra, "Exploiting the performance of 32 bit floating point arithmetic in
    /// obtaining 64 bit accuracy", SC 2006; LAPACK `dsposv`): each correction is a solve with
    /// the f32 factor of the f64 residual `b − A x`, computed with the f64 matrix. Half the
    /// factor's memory and about half its time; the solution meets the f64 backward error
    /// ([`MIXED_BACKWARD_ERROR`]). A
    /// factorization whose f32 pivots come near zero ([`SINGLE_PIVOT_FLOOR`]: the f64 zero-pivot
    /// test cannot be made on f32 pivots) or a refinement that stalls falls back to f64, for
    /// the rest of the solver's life (one step).
    Mixed,
}

/// Where a mixed-precision solve stops: `‖b − A x‖∞ ≤ √n · ε₆₄ · ‖A‖∞ ‖x‖∞`, the normwise
/// backward error of a backward-stable f64 solve (LAPACK `dsposv`'s test, with its factor
/// `BWDMAX` = 1): the answer is as good as the f64 factorization's, which patch tests and
/// exact linear answers need.
pub const MIXED_BACKWARD_ERROR: f64 = f64::EPSILON;

/// Refinement steps a mixed-precision solve may take; two or three suffice on the tangents
/// measured (the contraction per step is ‖A⁻¹‖ ‖A − L̃D̃L̃ᵀ‖ ≈ 10⁻⁵).
const MAX_REFINEMENT_STEPS: usize = 8;

/// A refinement that stalls within this factor of the backward-error test has reached the
/// f64 round-off floor (the test's √n is a bound, not a constant) and is accepted.
const ROUND_OFF_FLOOR: f64 = 64.0;

/// A step that reduces the residual by less than this factor counts as stalled: the f32
/// factor is too inaccurate for this matrix and the solver falls back to f64.
const REFINEMENT_STALL: f64 = 0.25;

/// Smallest `|d_k| / |A_kk|` accepted from an f32 factorization: f32 rounding (2⁻²⁴) makes
/// smaller pivots unreliable, and the zero-pivot test at `pivot_tolerance` (10⁻¹³) needs f64.
pub const SINGLE_PIVOT_FLOOR: f64 = 1e-5;

impl Default for SolverOptions {
    fn default() -> Self {
        Self {
            ordering: FillOrdering::default(),
            kernel: KernelChoice::default(),
            pivot_tolerance: 1e-13,
            parallelism: Par::Seq,
            precision: FactorPrecision::Double,
        }
    }
}

/// Which symmetric factorization to compute.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum SymmetricFactorization {
    /// LLᵀ (Cholesky): positive definite tangents only; fastest.
    Llt,
    /// LDLᵀ without pivoting: indefinite tangents (near instabilities) as long as no pivot
    /// vanishes; reports the inertia.
    Ldlt,
}

/// Outcome of a successful numeric factorization.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct FactorStats {
    /// Number of negative pivots = number of negative eigenvalues (Sylvester's law of inertia).
    pub negative_pivots: usize,
    /// Smallest `|d_k| / |A_kk|` seen: a cheap conditioning indicator.
    pub smallest_pivot_ratio: f64,
}

/// faer's scratch for the numeric factorizations and a one-column solve in precision `T`.
fn scratch<T: faer::traits::ComplexField>(symbolic: &SymbolicCholesky<u32>, par: Par) -> StackReq {
    StackReq::any_of(&[
        symbolic.factorize_numeric_llt_scratch::<T>(par, Default::default()),
        symbolic.factorize_numeric_ldlt_scratch::<T>(par, Default::default()),
        symbolic.solve_in_place_scratch::<T>(1, par),
    ])
}

/// A zeroed vector, or the resources error instead of an abort when memory runs out.
fn try_zeroed<T: Clone + Default>(len: usize) -> Result<Vec<T>, LinearSolveError> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).map_err(resources)?;
    v.resize(len, T::default());
    Ok(v)
}

fn resources(e: impl std::fmt::Debug) -> LinearSolveError {
    LinearSolveError::Resources(format!("{e:?}"))
}

fn check_len(what: &'static str, expected: usize, found: usize) -> Result<(), LinearSolveError> {
    if expected == found {
        Ok(())
    } else {
        Err(LinearSolveError::DimensionMismatch {
            what,
            expected,
            found,
        })
    }
}

fn threshold(kernel: KernelChoice) -> SupernodalThreshold {
    match kernel {
        KernelChoice::Auto => SupernodalThreshold::AUTO,
        KernelChoice::Supernodal => SupernodalThreshold::FORCE_SUPERNODAL,
        KernelChoice::Simplicial => SupernodalThreshold::FORCE_SIMPLICIAL,
    }
}

/// Symmetric sparse solver (LLᵀ or LDLᵀ) over a lower-triangle [`SparsityPattern`].
///
/// Reuse: call [`SymmetricSolver::analyze`] once per pattern (once per step), then
/// [`SymmetricSolver::factor`] with new values and [`SymmetricSolver::solve_in_place`] as often
/// as needed. Workspace is allocated once in `analyze`.
pub struct SymmetricSolver {
    symbolic: SymbolicCholesky<u32>,
    factor_values: FactorValues,
    factored: Option<SymmetricFactorization>,
    /// The f64 matrix of the last factorization, kept by mixed-precision solvers for the
    /// refinement residuals and the f64 fallback.
    refinement: Option<RefinementMatrix>,
    shared_pattern: Option<Arc<SparsityPattern>>,
    precision_statistics: PrecisionStatistics,
    dof_count: usize,
    pattern_entries: usize,
    options: SolverOptions,
    workspace: MemBuffer,
    /// Bytes of `workspace` (faer's scratch of the numeric factorization and the solve).
    workspace_bytes: usize,
    /// Diagonal of the last factored matrix in elimination order (pivot scale).
    permuted_diagonal: Vec<f64>,
}

/// The values of the factor, in the precision of the last factorization.
enum FactorValues {
    Double(Vec<f64>),
    Single(Vec<f32>),
}

impl FactorValues {
    fn bytes(&self) -> usize {
        match self {
            Self::Double(v) => 8 * v.len(),
            Self::Single(v) => 4 * v.len(),
        }
    }
    fn get(&self, k: usize) -> f64 {
        match self {
            Self::Double(v) => v[k],
            Self::Single(v) => v[k] as f64,
        }
    }
}

/// A copy of the factored f64 matrix (lower triangle, compressed columns); the pattern is
/// the assembly plan's, shared.
struct RefinementMatrix {
    pattern: Arc<SparsityPattern>,
    values: Vec<f64>,
    /// ‖A‖∞, the largest absolute row sum (both triangles).
    norm_inf: f64,
}

impl RefinementMatrix {
    fn new(pattern: Arc<SparsityPattern>, values: Vec<f64>) -> Self {
        let mut matrix = Self {
            pattern,
            values,
            norm_inf: 0.0,
        };
        matrix.update_norm();
        matrix
    }

    fn update_norm(&mut self) {
        let (col_ptr, row_idx) = (self.pattern.col_ptr(), self.pattern.row_idx());
        let mut row_sums = vec![0.0; self.pattern.dof_count()];
        for col in 0..self.pattern.dof_count() {
            let range = col_ptr[col] as usize..col_ptr[col + 1] as usize;
            for (&row, &a) in row_idx[range.clone()].iter().zip(&self.values[range]) {
                row_sums[row as usize] += a.abs();
                if row as usize != col {
                    row_sums[col] += a.abs();
                }
            }
        }
        self.norm_inf = row_sums.iter().fold(0.0, |m: f64, &s| m.max(s));
    }

    /// `r = b − A x`, with the Newton module's product over both triangles.
    fn residual(&self, b: &[f64], x: &[f64], r: &mut [f64]) {
        r.fill(0.0);
        crate::solve::newton::multiply_add(&self.pattern, &self.values, x, r);
        for (r, &b) in r.iter_mut().zip(b) {
            *r = b - *r;
        }
    }
}

/// What the mixed-precision path did (all zero for f64 solvers).
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub struct PrecisionStatistics {
    /// Factorizations computed in f32.
    pub single_factorizations: u32,
    /// Refinement steps (f32 solves after the first, each with an f64 residual).
    pub refinement_steps: u32,
    /// Solves that stopped at the caller's relative residual (an inexact Newton step) before
    /// reaching f64's backward error.
    pub inexact_solves: u32,
    /// Falls back to f64: 0 or 1, after which the solver stays in f64.
    pub fallbacks: u32,
    /// Why it fell back.
    pub fallback_reason: Option<&'static str>,
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

impl std::fmt::Debug for SymmetricSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SymmetricSolver")
            .field("dof_count", &self.dof_count)
            .field("factor_entries", &self.factor_entries())
            .field("supernodal", &self.is_supernodal())
            .field("factored", &self.factored)
            .finish()
    }
}

impl SymmetricSolver {
    /// Symbolic analysis: fill-reducing ordering, elimination tree, column counts, supernodes.
    pub fn analyze(
        pattern: &SparsityPattern,
        options: SolverOptions,
    ) -> Result<Self, LinearSolveError> {
        if pattern.kind() != PatternKind::SymmetricLower {
            return Err(LinearSolveError::WrongPatternKind {
                expected: PatternKind::SymmetricLower,
                found: pattern.kind(),
            });
        }
        let n = pattern.dof_count();
        let custom = match &options.ordering {
            FillOrdering::Amd => None,
            // faer's `SymmetricOrdering::Identity` skips the permutation step and then reads the
            // input as its upper triangle whatever `side` says (faer 0.24 `factorize_symbolic_
            // cholesky`); an explicit identity permutation keeps the lower-triangle contract.
            FillOrdering::Identity => Some((0..n as u32).collect()),
            FillOrdering::NodeAmd => Some(node_amd_ordering(pattern)?),
            FillOrdering::NodeNestedDissection => Some(node_nested_dissection_ordering(pattern)?),
            FillOrdering::Custom(new_to_old) => Some(new_to_old.clone()),
        };
        let inverse = match &custom {
            Some(fwd) => Some(inverse_permutation(fwd, n)?),
            None => None,
        };
        let perm = match (&custom, &inverse) {
            (Some(fwd), Some(inv)) => Some(faer::perm::PermRef::new_checked(fwd, inv, n)),
            _ => None,
        };
        let ordering = match perm {
            Some(perm) => SymmetricOrdering::Custom(perm),
            None => SymmetricOrdering::Amd,
        };
        let params = CholeskySymbolicParams {
            supernodal_flop_ratio_threshold: threshold(options.kernel),
            ..Default::default()
        };
        let symbolic = factorize_symbolic_cholesky(
            pattern.faer_symbolic(),
            faer::Side::Lower,
            ordering,
            params,
        )
        .map_err(resources)?;
        let par = options.parallelism;
        let single = options.precision == FactorPrecision::Mixed;
        let req = if single {
            scratch::<f32>(&symbolic, par)
        } else {
            scratch::<f64>(&symbolic, par)
        };
        let workspace = MemBuffer::try_new(req).map_err(resources)?;
        let factor_values = if single {
            FactorValues::Single(try_zeroed(symbolic.len_val())?)
        } else {
            FactorValues::Double(try_zeroed(symbolic.len_val())?)
        };
        Ok(Self {
            symbolic,
            factor_values,
            factored: None,
            refinement: None,
            shared_pattern: None,
            precision_statistics: PrecisionStatistics::default(),
            dof_count: n,
            pattern_entries: pattern.stored_entries(),
            options,
            workspace,
            workspace_bytes: req.unaligned_bytes_required(),
            permuted_diagonal: vec![0.0; n],
        })
    }

    /// Number of equations.
    pub fn dof_count(&self) -> usize {
        self.dof_count
    }

    /// Stored entries of the factor L (including the diagonal); for the supernodal kernel this
    /// counts the dense supernode blocks (their explicit zeros included), as CHOLMOD does.
    pub fn factor_entries(&self) -> usize {
        self.symbolic.len_val()
    }

    /// Bytes held between factorizations: the factor's values and faer's scratch.
    pub fn memory_bytes(&self) -> (usize, usize) {
        (self.factor_values.bytes(), self.workspace_bytes)
    }

    /// What the mixed-precision path did so far.
    pub fn precision_statistics(&self) -> PrecisionStatistics {
        self.precision_statistics
    }

    /// Whether the next factorization is computed in f32.
    fn single(&self) -> bool {
        matches!(self.factor_values, FactorValues::Single(_))
    }

    /// Leave f32 for good: f64 factor storage and scratch.
    fn fall_back(&mut self, reason: &'static str) -> Result<(), LinearSolveError> {
        self.precision_statistics.fallbacks += 1;
        self.precision_statistics.fallback_reason = Some(reason);
        self.factored = None;
        // Free the f32 storage before allocating the f64 one: the peak stays one factor.
        self.factor_values = FactorValues::Double(Vec::new());
        self.workspace = MemBuffer::new(StackReq::EMPTY);
        let req = scratch::<f64>(&self.symbolic, self.options.parallelism);
        self.workspace = MemBuffer::try_new(req).map_err(resources)?;
        self.workspace_bytes = req.unaligned_bytes_required();
        self.factor_values = FactorValues::Double(try_zeroed(self.symbolic.len_val())?);
        Ok(())
    }

    /// Whether the supernodal kernel was selected.
    pub fn is_supernodal(&self) -> bool {
        matches!(self.symbolic.raw(), SymbolicCholeskyRaw::Supernodal(_))
    }

    /// Elimination order: entry k is the original dof eliminated k-th (identity if none).
    pub fn elimination_order(&self) -> Vec<usize> {
        match self.symbolic.perm() {
            Some(p) => p.arrays().0.iter().map(|&i| i as usize).collect(),
            None => (0..self.dof_count).collect(),
        }
    }

    /// Numeric factorization of the matrix with `pattern`'s structure and `values`, reusing the
    /// symbolic analysis. On error the previous factorization is invalidated.
    pub fn factor(
        &mut self,
        pattern: &SparsityPattern,
        values: &[f64],
        kind: SymmetricFactorization,
    ) -> Result<FactorStats, LinearSolveError> {
        self.factored = None;
        check_len("pattern dofs", self.dof_count, pattern.dof_count())?;
        check_len(
            "pattern entries",
            self.pattern_entries,
            pattern.stored_entries(),
        )?;
        check_len("matrix values", self.pattern_entries, values.len())?;
        let fwd: Option<Vec<u32>> = self.symbolic.perm().map(|p| p.arrays().0.to_vec());
        let original = |k: usize| {
            fwd.as_ref()
                .and_then(|f| f.get(k))
                .map_or(k, |&d| d as usize)
        };
        // Diagonal in elimination order: the pivot scale of the tolerance test.
        let col_ptr = pattern.col_ptr();
        let row_idx = pattern.row_idx();
        for k in 0..self.dof_count {
            let dof = original(k);
            let start = col_ptr[dof] as usize;
            let end = col_ptr[dof + 1] as usize;
            self.permuted_diagonal[k] = if start < end && row_idx[start] as usize == dof {
                values[start].abs()
            } else {
                0.0
            };
        }
        if self.single() {
            self.keep_matrix(pattern, values);
            match self.factor_single(pattern.faer_symbolic(), values, kind, &original) {
                Ok(stats) if stats.smallest_pivot_ratio >= SINGLE_PIVOT_FLOOR => {
                    self.precision_statistics.single_factorizations += 1;
                    self.factored = Some(kind);
                    return Ok(stats);
                }
                Ok(_) => self.fall_back("an f32 pivot came below the f32 floor")?,
                Err(_) => self.fall_back("the f32 factorization met a (near) zero pivot")?,
            }
            // The f64 path below needs no copy of the matrix.
            self.refinement = None;
        }
        self.factor_double(pattern.faer_symbolic(), values, kind, &original)
    }

    /// Keep the f64 matrix for the refinement residuals (the caller's buffer changes). The
    /// pattern is shared when it is the one given to [`SymmetricSolver::share_pattern`].
    fn keep_matrix(&mut self, pattern: &SparsityPattern, values: &[f64]) {
        if let Some(kept) = &mut self.refinement {
            if std::ptr::eq(kept.pattern.as_ref(), pattern) {
                kept.values.copy_from_slice(values);
                kept.update_norm();
                return;
            }
        }
        let pattern = match &self.shared_pattern {
            Some(shared) if std::ptr::eq(shared.as_ref(), pattern) => Arc::clone(shared),
            _ => Arc::new(pattern.clone()),
        };
        self.refinement = Some(RefinementMatrix::new(pattern, values.to_vec()));
    }

    /// The pattern the matrices will come with, shared instead of copied by the
    /// mixed-precision refinement.
    pub fn share_pattern(&mut self, pattern: &Arc<SparsityPattern>) {
        self.shared_pattern = Some(Arc::clone(pattern));
    }

    /// The f32 factorization (the f32 copy of the matrix lives only during it).
    fn factor_single(
        &mut self,
        structure: SymbolicSparseColMatRef<'_, u32>,
        values: &[f64],
        kind: SymmetricFactorization,
        original: &dyn Fn(usize) -> usize,
    ) -> Result<FactorStats, LinearSolveError> {
        let FactorValues::Single(factor) = &mut self.factor_values else {
            return Err(LinearSolveError::NotFactored);
        };
        let single: Vec<f32> = values.iter().map(|&v| v as f32).collect();
        let matrix = SparseColMatRef::new(structure, &single[..]);
        let par = self.options.parallelism;
        let stack = MemStack::new(&mut self.workspace);
        let failed = match kind {
            SymmetricFactorization::Llt => self
                .symbolic
                .factorize_numeric_llt(
                    factor,
                    matrix,
                    faer::Side::Lower,
                    LltRegularization::default(),
                    par,
                    stack,
                    Default::default(),
                )
                .is_err(),
            SymmetricFactorization::Ldlt => self
                .symbolic
                .factorize_numeric_ldlt(
                    factor,
                    matrix,
                    faer::Side::Lower,
                    LdltRegularization {
                        dynamic_regularization_signs: None,
                        dynamic_regularization_delta: f32::MIN_POSITIVE,
                        dynamic_regularization_epsilon: f32::MIN_POSITIVE,
                    },
                    par,
                    stack,
                    Default::default(),
                )
                .is_err(),
        };
        if failed {
            return Err(LinearSolveError::NonPositivePivot { dof: 0, pivot: 0.0 });
        }
        self.scan_pivots(kind, original)
    }

    /// The f64 factorization of `values` (pattern `structure`), with the pivot scan.
    fn factor_double(
        &mut self,
        structure: SymbolicSparseColMatRef<'_, u32>,
        values: &[f64],
        kind: SymmetricFactorization,
        original: &dyn Fn(usize) -> usize,
    ) -> Result<FactorStats, LinearSolveError> {
        let FactorValues::Double(factor) = &mut self.factor_values else {
            return Err(LinearSolveError::NotFactored);
        };
        let matrix = SparseColMatRef::new(structure, values);
        let par = self.options.parallelism;
        let stack = MemStack::new(&mut self.workspace);
        match kind {
            SymmetricFactorization::Llt => {
                let failed = self
                    .symbolic
                    .factorize_numeric_llt(
                        factor,
                        matrix,
                        faer::Side::Lower,
                        LltRegularization::default(),
                        par,
                        stack,
                        Default::default(),
                    )
                    .is_err();
                if failed {
                    // faer's `NonPositivePivot { index }` does not reliably name the column
                    // (supernodal kernels report block offsets), so the failing pivot is located
                    // by an LDLᵀ of the same matrix, which never stops at a negative pivot.
                    return Err(self.locate_non_positive_pivot(structure, values, original));
                }
            }
            SymmetricFactorization::Ldlt => {
                self.symbolic
                    .factorize_numeric_ldlt(
                        factor,
                        matrix,
                        faer::Side::Lower,
                        continue_past_zero_pivots(),
                        par,
                        stack,
                        Default::default(),
                    )
                    .map_err(
                        |LdltError::ZeroPivot { index }| LinearSolveError::ZeroPivot {
                            dof: original(index.min(self.dof_count.saturating_sub(1))),
                            pivot: 0.0,
                        },
                    )?;
            }
        }
        let stats = self.scan_pivots(kind, original)?;
        self.factored = Some(kind);
        Ok(stats)
    }

    #[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(d > t)` also catches NaN pivots, on purpose
    fn locate_non_positive_pivot(
        &mut self,
        structure: SymbolicSparseColMatRef<'_, u32>,
        values: &[f64],
        original: &dyn Fn(usize) -> usize,
    ) -> LinearSolveError {
        let FactorValues::Double(factor) = &mut self.factor_values else {
            return LinearSolveError::NotFactored;
        };
        let matrix = SparseColMatRef::new(structure, values);
        let stack = MemStack::new(&mut self.workspace);
        let ldlt = self.symbolic.factorize_numeric_ldlt(
            factor,
            matrix,
            faer::Side::Lower,
            continue_past_zero_pivots(),
            self.options.parallelism,
            stack,
            Default::default(),
        );
        if let Err(LdltError::ZeroPivot { index }) = ldlt {
            return LinearSolveError::NonPositivePivot {
                dof: original(index.min(self.dof_count.saturating_sub(1))),
                pivot: 0.0,
            };
        }
        let pivots = self.pivots(SymmetricFactorization::Ldlt);
        let tolerance = self.options.pivot_tolerance;
        let k = (0..self.dof_count)
            .find(|&k| !(pivots[k] > tolerance * self.permuted_diagonal[k]) || pivots[k] <= TINY)
            .unwrap_or(0);
        LinearSolveError::NonPositivePivot {
            dof: original(k),
            pivot: pivots.get(k).copied().unwrap_or(f64::NAN),
        }
    }

    /// Pivot `d_k` in elimination order: `L_kk²` for LLᵀ, `D_kk` for LDLᵀ.
    fn pivots(&self, kind: SymmetricFactorization) -> Vec<f64> {
        let mut pivots = vec![0.0; self.dof_count];
        match self.symbolic.raw() {
            SymbolicCholeskyRaw::Supernodal(sym) => {
                let values = &self.factor_values;
                for s in 0..sym.n_supernodes() {
                    let begin = sym.supernode_begin()[s] as usize;
                    let end = sym.supernode_end()[s] as usize;
                    let offset = sym.col_ptr_for_val()[s] as usize;
                    let ncols = end - begin;
                    let nrows = (sym.col_ptr_for_val()[s + 1] as usize - offset) / ncols.max(1);
                    for j in 0..ncols {
                        pivots[begin + j] = values.get(offset + j * nrows + j);
                    }
                }
            }
            SymbolicCholeskyRaw::Simplicial(sym) => {
                // Column k of L starts with its diagonal (rows sorted, lower triangle).
                for (k, pivot) in pivots.iter_mut().enumerate() {
                    *pivot = self.factor_values.get(sym.col_ptr()[k] as usize);
                }
            }
        }
        if kind == SymmetricFactorization::Llt {
            pivots.iter_mut().for_each(|d| *d *= *d);
        }
        pivots
    }

    #[allow(clippy::neg_cmp_op_on_partial_ord)] // `!(d > t)` also catches NaN pivots, on purpose
    fn scan_pivots(
        &self,
        kind: SymmetricFactorization,
        original: &dyn Fn(usize) -> usize,
    ) -> Result<FactorStats, LinearSolveError> {
        let pivots = self.pivots(kind);
        let mut stats = FactorStats {
            negative_pivots: 0,
            smallest_pivot_ratio: f64::INFINITY,
        };
        for (k, &d) in pivots.iter().enumerate() {
            let scale = self.permuted_diagonal[k];
            if !(d.abs() > self.options.pivot_tolerance * scale) || d.abs() <= TINY {
                let dof = original(k);
                return Err(match kind {
                    SymmetricFactorization::Llt => {
                        LinearSolveError::NonPositivePivot { dof, pivot: d }
                    }
                    SymmetricFactorization::Ldlt => LinearSolveError::ZeroPivot { dof, pivot: d },
                });
            }
            if d < 0.0 {
                stats.negative_pivots += 1;
            }
            if scale > 0.0 {
                stats.smallest_pivot_ratio = stats.smallest_pivot_ratio.min(d.abs() / scale);
            }
        }
        Ok(stats)
    }

    /// Solve `A x = rhs` in place with the last factorization (mixed precision: refined to
    /// f64's backward error, or solved again in f64 if the refinement stalls).
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<(), LinearSolveError> {
        self.solve_in_place_to(rhs, 0.0)
    }

    /// Solve `A x = rhs` in place to the relative residual `forcing` (η ≥ 0): a
    /// mixed-precision solve may stop refining once `‖b − A x‖∞ ≤ η ‖b‖∞`, the inexact Newton
    /// condition of Dembo, Eisenstat and Steihaug (SIAM J. Numer. Anal. 19, 1982), or when
    /// it meets f64's backward error, whichever comes first. η = 0 asks for the latter. An
    /// f64 factorization solves exactly whatever η is.
    pub fn solve_in_place_to(
        &mut self,
        rhs: &mut [f64],
        forcing: f64,
    ) -> Result<(), LinearSolveError> {
        check_len("right-hand side", self.dof_count, rhs.len())?;
        let kind = self.factored.ok_or(LinearSolveError::NotFactored)?;
        let par = self.options.parallelism;
        let stack = MemStack::new(&mut self.workspace);
        match &self.factor_values {
            FactorValues::Double(factor) => {
                let rhs = column(rhs);
                match kind {
                    SymmetricFactorization::Llt => LltRef::new(&self.symbolic, factor)
                        .solve_in_place_with_conj(Conj::No, rhs, par, stack),
                    SymmetricFactorization::Ldlt => LdltRef::new(&self.symbolic, factor)
                        .solve_in_place_with_conj(Conj::No, rhs, par, stack),
                }
                Ok(())
            }
            FactorValues::Single(_) => self.solve_refined(kind, rhs, forcing),
        }
    }

    /// One solve with the f32 factor, in place.
    fn solve_single(&mut self, kind: SymmetricFactorization, rhs: &mut [f32]) {
        let FactorValues::Single(factor) = &self.factor_values else {
            return;
        };
        let par = self.options.parallelism;
        let stack = MemStack::new(&mut self.workspace);
        let n = rhs.len();
        let rhs = faer::MatMut::from_column_major_slice_mut(rhs, n, 1);
        match kind {
            SymmetricFactorization::Llt => LltRef::new(&self.symbolic, factor)
                .solve_in_place_with_conj(Conj::No, rhs, par, stack),
            SymmetricFactorization::Ldlt => LdltRef::new(&self.symbolic, factor)
                .solve_in_place_with_conj(Conj::No, rhs, par, stack),
        }
    }

    /// Iterative refinement: x₀ = Ã⁻¹ b, x_{k+1} = x_k + Ã⁻¹ (b − A x_k), with Ã⁻¹ the f32
    /// factor's solve and the residual in f64 (LAPACK `dsposv`). The right-hand sides handed
    /// to f32 are scaled by ‖b‖ so that tiny or huge residuals neither underflow nor overflow.
    fn solve_refined(
        &mut self,
        kind: SymmetricFactorization,
        rhs: &mut [f64],
        forcing: f64,
    ) -> Result<(), LinearSolveError> {
        let b = rhs.to_vec();
        let b_norm = norm(&b);
        if b_norm == 0.0 {
            rhs.fill(0.0);
            return Ok(());
        }
        let Some(matrix) = self.refinement.take() else {
            return Err(LinearSolveError::NotFactored);
        };
        let mut correction: Vec<f32> = b.iter().map(|&v| (v / b_norm) as f32).collect();
        self.solve_single(kind, &mut correction);
        let mut x: Vec<f64> = correction.iter().map(|&c| c as f64 * b_norm).collect();
        let mut residual = vec![0.0; b.len()];
        let mut previous = f64::INFINITY;
        let mut converged = false;
        let backward = (b.len() as f64).sqrt() * MIXED_BACKWARD_ERROR * matrix.norm_inf;
        let sufficient = forcing.max(0.0) * norm_inf(&b);
        for step in 0..=MAX_REFINEMENT_STEPS {
            matrix.residual(&b, &x, &mut residual);
            let r_norm = norm_inf(&residual);
            let target = backward * norm_inf(&x);
            if r_norm <= target {
                converged = true;
                break;
            }
            if r_norm <= sufficient {
                self.precision_statistics.inexact_solves += 1;
                converged = true;
                break;
            }
            let stalled = r_norm.is_nan() || r_norm > REFINEMENT_STALL * previous;
            if stalled || step == MAX_REFINEMENT_STEPS {
                converged = r_norm <= ROUND_OFF_FLOOR * target;
                break;
            }
            previous = r_norm;
            for (c, &r) in correction.iter_mut().zip(&residual) {
                *c = (r / r_norm) as f32;
            }
            self.solve_single(kind, &mut correction);
            for (x, &c) in x.iter_mut().zip(&correction) {
                *x += c as f64 * r_norm;
            }
            self.precision_statistics.refinement_steps += 1;
        }
        if converged {
            rhs.copy_from_slice(&x);
            self.refinement = Some(matrix);
            return Ok(());
        }
        // The f32 factor is too coarse for this matrix: f64 from here on.
        self.fall_back("the refinement stalled")?;
        let structure = matrix.pattern.faer_symbolic();
        let fwd: Option<Vec<u32>> = self.symbolic.perm().map(|p| p.arrays().0.to_vec());
        let original = |k: usize| {
            fwd.as_ref()
                .and_then(|f| f.get(k))
                .map_or(k, |&d| d as usize)
        };
        self.factor_double(structure, &matrix.values, kind, &original)?;
        rhs.copy_from_slice(&b);
        self.solve_in_place(rhs)
    }
}

/// The solver of a procedure's tangent systems: LDLᵀ over the lower triangle, or LU over a
/// full pattern (unsymmetric tangents), chosen by the pattern's storage kind.
#[derive(Debug)]
pub enum TangentSolver {
    Symmetric(SymmetricSolver),
    Unsymmetric(UnsymmetricSolver),
}

impl TangentSolver {
    /// Symbolic analysis for the pattern's kind (METIS ordering and mixed precision for the
    /// symmetric case, which shares the pattern for its refinement).
    pub fn analyze(pattern: &Arc<SparsityPattern>) -> Result<Self, LinearSolveError> {
        match pattern.kind() {
            PatternKind::SymmetricLower => {
                let options = SolverOptions {
                    ordering: FillOrdering::NodeNestedDissection,
                    precision: FactorPrecision::Mixed,
                    ..SolverOptions::default()
                };
                let mut solver = SymmetricSolver::analyze(pattern, options)?;
                solver.share_pattern(pattern);
                Ok(Self::Symmetric(solver))
            }
            PatternKind::Full => Ok(Self::Unsymmetric(UnsymmetricSolver::analyze(
                pattern,
                SolverOptions::default(),
            )?)),
        }
    }

    /// Numeric factorization (LDLᵀ without pivoting, or LU with partial pivoting).
    pub fn factor(
        &mut self,
        pattern: &SparsityPattern,
        values: &[f64],
    ) -> Result<(), LinearSolveError> {
        match self {
            Self::Symmetric(s) => s
                .factor(pattern, values, SymmetricFactorization::Ldlt)
                .map(|_| ()),
            Self::Unsymmetric(s) => s.factor(pattern, values),
        }
    }

    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<(), LinearSolveError> {
        self.solve_in_place_to(rhs, 0.0)
    }

    /// Solve to the relative residual `forcing` ([`SymmetricSolver::solve_in_place_to`]);
    /// LU solves exactly.
    pub fn solve_in_place_to(
        &mut self,
        rhs: &mut [f64],
        forcing: f64,
    ) -> Result<(), LinearSolveError> {
        match self {
            Self::Symmetric(s) => s.solve_in_place_to(rhs, forcing),
            Self::Unsymmetric(s) => s.solve_in_place(rhs),
        }
    }

    /// What the mixed-precision path of the symmetric solver did (None for LU).
    pub fn precision_statistics(&self) -> Option<PrecisionStatistics> {
        match self {
            Self::Symmetric(s) => Some(s.precision_statistics()),
            Self::Unsymmetric(_) => None,
        }
    }

    /// Bytes of the symmetric factor and faer's scratch (None for LU, whose factor faer
    /// sizes during the numeric factorization).
    pub fn memory_bytes(&self) -> Option<(usize, usize)> {
        match self {
            Self::Symmetric(s) => Some(s.memory_bytes()),
            Self::Unsymmetric(_) => None,
        }
    }
}

/// Replacement for exactly zero pivots, see [`continue_past_zero_pivots`].
const TINY: f64 = f64::MIN_POSITIVE;

/// faer's LDLᵀ stops at an exactly zero pivot and reports an index that does not name the
/// column reliably (supernodal kernels). With dynamic regularization (`|d| ≤ ε → ±δ`, faer
/// `LdltRegularization`, no sign hints) at ε = δ = `TINY`, it continues instead, and the
/// pivot scan then finds the first (numerically) zero pivot in elimination order.
fn continue_past_zero_pivots() -> LdltRegularization<'static, f64> {
    LdltRegularization {
        dynamic_regularization_signs: None,
        dynamic_regularization_delta: TINY,
        dynamic_regularization_epsilon: TINY,
    }
}

fn column(rhs: &mut [f64]) -> MatMut<'_, f64> {
    let n = rhs.len();
    faer::MatMut::from_column_major_slice_mut(rhs, n, 1)
}

fn inverse_permutation(new_to_old: &[u32], n: usize) -> Result<Vec<u32>, LinearSolveError> {
    let invalid = LinearSolveError::InvalidOrdering { dof_count: n };
    if new_to_old.len() != n {
        return Err(invalid);
    }
    let mut inverse = vec![u32::MAX; n];
    for (new, &old) in new_to_old.iter().enumerate() {
        match inverse.get_mut(old as usize) {
            Some(slot) if *slot == u32::MAX => *slot = new as u32,
            _ => return Err(invalid),
        }
    }
    Ok(inverse)
}

/// Runs of consecutive dofs with identical full adjacency (including each other): the
/// supervariables of an FE matrix are the dofs of one node. Returns run starts plus `n`.
pub fn supervariables(pattern: &SparsityPattern) -> Vec<usize> {
    let full = full_adjacency(pattern);
    let n = pattern.dof_count();
    let mut starts = vec![0usize];
    for dof in 1..n {
        let previous = &full.1[full.0[dof - 1]..full.0[dof]];
        let current = &full.1[full.0[dof]..full.0[dof + 1]];
        let same_run = previous == current && previous.binary_search(&(dof as u32)).is_ok();
        if !same_run {
            starts.push(dof);
        }
    }
    starts.push(n);
    starts
}

/// Full (both triangles, diagonal included) adjacency of a lower pattern in compressed form.
fn full_adjacency(pattern: &SparsityPattern) -> (Vec<usize>, Vec<u32>) {
    let n = pattern.dof_count();
    let (col_ptr, row_idx) = (pattern.col_ptr(), pattern.row_idx());
    let mut counts = vec![0usize; n + 1];
    for col in 0..n {
        for &row in &row_idx[col_ptr[col] as usize..col_ptr[col + 1] as usize] {
            counts[col + 1] += 1;
            if row as usize != col {
                counts[row as usize + 1] += 1;
            }
        }
    }
    for i in 0..n {
        counts[i + 1] += counts[i];
    }
    let mut next = counts.clone();
    let mut adjacency = vec![0u32; counts[n]];
    // Columns in increasing order push upper entries (row < col) first, in increasing col,
    // then the lower entries of the column itself in increasing row: each list ends sorted.
    for col in 0..n {
        for &row in &row_idx[col_ptr[col] as usize..col_ptr[col + 1] as usize] {
            let row = row as usize;
            if row != col {
                adjacency[next[row]] = col as u32;
                next[row] += 1;
            }
        }
        for &row in &row_idx[col_ptr[col] as usize..col_ptr[col + 1] as usize] {
            adjacency[next[col]] = row;
            next[col] += 1;
        }
    }
    (counts, adjacency)
}

/// Quotient graph of the supervariables: run starts (plus n) and the lower pattern of the
/// group graph (`q_ptr`, `q_idx`, each column's row groups sorted, diagonal included).
fn quotient_graph(pattern: &SparsityPattern) -> (Vec<usize>, Vec<u32>, Vec<u32>) {
    let starts = supervariables(pattern);
    let groups = starts.len() - 1;
    let mut group_of = vec![0u32; pattern.dof_count()];
    for g in 0..groups {
        group_of[starts[g]..starts[g + 1]].fill(g as u32);
    }
    // Lower pattern of the quotient graph: for each group's first column, its rows' groups.
    let (col_ptr, row_idx) = (pattern.col_ptr(), pattern.row_idx());
    let mut q_ptr = vec![0u32];
    let mut q_idx: Vec<u32> = Vec::new();
    for g in 0..groups {
        let start = q_idx.len();
        for col in starts[g]..starts[g + 1] {
            for &row in &row_idx[col_ptr[col] as usize..col_ptr[col + 1] as usize] {
                q_idx.push(group_of[row as usize]);
            }
        }
        q_idx[start..].sort_unstable();
        let mut write = start;
        for read in start..q_idx.len() {
            if write == start || q_idx[read] != q_idx[write - 1] {
                q_idx[write] = q_idx[read];
                write += 1;
            }
        }
        q_idx.truncate(write);
        q_ptr.push(q_idx.len() as u32);
    }
    (starts, q_ptr, q_idx)
}

/// Expand an ordering of supervariable groups to dofs, keeping each group's dofs adjacent.
fn expand_groups(starts: &[usize], group_order: impl Iterator<Item = usize>, n: usize) -> Vec<u32> {
    let mut new_to_old = Vec::with_capacity(n);
    for g in group_order {
        new_to_old.extend(starts[g] as u32..starts[g + 1] as u32);
    }
    new_to_old
}

/// METIS nested dissection (`METIS_NodeND`, Karypis & Kumar, SIAM J. Sci. Comput. 20, 1998)
/// on the supervariable (node) graph, expanded to dofs: the ordering CHOLMOD uses for 3D
/// meshes, with about 2.8 times less factorization time than AMD on the n = 20 block
/// (docs/linear_solvers.md).
fn node_nested_dissection_ordering(
    pattern: &SparsityPattern,
) -> Result<Vec<u32>, LinearSolveError> {
    let (starts, q_ptr, q_idx) = quotient_graph(pattern);
    let groups = starts.len() - 1;
    // Full adjacency without self loops, METIS's CSR input.
    let mut degree = vec![0 as metis_sys::idx_t; groups + 1];
    for g in 0..groups {
        for &h in &q_idx[q_ptr[g] as usize..q_ptr[g + 1] as usize] {
            if h as usize != g {
                degree[g + 1] += 1;
                degree[h as usize + 1] += 1;
            }
        }
    }
    for g in 0..groups {
        degree[g + 1] += degree[g];
    }
    let mut xadj = degree.clone();
    let mut adjncy = vec![0 as metis_sys::idx_t; degree[groups] as usize];
    for g in 0..groups {
        for &h in &q_idx[q_ptr[g] as usize..q_ptr[g + 1] as usize] {
            let h = h as usize;
            if h != g {
                adjncy[xadj[g] as usize] = h as metis_sys::idx_t;
                xadj[g] += 1;
                adjncy[xadj[h] as usize] = g as metis_sys::idx_t;
                xadj[h] += 1;
            }
        }
    }
    let xadj = degree;
    if groups <= 1 || adjncy.is_empty() {
        return Ok(expand_groups(&starts, 0..groups, pattern.dof_count()));
    }
    let mut nvtxs = groups as metis_sys::idx_t;
    let mut options = [0 as metis_sys::idx_t; metis_sys::METIS_NOPTIONS as usize];
    let mut perm = vec![0 as metis_sys::idx_t; groups];
    let mut iperm = vec![0 as metis_sys::idx_t; groups];
    let mut xadj = xadj;
    // SAFETY: METIS reads `nvtxs`, the CSR arrays (groups + 1 offsets, adjncy of the length
    // the offsets give) and writes exactly `groups` entries into perm and iperm.
    let status = unsafe {
        metis_sys::METIS_SetDefaultOptions(options.as_mut_ptr());
        metis_sys::METIS_NodeND(
            &mut nvtxs,
            xadj.as_mut_ptr(),
            adjncy.as_mut_ptr(),
            std::ptr::null_mut(),
            options.as_mut_ptr(),
            perm.as_mut_ptr(),
            iperm.as_mut_ptr(),
        )
    };
    if status != metis_sys::rstatus_et_METIS_OK {
        return Err(LinearSolveError::Resources(format!(
            "METIS_NodeND returned status {status}"
        )));
    }
    // METIS: row i of the permuted matrix is row perm[i] of the original.
    Ok(expand_groups(
        &starts,
        perm.iter().map(|&g| g as usize),
        pattern.dof_count(),
    ))
}

/// AMD on the supervariable quotient graph, expanded so a node's dofs stay consecutive.
fn node_amd_ordering(pattern: &SparsityPattern) -> Result<Vec<u32>, LinearSolveError> {
    let (starts, q_ptr, q_idx) = quotient_graph(pattern);
    let groups = starts.len() - 1;
    let quotient =
        faer::sparse::SymbolicSparseColMatRef::new_checked(groups, groups, &q_ptr, None, &q_idx);
    let mut fwd = vec![0u32; groups];
    let mut inv = vec![0u32; groups];
    let req = faer::sparse::linalg::amd::order_scratch::<u32>(groups, q_idx.len());
    let mut mem = MemBuffer::try_new(req).map_err(resources)?;
    faer::sparse::linalg::amd::order(
        &mut fwd,
        &mut inv,
        quotient,
        Default::default(),
        MemStack::new(&mut mem),
    )
    .map_err(resources)?;
    Ok(expand_groups(
        &starts,
        fwd.iter().map(|&g| g as usize),
        pattern.dof_count(),
    ))
}

/// Unsymmetric sparse LU with partial pivoting over a full [`SparsityPattern`] (follower
/// pressure, friction, cavity coupling). COLAMD column ordering computed once in `analyze`;
/// row pivoting happens in every `factor`.
pub struct UnsymmetricSolver {
    symbolic: SymbolicLu<u32>,
    numeric: NumericLu<u32, f64>,
    factored: bool,
    dof_count: usize,
    pattern_entries: usize,
    parallelism: Par,
    workspace: MemBuffer,
}

impl std::fmt::Debug for UnsymmetricSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("UnsymmetricSolver")
            .field("dof_count", &self.dof_count)
            .field("factored", &self.factored)
            .finish()
    }
}

impl UnsymmetricSolver {
    /// Symbolic analysis (COLAMD ordering, supernodal structure) of a full pattern.
    pub fn analyze(
        pattern: &SparsityPattern,
        options: SolverOptions,
    ) -> Result<Self, LinearSolveError> {
        if pattern.kind() != PatternKind::Full {
            return Err(LinearSolveError::WrongPatternKind {
                expected: PatternKind::Full,
                found: pattern.kind(),
            });
        }
        let params = LuSymbolicParams {
            supernodal_flop_ratio_threshold: threshold(options.kernel),
            ..Default::default()
        };
        let symbolic = factorize_symbolic_lu(pattern.faer_symbolic(), params).map_err(resources)?;
        let par = options.parallelism;
        let req = StackReq::any_of(&[
            symbolic.factorize_numeric_lu_scratch::<f64>(par, Default::default()),
            symbolic.solve_in_place_scratch::<f64>(1, par),
        ]);
        let workspace = MemBuffer::try_new(req).map_err(resources)?;
        Ok(Self {
            symbolic,
            numeric: NumericLu::new(),
            factored: false,
            dof_count: pattern.dof_count(),
            pattern_entries: pattern.stored_entries(),
            parallelism: par,
            workspace,
        })
    }

    /// Numeric LU of the matrix with `pattern`'s structure and `values`.
    pub fn factor(
        &mut self,
        pattern: &SparsityPattern,
        values: &[f64],
    ) -> Result<(), LinearSolveError> {
        self.factored = false;
        check_len("pattern dofs", self.dof_count, pattern.dof_count())?;
        check_len(
            "pattern entries",
            self.pattern_entries,
            pattern.stored_entries(),
        )?;
        check_len("matrix values", self.pattern_entries, values.len())?;
        let matrix = SparseColMatRef::new(pattern.faer_symbolic(), values);
        let stack = MemStack::new(&mut self.workspace);
        let col_fwd: Vec<u32> = self.symbolic.col_perm().arrays().0.to_vec();
        self.symbolic
            .factorize_numeric_lu(
                &mut self.numeric,
                matrix,
                self.parallelism,
                stack,
                Default::default(),
            )
            .map_err(|e| match e {
                LuError::SymbolicSingular { index } => LinearSolveError::StructurallySingular {
                    dof: col_fwd.get(index).map_or(index, |&d| d as usize),
                },
                LuError::Generic(e) => resources(e),
            })?;
        self.factored = true;
        Ok(())
    }

    /// Solve `A x = rhs` in place. A numerically singular matrix shows as a non-finite
    /// solution, reported with the first affected dof.
    pub fn solve_in_place(&mut self, rhs: &mut [f64]) -> Result<(), LinearSolveError> {
        check_len("right-hand side", self.dof_count, rhs.len())?;
        if !self.factored {
            return Err(LinearSolveError::NotFactored);
        }
        let stack = MemStack::new(&mut self.workspace);
        // SAFETY (faer contract): `numeric` is the output of `factorize_numeric_lu` with this
        // symbolic part; `factored` guarantees it.
        let lu = LuRef::new_unchecked(&self.symbolic, &self.numeric);
        lu.solve_in_place_with_conj(Conj::No, column(rhs), self.parallelism, stack);
        if let Some(dof) = rhs.iter().position(|x| !x.is_finite()) {
            self.factored = false;
            return Err(LinearSolveError::SingularSolution { dof });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::sparsity::{AssemblyPlan, ElementDofTable, PatternKind, CONSTRAINED_DOF};
    use nalgebra::{DMatrix, DVector};

    /// Chain of 2-dof "springs" between consecutive dofs, each with stiffness `k(e)`, plus a
    /// diagonal term `ground(d)` per dof; dofs listed in `fixed` are constrained.
    fn spring_chain(
        dof_count: usize,
        kind: PatternKind,
        k: impl Fn(usize) -> [f64; 4],
        ground: impl Fn(usize) -> f64,
    ) -> (AssemblyPlan, Vec<f64>) {
        let mut table = ElementDofTable::new();
        for e in 0..dof_count - 1 {
            table.push(&[e as u32, e as u32 + 1]);
        }
        // A second layer of longer springs makes the pattern less trivial (bandwidth 3).
        for e in 0..dof_count.saturating_sub(3) {
            table.push(&[e as u32, e as u32 + 3]);
        }
        let plan = AssemblyPlan::build(table, dof_count, kind).unwrap();
        let mut values = vec![0.0; plan.pattern.stored_entries()];
        for e in 0..plan.elements.element_count() {
            let dofs = plan.elements.element_dofs(e);
            let m = k(e);
            for a in 0..2 {
                for b in 0..2 {
                    if let Some(p) = plan.pattern.position(dofs[a] as usize, dofs[b] as usize) {
                        if kind == PatternKind::Full || dofs[a] >= dofs[b] {
                            values[p] += m[a + 2 * b];
                        }
                    }
                }
            }
        }
        for d in 0..dof_count {
            values[plan.pattern.position(d, d).unwrap()] += ground(d);
        }
        (plan, values)
    }

    fn dense(plan: &AssemblyPlan, values: &[f64]) -> DMatrix<f64> {
        let rows = plan.pattern.to_dense(values);
        let n = rows.len();
        DMatrix::from_fn(n, n, |i, j| rows[i][j])
    }

    fn rhs(n: usize) -> Vec<f64> {
        (0..n).map(|i| 1.0 + (i as f64 * 0.37).sin()).collect()
    }

    fn assert_close(x: &[f64], reference: &DVector<f64>, tol: f64) {
        let scale = reference.amax().max(1.0);
        for (i, (a, b)) in x.iter().zip(reference.iter()).enumerate() {
            assert!((a - b).abs() <= tol * scale, "entry {i}: {a} vs {b}");
        }
    }

    fn spring(kappa: f64) -> [f64; 4] {
        [kappa, -kappa, -kappa, kappa]
    }

    fn every_option() -> Vec<SolverOptions> {
        let mut all = Vec::new();
        for ordering in [
            FillOrdering::Amd,
            FillOrdering::NodeAmd,
            FillOrdering::NodeNestedDissection,
            FillOrdering::Identity,
        ] {
            for kernel in [KernelChoice::Supernodal, KernelChoice::Simplicial] {
                for precision in [FactorPrecision::Double, FactorPrecision::Mixed] {
                    all.push(SolverOptions {
                        ordering: ordering.clone(),
                        kernel,
                        precision,
                        ..Default::default()
                    });
                }
            }
        }
        all
    }

    /// Requirement: LLᵀ and LDLᵀ of an SPD matrix agree with a dense nalgebra solve, for every
    /// ordering and both kernels.
    #[test]
    fn spd_solve_matches_dense() {
        let n = 30;
        let (plan, values) = spring_chain(
            n,
            PatternKind::SymmetricLower,
            |e| spring(1.0 + e as f64),
            |d| 0.1 + 0.01 * d as f64,
        );
        let b = rhs(n);
        let reference = dense(&plan, &values)
            .lu()
            .solve(&DVector::from_vec(b.clone()))
            .unwrap();
        for options in every_option() {
            let mut solver = SymmetricSolver::analyze(&plan.pattern, options.clone()).unwrap();
            for kind in [SymmetricFactorization::Llt, SymmetricFactorization::Ldlt] {
                let stats = solver.factor(&plan.pattern, &values, kind).unwrap();
                assert_eq!(stats.negative_pivots, 0);
                let mut x = b.clone();
                solver.solve_in_place(&mut x).unwrap();
                assert_close(&x, &reference, 1e-10);
            }
        }
    }

    /// Requirement: an indefinite symmetric matrix (negative springs, as in a softening tangent
    /// past a limit point) is solved by LDLᵀ, its negative pivot count equals the number of
    /// negative eigenvalues, and LLᵀ refuses it with a typed error.
    #[test]
    fn indefinite_ldlt_reports_inertia() {
        let n = 24;
        let (plan, values) = spring_chain(
            n,
            PatternKind::SymmetricLower,
            |e| spring(if e % 5 == 0 { -0.7 } else { 2.0 }),
            |d| if d % 7 == 3 { -3.0 } else { 0.5 },
        );
        let k = dense(&plan, &values);
        let eigen = k.clone().symmetric_eigen();
        let negative = eigen.eigenvalues.iter().filter(|&&l| l < 0.0).count();
        assert!(negative > 0);
        assert!(
            eigen.eigenvalues.iter().all(|l| l.abs() > 1e-6),
            "test matrix is singular"
        );
        let b = rhs(n);
        let reference = k.lu().solve(&DVector::from_vec(b.clone())).unwrap();
        for options in every_option() {
            let mut solver = SymmetricSolver::analyze(&plan.pattern, options).unwrap();
            let stats = solver
                .factor(&plan.pattern, &values, SymmetricFactorization::Ldlt)
                .unwrap();
            assert_eq!(stats.negative_pivots, negative);
            let mut x = b.clone();
            solver.solve_in_place(&mut x).unwrap();
            assert_close(&x, &reference, 1e-9);
            let llt = solver.factor(&plan.pattern, &values, SymmetricFactorization::Llt);
            assert!(matches!(
                llt,
                Err(LinearSolveError::NonPositivePivot { .. })
            ));
            assert_eq!(
                solver.solve_in_place(&mut x),
                Err(LinearSolveError::NotFactored)
            );
        }
    }

    /// Requirement: an unsymmetric matrix (a follower-load-like skew part) is solved by LU.
    #[test]
    fn unsymmetric_lu_matches_dense() {
        let n = 20;
        let (plan, values) = spring_chain(
            n,
            PatternKind::Full,
            |e| {
                let kappa = 1.0 + e as f64 * 0.1;
                [kappa, -kappa + 0.3, -kappa - 0.2, kappa]
            },
            |_| 0.2,
        );
        let k = dense(&plan, &values);
        assert!((k.clone() - k.transpose()).amax() > 0.1);
        let b = rhs(n);
        let reference = k.lu().solve(&DVector::from_vec(b.clone())).unwrap();
        for kernel in [KernelChoice::Supernodal, KernelChoice::Simplicial] {
            let options = SolverOptions {
                kernel,
                ..Default::default()
            };
            let mut solver = UnsymmetricSolver::analyze(&plan.pattern, options).unwrap();
            solver.factor(&plan.pattern, &values).unwrap();
            let mut x = b.clone();
            solver.solve_in_place(&mut x).unwrap();
            assert_close(&x, &reference, 1e-10);
        }
    }

    /// Requirement: a floating chain (no ground spring on the last block, cut from the rest)
    /// is singular and the failure names a dof of the floating part, in original numbering.
    #[test]
    fn singular_matrix_reports_a_dof_of_the_floating_part() {
        // dofs 0..6 grounded chain; dofs 6..9 form a separate, ungrounded chain: a rigid mode.
        let mut table = ElementDofTable::new();
        for e in 0..5u32 {
            table.push(&[e, e + 1]);
        }
        table.push(&[6, 7]);
        table.push(&[7, 8]);
        table.push(&[CONSTRAINED_DOF, 0]);
        let n = 9;
        let plan = AssemblyPlan::build(table, n, PatternKind::SymmetricLower).unwrap();
        let mut values = vec![0.0; plan.pattern.stored_entries()];
        for e in 0..plan.elements.element_count() {
            let dofs = plan.elements.element_dofs(e);
            for a in 0..2 {
                for b in 0..=a {
                    let (i, j) = (dofs[a], dofs[b]);
                    if i != CONSTRAINED_DOF && j != CONSTRAINED_DOF {
                        let p = plan.pattern.position(i as usize, j as usize).unwrap();
                        values[p] += if a == b { 3.0 } else { -3.0 };
                    }
                }
            }
        }
        for options in every_option() {
            let mut solver = SymmetricSolver::analyze(&plan.pattern, options).unwrap();
            for kind in [SymmetricFactorization::Llt, SymmetricFactorization::Ldlt] {
                let dof = match solver.factor(&plan.pattern, &values, kind) {
                    Err(LinearSolveError::ZeroPivot { dof, .. })
                    | Err(LinearSolveError::NonPositivePivot { dof, .. }) => dof,
                    other => panic!("expected a pivot failure, got {other:?}"),
                };
                assert!((6..9).contains(&dof), "{kind:?}: dof {dof}");
            }
        }
        // LU: the same structure in full storage, a dof without any entry is structurally
        // singular; exact zero pivots show as a non-finite solution.
        let full = AssemblyPlan::build(plan.elements.clone(), n + 1, PatternKind::Full).unwrap();
        let values = vec![1.0; full.pattern.stored_entries()];
        let mut lu = UnsymmetricSolver::analyze(&full.pattern, SolverOptions::default()).unwrap();
        let outcome = lu.factor(&full.pattern, &values).and_then(|_| {
            let mut x = rhs(n + 1);
            lu.solve_in_place(&mut x)
        });
        assert!(
            matches!(
                outcome,
                Err(LinearSolveError::StructurallySingular { .. })
                    | Err(LinearSolveError::SingularSolution { .. })
            ),
            "{outcome:?}"
        );
    }

    /// Requirement: one symbolic analysis serves many numeric factorizations with new values
    /// (Newton iterations), each matching a fresh dense solve.
    #[test]
    fn symbolic_analysis_is_reused_across_refactorizations() {
        let n = 40;
        let (plan, _) = spring_chain(n, PatternKind::SymmetricLower, |_| spring(1.0), |_| 1.0);
        let mut solver = SymmetricSolver::analyze(&plan.pattern, SolverOptions::default()).unwrap();
        let mut lu_plan = None;
        for iteration in 1..=4 {
            let scale = iteration as f64;
            let (_, values) = spring_chain(
                n,
                PatternKind::SymmetricLower,
                |e| spring(scale + (e as f64 * scale).cos()),
                |d| 0.5 * scale + d as f64 * 0.01,
            );
            let b = rhs(n);
            let reference = dense(&plan, &values)
                .lu()
                .solve(&DVector::from_vec(b.clone()))
                .unwrap();
            solver
                .factor(&plan.pattern, &values, SymmetricFactorization::Llt)
                .unwrap();
            let mut x = b.clone();
            solver.solve_in_place(&mut x).unwrap();
            assert_close(&x, &reference, 1e-10);

            let (full, full_values) = spring_chain(
                n,
                PatternKind::Full,
                |e| spring(scale + (e as f64 * scale).cos()),
                |d| 0.5 * scale + d as f64 * 0.01,
            );
            let lu = lu_plan.get_or_insert_with(|| {
                UnsymmetricSolver::analyze(&full.pattern, SolverOptions::default()).unwrap()
            });
            lu.factor(&full.pattern, &full_values).unwrap();
            let mut x = b.clone();
            lu.solve_in_place(&mut x).unwrap();
            assert_close(&x, &reference, 1e-10);
        }
        let (other, values) =
            spring_chain(n + 1, PatternKind::SymmetricLower, |_| spring(1.0), |_| 1.0);
        assert!(matches!(
            solver.factor(&other.pattern, &values, SymmetricFactorization::Llt),
            Err(LinearSolveError::DimensionMismatch { .. })
        ));
    }

    /// Requirement: supervariables of a 3-dof-per-node pattern are the nodes.
    /// Requirement: a mixed-precision solve (f32 factor, f64 refinement) of an FE-like SPD
    /// matrix reaches f64's backward error ([`MIXED_BACKWARD_ERROR`]) in a few steps, agrees
    /// with the f64 solve, stores half the factor, and keeps the same refinement across solves.
    #[test]
    fn mixed_precision_refines_to_the_double_solution() {
        let n = 200;
        let (plan, values) = spring_chain(
            n,
            PatternKind::SymmetricLower,
            |e| spring(1.0 + (e % 7) as f64),
            |d| 1e-3 * (1 + d % 3) as f64,
        );
        let b = rhs(n);
        let reference = dense(&plan, &values)
            .lu()
            .solve(&DVector::from_vec(b.clone()))
            .unwrap();
        let options = |precision| SolverOptions {
            ordering: FillOrdering::NodeNestedDissection,
            precision,
            ..Default::default()
        };
        let mut double =
            SymmetricSolver::analyze(&plan.pattern, options(FactorPrecision::Double)).unwrap();
        let mut mixed =
            SymmetricSolver::analyze(&plan.pattern, options(FactorPrecision::Mixed)).unwrap();
        let pattern = std::sync::Arc::new(plan.pattern.clone());
        mixed.share_pattern(&pattern);
        double
            .factor(&plan.pattern, &values, SymmetricFactorization::Ldlt)
            .unwrap();
        mixed
            .factor(&pattern, &values, SymmetricFactorization::Ldlt)
            .unwrap();
        assert_eq!(2 * mixed.memory_bytes().0, double.memory_bytes().0);
        for solve in 1..=3 {
            let b: Vec<f64> = b.iter().map(|v| v * solve as f64).collect();
            let mut x = b.clone();
            mixed.solve_in_place(&mut x).unwrap();
            let mut r = vec![0.0; n];
            let kept = mixed.refinement.as_ref().unwrap();
            kept.residual(&b, &x, &mut r);
            let target = (n as f64).sqrt() * MIXED_BACKWARD_ERROR * kept.norm_inf * norm_inf(&x);
            assert!(
                norm_inf(&r) <= ROUND_OFF_FLOOR * target,
                "{:e} vs {target:e}",
                norm_inf(&r)
            );
            // As good as the f64 factorization's own answer.
            let mut y = b.clone();
            double.solve_in_place(&mut y).unwrap();
            let mut r_double = vec![0.0; n];
            kept.residual(&b, &y, &mut r_double);
            assert!(
                norm(&r) <= 4.0 * norm(&r_double) + 1e-15 * norm(&b),
                "mixed {:e}, double {:e}",
                norm(&r),
                norm(&r_double)
            );
            let scaled: DVector<f64> = &reference * solve as f64;
            assert_close(&x, &scaled, 1e-10);
            assert_close(&y, &scaled, 1e-10);
        }
        let stats = mixed.precision_statistics();
        assert_eq!((stats.single_factorizations, stats.fallbacks), (1, 0));
        assert!((3..=9).contains(&stats.refinement_steps), "{stats:?}");
        let mut zero = vec![0.0; n];
        mixed.solve_in_place(&mut zero).unwrap();
        assert!(zero.iter().all(|&v| v == 0.0));
    }

    /// Requirement: a solve given a forcing term η stops refining once
    /// ‖b − A x‖∞ ≤ η ‖b‖∞ (an inexact Newton step), counts it, and is still refined to f64's
    /// backward error when η is below what the f32 solve reaches.
    #[test]
    fn mixed_precision_stops_at_the_forcing_term() {
        let n = 200;
        let (plan, values) = spring_chain(
            n,
            PatternKind::SymmetricLower,
            |e| spring(1.0 + (e % 7) as f64),
            |d| 1e-3 * (1 + d % 3) as f64,
        );
        let pattern = std::sync::Arc::new(plan.pattern.clone());
        let mut mixed = SymmetricSolver::analyze(
            &plan.pattern,
            SolverOptions {
                precision: FactorPrecision::Mixed,
                ..Default::default()
            },
        )
        .unwrap();
        mixed.share_pattern(&pattern);
        mixed
            .factor(&pattern, &values, SymmetricFactorization::Ldlt)
            .unwrap();
        let b = rhs(n);
        let relative_residual = |mixed: &SymmetricSolver, x: &[f64]| {
            let mut r = vec![0.0; n];
            mixed.refinement.as_ref().unwrap().residual(&b, x, &mut r);
            norm_inf(&r) / norm_inf(&b)
        };
        let mut loose = b.clone();
        mixed.solve_in_place_to(&mut loose, 1e-3).unwrap();
        let stats = mixed.precision_statistics();
        assert_eq!(
            (stats.refinement_steps, stats.inexact_solves),
            (0, 1),
            "{stats:?}"
        );
        let loose_residual = relative_residual(&mixed, &loose);
        assert!(loose_residual <= 1e-3, "{loose_residual:e}");
        // The f32 answer alone is well short of f64's backward error.
        assert!(loose_residual > 1e-12, "{loose_residual:e}");
        let mut tight = b.clone();
        mixed.solve_in_place_to(&mut tight, 1e-14).unwrap();
        let stats = mixed.precision_statistics();
        assert!(stats.refinement_steps >= 1, "{stats:?}");
        let kept = mixed.refinement.as_ref().unwrap();
        let mut r = vec![0.0; n];
        kept.residual(&b, &tight, &mut r);
        let target = (n as f64).sqrt() * MIXED_BACKWARD_ERROR * kept.norm_inf * norm_inf(&tight);
        assert!(
            norm_inf(&r) <= ROUND_OFF_FLOOR * target,
            "{:e} vs {target:e}",
            norm_inf(&r)
        );
    }

    /// Requirement: a matrix too ill-conditioned for an f32 factor (springs from 1 down to
    /// 10⁻⁹ in series) makes the mixed solver fall back to f64, once, with an accurate answer.
    #[test]
    fn mixed_precision_falls_back_to_double_on_an_ill_conditioned_matrix() {
        let n = 40;
        let (plan, values) = spring_chain(
            n,
            PatternKind::SymmetricLower,
            |e| spring(10f64.powi(-((e % 10) as i32))),
            |d| if d == 0 { 1.0 } else { 0.0 },
        );
        let b = rhs(n);
        let reference = dense(&plan, &values)
            .lu()
            .solve(&DVector::from_vec(b.clone()))
            .unwrap();
        let mut solver = SymmetricSolver::analyze(
            &plan.pattern,
            SolverOptions {
                ordering: FillOrdering::NodeNestedDissection,
                precision: FactorPrecision::Mixed,
                ..Default::default()
            },
        )
        .unwrap();
        for _ in 0..2 {
            solver
                .factor(&plan.pattern, &values, SymmetricFactorization::Ldlt)
                .unwrap();
            let mut x = b.clone();
            solver.solve_in_place(&mut x).unwrap();
            let scale = reference.amax();
            for (a, r) in x.iter().zip(reference.iter()) {
                assert!((a - r).abs() <= 1e-6 * scale, "{a} vs {r}");
            }
        }
        let stats = solver.precision_statistics();
        assert_eq!(stats.fallbacks, 1, "{stats:?}");
        assert!(stats.fallback_reason.is_some());
        assert!(!solver.single());
    }

    #[test]
    fn supervariables_group_node_dofs() {
        let mut table = ElementDofTable::new();
        // two 2-node elements sharing node 1, 3 dofs per node
        table.push(&[0, 1, 2, 3, 4, 5]);
        table.push(&[3, 4, 5, 6, 7, 8]);
        let plan = AssemblyPlan::build(table, 9, PatternKind::SymmetricLower).unwrap();
        assert_eq!(supervariables(&plan.pattern), vec![0, 3, 6, 9]);
        let bad = SymmetricSolver::analyze(
            &plan.pattern,
            SolverOptions {
                ordering: FillOrdering::Custom(vec![0, 1, 1, 2, 3, 4, 5, 6, 7]),
                ..Default::default()
            },
        );
        assert!(matches!(bad, Err(LinearSolveError::InvalidOrdering { .. })));
    }
}

//! Global sparsity pattern of the stiffness matrix, computed once per step, and per-element
//! scatter maps so that assembly is a pure indexed add.
//!
//! ```text
//! element dof lists  ──build──▶  SparsityPattern { CSC col_ptr/row_idx (u32) }
//!   e: [d0 d1 … d23]              ElementScatter { e → value positions }
//!                                          │
//!   local K_e(a, b)  ───────── values[scatter(e, a, b)] += K_e(a, b)   (no search)
//! ```
//!
//! Two storage kinds:
//! - [`PatternKind::SymmetricLower`]: lower triangle (row ≥ column) in compressed sparse
//!   columns, which is the side faer's supernodal Cholesky reads without transposing
//!   (`faer::sparse::linalg::cholesky`, `SymbolicCholeskyRaw::Supernodal` uses `Side::Lower`).
//!   The scatter map covers the local lower triangle `a ≥ b` only (packed, `a(a+1)/2 + b`), which
//!   halves its memory; the local matrix must be symmetric.
//! - [`PatternKind::Full`]: both triangles, for the unsymmetric LU (follower pressure,
//!   friction). The scatter map covers every local `(a, b)`.
//!
//! Indices are `u32`: a 3D model with 4·10⁹ stored entries does not fit in memory anyway, and
//! `u32` halves the index memory compared with `usize`; building fails with
//! [`SparsityError::TooManyEntries`] instead of wrapping.
//!
//! The construction is the classical one (Saad, *Iterative Methods for Sparse Linear Systems*,
//! 2nd ed., §3.6; deal.II `DynamicSparsityPattern` + `SparsityPattern::copy_from`): a dof →
//! element incidence in compressed rows, then for each column the union of the dof lists of the
//! elements touching it, deduplicated with a stamp array and sorted.

use thiserror::Error;

/// Marker in an element dof list for a dof that is not a global unknown (fixed by a boundary
/// condition or eliminated by a constraint): its rows and columns are dropped from assembly.
pub const CONSTRAINED_DOF: u32 = u32::MAX;

/// Marker in a scatter map for a local entry that has no global position (a constrained dof).
pub const NO_POSITION: u32 = u32::MAX;

/// Which triangle(s) of the global matrix are stored.
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum PatternKind {
    /// Lower triangle (row ≥ column), for symmetric LLᵀ/LDLᵀ.
    SymmetricLower,
    /// Both triangles, for unsymmetric LU.
    Full,
}

/// Errors of pattern construction; they indicate a bug in the dof numbering, not a user
/// error, but are returned rather than panicking so the caller can attach the element label.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
pub enum SparsityError {
    /// An element lists a dof at or beyond the number of global dofs.
    #[error("element {element} lists dof {dof}, but there are only {dof_count} global dofs")]
    DofOutOfRange {
        element: usize,
        dof: u32,
        dof_count: usize,
    },
    /// An element lists the same global dof twice; the packed symmetric scatter map would then
    /// drop one of the two off-diagonal contributions to the diagonal entry.
    #[error("element {element} lists dof {dof} more than once")]
    DuplicateDof { element: usize, dof: u32 },
    /// More stored entries than `u32` positions can address.
    #[error("the sparsity pattern has more than 2^32 - 1 stored entries")]
    TooManyEntries,
}

/// Element → global dof table in compressed rows: element `e` owns
/// `dofs[offsets[e]..offsets[e + 1]]`. Entries equal to [`CONSTRAINED_DOF`] are skipped.
#[derive(Clone, Debug, Default)]
pub struct ElementDofTable {
    offsets: Vec<usize>,
    dofs: Vec<u32>,
}

impl ElementDofTable {
    /// An empty table.
    pub fn new() -> Self {
        Self {
            offsets: vec![0],
            dofs: Vec::new(),
        }
    }

    /// Append one element's dof list (local order = the element matrix's row order).
    pub fn push(&mut self, element_dofs: &[u32]) {
        if self.offsets.is_empty() {
            self.offsets.push(0);
        }
        self.dofs.extend_from_slice(element_dofs);
        self.offsets.push(self.dofs.len());
    }

    /// Number of elements.
    pub fn element_count(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// Global dofs of element `element` (may contain [`CONSTRAINED_DOF`]).
    pub fn element_dofs(&self, element: usize) -> &[u32] {
        &self.dofs[self.offsets[element]..self.offsets[element + 1]]
    }

    /// Largest number of dofs of one element (sizes the assembly scratch).
    pub fn max_element_dofs(&self) -> usize {
        self.offsets
            .windows(2)
            .map(|w| w[1] - w[0])
            .max()
            .unwrap_or(0)
    }
}

impl<'a> FromIterator<&'a [u32]> for ElementDofTable {
    fn from_iter<T: IntoIterator<Item = &'a [u32]>>(iter: T) -> Self {
        let mut table = Self::new();
        for dofs in iter {
            table.push(dofs);
        }
        table
    }
}

/// Global sparsity pattern in compressed sparse columns with sorted row indices.
#[derive(Clone, Debug)]
pub struct SparsityPattern {
    kind: PatternKind,
    dof_count: usize,
    col_ptr: Vec<u32>,
    row_idx: Vec<u32>,
}

impl SparsityPattern {
    /// Storage kind.
    pub fn kind(&self) -> PatternKind {
        self.kind
    }
    /// Number of global dofs (rows = columns).
    pub fn dof_count(&self) -> usize {
        self.dof_count
    }
    /// Number of stored entries (length of the value array).
    pub fn stored_entries(&self) -> usize {
        self.row_idx.len()
    }
    /// Column pointers, `dof_count + 1` entries.
    pub fn col_ptr(&self) -> &[u32] {
        &self.col_ptr
    }
    /// Row indices, sorted within each column.
    pub fn row_idx(&self) -> &[u32] {
        &self.row_idx
    }

    /// Position of entry `(row, col)` in the value array, by binary search (for tests, boundary
    /// conditions and diagnostics; assembly uses the scatter map instead). For the symmetric
    /// kind, `(row, col)` and `(col, row)` name the same stored entry.
    pub fn position(&self, row: usize, col: usize) -> Option<usize> {
        let (row, col) = match self.kind {
            PatternKind::SymmetricLower if row < col => (col, row),
            _ => (row, col),
        };
        if col >= self.dof_count {
            return None;
        }
        let start = self.col_ptr[col] as usize;
        let end = self.col_ptr[col + 1] as usize;
        let rows = &self.row_idx[start..end];
        rows.binary_search(&(row as u32)).ok().map(|k| start + k)
    }

    /// View for faer's sparse factorizations.
    pub fn faer_symbolic(&self) -> faer::sparse::SymbolicSparseColMatRef<'_, u32> {
        // The invariants (monotone col_ptr, sorted in-range rows without duplicates) hold by
        // construction in `build_pattern`; `new_checked` verifies them once more in O(nnz).
        faer::sparse::SymbolicSparseColMatRef::new_checked(
            self.dof_count,
            self.dof_count,
            &self.col_ptr,
            None,
            &self.row_idx,
        )
    }

    /// Dense copy of stored values (tests and tiny debugging problems); symmetric patterns are
    /// mirrored.
    #[allow(clippy::needless_range_loop)] // column-major CSC walk reads clearest by index
    pub fn to_dense(&self, values: &[f64]) -> Vec<Vec<f64>> {
        let n = self.dof_count;
        let mut dense = vec![vec![0.0; n]; n];
        for col in 0..n {
            for k in self.col_ptr[col] as usize..self.col_ptr[col + 1] as usize {
                let row = self.row_idx[k] as usize;
                dense[row][col] += values[k];
                if self.kind == PatternKind::SymmetricLower && row != col {
                    dense[col][row] += values[k];
                }
            }
        }
        dense
    }
}

/// Per-element scatter maps: for element `e` and local entry `(a, b)`, the position in the
/// global value array, or [`NO_POSITION`] when `a` or `b` is constrained. For
/// [`PatternKind::SymmetricLower`] only `a ≥ b` is stored, packed as `a(a+1)/2 + b`; for
/// [`PatternKind::Full`] all `(a, b)`, column-major `b·n + a` like the local matrix.
#[derive(Clone, Debug)]
pub struct ElementScatter {
    kind: PatternKind,
    /// Start of element `e`'s map in `positions`.
    offsets: Vec<usize>,
    positions: Vec<u32>,
}

impl ElementScatter {
    /// Storage kind of the pattern these positions refer to.
    pub fn kind(&self) -> PatternKind {
        self.kind
    }
    /// Value positions of element `element`.
    pub fn element_positions(&self, element: usize) -> &[u32] {
        &self.positions[self.offsets[element]..self.offsets[element + 1]]
    }
    /// Memory used by the maps in bytes (reported by the benchmark).
    pub fn memory_bytes(&self) -> usize {
        self.positions.len() * 4 + self.offsets.len() * std::mem::size_of::<usize>()
    }
}

/// Pattern plus scatter maps: everything assembly needs, computed once per step.
#[derive(Clone, Debug)]
pub struct AssemblyPlan {
    /// Shared with the mixed-precision solver, which computes its refinement residuals on it.
    pub pattern: std::sync::Arc<SparsityPattern>,
    pub scatter: ElementScatter,
    pub elements: ElementDofTable,
}

impl AssemblyPlan {
    /// Build the pattern of kind `kind` for `dof_count` global dofs and the scatter maps of the
    /// elements in `elements`.
    pub fn build(
        elements: ElementDofTable,
        dof_count: usize,
        kind: PatternKind,
    ) -> Result<Self, SparsityError> {
        validate(&elements, dof_count)?;
        let pattern = build_pattern(&elements, dof_count, kind)?;
        let scatter = build_scatter(&elements, &pattern);
        Ok(Self {
            pattern: std::sync::Arc::new(pattern),
            scatter,
            elements,
        })
    }
}

fn validate(elements: &ElementDofTable, dof_count: usize) -> Result<(), SparsityError> {
    if dof_count >= u32::MAX as usize {
        return Err(SparsityError::TooManyEntries);
    }
    let mut seen: Vec<u32> = Vec::new();
    for element in 0..elements.element_count() {
        seen.clear();
        for &dof in elements.element_dofs(element) {
            if dof == CONSTRAINED_DOF {
                continue;
            }
            if dof as usize >= dof_count {
                return Err(SparsityError::DofOutOfRange {
                    element,
                    dof,
                    dof_count,
                });
            }
            seen.push(dof);
        }
        seen.sort_unstable();
        if let Some(w) = seen.windows(2).find(|w| w[0] == w[1]) {
            return Err(SparsityError::DuplicateDof { element, dof: w[0] });
        }
    }
    Ok(())
}

/// Dof → elements incidence in compressed rows (counting sort over the element table).
fn dof_to_elements(elements: &ElementDofTable, dof_count: usize) -> (Vec<usize>, Vec<u32>) {
    let mut counts = vec![0usize; dof_count + 1];
    for &dof in &elements.dofs {
        if dof != CONSTRAINED_DOF {
            counts[dof as usize + 1] += 1;
        }
    }
    for i in 0..dof_count {
        counts[i + 1] += counts[i];
    }
    let mut next = counts.clone();
    let mut incident = vec![0u32; counts[dof_count]];
    for element in 0..elements.element_count() {
        for &dof in elements.element_dofs(element) {
            if dof != CONSTRAINED_DOF {
                incident[next[dof as usize]] = element as u32;
                next[dof as usize] += 1;
            }
        }
    }
    (counts, incident)
}

fn build_pattern(
    elements: &ElementDofTable,
    dof_count: usize,
    kind: PatternKind,
) -> Result<SparsityPattern, SparsityError> {
    let (incidence_ptr, incident) = dof_to_elements(elements, dof_count);
    let mut stamp = vec![u32::MAX; dof_count];
    let mut col_ptr = Vec::with_capacity(dof_count + 1);
    let mut row_idx: Vec<u32> = Vec::new();
    col_ptr.push(0u32);
    for col in 0..dof_count {
        let start = row_idx.len();
        for &element in &incident[incidence_ptr[col]..incidence_ptr[col + 1]] {
            for &row in elements.element_dofs(element as usize) {
                if row == CONSTRAINED_DOF || stamp[row as usize] == col as u32 {
                    continue;
                }
                if kind == PatternKind::SymmetricLower && (row as usize) < col {
                    continue;
                }
                stamp[row as usize] = col as u32;
                row_idx.push(row);
            }
        }
        row_idx[start..].sort_unstable();
        let end = u32::try_from(row_idx.len()).map_err(|_| SparsityError::TooManyEntries)?;
        if end == u32::MAX {
            return Err(SparsityError::TooManyEntries);
        }
        col_ptr.push(end);
    }
    row_idx.shrink_to_fit();
    Ok(SparsityPattern {
        kind,
        dof_count,
        col_ptr,
        row_idx,
    })
}

fn build_scatter(elements: &ElementDofTable, pattern: &SparsityPattern) -> ElementScatter {
    let kind = pattern.kind;
    let mut offsets = Vec::with_capacity(elements.element_count() + 1);
    offsets.push(0usize);
    let mut total = 0usize;
    for element in 0..elements.element_count() {
        let n = elements.element_dofs(element).len();
        total += match kind {
            PatternKind::SymmetricLower => n * (n + 1) / 2,
            PatternKind::Full => n * n,
        };
        offsets.push(total);
    }
    let mut positions = vec![NO_POSITION; total];
    for element in 0..elements.element_count() {
        let dofs = elements.element_dofs(element);
        let map = &mut positions[offsets[element]..offsets[element + 1]];
        let n = dofs.len();
        for b in 0..n {
            let first_a = match kind {
                PatternKind::SymmetricLower => b,
                PatternKind::Full => 0,
            };
            for a in first_a..n {
                let (row, col) = (dofs[a], dofs[b]);
                if row == CONSTRAINED_DOF || col == CONSTRAINED_DOF {
                    continue;
                }
                let slot = match kind {
                    PatternKind::SymmetricLower => a * (a + 1) / 2 + b,
                    PatternKind::Full => b * n + a,
                };
                // Every (row, col) of an element is in the pattern by construction.
                if let Some(position) = pattern.position(row as usize, col as usize) {
                    map[slot] = position as u32;
                }
            }
        }
    }
    ElementScatter {
        kind,
        offsets,
        positions,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two 1D bars sharing dof 1, dof 0 constrained: the pattern is the 2×2 tridiagonal
    /// block of dofs 1, 2 plus dof 3 coupled to 1.
    fn two_bars() -> ElementDofTable {
        [&[CONSTRAINED_DOF, 1][..], &[1, 2, 3][..]]
            .into_iter()
            .collect()
    }

    #[test]
    fn lower_pattern_holds_each_coupling_once() {
        let plan = AssemblyPlan::build(two_bars(), 4, PatternKind::SymmetricLower).unwrap();
        let p = &plan.pattern;
        // dof 0 is not touched by any element: its column is empty.
        assert_eq!(p.col_ptr(), &[0, 0, 3, 5, 6]);
        assert_eq!(p.row_idx(), &[1, 2, 3, 2, 3, 3]);
        assert_eq!(p.position(1, 3), p.position(3, 1));
    }

    #[test]
    fn full_pattern_is_structurally_symmetric() {
        let plan = AssemblyPlan::build(two_bars(), 4, PatternKind::Full).unwrap();
        let p = &plan.pattern;
        for col in 0..4 {
            for row in 0..4 {
                assert_eq!(
                    p.position(row, col).is_some(),
                    p.position(col, row).is_some()
                );
            }
        }
        assert_eq!(p.stored_entries(), 9);
    }

    #[test]
    fn scatter_skips_constrained_dofs() {
        let plan = AssemblyPlan::build(two_bars(), 4, PatternKind::SymmetricLower).unwrap();
        let first = plan.scatter.element_positions(0);
        // packed lower triangle of a 2-dof element: (0,0), (1,0), (1,1)
        assert_eq!(first[0], NO_POSITION);
        assert_eq!(first[1], NO_POSITION);
        assert_eq!(first[2] as usize, plan.pattern.position(1, 1).unwrap());
    }

    #[test]
    fn bad_dof_lists_are_typed_errors() {
        let out_of_range: ElementDofTable = [&[0, 7][..]].into_iter().collect();
        assert_eq!(
            AssemblyPlan::build(out_of_range, 4, PatternKind::Full).unwrap_err(),
            SparsityError::DofOutOfRange {
                element: 0,
                dof: 7,
                dof_count: 4
            }
        );
        let duplicate: ElementDofTable = [&[0, 1][..], &[2, 1, 2][..]].into_iter().collect();
        assert_eq!(
            AssemblyPlan::build(duplicate, 4, PatternKind::Full).unwrap_err(),
            SparsityError::DuplicateDof { element: 1, dof: 2 }
        );
    }
}

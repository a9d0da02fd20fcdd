//! Parallel assembly of element matrices and vectors into the global arrays through the
//! precomputed scatter maps of [`AssemblyPlan`].
//!
//! The element routine is any closure
//! `Fn(element_index, local_matrix, local_vector) -> Result<(), E>`, with the local matrix
//! column-major `n × n` (`local_matrix[a + b·n]`, `n` = the element's dof count) and zeroed
//! before each call; this is deal.II's *worker* (step-44 `assemble_system_one_cell`) with the
//! *scratch* being the per-thread local buffers and the *copy* being the scatter-add, which here
//! needs no search because positions come from [`ElementScatter`].
//!
//! Three strategies, measured in `docs/linear_solvers.md` (hex8 block, 3 dofs per node):
//! - [`AssemblyStrategy::Serial`]: one thread, the reference.
//! - [`AssemblyStrategy::Coloured`]: elements are greedily coloured so that no two elements of
//!   one colour share a free dof (fenris / deal.II `WorkStream` with graph colouring); within a
//!   colour, threads add straight into the global arrays without locks since their target
//!   entries are disjoint.
//! - [`AssemblyStrategy::ThreadLocal`]: each thread assembles a contiguous range of elements
//!   into its own copy of the value arrays, which are then summed (map-reduce). Costs one extra
//!   copy of the matrix values per thread.
//!
//! [`AssemblyStrategy::Coloured`] is the default because it needs no extra memory; on the
//! shared, loaded 2-core benchmark machine neither parallel strategy beat serial yet (with a
//! trivially cheap element routine; see docs/linear_solvers.md), so this is provisional.

/// One thread's matrix and vector sums (thread-local strategy), or the element that failed.
type PartialSums<E> = Result<(Vec<f64>, Vec<f64>), AssembleFailure<E>>;

use super::sparsity::{AssemblyPlan, ElementDofTable, PatternKind, CONSTRAINED_DOF, NO_POSITION};
use rayon::prelude::*;
use thiserror::Error;

/// How elements are distributed over threads.
#[derive(Copy, Clone, Debug, Default, PartialEq, Eq)]
pub enum AssemblyStrategy {
    /// All elements on the calling thread.
    Serial,
    /// Colour by colour, elements of one colour in parallel, writing directly.
    #[default]
    Coloured,
    /// Per-thread copies of the global arrays, summed at the end.
    ThreadLocal,
}

/// An element routine failed; carries the element index so the caller can name the element.
#[derive(Debug, Error)]
#[error("element {element}: {source}")]
pub struct AssemblyError<E: std::error::Error + 'static> {
    pub element: usize,
    #[source]
    pub source: E,
}

/// Output arrays had the wrong length for the plan.
#[derive(Debug, Error, Clone, PartialEq, Eq)]
#[error("assembly target has length {found}, the plan needs {expected}")]
pub struct TargetLengthError {
    pub expected: usize,
    pub found: usize,
}

/// Element partition into colours: no two elements of one colour share a free dof.
#[derive(Clone, Debug)]
pub struct ElementColouring {
    /// Elements of colour `c`: `elements[offsets[c]..offsets[c + 1]]`.
    offsets: Vec<usize>,
    elements: Vec<u32>,
}

impl ElementColouring {
    /// Greedy first-fit colouring in element order (Welsh–Powell without the degree sort: mesh
    /// elements have nearly equal degree). Per dof a 64-bit mask of the colours already used
    /// around it; elements that find all 64 colours taken go into extra colours handled the same
    /// way on a second pass, so any mesh is accepted.
    pub fn greedy(elements: &ElementDofTable, dof_count: usize) -> Self {
        let mut colour_of = vec![u32::MAX; elements.element_count()];
        let mut pending: Vec<usize> = (0..elements.element_count()).collect();
        let mut base = 0u32;
        let mut colour_count = 0u32;
        let mut masks = vec![0u64; dof_count];
        while !pending.is_empty() {
            masks.iter_mut().for_each(|m| *m = 0);
            let mut deferred = Vec::new();
            for &element in &pending {
                let dofs = elements.element_dofs(element);
                let forbidden = dofs
                    .iter()
                    .filter(|&&d| d != CONSTRAINED_DOF)
                    .fold(0u64, |acc, &d| acc | masks[d as usize]);
                if forbidden == u64::MAX {
                    deferred.push(element);
                    continue;
                }
                let colour = (!forbidden).trailing_zeros();
                for &d in dofs.iter().filter(|&&d| d != CONSTRAINED_DOF) {
                    masks[d as usize] |= 1 << colour;
                }
                colour_of[element] = base + colour;
                colour_count = colour_count.max(base + colour + 1);
            }
            base += 64;
            pending = deferred;
        }
        // Counting sort of elements by colour, dropping unused colour numbers.
        let mut counts = vec![0usize; colour_count as usize + 1];
        for &c in &colour_of {
            counts[c as usize + 1] += 1;
        }
        let mut offsets = vec![0usize];
        let mut remap = vec![usize::MAX; colour_count as usize];
        for c in 0..colour_count as usize {
            if counts[c + 1] > 0 {
                remap[c] = offsets.len() - 1;
                offsets.push(offsets.last().copied().unwrap_or(0) + counts[c + 1]);
            }
        }
        let mut next = offsets.clone();
        let mut sorted = vec![0u32; colour_of.len()];
        for (element, &c) in colour_of.iter().enumerate() {
            let slot = &mut next[remap[c as usize]];
            sorted[*slot] = element as u32;
            *slot += 1;
        }
        Self {
            offsets,
            elements: sorted,
        }
    }

    /// Number of colours.
    pub fn colour_count(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Elements of colour `colour`.
    pub fn colour(&self, colour: usize) -> &[u32] {
        &self.elements[self.offsets[colour]..self.offsets[colour + 1]]
    }
}

/// Assembles through an [`AssemblyPlan`]; holds the colouring (built lazily, once).
#[derive(Clone, Debug)]
pub struct Assembler {
    strategy: AssemblyStrategy,
    colouring: Option<ElementColouring>,
}

/// Raw shared pointer for the coloured strategy. Safety rests on the colouring: within one
/// colour no two elements write the same position.
#[derive(Copy, Clone)]
struct SharedSlice {
    ptr: *mut f64,
    len: usize,
}
// SAFETY: only used for writes to disjoint indices from different threads (see `Coloured`).
unsafe impl Send for SharedSlice {}
unsafe impl Sync for SharedSlice {}

impl SharedSlice {
    fn new(slice: &mut [f64]) -> Self {
        Self {
            ptr: slice.as_mut_ptr(),
            len: slice.len(),
        }
    }
    /// # Safety
    /// No other thread may access index `i` concurrently.
    #[inline(always)]
    unsafe fn add(&self, i: usize, value: f64) {
        debug_assert!(i < self.len);
        *self.ptr.add(i) += value;
    }
}

impl Assembler {
    /// An assembler for `plan` with the given strategy.
    pub fn new(plan: &AssemblyPlan, strategy: AssemblyStrategy) -> Self {
        let colouring = (strategy == AssemblyStrategy::Coloured)
            .then(|| ElementColouring::greedy(&plan.elements, plan.pattern.dof_count()));
        Self {
            strategy,
            colouring,
        }
    }

    /// Strategy in use.
    pub fn strategy(&self) -> AssemblyStrategy {
        self.strategy
    }

    /// Colouring, when the strategy uses one.
    pub fn colouring(&self) -> Option<&ElementColouring> {
        self.colouring.as_ref()
    }

    /// Add every element's matrix into `matrix_values` (laid out as `plan.pattern`) and its
    /// vector into `vector` (length = dof count). The targets are *added to*, so the caller
    /// zeroes them (or keeps contributions assembled before). On an element error the targets
    /// are partially assembled and the error names one failing element.
    ///
    /// Without `matrix_values` (a residual-only assembly) the routine's local matrix is
    /// neither zeroed nor scattered: the routine is expected not to fill it, and whatever it
    /// writes there is dropped.
    pub fn assemble<F, E>(
        &self,
        plan: &AssemblyPlan,
        matrix_values: Option<&mut [f64]>,
        vector: &mut [f64],
        element_routine: F,
    ) -> Result<(), AssembleFailure<E>>
    where
        F: Fn(usize, &mut [f64], &mut [f64]) -> Result<(), E> + Sync,
        E: std::error::Error + Send + 'static,
    {
        let with_matrix = matrix_values.is_some();
        let mut no_matrix: [f64; 0] = [];
        let matrix_values = match matrix_values {
            Some(m) => {
                check_len(plan.pattern.stored_entries(), m.len())?;
                m
            }
            None => &mut no_matrix[..],
        };
        check_len(plan.pattern.dof_count(), vector.len())?;
        let max_dofs = plan.elements.max_element_dofs();
        let new_scratch = || (vec![0.0; max_dofs * max_dofs], vec![0.0; max_dofs]);
        let threads = rayon::current_num_threads();
        let element_count = plan.elements.element_count();
        match (self.strategy, &self.colouring) {
            (AssemblyStrategy::Coloured, Some(colouring)) if threads > 1 => {
                let matrix = SharedSlice::new(matrix_values);
                let vec_out = SharedSlice::new(vector);
                for colour in 0..colouring.colour_count() {
                    colouring.colour(colour).par_iter().try_for_each_init(
                        new_scratch,
                        |(local_matrix, local_vector), &element| {
                            let element = element as usize;
                            compute_local(
                                plan,
                                element,
                                with_matrix.then_some(&mut local_matrix[..]),
                                local_vector,
                                &element_routine,
                            )?;
                            // SAFETY: elements of one colour share no free dof, hence no
                            // matrix position and no vector entry (ElementColouring::greedy).
                            unsafe {
                                scatter_add(
                                    plan,
                                    element,
                                    with_matrix.then_some(&local_matrix[..]),
                                    local_vector,
                                    |i, v| matrix.add(i, v),
                                    |i, v| vec_out.add(i, v),
                                )
                            };
                            Ok::<(), AssemblyError<E>>(())
                        },
                    )?;
                }
                Ok(())
            }
            (AssemblyStrategy::ThreadLocal, _) if threads > 1 => {
                let chunk = element_count.div_ceil(threads).max(1);
                let partials: Vec<PartialSums<E>> = (0..element_count)
                    .step_by(chunk)
                    .collect::<Vec<_>>()
                    .into_par_iter()
                    .map(|start| {
                        let mut m = vec![0.0; matrix_values.len()];
                        let mut v = vec![0.0; vector.len()];
                        let (mut lm, mut lv) = new_scratch();
                        for element in start..(start + chunk).min(element_count) {
                            compute_local(
                                plan,
                                element,
                                with_matrix.then_some(&mut lm[..]),
                                &mut lv,
                                &element_routine,
                            )?;
                            scatter_add(
                                plan,
                                element,
                                with_matrix.then_some(&lm[..]),
                                &lv,
                                |i, x| m[i] += x,
                                |i, x| v[i] += x,
                            );
                        }
                        Ok((m, v))
                    })
                    .collect();
                let mut summed = Vec::with_capacity(partials.len());
                for partial in partials {
                    summed.push(partial?);
                }
                let block = 1 << 14;
                matrix_values
                    .par_chunks_mut(block)
                    .enumerate()
                    .for_each(|(k, out)| {
                        for (m, _) in &summed {
                            for (o, x) in out.iter_mut().zip(&m[k * block..]) {
                                *o += x;
                            }
                        }
                    });
                for (_, v) in &summed {
                    for (o, x) in vector.iter_mut().zip(v) {
                        *o += x;
                    }
                }
                Ok(())
            }
            _ => {
                let (mut lm, mut lv) = new_scratch();
                for element in 0..element_count {
                    compute_local(
                        plan,
                        element,
                        with_matrix.then_some(&mut lm[..]),
                        &mut lv,
                        &element_routine,
                    )?;
                    scatter_add(
                        plan,
                        element,
                        with_matrix.then_some(&lm[..]),
                        &lv,
                        |i, x| matrix_values[i] += x,
                        |i, x| vector[i] += x,
                    );
                }
                Ok(())
            }
        }
    }
}

/// Failure of [`Assembler::assemble`].
#[derive(Debug, Error)]
pub enum AssembleFailure<E: std::error::Error + 'static> {
    #[error(transparent)]
    Element(#[from] AssemblyError<E>),
    #[error(transparent)]
    TargetLength(#[from] TargetLengthError),
}

fn check_len<E: std::error::Error + 'static>(
    expected: usize,
    found: usize,
) -> Result<(), AssembleFailure<E>> {
    if expected == found {
        Ok(())
    } else {
        Err(TargetLengthError { expected, found }.into())
    }
}

/// The *worker* step: one element's local arrays, zeroed first. `local_matrix` is the
/// scratch of an assembly with a matrix; without one the routine gets an empty slice.
#[inline]
fn compute_local<F, E>(
    plan: &AssemblyPlan,
    element: usize,
    local_matrix: Option<&mut [f64]>,
    local_vector: &mut [f64],
    element_routine: &F,
) -> Result<(), AssemblyError<E>>
where
    F: Fn(usize, &mut [f64], &mut [f64]) -> Result<(), E>,
    E: std::error::Error + 'static,
{
    let n = plan.elements.element_dofs(element).len();
    let local_matrix = match local_matrix {
        Some(m) => {
            let m = &mut m[..n * n];
            m.fill(0.0);
            m
        }
        None => &mut [],
    };
    let local_vector = &mut local_vector[..n];
    local_vector.fill(0.0);
    element_routine(element, local_matrix, local_vector)
        .map_err(|source| AssemblyError { element, source })
}

/// The *copy* step: add one element's local arrays at its scatter positions (the matrix
/// only when there is one).
#[inline]
fn scatter_add(
    plan: &AssemblyPlan,
    element: usize,
    local_matrix: Option<&[f64]>,
    local_vector: &[f64],
    mut add_matrix: impl FnMut(usize, f64),
    mut add_vector: impl FnMut(usize, f64),
) {
    let dofs = plan.elements.element_dofs(element);
    let positions = plan.scatter.element_positions(element);
    let n = dofs.len();
    let kind = plan.scatter.kind();
    match local_matrix.map(|m| (kind, m)) {
        None => {}
        Some((PatternKind::SymmetricLower, local_matrix)) => {
            for a in 0..n {
                let row = &positions[a * (a + 1) / 2..a * (a + 1) / 2 + a + 1];
                for (b, &p) in row.iter().enumerate() {
                    if p != NO_POSITION {
                        add_matrix(p as usize, local_matrix[a + b * n]);
                    }
                }
            }
        }
        Some((PatternKind::Full, local_matrix)) => {
            for (slot, &p) in positions.iter().enumerate() {
                if p != NO_POSITION {
                    add_matrix(p as usize, local_matrix[slot]);
                }
            }
        }
    }
    for (a, &dof) in dofs.iter().enumerate() {
        if dof != CONSTRAINED_DOF {
            add_vector(dof as usize, local_vector[a]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::sparsity::{AssemblyPlan, ElementDofTable, PatternKind};

    /// Small deterministic generator (xorshift64*), so tests need no extra dependency.
    pub(crate) struct Lcg(u64);
    impl Lcg {
        pub(crate) fn next_f64(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
        }
        pub(crate) fn below(&mut self, n: usize) -> usize {
            (self.next_f64() * n as f64) as usize % n
        }
    }

    /// Random mesh: `elements` elements of 2..=6 distinct dofs among `dofs`, some constrained.
    fn random_mesh(seed: u64, dof_count: usize, element_count: usize) -> ElementDofTable {
        let mut rng = Lcg(seed);
        let mut table = ElementDofTable::new();
        for _ in 0..element_count {
            let n = 2 + rng.below(5);
            let mut dofs: Vec<u32> = Vec::new();
            while dofs.len() < n {
                let d = rng.below(dof_count) as u32;
                if !dofs.contains(&d) {
                    dofs.push(d);
                }
            }
            if rng.next_f64() < 0.2 {
                dofs[0] = CONSTRAINED_DOF;
            }
            table.push(&dofs);
        }
        table
    }

    /// Element routine: symmetric local matrix and vector depending on element and entry only.
    fn local_values(element: usize, m: &mut [f64], v: &mut [f64]) -> Result<(), std::io::Error> {
        let n = v.len();
        for a in 0..n {
            v[a] = (element * 7 + a) as f64 * 0.5;
            for b in 0..n {
                let (i, j) = (a.max(b), a.min(b));
                m[a + b * n] = ((element + 1) * (i * 3 + j + 1)) as f64 * 0.01;
            }
        }
        Ok(())
    }

    fn dense_reference(table: &ElementDofTable, dof_count: usize) -> (Vec<Vec<f64>>, Vec<f64>) {
        let mut k = vec![vec![0.0; dof_count]; dof_count];
        let mut r = vec![0.0; dof_count];
        for e in 0..table.element_count() {
            let dofs = table.element_dofs(e);
            let n = dofs.len();
            let mut m = vec![0.0; n * n];
            let mut v = vec![0.0; n];
            local_values(e, &mut m, &mut v).unwrap();
            for a in 0..n {
                if dofs[a] == CONSTRAINED_DOF {
                    continue;
                }
                r[dofs[a] as usize] += v[a];
                for b in 0..n {
                    if dofs[b] != CONSTRAINED_DOF {
                        k[dofs[a] as usize][dofs[b] as usize] += m[a + b * n];
                    }
                }
            }
        }
        (k, r)
    }

    /// Requirement: every strategy and both storage kinds reproduce the dense reference assembly
    /// of a random mesh exactly up to round-off.
    #[test]
    fn assembly_equals_dense_reference_for_random_mesh() {
        let dof_count = 40;
        let table = random_mesh(0x9E37_79B9_7F4A_7C15, dof_count, 60);
        let (k_ref, r_ref) = dense_reference(&table, dof_count);
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(2)
            .build()
            .unwrap();
        for kind in [PatternKind::SymmetricLower, PatternKind::Full] {
            let plan = AssemblyPlan::build(table.clone(), dof_count, kind).unwrap();
            for strategy in [
                AssemblyStrategy::Serial,
                AssemblyStrategy::Coloured,
                AssemblyStrategy::ThreadLocal,
            ] {
                let assembler = Assembler::new(&plan, strategy);
                let mut values = vec![0.0; plan.pattern.stored_entries()];
                let mut residual = vec![0.0; dof_count];
                pool.install(|| {
                    assembler.assemble(&plan, Some(&mut values), &mut residual, local_values)
                })
                .unwrap();
                let dense = plan.pattern.to_dense(&values);
                for i in 0..dof_count {
                    assert!(
                        (residual[i] - r_ref[i]).abs() < 1e-12,
                        "{kind:?} {strategy:?}"
                    );
                    for j in 0..dof_count {
                        assert!(
                            (dense[i][j] - k_ref[i][j]).abs() < 1e-12,
                            "{kind:?} {strategy:?} ({i},{j})"
                        );
                    }
                }
            }
        }
    }

    /// Requirement: a colouring never puts two elements sharing a free dof in one colour.
    #[test]
    fn colours_do_not_share_dofs() {
        let dof_count = 30;
        let table = random_mesh(7, dof_count, 200);
        let colouring = ElementColouring::greedy(&table, dof_count);
        let mut total = 0;
        for c in 0..colouring.colour_count() {
            let mut owner = vec![false; dof_count];
            for &e in colouring.colour(c) {
                for &d in table.element_dofs(e as usize) {
                    if d != CONSTRAINED_DOF {
                        assert!(!owner[d as usize], "colour {c} shares dof {d}");
                        owner[d as usize] = true;
                    }
                }
            }
            total += colouring.colour(c).len();
        }
        assert_eq!(total, 200);
    }

    #[derive(Debug, Error)]
    #[error("negative Jacobian")]
    struct BadElement;

    /// Requirement: an element failure is returned with the element's index, not a panic.
    #[test]
    fn element_failure_names_the_element() {
        let table = random_mesh(3, 20, 10);
        let plan = AssemblyPlan::build(table, 20, PatternKind::SymmetricLower).unwrap();
        let assembler = Assembler::new(&plan, AssemblyStrategy::Serial);
        let mut values = vec![0.0; plan.pattern.stored_entries()];
        let mut residual = vec![0.0; 20];
        let err = assembler
            .assemble(&plan, Some(&mut values), &mut residual, |e, _, _| {
                if e == 4 {
                    Err(BadElement)
                } else {
                    Ok(())
                }
            })
            .unwrap_err();
        assert!(matches!(
            err,
            AssembleFailure::Element(AssemblyError { element: 4, .. })
        ));
        let mut short = vec![0.0; 3];
        let err = assembler
            .assemble(&plan, Some(&mut values), &mut short, |_, _, _| {
                Ok::<(), BadElement>(())
            })
            .unwrap_err();
        assert!(matches!(err, AssembleFailure::TargetLength(_)));
    }
}

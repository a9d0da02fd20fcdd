//! Solution procedures. [`linear`] wraps faer's sparse direct solvers with a reusable symbolic
//! analysis and typed, dof-indexed failures; [`quasi_newton`] reuses a factorization across
//! iterations with BFGS updates (`*SOLUTION TECHNIQUE, TYPE=QUASI-NEWTON`).

pub mod least_squares;
pub mod line_search;
pub mod linear;
pub mod newton;
pub mod quasi_newton;

//! tread: a finite-element program for Abaqus-style keyword decks, for elastomer and tire
//! dynamics.
//!
//! ```text
//! deck text (+ *INCLUDE files)
//!   │  deck::{source, syntax, block, include, parameter}   grammar/deck.pest
//!   ▼
//! Deck { sources, blocks, parameters, diagnostics }
//!   │  keywords::{registry, decode, mesh, material, ...}  one file per keyword family
//!   ▼
//! model::Model  (plain data with deck spans) ── model::validate
//!   ▼
//! solver → output (HDF5) → post / calibrate / diagnose
//! ```
//!
//! Errors are [`diag::Diagnostic`]s with spans, collected so that one run reports every
//! problem.

#![warn(clippy::unwrap_used)]

pub mod analysis;
pub mod calibrate;
pub mod cavity;
pub mod check;
pub mod contact;
pub mod deck;
pub mod diag;
pub mod diagnose;
pub mod element;
pub mod keywords;
pub mod material;
pub mod model;
pub mod output;
pub mod point;
pub mod post;
pub mod procedure;
pub mod regress;
pub mod solve;

pub use deck::{Deck, ReadOptions};
pub use model::Model;

/// Read a deck and build its model database. Diagnostics of both stages are returned
/// together; the model is usable only when there is no error among them.
pub fn load(path: &std::path::Path, opts: &ReadOptions) -> (Deck, Model, diag::DiagnosticSink) {
    let mut deck = Deck::read(path, opts);
    let (model, mut diags) = keywords::decode::decode(&deck);
    let mut all = std::mem::take(&mut deck.diagnostics);
    all.extend(std::mem::take(&mut diags));
    (deck, model, all)
}

/// [`load`] for a command: the diagnostics go to stderr (in colour on a terminal); the deck
/// and its model come back only when there was no error.
pub fn load_for_command(path: &std::path::Path, opts: &ReadOptions) -> Option<(Deck, Model)> {
    let (deck, model, diags) = load(path, opts);
    let sorted = diags.sorted();
    if !sorted.is_empty() {
        let color = std::io::IsTerminal::is_terminal(&std::io::stderr());
        eprint!("{}", diag::render(&sorted, &deck.sources, color));
    }
    if diags.has_errors() {
        eprintln!(
            "{}: {} errors; nothing was run",
            path.display(),
            diags.error_count()
        );
        return None;
    }
    Some((deck, model))
}

/// The job name of a deck file, the stem of its result files: `shear.inp` and
/// `shear.inp.gz` are job `shear`.
pub fn job_name(path: &std::path::Path) -> String {
    let file = path
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_else(|| "job".into());
    let file = file.strip_suffix(".gz").unwrap_or(&file);
    match file.strip_suffix(".inp") {
        Some(stem) => stem.to_string(),
        None => std::path::Path::new(file)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "job".into()),
    }
}

/// [`load`] from text (tests, fuzzing); includes resolve relative to `path`'s folder.
pub fn load_text(
    path: &std::path::Path,
    text: &str,
    opts: &ReadOptions,
) -> (Deck, Model, diag::DiagnosticSink) {
    let mut deck = Deck::from_text(path, text, opts);
    let (model, mut diags) = keywords::decode::decode(&deck);
    let mut all = std::mem::take(&mut deck.diagnostics);
    all.extend(std::mem::take(&mut diags));
    (deck, model, all)
}

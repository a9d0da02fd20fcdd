//! Output requests of a step: `*OUTPUT, FIELD|HISTORY` with its options (`*NODE OUTPUT`,
//! `*ELEMENT OUTPUT`, `*ENERGY OUTPUT`, `*CONTACT OUTPUT`) and the CalculiX/Abaqus-Standard
//! printed and file requests (`*NODE PRINT`, `*EL PRINT`, `*NODE FILE`, `*EL FILE`,
//! `*CONTACT PRINT`, `*CONTACT FILE`). Variable names are the Abaqus names, verbatim.

use crate::deck::source::{Span, Spanned};

/// Where a request writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputDestination {
    /// `*OUTPUT, FIELD`: frames of the HDF5 output database.
    Field,
    /// `*OUTPUT, HISTORY`: history records of the HDF5 output database.
    History,
    /// `*NODE PRINT`, `*EL PRINT`, `*CONTACT PRINT`: the printed (`.dat`) tables.
    Print,
    /// `*NODE FILE`, `*EL FILE`, `*CONTACT FILE`: CalculiX result file (`.frd`); tread writes
    /// these as field output.
    File,
}

/// How often a request writes.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum OutputFrequency {
    /// Not given: every increment for `*OUTPUT` (Abaqus/Standard) and prints, the
    /// Abaqus/Explicit default of 20 intervals being the solver's choice.
    #[default]
    Default,
    /// `FREQUENCY=n`: every n increments (0: only... never, Abaqus: no output).
    EveryIncrements(i64),
    /// `NUMBER INTERVAL=n`: n evenly spaced times in the step.
    Intervals(i64),
    /// `TIME INTERVAL=Δt`.
    TimeInterval(f64),
}

/// What a group of variables is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputScope {
    Node,
    Element,
    Energy,
    Contact,
}

/// Which variables (`VARIABLE=` on `*OUTPUT` and the options).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum VariableSelection {
    /// The variables listed on the data lines (and, with none listed, the defaults).
    #[default]
    Listed,
    /// `VARIABLE=PRESELECT`: the default set of the procedure.
    Preselect,
    /// `VARIABLE=ALL`.
    All,
}

/// One option block (`*NODE OUTPUT`, ...) or a print/file request's variables.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputGroup {
    pub scope: OutputScope,
    /// `NSET=`/`ELSET=` index into the mesh's sets (None: the whole model).
    pub set: Option<usize>,
    /// `POSITION=` key (`INTEGRATION POINTS`, `NODES`, `CENTROIDAL`, `AVERAGED AT NODES`).
    pub position: Option<String>,
    pub selection: VariableSelection,
    /// Abaqus variable names, upper case, with the span of each.
    pub variables: Vec<Spanned<String>>,
    /// `TOTALS=YES|ONLY` (prints): also the sum / only the sum.
    pub totals: Option<String>,
    /// `GLOBAL=YES` (prints): results in the global system.
    pub global: bool,
    pub origin: Span,
}

/// How a step's `*OUTPUT` request changes the requests continued from earlier steps
/// (`OP=`; Abaqus Analysis User's Guide, "Output to the output database", requesting
/// output in multiple steps: requests apply to later steps until respecified).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum OutputOperation {
    /// `OP=ADD` (the default): added to the requests continued from earlier steps.
    #[default]
    Add,
    /// `OP=NEW`: every request of the same kind (field or history) from earlier steps is
    /// discontinued.
    New,
    /// `OP=REPLACE, NAME=`: replaces the continued request of that name.
    Replace,
}

/// One request.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputRequest {
    pub destination: OutputDestination,
    /// `OP=` of `*OUTPUT` (prints and file requests: `Add`, unused).
    pub operation: OutputOperation,
    /// `NAME=` of `*OUTPUT`, upper case.
    pub name: Option<String>,
    pub frequency: OutputFrequency,
    /// `TIME MARKS=YES`: write at the exact interval times.
    pub time_marks: bool,
    pub selection: VariableSelection,
    pub groups: Vec<OutputGroup>,
    /// The keyword line.
    pub origin: Span,
}

//! Results output: the [`OutputWriter`] trait the solver driver calls, the frame and history
//! records it passes, and the HDF5 output database (ODB) that implements it.
//!
//! One file per run. `/VTKHDF` holds the mesh and the nodal and element-average fields in
//! the VTKHDF `UnstructuredGrid` layout with `Steps`, so ParaView opens the file directly and
//! animates the frames; `/odb` holds what users and `post`/`calibrate`/`diagnose` read
//! ([`reader::Odb`]): the model with labels and sets, field output per step and frame,
//! history output, energies, solver statistics, the deck text and the provenance. The layout
//! is documented, group by group, in `docs/odb.md`.
//!
//! Every frame, and the history samples of every converged increment, are flushed to disk, so
//! a run that is killed or fails leaves a readable file holding every converged increment
//! written so far. [`memory::HistoryTable`] is the in-memory sink for trial runs.

pub mod dat;
pub mod hdf5;
pub mod memory;
pub mod reader;
pub mod vtk;

#[cfg(test)]
mod odb_tests;

pub use self::hdf5::OdbWriter;
pub use self::reader::{Odb, OdbError};

use crate::model::mesh::{ElemLabel, NodeLabel};
use std::path::PathBuf;

/// Metadata of an analysis step, given when it begins.
#[derive(Clone, Debug)]
pub struct StepMeta<'a> {
    /// The `NAME=` of `*STEP` (unique within the run; it names the HDF5 group).
    pub name: &'a str,
    /// The procedure keyword (`STATIC`, `DYNAMIC`, `DYNAMIC, EXPLICIT`, …).
    pub procedure: &'a str,
    /// The step's time period (second field of the procedure's data line).
    pub time_period: f64,
    /// Total time at the start of the step.
    pub start_total_time: f64,
    /// Free text (`*STEP` description line), may be empty.
    pub description: &'a str,
}

/// Nodal output variables (Abaqus names; each a 3-vector per node).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NodalVariable {
    /// Displacement.
    U,
    /// Velocity.
    V,
    /// Acceleration.
    A,
    /// Reaction force.
    RF,
    /// Concentrated (applied) force.
    CF,
    /// Contact stresses on slave nodes: (CPRESS, CSHEAR1, CSHEAR2) (`crate::contact`).
    CSTRESS,
}

impl NodalVariable {
    pub const ALL: [NodalVariable; 6] =
        [Self::U, Self::V, Self::A, Self::RF, Self::CF, Self::CSTRESS];

    /// The Abaqus name, used verbatim as the HDF5 dataset name.
    pub fn name(self) -> &'static str {
        match self {
            Self::U => "U",
            Self::V => "V",
            Self::A => "A",
            Self::RF => "RF",
            Self::CF => "CF",
            Self::CSTRESS => "CSTRESS",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.name() == name)
    }
}

/// Element output variables at integration points (Abaqus names).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ElementVariable {
    /// Cauchy stress, components `11, 22, 33, 12, 13, 23`.
    S,
    /// Logarithmic strain, components `11, 22, 33, 12, 13, 23`.
    LE,
    /// Elastic strain energy density.
    SENER,
    /// Creep (viscous) dissipated energy density.
    CENER,
    /// Rebar cord force, one value per rebar point of the element (`analysis::rebar`).
    RBFOR,
    /// Current rebar angle from the layer's local 1-direction, degrees, per rebar point.
    RBANG,
}

impl ElementVariable {
    pub const ALL: [ElementVariable; 6] = [
        Self::S,
        Self::LE,
        Self::SENER,
        Self::CENER,
        Self::RBFOR,
        Self::RBANG,
    ];

    /// The Abaqus name, used verbatim as the HDF5 dataset name.
    pub fn name(self) -> &'static str {
        match self {
            Self::S => "S",
            Self::LE => "LE",
            Self::SENER => "SENER",
            Self::CENER => "CENER",
            Self::RBFOR => "RBFOR",
            Self::RBANG => "RBANG",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|v| v.name() == name)
    }

    /// Component labels in storage order (Abaqus order for tensors; `""` for scalars).
    pub fn components(self) -> &'static [&'static str] {
        match self {
            Self::S | Self::LE => &vtk::ABAQUS_TENSOR_COMPONENTS,
            Self::SENER | Self::CENER | Self::RBFOR | Self::RBANG => &[""],
        }
    }

    pub fn component_count(self) -> usize {
        self.components().len()
    }
}

/// One nodal field of a frame: one 3-vector per node, in dense node order.
#[derive(Clone, Copy, Debug)]
pub struct NodalField<'a> {
    pub variable: NodalVariable,
    pub values: &'a [[f64; 3]],
}

/// One element field of a frame at integration points.
///
/// `values[(element * integration_points + point) * components + component]`, dense
/// element order. Elements with fewer integration points than `integration_points` (mixed
/// meshes) pad with NaN; element averages skip NaN.
#[derive(Clone, Copy, Debug)]
pub struct ElementField<'a> {
    pub variable: ElementVariable,
    pub integration_points: usize,
    pub values: &'a [f64],
}

/// Field output at one converged increment.
#[derive(Clone, Copy, Debug)]
pub struct Frame<'a> {
    /// Increment number within the step (0 for the state at the start of the step).
    pub increment: u32,
    pub step_time: f64,
    pub total_time: f64,
    pub nodal: &'a [NodalField<'a>],
    pub element: &'a [ElementField<'a>],
}

/// Where a history variable is taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HistoryRegion<'a> {
    /// Summed (forces) or representative over a node or element set, by its display name.
    Set(&'a str),
    /// One node, by label.
    Node(NodeLabel),
    /// One element, by label.
    Element(ElemLabel),
}

impl HistoryRegion<'_> {
    /// The part after `@` in the dataset name: the set name, `node:<label>` or
    /// `element:<label>` (Abaqus set names cannot contain `:`, so these never collide).
    pub fn key(&self) -> String {
        match self {
            HistoryRegion::Set(name) => (*name).to_string(),
            HistoryRegion::Node(label) => format!("node:{label}"),
            HistoryRegion::Element(label) => format!("element:{label}"),
        }
    }
}

/// Whole-model energies (Abaqus `ALL*` history variables), at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EnergyTotals {
    /// Kinetic energy.
    pub allke: f64,
    /// Recoverable (elastic) strain energy.
    pub allse: f64,
    /// Internal energy (`ALLSE + ALLCD + ALLAE + …`).
    pub allie: f64,
    /// Energy dissipated by creep/viscoelasticity.
    pub allcd: f64,
    /// Energy dissipated by viscous (numerical or material) damping.
    pub allvd: f64,
    /// Artificial strain energy (hourglass control).
    pub allae: f64,
    /// External work.
    pub allwk: f64,
    /// Energy balance.
    pub etotal: f64,
}

impl EnergyTotals {
    /// The Abaqus names, in storage order.
    pub const NAMES: [&'static str; 8] = [
        "ALLKE", "ALLSE", "ALLIE", "ALLCD", "ALLVD", "ALLAE", "ALLWK", "ETOTAL",
    ];

    /// Values in the order of [`Self::NAMES`].
    pub fn values(&self) -> [f64; 8] {
        [
            self.allke,
            self.allse,
            self.allie,
            self.allcd,
            self.allvd,
            self.allae,
            self.allwk,
            self.etotal,
        ]
    }

    pub fn from_values(v: [f64; 8]) -> Self {
        EnergyTotals {
            allke: v[0],
            allse: v[1],
            allie: v[2],
            allcd: v[3],
            allvd: v[4],
            allae: v[5],
            allwk: v[6],
            etotal: v[7],
        }
    }
}

/// One history-output sample.
#[derive(Clone, Copy, Debug)]
pub enum HistoryRecord<'a> {
    /// A variable (`RF3`, `U1`, `CVOL`, …) at a region, appended to
    /// `/odb/history/<variable>@<region>`.
    Value {
        variable: &'a str,
        region: HistoryRegion<'a>,
        total_time: f64,
        value: f64,
    },
    /// All energies at once, appended to `/odb/history/energy`.
    Energies {
        total_time: f64,
        energies: &'a EnergyTotals,
    },
}

/// Solver statistics of one step (the russell-style `Stats` the driver keeps).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepStatistics {
    /// Converged increments.
    pub increments: u32,
    /// Increments abandoned and retried with a smaller time increment.
    pub cutbacks: u32,
    /// Newton iterations, summed over all attempts.
    pub newton_iterations: u32,
    /// Wall-clock time spent in the step, in seconds.
    pub wall_time_seconds: f64,
}

/// A results sink the solver driver writes to; the HDF5 ODB ([`OdbWriter`]) is one
/// implementation, a CSV history writer could be another.
///
/// Calls follow `begin_step, (write_frame | write_history)*, end_step` per step, then
/// `finish`. A writer dropped without `finish` (failed run) keeps what was written.
pub trait OutputWriter {
    fn begin_step(&mut self, meta: &StepMeta<'_>) -> Result<(), OutputError>;
    /// Field output at a converged increment.
    fn write_frame(&mut self, frame: &Frame<'_>) -> Result<(), OutputError>;
    /// History output samples (may also be called between steps).
    fn write_history(&mut self, record: &HistoryRecord<'_>) -> Result<(), OutputError>;
    /// The end of a converged increment's records: make everything written so far durable
    /// (the ODB flushes the file once here rather than after every history sample).
    fn flush(&mut self) -> Result<(), OutputError>;
    fn end_step(&mut self, stats: &StepStatistics) -> Result<(), OutputError>;
    fn finish(self: Box<Self>) -> Result<(), OutputError>;
}

/// What failed while writing results, and where.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("HDF5 could not {action} `{object}` in {file}")]
    Hdf5 {
        action: &'static str,
        object: String,
        file: PathBuf,
        #[source]
        source: ::hdf5::Error,
    },
    #[error("field {field} of frame {frame} in step `{step}` has {got} values; expected {expected} ({layout})")]
    FieldShape {
        field: &'static str,
        step: String,
        frame: usize,
        expected: usize,
        got: usize,
        layout: String,
    },
    #[error("{call} needs an open step; call begin_step first")]
    NoOpenStep { call: &'static str },
    #[error("step `{new}` begun while step `{open}` is still open; call end_step first")]
    StepStillOpen { open: String, new: String },
    #[error("a step named `{name}` was already written to {file}")]
    DuplicateStep { name: String, file: PathBuf },
    #[error("`{name}` cannot name an HDF5 object: {reason}")]
    InvalidName { name: String, reason: &'static str },
    #[error(
        "element field {field} in step `{step}` has {got} integration points; the step's first frame had {expected}"
    )]
    IntegrationPointsChanged {
        field: &'static str,
        step: String,
        expected: usize,
        got: usize,
    },
}

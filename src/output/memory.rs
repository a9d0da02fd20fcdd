//! History output kept in memory: the [`OutputWriter`] that `tread calibrate` and
//! `tread diagnose` run a deck into when they only compare history series. It writes no file,
//! so a trial run costs the solver's work alone (an HDF5 ODB of a one-element loop costs
//! about as much as the solve: dataset appends and flushes per increment).
//!
//! Field frames are counted but not kept. Series are keyed like the ODB's history datasets
//! (`RF3@TOP`, `U3@node:7`, [`super::HistoryRegion::key`]); energies are a separate table,
//! as in the ODB's `/odb/history/energy`.

use super::{
    EnergyTotals, Frame, HistoryRecord, OutputError, OutputWriter, StepMeta, StepStatistics,
};
use std::collections::BTreeMap;

/// One history series: total time and value per sample.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Series {
    pub total_time: Vec<f64>,
    pub value: Vec<f64>,
}

/// Everything a run wrote as history output, in memory.
#[derive(Clone, Debug, Default)]
pub struct HistoryTable {
    pub series: BTreeMap<String, Series>,
    /// `(total time, energies)` per energy sample.
    pub energies: Vec<(f64, EnergyTotals)>,
    /// Field frames the run produced (not kept).
    pub frames: usize,
    /// Steps begun.
    pub steps: usize,
}

impl HistoryTable {
    /// The series names, like [`super::Odb::history_names`].
    pub fn names(&self) -> Vec<String> {
        self.series.keys().cloned().collect()
    }
}

impl OutputWriter for HistoryTable {
    fn begin_step(&mut self, _meta: &StepMeta<'_>) -> Result<(), OutputError> {
        self.steps += 1;
        Ok(())
    }

    fn write_frame(&mut self, _frame: &Frame<'_>) -> Result<(), OutputError> {
        self.frames += 1;
        Ok(())
    }

    fn write_history(&mut self, record: &HistoryRecord<'_>) -> Result<(), OutputError> {
        match *record {
            HistoryRecord::Value {
                variable,
                region,
                total_time,
                value,
            } => {
                let name = format!("{variable}@{}", region.key());
                let series = self.series.entry(name).or_default();
                series.total_time.push(total_time);
                series.value.push(value);
            }
            HistoryRecord::Energies {
                total_time,
                energies,
            } => self.energies.push((total_time, *energies)),
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<(), OutputError> {
        Ok(())
    }

    fn end_step(&mut self, _stats: &StepStatistics) -> Result<(), OutputError> {
        Ok(())
    }

    fn finish(self: Box<Self>) -> Result<(), OutputError> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::HistoryRegion;

    #[test]
    fn series_are_keyed_like_the_odb_datasets() {
        let mut table = HistoryTable::default();
        for (t, v) in [(0.0, 1.0), (0.5, 2.0)] {
            table
                .write_history(&HistoryRecord::Value {
                    variable: "RF3",
                    region: HistoryRegion::Set("TOP"),
                    total_time: t,
                    value: v,
                })
                .unwrap();
            table
                .write_history(&HistoryRecord::Value {
                    variable: "U3",
                    region: HistoryRegion::Node(7),
                    total_time: t,
                    value: -v,
                })
                .unwrap();
        }
        assert_eq!(table.names(), ["RF3@TOP", "U3@node:7"]);
        assert_eq!(table.series["RF3@TOP"].value, [1.0, 2.0]);
        assert_eq!(table.series["U3@node:7"].total_time, [0.0, 0.5]);
    }
}

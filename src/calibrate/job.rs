//! The job file (`--job calibrate.toml`): the same as the command line, for calibrations
//! with several cases that each need their own deck or overrides. Paths are relative to the
//! job file.
//!
//! ```toml
//! deck = "cube.inp"
//! fit = ["S", "A", "m"]
//! bounds = { S = [0.1, 20.0], A = [1e-8, 1e3], m = [1.0, 10.0] }
//! log = ["A"]                 # optional: A has > 2 decades of bounds, so log anyway
//! reference_stress = 1.0      # optional; with dependent = "A" A follows m
//! driver = "auto"             # auto | point | fe
//! set = { C10 = 0.5 }         # overrides for every case
//!
//! [[case]]
//! recording = "loop_0.1Hz.csv"
//! set = { freq = 0.1 }
//!
//! [[case]]
//! recording = "loop_10Hz.csv"
//! set = { freq = 10 }
//! weight = 2.0
//! columns = ["RF3@TOP"]       # optional
//! deck = "cube_10Hz.inp"      # optional: a deck of its own
//! ```

use super::params::ParameterSpec;
use super::simulate::Driver;
use super::{CaseSpec, DependentSpec, Job};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    deck: Option<String>,
    #[serde(default)]
    fit: Vec<String>,
    #[serde(default)]
    bounds: BTreeMap<String, [f64; 2]>,
    #[serde(default)]
    log: Vec<String>,
    dependent: Option<String>,
    reference_stress: Option<f64>,
    driver: Option<Driver>,
    increments: Option<usize>,
    units: Option<String>,
    #[serde(default)]
    set: BTreeMap<String, toml::Value>,
    out: Option<String>,
    #[serde(default)]
    case: Vec<Case>,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    recording: String,
    name: Option<String>,
    deck: Option<String>,
    #[serde(default)]
    set: BTreeMap<String, toml::Value>,
    weight: Option<f64>,
    columns: Option<Vec<String>>,
}

fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(f) => crate::deck::edit::format_value(*f),
        other => other.to_string(),
    }
}

/// Read a job file into a [`Job`] (paths resolved against the file's folder).
pub fn read(path: &Path) -> Result<Job, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let file: File = toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let at = |p: &str| -> PathBuf {
        let p = Path::new(p);
        if p.is_absolute() {
            p.to_path_buf()
        } else {
            base.join(p)
        }
    };
    let deck = at(&file
        .deck
        .ok_or_else(|| format!("{}: no `deck = \"...\"`", path.display()))?);
    let mut fit = Vec::new();
    for name in &file.fit {
        let mut spec = ParameterSpec::new(name)?;
        if let Some(b) = file.bounds.get(name) {
            spec.lower = Some(b[0]);
            spec.upper = Some(b[1]);
        }
        spec.log = file.log.iter().any(|l| l.eq_ignore_ascii_case(name));
        fit.push(spec);
    }
    for name in file.bounds.keys().chain(&file.log) {
        if !file.fit.iter().any(|f| f.eq_ignore_ascii_case(name)) {
            return Err(format!(
                "{}: {name} has bounds or log but is not in fit",
                path.display()
            ));
        }
    }
    let dependent = match &file.dependent {
        Some(d) => {
            let (name, exponent) = match d.split_once(':') {
                Some((a, m)) if !a.contains('.') => (a.to_string(), Some(m.to_string())),
                _ => (d.clone(), None),
            };
            Some(DependentSpec {
                parameter: ParameterSpec::new(&name)?,
                exponent,
                origin: None,
            })
        }
        None => None,
    };
    let cases = file
        .case
        .iter()
        .map(|c| {
            let recording = at(&c.recording).display().to_string();
            let mut spec = CaseSpec::new(&recording);
            if let Some(n) = &c.name {
                spec.name = n.clone();
            } else {
                spec.name = c.recording.clone();
            }
            spec.deck = c.deck.as_deref().map(at);
            spec.set = c
                .set
                .iter()
                .map(|(k, v)| (k.clone(), value_text(v)))
                .collect();
            spec.weight = c.weight.unwrap_or(1.0);
            spec.columns = c.columns.clone();
            spec
        })
        .collect();
    Ok(Job {
        deck,
        set: file
            .set
            .iter()
            .map(|(k, v)| (k.clone(), value_text(v)))
            .collect(),
        cases,
        fit,
        dependent,
        reference_stress: file.reference_stress,
        driver: file.driver.unwrap_or_default(),
        increments: file.increments,
        units: file.units,
        options: Default::default(),
        out: file.out.as_deref().map(at),
        plots: true,
        arguments: None,
    })
}

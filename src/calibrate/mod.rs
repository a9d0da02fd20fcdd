//! `tread calibrate`: fit deck values (`*PARAMETER`s or material constants) to recordings by
//! least squares, then write the calibrated deck by lossless edit. The user's page is
//! `docs/calibration.md`; `tread diagnose` calls [`calibrate`] to fit the model as given.
//!
//! ```text
//! Job (deck, cases = recording + overrides + weight, --fit, bounds, dependent A)
//!   │  prepare: read the deck(s), locate each parameter   params.rs
//!   │           choose point or FE per case               homogeneous.rs
//!   │           read recordings, pick the columns         post::recording
//!   ▼
//! fit::Problem + simulate::DeckSimulator
//!   │  fit::fit: Levenberg-Marquardt (solve::least_squares), Jacobian columns in parallel
//!   ▼
//! FitResult (values, standard errors, correlation, NRMSE per recording)
//!   │  report.rs: calibrated deck (deck::edit), overlay plots, JSON / text
//! ```

pub mod cli;
pub mod fit;
pub mod homogeneous;
pub mod job;
pub mod params;
pub mod report;
pub mod simulate;

use crate::deck::source::{FileId, SourceMap, Span};
use crate::deck::{Deck, ReadOptions};
use crate::diag::Diagnostic;
use crate::post::recording::Recording;
use fit::{FitOptions, FitResult, Problem, Target, TargetColumn};
use params::{Dependent, FreeParameter, ParameterSpec};
use simulate::{CaseRun, DeckSimulator, Driver};
use std::path::{Path, PathBuf};

/// Spans into the command line (or job file) use this file id until [`calibrate`] adds the
/// text to the deck's source map.
pub const ARGUMENTS: FileId = FileId(u32::MAX);

/// One recording to match, with its own deck or overrides.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseSpec {
    /// `FILE.csv` or `FILE.h5:/dataset`.
    pub recording: String,
    /// The name in reports (default: the recording's file name).
    pub name: String,
    /// A deck of its own (default: the job's deck).
    pub deck: Option<PathBuf>,
    /// `NAME=VALUE` overrides for this case (after the job's).
    pub set: Vec<(String, String)>,
    pub weight: f64,
    /// The columns compared (default: every column named like a series of the model
    /// except displacements `U…` when a force or other column is also matched).
    pub columns: Option<Vec<String>>,
    pub origin: Option<Span>,
}

impl CaseSpec {
    pub fn new(recording: &str) -> Self {
        let name = Path::new(recording.split(".h5:").next().unwrap_or(recording))
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_else(|| recording.to_string());
        let name = if recording.contains(".h5:") {
            recording.to_string()
        } else {
            name
        };
        CaseSpec {
            recording: recording.to_string(),
            name,
            deck: None,
            set: Vec::new(),
            weight: 1.0,
            columns: None,
            origin: None,
        }
    }
}

/// `--dependent A [--reference-stress σ]`: A follows m (see [`params::Dependent`]).
#[derive(Clone, Debug, PartialEq)]
pub struct DependentSpec {
    pub parameter: ParameterSpec,
    /// The exponent (default: the third constant of the `*HYSTERESIS` whose second constant
    /// is A).
    pub exponent: Option<String>,
    pub origin: Option<Span>,
}

/// A calibration job: everything `tread calibrate` was asked.
#[derive(Clone, Debug, PartialEq)]
pub struct Job {
    pub deck: PathBuf,
    /// Overrides for every case.
    pub set: Vec<(String, String)>,
    pub cases: Vec<CaseSpec>,
    pub fit: Vec<ParameterSpec>,
    pub dependent: Option<DependentSpec>,
    /// σ_ref: for the dependent parameter, and to report the creep rate A σ_ref^m.
    pub reference_stress: Option<f64>,
    pub driver: Driver,
    pub increments: Option<usize>,
    /// `--units LENGTH,FORCE,TIME`: the deck's unit system; recording columns with a unit
    /// in brackets are converted into it (`post::units`).
    pub units: Option<String>,
    pub options: FitOptions,
    /// Folder of the calibrated deck and plots (default: beside the deck).
    pub out: Option<PathBuf>,
    pub plots: bool,
    /// The command line (or job file) text the [`ARGUMENTS`] spans point into.
    pub arguments: Option<(String, String)>,
}

/// One case as run.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct CaseInfo {
    pub name: String,
    pub recording: String,
    pub deck: String,
    pub driver: &'static str,
    /// Why the point driver was or was not used.
    pub model: String,
    pub columns: Vec<String>,
    /// The x of the overlay plot (a displacement column, or time).
    pub x: Option<String>,
}

/// A finished calibration.
#[derive(Clone, Debug)]
pub struct Calibration {
    pub result: FitResult,
    pub cases: Vec<CaseInfo>,
    /// The calibrated main deck, and every file written.
    pub deck: PathBuf,
    pub written: Vec<PathBuf>,
    pub plots: Vec<PathBuf>,
    /// (σ_ref, A σ_ref^m at the start, at the solution) when A and m are known.
    pub reference_rate: Option<(f64, f64, f64)>,
    pub seconds: f64,
    pub recordings: Vec<Recording>,
}

/// Why a calibration could not run: diagnostics and the text they point into.
#[derive(Debug)]
pub struct Failure {
    pub diagnostics: Vec<Diagnostic>,
    pub sources: SourceMap,
    /// Diagnostics already rendered (recordings bring their own sources).
    pub rendered: String,
}

impl Failure {
    pub fn render(&self, color: bool) -> String {
        let list: Vec<&Diagnostic> = self.diagnostics.iter().collect();
        let mut s = self.rendered.clone();
        s.push_str(&crate::diag::render(&list, &self.sources, color));
        s
    }

    fn one(d: Diagnostic, sources: &SourceMap) -> Box<Failure> {
        Box::new(Failure {
            diagnostics: vec![d],
            sources: sources.clone(),
            rendered: String::new(),
        })
    }
}

fn remap(span: Option<Span>, id: FileId) -> Option<Span> {
    span.map(|s| {
        if s.file == ARGUMENTS {
            Span { file: id, ..s }
        } else {
            s
        }
    })
}

fn arg_error(code: &'static str, message: String, at: Option<Span>, label: &str) -> Diagnostic {
    let d = Diagnostic::error(code, message);
    match at {
        Some(s) => d.with_label(s, label.to_string()),
        None => d,
    }
}

/// The prologue of `tread calibrate` and `tread diagnose`: the main deck read with the
/// `*PARAMETER` overrides `set`, and the command line (`arguments`: name and text) added
/// as one more source, so that diagnostics can point into it through the returned id.
/// A deck with errors is a failure with those errors.
pub(crate) fn load_deck(
    path: &std::path::Path,
    set: &[(String, String)],
    arguments: Option<&(String, String)>,
) -> Result<(Deck, crate::model::Model, FileId), Box<Failure>> {
    let (mut deck, model, diags) = crate::load(
        path,
        &ReadOptions {
            overrides: set.to_vec(),
        },
    );
    let args_id = match arguments {
        Some((name, text)) => deck
            .sources
            .add(PathBuf::from(name), text.as_str().into(), None),
        None => FileId(u32::MAX - 1),
    };
    if diags.has_errors() {
        return Err(Box::new(Failure {
            diagnostics: diags
                .sorted()
                .into_iter()
                .filter(|d| d.is_error())
                .cloned()
                .collect(),
            sources: deck.sources.clone(),
            rendered: String::new(),
        }));
    }
    Ok((deck, model, args_id))
}

/// Run a calibration job. `progress(evaluations, best Φ)` is called after each model
/// evaluation.
pub fn calibrate(
    job: &Job,
    progress: Option<&(dyn Fn(usize, f64) + Sync)>,
) -> Result<Calibration, Box<Failure>> {
    let clock = std::time::Instant::now();
    let (mut deck, model, args_id) = load_deck(&job.deck, &job.set, job.arguments.as_ref())?;
    let sources = deck.sources.clone();
    let units = match job
        .units
        .as_deref()
        .map(crate::post::units::UnitSystem::parse)
    {
        None => None,
        Some(Ok(u)) => Some(u),
        Some(Err(message)) => {
            return Err(Failure::one(
                Diagnostic::error("tread::calibrate::bad_units", message)
                    .with_help("give --units LENGTH,FORCE,TIME in the deck's units, e.g. mm,N,s"),
                &sources,
            ))
        }
    };
    let fit_specs: Vec<ParameterSpec> = job
        .fit
        .iter()
        .map(|s| ParameterSpec {
            origin: remap(s.origin, args_id),
            bounds_origin: remap(s.bounds_origin, args_id),
            ..s.clone()
        })
        .collect();
    if fit_specs.is_empty() && job.dependent.is_none() {
        return Err(Failure::one(
            Diagnostic::error("tread::calibrate::nothing_to_fit", "no parameter to fit").with_help(
                "name them: --fit S,A,m (deck *PARAMETERs) or --fit RUBBER.HYSTERESIS.1",
            ),
            &sources,
        ));
    }
    // Duplicates.
    for (i, s) in fit_specs.iter().enumerate() {
        if fit_specs[..i]
            .iter()
            .any(|t| t.name.eq_ignore_ascii_case(&s.name))
        {
            return Err(Failure::one(
                arg_error(
                    "tread::calibrate::duplicate_parameter",
                    format!("{} is named twice", s.name),
                    s.origin,
                    "again here",
                ),
                &sources,
            ));
        }
    }
    // Locate in the main deck.
    let mut diagnostics = Vec::new();
    let mut located = Vec::new();
    for s in &fit_specs {
        match params::locate(s, &deck, &model).and_then(|l| params::check_bounds(s, &l).map(|_| l))
        {
            Ok(l) => located.push(l),
            Err(d) => diagnostics.push(d),
        }
    }
    // The dependent parameter.
    let mut dependent_spec = None;
    if let Some(dep) = &job.dependent {
        let mut spec = dep.parameter.clone();
        spec.origin = remap(spec.origin, args_id);
        let origin = remap(dep.origin, args_id);
        let Some(sigma) = job.reference_stress.filter(|s| *s > 0.0 && s.is_finite()) else {
            return Err(Failure::one(
                arg_error(
                    "tread::calibrate::no_reference_stress",
                    format!("the dependent parameter {} needs a positive reference stress", spec.name),
                    origin,
                    "dependent parameter",
                )
                .with_help("give --reference-stress SIGMA (the effective stress of network B at which the creep rate is held, in the deck's stress unit)"),
                &sources,
            ));
        };
        if fit_specs
            .iter()
            .any(|s| s.name.eq_ignore_ascii_case(&spec.name))
        {
            return Err(Failure::one(
                arg_error(
                    "tread::calibrate::dependent_fitted",
                    format!("{} is both fitted and dependent", spec.name),
                    origin,
                    "dependent here",
                )
                .with_help(format!(
                    "remove {} from --fit: it follows the exponent",
                    spec.name
                )),
                &sources,
            ));
        }
        let exponent = match &dep.exponent {
            Some(e) => Some(e.clone()),
            None => exponent_of(&spec, &deck),
        };
        let Some(exponent) = exponent else {
            return Err(Failure::one(
                arg_error(
                    "tread::calibrate::no_exponent",
                    format!(
                        "cannot tell which parameter is the exponent m of {}",
                        spec.name
                    ),
                    origin,
                    "dependent parameter",
                )
                .with_help(format!("name it: --dependent {}:m", spec.name)),
                &sources,
            ));
        };
        let Some(k) = fit_specs
            .iter()
            .position(|s| s.name.eq_ignore_ascii_case(&exponent))
        else {
            return Err(Failure::one(
                arg_error(
                    "tread::calibrate::exponent_not_fitted",
                    format!(
                        "{} follows the exponent {exponent}, which is not fitted",
                        spec.name
                    ),
                    origin,
                    "dependent parameter",
                )
                .with_help(format!("add {exponent} to --fit")),
                &sources,
            ));
        };
        match params::locate(&spec, &deck, &model) {
            Ok(l) => dependent_spec = Some((spec, l, k, sigma)),
            Err(d) => diagnostics.push(d),
        }
    }
    if !diagnostics.is_empty() {
        return Err(Box::new(Failure {
            diagnostics,
            sources,
            rendered: String::new(),
        }));
    }
    let parameters: Vec<FreeParameter> = fit_specs
        .iter()
        .zip(&located)
        .map(|(s, l)| FreeParameter {
            name: s.name.clone(),
            start: l.value,
            lower: s.lower,
            upper: s.upper,
            log: s.is_log(),
        })
        .collect();
    let dependent = dependent_spec
        .as_ref()
        .map(|(spec, l, k, sigma)| Dependent {
            name: spec.name.clone(),
            exponent: *k,
            reference_stress: *sigma,
            rate: l.value * sigma.powf(located[*k].value),
        });
    let mut all_specs = fit_specs.clone();
    if let Some((spec, _, _, _)) = &dependent_spec {
        all_specs.push(spec.clone());
    }
    // Cases.
    if job.cases.is_empty() {
        return Err(Failure::one(
            Diagnostic::error("tread::calibrate::no_recording", "no recording to fit").with_help(
                "give --recording R.csv (repeatable), or a job file with [[case]] tables",
            ),
            &sources,
        ));
    }
    // A scratch folder of this calibration's own: its FE runs number their subfolders from 0,
    // so two calibrations in one process (tests, diagnose's candidates) sharing a folder named
    // after the process read and removed each other's runs.
    let scratch = match tempfile::Builder::new()
        .prefix("tread-calibrate-")
        .tempdir()
    {
        Ok(dir) => dir,
        Err(e) => {
            return Err(Failure::one(
                Diagnostic::error(
                    "tread::calibrate::scratch",
                    format!(
                        "cannot create a scratch folder for the FE runs in {}: {e}",
                        std::env::temp_dir().display()
                    ),
                )
                .with_help("set TMPDIR to a writable folder"),
                &sources,
            ))
        }
    };
    let work = scratch.path().to_path_buf();
    let mut runs = Vec::new();
    let mut infos = Vec::new();
    let mut targets = Vec::new();
    let mut recordings = Vec::new();
    let mut rendered = String::new();
    let start_values: Vec<f64> = {
        let mut v: Vec<f64> = located.iter().map(|l| l.value).collect();
        if let Some(d) = &dependent {
            v.push(d.value(v[d.exponent]));
        }
        v
    };
    for case in &job.cases {
        let origin = remap(case.origin, args_id);
        let recording = match crate::post::recording::read(&case.recording) {
            Ok(mut r) => {
                if let Some(u) = &units {
                    r.to_unit_system(u);
                }
                r
            }
            Err(e) => {
                rendered.push_str(&e.render(false));
                continue;
            }
        };
        let deck_path = case.deck.clone().unwrap_or_else(|| job.deck.clone());
        let mut overrides = job.set.clone();
        for (k, v) in &case.set {
            overrides.retain(|(n, _)| !n.eq_ignore_ascii_case(k));
            overrides.push((k.clone(), v.clone()));
        }
        // Slots in this case's deck.
        let (case_deck, case_model, case_diags) = crate::load(
            &deck_path,
            &ReadOptions {
                overrides: overrides.clone(),
            },
        );
        if case_diags.has_errors() {
            let list: Vec<&Diagnostic> = case_diags
                .sorted()
                .into_iter()
                .filter(|d| d.is_error())
                .collect();
            rendered.push_str(&crate::diag::render(&list, &case_deck.sources, false));
            continue;
        }
        let mut slots = Vec::new();
        for s in &all_specs {
            match params::locate(s, &case_deck, &case_model) {
                Ok(l) => slots.push(simulate::slot_of(&s.address, l.span)),
                Err(d) => {
                    rendered.push_str(&crate::diag::render(&[&d], &case_deck.sources, false));
                }
            }
        }
        if slots.len() != all_specs.len() {
            continue;
        }
        // The driver.
        let recognised = homogeneous::HomogeneousTest::recognise(&case_model, job.increments);
        let (driver, model_text) = match (job.driver, &recognised) {
            (Driver::Fe, Ok(t)) => (
                Driver::Fe,
                format!(
                    "finite elements (asked; the deck is a homogeneous test, {})",
                    t.description
                ),
            ),
            (Driver::Fe, Err(e)) | (Driver::Auto, Err(e)) => {
                (Driver::Fe, format!("finite elements ({e})"))
            }
            (_, Ok(t)) => (Driver::Point, format!("material point ({})", t.description)),
            (Driver::Point, Err(e)) => {
                diagnostics.push(
                    arg_error(
                        "tread::calibrate::not_homogeneous",
                        format!("{}: the point driver needs a homogeneous one-element test, but {e}", deck_path.display()),
                        origin,
                        "this case",
                    )
                    .with_help("use --driver fe (or auto), or make the deck one C3D8H box with symmetry planes (uniaxial) or a held bottom face (simple shear); see docs/calibration.md"),
                );
                continue;
            }
        };
        let mut run = CaseRun {
            deck: deck_path.clone(),
            overrides,
            driver,
            slots,
            increments: job.increments,
            wanted: Vec::new(),
        };
        let probe = DeckSimulator::new(vec![run.clone()], work.clone());
        let available = match probe.available(0, &start_values) {
            Ok(a) => a,
            Err(e) => {
                diagnostics.push(
                    arg_error(
                        "tread::calibrate::start_fails",
                        format!(
                            "{}: the model cannot be evaluated at the start values: {e}",
                            case.name
                        ),
                        origin,
                        "this case",
                    )
                    .with_help("check the start values in the deck (and --set) and the bounds"),
                );
                continue;
            }
        };
        let has = |n: &str| available.iter().any(|a| a.eq_ignore_ascii_case(n));
        let columns: Vec<String> = match &case.columns {
            Some(c) => {
                for name in c {
                    if recording.column(name).is_none() || !has(name) {
                        diagnostics.push(
                            arg_error(
                                "tread::calibrate::unknown_column",
                                format!(
                                    "{}: column {name} is {}",
                                    case.name,
                                    if recording.column(name).is_none() {
                                        "not in the recording"
                                    } else {
                                        "not a history output of the run"
                                    }
                                ),
                                origin,
                                "this case",
                            )
                            .with_help(format!(
                                "the recording's columns: {}; the run's series: {}",
                                recording
                                    .columns
                                    .iter()
                                    .map(|c| c.name.as_str())
                                    .collect::<Vec<_>>()
                                    .join(", "),
                                shortlist(&available)
                            )),
                        );
                    }
                }
                c.clone()
            }
            None => {
                let matched: Vec<String> = recording
                    .columns
                    .iter()
                    .filter(|c| has(&c.name))
                    .map(|c| c.name.clone())
                    .collect();
                let other: Vec<String> = matched
                    .iter()
                    .filter(|c| !is_displacement(c))
                    .cloned()
                    .collect();
                if other.is_empty() {
                    matched
                } else {
                    other
                }
            }
        };
        if columns.is_empty() {
            let d = Diagnostic::error(
                "tread::calibrate::no_matching_column",
                format!(
                    "{}: no column of the recording is a history output of the run",
                    case.name
                ),
            )
            .with_help(format!(
                "name the columns like the run's history output ({}); the recording has: {}",
                shortlist(&available),
                recording
                    .columns
                    .iter()
                    .map(|c| c.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            ));
            let header = recording.columns.first().and_then(|c| c.header);
            match (header, &recording.source) {
                (Some(h), Some(src)) => {
                    rendered.push_str(&crate::diag::render(
                        &[&d.with_label(h, "the columns start here")],
                        &src.source_map(),
                        false,
                    ));
                }
                _ => diagnostics.push(match origin {
                    Some(s) => d.with_label(s, "this recording"),
                    None => d,
                }),
            }
            continue;
        }
        let x = recording
            .columns
            .iter()
            .map(|c| c.name.clone())
            .find(|c| is_displacement(c) && has(c) && !columns.contains(c));
        run.wanted = columns.clone();
        run.wanted.extend(x.clone());
        targets.push(Target {
            name: case.name.clone(),
            weight: case.weight,
            time: recording.time.clone(),
            columns: columns
                .iter()
                .filter_map(|c| recording.column(c))
                .map(|c| TargetColumn {
                    name: c.name.clone(),
                    values: c.values.clone(),
                })
                .collect(),
        });
        infos.push(CaseInfo {
            name: case.name.clone(),
            recording: case.recording.clone(),
            deck: deck_path.display().to_string(),
            driver: driver.name(),
            model: model_text,
            columns,
            x,
        });
        runs.push(run);
        recordings.push(recording);
    }
    if !diagnostics.is_empty() || !rendered.is_empty() {
        return Err(Box::new(Failure {
            diagnostics,
            sources,
            rendered,
        }));
    }
    let problem = Problem {
        parameters,
        dependent,
        targets,
    };
    let simulator = DeckSimulator::new(runs, work.clone());
    let result = fit::fit(&problem, &simulator, &job.options, progress);
    drop(scratch);
    let result = result.map_err(|e| {
        let d = match &e {
            fit::FitError::Start { case, reason } => Diagnostic::error(
                "tread::calibrate::start_fails",
                format!(
                    "{}: the model cannot be evaluated at the start values: {reason}",
                    infos.get(*case).map_or("", |i| i.name.as_str())
                ),
            )
            .with_help("check the start values and bounds"),
            fit::FitError::Optimiser(m) => Diagnostic::error("tread::calibrate::failed", m.clone())
                .with_help(
                    "a parameter may have left its physical range: give --bounds NAME=LO:HI",
                ),
            other => Diagnostic::error("tread::calibrate::failed", other.to_string()),
        };
        Failure::one(d, &sources)
    })?;
    // Physical check of the solution: the model must still read without errors.
    let reference_rate = reference_rate(job, &all_specs, &deck, &result);
    let (written, main) = report::write_decks(
        &job.deck,
        &deck,
        &all_specs,
        &located_all(&located, &dependent_spec),
        &result.values,
        job.out.as_deref(),
    )
    .map_err(|e| {
        Failure::one(
            Diagnostic::error("tread::calibrate::write", e)
                .with_help("check that the output folder exists and is writable"),
            &sources,
        )
    })?;
    let mut plots = Vec::new();
    if job.plots {
        for (k, info) in infos.iter().enumerate() {
            let dir = main.parent().map(Path::to_path_buf).unwrap_or_default();
            match report::plot_case(
                info,
                &recordings[k],
                &result,
                k,
                &dir,
                &crate::job_name(&job.deck),
            ) {
                Ok(p) => plots.push(p),
                Err(e) => eprintln!("tread calibrate: no plot for {}: {e}", info.name),
            }
        }
    }
    deck.sources = sources;
    Ok(Calibration {
        result,
        cases: infos,
        deck: main,
        written,
        plots,
        reference_rate,
        seconds: clock.elapsed().as_secs_f64(),
        recordings,
    })
}

fn located_all(
    located: &[params::Located],
    dependent: &Option<(ParameterSpec, params::Located, usize, f64)>,
) -> Vec<params::Located> {
    let mut v = located.to_vec();
    if let Some((_, l, _, _)) = dependent {
        v.push(l.clone());
    }
    v
}

fn is_displacement(name: &str) -> bool {
    let base = name.split('@').next().unwrap_or(name);
    base.len() == 2 && base.starts_with(['U', 'u']) && base[1..].chars().all(|c| c.is_ascii_digit())
}

fn shortlist(names: &[String]) -> String {
    let mut v: Vec<&str> = names
        .iter()
        .map(String::as_str)
        .filter(|n| !n.contains("@node:"))
        .collect();
    if v.is_empty() {
        v = names.iter().map(String::as_str).collect();
    }
    if v.len() > 12 {
        format!("{}, ...", v[..12].join(", "))
    } else {
        v.join(", ")
    }
}

/// The exponent m of a creep parameter A: for a constant `MAT.HYSTERESIS.2`/`.A`, the
/// constant `MAT.HYSTERESIS.3`; for a `*PARAMETER`, the parameter written in the third field
/// of a `*HYSTERESIS` line whose second field is `<A>`.
fn exponent_of(spec: &ParameterSpec, deck: &Deck) -> Option<String> {
    match &spec.address {
        params::Address::Constant {
            material,
            behaviour,
            which,
        } => {
            let is_a = match which {
                params::ConstantRef::Position(k) => *k == 2,
                params::ConstantRef::Name(n) => n.eq_ignore_ascii_case("A"),
            };
            (is_a && crate::deck::normalize::name_key(behaviour) == "HYSTERESIS")
                .then(|| format!("{material}.{behaviour}.3"))
        }
        params::Address::Parameter(name) => {
            for b in deck.blocks_named("HYSTERESIS") {
                let line = b.data.first()?;
                let raw = deck.sources.text(line.span);
                let fields: Vec<&str> = raw.split(',').map(str::trim).collect();
                let unwrap = |f: &str| {
                    f.strip_prefix('<')
                        .and_then(|f| f.strip_suffix('>'))
                        .map(str::trim)
                        .map(str::to_string)
                };
                if fields.len() >= 3
                    && unwrap(fields[1]).is_some_and(|a| a.eq_ignore_ascii_case(name))
                {
                    return unwrap(fields[2]);
                }
            }
            None
        }
    }
}

/// A σ_ref^m at the start and at the solution, when the job gives σ_ref and both A and m
/// are known (fitted, dependent, or the hysteresis's exponent).
fn reference_rate(
    job: &Job,
    specs: &[ParameterSpec],
    deck: &Deck,
    result: &FitResult,
) -> Option<(f64, f64, f64)> {
    let sigma = job.reference_stress?;
    let (ai, mi) = match &job.dependent {
        Some(d) => {
            let a = specs
                .iter()
                .position(|s| s.name.eq_ignore_ascii_case(&d.parameter.name))?;
            let m = result
                .names
                .iter()
                .position(|n| {
                    d.exponent
                        .as_ref()
                        .is_some_and(|e| e.eq_ignore_ascii_case(n))
                })
                .or_else(|| {
                    exponent_of(&d.parameter, deck)
                        .and_then(|e| result.names.iter().position(|n| n.eq_ignore_ascii_case(&e)))
                })?;
            (a, m)
        }
        None => {
            let (a, m) = specs.iter().enumerate().find_map(|(i, s)| {
                let e = exponent_of(s, deck)?;
                let m = specs.iter().position(|t| t.name.eq_ignore_ascii_case(&e))?;
                Some((i, m))
            })?;
            (a, m)
        }
    };
    Some((
        sigma,
        result.start[ai] * sigma.powf(result.start[mi]),
        result.values[ai] * sigma.powf(result.values[mi]),
    ))
}

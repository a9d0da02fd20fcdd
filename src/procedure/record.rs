//! What the driver records at converged increments: field frames and history in the ODB
//! (following the step's `*OUTPUT` requests), the status file `JOB.sta` (one line per
//! increment attempt, like Abaqus's), and CalculiX-style printed output `JOB.dat`
//! (`*NODE PRINT`, `*EL PRINT`).
//!
//! Requests carry over to later steps until a step gives its own (Abaqus: output requests
//! propagate). Without any field request a step writes Abaqus's preselected variables
//! (U, RF, CF, S, LE, SENER) at every increment; without any history request, the energies.

use super::static_::SolutionState;
use super::RunOptions;
use super::RunSummary;
use crate::analysis::system::System;
use crate::diag::Diagnostic;
use crate::model::mesh::NodeIx;
use crate::model::output::{
    OutputDestination, OutputFrequency, OutputOperation, OutputRequest, OutputScope,
    VariableSelection,
};
use crate::output::dat::{e13_6, DatElement, DatElementScalar, DatNodal, DatWriter, Totals};
use crate::output::{
    ElementField, ElementVariable, EnergyTotals, Frame, HistoryRecord, HistoryRegion, NodalField,
    NodalVariable, OutputWriter,
};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::PathBuf;

/// One history series.
#[derive(Clone, Debug)]
struct HistorySeries {
    /// `RF3`, `U1`, …
    variable: String,
    kind: NodalVariable,
    component: usize,
    nodes: Vec<NodeIx>,
    /// Region key: the set name (forces summed, or a one-node set) or the node.
    region: Region,
}

/// A fluid-cavity history series: PCAV (pressure) or CVOL (volume) of one cavity.
#[derive(Clone, Debug)]
struct CavitySeries {
    variable: &'static str,
    cavity: usize,
    region: Region,
}

/// A rigid-body history series (`analysis::rigid_body`): UR, VR or RM component of the
/// body of a reference node, or of an analytical surface's reference node (`crate::contact`).
#[derive(Clone, Debug)]
struct RigidSeries {
    variable: String,
    body: RotatingNode,
    component: usize,
    region: Region,
}

/// Whose rotations a [`RigidSeries`] reports.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum RotatingNode {
    /// Index into `system.rigid.results`.
    Body(usize),
    /// The reference node of analytical rigid surfaces: its prescribed rotation vector
    /// (UR), and the moment of the contact forces about it (RM).
    Surface(u32),
}

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum Region {
    Set(String),
    Node(u32),
}

/// A printed block request.
#[derive(Clone, Debug)]
enum PrintRequest {
    Nodal {
        kind: DatNodal,
        set_name: String,
        nodes: Vec<NodeIx>,
        totals: Totals,
    },
    Element {
        kind: DatElement,
        set_name: String,
        elements: Vec<u32>,
    },
    /// RBFOR / RBANG per rebar point.
    Rebar {
        kind: DatElementScalar,
        set_name: String,
        elements: Vec<u32>,
    },
}

/// When a request writes: every n increments, or at evenly spaced step times (`NUMBER
/// INTERVAL=`, `TIME INTERVAL=`: the first increment that reaches each mark, Abaqus's
/// `TIME MARKS=NO`). Increment 0 and the last increment of a step are always written.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Schedule {
    Increments(i64),
    Times { interval: f64, next: f64 },
}

impl Default for Schedule {
    fn default() -> Self {
        Schedule::Increments(1)
    }
}

impl Schedule {
    /// The schedule of a request's frequency in a step of `period`; `Default` is every
    /// increment, or `default_intervals` evenly spaced times when given (Abaqus/Explicit).
    fn of(frequency: OutputFrequency, period: f64, default_intervals: Option<i64>) -> Schedule {
        let times = |interval: f64| {
            if interval > 0.0 && interval.is_finite() {
                Schedule::Times {
                    interval,
                    next: interval,
                }
            } else {
                Schedule::Increments(1)
            }
        };
        match frequency {
            OutputFrequency::EveryIncrements(n) => Schedule::Increments(n),
            OutputFrequency::Intervals(n) if n > 0 => times(period / n as f64),
            OutputFrequency::Intervals(_) => Schedule::Increments(1),
            OutputFrequency::TimeInterval(dt) => times(dt),
            OutputFrequency::Default => match default_intervals {
                Some(n) => times(period / n as f64),
                None => Schedule::Increments(1),
            },
        }
    }

    fn due(&self, increment: u32, step_time: f64, last: bool) -> bool {
        increment == 0
            || last
            || match *self {
                Schedule::Increments(n) => n > 0 && i64::from(increment) % n == 0,
                Schedule::Times { interval, next } => step_time >= next - 1e-9 * interval,
            }
    }

    /// Move the next mark past `step_time` after a write.
    fn advance(&mut self, step_time: f64) {
        if let Schedule::Times { interval, next } = self {
            while *next <= step_time + 1e-9 * *interval {
                *next += *interval;
            }
        }
    }
}

/// The schedules of every active request of one kind: an increment is written when any of
/// them is due (every request writes its variables at its own frequency in Abaqus; the
/// frames here hold the union of the variables at the union of the times).
#[derive(Clone, Debug, PartialEq)]
struct Schedules(Vec<Schedule>);

impl Default for Schedules {
    fn default() -> Self {
        Schedules(vec![Schedule::default()])
    }
}

impl Schedules {
    /// The requests' schedules; with no request, the default frequency's.
    fn of(
        frequencies: impl Iterator<Item = OutputFrequency>,
        period: f64,
        default_intervals: Option<i64>,
    ) -> Schedules {
        let mut all: Vec<Schedule> = Vec::new();
        for f in frequencies {
            let s = Schedule::of(f, period, default_intervals);
            if !all.contains(&s) {
                all.push(s);
            }
        }
        if all.is_empty() {
            all.push(Schedule::of(
                OutputFrequency::Default,
                period,
                default_intervals,
            ));
        }
        Schedules(all)
    }

    fn due(&self, increment: u32, step_time: f64, last: bool) -> bool {
        self.0.iter().any(|s| s.due(increment, step_time, last))
    }

    fn advance(&mut self, step_time: f64) {
        for s in &mut self.0 {
            s.advance(step_time);
        }
    }
}

/// The `*OUTPUT` requests of one kind (field or history) in force in step `step`: requests
/// apply to the step that defines them and to every later step until respecified; `OP=ADD`
/// (default) adds to the continued ones, `OP=NEW` discontinues them all, `OP=REPLACE`
/// replaces the continued request of the same `NAME=` (Abaqus Analysis User's Guide,
/// "Output to the output database", requesting output in multiple steps).
fn active_requests(
    steps: &[crate::model::step::Step],
    step: usize,
    destination: OutputDestination,
) -> Vec<&OutputRequest> {
    let mut active: Vec<&OutputRequest> = Vec::new();
    for s in &steps[..=step] {
        let own: Vec<&OutputRequest> = s
            .outputs
            .iter()
            .filter(|o| o.destination == destination)
            .collect();
        if own.iter().any(|r| r.operation == OutputOperation::New) {
            active.clear();
        }
        for request in own {
            if request.operation == OutputOperation::Replace {
                active.retain(|a| a.name.is_none() || a.name != request.name);
            }
            active.push(request);
        }
    }
    active
}

/// Drop the later of two items with equal keys, keeping the order.
fn keep_first<T, K: Eq + std::hash::Hash>(items: &mut Vec<T>, key: impl Fn(&T) -> K) {
    let mut seen = std::collections::HashSet::with_capacity(items.len());
    items.retain(|item| seen.insert(key(item)));
}

/// What is due at an increment (see [`Recorder::due`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Due {
    pub field: bool,
    pub history: bool,
    /// The frame or the printed output needs integration-point results.
    pub points: bool,
}

impl Due {
    pub fn any(&self) -> bool {
        self.field || self.history
    }
}

/// The per-step recording plan.
#[derive(Clone, Debug, Default)]
struct StepPlan {
    nodal: Vec<NodalVariable>,
    element: Vec<ElementVariable>,
    frequency: Schedules,
    history: Vec<HistorySeries>,
    /// PCAV and CVOL of fluid cavities (reference-node history output).
    cavity_history: Vec<CavitySeries>,
    /// UR, VR, RM of rigid-body reference nodes.
    rigid_history: Vec<RigidSeries>,
    energies: bool,
    history_frequency: Schedules,
    prints: Vec<PrintRequest>,
    /// Contact history (CFORCE, CAREA, CSTATUS per pair; ALLFD) with every history sample.
    contact: bool,
}

/// Extra values a procedure records with a history sample.
#[derive(Clone, Copy, Debug, Default)]
pub struct HistoryExtras<'a> {
    /// Energies computed by the procedure (instead of summing the state's points).
    pub energies: Option<&'a EnergyTotals>,
    /// Whole-model scalars (`DT`, `DMASS`), written as `NAME@ASSEMBLY`.
    pub scalars: &'a [(&'a str, f64)],
}

pub struct Recorder {
    status: BufWriter<File>,
    /// `JOB.msg`: the Newton iterations of every increment.
    messages: BufWriter<File>,
    printed_path: Option<PathBuf>,
    printed: Option<DatWriter<BufWriter<File>>>,
    warnings: Vec<Diagnostic>,
    plan: StepPlan,
    progress: Option<indicatif::ProgressBar>,
    step_period: f64,
    /// Where the results go, for error messages (`JOB.h5`; empty for an in-memory sink).
    results_path: PathBuf,
}

fn io_error(path: &std::path::Path, e: std::io::Error) -> Diagnostic {
    Diagnostic::error(
        "tread::run::output",
        format!("cannot write {}: {e}", path.display()),
    )
}

impl Recorder {
    pub fn new(
        system: &System<'_>,
        options: &RunOptions,
        summary: &RunSummary,
    ) -> Result<Recorder, Diagnostic> {
        let status_file =
            File::create(&summary.status).map_err(|e| io_error(&summary.status, e))?;
        let mut status = BufWriter::new(status_file);
        let _ = writeln!(
            status,
            " tread {}  job {}",
            env!("CARGO_PKG_VERSION"),
            options.job
        );
        let _ = writeln!(
            status,
            " STEP  INC ATT ITERS   TOTAL TIME    STEP TIME     INC OF TIME   RESIDUAL"
        );
        let _ = status.flush();
        let messages_path = summary.status.with_extension("msg");
        let messages =
            BufWriter::new(File::create(&messages_path).map_err(|e| io_error(&messages_path, e))?);
        let wants_print = system.model.history.steps.iter().any(|s| {
            s.outputs
                .iter()
                .any(|o| o.destination == OutputDestination::Print)
        });
        let (printed_path, printed) = if wants_print {
            let path = options.directory.join(format!("{}.dat", options.job));
            let file = File::create(&path).map_err(|e| io_error(&path, e))?;
            (Some(path), Some(DatWriter::new(BufWriter::new(file))))
        } else {
            (None, None)
        };
        let progress = options.progress.then(|| {
            let bar = indicatif::ProgressBar::new(1000);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} step {prefix} [{bar:30}] {percent:>3}% {msg}",
                )
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            bar
        });
        Ok(Recorder {
            status,
            messages,
            printed_path,
            printed,
            warnings: Vec::new(),
            plan: StepPlan::default(),
            progress,
            step_period: 1.0,
            results_path: summary.odb.clone(),
        })
    }

    pub fn printed_path(&self) -> Option<PathBuf> {
        self.printed_path.clone()
    }

    pub fn add_warnings(&mut self, mut w: Vec<Diagnostic>) {
        self.warnings.append(&mut w);
    }

    pub fn take_warnings(&mut self) -> Vec<Diagnostic> {
        std::mem::take(&mut self.warnings)
    }

    /// Work out what to record in step `step` (0-based).
    pub fn begin_step(&mut self, system: &System<'_>, step: usize, period: f64) {
        self.step_period = period;
        self.plan_step(system, step);
        if let Some(bar) = &self.progress {
            bar.set_prefix(format!("{}", step + 1));
            bar.set_position(0);
        }
        if let Some(printed) = &mut self.printed {
            let _ = printed.begin_step(step as u32 + 1);
        }
    }

    /// Build the plan for a step (needs the model; called by `frame` at increment 0).
    fn plan_step(&mut self, system: &System<'_>, step: usize) {
        let model = system.model;
        let steps = &model.history.steps;
        // CalculiX's *NODE FILE / *EL FILE: the latest step that gives any replaces them all.
        let latest = |dest: OutputDestination| -> Vec<&OutputRequest> {
            for s in steps[..=step].iter().rev() {
                let found: Vec<&OutputRequest> =
                    s.outputs.iter().filter(|o| o.destination == dest).collect();
                if !found.is_empty() {
                    return found;
                }
            }
            Vec::new()
        };
        let mut plan = StepPlan::default();
        // Abaqus/Explicit writes field output at 20 and history output at 200 evenly spaced
        // times when a request gives no frequency; Abaqus/Standard at every increment.
        let explicit = matches!(
            steps[step].procedure,
            Some(crate::model::step::Procedure::ExplicitDynamic(_))
        );
        let period = self.step_period;
        let (field_default, history_default) = if explicit {
            (Some(20), Some(200))
        } else {
            (None, None)
        };
        let schedules = |requests: &[&OutputRequest], default_intervals: Option<i64>| {
            Schedules::of(
                requests.iter().map(|r| r.frequency),
                period,
                default_intervals,
            )
        };
        let mut warnings = Vec::new();
        let has_contact = system.contact.is_some();
        plan.contact = has_contact;
        // Field output (ODB): *OUTPUT, FIELD and the *NODE FILE / *EL FILE requests.
        let mut field: Vec<&OutputRequest> = active_requests(steps, step, OutputDestination::Field);
        field.extend(latest(OutputDestination::File));
        plan.frequency = schedules(&field, field_default);
        if field.is_empty() {
            plan.nodal = vec![NodalVariable::U, NodalVariable::RF, NodalVariable::CF];
            plan.element = vec![
                ElementVariable::S,
                ElementVariable::LE,
                ElementVariable::SENER,
            ];
            if has_contact {
                plan.nodal.push(NodalVariable::CSTRESS);
            }
        }
        for request in &field {
            let preselect = request.selection != VariableSelection::Listed;
            if preselect && request.groups.is_empty() {
                plan.nodal = vec![NodalVariable::U, NodalVariable::RF, NodalVariable::CF];
                plan.element = vec![
                    ElementVariable::S,
                    ElementVariable::LE,
                    ElementVariable::SENER,
                ];
            }
            for group in &request.groups {
                let listed: Vec<String> = if group.selection != VariableSelection::Listed
                    || (group.variables.is_empty())
                {
                    match group.scope {
                        OutputScope::Node => vec!["U".into(), "RF".into(), "CF".into()],
                        OutputScope::Element => vec!["S".into(), "LE".into(), "SENER".into()],
                        OutputScope::Contact => vec!["CSTRESS".into()],
                        _ => Vec::new(),
                    }
                } else {
                    group.variables.iter().map(|v| v.value.clone()).collect()
                };
                for name in listed {
                    let base = name.trim_end_matches(|c: char| c.is_ascii_digit());
                    match group.scope {
                        OutputScope::Node => match NodalVariable::from_name(base) {
                            Some(v) if !plan.nodal.contains(&v) => plan.nodal.push(v),
                            Some(_) => {}
                            None => warnings.push(unsupported_output(&name, group.origin)),
                        },
                        OutputScope::Element => {
                            let base = if base == "E" { "LE" } else { base };
                            match ElementVariable::from_name(base) {
                                Some(v) if !plan.element.contains(&v) => plan.element.push(v),
                                Some(_) => {}
                                None => warnings.push(unsupported_output(&name, group.origin)),
                            }
                        }
                        // Contact stresses (crate::contact): CPRESS and CSHEAR are the
                        // components of CSTRESS.
                        OutputScope::Contact
                            if has_contact && matches!(base, "CPRESS" | "CSHEAR" | "CSTRESS") =>
                        {
                            if !plan.nodal.contains(&NodalVariable::CSTRESS) {
                                plan.nodal.push(NodalVariable::CSTRESS);
                            }
                        }
                        _ => warnings.push(unsupported_output(&name, group.origin)),
                    }
                }
            }
        }
        // History output.
        let history = active_requests(steps, step, OutputDestination::History);
        plan.history_frequency = schedules(&history, history_default);
        if history.is_empty() {
            plan.energies = true;
        }
        let mesh = &model.mesh;
        for request in &history {
            for group in &request.groups {
                match group.scope {
                    OutputScope::Energy => plan.energies = true,
                    OutputScope::Node => {
                        let Some(set) = group.set else {
                            warnings.push(
                                Diagnostic::warning(
                                    "tread::run::output_not_supported",
                                    "not supported yet: nodal history output without NSET= (whole model); it is not written",
                                )
                                .with_label(group.origin, "this request"),
                            );
                            continue;
                        };
                        let s = &mesh.nsets.sets[set];
                        for variable in &group.variables {
                            let name = variable.value.as_str();
                            if let Some(cavity_variable) = ["PCAV", "CVOL"]
                                .into_iter()
                                .find(|v| v.eq_ignore_ascii_case(name))
                            {
                                let cavities: Vec<(usize, u32)> = s
                                    .members
                                    .iter()
                                    .filter_map(|&n| system.cavities.by_ref_node(n).map(|c| (c, n)))
                                    .collect();
                                if cavities.is_empty() {
                                    warnings.push(
                                        Diagnostic::warning(
                                            "tread::run::output_not_supported",
                                            format!("{cavity_variable} is output at a fluid cavity reference node; set {} holds none, so it is not written", s.name),
                                        )
                                        .with_label(variable.span, "this variable"),
                                    );
                                }
                                for (cavity, node) in cavities {
                                    plan.cavity_history.push(CavitySeries {
                                        variable: cavity_variable,
                                        cavity,
                                        region: if s.members.len() == 1 {
                                            Region::Set(s.name.clone())
                                        } else {
                                            Region::Node(mesh.nodes.labels[node as usize])
                                        },
                                    });
                                }
                                continue;
                            }
                            let base = name.trim_end_matches(|c: char| c.is_ascii_digit());
                            // Rotational dofs 4-6 of rigid-body reference nodes.
                            if let Some(rigid) = ["UR", "VR", "RM"]
                                .into_iter()
                                .find(|v| v.eq_ignore_ascii_case(base))
                            {
                                let components: Vec<usize> =
                                    match name[base.len()..].parse::<usize>() {
                                        Ok(c @ 1..=3) => vec![c - 1],
                                        Ok(_) => {
                                            warnings.push(unsupported_output(name, variable.span));
                                            continue;
                                        }
                                        Err(_) => vec![0, 1, 2],
                                    };
                                let surfaces = system.contact.as_ref().map(|c| c.reference_nodes());
                                let bodies: Vec<(RotatingNode, u32)> = s
                                    .members
                                    .iter()
                                    .filter_map(|&n| match system.rigid.by_ref_node(n) {
                                        Some(b) => Some((RotatingNode::Body(b), n)),
                                        None => surfaces
                                            .as_ref()
                                            .filter(|r| r.contains(&n))
                                            .map(|_| (RotatingNode::Surface(n), n)),
                                    })
                                    .collect();
                                if bodies.is_empty() {
                                    warnings.push(
                                        Diagnostic::warning(
                                            "tread::run::output_not_supported",
                                            format!("{rigid} is output at a rigid-body reference node (solid nodes have no rotations); set {} holds none, so it is not written", s.name),
                                        )
                                        .with_label(variable.span, "this variable"),
                                    );
                                }
                                for (body, node) in bodies {
                                    for &component in &components {
                                        plan.rigid_history.push(RigidSeries {
                                            variable: format!("{rigid}{}", component + 1),
                                            body,
                                            component,
                                            region: if s.members.len() == 1 {
                                                Region::Set(s.name.clone())
                                            } else {
                                                Region::Node(mesh.nodes.labels[node as usize])
                                            },
                                        });
                                    }
                                }
                                continue;
                            }
                            let Some(kind) = NodalVariable::from_name(base) else {
                                warnings.push(unsupported_output(name, variable.span));
                                continue;
                            };
                            let components: Vec<usize> = match name[base.len()..].parse::<usize>() {
                                Ok(c @ 1..=3) => vec![c - 1],
                                Ok(_) => {
                                    warnings.push(unsupported_output(name, variable.span));
                                    continue;
                                }
                                Err(_) => vec![0, 1, 2],
                            };
                            let summed = matches!(kind, NodalVariable::RF | NodalVariable::CF);
                            for c in components {
                                let variable = format!("{}{}", kind.name(), c + 1);
                                if summed || s.members.len() == 1 {
                                    plan.history.push(HistorySeries {
                                        variable,
                                        kind,
                                        component: c,
                                        nodes: s.members.clone(),
                                        region: Region::Set(s.name.clone()),
                                    });
                                } else {
                                    for &n in &s.members {
                                        plan.history.push(HistorySeries {
                                            variable: variable.clone(),
                                            kind,
                                            component: c,
                                            nodes: vec![n],
                                            region: Region::Node(mesh.nodes.labels[n as usize]),
                                        });
                                    }
                                }
                            }
                        }
                    }
                    // Contact history (crate::contact) is written for every pair with
                    // every history sample.
                    OutputScope::Contact if has_contact => {
                        for variable in &group.variables {
                            let base = variable
                                .value
                                .trim_end_matches(|c: char| c.is_ascii_digit());
                            if !matches!(base, "CFORCE" | "CAREA" | "CSTATUS" | "ALLFD") {
                                warnings.push(unsupported_output(&variable.value, variable.span));
                            }
                        }
                    }
                    _ => {
                        for variable in &group.variables {
                            warnings.push(unsupported_output(&variable.value, variable.span));
                        }
                    }
                }
            }
        }
        // Requests continued from earlier steps (or repeated in one) may name a series twice.
        keep_first(&mut plan.history, |s| {
            (s.variable.clone(), s.region.clone())
        });
        keep_first(&mut plan.cavity_history, |s| {
            (s.variable, s.cavity, s.region.clone())
        });
        keep_first(&mut plan.rigid_history, |s| {
            (s.variable.clone(), s.body, s.region.clone())
        });
        // Printed output (*NODE PRINT, *EL PRINT): only the step's own requests (CalculiX).
        for request in steps[step]
            .outputs
            .iter()
            .filter(|o| o.destination == OutputDestination::Print)
        {
            for group in &request.groups {
                let totals = match group.totals.as_deref() {
                    Some("YES") => Totals::Yes,
                    Some("ONLY") => Totals::Only,
                    _ => Totals::No,
                };
                for variable in &group.variables {
                    let name = variable.value.as_str();
                    match group.scope {
                        OutputScope::Node => {
                            let (set_name, nodes) = match group.set {
                                Some(s) => (
                                    mesh.nsets.sets[s].name.clone(),
                                    mesh.nsets.sets[s].members.clone(),
                                ),
                                None => {
                                    ("NALL".to_string(), (0..mesh.nodes.len() as u32).collect())
                                }
                            };
                            match DatNodal::from_name(name) {
                                Some(kind) if matches!(kind, DatNodal::U | DatNodal::RF) => {
                                    plan.prints.push(PrintRequest::Nodal {
                                        kind,
                                        set_name,
                                        nodes,
                                        totals,
                                    })
                                }
                                _ => warnings.push(unsupported_output(name, variable.span)),
                            }
                        }
                        OutputScope::Element => {
                            let (set_name, elements) = match group.set {
                                Some(s) => (
                                    mesh.elsets.sets[s].name.clone(),
                                    mesh.elsets.sets[s].members.clone(),
                                ),
                                None => (
                                    "EALL".to_string(),
                                    (0..mesh.elements.len() as u32).collect(),
                                ),
                            };
                            match DatElement::from_name(name) {
                                Some(kind) if matches!(kind, DatElement::S | DatElement::E) => {
                                    plan.prints.push(PrintRequest::Element {
                                        kind,
                                        set_name,
                                        elements,
                                    })
                                }
                                _ => match DatElementScalar::from_name(name) {
                                    Some(
                                        kind @ (DatElementScalar::RBFOR | DatElementScalar::RBANG),
                                    ) => plan.prints.push(PrintRequest::Rebar {
                                        kind,
                                        set_name,
                                        elements,
                                    }),
                                    _ => warnings.push(unsupported_output(name, variable.span)),
                                },
                            }
                        }
                        _ => warnings.push(unsupported_output(name, variable.span)),
                    }
                }
            }
        }
        self.warnings.extend(warnings);
        self.plan = plan;
    }

    /// True when the step's output needs the logarithmic strain at the points: LE in the
    /// field output, or any element print (its strains). The explicit force loops skip the
    /// eigen-decompositions of LE otherwise.
    pub fn needs_log_strain(&self) -> bool {
        self.plan.element.contains(&ElementVariable::LE)
            || self
                .plan
                .prints
                .iter()
                .any(|p| matches!(p, PrintRequest::Element { .. }))
    }

    /// What the step's requests write at this increment (without writing anything).
    pub fn due(&self, increment: u32, step_time: f64, last: bool) -> Due {
        let field = self.plan.frequency.due(increment, step_time, last);
        let history = self.plan.history_frequency.due(increment, step_time, last);
        let element_prints = self
            .plan
            .prints
            .iter()
            .any(|p| matches!(p, PrintRequest::Element { .. } | PrintRequest::Rebar { .. }));
        Due {
            field,
            history,
            points: (field && !self.plan.element.is_empty())
                || ((field || history) && increment > 0 && element_prints),
        }
    }

    /// Record a converged increment (`increment` 0: the state at the start of the step).
    #[allow(clippy::too_many_arguments)]
    pub fn frame(
        &mut self,
        system: &System<'_>,
        state: &SolutionState,
        odb: &mut dyn OutputWriter,
        increment: u32,
        step_time: f64,
        total_time: f64,
        last: bool,
    ) -> Result<(), Diagnostic> {
        self.record(
            system,
            state,
            odb,
            (increment, step_time, total_time, last),
            HistoryExtras::default(),
        )
    }

    /// [`Self::frame`] with what a procedure adds to the history samples; `at` is
    /// (increment, step time, total time, last increment of the step).
    pub fn record(
        &mut self,
        system: &System<'_>,
        state: &SolutionState,
        odb: &mut dyn OutputWriter,
        at: (u32, f64, f64, bool),
        extras: HistoryExtras<'_>,
    ) -> Result<(), Diagnostic> {
        let (increment, step_time, total_time, last) = at;
        let due = self.due(increment, step_time, last);
        if due.field {
            self.plan.frequency.advance(step_time);
        }
        if due.history {
            self.plan.history_frequency.advance(step_time);
        }
        let plan = &self.plan;
        let path = &self.results_path;
        let err = |e: crate::output::OutputError| {
            Diagnostic::error(
                "tread::run::output",
                format!("cannot write {}: {e}", path.display()),
            )
        };
        if due.field {
            let as_vectors = |v: &[f64]| -> Vec<[f64; 3]> {
                v.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect()
            };
            let rf = as_vectors(&state.residual);
            let cf = as_vectors(&state.concentrated);
            let cstress = system
                .contact
                .as_ref()
                .map_or_else(Vec::new, |c| c.nodal_stress(system.node_count));
            let nodal: Vec<NodalField<'_>> = plan
                .nodal
                .iter()
                .map(|&variable| NodalField {
                    variable,
                    values: match variable {
                        NodalVariable::U => &state.displacement,
                        NodalVariable::RF => &rf,
                        NodalVariable::CF => &cf,
                        NodalVariable::V => &state.velocity,
                        NodalVariable::A => &state.acceleration,
                        NodalVariable::CSTRESS => &cstress,
                    },
                })
                .collect();
            let element_data: Vec<(ElementVariable, usize, Vec<f64>)> = plan
                .element
                .iter()
                .filter_map(|&variable| match variable {
                    // Rebar fields: one slot per rebar point of an element (none without rebar).
                    ElementVariable::RBFOR | ElementVariable::RBANG => {
                        let slots = system.rebar.max_points_per_element;
                        (slots > 0).then(|| {
                            let n = system.model.mesh.elements.len();
                            let force = variable == ElementVariable::RBFOR;
                            (
                                variable,
                                slots,
                                system.rebar.element_values(n, force, &state.displacement),
                            )
                        })
                    }
                    _ => Some((
                        variable,
                        system.max_points.max(1),
                        element_values(system, state, variable),
                    )),
                })
                .collect();
            let element: Vec<ElementField<'_>> = element_data
                .iter()
                .map(|(variable, points, values)| ElementField {
                    variable: *variable,
                    integration_points: *points,
                    values,
                })
                .collect();
            odb.write_frame(&Frame {
                increment,
                step_time,
                total_time,
                nodal: &nodal,
                element: &element,
            })
            .map_err(err)?;
        }
        if due.history {
            let cstress = system.contact.as_ref().map_or_else(
                || vec![[0.0; 3]; system.node_count],
                |c| c.nodal_stress(system.node_count),
            );
            for series in &plan.history {
                let value: f64 = series
                    .nodes
                    .iter()
                    .map(|&n| {
                        let n = n as usize;
                        match series.kind {
                            NodalVariable::U => state.displacement[n][series.component],
                            NodalVariable::RF => state.residual[3 * n + series.component],
                            NodalVariable::CF => state.concentrated[3 * n + series.component],
                            NodalVariable::V => state.velocity[n][series.component],
                            NodalVariable::A => state.acceleration[n][series.component],
                            NodalVariable::CSTRESS => cstress[n][series.component],
                        }
                    })
                    .sum();
                let region = match &series.region {
                    Region::Set(name) => HistoryRegion::Set(name),
                    Region::Node(label) => HistoryRegion::Node(*label),
                };
                odb.write_history(&HistoryRecord::Value {
                    variable: &series.variable,
                    region,
                    total_time,
                    value,
                })
                .map_err(err)?;
            }
            for series in &plan.cavity_history {
                let state = &system.cavities.list[series.cavity].converged;
                let value = match series.variable {
                    "PCAV" => state.pressure,
                    _ => state.volume,
                };
                let region = match &series.region {
                    Region::Set(name) => HistoryRegion::Set(name),
                    Region::Node(label) => HistoryRegion::Node(*label),
                };
                odb.write_history(&HistoryRecord::Value {
                    variable: series.variable,
                    region,
                    total_time,
                    value,
                })
                .map_err(err)?;
            }
            for series in &plan.rigid_history {
                let value = match series.body {
                    RotatingNode::Body(body) => {
                        let results = &system.rigid.results[body];
                        match series.variable.as_bytes()[0] {
                            b'U' => results.rotation,
                            b'V' => results.angular_velocity,
                            _ => results.moment,
                        }
                    }
                    RotatingNode::Surface(node) => {
                        let contact = system.contact.as_ref();
                        match series.variable.as_bytes()[0] {
                            b'U' => contact.map_or([0.0; 3], |c| c.rotation_vector_of(node)),
                            b'V' => contact.map_or([0.0; 3], |c| c.angular_velocity_of(node)),
                            _ => contact.map_or([0.0; 3], |c| {
                                c.reaction_moment(
                                    node,
                                    &system.model.mesh.nodes.coords,
                                    &state.displacement,
                                )
                            }),
                        }
                    }
                }[series.component];
                let region = match &series.region {
                    Region::Set(name) => HistoryRegion::Set(name),
                    Region::Node(label) => HistoryRegion::Node(*label),
                };
                odb.write_history(&HistoryRecord::Value {
                    variable: &series.variable,
                    region,
                    total_time,
                    value,
                })
                .map_err(err)?;
            }
            for &(name, value) in extras.scalars {
                odb.write_history(&HistoryRecord::Value {
                    variable: name,
                    region: HistoryRegion::Set("ASSEMBLY"),
                    total_time,
                    value,
                })
                .map_err(err)?;
            }
            // Contact history (crate::contact): per pair CFORCE1-3, CAREA, CSTATUS; ALLFD.
            if let (true, Some(contact)) = (plan.contact, system.contact.as_ref()) {
                for (pair, totals) in contact.pairs.iter().zip(contact.totals()) {
                    let values = [
                        ("CFORCE1", totals.force[0]),
                        ("CFORCE2", totals.force[1]),
                        ("CFORCE3", totals.force[2]),
                        ("CAREA", totals.area),
                        ("CSTATUS", totals.closed as f64),
                    ];
                    for (variable, value) in values {
                        odb.write_history(&HistoryRecord::Value {
                            variable,
                            region: HistoryRegion::Set(&pair.name),
                            total_time,
                            value,
                        })
                        .map_err(err)?;
                    }
                }
                if extras.energies.is_none() {
                    odb.write_history(&HistoryRecord::Value {
                        variable: "ALLFD",
                        region: HistoryRegion::Set("ASSEMBLY"),
                        total_time,
                        value: contact.friction_dissipation,
                    })
                    .map_err(err)?;
                }
            }
            // Implicit dynamics: the energy the time integration removed (tread's ALLND,
            // `procedure::static_::IntegrationWork`).
            if plan.energies && extras.energies.is_none() && state.mass.is_some() {
                odb.write_history(&HistoryRecord::Value {
                    variable: "ALLND",
                    region: HistoryRegion::Set("ASSEMBLY"),
                    total_time,
                    value: state.numerical_dissipation,
                })
                .map_err(err)?;
            }
            if let (true, Some(energies)) = (plan.energies, extras.energies) {
                odb.write_history(&HistoryRecord::Energies {
                    total_time,
                    energies,
                })
                .map_err(err)?;
            } else if plan.energies {
                let allse: f64 = state
                    .points
                    .iter()
                    .map(|p| p.strain_energy_density * p.volume)
                    .sum::<f64>()
                    + state.spring_energy;
                let allae = state.artificial_energy;
                let allcd = state.creep_dissipation;
                let allie = allse + allae + allcd;
                let energies = EnergyTotals {
                    allke: state.kinetic_energy,
                    allse,
                    allie,
                    allcd,
                    allvd: state.viscous_dissipation,
                    allae,
                    allwk: state.external_work,
                    etotal: state.kinetic_energy
                        + allie
                        + state.viscous_dissipation
                        + system
                            .contact
                            .as_ref()
                            .map_or(0.0, |c| c.friction_dissipation)
                        - state.external_work,
                };
                odb.write_history(&HistoryRecord::Energies {
                    total_time,
                    energies: &energies,
                })
                .map_err(err)?;
            }
            odb.flush().map_err(err)?;
        }
        if increment > 0 && !self.plan.prints.is_empty() {
            self.print(system, state, total_time)?;
        }
        if let Some(bar) = &self.progress {
            bar.set_position(((step_time / self.step_period) * 1000.0) as u64);
        }
        Ok(())
    }

    fn print(
        &mut self,
        system: &System<'_>,
        state: &SolutionState,
        total_time: f64,
    ) -> Result<(), Diagnostic> {
        let Some(printed) = &mut self.printed else {
            return Ok(());
        };
        let mesh = &system.model.mesh;
        let path = self.printed_path.clone().unwrap_or_default();
        for request in &self.plan.prints {
            let result = match request {
                PrintRequest::Nodal {
                    kind,
                    set_name,
                    nodes,
                    totals,
                } => {
                    let rows = nodes.iter().map(|&n| {
                        let n = n as usize;
                        let v = match kind {
                            // CalculiX prints the internal nodal forces at every node (the
                            // reaction at supports, the applied load at loaded free nodes).
                            DatNodal::RF => [
                                state.printed_force[3 * n],
                                state.printed_force[3 * n + 1],
                                state.printed_force[3 * n + 2],
                            ],
                            _ => state.displacement[n],
                        };
                        (mesh.nodes.labels[n], v)
                    });
                    printed
                        .node_print(*kind, set_name, total_time, *totals, rows)
                        .map(|_| ())
                }
                PrintRequest::Element {
                    kind,
                    set_name,
                    elements,
                } => {
                    let mut rows = Vec::new();
                    for &e in elements {
                        let Some(inst) =
                            system.instance_of[e as usize].map(|i| &system.elements[i])
                        else {
                            continue;
                        };
                        let count = inst.formulation.integration_points();
                        for q in 0..count {
                            if let Some(p) = state.points.get(inst.point_offset + q) {
                                // Both are stored with tensor shears, as CalculiX prints them.
                                let v = match kind {
                                    DatElement::S => p.stress,
                                    _ => p.log_strain,
                                };
                                rows.push((mesh.elements.labels[e as usize], q as u32 + 1, v));
                            }
                        }
                    }
                    printed.element_block(*kind, set_name, total_time, rows)
                }
                PrintRequest::Rebar {
                    kind,
                    set_name,
                    elements,
                } => {
                    let force = *kind == DatElementScalar::RBFOR;
                    let wanted: std::collections::HashSet<u32> = elements.iter().copied().collect();
                    let mut rows = Vec::new();
                    for inst in &system.rebar.instances {
                        if !wanted.contains(&inst.element) {
                            continue;
                        }
                        let label = mesh.elements.labels[inst.element as usize];
                        let slot = |q: usize| (inst.slot + q) as u32 + 1;
                        if force {
                            let results =
                                &system.rebar.results[inst.result_offset..][..inst.points.len()];
                            for (q, r) in results.iter().enumerate() {
                                rows.push((label, slot(q), r.force));
                            }
                        } else {
                            for (q, angle) in inst.angles(&state.displacement).enumerate() {
                                rows.push((label, slot(q), angle));
                            }
                        }
                    }
                    rows.sort_by_key(|r| (r.0, r.1));
                    printed.element_scalar_block(*kind, set_name, total_time, rows)
                }
            };
            result.map_err(|e| io_error(&path, e))?;
        }
        printed.flush().map_err(|e| io_error(&path, e))?;
        Ok(())
    }

    /// One `.sta` line for a converged increment.
    #[allow(clippy::too_many_arguments)]
    pub fn status_line(
        &mut self,
        step: usize,
        increment: u32,
        attempt: u32,
        record: &super::static_::IncrementRecord,
        total_time: f64,
        step_time: f64,
        dt: f64,
    ) {
        let residual = record.residuals.last().copied().unwrap_or(0.0);
        let _ = writeln!(
            self.status,
            " {step:4} {increment:4} {attempt:3} {:5}  {} {} {} {}",
            record.iterations,
            e13_6(total_time),
            e13_6(step_time),
            e13_6(dt),
            e13_6(residual)
        );
        let _ = self.status.flush();
        let _ = writeln!(
            self.messages,
            " STEP {step} INCREMENT {increment} ATTEMPT {attempt}: time increment {dt:e}, step time {step_time:e}, force scale q = {:e}",
            record.force_scale
        );
        for (k, r) in record.residuals.iter().enumerate() {
            let c = if k > 0 {
                record.corrections.get(k - 1).copied()
            } else {
                None
            };
            match c {
                Some(c) => {
                    let _ = writeln!(self.messages, "   iteration {k:2}  largest residual {r:12.5e}  largest correction {c:12.5e}");
                }
                None => {
                    let _ = writeln!(
                        self.messages,
                        "   iteration {k:2}  largest residual {r:12.5e}"
                    );
                }
            }
        }
        let _ = writeln!(
            self.messages,
            "   converged in {} iterations",
            record.iterations
        );
        let _ = self.messages.flush();
        if let Some(bar) = &self.progress {
            bar.set_message(format!("inc {increment}, {} iterations", record.iterations));
        }
    }

    /// The column header of an explicit step's `.sta` lines (Abaqus/Explicit's layout: the
    /// stable increment and the element that controls it, the energies, the added mass).
    pub fn status_explicit_header(&mut self, step: usize, name: &str) {
        let _ = writeln!(
            self.status,
            " EXPLICIT STEP {step} ({name})\n STEP    INCREMENT   TOTAL TIME    STEP TIME     STABLE INC    CRITICAL ELEMENT   KINETIC ENERGY  ENERGY BALANCE   MASS CHANGE %"
        );
        let _ = self.status.flush();
    }

    /// One `.sta` line of an explicit step: ETOTAL is the energy balance
    /// ALLKE + ALLIE + ALLVD − ALLWK, `mass_change` the added mass in percent.
    #[allow(clippy::too_many_arguments)]
    pub fn status_explicit_line(
        &mut self,
        step: usize,
        increment: u32,
        total_time: f64,
        step_time: f64,
        stable_increment: f64,
        critical_element: u32,
        kinetic_energy: f64,
        energy_balance: f64,
        mass_change: f64,
    ) {
        let _ = writeln!(
            self.status,
            " {step:4} {increment:12}  {} {} {} {critical_element:16}   {}   {}   {}",
            e13_6(total_time),
            e13_6(step_time),
            e13_6(stable_increment),
            e13_6(kinetic_energy),
            e13_6(energy_balance),
            e13_6(mass_change),
        );
        let _ = self.status.flush();
        if let Some(bar) = &self.progress {
            bar.set_position(((step_time / self.step_period) * 1000.0) as u64);
            bar.set_message(format!("inc {increment}, Δt {stable_increment:.3e}"));
        }
    }

    /// A free-form note in the status and message files (explicit set-up, mass scaling).
    pub fn status_note(&mut self, text: &str) {
        let _ = writeln!(self.status, " {text}");
        let _ = self.status.flush();
        let _ = writeln!(self.messages, " {text}");
        let _ = self.messages.flush();
    }

    /// One `.sta` line for an abandoned attempt (Abaqus marks it with `U`).
    pub fn status_cutback(
        &mut self,
        step: usize,
        increment: u32,
        attempt: u32,
        reason: &str,
        dt: f64,
    ) {
        let _ = writeln!(
            self.status,
            " {step:4} {increment:4} {attempt:2}U        cut back from {}: {reason}",
            e13_6(dt)
        );
        let _ = writeln!(
            self.messages,
            " STEP {step} INCREMENT {increment} ATTEMPT {attempt}: abandoned at time increment {dt:e}: {reason}"
        );
        let _ = self.messages.flush();
        let _ = self.status.flush();
    }

    /// Close the status file with the outcome.
    pub fn finish_status(&mut self, completed: bool) {
        let _ = writeln!(
            self.status,
            " {}",
            if completed {
                "THE ANALYSIS HAS COMPLETED SUCCESSFULLY"
            } else {
                "THE ANALYSIS HAS NOT BEEN COMPLETED"
            }
        );
        let _ = self.status.flush();
        if let Some(printed) = &mut self.printed {
            let _ = printed.flush();
        }
        if let Some(bar) = self.progress.take() {
            bar.finish_and_clear();
        }
    }
}

fn unsupported_output(name: &str, origin: crate::deck::source::Span) -> Diagnostic {
    Diagnostic::warning(
        "tread::run::output_not_supported",
        format!("not supported yet: output variable {name} in this request; it is not written"),
    )
    .with_label(origin, "requested here")
}

/// Integration-point values of one element variable for every element, padded with NaN.
fn element_values(
    system: &System<'_>,
    state: &SolutionState,
    variable: ElementVariable,
) -> Vec<f64> {
    let ip = system.max_points.max(1);
    let comps = variable.component_count();
    let n_elements = system.model.mesh.elements.len();
    let mut values = vec![f64::NAN; n_elements * ip * comps];
    for inst in &system.elements {
        let count = inst.formulation.integration_points();
        for q in 0..count {
            let p = state
                .points
                .get(inst.point_offset + q)
                .copied()
                .unwrap_or_default();
            let base = (inst.element as usize * ip + q) * comps;
            match variable {
                ElementVariable::S => values[base..base + 6].copy_from_slice(&p.stress),
                ElementVariable::LE => values[base..base + 6].copy_from_slice(&p.log_strain),
                ElementVariable::SENER => values[base] = p.strain_energy_density,
                ElementVariable::CENER => values[base] = p.creep_energy_density,
                // Written from the rebar results (`Rebars::element_values`).
                ElementVariable::RBFOR | ElementVariable::RBANG => {}
            }
        }
    }
    values
}

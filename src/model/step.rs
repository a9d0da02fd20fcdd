//! Steps, procedures, boundary conditions, loads, initial conditions and output requests.
//!
//! Propagation (Abaqus Analysis User's Guide, "Defining an analysis" / "Applying loads"):
//! boundary conditions and loads stay in force in later steps unless a step redefines them
//! with `OP=NEW`, which removes every condition of that kind in force before the step;
//! `OP=MOD` (default) modifies the condition on the same target and dof (or load label), or
//! adds a new one. [`History::effective_boundaries`] and [`History::effective_loads`] give
//! what is in force in a step.

use super::load::{Boundary, InitialCondition, Load, LoadIdentity};
use super::mesh::NodeRef;
use super::output::OutputRequest;
use crate::deck::source::Span;

/// Model-level conditions and the steps.
#[derive(Clone, Debug, Default)]
pub struct History {
    pub steps: Vec<Step>,
    /// `*INITIAL CONDITIONS` (model data).
    pub initial_conditions: Vec<InitialCondition>,
    /// `*BOUNDARY` given as model data (before the first step): in force in every step
    /// unless a step's `OP=NEW` removes them.
    pub boundaries: Vec<Boundary>,
    /// `*RESTART` requests (stored; the solver reports them as not supported).
    pub restarts: Vec<Restart>,
    /// `*FIXED MASS SCALING` given as model data: applies to every step.
    pub mass_scaling: Vec<MassScaling>,
    /// `*BULK VISCOSITY` given as model data: for steps that give none.
    pub bulk_viscosity: Option<BulkViscosity>,
}

/// How loads vary over a step when no amplitude is given (`*STEP, AMPLITUDE=`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepAmplitude {
    /// Linear from the value at the start of the step to the new value.
    Ramp,
    /// The new value at once.
    Step,
}

/// Time incrementation of an implicit step (first data line of `*STATIC` and `*DYNAMIC`:
/// initial increment, time period, minimum increment, maximum increment).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Incrementation {
    /// Initial increment (the fixed one with `DIRECT`). Abaqus default: the time period.
    pub initial: f64,
    /// Time period of the step. Default 1.
    pub period: f64,
    /// Minimum increment. Default min(initial, 10⁻⁵ × period).
    pub min: f64,
    /// Maximum increment. Default: the time period.
    pub max: f64,
    /// `DIRECT`: fixed increments of `initial`, no automatic control.
    pub fixed: bool,
}

impl Incrementation {
    /// Abaqus defaults for blank fields.
    pub fn with_defaults(
        initial: Option<f64>,
        period: Option<f64>,
        min: Option<f64>,
        max: Option<f64>,
        fixed: bool,
    ) -> Self {
        let period = period.unwrap_or(1.0);
        let initial = initial.unwrap_or(period);
        Incrementation {
            initial,
            period,
            min: min.unwrap_or(initial.min(1e-5 * period)),
            max: max.unwrap_or(period),
            fixed,
        }
    }
}

/// `*DYNAMIC, APPLICATION=` (Abaqus Analysis User's Guide, "Implicit dynamic analysis using
/// direct integration", table of application defaults).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DynamicApplication {
    /// HHT-TF: α = −0.05, β = 0.275625, γ = 0.55 (Abaqus default without contact).
    TransientFidelity,
    /// HHT-MD: α = −0.41421, β = 0.5, γ = 0.91421.
    ModerateDissipation,
    /// Backward Euler.
    QuasiStatic,
}

/// α of HHT-TF (`TIME INTEGRATOR=HHT-TF`, the TRANSIENT FIDELITY default).
pub const HHT_TF_ALPHA: f64 = -0.05;
/// α of HHT-MD (`TIME INTEGRATOR=HHT-MD`, the MODERATE DISSIPATION default; also what
/// QUASI-STATIC reads ALPHA against when an HHT integrator is asked for).
pub const HHT_MD_ALPHA: f64 = -0.41421;

impl DynamicApplication {
    /// The HHT α an integrator takes under this application when ALPHA is not given.
    pub fn default_alpha(self) -> f64 {
        match self {
            DynamicApplication::TransientFidelity => HHT_TF_ALPHA,
            DynamicApplication::ModerateDissipation | DynamicApplication::QuasiStatic => {
                HHT_MD_ALPHA
            }
        }
    }
}

/// The implicit time integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TimeIntegrator {
    /// Hilber–Hughes–Taylor:
    /// M a₁ + (1+α) (K u₁ − F₁) − α (K u₀ − F₀) = 0,
    /// u₁ = u₀ + Δt v₀ + Δt² ((½ − β) a₀ + β a₁), v₁ = v₀ + Δt ((1 − γ) a₀ + γ a₁).
    /// Newmark's trapezoidal rule when α = 0, β = ¼, γ = ½.
    Hht { alpha: f64, beta: f64, gamma: f64 },
    /// Backward Euler (`APPLICATION=QUASI-STATIC`).
    BackwardEuler,
}

impl TimeIntegrator {
    /// HHT with β = (1 − α)²/4 and γ = ½ − α (second-order accurate, unconditionally stable
    /// for α ∈ [−⅓, 0]).
    pub fn hht(alpha: f64) -> Self {
        TimeIntegrator::Hht {
            alpha,
            beta: (1.0 - alpha).powi(2) / 4.0,
            gamma: 0.5 - alpha,
        }
    }
}

/// `*STATIC`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StaticProcedure {
    pub incrementation: Incrementation,
}

/// `*DYNAMIC, INCREMENTATION=`: what the automatic time incrementation looks at (Abaqus
/// Keywords Reference, *DYNAMIC).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DynamicIncrementation {
    /// Accuracy as well as convergence: the half-increment residual (with `HAFTOL=`) and
    /// the contact-energy check cut an increment back. The `TRANSIENT FIDELITY` default.
    Conservative,
    /// Convergence history only, as in static steps; Abaqus sets `NOHAF` with it. The
    /// `MODERATE DISSIPATION` and `QUASI-STATIC` default.
    Aggressive,
}

/// `*DYNAMIC` (implicit, Abaqus/Standard).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImplicitDynamic {
    pub incrementation: Incrementation,
    pub integrator: TimeIntegrator,
    /// `APPLICATION=` as written (`None`: not given).
    pub application: Option<DynamicApplication>,
    /// The application whose defaults apply: as written, else (Abaqus Keywords Reference,
    /// *DYNAMIC) `MODERATE DISSIPATION` in a model with contact pairs and `TRANSIENT
    /// FIDELITY` in one without.
    pub effective_application: DynamicApplication,
    /// `INCREMENTATION=`, or the effective application's default.
    pub time_incrementation: DynamicIncrementation,
    /// `HAFTOL=`: half-increment residual tolerance (automatic incrementation).
    pub half_increment_tolerance: Option<f64>,
    /// `NOHAF` (also implied by `INCREMENTATION=AGGRESSIVE`): no half-increment residual.
    pub no_half_increment_residual: bool,
    /// `INITIAL=`: compute initial accelerations from equilibrium at the start of the step.
    /// Default: yes with `TRANSIENT FIDELITY` (its `IMPACT=AVERAGE TIME`), no with the
    /// other applications (`IMPACT=NO`): then the step starts from zero accelerations, or
    /// from the previous dynamic step's.
    pub initial_acceleration: bool,
}

impl ImplicitDynamic {
    /// The half-increment residual tolerance in force: `HAFTOL=`, unless `NOHAF` (or
    /// aggressive incrementation) switches the check off.
    pub fn effective_half_increment_tolerance(&self) -> Option<f64> {
        self.half_increment_tolerance
            .filter(|_| !self.no_half_increment_residual)
    }

    /// Whether accuracy (not only convergence) controls the automatic increment.
    pub fn checks_accuracy(&self) -> bool {
        self.time_incrementation == DynamicIncrementation::Conservative
    }
}

/// Explicit time increment control.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ExplicitIncrementation {
    /// Automatic stable increment (global estimate, or element by element with
    /// `ELEMENT BY ELEMENT`), times `scale_factor`.
    Automatic {
        element_by_element: bool,
        scale_factor: f64,
        /// Maximum increment (Abaqus field 4), if given.
        max: Option<f64>,
    },
    /// `FIXED TIME INCREMENTATION`: the initial element-by-element estimate, kept fixed.
    Fixed { scale_factor: f64 },
    /// `DIRECT USER CONTROL`: the increment given on the data line.
    Direct { increment: f64 },
}

/// `*DYNAMIC EXPLICIT` (Abaqus/Explicit) or `*DYNAMIC, EXPLICIT` (CalculiX).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExplicitDynamic {
    pub period: f64,
    pub incrementation: ExplicitIncrementation,
    /// CalculiX `*DYNAMIC, EXPLICIT`: the minimum increment below which mass is scaled.
    pub min_increment: Option<f64>,
}

/// The procedure of a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Procedure {
    Static(StaticProcedure),
    ImplicitDynamic(ImplicitDynamic),
    ExplicitDynamic(ExplicitDynamic),
}

impl Procedure {
    /// Keyword as written in Abaqus.
    pub fn abaqus_name(&self) -> &'static str {
        match self {
            Procedure::Static(_) => "STATIC",
            Procedure::ImplicitDynamic(_) => "DYNAMIC",
            Procedure::ExplicitDynamic(_) => "DYNAMIC EXPLICIT",
        }
    }

    pub fn time_period(&self) -> f64 {
        match self {
            Procedure::Static(p) => p.incrementation.period,
            Procedure::ImplicitDynamic(p) => p.incrementation.period,
            Procedure::ExplicitDynamic(p) => p.period,
        }
    }

    /// The amplitude a load follows when neither the load nor `*STEP, AMPLITUDE=` names one:
    /// RAMP for static steps, STEP for dynamic ones (Abaqus and CalculiX).
    pub fn default_amplitude(&self) -> StepAmplitude {
        match self {
            Procedure::Static(_) => StepAmplitude::Ramp,
            // Abaqus Keywords Reference, *DYNAMIC: "the default step amplitude is RAMP
            // instead of STEP" with APPLICATION=QUASI-STATIC.
            Procedure::ImplicitDynamic(p)
                if p.effective_application == DynamicApplication::QuasiStatic =>
            {
                StepAmplitude::Ramp
            }
            _ => StepAmplitude::Step,
        }
    }
}

/// `*BULK VISCOSITY`: linear b₁ (default 0.06) and quadratic b₂ (default 1.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BulkViscosity {
    pub linear: f64,
    pub quadratic: f64,
    pub origin: Span,
}

impl Default for BulkViscosity {
    fn default() -> Self {
        BulkViscosity {
            linear: 0.06,
            quadratic: 1.2,
            origin: Span::default(),
        }
    }
}

/// `TYPE=` of mass scaling.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MassScalingType {
    /// Scale elements whose stable increment is below `DT` up to `DT`.
    BelowMin,
    /// Scale all elements by the same factor so that the smallest increment becomes `DT`.
    Uniform,
    /// Scale every element so that its increment equals `DT`.
    SetEqualDt,
}

/// `*FIXED MASS SCALING` / `*VARIABLE MASS SCALING`.
#[derive(Clone, Debug, PartialEq)]
pub struct MassScaling {
    /// `*VARIABLE MASS SCALING` (repeated during the step) or fixed (at the start).
    pub variable: bool,
    pub factor: Option<f64>,
    pub target_increment: Option<f64>,
    pub kind: Option<MassScalingType>,
    /// `ELSET=` index (None: whole model).
    pub elset: Option<usize>,
    /// `FREQUENCY=` (increments) for variable scaling.
    pub frequency: Option<i64>,
    /// `NUMBER INTERVAL=` for variable scaling.
    pub number_interval: Option<i64>,
    pub origin: Span,
}

/// `*RESTART, WRITE|READ`.
#[derive(Clone, Debug, PartialEq)]
pub struct Restart {
    pub write: bool,
    pub read: bool,
    pub frequency: Option<i64>,
    pub origin: Span,
}

/// Which kinds of condition a step's `OP=NEW` removed at its start.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Replaces {
    pub boundaries: bool,
    pub concentrated_loads: bool,
    pub distributed_loads: bool,
    pub surface_loads: bool,
}

/// `*SOLUTION TECHNIQUE` (Abaqus Keywords Reference; Abaqus Analysis User's Guide, "Solving
/// nonlinear problems", quasi-Newton): how the Newton iterations of an implicit step use
/// the Jacobian.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SolutionTechnique {
    /// `TYPE=FULL NEWTON`: a new tangent and factorization at every iteration.
    FullNewton { origin: Span },
    /// `TYPE=QUASI-NEWTON, REFORM KERNEL=n`: the factored tangent (the kernel) is kept and
    /// corrected by BFGS updates; reformed after `reform_kernel` iterations (default 8) or
    /// when the iterations stop converging (`solve::quasi_newton`).
    QuasiNewton { reform_kernel: u32, origin: Span },
}

/// One `*CONTROLS` of a step. Solution controls stay in effect for the rest of the analysis
/// until reset (Abaqus Keywords Reference, *CONTROLS); each `PARAMETERS=` group replaces the
/// whole group, its blank fields taking the defaults.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ControlsChange {
    /// `*CONTROLS, RESET`: back to the defaults.
    Reset { origin: Span },
    /// `*CONTROLS, PARAMETERS=LINE SEARCH`.
    LineSearch {
        settings: crate::solve::line_search::LineSearchSettings,
        origin: Span,
    },
    /// `*CONTROLS, PARAMETERS=FIELD` (FIELD omitted, GLOBAL or DISPLACEMENT).
    Field {
        settings: crate::solve::newton::FieldControls,
        origin: Span,
    },
    /// `*CONTROLS, PARAMETERS=TIME INCREMENTATION`.
    TimeIncrementation {
        settings: crate::solve::newton::TimeIncrementationControls,
        origin: Span,
    },
    /// `*CONTROLS, ANALYSIS=DISCONTINUOUS`: I_0 = 8 whatever the time-incrementation data
    /// line says, until reset.
    Discontinuous { origin: Span },
}

/// The solution controls in effect in step `step`: the `*CONTROLS` of that step and the
/// earlier ones in deck order, from Abaqus's defaults.
pub fn controls_of(steps: &[Step], step: usize) -> crate::solve::newton::Controls {
    use crate::solve::newton::{Controls, DISCONTINUOUS_DIVERGENCE_CHECK_ITERATIONS};
    let mut controls = Controls::default();
    let mut discontinuous = false;
    for change in steps[..=step].iter().flat_map(|s| &s.controls) {
        match *change {
            ControlsChange::Reset { .. } => {
                controls = Controls::default();
                discontinuous = false;
            }
            ControlsChange::LineSearch { settings, .. } => controls.line_search = settings,
            ControlsChange::Field { settings, .. } => controls.field = settings,
            ControlsChange::TimeIncrementation { settings, .. } => controls.time = settings,
            ControlsChange::Discontinuous { .. } => discontinuous = true,
        }
    }
    if discontinuous {
        controls.time.divergence_check_iterations = DISCONTINUOUS_DIVERGENCE_CHECK_ITERATIONS;
    }
    controls
}

/// Abaqus's default of `REFORM KERNEL`.
pub const DEFAULT_REFORM_KERNEL: u32 = 8;

/// One `*STEP … *END STEP`.
#[derive(Clone, Debug, Default)]
pub struct Step {
    pub name: Option<String>,
    /// `NLGEOM`: large displacements (Abaqus default NO, kept by later steps).
    pub nlgeom: bool,
    /// `NLGEOM` as the `*STEP` line gives it (None: not given). Abaqus/Explicit steps default
    /// to NLGEOM=YES.
    pub nlgeom_given: Option<bool>,
    /// `INC=`: maximum number of increments (Abaqus default 100).
    pub max_increments: i64,
    /// `AMPLITUDE=`, if given; see [`Procedure::default_amplitude`].
    pub amplitude: Option<StepAmplitude>,
    /// `UNSYMM=YES|NO`, if given.
    pub unsymmetric: Option<bool>,
    pub procedure: Option<Procedure>,
    /// The procedure keyword line.
    pub procedure_origin: Option<Span>,
    pub boundaries: Vec<Boundary>,
    pub loads: Vec<Load>,
    pub replaces: Replaces,
    pub outputs: Vec<OutputRequest>,
    pub bulk_viscosity: Option<BulkViscosity>,
    pub mass_scaling: Vec<MassScaling>,
    /// `*SOLUTION TECHNIQUE` of the step (full Newton without one).
    pub solution_technique: Option<SolutionTechnique>,
    /// `*CONTROLS` of the step, in deck order.
    pub controls: Vec<ControlsChange>,
    /// The `*STEP` line and the `*END STEP` line (None if missing).
    pub origin: Span,
    pub end: Option<Span>,
}

impl Step {
    /// The name as Abaqus would show it (`Step-n`, 1-based, if unnamed).
    pub fn display_name(&self, index: usize) -> String {
        self.name
            .clone()
            .unwrap_or_else(|| format!("Step-{}", index + 1))
    }

    /// The amplitude loads follow when they name none.
    pub fn effective_amplitude(&self) -> StepAmplitude {
        self.amplitude.unwrap_or_else(|| {
            self.procedure
                .map(|p| p.default_amplitude())
                .unwrap_or(StepAmplitude::Ramp)
        })
    }
}

/// A boundary condition in force in a step, one dof each.
#[derive(Clone, Debug, PartialEq)]
pub struct ActiveBoundary<'a> {
    pub target: NodeRef,
    pub dof: u8,
    pub condition: &'a Boundary,
    /// The step that defined it (None: model data).
    pub defined_in: Option<usize>,
}

/// A load in force in a step.
#[derive(Clone, Debug, PartialEq)]
pub struct ActiveLoad<'a> {
    pub load: &'a Load,
    /// The step that defined it.
    pub defined_in: usize,
}

impl History {
    /// The boundary conditions in force in step `step` (0-based), one entry per target and
    /// dof, in definition order. A node addressed both by label and through a set appears
    /// twice; the later entry wins.
    pub fn effective_boundaries(&self, step: usize) -> Vec<ActiveBoundary<'_>> {
        let mut active: Vec<ActiveBoundary<'_>> = Vec::new();
        fn apply<'a>(
            active: &mut Vec<ActiveBoundary<'a>>,
            bc: &'a Boundary,
            defined_in: Option<usize>,
        ) {
            for dof in bc.dofs() {
                let entry = ActiveBoundary {
                    target: bc.target,
                    dof,
                    condition: bc,
                    defined_in,
                };
                match active
                    .iter_mut()
                    .find(|a| a.target == bc.target && a.dof == dof)
                {
                    Some(a) => *a = entry,
                    None => active.push(entry),
                }
            }
        }
        for bc in &self.boundaries {
            apply(&mut active, bc, None);
        }
        for (i, s) in self.steps.iter().enumerate().take(step + 1) {
            if s.replaces.boundaries {
                active.clear();
            }
            for bc in &s.boundaries {
                apply(&mut active, bc, Some(i));
            }
        }
        active
    }

    /// The loads in force in step `step` (0-based), in definition order.
    pub fn effective_loads(&self, step: usize) -> Vec<ActiveLoad<'_>> {
        let mut active: Vec<(LoadIdentity, ActiveLoad<'_>)> = Vec::new();
        for (i, s) in self.steps.iter().enumerate().take(step + 1) {
            let r = s.replaces;
            active.retain(|(_, a)| match a.load {
                Load::Concentrated(_) => !r.concentrated_loads,
                Load::Distributed(_) => !r.distributed_loads,
                Load::Surface(_) => !r.surface_loads,
            });
            for load in &s.loads {
                let id = load.identity();
                let entry = ActiveLoad {
                    load,
                    defined_in: i,
                };
                match active.iter_mut().find(|(k, _)| *k == id) {
                    Some(a) => a.1 = entry,
                    None => active.push((id, entry)),
                }
            }
        }
        active.into_iter().map(|(_, a)| a).collect()
    }

    /// Summary for `tread check` (counts and names; JSON so that `--json` and the text
    /// report share it).
    pub fn summary(&self) -> serde_json::Value {
        let steps: Vec<serde_json::Value> = self
            .steps
            .iter()
            .enumerate()
            .map(|(i, s)| {
                serde_json::json!({
                    "name": s.display_name(i),
                    "procedure": s.procedure.map(|p| p.abaqus_name()),
                    "time_period": s.procedure.map(|p| p.time_period()),
                    "nlgeom": s.nlgeom,
                    "boundary_conditions": s.boundaries.len(),
                    "loads": s.loads.len(),
                    "outputs": s.outputs.len(),
                    "in_force": {
                        "boundary_dofs": self.effective_boundaries(i).len(),
                        "loads": self.effective_loads(i).len(),
                    },
                })
            })
            .collect();
        serde_json::json!({
            "initial_conditions": self.initial_conditions.len(),
            "model_boundary_conditions": self.boundaries.len(),
            "steps": steps,
        })
    }
}

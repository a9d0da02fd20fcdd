//! `*STEP` … `*END STEP` and the procedures: `*STATIC`, `*DYNAMIC` (implicit HHT, and the
//! CalculiX `*DYNAMIC, EXPLICIT`), `*DYNAMIC EXPLICIT`, with `*BULK VISCOSITY`,
//! `*FIXED MASS SCALING`, `*VARIABLE MASS SCALING` and `*RESTART`.
//!
//! Data-line layouts (Abaqus Keywords Reference):
//! - `*STATIC`, `*DYNAMIC`: initial increment, time period, minimum increment, maximum
//!   increment (defaults: time period, 1, min(initial, 10⁻⁵ × period), time period);
//! - `*DYNAMIC EXPLICIT`: time increment (only with `DIRECT USER CONTROL`), time period,
//!   blank, maximum increment;
//! - `*BULK VISCOSITY`: linear (0.06), quadratic (1.2).

use super::decode::Decoder;
use super::registry::{param, KeywordSpec, ParamKind::*, Placement, Support};
use crate::deck::block::Block;
use crate::deck::source::Span;
use crate::diag::Diagnostic;
use crate::model::step::*;

const APPLICATIONS: &[&str] = &["TRANSIENT FIDELITY", "MODERATE DISSIPATION", "QUASI-STATIC"];
const SCALING_TYPES: &[&str] = &["BELOW MIN", "UNIFORM", "SET EQUAL DT"];

pub const SPECS: &[KeywordSpec] = &[
    KeywordSpec {
        name: "STEP",
        placement: Placement::Anywhere,
        params: &[
            param("NAME", Text, "name of the step (default Step-n)"),
            param("NLGEOM", Flag, "large displacements; NLGEOM or NLGEOM=YES, NLGEOM=NO to switch off"),
            param("INC", Int, "maximum number of increments (default 100)"),
            param("INCF", Int, "CalculiX: maximum number of fluid increments (read, not used)"),
            param("AMPLITUDE", Choice(&["RAMP", "STEP"]), "how loads without an amplitude vary over the step"),
            param("UNSYMM", Choice(&["YES", "NO"]), "use an unsymmetric matrix storage and solver"),
            param("PERTURBATION", Flag, "linear perturbation step (not supported yet)"),
            param("EXTRAPOLATION", Choice(&["LINEAR", "PARABOLIC", "NO"]), "first guess of an increment (read, not used)"),
            param("CONVERT SDI", Choice(&["YES", "NO"]), "severe discontinuity iterations (read, not used)"),
        ],
        open_params: false,
        data: "optional: a description of the step (one line)",
        doc: "Begin a step: history data up to *END STEP (Abaqus Keywords Reference, *STEP).",
        support: Support::Model,
        decode: step,
    },
    KeywordSpec {
        name: "END STEP",
        placement: Placement::Anywhere,
        params: &[],
        open_params: false,
        data: "none",
        doc: "End the step begun by *STEP.",
        support: Support::Model,
        decode: end_step,
    },
    KeywordSpec {
        name: "STATIC",
        placement: Placement::Step,
        params: &[
            param("DIRECT", Flag, "fixed increments of the initial size"),
            param("SOLVER", Text, "CalculiX linear solver choice (ignored with a warning: tread's own solver)"),
            param("STABILIZE", Real, "automatic stabilization (not supported yet)"),
        ],
        open_params: false,
        data: "initial increment, time period, minimum increment, maximum increment",
        doc: "Static stress analysis (Abaqus Keywords Reference, *STATIC).",
        support: Support::Model,
        decode: static_,
    },
    KeywordSpec {
        name: "DYNAMIC",
        placement: Placement::Step,
        params: &[
            param("ALPHA", Real, "HHT numerical damping α in [-1/3, 0]; β and γ follow unless given"),
            param("BETA", Real, "Newmark β"),
            param("GAMMA", Real, "Newmark γ"),
            param("APPLICATION", Choice(APPLICATIONS), "integrator defaults: TRANSIENT FIDELITY, MODERATE DISSIPATION, QUASI-STATIC"),
            param("TIME INTEGRATOR", Choice(&["BWE", "HHT-TF", "HHT-MD"]), "backward Euler, or HHT with the TRANSIENT FIDELITY (α = -0.05) or MODERATE DISSIPATION (α = -0.41421) defaults"),
            param("INCREMENTATION", Choice(&["CONSERVATIVE", "AGGRESSIVE"]), "automatic increments from accuracy and convergence (CONSERVATIVE) or convergence only (AGGRESSIVE, implies NOHAF)"),
            param("IMPACT", Choice(&["AVERAGE TIME", "CURRENT TIME", "NO"]), "contact impact/release treatment: only NO (integrate through) is supported"),
            param("HAFTOL", Real, "half-increment residual tolerance (automatic incrementation)"),
            param("HALFINC SCALE FACTOR", Real, "half-increment tolerance relative to the time-averaged force (not supported yet: give HAFTOL)"),
            param("NOHAF", Flag, "no half-increment residual check"),
            param("DIRECT", Flag, "fixed increments of the initial size"),
            param("INITIAL", Choice(&["YES", "NO"]), "compute initial accelerations (default YES with TRANSIENT FIDELITY, NO with the other applications)"),
            param("EXPLICIT", Flag, "CalculiX spelling of an explicit dynamic step"),
            param("SOLVER", Text, "CalculiX linear solver choice (read, not used)"),
        ],
        open_params: false,
        data: "initial increment, time period, minimum increment, maximum increment",
        doc: "Implicit dynamic analysis by HHT-α direct integration (Abaqus Analysis User's Guide, \"Implicit dynamic analysis using direct integration\").",
        support: Support::Model,
        decode: dynamic,
    },
    KeywordSpec {
        name: "DYNAMIC EXPLICIT",
        placement: Placement::Step,
        params: &[
            param("DIRECT USER CONTROL", Flag, "use the time increment on the data line"),
            param("FIXED TIME INCREMENTATION", Flag, "keep the initial element-by-element stable increment"),
            param("ELEMENT BY ELEMENT", Flag, "element-by-element stable increment estimate"),
            param("SCALE FACTOR", Real, "factor on the stable increment (default 1)"),
        ],
        open_params: false,
        data: "time increment (DIRECT USER CONTROL only), time period, blank, maximum increment",
        doc: "Explicit dynamic analysis by central differences (Abaqus Keywords Reference, *DYNAMIC, EXPLICIT).",
        support: Support::Model,
        decode: dynamic_explicit,
    },
    KeywordSpec {
        name: "BULK VISCOSITY",
        placement: Placement::Anywhere,
        params: &[],
        open_params: false,
        data: "linear coefficient b1 (0.06), quadratic coefficient b2 (1.2)",
        doc: "Bulk viscosity damping of explicit dynamics.",
        support: Support::Model,
        decode: bulk_viscosity,
    },
    KeywordSpec {
        name: "FIXED MASS SCALING",
        placement: Placement::Anywhere,
        params: &[
            param("FACTOR", Real, "scale the mass by this factor"),
            param("DT", Real, "target stable time increment"),
            param("TYPE", Choice(SCALING_TYPES), "BELOW MIN, UNIFORM or SET EQUAL DT"),
            param("ELSET", Label, "elements to scale (default all)"),
        ],
        open_params: false,
        data: "none",
        doc: "Mass scaling at the start of the step (explicit dynamics).",
        support: Support::Model,
        decode: fixed_mass_scaling,
    },
    KeywordSpec {
        name: "VARIABLE MASS SCALING",
        placement: Placement::Step,
        params: &[
            super::registry::required("DT", Real, "target stable time increment"),
            param("TYPE", Choice(SCALING_TYPES), "BELOW MIN, UNIFORM or SET EQUAL DT"),
            param("ELSET", Label, "elements to scale (default all)"),
            param("FREQUENCY", Int, "rescale every n increments"),
            param("NUMBER INTERVAL", Int, "rescale at n evenly spaced times"),
        ],
        open_params: false,
        data: "none",
        doc: "Mass scaling repeated during the step (explicit dynamics).",
        support: Support::Model,
        decode: variable_mass_scaling,
    },
    KeywordSpec {
        name: "SOLUTION TECHNIQUE",
        placement: Placement::Step,
        params: &[
            param("TYPE", Choice(&["FULL NEWTON", "QUASI-NEWTON", "SEPARATED"]), "FULL NEWTON (default), QUASI-NEWTON (BFGS on a reused factor) or SEPARATED (not supported yet)"),
            param("REFORM KERNEL", Int, "quasi-Newton: iterations before the kernel (factored tangent) is reformed (default 8)"),
        ],
        open_params: false,
        data: "none",
        doc: "How the Newton iterations of the step use the Jacobian (Abaqus Keywords Reference, *SOLUTION TECHNIQUE).",
        support: Support::Model,
        decode: solution_technique,
    },
    KeywordSpec {
        name: "CONTROLS",
        placement: Placement::Step,
        params: &[
            param("PARAMETERS", Choice(&["FIELD", "TIME INCREMENTATION", "LINE SEARCH", "CONSTRAINTS"]), "which controls the data lines set (CONSTRAINTS is refused as not supported yet)"),
            param("RESET", Flag, "back to the default controls"),
            param("ANALYSIS", Choice(&["DISCONTINUOUS"]), "severely discontinuous behaviour: I_0 = 8 until reset"),
            param("FIELD", Text, "the field of PARAMETERS=FIELD: GLOBAL or DISPLACEMENT (the only field tread solves)"),
        ],
        open_params: false,
        data: "LINE SEARCH: N_ls (blank or 0: off), s_max (1.0), s_min (1e-4), f_s (0.25), eta_ls (0.10). FIELD: R_n (0.005), C_n (0.01), q_0 (refused), q_u (blank: the time average), R_P, epsilon, C_epsilon (refused), epsilon_l (1e-8). TIME INCREMENTATION: I_0 (4), I_R (refused below I_C), I_P (refused below I_C), I_C (16), I_L (8), I_G (4), I_S (refused), I_A (5), I_J, I_T (refused); then D_f (0.25), D_C (refused), D_B (0.75), D_A (0.85), D_S, D_H (refused), D_D (1.5), W_G (refused)",
        doc: "Solution controls of the Newton iterations, in effect until reset (Abaqus Keywords Reference, *CONTROLS); each PARAMETERS group replaces the whole group, blank fields taking the defaults. A value tread cannot honour is refused at its field.",
        support: Support::Model,
        decode: controls,
    },
    KeywordSpec {
        name: "RESTART",
        placement: Placement::Anywhere,
        params: &[
            param("WRITE", Flag, "write restart data"),
            param("READ", Flag, "restart from earlier data"),
            param("FREQUENCY", Int, "write every n increments"),
            param("OVERLAY", Flag, "keep only the last restart state"),
            param("NUMBER INTERVAL", Int, "write at n evenly spaced times"),
            param("STEP", Int, "step to restart from"),
            param("INC", Int, "increment to restart from"),
        ],
        open_params: false,
        data: "none",
        doc: "Restart requests (stored; the solver reports them as not supported yet).",
        support: Support::Model,
        decode: restart,
    },
];

/// Abaqus allows α from −0.5 (HHT-MD) to 0; unconditional stability with the derived β, γ
/// holds for α ∈ [−⅓, 0] (Hilber, Hughes & Taylor 1977).
const ALPHA_MIN: f64 = -0.5;

fn not_supported(cx: &mut Decoder<'_>, span: Span, what: &str, help: &str) {
    cx.emit(
        Diagnostic::error(
            "tread::deck::not_supported",
            format!("not supported yet: {what}"),
        )
        .with_label(span, "tread does not do this yet")
        .with_help(help.to_string()),
    );
}

/// A YES/NO flag: present without value or YES/ON → true.
fn flag_value(b: &Block, key: &str) -> Option<bool> {
    let p = b.param(key)?;
    Some(match &p.value {
        None => true,
        Some(v) => !matches!(v.value_key().as_str(), "NO" | "OFF"),
    })
}

fn step(b: &Block, cx: &mut Decoder<'_>) {
    if let Some(open) = cx.scope.step {
        let first = cx.model.history.steps[open].origin;
        cx.emit(
            Diagnostic::error(
                "tread::deck::step_not_closed",
                "*STEP inside an open step: *END STEP is missing",
            )
            .with_label(b.name.span, "a new step begins here")
            .with_note(first, "the open step began here")
            .with_help("end every step with *END STEP before the next *STEP"),
        );
        cx.model.history.steps[open].end = None;
    }
    if let Some(p) = b.param("PERTURBATION") {
        not_supported(
            cx,
            p.span,
            "*STEP, PERTURBATION (linear perturbation steps)",
            "remove PERTURBATION to run the step as a general (nonlinear) step",
        );
    }
    let previous_nlgeom = cx.model.history.steps.last().is_some_and(|s| s.nlgeom);
    let nlgeom_given = flag_value(b, "NLGEOM");
    let nlgeom = nlgeom_given.unwrap_or(previous_nlgeom);
    let max_increments = match cx.param_int(b, "INC") {
        Some(n) if n < 1 => {
            let span = b.value("INC").map(|v| v.span).unwrap_or(b.span);
            cx.error_at(
                span,
                "tread::deck::bad_parameter_value",
                format!("INC={n}: a step needs at least one increment"),
                "must be 1 or more",
                "INC is the maximum number of increments (default 100)",
            );
            100
        }
        Some(n) => n,
        None => 100,
    };
    let amplitude = cx
        .param_choice(b, "AMPLITUDE")
        .and_then(|a| match a.as_str() {
            "RAMP" => Some(StepAmplitude::Ramp),
            "STEP" => Some(StepAmplitude::Step),
            _ => None,
        });
    let s = Step {
        name: b.value("NAME").map(|v| v.text.clone()),
        nlgeom,
        nlgeom_given,
        max_increments,
        amplitude,
        unsymmetric: b.value("UNSYMM").map(|v| v.value_key() == "YES"),
        origin: b.span,
        ..Step::default()
    };
    cx.model.history.steps.push(s);
    cx.scope.step = Some(cx.model.history.steps.len() - 1);
}

fn end_step(b: &Block, cx: &mut Decoder<'_>) {
    match cx.scope.step.take() {
        Some(i) => {
            cx.model.history.steps[i].end = Some(b.span);
        }
        None => cx.error_at(
            b.name.span,
            "tread::deck::end_step_without_step",
            "*END STEP without *STEP",
            "no step is open here",
            "remove this line, or add the *STEP that begins the step",
        ),
    }
}

/// Record the procedure of the open step; a second one is an error pointing at both.
fn set_procedure(b: &Block, cx: &mut Decoder<'_>, p: Procedure) {
    let Some(i) = cx.scope.step else { return };
    let s = &mut cx.model.history.steps[i];
    if let Some(first) = s.procedure_origin {
        cx.emit(
            Diagnostic::error(
                "tread::deck::two_procedures",
                format!("{}: this step already has a procedure", b.display()),
            )
            .with_label(b.name.span, "second procedure")
            .with_note(first, "first procedure of the step")
            .with_help("a step has one procedure; begin a new *STEP for the next one"),
        );
        return;
    }
    s.procedure = Some(p);
    s.procedure_origin = Some(b.span);
}

/// Fields of the first data line (None if blank or absent).
fn first_line_reals(b: &Block, cx: &mut Decoder<'_>, n: usize) -> (Vec<Option<f64>>, Span) {
    let sources = cx.sources;
    let Some(line) = b.data.first() else {
        return (vec![None; n], b.span);
    };
    let fields = line.fields(sources);
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let v = match fields.get(i) {
            Some(f) if !f.is_blank() => {
                let v = cx.real(Some(f), "time increment data", line.span);
                if let Some(x) = v {
                    if x < 0.0 {
                        cx.error_at(
                            f.span,
                            "tread::deck::negative_time",
                            format!("{x} is negative"),
                            "times and increments are positive",
                            "give the initial increment, time period, minimum and maximum increment as positive numbers",
                        );
                    }
                }
                v.filter(|x| *x > 0.0)
            }
            _ => None,
        };
        out.push(v);
    }
    if b.data.len() > 1 {
        cx.emit(
            Diagnostic::warning(
                "tread::deck::extra_data_lines",
                format!("{}: data lines after the first are ignored", b.display()),
            )
            .with_label(b.data[1].span, "ignored")
            .with_help("the procedure reads one data line"),
        );
    }
    (out, line.span)
}

fn incrementation(b: &Block, cx: &mut Decoder<'_>) -> Incrementation {
    let (v, line) = first_line_reals(b, cx, 4);
    let inc = Incrementation::with_defaults(v[0], v[1], v[2], v[3], b.has("DIRECT"));
    if inc.initial > inc.period {
        cx.emit(
            Diagnostic::warning(
                "tread::deck::increment_exceeds_period",
                format!(
                    "initial increment {} is larger than the time period {}",
                    inc.initial, inc.period
                ),
            )
            .with_label(line, "initial increment, time period, ...")
            .with_help("the first increment is cut to the time period"),
        );
    }
    if inc.min > inc.max {
        cx.error_at(
            line,
            "tread::deck::bad_increment_range",
            format!(
                "minimum increment {} exceeds maximum increment {}",
                inc.min, inc.max
            ),
            "initial, period, minimum, maximum",
            "the third field (minimum increment) must not exceed the fourth (maximum)",
        );
    }
    inc
}

fn static_(b: &Block, cx: &mut Decoder<'_>) {
    if let Some(p) = b.param("SOLVER") {
        // A choice of linear solver changes how, not what, is computed.
        cx.emit(
            Diagnostic::warning(
                "tread::deck::solver_choice_ignored",
                "*STATIC, SOLVER= is ignored: tread solves with its own sparse direct solver",
            )
            .with_label(p.span, "ignored")
            .with_help("remove SOLVER=; the solution does not depend on it"),
        );
    }
    if let Some(p) = b.param("STABILIZE") {
        not_supported(
            cx,
            p.span,
            "*STATIC, STABILIZE",
            "remove STABILIZE, or use *DYNAMIC, APPLICATION=QUASI-STATIC for damping",
        );
    }
    let incrementation = incrementation(b, cx);
    set_procedure(b, cx, Procedure::Static(StaticProcedure { incrementation }));
}

fn dynamic(b: &Block, cx: &mut Decoder<'_>) {
    if b.has("EXPLICIT") {
        // CalculiX: `*DYNAMIC, EXPLICIT` with the implicit data-line layout; the third field
        // is the minimum increment below which mass scaling sets in.
        let (v, _) = first_line_reals(b, cx, 4);
        let period = v[1].unwrap_or(1.0);
        let p = ExplicitDynamic {
            period,
            incrementation: match v[0] {
                Some(dt) if b.has("DIRECT") => ExplicitIncrementation::Direct { increment: dt },
                _ => ExplicitIncrementation::Automatic {
                    element_by_element: false,
                    scale_factor: 1.0,
                    max: v[3],
                },
            },
            min_increment: v[2],
        };
        set_procedure(b, cx, Procedure::ExplicitDynamic(p));
        return;
    }
    let incrementation = incrementation(b, cx);
    let application = cx
        .param_choice(b, "APPLICATION")
        .and_then(|a| match a.as_str() {
            "TRANSIENTFIDELITY" => Some(DynamicApplication::TransientFidelity),
            "MODERATEDISSIPATION" => Some(DynamicApplication::ModerateDissipation),
            "QUASI-STATIC" => Some(DynamicApplication::QuasiStatic),
            _ => None,
        });
    // Abaqus Keywords Reference, *DYNAMIC, APPLICATION: TRANSIENT FIDELITY is "the default
    // for models without contact", MODERATE DISSIPATION "the default for models with
    // contact". *CONTACT PAIR is model data, so every pair is known by now.
    let effective_application =
        application.unwrap_or(if cx.model.interactions.contact_pairs.is_empty() {
            DynamicApplication::TransientFidelity
        } else {
            DynamicApplication::ModerateDissipation
        });
    let alpha = cx.param_real(b, "ALPHA");
    let beta = cx.param_real(b, "BETA");
    let gamma = cx.param_real(b, "GAMMA");
    // TIME INTEGRATOR overrides the application's integrator; ALPHA, BETA and GAMMA
    // override the integrator's constants.
    let backward_euler = match cx.param_choice(b, "TIMEINTEGRATOR").as_deref() {
        Some("BWE") => true,
        Some(_) => false,
        None => effective_application == DynamicApplication::QuasiStatic,
    };
    let moderate = match cx.param_choice(b, "TIMEINTEGRATOR").as_deref() {
        Some("HHT-MD") => true,
        Some(_) => false,
        None => matches!(
            effective_application,
            DynamicApplication::ModerateDissipation | DynamicApplication::QuasiStatic
        ),
    };
    let hht_written = alpha.is_some() || beta.is_some() || gamma.is_some();
    let integrator = if backward_euler && !hht_written {
        TimeIntegrator::BackwardEuler
    } else {
        if backward_euler {
            if let Some(p) = b.param("TIMEINTEGRATOR") {
                cx.error_at(
                    p.span,
                    "tread::deck::bwe_with_hht_constants",
                    "ALPHA, BETA and GAMMA belong to the HHT integrator, not to TIME INTEGRATOR=BWE",
                    "backward Euler",
                    "remove ALPHA/BETA/GAMMA, or choose TIME INTEGRATOR=HHT-TF or HHT-MD",
                );
            }
        }
        let a = alpha.unwrap_or(if moderate { HHT_MD_ALPHA } else { HHT_TF_ALPHA });
        let TimeIntegrator::Hht {
            beta: b0,
            gamma: g0,
            ..
        } = TimeIntegrator::hht(a)
        else {
            unreachable!("hht() builds Hht")
        };
        TimeIntegrator::Hht {
            alpha: a,
            beta: beta.unwrap_or(b0),
            gamma: gamma.unwrap_or(g0),
        }
    };
    if let TimeIntegrator::Hht { alpha, beta, gamma } = integrator {
        let span_of = |k: &str| b.value(k).map(|v| v.span).unwrap_or(b.name.span);
        if !(ALPHA_MIN..=0.0).contains(&alpha) {
            cx.error_at(
                span_of("ALPHA"),
                "tread::deck::bad_hht_alpha",
                format!("ALPHA={alpha} is outside [-0.5, 0]"),
                "HHT α must lie in [-1/3, 0] (down to -0.5 with APPLICATION=MODERATE DISSIPATION)",
                "use ALPHA=-0.05 for slight damping, -1/3 for the most; 0 is Newmark's trapezoidal rule",
            );
        } else if alpha < -1.0 / 3.0 - 1e-12 && b.has("ALPHA") {
            cx.emit(
                Diagnostic::warning(
                    "tread::deck::hht_alpha_below_third",
                    format!("ALPHA={alpha} is below -1/3"),
                )
                .with_label(span_of("ALPHA"), "outside [-1/3, 0]")
                .with_help(
                    "HHT is unconditionally stable and second-order accurate for α in [-1/3, 0]",
                ),
            );
        }
        if gamma < 0.5 || beta < 0.25 * (gamma + 0.5).powi(2) - 1e-9 && b.has("BETA") {
            let span = span_of(if b.has("BETA") { "BETA" } else { "GAMMA" });
            cx.emit(
                Diagnostic::warning(
                    "tread::deck::newmark_unstable",
                    format!("BETA={beta}, GAMMA={gamma} are not unconditionally stable"),
                )
                .with_label(span, "β ≥ (γ + ½)²/4 and γ ≥ ½ needed")
                .with_help("give only ALPHA and let tread derive β = (1-α)²/4, γ = ½ - α"),
            );
        }
    }
    let time_incrementation = match cx.param_choice(b, "INCREMENTATION").as_deref() {
        Some("AGGRESSIVE") => DynamicIncrementation::Aggressive,
        Some(_) => DynamicIncrementation::Conservative,
        None if effective_application == DynamicApplication::TransientFidelity => {
            DynamicIncrementation::Conservative
        }
        None => DynamicIncrementation::Aggressive,
    };
    let no_half_increment_residual =
        b.has("NOHAF") || time_incrementation == DynamicIncrementation::Aggressive;
    let half_increment_tolerance = cx.param_real(b, "HAFTOL");
    if let (Some(p), true) = (b.param("HAFTOL"), no_half_increment_residual) {
        cx.emit(
            Diagnostic::warning(
                "tread::deck::haftol_without_check",
                "HAFTOL has no effect: this step has no half-increment residual check",
            )
            .with_label(p.span, "not used")
            .with_help(
                "NOHAF, or aggressive incrementation (the MODERATE DISSIPATION and QUASI-STATIC \
                 default, and the default with contact), switch the check off: give \
                 APPLICATION=TRANSIENT FIDELITY or INCREMENTATION=CONSERVATIVE to use HAFTOL",
            ),
        );
    }
    if let Some(p) = b.param("HALFINCSCALEFACTOR") {
        not_supported(
            cx,
            p.span,
            "*DYNAMIC, HALFINC SCALE FACTOR",
            "give the half-increment residual tolerance as a force with HAFTOL",
        );
    }
    if let Some(p) = b
        .param("IMPACT")
        .filter(|p| p.value.as_ref().is_some_and(|v| v.value_key() != "NO"))
    {
        not_supported(
            cx,
            p.span,
            "*DYNAMIC, IMPACT=AVERAGE TIME or CURRENT TIME (impact/release velocity corrections)",
            "remove IMPACT or give IMPACT=NO: tread integrates through contact changes, and with \
             conservative incrementation its contact-energy check cuts back increments that miss \
             work at a contact change",
        );
    }
    let initial_acceleration = match b.value("INITIAL") {
        Some(v) => v.value_key() != "NO",
        None => effective_application == DynamicApplication::TransientFidelity,
    };
    let p = ImplicitDynamic {
        incrementation,
        integrator,
        application,
        effective_application,
        time_incrementation,
        half_increment_tolerance,
        no_half_increment_residual,
        initial_acceleration,
    };
    set_procedure(b, cx, Procedure::ImplicitDynamic(p));
}

fn dynamic_explicit(b: &Block, cx: &mut Decoder<'_>) {
    let (v, line) = first_line_reals(b, cx, 4);
    let period = match v[1] {
        Some(t) => t,
        None => {
            cx.error_at(
                line,
                "tread::deck::missing_field",
                "*DYNAMIC EXPLICIT: the time period (second field) is missing",
                "time increment, time period",
                "write e.g. `, 0.01` for a step of 0.01 time units",
            );
            1.0
        }
    };
    let scale_factor = cx.param_real(b, "SCALEFACTOR").unwrap_or(1.0);
    let incrementation = if b.has("DIRECTUSERCONTROL") {
        match v[0] {
            Some(dt) => ExplicitIncrementation::Direct { increment: dt },
            None => {
                cx.error_at(
                    line,
                    "tread::deck::missing_field",
                    "DIRECT USER CONTROL needs the time increment (first field)",
                    "time increment missing",
                    "write the increment first: `1e-6, 0.01`",
                );
                ExplicitIncrementation::Fixed { scale_factor }
            }
        }
    } else if b.has("FIXEDTIMEINCREMENTATION") {
        ExplicitIncrementation::Fixed { scale_factor }
    } else {
        ExplicitIncrementation::Automatic {
            element_by_element: b.has("ELEMENTBYELEMENT"),
            scale_factor,
            max: v[3],
        }
    };
    set_procedure(
        b,
        cx,
        Procedure::ExplicitDynamic(ExplicitDynamic {
            period,
            incrementation,
            min_increment: None,
        }),
    );
}

fn bulk_viscosity(b: &Block, cx: &mut Decoder<'_>) {
    let sources = cx.sources;
    let f = b
        .data
        .first()
        .map(|l| l.fields(sources))
        .unwrap_or_default();
    let d = BulkViscosity::default();
    let bv = BulkViscosity {
        linear: cx.real_or(f.first(), "linear bulk viscosity", d.linear),
        quadratic: cx.real_or(f.get(1), "quadratic bulk viscosity", d.quadratic),
        origin: b.span,
    };
    match cx.scope.step {
        Some(i) => cx.model.history.steps[i].bulk_viscosity = Some(bv),
        // Model data: the default of every step that gives none.
        None => cx.model.history.bulk_viscosity = Some(bv),
    }
}

fn scaling_type(b: &Block) -> Option<MassScalingType> {
    b.value("TYPE").and_then(|v| match v.value_key().as_str() {
        "BELOWMIN" => Some(MassScalingType::BelowMin),
        "UNIFORM" => Some(MassScalingType::Uniform),
        "SETEQUALDT" => Some(MassScalingType::SetEqualDt),
        _ => None,
    })
}

fn mass_scaling(b: &Block, cx: &mut Decoder<'_>, variable: bool) -> MassScaling {
    let elset = b
        .value("ELSET")
        .cloned()
        .and_then(|v| super::mesh::resolve_set_param(cx, &v, false));
    MassScaling {
        variable,
        factor: cx.param_real(b, "FACTOR"),
        target_increment: cx.param_real(b, "DT"),
        kind: scaling_type(b),
        elset,
        frequency: cx.param_int_at_least(
            b,
            "FREQUENCY",
            1,
            "FREQUENCY",
            "write FREQUENCY=n to rescale every n-th increment",
        ),
        number_interval: cx.param_int_at_least(
            b,
            "NUMBERINTERVAL",
            1,
            "NUMBER INTERVAL",
            "write NUMBER INTERVAL=n to rescale at n evenly spaced times",
        ),
        origin: b.span,
    }
}

fn fixed_mass_scaling(b: &Block, cx: &mut Decoder<'_>) {
    if !b.has("FACTOR") && !b.has("DT") {
        cx.error_at(
            b.name.span,
            "tread::deck::missing_parameter",
            "*FIXED MASS SCALING needs FACTOR= or DT=",
            "nothing to scale by",
            "give FACTOR=f to scale the mass by f, or DT=Δt with TYPE= to reach a stable increment",
        );
    }
    let m = mass_scaling(b, cx, false);
    match cx.scope.step {
        Some(i) => cx.model.history.steps[i].mass_scaling.push(m),
        None => cx.model.history.mass_scaling.push(m),
    }
}

fn variable_mass_scaling(b: &Block, cx: &mut Decoder<'_>) {
    let m = mass_scaling(b, cx, true);
    if let Some(i) = cx.scope.step {
        cx.model.history.steps[i].mass_scaling.push(m);
    }
}

fn solution_technique(b: &Block, cx: &mut Decoder<'_>) {
    let Some(step) = cx.scope.step else {
        return;
    };
    let kind = cx
        .param_choice(b, "TYPE")
        .unwrap_or_else(|| "FULLNEWTON".into());
    let reform = b
        .value("REFORMKERNEL")
        .map(|v| (v.span, cx.param_int(b, "REFORMKERNEL")));
    let technique = match kind.as_str() {
        "QUASI-NEWTON" => {
            let reform_kernel = match reform {
                None => DEFAULT_REFORM_KERNEL,
                Some((_, Some(n))) if (1..=i64::from(u32::MAX)).contains(&n) => n as u32,
                Some((span, _)) => {
                    cx.emit(
                        Diagnostic::error(
                            "tread::deck::bad_value",
                            "REFORM KERNEL must be a whole number of iterations, at least 1",
                        )
                        .with_label(span, "here")
                        .with_help("leave it out for Abaqus's default of 8"),
                    );
                    return;
                }
            };
            SolutionTechnique::QuasiNewton {
                reform_kernel,
                origin: b.span,
            }
        }
        "SEPARATED" => {
            not_supported(
                cx,
                b.span,
                "*SOLUTION TECHNIQUE, TYPE=SEPARATED",
                "use TYPE=FULL NEWTON or TYPE=QUASI-NEWTON",
            );
            return;
        }
        _ => SolutionTechnique::FullNewton { origin: b.span },
    };
    cx.model.history.steps[step].solution_technique = Some(technique);
}

/// `*CONTROLS`: RESET, ANALYSIS=DISCONTINUOUS and PARAMETERS=LINE SEARCH, FIELD and TIME
/// INCREMENTATION (the fields tread executes; the others are refused at their field);
/// PARAMETERS=CONSTRAINTS is refused.
fn controls(b: &Block, cx: &mut Decoder<'_>) {
    let Some(step) = cx.scope.step else {
        return;
    };
    let parameters = cx.param_choice(b, "PARAMETERS").map(|p| p.replace(' ', ""));
    let exclusive = [b.has("RESET"), parameters.is_some(), b.has("ANALYSIS")];
    if exclusive.iter().filter(|&&x| x).count() > 1 {
        cx.error_at(
            b.span,
            "tread::deck::exclusive_parameters",
            "*CONTROLS takes one of RESET, PARAMETERS and ANALYSIS",
            "more than one given",
            "write one *CONTROLS line for each: e.g. *CONTROLS, RESET, then *CONTROLS, PARAMETERS=... for new values",
        );
        return;
    }
    if b.has("FIELD") && parameters.as_deref() != Some("FIELD") {
        cx.error_at(
            b.span,
            "tread::deck::bad_parameter",
            "FIELD= goes with PARAMETERS=FIELD only",
            "FIELD given here",
            "remove FIELD=, or write PARAMETERS=FIELD",
        );
        return;
    }
    let change = if b.has("RESET") {
        ControlsChange::Reset { origin: b.span }
    } else if b.has("ANALYSIS") {
        ControlsChange::Discontinuous { origin: b.span }
    } else {
        match parameters.as_deref() {
            Some("LINESEARCH") => match line_search_line(b, cx) {
                Some(settings) => ControlsChange::LineSearch {
                    settings,
                    origin: b.span,
                },
                None => return,
            },
            Some("FIELD") => match field_controls(b, cx) {
                Some(settings) => ControlsChange::Field {
                    settings,
                    origin: b.span,
                },
                None => return,
            },
            Some("TIMEINCREMENTATION") => match time_incrementation_controls(b, cx) {
                Some(settings) => ControlsChange::TimeIncrementation {
                    settings,
                    origin: b.span,
                },
                None => return,
            },
            Some(_) => {
                not_supported(
                    cx,
                    b.span,
                    "*CONTROLS, PARAMETERS=CONSTRAINTS",
                    "leave it out: tread eliminates *EQUATION, *MPC and tie constraints exactly, so there is no constraint tolerance to set",
                );
                return;
            }
            None => {
                cx.error_at(
                    b.span,
                    "tread::deck::missing_parameter",
                    "*CONTROLS needs PARAMETERS=, ANALYSIS= or RESET",
                    "none of them",
                    "write *CONTROLS, PARAMETERS=LINE SEARCH with a data line, or *CONTROLS, RESET",
                );
                return;
            }
        }
    };
    cx.model.history.steps[step].controls.push(change);
}

/// One field of a `*CONTROLS` data line: its symbol in the Keywords Reference, and why tread
/// refuses a value there (None: executed).
type ControlsField = (&'static str, Option<&'static str>);

const NO_RATE_CHECK: &str = "tread makes no logarithmic rate-of-convergence check (it cuts back at I_C or when the residual grows twice after I_0); an I_R of at least I_C, which never acts, is accepted";
const NO_ALTERNATE_RESIDUAL: &str = "tread has no alternate residual criterion R_P; an I_P of at least I_C, which never acts, is accepted";
const NO_SEVERE_COUNT: &str =
    "tread does not count severe-discontinuity iterations apart from the others";
const NO_ACCURACY_GROWTH: &str =
    "tread's growth of the increment after accurate dynamic increments has no such parameter";

/// `*CONTROLS, PARAMETERS=TIME INCREMENTATION`: first data line I_0, I_R, I_P, I_C, I_L,
/// I_G, I_S, I_A, I_J, I_T; second D_f, D_C, D_B, D_A, D_S, D_H, D_D, W_G (Abaqus Keywords
/// Reference, *CONTROLS; CalculiX reads the same layout).
const TIME_INCREMENTATION_FIELDS: [&[ControlsField]; 2] = [
    &[
        ("I_0", None),
        ("I_R", Some(NO_RATE_CHECK)),
        ("I_P", Some(NO_ALTERNATE_RESIDUAL)),
        ("I_C", None),
        ("I_L", None),
        ("I_G", None),
        ("I_S", Some(NO_SEVERE_COUNT)),
        ("I_A", None),
        ("I_J", Some(NO_SEVERE_COUNT)),
        ("I_T", Some(NO_ACCURACY_GROWTH)),
    ],
    &[
        ("D_f", None),
        ("D_C", Some("tread cuts back by D_f at the iteration limit and has no rate-of-convergence check")),
        ("D_B", None),
        ("D_A", None),
        ("D_S", Some(NO_ACCURACY_GROWTH)),
        ("D_H", Some(NO_ACCURACY_GROWTH)),
        ("D_D", None),
        ("W_G", Some("tread has no weight for the growth of the increment")),
    ],
];

/// `*CONTROLS, PARAMETERS=FIELD`: first data line R_n, C_n, q_0, q_u, R_P, ε, C_ε, ε_ℓ
/// (Abaqus Keywords Reference, *CONTROLS).
const FIELD_FIELDS: [&[ControlsField]; 1] = [&[
    ("R_n", None),
    ("C_n", None),
    ("q_0", Some("tread starts the time average q-tilde of every step afresh; give q_u to fix the force scale instead")),
    ("q_u", None),
    ("R_P", Some(NO_ALTERNATE_RESIDUAL)),
    ("epsilon", Some("tread's zero-force test is an exactly zero force scale")),
    ("C_epsilon", Some("tread's zero-force test is an exactly zero force scale")),
    ("epsilon_l", None),
]];

/// The data lines of a `*CONTROLS` block laid out as `layout`: every field that is not blank,
/// by (line, position), after refusing values where tread cannot honour them (and lines or
/// fields beyond the layout). None after a diagnostic (`missing_help` when there is no data
/// line at all).
fn controls_fields(
    b: &Block,
    cx: &mut Decoder<'_>,
    what: &str,
    layout: &[&[ControlsField]],
    missing_help: &str,
) -> Option<ControlsLines> {
    if b.data.is_empty() {
        cx.error_at(
            b.span,
            "tread::deck::missing_data",
            format!("{what} needs a data line"),
            "no data line",
            missing_help,
        );
        return None;
    }
    let sources = cx.sources;
    let mut lines = Vec::new();
    let mut refused = false;
    for (li, line) in b.data.iter().enumerate() {
        let fields = line.fields(sources);
        let Some(table) = layout.get(li) else {
            not_supported(
                cx,
                line.span,
                &format!("{what}: data line {}", li + 1),
                &format!(
                    "tread reads {} data line(s) here; remove this one",
                    layout.len()
                ),
            );
            return None;
        };
        let mut kept = Vec::new();
        for (k, f) in fields.into_iter().enumerate() {
            if f.is_blank() {
                kept.push(None);
                continue;
            }
            match table.get(k) {
                None => {
                    not_supported(
                        cx,
                        f.span,
                        &format!("{what}: field {} of data line {}", k + 1, li + 1),
                        "leave it blank: tread does not execute it",
                    );
                    refused = true;
                }
                Some((_, None)) => {}
                Some((symbol, Some(why))) if !matches!(*symbol, "I_R" | "I_P") => {
                    not_supported(
                        cx,
                        f.span,
                        &format!("{what}: {symbol}"),
                        &format!("leave it blank: {why}"),
                    );
                    refused = true;
                }
                // I_R and I_P are checked against I_C by the caller.
                Some(_) => {}
            }
            kept.push(Some((f.text.to_string(), f.span)));
        }
        lines.push(kept);
    }
    (!refused).then_some(lines)
}

/// The non-blank fields of a `*CONTROLS` block's data lines (text, span), by line and
/// position.
type ControlsLines = Vec<Vec<Option<(String, Span)>>>;

/// A field of `lines` by (line, position).
fn control_field(
    lines: &ControlsLines,
    line: usize,
    k: usize,
) -> Option<crate::deck::block::Field<'_>> {
    let (text, span) = lines.get(line)?.get(k)?.as_ref()?;
    Some(crate::deck::block::Field { text, span: *span })
}

/// The first data line of `*CONTROLS, PARAMETERS=FIELD` over tread's defaults; None after a
/// diagnostic.
fn field_controls(b: &Block, cx: &mut Decoder<'_>) -> Option<crate::solve::newton::FieldControls> {
    const WHAT: &str = "*CONTROLS, PARAMETERS=FIELD";
    if let Some(field) = b.value("FIELD") {
        let key = field.value_key();
        if key != "DISPLACEMENT" && key != "GLOBAL" {
            not_supported(
                cx,
                field.span,
                &format!("{WHAT}, FIELD={}", field.text),
                "tread solves the displacement field only: leave FIELD= out, or write FIELD=DISPLACEMENT",
            );
            return None;
        }
    }
    let lines = controls_fields(
        b,
        cx,
        WHAT,
        &FIELD_FIELDS,
        "write R_n first, e.g. `0.005` (blank fields keep the defaults: R_n 0.005, C_n 0.01, q_u the time average, epsilon_l 1e-8)",
    )?;
    let defaults = crate::solve::newton::FieldControls::default();
    let at = |k: usize| control_field(&lines, 0, k);
    let residual_ratio = cx.real_or(at(0).as_ref(), "R_n", defaults.residual_ratio);
    let correction_ratio = cx.real_or(at(1).as_ref(), "C_n", defaults.correction_ratio);
    let average_force = at(3).map(|f| cx.real_or(Some(&f), "q_u", 0.0));
    let linear_ratio = cx.real_or(at(7).as_ref(), "epsilon_l", defaults.linear_ratio);
    let mut ok = true;
    let mut positive = |cx: &mut Decoder<'_>, k: usize, value: f64, symbol: &str, help: &str| {
        if let Some(f) = at(k) {
            if !(value > 0.0 && value.is_finite()) {
                cx.emit(
                    Diagnostic::error(
                        "tread::deck::bad_value",
                        format!("{symbol} must be a positive number"),
                    )
                    .with_label(f.span, "here")
                    .with_help(help.to_string()),
                );
                ok = false;
            }
        }
    };
    positive(
        cx,
        0,
        residual_ratio,
        "R_n",
        "the largest residual over the average force for convergence; Abaqus's default is 0.005",
    );
    positive(
        cx,
        1,
        correction_ratio,
        "C_n",
        "the largest correction over the largest displacement increment; Abaqus's default is 0.01",
    );
    positive(cx, 3, average_force.unwrap_or(1.0), "q_u", "the force magnitude that replaces the time average in the residual test, in the model's force units");
    positive(cx, 7, linear_ratio, "epsilon_l", "the residual ratio below which an increment is converged whatever the correction; Abaqus's default is 1e-8");
    if ok && linear_ratio > residual_ratio {
        if let Some(f) = at(7) {
            cx.emit(
                Diagnostic::error(
                    "tread::deck::bad_value",
                    format!("epsilon_l ({linear_ratio:e}) must not exceed R_n ({residual_ratio:e})"),
                )
                .with_label(f.span, "here")
                .with_help("epsilon_l accepts a residual without looking at the correction: it is the tighter of the two ratios"),
            );
            ok = false;
        }
    }
    ok.then_some(crate::solve::newton::FieldControls {
        residual_ratio,
        correction_ratio,
        average_force,
        linear_ratio,
    })
}

/// The two data lines of `*CONTROLS, PARAMETERS=TIME INCREMENTATION` over tread's defaults;
/// None after a diagnostic.
fn time_incrementation_controls(
    b: &Block,
    cx: &mut Decoder<'_>,
) -> Option<crate::solve::newton::TimeIncrementationControls> {
    const WHAT: &str = "*CONTROLS, PARAMETERS=TIME INCREMENTATION";
    let lines = controls_fields(
        b,
        cx,
        WHAT,
        &TIME_INCREMENTATION_FIELDS,
        "write I_0, I_R, I_P, I_C, I_L, I_G, I_S, I_A on the first line and D_f, D_C, D_B, D_A, D_S, D_H, D_D on the second (blank fields keep the defaults)",
    )?;
    let d = crate::solve::newton::TimeIncrementationControls::default();
    let at = |line: usize, k: usize| control_field(&lines, line, k);
    let mut ok = true;
    // Whole numbers of iterations or cut-backs, at least `min`.
    let mut count = |cx: &mut Decoder<'_>, k: usize, symbol: &str, default: u32, min: u32| -> u32 {
        let value = cx.int_or(at(0, k).as_ref(), symbol, i64::from(default));
        if (i64::from(min)..=i64::from(u32::MAX)).contains(&value) {
            value as u32
        } else {
            if let Some(f) = at(0, k) {
                cx.emit(
                    Diagnostic::error(
                        "tread::deck::bad_value",
                        format!("{symbol} must be a whole number, at least {min}"),
                    )
                    .with_label(f.span, "here")
                    .with_help(format!("leave it blank for tread's default of {default}")),
                );
            }
            ok = false;
            default
        }
    };
    let divergence_check_iterations = count(cx, 0, "I_0", d.divergence_check_iterations, 3);
    let iteration_limit = count(cx, 3, "I_C", d.iteration_limit, 1);
    let hard_increment_iterations = count(cx, 4, "I_L", d.hard_increment_iterations, 1);
    let easy_increment_iterations = count(cx, 5, "I_G", d.easy_increment_iterations, 1);
    let cutbacks = count(cx, 7, "I_A", d.cutbacks, 1);
    // I_R and I_P are honoured when their checks never act: at or beyond the iteration limit.
    for (k, symbol, why) in [(1, "I_R", NO_RATE_CHECK), (2, "I_P", NO_ALTERNATE_RESIDUAL)] {
        let Some(f) = at(0, k) else { continue };
        let value = cx.int_or(Some(&f), symbol, i64::MAX);
        if value < i64::from(iteration_limit) {
            not_supported(
                cx,
                f.span,
                &format!("{WHAT}: {symbol} = {value} below I_C = {iteration_limit}"),
                &format!("leave it blank or give at least I_C: {why}"),
            );
            ok = false;
        }
    }
    let mut factor = |cx: &mut Decoder<'_>,
                      k: usize,
                      symbol: &str,
                      default: f64,
                      range: (f64, f64, bool),
                      help: &str|
     -> f64 {
        let value = cx.real_or(at(1, k).as_ref(), symbol, default);
        let (low, high, high_included) = range;
        let inside = value > low && (value < high || (high_included && value == high));
        if !inside {
            if let Some(f) = at(1, k) {
                cx.emit(
                    Diagnostic::error(
                        "tread::deck::bad_value",
                        format!("{symbol} = {value} is out of range"),
                    )
                    .with_label(f.span, "here")
                    .with_help(help.to_string()),
                );
            }
            ok = false;
        }
        value
    };
    let cutback_factor = factor(
        cx,
        0,
        "D_f",
        d.cutback_factor,
        (0.0, 1.0, false),
        "the cut-back factor lies between 0 and 1; Abaqus's default is 0.25",
    );
    let hard_increment_factor = factor(
        cx,
        2,
        "D_B",
        d.hard_increment_factor,
        (0.0, 1.0, true),
        "the reduction after a hard increment lies in (0, 1]; Abaqus's default is 0.75",
    );
    let accuracy_factor = factor(
        cx,
        3,
        "D_A",
        d.accuracy_factor,
        (0.0, 1.0, false),
        "the accuracy cut-back target lies between 0 and 1; Abaqus's default is 0.85",
    );
    let growth_factor = factor(
        cx,
        6,
        "D_D",
        d.growth_factor,
        (1.0, f64::INFINITY, false),
        "the growth factor is larger than 1; Abaqus's default is 1.5",
    );
    ok.then_some(crate::solve::newton::TimeIncrementationControls {
        divergence_check_iterations,
        iteration_limit,
        hard_increment_iterations,
        easy_increment_iterations,
        cutbacks,
        cutback_factor,
        hard_increment_factor,
        accuracy_factor,
        growth_factor,
    })
}

/// The data line of `*CONTROLS, PARAMETERS=LINE SEARCH`: N_ls, s_max, s_min, f_s, η_ls
/// (blank fields keep Abaqus's defaults); None after a diagnostic.
fn line_search_line(
    b: &Block,
    cx: &mut Decoder<'_>,
) -> Option<crate::solve::line_search::LineSearchSettings> {
    let defaults = crate::solve::line_search::LineSearchSettings::default();
    let Some(line) = b.data.first() else {
        cx.error_at(
            b.span,
            "tread::deck::missing_data",
            "*CONTROLS, PARAMETERS=LINE SEARCH needs a data line",
            "no data line",
            "write the maximum number of line search iterations first, e.g. `5` (Abaqus's defaults for the rest: 1.0, 1e-4, 0.25, 0.10)",
        );
        return None;
    };
    let sources = cx.sources;
    let fields = line.fields(sources);
    if fields.len() > 5 || b.data.len() > 1 {
        cx.error_at(
            line.span,
            "tread::deck::extra_data",
            "*CONTROLS, PARAMETERS=LINE SEARCH takes one data line of five fields",
            "N_ls, s_max, s_min, f_s, eta_ls",
            "remove the extra fields or lines",
        );
        return None;
    }
    let n = cx.int_or(fields.first(), "N_ls", 0);
    let s_max = cx.real_or(fields.get(1), "s_max", defaults.s_max);
    let s_min = cx.real_or(fields.get(2), "s_min", defaults.s_min);
    let f_s = cx.real_or(fields.get(3), "f_s", defaults.residual_factor);
    let eta = cx.real_or(fields.get(4), "eta_ls", defaults.scale_change);
    let bad = |cx: &mut Decoder<'_>, k: usize, msg: &str, help: &str| {
        let span = fields.get(k).map_or(line.span, |f| f.span);
        cx.error_at(
            span,
            "tread::deck::bad_value",
            msg.to_string(),
            "here",
            help,
        );
    };
    if !(0..=i64::from(u32::MAX)).contains(&n) {
        bad(
            cx,
            0,
            "N_ls must be a whole number, at least 0",
            "0 switches the line search off; 5 is Abaqus's quasi-Newton default",
        );
        return None;
    }
    if !(s_min > 0.0 && s_min <= s_max) {
        bad(
            cx,
            2,
            "the scale limits need 0 < s_min <= s_max",
            "Abaqus's defaults are s_max = 1.0, s_min = 1e-4",
        );
        return None;
    }
    if !(f_s > 0.0 && f_s < 1.0) {
        bad(cx, 3, "f_s must lie between 0 and 1", "the search ends when the residual along the correction has fallen to f_s of its start; Abaqus's default is 0.25");
        return None;
    }
    if !(eta > 0.0 && eta < 1.0) {
        bad(cx, 4, "eta_ls must lie between 0 and 1", "the search ends when the scale would change by less than eta_ls of itself; Abaqus's default is 0.10");
        return None;
    }
    Some(crate::solve::line_search::LineSearchSettings {
        max_iterations: n as u32,
        s_max,
        s_min,
        residual_factor: f_s,
        scale_change: eta,
    })
}

fn restart(b: &Block, cx: &mut Decoder<'_>) {
    if !b.has("WRITE") && !b.has("READ") {
        cx.error_at(
            b.name.span,
            "tread::deck::missing_parameter",
            "*RESTART needs WRITE or READ",
            "neither WRITE nor READ",
            "write *RESTART, WRITE, FREQUENCY=n to save restart data",
        );
    }
    if b.has("READ") {
        // The model itself comes from the restart file: nothing after this can be checked.
        cx.error_at(
            b.value("READ").map(|v| v.span).unwrap_or(b.name.span),
            "tread::deck::not_supported",
            "not supported: *RESTART, READ",
            "tread cannot read restart files yet",
            "run the analysis from its original deck",
        );
    }
    let r = Restart {
        write: b.has("WRITE"),
        read: b.has("READ"),
        frequency: cx.param_int(b, "FREQUENCY"),
        origin: b.span,
    };
    cx.model.history.restarts.push(r);
}

/// Keys of Abaqus/CalculiX procedure keywords tread does not read yet (registry
/// `NOT_YET_SUPPORTED`): a step holding one is not also reported as having no procedure.
const UNSUPPORTED_PROCEDURES: &[&str] = &[
    "FREQUENCY",
    "BUCKLE",
    "HEATTRANSFER",
    "MODALDYNAMIC",
    "STEADYSTATEDYNAMICS",
    "COMPLEXFREQUENCY",
    "COUPLEDTEMPERATURE-DISPLACEMENT",
    "UNCOUPLEDTEMPERATURE-DISPLACEMENT",
    "COUPLEDTEMPERATUREDISPLACEMENT",
    "UNCOUPLEDTEMPERATUREDISPLACEMENT",
    "VISCO",
    "CFD",
    "GREEN",
    "SENSITIVITY",
    "ELECTROMAGNETICS",
    "SUBSTRUCTUREGENERATE",
    "MATRIXASSEMBLE",
    "STATICPERTURBATION",
    "CRACKPROPAGATION",
    "NOANALYSIS",
    "FEASIBLEDIRECTION",
    "ROBUSTNESS",
];

/// Cross-reference checks of this family, after every block is decoded.
pub fn validate(cx: &mut Decoder<'_>) {
    if let Some(i) = cx.scope.step.take() {
        let origin = cx.model.history.steps[i].origin;
        cx.error_at(
            origin,
            "tread::deck::step_not_ended",
            "the deck ends inside a step: *END STEP is missing",
            "this step is never ended",
            "add *END STEP after the step's history data",
        );
    }
    // Steps whose procedure is a keyword tread does not read yet were reported already.
    let mut unsupported_procedure = vec![false; cx.model.history.steps.len()];
    let mut current: Option<usize> = None;
    let mut count = 0usize;
    for b in &cx.deck.blocks {
        match b.key.as_str() {
            "STEP" => {
                current = Some(count);
                count += 1;
            }
            "ENDSTEP" => current = None,
            k if UNSUPPORTED_PROCEDURES.contains(&k) => {
                if let Some(slot) = current.and_then(|i| unsupported_procedure.get_mut(i)) {
                    *slot = true;
                }
            }
            _ => {}
        }
    }
    let missing: Vec<(usize, Span)> = cx
        .model
        .history
        .steps
        .iter()
        .enumerate()
        .filter(|(i, s)| s.procedure.is_none() && !unsupported_procedure[*i])
        .map(|(i, s)| (i, s.origin))
        .collect();
    for (i, span) in missing {
        let name = cx.model.history.steps[i].display_name(i);
        cx.error_at(
            span,
            "tread::deck::step_without_procedure",
            format!("step {name} has no procedure"),
            "no *STATIC, *DYNAMIC or *DYNAMIC EXPLICIT in this step",
            "add a procedure keyword (e.g. *STATIC) directly after *STEP",
        );
    }
}

#[cfg(test)]
mod tests {
    //! Requirement: steps and procedures decode with Abaqus data lines and defaults, and
    //! every misuse of *STEP/*END STEP is reported with its code.
    use crate::model::step::*;
    use std::path::Path;

    const MESH: &str = "*NODE, NSET=ALL\n1, 0, 0, 0\n2, 1, 0, 0\n";

    fn load(text: &str) -> (crate::Model, Vec<&'static str>) {
        let deck = format!("{MESH}{text}");
        let (_, model, diags) =
            crate::load_text(Path::new("t.inp"), &deck, &crate::ReadOptions::default());
        let codes = diags.diagnostics.iter().map(|d| d.code).collect();
        (model, codes)
    }

    #[test]
    fn calculix_step_line_and_static_defaults() {
        let (m, codes) = load("*STEP,NLGEOM,INC=100\n*STATIC\n0.1,1.\n*END STEP\n");
        assert!(codes.is_empty(), "{codes:?}");
        let s = &m.history.steps[0];
        assert!(s.nlgeom);
        assert_eq!(s.max_increments, 100);
        let Some(Procedure::Static(p)) = s.procedure else {
            panic!()
        };
        assert_eq!(p.incrementation.initial, 0.1);
        assert_eq!(p.incrementation.period, 1.0);
        assert_eq!(p.incrementation.min, 1e-5);
        assert_eq!(p.incrementation.max, 1.0);
        assert_eq!(s.effective_amplitude(), StepAmplitude::Ramp);
    }

    #[test]
    fn hht_alpha_only_derives_beta_gamma() {
        let (m, codes) = load("*STEP, NLGEOM=NO\n*DYNAMIC, ALPHA=-0.1\n0.01, 2.\n*END STEP\n");
        assert!(codes.is_empty(), "{codes:?}");
        let Some(Procedure::ImplicitDynamic(p)) = m.history.steps[0].procedure else {
            panic!()
        };
        let TimeIntegrator::Hht { alpha, beta, gamma } = p.integrator else {
            panic!()
        };
        assert_eq!(alpha, -0.1);
        assert!((beta - 1.1f64.powi(2) / 4.0).abs() < 1e-15);
        assert!((gamma - 0.6).abs() < 1e-15);
        assert!(!m.history.steps[0].nlgeom);
        assert_eq!(
            m.history.steps[0].effective_amplitude(),
            StepAmplitude::Step
        );
    }

    #[test]
    fn application_defaults() {
        let (m, _) = load("*STEP\n*DYNAMIC, APPLICATION=MODERATE DISSIPATION\n0.01, 1.\n*END STEP\n*STEP\n*DYNAMIC\n0.01,1.\n*END STEP\n*STEP\n*DYNAMIC, APPLICATION=QUASI-STATIC\n0.1,1.\n*END STEP\n");
        let Some(Procedure::ImplicitDynamic(md)) = m.history.steps[0].procedure else {
            panic!()
        };
        let TimeIntegrator::Hht { alpha, beta, gamma } = md.integrator else {
            panic!()
        };
        assert_eq!(alpha, -0.41421);
        assert!((beta - 0.5).abs() < 1e-4 && (gamma - 0.91421).abs() < 1e-9);
        let Some(Procedure::ImplicitDynamic(tf)) = m.history.steps[1].procedure else {
            panic!()
        };
        let TimeIntegrator::Hht { alpha, beta, gamma } = tf.integrator else {
            panic!()
        };
        assert_eq!((alpha, gamma), (-0.05, 0.55));
        assert!((beta - 0.275625).abs() < 1e-12);
        let Some(Procedure::ImplicitDynamic(qs)) = m.history.steps[2].procedure else {
            panic!()
        };
        assert_eq!(qs.integrator, TimeIntegrator::BackwardEuler);
    }

    /// Requirement (Abaqus Keywords Reference, *DYNAMIC): without APPLICATION= a model with
    /// contact pairs takes the MODERATE DISSIPATION defaults (HHT-MD, aggressive
    /// incrementation with NOHAF, no initial-acceleration computation), one without takes
    /// TRANSIENT FIDELITY; QUASI-STATIC ramps loads by default.
    #[test]
    fn application_follows_contact_and_sets_incrementation() {
        let contact =
            "*NSET, NSET=N\n1\n*SURFACE, NAME=S, TYPE=NODE\nN\n*SURFACE, NAME=M, TYPE=NODE\nN\n\
             *SURFACE INTERACTION, NAME=I\n*CONTACT PAIR, INTERACTION=I\nS, M\n";
        let steps = "*STEP\n*DYNAMIC, HAFTOL=1.\n0.01, 1.\n*END STEP\n";
        let (m, codes) = load(&format!("{contact}{steps}"));
        let Some(Procedure::ImplicitDynamic(p)) = m.history.steps[0].procedure else {
            panic!()
        };
        assert_eq!(p.application, None);
        assert_eq!(
            p.effective_application,
            DynamicApplication::ModerateDissipation
        );
        assert_eq!(p.time_incrementation, DynamicIncrementation::Aggressive);
        assert!(p.no_half_increment_residual && !p.initial_acceleration);
        assert_eq!(p.effective_half_increment_tolerance(), None);
        assert!(matches!(p.integrator, TimeIntegrator::Hht { alpha, .. } if alpha == -0.41421));
        assert!(
            codes.contains(&"tread::deck::haftol_without_check"),
            "{codes:?}"
        );

        let (m, codes) = load(steps);
        let Some(Procedure::ImplicitDynamic(p)) = m.history.steps[0].procedure else {
            panic!()
        };
        assert_eq!(
            p.effective_application,
            DynamicApplication::TransientFidelity
        );
        assert_eq!(p.time_incrementation, DynamicIncrementation::Conservative);
        assert!(p.initial_acceleration && p.checks_accuracy());
        assert_eq!(p.effective_half_increment_tolerance(), Some(1.0));
        assert!(codes.is_empty(), "{codes:?}");

        // Written parameters override the application's choices.
        let (m, codes) = load(&format!(
            "{contact}*STEP\n*DYNAMIC, INCREMENTATION=CONSERVATIVE, INITIAL=YES, TIME INTEGRATOR=HHT-TF, HAFTOL=2.\n0.01, 1.\n*END STEP\n\
             *STEP\n*DYNAMIC, TIME INTEGRATOR=BWE, NOHAF, HAFTOL=2.\n0.01, 1.\n*END STEP\n"
        ));
        let Some(Procedure::ImplicitDynamic(p)) = m.history.steps[0].procedure else {
            panic!()
        };
        assert!(p.checks_accuracy() && p.initial_acceleration);
        assert_eq!(p.effective_half_increment_tolerance(), Some(2.0));
        assert!(matches!(p.integrator, TimeIntegrator::Hht { alpha, .. } if alpha == -0.05));
        let Some(Procedure::ImplicitDynamic(p)) = m.history.steps[1].procedure else {
            panic!()
        };
        assert_eq!(p.integrator, TimeIntegrator::BackwardEuler);
        assert_eq!(p.effective_half_increment_tolerance(), None);
        assert_eq!(codes, ["tread::deck::haftol_without_check"]);

        let (m, _) = load("*STEP\n*DYNAMIC, APPLICATION=QUASI-STATIC\n0.1, 1.\n*END STEP\n*STEP\n*DYNAMIC\n0.1, 1.\n*END STEP\n");
        assert_eq!(
            m.history.steps[0].effective_amplitude(),
            StepAmplitude::Ramp
        );
        assert_eq!(
            m.history.steps[1].effective_amplitude(),
            StepAmplitude::Step
        );
    }

    #[test]
    fn impact_corrections_and_halfinc_scale_factor_are_refused() {
        let (_, codes) = load("*STEP\n*DYNAMIC, IMPACT=AVERAGE TIME, HALFINC SCALE FACTOR=1000\n0.01, 1.\n*END STEP\n");
        assert_eq!(
            codes,
            ["tread::deck::not_supported", "tread::deck::not_supported"]
        );
        let (_, codes) = load("*STEP\n*DYNAMIC, IMPACT=NO\n0.01, 1.\n*END STEP\n");
        assert!(codes.is_empty(), "{codes:?}");
        let (_, codes) =
            load("*STEP\n*DYNAMIC, TIME INTEGRATOR=BWE, ALPHA=-0.1\n0.01, 1.\n*END STEP\n");
        assert!(
            codes.contains(&"tread::deck::bwe_with_hht_constants"),
            "{codes:?}"
        );
    }

    #[test]
    fn bad_alpha_is_an_error() {
        let (_, codes) = load("*STEP\n*DYNAMIC, ALPHA=0.2\n0.01, 1.\n*END STEP\n");
        assert!(codes.contains(&"tread::deck::bad_hht_alpha"), "{codes:?}");
    }

    #[test]
    fn explicit_spellings() {
        let (m, codes) = load("*STEP\n*DYNAMIC, EXPLICIT\n1.E-6,1.E-5,,1.E-6\n*END STEP\n*STEP\n*DYNAMIC EXPLICIT, DIRECT USER CONTROL\n1e-7, 0.01\n*BULK VISCOSITY\n0.08\n*VARIABLE MASS SCALING, DT=1e-6, TYPE=BELOW MIN, FREQUENCY=10\n*END STEP\n");
        assert!(codes.is_empty(), "{codes:?}");
        let Some(Procedure::ExplicitDynamic(c)) = m.history.steps[0].procedure else {
            panic!()
        };
        assert_eq!(c.period, 1e-5);
        let s = &m.history.steps[1];
        let Some(Procedure::ExplicitDynamic(a)) = s.procedure else {
            panic!()
        };
        assert_eq!(
            a.incrementation,
            ExplicitIncrementation::Direct { increment: 1e-7 }
        );
        assert_eq!(a.period, 0.01);
        let bv = s.bulk_viscosity.unwrap();
        assert_eq!((bv.linear, bv.quadratic), (0.08, 1.2));
        assert_eq!(s.mass_scaling[0].kind, Some(MassScalingType::BelowMin));
    }

    #[test]
    fn step_structure_errors() {
        let (_, codes) =
            load("*STEP\n*STATIC\n*STEP\n*STATIC\n*STATIC\n*END STEP\n*END STEP\n*STEP\n");
        for c in [
            "tread::deck::step_not_closed",
            "tread::deck::two_procedures",
            "tread::deck::end_step_without_step",
            "tread::deck::step_not_ended",
            "tread::deck::step_without_procedure",
        ] {
            assert!(codes.contains(&c), "{c} missing from {codes:?}");
        }
    }

    #[test]
    fn perturbation_not_supported_and_history_outside_step() {
        let (_, codes) = load("*STATIC\n*STEP, PERTURBATION\n*STATIC\n*END STEP\n");
        assert!(codes.contains(&"tread::deck::history_outside_step"));
        assert!(codes.contains(&"tread::deck::not_supported"));
    }
}

#[cfg(test)]
mod unsupported_procedure_tests {
    use std::path::Path;

    #[test]
    fn unsupported_procedure_is_reported_once() {
        let (_, _, d) = crate::load_text(
            Path::new("t.inp"),
            "*STEP\n*FREQUENCY\n10\n*END STEP\n",
            &crate::ReadOptions::default(),
        );
        let codes: Vec<_> = d.diagnostics.iter().map(|d| d.code).collect();
        assert_eq!(codes, vec!["tread::deck::not_supported"]);
    }
}

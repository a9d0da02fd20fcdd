//! Model history data (`*INITIAL CONDITIONS`, model-level `*BOUNDARY`, `*FIXED MASS
//! SCALING`, `*BULK VISCOSITY`, `*RESTART`) and every `*STEP`: its procedure (`*STATIC`,
//! `*DYNAMIC`, `*DYNAMIC EXPLICIT` or CalculiX's `*DYNAMIC, EXPLICIT`), `*SOLUTION
//! TECHNIQUE`, `*CONTROLS`, `*BULK VISCOSITY`, mass scaling, `*BOUNDARY`, `*CLOAD`,
//! `*DLOAD`, `*DSLOAD` and the output requests ([`super::output`]).
//!
//! Conditions are written one block per run of equal keyword parameters (TYPE=,
//! AMPLITUDE=, FIXED, FOLLOWER), in definition order; `OP=NEW` goes on the step's first
//! block of that kind (a block without data lines when the step removes conditions and
//! gives none). Boundary shorthands (ENCASTRE, XSYMM, ...) are written as the dofs they
//! stand for. `*HHT` parameters equal to the defaults of the written `APPLICATION=` are
//! left out.
//!
//! Losses: `*STEP, INCF=/EXTRAPOLATION=/CONVERT SDI=`, `*STATIC, SOLVER=`, `*DSLOAD,
//! FOLLOWER` and `*RESTART, OVERLAY/NUMBER INTERVAL` are not kept.

use super::{name, num, nums, push_line, text_name, Writer};
use crate::model::load::{AmplitudeRef, Boundary, BoundaryKind, InitialCondition, Load};
use crate::model::step::{
    BulkViscosity, ControlsChange, DynamicApplication, DynamicIncrementation,
    ExplicitIncrementation, Incrementation, MassScaling, MassScalingType, Procedure, Replaces,
    SolutionTechnique, Step, StepAmplitude, TimeIntegrator,
};
use std::fmt::Write;

pub fn write_model_history(w: &Writer<'_>, s: &mut String) {
    let h = &w.model.history;
    write_initial_conditions(w, s, &h.initial_conditions);
    write_boundaries(w, s, &h.boundaries, false);
    for m in &h.mass_scaling {
        write_mass_scaling(w, s, m);
    }
    if let Some(bv) = &h.bulk_viscosity {
        write_bulk_viscosity(s, bv);
    }
    for r in &h.restarts {
        s.push_str("*RESTART");
        if r.write {
            s.push_str(", WRITE");
        }
        if r.read {
            s.push_str(", READ");
        }
        if let Some(f) = r.frequency {
            let _ = write!(s, ", FREQUENCY={f}");
        }
        s.push('\n');
    }
}

fn write_initial_conditions(w: &Writer<'_>, s: &mut String, ics: &[InitialCondition]) {
    let mut open: Option<bool> = None;
    for ic in ics {
        let rotating = matches!(ic, InitialCondition::RotatingVelocity { .. });
        if open != Some(rotating) {
            let ty = if rotating {
                "ROTATING VELOCITY"
            } else {
                "VELOCITY"
            };
            let _ = writeln!(s, "*INITIAL CONDITIONS, TYPE={ty}");
            open = Some(rotating);
        }
        match ic {
            InitialCondition::Velocity {
                target, dof, value, ..
            } => {
                let _ = writeln!(s, "{}, {dof}, {}", w.node_ref(*target), num(*value));
            }
            InitialCondition::RotatingVelocity {
                target,
                omega,
                axis_a,
                axis_b,
                translation,
                ..
            } => {
                let mut f = vec![w.node_ref(*target), num(*omega)];
                f.extend(nums(translation));
                push_line(s, &f);
                push_line(s, &nums(&[*axis_a, *axis_b].concat()));
            }
        }
    }
}

fn amplitude_param(a: &Option<AmplitudeRef>) -> String {
    a.as_ref().map_or(String::new(), |a| {
        format!(", AMPLITUDE={}", name(&a.name, &a.key))
    })
}

/// `*BOUNDARY` blocks; `op_new` puts `OP=NEW` on the first (written even without data).
fn write_boundaries(w: &Writer<'_>, s: &mut String, bcs: &[Boundary], op_new: bool) {
    if op_new && bcs.is_empty() {
        s.push_str("*BOUNDARY, OP=NEW\n");
        return;
    }
    let mut header: Option<String> = None;
    for (i, bc) in bcs.iter().enumerate() {
        let mut h = String::from("*BOUNDARY");
        if op_new && i == 0 {
            h.push_str(", OP=NEW");
        }
        match bc.kind {
            BoundaryKind::Displacement => {}
            BoundaryKind::Velocity => h.push_str(", TYPE=VELOCITY"),
            BoundaryKind::Acceleration => h.push_str(", TYPE=ACCELERATION"),
        }
        h.push_str(&amplitude_param(&bc.amplitude));
        if bc.fixed {
            h.push_str(", FIXED");
        }
        // A new block when the parameters change (OP=NEW only ever on the first).
        let same = header
            .as_deref()
            .is_some_and(|open| open.replace(", OP=NEW", "") == h);
        if !same {
            let _ = writeln!(s, "{h}");
            header = Some(h);
        }
        let _ = writeln!(
            s,
            "{}, {}, {}, {}",
            w.node_ref(bc.target),
            bc.first_dof,
            bc.last_dof,
            num(bc.magnitude)
        );
    }
}

fn write_bulk_viscosity(s: &mut String, bv: &BulkViscosity) {
    let _ = writeln!(
        s,
        "*BULK VISCOSITY\n{}, {}",
        num(bv.linear),
        num(bv.quadratic)
    );
}

fn write_mass_scaling(w: &Writer<'_>, s: &mut String, m: &MassScaling) {
    s.push_str(if m.variable {
        "*VARIABLE MASS SCALING"
    } else {
        "*FIXED MASS SCALING"
    });
    if let Some(f) = m.factor {
        let _ = write!(s, ", FACTOR={}", num(f));
    }
    if let Some(dt) = m.target_increment {
        let _ = write!(s, ", DT={}", num(dt));
    }
    if let Some(k) = m.kind {
        let _ = write!(
            s,
            ", TYPE={}",
            match k {
                MassScalingType::BelowMin => "BELOW MIN",
                MassScalingType::Uniform => "UNIFORM",
                MassScalingType::SetEqualDt => "SET EQUAL DT",
            }
        );
    }
    if let Some(e) = m.elset {
        let _ = write!(s, ", ELSET={}", w.elset(e));
    }
    if let Some(f) = m.frequency {
        let _ = write!(s, ", FREQUENCY={f}");
    }
    if let Some(n) = m.number_interval {
        let _ = write!(s, ", NUMBER INTERVAL={n}");
    }
    s.push('\n');
}

pub fn write_steps(w: &Writer<'_>, s: &mut String) {
    for step in &w.model.history.steps {
        write_step(w, s, step);
    }
}

fn write_step(w: &Writer<'_>, s: &mut String, step: &Step) {
    s.push_str("*STEP");
    if let Some(n) = &step.name {
        let _ = write!(s, ", NAME={}", text_name(n));
    }
    if let Some(nl) = step.nlgeom_given {
        let _ = write!(s, ", NLGEOM={}", if nl { "YES" } else { "NO" });
    }
    let _ = write!(s, ", INC={}", step.max_increments);
    if let Some(a) = step.amplitude {
        let _ = write!(
            s,
            ", AMPLITUDE={}",
            match a {
                StepAmplitude::Ramp => "RAMP",
                StepAmplitude::Step => "STEP",
            }
        );
    }
    if let Some(u) = step.unsymmetric {
        let _ = write!(s, ", UNSYMM={}", if u { "YES" } else { "NO" });
    }
    s.push('\n');
    if let Some(p) = &step.procedure {
        write_procedure(s, p);
    }
    match step.solution_technique {
        Some(SolutionTechnique::FullNewton { .. }) => {
            s.push_str("*SOLUTION TECHNIQUE, TYPE=FULL NEWTON\n");
        }
        Some(SolutionTechnique::QuasiNewton { reform_kernel, .. }) => {
            let _ = writeln!(
                s,
                "*SOLUTION TECHNIQUE, TYPE=QUASI-NEWTON, REFORM KERNEL={reform_kernel}"
            );
        }
        None => {}
    }
    for c in &step.controls {
        match c {
            ControlsChange::Reset { .. } => s.push_str("*CONTROLS, RESET\n"),
            ControlsChange::LineSearch { settings, .. } => {
                let _ = writeln!(
                    s,
                    "*CONTROLS, PARAMETERS=LINE SEARCH\n{}, {}, {}, {}, {}",
                    settings.max_iterations,
                    num(settings.s_max),
                    num(settings.s_min),
                    num(settings.residual_factor),
                    num(settings.scale_change)
                );
            }
            ControlsChange::Field { settings, .. } => {
                let q_u = settings.average_force.map(num).unwrap_or_default();
                let _ = writeln!(
                    s,
                    "*CONTROLS, PARAMETERS=FIELD\n{}, {}, , {q_u}, , , , {}",
                    num(settings.residual_ratio),
                    num(settings.correction_ratio),
                    num(settings.linear_ratio)
                );
            }
            ControlsChange::TimeIncrementation { settings: t, .. } => {
                let _ = writeln!(
                    s,
                    "*CONTROLS, PARAMETERS=TIME INCREMENTATION\n{}, , , {}, {}, {}, , {}\n{}, , {}, {}, , , {}",
                    t.divergence_check_iterations,
                    t.iteration_limit,
                    t.hard_increment_iterations,
                    t.easy_increment_iterations,
                    t.cutbacks,
                    num(t.cutback_factor),
                    num(t.hard_increment_factor),
                    num(t.accuracy_factor),
                    num(t.growth_factor)
                );
            }
            ControlsChange::Discontinuous { .. } => {
                s.push_str("*CONTROLS, ANALYSIS=DISCONTINUOUS\n")
            }
        }
    }
    if let Some(bv) = &step.bulk_viscosity {
        write_bulk_viscosity(s, bv);
    }
    for m in &step.mass_scaling {
        write_mass_scaling(w, s, m);
    }
    if step.replaces.boundaries || !step.boundaries.is_empty() {
        write_boundaries(w, s, &step.boundaries, step.replaces.boundaries);
    }
    write_loads(w, s, &step.loads, step.replaces);
    super::output::write_outputs(w, s, &step.outputs);
    s.push_str("*END STEP\n");
}

fn write_incrementation(s: &mut String, i: &Incrementation) {
    let _ = writeln!(
        s,
        "{}, {}, {}, {}",
        num(i.initial),
        num(i.period),
        num(i.min),
        num(i.max)
    );
}

fn write_procedure(s: &mut String, p: &Procedure) {
    match p {
        Procedure::Static(st) => {
            s.push_str("*STATIC");
            if st.incrementation.fixed {
                s.push_str(", DIRECT");
            }
            s.push('\n');
            write_incrementation(s, &st.incrementation);
        }
        Procedure::ImplicitDynamic(d) => {
            s.push_str("*DYNAMIC");
            if d.incrementation.fixed {
                s.push_str(", DIRECT");
            }
            if let Some(a) = d.application {
                let _ = write!(
                    s,
                    ", APPLICATION={}",
                    match a {
                        DynamicApplication::TransientFidelity => "TRANSIENT FIDELITY",
                        DynamicApplication::ModerateDissipation => "MODERATE DISSIPATION",
                        DynamicApplication::QuasiStatic => "QUASI-STATIC",
                    }
                );
            }
            // The reader's defaults come from the effective application (as written, or
            // from whether the model has contact pairs, which are written before the steps).
            let effective = d.effective_application;
            let quasi_static = effective == DynamicApplication::QuasiStatic;
            match d.integrator {
                TimeIntegrator::BackwardEuler if !quasi_static => {
                    s.push_str(", TIME INTEGRATOR=BWE")
                }
                TimeIntegrator::BackwardEuler => {}
                TimeIntegrator::Hht { alpha, beta, gamma } => {
                    // α by application, then β and γ from α.
                    let default_alpha = effective.default_alpha();
                    // Backward Euler is what QUASI-STATIC reads to without ALPHA: give ALPHA.
                    if alpha != default_alpha || quasi_static {
                        let _ = write!(s, ", ALPHA={}", num(alpha));
                    }
                    if let TimeIntegrator::Hht {
                        beta: b0,
                        gamma: g0,
                        ..
                    } = TimeIntegrator::hht(alpha)
                    {
                        if beta != b0 {
                            let _ = write!(s, ", BETA={}", num(beta));
                        }
                        if gamma != g0 {
                            let _ = write!(s, ", GAMMA={}", num(gamma));
                        }
                    }
                }
            }
            let transient = effective == DynamicApplication::TransientFidelity;
            let conservative = d.time_incrementation == DynamicIncrementation::Conservative;
            if conservative != transient {
                s.push_str(if conservative {
                    ", INCREMENTATION=CONSERVATIVE"
                } else {
                    ", INCREMENTATION=AGGRESSIVE"
                });
            }
            if d.no_half_increment_residual && conservative {
                s.push_str(", NOHAF");
            }
            if let Some(t) = d.half_increment_tolerance {
                let _ = write!(s, ", HAFTOL={}", num(t));
            }
            if d.initial_acceleration != transient {
                s.push_str(if d.initial_acceleration {
                    ", INITIAL=YES"
                } else {
                    ", INITIAL=NO"
                });
            }
            s.push('\n');
            write_incrementation(s, &d.incrementation);
        }
        Procedure::ExplicitDynamic(e) => match (e.min_increment, e.incrementation) {
            // CalculiX's spelling keeps the minimum increment (third field).
            (Some(min), inc) => {
                let (direct, dt, max) = match inc {
                    ExplicitIncrementation::Direct { increment } => (true, num(increment), None),
                    ExplicitIncrementation::Automatic { max, .. } => (false, String::new(), max),
                    ExplicitIncrementation::Fixed { .. } => (false, String::new(), None),
                };
                let _ = writeln!(
                    s,
                    "*DYNAMIC, EXPLICIT{}\n{dt}, {}, {}, {}",
                    if direct { ", DIRECT" } else { "" },
                    num(e.period),
                    num(min),
                    max.map_or(String::new(), num)
                );
            }
            (None, ExplicitIncrementation::Direct { increment }) => {
                let _ = writeln!(
                    s,
                    "*DYNAMIC EXPLICIT, DIRECT USER CONTROL\n{}, {}",
                    num(increment),
                    num(e.period)
                );
            }
            (None, ExplicitIncrementation::Fixed { scale_factor }) => {
                let _ = writeln!(
                    s,
                    "*DYNAMIC EXPLICIT, FIXED TIME INCREMENTATION, SCALE FACTOR={}\n, {}",
                    num(scale_factor),
                    num(e.period)
                );
            }
            (
                None,
                ExplicitIncrementation::Automatic {
                    element_by_element,
                    scale_factor,
                    max,
                },
            ) => {
                let _ = writeln!(
                    s,
                    "*DYNAMIC EXPLICIT{}, SCALE FACTOR={}\n, {}, , {}",
                    if element_by_element {
                        ", ELEMENT BY ELEMENT"
                    } else {
                        ""
                    },
                    num(scale_factor),
                    num(e.period),
                    max.map_or(String::new(), num)
                );
            }
        },
    }
}

/// Which keyword a load is written under, with its block parameters.
fn load_header(l: &Load) -> (&'static str, String) {
    match l {
        Load::Concentrated(c) => (
            "CLOAD",
            format!(
                "{}{}",
                amplitude_param(&c.amplitude),
                if c.follower { ", FOLLOWER" } else { "" }
            ),
        ),
        Load::Distributed(d) => ("DLOAD", amplitude_param(&d.amplitude)),
        Load::Surface(d) => ("DSLOAD", amplitude_param(&d.amplitude)),
    }
}

fn write_loads(w: &Writer<'_>, s: &mut String, loads: &[Load], r: Replaces) {
    let mut new_pending = [
        ("CLOAD", r.concentrated_loads),
        ("DLOAD", r.distributed_loads),
        ("DSLOAD", r.surface_loads),
    ];
    let mut open: Option<(&str, String)> = None;
    for l in loads {
        let (kw, params) = load_header(l);
        let slot = new_pending.iter_mut().find(|(k, _)| *k == kw);
        let op_new = slot.is_some_and(|(_, pending)| std::mem::take(pending));
        if op_new || open.as_ref() != Some(&(kw, params.clone())) {
            let _ = writeln!(s, "*{kw}{}{params}", if op_new { ", OP=NEW" } else { "" });
            open = Some((kw, params));
        }
        match l {
            Load::Concentrated(c) => {
                let _ = writeln!(
                    s,
                    "{}, {}, {}",
                    w.node_ref(c.target),
                    c.dof,
                    num(c.magnitude)
                );
            }
            Load::Distributed(d) => {
                let mut f = vec![
                    w.elem_ref(d.target),
                    d.kind.abaqus_label(),
                    num(d.magnitude),
                ];
                if let Some(v) = d.vector {
                    f.extend(nums(&v));
                }
                if let Some(a) = d.axis {
                    f.extend(nums(&a));
                }
                push_line(s, &f);
            }
            Load::Surface(d) => {
                let _ = writeln!(
                    s,
                    "{}, P, {}",
                    name(&d.surface_name, &d.surface),
                    num(d.magnitude)
                );
            }
        }
    }
    // OP=NEW of a kind the step gives no load of.
    for (kw, pending) in new_pending {
        if pending {
            let _ = writeln!(s, "*{kw}, OP=NEW");
        }
    }
}

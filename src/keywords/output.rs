//! Output requests: `*OUTPUT, FIELD|HISTORY` and its options `*NODE OUTPUT`,
//! `*ELEMENT OUTPUT`, `*ENERGY OUTPUT`, `*CONTACT OUTPUT`; the printed and file requests
//! `*NODE PRINT`, `*EL PRINT`, `*NODE FILE`, `*EL FILE`, `*CONTACT PRINT`, `*CONTACT FILE`;
//! `*PREPRINT`, `*MONITOR`, `*FILE FORMAT` are skipped with a warning.
//!
//! Data lines of every request: Abaqus variable names (`U, RF`, `S, E, ENER`).

use super::decode::Decoder;
use super::mesh::resolve_set_param;
use super::registry::{decode_nothing, param, KeywordSpec, ParamKind::*, Placement, Support};
use crate::deck::block::Block;
use crate::deck::source::Spanned;
use crate::diag::{did_you_mean, Diagnostic};
use crate::model::output::*;

const FIELD_OR_HISTORY: &[&str] = &["OUTPUT"];

/// Variables tread writes (Abaqus names; CalculiX print names ENER, ELSE, ELKE, PE, EVOL).
pub const VARIABLES: &[&str] = &[
    // nodal
    "U", "V", "A", "RF", "CF", "UR", "VR", "AR", "RM", "CM", "COORD", "UT", "VT", "AT", "RT",
    // element
    "S", "E", "LE", "NE", "EE", "SENER", "CENER", "ELSE", "ELKE", "ELCD", "ELVD", "EVOL", "ENER",
    "PE", "SDV", "SF", "IVOL", "MISES", "PRESS", "EVF", "ESEDEN", "ELEDEN", "ELSD", "DMENER",
    "ELDMD", // cavities
    "PCAV", "CVOL", // contact
    "CPRESS", "CSHEAR", "CFORCE", "CDISP", "CSTRESS", "COPEN", "CSLIP", "CSTATUS", "CNAREA", "CFN",
    "CFS", // rigid bodies
    "RBFOR", "RBANG", "RBROT", // energies
    "ALLKE", "ALLSE", "ALLIE", "ALLCD", "ALLVD", "ALLAE", "ALLWK", "ALLPD", "ALLDMD", "ALLFD",
    "ALLMW", "ETOTAL", "DT", "CAREA",
];

/// Abaqus/CalculiX names of outputs tread has no physics for (heat, fluids, electromagnetics,
/// plasticity): requests for them are skipped with a warning.
const NOT_WRITTEN: &[&str] = &[
    "NT", "RFL", "HFL", "HFLF", "VF", "PSF", "TSF", "SVF", "PU", "POT", "SEN", "PHS", "ECD",
    "EMFE", "EMFB", "MF", "PEEQ", "MAXU", "MAXS", "MAXE", "PS", "PN", "TT", "TS", "TURB", "DEPF",
    "HCRI", "KEQ", "ZZS", "ERR", "CELS", "CDIS", "CSTR", "PCON", "PRF", "CSTRE",
];

const POSITIONS: &[&str] = &[
    "INTEGRATION POINTS",
    "NODES",
    "CENTROIDAL",
    "AVERAGED AT NODES",
];
const FREQ_PARAMS: &[crate::keywords::registry::ParamSpec] = &[];

macro_rules! print_params {
    ($set:literal, $setdoc:literal) => {
        &[
            param($set, Label, $setdoc),
            param("FREQUENCY", Int, "every n increments (0: none)"),
            param(
                "FREQUENCYF",
                Int,
                "CalculiX fluid frequency (read, not used)",
            ),
            param(
                "TIME POINTS",
                Label,
                "CalculiX time points (not supported yet)",
            ),
            param(
                "TOTALS",
                Choice(&["YES", "ONLY", "NO"]),
                "also (or only) the sum over the set",
            ),
            param(
                "GLOBAL",
                Choice(&["YES", "NO"]),
                "results in the global system",
            ),
            param(
                "POSITION",
                Choice(POSITIONS),
                "where element results are written",
            ),
            param(
                "OUTPUT",
                Choice(&["2D", "3D"]),
                "CalculiX expanded output (read, not used)",
            ),
            param(
                "LAST ITERATIONS",
                Flag,
                "CalculiX debugging output (read, not used)",
            ),
            param(
                "CONTACT ELEMENTS",
                Flag,
                "CalculiX contact elements (read, not used)",
            ),
            param(
                "SECTION FORCES",
                Flag,
                "CalculiX section forces (read, not used)",
            ),
            param("NSET", Label, "node set (CalculiX *CONTACT PRINT)"),
        ]
    };
}

pub const SPECS: &[KeywordSpec] = &[
    KeywordSpec {
        name: "OUTPUT",
        placement: Placement::Step,
        params: &[
            param("FIELD", Flag, "field output (frames)"),
            param("HISTORY", Flag, "history output (time series)"),
            param("FREQUENCY", Int, "every n increments"),
            param("NUMBER INTERVAL", Int, "n evenly spaced times in the step"),
            param("TIME INTERVAL", Real, "every Δt of step time"),
            param(
                "TIME MARKS",
                Choice(&["YES", "NO"]),
                "write at the exact interval times",
            ),
            param(
                "VARIABLE",
                Choice(&["PRESELECT", "ALL"]),
                "the default variables of the procedure, or all",
            ),
            param(
                "OP",
                Choice(&["ADD", "NEW", "REPLACE"]),
                "how requests continued from earlier steps are changed: ADD (default) keeps them, NEW discontinues them, REPLACE replaces the one of the same NAME",
            ),
            param("NAME", Text, "request name"),
            param("TIME POINTS", Label, "time points (not supported yet)"),
        ],
        open_params: false,
        data:
            "none; options follow: *NODE OUTPUT, *ELEMENT OUTPUT, *ENERGY OUTPUT, *CONTACT OUTPUT",
        doc: "An output request to the HDF5 output database (Abaqus Keywords Reference, *OUTPUT).",
        support: Support::Model,
        decode: output,
    },
    KeywordSpec {
        name: "NODE OUTPUT",
        placement: Placement::OptionOf(FIELD_OR_HISTORY),
        params: &[
            param("NSET", Label, "nodes (default all)"),
            param(
                "VARIABLE",
                Choice(&["PRESELECT", "ALL"]),
                "default or all variables",
            ),
        ],
        open_params: false,
        data: "variable names: U, V, A, RF, ...",
        doc: "Nodal variables of the *OUTPUT request above.",
        support: Support::Model,
        decode: node_output,
    },
    KeywordSpec {
        name: "ELEMENT OUTPUT",
        placement: Placement::OptionOf(FIELD_OR_HISTORY),
        params: &[
            param("ELSET", Label, "elements (default all)"),
            param("POSITION", Choice(POSITIONS), "where results are written"),
            param(
                "VARIABLE",
                Choice(&["PRESELECT", "ALL"]),
                "default or all variables",
            ),
            param(
                "DIRECTIONS",
                Choice(&["YES", "NO"]),
                "write local directions (read)",
            ),
        ],
        open_params: false,
        data: "variable names: S, E, LE, SENER, ...",
        doc: "Element variables of the *OUTPUT request above.",
        support: Support::Model,
        decode: element_output,
    },
    KeywordSpec {
        name: "ENERGY OUTPUT",
        placement: Placement::OptionOf(FIELD_OR_HISTORY),
        params: &[
            param("ELSET", Label, "elements (default whole model)"),
            param(
                "VARIABLE",
                Choice(&["PRESELECT", "ALL"]),
                "default or all variables",
            ),
        ],
        open_params: false,
        data: "energy names: ALLKE, ALLSE, ALLIE, ...",
        doc: "Energies of the whole model or a set.",
        support: Support::Model,
        decode: energy_output,
    },
    KeywordSpec {
        name: "CONTACT OUTPUT",
        placement: Placement::OptionOf(FIELD_OR_HISTORY),
        params: &[
            param("NSET", Label, "nodes"),
            param("SURFACE", Label, "surface"),
            param("MASTER", Label, "main surface"),
            param("SLAVE", Label, "secondary surface"),
            param(
                "VARIABLE",
                Choice(&["PRESELECT", "ALL"]),
                "default or all variables",
            ),
        ],
        open_params: false,
        data: "contact variables: CPRESS, CSHEAR, CFORCE, ...",
        doc: "Contact variables.",
        support: Support::Model,
        decode: contact_output,
    },
    KeywordSpec {
        name: "NODE PRINT",
        placement: Placement::Step,
        params: print_params!("NSET", "nodes (default all)"),
        open_params: false,
        data: "variable names: U, RF, ...",
        doc: "Printed nodal results (CalculiX .dat).",
        support: Support::Model,
        decode: node_print,
    },
    KeywordSpec {
        name: "EL PRINT",
        placement: Placement::Step,
        params: print_params!("ELSET", "elements (default all)"),
        open_params: false,
        data: "variable names: S, E, ENER, ...",
        doc: "Printed element results (CalculiX .dat).",
        support: Support::Model,
        decode: el_print,
    },
    KeywordSpec {
        name: "NODE FILE",
        placement: Placement::Step,
        params: print_params!("NSET", "nodes (default all)"),
        open_params: false,
        data: "variable names: U, RF, ...",
        doc: "Nodal results to the result file (written as field output).",
        support: Support::Model,
        decode: node_file,
    },
    KeywordSpec {
        name: "EL FILE",
        placement: Placement::Step,
        params: print_params!("ELSET", "elements (default all)"),
        open_params: false,
        data: "variable names: S, E, ...",
        doc: "Element results to the result file (written as field output).",
        support: Support::Model,
        decode: el_file,
    },
    KeywordSpec {
        name: "CONTACT PRINT",
        placement: Placement::Step,
        params: print_params!("SET", "CalculiX: set (read)"),
        open_params: false,
        data: "contact variable names: CDIS, CSTR, ...",
        doc: "Printed contact results.",
        support: Support::Model,
        decode: contact_print,
    },
    KeywordSpec {
        name: "CONTACT FILE",
        placement: Placement::Step,
        params: print_params!("SET", "CalculiX: set (read)"),
        open_params: false,
        data: "contact variable names: CDIS, CSTR, ...",
        doc: "Contact results to the result file.",
        support: Support::Model,
        decode: contact_file,
    },
    KeywordSpec {
        name: "PREPRINT",
        placement: Placement::Anywhere,
        params: &[],
        open_params: true,
        data: "none",
        doc: "Abaqus echo of the input (skipped).",
        support: Support::Ignored,
        decode: decode_nothing,
    },
    KeywordSpec {
        name: "MONITOR",
        placement: Placement::Anywhere,
        params: &[],
        open_params: true,
        data: "node, dof",
        doc: "Abaqus status-file monitor (skipped).",
        support: Support::Ignored,
        decode: decode_nothing,
    },
    KeywordSpec {
        name: "FILE FORMAT",
        placement: Placement::Anywhere,
        params: &[],
        open_params: true,
        data: "none",
        doc: "Abaqus .fil format (skipped).",
        support: Support::Ignored,
        decode: decode_nothing,
    },
];

fn selection(b: &Block) -> VariableSelection {
    match b.value("VARIABLE").map(|v| v.value_key()).as_deref() {
        Some("PRESELECT") => VariableSelection::Preselect,
        Some("ALL") => VariableSelection::All,
        _ => VariableSelection::Listed,
    }
}

/// The output frequency parameters, checked as Abaqus checks them: FREQUENCY = 0 turns the
/// request off; NUMBER INTERVAL and TIME INTERVAL must be positive. A bad value is an error
/// at the value, not a silent "every increment".
fn frequency(b: &Block, cx: &mut Decoder<'_>) -> OutputFrequency {
    if let Some(n) = cx.param_int_at_least(
        b,
        "FREQUENCY",
        0,
        "FREQUENCY",
        "write FREQUENCY=n to write every n-th increment, FREQUENCY=0 for no output",
    ) {
        OutputFrequency::EveryIncrements(n)
    } else if let Some(n) = cx.param_int_at_least(
        b,
        "NUMBERINTERVAL",
        1,
        "NUMBER INTERVAL",
        "write NUMBER INTERVAL=n for n evenly spaced outputs in the step",
    ) {
        OutputFrequency::Intervals(n)
    } else if let Some(t) = cx.param_real(b, "TIMEINTERVAL") {
        if t <= 0.0 {
            if let Some(v) = b.value("TIMEINTERVAL") {
                cx.emit(
                    Diagnostic::error(
                        "tread::deck::bad_value",
                        format!("TIME INTERVAL must be a positive time (found {t})"),
                    )
                    .with_label(v.span, "here")
                    .with_help("write TIME INTERVAL=dt (in step time) for an output every dt"),
                );
            }
        }
        OutputFrequency::TimeInterval(t)
    } else {
        OutputFrequency::Default
    }
}

/// Abaqus accepts single components in output requests (`U3`, `RF1`, `UR2`, `S11`, `LE23`):
/// a vector name followed by 1..3 (or 1..6 for rotations of `UR`-type), a tensor name
/// followed by two indices in 1..3.
fn is_component_of_known(name: &str) -> bool {
    const VECTORS: &[&str] = &[
        "U", "V", "A", "RF", "CF", "UR", "VR", "AR", "RM", "CM", "COORD",
    ];
    const TENSORS: &[&str] = &["S", "E", "LE", "NE", "EE"];
    let split = name
        .find(|c: char| c.is_ascii_digit())
        .unwrap_or(name.len());
    let (base, digits) = name.split_at(split);
    let idx: Vec<u8> = digits.bytes().map(|b| b - b'0').collect();
    if digits.is_empty() || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return false;
    }
    (VECTORS.contains(&base) && idx.len() == 1 && (1..=3).contains(&idx[0]))
        || (TENSORS.contains(&base) && idx.len() == 2 && idx.iter().all(|i| (1..=3).contains(i)))
}

/// The variable names of the data lines, validated.
fn variables(b: &Block, cx: &mut Decoder<'_>) -> Vec<Spanned<String>> {
    let sources = cx.sources;
    let mut out = Vec::new();
    for f in b.all_fields(sources) {
        if f.is_blank() {
            continue;
        }
        let name = f.text.to_ascii_uppercase();
        if VARIABLES.contains(&name.as_str()) || is_component_of_known(&name) {
            out.push(Spanned::new(name, f.span));
        } else if NOT_WRITTEN.contains(&name.as_str()) {
            cx.emit(
                Diagnostic::warning("tread::deck::output_not_available", format!("{name} is not written by tread"))
                    .with_label(f.span, "skipped")
                    .with_help("tread solves stress/displacement problems; remove the variable to silence this"),
            );
        } else {
            let hint = did_you_mean(&name, VARIABLES.iter().copied())
                .map(|s| format!("did you mean {s}?"))
                .unwrap_or_else(|| {
                    "`tread keywords NODE OUTPUT` lists the variables tread writes".into()
                });
            cx.error_at(
                f.span,
                "tread::deck::unknown_output_variable",
                format!("unknown output variable {}", f.text),
                "not an output variable tread knows",
                &hint,
            );
        }
    }
    out
}

fn set_of(b: &Block, cx: &mut Decoder<'_>, key: &str, nodes: bool) -> Option<usize> {
    let v = b.value(key).cloned()?;
    resolve_set_param(cx, &v, nodes)
}

fn group(b: &Block, cx: &mut Decoder<'_>, scope: OutputScope) -> OutputGroup {
    let set = match scope {
        OutputScope::Node | OutputScope::Contact => set_of(b, cx, "NSET", true),
        OutputScope::Element | OutputScope::Energy => set_of(b, cx, "ELSET", false),
    };
    OutputGroup {
        scope,
        set,
        position: b.value("POSITION").map(|v| v.value_key()),
        selection: selection(b),
        variables: variables(b, cx),
        totals: b.value("TOTALS").map(|v| v.value_key()),
        global: b.value("GLOBAL").is_some_and(|v| v.value_key() == "YES"),
        origin: b.span,
    }
}

fn output(b: &Block, cx: &mut Decoder<'_>) {
    let Some(i) = cx.scope.step else { return };
    let destination = match (b.has("FIELD"), b.has("HISTORY")) {
        (true, false) => OutputDestination::Field,
        (false, true) => OutputDestination::History,
        _ => {
            cx.error_at(
                b.name.span,
                "tread::deck::output_kind",
                "*OUTPUT needs FIELD or HISTORY (one of them)",
                "FIELD or HISTORY",
                "write *OUTPUT, FIELD or *OUTPUT, HISTORY",
            );
            OutputDestination::Field
        }
    };
    if let Some(p) = b.param("TIMEPOINTS") {
        cx.error_at(
            p.span,
            "tread::deck::not_supported",
            "not supported yet: TIME POINTS",
            "tread does not do this yet",
            "use NUMBER INTERVAL= or TIME INTERVAL=",
        );
    }
    let name = b.value("NAME").map(|v| v.value_key());
    let operation = match b.value("OP").map(|v| v.value_key()).as_deref() {
        Some("NEW") => OutputOperation::New,
        Some("REPLACE") => OutputOperation::Replace,
        _ => OutputOperation::Add,
    };
    if operation == OutputOperation::Replace && name.is_none() {
        if let Some(p) = b.param("OP") {
            cx.error_at(
                p.span,
                "tread::deck::output_replace_name",
                "OP=REPLACE needs the NAME= of the request it replaces",
                "no NAME= on this *OUTPUT",
                "add NAME= (the name given to the request in an earlier step), or use OP=NEW to discontinue every earlier request of this kind",
            );
        }
    }
    let r = OutputRequest {
        destination,
        operation,
        name,
        frequency: frequency(b, cx),
        time_marks: b.value("TIMEMARKS").is_some_and(|v| v.value_key() == "YES"),
        selection: selection(b),
        groups: Vec::new(),
        origin: b.span,
    };
    cx.model.history.steps[i].outputs.push(r);
}

/// Add an option block's group to the step's last `*OUTPUT` request (placement guarantees it).
fn option(b: &Block, cx: &mut Decoder<'_>, scope: OutputScope) {
    let g = group(b, cx, scope);
    if let Some(r) = cx
        .scope
        .step
        .and_then(|i| cx.model.history.steps[i].outputs.last_mut())
    {
        r.groups.push(g);
    }
}

fn node_output(b: &Block, cx: &mut Decoder<'_>) {
    option(b, cx, OutputScope::Node)
}
fn element_output(b: &Block, cx: &mut Decoder<'_>) {
    option(b, cx, OutputScope::Element)
}
fn energy_output(b: &Block, cx: &mut Decoder<'_>) {
    option(b, cx, OutputScope::Energy)
}
fn contact_output(b: &Block, cx: &mut Decoder<'_>) {
    option(b, cx, OutputScope::Contact)
}

/// A print or file request: one request with one group.
fn standalone(b: &Block, cx: &mut Decoder<'_>, destination: OutputDestination, scope: OutputScope) {
    let Some(i) = cx.scope.step else { return };
    if let Some(p) = b.param("TIMEPOINTS") {
        cx.error_at(
            p.span,
            "tread::deck::not_supported",
            "not supported yet: TIME POINTS",
            "tread does not do this yet",
            "use FREQUENCY=",
        );
    }
    let g = group(b, cx, scope);
    let r = OutputRequest {
        destination,
        operation: OutputOperation::Add,
        name: None,
        frequency: frequency(b, cx),
        time_marks: false,
        selection: VariableSelection::Listed,
        groups: vec![g],
        origin: b.span,
    };
    cx.model.history.steps[i].outputs.push(r);
}

fn node_print(b: &Block, cx: &mut Decoder<'_>) {
    standalone(b, cx, OutputDestination::Print, OutputScope::Node)
}
fn el_print(b: &Block, cx: &mut Decoder<'_>) {
    standalone(b, cx, OutputDestination::Print, OutputScope::Element)
}
fn node_file(b: &Block, cx: &mut Decoder<'_>) {
    standalone(b, cx, OutputDestination::File, OutputScope::Node)
}
fn el_file(b: &Block, cx: &mut Decoder<'_>) {
    standalone(b, cx, OutputDestination::File, OutputScope::Element)
}
fn contact_print(b: &Block, cx: &mut Decoder<'_>) {
    standalone(b, cx, OutputDestination::Print, OutputScope::Contact)
}
fn contact_file(b: &Block, cx: &mut Decoder<'_>) {
    standalone(b, cx, OutputDestination::File, OutputScope::Contact)
}

/// Cross-reference checks of this family: none beyond those done while decoding (sets are
/// resolved by the mesh resolvers).
pub fn validate(cx: &mut Decoder<'_>) {
    let _ = (cx, FREQ_PARAMS);
}

#[cfg(test)]
mod tests {
    //! Requirement: Abaqus and CalculiX output requests decode; variable names are checked.
    use crate::model::output::*;
    use std::path::Path;

    fn load(text: &str) -> (crate::Model, Vec<&'static str>) {
        let deck = format!("*NODE, NSET=NALL\n1, 0, 0, 0\n*STEP\n*STATIC\n{text}*END STEP\n");
        let (_, model, diags) =
            crate::load_text(Path::new("t.inp"), &deck, &crate::ReadOptions::default());
        let codes = diags.diagnostics.iter().map(|d| d.code).collect();
        (model, codes)
    }

    #[test]
    fn abaqus_output_requests() {
        let (m, codes) = load("*OUTPUT, FIELD, NUMBER INTERVAL=20\n*NODE OUTPUT, NSET=NALL\nU, V, RF\n*ELEMENT OUTPUT, POSITION=CENTROIDAL\nS, LE, SENER\n*OUTPUT, HISTORY, FREQUENCY=1\n*ENERGY OUTPUT\nALLKE, ALLSE, ALLCD\n");
        assert!(codes.is_empty(), "{codes:?}");
        let o = &m.history.steps[0].outputs;
        assert_eq!(o.len(), 2);
        assert_eq!(o[0].frequency, OutputFrequency::Intervals(20));
        assert_eq!(o[0].groups.len(), 2);
        assert_eq!(o[0].groups[0].set, Some(0));
        assert_eq!(o[0].groups[1].variables.len(), 3);
        assert_eq!(o[1].groups[0].scope, OutputScope::Energy);
    }

    #[test]
    fn output_frequencies_outside_their_range_are_refused() {
        for request in [
            "*OUTPUT, FIELD, NUMBER INTERVAL=0\n*NODE OUTPUT\nU\n",
            "*OUTPUT, FIELD, NUMBER INTERVAL=-3\n*NODE OUTPUT\nU\n",
            "*OUTPUT, HISTORY, TIME INTERVAL=0.\n*ENERGY OUTPUT\nALLKE\n",
            "*OUTPUT, HISTORY, TIME INTERVAL=-0.1\n*ENERGY OUTPUT\nALLKE\n",
            "*NODE PRINT, NSET=NALL, FREQUENCY=-1\nU\n",
        ] {
            let (_, codes) = load(request);
            assert_eq!(codes, ["tread::deck::bad_value"], "{request}");
        }
        // FREQUENCY=0 is Abaqus's way to switch a request off.
        let (m, codes) = load("*OUTPUT, FIELD, FREQUENCY=0\n*NODE OUTPUT\nU\n");
        assert!(codes.is_empty(), "{codes:?}");
        assert_eq!(
            m.history.steps[0].outputs[0].frequency,
            OutputFrequency::EveryIncrements(0)
        );
    }

    #[test]
    fn calculix_print_and_file_requests() {
        let (m, codes) = load("*NODE PRINT,NSET=Nall,FREQUENCY=10\nU,RF\n*EL PRINT,ELSET=EALL,TOTALS=ONLY\nS,E,ENER\n*NODE FILE\nU\n*EL FILE,POSITION=AVERAGED AT NODES\nS,E\n*NODE PRINT,NSET=Nall\nNT\n");
        assert_eq!(
            codes,
            vec![
                "tread::deck::undefined_elset",
                "tread::deck::output_not_available"
            ]
        );
        let o = &m.history.steps[0].outputs;
        assert_eq!(o.len(), 5);
        assert_eq!(o[0].destination, OutputDestination::Print);
        assert_eq!(o[2].destination, OutputDestination::File);
        assert_eq!(o[1].groups[0].totals.as_deref(), Some("ONLY"));
    }

    #[test]
    fn unknown_variable_and_misplaced_option() {
        let (_, codes) =
            load("*NODE OUTPUT\nU\n*OUTPUT, FIELD\n*NODE OUTPUT\nUU\n*PREPRINT, ECHO=NO\n");
        assert!(
            codes.contains(&"tread::deck::misplaced_option"),
            "{codes:?}"
        );
        assert!(codes.contains(&"tread::deck::unknown_output_variable"));
        assert!(codes.contains(&"tread::deck::ignored_keyword"));
    }
}

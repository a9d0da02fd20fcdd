//! The decoding context: typed reads of fields and parameters, diagnostics emitted and
//! decoding continued, and the scope (current material, step, part, option group) that
//! Abaqus keywords depend on.

use super::registry::{self, KeywordSpec, ParamKind, Placement, Support};
use crate::deck::block::{Block, Field};
use crate::deck::normalize::{label_key, name_key};
use crate::deck::source::{SourceMap, Span};
use crate::deck::Deck;
use crate::diag::{did_you_mean, Diagnostic, DiagnosticSink};
use crate::model::Model;

/// Where in the deck's structure the decoder is.
#[derive(Clone, Debug, Default)]
pub struct Scope {
    /// Index into `model.steps` of the open `*STEP`.
    pub step: Option<usize>,
    /// Index into `model.materials` of the last `*MATERIAL`.
    pub material: Option<usize>,
    /// The open `*PART` (name key) or `*INSTANCE` being read.
    pub part: Option<String>,
    pub in_assembly: bool,
    /// Chain of open option groups, outermost first (`[MATERIAL, HYPERELASTIC]`).
    pub groups: Vec<String>,
}

/// Decodes blocks into the model, collecting diagnostics.
pub struct Decoder<'a> {
    pub sources: &'a SourceMap,
    pub deck: &'a Deck,
    pub model: Model,
    pub diags: DiagnosticSink,
    pub scope: Scope,
    /// Work left for the end of decoding (references that may be defined later).
    pub pending: super::mesh::Pending,
}

impl<'a> Decoder<'a> {
    pub fn new(deck: &'a Deck) -> Self {
        Decoder {
            sources: &deck.sources,
            deck,
            model: Model::default(),
            diags: DiagnosticSink::new(),
            scope: Scope::default(),
            pending: Default::default(),
        }
    }

    pub fn emit(&mut self, d: Diagnostic) {
        self.diags.emit(d);
    }

    /// The text of a span.
    pub fn text(&self, span: Span) -> &'a str {
        self.sources.text(span)
    }

    // ----- fields -------------------------------------------------------------------

    /// A required real field.
    pub fn real(&mut self, f: Option<&Field<'_>>, what: &str, line: Span) -> Option<f64> {
        match f {
            Some(f) if !f.is_blank() => self.parse_real(f, what),
            _ => {
                self.missing_field(what, line);
                None
            }
        }
    }

    /// An optional real field (blank or absent gives `default`).
    pub fn real_or(&mut self, f: Option<&Field<'_>>, what: &str, default: f64) -> f64 {
        match f {
            Some(f) if !f.is_blank() => self.parse_real(f, what).unwrap_or(default),
            _ => default,
        }
    }

    fn parse_real(&mut self, f: &Field<'_>, what: &str) -> Option<f64> {
        match parse_f64(f.text) {
            Some(v) => Some(v),
            None => {
                self.emit(
                    Diagnostic::error(
                        "tread::deck::bad_number",
                        format!("{what}: `{}` is not a number", f.text),
                    )
                    .with_label(f.span, "expected a real number")
                    .with_help(
                        "write numbers like 1.5, 2., 1e-3 or 1.D-3; separate fields with commas",
                    ),
                );
                None
            }
        }
    }

    /// A required integer field.
    pub fn int(&mut self, f: Option<&Field<'_>>, what: &str, line: Span) -> Option<i64> {
        match f {
            Some(f) if !f.is_blank() => self.parse_int(f, what),
            _ => {
                self.missing_field(what, line);
                None
            }
        }
    }

    /// An optional integer field.
    pub fn int_or(&mut self, f: Option<&Field<'_>>, what: &str, default: i64) -> i64 {
        match f {
            Some(f) if !f.is_blank() => self.parse_int(f, what).unwrap_or(default),
            _ => default,
        }
    }

    fn parse_int(&mut self, f: &Field<'_>, what: &str) -> Option<i64> {
        match parse_i64(f.text) {
            Some(v) => Some(v),
            None => {
                self.emit(
                    Diagnostic::error(
                        "tread::deck::bad_integer",
                        format!("{what}: `{}` is not an integer", f.text),
                    )
                    .with_label(f.span, "expected an integer")
                    .with_help("labels, counts and degrees of freedom are whole numbers"),
                );
                None
            }
        }
    }

    /// A positive label (node, element): 1 ..= 2^31-1.
    pub fn label(&mut self, f: Option<&Field<'_>>, what: &str, line: Span) -> Option<u32> {
        let v = self.int(f, what, line)?;
        if v <= 0 || v > i32::MAX as i64 {
            let span = f.map(|f| f.span).unwrap_or(line);
            self.emit(
                Diagnostic::error(
                    "tread::deck::bad_label",
                    format!("{what} {v} is out of range"),
                )
                .with_label(span, "labels are positive integers")
                .with_help("use labels from 1 to 2147483647"),
            );
            return None;
        }
        Some(v as u32)
    }

    pub fn missing_field(&mut self, what: &str, line: Span) {
        self.emit(
            Diagnostic::error("tread::deck::missing_field", format!("{what} is missing"))
                .with_label(line, "on this data line")
                .with_help("see `tread keywords` for the data-line layout of this keyword"),
        );
    }

    // ----- parameters ---------------------------------------------------------------

    /// A parameter value as a label key (and its span), if present.
    pub fn param_label(&self, b: &Block, key: &str) -> Option<(String, String, Span)> {
        b.value(key)
            .map(|v| (v.label_key(), v.text.clone(), v.span))
    }

    /// A required label parameter; emits a diagnostic when missing (validation already
    /// reports required parameters, so this only returns None).
    pub fn required_label(&self, b: &Block, key: &str) -> Option<(String, String, Span)> {
        self.param_label(b, key)
    }

    /// A real parameter, if present and valid.
    pub fn param_real(&mut self, b: &Block, key: &str) -> Option<f64> {
        let v = b.value(key)?;
        parse_f64(&v.text)
    }

    /// An integer parameter, if present and valid.
    pub fn param_int(&mut self, b: &Block, key: &str) -> Option<i64> {
        let v = b.value(key)?;
        parse_i64(&v.text)
    }

    /// An integer parameter that must be at least `min`: a smaller value is an error at the
    /// value (`name` as the deck spells the key, `help` what to write instead).
    pub fn param_int_at_least(
        &mut self,
        b: &Block,
        key: &str,
        min: i64,
        name: &str,
        help: &str,
    ) -> Option<i64> {
        let n = self.param_int(b, key)?;
        if n < min {
            let span = b.value(key).map(|v| v.span)?;
            self.emit(
                Diagnostic::error(
                    "tread::deck::bad_value",
                    format!("{name} must be a whole number, at least {min} (found {n})"),
                )
                .with_label(span, "here")
                .with_help(help),
            );
            return Some(min);
        }
        Some(n)
    }

    /// A choice parameter's key (`TYPE=C3D8R` → `C3D8R`).
    pub fn param_choice(&self, b: &Block, key: &str) -> Option<String> {
        b.value(key).map(|v| v.value_key())
    }

    /// Report a problem at a block's keyword line.
    pub fn error_at(
        &mut self,
        span: Span,
        code: &'static str,
        msg: impl Into<String>,
        label: &str,
        help: &str,
    ) {
        self.emit(
            Diagnostic::error(code, msg)
                .with_label(span, label)
                .with_help(help),
        );
    }
}

/// Numbers as Abaqus reads them: Fortran `D` exponents, a trailing `.`, leading `+`.
pub fn parse_f64(s: &str) -> Option<f64> {
    if let Ok(v) = s.parse::<f64>() {
        return v.is_finite().then_some(v);
    }
    let t: String = s
        .chars()
        .map(|c| if c == 'd' || c == 'D' { 'e' } else { c })
        .collect();
    let t = t.trim();
    // `1.e5` and `1.+5` style.
    let v = t.parse::<f64>().ok().or_else(|| {
        let i = t
            .rfind(['+', '-'])
            .filter(|&i| i > 0 && !t[..i].ends_with('e'))?;
        format!("{}e{}", &t[..i], &t[i..]).parse().ok()
    })?;
    v.is_finite().then_some(v)
}

/// Integers; a real with no fractional part (`2.`, `2.0`) is accepted.
pub fn parse_i64(s: &str) -> Option<i64> {
    // Fast path for plain digits: labels in meshes are read millions of times.
    let b = s.as_bytes();
    if !b.is_empty() && b.len() <= 18 && b.iter().all(|c| c.is_ascii_digit()) {
        return Some(b.iter().fold(0i64, |acc, &c| acc * 10 + (c - b'0') as i64));
    }
    if let Ok(v) = s.parse::<i64>() {
        return Some(v);
    }
    let v = parse_f64(s)?;
    (v == v.trunc() && v.abs() < 9e15).then_some(v as i64)
}

/// Decode every block of a deck into a model, in order, then resolve what was left pending.
pub fn decode(deck: &Deck) -> (Model, DiagnosticSink) {
    let mut cx = Decoder::new(deck);
    cx.model.parameters = deck
        .parameter_defs
        .iter()
        .map(|d| (d.name.clone(), d.value.clone()))
        .collect();
    for block in &deck.blocks {
        decode_block(block, &mut cx);
    }
    super::mesh::finish(&mut cx);
    crate::model::validate::validate(&mut cx);
    let Decoder { model, diags, .. } = cx;
    (model, diags)
}

fn decode_block(block: &Block, cx: &mut Decoder<'_>) {
    if block.key.is_empty() {
        return; // a malformed keyword line, already reported
    }
    let Some(spec) = registry::lookup(&block.key) else {
        unknown_keyword(block, cx);
        if super::material::is_unmodelled_option(&block.key) {
            // An option tread does not model (*PLASTIC under *MATERIAL): its group stays open
            // so that the options after it are still read.
        } else if registry::is_not_yet_supported(&block.key) {
            // Options of an unsupported keyword (*REBAR LAYER under *SHELL SECTION) find
            // their parent and are skipped quietly by their decoders.
            cx.scope.groups = vec![block.key.clone()];
        } else {
            cx.scope.groups.clear();
        }
        return;
    };
    if !placement_ok(spec, block, cx) {
        return;
    }
    check_params(spec, block, cx);
    if spec.support == Support::Ignored {
        cx.emit(
            Diagnostic::warning("tread::deck::ignored_keyword", format!("{} has no effect in tread and is skipped", block.display()))
                .with_label(block.name.span, "skipped")
                .with_help("remove it to silence this warning; printed output comes from *NODE PRINT/*EL PRINT and the HDF5 file"),
        );
        return;
    }
    (spec.decode)(block, cx);
}

fn unknown_keyword(block: &Block, cx: &mut Decoder<'_>) {
    if registry::is_not_yet_supported(&block.key) {
        cx.emit(
            Diagnostic::error("tread::deck::not_supported", format!("not supported: {}", block.display()))
                .with_label(block.name.span, "tread does not read this keyword yet")
                .with_help("remove it or replace it by a supported keyword; `tread keywords` lists what tread reads"),
        );
        return;
    }
    let names = registry::all().iter().map(|s| s.name);
    let spaced = block.name.value.to_ascii_uppercase();
    let hint = did_you_mean(&spaced, names)
        .map(|s| format!("did you mean *{s}?"))
        .unwrap_or_else(|| "`tread keywords` lists the keywords tread reads".to_string());
    cx.emit(
        Diagnostic::error(
            "tread::deck::unknown_keyword",
            format!("unknown keyword {}", block.display()),
        )
        .with_label(
            block.name.span,
            "not an Abaqus or CalculiX keyword that tread knows",
        )
        .with_help(hint),
    );
}

fn placement_ok(spec: &KeywordSpec, block: &Block, cx: &mut Decoder<'_>) -> bool {
    let key = &block.key;
    match spec.placement {
        Placement::OptionOf(parents) => {
            let parent_keys: Vec<String> = parents.iter().map(|p| name_key(p)).collect();
            match cx
                .scope
                .groups
                .iter()
                .rposition(|g| parent_keys.contains(g))
            {
                Some(pos) => {
                    cx.scope.groups.truncate(pos + 1);
                    cx.scope.groups.push(key.clone());
                    true
                }
                None => {
                    let list: Vec<String> = parents.iter().map(|p| format!("*{p}")).collect();
                    cx.emit(
                        Diagnostic::error(
                            "tread::deck::misplaced_option",
                            format!("{} must follow {}", block.display(), list.join(" or ")),
                        )
                        .with_label(block.name.span, "no such keyword above it")
                        .with_help(format!(
                            "move it directly under the {} it belongs to",
                            list.join(" or ")
                        )),
                    );
                    false
                }
            }
        }
        Placement::Model if cx.scope.step.is_some() && key != "STEP" => {
            cx.emit(
                Diagnostic::error(
                    "tread::deck::model_data_in_step",
                    format!(
                        "{} is model data and cannot appear inside a step",
                        block.display()
                    ),
                )
                .with_label(block.name.span, "inside *STEP")
                .with_help("move it above the first *STEP"),
            );
            cx.scope.groups = vec![key.clone()];
            false
        }
        Placement::Step if cx.scope.step.is_none() => {
            cx.emit(
                Diagnostic::error(
                    "tread::deck::history_outside_step",
                    format!("{} belongs inside a *STEP", block.display()),
                )
                .with_label(block.name.span, "outside any step")
                .with_help("put it between *STEP and *END STEP"),
            );
            cx.scope.groups = vec![key.clone()];
            false
        }
        _ => {
            cx.scope.groups = vec![key.clone()];
            true
        }
    }
}

fn check_params(spec: &KeywordSpec, block: &Block, cx: &mut Decoder<'_>) {
    let keys: Vec<String> = spec.params.iter().map(registry::param_key).collect();
    let mut seen: Vec<&str> = Vec::new();
    for p in &block.params {
        let Some(i) = keys.iter().position(|k| *k == p.key) else {
            if spec.open_params {
                continue;
            }
            let hint = did_you_mean(&p.name.value, spec.params.iter().map(|s| s.name))
                .map(|s| format!("did you mean {s}?"))
                .unwrap_or_else(|| {
                    let all: Vec<&str> = spec.params.iter().map(|s| s.name).collect();
                    if all.is_empty() {
                        format!("*{} takes no parameters", spec.name)
                    } else {
                        format!("*{} takes {}", spec.name, all.join(", "))
                    }
                });
            cx.emit(
                Diagnostic::error(
                    "tread::deck::unknown_parameter",
                    format!(
                        "{} has no parameter {}",
                        block.display(),
                        p.name.value.to_ascii_uppercase()
                    ),
                )
                .with_label(p.name.span, "unknown parameter")
                .with_help(hint),
            );
            continue;
        };
        if seen.contains(&p.key.as_str()) {
            cx.emit(
                Diagnostic::error(
                    "tread::deck::duplicate_parameter",
                    format!("{} is given twice", p.name.value.to_ascii_uppercase()),
                )
                .with_label(p.span, "again here")
                .with_help("give each parameter once"),
            );
        }
        seen.push(&p.key);
        let ps = &spec.params[i];
        check_value(ps, p, block, cx);
    }
    for (ps, key) in spec.params.iter().zip(&keys) {
        if ps.required && !block.params.iter().any(|p| p.key == *key) {
            cx.emit(
                Diagnostic::error(
                    "tread::deck::missing_parameter",
                    format!("{} needs {}", block.display(), ps.name),
                )
                .with_label(block.name.span, format!("{} missing", ps.name))
                .with_help(format!("{}: {}", ps.name, ps.doc)),
            );
        }
    }
}

fn check_value(
    ps: &registry::ParamSpec,
    p: &crate::deck::syntax::Param,
    block: &Block,
    cx: &mut Decoder<'_>,
) {
    let needs_value = !matches!(ps.kind, ParamKind::Flag);
    let Some(v) = &p.value else {
        if needs_value {
            cx.emit(
                Diagnostic::error(
                    "tread::deck::parameter_needs_value",
                    format!("{} needs a value", ps.name),
                )
                .with_label(p.span, "no value")
                .with_help(format!("write {}=...: {}", ps.name, ps.doc)),
            );
        }
        return;
    };
    let bad = |cx: &mut Decoder<'_>, expected: &str, help: String| {
        cx.emit(
            Diagnostic::error(
                "tread::deck::bad_parameter_value",
                format!(
                    "{}={} is not valid for {}",
                    ps.name,
                    v.text,
                    block.display()
                ),
            )
            .with_label(v.span, expected.to_string())
            .with_help(help),
        );
    };
    match ps.kind {
        ParamKind::Flag => {
            if !v.text.is_empty() {
                let k = v.value_key();
                if !matches!(k.as_str(), "YES" | "NO" | "ON" | "OFF") {
                    bad(
                        cx,
                        "a flag takes no value (or YES/NO)",
                        format!("write just {}", ps.name),
                    );
                }
            }
        }
        ParamKind::Int => {
            if parse_i64(&v.text).is_none() {
                bad(
                    cx,
                    "expected an integer",
                    format!("{}: {}", ps.name, ps.doc),
                );
            }
        }
        ParamKind::Real => {
            if parse_f64(&v.text).is_none() {
                bad(cx, "expected a number", format!("{}: {}", ps.name, ps.doc));
            }
        }
        ParamKind::Choice(choices) => {
            let k = v.value_key();
            if !choices.iter().any(|c| name_key(c) == k) {
                let hint = did_you_mean(&v.text, choices.iter().copied())
                    .map(|s| format!("did you mean {s}?"))
                    .unwrap_or_else(|| format!("{} is one of: {}", ps.name, choices.join(", ")));
                bad(cx, "not one of the accepted values", hint);
            }
        }
        ParamKind::Label | ParamKind::File | ParamKind::Text => {
            if v.text.trim().is_empty() {
                bad(cx, "empty value", format!("{}: {}", ps.name, ps.doc));
            }
        }
    }
}

/// Label key of free text (set names in data lines).
pub fn key_of_label(text: &str) -> String {
    label_key(text)
}

//! "The same model" for the round trip: two models are the same when their debug renderings
//! agree once deck positions are masked.
//!
//! The model types keep the deck span of every definition (`Span`, `Option<Span>` in
//! `Constant`, `NameRef::span`, `origin` fields, a `Vec<Span>` per set), and these differ
//! between a deck and the deck written from it. [`span_free`] renders a model with
//! `{:?}` and then
//! - replaces every `Span { .. }` by `§`, `Some(§)` and `None` in the span fields (`span`,
//!   `origin`, `procedure_origin`, `end`) by `§` (whether a constant was written or
//!   implied is a matter of the text, not of the model), and runs of spans (`[§, §]`) by one;
//! - sorts the entries of hash maps (the name indexes, whose iteration order is random).
//!
//! Everything else (every value, name, key, index, flag and order) must agree exactly.

use crate::model::Model;

/// The model's debug rendering with deck positions masked and hash maps sorted.
pub fn span_free(model: &Model) -> String {
    let text = format!("{model:?}");
    let text = mask_spans(&text);
    sort_maps(&text)
}

/// Whether two models are the same but for deck positions.
pub fn same_model(a: &Model, b: &Model) -> bool {
    span_free(a) == span_free(b)
}

/// Where two renderings first differ, with some context of each (None when equal).
pub fn first_difference(a: &str, b: &str) -> Option<String> {
    if a == b {
        return None;
    }
    let i = a
        .bytes()
        .zip(b.bytes())
        .position(|(x, y)| x != y)
        .or((a.len() != b.len()).then(|| a.len().min(b.len())))?;
    let window = |s: &str| {
        let mut lo = i.saturating_sub(300);
        while !s.is_char_boundary(lo) {
            lo -= 1;
        }
        let mut hi = (i + 200).min(s.len());
        while !s.is_char_boundary(hi) {
            hi += 1;
        }
        s[lo..hi].to_string()
    };
    Some(format!(
        "first difference at byte {i}:\n  left:  …{}…\n  right: …{}…",
        window(a),
        window(b)
    ))
}

const SPAN: &str = "Span { file: FileId(";
const MASK: char = '§';
/// Fields whose `None` means "no deck position" (masked like a span).
const SPAN_FIELDS: [&str; 4] = ["span: ", "origin: ", "procedure_origin: ", "end: "];

/// One pass over the rendering: every `Span { .. }` and `Some(Span { .. })` becomes `§`,
/// `None` in a span field (`span`, `origin`, `procedure_origin`, `end`; matched as the end
/// of the field name, like `xend`) becomes `§`, and a run `§, §, …` becomes one `§`.
fn mask_spans(text: &str) -> String {
    let mut out = String::with_capacity(text.len() / 2);
    // Byte offsets into `text`: where copying resumes, and the next of each pattern
    // (each searched for again only once passed, so the pass stays linear).
    let mut at = 0;
    let find = |pattern: &str, from: usize| text[from..].find(pattern).map(|i| from + i);
    let mut next_span = find(SPAN, 0);
    let mut next_none = find("None", 0);
    loop {
        let (i, is_span) = match (next_span, next_none) {
            (None, None) => break,
            (Some(i), None) => (i, true),
            (None, Some(j)) => (j, false),
            (Some(i), Some(j)) => (i.min(j), i < j),
        };
        out.push_str(&text[at..i]);
        if is_span {
            let after = &text[i..];
            let mut end = after.find(" }").map_or(after.len(), |j| j + 2);
            // `Some(Span { .. })` is masked whole.
            if out.ends_with("Some(") && after[end..].starts_with(')') {
                out.truncate(out.len() - "Some(".len());
                end += 1;
            }
            push_mask(&mut out);
            at = i + end;
        } else {
            if SPAN_FIELDS.iter().any(|f| out.ends_with(f)) {
                push_mask(&mut out);
            } else {
                out.push_str("None");
            }
            at = i + "None".len();
        }
        if next_span.is_some_and(|p| p < at) {
            next_span = find(SPAN, at);
        }
        if next_none.is_some_and(|p| p < at) {
            next_none = find("None", at);
        }
    }
    out.push_str(&text[at..]);
    out
}

/// Push `§`, or extend the run when the output ends with `§, `.
fn push_mask(out: &mut String) {
    if out.ends_with("§, ") {
        out.truncate(out.len() - ", ".len());
    } else {
        out.push(MASK);
    }
}

/// Sort the entries of every `{k: v, ...}` map rendering (a brace not opened by a struct
/// name).
fn sort_maps(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    let mut copied = 0;
    while i < b.len() {
        match b[i] {
            b'"' => i = skip_string(b, i),
            b'{' if is_map_open(b, i) => {
                let close = matching_brace(b, i);
                out.push_str(&text[copied..=i]);
                let inner = sort_maps(&text[i + 1..close]);
                let mut entries = split_top_level(&inner);
                entries.sort_unstable();
                out.push_str(&entries.join(", "));
                out.push('}');
                i = close + 1;
                copied = i;
            }
            _ => i += 1,
        }
    }
    out.push_str(&text[copied..]);
    out
}

/// A struct's brace follows `Name `; a map's follows `: `, `(`, `[` or `, `.
fn is_map_open(b: &[u8], i: usize) -> bool {
    if i >= 2 && b[i - 1] == b' ' {
        let c = b[i - 2];
        !(c.is_ascii_alphanumeric() || c == b'_' || c == b'>')
    } else {
        true
    }
}

/// Index just past the string literal starting at `i`.
fn skip_string(b: &[u8], mut i: usize) -> usize {
    i += 1;
    while i < b.len() {
        match b[i] {
            b'\\' => i += 2,
            b'"' => return i + 1,
            _ => i += 1,
        }
    }
    b.len()
}

/// The bytes of a rendering outside string literals, each with its bracket depth: the
/// one scanner of [`matching_brace`] and [`split_top_level`]. An opening bracket counts
/// as inside what it opens, a closing one as outside what it closes, so the brackets of a
/// top-level group are at depth 1 and 0.
struct Brackets<'t> {
    b: &'t [u8],
    i: usize,
    depth: isize,
}

impl<'t> Brackets<'t> {
    fn new(b: &'t [u8]) -> Self {
        Brackets { b, i: 0, depth: 0 }
    }
}

impl Iterator for Brackets<'_> {
    /// (index, byte, depth after the byte)
    type Item = (usize, u8, isize);

    fn next(&mut self) -> Option<Self::Item> {
        while self.b.get(self.i) == Some(&b'"') {
            self.i = skip_string(self.b, self.i);
        }
        let i = self.i;
        let c = *self.b.get(i)?;
        match c {
            b'{' | b'(' | b'[' => self.depth += 1,
            b'}' | b')' | b']' => self.depth -= 1,
            _ => {}
        }
        self.i += 1;
        Some((i, c, self.depth))
    }
}

/// Index of the bracket that closes the one at `open`.
fn matching_brace(b: &[u8], open: usize) -> usize {
    Brackets::new(&b[open..])
        .find(|&(_, c, depth)| depth == 0 && matches!(c, b'}' | b')' | b']'))
        .map_or(b.len() - 1, |(i, _, _)| open + i)
}

/// Entries separated by `, ` outside brackets and strings.
fn split_top_level(text: &str) -> Vec<&str> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut start = 0;
    for (i, c, depth) in Brackets::new(b) {
        if c == b',' && depth == 0 && b.get(i + 1) == Some(&b' ') {
            out.push(&text[start..i]);
            start = i + 2;
        }
    }
    if start < text.len() {
        out.push(&text[start..]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Requirement: spans of any kind are masked, maps are sorted, values are kept.
    #[test]
    fn masks_spans_and_sorts_maps() {
        let t = "A { x: Span { file: FileId(0), start: 1, end: 2 }, c: Constant { value: 1.0, span: None }, d: Constant { value: 2.0, span: Some(Span { file: FileId(3), start: 9, end: 12 }) }, o: [Span { file: FileId(0), start: 1, end: 2 }, Span { file: FileId(0), start: 5, end: 7 }], by_key: {\"B\": 1, \"A\": 0}, s: Some({2: 1, 1: 0}) }";
        let r = sort_maps(&mask_spans(t));
        assert_eq!(
            r,
            "A { x: §, c: Constant { value: 1.0, span: § }, d: Constant { value: 2.0, span: § }, o: [§], by_key: {\"A\": 0, \"B\": 1}, s: Some({1: 0, 2: 1}) }"
        );
        let changed = t.replace("value: 2.0", "value: 2.5");
        assert_ne!(sort_maps(&mask_spans(&changed)), r);
    }

    /// Requirement: brackets and `, ` inside string literals (escaped quotes included) do
    /// not count; nested groups are one entry.
    #[test]
    fn scanner_skips_strings_and_nested_groups() {
        let t = r#"{"a, [b": (1, 2), "c\"}": {x: [3, 4]}, d: 5}"#;
        assert_eq!(matching_brace(t.as_bytes(), 0), t.len() - 1);
        assert_eq!(matching_brace(t.as_bytes(), 10), 15);
        assert_eq!(
            split_top_level(&t[1..t.len() - 1]),
            [r#""a, [b": (1, 2)"#, r#""c\"}": {x: [3, 4]}"#, "d: 5"]
        );
    }
}

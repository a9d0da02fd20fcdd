//! `*SOLID SECTION`, `*MEMBRANE SECTION`, `*SURFACE SECTION` (each with its `*REBAR LAYER`
//! options), `*SPRING`, `*DASHPOT`, `*MASS`, `*ROTARY INERTIA` and `*REBAR`.
//!
//! Losses: `*SOLID SECTION, OFFSET=` and `*MEMBRANE SECTION, POISSON=` are not kept.

use super::{name, num, push_line, text_name, Writer};
use crate::model::material::{Constant, NameRef};
use crate::model::section::{
    Discrete, DiscreteLaw, RebarGeometry, RebarHost, RebarLine, SectionKind,
};
use std::fmt::Write;

fn r(n: &NameRef) -> String {
    name(&n.name, &n.key)
}

fn opt_param(s: &mut String, key: &str, n: &Option<NameRef>) {
    if let Some(n) = n {
        let _ = write!(s, ", {key}={}", r(n));
    }
}

fn c(x: &Option<Constant>) -> String {
    x.map_or(String::new(), |c| num(c.value))
}

pub fn write_sections(w: &Writer<'_>, s: &mut String) {
    for section in &w.model.sections.list[w.window.lists.sections.clone()] {
        let elset = r(&section.elset);
        match &section.kind {
            SectionKind::Solid {
                material,
                orientation,
                controls,
                thickness,
            } => {
                let _ = write!(
                    s,
                    "*SOLID SECTION, ELSET={elset}, MATERIAL={}",
                    r(&material.name)
                );
                opt_param(s, "ORIENTATION", orientation);
                opt_param(s, "CONTROLS", controls);
                s.push('\n');
                if let Some(t) = thickness {
                    let _ = writeln!(s, "{}", num(t.value));
                }
            }
            SectionKind::Membrane {
                material,
                orientation,
                thickness,
                poisson,
            } => {
                let _ = write!(
                    s,
                    "*MEMBRANE SECTION, ELSET={elset}, MATERIAL={}",
                    r(&material.name)
                );
                opt_param(s, "ORIENTATION", orientation);
                if let Some(nu) = poisson {
                    let _ = write!(s, ", POISSON={}", num(*nu));
                }
                let _ = writeln!(s, "\n{}", num(thickness.value));
            }
            SectionKind::Surface { density } => {
                let _ = write!(s, "*SURFACE SECTION, ELSET={elset}");
                if let Some(d) = density {
                    let _ = write!(s, ", DENSITY={}", num(*d));
                }
                s.push('\n');
            }
            SectionKind::Spring(d) => discrete(s, "SPRING", &elset, d),
            SectionKind::Dashpot(d) => discrete(s, "DASHPOT", &elset, d),
            SectionKind::Mass { mass } => {
                let _ = writeln!(s, "*MASS, ELSET={elset}\n{}", num(mass.value));
            }
            SectionKind::RotaryInertia {
                inertia,
                orientation,
            } => {
                let _ = write!(s, "*ROTARY INERTIA, ELSET={elset}");
                opt_param(s, "ORIENTATION", orientation);
                s.push('\n');
                let f: Vec<String> = inertia.iter().map(|c| num(c.value)).collect();
                push_line(s, &f);
            }
        }
        if !section.rebar_layers.is_empty() {
            s.push_str("*REBAR LAYER\n");
            for l in &section.rebar_layers {
                let mut f = vec![
                    text_name(&l.name),
                    num(l.area.value),
                    num(l.spacing.value),
                    num(l.position.value),
                    r(&l.material.name),
                    num(l.angle.value),
                ];
                if let Some(o) = &l.orientation {
                    f.push(r(o));
                }
                push_line(s, &f);
            }
        }
    }
    for rebar in &w.model.sections.rebar[w.window.lists.rebar.clone()] {
        let (host, geometry) = (rebar.host.keyword(), rebar.geometry.keyword());
        let _ = write!(
            s,
            "*REBAR, ELEMENT={host}, MATERIAL={}, NAME={}, GEOMETRY={geometry}",
            r(&rebar.material.name),
            text_name(&rebar.name)
        );
        opt_param(s, "ORIENTATION", &rebar.orientation);
        s.push('\n');
        for l in &rebar.layers {
            rebar_line(s, rebar.host, rebar.geometry, l);
        }
    }
}

/// One `*REBAR` data line in the layout of its host and geometry (see
/// `keywords::section::rebar`).
fn rebar_line(s: &mut String, host: RebarHost, geometry: RebarGeometry, l: &RebarLine) {
    let small = |x: Option<u8>| x.map_or(String::new(), |v| v.to_string());
    let mut f = vec![r(&l.elements), num(l.area.value), num(l.spacing.value)];
    match (host, geometry) {
        (RebarHost::Continuum, RebarGeometry::Isoparametric) => {
            f.extend([
                c(&l.angle),
                c(&l.position),
                small(l.edge),
                small(l.isodirection),
            ]);
        }
        (RebarHost::Continuum, RebarGeometry::Skew) => {
            f.extend([c(&l.angle), String::new(), small(l.isodirection)]);
            push_line(s, &f);
            // Second line: fractional distances along edges 1..4 (the model keeps the
            // first nonzero one).
            let mut g = vec!["0.0".to_string(); 4];
            if let (Some(e), Some(p)) = (l.edge, l.position) {
                if (1..=4).contains(&e) {
                    g[e as usize - 1] = num(p.value);
                }
            }
            push_line(s, &g);
            return;
        }
        (RebarHost::Shell, RebarGeometry::Isoparametric) => {
            f.extend([c(&l.position), small(l.edge)]);
        }
        (RebarHost::Shell, RebarGeometry::Skew) => {
            f.extend([c(&l.position), c(&l.angle)]);
        }
        (RebarHost::Membrane, RebarGeometry::Isoparametric) => f.push(small(l.edge)),
        (RebarHost::Membrane, RebarGeometry::Skew) => f.push(c(&l.angle)),
    }
    while f.last().is_some_and(String::is_empty) {
        f.pop();
    }
    push_line(s, &f);
}

fn discrete(s: &mut String, kw: &str, elset: &str, d: &Discrete) {
    let _ = write!(s, "*{kw}, ELSET={elset}");
    opt_param(s, "ORIENTATION", &d.orientation);
    if matches!(d.law, DiscreteLaw::Nonlinear(_)) {
        s.push_str(", NONLINEAR");
    }
    s.push('\n');
    if !d.dofs.is_empty() {
        let f: Vec<String> = d.dofs.iter().map(u8::to_string).collect();
        push_line(s, &f);
    }
    match &d.law {
        DiscreteLaw::Linear(k) => {
            let _ = writeln!(s, "{}", num(k.value));
        }
        DiscreteLaw::Nonlinear(table) => {
            for &(force, x) in table {
                let _ = writeln!(s, "{}, {}", num(force), num(x));
            }
        }
    }
}

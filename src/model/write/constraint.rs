//! `*RIGID BODY`, `*COUPLING` with `*KINEMATIC` or `*DISTRIBUTING`, CalculiX's
//! `*DISTRIBUTING COUPLING`, `*EQUATION`, `*EMBEDDED ELEMENT` and `*TIE`.
//!
//! Losses: `*DISTRIBUTING, COUPLING=` (CONTINUUM is the only one read) and `*TIE`'s TYPE=,
//! NO ROTATION and NO THICKNESS are not kept; a coupling without `*KINEMATIC` or
//! `*DISTRIBUTING` is written without either.

use super::{name, num, push_line, text_name, Writer};
use crate::model::constraint::{CouplingKind, DistributingWeight, RefNodePosition};
use std::fmt::Write;

/// Runs of consecutive dofs as `first, last` data lines.
fn dof_lines(s: &mut String, dofs: &[u8]) {
    let mut i = 0;
    while i < dofs.len() {
        let mut j = i;
        while j + 1 < dofs.len() && dofs[j + 1] == dofs[j] + 1 {
            j += 1;
        }
        let _ = writeln!(s, "{}, {}", dofs[i], dofs[j]);
        i = j + 1;
    }
}

pub fn write_constraints(w: &Writer<'_>, s: &mut String) {
    let m = w.model;
    let surface = |i: usize| {
        let x = &m.surfaces.list[i];
        name(&x.name, &x.key)
    };
    for r in &m.constraints.rigid_bodies {
        s.push_str("*RIGID BODY");
        if let Some(n) = r.ref_node {
            let _ = write!(s, ", REF NODE={}", w.node(n));
        }
        if let Some(n) = r.rot_node {
            let _ = write!(s, ", ROT NODE={}", w.node(n));
        }
        if let Some(e) = r.elset {
            let _ = write!(s, ", ELSET={}", w.elset(e));
        }
        if let Some(n) = r.tie_nset {
            let _ = write!(s, ", TIE NSET={}", w.nset(n));
        }
        if let Some(n) = r.pin_nset {
            let _ = write!(s, ", PIN NSET={}", w.nset(n));
        }
        if let Some(a) = r.analytical_surface {
            let _ = write!(s, ", ANALYTICAL SURFACE={}", surface(a));
        }
        if r.position == RefNodePosition::CenterOfMass {
            s.push_str(", POSITION=CENTER OF MASS");
        }
        if r.isothermal {
            s.push_str(", ISOTHERMAL=YES");
        }
        s.push('\n');
    }
    for c in &m.constraints.couplings {
        if let Some(elset) = c.name.strip_prefix("DISTRIBUTING COUPLING ") {
            // CalculiX's element form: the name is derived from the ELSET.
            let key = c
                .key
                .strip_prefix("DISTRIBUTING COUPLING ")
                .unwrap_or(elset);
            let _ = writeln!(s, "*DISTRIBUTING COUPLING, ELSET={}", name(elset, key));
            for &(target, weight) in &c.weighted_nodes {
                let _ = writeln!(s, "{}, {}", w.node_ref(target), num(weight));
            }
            continue;
        }
        let _ = write!(s, "*COUPLING, CONSTRAINT NAME={}", name(&c.name, &c.key));
        if let Some(n) = c.ref_node {
            let _ = write!(s, ", REF NODE={}", w.node(n));
        }
        if let Some(i) = c.surface {
            let _ = write!(s, ", SURFACE={}", surface(i));
        }
        if let Some(r) = c.influence_radius {
            let _ = write!(s, ", INFLUENCE RADIUS={}", num(r));
        }
        if let Some(o) = c.orientation {
            let o = &m.orientations.list[o];
            let _ = write!(s, ", ORIENTATION={}", name(&o.name, &o.key));
        }
        s.push('\n');
        match &c.kind {
            CouplingKind::Undefined => {}
            CouplingKind::Kinematic { dofs } => {
                s.push_str("*KINEMATIC\n");
                dof_lines(s, dofs);
            }
            CouplingKind::Distributing { dofs, weighting } => {
                let method = match weighting {
                    DistributingWeight::Uniform => "UNIFORM",
                    DistributingWeight::Linear => "LINEAR",
                    DistributingWeight::Quadratic => "QUADRATIC",
                    DistributingWeight::Cubic => "CUBIC",
                };
                let _ = writeln!(s, "*DISTRIBUTING, WEIGHTING METHOD={method}");
                dof_lines(s, dofs);
            }
        }
    }
    for e in &m.constraints.equations {
        s.push_str("*EQUATION\n");
        let _ = writeln!(s, "{}", e.terms.len());
        for chunk in e.terms.chunks(4) {
            let mut f = Vec::new();
            for t in chunk {
                f.push(w.node_ref(t.node));
                f.push(t.dof.to_string());
                f.push(num(t.coefficient));
            }
            push_line(s, &f);
        }
    }
    for e in &m.constraints.embedded {
        s.push_str("*EMBEDDED ELEMENT");
        if let Some(h) = e.host {
            let _ = write!(s, ", HOST ELSET={}", w.elset(h));
        }
        let _ = write!(
            s,
            ", ROUNDOFF TOLERANCE={}, EXTERIOR TOLERANCE={}",
            num(e.roundoff_tolerance),
            num(e.exterior_tolerance)
        );
        if let Some(a) = e.absolute_exterior_tolerance {
            let _ = write!(s, ", ABSOLUTE EXTERIOR TOLERANCE={}", num(a));
        }
        s.push('\n');
        for chunk in e.embedded.chunks(8) {
            let f: Vec<String> = chunk.iter().map(|&r| w.elem_ref(r)).collect();
            push_line(s, &f);
        }
    }
    for t in &m.constraints.ties {
        let _ = write!(s, "*TIE, NAME={}", text_name(&t.name));
        if let Some(p) = t.position_tolerance {
            let _ = write!(s, ", POSITION TOLERANCE={}", num(p));
        }
        if !t.adjust {
            s.push_str(", ADJUST=NO");
        }
        if let Some(f) = &t.formulation {
            let _ = write!(s, ", TYPE={f}");
        }
        if t.no_rotation {
            s.push_str(", NO ROTATION");
        }
        if t.no_thickness {
            s.push_str(", NO THICKNESS");
        }
        s.push('\n');
        // A tie whose surfaces did not resolve was reported; the model keeps nothing of it.
        if let (Some(slave), Some(master)) = (t.slave, t.master) {
            let _ = writeln!(s, "{}, {}", surface(slave), surface(master));
        }
    }
}

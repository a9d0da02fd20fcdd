//! `*TIE` (issues 2 and 3): two meshes of different density tied across a face, the tire's
//! tread-to-carcass and mesh-refinement case. Decks are written here, run through the
//! library and read back from the ODB.

use crate::common::{ok, run_text};
use tread::output::{ElementVariable, NodalVariable, Odb};

/// A block [0, 1]² × [z0, z0 + h] of n × n × 1 elements `element` (C3D8 or C3D8H), node
/// labels from `first` (1 + first + i + (n+1) j + (n+1)² k), element labels from `first`,
/// elements in ELSET `name`, its bottom and top nodes in NSETs `{name}B`, `{name}T`.
fn slab(name: &str, n: usize, z0: f64, h: f64, first: usize, element: &str) -> String {
    let id = |i: usize, j: usize, k: usize| first + 1 + i + (n + 1) * (j + (n + 1) * k);
    let mut s = format!("*NODE, NSET={name}N\n");
    for k in 0..=1 {
        for j in 0..=n {
            for i in 0..=n {
                s += &format!(
                    "{}, {}, {}, {}\n",
                    id(i, j, k),
                    i as f64 / n as f64,
                    j as f64 / n as f64,
                    z0 + h * k as f64
                );
            }
        }
    }
    s += &format!("*ELEMENT, TYPE={element}, ELSET={name}\n");
    s += &crate::common::hex_elements([n, n, 1], first + 1, id);
    for (suffix, k) in [("B", 0), ("T", 1)] {
        s += &format!("*NSET, NSET={name}{suffix}\n");
        for j in 0..=n {
            for i in 0..=n {
                s += &format!("{},\n", id(i, j, k));
            }
        }
    }
    s
}

/// Two slabs on top of each other: LOWER (n_lower², z ∈ [0, 1]) and UPPER (n_upper², z ∈ [1,
/// 2]) with their own nodes at z = 1; UPPER's bottom faces (slave) tied to LOWER's top faces
/// (master); linear elastic E = 100, ν = 0.3.
fn tied_slabs(n_lower: usize, n_upper: usize, element: &str, tie: &str) -> String {
    format!(
        "{}{}*SURFACE, NAME=MASTER\nLOWER, S2\n*SURFACE, NAME=SLAVE\nUPPER, S1\n\
         {tie}\nSLAVE, MASTER\n\
         *MATERIAL, NAME=STEEL\n*ELASTIC\n100., 0.3\n*DENSITY\n1.\n\
         *SOLID SECTION, ELSET=LOWER, MATERIAL=STEEL\n*SOLID SECTION, ELSET=UPPER, MATERIAL=STEEL\n",
        slab("LOWER", n_lower, 0.0, 1.0, 0, element),
        slab("UPPER", n_upper, 1.0, 1.0, 1000, element)
    )
}

/// Uniaxial tension of the tied slabs (rollers at z = 0, U3 = 0.02 at z = 2, no NLGEOM):
/// the largest deviation of any element's stress from the uniform S33 = E ε = 1 (other
/// components 0), and of any node's displacement from the linear field.
fn patch_deviation(n_lower: usize, n_upper: usize) -> (f64, f64) {
    let deck = format!(
        "{}*BOUNDARY\nLOWERB, 3, 3\n1, 1, 2\n{}, 2, 2\n\
         *STEP\n*STATIC\n1., 1.\n*BOUNDARY\nUPPERT, 3, 3, 0.02\n\
         *OUTPUT, FIELD\n*NODE OUTPUT\nU\n*ELEMENT OUTPUT\nS\n*END STEP\n",
        tied_slabs(n_lower, n_upper, "C3D8", "*TIE, NAME=GLUE, ADJUST=NO"),
        n_lower + 1
    );
    let (_dir, result) = run_text(&format!("patch{n_lower}{n_upper}"), &deck);
    let summary = ok(result);
    let odb = Odb::open(&summary.odb).unwrap();
    let step = &odb.step_names().unwrap()[0];
    let last = odb.frames(step).unwrap().len() - 1;
    let stress = odb.element_field(step, ElementVariable::S, last).unwrap();
    let components = stress.components.len();
    let mut s_dev = 0.0f64;
    for (k, v) in stress.values.iter().enumerate() {
        let expected = if stress.components[k % components] == "33" {
            1.0
        } else {
            0.0
        };
        s_dev = s_dev.max((v - expected).abs());
    }
    let u = odb.nodal_field(step, NodalVariable::U, last).unwrap();
    let x = odb.model().unwrap().coordinates;
    let (eps, nu) = (0.01, 0.3);
    let mut u_dev = 0.0f64;
    for (x0, un) in x.iter().zip(&u) {
        let exact = [-nu * eps * x0[0], -nu * eps * x0[1], eps * x0[2]];
        for i in 0..3 {
            u_dev = u_dev.max((un[i] - exact[i]).abs());
        }
    }
    (s_dev, u_dev)
}

/// Requirement (patch test across a tie): a 2 × 2 slab tied under a 4 × 4 slab (the finer
/// mesh is the slave, its nodes on the coarse faces' edges where the coarse shape functions
/// kink) carries a uniform uniaxial stress: every element's S within 1e-8 of S33 = E ε, every
/// node on the linear displacement field within 1e-12. With a 3 × 3 slave the coarse kinks
/// fall inside slave faces and node-to-surface ties are not exact (printed, not asserted:
/// this is the formulation's known limit, shared with CalculiX).
#[test]
fn tied_meshes_of_different_density_pass_the_patch_test() {
    let (s_dev, u_dev) = patch_deviation(2, 4);
    let (s_dev3, u_dev3) = patch_deviation(2, 3);
    eprintln!(
        "patch 2|4: S deviation {s_dev:.2e}, U deviation {u_dev:.2e}; 2|3: S {s_dev3:.2e}, U {u_dev3:.2e}"
    );
    assert!(s_dev < 1e-8, "stress deviates by {s_dev}");
    assert!(u_dev < 1e-12, "displacement deviates by {u_dev}");
}

/// A nodal vector field by reference position: (X, value) per node.
type NodeField = Vec<([f64; 3], [f64; 3])>;

/// The displacement field at the end of the deck's first step, by reference position.
fn end_field(name: &str, deck: &str) -> NodeField {
    let (_dir, result) = run_text(name, deck);
    odb_end_field(&Odb::open(&ok(result).odb).unwrap())
}

/// The displacement field at the end of the first step of `odb`, by reference position.
fn odb_end_field(odb: &Odb) -> NodeField {
    let s = &odb.step_names().unwrap()[0];
    let last = odb.frames(s).unwrap().len() - 1;
    let u = odb.nodal_field(s, NodalVariable::U, last).unwrap();
    odb.model()
        .unwrap()
        .coordinates
        .into_iter()
        .zip(u)
        .collect()
}

/// The largest difference between two fields at the nodes of `a` (matched by position) and
/// the largest displacement of `b`.
fn field_difference(a: &NodeField, b: &NodeField) -> (f64, f64) {
    let mut worst = 0.0f64;
    let mut largest = 0.0f64;
    for (x, u) in a {
        let (_, ub) = b
            .iter()
            .find(|(xb, _)| (0..3).all(|i| (xb[i] - x[i]).abs() < 1e-12))
            .expect("same node positions");
        for i in 0..3 {
            worst = worst.max((u[i] - ub[i]).abs());
            largest = largest.max(ub[i].abs());
        }
    }
    (worst, largest)
}

/// Requirement (tie in implicit and explicit dynamics): two 2 × 2 slabs tied on matching
/// faces (their own nodes at z = 1) move like one 2 × 2 × 2 block with shared nodes under a
/// step pull, every node within 1e-10 of the merged mesh's displacement: in `*DYNAMIC` (the
/// slave nodes' mass travels to their masters) and in `*DYNAMIC EXPLICIT`, where the wave the
/// pull sends down the bar passes the tie as in the one-block bar (the U3 history of a node
/// on the tie, and the end field). Explicit eliminates the slaves: their lumped mass and
/// forces move to the masters, their motion is interpolated from them.
#[test]
fn matching_tie_moves_like_a_merged_mesh_in_dynamics() {
    let step = "*STEP\n*DYNAMIC, ALPHA=0., DIRECT\n0.05, 0.5\n*BOUNDARY\nTOPN, 3, 3, 0.05\n\
         *OUTPUT, FIELD\n*NODE OUTPUT\nU\n*END STEP\n";
    let support = "*BOUNDARY\nBOTTOMN, 3, 3\n1, 1, 2\n3, 2, 2\n";
    let tied = format!(
        "{}*NSET, NSET=TOPN\nUPPERT\n*NSET, NSET=BOTTOMN\nLOWERB\n{support}{step}",
        tied_slabs(2, 2, "C3D8", "*TIE, NAME=GLUE")
    );
    let merged = format!(
        "{}*MATERIAL, NAME=STEEL\n*ELASTIC\n100., 0.3\n*DENSITY\n1.\n\
         *SOLID SECTION, ELSET=EALL, MATERIAL=STEEL\n\
         *NSET, NSET=TOPN\nTOP\n*NSET, NSET=BOTTOMN\nBOTTOM\n{support}{step}",
        crate::rigid_body::block(2, 2, 1.0, 2.0, "C3D8")
    );
    let (worst, largest) =
        field_difference(&end_field("tied", &tied), &end_field("merged", &merged));
    eprintln!("tied vs merged, *DYNAMIC: largest difference {worst:.2e} (largest U {largest:.3e})");
    assert!(largest > 1e-3, "the block did not move");
    assert!(
        worst < 1e-10,
        "tied mesh differs from the merged one by {worst}"
    );

    // Explicit: the pull ramps up over the first 0.05 (the bar's dilatational transit time
    // is 2 / 11.6 = 0.17), then the wave runs back and forth; a history of the interface
    // node at the centre (z = 1: node 14 of the merged block, 5 of LOWER's top).
    let explicit = |deck: &str, centre: u32| {
        deck.replace(
            "*DYNAMIC, ALPHA=0., DIRECT\n0.05, 0.5\n*BOUNDARY\nTOPN, 3, 3, 0.05\n",
            "*DYNAMIC, EXPLICIT\n, 0.4\n*BOUNDARY, AMPLITUDE=PULL\nTOPN, 3, 3, 0.05\n\
             *OUTPUT, HISTORY, TIME INTERVAL=0.01\n*NODE OUTPUT, NSET=CENTRE\nU3\n",
        )
        .replace(
            support,
            &format!("{support}*AMPLITUDE, NAME=PULL\n0., 0., 0.05, 1., 1., 1.\n*NSET, NSET=CENTRE\n{centre}\n"),
        )
    };
    let history = |name: &str, deck: &str| -> (NodeField, Vec<f64>) {
        let (_dir, result) = run_text(name, deck);
        let summary = ok(result);
        let odb = Odb::open(&summary.odb).unwrap();
        let u3 = odb.history("U3@CENTRE").unwrap().value;
        (odb_end_field(&odb), u3)
    };
    let (tied_end, tied_u3) = history("tied_explicit", &explicit(&tied, 14));
    let (merged_end, merged_u3) = history("merged_explicit", &explicit(&merged, 14));
    let (worst, largest) = field_difference(&tied_end, &merged_end);
    assert_eq!(tied_u3.len(), merged_u3.len());
    let history_worst = tied_u3
        .iter()
        .zip(&merged_u3)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f64, f64::max);
    let peak = merged_u3.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    eprintln!(
        "tied vs merged, *DYNAMIC EXPLICIT: end field {worst:.2e} (largest U {largest:.3e}); interface U3 history {history_worst:.2e} over {} samples (peak {peak:.3e})",
        merged_u3.len()
    );
    assert!(peak > 1e-3, "the wave did not reach the tie");
    assert!(worst < 1e-10, "explicit tied mesh differs by {worst}");
    assert!(
        history_worst < 1e-10,
        "interface history differs by {history_worst}"
    );
}

//! Requirement (deck-language issue, robustness): a deck written from a model parses back to
//! the same model. Random meshes of every element type, random labels (sparse and dense),
//! coordinates with full precision, sets with quoted and plain names.

use proptest::prelude::*;
use std::path::Path;
use tread::model::element_type::ElementType;

fn load(text: &str) -> tread::Model {
    let (_, model, diags) = tread::load_text(
        Path::new("roundtrip.inp"),
        text,
        &tread::ReadOptions::default(),
    );
    assert!(!diags.has_errors(), "{:?}", diags.diagnostics);
    model
}

fn deck_strategy() -> impl Strategy<Value = String> {
    let types: Vec<ElementType> = ElementType::ALL.to_vec();
    (
        2usize..40,
        prop::collection::vec(0usize..types.len(), 1..12),
        prop::collection::vec(-1e6f64..1e6, 120),
        any::<bool>(),
        prop::collection::vec(any::<u64>(), 12),
    )
        .prop_map(move |(n_nodes, elem_types, coords, sparse, picks)| {
            let label = |i: usize| if sparse { 1 + i * 7919 } else { i + 1 };
            let mut s = String::from("*HEADING\nround trip\n*NODE\n");
            for i in 0..n_nodes {
                s.push_str(&format!(
                    "{}, {:?}, {:?}, {:?}\n",
                    label(i),
                    coords[(3 * i) % 120],
                    coords[(3 * i + 1) % 120],
                    coords[(3 * i + 2) % 120]
                ));
            }
            for (e, &t) in elem_types.iter().enumerate() {
                let ty = types[t];
                s.push_str(&format!(
                    "*ELEMENT, TYPE={}, ELSET=\"Set {}\"\n{}",
                    ty.name(),
                    t % 3,
                    e + 1
                ));
                for k in 0..ty.node_count() {
                    let pick = (picks[(e + k) % picks.len()] as usize).wrapping_add(k) % n_nodes;
                    // Long records continue on the next line after a trailing comma.
                    if k == 10 {
                        s.push_str(",\n");
                        s.push_str(&label(pick).to_string());
                    } else {
                        s.push_str(&format!(", {}", label(pick)));
                    }
                }
                s.push('\n');
            }
            s.push_str(&format!(
                "*NSET, NSET=ends\n{}, {}\n",
                label(0),
                label(n_nodes - 1)
            ));
            s
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn written_mesh_reads_back_identically(text in deck_strategy()) {
        let first = load(&text);
        let written = tread::model::write::write_mesh_deck(&first);
        let second = load(&written);
        prop_assert_eq!(&first.heading, &second.heading);
        prop_assert_eq!(&first.mesh.nodes.labels, &second.mesh.nodes.labels);
        prop_assert_eq!(&first.mesh.nodes.coords, &second.mesh.nodes.coords);
        prop_assert_eq!(&first.mesh.elements.labels, &second.mesh.elements.labels);
        prop_assert_eq!(&first.mesh.elements.types, &second.mesh.elements.types);
        prop_assert_eq!(&first.mesh.elements.conn, &second.mesh.elements.conn);
        let names = |m: &tread::Model| m.mesh.nsets.sets.iter().chain(&m.mesh.elsets.sets).map(|s| (s.name.clone(), s.members.clone())).collect::<Vec<_>>();
        prop_assert_eq!(names(&first), names(&second));
    }
}

// ----- the whole model ------------------------------------------------------------------------

use tread::model::write::{compare, write_deck};

/// Load, write, load again: the two models are the same but for deck positions, and writing
/// the second gives the same text as writing the first.
fn assert_round_trip(text: &str) -> Result<(), TestCaseError> {
    let first = load(text);
    let written = write_deck(&first);
    let (_, second, diags) = tread::load_text(
        Path::new("written.inp"),
        &written,
        &tread::ReadOptions::default(),
    );
    prop_assert!(
        !diags.has_errors(),
        "the written deck has errors: {:?}\n{written}",
        diags.diagnostics
    );
    let (a, b) = (compare::span_free(&first), compare::span_free(&second));
    if let Some(d) = compare::first_difference(&a, &b) {
        return Err(TestCaseError::fail(format!(
            "{d}\n--- written deck:\n{written}"
        )));
    }
    prop_assert_eq!(written, write_deck(&second));
    Ok(())
}

/// A float in a range, rounded to three significant digits half the time (decks hold
/// both; rounding never takes a positive value to zero).
fn real(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo..hi, any::<bool>()).prop_map(|(x, round)| {
        if round {
            format!("{x:.2e}").parse().unwrap_or(x)
        } else {
            x
        }
    })
}

fn hyperelastic() -> impl Strategy<Value = String> {
    let c = || real(0.01, 2.0);
    let d = || prop_oneof![Just(0.0), real(1e-4, 0.1)];
    prop_oneof![
        (c(), d()).prop_map(|(a, d)| format!("*HYPERELASTIC, NEO HOOKE\n{a:?}, {d:?}\n")),
        (c(), c(), d())
            .prop_map(|(a, b, d)| format!("*HYPERELASTIC, MOONEY-RIVLIN\n{a:?}, {b:?}, {d:?}\n")),
        (c(), c(), c(), d()).prop_map(|(a, b, e, d)| format!(
            "*HYPERELASTIC, YEOH\n{a:?}, {b:?}, {e:?}, {d:?}, 0., 0.\n"
        )),
        (1usize..=3, prop::collection::vec(c(), 12), d()).prop_map(|(n, cs, d)| {
            let k = n * (n + 3) / 2;
            let mut f: Vec<String> = cs[..k].iter().map(|x| format!("{x:?}")).collect();
            f.extend((0..n).map(|_| format!("{d:?}")));
            let lines: Vec<String> = f.chunks(8).map(|c| c.join(", ")).collect();
            format!("*HYPERELASTIC, POLYNOMIAL, N={n}\n{}\n", lines.join("\n"))
        }),
        (1usize..=4, prop::collection::vec(c(), 4), d()).prop_map(|(n, cs, d)| {
            let mut f: Vec<String> = cs[..n].iter().map(|x| format!("{x:?}")).collect();
            f.extend((0..n).map(|_| format!("{d:?}")));
            format!(
                "*HYPERELASTIC, REDUCED POLYNOMIAL, N={n}\n{}\n",
                f.join(", ")
            )
        }),
        (c(), real(1.5, 8.0), d()).prop_map(|(mu, lm, d)| format!(
            "*HYPERELASTIC, ARRUDA-BOYCE\n{mu:?}, {lm:?}, {d:?}\n"
        )),
        (
            1usize..=3,
            prop::collection::vec((c(), real(-3.0, 6.0)), 3),
            d()
        )
            .prop_map(|(n, t, d)| {
                let mut f = Vec::new();
                for (mu, a) in &t[..n] {
                    f.push(format!("{mu:?}"));
                    f.push(format!("{:?}", if a.abs() < 0.1 { 2.0 } else { *a }));
                }
                f.extend((0..n).map(|_| format!("{d:?}")));
                let lines: Vec<String> = f.chunks(8).map(|c| c.join(", ")).collect();
                format!(
                    "*HYPERELASTIC, OGDEN, N={n}, MODULI=INSTANTANEOUS\n{}\n",
                    lines.join("\n")
                )
            }),
        prop::collection::vec((real(0.05, 3.0), real(0.01, 1.0)), 3..8).prop_map(|pts| {
            let mut s = String::from(
                "*HYPERELASTIC, NEO HOOKE, TEST DATA INPUT, POISSON=0.49\n*UNIAXIAL TEST DATA\n",
            );
            let mut strain = 0.0;
            for (e, _) in &pts {
                strain += e;
                s.push_str(&format!("{:?}, {strain:?}\n", 0.8 * strain));
            }
            s
        }),
    ]
}

/// Behaviours on top of the elastic law: one of hysteresis, Mullins, viscoelasticity (tread
/// refuses their combinations), density and damping.
fn behaviours() -> impl Strategy<Value = String> {
    (
        0usize..4,
        (
            real(0.1, 3.0),
            real(0.1, 5.0),
            real(1.0, 6.0),
            real(-1.0, 0.0),
            real(0.001, 0.1),
            any::<bool>(),
        ),
        (real(1.1, 4.0), real(0.0, 2.0), real(0.01, 1.0)),
        prop::collection::vec((real(0.01, 0.3), real(0.01, 10.0)), 1..4),
        (any::<bool>(), real(1e-9, 2e-9)),
        (any::<bool>(), real(0.0, 2.0), real(0.0, 1e-3)),
    )
        .prop_map(|(pick, h, mu, prony, dens, damp)| {
            let mut s = String::new();
            match pick {
                1 => s.push_str(&format!(
                    "*HYSTERESIS{}\n{:?}, {:?}, {:?}, {:?}, {:?}\n",
                    if h.5 {
                        ", EFFECTIVE STRESS=FROBENIUS"
                    } else {
                        ""
                    },
                    h.0,
                    h.1,
                    h.2,
                    h.3,
                    h.4
                )),
                2 => s.push_str(&format!(
                    "*MULLINS EFFECT\n{:?}, {:?}, {:?}\n",
                    mu.0, mu.1, mu.2
                )),
                3 => {
                    s.push_str("*VISCOELASTIC, TIME=PRONY\n");
                    for (g, tau) in &prony {
                        s.push_str(&format!("{g:?}, 0., {tau:?}\n"));
                    }
                }
                _ => {}
            }
            if dens.0 {
                s.push_str(&format!("*DENSITY\n{:?}\n", dens.1));
            }
            if damp.0 {
                s.push_str(&format!(
                    "*DAMPING, ALPHA={:?}, BETA={:?}\n",
                    damp.1, damp.2
                ));
            }
            s
        })
}

fn amplitude() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::collection::vec(real(0.0, 2.0), 2..9).prop_map(|v| {
            let mut t = 0.0;
            let pts: Vec<String> = v
                .iter()
                .map(|a| {
                    t += 0.25;
                    format!("{t:?}, {a:?}")
                })
                .collect();
            format!("DEFINITION=TABULAR\n{}\n", pts.join(", "))
        }),
        (
            real(0.5, 30.0),
            real(0.0, 1.0),
            prop::collection::vec(real(-1.0, 1.0), 2)
        )
            .prop_map(|(w, t0, ab)| {
                format!(
                    "DEFINITION=PERIODIC\n1, {w:?}, {t0:?}, 0.\n{:?}, {:?}\n",
                    ab[0], ab[1]
                )
            }),
        real(0.1, 1.0)
            .prop_map(|t| format!("DEFINITION=SMOOTH STEP, TIME=TOTAL TIME\n0., 0., {t:?}, 1.\n")),
        (real(0.01, 1.0), prop::collection::vec(real(0.0, 1.0), 2..6)).prop_map(|(dt, v)| {
            let v: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
            format!(
                "DEFINITION=EQUALLY SPACED, FIXED INTERVAL={dt:?}, BEGIN=0.5, VALUE=ABSOLUTE\n{}\n",
                v.join(", ")
            )
        }),
        (real(0.0, 1.0), real(0.1, 2.0))
            .prop_map(|(a, td)| format!("DEFINITION=DECAY\n0., {a:?}, 0., {td:?}\n")),
        (real(0.0, 1.0), real(1.0, 9.0))
            .prop_map(|(a, w)| format!("DEFINITION=MODULATED\n0., {a:?}, 0., {w:?}, 3.\n")),
    ]
}

fn procedure() -> impl Strategy<Value = String> {
    prop_oneof![
        (real(0.01, 0.5), real(0.5, 3.0), any::<bool>()).prop_map(|(dt, t, direct)| format!(
            "*STATIC{}\n{dt:?}, {t:?}\n",
            if direct { ", DIRECT" } else { "" }
        )),
        (0usize..4, real(-0.3, 0.0), any::<bool>(), real(0.01, 0.5), real(0.5, 3.0)).prop_map(|(app, alpha, initial, dt, t)| {
            let head = match app {
                0 => format!("*DYNAMIC, ALPHA={alpha:?}"),
                1 => "*DYNAMIC, APPLICATION=MODERATE DISSIPATION".into(),
                2 => "*DYNAMIC, APPLICATION=QUASI-STATIC".into(),
                _ => format!("*DYNAMIC, APPLICATION=TRANSIENT FIDELITY, HAFTOL={:?}", 10.0 * dt),
            };
            format!("{head}{}\n{dt:?}, {t:?}, {:?}, {t:?}\n", if initial { "" } else { ", INITIAL=NO" }, dt / 100.0)
        }),
        (0usize..4, real(0.5, 1.0), real(1e-4, 1e-3)).prop_map(|(kind, f, dt)| match kind {
            0 => format!("*DYNAMIC EXPLICIT, ELEMENT BY ELEMENT, SCALE FACTOR={f:?}\n, 0.01\n*BULK VISCOSITY\n0.08, 1.5\n"),
            1 => format!("*DYNAMIC EXPLICIT, DIRECT USER CONTROL\n{dt:?}, 0.01\n*FIXED MASS SCALING, DT={dt:?}, TYPE=BELOW MIN\n"),
            2 => format!("*DYNAMIC EXPLICIT, FIXED TIME INCREMENTATION\n, 0.01\n*VARIABLE MASS SCALING, DT={dt:?}, TYPE=UNIFORM, FREQUENCY=10\n"),
            _ => format!("*DYNAMIC, EXPLICIT\n{dt:?}, 0.01, {:?}\n", dt / 10.0),
        }),
    ]
}

/// Boundaries, loads and output requests of one step.
fn step_body() -> impl Strategy<Value = String> {
    (
        prop::collection::vec((0usize..3, 1u8..=3, real(-1.0, 1.0), 0usize..4, any::<bool>()), 0..4),
        prop::collection::vec((0usize..4, real(-10.0, 10.0), any::<bool>()), 0..4),
        prop::collection::vec((0usize..5, 1i64..20, real(0.01, 0.5)), 0..3),
        any::<bool>(),
    )
        .prop_map(|(bcs, loads, outputs, op_new)| {
            let mut s = String::new();
            for (i, (target, dof, mag, kind, amp)) in bcs.iter().enumerate() {
                let target = ["1", "BASE", "ALL"][*target];
                let ty = ["", ", TYPE=VELOCITY", ", TYPE=ACCELERATION", ""][*kind];
                let amp = if *amp { ", AMPLITUDE=A0" } else { "" };
                let op = if op_new && i == 0 { ", OP=NEW" } else { "" };
                if *kind == 3 {
                    s.push_str(&format!("*BOUNDARY{op}{amp}\n{target}, ENCASTRE\n"));
                } else {
                    s.push_str(&format!("*BOUNDARY{op}{ty}{amp}\n{target}, {dof}, {dof}, {mag:?}\n"));
                }
            }
            for (kind, mag, amp) in &loads {
                let amp = if *amp { ", AMPLITUDE=a1" } else { "" };
                s.push_str(&match kind {
                    0 => format!("*CLOAD{amp}\nTOP, 3, {mag:?}\n"),
                    1 => format!("*DLOAD{amp}\nSOLID, P2, {mag:?}\n"),
                    2 => format!("*DLOAD\nSOLID, GRAV, {:?}, 0., 0., -1.\n", mag.abs()),
                    _ => format!("*DSLOAD, OP=NEW{amp}\nTOPFACE, P, {mag:?}\n"),
                });
            }
            for (kind, n, dt) in &outputs {
                s.push_str(&match kind {
                    0 => format!("*OUTPUT, FIELD, NUMBER INTERVAL={n}\n*NODE OUTPUT, NSET=TOP\nU, RF\n*ELEMENT OUTPUT, ELSET=SOLID, POSITION=CENTROIDAL\nS, LE\n"),
                    1 => format!("*OUTPUT, HISTORY, TIME INTERVAL={dt:?}, NAME=H{n}\n*ENERGY OUTPUT\nALLKE, ALLSE\n*NODE OUTPUT, NSET=TOP\nU3\n"),
                    2 => format!("*OUTPUT, FIELD, OP=NEW, FREQUENCY={n}, VARIABLE=PRESELECT\n"),
                    3 => format!("*NODE PRINT, NSET=TOP, FREQUENCY={n}, TOTALS=YES\nU, RF\n*EL PRINT, ELSET=SOLID\nS\n"),
                    _ => "*NODE FILE\nU\n*EL FILE\nS, E\n".into(),
                });
            }
            s
        })
}

/// A deck of one hexahedron with a membrane on its top face, a spring and a mass at a top
/// node, random materials on them, amplitudes and one to three steps.
fn model_strategy() -> impl Strategy<Value = String> {
    (
        hyperelastic(),
        behaviours(),
        prop::collection::vec(amplitude(), 1..3),
        prop::collection::vec((procedure(), step_body(), any::<bool>(), 1i64..500), 1..4),
        (real(0.5, 2.0), real(0.01, 1.0), real(1.0, 100.0)),
    )
        .prop_map(|(hyper, extra, amps, steps, (thick, mass, k))| {
            let mut s = String::from(
                "*HEADING\nrandom model\n*NODE\n1, 0., 0., 0.\n2, 1., 0., 0.\n3, 1., 1., 0.\n4, 0., 1., 0.\n5, 0., 0., 1.\n6, 1., 0., 1.\n7, 1., 1., 1.\n8, 0., 1., 1.\n9, 0., 0., 2.\n\
*ELEMENT, TYPE=C3D8, ELSET=SOLID\n1, 1, 2, 3, 4, 5, 6, 7, 8\n*ELEMENT, TYPE=M3D4, ELSET=SKIN\n2, 5, 6, 7, 8\n\
*ELEMENT, TYPE=SPRING2, ELSET=SPR\n3, 8, 9\n*ELEMENT, TYPE=MASS, ELSET=PT\n4, 9\n\
*NSET, NSET=BASE\n1, 2, 3, 4\n*NSET, NSET=TOP\n5, 6, 7, 8\n*NSET, NSET=ALL, GENERATE\n1, 9, 1\n\
*SURFACE, NAME=TOPFACE, TYPE=ELEMENT\nSOLID, S2\n",
            );
            s.push_str(&format!("*MATERIAL, NAME=Rubber\n{hyper}{extra}*MATERIAL, NAME=\"cord mat\"\n*ELASTIC\n1000., 0.3\n*DENSITY\n1e-9\n"));
            s.push_str(&format!("*SOLID SECTION, ELSET=SOLID, MATERIAL=Rubber\n*MEMBRANE SECTION, ELSET=SKIN, MATERIAL=\"cord mat\"\n{thick:?}\n"));
            s.push_str(&format!("*SPRING, ELSET=SPR\n3, 3\n{k:?}\n*MASS, ELSET=PT\n{mass:?}\n"));
            for (i, a) in amps.iter().enumerate() {
                s.push_str(&format!("*AMPLITUDE, NAME={}, {a}", ["A0", "a1"][i]));
            }
            if amps.len() == 1 {
                s.push_str("*AMPLITUDE, NAME=a1\n0., 0., 1., 1.\n");
            }
            s.push_str("*BOUNDARY\nBASE, 1, 3\n*INITIAL CONDITIONS, TYPE=VELOCITY\nTOP, 3, 0.5\n");
            for (i, (proc_, body, nlgeom, inc)) in steps.iter().enumerate() {
                let nl = if *nlgeom { ", NLGEOM" } else { "" };
                s.push_str(&format!("*STEP, NAME=Step {i}{nl}, INC={inc}\n{proc_}{body}*END STEP\n"));
            }
            s
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]
    /// Requirement (deck-language issue, robustness): a deck written from a model parses back
    /// to the same model, for random materials (every hyperelastic form, test data, each
    /// behaviour), sections, amplitudes, steps with random procedures, boundaries, loads and
    /// output requests; and writing the model read back gives the same text.
    #[test]
    fn written_model_reads_back_identically(text in model_strategy()) {
        assert_round_trip(&text)?;
    }
}

/// Requirement: the comparison cannot pass a wrong writer: a written deck with one constant
/// changed, one boundary dof changed or one set member dropped reads back to a different model.
#[test]
fn tampered_written_deck_compares_unequal() {
    let text = "*HEADING\nt\n*NODE\n1, 0., 0., 0.\n2, 1., 0., 0.\n3, 1., 1., 0.\n4, 0., 1., 0.\n5, 0., 0., 1.\n6, 1., 0., 1.\n7, 1., 1., 1.\n8, 0., 1., 1.\n*ELEMENT, TYPE=C3D8, ELSET=E\n1, 1, 2, 3, 4, 5, 6, 7, 8\n*NSET, NSET=BASE\n1, 2, 3, 4\n*MATERIAL, NAME=R\n*HYPERELASTIC, NEO HOOKE\n0.5, 0.001\n*SOLID SECTION, ELSET=E, MATERIAL=R\n*STEP\n*STATIC\n0.1, 1.\n*BOUNDARY\nBASE, 1, 3\n*END STEP\n";
    let model = load(text);
    let written = write_deck(&model);
    let reference = compare::span_free(&model);
    assert_eq!(compare::span_free(&load(&written)), reference);
    for (from, to) in [
        ("0.5, 0.001", "0.5000000000000001, 0.001"),
        ("BASE, 1, 3, 0.0", "BASE, 1, 2, 0.0"),
        ("*NSET, NSET=BASE\n1, 2, 3, 4", "*NSET, NSET=BASE\n1, 2, 3"),
    ] {
        assert!(written.contains(from), "{from:?} not in\n{written}");
        let tampered = load(&written.replacen(from, to, 1));
        assert!(
            !compare::same_model(&tampered, &model),
            "changing {from:?} to {to:?} went unnoticed"
        );
    }
}

/// Every deck under `decks/` and every CalculiX test deck that builds a model.
fn corpus() -> Vec<std::path::PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.to_string_lossy().ends_with(".inp") {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    walk(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("decks"),
        &mut out,
    );
    let ccx = Path::new("/usr/share/doc/calculix-ccx-test/examples/test");
    if let Ok(entries) = std::fs::read_dir(ccx) {
        for e in entries.flatten() {
            let name = e.file_name().to_string_lossy().to_string();
            if name.ends_with(".inp") || name.ends_with(".inp.gz") {
                out.push(e.path());
            }
        }
    }
    out.sort();
    out
}

/// Requirement: every deck of the corpus that builds a model (tread's `decks/` with their
/// includes, the CalculiX test suite) round-trips: written and read back, the same model.
#[test]
fn corpus_decks_round_trip() {
    let (mut built, mut skipped, mut failures) = (0, 0, Vec::new());
    for path in corpus() {
        let (_, model, diags) = tread::load(&path, &tread::ReadOptions::default());
        if diags.has_errors() {
            skipped += 1;
            continue;
        }
        built += 1;
        if let Err(why) = tread::model::write::write_verified_deck(&model, Path::new("flat.inp")) {
            failures.push(format!("{}: {why}", path.display()));
        }
    }
    eprintln!(
        "corpus round trip: {} of {built} decks that build a model round-trip ({skipped} do not build)",
        built - failures.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    assert!(built >= 20, "only {built} decks built a model");
}

/// Requirement: `tread check DECK --write-flat OUT` writes the flattened model (includes and
/// parameters resolved), which reads back to the model of the original deck.
#[test]
fn check_writes_the_flat_deck() {
    let dir = tempfile::tempdir().expect("temporary folder");
    let deck =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("decks/paper/unit_cube/uniaxial_implicit.inp");
    let out = dir.path().join("flat.inp");
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_tread"))
        .arg("check")
        .arg(&deck)
        .arg("--write-flat")
        .arg(&out)
        .output()
        .expect("tread runs");
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    assert!(stderr.contains("reads back to the same model"), "{stderr}");
    let text = std::fs::read_to_string(&out).expect("flat deck written");
    assert!(!text.contains("*INCLUDE") && !text.contains('<'), "{text}");
    let (_, original, _) = tread::load(&deck, &tread::ReadOptions::default());
    let (_, flat, diags) = tread::load(&out, &tread::ReadOptions::default());
    assert!(!diags.has_errors());
    assert!(compare::same_model(&original, &flat));
}

// ----- parts and instances --------------------------------------------------------------------

/// One part: a hexahedron (element set Body, node sets Bottom and Top, surface Face), a
/// membrane on its top face when `skin`, a set with a quoted name, labels from `base`; its solid section inside the
/// part when `section_here` (else the assembly gives it per instance), an orientation in
/// the part when `oriented`.
fn part_text(name: &str, base: usize, skin: bool, section_here: bool, oriented: bool) -> String {
    let n = |i: usize| base + i;
    let mut s = format!("*PART, NAME={name}\n*NODE\n");
    let corners = [
        [0., 0., 0.],
        [1., 0., 0.],
        [1., 1., 0.],
        [0., 1., 0.],
        [0., 0., 1.],
        [1., 0., 1.],
        [1., 1., 1.],
        [0., 1., 1.],
    ];
    for (i, x) in corners.iter().enumerate() {
        s.push_str(&format!(
            "{}, {:?}, {:?}, {:?}\n",
            n(i + 1),
            x[0],
            x[1],
            x[2]
        ));
    }
    s.push_str(&format!(
        "*ELEMENT, TYPE=C3D8, ELSET=Body\n{}, {}\n",
        n(1),
        (1..=8)
            .map(|i| n(i).to_string())
            .collect::<Vec<_>>()
            .join(", ")
    ));
    if skin {
        s.push_str(&format!(
            "*ELEMENT, TYPE=M3D4, ELSET=Skin\n{}, {}, {}, {}, {}\n*MEMBRANE SECTION, ELSET=Skin, MATERIAL=Rubber\n0.5\n",
            n(2),
            n(5),
            n(6),
            n(7),
            n(8)
        ));
    }
    s.push_str(&format!(
        "*NSET, NSET=Bottom\n{}, {}, {}, {}\n*NSET, NSET=TopNodes\n{}, {}, {}, {}\n*NSET, NSET=\"Mid nodes\"\n{}\n*SURFACE, NAME=Face\nBody, S2\n",
        n(1),
        n(2),
        n(3),
        n(4),
        n(5),
        n(6),
        n(7),
        n(8),
        n(5)
    ));
    let orientation = if oriented {
        s.push_str("*ORIENTATION, NAME=Plies\n1., 0., 0., 0., 1., 0.\n");
        ", ORIENTATION=Plies"
    } else {
        ""
    };
    if section_here {
        s.push_str(&format!(
            "*SOLID SECTION, ELSET=Body, MATERIAL=Rubber{orientation}\n"
        ));
    }
    s.push_str("*END PART\n");
    s
}

/// Random parts and instances: one or two parts (random labels, membranes, sections inside
/// or outside the part, orientations), one to three instances of them with random
/// translations and rotations, assembly-level nodes, elements and sets naming `Instance.SET`
/// and `Instance.label`, some defined between the instances, and a step on them.
fn assembly_strategy() -> impl Strategy<Value = String> {
    let placement = (
        prop::collection::vec(real(-10.0, 10.0), 3),
        any::<bool>(),
        prop::collection::vec(real(-2.0, 2.0), 6),
        real(-180.0, 360.0),
    );
    (
        hyperelastic(),
        prop::collection::vec((any::<bool>(), any::<bool>(), any::<bool>(), any::<bool>()), 1..3),
        prop::collection::vec((0usize..2, placement), 1..4),
        (0usize..3, any::<bool>()),
        (procedure(), step_body()),
    )
        .prop_map(|(hyper, parts, instances, (between, mass), (proc_, body))| {
            const NAMES: [&str; 3] = ["Tire-1", "rim", "Wheel_3"];
            let mut s = String::from("*HEADING\nrandom assembly\n");
            for (p, (sparse, skin, section_here, oriented)) in parts.iter().enumerate() {
                let base = if *sparse { 1000 * (p + 1) } else { 0 };
                s.push_str(&part_text(&format!("P{p}"), base, *skin, *section_here, *oriented));
            }
            s.push_str("*ASSEMBLY, NAME=Assembly\n");
            let mut placed = Vec::new();
            for (k, (pick, (t, rotate, ab, angle))) in instances.iter().enumerate() {
                let p = pick % parts.len();
                if k == between && k > 0 {
                    // Assembly-level definitions between two instances.
                    s.push_str(&format!(
                        "*NODE\n1, 0., 0., 5.\n*NSET, NSET=Early\n1, {}.Bottom\n",
                        NAMES[0]
                    ));
                }
                s.push_str(&format!(
                    "*INSTANCE, NAME={}, PART=p{p}\n{:?}, {:?}, {:?}\n",
                    NAMES[k], t[0], t[1], t[2]
                ));
                if *rotate {
                    let b = [ab[0] + 1.0 + ab[3].abs(), ab[1], ab[2] + ab[4]];
                    s.push_str(&format!(
                        "{:?}, {:?}, {:?}, {:?}, {:?}, {:?}, {angle:?}\n",
                        ab[0], ab[1], ab[2], b[0], b[1], b[2]
                    ));
                }
                s.push_str("*END INSTANCE\n");
                placed.push((NAMES[k], p));
            }
            if !(between > 0 && between < instances.len()) {
                s.push_str("*NODE\n1, 0., 0., 5.\n");
            }
            let each = |set: &str| {
                placed
                    .iter()
                    .map(|(n, _)| format!("{n}.{set}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let (first, p0) = placed[0];
            let base0 = if parts[p0].0 { 1000 * (p0 + 1) } else { 0 };
            s.push_str(&format!(
                "*NSET, NSET=BASE\n{}\n*NSET, NSET=TOP\n{}\n*NSET, NSET=ALL\n1, {first}.{}, {}\n*ELSET, ELSET=SOLID\n{}\n*SURFACE, NAME=TOPFACE, TYPE=ELEMENT\n{first}.Body, S2\n",
                each("Bottom"),
                each("TopNodes"),
                base0 + 3,
                each("Bottom"),
                each("Body"),
            ));
            if mass {
                s.push_str("*ELEMENT, TYPE=MASS, ELSET=PT\n1, 1\n");
            }
            s.push_str("*END ASSEMBLY\n");
            for (n, p) in &placed {
                if !parts[*p].2 {
                    s.push_str(&format!("*SOLID SECTION, ELSET={n}.Body, MATERIAL=Rubber\n"));
                }
            }
            if mass {
                s.push_str("*MASS, ELSET=PT\n0.5\n");
            }
            s.push_str(&format!(
                "*MATERIAL, NAME=Rubber\n{hyper}*DENSITY\n1e-9\n*AMPLITUDE, NAME=A0\n0., 0., 1., 1.\n*AMPLITUDE, NAME=a1\n0., 0., 1., 1.\n"
            ));
            s.push_str(&format!("*STEP, NAME=Load, NLGEOM\n{proc_}{body}*END STEP\n"));
            s
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(32))]
    /// Requirement (deck-language issue, robustness): a model read from parts and instances
    /// (random parts, placements, part-level sets, sections and orientations, assembly-level
    /// sets naming `Instance.SET` and `Instance.label`) is written with its parts and
    /// instances and reads back to the same model: same labels, same instance table.
    #[test]
    fn instance_decks_read_back_identically(text in assembly_strategy()) {
        assert_round_trip(&text)?;
        let model = load(&text);
        prop_assert!(!model.mesh.instances.is_empty());
        let written = write_deck(&model);
        prop_assert!(written.contains("*INSTANCE, NAME=") && written.contains("*END ASSEMBLY"), "{}", written);
    }
}

// ----- parameters read: refused, warned about, or kept ------------------------------------------

/// The diagnostic codes of a deck, with their severities.
fn codes(text: &str) -> Vec<(String, bool)> {
    let (_, _, diags) = tread::load_text(
        Path::new("params.inp"),
        text,
        &tread::ReadOptions::default(),
    );
    diags
        .diagnostics
        .iter()
        .map(|d| {
            (
                d.code.to_string(),
                matches!(d.severity, tread::diag::Severity::Error),
            )
        })
        .collect()
}

const CUBE: &str = "*NODE\n1, 0., 0., 0.\n2, 1., 0., 0.\n3, 1., 1., 0.\n4, 0., 1., 0.\n5, 0., 0., 1.\n6, 1., 0., 1.\n7, 1., 1., 1.\n8, 0., 1., 1.\n*ELEMENT, TYPE=C3D8, ELSET=E\n1, 1, 2, 3, 4, 5, 6, 7, 8\n*ELEMENT, TYPE=M3D4, ELSET=SKIN\n2, 5, 6, 7, 8\n*MATERIAL, NAME=R\n*HYPERELASTIC, NEO HOOKE\n0.5, 0.001\n*MEMBRANE SECTION, ELSET=SKIN, MATERIAL=R\n0.1\n";

/// Requirement (deck-language issue: a parameter parsed but not executed is refused where it
/// changes what Abaqus computes, a warning where it is harmless): `*SOLID SECTION, OFFSET=`
/// other than 0, test data `SMOOTH=` and `VOLINF=` other than 1 are "not supported yet" at
/// their line; `*STATIC, SOLVER=` and `*TIE, TYPE=SURFACE TO SURFACE` are warnings; the
/// defaults (OFFSET=0, VOLINF=1) are accepted.
#[test]
fn parameters_that_change_results_are_refused_and_harmless_ones_warned() {
    let refused = |extra: &str| {
        let c = codes(&format!("{CUBE}{extra}"));
        c.iter()
            .any(|(code, error)| code == "tread::deck::not_supported" && *error)
    };
    assert!(refused("*SOLID SECTION, ELSET=E, MATERIAL=R, OFFSET=0.5\n"));
    assert!(!refused("*SOLID SECTION, ELSET=E, MATERIAL=R, OFFSET=0\n"));
    let fit = "*MATERIAL, NAME=F\n*HYPERELASTIC, NEO HOOKE, TEST DATA INPUT\n";
    assert!(refused(&format!(
        "*SOLID SECTION, ELSET=E, MATERIAL=R\n{fit}*UNIAXIAL TEST DATA, SMOOTH=3\n0.1, 0.1\n0.2, 0.2\n"
    )));
    assert!(refused(&format!(
        "*SOLID SECTION, ELSET=E, MATERIAL=R\n{fit}*UNIAXIAL TEST DATA\n0.1, 0.1\n0.2, 0.2\n*VOLUMETRIC TEST DATA, VOLINF=0.98\n1., 0.99\n2., 0.98\n"
    )));
    assert!(!refused(&format!(
        "*SOLID SECTION, ELSET=E, MATERIAL=R\n{fit}*UNIAXIAL TEST DATA\n0.1, 0.1\n0.2, 0.2\n*VOLUMETRIC TEST DATA, VOLINF=1.0\n1., 0.99\n2., 0.98\n"
    )));
    let warned = |extra: &str, want: &str| {
        let c = codes(&format!(
            "{CUBE}*SOLID SECTION, ELSET=E, MATERIAL=R\n{extra}"
        ));
        assert!(c.iter().all(|(_, error)| !error), "{c:?}");
        c.iter().any(|(code, _)| code == want)
    };
    assert!(warned(
        "*STEP\n*STATIC, SOLVER=PARDISO\n0.1, 1.\n*END STEP\n",
        "tread::deck::solver_choice_ignored"
    ));
    assert!(warned(
        "*SURFACE, NAME=A, TYPE=ELEMENT\nE, S2\n*SURFACE, NAME=B, TYPE=ELEMENT\nSKIN, SPOS\n*TIE, NAME=T, TYPE=SURFACE TO SURFACE\nB, A\n",
        "tread::deck::tie_node_to_surface"
    ));
}

/// Requirement: the parameters a user expects to survive a flatten are kept and written
/// back: `*TIE, TYPE=/NO ROTATION/NO THICKNESS`, `*MEMBRANE SECTION, POISSON=`.
#[test]
fn kept_parameters_are_written_back() {
    let text = format!(
        "{CUBE}*SOLID SECTION, ELSET=E, MATERIAL=R\n*SURFACE, NAME=A, TYPE=ELEMENT\nE, S2\n*SURFACE, NAME=B, TYPE=ELEMENT\nSKIN, SPOS\n*TIE, NAME=T, TYPE=NODE TO SURFACE, NO ROTATION, NO THICKNESS\nB, A\n"
    )
    .replace(
        "*MEMBRANE SECTION, ELSET=SKIN, MATERIAL=R",
        "*MEMBRANE SECTION, ELSET=SKIN, MATERIAL=R, POISSON=0.3",
    );
    assert_round_trip(&text).expect("round trip");
    let written = write_deck(&load(&text));
    assert!(
        written.contains("TYPE=NODE TO SURFACE, NO ROTATION, NO THICKNESS"),
        "{written}"
    );
    assert!(written.contains("POISSON=0.3"), "{written}");
}

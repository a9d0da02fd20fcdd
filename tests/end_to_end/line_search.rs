//! Line search in the Newton loop (`*CONTROLS, PARAMETERS=LINE SEARCH`; issue 3, item 3):
//! a block of neo-Hooke rubber squashed by a follower pressure in one increment, where Newton
//! converges quadratically and the search must not change anything, and the keyword's
//! refusals. The decks are written here. (No test here shows the search helping: on the
//! squashed blocks measured so far it did not; docs/dynamics.md.)

use crate::common;
use common::{ok, run_text};
use tread::output::Odb;

/// A unit block of 2 × 2 × 2 C3D8H (neo-Hooke μ = 1, K = 20: D1 = 0.1), symmetric supports
/// on the planes x = 0, y = 0, z = 0, and a pressure `pressure` on its top face in one
/// increment of a `*STATIC` step (automatic incrementation), with `controls` in the step.
fn squashed_block(pressure: f64, controls: &str) -> String {
    let n = 2;
    let id = |i: usize, j: usize, k: usize| 1 + i + (n + 1) * (j + (n + 1) * k);
    let mut s = String::from("*HEADING\nsquashed block\n*NODE, NSET=ALL\n");
    let mut sets = [String::new(), String::new(), String::new()];
    for k in 0..=n {
        for j in 0..=n {
            for i in 0..=n {
                let f = |x: usize| x as f64 / n as f64;
                s += &format!("{}, {}, {}, {}\n", id(i, j, k), f(i), f(j), f(k));
                for (set, at) in sets.iter_mut().zip([i, j, k]) {
                    if at == 0 {
                        *set += &format!("{},\n", id(i, j, k));
                    }
                }
            }
        }
    }
    s += "*ELEMENT, TYPE=C3D8H, ELSET=EALL\n";
    s += &common::brick_elements(n, n, n);
    for (name, set) in ["X0", "Y0", "Z0"].iter().zip(&sets) {
        s += &format!("*NSET, NSET={name}\n{set}");
    }
    // Face S2 (nodes 5-8) of the top layer's elements.
    s += "*ELSET, ELSET=TOPEL\n5, 6, 7, 8\n*SURFACE, NAME=TOP, TYPE=ELEMENT\nTOPEL, S2\n";
    s += "*MATERIAL, NAME=R\n*HYPERELASTIC, NEO HOOKE\n0.5, 0.1\n\
          *SOLID SECTION, ELSET=EALL, MATERIAL=R\n\
          *BOUNDARY\nX0, 1, 1\nY0, 2, 2\nZ0, 3, 3\n";
    s += &format!(
        "*NSET, NSET=TOPNODE\n{}\n\
         *STEP, NLGEOM, INC=100\n*STATIC\n1., 1., 1e-5, 1.\n{controls}\
         *DSLOAD\nTOP, P, {pressure}\n\
         *OUTPUT, HISTORY\n*NODE OUTPUT, NSET=TOPNODE\nU3\n*END STEP\n",
        id(n, n, n)
    );
    s
}

const LINE_SEARCH: &str = "*CONTROLS, PARAMETERS=LINE SEARCH\n5\n";

fn final_u3(summary: &tread::procedure::RunSummary) -> f64 {
    let odb = Odb::open(&summary.odb).unwrap();
    *odb.history("U3@TOPNODE").unwrap().value.last().unwrap()
}

/// Requirement (the search leaves converging Newton alone): under p = 0.3 μ Newton converges
/// quadratically; with the line search switched on, every full step already reduces the
/// directional residual below f_s of its start, so the iterations, the residual sequence
/// and the result are the same as without it (to round-off). The residual sequence is
/// printed.
#[test]
fn line_search_leaves_quadratic_convergence_alone() {
    let pressure = 0.3;
    let (d1, plain) = run_text("plain", &squashed_block(pressure, ""));
    let plain = ok(plain);
    let (d2, searched) = run_text("searched", &squashed_block(pressure, LINE_SEARCH));
    let searched = ok(searched);
    let residuals = |dir: &tempfile::TempDir, job: &str| {
        common::residuals(&std::fs::read_to_string(dir.path().join(format!("{job}.msg"))).unwrap())
    };
    let (r_plain, r_searched) = (residuals(&d1, "plain"), residuals(&d2, "searched"));
    eprintln!("residuals, plain: {r_plain:?}\nresiduals, line search: {r_searched:?}");
    assert_eq!(
        plain.steps[0].newton_iterations,
        searched.steps[0].newton_iterations
    );
    assert_eq!(r_plain.len(), r_searched.len());
    for (a, b) in r_plain.iter().zip(&r_searched) {
        assert!((a - b).abs() <= 1e-9 * a.abs().max(1e-12), "{a} vs {b}");
    }
    let (u_plain, u_searched) = (final_u3(&plain), final_u3(&searched));
    assert!(
        (u_plain - u_searched).abs() < 1e-12,
        "{u_plain} vs {u_searched}"
    );
}

/// Requirement (*CONTROLS is executed or refused, never ignored): PARAMETERS=LINE SEARCH
/// and RESET are read; PARAMETERS=FIELD, TIME INCREMENTATION and ANALYSIS=DISCONTINUOUS are
/// refused as not supported yet at their line; a bad f_s is an error at its field.
#[test]
fn controls_keyword_is_executed_or_refused() {
    let check = |controls: &str| -> Vec<String> {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("c.inp");
        std::fs::write(&path, squashed_block(0.3, controls)).unwrap();
        let (_, _, diags) = tread::load(&path, &Default::default());
        diags
            .sorted()
            .iter()
            .filter(|d| d.severity == tread::diag::Severity::Error)
            .map(|d| format!("{}: {}", d.code, d.message))
            .collect()
    };
    assert!(check(LINE_SEARCH).is_empty());
    assert!(check("*CONTROLS, RESET\n").is_empty());
    assert!(check("*CONTROLS, PARAMETERS=LINE SEARCH\n5, 1., 1e-4, 0.25, 0.1\n").is_empty());
    for (controls, expected) in [
        (
            "*CONTROLS, PARAMETERS=FIELD\n0.01\n",
            "not supported yet: *CONTROLS, PARAMETERS=FIELD",
        ),
        (
            "*CONTROLS, PARAMETERS=TIME INCREMENTATION\n8, 10\n",
            "not supported yet: *CONTROLS, PARAMETERS=TIME INCREMENTATION",
        ),
        (
            "*CONTROLS, ANALYSIS=DISCONTINUOUS\n",
            "not supported yet: *CONTROLS, ANALYSIS",
        ),
        (
            "*CONTROLS, PARAMETERS=LINE SEARCH\n5, , , 1.5\n",
            "f_s must lie between 0 and 1",
        ),
        (
            "*CONTROLS, RESET, PARAMETERS=LINE SEARCH\n5\n",
            "either RESET or PARAMETERS",
        ),
    ] {
        let errors = check(controls);
        assert!(
            errors.iter().any(|e| e.contains(expected)),
            "{controls}: {errors:?}"
        );
    }
}

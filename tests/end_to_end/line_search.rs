//! Line search in the Newton loop (`*CONTROLS, PARAMETERS=LINE SEARCH`; issue 3): a block of
//! neo-Hooke rubber squashed by a follower pressure in one increment, where Newton converges
//! and the search must not change anything; a block of stiffening Yeoh rubber pulled by a
//! follower pressure, where the search saves the increment that plain Newton cuts back;
//! and the keyword's refusals. The decks are written here.

use crate::common;
use common::{ok, run_text};
use tread::output::Odb;

/// A unit block of 2 × 2 × 2 C3D8H (neo-Hooke μ = 1, K = 20: D1 = 0.1), symmetric supports
/// on the planes x = 0, y = 0, z = 0, and a pressure `pressure` on its top face in one
/// increment of a `*STATIC` step (automatic incrementation), with `controls` in the step.
pub fn squashed_block(pressure: f64, controls: &str) -> String {
    block(NEO_HOOKE, pressure, controls)
}

/// neo-Hooke, μ = 1, K = 20 μ.
const NEO_HOOKE: &str = "*HYPERELASTIC, NEO HOOKE\n0.5, 0.1\n";

/// Yeoh, C10 = 0.5 (μ = 1), C30 = 1 (strongly stiffening in tension), D1 = 0.01 (K = 200 μ).
pub const STIFFENING_YEOH: &str = "*HYPERELASTIC, YEOH\n0.5, 0., 1., 0.01, 0., 0.\n";

/// The block of [`squashed_block`] with the `*HYPERELASTIC` lines `material`.
pub fn block(material: &str, pressure: f64, controls: &str) -> String {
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
    s += "*MATERIAL, NAME=R\n";
    s += material;
    s += "*SOLID SECTION, ELSET=EALL, MATERIAL=R\n\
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

pub fn final_u3(summary: &tread::procedure::RunSummary) -> f64 {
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

/// Requirement (*CONTROLS is executed or refused, never ignored): PARAMETERS=LINE SEARCH,
/// FIELD, TIME INCREMENTATION, ANALYSIS=DISCONTINUOUS and RESET are read; a field tread
/// cannot honour (q_0, R_P, I_R below I_C, I_S, D_C, ...), a field other than the
/// displacement, PARAMETERS=CONSTRAINTS and extra data lines are refused as not supported yet
/// at their field; bad values are errors at their field.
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
    for accepted in [
        LINE_SEARCH,
        "*CONTROLS, RESET\n",
        "*CONTROLS, PARAMETERS=LINE SEARCH\n5, 1., 1e-4, 0.25, 0.1\n",
        "*CONTROLS, ANALYSIS=DISCONTINUOUS\n",
        "*CONTROLS, PARAMETERS=FIELD\n0.001, 0.005, , 2.5, , , , 1e-9\n",
        "*CONTROLS, PARAMETERS=FIELD, FIELD=DISPLACEMENT\n0.001\n",
        "*CONTROLS, PARAMETERS=TIME INCREMENTATION\n8, , , 30, 12, 5, , 8\n0.5, , 0.8, 0.9, , , 1.25\n",
        // I_R = I_P = I_C: checks that never act (CalculiX's contact7.inp writes the same).
        "*CONTROLS, PARAMETERS=TIME INCREMENTATION\n100, 100, 100, 100, 10, 4, , 5\n",
    ] {
        let errors = check(accepted);
        assert!(errors.is_empty(), "{accepted}: {errors:?}");
    }
    for (controls, expected) in [
        (
            "*CONTROLS, PARAMETERS=FIELD\n0.01, , 0.5\n",
            "not supported yet: *CONTROLS, PARAMETERS=FIELD: q_0",
        ),
        (
            "*CONTROLS, PARAMETERS=FIELD\n0.01, , , , 0.02\n",
            "not supported yet: *CONTROLS, PARAMETERS=FIELD: R_P",
        ),
        (
            "*CONTROLS, PARAMETERS=FIELD\n0.01\n1.\n",
            "not supported yet: *CONTROLS, PARAMETERS=FIELD: data line 2",
        ),
        (
            "*CONTROLS, PARAMETERS=FIELD, FIELD=ROTATION\n0.01\n",
            "not supported yet: *CONTROLS, PARAMETERS=FIELD, FIELD=ROTATION",
        ),
        (
            "*CONTROLS, PARAMETERS=FIELD\n-0.01\n",
            "R_n must be a positive number",
        ),
        (
            "*CONTROLS, PARAMETERS=FIELD\n0.001, , , , , , , 0.01\n",
            "epsilon_l (1e-2) must not exceed R_n (1e-3)",
        ),
        (
            "*CONTROLS, PARAMETERS=TIME INCREMENTATION\n8, 10\n",
            "I_R = 10 below I_C = 16",
        ),
        (
            "*CONTROLS, PARAMETERS=TIME INCREMENTATION\n, , , , , , 12\n",
            "not supported yet: *CONTROLS, PARAMETERS=TIME INCREMENTATION: I_S",
        ),
        (
            "*CONTROLS, PARAMETERS=TIME INCREMENTATION\n,\n0.25, 0.5\n",
            "not supported yet: *CONTROLS, PARAMETERS=TIME INCREMENTATION: D_C",
        ),
        (
            "*CONTROLS, PARAMETERS=TIME INCREMENTATION\n2\n",
            "I_0 must be a whole number, at least 3",
        ),
        (
            "*CONTROLS, PARAMETERS=TIME INCREMENTATION\n,\n1.5\n",
            "D_f = 1.5 is out of range",
        ),
        (
            "*CONTROLS, PARAMETERS=TIME INCREMENTATION\n,\n, , , , , , 0.9\n",
            "D_D = 0.9 is out of range",
        ),
        (
            "*CONTROLS, PARAMETERS=CONSTRAINTS\n1e-5\n",
            "not supported yet: *CONTROLS, PARAMETERS=CONSTRAINTS",
        ),
        (
            "*CONTROLS, PARAMETERS=LINE SEARCH\n5, , , 1.5\n",
            "f_s must lie between 0 and 1",
        ),
        (
            "*CONTROLS, RESET, PARAMETERS=LINE SEARCH\n5\n",
            "one of RESET, PARAMETERS and ANALYSIS",
        ),
    ] {
        let errors = check(controls);
        assert!(
            errors.iter().any(|e| e.contains(expected)),
            "{controls}: {errors:?}"
        );
    }
}

/// Requirement (line search where it helps, and what it costs where it does not): a block of
/// stiffening Yeoh rubber (C30 = 2 C10) pulled by a follower pressure of 3 μ in one
/// increment. Plain Newton's first correction, from the soft initial tangent, overshoots so
/// far that an element inverts: the attempt is cut back (D_f = 0.25) and the load takes 4
/// increments. With `*CONTROLS, PARAMETERS=LINE SEARCH` (N_ls = 5) the inverted trial is
/// backtracked and the search scales the corrections: one increment, no cut-back, fewer
/// iterations in all, the same displacement (both converged to R_n). On the squashed
/// neo-Hooke block (p = μ), where plain Newton converges at once, the search costs
/// iterations: the reason it stays off by default (as in Abaqus/Standard for full Newton).
#[test]
fn line_search_saves_the_increment_plain_newton_cuts_back() {
    let pulled = |controls: &str| block(STIFFENING_YEOH, -3.0, controls);
    let (_d1, plain) = run_text("plain", &pulled(""));
    let plain = ok(plain);
    let (_d2, searched) = run_text("searched", &pulled(LINE_SEARCH));
    let searched = ok(searched);
    let (p, s) = (&plain.steps[0], &searched.steps[0]);
    eprintln!(
        "plain: {} increments, {} iterations, {} cut-backs; line search: {} increments, {} iterations, {} cut-backs",
        p.increments, p.newton_iterations, p.cutbacks, s.increments, s.newton_iterations, s.cutbacks
    );
    assert!(p.cutbacks >= 1 && p.increments >= 2, "{p:?}");
    assert_eq!((s.cutbacks, s.increments), (0, 1), "{s:?}");
    assert!(s.newton_iterations < p.newton_iterations, "{s:?} vs {p:?}");
    let (u_plain, u_searched) = (final_u3(&plain), final_u3(&searched));
    assert!(u_plain > 0.3, "the block stretches: {u_plain}");
    assert!(
        (u_plain - u_searched).abs() < 1e-3 * u_plain,
        "{u_plain} vs {u_searched}"
    );
    // The other direction: converging Newton, where every search evaluation is extra.
    let (_d3, plain) = run_text("plain_neo", &squashed_block(1.0, ""));
    let (_d4, searched) = run_text("searched_neo", &squashed_block(1.0, LINE_SEARCH));
    let (p, s) = (&ok(plain).steps[0], &ok(searched).steps[0]);
    eprintln!(
        "squashed neo-Hooke: plain {} iterations, line search {} iterations",
        p.newton_iterations, s.newton_iterations
    );
    assert_eq!((p.cutbacks, s.cutbacks), (0, 0));
    assert!(p.newton_iterations < s.newton_iterations, "{p:?} vs {s:?}");
}

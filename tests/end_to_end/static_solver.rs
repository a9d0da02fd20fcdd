//! End-to-end tests of `*STATIC`: decks run through the library entry point, results read
//! back from the ODB and compared with closed-form solutions.

use crate::common;
use common::run_text;
use std::path::Path;
use tread::material::homogeneous::{self, LoadMode};
use tread::output::{NodalVariable, Odb};

fn last(odb: &Odb, history: &str) -> f64 {
    *odb.history(history).unwrap().value.last().unwrap()
}

const CUBE: &str = "*NODE
1, 0,0,0
2, 1,0,0
3, 1,1,0
4, 0,1,0
5, 0,0,1
6, 1,0,1
7, 1,1,1
8, 0,1,1
*NSET, NSET=XMIN
1,4,5,8
*NSET, NSET=XMAX
2,3,6,7
*NSET, NSET=YMIN
1,2,5,6
*NSET, NSET=YMAX
3,4,7,8
*NSET, NSET=BOTTOM
1,2,3,4
*NSET, NSET=TOP
5,6,7,8
";

/// A unit cube of one element of `element_type` under a homogeneous mode to `stretch`.
fn homogeneous_deck(element_type: &str, material: &str, mode: LoadMode, stretch: f64) -> String {
    let u = stretch - 1.0;
    let (boundaries, output) = match mode {
        LoadMode::Uniaxial => (format!("TOP, 3, 3, {u}\n"), "*NODE OUTPUT, NSET=TOP\nRF3\n"),
        LoadMode::Equibiaxial => (
            format!("XMAX, 1, 1, {u}\nYMAX, 2, 2, {u}\n"),
            "*NODE OUTPUT, NSET=XMAX\nRF1\n",
        ),
        LoadMode::Planar => (
            format!("XMAX, 1, 1, {u}\nYMAX, 2, 2, 0.\n"),
            "*NODE OUTPUT, NSET=XMAX\nRF1\n",
        ),
    };
    format!(
        "*HEADING\nhomogeneous {mode:?}\n{CUBE}*ELEMENT, TYPE={element_type}, ELSET=CUBE\n1, 1,2,3,4,5,6,7,8\n\
         *SOLID SECTION, ELSET=CUBE, MATERIAL=RUBBER\n*MATERIAL, NAME=RUBBER\n{material}\
         *BOUNDARY\nXMIN, 1, 1\nYMIN, 2, 2\nBOTTOM, 3, 3\n*STEP, NLGEOM, INC=200\n*STATIC\n0.1, 1.\n\
         *BOUNDARY\n{boundaries}*OUTPUT, HISTORY\n{output}*END STEP\n"
    )
}

const LAWS: [&str; 7] = [
    "*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n",
    "*HYPERELASTIC, MOONEY-RIVLIN\n0.4, 0.1, 0.02\n",
    "*HYPERELASTIC, YEOH\n0.5, -0.01, 0.002, 0.02\n",
    "*HYPERELASTIC, POLYNOMIAL, N=2\n0.4, 0.1, 0.01, -0.005, 0.002, 0.02, 0.\n",
    "*HYPERELASTIC, REDUCED POLYNOMIAL, N=4\n0.5, -0.01, 0.002, -1e-5, 0.02\n",
    "*HYPERELASTIC, ARRUDA-BOYCE\n1.0, 3.5, 0.02\n",
    "*HYPERELASTIC, OGDEN, N=3\n0.63, 1.3, 0.0012, 5.0, -0.01, -2.0, 0.02\n",
];

fn law_of(text: &str) -> Box<dyn tread::material::Material> {
    let deck = format!(
        "{CUBE}*ELEMENT, TYPE=C3D8, ELSET=CUBE\n1, 1,2,3,4,5,6,7,8\n*SOLID SECTION, ELSET=CUBE, MATERIAL=RUBBER\n*MATERIAL, NAME=RUBBER\n{text}"
    );
    let (_, model, diags) = tread::load_text(Path::new("law.inp"), &deck, &Default::default());
    assert!(!diags.has_errors());
    tread::material::registry::build(&model.materials.list[0]).unwrap()
}

/// Requirement: one element in uniaxial, equibiaxial and planar tension reproduces the
/// closed-form nominal stress of every hyperelastic law (relative error < 1e-6).
#[test]
fn homogeneous_tests_match_closed_form_nominal_stress() {
    for law in LAWS {
        let material = law_of(law);
        for (mode, stretch) in [
            (LoadMode::Uniaxial, 1.8),
            (LoadMode::Uniaxial, 0.7),
            (LoadMode::Equibiaxial, 1.4),
            (LoadMode::Planar, 1.6),
        ] {
            let exact = homogeneous::solve(&*material, mode, stretch).unwrap();
            let (_dir, result) = run_text("cube", &homogeneous_deck("C3D8", law, mode, stretch));
            let summary = result.unwrap_or_else(|f| panic!("{law} {mode:?}: {:?}", f.diagnostics));
            let odb = Odb::open(&summary.odb).unwrap();
            let force = match mode {
                LoadMode::Uniaxial => last(&odb, "RF3@TOP"),
                _ => last(&odb, "RF1@XMAX"),
            };
            let expected = exact.nominal_stress[0];
            let error = (force - expected).abs() / expected.abs();
            assert!(
                error < 1e-6,
                "{} {mode:?} λ={stretch}: FE {force} vs closed form {expected} (rel. error {error:e})",
                law.lines().next().unwrap()
            );
        }
    }
}

/// Requirement: every solid element type gives the exact homogeneous answer too.
#[test]
fn homogeneous_uniaxial_in_every_brick_type() {
    let law = LAWS[0];
    let material = law_of(law);
    let exact = homogeneous::solve(&*material, LoadMode::Uniaxial, 1.5).unwrap();
    for element_type in ["C3D8", "C3D8H", "C3D8R"] {
        let (_dir, result) = run_text(
            "cube",
            &homogeneous_deck(element_type, law, LoadMode::Uniaxial, 1.5),
        );
        let odb = Odb::open(&result.unwrap().odb).unwrap();
        let force = last(&odb, "RF3@TOP");
        assert!(
            (force - exact.nominal_stress[0]).abs() < 1e-6 * exact.nominal_stress[0],
            "{element_type}: {force}"
        );
    }
}

/// Requirement (hybrid tetrahedra and wedges, patch test): the unit cube cut into six
/// C3D4H tetrahedra (Kuhn's split along the 1-7 diagonal) or two C3D6H wedges, stretched to
/// λ = 1.5 in uniaxial tension (neo-Hooke, K/μ = 100), gives the closed-form nominal stress
/// (rel. error < 1e-6), as C3D8H does: the constant pressure over each element reproduces
/// the homogeneous state.
#[test]
fn hybrid_tetrahedra_and_wedges_pass_the_uniaxial_patch_test() {
    let law = LAWS[0];
    let material = law_of(law);
    let exact = homogeneous::solve(&*material, LoadMode::Uniaxial, 1.5).unwrap();
    for (element_type, connectivity) in [
        (
            "C3D4H",
            "1, 1,2,3,7\n2, 1,6,2,7\n3, 1,3,4,7\n4, 1,4,8,7\n5, 1,5,6,7\n6, 1,8,5,7\n",
        ),
        ("C3D6H", "1, 1,2,3,5,6,7\n2, 1,3,4,5,7,8\n"),
    ] {
        let deck = homogeneous_deck(element_type, law, LoadMode::Uniaxial, 1.5).replace(
            &format!("*ELEMENT, TYPE={element_type}, ELSET=CUBE\n1, 1,2,3,4,5,6,7,8\n"),
            &format!("*ELEMENT, TYPE={element_type}, ELSET=CUBE\n{connectivity}"),
        );
        assert!(deck.contains(connectivity));
        let (_dir, result) = run_text("hybrid", &deck);
        let summary = result.unwrap_or_else(|f| panic!("{element_type}: {:?}", f.diagnostics));
        let odb = Odb::open(&summary.odb).unwrap();
        let force = last(&odb, "RF3@TOP");
        let error = (force - exact.nominal_stress[0]).abs() / exact.nominal_stress[0];
        eprintln!(
            "{element_type}: RF3 {force:.10}, closed form {:.10}, rel. error {error:.1e}",
            exact.nominal_stress[0]
        );
        assert!(error < 1e-6, "{element_type}: {force}");
    }
}

/// Requirement: Newton converges quadratically near the solution: in the last iterations of
/// an increment the residual falls at least like r_{k+1} ≤ C r_k² (printed from JOB.msg).
#[test]
fn newton_converges_quadratically() {
    let (dir, result) = run_text(
        "quadratic",
        &homogeneous_deck("C3D8", LAWS[6], LoadMode::Uniaxial, 1.8),
    );
    result.unwrap();
    let msg = std::fs::read_to_string(dir.path().join("quadratic.msg")).unwrap();
    println!("{msg}");
    let mut checked = 0;
    for block in msg.split(" STEP ").skip(1) {
        let residuals = common::residuals(block);
        // Rate over the last two corrections, where the residual is well above round-off.
        let n = residuals.len();
        if n >= 4 && residuals[n - 1] > 1e-13 {
            let (r0, r1, r2) = (residuals[n - 3], residuals[n - 2], residuals[n - 1]);
            let rate = (r2 / r1).ln() / (r1 / r0).ln();
            assert!(rate > 1.6, "convergence rate {rate} from {residuals:?}");
            checked += 1;
        }
    }
    assert!(
        checked > 0,
        "no increment had enough iterations to measure the rate"
    );
}

/// Cook's membrane (Cook 1974; the usual near-incompressibility benchmark), plane strain by
/// one layer of bricks with u3 = 0, neo-Hooke with K/μ = 5000 under an end shear.
fn cook_deck(element_type: &str, n: usize) -> String {
    let mut s = String::from("*HEADING\nCook's membrane\n*NODE\n");
    let id = |i: usize, j: usize, k: usize| 1 + i + (n + 1) * j + (n + 1) * (n + 1) * k;
    for k in 0..2 {
        for j in 0..=n {
            for i in 0..=n {
                let (xi, eta) = (i as f64 / n as f64, j as f64 / n as f64);
                let x = 48.0 * xi;
                let y_bottom = 44.0 * xi;
                let y_top = 44.0 + 16.0 * xi;
                let y = y_bottom + (y_top - y_bottom) * eta;
                s += &format!("{}, {x}, {y}, {}\n", id(i, j, k), k as f64);
            }
        }
    }
    s += &format!("*ELEMENT, TYPE={element_type}, ELSET=ALL\n");
    s += &crate::common::hex_elements([n, n, 1], 1, id);
    s += "*NSET, NSET=CLAMPED\n";
    for k in 0..2 {
        for j in 0..=n {
            s += &format!("{}\n", id(0, j, k));
        }
    }
    s += "*NSET, NSET=END\n";
    for k in 0..2 {
        for j in 0..=n {
            s += &format!("{}\n", id(n, j, k));
        }
    }
    s += &format!("*NSET, NSET=TIP\n{}\n", id(n, n, 0));
    s += "*NSET, NSET=ALLN, GENERATE\n";
    s += &format!("1, {}, 1\n", id(n, n, 1));
    // μ = 80.194, K = 5000 μ.
    let mu = 80.194;
    s += &format!(
        "*SOLID SECTION, ELSET=ALL, MATERIAL=RUBBER\n*MATERIAL, NAME=RUBBER\n*HYPERELASTIC, NEO HOOKE\n{}, {}\n",
        mu / 2.0,
        2.0 / (5000.0 * mu)
    );
    s +=
        "*BOUNDARY\nCLAMPED, 1, 2\nALLN, 3, 3\n*STEP, NLGEOM, INC=100\n*STATIC\n0.25, 1.\n*CLOAD\n";
    // Total shear 32 (per unit thickness) on the end, consistent nodal forces.
    let total = 32.0;
    for k in 0..2 {
        for j in 0..=n {
            let w = if j == 0 || j == n { 0.5 } else { 1.0 };
            s += &format!("{}, 2, {}\n", id(n, j, k), total * w / (2.0 * n as f64));
        }
    }
    s += "*OUTPUT, HISTORY\n*NODE OUTPUT, NSET=TIP\nU2\n*END STEP\n";
    s
}

fn cook_tip(element_type: &str, n: usize) -> f64 {
    let (_dir, result) = run_text("cook", &cook_deck(element_type, n));
    let summary = result.unwrap_or_else(|f| panic!("{element_type} n={n}: {:?}", f.diagnostics));
    last(&Odb::open(&summary.odb).unwrap(), "U2@TIP")
}

/// Requirement: with K/μ = 5000, C3D8 (mean dilatation) and C3D8H do not lock: the tip
/// deflection converges monotonically to the refined answer, 16 x 16 within 2 % and 4 x 4
/// within 15 % (what is left on the coarse mesh is the shear stiffness of linear bricks in
/// bending, which Abaqus's C3D8 has too; a volumetrically locking brick gives a fraction of
/// the deflection).
#[test]
fn cooks_membrane_does_not_lock() {
    let reference = cook_tip("C3D8H", 32);
    for element_type in ["C3D8", "C3D8H"] {
        let coarse = cook_tip(element_type, 4);
        let medium = cook_tip(element_type, 16);
        println!("{element_type}: n=4 {coarse}, n=16 {medium}, n=32 {reference}");
        assert!(coarse < medium && medium < reference, "not monotone");
        assert!(
            (medium - reference).abs() < 0.02 * reference.abs(),
            "{element_type} n=16: {medium} vs {reference}"
        );
        assert!(
            (coarse - reference).abs() < 0.15 * reference.abs(),
            "{element_type} n=4: {coarse} vs {reference}"
        );
    }
}

/// Requirement: a floating body is reported with the node and dof, not as a solver panic.
#[test]
fn unconstrained_model_names_the_floating_dof() {
    let deck = format!(
        "{CUBE}*ELEMENT, TYPE=C3D8, ELSET=CUBE\n1, 1,2,3,4,5,6,7,8\n*SOLID SECTION, ELSET=CUBE, MATERIAL=RUBBER\n\
         *MATERIAL, NAME=RUBBER\n*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n*BOUNDARY\nBOTTOM, 3, 3\n\
         *STEP, NLGEOM\n*STATIC\n0.5, 1.\n*CLOAD\n7, 3, 0.1\n*END STEP\n"
    );
    let (_dir, result) = run_text("floating", &deck);
    let failure = result.unwrap_err();
    let d = &failure.diagnostics[0];
    assert_eq!(d.code, "tread::run::unconstrained", "{d:?}");
    assert!(
        d.message.contains("node") && d.message.contains("dof"),
        "{}",
        d.message
    );
}

/// Requirement: an inverted element is named with its deck line before the run.
#[test]
fn inverted_element_is_named_before_the_run() {
    let deck = homogeneous_deck("C3D8", LAWS[0], LoadMode::Uniaxial, 1.2)
        .replace("1, 1,2,3,4,5,6,7,8", "1, 5,6,7,8,1,2,3,4");
    let (_dir, result) = run_text("inverted", &deck);
    let failure = result.unwrap_err();
    let d = &failure.diagnostics[0];
    assert_eq!(d.code, "tread::run::inverted_element");
    assert!(d.message.starts_with("element 1:"), "{}", d.message);
    assert!(d.span().is_some());
}

/// Requirement: a run that fails part-way (fixed increments crushing the cube) stops with a
/// diagnostic naming the increment, and leaves a valid ODB holding every converged increment.
#[test]
fn failed_run_keeps_the_converged_increments() {
    // λ = 0.7, 0.4, 0.1, then −0.2: the fourth increment cannot exist.
    let deck = homogeneous_deck("C3D8", LAWS[0], LoadMode::Uniaxial, -0.2)
        .replace("*STATIC\n0.1, 1.", "*STATIC, DIRECT\n0.25, 1.");
    let (_dir, result) = run_text("crushed", &deck);
    let failure = result.unwrap_err();
    let d = &failure.diagnostics[0];
    assert_eq!(d.code, "tread::run::no_convergence", "{d:?}");
    assert!(d.message.contains("increment"), "{}", d.message);
    let odb = Odb::open(&failure.summary.odb).unwrap();
    let step = &odb.step_names().unwrap()[0];
    let frames = odb.frames(step).unwrap();
    let converged = failure.summary.steps[0].increments as usize;
    assert!(converged >= 1, "the first increments should converge");
    assert_eq!(
        frames.len(),
        converged + 1,
        "frame 0 plus every converged increment"
    );
    let u = odb.nodal_field(step, NodalVariable::U, converged).unwrap();
    assert_eq!(converged, 3);
    assert!((u[4][2] + 1.2 * 0.25 * converged as f64).abs() < 1e-12);
}

/// Requirement: model definitions the solver does not execute yet (*RIGID BODY, ELSET here:
/// discrete rigid elements) stop the run with "not supported yet" at their line instead of
/// being left out silently.
#[test]
fn unexecuted_constraints_are_refused() {
    let deck = homogeneous_deck("C3D8", LAWS[0], LoadMode::Uniaxial, 1.2).replace(
        "*BOUNDARY\nXMIN",
        "*NODE\n9, 0.5, 0.5, 2.\n*RIGID BODY, REF NODE=9, ELSET=CUBE\n*BOUNDARY\nXMIN",
    );
    let (_dir, result) = run_text("rigid", &deck);
    let failure = result.unwrap_err();
    let d = &failure.diagnostics[0];
    assert_eq!(d.code, "tread::run::not_supported");
    assert!(d.message.contains("*RIGID BODY"), "{}", d.message);
    assert!(d.span().is_some());
}

/// Requirement: *EQUATION ties dofs (master-slave elimination): three top nodes follow the
/// fourth in u3, only that one is prescribed, and its reaction carries the whole top face's
/// force, equal to the closed-form uniaxial nominal stress; the tied nodes move with it.
#[test]
fn equations_tie_degrees_of_freedom() {
    let stretch = 1.5;
    let deck = homogeneous_deck("C3D8", LAWS[0], LoadMode::Uniaxial, stretch)
        .replace(
            "*BOUNDARY\nXMIN",
            "*NSET, NSET=MASTER\n5\n*NSET, NSET=TIED\n6, 7, 8\n*EQUATION\n2\n6, 3, 1., 5, 3, -1.\n2\n7, 3, 1., 5, 3, -1.\n2\n8, 3, 1., 5, 3, -1.\n*BOUNDARY\nXMIN",
        )
        .replace("*BOUNDARY\nTOP, 3, 3,", "*BOUNDARY\nMASTER, 3, 3,")
        .replace("*NODE OUTPUT, NSET=TOP\nRF3\n", "*NODE OUTPUT, NSET=MASTER\nRF3\n*NODE OUTPUT, NSET=TIED\nU3\n");
    let (_dir, result) = run_text("tied", &deck);
    let summary = result.unwrap_or_else(|f| panic!("{:?}", f.diagnostics));
    let odb = Odb::open(&summary.odb).unwrap();
    let material = law_of(LAWS[0]);
    let exact = homogeneous::solve(&*material, LoadMode::Uniaxial, stretch).unwrap();
    let force = last(&odb, "RF3@MASTER");
    assert!(
        (force - exact.nominal_stress[0]).abs() < 1e-6 * exact.nominal_stress[0],
        "{force}"
    );
    for node in [6, 7, 8] {
        let u = last(&odb, &format!("U3@node:{node}"));
        assert!((u - (stretch - 1.0)).abs() < 1e-12, "node {node}: {u}");
    }
}

/// Requirement: follower pressure acts on the current area: a cube pulled by a tensile
/// pressure of 0.4 on its top face (S2) ends with a Cauchy stress S33 of 0.4, with
/// the symmetric solver (load stiffness left out) and with `UNSYMM=YES` (full load stiffness,
/// LU), and the unsymmetric tangent converges quadratically.
#[test]
fn follower_pressure_gives_the_cauchy_stress_with_both_solvers() {
    for unsymmetric in [false, true] {
        let mut deck = homogeneous_deck("C3D8", LAWS[0], LoadMode::Uniaxial, 1.0)
            .replace("*BOUNDARY\nTOP, 3, 3, 0\n", "*DLOAD\n1, P2, -0.4\n");
        if unsymmetric {
            deck = deck.replace("*STEP, NLGEOM", "*STEP, NLGEOM, UNSYMM=YES");
        }
        let (dir, result) = run_text("pressure", &deck);
        let summary = result.unwrap_or_else(|f| panic!("{:?}", f.diagnostics));
        let odb = Odb::open(&summary.odb).unwrap();
        let step = &odb.step_names().unwrap()[0];
        let last_frame = odb.frames(step).unwrap().len() - 1;
        let s = odb
            .element_mean(step, tread::output::ElementVariable::S, last_frame)
            .unwrap();
        // Without the load stiffness Newton converges linearly and stops at Abaqus's
        // tolerance; with it, at round-off.
        let tolerance = if unsymmetric { 1e-9 } else { 1e-4 };
        assert!(
            (s[2] - 0.4).abs() < tolerance,
            "UNSYMM={unsymmetric}: S33 = {}",
            s[2]
        );
        assert!(s[0].abs() < tolerance && s[1].abs() < tolerance);
        if unsymmetric {
            let msg = std::fs::read_to_string(dir.path().join("pressure.msg")).unwrap();
            let residuals: Vec<f64> = msg
                .lines()
                .take_while(|l| !l.contains("converged"))
                .filter_map(|l| l.split("largest residual").nth(1))
                .filter_map(|r| r.split_whitespace().next()?.parse().ok())
                .collect();
            // Quadratic: each residual at most a modest multiple of the previous one squared
            // (in units of the applied load), down to round-off in a few iterations.
            let load = 0.4;
            for w in residuals[1..].windows(2) {
                let (a, b) = (w[0] / load, w[1] / load);
                assert!(
                    b <= 100.0 * a * a || b < 1e-12,
                    "not quadratic: {residuals:?}"
                );
            }
            assert!(*residuals.last().unwrap() < 1e-9, "{residuals:?}");
        }
    }
}

/// Requirement: a hyperelastic law that is not Drucker stable somewhere in the Abaqus range
/// is a warning before the run, naming the mode and strain; a stable one is not.
#[test]
fn drucker_unstable_constants_are_warned_about() {
    let unstable = "*HYPERELASTIC, YEOH\n0.5, -0.2, 0.001, 0.02\n";
    let (_dir, result) = run_text(
        "unstable",
        &homogeneous_deck("C3D8", unstable, LoadMode::Uniaxial, 1.1),
    );
    let summary = result.unwrap_or_else(|f| panic!("{:?}", f.diagnostics));
    let warning = summary
        .warnings
        .iter()
        .find(|d| d.code == "tread::run::unstable_material")
        .expect("an instability warning");
    assert!(
        warning.message.contains("nominal strain"),
        "{}",
        warning.message
    );
    let (_dir, result) = run_text(
        "stable",
        &homogeneous_deck("C3D8", LAWS[0], LoadMode::Uniaxial, 1.1),
    );
    assert!(!result
        .unwrap()
        .warnings
        .iter()
        .any(|d| d.code == "tread::run::unstable_material"));
}

/// Requirement: springs act on their dofs: a cube on one SPRING1 (dof 3) per bottom node,
/// loaded on top and by the weight of a point mass under GRAV, settles so that the spring
/// forces k·u3 sum to the total load.
#[test]
fn springs_and_point_masses() {
    let deck = format!(
        "{CUBE}*ELEMENT, TYPE=C3D8, ELSET=CUBE\n1, 1,2,3,4,5,6,7,8\n\
         *ELEMENT, TYPE=SPRING1, ELSET=SUPPORT\n11, 1\n12, 2\n13, 3\n14, 4\n\
         *ELEMENT, TYPE=MASS, ELSET=WEIGHT\n21, 7\n\
         *SOLID SECTION, ELSET=CUBE, MATERIAL=RUBBER\n*SPRING, ELSET=SUPPORT\n3\n50.\n\
         *MASS, ELSET=WEIGHT\n0.01\n\
         *MATERIAL, NAME=RUBBER\n*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n\
         *BOUNDARY\nXMIN, 1, 1\nYMIN, 2, 2\n\
         *STEP, NLGEOM\n*STATIC\n0.5, 1.\n*CLOAD\nTOP, 3, -0.05\n*DLOAD\nWEIGHT, GRAV, 10., 0., 0., -1.\n\
         *OUTPUT, HISTORY\n*NODE OUTPUT, NSET=BOTTOM\nU3\n*END STEP\n"
    );
    let (_dir, result) = run_text("springs", &deck);
    let summary = result.unwrap_or_else(|f| panic!("{:?}", f.diagnostics));
    let odb = Odb::open(&summary.odb).unwrap();
    // Total downward load 4 x 0.05 + 0.01 x 10 = 0.3, carried by the four springs of 50:
    // their deflections sum to 0.3 / 50 (the corner mass makes them unequal).
    let sum: f64 = (1..=4).map(|n| last(&odb, &format!("U3@node:{n}"))).sum();
    assert!((sum + 0.3 / 50.0).abs() < 1e-6, "sum of U3 = {sum}");
}

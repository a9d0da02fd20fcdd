//! Verification of rebar cords (`*REBAR, ELEMENT=CONTINUUM, GEOMETRY=ISOPARAMETRIC`): decks
//! run through the library entry point, results read back from the ODB and compared with
//! closed forms (rule of mixtures, pantograph, cord forces by hand).

use crate::common;
use common::run_text;
use std::path::Path;
use tread::material::homogeneous::{self, LoadMode};
use tread::output::{ElementVariable, NodalVariable, Odb};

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
*NSET, NSET=BOTTOM
1,2,3,4
*ELEMENT, TYPE=C3D8, ELSET=CUBE
1, 1,2,3,4,5,6,7,8
*SOLID SECTION, ELSET=CUBE, MATERIAL=RUBBER
";

/// A unit cube pulled along X to `stretch` (lateral faces free, symmetry planes), with the
/// rubber `matrix`, the `*REBAR` blocks `rebar` and cord modulus `cord_modulus`.
fn deck(matrix: &str, rebar: &str, cord_modulus: f64, stretch: f64, nlgeom: bool) -> String {
    let cord = format!("*ELASTIC\n{cord_modulus}, 0.3\n");
    cord_deck(matrix, rebar, &cord, stretch, nlgeom)
}

/// [`deck`] with the cord material's behaviours `cord` (keyword lines and data).
fn cord_deck(matrix: &str, rebar: &str, cord: &str, stretch: f64, nlgeom: bool) -> String {
    let u = stretch - 1.0;
    let nlgeom = if nlgeom { "YES" } else { "NO" };
    format!(
        "*HEADING\nrebar cube\n{CUBE}*MATERIAL, NAME=RUBBER\n{matrix}*MATERIAL, NAME=CORD\n{cord}{rebar}\
         *BOUNDARY\nXMIN, 1, 1\nYMIN, 2, 2\nBOTTOM, 3, 3\n*STEP, NLGEOM={nlgeom}, INC=100\n*STATIC\n0.1, 1.\n\
         *BOUNDARY\nXMAX, 1, 1, {u}\n*OUTPUT, FIELD\n*NODE OUTPUT\nU, RF\n*ELEMENT OUTPUT\nS, RBFOR, RBANG\n\
         *OUTPUT, HISTORY\n*NODE OUTPUT, NSET=XMAX\nRF1\n*EL PRINT, ELSET=CUBE\nRBFOR\n*END STEP\n"
    )
}

/// One layer in the plane Y = 1/2 (isoparametric direction 3, edge 1: nodes 1-2), cords at
/// `angle` from X towards Z, bar area 0.01, spacing 0.1 (volume fraction 0.1).
fn ply_y(angle: f64) -> String {
    format!(
        "*REBAR, ELEMENT=CONTINUUM, MATERIAL=CORD, GEOMETRY=ISOPARAMETRIC, NAME=PLY\nCUBE, 0.01, 0.1, {angle}, 0.5, 1, 3\n"
    )
}

fn last(odb: &Odb, history: &str) -> f64 {
    *odb.history(history).unwrap().value.last().unwrap()
}

fn run(name: &str, text: &str) -> (tempfile::TempDir, Odb) {
    let (dir, result) = run_text(name, text);
    let summary = result.unwrap_or_else(|f| panic!("{:#?}", f.diagnostics));
    let odb = Odb::open(&summary.odb).unwrap();
    (dir, odb)
}

/// Requirement (issue 7, rebar): a block with cords along the load under small strain has
/// the rule-of-mixtures modulus E_m + φ E_c (φ = A/s × layer area / volume; rebar add to
/// the matrix, they do not replace it); cords across the load only restrain the Poisson
/// contraction (closed form from Hooke's law); RBFOR = A E_c ε.
#[test]
fn rule_of_mixtures_under_small_strain() {
    let (em, ec, eps) = (10.0, 1000.0, 1e-3);
    let matrix = format!("*ELASTIC\n{em}, 0.3\n");
    let (_d, odb) = run("mixture", &deck(&matrix, &ply_y(0.0), ec, 1.0 + eps, false));
    let force = last(&odb, "RF1@XMAX");
    let exact = (em + 0.1 * ec) * eps;
    assert!((force - exact).abs() < 1e-9 * exact, "{force} vs {exact}");
    let step = &odb.step_names().unwrap()[0];
    let frames = odb.frames(step).unwrap().len();
    let rbfor = odb
        .element_field(step, ElementVariable::RBFOR, frames - 1)
        .unwrap();
    assert_eq!(rbfor.integration_points, 4);
    for f in &rbfor.values {
        assert!((f - 0.01 * ec * eps).abs() < 1e-12, "{f}");
    }
    // Cords along Z (across the load) only resist the Poisson contraction in Z:
    // σ_yy = 0 = λ tr ε + 2μ ε_y, σ_zz = 0 = λ tr ε + (2μ + φ E_c) ε_z (Hooke, solved here).
    let (_d, odb) = run("across", &deck(&matrix, &ply_y(90.0), ec, 1.0 + eps, false));
    let force = last(&odb, "RF1@XMAX");
    let nu = 0.3;
    let (lame, mu) = (
        em * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)),
        em / (2.0 * (1.0 + nu)),
    );
    let (a, b, c, d) = (lame + 2.0 * mu, lame, lame, lame + 2.0 * mu + 0.1 * ec);
    let det = a * d - b * c;
    let (ey, ez) = (
        (-lame * eps * d + lame * eps * b) / det,
        (-a * lame * eps + c * lame * eps) / det,
    );
    let across = lame * (eps + ey + ez) + 2.0 * mu * eps;
    assert!(
        (force - across).abs() < 1e-9 * across,
        "{force} vs {across}"
    );
    assert!(
        across > em * eps * 1.01,
        "the transverse cords stiffen: {across}"
    );
    // Cords at 60° from the load: E_m + φ E_c cos⁴ 60° only if the block could not shear;
    // here it can, so just bounds: the matrix alone < force < the aligned ply.
    let (_d, odb) = run("skewed", &deck(&matrix, &ply_y(60.0), ec, 1.0 + eps, false));
    let force = last(&odb, "RF1@XMAX");
    assert!(force > em * eps && force < exact, "{force}");
}

fn neo_hooke() -> Box<dyn tread::material::Material> {
    let text = format!("{CUBE}*MATERIAL, NAME=RUBBER\n*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n");
    let (_, model, diags) = tread::load_text(Path::new("law.inp"), &text, &Default::default());
    assert!(!diags.has_errors());
    tread::material::registry::build(&model.materials.list[0]).unwrap()
}

/// Requirement: under finite strain (NLGEOM) the cords along the load carry
/// RBFOR = A E ln λ / λ (log strain, Abaqus's rebar strain; reference integration volume),
/// and the reaction is the matrix's uniaxial nominal stress plus the cords crossing the
/// section (width / spacing = 10 of them) — the hand computation.
#[test]
fn cord_forces_under_finite_stretch_match_the_hand_computation() {
    let (ec, stretch) = (50.0, 1.3);
    let matrix = "*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n";
    let (_d, odb) = run("finite", &deck(matrix, &ply_y(0.0), ec, stretch, true));
    let cord = 0.01 * ec * f64::ln(stretch) / stretch;
    let step = &odb.step_names().unwrap()[0];
    let frames = odb.frames(step).unwrap().len();
    let rbfor = odb
        .element_field(step, ElementVariable::RBFOR, frames - 1)
        .unwrap();
    for f in &rbfor.values {
        assert!((f - cord).abs() < 1e-9 * cord, "{f} vs {cord}");
    }
    let rbang = odb
        .element_field(step, ElementVariable::RBANG, frames - 1)
        .unwrap();
    assert!(rbang.values.iter().all(|a| a.abs() < 1e-9), "{rbang:?}");
    let matrix_stress = homogeneous::solve(&*neo_hooke(), LoadMode::Uniaxial, stretch)
        .unwrap()
        .nominal_stress[0];
    let force = last(&odb, "RF1@XMAX");
    let exact = matrix_stress + 10.0 * cord;
    assert!((force - exact).abs() < 1e-8 * exact, "{force} vs {exact}");
    // The .dat file lists RBFOR per rebar point.
    let dat = std::fs::read_to_string(_d.path().join("finite.dat")).unwrap();
    assert!(dat.contains("rebar force"), "{dat}");
}

/// Requirement: two plies at ±θ stretched along their bisector scissor like a pantograph:
/// with stiff cords (nearly inextensible) the current cord angle follows cos θ = λ cos θ₀;
/// RBANG equals the angle of F a₀, tan θ = (λ_y/λ_x) tan θ₀, from the nodal displacements.
#[test]
fn two_ply_pantograph() {
    let theta0: f64 = 30.0;
    // Plies in the plane Z = 1/2 (isoparametric direction 2, edge 2: nodes 5-6 along +X).
    let plies = format!(
        "*REBAR, ELEMENT=CONTINUUM, MATERIAL=CORD, GEOMETRY=ISOPARAMETRIC, NAME=PLUS\nCUBE, 0.01, 0.1, {theta0}, 0.5, 2, 2\n\
         *REBAR, ELEMENT=CONTINUUM, MATERIAL=CORD, GEOMETRY=ISOPARAMETRIC, NAME=MINUS\nCUBE, 0.01, 0.1, -{theta0}, 0.5, 2, 2\n"
    );
    let stretch = 1.05;
    let matrix = "*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n";
    let (_d, odb) = run("pantograph", &deck(matrix, &plies, 1e5, stretch, true));
    let step = &odb.step_names().unwrap()[0];
    let frames = odb.frames(step).unwrap().len();
    let u = odb.nodal_field(step, NodalVariable::U, frames - 1).unwrap();
    let (lx, ly) = (1.0 + u[6][0], 1.0 + u[6][1]); // node 7 at (1, 1, 1)
    assert!((lx - stretch).abs() < 1e-12);
    let kinematic = ((ly / lx) * theta0.to_radians().tan()).atan().to_degrees();
    let pantograph = (stretch * theta0.to_radians().cos()).acos().to_degrees();
    let rbang = odb
        .element_field(step, ElementVariable::RBANG, frames - 1)
        .unwrap();
    assert_eq!(rbang.integration_points, 8);
    for (k, a) in rbang.values.iter().enumerate() {
        let sign = if k < 4 { 1.0 } else { -1.0 };
        assert!((a - sign * kinematic).abs() < 1e-9, "{a} vs {kinematic}");
        assert!(
            (a - sign * pantograph).abs() < 0.05,
            "{a} vs the pantograph {pantograph}"
        );
    }
    // The cords closed from 30° by more than 5°: the test would fail without rebar.
    assert!(pantograph < 25.0 && kinematic < 25.0, "{kinematic}");
}

/// The static `deck` as a `*DYNAMIC, EXPLICIT` step of period 1 whose stretch follows a
/// smooth step reaching its value at t = 1/2 (then held), with energy history output.
fn explicit_deck(static_deck: &str) -> String {
    static_deck
        .replace(
            "*BOUNDARY\nXMIN",
            "*AMPLITUDE, NAME=RAMP, DEFINITION=SMOOTH STEP\n0., 0., 0.5, 1.\n*BOUNDARY\nXMIN",
        )
        .replace("*STATIC\n0.1, 1.\n", "*DYNAMIC, EXPLICIT\n, 1.\n")
        .replace("*BOUNDARY\nXMAX", "*BOUNDARY, AMPLITUDE=RAMP\nXMAX")
        .replace("*EL PRINT, ELSET=CUBE\nRBFOR\n", "")
        .replace("RF1\n", "RF1\n*ENERGY OUTPUT\nALLKE, ALLIE, ETOTAL\n")
}

/// Requirement: rebar work in `*DYNAMIC, EXPLICIT`: a cube with cords along the load,
/// pulled slowly (smooth step, period ≫ wave transit) ends with the static cord force
/// A E ln λ / λ within 1 %, and the stiffer cords shorten the stable increment (more
/// increments than the same run without rebar).
#[test]
fn explicit_dynamics_carries_the_cord_force() {
    let (em, ec, stretch) = (10.0, 1000.0, 1.01);
    let explicit = |rebar: &str| -> String {
        explicit_deck(&deck(
            &format!("*ELASTIC\n{em}, 0.3\n*DENSITY\n1e-3\n"),
            rebar,
            ec,
            stretch,
            true,
        ))
    };
    let (dir, result) = run_text("explicit", &explicit(&ply_y(0.0)));
    let summary = result.unwrap_or_else(|f| panic!("{:#?}", f.diagnostics));
    let odb = Odb::open(&summary.odb).unwrap();
    let step = &odb.step_names().unwrap()[0];
    let frames = odb.frames(step).unwrap().len();
    let rbfor = odb
        .element_field(step, ElementVariable::RBFOR, frames - 1)
        .unwrap();
    let cord = 0.01 * ec * f64::ln(stretch) / stretch;
    for f in &rbfor.values {
        assert!((f - cord).abs() < 0.01 * cord, "{f} vs {cord}");
    }
    drop(dir);
    let (_dir, plain) = run_text("plain", &explicit(""));
    let plain = plain.unwrap_or_else(|f| panic!("{:#?}", f.diagnostics));
    assert!(
        summary.steps[0].increments > plain.steps[0].increments,
        "{} vs {}",
        summary.steps[0].increments,
        plain.steps[0].increments
    );
}

/// The cube with an SFM3D4 surface in the plane Z = 1/2 embedded in it, carrying the
/// `*REBAR LAYER` lines `layers` (angles from the default local 1-direction, global X).
fn embedded_surface(layers: &str) -> String {
    format!(
        "*NODE\n11, 0,0,0.5\n12, 1,0,0.5\n13, 1,1,0.5\n14, 0,1,0.5\n*ELEMENT, TYPE=SFM3D4, ELSET=PLY\n2, 11,12,13,14\n\
         *SURFACE SECTION, ELSET=PLY\n*REBAR LAYER\n{layers}*EMBEDDED ELEMENT, HOST ELSET=CUBE\nPLY\n"
    )
}

/// Requirement: a `*REBAR LAYER` in SFM3D4 surface elements embedded in the solid
/// (`*EMBEDDED ELEMENT`: the surface nodes follow the host's shape functions) gives the same
/// rule of mixtures as continuum rebar, and two embedded plies at ±30° follow the pantograph.
#[test]
fn embedded_surface_layers() {
    let (em, ec, eps) = (10.0, 1000.0, 1e-3);
    let matrix = format!("*ELASTIC\n{em}, 0.3\n");
    let layer = embedded_surface("BELT, 0.01, 0.1, 0., CORD, 0.\n");
    let (_d, odb) = run("embedded", &deck(&matrix, &layer, ec, 1.0 + eps, false));
    let force = last(&odb, "RF1@XMAX");
    let exact = (em + 0.1 * ec) * eps;
    assert!((force - exact).abs() < 1e-9 * exact, "{force} vs {exact}");
    let step = &odb.step_names().unwrap()[0];
    let frames = odb.frames(step).unwrap().len();
    let rbfor = odb
        .element_field(step, ElementVariable::RBFOR, frames - 1)
        .unwrap();
    // Element 2 (dense index 1) is the surface.
    for f in &rbfor.values[4..8] {
        assert!((f - 0.01 * ec * eps).abs() < 1e-12, "{f}");
    }
    let plies =
        embedded_surface("PLUS, 0.01, 0.1, 0., CORD, 30.\nMINUS, 0.01, 0.1, 0., CORD, -30.\n");
    let stretch = 1.05;
    let rubber = "*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n";
    let (_d, odb) = run("embedded_plies", &deck(rubber, &plies, 1e5, stretch, true));
    let frames = odb.frames(step).unwrap().len();
    let u = odb.nodal_field(step, NodalVariable::U, frames - 1).unwrap();
    let (lx, ly) = (1.0 + u[6][0], 1.0 + u[6][1]);
    let kinematic = ((ly / lx) * 30f64.to_radians().tan()).atan().to_degrees();
    let pantograph = (stretch * 30f64.to_radians().cos()).acos().to_degrees();
    let rbang = odb
        .element_field(step, ElementVariable::RBANG, frames - 1)
        .unwrap();
    let ip = rbang.integration_points;
    for k in 0..8 {
        let a = rbang.values[ip + k];
        let sign = if k < 4 { 1.0 } else { -1.0 };
        assert!((a - sign * kinematic).abs() < 1e-9, "{a} vs {kinematic}");
        assert!((a - sign * pantograph).abs() < 0.05, "{a} vs {pantograph}");
    }
    // The embedded nodes follow the host: node 13 at (1, 1, 1/2) moves with nodes 3 and 7.
    assert!((u[10][0] - 0.5 * (u[2][0] + u[6][0])).abs() < 1e-12);
}

/// Requirement (deck language, rebar inside a part as Abaqus/CAE writes it): the cube of
/// [`rule_of_mixtures_under_small_strain`] written as a `*PART` with its section and
/// `*REBAR` inside, instanced turned 90° about Z and pulled along global Y, gives the
/// rule-of-mixtures force of the flat deck: the cords follow the instance.
#[test]
fn rebar_inside_a_turned_part_instance() {
    let (em, ec, eps) = (10.0, 1000.0, 1e-3);
    let part = CUBE.replace("*NODE", "*PART, NAME=CUBE PART\n*NODE") + &ply_y(0.0) + "*END PART\n";
    let text = format!(
        "*HEADING\nrebar cube in a part\n{part}*ASSEMBLY, NAME=A\n*INSTANCE, NAME=I, PART=CUBE PART\n\
         0, 0, 0\n0, 0, 0, 0, 0, 1, 90\n*END INSTANCE\n*END ASSEMBLY\n\
         *MATERIAL, NAME=RUBBER\n*ELASTIC\n{em}, 0.3\n*MATERIAL, NAME=CORD\n*ELASTIC\n{ec}, 0.3\n\
         *BOUNDARY\nI.XMIN, 2, 2\nI.YMIN, 1, 1\nI.BOTTOM, 3, 3\n*STEP, NLGEOM=NO, INC=100\n*STATIC\n0.1, 1.\n\
         *BOUNDARY\nI.XMAX, 2, 2, {eps}\n*OUTPUT, HISTORY\n*NODE OUTPUT, NSET=I.XMAX\nRF2\n*END STEP\n"
    );
    let (_d, odb) = run("part_mixture", &text);
    let force = last(&odb, "RF2@I.XMAX");
    let exact = (em + 0.1 * ec) * eps;
    assert!((force - exact).abs() < 1e-9 * exact, "{force} vs {exact}");
}

/// The embedded cube (`embedded_surface`) with the orientations `orientations` defined.
fn oriented_surface(orientations: &str, layers: &str) -> String {
    format!("{orientations}{}", embedded_surface(layers))
}

/// RF1 at the end, U of every node, RBFOR and RBANG of the surface element's points.
struct LayerRun {
    force: f64,
    u: Vec<[f64; 3]>,
    rbfor: Vec<f64>,
    rbang: Vec<f64>,
}

fn layer_run(name: &str, text: &str) -> LayerRun {
    let (_d, odb) = run(name, text);
    let step = &odb.step_names().unwrap()[0];
    let frames = odb.frames(step).unwrap().len();
    let field = |v| {
        let f = odb.element_field(step, v, frames - 1).unwrap();
        let ip = f.integration_points;
        // Element 2 (dense index 1) is the surface.
        f.values[ip..2 * ip]
            .iter()
            .copied()
            .filter(|x| !x.is_nan())
            .collect::<Vec<f64>>()
    };
    LayerRun {
        force: last(&odb, "RF1@XMAX"),
        u: odb.nodal_field(step, NodalVariable::U, frames - 1).unwrap(),
        rbfor: field(ElementVariable::RBFOR),
        rbang: field(ElementVariable::RBANG),
    }
}

/// Assert that two runs respond alike: reaction force and RBFOR to 1e-10 (relative), nodal
/// displacements to 1e-12.
fn assert_same_response(a: &LayerRun, b: &LayerRun) {
    assert!(
        (a.force - b.force).abs() < 1e-10 * b.force.abs(),
        "{} vs {}",
        a.force,
        b.force
    );
    for (x, y) in a.u.iter().zip(&b.u) {
        for k in 0..3 {
            assert!((x[k] - y[k]).abs() < 1e-12, "{x:?} vs {y:?}");
        }
    }
    assert_eq!(a.rbfor.len(), b.rbfor.len());
    for (x, y) in a.rbfor.iter().zip(&b.rbfor) {
        assert!((x - y).abs() < 1e-10 * y.abs().max(1e-12), "{x} vs {y}");
    }
}

/// Requirement (issue 7, rebar orientation): a `*REBAR LAYER` whose `*ORIENTATION` turns
/// the local axes by 30° about the surface normal (second data line `3, 30.`: axis 3 is
/// nearest the normal, axis 1 projected is the layer's local 1-direction) with cord angle 0
/// is the layer without orientation at 30°: reaction force, displacements and RBFOR agree
/// to round-off; RBANG is measured from the orientation's local 1-direction, so it is 0
/// with the orientation and the current angle from X (below 30°) without.
#[test]
fn layer_orientation_turns_the_reference_direction() {
    let rubber = "*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n";
    let stretch = 1.05;
    let turned = oriented_surface(
        "*ORIENTATION, NAME=TURNED\n1., 0., 0., 0., 1., 0.\n3, 30.\n",
        "BELT, 0.01, 0.1, 0., CORD, 0., TURNED\n",
    );
    let plain = embedded_surface("BELT, 0.01, 0.1, 0., CORD, 30.\n");
    let a = layer_run("turned", &deck(rubber, &turned, 1e3, stretch, true));
    let b = layer_run("angled", &deck(rubber, &plain, 1e3, stretch, true));
    assert_eq!(a.rbfor.len(), 4);
    assert_same_response(&a, &b);
    // RBANG: from each run's own local 1-direction; the single off-axis ply also shears
    // the cube, so the cords turn towards the load from 30° (27.9°).
    for (x, y) in a.rbang.iter().zip(&b.rbang) {
        assert!(x.abs() < 1e-10, "{x}");
        assert!(*y > 20.0 && *y < 29.5, "{y}");
    }
    // The cords pull (on average: the single ply bends the element, 0.20 to −0.05).
    assert!(b.rbfor.iter().sum::<f64>() > 0.1, "{:?}", b.rbfor);
}

/// Requirement: two plies at ±30° given through orientations (`3, 30.` and `3, -30.`,
/// cord angle 0) stretched along their bisector are the plies given by angle (force and
/// RBFOR to round-off) and scissor like the pantograph, cos θ = λ cos θ₀ within 0.05°.
#[test]
fn plies_through_orientations_follow_the_pantograph() {
    let rubber = "*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n";
    let stretch = 1.05;
    let oriented = oriented_surface(
        "*ORIENTATION, NAME=PLUS\n1., 0., 0., 0., 1., 0.\n3, 30.\n\
         *ORIENTATION, NAME=MINUS\n1., 0., 0., 0., 1., 0.\n3, -30.\n",
        "PLUS, 0.01, 0.1, 0., CORD, 0., PLUS\nMINUS, 0.01, 0.1, 0., CORD, 0., MINUS\n",
    );
    let angled =
        embedded_surface("PLUS, 0.01, 0.1, 0., CORD, 30.\nMINUS, 0.01, 0.1, 0., CORD, -30.\n");
    let a = layer_run(
        "oriented_plies",
        &deck(rubber, &oriented, 1e5, stretch, true),
    );
    let b = layer_run("angled_plies", &deck(rubber, &angled, 1e5, stretch, true));
    assert_eq!(a.rbfor.len(), 8);
    assert_same_response(&a, &b);
    let (lx, ly) = (1.0 + a.u[6][0], 1.0 + a.u[6][1]);
    let current = ((ly / lx) * 30f64.to_radians().tan()).atan().to_degrees();
    let pantograph = (stretch * 30f64.to_radians().cos()).acos().to_degrees();
    assert!(
        (current - pantograph).abs() < 0.05,
        "{current} vs {pantograph}"
    );
    assert!(current < 25.0, "the plies closed: {current}");
    // Measured from each ply's own local 1-direction, which turns with it.
    assert!(a.rbang.iter().all(|x| x.abs() < 1e-10), "{:?}", a.rbang);
}

/// Requirement: a cylindrical `*ORIENTATION` (axis along global Y through (−10, 0, ½), so
/// local 1 is radial = +X on the layer, 2 circumferential = −Z along the layer's normal and
/// 3 axial = Y) with axis 2 named nearest the normal puts the layer's local 1-direction on
/// axis 3: cord angle 0 is the default-direction layer at 90° (cords along Y).
#[test]
fn cylindrical_orientation_on_a_layer() {
    let (em, ec, eps) = (10.0, 1000.0, 1e-3);
    let matrix = format!("*ELASTIC\n{em}, 0.3\n");
    let cylinder = oriented_surface(
        "*ORIENTATION, NAME=HOOP, SYSTEM=CYLINDRICAL\n-10., 0., 0.5, -10., 1., 0.5\n2, 0.\n",
        "BELT, 0.01, 0.1, 0., CORD, 0., HOOP\n",
    );
    let plain = embedded_surface("BELT, 0.01, 0.1, 0., CORD, 90.\n");
    let a = layer_run("cylinder", &deck(&matrix, &cylinder, ec, 1.0 + eps, false));
    let b = layer_run("across", &deck(&matrix, &plain, ec, 1.0 + eps, false));
    let (_d, none) = run("no_cords", &deck(&matrix, "", ec, 1.0 + eps, false));
    let bare = last(&none, "RF1@XMAX");
    assert_same_response(&a, &b);
    // Cords along Y restrain the Poisson contraction: the force differs from the bare cube's.
    assert!(
        (b.force - bare).abs() > 1e-4 * bare,
        "{} vs {bare}",
        b.force
    );
    assert!(
        b.rbfor.iter().all(|f| *f < 0.0),
        "cords across the load shorten"
    );
}

/// Requirement (issue 7, embedded layers in explicit): an SFM3D4 cord layer embedded in the
/// cube (`*EMBEDDED ELEMENT`: the surface nodes carry no mass, their forces go to the host
/// nodes, they move with the host interpolation) stretched slowly in `*DYNAMIC, EXPLICIT`
/// ends with the `*STATIC` reaction force and cord forces within 1 %; ETOTAL drifts by less
/// than 1 % of the largest ALLIE; the embedded cords shorten the stable increment (their
/// stiffness bound acts on the host masses).
#[test]
fn embedded_layer_in_explicit_matches_static() {
    let (em, ec, stretch) = (10.0, 1000.0, 1.01);
    let matrix = format!("*ELASTIC\n{em}, 0.3\n*DENSITY\n1e-3\n");
    let layer = embedded_surface("BELT, 0.01, 0.1, 0., CORD, 0.\n");
    let statics = layer_run("embedded_static", &deck(&matrix, &layer, ec, stretch, true));
    let text = explicit_deck(&deck(&matrix, &layer, ec, stretch, true));
    let (_d, result) = run_text("embedded_explicit", &text);
    let summary = result.unwrap_or_else(|f| panic!("{:#?}", f.diagnostics));
    let odb = Odb::open(&summary.odb).unwrap();
    let step = &odb.step_names().unwrap()[0];
    let frames = odb.frames(step).unwrap().len();
    let force = last(&odb, "RF1@XMAX");
    let rbfor = odb
        .element_field(step, ElementVariable::RBFOR, frames - 1)
        .unwrap();
    let ip = rbfor.integration_points;
    let u = odb.nodal_field(step, NodalVariable::U, frames - 1).unwrap();
    let energies = odb.energies().unwrap();
    let max_ie = energies
        .energies
        .iter()
        .map(|e| e.allie)
        .fold(0.0, f64::max);
    let e0 = energies.energies[0].etotal;
    let drift = energies
        .energies
        .iter()
        .map(|e| (e.etotal - e0).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "embedded explicit ({} increments): RF1 {force:.6e} (static {:.6e}, {:+.3} %), RBFOR {:.6e} (static {:.6e}), ETOTAL drift {drift:.3e} = {:.4} % of max ALLIE {max_ie:.4e}",
        summary.steps[0].increments,
        statics.force,
        100.0 * (force / statics.force - 1.0),
        rbfor.values[ip],
        statics.rbfor[0],
        100.0 * drift / max_ie
    );
    assert!(
        (force - statics.force).abs() < 0.01 * statics.force,
        "{force} vs {}",
        statics.force
    );
    for (f, s) in rbfor.values[ip..2 * ip].iter().zip(&statics.rbfor) {
        assert!((f - s).abs() < 0.01 * s, "{f} vs {s}");
    }
    // The cords carry most of the force (φ E_c = 10 E_m): a cord force near A E_c ε.
    assert!(statics.rbfor[0] > 0.5 * 0.01 * ec * (stretch - 1.0));
    assert!(
        drift < 0.01 * max_ie,
        "ETOTAL drift {drift} vs ALLIE {max_ie}"
    );
    // Node 13 at (1, 1, 1/2) follows the host interpolation, ½(u₃ + u₇).
    for ((e, a), b) in u[10].iter().zip(&u[2]).zip(&u[6]) {
        assert!((e - 0.5 * (a + b)).abs() < 1e-12, "{e} vs {a}, {b}");
    }
    let bare = explicit_deck(&deck(&matrix, "", ec, stretch, true));
    let (_d, plain) = run_text("embedded_explicit_bare", &bare);
    let plain = plain.unwrap_or_else(|f| panic!("{:#?}", f.diagnostics));
    assert!(
        summary.steps[0].increments > plain.steps[0].increments,
        "{} vs {}",
        summary.steps[0].increments,
        plain.steps[0].increments
    );
}

/// Incompressible neo-Hooke cords, C10 = 25 (μ₀ = 50, E₀ = 3 μ₀ = 150): uniaxial nominal
/// stress P = 2 C10 (λ − λ⁻²) and energy W = C10 (λ² + 2/λ − 3) per reference volume.
const NEO_CORD: &str = "*HYPERELASTIC, NEO HOOKE\n25., 0.\n";
const NEO_CORD_C10: f64 = 25.0;

fn neo_cord_nominal(stretch: f64) -> f64 {
    2.0 * NEO_CORD_C10 * (stretch - stretch.powi(-2))
}

fn neo_cord_energy(stretch: f64) -> f64 {
    NEO_CORD_C10 * (stretch * stretch + 2.0 / stretch - 3.0)
}

/// The law of the first material of a deck with `behaviours`.
fn law_of(behaviours: &str) -> Box<dyn tread::material::Material> {
    let text = format!("{CUBE}*MATERIAL, NAME=RUBBER\n{behaviours}");
    let (_, model, diags) = tread::load_text(Path::new("law.inp"), &text, &Default::default());
    assert!(!diags.has_errors());
    tread::material::registry::build(&model.materials.list[0]).unwrap()
}

/// The cube deck of [`cord_deck`] with fixed increments `increment` and the energies in the
/// history output.
fn energy_deck(matrix: &str, rebar: &str, cord: &str, stretch: f64, increment: f64) -> String {
    cord_deck(matrix, rebar, cord, stretch, true)
        .replace(
            "*STATIC\n0.1, 1.\n",
            &format!("*STATIC, DIRECT\n{increment}, 1.\n"),
        )
        .replace("RF1\n", "RF1\n*ENERGY OUTPUT\nALLSE, ALLWK\n")
}

/// Requirement (issue 7, item 5: hyperelastic cords): a cube with `*HYPERELASTIC` cords
/// along the load, stretched to λ = 2 under NLGEOM, has the rule-of-mixtures reaction
/// RF1 = P_matrix(λ) + (width/s) A P_cord(λ) with the cords' closed-form uniaxial nominal
/// stress (incompressible neo-Hooke; a compressible Mooney-Rivlin against the independent
/// homogeneous point driver), RBFOR = A P_cord by hand, ALLSE = W_matrix + (A/s) W_cord, and
/// ALLWK (trapezoid rule on the reactions) agrees with ALLSE.
#[test]
fn hyperelastic_cords_follow_the_rule_of_mixtures() {
    let matrix = "*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n";
    let stretch = 2.0;
    let mooney = "*HYPERELASTIC, MOONEY-RIVLIN\n20., 5., 0.002\n";
    let host = homogeneous::solve(&*neo_hooke(), LoadMode::Uniaxial, stretch).unwrap();
    let driver = homogeneous::solve(&*law_of(mooney), LoadMode::Uniaxial, stretch).unwrap();
    for (name, cord, nominal, energy) in [
        (
            "neo",
            NEO_CORD,
            neo_cord_nominal(stretch),
            neo_cord_energy(stretch),
        ),
        (
            "mooney",
            mooney,
            driver.nominal_stress[0],
            driver.stored_energy,
        ),
    ] {
        let text = energy_deck(matrix, &ply_y(0.0), cord, stretch, 0.02);
        let (_d, odb) = run(&format!("hyper_{name}"), &text);
        let force = last(&odb, "RF1@XMAX");
        let exact = host.nominal_stress[0] + 10.0 * 0.01 * nominal;
        eprintln!("{name}: RF1 {force:.10e} vs {exact:.10e}");
        assert!(
            (force - exact).abs() < 1e-8 * exact,
            "{name}: {force} vs {exact}"
        );
        let step = &odb.step_names().unwrap()[0];
        let frames = odb.frames(step).unwrap().len();
        let rbfor = odb
            .element_field(step, ElementVariable::RBFOR, frames - 1)
            .unwrap();
        for f in &rbfor.values {
            assert!((f - 0.01 * nominal).abs() < 1e-9 * f.abs(), "{name}: {f}");
        }
        let energies = odb.energies().unwrap();
        let end = energies.energies.last().unwrap();
        let stored = host.stored_energy + 0.1 * energy;
        eprintln!(
            "{name}: ALLSE {:.10e} vs {stored:.10e}, ALLWK {:.10e}",
            end.allse, end.allwk
        );
        assert!(
            (end.allse - stored).abs() < 1e-8 * stored,
            "{name}: {end:?}"
        );
        assert!(
            (end.allwk - end.allse).abs() < 1e-3 * stored,
            "{name}: {end:?}"
        );
    }
    // The compressible cord really is compressible: its lateral stretch is not λ^{-1/2}.
    assert!((driver.stretches[1] - stretch.powf(-0.5)).abs() > 1e-4);
}

/// Requirement: under NLGEOM=NO a hyperelastic cord is evaluated at the stretch whose Green
/// strain is the small strain ε (as the solid elements evaluate their laws): σ = P(λ)/λ with
/// λ = √(1 + 2ε); RF1 = E_m ε + φ σ, RBFOR = A σ.
#[test]
fn hyperelastic_cords_under_small_strain() {
    let (em, eps) = (10.0, 1e-3);
    let matrix = format!("*ELASTIC\n{em}, 0.\n");
    let (_d, odb) = run(
        "hyper_small",
        &cord_deck(&matrix, &ply_y(0.0), NEO_CORD, 1.0 + eps, false),
    );
    let stretch = (1.0 + 2.0 * eps).sqrt();
    let sigma = neo_cord_nominal(stretch) / stretch;
    let force = last(&odb, "RF1@XMAX");
    let exact = em * eps + 0.1 * sigma;
    assert!((force - exact).abs() < 1e-9 * exact, "{force} vs {exact}");
    // Close to the linear rule of mixtures with E₀ = 150.
    assert!(
        (force / ((em + 0.1 * 150.0) * eps) - 1.0).abs() < 5e-3,
        "{force}"
    );
    let step = &odb.step_names().unwrap()[0];
    let frames = odb.frames(step).unwrap().len();
    let rbfor = odb
        .element_field(step, ElementVariable::RBFOR, frames - 1)
        .unwrap();
    for f in &rbfor.values {
        assert!((f - 0.01 * sigma).abs() < 1e-12, "{f}");
    }
}

/// Requirement: Newton stays quadratic with hyperelastic cords (the consistent tangent
/// includes dλ_t/dλ of the compressible cord's lateral equilibrium): compressible Yeoh cords
/// across the load (along Z, compressed by the Poisson contraction, so that they act on free
/// dofs), the cube pulled to λ = 1.8; in the asymptotic range (residual < 0.1, forces of
/// order 1-10) every correction satisfies r_{k+1} ≤ C r_k² with C < 5 (measured C ≤ 1.91,
/// 1.75 with linear cords; a tangent missing a term converges linearly, C ≫ 5). Residuals
/// printed from JOB.msg.
#[test]
fn newton_stays_quadratic_with_hyperelastic_cords() {
    let matrix = "*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n";
    let cord = "*HYPERELASTIC, YEOH\n20., 0.5, 0.05, 0.004\n";
    let text = cord_deck(matrix, &ply_y(90.0), cord, 1.8, true);
    let (dir, result) = run_text("hyper_newton", &text);
    result.unwrap_or_else(|f| panic!("{:#?}", f.diagnostics));
    let msg = std::fs::read_to_string(dir.path().join("hyper_newton.msg")).unwrap();
    let mut checked = 0;
    for block in msg.split(" STEP ").skip(1) {
        let residuals = common::residuals(block);
        println!("{residuals:?}");
        for w in residuals.windows(2) {
            if w[0] < 0.1 && w[0] > 0.0 && w[1] > 1e-12 {
                let c = w[1] / (w[0] * w[0]);
                assert!(c < 5.0, "not quadratic: C = {c} in {residuals:?}");
                checked += 1;
            }
        }
    }
    assert!(checked >= 6, "too few corrections to judge: {msg}");
}

/// Requirement: the hyperelastic cube in `*DYNAMIC, EXPLICIT`, pulled slowly to λ = 1.5
/// (smooth step over half of period 1), ends with the static reaction and cord force within
/// 2 %, keeps its energy balance (ETOTAL drift < 1 % of max ALLIE), and the cords shorten
/// the stable increment (more increments than without them).
#[test]
fn hyperelastic_cords_in_explicit_match_static() {
    let matrix = "*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n*DENSITY\n1e-3\n";
    let stretch = 1.5;
    let host = homogeneous::solve(&*neo_hooke(), LoadMode::Uniaxial, stretch).unwrap();
    let statics = host.nominal_stress[0] + 0.1 * neo_cord_nominal(stretch);
    let text = explicit_deck(&cord_deck(matrix, &ply_y(0.0), NEO_CORD, stretch, true));
    let (_d, result) = run_text("hyper_explicit", &text);
    let summary = result.unwrap_or_else(|f| panic!("{:#?}", f.diagnostics));
    let odb = Odb::open(&summary.odb).unwrap();
    let force = last(&odb, "RF1@XMAX");
    let step = &odb.step_names().unwrap()[0];
    let frames = odb.frames(step).unwrap().len();
    let rbfor = odb
        .element_field(step, ElementVariable::RBFOR, frames - 1)
        .unwrap();
    let energies = odb.energies().unwrap();
    let max_ie = energies
        .energies
        .iter()
        .map(|e| e.allie)
        .fold(0.0, f64::max);
    let e0 = energies.energies[0].etotal;
    let drift = energies
        .energies
        .iter()
        .map(|e| (e.etotal - e0).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "hyperelastic explicit ({} increments): RF1 {force:.6e} (static {statics:.6e}, {:+.3} %), RBFOR {:.6e} (static {:.6e}), ETOTAL drift {drift:.3e} of max ALLIE {max_ie:.4e}",
        summary.steps[0].increments,
        100.0 * (force / statics - 1.0),
        rbfor.values[0],
        0.01 * neo_cord_nominal(stretch)
    );
    assert!(
        (force - statics).abs() < 0.02 * statics,
        "{force} vs {statics}"
    );
    for f in &rbfor.values {
        let exact = 0.01 * neo_cord_nominal(stretch);
        assert!((f - exact).abs() < 0.02 * exact, "{f} vs {exact}");
    }
    assert!(
        drift < 0.01 * max_ie,
        "ETOTAL drift {drift} vs ALLIE {max_ie}"
    );
    let bare = explicit_deck(&cord_deck(matrix, "", NEO_CORD, stretch, true));
    let (_d, plain) = run_text("hyper_explicit_bare", &bare);
    let plain = plain.unwrap_or_else(|f| panic!("{:#?}", f.diagnostics));
    assert!(
        summary.steps[0].increments > plain.steps[0].increments,
        "{} vs {}",
        summary.steps[0].increments,
        plain.steps[0].increments
    );
}

/// Requirement: an embedded SFM3D4 `*REBAR LAYER` with a hyperelastic cord material carries
/// the same cords as the continuum rebar: RF1 and RBFOR of the rule of mixtures at λ = 1.5.
#[test]
fn embedded_layer_with_hyperelastic_cords() {
    let matrix = "*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n";
    let stretch = 1.5;
    let layer = embedded_surface("BELT, 0.01, 0.1, 0., CORD, 0.\n");
    let (_d, odb) = run(
        "hyper_layer",
        &cord_deck(matrix, &layer, NEO_CORD, stretch, true),
    );
    let host = homogeneous::solve(&*neo_hooke(), LoadMode::Uniaxial, stretch).unwrap();
    let exact = host.nominal_stress[0] + 0.1 * neo_cord_nominal(stretch);
    let force = last(&odb, "RF1@XMAX");
    assert!((force - exact).abs() < 1e-8 * exact, "{force} vs {exact}");
    let step = &odb.step_names().unwrap()[0];
    let frames = odb.frames(step).unwrap().len();
    let rbfor = odb
        .element_field(step, ElementVariable::RBFOR, frames - 1)
        .unwrap();
    let ip = rbfor.integration_points;
    for f in &rbfor.values[ip..ip + 4] {
        let cord = 0.01 * neo_cord_nominal(stretch);
        assert!((f - cord).abs() < 1e-9 * cord, "{f} vs {cord}");
    }
}

/// Requirement: the verification deck `decks/verification/hyperelastic_cords.inp` (2 × 2 × 2
/// C3D8, neo-Hooke matrix and incompressible neo-Hooke cords, λ = 2) gives the reaction its
/// header states, P_matrix(2) + 0.2 P_cord(2), to 1e-7, RBFOR = A P_cord = 4.375 N at every
/// rebar point, and ALLSE = W_matrix + 0.2 W_cord with ALLWK within 1 %.
#[test]
fn hyperelastic_cords_verification_deck() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("decks/verification/hyperelastic_cords.inp");
    let text = std::fs::read_to_string(path).unwrap();
    let (_d, odb) = run("hyperelastic_cords", &text);
    let host = homogeneous::solve(&*neo_hooke(), LoadMode::Uniaxial, 2.0).unwrap();
    let exact = host.nominal_stress[0] + 0.2 * neo_cord_nominal(2.0);
    let force = last(&odb, "RF1@XMAX");
    eprintln!("verification deck: RF1 {force:.9} vs {exact:.9}");
    // The deck runs Abaqus's default Newton controls: the converged iterate of its last
    // increment carries 1.8e-8 of the reaction (measured with the f64 and the mixed solver alike).
    assert!((force - exact).abs() < 1e-7 * exact, "{force} vs {exact}");
    assert!(
        (exact - 19.233956).abs() < 1e-6,
        "the header's number: {exact}"
    );
    let step = &odb.step_names().unwrap()[0];
    let frames = odb.frames(step).unwrap().len();
    let rbfor = odb
        .element_field(step, ElementVariable::RBFOR, frames - 1)
        .unwrap();
    assert_eq!(rbfor.values.len(), 8 * 4);
    for f in &rbfor.values {
        assert!((f - 4.375).abs() < 1e-9 * 4.375, "{f}");
    }
    let e = *odb.energies().unwrap().energies.last().unwrap();
    let stored = host.stored_energy + 0.2 * neo_cord_energy(2.0);
    assert!(
        (e.allse - stored).abs() < 1e-8 * stored,
        "{e:?} vs {stored}"
    );
    assert!((e.allwk - e.allse).abs() < 1e-2 * stored, "{e:?}");
}

/// An `n`³ block of side 1 of C3D8 (neo-Hooke C10 = 0.5, D1 = 0.02; nodes as
/// `common::brick_elements` numbers them) with linear cords (E_c = 1000, A = 0.01, s = 0.1),
/// `cords` their definition (`*REBAR` lines on element set BLOCK, or an embedded grid of
/// surface elements: [`embedded_grid`]); `load` "tension" pulls the face X = 1 to 1.3
/// (symmetry planes X, Y, Z = 0), "shear" moves the top face Z = 1 by 0.3 along X over
/// the fixed bottom; NLGEOM, ten fixed increments, Newton continued to r/q ≤ 1e-10 (so that
/// its asymptotic range is seen; Abaqus's default R_n = 5e-3 stops it after 2-3 corrections).
fn angled_block(n: usize, cords: &str, load: &str) -> String {
    let h = 1.0 / n as f64;
    let mut s = String::from("*HEADING\nangled cords\n*NODE\n");
    let id = |i: usize, j: usize, k: usize| 1 + i + (n + 1) * (j + (n + 1) * k);
    let mut faces: [Vec<usize>; 5] = Default::default(); // X = 0, X = 1, Y = 0, Z = 0, Z = 1
    for k in 0..=n {
        for j in 0..=n {
            for i in 0..=n {
                s += &format!(
                    "{}, {}, {}, {}\n",
                    id(i, j, k),
                    i as f64 * h,
                    j as f64 * h,
                    k as f64 * h
                );
                for (f, on) in [i == 0, i == n, j == 0, k == 0, k == n]
                    .into_iter()
                    .enumerate()
                {
                    if on {
                        faces[f].push(id(i, j, k));
                    }
                }
            }
        }
    }
    for (name, members) in ["XMIN", "XMAX", "YMIN", "ZMIN", "ZMAX"].iter().zip(&faces) {
        s += &format!("*NSET, NSET={name}\n");
        for chunk in members.chunks(12) {
            s += &(chunk
                .iter()
                .map(|m| m.to_string())
                .collect::<Vec<_>>()
                .join(", ")
                + "\n");
        }
    }
    s += "*ELEMENT, TYPE=C3D8, ELSET=BLOCK\n";
    s += &common::brick_elements(n, n, n);
    s += "*MATERIAL, NAME=RUBBER\n*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n*MATERIAL, NAME=CORD\n*ELASTIC\n1000., 0.3\n\
          *SOLID SECTION, ELSET=BLOCK, MATERIAL=RUBBER\n";
    s += cords;
    let (fixed, moved) = match load {
        "tension" => ("XMIN, 1, 1\nYMIN, 2, 2\nZMIN, 3, 3\n", "XMAX, 1, 1, 0.3\n"),
        "shear" => ("ZMIN, 1, 3\n", "ZMAX, 1, 1, 0.3\nZMAX, 2, 3\n"),
        other => panic!("no load {other}"),
    };
    s += &format!(
        "*BOUNDARY\n{fixed}*STEP, NLGEOM=YES, INC=100\n*CONTROLS, PARAMETERS=FIELD\n1e-10, 1e-6, , , , , , 1e-10\n\
         *STATIC, DIRECT\n0.1, 1.\n*BOUNDARY\n{moved}\
         *OUTPUT, FIELD\n*NODE OUTPUT\nU, RF\n*ELEMENT OUTPUT\nRBFOR, RBANG\n\
         *OUTPUT, HISTORY\n*NODE OUTPUT, NSET=XMAX\nRF1\n*END STEP\n"
    );
    s
}

/// Surface elements `element` (SFM3D4, SFM3D4R with a `*SURFACE SECTION`; M3D4, M3D4R with a thin
/// `*MEMBRANE SECTION` of the rubber) on an `m` × `m` grid in the plane Y = 0.5 (inside the
/// host elements for odd n), embedded in BLOCK, with the `*REBAR LAYER` lines `layers`.
fn embedded_grid(m: usize, element: &str, layers: &str) -> String {
    let id = |i: usize, k: usize| 100_000 + i + (m + 1) * k;
    let mut s = String::from("*NODE\n");
    for k in 0..=m {
        for i in 0..=m {
            s += &format!(
                "{}, {}, 0.5, {}\n",
                id(i, k),
                i as f64 / m as f64,
                k as f64 / m as f64
            );
        }
    }
    s += &format!("*ELEMENT, TYPE={element}, ELSET=PLY\n");
    for k in 0..m {
        for i in 0..m {
            s += &format!(
                "{}, {}, {}, {}, {}\n",
                100_000 + i + m * k,
                id(i, k),
                id(i + 1, k),
                id(i + 1, k + 1),
                id(i, k + 1)
            );
        }
    }
    s += if element.starts_with("M3D4") {
        "*MEMBRANE SECTION, ELSET=PLY, MATERIAL=RUBBER\n0.01\n"
    } else {
        "*SURFACE SECTION, ELSET=PLY\n"
    };
    s += &format!("*REBAR LAYER\n{layers}*EMBEDDED ELEMENT, HOST ELSET=BLOCK\nPLY\n");
    s
}

/// The Newton residual sequences of every increment of `JOB.msg`, each divided by the
/// increment's force scale q (so that rates compare across decks).
fn relative_residuals(msg: &str) -> Vec<Vec<f64>> {
    msg.split(" STEP ")
        .skip(1)
        .map(|block| {
            let q: f64 = block
                .split("force scale q = ")
                .nth(1)
                .and_then(|r| r.split_whitespace().next()?.parse().ok())
                .expect("force scale");
            common::residuals(block).iter().map(|r| r / q).collect()
        })
        .collect()
}

/// The rows of the last `JOB.dat` block whose header starts with `header`: (element,
/// point, value).
fn last_dat_block(dat: &str, header: &str) -> Vec<(u32, u32, f64)> {
    let block = dat.rsplit(header).next().expect("a block");
    block
        .lines()
        .skip(1)
        .skip_while(|l| l.trim().is_empty())
        .take_while(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            (
                f[0].parse().unwrap(),
                f[1].parse().unwrap(),
                f[2].parse().unwrap(),
            )
        })
        .collect()
}

/// Requirement: RBANG is computed where it is written (not by the force path): in a
/// `*STATIC` step its `*EL PRINT` rows equal the ODB frame's to the printed digits, and in
/// `*DYNAMIC, EXPLICIT` the frames' RBANG are the kinematic angle tan θ = (λ_y/λ_x) tan θ₀
/// of the ±30° plies at each frame's displacements (a one-element cube pulled slowly
/// deforms homogeneously), not the angle of some other increment.
#[test]
fn rbang_is_computed_at_the_frames_that_write_it() {
    let theta0: f64 = 30.0;
    let plies = format!(
        "*REBAR, ELEMENT=CONTINUUM, MATERIAL=CORD, GEOMETRY=ISOPARAMETRIC, NAME=PLUS\nCUBE, 0.01, 0.1, {theta0}, 0.5, 2, 2\n\
         *REBAR, ELEMENT=CONTINUUM, MATERIAL=CORD, GEOMETRY=ISOPARAMETRIC, NAME=MINUS\nCUBE, 0.01, 0.1, -{theta0}, 0.5, 2, 2\n"
    );
    let matrix = "*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n*DENSITY\n1e-3\n";
    let statics = deck(matrix, &plies, 1e3, 1.2, true).replace(
        "*EL PRINT, ELSET=CUBE\nRBFOR\n",
        "*EL PRINT, ELSET=CUBE\nRBFOR, RBANG\n",
    );
    let (dir, result) = run_text("rbang_static", &statics);
    let summary = result.unwrap_or_else(|f| panic!("{:#?}", f.diagnostics));
    let odb = Odb::open(&summary.odb).unwrap();
    let step = &odb.step_names().unwrap()[0];
    let frames = odb.frames(step).unwrap().len();
    let rbang = odb
        .element_field(step, ElementVariable::RBANG, frames - 1)
        .unwrap();
    let dat = std::fs::read_to_string(dir.path().join("rbang_static.dat")).unwrap();
    let printed = last_dat_block(&dat, " rebar angle (elem, rebar pnt.,rbang)");
    assert_eq!(printed.len(), 8, "{dat}");
    for (element, point, angle) in &printed {
        assert_eq!(*element, 1);
        let framed = rbang.values[*point as usize - 1];
        assert!(
            (angle - framed).abs() < 1e-6 * framed.abs(),
            "{angle} vs {framed}"
        );
    }
    assert!(printed[0].2 < theta0 - 1.0, "the plies closed: {printed:?}");
    let (_dir, odb) = run(
        "rbang_explicit",
        &explicit_deck(&deck(matrix, &plies, 1e3, 1.2, true)),
    );
    let frames = odb.frames(step).unwrap().len();
    assert!(frames > 5, "{frames} frames");
    for frame in 1..frames {
        let u = odb.nodal_field(step, NodalVariable::U, frame).unwrap();
        let (lx, ly) = (1.0 + u[6][0], 1.0 + u[6][1]); // node 7 at (1, 1, 1)
        let kinematic = ((ly / lx) * theta0.to_radians().tan()).atan().to_degrees();
        let rbang = odb
            .element_field(step, ElementVariable::RBANG, frame)
            .unwrap();
        for (k, a) in rbang.values.iter().enumerate() {
            let sign = if k < 4 { 1.0 } else { -1.0 };
            assert!(
                (a - sign * kinematic).abs() < 1e-8,
                "frame {frame}: {a} vs {kinematic}"
            );
        }
    }
}

/// `*REBAR` lines on BLOCK at the given angles: layers in the mid-plane ξ₂ = 0 of every
/// element (isoparametric direction 3, edge 1: the XZ plane), cords from X towards Z.
fn continuum_plies(angles: &[f64]) -> String {
    let mut s = String::from(
        "*REBAR, ELEMENT=CONTINUUM, MATERIAL=CORD, GEOMETRY=ISOPARAMETRIC, NAME=PLY\n",
    );
    for a in angles {
        s += &format!("BLOCK, 0.01, 0.1, {a}, 0.5, 1, 3\n");
    }
    s
}

/// Requirement (issue 7; Newton with angled plies of plain `*ELASTIC` cords): a 3³
/// neo-Hooke C3D8 block with a 20° ply, a ±20° pair, and an embedded 20° layer (SFM3D4,
/// SFM3D4R, and an M3D4 membrane with its rubber), stretched to 1.3 and sheared by 0.3 with
/// NLGEOM in ten increments: in the asymptotic range (1e-10 < r_k/q < 1e-3) every
/// correction satisfies r_{k+1}/q ≤ C (r_k/q)² with C < 20 (measured ≤ 7.7; a tangent off
/// by a relative δ, or an elimination that lags, converges linearly, C ≈ δ q/r_k: δ = 1e-3
/// gives C ≈ 1e3 at r_k/q = 1e-6, which every deck reaches). The first corrections of an
/// increment are slower (order 0.6-1.6: the stiff ply must rotate, docs/rebar.md "Newton
/// with angled cords") and are not judged. Also:
/// SFM3D4R carries the same cords as SFM3D4 (one code path: the same reaction to the bit),
/// and a layer on M3D4R is refused as not supported yet. Residuals printed from JOB.msg.
#[test]
fn newton_stays_quadratic_with_angled_linear_cords() {
    let layer = |element: &str, angles: &[f64]| {
        let lines: String = angles
            .iter()
            .enumerate()
            .map(|(k, a)| format!("L{k}, 0.01, 0.1, 0., CORD, {a}\n"))
            .collect();
        embedded_grid(3, element, &lines)
    };
    let cases = [
        ("20° ply, tension", continuum_plies(&[20.0]), "tension"),
        ("20° ply, shear", continuum_plies(&[20.0]), "shear"),
        (
            "±20° pair, tension",
            continuum_plies(&[20.0, -20.0]),
            "tension",
        ),
        (
            "embedded SFM3D4 20°, tension",
            layer("SFM3D4", &[20.0]),
            "tension",
        ),
        (
            "embedded SFM3D4 20°, shear",
            layer("SFM3D4", &[20.0]),
            "shear",
        ),
        (
            "embedded SFM3D4R 20°, tension",
            layer("SFM3D4R", &[20.0]),
            "tension",
        ),
        (
            "embedded M3D4 20°, tension",
            layer("M3D4", &[20.0]),
            "tension",
        ),
    ];
    let mut reactions = Vec::new();
    for (k, (name, cords, load)) in cases.iter().enumerate() {
        let job = format!("angled_{k}");
        let (dir, result) = run_text(&job, &angled_block(3, cords, load));
        let summary = common::ok(result);
        let msg = std::fs::read_to_string(dir.path().join(format!("{job}.msg"))).unwrap();
        let (mut worst, mut checked) = (0.0_f64, 0);
        for residuals in relative_residuals(&msg) {
            for w in residuals.windows(2) {
                // The asymptotic range, past the first increment's round-off r₀ (its
                // prescribed increment goes through the first solve), with r_{k+1} above
                // the round-off floor (≈ 3e-13 q here).
                if w[0] < 1e-3 && w[0] > 1e-10 && w[1] > 1e-11 {
                    worst = worst.max(w[1] / (w[0] * w[0]));
                    checked += 1;
                }
            }
            let shown: Vec<String> = residuals.iter().map(|r| format!("{r:.2e}")).collect();
            println!("{name}: r/q = {}", shown.join(" "));
        }
        println!("{name}: largest C = {worst:.3} over {checked} corrections");
        assert!(checked >= 4, "{name}: too few corrections to judge: {msg}");
        assert!(worst < 20.0, "{name}: not quadratic, C = {worst}: {msg}");
        let odb = Odb::open(&summary.odb).unwrap();
        reactions.push(last(&odb, "RF1@XMAX"));
    }
    // SFM3D4R runs the SFM3D4 cords; the cords carry load (not the rubber alone).
    assert_eq!(reactions[3], reactions[5]);
    let (_d, bare) = run_text("angled_bare", &angled_block(3, "", "tension"));
    let bare = last(&Odb::open(&common::ok(bare).odb).unwrap(), "RF1@XMAX");
    assert!(reactions[3] > 1.5 * bare, "{} vs {bare}", reactions[3]);
    let (_d, refused) = run_text(
        "angled_m3d4r",
        &angled_block(3, &layer("M3D4R", &[20.0]), "tension"),
    );
    let messages = common::failed(refused);
    assert!(
        messages
            .iter()
            .any(|m| m.contains("not supported yet: *REBAR LAYER on M3D4R")),
        "{messages:?}"
    );
}

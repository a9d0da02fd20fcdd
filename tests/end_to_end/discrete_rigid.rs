//! Discrete rigid bodies (issue 7, part 1: `*RIGID BODY, REF NODE=, ELSET=` of R3D3/R3D4
//! elements) and their SPOS/SNEG faces as contact masters: the same decks as the analytical
//! plane of `contact.rs` with the plane meshed as R3D4 facets, compared number for number.

use crate::common;
use common::{ok, run_text};
use tread::output::{ElementVariable, NodalVariable, Odb};

/// A plate of R3D4 elements on the grid xs × ys at z = 0 (nodes from 2001, elements from
/// 3001, counter-clockwise seen from +z so SPOS faces +z), set PLATE, surface PLATES on
/// `face`, tied to the reference node 1000 by `*RIGID BODY, ELSET=PLATE`.
fn plate(xs: &[f64], ys: &[f64], face: &str) -> String {
    let nx = xs.len();
    let id = |i: usize, j: usize| 2001 + i + nx * j;
    let mut s = String::from("*NODE, NSET=PLATEN\n");
    for (j, y) in ys.iter().enumerate() {
        for (i, x) in xs.iter().enumerate() {
            s += &format!("{}, {x}, {y}, 0.\n", id(i, j));
        }
    }
    s += "*ELEMENT, TYPE=R3D4, ELSET=PLATE\n";
    let mut e = 3001;
    for j in 0..ys.len() - 1 {
        for i in 0..nx - 1 {
            s += &format!(
                "{e}, {}, {}, {}, {}\n",
                id(i, j),
                id(i + 1, j),
                id(i + 1, j + 1),
                id(i, j + 1)
            );
            e += 1;
        }
    }
    s + &format!(
        "*SURFACE, NAME=PLATES, TYPE=ELEMENT\nPLATE, {face}\n*RIGID BODY, REF NODE=1000, ELSET=PLATE\n"
    )
}

/// The analytical plane z = 0 of `contact.rs` (normal +z) on reference node 1000.
const ROAD: &str = "*SURFACE, NAME=ROAD, TYPE=CYLINDER\n0., 0., 0., 1., 0., 0.\n0., -1., 0.\n\
     START, -10., 0.\nLINE, 10., 0.\n*RIGID BODY, ANALYTICAL SURFACE=ROAD, REF NODE=1000\n";

/// Plate lines at ±10 and through every node of the block's bottom (0, 0.5, 1): every slave
/// node sits on a facet edge or vertex, where the projection must see a flat plane.
const PLATE_LINES: [f64; 7] = [-10.0, -2.0, 0.0, 0.5, 1.0, 3.0, 10.0];

/// The friction block of `contact.rs` (2 × 2 × 1 C3D8, E = 100, pressed by 0.01, then the
/// master slid by `slide` along x under μ = 0.3) against `master` (ROAD or PLATES).
fn friction_deck(rigid: &str, master: &str, slide: f64) -> String {
    let xs = [0.0, 0.5, 1.0];
    format!(
        "*HEADING\nfriction block\n{}\
         *NODE, NSET=REF\n1000, 0., 0., -1.\n*NSET, NSET=CENTRE\n5\n\
         *MATERIAL, NAME=BLOCK\n*ELASTIC\n100., 0.3\n\
         *SOLID SECTION, ELSET=EALL, MATERIAL=BLOCK\n{rigid}\
         *SURFACE INTERACTION, NAME=ROUGH\n*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR\n1.e5\n\
         *FRICTION\n0.3, 1.e4\n\
         *CONTACT PAIR, INTERACTION=ROUGH, TYPE=NODE TO SURFACE\nBOTTOMS, {master}\n\
         *BOUNDARY\nZMAX, 1, 2\nREF, 1, 6\n\
         *STEP\n*STATIC\n0.5, 1.\n*BOUNDARY\nZMAX, 3, 3, -0.01\n*OUTPUT, FIELD\n*CONTACT OUTPUT\nCSTRESS\n\
         *OUTPUT, HISTORY\n*NODE OUTPUT, NSET=REF\nRF1, RF3\n*ENERGY OUTPUT\n*CONTACT OUTPUT\nCFORCE\n*END STEP\n\
         *STEP\n*STATIC\n0.1, 1.\n*BOUNDARY\nREF, 1, 1, {slide}\n*END STEP\n",
        super::contact::block(&xs, &xs, &[0.0, 1.0])
    )
}

/// (RF1, RF3 of the reference node, CFORCE1, CFORCE3, ALLFD) at the end of each step (total
/// times 1 and 2), and the CSTRESS field values of the first step's last frame.
///
/// The rows are found by time, not by position: the two runs need not take the same
/// increments (session 16: a cut-back sequence decided by round-off gave the plane 21
/// increments in the slide and the plate 18, and the sample in the middle of the history
/// was then t = 1.0785 in one run and t = 1.1203 in the other).
fn friction_results(odb: &Odb, pair: &str) -> (Vec<[f64; 5]>, Vec<f64>) {
    let series = |name: &str| odb.history(name).unwrap();
    let time = series("RF1@REF").total_time;
    let names = [
        "RF1@REF".to_string(),
        "RF3@REF".to_string(),
        format!("CFORCE1@{pair}"),
        format!("CFORCE3@{pair}"),
        "ALLFD@ASSEMBLY".to_string(),
    ];
    let last_at = |t: f64| {
        time.iter()
            .position(|&s| (s - t).abs() <= 1e-12 * t)
            .unwrap_or_else(|| panic!("no history sample at t = {t}: {time:?}"))
    };
    let ends = [last_at(1.0), last_at(2.0)];
    let rows = ends
        .iter()
        .map(|&k| {
            names
                .clone()
                .map(|n| series(&n).value.get(k).copied().unwrap_or(f64::NAN))
        })
        .collect();
    let step = &odb.step_names().unwrap()[0];
    let frames = odb.frames(step).unwrap().len();
    let cstress = odb
        .nodal_field(step, NodalVariable::CSTRESS, frames - 1)
        .map(|f| f.into_iter().flatten().collect())
        .unwrap_or_default();
    (rows, cstress)
}

/// Requirement (a discrete rigid plate is the analytical plane, implicit): the friction
/// block pressed onto an R3D4 plate of 36 facets (every slave node on a facet edge or
/// vertex) and slid by 0.2 gives the reaction forces RF1, RF3 of the reference node, CFORCE
/// and the contact stresses CSTRESS of the analytical plane z = 0 to 1e-9 relative at the
/// end of each step, and ALLFD at the end of the press to 1e-9.
///
/// ALLFD at the end of the slide is compared to 1e-4 only: it is the trapezoid sum
/// Σ ½ (τ₀ + τ₁)·Δs over the increments, so it depends on the increment sequence, and the
/// slide's sequence is not the same in the two runs. Its first increments cut back when the
/// residual grows in two consecutive iterations, and which attempt that happens to is
/// decided at round-off: nodes that slipped during the press start the slide with a trial
/// traction exactly on the Coulomb cone, so the first tangent is stick or slip by the last
/// bit. Any change of round-off (more nodes in the model, an isolated node with a
/// *BOUNDARY is enough; the element stiffness as one matrix product on main) moves it: the
/// plane took 21 increments and the plate 18 after main's stiffness change. The end states
/// agree to 1e-11 whatever the path (steady sliding); the dissipation differed by 8e-6.
#[test]
fn plate_of_facets_equals_the_analytical_plane_static() {
    let (_dir, result) = run_text("plane_friction", &friction_deck(ROAD, "ROAD", 0.2));
    let odb = Odb::open(&ok(result).odb).unwrap();
    let (plane, plane_stress) = friction_results(&odb, "BOTTOMS-ROAD");
    let deck = friction_deck(&plate(&PLATE_LINES, &PLATE_LINES, "SPOS"), "PLATES", 0.2);
    let (_dir, result) = run_text("plate_friction", &deck);
    let odb = Odb::open(&ok(result).odb).unwrap();
    let (facets, facet_stress) = friction_results(&odb, "BOTTOMS-PLATES");
    eprintln!("plane {plane:?}\nfacets {facets:?}");
    for (step, (a, b)) in plane.iter().zip(&facets).enumerate() {
        let scale = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            let path_dependent = step == 1 && k == 4;
            let tolerance = if path_dependent {
                1e-4 * x.abs()
            } else {
                1e-9 * scale
            };
            assert!(
                (x - y).abs() <= tolerance,
                "step {}: {x} against {y}",
                step + 1
            );
        }
    }
    // The press and the friction are real: N ≈ 1, μ N at the slide.
    assert!(plane[0][3] < -0.5 && (plane[1][2].abs() - 0.3 * plane[1][3].abs()).abs() < 5e-3);
    // The plate's nodes come after the block's and the reference node's.
    assert!(plane_stress.len() < facet_stress.len());
    let scale = plane_stress.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(scale > 0.1);
    for (x, y) in plane_stress.iter().zip(&facet_stress) {
        assert!((x - y).abs() <= 1e-9 * scale, "CSTRESS {x} against {y}");
    }
}

/// The drop deck of `contact.rs` (4 × 4 × 4 neo-Hookean cube, 1000 mm/s onto the plane
/// 0.5 mm below it, `*DYNAMIC, EXPLICIT` over 1.2 ms) against `master`.
fn drop_deck(rigid: &str, master: &str) -> String {
    let xs: Vec<f64> = (0..=4).map(|i| 2.5 * i as f64).collect();
    let zs: Vec<f64> = (0..=4).map(|i| 0.5 + 2.5 * i as f64).collect();
    format!(
        "*HEADING\ndrop test\n{}\
         *NODE, NSET=REF\n1000, 0., 0., -1.\n\
         *MATERIAL, NAME=RUBBER\n*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n*DENSITY\n1.1e-9\n\
         *SOLID SECTION, ELSET=EALL, MATERIAL=RUBBER\n{rigid}\
         *SURFACE INTERACTION, NAME=SMOOTH\n*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=HARD\n\
         *CONTACT PAIR, INTERACTION=SMOOTH\nBOTTOMS, {master}\n\
         *BOUNDARY\nREF, 1, 6\n\
         *INITIAL CONDITIONS, TYPE=VELOCITY\nALL, 3, -1000.\n\
         *STEP, NLGEOM=YES, INC=100000\n*DYNAMIC, EXPLICIT\n, 1.2e-3\n\
         *OUTPUT, HISTORY, FREQUENCY=1\n*ENERGY OUTPUT\nALLKE, ALLSE, ETOTAL\n\
         *NODE OUTPUT, NSET=REF\nRF3\n*END STEP\n",
        super::contact::block(&xs, &xs, &zs)
    )
}

/// Requirement (a discrete rigid plate is the analytical plane, explicit): the drop test on
/// an R3D4 plate whose facet edges run under every bottom node gives the histories of ALLKE,
/// ALLSE and the reaction RF3 of the plane (the impact and rebound) to 1e-9 of their peaks.
#[test]
fn plate_of_facets_equals_the_analytical_plane_explicit() {
    let road = ROAD
        .replace("-10.", "-100.")
        .replace("LINE, 10.", "LINE, 100.");
    let lines = [-100.0, -20.0, 0.0, 2.5, 5.0, 7.5, 10.0, 20.0, 100.0];
    let mut histories = Vec::new();
    for (name, rigid, master) in [
        ("drop_plane", road, "ROAD"),
        ("drop_plate", plate(&lines, &lines, "SPOS"), "PLATES"),
    ] {
        let (_dir, result) = run_text(name, &drop_deck(&rigid, master));
        let odb = Odb::open(&ok(result).odb).unwrap();
        let e = odb.energies().unwrap().energies;
        histories.push([
            e.iter().map(|r| r.allke).collect::<Vec<f64>>(),
            e.iter().map(|r| r.allse).collect(),
            odb.history("RF3@REF").unwrap().value,
        ]);
    }
    for (a, b) in histories[0].iter().zip(&histories[1]) {
        assert_eq!(a.len(), b.len());
        let peak = a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(peak > 0.0);
        let worst = a
            .iter()
            .zip(b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        eprintln!("explicit: peak {peak:.4e}, largest difference {worst:.2e}");
        assert!(worst <= 1e-9 * peak, "{worst} of {peak}");
    }
}

/// Rotation matrix of the angle `angle` about the unit `axis` (Rodrigues).
fn axis_rotation(axis: [f64; 3], angle: f64) -> [[f64; 3]; 3] {
    let (s, c) = angle.sin_cos();
    let [x, y, z] = axis;
    [
        [
            c + x * x * (1.0 - c),
            x * y * (1.0 - c) - z * s,
            x * z * (1.0 - c) + y * s,
        ],
        [
            y * x * (1.0 - c) + z * s,
            c + y * y * (1.0 - c),
            y * z * (1.0 - c) - x * s,
        ],
        [
            z * x * (1.0 - c) - y * s,
            z * y * (1.0 - c) + x * s,
            c + z * z * (1.0 - c),
        ],
    ]
}

/// Requirement (a discrete rigid body turns rigidly): the block resting on the plate (gap
/// 0), its top tied to a hub at the plate's reference point, and both reference nodes turned
/// by 90° about (1, 2, 3)/√14 in ten static NLGEOM increments: every node of the plate and of
/// the block sits at X_c + R (X − X_c) within 1e-9 and the block carries no stress (below
/// 1e-8 of E) and no contact force: the facets turned with the block. (Had the facets
/// stayed, the bottom nodes would have been pushed through them.)
///
/// The model carries no force (q̃ is round-off, 1e-15), and the contact's round-off, a gap
/// of ε |x| times K A, leaves a residual of 1.4e-12 that no correction removes: it converges
/// on the residual's round-off floor (`solve::newton::round_off_floor`; before session 16 it
/// did not converge at all).
#[test]
fn discrete_rigid_plate_turns_rigidly_with_its_reference_node() {
    let xs = [0.0, 0.5, 1.0];
    let angle = 90f64.to_radians();
    let norm = 14f64.sqrt();
    let axis = [1.0 / norm, 2.0 / norm, 3.0 / norm];
    let theta = axis.map(|a| a * angle);
    let centre = [0.5, 0.5, -1.0];
    let deck = format!(
        "*HEADING\nturned plate\n{}{}\
         *NODE, NSET=REF\n1000, 0.5, 0.5, -1.\n*NODE, NSET=HUB\n1001, 0.5, 0.5, -1.\n\
         *RIGID BODY, REF NODE=1001, TIE NSET=ZMAX\n\
         *MATERIAL, NAME=BLOCK\n*ELASTIC\n100., 0.3\n\
         *SOLID SECTION, ELSET=EALL, MATERIAL=BLOCK\n\
         *SURFACE INTERACTION, NAME=STIFF\n*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR\n1.e5\n\
         *CONTACT PAIR, INTERACTION=STIFF\nBOTTOMS, PLATES\n\
         *STEP, NLGEOM\n*STATIC\n0.1, 1.\n\
         *BOUNDARY\nREF, 1, 3\nHUB, 1, 3\nREF, 4, 4, {t0}\nREF, 5, 5, {t1}\nREF, 6, 6, {t2}\n\
         HUB, 4, 4, {t0}\nHUB, 5, 5, {t1}\nHUB, 6, 6, {t2}\n\
         *OUTPUT, FIELD\n*NODE OUTPUT\nU\n*ELEMENT OUTPUT\nS\n\
         *OUTPUT, HISTORY\n*NODE OUTPUT, NSET=REF\nRF1, RF2, RF3\n*END STEP\n",
        super::contact::block(&xs, &xs, &[0.0, 1.0]),
        plate(&[-1.0, 0.5, 2.0], &[-1.0, 0.25, 0.75, 2.0], "SPOS"),
        t0 = theta[0],
        t1 = theta[1],
        t2 = theta[2],
    );
    let (_dir, result) = run_text("turned_plate", &deck);
    let odb = Odb::open(&ok(result).odb).unwrap();
    let step = &odb.step_names().unwrap()[0];
    let frames = odb.frames(step).unwrap().len();
    let u = odb.nodal_field(step, NodalVariable::U, frames - 1).unwrap();
    let model = odb.model().unwrap();
    let r = axis_rotation(axis, angle);
    let mut position_error = 0.0f64;
    for (x0, un) in model.coordinates.iter().zip(&u) {
        let d = [x0[0] - centre[0], x0[1] - centre[1], x0[2] - centre[2]];
        for i in 0..3 {
            let expected = centre[i] + r[i][0] * d[0] + r[i][1] * d[1] + r[i][2] * d[2];
            position_error = position_error.max((x0[i] + un[i] - expected).abs());
        }
    }
    let mut stress = 0.0f64;
    for frame in 0..frames {
        let field = odb.element_field(step, ElementVariable::S, frame).unwrap();
        stress = field
            .values
            .iter()
            .filter(|v| v.is_finite())
            .fold(stress, |m, v| m.max(v.abs()));
    }
    let force = ["RF1@REF", "RF2@REF", "RF3@REF"]
        .iter()
        .flat_map(|n| odb.history(n).unwrap().value)
        .fold(0.0f64, |m, v| m.max(v.abs()));
    eprintln!("turned plate: positions {position_error:.2e}, S {stress:.2e}, RF {force:.2e}");
    assert!(position_error < 1e-9, "positions off by {position_error}");
    assert!(stress < 1e-6, "spurious stress {stress}");
    assert!(force < 1e-6, "spurious contact force {force}");
}

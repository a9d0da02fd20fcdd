//! `*COUPLING` with `*KINEMATIC` (issues 2 and 3): the coupling nodes follow the reference
//! node's rigid motion with finite rotations in `*STATIC`, `*DYNAMIC` and `*DYNAMIC
//! EXPLICIT`; the reaction at the reference node carries the face's load. Decks are written
//! here, run through the library and read back from the ODB.

use crate::common::{ok, run_text};
use crate::rigid_body::block;
use tread::output::{NodalVariable, Odb};

/// Neo-Hooke, μ = 1 (C10 = 0.5), K = 2.1667 (ν = 0.3), density 1.
const RUBBER: &str = "*MATERIAL, NAME=RUBBER\n*HYPERELASTIC, NEO HOOKE\n0.5, 0.923076923\n*DENSITY\n1.\n*SOLID SECTION, ELSET=EALL, MATERIAL=RUBBER\n";

/// The elements of the top layer of [`block`]`(n, m, ..)` as ELSET TOPEL.
fn top_layer(n: usize, m: usize) -> String {
    format!(
        "*ELSET, ELSET=TOPEL, GENERATE\n{}, {}, 1\n",
        n * n * (m - 1) + 1,
        n * n * m
    )
}

/// Requirement (kinematic coupling, finite rotation, every procedure): the top face of a
/// rubber block (an element-based surface, S2 faces), coupled in all six dofs to a reference
/// node off the block that is turned by UR3 = 90° and pulled by U3 = 0.2 while the bottom is
/// fixed, lands on x_ref + R (X − X_ref) at the end of the step within 1e-10 in `*STATIC`
/// (NLGEOM), `*DYNAMIC` and `*DYNAMIC EXPLICIT`.
#[test]
fn coupled_face_follows_a_quarter_turn_in_every_procedure() {
    let half_pi = std::f64::consts::FRAC_PI_2;
    let n = 2;
    let (xr, yr, zr) = (0.3, 0.6, 1.5);
    for (name, procedure) in [
        ("static", "*STATIC\n0.1, 1."),
        ("dynamic", "*DYNAMIC, ALPHA=0., DIRECT\n0.05, 1."),
        ("explicit", "*DYNAMIC EXPLICIT\n, 1."),
    ] {
        let deck = coupled_block(
            "C3D8H",
            RUBBER,
            [xr, yr, zr],
            "*KINEMATIC\n",
            &format!(
                "*STEP, NLGEOM\n{procedure}\n\
                 *BOUNDARY\nHUB, 1, 2\nHUB, 3, 3, 0.2\nHUB, 4, 5\nHUB, 6, 6, {half_pi}\n\
                 *OUTPUT, FIELD\n*NODE OUTPUT\nU\n*END STEP\n"
            ),
        );
        let (_dir, result) = run_text(name, &deck);
        let summary = ok(result);
        let odb = Odb::open(&summary.odb).unwrap();
        let step = &odb.step_names().unwrap()[0];
        let last = odb.frames(step).unwrap().len() - 1;
        let u = odb.nodal_field(step, NodalVariable::U, last).unwrap();
        let model = odb.model().unwrap();
        let (c, s) = (half_pi.cos(), half_pi.sin());
        let mut worst = 0.0f64;
        let mut checked = 0;
        for (x0, un) in model.coordinates.iter().zip(&u) {
            if (x0[2] - 1.0).abs() > 1e-12 {
                continue;
            }
            let (dx, dy) = (x0[0] - xr, x0[1] - yr);
            let expected = [xr + c * dx - s * dy, yr + s * dx + c * dy, x0[2] + 0.2];
            for i in 0..3 {
                worst = worst.max((x0[i] + un[i] - expected[i]).abs());
            }
            checked += 1;
        }
        eprintln!("{name}: {checked} coupled nodes, position error {worst:.2e}");
        assert_eq!(checked, (n + 1) * (n + 1));
        assert!(worst < 1e-10, "{name}: positions off by {worst}");
    }
}

/// Requirement (reaction through the coupling, closed form): a linear elastic unit block
/// (E = 100, ν = 0, so the coupled face's lateral constraint adds nothing) on rollers at the
/// bottom, its top face a node-based surface coupled by `*KINEMATIC` `1, 3` to a reference
/// node pulled by δ = 0.01: uniaxial stress, RF3 at the reference node = E A δ / L = 1 within
/// 1e-9, equal to the same deck with `*RIGID BODY, TIE NSET=`. With `INFLUENCE RADIUS=0.6`
/// about the face's centre only the centre and edge-midside nodes are coupled (they move by δ
/// exactly); the four corners (0.707 away) are not.
#[test]
fn pulled_coupling_carries_the_closed_form_reaction() {
    let (n, m) = (2, 2);
    let mesh = format!(
        "{}*MATERIAL, NAME=STEEL\n*ELASTIC\n100., 0.\n*SOLID SECTION, ELSET=EALL, MATERIAL=STEEL\n\
         *NODE, NSET=HUB\n10000, 0.5, 0.5, 1.\n*SURFACE, NAME=TOPNODES, TYPE=NODE\nTOP\n",
        block(n, m, 1.0, 1.0, "C3D8")
    );
    let step = "*BOUNDARY\nBOTTOM, 3, 3\n1, 1, 2\n3, 2, 2\n\
         *STEP\n*STATIC\n1., 1.\n*BOUNDARY\nHUB, 1, 2\nHUB, 3, 3, 0.01\nHUB, 4, 6\n\
         *OUTPUT, FIELD\n*NODE OUTPUT\nU\n*OUTPUT, HISTORY\n*NODE OUTPUT, NSET=HUB\nRF3\n*END STEP\n";
    let rf3 = |name: &str, tie: &str| -> (f64, Vec<[f64; 3]>, Vec<[f64; 3]>) {
        let (_dir, result) = run_text(name, &format!("{mesh}{tie}{step}"));
        let summary = ok(result);
        let odb = Odb::open(&summary.odb).unwrap();
        let s = &odb.step_names().unwrap()[0];
        let last = odb.frames(s).unwrap().len() - 1;
        let u = odb.nodal_field(s, NodalVariable::U, last).unwrap();
        let rf = *odb.history("RF3@HUB").unwrap().value.last().unwrap();
        (rf, u, odb.model().unwrap().coordinates)
    };
    let (coupled, _, _) = rf3(
        "coupled",
        "*COUPLING, CONSTRAINT NAME=PULL, REF NODE=HUB, SURFACE=TOPNODES\n*KINEMATIC\n1, 3\n",
    );
    let (rigid, _, _) = rf3("rigid", "*RIGID BODY, REF NODE=HUB, TIE NSET=TOP\n");
    eprintln!("RF3: coupling {coupled:.12}, rigid body {rigid:.12}, closed form 1");
    assert!((coupled - 1.0).abs() < 1e-9, "RF3 = {coupled}");
    assert!((coupled - rigid).abs() < 1e-12);

    let (partial, u, x) = rf3(
        "radius",
        "*COUPLING, CONSTRAINT NAME=PULL, REF NODE=HUB, SURFACE=TOPNODES, INFLUENCE RADIUS=0.6\n*KINEMATIC\n",
    );
    let mut corners = 0;
    for (x0, un) in x.iter().zip(&u) {
        if (x0[2] - 1.0).abs() > 1e-12 {
            continue;
        }
        let r = ((x0[0] - 0.5).powi(2) + (x0[1] - 0.5).powi(2)).sqrt();
        if r <= 0.6 {
            assert!(
                (un[2] - 0.01).abs() < 1e-14,
                "coupled node at {x0:?}: {un:?}"
            );
        } else {
            corners += 1;
            assert!(
                (un[2] - 0.01).abs() > 1e-6,
                "corner at {x0:?} follows: {un:?}"
            );
        }
    }
    eprintln!("influence radius 0.6: RF3 {partial:.6} with {corners} corners free");
    assert_eq!(corners, 4);
    assert!(partial > 0.0 && partial < coupled);
}

/// Requirement (`*CLOAD, FOLLOWER` turns with its node): a rubber block fixed at the bottom
/// with its top face coupled to a hub whose rotation is prescribed (UR3 = 90°, the hub's
/// translations free) and a follower force f = 0.05 along 1 on the hub ends in the state of
/// the same turn with a fixed force 0.05 along 2 (R(90°) e₁ = e₂; hyperelastic, so the end
/// state does not depend on the path): every node within 1e-6 (the two runs converge to
/// Newton's tolerance separately, measured 6e-8), and the bottom's reaction RF2 = −0.05,
/// RF1 = 0 within 1e-6.
#[test]
fn follower_force_turns_with_the_hub() {
    let half_pi = std::f64::consts::FRAC_PI_2;
    let run = |name: &str, load: &str| {
        let deck = coupled_block(
            "C3D8H",
            RUBBER,
            [0.5, 0.5, 1.2],
            "*KINEMATIC\n",
            &format!(
                "*BOUNDARY\nBOTTOM, 1, 3\n\
                 *STEP, NLGEOM, INC=100\n*STATIC\n0.1, 1., 1e-4, 0.1\n\
                 *BOUNDARY\nHUB, 4, 5\nHUB, 6, 6, {half_pi}\n{load}\
                 *OUTPUT, FIELD\n*NODE OUTPUT\nU\n\
                 *OUTPUT, HISTORY\n*NODE OUTPUT, NSET=BOTTOM\nRF1, RF2\n*END STEP\n"
            ),
        );
        let (_dir, result) = run_text(name, &deck);
        let summary = ok(result);
        let odb = Odb::open(&summary.odb).unwrap();
        let step = &odb.step_names().unwrap()[0];
        let last = odb.frames(step).unwrap().len() - 1;
        let u = odb.nodal_field(step, NodalVariable::U, last).unwrap();
        let rf1 = *odb.history("RF1@BOTTOM").unwrap().value.last().unwrap();
        let rf2 = *odb.history("RF2@BOTTOM").unwrap().value.last().unwrap();
        (u, rf1, rf2)
    };
    let (u_follower, rf1, rf2) = run("follower", "*CLOAD, FOLLOWER\nHUB, 1, 0.05\n");
    let (u_fixed, _, _) = run("fixed", "*CLOAD\nHUB, 2, 0.05\n");
    let worst = u_follower
        .iter()
        .zip(&u_fixed)
        .flat_map(|(a, b)| (0..3).map(move |i| (a[i] - b[i]).abs()))
        .fold(0.0f64, f64::max);
    let sway = u_fixed.iter().fold(0.0f64, |s, x| s.max(x[1].abs()));
    eprintln!(
        "follower vs fixed end load: worst |ΔU| {worst:.2e} (largest U2 {sway:.3e}); RF1 {rf1:.3e}, RF2 {rf2:.10}"
    );
    assert!(worst < 1e-6, "follower end state differs by {worst}");
    assert!(
        (rf2 + 0.05).abs() < 1e-6 && rf1.abs() < 1e-6,
        "RF = ({rf1}, {rf2})"
    );
}

/// A unit block of 2 × 2 × 2 `element`s with `material` (its section on EALL), the top
/// faces the element surface TOPFACE coupled by `kind` (`*KINEMATIC` or `*DISTRIBUTING`
/// with their data lines) to a reference node 10000 (NSET HUB) at `hub`, then `rest`.
fn coupled_block(element: &str, material: &str, hub: [f64; 3], kind: &str, rest: &str) -> String {
    format!(
        "{}{}{material}*SURFACE, NAME=TOPFACE, TYPE=ELEMENT\nTOPEL, S2\n\
         *NODE, NSET=HUB\n10000, {}, {}, {}\n\
         *COUPLING, CONSTRAINT NAME=HUBC, REF NODE=10000, SURFACE=TOPFACE\n{kind}{rest}",
        block(2, 2, 1.0, 1.0, element),
        top_layer(2, 2),
        hub[0],
        hub[1],
        hub[2]
    )
}

/// [`coupled_block`] of linear elastic C3D8 (E = 100, ν given, density 1) on rollers at the
/// bottom (node 1 held in 1-2, node 3 in 2), then `step`.
fn hub_block(nu: f64, hub: [f64; 3], kind: &str, step: &str) -> String {
    coupled_block(
        "C3D8",
        &format!(
            "*MATERIAL, NAME=EL\n*ELASTIC\n100., {nu}\n*DENSITY\n1.\n\
             *SOLID SECTION, ELSET=EALL, MATERIAL=EL\n"
        ),
        hub,
        kind,
        &format!("*BOUNDARY\nBOTTOM, 3, 3\n1, 1, 2\n3, 2, 2\n{step}"),
    )
}

/// Per node: a vector of a field.
type Field = Vec<[f64; 3]>;

/// The reference coordinates, end-of-step displacements and reaction forces of the first
/// step.
fn end_state(name: &str, deck: &str) -> (Field, Field, Field) {
    let (_dir, result) = run_text(name, deck);
    let summary = ok(result);
    let odb = Odb::open(&summary.odb).unwrap();
    let s = &odb.step_names().unwrap()[0];
    let last = odb.frames(s).unwrap().len() - 1;
    let u = odb.nodal_field(s, NodalVariable::U, last).unwrap();
    let rf = odb.nodal_field(s, NodalVariable::RF, last).unwrap();
    (odb.model().unwrap().coordinates, u, rf)
}

const DISTRIBUTING: &str = "*DISTRIBUTING\n";

/// Requirement (distributing coupling, closed form, every procedure): a force F3 = 1 on a
/// reference node above the centre of the top face (E = 100, ν = 0) is spread over the face
/// by the nodes' tributary areas, the consistent load of a uniform traction: uniaxial stress
/// 1, every top node and the reference node move by U3 = F L / (E A) = 0.01 within 1e-12 in
/// `*STATIC`. In `*DYNAMIC` and `*DYNAMIC EXPLICIT` (the same force, ramped) the reference
/// node's U3 equals the area-weighted mean of the top nodes' U3 (1/16 corners, 1/8 edges,
/// 1/4 centre) within 1e-12 at the end of the step.
#[test]
fn distributing_coupling_spreads_a_force_as_a_uniform_traction() {
    let output = "*OUTPUT, FIELD\n*NODE OUTPUT\nU, RF\n*END STEP\n";
    for (name, procedure) in [
        ("static", "*STATIC\n1., 1."),
        ("dynamic", "*DYNAMIC, ALPHA=0., DIRECT\n0.05, 0.5"),
        ("explicit", "*DYNAMIC EXPLICIT\n, 0.2"),
    ] {
        let step = format!("*STEP\n{procedure}\n*CLOAD\n10000, 3, 1.\n{output}");
        let deck = hub_block(0.0, [0.5, 0.5, 1.5], DISTRIBUTING, &step);
        let (x, u, _) = end_state(name, &deck);
        let hub = x.iter().position(|p| p[2] == 1.5).expect("hub");
        let mut mean = 0.0;
        let mut worst = 0.0f64;
        for (p, un) in x.iter().zip(&u) {
            if (p[2] - 1.0).abs() > 1e-12 {
                continue;
            }
            let edges = [p[0], p[1]]
                .iter()
                .filter(|c| (*c - 0.5).abs() > 0.25)
                .count();
            mean += [0.25, 0.125, 0.0625][edges] * un[2];
            worst = worst.max((un[2] - 0.01).abs());
        }
        let off = (u[hub][2] - mean).abs();
        eprintln!(
            "{name}: hub U3 {:.12}, weighted mean of the face {mean:.12}, top nodes off 0.01 by {worst:.2e}",
            u[hub][2]
        );
        assert!(off < 1e-12, "{name}: hub off the weighted mean by {off}");
        if name == "static" {
            assert!(worst < 1e-12, "top face off the closed form by {worst}");
            assert!((u[hub][2] - 0.01).abs() < 1e-12);
        } else {
            assert!(u[hub][2] > 1e-3, "{name}: the hub did not move");
        }
    }
}

/// Requirement (distributing coupling with moments, CalculiX cross-check): a reference node
/// off the face's centre (0.2, 0.7, 1.5) loaded by F = (0.3, 0, 1) and M = (0.05, 0, 0.02)
/// (ν = 0.3, linear): the bottom reactions match ccx 2.20's on the same deck (`*COUPLING`,
/// `*DISTRIBUTING`, data line `1, 6`) within 1e-6 of the largest, and balance the load's
/// force and its moment about the reference node within 1e-12.
#[test]
fn distributing_coupling_carries_moments_as_calculix_does() {
    // ccx 2.20 (`*NODE PRINT, NSET=BOTTOM` RF3, nodes 1..9).
    const CCX_RF3: [f64; 9] = [
        -2.799451e-01,
        4.129705e-02,
        2.297652e-01,
        -4.636882e-01,
        -2.252061e-01,
        2.066600e-01,
        -2.849560e-01,
        -2.589123e-01,
        3.498547e-02,
    ];
    let step =
        "*STEP\n*STATIC\n*CLOAD\n10000, 3, 1.\n10000, 1, 0.3\n10000, 4, 0.05\n10000, 6, 0.02\n\
         *OUTPUT, FIELD\n*NODE OUTPUT\nU, RF\n*END STEP\n";
    let constraint = format!("{DISTRIBUTING}1, 6\n");
    let (x, _, rf) = end_state(
        "moments",
        &hub_block(0.3, [0.2, 0.7, 1.5], &constraint, step),
    );
    let hub = [0.2, 0.7, 1.5];
    let mut force = [0.0; 3];
    let mut moment = [0.0; 3];
    let mut worst = 0.0f64;
    for (i, (p, r)) in x.iter().zip(&rf).enumerate() {
        if p[2] != 0.0 {
            continue;
        }
        worst = worst.max((r[2] - CCX_RF3[i]).abs());
        let d = [p[0] - hub[0], p[1] - hub[1], p[2] - hub[2]];
        for k in 0..3 {
            force[k] += r[k];
        }
        moment[0] += d[1] * r[2] - d[2] * r[1];
        moment[1] += d[2] * r[0] - d[0] * r[2];
        moment[2] += d[0] * r[1] - d[1] * r[0];
    }
    eprintln!("RF3 against ccx: {worst:.2e}; ΣRF {force:?}, ΣM about the hub {moment:?}");
    assert!(worst < 1e-6 * 0.4636882, "RF3 off ccx by {worst}");
    let balance = [
        force[0] + 0.3,
        force[1],
        force[2] + 1.0,
        moment[0] + 0.05,
        moment[1],
        moment[2] + 0.02,
    ];
    assert!(balance.iter().all(|b| b.abs() < 1e-12), "{balance:?}");
}

/// Requirement (`WEIGHTING METHOD`): with LINEAR weights the reference node at the face's
/// centre moves by the mean of the top nodes' displacements weighted by area × (1 − r/r₀),
/// r₀ the distance of the farthest (corner) node, computed here by hand (corners weigh 0);
/// its rotations released (data line `1, 3`), so the force spreads by weight alone and the
/// corners carry none of it.
#[test]
fn linear_weighting_spreads_by_distance() {
    let step =
        "*STEP\n*STATIC\n*CLOAD\n10000, 3, 1.\n*OUTPUT, FIELD\n*NODE OUTPUT\nU, RF\n*END STEP\n";
    let constraint = "*DISTRIBUTING, WEIGHTING METHOD=LINEAR\n1, 3\n";
    let (x, u, _) = end_state(
        "linear",
        &hub_block(0.3, [0.5, 0.5, 1.0001], constraint, step),
    );
    let hub = x.iter().position(|p| p[2] > 1.00005).expect("hub");
    let r0 = (0.5f64 * 0.5 * 2.0 + 1e-4 * 1e-4).sqrt();
    let (mut sum, mut weights) = ([0.0; 3], 0.0);
    for (p, un) in x.iter().zip(&u) {
        if (p[2] - 1.0).abs() > 1e-12 {
            continue;
        }
        let edges = [p[0], p[1]]
            .iter()
            .filter(|c| (*c - 0.5).abs() > 0.25)
            .count();
        let area = [0.25, 0.125, 0.0625][edges];
        let r = ((p[0] - 0.5).powi(2) + (p[1] - 0.5).powi(2) + 1e-8).sqrt();
        let w = area * (1.0 - r / r0);
        weights += w;
        for k in 0..3 {
            sum[k] += w * un[k];
        }
    }
    let off = (0..3)
        .map(|k| (u[hub][k] - sum[k] / weights).abs())
        .fold(0.0f64, f64::max);
    eprintln!("hub U {:?}, hand-weighted mean off by {off:.2e}", u[hub]);
    assert!(off < 1e-12, "hub off the LINEAR-weighted mean by {off}");
    assert!(
        u[hub][2] > 0.01,
        "the centre-weighted load should pull the middle more"
    );
}

/// Requirement (partial-dof `*KINEMATIC`): the top face coupled to the reference node in U3
/// only (data line `3, 3`, rotations held) follows its U3 = 0.01 while the lateral dofs stay
/// free: with ν = 0.3 the block is in uniaxial stress, RF3 at the reference node = E A δ / L =
/// 1 within 1e-9 and the top corners contract by ν ε within 1e-12, while coupling dofs 1-3
/// holds the contraction and needs a larger force. Without the held rotations the coupling
/// is refused ("not supported yet").
#[test]
fn partial_kinematic_coupling_leaves_the_other_dofs_free() {
    let step = |hold: &str| {
        format!(
            "*STEP\n*STATIC\n*BOUNDARY\nHUB, 3, 3, 0.01\n{hold}\
             *OUTPUT, FIELD\n*NODE OUTPUT\nU, RF\n*END STEP\n"
        )
    };
    let kinematic = |dofs: &str| format!("*KINEMATIC\n{dofs}\n");
    let deck = hub_block(
        0.3,
        [0.5, 0.5, 1.5],
        &kinematic("3, 3"),
        &step("HUB, 4, 6\n"),
    );
    let (x, u, rf) = end_state("partial", &deck);
    let hub = x.iter().position(|p| p[2] == 1.5).expect("hub");
    let mut worst = 0.0f64;
    for (p, un) in x.iter().zip(&u) {
        if (p[2] - 1.0).abs() > 1e-12 {
            continue;
        }
        // Node 1 is held at x = y = 0: u = −ν ε x.
        for k in 0..2 {
            worst = worst.max((un[k] + 0.3 * 0.01 * p[k]).abs());
        }
        worst = worst.max((un[2] - 0.01).abs());
    }
    eprintln!(
        "partial: RF3 {:.12}, top face off uniaxial by {worst:.2e}",
        rf[hub][2]
    );
    assert!((rf[hub][2] - 1.0).abs() < 1e-9, "RF3 = {}", rf[hub][2]);
    assert!(worst < 1e-12, "top face off the uniaxial field by {worst}");

    let full = hub_block(
        0.3,
        [0.5, 0.5, 1.5],
        &kinematic("1, 3"),
        &step("HUB, 1, 2\nHUB, 4, 6\n"),
    );
    let (_, _, rf_full) = end_state("full", &full);
    eprintln!("dofs 1-3 coupled: RF3 {:.6}", rf_full[hub][2]);
    assert!(rf_full[hub][2] > 1.0 + 1e-3);

    let free = hub_block(0.3, [0.5, 0.5, 1.5], &kinematic("3, 3"), &step(""));
    let (_dir, result) = run_text("free", &free);
    let codes = crate::common::failed(result);
    assert!(
        codes.iter().any(|c| c.contains("rotations are free")),
        "{codes:?}"
    );
}

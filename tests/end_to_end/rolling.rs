//! Rolling (issue 7, verification "Rolling"): an elastic ring tied to a hub (`*RIGID BODY,
//! TIE NSET`) pressed on a rigid plane (`*SURFACE, TYPE=CYLINDER` on `*RIGID BODY,
//! ANALYTICAL SURFACE`) by a vertical load on the hub's free dof 2, then rolled with the hub's
//! forward travel prescribed and its spin free (dof 6), with friction. The decks are written
//! here, run through the library and read back from the ODB.

use crate::common;
use common::{ok, run_text};
use tread::output::Odb;

/// A ring slice in the x-y plane (radii `inner`..1, thickness 0.1 along z, `layers` × `around`
/// C3D8) with its inner nodes in INNER, the others in RIM, the outer layer's outer faces in
/// surface TREAD; neo-Hooke μ = 1, ν = 0.3, density 1.
fn ring(inner: f64, layers: usize, around: usize) -> String {
    let id = |i: usize, j: usize, k: usize| 1 + i + (layers + 1) * ((j % around) + around * k);
    let mut s = String::from("*NODE, NSET=ALL\n");
    for k in 0..2 {
        for j in 0..around {
            for i in 0..=layers {
                let r = inner + (1.0 - inner) * i as f64 / layers as f64;
                let a = std::f64::consts::TAU * j as f64 / around as f64;
                s += &format!(
                    "{}, {}, {}, {}\n",
                    id(i, j, k),
                    r * a.cos(),
                    r * a.sin(),
                    0.1 * k as f64
                );
            }
        }
    }
    s += "*ELEMENT, TYPE=C3D8, ELSET=EALL\n";
    s += &common::hex_elements([layers, around, 1], 1, id);
    // Elements are numbered i fastest: the outer layer's are every layers-th.
    let outer: Vec<usize> = (1..=around).map(|j| j * layers).collect();
    s += "*NSET, NSET=INNER\n";
    for k in 0..2 {
        for j in 0..around {
            s += &format!("{},\n", id(0, j, k));
        }
    }
    s += "*NSET, NSET=RIM\n";
    for k in 0..2 {
        for j in 0..around {
            for i in 1..=layers {
                s += &format!("{},\n", id(i, j, k));
            }
        }
    }
    s += "*ELSET, ELSET=OUTER\n";
    for e in outer {
        s += &format!("{e},\n");
    }
    // Face S4 (nodes 2, 6, 7, 3) is the face at the outer radius of an element.
    s += "*SURFACE, NAME=TREAD, TYPE=ELEMENT\nOUTER, S4\n";
    s += "*MATERIAL, NAME=RUBBER\n*HYPERELASTIC, NEO HOOKE\n0.5, 0.923076923\n*DENSITY\n1.\n\
          *SOLID SECTION, ELSET=EALL, MATERIAL=RUBBER\n";
    s
}

/// The road y = −1 (normal +y) under the ring, a hub at the centre tied to the inner nodes,
/// friction μ = 0.8 with a stiff penalty. Step 1 presses the hub down by `press` (all six
/// dofs prescribed), step 2 frees dof 2 under a vertical *CLOAD `load`, step 3 rolls the
/// hub by `travel` along x with dof 6 free (`procedure` for steps 2-3).
fn rolling_deck(press: f64, load: f64, travel: f64, procedure: &str) -> String {
    format!(
        "*HEADING\nrolling ring\n{}\
         *NODE, NSET=HUB\n10000, 0., 0., 0.\n*NODE, NSET=ROADREF\n10001, 0., -2., 0.\n\
         *RIGID BODY, REF NODE=10000, TIE NSET=INNER\n\
         *SURFACE, NAME=ROAD, TYPE=CYLINDER\n0., -1., 0., 1., -1., 0.\n0., -1., 1.\n\
         START, -10., 0.\nLINE, 10., 0.\n\
         *RIGID BODY, ANALYTICAL SURFACE=ROAD, REF NODE=10001\n\
         *SURFACE INTERACTION, NAME=GRIP\n*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR\n1.e3\n\
         *FRICTION\n0.8, 1.e3\n\
         *CONTACT PAIR, INTERACTION=GRIP, TYPE=NODE TO SURFACE\nTREAD, ROAD\n\
         *BOUNDARY\nRIM, 3, 3\nROADREF, 1, 6\n\
         *STEP, NLGEOM\n*STATIC\n0.25, 1.\n*BOUNDARY\nHUB, 1, 1\nHUB, 2, 2, {}\nHUB, 3, 6\n*END STEP\n\
         *STEP, NLGEOM\n{procedure}\n*BOUNDARY, OP=NEW\nRIM, 3, 3\nROADREF, 1, 6\nHUB, 1, 1\nHUB, 3, 6\n\
         *CLOAD\nHUB, 2, {load}\n*END STEP\n\
         *STEP, NLGEOM\n{procedure}\n*BOUNDARY, OP=NEW\nRIM, 3, 3\nROADREF, 1, 6\nHUB, 3, 5\nHUB, 1, 1, {travel}\n\
         *OUTPUT, HISTORY\n*NODE OUTPUT, NSET=HUB\nU1, U2, UR3, RF1\n*END STEP\n",
        ring(0.7, 2, 48),
        -press
    )
}

/// Requirement (rolling without slip, implicit): after pressing the ring on the road with a
/// vertical load on the hub's free dof 2, rolling the hub forward by D = 0.4 with its spin
/// (dof 6) free turns it by UR3 = −D / R_eff with an effective rolling radius between the
/// loaded radius R − δ (δ the hub's deflection) and the free radius R = 1: the rolling radius
/// of a deformable wheel lies between them (Pacejka, "Tire and Vehicle Dynamics", §1.2), and
/// no closed form pins it inside for this ring, so the tolerance is that interval (a few % of
/// R with δ ≈ 0.03-0.05). Newton iterations per increment are printed.
#[test]
fn ring_rolls_with_its_effective_radius_implicit() {
    let travel = 0.4;
    let deck = rolling_deck(0.03, -0.05, travel, "*STATIC\n0.1, 1.");
    let (_dir, result) = run_text("rolling", &deck);
    let summary = ok(result);
    let odb = Odb::open(&summary.odb).unwrap();
    let u1 = *odb.history("U1@HUB").unwrap().value.last().unwrap();
    let u2 = *odb.history("U2@HUB").unwrap().value.last().unwrap();
    let ur3 = *odb.history("UR3@HUB").unwrap().value.last().unwrap();
    let rf1 = *odb.history("RF1@HUB").unwrap().value.last().unwrap();
    let r_eff = -u1 / ur3;
    let deflection = -u2;
    for (k, s) in summary.steps.iter().enumerate() {
        eprintln!(
            "step {}: {} increments, {} Newton iterations ({:.2} per increment), {} cut-backs",
            k + 1,
            s.increments,
            s.newton_iterations,
            s.newton_iterations as f64 / s.increments.max(1) as f64,
            s.cutbacks
        );
    }
    eprintln!(
        "rolling: travel {u1:.4}, UR3 {ur3:.5}, R_eff = {r_eff:.5} (loaded radius {:.5}, free 1), deflection {deflection:.4}, rolling resistance RF1 {rf1:.3e}",
        1.0 - deflection
    );
    assert!((u1 - travel).abs() < 1e-12);
    assert!(deflection > 0.005, "the ring should be pressed");
    assert!(
        r_eff > 1.0 - deflection && r_eff < 1.0,
        "R_eff {r_eff} outside [{}, 1]",
        1.0 - deflection
    );
}

/// The ring of [`rolling_deck`] pressed and loaded in two static steps (the same press, load
/// and friction), then rolled in `*DYNAMIC, EXPLICIT` for `period` with the hub's line speed
/// `speed` prescribed by `*BOUNDARY, TYPE=VELOCITY` (a SMOOTH STEP over the first quarter of
/// the step) and its spin `spin` prescribed the same way, or free (None: free rolling, the
/// spin follows from the friction on the road).
fn explicit_rolling_deck(
    press: f64,
    load: f64,
    speed: f64,
    period: f64,
    spin: Option<f64>,
) -> String {
    let spin_line = spin.map_or(String::new(), |w| format!("HUB, 6, 6, {w}\n"));
    format!(
        "*HEADING\nrolling ring, explicit\n{}\
         *NODE, NSET=HUB\n10000, 0., 0., 0.\n*NODE, NSET=ROADREF\n10001, 0., -2., 0.\n\
         *RIGID BODY, REF NODE=10000, TIE NSET=INNER\n\
         *SURFACE, NAME=ROAD, TYPE=CYLINDER\n0., -1., 0., 1., -1., 0.\n0., -1., 1.\n\
         START, -10., 0.\nLINE, 10., 0.\n\
         *RIGID BODY, ANALYTICAL SURFACE=ROAD, REF NODE=10001\n\
         *SURFACE INTERACTION, NAME=GRIP\n*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR\n1.e3\n\
         *FRICTION\n0.8, 1.e3\n\
         *CONTACT PAIR, INTERACTION=GRIP, TYPE=NODE TO SURFACE\nTREAD, ROAD\n\
         *AMPLITUDE, NAME=RAMP, DEFINITION=SMOOTH STEP\n0., 0., {}, 1.\n\
         *BOUNDARY\nRIM, 3, 3\nROADREF, 1, 6\n\
         *STEP, NLGEOM\n*STATIC\n0.25, 1.\n*BOUNDARY\nHUB, 1, 1\nHUB, 2, 2, {}\nHUB, 3, 6\n*END STEP\n\
         *STEP, NLGEOM\n*STATIC\n0.1, 1.\n*BOUNDARY, OP=NEW\nRIM, 3, 3\nROADREF, 1, 6\nHUB, 1, 1\nHUB, 3, 6\n\
         *CLOAD\nHUB, 2, {load}\n*END STEP\n\
         *STEP, NLGEOM\n*DYNAMIC, EXPLICIT\n, {period}\n\
         *BOUNDARY, OP=NEW\nRIM, 3, 3\nROADREF, 1, 6\nHUB, 3, 5\n\
         *BOUNDARY, TYPE=VELOCITY, AMPLITUDE=RAMP\nHUB, 1, 1, {speed}\n{spin_line}\
         *OUTPUT, HISTORY, FREQUENCY=1\n*NODE OUTPUT, NSET=HUB\nU1, U2, UR3, VR3, RF1\n\
         *CONTACT OUTPUT\nCFORCE\n*ENERGY OUTPUT\nALLKE, ALLSE, ALLWK, ETOTAL\n*END STEP\n",
        ring(0.7, 2, 48),
        0.25 * period,
        -press
    )
}

/// The effective rolling radius −ΔU1/ΔUR3 of the hub between step times `from` and the end
/// of the last step (whose total time starts at `start`), with the mean VR3 and RF1 over it.
fn rolling_window(odb: &Odb, start: f64, from: f64) -> (f64, f64, f64) {
    let u1 = odb.history("U1@HUB").unwrap();
    let ur3 = odb.history("UR3@HUB").unwrap().value;
    let vr3 = odb.history("VR3@HUB").unwrap().value;
    let rf1 = odb.history("RF1@HUB").unwrap().value;
    let first = u1
        .total_time
        .iter()
        .position(|&t| t >= start + from)
        .unwrap();
    let last = u1.value.len() - 1;
    let r_eff = -(u1.value[last] - u1.value[first]) / (ur3[last] - ur3[first]);
    let mean = |v: &[f64]| v[first..=last].iter().sum::<f64>() / (last + 1 - first) as f64;
    (r_eff, mean(&vr3), mean(&rf1))
}

/// Requirement (rolling without slip, explicit): the ring of the implicit test, pressed and
/// loaded by the same two static steps, rolled in `*DYNAMIC, EXPLICIT` at v = 0.1 (the line
/// speed ramped up by a SMOOTH STEP over 10 s, much longer than the ring's torsional period
/// of about 2 s, so the spin-up leaves little vibration), for 20 s:
/// - free rolling (spin free): over the last 12 s the effective radius −ΔU1/ΔUR3 equals the
///   implicit one of the same ring (same mesh, load, friction and penalty, rolled
///   quasi-statically) within 1 %, and the mean spin is v/R_eff (implicit) within 1 %: the
///   spin swings by ±20 % about its mean in an undamped torsional vibration (period about
///   2.5 s, excited by the spin-up and by the 48 tread nodes entering the footprint one by
///   one), which moves the effective radius of a 12 s window by ±0.4 % with its phase
///   (windows starting at 8, 10, 12, 14, 16 s: −0.44, +0.12, −0.36, −0.58, −0.25 %);
/// - spin prescribed at v/R_eff (implicit): the mean longitudinal force RF1 is below 5 % of
///   μ N (a wheel driven at its free-rolling speed carries no traction);
/// - energy: ETOTAL stays within 1 % of ALLWK + the energy at the start of the step.
#[test]
fn ring_rolls_with_its_effective_radius_explicit() {
    let (press, load, speed, period) = (0.03, -0.05, 0.1, 20.0);
    // The implicit reference: the deck of the implicit test, rolled 0.4.
    let (_dir, implicit) = run_text(
        "rolling_implicit",
        &rolling_deck(press, load, 0.4, "*STATIC\n0.1, 1."),
    );
    let implicit = ok(implicit);
    let odb = Odb::open(&implicit.odb).unwrap();
    let u1 = *odb.history("U1@HUB").unwrap().value.last().unwrap();
    let ur3 = *odb.history("UR3@HUB").unwrap().value.last().unwrap();
    let r_implicit = -u1 / ur3;
    let step_start = 2.0; // two static steps of period 1
    let window_from = 8.0;

    let (_dir, free) = run_text(
        "rolling_explicit_free",
        &explicit_rolling_deck(press, load, speed, period, None),
    );
    let free = ok(free);
    let odb = Odb::open(&free.odb).unwrap();
    let (r_free, spin, rf1_free) = rolling_window(&odb, step_start, window_from);
    let energies = odb.energies().unwrap();
    // The explicit step's first sample (the static steps' last one is at the same time).
    let at_start = energies
        .total_time
        .iter()
        .rposition(|&t| t <= step_start)
        .unwrap();
    let e0 = energies.energies[at_start];
    let e1 = *energies.energies.last().unwrap();
    let drift = (e1.etotal - e0.etotal).abs();
    let work = (e1.allwk - e0.allwk).abs() + e0.allke + e0.allse;
    let n = odb.history("CFORCE2@TREAD-ROAD").unwrap().value;
    let normal = n.iter().rev().take(100).map(|v| v.abs()).sum::<f64>() / 100.0;
    eprintln!(
        "explicit free rolling: R_eff {r_free:.5} (implicit {r_implicit:.5}, {:+.2} %), mean VR3 {spin:.5} (−v/R_eff {:.5}, {:+.2} %), mean RF1 {rf1_free:.3e}, N {normal:.4}, ETOTAL drift {drift:.3e} of {work:.3e} ({} increments)",
        100.0 * (r_free / r_implicit - 1.0),
        -speed / r_implicit,
        100.0 * (-spin * r_implicit / speed - 1.0),
        free.steps[2].increments
    );
    assert!(
        (r_free / r_implicit - 1.0).abs() < 0.01,
        "explicit R_eff {r_free} vs implicit {r_implicit}"
    );
    assert!(
        (-spin * r_implicit / speed - 1.0).abs() < 0.01,
        "spin {spin} vs v/R_eff {}",
        speed / r_implicit
    );
    assert!(drift < 0.01 * work, "ETOTAL drift {drift} of {work}");

    let (_dir, driven) = run_text(
        "rolling_explicit_spin",
        &explicit_rolling_deck(press, load, speed, period, Some(-speed / r_implicit)),
    );
    let driven = ok(driven);
    let odb = Odb::open(&driven.odb).unwrap();
    let (_, _, rf1) = rolling_window(&odb, step_start, window_from);
    eprintln!(
        "explicit rolling, spin prescribed at v/R_eff: mean RF1 {rf1:.3e} ({:.2} % of μN)",
        100.0 * rf1.abs() / (0.8 * normal)
    );
    assert!(
        rf1.abs() < 0.05 * 0.8 * normal,
        "traction {rf1} at the free-rolling spin"
    );
}

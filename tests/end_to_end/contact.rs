//! Verification of contact with analytical rigid surfaces (issue 7, parts 1–2): decks written
//! here run through the library entry point; results are read back from the ODB (CSTRESS
//! field, CFORCE / CAREA / CSTATUS and energy history) and compared with Hertz, Coulomb and
//! the energy balance.

use crate::common;
use common::{failed, ok, run_text};
use tread::output::{NodalVariable, Odb};

/// Coordinates graded away from 0: `fine` elements of size h up to fine·h, then growing by
/// `ratio` up to `length`.
fn graded(h: f64, fine: usize, ratio: f64, length: f64) -> Vec<f64> {
    let mut x = vec![0.0];
    for i in 1..=fine {
        x.push(i as f64 * h);
    }
    let mut step = h;
    while *x.last().unwrap() < length - 1e-9 {
        step *= ratio;
        let next = (x.last().unwrap() + step).min(length);
        if length - next < 0.5 * step {
            x.push(length);
            break;
        }
        x.push(next);
    }
    x
}

/// A structured C3D8 block on the node grid xs × ys × zs (node label 1 + i + nx(j + ny k)),
/// with node sets XMIN, XMAX, ZMIN, ZMAX, YALL... and the element surface BOTTOM (faces on
/// z = zs[0], S1) or TOP (S2).
pub(crate) fn block(xs: &[f64], ys: &[f64], zs: &[f64]) -> String {
    let (nx, ny, nz) = (xs.len(), ys.len(), zs.len());
    let id = |i: usize, j: usize, k: usize| 1 + i + nx * (j + ny * k);
    let eid = |i: usize, j: usize, k: usize| 1 + i + (nx - 1) * (j + (ny - 1) * k);
    let mut s = String::from("*NODE, NSET=ALL\n");
    for (k, z) in zs.iter().enumerate() {
        for (j, y) in ys.iter().enumerate() {
            for (i, x) in xs.iter().enumerate() {
                s += &format!("{}, {x}, {y}, {z}\n", id(i, j, k));
            }
        }
    }
    s += "*ELEMENT, TYPE=C3D8, ELSET=EALL\n";
    s += &common::brick_elements(nx - 1, ny - 1, nz - 1);
    let set = |name: &str, pick: &dyn Fn(usize, usize, usize) -> bool| {
        let mut out = format!("*NSET, NSET={name}\n");
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    if pick(i, j, k) {
                        out += &format!("{},\n", id(i, j, k));
                    }
                }
            }
        }
        out
    };
    s += &set("XMIN", &|i, _, _| i == 0);
    s += &set("ZMIN", &|_, _, k| k == 0);
    s += &set("ZMAX", &|_, _, k| k == nz - 1);
    s += &set("YLINE", &|_, j, k| j == 0 && k == nz - 1);
    let faces = |name: &str, k: usize, face: &str| {
        let mut out = format!("*ELSET, ELSET={name}\n");
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                out += &format!("{},\n", eid(i, j, k));
            }
        }
        out + &format!("*SURFACE, NAME={name}S, TYPE=ELEMENT\n{name}, {face}\n")
    };
    s += &faces("BOTTOM", 0, "S1");
    s += &faces("TOP", nz - 2, "S2");
    s
}

/// Requirement (Hertz, plane strain): a rigid cylinder of radius R = 20 (TYPE=CYLINDER, a
/// CIRCL profile) pressed by its reference node into a neo-Hookean half-space slice
/// (μ = 1, K = 2.1667: ν = 0.3, E* = E/(1 − ν²) = 2.857; symmetry at x = 0, out-of-plane
/// displacement fixed) carries the line load P = 2 CFORCE3/t; the contact half-width from
/// the second moment of the CPRESS distribution, a = 2 √(∫p x² dx / ∫p dx), and the peak
/// pressure match Hertz (a = √(4PR/(πE*)), p₀ = 2P/(πa), Johnson, Contact Mechanics, §5.6)
/// within 3 %. (The plane-strain indentation depth depends on the body size, so force
/// against indentation is checked in the axisymmetric sphere test below.)
#[test]
fn hertz_cylinder_on_half_space_static() {
    let press = hertz_cylinder("hertz", "*STATIC\n0.25, 1.", "", "", HARD);
    press.check_against_hertz();
}

/// The plane-strain Hertz press of [`hertz_cylinder_on_half_space_static`]: line load P,
/// half-width a from the second moment of CPRESS, peak pressure p(0), ∫p dx, and the Hertz
/// values for P.
struct CylinderPress {
    p_line: f64,
    a: f64,
    peak: f64,
    m0: f64,
    a_hertz: f64,
    p0_hertz: f64,
}

impl CylinderPress {
    fn check_against_hertz(&self) {
        let CylinderPress {
            p_line,
            a,
            peak,
            m0,
            a_hertz,
            p0_hertz,
        } = *self;
        assert!(p_line > 0.0);
        assert!(
            (m0 - 0.5 * p_line).abs() < 0.01 * p_line,
            "pressures carry the load"
        );
        assert!(
            (a / a_hertz - 1.0).abs() < 0.03,
            "half-width {a} vs Hertz {a_hertz}"
        );
        assert!(
            (peak / p0_hertz - 1.0).abs() < 0.03,
            "peak pressure {peak} vs {p0_hertz}"
        );
    }
}

/// Hard contact with the procedure's default penalty.
const HARD: &str = "*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=HARD\n";

/// The cylinder of R = 20 pressed 0.06 into the neo-Hookean slice under `procedure`
/// (`material`: extra material lines, `amplitude`: an *AMPLITUDE named PRESS for the press,
/// `behavior`: the *SURFACE BEHAVIOR).
fn hertz_cylinder(
    name: &str,
    procedure: &str,
    material: &str,
    amplitude: &str,
    behavior: &str,
) -> CylinderPress {
    let r = 20.0;
    let t = 0.1;
    let xs = graded(0.05, 30, 1.25, 20.0);
    let zs: Vec<f64> = graded(0.05, 20, 1.25, 20.0)
        .iter()
        .rev()
        .map(|z| -z)
        .collect();
    let theta: f64 = 0.5;
    let (x0, z0) = (r * theta.sin(), r * (1.0 - theta.cos()));
    let deck = format!(
        "*HEADING\nHertz plane strain\n{}\
         *NODE, NSET=REF\n100000, 0., 0., {r}\n\
         *MATERIAL, NAME=RUBBER\n*HYPERELASTIC, NEO HOOKE\n0.5, 0.923076923\n{material}\
         *SOLID SECTION, ELSET=EALL, MATERIAL=RUBBER\n\
         *SURFACE, NAME=ROLLER, TYPE=CYLINDER\n0., 0., 0., 1., 0., 0.\n0., -1., 0.\n\
         START, {x0}, {z0}\nCIRCL, {}, {z0}, 0., {r}\n\
         *RIGID BODY, ANALYTICAL SURFACE=ROLLER, REF NODE=100000\n\
         *SURFACE INTERACTION, NAME=SMOOTH\n{behavior}\
         *CONTACT PAIR, INTERACTION=SMOOTH\nTOPS, ROLLER\n\
         *BOUNDARY\nALL, 2, 2\nXMIN, 1, 1\nZMIN, 1, 3\nREF, 1, 2\nREF, 4, 6\n{amplitude}\
         *STEP\n{procedure}\n*BOUNDARY{}\nREF, 3, 3, -0.06\n\
         *OUTPUT, FIELD\n*CONTACT OUTPUT\nCPRESS\n*NODE OUTPUT\nU\n\
         *OUTPUT, HISTORY\n*CONTACT OUTPUT\nCFORCE, CAREA\n*END STEP\n",
        block(&xs, &[0.0, t], &zs),
        -x0,
        if amplitude.is_empty() {
            ""
        } else {
            ", AMPLITUDE=PRESS"
        }
    );
    let (_dir, result) = run_text(name, &deck);
    let summary = ok(result);
    let odb = Odb::open(&summary.odb).unwrap();
    let step = &odb.step_names().unwrap()[0];
    let frames = odb.frames(step).unwrap().len();
    let cstress = odb
        .nodal_field(step, NodalVariable::CSTRESS, frames - 1)
        .unwrap();
    let force = odb.history("CFORCE3@TOPS-ROLLER").unwrap().value;
    let p_line = 2.0 * force.last().unwrap() / t;
    let e_star = 2.6 / (1.0 - 0.09);
    let a_hertz = (4.0 * p_line * r / (std::f64::consts::PI * e_star)).sqrt();
    let p0_hertz = 2.0 * p_line / (std::f64::consts::PI * a_hertz);
    // Pressures along the line y = 0 of the top surface (node labels 1 + i + nx·ny·(nz−1)).
    let (nx, nz) = (xs.len(), zs.len());
    let p: Vec<f64> = (0..nx).map(|i| cstress[i + nx * 2 * (nz - 1)][0]).collect();
    // Trapezoid-free moments with the nodal (lumped) areas: half an element at x = 0.
    let mut m0 = 0.0;
    let mut m2 = 0.0;
    for i in 0..nx {
        let w = 0.5 * (xs[(i + 1).min(nx - 1)] - xs[i.saturating_sub(1)]);
        m0 += p[i] * w;
        m2 += p[i] * w * xs[i] * xs[i];
    }
    let a = 2.0 * (m2 / m0).sqrt();
    eprintln!(
        "Hertz ({name}, {} increments): P = {p_line:.5}, a = {a:.4} (Hertz {a_hertz:.4}, {:+.2} %), p0 = {:.4} (Hertz {p0_hertz:.4}, {:+.2} %), ∫p = {:.5} vs P/2 = {:.5}",
        summary.steps[0].increments,
        100.0 * (a / a_hertz - 1.0),
        p[0],
        100.0 * (p[0] / p0_hertz - 1.0),
        m0,
        0.5 * p_line
    );
    CylinderPress {
        p_line,
        a,
        peak: p[0],
        m0,
        a_hertz,
        p0_hertz,
    }
}

/// Requirement (Hertz, plane strain, explicit): the cylinder press of the static test in
/// `*DYNAMIC, EXPLICIT` (ρ = 1, the press a smooth step over 32 of 40 time units, so the
/// slice is quasi-static: its slowest wave crosses 20 in about 11) gives a half-width and a
/// peak pressure within 3 % of Hertz for its line load. The run uses the implicit default
/// penalty 10 E/ℓ = 520 (LINEAR; the static run with it equals the HARD one): the explicit
/// default, a tenth of the element's dilatational stiffness, lets the cylinder sink 12 % of
/// the indentation into this fine (ℓ = 0.05) mesh and spreads the contact (half-width +19 %
/// against Hertz, measured). Its line load is 9 % below the static test's (0.0632 against
/// 0.0692): explicit is finite-strain, the static test small-strain; not compared.
#[test]
fn hertz_cylinder_on_half_space_explicit() {
    let penalty = "*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR\n520.\n";
    let explicit = hertz_cylinder(
        "hertz_explicit",
        "*DYNAMIC, EXPLICIT\n, 40.",
        "*DENSITY\n1.\n",
        "*AMPLITUDE, NAME=PRESS, DEFINITION=SMOOTH STEP\n0., 0., 32., 1.\n",
        penalty,
    );
    explicit.check_against_hertz();
}

/// The approach u_z(0) − u_z(d) of the surface centre and the point at depth d on the axis
/// of an elastic half-space (E, ν) under the Hertz pressure of radius a, p₀ = 2 a E*/(π R):
/// the integral of −ε_z = −(σ_z − 2ν σ_r)/E over the axis with the closed-form stresses
/// σ_z = −p₀/(1 + ζ²), σ_r = σ_θ = p₀ (−(1 + ν)(1 − ζ atan(1/ζ)) + ½/(1 + ζ²)), ζ = z/a
/// (Johnson, Contact Mechanics, eq. 3.45), by Simpson's rule in t = √(z/a). As d → ∞ it
/// tends to Hertz's total approach a²/R.
fn hertz_axis_approach(a: f64, depth: f64, e: f64, nu: f64, r: f64) -> f64 {
    let e_star = e / (1.0 - nu * nu);
    let p0 = 2.0 * a * e_star / (std::f64::consts::PI * r);
    let strain = |z: f64| {
        let zeta = z / a;
        let sz = -p0 / (1.0 + zeta * zeta);
        let arctan = if zeta > 0.0 {
            zeta * (1.0 / zeta).atan()
        } else {
            0.0
        };
        let sr = p0 * (-(1.0 + nu) * (1.0 - arctan) + 0.5 / (1.0 + zeta * zeta));
        -(sz - 2.0 * nu * sr) / e
    };
    let n = 4000;
    let t_end = (depth / a).sqrt();
    let mut sum = 0.0;
    for i in 0..=n {
        let t = t_end * i as f64 / n as f64;
        let w = if i == 0 || i == n {
            1.0
        } else if i % 2 == 1 {
            4.0
        } else {
            2.0
        };
        sum += w * strain(a * t * t) * 2.0 * a * t;
    }
    sum * t_end / (3.0 * n as f64)
}

/// The sphere press of [`hertz_sphere_on_half_space_static`] on a quarter block on the graded
/// grid `xs` (x, y; z down to −xs) in `procedure` (`step`: options of `*STEP`, `material`: extra lines after the
/// material's `*HYPERELASTIC`, `boundary`: options of the press's `*BOUNDARY`): the deck and
/// the node coordinates along x (and y) and z.
fn hertz_sphere_deck(
    xs: Vec<f64>,
    step: &str,
    procedure: &str,
    material: &str,
    boundary: &str,
) -> (String, Vec<f64>, Vec<f64>) {
    let (r, delta) = (100.0, 0.01);
    let zs: Vec<f64> = xs.iter().rev().map(|z| -z).collect();
    let (nx, nz) = (xs.len(), zs.len());
    let mut ymin = String::from("*NSET, NSET=YMIN\n");
    for k in 0..nz {
        for i in 0..nx {
            ymin += &format!("{},\n", 1 + i + nx * nx * k);
        }
    }
    let deck = format!(
        "*HEADING\nHertz sphere\n{}{ymin}\
         *NODE, NSET=REF\n900000, 0., 0., {r}\n\
         *MATERIAL, NAME=RUBBER\n*HYPERELASTIC, NEO HOOKE\n0.5, 0.923076923\n{material}\
         *SOLID SECTION, ELSET=EALL, MATERIAL=RUBBER\n\
         *SURFACE, NAME=BALL, TYPE=REVOLUTION\n0., 0., {r}, 0., 0., {}\n\
         START, 0., {r}\nCIRCL, {r}, 0., 0., 0.\nCIRCL, 0., {}, 0., 0.\n\
         *RIGID BODY, ANALYTICAL SURFACE=BALL, REF NODE=900000\n\
         *SURFACE INTERACTION, NAME=SMOOTH\n*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=HARD\n\
         *CONTACT PAIR, INTERACTION=SMOOTH\nTOPS, BALL\n\
         *BOUNDARY\nXMIN, 1, 1\nYMIN, 2, 2\nZMIN, 1, 3\nREF, 1, 2\nREF, 4, 6\n\
         *STEP{step}\n{procedure}\n*BOUNDARY{boundary}\nREF, 3, 3, {}\n\
         *OUTPUT, FIELD\n*CONTACT OUTPUT\nCPRESS\n*NODE OUTPUT\nU\n\
         *OUTPUT, HISTORY\n*CONTACT OUTPUT\nCFORCE, CAREA\n*ENERGY OUTPUT\n*END STEP\n",
        block(&xs, &xs, &zs),
        r + 1.0,
        -r,
        -delta
    );
    (deck, xs, zs)
}

/// What a sphere press gives at its last frame: the total force P = 4 CFORCE3, the contact
/// radius a from the second moment of CPRESS, and U at the nodes.
struct SpherePress {
    force: f64,
    a: f64,
    pressure_force: f64,
    u: Vec<[f64; 3]>,
}

fn sphere_press(summary: &tread::procedure::RunSummary, xs: &[f64], nz: usize) -> SpherePress {
    let nx = xs.len();
    let odb = Odb::open(&summary.odb).unwrap();
    let step = &odb.step_names().unwrap()[0];
    let frames = odb.frames(step).unwrap().len();
    let cstress = odb
        .nodal_field(step, NodalVariable::CSTRESS, frames - 1)
        .unwrap();
    let u = odb.nodal_field(step, NodalVariable::U, frames - 1).unwrap();
    let force = 4.0
        * odb
            .history("CFORCE3@TOPS-BALL")
            .unwrap()
            .value
            .last()
            .unwrap()
            .abs();
    // Lumped nodal areas of the top grid and the moments of the pressure.
    let w: Vec<f64> = (0..nx)
        .map(|i| 0.5 * (xs[(i + 1).min(nx - 1)] - xs[i.saturating_sub(1)]))
        .collect();
    let top = nx * nx * (nz - 1);
    let (mut m0, mut m2) = (0.0, 0.0);
    for j in 0..nx {
        for i in 0..nx {
            let pa = cstress[top + i + nx * j][0] * w[i] * w[j];
            m0 += pa;
            m2 += pa * (xs[i] * xs[i] + xs[j] * xs[j]);
        }
    }
    SpherePress {
        force,
        a: (2.5 * m2 / m0).sqrt(),
        pressure_force: 4.0 * m0,
        u,
    }
}

/// Requirement (Hertz, sphere, small strain): a rigid sphere of radius R = 100
/// (`*SURFACE, TYPE=REVOLUTION`, two quarter arcs) pressed by its reference node 0.01 into a
/// quarter of a neo-Hookean block (μ = 1, ν = 0.3, E* = 2.857, 12 × 12 × 12, h = 0.25 under
/// the contact, symmetry on x = 0 and y = 0, bottom fixed): with P = 4 CFORCE3, the contact
/// radius from the second moment of CPRESS, a = √(5/2 ∫p r² dA / ∫p dA), matches Hertz's
/// a = (3PR/(4E*))^⅓ within 3 %, and the approach of the surface centre to the axis points
/// at depths ≈ 2a and 5a matches the closed-form half-space approach under that force
/// ([`hertz_axis_approach`]) within 3 %: force against indentation, with the indentation
/// measured inside the body so that the finite block's far field (its fixed bottom makes
/// the total approach 6 % short of a²/R at this size) and the penalty overclosure are not
/// part of it. At R = 10 (a/R = 0.1, strains of 6 %) the same check is 5 % off: the
/// neo-Hookean law is no longer linear there.
#[test]
fn hertz_sphere_on_half_space_static() {
    let r = 100.0;
    let (e, nu) = (2.6, 0.3);
    let e_star = e / (1.0 - nu * nu);
    let (deck, xs, zs) =
        hertz_sphere_deck(graded(0.25, 5, 1.4, 12.0), "", "*STATIC\n0.5, 1.", "", "");
    let (nx, nz) = (xs.len(), zs.len());
    let (_dir, result) = run_text("hertz_sphere", &deck);
    let summary = ok(result);
    let press = sphere_press(&summary, &xs, nz);
    let (force, a, u) = (press.force, press.a, press.u);
    let m0 = press.pressure_force / 4.0;
    let a_hertz = (3.0 * force * r / (4.0 * e_star)).cbrt();
    let top = nx * nx * (nz - 1);
    let centre = u[top][2];
    eprintln!(
        "Hertz sphere: P = {force:.5e} (4 ∫p dA = {:.5e}), a = {a:.4} (Hertz {a_hertz:.4}, {:+.2} %), total approach {:.5} (a²/R = {:.5}: the finite block)",
        4.0 * m0,
        100.0 * (a / a_hertz - 1.0),
        -centre,
        a_hertz * a_hertz / r
    );
    assert!(
        (4.0 * m0 - force).abs() < 0.01 * force,
        "pressures carry the load"
    );
    assert!(
        (a / a_hertz - 1.0).abs() < 0.03,
        "contact radius {a} vs Hertz {a_hertz}"
    );
    for depth in [2.0, 5.0] {
        let k = (0..nz)
            .min_by(|&p, &q| {
                let d = |k: usize| (zs[k] + depth * a_hertz).abs();
                d(p).total_cmp(&d(q))
            })
            .unwrap();
        let approach = u[nx * nx * k][2] - centre;
        let closed = hertz_axis_approach(a_hertz, -zs[k], e, nu, r);
        eprintln!(
            "  approach to depth {:.3} ({:.2} a): {approach:.6e}, Hertz {closed:.6e} ({:+.2} %)",
            -zs[k],
            -zs[k] / a_hertz,
            100.0 * (approach / closed - 1.0)
        );
        assert!(
            (approach / closed - 1.0).abs() < 0.03,
            "approach to depth {}: {approach} vs Hertz {closed}",
            -zs[k]
        );
    }
}

/// Requirement (Abaqus: no increment is accepted in an iteration where the contact status
/// changed, "severe discontinuity iterations"; docs/contact.md): the first `*STATIC`
/// increment of the Hertz sphere press, which starts with the contact open (gap 0), needs
/// more than one iteration, and its contact force follows Hertz's P ∝ δ^{3/2} against the
/// second increment: P(δ/2) / P(δ) = 2^{-3/2} within 10 % (the fine Hertz mesh: −4.2 %;
/// before the fix: 27 times Hertz, the whole
/// overclosure's penalty force on an undeformed block, accepted after one iteration). A
/// coarser block than the Hertz test (h = 0.5 under the sphere) keeps it quick.
#[test]
fn hertz_sphere_first_increment_waits_for_the_contact_status() {
    let (deck, _, _) = hertz_sphere_deck(graded(0.5, 3, 1.5, 8.0), "", "*STATIC\n0.5, 1.", "", "");
    let (_dir, result) = run_text("hertz_first", &deck);
    let summary = ok(result);
    let odb = Odb::open(&summary.odb).unwrap();
    let force = odb.history("CFORCE3@TOPS-BALL").unwrap();
    let at = |t: f64| {
        let k = force
            .total_time
            .iter()
            .position(|&x| (x - t).abs() < 1e-9)
            .unwrap_or_else(|| panic!("no sample at {t}: {:?}", force.total_time));
        force.value[k].abs()
    };
    let ratio = at(0.5) / at(1.0);
    eprintln!(
        "first increment: CFORCE3 {:.4e}, second {:.4e}, ratio {ratio:.4} (Hertz 2^-1.5 = {:.4}); {} iterations in {} increments",
        at(0.5),
        at(1.0),
        2f64.powf(-1.5),
        summary.steps[0].newton_iterations,
        summary.steps[0].increments
    );
    assert!(
        (ratio / 2f64.powf(-1.5) - 1.0).abs() < 0.10,
        "P(δ/2)/P(δ) = {ratio}, Hertz {}",
        2f64.powf(-1.5)
    );
}

/// Requirement (Hertz, sphere, explicit): the sphere press of
/// [`hertz_sphere_on_half_space_static`] on a block half as large (6 × 6 × 6 quarter, 729
/// C3D8, the same h = 0.25 under the contact, so that the test stays short) in `*DYNAMIC,
/// EXPLICIT` (density 1; the press by a SMOOTH STEP over 32 s, held to 40 s: the block's
/// lowest period is about 25 s, so the press is quasi-static) with the penalty of the
/// implicit default (`LINEAR`, K = 140 = 10 × (K₀ + 4/3 μ₀)/h; Abaqus/Explicit's own
/// default penalty also leaves "significant" penetrations in its Hertz example, and tread's
/// explicit default, a tenth of the element stiffness, halves the force here): the contact
/// radius from the CPRESS second moment agrees with Hertz (a = (3PR/4E*)^⅓ of the explicit
/// P) within 3 % (the static run on this block: +2.5 % with NLGEOM) and with the static
/// NLGEOM run's within 1 %, the force with the static one within 1 %, and ETOTAL stays
/// within 1 % of ALLWK. Before the status-change force and the contact increment limit
/// (docs/contact.md) the kinetic energy of this press grew from 1e-14 to 1e-2.
#[test]
fn hertz_sphere_on_half_space_explicit() {
    let r = 100.0;
    let (e, nu) = (2.6, 0.3);
    let e_star = e / (1.0 - nu * nu);
    let run = |name: &str, step: &str, procedure: &str, material: &str, boundary: &str| {
        let (deck, xs, zs) = hertz_sphere_deck(
            graded(0.25, 5, 1.4, 6.0),
            step,
            procedure,
            material,
            boundary,
        );
        let deck = deck.replace(
            "*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=HARD\n",
            "*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR\n140.\n",
        );
        let (_dir, result) = run_text(name, &deck);
        let summary = ok(result);
        let press = sphere_press(&summary, &xs, zs.len());
        let odb = Odb::open(&summary.odb).unwrap();
        let energies = odb.energies().unwrap();
        (press, energies, summary)
    };
    let (implicit, _, _) = run(
        "hertz_sphere_linear",
        ", NLGEOM",
        "*STATIC\n0.5, 1.",
        "",
        "",
    );
    let (explicit, energies, summary) = run(
        "hertz_sphere_explicit",
        "",
        "*DYNAMIC, EXPLICIT\n, 40.",
        "*DENSITY\n1.\n*AMPLITUDE, NAME=PRESS, DEFINITION=SMOOTH STEP\n0., 0., 32., 1.\n",
        ", AMPLITUDE=PRESS",
    );
    let a_hertz = (3.0 * explicit.force * r / (4.0 * e_star)).cbrt();
    let last = energies.energies.last().unwrap();
    let drift = energies
        .energies
        .iter()
        .map(|e| e.etotal.abs())
        .fold(0.0, f64::max);
    let kinetic = last.allke;
    eprintln!(
        "Hertz sphere, explicit ({} increments): P = {:.5e} (static {:.5e}, {:+.2} %), a = {:.4} (Hertz {a_hertz:.4}, {:+.2} %; static {:.4}, {:+.2} %), ALLWK {:.4e}, ETOTAL max {drift:.3e}, ALLKE at the end {kinetic:.3e}",
        summary.steps[0].increments,
        explicit.force,
        implicit.force,
        100.0 * (explicit.force / implicit.force - 1.0),
        explicit.a,
        100.0 * (explicit.a / a_hertz - 1.0),
        implicit.a,
        100.0 * (explicit.a / implicit.a - 1.0),
        last.allwk
    );
    assert!(
        (explicit.a / a_hertz - 1.0).abs() < 0.03,
        "a {} vs Hertz {a_hertz}",
        explicit.a
    );
    assert!(
        (explicit.a / implicit.a - 1.0).abs() < 0.01,
        "a {} vs static {}",
        explicit.a,
        implicit.a
    );
    assert!(
        (explicit.force / implicit.force - 1.0).abs() < 0.01,
        "P {} vs static {}",
        explicit.force,
        implicit.force
    );
    assert!(
        drift < 0.01 * last.allwk.abs(),
        "ETOTAL {drift} against ALLWK {}",
        last.allwk
    );
    assert!(
        (explicit.pressure_force - explicit.force).abs() < 0.02 * explicit.force,
        "pressures carry the load"
    );
}

/// A unit block (2 × 2 × 1 C3D8, E = 100, ν = 0.3) on a rigid plane z = 0 (TYPE=CYLINDER,
/// one LINE travelled +x so that the normal is +z), its top pressed down by 0.01 in a first
/// step; the plane then slides by `slide` along x under the held block.
fn friction_deck(slide: f64, extra: &str) -> String {
    let xs = [0.0, 0.5, 1.0];
    format!(
        "*HEADING\nfriction block\n{}\
         *NODE, NSET=REF\n1000, 0., 0., -1.\n*NSET, NSET=CENTRE\n5\n\
         *MATERIAL, NAME=BLOCK\n*ELASTIC\n100., 0.3\n\
         *SOLID SECTION, ELSET=EALL, MATERIAL=BLOCK\n\
         *SURFACE, NAME=ROAD, TYPE=CYLINDER\n0., 0., 0., 1., 0., 0.\n0., -1., 0.\n\
         START, -10., 0.\nLINE, 10., 0.\n\
         *RIGID BODY, ANALYTICAL SURFACE=ROAD, REF NODE=1000\n\
         *SURFACE INTERACTION, NAME=ROUGH\n*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR\n1.e5\n\
         *FRICTION\n0.3, 1.e4\n{extra}\
         *CONTACT PAIR, INTERACTION=ROUGH, TYPE=NODE TO SURFACE\nBOTTOMS, ROAD\n\
         *BOUNDARY\nZMAX, 1, 2\nREF, 1, 6\n\
         *STEP\n*STATIC\n0.5, 1.\n*BOUNDARY\nZMAX, 3, 3, -0.01\n*OUTPUT, HISTORY\n*NODE OUTPUT, NSET=REF\nRF1\n*NODE OUTPUT, NSET=CENTRE\nU1\n*ENERGY OUTPUT\n*CONTACT OUTPUT\nCFORCE\n*END STEP\n\
         *STEP\n*STATIC\n0.1, 1.\n*BOUNDARY\nREF, 1, 1, {slide}\n*END STEP\n",
        block(&xs, &xs, &[0.0, 1.0])
    )
}

fn last_history(odb: &Odb, name: &str) -> f64 {
    *odb.history(name).unwrap().value.last().unwrap()
}

/// Requirement (Coulomb friction): with the block pressed onto the plane (normal force N =
/// CFORCE3), sliding the plane by 0.2 (far beyond the elastic slip μp/λ) makes the
/// tangential force μ N within 0.5 %, the friction dissipation ALLFD = μ N × (slip − the
/// elastic slip) within 2 % (slip = the plane's travel less the block's shear), and ETOTAL
/// stays within 1 % of the work (the trapezoid rule of ALLWK); sliding by 1e-5 (below the elastic
/// slip) sticks: the tangential force is below μ N and equals λ × slip × area.
#[test]
fn friction_block_limits_at_mu_n_and_dissipates_mu_n_slip() {
    let (_dir, result) = run_text("friction_slide", &friction_deck(0.2, ""));
    let summary = ok(result);
    let odb = Odb::open(&summary.odb).unwrap();
    let n = last_history(&odb, "CFORCE3@BOTTOMS-ROAD");
    let t = last_history(&odb, "CFORCE1@BOTTOMS-ROAD");
    let rf = last_history(&odb, "RF1@REF");
    let fd = last_history(&odb, "ALLFD@ASSEMBLY");
    let energies = odb.energies().unwrap();
    let last = energies.energies.last().unwrap();
    eprintln!(
        "friction: N = {n:.5}, T = {t:.5} (mu N = {:.5}), RF1 = {rf:.5}, ALLFD = {fd:.6} (mu N slip = {:.6}), ETOTAL = {:.3e}, ALLWK = {:.5}",
        0.3 * n,
        0.3 * n * 0.2,
        last.etotal,
        last.allwk
    );
    // The slave surface drags the plane along +x: the plane feels −μN... the block drags
    // against the motion: the force on the plane opposes its motion (−x).
    assert!(n < 0.0, "the block pushes the plane down (CFORCE3 {n})");
    assert!(
        (t.abs() - 0.3 * n.abs()).abs() < 5e-3 * 0.3 * n.abs(),
        "T = {t}, N = {n}"
    );
    assert!(t < 0.0, "friction on the plane opposes its motion");
    assert!(
        (rf + t).abs() < 1e-6 * t.abs(),
        "RF at the reference node balances CFORCE"
    );
    // The slip is the plane's travel less the block's own shear (the bottom centre's U1)
    // and the elastic slip μ p/λ.
    let sheared = last_history(&odb, "U1@CENTRE");
    let elastic = 0.3 * n.abs() / 1e4;
    let expected = 0.3 * n.abs() * (0.2 - sheared - elastic);
    assert!(
        (fd - expected).abs() < 0.02 * expected,
        "ALLFD {fd} vs {expected}"
    );
    assert!(
        last.etotal.abs() < 1e-2 * last.allwk.abs().max(fd),
        "energy balance {}",
        last.etotal
    );

    let (_dir, result) = run_text("friction_stick", &friction_deck(1e-5, ""));
    let summary = ok(result);
    let odb = Odb::open(&summary.odb).unwrap();
    let n = last_history(&odb, "CFORCE3@BOTTOMS-ROAD");
    let t = last_history(&odb, "CFORCE1@BOTTOMS-ROAD");
    let area = last_history(&odb, "CAREA@BOTTOMS-ROAD");
    eprintln!(
        "stick: N = {n:.5}, T = {t:.6}, λ s A = {:.6}",
        1e4 * 1e-5 * area
    );
    assert!(t.abs() < 0.3 * n.abs());
    // The block is elastic too: the slip splits between the stick spring and the block's
    // shear; the stick spring takes most of it (λ A = 1e4 against the block's G A/h ≈ 38).
    assert!(t.abs() <= 1e4 * 1e-5 * area * 1.0001 && t.abs() > 0.0);
}

/// A rubber cube (4 × 4 × 4 C3D8, edge 10 mm, neo-Hookean C10 = 0.5 MPa, D1 = 0.02,
/// ρ = 1.1e-9 t/mm³, `material` adds to it) `gap` mm above a rigid plane, moving down at
/// 1000 mm/s; velocities V in the last frame.
fn drop_deck(procedure: &str, material: &str, gap: f64) -> String {
    let xs: Vec<f64> = (0..=4).map(|i| 2.5 * i as f64).collect();
    let zs: Vec<f64> = (0..=4).map(|i| gap + 2.5 * i as f64).collect();
    format!(
        "*HEADING\ndrop test\n{}\
         *NODE, NSET=REF\n1000, 0., 0., -1.\n\
         *MATERIAL, NAME=RUBBER\n*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n{material}*DENSITY\n1.1e-9\n\
         *SOLID SECTION, ELSET=EALL, MATERIAL=RUBBER\n\
         *SURFACE, NAME=ROAD, TYPE=CYLINDER\n0., 0., 0., 1., 0., 0.\n0., -1., 0.\n\
         START, -100., 0.\nLINE, 100., 0.\n\
         *RIGID BODY, ANALYTICAL SURFACE=ROAD, REF NODE=1000\n\
         *SURFACE INTERACTION, NAME=SMOOTH\n*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=HARD\n\
         *CONTACT PAIR, INTERACTION=SMOOTH\nBOTTOMS, ROAD\n\
         *BOUNDARY\nREF, 1, 6\n\
         *INITIAL CONDITIONS, TYPE=VELOCITY\nALL, 3, -1000.\n\
         *STEP, NLGEOM=YES, INC=100000\n{procedure}\n\
         *OUTPUT, FIELD, NUMBER INTERVAL=1\n*NODE OUTPUT\nV\n\
         *OUTPUT, HISTORY, FREQUENCY=1\n*ENERGY OUTPUT\nALLKE, ALLSE, ETOTAL\n\
         *NODE OUTPUT, NSET=YLINE\nV3\n*END STEP\n",
        block(&xs, &xs, &zs)
    )
}

/// Bergström–Boyce hysteresis for the drop test: the unit cube's S = 1.6, m = 4, C = −1,
/// E = 0.01 (`decks/paper/unit_cube/parameters.inp`) with the creep rate A raised from
/// 0.556 to 1e5 so that network B relaxes within the 0.4 ms impact (with the paper's A the
/// creep strain of one impact is below 1e-6).
const DROP_HYSTERESIS: &str = "*HYSTERESIS\n1.6, 1.e5, 4., -1., 0.01\n";

/// What one drop run measured.
struct Drop {
    /// ALLKE at the start (the impact energy).
    impact: f64,
    /// ALLKE + ALLSE and ALLCD at the end.
    mechanical_end: f64,
    creep_end: f64,
    /// Mass-weighted mean V3 at the end (the rebound velocity of the block).
    rebound: f64,
}

/// Run one drop deck and check what every drop must show: the block reaches the plane, is
/// compressed, bounces and has left the plane at the end (CAREA = 0, V3 > 0), and ETOTAL
/// (with ALLCD in ALLIE) drifts by less than 1 % of the impact energy.
fn drop_test(name: &str, procedure: &str, material: &str, gap: f64) -> (Drop, Vec<String>) {
    let (_dir, result) = run_text(name, &drop_deck(procedure, material, gap));
    let summary = ok(result);
    let odb = Odb::open(&summary.odb).unwrap();
    let e = odb.energies().unwrap();
    let ke0 = e.energies[0].allke;
    let drift = e
        .energies
        .iter()
        .map(|x| (x.etotal - e.energies[0].etotal).abs())
        .fold(0.0, f64::max);
    let max_se = e.energies.iter().map(|x| x.allse).fold(0.0, f64::max);
    let last = e.energies.last().unwrap();
    let area = odb.history("CAREA@BOTTOMS-ROAD").unwrap().value;
    let touched = area.iter().any(|&a| a > 0.0);
    // Lumped masses of the uniform C3D8 grid: m_e/8 per element at a node, i.e. a weight of
    // ½ per coordinate on a face of the cube.
    let step = &odb.step_names().unwrap()[0];
    let frames = odb.frames(step).unwrap().len();
    let v = odb.nodal_field(step, NodalVariable::V, frames - 1).unwrap();
    let (mut mv, mut m) = (0.0, 0.0);
    for k in 0..5 {
        for j in 0..5 {
            for i in 0..5 {
                let w: f64 = [i, j, k]
                    .iter()
                    .map(|&c| if c == 0 || c == 4 { 0.5 } else { 1.0 })
                    .product();
                mv += w * v[i + 5 * (j + 5 * k)][2];
                m += w;
            }
        }
    }
    let run = Drop {
        impact: ke0,
        mechanical_end: last.allke + last.allse,
        creep_end: last.allcd,
        rebound: mv / m,
    };
    eprintln!(
        "{name}: KE0 = {ke0:.4e}, max ALLSE = {max_se:.4e}, final KE = {:.4e}, ALLSE = {:.4e}, ALLCD = {:.4e}, ETOTAL drift = {:.3} % of KE0, rebound V3 = {:.1}, final CAREA = {:.3}, {} increments",
        last.allke,
        last.allse,
        last.allcd,
        100.0 * drift / ke0,
        run.rebound,
        area.last().unwrap(),
        e.energies.len() - 1
    );
    let mut failures: Vec<String> = [
        (touched, "the block reaches the plane"),
        (max_se > 0.2 * ke0, "the impact compresses the block"),
        (*area.last().unwrap() == 0.0, "the block has left the plane"),
        (
            drift < 0.01 * ke0,
            "ETOTAL drift below 1 % of the impact energy",
        ),
        (run.rebound > 0.0, "the block moves up after the bounce"),
    ]
    .into_iter()
    .filter(|(ok, _)| !ok)
    .map(|(_, what)| format!("{name}: {what}"))
    .collect();
    if let Ok(v) = odb.history("V3@node:101").map(|h| *h.value.last().unwrap()) {
        if v <= 0.0 {
            failures.push(format!("{name}: the top moves up after the bounce ({v})"));
        }
    }
    (run, failures)
}

/// With and without hysteresis in one procedure: both runs keep the energy balance
/// ([`drop_test`]); the elastic block leaves with most of the impact energy (ALLKE + ALLSE
/// within 1 % of it); with hysteresis ALLCD is more than 10 % of the impact energy, the
/// mechanical energy left is the impact energy less ALLCD within 1 % of the impact energy,
/// and the rebound velocity is lower than the elastic block's.
fn drop_with_and_without_hysteresis(name: &str, procedure: &str, gap: f64) {
    let (elastic, mut failures) = drop_test(name, procedure, "", gap);
    let hysteretic_name = format!("{name}_hysteresis");
    let (hysteretic, more) = drop_test(&hysteretic_name, procedure, DROP_HYSTERESIS, gap);
    failures.extend(more);
    let ke0 = elastic.impact;
    eprintln!(
        "{name}: rebound V3 {:.1} (elastic) vs {:.1} (hysteresis); ALLCD = {:.2} % of KE0, KE0 − (ALLKE + ALLSE) = {:.2} % of KE0",
        elastic.rebound,
        hysteretic.rebound,
        100.0 * hysteretic.creep_end / ke0,
        100.0 * (ke0 - hysteretic.mechanical_end) / ke0
    );
    let checks = [
        (
            (elastic.mechanical_end - ke0).abs() < 0.01 * ke0,
            "the elastic block keeps its energy",
        ),
        (
            hysteretic.creep_end > 0.1 * ke0,
            "hysteresis dissipates more than 10 % of the impact energy",
        ),
        (
            (ke0 - hysteretic.mechanical_end - hysteretic.creep_end).abs() < 0.01 * ke0,
            "ALLCD accounts for the energy the hysteretic block lost",
        ),
        (
            hysteretic.rebound < elastic.rebound,
            "the hysteretic block rebounds slower",
        ),
    ];
    failures.extend(
        checks
            .into_iter()
            .filter(|(ok, _)| !ok)
            .map(|(_, what)| format!("{name}: {what}")),
    );
    assert!(failures.is_empty(), "{failures:?}");
}

/// Requirement (drop test, explicit, with and without `*HYSTERESIS`): see
/// [`drop_with_and_without_hysteresis`].
#[test]
fn drop_test_energy_balance_explicit() {
    drop_with_and_without_hysteresis("drop_explicit", "*DYNAMIC, EXPLICIT\n, 1.2e-3", 0.5);
}

/// Requirement (drop test, implicit dynamic, trapezoidal HHT α = 0, with and without
/// `*HYSTERESIS`): see [`drop_with_and_without_hysteresis`]. Automatic incrementation
/// (initial and largest increment 5e-6) repeats the increments in which contact opens or
/// closes with an energy error above 1e-4 of the mechanical energy; with fixed increments
/// (DIRECT, 5e-6) the same drop drifts by 10 % (`docs/contact.md`). The model has contact,
/// so Abaqus's default application would be MODERATE DISSIPATION, whose aggressive
/// incrementation has no accuracy check: the deck asks for TRANSIENT FIDELITY.
#[test]
fn drop_test_energy_balance_implicit() {
    // A free flight has no force to scale the implicit convergence test by: start at the
    // plane (the first increment already touches it).
    drop_with_and_without_hysteresis(
        "drop_implicit",
        "*DYNAMIC, APPLICATION=TRANSIENT FIDELITY, ALPHA=0.\n5e-6, 5e-4, 1e-10, 5e-6",
        0.002,
    );
}

/// Requirement (diagnostics): a master surface that is not an analytical rigid surface, an
/// analytical surface without a rigid body, and a prescribed rotation of the reference node
/// are refused with "not supported yet" / a named error before anything runs.
#[test]
fn unsupported_contact_is_refused() {
    let base = friction_deck(0.2, "");
    let deformable = base.replace("BOTTOMS, ROAD", "BOTTOMS, TOPS");
    let (_dir, result) = run_text("deformable_master", &deformable);
    let d = failed(result);
    assert!(d.iter().any(|m| m.contains("deformable master")), "{d:?}");
    let no_body = base.replace("*RIGID BODY, ANALYTICAL SURFACE=ROAD, REF NODE=1000\n", "");
    let (_dir, result) = run_text("no_body", &no_body);
    let d = failed(result);
    assert!(
        d.iter().any(|m| m.contains("rigid_surface_without_body")),
        "{d:?}"
    );
    let accelerated = base.replace(
        "*BOUNDARY\nREF, 1, 1, 0.2",
        "*BOUNDARY\nREF, 1, 1, 0.2\n*BOUNDARY, TYPE=ACCELERATION\nREF, 6, 6, 0.1",
    );
    let (_dir, result) = run_text("accelerated", &accelerated);
    let d = failed(result);
    assert!(d.iter().any(|m| m.contains("rotation (dof 6)")), "{d:?}");
    let free = base.replace("REF, 1, 6\n", "REF, 1, 3\n");
    let (_dir, result) = run_text("free_rotation", &free);
    let d = failed(result);
    assert!(d.iter().any(|m| m.contains("free rotations")), "{d:?}");
}

/// A 4 × 2 × 4 C3D8 rubber block (1 × 0.5 × 1, neo-Hooke μ = 1, ν = 0.3, ρ = 0.01: its
/// vertical period, 0.2, is short against the press) on top of a drum of radius `r`
/// (`*SURFACE, TYPE=CYLINDER`, a 90° CIRCL arc about the z axis; reference node at the
/// centre), its top face tied to a hub. Step 1 (explicit) presses the hub down by 0.01
/// (SMOOTH STEP over 1 of 2); step 2 spins the drum up to `omega` about z (`*BOUNDARY,
/// TYPE=VELOCITY` on dof 6 of the drum's reference node, a SMOOTH STEP over 0.5) for
/// `period`, with the hub's dof 1 free (`hold`: held). Friction μ = `mu`, stick slope and
/// penalty 100.
fn drum_deck(r: f64, omega: f64, mu: f64, hold: bool, period: f64) -> String {
    let (nx, ny, nz) = (4, 2, 4);
    let id = |i: usize, j: usize, k: usize| 1 + i + (nx + 1) * (j + (ny + 1) * k);
    let mut s = String::from("*HEADING\nblock on a spinning drum\n*NODE, NSET=ALL\n");
    for k in 0..=nz {
        for j in 0..=ny {
            for i in 0..=nx {
                s += &format!(
                    "{}, {}, {}, {}\n",
                    id(i, j, k),
                    -0.5 + i as f64 / nx as f64,
                    r + 0.5 * j as f64 / ny as f64,
                    -0.5 + k as f64 / nz as f64
                );
            }
        }
    }
    s += "*ELEMENT, TYPE=C3D8, ELSET=EALL\n";
    s += &common::brick_elements(nx, ny, nz);
    // The elements on y = 0 (numbered as brick_elements does).
    let bottom: Vec<usize> = (0..nz)
        .flat_map(|k| (0..nx).map(move |i| 1 + i + nx * ny * k))
        .collect();
    s += "*NSET, NSET=TOP\n";
    for k in 0..=nz {
        for i in 0..=nx {
            s += &format!("{},\n", id(i, ny, k));
        }
    }
    s += "*ELSET, ELSET=BOTTOM\n";
    for e in bottom {
        s += &format!("{e},\n");
    }
    let c = r * 0.5f64.sqrt();
    // Face S3 (nodes 1, 2, 6, 5) is the y = min face.
    s + &format!(
        "*SURFACE, NAME=BASE, TYPE=ELEMENT\nBOTTOM, S3\n\
         *MATERIAL, NAME=RUBBER\n*HYPERELASTIC, NEO HOOKE\n0.5, 0.923076923\n*DENSITY\n0.01\n\
         *SOLID SECTION, ELSET=EALL, MATERIAL=RUBBER\n\
         *NODE, NSET=HUB\n10000, 0., {}, 0.\n*NODE, NSET=DRUMREF\n10001, 0., 0., 0.\n\
         *RIGID BODY, REF NODE=10000, TIE NSET=TOP\n\
         *SURFACE, NAME=DRUM, TYPE=CYLINDER\n0., 0., 0., 1., 0., 0.\n0., 0., 1.\n\
         START, {}, {c}\nCIRCL, {c}, {c}, 0., 0.\n\
         *RIGID BODY, ANALYTICAL SURFACE=DRUM, REF NODE=10001\n\
         *SURFACE INTERACTION, NAME=GRIP\n*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR\n100.\n\
         *FRICTION\n{mu}, 100.\n\
         *CONTACT PAIR, INTERACTION=GRIP, TYPE=NODE TO SURFACE\nBASE, DRUM\n\
         *AMPLITUDE, NAME=PRESS, DEFINITION=SMOOTH STEP\n0., 0., 1., 1.\n\
         *AMPLITUDE, NAME=SPIN, DEFINITION=SMOOTH STEP, TIME=TOTAL TIME\n2., 0., 2.5, 1.\n\
         *BOUNDARY\nDRUMREF, 1, 6\nHUB, 3, 6\nHUB, 1, 1\n\
         *STEP, NLGEOM\n*DYNAMIC, EXPLICIT\n, 2.\n*BOUNDARY, AMPLITUDE=PRESS\nHUB, 2, 2, -0.01\n*END STEP\n\
         *STEP, NLGEOM\n*DYNAMIC, EXPLICIT\n, {period}\n\
         *BOUNDARY, OP=NEW\nDRUMREF, 1, 5\nHUB, 2, 2, -0.01\nHUB, 3, 6\n{}\
         *BOUNDARY, TYPE=VELOCITY, AMPLITUDE=SPIN\nDRUMREF, 6, 6, {omega}\n\
         *OUTPUT, HISTORY, FREQUENCY=1\n*NODE OUTPUT, NSET=HUB\nU1, V1, RF1, RF2\n\
         *CONTACT OUTPUT\nCFORCE\n*ENERGY OUTPUT\nALLKE, ALLSE, ALLWK, ETOTAL, ALLFD\n*END STEP\n",
        r + 0.5,
        -c,
        if hold { "HUB, 1, 1\n" } else { "" }
    )
}

/// Requirement (rotating analytical surfaces): a rubber block pressed with friction μ = 0.5
/// onto a drum of radius 1000 (a `TYPE=CYLINDER` arc about z; the block's travel of 1 then
/// lowers the surface under it by 5e-4, against the press of 0.01) whose reference node
/// spins at ω = −5e-4 by `*BOUNDARY, TYPE=VELOCITY` on dof 6 (surface speed −ω R = 0.5
/// along +x at the top), for 2 s:
/// - block free along x (its top tied to a hub whose dof 1 is free): the drum drags it
///   along, and after the slip of the start it sticks and moves at the drum's surface speed
///   (the hub's mean V1 over the last second within 2 % of −ω R);
/// - block held: the drum slides under it and the friction force is μ N: |CFORCE1|/|CFORCE2|
///   never exceeds μ and its median over the last second is within 2 % of μ (measured
///   −0.8 %: the undamped block vibrates under the sliding friction, its normal force
///   swinging by ±30 %, and the nodes' own vibration turns their slip direction off x or
///   stops it for a moment, which pulls the ratio below μ at some samples and the mean
///   ratio down by 4 %), the block pushing the drum against its motion, and the held hub's
///   mean RF1 (the force holding the block) equal to the mean CFORCE1 within 3 % (measured
///   1.8 %: the vibrating block's own inertia);
/// - energy: ETOTAL, with the drive's work through the contact forces in ALLWK, stays
///   within 1 % of ALLWK (a surface that did not turn would leave the block at rest and
///   CFORCE1 at zero).
#[test]
fn spinning_drum_drags_a_block_at_its_surface_speed() {
    let (r, omega, mu) = (1000.0, -5e-4, 0.5);
    let surface_speed = -omega * r;
    let (_dir, result) = run_text("drum_stick", &drum_deck(r, omega, mu, false, 2.0));
    let summary = ok(result);
    let odb = Odb::open(&summary.odb).unwrap();
    let v1 = odb.history("V1@HUB").unwrap();
    let end = *v1.total_time.last().unwrap();
    let tail: Vec<f64> = v1
        .total_time
        .iter()
        .zip(&v1.value)
        .filter(|(&t, _)| t >= end - 1.0)
        .map(|(_, &v)| v)
        .collect();
    let speed = tail.iter().sum::<f64>() / tail.len() as f64;
    let energies = odb.energies().unwrap();
    let last = energies.energies.last().unwrap();
    eprintln!(
        "drum, block free: V1 {speed:.5e} over the last second (drum surface {surface_speed:.5e}, {:+.2} %), ALLWK {:.4e}, ETOTAL {:.3e}",
        100.0 * (speed / surface_speed - 1.0),
        last.allwk,
        last.etotal
    );
    assert!(
        (speed / surface_speed - 1.0).abs() < 0.02,
        "block speed {speed} vs drum surface {surface_speed}"
    );
    assert!(
        last.etotal.abs() < 0.01 * last.allwk.abs(),
        "ETOTAL {} of ALLWK {}",
        last.etotal,
        last.allwk
    );

    let (_dir, result) = run_text("drum_slide", &drum_deck(r, omega, mu, true, 2.0));
    let summary = ok(result);
    let odb = Odb::open(&summary.odb).unwrap();
    let last_second = |name: &str| -> Vec<f64> {
        let h = odb.history(name).unwrap();
        let end = *h.total_time.last().unwrap();
        h.total_time
            .iter()
            .zip(&h.value)
            .filter(|(&t, _)| t >= end - 1.0)
            .map(|(_, &v)| v)
            .collect()
    };
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (c1, c2) = (
        last_second("CFORCE1@BASE-DRUM"),
        last_second("CFORCE2@BASE-DRUM"),
    );
    let mut ratios: Vec<f64> = c1.iter().zip(&c2).map(|(a, b)| (a / b).abs()).collect();
    ratios.sort_by(f64::total_cmp);
    let median = ratios[ratios.len() / 2];
    let (f1, f2) = (mean(&c1), mean(&c2));
    let rf1 = mean(&last_second("RF1@HUB"));
    let energies = odb.energies().unwrap();
    let last = energies.energies.last().unwrap();
    eprintln!(
        "drum, block held: median |CFORCE1/CFORCE2| {median:.5} (μ = {mu}, {:+.3} %), mean CFORCE1 {f1:.5e}, μ × mean CFORCE2 {:.5e} ({:+.2} %), hub RF1 {rf1:.5e}, ALLFD {:.4e}, ALLWK {:.4e}, ETOTAL {:.3e}",
        100.0 * (median / mu - 1.0),
        mu * f2.abs(),
        100.0 * (f1.abs() / (mu * f2.abs()) - 1.0),
        last_history(&odb, "ALLFD@ASSEMBLY"),
        last.allwk,
        last.etotal
    );
    // The drum drags the block along +x, so the block pushes the drum along −x.
    assert!(
        f1 < 0.0,
        "the friction drags the block along +x: CFORCE1 {f1}"
    );
    assert!(
        (median / mu - 1.0).abs() < 0.02,
        "|CFORCE1/CFORCE2| median {median} vs μ {mu}"
    );
    assert!(
        *ratios.last().unwrap() <= mu * (1.0 + 1e-9),
        "friction above μN: {}",
        ratios.last().unwrap()
    );
    assert!(
        (rf1 - f1).abs() < 0.03 * f1.abs(),
        "RF1 {rf1} against CFORCE1 {f1}"
    );
    assert!(
        last.etotal.abs() < 0.01 * last.allwk.abs(),
        "ETOTAL {} of ALLWK {}",
        last.etotal,
        last.allwk
    );
}

/// A 4 × 1 × 4 C3D8 block (x ∈ [−½, ½], y ∈ [0, ½], z ∈ [0, 1]; E = 100, ν = 0) on a
/// frictionless rigid plane through the origin (TYPE=CYLINDER, profile `profile`, linear
/// pressure-overclosure k = 1e5), reference node 1000 at the origin; step 1 presses the
/// clamped top down by 0.01, step 2 applies the `*BOUNDARY` lines `turn` (none: held).
/// `procedure` is the steps' procedure line and data.
fn tilt_deck(profile: &str, turn: &str, procedure: &str) -> String {
    let xs = [-0.5, -0.25, 0.0, 0.25, 0.5];
    let zs = [0.0, 0.25, 0.5, 0.75, 1.0];
    format!(
        "*HEADING\ntilted plane\n{}\
         *NODE, NSET=REF\n1000, 0., 0., 0.\n\
         *MATERIAL, NAME=BLOCK\n*ELASTIC\n100., 0.\n*DENSITY\n1e-6\n\
         *SOLID SECTION, ELSET=EALL, MATERIAL=BLOCK\n\
         *SURFACE, NAME=ROAD, TYPE=CYLINDER\n0., 0., 0., 1., 0., 0.\n0., -1., 0.\n{profile}\
         *RIGID BODY, ANALYTICAL SURFACE=ROAD, REF NODE=1000\n\
         *SURFACE INTERACTION, NAME=SMOOTH\n*SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=LINEAR\n1.e5\n\
         *CONTACT PAIR, INTERACTION=SMOOTH, TYPE=NODE TO SURFACE\nBOTTOMS, ROAD\n\
         *BOUNDARY\nZMAX, 1, 2\nREF, 1, 6\n\
         *STEP, AMPLITUDE=RAMP\n{procedure}\n*BOUNDARY\nZMAX, 3, 3, -0.01\n\
         *OUTPUT, FIELD\n*NODE OUTPUT\nU, RF\n\
         *OUTPUT, HISTORY\n*CONTACT OUTPUT\nCFORCE\n*NODE OUTPUT, NSET=REF\nUR2, RM2, VR2\n*ENERGY OUTPUT\n*END STEP\n\
         *STEP, AMPLITUDE=RAMP\n{procedure}\n{turn}*END STEP\n",
        block(&xs, &[0.0, 0.5], &zs)
    )
}

/// Reactions of a tilt run at its last frame: RF3 summed over the top and their moment
/// about the y axis through the origin, M_y = Σ (z RF1 − x RF3) at the current positions;
/// CFORCE3 of the pair.
fn tilt_reactions(odb: &Odb) -> (f64, f64, f64) {
    let steps = odb.step_names().unwrap();
    let step = steps.last().unwrap();
    let frames = odb.frames(step).unwrap().len();
    let rf = odb
        .nodal_field(step, NodalVariable::RF, frames - 1)
        .unwrap();
    let u = odb.nodal_field(step, NodalVariable::U, frames - 1).unwrap();
    let (mut force, mut moment) = (0.0, 0.0);
    // Top nodes: labels 1 + i + 5 (j + 2·4), i.e. dense indices 40..50, at x = −½ + i/4,
    // z = 1 (reference).
    for j in 0..2 {
        for i in 0..5 {
            let n = i + 5 * (j + 2 * 4);
            let (x, z) = (-0.5 + 0.25 * i as f64 + u[n][0], 1.0 + u[n][2]);
            force += rf[n][2];
            moment += z * rf[n][0] - x * rf[n][2];
        }
    }
    (force, moment, last_history(odb, "CFORCE3@BOTTOMS-ROAD"))
}

/// Requirement (issue 7, turning rigid surfaces in implicit steps): a plane turned about
/// its reference node by a prescribed rotation (dof 5, 0.01 rad, `*STATIC`) carries the
/// block as the same plane defined tilted from the start: top reaction, its moment and
/// CFORCE agree within 1e-6 (the turned pose is data of the
/// increment, so the contact linearisation is the fixed surface's turned by R); the
/// moment is the column closed form M = φ I/(H/E + 1/k) (I = W L³/12, ν = 0) within 12 %
/// (measured +9.0 %, the mesh's shear), the force E A δ/(H + E/k) within 0.5 % (+0.47 %).
#[test]
fn turned_plane_in_implicit_steps_equals_the_tilted_plane() {
    let phi: f64 = 0.01;
    let flat = "START, -10., 0.\nLINE, 10., 0.\n";
    let (c, s) = (phi.cos(), phi.sin());
    let tilted = format!(
        "START, {}, {}\nLINE, {}, {}\n",
        -10.0 * c,
        10.0 * s,
        10.0 * c,
        -10.0 * s
    );
    let turn = format!("*BOUNDARY\nREF, 5, 5, {phi}\n");
    let statics = "*STATIC\n0.25, 1.";
    let (_d, turned) = run_text("turned", &tilt_deck(flat, &turn, statics));
    let turned = Odb::open(&ok(turned).odb).unwrap();
    let (_d, fixed) = run_text("tilted", &tilt_deck(&tilted, "", statics));
    let fixed = Odb::open(&ok(fixed).odb).unwrap();
    let a = tilt_reactions(&turned);
    let b = tilt_reactions(&fixed);
    // E = 100, A = ½, H = 1, k = 1e5, δ = 0.01; I = ½ · 1³/12.
    let compliance = 1.0 / 100.0 + 1.0 / 1e5;
    let force = 0.5 * 0.01 / compliance;
    let moment = phi * (0.5 / 12.0) / compliance;
    eprintln!(
        "turned plane: RF3 {:.8e} M_y {:.8e} CFORCE3 {:.8e}; tilted: {:.8e} {:.8e} {:.8e}; closed form F {force:.6e} M {moment:.6e}",
        a.0, a.1, a.2, b.0, b.1, b.2
    );
    for (x, y) in [(a.0, b.0), (a.1, b.1), (a.2, b.2)] {
        assert!((x - y).abs() < 1e-6 * b.0.abs(), "{x} vs {y}");
    }
    assert!(
        (a.0.abs() - force).abs() < 5e-3 * force,
        "{} vs {force}",
        a.0
    );
    // The mesh is stiffer in the tilt than the column (+9.0 %): C3D8 carry the quadratic
    // u_x that frees the column of shear only piecewise (the tilted plane gives the same).
    assert!(
        (a.1.abs() - moment).abs() < 0.12 * moment,
        "{} vs {moment}",
        a.1
    );
    assert!(a.1.abs() > 0.5 * moment, "the plane turned");
}

/// Requirement (issue 7, turning rigid surfaces in implicit steps): the turned plane's
/// reference node reports UR2 = φ, VR2 = φ / (step time) (the RAMP's rate) and a reaction
/// moment RM2 that balances the top's moment (1e-6, large displacements: both about the
/// current positions), and the same turn in a slow `*DYNAMIC` gives the static reactions
/// within 1e-3. The drive that turns the plane works through the contact forces: that work
/// is in ALLWK, so ETOTAL stays within 1e-3 of the turn's work in both procedures (without
/// it ETOTAL moved by the whole turn's work, ALLSE's change in the turn step).
#[test]
fn turned_plane_history_and_dynamic_step() {
    let phi: f64 = 0.01;
    let flat = "START, -10., 0.\nLINE, 10., 0.\n";
    let turn = format!("*BOUNDARY\nREF, 5, 5, {phi}\n");
    // Large displacements: RM is taken about the current positions, where a NLGEOM=NO
    // step balances moments in the reference configuration (the bottom slides by H φ / 2).
    let nlgeom =
        |deck: String| deck.replace("*STEP, AMPLITUDE=RAMP", "*STEP, AMPLITUDE=RAMP, NLGEOM");
    let (_d, turned) = run_text(
        "turned",
        &nlgeom(tilt_deck(flat, &turn, "*STATIC\n0.25, 1.")),
    );
    let turned = Odb::open(&ok(turned).odb).unwrap();
    let a = tilt_reactions(&turned);
    assert!((last_history(&turned, "UR2@REF") - phi).abs() < 1e-15);
    let vr = last_history(&turned, "VR2@REF");
    assert!((vr - phi).abs() < 1e-9 * phi, "VR2 {vr} vs {phi}");
    turn_energy_balance(&turned, "*STATIC");
    let rm = last_history(&turned, "RM2@REF");
    assert!(
        (rm + a.1).abs() < 1e-6 * a.1.abs(),
        "RM2 {rm} vs top {}",
        a.1
    );
    // *DYNAMIC, slow (the block's vertical period is ~1e-4 against a step of 1).
    let (_d, dynamic) = run_text(
        "turned_dynamic",
        &nlgeom(tilt_deck(flat, &turn, "*DYNAMIC\n0.25, 1.")),
    );
    let dynamic = Odb::open(&ok(dynamic).odb).unwrap();
    let d = tilt_reactions(&dynamic);
    assert!((d.0 - a.0).abs() < 1e-3 * a.0.abs(), "{} vs {}", d.0, a.0);
    assert!((d.1 - a.1).abs() < 1e-3 * a.1.abs(), "{} vs {}", d.1, a.1);
    turn_energy_balance(&dynamic, "*DYNAMIC");
}

/// ETOTAL over the turn step of a tilt run against the work the turn puts in (the change of
/// ALLWK over that step).
fn turn_energy_balance(odb: &Odb, what: &str) {
    let series = odb.energies().unwrap();
    let t = &series.total_time;
    let wk: Vec<f64> = series.energies.iter().map(|e| e.allwk).collect();
    let etotal: Vec<f64> = series.energies.iter().map(|e| e.etotal).collect();
    let allse: Vec<f64> = series.energies.iter().map(|e| e.allse).collect();
    // The turn step starts at total time 1.
    let start = t.partition_point(|&x| x < 1.0 - 1e-9).min(t.len() - 1);
    let turn_work = wk[wk.len() - 1] - wk[start];
    let drift = etotal
        .iter()
        .skip(start)
        .map(|e| (e - etotal[start]).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "{what} turn: ALLWK {:.6e} -> {:.6e} (turn {turn_work:.6e}), ALLSE {:.6e} -> {:.6e}, ETOTAL drift {drift:.3e}",
        wk[start],
        wk[wk.len() - 1],
        allse[start],
        allse[allse.len() - 1]
    );
    assert!(
        turn_work.abs() > 1e-3 * allse[start].abs(),
        "{what}: the turn did no work"
    );
    assert!(
        drift < 1e-3 * turn_work.abs(),
        "{what}: ETOTAL drifts by {drift} over the turn (work {turn_work})"
    );
}

/// The exponential pressure-overclosure law of Abaqus ("Contact pressure-overclosure
/// relationships", *SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=EXPONENTIAL): with x = h/c₀ + 1,
/// p = p₀/(e − 1) · x (eˣ − 1) for h > −c₀, 0 below (h the overclosure, −c₀ the clearance
/// at which pressure starts).
fn exponential_pressure(h: f64, c0: f64, p0: f64) -> f64 {
    let x = h / c0 + 1.0;
    if x <= 0.0 {
        0.0
    } else {
        p0 / (std::f64::consts::E - 1.0) * x * (x.exp() - 1.0)
    }
}

/// One C3D8 unit cube (E = 100, ν = 0: a uniform uniaxial column) whose bottom starts 0.02
/// above the plane z = 0, its top lowered by 0.04 against the exponential law c₀ = 0.01,
/// p₀ = 1: contact starts at a gap of 0.01 and ends at an overclosure of about 0.0015.
fn exponential_deck(procedure: &str, material: &str, amplitude: &str, output: &str) -> String {
    format!(
        "*HEADING\nexponential pressure-overclosure\n{}\
         *NODE, NSET=REF\n1000, 0., 0., -1.\n\
         *MATERIAL, NAME=BLOCK\n*ELASTIC\n100., 0.\n{material}\
         *SOLID SECTION, ELSET=EALL, MATERIAL=BLOCK\n\
         *SURFACE, NAME=ROAD, TYPE=CYLINDER\n0., 0., 0., 1., 0., 0.\n0., -1., 0.\n\
         START, -10., 0.\nLINE, 10., 0.\n\
         *RIGID BODY, ANALYTICAL SURFACE=ROAD, REF NODE=1000\n\
         *SURFACE INTERACTION, NAME=SOFT\n\
         *SURFACE BEHAVIOR, PRESSURE-OVERCLOSURE=EXPONENTIAL\n0.01, 1.\n\
         *CONTACT PAIR, INTERACTION=SOFT\nBOTTOMS, ROAD\n\
         *BOUNDARY\nZMAX, 1, 2\nREF, 1, 6\n{amplitude}\
         *STEP\n{procedure}\n*BOUNDARY{}\nZMAX, 3, 3, -0.04\n{output}\
         *NODE OUTPUT\nU\n*CONTACT OUTPUT\nCSTRESS\n*END STEP\n",
        common_block(),
        if amplitude.is_empty() {
            ""
        } else {
            ", AMPLITUDE=PRESS"
        }
    )
}

fn common_block() -> String {
    block(&[0.0, 1.0], &[0.0, 1.0], &[0.02, 1.02])
}

/// Per field frame: (overclosure h of the bottom nodes, their CPRESS, the column's stress
/// E (u_bottom − u_top)/L): nodes 1-4 are the bottom, 5-8 the top.
fn exponential_frames(odb: &Odb) -> Vec<(Vec<f64>, Vec<f64>, f64)> {
    let step = &odb.step_names().unwrap()[0];
    let frames = odb.frames(step).unwrap().len();
    (0..frames)
        .map(|frame| {
            let u = odb.nodal_field(step, NodalVariable::U, frame).unwrap();
            let cstress = odb
                .nodal_field(step, NodalVariable::CSTRESS, frame)
                .unwrap();
            let h: Vec<f64> = (0..4).map(|n| -(0.02 + u[n][2])).collect();
            let p: Vec<f64> = (0..4).map(|n| cstress[n][0]).collect();
            let column = 100.0 * (u[0][2] - u[4][2]);
            (h, p, column)
        })
        .collect()
}

/// Requirement (exponential pressure-overclosure, implicit): a column pressed onto a rigid
/// plane through the soft law carries at every frame, at each bottom node, the pressure of
/// the closed form p(h) at that node's overclosure (to 1e-9 of p₀), also at positive gaps
/// (−c₀ < h < 0, pressure before touching), and that pressure is the column's stress E ε
/// (equilibrium, to 1e-3 of p₀: 1.4e-4 relative measured, the Newton stopping point at
/// R_n = 5e-3 of q̃).
#[test]
fn exponential_pressure_overclosure_static() {
    let deck = exponential_deck("*STATIC\n0.1, 1.", "", "", "*OUTPUT, FIELD\n");
    let (_dir, result) = run_text("exponential_static", &deck);
    let odb = Odb::open(&ok(result).odb).unwrap();
    let frames = exponential_frames(&odb);
    let (mut open_with_pressure, mut overclosed) = (0, 0);
    for (h, p, column) in &frames {
        for (h, p) in h.iter().zip(p) {
            let expected = exponential_pressure(*h, 0.01, 1.0);
            assert!(
                (p - expected).abs() < 1e-9,
                "h {h}: CPRESS {p} against {expected}"
            );
            assert!((p - column).abs() < 1e-3, "CPRESS {p} against E ε {column}");
            if *h < 0.0 && *p > 1e-3 {
                open_with_pressure += 1;
            }
            if *h > 0.0 {
                overclosed += 1;
            }
        }
    }
    let (h, p, _) = frames.last().unwrap();
    eprintln!("exponential, static: last h {:.5e}, p {:.5e}", h[0], p[0]);
    assert!(open_with_pressure >= 4 && overclosed >= 4, "{frames:?}");
}

/// Requirement (exponential pressure-overclosure, explicit): the same column pressed
/// slowly (smooth step over 2 s, about 600 increments) in `*DYNAMIC, EXPLICIT`: the pressure
/// at each bottom node equals p(h) at its overclosure at every frame (to 1e-9 of p₀), through
/// open frames with pressure and overclosed ones. (The end state is not compared with the
/// static run: explicit is finite-strain, so the column's stress is not E Δu/L; measured
/// h = 2.279e-3 against 2.375e-3 static, p − E Δu/L = −2.7 % whether damped or not.)
#[test]
fn exponential_pressure_overclosure_explicit() {
    let amplitude = "*AMPLITUDE, NAME=PRESS, DEFINITION=SMOOTH STEP\n0., 0., 2., 1.\n";
    let deck = exponential_deck(
        "*DYNAMIC, EXPLICIT\n, 2.",
        "*DENSITY\n1.e-3\n",
        amplitude,
        "*OUTPUT, FIELD, NUMBER INTERVAL=20\n",
    );
    let (_dir, result) = run_text("exponential_explicit", &deck);
    let odb = Odb::open(&ok(result).odb).unwrap();
    let frames = exponential_frames(&odb);
    assert!(frames.len() >= 20);
    let (mut open_with_pressure, mut overclosed) = (0, 0);
    for (h, p, _) in &frames {
        for (h, p) in h.iter().zip(p) {
            let expected = exponential_pressure(*h, 0.01, 1.0);
            assert!(
                (p - expected).abs() < 1e-9,
                "h {h}: CPRESS {p} against {expected}"
            );
            if *h < 0.0 && *p > 1e-3 {
                open_with_pressure += 1;
            }
            if *h > 0.0 {
                overclosed += 1;
            }
        }
    }
    let (h, p, column) = frames.last().unwrap();
    eprintln!(
        "exponential, explicit: last h {:.5e}, p {:.5e}, E Δu/L {column:.5e}",
        h[0], p[0]
    );
    assert!(open_with_pressure >= 4 && overclosed >= 4);
}

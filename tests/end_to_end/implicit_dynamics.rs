//! End-to-end tests of `*DYNAMIC` (implicit, HHT): decks run through the library, results
//! read back from the ODB and compared with closed-form solutions and with the theoretical
//! amplification of the HHT integrator.

use crate::common;
use common::run_text;
use nalgebra::Matrix3;
use tread::output::Odb;

const STIFFNESS: f64 = 100.0;
const MASS: f64 = 1.0;
const FORCE: f64 = 1.0;

/// A mass on a spring to ground (ω = 10), hit by a suddenly applied force: u = F/k (1 − cos ωt).
fn oscillator_deck(procedure_line: &str, dt: f64, period: f64) -> String {
    format!(
        "*NODE\n1, 0., 0., 0.\n\
         *ELEMENT, TYPE=SPRING1, ELSET=SPRING\n1, 1\n\
         *ELEMENT, TYPE=MASS, ELSET=POINT\n2, 1\n\
         *SPRING, ELSET=SPRING\n1\n{STIFFNESS}\n*MASS, ELSET=POINT\n{MASS}\n\
         *NSET, NSET=M\n1\n\
         *STEP, INC=100000\n{procedure_line}\n{dt}, {period}\n\
         *CLOAD\nM, 1, {FORCE}\n\
         *OUTPUT, FIELD, FREQUENCY=1000000\n*NODE OUTPUT\nU\n\
         *OUTPUT, HISTORY\n*NODE OUTPUT, NSET=M\nU1, V1, A1\n*END STEP\n"
    )
}

/// (u, v) histories of the oscillator.
fn oscillator(procedure_line: &str, dt: f64, period: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let (_dir, result) = run_text("oscillator", &oscillator_deck(procedure_line, dt, period));
    let summary = result.unwrap_or_else(|f| panic!("{:?}", f.diagnostics));
    let odb = Odb::open(&summary.odb).unwrap();
    let u = odb.history("U1@M").unwrap();
    let v = odb.history("V1@M").unwrap();
    let a = odb.history("A1@M").unwrap();
    assert_eq!(u.value.len(), v.value.len());
    (u.value, v.value, a.value)
}

/// Requirement (issue 4): HHT with α = 0 conserves the energy of an undamped linear
/// oscillator: drift < 0.1 % over 100 periods; and the response is the closed form.
#[test]
fn hht_without_dissipation_conserves_energy() {
    let omega = (STIFFNESS / MASS).sqrt();
    let period = 2.0 * std::f64::consts::PI / omega;
    let dt = period / 40.0;
    let (u, v, a) = oscillator("*DYNAMIC, ALPHA=0., DIRECT", dt, 100.0 * period);
    let static_deflection = FORCE / STIFFNESS;
    // Energy of the oscillation about the static deflection.
    let energy =
        |i: usize| 0.5 * MASS * v[i] * v[i] + 0.5 * STIFFNESS * (u[i] - static_deflection).powi(2);
    let e0 = 0.5 * STIFFNESS * static_deflection * static_deflection;
    let drift = (1..u.len())
        .map(|i| (energy(i) - e0).abs() / e0)
        .fold(0.0, f64::max);
    assert!(drift < 1e-3, "energy drift {drift:e}");
    // INITIAL=YES: a₀ = F/m.
    assert!((a[0] - FORCE / MASS).abs() < 1e-9, "a0 = {}", a[0]);
    // Early response against u = F/k (1 − cos ω_h t), ω_h the trapezoidal rule's frequency
    // (period elongation: tan(ω_h Δt/2) = ω Δt/2).
    let omega_h = 2.0 / dt * (omega * dt / 2.0).atan();
    for (i, ui) in u.iter().enumerate().take(80) {
        let t = i as f64 * dt;
        let exact = static_deflection * (1.0 - (omega_h * t).cos());
        assert!(
            (ui - exact).abs() < 1e-6 * static_deflection.max(1.0),
            "step {i}: {ui} vs {exact}"
        );
    }
}

/// Spectral radius of the HHT amplification matrix for an undamped oscillator at ω Δt.
fn hht_spectral_radius(alpha: f64, omega_dt: f64) -> f64 {
    let beta = (1.0 - alpha).powi(2) / 4.0;
    let gamma = 0.5 - alpha;
    let w2 = omega_dt * omega_dt;
    // Unknowns (x1, v1 Δt, a1 Δt²) from (x0, v0 Δt, a0 Δt²):
    // a1 + (1+α) w² x1 − α w² x0 = 0, x1 = x0 + v0 + (½−β) a0 + β a1, v1 = v0 + (1−γ) a0 + γ a1.
    let lhs = Matrix3::new(
        (1.0 + alpha) * w2,
        0.0,
        1.0,
        1.0,
        0.0,
        -beta,
        0.0,
        1.0,
        -gamma,
    );
    let rhs = Matrix3::new(
        alpha * w2,
        0.0,
        0.0,
        1.0,
        1.0,
        0.5 - beta,
        0.0,
        1.0,
        1.0 - gamma,
    );
    let amplification = lhs.try_inverse().unwrap() * rhs;
    amplification
        .complex_eigenvalues()
        .iter()
        .map(|l| l.norm())
        .fold(0.0, f64::max)
}

/// |λ| of the principal pair of a sampled free vibration y_n: least squares on
/// y_{n+2} = p y_{n+1} + q y_n gives q = −|λ|².
fn decay_per_step(y: &[f64]) -> f64 {
    let (mut s11, mut s12, mut s22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for w in y.windows(3) {
        let (x1, x2, t) = (w[1], w[0], w[2]);
        s11 += x1 * x1;
        s12 += x1 * x2;
        s22 += x2 * x2;
        b1 += x1 * t;
        b2 += x2 * t;
    }
    let det = s11 * s22 - s12 * s12;
    let q = (s11 * b2 - s12 * b1) / det;
    (-q).sqrt()
}

/// Requirement (issue 4): the numerical damping of HHT for α = −0.05 (TRANSIENT FIDELITY)
/// and α = −0.41421 (MODERATE DISSIPATION) matches the theoretical spectral radius.
#[test]
fn hht_numerical_damping_matches_the_spectral_radius() {
    let omega = (STIFFNESS / MASS).sqrt();
    for (line, alpha) in [
        ("*DYNAMIC, APPLICATION=TRANSIENT FIDELITY, DIRECT", -0.05),
        (
            "*DYNAMIC, APPLICATION=MODERATE DISSIPATION, DIRECT",
            -0.41421,
        ),
        ("*DYNAMIC, ALPHA=-0.2, DIRECT", -0.2),
    ] {
        for omega_dt in [0.5, 2.0] {
            let dt = omega_dt / omega;
            let (u, _, _) = oscillator(line, dt, 60.0 * dt);
            let y: Vec<f64> = u.iter().map(|ui| ui - FORCE / STIFFNESS).collect();
            // Skip the start, where the spurious root has not yet died out.
            let measured = decay_per_step(&y[10..]);
            let theory = hht_spectral_radius(alpha, omega_dt);
            eprintln!("{line}, ω Δt = {omega_dt}: measured {measured:.6}, theory {theory:.6}");
            assert!(
                (measured - theory).abs() < 1e-5,
                "{line}, ω Δt = {omega_dt}: measured {measured}, theory {theory}"
            );
            assert!(theory < 1.0);
        }
    }
    // Sanity of the theory itself: no dissipation at α = 0, and the classical limit
    // ρ∞ = (1 + α)/(1 − α) of HHT for α in [−⅓, 0].
    assert!((hht_spectral_radius(0.0, 1.0) - 1.0).abs() < 1e-12);
    let limit = hht_spectral_radius(-0.2, 1e5);
    assert!((limit - 0.8 / 1.2).abs() < 1e-3, "{limit}");
}

/// Requirement (issue 4, energies of HHT): the energy HHT's numerical damping removes is
/// accounted for. On the oscillator hit by the constant force F (fixed increments, from rest,
/// INITIAL=YES), for α = −0.05, −0.41421 at ω Δt = 0.5 and 2: ALLWK is the force's work F u
/// (the trapezoid rule is exact for a constant force: before ALLND, ALLWK also carried the
/// work of HHT's α-weighted equilibrium defect), and ALLND equals the mechanical energy the
/// run lost, F u − ½ m v² − ½ k u², from the U1/V1 history (1e-9 of F²/k), so ETOTAL = −ALLND;
/// with α = 0 both are round-off.
#[test]
fn hht_numerical_dissipation_is_the_lost_energy() {
    let omega = (STIFFNESS / MASS).sqrt();
    let scale = FORCE * FORCE / STIFFNESS;
    for (line, alpha) in [
        ("*DYNAMIC, ALPHA=0., DIRECT", 0.0),
        ("*DYNAMIC, APPLICATION=TRANSIENT FIDELITY, DIRECT", -0.05),
        (
            "*DYNAMIC, APPLICATION=MODERATE DISSIPATION, INITIAL=YES, DIRECT",
            -0.41421,
        ),
    ] {
        for omega_dt in [0.5, 2.0] {
            let dt = omega_dt / omega;
            let deck = oscillator_deck(line, dt, 40.0 * dt)
                .replace("U1, V1, A1\n", "U1, V1, A1\n*ENERGY OUTPUT\n");
            let (_dir, result) = run_text("oscillator_energy", &deck);
            let odb =
                Odb::open(&result.unwrap_or_else(|f| panic!("{:?}", f.diagnostics)).odb).unwrap();
            let u = odb.history("U1@M").unwrap().value;
            let v = odb.history("V1@M").unwrap().value;
            let numerical = odb.history("ALLND@ASSEMBLY").unwrap().value;
            let energies = odb.energies().unwrap().energies;
            assert_eq!(energies.len(), u.len());
            for (i, e) in energies.iter().enumerate() {
                let work = FORCE * u[i];
                let lost = work - 0.5 * MASS * v[i] * v[i] - 0.5 * STIFFNESS * u[i] * u[i];
                assert!(
                    (e.allwk - work).abs() < 1e-12 * scale,
                    "{line}, ω Δt = {omega_dt}, sample {i}: ALLWK {} vs F u {work}",
                    e.allwk
                );
                assert!(
                    (numerical[i] - lost).abs() < 1e-9 * scale,
                    "{line}, ω Δt = {omega_dt}, sample {i}: ALLND {} vs lost {lost}",
                    numerical[i]
                );
                assert!(
                    (e.etotal + numerical[i]).abs() < 1e-9 * scale,
                    "{line}, ω Δt = {omega_dt}, sample {i}: ETOTAL {} vs ALLND {}",
                    e.etotal,
                    numerical[i]
                );
            }
            let end = *numerical.last().unwrap();
            eprintln!("{line}, ω Δt = {omega_dt}: ALLND {end:.6e} (F²/k = {scale:e})");
            if alpha == 0.0 {
                assert!(end.abs() < 1e-12 * scale, "α = 0 dissipates {end}");
            } else {
                // Some of the oscillation's energy ½ F²/k is gone, and only some.
                assert!(end > 1e-4 * scale && end < 0.5 * scale, "ALLND {end}");
            }
        }
    }
}

/// Requirement: a dynamic step without *DENSITY on a continuum element is a diagnostic at the
/// material, not a panic.
#[test]
fn dynamic_step_without_density_is_a_diagnostic() {
    let deck = "*NODE\n1,0,0,0\n2,1,0,0\n3,1,1,0\n4,0,1,0\n5,0,0,1\n6,1,0,1\n7,1,1,1\n8,0,1,1\n\
                *ELEMENT, TYPE=C3D8, ELSET=E\n1, 1,2,3,4,5,6,7,8\n\
                *SOLID SECTION, ELSET=E, MATERIAL=R\n*MATERIAL, NAME=R\n*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n\
                *BOUNDARY\n1, 1, 3\n2, 1, 3\n3, 1, 3\n4, 1, 3\n\
                *STEP\n*DYNAMIC\n0.1, 1.\n*END STEP\n";
    let (_dir, result) = run_text("nodensity", deck);
    let failure = result.unwrap_err();
    assert!(
        failure
            .diagnostics
            .iter()
            .any(|d| d.code == "tread::run::no_density"),
        "{:?}",
        failure.diagnostics
    );
}

/// Requirement: with automatic incrementation, HAFTOL controls the time increment through
/// the half-increment residual: a tighter HAFTOL takes more, smaller increments and follows
/// the closed-form response more closely; an initial increment that is too large is cut.
#[test]
fn half_increment_residual_controls_the_increment() {
    let omega = (STIFFNESS / MASS).sqrt();
    let period = 2.0 * std::f64::consts::PI / omega;
    let mut results = Vec::new();
    for haftol in [0.1, 0.01] {
        let line = format!("*DYNAMIC, HAFTOL={haftol}");
        let deck = oscillator_deck(&line, period / 2.0, 3.0 * period).replace(
            &format!("{}, {}\n", period / 2.0, 3.0 * period),
            &format!(
                "{}, {}, 1e-6, {}\n",
                period / 2.0,
                3.0 * period,
                period / 4.0
            ),
        );
        let (_dir, result) = run_text("haftol", &deck);
        let summary = result.unwrap_or_else(|f| panic!("{:?}", f.diagnostics));
        let stats = summary.steps[0];
        let odb = Odb::open(&summary.odb).unwrap();
        let u = odb.history("U1@M").unwrap();
        let s = FORCE / STIFFNESS;
        let error = u
            .total_time
            .iter()
            .zip(&u.value)
            .map(|(t, ui)| (ui - s * (1.0 - (omega * t).cos())).abs() / s)
            .fold(0.0, f64::max);
        eprintln!("HAFTOL {haftol}: {stats:?}, max error {error:.3e}");
        assert!(
            stats.cutbacks > 0,
            "the initial increment T/2 must be cut: {stats:?}"
        );
        results.push((stats.increments, error));
    }
    assert!(results[1].0 > results[0].0, "{results:?}");
    assert!(results[1].1 < results[0].1, "{results:?}");
}

/// Requirement: *INITIAL CONDITIONS, TYPE=VELOCITY starts the implicit dynamic step: a free
/// oscillator with v₀ = 1 follows u = v₀/ω sin ωt (trapezoidal rule, ω Δt = 0.1).
#[test]
fn initial_velocity_starts_a_free_vibration() {
    let omega = (STIFFNESS / MASS).sqrt();
    let dt = 0.1 / omega;
    let deck = oscillator_deck("*DYNAMIC, ALPHA=0., DIRECT", dt, 100.0 * dt)
        .replace("*CLOAD\nM, 1, 1\n", "")
        .replace(
            "*STEP, INC=100000",
            "*INITIAL CONDITIONS, TYPE=VELOCITY\nM, 1, 1.\n*STEP, INC=100000",
        );
    assert!(!deck.contains("*CLOAD"), "{deck}");
    let (_dir, result) = run_text("free", &deck);
    let summary = result.unwrap_or_else(|f| panic!("{:?}", f.diagnostics));
    let odb = Odb::open(&summary.odb).unwrap();
    let u = odb.history("U1@M").unwrap();
    let v = odb.history("V1@M").unwrap();
    assert!((v.value[0] - 1.0).abs() < 1e-12, "v0 = {}", v.value[0]);
    let omega_h = 2.0 / dt * (omega * dt / 2.0).atan();
    for (t, ui) in u.total_time.iter().zip(&u.value) {
        let simple = (omega_h * t).sin() / omega;
        assert!(
            (ui - simple).abs() < 5e-3 / omega,
            "t = {t}: {ui} vs {simple}"
        );
    }
}

/// Frequency ω_d and decay rate σ of a sampled free vibration y_n = A e^{−σ t} cos(ω_d t + φ)
/// from the least-squares recurrence y_{n+2} = p y_{n+1} + q y_n: λ = e^{(−σ ± iω_d) Δt},
/// p = 2|λ| cos(ω_d Δt), q = −|λ|².
pub fn damped_frequency(y: &[f64], dt: f64) -> (f64, f64) {
    let (mut s11, mut s12, mut s22, mut b1, mut b2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for w in y.windows(3) {
        let (x1, x2, t) = (w[1], w[0], w[2]);
        s11 += x1 * x1;
        s12 += x1 * x2;
        s22 += x2 * x2;
        b1 += x1 * t;
        b2 += x2 * t;
    }
    let det = s11 * s22 - s12 * s12;
    let p = (s22 * b1 - s12 * b2) / det;
    let q = (s11 * b2 - s12 * b1) / det;
    let modulus = (-q).sqrt();
    let omega = (p / (2.0 * modulus)).acos() / dt;
    (omega, -modulus.ln() / dt)
}

/// A mass m = 1 on a spring k = 100 (SPRING1) and a dashpot c to ground (DASHPOT1), started
/// with v₀ = 1: the damped oscillator with ω₀ = 10, ζ = c/(2 m ω₀).
pub fn damped_oscillator_deck(procedure: &str, data: &str, coefficient: f64) -> String {
    format!(
        "*NODE\n1, 0., 0., 0.\n\
         *ELEMENT, TYPE=SPRING1, ELSET=SPRING\n1, 1\n\
         *ELEMENT, TYPE=DASHPOT1, ELSET=DASHPOT\n3, 1\n\
         *ELEMENT, TYPE=MASS, ELSET=POINT\n2, 1\n\
         *SPRING, ELSET=SPRING\n1\n{STIFFNESS}\n*DASHPOT, ELSET=DASHPOT\n1\n{coefficient}\n\
         *MASS, ELSET=POINT\n{MASS}\n\
         *NSET, NSET=M\n1\n\
         *BOUNDARY\nM, 2, 3\n\
         *INITIAL CONDITIONS, TYPE=VELOCITY\nM, 1, 1.\n\
         *STEP, INC=100000\n{procedure}\n{data}\n\
         *OUTPUT, FIELD, FREQUENCY=1000000\n*NODE OUTPUT\nU\n\
         *OUTPUT, HISTORY, FREQUENCY=1\n*NODE OUTPUT, NSET=M\nU1, V1\n\
         *ENERGY OUTPUT\nALLKE, ALLSE, ALLVD, ALLWK, ETOTAL\n*END STEP\n"
    )
}

/// Requirement (issue 4, DASHPOT1): the free decay of a mass on a spring and a dashpot
/// (ζ = 0.05) in *DYNAMIC (α = 0, Δt = T/400) has the analytic damped frequency
/// ω_d = ω₀ √(1 − ζ²) and log decrement δ = 2πζ/√(1 − ζ²) within 1 %, and ALLVD equals the
/// loss of ALLKE + ALLSE within 1 % (ETOTAL constant).
#[test]
fn dashpot_free_decay_matches_the_damped_oscillator() {
    let omega0 = (STIFFNESS / MASS).sqrt();
    let zeta = 0.05;
    let c = 2.0 * MASS * omega0 * zeta;
    let period = 2.0 * std::f64::consts::PI / omega0;
    let dt = period / 400.0;
    let deck = damped_oscillator_deck(
        "*DYNAMIC, ALPHA=0., DIRECT",
        &format!("{dt}, {}", 5.0 * period),
        c,
    );
    let (_dir, result) = run_text("damped", &deck);
    let summary = result.unwrap_or_else(|f| panic!("{:?}", f.diagnostics));
    let odb = Odb::open(&summary.odb).unwrap();
    let u = odb.history("U1@M").unwrap().value;
    let (omega_d, sigma) = damped_frequency(&u[1..], dt);
    let exact_omega = omega0 * (1.0 - zeta * zeta).sqrt();
    let decrement = sigma * 2.0 * std::f64::consts::PI / omega_d;
    let exact_decrement = 2.0 * std::f64::consts::PI * zeta / (1.0 - zeta * zeta).sqrt();
    eprintln!(
        "implicit dashpot: ω_d {omega_d} (exact {exact_omega}), δ {decrement} (exact {exact_decrement})"
    );
    assert!((omega_d / exact_omega - 1.0).abs() < 0.01);
    assert!((decrement / exact_decrement - 1.0).abs() < 0.01);
    let e = odb.energies().unwrap();
    let first = &e.energies[0];
    let last = e.energies.last().unwrap();
    let lost = (first.allke + first.allse) - (last.allke + last.allse);
    eprintln!(
        "implicit dashpot: ALLKE+ALLSE lost {lost}, ALLVD {}, ETOTAL {} → {}",
        last.allvd, first.etotal, last.etotal
    );
    assert!(
        lost > 0.9 * (first.allke + first.allse),
        "the oscillation decays"
    );
    assert!((last.allvd / lost - 1.0).abs() < 0.01);
    assert!((last.etotal - first.etotal).abs() < 0.01 * first.allke);
}

/// A unit cube (one C3D8, linear elastic E = 1000, ν = 0.3, ρ = 1e-3) fixed at the bottom,
/// the top nodes free only along z and started with v_z = 0.01: one mode, uniform uniaxial
/// strain, ω² = 2 M_c/ρ with M_c = E(1−ν)/((1+ν)(1−2ν)) (force M_c w on the top face, lumped
/// mass ρ/2 on it), ω = 1640.8 s⁻¹.
pub fn rayleigh_cube_deck(damping: &str, procedure: &str, data: &str) -> String {
    format!(
        "*NODE\n1,0,0,0\n2,1,0,0\n3,1,1,0\n4,0,1,0\n5,0,0,1\n6,1,0,1\n7,1,1,1\n8,0,1,1\n\
         *NSET, NSET=BOTTOM\n1,2,3,4\n*NSET, NSET=TOP\n5,6,7,8\n*NSET, NSET=N7\n7\n\
         *ELEMENT, TYPE=C3D8, ELSET=E\n1,1,2,3,4,5,6,7,8\n\
         *MATERIAL, NAME=M\n*ELASTIC\n1000., 0.3\n*DENSITY\n1e-3\n{damping}\
         *SOLID SECTION, ELSET=E, MATERIAL=M\n\
         *BOUNDARY\nBOTTOM, 1, 3\nTOP, 1, 2\n\
         *INITIAL CONDITIONS, TYPE=VELOCITY\nTOP, 3, 0.01\n\
         *STEP, INC=100000\n{procedure}\n{data}\n\
         *OUTPUT, FIELD, FREQUENCY=1000000\n*NODE OUTPUT\nU\n\
         *OUTPUT, HISTORY, FREQUENCY=1\n*NODE OUTPUT, NSET=N7\nU3\n\
         *ENERGY OUTPUT\nALLKE, ALLSE, ALLVD, ALLWK, ETOTAL\n*END STEP\n"
    )
}

/// ω of [`rayleigh_cube_deck`] by hand.
pub fn rayleigh_cube_omega() -> f64 {
    let (e, nu, rho) = (1000.0_f64, 0.3_f64, 1e-3_f64);
    let constrained = e * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu));
    (2.0 * constrained / rho).sqrt()
}

/// Requirement (issue 4, *DAMPING in *DYNAMIC): Rayleigh damping of a one-mode solid
/// (one C3D8) decays at the rate ξ ω with ξ = α/(2ω) + βω/2: α alone, β alone and both
/// (each ξ = 0.02 part), within 1 % (Δt = T/400, α_HHT = 0); the undamped frequency is the
/// hand value; ALLVD equals the loss of ALLKE + ALLSE within 1 %.
#[test]
fn rayleigh_damping_decay_rate() {
    let omega = rayleigh_cube_omega();
    let period = 2.0 * std::f64::consts::PI / omega;
    let dt = period / 400.0;
    let alpha = 2.0 * 0.02 * omega;
    let beta = 2.0 * 0.02 / omega;
    let data = format!("{dt}, {}", 4.0 * period);
    for (damping, xi) in [
        (String::new(), 0.0_f64),
        (format!("*DAMPING, ALPHA={alpha}\n"), 0.02),
        (format!("*DAMPING, BETA={beta}\n"), 0.02),
        (format!("*DAMPING, ALPHA={alpha}, BETA={beta}\n"), 0.04),
    ] {
        let deck = rayleigh_cube_deck(&damping, "*DYNAMIC, ALPHA=0., DIRECT", &data);
        let (_dir, result) = run_text("rayleigh", &deck);
        let summary = result.unwrap_or_else(|f| panic!("{:?}", f.diagnostics));
        let odb = Odb::open(&summary.odb).unwrap();
        let u = odb.history("U3@N7").unwrap().value;
        let (omega_d, sigma) = damped_frequency(&u[1..], dt);
        let e = odb.energies().unwrap();
        let (first, last) = (&e.energies[0], e.energies.last().unwrap());
        let lost = (first.allke + first.allse) - (last.allke + last.allse);
        eprintln!(
            "implicit Rayleigh {damping:?}: ω_d {omega_d:.3} (ω₀√(1−ξ²) = {:.3}), ξ measured {:.5} (expected {xi}); lost {lost:e}, ALLVD {:e}, ETOTAL {:e} → {:e}",
            omega * (1.0 - xi * xi).sqrt(),
            sigma / omega,
            last.allvd,
            first.etotal,
            last.etotal
        );
        assert!((omega_d / (omega * (1.0 - xi * xi).sqrt()) - 1.0).abs() < 0.01);
        if xi > 0.0 {
            assert!((sigma / omega / xi - 1.0).abs() < 0.01);
            assert!((last.allvd / lost - 1.0).abs() < 0.01);
        } else {
            assert!(sigma.abs() < 1e-3 * omega);
            assert_eq!(last.allvd, 0.0);
        }
    }
}

/// A bar of four C3D8 (rubber-like elastic, 1 × 1 × 4) fixed at z = 0 whose end z = 4 is
/// pulled along z by `*BOUNDARY, TYPE=VELOCITY` at v = 0.5.
pub fn velocity_bar_deck(procedure: &str, data: &str) -> String {
    let mut nodes = String::new();
    for k in 0..=4 {
        for (j, (x, y)) in [(0, 0), (1, 0), (1, 1), (0, 1)].iter().enumerate() {
            nodes.push_str(&format!("{}, {x}, {y}, {k}\n", 1 + j + 4 * k));
        }
    }
    let elements: String = (0..4)
        .map(|k| {
            let b = 4 * k;
            format!(
                "{}, {}, {}, {}, {}, {}, {}, {}, {}\n",
                k + 1,
                b + 1,
                b + 2,
                b + 3,
                b + 4,
                b + 5,
                b + 6,
                b + 7,
                b + 8
            )
        })
        .collect();
    format!(
        "*NODE\n{nodes}*ELEMENT, TYPE=C3D8, ELSET=E\n{elements}\
         *NSET, NSET=FIXED\n1, 2, 3, 4\n*NSET, NSET=END\n17, 18, 19, 20\n*NSET, NSET=TIP\n19\n\
         *MATERIAL, NAME=M\n*ELASTIC\n10., 0.3\n*DENSITY\n1e-3\n\
         *SOLID SECTION, ELSET=E, MATERIAL=M\n\
         *BOUNDARY\nFIXED, 1, 3\n\
         *STEP, INC=100000\n{procedure}\n{data}\n\
         *BOUNDARY, TYPE=VELOCITY\nEND, 3, 3, 0.5\n\
         *OUTPUT, FIELD, FREQUENCY=1000000\n*NODE OUTPUT\nU\n\
         *OUTPUT, HISTORY, FREQUENCY=1\n*NODE OUTPUT, NSET=TIP\nU3, V3\n*END STEP\n"
    )
}

/// Requirement (issue 4, `*BOUNDARY, TYPE=VELOCITY`): the pulled end of a bar moves at
/// U = v t exactly (to round-off) in *DYNAMIC (HHT, and backward Euler) and in *STATIC
/// (which integrates the velocity over the step time), with V = v in the dynamic steps.
#[test]
fn velocity_boundary_pulls_at_constant_speed() {
    for (procedure, data) in [
        ("*DYNAMIC", "0.01, 0.2"),
        ("*DYNAMIC, APPLICATION=QUASI-STATIC", "0.01, 0.2"),
        ("*DYNAMIC, ALPHA=-0.2, DIRECT", "0.01, 0.2"),
        ("*STATIC", "0.05, 0.2"),
    ] {
        let (_dir, result) = run_text("velocity_bar", &velocity_bar_deck(procedure, data));
        let summary = result.unwrap_or_else(|f| panic!("{procedure}: {:?}", f.diagnostics));
        let odb = Odb::open(&summary.odb).unwrap();
        let u = odb.history("U3@TIP").unwrap();
        let v = odb.history("V3@TIP").unwrap();
        let worst = u
            .total_time
            .iter()
            .zip(&u.value)
            .map(|(t, x)| (x - 0.5 * t).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "{procedure}: {} samples, largest |U − v t| {worst:e}, last U {}",
            u.value.len(),
            u.value.last().unwrap()
        );
        assert!(u.value.len() > 3);
        assert!(worst < 1e-12, "{procedure}: {worst:e}");
        assert!((u.value.last().unwrap() - 0.1).abs() < 1e-12);
        if procedure.starts_with("*DYNAMIC") {
            assert!(
                v.value.iter().all(|x| (x - 0.5).abs() < 1e-9),
                "{procedure}: {:?}",
                v.value
            );
        }
    }
}

/// An initial velocity before a `*STATIC` first step cannot act (the static step ends at
/// rest): the run says so with a warning at the `*INITIAL CONDITIONS` line, and the dynamic
/// step starts from rest.
#[test]
fn initial_velocity_before_a_static_step_is_reported() {
    let deck = "*NODE\n1, 0., 0., 0.\n\
         *ELEMENT, TYPE=SPRING1, ELSET=SPRING\n1, 1\n\
         *ELEMENT, TYPE=MASS, ELSET=POINT\n2, 1\n\
         *SPRING, ELSET=SPRING\n1\n100.\n*MASS, ELSET=POINT\n1.\n\
         *NSET, NSET=M\n1\n\
         *INITIAL CONDITIONS, TYPE=VELOCITY\nM, 1, 1.\n\
         *STEP\n*STATIC\n1., 1.\n*END STEP\n\
         *STEP, INC=1000\n*DYNAMIC, ALPHA=0.\n0.01, 0.1\n\
         *OUTPUT, HISTORY\n*NODE OUTPUT, NSET=M\nU1, V1\n*END STEP\n";
    let (_dir, result) = run_text("velocity_after_static", deck);
    let summary = result.unwrap_or_else(|f| panic!("{:?}", f.diagnostics));
    let codes: Vec<&str> = summary.warnings.iter().map(|w| w.code).collect();
    assert!(
        codes.contains(&"tread::run::initial_velocity_unused"),
        "warnings: {codes:?}"
    );
    let odb = Odb::open(&summary.odb).unwrap();
    let v = odb.history("V1@M").unwrap();
    assert!(v.value.iter().all(|x| x.abs() < 1e-12), "{:?}", v.value);
}

/// Run a deck given as text under an element convention (`--elements`).
fn run_text_with(
    name: &str,
    text: &str,
    convention: tread::element::registry::Convention,
) -> (tempfile::TempDir, tread::procedure::RunSummary) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(format!("{name}.inp"));
    std::fs::write(&path, text).unwrap();
    let (deck, model, diags) = tread::load(&path, &Default::default());
    assert!(!diags.has_errors(), "deck errors: {:?}", diags.sorted());
    let options = tread::procedure::RunOptions {
        job: name.to_string(),
        directory: dir.path().to_path_buf(),
        progress: false,
        command_line: vec!["test".into()],
        convention,
    };
    let summary = tread::procedure::run(&deck, &model, &options)
        .unwrap_or_else(|f| panic!("{:?}", f.diagnostics));
    (dir, summary)
}

/// Requirement (issue 4, consistent mass): the one-mode cube of [`rayleigh_cube_deck`] with
/// ccx's consistent mass (`--elements calculix`) vibrates at ω² = 3 M_c/ρ: the top face's
/// share of the consistent mass in a uniform motion is ρ ∫ z² dV = ρ/3 (against ρ/2 lumped,
/// ω² = 2 M_c/ρ, the Abaqus default for the first-order C3D8); within 0.2 % (Δt = T/400,
/// α = 0, period error (ωΔt)²/12 = 2e-5). ALLKE at the start is ½ v₀² ρ/3; Rayleigh mass
/// damping (α_R) with the same consistent M decays at ξ = α_R/(2ω) within 1 %.
#[test]
fn consistent_mass_cube_vibrates_at_the_closed_form_frequency() {
    use tread::element::registry::Convention;
    let (e, nu, rho) = (1000.0_f64, 0.3_f64, 1e-3_f64);
    let constrained = e * (1.0 - nu) / ((1.0 + nu) * (1.0 - 2.0 * nu));
    let omega_consistent = (3.0 * constrained / rho).sqrt();
    let omega_lumped = rayleigh_cube_omega();
    for (convention, omega, top_mass) in [
        (Convention::Calculix, omega_consistent, rho / 3.0),
        (Convention::Abaqus, omega_lumped, rho / 2.0),
    ] {
        let period = 2.0 * std::f64::consts::PI / omega;
        let dt = period / 400.0;
        let data = format!("{dt}, {}", 4.0 * period);
        let xi = 0.02;
        let alpha = 2.0 * xi * omega;
        for (damping, xi) in [
            (String::new(), 0.0),
            (format!("*DAMPING, ALPHA={alpha}\n"), xi),
        ] {
            let deck = rayleigh_cube_deck(&damping, "*DYNAMIC, ALPHA=0., DIRECT", &data);
            let (_dir, summary) = run_text_with("consistent_cube", &deck, convention);
            let odb = Odb::open(&summary.odb).unwrap();
            let u = odb.history("U3@N7").unwrap().value;
            let (omega_d, sigma) = damped_frequency(&u[1..], dt);
            let energies = odb.energies().unwrap();
            let ke0 = energies.energies[0].allke;
            eprintln!(
                "{convention:?} {damping:?}: ω_d {omega_d:.3} (closed form {:.3}), ξ {:.5} (expected {xi}), ALLKE₀ {ke0:e} (expected {:e})",
                omega * (1.0 - xi * xi).sqrt(),
                sigma / omega,
                0.5 * 0.01f64.powi(2) * top_mass
            );
            assert!(
                (omega_d / (omega * (1.0 - xi * xi).sqrt()) - 1.0).abs() < 2e-3,
                "{convention:?}: ω_d {omega_d} vs {omega}"
            );
            assert!((ke0 / (0.5 * 0.01f64.powi(2) * top_mass) - 1.0).abs() < 1e-9);
            if xi > 0.0 {
                assert!(
                    (sigma / omega / xi - 1.0).abs() < 0.01,
                    "ξ {}",
                    sigma / omega
                );
            }
        }
    }
    // The two closed forms are far apart: the test tells the masses apart.
    assert!(omega_consistent / omega_lumped > 1.2);
}

/// A 3 × 3 × 3 neo-Hookean C3D8 block (bench/gen_block.py) compressed 10 % by a smooth
/// displacement ramp in `*DYNAMIC` (HHT, α = −0.05), 10 fixed increments; `technique` is
/// put in front of the procedure line.
fn dynamic_block_deck(technique: &str) -> String {
    let n = 3;
    let nn = n + 1;
    let h = 10.0 / n as f64;
    let id = |i: usize, j: usize, k: usize| 1 + i + nn * j + nn * nn * k;
    let mut deck = String::from("*NODE\n");
    for k in 0..nn {
        for j in 0..nn {
            for i in 0..nn {
                deck += &format!(
                    "{}, {}, {}, {}\n",
                    id(i, j, k),
                    i as f64 * h,
                    j as f64 * h,
                    k as f64 * h
                );
            }
        }
    }
    deck += "*ELEMENT, TYPE=C3D8, ELSET=EALL\n";
    deck += &common::brick_elements(n, n, n);
    let set = |name: &str, k: usize| -> String {
        let ids: Vec<String> = (0..nn)
            .flat_map(|j| (0..nn).map(move |i| (i, j)))
            .map(|(i, j)| id(i, j, k).to_string())
            .collect();
        format!("*NSET, NSET={name}\n{}\n", ids.join(", "))
    };
    deck += &set("NBOT", 0);
    deck += &set("NTOP", n);
    deck += &format!("*NSET, NSET=NC\n{}\n", id(1, 1, n - 1));
    // The 5th-order smooth step 10τ³ − 15τ⁴ + 6τ⁵ over the period 0.01.
    let amplitude: Vec<String> = (0..=10)
        .map(|i| {
            let tau = i as f64 / 10.0;
            format!(
                "{}, {}",
                0.001 * i as f64,
                10.0 * tau.powi(3) - 15.0 * tau.powi(4) + 6.0 * tau.powi(5)
            )
        })
        .collect();
    deck += &format!(
        "*MATERIAL, NAME=RUBBER\n*HYPERELASTIC, NEO HOOKE\n0.5, 0.02\n*DENSITY\n1.1e-9\n\
         *SOLID SECTION, ELSET=EALL, MATERIAL=RUBBER\n\
         *BOUNDARY\nNBOT, 1, 3\nNTOP, 1, 2\n\
         *AMPLITUDE, NAME=RAMP\n{}\n\
         *STEP, NLGEOM, INC=1000\n{technique}*DYNAMIC, DIRECT\n0.001, 0.01\n\
         *BOUNDARY, AMPLITUDE=RAMP\nNTOP, 3, 3, -1.0\n\
         *OUTPUT, HISTORY, FREQUENCY=1\n*NODE OUTPUT, NSET=NC\nU3\n*NODE OUTPUT, NSET=NTOP\nRF3\n\
         *END STEP\n",
        amplitude.join("\n")
    );
    deck
}

/// Requirement (issue 4, *SOLUTION TECHNIQUE, TYPE=QUASI-NEWTON): BFGS iterations on a
/// reused factorization converge to the same dynamic solution as full Newton (within the
/// convergence tolerance: 1e-4 of the peak, in U3 inside the block and in the total RF3 of
/// the driven face), with more iterations (each a cheap solve on the kept factor; were the
/// kernel not reused, the iteration counts would be equal). REFORM KERNEL=1 (a reform at
/// every iteration) is full Newton again.
#[test]
fn quasi_newton_reaches_the_full_newton_solution() {
    let run = |technique: &str| {
        let (_dir, result) = run_text("qn_block", &dynamic_block_deck(technique));
        let summary = common::ok(result);
        let odb = Odb::open(&summary.odb).unwrap();
        let u = odb.history("U3@NC").unwrap().value;
        let rf = odb.history("RF3@NTOP").unwrap().value;
        (u, rf, summary.steps[0].newton_iterations)
    };
    let (u_full, rf_full, it_full) = run("");
    let (u_qn, rf_qn, it_qn) = run("*SOLUTION TECHNIQUE, TYPE=QUASI-NEWTON\n");
    let (_, _, it_reform_always) = run("*SOLUTION TECHNIQUE, TYPE=QUASI-NEWTON, REFORM KERNEL=1\n");
    let peak = |v: &[f64]| v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let worst = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
            / peak(a)
    };
    eprintln!(
        "iterations: full Newton {it_full}, quasi-Newton {it_qn}, REFORM KERNEL=1 {it_reform_always}; U3 difference {:e}, RF3 difference {:e} of the peak",
        worst(&u_full, &u_qn),
        worst(&rf_full, &rf_qn)
    );
    assert_eq!(u_full.len(), u_qn.len());
    assert!(peak(&u_full) > 0.1, "{u_full:?}");
    assert!(worst(&u_full, &u_qn) < 1e-4);
    assert!(worst(&rf_full, &rf_qn) < 1e-4);
    assert!(it_qn > it_full, "{it_qn} vs {it_full}");
    assert_eq!(it_reform_always, it_full);
}

/// Requirement: `*SOLUTION TECHNIQUE` errors point at the deck line: REFORM KERNEL below 1,
/// and TYPE=SEPARATED (parsed, not executed) is "not supported yet".
#[test]
fn solution_technique_bad_values_are_diagnostics() {
    for (line, code, text) in [
        (
            "*SOLUTION TECHNIQUE, TYPE=QUASI-NEWTON, REFORM KERNEL=0",
            "tread::deck::bad_value",
            "REFORM KERNEL",
        ),
        (
            "*SOLUTION TECHNIQUE, TYPE=SEPARATED",
            "tread::deck::not_supported",
            "not supported yet",
        ),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.inp");
        std::fs::write(&path, dynamic_block_deck(&format!("{line}\n"))).unwrap();
        let (_deck, _model, diags) = tread::load(&path, &Default::default());
        let found = diags
            .sorted()
            .into_iter()
            .find(|d| d.code == code)
            .unwrap_or_else(|| panic!("{line}: no {code} in {:?}", diags.sorted()));
        assert!(found.message.contains(text), "{}", found.message);
    }
}

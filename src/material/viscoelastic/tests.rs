//! Verification of `*VISCOELASTIC, TIME=PRONY` against the closed forms of linear
//! viscoelasticity (a generalised Maxwell model): step relaxation g_R(t), the storage and
//! loss moduli G'(ω), G''(ω) of a steady sinusoid and its loop area, the long-term modulus at
//! large strain, and the consistent tangent by finite differences.

use super::*;
use crate::material::check;
use crate::material::hyperelastic::ReducedPolynomial;
use crate::material::TangentRequest;

/// Two Prony terms: g = 0.3, 0.2 with τ = 0.1, 1.
const TERMS: [PronyTerm; 2] = [
    PronyTerm {
        shear_ratio: 0.3,
        relaxation_time: 0.1,
    },
    PronyTerm {
        shear_ratio: 0.2,
        relaxation_time: 1.0,
    },
];

/// Instantaneous neo-Hooke with μ0 = 2 C10 = 1 and K0 = 2/D1 = 2000.
fn law() -> Viscoelastic {
    let neo_hooke = ReducedPolynomial::neo_hooke(0.5, 0.001).unwrap();
    Viscoelastic::new(Box::new(neo_hooke), &TERMS).unwrap()
}

/// Closed form g_R(t) = 1 − Σ g_i (1 − exp(−t/τ_i)).
fn relaxation(t: f64) -> f64 {
    1.0 - TERMS
        .iter()
        .map(|p| p.shear_ratio * (1.0 - (-t / p.relaxation_time).exp()))
        .sum::<f64>()
}

/// Drives one material point through a history of deformation gradients.
struct Point<'a> {
    law: &'a Viscoelastic,
    state: Vec<f64>,
    f: Matrix3<f64>,
    time: f64,
}

impl<'a> Point<'a> {
    fn new(law: &'a Viscoelastic) -> Self {
        let mut state = vec![0.0; law.state_layout().size()];
        law.init_state(&mut state);
        Point {
            law,
            state,
            f: Matrix3::identity(),
            time: 0.0,
        }
    }

    /// One increment to `f` over `dt`: the Cauchy stress and the response.
    fn step(&mut self, f: Matrix3<f64>, dt: f64) -> (Matrix3<f64>, MaterialResponse) {
        let input = MaterialInput {
            f0: &self.f,
            f1: &f,
            dt,
            time: self.time + dt,
        };
        let mut out = MaterialResponse::default();
        let mut s1 = self.state.clone();
        let outcome = self.law.update(
            &input,
            &self.state,
            &mut s1,
            TangentRequest::Consistent,
            &mut out,
        );
        assert_eq!(outcome, Outcome::Converged);
        self.state = s1;
        self.f = f;
        self.time += dt;
        let j = f.determinant();
        (f * out.full_stress() * f.transpose() / j, out)
    }
}

fn simple_shear(gamma: f64) -> Matrix3<f64> {
    let mut f = Matrix3::identity();
    f[(0, 1)] = gamma;
    f
}

/// Requirement: a step of simple shear γ = 1e-4 held for 5 s relaxes as
/// τ12(t) = G0 γ g_R(t) (G0 = 1) to < 1e-3 relative, for increments of any size (the
/// recursion is exact at constant strain).
#[test]
fn step_relaxation_in_simple_shear() {
    let law = law();
    let gamma = 1e-4;
    let mut point = Point::new(&law);
    let (sigma, _) = point.step(simple_shear(gamma), 0.0);
    let mut worst = ((sigma[(0, 1)] / gamma) - 1.0).abs();
    for dt in [0.01, 0.05, 0.3, 1.0] {
        for _ in 0..4 {
            let (sigma, _) = point.step(simple_shear(gamma), dt);
            let expected = gamma * relaxation(point.time);
            worst = worst.max((sigma[(0, 1)] - expected).abs() / expected);
        }
    }
    eprintln!(
        "step relaxation: worst relative error {worst:.2e} up to t = {}",
        point.time
    );
    assert!(worst < 1e-3, "{worst:e}");
}

/// Requirement: under γ = γ0 sin ωt (γ0 = 1e-4, 1 Hz, 400 increments a cycle, 8 cycles)
/// the steady cycle's in-phase and out-of-phase stress give the storage and loss moduli of
/// the Prony series, G' = G0 (g_∞ + Σ g_i ω²τ_i²/(1 + ω²τ_i²)) and
/// G'' = G0 Σ g_i ωτ_i/(1 + ω²τ_i²), within 1 %, and CENER over the cycle equals the loop
/// area π γ0² G'' within 1 %.
#[test]
fn sinusoidal_shear_storage_and_loss_moduli() {
    let law = law();
    let (gamma0, omega) = (1e-4, 2.0 * std::f64::consts::PI);
    let per_cycle = 400;
    let dt = 1.0 / per_cycle as f64;
    let mut point = Point::new(&law);
    let (mut in_phase, mut out_of_phase, mut area) = (0.0, 0.0, 0.0);
    let mut cener_start = 0.0;
    let mut previous = (0.0, 0.0);
    for k in 1..=8 * per_cycle {
        let t = k as f64 * dt;
        let gamma = gamma0 * (omega * t).sin();
        let (sigma, out) = point.step(simple_shear(gamma), dt);
        if k == 7 * per_cycle {
            cener_start = out.energy.creep_dissipated_total;
        }
        if k > 7 * per_cycle {
            // Periodic trapezoidal rule = rectangle rule over a full cycle.
            in_phase += sigma[(0, 1)] * (omega * t).sin() * dt * 2.0;
            out_of_phase += sigma[(0, 1)] * (omega * t).cos() * dt * 2.0;
            area += 0.5 * (sigma[(0, 1)] + previous.1) * (gamma - previous.0);
        }
        previous = (gamma, sigma[(0, 1)]);
        if k == 8 * per_cycle {
            let cener = out.energy.creep_dissipated_total - cener_start;
            let storage = in_phase / gamma0;
            let loss = out_of_phase / gamma0;
            let long_term = 1.0 - TERMS.iter().map(|p| p.shear_ratio).sum::<f64>();
            let expected_storage = long_term
                + TERMS
                    .iter()
                    .map(|p| {
                        let x = omega * p.relaxation_time;
                        p.shear_ratio * x * x / (1.0 + x * x)
                    })
                    .sum::<f64>();
            let expected_loss: f64 = TERMS
                .iter()
                .map(|p| {
                    let x = omega * p.relaxation_time;
                    p.shear_ratio * x / (1.0 + x * x)
                })
                .sum();
            let loop_area = std::f64::consts::PI * gamma0 * gamma0 * expected_loss;
            let e_storage = (storage - expected_storage).abs() / expected_storage;
            let e_loss = (loss - expected_loss).abs() / expected_loss;
            let e_area = (area - loop_area).abs() / loop_area;
            let e_cener = (cener - loop_area).abs() / loop_area;
            eprintln!(
                "sinusoid: G' = {storage:.6} (closed form {expected_storage:.6}, {e_storage:.1e}), G'' = {loss:.6} ({expected_loss:.6}, {e_loss:.1e}), loop area {e_area:.1e}, CENER {e_cener:.1e}"
            );
            assert!(
                e_storage < 1e-2 && e_loss < 1e-2,
                "{e_storage:e} {e_loss:e}"
            );
            assert!(e_area < 1e-2 && e_cener < 1e-2, "{e_area:e} {e_cener:e}");
        }
    }
}

/// Requirement: uniaxial stretch λ = 2 (isochoric) applied at once and held: the stress
/// difference σ11 − σ22 relaxes as g_R(t) and at t = 30 s (30 τ_max) the ratio to the
/// instantaneous value is the long-term ratio g_∞ = 1 − Σ g_i = 0.5 within 1e-6.
#[test]
fn large_strain_relaxation_to_the_long_term_modulus() {
    let law = law();
    let lambda: f64 = 2.0;
    let f = Matrix3::from_diagonal(&Vector3::new(lambda, lambda.powf(-0.5), lambda.powf(-0.5)));
    let mut point = Point::new(&law);
    let (sigma, _) = point.step(f, 0.0);
    let initial = sigma[(0, 0)] - sigma[(1, 1)];
    // Neo-Hooke: σ11 − σ22 = μ0 (λ² − 1/λ) at J = 1.
    assert!((initial - (lambda * lambda - 1.0 / lambda)).abs() < 1e-9 * initial);
    let mut worst: f64 = 0.0;
    let mut ratio = 1.0;
    for _ in 0..60 {
        let (sigma, _) = point.step(f, 0.5);
        ratio = (sigma[(0, 0)] - sigma[(1, 1)]) / initial;
        worst = worst.max((ratio - relaxation(point.time)).abs());
    }
    eprintln!(
        "large-strain relaxation: ratio {ratio:.9} at t = {} (g_inf = {}), worst |ratio - g_R| {worst:.1e}",
        point.time,
        law.long_term_ratio()
    );
    assert!((ratio - 0.5).abs() < 1e-6, "{ratio}");
    assert!(worst < 1e-9, "{worst:e}");
}

use nalgebra::Vector3;

/// Requirement: the consistent tangent of an increment during relaxation (after a loading
/// history, at finite strain, for small and large Δt/τ) matches central differences of the
/// increment's stress to < 1e-6 relative.
#[test]
fn consistent_tangent_during_relaxation() {
    let law = law();
    let mut rng = check::SplitMix64(11);
    let mut point = Point::new(&law);
    let mut worst: f64 = 0.0;
    for k in 1..=6 {
        let f = Matrix3::identity()
            + (rng.deformation_gradient(0.3) - Matrix3::identity()) * (k as f64 / 6.0);
        point.step(f, 0.02);
        let target = Matrix3::identity() + (f - Matrix3::identity()) * 1.1;
        for dt in [0.0, 1e-4, 0.03, 0.4, 5.0] {
            let error = check::tangent_error_from_state(&law, &point.state, dt, &target).unwrap();
            worst = worst.max(error);
        }
    }
    eprintln!("viscoelastic consistent tangent: worst FD error {worst:.2e}");
    assert!(worst < 1e-6, "{worst:e}");
}

/// Requirement: invalid constants are errors, not panics.
#[test]
fn rejects_invalid_prony_terms() {
    let neo_hooke = || Box::new(ReducedPolynomial::neo_hooke(0.5, 0.001).unwrap());
    let term = |g: f64, tau: f64| PronyTerm {
        shear_ratio: g,
        relaxation_time: tau,
    };
    assert!(Viscoelastic::new(neo_hooke(), &[]).is_err());
    assert!(Viscoelastic::new(neo_hooke(), &[term(-0.1, 1.0)]).is_err());
    assert!(Viscoelastic::new(neo_hooke(), &[term(0.1, 0.0)]).is_err());
    assert!(Viscoelastic::new(neo_hooke(), &[term(0.6, 1.0), term(0.4, 2.0)]).is_err());
    assert!(Viscoelastic::new(neo_hooke(), &[term(0.1, 1.0); MAX_TERMS + 1]).is_err());
    assert!(Viscoelastic::new(neo_hooke(), &[term(0.05, 1.0); MAX_TERMS]).is_ok());
}

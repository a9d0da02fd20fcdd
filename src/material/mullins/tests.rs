//! Verification of `*MULLINS EFFECT` against the Ogden–Roxburgh closed form on a
//! neo-Hookean primary law under isochoric uniaxial stretch (J = 1): the primary energy is
//! W̄ = C10 (λ² + 2/λ − 3) and the nominal stress difference P = 2 C10 (λ − 1/λ²) η.

use super::*;
use crate::material::check;
use crate::material::hyperelastic::ReducedPolynomial;
use crate::material::TangentRequest;
use nalgebra::{Matrix3, Vector3};

const C10: f64 = 0.5;
const R: f64 = 2.0;
const M: f64 = 0.1;
const BETA: f64 = 0.2;

fn law() -> Mullins {
    let neo_hooke = ReducedPolynomial::neo_hooke(C10, 0.001).unwrap();
    Mullins::new(
        Box::new(neo_hooke),
        MullinsConstants {
            r: R,
            m: M,
            beta: BETA,
        },
    )
    .unwrap()
}

fn uniaxial(lambda: f64) -> Matrix3<f64> {
    Matrix3::from_diagonal(&Vector3::new(lambda, lambda.powf(-0.5), lambda.powf(-0.5)))
}

/// W̄ of neo-Hooke in isochoric uniaxial stretch.
fn primary_energy(lambda: f64) -> f64 {
    C10 * (lambda * lambda + 2.0 / lambda - 3.0)
}

/// The uniaxial nominal stress (σ11 − σ22)/λ of the primary law at J = 1.
fn primary_stress(lambda: f64) -> f64 {
    2.0 * C10 * (lambda - 1.0 / (lambda * lambda))
}

/// erf by its Maclaurin series (|x| ≲ 3 here; 60 terms reach round-off), independent of the
/// library the law uses.
fn erf_series(x: f64) -> f64 {
    let mut term = x;
    let mut sum = x;
    for n in 1..200 {
        term *= -x * x / n as f64;
        let add = term / (2 * n + 1) as f64;
        sum += add;
        if add.abs() < 1e-18 {
            break;
        }
    }
    2.0 / std::f64::consts::PI.sqrt() * sum
}

fn eta_closed_form(lambda: f64, lambda_max: f64) -> f64 {
    let (w, w_max) = (primary_energy(lambda), primary_energy(lambda_max));
    1.0 - erf_series((w_max - w) / (M + BETA * w_max)) / R
}

struct Point<'a> {
    law: &'a Mullins,
    state: Vec<f64>,
}

impl<'a> Point<'a> {
    fn new(law: &'a Mullins) -> Self {
        let mut state = vec![0.0; law.state_layout().size()];
        law.init_state(&mut state);
        Point { law, state }
    }

    /// The uniaxial nominal stress (σ11 − σ22)/λ at stretch λ, and CENER.
    fn stretch(&mut self, lambda: f64) -> (f64, f64) {
        let f = uniaxial(lambda);
        let input = MaterialInput {
            f0: &f,
            f1: &f,
            dt: 1.0,
            time: 1.0,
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
        let sigma = f * out.full_stress() * f.transpose();
        (
            (sigma[(0, 0)] - sigma[(1, 1)]) / lambda,
            out.energy.creep_dissipated_total,
        )
    }
}

fn path(from: f64, to: f64, n: usize) -> impl Iterator<Item = f64> {
    (1..=n).map(move |k| from + (to - from) * k as f64 / n as f64)
}

/// Requirement: load to λ = 2, unload to 1, reload to 2.5. The unloading branch equals
/// η P0(λ) with η from the closed form (< 1e-6 relative to the peak); reloading retraces
/// the unloading curve up to λ = 2 and then follows the primary curve P0; the energy lost
/// in the first cycle (loop area by the trapezoidal rule) equals CENER (the damage energy φ)
/// after unloading within 1 %.
#[test]
fn load_unload_reload_follows_ogden_roxburgh() {
    let law = law();
    let mut point = Point::new(&law);
    let n = 400;
    let peak = primary_stress(2.5);
    let mut primary_error: f64 = 0.0;
    let mut work = 0.0;
    let mut previous = (1.0, 0.0);
    for lambda in path(1.0, 2.0, n) {
        let (p, _) = point.stretch(lambda);
        primary_error = primary_error.max((p - primary_stress(lambda)).abs() / peak);
        work += 0.5 * (p + previous.1) * (lambda - previous.0);
        previous = (lambda, p);
    }
    let mut unloading = Vec::new();
    let mut unload_error: f64 = 0.0;
    let mut cener = 0.0;
    for lambda in path(2.0, 1.0, n) {
        let (p, c) = point.stretch(lambda);
        let expected = eta_closed_form(lambda, 2.0) * primary_stress(lambda);
        unload_error = unload_error.max((p - expected).abs() / peak);
        work += 0.5 * (p + previous.1) * (lambda - previous.0);
        previous = (lambda, p);
        unloading.push((lambda, p));
        cener = c;
    }
    let mut reload_error: f64 = 0.0;
    for &(lambda, p_unload) in unloading.iter().rev().skip(1) {
        let (p, _) = point.stretch(lambda);
        reload_error = reload_error.max((p - p_unload).abs() / peak);
    }
    let mut beyond_error: f64 = 0.0;
    for lambda in path(2.0, 2.5, 100) {
        let (p, _) = point.stretch(lambda);
        beyond_error = beyond_error.max((p - primary_stress(lambda)).abs() / peak);
    }
    let loss_error = (cener - work).abs() / work;
    eprintln!(
        "Mullins cycle: primary {primary_error:.1e}, unloading {unload_error:.1e}, reloading {reload_error:.1e}, beyond the max {beyond_error:.1e}; loop area {work:.6} vs CENER {cener:.6} ({loss_error:.1e})"
    );
    assert!(primary_error < 1e-6, "{primary_error:e}");
    assert!(unload_error < 1e-6, "{unload_error:e}");
    assert!(reload_error < 1e-12, "{reload_error:e}");
    assert!(beyond_error < 1e-6, "{beyond_error:e}");
    assert!(loss_error < 1e-2, "{loss_error:e}");
}

/// Requirement: the consistent tangent below the maximum energy (with the dη/dW̄ term) and
/// on the primary path matches central differences of the stress to < 1e-6 relative, at
/// general (rotated, sheared) deformations.
#[test]
fn consistent_tangent_below_and_on_the_primary_path() {
    let law = law();
    let mut rng = check::SplitMix64(5);
    let mut worst: f64 = 0.0;
    let mut below = 0;
    for _ in 0..20 {
        let f_max = rng.deformation_gradient(0.5);
        let mut state = vec![0.0; 3];
        law.init_state(&mut state);
        let loaded = check::evaluate_from(&law, &state, 1.0, &f_max, TangentRequest::None).unwrap();
        let w_max = loaded.energy.stored - law.law.volumetric(loaded.jacobian).energy;
        state[UMAX] = w_max;
        for scale in [0.3, 0.7, 0.95, 1.2] {
            let f = Matrix3::identity() + (f_max - Matrix3::identity()) * scale;
            let error = check::tangent_error_from_state(&law, &state, 1.0, &f).unwrap();
            let out = check::evaluate_from(&law, &state, 1.0, &f, TangentRequest::None).unwrap();
            if out.energy.creep_dissipated_total > 0.0 {
                below += 1;
            }
            worst = worst.max(error);
        }
    }
    eprintln!(
        "Mullins consistent tangent: worst FD error {worst:.2e} ({below} states below the maximum)"
    );
    assert!(below >= 40, "{below}");
    assert!(worst < 1e-6, "{worst:e}");
}

/// Requirement: at fixed W_m the stress derives from the pseudo-energy ψ = η W̄ + φ(η) + U
/// (SENER + CENER): S = 2 ∂ψ/∂C by finite differences to < 1e-6.
#[test]
fn stress_derives_from_the_pseudo_energy() {
    let law = law();
    let mut state = vec![0.0, 1.0, 0.0];
    state[UMAX] = 1.3;
    let f = uniaxial(1.6) * Matrix3::new(1.0, 0.1, 0.0, 0.0, 1.0, 0.05, 0.0, 0.0, 1.02);
    let c = f.transpose() * f;
    let psi = |c: &Matrix3<f64>| {
        let g = check::gradient_from_right_cauchy_green(c).unwrap();
        let out = check::evaluate_from(&law, &state, 1.0, &g, TangentRequest::None).unwrap();
        out.energy.stored + out.energy.creep_dissipated_total
    };
    let exact = check::evaluate_from(&law, &state, 1.0, &f, TangentRequest::None)
        .unwrap()
        .full_stress();
    let h = 1e-5;
    let mut worst: f64 = 0.0;
    for i in 0..3 {
        for j in i..3 {
            let mut plus = c;
            let mut minus = c;
            plus[(i, j)] += h;
            minus[(i, j)] -= h;
            if i != j {
                plus[(j, i)] += h;
                minus[(j, i)] -= h;
            }
            let d = (psi(&plus) - psi(&minus)) / (2.0 * h);
            let fd = if i == j { 2.0 * d } else { d };
            worst = worst.max((fd - exact[(i, j)]).abs() / exact.amax());
        }
    }
    eprintln!("Mullins pseudo-energy: worst |2 dpsi/dC - S| {worst:.1e}");
    assert!(worst < 1e-6, "{worst:e}");
}

/// Requirement: invalid constants are errors, not panics.
#[test]
fn rejects_invalid_constants() {
    let make = |r: f64, m: f64, beta: f64| {
        Mullins::new(
            Box::new(ReducedPolynomial::neo_hooke(C10, 0.001).unwrap()),
            MullinsConstants { r, m, beta },
        )
    };
    assert!(make(1.0, 0.1, 0.1).is_err());
    assert!(make(2.0, -0.1, 0.1).is_err());
    assert!(make(2.0, 0.1, -0.1).is_err());
    assert!(make(2.0, 0.0, 0.0).is_err());
    assert!(make(2.0, 0.0, 0.5).is_ok());
    // m = 0: the damage at a virgin point is still defined (η = 1).
    let law = make(2.0, 0.0, 0.5).unwrap();
    assert_eq!(law.damage(0.0, 0.0).eta, 1.0);
}

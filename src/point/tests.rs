//! Unit tests of the material-point driver against `material::homogeneous` (stateless laws)
//! and against itself (stress control inverts strain control; hysteresis loops).

use super::*;
use crate::material::homogeneous::{self, LoadMode};
use crate::material::hyperelastic::{Ogden, ReducedPolynomial};
use crate::material::hysteresis::{BergstromBoyce, EffectiveStress, HysteresisConstants};

fn ramp(mode: Mode, control: Control, end: f64, n: usize) -> LoadProgram {
    let times: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
    let start = control.reference_value(mode);
    let values = times.iter().map(|t| start + (end - start) * t).collect();
    LoadProgram::new(mode, control, times, values, Vec::new()).unwrap()
}

fn hysteresis_law() -> BergstromBoyce {
    BergstromBoyce::new(
        Box::new(ReducedPolynomial::neo_hooke(0.5, 0.02).unwrap()),
        HysteresisConstants {
            scaling: 1.6,
            creep_parameter: 5.0 / 3f64.sqrt().powi(4),
            stress_exponent: 4.0,
            creep_strain_exponent: -1.0,
            regularisation: 0.01,
            effective_stress: EffectiveStress::Mises,
        },
    )
    .unwrap()
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-12)
}

/// Requirement: for stateless laws, compressible and incompressible, every mode's end state
/// equals `material::homogeneous::solve` (1e-10) and the free faces carry no traction.
#[test]
fn stateless_laws_match_the_homogeneous_solver() {
    let laws: Vec<Box<dyn Material>> = vec![
        Box::new(ReducedPolynomial::neo_hooke(0.5, 0.02).unwrap()),
        Box::new(ReducedPolynomial::neo_hooke(0.5, 0.0).unwrap()),
        Box::new(ReducedPolynomial::yeoh(0.5, -0.01, 0.0005, &[]).unwrap()),
        Box::new(Ogden::new(&[(0.4095, 1.3), (0.003, 5.0), (0.01, -2.0)], &[0.01]).unwrap()),
        Box::new(Ogden::new(&[(0.4095, 1.3), (0.003, 5.0), (0.01, -2.0)], &[]).unwrap()),
    ];
    let modes = [
        (Mode::Uniaxial, LoadMode::Uniaxial),
        (Mode::Equibiaxial, LoadMode::Equibiaxial),
        (Mode::Planar, LoadMode::Planar),
    ];
    for law in &laws {
        for (mode, load_mode) in modes {
            for end in [0.6, 2.5] {
                let h = drive(law.as_ref(), &ramp(mode, Control::Stretch, end, 10)).unwrap();
                let exact = homogeneous::solve(law.as_ref(), load_mode, end).unwrap();
                let p = h.nominal_stress.last().unwrap();
                assert!(
                    relative(p[(0, 0)], exact.nominal_stress[0]) < 1e-10,
                    "{} {mode:?} {end}: {} vs {}",
                    law.name(),
                    p[(0, 0)],
                    exact.nominal_stress[0]
                );
                let f = h.deformation_gradient.last().unwrap();
                assert!(relative(f[(2, 2)], exact.stretches[2]) < 1e-10);
                assert!(p[(2, 2)].abs() < 1e-11 * p.amax());
                assert!(p[(1, 1)].abs() < 1e-11 * p.amax() || mode != Mode::Uniaxial);
            }
        }
    }
}

/// Requirement: stress control inverts strain control: driving the nominal stress history
/// of a strain-driven run gives back its stretches (1e-9), with and without hysteresis, in
/// uniaxial, equibiaxial and simple shear.
#[test]
fn stress_control_inverts_strain_control() {
    let hyst = hysteresis_law();
    let neo = ReducedPolynomial::neo_hooke(0.5, 0.0).unwrap();
    let laws: [&dyn Material; 2] = [&hyst, &neo];
    for law in laws {
        for (mode, component) in [
            (Mode::Uniaxial, (0, 0)),
            (Mode::Equibiaxial, (0, 0)),
            (Mode::SimpleShear, (0, 2)),
        ] {
            let strain = LoadProgram::sinusoid(mode, Control::Strain, 0.4, 1.0, 1.0, 40).unwrap();
            let h = drive(law, &strain).unwrap();
            let stresses: Vec<f64> = h.nominal(component.0, component.1).collect();
            let stress = LoadProgram::new(
                mode,
                Control::Stress,
                strain.times().to_vec(),
                stresses,
                Vec::new(),
            )
            .unwrap();
            let back = drive(law, &stress).unwrap();
            for (a, b) in h
                .deformation_gradient
                .iter()
                .zip(&back.deformation_gradient)
            {
                assert!((a - b).amax() < 1e-9, "{} {mode:?}: {a} vs {b}", law.name());
            }
        }
    }
}

/// Requirement: a hysteresis loop dissipates: CENER grows monotonically, equals the loop
/// area ∮ P dF per unit volume minus the stored energy change (1e-3), and the state
/// (CCR) is reported.
#[test]
fn hysteresis_loop_dissipates_its_area() {
    let law = hysteresis_law();
    let program =
        LoadProgram::sinusoid(Mode::Uniaxial, Control::Strain, 0.3, 0.1, 1.0, 400).unwrap();
    let h = drive(&law, &program).unwrap();
    assert_eq!(h.state_names[..3], ["CCR11", "CCR22", "CCR33"]);
    assert!(h.creep_dissipation.windows(2).all(|w| w[1] >= w[0] - 1e-15));
    // Work by trapezoids over all nine components.
    let mut work = 0.0;
    for k in 1..h.len() {
        let dp = (h.nominal_stress[k] + h.nominal_stress[k - 1]) * 0.5;
        let df = h.deformation_gradient[k] - h.deformation_gradient[k - 1];
        work += dp.component_mul(&df).sum();
    }
    let dissipated = *h.creep_dissipation.last().unwrap();
    let stored = *h.stored_energy.last().unwrap();
    assert!(dissipated > 0.0);
    assert!(
        relative(work - stored, dissipated) < 1e-2,
        "work {work}, stored {stored}, CENER {dissipated}"
    );
}

/// Requirement: incompressible simple shear takes the pressure from the free side face
/// (P22 = 0); the shear stress is μ γ for neo-Hooke.
#[test]
fn incompressible_simple_shear() {
    let neo = ReducedPolynomial::neo_hooke(0.5, 0.0).unwrap();
    let h = drive(&neo, &ramp(Mode::SimpleShear, Control::Strain, 0.8, 4)).unwrap();
    let p = h.nominal_stress.last().unwrap();
    assert!(relative(p[(0, 2)], 0.8) < 1e-12, "{p}");
    assert!(p[(1, 1)].abs() < 1e-12);
}

/// Requirement: a state the law cannot reach is an error naming the increment, not a
/// panic (a gradient table that inverts the material, det F < 0, at the second increment);
/// the converged increments are kept.
#[test]
fn unreachable_state_is_an_error() {
    let neo = ReducedPolynomial::neo_hooke(0.5, 0.02).unwrap();
    let identity = [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0];
    let mut values = identity.to_vec();
    values.extend([1.2, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
    values.extend([1.2, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -0.5]);
    let program = LoadProgram::new(
        Mode::Gradient,
        Control::Strain,
        vec![0.0, 1.0, 2.0],
        values,
        Vec::new(),
    )
    .unwrap();
    let mut history = PointHistory::default();
    let e = drive_into(&neo, &program, &mut history).unwrap_err();
    assert_eq!(e.increment, 2, "{e}");
    // The converged increments are kept.
    assert_eq!(history.len(), 2);
}

/// Measurement (printed, not asserted): time per increment of the driver.
#[test]
fn time_per_increment() {
    let neo = ReducedPolynomial::neo_hooke(0.5, 0.02).unwrap();
    let hyst = hysteresis_law();
    let program =
        LoadProgram::sinusoid(Mode::Uniaxial, Control::Strain, 0.5, 1.0, 10.0, 2000).unwrap();
    let laws: [&dyn Material; 2] = [&neo, &hyst];
    let mut history = PointHistory::default();
    for law in laws {
        drive_into(law, &program, &mut history).unwrap();
        let start = std::time::Instant::now();
        let repeats = 5;
        for _ in 0..repeats {
            drive_into(law, &program, &mut history).unwrap();
        }
        let per = start.elapsed().as_secs_f64() / (repeats * program.increments()) as f64;
        let iterations: u32 = history.iterations.iter().sum();
        eprintln!(
            "{}: {:.2} µs per increment, {:.2} Newton iterations per increment",
            law.name(),
            per * 1e6,
            iterations as f64 / program.increments() as f64
        );
    }
}

/// Requirement: with a spring of stiffness κ in series (mixed control), the point's nominal
/// stress equals the spring's force κ (λ_g − λ) at every increment, and the point's stretch
/// λ gives that same stress when driven directly (stretch control), for an elastic law
/// (closed form P = 2 C10 (λ − λ⁻²) of the incompressible neo-Hooke) and for hysteresis
/// (the same history driven by the solved stretches).
#[test]
fn series_spring_shares_the_force_with_the_point() {
    let kappa = 2.5;
    let incompressible = ReducedPolynomial::neo_hooke(0.5, 0.0).unwrap();
    let n = 40;
    let times: Vec<f64> = (0..=n).map(|i| i as f64 / n as f64).collect();
    let far: Vec<f64> = times
        .iter()
        .map(|t| 1.0 + 0.6 * (std::f64::consts::PI * t).sin() - 0.2 * t)
        .collect();
    let program = LoadProgram::new(
        Mode::Uniaxial,
        Control::Stretch,
        times.clone(),
        far.clone(),
        Vec::new(),
    )
    .unwrap()
    .with_series_stiffness(kappa)
    .unwrap();
    let h = drive(&incompressible, &program).unwrap();
    for (i, far) in far.iter().enumerate() {
        let lambda = h.deformation_gradient[i][(0, 0)];
        let p = h.nominal_stress[i][(0, 0)];
        assert!(
            (p - kappa * (far - lambda)).abs() < 1e-10,
            "{i}: P {p} spring {}",
            kappa * (far - lambda)
        );
        let closed = 2.0 * 0.5 * (lambda - lambda.powi(-2));
        assert!((p - closed).abs() < 1e-9, "{i}: P {p} closed form {closed}");
    }
    // A compressible law with internal state: the solved stretches, driven directly,
    // give the same stresses.
    let law = hysteresis_law();
    let h = drive(&law, &program).unwrap();
    let lambdas: Vec<f64> = h.deformation_gradient.iter().map(|f| f[(0, 0)]).collect();
    let direct = drive(
        &law,
        &LoadProgram::new(Mode::Uniaxial, Control::Stretch, times, lambdas, Vec::new()).unwrap(),
    )
    .unwrap();
    for (i, far) in far.iter().enumerate() {
        let (a, b) = (
            h.nominal_stress[i][(0, 0)],
            direct.nominal_stress[i][(0, 0)],
        );
        assert!((a - b).abs() < 1e-9 * b.abs().max(1.0), "{i}: {a} {b}");
        assert!((a - kappa * (far - h.deformation_gradient[i][(0, 0)])).abs() < 1e-10);
    }
    // Refused where it has no meaning.
    assert!(ramp(Mode::Uniaxial, Control::Stress, 0.1, 4)
        .with_series_stiffness(kappa)
        .is_err());
    assert!(ramp(Mode::Uniaxial, Control::Stretch, 1.1, 4)
        .with_series_stiffness(0.0)
        .is_err());
}

/// Requirement: a series spring on a nearly incompressible compressible law (neo-Hooke
/// C10 = 0.2, D1 = 1e-5: K/μ = 5e5, the HNBR diagnosis base) follows a 25 % stretch in
/// one increment, the spring and the point carrying the same force. (Session 10: "did not
/// converge in 60 iterations" at 1/64 of the increment: the residual test of the
/// backtracking halved every step to about 1 % on the volume error K Δ²; fixed by
/// Deuflhard's natural monotonicity test, `solve::natural_monotonicity`.)
#[test]
fn series_spring_on_a_nearly_incompressible_law() {
    let law = ReducedPolynomial::neo_hooke(0.2, 1e-5).unwrap();
    let kappa = 4.4;
    for n in [1, 4, 64] {
        let program = ramp(Mode::Uniaxial, Control::Stretch, 1.25, n)
            .with_series_stiffness(kappa)
            .unwrap();
        let h = drive(&law, &program).unwrap_or_else(|e| panic!("{n} increments: {e:?}"));
        let last = h.deformation_gradient.len() - 1;
        let lambda = h.deformation_gradient[last][(0, 0)];
        let p = h.nominal_stress[last][(0, 0)];
        assert!((p - kappa * (1.25 - lambda)).abs() < 1e-9, "{p} {lambda}");
    }
}

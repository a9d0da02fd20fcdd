//! Verification of the plastic network against references that share none of its code: a
//! scalar return map on the axial elastic stretch of an isochoric uniaxial path (bisection,
//! no principal frame, no Newton), the small-strain closed-form elastic-perfectly-plastic
//! loop, the loop's work by the trapezoidal rule, and finite differences of the stress.

use super::*;
use crate::material::hyperelastic::ReducedPolynomial;
use crate::material::hysteresis::{BergstromBoyce, EffectiveStress, HysteresisConstants};
use crate::material::kinematics::{stretch_tensor, VOIGT};

const C10: f64 = 0.5;
const D1: f64 = 0.02;

fn neo_hooke() -> ReducedPolynomial {
    ReducedPolynomial::neo_hooke(C10, D1).unwrap()
}

fn law(constants: PlasticConstants) -> PlasticNetwork {
    PlasticNetwork::new(Box::new(neo_hooke()), Box::new(neo_hooke()), constants).unwrap()
}

const HARDENING: PlasticConstants = PlasticConstants {
    stiffness_ratio: 0.8,
    yield_stress: 0.3,
    hardening: 0.2,
};

/// F = diag(λ, λ^-1/2, λ^-1/2).
fn isochoric_uniaxial(stretch: f64) -> Matrix3<f64> {
    let lateral = 1.0 / stretch.sqrt();
    Matrix3::from_diagonal(&Vector3::new(stretch, lateral, lateral))
}

/// One increment of `law` from state `s0`; the response and the end state.
fn step(
    law: &dyn Material,
    f0: &Matrix3<f64>,
    f1: &Matrix3<f64>,
    dt: f64,
    s0: &[f64],
    request: TangentRequest,
) -> (MaterialResponse, Vec<f64>) {
    let mut out = MaterialResponse::default();
    let mut s1 = s0.to_vec();
    let input = MaterialInput {
        f0,
        f1,
        dt,
        time: 0.0,
    };
    assert_eq!(
        law.update(&input, s0, &mut s1, request, &mut out),
        Outcome::Converged
    );
    (out, s1)
}

/// The plastic network's Kirchhoff stress τ11 − τ22 on the uniaxial path: the total
/// isochoric PK2 stress minus network A's, pushed forward.
fn network_stress_difference(out: &MaterialResponse, f: &Matrix3<f64>) -> f64 {
    let mut a = MaterialResponse::default();
    let input = MaterialInput {
        f0: f,
        f1: f,
        dt: 0.0,
        time: 0.0,
    };
    let _ = Material::update(
        &neo_hooke(),
        &input,
        &[],
        &mut [],
        TangentRequest::None,
        &mut a,
    );
    let tau = f * (out.stress_iso - a.stress_iso) * f.transpose();
    tau[(0, 0)] - tau[(1, 1)]
}

/// The independent reference: the axial logarithmic plastic strain x_p and α of a scalar
/// backward-Euler return. Network Kirchhoff difference s(x_e) = r μ (e^{2 x_e} − e^{−x_e})
/// (neo-Hooke, μ = 2 C10, isochoric uniaxial elastic stretch e^{x_e}); on yielding the
/// increment Δ > 0 along sign(s) solves |s(x_e^tr − sign Δ)| = σ_y + H (α + Δ) by bisection.
struct ScalarReturn {
    plastic: f64,
    alpha: f64,
    k: PlasticConstants,
}

impl ScalarReturn {
    fn difference(&self, x_e: f64) -> f64 {
        self.k.stiffness_ratio * 2.0 * C10 * ((2.0 * x_e).exp() - (-x_e).exp())
    }

    /// Advance to total axial log strain `x`; the network's τ11 − τ22.
    fn advance(&mut self, x: f64) -> f64 {
        let trial = x - self.plastic;
        let s = self.difference(trial);
        let yield_stress = self.k.yield_stress + self.k.hardening * self.alpha;
        if s.abs() <= yield_stress {
            return s;
        }
        let sign = s.signum();
        let excess = |d: f64| {
            sign * self.difference(trial - sign * d)
                - self.k.yield_stress
                - self.k.hardening * (self.alpha + d)
        };
        let (mut lo, mut hi) = (0.0, trial.abs() + 1.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if excess(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let d = 0.5 * (lo + hi);
        self.plastic += sign * d;
        self.alpha += d;
        self.difference(trial - sign * d)
    }
}

/// The axial log strain of a cycle 0 → +a → −a → +a, `n` increments per quarter.
fn cycle_path(amplitude: f64, n: usize) -> Vec<f64> {
    let mut x = Vec::new();
    let legs = [
        (0.0, amplitude),
        (amplitude, -amplitude),
        (-amplitude, amplitude),
    ];
    for (leg, (from, to)) in legs.into_iter().enumerate() {
        let steps = if leg == 0 { n } else { 2 * n };
        for i in 1..=steps {
            x.push(from + (to - from) * i as f64 / steps as f64);
        }
    }
    x
}

/// Runs `law` along the axial log strains `path` at increments `dt`; per increment
/// (τ11 − τ22, PEEQ, dissipated energy).
fn run(law: &PlasticNetwork, path: &[f64], dt: f64) -> Vec<(f64, f64, f64)> {
    let mut state = vec![0.0; law.state_layout().size()];
    law.init_state(&mut state);
    let mut f0 = Matrix3::identity();
    let mut out = Vec::new();
    for &x in path {
        let f1 = isochoric_uniaxial(x.exp());
        let (response, s1) = step(law, &f0, &f1, dt, &state, TangentRequest::StressOnly);
        let peeq = s1[law.offset + PEEQ];
        out.push((
            network_stress_difference(&response, &f1),
            peeq,
            response.energy.creep_dissipated,
        ));
        state = s1;
        f0 = f1;
    }
    out
}

/// Requirement: on a finite-strain isochoric uniaxial cycle (±40 % log strain, hardening
/// and perfect plasticity) the network's stress and PEEQ equal the scalar return to 1e-9
/// at every increment: the exponential map is exact for coaxial paths, so both solve the
/// same backward-Euler problem.
#[test]
fn uniaxial_cycle_equals_the_scalar_return() {
    for k in [
        HARDENING,
        PlasticConstants {
            hardening: 0.0,
            ..HARDENING
        },
    ] {
        let law = law(k);
        let mut reference = ScalarReturn {
            plastic: 0.0,
            alpha: 0.0,
            k,
        };
        let path = cycle_path(0.4, 40);
        let results = run(&law, &path, 0.1);
        let mut yielded = 0;
        for (&x, &(difference, peeq, _)) in path.iter().zip(&results) {
            let expected = reference.advance(x);
            assert!(
                (difference - expected).abs() < 1e-9 * k.yield_stress,
                "x = {x}: {difference} vs {expected}"
            );
            assert!((peeq - reference.alpha).abs() < 1e-10, "x = {x}: PEEQ");
            if peeq > 0.0 {
                yielded += 1;
            }
        }
        assert!(yielded > 100, "the cycle must be mostly plastic");
        // Three plastic legs of about 0.4, 0.8 and 0.8 in log strain.
        assert!(reference.alpha > 1.0);
    }
}

/// Requirement: one increment far beyond the yield surface (a stiff, weak network, r = 10
/// and σ_y = 0.024 as the HNBR fit found, to ±50 % log strain in one step; the
/// small-strain radial start overshoots the centre of the yield surface there) returns to
/// the scalar solution, with Δγ > 0.
#[test]
fn one_large_increment_returns_to_the_scalar_solution() {
    let k = PlasticConstants {
        stiffness_ratio: 10.0,
        yield_stress: 0.024,
        hardening: 0.0,
    };
    let law = law(k);
    for x in [0.5, -0.5, 0.2] {
        let mut reference = ScalarReturn {
            plastic: 0.0,
            alpha: 0.0,
            k,
        };
        let result = run(&law, &[x], 20.0);
        let expected = reference.advance(x);
        assert!(
            (result[0].0 - expected).abs() < 1e-9 * k.yield_stress,
            "x = {x}: {} vs {expected}",
            result[0].0
        );
        assert!((result[0].1 - reference.alpha).abs() < 1e-10);
    }
}

/// Requirement (rate independence): the loop at 0.01 Hz and at 10 Hz (same increments in
/// strain, time increments 1000 times apart) is the same to 1e-12.
#[test]
fn loop_does_not_depend_on_the_rate() {
    let law = law(HARDENING);
    let path = cycle_path(0.3, 25);
    let increments = path.len() as f64;
    let slow = run(&law, &path, 100.0 / increments);
    let fast = run(&law, &path, 0.1 / increments);
    for (a, b) in slow.iter().zip(&fast) {
        assert!((a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12);
    }
}

/// Requirement (energy): over a closed strain cycle the dissipated plastic work equals the
/// loop's area ∮ (τ11 − τ22) dx (trapezoidal rule on the law's own stresses) within 1e-3,
/// and at 1 % strain the elastic-perfectly-plastic closed form 4 σ_y (a − σ_y / (3 r μ))
/// within 1 %.
#[test]
fn dissipated_energy_is_the_loop_area() {
    let k = PlasticConstants {
        stiffness_ratio: 0.8,
        yield_stress: 0.3 * 0.04,
        hardening: 0.0,
    };
    let law = law(k);
    let amplitude = 0.01;
    let n = 2000;
    let path = cycle_path(amplitude, n);
    let results = run(&law, &path, 1.0);
    // The closed cycle +a → −a → +a: the increments after the first quarter.
    let cycle = n..path.len();
    let mut area = 0.0;
    let mut dissipated = 0.0;
    for i in cycle {
        area += 0.5 * (results[i].0 + results[i - 1].0) * (path[i] - path[i - 1]);
        dissipated += results[i].2;
    }
    assert!(
        ((dissipated - area) / area).abs() < 1e-3,
        "dissipated {dissipated} vs loop area {area}"
    );
    let mu = 2.0 * C10 * k.stiffness_ratio;
    let closed_form = 4.0 * k.yield_stress * (amplitude - k.yield_stress / (3.0 * mu));
    assert!(
        ((area - closed_form) / closed_form).abs() < 1e-2,
        "loop area {area} vs small-strain closed form {closed_form}"
    );
}

/// Requirement: the algorithmic tangent of a plastic increment under a general F (shear
/// and stretch, turning principal axes, from a plastically deformed state) agrees with
/// central differences of the update's full stress to 1e-5 relative.
#[test]
fn consistent_tangent_matches_finite_differences() {
    let law = law(HARDENING);
    let mut state = vec![0.0; law.state_layout().size()];
    law.init_state(&mut state);
    let f0 = Matrix3::new(1.3, 0.2, 0.0, 0.0, 0.85, 0.1, 0.05, 0.0, 0.92);
    let (_, s_mid) = step(
        &law,
        &Matrix3::identity(),
        &f0,
        0.1,
        &state,
        TangentRequest::StressOnly,
    );
    assert!(s_mid[PEEQ] > 0.0);
    let f1 = Matrix3::new(1.42, 0.25, 0.03, -0.02, 0.8, 0.15, 0.06, 0.01, 0.9);
    let stress_at = |f: &Matrix3<f64>, request| step(&law, &f0, f, 0.1, &s_mid, request);
    let (out, s1) = stress_at(&f1, TangentRequest::Consistent);
    assert!(s1[PEEQ] > s_mid[PEEQ], "the increment must be plastic");
    let tangent = out.full_tangent().unwrap();
    let c = f1.transpose() * f1;
    let rotation = f1 * stretch_tensor(&c).unwrap().try_inverse().unwrap();
    let h = 1e-5;
    let mut worst: f64 = 0.0;
    for (column, &(k, l)) in VOIGT.iter().enumerate() {
        let mut columns = [Matrix3::zeros(); 2];
        for (side, sign) in [1.0, -1.0].into_iter().enumerate() {
            let mut perturbed = c;
            if k == l {
                perturbed[(k, k)] += sign * 2.0 * h;
            } else {
                perturbed[(k, l)] += sign * h;
                perturbed[(l, k)] += sign * h;
            }
            let u = stretch_tensor(&perturbed).unwrap();
            columns[side] = stress_at(&(rotation * u), TangentRequest::StressOnly)
                .0
                .full_stress();
        }
        let derivative = (columns[0] - columns[1]) / (2.0 * h);
        for (row, &(i, j)) in VOIGT.iter().enumerate() {
            worst = worst.max((tangent[(row, column)] - derivative[(i, j)]).abs());
        }
    }
    let relative = worst / tangent.amax();
    assert!(relative < 1e-5, "relative tangent error {relative:e}");
}

/// The network's analytic tangent at `f` from (`c_plastic`, `alpha`) against the central
/// differences of its converged update in C (Miehe 1996, the perturbation the law used
/// before the analytic tangent, kept here as the check): the largest difference relative to
/// the largest modulus, and Δγ (elastic when 0).
fn analytic_against_perturbed(
    law: &PlasticNetwork,
    f: &Matrix3<f64>,
    c_plastic: &Matrix3<f64>,
    alpha: f64,
) -> (f64, f64) {
    let update = law.network(f, c_plastic, alpha, true).unwrap();
    let analytic = update.tangent.unwrap();
    let c = f.transpose() * f;
    let perturbed = crate::material::kinematics::tangent_by_perturbation(&c, 1e-5, |u| {
        Ok(law.network(u, c_plastic, alpha, false)?.stress)
    })
    .unwrap();
    (
        (analytic - perturbed).amax() / perturbed.amax(),
        update.plastic_increment,
    )
}

/// One point of the tangent check: the law, F, the start state and whether it flows.
struct Point<'a> {
    name: &'a str,
    law: &'a PlasticNetwork,
    f: Matrix3<f64>,
    c_plastic: Matrix3<f64>,
    alpha: f64,
    plastic: bool,
}

/// Requirement (issue 6, item 3): the analytic algorithmic tangent of the network equals
/// the central differences of its update to 1e-6 relative: elastic points (a general F
/// halfway back from a flowed state, inside the yield surface; a uniaxial one with two equal trial
/// eigenvalues), plastic points (a general F with turning axes and hardening; one large
/// uniaxial increment to +50 % and −50 % log strain with the stiff, weak network of the
/// HNBR fit, two equal eigenvalues, the coalescent limit; a large general increment), and
/// the tangent is objective (F and R F give the same dS/dE).
#[test]
fn analytic_tangent_equals_the_perturbed_update() {
    let flowed = {
        let law = law(HARDENING);
        let mut state = vec![0.0; law.state_layout().size()];
        law.init_state(&mut state);
        let f0 = Matrix3::new(1.3, 0.2, 0.0, 0.0, 0.85, 0.1, 0.05, 0.0, 0.92);
        let (_, s) = step(
            &law,
            &Matrix3::identity(),
            &f0,
            0.1,
            &state,
            TangentRequest::StressOnly,
        );
        assert!(s[PEEQ] > 0.0);
        (read_symmetric(&s[..6]), s[PEEQ], f0)
    };
    let (cp, alpha, f0) = flowed;
    let hardening = law(HARDENING);
    let weak = law(PlasticConstants {
        stiffness_ratio: 10.0,
        yield_stress: 0.024,
        hardening: 0.0,
    });
    let identity = Matrix3::identity();
    // A rotation about a tilted axis, for objectivity.
    let rotation = nalgebra::Rotation3::from_axis_angle(
        &nalgebra::Unit::new_normalize(Vector3::new(0.3, -0.5, 0.8)),
        0.7,
    )
    .into_inner();
    let cases = [
        Point {
            name: "elastic, general F",
            law: &hardening,
            f: (f0 + identity) * 0.5,
            c_plastic: cp,
            alpha,
            plastic: false,
        },
        Point {
            name: "elastic, uniaxial",
            law: &hardening,
            f: isochoric_uniaxial(1.05),
            c_plastic: identity,
            alpha: 0.0,
            plastic: false,
        },
        Point {
            name: "plastic, general F",
            law: &hardening,
            f: Matrix3::new(1.42, 0.25, 0.03, -0.02, 0.8, 0.15, 0.06, 0.01, 0.9),
            c_plastic: cp,
            alpha,
            plastic: true,
        },
        Point {
            name: "plastic, large uniaxial +50 %",
            law: &weak,
            f: isochoric_uniaxial(0.5f64.exp()),
            c_plastic: identity,
            alpha: 0.0,
            plastic: true,
        },
        Point {
            name: "plastic, large uniaxial −50 %",
            law: &weak,
            f: isochoric_uniaxial((-0.5f64).exp()),
            c_plastic: identity,
            alpha: 0.0,
            plastic: true,
        },
        Point {
            name: "plastic, large general",
            law: &weak,
            f: Matrix3::new(1.6, 0.4, 0.1, -0.1, 0.7, 0.3, 0.2, 0.05, 1.1),
            c_plastic: identity,
            alpha: 0.0,
            plastic: true,
        },
        Point {
            name: "plastic, large general, rotated",
            law: &weak,
            f: rotation * Matrix3::new(1.6, 0.4, 0.1, -0.1, 0.7, 0.3, 0.2, 0.05, 1.1),
            c_plastic: identity,
            alpha: 0.0,
            plastic: true,
        },
    ];
    for Point {
        name,
        law,
        f,
        c_plastic,
        alpha,
        plastic,
    } in cases
    {
        let (error, dg) = analytic_against_perturbed(law, &f, &c_plastic, alpha);
        assert_eq!(dg > 0.0, plastic, "{name}: Δγ = {dg}");
        assert!(error < 1e-6, "{name}: relative difference {error:e}");
    }
}

/// Requirement: on a `*HYSTERESIS` base the material is networks A and B as before plus the
/// plastic network: the stress is Bergström–Boyce's plus the network's alone (to 1e-12),
/// the creep state evolves as without the network, and the network's force-only (explicit)
/// update is its implicit one (the return map is the same; network B's explicit update is
/// its own forward Euler).
#[test]
fn on_a_hysteresis_base_the_networks_add() {
    let creep = HysteresisConstants {
        scaling: 1.6,
        creep_parameter: 0.5,
        stress_exponent: 4.0,
        creep_strain_exponent: -1.0,
        regularisation: 0.01,
        effective_stress: EffectiveStress::Mises,
    };
    let bb = || BergstromBoyce::new(Box::new(neo_hooke()), creep).unwrap();
    let combined = PlasticNetwork::new(Box::new(bb()), Box::new(neo_hooke()), HARDENING).unwrap();
    let alone = law(HARDENING);
    assert_eq!(combined.state_layout().size(), 15);
    let mut s = vec![0.0; 15];
    combined.init_state(&mut s);
    let mut s_bb = vec![0.0; 7];
    bb().init_state(&mut s_bb);
    let mut s_p = vec![0.0; 8];
    alone.init_state(&mut s_p);
    let mut f0 = Matrix3::identity();
    for i in 1..=20 {
        let t = i as f64 / 20.0;
        let mut f1 = isochoric_uniaxial(1.0 + 0.6 * (std::f64::consts::PI * t).sin());
        f1[(0, 1)] = 0.1 * t;
        let (out, s1) = step(&combined, &f0, &f1, 0.05, &s, TangentRequest::StressOnly);
        let (explicit, _) = step(&alone, &f0, &f1, 0.05, &s_p, TangentRequest::None);
        let (out_bb, s1_bb) = step(&bb(), &f0, &f1, 0.05, &s_bb, TangentRequest::StressOnly);
        let (out_p, s1_p) = step(&alone, &f0, &f1, 0.05, &s_p, TangentRequest::StressOnly);
        let mut a = MaterialResponse::default();
        let input = MaterialInput {
            f0: &f0,
            f1: &f1,
            dt: 0.05,
            time: 0.0,
        };
        let _ = Material::update(
            &neo_hooke(),
            &input,
            &[],
            &mut [],
            TangentRequest::None,
            &mut a,
        );
        let expected = out_bb.stress_iso + out_p.stress_iso - a.stress_iso;
        assert!((out.stress_iso - expected).amax() < 1e-12 * expected.amax());
        assert_eq!(explicit.stress_iso, out_p.stress_iso);
        assert_eq!(&s1[..7], &s1_bb[..]);
        assert_eq!(&s1[7..], &s1_p[..]);
        let dissipated = out_bb.energy.creep_dissipated + out_p.energy.creep_dissipated;
        assert!((out.energy.creep_dissipated - dissipated).abs() <= 1e-14);
        (s, s_bb, s_p, f0) = (s1, s1_bb, s1_p, f1);
    }
    assert!(
        s[7 + PEEQ] > 0.0 && s[6] > 0.0,
        "both mechanisms must be active"
    );
}

/// Requirement: invalid constants are refused with the rule they break.
#[test]
fn invalid_constants_are_refused() {
    for (k, what) in [
        (
            PlasticConstants {
                stiffness_ratio: -1.0,
                ..HARDENING
            },
            "r must",
        ),
        (
            PlasticConstants {
                yield_stress: 0.0,
                ..HARDENING
            },
            "yield stress",
        ),
        (
            PlasticConstants {
                hardening: -0.1,
                ..HARDENING
            },
            "H must",
        ),
    ] {
        let error =
            PlasticNetwork::new(Box::new(neo_hooke()), Box::new(neo_hooke()), k).unwrap_err();
        assert!(error.contains(what), "{error}");
    }
}

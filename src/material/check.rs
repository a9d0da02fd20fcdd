//! Finite-difference consistency checks of a material (used by the per-law tests and later by
//! `tread check --numerics`):
//!
//! - stress: S = 2 ∂ψ/∂C, with ψ = SENER (`Energies::stored`);
//! - tangent: dS/dE (Voigt, engineering shear) against central differences of S in E.
//!
//! Both use fourth-order central differences, f'(0) ≈ (−f(2h) + 8f(h) − 8f(−h) + f(−2h))/(12h),
//! perturbing C symmetrically by h = 1e-3 min eig(C) and evaluating the material at F = Lᵀ with C = L Lᵀ (Cholesky),
//! which is valid for any law that depends on F through C only. Errors are relative:
//! max |FD − analytic| / max(max |analytic|, floor) with floor = 1e-6 μ0.

use nalgebra::{Matrix3, Matrix6};

use super::kinematics::VOIGT;
use super::{Material, MaterialInput, MaterialResponse, Outcome, TangentRequest};

/// Relative step of the finite differences (times the smallest eigenvalue of C).
pub const RELATIVE_STEP: f64 = 1e-3;

/// FD step: `RELATIVE_STEP` times the smallest eigenvalue of C, so that strongly stretched
/// states (one small principal stretch) are not perturbed by a large fraction.
fn step_for(c: &Matrix3<f64>) -> f64 {
    RELATIVE_STEP * super::eigen3::symmetric_eigen3(c).eigenvalues.min()
}

/// Evaluate a stateless material at F (state slices empty).
pub fn evaluate(
    material: &dyn Material,
    f: &Matrix3<f64>,
    request: TangentRequest,
) -> Result<MaterialResponse, String> {
    let f0 = Matrix3::identity();
    let input = MaterialInput {
        f0: &f0,
        f1: f,
        dt: 1.0,
        time: 1.0,
    };
    let mut out = MaterialResponse::default();
    let state_size = material.state_layout().size();
    let mut s0 = vec![0.0; state_size];
    material.init_state(&mut s0);
    let mut s1 = s0.clone();
    match material.update(&input, &s0, &mut s1, request, &mut out) {
        Outcome::Converged => Ok(out),
        Outcome::Unreliable { reason } | Outcome::Failed { reason } => Err(reason),
    }
}

/// A deformation gradient with Fᵀ F = C (upper-triangular, det > 0).
pub fn gradient_from_right_cauchy_green(c: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    c.cholesky().map(|chol| chol.l().transpose())
}

fn five_point(
    f: impl Fn(f64) -> Result<Matrix3<f64>, String>,
    h: f64,
) -> Result<Matrix3<f64>, String> {
    Ok((f(-2.0 * h)? - f(2.0 * h)? + (f(h)? - f(-h)?) * 8.0) / (12.0 * h))
}

fn relative_error(difference: f64, reference: f64, floor: f64) -> f64 {
    difference / reference.max(floor)
}

fn floor_of(material: &dyn Material) -> f64 {
    let (mu0, _) = material.initial_moduli();
    (1e-6 * mu0.abs()).max(1e-300)
}

/// Max relative error of the full PK2 stress against 2 ∂ψ/∂C at F.
pub fn stress_error(material: &dyn Material, f: &Matrix3<f64>) -> Result<f64, String> {
    let c = f.transpose() * f;
    let exact = evaluate(material, f, TangentRequest::None)?.full_stress();
    let h = step_for(&c);
    let mut fd = Matrix3::zeros();
    for &(i, j) in &VOIGT {
        // Perturbing C_ij and C_ji together by h gives dψ = (∂ψ/∂C_ij + ∂ψ/∂C_ji) h = S_ij h
        // off the diagonal; on the diagonal dψ = ∂ψ/∂C_ii h = S_ii h / 2.
        let energy_at = |t: f64| -> Result<Matrix3<f64>, String> {
            let mut perturbed = c;
            perturbed[(i, j)] += t;
            if i != j {
                perturbed[(j, i)] += t;
            }
            let g = gradient_from_right_cauchy_green(&perturbed)
                .ok_or("perturbed C is not positive definite")?;
            let energy = evaluate(material, &g, TangentRequest::None)?.energy.stored;
            Ok(Matrix3::from_element(energy))
        };
        let derivative = five_point(energy_at, h)?[(0, 0)];
        let value = if i == j { 2.0 * derivative } else { derivative };
        fd[(i, j)] = value;
        fd[(j, i)] = value;
    }
    Ok(relative_error(
        (fd - exact).amax(),
        exact.amax(),
        floor_of(material),
    ))
}

/// FD of dS/dE where S is `stress_of(response)`, column by column in Voigt order.
fn tangent_fd(
    material: &dyn Material,
    c: &Matrix3<f64>,
    stress_of: impl Fn(&MaterialResponse) -> Matrix3<f64>,
) -> Result<Matrix6<f64>, String> {
    tangent_fd_of(
        |g| evaluate(material, g, TangentRequest::None),
        c,
        stress_of,
    )
}

/// FD of dS/dE with the material evaluated by `evaluate` (a stateless law, or a law from a
/// fixed start state).
fn tangent_fd_of(
    evaluate: impl Fn(&Matrix3<f64>) -> Result<MaterialResponse, String>,
    c: &Matrix3<f64>,
    stress_of: impl Fn(&MaterialResponse) -> Matrix3<f64>,
) -> Result<Matrix6<f64>, String> {
    let h = step_for(c);
    let mut fd = Matrix6::zeros();
    for (column, &(k, l)) in VOIGT.iter().enumerate() {
        // Column b = dS/dE_b with engineering shear: diagonal E_kk += t (C_kk += 2t); shear
        // γ_kl += t, i.e. E_kl = E_lk += t/2 (C_kl = C_lk += t).
        let stress_at = |t: f64| -> Result<Matrix3<f64>, String> {
            let mut perturbed = *c;
            if k == l {
                perturbed[(k, k)] += 2.0 * t;
            } else {
                perturbed[(k, l)] += t;
                perturbed[(l, k)] += t;
            }
            let g = gradient_from_right_cauchy_green(&perturbed)
                .ok_or("perturbed C is not positive definite")?;
            Ok(stress_of(&evaluate(&g)?))
        };
        let derivative = five_point(stress_at, h)?;
        for (row, &(i, j)) in VOIGT.iter().enumerate() {
            fd[(row, column)] = derivative[(i, j)];
        }
    }
    Ok(fd)
}

/// Max relative error of the full tangent (isochoric + volumetric, the latter from
/// [`super::kinematics::volumetric_tangent`]) against FD of the full stress.
pub fn tangent_error(material: &dyn Material, f: &Matrix3<f64>) -> Result<f64, String> {
    let c = f.transpose() * f;
    let exact = evaluate(material, f, TangentRequest::Consistent)?
        .full_tangent()
        .ok_or("no tangent returned")?;
    let fd = tangent_fd(material, &c, MaterialResponse::full_stress)?;
    Ok(relative_error(
        (fd - exact).amax(),
        exact.amax(),
        floor_of(material),
    ))
}

/// A material evaluated over one increment of length `dt` from the start state `s0` (the
/// end state is discarded): for the tangent checks of laws with internal state.
pub fn evaluate_from(
    material: &dyn Material,
    s0: &[f64],
    dt: f64,
    f: &Matrix3<f64>,
    request: TangentRequest,
) -> Result<MaterialResponse, String> {
    let f0 = Matrix3::identity();
    let input = MaterialInput {
        f0: &f0,
        f1: f,
        dt,
        time: dt,
    };
    let mut out = MaterialResponse::default();
    let mut s1 = s0.to_vec();
    match material.update(&input, s0, &mut s1, request, &mut out) {
        Outcome::Converged => Ok(out),
        Outcome::Unreliable { reason } | Outcome::Failed { reason } => Err(reason),
    }
}

/// Max relative error of the full consistent tangent of one increment (start state `s0`,
/// length `dt`, end deformation `f`) against FD of the full stress of the same increment.
/// Valid for laws whose state and stress depend on F through C only.
pub fn tangent_error_from_state(
    material: &dyn Material,
    s0: &[f64],
    dt: f64,
    f: &Matrix3<f64>,
) -> Result<f64, String> {
    let c = f.transpose() * f;
    let exact = evaluate_from(material, s0, dt, f, TangentRequest::Consistent)?
        .full_tangent()
        .ok_or("no tangent returned")?;
    let fd = tangent_fd_of(
        |g| evaluate_from(material, s0, dt, g, TangentRequest::None),
        &c,
        MaterialResponse::full_stress,
    )?;
    Ok(relative_error(
        (fd - exact).amax(),
        exact.amax(),
        floor_of(material),
    ))
}

/// Max relative error of the isochoric tangent against FD of the isochoric stress.
pub fn isochoric_tangent_error(material: &dyn Material, f: &Matrix3<f64>) -> Result<f64, String> {
    let c = f.transpose() * f;
    let exact = evaluate(material, f, TangentRequest::Consistent)?
        .tangent_iso
        .ok_or("no tangent returned")?;
    let fd = tangent_fd(material, &c, |response| response.stress_iso)?;
    Ok(relative_error(
        (fd - exact).amax(),
        exact.amax(),
        floor_of(material),
    ))
}

/// A tiny deterministic generator (SplitMix64) for reproducible test states.
#[derive(Clone, Debug)]
pub struct SplitMix64(pub u64);

impl SplitMix64 {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [−1, 1).
    pub fn symmetric_unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }

    /// F = I + amplitude · random, redrawn until det F > 0.2.
    pub fn deformation_gradient(&mut self, amplitude: f64) -> Matrix3<f64> {
        loop {
            let f =
                Matrix3::identity() + Matrix3::from_fn(|_, _| amplitude * self.symmetric_unit());
            if f.determinant() > 0.2 {
                return f;
            }
        }
    }

    /// A random rotation.
    pub fn rotation(&mut self) -> Matrix3<f64> {
        let axis = nalgebra::Vector3::from_fn(|_, _| 3.0 * self.symmetric_unit());
        nalgebra::Rotation3::from_scaled_axis(axis).into_inner()
    }
}

/// Generates the consistency tests of one law (each requirement one test):
/// `material_consistency_tests!(name, || -> impl Material { ... });`
/// FD stress and tangent at seeded random F (rel. err. < 1e-6), zero stress at F = I,
/// objectivity S(RF) = S(F), major symmetry of the tangent and symmetry of S.
#[macro_export]
macro_rules! material_consistency_tests {
    ($name:ident, $make:expr) => {
        mod $name {
            #[allow(unused_imports)]
            use super::*;
            use nalgebra::Matrix3;
            use $crate::material::check::{self, SplitMix64};
            use $crate::material::{Material, TangentRequest};

            const TOLERANCE: f64 = 1e-6;
            const SAMPLES: usize = 12;

            fn material() -> Box<dyn Material> {
                Box::new(($make)())
            }

            fn gradients() -> Vec<Matrix3<f64>> {
                let mut rng = SplitMix64(0x7EAD_u64 ^ stringify!($name).len() as u64);
                (0..SAMPLES)
                    .map(|sample| {
                        rng.deformation_gradient(0.1 + 0.4 * sample as f64 / SAMPLES as f64)
                    })
                    .collect()
            }

            /// Requirement: S = 2 ∂ψ/∂C (ψ = SENER) to 1e-6 at random F.
            #[test]
            fn stress_is_energy_derivative() {
                let law = material();
                let worst = gradients()
                    .iter()
                    .map(|f| check::stress_error(law.as_ref(), f).unwrap())
                    .fold(0.0, f64::max);
                eprintln!("{}: max FD stress error {worst:.2e}", stringify!($name));
                assert!(worst < TOLERANCE, "FD stress error {worst:e}");
            }

            /// Requirement: dS/dE (full and isochoric) = FD of S to 1e-6 at random F.
            #[test]
            fn tangent_is_stress_derivative() {
                let law = material();
                let mut worst: f64 = 0.0;
                for f in gradients() {
                    worst = worst.max(check::tangent_error(law.as_ref(), &f).unwrap());
                    worst = worst.max(check::isochoric_tangent_error(law.as_ref(), &f).unwrap());
                }
                eprintln!("{}: max FD tangent error {worst:.2e}", stringify!($name));
                assert!(worst < TOLERANCE, "FD tangent error {worst:e}");
            }

            /// Requirement: the reference state is stress free, with zero energy.
            #[test]
            fn stress_free_at_identity() {
                let law = material();
                let response = check::evaluate(
                    law.as_ref(),
                    &Matrix3::identity(),
                    TangentRequest::Consistent,
                )
                .unwrap();
                let (mu0, _) = law.initial_moduli();
                assert!(response.full_stress().amax() < 1e-12 * mu0);
                assert!(response.energy.stored.abs() < 1e-12 * mu0);
                let tangent_error =
                    check::tangent_error(law.as_ref(), &Matrix3::identity()).unwrap();
                assert!(
                    tangent_error < TOLERANCE,
                    "tangent at F = I: {tangent_error:e}"
                );
            }

            /// Requirement: S and ψ are unchanged under F → R F.
            #[test]
            fn objective() {
                let law = material();
                let mut rng = SplitMix64(99);
                for f in gradients() {
                    let rotated = rng.rotation() * f;
                    let a = check::evaluate(law.as_ref(), &f, TangentRequest::None).unwrap();
                    let b = check::evaluate(law.as_ref(), &rotated, TangentRequest::None).unwrap();
                    let scale = a.full_stress().amax().max(1e-300);
                    assert!((a.full_stress() - b.full_stress()).amax() < 1e-10 * scale);
                    assert!(
                        (a.energy.stored - b.energy.stored).abs()
                            <= 1e-10 * a.energy.stored.abs().max(1e-300)
                    );
                }
            }

            /// Requirement: tangent major symmetry (hyperelastic) and stress symmetry; minor
            /// symmetry is built into the Voigt form and checked by the FD columns.
            #[test]
            fn tangent_symmetric() {
                let law = material();
                for f in gradients() {
                    let response =
                        check::evaluate(law.as_ref(), &f, TangentRequest::Consistent).unwrap();
                    let tangent = response.full_tangent().unwrap();
                    let asymmetry = (tangent - tangent.transpose()).amax();
                    assert!(
                        asymmetry < 1e-10 * tangent.amax(),
                        "asymmetry {asymmetry:e}"
                    );
                    let stress = response.full_stress();
                    assert!(
                        (stress - stress.transpose()).amax() < 1e-12 * stress.amax().max(1e-300)
                    );
                }
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use crate::material::hyperelastic::{
        ArrudaBoyce, Ogden, Polynomial, ReducedPolynomial, StVenantKirchhoff,
    };

    material_consistency_tests!(neo_hooke, || ReducedPolynomial::neo_hooke(0.5, 0.1)
        .unwrap());
    material_consistency_tests!(neo_hooke_stiff_bulk, || ReducedPolynomial::neo_hooke(
        1.2, 1e-3
    )
    .unwrap());
    material_consistency_tests!(neo_hooke_incompressible, || ReducedPolynomial::neo_hooke(
        0.5, 0.0
    )
    .unwrap());
    material_consistency_tests!(mooney_rivlin, || Polynomial::mooney_rivlin(0.3, 0.1, 0.05)
        .unwrap());
    material_consistency_tests!(mooney_rivlin_negative_c01, || Polynomial::mooney_rivlin(
        0.6, -0.1, 0.2
    )
    .unwrap());
    material_consistency_tests!(polynomial_n2, || Polynomial::new(
        &[
            (1, 0, 0.3),
            (0, 1, 0.05),
            (2, 0, 0.02),
            (1, 1, -0.01),
            (0, 2, 0.004)
        ],
        &[0.1, 0.5]
    )
    .unwrap());
    material_consistency_tests!(polynomial_n3, || Polynomial::new(
        &[
            (1, 0, 0.3),
            (0, 1, 0.05),
            (2, 0, 0.02),
            (1, 1, -0.01),
            (0, 2, 0.004),
            (3, 0, 0.001),
            (2, 1, 0.0005),
            (1, 2, -0.0002),
            (0, 3, 0.0001)
        ],
        &[0.1, 0.5, 2.0]
    )
    .unwrap());
    material_consistency_tests!(yeoh, || ReducedPolynomial::yeoh(
        0.5,
        -0.01,
        0.0005,
        &[0.05, 0.2, 1.0]
    )
    .unwrap());
    material_consistency_tests!(reduced_polynomial_n6, || ReducedPolynomial::new(
        &[0.4, 0.02, -0.003, 0.0004, 2e-5, 1e-6],
        &[0.1, 0.0, 0.3, 0.0, 1.0, 0.0]
    )
    .unwrap());
    material_consistency_tests!(arruda_boyce, || ArrudaBoyce::new(0.8, 3.0, 0.05).unwrap());
    material_consistency_tests!(arruda_boyce_short_chains, || ArrudaBoyce::new(
        2.0, 2.0, 0.5
    )
    .unwrap());
    material_consistency_tests!(ogden_n1, || Ogden::new(&[(0.6, 2.5)], &[0.1]).unwrap());
    material_consistency_tests!(ogden_n3, || Ogden::new(
        &[(0.63, 1.3), (0.0012, 5.0), (-0.01, -2.0)],
        &[0.05, 0.1, 0.3]
    )
    .unwrap());
    material_consistency_tests!(ogden_negative_alpha, || Ogden::new(
        &[(-0.4, -1.5), (1.0, 2.0)],
        &[0.2]
    )
    .unwrap());
    material_consistency_tests!(st_venant_kirchhoff, || StVenantKirchhoff::new(10.0, 0.3)
        .unwrap());
}

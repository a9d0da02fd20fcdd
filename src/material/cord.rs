//! Cord laws: the axial response of a rebar cord as a function of its stretch λ (current
//! over reference length of the cord fibre). A cord is a thin fibre, free laterally, so a
//! three-dimensional law enters it in **uniaxial stress** (Abaqus Analysis User's Guide,
//! "Defining rebar as an element property": rebar carry axial force only, and the Theory
//! Manual, "Rebar modeling in three dimensions": the rebar material is evaluated in its own
//! one-dimensional stress state; Holzapfel, Nonlinear Solid Mechanics, 2000, ch. 6, for
//! compressible isotropic laws in principal stretches with the decoupled energy
//! W̄(C̄) + U(J): uniaxial tension is σ₂ = σ₃ = 0 with λ₂ = λ₃ = λ_t).
//!
//! Here in `material` rather than in `element::rebar` because it is a reduction of a
//! constitutive law (like [`super::homogeneous`]) that knows nothing of the host element:
//! the cord kinematics (`element::rebar`) only need a stress and a modulus at a stretch.
//!
//! Measures (those of the linear cord that came first, so that its results stay
//! bit-identical): the strain is logarithmic, ε = ln λ (Abaqus's rebar strain), and a law
//! returns the axial stress conjugate to it per unit **reference** volume,
//!
//! ```text
//! τ = λ dW/dλ = λ P        (P the nominal stress: force / reference area)
//! m = dτ/dε = λ dτ/dλ = λ P + λ² dP/dλ
//! W                        (stored energy per unit reference volume)
//! ```
//!
//! τ is the axial Kirchhoff stress; for the volume-preserving cord the linear law describes
//! it is also the Cauchy stress. The cord force is A P = A τ/λ in every law (A the
//! reference bar area): RBFOR.
//!
//! - [`CordLaw::Linear`] (`*ELASTIC` E; ν unused): τ = E ε, m = E, W = ½ E ε².
//! - [`CordLaw::Hyperelastic`] (`*HYPERELASTIC`, any form): F = diag(λ, λ_t, λ_t) with the
//!   lateral stretch λ_t from S₂₂ = 0 (PK2, equivalently zero lateral Cauchy stress). With
//!   c = (λ², λ_t², λ_t²) the principal values of C, S_i = S_iso,i + J U'(J)/c_i and the
//!   normal block D_ij = dS_i/dE_j = D_iso,ij + (J U' + J² U'')/(c_i c_j) − 2 δ_ij J U'/c_i²
//!   (Holzapfel eq. 6.166 in principal axes). Newton on c₂ with dS₂/dc₂ = ½ (D₂₂ + D₂₃),
//!   started from the small-strain estimate λ_t = λ^{−ν₀} and safeguarded by bisection.
//!   The total axial tangent follows from the implicit-function theorem on S₂(E₁, E₂) = 0:
//!   dE₂/dE₁ = −D₂₁/(D₂₂ + D₂₃), dS₁/dE₁ = D₁₁ − 2 D₁₂ D₂₁/(D₂₂ + D₂₃); then P = λ S₁ and
//!   dP/dλ = S₁ + λ² dS₁/dE₁. Incompressible laws (all D_i = 0): λ_t = λ^{−1/2}, J = 1, the
//!   pressure from S₂ = 0: S₁ = S_iso,1 − λ⁻³ S_iso,2, differentiated along c = (λ², 1/λ, 1/λ).
//!   W = W̄ + U(J), and dW/dλ = P at the solved λ_t (∂W/∂λ_t ∝ S₂ = 0).
//!
//! Compression: both laws carry it (the linear cord always did; no buckling model).
//!
//! Under small kinematics (NLGEOM=NO) the cord strain is ε = a₀·∇u a₀ and, as the solid
//! elements do, a nonlinear law is evaluated at the stretch whose Green strain is ε,
//! λ = √(1 + 2ε), its PK2 stress S₁ = P/λ taken as the stress and dS₁/dE₁ = (m − 2τ)/λ⁴ as
//! the modulus; the linear law is σ = E ε.

use super::hyperelastic::Hyperelastic;
use nalgebra::{Matrix3, Vector3};
use std::sync::Arc;

/// The axial response of a cord law at one stretch (see the module docs for the measures).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AxialResponse {
    /// τ = λ P (finite kinematics) or the small-strain stress σ.
    pub stress: f64,
    /// dτ/d ln λ (finite) or dσ/dε (small).
    pub modulus: f64,
    /// Stored energy per unit reference volume.
    pub energy: f64,
}

impl AxialResponse {
    /// Nominal stress P = τ/λ and its derivative dP/dλ = (m − τ)/λ² at stretch λ.
    pub fn nominal(&self, stretch: f64) -> (f64, f64) {
        (
            self.stress / stretch,
            (self.modulus - self.stress) / (stretch * stretch),
        )
    }
}

/// The material of a cord.
#[derive(Clone, Debug)]
pub enum CordLaw {
    /// `*ELASTIC`: linear in the log strain, τ = E ln λ.
    Linear { modulus: f64 },
    /// `*HYPERELASTIC` in uniaxial stress.
    Hyperelastic(UniaxialStress),
}

impl CordLaw {
    /// The response at stretch λ > 0 (finite kinematics). NaN stress when the lateral
    /// equilibrium cannot be solved (the solver then cuts back).
    #[inline]
    pub fn finite(&self, stretch: f64) -> AxialResponse {
        match self {
            CordLaw::Linear { modulus } => {
                let strain = stretch.ln();
                AxialResponse {
                    stress: modulus * strain,
                    modulus: *modulus,
                    energy: 0.5 * modulus * strain * strain,
                }
            }
            CordLaw::Hyperelastic(law) => law.response(stretch),
        }
    }

    /// The response at the small strain ε (NLGEOM=NO).
    #[inline]
    pub fn small(&self, strain: f64) -> AxialResponse {
        match self {
            CordLaw::Linear { modulus } => AxialResponse {
                stress: modulus * strain,
                modulus: *modulus,
                energy: 0.5 * modulus * strain * strain,
            },
            CordLaw::Hyperelastic(law) => {
                let stretch = (1.0 + 2.0 * strain).max(0.0).sqrt();
                let r = law.response(stretch);
                let l2 = stretch * stretch;
                AxialResponse {
                    stress: r.stress / l2,
                    modulus: (r.modulus - 2.0 * r.stress) / (l2 * l2),
                    energy: r.energy,
                }
            }
        }
    }

    /// The small-strain axial (Young's) modulus at the reference state, for the explicit
    /// stable increment: E, or for a hyperelastic law in uniaxial stress
    /// E₀ = 9 K₀ μ₀ / (3 K₀ + μ₀) (3 μ₀ when incompressible).
    pub fn initial_modulus(&self) -> f64 {
        match self {
            CordLaw::Linear { modulus } => *modulus,
            CordLaw::Hyperelastic(law) => law.initial_modulus(),
        }
    }
}

/// A hyperelastic law in uniaxial stress (the lateral stretch solved point by point).
#[derive(Clone, Debug)]
pub struct UniaxialStress {
    law: Arc<dyn Hyperelastic>,
    /// ν₀ = (3K₀ − 2μ₀)/(2(3K₀ + μ₀)): the start λ_t = λ^{−ν₀} of the lateral Newton.
    poisson: f64,
}

/// Newton iterations on the lateral stretch before giving up.
const MAX_LATERAL_ITERATIONS: usize = 60;

impl UniaxialStress {
    /// The law `law` in uniaxial stress; an error for a law without the split
    /// W̄(C̄) + U(J) (St Venant-Kirchhoff: cords with `*ELASTIC` take [`CordLaw::Linear`]).
    pub fn new(law: Arc<dyn Hyperelastic>) -> Result<Self, String> {
        if !law.has_volumetric_split() {
            return Err(format!(
                "{} has no volumetric split; give the cord *ELASTIC or a *HYPERELASTIC form",
                law.abaqus_name()
            ));
        }
        let (mu, k) = (law.initial_shear_modulus(), law.initial_bulk_modulus());
        let poisson = if law.fully_incompressible() || !k.is_finite() {
            0.5
        } else {
            (3.0 * k - 2.0 * mu) / (2.0 * (3.0 * k + mu))
        };
        Ok(UniaxialStress { law, poisson })
    }

    /// E₀ = 9 K₀ μ₀ / (3 K₀ + μ₀), 3 μ₀ for an incompressible law.
    pub fn initial_modulus(&self) -> f64 {
        let (mu, k) = (
            self.law.initial_shear_modulus(),
            self.law.initial_bulk_modulus(),
        );
        if self.law.fully_incompressible() || !k.is_finite() {
            3.0 * mu
        } else {
            9.0 * k * mu / (3.0 * k + mu)
        }
    }

    /// The lateral stretch λ_t at stretch λ (zero lateral stress), or None when the
    /// lateral Newton does not converge.
    pub fn lateral_stretch(&self, stretch: f64) -> Option<f64> {
        if self.law.fully_incompressible() {
            return Some(stretch.powf(-0.5));
        }
        self.solve_lateral(stretch * stretch).map(f64::sqrt)
    }

    /// τ, dτ/d ln λ and W at stretch λ.
    pub fn response(&self, stretch: f64) -> AxialResponse {
        let failed = AxialResponse {
            stress: f64::NAN,
            modulus: f64::NAN,
            energy: f64::NAN,
        };
        if !(stretch > 0.0 && stretch.is_finite()) {
            return failed;
        }
        let c1 = stretch * stretch;
        let (s1, ds1_de1, energy) = if self.law.fully_incompressible() {
            // J = 1: c = (λ², 1/λ, 1/λ), p from S₂ = 0.
            let c2 = 1.0 / stretch;
            let iso = self.law.isochoric_principal(&Vector3::new(c1, c2, c2));
            let (s, d) = (iso.stress, iso.tangent);
            let l3 = c1 * stretch;
            let s1 = s[0] - s[1] / l3;
            // dS_iso,i/dλ = Σ_j D_ij dc_j/(2 dλ), dc₁/dλ = 2λ, dc₂/dλ = dc₃/dλ = −1/λ².
            let rate = |i: usize| d[(i, 0)] * stretch - (d[(i, 1)] + d[(i, 2)]) * 0.5 / c1;
            let ds1_dl = rate(0) - rate(1) / l3 + 3.0 * s[1] / (l3 * stretch);
            // dS₁/dE₁ along the path: dE₁ = λ dλ.
            (s1, ds1_dl / stretch, iso.energy)
        } else {
            let Some(c2) = self.solve_lateral(c1) else {
                return failed;
            };
            let (s, d, energy) = self.state(c1, c2);
            let lateral = d[(1, 1)] + d[(1, 2)];
            (
                s[0],
                d[(0, 0)] - 2.0 * d[(0, 1)] * d[(1, 0)] / lateral,
                energy,
            )
        };
        let nominal = stretch * s1;
        let dnominal = s1 + c1 * ds1_de1;
        AxialResponse {
            stress: stretch * nominal,
            modulus: stretch * nominal + c1 * dnominal,
            energy,
        }
    }

    /// Principal PK2 stresses, the normal block of dS/dE and W at c = (c₁, c₂, c₂), with
    /// the volumetric part (compressible laws).
    fn state(&self, c1: f64, c2: f64) -> (Vector3<f64>, Matrix3<f64>, f64) {
        let c = Vector3::new(c1, c2, c2);
        let iso = self.law.isochoric_principal(&c);
        let j = (c1 * c2 * c2).sqrt();
        let vol = self.law.volumetric(j);
        let ju = j * vol.du_dj;
        let jj = ju + j * j * vol.d2u_dj2;
        let stress = iso.stress + c.map(|ci| ju / ci);
        let tangent = iso.tangent
            + Matrix3::from_fn(|i, k| {
                let diagonal = if i == k {
                    2.0 * ju / (c[i] * c[i])
                } else {
                    0.0
                };
                jj / (c[i] * c[k]) - diagonal
            });
        (stress, tangent, iso.energy + vol.energy)
    }

    /// c₂ = λ_t² with S₂(c₁, c₂, c₂) = 0: Newton from λ^{−2ν₀} inside a bracket that
    /// bisects (geometrically) when a step leaves it. S₂ grows with c₂ for the laws here
    /// (a positive lateral stiffness ½ (D₂₂ + D₂₃)).
    fn solve_lateral(&self, c1: f64) -> Option<f64> {
        let mut c2 = c1.powf(-self.poisson);
        let (mut lo, mut hi) = (0.0_f64, f64::INFINITY);
        for _ in 0..MAX_LATERAL_ITERATIONS {
            let (s, d, _) = self.state(c1, c2);
            let residual = s[1];
            if residual == 0.0 {
                return Some(c2);
            }
            if residual > 0.0 {
                hi = hi.min(c2);
            } else {
                lo = lo.max(c2);
            }
            let slope = 0.5 * (d[(1, 1)] + d[(1, 2)]);
            let newton = c2 - residual / slope;
            let next = if slope > 0.0 && newton > lo && newton < hi {
                newton
            } else if hi.is_finite() && lo > 0.0 {
                (lo * hi).sqrt()
            } else if hi.is_finite() {
                0.5 * hi
            } else {
                2.0 * lo
            };
            if !next.is_finite() {
                return None;
            }
            let converged = (next - c2).abs() <= 4.0 * f64::EPSILON * c2;
            c2 = next;
            if converged {
                return Some(c2);
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::hyperelastic::{
        ArrudaBoyce, Ogden, Polynomial, ReducedPolynomial, VolumetricResponse,
    };

    fn uniaxial(law: impl Hyperelastic + 'static) -> UniaxialStress {
        UniaxialStress::new(Arc::new(law)).unwrap()
    }

    fn stretches() -> impl Iterator<Item = f64> {
        (0..=44).map(|k| 0.8 + 0.05 * k as f64)
    }

    fn relative(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs().max(1e-300)
    }

    /// Requirement: incompressible neo-Hooke and Yeoh cords give the closed-form uniaxial
    /// nominal stress, P = 2 (λ − λ⁻²) Σ i C_i0 (I₁ − 3)^{i−1} with I₁ = λ² + 2/λ, to 1e-10
    /// relative for λ in 0.8..3 (λ = 1 excluded: P = 0 there).
    #[test]
    fn incompressible_laws_match_the_closed_form() {
        let (c10, c20, c30) = (0.5, -0.02, 0.003);
        let neo = uniaxial(ReducedPolynomial::neo_hooke(c10, 0.0).unwrap());
        let yeoh = uniaxial(ReducedPolynomial::yeoh(c10, c20, c30, &[0.0]).unwrap());
        for l in stretches().filter(|l| (l - 1.0).abs() > 1e-9) {
            let i1 = l * l + 2.0 / l;
            let exact_neo = 2.0 * c10 * (l - 1.0 / (l * l));
            let exact_yeoh = 2.0
                * (l - 1.0 / (l * l))
                * (c10 + 2.0 * c20 * (i1 - 3.0) + 3.0 * c30 * (i1 - 3.0).powi(2));
            let (p, _) = neo.response(l).nominal(l);
            assert!(
                relative(p, exact_neo) < 1e-10,
                "neo λ = {l}: {p} vs {exact_neo}"
            );
            let (p, _) = yeoh.response(l).nominal(l);
            assert!(
                relative(p, exact_yeoh) < 1e-10,
                "yeoh λ = {l}: {p} vs {exact_yeoh}"
            );
            let energy = c10 * (i1 - 3.0);
            assert!(relative(neo.response(l).energy, energy) < 1e-10);
            assert!((neo.lateral_stretch(l).unwrap() - l.powf(-0.5)).abs() < 1e-15);
        }
    }

    /// S₂₂ of `law` at F = diag(λ, a, a), straight from the material's full response.
    fn lateral_stress(law: &dyn Hyperelastic, stretch: f64, a: f64) -> (f64, f64) {
        use crate::material::{Material, MaterialInput, MaterialResponse, TangentRequest};
        let f = Matrix3::from_diagonal(&Vector3::new(stretch, a, a));
        let input = MaterialInput {
            f0: &f,
            f1: &f,
            dt: 1.0,
            time: 1.0,
        };
        let mut out = MaterialResponse::default();
        law.update(&input, &[], &mut [], TangentRequest::None, &mut out);
        let s = out.full_stress();
        (s[(0, 0)] * stretch, s[(1, 1)])
    }

    fn compressible_laws() -> Vec<(&'static str, Arc<dyn Hyperelastic>)> {
        vec![
            (
                "neo-Hooke D1 = 0.4",
                Arc::new(ReducedPolynomial::neo_hooke(0.5, 0.4).unwrap()),
            ),
            (
                "Yeoh D = 0.05, 0.01",
                Arc::new(ReducedPolynomial::yeoh(0.5, -0.02, 0.003, &[0.05, 0.01]).unwrap()),
            ),
            (
                "Mooney-Rivlin D1 = 0.2",
                Arc::new(Polynomial::mooney_rivlin(0.4, 0.1, 0.2).unwrap()),
            ),
            (
                "Ogden N = 2, D1 = 0.1",
                Arc::new(Ogden::new(&[(0.8, 2.2), (0.05, -1.5)], &[0.1]).unwrap()),
            ),
            (
                "Arruda-Boyce D = 0.3",
                Arc::new(ArrudaBoyce::new(1.0, 2.5, 0.3).unwrap()),
            ),
        ]
    }

    /// Requirement: for compressible laws (D > 0) the lateral stress at the solved λ_t is
    /// zero (to 1e-10 of μ₀, from the material's own full stress), and the axial nominal
    /// stress matches an independent bisection on S₂₂(λ_t) = 0 with the material's full
    /// response to 1e-10 relative; λ_t differs from the incompressible λ^{−1/2}.
    #[test]
    fn compressible_laws_have_zero_lateral_stress() {
        for (name, law) in compressible_laws() {
            let cord = UniaxialStress::new(law.clone()).unwrap();
            let mu = law.initial_shear_modulus();
            for l in stretches().filter(|l| (l - 1.0).abs() > 1e-9) {
                let a = cord.lateral_stretch(l).unwrap();
                let (p, s22) = lateral_stress(&*law, l, a);
                assert!(s22.abs() < 1e-10 * mu, "{name} λ = {l}: S22 = {s22}");
                let (mut lo, mut hi) = (0.05, 5.0);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if lateral_stress(&*law, l, mid).1 > 0.0 {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                let (exact, _) = lateral_stress(&*law, l, 0.5 * (lo + hi));
                let (nominal, _) = cord.response(l).nominal(l);
                assert!(
                    relative(nominal, exact) < 1e-10,
                    "{name} λ = {l}: {nominal} vs bisection {exact}"
                );
                assert!((nominal - p).abs() < 1e-12 * mu);
                assert!((a - l.powf(-0.5)).abs() > 1e-6, "{name} λ = {l}: λ_t = {a}");
            }
        }
    }

    /// Requirement: dP/dλ matches a central difference of P, and dW/dλ = P, to 1e-6, for
    /// every law (incompressible and compressible); dτ/dε likewise for the linear law.
    #[test]
    fn tangent_and_energy_are_consistent() {
        let mut laws = compressible_laws();
        laws.push((
            "neo-Hooke incompressible",
            Arc::new(ReducedPolynomial::neo_hooke(0.5, 0.0).unwrap()),
        ));
        laws.push((
            "Mooney-Rivlin incompressible",
            Arc::new(Polynomial::mooney_rivlin(0.4, 0.1, 0.0).unwrap()),
        ));
        laws.push((
            "Ogden incompressible",
            Arc::new(Ogden::new(&[(0.8, 2.2), (0.05, -1.5)], &[0.0]).unwrap()),
        ));
        let cords: Vec<(&str, CordLaw)> = laws
            .into_iter()
            .map(|(n, l)| (n, CordLaw::Hyperelastic(UniaxialStress::new(l).unwrap())))
            .chain([("linear", CordLaw::Linear { modulus: 3.0 })])
            .collect();
        let h = 1e-6;
        for (name, cord) in &cords {
            for l in stretches() {
                let r = cord.finite(l);
                let (p, dp) = r.nominal(l);
                let (pp, _) = cord.finite(l + h).nominal(l + h);
                let (pm, _) = cord.finite(l - h).nominal(l - h);
                let fd = (pp - pm) / (2.0 * h);
                assert!(
                    (fd - dp).abs() < 1e-6 * dp.abs().max(1.0),
                    "{name} λ = {l}: dP/dλ {dp} vs {fd}"
                );
                let dw = (cord.finite(l + h).energy - cord.finite(l - h).energy) / (2.0 * h);
                assert!(
                    (dw - p).abs() < 1e-6 * p.abs().max(1.0),
                    "{name} λ = {l}: dW/dλ {dw} vs P {p}"
                );
                // The small-kinematics response: dσ/dε and dW/dε = σ.
                let e = l - 1.0;
                let s = cord.small(e);
                let ds = (cord.small(e + h).stress - cord.small(e - h).stress) / (2.0 * h);
                let dw = (cord.small(e + h).energy - cord.small(e - h).energy) / (2.0 * h);
                assert!(
                    (ds - s.modulus).abs() < 1e-6 * s.modulus.abs().max(1.0),
                    "{name} ε = {e}"
                );
                assert!(
                    (dw - s.stress).abs() < 1e-6 * s.stress.abs().max(1.0),
                    "{name} ε = {e}"
                );
            }
            // At the reference state the axial modulus is E₀.
            let r = cord.finite(1.0);
            assert!(r.stress.abs() < 1e-12, "{name}: {r:?}");
            assert!(
                relative(r.modulus, cord.initial_modulus()) < 1e-9,
                "{name}: {} vs E0 {}",
                r.modulus,
                cord.initial_modulus()
            );
        }
    }

    /// Requirement: the linear law is the log-strain cord it always was.
    #[test]
    fn linear_law_is_unchanged() {
        let cord = CordLaw::Linear { modulus: 500.0 };
        let l: f64 = 1.3;
        let r = cord.finite(l);
        assert_eq!(r.stress, 500.0 * l.ln());
        assert_eq!(r.modulus, 500.0);
        assert_eq!(r.energy, 0.5 * 500.0 * l.ln() * l.ln());
        assert_eq!(cord.small(0.01).stress, 500.0 * 0.01);
    }

    /// A law whose lateral equilibrium has no solution with a positive lateral stretch is
    /// a NaN response, not a hang or a panic.
    #[test]
    fn unsolvable_lateral_equilibrium_is_nan() {
        #[derive(Debug)]
        struct Broken;
        impl Hyperelastic for Broken {
            fn abaqus_name(&self) -> &'static str {
                "BROKEN"
            }
            fn isochoric(
                &self,
                _c: &Matrix3<f64>,
                with_tangent: bool,
            ) -> crate::material::hyperelastic::IsochoricResponse {
                crate::material::hyperelastic::IsochoricResponse {
                    energy: 0.0,
                    stress: Matrix3::identity(),
                    tangent: with_tangent.then(nalgebra::Matrix6::zeros),
                }
            }
            fn volumetric(&self, _j: f64) -> VolumetricResponse {
                VolumetricResponse::default()
            }
            fn initial_shear_modulus(&self) -> f64 {
                1.0
            }
            fn initial_bulk_modulus(&self) -> f64 {
                1.0
            }
            fn fully_incompressible(&self) -> bool {
                false
            }
        }
        let cord = uniaxial(Broken);
        assert!(cord.response(1.2).stress.is_nan());
        assert!(cord.response(-1.0).stress.is_nan());
    }
}

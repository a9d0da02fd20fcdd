//! `*VISCOELASTIC, TIME=PRONY`: finite-strain linear viscoelasticity on top of any
//! `*HYPERELASTIC` law, the internal-variable form of Simo (1987) in the reference
//! configuration (Simo, *On a fully three-dimensional finite-strain viscoelastic damage
//! model*, CMAME 60 (1987) eqs. 3.10–3.12; Holzapfel, *Nonlinear Solid Mechanics* (2000)
//! §6.10; Abaqus Theory Manual, "Finite-strain viscoelasticity", which relaxes the
//! Kirchhoff stress instead: both coincide at small strain and under relaxation at fixed
//! deformation). The equations are written out in `docs/theory/viscoelastic.md`; in short,
//! with S⁰_iso(C) the isochoric PK2 stress of the instantaneous hyperelastic law:
//!
//! ```text
//! g_R(t) = 1 − Σ g_i (1 − exp(−t/τ_i)) = g_∞ + Σ g_i exp(−t/τ_i),   g_∞ = 1 − Σ g_i
//! S_iso(t) = ∫ g_R(t − s) dS⁰_iso(s)  =  g_∞ S⁰_iso(t) + Σ g_i H_i(t)
//! H_i(t)  = ∫ exp(−(t − s)/τ_i) dS⁰_iso(s)
//! ```
//!
//! and the volumetric response U(J) purely elastic (k_i = 0; the registry refuses k_i > 0).
//!
//! Integration: S⁰_iso is taken linear in time over the increment, which makes the
//! recursion exact (no midpoint rule):
//!
//! ```text
//! H_i,n+1 = exp(−Δt/τ_i) H_i,n + γ_i (S⁰_n+1 − S⁰_n),   γ_i = (τ_i/Δt)(1 − exp(−Δt/τ_i))
//! dS_iso/dE = (g_∞ + Σ g_i γ_i) dS⁰_iso/dE                        (consistent tangent)
//! ```
//!
//! Energies: the stored energy is that of the small-strain generalised Maxwell model with
//! shear modulus μ0 (branch i: a spring g_i μ0 and a dashpot of relaxation time τ_i), and
//! the dissipation is the work of the isochoric stress less the change of the stored
//! energy, so that ALLWK = ALLSE + ALLCD holds by construction:
//!
//! ```text
//! SENER = g_∞ W̄⁰ + U + Σ g_i H_i:H_i / (4 μ0)
//! ΔCENER = ½ (S_iso,n + S_iso,n+1) : (E_n+1 − E_n) − Δ(SENER − U)
//! ```
//!
//! (at small strain this is the dashpots' dissipation ∫ Σ g_i H_i:H_i/(2 μ0 τ_i) dt to
//! second order in Δt).

use nalgebra::{Matrix3, Vector6};

use super::hyperelastic::{voigt_vector, Hyperelastic, VolumetricResponse};
use super::kinematics::VOIGT;
use super::{Energies, Material, MaterialInput, MaterialResponse, Outcome, StateLayout};

/// Largest number of Prony terms (the state layout is a static table).
pub const MAX_TERMS: usize = 16;

/// One Prony term of the shear relaxation function.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PronyTerm {
    /// g_i: the fraction of the instantaneous shear modulus that relaxes with τ_i.
    pub shear_ratio: f64,
    /// τ_i > 0.
    pub relaxation_time: f64,
}

/// The instantaneous hyperelastic law and its shear relaxation.
#[derive(Debug)]
pub struct Viscoelastic {
    /// The instantaneous response.
    law: Box<dyn Hyperelastic>,
    terms: Vec<PronyTerm>,
    /// g_∞ = 1 − Σ g_i.
    long_term_ratio: f64,
    /// μ0 of the instantaneous law (energy measure of the branches).
    shear_modulus: f64,
}

/// State: CENER, the stored isochoric energy (WISO), S⁰_iso and one H_i per term (Voigt,
/// Abaqus order, tensor components), all at the end of the increment. A term count n uses
/// the first 3 + n entries.
const NAMES: [(&str, usize); 3 + MAX_TERMS] = [
    ("CENER", 1),
    ("WISO", 1),
    ("S0", 6),
    ("H1_", 6),
    ("H2_", 6),
    ("H3_", 6),
    ("H4_", 6),
    ("H5_", 6),
    ("H6_", 6),
    ("H7_", 6),
    ("H8_", 6),
    ("H9_", 6),
    ("H10_", 6),
    ("H11_", 6),
    ("H12_", 6),
    ("H13_", 6),
    ("H14_", 6),
    ("H15_", 6),
    ("H16_", 6),
];
const CENER: usize = 0;
const STORED: usize = 1;
const S0: usize = 2;
const H: usize = 8;

impl Viscoelastic {
    /// `law` is the instantaneous response.
    pub fn new(law: Box<dyn Hyperelastic>, terms: &[PronyTerm]) -> Result<Self, String> {
        if terms.is_empty() {
            return Err("*VISCOELASTIC needs at least one Prony term".into());
        }
        if terms.len() > MAX_TERMS {
            return Err(format!(
                "*VISCOELASTIC with {} Prony terms is not supported yet (at most {MAX_TERMS})",
                terms.len()
            ));
        }
        for (i, t) in terms.iter().enumerate() {
            if !(t.shear_ratio >= 0.0 && t.shear_ratio < 1.0) {
                return Err(format!("*VISCOELASTIC: g{} must lie in [0, 1)", i + 1));
            }
            if !(t.relaxation_time > 0.0 && t.relaxation_time.is_finite()) {
                return Err(format!("*VISCOELASTIC: tau{} must be > 0", i + 1));
            }
        }
        let sum: f64 = terms.iter().map(|t| t.shear_ratio).sum();
        if sum >= 1.0 {
            return Err(format!(
                "*VISCOELASTIC: the sum of g_i is {sum}, not below 1"
            ));
        }
        if !law.has_volumetric_split() {
            return Err("*VISCOELASTIC needs a *HYPERELASTIC law".into());
        }
        let shear_modulus = law.initial_shear_modulus();
        if shear_modulus.is_nan() || shear_modulus <= 0.0 {
            return Err("*VISCOELASTIC needs a law with a positive initial shear modulus".into());
        }
        Ok(Viscoelastic {
            law,
            terms: terms.to_vec(),
            long_term_ratio: 1.0 - sum,
            shear_modulus,
        })
    }

    /// g_∞ = 1 − Σ g_i.
    pub fn long_term_ratio(&self) -> f64 {
        self.long_term_ratio
    }
}

/// (1 − exp(−x))/x, 1 at x = 0.
fn relaxed_fraction(x: f64) -> f64 {
    if x == 0.0 {
        1.0
    } else {
        -(-x).exp_m1() / x
    }
}

/// A:B of symmetric tensors stored as Voigt tensor components.
fn tensor_dot(a: &Vector6<f64>, b: &Vector6<f64>) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + 2.0 * (a[3] * b[3] + a[4] * b[4] + a[5] * b[5])
}

fn norm2(a: &Vector6<f64>) -> f64 {
    tensor_dot(a, a)
}

fn matrix_of(v: &Vector6<f64>) -> Matrix3<f64> {
    let mut m = Matrix3::zeros();
    for (k, &(i, j)) in VOIGT.iter().enumerate() {
        m[(i, j)] = v[k];
        m[(j, i)] = v[k];
    }
    m
}

impl Material for Viscoelastic {
    fn name(&self) -> &'static str {
        "VISCOELASTIC"
    }

    fn state_layout(&self) -> StateLayout {
        StateLayout {
            names: &NAMES[..3 + self.terms.len()],
        }
    }

    fn init_state(&self, state: &mut [f64]) {
        // The reference state is stress free: S⁰ = 0, H_i = 0.
        state.fill(0.0);
    }

    fn update(
        &self,
        input: &MaterialInput<'_>,
        s0: &[f64],
        s1: &mut [f64],
        request: super::TangentRequest,
        out: &mut MaterialResponse,
    ) -> Outcome {
        let outcome = Material::update(&*self.law, input, &[], &mut [], request, out);
        if outcome != Outcome::Converged {
            return outcome;
        }
        let dt = input.dt.max(0.0);
        let instantaneous = voigt_vector(&out.stress_iso);
        let start = Vector6::from_column_slice(&s0[S0..S0 + 6]);
        let change = instantaneous - start;
        let volumetric_energy = self.law.volumetric(out.jacobian).energy;
        let isochoric_energy = out.energy.stored - volumetric_energy;
        let mut stress = instantaneous * self.long_term_ratio;
        let mut stress_start = start * self.long_term_ratio;
        let mut tangent_factor = self.long_term_ratio;
        let mut branch_energy = 0.0;
        for (i, term) in self.terms.iter().enumerate() {
            let at = H + 6 * i;
            let h_start = Vector6::from_column_slice(&s0[at..at + 6]);
            let x = dt / term.relaxation_time;
            let gamma = relaxed_fraction(x);
            let h_end = h_start * (-x).exp() + change * gamma;
            s1[at..at + 6].copy_from_slice(h_end.as_slice());
            stress += h_end * term.shear_ratio;
            tangent_factor += term.shear_ratio * gamma;
            branch_energy += term.shear_ratio * norm2(&h_end) / (4.0 * self.shear_modulus);
            stress_start += h_start * term.shear_ratio;
        }
        let stored = self.long_term_ratio * isochoric_energy + branch_energy;
        // The work of the isochoric stress over the increment (trapezoidal rule) less the
        // change of the stored isochoric energy.
        let strain_change = voigt_vector(
            &((input.f1.transpose() * input.f1 - input.f0.transpose() * input.f0) * 0.5),
        );
        let work = 0.5 * tensor_dot(&(stress_start + stress), &strain_change);
        let dissipated = work - (stored - s0[STORED]);
        s1[S0..S0 + 6].copy_from_slice(instantaneous.as_slice());
        s1[STORED] = stored;
        s1[CENER] = s0[CENER] + dissipated;
        out.stress_iso = matrix_of(&stress);
        if let Some(t) = out.tangent_iso.as_mut() {
            *t *= tangent_factor;
        }
        out.energy = Energies {
            stored: stored + volumetric_energy,
            creep_dissipated: dissipated,
            other_dissipated: 0.0,
            creep_dissipated_total: s1[CENER],
        };
        Outcome::Converged
    }

    /// The instantaneous moduli (the explicit stable increment needs the stiffest response).
    fn initial_moduli(&self) -> (f64, f64) {
        (self.shear_modulus, self.law.initial_bulk_modulus())
    }

    fn incompressible(&self) -> bool {
        self.law.fully_incompressible()
    }

    fn volumetric_potential(&self, j: f64) -> Option<VolumetricResponse> {
        Some(self.law.volumetric(j))
    }
}

#[cfg(test)]
mod tests;

//! `*MULLINS EFFECT`: Ogden–Roxburgh pseudo-elastic stress softening on top of any
//! `*HYPERELASTIC` law, in Abaqus's form (Ogden and Roxburgh, *A pseudo-elastic model for
//! the Mullins effect in filled rubber*, Proc. R. Soc. Lond. A 455 (1999); Abaqus Theory
//! Manual, "Mullins effect"). The equations are written out in `docs/theory/mullins.md`; in
//! short, with W̄ the deviatoric (isochoric) energy of the primary law and W_m its maximum
//! over the history:
//!
//! ```text
//! η = 1 − (1/r) erf((W_m − W̄)/(m + β W_m))          (η = 1 on the primary path W̄ = W_m)
//! S = η S⁰_iso + J U'(J) C⁻¹                          (volumetric part undamaged)
//! ψ = η W̄ + φ(η) + U(J)
//! φ(η) = (1/r) [W_m erf(X/a) + a/√π (exp(−X²/a²) − 1)],   X = W_m − W̄, a = m + β W_m
//! ```
//!
//! φ is the damage energy (φ' (η) = −W̄, so ∂ψ/∂η = 0); it vanishes on the primary path and,
//! after a full unloading, equals the energy lost in the cycle.
//!
//! Consistent tangent below the maximum (W_m fixed within the increment):
//!
//! ```text
//! dS_iso/dE = η dS⁰_iso/dE + (dη/dW̄) S⁰_iso ⊗ S⁰_iso,   dη/dW̄ = 2/(r a √π) exp(−X²/a²)
//! ```
//!
//! and dS⁰_iso/dE on the primary path (loading beyond W_m, η = 1).

use nalgebra::Matrix6;

use super::hyperelastic::{voigt_vector, Hyperelastic, VolumetricResponse};
use super::{Energies, Material, MaterialInput, MaterialResponse, Outcome, StateLayout};

/// The constants of the `*MULLINS EFFECT` data line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MullinsConstants {
    /// r > 1: the largest softening is η = 1 − 1/r.
    pub r: f64,
    /// m ≥ 0 (energy density): the damage width at small W_m.
    pub m: f64,
    /// β ≥ 0: the growth of the damage width with W_m.
    pub beta: f64,
}

/// A hyperelastic law softened by Ogden–Roxburgh damage.
#[derive(Debug)]
pub struct Mullins {
    law: Box<dyn Hyperelastic>,
    constants: MullinsConstants,
}

/// State: W_m (the largest deviatoric energy so far), η, and the damage energy φ (CENER).
const LAYOUT: StateLayout = StateLayout {
    names: &[("UMAX", 1), ("ETA", 1), ("CENER", 1)],
};
const UMAX: usize = 0;
const ETA: usize = 1;
const CENER: usize = 2;

/// The damage of one evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Damage {
    /// η.
    pub eta: f64,
    /// dη/dW̄ at fixed W_m (0 on the primary path).
    pub slope: f64,
    /// φ(η).
    pub energy: f64,
}

impl Mullins {
    pub fn new(law: Box<dyn Hyperelastic>, constants: MullinsConstants) -> Result<Self, String> {
        let c = &constants;
        let checks = [
            (c.r > 1.0 && c.r.is_finite(), "r must be > 1"),
            (c.m >= 0.0 && c.m.is_finite(), "m must be >= 0"),
            (c.beta >= 0.0 && c.beta.is_finite(), "beta must be >= 0"),
            (c.m > 0.0 || c.beta > 0.0, "m and beta must not both be 0"),
        ];
        for (ok, message) in checks {
            if !ok {
                return Err(format!("*MULLINS EFFECT: {message}"));
            }
        }
        if !law.has_volumetric_split() {
            return Err("*MULLINS EFFECT needs a *HYPERELASTIC law".into());
        }
        Ok(Mullins { law, constants })
    }

    /// η, dη/dW̄ and φ at deviatoric energy `w` below (or at) the maximum `w_max`.
    pub fn damage(&self, w: f64, w_max: f64) -> Damage {
        let c = &self.constants;
        let width = c.m + c.beta * w_max;
        let excess = w_max - w;
        if excess <= 0.0 || width <= 0.0 {
            return Damage {
                eta: 1.0,
                slope: 0.0,
                energy: 0.0,
            };
        }
        let x = excess / width;
        let erf = libm::erf(x);
        let gauss = (-x * x).exp();
        let root_pi = std::f64::consts::PI.sqrt();
        Damage {
            eta: 1.0 - erf / c.r,
            slope: 2.0 * gauss / (c.r * width * root_pi),
            energy: (w_max * erf + width / root_pi * (gauss - 1.0)) / c.r,
        }
    }
}

impl Material for Mullins {
    fn name(&self) -> &'static str {
        "MULLINS EFFECT"
    }

    fn state_layout(&self) -> StateLayout {
        LAYOUT
    }

    fn init_state(&self, state: &mut [f64]) {
        state[UMAX] = 0.0;
        state[ETA] = 1.0;
        state[CENER] = 0.0;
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
        let volumetric_energy = self.law.volumetric(out.jacobian).energy;
        let w = out.energy.stored - volumetric_energy;
        // W_m of the start of the increment: within the increment it grows only on the
        // primary path, where η = 1 whatever its value.
        let w_max = s0[UMAX].max(w);
        let damage = self.damage(w, w_max);
        if let Some(t) = out.tangent_iso.as_mut() {
            *t *= damage.eta;
            if damage.slope != 0.0 {
                let s = voigt_vector(&out.stress_iso);
                let outer: Matrix6<f64> = s * s.transpose();
                *t += outer * damage.slope;
            }
        }
        out.stress_iso *= damage.eta;
        s1[UMAX] = w_max;
        s1[ETA] = damage.eta;
        s1[CENER] = damage.energy;
        out.energy = Energies {
            stored: damage.eta * w + volumetric_energy,
            creep_dissipated: damage.energy - s0[CENER],
            other_dissipated: 0.0,
            creep_dissipated_total: damage.energy,
        };
        Outcome::Converged
    }

    /// The virgin moduli (η ≤ 1: the stiffest response, for the stable increment).
    fn initial_moduli(&self) -> (f64, f64) {
        (
            self.law.initial_shear_modulus(),
            self.law.initial_bulk_modulus(),
        )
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

//! `*DYNAMIC` (implicit): the inertia terms that turn the Newton increments of
//! [`super::static_`] into Hilber–Hughes–Taylor or backward-Euler time steps (Abaqus Theory
//! Manual, "Implicit dynamic analysis"; Hilber, Hughes and Taylor 1977).
//!
//! HHT, with the Abaqus sign of α (α ∈ [−⅓, 0]):
//!
//! ```text
//! M a₁ + (1 + α) (f_int(u₁) − f_ext(t₁)) − α (f_int(u₀) − f_ext(t₀)) = 0
//! u₁ = u₀ + Δt v₀ + Δt² ((½ − β) a₀ + β a₁)
//! v₁ = v₀ + Δt ((1 − γ) a₀ + γ a₁)
//! tangent: M / (β Δt²) + (1 + α) K
//! ```
//!
//! Backward Euler (`APPLICATION=QUASI-STATIC`): v₁ = (u₁ − u₀)/Δt, a₁ = (v₁ − v₀)/Δt,
//! M a₁ + f_int(u₁) − f_ext(t₁) = 0, tangent M / Δt² + K.
//!
//! The mass is lumped or consistent per element ([`crate::analysis::mass::MassScheme`]).

use crate::model::load::BoundaryKind;
use crate::model::step::TimeIntegrator;

/// What a `*DYNAMIC` step adds to the implicit driver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    pub integrator: TimeIntegrator,
    /// `INITIAL=YES`: accelerations from equilibrium at the start of the step.
    pub initial_acceleration: bool,
    /// `HAFTOL=`: largest half-increment residual (force) accepted with automatic
    /// incrementation.
    pub half_increment_tolerance: Option<f64>,
    /// Conservative incrementation: an increment that misses too much work at contact
    /// changes is cut back ([`super::static_`]'s increment accuracy). Off with aggressive
    /// incrementation, which looks at convergence only.
    pub contact_energy_check: bool,
}

/// The start-of-increment data of the inertia terms.
#[derive(Clone, Copy, Debug)]
pub struct Inertia<'a> {
    pub settings: Settings,
    /// The mass, lumped or consistent ([`crate::analysis::mass::MassMatrix`]).
    pub mass: &'a crate::analysis::mass::MassMatrix,
    pub displacement: &'a [[f64; 3]],
    pub velocity: &'a [[f64; 3]],
    pub acceleration: &'a [[f64; 3]],
    /// f_int(u₀) − f_ext(t₀) per dof (the HHT α term).
    pub previous_residual: &'a [f64],
}

impl Inertia<'_> {
    /// Weights (1 + α, α) of the current and previous static residuals.
    pub fn residual_weights(&self) -> (f64, f64) {
        match self.settings.integrator {
            TimeIntegrator::Hht { alpha, .. } => (1.0 + alpha, alpha),
            TimeIntegrator::BackwardEuler => (1.0, 0.0),
        }
    }

    /// ∂a₁/∂u₁: the factor of M in the tangent.
    pub fn mass_factor(&self, dt: f64) -> f64 {
        match self.settings.integrator {
            TimeIntegrator::Hht { beta, .. } => 1.0 / (beta * dt * dt),
            TimeIntegrator::BackwardEuler => 1.0 / (dt * dt),
        }
    }

    /// ∂v₁/∂u₁: the factor of the damping matrix in the tangent (γ/(β Δt) for HHT, 1/Δt for
    /// backward Euler).
    pub fn velocity_factor(&self, dt: f64) -> f64 {
        match self.settings.integrator {
            TimeIntegrator::Hht { beta, gamma, .. } => gamma / (beta * dt),
            TimeIntegrator::BackwardEuler => 1.0 / dt,
        }
    }

    /// u₀, v₀, a₀ of `dof` at the start of the increment.
    fn start_of(&self, dof: usize) -> (f64, f64, f64) {
        let (n, i) = (dof / 3, dof % 3);
        (
            self.displacement[n][i],
            self.velocity[n][i],
            self.acceleration[n][i],
        )
    }

    /// The displacement u₁ of `dof` that makes its velocity (`TYPE=VELOCITY`) or
    /// acceleration (`TYPE=ACCELERATION`) at the end of the increment equal `value`, by the
    /// Newmark relations: a₁ = (v₁ − v₀ − Δt(1 − γ)a₀)/(γΔt) for a velocity, then
    /// u₁ = u₀ + Δt v₀ + Δt²((½ − β)a₀ + βa₁); backward Euler: u₁ = u₀ + Δt v₁ with
    /// v₁ = v₀ + Δt a₁ for an acceleration.
    pub fn prescribed_displacement(
        &self,
        dof: usize,
        kind: BoundaryKind,
        value: f64,
        dt: f64,
    ) -> f64 {
        let (u0, v0, a0) = self.start_of(dof);
        match self.settings.integrator {
            TimeIntegrator::Hht { beta, gamma, .. } => {
                let a1 = match kind {
                    BoundaryKind::Velocity => (value - v0 - dt * (1.0 - gamma) * a0) / (gamma * dt),
                    BoundaryKind::Acceleration => value,
                    BoundaryKind::Displacement => return value,
                };
                u0 + dt * v0 + dt * dt * ((0.5 - beta) * a0 + beta * a1)
            }
            TimeIntegrator::BackwardEuler => match kind {
                BoundaryKind::Velocity => u0 + dt * value,
                BoundaryKind::Acceleration => u0 + dt * (v0 + dt * value),
                BoundaryKind::Displacement => value,
            },
        }
    }

    /// The same Newmark relations for the rotation vector of a rigid body with rotary
    /// inertia (`analysis::rigid_elimination`).
    pub fn rotary_newmark(&self, dt: f64) -> crate::analysis::rigid_elimination::RotaryNewmark {
        let (beta, gamma, backward_euler) = match self.settings.integrator {
            TimeIntegrator::Hht { beta, gamma, .. } => (beta, gamma, false),
            TimeIntegrator::BackwardEuler => (1.0, 1.0, true),
        };
        crate::analysis::rigid_elimination::RotaryNewmark {
            mass_factor: self.mass_factor(dt),
            beta,
            gamma,
            dt,
            backward_euler,
        }
    }

    /// The predictor of `dof` for an increment `dt`: the end displacement of the Newmark
    /// relations with a₁ = a₀, u₁ = u₀ + Δt v₀ + ½ Δt² a₀ (backward Euler: u₀ + Δt (v₀ +
    /// Δt a₀)). One order better than extrapolating the last displacement increment
    /// (error O(Δt³) against O(Δt²) for a smooth motion), which in a dynamic step of a
    /// smoothly accelerating boundary leaves the first iterate's largest residual at the
    /// boundary layer (measured on the n = 20 block, docs/dynamics.md "Session 16").
    pub fn predicted_displacement(&self, dof: usize, dt: f64) -> f64 {
        let (u0, v0, a0) = self.start_of(dof);
        match self.settings.integrator {
            TimeIntegrator::Hht { .. } => u0 + dt * v0 + 0.5 * dt * dt * a0,
            TimeIntegrator::BackwardEuler => u0 + dt * (v0 + dt * a0),
        }
    }

    /// Velocity and acceleration of `dof` at the end of the increment for displacement `u1`.
    pub fn rates(&self, dof: usize, u1: f64, dt: f64) -> (f64, f64) {
        let (u0, v0, a0) = self.start_of(dof);
        match self.settings.integrator {
            TimeIntegrator::Hht { beta, gamma, .. } => {
                let a1 = (u1 - u0 - dt * v0) / (beta * dt * dt) - (0.5 - beta) / beta * a0;
                let v1 = v0 + dt * ((1.0 - gamma) * a0 + gamma * a1);
                (v1, a1)
            }
            TimeIntegrator::BackwardEuler => {
                let v1 = (u1 - u0) / dt;
                (v1, (v1 - v0) / dt)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Requirement: the Newmark relations of HHT are inverted consistently: rates() gives
    /// back the a₁ that produced u₁, and mass_factor is ∂a₁/∂u₁.
    #[test]
    fn newmark_relations_round_trip() {
        let integrator = TimeIntegrator::hht(-0.05);
        let TimeIntegrator::Hht { beta, gamma, .. } = integrator else {
            unreachable!()
        };
        let (u0, v0, a0, a1, dt) = (0.3, -1.2, 4.0, -2.5, 0.01);
        let u1 = u0 + dt * v0 + dt * dt * ((0.5 - beta) * a0 + beta * a1);
        let v1 = v0 + dt * ((1.0 - gamma) * a0 + gamma * a1);
        let settings = Settings {
            integrator,
            initial_acceleration: true,
            half_increment_tolerance: None,
            contact_energy_check: true,
        };
        let inertia = Inertia {
            settings,
            mass: &crate::analysis::mass::MassMatrix::diagonal(vec![1.0; 3]),
            displacement: &[[u0, 0.0, 0.0]],
            velocity: &[[v0, 0.0, 0.0]],
            acceleration: &[[a0, 0.0, 0.0]],
            previous_residual: &[0.0; 3],
        };
        let (v, a) = inertia.rates(0, u1, dt);
        assert!((a - a1).abs() < 1e-9 && (v - v1).abs() < 1e-12, "{a} {v}");
        // The predictor is the Newmark end displacement with a₁ = a₀.
        let (_, a_predicted) = inertia.rates(0, inertia.predicted_displacement(0, dt), dt);
        assert!((a_predicted - a0).abs() < 1e-9, "{a_predicted}");
        let h = 1e-7;
        let (_, ap) = inertia.rates(0, u1 + h, dt);
        assert!(((ap - a) / h - inertia.mass_factor(dt)).abs() < 1e-3 * inertia.mass_factor(dt));
    }
}

//! `*PLASTIC NETWORK` (tread extension): a rate-independent elastoplastic network in
//! parallel with network A (and with network B of `*HYSTERESIS` when the material has it),
//! the frictional element of equilibrium hysteresis in filled rubber (Miehe and Göktepe,
//! JMPS 53, 2005, "A micro–macro approach to rubber-like materials. Part II: the
//! micro-sphere model of finite rubber viscoelasticity", its elastoplastic branch; the
//! elastoplastic equilibrium network of the Abaqus parallel rheological framework, Abaqus
//! Theory Manual, "Parallel rheological framework"). Equations and verification in
//! `docs/theory/plastic_network.md`; in short:
//!
//! ```text
//! σ = σ_A(F) [+ σ_B(F_Be)] + σ_P(F_e),   F = F_e F_p,  det F_p = 1
//! τ_P = r · (isochoric Kirchhoff stress of the network-A potential at F_e)
//! f = q(τ_P) − (σ_y + H α) ≤ 0,   q = √(3/2 dev τ_P : dev τ_P)     (Mises)
//! −½ L_v b_e · b_e⁻¹ = γ̇ ν,  ν = 3/2 dev τ_P / q,  α̇ = γ̇             (associative)
//! ```
//!
//! Abaqus has no form for an elastoplastic network *beside* an elastic one: its parallel
//! rheological framework makes the whole equilibrium network elastoplastic
//! (`*HYPERELASTIC` + `*PLASTIC`), which cannot keep the elastic equilibrium curve of
//! network A. Hence the extension, data line `r, σ_y, H`.
//!
//! Integration (Simo 1992, the exponential map; Simo and Hughes, "Computational
//! Inelasticity", 1998, ch. 9): backward Euler in the principal frame of the trial elastic
//! stretch b_e^tr = F C_p,n⁻¹ Fᵀ with logarithmic elastic strains ε,
//! ε = ε^tr − Δγ ν(ε), q(ε) = σ_y + H (α_n + Δγ), solved for (ε, Δγ) by a local Newton
//! (a Hencky potential would make it a one-step radial return; the hyperelastic laws of
//! tread are not Hencky). The algorithmic tangent is the exact derivative of this update in
//! closed form: the spectral derivative of S = F⁻¹ τ F⁻ᵀ with the return's dτ/dε^tr
//! (`spectral_tangent`, derivation in the theory page; the tests check it against central
//! differences of the update, Miehe 1996). Plastic flow is isochoric and
//! carries no volumetric stress: the volumetric response is network A's U(J).
//!
//! The plastic work Δγ q per unit reference volume is reported as dissipation in the
//! creep-dissipation outputs (ALLCD, CENER: tread has no separate ALLPD plumbing yet); the
//! state keeps it apart as PENER.

use nalgebra::{Matrix3, Matrix4, Matrix6, Vector3, Vector4};

use super::exponential_map::{deviatoric_columns, principal_response, Frame, PrincipalResponse};
use super::hyperelastic::{Hyperelastic, VolumetricResponse};
use super::kinematics::{read_symmetric, write_symmetric, VOIGT};
use super::{
    Energies, Material, MaterialInput, MaterialResponse, Outcome, StateLayout, TangentRequest,
};

/// The constants of one `*PLASTIC NETWORK` data line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlasticConstants {
    /// r ≥ 0: stiffness of the network relative to network A's potential.
    pub stiffness_ratio: f64,
    /// σ_y > 0: initial Mises yield stress of the network's Kirchhoff stress.
    pub yield_stress: f64,
    /// H ≥ 0: linear isotropic hardening modulus (0: perfect plasticity).
    pub hardening: f64,
}

/// A base material (network A, or networks A and B) plus the elastoplastic network.
#[derive(Debug)]
pub struct PlasticNetwork {
    base: Box<dyn Material>,
    /// The potential of network A, scaled by r in the network.
    potential: Box<dyn Hyperelastic>,
    constants: PlasticConstants,
    /// Where the network's state starts (after the base's).
    offset: usize,
}

/// The network's state after a stateless base: C_p = F_pᵀ F_p (Voigt, tensor components),
/// the equivalent plastic strain α (PEEQ) and the plastic work so far (PENER).
const ALONE: StateLayout = StateLayout {
    names: &[("CP", 6), ("PEEQ", 1), ("PENER", 1)],
};
/// After `*HYSTERESIS`'s state.
const AFTER_CREEP: StateLayout = StateLayout {
    names: &[
        ("CCR", 6),
        ("CENER", 1),
        ("CP", 6),
        ("PEEQ", 1),
        ("PENER", 1),
    ],
};
const PEEQ: usize = 6;
const PENER: usize = 7;

/// Local Newton: iterations and tolerance (a strain), converged to round-off (the tests
/// check the analytic tangent against central differences of the update).
const LOCAL_ITERATIONS: usize = 50;
const LOCAL_TOLERANCE: f64 = 1e-14;
/// The radial start: iterations and tolerance (relative to σ_y); the local Newton converges
/// the rest.
const RADIAL_ITERATIONS: usize = 60;
const RADIAL_TOLERANCE: f64 = 1e-6;

/// The network at the end of an increment.
struct Update {
    stress: Matrix3<f64>,
    c_plastic: Matrix3<f64>,
    plastic_increment: f64,
    energy: f64,
    dissipated: f64,
    /// The algorithmic tangent dS/dE, when asked.
    tangent: Option<Matrix6<f64>>,
}

impl PlasticNetwork {
    pub fn new(
        base: Box<dyn Material>,
        potential: Box<dyn Hyperelastic>,
        constants: PlasticConstants,
    ) -> Result<Self, String> {
        let c = &constants;
        let checks = [
            (c.stiffness_ratio >= 0.0, "r must be >= 0"),
            (c.yield_stress > 0.0, "the yield stress must be > 0"),
            (c.hardening >= 0.0, "H must be >= 0"),
        ];
        for (ok, message) in checks {
            if !ok {
                return Err(format!("*PLASTIC NETWORK: {message}"));
            }
        }
        if !potential.has_volumetric_split() {
            return Err("*PLASTIC NETWORK needs a *HYPERELASTIC law for its potential".into());
        }
        let offset = base.state_layout().size();
        if offset != 0 && offset != AFTER_CREEP.size() - ALONE.size() {
            return Err(format!(
                "*PLASTIC NETWORK is not supported yet on a {} material",
                base.name()
            ));
        }
        Ok(PlasticNetwork {
            base,
            potential,
            constants,
            offset,
        })
    }

    pub fn constants(&self) -> &PlasticConstants {
        &self.constants
    }

    fn principal(&self, eps: &Vector3<f64>) -> PrincipalResponse {
        principal_response(&*self.potential, self.constants.stiffness_ratio, eps)
    }

    /// The scale that makes the yield residual a strain: 3 r μ0 (the small-strain slope of q
    /// against the equivalent plastic strain), or σ_y when r = 0.
    fn stress_scale(&self) -> f64 {
        let slope = 3.0 * self.constants.stiffness_ratio * self.potential.initial_shear_modulus();
        if slope > 0.0 {
            slope
        } else {
            self.constants.yield_stress
        }
    }

    /// The return map in the principal frame: (ε, Δγ) with ε = ε^tr − Δγ ν(ε) and
    /// q(ε) = σ_y + H (α_n + Δγ); Δγ = 0 when the trial state is inside the yield surface.
    /// A plastic return also gives the local Jacobian ∂R/∂(ε, Δγ) at the converged point
    /// (for the algorithmic tangent, [`Self::trial_derivative`]).
    fn return_map(&self, frame: &Frame, alpha: f64) -> Result<Return, String> {
        let k = &self.constants;
        let yield_at = |dg: f64| k.yield_stress + k.hardening * (alpha + dg);
        let trial = self.principal(&frame.trial);
        let (q_trial, nu_trial) = mises(&trial.kirchhoff);
        if q_trial <= yield_at(0.0) {
            return Ok(Return {
                strains: frame.trial,
                plastic_increment: 0.0,
                jacobian: None,
            });
        }
        let scale = self.stress_scale();
        let dg0 = self.radial_start(frame, &nu_trial, &yield_at);
        let mut x = Vector4::new(
            frame.trial[0] - dg0 * nu_trial[0],
            frame.trial[1] - dg0 * nu_trial[1],
            frame.trial[2] - dg0 * nu_trial[2],
            dg0,
        );
        let residual_of = |x: &Vector4<f64>| -> (Vector4<f64>, Matrix4<f64>) {
            let eps = Vector3::new(x[0], x[1], x[2]);
            let dg = x[3];
            let network = self.principal(&eps);
            let tau = network.kirchhoff;
            let (q, nu) = mises(&tau);
            let r_eps = eps - frame.trial + nu * dg;
            let r_yield = (q - yield_at(dg)) / scale;
            // dq/dε = 3/2 dev τ · K / q = νᵀ K; dν/dε = 3/2 P_dev K / q − ν ⊗ dq/dε / q.
            let stiffness = network.stiffness;
            let dq = stiffness.transpose() * nu;
            let dev_stiffness = deviatoric_columns(&stiffness);
            let q_safe = q.max(f64::MIN_POSITIVE);
            let dnu = dev_stiffness * (1.5 / q_safe) - nu * dq.transpose() / q_safe;
            let mut jacobian = Matrix4::zeros();
            for i in 0..3 {
                for j in 0..3 {
                    jacobian[(i, j)] = f64::from(u8::from(i == j)) + dg * dnu[(i, j)];
                }
                jacobian[(i, 3)] = nu[i];
                jacobian[(3, i)] = dq[i] / scale;
            }
            jacobian[(3, 3)] = -k.hardening / scale;
            (
                Vector4::new(r_eps[0], r_eps[1], r_eps[2], r_yield),
                jacobian,
            )
        };
        let (mut residual, mut jacobian) = residual_of(&x);
        for _ in 0..LOCAL_ITERATIONS {
            let norm = residual.amax();
            if norm <= LOCAL_TOLERANCE {
                break;
            }
            let Some(step) = jacobian.lu().solve(&residual) else {
                return Err("the local Jacobian of the plastic return is singular".into());
            };
            // Backtracking: a full Newton step can overshoot where the potential
            // stiffens; Δγ stays positive (past the centre of the yield surface the
            // equations have a spurious root with the flow direction reversed).
            let mut length = 1.0;
            loop {
                let trial = x - step * length;
                let (r, j) = residual_of(&trial);
                if (r.amax() < norm && trial[3] > 0.0) || length < 1e-6 {
                    x = trial;
                    residual = r;
                    jacobian = j;
                    break;
                }
                length *= 0.5;
            }
        }
        if residual.amax() > 1e3 * LOCAL_TOLERANCE {
            return Err(format!(
                "the plastic return of *PLASTIC NETWORK did not converge in {LOCAL_ITERATIONS} iterations (residual {:e})",
                residual.amax()
            ));
        }
        if x[3] < 0.0 {
            return Err("the plastic return found a negative plastic multiplier".into());
        }
        Ok(Return {
            strains: Vector3::new(x[0], x[1], x[2]),
            plastic_increment: x[3],
            jacobian: Some(jacobian),
        })
    }

    /// dτ/dε^tr: the derivative of the principal Kirchhoff stresses after the return with
    /// respect to the trial logarithmic strains. Elastic: K = dτ/dε at ε = ε^tr. Plastic:
    /// the return R(x; ε^tr) = 0, x = (ε, Δγ), R_ε = ε − ε^tr + Δγ ν(ε), R_f = f(ε, Δγ)/s,
    /// has ∂R/∂ε^tr = −[I; 0], so dx/dε^tr = J⁻¹ [I; 0] (J the local Jacobian at the
    /// converged point) and dτ/dε^tr = K · (dε/dε^tr), the upper 3 × 3 block of J⁻¹
    /// (Simo and Hughes 1998, §9.3.2, the algorithmic moduli of the principal return).
    fn trial_derivative(
        stiffness: &Matrix3<f64>,
        jacobian: Option<&Matrix4<f64>>,
    ) -> Result<Matrix3<f64>, String> {
        let Some(j) = jacobian else {
            return Ok(*stiffness);
        };
        let inverse = j
            .try_inverse()
            .ok_or("the local Jacobian of the plastic return is singular")?;
        Ok(stiffness * inverse.fixed_view::<3, 3>(0, 0))
    }

    /// The start of the local Newton: Δγ of the return along the fixed trial direction
    /// ν^tr, q(ε^tr − Δγ ν^tr) = σ_y + H (α_n + Δγ), by a safeguarded scalar Newton in
    /// [0, Δγ_c], Δγ_c = √(2/3) ‖dev ε^tr‖ the return to the centre. (The small-strain
    /// radial return f^tr / (3 r μ0 + H) overshoots the centre on large trial steps of a
    /// stiffening potential, where the equations have a spurious root.)
    fn radial_start(
        &self,
        frame: &Frame,
        nu_trial: &Vector3<f64>,
        yield_at: &impl Fn(f64) -> f64,
    ) -> f64 {
        let mean = frame.trial.sum() / 3.0;
        let deviator = frame.trial - Vector3::repeat(mean);
        let (mut lo, mut hi) = (0.0, (2.0f64 / 3.0).sqrt() * deviator.norm());
        let excess = |dg: f64| {
            let network = self.principal(&(frame.trial - nu_trial * dg));
            let (q, nu) = mises(&network.kirchhoff);
            let slope =
                -(network.stiffness.transpose() * nu).dot(nu_trial) - self.constants.hardening;
            (q - yield_at(dg), slope)
        };
        let mut dg = 0.5 * hi;
        for _ in 0..RADIAL_ITERATIONS {
            let (f, slope) = excess(dg);
            if f > 0.0 {
                lo = dg;
            } else {
                hi = dg;
            }
            if f.abs() <= RADIAL_TOLERANCE * self.constants.yield_stress || hi - lo <= 0.0 {
                break;
            }
            let newton = dg - f / slope;
            dg = if slope < 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
        }
        dg
    }

    /// The converged update at `f` from the increment's start (`c_plastic`, `alpha`), with
    /// its algorithmic tangent dS/dE when `tangent` is asked.
    fn network(
        &self,
        f: &Matrix3<f64>,
        c_plastic: &Matrix3<f64>,
        alpha: f64,
        tangent: bool,
    ) -> Result<Update, String> {
        let Some(frame) = Frame::of(f, c_plastic) else {
            return Err(
                "the trial elastic stretch of the plastic network is not positive definite".into(),
            );
        };
        let end = self.return_map(&frame, alpha)?;
        let eps = end.strains;
        let dg = end.plastic_increment;
        let response = self.principal(&eps);
        let (stress, c_flowed) = frame.end_state(f, &eps, &response.kirchhoff);
        let tangent = if tangent {
            let d_tau = Self::trial_derivative(&response.stiffness, end.jacobian.as_ref())?;
            Some(spectral_tangent(f, &frame, &response.kirchhoff, &d_tau)?)
        } else {
            None
        };
        Ok(Update {
            stress,
            // Elastic: C_p unchanged (exactly, not through the round trip of the frame).
            c_plastic: if dg > 0.0 { c_flowed } else { *c_plastic },
            plastic_increment: dg,
            energy: response.energy,
            dissipated: response.kirchhoff.dot(&(frame.trial - eps)),
            tangent,
        })
    }
}

/// The converged return: principal logarithmic elastic strains, Δγ, and (plastic only)
/// the local Jacobian there.
struct Return {
    strains: Vector3<f64>,
    plastic_increment: f64,
    jacobian: Option<Matrix4<f64>>,
}

/// Relative gap of two trial eigenvalues below which their off-diagonal modulus takes the
/// coalescent limit: the divided difference (s_a − s_b)/(c_a − c_b) loses about
/// ε_machine / gap of its digits, the limit is off by O(gap); 10⁻⁸ keeps both near 10⁻⁸.
const COALESCENT_GAP: f64 = 1e-8;

/// dS/dE (Voigt, engineering shear, as [`crate::material::kinematics::tangent_by_perturbation`])
/// of the network's PK2 stress S = F⁻¹ τ F⁻ᵀ, τ = Σ τ_i n_i ⊗ n_i, at fixed C_p,n, given
/// the principal stresses τ_i after the return and their derivatives `d_tau` = dτ_i/dε^tr_j.
///
/// With G = C_p,n⁻¹ and F̃ = F G^½, b_e^tr = F̃ F̃ᵀ, and S = G^½ S̃ G^½ where
/// S̃ = Σ s_i N_i ⊗ N_i, s_i = τ_i / c_i, is an isotropic function of C̃ = F̃ᵀ F̃ = G^½ C G^½
/// (eigenvalues c_i = λ_i² = exp 2ε^tr_i, eigenvectors N_i = F̃ᵀ n_i / λ_i). With
/// Q_i = G^½ N_i = λ_i F⁻¹ n_i (since G Fᵀ n_i = λ_i² F⁻¹ n_i), a symmetric dC has
/// A = Qᵀ dC Q = Nᵀ dC̃ N and
///
/// ```text
/// dS = Q D Qᵀ,  D_aa = Σ_j (∂s_a/∂c_j) A_jj,  D_ab = θ_ab A_ab (a ≠ b)
/// ∂s_a/∂c_j = (dτ_a/dε^tr_j) / (2 c_j c_a) − δ_aj τ_a / c_a²
/// θ_ab = (s_a − s_b) / (c_a − c_b),  at c_a = c_b: ½ (∂s_a/∂c_a − ∂s_a/∂c_b + ∂s_b/∂c_b − ∂s_b/∂c_a)
/// ```
///
/// (the derivative of an isotropic tensor function in spectral form: Ogden, "Non-linear
/// elastic deformations", 1984, §4.3, and Miehe, CMAME 134, 1996, §2; the coalescent limit
/// follows from s_b(c) = s_a(c with c_a and c_b swapped)).
fn spectral_tangent(
    f: &Matrix3<f64>,
    frame: &Frame,
    tau: &Vector3<f64>,
    d_tau: &Matrix3<f64>,
) -> Result<Matrix6<f64>, String> {
    let f_inv = f
        .try_inverse()
        .ok_or("the deformation gradient is singular")?;
    let c = frame.trial.map(|e| (2.0 * e).exp());
    let s = Vector3::from_fn(|a, _| tau[a] / c[a]);
    let ds = Matrix3::from_fn(|a, j| {
        let diagonal = if a == j { tau[a] / (c[a] * c[a]) } else { 0.0 };
        d_tau[(a, j)] / (2.0 * c[j] * c[a]) - diagonal
    });
    let theta = Matrix3::from_fn(|a, b| {
        if a == b {
            return 0.0;
        }
        let gap = c[a] - c[b];
        if gap.abs() > COALESCENT_GAP * c[a].max(c[b]) {
            (s[a] - s[b]) / gap
        } else {
            0.5 * (ds[(a, a)] - ds[(a, b)] + ds[(b, b)] - ds[(b, a)])
        }
    });
    let mut q = f_inv * frame.axes;
    for i in 0..3 {
        let stretch = frame.trial[i].exp();
        q.column_mut(i).scale_mut(stretch);
    }
    let mut tangent = Matrix6::zeros();
    for (column, &(k, l)) in VOIGT.iter().enumerate() {
        // The direction of the FD convention: E_kk by 1 (C_kk by 2), γ_kl by 1.
        let mut dc = Matrix3::zeros();
        if k == l {
            dc[(k, k)] = 2.0;
        } else {
            dc[(k, l)] = 1.0;
            dc[(l, k)] = 1.0;
        }
        let a = q.transpose() * dc * q;
        let d = Matrix3::from_fn(|i, j| {
            if i == j {
                (0..3).map(|m| ds[(i, m)] * a[(m, m)]).sum()
            } else {
                theta[(i, j)] * a[(i, j)]
            }
        });
        let ds_total = q * d * q.transpose();
        for (row, &(i, j)) in VOIGT.iter().enumerate() {
            tangent[(row, column)] = ds_total[(i, j)];
        }
    }
    Ok(tangent)
}

/// Mises stress q = √(3/2 s:s) of principal Kirchhoff stresses and the flow direction
/// ν = 3/2 s / q (zero at q = 0).
fn mises(tau: &Vector3<f64>) -> (f64, Vector3<f64>) {
    let mean = tau.sum() / 3.0;
    let deviator = tau - Vector3::repeat(mean);
    let q = (1.5 * deviator.norm_squared()).sqrt();
    if q > 0.0 {
        (q, deviator * (1.5 / q))
    } else {
        (0.0, Vector3::zeros())
    }
}

impl Material for PlasticNetwork {
    fn name(&self) -> &'static str {
        "PLASTIC NETWORK"
    }

    fn state_layout(&self) -> StateLayout {
        if self.offset == 0 {
            ALONE
        } else {
            AFTER_CREEP
        }
    }

    fn init_state(&self, state: &mut [f64]) {
        self.base.init_state(&mut state[..self.offset]);
        let own = &mut state[self.offset..];
        write_symmetric(&Matrix3::identity(), &mut own[..6]);
        own[PEEQ] = 0.0;
        own[PENER] = 0.0;
    }

    fn update(
        &self,
        input: &MaterialInput<'_>,
        s0: &[f64],
        s1: &mut [f64],
        request: TangentRequest,
        out: &mut MaterialResponse,
    ) -> Outcome {
        let n = self.offset;
        let outcome = self
            .base
            .update(input, &s0[..n], &mut s1[..n], request, out);
        if outcome != Outcome::Converged {
            return outcome;
        }
        let (own0, own1) = (&s0[n..], &mut s1[n..]);
        let c_plastic = read_symmetric(&own0[..6]);
        let alpha = own0[PEEQ];
        let f = input.f1;
        let consistent = request == TangentRequest::Consistent;
        let update = match self.network(f, &c_plastic, alpha, consistent) {
            Ok(u) => u,
            Err(reason) => return Outcome::Failed { reason },
        };
        if let (Some(t), Some(total)) = (update.tangent, out.tangent_iso.as_mut()) {
            *total += t;
        }
        out.stress_iso += update.stress;
        write_symmetric(&update.c_plastic, &mut own1[..6]);
        own1[PEEQ] = alpha + update.plastic_increment;
        own1[PENER] = own0[PENER] + update.dissipated;
        let base = out.energy;
        out.energy = Energies {
            stored: base.stored + update.energy,
            creep_dissipated: base.creep_dissipated + update.dissipated,
            other_dissipated: base.other_dissipated,
            creep_dissipated_total: base.creep_dissipated_total + own1[PENER],
        };
        Outcome::Converged
    }

    /// The network adds r μ0 to the instantaneous shear modulus (stable increment,
    /// hourglass stiffness); the bulk modulus is the base's.
    fn initial_moduli(&self) -> (f64, f64) {
        let (mu, kappa) = self.base.initial_moduli();
        (
            mu + self.constants.stiffness_ratio * self.potential.initial_shear_modulus(),
            kappa,
        )
    }

    fn incompressible(&self) -> bool {
        self.base.incompressible()
    }

    fn volumetric_potential(&self, j: f64) -> Option<VolumetricResponse> {
        self.base.volumetric_potential(j)
    }

    fn volumetric_batch(&self, jacobian: &[f64], du_dj: &mut [f64], energy: &mut [f64]) -> bool {
        self.base.volumetric_batch(jacobian, du_dj, energy)
    }
}

#[cfg(test)]
mod tests;

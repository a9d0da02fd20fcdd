//! Rigid bodies with free reference-node dofs in implicit steps (`*STATIC`, `*DYNAMIC`;
//! docs/rigid_body.md, "Free and mixed bodies, implicit"): the tied nodes are eliminated into
//! the body's generalized dofs q (translations of the reference node and an incremental
//! spatial rotation δφ), so a hub can carry a load on a free dof while its other dofs are
//! prescribed.
//!
//! Kinematics of an iterate: x_i = x_ref + R (X_i − X_ref), with the update
//! R ← exp(δφ̂) R (the rotation vector θ of R stays the UR output), so the tied nodes move
//! by δx_i = δu_ref + δφ × r_i, r_i = x_i − x_ref, to first order: δx = T δq.
//!
//! Generalized residual and its consistent linearization (Simo and Vu-Quoc, "A
//! three-dimensional finite-strain rod model. Part II", CMAME 58, 1986, §4: the rotational
//! geometric stiffness of spatial forces under the spatial update):
//!
//! ```text
//! G_u = Σ r_f,i                  G_φ = Σ r_i × r_f,i − M_applied + J_r ä_θ
//! ∂G/∂q = Tᵀ K T + K_geo,        K_geo (φφ) = Σ (r_i r_f,iᵀ − (r_f,i · r_i) I)
//! ```
//!
//! r_f,i: the nodal residual (f_int − f_ext, HHT-weighted, plus M a) at the body's nodes.
//! The global system keeps its three dofs per node: the body's nodes are fixed rows of the
//! sparse tangent K_xx (so it is factorized as for prescribed dofs), and the body's free
//! directions are added by a Schur complement with the same factorization (Golub and Van
//! Loan, "Matrix Computations", §3.2.11, block elimination):
//!
//! ```text
//! B = K_xt T,  C = Tᵀ K_tt T + K_geo,  Z = K_xx⁻¹ B,  y₀ = K_xx⁻¹ b_x
//! (C − Tᵀ K_tx Z) δq = Tᵀ b_t − Tᵀ K_tx y₀,   δx = y₀ − Z δq
//! ```
//!
//! Inertia: the tied nodes' lumped masses enter through their Newmark accelerations like any
//! node (the body's translational and rotational inertia of the nodal masses follows from
//! them); the rotary inertia J_r of the reference node integrates the rotation vector θ by
//! Newmark, exact for a rotation about a fixed axis (a spinning hub).

use super::rigid_body::{
    cross, mat_mul, mat_vec, rotation_matrix, rotation_vector, BodyDrives, Mat3, RigidBodies,
};
use super::rigid_mixed::{is_free_row, rotation_drive, RotationDrive};
use super::sparsity::SparsityPattern;
use crate::diag::Diagnostic;
use crate::model::Model;

/// The Newmark data of the rotation vector of a body with rotary inertia (`*DYNAMIC`).
#[derive(Clone, Copy, Debug)]
pub struct RotaryNewmark {
    /// ∂ä/∂u (1/(β Δt²) for HHT).
    pub mass_factor: f64,
    pub beta: f64,
    pub gamma: f64,
    pub dt: f64,
    /// Backward Euler instead of Newmark.
    pub backward_euler: bool,
}

impl RotaryNewmark {
    /// (velocity, acceleration) at the end of the increment from (u₀, v₀, a₀, u₁), the
    /// relations of `procedure::dynamic::Inertia::rates`.
    pub fn newmark(&self, [u0, v0, a0, u1]: [f64; 4]) -> (f64, f64) {
        let dt = self.dt;
        if self.backward_euler {
            let v1 = (u1 - u0) / dt;
            return (v1, (v1 - v0) / dt);
        }
        let (beta, gamma) = (self.beta, self.gamma);
        let a1 = (u1 - u0 - dt * v0) / (beta * dt * dt) - (0.5 - beta) / beta * a0;
        (v1_of(v0, a0, a1, gamma, dt), a1)
    }
}

fn v1_of(v0: f64, a0: f64, a1: f64, gamma: f64, dt: f64) -> f64 {
    v0 + dt * ((1.0 - gamma) * a0 + gamma * a1)
}

/// One body with free dofs in an implicit increment.
#[derive(Clone, Debug)]
struct ImplicitBody {
    body: usize,
    drive: usize,
    /// Reference node first, then the tied nodes.
    nodes: Vec<u32>,
    /// X_i − X_ref (0 for the reference node).
    arms: Vec<[f64; 3]>,
    rotation_drive: RotationDrive,
    /// The unknown generalized directions (0-2 translation, 3-5 rotation).
    directions: Vec<usize>,
    rotary_inertia: Mat3,
    /// Start of the increment: u_ref, θ, θ̇, θ̈.
    start: [[f64; 3]; 4],
    u_ref: [f64; 3],
    theta: [f64; 3],
    rotation: Mat3,
    /// Per iteration: B columns (full length, zero on fixed rows), C, the generalized
    /// right-hand side, the Z columns.
    columns: Vec<Vec<f64>>,
    tangent: Vec<Vec<f64>>,
    rhs: Vec<f64>,
    /// Generalized residual of the rotational directions scaled to a force by the body's
    /// size, and the forces (convergence norm).
    size: f64,
    /// J_r ä_θ of the last evaluation, its tangent factor.
    rotary_moment: [f64; 3],
    rotary_rates: ([f64; 3], [f64; 3]),
    /// The last correction δq.
    correction: Vec<f64>,
    /// G of the last residual evaluation (all six directions).
    generalized: [f64; 6],
}

/// The bodies with free dofs of one implicit increment.
#[derive(Clone, Debug, Default)]
pub struct ImplicitBodies {
    bodies: Vec<ImplicitBody>,
    /// K before the fixed rows were eliminated (for Tᵀ K_tx v).
    matrix: Vec<f64>,
    fixed: Vec<bool>,
}

impl ImplicitBodies {
    /// The bodies of `partial` (`StepLoading::partial_bodies`) at the start of an increment
    /// with displacements `u_start`; their rotations, angular velocities and accelerations
    /// come from `rigid.results`.
    pub fn new(
        rigid: &RigidBodies,
        model: &Model,
        partial: &[BodyDrives<'_>],
        u_start: &[[f64; 3]],
    ) -> Result<ImplicitBodies, Vec<Diagnostic>> {
        let mut errors = Vec::new();
        let mut out = ImplicitBodies::default();
        for (drive, drives) in partial.iter().enumerate() {
            let b = drives.body;
            let body = &rigid.bodies[b];
            let mode = match rotation_drive(rigid, model, drives) {
                Ok(m) => m,
                Err(d) => {
                    errors.push(d);
                    continue;
                }
            };
            let free: [bool; 6] = std::array::from_fn(|k| drives.is_free(k));
            let directions: Vec<usize> = (0..6).filter(|&k| is_free_row(k, &free, mode)).collect();
            let nodes: Vec<u32> = std::iter::once(body.ref_node)
                .chain(body.tied.iter().copied())
                .collect();
            let arms: Vec<[f64; 3]> = std::iter::once([0.0; 3])
                .chain(body.arms.iter().copied())
                .collect();
            let size = arms
                .iter()
                .map(|a| (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt())
                .fold(0.0, f64::max)
                .max(f64::MIN_POSITIVE);
            let results = &rigid.results[b];
            let u_ref = u_start[body.ref_node as usize];
            out.bodies.push(ImplicitBody {
                body: b,
                drive,
                nodes,
                arms,
                rotation_drive: mode,
                directions,
                rotary_inertia: body.rotary_inertia,
                start: [
                    u_ref,
                    results.rotation,
                    results.angular_velocity,
                    results.angular_acceleration,
                ],
                u_ref,
                theta: results.rotation,
                rotation: rotation_matrix(results.rotation),
                columns: Vec::new(),
                tangent: Vec::new(),
                rhs: Vec::new(),
                size,
                rotary_moment: [0.0; 3],
                rotary_rates: ([0.0; 3], [0.0; 3]),
                correction: Vec::new(),
                generalized: [0.0; 6],
            });
        }
        if errors.is_empty() {
            Ok(out)
        } else {
            Err(errors)
        }
    }

    pub fn is_empty(&self) -> bool {
        self.bodies.is_empty()
    }

    /// The bodies' nodes are fixed rows of the sparse system.
    pub fn mark_fixed(&self, fixed: &mut [bool]) {
        for body in &self.bodies {
            for &n in &body.nodes {
                for i in 0..3 {
                    fixed[3 * n as usize + i] = true;
                }
            }
        }
    }

    /// Move the prescribed components of each body to step time `t_new`; the tied nodes'
    /// displacements follow. With `extrapolated` the new pose is written into `u` (its
    /// increment is then not carried through the tangent), otherwise the change from
    /// `u_start` goes to `prescribed_increment` and the solve carries it.
    pub fn begin(
        &mut self,
        model: &Model,
        partial: &[BodyDrives<'_>],
        t_new: f64,
        u: &mut [[f64; 3]],
        prescribed_increment: &mut [f64],
        extrapolated: bool,
    ) {
        for body in &mut self.bodies {
            let drives = &partial[body.drive];
            for k in 0..3 {
                if let Some(v) = drives.value(k, t_new) {
                    body.u_ref[k] = v;
                }
            }
            if body.rotation_drive == RotationDrive::Prescribed {
                body.theta = std::array::from_fn(|k| drives.value(3 + k, t_new).unwrap_or(0.0));
                body.rotation = rotation_matrix(body.theta);
            }
            for (&n, value) in body.nodes.iter().zip(body.displacements(model)) {
                for i in 0..3 {
                    let dof = 3 * n as usize + i;
                    if extrapolated {
                        u[n as usize][i] = value[i];
                        prescribed_increment[dof] = 0.0;
                    } else {
                        prescribed_increment[dof] = value[i] - u[n as usize][i];
                    }
                }
            }
        }
    }

    /// The largest generalized residual of the free directions (forces; moments divided by
    /// the body's size), from the nodal residual `residual` at displacements `u`, the applied
    /// moments `moments` (per body, already weighted like the external forces) and, in
    /// dynamic steps, the rotary inertia's Newmark terms.
    pub fn residual_max(
        &mut self,
        model: &Model,
        u: &[[f64; 3]],
        residual: &[f64],
        moments: &dyn Fn(usize) -> [f64; 3],
        rotary: Option<&RotaryNewmark>,
    ) -> f64 {
        let coords = &model.mesh.nodes.coords;
        let mut worst = 0.0f64;
        for body in &mut self.bodies {
            // Rotary inertia: Newmark on θ (per component), J = R J_r Rᵀ.
            body.rotary_moment = [0.0; 3];
            if let Some(newmark) = rotary {
                let [_, t0, w0, a0] = body.start;
                let rates: [(f64, f64); 3] =
                    std::array::from_fn(|k| newmark.newmark([t0[k], w0[k], a0[k], body.theta[k]]));
                let alpha = rates.map(|r| r.1);
                body.rotary_rates = (rates.map(|r| r.0), alpha);
                let j = spatial(&body.rotation, &body.rotary_inertia);
                body.rotary_moment = mat_vec(&j, alpha);
            }
            let g = body.generalized(coords, u, residual, moments(body.body));
            body.generalized = g;
            for &k in &body.directions {
                let value = if k < 3 { g[k] } else { g[k] / body.size };
                worst = worst.max(value.abs());
            }
        }
        worst
    }

    /// Before the fixed rows are eliminated: the columns B = K T, the generalized tangent C
    /// = Tᵀ K T + K_geo (+ the rotary inertia's) and right-hand side Tᵀ b_t (b: the global
    /// right-hand side `rhs`, with the prescribed increments already carried) of each body.
    #[allow(clippy::too_many_arguments)]
    pub fn prepare(
        &mut self,
        model: &Model,
        pattern: &SparsityPattern,
        values: &[f64],
        u: &[[f64; 3]],
        residual: &[f64],
        rhs: &[f64],
        fixed: &[bool],
        moments: &dyn Fn(usize) -> [f64; 3],
        rotary: Option<&RotaryNewmark>,
    ) {
        if self.bodies.is_empty() {
            return;
        }
        self.matrix.clear();
        self.matrix.extend_from_slice(values);
        self.fixed = fixed.to_vec();
        let coords = &model.mesh.nodes.coords;
        let n_dof = fixed.len();
        for body in &mut self.bodies {
            let arms = body.current_arms(coords, u);
            let nq = body.directions.len();
            // T columns as full vectors, then K T.
            let t_columns: Vec<Vec<f64>> = body
                .directions
                .iter()
                .map(|&k| body.direction_column(k, &arms, n_dof))
                .collect();
            let kt: Vec<Vec<f64>> = t_columns
                .iter()
                .map(|t| {
                    let mut w = vec![0.0; n_dof];
                    crate::solve::newton::multiply_add(pattern, values, t, &mut w);
                    w
                })
                .collect();
            // Geometric stiffness of the nodal residual forces under the spatial rotation.
            let mut geometric = [[0.0; 3]; 3];
            for (&n, r) in body.nodes.iter().zip(&arms) {
                let k = 3 * n as usize;
                let f = [residual[k], residual[k + 1], residual[k + 2]];
                let fr = f[0] * r[0] + f[1] * r[1] + f[2] * r[2];
                for i in 0..3 {
                    for j in 0..3 {
                        geometric[i][j] += r[i] * f[j] - if i == j { fr } else { 0.0 };
                    }
                }
            }
            let rotary_tangent = rotary.map(|newmark| {
                let j = spatial(&body.rotation, &body.rotary_inertia);
                j.map(|row| row.map(|v| v * newmark.mass_factor))
            });
            body.tangent = (0..nq)
                .map(|a| {
                    (0..nq)
                        .map(|b| {
                            let (ka, kb) = (body.directions[a], body.directions[b]);
                            let mut c = dot_body(&t_columns[a], &kt[b], &body.nodes);
                            if ka >= 3 && kb >= 3 {
                                c += geometric[ka - 3][kb - 3];
                                if let Some(j) = rotary_tangent {
                                    c += j[ka - 3][kb - 3];
                                }
                            }
                            c
                        })
                        .collect()
                })
                .collect();
            // b_t projected, plus the applied moment and the rotary inertia (they are not in
            // the nodal residual).
            let applied = moments(body.body);
            body.rhs = (0..nq)
                .map(|a| {
                    let k = body.directions[a];
                    let mut g = dot_body(&t_columns[a], rhs, &body.nodes);
                    if k >= 3 {
                        g += applied[k - 3] - body.rotary_moment[k - 3];
                    }
                    g
                })
                .collect();
            body.columns = kt
                .into_iter()
                .map(|mut w| {
                    for (wi, &f) in w.iter_mut().zip(fixed) {
                        if f {
                            *wi = 0.0;
                        }
                    }
                    w
                })
                .collect();
        }
    }

    /// After the solve y₀ = K_xx⁻¹ b (in `x`, fixed rows holding the prescribed increments):
    /// the Schur complement gives each body's δq and `x` becomes y₀ − Z δq on the free rows;
    /// `solve` applies K_xx⁻¹ in place with the factorization. None when a body's Schur
    /// complement is singular (nothing holds its free dofs).
    pub fn correct<E>(
        &mut self,
        pattern: &SparsityPattern,
        x: &mut [f64],
        mut solve: impl FnMut(&mut [f64]) -> Result<(), E>,
    ) -> Result<Option<()>, E> {
        let n_dof = x.len();
        let free_part = |v: &[f64], fixed: &[bool]| -> Vec<f64> {
            v.iter()
                .zip(fixed)
                .map(|(&a, &f)| if f { 0.0 } else { a })
                .collect()
        };
        let y0 = free_part(x, &self.fixed);
        let mut k_y0 = vec![0.0; n_dof];
        crate::solve::newton::multiply_add(pattern, &self.matrix, &y0, &mut k_y0);
        for body in &mut self.bodies {
            let nq = body.directions.len();
            let mut z = Vec::with_capacity(nq);
            for column in &body.columns {
                let mut c = column.clone();
                solve(&mut c)?;
                z.push(free_part(&c, &self.fixed));
            }
            // Tᵀ K_tx v = T_a · (K v) on the body's rows, with the T columns rebuilt from the
            // stored tangent data: (K v)_t projected by the directions.
            let t_dot = |body: &ImplicitBody, a: usize, w: &[f64]| -> f64 {
                let k = body.directions[a];
                let mut s = 0.0;
                for (&n, r) in body.nodes.iter().zip(&body.current_arms_cached()) {
                    let d = 3 * n as usize;
                    let t = direction_at(k, r);
                    s += t[0] * w[d] + t[1] * w[d + 1] + t[2] * w[d + 2];
                }
                s
            };
            let mut schur = body.tangent.clone();
            let mut h = body.rhs.clone();
            for a in 0..nq {
                h[a] -= t_dot(body, a, &k_y0);
                for (b, zb) in z.iter().enumerate() {
                    let mut kz = vec![0.0; n_dof];
                    crate::solve::newton::multiply_add(pattern, &self.matrix, zb, &mut kz);
                    schur[a][b] -= t_dot(body, a, &kz);
                }
            }
            let scale = schur
                .iter()
                .enumerate()
                .map(|(i, row)| row[i].abs())
                .fold(0.0, f64::max)
                .max(f64::MIN_POSITIVE);
            let Some(dq) = super::rigid_mixed::solve(schur, h, scale) else {
                return Ok(None);
            };
            for (zb, &d) in z.iter().zip(&dq) {
                for (xi, zi) in x.iter_mut().zip(zb) {
                    *xi -= zi * d;
                }
            }
            body.correction = dq;
        }
        Ok(Some(()))
    }

    /// Scale the corrections δq (a line search along them, `procedure::static_`).
    pub fn scale_correction(&mut self, scale: f64) {
        for body in &mut self.bodies {
            body.correction.iter_mut().for_each(|d| *d *= scale);
        }
    }

    /// Σ δq · G over the bodies' free directions: δq of `along` (the same bodies, holding a
    /// correction), G of these bodies' last residual evaluation.
    pub fn correction_residual(&self, along: &ImplicitBodies) -> f64 {
        self.bodies
            .iter()
            .zip(&along.bodies)
            .map(|(body, a)| {
                a.directions
                    .iter()
                    .zip(&a.correction)
                    .map(|(&k, d)| d * body.generalized[k])
                    .sum::<f64>()
            })
            .sum()
    }

    /// Apply the corrections δq to the bodies' poses and write their nodes' exact rigid
    /// displacements into `u`.
    pub fn update(&mut self, model: &Model, u: &mut [[f64; 3]]) {
        for body in &mut self.bodies {
            let mut turn = [0.0; 3];
            for (&k, &d) in body.directions.iter().zip(&body.correction) {
                if k < 3 {
                    body.u_ref[k] += d;
                } else {
                    turn[k - 3] += d;
                }
            }
            match body.rotation_drive {
                RotationDrive::Prescribed => {}
                RotationDrive::Axis(k) => {
                    body.theta[k] += turn[k];
                    body.rotation = rotation_matrix(body.theta);
                }
                RotationDrive::Free => {
                    body.rotation = mat_mul(&rotation_matrix(turn), &body.rotation);
                    body.theta = rotation_vector(&body.rotation);
                }
            }
            body.correction.clear();
            for (&n, value) in body.nodes.iter().zip(body.displacements(model)) {
                u[n as usize] = value;
            }
        }
    }

    /// At convergence: UR (θ), VR and the angular acceleration of each body (static steps:
    /// VR = (θ − θ₀)/Δt), and the rotary inertia's moment for RM.
    pub fn finish(&self, rigid: &mut RigidBodies, rotary: Option<&RotaryNewmark>, dt: f64) {
        for body in &self.bodies {
            let results = &mut rigid.results[body.body];
            results.rotation = body.theta;
            let [_, t0, ..] = body.start;
            match rotary {
                Some(_) => {
                    results.angular_velocity = body.rotary_rates.0;
                    results.angular_acceleration = body.rotary_rates.1;
                }
                None => {
                    results.angular_velocity = std::array::from_fn(|k| {
                        if dt > 0.0 {
                            (body.theta[k] - t0[k]) / dt
                        } else {
                            0.0
                        }
                    });
                    results.angular_acceleration = [0.0; 3];
                }
            }
            results.rotary_moment = body.rotary_moment;
        }
    }

    /// Start velocities of a dynamic step: each body's nodes move with v_ref + ω × r_i, v_ref
    /// and ω from the prescribed rates or the body's own (the reference node's velocity, the
    /// angular velocity it ended the last step with).
    pub fn start_velocities(
        &self,
        model: &Model,
        partial: &[BodyDrives<'_>],
        u: &[[f64; 3]],
        velocity: &mut [[f64; 3]],
    ) {
        let coords = &model.mesh.nodes.coords;
        for body in &self.bodies {
            let drives = &partial[body.drive];
            let ref_node = body.nodes[0] as usize;
            let v_ref: [f64; 3] =
                std::array::from_fn(|k| drives.rate(k, 0.0).unwrap_or(velocity[ref_node][k]));
            let omega: [f64; 3] =
                std::array::from_fn(|k| drives.rate(3 + k, 0.0).unwrap_or(body.start[2][k]));
            for (&n, r) in body.nodes.iter().zip(body.current_arms(coords, u)) {
                let w = cross(omega, r);
                velocity[n as usize] = [0, 1, 2].map(|i| v_ref[i] + w[i]);
            }
        }
    }
}

impl ImplicitBodies {
    /// The bodies' own start rates of a dynamic step, made to agree with the rigid field that
    /// [`Self::start_velocities`] and [`Self::start_accelerations`] give their nodes: ω from
    /// the prescribed rates or the last step's, and a zero angular acceleration. The rotary
    /// inertia's Newmark history (θ̇₀, θ̈₀ of the first increment) starts from these, so
    /// that a spin released between steps starts from the same state in the reference
    /// node's rotary inertia as in the tied nodes' masses; before, θ̈₀ kept the last value
    /// of the earlier step (Newmark's estimate of a prescribed rotation's acceleration)
    /// while the nodes started from zero.
    pub fn record_start_rates(&self, partial: &[BodyDrives<'_>], rigid: &mut RigidBodies) {
        for body in &self.bodies {
            let drives = &partial[body.drive];
            let results = &mut rigid.results[body.body];
            results.angular_velocity =
                std::array::from_fn(|k| drives.rate(3 + k, 0.0).unwrap_or(body.start[2][k]));
            results.angular_acceleration = [0.0; 3];
        }
    }

    /// Start accelerations of a dynamic step: each body's nodes get the rigid field
    /// a_ref + ω × (ω × r_i), the free translations of a_ref from the resultant,
    /// m a_c = −Σ r_f (with `balance`, INITIAL=YES; else 0), a_ref = a_c − ω × (ω × r_c).
    /// Prescribed rates are taken as constant and the angular acceleration as zero at the
    /// start.
    #[allow(clippy::too_many_arguments)]
    pub fn start_accelerations(
        &self,
        model: &Model,
        partial: &[BodyDrives<'_>],
        u: &[[f64; 3]],
        residual: &[f64],
        mass: &[f64],
        balance: bool,
        acceleration: &mut [[f64; 3]],
    ) {
        let coords = &model.mesh.nodes.coords;
        for body in &self.bodies {
            let drives = &partial[body.drive];
            let omega: [f64; 3] =
                std::array::from_fn(|k| drives.rate(3 + k, 0.0).unwrap_or(body.start[2][k]));
            let arms = body.current_arms(coords, u);
            let (mut m, mut first, mut force) = (0.0, [0.0; 3], [0.0; 3]);
            for (&n, r) in body.nodes.iter().zip(&arms) {
                let d = 3 * n as usize;
                m += mass[d];
                for i in 0..3 {
                    first[i] += mass[d] * r[i];
                    force[i] -= residual[d + i];
                }
            }
            let rc = first.map(|s| if m > 0.0 { s / m } else { 0.0 });
            let centripetal_c = cross(omega, cross(omega, rc));
            let a_ref: [f64; 3] = std::array::from_fn(|k| {
                if drives.is_free(k) && balance && m > 0.0 {
                    force[k] / m - centripetal_c[k]
                } else {
                    0.0
                }
            });
            for (&n, r) in body.nodes.iter().zip(&arms) {
                let c = cross(omega, cross(omega, *r));
                acceleration[n as usize] = [0, 1, 2].map(|i| a_ref[i] + c[i]);
            }
        }
    }
}

impl ImplicitBody {
    /// Displacements of the body's nodes at its current pose.
    fn displacements(&self, model: &Model) -> Vec<[f64; 3]> {
        let _ = model;
        self.arms
            .iter()
            .map(|a| {
                let turned = mat_vec(&self.rotation, *a);
                [0, 1, 2].map(|i| self.u_ref[i] + turned[i] - a[i])
            })
            .collect()
    }

    /// r_i = x_i − x_ref of the body's nodes at displacements `u`.
    fn current_arms(&self, coords: &[[f64; 3]], u: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let r = self.nodes[0] as usize;
        let xr = [0, 1, 2].map(|i| coords[r][i] + u[r][i]);
        self.nodes
            .iter()
            .map(|&n| [0, 1, 2].map(|i| coords[n as usize][i] + u[n as usize][i] - xr[i]))
            .collect()
    }

    /// r_i from the pose (equal to [`Self::current_arms`] on the body's iterates).
    fn current_arms_cached(&self) -> Vec<[f64; 3]> {
        self.arms
            .iter()
            .map(|a| mat_vec(&self.rotation, *a))
            .collect()
    }

    /// The column of T for direction `k` as a full vector.
    fn direction_column(&self, k: usize, arms: &[[f64; 3]], n_dof: usize) -> Vec<f64> {
        let mut t = vec![0.0; n_dof];
        for (&n, r) in self.nodes.iter().zip(arms) {
            let d = direction_at(k, r);
            for i in 0..3 {
                t[3 * n as usize + i] = d[i];
            }
        }
        t
    }

    /// G = (Σ r_f, Σ r × r_f − M + J_r θ̈) of the nodal residual.
    fn generalized(
        &self,
        coords: &[[f64; 3]],
        u: &[[f64; 3]],
        residual: &[f64],
        applied: [f64; 3],
    ) -> [f64; 6] {
        let mut g = [0.0; 6];
        for (&n, r) in self.nodes.iter().zip(self.current_arms(coords, u)) {
            let k = 3 * n as usize;
            let f = [residual[k], residual[k + 1], residual[k + 2]];
            let m = cross(r, f);
            for i in 0..3 {
                g[i] += f[i];
                g[3 + i] += m[i];
            }
        }
        for i in 0..3 {
            g[3 + i] += self.rotary_moment[i] - applied[i];
        }
        g
    }
}

/// δx of a node with arm r for a unit step in generalized direction `k`: e_k (translation)
/// or e_k × r (rotation).
fn direction_at(k: usize, r: &[f64; 3]) -> [f64; 3] {
    let mut e = [0.0; 3];
    e[k % 3] = 1.0;
    if k < 3 {
        e
    } else {
        cross(e, *r)
    }
}

/// Σ over the body's nodes of a · b (3 dofs each).
fn dot_body(a: &[f64], b: &[f64], nodes: &[u32]) -> f64 {
    nodes
        .iter()
        .map(|&n| {
            let d = 3 * n as usize;
            a[d] * b[d] + a[d + 1] * b[d + 1] + a[d + 2] * b[d + 2]
        })
        .sum()
}

/// R J Rᵀ.
fn spatial(rotation: &Mat3, inertia: &Mat3) -> Mat3 {
    let rt = [0, 1, 2].map(|i| [0, 1, 2].map(|j| rotation[j][i]));
    mat_mul(&mat_mul(rotation, inertia), &rt)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Requirement (consistent tangent): for nodal forces f_i = K (x_i − X_i) + f₀ of a
    /// stiff anisotropic spring field at the tied nodes, the generalized residual
    /// G(q) = (Σ f_i, Σ r_i × f_i) under the update R ← exp(δφ̂) R has the derivative
    /// Tᵀ K T + K_geo: central differences agree within 1e-6 relative.
    #[test]
    fn generalized_tangent_matches_finite_differences() {
        let arms = [
            [0.3, 0.1, -0.2],
            [-0.4, 0.2, 0.1],
            [0.1, -0.5, 0.3],
            [0.0, 0.2, 0.6],
        ];
        let k = [[3.0, 0.5, 0.2], [0.5, 2.0, -0.3], [0.2, -0.3, 4.0]];
        let f0 = [0.7, -0.4, 1.1];
        let base_theta = [0.3, -0.2, 0.5];
        let base_u = [0.05, -0.02, 0.01];
        // Pose → (nodal forces, arms).
        let forces = |u: [f64; 3], r: &Mat3| -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
            let mut fs = Vec::new();
            let mut rs = Vec::new();
            for a in &arms {
                let ra = mat_vec(r, *a);
                let disp = [0, 1, 2].map(|i| u[i] + ra[i] - a[i]);
                let kd = mat_vec(&k, disp);
                fs.push([0, 1, 2].map(|i| kd[i] + f0[i]));
                rs.push(ra);
            }
            (fs, rs)
        };
        let generalized = |u: [f64; 3], r: &Mat3| -> [f64; 6] {
            let (fs, rs) = forces(u, r);
            let mut g = [0.0; 6];
            for (f, a) in fs.iter().zip(&rs) {
                let m = cross(*a, *f);
                for i in 0..3 {
                    g[i] += f[i];
                    g[3 + i] += m[i];
                }
            }
            g
        };
        let r0 = rotation_matrix(base_theta);
        // Analytical: Tᵀ K T + K_geo.
        let (fs, rs) = forces(base_u, &r0);
        let mut analytic = [[0.0; 6]; 6];
        for (f, r) in fs.iter().zip(&rs) {
            let t: Vec<[f64; 3]> = (0..6).map(|q| direction_at(q, r)).collect();
            for a in 0..6 {
                for b in 0..6 {
                    let kt = mat_vec(&k, t[b]);
                    analytic[a][b] += (0..3).map(|i| t[a][i] * kt[i]).sum::<f64>();
                }
            }
            let fr: f64 = (0..3).map(|i| f[i] * r[i]).sum();
            for i in 0..3 {
                for j in 0..3 {
                    analytic[3 + i][3 + j] += r[i] * f[j] - if i == j { fr } else { 0.0 };
                }
            }
        }
        let h = 1e-6;
        let mut worst = 0.0f64;
        let norm = analytic
            .iter()
            .flatten()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        for b in 0..6 {
            let at = |s: f64| {
                let mut u = base_u;
                let mut turn = [0.0; 3];
                if b < 3 {
                    u[b] += s;
                } else {
                    turn[b - 3] = s;
                }
                generalized(u, &mat_mul(&rotation_matrix(turn), &r0))
            };
            let (gp, gm) = (at(h), at(-h));
            for a in 0..6 {
                let fd = (gp[a] - gm[a]) / (2.0 * h);
                worst = worst.max((fd - analytic[a][b]).abs());
            }
        }
        eprintln!(
            "generalized tangent vs central differences: {:.2e} of {norm:.3}",
            worst / norm
        );
        assert!(worst < 1e-6 * norm, "tangent off by {worst}");
    }
}

//! One increment of a homogeneous material point: Newton on the free components of F (and
//! the pressure of an incompressible law) until the free faces carry no traction and a
//! stress-controlled component carries its target.
//!
//! Unknowns x_k enter F linearly, F = F̂ + Σ x_k G_k (G_k a 0/1 pattern: one free stretch,
//! or F11 and F22 together for equibiaxial stress control); the equations are
//! r_k = P : W_k − p_k (P = F S the nominal stress, W_k the conjugate pattern, normalised) or
//! J − 1 = 0. The Jacobian comes from the material tangent ℂ = dS/dE of the update
//! (algorithmic for laws with internal state):
//!
//! ```text
//! dE = sym(Fᵀ dF),   dS = ℂ : dE,   dP = dF S + F dS,   dJ = J tr(F⁻¹ dF)
//! incompressible:    S = S_iso + q C⁻¹,   dS = ℂ_iso : dE − 2 q C⁻¹ dE C⁻¹ + dq C⁻¹
//! ```
//!
//! Convergence: max |r_k| ≤ 1e-12 × (the largest |P_iJ| or μ0), or a Newton step below
//! 1e-15 of the unknowns (round-off limited residual of a stiff bulk modulus). Steps that
//! make the material fail, a free stretch non-positive or the residual grow are halved
//! (backtracking, at most 30 times).
//!
//! Modified Newton: the Jacobian is kept from the last evaluation that computed the
//! material tangent (also across increments), and the iterations in between ask the
//! material for its stress only ([`TangentRequest::StressOnly`]). A step with the kept
//! Jacobian is taken when it shrinks the residual at least to [`CONTRACTION`] of what it
//! was; otherwise the tangent is recomputed at the current unknowns and the iteration is
//! full Newton. The converged state is the same (same equations, same tolerance); what
//! changes is the cost: the tangent of `*HYSTERESIS` is 12 more local creep solves (central
//! differences), so a kept tangent makes an increment several times cheaper.

use nalgebra::{Matrix3, Matrix4, Vector4};

use super::program::{Control, LoadProgram, Mode};

use crate::material::kinematics::VOIGT;
use crate::material::{Material, MaterialInput, MaterialResponse, Outcome, TangentRequest};

/// Largest number of unknowns (uniaxial stress control of an incompressible law: F11, F22,
/// F33, q).
const MAX_UNKNOWNS: usize = 4;
/// Newton iterations per increment.
const ITERATIONS: usize = 60;
/// Relative residual tolerance.
const TOLERANCE: f64 = 1e-12;
/// Relative step below which the iteration has converged to round-off.
const STEP_TOLERANCE: f64 = 1e-15;
/// Halvings of a Newton step.
const BACKTRACKS: usize = 30;
/// Largest ratio |r_new| / |r| for a step with a kept Jacobian to count as converging:
/// above it the tangent is recomputed.
const CONTRACTION: f64 = 0.25;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Unknown {
    /// Components of F (a 0/1 pattern).
    Gradient(Matrix3<f64>),
    /// The pressure-like multiplier q of an incompressible law (S = S_iso + q C⁻¹).
    Pressure,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Equation {
    /// P : W = target (W normalised so that P : W is the mean of the components).
    Nominal(Matrix3<f64>),
    /// J = 1.
    Volume,
}

/// Why an increment failed.
#[derive(Clone, Debug, PartialEq)]
pub struct IncrementFailure {
    pub reason: String,
}

/// The unknowns and equations of a program (set up once per drive).
#[derive(Clone, Debug)]
pub(crate) struct Setup {
    unknowns: [Unknown; MAX_UNKNOWNS],
    equations: [Equation; MAX_UNKNOWNS],
    /// Which equations are stress-controlled (their target is the driven value).
    driven_equation: [bool; MAX_UNKNOWNS],
    count: usize,
    incompressible: bool,
    mode: Mode,
    control: Control,
    /// Stiffness κ of a spring in series with the driven component (0: none): the driven
    /// equation becomes P:W + κ x = κ x_driven.
    series: f64,
}

fn unit(i: usize, j: usize) -> Matrix3<f64> {
    let mut m = Matrix3::zeros();
    m[(i, j)] = 1.0;
    m
}

impl Setup {
    pub(crate) fn new(material: &dyn Material, program: &LoadProgram) -> Setup {
        let mode = program.mode();
        let control = program.control();
        let incompressible = material.incompressible();
        let mut unknowns = Vec::with_capacity(MAX_UNKNOWNS);
        let mut equations = Vec::with_capacity(MAX_UNKNOWNS);
        let mut driven = Vec::with_capacity(MAX_UNKNOWNS);
        let series = program.series_stiffness().unwrap_or(0.0);
        // Under a series spring the driven component is an unknown, as under stress control.
        let stress = control == Control::Stress || series > 0.0;
        let mut push = |u: Unknown, e: Equation, d: bool| {
            unknowns.push(u);
            equations.push(e);
            driven.push(d);
        };
        // The driven component under stress control.
        if stress {
            let (g, w) = match mode {
                Mode::Uniaxial | Mode::Planar => (unit(0, 0), unit(0, 0)),
                Mode::Equibiaxial => (unit(0, 0) + unit(1, 1), (unit(0, 0) + unit(1, 1)) * 0.5),
                Mode::SimpleShear => (unit(0, 2), unit(0, 2)),
                Mode::Gradient => unreachable!("refused by LoadProgram::new"),
            };
            push(Unknown::Gradient(g), Equation::Nominal(w), true);
        }
        // Traction-free lateral faces.
        let free: &[usize] = match mode {
            Mode::Uniaxial => &[1, 2],
            Mode::Equibiaxial | Mode::Planar => &[2],
            Mode::SimpleShear | Mode::Gradient => &[],
        };
        for &k in free {
            push(
                Unknown::Gradient(unit(k, k)),
                Equation::Nominal(unit(k, k)),
                false,
            );
        }
        if incompressible {
            let equation = match mode {
                Mode::SimpleShear => Equation::Nominal(unit(1, 1)),
                Mode::Gradient => Equation::Nominal(unit(2, 2)),
                _ => Equation::Volume,
            };
            push(Unknown::Pressure, equation, false);
        }
        let count = unknowns.len();
        let mut u = [Unknown::Pressure; MAX_UNKNOWNS];
        let mut e = [Equation::Volume; MAX_UNKNOWNS];
        let mut d = [false; MAX_UNKNOWNS];
        u[..count].copy_from_slice(&unknowns);
        e[..count].copy_from_slice(&equations);
        d[..count].copy_from_slice(&driven);
        Setup {
            unknowns: u,
            equations: e,
            driven_equation: d,
            count,
            incompressible,
            mode,
            control,
            series,
        }
    }

    /// The prescribed part F̂ of F at driven value(s) `value` (unknown components zero).
    fn prescribed(&self, value: &[f64]) -> Matrix3<f64> {
        let mut f = Matrix3::identity();
        if self.mode == Mode::Gradient {
            for i in 0..3 {
                for j in 0..3 {
                    f[(i, j)] = value[3 * i + j];
                }
            }
            return f;
        }
        if self.control != Control::Stress {
            let v = value[0];
            let driven = match self.control {
                Control::Strain if self.mode != Mode::SimpleShear => 1.0 + v,
                _ => v,
            };
            match self.mode {
                Mode::Uniaxial | Mode::Planar => f[(0, 0)] = driven,
                Mode::Equibiaxial => {
                    f[(0, 0)] = driven;
                    f[(1, 1)] = driven;
                }
                Mode::SimpleShear => f[(0, 2)] = driven,
                Mode::Gradient => {}
            }
        }
        for k in 0..self.count {
            if let Unknown::Gradient(g) = self.unknowns[k] {
                f.component_mul_assign(&g.map(|x| 1.0 - x));
            }
        }
        f
    }

    /// Initial values of the unknowns (undeformed, unloaded).
    pub(crate) fn initial(&self) -> Vector4<f64> {
        let mut x = Vector4::zeros();
        for k in 0..self.count {
            x[k] = match self.unknowns[k] {
                Unknown::Gradient(g) if g[(0, 2)] == 1.0 => 0.0,
                Unknown::Gradient(_) => 1.0,
                Unknown::Pressure => 0.0,
            };
        }
        x
    }

    fn gradient(&self, base: &Matrix3<f64>, x: &Vector4<f64>) -> Matrix3<f64> {
        let mut f = *base;
        for k in 0..self.count {
            if let Unknown::Gradient(g) = self.unknowns[k] {
                f += g * x[k];
            }
        }
        f
    }

    /// Targets of the equations at driven value(s) `value`. Under a series spring the
    /// driven target is κ times the driven F component (the spring's far end).
    fn targets(&self, value: &[f64]) -> Vector4<f64> {
        let mut t = Vector4::zeros();
        for k in 0..self.count {
            if self.driven_equation[k] {
                t[k] = if self.series > 0.0 {
                    let component = match self.control {
                        Control::Strain if self.mode != Mode::SimpleShear => 1.0 + value[0],
                        _ => value[0],
                    };
                    self.series * component
                } else {
                    value[0]
                };
            }
        }
        t
    }
}

/// Scratch of one drive: the state at the start (s0) and end (s1) of the increment, the
/// material response, and the last converged kinematics. Allocated once per drive.
#[derive(Debug)]
pub(crate) struct Workspace {
    pub s0: Vec<f64>,
    pub s1: Vec<f64>,
    pub response: MaterialResponse,
    /// F at the start of the increment (converged).
    pub f_start: Matrix3<f64>,
    /// Unknowns at the last two converged increments (for the predictor).
    pub x: Vector4<f64>,
    pub x_previous: Vector4<f64>,
    pub dt_previous: f64,
    /// The Jacobian of the last evaluation with the material tangent (modified Newton).
    pub jacobian: Option<Matrix4<f64>>,
}

impl Workspace {
    pub(crate) fn new(material: &dyn Material, setup: &Setup) -> Self {
        let size = material.state_layout().size();
        let mut s0 = vec![0.0; size];
        material.init_state(&mut s0);
        let s1 = s0.clone();
        let x = setup.initial();
        Workspace {
            s0,
            s1,
            response: MaterialResponse::default(),
            f_start: Matrix3::identity(),
            x,
            x_previous: x,
            dt_previous: 0.0,
            jacobian: None,
        }
    }
}

/// The converged end state of an increment.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Converged {
    pub f: Matrix3<f64>,
    /// Full PK2 stress (with the pressure of an incompressible law).
    pub pk2: Matrix3<f64>,
    pub iterations: usize,
}

/// Residuals, stress and (with the tangent) the Jacobian at unknowns `x`.
struct Evaluation {
    residual: Vector4<f64>,
    jacobian: Matrix4<f64>,
    pk2: Matrix3<f64>,
    scale: f64,
}

fn voigt_strain(m: &Matrix3<f64>) -> nalgebra::Vector6<f64> {
    let mut v = nalgebra::Vector6::zeros();
    for (k, &(i, j)) in VOIGT.iter().enumerate() {
        v[k] = if i == j {
            m[(i, i)]
        } else {
            m[(i, j)] + m[(j, i)]
        };
    }
    v
}

fn symmetric_from_voigt(v: &nalgebra::Vector6<f64>) -> Matrix3<f64> {
    let mut m = Matrix3::zeros();
    for (k, &(i, j)) in VOIGT.iter().enumerate() {
        m[(i, j)] = v[k];
        m[(j, i)] = v[k];
    }
    m
}

#[allow(clippy::too_many_arguments)]
fn evaluate(
    material: &dyn Material,
    setup: &Setup,
    ws: &mut Workspace,
    base: &Matrix3<f64>,
    targets: &Vector4<f64>,
    x: &Vector4<f64>,
    dt: f64,
    time: f64,
    request: TangentRequest,
) -> Result<Evaluation, String> {
    let f = setup.gradient(base, x);
    let j = f.determinant();
    if j.is_nan() || j <= 0.0 {
        return Err(format!("det F = {j:e} is not positive"));
    }
    let input = MaterialInput {
        f0: &ws.f_start,
        f1: &f,
        dt,
        time,
    };
    let outcome = material.update(&input, &ws.s0, &mut ws.s1, request, &mut ws.response);
    match outcome {
        Outcome::Converged => {}
        Outcome::Unreliable { reason } | Outcome::Failed { reason } => return Err(reason),
    }
    let r = &ws.response;
    let Some(c_inv) = r.right_cauchy_green.try_inverse() else {
        return Err("C is singular".into());
    };
    let q_index = (0..setup.count).find(|&k| setup.unknowns[k] == Unknown::Pressure);
    let q = q_index.map_or(0.0, |k| x[k]);
    let with_tangent = request == TangentRequest::Consistent;
    let (pk2, tangent) = if setup.incompressible {
        (r.stress_iso + c_inv * q, r.tangent_iso)
    } else {
        (r.full_stress(), r.full_tangent())
    };
    let tangent = match tangent {
        Some(t) => t,
        None if with_tangent => return Err("the material gave no tangent".into()),
        None => nalgebra::Matrix6::zeros(),
    };
    let nominal = f * pk2;
    let scale = nominal
        .amax()
        .max(material.initial_moduli().0.abs())
        .max(1e-300);
    let mut residual = Vector4::zeros();
    let mut jacobian = Matrix4::identity();
    let f_inv = f.try_inverse().unwrap_or_else(Matrix3::identity);
    for (e, equation) in setup.equations[..setup.count].iter().enumerate() {
        residual[e] = match equation {
            Equation::Nominal(w) => nominal.component_mul(w).sum() - targets[e],
            Equation::Volume => j - 1.0,
        };
        // The series spring's force κ x on the driven equation (its unknown has the same
        // index: both are pushed first).
        if setup.series > 0.0 && setup.driven_equation[e] {
            residual[e] += setup.series * x[e];
        }
    }
    if !with_tangent {
        return Ok(Evaluation {
            residual,
            jacobian,
            pk2,
            scale,
        });
    }
    for (k, unknown) in setup.unknowns[..setup.count].iter().enumerate() {
        let (d_nominal, d_j) = match unknown {
            Unknown::Gradient(g) => {
                let de = (f.transpose() * g + g.transpose() * f) * 0.5;
                let mut ds = symmetric_from_voigt(&(tangent * voigt_strain(&de)));
                if setup.incompressible {
                    ds -= c_inv * de * c_inv * (2.0 * q);
                }
                (g * pk2 + f * ds, j * (f_inv * g).trace())
            }
            Unknown::Pressure => (f * c_inv, 0.0),
        };
        for (e, equation) in setup.equations[..setup.count].iter().enumerate() {
            jacobian[(e, k)] = match equation {
                Equation::Nominal(w) => d_nominal.component_mul(w).sum(),
                Equation::Volume => d_j,
            };
        }
    }
    for e in 0..setup.count {
        if setup.series > 0.0 && setup.driven_equation[e] {
            jacobian[(e, e)] += setup.series;
        }
    }
    Ok(Evaluation {
        residual,
        jacobian,
        pk2,
        scale,
    })
}

/// Solve one increment from time `t0` (the converged state in `ws`) to `t1`, where the
/// driven value(s) are `value`; on success `ws.s1` holds the end state (not yet committed).
pub(crate) fn increment(
    material: &dyn Material,
    setup: &Setup,
    ws: &mut Workspace,
    t0: f64,
    t1: f64,
    value: &[f64],
) -> Result<Converged, IncrementFailure> {
    let dt = t1 - t0;
    let time = t1;
    let base = setup.prescribed(value);
    let targets = setup.targets(value);
    let n = setup.count;
    // Predictor: linear extrapolation of the unknowns in time.
    let mut x = ws.x;
    if ws.dt_previous > 0.0 {
        let trial = ws.x + (ws.x - ws.x_previous) * (dt / ws.dt_previous);
        // Keep free stretches positive.
        let ok = (0..n).all(|k| match setup.unknowns[k] {
            Unknown::Gradient(g) if g[(0, 2)] != 1.0 => trial[k] > 0.2 * ws.x[k],
            _ => true,
        });
        if ok {
            x = trial;
        }
    }
    let fail = |reason: String| IncrementFailure { reason };
    let at = |ws: &mut Workspace, x: &Vector4<f64>, request| {
        evaluate(material, setup, ws, &base, &targets, x, dt, time, request)
    };
    // The kept Jacobian (of an earlier tangent), if any: then the predictor is evaluated
    // for its stress only.
    let mut kept = ws.jacobian;
    let first = if kept.is_some() {
        TangentRequest::StressOnly
    } else {
        TangentRequest::Consistent
    };
    let mut eval = match at(ws, &x, first) {
        Ok(e) => e,
        Err(_) => {
            // The extrapolation went too far: restart from the last converged state.
            x = ws.x;
            at(ws, &x, first).map_err(fail)?
        }
    };
    let mut jacobian = kept.unwrap_or(eval.jacobian);
    for iteration in 0..ITERATIONS {
        let norm = eval.residual.amax();
        if norm <= TOLERANCE * eval.scale {
            ws.jacobian = Some(jacobian);
            return Ok(finish(setup, ws, &base, x, eval.pk2, iteration, dt));
        }
        let Some(step) = jacobian.lu().solve(&eval.residual) else {
            if kept.take().is_some() {
                // A kept Jacobian went singular: the tangent at the current unknowns.
                eval = at(ws, &x, TangentRequest::Consistent).map_err(fail)?;
                jacobian = eval.jacobian;
                continue;
            }
            return Err(fail(format!(
                "the free components have no stiffness (singular Jacobian) at t = {}",
                time
            )));
        };
        if !step.iter().all(|s| s.is_finite()) {
            return Err(fail("the Newton step is not finite".into()));
        }
        let size = (0..n).map(|k| x[k].abs().max(1.0)).fold(0.0f64, f64::max);
        if kept.is_some() {
            // Modified Newton: the full step with the kept Jacobian, taken if it contracts.
            let trial = x - step;
            let positive = (0..n).all(|k| match setup.unknowns[k] {
                Unknown::Gradient(g) if g[(0, 2)] != 1.0 => trial[k] > 0.0,
                _ => true,
            });
            if positive {
                if let Ok(e) = at(ws, &trial, TangentRequest::StressOnly) {
                    if e.residual.amax() <= CONTRACTION * norm {
                        x = trial;
                        eval = e;
                        if step.amax() <= STEP_TOLERANCE * size {
                            ws.jacobian = Some(jacobian);
                            return Ok(finish(setup, ws, &base, x, eval.pk2, iteration + 1, dt));
                        }
                        continue;
                    }
                }
            }
            // It does not: the tangent at the current unknowns, then full Newton.
            kept = None;
            eval = at(ws, &x, TangentRequest::Consistent).map_err(fail)?;
            jacobian = eval.jacobian;
            continue;
        }
        let lu = jacobian.lu();
        let step_size = scaled_size(setup, &step, eval.scale);
        let mut length = 1.0;
        let mut accepted = None;
        let mut last_error = String::new();
        for _ in 0..BACKTRACKS {
            let trial = x - step * length;
            let positive = (0..n).all(|k| match setup.unknowns[k] {
                Unknown::Gradient(g) if g[(0, 2)] != 1.0 => trial[k] > 0.0,
                _ => true,
            });
            if positive {
                match at(ws, &trial, TangentRequest::StressOnly) {
                    Ok(e)
                        if e.residual.amax() < norm
                            || natural_monotonicity(setup, &lu, &e, step_size, length)
                            || step.amax() * length <= 1e-10 * size =>
                    {
                        accepted = Some((trial, e));
                        break;
                    }
                    Ok(_) => {}
                    Err(why) => last_error = why,
                }
            }
            length *= 0.5;
        }
        let Some((trial, e)) = accepted else {
            return Err(fail(if last_error.is_empty() {
                format!(
                    "no Newton step reduces the residual (|r| = {norm:.3e}) at t = {}",
                    time
                )
            } else {
                format!("at t = {}: {last_error}", time)
            }));
        };
        x = trial;
        eval = e;
        // The next iterations keep this Jacobian while it contracts.
        kept = Some(jacobian);
        if step.amax() * length <= STEP_TOLERANCE * size {
            ws.jacobian = Some(jacobian);
            return Ok(finish(setup, ws, &base, x, eval.pk2, iteration + 1, dt));
        }
    }
    Err(fail(format!(
        "the free components did not converge in {ITERATIONS} iterations at t = {} (|r| = {:.3e})",
        time,
        eval.residual.amax()
    )))
}

/// Size of a change of the unknowns: the largest component, a pressure unknown measured
/// against the stress scale (the stretches are O(1)).
fn scaled_size(setup: &Setup, dx: &Vector4<f64>, scale: f64) -> f64 {
    (0..setup.count)
        .map(|k| match setup.unknowns[k] {
            Unknown::Pressure => dx[k].abs() / scale,
            Unknown::Gradient(_) => dx[k].abs(),
        })
        .fold(0.0, f64::max)
}

/// Deuflhard's restricted natural monotonicity test (Deuflhard, *Newton Methods for
/// Nonlinear Problems*, 2004, §3.3, NLEQ-ERR): a damped step of length λ is accepted when
/// the simplified Newton correction J⁻¹ r(x − λ Δx) at the trial point, with the
/// iteration's Jacobian, is at most (1 − λ/4) of the Newton correction Δx.
///
/// Why besides the residual test: the residual's components have incommensurate
/// stiffnesses. On a nearly incompressible law (K/μ = 5e5) with a soft free direction (a
/// series spring, or a stress-controlled stretch) a full step of size Δ in the driven
/// stretch leaves a second-order volume error, K Δ² in the lateral residuals, far above
/// the first-order residual κ Δ it removed, so a residual test halves the step until
/// λ ≈ √(κ / (K Δ)) (about 1 %) and 60 iterations end far from the solution. Measured in
/// the correction (affine invariant: the Jacobian maps that volume error back to a change
/// of Δ² in the stretches), the same full step is a contraction.
fn natural_monotonicity(
    setup: &Setup,
    lu: &nalgebra::LU<f64, nalgebra::U4, nalgebra::U4>,
    trial: &Evaluation,
    step_size: f64,
    length: f64,
) -> bool {
    lu.solve(&trial.residual).is_some_and(|simplified| {
        simplified.iter().all(|v| v.is_finite())
            && scaled_size(setup, &simplified, trial.scale) <= (1.0 - 0.25 * length) * step_size
    })
}

fn finish(
    setup: &Setup,
    ws: &mut Workspace,
    base: &Matrix3<f64>,
    x: Vector4<f64>,
    pk2: Matrix3<f64>,
    iterations: usize,
    dt: f64,
) -> Converged {
    let f = setup.gradient(base, &x);
    ws.x_previous = ws.x;
    ws.x = x;
    ws.dt_previous = dt;
    Converged { f, pk2, iterations }
}

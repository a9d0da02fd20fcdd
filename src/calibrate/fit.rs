//! The objective, the least-squares fit and the statistics at the solution.
//!
//! **Objective.** Recording r (weight w_r) has K_r compared columns c, each with N_rc
//! samples y_i inside the simulated time range and range R_rc = max y − min y. The
//! simulation s is interpolated linearly at the recording's times, and
//!
//! ```text
//! residual_i = √(w_r / (K_r N_rc)) · (s(t_i) − y_i) / R_rc
//! Φ = Σ residual_i² = Σ_r w_r · (1/K_r) Σ_c NRMSE_rc²,   NRMSE_rc = RMSE_rc / R_rc
//! ```
//!
//! so that neither the units, nor the number of samples, nor the number of columns of a
//! recording decide how much it counts: only its weight does.
//!
//! **Variables.** Each free parameter is fitted through u = ln x (log scale) or u = x / |x₀|
//! (linear, x₀ the start value), and its bounds through the MINUIT transformations of
//! [`crate::solve::least_squares`]; the Jacobian's 2n columns are evaluated in parallel.
//!
//! **Statistics.** At the solution the Jacobian J_u = ∂residual/∂u is computed again by
//! central differences (without the bound transformation, which is singular at a bound),
//! and with s² = Φ / (m − n) (m residuals, n free parameters)
//!
//! ```text
//! Cov_u = s² (J_uᵀ J_u)⁻¹,   se(x_k) = |dx_k/du_k| √Cov_u,kk,
//! corr_kl = Cov_u,kl / √(Cov_u,kk Cov_u,ll)
//! ```
//!
//! (the standard linearised estimates: they assume the normalised residuals are
//! independent with a common variance; a singular JᵀJ leaves the parameters it cannot
//! separate with an infinite standard error). A dependent parameter's standard error
//! follows by the delta method: A = K σ_ref^−m gives se(A) = A |ln σ_ref| se(m).

use super::params::{Dependent, FreeParameter};
use crate::post::signal;
use crate::solve::least_squares::{self, Bound, Residual};
use rayon::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Simulated series of one case, named like history outputs, at common times.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Curves {
    pub time: Vec<f64>,
    pub series: Vec<(String, Vec<f64>)>,
}

impl Curves {
    /// The series `name` (exact, else ignoring ASCII case).
    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.series
            .iter()
            .find(|(n, _)| n == name)
            .or_else(|| {
                self.series
                    .iter()
                    .find(|(n, _)| n.eq_ignore_ascii_case(name))
            })
            .map(|(_, v)| v.as_slice())
    }
}

/// What the fit calls: the model's curves for one case at the parameter values (the free
/// parameters in order, then the dependent one if any).
pub trait Simulator: Sync {
    fn simulate(&self, case: usize, values: &[f64]) -> Result<Curves, String>;
}

/// One recorded column to match.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetColumn {
    pub name: String,
    pub values: Vec<f64>,
}

/// One recording: the samples to match and its weight.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    pub name: String,
    pub weight: f64,
    pub time: Vec<f64>,
    pub columns: Vec<TargetColumn>,
}

/// The least-squares problem.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    pub parameters: Vec<FreeParameter>,
    pub dependent: Option<Dependent>,
    pub targets: Vec<Target>,
}

/// Settings of the fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitOptions {
    /// Relative finite-difference step in the internal variables.
    pub fd_step: f64,
    /// Most residual evaluations per (n + 1).
    pub patience: usize,
    /// Stopping tolerance on the relative reduction of Φ and change of u.
    pub tolerance: f64,
    /// Standard errors and correlations at the solution (2 n more evaluations). Without
    /// them (a caller that compares fits, like `tread diagnose`) the standard errors are
    /// NaN and the correlation matrix is NaN.
    pub statistics: bool,
    /// The optimiser's initial step bound (MINPACK's `factor`, [`least_squares::Options`]).
    pub step_bound: f64,
    /// Forward differences for the optimiser's Jacobian (n simulations per Jacobian instead
    /// of 2 n; `least_squares::Options::forward_differences`).
    pub forward_differences: bool,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            fd_step: 1e-6,
            patience: 30,
            tolerance: 1e-8,
            statistics: true,
            step_bound: 100.0,
            forward_differences: false,
        }
    }
}

/// Fit metrics of one recording column.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ColumnMetrics {
    pub column: String,
    pub samples: usize,
    pub rmse: f64,
    pub nrmse: f64,
}

/// Fit metrics of one recording: per column, and the recording's NRMSE
/// √(mean over its columns of NRMSE²).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct TargetMetrics {
    pub recording: String,
    pub weight: f64,
    pub nrmse: f64,
    pub columns: Vec<ColumnMetrics>,
}

/// The result of a fit.
#[derive(Clone, Debug, PartialEq)]
pub struct FitResult {
    /// Names: the free parameters, then the dependent one.
    pub names: Vec<String>,
    pub start: Vec<f64>,
    pub values: Vec<f64>,
    pub stderr: Vec<f64>,
    /// Correlation of the free parameters (n × n, row-major).
    pub correlation: Vec<Vec<f64>>,
    /// Φ at the start and at the solution.
    pub objective_start: f64,
    pub objective: f64,
    pub metrics: Vec<TargetMetrics>,
    /// The curves at the solution, per target.
    pub curves: Vec<Curves>,
    /// The curves at the start, per target.
    pub start_curves: Vec<Curves>,
    pub evaluations: usize,
    pub termination: String,
    pub residuals: usize,
}

/// Why a fit could not be made or finished.
#[derive(Clone, Debug, PartialEq)]
pub enum FitError {
    /// The model cannot be evaluated at the start (the case and the reason).
    Start { case: usize, reason: String },
    /// A recording column has no sample in the simulated time range.
    NoOverlap { case: usize, column: String },
    /// The recording column is not among the model's series.
    Missing { case: usize, column: String },
    /// The optimiser failed.
    Optimiser(String),
}

impl std::fmt::Display for FitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FitError::Start { case, reason } => {
                write!(
                    f,
                    "case {}: the model cannot be evaluated at the start: {reason}",
                    case + 1
                )
            }
            FitError::NoOverlap { case, column } => write!(
                f,
                "case {}: column {column} has no sample inside the simulated time range",
                case + 1
            ),
            FitError::Missing { case, column } => {
                write!(f, "case {}: the model has no series {column}", case + 1)
            }
            FitError::Optimiser(m) => f.write_str(m),
        }
    }
}

/// Per column: the indices of the samples inside the simulated range, and the weight
/// factor √(w / (K N)) / R.
#[derive(Clone, Debug)]
struct Plan {
    columns: Vec<Vec<(Vec<usize>, f64)>>,
    m: usize,
}

struct Objective<'a> {
    problem: &'a Problem,
    simulator: &'a dyn Simulator,
    plan: &'a Plan,
    evaluations: AtomicUsize,
    best: Mutex<f64>,
    progress: Option<&'a (dyn Fn(usize, f64) + Sync)>,
}

impl Problem {
    /// The values handed to the simulator (free, then dependent) at internal variables u.
    pub fn values(&self, u: &[f64]) -> Vec<f64> {
        let mut x: Vec<f64> = self
            .parameters
            .iter()
            .zip(u)
            .map(|(p, &u)| p.external(u))
            .collect();
        if let Some(d) = &self.dependent {
            x.push(d.value(x[d.exponent]));
        }
        x
    }

    fn names(&self) -> Vec<String> {
        let mut n: Vec<String> = self.parameters.iter().map(|p| p.name.clone()).collect();
        if let Some(d) = &self.dependent {
            n.push(d.name.clone());
        }
        n
    }
}

impl Objective<'_> {
    /// Residuals of every target at internal u; the curves too. With `every_case` false,
    /// the targets of weight 0 (recordings held out from the fit, predicted only) are not
    /// simulated: their residuals are 0 × (s − y) whatever s is, and their curves are
    /// left empty. The search and the statistics need only the weighted targets, so a
    /// held-out recording costs one simulation at the solution instead of one per
    /// evaluation.
    fn evaluate(&self, u: &[f64], r: &mut [f64], every_case: bool) -> Result<Vec<Curves>, String> {
        let x = self.problem.values(u);
        let skipped = |case: usize| !every_case && self.problem.targets[case].weight == 0.0;
        let curves: Vec<Result<Curves, String>> = (0..self.problem.targets.len())
            .into_par_iter()
            .map(|case| {
                if skipped(case) {
                    Ok(Curves::default())
                } else {
                    self.simulator.simulate(case, &x)
                }
            })
            .collect();
        let curves: Vec<Curves> = curves.into_iter().collect::<Result<_, _>>()?;
        let mut k = 0;
        for (case, target) in self.problem.targets.iter().enumerate() {
            for (c, column) in target.columns.iter().enumerate() {
                let (samples, factor) = &self.plan.columns[case][c];
                if skipped(case) {
                    r[k..k + samples.len()].fill(0.0);
                    k += samples.len();
                    continue;
                }
                let sim = curves[case]
                    .get(&column.name)
                    .ok_or_else(|| format!("no series {}", column.name))?;
                for &i in samples {
                    let s = signal::interpolate(&curves[case].time, sim, target.time[i])
                        .ok_or_else(|| {
                            format!("{} ends before t = {}", column.name, target.time[i])
                        })?;
                    r[k] = factor * (s - column.values[i]);
                    k += 1;
                }
            }
        }
        let n = self.evaluations.fetch_add(1, Ordering::Relaxed) + 1;
        let phi: f64 = r.iter().map(|v| v * v).sum();
        let best = {
            let mut b = self.best.lock().unwrap_or_else(|e| e.into_inner());
            if phi < *b {
                *b = phi;
            }
            *b
        };
        if let Some(p) = self.progress {
            p(n, best);
        }
        Ok(curves)
    }
}

impl Residual for Objective<'_> {
    fn residuals(&self, u: &[f64], r: &mut [f64]) -> bool {
        self.evaluate(u, r, false).is_ok()
    }

    fn residuals_batch(&self, us: &[Vec<f64>], rs: &mut [Vec<f64>]) -> Vec<bool> {
        us.par_iter()
            .zip(rs.par_iter_mut())
            .map(|(u, r)| self.residuals(u, r))
            .collect()
    }
}

/// Fit `problem` with `simulator`; `progress(evaluations, best Φ)` is called after every
/// model evaluation.
pub fn fit(
    problem: &Problem,
    simulator: &dyn Simulator,
    options: &FitOptions,
    progress: Option<&(dyn Fn(usize, f64) + Sync)>,
) -> Result<FitResult, FitError> {
    let u0: Vec<f64> = problem
        .parameters
        .iter()
        .map(|p| p.internal(p.start))
        .collect();
    let x0 = problem.values(&u0);
    // The start: which samples fall in the simulated range.
    let start: Vec<Curves> = (0..problem.targets.len())
        .into_par_iter()
        .map(|case| simulator.simulate(case, &x0))
        .collect::<Vec<_>>()
        .into_iter()
        .enumerate()
        .map(|(case, c)| c.map_err(|reason| FitError::Start { case, reason }))
        .collect::<Result<_, _>>()?;
    let mut plan = Plan {
        columns: Vec::new(),
        m: 0,
    };
    for (case, target) in problem.targets.iter().enumerate() {
        let curves = &start[case];
        let (t0, t1) = (
            curves.time.first().copied().unwrap_or(0.0),
            curves.time.last().copied().unwrap_or(0.0),
        );
        let mut cols = Vec::new();
        for column in &target.columns {
            if curves.get(&column.name).is_none() {
                return Err(FitError::Missing {
                    case,
                    column: column.name.clone(),
                });
            }
            let samples: Vec<usize> = (0..target.time.len())
                .filter(|&i| {
                    let t = target.time[i];
                    t >= t0 - 1e-12 * t1.abs()
                        && t <= t1 * (1.0 + 1e-12)
                        && column.values[i].is_finite()
                })
                .collect();
            if samples.is_empty() {
                return Err(FitError::NoOverlap {
                    case,
                    column: column.name.clone(),
                });
            }
            let (lo, hi) = samples
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &i| {
                    (l.min(column.values[i]), h.max(column.values[i]))
                });
            let range = if hi > lo {
                hi - lo
            } else {
                lo.abs().max(1e-300)
            };
            let factor = (target.weight / (target.columns.len() as f64 * samples.len() as f64))
                .sqrt()
                / range;
            plan.m += samples.len();
            cols.push((samples, factor));
        }
        plan.columns.push(cols);
    }
    let objective = Objective {
        problem,
        simulator,
        plan: &plan,
        evaluations: AtomicUsize::new(0),
        best: Mutex::new(f64::INFINITY),
        progress,
    };
    let mut r0 = vec![0.0; plan.m];
    objective
        .evaluate(&u0, &mut r0, false)
        .map_err(|reason| FitError::Start { case: 0, reason })?;
    let objective_start: f64 = r0.iter().map(|v| v * v).sum();
    let bounds: Vec<Bound> = problem
        .parameters
        .iter()
        .map(|p| p.internal_bound())
        .collect();
    let n = u0.len();
    let (u, termination) = if n == 0 {
        (u0.clone(), "nothing to fit".to_string())
    } else {
        let solution = least_squares::minimize_with(
            &objective,
            &u0,
            &bounds,
            plan.m,
            &least_squares::Options {
                relative_step: options.fd_step,
                step_floor: 1.0,
                patience: options.patience,
                tolerance: options.tolerance,
                step_bound: options.step_bound,
                forward_differences: options.forward_differences,
            },
        )
        .map_err(|e| FitError::Optimiser(e.message))?;
        (solution.x, solution.termination)
    };
    let mut r = vec![0.0; plan.m];
    let curves = objective
        .evaluate(&u, &mut r, true)
        .map_err(|e| FitError::Optimiser(format!("the model fails at the solution: {e}")))?;
    let phi: f64 = r.iter().map(|v| v * v).sum();
    // Statistics: the Jacobian in u at the solution, inside the bounds.
    let mut points = Vec::with_capacity(2 * n);
    let mut steps = Vec::with_capacity(n);
    for k in 0..n {
        let h = options.fd_step * u[k].abs().max(1.0);
        let (mut plus, mut minus) = (u.clone(), u.clone());
        plus[k] += h;
        minus[k] -= h;
        // One-sided next to a bound.
        if !bounds[k].contains(plus[k]) {
            plus[k] = u[k];
        }
        if !bounds[k].contains(minus[k]) {
            minus[k] = u[k];
        }
        steps.push(plus[k] - minus[k]);
        points.push(plus);
        points.push(minus);
    }
    let mut rs = vec![vec![0.0; plan.m]; 2 * n];
    let ok = if options.statistics {
        objective.residuals_batch(&points, &mut rs)
    } else {
        vec![false; 2 * n]
    };
    let mut jacobian = nalgebra::DMatrix::<f64>::zeros(plan.m, n);
    for k in 0..n {
        if ok[2 * k] && ok[2 * k + 1] && steps[k] > 0.0 {
            for i in 0..plan.m {
                jacobian[(i, k)] = (rs[2 * k][i] - rs[2 * k + 1][i]) / steps[k];
            }
        }
    }
    let (se_u, correlation) = if options.statistics {
        covariance(&jacobian, phi, plan.m)
    } else {
        (vec![f64::NAN; n], vec![vec![f64::NAN; n]; n])
    };
    let values = problem.values(&u);
    let mut stderr: Vec<f64> = (0..n)
        .map(|k| problem.parameters[k].derivative(u[k]).abs() * se_u[k])
        .collect();
    if let Some(d) = &problem.dependent {
        let a = values[n];
        stderr.push(a * d.reference_stress.ln().abs() * stderr[d.exponent]);
    }
    let metrics = metrics(problem, &plan, &curves);
    Ok(FitResult {
        names: problem.names(),
        start: x0,
        values,
        stderr,
        correlation,
        objective_start,
        objective: phi,
        metrics,
        curves,
        start_curves: start,
        evaluations: objective.evaluations.load(Ordering::Relaxed),
        termination,
        residuals: plan.m,
    })
}

/// Standard errors (in the Jacobian's variables) and the correlation matrix, from J and
/// Φ = Σ r² with m residuals.
pub fn covariance(
    jacobian: &nalgebra::DMatrix<f64>,
    phi: f64,
    m: usize,
) -> (Vec<f64>, Vec<Vec<f64>>) {
    let n = jacobian.ncols();
    let dof = m.saturating_sub(n).max(1) as f64;
    let s2 = phi / dof;
    let jtj = jacobian.transpose() * jacobian;
    let inverse = jtj
        .clone()
        .try_inverse()
        .filter(|inv| inv.iter().all(|v| v.is_finite()));
    let Some(inverse) = inverse else {
        return (vec![f64::INFINITY; n], vec![vec![f64::NAN; n]; n]);
    };
    let cov = inverse * s2;
    let se: Vec<f64> = (0..n).map(|k| cov[(k, k)].max(0.0).sqrt()).collect();
    let correlation = (0..n)
        .map(|k| (0..n).map(|l| cov[(k, l)] / (se[k] * se[l])).collect())
        .collect();
    (se, correlation)
}

fn metrics(problem: &Problem, plan: &Plan, curves: &[Curves]) -> Vec<TargetMetrics> {
    problem
        .targets
        .iter()
        .enumerate()
        .map(|(case, target)| {
            let columns: Vec<ColumnMetrics> = target
                .columns
                .iter()
                .enumerate()
                .map(|(c, column)| {
                    let (samples, _) = &plan.columns[case][c];
                    let sim = curves[case].get(&column.name).unwrap_or(&[]);
                    let errors: Vec<(f64, f64)> = samples
                        .iter()
                        .filter_map(|&i| {
                            signal::interpolate(&curves[case].time, sim, target.time[i])
                                .map(|s| (s - column.values[i], column.values[i]))
                        })
                        .collect();
                    let n = errors.len().max(1) as f64;
                    let rmse = (errors.iter().map(|e| e.0 * e.0).sum::<f64>() / n).sqrt();
                    let (lo, hi) = errors
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), e| {
                            (l.min(e.1), h.max(e.1))
                        });
                    ColumnMetrics {
                        column: column.name.clone(),
                        samples: errors.len(),
                        rmse,
                        nrmse: if hi > lo { rmse / (hi - lo) } else { f64::NAN },
                    }
                })
                .collect();
            let nrmse = (columns.iter().map(|c| c.nrmse * c.nrmse).sum::<f64>()
                / columns.len().max(1) as f64)
                .sqrt();
            TargetMetrics {
                recording: target.name.clone(),
                weight: target.weight,
                nrmse,
                columns,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y = a + b t, evaluated on the recording's own times.
    struct Line {
        time: Vec<f64>,
    }

    impl Simulator for Line {
        fn simulate(&self, _case: usize, x: &[f64]) -> Result<Curves, String> {
            Ok(Curves {
                time: self.time.clone(),
                series: vec![(
                    "Y".into(),
                    self.time.iter().map(|t| x[0] + x[1] * t).collect(),
                )],
            })
        }
    }

    /// Requirement: on a linear model y = a + b t the fit finds the ordinary least-squares
    /// line, and its standard errors and correlation are the closed forms
    /// se(b) = σ̂ / √Σ(t − t̄)², se(a) = σ̂ √(Σt² / (N Σ(t − t̄)²)), corr(a, b) = −Σt / √(N Σt²),
    /// σ̂² = Σ(y − ŷ)² / (N − 2), whatever the normalisation of the residuals.
    #[test]
    fn linear_problem_has_closed_form_statistics() {
        let time: Vec<f64> = (0..40).map(|i| 0.5 + i as f64 * 0.25).collect();
        // Deterministic "noise".
        let y: Vec<f64> = time
            .iter()
            .enumerate()
            .map(|(i, t)| 2.0 + 0.7 * t + 0.05 * ((i * 7919 % 17) as f64 - 8.0) / 8.0)
            .collect();
        let problem = Problem {
            parameters: vec![
                FreeParameter {
                    name: "a".into(),
                    start: 1.0,
                    lower: None,
                    upper: None,
                    log: false,
                },
                FreeParameter {
                    name: "b".into(),
                    start: 0.3,
                    lower: Some(0.0),
                    upper: Some(5.0),
                    log: false,
                },
            ],
            dependent: None,
            targets: vec![Target {
                name: "line".into(),
                weight: 3.0,
                time: time.clone(),
                columns: vec![TargetColumn {
                    name: "Y".into(),
                    values: y.clone(),
                }],
            }],
        };
        let result = fit(
            &problem,
            &Line { time: time.clone() },
            &FitOptions::default(),
            None,
        )
        .unwrap();
        let n = time.len() as f64;
        let tm = time.iter().sum::<f64>() / n;
        let ym = y.iter().sum::<f64>() / n;
        let sxx: f64 = time.iter().map(|t| (t - tm) * (t - tm)).sum();
        let sxy: f64 = time.iter().zip(&y).map(|(t, y)| (t - tm) * (y - ym)).sum();
        let b = sxy / sxx;
        let a = ym - b * tm;
        let sse: f64 = time
            .iter()
            .zip(&y)
            .map(|(t, y)| (y - a - b * t).powi(2))
            .sum();
        let sigma2 = sse / (n - 2.0);
        let st2: f64 = time.iter().map(|t| t * t).sum();
        let se_b = (sigma2 / sxx).sqrt();
        let se_a = (sigma2 * st2 / (n * sxx)).sqrt();
        let corr = -time.iter().sum::<f64>() / (n * st2).sqrt();
        let rel = |x: f64, y: f64| (x - y).abs() / y.abs();
        assert!(
            rel(result.values[0], a) < 1e-7,
            "{} vs {a}",
            result.values[0]
        );
        assert!(
            rel(result.values[1], b) < 1e-7,
            "{} vs {b}",
            result.values[1]
        );
        assert!(
            rel(result.stderr[0], se_a) < 1e-4,
            "{} vs {se_a}",
            result.stderr[0]
        );
        assert!(
            rel(result.stderr[1], se_b) < 1e-4,
            "{} vs {se_b}",
            result.stderr[1]
        );
        assert!(
            rel(result.correlation[0][1], corr) < 1e-4,
            "{} vs {corr}",
            result.correlation[0][1]
        );
        assert!((result.correlation[0][0] - 1.0).abs() < 1e-12);
    }

    /// Requirement: the dependent parameter keeps A σ_ref^m at its start value.
    #[test]
    fn dependent_parameter_holds_the_reference_rate() {
        let d = Dependent {
            name: "A".into(),
            exponent: 0,
            reference_stress: 1.5,
            rate: 2.0,
        };
        for m in [1.0, 3.0, 7.5] {
            assert!((d.value(m) * 1.5f64.powf(m) - 2.0).abs() < 1e-12);
        }
    }
}

//! Line search on a Newton correction (`*CONTROLS, PARAMETERS=LINE SEARCH`; Abaqus Analysis
//! User's Guide, "Convergence criteria for nonlinear problems", line search algorithm;
//! Crisfield, "Non-linear Finite Element Analysis of Solids and Structures", Vol. 1, §9.3).
//!
//! Newton gives a correction c from u₀; the line search looks for the scale s of
//! u(s) = u₀ + s c at which the residual R is orthogonal to c:
//!
//! ```text
//! g(s) = c · R(u₀ + s c) = 0,     g(0) = c · R(u₀) = −cᵀ K c  (< 0 for a positive K)
//! ```
//!
//! It stops as soon as |g(s)| ≤ f_s |g(0)| (a full Newton step near the solution has
//! g(1) ≈ 0 and is taken without any extra residual evaluation, so converged cases keep their
//! iteration count), after N_ls extra evaluations, or when the next s would move by less
//! than η_ls s. A new s interpolates the zero of g linearly between the last point on g(0)'s
//! side and the last one past the zero (regula falsi, Illinois variant), or, while g keeps
//! g(0)'s sign, extrapolates through (0, g(0)) and the last point; it stays within
//! [s_min, s_max] (s_max = 1 by default, so a step whose g keeps its sign is taken in full).
//!
//! Backtracking (with the search on): a trial u(s) at which an element inverts has no
//! residual; the scale is halved instead (down to s_min, at most [`BACKTRACK_HALVINGS`]
//! times) before the iteration is given up: Newton's full step overshooting into an inverted
//! element is the common failure of a rolling tire's footprint, and a shorter step of the
//! same direction often converges where the whole increment would be cut back otherwise.
//! With the search off (the default) an inverted trial fails the attempt as before.

/// The data line of `*CONTROLS, PARAMETERS=LINE SEARCH`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LineSearchSettings {
    /// N_ls: largest number of line search iterations (extra residual evaluations) per
    /// Newton iteration; 0 switches the search off (Abaqus/Standard's default for full
    /// Newton).
    pub max_iterations: u32,
    /// s_max: largest scale of the correction.
    pub s_max: f64,
    /// s_min: smallest scale of the correction.
    pub s_min: f64,
    /// f_s: the search ends when |g(s)| ≤ f_s |g(0)|.
    pub residual_factor: f64,
    /// η_ls: the search ends when the scale would change by less than η_ls s.
    pub scale_change: f64,
}

impl Default for LineSearchSettings {
    /// Abaqus/Standard's defaults with the search off (N_ls = 0).
    fn default() -> Self {
        LineSearchSettings {
            max_iterations: 0,
            s_max: 1.0,
            s_min: 1.0e-4,
            residual_factor: 0.25,
            scale_change: 0.10,
        }
    }
}

/// Halvings of the scale allowed when a trial iterate inverts an element (1/32 of the
/// correction at most), with the line search on.
pub const BACKTRACK_HALVINGS: u32 = 5;

/// What to do after one evaluation of g(s).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LineSearchStep {
    /// Keep the iterate at this scale.
    Accept(f64),
    /// Evaluate the residual at this scale next.
    Try(f64),
}

/// The line search of one Newton correction.
#[derive(Clone, Debug)]
pub struct LineSearch {
    settings: LineSearchSettings,
    g0: f64,
    /// The scale being evaluated.
    pub scale: f64,
    /// Last point on the side of g(0) (starts at (0, g(0))) and last point past the zero.
    same_side: (f64, f64),
    past_zero: Option<(f64, f64)>,
    searches: u32,
    halvings: u32,
    /// Illinois bookkeeping: which bracket end the last two points left unchanged.
    kept_same_side: bool,
    kept_past_zero: bool,
}

impl LineSearch {
    /// A search for the correction c with g(0) = c · R(u₀) = `g0`, starting at s = 1.
    pub fn new(settings: LineSearchSettings, g0: f64) -> LineSearch {
        LineSearch {
            settings,
            g0,
            scale: 1.0,
            same_side: (0.0, g0),
            past_zero: None,
            searches: 0,
            halvings: 0,
            kept_same_side: false,
            kept_past_zero: false,
        }
    }

    /// The extra residual evaluations this search made (line search and backtracking).
    pub fn evaluations(&self) -> u32 {
        self.searches + self.halvings
    }

    /// g(scale) = `g` was evaluated: accept the scale or try another.
    pub fn evaluated(&mut self, g: f64) -> LineSearchStep {
        let s = self.scale;
        let settings = self.settings;
        if settings.max_iterations == 0
            || !g.is_finite()
            || self.g0 >= 0.0
            || g.abs() <= settings.residual_factor * self.g0.abs()
            || self.searches >= settings.max_iterations
        {
            return LineSearchStep::Accept(s);
        }
        let crossed = g * self.g0 <= 0.0;
        if !crossed && self.past_zero.is_none() {
            // g keeps g(0)'s sign: the zero lies beyond s. Extrapolate by the secant through
            // (0, g(0)) and (s, g) when |g| fell; otherwise the search cannot go further than
            // s_max.
            self.same_side = (s, g);
            let next = if g.abs() < self.g0.abs() {
                s * self.g0 / (self.g0 - g)
            } else {
                settings.s_max
            };
            let next = next.clamp(settings.s_min, settings.s_max);
            if (next - s).abs() < settings.scale_change * s {
                return LineSearchStep::Accept(s);
            }
            self.searches += 1;
            self.scale = next;
            return LineSearchStep::Try(next);
        }
        // Bracketed: regula falsi with the Illinois modification (the end kept twice in a
        // row has its g halved), which keeps the bracket shrinking from both sides on a
        // strongly curved g.
        if crossed {
            if self.kept_same_side {
                self.same_side.1 *= 0.5;
            }
            self.past_zero = Some((s, g));
            self.kept_same_side = true;
            self.kept_past_zero = false;
        } else {
            if self.kept_past_zero {
                if let Some(p) = self.past_zero.as_mut() {
                    p.1 *= 0.5;
                }
            }
            self.same_side = (s, g);
            self.kept_past_zero = true;
            self.kept_same_side = false;
        }
        let (sa, ga) = self.same_side;
        let (sb, gb) = self.past_zero.unwrap_or((s, g));
        let next = if gb != ga {
            sa - ga * (sb - sa) / (gb - ga)
        } else {
            0.5 * (sa + sb)
        };
        let next = next.clamp(settings.s_min, settings.s_max);
        if (next - s).abs() < settings.scale_change * s {
            return LineSearchStep::Accept(s);
        }
        self.searches += 1;
        self.scale = next;
        LineSearchStep::Try(next)
    }

    /// The iterate at the current scale inverted an element: the next, shorter scale, or
    /// None when no halving is left.
    pub fn inverted(&mut self) -> Option<f64> {
        let next = 0.5 * self.scale;
        if self.settings.max_iterations == 0
            || self.halvings >= BACKTRACK_HALVINGS
            || next < self.settings.s_min
        {
            return None;
        }
        self.halvings += 1;
        // Everything beyond an inverted point is out of reach: it bounds the search.
        self.past_zero = None;
        self.scale = next;
        Some(next)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn on() -> LineSearchSettings {
        LineSearchSettings {
            max_iterations: 5,
            ..LineSearchSettings::default()
        }
    }

    /// Requirement: a full step that lands near the zero of g (|g(1)| ≤ f_s |g(0)|, the
    /// converged Newton case) is taken at once, and with N_ls = 0 always.
    #[test]
    fn a_good_full_step_is_taken_without_search() {
        let mut ls = LineSearch::new(on(), -1.0);
        assert_eq!(ls.evaluated(-0.2), LineSearchStep::Accept(1.0));
        let mut off = LineSearch::new(LineSearchSettings::default(), -1.0);
        assert_eq!(off.evaluated(5.0), LineSearchStep::Accept(1.0));
    }

    /// Requirement: on g(s) = 10 (s − 0.2)(1 + s²), a residual whose zero along c lies at
    /// s* = 0.2, the search brackets the zero and reaches |g| ≤ f_s |g(0)| in a few
    /// evaluations.
    #[test]
    fn the_search_finds_the_zero_of_a_cubic() {
        let g = |s: f64| 10.0 * (s - 0.2) * (1.0 + s * s);
        let mut ls = LineSearch::new(on(), g(0.0));
        let mut s = 1.0;
        let mut n = 0;
        let accepted = loop {
            match ls.evaluated(g(s)) {
                LineSearchStep::Accept(a) => break a,
                LineSearchStep::Try(next) => s = next,
            }
            n += 1;
            assert!(n < 10);
        };
        eprintln!("accepted s = {accepted} after {n} extra evaluations");
        assert!(g(accepted).abs() <= 0.25 * g(0.0).abs());
        assert!((accepted - 0.2).abs() < 0.1);
    }

    /// Requirement: a full step along which g keeps g(0)'s sign (the energy still falls at
    /// s = 1) is taken in full with s_max = 1, however large |g(1)|.
    #[test]
    fn a_step_short_of_the_zero_is_taken_in_full() {
        let mut ls = LineSearch::new(on(), -1.0);
        assert_eq!(ls.evaluated(-3.0), LineSearchStep::Accept(1.0));
        let mut ls = LineSearch::new(on(), -1.0);
        assert_eq!(ls.evaluated(-0.5), LineSearchStep::Accept(1.0));
    }

    /// Requirement: with the search on, an inverted trial halves the scale, at most
    /// BACKTRACK_HALVINGS times; with it off, the first inversion gives up.
    #[test]
    fn inversions_halve_the_scale() {
        assert_eq!(
            LineSearch::new(LineSearchSettings::default(), -1.0).inverted(),
            None
        );
        let mut ls = LineSearch::new(on(), -1.0);
        let scales: Vec<f64> = std::iter::from_fn(|| ls.inverted()).collect();
        assert_eq!(scales, vec![0.5, 0.25, 0.125, 0.0625, 0.03125]);
        assert_eq!(ls.evaluations(), BACKTRACK_HALVINGS);
    }
}

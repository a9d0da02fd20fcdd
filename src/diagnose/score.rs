//! Score: each hypothesis (the model as given, each candidate, each pair) by its error on
//! data it was not fitted to and by the Bayesian information criterion on the fit data,
//! and the verdict.
//!
//! **BIC** (Schwarz 1978, for Gaussian errors of unknown variance): with N fit samples,
//! residuals normalised by their column's range, RSS = Σ r² and k fitted parameters,
//!
//! ```text
//! BIC = N ln(RSS / N) + k ln N
//! ```
//!
//! A BIC lower by 10 or more is "very strong" evidence (Kass and Raftery 1995, §3.2).
//!
//! **Verdict.** H is a held-out NRMSE, σ the noise level of the residual (on the same
//! scale, [`super::locate::noise`]) and E(H) = √max(H² − σ², 0) the part of H that is not
//! noise. A hypothesis *explains* the mismatch when, against the model as given (H₀, BIC₀),
//!
//! - H ≤ 0.9 H₀ (the held-out error drops by at least 10 %),
//! - E(H) ≤ 0.7 E(H₀) (at least 30 % of the systematic held-out error goes), and
//! - BIC ≤ BIC₀ − 10.
//!
//! The verdict is the explaining hypothesis with the lowest H, provided it is clearly ahead
//! of the runner-up (the next evaluated hypothesis by H): H ≤ 0.95 H_runner-up or
//! BIC ≤ BIC_runner-up − 10. Without one, the verdict is `none` when the residual of the
//! model as given is white or H₀ ≤ 1.25 σ, else `unexplained`.
//!
//! **Combinations.** A pair (a single candidate with a second physics added) explains
//! only when it explains the mismatch of the model as given *and* of each of its two
//! singles by the same three tests (the single taking the place of H₀, BIC₀): the second
//! physics must earn its place with the same clear evidence as the first. Without this a
//! pair whose second member changes nothing could win over a runner-up that is not its
//! own member. For the same reason the runner-up of a single is never a pair that holds
//! it.
//!
//! **Pairs after a single winner.** A single winner's own residual is judged by the rule
//! that calls the residual of the model as given noise ([`systematic_left`]): when it is
//! not white, its held-out NRMSE is above 1.25 σ and the locator still finds a region where
//! it concentrates, the winner is paired with every other evaluated candidate that lowered
//! the held-out error, and such a pair wins only by the combination rule above (clear
//! evidence over the winner as over the model as given).
//!
//! **Confidence** (a plain 0–1 summary, not a probability): for a physics, the smaller of
//! the held-out drop relative to a 50 % drop, (1 − H/H₀)/0.5, and the margin over the
//! runner-up relative to 20 %, (1 − H/H_r)/0.2, each clipped to [0, 1] (1 when there is no
//! runner-up); for `none`, 2 − H₀/σ clipped (halved if the residual is not white); for
//! `unexplained`, 1 − σ/H₀.

use serde::Serialize;

/// The numbers of one evaluated hypothesis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Score {
    pub fit_nrmse: f64,
    pub heldout_nrmse: f64,
    pub bic: f64,
    /// Fitted parameters.
    pub k: usize,
    /// Fit samples.
    pub n: usize,
    /// NRMSE of each calibration case, in the order of the split (fit and held-out).
    pub cases: Vec<f64>,
}

/// BIC = N ln(RSS/N) + k ln N.
pub fn bic(rss: f64, n: usize, k: usize) -> f64 {
    let nf = n.max(1) as f64;
    nf * (rss.max(f64::MIN_POSITIVE) / nf).ln() + k as f64 * nf.ln()
}

/// The decision.
#[derive(Clone, Debug, PartialEq)]
pub enum Decision {
    /// Index of the winning hypothesis in the list given to [`decide`].
    Physics {
        winner: usize,
        runner_up: Option<usize>,
        confidence: f64,
    },
    None {
        confidence: f64,
    },
    Unexplained {
        confidence: f64,
        /// Hypotheses that explain but not clearly ahead of each other (ambiguous), if any.
        tied: Vec<usize>,
    },
}

/// E(H) = √max(H² − σ², 0): the part of a held-out NRMSE H that is not noise of level σ.
pub fn excess(h: f64, sigma: f64) -> f64 {
    (h * h - sigma * sigma).max(0.0).sqrt()
}

/// Whether `s` explains the mismatch of `base` (see the module doc).
pub fn explains(base: &Score, s: &Score, sigma: f64) -> bool {
    s.heldout_nrmse <= 0.9 * base.heldout_nrmse
        && excess(s.heldout_nrmse, sigma) <= 0.7 * excess(base.heldout_nrmse, sigma)
        && s.bic <= base.bic - 10.0
}

/// Whether hypothesis `i` explains the mismatch: against the model as given and, for a
/// combination, against each of its `parts` (a pair is a single candidate with one more
/// physics added, so the added one needs the same clear evidence over the single as a
/// candidate over the model as given).
fn explaining(
    base: &Score,
    hypotheses: &[Option<Score>],
    parts: &[Vec<usize>],
    i: usize,
    sigma: f64,
) -> bool {
    let Some(s) = hypotheses[i].as_ref() else {
        return false;
    };
    explains(base, s, sigma)
        && parts.get(i).is_none_or(|p| {
            p.iter().all(|&c| {
                hypotheses
                    .get(c)
                    .and_then(Option::as_ref)
                    .is_none_or(|single| explains(single, s, sigma))
            })
        })
}

/// Whether the residual a single winner leaves is still systematic, so that pairs with the
/// winner are tried: the complement of the `none` rule of [`decide`] (a white residual, or
/// a held-out error within 1.25 σ, is noise) applied to the winner's residual, and at least
/// one region of the locator where that residual concentrates (`located`, the count of
/// [`super::locate::concentrated`]). The same rule for every case: no threshold of its own.
pub fn systematic_left(heldout_nrmse: f64, sigma: f64, white: bool, located: usize) -> bool {
    !white && heldout_nrmse > 1.25 * sigma && located > 0
}

/// The verdict among `hypotheses` (only evaluated ones: `Some`) against `base`; `parts[i]`
/// lists the single hypotheses a combination `i` is made of (empty for a single).
pub fn decide(
    base: &Score,
    hypotheses: &[Option<Score>],
    parts: &[Vec<usize>],
    sigma: f64,
    base_white: bool,
) -> Decision {
    let mut order: Vec<usize> = (0..hypotheses.len())
        .filter(|&i| hypotheses[i].is_some())
        .collect();
    let h = |i: usize| {
        hypotheses[i]
            .as_ref()
            .map_or(f64::INFINITY, |s| s.heldout_nrmse)
    };
    order.sort_by(|&a, &b| h(a).partial_cmp(&h(b)).unwrap_or(std::cmp::Ordering::Equal));
    let explaining: Vec<usize> = order
        .iter()
        .copied()
        .filter(|&i| explaining(base, hypotheses, parts, i, sigma))
        .collect();
    if let Some(&best) = explaining.first() {
        let b = hypotheses[best].as_ref().expect("evaluated");
        // The runner-up is the next competing explanation: not a combination that holds
        // the best one (that is the best with something added, which did not earn its
        // place, or it would be explaining and ahead).
        let runner = order
            .iter()
            .copied()
            .find(|&i| i != best && !parts.get(i).is_some_and(|p| p.contains(&best)));
        let ahead = match runner.and_then(|r| hypotheses[r].as_ref()) {
            None => true,
            Some(r) => b.heldout_nrmse <= 0.95 * r.heldout_nrmse || b.bic <= r.bic - 10.0,
        };
        if ahead {
            let drop = ((1.0 - b.heldout_nrmse / base.heldout_nrmse) / 0.5).clamp(0.0, 1.0);
            let margin = match runner.and_then(|r| hypotheses[r].as_ref()) {
                None => 1.0,
                Some(r) => ((1.0 - b.heldout_nrmse / r.heldout_nrmse) / 0.2).clamp(0.0, 1.0),
            };
            return Decision::Physics {
                winner: best,
                runner_up: runner,
                confidence: drop.min(margin),
            };
        }
        if !base_white {
            return Decision::Unexplained {
                confidence: (1.0 - sigma / base.heldout_nrmse).clamp(0.0, 1.0),
                tied: explaining.iter().copied().take(2).collect(),
            };
        }
    }
    let h0 = base.heldout_nrmse;
    if base_white || h0 <= 1.25 * sigma {
        let c = (2.0 - h0 / sigma.max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
        Decision::None {
            confidence: if base_white { c } else { 0.5 * c },
        }
    } else {
        Decision::Unexplained {
            confidence: (1.0 - sigma / h0).clamp(0.0, 1.0),
            tied: Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn score(fit: f64, heldout: f64, bic: f64, k: usize) -> Option<Score> {
        Some(Score {
            fit_nrmse: fit,
            heldout_nrmse: heldout,
            bic,
            k,
            n: 600,
            cases: Vec::new(),
        })
    }

    /// Requirement: BIC = N ln(RSS/N) + k ln N (hand value).
    #[test]
    fn bic_hand_value() {
        let b = bic(0.06, 600, 3);
        let expected = 600.0 * (1e-4f64).ln() + 3.0 * 600f64.ln();
        assert!((b - expected).abs() < 1e-9, "{b} {expected}");
    }

    /// Requirement: a candidate that halves the held-out error with a much better BIC wins
    /// over the model as given and a runner-up that does little.
    #[test]
    fn clear_winner() {
        let base = score(0.05, 0.06, -3000.0, 2).unwrap();
        let d = decide(
            &base,
            &[
                score(0.049, 0.058, -3005.0, 4),
                score(0.011, 0.012, -5000.0, 4),
                None,
            ],
            &[],
            0.01,
            false,
        );
        match d {
            Decision::Physics {
                winner,
                runner_up,
                confidence,
            } => {
                assert_eq!(winner, 1);
                assert_eq!(runner_up, Some(0));
                assert!(confidence > 0.99, "{confidence}");
            }
            other => panic!("{other:?}"),
        }
    }

    /// Requirement: at the noise level with a white residual nothing is claimed, even if a
    /// candidate shaves a little off; two candidates that explain equally well give
    /// `unexplained` with both named.
    #[test]
    fn none_and_ties() {
        let base = score(0.0101, 0.0102, -5500.0, 2).unwrap();
        let d = decide(&base, &[score(0.0100, 0.0101, -5501.0, 4)], &[], 0.01, true);
        assert!(
            matches!(d, Decision::None { confidence } if confidence > 0.95),
            "{d:?}"
        );
        let base = score(0.05, 0.06, -3000.0, 2).unwrap();
        let d = decide(
            &base,
            &[
                score(0.02, 0.020, -4000.0, 4),
                score(0.02, 0.0201, -4001.0, 4),
            ],
            &[],
            0.01,
            false,
        );
        assert!(
            matches!(d, Decision::Unexplained { ref tied, .. } if tied.len() == 2),
            "{d:?}"
        );
        // Systematic, nobody helps.
        let d = decide(&base, &[score(0.05, 0.059, -3001.0, 4)], &[], 0.01, false);
        assert!(
            matches!(d, Decision::Unexplained { ref tied, .. } if tied.is_empty()),
            "{d:?}"
        );
    }

    /// Requirement: pairs after a winner are tried only when its residual is systematic by
    /// the three tests: not white, above 1.25 σ, and located somewhere.
    #[test]
    fn a_winner_leaves_a_systematic_residual_only_by_all_three_tests() {
        assert!(systematic_left(0.0416, 0.0127, false, 5));
        assert!(!systematic_left(0.0416, 0.0127, true, 5), "white");
        assert!(!systematic_left(0.0150, 0.0127, false, 5), "within 1.25 σ");
        assert!(
            !systematic_left(0.0416, 0.0127, false, 0),
            "nowhere concentrated"
        );
    }

    /// Requirement: a pair must explain the mismatch of each of its singles too. A pair
    /// that only shaves 2 % off its better single (its second physics changes nothing on
    /// the held-out data) does not win, even though it is far ahead of a runner-up that is
    /// not its member; the single then wins on its own. A pair that halves its singles'
    /// error wins.
    #[test]
    fn a_pair_needs_clear_evidence_over_its_singles() {
        let base = score(0.05, 0.06, -3000.0, 1).unwrap();
        let singles = [
            score(0.012, 0.020, -4000.0, 3), // 0: explains
            score(0.049, 0.059, -3001.0, 3), // 1: does nothing
        ];
        let parts = vec![Vec::new(), Vec::new(), vec![0, 1]];
        let weak_pair = [
            singles[0].clone(),
            singles[1].clone(),
            score(0.0118, 0.0196, -4012.0, 5),
        ];
        match decide(&base, &weak_pair, &parts, 0.01, false) {
            Decision::Physics { winner, .. } => assert_eq!(winner, 0),
            other => panic!("{other:?}"),
        }
        let strong_pair = [
            singles[0].clone(),
            singles[1].clone(),
            score(0.008, 0.011, -4600.0, 5),
        ];
        match decide(&base, &strong_pair, &parts, 0.01, false) {
            Decision::Physics { winner, .. } => assert_eq!(winner, 2),
            other => panic!("{other:?}"),
        }
    }
}

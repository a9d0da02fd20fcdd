//! Locate: where the residual of a fit concentrates.
//!
//! The residual of one recorded column is r_i = (s(t_i) − y_i) / R (R = max y − min y, so that
//! r is on the NRMSE scale). Its energy Σ r_i² is split by
//!
//! - **time window** (eight equal spans of the recording),
//! - **cycle** (between successive maxima of the drive, the displacement column if the
//!   recording has one, else the signal itself; before the first maximum is the first loading),
//! - **branch** (loading: |x − x₀| grows; unloading: it shrinks; x₀ the first sample),
//! - **amplitude level** (|x − x₀| / max |x − x₀| in quarters),
//! - **frequency band** (periodogram of the residual on a uniform grid: up to 1.5 f₀, the
//!   harmonics up to 10 f₀, and above; f₀ the drive's fundamental),
//! - **events** (samples near reversals of the drive, and holds where it does not move).
//!
//! For each region the *share* (its part of Σ r²) is set beside its *expected* share (its
//! part of the samples, or of the spectrum's bins): a white residual has share ≈ expected
//! everywhere, a systematic one concentrates. The noise level is estimated from second
//! differences, σ̂² = Σ (r_{i+1} − 2 r_i + r_{i−1})² / (6 (N − 2)), which white noise of
//! variance σ² satisfies in expectation (the weights 1, −2, 1 have squares summing to 6)
//! while a residual that is smooth on the sampling scale contributes only O(h⁴);
//! whiteness is judged by the lag-one autocorrelation ρ₁ (≈ 0 ± 1/√N for
//! white noise, → 1 for a smooth systematic residual): white when |ρ₁| ≤ max(3/√N, 0.1)
//! (Box and Jenkins, *Time Series Analysis*, §2.1.6: the large-lag standard error 1/√N).

use serde::Serialize;

/// One recorded column and the residual of a fit to it.
#[derive(Clone, Debug)]
pub struct Signal {
    /// `recording: column`.
    pub name: String,
    pub time: Vec<f64>,
    pub recorded: Vec<f64>,
    /// (simulated − recorded) / range of the recorded column; NaN where not simulated.
    pub residual: Vec<f64>,
    /// The drive (a displacement column), if the recording has one.
    pub drive: Option<Vec<f64>>,
    /// The simulation's own output times (its increments), from which the residual is
    /// interpolated linearly at the recorded times; empty when not known. A recorded
    /// sample whose next simulated time lies beyond the end of a hold is interpolated
    /// towards the next ramp, not read in the hold (`signature::approach_split`).
    pub simulated_time: Vec<f64>,
}

/// The kinds of split.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RegionKind {
    Window,
    Cycle,
    Branch,
    Amplitude,
    Band,
    Event,
}

/// One region of a split.
#[derive(Clone, Debug, Serialize)]
pub struct Region {
    pub signal: String,
    pub kind: RegionKind,
    /// Plain words: `time window 3/8`, `cycle 1 (first loading)`, `unloading branches`.
    #[serde(rename = "where")]
    pub place: String,
    pub t_start: f64,
    pub t_end: f64,
    /// Share of the residual energy Σ r².
    pub share: f64,
    /// The share a white residual would have here.
    pub expected: f64,
    /// Samples of the region (not for bands).
    #[serde(skip)]
    pub mask: Vec<bool>,
    /// A band's frequency limits (Hz, lower exclusive, upper inclusive): a band has no
    /// samples of its own, its RMS is [`band_rms`].
    #[serde(skip)]
    pub band: Option<(f64, f64)>,
}

impl Region {
    /// How much more of the residual is here than white noise would put here.
    pub fn concentration(&self) -> f64 {
        if self.expected > 0.0 {
            self.share / self.expected
        } else {
            0.0
        }
    }
}

/// The noise estimate of a residual.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Noise {
    /// σ̂ from second differences (NRMSE scale).
    pub sigma: f64,
    /// RMS of the residual.
    pub rms: f64,
    /// Lag-one autocorrelation ρ₁.
    pub lag1: f64,
    /// The whiteness threshold max(3/√N, 0.1).
    pub threshold: f64,
    pub white: bool,
    pub samples: usize,
}

/// The noise of a residual (finite samples only).
pub fn noise(residual: &[f64]) -> Noise {
    let r: Vec<f64> = residual.iter().copied().filter(|v| v.is_finite()).collect();
    let n = r.len();
    if n < 3 {
        return Noise {
            sigma: 0.0,
            rms: 0.0,
            lag1: 0.0,
            threshold: 1.0,
            white: true,
            samples: n,
        };
    }
    let d2: f64 = r
        .windows(3)
        .map(|w| (w[2] - 2.0 * w[1] + w[0]).powi(2))
        .sum();
    let sigma = (d2 / (6.0 * (n - 2) as f64)).sqrt();
    let rms = (r.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
    let mean = r.iter().sum::<f64>() / n as f64;
    let var: f64 = r.iter().map(|v| (v - mean).powi(2)).sum();
    let cov: f64 = r.windows(2).map(|w| (w[0] - mean) * (w[1] - mean)).sum();
    let lag1 = if var > 0.0 { cov / var } else { 0.0 };
    let threshold = (3.0 / (n as f64).sqrt()).max(0.1);
    Noise {
        sigma,
        rms,
        lag1,
        threshold,
        white: lag1.abs() <= threshold,
        samples: n,
    }
}

/// The noise of several residuals together (samples pooled, differences within each).
pub fn pooled_noise(residuals: &[&[f64]]) -> Noise {
    let mut d2 = 0.0;
    let mut nd = 0usize;
    let mut sum2 = 0.0;
    let mut n = 0usize;
    let mut var = 0.0;
    let mut cov = 0.0;
    for r in residuals {
        let r: Vec<f64> = r.iter().copied().filter(|v| v.is_finite()).collect();
        if r.len() < 3 {
            continue;
        }
        d2 += r
            .windows(3)
            .map(|w| (w[2] - 2.0 * w[1] + w[0]).powi(2))
            .sum::<f64>();
        nd += r.len() - 2;
        sum2 += r.iter().map(|v| v * v).sum::<f64>();
        n += r.len();
        let mean = r.iter().sum::<f64>() / r.len() as f64;
        var += r.iter().map(|v| (v - mean).powi(2)).sum::<f64>();
        cov += r
            .windows(2)
            .map(|w| (w[0] - mean) * (w[1] - mean))
            .sum::<f64>();
    }
    if n < 3 {
        return noise(&[]);
    }
    let lag1 = if var > 0.0 { cov / var } else { 0.0 };
    let threshold = (3.0 / (n as f64).sqrt()).max(0.1);
    Noise {
        sigma: (d2 / (6.0 * nd as f64)).sqrt(),
        rms: (sum2 / n as f64).sqrt(),
        lag1,
        threshold,
        white: lag1.abs() <= threshold,
        samples: n,
    }
}

/// Every region of every split of one signal.
pub fn split(signal: &Signal) -> Vec<Region> {
    let n = signal.time.len();
    let energy: Vec<f64> = signal
        .residual
        .iter()
        .map(|r| if r.is_finite() { r * r } else { 0.0 })
        .collect();
    let valid: Vec<bool> = signal.residual.iter().map(|r| r.is_finite()).collect();
    let total: f64 = energy.iter().sum();
    let count = valid.iter().filter(|v| **v).count().max(1) as f64;
    let mut regions = Vec::new();
    if n < 2 || total <= 0.0 {
        return regions;
    }
    let region = |kind, place: String, mask: Vec<bool>| -> Option<Region> {
        let idx: Vec<usize> = (0..n).filter(|&i| mask[i]).collect();
        let (first, last) = (*idx.first()?, *idx.last()?);
        let share = idx.iter().map(|&i| energy[i]).sum::<f64>() / total;
        let expected = idx.iter().filter(|&&i| valid[i]).count() as f64 / count;
        Some(Region {
            signal: signal.name.clone(),
            kind,
            place,
            t_start: signal.time[first],
            t_end: signal.time[last],
            share,
            expected,
            mask,
            band: None,
        })
    };
    // Time windows.
    let (t0, t1) = (signal.time[0], signal.time[n - 1]);
    const WINDOWS: usize = 8;
    for w in 0..WINDOWS {
        let a = t0 + (t1 - t0) * w as f64 / WINDOWS as f64;
        let b = t0 + (t1 - t0) * (w + 1) as f64 / WINDOWS as f64;
        let mask: Vec<bool> = signal
            .time
            .iter()
            .map(|&t| t >= a && (t < b || (w + 1 == WINDOWS && t <= b)))
            .collect();
        regions.extend(region(
            RegionKind::Window,
            format!("time window {}/{WINDOWS}", w + 1),
            mask,
        ));
    }
    let drive = signal.drive.as_deref().unwrap_or(&signal.recorded);
    let x0 = drive[0];
    let reach: Vec<f64> = drive.iter().map(|x| (x - x0).abs()).collect();
    let peak = reach.iter().fold(0.0f64, |m, v| m.max(*v));
    // Cycles: between successive maxima of the drive.
    let range = drive.iter().fold(f64::NEG_INFINITY, |m, v| m.max(*v))
        - drive.iter().fold(f64::INFINITY, |m, v| m.min(*v));
    let maxima: Vec<usize> = crate::post::signal::reversals(&signal.time, drive, 0.1 * range)
        .into_iter()
        .filter(|r| matches!(r.kind, crate::post::signal::Turn::Max))
        .map(|r| r.index)
        .collect();
    if maxima.len() >= 2 {
        let mut bounds = vec![0];
        bounds.extend(maxima.iter().copied());
        bounds.push(n);
        for (k, w) in bounds.windows(2).enumerate() {
            let (a, b) = (w[0], w[1]);
            if b <= a {
                continue;
            }
            let mask: Vec<bool> = (0..n).map(|i| i >= a && i < b).collect();
            let place = if k == 0 {
                "cycle 1 (first loading, to the first peak)".to_string()
            } else {
                format!("cycle {} (after peak {k})", k + 1)
            };
            regions.extend(region(RegionKind::Cycle, place, mask));
        }
    }
    // Branches and amplitude levels need a moving drive.
    if peak > 0.0 {
        let loading: Vec<bool> = (0..n)
            .map(|i| {
                let (a, b) = if i + 1 < n { (i, i + 1) } else { (i - 1, i) };
                reach[b] > reach[a]
            })
            .collect();
        let unloading: Vec<bool> = (0..n)
            .map(|i| {
                let (a, b) = if i + 1 < n { (i, i + 1) } else { (i - 1, i) };
                reach[b] < reach[a]
            })
            .collect();
        regions.extend(region(
            RegionKind::Branch,
            "loading branches (|x − x₀| growing)".into(),
            loading,
        ));
        regions.extend(region(
            RegionKind::Branch,
            "unloading branches (|x − x₀| shrinking)".into(),
            unloading,
        ));
        for q in 0..4 {
            let (a, b) = (q as f64 / 4.0, (q + 1) as f64 / 4.0);
            let mask: Vec<bool> = reach
                .iter()
                .map(|r| {
                    let l = r / peak;
                    l >= a && (l < b || (q == 3 && l <= b))
                })
                .collect();
            regions.extend(region(
                RegionKind::Amplitude,
                format!("amplitude {:.0}–{:.0} % of the peak", 100.0 * a, 100.0 * b),
                mask,
            ));
        }
        // Events: reversals (±2 % of the cycle) and holds.
        let period = if maxima.len() >= 2 {
            (signal.time[*maxima.last().unwrap_or(&0)] - signal.time[maxima[0]])
                / (maxima.len() - 1) as f64
        } else {
            t1 - t0
        };
        let turns = crate::post::signal::reversals(&signal.time, drive, 0.1 * range);
        if !turns.is_empty() {
            let w = 0.02 * period;
            let mask: Vec<bool> = signal
                .time
                .iter()
                .map(|&t| turns.iter().any(|r| (t - r.time).abs() <= w))
                .collect();
            regions.extend(region(
                RegionKind::Event,
                "near reversals of the drive".into(),
                mask,
            ));
        }
        let still = holds(&signal.time, drive, range);
        if still.iter().any(|h| *h) {
            regions.extend(region(
                RegionKind::Event,
                "holds (the drive does not move)".into(),
                still,
            ));
        }
    }
    regions.extend(bands(signal, fundamental(&signal.time, &maxima)));
    regions
}

/// The drive's fundamental frequency: from the maxima, else one over the duration.
fn fundamental(time: &[f64], maxima: &[usize]) -> f64 {
    let n = time.len();
    if maxima.len() >= 2 {
        let p = (time[maxima[maxima.len() - 1]] - time[maxima[0]]) / (maxima.len() - 1) as f64;
        if p > 0.0 {
            return 1.0 / p;
        }
    }
    1.0 / (time[n - 1] - time[0]).max(f64::MIN_POSITIVE)
}

/// Samples where the drive stays within 0.1 % of its range for at least five samples.
fn holds(time: &[f64], drive: &[f64], range: f64) -> Vec<bool> {
    let mut mask = vec![false; drive.len()];
    for (a, b) in hold_runs(time, drive, range) {
        mask[a..b].iter_mut().for_each(|m| *m = true);
    }
    mask
}

/// The holds of a drive as sample ranges `a..b`: runs of at least five samples, longer
/// than zero time, within 0.1 % of `range` of the run's first value.
pub fn hold_runs(time: &[f64], drive: &[f64], range: f64) -> Vec<(usize, usize)> {
    let n = drive.len();
    let mut runs = Vec::new();
    let tol = 1e-3 * range.max(f64::MIN_POSITIVE);
    let mut start = 0;
    for i in 1..=n {
        let ends = i == n || (drive[i] - drive[start]).abs() > tol;
        if ends {
            if i - start >= 5 && time[i - 1] > time[start] {
                runs.push((start, i));
            }
            start = i;
        }
    }
    runs
}

/// The periodogram of a signal's finite residual values, resampled on a uniform grid of
/// `n` points (at most 4096) over [t0, t1].
pub struct ResidualSpectrum {
    /// [`periodogram`] of the resampled residual (bin k = j + 1 at index j).
    pub power: Vec<f64>,
    pub t0: f64,
    pub t1: f64,
    pub n: usize,
}

/// [`ResidualSpectrum`] of `signal`, if it has at least `min_points` finite residuals over
/// a time span longer than zero.
pub fn residual_spectrum(signal: &Signal, min_points: usize) -> Option<ResidualSpectrum> {
    let (times, values): (Vec<f64>, Vec<f64>) = signal
        .time
        .iter()
        .zip(&signal.residual)
        .filter(|(_, r)| r.is_finite())
        .map(|(t, r)| (*t, *r))
        .unzip();
    let n = times.len().min(4096);
    if n < min_points {
        return None;
    }
    let (t0, t1) = (times[0], times[times.len() - 1]);
    if t1 <= t0 {
        return None;
    }
    let grid = crate::post::signal::uniform_grid(t0, t1, n);
    let x = crate::post::signal::resample(&times, &values, &grid);
    Some(ResidualSpectrum {
        power: periodogram(&x),
        t0,
        t1,
        n,
    })
}

/// Periodogram bands of the residual: fundamental (≤ 1.5 f₀), harmonics (≤ 10 f₀), higher.
fn bands(signal: &Signal, f0: f64) -> Vec<Region> {
    let Some(ResidualSpectrum { power, t0, t1, .. }) = residual_spectrum(signal, 8) else {
        return Vec::new();
    };
    let df = 1.0 / (t1 - t0);
    let total: f64 = power.iter().sum();
    if total <= 0.0 {
        return Vec::new();
    }
    let limits = [
        (
            0.0,
            1.5 * f0,
            "frequency band ≤ 1.5 f₀ (the drive's fundamental)",
        ),
        (1.5 * f0, 10.0 * f0, "frequency band 1.5–10 f₀ (harmonics)"),
        (10.0 * f0, f64::INFINITY, "frequency band > 10 f₀"),
    ];
    limits
        .iter()
        .filter_map(|(a, b, place)| {
            let bins: Vec<usize> = (0..power.len())
                .filter(|&k| {
                    let f = (k + 1) as f64 * df;
                    f > *a && f <= *b
                })
                .collect();
            if bins.is_empty() {
                return None;
            }
            Some(Region {
                signal: signal.name.clone(),
                kind: RegionKind::Band,
                place: format!("{place}, f₀ = {}", crate::post::signal::format_number(f0)),
                t_start: t0,
                t_end: t1,
                share: bins.iter().map(|&k| power[k]).sum::<f64>() / total,
                expected: bins.len() as f64 / power.len() as f64,
                mask: Vec::new(),
                band: Some((*a, *b)),
            })
        })
        .collect()
}

/// The RMS of the part of `signal`'s residual whose frequency lies in (lo, hi] (Hz), on
/// the grid of [`residual_spectrum`]. Parseval's theorem for the DFT,
/// Σ_j x_j² = (1/n) Σ_{k=0}^{n−1} |X_k|², with each one-sided bin k < n/2 standing for
/// the pair k, n − k (the Nyquist bin k = n/2 for itself): the band's mean square is
/// (1/n²) Σ_{k in band} w_k |X_k|², w_k = 2 (1 at Nyquist). The mean is removed
/// (bin 0 is in no band).
pub fn band_rms(signal: &Signal, lo: f64, hi: f64) -> f64 {
    let Some(ResidualSpectrum { power, t0, t1, n }) = residual_spectrum(signal, 8) else {
        return 0.0;
    };
    let df = 1.0 / (t1 - t0);
    let sum: f64 = power
        .iter()
        .enumerate()
        .filter(|(j, _)| {
            let f = (j + 1) as f64 * df;
            f > lo && f <= hi
        })
        .map(|(j, p)| if 2 * (j + 1) == n { *p } else { 2.0 * p })
        .sum();
    if sum <= 0.0 {
        return 0.0;
    }
    sum.sqrt() / n as f64
}

/// |X_k|² for k = 1 … ⌊n/2⌋ of the mean-removed signal (plain DFT: n ≤ 4096).
pub fn periodogram(x: &[f64]) -> Vec<f64> {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    (1..=n / 2)
        .map(|k| {
            let w = std::f64::consts::TAU * k as f64 / n as f64;
            let (mut re, mut im) = (0.0, 0.0);
            // Recurrence for cos/sin of j·w keeps this O(n) per bin without trig calls.
            let (c1, s1) = (w.cos(), w.sin());
            let (mut c, mut s) = (1.0, 0.0);
            for v in x {
                re += (v - mean) * c;
                im -= (v - mean) * s;
                let c2 = c * c1 - s * s1;
                s = s * c1 + c * s1;
                c = c2;
            }
            re * re + im * im
        })
        .collect()
}

/// The regions where the residual concentrates: share ≥ 15 % and at least 1.5 times the
/// white share, most concentrated first (at most `limit`).
pub fn concentrated(regions: &[Region], limit: usize) -> Vec<Region> {
    let mut v: Vec<Region> = regions
        .iter()
        .filter(|r| r.share >= 0.15 && r.concentration() >= 1.5)
        .cloned()
        .collect();
    v.sort_by(|a, b| {
        (b.share - b.expected)
            .partial_cmp(&(a.share - a.expected))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    v.truncate(limit);
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seeded Gaussian noise (xorshift64* with Box-Muller).
    pub(crate) struct Gauss(pub u64);

    impl Gauss {
        fn uniform(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            ((self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        }
        pub fn next(&mut self) -> f64 {
            let (a, b) = (self.uniform(), self.uniform());
            (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
        }
    }

    fn sine_signal(residual: Vec<f64>) -> Signal {
        let n = residual.len();
        let time: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
        let drive: Vec<f64> = time
            .iter()
            .map(|t| (std::f64::consts::TAU * t).sin())
            .collect();
        Signal {
            name: "r.csv: RF3@TOP".into(),
            recorded: drive.clone(),
            drive: Some(drive),
            time,
            residual,
            simulated_time: Vec::new(),
        }
    }

    /// Requirement: white noise of σ = 0.01 is found white, at σ within 5 %, and no region
    /// holds a concentration of it.
    #[test]
    fn white_noise_is_white_at_its_level() {
        let mut g = Gauss(11);
        let r: Vec<f64> = (0..1000).map(|_| 0.01 * g.next()).collect();
        let est = noise(&r);
        assert!(est.white, "{est:?}");
        assert!((est.sigma / 0.01 - 1.0).abs() < 0.05, "{est:?}");
        assert!((est.rms / 0.01 - 1.0).abs() < 0.05, "{est:?}");
        let regions = split(&sine_signal(r));
        assert!(regions.len() > 15, "{}", regions.len());
        assert!(
            concentrated(&regions, 8).is_empty(),
            "{:?}",
            concentrated(&regions, 8)
        );
    }

    /// Requirement: a smooth residual confined to one time window (5th of 8) is not white,
    /// its σ̂ stays at the small noise added, and that window carries its share (> 95 %).
    #[test]
    fn residual_in_one_window_is_found_there() {
        let mut g = Gauss(5);
        let n = 800;
        let r: Vec<f64> = (0..n)
            .map(|i| {
                let bump = if (400..500).contains(&i) {
                    0.05 * (std::f64::consts::PI * (i - 400) as f64 / 100.0).sin()
                } else {
                    0.0
                };
                bump + 0.001 * g.next()
            })
            .collect();
        let est = noise(&r);
        assert!(!est.white, "{est:?}");
        assert!(est.sigma < 0.0015, "{est:?}");
        let regions = split(&sine_signal(r));
        let top = concentrated(&regions, 8);
        let window = top
            .iter()
            .find(|r| r.kind == RegionKind::Window)
            .expect("a window");
        assert_eq!(window.place, "time window 5/8");
        assert!(window.share > 0.95, "{}", window.share);
        assert!((window.expected - 0.125).abs() < 0.01);
    }

    /// Requirement: a residual on the unloading branches only is located there (share > 90 %
    /// against an expected half), and a residual growing with amplitude puts most of its
    /// energy into the top quarter.
    #[test]
    fn branch_and_amplitude_signatures() {
        let base = sine_signal(vec![0.0; 1000]);
        let drive = base.drive.clone().unwrap();
        let unloading: Vec<f64> = (0..1000)
            .map(|i| {
                let next = drive[(i + 1).min(999)].abs() - drive[i].abs();
                if next < 0.0 {
                    0.02
                } else {
                    0.0
                }
            })
            .collect();
        let regions = split(&sine_signal(unloading));
        let un = regions
            .iter()
            .find(|r| r.place.starts_with("unloading"))
            .unwrap();
        assert!(un.share > 0.9 && (un.expected - 0.5).abs() < 0.05, "{un:?}");
        let growing: Vec<f64> = drive.iter().map(|x| 0.05 * x.abs().powi(3)).collect();
        let regions = split(&sine_signal(growing));
        let top = regions
            .iter()
            .find(|r| r.place.starts_with("amplitude 75"))
            .unwrap();
        assert!(top.share > 0.6, "{top:?}");
    }

    /// Requirement: a band's RMS is the RMS of the residual's part in that band
    /// (Parseval): a residual of a 1 Hz sine of amplitude 0.03 (RMS 0.0212) and a 20 Hz
    /// sine of amplitude 0.01 (RMS 0.00707) gives each band its own sine's RMS within
    /// 2 %, the bands' mean squares add up to the residual's, and a band with no power
    /// has RMS 0 (not −0).
    #[test]
    fn band_rms_is_the_rms_of_the_band_part() {
        let n = 1000;
        let r: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 * 0.01;
                0.03 * (std::f64::consts::TAU * t).sin()
                    + 0.01 * (std::f64::consts::TAU * 20.0 * t).sin()
            })
            .collect();
        let signal = sine_signal(r.clone());
        let low = band_rms(&signal, 0.0, 1.5);
        let high = band_rms(&signal, 10.0, f64::INFINITY);
        let middle = band_rms(&signal, 1.5, 10.0);
        let want_low = 0.03 / 2f64.sqrt();
        let want_high = 0.01 / 2f64.sqrt();
        assert!((low / want_low - 1.0).abs() < 0.02, "{low} vs {want_low}");
        assert!(
            (high / want_high - 1.0).abs() < 0.02,
            "{high} vs {want_high}"
        );
        let mean = r.iter().sum::<f64>() / n as f64;
        let ms = r.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
        let bands = low * low + middle * middle + high * high;
        assert!((bands / ms - 1.0).abs() < 0.02, "{bands} vs {ms}");
        let quiet = band_rms(&sine_signal(vec![0.0; n]), 0.0, 1.5);
        assert!(quiet == 0.0 && quiet.is_sign_positive(), "{quiet}");
    }

    /// Requirement: the periodogram of a sine puts its power in the sine's bin.
    #[test]
    fn periodogram_of_a_sine() {
        let x: Vec<f64> = (0..256)
            .map(|i| (std::f64::consts::TAU * 8.0 * i as f64 / 256.0).sin())
            .collect();
        let p = periodogram(&x);
        let total: f64 = p.iter().sum();
        assert!(p[7] / total > 0.999, "{}", p[7] / total);
    }
}

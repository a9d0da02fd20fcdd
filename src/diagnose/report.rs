//! The diagnosis report: `report.json` (the schema of issue 6 plus more keys), `report.md`
//! (plain language with the plots inlined) and PNG plots: per recording, the recorded curve
//! with the fits before and after (against the drive when the recording has one, a loop),
//! and the residual before and after against time with the located windows shaded.

use super::locate::{RegionKind, Signal};
use super::{Diagnosis, Hypothesis, Region, Status};
use crate::post::recording::Recording;
use plotters::prelude::*;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

pub(crate) fn status_text(s: &Status) -> String {
    match s {
        Status::Evaluated => "evaluated".into(),
        Status::NotEvaluated(r) => format!("not evaluated: {r}"),
        Status::NotApplicable(r) => format!("not applicable: {r}"),
    }
}

fn hypothesis_json(h: &Hypothesis) -> Value {
    let params: serde_json::Map<String, Value> = h
        .params
        .iter()
        .map(|(n, v)| (n.clone(), json!(v)))
        .collect();
    json!({
        "physics": h.physics,
        "status": status_text(&h.status),
        "signature": h.signature,
        "added": h.summary,
        "params": params,
        "fit_nrmse": h.score.as_ref().map(|s| s.fit_nrmse),
        "heldout_nrmse": h.score.as_ref().map(|s| s.heldout_nrmse),
        "bic": h.score.as_ref().map(|s| s.bic),
        "at_bound": h.at_bound,
        "parameters_fitted": h.score.as_ref().map(|s| s.k),
        "seconds": h.seconds,
    })
}

/// report.json.
pub fn to_json(d: &Diagnosis) -> Value {
    let file = |p: &Path| p.strip_prefix(&d.out).unwrap_or(p).display().to_string();
    let chosen = d.winner.map_or(&d.base, |w| &d.hypotheses[w]);
    let metrics = |h: &Hypothesis| {
        h.score.as_ref().map_or(
            Value::Null,
            |s| json!({"fit_nrmse": s.fit_nrmse, "heldout_nrmse": s.heldout_nrmse, "bic": s.bic}),
        )
    };
    json!({
        "verdict": d.verdict,
        "mismatch": d.mismatch,
        "hypotheses": d.hypotheses.iter().map(hypothesis_json).collect::<Vec<_>>(),
        "before": metrics(&d.base),
        "after": metrics(chosen),
        "diagnosed_deck": file(&d.diagnosed_deck),
        "split": d.split,
        "cases": d.cases.iter().enumerate().map(|(k, (name, heldout))| {
            let nrmse = |h: &Hypothesis| h.score.as_ref().and_then(|s| s.cases.get(k)).copied();
            json!({
                "recording": name,
                "role": if *heldout { "heldout" } else { "fit" },
                "before_nrmse": nrmse(&d.base),
                "after_nrmse": nrmse(chosen),
            })
        }).collect::<Vec<_>>(),
        "noise": d.noise,
        "free_parameters": d.free_parameters,
        "held_parameters": d.held_parameters.iter().map(|(n, w)| serde_json::json!({"name": n, "why": w})).collect::<Vec<_>>(),
        "bounds": d.bounds,
        "material": d.material,
        "evidence": d.evidence,
        "as_given": hypothesis_json(&d.base),
        "regions": d.regions,
        "region_metrics": d.region_metrics,
        "plots": d.plots.iter().map(|p| file(p)).collect::<Vec<_>>(),
        "remaining": d.remaining,
        "seconds": d.seconds,
    })
}

fn pct(x: Option<f64>) -> String {
    x.map_or("–".into(), |v| percent(v, 3))
}

/// A share `x` (0.42 = 42 %) in per cent with `decimals` decimals. A value that rounds to
/// zero prints as 0 without a sign: a signed zero (an empty sum of floats is −0.0) or a
/// share a rounding error made slightly negative is not a negative share.
pub fn percent(x: f64, decimals: usize) -> String {
    let v = 100.0 * x;
    let half_unit = 0.5 * 10f64.powi(-(decimals as i32));
    let v = if v.abs() < half_unit { 0.0 } else { v };
    format!("{v:.decimals$} %")
}

/// report.md.
pub fn to_markdown(d: &Diagnosis) -> String {
    let mut s = String::new();
    let chosen = d.winner.map_or(&d.base, |w| &d.hypotheses[w]);
    s.push_str(&format!(
        "# Diagnosis: {}\n\n**Verdict: `{}`** (confidence {:.2})\n\n{}\n\n",
        d.material, d.verdict.physics, d.verdict.confidence, d.verdict.explanation
    ));
    s.push_str(
        "## Before and after\n\n| | fit NRMSE | held-out NRMSE | BIC |\n|---|---|---|---|\n",
    );
    for (label, h) in [("model as given", &d.base), ("diagnosed", chosen)] {
        let sc = h.score.as_ref();
        s.push_str(&format!(
            "| {label} ({}) | {} | {} | {} |\n",
            h.physics,
            pct(sc.map(|x| x.fit_nrmse)),
            pct(sc.map(|x| x.heldout_nrmse)),
            sc.map_or("–".into(), |x| format!("{:.1}", x.bic))
        ));
    }
    s.push_str("\n| recording | role | NRMSE as given | diagnosed |\n|---|---|---|---|\n");
    for (k, (name, heldout)) in d.cases.iter().enumerate() {
        let nrmse = |h: &Hypothesis| pct(h.score.as_ref().and_then(|s| s.cases.get(k)).copied());
        s.push_str(&format!(
            "| {name} | {} | {} | {} |\n",
            if *heldout {
                "held out (not fitted)"
            } else {
                "fitted"
            },
            nrmse(&d.base),
            nrmse(chosen)
        ));
    }
    s.push_str(&format!(
        "\nSplit: {}.\n\nFree parameters of the model as given: {}.\n\nNoise level (from successive differences of the residual): {}; lag-one autocorrelation {:.3} (white below {:.3}): the residual is {}.\n\n",
        d.split,
        d.free_parameters.join(", "),
        pct(Some(d.noise.sigma)),
        d.noise.lag1,
        d.noise.threshold,
        if d.noise.white { "white" } else { "systematic" }
    ));
    for (_, why) in &d.held_parameters {
        s.push_str(&format!("Not fitted: {why}.\n\n"));
    }
    for b in &d.bounds {
        let moved = b.widened_lower + b.widened_upper;
        if moved > 0 || b.active.is_some() {
            s.push_str(&format!(
                "Bounds of {}: {} … {} (start {}; widened {} times where the fit sat on a bound){}.\n\n",
                b.name,
                b.lower.map_or("−∞".into(), crate::post::signal::format_number),
                b.upper.map_or("∞".into(), crate::post::signal::format_number),
                crate::post::signal::format_number(b.start),
                moved,
                match b.active {
                    Some(side) => format!("; the fit of the model as given still ends on its {side:?} bound").to_lowercase(),
                    None => String::new(),
                }
            ));
        }
    }
    s.push_str("## Where the model as given misses\n\n");
    if d.mismatch.is_empty() {
        s.push_str("No region holds a concentration of the residual.\n\n");
    } else {
        region_table(&mut s, &d.mismatch);
    }
    if let Some(r) = d.remaining.as_ref().filter(|r| r.systematic) {
        s.push_str(&remaining_markdown(r, d.winner.map(|w| &d.hypotheses[w])));
    }
    if !d.region_metrics.is_empty() {
        s.push_str("Per located region (RMS of the normalised residual):\n\n| signal | where | before | after |\n|---|---|---|---|\n");
        for m in &d.region_metrics {
            s.push_str(&format!(
                "| {} | {} | {} | {} |\n",
                m.signal,
                m.place,
                pct(Some(m.before_nrmse)),
                pct(Some(m.after_nrmse))
            ));
        }
        s.push('\n');
    }
    s.push_str("## Hypotheses\n\n| physics | status | fit NRMSE | held-out NRMSE | BIC | parameters | time |\n|---|---|---|---|---|---|---|\n");
    for h in std::iter::once(&d.base).chain(&d.hypotheses) {
        let sc = h.score.as_ref();
        s.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {:.1} s |\n",
            h.physics,
            status_text(&h.status),
            pct(sc.map(|x| x.fit_nrmse)),
            pct(sc.map(|x| x.heldout_nrmse)),
            sc.map_or("–".into(), |x| format!("{:.1}", x.bic)),
            h.params
                .iter()
                .map(|(n, v)| format!("{n} = {}", crate::post::signal::format_number(*v)))
                .collect::<Vec<_>>()
                .join(", "),
            h.seconds
        ));
    }
    s.push_str(&format!(
        "\n`diagnosed.inp` is the deck with {}; `diff` it against the input to see exactly what changed.\n\n",
        if d.winner.is_some() {
            format!("{} added and every fitted value written", chosen.physics)
        } else {
            "the refitted values of the model as given (no physics added)".into()
        }
    ));
    if !d.plots.is_empty() {
        s.push_str("## Plots\n\n");
        for p in &d.plots {
            let name = p
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default();
            s.push_str(&format!("![{name}]({name})\n\n"));
        }
    }
    s.push_str(&format!("Diagnosed in {:.1} s.\n", d.seconds));
    s
}

/// The section of report.md on what the single winner's residual still shows (written
/// when it is systematic, `score::systematic_left`): how large, where, the hold-end split,
/// and the pairs tried.
fn remaining_markdown(r: &super::Remaining, chosen: Option<&Hypothesis>) -> String {
    let pair_won = chosen.is_some_and(|h| h.physics != r.physics);
    let mut s = format!(
        "## What {} leaves unexplained\n\n{}: its held-out NRMSE is {} against the noise level {} (lag-one autocorrelation {:.3}, white below {:.3}), so about {} of the range is systematic.\n\n",
        r.physics,
        if pair_won {
            "The residual of the single winner was still systematic"
        } else {
            "A systematic part of the residual remains that no candidate or pair removes with clear evidence"
        },
        pct(Some(r.heldout_nrmse)),
        pct(Some(r.noise.sigma)),
        r.noise.lag1,
        r.noise.threshold,
        pct(Some(r.systematic_nrmse))
    );
    if !r.regions.is_empty() {
        region_table(&mut s, &r.regions);
    }
    if let Some(a) = r
        .signature
        .direction_of_approach
        .as_ref()
        .filter(|a| !a.pairs.is_empty())
    {
        s.push_str(&format!(
            "At the ends of the holds the recording is {} of the range higher when a level is reached by loading than by unloading; the {} fit makes it {} ({} pairs of holds, {:.1} standard errors, {}).\n\n",
            pct(Some(a.recorded_split)),
            r.physics,
            pct(Some(a.simulated_split)),
            a.pairs.len(),
            a.significance,
            if a.found { "found by the detector" } else { "below the detector's threshold" }
        ));
    }
    if !r.pairs.is_empty() {
        s.push_str(&format!(
            "Pairs tried with {} (table below): {}.\n\n",
            r.physics,
            r.pairs.join(", ")
        ));
    }
    s
}

/// Write report.json and report.md into the output folder.
pub fn write(d: &Diagnosis) -> std::io::Result<()> {
    let json = serde_json::to_string_pretty(&to_json(d)).unwrap_or_default();
    std::fs::write(d.out.join("report.json"), json + "\n")?;
    std::fs::write(d.out.join("report.md"), to_markdown(d))
}

/// The plots of every recording's first compared column; a plot that cannot be drawn is
/// reported on stderr and left out.
pub fn plots(d: &Diagnosis, originals: &[Recording]) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for (i, rec) in originals.iter().enumerate() {
        let file = Path::new(&rec.name)
            .file_name()
            .map_or_else(|| rec.name.clone(), |f| f.to_string_lossy().into_owned());
        let prefix = format!("{file}: ");
        let Some(k) = d.before.iter().position(|s| s.name.starts_with(&prefix)) else {
            continue;
        };
        let stem = Path::new(&rec.name)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| format!("recording{i}"))
            .replace(['/', ':', ' '], "_");
        let (before, after) = (&d.before[k], &d.after[k]);
        let column = before.name[prefix.len()..].to_string();
        let x_name = d.recordings.get(i).and_then(|r| r.1.clone());
        let overlay = d.out.join(format!("overlay_{stem}.png"));
        let after_label = match d.winner {
            Some(w) => format!("with {}", d.hypotheses[w].physics),
            None => "refitted (nothing added)".into(),
        };
        let x: Vec<f64> = match (&x_name, &before.drive) {
            (Some(_), Some(x)) => x.clone(),
            _ => before.time.clone(),
        };
        let series = vec![
            ("recording".to_string(), pairs(&x, &before.recorded)),
            ("model as given".to_string(), pairs(&x, &simulated(before))),
            (after_label.clone(), pairs(&x, &simulated(after))),
        ];
        let title = format!("{file}: {column}");
        match draw(
            &overlay,
            &title,
            (x_name.as_deref().unwrap_or("time"), &column),
            &series,
            &[],
        ) {
            Ok(()) => out.push(overlay),
            Err(e) => eprintln!("tread diagnose: no plot {}: {e}", overlay.display()),
        }
        let residual = d.out.join(format!("residual_{stem}.png"));
        let shaded: Vec<(f64, f64)> = d
            .mismatch
            .iter()
            .filter(|r| {
                r.signal == before.name && matches!(r.kind, RegionKind::Window | RegionKind::Cycle)
            })
            .map(|r| (r.t_start, r.t_end))
            .collect();
        let series = vec![
            (
                "model as given".to_string(),
                pairs(&before.time, &before.residual),
            ),
            (after_label, pairs(&after.time, &after.residual)),
        ];
        match draw(
            &residual,
            &format!("{title}: residual / range (shaded: where it concentrates)"),
            ("time", "(simulated − recorded) / range"),
            &series,
            &shaded,
        ) {
            Ok(()) => out.push(residual),
            Err(e) => eprintln!("tread diagnose: no plot {}: {e}", residual.display()),
        }
    }
    out
}

fn simulated(s: &Signal) -> Vec<f64> {
    let lo = s.recorded.iter().fold(f64::INFINITY, |a, v| a.min(*v));
    let hi = s.recorded.iter().fold(f64::NEG_INFINITY, |a, v| a.max(*v));
    let range = if hi > lo {
        hi - lo
    } else {
        lo.abs().max(1e-300)
    };
    s.recorded
        .iter()
        .zip(&s.residual)
        .map(|(y, r)| y + r * range)
        .collect()
}

fn pairs(x: &[f64], y: &[f64]) -> Vec<(f64, f64)> {
    x.iter()
        .zip(y)
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .map(|(a, b)| (*a, *b))
        .collect()
}

fn bounds(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    if !lo.is_finite() || !hi.is_finite() {
        return 0.0..1.0;
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        0.5 * lo.abs().max(1.0)
    };
    (lo - pad)..(hi + pad)
}

/// One PNG: labelled line series over shaded time spans.
fn draw(
    path: &Path,
    title: &str,
    axes: (&str, &str),
    series: &[(String, Vec<(f64, f64)>)],
    shaded: &[(f64, f64)],
) -> Result<(), String> {
    crate::post::plot::register_font();
    let root = BitMapBackend::new(path, (1200, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let xr = bounds(series.iter().flat_map(|s| s.1.iter().map(|p| p.0)));
    let yr = bounds(series.iter().flat_map(|s| s.1.iter().map(|p| p.1)));
    let (ylo, yhi) = (yr.start, yr.end);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 24))
        .margin(15)
        .x_label_area_size(54)
        .y_label_area_size(90)
        .build_cartesian_2d(xr, yr)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_desc(axes.0)
        .y_desc(axes.1)
        .label_style(("sans-serif", 18))
        .axis_desc_style(("sans-serif", 20))
        .draw()
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(shaded.iter().map(|(a, b)| {
            Rectangle::new(
                [(*a, ylo), (*b, yhi)],
                RGBColor(255, 200, 120).mix(0.35).filled(),
            )
        }))
        .map_err(|e| e.to_string())?;
    let colours = [BLACK, BLUE, RED, GREEN, MAGENTA];
    for (i, (label, points)) in series.iter().enumerate() {
        let colour = colours[i % colours.len()];
        let width = if i == 0 { 3 } else { 2 };
        chart
            .draw_series(LineSeries::new(
                points.iter().copied(),
                colour.stroke_width(width),
            ))
            .map_err(|e| e.to_string())?
            .label(label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(width))
            });
    }
    chart
        .configure_series_labels()
        .label_font(("sans-serif", 18))
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

/// The located regions as a markdown table (signal, place, time span, share of the residual
/// energy beside the share white noise would give), followed by a blank line.
fn region_table(s: &mut String, regions: &[Region]) {
    s.push_str(
        "| signal | where | t | share of residual energy | white share |\n|---|---|---|---|---|\n",
    );
    for g in regions {
        s.push_str(&format!(
            "| {} | {} | {:.4} … {:.4} | {} | {} |\n",
            g.signal,
            g.place,
            g.t_start,
            g.t_end,
            percent(g.share, 1),
            percent(g.expected, 1)
        ));
    }
    s.push('\n');
}

#[cfg(test)]
mod tests {
    use super::percent;

    /// Requirement: shares print without a sign when they round to zero (a signed zero, or
    /// a share a rounding error made slightly negative: the frequency-band rows printed
    /// "-0.000 %"); other values print as before, negative ones with their sign.
    #[test]
    fn a_share_that_rounds_to_zero_prints_unsigned() {
        assert_eq!(percent(-0.0, 3), "0.000 %");
        assert_eq!(percent(-1e-12, 3), "0.000 %");
        assert_eq!(percent(-1e-4, 1), "0.0 %");
        assert_eq!(percent(0.0123456, 3), "1.235 %");
        assert_eq!(percent(0.42, 1), "42.0 %");
        assert_eq!(percent(-0.02, 3), "-2.000 %");
    }
}

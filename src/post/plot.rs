//! Plots of history output (plotters, SVG or PNG by the file extension): a variable against
//! time, or one variable against another (a load-deflection curve or loop), one curve per run
//! so that runs (implicit and explicit, a model and a recording) can be overlaid. PNG text is
//! drawn with the DejaVu Sans font shipped in `assets/fonts/` (no system fonts needed).

use crate::output::{Odb, OdbError};
use plotters::prelude::*;
use std::path::Path;

/// A curve read from an ODB: `x` is `time` (total time) or a history name (`U3@TOP`).
#[derive(Clone, Debug, PartialEq)]
pub struct Curve {
    pub x_name: String,
    pub y_name: String,
    /// Legend entry (the y name unless the caller names the run).
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// Why a plot could not be made.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error(transparent)]
    Odb(#[from] OdbError),
    #[error("{x} has {nx} samples but {y} has {ny}; both must come from the same output requests")]
    Lengths {
        x: String,
        y: String,
        nx: usize,
        ny: usize,
    },
    #[error("cannot draw {path}: {message}")]
    Draw { path: String, message: String },
}

/// Read the curve `y` against `x` from `odb`.
pub fn curve(odb: &Odb, x: &str, y: &str) -> Result<Curve, PlotError> {
    let ys = odb.history(y)?;
    let xs: Vec<f64> = if x.eq_ignore_ascii_case("time") {
        ys.total_time.clone()
    } else {
        odb.history(x)?.value
    };
    if xs.len() != ys.value.len() {
        return Err(PlotError::Lengths {
            x: x.into(),
            y: y.into(),
            nx: xs.len(),
            ny: ys.value.len(),
        });
    }
    Ok(Curve {
        x_name: if x.eq_ignore_ascii_case("time") {
            "time".into()
        } else {
            x.into()
        },
        y_name: y.into(),
        label: y.into(),
        points: xs.into_iter().zip(ys.value).collect(),
    })
}

fn range(values: impl Iterator<Item = f64>) -> std::ops::Range<f64> {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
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

/// Draw curves (one colour each) into `path`: PNG for a `.png` file, SVG otherwise. The
/// axes are labelled with the first curve's names.
pub fn write(path: &Path, title: &str, curves: &[Curve]) -> Result<(), PlotError> {
    let axes = curves
        .first()
        .map(|c| (c.x_name.clone(), c.y_name.clone()))
        .unwrap_or_default();
    write_with_axes(path, title, curves, (&axes.0, &axes.1))
}

/// [`write`] with the axis labels given (`time [s]`, `RF3@TOP [N]`).
pub fn write_with_axes(
    path: &Path,
    title: &str,
    curves: &[Curve],
    axes: (&str, &str),
) -> Result<(), PlotError> {
    let is_png = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"));
    if is_png {
        let root = BitMapBackend::new(path, (1200, 800)).into_drawing_area();
        draw(root, path, title, curves, axes, (28, 18))
    } else {
        let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
        draw(root, path, title, curves, axes, (22, 14))
    }
}

/// Draw curves into an SVG file.
pub fn write_svg(path: &Path, title: &str, curves: &[Curve]) -> Result<(), PlotError> {
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    let axes = curves
        .first()
        .map(|c| (c.x_name.clone(), c.y_name.clone()))
        .unwrap_or_default();
    draw(root, path, title, curves, (&axes.0, &axes.1), (22, 14))
}

static FONT: std::sync::Once = std::sync::Once::new();

pub(crate) fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
        // The font is shipped with the source; a failure here is a packaging bug.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, plotters::coord::Shift>,
    path: &Path,
    title: &str,
    curves: &[Curve],
    axes: (&str, &str),
    (title_size, label_size): (u32, u32),
) -> Result<(), PlotError> {
    let err = |e: &dyn std::fmt::Display| PlotError::Draw {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    // Text metrics come from the bundled font in both backends.
    register_font();
    root.fill(&WHITE).map_err(|e| err(&e))?;
    let xr = range(curves.iter().flat_map(|c| c.points.iter().map(|p| p.0)));
    let yr = range(curves.iter().flat_map(|c| c.points.iter().map(|p| p.1)));
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", title_size))
        .margin(15)
        .x_label_area_size(3 * label_size)
        .y_label_area_size(5 * label_size)
        .build_cartesian_2d(xr, yr)
        .map_err(|e| err(&e))?;
    let (x_desc, y_desc) = axes;
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", label_size))
        .axis_desc_style(("sans-serif", label_size + 2))
        .draw()
        .map_err(|e| err(&e))?;
    let colours = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
    for (i, curve) in curves.iter().enumerate() {
        let colour = colours[i % colours.len()];
        // Later curves dashed-thin over earlier ones, so that coinciding runs stay visible.
        let width = if i == 0 { 3 } else { 2 };
        chart
            .draw_series(LineSeries::new(
                curve.points.iter().copied(),
                colour.stroke_width(width),
            ))
            .map_err(|e| err(&e))?
            .label(curve.label.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(width))
            });
    }
    if curves.len() > 1 {
        chart
            .configure_series_labels()
            .label_font(("sans-serif", label_size))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::UpperLeft)
            .draw()
            .map_err(|e| err(&e))?;
    }
    root.present().map_err(|e| err(&e))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn loop_curve(label: &str, scale: f64) -> Curve {
        Curve {
            x_name: "U1".into(),
            y_name: "RF1".into(),
            label: label.into(),
            points: (0..100)
                .map(|i| {
                    let t = i as f64 * 0.0628;
                    (t.sin(), scale * (t + 0.3).sin())
                })
                .collect(),
        }
    }

    /// Requirement: `.png` writes a PNG (with text from the bundled font), anything else SVG;
    /// overlaid runs carry their labels.
    #[test]
    fn png_and_svg_by_extension_with_overlaid_runs() {
        let dir = tempfile::tempdir().unwrap();
        let curves = [loop_curve("implicit", 1.0), loop_curve("explicit", 1.01)];
        let png = dir.path().join("loops.png");
        write(&png, "loops", &curves).unwrap();
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
        let svg = dir.path().join("loops.svg");
        write(&svg, "loops", &curves).unwrap();
        let text = std::fs::read_to_string(&svg).unwrap();
        assert!(text.contains("<svg") && text.contains("implicit") && text.contains("explicit"));
    }
}

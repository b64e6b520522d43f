//! `accuracy.png`: relative RMSE against render time on log-log axes, one curve per sweep,
//! with a 1/√t guide (the rate of an unbiased Monte Carlo estimator at fixed efficiency).
//! Drawn with `plotters` into an RGB buffer, labelled with DejaVu Sans
//! (`assets/fonts`, Bitstream Vera licence), and written atomically as PNG.

use std::path::Path;

use plotters::prelude::*;

use super::study::Study;
use crate::Error;
use crate::film::write_png;

/// Plot size, px.
pub const PLOT_SIZE: (u32, u32) = (800, 540);

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

fn plot_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Settings(format!("{}: cannot draw the plot: {e}", path.display()))
}

/// A log-axis tick label: only the 1, 2 and 5 of each decade are labelled (the others
/// crowd the axis), printed without trailing zeros.
fn tick(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return String::new();
    }
    let m = v / 10f64.powf(v.log10().floor());
    if ![1.0, 2.0, 5.0, 10.0].iter().any(|k| (m - k).abs() < 0.05 * k) {
        return String::new();
    }
    let text = format!("{v:.4}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    text.to_string()
}

/// Draw the study's error-vs-time plot to `path` (PNG).
pub fn plot_error_vs_time(study: &Study, path: &Path) -> Result<(), Error> {
    // Registering twice replaces the same font; harmless.
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| plot_error(path, "the bundled font is invalid"))?;
    let (w, h) = PLOT_SIZE;
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| plot_error(path, e))?;
        let pts: Vec<(f64, f64)> = study
            .results
            .iter()
            .map(|r| (r.seconds.0, r.rel_rmse()))
            .filter(|(t, e)| *t > 0.0 && *e > 0.0 && t.is_finite() && e.is_finite())
            .collect();
        let (mut t0, mut t1, mut e0, mut e1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for &(t, e) in &pts {
            (t0, t1, e0, e1) = (t0.min(t), t1.max(t), e0.min(e), e1.max(e));
        }
        if pts.is_empty() {
            (t0, t1, e0, e1) = (1e-3, 1.0, 1e-3, 1.0);
        }
        // Pad the ranges by a factor of 1.5 each way (log axes must not be degenerate).
        let (t0, t1, e0, e1) = (t0 / 1.5, t1 * 1.5, e0 / 1.5, e1 * 1.5);
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("error vs time ({}×{} px)", study.width, study.height),
                ("sans-serif", 24),
            )
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d((t0..t1).log_scale(), (e0..e1).log_scale())
            .map_err(|e| plot_error(path, e))?;
        chart
            .configure_mesh()
            .x_desc("render time, s")
            .y_desc("relative RMSE of luminance")
            .label_style(("sans-serif", 15))
            .x_labels(20)
            .y_labels(20)
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .draw()
            .map_err(|e| plot_error(path, e))?;
        // The 1/√t guide through the first point of the first sweep.
        if let Some(&(ta, ea)) = pts.first() {
            let guide = (0..=32).map(|i| {
                let t = t0 * (t1 / t0).powf(i as f64 / 32.0);
                (t, ea * (ta / t).sqrt())
            });
            chart
                .draw_series(DashedLineSeries::new(guide, 6, 4, BLACK.mix(0.5).stroke_width(2)))
                .map_err(|e| plot_error(path, e))?
                .label("∝ 1/√t")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], BLACK.mix(0.5)));
        }
        let mut keys: Vec<_> = study.results.iter().map(|r| r.key).collect();
        keys.dedup();
        for (i, key) in keys.iter().enumerate() {
            let colour = Palette99::pick(i).to_rgba();
            let curve: Vec<(f64, f64)> = study
                .results
                .iter()
                .filter(|r| r.key == *key)
                .map(|r| (r.seconds.0, r.rel_rmse()))
                .filter(|(t, e)| *t > 0.0 && *e > 0.0 && t.is_finite() && e.is_finite())
                .collect();
            chart
                .draw_series(LineSeries::new(curve.clone(), colour.stroke_width(2)))
                .map_err(|e| plot_error(path, e))?
                .label(key.name())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], colour));
            chart
                .draw_series(curve.iter().map(|&p| Circle::new(p, 4, colour.filled())))
                .map_err(|e| plot_error(path, e))?;
            // Label each point with its value.
            let labels: Vec<_> = study.results.iter().filter(|r| r.key == *key).collect();
            chart
                .draw_series(labels.iter().filter_map(|r| {
                    let p = (r.seconds.0, r.rel_rmse());
                    (p.0 > 0.0 && p.1 > 0.0 && p.0.is_finite() && p.1.is_finite()).then(|| {
                        Text::new(format!(" {}", r.value), p, ("sans-serif", 13).into_font())
                    })
                }))
                .map_err(|e| plot_error(path, e))?;
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .draw()
            .map_err(|e| plot_error(path, e))?;
        root.present().map_err(|e| plot_error(path, e))?;
    }
    let rgb: Vec<[u8; 3]> = buf.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    write_png(path, w, h, &rgb)?;
    Ok(())
}

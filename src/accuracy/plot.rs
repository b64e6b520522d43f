//! `accuracy.png`: relative RMSE against render time on log-log axes, one series per sweep,
//! with a 1/√t guide (the rate of an unbiased Monte Carlo estimator at fixed efficiency).
//! Drawn with `plotters` into an RGB buffer, labelled with DejaVu Sans
//! (`assets/fonts`, Bitstream Vera licence), and written atomically as PNG.
//!
//! Figure conventions: both log axes carry labelled decade ticks ([`log_ticks`],
//! [`tick_label`]; the 2 and 5 of each decade too when the range holds fewer than three
//! decade ticks) and unlabelled minor ticks; ordered sweeps (spp, depths, table sizes) are lines
//! through their points, categorical ones ([`SweepKey::is_categorical`]: sky models,
//! estimators, light samplers) points only; the legend sits in a margin to the right of the
//! axes, never over the data; colours are the colour-blind-safe Okabe–Ito palette
//! ([`OKABE_ITO`]), and each series also has its own marker shape.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::study::Study;
use super::sweep::SweepKey;
use crate::Error;
use crate::film::write_png;

/// Plot size, px.
pub const PLOT_SIZE: (u32, u32) = (960, 540);

/// Width of the legend margin at the right, px.
const LEGEND_WIDTH: u32 = 210;

/// Okabe & Ito (2008), "Color Universal Design": eight colours told apart with every common
/// colour-vision deficiency, in the order the series use them (blue, vermillion, bluish
/// green, reddish purple, orange, sky blue, yellow, black).
pub const OKABE_ITO: [(u8, u8, u8); 8] = [
    (0, 114, 178),
    (213, 94, 0),
    (0, 158, 115),
    (204, 121, 167),
    (230, 159, 0),
    (86, 180, 233),
    (240, 228, 66),
    (0, 0, 0),
];

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

fn plot_error(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::Settings(format!("{}: cannot draw the plot: {e}", path.display()))
}

/// Ticks of a log axis over `[lo, hi]` (0 < lo < hi): `(labelled, minor)`. Every decade in
/// the range is labelled; when that gives fewer than three labels (a range of under about
/// two decades) the 2 and 5 of each decade are labelled too, and when that still gives
/// fewer than two, every 1–9 multiple. The other multiples are minor (unlabelled) ticks.
pub fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
        return (Vec::new(), Vec::new());
    }
    let all: Vec<(u32, f64)> = (lo.log10().floor() as i32..=hi.log10().ceil() as i32)
        .flat_map(|n| (1..=9u32).map(move |k| (k, k as f64 * 10f64.powi(n))))
        .filter(|&(_, v)| v >= lo * (1.0 - 1e-9) && v <= hi * (1.0 + 1e-9))
        .collect();
    let pick = |ks: &[u32]| -> Vec<f64> {
        all.iter().filter(|(k, _)| ks.contains(k)).map(|&(_, v)| v).collect()
    };
    let mut labelled = pick(&[1]);
    if labelled.len() < 3 {
        labelled = pick(&[1, 2, 5]);
    }
    if labelled.len() < 2 {
        labelled = pick(&[1, 2, 3, 4, 5, 6, 7, 8, 9]);
    }
    let minor = all.iter().map(|&(_, v)| v).filter(|v| !labelled.contains(v)).collect();
    (labelled, minor)
}

/// The label of a log-axis tick `k·10ⁿ`: plain decimals from 0.0001 to 100000 (`0.01`,
/// `0.2`, `1`, `50`), else `10⁻⁵` / `2×10⁻⁵`.
pub fn tick_label(v: f64) -> String {
    if !(v.is_finite() && v > 0.0) {
        return String::new();
    }
    let mut n = (v.log10() + 1e-9).floor() as i32;
    let mut k = (v / 10f64.powi(n)).round() as i64;
    if k >= 10 {
        k /= 10;
        n += 1;
    }
    if (0..=5).contains(&n) {
        format!("{}", k * 10i64.pow(n as u32))
    } else if (-4..0).contains(&n) {
        format!("{:.*}", (-n) as usize, k as f64 * 10f64.powi(n))
    } else {
        let sup: String = n
            .to_string()
            .chars()
            .map(|c| match c {
                '-' => '⁻',
                d => ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'][d as usize - '0' as usize],
            })
            .collect();
        if k == 1 { format!("10{sup}") } else { format!("{k}×10{sup}") }
    }
}

/// Draw marker `shape` (circle, triangle, square, cross, by `shape % 4`) at backend pixel
/// `p` on `area`.
fn marker(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    p: (i32, i32),
    shape: usize,
    style: ShapeStyle,
) -> Result<(), String> {
    let r = match shape % 4 {
        0 => area.draw(&(EmptyElement::at(p) + Circle::new((0, 0), 5, style))),
        1 => area.draw(&(EmptyElement::at(p) + TriangleMarker::new((0, 0), 6, style))),
        2 => area.draw(&(EmptyElement::at(p) + Rectangle::new([(-4, -4), (4, 4)], style))),
        _ => area.draw(&(EmptyElement::at(p) + Cross::new((0, 0), 5, style.stroke_width(2)))),
    };
    r.map_err(|e| e.to_string())
}

/// One series of the plot: a sweep's points in sweep order, each with its label (`None`
/// for a point that repeats an earlier series' point: the base settings, labelled once).
struct Series {
    key: SweepKey,
    points: Vec<((f64, f64), Option<String>)>,
}

/// Draw the study's error-vs-time plot to `path` (PNG).
pub fn plot_error_vs_time(study: &Study, path: &Path) -> Result<(), Error> {
    // Registering twice replaces the same font; harmless.
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| plot_error(path, "the bundled font is invalid"))?;
    let ok = |(t, e): (f64, f64)| t > 0.0 && e > 0.0 && t.is_finite() && e.is_finite();
    let mut series: Vec<Series> = Vec::new();
    for (i, r) in study.results.iter().enumerate() {
        let p = (r.seconds.0, r.rel_rmse());
        if series.last().is_none_or(|s| s.key != r.key) {
            series.push(Series { key: r.key, points: Vec::new() });
        }
        let shared = study.results.iter().any(|o| o.same_as == Some(i));
        let label = match (r.same_as, shared) {
            (Some(_), _) => None,
            (None, true) => Some(format!("{} (base)", r.value)),
            (None, false) => Some(r.value.clone()),
        };
        if let Some(s) = series.last_mut()
            && ok(p)
        {
            s.points.push((p, label));
        }
    }
    let pts: Vec<(f64, f64)> = series.iter().flat_map(|s| s.points.iter().map(|p| p.0)).collect();
    let (mut t0, mut t1, mut e0, mut e1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(t, e) in &pts {
        (t0, t1, e0, e1) = (t0.min(t), t1.max(t), e0.min(e), e1.max(e));
    }
    if pts.is_empty() {
        (t0, t1, e0, e1) = (1e-3, 1.0, 1e-3, 1.0);
    }
    // Pad the ranges by a factor of 1.5 each way (log axes must not be degenerate).
    let (t0, t1, e0, e1) = (t0 / 1.5, t1 * 1.5, e0 / 1.5, e1 * 1.5);
    let (xt, xm) = log_ticks(t0, t1);
    let (yt, ym) = log_ticks(e0, e1);
    let (w, h) = PLOT_SIZE;
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let err = |e: &dyn std::fmt::Display| plot_error(path, e);
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let (left, legend) = root.split_horizontally(w - LEGEND_WIDTH);
        let mut chart = ChartBuilder::on(&left)
            .caption(
                format!("error vs time ({}×{} px)", study.width, study.height),
                ("sans-serif", 24),
            )
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(
                (t0..t1).log_scale().with_key_points(xt).with_light_points(xm),
                (e0..e1).log_scale().with_key_points(yt).with_light_points(ym),
            )
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_desc("render time, s")
            .y_desc("relative RMSE of luminance")
            .label_style(("sans-serif", 15))
            .x_label_formatter(&|v| tick_label(*v))
            .y_label_formatter(&|v| tick_label(*v))
            .light_line_style(BLACK.mix(0.06))
            .bold_line_style(BLACK.mix(0.18))
            .draw()
            .map_err(|e| err(&e))?;
        let grey = RGBColor(110, 110, 110);
        // The 1/√t guide through the first point of the first sweep.
        if let Some(&(ta, ea)) = pts.first() {
            let guide = (0..=32).map(|i| {
                let t = t0 * (t1 / t0).powf(i as f64 / 32.0);
                (t, ea * (ta / t).sqrt())
            });
            chart
                .draw_series(DashedLineSeries::new(guide, 6, 4, grey.stroke_width(2)))
                .map_err(|e| err(&e))?;
        }
        for (i, s) in series.iter().enumerate() {
            let (r, g, b) = OKABE_ITO[i % OKABE_ITO.len()];
            let colour = RGBColor(r, g, b);
            if !s.key.is_categorical() {
                let line: Vec<(f64, f64)> = s.points.iter().map(|p| p.0).collect();
                chart
                    .draw_series(LineSeries::new(line, colour.stroke_width(2)))
                    .map_err(|e| err(&e))?;
            }
            for (j, (p, label)) in s.points.iter().enumerate() {
                let at = chart.backend_coord(p);
                marker(&root, at, i, colour.filled()).map_err(|e| err(&e))?;
                if let Some(text) = label {
                    // Categories often sit close together: their labels alternate above and
                    // below the points.
                    let dy = if s.key.is_categorical() && j % 2 == 1 { 4 } else { -17 };
                    let font = ("sans-serif", 13).into_font().color(&colour);
                    root.draw(&Text::new(text.clone(), (at.0 + 7, at.1 + dy), font))
                        .map_err(|e| err(&e))?;
                }
            }
        }
        // The legend, in its own margin right of the axes.
        let font = ("sans-serif", 15).into_font();
        let mut y = 70;
        legend
            .draw(&PathElement::new(vec![(8, y), (40, y)], grey.stroke_width(2)))
            .map_err(|e| err(&e))?;
        legend.draw(&Text::new("∝ 1/√t", (48, y - 8), font.clone())).map_err(|e| err(&e))?;
        let x0 = (w - LEGEND_WIDTH) as i32;
        for (i, s) in series.iter().enumerate() {
            y += 26;
            let (r, g, b) = OKABE_ITO[i % OKABE_ITO.len()];
            let colour = RGBColor(r, g, b);
            if !s.key.is_categorical() {
                legend
                    .draw(&PathElement::new(vec![(8, y), (40, y)], colour.stroke_width(2)))
                    .map_err(|e| err(&e))?;
            }
            marker(&root, (x0 + 24, y), i, colour.filled()).map_err(|e| err(&e))?;
            legend
                .draw(&Text::new(s.key.name(), (48, y - 8), font.clone()))
                .map_err(|e| err(&e))?;
            if s.key.is_categorical() {
                y += 16;
                let small = ("sans-serif", 12).into_font();
                legend
                    .draw(&Text::new("(categories: points)", (48, y - 6), small))
                    .map_err(|e| err(&e))?;
            }
        }
        if study.results.iter().any(|r| r.same_as.is_some()) {
            y += 30;
            let small = ("sans-serif", 12).into_font();
            for (j, line) in
                ["(base): the base settings,", "shared by the sweeps,", "rendered once"]
                    .iter()
                    .enumerate()
            {
                legend
                    .draw(&Text::new(*line, (8, y + 15 * j as i32), small.clone()))
                    .map_err(|e| err(&e))?;
            }
        }
        root.present().map_err(|e| err(&e))?;
    }
    let rgb: Vec<[u8; 3]> = buf.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    write_png(path, w, h, &rgb)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decades_are_labelled_readably() {
        let (labels, minor) = log_ticks(0.004, 30.0);
        let text: Vec<String> = labels.iter().map(|&v| tick_label(v)).collect();
        assert_eq!(text, ["0.01", "0.1", "1", "10"], "every decade labelled");
        assert!(minor.iter().any(|&v| (v - 0.005).abs() < 1e-12), "minor ticks: {minor:?}");
        assert!(!minor.iter().any(|&v| (v - 0.1).abs() < 1e-12), "a decade is not minor");
    }

    #[test]
    fn under_one_decade_labels_two_and_five() {
        // 0.012–0.08 holds no decade: the 2 and 5 are labelled.
        let (labels, _) = log_ticks(0.012, 0.08);
        let text: Vec<String> = labels.iter().map(|&v| tick_label(v)).collect();
        assert_eq!(text, ["0.02", "0.05"]);
        // 0.05–0.3 holds one decade (0.1): with the 2s and 5s, three labels.
        let (labels, _) = log_ticks(0.05, 0.3);
        let text: Vec<String> = labels.iter().map(|&v| tick_label(v)).collect();
        assert_eq!(text, ["0.05", "0.1", "0.2"]);
        // Two decades (0.1, 1) are still sparse: the 2s and 5s join them.
        let (labels, _) = log_ticks(0.09, 1.7);
        let text: Vec<String> = labels.iter().map(|&v| tick_label(v)).collect();
        assert_eq!(text, ["0.1", "0.2", "0.5", "1"]);
        // A very narrow range still gets a label.
        let (labels, _) = log_ticks(0.31, 0.47);
        assert!(labels.len() >= 1, "at least one label in a narrow range: {labels:?}");
        assert!(log_ticks(1.0, 1.0).0.is_empty(), "a degenerate range has no ticks");
    }

    #[test]
    fn tick_labels_are_plain_numbers_or_powers() {
        assert_eq!(tick_label(1.0), "1");
        assert_eq!(tick_label(100.0), "100");
        assert_eq!(tick_label(0.001), "0.001");
        assert_eq!(tick_label(2e-3), "0.002");
        assert_eq!(tick_label(5e-7), "5×10⁻⁷");
        assert_eq!(tick_label(1e-6), "10⁻⁶");
        assert_eq!(tick_label(1e7), "10⁷");
        assert_eq!(tick_label(0.0), "");
    }

    #[test]
    fn palette_is_okabe_ito() {
        assert_eq!(OKABE_ITO[0], (0, 114, 178), "blue first");
        assert_eq!(OKABE_ITO[1], (213, 94, 0), "vermillion second");
        assert!(SweepKey::Sky.is_categorical() && !SweepKey::Spp.is_categorical());
    }
}

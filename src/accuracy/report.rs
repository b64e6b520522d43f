//! The study's files: `results.csv`, `report.md`, the images beside them and
//! `accuracy.png` (see [`super::plot`]). Every file is written atomically.

use std::fmt::Write as _;
use std::path::Path;

use super::plot::plot_error_vs_time;
use super::study::{SettingResult, Study};
use crate::Error;
use crate::film::{Exposure, OutputError, ToneMap, develop, exposure_scale, write_exr, write_png};

/// The CSV header (one row per setting).
pub const CSV_HEADER: &str = "sweep,value,spp,seconds,seconds_se,rel_mse,rel_mse_se,rel_rmse,rmse_luminance,rmse_luminance_se,rel_bias,rel_bias_se,efficiency,error_estimate,bad_samples,image";

/// A file name for a setting's image: `KEY-VALUE.png` with anything but `[A-Za-z0-9.-]`
/// replaced by `_`.
pub fn image_name(r: &SettingResult) -> String {
    let v: String = r
        .value
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '.' || c == '-' { c } else { '_' })
        .collect();
    format!("{}-{v}.png", r.key)
}

/// A number for the CSV (`nan` stays readable by spreadsheets and pandas).
fn num(x: f64) -> String {
    if x.is_finite() { format!("{x:.6e}") } else { "nan".into() }
}

/// The CSV text.
pub fn csv(study: &Study) -> String {
    let mut s = String::from(CSV_HEADER);
    s.push('\n');
    for r in &study.results {
        let value =
            if r.value.contains(',') { format!("\"{}\"", r.value) } else { r.value.clone() };
        let _ = writeln!(
            s,
            "{},{value},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.key,
            r.spp,
            num(r.seconds.0),
            num(r.seconds.1),
            num(r.rel_mse.0),
            num(r.rel_mse.1),
            num(r.rel_rmse()),
            num(r.rmse.0),
            num(r.rmse.1),
            num(r.rel_bias.0),
            num(r.rel_bias.1),
            num(r.efficiency()),
            num(r.error_estimate),
            r.bad_samples,
            image_name(r)
        );
    }
    s
}

/// `a ± b` with 3 significant digits.
fn pm(x: (f64, f64)) -> String {
    if x.1.is_finite() { format!("{:.3e} ± {:.1e}", x.0, x.1) } else { format!("{:.3e}", x.0) }
}

/// Seconds `a ± b` in fixed-point notation (`12.34 ± 0.05`, `0.000420 ± 0.000013`): at
/// least two decimals, and three significant digits for times under 1 s; the standard
/// error with the mean's decimals.
pub fn seconds_pm(x: (f64, f64)) -> String {
    let d = fixed_decimals(x.0);
    if x.1.is_finite() { format!("{:.d$} ± {:.d$}", x.0, x.1) } else { format!("{:.d$}", x.0) }
}

/// Decimals that show `x` in fixed point with at least two decimals and three significant
/// digits (at most 9 decimals).
fn fixed_decimals(x: f64) -> usize {
    if !(x.is_finite() && x > 0.0) {
        return 2;
    }
    (2 - x.log10().floor() as i64).clamp(2, 9) as usize
}

/// The Markdown report.
pub fn markdown(study: &Study, scene: &str) -> String {
    let b = &study.base;
    let mut s = String::new();
    let _ = writeln!(s, "# Accuracy study: {scene}\n");
    let _ = writeln!(
        s,
        "{}×{} px; base settings: {} spp, max_depth {}, max_volume_events {}, {} wavelengths per path, sky table {}×{}; {} independent seeds per setting (± is the standard error over them).\n",
        study.width,
        study.height,
        b.spp,
        b.max_depth,
        if b.max_volume_events == u32::MAX {
            "unbounded".to_string()
        } else {
            b.max_volume_events.to_string()
        },
        b.wavelengths_per_path,
        b.sky_table.0,
        b.sky_table.1,
        study.repeats
    );
    let rf = &study.reference;
    if rf.spp > 0 {
        let _ = writeln!(
            s,
            "Reference: rendered at {} spp in {} s, its own estimated relative error {:.2e} (errors below about its square, {:.1e} in relMSE, are the reference's noise).\n",
            rf.spp,
            format!("{:.*}", fixed_decimals(rf.seconds), rf.seconds),
            rf.error_estimate,
            rf.error_estimate * rf.error_estimate
        );
    } else {
        let _ = writeln!(s, "Reference: read from an EXR.\n");
    }
    let _ = writeln!(
        s,
        "relMSE = mean (Y − R)² / R̄², RMSE of luminance Y in film units, bias = (Ȳ − R̄)/R̄, efficiency = 1/(relMSE · t) with t the render time (Load and Build excluded); estimate = the renderer's own relative error estimate (`--target-error`'s quantity: per pixel, relative to its 8×8 block's brightness or the image's key, winsorised at the 99th percentile; not √relMSE, which is relative to the image mean and which a few bright pixels can rule).\n"
    );
    let _ = writeln!(
        s,
        "| sweep | value | spp | time s | relMSE | RMSE (Y) | bias | √relMSE | estimate | efficiency 1/s | bad |"
    );
    let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|");
    for r in &study.results {
        let _ = writeln!(
            s,
            "| {} | {}{} | {} | {} | {} | {} | {} | {:.4} | {:.4} | {:.3e} | {} |",
            r.key,
            r.value,
            if r.same_as.is_some() { " †" } else { "" },
            r.spp,
            seconds_pm(r.seconds),
            pm(r.rel_mse),
            pm(r.rmse),
            pm(r.rel_bias),
            r.rel_rmse(),
            r.error_estimate,
            r.efficiency(),
            r.bad_samples
        );
    }
    if study.results.iter().any(|r| r.same_as.is_some()) {
        let _ = writeln!(
            s,
            "\n† the same configuration as an earlier row (the base settings in another sweep): \
             rendered once, so its numbers are that row's."
        );
    }
    let _ = writeln!(s, "\n![error vs time](accuracy.png)\n\n## Images\n");
    let _ = writeln!(s, "Same exposure as the reference for all.\n");
    let _ = writeln!(s, "| setting | image | reference |\n|---|---|---|");
    for r in &study.results {
        let _ =
            writeln!(s, "| {}={} | ![]({}) | ![](reference.png) |", r.key, r.value, image_name(r));
    }
    s
}

/// Write every file of the study into `dir` (created if missing).
pub fn write_study(study: &Study, dir: &Path, scene: &str, tone: ToneMap) -> Result<(), Error> {
    std::fs::create_dir_all(dir)
        .map_err(|source| Error::Output(OutputError::Io { path: dir.to_path_buf(), source }))?;
    let (w, h) = (study.width, study.height);
    // One exposure for every image: the reference's automatic one.
    let scale = exposure_scale(&study.reference.linear, Exposure::Auto);
    let ev = Exposure::Manual(scale.max(f32::MIN_POSITIVE).log2());
    write_exr(&dir.join("reference.exr"), w, h, &study.reference.linear)?;
    write_png(&dir.join("reference.png"), w, h, &develop(&study.reference.linear, ev, tone))?;
    for r in &study.results {
        write_png(&dir.join(image_name(r)), w, h, &develop(&r.image, ev, tone))?;
    }
    write_text(&dir.join("results.csv"), &csv(study))?;
    write_text(&dir.join("report.md"), &markdown(study, scene))?;
    plot_error_vs_time(study, &dir.join("accuracy.png"))?;
    Ok(())
}

fn write_text(path: &Path, text: &str) -> Result<(), Error> {
    crate::film::write_bytes(path, text.as_bytes()).map_err(Error::Output)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accuracy::study::ReferenceImage;
    use crate::accuracy::sweep::SweepKey;

    fn row(value: &str, seconds: (f64, f64), same_as: Option<usize>) -> SettingResult {
        SettingResult {
            key: SweepKey::Spp,
            value: value.into(),
            spp: 4,
            seconds,
            rel_mse: (1.5e-3, 2e-4),
            rmse: (0.01, 0.001),
            rel_bias: (1e-4, 1e-4),
            error_estimate: 0.04,
            bad_samples: 0,
            image: Vec::new(),
            same_as,
        }
    }

    #[test]
    fn report_gives_seconds_in_fixed_point() {
        let study = Study {
            width: 4,
            height: 4,
            base: crate::app::RenderSettings::default(),
            reference: ReferenceImage {
                linear: Vec::new(),
                error_estimate: 0.01,
                spp: 64,
                seconds: 0.000_731,
            },
            repeats: 2,
            results: vec![
                row("1", (0.000_123_4, 0.000_011), None),
                row("4", (12.3456, 0.5), None),
                row("16", (1234.5, 3.0), None),
                row("16", (1234.5, 3.0), Some(2)),
            ],
            renders: 6,
        };
        let md = markdown(&study, "test");
        let times: Vec<String> = md
            .lines()
            .filter(|l| l.starts_with("| spp |"))
            .map(|l| l.split('|').nth(4).unwrap_or_default().trim().to_string())
            .collect();
        assert_eq!(
            times,
            ["0.000123 ± 0.000011", "12.35 ± 0.50", "1234.50 ± 3.00", "1234.50 ± 3.00"],
            "{md}"
        );
        for t in &times {
            assert!(!t.contains("e-") && !t.contains("e+") && !t.contains('e'), "{t}");
        }
        assert!(md.contains("in 0.000731 s"), "reference time in fixed point: {md}");
        assert!(md.contains("| 16 † |"), "the reused row is marked: {md}");
        assert_eq!(seconds_pm((0.5, f64::NAN)), "0.500");
    }
}

//! `brume stats`: summary statistics of an EXR image.

use std::path::PathBuf;

use clap::Args;
use glam::Vec3;

/// Arguments of `brume stats`.
#[derive(Args, Debug)]
pub struct StatsArgs {
    /// A linear EXR written by brume (or any RGB EXR).
    pub image: PathBuf,
    /// Exit non-zero if any pixel is NaN or infinite, or has negative luminance.
    #[arg(long = "require-finite")]
    pub require_finite: bool,
}

/// `brume stats`: summary statistics of an EXR (used by the conformance run).
///
/// Negative *components* with a non-negative luminance are colours outside the Rec.709
/// gamut (a few-wavelength spectral estimate of a saturated colour can land there); they
/// are reported but are not errors. Non-finite values and negative luminance are.
pub fn stats(a: StatsArgs) -> Result<(), brume::Error> {
    let (w, h, px) = brume::film::read_exr(&a.image)?;
    let (mut non_finite, mut negative_luminance, mut out_of_gamut) = (0usize, 0usize, 0usize);
    let (mut sum, mut max, mut min) =
        (Vec3::ZERO, Vec3::splat(f32::NEG_INFINITY), Vec3::splat(f32::INFINITY));
    let mut lum_sum = 0.0f64;
    for p in &px {
        if !p.is_finite() {
            non_finite += 1;
            continue;
        }
        let y = brume::spectral::luminance(*p);
        if y < 0.0 {
            negative_luminance += 1;
        } else if p.min_element() < 0.0 {
            out_of_gamut += 1;
        }
        sum += *p;
        max = max.max(*p);
        min = min.min(*p);
        lum_sum += y as f64;
    }
    let n = (px.len() - non_finite).max(1) as f32;
    println!(
        "{}: {w}x{h}, mean RGB {:?}, mean luminance {:.6e}, min {:?}, max {:?}, non-finite pixels: {non_finite}, negative-luminance pixels: {negative_luminance}, out-of-gamut pixels: {out_of_gamut}",
        a.image.display(),
        (sum / n).to_array(),
        lum_sum / n as f64,
        min.to_array(),
        max.to_array()
    );
    if a.require_finite && (non_finite > 0 || negative_luminance > 0) {
        return Err(brume::Error::Settings(format!(
            "{}: {non_finite} non-finite and {negative_luminance} negative-luminance pixels",
            a.image.display()
        )));
    }
    Ok(())
}

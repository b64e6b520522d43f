//! `brume compare`: mean-luminance ratio and relative RMSE of luminance of two EXRs.

use std::path::PathBuf;

use clap::Args;
use glam::Vec3;

/// Arguments of `brume compare`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// Test image (linear EXR).
    pub a: PathBuf,
    /// Reference image (linear EXR) of the same size.
    pub b: PathBuf,
}

/// Mean-luminance ratio and relative RMSE of luminance between two EXRs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    /// mean Y(a) / mean Y(b).
    pub ratio: f64,
    /// sqrt(mean((Y_a − Y_b)²)) / mean(Y_b), over all pixels.
    pub rel_rmse: f64,
    /// The same over the top half of the image.
    pub rel_rmse_top: f64,
    /// The same over the bottom half.
    pub rel_rmse_bottom: f64,
}

/// Compare two images of equal size (same metrics as `../shared/peers/compare.py`).
pub fn compare_images(w: u32, h: u32, a: &[Vec3], b: &[Vec3]) -> Comparison {
    let lum = |p: &Vec3| brume::spectral::luminance(*p) as f64;
    let rows = |r0: usize, r1: usize| {
        let (s, e) = (r0 * w as usize, r1 * w as usize);
        let mean_b = b[s..e].iter().map(lum).sum::<f64>() / (e - s).max(1) as f64;
        let mse = a[s..e].iter().zip(&b[s..e]).map(|(x, y)| (lum(x) - lum(y)).powi(2)).sum::<f64>()
            / (e - s).max(1) as f64;
        mse.sqrt() / mean_b.max(1e-12)
    };
    let (ma, mb) = (a.iter().map(lum).sum::<f64>(), b.iter().map(lum).sum::<f64>());
    let hh = h as usize / 2;
    Comparison {
        ratio: ma / mb.max(1e-30),
        rel_rmse: rows(0, h as usize),
        rel_rmse_top: rows(0, hh),
        rel_rmse_bottom: rows(hh, h as usize),
    }
}

/// `brume compare`.
pub fn compare(a: CompareArgs) -> Result<(), brume::Error> {
    let (wa, ha, pa) = brume::film::read_exr(&a.a)?;
    let (wb, hb, pb) = brume::film::read_exr(&a.b)?;
    if (wa, ha) != (wb, hb) {
        return Err(brume::Error::Settings(format!(
            "{} is {wa}x{ha} but {} is {wb}x{hb}",
            a.a.display(),
            a.b.display()
        )));
    }
    let c = compare_images(wa, ha, &pa, &pb);
    println!(
        "mean-luminance ratio A/B = {:.4}; relative RMSE of luminance: all {:.4} | top half {:.4} | bottom half {:.4}",
        c.ratio, c.rel_rmse, c.rel_rmse_top, c.rel_rmse_bottom
    );
    Ok(())
}

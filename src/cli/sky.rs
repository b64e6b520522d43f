//! `brume sky`: a sky model written as a lat-long image: a linear EXR or Radiance HDR (an
//! HDRI for other renderers), or a tone-mapped PNG preview, chosen by the output's extension.

use std::path::{Path, PathBuf};

use clap::Args;

/// Arguments of `brume sky`.
#[derive(Args, Debug)]
pub struct SkyArgs {
    /// Sky model: preetham, perez, hosek-wilkie, physical.
    #[arg(long, default_value = "hosek-wilkie")]
    pub model: String,
    /// Turbidity (Preetham [1.7, 10], Hošek–Wilkie [1, 10]; default 3). Physical: sets the
    /// aerosols (default: Bruneton's Earth).
    #[arg(long)]
    pub turbidity: Option<f32>,
    /// Sun elevation above the horizon, degrees.
    #[arg(long = "sun-elevation", default_value_t = 20.0, allow_hyphen_values = true)]
    pub sun_elevation: f32,
    /// Sun azimuth, degrees from +X toward +Z.
    #[arg(long = "sun-azimuth", default_value_t = 0.0, allow_hyphen_values = true)]
    pub sun_azimuth: f32,
    /// Ground albedo (Hošek–Wilkie, physical), [0, 1].
    #[arg(long, default_value_t = 0.3)]
    pub albedo: f32,
    /// Perez sky clearness ε (with --brightness); default: a clear sky.
    #[arg(long)]
    pub clearness: Option<f32>,
    /// Perez sky brightness Δ.
    #[arg(long)]
    pub brightness: Option<f32>,
    /// Leave out the sun disc.
    #[arg(long = "no-sun")]
    pub no_sun: bool,
    /// Image width (the height is half of it).
    #[arg(long, default_value_t = 1024)]
    pub width: u32,
    /// Output lat-long image, by extension: `.exr` (linear float32 OpenEXR), `.hdr` (linear
    /// Radiance RGBE) or `.png` (8-bit sRGB preview: automatic exposure, ACES tone map).
    #[arg(short = 'o', long = "output", default_value = "sky.exr")]
    pub output: PathBuf,
}

/// `brume sky`: write a sky model as a lat-long image (an HDRI for other renderers), in the
/// film's radiance convention, in the format the output's extension names ([`SkyFormat`]). Lat-long convention: +Y up, column u = (i + 0.5)/W → azimuth
/// 2πu from +X toward +Z, row 0 at the top, θ = πv from +Y.
pub fn sky(a: SkyArgs) -> Result<(), brume::Error> {
    use brume::sky::{PerezInput, SkyModelKind, SkyParams, render_latlong};
    let bad = brume::Error::Settings;
    // Checked first: a wrong extension fails before any work.
    let format = SkyFormat::from_path(&a.output).map_err(bad)?;
    let model = match a.model.as_str() {
        "preetham" => SkyModelKind::Preetham,
        "hosek-wilkie" | "hosek" => SkyModelKind::HosekWilkie,
        "perez" => SkyModelKind::Perez(PerezInput::ClearnessBrightness {
            epsilon: a.clearness.unwrap_or(6.2),
            delta: a.brightness.unwrap_or(0.12),
        }),
        "physical" => SkyModelKind::Physical { turbidity: a.turbidity },
        other => {
            return Err(bad(format!(
                "--model: unknown sky model '{other}' (preetham, perez, hosek-wilkie, physical)"
            )));
        }
    };
    let turbidity = a.turbidity.unwrap_or(3.0);
    if !(turbidity > 0.0 && turbidity.is_finite()) {
        return Err(bad(format!("--turbidity must be > 0, got {turbidity}")));
    }
    if !(0.0..=1.0).contains(&a.albedo) {
        return Err(bad(format!("--albedo must be in [0, 1], got {}", a.albedo)));
    }
    if !(-90.0..=90.0).contains(&a.sun_elevation) {
        return Err(bad(format!(
            "--sun-elevation must be in [-90, 90] degrees, got {}",
            a.sun_elevation
        )));
    }
    if !(2..=16384).contains(&a.width) {
        return Err(bad(format!("--width must be in 2..=16384, got {}", a.width)));
    }
    let params = SkyParams {
        model,
        turbidity,
        ground_albedo: a.albedo,
        sun_elevation_deg: a.sun_elevation,
        sun_azimuth_deg: a.sun_azimuth,
        ..SkyParams::default()
    };
    let (model, sun) = params.build();
    if model.clamped() {
        eprintln!(
            "warning: sky parameters outside the {} model's valid range were clamped",
            model.name()
        );
    }
    // The lat-long image is 2:1, so the width is made even.
    let w = a.width & !1;
    let image = render_latlong(&model, if a.no_sun { None } else { Some(&sun) }, w);
    write_sky(&a.output, format, w, w / 2, &image)
}

/// The image formats `brume sky` writes, from the output path's extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SkyFormat {
    /// `.exr`: linear float32 RGB OpenEXR.
    Exr,
    /// `.hdr`: linear Radiance RGBE.
    Hdr,
    /// `.png`: 8-bit sRGB, automatic exposure and the ACES tone map (a preview).
    Png,
}

impl SkyFormat {
    /// The format for `path`'s extension (case-insensitive), or a message naming the
    /// extension and the ones that are written.
    pub fn from_path(path: &Path) -> Result<Self, String> {
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
        match ext.as_deref() {
            Some("exr") => Ok(Self::Exr),
            Some("hdr") => Ok(Self::Hdr),
            Some("png") => Ok(Self::Png),
            Some(other) => Err(format!(
                "{}: cannot write a '.{other}' image: brume sky writes .exr (linear OpenEXR), \
                 .hdr (linear Radiance HDR) or .png (tone-mapped preview)",
                path.display()
            )),
            None => Err(format!(
                "{}: no file extension: brume sky writes .exr (linear OpenEXR), .hdr (linear \
                 Radiance HDR) or .png (tone-mapped preview)",
                path.display()
            )),
        }
    }
}

/// Write the lat-long `image` (linear Rec. 709, row 0 at the top) to `path` as `format`,
/// atomically (nothing is left at `path` on failure).
fn write_sky(
    path: &Path,
    format: SkyFormat,
    w: u32,
    h: u32,
    image: &[glam::Vec3],
) -> Result<(), brume::Error> {
    use brume::film::{Exposure, ToneMap, develop, write_bytes, write_exr, write_png};
    match format {
        SkyFormat::Exr => write_exr(path, w, h, image)?,
        SkyFormat::Png => write_png(path, w, h, &develop(image, Exposure::Auto, ToneMap::Aces))?,
        SkyFormat::Hdr => {
            let pixels: Vec<image::Rgb<f32>> = image
                .iter()
                .map(|c| image::Rgb([c.x.max(0.0), c.y.max(0.0), c.z.max(0.0)]))
                .collect();
            let mut bytes = Vec::new();
            image::codecs::hdr::HdrEncoder::new(&mut bytes)
                .encode(&pixels, w as usize, h as usize)
                .map_err(|e| {
                    brume::Error::Settings(format!("{}: HDR encoding failed: {e}", path.display()))
                })?;
            write_bytes(path, &bytes)?;
        }
    }
    Ok(())
}

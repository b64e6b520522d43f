//! `brume accuracy`: error against a reference for swept settings.

use std::path::PathBuf;

use clap::Args;

use super::load::load;
use super::settings::{camera_override, settings_for};

/// Arguments of `brume accuracy`.
#[derive(Args, Debug)]
pub struct AccuracyArgs {
    /// Scene: a .toml scene file, or a .gltf, .glb or .obj asset.
    pub scene: PathBuf,
    /// Output folder (results.csv, report.md, accuracy.png and the images).
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
    /// Reference image (linear EXR of the study's size) instead of rendering one.
    #[arg(long, conflicts_with = "reference_spp")]
    pub reference: Option<PathBuf>,
    /// Samples per pixel of the rendered reference (default: 16 × the largest swept spp,
    /// at least 1024).
    #[arg(long = "reference-spp")]
    pub reference_spp: Option<u32>,
    /// A sweep, `KEY=V1,V2,…`; may be given more than once. Keys: spp, max_depth,
    /// max_volume_events (a number or inf), wavelengths (1 or 4), sky_table (WxH),
    /// sky (as --sky; separate values with `;` if one has commas). Default: spp=1,4,16,64
    /// and max_depth=1,2,4,16.
    #[arg(long = "sweep")]
    pub sweep: Vec<String>,
    /// Image width, px (default 160).
    #[arg(long)]
    pub width: Option<u32>,
    /// Image height, px (default: width × 9/16).
    #[arg(long)]
    pub height: Option<u32>,
    /// Base samples per pixel for the sweeps of other keys (default 16).
    #[arg(long)]
    pub spp: Option<u32>,
    /// Independent seeds per setting (standard errors come from their spread), ≥ 1.
    #[arg(long, default_value_t = 3)]
    pub repeats: u32,
    /// Worker threads (0 = all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Base seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// No progress lines.
    #[arg(short, long)]
    pub quiet: bool,
}

/// `brume accuracy`.
pub fn accuracy(a: AccuracyArgs) -> Result<(), brume::Error> {
    use brume::accuracy::{Reference, StudyBase, Sweep, SweepKey, run_study, write_study};
    let bad = brume::Error::Settings;
    let sweep_texts: Vec<String> = if a.sweep.is_empty() {
        vec!["spp=1,4,16,64".into(), "max_depth=1,2,4,16".into()]
    } else {
        a.sweep.clone()
    };
    let sweeps: Vec<Sweep> =
        sweep_texts.iter().map(|s| s.parse::<Sweep>()).collect::<Result<_, _>>().map_err(bad)?;
    if a.repeats == 0 {
        return Err(bad("--repeats must be at least 1".into()));
    }
    let prepared = load(&a.scene)?;
    let mut settings = settings_for(&prepared, None)?;
    settings.width = a.width.unwrap_or(160);
    settings.height =
        a.height.unwrap_or(((settings.width as f32 * 9.0 / 16.0).round() as u32).max(1));
    settings.spp = a.spp.unwrap_or(16);
    if let Some(t) = a.threads {
        settings.threads = t;
    }
    if let Some(s) = a.seed {
        settings.seed = s;
    }
    settings.validate().map_err(bad)?;
    let max_spp = sweeps
        .iter()
        .filter(|s| s.key == SweepKey::Spp)
        .flat_map(|s| s.values.iter().filter_map(|v| v.parse::<u32>().ok()))
        .chain([settings.spp])
        .max()
        .unwrap_or(settings.spp);
    let reference = match &a.reference {
        Some(p) => Reference::File(p.clone()),
        None => Reference::Render {
            spp: a.reference_spp.unwrap_or_else(|| max_spp.saturating_mul(16).max(1024)),
        },
    };
    let tone = settings.tone_map;
    let camera = camera_override(&prepared);
    let base = StudyBase { scene: prepared.loaded, settings, camera, fit_media: Vec::new() };
    let quiet = a.quiet;
    let study = run_study(&base, &reference, &sweeps, a.repeats, |line| {
        if !quiet {
            eprintln!("rendering {line}");
        }
    })?;
    write_study(&study, &a.output, &a.scene.display().to_string(), tone)?;
    if !quiet {
        println!("{}", brume::accuracy::csv(&study));
        eprintln!("wrote {}/{{results.csv, report.md, accuracy.png}}", a.output.display());
    }
    Ok(())
}

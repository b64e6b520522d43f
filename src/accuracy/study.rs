//! Running the study: the reference, then every value of every sweep, `repeats` times
//! with independent seeds.

use std::path::PathBuf;

use glam::Vec3;

use super::metrics::{Metrics, luminance_image, mean_and_se, metrics};
use super::sweep::{Sweep, SweepKey};
use crate::Error;
use crate::app::{CameraOverride, FilmBuffer, FitMediaToScene, RenderSettings, Renderer};
use crate::camera::Camera;
use crate::scene::LoadedScene;

/// The scene and base settings every render of the study starts from.
#[derive(Debug, Clone)]
pub struct StudyBase {
    /// The loaded scene.
    pub scene: LoadedScene,
    /// Base settings (size, spp, depth, ...); each sweep value overrides one of them.
    pub settings: RenderSettings,
    /// A camera that overrides the scene's (a scene file's `[camera]`).
    pub camera: Option<Camera>,
    /// Indices of unbounded media to fit around the scene (as `--fog` does).
    pub fit_media: Vec<usize>,
}

/// Where the reference comes from.
#[derive(Debug, Clone)]
pub enum Reference {
    /// Render it with the base settings at this many samples per pixel.
    Render {
        /// Samples per pixel.
        spp: u32,
    },
    /// A linear EXR of the study's size.
    File(PathBuf),
    /// An image already in memory (linear Rec. 709, the study's size; e.g. an earlier
    /// study's reference).
    Image(Vec<Vec3>),
}

/// The reference image used.
#[derive(Debug, Clone)]
pub struct ReferenceImage {
    /// Linear Rec. 709, row-major.
    pub linear: Vec<Vec3>,
    /// Its own relative error estimate (rendered references; NaN for a file).
    pub error_estimate: f64,
    /// Samples per pixel (0 for a file).
    pub spp: u32,
    /// Render time, s (0 for a file).
    pub seconds: f64,
}

/// The result of one setting (one value of one sweep), over the repeats.
#[derive(Debug, Clone)]
pub struct SettingResult {
    /// The swept key.
    pub key: SweepKey,
    /// Its value.
    pub value: String,
    /// Samples per pixel rendered.
    pub spp: u32,
    /// Render-stage seconds: mean and standard error over the repeats.
    pub seconds: (f64, f64),
    /// Relative MSE: mean and standard error.
    pub rel_mse: (f64, f64),
    /// RMSE of luminance (film units): mean and standard error.
    pub rmse: (f64, f64),
    /// Relative mean bias: mean and standard error.
    pub rel_bias: (f64, f64),
    /// The renderer's own relative error estimate (mean over repeats).
    pub error_estimate: f64,
    /// Rejected samples, summed over the repeats.
    pub bad_samples: u64,
    /// The first repeat's image (linear Rec. 709).
    pub image: Vec<Vec3>,
    /// Index (in [`Study::results`]) of an earlier setting with the same configuration
    /// whose renders this one reuses, e.g. the base settings swept by several keys; `None`
    /// when this setting was rendered itself.
    pub same_as: Option<usize>,
}

impl SettingResult {
    /// Efficiency `1 / (relMSE · t)`, s⁻¹ (from the means).
    pub fn efficiency(&self) -> f64 {
        1.0 / (self.rel_mse.0 * self.seconds.0)
    }

    /// Relative RMSE `sqrt(relMSE)`.
    pub fn rel_rmse(&self) -> f64 {
        self.rel_mse.0.sqrt()
    }
}

/// A finished study.
#[derive(Debug, Clone)]
pub struct Study {
    /// Image width, px.
    pub width: u32,
    /// Image height, px.
    pub height: u32,
    /// The base settings.
    pub base: RenderSettings,
    /// The reference.
    pub reference: ReferenceImage,
    /// Independent renders per setting.
    pub repeats: u32,
    /// Results, in sweep order.
    pub results: Vec<SettingResult>,
    /// Renders made for the results (the reference not counted): `repeats` per distinct
    /// configuration, since a configuration that several sweeps share is rendered once.
    pub renders: u32,
}

/// One render of `scene` with `settings`: (linear image, Render-stage seconds, error
/// estimate, bad samples).
fn render_once(
    base: &StudyBase,
    scene: LoadedScene,
    settings: RenderSettings,
) -> Result<(Vec<Vec3>, f64, f64, u64), Error> {
    let mut r = Renderer::new(RenderSettings { png: None, exr: None, ..settings });
    if let Some(c) = &base.camera {
        r.world_mut().insert_resource(CameraOverride(c.clone()));
    }
    if !base.fit_media.is_empty() {
        r.world_mut().insert_resource(FitMediaToScene(base.fit_media.clone()));
    }
    r.set_scene(scene);
    let stats = r.run()?;
    let film = &r.world().resource::<FilmBuffer>().0;
    Ok((film.to_linear_srgb(), stats.render_seconds, stats.error_estimate, stats.bad_samples))
}

/// Seed of repeat `r` of a study render: distinct from the reference's and from each other,
/// so every error estimate is independent of the reference's noise and of the other repeats.
fn repeat_seed(base: u64, r: u32) -> u64 {
    base.wrapping_add(1 + r as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
}

/// Run the study. `progress` receives a line before each render.
pub fn run_study(
    base: &StudyBase,
    reference: &Reference,
    sweeps: &[Sweep],
    repeats: u32,
    mut progress: impl FnMut(&str),
) -> Result<Study, Error> {
    let (w, h) = (base.settings.width, base.settings.height);
    let repeats = repeats.max(1);
    let reference = match reference {
        Reference::Render { spp } => {
            progress(&format!("reference: {spp} spp"));
            let settings = RenderSettings { spp: *spp, ..base.settings.clone() };
            let (linear, seconds, error_estimate, _) =
                render_once(base, base.scene.clone(), settings)?;
            ReferenceImage { linear, error_estimate, spp: *spp, seconds }
        }
        Reference::File(path) => {
            let (rw, rh, linear) = crate::film::read_exr(path)?;
            if (rw, rh) != (w, h) {
                return Err(Error::Settings(format!(
                    "{}: the reference is {rw}x{rh} but the study renders {w}x{h} (give --width {rw} --height {rh})",
                    path.display()
                )));
            }
            if linear.iter().any(|c| !c.is_finite()) {
                return Err(Error::Settings(format!(
                    "{}: the reference has non-finite pixels",
                    path.display()
                )));
            }
            ReferenceImage { linear, error_estimate: f64::NAN, spp: 0, seconds: 0.0 }
        }
        Reference::Image(linear) => {
            if linear.len() != w as usize * h as usize {
                return Err(Error::Settings(format!(
                    "the reference image has {} pixels, the study renders {w}x{h}",
                    linear.len()
                )));
            }
            ReferenceImage {
                linear: linear.clone(),
                error_estimate: f64::NAN,
                spp: 0,
                seconds: 0.0,
            }
        }
    };
    let ref_y = luminance_image(&reference.linear);
    let mut results: Vec<SettingResult> = Vec::new();
    // Configurations rendered so far (fingerprint, index of their result).
    let mut rendered: Vec<(String, usize)> = Vec::new();
    let mut renders = 0;
    for sweep in sweeps {
        for value in &sweep.values {
            let mut settings = base.settings.clone();
            let mut scene = base.scene.clone();
            sweep.key.apply(value, &mut settings, &mut scene).map_err(Error::Settings)?;
            let print = configuration(&settings, &scene);
            if let Some(&(_, i)) = rendered.iter().find(|(p, _)| *p == print) {
                // Same configuration (typically the base settings in a second sweep): the
                // same renders, so timing noise cannot give it two efficiencies.
                let first = &results[i];
                progress(&format!(
                    "{}={value}: same configuration as {}={}, not rendered again",
                    sweep.key, first.key, first.value
                ));
                let again = SettingResult {
                    key: sweep.key,
                    value: value.clone(),
                    same_as: Some(i),
                    ..first.clone()
                };
                results.push(again);
                continue;
            }
            rendered.push((print, results.len()));
            renders += repeats;
            let (mut secs, mut ms, mut estimates) = (Vec::new(), Vec::<Metrics>::new(), Vec::new());
            let mut bad = 0;
            let mut image = Vec::new();
            for r in 0..repeats {
                progress(&format!("{}={value} (repeat {}/{repeats})", sweep.key, r + 1));
                let s =
                    RenderSettings { seed: repeat_seed(base.settings.seed, r), ..settings.clone() };
                let (linear, t, e, b) = render_once(base, scene.clone(), s)?;
                ms.push(metrics(&luminance_image(&linear), &ref_y));
                secs.push(t);
                estimates.push(e);
                bad += b;
                if r == 0 {
                    image = linear;
                }
            }
            let pick = |f: fn(&Metrics) -> f64| mean_and_se(&ms.iter().map(f).collect::<Vec<_>>());
            results.push(SettingResult {
                key: sweep.key,
                value: value.clone(),
                spp: settings.spp,
                seconds: mean_and_se(&secs),
                rel_mse: pick(|m| m.rel_mse),
                rmse: pick(|m| m.rmse),
                rel_bias: pick(|m| m.rel_bias),
                error_estimate: estimates.iter().sum::<f64>() / estimates.len() as f64,
                bad_samples: bad,
                image,
                same_as: None,
            });
        }
    }
    Ok(Study {
        width: w,
        height: h,
        base: base.settings.clone(),
        reference,
        repeats,
        results,
        renders,
    })
}

/// What a sweep value can change ([`SweepKey::apply`]: the settings and the sky), as text:
/// two settings with equal fingerprints render the same images. `Debug` prints floats
/// exactly (shortest round-trip form), so equal text means equal values.
fn configuration(settings: &RenderSettings, scene: &LoadedScene) -> String {
    format!("{settings:?}\n{:?}\n{:?}", scene.sky, scene.sun)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::{SkyDesc, SkyModelDesc};

    #[test]
    fn the_base_configuration_is_rendered_once() {
        // A uniform sky alone: every pixel sees it, so the renders are tiny and non-black.
        let scene = LoadedScene {
            sky: Some(SkyDesc {
                model: SkyModelDesc::Uniform([0.5, 0.5, 0.5]),
                turbidity: None,
                ground_albedo: None,
            }),
            ..Default::default()
        };
        let settings =
            RenderSettings { width: 4, height: 4, spp: 4, max_depth: 8, ..Default::default() };
        let base = StudyBase { scene, settings, camera: None, fit_media: Vec::new() };
        let sweeps: Vec<Sweep> = ["spp=1,4", "max_depth=2,8", "light_sampler=bvh,power"]
            .iter()
            .map(|s| s.parse().expect("sweep parses"))
            .collect();
        let mut lines = Vec::new();
        let study = run_study(&base, &Reference::Render { spp: 8 }, &sweeps, 2, |l| {
            lines.push(l.to_string())
        })
        .expect("study runs");
        assert_eq!(study.results.len(), 6, "six settings");
        // spp=4, max_depth=8 and light_sampler=bvh are all the base: 4 distinct
        // configurations, two repeats each.
        assert_eq!(study.renders, 8, "renders: {lines:?}");
        let renders = lines.iter().filter(|l| l.contains("repeat")).count();
        assert_eq!(renders, 8, "progress lines of renders: {lines:?}");
        let at = |k: SweepKey, v: &str| {
            study.results.iter().position(|r| r.key == k && r.value == v).expect("row")
        };
        let first = at(SweepKey::Spp, "4");
        let rows = [first, at(SweepKey::MaxDepth, "8"), at(SweepKey::LightSampler, "bvh")];
        assert_eq!(study.results[first].same_as, None, "rendered the first time");
        for &i in &rows[1..] {
            let (a, b) = (&study.results[first], &study.results[i]);
            assert_eq!(b.same_as, Some(first), "reuses the first base row");
            assert_eq!(b.seconds.0.to_bits(), a.seconds.0.to_bits(), "one time for the base");
            assert_eq!(b.efficiency().to_bits(), a.efficiency().to_bits(), "one efficiency");
            assert_eq!(b.image, a.image, "the same image");
        }
        assert_eq!(study.results[at(SweepKey::Spp, "1")].same_as, None, "others rendered");
    }
}

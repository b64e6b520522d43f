//! One render helper for tests: a scene, settings, an optional camera and background in;
//! the developed image, the film's linear radiance, the stats and the build notes out.
//! [`Rendered::pixel_hash`] fingerprints the pixels for bit-identity tests.

use std::path::Path;

use glam::Vec3;

use crate::app::{
    Background, BuildNotes, CameraOverride, DevelopedImage, FilmBuffer, RenderSettings,
    RenderStats, Renderer, StopReason,
};
use crate::camera::Camera;
use crate::scene::LoadedScene;

/// A render to run: the settings plus what tests usually override.
#[derive(Clone, Debug)]
pub struct TestRender {
    /// Render settings (size, spp, seed, depth...).
    pub settings: RenderSettings,
    /// Camera replacing the scene's (none: the scene's camera or the default framing).
    pub camera: Option<Camera>,
    /// Constant background radiance replacing the sky (none: the scene's sky).
    pub background: Option<Vec3>,
}

/// What a render produced.
#[derive(Clone, Debug)]
pub struct Rendered {
    /// The developed image (linear radiance after exposure, and the 8-bit display image).
    pub image: DevelopedImage,
    /// The film's linear Rec.709 radiance before exposure (`Film::to_linear_srgb`).
    pub film_linear: Vec<Vec3>,
    /// The stats `Renderer::run` reports.
    pub stats: RenderStats,
    /// The Build stage's notes (defaults it applied, warnings).
    pub notes: Vec<String>,
}

impl TestRender {
    /// A render with these settings, the scene's camera and sky.
    pub fn new(settings: RenderSettings) -> Self {
        Self { settings, camera: None, background: None }
    }

    /// Replace the scene's camera.
    pub fn camera(mut self, camera: Camera) -> Self {
        self.camera = Some(camera);
        self
    }

    /// Replace the sky by a constant background.
    pub fn background(mut self, rgb: Vec3) -> Self {
        self.background = Some(rgb);
        self
    }

    /// A scene file (`.toml`) loaded for a test: its scene, and a render with its
    /// `[render]` size, spp, depths, seed and background (each falling back to
    /// `defaults`) and its `[camera]` (look-at and field of view). The other
    /// keys the CLI maps (projection, aperture, exposure, tone map) are not applied.
    #[track_caller]
    pub fn from_scene_file(path: &Path, defaults: RenderSettings) -> (LoadedScene, Self) {
        let (file, scene) = crate::scene::load_scene_file(path)
            .unwrap_or_else(|e| panic!("{} does not load: {e}", path.display()));
        let r = &file.render;
        let d = defaults;
        let settings = RenderSettings {
            width: r.width.unwrap_or(d.width),
            height: r.height.unwrap_or(d.height),
            spp: r.spp.unwrap_or(d.spp),
            max_depth: r.max_depth.unwrap_or(d.max_depth),
            max_volume_events: r.max_volume_events.unwrap_or(d.max_volume_events),
            seed: r.seed.unwrap_or(d.seed),
            background: r.background.or(d.background),
            ..d
        };
        let camera = file.camera.as_ref().map(|c| {
            Camera::look_at(
                Vec3::from(c.position),
                Vec3::from(c.look_at),
                c.up.map(Vec3::from).unwrap_or(Vec3::Y),
                c.yfov_deg.unwrap_or(40.0).to_radians(),
            )
        });
        (scene, Self { settings, camera, background: None })
    }

    /// A renderer set up with the overrides and `scene`, not yet run.
    pub fn renderer(&self, scene: LoadedScene) -> Renderer {
        let mut r = Renderer::new(self.settings.clone());
        if let Some(c) = &self.camera {
            r.world_mut().insert_resource(CameraOverride(c.clone()));
        }
        if let Some(b) = self.background {
            r.world_mut().insert_resource(Background(b));
        }
        r.set_scene(scene);
        r
    }

    /// Render `scene` with the whole pipeline (`Renderer::run`); panics on a pipeline error.
    #[track_caller]
    pub fn run(&self, scene: LoadedScene) -> Rendered {
        let mut r = self.renderer(scene);
        let stats = r.run().unwrap_or_else(|e| panic!("render failed: {e}"));
        collect(&r, stats)
    }

    /// Render `scene`, calling `after_build` between Build and the first pass (to inspect
    /// what Build made, or replace a resource). All passes run: the stop reason is
    /// [`StopReason::Samples`].
    #[track_caller]
    pub fn run_with(
        &self,
        scene: LoadedScene,
        after_build: impl FnOnce(&mut Renderer),
    ) -> Rendered {
        let mut r = self.renderer(scene);
        r.prepare().unwrap_or_else(|e| panic!("prepare failed: {e}"));
        after_build(&mut r);
        let start = std::time::Instant::now();
        while r.render_pass().unwrap_or_else(|e| panic!("pass failed: {e}")) {}
        let render_seconds = start.elapsed().as_secs_f64();
        r.finish().unwrap_or_else(|e| panic!("finish failed: {e}"));
        let progress = *r.world().resource::<crate::app::RenderProgress>();
        let film = &r.world().resource::<FilmBuffer>().0;
        let stats = RenderStats {
            samples_per_pixel: progress.samples_done,
            rays: progress.rays,
            render_seconds,
            bad_samples: film.bad_samples(),
            error_estimate: film.relative_error_estimate(),
            stop: StopReason::Samples,
        };
        collect(&r, stats)
    }
}

/// An `after_build` for [`TestRender::run_with`]: replaces the light set Build made by an
/// empty one, so next-event estimation finds nothing and emitters are reached by BSDF
/// sampling alone (the reference an NEE + MIS render must agree with).
pub fn without_lights(r: &mut Renderer) {
    let geometry = crate::accel::SceneGeometry::default();
    let materials =
        crate::material::MaterialTable::new(vec![], vec![], crate::material::EmissiveUnits::Nits);
    let empty = crate::lights::LightSet::build(&[], &geometry, &materials, None, None);
    r.world_mut().insert_resource(crate::app::Lights(empty));
}

/// Renders `scene` through `camera` twice, for the NEE-versus-BSDF-only test of an
/// emitter: with the light set Build made (next-event estimation and MIS; `check` inspects
/// the prepared renderer first, e.g. that the emitter is a light), then [`without_lights`]
/// (BSDF sampling alone). `settings(nee)` gives each render's settings (use different
/// seeds, so the pixels are independent). Returns the two images' pixel luminances.
#[track_caller]
pub fn nee_and_bsdf_only(
    scene: &LoadedScene,
    camera: &Camera,
    settings: impl Fn(bool) -> RenderSettings,
    check: impl FnOnce(&Renderer),
) -> (Vec<f64>, Vec<f64>) {
    let nee = TestRender::new(settings(true)).camera(camera.clone());
    let bsdf_only = TestRender::new(settings(false)).camera(camera.clone());
    (
        nee.run_with(scene.clone(), |r| check(r)).luminances(),
        bsdf_only.run_with(scene.clone(), without_lights).luminances(),
    )
}

fn collect(r: &Renderer, stats: RenderStats) -> Rendered {
    let w = r.world();
    Rendered {
        image: w.resource::<DevelopedImage>().clone(),
        film_linear: w.resource::<FilmBuffer>().0.to_linear_srgb(),
        stats,
        notes: w.get_resource::<BuildNotes>().map(|n| n.0.clone()).unwrap_or_default(),
    }
}

impl Rendered {
    /// Luminance of every developed pixel.
    pub fn luminances(&self) -> Vec<f64> {
        super::moments::luminances(&self.image.linear)
    }

    /// 64-bit FNV-1a hash of the image size, the developed linear pixels' f32 bits (what
    /// the EXR holds) and the display bytes (what the PNG holds). Equal hashes mean
    /// bit-identical images; it is computed in memory, since EXR files differ run to run
    /// (tiled chunk order) even when their pixels do not.
    pub fn pixel_hash(&self) -> u64 {
        let mut h = Fnv1a::default();
        h.write(&self.image.width.to_le_bytes());
        h.write(&self.image.height.to_le_bytes());
        for p in &self.image.linear {
            for c in p.to_array() {
                h.write(&c.to_bits().to_le_bytes());
            }
        }
        for p in &self.image.display {
            h.write(p);
        }
        h.0
    }
}

/// FNV-1a, 64 bit (Fowler, Noll, Vo): tiny, stable across platforms and Rust versions,
/// unlike `std`'s `DefaultHasher`.
struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_the_reference_vectors() {
        // Published FNV-1a 64 test vectors: "" and "a".
        assert_eq!(Fnv1a::default().0, 0xcbf2_9ce4_8422_2325);
        let mut h = Fnv1a::default();
        h.write(b"a");
        assert_eq!(h.0, 0xaf63_dc4c_8601_ec8c);
    }
}

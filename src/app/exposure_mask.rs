//! The mask automatic exposure is measured over: pixels whose camera ray hits a surface.
//!
//! Pixels that see the background, the sky or the sun disc are left out, so a bright sky
//! (or a black void) does not set the exposure of the asset in front of it; so are pixels
//! that see the shadow catcher (`--ground shadow-catcher`), which shows what is behind it. The mask is
//! made for scenes that get the default look ([`super::DefaultLook`]: the default sky or an
//! added ground); other scenes meter the whole frame as they always have, so their images
//! do not change. One pinhole
//! ray through each pixel centre decides (a pixel half on an edge goes with its centre).
//! An image that is (almost) all background falls back to every pixel (see
//! [`crate::film::MIN_MASKED_FRACTION`]).

use bevy_ecs::prelude::*;
use glam::Vec2;
use rayon::prelude::*;

use super::components::{ActiveCamera, Geometry, Materials};
use super::pool::WorkerPool;
use super::settings::RenderSettings;

/// One entry per pixel (row-major, as [`DevelopedImage::linear`](super::DevelopedImage)):
/// `true` where the pixel centre's camera ray hits a surface. Automatic exposure only
/// counts those pixels.
#[derive(Resource, Debug, Clone, Default, PartialEq)]
pub struct ExposureMask(pub Vec<bool>);

/// Develop (before tone mapping): trace the pixel-centre rays and store [`ExposureMask`].
pub fn exposure_mask_system(
    mut commands: Commands,
    geometry: Option<Res<Geometry>>,
    camera: Option<Res<ActiveCamera>>,
    settings: Res<RenderSettings>,
    pool: Option<Res<WorkerPool>>,
    look: Option<Res<super::DefaultLook>>,
    materials: Option<Res<Materials>>,
) {
    if look.is_none() {
        return;
    }
    let (Some(geometry), Some(camera)) = (geometry, camera) else { return };
    let (w, h) = (settings.width, settings.height);
    let mut cam = camera.0.clone();
    cam.lens = None;
    let g = &geometry.0;
    let catcher = |hit: &crate::accel::SurfaceHit| {
        materials.as_ref().is_some_and(|m| m.0.is_shadow_catcher(g.hit_material(hit)))
    };
    let row = |y: u32| -> Vec<bool> {
        (0..w)
            .map(|x| {
                let ray = cam.generate_ray(Vec2::new(x as f32 + 0.5, y as f32 + 0.5), w, h);
                g.intersect(&ray)
                    .is_some_and(|hit| hit.t.is_finite() && hit.t > 0.0 && !catcher(&hit))
            })
            .collect()
    };
    let trace = || (0..h).into_par_iter().flat_map_iter(row).collect::<Vec<bool>>();
    let mask = match pool {
        Some(p) => p.0.install(trace),
        None => trace(),
    };
    commands.insert_resource(ExposureMask(mask));
}

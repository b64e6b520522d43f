//! Develop and Output: film → linear Rec.709 → metered, tone-mapped display image → files.

use bevy_ecs::prelude::*;

use super::super::components::*;
use super::super::exposure_mask::ExposureMask;
use super::super::settings::RenderSettings;
use crate::film::{develop_with_scale, exposure_scale_masked, write_exr, write_png};

/// Develop: film → linear Rec.709.
pub fn resolve_film(mut commands: Commands, film: Res<FilmBuffer>) {
    commands.insert_resource(DevelopedImage {
        width: film.0.width(),
        height: film.0.height(),
        linear: film.0.to_linear_srgb(),
        display: Vec::new(),
        exposure_scale: 1.0,
    });
}

/// Develop (exposure set): meter the exposure on the resolved image, before
/// post-processing. Automatic exposure (and `--exposure`'s offset from it) is measured over
/// the pixels of [`ExposureMask`] (surfaces, not background or sky) when it is present
/// (scenes with the default look), else over the whole frame.
pub fn meter_exposure(
    mut image: ResMut<DevelopedImage>,
    settings: Res<RenderSettings>,
    mask: Option<Res<ExposureMask>>,
) {
    let mask = mask.as_ref().map(|m| m.0.as_slice());
    image.exposure_scale = exposure_scale_masked(&image.linear, mask, settings.exposure);
}

/// Develop: tone map and OETF with the metered exposure.
pub fn tone_map_image(mut image: ResMut<DevelopedImage>, settings: Res<RenderSettings>) {
    image.display = develop_with_scale(&image.linear, image.exposure_scale, settings.tone_map);
}

/// Output: write the EXR and the PNG (each atomically). The stage's error is
/// [`OutputError`](crate::io::OutputError) (it names the file).
pub fn write_outputs(image: Res<DevelopedImage>, settings: Res<RenderSettings>) -> Result {
    if let Some(p) = &settings.exr {
        write_exr(p, image.width, image.height, &image.linear)?;
    }
    if let Some(p) = &settings.png {
        write_png(p, image.width, image.height, &image.display)?;
    }
    Ok(())
}

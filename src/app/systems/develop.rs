//! Develop and Output: film → linear Rec.709 → metered, tone-mapped display image → files.

use bevy_ecs::prelude::*;

use super::super::components::*;
use super::super::effects::Effects;
use super::super::exposure_mask::ExposureMask;
use super::super::settings::RenderSettings;
use crate::film::{
    develop_with_scale, exposure_scale_masked, unpremultiply, with_alpha8, write_exr,
    write_exr_rgba, write_png, write_png_rgba,
};

/// Develop: film → linear Rec.709 (premultiplied by coverage, with the coverage kept in
/// [`DevelopedImage::alpha`], when [`Effects::transparent`]).
pub fn resolve_film(mut commands: Commands, film: Res<FilmBuffer>, effects: Option<Res<Effects>>) {
    let transparent = effects.is_some_and(|e| e.transparent);
    commands.insert_resource(DevelopedImage {
        width: film.0.width(),
        height: film.0.height(),
        linear: film.0.to_linear_srgb(),
        alpha: if transparent { film.0.alpha() } else { Vec::new() },
        display: Vec::new(),
        exposure_scale: 1.0,
    });
}

/// Least coverage of a pixel metered by automatic exposure on a transparent film: the
/// pixels mostly covered by a surface (half-covered edges go with the majority).
const METER_MIN_ALPHA: f32 = 0.5;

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
    if image.alpha.is_empty() {
        image.exposure_scale = exposure_scale_masked(&image.linear, mask, settings.exposure);
        return;
    }
    // Transparent film: meter the straight colour of the covered pixels (the transparent
    // background, colour 0, would otherwise count as black surfaces).
    let straight = unpremultiply(&image.linear, &image.alpha);
    let covered: Vec<bool> = (0..straight.len())
        .map(|i| image.alpha[i] >= METER_MIN_ALPHA && mask.is_none_or(|m| m.get(i) == Some(&true)))
        .collect();
    image.exposure_scale = exposure_scale_masked(&straight, Some(&covered), settings.exposure);
}

/// Develop: tone map and OETF with the metered exposure (of the straight colour, on a
/// transparent film: the PNG stores straight alpha).
pub fn tone_map_image(mut image: ResMut<DevelopedImage>, settings: Res<RenderSettings>) {
    image.display = if image.alpha.is_empty() {
        develop_with_scale(&image.linear, image.exposure_scale, settings.tone_map)
    } else {
        let straight = unpremultiply(&image.linear, &image.alpha);
        develop_with_scale(&straight, image.exposure_scale, settings.tone_map)
    };
}

/// Output: write the EXR and the PNG (each atomically): RGB, or RGBA on a transparent
/// film (the EXR premultiplied, the PNG straight alpha). The stage's error is
/// [`OutputError`](crate::io::OutputError) (it names the file).
pub fn write_outputs(image: Res<DevelopedImage>, settings: Res<RenderSettings>) -> Result {
    let (w, h) = (image.width, image.height);
    let rgba = !image.alpha.is_empty();
    if let Some(p) = &settings.exr {
        if rgba {
            write_exr_rgba(p, w, h, &image.linear, &image.alpha)?;
        } else {
            write_exr(p, w, h, &image.linear)?;
        }
    }
    if let Some(p) = &settings.png {
        if rgba {
            write_png_rgba(p, w, h, &with_alpha8(&image.display, &image.alpha))?;
        } else {
            write_png(p, w, h, &image.display)?;
        }
    }
    Ok(())
}

//! The render's sky from the scene's descriptions: which model, its parameters (`[sky]`,
//! `[sun]`, a glTF sun lamp), its table and sun disc, and the words `brume info` prints.
//! Plain data in, plain data out: the app's Sky system stores the result.
//!
//! The first glTF directional light (Blender's sun lamp) is the sun unless the scene gives
//! a sun position: its direction then drives the sky's sun, and it is not kept as a second
//! light unless asked ([`SkyRequest::keep_sun_lamp`]). An environment map carries its own
//! sun: the scene's sun is not used, and directional lights stay lights.

use std::path::Path;

use glam::Vec3;

use super::{
    EnvMapError, PerezInput, SkyModelKind, SkyParams, SkyTable, Sun, load_envmap, solar_position,
};
use crate::scene::{Light, SkyDesc, SkyModelDesc, SunDesc, SunPosition, round_sig};

/// Everything [`assemble_sky`] reads.
#[derive(Clone, Copy, Debug)]
pub struct SkyRequest<'a> {
    /// The scene's sky, if it describes one.
    pub sky: Option<&'a SkyDesc>,
    /// The scene's sun, if it describes one.
    pub sun: Option<&'a SunDesc>,
    /// The scene's first directional light (a candidate sun lamp), if any.
    pub sun_lamp: Option<&'a Light>,
    /// Keep the sun lamp as a light even when it becomes the sky's sun (`--keep-sun-lamp`).
    pub keep_sun_lamp: bool,
    /// Size of the analytic models' table (width × height texels, each ≥ 1).
    pub table_size: (u32, u32),
}

/// What kind of sky the render has.
#[derive(Clone, Debug)]
pub enum AssembledSky {
    /// No sky (none described, or `model = "none"`).
    None,
    /// A uniform sky of this radiance: linear Rec.709 in film units (it is the background).
    Uniform(Vec3),
    /// A tabulated sky (an analytic model or an environment map) and its sun disc, if one
    /// is visible.
    Table {
        /// The sky without the sun, over directions.
        table: SkyTable,
        /// The sun disc.
        sun: Option<Sun>,
    },
}

/// The sky, its description and what the caller must know.
#[derive(Clone, Debug)]
pub struct SkyAssembly {
    /// The sky.
    pub sky: AssembledSky,
    /// The sky in words, for `brume info` and the stats line (`None`: no sky).
    pub description: Option<String>,
    /// Notes for the user (clamped parameters, a resampled map, the sun lamp absorbed).
    pub notes: Vec<String>,
    /// The sun lamp became the sky's sun and must not be added as a second light.
    pub absorbs_sun_lamp: bool,
}

impl SkyAssembly {
    fn none() -> Self {
        Self {
            sky: AssembledSky::None,
            description: None,
            notes: Vec::new(),
            absorbs_sun_lamp: false,
        }
    }
}

/// Assemble the sky the request describes (see the module docs). `Err` when an
/// environment map cannot be loaded.
pub fn assemble_sky(req: &SkyRequest<'_>) -> Result<SkyAssembly, EnvMapError> {
    let (sky, sun) = (req.sky, req.sun);
    if sky.is_none() && sun.is_none() {
        return Ok(SkyAssembly::none());
    }
    let model = sky.map_or(SkyModelDesc::HosekWilkie, |s| s.model.clone());
    let kind = match model {
        SkyModelDesc::None => return Ok(SkyAssembly::none()),
        SkyModelDesc::Uniform(rgb) => {
            let [r, g, b] = rgb.map(|c| round_sig(c, 3));
            return Ok(SkyAssembly {
                sky: AssembledSky::Uniform(Vec3::from(rgb)),
                description: Some(format!("uniform sky RGB ({r}, {g}, {b}) (film units)")),
                notes: Vec::new(),
                absorbs_sun_lamp: false,
            });
        }
        SkyModelDesc::EnvMap { path, scale, rotation_deg } => {
            return envmap_sky(&path, scale, rotation_deg, sun.is_some());
        }
        SkyModelDesc::Preetham => SkyModelKind::Preetham,
        SkyModelDesc::HosekWilkie => SkyModelKind::HosekWilkie,
        SkyModelDesc::Physical => {
            SkyModelKind::Physical { turbidity: sky.and_then(|s| s.turbidity) }
        }
        SkyModelDesc::PerezClearness { epsilon, delta } => {
            SkyModelKind::Perez(PerezInput::ClearnessBrightness { epsilon, delta })
        }
        SkyModelDesc::PerezIrradiance { direct_normal_w_m2, diffuse_horizontal_w_m2 } => {
            SkyModelKind::Perez(PerezInput::Irradiance {
                direct_normal_w_m2,
                diffuse_horizontal_w_m2,
            })
        }
    };
    let mut params = SkyParams { model: kind, ..SkyParams::default() };
    if let Some(s) = sky {
        if let Some(t) = s.turbidity {
            params.turbidity = t;
        }
        if let Some(a) = s.ground_albedo {
            params.ground_albedo = a;
        }
    }
    if let Some(d) = sun.and_then(|s| s.angular_diameter_deg) {
        params.sun_angular_diameter_deg = d;
    }
    let lamp = req.sun_lamp;
    let mut notes = Vec::new();
    let mut source = "default position (elevation 20°, azimuth 0°)".to_string();
    match sun.map(|s| &s.position) {
        Some(SunPosition::Angles { elevation_deg, azimuth_deg }) => {
            params.sun_elevation_deg = *elevation_deg;
            params.sun_azimuth_deg = *azimuth_deg;
            source = format!("elevation {elevation_deg}°, azimuth {azimuth_deg}°");
        }
        Some(SunPosition::Direction(d)) => {
            params = params.with_sun_direction(Vec3::from(*d));
            let [x, y, z] = d.map(|c| round_sig(c, 3));
            source = format!("direction ({x}, {y}, {z})");
        }
        Some(SunPosition::Geographic {
            year,
            month,
            day,
            hour_utc,
            latitude_deg,
            longitude_deg,
        }) => {
            let (e, a) =
                solar_position(*year, *month, *day, *hour_utc, *latitude_deg, *longitude_deg);
            params.sun_elevation_deg = e as f32;
            params.sun_azimuth_deg = a as f32;
            source = format!(
                "{year}-{month:02}-{day:02} {hour_utc:.2} h UTC at {latitude_deg}°, {longitude_deg}°: elevation {e:.2}°"
            );
        }
        None => {
            if let Some(l) = lamp {
                params = params.with_sun_direction(-l.direction);
                source = format!("from directional light '{}'", l.name);
            }
        }
    }
    let absorbs_sun_lamp = lamp.is_some() && !req.keep_sun_lamp;
    if let Some(l) = lamp.filter(|_| absorbs_sun_lamp) {
        notes.push(format!(
            "directional light '{}' is the sky's sun: not added as a second light (--keep-sun-lamp keeps it)",
            l.name
        ));
    }
    let (model, sun_disc) = params.build();
    if model.clamped() {
        notes.push(format!(
            "sky parameters outside the {} model's valid range were clamped",
            model.name()
        ));
    }
    let (w, h) = req.table_size;
    let table = SkyTable::new(&model, w, h);
    let enabled = sun.is_none_or(|s| s.enabled);
    let with_sun = enabled && sun_disc.is_visible();
    let turbidity = match params.model {
        SkyModelKind::Physical { turbidity: None } => "Bruneton's aerosols".to_string(),
        SkyModelKind::Physical { turbidity: Some(t) } => t.to_string(),
        _ => params.turbidity.to_string(),
    };
    let description = format!(
        "{} sky (turbidity {}, ground albedo {}), table {}×{}, sun {}{}",
        model.name(),
        turbidity,
        params.ground_albedo,
        table.width(),
        table.height(),
        source,
        if with_sun { "" } else { " (no sun disc)" }
    );
    Ok(SkyAssembly {
        sky: AssembledSky::Table { table, sun: with_sun.then_some(sun_disc) },
        description: Some(description),
        notes,
        absorbs_sun_lamp,
    })
}

/// The environment-map branch of [`assemble_sky`]: the map as a sky table, no sun light
/// (the map's own bright texels are the sun; directional lights stay lights).
fn envmap_sky(
    path: &Path,
    scale: f32,
    rotation_deg: f32,
    scene_has_sun: bool,
) -> Result<SkyAssembly, EnvMapError> {
    let (table, stats) = load_envmap(path, scale, rotation_deg)?;
    let mut notes = Vec::new();
    if stats.table_size != stats.source_size {
        notes.push(format!(
            "environment map {} box-filtered from {}×{} to {}×{} texels",
            path.display(),
            stats.source_size.0,
            stats.source_size.1,
            stats.table_size.0,
            stats.table_size.1
        ));
    }
    if stats.desaturated > 0 {
        notes.push(format!(
            "environment map {}: {} out-of-gamut texels (a negative component) were desaturated towards their luminance",
            path.display(),
            stats.desaturated
        ));
    }
    if scene_has_sun {
        notes.push("the scene's sun is not used: the environment map carries its own".into());
    }
    let description = format!(
        "environment map {} ({}×{}, scale {scale}, rotation {rotation_deg}°)",
        path.display(),
        stats.table_size.0,
        stats.table_size.1
    );
    Ok(SkyAssembly {
        sky: AssembledSky::Table { table, sun: None },
        description: Some(description),
        notes,
        absorbs_sun_lamp: false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::LightKind;

    fn lamp(direction: Vec3) -> Light {
        Light {
            name: "Sun".into(),
            kind: LightKind::Directional { illuminance_lux: 50_000.0 },
            color: [1.0; 3],
            position: Vec3::ZERO,
            direction,
            range_m: None,
        }
    }

    fn request<'a>(
        sky: Option<&'a SkyDesc>,
        sun: Option<&'a SunDesc>,
        sun_lamp: Option<&'a Light>,
    ) -> SkyRequest<'a> {
        SkyRequest { sky, sun, sun_lamp, keep_sun_lamp: false, table_size: (16, 8) }
    }

    fn sky(model: SkyModelDesc) -> SkyDesc {
        SkyDesc { model, turbidity: None, ground_albedo: None }
    }

    fn sun_at(position: SunPosition) -> SunDesc {
        SunDesc { position, angular_diameter_deg: None, enabled: true }
    }

    fn table_sun(a: &SkyAssembly) -> Option<Sun> {
        match &a.sky {
            AssembledSky::Table { sun, .. } => *sun,
            other => panic!("expected a tabulated sky, got {other:?}"),
        }
    }

    #[test]
    fn no_description_no_sky() {
        let a = assemble_sky(&request(None, None, None)).unwrap();
        assert!(matches!(a.sky, AssembledSky::None) && a.description.is_none());
        let none = sky(SkyModelDesc::None);
        let a = assemble_sky(&request(Some(&none), None, None)).unwrap();
        assert!(matches!(a.sky, AssembledSky::None), "model none: {:?}", a.sky);
    }

    #[test]
    fn uniform_sky_is_its_radiance() {
        let uniform = sky(SkyModelDesc::Uniform([0.2, 0.4, 0.8]));
        let a = assemble_sky(&request(Some(&uniform), None, None)).unwrap();
        assert!(matches!(a.sky, AssembledSky::Uniform(c) if c == Vec3::new(0.2, 0.4, 0.8)));
        assert_eq!(a.description.as_deref(), Some("uniform sky RGB (0.2, 0.4, 0.8) (film units)"));
    }

    #[test]
    fn sun_lamp_drives_the_sun_and_is_absorbed_unless_kept() {
        let travel = Vec3::new(0.3, -1.0, 0.2).normalize();
        let l = lamp(travel);
        let zenith = sun_at(SunPosition::Direction([0.0, 1.0, 0.0]));
        let hosek = sky(SkyModelDesc::HosekWilkie);
        // A sky without a sun description: the lamp's direction places the sun.
        let a = assemble_sky(&request(Some(&hosek), None, Some(&l))).unwrap();
        let disc = table_sun(&a).expect("the lamp's sun is above the horizon");
        // Through elevation/azimuth angles and back: a few ulps.
        assert!((disc.direction() + travel).length() < 1e-4, "{} vs {}", disc.direction(), -travel);
        assert!(a.absorbs_sun_lamp && a.notes.iter().any(|n| n.contains("is the sky's sun")));
        let kept = SkyRequest { keep_sun_lamp: true, ..request(Some(&hosek), None, Some(&l)) };
        assert!(!assemble_sky(&kept).unwrap().absorbs_sun_lamp, "--keep-sun-lamp keeps it");
        // An explicit sun position wins over the lamp's direction.
        let a = assemble_sky(&request(None, Some(&zenith), Some(&l))).unwrap();
        let disc = table_sun(&a).expect("a zenith sun is visible");
        assert!((disc.direction() - Vec3::Y).length() < 1e-4, "{}", disc.direction());
    }

    #[test]
    fn sun_below_the_horizon_or_disabled_has_no_disc() {
        let below = sun_at(SunPosition::Angles { elevation_deg: -10.0, azimuth_deg: 0.0 });
        let a = assemble_sky(&request(None, Some(&below), None)).unwrap();
        assert!(table_sun(&a).is_none(), "sun below the horizon");
        assert!(a.description.unwrap().ends_with("(no sun disc)"));
        let off = SunDesc { enabled: false, ..sun_at(SunPosition::Direction([0.0, 1.0, 0.0])) };
        assert!(table_sun(&assemble_sky(&request(None, Some(&off), None)).unwrap()).is_none());
    }
}

//! Sky models and the sun.

/// Which sky model a scene asks for.
#[derive(Clone, Debug, PartialEq)]
pub enum SkyModelDesc {
    /// Preetham, Shirley & Smits 1999.
    Preetham,
    /// Perez et al. 1993 all-weather, from sky clearness ε and brightness Δ.
    PerezClearness {
        /// Sky clearness ε ≥ 1.
        epsilon: f32,
        /// Sky brightness Δ ≥ 0.
        delta: f32,
    },
    /// Perez et al. 1993 all-weather, from direct-normal and diffuse-horizontal irradiance.
    PerezIrradiance {
        /// Direct normal irradiance, W/m².
        direct_normal_w_m2: f32,
        /// Diffuse horizontal irradiance, W/m².
        diffuse_horizontal_w_m2: f32,
    },
    /// Hošek & Wilkie 2012 (with the 2013 solar model).
    HosekWilkie,
    /// A uniform sky of this linear RGB radiance in film units (RGB (1,1,1) has film
    /// luminance 1).
    Uniform([f32; 3]),
    /// A lat-long HDRI environment map (`.exr` / `.hdr`, the `brume sky` convention; see
    /// `sky::envmap`), loaded in Build.
    EnvMap {
        /// The map file (resolved against the scene file's folder by the scene-file loader).
        path: std::path::PathBuf,
        /// Radiance multiplier, finite and ≥ 0 (default 1).
        scale: f32,
        /// Rotation about +Y, degrees: map azimuth φ appears at φ + rotation (default 0).
        rotation_deg: f32,
    },
    /// No sky.
    None,
    /// The physical atmosphere (spherical planet, Rayleigh + Mie + ozone; `turbidity`, when
    /// given, sets its aerosols, `ground_albedo` its ground).
    Physical,
}

/// The sky of a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct SkyDesc {
    /// Model.
    pub model: SkyModelDesc,
    /// Turbidity (Preetham valid [1.7, 10]; Hošek–Wilkie [1, 10]); `None` = model default 3
    /// (physical: `None` = Bruneton's aerosols).
    pub turbidity: Option<f32>,
    /// Ground albedo for Hošek–Wilkie and physical, [0, 1]; `None` = 0.3.
    pub ground_albedo: Option<f32>,
}

/// Where the sun is and how it looks.
#[derive(Clone, Debug, PartialEq)]
pub struct SunDesc {
    /// Position.
    pub position: SunPosition,
    /// Apparent angular diameter, degrees (> 0; default 0.5358).
    pub angular_diameter_deg: Option<f32>,
    /// False: the sky is rendered without its sun disc / sun light.
    pub enabled: bool,
}

/// Sun position in the scene's world frame (+Y up; azimuth from +X toward +Z; north = −Z,
/// east = +X for geographic positions).
#[derive(Clone, Debug, PartialEq)]
pub enum SunPosition {
    /// Elevation above the horizon and azimuth, degrees.
    Angles {
        /// Elevation, degrees in [−90, 90].
        elevation_deg: f32,
        /// Azimuth, degrees.
        azimuth_deg: f32,
    },
    /// Unit direction *towards* the sun.
    Direction([f32; 3]),
    /// Date, UTC time and place (solar-position algorithm).
    Geographic {
        /// Year.
        year: i32,
        /// Month 1–12.
        month: u32,
        /// Day 1–31.
        day: u32,
        /// Hours UTC, [0, 24).
        hour_utc: f64,
        /// Latitude, degrees north.
        latitude_deg: f64,
        /// Longitude, degrees east.
        longitude_deg: f64,
    },
}

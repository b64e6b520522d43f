//! Sweep keys and values: `--sweep KEY=V1,V2,…` and how one value changes a render.

use std::fmt;
use std::str::FromStr;

use crate::app::RenderSettings;
use crate::names::name_table;
use crate::scene::{LoadedScene, SkyModelDesc};

/// A setting the study can vary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SweepKey {
    /// Samples per pixel (≥ 1).
    Spp,
    /// Longest path depth (≥ 1).
    MaxDepth,
    /// Most volume scattering events between surface events (`inf` = unbounded).
    MaxVolumeEvents,
    /// Wavelengths per path: 1 or 4.
    Wavelengths,
    /// Sky table resolution `WxH` (or `W`, height W/2), cells over the sphere.
    SkyTable,
    /// Sky model (as `--sky`: preetham, hosek-wilkie, perez:E,D, uniform:…, none).
    Sky,
    /// How free-flight distances towards point and spot lights are sampled in fog:
    /// `distance` (delta tracking alone) or `equiangular` (plus equiangular sampling,
    /// MIS-combined; the default). Transmittance estimators have no choice: each medium
    /// kind has one (closed form, or ratio tracking for grids).
    MediaEstimator,
    /// How next-event estimation chooses a light: `bvh`, `power` or `uniform`.
    LightSampler,
}

// The key as written on the command line and in the CSV (`-` accepted for `_`, any
// case); `ALL` is in the order the report lists them.
name_table!(
    SweepKey {
        Spp => "spp",
        MaxDepth => "max_depth",
        MaxVolumeEvents => "max_volume_events",
        Wavelengths => "wavelengths",
        SkyTable => "sky_table",
        Sky => "sky",
        MediaEstimator => "media_estimator",
        LightSampler => "light_sampler",
    },
    fold = |s: &str| s.trim().to_ascii_lowercase().replace('-', "_")
);

impl SweepKey {
    /// Whether the key's values are categories (sky models, estimators, light samplers)
    /// rather than points on a scale: the plot draws them as separate points, not a curve.
    pub fn is_categorical(self) -> bool {
        matches!(self, SweepKey::Sky | SweepKey::MediaEstimator | SweepKey::LightSampler)
    }

    /// Apply `value` of this key to a render's settings and scene. Only the settings and
    /// the scene's sky are changed (the study tells identical configurations apart by them).
    pub fn apply(
        self,
        value: &str,
        settings: &mut RenderSettings,
        scene: &mut LoadedScene,
    ) -> Result<(), String> {
        let key = self.name();
        let int = |min: u32| -> Result<u32, String> {
            match value.trim().parse::<u32>() {
                Ok(v) if v >= min => Ok(v),
                _ => Err(format!("{key}: `{value}` must be an integer ≥ {min}")),
            }
        };
        match self {
            SweepKey::Spp => settings.spp = int(1)?,
            SweepKey::MaxDepth => settings.max_depth = int(1)?,
            SweepKey::MaxVolumeEvents => {
                settings.max_volume_events = match value.trim() {
                    "inf" | "unbounded" => u32::MAX,
                    _ => int(0)?,
                }
            }
            SweepKey::Wavelengths => {
                settings.wavelengths_per_path = match int(1)? {
                    n @ (1 | 4) => n,
                    8 => {
                        return Err(format!(
                            "{key}: 8 is not available: a path's spectrum is a fixed 4-lane array \
                             (SampledSpectrum); use 1 or 4"
                        ));
                    }
                    n => return Err(format!("{key}: `{n}` must be 1 or 4")),
                }
            }
            SweepKey::SkyTable => {
                let v = value.trim();
                let (w, h) = match v.split_once(['x', 'X']) {
                    Some((w, h)) => (w.parse::<u32>(), h.parse::<u32>()),
                    None => (v.parse::<u32>(), v.parse::<u32>().map(|w| w / 2)),
                };
                match (w, h) {
                    (Ok(w), Ok(h)) if (4..=8192).contains(&w) && (2..=4096).contains(&h) => {
                        settings.sky_table = (w, h)
                    }
                    _ => {
                        return Err(format!(
                            "{key}: `{value}` must be WxH (W in 4..=8192, H in 2..=4096) or W"
                        ));
                    }
                }
            }
            SweepKey::Sky => {
                let mut sky = crate::scene::sky_from_flags(Some(value.trim()), None, None)
                    .map_err(|e| format!("{key}: {e}"))?;
                // Keep the scene's turbidity and ground albedo where the new model has them.
                if let (Some(new), Some(old)) = (sky.as_mut(), scene.sky.as_ref()) {
                    if matches!(new.model, SkyModelDesc::Preetham | SkyModelDesc::HosekWilkie) {
                        new.turbidity = old.turbidity;
                    }
                    if matches!(new.model, SkyModelDesc::HosekWilkie) {
                        new.ground_albedo = old.ground_albedo;
                    }
                }
                scene.sky = sky;
            }
            SweepKey::MediaEstimator => {
                settings.equiangular = match value.trim() {
                    "equiangular" => true,
                    "distance" => false,
                    _ => {
                        return Err(format!(
                            "{key}: `{value}` must be `distance` or `equiangular` (transmittance \
                             has one estimator per medium kind)"
                        ));
                    }
                }
            }
            SweepKey::LightSampler => {
                settings.light_sampler = crate::lights::LightSampler::from_name(value.trim())
                    .ok_or_else(|| format!("{key}: `{value}` must be bvh, power or uniform"))?;
            }
        }
        Ok(())
    }
}

impl fmt::Display for SweepKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for SweepKey {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        SweepKey::from_name(s).ok_or_else(|| {
            if s.trim().eq_ignore_ascii_case("estimator") {
                format!("`{s}`: did you mean `media_estimator` (distance, equiangular)?")
            } else {
                let names: Vec<_> = SweepKey::ALL.iter().map(|k| k.name()).collect();
                format!("unknown sweep key `{s}` (expected one of {})", names.join(", "))
            }
        })
    }
}

/// One `--sweep KEY=V1,V2,…`: the values of one key, each rendered with every other setting
/// at its base value.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    /// The key.
    pub key: SweepKey,
    /// Its values, as given (checked by [`SweepKey::apply`] when parsed).
    pub values: Vec<String>,
}

impl FromStr for Sweep {
    type Err = String;
    /// `KEY=V1,V2,…`; the sky model key splits on `;` instead of `,` when a value needs
    /// commas (`sky=preetham;perez:4,0.2`). Every value is checked here.
    fn from_str(s: &str) -> Result<Self, String> {
        let (k, v) = s
            .split_once('=')
            .ok_or_else(|| format!("--sweep `{s}`: expected KEY=V1,V2,… (e.g. spp=1,4,16)"))?;
        let key: SweepKey = k.parse().map_err(|e| format!("--sweep: {e}"))?;
        let sep = if key == SweepKey::Sky && v.contains(';') { ';' } else { ',' };
        let values: Vec<String> =
            v.split(sep).map(str::trim).filter(|x| !x.is_empty()).map(String::from).collect();
        if values.is_empty() {
            return Err(format!("--sweep `{s}`: no values"));
        }
        for value in &values {
            let (mut st, mut sc) = (RenderSettings::default(), LoadedScene::default());
            key.apply(value, &mut st, &mut sc).map_err(|e| format!("--sweep {e}"))?;
        }
        Ok(Sweep { key, values })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweeps_parse_and_apply() {
        let s: Sweep = "spp=1,4, 16".parse().unwrap();
        assert_eq!((s.key, s.values.len()), (SweepKey::Spp, 3), "three spp values");
        let (mut st, mut sc) = (RenderSettings::default(), LoadedScene::default());
        SweepKey::SkyTable.apply("64x32", &mut st, &mut sc).unwrap();
        assert_eq!(st.sky_table, (64, 32), "WxH");
        SweepKey::SkyTable.apply("128", &mut st, &mut sc).unwrap();
        assert_eq!(st.sky_table, (128, 64), "W alone gives W/2 rows");
        SweepKey::MaxVolumeEvents.apply("inf", &mut st, &mut sc).unwrap();
        assert_eq!(st.max_volume_events, u32::MAX, "inf = unbounded");
        SweepKey::Wavelengths.apply("1", &mut st, &mut sc).unwrap();
        assert_eq!(st.wavelengths_per_path, 1, "one wavelength");
        SweepKey::Sky.apply("preetham", &mut st, &mut sc).unwrap();
        assert!(sc.sky.as_ref().is_some_and(|s| s.model == SkyModelDesc::Preetham), "sky set");
        SweepKey::MediaEstimator.apply("distance", &mut st, &mut sc).unwrap();
        assert!(!st.equiangular, "distance sampling alone");
        SweepKey::MediaEstimator.apply("equiangular", &mut st, &mut sc).unwrap();
        assert!(st.equiangular, "equiangular + distance");
        let s: Sweep = "sky=preetham;perez:4,0.2".parse().unwrap();
        assert_eq!(s.values, ["preetham", "perez:4,0.2"], "sky values split on ;");
    }

    #[test]
    fn bad_sweeps_name_the_problem() {
        for (bad, needle) in [
            ("spp", "KEY=V1"),
            ("colour=1,2", "unknown sweep key"),
            ("spp=0", "≥ 1"),
            ("spp=", "no values"),
            ("wavelengths=8", "4-lane"),
            ("wavelengths=3", "1 or 4"),
            ("sky_table=3x1", "WxH"),
            ("sky=fancy", "sky"),
            ("media_estimator=ratio", "`distance` or `equiangular`"),
        ] {
            let e = bad.parse::<Sweep>().expect_err(bad);
            assert!(e.contains(needle), "`{bad}` → `{e}` should mention `{needle}`");
        }
    }
}

//! Sun parameters and their validation: dates, times, and sun directions and angles.

use super::kinds::SunKeyNames;
use super::{DEFAULT_SUN_AZIMUTH_DEG, MAX_SUN_ANGULAR_DIAMETER_DEG, MAX_YEAR, MIN_YEAR};
use crate::scene::params::ParamError;
use crate::scene::types::*;
use glam::Vec3;

/// Sun parameters as a syntax gave them (`None` = not given), before validation. A scene
/// file's `[sun]` deserialises straight into it (its keys are the field names, but
/// `latitude` / `longitude`); the other syntaxes fill it by their own key names.
#[derive(Clone, Debug, Default, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SunParams {
    /// Elevation above the horizon, degrees, [−90, 90].
    pub elevation_deg: Option<f32>,
    /// Azimuth from +X toward +Z, degrees (finite).
    pub azimuth_deg: Option<f32>,
    /// Direction towards the sun (any non-zero length).
    pub direction: Option<[f32; 3]>,
    /// Date, `YYYY-MM-DD` (Gregorian).
    pub date: Option<String>,
    /// UTC time of day, `HH:MM` or `HH:MM:SS`.
    pub time_utc: Option<String>,
    /// UTC time of day in hours, [0, 24).
    pub hour_utc: Option<f64>,
    /// Latitude, degrees north, [−90, 90].
    #[serde(rename = "latitude")]
    pub latitude_deg: Option<f64>,
    /// Longitude, degrees east, [−180, 180].
    #[serde(rename = "longitude")]
    pub longitude_deg: Option<f64>,
    /// Apparent angular diameter, degrees, (0, 20].
    pub angular_diameter_deg: Option<f32>,
    /// False: sky without its sun (default true).
    pub enabled: Option<bool>,
}

/// Parses `YYYY-MM-DD` (Gregorian calendar; a leading `-` for years before 1 CE) into
/// (year, month, day), checking the month and the day within the month.
pub fn parse_date(s: &str) -> Result<(i32, u32, u32), String> {
    let t = s.trim();
    let (neg, body) = match t.strip_prefix('-') {
        Some(b) => (true, b),
        None => (false, t),
    };
    let parts: Vec<&str> = body.split('-').collect();
    let digits = |p: &str| !p.is_empty() && p.chars().all(|c| c.is_ascii_digit());
    let [y, m, d] = parts.as_slice() else {
        return Err(format!("\"{s}\" is not a date YYYY-MM-DD"));
    };
    if !(digits(y) && y.len() <= 5 && digits(m) && m.len() == 2 && digits(d) && d.len() == 2) {
        return Err(format!("\"{s}\" is not a date YYYY-MM-DD"));
    }
    let bad = || format!("\"{s}\" is not a date YYYY-MM-DD");
    let year: i32 = y.parse().map_err(|_| bad())?;
    let year = if neg { -year } else { year };
    let month: u32 = m.parse().map_err(|_| bad())?;
    let day: u32 = d.parse().map_err(|_| bad())?;
    if !(MIN_YEAR..=MAX_YEAR).contains(&year) {
        return Err(format!("\"{s}\": year {year} not in {MIN_YEAR}..={MAX_YEAR}"));
    }
    if !(1..=12).contains(&month) {
        return Err(format!("\"{s}\": month {month} not in 1..=12"));
    }
    let leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
    let days = match month {
        2 if leap => 29,
        2 => 28,
        4 | 6 | 9 | 11 => 30,
        _ => 31,
    };
    if !(1..=days).contains(&day) {
        return Err(format!("\"{s}\": day {day} not in 1..={days} for month {month}"));
    }
    Ok((year, month, day))
}

/// Parses `HH:MM` or `HH:MM:SS` (seconds may have a fraction) into hours in [0, 24).
pub fn parse_time(s: &str) -> Result<f64, String> {
    let bad = || format!("\"{s}\" is not a time HH:MM or HH:MM:SS (UTC)");
    let parts: Vec<&str> = s.trim().split(':').collect();
    let int = |p: &str| -> Result<u32, String> {
        if p.len() == 2 && p.chars().all(|c| c.is_ascii_digit()) {
            p.parse().map_err(|_| bad())
        } else {
            Err(bad())
        }
    };
    let (h, m, sec) = match parts.as_slice() {
        [h, m] => (int(h)?, int(m)?, 0.0),
        [h, m, sec] => {
            let whole = sec.split('.').next().unwrap_or("");
            if whole.len() != 2 || !sec.chars().all(|c| c.is_ascii_digit() || c == '.') {
                return Err(bad());
            }
            (int(h)?, int(m)?, sec.parse::<f64>().map_err(|_| bad())?)
        }
        _ => return Err(bad()),
    };
    if h > 23 || m > 59 || !(0.0..60.0).contains(&sec) {
        return Err(format!("\"{s}\": need 00:00 ≤ time < 24:00 (minutes and seconds < 60)"));
    }
    Ok(h as f64 + m as f64 / 60.0 + sec / 3600.0)
}

/// Unit direction towards a sun at elevation `e` and azimuth `a`, degrees.
pub fn sun_direction(elevation_deg: f32, azimuth_deg: f32) -> Vec3 {
    let (e, a) = (elevation_deg.to_radians(), azimuth_deg.to_radians());
    Vec3::new(e.cos() * a.cos(), e.sin(), e.cos() * a.sin())
}

/// (elevation, azimuth) in degrees of a direction towards the sun (need not be unit; zero
/// or non-finite gives NaNs). The azimuth is in (−180, 180], 0 when the sun is at a pole.
pub fn sun_angles(direction: Vec3) -> (f32, f32) {
    let d = direction.normalize();
    let e = d.y.clamp(-1.0, 1.0).asin().to_degrees();
    let a = if d.x == 0.0 && d.z == 0.0 { 0.0 } else { d.z.atan2(d.x).to_degrees() };
    (e, a)
}

impl SunParams {
    /// Validates (see the [module docs](super)) and builds the sun.
    pub fn build(&self, k: &SunKeyNames) -> Result<SunDesc, ParamError> {
        let angles = self.elevation_deg.is_some() || self.azimuth_deg.is_some();
        let geo = self.date.is_some()
            || self.time_utc.is_some()
            || self.hour_utc.is_some()
            || self.latitude_deg.is_some()
            || self.longitude_deg.is_some();
        let geo_key = if self.date.is_some() {
            k.date
        } else if self.time_utc.is_some() {
            k.time_utc
        } else if self.hour_utc.is_some() {
            k.hour_utc
        } else if self.latitude_deg.is_some() {
            k.latitude
        } else {
            k.longitude
        };
        let forms: Vec<&str> = [
            (angles, if self.elevation_deg.is_some() { k.elevation } else { k.azimuth }),
            (self.direction.is_some(), k.direction),
            (geo, geo_key),
        ]
        .into_iter()
        .filter_map(|(given, key)| given.then_some(key))
        .collect();
        let position = match forms.as_slice() {
            [] => {
                return Err(ParamError::new(
                    k.elevation,
                    format!(
                        "a sun needs a position: {} (with optional {}), {}, or {} + {} (or {}) \
                         + {} + {}",
                        k.elevation,
                        k.azimuth,
                        k.direction,
                        k.date,
                        k.time_utc,
                        k.hour_utc,
                        k.latitude,
                        k.longitude
                    ),
                ));
            }
            [first, second, ..] => {
                return Err(ParamError::new(
                    second,
                    format!("conflicts with `{first}`: give exactly one sun position"),
                ));
            }
            [_] if angles => {
                let e = self.elevation_deg.ok_or_else(|| {
                    ParamError::new(k.elevation, format!("required with {}", k.azimuth))
                })?;
                if !(-90.0..=90.0).contains(&e) {
                    return Err(ParamError::new(
                        k.elevation,
                        format!("elevation {e}° not in [-90, 90]"),
                    ));
                }
                let a = self.azimuth_deg.unwrap_or(DEFAULT_SUN_AZIMUTH_DEG);
                if !a.is_finite() {
                    return Err(ParamError::new(k.azimuth, format!("azimuth {a} must be finite")));
                }
                SunPosition::Angles { elevation_deg: e, azimuth_deg: a }
            }
            [_] if self.direction.is_some() => {
                let d = self.direction.unwrap_or_default();
                let v = Vec3::from_array(d);
                let n = v.try_normalize().filter(|_| v.is_finite()).ok_or_else(|| {
                    ParamError::new(k.direction, format!("{d:?} must be finite and non-zero"))
                })?;
                SunPosition::Direction(n.to_array())
            }
            [_] => {
                let date = self.date.as_deref().ok_or_else(|| {
                    ParamError::new(
                        k.date,
                        format!(
                            "required with {} / {} / {} / {}",
                            k.time_utc, k.hour_utc, k.latitude, k.longitude
                        ),
                    )
                })?;
                let (year, month, day) =
                    parse_date(date).map_err(|m| ParamError::new(k.date, m))?;
                let hour_utc = match (self.time_utc.as_deref(), self.hour_utc) {
                    (Some(_), Some(_)) => {
                        return Err(ParamError::new(
                            k.hour_utc,
                            format!("conflicts with `{}`: give one of them", k.time_utc),
                        ));
                    }
                    (None, None) => {
                        return Err(ParamError::new(
                            k.time_utc,
                            format!("required with {} (or give {})", k.date, k.hour_utc),
                        ));
                    }
                    (Some(t), None) => parse_time(t).map_err(|m| ParamError::new(k.time_utc, m))?,
                    (None, Some(h)) => {
                        if !(h.is_finite() && (0.0..24.0).contains(&h)) {
                            return Err(ParamError::new(
                                k.hour_utc,
                                format!("{h} h must be finite and in [0, 24)"),
                            ));
                        }
                        h
                    }
                };
                let coord = |key: &str, v: Option<f64>, max: f64, what: &str| {
                    let v = v.ok_or_else(|| {
                        ParamError::new(key, format!("required with {} ({what})", k.date))
                    })?;
                    if v.is_finite() && (-max..=max).contains(&v) {
                        Ok(v)
                    } else {
                        Err(ParamError::new(key, format!("{v}° not in [-{max}, {max}] ({what})")))
                    }
                };
                SunPosition::Geographic {
                    year,
                    month,
                    day,
                    hour_utc,
                    latitude_deg: coord(k.latitude, self.latitude_deg, 90.0, "degrees north")?,
                    longitude_deg: coord(k.longitude, self.longitude_deg, 180.0, "degrees east")?,
                }
            }
        };
        if let Some(d) = self.angular_diameter_deg
            && !(d.is_finite() && d > 0.0 && d <= MAX_SUN_ANGULAR_DIAMETER_DEG)
        {
            return Err(ParamError::new(
                k.angular_diameter,
                format!("{d}° not in (0, {MAX_SUN_ANGULAR_DIAMETER_DEG}]"),
            ));
        }
        Ok(SunDesc {
            position,
            angular_diameter_deg: self.angular_diameter_deg,
            enabled: self.enabled.unwrap_or(true),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::sky_spec::SUN_TOML_KEYS;

    #[test]
    fn dates_and_times() {
        assert_eq!(parse_date("2024-06-21"), Ok((2024, 6, 21)), "plain");
        assert_eq!(parse_date("2024-02-29"), Ok((2024, 2, 29)), "leap day");
        assert!(parse_date("2023-02-29").is_err(), "not a leap year");
        assert!(parse_date("1900-02-29").is_err(), "century not leap");
        assert!(parse_date("2024-13-01").is_err_and(|e| e.contains("month 13")), "month");
        assert!(parse_date("2024-04-31").is_err(), "April has 30 days");
        assert!(parse_date("2024/06/21").is_err(), "separator");
        assert!(parse_date("9999-01-01").is_err(), "year range");
        assert!(parse_date("").is_err(), "empty");
        assert_eq!(parse_time("12:30"), Ok(12.5), "HH:MM");
        assert_eq!(parse_time("06:00:36"), Ok(6.01), "HH:MM:SS");
        assert!(parse_time("24:00").is_err(), "24:00");
        assert!(parse_time("12:60").is_err(), "minutes");
        assert!(parse_time("1:30").is_err(), "two digits");
        assert!(parse_time("12:30:6x").is_err(), "junk");
    }

    #[test]
    fn angles_round_trip() {
        let d = sun_direction(20.0, -55.0);
        let (e, a) = sun_angles(d);
        // f32 trig: 1e-3 degrees covers the rounding.
        assert!((e - 20.0).abs() < 1e-3 && (a + 55.0).abs() < 1e-3, "({e}, {a})");
        let (e, a) = sun_angles(Vec3::Y);
        assert!((e - 90.0).abs() < 1e-4 && a == 0.0, "zenith ({e}, {a})");
    }

    #[test]
    fn sun_rules() {
        let k = &SUN_TOML_KEYS;
        let err = |p: SunParams| p.build(k).err().map(|e| e.key);
        assert_eq!(err(SunParams::default()), Some("elevation_deg".into()), "no position");
        assert_eq!(
            err(SunParams { azimuth_deg: Some(3.0), ..Default::default() }),
            Some("elevation_deg".into()),
            "azimuth alone"
        );
        assert_eq!(
            err(SunParams { elevation_deg: Some(95.0), ..Default::default() }),
            Some("elevation_deg".into()),
            "elevation 95"
        );
        assert_eq!(
            err(SunParams {
                elevation_deg: Some(5.0),
                direction: Some([0.0, 1.0, 0.0]),
                ..Default::default()
            }),
            Some("direction".into()),
            "two positions"
        );
        assert_eq!(
            err(SunParams { direction: Some([0.0; 3]), ..Default::default() }),
            Some("direction".into()),
            "zero direction"
        );
        let geo = SunParams {
            date: Some("2024-06-21".into()),
            time_utc: Some("12:30".into()),
            latitude_deg: Some(48.1),
            longitude_deg: Some(11.6),
            ..Default::default()
        };
        assert!(
            geo.build(k).is_ok_and(|s| matches!(s.position,
                SunPosition::Geographic { year: 2024, month: 6, day: 21, hour_utc, .. } if hour_utc == 12.5)),
            "geographic"
        );
        assert_eq!(
            err(SunParams { hour_utc: Some(3.0), ..geo.clone() }),
            Some("hour_utc".into()),
            "time twice"
        );
        assert_eq!(
            err(SunParams { latitude_deg: None, ..geo.clone() }),
            Some("latitude".into()),
            "latitude required"
        );
        assert_eq!(
            err(SunParams { longitude_deg: Some(200.0), ..geo.clone() }),
            Some("longitude".into()),
            "longitude range"
        );
        assert_eq!(
            err(SunParams { date: None, ..geo.clone() }),
            Some("date".into()),
            "date required"
        );
        assert_eq!(
            err(SunParams { angular_diameter_deg: Some(0.0), ..geo }),
            Some("angular_diameter_deg".into()),
            "diameter"
        );
        let d = SunParams { direction: Some([0.0, 2.0, 0.0]), ..Default::default() }.build(k);
        assert_eq!(d.map(|s| s.position), Ok(SunPosition::Direction([0.0, 1.0, 0.0])), "unit");
    }
}

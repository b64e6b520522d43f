//! The sun's position: elevation and azimuth ↔ direction, compass bearing ↔ azimuth, and
//! the solar position for a date, time and place (NOAA algorithm). No radiometry: the disc
//! as a light is `sun.rs`.
//!
//! Direction convention (+Y up): elevation e and azimuth a give
//! `w = (cos e cos a, sin e, cos e sin a)`, azimuth measured from +X towards +Z. Compass
//! directions are mapped with **north = −Z, east = +X** (so south = +Z, west = −X):
//! `a = compass − 90°` (see [`compass_to_azimuth_deg`]).

use glam::Vec3;

/// Unit direction for `elevation_deg` (degrees above the horizon, any value; ±90 = zenith /
/// nadir) and `azimuth_deg` (degrees from +X towards +Z, any value):
/// `(cos e cos a, sin e, cos e sin a)`. Non-finite input gives the zenith +Y.
pub fn sun_direction_from_angles(elevation_deg: f32, azimuth_deg: f32) -> Vec3 {
    if !(elevation_deg.is_finite() && azimuth_deg.is_finite()) {
        return Vec3::Y;
    }
    let (se, ce) = elevation_deg.to_radians().sin_cos();
    let (sa, ca) = azimuth_deg.to_radians().sin_cos();
    Vec3::new(ce * ca, se, ce * sa).normalize_or(Vec3::Y)
}

/// Elevation and azimuth (degrees, brume convention) of a direction; the inverse of
/// [`sun_direction_from_angles`]. Azimuth in [0, 360); a zero/non-finite vector gives (90, 0).
pub fn angles_from_direction(w: Vec3) -> (f32, f32) {
    let Some(w) = w.try_normalize() else {
        return (90.0, 0.0);
    };
    let e = w.y.clamp(-1.0, 1.0).asin().to_degrees();
    let a = w.z.atan2(w.x).to_degrees().rem_euclid(360.0);
    (e, if a.is_finite() { a } else { 0.0 })
}

/// Compass azimuth (degrees from north, clockwise: east = 90) → brume azimuth (degrees from
/// +X towards +Z) with north = −Z, east = +X: `a = compass − 90`, wrapped to [0, 360).
pub fn compass_to_azimuth_deg(compass_deg: f64) -> f64 {
    (compass_deg - 90.0).rem_euclid(360.0)
}

/// Inverse of [`compass_to_azimuth_deg`], in [0, 360).
pub fn azimuth_to_compass_deg(azimuth_deg: f64) -> f64 {
    (azimuth_deg + 90.0).rem_euclid(360.0)
}

/// Julian day (Meeus 1998, *Astronomical Algorithms*, eq. 7.1, Gregorian calendar).
fn julian_day(year: i32, month: u32, day: u32, hour_utc: f64) -> f64 {
    let (mut y, mut m) = (year as f64, month.clamp(1, 12) as f64);
    if m <= 2.0 {
        y -= 1.0;
        m += 12.0;
    }
    let a = (y / 100.0).floor();
    let b = 2.0 - a + (a / 4.0).floor();
    (365.25 * (y + 4716.0)).floor() + (30.6001 * (m + 1.0)).floor() + day.clamp(1, 31) as f64 + b
        - 1524.5
        + hour_utc / 24.0
}

/// Apparent solar position for an observer: `(elevation_deg, azimuth_deg)` with the azimuth in
/// the brume convention (degrees from +X towards +Z; north = −Z, east = +X; convert with
/// [`azimuth_to_compass_deg`]), ready for [`sun_direction_from_angles`].
///
/// Inputs: Gregorian `year`, `month` (1–12, clamped), `day` (1–31, clamped), `hour_utc`
/// (hours UTC, fractional; values outside [0, 24) roll into the neighbouring days),
/// `latitude_deg` (north positive, clamped to [−90, 90]) and `longitude_deg` (east positive).
///
/// Algorithm: the NOAA Solar Calculator (NOAA Global Monitoring Laboratory spreadsheet, based
/// on Meeus 1998, ch. 25 low-precision solar coordinates, equation of time per Meeus ch. 28)
/// with its standard-atmosphere refraction correction, so the elevation is the *apparent*
/// one. NOAA states ≈ 1′ (0.017°) accuracy for 1800–2100 (refraction near the horizon is less
/// certain); ΔT is ignored (< 0.001° effect). Non-finite inputs give (−90, 0) (sun set).
pub fn solar_position(
    year: i32,
    month: u32,
    day: u32,
    hour_utc: f64,
    latitude_deg: f64,
    longitude_deg: f64,
) -> (f64, f64) {
    if !(hour_utc.is_finite() && latitude_deg.is_finite() && longitude_deg.is_finite()) {
        return (-90.0, 0.0);
    }
    let jd = julian_day(year, month, day, hour_utc);
    let jc = (jd - 2451545.0) / 36525.0;
    let rad = f64::to_radians;
    let l0 = (280.46646 + jc * (36000.76983 + jc * 0.0003032)).rem_euclid(360.0);
    let m = 357.52911 + jc * (35999.05029 - 0.0001537 * jc);
    let e = 0.016708634 - jc * (0.000042037 + 0.0000001267 * jc);
    let c = rad(m).sin() * (1.914602 - jc * (0.004817 + 0.000014 * jc))
        + rad(2.0 * m).sin() * (0.019993 - 0.000101 * jc)
        + rad(3.0 * m).sin() * 0.000289;
    let true_long = l0 + c;
    let omega = 125.04 - 1934.136 * jc;
    let app_long = true_long - 0.00569 - 0.00478 * rad(omega).sin();
    let mean_obliq =
        23.0 + (26.0 + (21.448 - jc * (46.815 + jc * (0.00059 - jc * 0.001813))) / 60.0) / 60.0;
    let obliq = mean_obliq + 0.00256 * rad(omega).cos();
    let decl = (rad(obliq).sin() * rad(app_long).sin()).asin();
    let vy = rad(obliq / 2.0).tan().powi(2);
    let eq_time_min = 4.0
        * (vy * (2.0 * rad(l0)).sin() - 2.0 * e * rad(m).sin()
            + 4.0 * e * vy * rad(m).sin() * (2.0 * rad(l0)).cos()
            - 0.5 * vy * vy * (4.0 * rad(l0)).sin()
            - 1.25 * e * e * (2.0 * rad(m)).sin())
        .to_degrees();
    let true_solar_min = (hour_utc * 60.0 + eq_time_min + 4.0 * longitude_deg).rem_euclid(1440.0);
    let hour_angle = rad(true_solar_min / 4.0 - 180.0);
    let lat = rad(latitude_deg.clamp(-90.0, 90.0));
    let cos_zen =
        (lat.sin() * decl.sin() + lat.cos() * decl.cos() * hour_angle.cos()).clamp(-1.0, 1.0);
    let elev = 90.0 - cos_zen.acos().to_degrees();
    // NOAA refraction correction (arcseconds), standard atmosphere.
    let refraction_arcsec = if elev > 85.0 {
        0.0
    } else if elev > 5.0 {
        let t = rad(elev).tan();
        58.1 / t - 0.07 / t.powi(3) + 0.000086 / t.powi(5)
    } else if elev > -0.575 {
        1735.0 + elev * (-518.2 + elev * (103.4 + elev * (-12.79 + elev * 0.711)))
    } else {
        -20.772 / rad(elev).tan()
    };
    let elevation = elev + refraction_arcsec / 3600.0;
    // Compass azimuth from north, clockwise (atan2 form: defined at the poles and zenith).
    let compass = (-decl.cos() * hour_angle.sin())
        .atan2(decl.sin() * lat.cos() - decl.cos() * lat.sin() * hour_angle.cos())
        .to_degrees()
        .rem_euclid(360.0);
    let azimuth = compass_to_azimuth_deg(compass);
    if elevation.is_finite() && azimuth.is_finite() { (elevation, azimuth) } else { (-90.0, 0.0) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn direction_angles_round_trip_and_compass_mapping() {
        for &(e, a) in &[(20.0f32, 35.0f32), (-5.0, 300.0), (89.0, 180.0), (0.0, 0.0)] {
            let (e2, a2) = angles_from_direction(sun_direction_from_angles(e, a));
            // f32 trig round trip: 1e-3° (asin near ±90° loses precision, hence the 89° case).
            assert!(
                (e2 - e).abs() < 2e-3
                    && (a2 - a).rem_euclid(360.0).min((a - a2).rem_euclid(360.0)) < 2e-3,
                "({e}, {a}) → ({e2}, {a2})"
            );
        }
        let dir =
            |compass: f64| sun_direction_from_angles(0.0, compass_to_azimuth_deg(compass) as f32);
        // Exact axis directions up to f32 trig rounding (1e-6).
        assert!((dir(0.0) - Vec3::NEG_Z).length() < 1e-6, "north must be −Z");
        assert!((dir(90.0) - Vec3::X).length() < 1e-6, "east must be +X");
        assert!((dir(180.0) - Vec3::Z).length() < 1e-6, "south must be +Z");
        assert!((dir(270.0) - Vec3::NEG_X).length() < 1e-6, "west must be −X");
    }

    #[test]
    fn julian_day_matches_meeus_examples() {
        // Meeus 1998, Example 7.a: 1957 Oct 4.81 = JD 2436116.31; J2000.0 = 2451545.0.
        assert!((julian_day(1957, 10, 4, 0.81 * 24.0) - 2436116.31).abs() < 1e-6, "Sputnik JD");
        assert!((julian_day(2000, 1, 1, 12.0) - 2451545.0).abs() < 1e-9, "J2000.0");
    }
}

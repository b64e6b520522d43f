//! What the sky models take from the sun's place and size alone, with no model behind it:
//! the twilight falloff the analytic models share below the horizon ([`twilight_factor`],
//! the rule [`super::model`] documents) and the default apparent size of the solar disc
//! ([`SUN_ANGULAR_DIAMETER_DEG`]). A leaf: the models, the sun and the atmosphere import it.

/// Default apparent angular diameter of the sun, degrees (Mitsuba 3 `sunsky` default).
pub const SUN_ANGULAR_DIAMETER_DEG: f32 = 0.5358;

/// Sun depression (degrees below the horizon) at which the sky becomes black.
pub const NIGHT_ELEVATION_DEG: f32 = -18.0;

/// Sky brightness multiplier for a sun at `sun_elevation_rad` (radians): 1 for e ≥ 0,
/// `10^(e_deg/2)` for −18° < e < 0, 0 for e ≤ −18° or NaN. Continuous at 0; the jump at −18°
/// is 10⁻⁹ of daylight.
#[inline]
pub fn twilight_factor(sun_elevation_rad: f32) -> f32 {
    let e = sun_elevation_rad.to_degrees();
    if e >= 0.0 {
        1.0
    } else if e > NIGHT_ELEVATION_DEG {
        10f32.powf(e * 0.5)
    } else {
        0.0
    }
}

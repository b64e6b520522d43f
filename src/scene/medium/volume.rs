//! KHR_materials_volume: the absorption coefficient and the absorbing interior medium.

use crate::scene::types::*;
use std::sync::Arc;

/// KHR_materials_volume → the absorption coefficient σ_a = −ln(c)/d per RGB channel, m⁻¹,
/// for attenuation colour `c` and attenuation distance `d`.
///
/// `None` when there is no absorbing interior: `d` is +∞ (the extension default), or every
/// channel of `c` is ≥ 1. Channels are clamped to [1e-6, 1] first (a colour of 0 would mean
/// infinite absorption; 1e-6 gives σ_a = 13.8/d), and a non-finite or non-positive `d` is
/// treated as "no attenuation"; the second value lists the fixes made (for warnings).
pub fn volume_absorption(volume: &VolumeDesc) -> (Option<[f32; 3]>, Vec<String>) {
    let mut notes = Vec::new();
    let d = volume.attenuation_distance_m;
    if d == f32::INFINITY {
        return (None, notes);
    }
    if !(d.is_finite() && d > 0.0) {
        notes.push(format!("attenuationDistance {d} is not > 0; no absorption"));
        return (None, notes);
    }
    let c = volume.attenuation_color.map(|x| {
        let y = if x.is_finite() { x.clamp(1e-6, 1.0) } else { 1.0 };
        if y != x {
            notes.push(format!("attenuationColor component {x} clamped to {y}"));
        }
        y
    });
    let sigma_a = c.map(|x| (-x.ln() / d).max(0.0));
    if sigma_a.iter().all(|&s| s == 0.0) { (None, notes) } else { (Some(sigma_a), notes) }
}

/// The absorbing interior of a transmissive KHR_materials_volume mesh: σ_a from
/// [`volume_absorption`] as RGB, σ_s = 0, isotropic phase, constant density, bounded by the
/// mesh (which stays a drawn surface: it is the glass boundary).
pub fn volume_medium(
    name: String,
    sigma_a: [f32; 3],
    mesh: Arc<MeshData>,
    transform: glam::Mat4,
) -> MediumDesc {
    MediumDesc {
        name,
        coefficients: CoefficientsDesc::Explicit {
            sigma_s: SpectrumDesc::Constant(0.0),
            sigma_a: SpectrumDesc::Rgb(sigma_a),
        },
        density: DensityDesc::Constant,
        bounds: BoundsDesc::Mesh { mesh, transform },
        phase: PhaseDesc::Isotropic,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn khr_volume_absorption() {
        let v = VolumeDesc {
            thickness_m: 1.0,
            attenuation_distance_m: 0.5,
            attenuation_color: [0.1, 0.5, 1.0],
        };
        let (s, notes) = volume_absorption(&v);
        let want = [-(0.1f32.ln()) / 0.5, -(0.5f32.ln()) / 0.5, 0.0];
        assert_eq!(s, Some(want), "−ln(c)/d per channel");
        assert!(notes.is_empty(), "no fixes: {notes:?}");
        let inf = VolumeDesc { attenuation_distance_m: f32::INFINITY, ..v };
        assert_eq!(volume_absorption(&inf).0, None, "infinite distance: no medium");
        let white = VolumeDesc { attenuation_color: [1.0; 3], ..v };
        assert_eq!(volume_absorption(&white).0, None, "white: no absorption");
        let black = VolumeDesc { attenuation_color: [0.0, 1.0, 1.0], ..v };
        let (s, notes) = volume_absorption(&black);
        assert!(s.is_some_and(|s| s[0].is_finite() && s[0] > 20.0), "black clamped: {s:?}");
        assert_eq!(notes.len(), 1, "one fix noted: {notes:?}");
    }
}

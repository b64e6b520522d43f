//! A procedural cumulus-like cloud for a [`DensityGrid`]: fBm of gradient noise shaping a
//! soft sphere.

use glam::Vec3;

use super::DensityGrid;
use crate::sampling::hash3;

/// Largest resolution per axis accepted by [`DensityGrid::procedural_cloud`].
pub const MAX_PROCEDURAL_RESOLUTION: u32 = 512;

impl DensityGrid {
    /// A procedural cumulus-like cloud: 5-octave fBm of gradient noise (Perlin 1985/2002
    /// style; own implementation below) modulating a soft sphere of radius ≈ 0.95·½ centred in
    /// the cube, remapped to densities in `[0, 1]` (1 near the core, exactly 0 outside the
    /// sphere and at the cube's faces and corners).
    ///
    /// `resolution` (voxels per axis) is clamped to `[1, MAX_PROCEDURAL_RESOLUTION]`; `seed`
    /// selects the noise lattice. Deterministic.
    pub fn procedural_cloud(resolution: u32, seed: u32) -> DensityGrid {
        let r = resolution.clamp(1, MAX_PROCEDURAL_RESOLUTION);
        Self::from_fn([r; 3], |p| cloud_density(p, seed))
    }
}

/// Cloud density at grid-local `p`, in [0, 1].
fn cloud_density(p: Vec3, seed: u32) -> f32 {
    let r = (p - Vec3::splat(0.5)).length() * 2.0; // 0 at the centre, 1 at a face centre
    let falloff = 1.0 - smoothstep(0.45, 0.95, r);
    if falloff <= 0.0 {
        return 0.0;
    }
    let n = fbm(p * 4.0, seed, 5);
    ((falloff * (1.0 + 1.5 * n) - 0.35) / 0.65).clamp(0.0, 1.0)
}

/// Cubic Hermite step from 0 at `e0` to 1 at `e1`.
fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Fractional Brownian motion: `Σ 0.5^o · noise(2^o p)` normalised by `Σ 0.5^o`, in ≈ [−1, 1].
fn fbm(p: Vec3, seed: u32, octaves: u32) -> f32 {
    let (mut sum, mut amp, mut norm, mut freq) = (0.0, 1.0, 0.0, 1.0);
    for o in 0..octaves {
        sum += amp * gradient_noise(p * freq, seed.wrapping_add(o.wrapping_mul(0x9E37)));
        norm += amp;
        amp *= 0.5;
        freq *= 2.0;
    }
    sum / norm
}

/// 3D gradient noise: at each lattice corner a pseudo-random gradient from the 12 cube-edge
/// directions (Perlin 2002, "Improving Noise"), dotted with the offset and blended with the
/// quintic fade `6t⁵ − 15t⁴ + 10t³`. Lattice hashing uses [`hash3`]. Range ≈ [−1, 1].
fn gradient_noise(p: Vec3, seed: u32) -> f32 {
    const GRADIENTS: [[f32; 3]; 12] = [
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
        [1.0, -1.0, 0.0],
        [-1.0, -1.0, 0.0],
        [1.0, 0.0, 1.0],
        [-1.0, 0.0, 1.0],
        [1.0, 0.0, -1.0],
        [-1.0, 0.0, -1.0],
        [0.0, 1.0, 1.0],
        [0.0, -1.0, 1.0],
        [0.0, 1.0, -1.0],
        [0.0, -1.0, -1.0],
    ];
    let cell = p.floor();
    let f = p - cell;
    let fade = |t: f32| t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
    let (u, v, w) = (fade(f.x), fade(f.y), fade(f.z));
    let (ix, iy, iz) = (cell.x as i64, cell.y as i64, cell.z as i64);
    let corner = |dx: i64, dy: i64, dz: i64| {
        let h = hash3((ix + dx) as u64 ^ ((seed as u64) << 32), (iy + dy) as u64, (iz + dz) as u64);
        let g = GRADIENTS[(h % 12) as usize];
        let o = f - Vec3::new(dx as f32, dy as f32, dz as f32);
        g[0] * o.x + g[1] * o.y + g[2] * o.z
    };
    let lerp = |a: f32, b: f32, t: f32| a + t * (b - a);
    let x00 = lerp(corner(0, 0, 0), corner(1, 0, 0), u);
    let x10 = lerp(corner(0, 1, 0), corner(1, 1, 0), u);
    let x01 = lerp(corner(0, 0, 1), corner(1, 0, 1), u);
    let x11 = lerp(corner(0, 1, 1), corner(1, 1, 1), u);
    lerp(lerp(x00, x10, v), lerp(x01, x11, v), w)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn procedural_cloud_is_in_unit_range_and_deterministic() {
        let g = DensityGrid::procedural_cloud(32, 7);
        assert_eq!(g.resolution(), [32, 32, 32], "resolution");
        assert!(g.voxels().iter().all(|&v| (0.0..=1.0).contains(&v)), "values in [0, 1]");
        let filled =
            g.voxels().iter().filter(|&&v| v > 0.0).count() as f32 / g.voxels().len() as f32;
        // A cloud, not a cube or nothing: the sphere of radius 0.475 is 45 % of the cube and
        // noise carves it; accept 5–45 % non-empty voxels.
        assert!((0.05..0.45).contains(&filled), "fill fraction {filled}");
        assert!(g.max_density() > 0.9, "dense core, max {}", g.max_density());
        assert_eq!(g.voxel(0, 0, 0), 0.0, "corners are empty");
        assert_eq!(DensityGrid::procedural_cloud(32, 7), g, "deterministic");
        assert_ne!(DensityGrid::procedural_cloud(32, 8), g, "seed changes the cloud");
        assert_eq!(
            DensityGrid::procedural_cloud(0, 1).resolution(),
            [1, 1, 1],
            "resolution clamped up"
        );
    }
}

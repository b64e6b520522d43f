//! Participating media as a scene describes them: coefficients, density, bounds, phase.

use super::MeshData;
use glam::Mat4;
use std::path::PathBuf;
use std::sync::Arc;

/// A spectrum given in a scene description (a coefficient in m⁻¹, per wavelength).
#[derive(Clone, Debug, PartialEq)]
pub enum SpectrumDesc {
    /// The same value at every wavelength.
    Constant(f32),
    /// Linear Rec.709 RGB, upsampled to a smooth spectrum (values may exceed 1).
    Rgb([f32; 3]),
    /// Tabulated (wavelength nm, value) pairs, linearly interpolated, clamped at the ends.
    Table(Vec<[f32; 2]>),
}

/// How a medium's coefficients are given.
#[derive(Clone, Debug, PartialEq)]
pub enum CoefficientsDesc {
    /// Scattering and absorption coefficients, m⁻¹ (≥ 0).
    Explicit {
        /// σ_s, m⁻¹.
        sigma_s: SpectrumDesc,
        /// σ_a, m⁻¹.
        sigma_a: SpectrumDesc,
    },
    /// Meteorological visibility (Koschmieder: σ_t(550 nm) = 3.912 / V) with an Ångström
    /// exponent for the wavelength dependence σ_t(λ) = σ_t(550) (λ/550)^−α, split by the
    /// single-scattering albedo.
    Visibility {
        /// Visibility, m (> 0).
        visibility_m: f32,
        /// Ångström exponent α (0 = grey fog, ≈1.3 = continental haze).
        angstrom_exponent: f32,
        /// Single-scattering albedo in [0, 1].
        albedo: f32,
    },
    /// Clear air: Rayleigh scattering at sea level (∝ λ⁻⁴), times `scale`; no absorption.
    RayleighAir {
        /// Multiplier (1 = sea-level standard atmosphere).
        scale: f32,
    },
}

/// Where a medium's density comes from (multiplies the coefficients).
#[derive(Clone, Debug, PartialEq)]
pub enum DensityDesc {
    /// Density 1 everywhere inside the bounds.
    Constant,
    /// Exponential height fog: ρ(h) = exp(−(h − base_height) / scale_height), h = world y.
    Height {
        /// Height where ρ = 1, m.
        base_height_m: f32,
        /// Scale height H, m (> 0).
        scale_height_m: f32,
    },
    /// A voxel grid read from a file (documented raw format or OpenVDB), mapped onto the
    /// bounds.
    GridFile(PathBuf),
    /// A procedural noise cloud filling the bounds.
    Noise {
        /// Voxels per side.
        resolution: u32,
        /// Seed.
        seed: u32,
    },
}

/// Where a medium is.
#[derive(Clone, Debug)]
pub enum BoundsDesc {
    /// Everywhere.
    Infinite,
    /// Inside the box [−0.5, 0.5]³ mapped by `transform` (local → world).
    Box {
        /// Unit box → world.
        transform: Mat4,
    },
    /// Inside a closed mesh (e.g. a Blender fog volume); the mesh is not drawn.
    Mesh {
        /// The boundary mesh (local space).
        mesh: Arc<MeshData>,
        /// Local → world.
        transform: Mat4,
    },
}

/// Phase function of a medium.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PhaseDesc {
    /// Isotropic.
    Isotropic,
    /// Rayleigh.
    Rayleigh,
    /// Henyey–Greenstein with asymmetry g in (−1, 1).
    HenyeyGreenstein {
        /// Asymmetry.
        g: f32,
    },
    /// Approximate Mie (Jendersie & d'Eon 2023) for water droplets of this diameter.
    Mie {
        /// Droplet diameter, µm (≈ 5–50 for fog and clouds).
        droplet_diameter_um: f32,
    },
}

/// A participating medium as a scene describes it.
#[derive(Clone, Debug)]
pub struct MediumDesc {
    /// Name (node name, `[[medium]]` name).
    pub name: String,
    /// Coefficients (before the density multiplier).
    pub coefficients: CoefficientsDesc,
    /// Density field.
    pub density: DensityDesc,
    /// Extent.
    pub bounds: BoundsDesc,
    /// Phase function.
    pub phase: PhaseDesc,
}

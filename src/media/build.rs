//! Scene descriptions of media ([`MediumDesc`]) → runtime media ([`Medium`]).

use std::path::Path;
use std::sync::Arc;

use glam::{Affine3A, Mat4};

use super::coefficients::CoefficientSpectrum;
use super::coefficients::CoefficientTable;
use super::grid::DensityGrid;
use super::height::HeightFog;
use super::majorant::MajorantGrid;
use super::medium::{Density, Medium, MediumBounds};
use super::phase::PhaseFunction;
use super::tracking::{MAX_MEDIA, MediaSet};
use crate::accel::{Placement, SceneGeometry};
use crate::scene::{
    BoundsDesc, CoefficientsDesc, DensityDesc, MediumDesc, PhaseDesc, SpectrumDesc,
};
use crate::spectral::RgbUnboundedSpectrum;

fn spectrum(s: &SpectrumDesc) -> CoefficientSpectrum {
    match s {
        SpectrumDesc::Constant(v) => CoefficientSpectrum::Constant(v.max(0.0)),
        SpectrumDesc::Rgb(c) => CoefficientSpectrum::Rgb(RgbUnboundedSpectrum::new(
            glam::Vec3::from(*c).max(glam::Vec3::ZERO),
        )),
        SpectrumDesc::Table(t) => table_spectrum(t),
    }
}

/// Resample (nm, value) pairs onto the coefficient table's uniform 10 nm grid over
/// 360–830 nm (linear interpolation, end values held).
fn table_spectrum(pairs: &[[f32; 2]]) -> CoefficientSpectrum {
    const STEP: f32 = 10.0;
    let n = ((830.0 - 360.0) / STEP) as usize + 1;
    let at = |l: f32| -> f32 {
        match pairs.iter().position(|p| p[0] >= l) {
            None => pairs.last().map_or(0.0, |p| p[1]),
            Some(0) => pairs[0][1],
            Some(i) => {
                let (a, b) = (pairs[i - 1], pairs[i]);
                let t = if b[0] > a[0] { (l - a[0]) / (b[0] - a[0]) } else { 0.0 };
                a[1] + (b[1] - a[1]) * t
            }
        }
    };
    let values: Vec<f32> = (0..n).map(|i| at(360.0 + STEP * i as f32).max(0.0)).collect();
    CoefficientSpectrum::Table(CoefficientTable::new(360.0, STEP, &values))
}

/// The world AABB of `mesh` if the mesh *is* that box: every vertex on a corner of the
/// box, every triangle lying in one of its six faces, and the faces covering the box's
/// surface area exactly once (so an open or partial box is not mistaken for a closed one).
fn box_of_mesh(mesh: &crate::scene::MeshData, transform: Mat4) -> Option<(glam::Vec3, glam::Vec3)> {
    let pts: Vec<glam::Vec3> =
        mesh.positions.iter().map(|&p| transform.transform_point3(p)).collect();
    let (lo, hi) = pts.iter().fold(
        (glam::Vec3::splat(f32::INFINITY), glam::Vec3::splat(f32::NEG_INFINITY)),
        |(a, b), &p| (a.min(p), b.max(p)),
    );
    let ext = hi - lo;
    if !(ext.min_element() > 0.0) || !ext.is_finite() {
        return None;
    }
    let tol = 1e-5 * ext.max_element();
    let on = |v: f32, a: f32, b: f32| (v - a).abs() <= tol || (v - b).abs() <= tol;
    if !pts.iter().all(|p| on(p.x, lo.x, hi.x) && on(p.y, lo.y, hi.y) && on(p.z, lo.z, hi.z)) {
        return None;
    }
    let mut area = 0.0f64;
    for t in mesh.indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| pts.get(i as usize).copied());
        let (Some(a), Some(b), Some(c)) = (a, b, c) else { return None };
        // All three corners on one common face plane.
        let face = (0..3).any(|k| {
            let (l, h) = (lo[k], hi[k]);
            [a[k], b[k], c[k]].iter().all(|&v| (v - l).abs() <= tol)
                || [a[k], b[k], c[k]].iter().all(|&v| (v - h).abs() <= tol)
        });
        if !face {
            return None;
        }
        area += 0.5 * (b - a).cross(c - a).length() as f64;
    }
    let surface = 2.0
        * (ext.x as f64 * ext.y as f64 + ext.y as f64 * ext.z as f64 + ext.z as f64 * ext.x as f64);
    ((area - surface).abs() <= 1e-4 * surface).then_some((lo, hi))
}

fn affine(m: Mat4) -> Option<Affine3A> {
    let a = Affine3A::from_mat4(m);
    let inv = a.inverse();
    inv.is_finite().then_some(inv)
}

/// Build one medium. `base_dir` resolves relative grid files.
pub fn build_medium(desc: &MediumDesc, base_dir: &Path) -> Result<Medium, String> {
    let name = desc.name.clone();
    let (sigma_s, sigma_a) = match &desc.coefficients {
        CoefficientsDesc::Explicit { sigma_s, sigma_a } => (spectrum(sigma_s), spectrum(sigma_a)),
        CoefficientsDesc::Visibility { visibility_m, angstrom_exponent, albedo } => {
            let CoefficientSpectrum::Angstrom { beta_550, alpha } =
                CoefficientSpectrum::from_visibility(*visibility_m, *angstrom_exponent)
            else {
                return Err(format!(
                    "medium '{name}': visibility did not give an Ångström spectrum"
                ));
            };
            let albedo = albedo.clamp(0.0, 1.0);
            (
                CoefficientSpectrum::Angstrom { beta_550: beta_550 * albedo, alpha },
                CoefficientSpectrum::Angstrom { beta_550: beta_550 * (1.0 - albedo), alpha },
            )
        }
        CoefficientsDesc::RayleighAir { scale } => (
            CoefficientSpectrum::Rayleigh { scale: scale.max(0.0) },
            CoefficientSpectrum::Constant(0.0),
        ),
    };
    let bounds = match &desc.bounds {
        BoundsDesc::Infinite => MediumBounds::Infinite,
        BoundsDesc::Box { transform } => MediumBounds::Box {
            world_to_local: affine(*transform)
                .ok_or_else(|| format!("medium '{name}': its box transform is singular"))?,
        },
        BoundsDesc::Mesh { mesh, transform } if box_of_mesh(mesh, *transform).is_some() => {
            // A closed box mesh (Blender's usual fog volume) is exactly its box: slab tests
            // instead of ray casts against the boundary.
            let (lo, hi) =
                box_of_mesh(mesh, *transform).unwrap_or((glam::Vec3::ZERO, glam::Vec3::ONE));
            let unit_to_world = Mat4::from_translation(0.5 * (lo + hi)) * Mat4::from_scale(hi - lo);
            MediumBounds::Box {
                world_to_local: affine(unit_to_world)
                    .ok_or_else(|| format!("medium '{name}': its box is degenerate"))?,
            }
        }
        BoundsDesc::Mesh { mesh, transform } => {
            let g =
                SceneGeometry::build(&[Placement { mesh: mesh.clone(), transform: *transform }]);
            if g.is_empty() {
                return Err(format!("medium '{name}': its boundary mesh has no triangles"));
            }
            MediumBounds::Mesh(Arc::new(g))
        }
    };
    let density = match &desc.density {
        DensityDesc::Constant => Density::Constant,
        DensityDesc::Height { base_height_m, scale_height_m } => {
            if !(*scale_height_m > 0.0) {
                return Err(format!("medium '{name}': scale height must be > 0 m"));
            }
            Density::Height(HeightFog {
                base_height_m: *base_height_m,
                scale_height_m: *scale_height_m,
            })
        }
        DensityDesc::GridFile(path) => {
            let p = if path.is_absolute() { path.clone() } else { base_dir.join(path) };
            let grid = load_grid(&p)?;
            grid_density(&name, grid, &bounds)?
        }
        DensityDesc::Noise { resolution, seed } => grid_density(
            &name,
            DensityGrid::procedural_cloud((*resolution).clamp(4, 512), *seed),
            &bounds,
        )?,
    };
    let phase = match desc.phase {
        PhaseDesc::Isotropic => PhaseFunction::Isotropic,
        PhaseDesc::Rayleigh => PhaseFunction::rayleigh(),
        PhaseDesc::HenyeyGreenstein { g } => PhaseFunction::henyey_greenstein(g),
        PhaseDesc::Mie { droplet_diameter_um } => PhaseFunction::mie_droplets(droplet_diameter_um),
    };
    Ok(Medium { name, sigma_a, sigma_s, density, bounds, phase })
}

fn load_grid(path: &Path) -> Result<DensityGrid, String> {
    #[cfg(feature = "vdb")]
    if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("vdb")) {
        return DensityGrid::from_vdb_file(path).map_err(|e| e.to_string());
    }
    DensityGrid::from_raw_file(path).map_err(|e| e.to_string())
}

fn grid_density(name: &str, grid: DensityGrid, bounds: &MediumBounds) -> Result<Density, String> {
    if !matches!(bounds, MediumBounds::Box { .. }) {
        return Err(format!("medium '{name}': a voxel grid needs box bounds"));
    }
    let majorants = MajorantGrid::from_grid(&grid);
    Ok(Density::Grid { grid: Arc::new(grid), majorants: Arc::new(majorants) })
}

/// Build all media of a scene.
pub fn build_media(descs: &[MediumDesc], base_dir: &Path) -> Result<MediaSet, String> {
    if descs.len() > MAX_MEDIA {
        return Err(format!(
            "{} media in the scene; at most {MAX_MEDIA} are supported",
            descs.len()
        ));
    }
    let media = descs.iter().map(|d| build_medium(d, base_dir)).collect::<Result<Vec<_>, _>>()?;
    Ok(MediaSet::new(media))
}

//! OpenVDB import: resample the float grid `density` of a `.vdb` file into a dense
//! [`DensityGrid`] (feature `vdb`, on by default; reader: the `vdb-rs` crate, MIT).
//!
//! # Resampling
//! * The dense grid spans the **index-space bounding box of the active values** (voxels and
//!   active tiles), `[min, max]`, so dense voxel `i` along an axis covers VDB index `min + i`
//!   when no downsampling is needed. Inactive space is the background, taken as 0.
//! * When the box is larger than `max_resolution` voxels along an axis, that axis is
//!   **box-filtered**: dense voxel `c` averages the `⌈(c+1)·n/r⌉ − ⌈c·n/r⌉` VDB voxels that map
//!   to it (inactive ones count as 0), which preserves the integrated density (the mass).
//! * Negative and non-finite VDB values are clamped to 0 (level-set grids are not densities).
//! * [`VdbPlacement`] gives the world-space box the unit cube maps to: voxel centres follow
//!   OpenVDB's convention (index `(i, j, k)` is the centre of a voxel), so the cube spans
//!   index `[min − ½, max + ½]` through the file's linear (scale + translate) transform.
//!
//! `vdb-rs` has unfinished-feature and indexing panics on some unsupported or malformed inputs; they are
//! caught and reported as [`GridErrorKind::Vdb`]. Its allocation sizes come from the file, so
//! a hostile file could still exhaust memory (an abort, not a panic); only open trusted files.

use std::path::Path;

use glam::Vec3;

use super::grid::{DensityGrid, GridError, GridErrorKind};

/// The first 8 bytes of every OpenVDB file.
const VDB_MAGIC: [u8; 8] = [0x20, 0x42, 0x44, 0x56, 0, 0, 0, 0];

/// Default bound on the dense resolution per axis for [`DensityGrid::from_vdb_file`].
pub const DEFAULT_VDB_MAX_RESOLUTION: u32 = 256;

/// Where a VDB-derived grid's unit cube lies in the file's world space (units of the file,
/// usually m): grid-local `p ∈ [0, 1]³` ↔ world `world_min + p · (world_max − world_min)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VdbPlacement {
    /// World position of grid-local (0, 0, 0).
    pub world_min: Vec3,
    /// World position of grid-local (1, 1, 1).
    pub world_max: Vec3,
    /// Active-value index bounding box, inclusive (`[min, max]` per axis).
    pub index_min: [i32; 3],
    /// See [`Self::index_min`].
    pub index_max: [i32; 3],
}

/// Fine indices `[ceil(c·n/r), ceil((c+1)·n/r))` (0-based) that map to dense cell `c`.
#[inline]
fn fine_range(c: u64, n: u64, r: u64) -> (u64, u64) {
    ((c * n).div_ceil(r), ((c + 1) * n).div_ceil(r))
}

/// Dense cell of fine index `f` (0-based) when `n` fine voxels map to `r` cells.
#[inline]
fn dense_cell(f: u64, n: u64, r: u64) -> u64 {
    (f * r / n).min(r - 1)
}

impl DensityGrid {
    /// Read the float grid named `density` of an OpenVDB file, resampled densely with at most
    /// [`DEFAULT_VDB_MAX_RESOLUTION`] voxels per axis (see the module docs).
    pub fn from_vdb_file(path: impl AsRef<Path>) -> Result<DensityGrid, GridError> {
        Self::from_vdb_file_with(path, DEFAULT_VDB_MAX_RESOLUTION).map(|(g, _)| g)
    }

    /// [`Self::from_vdb_file`] with an explicit per-axis bound `max_resolution` (clamped to
    /// `[1, 1024]`, and lowered further so the total stays ≤ [`super::grid::MAX_VOXELS`]), also
    /// returning the world placement of the unit cube.
    pub fn from_vdb_file_with(
        path: impl AsRef<Path>,
        max_resolution: u32,
    ) -> Result<(DensityGrid, VdbPlacement), GridError> {
        let path = path.as_ref();
        let err = |k: GridErrorKind| GridError { path: path.to_path_buf(), kind: k };
        let mut file = std::fs::File::open(path).map_err(|e| err(e.into()))?;
        // OpenVDB magic: the i64 0x56444220 (" BDV"), little-endian. vdb-rs 0.6 does not
        // reject other values itself, so check here before handing it the file.
        let mut magic = [0u8; 8];
        if std::io::Read::read_exact(&mut file, &mut magic).is_err() || magic != VDB_MAGIC {
            return Err(err(GridErrorKind::Vdb("not an OpenVDB file (bad magic bytes)".into())));
        }
        std::io::Seek::rewind(&mut file).map_err(|e| err(e.into()))?;
        // vdb-rs may panic on unsupported content; keep the "no panics" contract.
        let items = std::panic::catch_unwind(move || read_density_items(file))
            .map_err(|_| {
                err(GridErrorKind::Vdb(
                    "the VDB reader panicked (unsupported or corrupt file)".into(),
                ))
            })?
            .map_err(err)?;
        resample(&items, max_resolution).map_err(err)
    }
}

/// Active values of the `density` grid: (index-space origin, value, edge length in voxels),
/// plus the index → world map as (scale, translation).
struct DensityItems {
    items: Vec<([i32; 3], f32, u32)>,
    scale: [f64; 3],
    translation: [f64; 3],
}

fn read_density_items(file: std::fs::File) -> Result<DensityItems, GridErrorKind> {
    let vdb = |e: vdb_rs::ParseError| GridErrorKind::Vdb(e.to_string());
    let mut reader = vdb_rs::VdbReader::new(std::io::BufReader::new(file)).map_err(vdb)?;
    let Some(desc) = reader.grid_descriptors.get("density") else {
        let mut names = reader.available_grids();
        names.sort();
        return Err(GridErrorKind::Vdb(format!("no grid named \"density\" (grids: {names:?})")));
    };
    if !desc.grid_type.contains("float") {
        return Err(GridErrorKind::Vdb(format!(
            "grid \"density\" has type {}, expected a float tree",
            desc.grid_type
        )));
    }
    let grid = reader.read_grid::<f32>("density").map_err(vdb)?;
    let (scale, translation) = match grid.transform {
        vdb_rs::Map::UniformScaleMap { scale_values, .. } => (scale_values.to_array(), [0.0; 3]),
        vdb_rs::Map::ScaleTranslateMap { scale_values, translation, .. } => {
            (scale_values.to_array(), translation.to_array())
        }
    };
    let items = grid
        .iter()
        .map(|(c, v, level)| {
            let size = level.scale() as u32; // 1 (voxel), 8 (leaf tile), 128 (internal tile)
            let c = c.to_array().map(|x| x as i32);
            (c, v, size)
        })
        .collect();
    Ok(DensityItems { items, scale, translation })
}

fn resample(
    d: &DensityItems,
    max_resolution: u32,
) -> Result<(DensityGrid, VdbPlacement), GridErrorKind> {
    let mut lo = [i64::MAX; 3];
    let mut hi = [i64::MIN; 3];
    for &(c, v, s) in &d.items {
        if v.is_nan() || v <= 0.0 {
            continue; // zero, negative or NaN: contributes nothing
        }
        for a in 0..3 {
            lo[a] = lo[a].min(c[a] as i64);
            hi[a] = hi[a].max(c[a] as i64 + s as i64 - 1);
        }
    }
    if lo[0] > hi[0] {
        return Err(GridErrorKind::Vdb("grid \"density\" has no positive active values".into()));
    }
    let n = [0, 1, 2].map(|a| (hi[a] - lo[a] + 1) as u64);
    let mut max_r = max_resolution.clamp(1, 1024) as u64;
    let mut r = n.map(|x| x.min(max_r));
    while r[0] * r[1] * r[2] > super::grid::MAX_VOXELS {
        max_r = (max_r * 3 / 4).max(1);
        r = n.map(|x| x.min(max_r));
    }
    let mut sum = vec![0.0f64; (r[0] * r[1] * r[2]) as usize];
    for &(c, v, s) in &d.items {
        if v.is_nan() || v <= 0.0 {
            continue;
        }
        let v = v.min(f32::MAX) as f64;
        // Per axis: the dense cells the item's fine range [f0, f1] touches and the overlap.
        let f0 = [0, 1, 2].map(|a| (c[a] as i64 - lo[a]) as u64);
        let cells = |a: usize| {
            let (c0, c1) =
                (dense_cell(f0[a], n[a], r[a]), dense_cell(f0[a] + s as u64 - 1, n[a], r[a]));
            (c0..=c1).map(move |cc| {
                let (g0, g1) = fine_range(cc, n[a], r[a]);
                let overlap = (f0[a] + s as u64).min(g1).saturating_sub(f0[a].max(g0));
                (cc, overlap as f64)
            })
        };
        for (cz, wz) in cells(2) {
            for (cy, wy) in cells(1) {
                for (cx, wx) in cells(0) {
                    let idx = ((cz * r[1] + cy) * r[0] + cx) as usize;
                    if let Some(slot) = sum.get_mut(idx) {
                        *slot += v * wx * wy * wz;
                    }
                }
            }
        }
    }
    // Average over the fine voxels of each dense cell.
    let count = |a: usize, c: u64| {
        let (g0, g1) = fine_range(c, n[a], r[a]);
        (g1 - g0) as f64
    };
    let mut data = Vec::with_capacity(sum.len());
    for cz in 0..r[2] {
        for cy in 0..r[1] {
            for cx in 0..r[0] {
                let idx = ((cz * r[1] + cy) * r[0] + cx) as usize;
                let w = count(0, cx) * count(1, cy) * count(2, cz);
                data.push((sum[idx] / w.max(1.0)) as f32);
            }
        }
    }
    let grid = DensityGrid::new(r[0] as u32, r[1] as u32, r[2] as u32, data)?;
    let world = |a: usize, idx: f64| (idx * d.scale[a] + d.translation[a]) as f32;
    let placement = VdbPlacement {
        world_min: Vec3::from_array([0, 1, 2].map(|a| world(a, lo[a] as f64 - 0.5))),
        world_max: Vec3::from_array([0, 1, 2].map(|a| world(a, hi[a] as f64 + 0.5))),
        index_min: lo.map(|x| x as i32),
        index_max: hi.map(|x| x as i32),
    };
    Ok((grid, placement))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Where the OpenUSD test-environment VDBs may live: inside the crate, or the shared
    /// asset folder of this workspace.
    const DIRS: [&str; 2] = [
        concat!(env!("CARGO_MANIFEST_DIR"), "/assets/volumes/openusd-testenv"),
        "/work/shared/assets/volumes/openusd-testenv",
    ];

    fn asset(name: &str) -> Option<std::path::PathBuf> {
        // The assets may be absent from a checkout; skip (with a note) rather than fail.
        let found = DIRS.iter().map(|d| Path::new(d).join(name)).find(|p| p.exists());
        if found.is_none() {
            eprintln!("skipping: {name} not found in {DIRS:?}");
        }
        found
    }

    #[test]
    fn vdb_smoke_loads_at_native_resolution() {
        let Some(p) = asset("smoke_000002.vdb") else { return };
        let (g, place) = DensityGrid::from_vdb_file_with(&p, 256).expect("smoke loads");
        // Active bbox of this file, checked against its own file_bbox metadata: (1,1,11)–(51,49,90).
        assert_eq!(g.resolution(), [51, 49, 80], "native resolution");
        assert_eq!((place.index_min, place.index_max), ([1, 1, 11], [51, 49, 90]), "index bbox");
        // Values are smoke densities in (0, 1]; 71983 active voxels (file_voxel_count), mean
        // 0.365 over active voxels: the dense mean is that times the active fraction.
        assert!(g.max_density() > 0.5 && g.max_density() <= 1.0, "max {}", g.max_density());
        let total: f64 = g.voxels().iter().map(|&v| v as f64).sum();
        // 71983 · 0.36525 ≈ 26292 (printed by an independent iteration); 1e-3 covers f32 sums.
        assert!((total / 26292.0 - 1.0).abs() < 1e-3, "total density {total}");
        assert!(place.world_max.x > place.world_min.x, "placement ordered");
    }

    #[test]
    fn vdb_downsampling_preserves_mass() {
        let Some(p) = asset("densityAndHeat.vdb") else { return };
        let (full, _) = DensityGrid::from_vdb_file_with(&p, 1024).expect("loads");
        let (small, place) = DensityGrid::from_vdb_file_with(&p, 16).expect("loads");
        assert!(small.resolution().iter().all(|&r| r <= 16), "bounded: {:?}", small.resolution());
        let n = full.resolution().map(|x| x as u64);
        let r = small.resolution().map(|x| x as u64);
        let full_mass: f64 = full.voxels().iter().map(|&v| v as f64).sum();
        // Each dense voxel is the mean of its fine voxels: weight it by their count.
        let mut small_mass = 0.0;
        for cz in 0..r[2] {
            for cy in 0..r[1] {
                for cx in 0..r[0] {
                    let w: u64 = [(0, cx), (1, cy), (2, cz)]
                        .iter()
                        .map(|&(a, c)| {
                            let (g0, g1) = fine_range(c, n[a], r[a]);
                            g1 - g0
                        })
                        .product();
                    small_mass += small.voxel(cx as i64, cy as i64, cz as i64) as f64 * w as f64;
                }
            }
        }
        // Box filtering preserves the integrated density exactly up to f32 storage (1e-5).
        assert!((small_mass / full_mass - 1.0).abs() < 1e-5, "mass {small_mass} vs {full_mass}");
        assert!(small.max_density() <= full.max_density(), "averaging cannot raise the max");
        assert_eq!(place.index_min, [1, 1, 31], "index bbox min");
    }

    #[test]
    fn vdb_bad_files_are_errors_not_panics() {
        let dir = std::env::temp_dir().join(format!("brume-media-vdb-{}", std::process::id()));
        let _ = std::fs::create_dir_all(&dir);
        let mut cases: Vec<(&str, Vec<u8>)> =
            vec![("empty", vec![]), ("garbage", b"this is not a vdb file at all".to_vec())];
        if let Some(p) = asset("smoke_000002.vdb") {
            let bytes = std::fs::read(p).expect("read asset");
            for cut in [8usize, 64, 300, 4096, bytes.len() / 2] {
                cases.push(("truncated", bytes[..cut.min(bytes.len())].to_vec()));
            }
        }
        for (i, (name, bytes)) in cases.into_iter().enumerate() {
            let path = dir.join(format!("bad_{i}_{name}.vdb"));
            std::fs::write(&path, &bytes).expect("write fixture");
            let e = DensityGrid::from_vdb_file(&path).expect_err(name);
            assert!(
                e.to_string().contains(&*path.to_string_lossy()),
                "{name}: path in message: {e}"
            );
            let _ = std::fs::remove_file(&path);
        }
        assert!(DensityGrid::from_vdb_file("/nonexistent/x.vdb").is_err(), "missing file");
    }
}

//! Image files: float32 RGB OpenEXR (linear Rec. 709, the film's physical output) and 8-bit
//! sRGB PNG (the developed image), or RGBA with a transparent film (premultiplied EXR,
//! straight-alpha PNG), all written atomically, plus an EXR reader for
//! environment maps, tests, accuracy studies and reference images (e.g. Mitsuba renders).
//! A leaf: it knows pixels and files, not the film or the sky; [`crate::film`] re-exports it.
//!
//! Atomic write protocol: the data goes to a temporary file `.<name>.tmp-<pid>-<n>` in the
//! destination's directory (same file system, so `rename` is atomic), which is `fsync`ed
//! and then renamed over `path`. On any error the temporary is removed and `path` is left as
//! it was: readers never see a truncated image, and no stray temporaries remain.

use std::fs::{self, File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use glam::Vec3;
use thiserror::Error;

/// Errors from reading or writing image files; every variant names the file.
#[derive(Debug, Error)]
pub enum OutputError {
    /// File-system error (create, write, sync, rename, open).
    #[error("I/O error on {}: {source}", path.display())]
    Io {
        /// The destination (or source) path.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// OpenEXR encoding or decoding error.
    #[error("EXR error on {}: {source}", path.display())]
    Exr {
        /// The destination (or source) path.
        path: PathBuf,
        /// The underlying error.
        source: exr::error::Error,
    },
    /// PNG encoding error.
    #[error("PNG error on {}: {source}", path.display())]
    Png {
        /// The destination path.
        path: PathBuf,
        /// The underlying error.
        source: image::ImageError,
    },
    /// The pixel buffer does not hold `width × height` pixels.
    #[error("{}: {len} pixels given for a {width}×{height} image", path.display())]
    SizeMismatch {
        /// The destination path.
        path: PathBuf,
        /// Requested width.
        width: u32,
        /// Requested height.
        height: u32,
        /// Pixels supplied.
        len: usize,
    },
    /// The path cannot be written (checked before rendering by [`check_writable`]).
    #[error("cannot write {}: {reason}", path.display())]
    NotWritable {
        /// The destination path.
        path: PathBuf,
        /// Why (the directory is missing, not writable, or the path is a directory).
        reason: String,
    },
    /// The path has no file name (e.g. `/` or `..`).
    #[error("{} is not a file path", path.display())]
    InvalidPath {
        /// The offending path.
        path: PathBuf,
    },
}

static TMP_COUNTER: AtomicU64 = AtomicU64::new(0);

fn io_err(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io { path: path.to_path_buf(), source }
}

fn check_size(path: &Path, width: u32, height: u32, len: usize) -> Result<(), OutputError> {
    if width as usize * height as usize != len || width == 0 || height == 0 {
        return Err(OutputError::SizeMismatch { path: path.to_path_buf(), width, height, len });
    }
    Ok(())
}

/// Run `write` on a fresh temporary next to `path`, fsync, rename over `path`; remove the
/// temporary on any failure.
fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut File) -> Result<(), OutputError>,
) -> Result<(), OutputError> {
    let Some(name) = path.file_name() else {
        return Err(OutputError::InvalidPath { path: path.to_path_buf() });
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let n = TMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp = dir.join(format!(".{}.tmp-{}-{n}", name.to_string_lossy(), std::process::id()));
    let mut file =
        OpenOptions::new().write(true).create_new(true).open(&tmp).map_err(io_err(path))?;
    let result = write(&mut file)
        .and_then(|()| file.sync_all().map_err(io_err(path)))
        .and_then(|()| fs::rename(&tmp, path).map_err(io_err(path)));
    drop(file);
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    } else if let Ok(d) = File::open(dir) {
        // Persist the rename itself (best effort: not every platform can fsync a directory).
        let _ = d.sync_all();
    }
    result
}

/// Check, before rendering, that an image can be written to `path`: it names a file (not a
/// directory), its directory exists, and a file can be created there. The probe is a
/// temporary file next to `path`, removed at once; `path` itself is not touched (an existing
/// image stays until the render replaces it atomically).
pub fn check_writable(path: &Path) -> Result<(), OutputError> {
    let not = |reason: String| OutputError::NotWritable { path: path.to_path_buf(), reason };
    let Some(name) = path.file_name() else {
        return Err(OutputError::InvalidPath { path: path.to_path_buf() });
    };
    if path.is_dir() {
        return Err(not("it is a directory".into()));
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        let why = if dir.exists() { "is not a directory" } else { "does not exist" };
        return Err(not(format!("the directory {} {why}", dir.display())));
    }
    let n = TMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    let probe = dir.join(format!(".{}.probe-{}-{n}", name.to_string_lossy(), std::process::id()));
    match OpenOptions::new().write(true).create_new(true).open(&probe) {
        Ok(f) => {
            drop(f);
            let _ = fs::remove_file(&probe);
            Ok(())
        }
        Err(e) => Err(not(format!("cannot create a file in {}: {e}", dir.display()))),
    }
}

/// Write `bytes` to `path` atomically (reports, CSV tables, encoded plots).
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_atomically(path, |file| file.write_all(bytes).map_err(io_err(path)))
}

/// Write a linear Rec. 709 image (row-major, row 0 = top) as a float32 RGB OpenEXR file,
/// atomically. Values are stored unchanged (no exposure, no clipping).
pub fn write_exr(
    path: &Path,
    width: u32,
    height: u32,
    linear_srgb: &[Vec3],
) -> Result<(), OutputError> {
    use exr::prelude::{Image, SpecificChannels, Vec2, WritableImage};
    check_size(path, width, height, linear_srgb.len())?;
    let w = width as usize;
    write_atomically(path, |file| {
        let channels = SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
            let c = linear_srgb[y * w + x];
            (c.x, c.y, c.z)
        });
        Image::from_channels((w, height as usize), channels)
            .write()
            .to_unbuffered(&mut *file)
            .map_err(|source| OutputError::Exr { path: path.to_path_buf(), source })
    })
}

/// Write a linear Rec. 709 image with coverage (row-major, row 0 = top) as a float32 RGBA
/// OpenEXR file, atomically: `linear_srgb` premultiplied by `alpha` (α in [0, 1]), the
/// OpenEXR convention. Values are stored unchanged.
pub fn write_exr_rgba(
    path: &Path,
    width: u32,
    height: u32,
    linear_srgb: &[Vec3],
    alpha: &[f32],
) -> Result<(), OutputError> {
    use exr::prelude::{Image, SpecificChannels, Vec2, WritableImage};
    check_size(path, width, height, linear_srgb.len())?;
    check_size(path, width, height, alpha.len())?;
    let w = width as usize;
    write_atomically(path, |file| {
        let channels = SpecificChannels::rgba(|Vec2(x, y): Vec2<usize>| {
            let c = linear_srgb[y * w + x];
            (c.x, c.y, c.z, alpha[y * w + x])
        });
        Image::from_channels((w, height as usize), channels)
            .write()
            .to_unbuffered(&mut *file)
            .map_err(|source| OutputError::Exr { path: path.to_path_buf(), source })
    })
}

/// Write an 8-bit sRGB image with straight (not premultiplied) 8-bit alpha (row-major,
/// row 0 = top) as an RGBA PNG file, atomically.
pub fn write_png_rgba(
    path: &Path,
    width: u32,
    height: u32,
    rgba8: &[[u8; 4]],
) -> Result<(), OutputError> {
    use image::ImageEncoder;
    check_size(path, width, height, rgba8.len())?;
    write_atomically(path, |file| {
        let mut buf = BufWriter::new(&mut *file);
        image::codecs::png::PngEncoder::new(&mut buf)
            .write_image(rgba8.as_flattened(), width, height, image::ExtendedColorType::Rgba8)
            .map_err(|source| OutputError::Png { path: path.to_path_buf(), source })?;
        buf.flush().map_err(io_err(path))
    })
}

/// Write an 8-bit sRGB image (row-major, row 0 = top) as a PNG file, atomically.
pub fn write_png(
    path: &Path,
    width: u32,
    height: u32,
    rgb8: &[[u8; 3]],
) -> Result<(), OutputError> {
    use image::ImageEncoder;
    check_size(path, width, height, rgb8.len())?;
    write_atomically(path, |file| {
        let mut buf = BufWriter::new(&mut *file);
        image::codecs::png::PngEncoder::new(&mut buf)
            .write_image(rgb8.as_flattened(), width, height, image::ExtendedColorType::Rgb8)
            .map_err(|source| OutputError::Png { path: path.to_path_buf(), source })?;
        buf.flush().map_err(io_err(path))
    })
}

/// Read the first RGB(A) layer of an OpenEXR file as `(width, height, pixels)`, row-major
/// with row 0 at the top; any sample type is converted to f32 and alpha is dropped.
pub fn read_exr(path: &Path) -> Result<(u32, u32, Vec<Vec3>), OutputError> {
    let exr_err = |source| OutputError::Exr { path: path.to_path_buf(), source };
    let image = exr::prelude::read_first_rgba_layer_from_file(
        path,
        |resolution, _| {
            let (w, h) = (resolution.width(), resolution.height());
            (w, h, vec![Vec3::ZERO; w * h])
        },
        |(w, _, px): &mut (usize, usize, Vec<Vec3>), pos, (r, g, b, _a): (f32, f32, f32, f32)| {
            if let Some(p) = px.get_mut(pos.y() * *w + pos.x()) {
                *p = Vec3::new(r, g, b);
            }
        },
    )
    .map_err(exr_err)?;
    let (w, h, pixels) = image.layer_data.channel_data.pixels;
    match (u32::try_from(w), u32::try_from(h)) {
        (Ok(w), Ok(h)) => Ok((w, h, pixels)),
        _ => Err(OutputError::InvalidPath { path: path.to_path_buf() }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh, empty scratch directory under the system temp dir (no tempfile crate).
    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("brume-io-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap_or_else(|e| panic!("cannot create {}: {e}", d.display()));
        d
    }

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .map(|it| {
                it.filter_map(|e| e.ok())
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .collect()
            })
            .unwrap_or_default();
        v.sort();
        v
    }

    #[test]
    fn exr_round_trip_is_exact() {
        let dir = scratch("exr");
        let (w, h) = (7u32, 5u32);
        let img: Vec<Vec3> = (0..w * h)
            .map(|i| Vec3::new(i as f32 * 0.1 + 1e-7, -(i as f32) * 3.3e3, 1.0 / (i as f32 + 0.37)))
            .collect();
        let path = dir.join("img.exr");
        let res = write_exr(&path, w, h, &img);
        assert!(res.is_ok(), "write_exr {}: {res:?}", path.display());
        let back = read_exr(&path);
        match back {
            Ok((bw, bh, px)) => {
                assert_eq!((bw, bh), (w, h), "EXR size");
                // float32 + lossless compression: bit-exact.
                assert_eq!(px, img, "EXR pixels must round-trip exactly");
            }
            Err(e) => panic!("read_exr {}: {e}", path.display()),
        }
        assert_eq!(
            entries(&dir),
            vec!["img.exr".to_string()],
            "no temporaries left in {}",
            dir.display()
        );
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn png_write_produces_decodable_file() {
        let dir = scratch("png");
        let px =
            vec![[255u8, 0, 7], [1, 2, 3], [9, 200, 100], [0, 0, 0], [10, 20, 30], [40, 50, 60]];
        let path = dir.join("out.png");
        let res = write_png(&path, 3, 2, &px);
        assert!(res.is_ok(), "write_png: {res:?}");
        let decoded = image::open(&path).map(|i| i.to_rgb8());
        match decoded {
            Ok(img) => {
                assert_eq!(img.dimensions(), (3, 2), "PNG size");
                assert_eq!(img.as_raw().as_slice(), px.as_flattened(), "PNG pixels, row 0 first");
            }
            Err(e) => panic!("decode {}: {e}", path.display()),
        }
        assert_eq!(entries(&dir), vec!["out.png".to_string()], "no temporaries left");
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn check_writable_refuses_missing_dirs_and_directories() {
        let d = scratch("probe");
        assert!(check_writable(&d.join("x.png")).is_ok(), "a file in an existing directory");
        assert!(entries(&d).is_empty(), "the probe is removed: {:?}", entries(&d));
        let missing = check_writable(&d.join("no/such/dir/x.png"));
        let msg = missing.map_err(|e| e.to_string()).err().unwrap_or_default();
        assert!(msg.contains("does not exist") && msg.contains("x.png"), "missing dir: {msg}");
        let dir = check_writable(&d).map_err(|e| e.to_string()).err().unwrap_or_default();
        assert!(dir.contains("is a directory"), "a directory as the output: {dir}");
        let _ = fs::remove_dir_all(&d);
    }

    #[test]
    fn failed_writes_leave_no_files() {
        let dir = scratch("fail");
        let img = vec![Vec3::ONE; 4];
        // 1. Destination directory does not exist.
        let missing = dir.join("no-such-dir").join("x.exr");
        let r = write_exr(&missing, 2, 2, &img);
        assert!(matches!(r, Err(OutputError::Io { .. })), "missing dir → Io error, got {r:?}");
        let msg = r.map_err(|e| e.to_string()).err().unwrap_or_default();
        assert!(msg.contains("x.exr"), "error message names the path: {msg}");
        assert!(!missing.exists(), "no file at {}", missing.display());
        // 2. Destination is an existing directory: the rename fails after the data was written.
        let as_dir = dir.join("taken");
        fs::create_dir(&as_dir).unwrap_or_else(|e| panic!("mkdir {}: {e}", as_dir.display()));
        let r = write_exr(&as_dir, 2, 2, &img);
        assert!(r.is_err(), "writing over a directory must fail");
        assert!(as_dir.is_dir(), "directory left untouched");
        let r = write_png(&as_dir, 2, 2, &[[1, 2, 3]; 4]);
        assert!(r.is_err(), "PNG over a directory must fail");
        // 3. Wrong pixel count: rejected before any file is created.
        let r = write_png(&dir.join("small.png"), 3, 3, &[[0, 0, 0]; 4]);
        assert!(matches!(r, Err(OutputError::SizeMismatch { len: 4, .. })), "size mismatch: {r:?}");
        assert_eq!(
            entries(&dir),
            vec!["taken".to_string()],
            "only the pre-existing dir remains (no temporaries)"
        );
        // 4. A failed write keeps an existing file intact.
        let keep = dir.join("keep.exr");
        assert!(write_exr(&keep, 2, 2, &img).is_ok(), "first write");
        let before = fs::read(&keep).unwrap_or_default();
        assert!(write_exr(&keep, 9, 9, &img).is_err(), "mismatched second write fails");
        assert_eq!(fs::read(&keep).unwrap_or_default(), before, "existing file unchanged");
        let _ = fs::remove_dir_all(&dir);
    }

    #[test]
    fn read_exr_reads_mitsuba_reference() {
        const NAME: &str = "fogfield_mitsuba_scalar_spectral_64spp.exr";
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        // Main checkout: ../shared; helper worktrees (wt/<name>): ../../shared.
        let candidates = [
            root.join("../shared/peers/refs").join(NAME),
            root.join("../../shared/peers/refs").join(NAME),
        ];
        let Some(path) = candidates.iter().find(|p| p.is_file()) else {
            eprintln!(
                "skipping read_exr_reads_mitsuba_reference: {NAME} not found in {candidates:?}"
            );
            return;
        };
        let (w, h, px) = match read_exr(path) {
            Ok(v) => v,
            Err(e) => panic!("read_exr {}: {e}", path.display()),
        };
        // The stored reference is a 320×180 render (checked when the file was added).
        assert_eq!((w, h), (320, 180), "{} resolution", path.display());
        assert!(px.len() == (w * h) as usize, "{}: {w}×{h}, {} px", path.display(), px.len());
        assert!(px.iter().all(|p| p.is_finite()), "{}: non-finite pixels", path.display());
        let mean = px.iter().copied().sum::<Vec3>() / px.len() as f32;
        eprintln!("{}: {w}×{h}, mean linear RGB {mean}", path.display());
        // A lit fog scene: positive mean radiance in every channel, and not a constant image.
        assert!(mean.min_element() > 0.0, "{}: mean {mean}", path.display());
        let spread = px.iter().map(|p| (p.y - mean.y).abs()).fold(0.0f32, f32::max);
        assert!(spread > 0.0, "{}: image is constant", path.display());
    }
}

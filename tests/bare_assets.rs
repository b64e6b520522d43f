//! Bare assets look right by default: `brume render ASSET` with no look flags (no sky,
//! ground or exposure flag; only a small size and sample count to keep CI fast) gives a
//! well-exposed, framed PNG, checked by statistics:
//!
//! * the asset (pixels whose centre ray hits the loaded geometry, the added ground not
//!   counted) covers a reasonable share of the frame;
//! * few of its pixels are clipped (a channel at 255), and its mean is in a sane band;
//! * for bare assets (no light, no sky: the default sky and ground are added) the frame is
//!   not a black void.
//!
//! `#[ignore]`d: the assets are in ../shared (run `bash .ci/shared_tests.sh`). Before the
//! default look, DamagedHelmet gave 91 % black pixels, a frame mean of 13/255 and 5.5 % of
//! the helmet clipped: each of those fails here.

#[macro_use]
mod common;

use std::path::Path;
use std::process::Command;

use brume::app::{ActiveCamera, Geometry, GroundMode, RenderSettings, Renderer};
use common::loading::shared_dir;

const W: u32 = 240;
const H: u32 = 135;

/// Statistics of one render.
#[derive(Debug)]
struct Stats {
    /// Fraction of the frame that is the asset.
    coverage: f64,
    /// Fraction of the asset's pixels with a channel at 255.
    asset_clipped: f64,
    /// Mean Rec. 709 luma of the asset's pixels, 8-bit sRGB code values.
    asset_mean: f64,
    /// Mean luma of the whole frame, 8-bit code values.
    frame_mean: f64,
    /// Fraction of the frame with every channel ≤ 8 (black).
    frame_black: f64,
}

/// Which pixels see the asset: the framing camera's pixel-centre rays against the scene
/// with no ground (the camera frames the asset either way).
fn asset_mask(path: &Path) -> Vec<bool> {
    let mut settings = RenderSettings { width: W, height: H, spp: 1, ..Default::default() };
    settings.ground.mode = GroundMode::Off;
    let mut r = Renderer::new(settings);
    r.set_scene_file(path);
    r.prepare().unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let g = &r.world().resource::<Geometry>().0;
    let mut cam = r.world().resource::<ActiveCamera>().0.clone();
    cam.lens = None;
    (0..H)
        .flat_map(|y| (0..W).map(move |x| (x, y)))
        .map(|(x, y)| {
            let ray = cam.generate_ray(glam::Vec2::new(x as f32 + 0.5, y as f32 + 0.5), W, H);
            g.intersect(&ray).is_some()
        })
        .collect()
}

fn render_stats(path: &Path, out: &Path) -> Stats {
    let status = Command::new(env!("CARGO_BIN_EXE_brume"))
        .arg("render")
        .arg(path)
        .args(["--width", &W.to_string(), "--height", &H.to_string(), "--spp", "32", "-q", "-o"])
        .arg(out)
        .status()
        .expect("brume runs");
    assert!(status.success(), "brume render {} failed", path.display());
    let img = image::open(out).expect("the PNG reads").to_rgb8();
    assert_eq!(img.dimensions(), (W, H));
    let mask = asset_mask(path);
    let luma =
        |p: &image::Rgb<u8>| 0.2126 * p[0] as f64 + 0.7152 * p[1] as f64 + 0.0722 * p[2] as f64;
    let (mut n_asset, mut clipped, mut asset_sum, mut sum, mut black) = (0usize, 0, 0.0, 0.0, 0);
    for (p, &m) in img.pixels().zip(&mask) {
        let l = luma(p);
        sum += l;
        black += (p.0.iter().all(|c| *c <= 8)) as usize;
        if m {
            n_asset += 1;
            asset_sum += l;
            clipped += p.0.contains(&255) as usize;
        }
    }
    let n = (W * H) as f64;
    Stats {
        coverage: n_asset as f64 / n,
        asset_clipped: clipped as f64 / n_asset.max(1) as f64,
        asset_mean: asset_sum / n_asset.max(1) as f64,
        frame_mean: sum / n,
        frame_black: black as f64 / n,
    }
}

/// The checks; `bare`: the scene has no light and no sky (the default sky is added).
fn check(rel: &str, bare: bool) {
    let shared = shared_dir(rel).expect("shared assets");
    let path = shared.join("assets").join(rel);
    assert!(path.is_file(), "shared asset {} is missing", path.display());
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("asset");
    let dir = std::env::temp_dir().join(format!("brume-bare-{}-{stem}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let out = dir.join(format!("{stem}.png"));
    let s = render_stats(&path, &out);
    eprintln!("{rel}: {s:?} ({})", out.display());
    // Framed: the automatic camera fits the bounding sphere, so a compact asset fills a
    // tenth of the frame or more (DamagedHelmet and the truck ≈ 0.10 at 240×135, the
    // Cornell box ≈ 0.22; the bound leaves a factor 2); all of
    // it would mean the camera is inside or too close.
    assert!(
        (0.05..=0.9).contains(&s.coverage),
        "{rel}: asset covers {:.3} of the frame",
        s.coverage
    );
    // Not blown out: highlights (the sun's reflection, specular glints) may clip, but not
    // more than 2 % of the asset (before: 5.5 % of DamagedHelmet's pixels).
    assert!(s.asset_clipped <= 0.02, "{rel}: {:.4} of the asset is clipped", s.asset_clipped);
    // Exposed for the asset: automatic exposure maps its log-average to 0.18 (sRGB code
    // ≈ 118); ACES and the spread of albedos keep the linear mean within about ±1.3
    // stops of that, i.e. 50..=200 in code values.
    assert!((50.0..=200.0).contains(&s.asset_mean), "{rel}: asset mean {:.1}/255", s.asset_mean);
    if bare {
        // Under the default sky and on the default ground: no black void (before: 91 % of
        // DamagedHelmet's frame black, mean 13/255). Allowed: dark crevices and shadows.
        assert!(s.frame_black <= 0.10, "{rel}: {:.3} of the frame is black", s.frame_black);
        assert!(
            (60.0..=200.0).contains(&s.frame_mean),
            "{rel}: frame mean {:.1}/255",
            s.frame_mean
        );
    }
    // Kept when an assertion fails, to be looked at.
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
#[ignore = "needs ../shared assets (or BRUME_SHARED_DIR): run bash .ci/shared_tests.sh"]
fn damaged_helmet_default_look() {
    check("gltf/DamagedHelmet/glTF-Binary/DamagedHelmet.glb", true);
}

#[test]
#[ignore = "needs ../shared assets (or BRUME_SHARED_DIR): run bash .ci/shared_tests.sh"]
fn cesium_milk_truck_default_look() {
    check("gltf/CesiumMilkTruck/glTF-Binary/CesiumMilkTruck.glb", true);
}

/// The Cornell box has its own lamp: no default sky or ground; its exposure and framing
/// are still checked (the void around the open box is its own).
#[test]
#[ignore = "needs ../shared assets (or BRUME_SHARED_DIR): run bash .ci/shared_tests.sh"]
fn cornell_box_default_look() {
    check("obj/cornell-box/CornellBox-Original.obj", false);
}

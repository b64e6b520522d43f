//! brume against the peer renderers' converged references in `../shared/peers/refs`
//! (Mitsuba 3, llvm_ad_spectral, 2048 spp, volpath): the Blender-exported fogfield scene
//! with its fog box from node extras and its Hošek–Wilkie sky from scene extras.
//! `#[ignore]`d: it needs `../shared` (run `bash .ci/shared_tests.sh`).

use std::path::PathBuf;

use brume::app::{DevelopedImage, RenderSettings, Renderer};

/// `../shared/peers` (or `$BRUME_SHARED_DIR/peers`); the test is `#[ignore]`d, so reaching
/// here without it is a failure, not a skip.
fn shared() -> Option<PathBuf> {
    let root = std::env::var_os("BRUME_SHARED_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared"));
    let p = root.join("peers");
    assert!(
        p.join("scenes/fogfield.glb").exists() && p.join("refs").is_dir(),
        "no peer scenes and references at {} (set BRUME_SHARED_DIR)",
        p.display()
    );
    Some(p)
}

#[test]
#[ignore = "needs ../shared assets (or BRUME_SHARED_DIR): run bash .ci/shared_tests.sh"]
fn fogfield_mean_luminance_matches_mitsuba() {
    let Some(dir) = shared() else { return };
    let (w, h, reference) =
        brume::film::read_exr(&dir.join("refs/fogfield_ref_mitsuba_llvm_ad_spectral_2048spp.exr"))
            .expect("reference");
    let scene = brume::scene::load_asset(&dir.join("scenes/fogfield.glb")).expect("fogfield loads");
    assert_eq!(scene.media.len(), 1, "the fog box must become a medium");
    assert!(scene.sky.is_some(), "the scene extras carry the sky");
    let mut r =
        Renderer::new(RenderSettings { width: w, height: h, spp: 16, ..Default::default() });
    r.set_scene(scene);
    let stats = r.run().expect("render");
    assert_eq!(stats.bad_samples, 0);
    let img = r.world().resource::<DevelopedImage>();
    let lum = |p: &glam::Vec3| brume::spectral::luminance(*p) as f64;
    let ours: f64 = img.linear.iter().map(lum).sum::<f64>() / img.linear.len() as f64;
    let theirs: f64 = reference.iter().map(lum).sum::<f64>() / reference.len() as f64;
    let ratio = ours / theirs;
    eprintln!("fogfield mean luminance: brume {ours:.6}, Mitsuba {theirs:.6}, ratio {ratio:.4}");
    // Same scene, same sky model (Hošek–Wilkie with the 2013 sun), same units: the means
    // must agree. 2 % covers the noise of a 16-spp image mean (≈ 0.3 % here), the sky
    // table's reconstruction error (≈ 0.2 % rms) and Mitsuba's 11-band spectral sky
    // interpolation versus ours; a unit or transport error would be far larger.
    assert!((ratio - 1.0).abs() < 0.02, "brume/Mitsuba mean-luminance ratio {ratio}");
}

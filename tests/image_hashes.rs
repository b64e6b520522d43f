//! Bit-identity of the shipped scenes: each renders at 32 × 24 px, 4 spp, seed 7, and the
//! hash of its pixels (`brume::testing::render::Rendered::pixel_hash`: the developed
//! linear f32 pixels and the display bytes, hashed in memory since EXR files differ run to
//! run) must equal the one in `tests/fixtures/image_hashes.txt`. A refactor that should not
//! change images proves it here.
//!
//! When a change is meant to alter images, re-bless and commit the new hashes:
//!
//! ```text
//! BRUME_BLESS=1 cargo test --release --test image_hashes -- --include-ignored
//! ```
//!
//! (`--include-ignored` also re-blesses the scenes that need `../shared`; without the
//! shared assets their lines are kept.) Each scene renders with 1 and with 3 worker
//! threads, and the two hashes must agree: brume seeds every pixel from its position, so
//! the image may not depend on how pixels are shared out.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use brume::app::RenderSettings;
use brume::testing::render::TestRender;

const HASHES: &str = "tests/fixtures/image_hashes.txt";

/// The scenes the test covers, relative to the crate root: every `scenes/**/*.toml` and a
/// few fixtures (the accuracy room, a Hosek sky, a sun alone; `good/media.toml` is a
/// parse fixture whose density grid is a placeholder, so it cannot render). `needs_shared` selects those whose
/// assets live in `../shared`.
fn scenes(needs_shared: bool) -> Vec<String> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut out = Vec::new();
    for dir in ["scenes", "scenes/hard"] {
        let mut files: Vec<PathBuf> = std::fs::read_dir(root.join(dir))
            .unwrap_or_else(|e| panic!("{dir}: {e}"))
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        files.sort();
        out.extend(files.iter().map(|p| p.strip_prefix(root).unwrap().display().to_string()));
    }
    out.extend(
        [
            "tests/fixtures/accuracy/room.toml",
            "tests/fixtures/good/sky_hosek.toml",
            "tests/fixtures/good/sun_only.toml",
        ]
        .map(String::from),
    );
    out.retain(|rel| uses_shared(&root.join(rel)) == needs_shared);
    out
}

/// Whether a scene file points into the shared asset folder (`../shared` or further up).
fn uses_shared(path: &Path) -> bool {
    std::fs::read_to_string(path).unwrap_or_default().contains("shared/assets")
}

/// The hash of one scene's image at `threads` worker threads.
fn hash(rel: &str, threads: usize) -> u64 {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(rel);
    let (scene, mut r) = TestRender::from_scene_file(&path, RenderSettings::default());
    r.settings = RenderSettings { width: 32, height: 24, spp: 4, seed: 7, threads, ..r.settings };
    let out = r.run(scene);
    assert_eq!(out.stats.samples_per_pixel, 4, "{rel}: rendered {:?}", out.stats);
    out.pixel_hash()
}

fn read_hashes() -> BTreeMap<String, String> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(HASHES);
    let text = std::fs::read_to_string(&path).unwrap_or_default();
    text.lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
        .map(|l| {
            let (k, v) = l.rsplit_once(' ').unwrap_or_else(|| panic!("{HASHES}: bad line `{l}`"));
            (k.trim().to_string(), v.trim().to_string())
        })
        .collect()
}

fn write_hashes(h: &BTreeMap<String, String>) {
    let mut text = String::from(
        "# Pixel hashes of the shipped scenes at 32×24 px, 4 spp, seed 7 (tests/image_hashes.rs).\n\
         # Re-bless: BRUME_BLESS=1 cargo test --release --test image_hashes -- --include-ignored\n",
    );
    for (k, v) in h {
        text.push_str(&format!("{k} {v}\n"));
    }
    std::fs::write(Path::new(env!("CARGO_MANIFEST_DIR")).join(HASHES), text).expect("write hashes");
}

/// Renders `list`, checks thread independence, and compares with (or blesses) the file.
fn check(list: &[String]) {
    // The two tests share the file: one at a time reads and (when blessing) writes it.
    static FILE: Mutex<()> = Mutex::new(());
    let _lock = FILE.lock().unwrap_or_else(|e| e.into_inner());
    assert!(!list.is_empty(), "no scenes found: the scene list is broken");
    let bless = std::env::var_os("BRUME_BLESS").is_some_and(|v| v != "0");
    let mut stored = read_hashes();
    let mut failures = Vec::new();
    for rel in list {
        let (one, three) = (hash(rel, 1), hash(rel, 3));
        assert_eq!(
            one, three,
            "{rel}: the image depends on the thread count ({one:016x} with 1, {three:016x} with 3)"
        );
        let got = format!("{one:016x}");
        match stored.get(rel) {
            _ if bless => {
                stored.insert(rel.clone(), got);
            }
            Some(want) if *want == got => {}
            Some(want) => {
                failures.push(format!("{rel}: pixels changed (hash {got}, stored {want})"))
            }
            None => failures.push(format!("{rel}: no stored hash (got {got})")),
        }
    }
    if bless {
        write_hashes(&stored);
        eprintln!("blessed {} scene hashes into {HASHES}", list.len());
        return;
    }
    assert!(
        failures.is_empty(),
        "{} scene(s) render differently from {HASHES}:\n  {}\nIf the change is meant to alter \
         images, re-bless and commit the file:\n  BRUME_BLESS=1 cargo test --release --test \
         image_hashes -- --include-ignored",
        failures.len(),
        failures.join("\n  ")
    );
}

#[test]
fn shipped_scenes_render_bit_identically() {
    check(&scenes(false));
}

#[test]
#[ignore = "needs ../shared (terrain height map); run with --include-ignored where it exists"]
fn shipped_scenes_with_shared_assets_render_bit_identically() {
    let list = scenes(true);
    let missing: Vec<&String> = list
        .iter()
        .filter(|rel| {
            let text =
                std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)).unwrap();
            // Every `path = "…"` into the shared folder must exist, or this cannot run.
            text.lines().filter_map(|l| l.split('"').nth(1)).filter(|p| p.contains("shared/")).any(
                |p| {
                    !Path::new(env!("CARGO_MANIFEST_DIR"))
                        .join(rel)
                        .parent()
                        .unwrap()
                        .join(p)
                        .exists()
                },
            )
        })
        .collect();
    assert!(missing.is_empty(), "shared assets missing for {missing:?}: set up ../shared first");
    check(&list);
}

#[test]
fn pixel_hash_sees_a_one_ulp_change() {
    // The fingerprint must notice the smallest change a refactor could make.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/hard/albedo_one.toml");
    let (scene, mut r) = TestRender::from_scene_file(&path, RenderSettings::default());
    r.settings = RenderSettings { width: 4, height: 4, spp: 1, ..r.settings };
    let mut out = r.run(scene);
    let h = out.pixel_hash();
    let p = &mut out.image.linear[5];
    p.x = f32::from_bits(p.x.to_bits() + 1);
    assert_ne!(out.pixel_hash(), h, "a 1-ulp change kept the hash");
}

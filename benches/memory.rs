//! Peak resident memory and time of loading a large glTF mesh and building its BVH.
//!
//! Writes a terrain grid (positions and `u32` indices only, no normals, one mesh, one node)
//! of about 1 M triangles as a `.glb` into a temporary directory, runs
//! `brume info` on it (which loads the file and runs the whole Build stage: BVH, materials,
//! lights, camera) under `/usr/bin/time -v`, and reports the child's peak resident set size
//! (`Maximum resident set size`) per triangle, its wall time and the BVH build time that
//! `brume info` prints. A two-triangle file gives the process's own baseline (binary,
//! static tables, allocator), shown separately; the headline figure is the gross peak.
//!
//! Run: `cargo bench --bench memory` (release build; about 10 s), or with a triangle count
//! and a repeat count: `cargo bench --bench memory -- 4000000 3`. `BRUME_COMPARE=/path/to/
//! other/brume` runs that binary too, interleaved with this one on the same file, for
//! before/after tables; `--keep` leaves the .glb in place. Numbers are recorded in `docs/performance.md`.

use std::path::{Path, PathBuf};
use std::process::Command;

fn main() {
    // `cargo bench` passes `--bench`; keep only the numeric arguments.
    let nums: Vec<usize> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let target = nums.first().copied().unwrap_or(1_000_000);
    let repeats = nums.get(1).copied().unwrap_or(3).max(1);
    let dir = std::env::temp_dir().join(format!("brume-memory-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");

    let small = dir.join("two_triangles.glb");
    write_terrain_glb(&small, 2);
    let big = dir.join("terrain.glb");
    let (tris, bytes) = write_terrain_glb(&big, target);
    println!(
        "terrain: {tris} triangles, {:.1} MB .glb (positions + u32 indices)",
        bytes as f64 / 1e6
    );

    let mut bins = vec![("this".to_string(), PathBuf::from(env!("CARGO_BIN_EXE_brume")))];
    if let Some(other) = std::env::var_os("BRUME_COMPARE") {
        bins.push(("BRUME_COMPARE".to_string(), PathBuf::from(other)));
    }
    let base: Vec<u64> = bins
        .iter()
        .map(|(_, b)| (0..repeats).map(|_| run_info(b, &small).peak_kb).min().unwrap())
        .collect();
    println!();
    println!(
        "| binary | run | peak RSS MB | peak B/triangle | 2-triangle baseline MB | above baseline B/triangle | wall s | BVH build s |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    let mut runs: Vec<Vec<Run>> = bins.iter().map(|_| Vec::new()).collect();
    for k in 0..repeats {
        for (i, (name, bin)) in bins.iter().enumerate() {
            let r = run_info(bin, &big);
            println!(
                "| {name} | {} | {:.1} | {:.0} | {:.1} | {:.0} | {:.2} | {:.3} |",
                k + 1,
                r.peak_kb as f64 / 1e3,
                r.peak_kb as f64 * 1e3 / tris as f64,
                base[i] as f64 / 1e3,
                (r.peak_kb.saturating_sub(base[i])) as f64 * 1e3 / tris as f64,
                r.wall_s,
                r.bvh_s
            );
            runs[i].push(r);
        }
    }
    println!();
    for ((name, _), runs) in bins.iter().zip(&runs) {
        let best_wall = runs.iter().map(|r| r.wall_s).fold(f64::INFINITY, f64::min);
        let peak = runs.iter().map(|r| r.peak_kb).max().unwrap();
        println!(
            "{name}: peak {:.0} B/triangle (max of {repeats} runs), load + Build {:.2} s (best wall time of `brume info`)",
            peak as f64 * 1e3 / tris as f64,
            best_wall
        );
    }
    if std::env::args().any(|a| a == "--keep") {
        println!("kept {}", big.display());
    } else {
        let _ = std::fs::remove_dir_all(&dir);
    }
}

struct Run {
    peak_kb: u64,
    wall_s: f64,
    bvh_s: f64,
}

/// `brume info path` under `/usr/bin/time -v`.
fn run_info(brume: &Path, path: &Path) -> Run {
    let start = std::time::Instant::now();
    let out = Command::new("/usr/bin/time")
        .arg("-v")
        .arg(brume)
        .arg("info")
        .arg(path)
        .output()
        .expect("run /usr/bin/time -v brume info (GNU time is needed)");
    let wall_s = start.elapsed().as_secs_f64();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "brume info failed:\n{stdout}\n{stderr}");
    let peak_kb = stderr
        .lines()
        .find_map(|l| l.trim().strip_prefix("Maximum resident set size (kbytes):"))
        .and_then(|v| v.trim().parse().ok())
        .expect("GNU time's maximum resident set size");
    let bvh_s = stdout
        .lines()
        .find_map(|l| l.split("built in ").nth(1))
        .and_then(|r| r.split(' ').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or(f64::NAN);
    Run { peak_kb, wall_s, bvh_s }
}

/// Writes a height-field-like terrain of about `target` triangles (a square grid, two
/// triangles per cell) as a binary glTF: POSITION (f32 VEC3) and indices (u32) only.
/// Returns the triangle count and the file size.
fn write_terrain_glb(path: &Path, target: usize) -> (usize, usize) {
    let cells = ((target as f64 / 2.0).sqrt().ceil() as usize).max(1);
    let n = cells + 1;
    let spacing = 1.0f32;
    let mut bin = Vec::with_capacity(n * n * 12 + cells * cells * 24);
    let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
    for j in 0..n {
        for i in 0..n {
            let (x, z) = (i as f32 * spacing, j as f32 * spacing);
            let y = 8.0 * (x * 0.013).sin() * (z * 0.017).cos() + 2.0 * (x * 0.11 + z * 0.07).sin();
            for (a, v) in [x, y, z].into_iter().enumerate() {
                lo[a] = lo[a].min(v);
                hi[a] = hi[a].max(v);
                bin.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    let pos_len = bin.len();
    for j in 0..cells {
        for i in 0..cells {
            let v = |di: usize, dj: usize| ((j + dj) * n + i + di) as u32;
            // Counter-clockwise seen from +Y.
            for idx in [v(0, 0), v(0, 1), v(1, 1), v(0, 0), v(1, 1), v(1, 0)] {
                bin.extend_from_slice(&idx.to_le_bytes());
            }
        }
    }
    let idx_len = bin.len() - pos_len;
    let tris = cells * cells * 2;
    let json = format!(
        concat!(
            r#"{{"asset":{{"version":"2.0","generator":"brume benches/memory.rs"}},"#,
            r#""scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0,"name":"terrain"}}],"#,
            r#""meshes":[{{"name":"terrain","primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],"#,
            r#""accessors":[{{"bufferView":0,"componentType":5126,"count":{nv},"type":"VEC3","min":[{l0},{l1},{l2}],"max":[{h0},{h1},{h2}]}},"#,
            r#"{{"bufferView":1,"componentType":5125,"count":{ni},"type":"SCALAR"}}],"#,
            r#""bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":{pl}}},{{"buffer":0,"byteOffset":{pl},"byteLength":{il}}}],"#,
            r#""buffers":[{{"byteLength":{bl}}}]}}"#
        ),
        nv = n * n,
        ni = tris * 3,
        l0 = lo[0],
        l1 = lo[1],
        l2 = lo[2],
        h0 = hi[0],
        h1 = hi[1],
        h2 = hi[2],
        pl = pos_len,
        il = idx_len,
        bl = bin.len()
    );
    let mut json = json.into_bytes();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&0x4E4F_534Au32.to_le_bytes());
    out.extend_from_slice(&json);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(&0x004E_4942u32.to_le_bytes());
    out.extend_from_slice(&bin);
    std::fs::write(path, &out).expect("write .glb");
    (tris, total)
}

//! The BSDF albedo tables (Kulla–Conty GGX albedo, rough-dielectric albedo) are built
//! before the parallel render passes, so their first use cannot happen inside a rayon
//! worker that is itself waiting on the table's parallel build (rayon#592/#1251: such a
//! worker may steal a job that touches the same `LazyLock`, and the pool deadlocks).
//!
//! The test renders rough solid glass, rough thin glass and rough metal from fresh `brume`
//! processes with 2 and 8 threads (the tables are process-wide, so only a fresh process
//! shows the first use), under a time limit: a hang fails the test instead of hanging CI.
//! `BRUME_KEEP_TABLE_SCENE=1` keeps the scene in the temporary directory.

#[path = "common/cli.rs"]
mod cli;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use cli::scratch;

/// A UV sphere (positions, normals, indices) of radius `r` about `c`.
fn sphere(
    c: [f32; 3],
    r: f32,
    rings: u32,
    segments: u32,
) -> (Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<u32>) {
    let (mut p, mut n, mut idx) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..=rings {
        let theta = std::f32::consts::PI * i as f32 / rings as f32;
        for j in 0..=segments {
            let phi = std::f32::consts::TAU * j as f32 / segments as f32;
            let d = [theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin()];
            p.push([c[0] + r * d[0], c[1] + r * d[1], c[2] + r * d[2]]);
            n.push(d);
        }
    }
    let row = segments + 1;
    for i in 0..rings {
        for j in 0..segments {
            let (a, b) = (i * row + j, (i + 1) * row + j);
            // Counter-clockwise seen from outside.
            idx.extend([a, a + 1, b + 1, a, b + 1, b]);
        }
    }
    (p, n, idx)
}

/// A binary glTF with one node per mesh, each mesh with its material index.
fn write_glb(
    path: &Path,
    meshes: &[(Vec<[f32; 3]>, Vec<[f32; 3]>, Vec<u32>, usize)],
    materials: &str,
) {
    let (mut bin, mut views, mut accessors, mut mesh_json, mut nodes) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (k, (p, n, idx, material)) in meshes.iter().enumerate() {
        let mut view = |bytes: Vec<u8>, bin: &mut Vec<u8>| {
            views.push(format!(
                r#"{{"buffer":0,"byteOffset":{},"byteLength":{}}}"#,
                bin.len(),
                bytes.len()
            ));
            bin.extend(bytes);
            views.len() - 1
        };
        let f32s = |v: &[[f32; 3]]| v.iter().flatten().flat_map(|x| x.to_le_bytes()).collect();
        let (lo, hi) = p.iter().fold(([f32::MAX; 3], [f32::MIN; 3]), |(mut lo, mut hi), q| {
            for a in 0..3 {
                lo[a] = lo[a].min(q[a]);
                hi[a] = hi[a].max(q[a]);
            }
            (lo, hi)
        });
        let vp = view(f32s(p), &mut bin);
        let vn = view(f32s(n), &mut bin);
        let vi = view(idx.iter().flat_map(|i| i.to_le_bytes()).collect(), &mut bin);
        let a0 = accessors.len();
        accessors.push(format!(
            r#"{{"bufferView":{vp},"componentType":5126,"count":{},"type":"VEC3","min":{lo:?},"max":{hi:?}}}"#,
            p.len()
        ));
        accessors.push(format!(
            r#"{{"bufferView":{vn},"componentType":5126,"count":{},"type":"VEC3"}}"#,
            n.len()
        ));
        accessors.push(format!(
            r#"{{"bufferView":{vi},"componentType":5125,"count":{},"type":"SCALAR"}}"#,
            idx.len()
        ));
        mesh_json.push(format!(
            r#"{{"primitives":[{{"attributes":{{"POSITION":{a0},"NORMAL":{}}},"indices":{},"material":{material}}}]}}"#,
            a0 + 1,
            a0 + 2
        ));
        nodes.push(format!(r#"{{"mesh":{k}}}"#));
    }
    let node_list: Vec<String> = (0..nodes.len()).map(|i| i.to_string()).collect();
    let json = format!(
        concat!(
            r#"{{"asset":{{"version":"2.0"}},"#,
            r#""extensionsUsed":["KHR_materials_transmission","KHR_materials_volume"],"#,
            r#""scene":0,"scenes":[{{"nodes":[{}]}}],"nodes":[{}],"meshes":[{}],"#,
            r#""materials":{},"accessors":[{}],"bufferViews":[{}],"buffers":[{{"byteLength":{}}}]}}"#
        ),
        node_list.join(","),
        nodes.join(","),
        mesh_json.join(","),
        materials,
        accessors.join(","),
        views.join(","),
        bin.len()
    );
    let mut json = json.into_bytes();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    for w in [0x4654_6C67u32, 2, total as u32, json.len() as u32, 0x4E4F_534A] {
        out.extend(w.to_le_bytes());
    }
    out.extend(&json);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(0x004E_4942u32.to_le_bytes());
    out.extend(&bin);
    std::fs::write(path, out).expect("write .glb");
}

/// Runs `brume` with `args`; fails the test if it has not finished after `limit`.
fn run_with_limit(args: &[&str], limit: Duration) -> (bool, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_brume"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start brume");
    let start = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("wait for brume") {
            let mut stderr = String::new();
            if let Some(mut e) = child.stderr.take() {
                use std::io::Read;
                let _ = e.read_to_string(&mut stderr);
            }
            return (status.success(), stderr);
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("brume {args:?} did not finish within {limit:?}: deadlocked?");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn rough_glass_renders_from_a_fresh_process_with_two_threads() {
    let d = scratch("glass");
    let scene = d.join("rough_glass.glb");
    let materials = concat!(
        "[",
        r#"{"name":"rough solid glass","pbrMetallicRoughness":{"metallicFactor":0,"roughnessFactor":0.4},"#,
        r#""extensions":{"KHR_materials_transmission":{"transmissionFactor":1},"KHR_materials_volume":{"thicknessFactor":1}}},"#,
        r#"{"name":"rough thin glass","pbrMetallicRoughness":{"metallicFactor":0,"roughnessFactor":0.5},"#,
        r#""extensions":{"KHR_materials_transmission":{"transmissionFactor":1}}},"#,
        r#"{"name":"rough metal","pbrMetallicRoughness":{"metallicFactor":1,"roughnessFactor":0.6}}"#,
        "]"
    );
    let (p0, n0, i0) = sphere([0.0, 0.0, 0.0], 1.0, 24, 48);
    let (p1, n1, i1) = sphere([2.2, 0.0, 0.0], 0.8, 16, 32);
    let (p2, n2, i2) = sphere([-2.2, 0.0, 0.0], 0.8, 16, 32);
    write_glb(&scene, &[(p0, n0, i0, 0), (p1, n1, i1, 1), (p2, n2, i2, 2)], materials);
    let png = d.join("out.png");
    // Fresh processes, as the issue asks with 2 threads, and with 8: before the tables were
    // built at Build, 16 of 20 8-thread renders of this scene hung on a 2-core machine
    // (none of 40 with 2 threads: there the other worker is rarely free to steal).
    for (run, threads) in ["2", "2", "8", "8"].into_iter().enumerate() {
        let _ = std::fs::remove_file(&png);
        let args = [
            "render",
            scene.to_str().unwrap(),
            "--threads",
            threads,
            "--width",
            "64",
            "--height",
            "32",
            "--spp",
            "4",
            "-o",
            png.to_str().unwrap(),
        ];
        let (ok, stderr) = run_with_limit(&args, Duration::from_secs(120));
        assert!(ok, "render {run} ({threads} threads) failed: {stderr}");
        assert!(png.is_file(), "render {run} wrote its image");
    }
    if std::env::var_os("BRUME_KEEP_TABLE_SCENE").is_none() {
        let _ = std::fs::remove_dir_all(&d);
    }
}

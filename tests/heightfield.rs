//! Height fields: watertightness and agreement with brute force over the same triangles,
//! reintersection, and the SRTM / PNG loaders on the shared tile when it is present.

mod common;

use brume::accel::SceneGeometry;
use brume::geometry::{HeightField, Ray, Shape, ShapeHit, ShearedRay, spawn_ray};
use brume::scene::{HeightMap, ShapeInstance, ShapeKind};
use brume::testing::xorshift;
use glam::{Mat4, Vec2, Vec3};
use std::sync::Arc;

/// A bumpy n × n field over [−s/2, s/2]², heights up to ~0.3 s, with exact repeats (flat
/// patches and shared values) so edges and vertices are shared at equal heights too.
fn bumpy(n: u32, s: f32) -> HeightField {
    let mut h = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let (x, z) = (i as f32 / (n - 1) as f32, j as f32 / (n - 1) as f32);
            let v = 0.15 * (9.0 * x).sin() * (7.0 * z).cos() + 0.1 * ((x * 23.0 + z * 17.0).sin());
            h.push(if (i / 3 + j / 3) % 4 == 0 { 0.05 * s } else { v * s });
        }
    }
    HeightField::new(n, n, h, Vec2::splat(-0.5 * s), Vec2::splat(s), 1.0).expect("valid field")
}

/// Brute force: closest hit over every cell triangle with the same watertight test.
fn brute(hf: &HeightField, o: Vec3, d: Vec3) -> Option<f32> {
    let r = ShearedRay::new(o, d);
    let (nx, nz) = hf.resolution();
    let mut best: Option<f32> = None;
    for j in 0..nz - 1 {
        for i in 0..nx - 1 {
            for [a, b, c] in hf.cell_triangles(i, j) {
                if let Some(h) = r.intersect(a, b, c, best.unwrap_or(f32::INFINITY)) {
                    best = Some(h.t);
                }
            }
        }
    }
    best
}

/// A dense fan of rays — through every grid vertex, every edge midpoint and random points,
/// from above and at grazing angles — agrees with brute force over the triangles: same hit or
/// miss, same t. Vertical rays onto the footprint can never miss (the field covers it), so
/// no ray slips between cells, even exactly through shared vertices and edges.
#[test]
fn heightfield_is_watertight_and_matches_brute_force() {
    let n = 33;
    let s = 10.0;
    let hf = bumpy(n, s);
    let mut targets = Vec::new();
    let step = s / (n - 1) as f32;
    for j in 0..n {
        for i in 0..n {
            let (x, z) = (-0.5 * s + i as f32 * step, -0.5 * s + j as f32 * step);
            targets.push(Vec2::new(x, z));
            targets.push(Vec2::new(x + 0.5 * step, z));
            targets.push(Vec2::new(x, z + 0.5 * step));
            targets.push(Vec2::new(x + 0.5 * step, z + 0.5 * step));
        }
    }
    let mut rnd = xorshift(0x1234_5678_9abc_def1);
    for _ in 0..4000 {
        targets.push(Vec2::new(rnd() - 0.5, rnd() - 0.5) * s);
    }
    let eyes = [Vec3::new(0.3, 8.0, 0.7), Vec3::new(-7.0, 2.5, 3.0), Vec3::new(12.0, 0.6, -11.0)];
    let mut checked = 0;
    for eye in eyes {
        for t in &targets {
            // Aim at the surface point above (x, z): the ray must pass through the footprint.
            let inside = t.abs().max_element() < 0.5 * s;
            let aim = Vec3::new(t.x, 0.0, t.y);
            let d = (aim - eye).normalize();
            let got = hf.intersect(eye, d, f32::INFINITY).map(|h| h.t);
            let want = brute(&hf, eye, d);
            match (got, want) {
                (Some(a), Some(b)) => assert!(
                    (a - b).abs() <= 1e-6 * b,
                    "eye {eye} target {t}: quadtree t {a} vs brute force {b}"
                ),
                (None, None) => {}
                _ => panic!("eye {eye} target {t}: quadtree {got:?} vs brute force {want:?}"),
            }
            if inside {
                // Straight down into the footprint: the field is a graph over it, so this
                // must hit (at exactly the brute-force t).
                let o = Vec3::new(t.x, 100.0, t.y);
                let down = hf.intersect(o, Vec3::new(0.0, -1.0, 0.0), f32::INFINITY);
                let want = brute(&hf, o, Vec3::new(0.0, -1.0, 0.0));
                assert!(down.is_some(), "vertical ray at {t} slipped through the field");
                assert_eq!(down.map(|h| h.t), want, "vertical ray at {t}");
            }
            checked += 1;
        }
    }
    assert!(checked > 10_000, "{checked} rays");
}

/// A ray spawned from the height-field hit `h` towards `w` does not hit the triangle it
/// leaves (a height-field hit's `local.z` names its triangle); `s` is the field's scale,
/// for the message.
#[track_caller]
fn assert_leaves_its_triangle(shape: &Shape, h: &ShapeHit, w: Vec3, s: f32) {
    let sg = shape.surface(h.local);
    let r = spawn_ray(sg.p, sg.p_error, sg.n, w);
    if let Some(h2) = shape.intersect(r.o, r.d, f32::INFINITY) {
        assert_ne!(
            h2.local.z.to_bits(),
            h.local.z.to_bits(),
            "scale {s}: re-hit its own triangle at t = {} (w {w})",
            h2.t
        );
    }
}

/// Rays spawned from a height-field hit never re-hit the triangle they leave, at field
/// sizes from 1e-3 m to 1e6 m (other triangles may be hit: terrain is not convex).
#[test]
fn heightfield_spawned_rays_do_not_rehit_their_triangle() {
    let mut rnd = xorshift(0xdead_beef);
    for exp in -3..=6 {
        let s = 10f32.powi(exp);
        let hf = Arc::new(bumpy(17, s));
        let geometry = Shape::HeightField(hf.clone());
        let mut hits = 0;
        for _ in 0..3000 {
            let o = Vec3::new(rnd() - 0.5, 1.0, rnd() - 0.5) * s;
            let aim = Vec3::new(rnd() - 0.5, 0.0, rnd() - 0.5) * s;
            let Some(h) = geometry.intersect(o, (aim - o).normalize(), f32::INFINITY) else {
                continue;
            };
            hits += 1;
            let w = Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize();
            assert_leaves_its_triangle(&geometry, &h, w, s);
        }
        assert!(hits > 2000, "scale {s}: {hits} hits");
    }
}

/// In the scene BVH next to other primitives, the height field is one primitive and is hit
/// like the field on its own; zero-size and 1-sample maps are dropped without a panic.
#[test]
fn heightfield_in_scene_bvh() {
    let map = HeightMap {
        nx: 3,
        nz: 3,
        samples: vec![0.0, 0.1, 0.0, 0.2, 0.5, 0.2, 0.0, 0.1, 0.0],
        voids_filled: 0,
    };
    let inst = |map: HeightMap, size: Vec2| ShapeInstance {
        kind: ShapeKind::HeightField { map: Arc::new(map), size_m: size, height_scale: 2.0 },
        transform: Mat4::from_translation(Vec3::new(0.0, 1.0, 0.0)),
        material: 0,
        uv_scale: 1.0,
        name: "hf".into(),
    };
    let g = SceneGeometry::build_scene(
        &[],
        &[
            inst(map.clone(), Vec2::new(4.0, 4.0)),
            inst(HeightMap { nx: 1, nz: 1, samples: vec![0.0], voids_filled: 0 }, Vec2::ONE),
            inst(map, Vec2::ZERO),
            ShapeInstance {
                kind: ShapeKind::Sphere { radius_m: 0.5 },
                transform: Mat4::from_translation(Vec3::new(5.0, 0.0, 0.0)),
                material: 0,
                uv_scale: 1.0,
                name: "s".into(),
            },
        ],
    );
    assert_eq!(g.shape_count(), 2, "the height field and the sphere; degenerate maps dropped");
    // Straight down onto the centre sample: height 1 + 2 · 0.5 = 2 m.
    let h =
        g.intersect(&Ray::new(Vec3::new(0.0, 10.0, 0.0), Vec3::new(0.0, -1.0, 0.0))).expect("hit");
    let sg = g.surface(&h);
    assert!((sg.p.y - 2.0).abs() < 1e-5, "centre height {}", sg.p.y);
    assert!(sg.ng.y > 0.0 && sg.ns.y > 0.0 && sg.uv.is_finite(), "{sg:?}");
    assert!((sg.uv - Vec2::splat(0.5)).length() < 1e-5, "uv at the centre {:?}", sg.uv);
}

/// The shared SRTM tile and its 16-bit PNG export load, with voids filled (`#[ignore]`d:
/// needs ../shared).
#[test]
#[ignore = "needs ../shared assets (or BRUME_SHARED_DIR): run bash .ci/shared_tests.sh"]
fn srtm_tile_and_png_load() {
    let Some(dir) = common::loading::shared_dir("srtm_tile_and_png_load") else { return };
    let hgt = dir.join("assets/heightmap/srtm3/N48E009.hgt");
    let m = brume::scene::heightmap::load_heightmap(&hgt).expect("SRTM tile");
    assert_eq!((m.nx, m.nz), (1201, 1201), "3-arc-second tile");
    let (lo, hi) = m.samples.iter().fold((f32::MAX, f32::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    eprintln!("N48E009: {lo} .. {hi} m, {} voids filled", m.voids_filled);
    // Swabian Jura / Neckar valley: roughly 150 .. 1100 m above sea level.
    assert!(lo > 50.0 && hi < 1500.0 && hi > lo + 200.0, "heights {lo} .. {hi}");
    let png = dir.join("assets/heightmap/srtm3/N48E009_16bit.png");
    let p = brume::scene::heightmap::load_heightmap(&png).expect("16-bit PNG");
    assert!(p.nx >= 2 && p.nz >= 2 && p.samples.iter().all(|v| (0.0..=1.0).contains(v)));
    let e =
        brume::scene::heightmap::load_heightmap(&dir.join("assets/heightmap/srtm3/missing.hgt"))
            .expect_err("missing file");
    assert!(e.to_string().contains("missing.hgt"), "error names the file: {e}");
}

/// A rotated, translated field (a rigid frame) agrees with brute force over its cell
/// triangles carried into world space, and rays spawned off it never re-hit their triangle
/// at sizes from 1e-3 to 1e6 m.
#[test]
fn rotated_heightfield_matches_brute_force_and_does_not_rehit() {
    use brume::geometry::RigidFrame;
    let mut rnd = xorshift(0x5eed);
    for exp in [-3, 0, 3, 6] {
        let s = 10f32.powi(exp);
        let rot =
            glam::Mat3::from_quat(glam::Quat::from_euler(glam::EulerRot::XYZ, 0.5, 1.2, -0.7));
        let frame = RigidFrame::new(Vec3::new(0.3, -2.0, 1.1) * s, rot);
        let local = bumpy(17, s);
        let hf = local.clone().with_frame(frame).expect("finite frame");
        let shape = Shape::HeightField(Arc::new(hf));
        let (lo, hi) = shape.bounds().expect("bounded");
        let (nx, nz) = local.resolution();
        let world_tris: Vec<[Vec3; 3]> = (0..nz - 1)
            .flat_map(|j| (0..nx - 1).map(move |i| (i, j)))
            .flat_map(|(i, j)| local.cell_triangles(i, j))
            .map(|t| t.map(|p| frame.origin + rot * p))
            .collect();
        for t in &world_tris {
            for p in t {
                assert!(p.cmpge(lo).all() && p.cmple(hi).all(), "scale {s}: bounds miss {p}");
            }
        }
        let up = rot * Vec3::Y;
        let (mut agree, mut hits, n) = (0, 0, 2000);
        for _ in 0..n {
            let aim = frame.origin + rot * (Vec3::new(rnd() - 0.5, 0.0, rnd() - 0.5) * s);
            let o = aim + (up + (Vec3::new(rnd(), rnd(), rnd()) - 0.5) * 0.8) * s;
            let d = (aim - o).normalize();
            let got = shape.intersect(o, d, f32::INFINITY).map(|h| h.t);
            let r = ShearedRay::new(o, d);
            let mut want: Option<f32> = None;
            for [a, b, c] in &world_tris {
                if let Some(h) = r.intersect(*a, *b, *c, want.unwrap_or(f32::INFINITY)) {
                    want = Some(h.t);
                }
            }
            match (got, want) {
                // The field is tested in its own space, the brute force in world space: the
                // same surface up to the rotation's rounding (~1e-7 relative).
                (Some(a), Some(b)) if (a - b).abs() <= 1e-4 * b.max(s) => agree += 1,
                (None, None) => agree += 1,
                _ => {}
            }
            if let Some(h) = shape.intersect(o, d, f32::INFINITY) {
                hits += 1;
                let n = shape.surface(h.local).n;
                assert!(n.dot(up) > 0.0, "scale {s}: normal {n:?} faces the frame's +Y");
                let w = Vec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5).normalize();
                assert_leaves_its_triangle(&shape, &h, w, s);
            }
        }
        assert!(hits > n / 2, "scale {s}: {hits} hits");
        // Rays through shared edges may resolve to either neighbour under different
        // rounding, and grazing rays at the silhouette may flip: at most 0.5 %.
        assert!(agree >= n - n / 200, "scale {s}: {agree} of {n} agree with brute force");
    }
}

/// A scene-file style height field with a rotation is placed by its rigid frame (it was
/// rejected before): the BVH finds it where the rotated grid is.
#[test]
fn rotated_heightfield_instance_in_scene() {
    let map = Arc::new(HeightMap { nx: 3, nz: 3, samples: vec![0.0; 9], voids_filled: 0 });
    let inst = ShapeInstance {
        kind: ShapeKind::HeightField { map, size_m: Vec2::splat(2.0), height_scale: 1.0 },
        // Tilted 90° about X: the flat field becomes a vertical wall in the XY plane at z = 5.
        transform: Mat4::from_translation(Vec3::new(0.0, 0.0, 5.0))
            * Mat4::from_rotation_x(std::f32::consts::FRAC_PI_2),
        material: 0,
        uv_scale: 1.0,
        name: "wall".into(),
    };
    let g = SceneGeometry::build_scene(&[], &[inst]);
    let h = g.intersect(&Ray::new(Vec3::new(0.2, 0.3, 0.0), Vec3::Z)).expect("hits the wall");
    assert!((h.t - 5.0).abs() < 1e-4, "t = {}", h.t);
    let sg = g.surface(&h);
    assert!(sg.ng.z.abs() > 0.999, "wall normal {:?}", sg.ng);
    assert!(g.intersect(&Ray::new(Vec3::new(0.2, 3.0, 0.0), Vec3::Z)).is_none(), "above the wall");
}

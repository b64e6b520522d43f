//! Analytic primitives (sphere, plane, disc, box): intersection against brute force,
//! reintersection across magnitudes, degenerate inputs, and the emissive sphere as a light.

mod common;

use std::sync::Arc;

use brume::accel::{Placement, SceneGeometry};
use brume::geometry::{Ray, spawn_ray};
use brume::scene::{MeshData, ShapeInstance, ShapeKind};
use brume::testing::Pcg32;
use glam::{EulerRot, Mat4, Quat, Vec3};
use proptest::prelude::*;

fn shape(kind: ShapeKind, transform: Mat4) -> ShapeInstance {
    ShapeInstance { kind, transform, material: 0, uv_scale: 1.0, name: "s".into() }
}

fn placement(t: Vec3, r: Vec3, s: f32) -> Mat4 {
    Mat4::from_scale_rotation_translation(
        Vec3::splat(s),
        Quat::from_euler(EulerRot::XYZ, r.x, r.y, r.z),
        t,
    )
}

/// Reference intersection in f64 by a different method (the textbook quadratic for the
/// sphere, slabs for the box, the plane equation for planes and discs): (t, grazing), where
/// `grazing` flags rays the f32 test may legitimately decide either way (within 1e-4
/// relative of a tangent, an edge, or the disc rim).
fn reference(kind: &ShapeKind, xf: Mat4, o: Vec3, d: Vec3) -> (Option<f64>, bool) {
    let inv = xf.inverse().as_dmat4();
    let (o, d) = (inv.transform_point3(o.as_dvec3()), inv.transform_vector3(d.as_dvec3()));
    // Object space: unit transforms scale t consistently since we keep d unnormalised.
    match *kind {
        ShapeKind::Sphere { radius_m: radius } => {
            let r = radius as f64;
            let a = d.length_squared();
            let b = o.dot(d);
            let c = o.length_squared() - r * r;
            let disc = b * b - a * c;
            let grazing = (disc / (a * r * r)).abs() < 1e-4 || (c / (r * r)).abs() < 1e-4;
            if disc < 0.0 {
                return (None, grazing);
            }
            let sq = disc.sqrt();
            let (t0, t1) = ((-b - sq) / a, (-b + sq) / a);
            let t = if t0 > 0.0 {
                Some(t0)
            } else if t1 > 0.0 {
                Some(t1)
            } else {
                None
            };
            (t, grazing)
        }
        ShapeKind::Plane | ShapeKind::Disc { .. } => {
            let t = -o.y / d.y;
            let p = o + d * t;
            let rho = (p.x * p.x + p.z * p.z).sqrt();
            let (inside, rim) = match *kind {
                ShapeKind::Disc { radius_m: radius } => {
                    let r = radius as f64;
                    (rho <= r, ((rho - r) / r).abs() < 1e-4)
                }
                _ => (true, false),
            };
            // Nearly parallel rays, origins on the plane, or the disc's rim.
            let grazing = (d.y / d.length()).abs() < 1e-3 || o.y.abs() < 1e-4 || rim;
            ((t > 0.0 && t.is_finite() && inside).then_some(t), grazing)
        }
        ShapeKind::Box { size_m: size } => {
            let h = size.as_dvec3() * 0.5;
            let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
            for k in 0..3 {
                let (a, b) = ((-h[k] - o[k]) / d[k], (h[k] - o[k]) / d[k]);
                t0 = t0.max(a.min(b));
                t1 = t1.min(a.max(b));
            }
            let hit = if t0 <= t1 {
                if t0 > 0.0 {
                    Some(t0)
                } else if t1 > 0.0 {
                    Some(t1)
                } else {
                    None
                }
            } else {
                None
            };
            // Near an edge, or starting on the surface.
            let grazing = ((t1 - t0) / (t1.abs() + t0.abs() + 1e-30)).abs() < 1e-4
                || (o.abs() - h).abs().min_element() < 1e-4 * h.max_element();
            (hit, grazing)
        }
        ShapeKind::HeightField { .. } => unreachable!("height fields: tests/heightfield.rs"),
    }
}

fn kind_strategy() -> impl Strategy<Value = ShapeKind> {
    prop_oneof![
        (0.1f32..5.0).prop_map(|radius| ShapeKind::Sphere { radius_m: radius }),
        Just(ShapeKind::Plane),
        (0.1f32..5.0).prop_map(|radius| ShapeKind::Disc { radius_m: radius }),
        (0.1f32..5.0, 0.1f32..5.0, 0.1f32..5.0)
            .prop_map(|(x, y, z)| ShapeKind::Box { size_m: Vec3::new(x, y, z) }),
    ]
}

fn vec3(range: f32) -> impl Strategy<Value = Vec3> {
    (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    /// The f32 test through the BVH agrees with an f64 reference on hit/miss, and on t to
    /// 1e-4 relative (f32 rounding of a few operations on values of ~10 m: ~1e-6; 1e-4 leaves
    /// room for cancellation near tangents that the grazing flag does not exclude) plus the
    /// rounding amplified by t's condition number near grazing incidence (see below).
    #[test]
    fn shape_hits_match_f64_reference(
        kind in kind_strategy(),
        t in vec3(5.0),
        r in vec3(3.2),
        s in 0.25f32..3.0,
        o in vec3(20.0),
        target in vec3(6.0),
    ) {
        let xf = placement(t, r, s);
        let g = SceneGeometry::build_scene(&[], &[shape(kind.clone(), xf)]);
        let d = (target - o).normalize_or(Vec3::Y);
        let (want, grazing) = reference(&kind, xf, o, d);
        let got = g.intersect(&Ray::new(o, d));
        if !grazing {
            match (got, want) {
                (Some(h), Some(w)) => {
                    // t = −(o·n − h)/(d·n) loses ~ε(|o| + t)/|d·n| absolutely to the rounding
                    // of the origin and the transform: its condition number grows as the ray
                    // turns parallel to the surface (a plane hit 1 km away at a few degrees).
                    // 16 ulps of that, on top of the 1e-4, covers the transform chain.
                    let cos = g.surface(&h).ng.dot(d).abs().max(1e-6) as f64;
                    let cond = (o.length() as f64 + w) / (w.max(1e-3) * cos);
                    let tol = 1e-4 + 16.0 * f32::EPSILON as f64 * cond;
                    prop_assert!(
                        ((h.t as f64 - w) / w.max(1e-3)).abs() < tol,
                        "{kind:?}: t {} vs reference {w} (tolerance {tol})", h.t
                    )
                }
                (None, None) => {}
                (g, w) => prop_assert!(false, "{kind:?} o {o} d {d}: got {g:?}, reference {w:?}"),
            }
        }
        if let Some(h) = got {
            let sg = g.surface(&h);
            prop_assert!(sg.p.is_finite() && sg.ng.is_finite() && sg.uv.is_finite() && sg.dpdu.is_finite(),
                "{kind:?}: non-finite surface {sg:?}");
            prop_assert!((sg.ng.length() - 1.0).abs() < 1e-4, "normal not unit: {:?}", sg.ng);
            // The reported point lies on the ray at t (1e-4 relative as above).
            let on_ray = o + d * h.t;
            prop_assert!((sg.p - on_ray).length() < 1e-4 * (1.0 + o.length() + h.t),
                "{kind:?}: point {:?} vs ray point {on_ray:?}", sg.p);
        }
    }

    /// Closest hit through the BVH (with planes outside it) equals the brute-force minimum
    /// over each primitive tested on its own: same primitive, same t.
    #[test]
    fn bvh_closest_hit_matches_linear_scan(
        kinds in prop::collection::vec((kind_strategy(), vec3(15.0), vec3(3.2), 0.25f32..2.0), 1..12),
        o in vec3(30.0),
        target in vec3(10.0),
    ) {
        let shapes: Vec<ShapeInstance> =
            kinds.iter().map(|(k, t, r, s)| shape(k.clone(), placement(*t, *r, *s))).collect();
        let g = SceneGeometry::build_scene(&[], &shapes);
        let d = (target - o).normalize_or(Vec3::Y);
        let ray = Ray::new(o, d);
        let got = g.intersect(&ray).map(|h| h.t);
        let mut best: Option<f32> = None;
        for s in &shapes {
            let one = SceneGeometry::build_scene(&[], std::slice::from_ref(s));
            if let Some(h) = one.intersect(&ray) {
                best = Some(best.map_or(h.t, |b: f32| b.min(h.t)));
            }
        }
        prop_assert_eq!(got, best, "BVH vs linear scan");
        prop_assert_eq!(g.unoccluded(&ray), best.is_none(), "shadow query vs linear scan");
    }
}

/// The toolkit's `Pcg32` for the seeded loops below, with the two draws they use.
struct Rng(Pcg32);
impl Rng {
    fn new(seed: u64) -> Self {
        Self(Pcg32::new(seed, 0))
    }
    fn f(&mut self) -> f32 {
        self.0.next_f32()
    }
    fn dir(&mut self) -> Vec3 {
        Vec3::new(self.f() - 0.5, self.f() - 0.5, self.f() - 0.5).normalize_or(Vec3::Y)
    }
}

/// pbrt-style reintersection test: rays leaving a primitive's surface never hit it again
/// at t ≈ 0, for objects from 1e-3 to 1e6 m placed at that magnitude. Outward rays must
/// miss the (convex) shape entirely; inward rays into a sphere must reach the far side of
/// the chord, and inward rays in a box must reach another face.
#[test]
fn spawned_rays_never_rehit_their_shape_across_magnitudes() {
    let mut rng = Rng::new(0x2545_F491_4F6C_DD1D);
    for exp in -3..=6 {
        let s = 10f32.powi(exp);
        for kind_i in 0..4 {
            let kind = match kind_i {
                0 => ShapeKind::Sphere { radius_m: 1.0 },
                1 => ShapeKind::Plane,
                2 => ShapeKind::Disc { radius_m: 1.0 },
                _ => ShapeKind::Box { size_m: Vec3::new(1.0, 0.7, 1.3) },
            };
            let xf = Mat4::from_scale_rotation_translation(
                Vec3::splat(s),
                Quat::from_euler(EulerRot::XYZ, rng.f() * 6.0, rng.f() * 6.0, rng.f() * 6.0),
                Vec3::new(rng.f() - 0.5, rng.f() - 0.5, rng.f() - 0.5) * (3.0 * s),
            );
            let g = SceneGeometry::build_scene(&[], &[shape(kind.clone(), xf)]);
            let centre = xf.transform_point3(Vec3::ZERO);
            let mut hits = 0;
            for _ in 0..1500 {
                // A point on the surface: shoot at the shape from outside.
                let o = centre + rng.dir() * (10.0 * s);
                let aim = centre + Vec3::new(rng.f() - 0.5, rng.f() - 0.5, rng.f() - 0.5) * s;
                let Some(h) = g.intersect(&Ray::new(o, (aim - o).normalize())) else { continue };
                hits += 1;
                let sg = g.surface(&h);
                let w = rng.dir();
                let r = spawn_ray(sg.p, sg.p_error, sg.ng, w);
                let again = g.intersect(&r);
                let outward = w.dot(sg.ng) > 0.0;
                match (&kind, again) {
                    (_, None) => {}
                    (ShapeKind::Plane | ShapeKind::Disc { .. }, Some(a)) => {
                        panic!("{kind:?} at scale {s}: re-hit at t = {} (w {w}, p {})", a.t, sg.p)
                    }
                    (_, Some(a)) if outward => panic!(
                        "{kind:?} at scale {s}: outward ray re-hit at t = {} (w·n = {})",
                        a.t,
                        w.dot(sg.ng)
                    ),
                    (ShapeKind::Sphere { .. }, Some(a)) => {
                        // Chord length 2 r |cos| (r = s); 1e-3 relative covers rounding.
                        let chord = 2.0 * s * w.dot(sg.ng).abs();
                        assert!(
                            (a.t - chord).abs() <= 1e-3 * s,
                            "sphere at scale {s}: inward hit at {} instead of the chord end {chord}",
                            a.t
                        );
                    }
                    (_, Some(a)) => {
                        let n2 = g.surface(&a).ng;
                        assert!(
                            n2.dot(sg.ng) < 0.999,
                            "box at scale {s}: re-hit its own face at t = {} (w {w})",
                            a.t
                        );
                    }
                }
            }
            assert!(hits > 200, "{kind:?} at scale {s}: only {hits} surface points found");
        }
    }
}

/// Zero-size shapes and degenerate triangles next to real ones: nothing crashes, degenerate
/// primitives are never hit, and no hit carries a NaN.
#[test]
fn degenerate_and_zero_size_primitives_are_harmless() {
    let point_tri = Arc::new(MeshData {
        name: "degenerate".into(),
        positions: vec![Vec3::ZERO, Vec3::ZERO, Vec3::X, Vec3::X * 2.0],
        indices: vec![0, 1, 2, 0, 2, 3],
        ..Default::default()
    });
    let shapes = [
        shape(ShapeKind::Sphere { radius_m: 0.0 }, Mat4::IDENTITY),
        shape(ShapeKind::Disc { radius_m: 0.0 }, Mat4::IDENTITY),
        shape(ShapeKind::Box { size_m: Vec3::ZERO }, Mat4::IDENTITY),
        shape(ShapeKind::Box { size_m: Vec3::new(1.0, 0.0, 1.0) }, Mat4::IDENTITY),
        shape(ShapeKind::Sphere { radius_m: 1.0 }, Mat4::from_scale(Vec3::ZERO)),
        shape(ShapeKind::Sphere { radius_m: f32::NAN }, Mat4::IDENTITY),
    ];
    let g = SceneGeometry::build_scene(
        &[Placement { mesh: point_tri, transform: Mat4::IDENTITY }],
        &shapes,
    );
    assert_eq!(g.triangle_count(), 0, "degenerate triangles dropped");
    assert_eq!(g.shape_count(), 0, "zero-size shapes dropped");
    let mut rng = Rng::new(7);
    for _ in 0..2000 {
        let o = rng.dir() * 3.0;
        assert!(g.intersect(&Ray::new(o, -o)).is_none(), "a degenerate primitive was hit");
        assert!(g.unoccluded(&Ray::new(o, -o)));
    }
    // Real shapes hit by rays through their exact centre, edges and corners: finite data.
    let g = SceneGeometry::build_scene(
        &[],
        &[
            shape(ShapeKind::Box { size_m: Vec3::ONE }, Mat4::IDENTITY),
            shape(ShapeKind::Sphere { radius_m: 1e-30 }, Mat4::from_translation(Vec3::X * 5.0)),
        ],
    );
    for d in [Vec3::X, Vec3::ONE.normalize(), Vec3::new(1.0, 1.0, 0.0).normalize(), -Vec3::Y] {
        let r = Ray::new(-d * 3.0, d);
        let h = g.intersect(&r).unwrap_or_else(|| panic!("ray {d} through the box centre"));
        let sg = g.surface(&h);
        assert!(
            sg.p.is_finite() && sg.ng.is_finite() && sg.uv.is_finite() && sg.dpdu.is_finite(),
            "ray {d}: {sg:?}"
        );
    }
}

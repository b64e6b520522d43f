//! From the scene's analytic primitives to the renderer's: [`shape_from_instance`] splits a
//! [`ShapeInstance`]'s transform into a rigid frame and folds its scale into the shape's
//! size (height fields are built in world space unless rotated).

use std::sync::Arc;

use glam::{Mat3, Vec2};

use crate::geometry::{Cuboid, Disc, HeightField, Plane, RigidFrame, Shape, Sphere};
use crate::scene::{ShapeInstance, ShapeKind};

/// The renderer's form of an analytic primitive: the transform is split into a rigid frame
/// and the scale folded into the shape's size (see [`ShapeInstance::transform`]).
pub fn shape_from_instance(inst: &ShapeInstance) -> Shape {
    let (scale, rot, origin) = inst.transform.to_scale_rotation_translation();
    let scale = scale.abs();
    let frame = RigidFrame::new(origin, Mat3::from_quat(rot));
    let uv_scale = inst.uv_scale;
    match inst.kind {
        ShapeKind::Sphere { radius_m: radius } => {
            Shape::Sphere(Sphere { frame, radius_m: radius * scale.max_element(), uv_scale })
        }
        ShapeKind::Plane => Shape::Plane(Plane { frame, uv_scale }),
        ShapeKind::Disc { radius_m: radius } => {
            Shape::Disc(Disc { frame, radius_m: radius * scale.x.max(scale.z), uv_scale })
        }
        ShapeKind::Box { size_m: size } => {
            Shape::Cuboid(Cuboid { frame, half: 0.5 * size * scale, uv_scale })
        }
        ShapeKind::HeightField { ref map, size_m: size, height_scale } => {
            let world = size * Vec2::new(scale.x, scale.z);
            let k = height_scale * scale.y;
            // Unrotated: the grid is built in world space (no ray transform per test). Rotated:
            // built about the local origin and placed by the rigid frame.
            let rotated = !Mat3::from_quat(rot).abs_diff_eq(Mat3::IDENTITY, 1e-7);
            let (lift, centre) =
                if rotated { (0.0, Vec2::ZERO) } else { (origin.y, Vec2::new(origin.x, origin.z)) };
            let heights = map.samples.iter().map(|&h| h * k + lift).collect();
            let corner = centre - 0.5 * world;
            let hf = HeightField::new(map.nx, map.nz, heights, corner, world, uv_scale)
                .and_then(|hf| if rotated { hf.with_frame(frame) } else { Some(hf) });
            match hf {
                Some(hf) => Shape::HeightField(Arc::new(hf)),
                // An unusable grid becomes a zero-size sphere, dropped as degenerate.
                None => Shape::Sphere(Sphere { frame, radius_m: 0.0, uv_scale }),
            }
        }
    }
}

//! Scene objects' geometry and ray interaction (the seed paper's "scene objects" module):
//! rays, robust spawning, watertight triangles, analytic shapes (spheres, infinite planes,
//! discs, boxes) and height fields.

mod frame;
mod heightfield;
mod ray;
mod shape;
mod triangle;

pub use frame::{RigidFrame, ShapeHit, ShapeSurface, box_corners};
pub use heightfield::HeightField;
pub use ray::{
    Ray, SHADOW_EPSILON, gamma, next_float_down, next_float_up, offset_ray_origin, spawn_ray,
    spawn_ray_between, spawn_ray_to,
};
pub use shape::{Cuboid, Disc, Plane, Shape, Sphere};
pub use triangle::{ShearedRay, TriangleHit, barycentric_point_error};

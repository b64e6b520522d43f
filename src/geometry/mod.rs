//! Scene objects' geometry and ray interaction (the seed paper's "scene objects" module):
//! rays, robust spawning, and watertight triangles. Analytic primitives (spheres, planes,
//! height fields) join here.

mod ray;
mod triangle;

pub use ray::{
    Ray, SHADOW_EPSILON, gamma, next_float_down, next_float_up, offset_ray_origin, spawn_ray,
    spawn_ray_between, spawn_ray_to,
};
pub use triangle::{ShearedRay, TriangleHit, barycentric_point_error};

//! Small maths helpers shared by every module (the seed paper's "math" module):
//! orthonormal frames and numeric utilities. glam supplies vectors and matrices.

mod frame;

pub use frame::Frame;

/// `sqrt(max(0, x))`: guards against tiny negative arguments from round-off.
#[inline]
pub fn safe_sqrt(x: f32) -> f32 {
    x.max(0.0).sqrt()
}

//! Small maths helpers shared by every module (the seed paper's "math" module):
//! orthonormal frames and numeric utilities. glam supplies vectors and matrices.

mod frame;

pub use frame::Frame;

/// Power heuristic with β = 2 (Veach 1997, §9.2.4) for one sample from each strategy.
#[inline]
pub fn power_heuristic(pdf_a: f32, pdf_b: f32) -> f32 {
    let (a, b) = (pdf_a * pdf_a, pdf_b * pdf_b);
    if a.is_infinite() {
        return 1.0;
    }
    if a + b > 0.0 { a / (a + b) } else { 0.0 }
}

/// `sqrt(max(0, x))`: guards against tiny negative arguments from round-off.
#[inline]
pub fn safe_sqrt(x: f32) -> f32 {
    x.max(0.0).sqrt()
}

//! The xorshift64 stream the geometry tests and the benches draw their rays and triangles
//! from (Marsaglia, "Xorshift RNGs", J. Stat. Softw. 8(14), 2003, shifts 13, 7, 17).
//!
//! Kept beside [`Pcg32`](crate::sampling::Pcg32) rather than replaced by it: the seeded
//! geometry tests and the benches' ray sets were written against this exact stream, and
//! one shared copy keeps their inputs (and the benches' recorded numbers) unchanged.

/// A closure returning uniform floats in [0, 1) with 24 bits each, from the xorshift64
/// state `seed` (any non-zero seed; zero yields 0.0 forever).
pub fn xorshift(seed: u64) -> impl FnMut() -> f32 {
    let mut s = seed;
    move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 40) as f32 / (1u64 << 24) as f32
    }
}

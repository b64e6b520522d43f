//! Small, fast, deterministic random numbers: a PCG32 generator and strong 64-bit integer
//! hashes for deriving seeds.
//!
//! This module owns *independent* pseudo-random numbers only; low-discrepancy sequences live
//! in [`crate::sampling::Sampler`]. Nothing here allocates, and every function is total (no
//! panics on any input).

/// Multiplier of the 64-bit LCG underlying PCG32 (O'Neill 2014, §4.1, the standard
/// 64-bit multiplier from Knuth's MMIX LCG).
const PCG_MULT: u64 = 6_364_136_223_846_793_005;

/// `2^-24`: spacing of the floats produced from the top 24 bits of a 32-bit integer.
const INV_2_POW_24: f32 = 1.0 / 16_777_216.0;

/// PCG32 (PCG-XSH-RR 64/32), from M. E. O'Neill 2014, "PCG: A Family of Simple Fast
/// Space-Efficient Statistically Good Algorithms for Random Number Generation",
/// HMC-CS-2014-0905, §6.3.1: a 64-bit LCG state with an xorshift-high + random-rotation
/// output permutation. Period 2^64 per stream; 2^63 selectable streams.
///
/// `Clone` copies the state, so a clone continues with the identical sequence.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Pcg32 {
    state: u64,
    /// Stream increment; always odd.
    inc: u64,
}

impl Pcg32 {
    /// Seed a generator. `seed` selects the starting point, `stream` selects one of 2^63
    /// independent sequences (its top bit is ignored). Follows the paper's seeding
    /// procedure: state = 0, step, add seed, step.
    #[inline]
    pub fn new(seed: u64, stream: u64) -> Self {
        let mut rng = Self { state: 0, inc: (stream << 1) | 1 };
        rng.step();
        rng.state = rng.state.wrapping_add(seed);
        rng.step();
        rng
    }

    #[inline]
    fn step(&mut self) {
        self.state = self.state.wrapping_mul(PCG_MULT).wrapping_add(self.inc);
    }

    /// Next uniformly distributed 32-bit integer.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.step();
        // XSH-RR output function (O'Neill 2014, §6.3.1).
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Next uniform float in `[0, 1)`; never returns 1.0. Uses the top 24 bits so that every
    /// value is exactly representable (resolution 2^-24, maximum `1 - 2^-24`).
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        u32_to_unit_f32(self.next_u32())
    }
}

/// Map a 32-bit integer to `[0, 1)` using its top 24 bits (exact; maximum `1 - 2^-24`).
#[inline]
pub fn u32_to_unit_f32(x: u32) -> f32 {
    (x >> 8) as f32 * INV_2_POW_24
}

/// Strong 64-bit bit mixer (a bijection on `u64`): the SplitMix64 finaliser of Steele, Lea &
/// Flood 2014, "Fast Splittable Pseudorandom Number Generators" (OOPSLA), with the
/// "Mix13" constants from D. Stafford 2011, "Better Bit Mixing". Every input bit affects
/// every output bit with probability ≈ 1/2.
#[inline]
pub fn mix_bits(mut v: u64) -> u64 {
    v ^= v >> 30;
    v = v.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    v ^= v >> 27;
    v = v.wrapping_mul(0x94d0_49bb_1331_11eb);
    v ^= v >> 31;
    v
}

/// Hash three 64-bit values into one (order-sensitive), e.g. `(pixel, sample, seed)` for
/// seeding. Each value is absorbed by a full [`mix_bits`] round, offset by the 64-bit golden
/// ratio so that zero inputs do not collapse.
#[inline]
pub fn hash3(a: u64, b: u64, c: u64) -> u64 {
    const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;
    let h = mix_bits(a.wrapping_add(GOLDEN));
    let h = mix_bits(h ^ b.wrapping_add(GOLDEN.wrapping_mul(2)));
    mix_bits(h ^ c.wrapping_add(GOLDEN.wrapping_mul(3)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pcg32_is_deterministic_and_streams_differ() {
        let mut a = Pcg32::new(42, 54);
        let mut b = Pcg32::new(42, 54);
        let mut c = Pcg32::new(42, 55);
        let mut same_as_c = 0;
        for i in 0..1000 {
            let (x, y, z) = (a.next_u32(), b.next_u32(), c.next_u32());
            assert_eq!(x, y, "same (seed 42, stream 54) diverged at step {i}");
            same_as_c += (x == z) as u32;
        }
        // Two different streams agreeing on more than a couple of 32-bit outputs in 1000
        // would be a ~1000/2^32 event each: 2 is already wildly unlikely.
        assert!(same_as_c <= 2, "streams 54 and 55 agree {same_as_c} times");
    }

    #[test]
    fn pcg32_f32_in_unit_interval_and_mean_half() {
        let mut r = Pcg32::new(7, 0);
        let n = 100_000;
        let mut sum = 0.0f64;
        for _ in 0..n {
            let u = r.next_f32();
            assert!((0.0..1.0).contains(&u), "next_f32 gave {u} outside [0,1)");
            sum += u as f64;
        }
        let mean = sum / n as f64;
        // Std error of the mean of U(0,1) is sqrt(1/12/n) ≈ 9.1e-4; 5σ ≈ 4.6e-3.
        assert!((mean - 0.5).abs() < 4.6e-3, "mean of {n} PCG floats = {mean}");
    }

    #[test]
    fn unit_float_never_reaches_one() {
        assert!(u32_to_unit_f32(u32::MAX) < 1.0, "u32::MAX mapped to 1.0");
        assert_eq!(u32_to_unit_f32(0), 0.0, "0 must map to 0.0");
    }

    #[test]
    fn mix_bits_avalanches() {
        // Flipping one input bit should flip about half of the 64 output bits.
        let mut total = 0u32;
        let trials = 64 * 16;
        for k in 0..16u64 {
            let x = mix_bits(k.wrapping_mul(0x1234_5678_9abc_def1));
            for bit in 0..64 {
                total += (mix_bits(x) ^ mix_bits(x ^ (1 << bit))).count_ones();
            }
        }
        let mean = total as f64 / trials as f64;
        // Binomial(64, 1/2) mean 32, sd 4; the mean of 1024 trials has sd 0.125: ±1 is 8σ.
        assert!((mean - 32.0).abs() < 1.0, "mean flipped bits = {mean}");
        assert_ne!(hash3(1, 2, 3), hash3(3, 2, 1), "hash3 must be order-sensitive");
        assert_ne!(hash3(0, 0, 0), 0, "hash3(0,0,0) must not be 0");
    }
}

//! The per-pixel sample generator used by the integrator: padded, shuffled, Owen-scrambled
//! Sobol points (Burley 2020, "Practical Hash-based Owen Scrambling", JCGT 9(4)).
//!
//! Design (Burley 2020, §4 "padding" and §3 "shuffling"):
//! * every call to [`Sampler::next_1d`] or [`Sampler::next_2d`] starts a new *pattern* (one
//!   "dimension slot"); each pattern uses the first one or two Sobol dimensions, which form a
//!   (0,2)-sequence in base 2;
//! * the sample index is Owen-scrambled (a random but nested permutation) with a seed hashed
//!   from (pixel, seed, pattern), which decorrelates patterns from each other ("padding") while
//!   keeping every aligned block of 2^k consecutive sample indices a (0,k,2)-net;
//! * each output coordinate is then Owen-scrambled with its own hashed seed.
//!
//! Consequently the number of dimensions is unlimited (no PCG fallback is needed) and up to
//! 2^32 samples per pixel are supported. The only Sobol data needed are the direction numbers
//! of dimension 0 (bit reversal) and dimension 1 (polynomial x + 1, m = 1, the Pascal matrix
//! mod 2: Sobol 1967 / Joe & Kuo 2008 first entry), which are generated below by their
//! recurrence rather than tabulated.
//!
//! The sampler does not allocate, is `Clone`, and is a pure function of
//! `(px, py, sample_index, seed)` and the call order, so results are identical on any thread.

use glam::Vec2;

use super::rng::{hash3, mix_bits, u32_to_unit_f32};

/// Direction numbers of Sobol dimension 1 (primitive polynomial x + 1, initial m₁ = 1).
/// The recurrence for a degree-1 polynomial is `v_k = v_{k-1} ⊕ (v_{k-1} >> 1)` (Bratley &
/// Fox 1988, Algorithm 659, eq. for m_k with s = 1), giving m = 1, 3, 5, 15, 17, 51, ...
const SOBOL_DIM1: [u32; 32] = {
    let mut v = [0u32; 32];
    v[0] = 1 << 31;
    let mut k = 1;
    while k < 32 {
        v[k] = v[k - 1] ^ (v[k - 1] >> 1);
        k += 1;
    }
    v
};

/// Sobol dimension 1 for index `i` (no Gray code: direct XOR of the set bits' directions).
/// Dimension-1 Sobol matrix applied byte by byte: `SOBOL_DIM1_BYTES[b][v]` is the XOR of
/// the direction numbers selected by the bits of byte value `v` at byte position `b`. Four
/// table lookups replace a loop over up to 32 bits (the shuffled index is a full 32-bit
/// value, so that loop always ran 32 mispredicting iterations; profiling showed the sampler
/// at 18 % of a fog render).
const SOBOL_DIM1_BYTES: [[u32; 256]; 4] = {
    let mut t = [[0u32; 256]; 4];
    let mut b = 0;
    while b < 4 {
        let mut v = 0;
        while v < 256 {
            let mut x = 0u32;
            let mut k = 0;
            while k < 8 {
                if v & (1 << k) != 0 {
                    x ^= SOBOL_DIM1[b * 8 + k];
                }
                k += 1;
            }
            t[b][v] = x;
            v += 1;
        }
        b += 1;
    }
    t
};

#[inline]
fn sobol_dim1(i: u32) -> u32 {
    SOBOL_DIM1_BYTES[0][(i & 0xff) as usize]
        ^ SOBOL_DIM1_BYTES[1][((i >> 8) & 0xff) as usize]
        ^ SOBOL_DIM1_BYTES[2][((i >> 16) & 0xff) as usize]
        ^ SOBOL_DIM1_BYTES[3][(i >> 24) as usize]
}

#[inline]
fn laine_karras_permutation(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x
}

/// Base-2 nested uniform (Owen) scramble of a 32-bit fixed-point value (Burley 2020, §3).
#[inline]
fn nested_uniform_scramble(x: u32, seed: u32) -> u32 {
    laine_karras_permutation(x.reverse_bits(), seed).reverse_bits()
}

/// Deterministic low-discrepancy sampler for one pixel sample (see the module docs).
///
/// Create one per (pixel, sample index), then draw dimensions in a fixed order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Sampler {
    /// Hash of (pixel, user seed).
    pixel_seed: u64,
    /// Sample index within the pixel, `0..2^32`.
    sample_index: u32,
    /// Number of patterns (1D or 2D draws) consumed so far.
    dimension: u32,
}

impl Sampler {
    /// A sampler for sample `sample_index` of pixel `(px, py)`; `seed` decorrelates whole
    /// renders (e.g. frames). Samples `0..2^k` of one pixel are stratified in every draw.
    #[inline]
    pub fn new(px: u32, py: u32, sample_index: u32, seed: u64) -> Self {
        Self {
            pixel_seed: hash3(px as u64 | ((py as u64) << 32), seed, 0x0053_6f62_6f6c),
            sample_index,
            dimension: 0,
        }
    }

    /// Seeds of the current pattern: (index shuffle, x scramble, y scramble).
    #[inline]
    fn next_pattern(&mut self) -> (u32, u32, u32) {
        let h =
            mix_bits(self.pixel_seed ^ (self.dimension as u64).wrapping_mul(0xd1b5_4a32_d192_ed03));
        let h2 = mix_bits(h ^ 0x2545_f491_4f6c_dd1d);
        self.dimension = self.dimension.wrapping_add(1);
        (h as u32, (h >> 32) as u32, h2 as u32)
    }

    /// Next sample dimension, uniform in `[0, 1)` (never 1.0).
    #[inline]
    pub fn next_1d(&mut self) -> f32 {
        let (shuffle, sx, _) = self.next_pattern();
        let i = nested_uniform_scramble(self.sample_index, shuffle);
        // Sobol dimension 0 is the bit-reversed index (van der Corput).
        u32_to_unit_f32(nested_uniform_scramble(i.reverse_bits(), sx))
    }

    /// Next two sample dimensions as a point in `[0, 1)²`, stratified jointly (a
    /// (0,k,2)-net over any aligned block of 2^k sample indices).
    #[inline]
    pub fn next_2d(&mut self) -> Vec2 {
        let (shuffle, sx, sy) = self.next_pattern();
        let i = nested_uniform_scramble(self.sample_index, shuffle);
        let x = nested_uniform_scramble(i.reverse_bits(), sx);
        let y = nested_uniform_scramble(sobol_dim1(i), sy);
        Vec2::new(u32_to_unit_f32(x), u32_to_unit_f32(y))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Pcg32;

    #[test]
    fn sobol_dim1_table_matches_bitwise_definition() {
        let bitwise = |mut i: u32| {
            let (mut x, mut k) = (0u32, 0);
            while i != 0 {
                if i & 1 != 0 {
                    x ^= SOBOL_DIM1[k];
                }
                i >>= 1;
                k += 1;
            }
            x
        };
        let mut rng = Pcg32::new(5, 9);
        for i in (0..4096u32).chain((0..4096).map(|_| rng.next_u32())).chain([u32::MAX]) {
            assert_eq!(sobol_dim1(i), bitwise(i), "index {i:#x}");
        }
    }

    #[test]
    fn sobol_dim1_direction_numbers_match_known_m() {
        // m_k for x + 1 are 1, 3, 5, 15, 17, 51 (Bratley & Fox 1988, Table 1 dimension 2).
        for (k, m) in [1u32, 3, 5, 15, 17, 51].into_iter().enumerate() {
            assert_eq!(SOBOL_DIM1[k], m << (31 - k), "direction number {k}");
        }
    }

    #[test]
    fn sampler_is_deterministic_and_clone_continues() {
        let mut a = Sampler::new(17, 3, 1234, 99);
        let mut b = Sampler::new(17, 3, 1234, 99);
        for d in 0..10 {
            assert_eq!(a.next_1d(), b.next_1d(), "dim {d} differs for equal inputs");
        }
        let mut c = a.clone();
        for d in 0..10 {
            assert_eq!(a.next_2d(), c.next_2d(), "clone diverged at draw {d}");
        }
        // Different pixels, sample indices and seeds must give different streams.
        let first = |s: &mut Sampler| (s.next_2d(), s.next_1d());
        let base = first(&mut Sampler::new(17, 3, 1234, 99));
        for other in [
            Sampler::new(18, 3, 1234, 99),
            Sampler::new(17, 4, 1234, 99),
            Sampler::new(17, 3, 1235, 99),
            Sampler::new(17, 3, 1234, 100),
        ] {
            let mut o = other.clone();
            assert_ne!(first(&mut o), base, "{other:?} repeats the base stream");
        }
        // Thread independence: a sampler built on another thread yields the same values.
        let handle = std::thread::spawn(|| {
            let mut s = Sampler::new(5, 6, 7, 8);
            (s.next_1d(), s.next_2d())
        });
        let mut s = Sampler::new(5, 6, 7, 8);
        assert_eq!(handle.join().ok(), Some((s.next_1d(), s.next_2d())), "thread-dependent");
    }

    #[test]
    fn sampler_range_is_half_open_unit() {
        for idx in [0u32, 1, 2, 1000, 65_535, 65_536, u32::MAX] {
            let mut s = Sampler::new(u32::MAX, 0, idx, u64::MAX);
            for d in 0..40 {
                let a = s.next_1d();
                let b = s.next_2d();
                for v in [a, b.x, b.y] {
                    assert!((0.0..1.0).contains(&v), "index {idx} draw {d} gave {v}");
                }
            }
        }
    }

    /// Every one of the first 2^8 samples of a pixel falls in its own cell of every 16×16
    /// grid... and of every elementary 2^a × 2^(8-a) grid: the (0,8,2)-net property.
    #[test]
    fn sobol_first_256_points_form_a_0_8_2_net() {
        for (px, py, seed) in [(0u32, 0u32, 0u64), (123, 45, 6), (9, 9, 1 << 40)] {
            for draw in 0..4 {
                for a in 0..=8u32 {
                    let (nx, ny) = (1usize << a, 1usize << (8 - a));
                    let mut hit = [false; 256];
                    for i in 0..256u32 {
                        let mut s = Sampler::new(px, py, i, seed);
                        for _ in 0..draw {
                            s.next_2d();
                        }
                        let p = s.next_2d();
                        let cell = (p.x * nx as f32) as usize + nx * (p.y * ny as f32) as usize;
                        assert!(
                            !hit[cell],
                            "pixel ({px},{py}) seed {seed} draw {draw}: two of the first 256 points share a {nx}x{ny} cell"
                        );
                        hit[cell] = true;
                    }
                }
                // 1D draws: the first 256 values hit every one of 256 strata.
                let mut hit = [false; 256];
                for i in 0..256u32 {
                    let mut s = Sampler::new(px, py, i, seed);
                    for _ in 0..draw {
                        s.next_1d();
                    }
                    let cell = (s.next_1d() * 256.0) as usize;
                    assert!(
                        !hit[cell],
                        "1D draw {draw} pixel ({px},{py}): stratum {cell} hit twice"
                    );
                    hit[cell] = true;
                }
            }
        }
    }

    /// L2-star discrepancy (Warnock 1972 closed form) of the first 256 2D points is far
    /// below that of 256 independent PCG points.
    #[test]
    fn sobol_discrepancy_beats_random() {
        fn l2_star(pts: &[(f64, f64)]) -> f64 {
            let n = pts.len() as f64;
            let mut s1 = 0.0;
            for &(x, y) in pts {
                s1 += (1.0 - x * x) * (1.0 - y * y);
            }
            let mut s2 = 0.0;
            for &(xi, yi) in pts {
                for &(xj, yj) in pts {
                    s2 += (1.0 - xi.max(xj)) * (1.0 - yi.max(yj));
                }
            }
            (1.0 / 9.0 - s1 / (2.0 * n) + s2 / (n * n)).max(0.0).sqrt()
        }
        let n = 256;
        let sobol: Vec<(f64, f64)> = (0..n)
            .map(|i| {
                let p = Sampler::new(3, 4, i, 5).next_2d();
                (p.x as f64, p.y as f64)
            })
            .collect();
        let mut rng = Pcg32::new(1, 2);
        let random: Vec<(f64, f64)> =
            (0..n).map(|_| (rng.next_f32() as f64, rng.next_f32() as f64)).collect();
        let (ds, dr) = (l2_star(&sobol), l2_star(&random));
        // Random points have E[D²] = (1/2^2 - 1/3^2)/n ≈ 5.4e-4 → D ≈ 0.023 at n = 256;
        // a (0,8,2)-net is O(log n / n) ≈ 0.004. Requiring a 2× gap leaves a wide margin.
        assert!(ds * 2.0 < dr, "Sobol L2* = {ds}, random L2* = {dr}");
    }
}

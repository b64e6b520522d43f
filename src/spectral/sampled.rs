//! Fixed-size spectral samples: the values a path carries at its sampled wavelengths.
//!
//! Every path carries [`N_WAVELENGTHS`] wavelengths (a hero wavelength plus stratified
//! rotations, Wilkie et al. 2014); a [`SampledSpectrum`] holds one value per wavelength.
//! Both are plain `Copy` arrays: nothing here allocates.

use std::ops::{Add, AddAssign, Div, DivAssign, Index, IndexMut, Mul, MulAssign, Neg, Sub};

/// Number of wavelengths carried per path (hero + 3 rotations).
pub const N_WAVELENGTHS: usize = 4;

/// One value per sampled wavelength (radiance, throughput, reflectance, coefficients...).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct SampledSpectrum(pub [f32; N_WAVELENGTHS]);

impl SampledSpectrum {
    /// All components equal to `v`.
    #[inline]
    pub const fn splat(v: f32) -> Self {
        Self([v; N_WAVELENGTHS])
    }
    /// All zero.
    pub const ZERO: Self = Self::splat(0.0);
    /// All one.
    pub const ONE: Self = Self::splat(1.0);

    /// Build from a per-wavelength function.
    #[inline]
    pub fn from_fn(f: impl FnMut(usize) -> f32) -> Self {
        Self(std::array::from_fn(f))
    }
    /// Apply `f` to each component.
    #[inline]
    pub fn map(self, mut f: impl FnMut(f32) -> f32) -> Self {
        Self(self.0.map(&mut f))
    }
    /// True when every component is zero.
    #[inline]
    pub fn is_black(&self) -> bool {
        self.0.iter().all(|&v| v == 0.0)
    }
    /// True when every component is finite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        self.0.iter().all(|v| v.is_finite())
    }
    /// Largest component.
    #[inline]
    pub fn max_component(&self) -> f32 {
        self.0.iter().copied().fold(f32::NEG_INFINITY, f32::max)
    }
    /// Smallest component.
    #[inline]
    pub fn min_component(&self) -> f32 {
        self.0.iter().copied().fold(f32::INFINITY, f32::min)
    }
    /// Mean of the components.
    #[inline]
    pub fn average(&self) -> f32 {
        self.0.iter().sum::<f32>() / N_WAVELENGTHS as f32
    }
    /// Component-wise exp. A grey spectrum (all components equal, as in grey fog, where
    /// most transmittances are taken) costs one `exp`, with the same bits.
    #[inline]
    pub fn exp(self) -> Self {
        let v = self.0[0];
        if self.0.iter().all(|&x| x.to_bits() == v.to_bits()) {
            return Self::splat(v.exp());
        }
        self.map(f32::exp)
    }
    /// Component-wise sqrt.
    #[inline]
    pub fn sqrt(self) -> Self {
        self.map(f32::sqrt)
    }
    /// Component-wise clamp.
    #[inline]
    pub fn clamp(self, lo: f32, hi: f32) -> Self {
        self.map(|v| v.clamp(lo, hi))
    }
    /// Component-wise division that yields 0 where the divisor is 0.
    #[inline]
    pub fn safe_div(self, d: Self) -> Self {
        Self::from_fn(|i| if d.0[i] != 0.0 { self.0[i] / d.0[i] } else { 0.0 })
    }
    /// Linear interpolation `a + (b - a) t` component-wise.
    #[inline]
    pub fn lerp(a: Self, b: Self, t: f32) -> Self {
        Self::from_fn(|i| a.0[i] + (b.0[i] - a.0[i]) * t)
    }
}

impl Index<usize> for SampledSpectrum {
    type Output = f32;
    #[inline]
    fn index(&self, i: usize) -> &f32 {
        &self.0[i]
    }
}
impl IndexMut<usize> for SampledSpectrum {
    #[inline]
    fn index_mut(&mut self, i: usize) -> &mut f32 {
        &mut self.0[i]
    }
}

macro_rules! spectrum_binop {
    ($tr:ident, $f:ident, $tra:ident, $fa:ident, $op:tt) => {
        impl $tr for SampledSpectrum {
            type Output = Self;
            #[inline]
            fn $f(self, o: Self) -> Self {
                Self::from_fn(|i| self.0[i] $op o.0[i])
            }
        }
        impl $tr<f32> for SampledSpectrum {
            type Output = Self;
            #[inline]
            fn $f(self, o: f32) -> Self {
                Self::from_fn(|i| self.0[i] $op o)
            }
        }
        impl $tra for SampledSpectrum {
            #[inline]
            fn $fa(&mut self, o: Self) {
                for i in 0..N_WAVELENGTHS {
                    self.0[i] = self.0[i] $op o.0[i];
                }
            }
        }
        impl $tra<f32> for SampledSpectrum {
            #[inline]
            fn $fa(&mut self, o: f32) {
                for i in 0..N_WAVELENGTHS {
                    self.0[i] = self.0[i] $op o;
                }
            }
        }
    };
}
spectrum_binop!(Add, add, AddAssign, add_assign, +);
spectrum_binop!(Mul, mul, MulAssign, mul_assign, *);
spectrum_binop!(Div, div, DivAssign, div_assign, /);

impl Sub for SampledSpectrum {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self::from_fn(|i| self.0[i] - o.0[i])
    }
}
impl Neg for SampledSpectrum {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        self.map(|v| -v)
    }
}
impl Mul<SampledSpectrum> for f32 {
    type Output = SampledSpectrum;
    #[inline]
    fn mul(self, s: SampledSpectrum) -> SampledSpectrum {
        s * self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arithmetic_is_componentwise() {
        let a = SampledSpectrum([1.0, 2.0, 3.0, 4.0]);
        let b = SampledSpectrum([2.0, 2.0, 0.0, 1.0]);
        assert_eq!((a * b).0, [2.0, 4.0, 0.0, 4.0]);
        assert_eq!((a + b).0, [3.0, 4.0, 3.0, 5.0]);
        assert_eq!(a.safe_div(b).0, [0.5, 1.0, 0.0, 4.0]);
        assert_eq!(a.max_component(), 4.0);
        assert_eq!(a.average(), 2.5);
    }
}

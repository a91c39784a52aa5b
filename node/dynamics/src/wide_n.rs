//! [`WideN`]: N `wide::f64x4` used as one 4N-lane value, every operation applied to the
//! parts one after the other.
//!
//! Why: the rotor-group kernel is a chain of divisions and square roots (the momentum
//! inflow's Halley loop); run on three groups of four at once, the three chains share one
//! loop and overlap in the pipeline instead of waiting one after the other. Lane for lane
//! each operation is the `f64x4` one, so results are bit-identical to N separate groups.

use std::ops::{Add, BitAnd, BitOr, BitXor, Div, Mul, Neg, Not, Sub};

use wide::f64x4;

/// N four-lane values as one (lane `4k + j` is lane j of part k).
#[derive(Clone, Copy, Debug)]
pub(crate) struct WideN<const N: usize>(pub [f64x4; N]);

/// Element-wise arithmetic shared by `f64x4` and [`WideN`] (the lane kernels' pose
/// arithmetic is written once for both).
pub(crate) trait Lane: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> {
    fn splat(v: f64) -> Self;
}

impl Lane for f64x4 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        f64x4::splat(v)
    }
}

impl<const N: usize> Lane for WideN<N> {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        Self([f64x4::splat(v); N])
    }
}

macro_rules! binary {
    ($($trait:ident $method:ident),*) => {$(
        impl<const N: usize> $trait for WideN<N> {
            type Output = Self;
            #[inline(always)]
            fn $method(self, rhs: Self) -> Self {
                Self(std::array::from_fn(|k| $trait::$method(self.0[k], rhs.0[k])))
            }
        }
    )*};
}
binary!(Add add, Sub sub, Mul mul, Div div, BitAnd bitand, BitOr bitor, BitXor bitxor);

impl<const N: usize> Neg for WideN<N> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|v| -v)
    }
}

impl<const N: usize> Not for WideN<N> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        self.map(|v| !v)
    }
}

macro_rules! compare {
    ($($method:ident),*) => {$(
        #[inline(always)]
        pub fn $method(self, rhs: Self) -> Self {
            Self(std::array::from_fn(|k| self.0[k].$method(rhs.0[k])))
        }
    )*};
}

impl<const N: usize> WideN<N> {
    pub const ZERO: Self = Self([f64x4::ZERO; N]);

    #[inline(always)]
    pub fn splat(v: f64) -> Self {
        <Self as Lane>::splat(v)
    }

    #[inline(always)]
    fn map(self, f: impl Fn(f64x4) -> f64x4) -> Self {
        Self(self.0.map(f))
    }

    #[inline(always)]
    pub fn abs(self) -> Self {
        self.map(f64x4::abs)
    }

    #[inline(always)]
    pub fn sqrt(self) -> Self {
        self.map(f64x4::sqrt)
    }

    compare!(simd_lt, simd_le, simd_gt, simd_ge, simd_eq, simd_ne);

    /// `self` a mask: `t` where set, else `f`, lane by lane.
    #[inline(always)]
    pub fn select(self, t: Self, f: Self) -> Self {
        Self(std::array::from_fn(|k| self.0[k].select(t.0[k], f.0[k])))
    }

    /// Every lane of the mask set (one test of the parts' AND).
    #[inline(always)]
    pub fn all(self) -> bool {
        self.0.into_iter().reduce(|a, b| a & b).is_none_or(f64x4::all)
    }

    /// Some lane of the mask set.
    #[inline(always)]
    pub fn any(self) -> bool {
        self.0.into_iter().reduce(|a, b| a | b).is_some_and(f64x4::any)
    }

    /// No lane of the mask set.
    #[inline(always)]
    pub fn none(self) -> bool {
        !self.any()
    }
}

impl<const N: usize> From<[[f64; 4]; N]> for WideN<N> {
    #[inline(always)]
    fn from(v: [[f64; 4]; N]) -> Self {
        Self(v.map(f64x4::from))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_are_the_f64x4_operations() {
        let a = WideN::<2>::from([[1.0, -2.0, 0.5, 9.0], [f64::NAN, 0.0, -0.0, 3.0]]);
        let b = WideN::<2>::from([[3.0, 7.0, -0.5, 9.0], [1.0, -0.0, 0.0, 4.0]]);
        for k in 0..2 {
            let (x, y) = (a.0[k], b.0[k]);
            let bits = |v: f64x4| v.to_array().map(f64::to_bits);
            assert_eq!(bits((a / b + a * b - a).0[k]), bits(x / y + x * y - x));
            assert_eq!(bits(a.simd_lt(b).select(a, -b).0[k]), bits(x.simd_lt(y).select(x, -y)));
            assert_eq!(bits((a.abs().sqrt() ^ WideN::splat(-0.0)).0[k]), bits(x.abs().sqrt() ^ f64x4::splat(-0.0)));
        }
        // Mask reductions over all eight lanes.
        let m = a.simd_le(b);
        assert!(!m.all() && m.any() && !m.none());
        assert!(WideN::<2>::splat(1.0).simd_gt(WideN::ZERO).all());
        assert!(!(!WideN::<2>::splat(1.0).simd_gt(WideN::ZERO)).any());
    }
}

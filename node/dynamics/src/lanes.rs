//! One set of formulas for scalar and SIMD evaluation: the element models that run per
//! blade element (analytic airfoil, BEMT) are written once, generic over [`Lanes`], and
//! instantiated for `f64` (reference, fitting) and `wide::f64x4` / `wide::f64x8` (the BEMT
//! hot loop runs on 8 lanes).
//!
//! The `f64` lanes use the standard library's `exp` and `ln`. The SIMD lanes use
//! [`exp_x4`] and [`ln_x4`] below (and their 8-lane twins in [`x8`]): the same textbook algorithms as `wide`'s, without its
//! special-case handling (infinities, NaN, subnormals, overflow), which the element models
//! never need and which cost as much as the polynomials. Their domains are stated on each;
//! the tests at the end check them against the standard library over those domains.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// The arithmetic the element formulas need.
pub trait Lanes: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self> {
    fn splat(v: f64) -> Self;
    fn abs(self) -> Self;
    fn exp(self) -> Self;
    fn ln(self) -> Self;
    fn sqrt(self) -> Self;
    fn max(self, other: Self) -> Self;
    fn min(self, other: Self) -> Self;
    /// a·b + c (fused where the hardware has it).
    fn mul_add(self, b: Self, c: Self) -> Self;
}

impl Lanes for f64 {
    #[inline(always)]
    fn splat(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn exp(self) -> Self {
        f64::exp(self)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        f64::ln(self)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn max(self, other: Self) -> Self {
        f64::max(self, other)
    }
    #[inline(always)]
    fn min(self, other: Self) -> Self {
        f64::min(self, other)
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        self * b + c
    }
}

/// 1.5·2⁵²: adding it rounds |x| < 2⁵¹ to the nearest integer (ties to even) and leaves
/// that integer in the low mantissa bits.
const ROUND_SHIFTER: f64 = 6_755_399_441_055_744.0;
/// ln 2 split for exact products n·LN2_HI (|n| < 2²⁰): fdlibm `e_exp.c` / `e_log.c`
/// (Sun Microsystems, 1993, <https://www.netlib.org/fdlibm/>).
const LN2_HI: f64 = 6.931_471_803_691_238e-1;
const LN2_LO: f64 = 1.908_214_929_270_587_7e-10;
/// e^{−f} below which (2/π)·e^{−f} is under half an ulp of 1: e^{−38} = 3.1e−17.
const PRANDTL_ONE: f64 = 38.0;
/// e^{−18.8} = 6.8e−9: asin y = y(1 + y²/6 + …) = y to rounding (y²/6 < 8e−18).
const PRANDTL_LINEAR: f64 = 18.8;
/// e^{−2} = 0.135: asin y by its Taylor series to y¹⁷ (next term 0.0098·y¹⁹ < 3e−18·y).
const PRANDTL_SERIES: f64 = 2.0;
/// ln(1/0.625) = 0.470004 (rounded up): e^{−f} < 0.625, the small-argument branch of asin.
const PRANDTL_SMALL: f64 = 0.4701;

/// The 4-lane (`f64x4`, one AVX register) and 8-lane (`f64x8`: two of them, whose
/// independent halves interleave instruction by instruction, which hides the latency of the
/// element loop's long dependency chains) versions of the functions below, from one text.
macro_rules! simd_lanes {
    ($m:ident, $f:ident, $u:ident) => {
        pub mod $m {
            use super::*;
            use wide::{$f, $u};

            impl Lanes for $f {
                #[inline(always)]
                fn splat(v: f64) -> Self {
                    $f::splat(v)
                }
                #[inline(always)]
                fn abs(self) -> Self {
                    $f::abs(self)
                }
                #[inline(always)]
                fn exp(self) -> Self {
                    exp(self)
                }
                #[inline(always)]
                fn ln(self) -> Self {
                    ln(self)
                }
                #[inline(always)]
                fn sqrt(self) -> Self {
                    $f::sqrt(self)
                }
                #[inline(always)]
                fn max(self, other: Self) -> Self {
                    $f::max(self, other)
                }
                #[inline(always)]
                fn min(self, other: Self) -> Self {
                    $f::min(self, other)
                }
                #[inline(always)]
                fn mul_add(self, b: Self, c: Self) -> Self {
                    self * b + c
                }
            }

            #[inline(always)]
            fn to_bits(x: $f) -> $u {
                wide::bytemuck::cast(x)
            }

            #[inline(always)]
            fn from_bits(x: $u) -> $f {
                wide::bytemuck::cast(x)
            }

            /// e^x on the lanes for finite x; x is clamped to [−708, 709] (e^−708 ≈ 3e−308 instead of
            /// an underflow to 0, so that 2ⁿ stays a normal number).
            ///
            /// The reduction of fdlibm `e_exp.c` (Sun Microsystems, 1993, <https://www.netlib.org/fdlibm/>):
            /// x = n ln 2 + r, |r| ≤ ln 2 / 2 (Cody & Waite with the split ln 2), 2ⁿ written into the
            /// exponent bits. e^r by its Taylor polynomial to r¹³ (remainder < r¹⁴/14! = 4e−18 at
            /// |r| = 0.347) in Estrin's scheme (Knuth, *TAOCP* vol. 2, §4.6.4) instead of fdlibm's
            /// rational form: no division, and a dependency chain of about a third (the BEMT element
            /// loop is latency-bound). Relative error ≤ 1e−15 (test `fast_exp_matches_std`).
            #[inline(always)]
            pub fn exp(x: $f) -> $f {
                let sp = $f::splat;
                // 1/k!, k = 2…13 (k! exact in f64 up to 22!, so each is correctly rounded).
                const C: [f64; 12] = {
                    let (mut c, mut factorial, mut k) = ([0.0; 12], 1.0, 2);
                    while k <= 13 {
                        factorial *= k as f64;
                        c[k - 2] = 1.0 / factorial;
                        k += 1;
                    }
                    c
                };
                let x = x.max(sp(-708.0)).min(sp(709.0));
                let t = x * sp(std::f64::consts::LOG2_E) + sp(ROUND_SHIFTER);
                let n = t - sp(ROUND_SHIFTER);
                let r = (x - n * sp(LN2_HI)) - n * sp(LN2_LO);
                let (r2, pair) = (r * r, |a: usize| sp(C[a]) + sp(C[a + 1]) * r);
                let (r4, lo) = (r2 * r2, sp(1.0) + r);
                let r8 = r4 * r4;
                let p0 = (lo + pair(0) * r2) + (pair(2) + pair(4) * r2) * r4;
                let p1 = (pair(6) + pair(8) * r2) + pair(10) * r4;
                let p = p0 + p1 * r8;
                // The low 12 bits of t's pattern hold n mod 4096; (n + 1023) << 52 is the exponent of 2ⁿ
                // (n within −1022…1023 after the clamp).
                let scale = from_bits((to_bits(t) + $u::splat(1023)).unbounded_shl_scalar(52));
                p * scale
            }

            /// ln x on the lanes for finite normal x > 0 (x ≥ 2.2250738585072014e−308).
            ///
            /// fdlibm `e_log.c` (Sun Microsystems, 1993; the 64-bit form of musl's `log.c`):
            /// x = 2ᵏ(1 + f) with √2/2 ≤ 1 + f < √2, s = f/(2 + f),
            /// ln(1 + f) = f − f²/2 + s(f²/2 + R(s²)), R the fdlibm minimax polynomial Lg1…Lg7
            /// (|error| < 2^−58.45). Relative error ≤ 1e−15 (test `fast_ln_matches_std`).
            #[inline(always)]
            pub fn ln(x: $f) -> $f {
                let sp = $f::splat;
                const LG: [f64; 7] = [
                    6.666_666_666_666_735e-1,
                    3.999_999_999_940_942e-1,
                    2.857_142_874_366_239e-1,
                    2.222_219_843_214_978_4e-1,
                    1.818_357_216_161_805e-1,
                    1.531_383_769_920_937_3e-1,
                    1.479_819_860_511_658_6e-1,
                ];
                // Shift the mantissa so that the exponent field steps at √2/2 (0x3fe6a09e…), not at 1.
                let bits = to_bits(x) + $u::splat((0x3ff0_0000_u64 - 0x3fe6_a09e) << 32);
                let k_bits = bits.unbounded_shr_scalar(52) | $u::splat(0x4330_0000_0000_0000);
                let k = from_bits(k_bits) - sp(4_503_599_627_370_496.0 + 1023.0);
                let m = from_bits((bits & $u::splat(0x000f_ffff_ffff_ffff)) + $u::splat(0x3fe6_a09e_0000_0000));
                let f = m - sp(1.0);
                let hfsq = sp(0.5) * f * f;
                let s = f / (sp(2.0) + f);
                let z = s * s;
                let w = z * z;
                let t1 = w * (sp(LG[1]) + w * (sp(LG[3]) + w * sp(LG[5])));
                let t2 = z * (sp(LG[0]) + w * (sp(LG[2]) + w * (sp(LG[4]) + w * sp(LG[6]))));
                let r = t2 + t1;
                s * (hfsq + r) + k * sp(LN2_LO) - hfsq + f + k * sp(LN2_HI)
            }

            /// asin y on the lanes for y in [0, 0.625): y + y·z·P(z)/Q(z), z = y², the rational
            /// approximation of Cephes `asin.c` (S. L. Moshier, *Methods and Programs for Mathematical
            /// Functions*, 1989), in the arrangement of Agner Fog's vector class library
            /// (`vectormath_trig.h`, also `wide`'s `acos`).
            #[inline(always)]
            fn asin_small(y: $f) -> $f {
                let sp = $f::splat;
                let z = y * y;
                let (z2, z3) = (z * z, z * z * z);
                let (z4, z5) = (z2 * z2, z2 * z3);
                let p = (z3 * sp(5.444_622_390_564_711) + sp(-8.198_089_802_484_825))
                    + (z4 * sp(-6.019_598_008_014_124e-1) + z * sp(1.956_261_983_317_594_8e1))
                    + (z5 * sp(4.253_011_369_004_428e-3) + z2 * sp(-1.626_247_967_210_700_2e1));
                let q = (z4 * sp(-1.474_091_372_988_853_8e1) + z5)
                    + (z3 * sp(7.049_610_280_856_842e1) + z * sp(1.395_105_614_657_485_7e2))
                    + (z2 * sp(-1.471_791_292_232_726e2) + sp(-4.918_853_881_490_881e1));
                y * (p / q * z) + y
            }

            /// acos y on the lanes for y in [0.625, 1]: √(2w)(1 + w R(w)/S(w)), w = 1 − y (Cephes
            /// `asin.c` R/S, same arrangement as [`asin_small`](self::asin_small)).
            #[inline(always)]
            fn acos_near_one(y: $f) -> $f {
                let sp = $f::splat;
                let w = sp(1.0) - y;
                let (w2, w3) = (w * w, w * w * w);
                let w4 = w2 * w2;
                let r = w3 * sp(-5.634_242_780_008_963e-1)
                    + w2 * sp(6.968_710_824_104_713)
                    + (w4 * sp(2.967_721_961_301_243e-3) + (w * sp(-2.556_901_049_652_825e1) + sp(2.853_665_548_261_061_6e1)));
                let s = (w3 * sp(-2.194_779_531_642_920_7e1) + w4)
                    + (w2 * sp(1.470_656_354_026_815e2) + (w * sp(-3.838_770_957_603_691e2) + sp(3.424_398_657_913_078_5e2)));
                let xb = (w + w).sqrt();
                xb * (r / s * w) + xb
            }

            /// acos y on the lanes for y in [0, 1] (the caller guarantees the range): both branches of
            /// `asin_small` and `acos_near_one`, one selected per lane. Absolute error
            /// ≤ 1e−15 (test `fast_acos_matches_std`).
            #[inline(always)]
            pub fn acos01(y: $f) -> $f {
                let big = y.simd_ge($f::splat(0.625));
                big.select(acos_near_one(y), $f::splat(std::f64::consts::FRAC_PI_2) - asin_small(y))
            }

            /// asin y = Σ (2k)!/(4ᵏ(k!)²(2k+1)) y^{2k+1} (Abramowitz & Stegun 4.4.40), to y¹⁷, for
            /// y ≤ 0.135 on the lanes.
            #[inline(always)]
            fn asin_series(y: $f) -> $f {
                let sp = $f::splat;
                const C: [f64; 8] = [
                    1.0 / 6.0,
                    3.0 / 40.0,
                    5.0 / 112.0,
                    35.0 / 1152.0,
                    63.0 / 2816.0,
                    231.0 / 13312.0,
                    143.0 / 10240.0,
                    6435.0 / 557_056.0,
                ];
                let z = y * y;
                let mut p = sp(C[7]);
                for c in [C[6], C[5], C[4], C[3], C[2], C[1], C[0]] {
                    p = p * z + sp(c);
                }
                y + y * z * p
            }

            /// Prandtl's loss factor (2/π) acos(e^{−f}) on the lanes for f ≥ 0 (Leishman, *Principles of
            /// Helicopter Aerodynamics*, 2nd ed., §3.6.1). Exact to rounding (the same value as
            /// [`acos01`] of [`exp`]), cheaper where all lanes are in the same range:
            /// f > 38: 1; f > 18.8: 1 − (2/π)e^{−f}; f > 2: 1 − (2/π) asin(e^{−f}) by its series;
            /// f > 0.4701: the same with one rational branch of asin; otherwise both branches of acos.
            /// Test `prandtl_tiers_match_std`.
            #[inline(always)]
            pub fn prandtl(f: $f) -> $f {
                let sp = $f::splat;
                let one = sp(1.0);
                if f.simd_gt(sp(PRANDTL_ONE)).all() {
                    return one;
                }
                let y = exp(-f);
                let two_pi = sp(std::f64::consts::FRAC_2_PI);
                if f.simd_gt(sp(PRANDTL_LINEAR)).all() {
                    return one - two_pi * y;
                }
                if f.simd_gt(sp(PRANDTL_SERIES)).all() {
                    return one - two_pi * asin_series(y);
                }
                if f.simd_gt(sp(PRANDTL_SMALL)).all() {
                    return one - two_pi * asin_small(y);
                }
                two_pi * acos01(y)
            }
        }
    };
}

// Four lanes: checked by the tests below against the scalar functions; the engine's
// kernels use eight.
#[cfg(test)]
simd_lanes!(x4, f64x4, u64x4);
simd_lanes!(x8, f64x8, u64x8);
#[cfg(test)]
pub use x4::{acos01 as acos01_x4, exp as exp_x4, ln as ln_x4, prandtl as prandtl_x4};

#[cfg(test)]
mod tests {
    use super::*;
    use wide::f64x4;

    /// Largest relative error of `fast` against `exact` over `xs` (absolute where |exact| < 1).
    fn worst(xs: &[f64], fast: impl Fn(f64x4) -> f64x4, exact: impl Fn(f64) -> f64) -> (f64, f64) {
        let mut w = (0.0, 0.0);
        for c in xs.chunks(4) {
            let mut a = [c[0]; 4];
            a[..c.len()].copy_from_slice(c);
            let y = fast(f64x4::from(a)).to_array();
            for (l, &x) in a.iter().enumerate() {
                let e = exact(x);
                let err = (y[l] - e).abs() / e.abs().max(1.0);
                if err > w.0 {
                    w = (err, x);
                }
            }
        }
        w
    }

    /// A log-spaced and a uniform sweep of `n` points each over [lo, hi] (lo > 0 for log).
    fn sweep(lo: f64, hi: f64, n: usize) -> Vec<f64> {
        let mut v: Vec<f64> = (0..=n).map(|i| lo + (hi - lo) * i as f64 / n as f64).collect();
        if lo > 0.0 {
            v.extend((0..=n).map(|i| lo * (hi / lo).powf(i as f64 / n as f64)));
        }
        v
    }

    // Tolerances: 1e−15 relative (≈ 5 ulp) is far below anything the element models resolve
    // (their inputs carry 1e−12 and more), and within what the algorithms guarantee
    // (fdlibm: < 1 ulp; the Taylor tail 1.7e−16; rounding of ~15 operations).

    #[test]
    fn fast_exp_matches_std() {
        let mut xs = sweep(-708.0, 709.0, 200_000);
        xs.extend(sweep(-1.0, 1.0, 100_000));
        let (e, at) = worst(&xs, exp_x4, f64::exp);
        // Relative to e^x itself, not to max(1, e^x): check that separately.
        let rel = xs.iter().map(|&x| (exp_x4(f64x4::splat(x)).to_array()[0] / x.exp() - 1.0).abs()).fold(0.0, f64::max);
        assert!(e < 1e-15 && rel < 1e-15, "exp: {e} at {at}, relative {rel}");
        // The clamp: far below the range, a tiny positive number, never NaN.
        let y = exp_x4(f64x4::splat(-1e6)).to_array()[0];
        assert!(y > 0.0 && y < 1e-307);
    }

    #[test]
    fn fast_ln_matches_std() {
        let mut xs = sweep(2.2250738585072014e-308, 1e300, 200_000);
        xs.extend(sweep(0.5, 2.0, 100_000));
        xs.extend(sweep(1e-300, 100.0, 100_000));
        let rel = xs.iter().map(|&x| {
            let (f, e) = (ln_x4(f64x4::splat(x)).to_array()[0], x.ln());
            (f - e).abs() / e.abs().max(1e-300)
        });
        // Near x = 1, ln x → 0: relative error there is measured against |ln x| itself.
        let worst = rel.fold(0.0, f64::max);
        assert!(worst < 1e-15, "ln: {worst}");
    }

    #[test]
    fn prandtl_tiers_match_std() {
        // Every tier, and blocks that mix tiers (one lane decides), against the libm formula.
        let mut fs = sweep(0.0, 60.0, 300_000);
        fs.extend(sweep(1e-12, 60.0, 100_000));
        fs.extend(
            [PRANDTL_SMALL, PRANDTL_SERIES, PRANDTL_LINEAR, PRANDTL_ONE].iter().flat_map(|&t| [t * (1.0 - 1e-15), t, t * (1.0 + 1e-15)]),
        );
        let exact = |f: f64| std::f64::consts::FRAC_2_PI * (-f).exp().acos();
        // acos is ill-conditioned near 1 (small f): an ulp of e^{−f} moves acos by
        // ulp/√(1 − e^{−2f}); allow 4 ulp of that besides 1e−15.
        let tol = |f: f64| 1e-15 + 4.0 * f64::EPSILON / (-(-2.0 * f).exp_m1()).sqrt();
        for c in fs.chunks(4) {
            let mut a = [c[0]; 4];
            a[..c.len()].copy_from_slice(c);
            let y = prandtl_x4(f64x4::from(a)).to_array();
            for l in 0..4 {
                assert!((y[l] - exact(a[l])).abs() <= tol(a[l]), "uniform blocks: {} at {}", y[l] - exact(a[l]), a[l]);
            }
        }
        for &lane in &[0.1, 1.0, 5.0, 25.0, 50.0] {
            for c in fs.chunks(3).step_by(97) {
                let mut a = [lane; 4];
                a[..c.len()].copy_from_slice(c);
                let y = prandtl_x4(f64x4::from(a)).to_array();
                for l in 0..4 {
                    assert!((y[l] - exact(a[l])).abs() <= tol(a[l]), "{a:?}");
                }
            }
        }
    }

    #[test]
    fn fast_acos_matches_std() {
        let mut xs = sweep(0.0, 1.0, 400_000);
        xs.extend(sweep(1e-12, 1.0, 100_000));
        xs.extend([0.625, 0.625 - 1e-16, 1.0 - 1e-16, 1.0]);
        let (e, at) = worst(&xs, acos01_x4, f64::acos);
        assert!(e < 1e-15, "acos: {e} at {at}");
    }

    /// The 8-lane functions are the 4-lane text instantiated again: equal bit for bit over a
    /// sweep of blocks (Prandtl's tiers are chosen per block, so only where both halves of
    /// an 8-lane block pick the tier the 4-lane blocks pick; elsewhere they agree to the
    /// tolerance of `prandtl_tiers_match_std`).
    #[test]
    fn eight_lanes_equal_four_lanes() {
        let xs = sweep(1e-9, 60.0, 20_000);
        for c in xs.chunks_exact(8) {
            let (lo, hi) = (f64x4::from([c[0], c[1], c[2], c[3]]), f64x4::from([c[4], c[5], c[6], c[7]]));
            let x = wide::f64x8::from([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]]);
            let f4 = |f: fn(f64x4) -> f64x4| [f(lo).to_array(), f(hi).to_array()].concat();
            for (a, b) in [(x8::exp(-x), f4(|v| exp_x4(-v))), (x8::ln(x), f4(ln_x4)), (x8::prandtl(x), f4(prandtl_x4))] {
                assert_eq!(a.to_array().map(f64::to_bits).to_vec(), b.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), "{c:?}");
            }
        }
    }
}

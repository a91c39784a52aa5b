//! Table look-up shared by the airframe models: clamped linear and bilinear interpolation,
//! and the flow angle [`atan2`] they are indexed by.
//!
//! No allocation and no panic on malformed tables (empty, ragged, NaN): a missing entry
//! gives NaN, which validation is there to prevent.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

use wide::f64x4;

/// Cephes `atan.c` (S. L. Moshier, Cephes Math Library 2.8, 2000; the same constants are in
/// the `wide` crate's `f64x4::atan`): atan x = x + x³·P(x²)/Q(x²) on 0 ≤ x ≤ 0.66, a degree
/// 4/5 rational minimax approximation with peak relative error 2.6e-18 (Cephes'
/// documentation), Q monic.
#[allow(clippy::excessive_precision, clippy::unreadable_literal)]
const ATAN_P: [f64; 5] = [
    -8.750608600031904122785E-1,
    -1.615753718733365076637E1,
    -7.500855792314704667340E1,
    -1.228866684490136173410E2,
    -6.485021904942025371773E1,
];
#[allow(clippy::excessive_precision, clippy::unreadable_literal)]
const ATAN_Q: [f64; 5] =
    [2.485846490142306297962E1, 1.650270098316988542046E2, 4.328810604912902668951E2, 4.853903996359136964868E2, 1.945506571482613964425E2];
/// tan(3π/8) = 1 + √2: Cephes' upper reduction threshold.
#[allow(clippy::excessive_precision, clippy::unreadable_literal)]
const TAN_3PI_8: f64 = 2.41421356237309504880;
/// Cephes' lower reduction threshold.
const ATAN_SMALL: f64 = 0.66;
/// π/2 − fl(π/2): the low part Cephes adds back after the reduction.
#[allow(clippy::excessive_precision, clippy::unreadable_literal)]
const MOREBITS: f64 = 6.123233995736765886130E-17;

/// `y.atan2(x)` (rad, in [−π, π]) without a libm call: Cephes' three-interval reduction of
/// atan(|y|/|x|), done on |y| and |x| directly (so `(|y| − |x|)/(|y| + |x|)` is formed
/// without the rounding of the quotient), the rational kernel above, then the quadrant.
/// Two divisions and about twenty flops, against ~130 instructions for glibc's
/// correctly-rounded `atan2`.
///
/// Accuracy (test `fast_atan2_matches_libm`): within 1.4e-15 rad of `f64::atan2` over a
/// dense sweep of the circle and of magnitudes 1e-300…1e300 (a few ulps of π; the kernel
/// itself is accurate to 2.6e-18 relative, the rest is the rounding of the reduction and of
/// π − θ). Exact at 0, ±π/2, ±π; odd in `y`; signed zeros, infinities and NaN are handed to
/// `f64::atan2`, so those cases are bit-identical to it.
#[inline]
pub(crate) fn atan2(y: f64, x: f64) -> f64 {
    let (a, b) = (y.abs(), x.abs());
    // Finite, and not both zero (the comparisons are false for NaN).
    if !(a < f64::INFINITY && b < f64::INFINITY && a + b > 0.0) {
        return y.atan2(x);
    }
    let (t, base, low) = if a > TAN_3PI_8 * b {
        (-b / a, FRAC_PI_2, MOREBITS)
    } else if a > ATAN_SMALL * b {
        ((a - b) / (a + b), FRAC_PI_4, 0.5 * MOREBITS)
    } else {
        (a / b, 0.0, 0.0)
    };
    let z = t * t;
    let p = (((ATAN_P[0] * z + ATAN_P[1]) * z + ATAN_P[2]) * z + ATAN_P[3]) * z + ATAN_P[4];
    let q = ((((z + ATAN_Q[0]) * z + ATAN_Q[1]) * z + ATAN_Q[2]) * z + ATAN_Q[3]) * z + ATAN_Q[4];
    let theta = base + (t * (z * p / q) + t + low);
    let theta = if x < 0.0 { PI - theta } else { theta };
    theta.copysign(y)
}

/// [`atan2`] on four lanes, lane for lane the same IEEE operations (the region is chosen
/// per lane by selects, so each lane divides exactly the numerator and denominator of its
/// scalar branch). `None` when a lane is outside the hot path (not finite, or both zero),
/// so the caller evaluates the lanes one by one.
#[inline(always)]
pub(crate) fn atan2_x4(y: f64x4, x: f64x4) -> Option<f64x4> {
    let sp = f64x4::splat;
    let (a, b) = (y.abs(), x.abs());
    let inf = sp(f64::INFINITY);
    if !(a.simd_lt(inf) & b.simd_lt(inf) & (a + b).simd_gt(f64x4::ZERO)).all() {
        return None;
    }
    let r1 = a.simd_gt(sp(TAN_3PI_8) * b);
    let r2 = a.simd_gt(sp(ATAN_SMALL) * b);
    let num = r1.select(-b, r2.select(a - b, a));
    let den = r1.select(a, r2.select(a + b, b));
    let base = r1.select(sp(FRAC_PI_2), r2.select(sp(FRAC_PI_4), f64x4::ZERO));
    let low = r1.select(sp(MOREBITS), r2.select(sp(0.5 * MOREBITS), f64x4::ZERO));
    let t = num / den;
    let z = t * t;
    let p = (((sp(ATAN_P[0]) * z + sp(ATAN_P[1])) * z + sp(ATAN_P[2])) * z + sp(ATAN_P[3])) * z + sp(ATAN_P[4]);
    let q = ((((z + sp(ATAN_Q[0])) * z + sp(ATAN_Q[1])) * z + sp(ATAN_Q[2])) * z + sp(ATAN_Q[3])) * z + sp(ATAN_Q[4]);
    let theta = base + (t * (z * p / q) + t + low);
    let theta = x.simd_lt(f64x4::ZERO).select(sp(PI) - theta, theta);
    // copysign(theta, y)
    let sign = sp(-0.0);
    Some((theta & !sign) | (y & sign))
}

/// Bracketing indices and weight of `x` in the increasing abscissae `xs`, clamped at the
/// ends (the end values are held outside the table). `None` for an empty table.
pub(crate) fn bracket(xs: &[f64], x: f64) -> Option<(usize, usize, f64)> {
    let n = xs.len();
    let (&first, &last) = (xs.first()?, xs.last()?);
    if n == 1 || x <= first {
        return Some((0, 0, 0.0));
    }
    if x >= last {
        return Some((n - 1, n - 1, 0.0));
    }
    let j = xs.partition_point(|&v| v <= x).clamp(1, n - 1);
    let d = xs[j] - xs[j - 1];
    Some((j - 1, j, if d > 0.0 { (x - xs[j - 1]) / d } else { 0.0 }))
}

/// `ys(x)` by linear interpolation, end values held outside; NaN for an empty table.
/// An empty `ys` with a non-empty `xs` is an omitted optional column: 0.
pub(crate) fn interp1(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    if ys.is_empty() && !xs.is_empty() {
        return 0.0;
    }
    let n = xs.len().min(ys.len());
    match bracket(&xs[..n], x) {
        Some((i, j, t)) => ys[i] + t * (ys[j] - ys[i]),
        None => f64::NAN,
    }
}

/// `table[i][j]` (row per `xs`, column per `ys`) at (x, y) by bilinear interpolation,
/// clamped at the edges. An empty table is an omitted optional one: 0.
pub(crate) fn bilinear(xs: &[f64], ys: &[f64], table: &[Vec<f64>], x: f64, y: f64) -> f64 {
    if table.is_empty() {
        return 0.0;
    }
    let (Some((i0, i1, t)), Some((j0, j1, u))) = (bracket(xs, x), bracket(ys, y)) else {
        return f64::NAN;
    };
    let v = |i: usize, j: usize| table.get(i).and_then(|r| r.get(j)).copied().unwrap_or(f64::NAN);
    let lo = v(i0, j0) + u * (v(i0, j1) - v(i0, j0));
    let hi = v(i1, j0) + u * (v(i1, j1) - v(i1, j0));
    lo + t * (hi - lo)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_atan2_matches_libm() {
        // Dense sweep of the circle (2e6 angles, including the reduction thresholds), at
        // several magnitudes, against glibc's correctly rounded atan2.
        let mut worst = 0.0_f64;
        let n = 2_000_000;
        for scale in [1e-300, 1e-8, 1.0, 27.5, 1e8, 1e300] {
            for i in 0..=n {
                let a = -PI + 2.0 * PI * i as f64 / n as f64;
                let (y, x) = (scale * a.sin(), scale * a.cos());
                let e = (atan2(y, x) - y.atan2(x)).abs();
                worst = worst.max(e);
            }
        }
        // Ratios at and around the thresholds, and tiny/huge ratios.
        for r in [0.0, 1e-300, 1e-20, 1e-8, 0.4142, 0.66, 0.66 + 1e-16, 1.0, TAN_3PI_8, 2.5, 1e8, 1e300] {
            for (y, x) in [(r, 1.0), (1.0, r), (-r, 1.0), (r, -1.0), (-1.0, -r)] {
                worst = worst.max((atan2(y, x) - y.atan2(x)).abs());
            }
        }
        assert!(worst <= 1.4e-15, "worst {worst:e}");
        // Exact at the axes; odd; special values as libm.
        assert_eq!(atan2(0.0, 3.0), 0.0);
        assert_eq!(atan2(1.0, 0.0), FRAC_PI_2);
        assert_eq!(atan2(-1.0, 0.0), -FRAC_PI_2);
        assert_eq!(atan2(0.0, -3.0), PI);
        assert_eq!(atan2(-0.0, -3.0), -PI);
        assert_eq!(atan2(1.0, 1.0), FRAC_PI_4);
        for (y, x) in
            [(0.0, 0.0), (-0.0, -0.0), (0.0, -0.0), (f64::INFINITY, 1.0), (1.0, f64::NEG_INFINITY), (f64::INFINITY, f64::INFINITY)]
        {
            assert_eq!(atan2(y, x).to_bits(), y.atan2(x).to_bits(), "({y}, {x})");
        }
        assert!(atan2(f64::NAN, 1.0).is_nan() && atan2(1.0, f64::NAN).is_nan());
        for k in 0..1000 {
            let (y, x) = (0.37 * k as f64 - 150.0, 0.91 * k as f64 - 400.0);
            assert_eq!(atan2(-y, x), -atan2(y, x));
        }
    }

    #[test]
    fn fast_atan2_is_monotone_across_the_reduction_thresholds() {
        // Continuity where the reduction switches: successive angles never decrease.
        for r0 in [ATAN_SMALL, TAN_3PI_8] {
            let mut prev = atan2(r0 * (1.0 - 1e-12), 1.0);
            for k in -1000..=1000 {
                let r = r0 * (1.0 + 1e-15 * k as f64);
                let v = atan2(r, 1.0);
                assert!(v >= prev - 4.5e-16, "r={r}: {v} < {prev}");
                prev = prev.max(v);
            }
        }
    }

    #[test]
    fn interpolates_clamps_and_survives_bad_tables() {
        let xs = [0.0, 1.0, 3.0];
        let ys = [0.0, 2.0, 0.0];
        // Exact arithmetic on these values: 1e-15 is round-off only.
        assert!((interp1(&xs, &ys, 0.5) - 1.0).abs() < 1e-15);
        assert!((interp1(&xs, &ys, 2.0) - 1.0).abs() < 1e-15);
        assert_eq!(interp1(&xs, &ys, -5.0), 0.0);
        assert_eq!(interp1(&xs, &ys, 9.0), 0.0);
        assert!(interp1(&xs, &ys, f64::NAN).is_nan());
        assert!(interp1(&[], &[], 1.0).is_nan());
        let grid = vec![vec![0.0, 1.0], vec![2.0, 3.0]];
        assert!((bilinear(&[0.0, 1.0], &[0.0, 1.0], &grid, 0.5, 0.5) - 1.5).abs() < 1e-15);
        let ragged = vec![vec![0.0], vec![]];
        assert!(bilinear(&[0.0, 1.0], &[0.0, 1.0], &ragged, 0.5, 0.5).is_nan());
    }
}

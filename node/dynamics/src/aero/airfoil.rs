//! The 13-parameter analytic full-range airfoil model (paper 5.3, figures 3–8): CL and CD
//! over −180°…180° from closed-form expressions, no table look-up, C¹ everywhere.
//!
//! The paper names the parameters but its reference 17 is not available; the formulas
//! below are ours, built on a published full-range method and documented here.
//!
//! # Extended range (7 parameters): normal and tangential force, after Lindenburg
//! C. Lindenburg, "Stall coefficients: aerodynamic airfoil coefficients at large angles of
//! attack", ECN-RX--01-004 (2001): in fully separated flow the section force is split into a normal part, a flat-plate law scaled
//! by the drag at 90°, and a tangential part from skin friction and nose (leading-edge)
//! suction. With s = sin α, c = cos α:
//! * Cn_sep = DragAt90 · s/(0.56 + 0.44|s|) · (1 + Cn1·c + Cn2·c²) + Cn3 · s · w_r,
//!   w_r = 1/(1 + (2(1 + c)/Cn4²)²).
//!   The first factor is Lindenburg's flat-plate normal-force law (it equals DragAt90 at
//!   90° and has slope DragAt90/0.56 at 0° and 180°); Cn1 makes the leading-edge-first
//!   half (|α| < 90°) differ from the trailing-edge-first half, Cn2 changes the fullness of
//!   the curve symmetrically (both vanish at 90°, so DragAt90 keeps its meaning);
//!   Cn3 (1/rad) is the extra normal-force slope of the reversed attached flow near ±180°
//!   (trailing edge first) and Cn4 (rad) the half-width of that reversed linear range.
//! * Ct_sep = FrictionDrag · c − 4 r_n · s², with the leading-edge radius
//!   r_n/c = 1.1019 (t/c)² of the NACA four-digit thickness form (Abbott & von Doenhoff,
//!   *Theory of Wing Sections*, §6.4) from RelativeThickness t/c: friction along the chord,
//!   and a suction toward the leading edge that grows with the nose radius.
//! * CL_sep = Cn c − Ct s, CD_sep = Cn s + Ct c.
//!
//! # Low angles (6 parameters): the attached-flow model and its blend
//! * CL_att = LiftSlope · sin(α − AngleOfAttackNoLift) (the thin-airfoil slope, periodic).
//! * q = 2(1 − cos(α − LinearRangeCenter)) / LinearLiftRange² (≈ ((α − α_c)/Δα)²,
//!   periodic and smooth), CD_att = FrictionDrag + DragBucketDrop · q: the drag bucket,
//!   lowest (FrictionDrag) at LinearRangeCenter (the paper's "phase shift") and higher by
//!   DragBucketDrop at the ends of the linear range.
//! * Blend f = 1/(1 + q^k), k = LinearRangeFlatness ≥ 1: f ≈ 1 inside the linear range,
//!   ½ at its ends, → 0 beyond; larger k gives a flatter plateau and a sharper stall.
//! * CL = f CL_att + (1 − f) CL_sep, CD = f CD_att + (1 − f) CD_sep.
//!
//! Every piece is C∞ except |s| (C¹: s/(a + b|s|) has derivative a/(a + b|s|)²) and q^k at
//! q = 0 (C¹ for k ≥ 1), so CL(α) and CD(α) are C¹ over the circle, the ±180° wrap included.
//! The model reads only sin α and cos α, so the BEMT evaluates it without any angle.

use serde::{Deserialize, Serialize};

use crate::lanes::Lanes;
use crate::problems::Problems;

/// NACA four-digit leading-edge radius over chord per (t/c)² (Abbott & von Doenhoff §6.4).
pub const NOSE_RADIUS_PER_THICKNESS2: f64 = 1.1019;

/// The paper's 13 parameters (angles in degrees, as in files; everything else
/// dimensionless or per radian, as named).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AnalyticAirfoil {
    /// Fore/aft asymmetry of the separated normal force (dimensionless).
    pub cn1: f64,
    /// Symmetric fullness of the separated normal force (dimensionless).
    pub cn2: f64,
    /// Extra normal-force slope of the reversed attached flow near ±180° (1/rad).
    pub cn3: f64,
    /// Half-width of the reversed attached range (rad).
    pub cn4: f64,
    /// Thickness over chord t/c (sets the nose radius of the tangential suction).
    pub relative_thickness: f64,
    /// Section drag coefficient at 90° (flat-plate normal force).
    pub drag_at_90: f64,
    /// Skin-friction (minimum) drag coefficient.
    pub friction_drag: f64,
    /// Zero-lift angle of attack (deg).
    pub angle_of_attack_no_lift_deg: f64,
    /// Attached-flow lift-curve slope (1/rad).
    pub lift_slope_per_rad: f64,
    /// Half-width of the linear lift range (deg): the blend is ½ there.
    pub linear_lift_range_deg: f64,
    /// Drag rise from the bottom of the bucket to the ends of the linear range.
    pub drag_bucket_drop: f64,
    /// Exponent k ≥ 1 of the blend: flatness of the linear range, sharpness of stall.
    pub linear_range_flatness: f64,
    /// Centre of the linear range and of the drag bucket (deg).
    pub linear_range_center_deg: f64,
}

/// Number of model parameters.
pub const N_PARAMS: usize = 13;

/// Lift and drag coefficients at one angle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LiftDrag {
    /// Lift coefficient.
    pub cl: f64,
    /// Drag coefficient.
    pub cd: f64,
}

impl AnalyticAirfoil {
    /// A symmetric section of relative thickness `t`, typical of NACA 00xx at Re ~ 1e6 (the
    /// usual starting point of a fit).
    pub fn symmetric(t: f64) -> Self {
        Self {
            cn1: 0.0,
            cn2: 0.0,
            cn3: 4.0,
            cn4: 0.15,
            relative_thickness: t,
            drag_at_90: 1.8,
            friction_drag: 0.008,
            angle_of_attack_no_lift_deg: 0.0,
            lift_slope_per_rad: 6.3,
            linear_lift_range_deg: 14.0,
            drag_bucket_drop: 0.01,
            linear_range_flatness: 4.0,
            linear_range_center_deg: 0.0,
        }
    }

    /// Parameters in SI (radians), in the paper's order: Cn1, Cn2, Cn3, Cn4,
    /// RelativeThickness, DragAt90, FrictionDrag, AngleOfAttackNoLift, LiftSlope,
    /// LinearLiftRange, DragBucketDrop, LinearRangeFlatness, LinearRangeCenter.
    pub fn to_vector(&self) -> [f64; N_PARAMS] {
        [
            self.cn1,
            self.cn2,
            self.cn3,
            self.cn4,
            self.relative_thickness,
            self.drag_at_90,
            self.friction_drag,
            self.angle_of_attack_no_lift_deg.to_radians(),
            self.lift_slope_per_rad,
            self.linear_lift_range_deg.to_radians(),
            self.drag_bucket_drop,
            self.linear_range_flatness,
            self.linear_range_center_deg.to_radians(),
        ]
    }

    /// Inverse of [`AnalyticAirfoil::to_vector`].
    pub fn from_vector(p: &[f64; N_PARAMS]) -> Self {
        Self {
            cn1: p[0],
            cn2: p[1],
            cn3: p[2],
            cn4: p[3],
            relative_thickness: p[4],
            drag_at_90: p[5],
            friction_drag: p[6],
            angle_of_attack_no_lift_deg: p[7].to_degrees(),
            lift_slope_per_rad: p[8],
            linear_lift_range_deg: p[9].to_degrees(),
            drag_bucket_drop: p[10],
            linear_range_flatness: p[11],
            linear_range_center_deg: p[12].to_degrees(),
        }
    }

    /// The paper's parameter names, in [`AnalyticAirfoil::to_vector`] order.
    pub const NAMES: [&'static str; N_PARAMS] = [
        "Cn1",
        "Cn2",
        "Cn3",
        "Cn4",
        "RelativeThickness",
        "DragAt90",
        "FrictionDrag",
        "AngleOfAttackNoLift",
        "LiftSlope",
        "LinearLiftRange",
        "DragBucketDrop",
        "LinearRangeFlatness",
        "LinearRangeCenter",
    ];

    /// Physical bounds of each parameter (SI, vector order) used by fits and validation.
    pub fn bounds() -> ([f64; N_PARAMS], [f64; N_PARAMS]) {
        let d = f64::to_radians;
        (
            [-1.0, -1.0, -10.0, 0.02, 0.0, 0.5, 0.0, d(-15.0), 1.0, d(2.0), 0.0, 1.0, d(-15.0)],
            [1.0, 1.0, 30.0, 1.0, 0.5, 3.0, 0.1, d(15.0), 8.0, d(40.0), 0.5, 30.0, d(15.0)],
        )
    }

    /// Records the out-of-range parameters under `key` in `p`.
    pub fn validate(&self, key: &str, p: &mut Problems) {
        let v = self.to_vector();
        let (lo, hi) = Self::bounds();
        let fields = [
            "cn1",
            "cn2",
            "cn3",
            "cn4",
            "relative_thickness",
            "drag_at_90",
            "friction_drag",
            "angle_of_attack_no_lift_deg",
            "lift_slope_per_rad",
            "linear_lift_range_deg",
            "drag_bucket_drop",
            "linear_range_flatness",
            "linear_range_center_deg",
        ];
        for i in 0..N_PARAMS {
            let k = format!("{key}.{}", fields[i]);
            if p.finite(&k, v[i]) && !(v[i] >= lo[i] && v[i] <= hi[i]) {
                let (a, b) = if fields[i].ends_with("_deg") { (lo[i].to_degrees(), hi[i].to_degrees()) } else { (lo[i], hi[i]) };
                p.push(k, format!("must be within [{a}, {b}] ({}), got {}", Self::NAMES[i], self.value_for_message(i)));
            }
        }
    }

    fn value_for_message(&self, i: usize) -> f64 {
        let v = self.to_vector()[i];
        if matches!(i, 7 | 9 | 12) {
            v.to_degrees()
        } else {
            v
        }
    }

    /// Folds the constants of the formulas.
    pub fn prepare(&self) -> PreparedAirfoil {
        let a0 = self.angle_of_attack_no_lift_deg.to_radians();
        let ac = self.linear_range_center_deg.to_radians();
        let dl = self.linear_lift_range_deg.to_radians();
        let r_n = NOSE_RADIUS_PER_THICKNESS2 * self.relative_thickness * self.relative_thickness;
        PreparedAirfoil {
            lift_slope: self.lift_slope_per_rad,
            cos_a0: a0.cos(),
            sin_a0: a0.sin(),
            cos_ac: ac.cos(),
            sin_ac: ac.sin(),
            inv_range2x2: 2.0 / (dl * dl),
            flatness: self.linear_range_flatness,
            friction: self.friction_drag,
            bucket: self.drag_bucket_drop,
            cd90: self.drag_at_90,
            cn1: self.cn1,
            cn2: self.cn2,
            cn3: self.cn3,
            inv_rev4x4: 4.0 / self.cn4.powi(4),
            suction: 4.0 * r_n,
        }
    }
}

/// [`AnalyticAirfoil`] with its constants folded; evaluation needs only sin α and cos α.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PreparedAirfoil {
    lift_slope: f64,
    cos_a0: f64,
    sin_a0: f64,
    cos_ac: f64,
    sin_ac: f64,
    /// 2/Δα²
    inv_range2x2: f64,
    flatness: f64,
    friction: f64,
    bucket: f64,
    cd90: f64,
    cn1: f64,
    cn2: f64,
    cn3: f64,
    /// 4/Cn4⁴
    inv_rev4x4: f64,
    /// 4 r_n
    suction: f64,
}

impl PreparedAirfoil {
    /// CL and CD at angle of attack `alpha_rad` (any real angle).
    #[inline]
    pub fn coefficients(&self, alpha_rad: f64) -> LiftDrag {
        let (s, c) = alpha_rad.sin_cos();
        let (cl, cd) = self.lift_drag(s, c);
        LiftDrag { cl, cd }
    }

    /// (CL, CD) from s = sin α, c = cos α (s² + c² = 1), for any lane type:
    /// [`Self::lift_drag_slopes`] without the slopes (inlined, their arithmetic is dead code).
    #[inline(always)]
    pub fn lift_drag<T: Lanes>(&self, s: T, c: T) -> (T, T) {
        let (cl, cd, _, _) = self.lift_drag_slopes(s, c);
        (cl, cd)
    }

    /// (CL, CD, dCL/dα, dCD/dα) from s = sin α, c = cos α: the blend of attached flow
    /// (lift slope, drag bucket) and separated flow (Lindenburg's normal and tangential
    /// forces) by f = 1/(1 + q^k), and its analytic derivative.
    #[inline(always)]
    pub fn lift_drag_slopes<T: Lanes>(&self, s: T, c: T) -> (T, T, T, T) {
        let one = T::splat(1.0);
        // Attached flow.
        let cl_att = T::splat(self.lift_slope) * (s * T::splat(self.cos_a0) - c * T::splat(self.sin_a0));
        let dcl_att = T::splat(self.lift_slope) * (c * T::splat(self.cos_a0) + s * T::splat(self.sin_a0));
        let cos_dc = c * T::splat(self.cos_ac) + s * T::splat(self.sin_ac);
        let dcos_dc = c * T::splat(self.sin_ac) - s * T::splat(self.cos_ac);
        let q = ((one - cos_dc) * T::splat(self.inv_range2x2)).max(T::splat(1e-300));
        let dq = -(dcos_dc * T::splat(self.inv_range2x2));
        let qk = (q.ln() * T::splat(self.flatness)).exp();
        let f = one / (one + qk);
        let df = -(f * f * T::splat(self.flatness) * qk * dq / q);
        let cd_att = T::splat(self.friction) + T::splat(self.bucket) * q;
        let dcd_att = T::splat(self.bucket) * dq;
        // Separated flow (Lindenburg normal/tangential force).
        let den = T::splat(0.56) + T::splat(0.44) * s.abs();
        let flat = s / den;
        let dflat = T::splat(0.56) * c / (den * den);
        let shape = one + c * (T::splat(self.cn1) + T::splat(self.cn2) * c);
        let dshape = -(s * (T::splat(self.cn1) + T::splat(2.0 * self.cn2) * c));
        let e = one + c;
        let w_rev = one / (one + T::splat(self.inv_rev4x4) * e * e);
        let dw_rev = T::splat(2.0 * self.inv_rev4x4) * e * s * w_rev * w_rev;
        let cn = T::splat(self.cd90) * flat * shape + T::splat(self.cn3) * s * w_rev;
        let dcn = T::splat(self.cd90) * (dflat * shape + flat * dshape) + T::splat(self.cn3) * (c * w_rev + s * dw_rev);
        let ct = T::splat(self.friction) * c - T::splat(self.suction) * s * s;
        let dct = -(T::splat(self.friction) * s) - T::splat(2.0 * self.suction) * s * c;
        let cl_sep = cn * c - ct * s;
        let dcl_sep = dcn * c - cn * s - dct * s - ct * c;
        let cd_sep = cn * s + ct * c;
        let dcd_sep = dcn * s + cn * c + dct * c - ct * s;
        let g = one - f;
        (
            f * cl_att + g * cl_sep,
            f * cd_att + g * cd_sep,
            df * (cl_att - cl_sep) + f * dcl_att + g * dcl_sep,
            df * (cd_att - cd_sep) + f * dcd_att + g * dcd_sep,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn naca0012() -> PreparedAirfoil {
        AnalyticAirfoil::symmetric(0.12).prepare()
    }

    #[test]
    fn symmetric_section_is_odd_in_lift_and_even_in_drag() {
        let a = naca0012();
        for k in 0..=360 {
            let x = (k as f64 - 180.0).to_radians();
            let p = a.coefficients(x);
            let m = a.coefficients(-x);
            assert!((p.cl + m.cl).abs() < 1e-12 && (p.cd - m.cd).abs() < 1e-12, "{k}");
        }
    }

    #[test]
    fn parameters_keep_their_meanings() {
        let def = AnalyticAirfoil::symmetric(0.12);
        let a = def.prepare();
        // Zero lift at zero angle, friction drag at the bucket bottom.
        let z = a.coefficients(0.0);
        assert!(z.cl.abs() < 1e-15);
        assert!((z.cd - def.friction_drag).abs() < 1e-12);
        // Small-angle slope = LiftSlope (the blend is 1 − O(q^k), q ~ 1e-4 at 0.1°).
        let h = 1e-3_f64.to_radians();
        let slope = (a.coefficients(h).cl - a.coefficients(-h).cl) / (2.0 * h);
        assert!((slope - def.lift_slope_per_rad).abs() < 1e-6 * def.lift_slope_per_rad, "{slope}");
        // At 90° the attached part is gone (q^k ~ 1e4): CD = DragAt90 within 1e-3.
        let n = a.coefficients(std::f64::consts::FRAC_PI_2);
        assert!((n.cd - def.drag_at_90).abs() < 1e-3, "{}", n.cd);
        // Zero lift moves with AngleOfAttackNoLift.
        let cambered = AnalyticAirfoil { angle_of_attack_no_lift_deg: -4.0, linear_range_center_deg: -1.0, ..def };
        let c = cambered.prepare().coefficients((-4.0_f64).to_radians());
        assert!(c.cl.abs() < 2e-3, "{}", c.cl);
    }

    #[test]
    fn continuous_with_continuous_slope_over_the_circle() {
        // Step 0.001° over the circle and across the ±180° wrap: neighbours differ by at most
        // |slope|·h (slopes ≤ ~30 per rad → 5e-4) and the difference slope changes by at most
        // |curvature|·h (≤ ~1e4 near a sharp stall → 0.2 per rad per step); a jump in value
        // or slope would show as O(0.01) or O(1) respectively.
        for def in [AnalyticAirfoil::symmetric(0.12), AnalyticAirfoil { linear_range_flatness: 1.0, ..AnalyticAirfoil::symmetric(0.2) }] {
            let a = def.prepare();
            let h = 1e-3_f64.to_radians();
            let n = 360_000 + 2000;
            let start = -std::f64::consts::PI - 1000.0 * h;
            let mut prev: Option<(LiftDrag, f64, f64)> = None;
            let mut last = a.coefficients(start);
            for i in 1..n {
                let cur = a.coefficients(start + h * i as f64);
                let (sl, sd) = ((cur.cl - last.cl) / h, (cur.cd - last.cd) / h);
                assert!((cur.cl - last.cl).abs() < 1e-3 && (cur.cd - last.cd).abs() < 1e-3, "jump at {i}");
                if let Some((_, psl, psd)) = prev {
                    assert!((sl - psl).abs() < 0.5 && (sd - psd).abs() < 0.5, "slope jump at {i}: {sl} {psl}");
                }
                prev = Some((cur, sl, sd));
                last = cur;
            }
        }
    }

    #[test]
    fn slopes_are_the_derivatives_of_the_coefficients() {
        // Central differences with h = 1e−5 rad are accurate to ~h²·|f'''| ≲ 1e−6 where the
        // curvature is largest (the stall knee), and rounding adds ~1e−16/h = 1e−11: 1e−5
        // absolute (slopes are O(1…10) per rad) separates a wrong term (O(0.1) or more) from
        // truncation. Cambered and symmetric sections, over the circle.
        let cambered = AnalyticAirfoil {
            angle_of_attack_no_lift_deg: -4.0,
            linear_range_center_deg: -1.0,
            drag_bucket_drop: 0.01,
            ..AnalyticAirfoil::symmetric(0.12)
        };
        for def in [AnalyticAirfoil::symmetric(0.12), cambered] {
            let a = def.prepare();
            let h = 1e-5;
            for k in 0..3600 {
                let x = (k as f64 * 0.1 - 180.0 + 0.037).to_radians();
                let (s, c) = x.sin_cos();
                let (cl, cd, dcl, dcd) = a.lift_drag_slopes(s, c);
                let (cl0, cd0) = a.lift_drag(s, c);
                assert!(cl == cl0 && cd == cd0, "values differ at {k}");
                let (p, m) = (a.coefficients(x + h), a.coefficients(x - h));
                let (fl, fd) = ((p.cl - m.cl) / (2.0 * h), (p.cd - m.cd) / (2.0 * h));
                assert!(
                    (dcl - fl).abs() < 1e-5 && (dcd - fd).abs() < 1e-5,
                    "at {:.2}°: dCL {dcl} vs {fl}, dCD {dcd} vs {fd}",
                    x.to_degrees()
                );
            }
        }
    }

    #[test]
    fn scalar_and_simd_lanes_agree() {
        let a = naca0012();
        for k in 0..90 {
            let x = [k as f64 * 4.0 - 180.0, k as f64 * 0.3, -(k as f64) * 1.7, 179.9 - k as f64].map(f64::to_radians);
            let s = wide::f64x4::from(x.map(f64::sin));
            let c = wide::f64x4::from(x.map(f64::cos));
            let (cl, cd) = a.lift_drag(s, c);
            let (cl, cd) = (cl.to_array(), cd.to_array());
            for j in 0..4 {
                let r = a.coefficients(x[j]);
                assert!((cl[j] - r.cl).abs() < 1e-12 && (cd[j] - r.cd).abs() < 1e-12, "{k} {j}");
            }
        }
    }

    #[test]
    fn out_of_bounds_parameters_are_reported_by_name() {
        let mut p = Problems::default();
        let bad = AnalyticAirfoil { linear_range_flatness: 0.5, drag_at_90: f64::NAN, ..AnalyticAirfoil::symmetric(0.12) };
        bad.validate("airfoil", &mut p);
        let keys: Vec<_> = p.list.iter().map(|x| x.key.as_str()).collect();
        assert_eq!(keys, ["airfoil.drag_at_90", "airfoil.linear_range_flatness"]);
        assert!(p.list[1].message.contains("LinearRangeFlatness"));
    }
}

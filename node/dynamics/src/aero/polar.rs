//! Section polars extended to the full circle, with the finite-span correction (paper 5.2).
//!
//! A wing is given a 2-D section polar over its attached-flow range (a linear model or a
//! table, typically −20°…20°). [`AirfoilPolar::prepare`] turns it once into a
//! [`PreparedPolar`] of the finite wing over −180°…180°:
//!
//! 1. **Finite span** (attached range only): the lifting-line induced angle
//!    α_i = τ·CL is added to each section angle, α_3D = α_2D + τ·CL, with
//!    τ = 1/a − 1/a0 so that the linear slope becomes the 3-D slope `a` of
//!    [`lift_slope_3d`] (Prandtl, or Helmbold at low aspect ratio), and the induced drag
//!    CL²/(π e AR) is added (Anderson, *Fundamentals of Aerodynamics*, §5.3).
//!    For Prandtl's slope τ = 1/(π e AR), the classic elliptic induced angle.
//! 2. **Post-stall** beyond the given data: Viterna & Corrigan (1982, NASA CP-2230):
//!    CL = CDmax/2·sin 2α + A2·cos²α / sin α, CD = CDmax·sin²α + B2·cos α, matched to
//!    the data's end point, CDmax = 1.11 + 0.018·AR (AR capped at 50, as in NREL's
//!    AirfoilPrep). From 90° to 180° − α_s the flow is reversed: CL = −0.7·CL_V(180° − α),
//!    CD = CD_V(180° − α); from 180° − α_s to 180° the section works backwards as an
//!    attached airfoil: CL linear to its value at 180°, CD mirrored from the attached data
//!    (both as in AirfoilPrep, Hansen, NREL; the mirrored CD replaces AirfoilPrep's
//!    Viterna CD there, which can go negative).
//! 3. **Pitching moment** post-stall: the normal force CN = CL cos α + CD sin α acts at a
//!    centre of pressure moving from c/4 (0°) through c/2 (90°) to 3c/4 (180°),
//!    x_cp = 0.5 − 0.25 cos α, so CM = −CN·(x_cp − 0.25) (engineering assumption after
//!    flat-plate behaviour), plus the data's offset at the end point fading out linearly
//!    towards 180°.
//!
//! Continuity over the whole circle, including the ±180° wrap, holds by construction: every
//! branch meets the next at its end point and both sides end on the same value at ±180°.
//! The result is sampled on a uniform 0.25° grid and interpolated linearly (no allocation).
//!
//! **Validation level** (test `viterna_extension_matches_sheldahl_klimas_post_stall`):
//! NACA 0012, Re = 2e6 (Sheldahl & Klimas 1981, SAND80-2114), section data −13°…13° (up to
//! CL max), extended as a 2-D section (AR → ∞, default CDmax = 2.01), compared with the
//! measured post-stall data at ±(30°…150°), 50 points: RMS error 0.083 in CL and 0.133
//! in CD (peak measured values 1.09 and 1.80). Setting `cd_max` to the measured 1.80 does not help
//! (0.107 and 0.161): the Viterna CD is too low at 30°–45° and 135°–150° either way, and
//! its reversed-flow lift (0.7 × forward) is 15% low at 120°–135°. That is the accuracy
//! to expect from the extension: engineering estimates of post-stall loads for hover,
//! transition and rearward flight, not a substitute for measured data.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use serde::{Deserialize, Serialize};

use crate::problems::Problems;

/// Grid intervals over −180°…180° of the prepared polar (0.25° steps).
const GRID_INTERVALS: usize = 1440;
/// Lift in reversed flow relative to forward flow (AirfoilPrep's default `cl_adj`).
const REVERSED_LIFT_FACTOR: f64 = 0.7;
/// Largest end angle (after the finite-span shift) the Viterna model is matched at; beyond
/// it, the polar is bridged linearly to its ±180° value.
const VITERNA_MAX_END_DEG: f64 = 85.0;
/// Aspect ratio cap for CDmax = 1.11 + 0.018·AR (AirfoilPrep).
const CD_MAX_AR_CAP: f64 = 50.0;
/// Aspect-ratio band in which the lift slope is blended from Helmbold (below) to Prandtl
/// (above) with a smoothstep.
const HELMBOLD_BLEND_AR: (f64, f64) = (3.0, 5.0);

fn two_pi() -> f64 {
    TAU
}

/// A 2-D section polar, as written in an aircraft description (`model = "linear"` or
/// `model = "table"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum AirfoilPolar {
    /// Linear lift, parabolic profile drag, constant moment up to the stall angles.
    Linear(LinearPolar),
    /// Tabulated section data, limited range or the full circle.
    Table(TablePolar),
}

/// CL = cl0 + a0·α, CD = cd0 + cd_k·CL², CM = cm0 between the stall angles.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LinearPolar {
    /// Section lift coefficient at α = 0 (–).
    #[serde(default)]
    pub cl0: f64,
    /// Section lift-curve slope a0 (1/rad); thin-airfoil theory gives 2π.
    #[serde(default = "two_pi")]
    pub cl_alpha_per_rad: f64,
    /// Profile drag coefficient at zero lift (–).
    pub cd0: f64,
    /// Quadratic profile drag factor k in CD = cd0 + k·CL² (–).
    #[serde(default)]
    pub cd_k: f64,
    /// Pitching moment coefficient about the quarter chord (–), nose-up positive.
    #[serde(default)]
    pub cm0: f64,
    /// Positive stall angle, the end of the linear range (deg), in (0, 60].
    pub alpha_stall_deg: f64,
    /// Negative stall angle (deg), in [−60, 0); default −`alpha_stall_deg`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_stall_negative_deg: Option<f64>,
    /// CD at 90° for the Viterna extension (–); default 1.11 + 0.018·min(AR, 50).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cd_max: Option<f64>,
}

/// Tabulated section coefficients against angle of attack.
///
/// A limited table (first row in (−90°, 0°), last in (0°, 90°)) is extended beyond its
/// first and last rows. A table from −180° to 180° is used over the whole circle. Either
/// way the finite-span correction is applied between the stall angles and faded out
/// linearly over 10° (more at low aspect ratio, so the angle map stays monotonic) beyond.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TablePolar {
    /// Angle of attack (deg), strictly increasing, within [−180, 180].
    pub alpha_deg: Vec<f64>,
    /// Section lift coefficient (–), one per `alpha_deg`.
    pub cl: Vec<f64>,
    /// Section drag coefficient (–), ≥ 0, one per `alpha_deg`.
    pub cd: Vec<f64>,
    /// Section pitching moment coefficient about the quarter chord (–), nose-up positive;
    /// empty means zeros.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cm: Vec<f64>,
    /// End of the attached (linear) range on the positive side (deg); default the row of
    /// maximum CL within (0°, 45°], or the last row.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_stall_deg: Option<f64>,
    /// End of the attached range on the negative side (deg); default the row of minimum CL
    /// within [−45°, 0°), or the first row.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_stall_negative_deg: Option<f64>,
    /// CD at 90° for the Viterna extension (–); default 1.11 + 0.018·min(AR, 50).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cd_max: Option<f64>,
}

/// Lift, drag and pitching moment coefficients (–) at one angle of attack.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Coefficients {
    /// Lift coefficient.
    pub cl: f64,
    /// Drag coefficient.
    pub cd: f64,
    /// Pitching-moment coefficient.
    pub cm: f64,
}

/// Finite-wing lift-curve slope (1/rad) from the section slope `a0` (1/rad).
///
/// Prandtl's lifting line, a = a0 / (1 + a0/(π e AR)) (Anderson, *Fundamentals of
/// Aerodynamics*, eq. 5.69), for AR ≥ 5; Helmbold's low-aspect-ratio form,
/// a = a0 / (√(1 + (a0/(π e AR))²) + a0/(π e AR)) (Helmbold 1942; Anderson eq. 5.81, with
/// e = 1 there), for AR ≤ 3; smoothstep blend in between, so the slope is continuous
/// (and C¹) in AR (the two forms differ by 7% at AR = 4). AR = ∞ gives a0.
pub fn lift_slope_3d(a0: f64, aspect_ratio: f64, span_efficiency: f64) -> f64 {
    if aspect_ratio == f64::INFINITY {
        return a0;
    }
    let k = a0 / (PI * span_efficiency * aspect_ratio);
    let prandtl = a0 / (1.0 + k);
    let helmbold = a0 / ((1.0 + k * k).sqrt() + k);
    let (lo, hi) = HELMBOLD_BLEND_AR;
    let s = ((aspect_ratio - lo) / (hi - lo)).clamp(0.0, 1.0);
    let w_prandtl = s * s * (3.0 - 2.0 * s);
    w_prandtl * prandtl + (1.0 - w_prandtl) * helmbold
}

/// A polar of the finite wing over the full circle, sampled on a uniform grid.
#[derive(Clone, Debug, PartialEq)]
pub struct PreparedPolar {
    /// (cl, cd, cm) at α = −π + i·2π/GRID_INTERVALS, i = 0..=GRID_INTERVALS (a fixed size,
    /// so the look-up needs no length and no bounds checks).
    grid: Box<[[f64; 3]; GRID_INTERVALS + 1]>,
    lift_slope: f64,
    section_lift_slope: f64,
    cd_max: f64,
    stall_rad: (f64, f64),
}

impl PreparedPolar {
    /// Coefficients at angle of attack `alpha_rad` (any value; wrapped to the circle).
    /// NaN or infinite input gives NaN coefficients.
    #[inline]
    pub fn coefficients(&self, alpha_rad: f64) -> Coefficients {
        if !alpha_rad.is_finite() {
            return Coefficients { cl: f64::NAN, cd: f64::NAN, cm: f64::NAN };
        }
        const N: usize = GRID_INTERVALS;
        // Inside (−π, π) (every atan2 result but ±π) the wrap is the identity: skip its
        // `round`, a libm call on baseline x86-64.
        let wrapped = if alpha_rad.abs() < PI { alpha_rad } else { alpha_rad - TAU * (alpha_rad / TAU).round() };
        let u = ((wrapped + PI) * (N as f64 / TAU)).clamp(0.0, N as f64);
        // ⌊u⌋ for 0 ≤ u ≤ N by a 32-bit conversion (one instruction; u64 takes several).
        let i = (u as i32 as usize).min(N - 1);
        let t = u - i as u32 as f64;
        let (a, b) = (self.grid[i], self.grid[i + 1]);
        Coefficients { cl: a[0] + t * (b[0] - a[0]), cd: a[1] + t * (b[1] - a[1]), cm: a[2] + t * (b[2] - a[2]) }
    }

    /// Finite-wing lift-curve slope used in the attached range (1/rad).
    pub fn lift_slope_per_rad(&self) -> f64 {
        self.lift_slope
    }

    /// Section lift-curve slope a0 (given, or fitted to the table near zero) (1/rad).
    pub fn section_lift_slope_per_rad(&self) -> f64 {
        self.section_lift_slope
    }

    /// CDmax of the Viterna extension (–).
    pub fn cd_max(&self) -> f64 {
        self.cd_max
    }

    /// Ends of the attached range after the finite-span shift, (negative, positive) (rad).
    pub fn stall_angles_rad(&self) -> (f64, f64) {
        self.stall_rad
    }
}

/// Sorted (α_3D, cl, cd, cm) points of the corrected data.
struct Points(Vec<[f64; 4]>);

impl Points {
    fn first(&self) -> [f64; 4] {
        self.0.first().copied().unwrap_or([f64::NAN; 4])
    }
    fn last(&self) -> [f64; 4] {
        self.0.last().copied().unwrap_or([f64::NAN; 4])
    }
    /// Linear interpolation, clamped to the end points.
    fn at(&self, alpha: f64) -> [f64; 3] {
        let p = &self.0;
        let (f, l) = (self.first(), self.last());
        if p.len() < 2 || alpha <= f[0] {
            return [f[1], f[2], f[3]];
        }
        if alpha >= l[0] {
            return [l[1], l[2], l[3]];
        }
        let j = p.partition_point(|r| r[0] <= alpha).clamp(1, p.len() - 1);
        let (a, b) = (p[j - 1], p[j]);
        let d = b[0] - a[0];
        let t = if d > 0.0 { (alpha - a[0]) / d } else { 1.0 };
        [a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2]), a[3] + t * (b[3] - a[3])]
    }
}

/// Viterna–Corrigan post-stall model matched at (α_s, CL_s, CD_s).
#[derive(Clone, Copy)]
struct Viterna {
    cd_max: f64,
    a2: f64,
    b2: f64,
}

impl Viterna {
    fn matched(cd_max: f64, alpha_s: f64, cl_s: f64, cd_s: f64) -> Self {
        let (s, c) = alpha_s.sin_cos();
        Self { cd_max, a2: (cl_s - cd_max * s * c) * s / (c * c), b2: (cd_s - cd_max * s * s) / c }
    }
    fn eval(&self, alpha: f64) -> (f64, f64) {
        let (s, c) = alpha.sin_cos();
        (self.cd_max * s * c + self.a2 * c * c / s, self.cd_max * s * s + self.b2 * c)
    }
}

/// Separated-flow moment about c/4: normal force at x_cp = 0.5 − 0.25 cos α.
fn cm_separated(alpha: f64, cl: f64, cd: f64) -> f64 {
    let (s, c) = alpha.sin_cos();
    -(cl * c + cd * s) * 0.25 * (1.0 - c)
}

/// The corrected data and both extensions: the exact full-circle polar before sampling.
struct FullCircle {
    pts: Points,
    positive: Extension,
    negative: Extension,
    cd_att0: f64,
}

impl FullCircle {
    fn eval(&self, alpha: f64) -> [f64; 3] {
        let (first, last) = (self.pts.first()[0], self.pts.last()[0]);
        if alpha >= first && alpha <= last {
            self.pts.at(alpha)
        } else if alpha > last {
            self.positive.eval(alpha, &|x| self.pts.at(x)[1], self.cd_att0)
        } else if alpha < first {
            let [cl, cd, cm] = self.negative.eval(-alpha, &|x| self.pts.at(-x)[1], self.cd_att0);
            [-cl, cd, -cm]
        } else {
            [f64::NAN; 3]
        }
    }
}

/// Extension of one side, written for the positive side; the negative side is evaluated
/// on the mirrored polar (α, CL, CM) → (−α, −CL, −CM).
#[derive(Clone, Copy)]
struct Extension {
    end: [f64; 4],
    target: [f64; 3],
    viterna: Option<Viterna>,
}

impl Extension {
    fn eval(&self, x: f64, cd_att: &dyn Fn(f64) -> f64, cd_att0: f64) -> [f64; 3] {
        let [ae, cle, cde, cme] = self.end;
        let [clt, cdt, cmt] = self.target;
        let Some(v) = self.viterna else {
            let t = ((x - ae) / (PI - ae)).clamp(0.0, 1.0);
            return [cle + t * (clt - cle), cde + t * (cdt - cde), cme + t * (cmt - cme)];
        };
        let (cl, cd) = if x <= FRAC_PI_2 {
            v.eval(x)
        } else if x <= PI - ae {
            let (cl, cd) = v.eval(PI - x);
            (-REVERSED_LIFT_FACTOR * cl, cd)
        } else {
            let s = (PI - x) / ae;
            let cl = clt + (-REVERSED_LIFT_FACTOR * cle - clt) * s;
            (cl, cd_att(PI - x) + (cdt - cd_att0) * (1.0 - s))
        };
        let w = ((PI - x) / (PI - ae)).clamp(0.0, 1.0);
        let cm = cm_separated(x, cl, cd) + (cme - cm_separated(ae, cle, cde)) * w + (cmt - cm_separated(PI, clt, cdt)) * (1.0 - w);
        [cl, cd.max(0.0), cm]
    }
}

/// The 2-D section data in radians, before correction.
struct Section {
    alpha: Vec<f64>,
    cl: Vec<f64>,
    cd: Vec<f64>,
    cm: Vec<f64>,
    stall: (f64, f64),
    a0: f64,
    cd_max: Option<f64>,
}

impl LinearPolar {
    fn section(&self) -> Section {
        let hi = self.alpha_stall_deg.to_radians();
        let lo = self.alpha_stall_negative_deg.map_or(-hi, f64::to_radians);
        let n = if lo.is_finite() && hi.is_finite() && hi > lo {
            (((hi - lo) / 0.25_f64.to_radians()).ceil() as usize).clamp(1, 10_000)
        } else {
            1
        };
        let alpha: Vec<f64> = (0..=n).map(|i| lo + (hi - lo) * i as f64 / n as f64).collect();
        let cl: Vec<f64> = alpha.iter().map(|a| self.cl0 + self.cl_alpha_per_rad * a).collect();
        let cd = cl.iter().map(|c| self.cd0 + self.cd_k * c * c).collect();
        Section { cm: vec![self.cm0; alpha.len()], alpha, cl, cd, stall: (lo, hi), a0: self.cl_alpha_per_rad, cd_max: self.cd_max }
    }
}

impl TablePolar {
    fn section(&self) -> Section {
        let n = self.alpha_deg.len().min(self.cl.len()).min(self.cd.len());
        let mut s = Section {
            alpha: Vec::with_capacity(n),
            cl: Vec::with_capacity(n),
            cd: Vec::with_capacity(n),
            cm: Vec::with_capacity(n),
            stall: (0.0, 0.0),
            a0: TAU,
            cd_max: self.cd_max,
        };
        for i in 0..n {
            let row = [self.alpha_deg[i], self.cl[i], self.cd[i], self.cm.get(i).copied().unwrap_or(0.0)];
            let increasing = s.alpha.last().is_none_or(|&a| row[0].to_radians() > a);
            if row.iter().all(|v| v.is_finite()) && increasing {
                s.alpha.push(row[0].to_radians().clamp(-PI, PI));
                s.cl.push(row[1]);
                s.cd.push(row[2]);
                s.cm.push(row[3]);
            }
        }
        let (first, last) = match (s.alpha.first(), s.alpha.last()) {
            (Some(&f), Some(&l)) => (f, l),
            _ => return s,
        };
        let extreme = |range: (f64, f64), better: &dyn Fn(f64, f64) -> bool| {
            let mut best: Option<(f64, f64)> = None;
            for (&a, &c) in s.alpha.iter().zip(&s.cl) {
                if a > range.0 && a <= range.1 && best.is_none_or(|(_, bc)| better(c, bc)) {
                    best = Some((a, c));
                }
            }
            best.map(|(a, _)| a)
        };
        let deg45 = 45_f64.to_radians();
        let hi = match self.alpha_stall_deg {
            Some(d) => d.to_radians().clamp(first, last),
            None => extreme((0.0, deg45), &|c, b| c > b).unwrap_or(last),
        };
        let lo = match self.alpha_stall_negative_deg {
            Some(d) => d.to_radians().clamp(first, last),
            None => extreme((-deg45 - 1e-12, -1e-12), &|c, b| c < b).unwrap_or(first),
        };
        s.stall = (lo, hi);
        // Section slope: least squares over the rows within ±6° inside the attached range.
        let window = (lo.max(-6_f64.to_radians()), hi.min(6_f64.to_radians()));
        let (mut n, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for (&a, &c) in s.alpha.iter().zip(&s.cl) {
            if a >= window.0 && a <= window.1 {
                n += 1.0;
                sx += a;
                sy += c;
                sxx += a * a;
                sxy += a * c;
            }
        }
        let fit = (n * sxy - sx * sy) / (n * sxx - sx * sx);
        let ends = (s.interp_cl(hi) - s.interp_cl(lo)) / (hi - lo);
        s.a0 = [fit, ends, TAU].into_iter().find(|v| v.is_finite() && *v > 0.0).unwrap_or(TAU);
        s
    }
}

impl Section {
    fn interp_cl(&self, a: f64) -> f64 {
        let n = self.alpha.len().min(self.cl.len());
        match n {
            0 => return f64::NAN,
            1 => return self.cl[0],
            _ => {}
        }
        let j = self.alpha[..n].partition_point(|&x| x <= a).clamp(1, n - 1);
        let (a0, a1) = (self.alpha[j - 1], self.alpha[j]);
        let t = ((a - a0) / (a1 - a0)).clamp(0.0, 1.0);
        self.cl[j - 1] + t * (self.cl[j] - self.cl[j - 1])
    }
}

impl AirfoilPolar {
    /// The exact (not yet sampled) full-circle polar, with (a, a0, CDmax, stall angles).
    fn full_circle(&self, aspect_ratio: f64, span_efficiency: f64) -> (FullCircle, (f64, f64, f64, (f64, f64))) {
        let ar = if aspect_ratio > 0.0 { aspect_ratio } else { f64::INFINITY };
        let e = if span_efficiency > 0.0 && span_efficiency.is_finite() { span_efficiency } else { 1.0 };
        let sec = match self {
            AirfoilPolar::Linear(l) => l.section(),
            AirfoilPolar::Table(t) => t.section(),
        };
        if sec.alpha.len() < 2 {
            let nan = [f64::NAN; 4];
            let ext = Extension { end: nan, target: [f64::NAN; 3], viterna: None };
            let circle = FullCircle { pts: Points(vec![nan]), positive: ext, negative: ext, cd_att0: f64::NAN };
            return (circle, (f64::NAN, sec.a0, f64::NAN, (f64::NAN, f64::NAN)));
        }
        let a = lift_slope_3d(sec.a0, ar, e);
        let tau = (1.0 / a - 1.0 / sec.a0).max(0.0);
        let k_induced = if ar.is_finite() { 1.0 / (PI * e * ar) } else { 0.0 };
        let max_cl = sec.cl.iter().fold(0.0_f64, |m, c| m.max(c.abs()));
        let fade = (2.0 * tau * max_cl).clamp(10_f64.to_radians(), 60_f64.to_radians());
        let (lo, hi) = sec.stall;
        let mut pts: Vec<[f64; 4]> = Vec::with_capacity(sec.alpha.len());
        for i in 0..sec.alpha.len() {
            let al = sec.alpha[i];
            let beyond = (lo - al).max(al - hi).max(0.0);
            let g = (1.0 - beyond / fade).max(0.0);
            let c = sec.cl[i];
            let prev = pts.last().map_or(-PI, |p| p[0]);
            let a3 = (al + g * tau * c).clamp(-PI, PI).max(prev);
            pts.push([a3, c, sec.cd[i] + g * k_induced * c * c, sec.cm[i]]);
        }
        let pts = Points(pts);
        let stall_rad = {
            let map = |s: f64| s + tau * sec.interp_cl(s);
            (map(lo), map(hi))
        };
        let data_cd_max = sec.cd.iter().fold(0.0_f64, |m, &c| m.max(c));
        let cd_max = sec.cd_max.unwrap_or(1.11 + 0.018 * ar.min(CD_MAX_AR_CAP)).max(data_cd_max);
        let (first, last) = (pts.first(), pts.last());
        let covered_pos = last[0] >= PI - 1e-9;
        let covered_neg = first[0] <= -PI + 1e-9;
        let cd_att0 = pts.at(0.0)[1];
        let target = if covered_pos {
            [last[1], last[2], last[3]]
        } else if covered_neg {
            [first[1], first[2], first[3]]
        } else {
            [0.0, cd_att0, 0.0]
        };
        let viterna_for = |end: [f64; 4]| {
            (end[0] > 0.0 && end[0] <= VITERNA_MAX_END_DEG.to_radians()).then(|| Viterna::matched(cd_max, end[0], end[1], end[2]))
        };
        let mirrored_end = [-first[0], -first[1], first[2], -first[3]];
        let circle = FullCircle {
            positive: Extension { end: last, target, viterna: viterna_for(last) },
            negative: Extension { end: mirrored_end, target: [-target[0], target[1], -target[2]], viterna: viterna_for(mirrored_end) },
            pts,
            cd_att0,
        };
        let meta = (a, sec.a0, cd_max, stall_rad);
        (circle, meta)
    }

    /// Builds the full-circle polar of a finite wing of `aspect_ratio` (f64::INFINITY: the
    /// 2-D section itself) and Oswald span efficiency `span_efficiency`. Non-positive or
    /// NaN values are replaced by AR = ∞ and e = 1 (validate the description first).
    pub fn prepare(&self, aspect_ratio: f64, span_efficiency: f64) -> PreparedPolar {
        let (circle, (lift_slope, section_lift_slope, cd_max, stall_rad)) = self.full_circle(aspect_ratio, span_efficiency);
        let mut grid = Box::new([[0.0; 3]; GRID_INTERVALS + 1]);
        for (i, point) in grid.iter_mut().enumerate() {
            let alpha = if i == GRID_INTERVALS { PI } else { -PI + TAU * i as f64 / GRID_INTERVALS as f64 };
            *point = circle.eval(alpha);
        }
        PreparedPolar { grid, lift_slope, section_lift_slope, cd_max, stall_rad }
    }

    /// Table polar from parsed rows `[alpha_deg, cl, cd, cm]` (see [`parse_polar_columns`]).
    pub fn from_rows(rows: &[[f64; 4]]) -> AirfoilPolar {
        AirfoilPolar::Table(TablePolar {
            alpha_deg: rows.iter().map(|r| r[0]).collect(),
            cl: rows.iter().map(|r| r[1]).collect(),
            cd: rows.iter().map(|r| r[2]).collect(),
            cm: rows.iter().map(|r| r[3]).collect(),
            alpha_stall_deg: None,
            alpha_stall_negative_deg: None,
            cd_max: None,
        })
    }

    /// Checks the polar, naming each bad field under `key` (e.g. `elements.wing.airfoil`).
    pub fn validate(&self, key: &str, p: &mut Problems) {
        match self {
            AirfoilPolar::Linear(l) => l.validate(key, p),
            AirfoilPolar::Table(t) => t.validate(key, p),
        }
    }
}

fn validate_cd_max(key: &str, cd_max: Option<f64>, p: &mut Problems) {
    if let Some(c) = cd_max {
        p.within(&format!("{key}.cd_max"), c, 0.1, 3.0);
    }
}

impl LinearPolar {
    fn validate(&self, key: &str, p: &mut Problems) {
        p.finite(&format!("{key}.cl0"), self.cl0);
        p.positive(&format!("{key}.cl_alpha_per_rad"), self.cl_alpha_per_rad);
        p.non_negative(&format!("{key}.cd0"), self.cd0);
        p.non_negative(&format!("{key}.cd_k"), self.cd_k);
        p.finite(&format!("{key}.cm0"), self.cm0);
        let k = format!("{key}.alpha_stall_deg");
        if p.finite(&k, self.alpha_stall_deg) && !(self.alpha_stall_deg > 0.0 && self.alpha_stall_deg <= 60.0) {
            p.push(k, format!("must be within (0, 60], got {}", self.alpha_stall_deg));
        }
        if let Some(n) = self.alpha_stall_negative_deg {
            let k = format!("{key}.alpha_stall_negative_deg");
            if p.finite(&k, n) && !(-60.0..0.0).contains(&n) {
                p.push(k, format!("must be within [-60, 0), got {n}"));
            }
        }
        validate_cd_max(key, self.cd_max, p);
    }
}

impl TablePolar {
    fn validate(&self, key: &str, p: &mut Problems) {
        let ka = format!("{key}.alpha_deg");
        let n = self.alpha_deg.len();
        p.increasing(&ka, &self.alpha_deg, 2);
        p.same_length(&format!("{key}.cl"), "cl", self.cl.len(), n);
        p.same_length(&format!("{key}.cd"), "cd", self.cd.len(), n);
        if !self.cm.is_empty() {
            p.same_length(&format!("{key}.cm"), "cm", self.cm.len(), n);
        }
        p.all_finite(&format!("{key}.cl"), &self.cl);
        p.all_finite(&format!("{key}.cm"), &self.cm);
        for (i, &c) in self.cd.iter().enumerate() {
            p.non_negative(&format!("{key}.cd[{i}]"), c);
        }
        validate_cd_max(key, self.cd_max, p);
        let (Some(&first), Some(&last)) = (self.alpha_deg.first(), self.alpha_deg.last()) else {
            return;
        };
        if !(first == -180.0 || (first > -90.0 && first < 0.0)) {
            p.push(format!("{ka}[0]"), format!("must be -180 or within (-90, 0), got {first}"));
        }
        if !(last == 180.0 || (last > 0.0 && last < 90.0)) {
            p.push(format!("{ka}[{}]", n - 1), format!("must be 180 or within (0, 90), got {last}"));
        }
        if first == -180.0 && last == 180.0 {
            let same = |v: &[f64]| match (v.first(), v.last()) {
                (Some(a), Some(b)) if v.len() == n => (a - b).abs() <= 1e-6,
                _ => true,
            };
            for (name, v) in [("cl", &self.cl), ("cd", &self.cd), ("cm", &self.cm)] {
                if !same(v) {
                    p.push(format!("{key}.{name}[{}]", n - 1), "must equal the value at -180 deg so the polar is continuous at ±180 deg");
                }
            }
        }
        if let Some(s) = self.alpha_stall_deg {
            let k = format!("{key}.alpha_stall_deg");
            if p.finite(&k, s) && !(s > 0.0 && s <= last) {
                p.push(k, format!("must be within (0, {last}] (the table's last row), got {s}"));
            }
        }
        if let Some(s) = self.alpha_stall_negative_deg {
            let k = format!("{key}.alpha_stall_negative_deg");
            if p.finite(&k, s) && !(s < 0.0 && s >= first) {
                p.push(k, format!("must be within [{first}, 0) (the table's first row), got {s}"));
            }
        }
    }
}

/// Why a polar text could not be read. Lines are numbered from 1.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PolarParseError {
    /// A line has fewer columns than the asked one.
    #[error("line {line}: needs column {column} (0-based) but has only {found} columns")]
    MissingColumn {
        /// Line number (1-based).
        line: usize,
        /// Asked column (0-based).
        column: usize,
        /// Columns on the line.
        found: usize,
    },
    /// A column is not a finite number.
    #[error("line {line}: column {column} (0-based) is not a finite number: {value}")]
    NotFinite {
        /// Line number (1-based).
        line: usize,
        /// Column (0-based).
        column: usize,
        /// The value read.
        value: f64,
    },
    /// Every line was skipped as a header or comment.
    #[error("no data rows: every line was skipped as a header or comment")]
    NoData,
}

/// Reads `[alpha_deg, cl, cd, cm]` rows from whitespace-separated columns (0-based
/// indices; `cm_col = None` gives cm = 0), e.g. XFOIL polars with
/// `(text, 0, 1, 2, Some(4))`. A line is data when every token parses as a number;
/// other lines (headers, separators) are skipped; `#` starts a comment.
pub fn parse_polar_columns(
    text: &str,
    alpha_col: usize,
    cl_col: usize,
    cd_col: usize,
    cm_col: Option<usize>,
) -> Result<Vec<[f64; 4]>, PolarParseError> {
    let mut rows = Vec::new();
    let mut values = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = raw.split('#').next().unwrap_or("");
        values.clear();
        if line.split_whitespace().any(|t| t.parse::<f64>().map(|v| values.push(v)).is_err()) || values.is_empty() {
            continue;
        }
        let mut row = [0.0; 4];
        for (slot, col) in [Some(alpha_col), Some(cl_col), Some(cd_col), cm_col].into_iter().enumerate() {
            let Some(col) = col else { continue };
            let value = *values.get(col).ok_or(PolarParseError::MissingColumn { line: i + 1, column: col, found: values.len() })?;
            if !value.is_finite() {
                return Err(PolarParseError::NotFinite { line: i + 1, column: col, value });
            }
            row[slot] = value;
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(PolarParseError::NoData);
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data/airfoils/");

    fn read(name: &str) -> String {
        std::fs::read_to_string(format!("{DATA}{name}")).unwrap_or_else(|e| panic!("{name}: {e}"))
    }

    /// Sheldahl & Klimas rows `(alpha_deg cl cd)` in OpenFOAM list syntax.
    fn sheldahl(name: &str) -> Vec<[f64; 4]> {
        read(name)
            .lines()
            .filter_map(|l| l.trim().strip_prefix('(')?.strip_suffix(')').map(str::to_owned))
            .map(|l| {
                let v: Vec<f64> = l.split_whitespace().map(|t| t.parse().unwrap()).collect();
                [v[0], v[1], v[2], 0.0]
            })
            .collect()
    }

    fn linear(cl0: f64, stall_deg: f64) -> AirfoilPolar {
        AirfoilPolar::Linear(LinearPolar {
            cl0,
            cl_alpha_per_rad: TAU,
            cd0: 0.01,
            cd_k: 0.005,
            cm0: -0.05,
            alpha_stall_deg: stall_deg,
            alpha_stall_negative_deg: None,
            cd_max: None,
        })
    }

    fn xfoil_4412() -> AirfoilPolar {
        let rows = parse_polar_columns(&read("NACA_4412_polar_Re_200000.txt"), 0, 1, 2, Some(4)).unwrap();
        AirfoilPolar::from_rows(&rows)
    }

    /// Largest change of each coefficient between samples `h_deg` apart over the whole
    /// circle, including the step across ±180°.
    fn max_jump(f: impl Fn(f64) -> [f64; 3], h_deg: f64) -> [f64; 3] {
        let n = (360.0 / h_deg).round() as usize;
        let mut worst = [0.0_f64; 3];
        let mut prev = f(-PI);
        for i in 1..=n + 1 {
            let alpha = (-180.0 + h_deg * i as f64).to_radians();
            let alpha = if alpha > PI { alpha - TAU } else { alpha };
            let cur = f(alpha);
            for k in 0..3 {
                worst[k] = worst[k].max((cur[k] - prev[k]).abs());
            }
            prev = cur;
        }
        worst
    }

    #[test]
    fn parses_xfoil_polar_with_header() {
        let rows = parse_polar_columns(&read("NACA_4412_polar_Re_200000.txt"), 0, 1, 2, Some(4)).unwrap();
        assert_eq!(rows.len(), 103, "12 header lines skipped, 103 data rows");
        assert_eq!(rows[0], [-8.5, -0.4088, 0.08983, -0.0344]);
        assert_eq!(rows[102], [17.25, 1.4151, 0.09369, -0.0318]);
        assert_eq!(
            parse_polar_columns("alpha cl\n1.0 0.1\n", 0, 1, 2, None),
            Err(PolarParseError::MissingColumn { line: 2, column: 2, found: 2 })
        );
        assert!(matches!(
            parse_polar_columns("# c\n1 0.1 nan\n", 0, 1, 2, None),
            Err(PolarParseError::NotFinite { line: 2, column: 2, .. })
        ));
        assert_eq!(parse_polar_columns("alpha cl cd\n---\n", 0, 1, 2, None), Err(PolarParseError::NoData));
        // Comments and CRLF line ends.
        let rows = parse_polar_columns("1 0.1 0.01 # x\r\n2 0.2 0.02\r\n", 0, 1, 2, None).unwrap();
        assert_eq!(rows, vec![[1.0, 0.1, 0.01, 0.0], [2.0, 0.2, 0.02, 0.0]]);
    }

    #[test]
    fn lifting_line_slope_for_aspect_ratio_8_is_prandtl() {
        let a0 = TAU;
        let expected = a0 / (1.0 + a0 / (PI * 8.0));
        // Closed form: equal to round-off.
        assert!((lift_slope_3d(a0, 8.0, 1.0) - expected).abs() < 1e-12);
        // The prepared polar has that slope in its linear range: CL is linear there and
        // the grid interpolation of a linear function is exact to round-off (1e-9).
        let p = linear(0.0, 12.0).prepare(8.0, 1.0);
        let d = 4_f64.to_radians();
        let slope = (p.coefficients(d).cl - p.coefficients(-d).cl) / (2.0 * d);
        assert!((slope - expected).abs() < 1e-9, "{slope} vs {expected}");
        assert!((p.lift_slope_per_rad() - expected).abs() < 1e-12);
        // Induced drag CL²/(π e AR) on top of the profile drag cd0 + cd_k·CL², to the
        // error of the two linear interpolations of the quadratic (section points and grid,
        // both 0.25°: 2·h²/8·CD'' = 1.1e-5 with CD'' = 2(cd_k + 1/(π AR))·a² = 2.2/rad²).
        let c = p.coefficients(d);
        let cd = 0.01 + 0.005 * c.cl * c.cl + c.cl * c.cl / (PI * 8.0);
        assert!((c.cd - cd).abs() < 1.2e-5, "{} vs {cd}", c.cd);
    }

    #[test]
    fn helmbold_at_low_aspect_ratio_and_continuous_across_the_switch() {
        let a0 = TAU;
        let helmbold = |ar: f64| {
            let k = a0 / (PI * ar);
            a0 / ((1.0 + k * k).sqrt() + k)
        };
        assert!((lift_slope_3d(a0, 2.0, 1.0) - helmbold(2.0)).abs() < 1e-12);
        assert!((lift_slope_3d(a0, 3.0, 1.0) - helmbold(3.0)).abs() < 1e-12);
        assert!((lift_slope_3d(a0, 5.0, 1.0) - a0 / (1.0 + a0 / (PI * 5.0))).abs() < 1e-12);
        assert_eq!(lift_slope_3d(a0, f64::INFINITY, 1.0), a0);
        // The pure forms differ by 7% at AR = 4: a hard switch there would jump by ~0.3/rad.
        // The blend is C¹: over AR 0.5…20 in steps of 1e-4, the slope changes by less than
        // 2e-4/rad per step. |da/dAR| is largest at the smallest AR (slender-wing limit
        // a → πAR/2, slope π/2), not at the switch, where a hard switch would jump 0.3/rad.
        let mut prev = lift_slope_3d(a0, 0.5, 1.0);
        let mut worst = 0.0_f64;
        for i in 1..=195_000 {
            let a = lift_slope_3d(a0, 0.5 + 1e-4 * i as f64, 1.0);
            worst = worst.max((a - prev).abs());
            prev = a;
        }
        assert!(worst < 2e-4, "largest step {worst}");
    }

    #[test]
    fn viterna_extension_is_continuous_over_the_full_circle() {
        for (name, polar, ar) in [
            ("symmetric linear", linear(0.0, 12.0), 8.0),
            ("cambered linear, low AR", linear(0.4, 14.0), 2.5),
            ("XFOIL NACA 4412", xfoil_4412(), 6.0),
            ("full-range NACA 0012", AirfoilPolar::from_rows(&sheldahl("NACA0012_2e6.dat")), 6.0),
        ] {
            let (circle, (_, _, _, (lo, hi))) = polar.full_circle(ar, 1.0);
            // Exact construction: at every joint the two branches meet (1e-9: round-off of
            // the trigonometric matching, far below any physical jump).
            let first = circle.pts.first()[0];
            let last = circle.pts.last()[0];
            for joint in [first, last, FRAC_PI_2, -FRAC_PI_2, PI - last, -PI - first, lo, hi] {
                let (l, r) = (circle.eval(joint - 1e-12), circle.eval(joint + 1e-12));
                for k in 0..3 {
                    assert!((l[k] - r[k]).abs() < 1e-9, "{name}: joint {} coef {k}: {l:?} {r:?}", joint.to_degrees());
                }
            }
            let (m, p) = (circle.eval(-PI), circle.eval(PI));
            for k in 0..3 {
                assert!((m[k] - p[k]).abs() < 1e-12, "{name}: ±180°: {m:?} {p:?}");
            }
            // Sampled finely: no jumps. The bound allows slopes up to 60/rad over 0.01°
            // (1e-2 per 0.01°), so only the steepest tabulated stall breaks come near it;
            // a discontinuity of the construction would show as a jump of order 0.1.
            let prepared = polar.prepare(ar, 1.0);
            let worst = max_jump(
                |a| {
                    let c = prepared.coefficients(a);
                    [c.cl, c.cd, c.cm]
                },
                0.01,
            );
            assert!(worst.iter().all(|w| *w < 1e-2), "{name}: {worst:?}");
            // Drag is never negative anywhere on the circle.
            for i in 0..=3600 {
                let c = prepared.coefficients((-180.0 + 0.1 * i as f64).to_radians());
                assert!(c.cd >= 0.0, "{name}: {c:?}");
            }
        }
    }

    #[test]
    fn flat_plate_behaviour_at_90_degrees() {
        let p = linear(0.0, 12.0).prepare(8.0, 1.0);
        let c = p.coefficients(FRAC_PI_2);
        let cd_max = 1.11 + 0.018 * 8.0;
        // Viterna gives CL(90°) = 0 and CD(90°) = CDmax exactly; 1e-9 covers the grid.
        assert!(c.cl.abs() < 1e-9 && (c.cd - cd_max).abs() < 1e-9, "{c:?}");
        assert_eq!(p.cd_max(), cd_max);
        let c = p.coefficients(-FRAC_PI_2);
        assert!(c.cl.abs() < 1e-9 && (c.cd - cd_max).abs() < 1e-9, "{c:?}");
        // Symmetric section at 0° and 180°: no lift; rearward flight has drag.
        assert!(p.coefficients(0.0).cl.abs() < 1e-12);
        assert!(p.coefficients(PI).cl.abs() < 1e-12 && p.coefficients(PI).cd > 0.0);
        // Nose-down moment at 90° (normal force at mid-chord, CM ≈ −CDmax/4 − 0.05 offset
        // partly faded; the sign is what matters).
        assert!(p.coefficients(FRAC_PI_2).cm < -0.2);
        // Angles wrap: α + 2π is the same point; NaN gives NaN.
        let a = 0.3;
        assert!((p.coefficients(a + TAU).cl - p.coefficients(a).cl).abs() < 1e-9);
        assert!(p.coefficients(f64::NAN).cl.is_nan());
        assert!(p.coefficients(f64::INFINITY).cd.is_nan());
    }

    #[test]
    fn full_range_table_is_used_as_is_in_2d() {
        let rows = sheldahl("NACA0012_2e6.dat");
        let p = AirfoilPolar::from_rows(&rows).prepare(f64::INFINITY, 1.0);
        // Rows fall on the 0.25° grid: values are reproduced to round-off.
        for r in &rows {
            let c = p.coefficients(r[0].to_radians());
            assert!((c.cl - r[1]).abs() < 1e-9 && (c.cd - r[2]).abs() < 1e-9, "{r:?}: {c:?}");
        }
        // With a finite span, the post-stall rows (beyond the 10° fade) are kept as given.
        let p = AirfoilPolar::from_rows(&rows).prepare(6.0, 1.0);
        for r in rows.iter().filter(|r| r[0].abs() >= 40.0) {
            let c = p.coefficients(r[0].to_radians());
            assert!((c.cl - r[1]).abs() < 1e-9 && (c.cd - r[2]).abs() < 1e-9, "{r:?}: {c:?}");
        }
    }

    fn rms_post_stall(p: &PreparedPolar, rows: &[[f64; 4]]) -> (f64, f64, usize) {
        let sel: Vec<_> = rows.iter().filter(|r| (30.0..=150.0).contains(&r[0].abs())).collect();
        let (mut scl, mut scd) = (0.0, 0.0);
        for r in &sel {
            let c = p.coefficients(r[0].to_radians());
            scl += (c.cl - r[1]).powi(2);
            scd += (c.cd - r[2]).powi(2);
        }
        let n = sel.len() as f64;
        ((scl / n).sqrt(), (scd / n).sqrt(), sel.len())
    }

    #[test]
    fn viterna_extension_matches_sheldahl_klimas_post_stall() {
        let rows = sheldahl("NACA0012_2e6.dat");
        assert_eq!(rows.len(), 117);
        // Section data up to the measured stall (CL max 1.2169 at ±13°), extended as a 2-D
        // section (AR → ∞: no finite-span correction, default CDmax = 1.11 + 0.018·50).
        let attached: Vec<[f64; 4]> = rows.iter().copied().filter(|r| r[0].abs() <= 13.0).collect();
        let polar = AirfoilPolar::from_rows(&attached);
        let p = polar.prepare(f64::INFINITY, 1.0);
        assert!((p.cd_max() - 2.01).abs() < 1e-12);
        let (cl_rms, cd_rms, n) = rms_post_stall(&p, &rows);
        let AirfoilPolar::Table(mut t) = polar else { unreachable!() };
        t.cd_max = Some(1.8);
        let p18 = AirfoilPolar::Table(t).prepare(f64::INFINITY, 1.0);
        let (cl18, cd18, _) = rms_post_stall(&p18, &rows);
        println!(
            "Viterna vs Sheldahl & Klimas NACA 0012 Re 2e6, {n} points at 30°..150° (both signs): RMS CL {cl_rms:.3}, CD {cd_rms:.3} (CDmax 2.01); with CDmax 1.80: CL {cl18:.3}, CD {cd18:.3}"
        );
        // Tolerance: Viterna–Corrigan is an engineering estimate; errors of about 10 % of the
        // peak post-stall values (CL 1.09, CD 1.80) are its accuracy level. The bounds sit
        // just above the measured RMS (0.083/0.133 and 0.107/0.161) so a regression shows.
        assert!(cl_rms < 0.10 && cd_rms < 0.15, "RMS CL {cl_rms}, CD {cd_rms}");
        assert!(cl18 < 0.12 && cd18 < 0.18, "RMS CL {cl18}, CD {cd18}");
        for r in rows.iter().filter(|r| r[0] >= 30.0 && r[0] <= 150.0 && r[0] % 15.0 == 0.0) {
            let (c, c18) = (p.coefficients(r[0].to_radians()), p18.coefficients(r[0].to_radians()));
            println!(
                "{:5.0}°  measured CL {:6.3} CD {:5.3} | Viterna CL {:6.3} CD {:5.3} | CDmax 1.8: CL {:6.3} CD {:5.3}",
                r[0], r[1], r[2], c.cl, c.cd, c18.cl, c18.cd
            );
        }
    }

    #[test]
    fn validation_names_bad_fields() {
        let mut p = Problems::default();
        AirfoilPolar::Table(TablePolar {
            alpha_deg: vec![-10.0, 5.0, 5.0, 95.0],
            cl: vec![0.0, 1.0, f64::NAN],
            cd: vec![0.01, -0.02, 0.01, 0.01],
            cm: vec![0.0],
            alpha_stall_deg: Some(120.0),
            alpha_stall_negative_deg: Some(2.0),
            cd_max: Some(-1.0),
        })
        .validate("w.airfoil", &mut p);
        let keys: Vec<&str> = p.list.iter().map(|x| x.key.as_str()).collect();
        for k in [
            "w.airfoil.alpha_deg[2]",
            "w.airfoil.cl",
            "w.airfoil.cm",
            "w.airfoil.cl[2]",
            "w.airfoil.cd[1]",
            "w.airfoil.cd_max",
            "w.airfoil.alpha_deg[3]",
            "w.airfoil.alpha_stall_deg",
            "w.airfoil.alpha_stall_negative_deg",
        ] {
            assert!(keys.contains(&k), "{k} missing from {keys:?}");
        }
        let mut p = Problems::default();
        let mut bad = linear(0.0, 70.0);
        if let AirfoilPolar::Linear(l) = &mut bad {
            l.cd0 = -0.01;
            l.cl_alpha_per_rad = f64::NAN;
        }
        bad.validate("w", &mut p);
        let keys: Vec<&str> = p.list.iter().map(|x| x.key.as_str()).collect();
        assert_eq!(keys, ["w.cl_alpha_per_rad", "w.cd0", "w.alpha_stall_deg"]);
        // A full-range table must close at ±180°.
        let mut rows = sheldahl("NACA0012_2e6.dat");
        let mut p = Problems::default();
        AirfoilPolar::from_rows(&rows).validate("ok", &mut p);
        xfoil_4412().validate("ok", &mut p);
        assert!(p.is_empty(), "{:?}", p.list);
        rows.last_mut().unwrap()[2] = 0.5;
        AirfoilPolar::from_rows(&rows).validate("t", &mut p);
        assert_eq!(p.list.len(), 1);
        assert_eq!(p.list[0].key, "t.cd[116]");
    }

    #[test]
    fn malformed_polars_do_not_panic() {
        let tables = [
            TablePolar {
                alpha_deg: vec![],
                cl: vec![],
                cd: vec![],
                cm: vec![],
                alpha_stall_deg: None,
                alpha_stall_negative_deg: None,
                cd_max: None,
            },
            TablePolar {
                alpha_deg: vec![f64::NAN, 1.0],
                cl: vec![0.0],
                cd: vec![0.1, 0.2],
                cm: vec![],
                alpha_stall_deg: Some(f64::NAN),
                alpha_stall_negative_deg: None,
                cd_max: None,
            },
            TablePolar {
                alpha_deg: vec![10.0, 20.0, 30.0],
                cl: vec![1.0, 1.2, 1.1],
                cd: vec![0.1; 3],
                cm: vec![],
                alpha_stall_deg: None,
                alpha_stall_negative_deg: None,
                cd_max: None,
            },
            TablePolar {
                alpha_deg: vec![-120.0, 0.0, 120.0],
                cl: vec![0.0; 3],
                cd: vec![1.0; 3],
                cm: vec![],
                alpha_stall_deg: None,
                alpha_stall_negative_deg: None,
                cd_max: None,
            },
        ];
        for t in tables {
            let p = AirfoilPolar::Table(t).prepare(5.0, 1.0);
            for a in [-4.0, -1.0, 0.0, 0.5, 3.0] {
                let _ = p.coefficients(a);
            }
        }
        for (ar, e) in [(f64::NAN, f64::NAN), (-1.0, 0.0), (0.1, 1.0)] {
            let p = linear(0.2, 20.0).prepare(ar, e);
            assert!(p.coefficients(0.1).cl.is_finite());
        }
    }

    #[test]
    fn toml_forms() {
        let l: AirfoilPolar = toml::from_str("model = \"linear\"\ncd0 = 0.01\nalpha_stall_deg = 15.0\n").unwrap();
        assert_eq!(
            l,
            AirfoilPolar::Linear(LinearPolar {
                cl0: 0.0,
                cl_alpha_per_rad: TAU,
                cd0: 0.01,
                cd_k: 0.0,
                cm0: 0.0,
                alpha_stall_deg: 15.0,
                alpha_stall_negative_deg: None,
                cd_max: None,
            })
        );
        let t: AirfoilPolar = toml::from_str("model = \"table\"\nalpha_deg = [-10, 10]\ncl = [-1, 1]\ncd = [0.02, 0.02]\n").unwrap();
        assert!(matches!(t, AirfoilPolar::Table(ref x) if x.cm.is_empty()));
        assert!(toml::from_str::<AirfoilPolar>("model = \"linear\"\ncd0 = 0.01\nalpha_stall_deg = 15\nfoo = 1\n").is_err());
        assert_eq!(toml::from_str::<AirfoilPolar>(&toml::to_string(&t).unwrap()).unwrap(), t);
    }
}

//! Airframe (fuselage, boom, nacelle) drag models, paper section 5.1.
//!
//! All loads are in element axes (FRD-like: x forward, y right, z down) about the element
//! origin, from the element's velocity relative to the air. Angles from
//! [`ElementFlow::angle_of_attack`] (α = atan2(w, u), full circle) and
//! [`ElementFlow::sideslip`] (β = asin(v/V)). Tables are in degrees and hold their end
//! values outside their range: give −180°…180° tables for rearward flight and hover.
//!
//! Direction of the 2-D polar force (derived here, tested below): the relative wind
//! direction in the x-z plane is v̂ = (cos α, 0, sin α); drag acts along −v̂, lift along
//! l̂ = (sin α, 0, −cos α) (perpendicular to v̂, "up" (−z) at α = 0). Hence
//! F = q S (CL l̂ − CD v̂) = −q S (Cx, 0, Cz) with the paper's
//! Cx = CD cos α − CL sin α, Cz = CD sin α + CL cos α.

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::interp::{atan2, bilinear, interp1};
use super::wing::flow_direction;
use crate::loads::{ElementFlow, Wrench};
use crate::problems::Problems;

/// How an airframe element makes drag (`model = "flat_plate" | "quadratic" | "polar2d" |
/// "polar3d"`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum AirframeDrag {
    /// Flat-plate drag from a reference area.
    FlatPlate(FlatPlate),
    /// Drag quadratic in angle of attack and sideslip.
    Quadratic(QuadraticDrag),
    /// Two-dimensional polar table (angle of attack only).
    Polar2d(Polar2d),
    /// Three-dimensional polar table (angle of attack and sideslip).
    Polar3d(Polar3d),
}

/// Equivalent flat-plate drag area: D = q·CdS along the relative airflow.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FlatPlate {
    /// Drag area CD·S (m²), ≥ 0.
    pub cds_m2: f64,
}

/// Body-axis x-force coefficient Cx = Cx0 + Cx1·√|α| + Cx2·α² (paper 5.1, α in rad).
///
/// Only the x force is modelled (no y, z force, no moment): use `polar2d`/`polar3d` for
/// lift and side force. In reversed flow (u < 0) α is measured from the −x axis,
/// α' = atan2(w, |u|), and the force points along +x, so it always opposes the x motion.
/// Within 5° of a flow normal to x (|u| < V sin 5°) the force is ramped linearly to zero,
/// which keeps it continuous as u changes sign.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct QuadraticDrag {
    /// Reference area S (m²).
    pub reference_area_m2: f64,
    /// Cx at α = 0 (–).
    pub cx0: f64,
    /// Coefficient of √|α| (rad^-1/2).
    #[serde(default)]
    pub cx1: f64,
    /// Coefficient of α² (rad⁻²).
    #[serde(default)]
    pub cx2: f64,
}

/// Lift, drag, pitching moment against α (table look-up), in the element x-z plane.
///
/// The dynamic pressure is that of the x-z velocity, q = ½ρ(u² + w²): a 2-D polar carries
/// no sideslip information, so the spanwise (y) velocity makes no load (use `polar3d`
/// for sideslip).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Polar2d {
    /// Reference area S (m²).
    pub reference_area_m2: f64,
    /// Reference length l for the pitching moment (m).
    pub reference_length_m: f64,
    /// Angle of attack (deg), strictly increasing, within [−180, 180].
    pub alpha_deg: Vec<f64>,
    /// Lift coefficient (–), one per `alpha_deg`.
    pub cl: Vec<f64>,
    /// Drag coefficient (–), ≥ 0, one per `alpha_deg`.
    pub cd: Vec<f64>,
    /// Pitching moment coefficient about the element origin (–), nose-up positive; empty
    /// means zeros.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cm: Vec<f64>,
}

/// Six coefficients against (α, β), bilinear look-up (rows per α, columns per β).
///
/// Forces are wind-axis coefficients (drag along −V, side force CY along +y_w, lift along
/// −z_w), rotated to element axes with the standard wind-to-body matrix (Stevens & Lewis,
/// *Aircraft Control and Simulation*, 3rd ed., eq. 2.3-2); moments are body-axis
/// coefficients about the element x, y, z axes, all with the one reference length.
/// q = ½ρV² with the full velocity.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Polar3d {
    /// Reference area S (m²).
    pub reference_area_m2: f64,
    /// Reference length l for all three moments (m).
    pub reference_length_m: f64,
    /// Angle of attack (deg), strictly increasing, within [−180, 180].
    pub alpha_deg: Vec<f64>,
    /// Sideslip (deg), strictly increasing, within [−90, 90].
    pub beta_deg: Vec<f64>,
    /// Lift coefficient (–) `[alpha][beta]`.
    pub cl: Vec<Vec<f64>>,
    /// Side-force coefficient (–), positive to the right (+y_w) `[alpha][beta]`; empty: zeros.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cy: Vec<Vec<f64>>,
    /// Drag coefficient (–), ≥ 0 `[alpha][beta]`.
    pub cd: Vec<Vec<f64>>,
    /// Pitching moment coefficient (–), nose-up positive `[alpha][beta]`; empty: zeros.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cm: Vec<Vec<f64>>,
    /// Rolling moment coefficient (–), right wing down positive `[alpha][beta]`; empty: zeros.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cl_roll: Vec<Vec<f64>>,
    /// Yawing moment coefficient (–), nose right positive `[alpha][beta]`; empty: zeros.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub cn: Vec<Vec<f64>>,
}

/// Sine of the half-width of the band around u = 0 where the quadratic x-force is ramped.
const QUADRATIC_RAMP_SIN: f64 = 0.087_155_742_747_658_17; // sin 5°

impl AirframeDrag {
    /// Aerodynamic wrench in element axes about the element origin. Zero at zero airspeed;
    /// no allocation.
    ///
    /// Angles from the fast `aero::interp::atan2` (within 1.4e-15 rad of libm's), their
    /// sines and cosines from the velocity components (no sin/cos call): the same angles
    /// as [`ElementFlow::angle_of_attack`] and [`ElementFlow::sideslip`] to a few ulps, β
    /// computed as atan2(v, √(u² + w²)) = asin(v/V).
    #[inline]
    pub fn loads(&self, flow: &ElementFlow) -> Wrench {
        let v = flow.velocity;
        let rho = flow.air.density;
        match self {
            AirframeDrag::FlatPlate(m) => Wrench::new(-0.5 * rho * v.length() * m.cds_m2 * v, DVec3::ZERO),
            AirframeDrag::Quadratic(m) => {
                let speed = v.length();
                if speed == 0.0 {
                    return Wrench::ZERO;
                }
                let alpha = atan2(v.z, v.x.abs());
                let a = alpha.abs();
                let cx = m.cx0 + m.cx1 * a.sqrt() + m.cx2 * a * a;
                let sign = (v.x / (speed * QUADRATIC_RAMP_SIN)).clamp(-1.0, 1.0);
                let q = flow.dynamic_pressure();
                Wrench::new(DVec3::new(-q * m.reference_area_m2 * cx * sign, 0.0, 0.0), DVec3::ZERO)
            }
            AirframeDrag::Polar2d(m) => {
                let v2 = v.x * v.x + v.z * v.z;
                let q = 0.5 * rho * v2;
                let alpha = atan2(v.z, v.x);
                let a_deg = alpha.to_degrees();
                let cl = interp1(&m.alpha_deg, &m.cl, a_deg);
                let cd = interp1(&m.alpha_deg, &m.cd, a_deg);
                let cm = interp1(&m.alpha_deg, &m.cm, a_deg);
                let qs = q * m.reference_area_m2;
                let (s, c) = flow_direction(v.x, v.z, v2, alpha);
                Wrench::new(-qs * DVec3::new(cd * c - cl * s, 0.0, cd * s + cl * c), DVec3::new(0.0, qs * m.reference_length_m * cm, 0.0))
            }
            AirframeDrag::Polar3d(m) => {
                let xz2 = v.x * v.x + v.z * v.z;
                let v2 = xz2 + v.y * v.y;
                let q = 0.5 * rho * v2;
                let xz = xz2.sqrt();
                let alpha = atan2(v.z, v.x);
                let beta = atan2(v.y, xz);
                let (a, b) = (alpha.to_degrees(), beta.to_degrees());
                let look = |t: &[Vec<f64>]| bilinear(&m.alpha_deg, &m.beta_deg, t, a, b);
                let (cl, cy, cd) = (look(&m.cl), look(&m.cy), look(&m.cd));
                let (sa, ca) = flow_direction(v.x, v.z, xz2, alpha);
                let speed = v2.sqrt();
                let (sb, cb) = if speed.is_normal() { (v.y / speed, xz / speed) } else { beta.sin_cos() };
                let x_w = DVec3::new(ca * cb, sb, sa * cb);
                let y_w = DVec3::new(-ca * sb, cb, -sa * sb);
                let z_w = DVec3::new(-sa, 0.0, ca);
                let qs = q * m.reference_area_m2;
                let qsl = qs * m.reference_length_m;
                Wrench::new(qs * (-cd * x_w + cy * y_w - cl * z_w), qsl * DVec3::new(look(&m.cl_roll), look(&m.cm), look(&m.cn)))
            }
        }
    }

    /// Checks the model, naming each bad field under `key` (e.g. `elements.fuselage.drag`).
    pub fn validate(&self, key: &str, p: &mut Problems) {
        match self {
            AirframeDrag::FlatPlate(m) => p.non_negative(&format!("{key}.cds_m2"), m.cds_m2),
            AirframeDrag::Quadratic(m) => {
                p.positive(&format!("{key}.reference_area_m2"), m.reference_area_m2);
                p.non_negative(&format!("{key}.cx0"), m.cx0);
                p.finite(&format!("{key}.cx1"), m.cx1);
                p.finite(&format!("{key}.cx2"), m.cx2);
            }
            AirframeDrag::Polar2d(m) => {
                p.positive(&format!("{key}.reference_area_m2"), m.reference_area_m2);
                p.positive(&format!("{key}.reference_length_m"), m.reference_length_m);
                validate_axis(&format!("{key}.alpha_deg"), &m.alpha_deg, 180.0, p);
                let n = m.alpha_deg.len();
                p.same_length(&format!("{key}.cl"), "cl", m.cl.len(), n);
                p.same_length(&format!("{key}.cd"), "cd", m.cd.len(), n);
                if !m.cm.is_empty() {
                    p.same_length(&format!("{key}.cm"), "cm", m.cm.len(), n);
                }
                p.all_finite(&format!("{key}.cl"), &m.cl);
                p.all_finite(&format!("{key}.cm"), &m.cm);
                for (i, &c) in m.cd.iter().enumerate() {
                    p.non_negative(&format!("{key}.cd[{i}]"), c);
                }
                if m.alpha_deg.first() == Some(&-180.0) && m.alpha_deg.last() == Some(&180.0) {
                    for (name, col) in [("cl", &m.cl), ("cd", &m.cd), ("cm", &m.cm)] {
                        if let (Some(a), Some(b)) = (col.first(), col.last()) {
                            if col.len() == n && (a - b).abs() > 1e-6 {
                                p.push(format!("{key}.{name}[{}]", n - 1), "must equal the value at -180 deg (continuity at ±180 deg)");
                            }
                        }
                    }
                }
            }
            AirframeDrag::Polar3d(m) => {
                p.positive(&format!("{key}.reference_area_m2"), m.reference_area_m2);
                p.positive(&format!("{key}.reference_length_m"), m.reference_length_m);
                validate_axis(&format!("{key}.alpha_deg"), &m.alpha_deg, 180.0, p);
                validate_axis(&format!("{key}.beta_deg"), &m.beta_deg, 90.0, p);
                let shape = (m.alpha_deg.len(), m.beta_deg.len());
                for (name, t, required) in [
                    ("cl", &m.cl, true),
                    ("cy", &m.cy, false),
                    ("cd", &m.cd, true),
                    ("cm", &m.cm, false),
                    ("cl_roll", &m.cl_roll, false),
                    ("cn", &m.cn, false),
                ] {
                    if required || !t.is_empty() {
                        validate_grid(&format!("{key}.{name}"), t, shape, name == "cd", p);
                    }
                }
            }
        }
    }
}

/// Strictly increasing table abscissae within [−limit, limit] (deg).
fn validate_axis(key: &str, xs: &[f64], limit: f64, p: &mut Problems) {
    p.increasing(key, xs, 2);
    for (i, &x) in xs.iter().enumerate() {
        if x.is_finite() && x.abs() > limit {
            p.push(format!("{key}[{i}]"), format!("must be within [-{limit}, {limit}], got {x}"));
        }
    }
}

/// A `[alpha][beta]` table of the given shape, finite (and ≥ 0 when `non_negative`).
fn validate_grid(key: &str, t: &[Vec<f64>], (rows, cols): (usize, usize), non_negative: bool, p: &mut Problems) {
    if t.len() != rows {
        p.push(key, format!("has {} rows but alpha_deg has {rows} entries", t.len()));
    }
    for (i, row) in t.iter().enumerate() {
        let k = format!("{key}[{i}]");
        if row.len() != cols {
            p.push(k.clone(), format!("has {} columns but beta_deg has {cols} entries", row.len()));
        }
        for (j, &v) in row.iter().enumerate() {
            if non_negative {
                p.non_negative(&format!("{k}[{j}]"), v);
            } else {
                p.finite(&format!("{k}[{j}]"), v);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::atmosphere::AirState;

    fn flow(v: DVec3) -> ElementFlow {
        ElementFlow { velocity: v, angular_velocity: DVec3::ZERO, air: AirState::sea_level() }
    }

    /// Relative tolerance for closed-form checks: a few ulps of the handful of operations.
    const EXACT: f64 = 1e-12;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= EXACT * (1.0 + b.abs())
    }

    fn polar2d() -> AirframeDrag {
        AirframeDrag::Polar2d(Polar2d {
            reference_area_m2: 2.0,
            reference_length_m: 0.5,
            alpha_deg: vec![-180.0, -10.0, 0.0, 10.0, 180.0],
            cl: vec![0.0, -0.5, 0.1, 0.7, 0.0],
            cd: vec![0.1, 0.05, 0.03, 0.06, 0.1],
            cm: vec![0.0, 0.02, 0.0, -0.04, 0.0],
        })
    }

    #[test]
    fn flat_plate_drag_is_q_cds_against_the_velocity() {
        let m = AirframeDrag::FlatPlate(FlatPlate { cds_m2: 0.3 });
        for v in [DVec3::new(20.0, 0.0, 0.0), DVec3::new(-3.0, 4.0, -12.0), DVec3::new(0.0, 0.0, 7.0)] {
            let f = flow(v);
            let w = m.loads(&f);
            let expected = 0.5 * f.air.density * v.length_squared() * 0.3;
            assert!(close(w.force.length(), expected), "{} vs {expected}", w.force.length());
            assert!(close(w.force.normalize().dot(v.normalize()), -1.0));
            assert_eq!(w.moment, DVec3::ZERO);
        }
        assert_eq!(m.loads(&flow(DVec3::ZERO)), Wrench::ZERO);
    }

    #[test]
    fn quadratic_model_follows_the_paper_formula_and_opposes_x_motion() {
        let m = AirframeDrag::Quadratic(QuadraticDrag { reference_area_m2: 1.5, cx0: 0.04, cx1: 0.02, cx2: 0.3 });
        let alpha = 12_f64.to_radians();
        let v = 30.0 * DVec3::new(alpha.cos(), 0.0, alpha.sin());
        let f = flow(v);
        let cx = 0.04 + 0.02 * alpha.sqrt() + 0.3 * alpha * alpha;
        let w = m.loads(&f);
        assert!(close(w.force.x, -f.dynamic_pressure() * 1.5 * cx), "{}", w.force.x);
        assert_eq!((w.force.y, w.force.z), (0.0, 0.0));
        // Rearward flight at the mirrored angle: same magnitude, force along +x.
        let back = m.loads(&flow(DVec3::new(-v.x, 0.0, v.z)));
        assert!(close(back.force.x, -w.force.x));
        // Purely vertical flow: no x force; continuous through u = 0.
        assert_eq!(m.loads(&flow(DVec3::new(0.0, 0.0, 10.0))).force.x, 0.0);
        let near = m.loads(&flow(DVec3::new(1e-6, 0.0, 10.0))).force.x;
        assert!(near.abs() < 1e-3, "{near}");
        assert_eq!(m.loads(&flow(DVec3::ZERO)), Wrench::ZERO);
    }

    #[test]
    fn polar2d_level_flow_gives_table_lift_up_and_drag_back() {
        let m = polar2d();
        let f = flow(DVec3::new(25.0, 0.0, 0.0));
        let qs = f.dynamic_pressure() * 2.0;
        let w = m.loads(&f);
        // α = 0: lift 0.1 up (−z), drag 0.03 backwards (−x), no side force.
        assert!(close(w.force.x, -0.03 * qs));
        assert!(close(w.force.z, -0.1 * qs));
        assert_eq!(w.force.y, 0.0);
        // α = +10°: lift perpendicular to the velocity, tilted forward; drag along −V.
        let a = 10_f64.to_radians();
        let v = 25.0 * DVec3::new(a.cos(), 0.0, a.sin());
        let f = flow(v);
        let w = m.loads(&f);
        let qs = f.dynamic_pressure() * 2.0;
        let drag = -w.force.dot(v.normalize());
        let lift_dir = DVec3::new(a.sin(), 0.0, -a.cos());
        assert!(close(drag, 0.06 * qs), "{drag}");
        assert!(close(w.force.dot(lift_dir), 0.7 * qs));
        assert!(w.force.z < 0.0 && w.force.x > -0.06 * qs * a.cos());
        assert!(close(w.moment.y, -0.04 * qs * 0.5));
        // Sideways flow alone makes no load in a 2-D polar; zero airspeed neither.
        assert_eq!(m.loads(&flow(DVec3::new(0.0, 5.0, 0.0))), Wrench::ZERO);
        assert_eq!(m.loads(&flow(DVec3::ZERO)), Wrench::ZERO);
    }

    #[test]
    fn polar2d_rearward_flight_drags_forward() {
        let w = polar2d().loads(&flow(DVec3::new(-10.0, 0.0, 0.0)));
        assert!(w.force.x > 0.0 && w.force.z.abs() < 1e-12, "{:?}", w.force);
    }

    fn polar3d() -> AirframeDrag {
        let alpha = vec![-10.0, 0.0, 10.0];
        let beta = vec![-20.0, 0.0, 20.0];
        let by_beta = |k: f64| vec![vec![-k, 0.0, k]; 3];
        AirframeDrag::Polar3d(Polar3d {
            reference_area_m2: 1.0,
            reference_length_m: 2.0,
            alpha_deg: alpha,
            beta_deg: beta,
            cl: vec![vec![-0.4; 3], vec![0.0; 3], vec![0.4; 3]],
            cy: by_beta(-0.2),
            cd: vec![vec![0.05; 3]; 3],
            cm: vec![vec![0.0; 3]; 3],
            cl_roll: by_beta(-0.01),
            cn: by_beta(0.03),
        })
    }

    #[test]
    fn polar3d_sideslip_gives_opposing_side_force_and_moments() {
        let m = polar3d();
        let beta = 10_f64.to_radians();
        let v = 20.0 * DVec3::new(beta.cos(), beta.sin(), 0.0);
        let f = flow(v);
        let w = m.loads(&f);
        let q = f.dynamic_pressure();
        // β = +10° (air from the right): CY = −0.1 pushes left; drag along −V.
        assert!(w.force.y < 0.0, "{:?}", w.force);
        let y_w = DVec3::new(-beta.sin(), beta.cos(), 0.0);
        assert!(close(w.force.dot(y_w), -0.1 * q));
        assert!(close(-w.force.dot(v.normalize()), 0.05 * q));
        assert!(close(w.moment.x, -0.005 * q * 2.0));
        assert!(close(w.moment.z, 0.015 * q * 2.0));
        // Mirror in β mirrors the side force.
        let mirrored = m.loads(&flow(DVec3::new(v.x, -v.y, v.z)));
        assert!(close(mirrored.force.y, -w.force.y));
    }

    #[test]
    fn polar3d_at_zero_sideslip_matches_polar2d() {
        let m3 = polar3d();
        let a = 5_f64.to_radians();
        let v = 15.0 * DVec3::new(a.cos(), 0.0, a.sin());
        let w = m3.loads(&flow(v));
        let (cl, cd) = (0.2, 0.05);
        let q = flow(v).dynamic_pressure();
        let expected = -q * DVec3::new(cd * a.cos() - cl * a.sin(), 0.0, cd * a.sin() + cl * a.cos());
        assert!((w.force - expected).length() < EXACT * expected.length(), "{:?} {expected:?}", w.force);
        assert_eq!(m3.loads(&flow(DVec3::ZERO)), Wrench::ZERO);
    }

    #[test]
    fn validation_names_bad_fields() {
        let mut p = Problems::default();
        AirframeDrag::Polar2d(Polar2d {
            reference_area_m2: -1.0,
            reference_length_m: 1.0,
            alpha_deg: vec![0.0, 10.0, 5.0],
            cl: vec![0.0, 1.0],
            cd: vec![0.0, -0.1, f64::NAN],
            cm: vec![],
        })
        .validate("elements.fuselage.drag", &mut p);
        let keys: Vec<&str> = p.list.iter().map(|x| x.key.as_str()).collect();
        for k in [
            "elements.fuselage.drag.reference_area_m2",
            "elements.fuselage.drag.alpha_deg[2]",
            "elements.fuselage.drag.cl",
            "elements.fuselage.drag.cd[1]",
            "elements.fuselage.drag.cd[2]",
        ] {
            assert!(keys.contains(&k), "{k} missing from {keys:?}");
        }
        let mut p = Problems::default();
        let AirframeDrag::Polar3d(mut m) = polar3d() else { unreachable!() };
        m.cn[1].pop();
        m.beta_deg[2] = 95.0;
        AirframeDrag::Polar3d(m).validate("f", &mut p);
        let keys: Vec<&str> = p.list.iter().map(|x| x.key.as_str()).collect();
        assert!(keys.contains(&"f.cn[1]") && keys.contains(&"f.beta_deg[2]"), "{keys:?}");
        let mut p = Problems::default();
        polar3d().validate("f", &mut p);
        polar2d().validate("g", &mut p);
        assert!(p.is_empty(), "{:?}", p.list);
    }

    #[test]
    fn nan_flow_does_not_panic() {
        let f = flow(DVec3::new(f64::NAN, 1.0, 0.0));
        for m in [polar2d(), polar3d(), AirframeDrag::FlatPlate(FlatPlate { cds_m2: 1.0 })] {
            let _ = m.loads(&f);
        }
    }

    #[test]
    fn toml_round_trip_with_model_tag() {
        let m: AirframeDrag = toml::from_str("model = \"flat_plate\"\ncds_m2 = 0.2\n").unwrap();
        assert_eq!(m, AirframeDrag::FlatPlate(FlatPlate { cds_m2: 0.2 }));
        assert!(toml::from_str::<AirframeDrag>("model = \"flat_plate\"\ncds_m2 = 0.2\nx = 1\n").is_err());
        let text = toml::to_string(&polar3d()).unwrap();
        assert_eq!(toml::from_str::<AirframeDrag>(&text).unwrap(), polar3d());
    }
}

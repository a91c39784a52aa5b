//! The element loop of the RK4 path, prepared at build time: one entry per element with a
//! load model, in element order, either the general evaluation or a specialised kernel for
//! an element whose pose never changes and whose model has a closed form.
//!
//! A kernel repeats the general path's arithmetic in the same order with the constants
//! (shaft axis, position, angular momentum per unit speed) read once here instead of per
//! evaluation, so the two give bit-identical derivatives (tests/derivative_paths.rs).

use glam::DVec3;
use wide::f64x4;

use super::element::{Effector, Element, ElementModel};
use super::pose::Pose;
use crate::aero::{AirframeDrag, ControlSurface, PreparedWing};
use crate::rotor::coefficient::PreparedCoefficients;
use crate::rotor::PreparedRotor;
use crate::wide_n::WideN;

/// One element of the RK4 element loop.
#[derive(Clone, Debug)]
pub(crate) enum Kernel {
    /// Element `i` through the general path (any model, any pose).
    General(usize),
    /// A k_T Ω² rotor on a fixed mount, speed-driven (no thrust demand, no states).
    CoefficientRotor(CoefficientRotorKernel),
    /// Two to four consecutive [`Kernel::CoefficientRotor`]s on four SIMD lanes.
    CoefficientGroup(Box<CoefficientGroupKernel>),
    /// Four, eight or twelve consecutive fixed, speed-driven rotors with one fixed-pitch
    /// performance model (spins may differ), evaluated on 4N SIMD lanes.
    RotorGroup(Box<RotorGroups>),
    /// Two to four consecutive wings or control surfaces on fixed mounts, their common
    /// arithmetic (local airspeed, flow angle, direction, wrench) on four SIMD lanes.
    PlanarGroup(Box<PlanarGroupKernel>),
    /// One to four consecutive flat-plate drag elements on fixed mounts, on four lanes.
    FlatPlateGroup(Box<FlatPlateGroupKernel>),
}

/// The fixed poses of up to four elements (`T` = `f64x4`; 4N with [`WideN`]) as SIMD lanes,
/// component by component (unused lanes repeat lane 0 and are never added).
#[derive(Clone, Debug)]
pub(crate) struct LanePoses<T = f64x4> {
    /// Element x, y, z axes in body axes (the columns of the rotation).
    pub x_axis: [T; 3],
    pub y_axis: [T; 3],
    pub z_axis: [T; 3],
    /// Element origin relative to the CG, body axes.
    pub position: [T; 3],
}

impl LanePoses {
    /// Poses of `elements[index[j]]` (lane j; lanes past `index.len()` repeat lane 0).
    fn new(elements: &[Element], index: &[usize]) -> Self {
        let pose = |j: usize| &elements[index[if j < index.len() { j } else { 0 }]].static_pose;
        let column = |f: &dyn Fn(&Pose) -> DVec3| -> [f64x4; 3] {
            let v: [DVec3; 4] = [f(pose(0)), f(pose(1)), f(pose(2)), f(pose(3))];
            [
                f64x4::from([v[0].x, v[1].x, v[2].x, v[3].x]),
                f64x4::from([v[0].y, v[1].y, v[2].y, v[3].y]),
                f64x4::from([v[0].z, v[1].z, v[2].z, v[3].z]),
            ]
        };
        Self {
            x_axis: column(&|p| p.rotation.x_axis),
            y_axis: column(&|p| p.rotation.y_axis),
            z_axis: column(&|p| p.rotation.z_axis),
            position: column(&|p| p.position),
        }
    }
}

/// The components of N four-lane values as [`WideN`] (part k from `parts[k]`).
fn stack<const N: usize>(parts: [[f64x4; 3]; N]) -> [WideN<N>; 3] {
    std::array::from_fn(|c| WideN(parts.map(|p| p[c])))
}

/// Up to four fixed flat-plate drag elements (`AirframeDrag::FlatPlate`).
#[derive(Clone, Debug)]
pub(crate) struct FlatPlateGroupKernel {
    /// Element indices, one per used lane.
    pub elements: Vec<usize>,
    pub poses: LanePoses,
    /// Drag area C_D·S of each lane (m²).
    pub cds: f64x4,
}

/// The model of one lane of a [`PlanarGroupKernel`].
#[derive(Clone, Debug)]
pub(crate) enum PlanarModel {
    Wing(PreparedWing),
    /// Control surface driven by `gain` × effector `effector`.
    Surface {
        surface: ControlSurface,
        effector: usize,
        gain: f64,
    },
}

/// Up to four fixed wing-like elements, their poses as lanes (unused lanes repeat lane 0
/// and are never added).
#[derive(Clone, Debug)]
pub(crate) struct PlanarGroupKernel {
    /// Element indices (for the scalar fallback); `models.len()` lanes are used.
    pub elements: Vec<usize>,
    pub models: Vec<PlanarModel>,
    pub poses: LanePoses,
    /// Reference area (m²) and chord (m) of each lane's model.
    pub area: f64x4,
    pub chord: f64x4,
}

/// One rotor of a [`RotorGroupKernel`]: its fixed frame and bindings.
#[derive(Clone, Debug)]
pub(crate) struct RotorLane {
    pub element: usize,
    /// Angular momentum per unit speed, body axes: shaft axis · (−s·J).
    pub h_per_speed: DVec3,
    pub spin_sign: f64,
    pub speed: Option<usize>,
}

/// 4N rotors sharing one aerodynamic model (lane 4k + j: rotor j of the k-th four).
#[derive(Clone, Debug)]
pub(crate) struct RotorGroupKernel<const N: usize> {
    /// Element indices of the lanes, in element order (for the scalar fallback).
    pub elements: Vec<usize>,
    pub rotor: PreparedRotor,
    pub lanes: [[RotorLane; 4]; N],
    /// The lanes' poses, angular momenta per unit speed and spin signs as SIMD lanes.
    pub poses: LanePoses<WideN<N>>,
    pub h_per_speed: [WideN<N>; 3],
    pub spin_sign: WideN<N>,
    /// s₀ when lane l is driven by speed effector s₀ + l (every lane), else `None`.
    pub speeds_from: Option<usize>,
}

/// One to three consecutive fours of rotors with one model, as one kernel: the three
/// inflow solves of the Lift+Cruise's twelve lift rotors then share one loop.
#[derive(Clone, Debug)]
pub(crate) enum RotorGroups {
    Four(RotorGroupKernel<1>),
    Eight(RotorGroupKernel<2>),
    Twelve(RotorGroupKernel<3>),
}

impl RotorGroups {
    /// Element indices of every lane, in element order.
    pub fn elements(&self) -> &[usize] {
        match self {
            Self::Four(g) => &g.elements,
            Self::Eight(g) => &g.elements,
            Self::Twelve(g) => &g.elements,
        }
    }
}

/// One four of a [`RotorGroupKernel`] as planned.
struct RotorFour {
    rotor: PreparedRotor,
    lanes: [RotorLane; 4],
    poses: LanePoses,
}

impl<const N: usize> RotorGroupKernel<N> {
    fn new(fours: [RotorFour; N]) -> Self {
        let part = |f: &dyn Fn(&RotorFour) -> [f64x4; 3]| stack(std::array::from_fn(|k| f(&fours[k])));
        let h_per_speed = |g: &RotorFour| {
            let h = g.lanes.each_ref().map(|l| l.h_per_speed);
            [f64x4::from(h.map(|v| v.x)), f64x4::from(h.map(|v| v.y)), f64x4::from(h.map(|v| v.z))]
        };
        Self {
            poses: LanePoses {
                x_axis: part(&|g| g.poses.x_axis),
                y_axis: part(&|g| g.poses.y_axis),
                z_axis: part(&|g| g.poses.z_axis),
                position: part(&|g| g.poses.position),
            },
            h_per_speed: part(&h_per_speed),
            spin_sign: WideN(std::array::from_fn(|k| f64x4::from(fours[k].lanes.each_ref().map(|l| l.spin_sign)))),
            rotor: fours[0].rotor.clone(),
            elements: fours.iter().flat_map(|g| g.lanes.each_ref().map(|l| l.element)).collect(),
            speeds_from: {
                let speeds: Vec<Option<usize>> = fours.iter().flat_map(|g| g.lanes.each_ref().map(|l| l.speed)).collect();
                speeds[0].filter(|&s0| speeds.iter().enumerate().all(|(l, &s)| s == Some(s0 + l)))
            },
            lanes: fours.map(|g| g.lanes),
        }
    }
}

/// Constants of a fixed k_T Ω² rotor: thrust −T along the shaft axis, torque s·Q along
/// it, gyroscopic moment −ω × h with h = (−s·J) Ω along it.
#[derive(Clone, Debug)]
pub(crate) struct CoefficientRotorKernel {
    pub model: PreparedCoefficients,
    /// Shaft (rotor z) axis in body axes.
    pub axis: DVec3,
    /// Hub position relative to the CG, body axes.
    pub position: DVec3,
    /// Angular momentum per unit speed, body axes: axis · (−s·J).
    pub h_per_speed: DVec3,
    pub spin_sign: f64,
    /// Speed effector, if any (else Ω = 0).
    pub speed: Option<usize>,
}

/// Up to four [`CoefficientRotorKernel`]s as SIMD lanes (unused lanes repeat lane 0 and
/// are never added).
#[derive(Clone, Debug)]
pub(crate) struct CoefficientGroupKernel {
    /// The rotors, one per used lane (speed effectors read from here).
    pub rotors: Vec<CoefficientRotorKernel>,
    pub kt: f64x4,
    pub kq: f64x4,
    /// 1/ρ_ref where the file gives ρ_ref (lanes of `scaled`), else unused.
    pub inv_rho_ref: f64x4,
    /// Lanes whose k_T, k_Q scale with ρ/ρ_ref (all ones) or not (zero).
    pub scaled: f64x4,
    pub axis: [f64x4; 3],
    pub position: [f64x4; 3],
    pub h_per_speed: [f64x4; 3],
    pub spin_sign: f64x4,
}

impl CoefficientGroupKernel {
    fn new(rotors: Vec<CoefficientRotorKernel>) -> Self {
        let lane = |f: &dyn Fn(&CoefficientRotorKernel) -> f64| {
            f64x4::from(std::array::from_fn::<f64, 4, _>(|j| f(&rotors[if j < rotors.len() { j } else { 0 }])))
        };
        let column = |f: &dyn Fn(&CoefficientRotorKernel) -> DVec3| [lane(&|r| f(r).x), lane(&|r| f(r).y), lane(&|r| f(r).z)];
        Self {
            kt: lane(&|r| r.model.kt()),
            kq: lane(&|r| r.model.kq()),
            inv_rho_ref: lane(&|r| r.model.inv_rho_ref().unwrap_or(0.0)),
            scaled: lane(&|r| if r.model.inv_rho_ref().is_some() { 1.0 } else { 0.0 }),
            axis: column(&|r| r.axis),
            position: column(&|r| r.position),
            h_per_speed: column(&|r| r.h_per_speed),
            spin_sign: lane(&|r| r.spin_sign),
            rotors,
        }
    }
}

/// Runs of two to four consecutive [`Kernel::CoefficientRotor`]s merged into
/// [`Kernel::CoefficientGroup`]s (the same rotors in the same order).
fn group_coefficient_rotors(kernels: Vec<Kernel>) -> Vec<Kernel> {
    let mut out = Vec::with_capacity(kernels.len());
    let mut run: Vec<CoefficientRotorKernel> = Vec::new();
    let flush = |run: &mut Vec<CoefficientRotorKernel>, out: &mut Vec<Kernel>| match run.len() {
        0 => {}
        1 => out.push(Kernel::CoefficientRotor(run.pop().expect("one"))),
        _ => out.push(Kernel::CoefficientGroup(Box::new(CoefficientGroupKernel::new(std::mem::take(run))))),
    };
    for k in kernels {
        match k {
            Kernel::CoefficientRotor(r) => {
                run.push(r);
                if run.len() == 4 {
                    flush(&mut run, &mut out);
                }
            }
            other => {
                flush(&mut run, &mut out);
                out.push(other);
            }
        }
    }
    flush(&mut run, &mut out);
    out
}

/// Four consecutive effectors' limits and actuator constants as SIMD lanes.
#[derive(Clone, Debug)]
pub(crate) struct ActuatorLanes {
    pub min: f64x4,
    pub max: f64x4,
    pub inv_time_constant: f64x4,
    pub rate_limit: f64x4,
}

/// [`ActuatorLanes`] of `effectors[4k..4k + 4]` for every whole group of four (the rest run
/// in scalar code).
pub(crate) fn actuator_lanes(effectors: &[Effector]) -> Vec<ActuatorLanes> {
    effectors
        .chunks_exact(4)
        .map(|e| {
            let lane = |f: &dyn Fn(&Effector) -> f64| f64x4::from([f(&e[0]), f(&e[1]), f(&e[2]), f(&e[3])]);
            ActuatorLanes {
                min: lane(&|e| e.min),
                max: lane(&|e| e.max),
                inv_time_constant: lane(&|e| e.actuator.inv_time_constant_per_s),
                rate_limit: lane(&|e| e.actuator.rate_limit),
            }
        })
        .collect()
}

/// The kernels of `elements` (elements without a load model are left out).
pub(crate) fn plan(elements: &[Element]) -> Vec<Kernel> {
    let mut kernels = Vec::new();
    let mut i = 0;
    while i < elements.len() {
        let e = &elements[i];
        if matches!(e.model, ElementModel::None) {
            i += 1;
            continue;
        }
        if let Some(groups) = rotor_groups(elements, i) {
            i += groups.elements().len();
            kernels.push(Kernel::RotorGroup(Box::new(groups)));
            continue;
        }
        if let Some(group) = flat_plate_group(elements, i) {
            i += group.elements.len();
            kernels.push(Kernel::FlatPlateGroup(Box::new(group)));
            continue;
        }
        if let Some(group) = planar_group(elements, i) {
            i += group.elements.len();
            kernels.push(Kernel::PlanarGroup(Box::new(group)));
            continue;
        }
        kernels.push(match &e.model {
            ElementModel::Rotor(b) if fixed_speed_driven(e) => match b.rotor.coefficients() {
                Some(m) => Kernel::CoefficientRotor(CoefficientRotorKernel {
                    model: m.clone(),
                    axis: e.static_pose.rotation.z_axis,
                    position: e.static_pose.position,
                    h_per_speed: e.static_pose.rotation.z_axis * b.rotor.angular_momentum(1.0).z,
                    spin_sign: b.rotor.spin_sign(),
                    speed: b.speed,
                }),
                None => Kernel::General(i),
            },
            _ => Kernel::General(i),
        });
        i += 1;
    }
    group_coefficient_rotors(kernels)
}

/// A rotor on a fixed mount, without states, driven by speed (no thrust demand).
fn fixed_speed_driven(e: &Element) -> bool {
    matches!(&e.model, ElementModel::Rotor(b) if !e.articulated && e.states.is_empty() && b.thrust.is_none())
}

/// Elements `i..i + 4` as a [`RotorFour`], when they are four fixed speed-driven rotors
/// with one fixed-pitch performance model.
fn rotor_four(elements: &[Element], i: usize) -> Option<RotorFour> {
    let four = elements.get(i..i + 4)?;
    let ElementModel::Rotor(first) = &four[0].model else { return None };
    if !first.rotor.is_fixed_pitch_performance() {
        return None;
    }
    let lane = |k: usize| -> Option<RotorLane> {
        let e = &four[k];
        let ElementModel::Rotor(b) = &e.model else { return None };
        (fixed_speed_driven(e) && b.rotor.same_aerodynamics(&first.rotor)).then(|| RotorLane {
            element: i + k,
            h_per_speed: e.static_pose.rotation.z_axis * b.rotor.angular_momentum(1.0).z,
            spin_sign: b.rotor.spin_sign(),
            speed: b.speed,
        })
    };
    Some(RotorFour {
        rotor: first.rotor.clone(),
        lanes: [lane(0)?, lane(1)?, lane(2)?, lane(3)?],
        poses: LanePoses::new(elements, &[i, i + 1, i + 2, i + 3]),
    })
}

/// Up to three consecutive [`RotorFour`]s from element `i` with one aerodynamic model.
fn rotor_groups(elements: &[Element], i: usize) -> Option<RotorGroups> {
    let mut fours = vec![rotor_four(elements, i)?];
    while fours.len() < 3 {
        match rotor_four(elements, i + 4 * fours.len()) {
            Some(f) if f.rotor.same_aerodynamics(&fours[0].rotor) => fours.push(f),
            _ => break,
        }
    }
    let n = fours.len();
    let mut f = fours.into_iter();
    let mut next = || f.next().expect("counted");
    Some(match n {
        1 => RotorGroups::Four(RotorGroupKernel::new([next()])),
        2 => RotorGroups::Eight(RotorGroupKernel::new([next(), next()])),
        _ => RotorGroups::Twelve(RotorGroupKernel::new([next(), next(), next()])),
    })
}

/// Element `e` as a lane of a [`PlanarGroupKernel`]: a fixed wing or control surface.
fn planar_model(e: &Element) -> Option<PlanarModel> {
    if e.articulated || !e.states.is_empty() {
        return None;
    }
    match &e.model {
        ElementModel::Wing(w) => Some(PlanarModel::Wing(w.clone())),
        ElementModel::ControlSurface { surface, effector, gain } => {
            Some(PlanarModel::Surface { surface: surface.clone(), effector: *effector, gain: *gain })
        }
        _ => None,
    }
}

/// Elements `i..i + n` (2 ≤ n ≤ 4, as many as follow) as a [`PlanarGroupKernel`].
fn planar_group(elements: &[Element], i: usize) -> Option<PlanarGroupKernel> {
    let models: Vec<PlanarModel> = elements[i..].iter().take(4).map_while(planar_model).collect();
    if models.len() < 2 {
        return None;
    }
    let n = models.len();
    let index: Vec<usize> = (i..i + n).collect();
    let (area, chord): (Vec<f64>, Vec<f64>) = (0..4)
        .map(|j| match &models[if j < n { j } else { 0 }] {
            PlanarModel::Wing(w) => (w.area_m2(), w.chord_m()),
            PlanarModel::Surface { surface, .. } => (surface.reference_area_m2, surface.chord_m),
        })
        .unzip();
    Some(PlanarGroupKernel {
        poses: LanePoses::new(elements, &index),
        elements: index,
        area: f64x4::from([area[0], area[1], area[2], area[3]]),
        chord: f64x4::from([chord[0], chord[1], chord[2], chord[3]]),
        models,
    })
}

/// Drag area of a fixed flat-plate drag element.
fn flat_plate(e: &Element) -> Option<f64> {
    match &e.model {
        ElementModel::Airframe(AirframeDrag::FlatPlate(m)) if !e.articulated && e.states.is_empty() => Some(m.cds_m2),
        _ => None,
    }
}

/// Elements `i..i + n` (1 ≤ n ≤ 4, as many as follow) as a [`FlatPlateGroupKernel`]: even
/// one plate is cheaper on lanes than through the general path (no pose look-up, no call).
fn flat_plate_group(elements: &[Element], i: usize) -> Option<FlatPlateGroupKernel> {
    let cds: Vec<f64> = elements[i..].iter().take(4).map_while(flat_plate).collect();
    if cds.is_empty() {
        return None;
    }
    let index: Vec<usize> = (i..i + cds.len()).collect();
    let lane = |j: usize| cds[if j < cds.len() { j } else { 0 }];
    Some(FlatPlateGroupKernel {
        poses: LanePoses::new(elements, &index),
        elements: index,
        cds: f64x4::from([lane(0), lane(1), lane(2), lane(3)]),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::description::parse;
    use crate::model::{ActuatorMode, Aircraft};

    fn kernels(name: &str) -> Vec<Kernel> {
        let path = format!("{}/../../aircraft/{name}.toml", env!("CARGO_MANIFEST_DIR"));
        let text = std::fs::read_to_string(&path).expect("aircraft file");
        let ac = Aircraft::build(&parse(&text, &path, &[]).expect("valid"), ActuatorMode::Internal).expect("builds");
        ac.kernels
    }

    #[test]
    fn example_aircraft_get_their_kernels() {
        let count = |k: &[Kernel]| {
            let c: usize = k
                .iter()
                .map(|k| match k {
                    Kernel::CoefficientRotor(_) => 1,
                    Kernel::CoefficientGroup(g) => g.rotors.len(),
                    _ => 0,
                })
                .sum();
            let g: Vec<usize> = k
                .iter()
                .filter_map(|k| match k {
                    Kernel::RotorGroup(g) => Some(g.elements().len()),
                    _ => None,
                })
                .collect();
            (c, g)
        };
        // Four k_T Ω² rotors; twelve identical performance-model lift rotors in one kernel
        // (three fours), in element order.
        assert_eq!(count(&kernels("quadrotor")), (4, vec![]));
        assert_eq!(count(&kernels("lift_cruise")), (0, vec![12]));
        let lift = kernels("lift_cruise")
            .iter()
            .find_map(|k| match k {
                Kernel::RotorGroup(g) => Some(g.elements().to_vec()),
                _ => None,
            })
            .expect("rotor kernel");
        assert!(lift.windows(2).all(|w| w[1] == w[0] + 1));
        // Ten consecutive wings and control surfaces: lanes 4 + 4 + 2.
        let planar: Vec<usize> = kernels("lift_cruise")
            .iter()
            .filter_map(|k| match k {
                Kernel::PlanarGroup(g) => Some(g.elements.len()),
                _ => None,
            })
            .collect();
        assert_eq!(planar, [4, 4, 2]);
    }
}

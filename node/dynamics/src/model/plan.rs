//! The element loop of the RK4 path, prepared at build time: one entry per element with a
//! load model, in element order, either the general evaluation or a specialised kernel for
//! an element whose pose never changes and whose model has a closed form.
//!
//! A kernel repeats the general path's arithmetic in the same order with the constants
//! (shaft axis, position, angular momentum per unit speed) read once here instead of per
//! evaluation, so the two give bit-identical derivatives (tests/derivative_paths.rs).

use glam::DVec3;

use super::{Element, ElementModel};
use crate::rotor::coefficient::PreparedCoefficients;

/// One element of the RK4 element loop.
#[derive(Clone, Debug)]
pub(crate) enum Kernel {
    /// Element `i` through the general path (any model, any pose).
    General(usize),
    /// A k_T Ω² rotor on a fixed mount, speed-driven (no thrust demand, no states).
    CoefficientRotor(CoefficientRotorKernel),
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

/// The kernels of `elements` (elements without a load model are left out).
pub(crate) fn plan(elements: &[Element]) -> Vec<Kernel> {
    elements
        .iter()
        .enumerate()
        .filter(|(_, e)| !matches!(e.model, ElementModel::None))
        .map(|(i, e)| match &e.model {
            ElementModel::Rotor(b) if !e.articulated && e.states.is_empty() && b.thrust.is_none() => {
                match b.rotor.coefficients() {
                    Some(m) => Kernel::CoefficientRotor(CoefficientRotorKernel {
                        model: m.clone(),
                        axis: e.static_pose.rotation.z_axis,
                        position: e.static_pose.position,
                        h_per_speed: e.static_pose.rotation.z_axis * b.rotor.angular_momentum(1.0).z,
                        spin_sign: b.rotor.spin_sign(),
                        speed: b.speed,
                    }),
                    None => Kernel::General(i),
                }
            }
            _ => Kernel::General(i),
        })
        .collect()
}

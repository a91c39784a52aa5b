//! The state derivative `f(x, u)`: element loads summed at the CG, 6-DoF rigid-body
//! equations, actuator dynamics. A pure function of its arguments.
//!
//! Rigid body (e.g. Stevens, Lewis & Johnson, *Aircraft Control and Simulation*, 3rd ed.,
//! eqs. 1.7-18..21), FRD body axes at the CG, NED earth axes (flat, non-rotating earth):
//!   ṗ = R(q)·v,   v̇ = F/m + Rᵀ·g − ω×v,   q̇ = ½·q⊗(0, ω),
//!   I·ω̇ = M − ω×(I·ω + h) − ḣ,
//! where h is the angular momentum of the spinning rotors (gyroscopic coupling) and ḣ its
//! rate from rotor acceleration (known only when the actuators run inside the engine).
//! F and M include the gear's contact loads when the environment has a ground plane
//! ([`crate::ground`]); with `[mass] follow_articulation` the CG moves with the tilting
//! masses and the equations take the offset-CG form of [`crate::model::moving_mass`].

use glam::{DMat3, DVec3};
use wide::f64x4;

use crate::aero::slipstream;
use crate::atmosphere::{AirState, Atmosphere, G0};
use crate::ground::effect::{self, RotorGround};
use crate::ground::{contact, GearContact, GroundEffect, GroundPlane};
use crate::loads::{ElementFlow, Wrench};
use crate::model::plan::{ActuatorLanes, Kernel, RotorGroups};
use crate::model::Pose;
use crate::model::{ActuatorMode, Aircraft, Effector, ElementModel, RotorBinding, SlipstreamWing};
use crate::rotor::{FlowUse, RotorOperating, RotorOutput};
use crate::state::{RigidBody, ACTUATORS, OMEGA, POS, QUAT, RIGID_STATES, VEL};

mod frame;
mod groups;
use frame::{Frame, WrenchSum};
use groups::*;

/// What surrounds the aircraft.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Environment {
    /// The ISA atmosphere (density, temperature) by altitude.
    pub atmosphere: Atmosphere,
    /// Steady wind, NED, m/s (the velocity of the air mass).
    pub wind_ned: DVec3,
    /// Gravitational acceleration, m/s² (default standard gravity, 9.80665).
    pub gravity: f64,
    /// The ground plane the gear rests on and the rotors feel ([`crate::ground`]); `None`
    /// (the default): free air, no contact and no ground effect.
    pub ground: Option<GroundPlane>,
}

impl Default for Environment {
    fn default() -> Self {
        Self { atmosphere: Atmosphere::default(), wind_ned: DVec3::ZERO, gravity: G0, ground: None }
    }
}

/// Everything one evaluation computes besides the derivative.
#[derive(Clone, Debug, PartialEq)]
pub struct Diagnostics {
    /// Wrench of each element, body axes, about the CG (element order).
    pub elements: Vec<Wrench>,
    /// Output of each rotor ([`Aircraft::rotors`] order), in rotor axes.
    pub rotors: Vec<RotorOutput>,
    /// Sum of all element wrenches, gyroscopic moments and ground contacts, body axes,
    /// about the CG (the zero-tilt CG when the mass follows articulation).
    pub total: Wrench,
    /// The air at the aircraft’s altitude.
    pub air: AirState,
    /// Velocity of the CG relative to the air, body axes.
    pub airspeed_body: glam::DVec3,
    /// Aerodynamic, propulsive and ground-contact force over mass (what an accelerometer
    /// reads), body axes.
    pub specific_force: glam::DVec3,
    /// What each gear feels ([`Aircraft::gear`] order); zero without a ground plane.
    pub contacts: Vec<GearContact>,
    /// The ground-contact wrench (included in `total`), body axes, about the CG.
    pub contact_total: Wrench,
    /// Offset of the CG from its zero-tilt position (the state's reference point), body
    /// axes, m: zero unless the mass follows articulation ([`crate::model::moving_mass`]).
    pub cg_offset_body: DVec3,
}

impl Diagnostics {
    /// Zeroed diagnostics sized for the aircraft’s rotors.
    pub fn new(ac: &Aircraft) -> Self {
        Self {
            elements: vec![Wrench::ZERO; ac.elements.len()],
            rotors: vec![RotorOutput::ZERO; ac.rotors.len()],
            total: Wrench::ZERO,
            air: AirState::sea_level(),
            airspeed_body: DVec3::ZERO,
            specific_force: DVec3::ZERO,
            contacts: vec![GearContact::default(); ac.gear.len()],
            contact_total: Wrench::ZERO,
            cg_offset_body: DVec3::ZERO,
        }
    }

    /// Total rotor power, W.
    pub fn total_power(&self) -> f64 {
        self.rotors.iter().map(|r| r.power_w).sum()
    }
}

/// `dx = f(x, u)`. `u` holds effector commands (internal actuators) or achieved values
/// (external), SI, in the aircraft's effector order.
pub fn state_derivative(ac: &Aircraft, x: &[f64], u: &[f64], env: &Environment, dx: &mut [f64]) {
    evaluate_inner::<false>(ac, x, u, env, dx, None);
}

/// [`state_derivative`] that also fills `diag`.
pub fn evaluate(ac: &Aircraft, x: &[f64], u: &[f64], env: &Environment, dx: &mut [f64], diag: &mut Diagnostics) {
    evaluate_inner::<true>(ac, x, u, env, dx, Some(diag));
}

/// Actuator derivative x' = clamp((clamp(u) − x)·(1/τ), ±rate).
fn actuator_rate(e: &Effector, state: f64, command: f64) -> f64 {
    let target = e.clamp(command);
    ((target - state) * e.actuator.inv_time_constant_per_s).clamp(-e.actuator.rate_limit, e.actuator.rate_limit)
}

/// [`actuator_rate`] of four effectors: `f64::clamp` (x < min → min, then x > max → max)
/// by selects, lane for lane the same operations.
#[inline(always)]
fn actuator_rate_x4(a: &ActuatorLanes, state: &[f64], command: &[f64]) -> [f64; 4] {
    let clamp = |x: f64x4, min: f64x4, max: f64x4| {
        let x = x.simd_lt(min).select(min, x);
        x.simd_gt(max).select(max, x)
    };
    let (state, command) =
        (f64x4::new([state[0], state[1], state[2], state[3]]), f64x4::new([command[0], command[1], command[2], command[3]]));
    let target = clamp(command, a.min, a.max);
    clamp((target - state) * a.inv_time_constant, -a.rate_limit, a.rate_limit).to_array()
}

#[inline(always)]
fn evaluate_inner<const DIAG: bool>(
    ac: &Aircraft,
    x: &[f64],
    u: &[f64],
    env: &Environment,
    dx: &mut [f64],
    diag: Option<&mut Diagnostics>,
) {
    let n_eff = ac.effectors.len();
    let start = ac.element_state_start();
    let n_states = ac.n_states();
    let (dx_head, dx_elements) = dx.split_at_mut(start);
    let (dx_rigid, dx_actuators) = dx_head.split_at_mut(RIGID_STATES);
    let elements = (ac.n_element_states > 0).then(|| (&x[start..n_states], &mut dx_elements[..n_states - start]));
    match ac.actuator_mode {
        ActuatorMode::Internal => {
            let achieved = &x[ACTUATORS..ACTUATORS + n_eff];
            let whole = 4 * ac.actuator_lanes.len();
            let fours = achieved.chunks_exact(4).zip(u[..n_eff].chunks_exact(4)).zip(dx_actuators.chunks_exact_mut(4));
            for (lanes, ((state, command), rate)) in ac.actuator_lanes.iter().zip(fours) {
                rate.copy_from_slice(&actuator_rate_x4(lanes, state, command));
            }
            for i in whole..n_eff {
                dx_actuators[i] = actuator_rate(&ac.effectors[i], achieved[i], u[i]);
            }
            derivative_core::<DIAG>(ac, x, achieved, Some(&dx_actuators[..n_eff]), env, dx_rigid, elements, diag);
        }
        ActuatorMode::External => derivative_core::<DIAG>(ac, x, u, None, env, dx_rigid, elements, diag),
    }
}

/// The rigid-body part of f for given achieved effector values and (optionally) their rates.
///
/// Element states (Pitt–Peters inflow) are read from `x` when it is a full state
/// ([`Aircraft::n_states`] long); a shorter `x` (e.g. the 13 rigid-body states) puts every
/// element state at its steady value for this state and these effectors (quasi-static
/// inflow, what trim uses). Their derivatives are not returned here: see
/// [`state_derivative`].
pub fn rigid_derivative(
    ac: &Aircraft,
    x: &[f64],
    effectors: &[f64],
    effector_rates: Option<&[f64]>,
    env: &Environment,
    dx: &mut [f64],
    diag: Option<&mut Diagnostics>,
) {
    let mut scratch = [0.0; 64];
    let n = ac.n_element_states;
    let elements = if n > 0 && x.len() >= ac.n_states() && n <= scratch.len() {
        Some((&x[ac.element_state_start()..ac.n_states()], &mut scratch[..n]))
    } else {
        None
    };
    match diag {
        Some(d) => derivative_core::<true>(ac, x, effectors, effector_rates, env, dx, elements, Some(d)),
        None => derivative_core::<false>(ac, x, effectors, effector_rates, env, dx, elements, None),
    }
}

/// Steady values of every element state (rates zero) at the rigid-body state `x` (its first
/// 13 entries) and achieved effector values `effectors`; `out` has
/// [`Aircraft::n_element_states`] entries. Trim fills its state vector with these.
pub fn steady_element_states(ac: &Aircraft, x: &[f64], effectors: &[f64], env: &Environment, out: &mut [f64]) {
    let rb = RigidBody::read(x);
    let r_bn = DMat3::from_quat(rb.attitude).transpose();
    let omega = rb.rates_body;
    let air = env.atmosphere.at(-rb.position_ned.z);
    let v_air = rb.velocity_body - r_bn * env.wind_ned;
    for (i, element) in ac.elements.iter().enumerate() {
        let ElementModel::Rotor(b) = &element.model else { continue };
        if element.states.is_empty() {
            continue;
        }
        let pose = ac.pose(i, effectors);
        let r_be = pose.rotation;
        let flow = ElementFlow {
            velocity: to_element(&r_be, v_air + omega.cross(pose.position)),
            angular_velocity: to_element(&r_be, omega),
            air,
        };
        b.rotor.steady_states(&flow, &operating(b, effectors), &mut out[element.states.clone()]);
    }
}

/// The element loop and the rigid-body equations. `DIAG` = false is the RK4 path: the
/// compiler drops everything only [`Diagnostics`] reads (rotor power and induced velocity
/// of the coefficient model, per-element wrenches), so `diag` must be `None` then.
///
/// Per element only what its model reads is built (a k_T Ω² rotor reads the density, a
/// wing the x-z airspeed), and a model whose local wrench has a known shape (an axial
/// rotor: thrust and torque along the shaft) is turned into body axes along that shape
/// instead of by two full 3×3 products: the same sums without the terms multiplied by
/// zero, so the results agree with the general transform to round-off (bit-identical
/// except for the sign of zero).
#[allow(clippy::too_many_arguments)]
fn derivative_core<const DIAG: bool>(
    ac: &Aircraft,
    x: &[f64],
    effectors: &[f64],
    effector_rates: Option<&[f64]>,
    env: &Environment,
    dx: &mut [f64],
    mut element_states: Option<(&[f64], &mut [f64])>,
    mut diag: Option<&mut Diagnostics>,
) {
    let rb = RigidBody::read(x);
    let r_nb = DMat3::from_quat(rb.attitude);
    let r_bn = r_nb.transpose();
    let omega = rb.rates_body;
    let air = env.atmosphere.at(-rb.position_ned.z);
    let v_air = rb.velocity_body - r_bn * env.wind_ned;

    let mut total = WrenchSum::ZERO;
    let mut frame = Frame {
        v_air,
        omega,
        flow: ElementFlow { velocity: DVec3::ZERO, angular_velocity: DVec3::ZERO, air },
        ground_effect: Vec::new(),
        rotor_thrust: Vec::new(),
    };
    // Near a ground plane the rotors' thrust is scaled per rotor (crate::ground::effect),
    // which the fused kernels do not do: the general path then, element by element.
    let ground_effect = match env.ground {
        Some(g) if g.effect != GroundEffect::None && !ac.rotors.is_empty() => {
            ground_effect_terms(ac, &rb, &r_nb, effectors, g, &mut frame.ground_effect);
            true
        }
        _ => false,
    };
    // A wing in slipstreams needs its rotors' thrust first: it is evaluated after the
    // other elements (crate::aero::slipstream), through the general path.
    let slipstream = !ac.slipstream_wings.is_empty();
    if slipstream {
        frame.rotor_thrust = vec![0.0; ac.rotors.len()];
    }
    if DIAG || ground_effect || slipstream {
        for i in 0..ac.elements.len() {
            if matches!(ac.elements[i].model, ElementModel::None) || (slipstream && ac.slipstream_wings.iter().any(|s| s.element == i)) {
                continue;
            }
            let w = element_wrench::<DIAG>(ac, i, effectors, effector_rates, &mut frame, &mut element_states, &mut diag);
            total.add(w);
            if let Some(d) = diag.as_deref_mut() {
                d.elements[i] = w;
            }
        }
        for s in &ac.slipstream_wings {
            let w = slipstream_wing_wrench(ac, s, effectors, &mut frame);
            total.add(w);
            if let Some(d) = diag.as_deref_mut() {
                d.elements[s.element] = w;
            }
        }
    } else {
        // The same elements in the same order (so the same sums), through the kernels; a
        // group with a lane off its hot path runs its elements through the general path.
        for kernel in &ac.kernels {
            let fallback = match kernel {
                Kernel::General(i) => {
                    total.add(element_wrench::<DIAG>(ac, *i, effectors, effector_rates, &mut frame, &mut element_states, &mut diag));
                    None
                }
                Kernel::CoefficientRotor(k) => {
                    total.add(coefficient_rotor(k, effectors, effector_rates, &frame));
                    None
                }
                Kernel::CoefficientGroup(g) => {
                    coefficient_group(g, effectors, effector_rates, &frame, &mut total);
                    None
                }
                Kernel::FlatPlateGroup(g) => {
                    flat_plate_group(g, &frame, &mut total);
                    None
                }
                Kernel::PlanarGroup(g) => (!planar_group(g, effectors, &frame, &mut total)).then_some(&g.elements[..]),
                Kernel::RotorGroup(g) => {
                    let done = match &**g {
                        RotorGroups::Four(k) => rotor_group(k, effectors, effector_rates, &frame, &mut total),
                        RotorGroups::Eight(k) => rotor_group(k, effectors, effector_rates, &frame, &mut total),
                        RotorGroups::Twelve(k) => rotor_group(k, effectors, effector_rates, &frame, &mut total),
                    };
                    (!done).then(|| g.elements())
                }
            };
            if let Some(elements) = fallback {
                for &i in elements {
                    total
                        .add(cold(|| element_wrench::<DIAG>(ac, i, effectors, effector_rates, &mut frame, &mut element_states, &mut diag)));
                }
            }
        }
    }

    let mut total = total.wrench();
    if let Some(g) = env.ground.filter(|_| !ac.gear.is_empty()) {
        let contacts = diag.as_deref_mut().map(|d| &mut d.contacts[..]);
        let w = contact::gear_wrench(&ac.gear, g.z_ned(), rb.position_ned, &r_nb, rb.velocity_body, omega, contacts);
        total += w;
        if let Some(d) = diag.as_deref_mut() {
            d.contact_total = w;
        }
    }
    let inv_m = ac.inv_mass_per_kg;
    let gravity_body = r_bn * DVec3::new(0.0, 0.0, env.gravity);
    let p_dot = r_nb * rb.velocity_body;
    let (v_dot, omega_dot) = if ac.moving_masses.is_empty() {
        let v_dot = total.force * inv_m + gravity_body - omega.cross(rb.velocity_body);
        (v_dot, ac.inertia_inv * (total.moment - omega.cross(ac.inertia * omega)))
    } else {
        // The CG moved by c with the articulated masses: Euler about it, the acceleration of
        // the reference point from the CG's (crate::model::moving_mass).
        let (c, inertia_c, inertia_c_inv) = ac.moved_mass_properties(effectors);
        let omega_dot = inertia_c_inv * (total.moment - c.cross(total.force) - omega.cross(inertia_c * omega));
        let v_dot = total.force * inv_m + gravity_body - omega.cross(rb.velocity_body) - omega.cross(omega.cross(c)) + c.cross(omega_dot);
        if let Some(d) = diag.as_deref_mut() {
            d.cg_offset_body = c;
        }
        (v_dot, omega_dot)
    };
    let q = rb.attitude;
    // q̇ = ½ q ⊗ (0, ω), scalar first.
    let (w, qx, qy, qz) = (q.w, q.x, q.y, q.z);
    let q_dot = [
        0.5 * (-qx * omega.x - qy * omega.y - qz * omega.z),
        0.5 * (w * omega.x + qy * omega.z - qz * omega.y),
        0.5 * (w * omega.y + qz * omega.x - qx * omega.z),
        0.5 * (w * omega.z + qx * omega.y - qy * omega.x),
    ];
    dx[POS..POS + 3].copy_from_slice(&p_dot.to_array());
    dx[VEL..VEL + 3].copy_from_slice(&v_dot.to_array());
    dx[QUAT..QUAT + 4].copy_from_slice(&q_dot);
    dx[OMEGA..OMEGA + 3].copy_from_slice(&omega_dot.to_array());

    if let Some(d) = diag {
        d.total = total;
        d.air = air;
        d.airspeed_body = v_air;
        d.specific_force = total.force * inv_m;
    }
}

/// Wrench of a wing panel partly in rotor slipstreams (body axes, about the CG): the area-
/// weighted loads in the free stream and in the free stream plus the rotors' wash
/// (crate::aero::slipstream), from the rotors' thrust of this evaluation.
fn slipstream_wing_wrench(ac: &Aircraft, s: &SlipstreamWing, effectors: &[f64], frame: &mut Frame) -> Wrench {
    let ElementModel::Wing(wing) = &ac.elements[s.element].model else { return Wrench::ZERO };
    let pose = ac.pose(s.element, effectors);
    let v_body = frame.v_air + frame.omega.cross(pose.position);
    let wash = slipstream::wash(ac, s, effectors, pose.position, frame.v_air, frame.omega, &frame.rotor_thrust, frame.flow.air.density);
    let r_be = &pose.rotation;
    frame.flow.velocity = to_element(r_be, v_body);
    let free = planar_wrench(&pose, wing.loads(&frame.flow));
    frame.flow.velocity = to_element(r_be, v_body - wash);
    let washed = planar_wrench(&pose, wing.loads(&frame.flow));
    let f = s.immersed_fraction;
    Wrench::new(free.force * (1.0 - f) + washed.force * f, free.moment * (1.0 - f) + washed.moment * f)
}

/// Wrench of element `i` (body axes, about the CG) through the general path.
#[inline(always)]
fn element_wrench<const DIAG: bool>(
    ac: &Aircraft,
    i: usize,
    effectors: &[f64],
    effector_rates: Option<&[f64]>,
    frame: &mut Frame,
    element_states: &mut Option<(&[f64], &mut [f64])>,
    diag: &mut Option<&mut Diagnostics>,
) -> Wrench {
    let (v_air, omega) = (frame.v_air, frame.omega);
    let element = &ac.elements[i];
    let mut scratch = None;
    let pose = ac.pose_ref(i, effectors, &mut scratch);
    let r_be = &pose.rotation;
    // Velocity of the element origin relative to the air, body axes.
    let v_body = v_air + omega.cross(pose.position);
    let ground_effect = &frame.ground_effect;
    let rotor_thrust = &mut frame.rotor_thrust;
    let flow = &mut frame.flow;
    match &element.model {
        ElementModel::None => Wrench::ZERO,
        ElementModel::Airframe(m) => {
            flow.velocity = to_element(r_be, v_body);
            general_wrench(pose, m.loads(flow), DVec3::ZERO)
        }
        ElementModel::Wing(wing) => {
            flow.velocity = to_element(r_be, v_body);
            planar_wrench(pose, wing.loads(flow))
        }
        ElementModel::ControlSurface { surface, effector, gain } => {
            flow.velocity = to_element(r_be, v_body);
            planar_wrench(pose, surface.loads(flow, gain * effectors[*effector]))
        }
        ElementModel::Rotor(b) => {
            let full;
            let flow: &ElementFlow = match b.rotor.flow_use() {
                FlowUse::Density => {
                    flow.velocity = DVec3::ZERO;
                    flow
                }
                FlowUse::Velocity => {
                    flow.velocity = to_element(r_be, v_body);
                    flow
                }
                FlowUse::Full => {
                    full = ElementFlow { velocity: to_element(r_be, v_body), angular_velocity: to_element(r_be, omega), air: flow.air };
                    &full
                }
            };
            let op = operating(b, effectors);
            let out = match element_states.as_mut() {
                Some((xs, dxs)) if !element.states.is_empty() => {
                    let r = element.states.clone();
                    b.rotor.evaluate_with_states(flow, &op, Some(&xs[r.clone()]), Some(&mut dxs[r]))
                }
                _ => b.rotor.evaluate_for::<DIAG>(flow, &op),
            };
            let mut out = out;
            if let Some(g) = ground_effect.get(b.rotor_index).filter(|g| g.term != 0.0) {
                // T_IGE/T_OGE at equal power: the thrust (and in-plane force) scaled, the
                // torque kept; v_i the hover value √(T/2ρA).
                let v = to_element(r_be, v_body);
                let vi2 = out.thrust_n.abs() / (2.0 * flow.air.density * b.rotor.disc_area_m2());
                let k = effect::ratio(g.term, v.x * v.x + v.y * v.y, vi2);
                out.thrust_n *= k;
                out.wrench.force *= k;
            }
            if let Some(t) = rotor_thrust.get_mut(b.rotor_index) {
                *t = out.thrust_n;
            }
            // Gyroscopic coupling −ω×h and the reaction to rotor acceleration −ḣ; h lies
            // along the shaft, so one body-axis vector per unit speed serves both.
            let h_per_speed = r_be.z_axis * b.rotor.angular_momentum(1.0).z;
            let mut m = -omega.cross(h_per_speed * out.speed_rad_s);
            if let (Some(rates), Some(s)) = (effector_rates, b.speed) {
                m -= h_per_speed * rates[s];
            }
            let w = if b.rotor.is_axial() {
                // Thrust and torque along the shaft (rotor z): one column of the rotation.
                let force = r_be.z_axis * out.wrench.force.z;
                Wrench::new(force, m + (r_be.z_axis * out.wrench.moment.z + pose.position.cross(force)))
            } else {
                general_wrench(pose, out.wrench, m)
            };
            if DIAG {
                if let Some(d) = diag.as_deref_mut() {
                    d.rotors[b.rotor_index] = out;
                }
            }
            w
        }
    }
}

/// An element-axes wrench about the element origin, plus `extra_moment` (body axes), as a
/// body-axes wrench about the CG.
#[inline(always)]
fn general_wrench(pose: &Pose, local: Wrench, extra_moment: DVec3) -> Wrench {
    let force = pose.rotation * local.force;
    Wrench::new(force, extra_moment + (pose.rotation * local.moment + pose.position.cross(force)))
}

/// [`general_wrench`] for a wing-like wrench: force in the element x-z plane, moment about
/// element y (the shape of `lift_drag_moment`; its other components are zero).
#[inline(always)]
fn planar_wrench(pose: &Pose, local: Wrench) -> Wrench {
    let r = &pose.rotation;
    debug_assert!(local.force.y == 0.0 && local.moment.x == 0.0 && local.moment.z == 0.0);
    let force = r.x_axis * local.force.x + r.z_axis * local.force.z;
    Wrench::new(force, DVec3::ZERO + (r.y_axis * local.moment.y + pose.position.cross(force)))
}

/// Body-axis vector into element axes: Rᵀ·v without forming the transpose.
#[inline]
fn to_element(r_be: &DMat3, v: DVec3) -> DVec3 {
    DVec3::new(r_be.x_axis.dot(v), r_be.y_axis.dot(v), r_be.z_axis.dot(v))
}

#[inline(always)]
fn operating(b: &RotorBinding, effectors: &[f64]) -> RotorOperating {
    RotorOperating {
        speed_rad_s: b.speed.map_or(0.0, |i| effectors[i]),
        collective_rad: b.pitch.map_or(0.0, |i| effectors[i]),
        thrust_demand_n: b.thrust.map_or(f64::NAN, |i| effectors[i]),
        cyclic_cos_rad: b.cyclic_cos.map_or(0.0, |i| effectors[i]),
        cyclic_sin_rad: b.cyclic_sin.map_or(0.0, |i| effectors[i]),
    }
}

/// The rotors' ground-effect hover terms over the plane `g` at this state (the formulas:
/// [`crate::ground::effect`]).
fn ground_effect_terms(
    ac: &Aircraft,
    rb: &RigidBody,
    r_nb: &DMat3,
    effectors: &[f64],
    g: crate::ground::GroundPlane,
    out: &mut Vec<RotorGround>,
) {
    let hubs: Vec<effect::Hub> = ac
        .rotors
        .iter()
        .map(|&i| {
            let pose = ac.pose(i, effectors);
            let radius_m = match &ac.elements[i].model {
                ElementModel::Rotor(b) => b.rotor.radius_m(),
                _ => 0.0,
            };
            let up = (*r_nb * pose.rotation.z_axis).z.max(0.0);
            effect::Hub { position_ned: rb.position_ned + *r_nb * pose.position, radius_m, up }
        })
        .collect();
    effect::rotor_terms(g.effect, &hubs, g.z_ned(), out);
}

//! The simulation handle: one aircraft in flight, stepped by a fixed dt with the commands
//! held between steps (zero-order hold), read through typed views.

use vtol_dynamics::simulation::{EffectorHealth, Simulation};

use crate::aircraft::VtolAircraft;
use crate::boundary::{call, exact_length, fill, get, get_mut, put, values, values_mut, Failure, VtolStatus};
use crate::views::{VtolAccelerations, VtolAirData, VtolFlightCondition, VtolRigidBody, VtolRotorLoad, VtolWrench};

/// One aircraft in flight. Opaque: made by [`vtol_simulation_new`] or
/// [`vtol_simulation_clone`], freed by [`vtol_simulation_free`].
pub struct VtolSimulation {
    sim: Simulation,
}

/// The health of an effector (`vtol_dynamics::simulation::EffectorHealth`).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VtolEffectorHealth {
    /// Follows its command.
    Healthy = 0,
    /// Gives nothing: a rotor goes to its minimum speed or thrust (zero when in range), any
    /// other effector stays where it was.
    Failed = 1,
    /// Frozen where it is.
    Stuck = 2,
}

/// # Safety
/// `p` is null or a live simulation handle used by this call alone.
unsafe fn sim_mut<'a>(p: *mut VtolSimulation) -> Result<&'a mut Simulation, Failure> {
    // SAFETY: forwarded contract.
    Ok(&mut unsafe { get_mut(p, "simulation") }?.sim)
}

/// # Safety
/// `p` is null or a live simulation handle not written during this call.
unsafe fn sim_ref<'a>(p: *const VtolSimulation) -> Result<&'a Simulation, Failure> {
    // SAFETY: forwarded contract.
    Ok(&unsafe { get(p, "simulation") }?.sim)
}

/// A simulation of `aircraft` with step `dt_s` seconds into `*out`: at rest and level at the
/// file's envelope altitude, every effector at its reference. The simulation keeps its own
/// copy of the aircraft. `InvalidArgument` for a dt that is not positive and finite or too
/// large for the fastest actuator.
///
/// # Safety
/// `aircraft` is a live handle; `out` points to writable storage for a pointer.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_new(aircraft: *const VtolAircraft, dt_s: f64, out: *mut *mut VtolSimulation) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let ac = unsafe { get(aircraft, "aircraft") }?;
        // SAFETY: the function's contract; checked before the simulation is made.
        unsafe { get_mut(out, "out") }?;
        let sim = Simulation::new(ac.aircraft.clone(), dt_s)?;
        let handle = Box::into_raw(Box::new(VtolSimulation { sim }));
        // SAFETY: the function's contract (checked non-null above).
        unsafe { put(out, handle, "out") }
    })
}

/// An independent copy of `simulation` (state, clock, commands, health, wind) into `*out`:
/// for rollback (an FMU's saved state) or for branching what-if runs.
///
/// # Safety
/// `simulation` is a live handle; `out` points to writable storage for a pointer.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_clone(simulation: *const VtolSimulation, out: *mut *mut VtolSimulation) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let sim = unsafe { sim_ref(simulation) }?.clone();
        // SAFETY: the function's contract.
        unsafe { get_mut(out, "out") }?;
        let handle = Box::into_raw(Box::new(VtolSimulation { sim }));
        // SAFETY: the function's contract (checked non-null above).
        unsafe { put(out, handle, "out") }
    })
}

/// Copies everything of `source` into `target` (two simulations of the same aircraft):
/// restores a state saved with [`vtol_simulation_clone`].
///
/// # Safety
/// Both are live handles, distinct, not used by another thread during the call.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_copy_from(target: *mut VtolSimulation, source: *const VtolSimulation) -> VtolStatus {
    call(|| {
        if std::ptr::eq(target, source) {
            return Ok(());
        }
        // SAFETY: the function's contract: distinct live handles.
        let (t, s) = unsafe { (sim_mut(target)?, sim_ref(source)?) };
        if t.aircraft().hash != s.aircraft().hash {
            return Err(Failure::new(VtolStatus::InvalidArgument, "the two simulations are of different aircraft"));
        }
        t.clone_from(s);
        Ok(())
    })
}

/// Frees a simulation (null is allowed and does nothing).
///
/// # Safety
/// `simulation` is null or a handle from `vtol_simulation_new`/`_clone` not freed before.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_free(simulation: *mut VtolSimulation) {
    if !simulation.is_null() {
        // SAFETY: a pointer from Box::into_raw, freed once by the contract.
        drop(unsafe { Box::from_raw(simulation) });
    }
}

/// Trims at `*condition` in the current wind and makes the trim point the state, the held
/// commands and the point [`vtol_simulation_reset`] returns to. On `Trim` the state is
/// unchanged.
///
/// # Safety
/// `simulation` is a live handle; `condition` points to a `VtolFlightCondition`.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_trim(simulation: *mut VtolSimulation, condition: *const VtolFlightCondition) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let (sim, c) = unsafe { (sim_mut(simulation)?, *get(condition, "condition")?) };
        sim.trim(&c.into())?;
        Ok(())
    })
}

/// The length of the full state vector (rigid body 13, then actuator and element states)
/// into `*len`.
///
/// # Safety
/// `simulation` is a live handle; `len` points to a writable `size_t`.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_state_length(simulation: *const VtolSimulation, len: *mut usize) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let sim = unsafe { sim_ref(simulation) }?;
        // SAFETY: the function's contract.
        unsafe { put(len, sim.state().len(), "len") }
    })
}

/// The full state vector into `out` of `len` entries (exactly the state length).
///
/// # Safety
/// `simulation` is a live handle; `out` points to `len` writable doubles.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_state(simulation: *const VtolSimulation, out: *mut f64, len: usize) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let (sim, out) = unsafe { (sim_ref(simulation)?, values_mut(out, len, "out")?) };
        exact_length("out", len, sim.state().len())?;
        out.copy_from_slice(sim.state());
        Ok(())
    })
}

/// Starts from a given full `state` (`state_len` = the state length) with `commands` held
/// (`command_len` = the effector count, SI): finite, unit quaternion. It becomes the point
/// [`vtol_simulation_reset`] returns to.
///
/// # Safety
/// `simulation` is a live handle; `state` and `commands` point to that many doubles.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_set_state(
    simulation: *mut VtolSimulation,
    state: *const f64,
    state_len: usize,
    commands: *const f64,
    command_len: usize,
) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let (sim, x, u) = unsafe { (sim_mut(simulation)?, values(state, state_len, "state")?, values(commands, command_len, "commands")?) };
        sim.set_state(x, u)?;
        Ok(())
    })
}

/// Holds `commands` (`len` = the effector count, SI, effector order) from the next step on.
/// Every value must be finite; the engine clamps to the limits.
///
/// # Safety
/// `simulation` is a live handle; `commands` points to `len` doubles.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_set_commands(simulation: *mut VtolSimulation, commands: *const f64, len: usize) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let (sim, u) = unsafe { (sim_mut(simulation)?, values(commands, len, "commands")?) };
        sim.set_commands(u)?;
        Ok(())
    })
}

/// Holds `value` (SI, finite) for effector `index` from the next step on.
///
/// # Safety
/// `simulation` is a live handle.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_set_command(simulation: *mut VtolSimulation, index: usize, value: f64) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let sim = unsafe { sim_mut(simulation) }?;
        sim.set_command(index, value)?;
        Ok(())
    })
}

/// The commands held (SI) into `out` of `len` entries (the effector count).
///
/// # Safety
/// `simulation` is a live handle; `out` points to `len` writable doubles.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_commands(simulation: *const VtolSimulation, out: *mut f64, len: usize) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let (sim, out) = unsafe { (sim_ref(simulation)?, values_mut(out, len, "out")?) };
        exact_length("out", len, sim.commands().len())?;
        out.copy_from_slice(sim.commands());
        Ok(())
    })
}

/// Where each effector is (its actuator state, or the applied command when the host runs
/// the actuators), SI, into `out` of `len` entries (the effector count).
///
/// # Safety
/// `simulation` is a live handle; `out` points to `len` writable doubles.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_effector_states(simulation: *const VtolSimulation, out: *mut f64, len: usize) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let (sim, out) = unsafe { (sim_ref(simulation)?, values_mut(out, len, "out")?) };
        let states = sim.effector_states();
        exact_length("out", len, states.len())?;
        out.copy_from_slice(states);
        Ok(())
    })
}

/// A steady wind, NED components of the air-mass velocity, m/s (finite).
///
/// # Safety
/// `simulation` is a live handle.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_set_wind_ned(
    simulation: *mut VtolSimulation,
    north_m_s: f64,
    east_m_s: f64,
    down_m_s: f64,
) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let sim = unsafe { sim_mut(simulation) }?;
        sim.set_wind_ned([north_m_s, east_m_s, down_m_s])?;
        Ok(())
    })
}

/// Sets the health of effector `index` from the next step on. With `has_value` the effector
/// is held at `value` (SI, within its limits); without, a failed rotor goes to its idle
/// value and anything else stays where it is. `Healthy` clears a failure.
///
/// # Safety
/// `simulation` is a live handle.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_set_effector_health(
    simulation: *mut VtolSimulation,
    index: usize,
    health: VtolEffectorHealth,
    has_value: bool,
    value: f64,
) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let sim = unsafe { sim_mut(simulation) }?;
        let health = match health {
            VtolEffectorHealth::Healthy => EffectorHealth::Healthy,
            VtolEffectorHealth::Failed => EffectorHealth::Failed,
            VtolEffectorHealth::Stuck => EffectorHealth::Stuck,
        };
        sim.fail_effector(index, health, has_value.then_some(value))?;
        Ok(())
    })
}

/// `steps` steps of dt with the held commands. On `Diverged` the steps before the bad one
/// are done and the last finite state is kept.
///
/// # Safety
/// `simulation` is a live handle.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_step(simulation: *mut VtolSimulation, steps: u64) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let sim = unsafe { sim_mut(simulation) }?;
        sim.step_n(steps)?;
        Ok(())
    })
}

/// Back to the last trim point or given state: its state and commands, the clock at 0,
/// every effector healthy; the wind is kept.
///
/// # Safety
/// `simulation` is a live handle.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_reset(simulation: *mut VtolSimulation) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        unsafe { sim_mut(simulation) }?.reset();
        Ok(())
    })
}

/// The rigid-body state and the clock into `*out`.
///
/// # Safety
/// `simulation` is a live handle; `out` points to a writable `VtolRigidBody`.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_rigid_body(simulation: *const VtolSimulation, out: *mut VtolRigidBody) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let sim = unsafe { sim_ref(simulation) }?;
        let value = VtolRigidBody {
            time_s: sim.time_s(),
            position_ned_m: sim.position_ned(),
            velocity_body_m_s: sim.velocity_body(),
            velocity_ned_m_s: sim.velocity_ned(),
            quaternion: sim.quaternion(),
            euler_rad: sim.euler(),
            rates_body_rad_s: sim.rates_body(),
        };
        // SAFETY: the function's contract.
        unsafe { put(out, value, "out") }
    })
}

/// The accelerations at the current state into `*out`.
///
/// # Safety
/// `simulation` is a live handle; `out` points to a writable `VtolAccelerations`.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_accelerations(simulation: *mut VtolSimulation, out: *mut VtolAccelerations) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let value = unsafe { sim_mut(simulation) }?.accelerations().into();
        // SAFETY: the function's contract.
        unsafe { put(out, value, "out") }
    })
}

/// The air data at the CG into `*out`.
///
/// # Safety
/// `simulation` is a live handle; `out` points to a writable `VtolAirData`.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_air_data(simulation: *mut VtolSimulation, out: *mut VtolAirData) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let value = unsafe { sim_mut(simulation) }?.air_data().into();
        // SAFETY: the function's contract.
        unsafe { put(out, value, "out") }
    })
}

/// The total aerodynamic and propulsive load (body axes, about the CG; gravity excluded)
/// into `*out`, and the total shaft power of the rotors (W) into `*power_w` (may be null).
///
/// # Safety
/// `simulation` is a live handle; `out` points to a writable `VtolWrench`, `power_w` to a
/// writable double or is null.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_total_load(
    simulation: *mut VtolSimulation,
    out: *mut VtolWrench,
    power_w: *mut f64,
) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let sim = unsafe { sim_mut(simulation) }?;
        let value = sim.total_load().into();
        let power = sim.total_power_w();
        // SAFETY: the function's contract.
        unsafe { put(out, value, "out") }?;
        if !power_w.is_null() {
            // SAFETY: non-null, and the function's contract makes it writable.
            unsafe { put(power_w, power, "power_w") }?;
        }
        Ok(())
    })
}

/// The number of rotors and of elements into `*rotors` and `*elements` (either may be null).
///
/// # Safety
/// `simulation` is a live handle; the others null or writable `size_t`.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_counts(simulation: *const VtolSimulation, rotors: *mut usize, elements: *mut usize) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let sim = unsafe { sim_ref(simulation) }?;
        if !rotors.is_null() {
            // SAFETY: non-null and writable by the contract.
            unsafe { put(rotors, sim.rotor_names().len(), "rotors") }?;
        }
        if !elements.is_null() {
            // SAFETY: non-null and writable by the contract.
            unsafe { put(elements, sim.element_names().len(), "elements") }?;
        }
        Ok(())
    })
}

/// Every rotor's outputs (rotor order of the file) into `out` of `len` entries (the rotor
/// count).
///
/// # Safety
/// `simulation` is a live handle; `out` points to `len` writable `VtolRotorLoad`.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_rotor_loads(simulation: *mut VtolSimulation, out: *mut VtolRotorLoad, len: usize) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let sim = unsafe { sim_mut(simulation) }?;
        // SAFETY: the function's contract.
        unsafe { fill(out, len, sim.rotor_loads().iter().map(VtolRotorLoad::from), "out") }
    })
}

/// Every element's load (body axes, about the CG; element order of the file) into `out` of
/// `len` entries (the element count).
///
/// # Safety
/// `simulation` is a live handle; `out` points to `len` writable `VtolWrench`.
#[no_mangle]
pub unsafe extern "C" fn vtol_simulation_element_loads(simulation: *mut VtolSimulation, out: *mut VtolWrench, len: usize) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let sim = unsafe { sim_mut(simulation) }?;
        // SAFETY: the function's contract.
        unsafe { fill(out, len, sim.element_loads().iter().map(|w| VtolWrench::from(*w)), "out") }
    })
}

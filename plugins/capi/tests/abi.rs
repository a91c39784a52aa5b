//! The C ABI called as a C host calls it (raw pointers, lengths, status codes): what it
//! refuses and how it says so, that it gives the front door's numbers, and that instances
//! do not share state.

use std::ffi::{c_char, CStr, CString};
use std::ptr;

use vtol_capi::*;
use vtol_dynamics::simulation::Simulation;
use vtol_dynamics::trim::FlightCondition;

const QUADROTOR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../aircraft/quadrotor.toml");

fn last_error() -> String {
    // SAFETY: the library returns a NUL-terminated string valid until the next failing call.
    unsafe { CStr::from_ptr(vtol_last_error()) }.to_string_lossy().into_owned()
}

fn load(overrides: &[&str]) -> *mut VtolAircraft {
    let path = CString::new(QUADROTOR).unwrap();
    let specs: Vec<CString> = overrides.iter().map(|s| CString::new(*s).unwrap()).collect();
    let pointers: Vec<*const c_char> = specs.iter().map(|s| s.as_ptr()).collect();
    let mut ac = ptr::null_mut();
    // SAFETY: valid strings and out-pointer.
    let status = unsafe { vtol_aircraft_load_file(path.as_ptr(), pointers.as_ptr(), pointers.len(), &mut ac) };
    assert_eq!(status, VtolStatus::Ok, "{}", last_error());
    ac
}

fn simulation(ac: *const VtolAircraft, dt: f64) -> *mut VtolSimulation {
    let mut sim = ptr::null_mut();
    // SAFETY: a live aircraft and a valid out-pointer.
    assert_eq!(unsafe { vtol_simulation_new(ac, dt, &mut sim) }, VtolStatus::Ok, "{}", last_error());
    sim
}

#[test]
fn a_trimmed_hover_stepped_through_the_abi_equals_the_front_door_bit_for_bit() {
    let ac = load(&[]);
    let sim = simulation(ac, 0.004);
    let hover = vtol_flight_condition_level(0.0);
    let mut count = 0;
    let mut motor = 0;
    let name = CString::new("motor_3").unwrap();
    // SAFETY: live handles, valid pointers and lengths throughout.
    unsafe {
        assert_eq!(vtol_simulation_trim(sim, &hover), VtolStatus::Ok, "{}", last_error());
        assert_eq!(vtol_aircraft_effector_count(ac, &mut count), VtolStatus::Ok);
        assert_eq!(vtol_aircraft_effector_index(ac, name.as_ptr(), &mut motor), VtolStatus::Ok);
        assert_eq!(vtol_simulation_step(sim, 100), VtolStatus::Ok);
        assert_eq!(vtol_simulation_set_command(sim, motor, 500.0), VtolStatus::Ok);
        assert_eq!(vtol_simulation_set_wind_ned(sim, 1.0, -2.0, 0.5), VtolStatus::Ok);
        assert_eq!(vtol_simulation_step(sim, 150), VtolStatus::Ok);
    }
    let mut reference = Simulation::from_file(QUADROTOR, &[], 0.004).unwrap();
    reference.trim(&FlightCondition::level(0.0)).unwrap();
    reference.step_n(100).unwrap();
    reference.set_command(motor, 500.0).unwrap();
    reference.set_wind_ned([1.0, -2.0, 0.5]).unwrap();
    reference.step_n(150).unwrap();

    let mut len = 0;
    // SAFETY: live handle, valid out-pointer.
    assert_eq!(unsafe { vtol_simulation_state_length(sim, &mut len) }, VtolStatus::Ok);
    let mut x = vec![0.0; len];
    // SAFETY: `x` has `len` entries.
    assert_eq!(unsafe { vtol_simulation_state(sim, x.as_mut_ptr(), len) }, VtolStatus::Ok);
    let bits = |v: &[f64]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&x), bits(reference.state()), "the state, bit for bit");
    let mut rb = VtolRigidBody::default();
    let mut air = VtolAirData::default();
    let mut total = VtolWrench::default();
    let mut power = 0.0;
    let mut rotors = 0;
    // SAFETY: live handle, valid out-pointers.
    unsafe {
        assert_eq!(vtol_simulation_rigid_body(sim, &mut rb), VtolStatus::Ok);
        assert_eq!(vtol_simulation_air_data(sim, &mut air), VtolStatus::Ok);
        assert_eq!(vtol_simulation_total_load(sim, &mut total, &mut power), VtolStatus::Ok);
        assert_eq!(vtol_simulation_counts(sim, &mut rotors, ptr::null_mut()), VtolStatus::Ok);
    }
    assert_eq!(rb.time_s, reference.time_s());
    assert_eq!(rb.euler_rad, reference.euler());
    assert_eq!(air.airspeed_m_s, reference.air_data().airspeed_m_s);
    assert_eq!(total.force_n, reference.total_load().force.to_array());
    assert_eq!(power, reference.total_power_w());
    let mut loads = vec![VtolRotorLoad::default(); rotors];
    // SAFETY: `loads` has `rotors` entries.
    assert_eq!(unsafe { vtol_simulation_rotor_loads(sim, loads.as_mut_ptr(), rotors) }, VtolStatus::Ok);
    assert_eq!(loads[motor].thrust_n, reference.rotor_loads()[motor].thrust_n);
    // SAFETY: handles from this test, freed once.
    unsafe {
        vtol_simulation_free(sim);
        vtol_aircraft_free(ac);
    }
}

#[test]
fn bad_input_is_refused_with_a_status_and_a_message_that_names_it() {
    let mut ac = ptr::null_mut();
    let mut sim = ptr::null_mut();
    // A description error names file, line and key.
    let toml = CString::new("name = \"x\"\n[mass]\nmass_kg = -1.0\n").unwrap();
    let source = CString::new("broken.toml").unwrap();
    // SAFETY: valid strings; null overrides with a count of 0 is allowed.
    let status = unsafe { vtol_aircraft_load_string(toml.as_ptr(), source.as_ptr(), ptr::null(), 0, &mut ac) };
    assert_eq!(status, VtolStatus::Aircraft);
    assert!(last_error().contains("broken.toml"), "{}", last_error());
    assert!(ac.is_null(), "no handle on an error");
    // A missing file, a bad override.
    let missing = CString::new("/nonexistent/aircraft.toml").unwrap();
    // SAFETY: as above.
    assert_eq!(unsafe { vtol_aircraft_load_file(missing.as_ptr(), ptr::null(), 0, &mut ac) }, VtolStatus::Aircraft);
    assert!(last_error().contains("/nonexistent/aircraft.toml"), "{}", last_error());
    let path = CString::new(QUADROTOR).unwrap();
    let bad = CString::new("no_such_field=3").unwrap();
    let specs = [bad.as_ptr()];
    // SAFETY: one valid override string.
    assert_eq!(unsafe { vtol_aircraft_load_file(path.as_ptr(), specs.as_ptr(), 1, &mut ac) }, VtolStatus::Aircraft);
    assert!(last_error().contains("no_such_field"), "{}", last_error());
    // Null pointers.
    // SAFETY: null is what is being refused.
    unsafe {
        assert_eq!(vtol_aircraft_load_file(ptr::null(), ptr::null(), 0, &mut ac), VtolStatus::NullPointer);
        assert!(last_error().contains("path"), "{}", last_error());
        assert_eq!(vtol_aircraft_load_file(path.as_ptr(), ptr::null(), 2, &mut ac), VtolStatus::NullPointer);
        assert_eq!(vtol_aircraft_load_file(path.as_ptr(), ptr::null(), 0, ptr::null_mut()), VtolStatus::NullPointer);
        assert_eq!(vtol_simulation_step(ptr::null_mut(), 1), VtolStatus::NullPointer);
        assert!(last_error().contains("simulation"), "{}", last_error());
        vtol_simulation_free(ptr::null_mut());
        vtol_aircraft_free(ptr::null_mut());
    }
    let ac = load(&[]);
    // SAFETY: a live aircraft; the dt values are what is refused.
    unsafe {
        assert_eq!(vtol_simulation_new(ac, f64::NAN, &mut sim), VtolStatus::InvalidArgument);
        assert_eq!(vtol_simulation_new(ac, -0.001, &mut sim), VtolStatus::InvalidArgument);
    }
    let sim = simulation(ac, 0.004);
    let u = [f64::NAN, 0.0, 0.0, 0.0, 0.0];
    let mut name = [0 as c_char; 4];
    let unknown = CString::new("motor_9").unwrap();
    let mut index = 0;
    // SAFETY: live handles; the lengths and values are what is refused.
    unsafe {
        assert_eq!(vtol_simulation_set_commands(sim, u.as_ptr(), 5), VtolStatus::Length);
        assert!(last_error().contains("needs 4"), "{}", last_error());
        assert_eq!(vtol_simulation_set_commands(sim, u.as_ptr(), 4), VtolStatus::InvalidArgument);
        assert!(last_error().contains("not finite"), "{}", last_error());
        assert_eq!(vtol_simulation_set_command(sim, 99, 1.0), VtolStatus::InvalidArgument);
        assert_eq!(vtol_simulation_set_wind_ned(sim, f64::INFINITY, 0.0, 0.0), VtolStatus::InvalidArgument);
        assert_eq!(vtol_aircraft_effector_index(ac, unknown.as_ptr(), &mut index), VtolStatus::NotFound);
        assert!(last_error().contains("motor_1"), "the message lists the effectors: {}", last_error());
        assert_eq!(vtol_aircraft_effector_name(ac, 0, name.as_mut_ptr(), name.len()), VtolStatus::Length, "motor_1 needs 8 bytes");
        let mut state = [0.0; 3];
        assert_eq!(vtol_simulation_state(sim, state.as_mut_ptr(), 3), VtolStatus::Length);
        // A refused call changed nothing: the simulation still steps from rest.
        assert_eq!(vtol_simulation_step(sim, 10), VtolStatus::Ok);
        vtol_simulation_free(sim);
        vtol_aircraft_free(ac);
    }
}

#[test]
fn instances_are_independent_and_a_clone_restores_a_saved_state() {
    let ac = load(&["envelope.cruise_speed_m_s=9"]);
    let a = simulation(ac, 0.004);
    let b = simulation(ac, 0.004);
    let hover = vtol_flight_condition_level(0.0);
    let mut saved = ptr::null_mut();
    let mut hash = [0 as c_char; 65];
    // SAFETY: live handles, valid pointers and lengths throughout.
    unsafe {
        // The simulations keep their own aircraft: freeing it first is allowed.
        assert_eq!(vtol_aircraft_hash(ac, hash.as_mut_ptr(), hash.len()), VtolStatus::Ok);
        vtol_aircraft_free(ac);
        for s in [a, b] {
            assert_eq!(vtol_simulation_trim(s, &hover), VtolStatus::Ok, "{}", last_error());
        }
        assert_eq!(vtol_simulation_set_command(a, 0, 600.0), VtolStatus::Ok);
        assert_eq!(vtol_simulation_step(a, 50), VtolStatus::Ok);
        assert_eq!(vtol_simulation_step(b, 50), VtolStatus::Ok);
        let (mut ra, mut rb) = (VtolRigidBody::default(), VtolRigidBody::default());
        vtol_simulation_rigid_body(a, &mut ra);
        vtol_simulation_rigid_body(b, &mut rb);
        assert_ne!(ra.rates_body_rad_s, rb.rates_body_rad_s, "a's command moved a only");
        assert!(rb.rates_body_rad_s.iter().all(|r| r.abs() < 1e-9), "b still hovers: {:?}", rb.rates_body_rad_s);

        // Save a, step on, restore: the same state as at the save, and the same future.
        assert_eq!(vtol_simulation_clone(a, &mut saved), VtolStatus::Ok);
        let mut at_save = VtolRigidBody::default();
        vtol_simulation_rigid_body(a, &mut at_save);
        assert_eq!(vtol_simulation_step(a, 25), VtolStatus::Ok);
        let mut after = VtolRigidBody::default();
        vtol_simulation_rigid_body(a, &mut after);
        assert_eq!(vtol_simulation_copy_from(a, saved), VtolStatus::Ok);
        let mut restored = VtolRigidBody::default();
        vtol_simulation_rigid_body(a, &mut restored);
        assert_eq!(restored, at_save);
        assert_eq!(vtol_simulation_step(a, 25), VtolStatus::Ok);
        vtol_simulation_rigid_body(a, &mut restored);
        assert_eq!(restored, after, "the restored run repeats itself bit for bit");
        for s in [a, b, saved] {
            vtol_simulation_free(s);
        }
    }
    // SAFETY: the buffer was NUL-terminated by the call.
    let hash = unsafe { CStr::from_ptr(hash.as_ptr()) }.to_str().unwrap().to_string();
    assert_eq!(hash.len(), 64, "{hash}");
    // SAFETY: a static NUL-terminated string.
    let version = unsafe { CStr::from_ptr(vtol_version()) }.to_str().unwrap();
    assert_eq!(version, env!("CARGO_PKG_VERSION"));
}

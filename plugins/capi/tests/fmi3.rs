//! The FMI 3.0 functions called as a host calls them: the lifecycle, a saved and restored
//! state that repeats its future bit for bit, and refusals that reach the host's logger.

use std::ffi::{c_char, c_void, CStr, CString};
use std::ptr;
use std::sync::Mutex;

use vtol_capi::fmi3::settings::Settings;
use vtol_capi::fmi3::*;

const QUADROTOR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../aircraft/quadrotor.toml");
const ERROR: i32 = 3;

/// Messages the logger received (the tests of this file share it; each filters by instance name).
static LOG: Mutex<Vec<String>> = Mutex::new(Vec::new());

extern "C" fn logger(_env: *mut c_void, _status: i32, _category: *const c_char, message: *const c_char) {
    // SAFETY: the library passes a NUL-terminated message.
    let m = unsafe { CStr::from_ptr(message) }.to_string_lossy().into_owned();
    LOG.lock().unwrap().push(m);
}

fn logged(instance: &str) -> Vec<String> {
    LOG.lock().unwrap().iter().filter(|m| m.starts_with(instance)).cloned().collect()
}

/// A resources folder as `vtol fmu` writes it, and the instantiation token.
fn resources(tag: &str) -> (std::path::PathBuf, String) {
    let dir = std::env::temp_dir().join(format!("vtol-fmi3-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(QUADROTOR, dir.join("quadrotor.toml")).unwrap();
    let settings = Settings {
        aircraft_file: "quadrotor.toml".into(),
        overrides: vec![],
        trim_airspeed_m_s: 0.0,
        trim_climb_rate_m_s: 0.0,
        trim_altitude_m: 0.0,
        engine_dt_s: 0.004,
    };
    std::fs::write(dir.join("settings.txt"), settings.to_text()).unwrap();
    let hash = vtol_dynamics::simulation::Simulation::from_file(QUADROTOR, &[], 0.004).unwrap().aircraft().hash.hex();
    (dir, format!("{{{hash}}}"))
}

fn instantiate(name: &str, token: &str, dir: &std::path::Path) -> *mut c_void {
    let (name, token) = (CString::new(name).unwrap(), CString::new(token).unwrap());
    let path = CString::new(format!("{}/", dir.display())).unwrap();
    // SAFETY: valid strings; a logger of the FMI signature.
    unsafe {
        fmi3InstantiateCoSimulation(
            name.as_ptr(),
            token.as_ptr(),
            path.as_ptr(),
            false,
            true,
            false,
            false,
            ptr::null(),
            0,
            ptr::null_mut(),
            Some(logger),
            ptr::null(),
        )
    }
}

fn get(instance: *mut c_void, vrs: &[u32]) -> Vec<f64> {
    let mut v = vec![0.0; vrs.len()];
    // SAFETY: arrays of the stated lengths.
    assert_eq!(unsafe { fmi3GetFloat64(instance, vrs.as_ptr(), vrs.len(), v.as_mut_ptr(), v.len()) }, 0);
    v
}

fn initialize(instance: *mut c_void) {
    // SAFETY: a live instance.
    unsafe {
        assert_eq!(fmi3EnterInitializationMode(instance, false, 0.0, 0.0, false, 0.0), 0);
        assert_eq!(fmi3ExitInitializationMode(instance), 0);
    }
}

fn do_step(instance: *mut c_void, t: f64, h: f64) -> i32 {
    let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
    // SAFETY: valid out-pointers.
    unsafe { fmi3DoStep(instance, t, h, false, &mut event, &mut terminate, &mut early, &mut last) }
}

#[test]
fn a_saved_state_restored_repeats_its_future_bit_for_bit() {
    let (dir, token) = resources("state");
    let inst = instantiate("state", &token, &dir);
    assert!(!inst.is_null(), "{:?}", logged("state"));
    let outputs: Vec<u32> = (1000..1022).collect();
    initialize(inst);
    // Motor 1 (value reference 100) up, then 5 steps of 0.02 s (5 engine steps each).
    let u = get(inst, &[100])[0] + 30.0;
    // SAFETY: one value reference and one value.
    assert_eq!(unsafe { fmi3SetFloat64(inst, [100u32].as_ptr(), 1, [u].as_ptr(), 1) }, 0);
    for k in 0..5 {
        assert_eq!(do_step(inst, 0.02 * k as f64, 0.02), 0);
    }
    let mut saved: *mut c_void = ptr::null_mut();
    // SAFETY: a live instance and a writable slot.
    assert_eq!(unsafe { fmi3GetFMUState(inst, &mut saved) }, 0);
    let at_save = get(inst, &outputs);
    for k in 5..10 {
        assert_eq!(do_step(inst, 0.02 * k as f64, 0.02), 0);
    }
    let later = get(inst, &outputs);
    assert_ne!(later, at_save);
    // SAFETY: a state from fmi3GetFMUState of this instance.
    assert_eq!(unsafe { fmi3SetFMUState(inst, saved) }, 0);
    assert_eq!(get(inst, &outputs), at_save);
    assert_eq!(get(inst, &[0])[0], 0.1, "the time is restored too");
    for k in 5..10 {
        assert_eq!(do_step(inst, 0.02 * k as f64, 0.02), 0);
    }
    assert_eq!(get(inst, &outputs), later, "the same future after the restore");
    // Reset: back before initialization, the inputs at their start values.
    // SAFETY: a live instance.
    unsafe {
        assert_eq!(fmi3Terminate(inst), 0);
        assert_eq!(fmi3Reset(inst), 0);
    }
    initialize(inst);
    assert!(get(inst, &[1003, 1004, 1005]).iter().all(|v| v.abs() < 1e-12), "hovering again, level");
    // SAFETY: the state and instance made here, freed once.
    unsafe {
        assert_eq!(fmi3FreeFMUState(inst, &mut saved), 0);
        assert!(saved.is_null());
        fmi3FreeInstance(inst);
    }
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn refusals_are_fmi3_errors_that_the_logger_hears() {
    let (dir, token) = resources("refuse");
    assert!(instantiate("wrong-token", "{0000}", &dir).is_null());
    assert!(logged("wrong-token").iter().any(|m| m.contains("instantiation token")), "{:?}", logged("wrong-token"));
    assert!(instantiate("no-resources", &token, std::path::Path::new("/nonexistent")).is_null());
    assert!(logged("no-resources").iter().any(|m| m.contains("/nonexistent")), "{:?}", logged("no-resources"));

    let inst = instantiate("refuse", &token, &dir);
    assert!(!inst.is_null());
    assert_eq!(do_step(inst, 0.0, 0.004), ERROR, "no step before initialization");
    initialize(inst);
    assert_eq!(do_step(inst, 0.0, 0.005), ERROR, "0.005 s is not a multiple of 0.004 s");
    assert!(logged("refuse").iter().any(|m| m.contains("multiple")), "{:?}", logged("refuse"));
    // SAFETY: arrays of the stated lengths; the values are what is refused.
    unsafe {
        assert_eq!(fmi3SetFloat64(inst, [100u32].as_ptr(), 1, [f64::NAN].as_ptr(), 1), ERROR);
        assert_eq!(fmi3SetFloat64(inst, [1u32].as_ptr(), 1, [5.0].as_ptr(), 1), ERROR, "a parameter after the trim");
        let mut v = [0.0];
        assert_eq!(fmi3GetFloat64(inst, [77u32].as_ptr(), 1, v.as_mut_ptr(), 1), ERROR, "no such value reference");
        assert_eq!(fmi3GetFloat64(inst, ptr::null(), 1, v.as_mut_ptr(), 1), ERROR);
    }
    assert_eq!(do_step(ptr::null_mut(), 0.0, 0.004), ERROR);
    assert_eq!(do_step(inst, 0.0, 0.004), 0, "the refusals changed nothing");
    // SAFETY: the instance made here, freed once.
    unsafe { fmi3FreeInstance(inst) };
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn the_engine_step_is_a_parameter_set_before_initialization() {
    let (dir, token) = resources("dt");
    let inst = instantiate("dt", &token, &dir);
    assert!(!inst.is_null());
    // SAFETY: one value reference and one value, a live instance.
    unsafe {
        assert_eq!(fmi3SetFloat64(inst, [4u32].as_ptr(), 1, [0.002].as_ptr(), 1), 0);
        assert_eq!(fmi3SetFloat64(inst, [4u32].as_ptr(), 1, [-1.0].as_ptr(), 1), ERROR, "not positive");
    }
    initialize(inst);
    assert_eq!(get(inst, &[4])[0], 0.002);
    assert_eq!(do_step(inst, 0.0, 0.002), 0, "one engine step of 2 ms");
    assert_eq!(do_step(inst, 0.002, 0.003), ERROR, "1.5 engine steps");
    // SAFETY: the instance made here, freed once.
    unsafe { fmi3FreeInstance(inst) };
    std::fs::remove_dir_all(dir).unwrap();
}

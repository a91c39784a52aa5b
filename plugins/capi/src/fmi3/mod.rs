//! FMI 3.0 co-simulation (the standard's section 4) on the same library: the functions an
//! FMU's `binaries/x86_64-linux/vtol.so` exports. An instance is a [`Simulation`](vtol_dynamics::simulation::Simulation) trimmed
//! at the parameters on leaving initialization; each `fmi3DoStep` holds the inputs over
//! a whole number of engine steps. The FMU itself (modelDescription.xml, resources) is
//! written by `vtol fmu` from [`variables`](crate::fmi3::variables::variables) and
//! [`Settings`](crate::fmi3::settings::Settings).

#![allow(non_snake_case)]

pub mod package;
pub mod settings;
mod unsupported;
pub mod variables;

use std::collections::HashMap;
use std::ffi::{c_char, c_void, CStr, CString};
use std::panic::{self, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use vtol_dynamics::simulation::{parse_overrides, Simulation};
use vtol_dynamics::trim::FlightCondition;

use settings::Settings;
use variables::{Causality, Quantity, Variable};

const OK: i32 = 0;
const ERROR: i32 = 3;

/// The FMI 3.0 logger: `(instanceEnvironment, status, category, message)`.
type LogMessage = extern "C" fn(*mut c_void, i32, *const c_char, *const c_char);

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    Instantiated,
    Initialization,
    Step,
    Terminated,
}

/// What a host's saved FMU state holds (fmi3GetFMUState): all of the instance that changes.
#[derive(Clone)]
struct Saved {
    sim: Simulation,
    inputs: Vec<f64>,
    wind: [f64; 3],
    time: f64,
    phase: Phase,
}

struct Instance {
    name: String,
    environment: *mut c_void,
    log: Option<LogMessage>,
    logging: bool,
    settings: Settings,
    /// The parameters' start values (what fmi3Reset returns to).
    start_settings: Settings,
    /// The simulation as loaded, before any trim: what fmi3Reset goes back to.
    fresh: Simulation,
    saved: Saved,
    variables: Vec<Variable>,
    by_reference: HashMap<u32, usize>,
    /// Commands set by the host before the trim; the others start at the trim's.
    set_before_trim: Vec<bool>,
}

impl Instance {
    fn log(&self, status: i32, message: &str) {
        if let Some(log) = self.log {
            let category = CString::new(if status == OK { "logStatusOK" } else { "logStatusError" }).unwrap_or_default();
            let text = CString::new(format!("{}: {}", self.name, message.replace('\0', "\\0"))).unwrap_or_default();
            log(self.environment, status, category.as_ptr(), text.as_ptr());
        }
    }

    fn fail(&self, message: &str) -> i32 {
        self.log(ERROR, message);
        ERROR
    }

    fn params(&self) -> (f64, f64, f64) {
        (self.settings.trim_airspeed_m_s, self.settings.trim_climb_rate_m_s, self.settings.trim_altitude_m)
    }

    /// Trims at the parameters in the wind given, and holds the host's commands where it
    /// set them before (the others at the trim's).
    fn trim(&mut self) -> Result<(), String> {
        let (speed, rate, altitude) = self.params();
        if self.saved.sim.dt() != self.settings.engine_dt_s {
            // The host set another engine step: the same aircraft, a simulation of that step
            // (refused when it does not resolve the fastest actuator).
            let sim =
                Simulation::new(self.saved.sim.aircraft().clone(), self.settings.engine_dt_s).map_err(|e| crate::boundary::chain(&e))?;
            self.saved.sim = sim;
        }
        let s = &mut self.saved;
        s.sim.set_wind_ned(s.wind).map_err(|e| crate::boundary::chain(&e))?;
        let condition = FlightCondition { altitude_m: altitude, ..FlightCondition::with_climb_rate(speed, rate) };
        s.sim.trim(&condition).map_err(|e| crate::boundary::chain(&e))?;
        for (i, set) in self.set_before_trim.iter().enumerate() {
            if !set {
                s.inputs[i] = s.sim.commands()[i];
            }
        }
        Ok(())
    }
}

/// The instance behind a host's handle (None for null).
///
/// # Safety
/// `instance` is null or an instance from fmi3InstantiateCoSimulation not freed yet, used
/// by one thread at a time (FMI 3.0, 2.3.1).
unsafe fn instance_mut<'a>(instance: *mut c_void) -> Option<&'a mut Instance> {
    // SAFETY: by the contract, non-null means an instance this library made and has not freed.
    unsafe { instance.cast::<Instance>().as_mut() }
}

/// Runs `body` with the instance (fmi3Error for none), turning a panic into fmi3Error: no
/// unwinding into the host.
fn guarded(instance: Option<&mut Instance>, body: impl FnOnce(&mut Instance) -> i32) -> i32 {
    let Some(inst) = instance else { return ERROR };
    match panic::catch_unwind(AssertUnwindSafe(|| body(inst))) {
        Ok(status) => status,
        Err(_) => {
            inst.log(ERROR, "internal error in the engine (please report it)");
            ERROR
        }
    }
}

/// The FMI version this library implements.
#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

fn load(resource_path: &Path) -> Result<(Settings, Simulation), String> {
    let settings_path = resource_path.join("settings.txt");
    let text = std::fs::read_to_string(&settings_path).map_err(|e| format!("cannot read {}: {e}", settings_path.display()))?;
    let settings = Settings::parse(&text, &settings_path.display().to_string())?;
    let overrides = parse_overrides(&settings.overrides).map_err(|e| crate::boundary::chain(&e))?;
    let sim = Simulation::from_file(resource_path.join(&settings.aircraft_file), &overrides, settings.engine_dt_s)
        .map_err(|e| crate::boundary::chain(&e))?;
    Ok((settings, sim))
}

/// Makes a co-simulation instance from the FMU's resources (FMI 3.0, 4.2.1). Returns null,
/// after logging why, when the resources cannot be read or the token is not this aircraft's.
///
/// # Safety
/// The strings are null or NUL-terminated; `logMessage` is null or an FMI logger.
#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: *const c_char,
    instantiationToken: *const c_char,
    resourcePath: *const c_char,
    visible: bool,
    loggingOn: bool,
    eventModeUsed: bool,
    earlyReturnAllowed: bool,
    requiredIntermediateVariables: *const u32,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: *mut c_void,
    logMessage: Option<LogMessage>,
    intermediateUpdate: *const c_void,
) -> *mut c_void {
    let _ = (visible, earlyReturnAllowed, requiredIntermediateVariables, nRequiredIntermediateVariables, intermediateUpdate);
    let text = |p: *const c_char| {
        // SAFETY: the function's contract: null or NUL-terminated.
        (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned())
    };
    let name = text(instanceName).unwrap_or_else(|| "vtol".into());
    let say = |message: &str| {
        if let Some(log) = logMessage {
            let category = CString::new("logStatusError").unwrap_or_default();
            let text = CString::new(format!("{name}: {}", message.replace('\0', "\\0"))).unwrap_or_default();
            log(instanceEnvironment, ERROR, category.as_ptr(), text.as_ptr());
        }
    };
    let made = panic::catch_unwind(AssertUnwindSafe(|| -> Result<Instance, String> {
        if eventModeUsed {
            return Err("event mode is not supported (the FMU has no events)".into());
        }
        let resources = text(resourcePath).ok_or("no resource path")?;
        // FMI 3.0 gives a path ending in a separator; older hosts give a file: URI.
        let resources = PathBuf::from(resources.strip_prefix("file://").unwrap_or(&resources));
        let (settings, sim) = load(&resources)?;
        let hash = sim.aircraft().hash.hex();
        let token = text(instantiationToken).unwrap_or_default();
        if token != format!("{{{hash}}}") {
            return Err(format!(
                "instantiation token {token} is not this FMU's ({{{hash}}}): the resources do not match the model description"
            ));
        }
        let variables = variables::variables(&sim);
        let by_reference = variables.iter().enumerate().map(|(i, v)| (v.value_reference, i)).collect();
        let m = sim.aircraft().n_effectors();
        let saved = Saved { inputs: sim.commands().to_vec(), sim: sim.clone(), wind: [0.0; 3], time: 0.0, phase: Phase::Instantiated };
        Ok(Instance {
            name: name.clone(),
            environment: instanceEnvironment,
            log: logMessage,
            logging: loggingOn,
            start_settings: settings.clone(),
            settings,
            fresh: sim,
            saved,
            variables,
            by_reference,
            set_before_trim: vec![false; m],
        })
    }));
    match made {
        Ok(Ok(instance)) => Box::into_raw(Box::new(instance)).cast(),
        Ok(Err(why)) => {
            say(&why);
            std::ptr::null_mut()
        }
        Err(_) => {
            say("internal error while instantiating (please report it)");
            std::ptr::null_mut()
        }
    }
}

/// Frees an instance (null is allowed).
///
/// # Safety
/// `instance` is null or from fmi3InstantiateCoSimulation, not freed before.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: *mut c_void) {
    if !instance.is_null() {
        // SAFETY: a pointer from Box::into_raw in fmi3InstantiateCoSimulation, freed once.
        drop(unsafe { Box::from_raw(instance.cast::<Instance>()) });
    }
}

/// Turns the logging of this instance on or off (all categories).
///
/// # Safety
/// `instance` is null or a live instance of this library.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: *mut c_void,
    loggingOn: bool,
    nCategories: usize,
    categories: *const *const c_char,
) -> i32 {
    let _ = (nCategories, categories);
    // SAFETY: the function's contract is instance_mut's.
    let inst = unsafe { instance_mut(instance) };
    guarded(inst, |inst| {
        inst.logging = loggingOn;
        OK
    })
}

/// Enters initialization mode: parameters and inputs may be set, then exit trims.
///
/// # Safety
/// `instance` is null or a live instance of this library.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: *mut c_void,
    toleranceDefined: bool,
    tolerance: f64,
    startTime: f64,
    stopTimeDefined: bool,
    stopTime: f64,
) -> i32 {
    let _ = (toleranceDefined, tolerance, stopTimeDefined, stopTime);
    // SAFETY: the function's contract is instance_mut's.
    let inst = unsafe { instance_mut(instance) };
    guarded(inst, |inst| {
        if inst.saved.phase != Phase::Instantiated {
            return inst.fail("fmi3EnterInitializationMode is allowed only after instantiation or a reset");
        }
        if !startTime.is_finite() {
            return inst.fail(&format!("the start time {startTime} is not finite"));
        }
        inst.saved.time = startTime;
        inst.saved.phase = Phase::Initialization;
        OK
    })
}

/// Leaves initialization: trims at the parameters (in the wind set) and starts there.
///
/// # Safety
/// `instance` is null or a live instance of this library.
#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: *mut c_void) -> i32 {
    // SAFETY: the function's contract is instance_mut's.
    let inst = unsafe { instance_mut(instance) };
    guarded(inst, |inst| {
        if inst.saved.phase != Phase::Initialization {
            return inst.fail("fmi3ExitInitializationMode is allowed only in initialization mode");
        }
        if let Err(why) = inst.trim() {
            return inst.fail(&format!("cannot start from the trim: {why}"));
        }
        inst.saved.phase = Phase::Step;
        if inst.logging {
            let (v, c, h) = inst.params();
            inst.log(OK, &format!("trimmed at {v} m/s, climb {c} m/s, altitude {h} m"));
        }
        OK
    })
}

/// Step mode is where an instance is after initialization (no event mode).
///
/// # Safety
/// `instance` is null or a live instance of this library.
#[no_mangle]
pub unsafe extern "C" fn fmi3EnterStepMode(instance: *mut c_void) -> i32 {
    // SAFETY: the function's contract is instance_mut's.
    let inst = unsafe { instance_mut(instance) };
    guarded(inst, |inst| if inst.saved.phase == Phase::Step { OK } else { inst.fail("fmi3EnterStepMode outside step mode") })
}

/// Advances by `communicationStepSize`, a whole number of engine steps, holding the inputs.
///
/// # Safety
/// The out-pointers are null or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    instance: *mut c_void,
    currentCommunicationPoint: f64,
    communicationStepSize: f64,
    noSetFMUStatePriorToCurrentPoint: bool,
    eventHandlingNeeded: *mut bool,
    terminateSimulation: *mut bool,
    earlyReturn: *mut bool,
    lastSuccessfulTime: *mut f64,
) -> i32 {
    let _ = noSetFMUStatePriorToCurrentPoint;
    // SAFETY: the function's contract is instance_mut's.
    let inst = unsafe { instance_mut(instance) };
    let status = guarded(inst, |inst| {
        if inst.saved.phase != Phase::Step {
            return inst.fail("fmi3DoStep is allowed only in step mode (after fmi3ExitInitializationMode)");
        }
        let h = communicationStepSize;
        let dt = inst.settings.engine_dt_s;
        let n = (h / dt).round();
        if !(h > 0.0 && n >= 1.0 && (n * dt - h).abs() <= 1e-9 * h) {
            return inst.fail(&format!("the communication step {h} s is not a positive whole multiple of the engine step {dt} s"));
        }
        let s = &mut inst.saved;
        let stepped = s.sim.set_wind_ned(s.wind).and_then(|()| s.sim.set_commands(&s.inputs)).and_then(|()| s.sim.step_n(n as u64));
        match stepped {
            Ok(()) => {
                s.time = currentCommunicationPoint + h;
                OK
            }
            Err(e) => {
                let message = crate::boundary::chain(&e);
                inst.fail(&message)
            }
        }
    });
    let time = if instance.is_null() {
        currentCommunicationPoint
    } else {
        // SAFETY: a live instance of this library (see with_instance).
        unsafe { &*instance.cast::<Instance>() }.saved.time
    };
    for (p, v) in [(eventHandlingNeeded, false), (terminateSimulation, status != OK), (earlyReturn, false)] {
        if !p.is_null() {
            // SAFETY: non-null, writable by the function's contract.
            unsafe { *p = v };
        }
    }
    if !lastSuccessfulTime.is_null() {
        // SAFETY: non-null, writable by the function's contract.
        unsafe { *lastSuccessfulTime = time };
    }
    status
}

/// Reads `nValueReferences` Float64 variables into `values`.
///
/// # Safety
/// `valueReferences` points to `nValueReferences` entries, `values` to `nValues` writable ones.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *mut f64,
    nValues: usize,
) -> i32 {
    // SAFETY: the function's contract is instance_mut's.
    let inst = unsafe { instance_mut(instance) };
    guarded(inst, |inst| {
        if nValues != nValueReferences || (nValues > 0 && (valueReferences.is_null() || values.is_null())) {
            return inst.fail("fmi3GetFloat64: null arrays or nValues != nValueReferences (scalar variables only)");
        }
        if nValues == 0 {
            return OK;
        }
        // SAFETY: non-null with the stated lengths by the function's contract.
        let (refs, out) =
            unsafe { (std::slice::from_raw_parts(valueReferences, nValues), std::slice::from_raw_parts_mut(values, nValues)) };
        for (r, o) in refs.iter().zip(out.iter_mut()) {
            let Some(&i) = inst.by_reference.get(r) else { return inst.fail(&format!("no Float64 variable with value reference {r}")) };
            let q = inst.variables[i].quantity;
            let (speed, rate, altitude) = inst.params();
            let s = &mut inst.saved;
            *o = match q {
                Quantity::Time => s.time,
                Quantity::TrimAirspeed => speed,
                Quantity::TrimClimbRate => rate,
                Quantity::TrimAltitude => altitude,
                Quantity::EngineStep => inst.settings.engine_dt_s,
                Quantity::Wind(k) => s.wind[k],
                Quantity::Command(k) => s.inputs[k],
                other => match variables::output(&mut s.sim, other) {
                    Some(v) => v,
                    None => return inst.fail(&format!("value reference {r} has no value")),
                },
            };
        }
        OK
    })
}

/// Sets `nValueReferences` Float64 variables: inputs at any time, parameters before the trim.
///
/// # Safety
/// `valueReferences` and `values` point to `nValueReferences` / `nValues` entries.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(
    instance: *mut c_void,
    valueReferences: *const u32,
    nValueReferences: usize,
    values: *const f64,
    nValues: usize,
) -> i32 {
    // SAFETY: the function's contract is instance_mut's.
    let inst = unsafe { instance_mut(instance) };
    guarded(inst, |inst| {
        if nValues != nValueReferences || (nValues > 0 && (valueReferences.is_null() || values.is_null())) {
            return inst.fail("fmi3SetFloat64: null arrays or nValues != nValueReferences (scalar variables only)");
        }
        if nValues == 0 {
            return OK;
        }
        // SAFETY: non-null with the stated lengths by the function's contract.
        let (refs, vals) = unsafe { (std::slice::from_raw_parts(valueReferences, nValues), std::slice::from_raw_parts(values, nValues)) };
        for (r, &v) in refs.iter().zip(vals) {
            let Some(&i) = inst.by_reference.get(r) else { return inst.fail(&format!("no Float64 variable with value reference {r}")) };
            let var = &inst.variables[i];
            if !v.is_finite() {
                return inst.fail(&format!("{} = {v}: not a finite number", var.name));
            }
            let before_trim = matches!(inst.saved.phase, Phase::Instantiated | Phase::Initialization);
            match (var.causality, var.quantity) {
                (Causality::Parameter, q) if before_trim => match q {
                    Quantity::TrimAirspeed => inst.settings.trim_airspeed_m_s = v,
                    Quantity::TrimClimbRate => inst.settings.trim_climb_rate_m_s = v,
                    Quantity::TrimAltitude => inst.settings.trim_altitude_m = v,
                    Quantity::EngineStep if v > 0.0 => inst.settings.engine_dt_s = v,
                    Quantity::EngineStep => return inst.fail(&format!("engine_dt_s = {v}: must be positive")),
                    _ => return inst.fail(&format!("{} is fixed by the FMU", var.name)),
                },
                (Causality::Input, Quantity::Wind(k)) => inst.saved.wind[k] = v,
                (Causality::Input, Quantity::Command(k)) => {
                    inst.saved.inputs[k] = v;
                    if before_trim {
                        inst.set_before_trim[k] = true;
                    }
                }
                _ => return inst.fail(&format!("{} cannot be set now", var.name)),
            }
        }
        OK
    })
}

/// Ends the run; the instance may then be reset or freed.
///
/// # Safety
/// `instance` is null or a live instance of this library.
#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: *mut c_void) -> i32 {
    // SAFETY: the function's contract is instance_mut's.
    let inst = unsafe { instance_mut(instance) };
    guarded(inst, |inst| {
        inst.saved.phase = Phase::Terminated;
        OK
    })
}

/// Back to the instantiated state: the loaded aircraft at rest, inputs and parameters at
/// the FMU's start values.
///
/// # Safety
/// `instance` is null or a live instance of this library.
#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: *mut c_void) -> i32 {
    // SAFETY: the function's contract is instance_mut's.
    let inst = unsafe { instance_mut(instance) };
    guarded(inst, |inst| {
        inst.settings = inst.start_settings.clone();
        let sim = inst.fresh.clone();
        inst.saved = Saved { inputs: sim.commands().to_vec(), sim, wind: [0.0; 3], time: 0.0, phase: Phase::Instantiated };
        inst.set_before_trim.fill(false);
        OK
    })
}

/// Saves the instance's state into `*FMUState` (a new one, or over the one given).
///
/// # Safety
/// `FMUState` points to null or to a state from this function not freed yet.
#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(instance: *mut c_void, FMUState: *mut *mut c_void) -> i32 {
    // SAFETY: the function's contract is instance_mut's.
    let inst = unsafe { instance_mut(instance) };
    guarded(inst, |inst| {
        if FMUState.is_null() {
            return inst.fail("fmi3GetFMUState: null FMUState");
        }
        // SAFETY: non-null by the check, readable and writable by the contract.
        let slot = unsafe { &mut *FMUState };
        if slot.is_null() {
            *slot = Box::into_raw(Box::new(inst.saved.clone())).cast();
        } else {
            // SAFETY: a state this function made before and the host has not freed.
            unsafe { &mut *slot.cast::<Saved>() }.clone_from(&inst.saved);
        }
        OK
    })
}

/// Restores a state saved with fmi3GetFMUState.
///
/// # Safety
/// `FMUState` is a state from fmi3GetFMUState of an instance of this FMU, not freed yet.
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(instance: *mut c_void, FMUState: *mut c_void) -> i32 {
    // SAFETY: the function's contract is instance_mut's.
    let inst = unsafe { instance_mut(instance) };
    guarded(inst, |inst| {
        if FMUState.is_null() {
            return inst.fail("fmi3SetFMUState: null FMUState");
        }
        // SAFETY: a state made by fmi3GetFMUState, by the contract.
        let saved = unsafe { &*FMUState.cast::<Saved>() };
        if saved.sim.aircraft().hash != inst.saved.sim.aircraft().hash {
            return inst.fail("fmi3SetFMUState: the state is of another FMU");
        }
        inst.saved.clone_from(saved);
        OK
    })
}

/// Frees a saved state and sets `*FMUState` to null.
///
/// # Safety
/// `FMUState` points to null or to a state from fmi3GetFMUState not freed yet.
#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(instance: *mut c_void, FMUState: *mut *mut c_void) -> i32 {
    let _ = instance;
    if FMUState.is_null() {
        return OK;
    }
    // SAFETY: non-null, readable and writable by the contract.
    let slot = unsafe { &mut *FMUState };
    if !slot.is_null() {
        // SAFETY: a pointer from Box::into_raw in fmi3GetFMUState, freed once.
        drop(unsafe { Box::from_raw(slot.cast::<Saved>()) });
        *slot = std::ptr::null_mut();
    }
    OK
}

//! The aircraft handle: an aircraft description loaded, validated and built (the engine
//! running the actuators), with its effector table.

use std::ffi::c_char;

use vtol_dynamics::description::Override;
use vtol_dynamics::model::{ActuatorMode, Aircraft};
use vtol_dynamics::simulation::{load_aircraft, parse_overrides};

use crate::boundary::{call, get, get_mut, put, text, values_mut, write_text, Failure, VtolStatus};

/// An aircraft built from its description. Opaque: made by `vtol_aircraft_load_*`, freed by
/// [`vtol_aircraft_free`].
pub struct VtolAircraft {
    pub(crate) aircraft: Aircraft,
}

/// The kind of an effector (what its command moves).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VtolEffectorKind {
    /// Rotor speed, rad/s.
    RotorSpeed = 0,
    /// Blade collective pitch, rad.
    CollectivePitch = 1,
    /// Demanded rotor thrust, N.
    Thrust = 2,
    /// Rotation of a hinge (tilt), rad.
    Tilt = 3,
    /// Translation of a sliding link, m.
    Translation = 4,
    /// Control-surface deflection, trailing edge down positive, rad.
    Deflection = 5,
}

/// One effector's kind and limits, SI.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VtolEffectorInfo {
    /// What the command moves.
    pub kind: VtolEffectorKind,
    /// Lower limit of the command, SI.
    pub min: f64,
    /// Upper limit of the command, SI.
    pub max: f64,
    /// The trim reference (SI): where the effector starts before a trim.
    pub reference: f64,
    /// SI value of one file unit (rpm, deg, ...): SI = scale × file value.
    pub scale: f64,
}

/// The overrides of a caller's array of `PATH=VALUE` strings.
///
/// # Safety
/// `specs` is null (with `count` 0) or points to `count` NUL-terminated strings.
unsafe fn overrides(specs: *const *const c_char, count: usize) -> Result<Vec<Override>, Failure> {
    if count == 0 {
        return Ok(Vec::new());
    }
    if specs.is_null() {
        return Err(Failure::new(VtolStatus::NullPointer, format!("the {count} overrides are a null pointer")));
    }
    // SAFETY: non-null, and the caller's contract gives `count` string pointers.
    let pointers = unsafe { std::slice::from_raw_parts(specs, count) };
    let texts = pointers
        .iter()
        .enumerate()
        // SAFETY: each is a NUL-terminated string by the caller's contract (null is refused).
        .map(|(i, &p)| unsafe { text(p, &format!("override {i}")) })
        .collect::<Result<Vec<&str>, Failure>>()?;
    Ok(parse_overrides(&texts)?)
}

fn loaded(text: &str, source_name: &str, overrides: &[Override], out: *mut *mut VtolAircraft) -> Result<(), Failure> {
    let (_, aircraft) = load_aircraft(text, source_name, overrides, ActuatorMode::Internal)?;
    let handle = Box::into_raw(Box::new(VtolAircraft { aircraft }));
    // SAFETY: `out` was checked non-null by the caller of this function before the load.
    unsafe { put(out, handle, "out") }
}

/// Loads the aircraft file at `path` with `override_count` `PATH=VALUE` overrides (the
/// command line's `--set`; `overrides` may be null when the count is 0) into `*out`.
///
/// # Safety
/// `path` is a NUL-terminated string; `overrides` points to `override_count` of them (or is
/// null with a count of 0); `out` points to writable storage for a pointer.
#[no_mangle]
pub unsafe extern "C" fn vtol_aircraft_load_file(
    path: *const c_char,
    overrides: *const *const c_char,
    override_count: usize,
    out: *mut *mut VtolAircraft,
) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract, forwarded.
        let (path, o) = unsafe { (text(path, "path")?, self::overrides(overrides, override_count)?) };
        // SAFETY: checked for null before anything is loaded.
        unsafe { get_mut(out, "out") }?;
        let description =
            std::fs::read_to_string(path).map_err(|e| Failure::new(VtolStatus::Aircraft, format!("cannot read {path}: {e}")))?;
        loaded(&description, path, &o, out)
    })
}

/// Loads an aircraft description from the TOML text `toml` (named `source_name` in error
/// messages) with overrides, into `*out`.
///
/// # Safety
/// `toml` and `source_name` are NUL-terminated strings; `overrides` points to
/// `override_count` of them (or is null with a count of 0); `out` points to writable
/// storage for a pointer.
#[no_mangle]
pub unsafe extern "C" fn vtol_aircraft_load_string(
    toml: *const c_char,
    source_name: *const c_char,
    overrides: *const *const c_char,
    override_count: usize,
    out: *mut *mut VtolAircraft,
) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract, forwarded.
        let (toml, name, o) =
            unsafe { (text(toml, "toml")?, text(source_name, "source_name")?, self::overrides(overrides, override_count)?) };
        // SAFETY: checked for null before anything is loaded.
        unsafe { get_mut(out, "out") }?;
        loaded(toml, name, &o, out)
    })
}

/// Frees an aircraft (null is allowed and does nothing). Simulations made from it keep
/// their own copy and stay valid.
///
/// # Safety
/// `aircraft` is null or a handle from `vtol_aircraft_load_*` not freed before.
#[no_mangle]
pub unsafe extern "C" fn vtol_aircraft_free(aircraft: *mut VtolAircraft) {
    if !aircraft.is_null() {
        // SAFETY: a pointer from Box::into_raw in `loaded`, freed once by the contract.
        drop(unsafe { Box::from_raw(aircraft) });
    }
}

/// The aircraft's content hash (64 hex digits, what `vtol check` and recordings show) into
/// `buffer` of `capacity` bytes (at least 65).
///
/// # Safety
/// `aircraft` is a live handle; `buffer` points to `capacity` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn vtol_aircraft_hash(aircraft: *const VtolAircraft, buffer: *mut c_char, capacity: usize) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let ac = unsafe { get(aircraft, "aircraft") }?;
        // SAFETY: the function's contract.
        unsafe { write_text(&ac.aircraft.hash.hex(), buffer, capacity, "the hash") }
    })
}

/// The number of effectors (the length of every command array) into `*count`.
///
/// # Safety
/// `aircraft` is a live handle; `count` points to a writable `size_t`.
#[no_mangle]
pub unsafe extern "C" fn vtol_aircraft_effector_count(aircraft: *const VtolAircraft, count: *mut usize) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let ac = unsafe { get(aircraft, "aircraft") }?;
        // SAFETY: the function's contract.
        unsafe { put(count, ac.aircraft.n_effectors(), "count") }
    })
}

/// The index of the effector named `name` into `*index`; `NotFound` (with the names the
/// aircraft has in the message) when there is none.
///
/// # Safety
/// `aircraft` is a live handle; `name` a NUL-terminated string; `index` a writable `size_t`.
#[no_mangle]
pub unsafe extern "C" fn vtol_aircraft_effector_index(aircraft: *const VtolAircraft, name: *const c_char, index: *mut usize) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let (ac, name) = unsafe { (get(aircraft, "aircraft")?, text(name, "name")?) };
        let Some(i) = ac.aircraft.effector_index(name) else {
            let known: Vec<&str> = ac.aircraft.effectors.iter().map(|e| e.name.as_str()).collect();
            return Err(Failure::new(VtolStatus::NotFound, format!("no effector `{name}` (the aircraft has: {})", known.join(", "))));
        };
        // SAFETY: the function's contract.
        unsafe { put(index, i, "index") }
    })
}

/// The name of effector `index` into `buffer` of `capacity` bytes.
///
/// # Safety
/// `aircraft` is a live handle; `buffer` points to `capacity` writable bytes.
#[no_mangle]
pub unsafe extern "C" fn vtol_aircraft_effector_name(
    aircraft: *const VtolAircraft,
    index: usize,
    buffer: *mut c_char,
    capacity: usize,
) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let ac = unsafe { get(aircraft, "aircraft") }?;
        let e = effector(&ac.aircraft, index)?;
        // SAFETY: the function's contract.
        unsafe { write_text(&e.name, buffer, capacity, "the effector name") }
    })
}

/// The kind and limits of effector `index` into `*info`.
///
/// # Safety
/// `aircraft` is a live handle; `info` points to a writable `VtolEffectorInfo`.
#[no_mangle]
pub unsafe extern "C" fn vtol_aircraft_effector_info(
    aircraft: *const VtolAircraft,
    index: usize,
    info: *mut VtolEffectorInfo,
) -> VtolStatus {
    use vtol_dynamics::description::EffectorKind as K;
    call(|| {
        // SAFETY: the function's contract.
        let ac = unsafe { get(aircraft, "aircraft") }?;
        let e = effector(&ac.aircraft, index)?;
        let kind = match e.kind {
            K::RotorSpeed => VtolEffectorKind::RotorSpeed,
            K::CollectivePitch => VtolEffectorKind::CollectivePitch,
            K::Thrust => VtolEffectorKind::Thrust,
            K::Tilt => VtolEffectorKind::Tilt,
            K::Translation => VtolEffectorKind::Translation,
            K::Deflection => VtolEffectorKind::Deflection,
        };
        let value = VtolEffectorInfo { kind, min: e.min, max: e.max, reference: e.reference, scale: e.scale };
        // SAFETY: the function's contract.
        unsafe { put(info, value, "info") }
    })
}

/// `value` of effector `index` in the aircraft file's unit (rpm, deg, ...) to SI, into `*si`.
///
/// # Safety
/// `aircraft` is a live handle; `si` points to a writable `double`.
#[no_mangle]
pub unsafe extern "C" fn vtol_aircraft_effector_to_si(aircraft: *const VtolAircraft, index: usize, value: f64, si: *mut f64) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let ac = unsafe { get(aircraft, "aircraft") }?;
        let e = effector(&ac.aircraft, index)?;
        // SAFETY: the function's contract.
        unsafe { put(si, e.to_si(value), "si") }
    })
}

/// The effector references (SI, effector order) into `out` of `len` entries (the effector
/// count): the commands a simulation holds before a trim.
///
/// # Safety
/// `aircraft` is a live handle; `out` points to `len` writable doubles.
#[no_mangle]
pub unsafe extern "C" fn vtol_aircraft_effector_references(aircraft: *const VtolAircraft, out: *mut f64, len: usize) -> VtolStatus {
    call(|| {
        // SAFETY: the function's contract.
        let (ac, out) = unsafe { (get(aircraft, "aircraft")?, values_mut(out, len, "out")?) };
        crate::boundary::exact_length("out", len, ac.aircraft.n_effectors())?;
        for (o, e) in out.iter_mut().zip(&ac.aircraft.effectors) {
            *o = e.reference;
        }
        Ok(())
    })
}

fn effector(ac: &Aircraft, index: usize) -> Result<&vtol_dynamics::model::Effector, Failure> {
    ac.effectors.get(index).ok_or_else(|| {
        Failure::new(
            VtolStatus::InvalidArgument,
            format!("effector index {index} is out of range (the aircraft has {} effectors)", ac.n_effectors()),
        )
    })
}

//! What every call across the boundary shares: the status codes, this thread's last error,
//! the guard that keeps panics on this side, and the checked reading of C pointers.

use std::cell::RefCell;
use std::ffi::{c_char, CStr, CString};
use std::panic::{self, AssertUnwindSafe};

use vtol_dynamics::simulation::SimulationError;

/// The outcome of a call. `Ok` is 0; every other value is an error whose message
/// [`vtol_last_error`] gives.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VtolStatus {
    /// Done.
    Ok = 0,
    /// A required pointer was null.
    NullPointer = 1,
    /// An argument is out of its range: not finite, not UTF-8, a bad time step, an index
    /// past the end, a value outside an effector's limits.
    InvalidArgument = 2,
    /// An array's stated length is not the one the aircraft needs (or a buffer is too small).
    Length = 3,
    /// The aircraft file cannot be read, parsed, validated or built.
    Aircraft = 4,
    /// The trim did not converge or gave a non-finite point.
    Trim = 5,
    /// A step gave a non-finite state; the state before it is kept.
    Diverged = 6,
    /// No effector of that name.
    NotFound = 7,
    /// A bug inside the engine (a panic, caught at the boundary).
    Panic = 8,
}

/// An error on its way to the caller: its status and its message.
pub(crate) struct Failure {
    pub(crate) status: VtolStatus,
    pub(crate) message: String,
}

impl Failure {
    pub(crate) fn new(status: VtolStatus, message: impl Into<String>) -> Self {
        Self { status, message: message.into() }
    }
}

impl From<SimulationError> for Failure {
    fn from(e: SimulationError) -> Self {
        let status = match &e {
            SimulationError::Read { .. } | SimulationError::Description(_) | SimulationError::Build { .. } => VtolStatus::Aircraft,
            SimulationError::Length { .. } => VtolStatus::Length,
            SimulationError::Trim(_) | SimulationError::NonFiniteTrim { .. } => VtolStatus::Trim,
            SimulationError::Diverged { .. } => VtolStatus::Diverged,
            SimulationError::UnknownEffector { .. } => VtolStatus::NotFound,
            _ => VtolStatus::InvalidArgument,
        };
        Failure::new(status, chain(&e))
    }
}

/// An error and its causes in one line: "outer: cause: root cause".
pub(crate) fn chain(e: &dyn std::error::Error) -> String {
    let mut s = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        s.push_str(": ");
        s.push_str(&c.to_string());
        cause = c.source();
    }
    s
}

thread_local! {
    /// The message of this thread's last failed call.
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

fn set_last_error(message: &str) {
    // An interior NUL would cut the C string: show it instead.
    let text = CString::new(message.replace('\0', "\\0")).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = text);
}

/// Runs the body of one exported function: its error or panic becomes a status and this
/// thread's last error; a success leaves the last error as it was.
pub(crate) fn call(body: impl FnOnce() -> Result<(), Failure>) -> VtolStatus {
    match panic::catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => VtolStatus::Ok,
        Ok(Err(f)) => {
            set_last_error(&f.message);
            f.status
        }
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".into());
            set_last_error(&format!("internal error (please report it): {what}"));
            VtolStatus::Panic
        }
    }
}

/// The message of this thread's last failed call (empty before the first failure), as a
/// NUL-terminated UTF-8 string. The pointer stays valid until the next failing call on this
/// thread; copy it to keep it.
#[no_mangle]
pub extern "C" fn vtol_last_error() -> *const c_char {
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// The library's version (the workspace version, e.g. "0.1.0"), a static NUL-terminated string.
#[no_mangle]
pub extern "C" fn vtol_version() -> *const c_char {
    const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), "\0");
    VERSION.as_ptr().cast()
}

/// A `&T` from a caller's pointer, or `NullPointer` naming `what`.
///
/// # Safety
/// `p` is null or points to a live `T` that nothing mutates for `'a`.
pub(crate) unsafe fn get<'a, T>(p: *const T, what: &str) -> Result<&'a T, Failure> {
    // SAFETY: the caller's contract: null or a valid, unaliased-for-writes `T`.
    unsafe { p.as_ref() }.ok_or_else(|| Failure::new(VtolStatus::NullPointer, format!("{what} is a null pointer")))
}

/// A `&mut T` from a caller's pointer, or `NullPointer` naming `what`.
///
/// # Safety
/// `p` is null or points to a live `T` that nothing else reads or writes for `'a`.
pub(crate) unsafe fn get_mut<'a, T>(p: *mut T, what: &str) -> Result<&'a mut T, Failure> {
    // SAFETY: the caller's contract: null or a valid `T` used by this call alone.
    unsafe { p.as_mut() }.ok_or_else(|| Failure::new(VtolStatus::NullPointer, format!("{what} is a null pointer")))
}

/// The UTF-8 text of a NUL-terminated C string.
///
/// # Safety
/// `p` is null or points to a NUL-terminated string that lives for `'a`.
pub(crate) unsafe fn text<'a>(p: *const c_char, what: &str) -> Result<&'a str, Failure> {
    if p.is_null() {
        return Err(Failure::new(VtolStatus::NullPointer, format!("{what} is a null pointer")));
    }
    // SAFETY: non-null, and the caller's contract makes it NUL-terminated and alive.
    let c = unsafe { CStr::from_ptr(p) };
    c.to_str().map_err(|e| Failure::new(VtolStatus::InvalidArgument, format!("{what} is not UTF-8 ({e})")))
}

/// `len` values from a caller's array (a null pointer is allowed only for `len` 0).
///
/// # Safety
/// `p` is null or points to `len` initialised `f64` that live and are not written for `'a`.
pub(crate) unsafe fn values<'a>(p: *const f64, len: usize, what: &str) -> Result<&'a [f64], Failure> {
    if p.is_null() {
        return if len == 0 { Ok(&[]) } else { Err(Failure::new(VtolStatus::NullPointer, format!("{what} is a null pointer"))) };
    }
    // SAFETY: non-null, and the caller's contract gives `len` readable values.
    Ok(unsafe { std::slice::from_raw_parts(p, len) })
}

/// A caller's output array of `len` values (null allowed only for `len` 0).
///
/// # Safety
/// `p` is null or points to `len` writable `f64` that nothing else uses for `'a`.
pub(crate) unsafe fn values_mut<'a>(p: *mut f64, len: usize, what: &str) -> Result<&'a mut [f64], Failure> {
    if p.is_null() {
        return if len == 0 { Ok(&mut []) } else { Err(Failure::new(VtolStatus::NullPointer, format!("{what} is a null pointer"))) };
    }
    // SAFETY: non-null, and the caller's contract gives `len` writable values used by us alone.
    Ok(unsafe { std::slice::from_raw_parts_mut(p, len) })
}

/// Checks that a caller's array has exactly `expected` entries.
pub(crate) fn exact_length(what: &str, got: usize, expected: usize) -> Result<(), Failure> {
    if got == expected {
        Ok(())
    } else {
        Err(Failure::new(VtolStatus::Length, format!("{what} has {got} entries, the aircraft needs {expected}")))
    }
}

/// Copies `s` with a final NUL into the caller's buffer of `capacity` bytes, or says how
/// large it must be.
///
/// # Safety
/// `buffer` is null or points to `capacity` writable bytes used by this call alone.
pub(crate) unsafe fn write_text(s: &str, buffer: *mut c_char, capacity: usize, what: &str) -> Result<(), Failure> {
    let needed = s.len() + 1;
    if capacity < needed {
        return Err(Failure::new(VtolStatus::Length, format!("{what} needs a buffer of {needed} bytes, got {capacity}")));
    }
    if buffer.is_null() {
        return Err(Failure::new(VtolStatus::NullPointer, format!("the buffer for {what} is a null pointer")));
    }
    // SAFETY: non-null with at least `needed` writable bytes (checked above), and `s` is
    // another allocation, so the regions do not overlap.
    unsafe {
        std::ptr::copy_nonoverlapping(s.as_ptr(), buffer.cast::<u8>(), s.len());
        *buffer.add(s.len()) = 0;
    }
    Ok(())
}

/// Stores a value through a caller's out-pointer.
///
/// # Safety
/// `out` is null or points to a writable `T` used by this call alone.
pub(crate) unsafe fn put<T: Copy>(out: *mut T, value: T, what: &str) -> Result<(), Failure> {
    // SAFETY: the caller's contract: null or a writable `T`.
    let slot = unsafe { get_mut(out, what) }?;
    *slot = value;
    Ok(())
}

/// Writes `items` into a caller's array of `len` entries, which must be exactly as many.
///
/// # Safety
/// `out` is null or points to `len` writable `T` used by this call alone.
pub(crate) unsafe fn fill<T: Copy>(out: *mut T, len: usize, items: impl ExactSizeIterator<Item = T>, what: &str) -> Result<(), Failure> {
    exact_length(what, len, items.len())?;
    if len == 0 {
        return Ok(());
    }
    if out.is_null() {
        return Err(Failure::new(VtolStatus::NullPointer, format!("{what} is a null pointer")));
    }
    // SAFETY: non-null with `len` writable entries by the caller's contract.
    let out = unsafe { std::slice::from_raw_parts_mut(out, len) };
    for (o, item) in out.iter_mut().zip(items) {
        *o = item;
    }
    Ok(())
}

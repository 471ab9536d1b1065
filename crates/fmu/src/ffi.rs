//! The 34 C functions of FMI 2.0 for co-simulation (common and co-simulation parts), as the
//! shared library exports them. Each is a thin layer over [`Instance`]: it checks its
//! pointers, runs the call inside `catch_unwind` (no panic crosses the C boundary: a panic
//! becomes `fmi2Error` and leaves the instance in the error state) and logs every failure
//! through the importer's logger callback.
//!
//! The FMU does not use the importer's memory callbacks (`canNotUseMemoryManagementFunctions`
//! is true in the modelDescription): Rust's allocator serves it.

use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use crate::instance::{Fmi2Status, Instance, Snapshot};
use crate::models::Failure;
use crate::variables::VarType;

/// `fmi2Component`.
pub type Fmi2Component = *mut c_void;
/// `fmi2FMUstate`.
pub type Fmi2FmuState = *mut c_void;
/// `fmi2ValueReference`.
pub type Fmi2ValueReference = c_uint;
/// `fmi2Boolean`.
pub type Fmi2Boolean = c_int;
/// `fmi2Status` as the C functions return it.
pub type Status = c_int;

/// `fmi2CallbackLogger`: (componentEnvironment, instanceName, status, category, message, ...).
pub type Fmi2Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct Fmi2CallbackFunctions {
    /// Logger; may be null (nothing is logged then).
    pub logger: Option<Fmi2Logger>,
    /// `allocateMemory` (not used).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// `freeMemory` (not used).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// `stepFinished` (not used: steps are synchronous).
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    /// `componentEnvironment`, handed back to the logger.
    pub component_environment: *mut c_void,
}

const FMI2_COSIMULATION: c_int = 1;
const OK: Status = Fmi2Status::Ok as Status;
const ERROR: Status = Fmi2Status::Error as Status;

/// The importer's logger, with what it needs to be called.
struct Log {
    name: CString,
    logger: Option<Fmi2Logger>,
    env: *mut c_void,
    logging_on: bool,
}

impl Log {
    fn log(&self, status: Fmi2Status, category: &str, message: &str) {
        let important = status >= Fmi2Status::Discard;
        let Some(logger) = self.logger else { return };
        if !(important || self.logging_on) {
            return;
        }
        let message = c_string(message);
        let category = c_string(category);
        // SAFETY: the logger is the importer's function pointer from fmi2Instantiate, called
        // with its own environment pointer, NUL-terminated strings that live across the call,
        // and a "%s" format that consumes exactly the one string argument that follows (so
        // a '%' in the message is never read as a format directive).
        unsafe {
            logger(
                self.env,
                self.name.as_ptr(),
                status as c_int,
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        }
    }
}

/// What the C side holds as `fmi2Component`.
struct Component {
    log: Log,
    instance: Instance,
}

fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).unwrap_or_default()
}

fn category(status: Fmi2Status) -> &'static str {
    match status {
        Fmi2Status::Discard => "logStatusDiscard",
        Fmi2Status::Warning => "logStatusWarning",
        Fmi2Status::Ok | Fmi2Status::Pending => "logAll",
        Fmi2Status::Error | Fmi2Status::Fatal => "logStatusError",
    }
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `f` on the component behind `c`, logs a failure under `call` and turns the result
/// into a status; a panic in `f` becomes `fmi2Error` with the panic's message.
fn with_component(
    c: Fmi2Component,
    call: &str,
    f: impl FnOnce(&mut Component) -> Result<(), Failure>,
) -> Status {
    if c.is_null() {
        return ERROR;
    }
    // SAFETY: a non-null fmi2Component is a pointer fmi2Instantiate returned from
    // Box::into_raw and fmi2FreeInstance has not freed yet (the importer's side of the FMI
    // contract), and FMI calls on one instance are not made concurrently, so this is the
    // only reference to the component for the duration of the call.
    let comp = unsafe { &mut *(c as *mut Component) };
    let result = catch_unwind(AssertUnwindSafe(|| f(&mut *comp)));
    match result {
        Ok(Ok(())) => OK,
        Ok(Err(failure)) => {
            let status = Fmi2Status::from(failure.severity);
            if status == Fmi2Status::Error {
                comp.instance.enter_error();
            }
            comp.log.log(
                status,
                category(status),
                &format!("{call}: {}", failure.message),
            );
            status as Status
        }
        Err(payload) => {
            comp.instance.enter_error();
            let message = format!(
                "{call}: internal error (a panic, caught at the FMI boundary): {}",
                panic_message(payload.as_ref())
            );
            comp.log.log(Fmi2Status::Error, "logStatusError", &message);
            ERROR
        }
    }
}

/// A slice from a C array pointer and length; an empty slice for length 0 (whatever the
/// pointer), an error for a null pointer with a non-zero length.
///
/// # Safety
/// A non-null `ptr` must point to `n` valid, initialized `T` that stay alive and unchanged
/// for `'a`.
unsafe fn slice<'a, T>(ptr: *const T, n: usize, what: &str) -> Result<&'a [T], Failure> {
    if n == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(Failure::error(format!("{what} is a null pointer")));
    }
    // SAFETY: non-null, and the caller guarantees n valid elements for 'a.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// As [`slice`], for an output array.
///
/// # Safety
/// A non-null `ptr` must point to `n` writable `T` not otherwise referenced for `'a`.
unsafe fn slice_mut<'a, T>(ptr: *mut T, n: usize, what: &str) -> Result<&'a mut [T], Failure> {
    if n == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() {
        return Err(Failure::error(format!("{what} is a null pointer")));
    }
    // SAFETY: non-null, and the caller guarantees n writable elements for 'a.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// A C string as UTF-8, or an error naming `what`.
///
/// # Safety
/// A non-null `ptr` must point to a NUL-terminated string.
unsafe fn str_arg<'a>(ptr: *const c_char, what: &str) -> Result<&'a str, String> {
    if ptr.is_null() {
        return Err(format!("{what} is a null pointer"));
    }
    // SAFETY: non-null and NUL-terminated per the caller.
    let s = unsafe { CStr::from_ptr(ptr) };
    s.to_str().map_err(|_| format!("{what} is not UTF-8"))
}

/// The folder a `file:` URI names (`file:///abs/path`, `file:/abs/path`,
/// `file://localhost/abs/path`), with `%XX` escapes decoded.
pub fn resource_dir(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file://localhost/")
        .map(|r| format!("/{r}"))
        .or_else(|| uri.strip_prefix("file:///").map(|r| format!("/{r}")))
        .or_else(|| uri.strip_prefix("file:/").map(|r| format!("/{r}")))
        .ok_or_else(|| format!("fmuResourceLocation `{uri}` is not a file: URI"))?;
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes
                .get(i + 1..i + 3)
                .filter(|h| h.iter().all(u8::is_ascii_hexdigit))
                .and_then(|h| std::str::from_utf8(h).ok());
            let v = hex
                .and_then(|h| u8::from_str_radix(h, 16).ok())
                .ok_or_else(|| format!("fmuResourceLocation `{uri}` has a bad %-escape"))?;
            out.push(v);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    let path = String::from_utf8(out)
        .map_err(|_| format!("fmuResourceLocation `{uri}` is not UTF-8 once decoded"))?;
    Ok(PathBuf::from(path))
}

/// `fmi2GetTypesPlatform`.
#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`.
#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2Instantiate`: reads `resources/`, checks the GUID; null on failure (logged).
///
/// # Safety
/// Strings must be NUL-terminated or null; `functions` must be null or point to a valid
/// `fmi2CallbackFunctions` (copied: it need not outlive the call).
#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    fmu_guid: *const c_char,
    fmu_resource_location: *const c_char,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: null or a valid struct, per the contract above; copied out.
        let callbacks = unsafe { functions.as_ref() }.copied();
        // SAFETY: null or NUL-terminated, per the contract above.
        let name = unsafe { str_arg(instance_name, "instanceName") }.unwrap_or("multiaxle");
        let log = Log {
            name: c_string(name),
            logger: callbacks.and_then(|f| f.logger),
            env: callbacks.map_or(std::ptr::null_mut(), |f| f.component_environment),
            logging_on: logging_on != 0,
        };
        let built = (|| {
            if fmu_type != FMI2_COSIMULATION {
                return Err(
                    "this FMU supports co-simulation only (fmuType = fmi2CoSimulation)".to_string(),
                );
            }
            // SAFETY: null or NUL-terminated, per the contract above.
            let guid = unsafe { str_arg(fmu_guid, "fmuGUID") }?;
            // SAFETY: as above.
            let uri = unsafe { str_arg(fmu_resource_location, "fmuResourceLocation") }?;
            Instance::new(&resource_dir(uri)?, guid)
        })();
        match built {
            Ok(instance) => {
                log.log(Fmi2Status::Ok, "logAll", "instantiated");
                Box::into_raw(Box::new(Component { log, instance })) as Fmi2Component
            }
            Err(message) => {
                let message = format!("fmi2Instantiate: {message}");
                log.log(Fmi2Status::Error, "logStatusError", &message);
                std::ptr::null_mut()
            }
        }
    }));
    outcome.unwrap_or(std::ptr::null_mut())
}

/// `fmi2FreeInstance`.
///
/// # Safety
/// `c` must be null or a component from `fmi2Instantiate` not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: per the contract, `c` came from Box::into_raw in fmi2Instantiate and is freed
    // only here, once.
    let comp = unsafe { Box::from_raw(c as *mut Component) };
    let _ = catch_unwind(AssertUnwindSafe(move || drop(comp)));
}

/// `fmi2SetDebugLogging`: categories are not filtered; `loggingOn` switches the messages
/// below `fmi2Discard` on or off.
///
/// # Safety
/// `c` must be null or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    _n_categories: usize,
    _categories: *const *const c_char,
) -> Status {
    with_component(c, "fmi2SetDebugLogging", |comp| {
        comp.log.logging_on = logging_on != 0;
        Ok(())
    })
}

/// `fmi2SetupExperiment`.
///
/// # Safety
/// `c` must be null or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: f64,
    start_time: f64,
    stop_time_defined: Fmi2Boolean,
    stop_time: f64,
) -> Status {
    with_component(c, "fmi2SetupExperiment", |comp| {
        let stop = (stop_time_defined != 0).then_some(stop_time);
        comp.instance.setup_experiment(start_time, stop)
    })
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// `c` must be null or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Status {
    with_component(c, "fmi2EnterInitializationMode", |comp| {
        comp.instance.enter_initialization()
    })
}

/// `fmi2ExitInitializationMode`: the model is built here from the parameters.
///
/// # Safety
/// `c` must be null or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Status {
    with_component(c, "fmi2ExitInitializationMode", |comp| {
        comp.instance.exit_initialization()
    })
}

/// `fmi2Terminate`.
///
/// # Safety
/// `c` must be null or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Status {
    with_component(c, "fmi2Terminate", |comp| comp.instance.terminate())
}

/// `fmi2Reset`.
///
/// # Safety
/// `c` must be null or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Status {
    with_component(c, "fmi2Reset", |comp| comp.instance.reset())
}

/// Reads `nvr` values of type `ty` into `write`, one f64 at a time.
///
/// # Safety
/// `vr` must be null or point to `nvr` value references.
unsafe fn get_values(
    comp: &mut Component,
    ty: VarType,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    mut write: impl FnMut(usize, f64),
) -> Result<(), Failure> {
    // SAFETY: per this function's contract.
    let vrs = unsafe { slice(vr, nvr, "vr") }?;
    let mut out = vec![0.0; vrs.len()];
    comp.instance.get(ty, vrs, &mut out)?;
    for (i, v) in out.into_iter().enumerate() {
        write(i, v);
    }
    Ok(())
}

/// `fmi2GetReal`.
///
/// # Safety
/// `c` must be null or a live component; `vr` and `value` must be null or point to `nvr`
/// elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut f64,
) -> Status {
    with_component(c, "fmi2GetReal", |comp| {
        // SAFETY: per this function's contract.
        let out = unsafe { slice_mut(value, nvr, "value") }?;
        // SAFETY: per this function's contract.
        unsafe { get_values(comp, VarType::Real, vr, nvr, |i, v| out[i] = v) }
    })
}

/// `fmi2GetInteger`.
///
/// # Safety
/// As [`fmi2GetReal`].
#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut c_int,
) -> Status {
    with_component(c, "fmi2GetInteger", |comp| {
        // SAFETY: per this function's contract.
        let out = unsafe { slice_mut(value, nvr, "value") }?;
        // SAFETY: per this function's contract.
        unsafe { get_values(comp, VarType::Integer, vr, nvr, |i, v| out[i] = v as c_int) }
    })
}

/// `fmi2GetBoolean`.
///
/// # Safety
/// As [`fmi2GetReal`].
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Boolean,
) -> Status {
    with_component(c, "fmi2GetBoolean", |comp| {
        // SAFETY: per this function's contract.
        let out = unsafe { slice_mut(value, nvr, "value") }?;
        // SAFETY: per this function's contract.
        unsafe {
            get_values(comp, VarType::Boolean, vr, nvr, |i, v| {
                out[i] = c_int::from(v != 0.0)
            })
        }
    })
}

/// `fmi2GetString`: the FMUs have no string variables.
///
/// # Safety
/// `c` must be null or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *mut *const c_char,
) -> Status {
    with_component(c, "fmi2GetString", |_| no_strings(nvr))
}

fn no_strings(nvr: usize) -> Result<(), Failure> {
    if nvr == 0 {
        Ok(())
    } else {
        Err(Failure::error("this FMU has no String variables"))
    }
}

/// Sets `nvr` values of type `ty` from `read`.
///
/// # Safety
/// `vr` must be null or point to `nvr` value references.
unsafe fn set_values(
    comp: &mut Component,
    ty: VarType,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    read: impl Fn(usize) -> f64,
) -> Result<(), Failure> {
    // SAFETY: per this function's contract.
    let vrs = unsafe { slice(vr, nvr, "vr") }?;
    let values: Vec<f64> = (0..vrs.len()).map(read).collect();
    comp.instance.set(ty, vrs, &values)
}

/// `fmi2SetReal`.
///
/// # Safety
/// `c` must be null or a live component; `vr` and `value` must be null or point to `nvr`
/// elements.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const f64,
) -> Status {
    with_component(c, "fmi2SetReal", |comp| {
        // SAFETY: per this function's contract.
        let v = unsafe { slice(value, nvr, "value") }?;
        // SAFETY: per this function's contract.
        unsafe { set_values(comp, VarType::Real, vr, nvr, |i| v[i]) }
    })
}

/// `fmi2SetInteger`.
///
/// # Safety
/// As [`fmi2SetReal`].
#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const c_int,
) -> Status {
    with_component(c, "fmi2SetInteger", |comp| {
        // SAFETY: per this function's contract.
        let v = unsafe { slice(value, nvr, "value") }?;
        // SAFETY: per this function's contract.
        unsafe { set_values(comp, VarType::Integer, vr, nvr, |i| f64::from(v[i])) }
    })
}

/// `fmi2SetBoolean`: any non-zero value is true.
///
/// # Safety
/// As [`fmi2SetReal`].
#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Boolean,
) -> Status {
    with_component(c, "fmi2SetBoolean", |comp| {
        // SAFETY: per this function's contract.
        let v = unsafe { slice(value, nvr, "value") }?;
        // SAFETY: per this function's contract.
        unsafe {
            set_values(comp, VarType::Boolean, vr, nvr, |i| {
                f64::from(u8::from(v[i] != 0))
            })
        }
    })
}

/// `fmi2SetString`: the FMUs have no string variables.
///
/// # Safety
/// `c` must be null or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    nvr: usize,
    _value: *const *const c_char,
) -> Status {
    with_component(c, "fmi2SetString", |_| no_strings(nvr))
}

/// `fmi2GetFMUstate`: a copy of the instance's state (`*state` is replaced; a state passed
/// in is overwritten in place).
///
/// # Safety
/// `c` must be null or a live component; `state` must be null or point to null or to a
/// state from this function not yet freed.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Status {
    with_component(c, "fmi2GetFMUstate", |comp| {
        if state.is_null() {
            return Err(Failure::error("FMUstate is a null pointer"));
        }
        let snap = comp.instance.snapshot()?;
        // SAFETY: non-null, and points to null or a live Box<Snapshot> per the contract.
        let slot = unsafe { &mut *state };
        if slot.is_null() {
            *slot = Box::into_raw(Box::new(snap)) as Fmi2FmuState;
        } else {
            // SAFETY: a non-null state is a Box<Snapshot> from this function, not yet freed.
            unsafe { *(*slot as *mut Snapshot) = snap };
        }
        Ok(())
    })
}

/// `fmi2SetFMUstate`.
///
/// # Safety
/// `c` must be null or a live component; `state` null or a live state.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Status {
    with_component(c, "fmi2SetFMUstate", |comp| {
        if state.is_null() {
            return Err(Failure::error("FMUstate is a null pointer"));
        }
        // SAFETY: a non-null state is a live Box<Snapshot> from fmi2GetFMUstate.
        let snap = unsafe { &*(state as *const Snapshot) };
        comp.instance.restore(snap)
    })
}

/// `fmi2FreeFMUstate`: frees `*state` and sets it to null.
///
/// # Safety
/// `c` must be null or a live component; `state` null or pointing to null or a live state.
#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Status {
    with_component(c, "fmi2FreeFMUstate", |_| {
        if state.is_null() {
            return Ok(());
        }
        // SAFETY: non-null, pointing to null or a Box<Snapshot> not yet freed.
        let slot = unsafe { &mut *state };
        if !slot.is_null() {
            // SAFETY: a live Box<Snapshot> from fmi2GetFMUstate, freed only here.
            drop(unsafe { Box::from_raw(*slot as *mut Snapshot) });
            *slot = std::ptr::null_mut();
        }
        Ok(())
    })
}

fn no_serialization() -> Result<(), Failure> {
    Err(Failure::error(
        "FMU states cannot be serialized (canSerializeFMUstate = false); fmi2GetFMUstate and \
         fmi2SetFMUstate keep them in memory",
    ))
}

/// `fmi2SerializedFMUstateSize`: not supported.
///
/// # Safety
/// `c` must be null or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    _state: Fmi2FmuState,
    _size: *mut usize,
) -> Status {
    with_component(c, "fmi2SerializedFMUstateSize", |_| no_serialization())
}

/// `fmi2SerializeFMUstate`: not supported.
///
/// # Safety
/// `c` must be null or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    _state: Fmi2FmuState,
    _bytes: *mut c_char,
    _size: usize,
) -> Status {
    with_component(c, "fmi2SerializeFMUstate", |_| no_serialization())
}

/// `fmi2DeSerializeFMUstate`: not supported.
///
/// # Safety
/// `c` must be null or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    _bytes: *const c_char,
    _size: usize,
    _state: *mut Fmi2FmuState,
) -> Status {
    with_component(c, "fmi2DeSerializeFMUstate", |_| no_serialization())
}

/// `fmi2GetDirectionalDerivative`: not provided.
///
/// # Safety
/// `c` must be null or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    _unknown: *const Fmi2ValueReference,
    _n_unknown: usize,
    _known: *const Fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const f64,
    _dv_unknown: *mut f64,
) -> Status {
    with_component(c, "fmi2GetDirectionalDerivative", |_| {
        Err(Failure::error(
            "directional derivatives are not provided (providesDirectionalDerivative = false)",
        ))
    })
}

/// `fmi2SetRealInputDerivatives`: not supported (inputs are held over a step).
///
/// # Safety
/// `c` must be null or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    nvr: usize,
    _order: *const c_int,
    _value: *const f64,
) -> Status {
    with_component(c, "fmi2SetRealInputDerivatives", |_| {
        if nvr == 0 {
            Ok(())
        } else {
            Err(Failure::error(
                "input derivatives are not used (canInterpolateInputs = false)",
            ))
        }
    })
}

/// `fmi2GetRealOutputDerivatives`: not supported.
///
/// # Safety
/// `c` must be null or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    nvr: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> Status {
    with_component(c, "fmi2GetRealOutputDerivatives", |_| {
        if nvr == 0 {
            Ok(())
        } else {
            Err(Failure::error(
                "output derivatives are not provided (maxOutputDerivativeOrder = 0)",
            ))
        }
    })
}

/// `fmi2DoStep`: advances from `current` by `step` \[s\]; synchronous.
///
/// # Safety
/// `c` must be null or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    current: f64,
    step: f64,
    _no_set_fmu_state_prior: Fmi2Boolean,
) -> Status {
    with_component(c, "fmi2DoStep", |comp| comp.instance.do_step(current, step))
}

/// `fmi2CancelStep`: steps are synchronous, so there is none to cancel.
///
/// # Safety
/// `c` must be null or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Status {
    with_component(c, "fmi2CancelStep", |_| {
        Err(Failure::error(
            "steps are synchronous: there is no step to cancel",
        ))
    })
}

const STATUS_KIND_DO_STEP: c_int = 0;
const STATUS_KIND_LAST_SUCCESSFUL_TIME: c_int = 2;
const STATUS_KIND_TERMINATED: c_int = 3;

fn unknown_status_kind(kind: c_int) -> Result<(), Failure> {
    Err(Failure::error(format!(
        "status kind {kind} is not available from this function"
    )))
}

/// Writes `v` through the non-null pointer `out`.
///
/// # Safety
/// `out` must be null or valid for a write of `T`.
unsafe fn put<T>(out: *mut T, v: T) -> Result<(), Failure> {
    if out.is_null() {
        return Err(Failure::error("value is a null pointer"));
    }
    // SAFETY: non-null and writable per the contract.
    unsafe { out.write(v) };
    Ok(())
}

/// `fmi2GetStatus`: `fmi2DoStepStatus` is always `fmi2OK` (synchronous steps).
///
/// # Safety
/// `c` must be null or a live component; `value` null or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: Fmi2Component, kind: c_int, value: *mut c_int) -> Status {
    with_component(c, "fmi2GetStatus", |_| match kind {
        // SAFETY: per this function's contract.
        STATUS_KIND_DO_STEP => unsafe { put(value, OK) },
        _ => unknown_status_kind(kind),
    })
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` \[s\].
///
/// # Safety
/// `c` must be null or a live component; `value` null or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut f64,
) -> Status {
    with_component(c, "fmi2GetRealStatus", |comp| match kind {
        // SAFETY: per this function's contract.
        STATUS_KIND_LAST_SUCCESSFUL_TIME => unsafe {
            put(value, comp.instance.last_successful_time_s())
        },
        _ => unknown_status_kind(kind),
    })
}

/// `fmi2GetIntegerStatus`: none available.
///
/// # Safety
/// `c` must be null or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Fmi2Component,
    kind: c_int,
    _value: *mut c_int,
) -> Status {
    with_component(c, "fmi2GetIntegerStatus", |_| unknown_status_kind(kind))
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` (the vehicle's run has ended).
///
/// # Safety
/// `c` must be null or a live component; `value` null or writable.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    kind: c_int,
    value: *mut Fmi2Boolean,
) -> Status {
    with_component(c, "fmi2GetBooleanStatus", |comp| match kind {
        // SAFETY: per this function's contract.
        STATUS_KIND_TERMINATED => unsafe { put(value, c_int::from(comp.instance.terminated())) },
        _ => unknown_status_kind(kind),
    })
}

/// `fmi2GetStringStatus`: none available.
///
/// # Safety
/// `c` must be null or a live component.
#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Fmi2Component,
    kind: c_int,
    _value: *mut *const c_char,
) -> Status {
    with_component(c, "fmi2GetStringStatus", |_| unknown_status_kind(kind))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::instance::Phase;
    use crate::resources::write_resources;
    use crate::FmuKind;

    #[test]
    fn a_panic_becomes_fmi2error_and_the_error_state() {
        let dir = std::env::temp_dir().join(format!("multiaxle-fmu-panic-{}", std::process::id()));
        write_resources(FmuKind::Controller, "car-2axle", None, &dir).unwrap();
        let res = crate::resources::Resources::load(&dir).unwrap();
        let _ = std::fs::remove_dir_all(&dir);
        let comp = Box::into_raw(Box::new(Component {
            log: Log {
                name: c_string("t"),
                logger: None,
                env: std::ptr::null_mut(),
                logging_on: false,
            },
            instance: Instance::from_resources(std::sync::Arc::new(res)),
        }));
        let status = with_component(comp as Fmi2Component, "test", |_| panic!("boom"));
        assert_eq!(status, ERROR);
        // SAFETY: the live component made above, no other reference to it.
        assert_eq!(unsafe { &*comp }.instance.phase(), Phase::Error);
        // SAFETY: freed once.
        unsafe { fmi2FreeInstance(comp as Fmi2Component) };
    }

    #[test]
    fn resource_uris_in_their_usual_forms() {
        for (uri, path) in [
            ("file:///tmp/a%20b/resources", "/tmp/a b/resources"),
            ("file:/tmp/x/resources/", "/tmp/x/resources/"),
            ("file://localhost/tmp/x", "/tmp/x"),
        ] {
            assert_eq!(resource_dir(uri).unwrap(), PathBuf::from(path), "{uri}");
        }
        for bad in [
            "/tmp/x",
            "http://host/x",
            "file:///a%2",
            "file:///a%zz",
            "file:///a%+1",
        ] {
            assert!(resource_dir(bad).is_err(), "{bad}");
        }
    }
}

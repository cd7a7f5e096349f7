//! The FMI 2.0 Co-Simulation C interface over [`Instance`]. Every function catches panics
//! (a host never crashes through us) and reports errors through the host's logger with
//! status `fmi2Error`.

#![allow(non_snake_case, non_camel_case_types, clippy::missing_safety_doc)]

use crate::instance::{Instance, Phase, StepOutcome};
use crate::variables::Kind;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

type fmi2Status = c_int;
const OK: fmi2Status = 0;
const DISCARD: fmi2Status = 2;
const ERROR: fmi2Status = 3;
const FATAL: fmi2Status = 4;

type Logger = unsafe extern "C" fn(*mut c_void, *const c_char, fmi2Status, *const c_char, *const c_char, ...);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct fmi2CallbackFunctions {
    logger: Option<Logger>,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, fmi2Status)>,
    component_environment: *mut c_void,
}

/// An instance with what it needs to talk to its host.
struct Component {
    name: CString,
    logger: Option<Logger>,
    env: *mut c_void,
    debug: bool,
    inner: Instance,
}

/// Hands a message to the host's logger, if it gave one.
fn log_to(logger: Option<Logger>, env: *mut c_void, name: &CStr, status: fmi2Status, category: &str, message: &str) {
    if let Some(logger) = logger {
        let cat = CString::new(category).unwrap_or_default();
        let msg = CString::new(message.replace('\0', " ")).unwrap_or_default();
        // SAFETY: the host's logger with a printf format "%s" and one C string.
        unsafe { logger(env, name.as_ptr(), status, cat.as_ptr(), c"%s".as_ptr(), msg.as_ptr()) };
    }
}

impl Component {
    fn log(&self, status: fmi2Status, category: &str, message: &str) {
        log_to(self.logger, self.env, &self.name, status, category, message);
    }

    /// An error's status, logged.
    fn fail(&self, message: &str) -> fmi2Status {
        self.log(ERROR, "logStatusError", message);
        ERROR
    }
}

unsafe fn text(p: *const c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        CStr::from_ptr(p).to_string_lossy().into_owned()
    }
}

/// A `file:` URI of the resources folder as a path.
fn resource_path(uri: &str) -> PathBuf {
    let rest = uri
        .strip_prefix("file://localhost")
        .or_else(|| uri.strip_prefix("file://"))
        .or_else(|| uri.strip_prefix("file:"))
        .unwrap_or(uri);
    // Percent-decoding.
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).ok().and_then(|h| u8::from_str_radix(h, 16).ok());
            if let Some(b) = hex {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    PathBuf::from(String::from_utf8_lossy(&out).into_owned())
}

/// Runs `f` on the component, catching panics.
unsafe fn with(c: *mut c_void, f: impl FnOnce(&mut Component) -> fmi2Status) -> fmi2Status {
    if c.is_null() {
        return ERROR;
    }
    match catch_unwind(AssertUnwindSafe(|| f(&mut *(c as *mut Component)))) {
        Ok(s) => s,
        Err(_) => {
            (*(c as *const Component)).log(FATAL, "logStatusFatal", "internal error (a panic in the retarder library)");
            FATAL
        }
    }
}

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const fmi2CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> *mut c_void {
    let r = catch_unwind(AssertUnwindSafe(|| {
        let name = CString::new(text(instance_name)).unwrap_or_default();
        let (logger, env) = if functions.is_null() {
            (None, std::ptr::null_mut())
        } else {
            ((*functions).logger, (*functions).component_environment)
        };
        let log = |msg: &str| log_to(logger, env, &name, ERROR, "logStatusError", msg);
        if fmu_type != 1 {
            log("this FMU is for co-simulation only (fmi2CoSimulation)");
            return std::ptr::null_mut();
        }
        let resources = resource_path(&text(resource_location));
        match Instance::new(&text(guid), &resources) {
            Ok(inner) => {
                Box::into_raw(Box::new(Component { name: name.clone(), logger, env, debug: logging_on != 0, inner }))
                    as *mut c_void
            }
            Err(e) => {
                log(&e);
                std::ptr::null_mut()
            }
        }
    }));
    r.unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: *mut c_void) {
    if !c.is_null() {
        let _ = catch_unwind(|| drop(Box::from_raw(c as *mut Component)));
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: *mut c_void,
    on: c_int,
    _n: usize,
    _categories: *const *const c_char,
) -> fmi2Status {
    with(c, |comp| {
        comp.debug = on != 0;
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: *mut c_void,
    _tolerance_defined: c_int,
    _tolerance: f64,
    start: f64,
    stop_defined: c_int,
    stop: f64,
) -> fmi2Status {
    with(c, |comp| match comp.inner.setup(start, (stop_defined != 0).then_some(stop)) {
        Ok(()) => OK,
        Err(e) => comp.fail(&e),
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: *mut c_void) -> fmi2Status {
    with(c, |comp| match comp.inner.enter_initialization() {
        Ok(()) => OK,
        Err(e) => comp.fail(&e),
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: *mut c_void) -> fmi2Status {
    with(c, |comp| match comp.inner.exit_initialization() {
        Ok(()) => OK,
        Err(e) => comp.fail(&e),
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: *mut c_void) -> fmi2Status {
    with(c, |comp| {
        comp.inner.phase = Phase::Terminated;
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: *mut c_void) -> fmi2Status {
    with(c, |comp| {
        comp.inner.reset();
        OK
    })
}

unsafe fn get_values(
    c: *mut c_void,
    vr: *const u32,
    n: usize,
    kind: Kind,
    mut put: impl FnMut(usize, f64),
) -> fmi2Status {
    with(c, |comp| {
        if n > 0 && vr.is_null() {
            return comp.fail("null value-reference array");
        }
        for k in 0..n {
            match comp.inner.get(*vr.add(k), kind) {
                Ok(v) => put(k, v),
                Err(e) => return comp.fail(&e),
            }
        }
        OK
    })
}

unsafe fn set_values(c: *mut c_void, vr: *const u32, n: usize, kind: Kind, get: impl Fn(usize) -> f64) -> fmi2Status {
    with(c, |comp| {
        if n > 0 && vr.is_null() {
            return comp.fail("null value-reference array");
        }
        for k in 0..n {
            if let Err(e) = comp.inner.set(*vr.add(k), kind, get(k)) {
                return comp.fail(&e);
            }
        }
        OK
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(c: *mut c_void, vr: *const u32, n: usize, value: *mut f64) -> fmi2Status {
    get_values(c, vr, n, Kind::Real, |k, v| *value.add(k) = v)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(c: *mut c_void, vr: *const u32, n: usize, value: *mut c_int) -> fmi2Status {
    get_values(c, vr, n, Kind::Integer, |k, v| *value.add(k) = v as c_int)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(c: *mut c_void, vr: *const u32, n: usize, value: *mut c_int) -> fmi2Status {
    get_values(c, vr, n, Kind::Boolean, |k, v| *value.add(k) = c_int::from(v != 0.0))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: *mut c_void,
    _vr: *const u32,
    n: usize,
    _value: *mut *const c_char,
) -> fmi2Status {
    with(c, |comp| if n == 0 { OK } else { comp.fail("this FMU has no String variables") })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(c: *mut c_void, vr: *const u32, n: usize, value: *const f64) -> fmi2Status {
    set_values(c, vr, n, Kind::Real, |k| *value.add(k))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(c: *mut c_void, vr: *const u32, n: usize, value: *const c_int) -> fmi2Status {
    set_values(c, vr, n, Kind::Integer, |k| f64::from(*value.add(k)))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(c: *mut c_void, vr: *const u32, n: usize, value: *const c_int) -> fmi2Status {
    set_values(c, vr, n, Kind::Boolean, |k| if *value.add(k) != 0 { 1.0 } else { 0.0 })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: *mut c_void,
    _vr: *const u32,
    n: usize,
    _value: *const *const c_char,
) -> fmi2Status {
    with(c, |comp| if n == 0 { OK } else { comp.fail("this FMU has no String variables") })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(c: *mut c_void, t: f64, h: f64, _no_prior: c_int) -> fmi2Status {
    with(c, |comp| match comp.inner.do_step(t, h) {
        Ok(StepOutcome::Done) => OK,
        Ok(StepOutcome::Ended(why)) => {
            comp.log(DISCARD, "logStatusDiscard", &why);
            DISCARD
        }
        Err(e) => comp.fail(&e),
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: *mut c_void) -> fmi2Status {
    with(c, |comp| comp.fail("fmi2CancelStep: steps are not asynchronous"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: *mut c_void, _kind: c_int, _value: *mut c_int) -> fmi2Status {
    with(c, |comp| comp.fail("fmi2GetStatus: no asynchronous step to ask about"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: *mut c_void, kind: c_int, value: *mut f64) -> fmi2Status {
    // fmi2LastSuccessfulTime = 2.
    with(c, |comp| {
        if kind == 2 && !value.is_null() {
            *value = comp.inner.time;
            OK
        } else {
            DISCARD
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: *mut c_void, _kind: c_int, _value: *mut c_int) -> fmi2Status {
    with(c, |_| DISCARD)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: *mut c_void, kind: c_int, value: *mut c_int) -> fmi2Status {
    // fmi2Terminated = 3: the run ended (route end, stop, duration).
    with(c, |comp| {
        if kind == 3 && !value.is_null() {
            *value = c_int::from(comp.inner.ended);
            OK
        } else {
            DISCARD
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(c: *mut c_void, _kind: c_int, _value: *mut *const c_char) -> fmi2Status {
    with(c, |_| DISCARD)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: *mut c_void,
    _vr: *const u32,
    _n: usize,
    _order: *const c_int,
    _v: *const f64,
) -> fmi2Status {
    with(c, |comp| comp.fail("input derivatives are not used (canInterpolateInputs = false)"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: *mut c_void,
    _vr: *const u32,
    _n: usize,
    _order: *const c_int,
    _v: *mut f64,
) -> fmi2Status {
    with(c, |comp| comp.fail("output derivatives are not provided (maxOutputDerivativeOrder = 0)"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: *mut c_void, _state: *mut *mut c_void) -> fmi2Status {
    with(c, |comp| comp.fail("canGetAndSetFMUstate = false"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: *mut c_void, _state: *mut c_void) -> fmi2Status {
    with(c, |comp| comp.fail("canGetAndSetFMUstate = false"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: *mut c_void, _state: *mut *mut c_void) -> fmi2Status {
    with(c, |comp| comp.fail("canGetAndSetFMUstate = false"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: *mut c_void,
    _state: *mut c_void,
    _size: *mut usize,
) -> fmi2Status {
    with(c, |comp| comp.fail("canSerializeFMUstate = false"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: *mut c_void,
    _state: *mut c_void,
    _bytes: *mut c_char,
    _size: usize,
) -> fmi2Status {
    with(c, |comp| comp.fail("canSerializeFMUstate = false"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: *mut c_void,
    _bytes: *const c_char,
    _size: usize,
    _state: *mut *mut c_void,
) -> fmi2Status {
    with(c, |comp| comp.fail("canSerializeFMUstate = false"))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: *mut c_void,
    _u: *const u32,
    _nu: usize,
    _z: *const u32,
    _nz: usize,
    _dv: *const f64,
    _dz: *mut f64,
) -> fmi2Status {
    with(c, |comp| comp.fail("providesDirectionalDerivative = false"))
}

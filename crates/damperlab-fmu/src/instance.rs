//! What both FMI versions share around a [`Slave`]: loading the build sheet from
//! the resources, the token check, logging through the importer's callback, the
//! state checks, and the panic barrier of every entry point.

use crate::cosim::{Slave, State};
use crate::sheet::build_from_text;
use crate::token::instantiation_token;
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

/// FMI 2.0 logger: `void logger(env, instanceName, status, category, message, ...)`.
pub type Fmi2Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);
/// FMI 3.0 logger: `void logMessage(instanceEnvironment, status, category, message)`.
pub type Fmi3Logger = unsafe extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

/// Status codes, numerically identical in FMI 2.0 and 3.0.
pub const OK: c_int = 0;
pub const WARNING: c_int = 1;
pub const ERROR: c_int = 3;
pub const FATAL: c_int = 4;

/// Where log messages go.
pub enum Logger {
    Fmi2 {
        cb: Option<Fmi2Logger>,
        env: *mut c_void,
    },
    Fmi3 {
        cb: Option<Fmi3Logger>,
        env: *mut c_void,
    },
}

/// One FMU instance as the importer holds it (behind an opaque pointer).
pub struct Instance {
    pub slave: Slave,
    pub logger: Logger,
    pub logging_on: bool,
    /// Instance name as a C string (never empty: `"damperlab"` stands in).
    pub name: CString,
}

impl Instance {
    /// Sends a message to the importer's logger. Errors are always sent; other
    /// messages only with debug logging on.
    pub fn log(&self, status: c_int, category: &str, message: &str) {
        if status < ERROR && !self.logging_on {
            return;
        }
        send(&self.logger, &self.name, status, category, message);
    }

    /// Logs `message` as an error and returns the error status.
    pub fn fail(&mut self, message: &str) -> c_int {
        self.log(ERROR, "logStatusError", message);
        ERROR
    }

    /// Checks that `function` may be called in the current state.
    pub fn allow(&mut self, function: &str, states: &[State]) -> Result<(), c_int> {
        if states.contains(&self.slave.state) {
            Ok(())
        } else {
            let allowed: Vec<&str> = states.iter().map(|s| s.name()).collect();
            let msg = format!(
                "{function} is not allowed in state {} (allowed in: {})",
                self.slave.state.name(),
                allowed.join(", ")
            );
            Err(self.fail(&msg))
        }
    }
}

/// Sends one message (the text goes through `"%s"`, never as a format string).
pub fn send(logger: &Logger, name: &CStr, status: c_int, category: &str, message: &str) {
    let category = CString::new(category.replace('\0', " ")).unwrap_or_default();
    let message = CString::new(message.replace('\0', " ")).unwrap_or_default();
    // SAFETY: the callbacks are the importer's, called with valid C strings that
    // live across the call; FMI 2.0's logger is printf-like, given "%s" + one string.
    unsafe {
        match logger {
            Logger::Fmi2 { cb: Some(cb), env } => cb(
                *env,
                name.as_ptr(),
                status,
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            ),
            Logger::Fmi3 { cb: Some(cb), env } => {
                cb(*env, status, category.as_ptr(), message.as_ptr())
            }
            _ => {}
        }
    }
}

/// The instance name from a C string: NULL or empty becomes `"damperlab"`.
///
/// # Safety
/// `name` is NULL or a NUL-terminated string.
pub unsafe fn instance_name(name: *const c_char) -> CString {
    if name.is_null() {
        return c"damperlab".to_owned();
    }
    // SAFETY: non-null and NUL-terminated per the FMI contract.
    let s = unsafe { CStr::from_ptr(name) };
    if s.is_empty() {
        c"damperlab".to_owned()
    } else {
        s.to_owned()
    }
}

/// A C string argument as text (`None` for NULL or invalid UTF-8).
///
/// # Safety
/// `s` is NULL or a NUL-terminated string.
pub unsafe fn text<'a>(s: *const c_char) -> Option<&'a str> {
    if s.is_null() {
        None
    } else {
        // SAFETY: non-null and NUL-terminated per the FMI contract.
        unsafe { CStr::from_ptr(s) }.to_str().ok()
    }
}

/// The folder of a `file:` URI (FMI 2.0 `fmuResourceLocation`): `file:///a/b`,
/// `file://localhost/a/b` and `file:/a/b`, with `%XX` escapes decoded.
pub fn path_from_file_uri(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| format!("resource location '{uri}' is not a file: URI"))?;
    let rest = if let Some(r) = rest.strip_prefix("//") {
        let slash = r.find('/').unwrap_or(r.len());
        let host = &r[..slash];
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return Err(format!(
                "resource location '{uri}' names host '{host}': only local files are supported"
            ));
        }
        &r[slash..]
    } else {
        rest
    };
    let bytes = rest.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' && i + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[i + 1..i + 3]).unwrap_or("zz");
            if let Ok(b) = u8::from_str_radix(hex, 16) {
                out.push(b);
                i += 3;
                continue;
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    let s = String::from_utf8(out)
        .map_err(|_| format!("resource location '{uri}' is not valid UTF-8 after decoding"))?;
    if s.is_empty() {
        return Err(format!("resource location '{uri}' names no folder"));
    }
    Ok(PathBuf::from(s))
}

/// Builds the slave from `<resources>/damper.toml` after checking the token.
pub fn load(resources: &Path, token: Option<&str>) -> Result<Slave, String> {
    let sheet = resources.join("damper.toml");
    let text = std::fs::read_to_string(&sheet)
        .map_err(|e| format!("cannot read the build sheet {}: {e}", sheet.display()))?;
    let expected = instantiation_token(&text);
    match token {
        Some(t) if t == expected => {}
        Some(t) => {
            return Err(format!(
                "GUID/instantiation token '{t}' does not match this FMU's '{expected}' \
                 (modelDescription.xml and resources/damper.toml do not belong together)"
            ))
        }
        None => return Err("GUID/instantiation token is NULL".to_string()),
    }
    let built = build_from_text(&text).map_err(|e| format!("{}: {e}", sheet.display()))?;
    Ok(Slave::new(built.model)?.with_sheet(&text, built.oil_temperature))
}

/// Runs `f`, turning a panic into `on_panic` (a panic must not cross the C ABI).
pub fn guard<T>(on_panic: T, f: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(on_panic)
}

/// Runs `f` on the instance behind `ptr`: NULL gives `ERROR`, a panic `FATAL`
/// (and the instance goes to the error state).
///
/// # Safety
/// `ptr` is NULL or a pointer returned by this library's instantiate and not freed.
pub unsafe fn with_instance(ptr: *mut c_void, f: impl FnOnce(&mut Instance) -> c_int) -> c_int {
    if ptr.is_null() {
        return ERROR;
    }
    // SAFETY: per the contract above, ptr is a live Box<Instance> the importer
    // does not use concurrently (FMI forbids concurrent calls on one instance).
    let inst = unsafe { &mut *(ptr as *mut Instance) };
    let result = catch_unwind(AssertUnwindSafe(|| f(&mut *inst)));
    match result {
        Ok(status) => status,
        Err(_) => {
            inst.slave.state = State::Error;
            inst.log(
                FATAL,
                "logStatusFatal",
                "internal error (panic) caught at the FMI boundary",
            );
            FATAL
        }
    }
}

/// Copies `n` elements behind a C pointer into a slice (empty for `n == 0`).
///
/// # Safety
/// For `n > 0`, `p` points to `n` valid elements.
pub unsafe fn slice<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: per the contract above.
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// A mutable slice behind a C pointer.
///
/// # Safety
/// For `n > 0`, `p` points to `n` valid, writable elements.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: per the contract above.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// Logs a warning once when the command history had to drop a needed segment.
pub fn warn_history(inst: &mut Instance) -> c_int {
    if inst.slave.history_overflowed() {
        inst.log(
            WARNING,
            "logStatusWarning",
            "communication steps are shorter than the control history was sized for \
             (10 us): the oldest valve-command segment was dropped",
        );
        return WARNING;
    }
    OK
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris() {
        assert_eq!(
            path_from_file_uri("file:///tmp/a%20b/res").unwrap(),
            PathBuf::from("/tmp/a b/res")
        );
        assert_eq!(
            path_from_file_uri("file://localhost/x").unwrap(),
            PathBuf::from("/x")
        );
        assert_eq!(
            path_from_file_uri("file:/x/y/").unwrap(),
            PathBuf::from("/x/y/")
        );
        assert!(path_from_file_uri("http://x/y").is_err());
        assert!(path_from_file_uri("file://server/x").is_err());
    }

    #[test]
    fn names() {
        // SAFETY: NULL and a literal C string.
        unsafe {
            assert_eq!(
                instance_name(std::ptr::null()).to_str().unwrap(),
                "damperlab"
            );
            assert_eq!(instance_name(c"".as_ptr()).to_str().unwrap(), "damperlab");
            assert_eq!(instance_name(c"left".as_ptr()).to_str().unwrap(), "left");
        }
    }
}

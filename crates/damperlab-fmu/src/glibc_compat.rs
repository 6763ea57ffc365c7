//! The glibc floor of the FMU library: 2.28 (RHEL 8), not the build machine's.
//!
//! Built on a recent glibc, the library would require the versions of the day
//! for a handful of symbols: `pow`, `exp`, `log` (GLIBC_2.29, new
//! implementations), `gettid` (2.30), `stat64`/`fstat64` (2.33, inline wrappers
//! before), `pthread_key_*`/`pthread_setspecific` (2.34, moved from libpthread).
//! build.rs links every reference to them to `__wrap_<name>` (`ld --wrap`), and
//! the wrappers here call the GLIBC_2.2.5 versions, which every x86-64 glibc
//! still exports (`.symver`): the same functions (`pow`/`exp`/`log` give the
//! correctly rounded results of the older implementation, a few ulp at most
//! from the new ones), `stat64` through `__xstat64`, `gettid` by its system call.
//! `tests/glibc_floor.rs` checks the result with `objdump -T`.

#[cfg(glibc_pin)]
mod pinned {
    use std::os::raw::{c_char, c_int, c_long, c_uint, c_void};

    core::arch::global_asm!(
        ".symver damperlab_glibc_pow, pow@GLIBC_2.2.5",
        ".symver damperlab_glibc_exp, exp@GLIBC_2.2.5",
        ".symver damperlab_glibc_log, log@GLIBC_2.2.5",
        ".symver damperlab_glibc_key_create, pthread_key_create@GLIBC_2.2.5",
        ".symver damperlab_glibc_key_delete, pthread_key_delete@GLIBC_2.2.5",
        ".symver damperlab_glibc_setspecific, pthread_setspecific@GLIBC_2.2.5",
        ".symver damperlab_glibc_xstat64, __xstat64@GLIBC_2.2.5",
        ".symver damperlab_glibc_fxstat64, __fxstat64@GLIBC_2.2.5",
        ".symver damperlab_glibc_syscall, syscall@GLIBC_2.2.5",
    );

    type Destructor = Option<unsafe extern "C" fn(*mut c_void)>;

    extern "C" {
        fn damperlab_glibc_pow(x: f64, y: f64) -> f64;
        fn damperlab_glibc_exp(x: f64) -> f64;
        fn damperlab_glibc_log(x: f64) -> f64;
        fn damperlab_glibc_key_create(key: *mut c_uint, dtor: Destructor) -> c_int;
        fn damperlab_glibc_key_delete(key: c_uint) -> c_int;
        fn damperlab_glibc_setspecific(key: c_uint, value: *const c_void) -> c_int;
        fn damperlab_glibc_xstat64(ver: c_int, path: *const c_char, buf: *mut c_void) -> c_int;
        fn damperlab_glibc_fxstat64(ver: c_int, fd: c_int, buf: *mut c_void) -> c_int;
        fn damperlab_glibc_syscall(number: c_long, ...) -> c_long;
    }

    /// `_STAT_VER` of the x86-64 `struct stat64` layout.
    const STAT_VER: c_int = 1;
    /// `SYS_gettid` on x86-64.
    const SYS_GETTID: c_long = 186;

    #[no_mangle]
    pub unsafe extern "C" fn __wrap_pow(x: f64, y: f64) -> f64 {
        damperlab_glibc_pow(x, y)
    }

    #[no_mangle]
    pub unsafe extern "C" fn __wrap_exp(x: f64) -> f64 {
        damperlab_glibc_exp(x)
    }

    #[no_mangle]
    pub unsafe extern "C" fn __wrap_log(x: f64) -> f64 {
        damperlab_glibc_log(x)
    }

    #[no_mangle]
    pub unsafe extern "C" fn __wrap_pthread_key_create(
        key: *mut c_uint,
        dtor: Destructor,
    ) -> c_int {
        damperlab_glibc_key_create(key, dtor)
    }

    #[no_mangle]
    pub unsafe extern "C" fn __wrap_pthread_key_delete(key: c_uint) -> c_int {
        damperlab_glibc_key_delete(key)
    }

    #[no_mangle]
    pub unsafe extern "C" fn __wrap_pthread_setspecific(
        key: c_uint,
        value: *const c_void,
    ) -> c_int {
        damperlab_glibc_setspecific(key, value)
    }

    #[no_mangle]
    pub unsafe extern "C" fn __wrap_stat64(path: *const c_char, buf: *mut c_void) -> c_int {
        damperlab_glibc_xstat64(STAT_VER, path, buf)
    }

    #[no_mangle]
    pub unsafe extern "C" fn __wrap_fstat64(fd: c_int, buf: *mut c_void) -> c_int {
        damperlab_glibc_fxstat64(STAT_VER, fd, buf)
    }

    #[no_mangle]
    pub unsafe extern "C" fn __wrap_gettid() -> c_int {
        damperlab_glibc_syscall(SYS_GETTID) as c_int
    }
}

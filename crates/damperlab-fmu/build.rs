//! Links the FMU library against the glibc 2.2.5 versions of the few symbols the
//! toolchain's glibc would otherwise pin to 2.29-2.34 (see src/glibc_compat.rs),
//! so the library loads on glibc 2.28 hosts (RHEL 8). Set
//! `DAMPERLAB_FMU_NO_GLIBC_PIN=1` to link the toolchain's versions instead.

/// Symbols redirected to `__wrap_<name>` in src/glibc_compat.rs.
const WRAPPED: [&str; 9] = [
    "pow",
    "exp",
    "log",
    "pthread_key_create",
    "pthread_key_delete",
    "pthread_setspecific",
    "stat64",
    "fstat64",
    "gettid",
];

fn main() {
    println!("cargo:rerun-if-env-changed=DAMPERLAB_FMU_NO_GLIBC_PIN");
    println!("cargo:rustc-check-cfg=cfg(glibc_pin)");
    let target = std::env::var("TARGET").unwrap_or_default();
    if target == "x86_64-unknown-linux-gnu"
        && std::env::var_os("DAMPERLAB_FMU_NO_GLIBC_PIN").is_none()
    {
        println!("cargo:rustc-cfg=glibc_pin");
        for s in WRAPPED {
            println!("cargo:rustc-cdylib-link-arg=-Wl,--wrap={s}");
        }
    }
}

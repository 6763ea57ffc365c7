//! `fmi2DoStep` of the twin-tube FMU (4 states, Radau5 inside the step)
//! allocates nothing: the integrator and its work arrays are made when the
//! instance is, and carried from one communication step to the next.

use damperlab_fmu::fmi2::*;
use damperlab_fmu::token::instantiation_token;
use std::ffi::CString;

#[path = "../../damperlab-core/tests/common/counting_allocator.rs"]
mod counting_allocator;
use counting_allocator::allocations;

const TWIN_TUBE: &str = include_str!("../../../examples/dampers/twin_tube_compact_rear.toml");

#[test]
fn twin_tube_do_step_does_not_allocate() {
    let dir = std::env::temp_dir().join(format!("damperlab-fmu-noalloc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("damper.toml"), TWIN_TUBE).unwrap();
    let uri = CString::new(format!("file://{}", dir.display())).unwrap();
    let guid = CString::new(instantiation_token(TWIN_TUBE)).unwrap();
    let cb = fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: std::ptr::null_mut(),
    };
    let w = 2.0 * std::f64::consts::PI * 1.5;
    let (vr_in, vr_force) = ([2u32, 3u32], [1u32]);
    let mut force = [0.0];
    let mut max_force: f64 = 0.0;
    // SAFETY: valid C strings, callbacks and arrays; one instance, one thread.
    unsafe {
        let c = fmi2Instantiate(
            c"noalloc".as_ptr(),
            fmi2CoSimulation,
            guid.as_ptr(),
            uri.as_ptr(),
            &cb,
            0,
            0,
        );
        assert!(!c.is_null());
        assert_eq!(fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), 0);
        assert_eq!(fmi2EnterInitializationMode(c), 0);
        assert_eq!(fmi2ExitInitializationMode(c), 0);
        let mut step = |k: usize| {
            let t = k as f64 * 1e-3;
            let u = [0.04 * (w * t).sin(), 0.04 * w * (w * t).cos()];
            assert_eq!(fmi2SetReal(c, vr_in.as_ptr(), 2, u.as_ptr()), 0);
            assert_eq!(fmi2DoStep(c, t, 1e-3, 1), 0, "step {k}");
            assert_eq!(fmi2GetReal(c, vr_force.as_ptr(), 1, force.as_mut_ptr()), 0);
            max_force = max_force.max(force[0].abs());
        };
        step(0);
        // 0.7 s: a full period of the sine, with both reversals, the valves
        // opening and closing, rejected steps and Jacobian updates.
        let before = allocations();
        for k in 1..700 {
            step(k);
        }
        let allocated = allocations() - before;
        assert_eq!(allocated, 0, "{allocated} allocations in 699 steps");
        assert!(max_force > 300.0, "max |F| = {max_force} N");
        // A reset forgets the carried state without allocating either.
        let before = allocations();
        assert_eq!(fmi2Reset(c), 0);
        assert_eq!(allocations() - before, 0);
        fmi2FreeInstance(c);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

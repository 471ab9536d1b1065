//! Bad calls through the C functions: each returns fmi2Error (or fmi2Discard at the end of a
//! run), never crashes, and the instance recovers with fmi2Reset.

mod common;

use std::ffi::CString;

use common::*;
use multiaxle_fmu::ffi::*;
use multiaxle_fmu::resources::{write_resources, Resources};
use multiaxle_fmu::FmuKind;

#[test]
fn instantiation_refuses_a_wrong_guid_a_missing_folder_and_model_exchange() {
    let dir = temp_dir("inst").join("resources");
    write_resources(FmuKind::Controller, "paper-8x8", None, &dir).unwrap();
    let guid = CString::new(Resources::load(&dir).unwrap().guid()).unwrap();
    let bad_guid = CString::new("{00000000-0000-0000-0000-000000000000}").unwrap();
    let name = CString::new("x").unwrap();
    let missing = uri(&dir.join("nowhere"));
    let cb = callbacks();
    let good = uri(&dir);
    let cases = [
        (1, bad_guid.as_ptr(), good.as_ptr()),
        (1, guid.as_ptr(), missing.as_ptr()),
        (0, guid.as_ptr(), good.as_ptr()),
        (1, std::ptr::null(), good.as_ptr()),
        (1, guid.as_ptr(), std::ptr::null()),
    ];
    for (i, (ty, g, u)) in cases.into_iter().enumerate() {
        // SAFETY: NUL-terminated strings or null, valid callbacks.
        let c = unsafe { fmi2Instantiate(name.as_ptr(), ty, g, u, &cb, 0, 0) };
        assert!(c.is_null(), "case {i} was accepted");
    }
    // SAFETY: as above; null callbacks are allowed (nothing is logged).
    let c = unsafe {
        fmi2Instantiate(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            good.as_ptr(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(!c.is_null());
    // SAFETY: the component just made.
    unsafe { fmi2FreeInstance(c) };
    let _ = std::fs::remove_dir_all(dir.parent().unwrap());
}

#[test]
fn a_null_component_or_array_is_an_error() {
    let v = [0.0];
    // SAFETY: null component: the functions must refuse it without reading anything.
    unsafe {
        assert_eq!(fmi2DoStep(std::ptr::null_mut(), 0.0, 0.01, 0), ERROR);
        assert_eq!(
            fmi2SetReal(std::ptr::null_mut(), std::ptr::null(), 1, v.as_ptr()),
            ERROR
        );
        fmi2FreeInstance(std::ptr::null_mut());
    }
    let f = Fmu::new(FmuKind::Controller, "paper-8x8", None);
    f.start(None);
    // SAFETY: a live component; the null array with a non-zero length must be refused.
    let s = unsafe { fmi2SetReal(f.c, std::ptr::null(), 1, v.as_ptr()) };
    assert_eq!(s, ERROR);
}

#[test]
fn calls_out_of_order_or_of_the_wrong_kind_are_errors_and_reset_recovers() {
    let f = Fmu::new(FmuKind::Controller, "paper-8x8", None);
    // Stepping before initialization.
    assert_eq!(f.do_step(0.0, 0.01), ERROR);
    assert_eq!(f.reset(), OK);
    f.start(None);
    // A fixed parameter after initialization.
    assert_eq!(f.set_real(&[f.vr("lqr_q_beta")], &[1.0]), ERROR);
    assert_eq!(f.reset(), OK);
    f.start(None);
    // An output, an unknown reference, the wrong type.
    assert_eq!(f.set_real(&[f.vr("mz_nm")], &[1.0]), ERROR);
    assert_eq!(f.reset(), OK);
    f.start(None);
    assert_eq!(f.get_real(&[100_000]).0, ERROR);
    assert_eq!(f.reset(), OK);
    f.start(None);
    assert_eq!(f.get_real(&[f.vr("faults")]).0, ERROR);
    // After an error only reading and reset remain.
    assert_eq!(f.do_step(0.0, 0.01), ERROR);
    assert_eq!(f.reset(), OK);
    f.start(None);
    // A communication point the FMU is not at.
    assert_eq!(f.do_step(0.5, 0.01), ERROR);
    assert_eq!(f.reset(), OK);
    f.start(None);
    assert_eq!(f.do_step(0.0, -0.01), ERROR);
    assert_eq!(f.reset(), OK);
    f.start(None);
    for k in 0..5 {
        assert_eq!(f.do_step(k as f64 * 0.01, 0.01), OK);
    }
}

#[test]
fn the_controller_takes_a_non_finite_measurement_as_a_fault() {
    let f = Fmu::new(FmuKind::Controller, "paper-8x8", None);
    f.start(None);
    assert_eq!(f.set_real(&[f.vr("yaw_rate_radps")], &[f64::NAN]), OK);
    assert_eq!(f.get_int("faults"), (OK, 4));
    assert_eq!(f.get_real(&[f.vr("mz_nm")]), (OK, vec![0.0]));
    assert_eq!(f.do_step(0.0, 0.01), OK);
}

#[test]
fn bad_vehicle_inputs_and_steps_are_errors() {
    let f = Fmu::new(FmuKind::Vehicle, "paper-8x8", None);
    f.start(Some(1.0));
    // A torque that is not finite.
    assert_eq!(
        f.set_real(&[f.vr("torque_command_nm_2r")], &[f64::INFINITY]),
        ERROR
    );
    assert_eq!(f.reset(), OK);
    f.start(Some(1.0));
    // A step that is not a whole number of 10 ms periods.
    assert_eq!(f.do_step(0.0, 0.003), ERROR);
    assert_eq!(f.reset(), OK);
    f.start(Some(1.0));
    assert_eq!(f.do_step(0.0, 0.02), OK);
    assert_eq!(f.do_step(0.02, 0.015), ERROR);
}

#[test]
fn parameters_out_of_range_fail_initialization_with_the_name() {
    let f = Fmu::new(FmuKind::Vehicle, "paper-8x8", None);
    assert_eq!(f.setup(0.0, Some(1.0)), OK);
    assert_eq!(f.set_real(&[f.vr("road_mu")], &[3.0]), OK);
    assert_eq!(f.enter_init(), OK);
    assert_eq!(f.exit_init(), ERROR);
    let g = Fmu::new(FmuKind::Vehicle, "paper-8x8", None);
    assert_eq!(g.setup(0.0, Some(700.0)), OK);
    assert_eq!(g.enter_init(), OK);
    assert_eq!(g.exit_init(), ERROR, "a 700 s run is beyond the limit");
    let c = Fmu::new(FmuKind::Controller, "paper-8x8", None);
    assert_eq!(c.set_real(&[c.vr("sample_time_s")], &[0.0]), OK);
    assert_eq!(c.enter_init(), OK);
    assert_eq!(c.exit_init(), ERROR);
}

#[test]
fn parameters_change_the_model() {
    // Lower road friction and a slower start give a different vehicle; a heavier feedback
    // weight a different yaw moment.
    let yaw_at_2s = |mu: Option<f64>, u0: Option<f64>| {
        let f = Fmu::new(FmuKind::Vehicle, "paper-8x8", None);
        assert_eq!(f.setup(0.0, Some(2.0)), OK);
        if let Some(mu) = mu {
            assert_eq!(f.set_real(&[f.vr("road_mu")], &[mu]), OK);
        }
        if let Some(u0) = u0 {
            assert_eq!(f.set_real(&[f.vr("initial_speed_mps")], &[u0]), OK);
        }
        assert_eq!(f.set_bool("torques_from_input", false), OK);
        assert_eq!(f.enter_init(), OK);
        assert_eq!(f.exit_init(), OK);
        assert_eq!(f.do_step(0.0, 2.0), OK);
        (f.real("yaw_rate_radps"), f.real("u_mps"))
    };
    let base = yaw_at_2s(None, None);
    let slippery = yaw_at_2s(Some(0.3), None);
    let slow = yaw_at_2s(None, Some(5.0));
    assert!(base.0 != slippery.0, "{base:?} {slippery:?}");
    assert!(slow.1 < base.1 - 1.0, "{slow:?} {base:?}");
    let mz = |q_r: Option<f64>| {
        let c = Fmu::new(FmuKind::Controller, "paper-8x8", None);
        if let Some(q) = q_r {
            assert_eq!(c.set_real(&[c.vr("lqr_q_r")], &[q]), OK);
        }
        c.start(None);
        let vr = [c.vr("u_mps"), c.vr("delta1_delivered_rad")];
        assert_eq!(c.set_real(&vr, &[15.0, 0.05]), OK);
        // The reference model moves away from the measured (zero) yaw rate.
        for k in 0..20 {
            assert_eq!(c.do_step(k as f64 * 0.01, 0.01), OK);
        }
        c.real("mz_fb_nm")
    };
    let (default, heavy) = (mz(None), mz(Some(1e4)));
    assert!(
        default != 0.0 && heavy.abs() > default.abs(),
        "{default} {heavy}"
    );
}

#[test]
fn the_end_of_the_run_is_a_discard_and_terminates() {
    let f = Fmu::new(FmuKind::Vehicle, "paper-8x8", None);
    f.start(Some(0.05));
    assert_eq!(f.do_step(0.0, 0.05), OK);
    assert!(!f.terminated());
    assert_eq!(f.do_step(0.05, 0.01), DISCARD);
    assert!(f.terminated());
    let mut t = 0.0;
    // SAFETY: a live component and a writable double.
    assert_eq!(unsafe { fmi2GetRealStatus(f.c, 2, &mut t) }, OK);
    assert!((t - 0.05).abs() < 1e-12, "{t}");
    // The outputs stay readable.
    assert!(f.real("u_mps") > 10.0);
}

#[test]
fn a_start_time_other_than_zero_shifts_the_scenario() {
    // Scenario time 0 is the experiment's start: the run from 5 s matches the run from 0 s.
    let run_from = |start: f64| {
        let f = Fmu::new(FmuKind::Vehicle, "paper-8x8", None);
        assert_eq!(f.setup(start, Some(start + 1.5)), OK);
        assert_eq!(f.enter_init(), OK);
        assert_eq!(f.exit_init(), OK);
        for k in 0..150 {
            assert_eq!(f.do_step(start + k as f64 * 0.01, 0.01), OK, "step {k}");
        }
        let mut t = 0.0;
        // SAFETY: a live component and a writable double.
        assert_eq!(unsafe { fmi2GetRealStatus(f.c, 2, &mut t) }, OK);
        assert!((t - start - 1.5).abs() < 1e-9, "{t}");
        (f.real("yaw_rate_radps"), f.real("delta1_rad"))
    };
    let (a, b) = (run_from(0.0), run_from(5.0));
    assert_eq!(a, b);
    assert!(a.1 > 0.0, "the step steer has begun by 1.5 s");
}

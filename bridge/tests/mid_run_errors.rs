//! Errors raised inside SUMO and highway-env in the middle of a run: the step that
//! meets one returns an error naming the backend and the Python exception in one
//! line, with the exception and its traceback reachable through the error's source,
//! and the backend is usable again after a reset (the next run equals one from
//! before).

mod common;

use std::error::Error;

use bridge::{BridgeError, HighwayEnvBackend, PythonError, SumoBackend};
use common::*;
use pyo3::prelude::*;
use sim::{BackendError, EgoCommand, TrafficBackend};

/// The Python exception behind a backend's error, checked to be reached by
/// downcasting the error's source, and the message checked to be one line.
#[track_caller]
fn python_error(err: &BackendError) -> &PythonError {
    let text = chain(err);
    assert!(!text.contains('\n'), "not one line: {text}");
    assert!(!text.contains("Traceback"), "{text}");
    let source = err.source().expect("the error keeps its source");
    let bridge = source
        .downcast_ref::<BridgeError>()
        .expect("the source is the bridge's error");
    let python = bridge.python().expect("a Python exception");
    assert_eq!(PythonError::find(err), Some(python));
    python
}

/// Steps until the first error, at most `steps` times; the error and its step.
fn step_until_error(b: &mut dyn TrafficBackend, steps: usize) -> Option<(usize, BackendError)> {
    (0..steps).find_map(|k| {
        b.command_ego(EgoCommand::Acceleration { accel_mps2: 0.5 })
            .and_then(|()| b.step())
            .err()
            .map(|e| (k, e))
    })
}

#[test]
fn a_vehicle_removed_inside_sumo_mid_run_is_an_error_and_the_next_run_is_unaffected() {
    let scenario = builtin("straight-id");
    let mut b = SumoBackend::new().unwrap_or_else(|e| panic!("{e}"));
    let before = run(&mut b, &scenario, 3.0, |_, _| {});

    b.reset(&scenario).unwrap();
    for _ in 0..20 {
        b.step().unwrap();
    }
    // The ego disappears from under the backend, through SUMO's own interface.
    Python::attach(|py| {
        py.import("libsumo")
            .and_then(|m| m.getattr("vehicle"))
            .and_then(|v| v.call_method1("remove", ("0",)))
            .map(|_| ())
    })
    .unwrap();
    let (k, err) = step_until_error(&mut b, 5).expect("stepping without the ego fails");
    assert!(k <= 1, "the error came {k} steps late");
    let text = chain(&err);
    assert!(
        matches!(
            err,
            BackendError::External {
                backend: "sumo",
                ..
            }
        ),
        "{err:?}"
    );
    assert!(
        text.contains("TraCIException") && text.contains("'0'"),
        "{text}"
    );
    let python = python_error(&err);
    assert_eq!(python.exception(), "TraCIException");
    assert!(python.message().contains("'0'"), "{}", python.message());
    assert!(
        python.context().starts_with("libsumo."),
        "{}",
        python.context()
    );
    let traceback = python.traceback().expect("a Python traceback");
    assert!(traceback.contains("libsumo.py"), "{traceback}");

    let after = run(&mut b, &scenario, 3.0, |_, _| {});
    assert_eq!(before.frames, after.frames);
}

#[test]
fn an_exception_inside_highway_env_mid_run_is_an_error_and_the_next_run_is_unaffected() {
    let scenario = builtin("straight-id");
    let mut b = HighwayEnvBackend::new().unwrap_or_else(|e| panic!("{e}"));
    let before = run(&mut b, &scenario, 2.0, |_, _| {});

    b.reset(&scenario).unwrap();
    for _ in 0..10 {
        b.step().unwrap();
    }
    // highway-env's road raises while the environment steps.
    Python::attach(|py| -> PyResult<()> {
        let code = c"import gc\n\
def fail(*args, **kwargs):\n    raise RuntimeError('the road collapsed')\n\
for o in gc.get_objects():\n    if type(o).__name__ == 'World' and hasattr(o, 'road'):\n        o.road.step = fail\n";
        py.run(code, None, None)
    })
    .unwrap();
    let (k, err) = step_until_error(&mut b, 5).expect("stepping on a failing road fails");
    assert_eq!(k, 0, "the error came {k} steps late");
    let text = chain(&err);
    assert!(
        matches!(
            err,
            BackendError::External {
                backend: "highway-env",
                ..
            }
        ),
        "{err:?}"
    );
    assert!(
        text.contains("stepping the environment")
            && text.contains("RuntimeError: the road collapsed"),
        "{text}"
    );
    let python = python_error(&err);
    assert_eq!(python.exception(), "RuntimeError");
    assert_eq!(python.message(), "the road collapsed");
    let traceback = python.traceback().expect("a Python traceback");
    assert!(
        traceback.starts_with("Traceback (most recent call last):"),
        "{traceback}"
    );
    // The frames: the glue's World.step, down to the function that raised.
    assert!(
        traceback.contains("in step") && traceback.contains("in fail"),
        "{traceback}"
    );

    let after = run(&mut b, &scenario, 2.0, |_, _| {});
    assert_eq!(before.frames, after.frames);
}

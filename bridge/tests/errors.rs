//! Python exceptions become typed errors with their traceback (one-line messages,
//! the traceback reachable through the error's source); a failing run ends with an
//! error and leaves the backend usable for the next run.

mod common;

use bridge::{BridgeError, PythonError, SumoBackend};
use common::*;
use pyo3::prelude::*;
use scenarios::{Deviation, DeviationKind};
use sim::{BackendError, TrafficBackend};
use std::error::Error;

#[test]
fn a_python_exception_keeps_its_type_message_and_traceback() {
    bridge::python::runtime().unwrap_or_else(|e| panic!("{e}"));
    let err = Python::attach(|py| {
        let code =
            c"def inner(d):\n    return d['vanished']\n\ndef outer():\n    return inner({})\n";
        let module = PyModule::from_code(py, code, c"probe.py", c"probe").unwrap();
        let e = module.getattr("outer").unwrap().call0().unwrap_err();
        PythonError::from_pyerr(py, &e, "probe.outer")
    });
    assert_eq!(err.exception(), "KeyError");
    assert_eq!(err.message(), "'vanished'");
    assert_eq!(err.context(), "probe.outer");
    let traceback = err.traceback().expect("a traceback");
    assert!(
        traceback.starts_with("Traceback (most recent call last):"),
        "{traceback}"
    );
    assert!(traceback.contains("in inner"), "{traceback}");
    assert!(traceback.contains("probe.py"), "{traceback}");
    // The message is one line, without the traceback.
    let text = BridgeError::from(err.clone()).to_string();
    assert_eq!(text, "Python error in probe.outer: KeyError: 'vanished'");
    // Across the backend seam: one line, and the exception reachable as the source.
    let backend = BridgeError::from(err.clone()).into_backend("sumo");
    assert_eq!(backend.to_string(), "the sumo backend failed");
    let source = backend.source().expect("a source");
    assert_eq!(
        source
            .downcast_ref::<BridgeError>()
            .and_then(BridgeError::python),
        Some(&err)
    );
    assert_eq!(PythonError::find(&backend), Some(&err));
}

#[test]
fn a_failed_run_ends_with_an_error_and_the_next_run_is_unaffected() {
    let scenario = builtin("straight-id");
    let mut b = SumoBackend::new().unwrap_or_else(|e| panic!("{e}"));
    let before = run(&mut b, &scenario, 3.0, |_, _| {});

    b.reset(&scenario).unwrap();
    let mut failure = None;
    for _ in 0..20 {
        b.step().unwrap();
    }
    let vanished = Deviation {
        time_s: 2.0,
        agent: Some(4_000),
        duration_s: 1.0,
        kind: DeviationKind::Braking { decel_mps2: 2.0 },
    };
    if let Err(e) = b.inject(&vanished) {
        failure = Some(e);
    }
    assert!(
        matches!(failure, Some(BackendError::UnknownAgent(4_000))),
        "{failure:?}"
    );

    let after = run(&mut b, &scenario, 3.0, |_, _| {});
    assert_eq!(before.frames, after.frames);
    let Err(unknown) = bridge::backend(sim::BackendKind::Native) else {
        panic!("native is not a Python backend");
    };
    assert!(
        matches!(
            unknown,
            BackendError::External {
                backend: "bridge",
                ..
            }
        ),
        "{unknown:?}"
    );
    assert_eq!(
        format!("{unknown}: {}", unknown.source().expect("a source")),
        "the bridge backend failed: `native` is not a Python backend; the bridge runs sumo \
         and highway-env"
    );
    assert!(matches!(
        unknown
            .source()
            .and_then(|s| s.downcast_ref::<BridgeError>()),
        Some(BridgeError::NotPython { .. })
    ));
    assert_eq!(PythonError::find(&unknown), None);
}

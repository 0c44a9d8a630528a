//! Rust errors → Python exceptions.
//!
//! The exception classes live in Python (`quadpave/_errors.py`) because some need two bases
//! (`MeshTimeoutError` is a `MeshingError` *and* a `TimeoutError`, `FileError` an `OSError`
//! *and* an `InvalidDomainError`), which `create_exception!` cannot express.

use std::any::Any;

use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::PyType;
use quadpave::Error;

/// The Python exception class `quadpave._errors.<name>`.
fn class<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyType>> {
    let cls = py.import("quadpave._errors")?.getattr(name)?;
    Ok(cls.cast_into::<PyType>()?)
}

/// Build `quadpave._errors.<name>(*args)`; if even that fails (the package is broken),
/// fall back to a `RuntimeError` with the message so the user still sees it.
fn raise<A>(py: Python<'_>, name: &str, args: A, message: &str) -> PyErr
where
    A: for<'py> IntoPyObject<'py, Target = pyo3::types::PyTuple> + Send + Sync + 'static,
{
    match class(py, name) {
        Ok(cls) => PyErr::from_type(cls, args),
        Err(_) => PyRuntimeError::new_err(message.to_string()),
    }
}

/// Exception of a given class with one message argument.
pub fn exception(py: Python<'_>, name: &str, message: String) -> PyErr {
    raise(py, name, (message.clone(),), &message)
}

/// Input error (bad domain, argument or file content) raised as `InvalidDomainError`.
pub fn invalid(py: Python<'_>, message: impl Into<String>) -> PyErr {
    exception(py, "InvalidDomainError", message.into())
}

/// Convert a quadpave error to the matching Python exception, keeping the Rust message.
pub fn to_py(py: Python<'_>, e: Error) -> PyErr {
    let message = e.to_string();
    match &e {
        Error::Io { path, source } => {
            let name = if source.kind() == std::io::ErrorKind::NotFound {
                "MissingFileError"
            } else {
                "FileError"
            };
            match source.raw_os_error() {
                // OSError(errno, strerror, filename) fills .errno/.strerror/.filename.
                Some(code) => raise(
                    py,
                    name,
                    (code, strerror(source), path.display().to_string()),
                    &message,
                ),
                None => exception(py, name, message),
            }
        }
        Error::Parse {
            file, line, column, ..
        } => {
            let err = exception(py, "InvalidDomainError", message);
            // Tools (editors, notebooks) can point at the spot.
            let value = err.value(py);
            let _ = value.setattr("file", file.as_str());
            let _ = value.setattr("line", *line);
            let _ = value.setattr("column", *column);
            err
        }
        Error::Cancelled(_) => exception(py, "MeshTimeoutError", message),
        _ if e.is_input_error() => exception(py, "InvalidDomainError", message),
        _ => exception(py, "MeshingError", message),
    }
}

/// The OS message without Rust's " (os error N)" suffix (Python shows `[Errno N]` itself).
fn strerror(e: &std::io::Error) -> String {
    let s = e.to_string();
    match s.rfind(" (os error ") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}

/// A panic inside quadpave is a bug: report it as `MeshingError`, never crash the interpreter.
pub fn from_panic(py: Python<'_>, payload: Box<dyn Any + Send>) -> PyErr {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string());
    exception(
        py,
        "MeshingError",
        format!("internal error (please report this with the input): panic: {what}"),
    )
}

/// Run `f`, turning a panic into `MeshingError`.
pub fn guard<T>(py: Python<'_>, f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => Err(from_panic(py, payload)),
    }
}

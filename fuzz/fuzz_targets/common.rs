//! Checks shared by the parser targets: whatever the bytes, a parser returns a domain or a
//! located input error, never a panic and never `Error::Internal`; a parsed domain goes
//! through `validate`, which must not panic either.

#![allow(dead_code)]

use quadpave::{Domain, Error, Result};

/// The parsers take `&str` (files are read as UTF-8 first; a non-UTF-8 file is refused before
/// parsing). Invalid UTF-8 is replaced rather than dropped, so those bytes still get parsed.
pub fn text(data: &[u8]) -> std::borrow::Cow<'_, str> {
    String::from_utf8_lossy(data)
}

/// The contract of every parser on arbitrary text.
pub fn check_parse(text: &str, res: Result<Domain>) {
    match res {
        Ok(d) => check_domain(&d),
        Err(e) => check_error(text, &e),
    }
}

/// A parse error is an input error, says something, and its line lies in the file.
pub fn check_error(text: &str, e: &Error) {
    assert!(
        e.is_input_error(),
        "a parser returned a non-input error on bad input: {e}"
    );
    let msg = e.to_string();
    assert!(!msg.trim().is_empty(), "empty error message");
    if let Error::Parse { line, .. } = e {
        let lines = text.split('\n').count();
        assert!(
            *line <= lines,
            "error at line {line} of a {lines}-line file: {e}"
        );
    }
}

/// A parsed domain must validate or be refused with `InvalidDomain`, never a panic.
pub fn check_domain(d: &Domain) {
    match quadpave::validate::validate(d) {
        Ok(()) => {
            assert!(!d.loops.is_empty());
            assert_eq!(d.node_count() % 2, 0, "a valid domain with an odd node count");
        }
        Err(Error::InvalidDomain(m)) => assert!(!m.is_empty()),
        Err(e) => panic!("validate returned a non-InvalidDomain error: {e}"),
    }
}

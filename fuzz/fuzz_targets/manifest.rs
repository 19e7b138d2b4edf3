//! cargo fuzz target: the manifest parser must return Ok or Err on any input, never panic.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let _ = fpalab::io::manifest::parse_session(Path::new("/nonexistent/session.toml"), data, false);
});

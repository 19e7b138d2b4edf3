//! cargo fuzz target: the reviewer-exclusion file parser (`review.toml`) must return Ok or Err on any
//! input, never panic.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let _ = fpalab::review::parse(Path::new("review.toml"), data);
});

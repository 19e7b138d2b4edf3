//! cargo fuzz target: the c3d parser must return Ok or Err on any input, never panic.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let _ = fpalab::io::c3d::parse(Path::new("fuzz.c3d"), data);
});

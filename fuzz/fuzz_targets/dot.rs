//! cargo fuzz target: the dot parser must return Ok or Err on any input, never panic.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let _ = fpalab::io::dot::parse(Path::new("fuzz.csv"), data);
});

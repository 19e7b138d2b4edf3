//! cargo fuzz target: the qtm parser must return Ok or Err on any input, never panic.
#![no_main]
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let _ = fpalab::io::qtm::parse(Path::new("fuzz.tsv"), data, &fpalab::io::qtm::QtmOptions::default());
});

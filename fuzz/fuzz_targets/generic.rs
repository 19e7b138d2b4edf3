//! cargo fuzz target: the generic raw-IMU and marker CSV readers, with every preset layout and the gaitmap
//! marker layout, must return Ok or Err on any input, never panic. The first byte picks the layout.
#![no_main]
use fpalab::io::generic::{self, MarkerLayout, Preset};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    let Some((&pick, rest)) = data.split_first() else { return };
    let p = Path::new("fuzz.csv");
    let (preset, _) = Preset::ALL[pick as usize % Preset::ALL.len()];
    if let Ok(r) = generic::parse_imu_csv(p, rest, &preset.layout()) {
        let _ = fpalab::signal::inertial::from_recording(&r);
    }
    let _ = generic::parse_marker_csv(p, rest, &MarkerLayout::gaitmap());
});

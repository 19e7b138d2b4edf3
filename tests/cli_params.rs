//! `fpalab params [--preset NAME]`: each named parameter set printed as commented TOML reads back as exactly
//! that set, and an unknown name is a usage error (exit code 2).
#![cfg(feature = "cli")]

use fpalab::params::{preset, Params, PRESETS};
use std::process::Command;

fn params_cmd(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_fpalab")).arg("params").args(args).output().expect("run fpalab params")
}

#[test]
fn every_preset_prints_as_toml_that_reads_back_as_the_preset() {
    let defaults = Params::default();
    for name in PRESETS {
        let out = params_cmd(&["--preset", name]);
        assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
        let text = String::from_utf8(out.stdout).unwrap();
        assert!(text.lines().next().unwrap().contains(name), "{name}: first line {:?}", text.lines().next());
        let back = Params::from_toml_str(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        let want = preset(name).unwrap();
        assert_eq!(back.to_toml(), want.to_toml(), "{name}: printed TOML does not read back as the preset");
        assert_eq!(back.preset_name(), Some(name), "{name}: read-back set not recognised as the preset");
        // Every set but the thesis's differs from the defaults in at least one key, visibly in the text.
        if name != "heijs2023" {
            assert_ne!(text, Params::defaults_commented_toml(), "{name}: printed the defaults");
            assert_ne!(back.to_toml(), defaults.to_toml(), "{name} equals the defaults");
        }
    }
}

#[test]
fn unknown_preset_is_a_usage_error() {
    let out = params_cmd(&["--preset", "nosuchset"]);
    assert_eq!(out.status.code(), Some(2), "exit code");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("nosuchset") && err.contains("tan2021"), "message names the value and the choices: {err}");
}

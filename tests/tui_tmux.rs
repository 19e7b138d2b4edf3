//! The real `fpalab tui` binary in a real terminal: tmux (a private server, 100×30) runs it on a copy of
//! two sample sessions; keys go in with `send-keys`, the screen comes back with `capture-pane -p`, as a
//! user over SSH would see it. Walks every chart, opens the help, changes a stance threshold and sees the
//! stride count in the header fall, quits with `q` and checks the exit code and that the terminal is
//! back (the alternate screen is gone). Needs tmux (`.ci/run` installs it).
#![cfg(feature = "tui")]

mod sessioncommon;

use std::process::Command;
use std::time::{Duration, Instant};

struct Tmux {
    socket: String,
}

impl Tmux {
    fn cmd(&self, args: &[&str]) -> String {
        let out = Command::new("tmux")
            .args(["-L", &self.socket])
            .args(args)
            .output()
            .expect("tmux is needed for this test: install it (apt-get install tmux; .ci/run does)");
        assert!(out.status.success(), "tmux {args:?}: {}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8_lossy(&out.stdout).into_owned()
    }
    fn screen(&self) -> String {
        self.cmd(&["capture-pane", "-p", "-t", "fpalab"])
    }
    fn keys(&self, keys: &[&str]) {
        for k in keys {
            self.cmd(&["send-keys", "-t", "fpalab", k]);
        }
    }
    /// The screen once `ok` holds for it (polled every 100 ms, at most `secs`).
    fn wait(&self, what: &str, secs: u64, ok: impl Fn(&str) -> bool) -> String {
        let t0 = Instant::now();
        loop {
            let s = self.screen();
            if ok(&s) {
                return s;
            }
            assert!(t0.elapsed() < Duration::from_secs(secs), "waited {secs} s for {what}; the screen:\n{s}");
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        // Only this test's private server.
        let _ = Command::new("tmux").args(["-L", &self.socket, "kill-server"]).output();
    }
}

fn header_strides(screen: &str) -> usize {
    let head = screen.lines().next().unwrap_or("");
    let i = head.find(" strides").unwrap_or_else(|| panic!("no stride count in the header: {head}"));
    head[..i].rsplit(' ').next().unwrap().parse().unwrap()
}

fn settled(s: &str) -> bool {
    let head = s.lines().next().unwrap_or("");
    head.contains(" strides") && !head.contains("loading") && !head.contains("validating") && s.contains("trials 1/")
}

#[test]
fn fpalab_tui_in_tmux() {
    let tmp = tempfile::tempdir().unwrap();
    let cohort = tmp.path().join("cohort");
    for p in ["P02", "P03"] {
        sessioncommon::session_copy(&cohort, p);
    }
    let tmux = Tmux { socket: format!("fpalab-test-{}", std::process::id()) };
    let run = format!(
        "cd '{}' && '{}' tui '{}'; echo fpalab-exit=$?; sleep 120",
        tmp.path().display(),
        env!("CARGO_BIN_EXE_fpalab"),
        cohort.display()
    );
    tmux.cmd(&["-f", "/dev/null", "new-session", "-d", "-s", "fpalab", "-x", "100", "-y", "30", &run]);
    let s0 = tmux.wait("the cohort to load and validate", 120, settled);
    let n0 = header_strides(&s0);
    assert!(n0 > 20, "{s0}");
    assert!(s0.contains("P02 TO") && s0.contains("P03 TO"), "both sessions' trials:\n{s0}");
    assert!(s0.contains("RMSE°") && s0.contains("session"), "the summary with the session rows:\n{s0}");

    // Every chart in turn.
    for expect in ["s of ", "RMSE per", "foot-flat free acceleration", "FPA °"] {
        tmux.keys(&["c"]);
        tmux.wait(expect, 10, |s| s.contains(expect));
    }
    tmux.keys(&["?"]);
    let s = tmux.wait("the help", 10, |s| s.contains("keys (Esc closes)"));
    assert!(s.contains("Tab / Shift+Tab") && s.contains("Ctrl+C"), "{s}");
    tmux.keys(&["q"]); // closes the help
    tmux.wait("the help to close", 10, |s| !s.contains("keys (Esc closes)"));

    // The minimum stance duration to 0.6 s: fewer strides, at once.
    let row = fpalab::tui::app::param_rows()
        .iter()
        .position(|r| r.is_some_and(|s| s.key == "stance.min_duration_s"))
        .unwrap();
    tmux.keys(&["Tab"]);
    for _ in 0..row {
        tmux.keys(&["j"]);
    }
    tmux.keys(&["Enter"]);
    tmux.wait("the edit prompt", 10, |s| s.contains("stance.min_duration_s ="));
    for _ in 0..12 {
        tmux.keys(&["BSpace"]);
    }
    tmux.keys(&["0.6", "Enter"]);
    let s1 = tmux.wait("the new stride count", 30, |s| settled(s) && header_strides(s) < n0);
    assert!(s1.contains("unsaved") && s1.contains("•min stance duration: 0.6 s"), "{s1}");

    // q quits: exit code 0 and the shell's screen is back (the alternate screen left).
    tmux.keys(&["q"]);
    let s = tmux.wait("fpalab to exit", 20, |s| s.contains("fpalab-exit="));
    assert!(s.contains("fpalab-exit=0"), "{s}");
    assert!(!s.contains("trials 1/") && !s.contains("parameters"), "the terminal is restored:\n{s}");
}

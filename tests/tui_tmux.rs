//! The real `fpalab tui` binary in a real terminal: tmux (a private server per test, 100×30) runs it;
//! keys and mouse events go in with `send-keys`, the screen comes back with `capture-pane -p` (with `-e`
//! the colours too), as a user over SSH would see it. Checked: a cohort (every chart, the help, a
//! threshold change, the mouse), a single IMU file, `NO_COLOR`, and that the terminal is restored after
//! `q`, after an error (a bad file shown in the app; a write error that ends it) and after a panic: the
//! terminal modes (`stty -a`) equal those before, the alternate screen is left, the cursor is shown and
//! mouse reporting is off (tmux's pane flags). Needs tmux (`.ci/run` installs it).
#![cfg(feature = "tui")]

mod sessioncommon;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

struct Tmux {
    socket: String,
    dir: PathBuf,
}

impl Tmux {
    /// A private tmux server running `bash run.sh` in `dir`, where run.sh records the terminal modes,
    /// runs `fpalab <args>` (through `pipe` if given), prints its exit code and records the modes again.
    fn start(name: &str, dir: &Path, env: &str, args: &str, pipe: &str) -> Tmux {
        let script = format!(
            "cd '{dir}'\nstty -a > stty_before.txt\n{env} '{bin}' {args} {pipe}\necho \"fpalab-exit=${{PIPESTATUS[0]}}\"\n\
             stty -a > stty_after.txt\nsleep 300\n",
            dir = dir.display(),
            bin = env!("CARGO_BIN_EXE_fpalab"),
        );
        let run = dir.join("run.sh");
        std::fs::write(&run, script).unwrap();
        let t = Tmux { socket: format!("fpalab-{name}-{}", std::process::id()), dir: dir.to_path_buf() };
        let cmd = format!("bash '{}'", run.display());
        t.cmd(&["-f", "/dev/null", "new-session", "-d", "-s", "fpalab", "-x", "100", "-y", "30", &cmd]);
        t
    }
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
    /// The screen with its attributes as escape sequences.
    fn screen_escaped(&self) -> String {
        self.cmd(&["capture-pane", "-p", "-e", "-t", "fpalab"])
    }
    /// The pane's terminal state: (alternate screen on, cursor visible, mouse reporting on).
    fn flags(&self) -> (bool, bool, bool) {
        let f =
            self.cmd(&["display-message", "-p", "-t", "fpalab", "#{alternate_on} #{cursor_flag} #{mouse_any_flag}"]);
        let v: Vec<bool> = f.split_whitespace().map(|x| x == "1").collect();
        assert_eq!(v.len(), 3, "tmux flags: {f}");
        (v[0], v[1], v[2])
    }
    fn keys(&self, keys: &[&str]) {
        for k in keys {
            self.cmd(&["send-keys", "-t", "fpalab", k]);
        }
    }
    /// A mouse event as the terminal reports it with SGR encoding (what crossterm enables): `button` 0 is
    /// the left button, 65 the wheel down; `x`, `y` count from 0.
    fn mouse(&self, button: u16, x: usize, y: usize) {
        let (c, r) = (x + 1, y + 1);
        self.cmd(&["send-keys", "-t", "fpalab", "-l", &format!("\x1b[<{button};{c};{r}M")]);
        if button < 64 {
            self.cmd(&["send-keys", "-t", "fpalab", "-l", &format!("\x1b[<{button};{c};{r}m")]);
        }
    }
    /// The screen once `ok` holds for it (polled every 100 ms, at most `secs`).
    /// The screen once `ok` holds on two captures in a row, 100 ms apart: a capture taken while a frame is
    /// being written can show half of it (seen at load average 13: the help's title gone, its body still
    /// drawn). `secs` is the wait on an idle machine; it is tripled, as a shared CI machine can be slow.
    fn wait(&self, what: &str, secs: u64, ok: impl Fn(&str) -> bool) -> String {
        let secs = 3 * secs;
        let t0 = Instant::now();
        let mut held = false;
        loop {
            let s = self.screen();
            if ok(&s) {
                if held {
                    return s;
                }
                held = true;
            } else {
                held = false;
            }
            assert!(t0.elapsed() < Duration::from_secs(secs), "waited {secs} s for {what}; the screen:\n{s}");
            std::thread::sleep(Duration::from_millis(100));
        }
    }
    /// While fpalab runs: the alternate screen, no cursor, mouse reporting (so the checks after it ends
    /// can fail).
    fn assert_app_terminal(&self) {
        assert_eq!(self.flags(), (true, false, true), "alternate screen, hidden cursor, mouse on while running");
    }
    /// After fpalab ended with `code`: the terminal as before it started.
    fn assert_restored(&self, code: i32) -> String {
        let s = self.wait("fpalab to exit", 30, |s| s.contains("fpalab-exit="));
        assert!(s.contains(&format!("fpalab-exit={code}")), "{s}");
        let after = self.dir.join("stty_after.txt");
        let t0 = Instant::now();
        while !after.exists() && t0.elapsed() < Duration::from_secs(10) {
            std::thread::sleep(Duration::from_millis(50));
        }
        std::thread::sleep(Duration::from_millis(100));
        let before = std::fs::read_to_string(self.dir.join("stty_before.txt")).unwrap();
        let after = std::fs::read_to_string(after).unwrap();
        assert!(before.contains(" icanon") && before.contains(" echo "), "{before}");
        assert_eq!(after, before, "stty -a after fpalab equals before (raw mode left)");
        assert_eq!(self.flags(), (false, true, false), "alternate screen left, cursor shown, mouse off");
        s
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
    head.contains(" strides") && !head.contains("loading") && !head.contains("validating") && s.contains("trials ")
}

/// (column, row) of the first character of `needle` on the screen, in terminal cells from 0.
fn find(screen: &str, needle: &str, what: &str) -> (usize, usize) {
    for (y, line) in screen.lines().enumerate() {
        if let Some(i) = line.find(needle) {
            return (line[..i].chars().count(), y);
        }
    }
    panic!("{what}: no `{needle}` on the screen:\n{screen}");
}

/// Colour parameters in the SGR sequences of an escaped capture (foreground 30–38, 90–97; background
/// 40–48, 100–107; 39 and 49 are the terminal's default colours, not colours).
fn colour_codes(escaped: &str) -> usize {
    let mut n = 0;
    for seq in escaped.split("\x1b[").skip(1) {
        let Some(end) = seq.find(|c: char| c.is_ascii_alphabetic()) else { continue };
        if &seq[end..end + 1] != "m" {
            continue;
        }
        let colour = |p: &str| p.parse::<u32>().is_ok_and(|v| matches!(v, 30..=38 | 40..=48 | 90..=97 | 100..=107));
        if seq[..end].split(';').any(colour) {
            n += 1;
        }
    }
    n
}

#[test]
fn fpalab_tui_in_tmux() {
    let tmp = tempfile::tempdir().unwrap();
    let cohort = tmp.path().join("cohort");
    for p in ["P02", "P03"] {
        sessioncommon::session_copy(&cohort, p);
    }
    let tmux = Tmux::start("cohort", tmp.path(), "", &format!("tui '{}'", cohort.display()), "");
    // Settled, and every part asserted below drawn (the trial list fills in as the sessions load).
    let s0 = tmux.wait("the cohort to load and validate", 120, |s| {
        settled(s) && s.contains("P02 TO") && s.contains("P03 TO") && s.contains("RMSE°") && s.contains("│cue ")
    });
    let n0 = header_strides(&s0);
    assert!(n0 > 20, "{s0}");
    assert!(s0.contains("P02 TO") && s0.contains("P03 TO"), "both sessions' trials:\n{s0}");
    assert!(s0.contains("RMSE°") && s0.contains("session"), "the summary with the session rows:\n{s0}");
    assert!(s0.contains("│cue ") && s0.contains("fired ") && s0.contains(" vs optical"), "the feedback lane:\n{s0}");
    tmux.assert_app_terminal();

    // Every chart in turn.
    for expect in ["s of ", "RMSE per", "foot-flat free acceleration", "FPA °"] {
        tmux.keys(&["c"]);
        tmux.wait(expect, 10, |s| s.contains(expect));
    }
    tmux.keys(&["?"]);
    let s = tmux.wait("the help", 10, |s| s.contains("keys (Esc closes)"));
    assert!(s.contains("Tab / Shift+Tab") && s.contains("Ctrl+C"), "{s}");
    tmux.keys(&["q"]); // closes the help
    let s = tmux.wait("the help to close", 10, |s| {
        !s.contains("keys (Esc closes)")
            && !s.contains("Tab / Shift+Tab")
            && s.contains("[drift]")
            && s.contains("[stride]")
    });

    // The mouse, as the terminal reports it: a click on the [drift] tab shows the drift curve; one on the
    // [stride] tab, then on the table row of stride 3, shows that stride; the wheel over the table steps on.
    let (x, y) = find(&s, "[drift]", "the chart tabs");
    tmux.mouse(0, x + 1, y);
    tmux.wait("the drift chart after a click", 10, |s| s.contains("RMSE per"));
    let (x, y) = find(&s, "[stride]", "the chart tabs");
    tmux.mouse(0, x + 1, y);
    let s = tmux.wait("the stride chart after a click", 10, |s| s.contains("foot-flat free acceleration"));
    let (x, y) = find(&s, "││3 ", "the stride table's row of stride 3");
    tmux.mouse(0, x + 3, y);
    tmux.wait("stride 3 after a click on its row", 10, |s| s.contains("stride 3: foot-flat"));
    tmux.mouse(65, x + 3, y);
    tmux.wait("stride 4 after the wheel", 10, |s| s.contains("stride 4: foot-flat"));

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

    // q quits: exit code 0 and the terminal as it was.
    tmux.keys(&["q"]);
    let s = tmux.assert_restored(0);
    assert!(!s.contains("trials 1/") && !s.contains("parameters"), "the shell's screen is back:\n{s}");
}

/// `fpalab tui FILE.csv` on x-io's short walk, with `NO_COLOR=1` and without: the file's strides (the
/// library's count), the calibration fallback on the warnings line; no colour in any cell with
/// `NO_COLOR`, colours without it (so the check can fail). crossterm also drops colour codes when
/// `NO_COLOR` is set, so this checks what the user sees; that the app's own `no_color` draws no colour and
/// keeps the meaning in glyphs and text is checked cell by cell in tests/tui.rs.
#[test]
fn a_single_file_with_and_without_no_color_in_tmux() {
    let tmp = tempfile::tempdir().unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/xio/short_walk.csv");
    let file = tmp.path().join("short_walk.csv");
    std::fs::copy(&src, &file).unwrap();
    let p = fpalab::Params::default();
    let n = fpalab::analysis::analyze_raw_file(&file, Some("xio"), fpalab::model::Side::Right, &p)
        .unwrap()
        .estimate
        .strides
        .len();
    for (name, env) in [("nocolor", "NO_COLOR=1"), ("color", "env -u NO_COLOR")] {
        let dir = tmp.path().join(name);
        std::fs::create_dir_all(&dir).unwrap();
        let tmux = Tmux::start(name, &dir, env, &format!("tui '{}'", file.display()), "");
        let s = tmux.wait("the file to load", 60, settled);
        assert_eq!(header_strides(&s), n, "{s}");
        assert!(s.contains("short_walk.csv (natural, right)") && s.contains("│short_walk.csv"), "{s}");
        assert!(s.contains("⚠ calibration: dynamic needs calibration trials, which a single file lacks"), "{s}");
        let mut codes = 0;
        for _ in 0..4 {
            tmux.keys(&["c"]);
            std::thread::sleep(Duration::from_millis(400));
            codes += colour_codes(&tmux.screen_escaped());
        }
        if name == "nocolor" {
            assert_eq!(codes, 0, "colour codes with NO_COLOR:\n{:?}", tmux.screen_escaped());
        } else {
            assert!(codes > 0, "colours without NO_COLOR:\n{:?}", tmux.screen_escaped());
        }
        tmux.keys(&["q"]);
        tmux.assert_restored(0);
    }
}

/// The terminal is restored after an error and after a panic:
/// - a file that does not parse: the error, naming file, line and column, is shown in the app; `q` ends it;
/// - stdout closed under it (`fpalab tui … | head -c 2000`): the next frame's write fails, fpalab ends
///   with exit code 1 and the error on stderr;
/// - a panic (debug builds: the test-only `FPALAB_TUI_TEST_PANIC=1`): exit code 101, the panic message on
///   the normal screen.
#[test]
fn the_terminal_is_restored_after_an_error_and_a_panic_in_tmux() {
    let tmp = tempfile::tempdir().unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/xio/short_walk.csv");
    let text = std::fs::read_to_string(&src).unwrap();
    let mut bad: Vec<&str> = text.lines().take(51).collect();
    bad.push("0.5,1,2,zz,4,5,6");
    let bad_path = tmp.path().join("bad.csv");
    std::fs::write(&bad_path, bad.join("\n") + "\n").unwrap();
    let good = tmp.path().join("short_walk.csv");
    std::fs::copy(&src, &good).unwrap();

    let dir = tmp.path().join("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let tmux = Tmux::start("bad", &dir, "", &format!("tui '{}'", bad_path.display()), "");
    let s = tmux.wait("the read error", 30, |s| s.contains(" error: "));
    assert!(s.contains("bad.csv:52:9: expected a number (angular rate), found `zz`"), "{s}");
    tmux.assert_app_terminal();
    tmux.keys(&["q"]);
    tmux.assert_restored(0);
    drop(tmux);

    let dir = tmp.path().join("pipe");
    std::fs::create_dir_all(&dir).unwrap();
    let tmux = Tmux::start("pipe", &dir, "", &format!("tui '{}'", good.display()), "| head -c 2000 > /dev/null");
    // The first frame went into the pipe; a key makes the next one, whose write fails.
    std::thread::sleep(Duration::from_millis(1500));
    tmux.keys(&["c"]);
    let s = tmux.assert_restored(1);
    assert!(s.contains("error: ") && s.contains("Broken pipe"), "{s}");
    drop(tmux);

    if !cfg!(debug_assertions) {
        eprintln!("the panic check needs a debug build (FPALAB_TUI_TEST_PANIC is read in debug builds only)");
        return;
    }
    let dir = tmp.path().join("panic");
    std::fs::create_dir_all(&dir).unwrap();
    let tmux = Tmux::start("panic", &dir, "FPALAB_TUI_TEST_PANIC=1", &format!("tui '{}'", good.display()), "");
    let s = tmux.assert_restored(101);
    assert!(s.contains("panicked at") && s.contains("FPALAB_TUI_TEST_PANIC=1"), "{s}");
}

/// Without a terminal (no controlling tty, stdin from /dev/null, stdout a pipe, as in a batch job)
/// `fpalab tui` ends at once with exit code 1, says it needs a terminal, and writes nothing to stdout.
#[test]
fn without_a_terminal_it_says_so() {
    use std::os::unix::process::CommandExt;
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/xio/short_walk.csv");
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_fpalab"));
    cmd.arg("tui").arg(&src).stdin(std::process::Stdio::null());
    // SAFETY: setsid is async-signal-safe; it detaches the child from the controlling terminal.
    unsafe {
        cmd.pre_exec(|| {
            libc::setsid();
            Ok(())
        });
    }
    let out = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("fpalab tui needs a terminal"), "{err}");
    assert!(out.stdout.is_empty(), "nothing on stdout: {:?}", String::from_utf8_lossy(&out.stdout));
}

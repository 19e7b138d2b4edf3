//! `fpalab tui PATH`: the workbench in a terminal (ratatui + crossterm, feature `tui`, independent of
//! `gui`). A second front end over the same [`crate::workbench::Core`]: [`app`] maps keys and the mouse to
//! commands, [`draw`] draws the core's state. Works over SSH; needs no X or Wayland.

pub mod app;
pub mod draw;

pub use app::Tui;

use crate::workbench::{load, Core};
use crossterm::event::{self, DisableMouseCapture, EnableMouseCapture, Event};
use crossterm::{cursor, execute};
use std::path::PathBuf;
use std::time::Duration;

/// Open the terminal workbench on `path` (a session, cohort or IMU file; the demo if it does not exist).
/// The terminal is restored on exit, on error and on panic: raw mode off, the alternate screen left, mouse
/// capture off, the cursor shown (`tests/tui_tmux.rs` checks each in a real terminal). Without a terminal
/// (no tty on stdin/stdout, e.g. a batch job) it fails before drawing anything, saying so.
pub fn run(path: PathBuf) -> anyhow::Result<()> {
    let mut tui = Tui::new(Core::default());
    if path.exists() {
        tui.core.open(load::Request::Path(path));
    } else {
        tui.send(crate::workbench::state::Command::Notify(crate::workbench::state::Message::info(format!(
            "{} does not exist; showing the synthetic demo instead",
            path.display()
        ))));
        tui.core.open(load::Request::Demo { duration_s: 120.0 });
    }
    let mut terminal = match ratatui::try_init() {
        Ok(t) => t,
        Err(e) => {
            // Raw mode may be on already (the alternate screen is what failed): undo what was done.
            if crossterm::terminal::is_raw_mode_enabled().unwrap_or(false) {
                ratatui::restore();
            }
            anyhow::bail!(
                "fpalab tui needs a terminal ({e}); for a batch run use `fpalab analyze` or `fpalab validate`"
            );
        }
    };
    // ratatui's panic hook leaves raw mode and the alternate screen; turn mouse capture off and show the
    // cursor before it (the panic message is then printed on the normal screen).
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let _ = execute!(std::io::stdout(), DisableMouseCapture, cursor::Show);
        hook(info);
    }));
    let mouse = execute!(std::io::stdout(), EnableMouseCapture).is_ok();
    let result = event_loop(&mut terminal, &mut tui);
    if mouse {
        let _ = execute!(std::io::stdout(), DisableMouseCapture);
    }
    let _ = execute!(std::io::stdout(), cursor::Show);
    ratatui::restore();
    result
}

/// Debug builds only: `FPALAB_TUI_TEST_PANIC=1` panics after the first frame, with raw mode, the alternate
/// screen and mouse capture on, so `tests/tui_tmux.rs` can check the terminal is restored after a panic.
/// No input is known to panic the app (that would be a bug to fix); release builds do not read it.
fn test_panic() {
    #[cfg(debug_assertions)]
    if std::env::var_os("FPALAB_TUI_TEST_PANIC").is_some_and(|v| v == "1") {
        panic!("FPALAB_TUI_TEST_PANIC=1: the test-only panic after the first frame");
    }
}

fn event_loop(terminal: &mut ratatui::DefaultTerminal, tui: &mut Tui) -> anyhow::Result<()> {
    loop {
        tui.core.poll();
        terminal.draw(|f| draw::draw(tui, f))?;
        test_panic();
        if tui.quit {
            return Ok(());
        }
        // Wake at least every 100 ms so background results (load, validation) are drawn when they arrive.
        if event::poll(Duration::from_millis(100))? {
            match event::read()? {
                Event::Key(k) => tui.key(k),
                Event::Mouse(m) => tui.mouse(m),
                _ => {} // Resize: the next draw uses the new size.
            }
            // Take every queued event before drawing again (a held key does not lag behind).
            while event::poll(Duration::ZERO)? {
                match event::read()? {
                    Event::Key(k) => tui.key(k),
                    Event::Mouse(m) => tui.mouse(m),
                    _ => {}
                }
            }
        }
    }
}

//! `fpalab tui PATH`: the workbench in a terminal (ratatui + crossterm, feature `tui`, independent of
//! `gui`). A second front end over the same [`crate::workbench::Core`]: [`app`] maps keys and the mouse to
//! commands, [`draw`] draws the core's state. Works over SSH; needs no X or Wayland.

pub mod app;
pub mod draw;

pub use app::Tui;

use crate::workbench::{load, Core};
use crossterm::event::{self, DisableMouseCapture, EnableMouseCapture, Event};
use crossterm::execute;
use std::path::PathBuf;
use std::time::Duration;

/// Open the terminal workbench on `path` (a session, cohort or IMU file; the demo if it does not exist).
/// The terminal is restored on exit, on error and on panic.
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
    let mut terminal = ratatui::try_init()?;
    // ratatui's panic hook leaves raw mode and the alternate screen; turn mouse capture off before it.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let _ = execute!(std::io::stdout(), DisableMouseCapture);
        hook(info);
    }));
    let mouse = execute!(std::io::stdout(), EnableMouseCapture).is_ok();
    let result = event_loop(&mut terminal, &mut tui);
    if mouse {
        let _ = execute!(std::io::stdout(), DisableMouseCapture);
    }
    ratatui::restore();
    result
}

fn event_loop(terminal: &mut ratatui::DefaultTerminal, tui: &mut Tui) -> anyhow::Result<()> {
    loop {
        tui.core.poll();
        terminal.draw(|f| draw::draw(tui, f))?;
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

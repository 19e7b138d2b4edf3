//! The terminal workbench driven as a user would, through key events into ratatui's `TestBackend` at
//! 80×24: open a sample cohort, change a stance threshold and see the stride count and the summary change,
//! sort by the difference to optical, select a stride, exclude it with a note, export (and be asked before
//! an overwrite), open the help. What is asserted is read off the drawn screen and the files written.
#![cfg(feature = "tui")]

mod sessioncommon;

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers, MouseButton, MouseEvent, MouseEventKind};
use fpalab::tui::app::{self, param_rows, ChartKind, Column, Focus, KEYS};
use fpalab::tui::{draw, Tui};
use fpalab::workbench::state;
use fpalab::workbench::{load, Core};
use ratatui::backend::TestBackend;
use ratatui::Terminal;

fn screen(term: &Terminal<TestBackend>) -> String {
    let b = term.backend().buffer();
    let mut s = String::new();
    for y in 0..b.area.height {
        for x in 0..b.area.width {
            s.push_str(b[(x, y)].symbol());
        }
        s.push('\n');
    }
    s
}

fn press(t: &mut Tui, term: &mut Terminal<TestBackend>, code: KeyCode) -> String {
    t.key(KeyEvent::new(code, KeyModifiers::NONE));
    term.draw(|f| draw::draw(t, f)).unwrap();
    screen(term)
}

fn typed(t: &mut Tui, term: &mut Terminal<TestBackend>, text: &str) -> String {
    for c in text.chars() {
        t.key(KeyEvent::new(KeyCode::Char(c), KeyModifiers::NONE));
    }
    press(t, term, KeyCode::Enter)
}

/// The number after `label` in the header line ("… · 45 strides · …").
fn header_strides(screen: &str) -> usize {
    let head = screen.lines().next().unwrap();
    let i = head.find(" strides").expect("stride count in the header");
    head[..i].rsplit(' ').next().unwrap().parse().unwrap()
}

#[test]
fn a_reviewer_session_in_80x24() {
    let tmp = tempfile::tempdir().unwrap();
    let cohort = tmp.path().join("cohort");
    for p in ["P02", "P03"] {
        sessioncommon::session_copy(&cohort, p);
    }
    let out = tmp.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    let mut t = Tui::new(Core::default());
    t.no_color = true;
    t.export_dir = out.clone();
    t.core.open(load::Request::Path(cohort.clone()));
    t.core.wait_for_background();
    let mut term = Terminal::new(TestBackend::new(80, 24)).unwrap();
    term.draw(|f| draw::draw(&mut t, f)).unwrap();
    let s0 = screen(&term);
    let n_trials = fpalab::tui::app::trials(&t.core.state).len();
    assert!(s0.contains("P02") && s0.contains(&format!("trials 1/{n_trials}")), "the trial list:\n{s0}");
    assert!(n_trials >= 4, "both participants' trials are listed: {n_trials}");
    let n0 = header_strides(&s0);
    assert_eq!(n0, state::stride_count(&t.core.state));
    assert!(n0 > 20, "{s0}");
    assert!(s0.contains("pdp") && s0.contains("RMSE"), "the summary is drawn:\n{s0}");
    let e0 = t.core.state.results.estimate.clone().unwrap();
    let pdp_n = |t: &Tui| {
        let e = t.core.state.results.estimate.clone().unwrap();
        fpalab::workbench::derived::live_summary(&t.core.state, &e)
            .iter()
            .find(|r| r.method == "pdp")
            .map(|r| r.n_steps)
    };
    let n_sum0 = pdp_n(&t).expect("a PDP row against the optical reference");

    // Parameters pane: walk down to the minimum stance duration, type 0.6 s, Enter.
    press(&mut t, &mut term, KeyCode::Tab); // strides → parameters
    assert_eq!(t.focus, Focus::Params);
    let row = param_rows().iter().position(|r| r.is_some_and(|s| s.key == "stance.min_duration_s")).unwrap();
    for _ in 0..row {
        press(&mut t, &mut term, KeyCode::Down);
    }
    let s = press(&mut t, &mut term, KeyCode::Enter);
    assert!(s.contains("stance.min_duration_s ="), "the edit prompt:\n{s}");
    for _ in 0..10 {
        press(&mut t, &mut term, KeyCode::Backspace);
    }
    let s1 = typed(&mut t, &mut term, "0.6");
    assert_eq!(t.core.state.params.stance.min_duration_s, 0.6);
    let n1 = header_strides(&s1);
    assert!(n1 < n0, "a 0.6 s minimum stance keeps fewer strides: {n1} vs {n0}\n{s1}");
    assert!(s1.contains("unsaved"), "the header marks unsaved parameters:\n{s1}");
    t.core.wait_for_background();
    let n_sum1 = pdp_n(&t).unwrap_or(0);
    assert!(n_sum1 < n_sum0, "summary n {n_sum1} vs {n_sum0}");
    // `d` puts the default back: the count returns.
    let s = press(&mut t, &mut term, KeyCode::Char('d'));
    assert_eq!(header_strides(&s), n0);
    t.core.wait_for_background();

    // Sort by ΔPDP (column 6): the table's order is by PDP − optical, missing values last.
    press(&mut t, &mut term, KeyCode::BackTab); // back to the strides
    let s = press(&mut t, &mut term, KeyCode::Char('6'));
    assert_eq!(t.sort, Column::DiffPdp);
    assert!(s.contains("sort ΔPDP↑"), "{s}");
    let rows = fpalab::workbench::derived::stride_rows(&t.core.state, &e0);
    let d: Vec<Option<f64>> =
        t.order().iter().map(|&k| Some(rows[k].fpa_pdp_deg? - rows[k].fpa_optical_deg?)).collect();
    let known: Vec<f64> = d.iter().map_while(|x| *x).collect();
    assert!(known.len() > 5 && known.windows(2).all(|w| w[0] <= w[1]), "{d:?}");
    assert!(d[known.len()..].iter().all(|x| x.is_none()), "missing differences sort last");
    // `w`: the worst stride (largest |ΔPDP|) is selected.
    press(&mut t, &mut term, KeyCode::Char('w'));
    let k = t.core.state.selected.expect("a stride selected");
    let worst = rows
        .iter()
        .enumerate()
        .filter_map(|(i, r)| Some((i, (r.fpa_pdp_deg? - r.fpa_optical_deg?).abs())))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    assert_eq!(k, worst.0);

    // Select another stride with `n`, exclude it with a note.
    press(&mut t, &mut term, KeyCode::Char('1')); // back to stride order
    press(&mut t, &mut term, KeyCode::Home);
    let straight = rows.iter().position(|r| r.is_straight()).unwrap();
    for _ in 0..straight {
        press(&mut t, &mut term, KeyCode::Char('n'));
    }
    assert_eq!(t.core.state.selected, Some(straight));
    let s = press(&mut t, &mut term, KeyCode::Char('x'));
    assert!(s.contains(&format!("exclude stride {straight}, note:")), "{s}");
    let s = typed(&mut t, &mut term, "heel marker swapped");
    let review =
        std::fs::read_to_string(cohort.join(&t.core.state.dataset.as_ref().unwrap().participant).join("review.toml"))
            .expect("review.toml written beside the session");
    assert!(review.contains("heel marker swapped"), "{review}");
    assert!(s.contains("reviewer:"), "the table shows the exclusion (the note is cut at 80 columns):\n{s}");
    assert_eq!(pdp_n(&t), Some(n_sum0 - 1), "the excluded stride left the summary");

    // Export the stride table; the second time the files exist and the app asks first.
    press(&mut t, &mut term, KeyCode::Char('e'));
    let s = press(&mut t, &mut term, KeyCode::Enter);
    let csv = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.to_string_lossy().ends_with("_steps.csv"));
    let csv = csv.unwrap_or_else(|| panic!("a stride CSV in {}:\n{s}", out.display()));
    assert!(std::fs::read_to_string(&csv).unwrap().contains("reviewer: heel marker swapped"));
    std::fs::write(&csv, "mine").unwrap();
    press(&mut t, &mut term, KeyCode::Char('e'));
    let s = press(&mut t, &mut term, KeyCode::Enter);
    assert!(s.contains("Overwrite them?"), "{s}");
    let s = press(&mut t, &mut term, KeyCode::Char('n'));
    assert!(!s.contains("Overwrite them?"));
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), "mine", "n keeps the user's file");
    // The current chart through `figures`.
    press(&mut t, &mut term, KeyCode::Char('E'));
    press(&mut t, &mut term, KeyCode::Enter);
    assert!(std::fs::read_dir(&out).unwrap().any(|e| e.unwrap().path().extension().is_some_and(|x| x == "svg")));

    // Help lists every key binding; Esc closes it; q quits.
    let s = press(&mut t, &mut term, KeyCode::Char('?'));
    for (k, _) in KEYS {
        assert!(s.contains(k), "help lacks `{k}`:\n{s}");
    }
    press(&mut t, &mut term, KeyCode::Esc);
    assert!(!t.help);
    press(&mut t, &mut term, KeyCode::Char('q'));
    assert!(t.quit);
}

#[test]
fn scales_up_and_every_chart_draws() {
    let mut t = Tui::new(Core::default());
    t.core.open(load::Request::Demo { duration_s: 60.0 });
    t.core.wait_for_background();
    for (w, h) in [(80, 24), (200, 60)] {
        let mut term = Terminal::new(TestBackend::new(w, h)).unwrap();
        for _ in 0..4 {
            let s = press(&mut t, &mut term, KeyCode::Char('c'));
            assert!(s.contains("[signals]") && s.contains("strides"), "{w}x{h}:\n{s}");
            // Braille dots are drawn in every chart.
            assert!(s.chars().any(|c| ('\u{2801}'..='\u{28ff}').contains(&c)), "{w}x{h} {:?}:\n{s}", t.chart);
        }
    }
}

fn key(t: &mut Tui, term: &mut Terminal<TestBackend>, code: KeyCode, m: KeyModifiers) -> String {
    t.key(KeyEvent::new(code, m));
    term.draw(|f| draw::draw(t, f)).unwrap();
    screen(term)
}

/// Replace the text of the open input field with `text` and press Enter.
fn retype(t: &mut Tui, term: &mut Terminal<TestBackend>, text: &str) -> String {
    let n = t.input.as_ref().expect("an input field open").text().chars().count();
    for _ in 0..n {
        t.key(KeyEvent::new(KeyCode::Backspace, KeyModifiers::NONE));
    }
    typed(t, term, text)
}

fn focus_on(t: &mut Tui, term: &mut Terminal<TestBackend>, f: Focus) {
    for _ in 0..4 {
        if t.focus == f {
            return;
        }
        key(t, term, KeyCode::Tab, KeyModifiers::NONE);
    }
    assert_eq!(t.focus, f);
}

fn click(t: &mut Tui, term: &mut Terminal<TestBackend>, kind: MouseEventKind, x: u16, y: u16) -> String {
    t.mouse(MouseEvent { kind, column: x, row: y, modifiers: KeyModifiers::NONE });
    term.draw(|f| draw::draw(t, f)).unwrap();
    screen(term)
}

/// Every binding the help lists, pressed once on a two-participant cohort at 80×24, with what it should
/// have done checked on the state and on the drawn screen. The list of covered keys must equal the
/// help's, so a new binding without a test here fails.
#[test]
fn every_key_binding_in_the_help_does_what_it_says() {
    let covered = [
        "q / Ctrl+C",
        "?",
        "Tab / Shift+Tab",
        "↑ ↓ / k j",
        "Enter",
        "← → / h l",
        "n / p",
        "1 … 8",
        "w",
        "c",
        "+ / -",
        "x / R",
        "f F g t",
        "d / D",
        "P",
        "a / u / r",
        "s / S",
        "L",
        "e / E",
        "o",
        "m",
        "mouse",
    ];
    let help: Vec<&str> = KEYS.iter().map(|(k, _)| *k).collect();
    assert_eq!(help, covered, "every key of the help has a check below");

    let tmp = tempfile::tempdir().unwrap();
    let cohort = tmp.path().join("cohort");
    for p in ["P02", "P03"] {
        sessioncommon::session_copy(&cohort, p);
    }
    let mut t = Tui::new(Core::default());
    t.no_color = true;
    t.export_dir = tmp.path().to_path_buf();
    t.core.open(load::Request::Path(cohort.clone()));
    t.core.wait_for_background();
    let mut term = Terminal::new(TestBackend::new(80, 24)).unwrap();
    term.draw(|f| draw::draw(&mut t, f)).unwrap();
    let none = KeyModifiers::NONE;

    // q / Ctrl+C quit (the flag the event loop ends on).
    key(&mut t, &mut term, KeyCode::Char('c'), KeyModifiers::CONTROL);
    assert!(t.quit, "Ctrl+C quits");
    t.quit = false;

    // Tab / Shift+Tab: strides → parameters → chart → trials → strides, and back.
    assert_eq!(t.focus, Focus::Strides);
    let mut seen = Vec::new();
    for _ in 0..4 {
        key(&mut t, &mut term, KeyCode::Tab, none);
        seen.push(t.focus);
    }
    assert_eq!(seen, [Focus::Params, Focus::Chart, Focus::Trials, Focus::Strides]);
    key(&mut t, &mut term, KeyCode::BackTab, KeyModifiers::SHIFT);
    assert_eq!(t.focus, Focus::Trials);

    // ↑ ↓ / k j in the trial list; Enter opens the trial.
    let names: Vec<String> =
        app::trials(&t.core.state).iter().map(|(s, tr)| format!("{} {}", s.participant, tr.name)).collect();
    key(&mut t, &mut term, KeyCode::Down, none);
    key(&mut t, &mut term, KeyCode::Char('j'), none);
    key(&mut t, &mut term, KeyCode::Char('k'), none);
    assert_eq!(t.trial_sel, 1);
    key(&mut t, &mut term, KeyCode::Enter, none);
    t.core.wait_for_background();
    let open = |t: &Tui| t.core.state.dataset.as_ref().map(|d| format!("{} {}", d.participant, d.trial));
    assert_eq!(open(&t).as_deref(), Some(names[1].as_str()), "Enter opened the second trial");
    let s = key(&mut t, &mut term, KeyCode::Up, none);
    assert!(s.contains(&format!("▶{}", names[1])), "the open trial is marked:\n{s}");

    // Strides: ↓ selects, End / Home / PgDn jump, n / p step.
    key(&mut t, &mut term, KeyCode::Tab, none);
    assert_eq!(t.focus, Focus::Strides);
    let n = state::stride_count(&t.core.state);
    assert!(n > 12, "{n}");
    key(&mut t, &mut term, KeyCode::Down, none);
    assert_eq!(t.core.state.selected, Some(0));
    key(&mut t, &mut term, KeyCode::End, none);
    assert_eq!(t.core.state.selected, Some(n - 1));
    key(&mut t, &mut term, KeyCode::Home, none);
    assert_eq!(t.core.state.selected, Some(0));
    key(&mut t, &mut term, KeyCode::PageDown, none);
    assert_eq!(t.core.state.selected, Some(10));
    key(&mut t, &mut term, KeyCode::PageUp, none);
    key(&mut t, &mut term, KeyCode::Char('n'), none);
    key(&mut t, &mut term, KeyCode::Char('n'), none);
    key(&mut t, &mut term, KeyCode::Char('p'), none);
    assert_eq!(t.core.state.selected, Some(1));

    // 1 … 8 sort by a column, the same key again reverses.
    for (i, c) in Column::ALL.iter().enumerate() {
        key(&mut t, &mut term, KeyCode::Char((b'1' + i as u8) as char), none);
        assert_eq!((t.sort, t.sort_desc), (*c, *c == Column::Stride), "key {}", i + 1);
    }
    let s = key(&mut t, &mut term, KeyCode::Char('2'), none);
    let s = if t.sort_desc { s } else { key(&mut t, &mut term, KeyCode::Char('2'), none) };
    assert!(t.sort == Column::Start && t.sort_desc && s.contains("sort start s↓"), "{s}");
    let starts: Vec<f64> = {
        let e = t.core.state.results.estimate.clone().unwrap();
        t.order().iter().map(|&k| e.strides[k].t_start_s).collect()
    };
    assert!(starts.windows(2).all(|w| w[0] >= w[1]), "descending start times");
    key(&mut t, &mut term, KeyCode::Char('1'), none);
    assert!(t.sort == Column::Stride && !t.sort_desc);

    // c: every chart in turn, each drawn (its own title line in the chart pane).
    let mut charts = Vec::new();
    for _ in 0..4 {
        let s = key(&mut t, &mut term, KeyCode::Char('c'), none);
        charts.push(t.chart);
        let expect = match t.chart {
            ChartKind::Fpa => "traj",
            ChartKind::Signals => "s of ",
            ChartKind::Drift => "RMSE per",
            ChartKind::Stride => "foot-flat free acceleration",
        };
        assert!(s.contains(expect), "{:?} lacks `{expect}`:\n{s}", t.chart);
    }
    assert_eq!(charts, [ChartKind::Signals, ChartKind::Drift, ChartKind::Stride, ChartKind::Fpa]);

    // ← → / h l scroll the signals window; + / - zoom it.
    while t.chart != ChartKind::Signals {
        key(&mut t, &mut term, KeyCode::Char('c'), none);
    }
    focus_on(&mut t, &mut term, Focus::Chart);
    t.window_start_s = 0.0;
    let w0 = t.window_s;
    key(&mut t, &mut term, KeyCode::Right, none);
    key(&mut t, &mut term, KeyCode::Char('l'), none);
    assert_eq!(t.window_start_s, w0);
    key(&mut t, &mut term, KeyCode::Char('h'), none);
    key(&mut t, &mut term, KeyCode::Left, none);
    assert_eq!(t.window_start_s, 0.0);
    key(&mut t, &mut term, KeyCode::Char('+'), none);
    assert_eq!(t.window_s, w0 / 2.0);
    let s = key(&mut t, &mut term, KeyCode::Char('-'), none);
    assert_eq!(t.window_s, w0);
    assert!(s.contains(&format!("0.0–{w0:.1} s of")), "{s}");

    // Parameters: ← → cycle a choice; Enter on a number edits, Esc cancels; d / D reset.
    focus_on(&mut t, &mut term, Focus::Params);
    let row_of = |key: &str| app::param_rows().iter().position(|r| r.is_some_and(|s| s.key == key)).unwrap();
    let goto = |t: &mut Tui, term: &mut Terminal<TestBackend>, row: usize| {
        key(t, term, KeyCode::Home, KeyModifiers::NONE);
        for _ in 0..row {
            key(t, term, KeyCode::Down, KeyModifiers::NONE);
        }
        assert_eq!(t.param_sel, row);
    };
    goto(&mut t, &mut term, row_of("method"));
    let m0 = t.core.state.params.method;
    key(&mut t, &mut term, KeyCode::Right, none);
    assert_ne!(t.core.state.params.method, m0);
    key(&mut t, &mut term, KeyCode::Char('h'), none);
    assert_eq!(t.core.state.params.method, m0);
    goto(&mut t, &mut term, row_of("stance.gyr_norm_max_dps"));
    key(&mut t, &mut term, KeyCode::Enter, none);
    let s = key(&mut t, &mut term, KeyCode::Char('7'), none);
    assert!(s.contains("stance.gyr_norm_max_dps ="), "{s}");
    key(&mut t, &mut term, KeyCode::Esc, none);
    assert!(t.input.is_none() && !t.quit, "Esc cancels the edit, does not quit");
    assert_eq!(t.core.state.params, fpalab::Params::default());
    key(&mut t, &mut term, KeyCode::Enter, none);
    let s = retype(&mut t, &mut term, "-5");
    assert!(s.contains("!|ω| max"), "an invalid value is marked `!` in the list:\n{s}");
    let w = t.core.warnings();
    assert!(w.iter().any(|x| x.starts_with("invalid parameters: parameter `stance.gyr_norm_max_dps`")), "{w:?}");
    key(&mut t, &mut term, KeyCode::Char('d'), none);
    assert_eq!(t.core.state.params, fpalab::Params::default(), "d resets the selected parameter");
    key(&mut t, &mut term, KeyCode::Right, none); // not a choice: nothing
    goto(&mut t, &mut term, row_of("method"));
    key(&mut t, &mut term, KeyCode::Char('l'), none);
    goto(&mut t, &mut term, row_of("heading_reset"));
    key(&mut t, &mut term, KeyCode::Enter, none); // a flag: Enter toggles
    assert!(!t.core.state.params.heading_reset);
    key(&mut t, &mut term, KeyCode::Char('D'), none);
    assert_eq!(t.core.state.params, fpalab::Params::default(), "D resets every parameter");
    t.core.wait_for_background();

    // P: the preset menu; ↓ Enter applies tan2021 (calibration kept), the header names it.
    let cal = t.core.state.params.calibration;
    let s = key(&mut t, &mut term, KeyCode::Char('P'), none);
    assert!(s.contains("parameter set") && s.contains("tan2021") && s.contains("fpalab"), "{s}");
    key(&mut t, &mut term, KeyCode::Down, none);
    key(&mut t, &mut term, KeyCode::Enter, none);
    t.core.wait_for_background();
    let s = key(&mut t, &mut term, KeyCode::Char('c'), KeyModifiers::NONE); // (redraws; c cycles the chart)
    assert_eq!(t.core.state.params.preset_name(), Some("tan2021"));
    assert_eq!(t.core.state.params.calibration, cal);
    assert_eq!(t.core.state.params.pdp.hanning_span_s, 0.29);
    assert!(s.lines().next().unwrap().contains("preset tan2021"), "{s}");
    key(&mut t, &mut term, KeyCode::Char('P'), none);
    key(&mut t, &mut term, KeyCode::Char('k'), none);
    key(&mut t, &mut term, KeyCode::Esc, none);
    assert_eq!(t.preset_menu, None);
    assert_eq!(t.core.state.params.preset_name(), Some("tan2021"), "Esc leaves the set as it was");
    key(&mut t, &mut term, KeyCode::Char('D'), none);

    // a / u / r: pin A, change B, see both; restore A; unpin.
    let n_a = state::stride_count(&t.core.state);
    key(&mut t, &mut term, KeyCode::Char('a'), none);
    assert!(t.core.state.pinned.is_some());
    goto(&mut t, &mut term, row_of("stance.min_duration_s"));
    key(&mut t, &mut term, KeyCode::Enter, none);
    let s = retype(&mut t, &mut term, "0.6");
    let n_b = state::stride_count(&t.core.state);
    assert!(n_b < n_a, "{n_b} vs {n_a}");
    assert!(s.contains(&format!("A (pinned) {n_a} · B (current) {n_b} strides · stance.min_duration_s")), "{s}");
    key(&mut t, &mut term, KeyCode::Char('r'), none);
    assert_eq!(state::stride_count(&t.core.state), n_a, "r restores A");
    let s = key(&mut t, &mut term, KeyCode::Char('u'), none);
    assert!(t.core.state.pinned.is_none() && !s.contains("A (pinned)"));

    // S saves under a name, s saves again (asking before it overwrites), L loads.
    let ptoml = tmp.path().join("mine.toml");
    key(&mut t, &mut term, KeyCode::Char('S'), none);
    let s = retype(&mut t, &mut term, ptoml.to_str().unwrap());
    assert!(ptoml.exists() && s.lines().next().unwrap().contains("mine.toml"), "{s}");
    goto(&mut t, &mut term, row_of("stance.gyr_norm_max_dps"));
    key(&mut t, &mut term, KeyCode::Enter, none);
    let s = retype(&mut t, &mut term, "44");
    assert!(s.contains("unsaved"), "{s}");
    let s = key(&mut t, &mut term, KeyCode::Char('s'), none);
    assert!(s.contains("Overwrite them?") && s.contains("mine.toml"), "{s}");
    let s = key(&mut t, &mut term, KeyCode::Char('y'), none);
    assert!(!s.contains("unsaved"), "{s}");
    assert_eq!(fpalab::Params::load(&ptoml).unwrap().stance.gyr_norm_max_dps, 44.0);
    key(&mut t, &mut term, KeyCode::Char('D'), none);
    key(&mut t, &mut term, KeyCode::Char('L'), none);
    retype(&mut t, &mut term, ptoml.to_str().unwrap());
    assert_eq!(t.core.state.params.stance.gyr_norm_max_dps, 44.0, "L loaded the file");
    key(&mut t, &mut term, KeyCode::Char('D'), none);
    t.core.wait_for_background();

    // x excludes the selected stride with a note, x again takes it back; R reads review.toml again.
    focus_on(&mut t, &mut term, Focus::Strides);
    key(&mut t, &mut term, KeyCode::Home, none);
    let k = t.core.state.selected.unwrap();
    key(&mut t, &mut term, KeyCode::Char('x'), none);
    typed(&mut t, &mut term, "sock slipped");
    let review_path = state::review_path(t.core.state.dataset.as_ref().unwrap());
    let with_note = std::fs::read_to_string(&review_path).unwrap();
    assert!(with_note.contains("sock slipped"));
    assert!(state::review_reasons(&t.core.state)[k].is_some());
    key(&mut t, &mut term, KeyCode::Char('x'), none);
    assert!(state::review_reasons(&t.core.state)[k].is_none(), "x un-excludes");
    assert!(!std::fs::read_to_string(&review_path).unwrap_or_default().contains("sock slipped"));
    std::fs::write(&review_path, &with_note).unwrap(); // another reviewer's edit on disk
    let s = key(&mut t, &mut term, KeyCode::Char('R'), none);
    assert!(state::review_reasons(&t.core.state)[k].is_some(), "R read the file again");
    assert!(s.contains("excluded by a reviewer"), "the warning line says so:\n{s}");

    // f / F / g / t set the feedback lane (drawn under the FPA chart); the lane's counts are the core's.
    while t.chart != ChartKind::Fpa {
        key(&mut t, &mut term, KeyCode::Char('c'), none);
    }
    let lane_line = |s: &str| s.lines().find(|l| l.contains("│fired ")).map(str::to_string);
    let fired_of = |t: &Tui| {
        let l = fpalab::workbench::feedback::feedback_lane(&t.core.state).expect("a lane");
        format!("fired {}/{}", l.summary.fired, l.summary.given)
    };
    let s = key(&mut t, &mut term, KeyCode::Char('f'), none);
    assert!(s.contains("feedback band, low:high °") && s.contains("10:20"), "{s}");
    let s = retype(&mut t, &mut term, "-60:60");
    assert_eq!(t.core.state.feedback.band_deg, [-60.0, 60.0]);
    assert!(lane_line(&s).unwrap_or_default().contains("fired 0/"), "a band holding every FPA fires none:\n{s}");
    key(&mut t, &mut term, KeyCode::Char('f'), none);
    let s = retype(&mut t, &mut term, "10:20");
    assert!(lane_line(&s).unwrap_or_default().contains(&fired_of(&t)), "{s}");
    key(&mut t, &mut term, KeyCode::Char('f'), none);
    let s = retype(&mut t, &mut term, "20:10");
    assert!(s.contains("error: feedback band 20–10°"), "an inverted band is refused:\n{s}");
    assert_eq!(t.core.state.feedback.band_deg, [10.0, 20.0]);
    let s = key(&mut t, &mut term, KeyCode::Char('F'), none);
    assert!(s.contains("feedback rule, last or mean:N") && s.contains("mean:3"), "{s}");
    let s = retype(&mut t, &mut term, "last");
    assert_eq!(t.core.state.feedback.rule, fpalab::stream::feedback::FeedbackRule::LastStride);
    assert!(lane_line(&s).unwrap_or_default().contains(&fired_of(&t)), "{s}");
    key(&mut t, &mut term, KeyCode::Char('F'), none);
    let s = retype(&mut t, &mut term, "mean:0");
    assert!(s.contains("error: feedback rule"), "{s}");
    let gating = t.core.state.feedback.gating;
    let s = key(&mut t, &mut term, KeyCode::Char('g'), none);
    assert_eq!(t.core.state.feedback.gating, !gating);
    assert!(lane_line(&s).unwrap_or_default().contains(&fired_of(&t)), "{s}");
    key(&mut t, &mut term, KeyCode::Char('g'), none);
    let traj = t.core.state.feedback.trajectory;
    key(&mut t, &mut term, KeyCode::Char('t'), none);
    assert_eq!(t.core.state.feedback.trajectory, !traj);
    key(&mut t, &mut term, KeyCode::Char('t'), none);

    // m lists every warning and message; Esc closes it.
    let s = key(&mut t, &mut term, KeyCode::Char('m'), none);
    assert!(t.show_messages && s.contains("warnings and messages"), "{s}");
    key(&mut t, &mut term, KeyCode::Esc, none);
    assert!(!t.show_messages);

    // w ranks by |IMU − optical| and selects the worst (checked in the other test); here: the title says so.
    key(&mut t, &mut term, KeyCode::Char('w'), none);
    assert!(t.sort_abs && t.sort_desc && t.core.state.selected.is_some());

    // e / E export into the folder typed (here the default: the export folder).
    key(&mut t, &mut term, KeyCode::Char('e'), none);
    key(&mut t, &mut term, KeyCode::Enter, none);
    key(&mut t, &mut term, KeyCode::Char('E'), none);
    key(&mut t, &mut term, KeyCode::Enter, none);
    let files: Vec<String> =
        std::fs::read_dir(tmp.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert!(files.iter().any(|f| f.ends_with("_steps.csv")) && files.iter().any(|f| f.ends_with(".png")), "{files:?}");

    // o opens another session by path.
    key(&mut t, &mut term, KeyCode::Char('o'), none);
    retype(&mut t, &mut term, cohort.join("P03").to_str().unwrap());
    t.core.wait_for_background();
    assert_eq!(t.core.state.dataset.as_ref().unwrap().participant, "P03");
    let names: Vec<String> =
        app::trials(&t.core.state).iter().map(|(s, tr)| format!("{} {}", s.participant, tr.name)).collect();
    assert!(names.iter().all(|n| n.starts_with("P03 ")), "the session's own trials: {names:?}");

    // The mouse: a chart tab, a stride row, a trial row, the wheel over the parameters.
    let (tab, kind) = t.areas.tabs.iter().find(|(_, c)| *c == ChartKind::Drift).copied().unwrap();
    click(&mut t, &mut term, MouseEventKind::Down(MouseButton::Left), tab.x + 1, tab.y);
    assert_eq!(t.chart, kind);
    key(&mut t, &mut term, KeyCode::Char('1'), none);
    let a = t.areas.strides;
    t.stride_offset = 0;
    click(&mut t, &mut term, MouseEventKind::Down(MouseButton::Left), a.x + 3, a.y + 2 + 3);
    assert_eq!((t.focus, t.core.state.selected), (Focus::Strides, Some(3)), "the fourth row is stride 3");
    let p0 = t.param_sel;
    let a = t.areas.params;
    click(&mut t, &mut term, MouseEventKind::ScrollDown, a.x + 2, a.y + 2);
    assert_eq!((t.focus, t.param_sel), (Focus::Params, p0 + 1));
    let a = t.areas.trials;
    click(&mut t, &mut term, MouseEventKind::Down(MouseButton::Left), a.x + 2, a.y + 1);
    t.core.wait_for_background();
    assert_eq!(t.focus, Focus::Trials);
    assert_eq!(open(&t), Some(names[t.trial_sel].clone()), "a click opens the trial under it");

    // ? shows the help, q closes it (and does not quit), q then quits.
    key(&mut t, &mut term, KeyCode::Char('?'), none);
    key(&mut t, &mut term, KeyCode::Char('q'), none);
    assert!(!t.help && !t.quit);
    key(&mut t, &mut term, KeyCode::Char('q'), none);
    assert!(t.quit);
}

fn data(rel: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data").join(rel)
}

/// `fpalab tui FILE.csv`: one raw IMU recording without a session (x-io's short walk, a copy, since the
/// review file is written beside it). The strides drawn are `fpalab analyze`'s (the library run on the
/// same file with the same parameters), the calibration fallback is said on the warnings line, the summary
/// says there is no optical reference, a threshold change re-runs, an exclusion lands in
/// `short_walk.csv.review.toml`, the export carries the note and the warning.
#[test]
fn a_single_imu_file_in_80x24() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("short_walk.csv");
    std::fs::copy(data("xio/short_walk.csv"), &file).unwrap();
    let out = tmp.path().join("out");
    std::fs::create_dir_all(&out).unwrap();
    let mut t = Tui::new(Core::default());
    t.no_color = true;
    t.export_dir = out.clone();
    t.core.open(load::Request::Path(file.clone()));
    t.core.wait_for_background();
    assert!(t.core.state.results.error.is_none(), "{:?}", t.core.state.results.error);
    let mut term = Terminal::new(TestBackend::new(80, 24)).unwrap();
    term.draw(|f| draw::draw(&mut t, f)).unwrap();
    let s0 = screen(&term);

    // The same strides as the library's analysis of the file (what `fpalab analyze` prints).
    let p = fpalab::Params::default();
    let a = fpalab::analysis::analyze_raw_file(&file, Some("xio"), fpalab::model::Side::Right, &p).unwrap();
    let n0 = header_strides(&s0);
    assert_eq!(n0, a.estimate.strides.len(), "{s0}");
    assert!(n0 >= 10, "the short walk has strides: {n0}");
    let e = t.core.state.results.estimate.clone().unwrap();
    for (x, y) in e.strides.iter().zip(&a.estimate.strides) {
        for (u, v) in [(x.fpa_pdp_deg, y.fpa_pdp_deg), (x.fpa_traj_deg, y.fpa_traj_deg)] {
            assert!(u == v || (u.unwrap() - v.unwrap()).abs() < 1e-9, "{u:?} vs {v:?}");
        }
    }
    let first = &e.strides[0];
    let row0 = format!("0   {:.1}", first.t_start_s);
    assert!(s0.contains(&row0), "stride 0 at {:.1} s in the table:\n{s0}", first.t_start_s);
    assert!(s0.contains("short_walk.csv (natural, right)"), "the header names the file:\n{s0}");
    assert!(s0.contains("│short_walk.csv"), "the trial pane shows the one file:\n{s0}");
    assert!(a.warnings.iter().any(|w| w.contains("a single file lacks")), "{:?}", a.warnings);
    assert!(s0.contains("⚠ calibration: dynamic needs calibration trials, which a single file lacks"), "{s0}");
    assert!(s0.contains("no optical reference"), "the summary says why it is empty:\n{s0}");
    assert!(s0.contains('–'), "no optical column values:\n{s0}");
    assert!(s0.contains("│fired ") && s0.contains("no optical: not judged"), "the lane, unjudged:\n{s0}");

    // Charts: every one but the drift curve (which needs mocap, and says so) draws braille.
    for _ in 0..4 {
        let s = press(&mut t, &mut term, KeyCode::Char('c'));
        let braille = s.chars().any(|c| ('\u{2801}'..='\u{28ff}').contains(&c));
        match t.chart {
            ChartKind::Drift => assert!(s.contains("The drift curve needs an optical reference"), "{s}"),
            c => assert!(braille, "{c:?}:\n{s}"),
        }
    }

    // A longer minimum stance: fewer strides, at once, the same count as the library's with that value.
    focus_on(&mut t, &mut term, Focus::Params);
    let row = param_rows().iter().position(|r| r.is_some_and(|s| s.key == "stance.min_duration_s")).unwrap();
    for _ in 0..row {
        press(&mut t, &mut term, KeyCode::Down);
    }
    press(&mut t, &mut term, KeyCode::Enter);
    let s1 = retype(&mut t, &mut term, "0.6");
    let mut p6 = p.clone();
    p6.stance.min_duration_s = 0.6;
    let a6 = fpalab::analysis::analyze_raw_file(&file, Some("xio"), fpalab::model::Side::Right, &p6).unwrap();
    assert_eq!(header_strides(&s1), a6.estimate.strides.len(), "{s1}");
    assert!(header_strides(&s1) < n0, "{s1}");
    press(&mut t, &mut term, KeyCode::Char('D'));
    t.core.wait_for_background();

    // Exclude a stride with a note: the review file beside the recording.
    focus_on(&mut t, &mut term, Focus::Strides);
    press(&mut t, &mut term, KeyCode::Home);
    press(&mut t, &mut term, KeyCode::Char('n'));
    let k = t.core.state.selected.unwrap();
    press(&mut t, &mut term, KeyCode::Char('x'));
    let s = typed(&mut t, &mut term, "strap loose");
    let review = std::fs::read_to_string(tmp.path().join("short_walk.csv.review.toml")).expect("review file");
    assert!(review.contains("strap loose"), "{review}");
    assert!(state::review_reasons(&t.core.state)[k].is_some());
    assert!(s.contains("reviewer:"), "{s}");

    // Export the stride table: the note and the calibration warning in the file.
    press(&mut t, &mut term, KeyCode::Char('e'));
    press(&mut t, &mut term, KeyCode::Enter);
    let csv = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.to_string_lossy().ends_with("_steps.csv"))
        .expect("a stride CSV");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.contains("reviewer: strap loose"), "{text}");
    assert!(text.lines().any(|l| l.starts_with('#') && l.contains("a single file lacks")), "{text}");

    // E exports the chart on screen through `figures`: the signals, then the selected stride; the same
    // export again asks before it overwrites, n keeps the user's file, y replaces it.
    let svg_of = |view: &str| -> std::path::PathBuf {
        std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().path())
            .find(|p| p.to_string_lossy().ends_with(&format!("_{view}.svg")))
            .unwrap_or_else(|| panic!("no {view} SVG in {}", out.display()))
    };
    for (chart, view, title) in [
        (ChartKind::Signals, "signals", "Stance detector signals — short_walk.csv"),
        (ChartKind::Stride, "step-inspector", "Free acceleration in F"),
    ] {
        while t.chart != chart {
            press(&mut t, &mut term, KeyCode::Char('c'));
        }
        press(&mut t, &mut term, KeyCode::Char('E'));
        let s = press(&mut t, &mut term, KeyCode::Enter);
        assert!(!s.contains("Overwrite them?"), "{s}");
        let svg = std::fs::read_to_string(svg_of(view)).unwrap();
        assert!(svg.contains(title), "the {view} figure: {}", &svg[..svg.len().min(400)]);
        assert!(svg_of(view).with_extension("png").exists());
    }
    let stride_svg = svg_of("step-inspector");
    std::fs::write(&stride_svg, "mine").unwrap();
    press(&mut t, &mut term, KeyCode::Char('E'));
    let s = press(&mut t, &mut term, KeyCode::Enter);
    assert!(s.contains("Overwrite them?") && s.contains("step-inspector.svg"), "{s}");
    press(&mut t, &mut term, KeyCode::Char('n'));
    assert_eq!(std::fs::read_to_string(&stride_svg).unwrap(), "mine", "n keeps the user's figure");
    press(&mut t, &mut term, KeyCode::Char('E'));
    press(&mut t, &mut term, KeyCode::Enter);
    let s = press(&mut t, &mut term, KeyCode::Char('y'));
    assert!(!s.contains("Overwrite them?"), "{s}");
    assert!(std::fs::read_to_string(&stride_svg).unwrap().contains("Free acceleration in F"), "y overwrote it");
    press(&mut t, &mut term, KeyCode::Char('q'));
    assert!(t.quit);
}

/// Cells drawn with a colour (foreground or background other than the terminal's own).
fn coloured(term: &Terminal<TestBackend>) -> usize {
    let b = term.backend().buffer();
    b.content().iter().filter(|c| c.fg != ratatui::style::Color::Reset || c.bg != ratatui::style::Color::Reset).count()
}

/// `NO_COLOR`: no cell of any screen (every chart, the A/B compare, an error, the help, the messages, the
/// preset menu, the "overwrite?" question) carries a colour, while the same screens with colours on do, so
/// the check can fail. The meaning stays in text and glyphs: each series of the FPA chart has its own
/// marker named in the legend, the thresholds are written in the signal panels' titles, errors and
/// warnings are prefixed, the selection is reversed video.
#[test]
fn no_color_draws_no_colour_and_keeps_the_meaning() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = sessioncommon::session_copy(tmp.path(), "P02");
    let mut screens = Vec::new();
    for no_color in [true, false] {
        let mut t = Tui::new(Core::default());
        t.no_color = no_color;
        t.export_dir = tmp.path().to_path_buf();
        t.core.open(load::Request::Path(dir.clone()));
        t.core.wait_for_background();
        let mut term = Terminal::new(TestBackend::new(160, 50)).unwrap();
        let mut count = 0;
        let mut look = |t: &mut Tui, term: &mut Terminal<TestBackend>, code: KeyCode, what: &str| {
            let s = press(t, term, code);
            let n = coloured(term);
            if no_color {
                assert_eq!(n, 0, "{n} coloured cells with NO_COLOR ({what}):\n{s}");
            }
            count += n;
            s
        };
        press(&mut t, &mut term, KeyCode::Char('n')); // a stride selected
        press(&mut t, &mut term, KeyCode::Char('a')); // A pinned
        let mut fpa = String::new();
        for _ in 0..4 {
            let s = look(&mut t, &mut term, KeyCode::Char('c'), "a chart");
            if t.chart == ChartKind::Fpa {
                fpa = s;
            } else if t.chart == ChartKind::Signals {
                let p = &t.core.state.params.stance;
                let thr = format!("thr {}, {}", p.acc_norm_min_mps2, p.acc_norm_max_mps2);
                assert!(s.contains(&thr), "the thresholds in words: `{thr}`\n{s}");
            }
        }
        focus_on(&mut t, &mut term, Focus::Params);
        let row = param_rows().iter().position(|r| r.is_some_and(|s| s.key == "stance.gyr_norm_max_dps")).unwrap();
        for _ in 0..row {
            press(&mut t, &mut term, KeyCode::Down);
        }
        press(&mut t, &mut term, KeyCode::Enter);
        let s = retype(&mut t, &mut term, "-5");
        // The estimator's error comes first on the warnings line (the views show the last valid results).
        assert!(s.contains(" ⚠ invalid parameters: parameter `stance.gyr_norm_max_dps`"), "{s}");
        look(&mut t, &mut term, KeyCode::Char('d'), "after the reset");
        look(&mut t, &mut term, KeyCode::Char('?'), "the help");
        look(&mut t, &mut term, KeyCode::Esc, "closing the help");
        look(&mut t, &mut term, KeyCode::Char('m'), "the messages");
        look(&mut t, &mut term, KeyCode::Esc, "closing the messages");
        look(&mut t, &mut term, KeyCode::Char('P'), "the preset menu");
        look(&mut t, &mut term, KeyCode::Esc, "closing the preset menu");
        std::fs::write(tmp.path().join("mine.toml"), "x").unwrap();
        look(&mut t, &mut term, KeyCode::Char('S'), "the path prompt");
        let s = retype(&mut t, &mut term, tmp.path().join("mine.toml").to_str().unwrap());
        assert!(s.contains("Overwrite them?"), "{s}");
        assert_eq!(coloured(&term) == 0, no_color, "the overwrite question");
        look(&mut t, &mut term, KeyCode::Char('n'), "after the answer");
        if no_color {
            // Each series its own glyph, named in the legend.
            for name in ["PDP ⠂", "traj •", "optical ▪", "A PDP ×", "selected █"] {
                assert!(fpa.contains(name), "legend `{name}`:\n{fpa}");
            }
            assert!(fpa.contains('•') && fpa.chars().any(|c| c == '▀' || c == '▄'), "{fpa}");
            let b = term.backend().buffer();
            assert!(
                b.content().iter().any(|c| c.modifier.contains(ratatui::style::Modifier::REVERSED)),
                "the selection and the header are in reverse video"
            );
        } else {
            assert!(count > 100, "with colours on the screens are coloured: {count} cells");
        }
        screens.push(count);
    }
    assert_eq!(screens[0], 0);
}

/// The feedback lane under the FPA chart (issue 17) at 200×60 on P02's toe-out trial (mocap loaded): per
/// stride, under its point of the plot, the cue (▲ toe out more, ▼ toe in more, · in band, ⊘ gated) and
/// the verdict against the optical FPA (✓ right, ✗ wrong, ○ missed), and the counts: each glyph count
/// and each number on the summary line equals the core's lane (`workbench::feedback::feedback_lane`, the
/// library's rule; the terminal has no copy of it), for three bands. The selected stride's cell is in
/// reverse video in the column of its `█` in the plot. At 80×24 the lane keeps one row and the summary.
#[test]
fn the_feedback_lane_under_the_fpa_chart() {
    use fpalab::stream::feedback::Verdict;
    use fpalab::workbench::feedback::{feedback_lane, FeedbackSetting, LaneCue};
    let tmp = tempfile::tempdir().unwrap();
    let dir = sessioncommon::session_copy(tmp.path(), "P02");
    let mut t = Tui::new(Core::default());
    t.no_color = true;
    t.core.open(load::Request::Path(dir));
    t.core.wait_for_background();
    assert!(t.core.state.dataset.as_ref().unwrap().reference.is_some(), "P02 TO has mocap");
    let mut term = Terminal::new(TestBackend::new(200, 60)).unwrap();
    let cell = |term: &Terminal<TestBackend>, x: u16, y: u16| term.backend().buffer()[(x, y)].clone();
    // The lane's row labelled `label` in the chart pane: its glyphs (column, symbol, reversed).
    let row = |t: &Tui, term: &Terminal<TestBackend>, label: &str| -> Vec<(u16, String, bool)> {
        let a = t.areas.chart;
        let y = (a.y + 1..a.bottom() - 1)
            .find(|&y| (0..3).map(|i| cell(term, a.x + 1 + i, y).symbol().to_string()).collect::<String>() == label)
            .unwrap_or_else(|| panic!("no `{label}` row in the chart pane:\n{}", screen(term)));
        (a.x + 4..a.right() - 1)
            .map(|x| (x, cell(term, x, y)))
            .filter(|(_, c)| c.symbol() != " ")
            .map(|(x, c)| (x, c.symbol().to_string(), c.modifier.contains(ratatui::style::Modifier::REVERSED)))
            .collect()
    };
    let mut seen = std::collections::HashMap::new();
    // Below, around and above P02's toe-out FPA (about 30°, trajectory within 1° of optical).
    for band in [[10.0, 20.0], [35.0, 45.0], [29.0, 30.0]] {
        t.send(fpalab::workbench::state::Command::SetFeedback(FeedbackSetting {
            band_deg: band,
            ..Default::default()
        }));
        let s = press(&mut t, &mut term, KeyCode::Char('1'));
        assert_eq!(t.chart, ChartKind::Fpa);
        let lane = feedback_lane(&t.core.state).expect("a lane");
        assert!(lane.judged);
        let count =
            |f: &dyn Fn(&fpalab::workbench::feedback::LaneStride) -> bool| lane.strides.iter().filter(|l| f(l)).count();
        let cues = row(&t, &term, "cue");
        let verdicts = row(&t, &term, "opt");
        let drawn = |r: &[(u16, String, bool)], g: &str| r.iter().filter(|c| c.1 == g).count();
        for (g, c) in
            [("▲", LaneCue::ToeOutMore), ("▼", LaneCue::ToeInMore), ("·", LaneCue::None), ("⊘", LaneCue::Gated)]
        {
            assert_eq!(drawn(&cues, g), count(&|l| l.cue == c), "{band:?} `{g}`:\n{s}");
            *seen.entry(g).or_insert(0) += drawn(&cues, g);
        }
        for (g, v) in [("✓", Verdict::Right), ("✗", Verdict::Wrong), ("○", Verdict::Missed)] {
            assert_eq!(drawn(&verdicts, g), count(&|l| l.verdict == Some(v)), "{band:?} `{g}`:\n{s}");
            *seen.entry(g).or_insert(0) += drawn(&verdicts, g);
        }
        let sm = &lane.summary;
        let line = s.lines().find(|l| l.contains("feedback: fired")).expect("the summary line");
        for piece in [
            format!("fired {}/{}", sm.fired, sm.given),
            format!("wrong {}/{}", sm.wrong, sm.fired_compared),
            format!("gated {}", sm.gated),
            format!("missed {}", sm.missed),
            format!("{}–{}° mean:3 traj", band[0], band[1]),
        ] {
            assert!(line.contains(&piece), "`{piece}` in `{line}`");
        }
        // Under the plot: right of the y axis (the `└` of the x axis), inside the pane.
        let a = t.areas.chart;
        let corner =
            (a.x..a.right()).find_map(|x| (a.y..a.bottom()).find(|&y| cell(&term, x, y).symbol() == "└").map(|_| x));
        let corner = corner.expect("the x axis corner");
        assert!(cues.iter().all(|c| c.0 > corner && c.0 < a.right() - 1), "{s}");
    }
    for g in ["▲", "▼", "·", "⊘", "✓", "✗", "○"] {
        assert!(seen[g] > 0, "the three bands draw every glyph: {seen:?}");
    }

    // Each selected stride in turn: reverse video in the lane, in the column of its █ in the plot.
    let lane = feedback_lane(&t.core.state).unwrap();
    let e = t.core.state.results.estimate.clone().unwrap();
    let ks: Vec<usize> = lane
        .strides
        .iter()
        .filter(|l| l.cue != LaneCue::NoFpa)
        .filter_map(|l| l.stride)
        .filter(|&k| e.strides[k].fpa_pdp_deg.is_some())
        .collect();
    assert!(ks.len() > 20, "{}", ks.len());
    let (n_ks, mut compared) = (ks.len(), 0);
    for k in ks {
        t.send(fpalab::workbench::state::Command::Select(Some(k)));
        term.draw(|f| draw::draw(&mut t, f)).unwrap();
        let s = screen(&term);
        let cues = row(&t, &term, "cue");
        let sel: Vec<u16> = cues.iter().filter(|c| c.2).map(|c| c.0).collect();
        assert_eq!(sel.len(), 1, "stride {k}: one reversed cell: {cues:?}");
        let a = t.areas.chart;
        let block: Vec<u16> = (a.y + 1..a.bottom() - 1)
            .filter(|&y| !s.lines().nth(y as usize).unwrap_or("").contains("selected"))
            .flat_map(|y| (a.x + 1..a.right() - 1).map(move |x| (x, y)))
            .filter(|&(x, y)| cell(&term, x, y).symbol() == "█")
            .map(|(x, _)| x)
            .collect();
        if block.is_empty() {
            continue; // under the legend box (drawn over the plot's top right)
        }
        compared += 1;
        assert_eq!(block, sel, "stride {k}: its █ and its lane cell share a column:\n{s}");
    }
    assert!(compared * 5 >= n_ks * 4, "{compared} of {n_ks} strides compared");

    // 80×24: the cue row (verdicts replacing the cues they judge) and the summary line.
    let mut small = Terminal::new(TestBackend::new(80, 24)).unwrap();
    let s = press(&mut t, &mut small, KeyCode::Char('1'));
    assert!(s.contains("│cue ") && s.contains("│fired ") && s.contains(" vs optical"), "{s}");
    assert!(!s.contains("│opt "), "{s}");
    assert!(KEYS.iter().any(|(k, what)| *k == "f F g t" && what.contains("feedback lane")));
}

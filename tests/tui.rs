//! The terminal workbench driven as a user would, through key events into ratatui's `TestBackend` at
//! 80×24: open a sample cohort, change a stance threshold and see the stride count and the summary change,
//! sort by the difference to optical, select a stride, exclude it with a note, export (and be asked before
//! an overwrite), open the help. What is asserted is read off the drawn screen and the files written.
#![cfg(feature = "tui")]

mod sessioncommon;

use crossterm::event::{KeyCode, KeyEvent, KeyModifiers};
use fpalab::tui::app::{param_rows, Column, Focus, KEYS};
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

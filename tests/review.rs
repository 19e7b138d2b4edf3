//! Reviewer exclusions (`review.toml`): the file round-trips, is never clobbered, reports malformed text
//! by line and column, names strides by time within a tolerance, reports stale exclusions, and is
//! honoured by `validate` (summary step counts) and by the CLI.
mod sessioncommon;

use fpalab::error::Error;
use fpalab::io::{self, Loaded};
use fpalab::model::{Cohort, Session};
use fpalab::params::{CalibrationMode, Params};
use fpalab::review::{self, ReviewFile, ReviewerExclusion, MATCH_TOLERANCE_S};
use fpalab::validate;
use std::path::Path;
#[cfg(feature = "cli")]
use std::process::Command;

fn excl(trial: &str, t: f64, note: &str) -> ReviewerExclusion {
    ReviewerExclusion::new(trial, t, note, Some("tester".into()))
}

fn load_session(dir: &Path) -> Session {
    match io::load_path(dir).unwrap() {
        Loaded::Session(s) => s,
        _ => panic!("not a session"),
    }
}

#[test]
fn round_trip_and_missing_file_is_empty() {
    let tmp = tempfile::tempdir().unwrap();
    let empty = review::load(tmp.path()).unwrap();
    assert!(empty.exclusions.is_empty());
    assert!(!empty.exists_on_disk());
    assert_eq!(empty.path, tmp.path().join("review.toml"));

    let mut r = empty;
    r.add(excl("NW", 12.34, "heel marker swapped; see notes\n(second line)"));
    r.add(excl("TO", 3.5, "turn \"early\""));
    r.add(ReviewerExclusion {
        trial: "NW".into(),
        t_start_s: 1.0,
        note: String::new(),
        reviewer: None,
        marked_at: None,
    });
    r.save().unwrap();
    let back = review::load(tmp.path()).unwrap();
    assert!(back.exists_on_disk());
    let mut want = r.exclusions.clone();
    want.sort_by(|a, b| a.trial.cmp(&b.trial).then(a.t_start_s.total_cmp(&b.t_start_s)));
    assert_eq!(back.exclusions, want);
    // the timestamp is RFC 3339 UTC
    let at = back.exclusions.iter().find(|x| x.t_start_s == 12.34).unwrap().marked_at.clone().unwrap();
    assert!(at.len() == 20 && at.ends_with('Z') && at.as_bytes()[10] == b'T', "{at}");
    // no temporary file left behind
    let names: Vec<String> =
        std::fs::read_dir(tmp.path()).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    assert_eq!(names, vec!["review.toml".to_string()]);
}

#[test]
fn save_refuses_a_file_changed_on_disk() {
    let tmp = tempfile::tempdir().unwrap();
    let mut a = review::load(tmp.path()).unwrap();
    let mut b = review::load(tmp.path()).unwrap();
    a.add(excl("NW", 2.0, "from a"));
    a.save().unwrap();
    // b loaded before a saved: the file appeared since, so b must not overwrite it
    b.add(excl("NW", 5.0, "from b"));
    let e = b.save().unwrap_err().to_string();
    assert!(e.contains("changed on disk") && e.contains("review.toml"), "{e}");
    assert_eq!(review::load(tmp.path()).unwrap().exclusions.len(), 1);
    // a can keep saving its own changes; an edit by hand in between is protected too
    a.add(excl("NW", 3.0, "again"));
    a.save().unwrap();
    let text = std::fs::read_to_string(tmp.path().join("review.toml")).unwrap();
    std::fs::write(tmp.path().join("review.toml"), text.replace("again", "edited by hand")).unwrap();
    a.add(excl("NW", 4.0, "lost?"));
    assert!(a.save().is_err());
    assert!(std::fs::read_to_string(tmp.path().join("review.toml")).unwrap().contains("edited by hand"));
    // after a reload the change can be made again
    a.reload().unwrap();
    assert_eq!(a.exclusions.len(), 2);
    a.add(excl("NW", 4.0, "now"));
    a.save().unwrap();
    assert_eq!(review::load(tmp.path()).unwrap().exclusions.len(), 3);
}

#[test]
fn malformed_files_name_line_and_column() {
    let p = Path::new("/some/where/review.toml");
    let cases: [(&str, usize, &str); 5] = [
        ("[[exclusion]]\ntrial = \"NW\"\nt_start_s = \"soon\"\nnote = \"x\"\n", 3, "t_start_s"),
        ("[[exclusion]]\ntrial = \"NW\"\nt_start_s = 1.0\nnote = \"x\"\ncolour = \"red\"\n", 5, "colour"),
        ("[[exclusion]]\ntrial = \"NW\"\nt_start = 1.0\nnote = \"x\"\n", 3, "t_start"),
        ("[[exclusion]]\ntrial = \"\"\nt_start_s = 1.0\nnote = \"x\"\n", 2, "trial"),
        ("\n\n[[exclusion]]\ntrial = \"NW\"\nt_start_s = -3.0\nnote = \"x\"\n", 5, "t_start_s"),
    ];
    for (text, line, word) in cases {
        match review::parse(p, text.as_bytes()) {
            Err(Error::Parse { path, line: l, column, message }) => {
                assert_eq!(path, p);
                assert_eq!(l, line, "{text:?}: {message}");
                assert!(column >= 1, "{column}");
                assert!(message.contains(word), "{text:?}: {message}");
            }
            other => panic!("{text:?}: expected a parse error, got {other:?}"),
        }
    }
    // a missing note is an error too, and the whole message names the file
    let e = review::parse(p, b"[[exclusion]]\ntrial = \"NW\"\nt_start_s = 1.0\n").unwrap_err().to_string();
    assert!(e.starts_with("/some/where/review.toml:") && e.contains("note"), "{e}");
    // a loaded file reports its own path
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("review.toml"), "[[exclusion]\n").unwrap();
    let e = review::load(tmp.path()).unwrap_err().to_string();
    assert!(e.contains(&tmp.path().join("review.toml").display().to_string()) && e.contains(":1:"), "{e}");
}

#[test]
fn tolerance_matching_and_stale_exclusions() {
    let starts = [1.00, 2.10, 3.15, 4.30];
    let mut r = ReviewFile::default();
    r.add(excl("NW", 2.10 + 0.8 * MATCH_TOLERANCE_S, "inside the tolerance"));
    r.add(excl("NW", 3.725, "between two strides, too far from both"));
    r.add(excl("NW", 4.30 - 0.2, "nearest to the last"));
    r.add(excl("TI", 2.10, "other trial"));
    let m = r.match_trial("NW", &starts);
    assert_eq!(m.per_stride.iter().filter(|x| x.is_some()).count(), 2);
    assert_eq!(m.reasons(&r)[1].as_deref(), Some("reviewer: inside the tolerance"));
    assert_eq!(m.reasons(&r)[3].as_deref(), Some("reviewer: nearest to the last"));
    assert!(m.per_stride[0].is_none() && m.per_stride[2].is_none());
    assert_eq!(m.stale.len(), 1);
    assert!(m.stale[0].why.contains("nearest starts at"), "{}", m.stale[0].why);
    // the stride index changes when a new stride appears earlier; the exclusion follows the time
    let shifted = [0.40, 1.02, 2.08, 3.15, 4.31];
    let m2 = r.match_trial("NW", &shifted);
    assert_eq!(m2.reasons(&r)[2].as_deref(), Some("reviewer: inside the tolerance"));
    assert_eq!(m2.reasons(&r)[4].as_deref(), Some("reviewer: nearest to the last"));
    // an unknown trial is stale, a known one is not
    let u = r.unknown_trials(&["NW", "TO"]);
    assert_eq!(u.len(), 1);
    assert_eq!(u[0].exclusion.trial, "TI");
    assert!(u[0].to_string().contains("no trial named `TI`"), "{}", u[0]);
    // no strides at all
    assert_eq!(r.match_trial("NW", &[]).stale.len(), 3);
}

#[test]
fn path_rules() {
    let tmp = tempfile::tempdir().unwrap();
    assert_eq!(review::path_for(tmp.path()), tmp.path().join("review.toml"));
    assert_eq!(review::path_for(&tmp.path().join("session.toml")), tmp.path().join("review.toml"));
    assert_eq!(review::path_for(&tmp.path().join("walk.csv")), tmp.path().join("walk.csv.review.toml"));
    assert_eq!(review::path_for(&tmp.path().join("walk.csv.review.toml")), tmp.path().join("walk.csv.review.toml"));
}

#[test]
fn validate_honours_review_and_ignore_review() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = sessioncommon::session_copy(tmp.path(), "P02");
    let session = load_session(&dir);
    let cohort = Cohort { root: tmp.path().to_path_buf(), sessions: vec![session.clone()] };
    let params = Params::default();
    let cals = [CalibrationMode::Fixture, CalibrationMode::Dynamic];
    let before = validate::validate_cohort(&cohort, &cals, &params, &|| {}).unwrap();
    let used = |s: &validate::StrideRow| s.trial == "NW" && s.excluded.is_empty() && s.fpa_optical_deg.is_some();
    // a stride in the statistics, named 0.1 s off its start
    let target = before.steps.iter().find(|s| used(s) && s.calibration == "fixture").unwrap().clone();
    let n_cell = |v: &validate::Validation, cal: &str, method: &str, cond: &str| {
        v.summary
            .iter()
            .find(|r| r.calibration == cal && r.method == method && r.condition == cond)
            .map_or(0, |r| r.n_steps)
    };
    let mut r = review::load(&dir).unwrap();
    r.add(excl("NW", target.t_start_s + 0.1, "foot scuffed; heel marker wobbles"));
    r.add(excl("NW", 99_999.0, "a stride that no longer exists"));
    r.add(excl("XX", 1.0, "a renamed trial"));
    r.save().unwrap();

    let after = validate::validate_cohort(&cohort, &cals, &params, &|| {}).unwrap();
    let n_straight = |v: &validate::Validation, trial: &str| {
        v.sessions[0].trials.iter().find(|t| t.trial == trial).map(|t| t.n_straight).unwrap()
    };
    assert_eq!(n_straight(&after, "NW") + 1, n_straight(&before, "NW"), "sync.csv's straight count");
    assert_eq!(n_straight(&after, "TI"), n_straight(&before, "TI"));
    for cal in ["fixture", "dynamic"] {
        for method in ["pdp", "trajectory"] {
            for cond in ["natural", "walking"] {
                assert_eq!(
                    n_cell(&after, cal, method, cond) + 1,
                    n_cell(&before, cal, method, cond),
                    "{cal} {method} {cond}"
                );
            }
            assert_eq!(n_cell(&after, cal, method, "toe-in"), n_cell(&before, cal, method, "toe-in"));
        }
        let row =
            after.steps.iter().find(|s| s.calibration == cal && s.t_start_s == target.t_start_s && s.trial == "NW");
        assert_eq!(row.unwrap().excluded, "reviewer: foot scuffed, heel marker wobbles");
    }
    assert_eq!(after.steps.iter().filter(|s| s.excluded.contains("reviewer")).count(), 2);
    let w = &after.sessions[0].warnings;
    assert_eq!(w.iter().filter(|w| w.contains("stale reviewer exclusion")).count(), 2, "{w:?}");
    assert!(w.iter().any(|w| w.contains("no trial named `XX`")), "{w:?}");

    let ignored =
        validate::validate_cohort_with(&cohort, &cals, &params, &|| {}, &validate::Options { ignore_review: true })
            .unwrap();
    assert_eq!(ignored.steps, before.steps);
    assert_eq!(format!("{:?}", ignored.summary), format!("{:?}", before.summary)); // NaN SDs: compare as text

    // a malformed review file stops the validation with its line
    std::fs::write(dir.join("review.toml"), "[[exclusion]]\ntrial = \"NW\"\nt_start_s = 1.0\nnote = 3\n").unwrap();
    let e = validate::validate_cohort(&cohort, &cals, &params, &|| {}).unwrap_err().to_string();
    assert!(e.contains("review.toml:4:"), "{e}");
}

#[cfg(feature = "cli")]
fn fpalab(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_fpalab")).args(args).output().unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[cfg(feature = "cli")]
#[test]
fn cli_add_list_analyze_remove() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = sessioncommon::session_copy(tmp.path(), "P02");
    let d = dir.to_str().unwrap();
    let (ok, help, _) = fpalab(&["review", "add", "--help"]);
    assert!(ok && help.contains("--t-start") && help.contains("--note"), "{help}");

    // a stride start from the analysis, given 0.05 s off
    let session = load_session(&dir);
    let data = fpalab::analysis::load_calibration_data(&session).unwrap();
    let a = fpalab::analysis::analyze_trial(&session, session.trial("NW").unwrap(), &data, &Params::default()).unwrap();
    let k = a.estimate.strides.iter().position(|s| s.is_clean()).unwrap();
    let t = a.estimate.strides[k].t_start_s;
    let t_arg = format!("{:.3}", t + 0.05);

    let (ok, _, err) = fpalab(&["review", "add", d, "--trial", "NW", "--t-start", &t_arg, "--note", "marker swap"]);
    assert!(ok, "{err}");
    assert!(dir.join("review.toml").is_file());
    assert!(err.contains(&format!("names stride {k} ")), "{err}");
    // a time where no stride starts is refused, an unknown trial too
    let (ok, _, err) = fpalab(&["review", "add", d, "--trial", "NW", "--t-start", "99999", "--note", "x"]);
    assert!(!ok && err.contains("no stride of NW starts within"), "{err}");
    let (ok, _, err) = fpalab(&["review", "add", d, "--trial", "ZZ", "--t-start", "1", "--note", "x"]);
    assert!(!ok && err.contains("no trial named `ZZ`"), "{err}");

    let (ok, out, err) = fpalab(&["review", "list", d, "--check"]);
    assert!(ok, "{err}");
    assert!(out.contains("marker swap") && out.contains(&format!("names stride {k} ")), "{out}");

    let (ok, out, err) = fpalab(&["analyze", d, "--trial", "NW", "--calibration", "fixture"]);
    assert!(ok, "{err}");
    assert!(out.contains("excluded (reviewer: marker swap)") && out.contains("1 excluded by a reviewer"), "{out}");
    let clean = |out: &str| -> usize {
        let l = out.lines().find(|l| l.starts_with("summary:")).unwrap();
        l.split(", ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap()
    };
    let (ok, out_ign, _) = fpalab(&["analyze", d, "--trial", "NW", "--calibration", "fixture", "--ignore-review"]);
    assert!(ok && !out_ign.contains("reviewer"), "{out_ign}");
    assert_eq!(clean(&out) + 1, clean(&out_ign));
    // the CSV carries the reason in its `excluded` column
    let csv = tmp.path().join("strides.csv");
    let (ok, _, err) = fpalab(&["analyze", d, "--trial", "NW", "--out", csv.to_str().unwrap()]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().find(|l| !l.starts_with('#')).unwrap();
    assert!(header.ends_with(",excluded"), "{header}");
    assert_eq!(text.lines().filter(|l| l.ends_with(",reviewer: marker swap")).count(), 1);

    let (ok, out, err) = fpalab(&["review", "remove", d, "--trial", "NW", "--t-start", &format!("{t:.3}")]);
    assert!(ok && out.contains("removed"), "{out}{err}");
    assert!(review::load(&dir).unwrap().exclusions.is_empty());
    let (ok, _, err) = fpalab(&["review", "remove", d, "--trial", "NW", "--t-start", &format!("{t:.3}")]);
    assert!(!ok && err.contains("no exclusion of trial `NW`"), "{err}");
}

proptest::proptest! {
    /// Strides 0.6–1.5 s apart (walking): an exclusion within the tolerance of a start names that stride
    /// and no other, however the strides are renumbered (a stride added in front); one half-way between
    /// two starts (more than the tolerance from both) is stale.
    #[test]
    fn matching_follows_the_time(
        gaps in proptest::collection::vec(0.6f64..1.5, 3..40),
        jitter in -0.999f64..0.999,
        pick in 0usize..1000,
        lead in 0.1f64..0.5,
    ) {
        let mut starts = vec![2.0];
        for g in &gaps {
            let last = *starts.last().unwrap();
            starts.push(last + g);
        }
        let k = pick % starts.len();
        let t = starts[k] + jitter * MATCH_TOLERANCE_S;
        let mut r = ReviewFile::default();
        r.add(excl("NW", t, "x"));
        let m = r.match_trial("NW", &starts);
        proptest::prop_assert_eq!(m.per_stride.iter().position(|x| x.is_some()), Some(k));
        proptest::prop_assert_eq!(m.per_stride.iter().filter(|x| x.is_some()).count(), 1);
        proptest::prop_assert!(m.stale.is_empty());
        // renumbered: a stride detected in front of all others
        let mut shifted = vec![starts[0] - lead - 0.6];
        shifted.extend(&starts);
        let m2 = r.match_trial("NW", &shifted);
        proptest::prop_assert_eq!(m2.per_stride.iter().position(|x| x.is_some()), Some(k + 1));
        // half-way between stride k and the next is further than the tolerance from both: stale
        if k + 1 < starts.len() {
            let mut r2 = ReviewFile::default();
            r2.add(excl("NW", 0.5 * (starts[k] + starts[k + 1]), "between"));
            let m3 = r2.match_trial("NW", &starts);
            proptest::prop_assert!(m3.per_stride.iter().all(|x| x.is_none()));
            proptest::prop_assert_eq!(m3.stale.len(), 1);
        }
    }
}

/// `fpalab figure` honours the review file like `validate` (a straight stride left out changes the
/// scatter figure), and `--ignore-review` draws it as if there were none.
#[test]
fn figure_honours_review_and_ignore_review() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = sessioncommon::session_copy(tmp.path(), "P02");
    let d = dir.to_str().unwrap();
    let fig = |name: &str, extra: &[&str]| -> String {
        let out = tmp.path().join(name);
        let mut args = vec!["figure", "scatter", d, "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        let (ok, _, err) = fpalab(&args);
        assert!(ok, "{err}");
        std::fs::read_to_string(out).unwrap()
    };
    let (ok, help, _) = fpalab(&["figure", "--help"]);
    assert!(ok && help.contains("--ignore-review"), "{help}");
    let plain = fig("before.svg", &[]);

    let session = load_session(&dir);
    let cohort = Cohort { root: tmp.path().to_path_buf(), sessions: vec![session] };
    let v = validate::validate_cohort(&cohort, &[CalibrationMode::Dynamic], &Params::default(), &|| {}).unwrap();
    let target = v.steps.iter().find(|s| s.trial == "NW" && s.excluded.is_empty()).unwrap();
    let mut r = review::load(&dir).unwrap();
    r.add(excl("NW", target.t_start_s, "checked by eye"));
    r.save().unwrap();

    assert_ne!(fig("reviewed.svg", &[]), plain, "the reviewer exclusion did not change the figure");
    assert_eq!(fig("ignored.svg", &["--ignore-review"]), plain);
}

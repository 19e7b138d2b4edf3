//! Reviewer exclusions: strides a person has looked at and left out of the statistics, with a note.
//!
//! They live in fpalab's own file `review.toml` beside the session's `session.toml` (for a single IMU file
//! without a manifest: `<file>.review.toml`, e.g. `walk.csv.review.toml`):
//!
//! ```toml
//! [[exclusion]]
//! trial = "NW"                 # the trial's name in the manifest (a single file: the file stem)
//! t_start_s = 12.34            # stride start (mid-stance), s since the first sample of the trial's IMU file
//! note = "heel marker swapped"
//! reviewer = "AB"              # optional
//! marked_at = "2026-12-13T06:30:00Z"   # optional, UTC
//! ```
//!
//! A stride is named by its trial and start time, not by its index: the index changes whenever a stance
//! parameter adds or removes a stride earlier in the trial, the start moves by a sample or two. An
//! exclusion applies to the stride of its trial whose start is nearest to `t_start_s`, if that is within
//! [`MATCH_TOLERANCE_S`] (0.25 s: a quarter of a typical 1 s stride, so it cannot reach a neighbour, and
//! much more than the few samples a stance parameter moves a mid-stance midpoint). An exclusion that
//! matches no stride is *stale*: it is reported ([`StaleExclusion`]), never silently dropped.
//!
//! `fpalab validate` and `fpalab analyze` honour the file (the reason `reviewer: <note>` goes into the
//! `excluded` column and the stride leaves the summary, drift and statistics; `--ignore-review` shows the
//! results without it); `fpalab review list|add|remove` edits it; the workbench marks strides in the step
//! inspector and saves at once. [`ReviewFile::save`] writes atomically (temporary file + rename) and
//! refuses to overwrite a file that changed on disk since it was loaded.

use crate::error::{Error, Result};
use crate::io::text::{line_col, toml_text};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Name of the review file in a session folder.
pub const REVIEW_FILE_NAME: &str = "review.toml";

/// How far an exclusion's `t_start_s` may be from a stride's start and still name it, s.
pub const MATCH_TOLERANCE_S: f64 = 0.25;

/// Prefix of the reason a reviewer exclusion puts into the `excluded` column.
pub const REASON_PREFIX: &str = "reviewer";

/// One stride a reviewer excluded from the statistics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReviewerExclusion {
    /// Trial name as in the manifest (for a single IMU file: its file stem).
    pub trial: String,
    /// Stride start (mid-stance), s since the first sample of the trial's IMU file.
    pub t_start_s: f64,
    /// Why the stride is excluded (free text).
    pub note: String,
    /// Who excluded it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reviewer: Option<String>,
    /// When, as an RFC 3339 UTC time (e.g. `2026-12-13T06:30:00Z`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub marked_at: Option<String>,
}

impl ReviewerExclusion {
    /// A new exclusion stamped with the current time.
    pub fn new(trial: impl Into<String>, t_start_s: f64, note: impl Into<String>, reviewer: Option<String>) -> Self {
        ReviewerExclusion {
            trial: trial.into(),
            t_start_s,
            note: note.into(),
            reviewer,
            marked_at: Some(now_rfc3339()),
        }
    }

    /// The reason written into the `excluded` column: `reviewer: <note>` (`;` and line breaks in the note
    /// become `,` and spaces, because `;` separates reasons).
    pub fn reason(&self) -> String {
        let note: String = self
            .note
            .trim()
            .chars()
            .map(|c| {
                if c == ';' {
                    ','
                } else if c.is_control() {
                    ' '
                } else {
                    c
                }
            })
            .collect();
        if note.is_empty() {
            REASON_PREFIX.to_string()
        } else {
            format!("{REASON_PREFIX}: {note}")
        }
    }
}

/// An exclusion that names no stride of the data it was applied to.
#[derive(Debug, Clone, PartialEq)]
pub struct StaleExclusion {
    pub exclusion: ReviewerExclusion,
    /// Why, in words (no such trial; no stride near that time, with the nearest one).
    pub why: String,
}

impl std::fmt::Display for StaleExclusion {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "stale reviewer exclusion (not applied): trial {} at {:.3} s (\"{}\"): {}",
            self.exclusion.trial, self.exclusion.t_start_s, self.exclusion.note, self.why
        )
    }
}

/// The reviewer exclusions of one session (or one single IMU file), and where they are kept.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReviewFile {
    /// The file they are read from and saved to.
    pub path: PathBuf,
    pub exclusions: Vec<ReviewerExclusion>,
    /// The file's bytes when it was loaded or last saved (`None`: there was no file); `save` refuses
    /// to overwrite a file whose bytes differ from these.
    on_disk: Option<Vec<u8>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    #[serde(default)]
    exclusion: Vec<toml::Spanned<RawExclusion>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawExclusion {
    trial: toml::Spanned<String>,
    t_start_s: toml::Spanned<f64>,
    note: String,
    #[serde(default)]
    reviewer: Option<String>,
    #[serde(default)]
    marked_at: Option<String>,
}

/// The review file of a session folder: `<dir>/review.toml`.
pub fn path_for_session_dir(session_dir: &Path) -> PathBuf {
    session_dir.join(REVIEW_FILE_NAME)
}

/// The review file of a single IMU file without a manifest: `<file>.review.toml`.
pub fn path_for_imu_file(imu: &Path) -> PathBuf {
    let mut name = imu.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(".review.toml");
    imu.with_file_name(name)
}

/// The trial name of a single IMU file without a manifest: its file stem (as `analysis::analyze_file`).
pub fn trial_of_file(imu: &Path) -> String {
    imu.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
}

/// The review file for what a command-line PATH names: a session folder or its `session.toml` →
/// `review.toml` beside it; a review file itself → that file; any other file (an IMU file) →
/// `<file>.review.toml`.
pub fn path_for(path: &Path) -> PathBuf {
    if path.is_dir() {
        return path_for_session_dir(path);
    }
    let name = path.file_name().map(|n| n.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    if name.ends_with("review.toml") {
        path.to_path_buf()
    } else if name.ends_with(".toml") {
        path_for_session_dir(path.parent().unwrap_or(Path::new("")))
    } else {
        path_for_imu_file(path)
    }
}

/// Load the review file of a session folder. A missing file is an empty review; a malformed one is an
/// [`Error::Parse`] naming the file, line and column (unknown keys are errors).
pub fn load(session_dir: &Path) -> Result<ReviewFile> {
    load_file(&path_for_session_dir(session_dir))
}

/// Load a review file by its path (missing = empty, see [`load`]).
pub fn load_file(path: &Path) -> Result<ReviewFile> {
    match std::fs::read(path) {
        Ok(bytes) => {
            let exclusions = parse(path, &bytes)?;
            Ok(ReviewFile { path: path.to_path_buf(), exclusions, on_disk: Some(bytes) })
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(ReviewFile::empty(path)),
        Err(e) => Err(Error::file(path, format!("cannot read the review file: {e}"))),
    }
}

/// Parse the bytes of a review file; `path` names it in messages.
pub fn parse(path: &Path, bytes: &[u8]) -> Result<Vec<ReviewerExclusion>> {
    let text = toml_text(path, bytes, "the review file")?;
    let raw: RawFile = toml::from_str(text).map_err(|e| {
        let (l, c) = e.span().map(|s| line_col(text, s.start)).unwrap_or((1, 1));
        let m = e.message().trim();
        let hint =
            if m.contains("expected") { "" } else { " (expected [[exclusion]] tables with trial, t_start_s, note)" };
        // toml's type errors point at the value without naming its key: name it.
        let key = text.lines().nth(l - 1).and_then(|line| line.split_once('=')).map(|(k, _)| k.trim()).unwrap_or("");
        let m = if !key.is_empty() && !key.starts_with('[') && !m.contains(key) {
            format!("{key}: {m}")
        } else {
            m.to_string()
        };
        Error::parse(path, l, c, format!("{m}{hint}"))
    })?;
    let mut out = Vec::with_capacity(raw.exclusion.len());
    for item in raw.exclusion {
        let x = item.into_inner();
        if x.trial.get_ref().trim().is_empty() {
            let (l, c) = line_col(text, x.trial.span().start);
            return Err(Error::parse(path, l, c, "trial: expected a trial name, found an empty string"));
        }
        let t = *x.t_start_s.get_ref();
        if !t.is_finite() || t < 0.0 {
            let (l, c) = line_col(text, x.t_start_s.span().start);
            return Err(Error::parse(path, l, c, format!("t_start_s: expected a finite time ≥ 0 s, found {t}")));
        }
        out.push(ReviewerExclusion {
            trial: x.trial.into_inner(),
            t_start_s: t,
            note: x.note,
            reviewer: x.reviewer,
            marked_at: x.marked_at,
        });
    }
    Ok(out)
}

/// Index of the start in `starts_s` nearest to `t_s`, if within `tolerance_s`.
pub fn nearest_within(starts_s: &[f64], t_s: f64, tolerance_s: f64) -> Option<usize> {
    let (k, d) = starts_s
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_finite())
        .map(|(k, s)| (k, (s - t_s).abs()))
        .min_by(|a, b| a.1.total_cmp(&b.1))?;
    (d <= tolerance_s).then_some(k)
}

/// Which strides of one trial the exclusions name.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TrialMatch {
    /// Per stride (same order as the starts given), the index into [`ReviewFile::exclusions`] that
    /// excludes it.
    pub per_stride: Vec<Option<usize>>,
    /// Exclusions of this trial that name no stride.
    pub stale: Vec<StaleExclusion>,
}

impl TrialMatch {
    /// Per stride, the reason it is excluded (`reviewer: <note>`), if it is.
    pub fn reasons(&self, review: &ReviewFile) -> Vec<Option<String>> {
        self.per_stride.iter().map(|i| i.and_then(|i| review.exclusions.get(i)).map(|x| x.reason())).collect()
    }
}

impl ReviewFile {
    /// No exclusions, to be saved at `path`.
    pub fn empty(path: impl Into<PathBuf>) -> Self {
        ReviewFile { path: path.into(), exclusions: Vec::new(), on_disk: None }
    }

    /// Whether the file existed when it was loaded (or has been saved since).
    pub fn exists_on_disk(&self) -> bool {
        self.on_disk.is_some()
    }

    /// Match this file's exclusions of `trial` to the trial's stride starts (s since the first IMU
    /// sample): each exclusion names the nearest stride within [`MATCH_TOLERANCE_S`]; when two name the
    /// same stride the nearer one wins and the other is stale.
    pub fn match_trial(&self, trial: &str, starts_s: &[f64]) -> TrialMatch {
        let mut per_stride: Vec<Option<usize>> = vec![None; starts_s.len()];
        let mut stale = Vec::new();
        for (i, x) in self.exclusions.iter().enumerate().filter(|(_, x)| x.trial == trial) {
            let Some(k) = nearest_within(starts_s, x.t_start_s, MATCH_TOLERANCE_S) else {
                let why = match nearest_within(starts_s, x.t_start_s, f64::INFINITY) {
                    Some(k) => format!(
                        "no stride starts within {MATCH_TOLERANCE_S} s (nearest starts at {:.3} s)",
                        starts_s[k]
                    ),
                    None => "the trial has no strides".to_string(),
                };
                stale.push(StaleExclusion { exclusion: x.clone(), why });
                continue;
            };
            match per_stride[k] {
                Some(j) if (self.exclusions[j].t_start_s - starts_s[k]).abs() <= (x.t_start_s - starts_s[k]).abs() => {
                    stale.push(StaleExclusion {
                        exclusion: x.clone(),
                        why: format!("another exclusion names the same stride ({:.3} s)", starts_s[k]),
                    });
                }
                Some(j) => {
                    stale.push(StaleExclusion {
                        exclusion: self.exclusions[j].clone(),
                        why: format!("another exclusion names the same stride ({:.3} s)", starts_s[k]),
                    });
                    per_stride[k] = Some(i);
                }
                None => per_stride[k] = Some(i),
            }
        }
        TrialMatch { per_stride, stale }
    }

    /// Exclusions whose trial is not among `trials` (e.g. a trial renamed in the manifest).
    pub fn unknown_trials(&self, trials: &[&str]) -> Vec<StaleExclusion> {
        self.exclusions
            .iter()
            .filter(|x| !trials.contains(&x.trial.as_str()))
            .map(|x| StaleExclusion {
                exclusion: x.clone(),
                why: format!("no trial named `{}` (trials: {})", x.trial, trials.join(", ")),
            })
            .collect()
    }

    /// The exclusion of `trial` nearest to `t_start_s` within [`MATCH_TOLERANCE_S`], as an index.
    pub fn find(&self, trial: &str, t_start_s: f64) -> Option<usize> {
        self.exclusions
            .iter()
            .enumerate()
            .filter(|(_, x)| x.trial == trial)
            .map(|(i, x)| (i, (x.t_start_s - t_start_s).abs()))
            .filter(|(_, d)| *d <= MATCH_TOLERANCE_S)
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }

    /// Add an exclusion; one already naming (within the tolerance) the same trial and time is replaced.
    /// Returns the replaced exclusion.
    pub fn add(&mut self, x: ReviewerExclusion) -> Option<ReviewerExclusion> {
        match self.find(&x.trial, x.t_start_s) {
            Some(i) => Some(std::mem::replace(&mut self.exclusions[i], x)),
            None => {
                self.exclusions.push(x);
                None
            }
        }
    }

    /// Remove the exclusion of `trial` nearest to `t_start_s` (within the tolerance) and return it.
    pub fn remove(&mut self, trial: &str, t_start_s: f64) -> Option<ReviewerExclusion> {
        self.find(trial, t_start_s).map(|i| self.exclusions.remove(i))
    }

    /// The file's text (a comment header, then one `[[exclusion]]` table each, sorted by trial and time).
    pub fn to_toml(&self) -> String {
        #[derive(Serialize)]
        struct Out<'a> {
            exclusion: Vec<&'a ReviewerExclusion>,
        }
        let mut sorted: Vec<&ReviewerExclusion> = self.exclusions.iter().collect();
        sorted.sort_by(|a, b| a.trial.cmp(&b.trial).then(a.t_start_s.total_cmp(&b.t_start_s)));
        let body = toml::to_string(&Out { exclusion: sorted }).unwrap_or_default();
        format!(
            "# fpalab reviewer exclusions: strides left out of the statistics, with a note.\n\
             # A stride is named by its trial and start time (s since the trial's first IMU sample),\n\
             # matched to the nearest stride start within {MATCH_TOLERANCE_S} s. Edit with `fpalab review`.\n\n{body}"
        )
    }

    /// Read the file again, dropping unsaved changes.
    pub fn reload(&mut self) -> Result<()> {
        *self = load_file(&self.path)?;
        Ok(())
    }

    /// Write the exclusions to [`ReviewFile::path`] atomically (a temporary file in the same folder, then
    /// a rename). Refuses, with an error saying so, when the file on disk changed (or appeared, or
    /// vanished) since it was loaded or last saved: reload it and make the change again.
    pub fn save(&mut self) -> Result<()> {
        let path = self.path.clone();
        let now = match std::fs::read(&path) {
            Ok(b) => Some(b),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
            Err(e) => return Err(Error::file(&path, format!("cannot read the review file before saving: {e}"))),
        };
        if now != self.on_disk {
            return Err(Error::file(
                &path,
                "the review file changed on disk since it was loaded; not overwritten (reload it and make the change again)",
            ));
        }
        let text = self.to_toml();
        let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "review.toml".into());
        let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
        let write = || -> std::io::Result<()> {
            use std::io::Write;
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(text.as_bytes())?;
            f.sync_all()?;
            std::fs::rename(&tmp, &path)
        };
        if let Err(e) = write() {
            let _ = std::fs::remove_file(&tmp);
            return Err(Error::file(&path, format!("cannot save the review file: {e}")));
        }
        self.on_disk = Some(text.into_bytes());
        Ok(())
    }
}

/// Load the review file of a session (beside its `session.toml`).
pub fn load_for_session(session: &crate::model::Session) -> Result<ReviewFile> {
    load(&session.root())
}

/// Apply a review to analysed trials: fills each trial's `excluded` (per stride, `reviewer: <note>`)
/// and returns the stale exclusions. `trials_known` are all trial names of the session (exclusions of
/// trials that exist but were not analysed, e.g. with `--trial`, are neither applied nor stale).
pub fn apply_to_analyses<'a>(
    review: &ReviewFile,
    analyses: impl IntoIterator<Item = &'a mut crate::analysis::TrialAnalysis>,
    trials_known: &[&str],
) -> Vec<StaleExclusion> {
    let mut stale = review.unknown_trials(trials_known);
    for a in analyses {
        let starts: Vec<f64> = a.estimate.strides.iter().map(|s| s.t_start_s).collect();
        let m = review.match_trial(&a.trial, &starts);
        a.excluded = m.reasons(review);
        stale.extend(m.stale);
    }
    stale
}

/// The current time as RFC 3339 UTC, seconds resolution (`2026-12-13T06:30:00Z`).
pub fn now_rfc3339() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    rfc3339_from_unix(secs)
}

/// RFC 3339 UTC text of a Unix time in s (civil-from-days, proleptic Gregorian).
pub fn rfc3339_from_unix(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z", rem / 3600, rem % 3600 / 60, rem % 60)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn x(trial: &str, t: f64, note: &str) -> ReviewerExclusion {
        ReviewerExclusion { trial: trial.into(), t_start_s: t, note: note.into(), reviewer: None, marked_at: None }
    }

    #[test]
    fn rfc3339_known_dates() {
        assert_eq!(rfc3339_from_unix(0), "1970-01-01T00:00:00Z");
        // 2000-02-29T12:34:56Z (a leap day) = 951827696
        assert_eq!(rfc3339_from_unix(951_827_696), "2000-02-29T12:34:56Z");
        assert_eq!(rfc3339_from_unix(1_798_761_599), "2026-12-31T23:59:59Z");
    }

    #[test]
    fn nearest_within_tolerance_only() {
        let starts = [1.0, 2.1, 3.2];
        assert_eq!(nearest_within(&starts, 2.0, 0.25), Some(1));
        assert_eq!(nearest_within(&starts, 2.6, 0.25), None);
        assert_eq!(nearest_within(&starts, 2.6, 1.0), Some(1));
        assert_eq!(nearest_within(&[], 2.6, 1.0), None);
    }

    #[test]
    fn reason_keeps_separator_out() {
        assert_eq!(x("NW", 1.0, " heel; swapped\nmarker ").reason(), "reviewer: heel, swapped marker");
        assert_eq!(x("NW", 1.0, "  ").reason(), "reviewer");
    }

    #[test]
    fn two_exclusions_on_one_stride_nearer_wins() {
        let r = ReviewFile { exclusions: vec![x("NW", 2.2, "far"), x("NW", 2.05, "near")], ..Default::default() };
        let m = r.match_trial("NW", &[1.0, 2.0, 3.0]);
        assert_eq!(m.per_stride, vec![None, Some(1), None]);
        assert_eq!(m.stale.len(), 1);
        assert_eq!(m.stale[0].exclusion.note, "far");
    }

    #[test]
    fn add_replaces_within_tolerance() {
        let mut r = ReviewFile::default();
        assert!(r.add(x("NW", 2.0, "a")).is_none());
        assert!(r.add(x("TI", 2.0, "b")).is_none());
        assert_eq!(r.add(x("NW", 2.1, "c")).map(|o| o.note), Some("a".into()));
        assert_eq!(r.exclusions.len(), 2);
        assert!(r.remove("NW", 2.5).is_none());
        assert_eq!(r.remove("NW", 1.9).map(|o| o.note), Some("c".into()));
        assert_eq!(r.exclusions.len(), 1);
    }
}

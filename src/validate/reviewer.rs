//! Reviewer exclusions (`review.toml`, [`crate::review`]) applied to validated stride rows: the validation
//! reads the review file and marks the strides it names, so the summary, drift and statistics leave them out.
//! The arrow points one way: the validation uses the review file's reader and matcher; `review` knows nothing
//! of the validation.

use super::{SessionValidation, StrideRow};
use crate::error::Result;
use crate::review::{load_for_session, ReviewFile, StaleExclusion, REASON_PREFIX};

/// Apply a session's review to its validated step rows: every row (each calibration) of a named stride
/// gets the reason `reviewer: <note>` added to `excluded`, so the summary, drift and statistics leave it
/// out. Returns the exclusions that name no stride (unknown trial, or no stride start within the
/// tolerance). `trials` are the session's trial names.
pub fn apply_to_steps(review: &ReviewFile, steps: &mut [StrideRow], trials: &[&str]) -> Vec<StaleExclusion> {
    let mut stale = review.unknown_trials(trials);
    let mut groups: Vec<(&str, &str)> = Vec::new();
    for s in steps.iter() {
        if trials.contains(&s.trial.as_str()) && !groups.contains(&(s.trial.as_str(), s.calibration.as_str())) {
            groups.push((s.trial.as_str(), s.calibration.as_str()));
        }
    }
    let groups: Vec<(String, String)> = groups.into_iter().map(|(t, c)| (t.to_string(), c.to_string())).collect();
    // Per exclusion: the stale findings of each calibration group; it is stale when no group matched it.
    let mut matched = vec![false; review.exclusions.len()];
    let mut why: Vec<Option<StaleExclusion>> = vec![None; review.exclusions.len()];
    for (trial, cal) in &groups {
        let rows: Vec<usize> =
            (0..steps.len()).filter(|&i| &steps[i].trial == trial && &steps[i].calibration == cal).collect();
        let starts: Vec<f64> = rows.iter().map(|&i| steps[i].t_start_s).collect();
        let m = review.match_trial(trial, &starts);
        for st in m.stale {
            if let Some(i) = review.exclusions.iter().position(|x| *x == st.exclusion) {
                why[i].get_or_insert(st);
            }
        }
        for (k, x) in m.per_stride.iter().enumerate() {
            let Some(i) = *x else { continue };
            matched[i] = true;
            let row = &mut steps[rows[k]];
            let reason = review.exclusions[i].reason();
            row.excluded = if row.excluded.is_empty() { reason } else { format!("{};{reason}", row.excluded) };
        }
    }
    for (i, x) in review.exclusions.iter().enumerate() {
        if matched[i] || !trials.contains(&x.trial.as_str()) {
            continue;
        }
        stale.push(
            why[i].take().unwrap_or_else(|| StaleExclusion {
                exclusion: x.clone(),
                why: "the trial has no strides".to_string(),
            }),
        );
    }
    stale
}

/// Load a session's review file and apply it to its validation ([`apply_to_steps`]); stale exclusions
/// become warnings of the session. Returns how many step rows it excluded.
pub fn apply_to_session_validation(session: &crate::model::Session, v: &mut SessionValidation) -> Result<usize> {
    let review = load_for_session(session)?;
    if review.exclusions.is_empty() {
        return Ok(0);
    }
    let trials: Vec<&str> = session.trials.iter().map(|t| t.name.as_str()).collect();
    let before = v.steps.iter().filter(|s| s.excluded.contains(REASON_PREFIX)).count();
    let stale = apply_to_steps(&review, &mut v.steps, &trials);
    // sync.csv's straight-stride count (first calibration, as the matching counted it) without them.
    if let Some(cal) = v.steps.first().map(|s| s.calibration.clone()) {
        for t in &mut v.trials {
            t.n_straight =
                v.steps.iter().filter(|s| s.trial == t.trial && s.calibration == cal && s.is_straight()).count();
        }
    }
    let name = review.path.display();
    v.warnings.extend(stale.iter().map(|s| format!("{name}: {s}")));
    Ok(v.steps.iter().filter(|s| s.excluded.contains(REASON_PREFIX)).count() - before)
}

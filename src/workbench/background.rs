//! The background validation / statistics: `validate::validate_session` on the open session (optical FPA,
//! exclusions, Table 10.1 by `validate::summary`), or for a dataset without mocap the rows of every
//! calibration mode against its reference (one estimator run per mode). At most one job runs at a time.

use super::derived;
use super::state::{self, AppState, Dataset};
use crate::params::{CalibrationMode, Params};
use crate::validate::summary::SummaryRow;
use std::sync::mpsc;

/// How the background results relate to the parameters on screen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Freshness {
    /// Made with these parameters.
    Current,
    /// A job is running or due for these parameters.
    Recomputing,
    /// The parameters are invalid: nothing runs, the results are those of the last valid set
    /// ([`StatsCache::params_hash`]).
    LastValid,
}

/// What the background job produced.
pub enum Background {
    /// Rows for every calibration mode of a dataset without mocap (the demo's truth as reference).
    Rows(Vec<SummaryRow>),
    /// `validate::validate_session` on the dataset's session: optical FPA, exclusions, Table 10.1.
    Session(Result<Box<crate::validate::SessionValidation>, String>),
}

/// Background validation / statistics job.
pub struct StatsJob {
    pub generation: u64,
    pub params_hash: String,
    rx: mpsc::Receiver<Background>,
}

/// Latest background results and the job computing new ones.
#[derive(Default)]
pub struct StatsCache {
    /// Every calibration mode's rows of a dataset without a session (demo, single file with a reference).
    pub rows: Vec<SummaryRow>,
    /// The session's validation (steps of every trial × calibration) and its Table 10.1 summary.
    pub validation: Option<std::sync::Arc<crate::validate::SessionValidation>>,
    /// The session's Table 10.1 rows (`validate::summary::summarize`, reviewer exclusions applied).
    pub summary: Vec<SummaryRow>,
    pub error: Option<String>,
    /// The state generation the results were made for.
    pub generation: u64,
    /// Hash of the parameter set the results were made with (`Params::hash_hex`; empty before the first).
    pub params_hash: String,
    pub job: Option<StatsJob>,
    /// The parameters or data changed while a job was running: start again when it finishes (at most one
    /// job runs at a time, so dragging a slider does not pile up validation threads).
    pub wanted: bool,
}

impl StatsCache {
    /// Start recomputing for the state's dataset and parameters (replaces a running job).
    pub fn start(&mut self, s: &AppState, wake: impl Fn() + Send + 'static) {
        let Some(d) = s.dataset.clone() else {
            self.rows.clear();
            return;
        };
        let params = s.params.clone();
        let side = state::side(s);
        let review = s.review.clone();
        let fixture_yaw_deg = s.fixture_yaw_deg;
        let params_hash = params.hash_hex();
        let (tx, rx) = mpsc::channel();
        let generation = s.generation;
        std::thread::spawn(move || {
            let out = match &d.session {
                Some(session) => {
                    let mut cals = crate::validate::DEFAULT_CALIBRATIONS.to_vec();
                    if !cals.contains(&params.calibration) {
                        cals.push(params.calibration);
                    }
                    // Leave one core to the UI thread: the validation's rayon work runs on a pool of n − 1 threads.
                    let n = std::thread::available_parallelism().map_or(1, |n| n.get()).saturating_sub(1).max(1);
                    let run = || {
                        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                            crate::validate::validate_session(session, &cals, &params)
                        }))
                    };
                    let r = match rayon::ThreadPoolBuilder::new().num_threads(n).build() {
                        Ok(pool) => pool.install(run),
                        Err(_) => run(),
                    };
                    Background::Session(match r {
                        Ok(Ok(v)) => Ok(Box::new(v)),
                        Ok(Err(e)) => Err(e.to_string()),
                        Err(_) => Err("validation crashed (a bug in fpalab)".into()),
                    })
                }
                None => Background::Rows(all_modes(&d, &params, side, fixture_yaw_deg, review)),
            };
            let _ = tx.send(out);
            wake();
        });
        self.job = Some(StatsJob { generation, params_hash, rx });
    }

    /// Take finished results. Returns (still running, a session validation just arrived).
    pub fn poll(&mut self) -> (bool, bool) {
        let Some(j) = &self.job else { return (false, false) };
        match j.rx.try_recv() {
            Ok(out) => {
                self.generation = j.generation;
                self.params_hash = j.params_hash.clone();
                self.job = None;
                match out {
                    Background::Rows(rows) => {
                        self.rows = rows;
                        self.validation = None;
                        self.summary.clear();
                        self.error = None;
                        (false, false)
                    }
                    Background::Session(Ok(v)) => {
                        self.summary = crate::validate::summary::summarize(&v.steps);
                        self.validation = Some(std::sync::Arc::new(*v));
                        self.error = None;
                        (false, true)
                    }
                    Background::Session(Err(e)) => {
                        self.error = Some(e);
                        self.validation = None;
                        self.summary.clear();
                        (false, false)
                    }
                }
            }
            Err(mpsc::TryRecvError::Empty) => (true, false),
            Err(mpsc::TryRecvError::Disconnected) => {
                self.job = None;
                (false, false)
            }
        }
    }

    /// Are the results older than the state (a job running or due)?
    pub fn is_stale(&self, s: &AppState) -> bool {
        self.job.is_some() || self.generation != s.generation
    }

    /// How the results relate to the parameters on screen.
    pub fn freshness(&self, s: &AppState) -> Freshness {
        if self.job.is_some() {
            Freshness::Recomputing
        } else if s.params.validate().is_err() {
            Freshness::LastValid
        } else if self.generation != s.generation {
            Freshness::Recomputing
        } else {
            Freshness::Current
        }
    }

    /// The condition-change times of one trial (s on the IMU clock) from the session validation: mocap
    /// events naming a condition, else the change points of its optical FPA (`validate`'s, mixed trials
    /// only). `None` without a validation of that trial.
    pub fn change_times(&self, participant: &str, trial: &str) -> Option<Vec<f64>> {
        let v = self.validation.as_ref()?;
        let t = v.trials.iter().find(|t| t.participant == participant && t.trial == trial)?;
        Some(t.change_times_s.clone())
    }

    /// The validation's warnings about calibration `mode` on one trial (e.g. why it was skipped).
    pub fn calibration_warnings(&self, participant: &str, trial: &str, mode: &str) -> Vec<String> {
        let Some(v) = &self.validation else { return Vec::new() };
        let prefix = format!("{mode}: ");
        v.trials
            .iter()
            .filter(|t| t.participant == participant && t.trial == trial)
            .flat_map(|t| t.warnings.iter().filter(|w| w.starts_with(&prefix)).cloned())
            .collect()
    }

    /// Recompute the session's Table 10.1 rows from its validation, honouring the reviewer exclusions
    /// of `review` (as `fpalab validate` does).
    pub fn resummarize(&mut self, session: Option<&crate::model::Session>, review: Option<&crate::review::ReviewFile>) {
        let Some(v) = &self.validation else { return };
        let mut steps = v.steps.clone();
        if let (Some(sess), Some(r)) = (session, review) {
            let trials: Vec<&str> = sess.trials.iter().map(|t| t.name.as_str()).collect();
            crate::validate::reviewer::apply_to_steps(r, &mut steps, &trials);
        }
        self.summary = crate::validate::summary::summarize(&steps);
    }

    /// Reference strides of one trial and calibration from the session validation.
    pub fn reference_for(&self, participant: &str, trial: &str, calibration: &str) -> Option<Vec<state::RefStride>> {
        let v = self.validation.as_ref()?;
        let mut r: Vec<state::RefStride> = v
            .steps
            .iter()
            .filter(|st| st.participant == participant && st.trial == trial && st.calibration == calibration)
            .map(|st| state::RefStride {
                t_start_s: st.t_start_s,
                t_end_s: st.t_end_s,
                fpa_deg: st.fpa_optical_deg,
                excluded: (!st.excluded.is_empty()).then(|| st.excluded.clone()),
            })
            .collect();
        r.sort_by(|a, b| a.t_start_s.total_cmp(&b.t_start_s));
        Some(r)
    }
}

/// The Table 10.1 rows of `d` for every calibration mode (rows labelled with the mode asked for).
fn all_modes(
    d: &Dataset,
    params: &Params,
    side: crate::model::Side,
    fixture_yaw_deg: f64,
    review: Option<crate::review::ReviewFile>,
) -> Vec<SummaryRow> {
    let mut out = Vec::new();
    for mode in CalibrationMode::ALL {
        let mut p = params.clone();
        p.calibration = mode;
        let mut st = AppState {
            params: p,
            dataset: Some(d.clone()),
            side_override: Some(side),
            review: review.clone(),
            fixture_yaw_deg,
            ..Default::default()
        };
        state::recompute(&mut st);
        if let Some(e) = &st.results.estimate {
            if st.results.error.is_none() {
                let mut rows = derived::stride_rows(&st, e);
                for r in &mut rows {
                    r.calibration = mode.as_str().to_string();
                }
                out.extend(derived::trial_summary(&rows));
            }
        }
    }
    out
}

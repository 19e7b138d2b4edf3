//! The workbench core's feedback lane (`workbench::feedback::feedback_lane`, drawn by both workbenches)
//! gives, on a sample trial with motion capture, exactly what `fpalab stream --feedback … --jsonl` prints:
//! the same decision after every stride (time, cue, value, gating) and the same summary counts against
//! the optical FPA. And strides the batch flags as turning (heading change > 20°) never fire.
#![cfg(feature = "cli")]

use fpalab::stream::feedback::FeedbackRule;
use fpalab::workbench::feedback::{feedback_lane, FeedbackSetting, LaneCue};
use fpalab::workbench::state::{Command, Source};
use fpalab::workbench::{load, Core};
use serde_json::Value;
use std::path::PathBuf;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn stream_events(args: &[&str]) -> Vec<Value> {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_fpalab")).args(args).current_dir(root()).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8_lossy(&o.stdout).lines().map(|l| serde_json::from_str::<Value>(l).unwrap()).collect()
}

/// P01 10MIN open in the core, its background validation (the optical reference) done.
fn core_on(trial: &str) -> Core {
    let mut c = Core::default();
    c.send(Command::Open(load::Request::Path(root().join("sample_sessions/P01"))));
    c.wait_for_background();
    let Source::Session(sess) = &c.state.source else { panic!("a session") };
    let sess = sess.clone();
    c.send(Command::Open(load::Request::Trial { session: sess, trial: trial.into() }));
    c.wait_for_background();
    assert_eq!(c.state.dataset.as_ref().unwrap().trial, trial);
    assert!(c.state.results.error.is_none(), "{:?}", c.state.results.error);
    assert!(c.state.dataset.as_ref().unwrap().reference.is_some(), "the optical reference arrived");
    c
}

#[test]
fn the_lane_equals_fpalab_stream_feedback() {
    let mut c = core_on("10MIN");
    let cases: [(&[&str], FeedbackSetting); 2] = [
        (&["--feedback", "10:20"], FeedbackSetting::default()),
        (
            &["--feedback", "5:15", "--feedback-rule", "last", "--feedback-method", "pdp"],
            FeedbackSetting { band_deg: [5.0, 15.0], rule: FeedbackRule::LastStride, trajectory: false, gating: true },
        ),
    ];
    for (extra, setting) in cases {
        let mut args = vec!["stream", "sample_sessions/P01", "--trial", "10MIN", "--jsonl"];
        args.extend_from_slice(extra);
        let ev = stream_events(&args);
        let fbs: Vec<&Value> = ev.iter().filter(|v| v["event"] == "feedback").collect();
        let sum = ev.iter().find(|v| v["event"] == "feedback-summary").expect("a summary");
        c.send(Command::SetFeedback(setting));
        let lane = feedback_lane(&c.state).expect("a lane");
        assert!(lane.judged);
        assert_eq!(lane.strides.len(), fbs.len(), "{extra:?}: one decision per stride");
        for (l, f) in lane.strides.iter().zip(&fbs) {
            assert_eq!(l.decision.stride as u64, f["stride"].as_u64().unwrap());
            assert_eq!(l.t_s, f["t_s"].as_f64().unwrap(), "stride {}", l.decision.stride);
            assert_eq!(l.decision.gated, f["gated"].as_bool().unwrap());
            let cue = f["cue"].as_str();
            match l.cue {
                LaneCue::Gated => assert!(cue.is_none() && f["gated"] == true),
                LaneCue::NoFpa => assert!(cue.is_none() && f["gated"] == false),
                c => assert_eq!(Some(c.as_str()), cue),
            }
            match (l.value_deg, f["value_deg"].as_f64()) {
                (Some(a), Some(b)) => assert!((a - b).abs() < 1e-9, "{a} vs {b}"),
                (a, b) => assert_eq!(a, b),
            }
        }
        let s = &lane.summary;
        for (name, v) in [
            ("strides", s.strides),
            ("gated", s.gated),
            ("given", s.given),
            ("fired", s.fired),
            ("compared", s.compared),
            ("fired_compared", s.fired_compared),
            ("wrong", s.wrong),
            ("missed", s.missed),
        ] {
            assert_eq!(Some(v as u64), sum[name].as_u64(), "{extra:?}: {name}");
        }
        // Something was judged, and every judged stride has a verdict in the lane.
        assert!(s.compared > 20 && s.fired > 0, "{extra:?}: {s:?}");
        assert_eq!(lane.strides.iter().filter(|l| l.verdict.is_some()).count(), s.compared);
        // A stride the batch flags as turning whose own heading change exceeds 20° (the gating limit,
        // `turns.stride_yaw_deg`) never fires.
        let e = c.state.results.estimate.clone().unwrap();
        let fpas = &c.state.results.stream.as_ref().unwrap().fpas().unwrap().fpas;
        let turning: Vec<_> = lane
            .strides
            .iter()
            .zip(fpas.iter())
            .filter(|(l, f)| {
                f.yaw_change_deg.abs() > 20.0
                    && l.stride.is_some_and(|k| e.strides[k].flags.iter().any(|x| x.as_str() == "turning"))
            })
            .collect();
        assert!(turning.len() > 20, "{extra:?}: {} turning strides", turning.len());
        for (l, _) in &turning {
            assert!(l.cue == LaneCue::Gated && !l.cue.fires(), "stride {} turned yet {:?}", l.decision.stride, l.cue);
        }
    }
}

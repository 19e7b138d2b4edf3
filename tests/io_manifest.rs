//! The session manifest in the exact form of issue 2, cohorts, and `load_path`.

use fpalab::io::{self, Loaded};
use fpalab::model::{Condition, Side};
use std::path::Path;

const ISSUE_FORM: &str = r#"participant = "P01"
side = "right"                 # instrumented foot: left | right
[calibration]
static_imu = "static.csv"       # 5 s standing still, foot flat
static_mocap = "static.tsv"     # the same standing, seen by the optical system
dynamic_imu = "dynamic.csv"     # foot raised, dorsi/plantar flexions
fixture_yaw_offset_deg = 0.0
[markers]                       # names in the mocap files
heel = "HEE"
first_metatarsal = "FM1"
fifth_metatarsal = "FM5"
second_metatarsal = "FM2"
between_metatarsals = "FMM"     # static trial only: sets the FMV weights a, b
[markers.sensor_cluster]        # markers fixed on the sensor case, sensor frame, mm
CL1 = [25.0, 18.0, 20.0]
CL3 = [-22.0, 20.0, 26.0]
CL4 = [0.0, -26.0, 32.0]
[[trial]]
name = "NW"
condition = "natural"           # natural | toe-in | toe-out | mixed
imu = "nw.csv"
mocap = "nw.tsv"                # optional
"#;

fn session_dir(dir: &Path, manifest: &str) {
    std::fs::create_dir_all(dir).unwrap();
    for f in ["static.csv", "static.tsv", "dynamic.csv", "nw.csv", "nw.tsv", "ti.csv"] {
        std::fs::write(dir.join(f), b"placeholder").unwrap();
    }
    std::fs::write(dir.join("session.toml"), manifest).unwrap();
}

#[test]
fn the_issue_form_loads() {
    let tmp = tempfile::tempdir().unwrap();
    session_dir(tmp.path(), ISSUE_FORM);
    let s = io::load_session(&tmp.path().join("session.toml")).unwrap();
    assert_eq!(s.participant, "P01");
    assert_eq!(s.side, Side::Right);
    assert_eq!(s.calibration.static_imu.as_deref(), Some(tmp.path().join("static.csv").as_path()));
    assert_eq!(s.calibration.static_mocap.as_deref(), Some(tmp.path().join("static.tsv").as_path()));
    assert_eq!(s.calibration.dynamic_imu.as_deref(), Some(tmp.path().join("dynamic.csv").as_path()));
    assert_eq!(s.calibration.fixture_yaw_offset_deg, 0.0);
    assert_eq!(s.markers.heel, "HEE");
    assert_eq!(s.markers.first_metatarsal.as_deref(), Some("FM1"));
    assert_eq!(s.markers.fifth_metatarsal.as_deref(), Some("FM5"));
    assert_eq!(s.markers.second_metatarsal.as_deref(), Some("FM2"));
    assert_eq!(s.markers.between_metatarsals.as_deref(), Some("FMM"));
    assert_eq!(s.markers.toe, None);
    assert_eq!(s.markers.sensor_cluster.len(), 3);
    assert_eq!(s.markers.sensor_cluster["CL3"], [-22.0, 20.0, 26.0]);
    assert_eq!(s.lab, fpalab::model::LabSettings::auto(), "no [lab]: walkway = \"auto\"");
    assert_eq!(s.trials.len(), 1);
    let t = &s.trials[0];
    assert_eq!((t.name.as_str(), t.condition), ("NW", Condition::Natural));
    assert_eq!(t.imu, tmp.path().join("nw.csv"));
    assert_eq!(t.mocap.as_deref(), Some(tmp.path().join("nw.tsv").as_path()));
    assert_eq!(t.sync_offset_s, None);
    assert_eq!(s.root(), tmp.path());
}

#[test]
fn optional_sections_and_keys() {
    let tmp = tempfile::tempdir().unwrap();
    let text = format!(
        "{}\n[lab]\nwalkway_min_m = -1.0\nwalkway_max_m = 2.0\nwalkway_axis = 0\n\n[[trial]]\nname = \"TI\"\ncondition = \"toe-in\"\nimu = \"ti.csv\"\nsync_offset_s = 0.125\n",
        ISSUE_FORM.replace("heel = \"HEE\"", "heel = \"HEE\"\ntoe = \"TOE\"").replace("side = \"right\"", "side = \"left\"")
    );
    session_dir(tmp.path(), &text);
    let s = io::load_session(&tmp.path().join("session.toml")).unwrap();
    assert_eq!(s.side, Side::Left);
    assert_eq!(s.markers.toe.as_deref(), Some("TOE"));
    assert_eq!((s.lab.walkway_min_m, s.lab.walkway_max_m, s.lab.walkway_axis), (-1.0, 2.0, 0));
    assert_eq!(s.trials.len(), 2);
    assert_eq!(s.trials[1].condition, Condition::ToeIn);
    assert_eq!(s.trials[1].mocap, None);
    assert_eq!(s.trials[1].sync_offset_s, Some(0.125));
    assert!(s.trial("TI").is_some());
    // A minimal manifest: participant, side, one trial.
    let min = "participant = \"P9\"\nside = \"left\"\n[[trial]]\nname = \"a\"\nimu = \"nw.csv\"\n";
    std::fs::write(tmp.path().join("min.toml"), min).unwrap();
    let s = io::load_session(&tmp.path().join("min.toml")).unwrap();
    assert_eq!(s.trials[0].condition, Condition::Natural);
    assert_eq!(s.calibration.static_imu, None);
    assert_eq!(s.markers.heel, "");
}

#[test]
fn duplicate_trial_names_are_an_error() {
    let tmp = tempfile::tempdir().unwrap();
    let text = format!("{ISSUE_FORM}[[trial]]\nname = \"NW\"\nimu = \"nw.csv\"\n");
    session_dir(tmp.path(), &text);
    let e = io::load_session(&tmp.path().join("session.toml")).unwrap_err().to_string();
    assert!(e.contains(":24:") && e.contains("appears twice"), "{e}");
}

#[test]
fn cohort_and_load_path() {
    let tmp = tempfile::tempdir().unwrap();
    session_dir(&tmp.path().join("P02"), &ISSUE_FORM.replace("P01", "P02"));
    session_dir(&tmp.path().join("P01"), ISSUE_FORM);
    std::fs::create_dir_all(tmp.path().join("notes")).unwrap();
    let c = io::load_cohort(tmp.path()).unwrap();
    let ids: Vec<&str> = c.sessions.iter().map(|s| s.participant.as_str()).collect();
    assert_eq!(ids, ["P01", "P02"]);
    assert!(matches!(io::load_path(tmp.path()).unwrap(), Loaded::Cohort(c) if c.sessions.len() == 2));
    assert!(matches!(io::load_path(&tmp.path().join("P01")).unwrap(), Loaded::Session(s) if s.participant == "P01"));
    assert!(
        matches!(io::load_path(&tmp.path().join("P02/session.toml")).unwrap(), Loaded::Session(s) if s.participant == "P02")
    );
    let dot = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/dot/allwillcome_LTibia_20210820_202113_811_realtime_extquat.csv");
    assert!(matches!(io::load_path(&dot).unwrap(), Loaded::ImuFile(r) if r.len() == 381));
    // Same participant twice.
    session_dir(&tmp.path().join("P03"), ISSUE_FORM);
    let e = io::load_cohort(tmp.path()).unwrap_err().to_string();
    assert!(e.contains("P01") && e.contains("also appears"), "{e}");
    // Not a cohort.
    let empty = tempfile::tempdir().unwrap();
    assert!(io::load_path(empty.path()).unwrap_err().to_string().contains("no sub-folder"));
    assert!(io::load_path(&empty.path().join("missing")).unwrap_err().to_string().contains("does not exist"));
}

#[test]
fn imu_sensor_picks_one_sensor_of_a_dot_server_file() {
    let tmp = tempfile::tempdir().unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/dot_server/two_sensors_extended_quaternion.csv");
    std::fs::copy(&src, tmp.path().join("server.csv")).unwrap();
    let m = "participant = \"P9\"\nside = \"left\"\n[imu]\nsensor = \"d4:22:cd:00:06:1a\"\n\
             [[trial]]\nname = \"W\"\nimu = \"server.csv\"\n";
    std::fs::write(tmp.path().join("session.toml"), m).unwrap();
    let s = io::load_session(&tmp.path().join("session.toml")).unwrap();
    assert_eq!(s.imu_sensor.as_deref(), Some("d4:22:cd:00:06:1a"));
    assert!(s.imu_format.is_none());
    let r = fpalab::analysis::read_session_imu(&s, &s.trials[0].imu).unwrap();
    assert_eq!((r.metadata["sensor"].as_str(), r.len()), ("D4:22:CD:00:06:1A", 110));
    // `sensor` with a raw-CSV preset is a contradiction, named at the [imu] table.
    let bad = m.replace("[imu]\n", "[imu]\npreset = \"xio\"\n");
    let e = io::manifest::parse_session(&tmp.path().join("session.toml"), bad.as_bytes(), false).unwrap_err();
    assert!(e.to_string().contains("`sensor` picks one sensor"), "{e}");
    let empty = m.replace("d4:22:cd:00:06:1a", " ");
    let e = io::manifest::parse_session(&tmp.path().join("session.toml"), empty.as_bytes(), false).unwrap_err();
    assert!(e.to_string().contains("session.toml:4:") && e.to_string().contains("imu.sensor"), "{e}");
}

//! Every malformed-input case of issue 2: the error names the file, the line and the column and says what
//! was expected.

use fpalab::io;
use fpalab::Error;
use std::path::{Path, PathBuf};

struct Failure {
    path: PathBuf,
    line: usize,
    column: usize,
    message: String,
    display: String,
}

fn write(dir: &Path, name: &str, content: &[u8]) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, content).unwrap();
    p
}

fn expect_parse(r: Result<impl std::fmt::Debug, Error>) -> Failure {
    match r {
        Err(e @ Error::Parse { .. }) => {
            let display = e.to_string();
            let Error::Parse { path, line, column, message } = e else { unreachable!() };
            Failure { path, line, column, message, display }
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

fn imu_failure(content: &str) -> Failure {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "bad.csv", content.as_bytes());
    let f = expect_parse(io::read_imu(&p));
    assert_eq!(f.path, p, "the message names the file");
    assert!(f.display.starts_with(&format!("{}:{}:{}: ", p.display(), f.line, f.column)), "{}", f.display);
    f
}

const HDR: &str = "PacketCounter,SampleTimeFine,Quat_W,Quat_X,Quat_Y,Quat_Z,dv[1],dv[2],dv[3],dq_W,dq_X,dq_Y,dq_Z\n";
const ROW1: &str = "1,1000,1,0,0,0,0,0,0.16,1,0,0,0\n";
const ROW2: &str = "2,17667,1,0,0,0,0,0,0.16,1,0,0,0\n";

#[test]
fn dot_empty_file() {
    let f = imu_failure("");
    assert_eq!((f.line, f.column), (1, 1));
    assert!(f.message.contains("empty"), "{}", f.message);
    let f = imu_failure("\n\r\n  \n");
    assert!(f.message.contains("empty"));
}

#[test]
fn dot_truncated_last_row() {
    let f = imu_failure(&format!("{HDR}{ROW1}{ROW2}3,34334,1,0,0"));
    assert_eq!(f.line, 4);
    assert_eq!(f.column, "3,34334,1,0,0".len() + 1);
    assert!(f.message.contains("truncated row") && f.message.contains("`Quat_Z`"), "{}", f.message);
}

#[test]
fn dot_header_without_data() {
    let f = imu_failure(&format!("sep=,\nOutputRate:,60Hz\n{HDR}"));
    assert_eq!((f.line, f.column), (3, 1));
    assert!(f.message.contains("no data rows"), "{}", f.message);
}

#[test]
fn dot_no_header_row() {
    let f = imu_failure("hello,world\n1,2\n");
    assert_eq!((f.line, f.column), (1, 1));
    assert!(f.message.contains("PacketCounter"), "{}", f.message);
}

#[test]
fn dot_missing_required_columns() {
    // A quaternion group without Quat_Z.
    let f = imu_failure("PacketCounter,SampleTimeFine,Quat_W,Quat_X,Quat_Y\n1,0,1,0,0\n");
    assert_eq!((f.line, f.column), (1, 1));
    assert!(f.message.contains("Quat_Z") && f.message.contains("missing"), "{}", f.message);
    // No data columns at all.
    let f = imu_failure("PacketCounter,SampleTimeFine,Status\n1,0,0\n");
    assert!(f.message.contains("missing required columns"), "{}", f.message);
    // No time.
    let f = imu_failure("PacketCounter,Acc_X,Acc_Y,Acc_Z\n1,0,0,9.8\n");
    assert!(f.message.contains("SampleTimeFine"), "{}", f.message);
}

#[test]
fn dot_non_numeric_cell() {
    let f = imu_failure(&format!("{HDR}{ROW1}2,17667,1,0,0,0,0,abc,0.16,1,0,0,0\n"));
    assert_eq!(f.line, 3);
    assert_eq!(f.column, "2,17667,1,0,0,0,0,".len() + 1);
    assert!(f.message.contains("`dv[2]`") && f.message.contains("expected a number") && f.message.contains("`abc`"));
    let f = imu_failure(&format!("{HDR}x1,1000,1,0,0,0,0,0,0.16,1,0,0,0\n"));
    assert_eq!((f.line, f.column), (2, 1));
    assert!(f.message.contains("PacketCounter"));
}

#[test]
fn dot_nan_in_quaternion() {
    let f = imu_failure(&format!("{HDR}{ROW1}2,17667,1,NaN,0,0,0,0,0.16,1,0,0,0\n"));
    assert_eq!(f.line, 3);
    assert_eq!(f.column, "2,17667,1,".len() + 1);
    assert!(f.message.contains("`Quat_X`") && f.message.contains("NaN"), "{}", f.message);
}

#[test]
fn dot_non_unit_quaternion() {
    let f = imu_failure(&format!("{HDR}{ROW1}2,17667,1.2,0.3,0,0,0,0,0.16,1,0,0,0\n"));
    assert_eq!(f.line, 3);
    assert_eq!(f.column, "2,17667,".len() + 1, "column of Quat_W");
    assert!(f.message.contains("unit quaternion") && f.message.contains("1.236"), "{}", f.message);
    // Within the tolerance it reads (and is normalised).
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "ok.csv", format!("{HDR}{ROW1}2,17667,1.005,0,0,0,0,0,0.16,1,0,0,0\n").as_bytes());
    let r = io::read_imu(&p).unwrap();
    assert!((r.quat_ls.unwrap()[1].quaternion().norm() - 1.0).abs() < 1e-15);
}

#[test]
fn dot_timestamps_backwards() {
    let f = imu_failure(&format!("{HDR}{ROW1}{ROW2}3,9000,1,0,0,0,0,0,0.16,1,0,0,0\n"));
    assert_eq!((f.line, f.column), (4, 3));
    assert!(f.message.contains("backwards") && f.message.contains("9000") && f.message.contains("17667"));
    // Repeated packet counter.
    let f = imu_failure(&format!("{HDR}{ROW1}1,17667,1,0,0,0,0,0,0.16,1,0,0,0\n"));
    assert_eq!((f.line, f.column), (3, 1));
    assert!(f.message.contains("PacketCounter"));
    // Not a u32.
    let f = imu_failure(&format!("{HDR}1,4294967296,1,0,0,0,0,0,0.16,1,0,0,0\n"));
    assert!(f.message.contains("u32"));
}

#[test]
fn mt_manager_non_numeric_and_bad_matrix() {
    let hdr = "// Update Rate: 100.0Hz\nPacketCounter\tSampleTimeFine\tAcc_X\tAcc_Y\tAcc_Z\tMat[1][1]\tMat[2][1]\tMat[3][1]\tMat[1][2]\tMat[2][2]\tMat[3][2]\tMat[1][3]\tMat[2][3]\tMat[3][3]\n";
    let f = imu_failure(&format!(
        "{hdr}00001\t\t0\t0\t9.8\t1\t0\t0\t0\t1\t0\t0\t0\t1\n00002\t\t0\t0\t9,8\t1\t0\t0\t0\t1\t0\t0\t0\t1\n"
    ));
    assert_eq!(f.line, 4);
    assert_eq!(f.column, "00002\t\t0\t0\t".len() + 1);
    assert!(f.message.contains("`Acc_Z`") && f.message.contains("`9,8`"), "{}", f.message);
    let f = imu_failure(&format!("{hdr}00001\t\t0\t0\t9.8\t2\t0\t0\t0\t1\t0\t0\t0\t1\n"));
    assert_eq!(f.line, 3);
    assert!(f.message.contains("rotation matrix"), "{}", f.message);
}

fn mocap_failure(content: &str) -> Failure {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "bad.tsv", content.as_bytes());
    let f = expect_parse(io::read_mocap(&p));
    assert_eq!(f.path, p);
    assert!(f.display.starts_with(&format!("{}:{}:{}: ", p.display(), f.line, f.column)), "{}", f.display);
    f
}

const QH: &str = "NO_OF_FRAMES\t3\nFREQUENCY\t100\nMARKER_NAMES\tHEE\tFM1\nFrame\tTime\tHEE X\tHEE Y\tHEE Z\tFM1 X\tFM1 Y\tFM1 Z\t\n";

#[test]
fn qtm_empty_header_only_truncated() {
    let f = mocap_failure("");
    assert_eq!((f.line, f.column), (1, 1));
    assert!(f.message.contains("empty"));
    let f = mocap_failure("NO_OF_FRAMES\t0\nFREQUENCY\t100\nMARKER_NAMES\tHEE\n");
    assert!(f.message.contains("no data rows"), "{}", f.message);
    let f = mocap_failure(&format!("{QH}1\t0\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\t2\t3\t4\t5"));
    assert_eq!(f.line, 6);
    assert_eq!(f.column, "2\t0.01\t1\t2\t3\t4\t5".len() + 1);
    assert!(f.message.contains("truncated row"), "{}", f.message);
}

#[test]
fn qtm_non_numeric_and_backwards_frames() {
    let f = mocap_failure(&format!(
        "{QH}1\t0\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\t2\t3\t4\tfive\t6\n3\t0.02\t1\t2\t3\t4\t5\t6\n"
    ));
    assert_eq!(f.line, 6);
    assert_eq!(f.column, "2\t0.01\t1\t2\t3\t4\t".len() + 1);
    assert!(f.message.contains("`FM1` Y") && f.message.contains("`five`"), "{}", f.message);
    let f =
        mocap_failure(&format!("{QH}1\t0\t1\t2\t3\t4\t5\t6\n3\t0.02\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\t2\t3\t4\t5\t6\n"));
    assert_eq!((f.line, f.column), (7, 1));
    assert!(f.message.contains("backwards"), "{}", f.message);
    let f = mocap_failure("FREQUENCY\tfast\nMARKER_NAMES\tA\n1\t2\t3\n");
    assert_eq!((f.line, f.column), (1, 11));
    assert!(f.message.contains("FREQUENCY"));
}

const MANIFEST: &str = r#"participant = "P01"
side = "right"
[calibration]
static_imu = "static.csv"
fixture_yaw_offset_deg = 0.0
[markers]
heel = "HEE"
[[trial]]
name = "NW"
condition = "natural"
imu = "nw.csv"
"#;

#[test]
fn manifest_pointing_at_missing_file() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "static.csv", b"x");
    let m = write(dir.path(), "session.toml", MANIFEST.as_bytes());
    let f = expect_parse(io::load_session(&m));
    assert_eq!(f.path, m, "names the manifest");
    assert_eq!((f.line, f.column), (11, 7));
    assert!(
        f.message.contains("trial \"NW\" imu") && f.message.contains("nw.csv") && f.message.contains("does not exist")
    );
    let m2 = write(dir.path(), "s2.toml", MANIFEST.replace("static.csv", "nope.csv").as_bytes());
    let f = expect_parse(io::load_session(&m2));
    assert_eq!(f.line, 4);
    assert!(f.message.contains("calibration.static_imu"), "{}", f.message);
}

#[test]
fn manifest_unknown_key() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "static.csv", b"x");
    write(dir.path(), "nw.csv", b"x");
    for (text, line, key) in [
        (MANIFEST.replace("side = \"right\"", "side = \"right\"\nsid = 1"), 3, "sid"),
        (MANIFEST.replace("heel = \"HEE\"", "heel = \"HEE\"\nankle = \"ANK\""), 8, "ankle"),
        (MANIFEST.replace("imu = \"nw.csv\"", "imu = \"nw.csv\"\nmocapp = \"nw.tsv\""), 12, "mocapp"),
        (format!("{MANIFEST}[extra]\nx = 1\n"), 12, "extra"),
    ] {
        let m = write(dir.path(), "session.toml", text.as_bytes());
        let f = expect_parse(io::load_session(&m));
        assert_eq!(f.line, line, "{key}: {}", f.message);
        assert!(f.column >= 1);
        assert!(f.message.contains(&format!("`{key}`")), "{}", f.message);
    }
}

#[test]
fn manifest_bad_values() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "static.csv", b"x");
    write(dir.path(), "nw.csv", b"x");
    let m = write(dir.path(), "session.toml", MANIFEST.replace("\"right\"", "\"both\"").as_bytes());
    let f = expect_parse(io::load_session(&m));
    assert_eq!((f.line, f.column), (2, 8));
    assert!(f.message.contains("left") && f.message.contains("both"));
    let m = write(dir.path(), "session.toml", MANIFEST.replace("\"natural\"", "\"skipping\"").as_bytes());
    let f = expect_parse(io::load_session(&m));
    assert_eq!(f.line, 10);
    assert!(f.message.contains("toe-in"));
    let m = write(dir.path(), "session.toml", b"participant = \"P01\"\nside = \n");
    let f = expect_parse(io::load_session(&m));
    assert_eq!(f.line, 2);
}

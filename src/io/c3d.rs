//! C3D marker trajectories (reading only): Intel, DEC (VAX floats) and SGI/MIPS (big-endian) processor
//! formats, integer (scaled `i16`) and float storage, `POINT:LABELS` (+ `LABELS2`, …), `POINT:UNITS`
//! `mm`/`cm`/`m` and their spellings in real files ([`units_to_m`]: `mete`, `meters`, …), a file whose data
//! ends before its declared last frame (read up to its last complete frame with a warning, refused with
//! [`C3dOptions::strict`]), and the `EVENT` group (`TIMES`, `LABELS`, `CONTEXTS`) with the header's event block as a
//! fallback.
//!
//! Why not c3dio alone: on the files this project was checked with, c3dio 0.8 reports every event time
//! as 0 (it drops `EVENT:TIMES`) and refuses one real file with `InvalidProcessorType`; it also may panic on
//! malformed input. This reader is self-contained and bounds-checks every read; the tests compare its
//! marker values with c3dio's on the files c3dio reads.
//!
//! After reading: positions in metres, lab frame; a point is missing (`None`) where its residual word is
//! negative (the C3D "invalid" flag) or a coordinate is not finite. Times are seconds since the file's first
//! frame, as for every recording (see [`crate::model::MocapRecording`]): frame `k` of the file is at `k / rate`.
//! The file's own clock starts at its first frame number (`TRIAL:ACTUAL_START_FIELD` or the header's first
//! frame, 1-based), at `(first_frame − 1) / rate` s; `EVENT:TIMES` are on that clock, so event times are
//! shifted by the same amount (`metadata["first_frame"]` and `metadata["start_time_s"]` keep the absolute
//! start; [`MocapEvent::frame`] stays the file's absolute frame number).

use crate::error::{Error, Result};
use crate::model::{ImuRecording, MarkerTrajectory, MocapEvent, MocapRecording, SourceInfo};
use nalgebra::Vector3;
use std::collections::BTreeMap;
use std::path::Path;

/// Format name shown to users.
pub const FORMAT: &str = "C3D";

const BLOCK: usize = 512;

/// Whether the bytes start like a C3D file (parameter-block pointer ≥ 2, key byte 0x50 and the
/// parameter section's own key byte).
pub fn looks_like_c3d(bytes: &[u8]) -> bool {
    if bytes.len() < 2 * BLOCK || bytes[1] != 0x50 || bytes[0] < 2 {
        return false;
    }
    let p = (bytes[0] as usize - 1) * BLOCK;
    bytes.get(p + 1).is_some_and(|&b| b == 0x50) || bytes.get(p + 3).is_some_and(|b| (84..=86).contains(b))
}

/// Read a C3D file.
pub fn read(path: &Path) -> Result<MocapRecording> {
    let bytes = std::fs::read(path).map_err(|e| Error::file(path, format!("cannot read the file: {e}")))?;
    parse(path, &bytes)
}

/// How strictly to read a C3D file.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct C3dOptions {
    /// Refuse a file whose data ends before the frames it declares (a recording cut short), and a
    /// `POINT:UNITS` fpalab does not recognise. Without it the complete frames are read and the recording
    /// carries a `warning.truncated` (or `warning.units`) metadata entry, shown by `fpalab inspect`.
    pub strict: bool,
}

/// Metres per unit for a `POINT:UNITS` value as real writers spell it: `mm`, `cm`, `m`, and the words
/// (`millimeters`, `millimetres`, `centimeters`, `meters`, `metres`, and the 4-character `mete` that some
/// writers cut `meters` to), any case, surrounding spaces and a final `.` ignored. `None`: not recognised.
pub fn units_to_m(units: &str) -> Option<f64> {
    let u = units.trim().trim_end_matches('.').trim().to_ascii_lowercase();
    match u.as_str() {
        "mm" => return Some(1e-3),
        "cm" => return Some(1e-2),
        "m" => return Some(1.0),
        _ => {}
    }
    // A prefix (at least 3 letters) of a unit word: a fixed-width parameter may cut the word short.
    let words = [
        ("millimeters", 1e-3),
        ("millimetres", 1e-3),
        ("centimeters", 1e-2),
        ("centimetres", 1e-2),
        ("meters", 1.0),
        ("metres", 1.0),
    ];
    if u.len() < 3 {
        return None;
    }
    words.iter().find(|(w, _)| w.starts_with(u.as_str())).map(|&(_, f)| f)
}

/// Processor formats (parameter section byte 4: 84 Intel, 85 DEC, 86 MIPS/SGI).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Processor {
    Intel,
    Dec,
    Mips,
}

impl Processor {
    fn name(self) -> &'static str {
        match self {
            Processor::Intel => "Intel (little-endian, IEEE floats)",
            Processor::Dec => "DEC (little-endian, VAX floats)",
            Processor::Mips => "SGI/MIPS (big-endian, IEEE floats)",
        }
    }
}

/// Bounds-checked reads in the file's byte order.
struct Rd<'a> {
    path: &'a Path,
    b: &'a [u8],
    proc: Processor,
}

impl<'a> Rd<'a> {
    fn err(&self, at: usize, msg: impl std::fmt::Display) -> Error {
        Error::file(self.path, format!("byte {at}: {msg}"))
    }
    fn bytes(&self, at: usize, n: usize) -> Result<&'a [u8]> {
        at.checked_add(n).and_then(|end| self.b.get(at..end)).ok_or_else(|| {
            self.err(at, format!("the file ends early (needs {n} more byte(s), the file has {})", self.b.len()))
        })
    }
    fn u8(&self, at: usize) -> Result<u8> {
        Ok(self.bytes(at, 1)?[0])
    }
    fn i8(&self, at: usize) -> Result<i8> {
        Ok(self.u8(at)? as i8)
    }
    fn i16(&self, at: usize) -> Result<i16> {
        let s = self.bytes(at, 2)?;
        let a = [s[0], s[1]];
        Ok(if self.proc == Processor::Mips { i16::from_be_bytes(a) } else { i16::from_le_bytes(a) })
    }
    fn u16(&self, at: usize) -> Result<u16> {
        Ok(self.i16(at)? as u16)
    }
    fn f32(&self, at: usize) -> Result<f32> {
        let s = self.bytes(at, 4)?;
        Ok(decode_f32(self.proc, [s[0], s[1], s[2], s[3]]))
    }
}

#[inline]
fn decode_f32(proc: Processor, s: [u8; 4]) -> f32 {
    match proc {
        Processor::Intel => f32::from_le_bytes(s),
        Processor::Mips => f32::from_be_bytes(s),
        Processor::Dec => {
            // VAX F-float: 16-bit words swapped relative to IEEE little-endian and an exponent bias 2 larger
            // (value = IEEE reading / 4). Zero exponent means zero.
            if s[1] & 0x7f == 0 && s[0] & 0x80 == 0 {
                return 0.0;
            }
            f32::from_le_bytes([s[2], s[3], s[0], s[1]]) / 4.0
        }
    }
}

/// One parameter: type (−1 char, 1 byte, 2 int16, 4 float), dimensions, raw data.
#[derive(Debug, Clone)]
struct Param {
    ty: i8,
    dims: Vec<usize>,
    data_at: usize,
    len: usize,
}

type Params = BTreeMap<(String, String), Param>;

/// The parameter section as a map, and a note when it had to stop early: a malformed entry (unknown data type,
/// data running past the end of the file) ends the section there, keeping the parameters read so far (the
/// header gives what is missing), as other readers do. A parameter longer than its 16-bit "next" offset can
/// say (more than 65535 bytes, e.g. a long `ANALYSIS:VALUES`) is stepped over by its own length.
fn parse_params(rd: &Rd, start: usize, n_blocks: usize) -> (Params, Option<String>) {
    match parse_params_strict(rd, start, n_blocks) {
        Ok(p) => (p, None),
        Err((p, e)) => (p, Some(e.to_string())),
    }
}

#[allow(clippy::result_large_err)]
fn parse_params_strict(rd: &Rd, start: usize, n_blocks: usize) -> std::result::Result<Params, (Params, Error)> {
    let end = (start + n_blocks.max(1) * BLOCK).min(rd.b.len());
    // Group ids as i16: a group entry stores −id, and −(−128) does not fit an i8 (found by cargo fuzz).
    let mut groups: BTreeMap<i16, String> = BTreeMap::new();
    let mut pending: Vec<(i8, String, Param)> = Vec::new();
    let mut p = start + 4;
    let mut guard = 0usize;
    let mut failed: Option<Error> = None;
    'entries: while p + 2 <= end {
        guard += 1;
        if guard > 100_000 {
            failed = Some(rd.err(p, "too many parameter entries"));
            break;
        }
        macro_rules! tri {
            ($e:expr) => {
                match $e {
                    Ok(v) => v,
                    Err(e) => {
                        failed = Some(e);
                        break 'entries;
                    }
                }
            };
        }
        let nchars = tri!(rd.i8(p)).unsigned_abs() as usize;
        let gid = tri!(rd.i8(p + 1));
        if nchars == 0 || gid == 0 {
            break;
        }
        let name_bytes = tri!(rd.bytes(p + 2, nchars));
        let name = String::from_utf8_lossy(name_bytes).trim().to_ascii_uppercase();
        let off_at = p + 2 + nchars;
        let next_off = tri!(rd.u16(off_at)) as usize;
        if gid < 0 {
            groups.insert(-(gid as i16), name);
        } else {
            let ty = tri!(rd.i8(off_at + 2));
            if !matches!(ty, -1 | 1 | 2 | 4) {
                failed = Some(
                    rd.err(off_at + 2, format!("parameter {name}: unknown data type {ty} (expected -1, 1, 2 or 4)")),
                );
                break;
            }
            let nd = tri!(rd.u8(off_at + 3)) as usize;
            let mut dims = Vec::with_capacity(nd);
            for k in 0..nd {
                dims.push(tri!(rd.u8(off_at + 4 + k)) as usize);
            }
            let count: usize = if nd == 0 { 1 } else { dims.iter().fold(1usize, |a, &d| a.saturating_mul(d)) };
            let len = count.saturating_mul(ty.unsigned_abs() as usize);
            let data_at = off_at + 4 + nd;
            if rd.bytes(data_at, len).is_err() {
                failed = Some(rd.err(data_at, format!("parameter {name}: data runs past the end of the file")));
                break;
            }
            pending.push((gid, name, Param { ty, dims, data_at, len }));
            // The offset is 16 bits: a parameter of more than 65535 bytes wraps it. Its own length (type, dims,
            // data, description) says where the next entry starts.
            let desc = rd.u8(data_at + len).map(|d| d as usize).unwrap_or(0);
            let natural = 2 + 2 + nd + len + 1 + desc;
            if next_off != 0 && natural > next_off && (natural - next_off).is_multiple_of(65536) {
                p = off_at + natural;
                continue;
            }
        }
        if next_off == 0 {
            break;
        }
        p = off_at + next_off;
    }
    let mut out = Params::new();
    for (gid, name, param) in pending {
        let g = groups.get(&(gid as i16)).cloned().unwrap_or_else(|| format!("#{gid}"));
        out.insert((g, name), param);
    }
    match failed {
        None => Ok(out),
        Some(e) => Err((out, e)),
    }
}

fn get<'p>(params: &'p Params, g: &str, n: &str) -> Option<&'p Param> {
    params.get(&(g.to_string(), n.to_string()))
}

fn param_f64s(rd: &Rd, p: &Param) -> Result<Vec<f64>> {
    let w = p.ty.unsigned_abs() as usize;
    if w == 0 {
        return Ok(Vec::new());
    }
    (0..p.len / w)
        .map(|k| {
            let at = p.data_at + k * w;
            Ok(match p.ty {
                1 => rd.u8(at)? as f64,
                2 => rd.i16(at)? as f64,
                4 => rd.f32(at)? as f64,
                _ => f64::NAN,
            })
        })
        .collect()
}

fn param_first(rd: &Rd, params: &Params, g: &str, n: &str) -> Result<Option<f64>> {
    match get(params, g, n) {
        Some(p) if p.ty != -1 => Ok(param_f64s(rd, p)?.first().copied()),
        _ => Ok(None),
    }
}

/// A char parameter as strings: dims [len, count] (or [len] for one string).
fn param_strings(rd: &Rd, p: &Param) -> Result<Vec<String>> {
    if p.ty != -1 {
        return Ok(Vec::new());
    }
    let raw = rd.bytes(p.data_at, p.len)?;
    let w = p.dims.first().copied().unwrap_or(raw.len()).max(1);
    Ok(raw
        .chunks(w)
        .map(|c| {
            // C3D strings are ASCII; writers put Latin-1 in some (Nexus: `mm/s²` with ² = 0xB2).
            let text = match std::str::from_utf8(c) {
                Ok(t) => t.to_string(),
                Err(_) => c.iter().map(|&b| b as char).collect(),
            };
            text.trim_matches(|ch: char| ch == '\0' || ch.is_whitespace()).to_string()
        })
        .collect())
}

/// Where a C3D file's frames are and how they are stored: the header and parameters both readers need.
struct Layout<'a> {
    rd: Rd<'a>,
    params: Params,
    proc: Processor,
    n_points: usize,
    /// Analog values per frame (header word 3: channels × analog samples per frame).
    h_analog_per_frame: usize,
    h_first: usize,
    scale: f64,
    rate: f64,
    float: bool,
    word: usize,
    frame_bytes: usize,
    data_at: usize,
    /// Complete frames in the data (fewer than `declared_frames` in a file cut short).
    n_frames: usize,
    declared_frames: usize,
    warnings: Vec<(&'static str, String)>,
}

/// Header, processor format, parameters and frame layout of a C3D file (shared by [`parse_with`] and
/// [`parse_imu`]).
fn layout<'a>(path: &'a Path, bytes: &'a [u8], opts: &C3dOptions) -> Result<Layout<'a>> {
    let mut note = None;
    layout_inner(path, bytes, opts, &mut note).map_err(|e| match (note, e) {
        // A later error is often the consequence of a parameter section that stopped early: say both.
        (Some(n), Error::File { path, message }) => {
            Error::File { path, message: format!("{message} (the parameter section stopped early: {n})") }
        }
        (_, e) => e,
    })
}

fn layout_inner<'a>(
    path: &'a Path,
    bytes: &'a [u8],
    opts: &C3dOptions,
    note: &mut Option<String>,
) -> Result<Layout<'a>> {
    if bytes.is_empty() {
        return Err(Error::file(path, "the file is empty: expected a C3D file"));
    }
    if bytes.len() < 2 * BLOCK || bytes[1] != 0x50 || bytes[0] < 2 {
        return Err(Error::file(
            path,
            format!(
                "byte 0: not a C3D file (expected a 512-byte header whose second byte is 0x50 and a parameter section; \
                 the file has {} byte(s))",
                bytes.len()
            ),
        ));
    }
    let pstart = (bytes[0] as usize - 1) * BLOCK;
    let probe = Rd { path, b: bytes, proc: Processor::Intel };
    let ptype = probe.u8(pstart + 3)?;
    let proc = match ptype {
        84 => Processor::Intel,
        85 => Processor::Dec,
        86 => Processor::Mips,
        // Some writers leave the processor byte 0: the header's rate float tells the byte order.
        _ => {
            let le = f32::from_le_bytes([bytes[20], bytes[21], bytes[22], bytes[23]]);
            let be = f32::from_be_bytes([bytes[20], bytes[21], bytes[22], bytes[23]]);
            let plausible = |r: f32| r.is_finite() && (0.1..=100_000.0).contains(&r);
            if plausible(le) {
                Processor::Intel
            } else if plausible(be) {
                Processor::Mips
            } else {
                return Err(Error::file(
                    path,
                    format!(
                        "byte {}: unknown processor type {ptype} (expected 84 Intel, 85 DEC or 86 SGI/MIPS)",
                        pstart + 3
                    ),
                ));
            }
        }
    };
    let rd = Rd { path, b: bytes, proc };
    let n_param_blocks = rd.u8(pstart + 2)? as usize;
    let (params, params_note) = parse_params(&rd, pstart, n_param_blocks);
    note.clone_from(&params_note);

    // Header words (1-based word w at byte 2(w−1)).
    let h_points = rd.u16(2)? as usize;
    let h_analog_per_frame = rd.u16(4)? as usize;
    let h_first = rd.u16(6)? as usize;
    let h_last = rd.u16(8)? as usize;
    let h_scale = rd.f32(12)? as f64;
    let h_data_start = rd.u16(16)? as usize;
    let h_rate = rd.f32(20)? as f64;

    let n_points = match param_first(&rd, &params, "POINT", "USED")? {
        Some(v) if v >= 0.0 => v as usize,
        Some(v) => (v as i64 as i16 as u16) as usize,
        None => h_points,
    };
    if n_points > 65535 {
        return Err(Error::file(path, format!("POINT:USED: {n_points} points is not a valid count (at most 65535)")));
    }
    let scale = param_first(&rd, &params, "POINT", "SCALE")?.unwrap_or(h_scale);
    let rate = param_first(&rd, &params, "POINT", "RATE")?.filter(|r| r.is_finite() && *r > 0.0).unwrap_or(h_rate);
    if !(rate.is_finite() && rate > 0.0) {
        return Err(Error::file(path, format!("byte 20: the frame rate {rate} is not a positive number of Hz")));
    }
    let data_start = match param_first(&rd, &params, "POINT", "DATA_START")? {
        Some(v) if v > 0.0 => v as usize,
        Some(v) if v < 0.0 => (v as i64 as i16 as u16) as usize,
        _ => h_data_start,
    };
    if !(2..=65535).contains(&data_start) {
        return Err(Error::file(
            path,
            format!("byte 16: data start block {data_start} is not a block after the header (expected 2..=65535)"),
        ));
    }
    let n_frames_header = if h_last >= h_first { h_last - h_first + 1 } else { 0 };
    let n_frames = match param_first(&rd, &params, "POINT", "FRAMES")? {
        Some(v) if v > 0.0 && (v as usize) > n_frames_header && v < 1e9 => v as usize,
        Some(v) if v < 0.0 => (v as i64 as i16 as u16) as usize,
        _ => n_frames_header,
    };
    // More than 65535 frames: the 16-bit header and POINT:FRAMES cannot hold the count; writers give it in
    // POINT:LONG_FRAMES (a float) or TRIAL:ACTUAL_START_FIELD / ACTUAL_END_FIELD (two 16-bit words each,
    // low word first).
    let long_frames = param_first(&rd, &params, "POINT", "LONG_FRAMES")?
        .filter(|v| v.is_finite() && *v >= 1.0 && *v < 1e9)
        .map(|v| v as usize);
    let field = |n: &str| -> Result<Option<usize>> {
        Ok(match get(&params, "TRIAL", n) {
            Some(p) if p.ty == 2 && p.len >= 4 => {
                let w = param_f64s(&rd, p)?;
                Some((w[0] as i64 as i16 as u16) as usize + ((w[1] as i64 as i16 as u16) as usize) * 65536)
            }
            _ => None,
        })
    };
    let trial_frames = match (field("ACTUAL_START_FIELD")?, field("ACTUAL_END_FIELD")?) {
        (Some(a), Some(b)) if b >= a && a >= 1 => Some(b - a + 1),
        _ => None,
    };
    // Only when the 16-bit counts are saturated (a file with fewer frames may carry stale trial fields).
    let n_frames = match long_frames.into_iter().chain(trial_frames).max() {
        Some(l) if l > n_frames && n_frames >= 65535 => l,
        _ => n_frames,
    };
    if n_frames == 0 {
        return Err(Error::file(path, "the file holds no frames (first frame after last frame)"));
    }
    let float = scale < 0.0;
    let word = if float { 4 } else { 2 };
    let frame_bytes = (n_points * 4 + h_analog_per_frame) * word;
    let data_at = (data_start - 1) * BLOCK;
    let needed = data_at.saturating_add(frame_bytes.saturating_mul(n_frames));
    let mut warnings: Vec<(&'static str, String)> = Vec::new();
    if let Some(note) = params_note {
        warnings.push((
            "warning.parameters",
            format!("the parameter section stops early ({note}): the parameters before it are read, the header gives the rest"),
        ));
    }
    let declared_frames = n_frames;
    let mut n_frames = n_frames;
    if needed > bytes.len() {
        let have = bytes.len().saturating_sub(data_at) / frame_bytes.max(1);
        if have == 0 || opts.strict {
            return Err(Error::file(
                path,
                format!(
                    "byte {}: the file is truncated: {n_frames} frame(s) of {frame_bytes} bytes expected from byte \
                     {data_at}, the data holds {have} complete frame(s){}",
                    bytes.len(),
                    if have > 0 {
                        " (refused in strict mode; without --strict the complete frames are read)"
                    } else {
                        ""
                    }
                ),
            ));
        }
        let partial = bytes.len().saturating_sub(data_at) - have * frame_bytes;
        warnings.push((
            "warning.truncated",
            format!(
                "the file declares {declared_frames} frames but its data ends at byte {} after {have} complete frame(s) \
                 ({} byte(s) of frame {} present): read {have} frame(s), {} missing at the end ({:.3} s)",
                bytes.len(),
                partial,
                have + 1,
                declared_frames - have,
                (declared_frames - have) as f64 / rate
            ),
        ));
        n_frames = have;
    }

    Ok(Layout {
        rd,
        params,
        proc,
        n_points,
        h_analog_per_frame,
        h_first,
        scale,
        rate,
        float,
        word,
        frame_bytes,
        data_at,
        n_frames,
        declared_frames,
        warnings,
    })
}

/// Parse C3D bytes; `path` is used in messages only. A file cut short is read up to its last complete
/// frame, with a warning (see [`C3dOptions`]; [`parse_with`] with `strict` refuses it).
pub fn parse(path: &Path, bytes: &[u8]) -> Result<MocapRecording> {
    parse_with(path, bytes, &C3dOptions::default())
}

/// Parse C3D bytes with explicit options; `path` is used in messages only.
pub fn parse_with(path: &Path, bytes: &[u8], opts: &C3dOptions) -> Result<MocapRecording> {
    let Layout {
        rd,
        params,
        proc,
        n_points,
        h_analog_per_frame,
        h_first,
        scale,
        rate,
        float,
        word,
        frame_bytes,
        data_at,
        n_frames,
        declared_frames,
        mut warnings,
    } = layout(path, bytes, opts)?;
    if n_points == 0 {
        return Err(Error::file(
            path,
            if h_analog_per_frame > 0 {
                "POINT:USED is 0: the file holds no marker trajectories, only analog channels (an IMU exported to \
                 C3D is read as an IMU: `fpalab inspect`/`analyze` it)"
            } else {
                "POINT:USED is 0: the file holds no marker trajectories"
            },
        ));
    }
    // Labels: POINT:LABELS, LABELS2, … (more labels than points is common; take the first n_points).
    let mut labels: Vec<String> = Vec::new();
    for key in ["LABELS", "LABELS2", "LABELS3", "LABELS4"] {
        if let Some(p) = get(&params, "POINT", key) {
            labels.extend(param_strings(&rd, p)?);
        }
    }
    let mut unnamed = 0usize;
    let names: Vec<String> = (0..n_points)
        .map(|k| match labels.get(k) {
            Some(l) if !l.is_empty() => l.clone(),
            _ => {
                unnamed += 1;
                format!("point{}", k + 1)
            }
        })
        .collect();
    let units =
        get(&params, "POINT", "UNITS").map(|p| param_strings(&rd, p)).transpose()?.and_then(|v| v.into_iter().next());
    let (to_m, units_note) = match units.as_deref() {
        Some(u) => match units_to_m(u) {
            Some(f) => (
                f,
                format!(
                    "POINT:UNITS `{u}` ({})",
                    if f == 1.0 {
                        "m"
                    } else if f == 1e-2 {
                        "cm"
                    } else {
                        "mm"
                    }
                ),
            ),
            None if u.is_empty() => (1e-3, "empty POINT:UNITS (assumed mm)".to_string()),
            None if opts.strict => {
                return Err(Error::file(
                    path,
                    format!("POINT:UNITS: expected mm, cm or m (or the words), found `{u}` (refused in strict mode)"),
                ));
            }
            None => {
                warnings.push((
                    "warning.units",
                    format!("POINT:UNITS `{u}` is not a length unit fpalab knows (mm, cm, m): assumed mm"),
                ));
                (1e-3, format!("POINT:UNITS `{u}` (not recognised, assumed mm)"))
            }
        },
        None => (1e-3, "no POINT:UNITS (assumed mm)".to_string()),
    };

    // Point data.
    let sc = scale.abs();
    let mut positions: Vec<Vec<Option<Vector3<f64>>>> = (0..n_points).map(|_| Vec::with_capacity(n_frames)).collect();
    let mut missing = 0usize;
    for f in 0..n_frames {
        let base = data_at + f * frame_bytes;
        let fb = &bytes[base..base + n_points * 4 * word];
        for (k, pos) in positions.iter_mut().enumerate() {
            let q = &fb[k * 4 * word..(k + 1) * 4 * word];
            let (xyz, residual_negative) = if float {
                let v = |i: usize| decode_f32(proc, [q[4 * i], q[4 * i + 1], q[4 * i + 2], q[4 * i + 3]]) as f64;
                ([v(0), v(1), v(2)], v(3) < 0.0)
            } else {
                let v = |i: usize| {
                    let a = [q[2 * i], q[2 * i + 1]];
                    (if proc == Processor::Mips { i16::from_be_bytes(a) } else { i16::from_le_bytes(a) }) as f64
                };
                ([v(0) * sc, v(1) * sc, v(2) * sc], v(3) < 0.0)
            };
            if residual_negative || xyz.iter().any(|c| !c.is_finite()) {
                missing += 1;
                pos.push(None);
            } else {
                pos.push(Some(Vector3::new(xyz[0], xyz[1], xyz[2]) * to_m));
            }
        }
    }

    let first_frame = match param_first(&rd, &params, "TRIAL", "ACTUAL_START_FIELD")? {
        Some(v) if (1.0..1e9).contains(&v) && h_first <= 1 => v as usize,
        _ => h_first.max(1),
    };
    // The file's clock at its first frame; times here count from it.
    let start_time_s = (first_frame - 1) as f64 / rate;
    let events = read_events(&rd, &params, rate, start_time_s)?;

    let mut rec = MocapRecording {
        source: SourceInfo {
            path: path.to_path_buf(),
            format: FORMAT.into(),
            dialect: vec![
                format!("processor {}", proc.name()),
                if float {
                    "float storage".into()
                } else {
                    // The scale is a 32-bit float in the file: shown with the digits that read back to it.
                    format!("integer storage (scale {})", sc as f32)
                },
                units_note,
            ],
        },
        rate_hz: rate,
        time_s: (0..n_frames).map(|k| k as f64 / rate).collect(),
        markers: names
            .into_iter()
            .zip(positions)
            .map(|(name, positions_m)| MarkerTrajectory { name, positions_m })
            .collect(),
        events,
        metadata: BTreeMap::new(),
    };
    if labels.len() > n_points {
        rec.source.dialect.push(format!("POINT:LABELS has {} labels for {n_points} points", labels.len()));
    }
    if unnamed > 0 {
        rec.source.dialect.push(format!("{unnamed} point(s) without a label"));
    }
    for (k, w) in warnings {
        rec.metadata.insert(k.into(), w);
    }
    if n_frames < declared_frames {
        rec.source.dialect.push(format!("cut short: {n_frames} of {declared_frames} declared frames"));
    }
    // Model outputs stored as points (Vicon Plug-in Gait angles, forces, …) are not lengths: the reader scaled
    // them like the markers; `point_unit_m` undoes that (value in the file's own unit = position_m / point_unit_m).
    rec.metadata.insert("point_unit_m".into(), to_m.to_string());
    for key in ["ANGLES", "FORCES", "MOMENTS", "POWERS", "SCALARS"] {
        if let Some(p) = get(&params, "POINT", key) {
            let names: Vec<String> = param_strings(&rd, p)?.into_iter().filter(|s| !s.is_empty()).collect();
            if !names.is_empty() {
                rec.metadata.insert(format!("POINT:{key}"), names.join(", "));
            }
        }
    }
    rec.metadata.insert("first_frame".into(), first_frame.to_string());
    rec.metadata.insert("start_time_s".into(), start_time_s.to_string());
    rec.metadata.insert("missing_points".into(), missing.to_string());
    rec.metadata.insert("analog_values_per_frame".into(), h_analog_per_frame.to_string());
    if let Some(m) = get(&params, "MANUFACTURER", "SOFTWARE").map(|p| param_strings(&rd, p)).transpose()? {
        if let Some(s) = m.into_iter().find(|s| !s.is_empty()) {
            rec.metadata.insert("MANUFACTURER:SOFTWARE".into(), s);
        }
    }
    Ok(rec)
}

/// One inertial quantity of an IMU exported to C3D analog channels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Inertial {
    Acc,
    Gyr,
    Mag,
}

/// The quantity and axis (0 = x) an analog channel label names, as IMU exports to C3D write them: Vicon Blue
/// Trident through Nexus `accel.x`, `gyro.y`, `mag.z` (also with a `Device:` prefix), and the usual spellings
/// `Acc_X`, `ACCX`, `Gyr X`, `gyroscope.z`, `Accelerometer_X`, … `None`: not an accelerometer, gyroscope or
/// magnetometer axis (the Blue Trident's `HighG` and `Global Angle` channels are not read).
fn inertial_channel(label: &str) -> Option<(String, Inertial, usize)> {
    let l = label.trim();
    let (prefix, name) = match l.rfind(':') {
        Some(k) => (l[..k].trim().to_string(), &l[k + 1..]),
        None => (String::new(), l),
    };
    let n = name.trim().to_ascii_lowercase();
    let axis = match n.chars().last()? {
        'x' => 0,
        'y' => 1,
        'z' => 2,
        _ => return None,
    };
    let base = n[..n.len() - 1].trim_end_matches(['.', '_', ' ', '-']);
    let what = match base {
        "acc" | "accel" | "accelerometer" | "acceleration" => Inertial::Acc,
        "gyr" | "gyro" | "gyroscope" | "angular velocity" | "angularvelocity" => Inertial::Gyr,
        "mag" | "magnetometer" | "magnetic field" => Inertial::Mag,
        _ => return None,
    };
    Some((prefix, what, axis))
}

/// Analog channel labels (`ANALOG:LABELS`, `LABELS2`, …) and units of a C3D file.
fn analog_labels(rd: &Rd, params: &Params, key: &str) -> Result<Vec<String>> {
    let mut v = Vec::new();
    for k in std::iter::once(key.to_string()).chain((2..=99).map(|i| format!("{key}{i}"))) {
        match get(params, "ANALOG", &k) {
            Some(p) => v.extend(param_strings(rd, p)?),
            None if k != key => break,
            None => {}
        }
    }
    Ok(v)
}

/// Whether a C3D file's analog channels hold an IMU (an accelerometer and a gyroscope, three axes each).
pub fn has_imu_channels(path: &Path, bytes: &[u8]) -> bool {
    let Ok(l) = layout(path, bytes, &C3dOptions::default()) else { return false };
    let Ok(labels) = analog_labels(&l.rd, &l.params, "LABELS") else { return false };
    let found: Vec<(String, Inertial, usize)> = labels.iter().filter_map(|s| inertial_channel(s)).collect();
    [Inertial::Acc, Inertial::Gyr].iter().all(|w| (0..3).all(|a| found.iter().any(|f| f.1 == *w && f.2 == a)))
}

/// An IMU exported to a C3D file's analog channels (a Vicon Blue Trident through Nexus: `accel.x/y/z`,
/// `gyro.x/y/z`, `mag.x/y/z`), read as an [`ImuRecording`]: specific force in m/s², angular rate in rad/s,
/// sensor frame S as the channels give it, magnetic field in the file's unit; one sample per analog sample
/// (`ANALOG:RATE`), times from 0 s. Values are `(raw − ANALOG:OFFSET) × ANALOG:SCALE × ANALOG:GEN_SCALE`
/// (offsets apply to integer storage only).
///
/// Units: `ANALOG:UNITS` per channel (`m/s²`, `mm/s²`, `g`; `rad/s`, `deg/s`). Real exports mislabel them
/// (Nexus 2.12 writes the Blue Trident's accelerometer in m/s² under `mm/s²`), so the accelerometer's unit is
/// checked against gravity: when the median |a| in the stated unit is not within 5–15 m/s² and one of m/s², g
/// or mm/s² puts it there, that one is used and `warning.units` says so. A gyroscope unit that is not given
/// is taken as rad/s, or deg/s when the largest rates exceed 50 (a foot turns at most ≈ 15 rad/s).
/// Several IMUs in one file (channel labels with different `Device:` prefixes) are an error naming them.
pub fn parse_imu(path: &Path, bytes: &[u8]) -> Result<ImuRecording> {
    let l = layout(path, bytes, &C3dOptions::default())?;
    let rd = &l.rd;
    let labels = analog_labels(rd, &l.params, "LABELS")?;
    let units = analog_labels(rd, &l.params, "UNITS")?;
    let used = match param_first(rd, &l.params, "ANALOG", "USED")? {
        Some(v) if v >= 0.0 => v as usize,
        Some(v) => (v as i64 as i16 as u16) as usize,
        None => labels.len(),
    };
    if used == 0 || l.h_analog_per_frame == 0 {
        return Err(Error::file(path, "the C3D file holds no analog channels (ANALOG:USED is 0): no IMU to read"));
    }
    if l.h_analog_per_frame % used != 0 {
        return Err(Error::file(
            path,
            format!(
                "byte 4: {} analog values per frame is not a multiple of ANALOG:USED = {used} channels",
                l.h_analog_per_frame
            ),
        ));
    }
    let per_frame = l.h_analog_per_frame / used;
    let mut channels: [[Option<usize>; 3]; 3] = [[None; 3]; 3];
    let mut devices: Vec<String> = Vec::new();
    for (k, lab) in labels.iter().take(used).enumerate() {
        if let Some((dev, what, axis)) = inertial_channel(lab) {
            if !devices.contains(&dev) {
                devices.push(dev.clone());
            }
            if devices.len() > 1 {
                return Err(Error::file(
                    path,
                    format!(
                        "the C3D file holds several IMUs ({}): fpalab reads one IMU a file; export one device",
                        devices.iter().map(|d| format!("`{d}`")).collect::<Vec<_>>().join(", ")
                    ),
                ));
            }
            let w = what as usize;
            channels[w][axis].get_or_insert(k);
        }
    }
    let want = |w: Inertial| -> Option<[usize; 3]> {
        let c = channels[w as usize];
        Some([c[0]?, c[1]?, c[2]?])
    };
    let (Some(acc_ch), Some(gyr_ch)) = (want(Inertial::Acc), want(Inertial::Gyr)) else {
        return Err(Error::file(
            path,
            format!(
                "no IMU in the C3D file's analog channels: expected accelerometer and gyroscope channels x, y, z \
                 (e.g. `accel.x`, `gyro.x`); the channels are {}",
                labels.iter().take(used).map(|s| format!("`{s}`")).collect::<Vec<_>>().join(", ")
            ),
        ));
    };
    let mag_ch = want(Inertial::Mag);
    let scales = get(&l.params, "ANALOG", "SCALE").map(|p| param_f64s(rd, p)).transpose()?.unwrap_or_default();
    let offsets = get(&l.params, "ANALOG", "OFFSET").map(|p| param_f64s(rd, p)).transpose()?.unwrap_or_default();
    let gen = param_first(rd, &l.params, "ANALOG", "GEN_SCALE")?.filter(|g| g.is_finite() && *g != 0.0).unwrap_or(1.0);
    let unsigned = get(&l.params, "ANALOG", "FORMAT")
        .map(|p| param_strings(rd, p))
        .transpose()?
        .and_then(|v| v.into_iter().next())
        .is_some_and(|f| f.eq_ignore_ascii_case("UNSIGNED"));
    let analog_rate = param_first(rd, &l.params, "ANALOG", "RATE")?
        .filter(|r| r.is_finite() && *r > 0.0)
        .unwrap_or(l.rate * per_frame as f64);
    let n = l.n_frames * per_frame;
    let value = |frame: usize, sub: usize, ch: usize| -> f64 {
        let at = l.data_at + frame * l.frame_bytes + (l.n_points * 4 + sub * used + ch) * l.word;
        let b = &rd.b[at..at + l.word];
        let raw = if l.float {
            decode_f32(l.proc, [b[0], b[1], b[2], b[3]]) as f64
        } else {
            let a = [b[0], b[1]];
            let v = if l.proc == Processor::Mips { i16::from_be_bytes(a) } else { i16::from_le_bytes(a) };
            let v = if unsigned { v as u16 as f64 } else { v as f64 };
            v - offsets.get(ch).copied().unwrap_or(0.0)
        };
        raw * scales.get(ch).copied().filter(|s| s.is_finite() && *s != 0.0).unwrap_or(1.0) * gen
    };
    let series = |ch: [usize; 3]| -> Vec<Vector3<f64>> {
        let mut v = Vec::with_capacity(n);
        for f in 0..l.n_frames {
            for sub in 0..per_frame {
                v.push(Vector3::new(value(f, sub, ch[0]), value(f, sub, ch[1]), value(f, sub, ch[2])));
            }
        }
        v
    };
    let unit_of = |ch: usize| units.get(ch).map(|u| u.trim().to_string()).unwrap_or_default();
    let mut warnings: Vec<(&str, String)> = l.warnings.clone();
    let mut dialect = vec![
        format!("processor {}", l.proc.name()),
        if l.float { "float storage".into() } else { "integer storage".into() },
        format!("IMU in analog channels: {used} channels, {per_frame} samples per frame at {analog_rate} Hz"),
    ];
    // Accelerometer unit, checked against gravity.
    let mut acc = series(acc_ch);
    let acc_unit = unit_of(acc_ch[0]);
    let norm = acc_unit.to_ascii_lowercase().replace(['²', '^'], "2").replace(' ', "");
    let stated = match norm.as_str() {
        "m/s2" | "ms-2" | "m/s/s" => Some(1.0),
        "mm/s2" => Some(1e-3),
        "g" => Some(9.80665),
        _ => None,
    };
    let mut norms: Vec<f64> = acc.iter().map(|a| a.norm()).filter(|x| x.is_finite()).collect();
    let med = super::text::median_in_place(&mut norms).unwrap_or(f64::NAN);
    let plausible = |f: f64| (5.0..=15.0).contains(&(med * f));
    let factor = match stated {
        Some(f) if plausible(f) => f,
        _ => match [1.0, 9.80665, 1e-3].into_iter().find(|f| plausible(*f)) {
            Some(f) => {
                let name = if f == 1.0 {
                    "m/s²"
                } else if f == 1e-3 {
                    "mm/s²"
                } else {
                    "g"
                };
                warnings.push((
                    "warning.units",
                    format!(
                        "ANALOG:UNITS gives the accelerometer in `{acc_unit}`, but its median magnitude ({med:.3}) is \
                         gravity only in {name}: read as {name}"
                    ),
                ));
                f
            }
            None => {
                return Err(Error::file(
                    path,
                    format!(
                        "the accelerometer channels (`{acc_unit}`) have a median magnitude of {med:.3}, which is not \
                         gravity in m/s², g or mm/s²: not an accelerometer, or a unit fpalab does not know"
                    ),
                ))
            }
        },
    };
    for a in &mut acc {
        *a *= factor;
    }
    dialect.push(format!("accelerometer `{acc_unit}` read as {factor} m/s² per unit"));
    // Gyroscope unit.
    let mut gyr = series(gyr_ch);
    let gyr_unit = unit_of(gyr_ch[0]);
    let g = gyr_unit.to_ascii_lowercase().replace(' ', "");
    let gfactor = if g.starts_with("rad") {
        1.0
    } else if g.starts_with("deg") || g.starts_with('°') {
        std::f64::consts::PI / 180.0
    } else {
        let mut big: Vec<f64> = gyr.iter().map(|w| w.norm()).filter(|x| x.is_finite()).collect();
        big.sort_by(f64::total_cmp);
        let p99 = big.get(big.len().saturating_sub(1) * 99 / 100).copied().unwrap_or(0.0);
        let f = if p99 > 50.0 { std::f64::consts::PI / 180.0 } else { 1.0 };
        warnings.push((
            "warning.units",
            format!(
                "ANALOG:UNITS gives no gyroscope unit (`{gyr_unit}`): read as {} from its range",
                if f == 1.0 { "rad/s" } else { "deg/s" }
            ),
        ));
        f
    };
    for w in &mut gyr {
        *w *= gfactor;
    }
    dialect.push(format!("gyroscope `{gyr_unit}` read as {gfactor} rad/s per unit"));
    let mag = mag_ch.map(&series);
    let mut metadata = BTreeMap::new();
    for (k, w) in warnings {
        metadata.insert(k.to_string(), w);
    }
    if let Some(d) = devices.first().filter(|d| !d.is_empty()) {
        metadata.insert("device".into(), d.clone());
    }
    if let Some(d) = get(&l.params, "ANALOG", "DESCRIPTIONS").map(|p| param_strings(rd, p)).transpose()? {
        if let Some(d) = acc_ch.first().and_then(|&k| d.get(k)).filter(|d| !d.is_empty()) {
            metadata.insert("ANALOG:DESCRIPTIONS".into(), d.clone());
        }
    }
    if let Some(m) = get(&l.params, "MANUFACTURER", "SOFTWARE").map(|p| param_strings(rd, p)).transpose()? {
        if let Some(s) = m.into_iter().find(|s| !s.is_empty()) {
            metadata.insert("MANUFACTURER:SOFTWARE".into(), s);
        }
    }
    if l.n_frames < l.declared_frames {
        dialect.push(format!("cut short: {} of {} declared frames", l.n_frames, l.declared_frames));
    }
    let valid = acc.iter().zip(&gyr).map(|(a, w)| a.iter().chain(w.iter()).all(|x| x.is_finite())).collect();
    Ok(ImuRecording {
        source: SourceInfo { path: path.to_path_buf(), format: FORMAT.into(), dialect },
        sample_rate_hz: analog_rate,
        stated_rate_hz: Some(analog_rate),
        time_s: (0..n).map(|k| k as f64 / analog_rate).collect(),
        acc_s_mps2: Some(acc),
        gyr_s_radps: Some(gyr),
        mag_s: mag,
        valid,
        metadata,
        ..Default::default()
    })
}

/// Events from the EVENT group (`TIMES` as [minutes, seconds] pairs, `LABELS`, `CONTEXTS`); if the group is
/// absent, from the header's event block (words 150–234). The file gives times on its own clock (0 at frame 1);
/// they come back in s since the first frame of the data (`start_time_s` subtracted), with the file's absolute
/// frame number.
fn read_events(rd: &Rd, params: &Params, rate: f64, start_time_s: f64) -> Result<Vec<MocapEvent>> {
    let mut out = Vec::new();
    if let Some(tp) = get(params, "EVENT", "TIMES") {
        let times = param_f64s(rd, tp)?;
        let labels = get(params, "EVENT", "LABELS").map(|p| param_strings(rd, p)).transpose()?.unwrap_or_default();
        let contexts = get(params, "EVENT", "CONTEXTS").map(|p| param_strings(rd, p)).transpose()?.unwrap_or_default();
        let used = match param_first(rd, params, "EVENT", "USED")? {
            Some(v) if v >= 0.0 => v as usize,
            _ => times.len() / 2,
        };
        for k in 0..used.min(times.len() / 2) {
            let t = times[2 * k] * 60.0 + times[2 * k + 1];
            if !t.is_finite() {
                continue;
            }
            let label = labels.get(k).cloned().unwrap_or_else(|| format!("event{}", k + 1));
            let label = match contexts.get(k) {
                Some(c) if !c.is_empty() => format!("{c} {label}"),
                _ => label,
            };
            out.push(MocapEvent {
                label,
                time_s: t - start_time_s,
                frame: Some(((t * rate).round() as i64).saturating_add(1)),
            });
        }
        return Ok(out);
    }
    // Header event block: word 151 key 12345, word 152 count, words 153.. times (f32 × 18), 199.. labels (4 chars × 18).
    if rd.i16(2 * 149)? == 12345 {
        let n = (rd.i16(2 * 150)?.max(0) as usize).min(18);
        for k in 0..n {
            let t = rd.f32(2 * 152 + 4 * k)? as f64;
            let l = String::from_utf8_lossy(rd.bytes(2 * 198 + 4 * k, 4)?)
                .trim_matches(|c: char| c == '\0' || c.is_whitespace())
                .to_string();
            if t.is_finite() {
                out.push(MocapEvent {
                    label: if l.is_empty() { format!("event{}", k + 1) } else { l },
                    time_s: t - start_time_s,
                    frame: Some(((t * rate).round() as i64).saturating_add(1)),
                });
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dec_floats() {
        // 1.0 in VAX F: exponent 129, fraction 0 → bytes (LE words) 0x80 0x40 0x00 0x00.
        assert_eq!(decode_f32(Processor::Dec, [0x80, 0x40, 0, 0]), 1.0);
        assert_eq!(decode_f32(Processor::Dec, [0x80, 0xC0, 0, 0]), -1.0);
        assert_eq!(decode_f32(Processor::Dec, [0, 0, 0, 0]), 0.0);
        assert_eq!(decode_f32(Processor::Mips, 2.5f32.to_be_bytes()), 2.5);
    }
}

//! The table body shared by the Movella DOT CSV and Xsens MT Manager readers: columns mapped by name,
//! cells parsed in place, time from `SampleTimeFine` (unwrapping the u32 wrap) or from `PacketCounter`
//! and the stated rate, lost packets kept as [`Gap`]s, quaternions checked.

use super::text::{self, column_of, parse_f64, parse_u64, show};
use crate::error::{Error, Result};
use crate::model::{Gap, ImuRecording};
use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};
use std::path::Path;

/// A quaternion whose norm differs from 1 by more than this is an error (the vendors print 6 or more
/// decimals, so a real unit quaternion is within 1e-5).
pub const QUAT_NORM_TOLERANCE: f64 = 1e-2;
/// A rotation matrix whose `RᵀR` differs from the identity by more than this (max abs entry) is an error.
pub const MATRIX_ORTHONORMAL_TOLERANCE: f64 = 1e-2;
/// If the rate from the timestamps differs from the stated rate by more than this fraction, the
/// recording gets a `warning.rate` metadata entry.
pub const RATE_MISMATCH_FRACTION: f64 = 0.05;

/// Which vendor program wrote the table (the same column names carry different units).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Vendor {
    /// Movella DOT app / SDK CSV: `Gyr_*` deg/s, `SampleTimeFine` µs.
    Dot,
    /// Xsens MT Manager text export: `Gyr_*` rad/s, `SampleTimeFine` in 100 µs ticks.
    MtManager,
}

impl Vendor {
    /// `SampleTimeFine` ticks per second.
    fn ticks_per_s(self) -> f64 {
        match self {
            Vendor::Dot => 1e6,
            Vendor::MtManager => 1e4,
        }
    }
    fn gyr_to_radps(self) -> f64 {
        match self {
            Vendor::Dot => std::f64::consts::PI / 180.0,
            Vendor::MtManager => 1.0,
        }
    }
}

// Column groups and their widths (shared with the DOT Server reader, which has a subset of them).
pub(crate) const QUAT: usize = 0;
const DQ: usize = 1;
const DV: usize = 2;
pub(crate) const ACC: usize = 3;
pub(crate) const GYR: usize = 4;
pub(crate) const MAG: usize = 5;
pub(crate) const EULER: usize = 6;
pub(crate) const FREE_ACC: usize = 7;
const MAT: usize = 8;
pub(crate) const N_GROUPS: usize = 9;
pub(crate) const WIDTH: [usize; N_GROUPS] = [4, 4, 3, 3, 3, 3, 3, 3, 9];
const GROUP_NAME: [&str; N_GROUPS] =
    ["Quat_W..Z", "dq_W..Z", "dv[1..3]", "Acc_X..Z", "Gyr_X..Z", "Mag_X..Z", "Euler_X..Z", "FreeAcc_X..Z", "Mat[r][c]"];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Col {
    PacketCounter,
    SampleTimeFine,
    Status,
    Group(usize, usize),
}

/// Map a header name (case-insensitive) to a column. `None`: a column fpalab does not use.
fn map_name(name: &str) -> Option<Col> {
    let n = name.trim().to_ascii_lowercase();
    let xyz = |s: &str| match s {
        "x" | "1" => Some(0),
        "y" | "2" => Some(1),
        "z" | "3" => Some(2),
        _ => None,
    };
    let wxyz = |s: &str| match s {
        "w" | "q0" => Some(0),
        "x" | "q1" => Some(1),
        "y" | "q2" => Some(2),
        "z" | "q3" => Some(3),
        _ => None,
    };
    Some(match n.as_str() {
        "packetcounter" => Col::PacketCounter,
        "sampletimefine" => Col::SampleTimeFine,
        "status" | "statusword" => Col::Status,
        "roll" => Col::Group(EULER, 0),
        "pitch" => Col::Group(EULER, 1),
        "yaw" => Col::Group(EULER, 2),
        "dv[1]" => Col::Group(DV, 0),
        "dv[2]" => Col::Group(DV, 1),
        "dv[3]" => Col::Group(DV, 2),
        _ => {
            if let Some(r) = n.strip_prefix("quat_") {
                Col::Group(QUAT, wxyz(r)?)
            } else if let Some(r) = n.strip_prefix("dq_") {
                Col::Group(DQ, wxyz(r)?)
            } else if let Some(r) = n.strip_prefix("dv_") {
                Col::Group(DV, xyz(r)?)
            } else if let Some(r) = n.strip_prefix("acc_") {
                Col::Group(ACC, xyz(r)?)
            } else if let Some(r) = n.strip_prefix("gyr_") {
                Col::Group(GYR, xyz(r)?)
            } else if let Some(r) = n.strip_prefix("mag_") {
                Col::Group(MAG, xyz(r)?)
            } else if let Some(r) = n.strip_prefix("euler_") {
                Col::Group(EULER, xyz(r)?)
            } else if let Some(r) = n.strip_prefix("freeacc_") {
                let k = match r {
                    "e" => Some(0),
                    "n" => Some(1),
                    "u" => Some(2),
                    other => xyz(other),
                };
                Col::Group(FREE_ACC, k?)
            } else if let Some(r) = n.strip_prefix("mat[") {
                // mat[r][c]
                let b = r.as_bytes();
                if b.len() != 5 || b[1] != b']' || b[2] != b'[' || b[4] != b']' {
                    return None;
                }
                let row = (b[0] as char).to_digit(10)? as usize;
                let col = (b[3] as char).to_digit(10)? as usize;
                if !(1..=3).contains(&row) || !(1..=3).contains(&col) {
                    return None;
                }
                Col::Group(MAT, (row - 1) * 3 + (col - 1))
            } else {
                return None;
            }
        }
    })
}

/// One line of a DOT-style preamble, as the DOT app / SDK CSV and the DOT Server CSV write them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum PreambleLine<'a> {
    /// `sep=,` (what follows `sep=`).
    Sep(&'a str),
    /// Only separators and spaces.
    Blank,
    /// `Key:,value` or `Key: value`, both trimmed of spaces and commas (the value may hold commas:
    /// `StartTime:,Fri, 18 Dec 2026 03:16:42 GMT`).
    KeyValue(&'a str, &'a str),
    /// Any other line: key `copyright` (a `©` or `Xsens` line) or `note`, and its text.
    Note(&'static str, &'a str),
}

/// The preamble lines before the column header (the first line `is_header` accepts), each given to
/// `on_line` with its line number; at most 65 lines that are not `sep=` or blank are read. Returns the
/// number of preamble lines and the header line (number and text), `None` when there is none.
pub(crate) fn read_preamble<'a>(
    lines: impl Iterator<Item = (usize, &'a str)>,
    is_header: impl Fn(&str) -> bool,
    mut on_line: impl FnMut(usize, &'a str, PreambleLine<'a>) -> Result<()>,
) -> Result<(usize, Option<(usize, &'a str)>)> {
    let mut preamble = 0usize;
    for (ln, line) in lines {
        if is_header(line) {
            return Ok((preamble, Some((ln, line))));
        }
        preamble += 1;
        let l = line.trim();
        let kind = if let Some(s) = l.strip_prefix("sep=") {
            PreambleLine::Sep(s)
        } else if l.trim_matches(',').trim().is_empty() {
            PreambleLine::Blank
        } else {
            match l.split_once(':') {
                Some((k, v)) if !k.trim().is_empty() && !k.contains(',') => {
                    PreambleLine::KeyValue(k.trim(), v.trim().trim_matches(|c: char| c == ',' || c == ' '))
                }
                _ => PreambleLine::Note(
                    if l.starts_with('©') || l.contains("Xsens") { "copyright" } else { "note" },
                    l.trim_matches(','),
                ),
            }
        };
        let counts = !matches!(kind, PreambleLine::Sep(_) | PreambleLine::Blank);
        on_line(ln, line, kind)?;
        if counts && preamble > 64 {
            break;
        }
    }
    Ok((preamble, None))
}

/// Everything the caller knows before the body: where the header is and what the preamble said.
pub(crate) struct Table<'a> {
    pub vendor: Vendor,
    pub sep: u8,
    pub header_line_no: usize,
    pub header: &'a str,
    pub stated_rate_hz: Option<f64>,
}

/// Parse the header and the data rows into `rec` (which already carries source and metadata), reading the
/// rows field by field.
pub(crate) fn parse_body<'a>(
    path: &Path,
    table: &Table<'a>,
    rows: impl Iterator<Item = (usize, &'a str)>,
    rec: &mut ImuRecording,
) -> Result<()> {
    let cols = Columns::from_header(path, table)?;
    let samples = read_rows(path, table, &cols, rows)?;
    finish(path, table, &cols, samples, rec)
}

/// [`parse_body`] for rows that are the text from byte `start` on (line `start_line_no` there): plain rows
/// are read straight from the text in line-aligned chunks in parallel; the first row that is not plain
/// (or any error) sends the whole body to the field-by-field reader, so the recording and every message
/// are exactly those of [`parse_body`].
pub(crate) fn parse_body_text(
    path: &Path,
    table: &Table<'_>,
    text: &str,
    start: usize,
    start_line_no: usize,
    allow_fast: bool,
    rec: &mut ImuRecording,
) -> Result<()> {
    let cols = Columns::from_header(path, table)?;
    let fast = if allow_fast { fast::read_rows(table, &cols, &text.as_bytes()[start..]) } else { None };
    let samples = match fast {
        Some(s) => s,
        None => {
            let rows = text::lines(&text[start..]).map(|(i, l)| (i + start_line_no - 1, l));
            read_rows(path, table, &cols, rows)?
        }
    };
    finish(path, table, &cols, samples, rec)
}

/// The header's columns, mapped by name.
struct Columns {
    names: Vec<String>,
    pc_idx: Option<usize>,
    stf_idx: Option<usize>,
    status_idx: Option<usize>,
    groups: GroupLayout,
    ignored: Vec<String>,
    /// No `SampleTimeFine`: time from `PacketCounter` and the stated rate.
    time_from_counter: bool,
    /// Fields a row must have (one past the last column used).
    required_fields: usize,
}

/// Where a table's data groups are: the field of each member of each group (`slot`), which groups the
/// header has complete (`present`), and the gyroscope's unit (`gyr_scale` to rad/s).
#[derive(Debug, Clone, Copy)]
pub(crate) struct GroupLayout {
    pub slot: [[Option<usize>; 9]; N_GROUPS],
    pub present: [bool; N_GROUPS],
    pub gyr_scale: f64,
}

impl Columns {
    /// Map the header's columns by name; a group is either complete or absent.
    fn from_header(path: &Path, table: &Table<'_>) -> Result<Columns> {
        let mut fields: Vec<(usize, &str)> = Vec::with_capacity(32);
        text::split_fields(table.header, table.sep, &mut fields);
        while fields.len() > 1 && fields.last().is_some_and(|f| f.1.is_empty()) {
            fields.pop();
        }
        let names: Vec<String> = fields.iter().map(|f| f.1.to_string()).collect();
        let header_col = |i: usize| column_of(table.header, fields_offset(&fields, i));

        // Map columns by name.
        let mut pc_idx = None;
        let mut stf_idx = None;
        let mut status_idx = None;
        let mut slot: [[Option<usize>; 9]; N_GROUPS] = [[None; 9]; N_GROUPS];
        let mut ignored = Vec::new();
        for (i, name) in names.iter().enumerate() {
            let dup = |what: &str| {
                Error::parse(
                    path,
                    table.header_line_no,
                    header_col(i),
                    format!("column {what} appears twice in the header"),
                )
            };
            match map_name(name) {
                Some(Col::PacketCounter) => {
                    if pc_idx.replace(i).is_some() {
                        return Err(dup(&show(name)));
                    }
                }
                Some(Col::SampleTimeFine) => {
                    if stf_idx.replace(i).is_some() {
                        return Err(dup(&show(name)));
                    }
                }
                Some(Col::Status) => status_idx = Some(i),
                Some(Col::Group(g, k)) => {
                    if slot[g][k].replace(i).is_some() {
                        return Err(dup(&show(name)));
                    }
                }
                None => {
                    if !name.is_empty() {
                        ignored.push(name.clone())
                    }
                }
            }
        }
        // A group is either complete or absent; a partial group names the missing columns.
        let mut present = [false; N_GROUPS];
        for g in 0..N_GROUPS {
            let have = slot[g][..WIDTH[g]].iter().filter(|s| s.is_some()).count();
            if have == WIDTH[g] {
                present[g] = true;
            } else if have > 0 {
                let missing: Vec<String> =
                    (0..WIDTH[g]).filter(|&k| slot[g][k].is_none()).map(|k| slot_name(g, k)).collect();
                return Err(Error::parse(
                    path,
                    table.header_line_no,
                    1,
                    format!(
                        "missing required column(s) {} of the {} group (the header has the others of the group)",
                        missing.join(", "),
                        GROUP_NAME[g]
                    ),
                ));
            }
        }
        if !present.iter().any(|&p| p) {
            return Err(Error::parse(
                path,
                table.header_line_no,
                1,
                format!(
                    "missing required columns: the header has no data columns fpalab can use (found: {}); expected \
                     Quat_W..Z with dq_W..Z and dv[1..3] (custom mode 4), or Quat_* with Acc_* and Gyr_*, or \
                     Euler_*, FreeAcc_*, Acc_*/Gyr_* or a rotation matrix Mat[r][c]",
                    names.join(", ")
                ),
            ));
        }
        let time_from_counter = stf_idx.is_none();
        if time_from_counter && (pc_idx.is_none() || table.stated_rate_hz.is_none()) {
            return Err(Error::parse(
                path,
                table.header_line_no,
                1,
                "missing required column SampleTimeFine: time comes from SampleTimeFine, or from PacketCounter \
                 together with a stated rate (`OutputRate:` / `// Update Rate:`), and this file has neither",
            ));
        }
        let required_fields = [pc_idx, stf_idx]
            .iter()
            .flatten()
            .copied()
            .chain(slot.iter().flatten().flatten().copied())
            .fold(0, usize::max)
            + 1;
        Ok(Columns {
            names,
            pc_idx,
            stf_idx,
            status_idx,
            groups: GroupLayout { slot, present, gyr_scale: table.vendor.gyr_to_radps() },
            ignored,
            time_from_counter,
            required_fields,
        })
    }
}

/// Why a row cannot be taken. The field-by-field reader words it with the line and the column.
pub(crate) enum RowError {
    /// Field `i` does not hold what the text says.
    Cell(usize, &'static str),
    /// `SampleTimeFine` in field `i` is not after the previous row's.
    TimeBackwards { i: usize, raw: u64, prev: u64, prev_ln: usize },
    /// `PacketCounter` in field `i` is not after the previous row's.
    CounterBackwards { i: usize, raw: u64, prev: u64, prev_ln: usize },
    /// The quaternion of group `g` has norm `n`.
    QuatNorm { g: usize, n: f64 },
    /// The rotation matrix is not one: `|RᵀR − I|` and the determinant.
    Matrix { err: f64, det: f64 },
}

/// One data cell of a group column, as read from the text.
pub(crate) enum CellValue {
    Empty,
    Number(f64),
    /// Not a number.
    Bad,
}

/// The samples read so far, in the units of the text (time in ticks, unwrapped).
struct Samples {
    /// Unwrapped `SampleTimeFine`, or the packet counter when time comes from it.
    ticks: Vec<u64>,
    counters: Vec<u64>,
    rows: GroupRows,
    gaps: Vec<Gap>,
    /// Sample index after each counter gap.
    gap_rows: Vec<usize>,
    status_nonzero: usize,
    /// Raw value and line of the previous row's `SampleTimeFine` / `PacketCounter`.
    prev_stf: Option<(u64, usize)>,
    stf_acc: u64,
    prev_pc: Option<(u64, usize)>,
    pc_acc: u64,
}

impl Samples {
    fn with_capacity(cols: &Columns, n: usize) -> Samples {
        let cap = |on: bool| if on { n } else { 0 };
        Samples {
            ticks: Vec::with_capacity(n),
            counters: Vec::with_capacity(cap(cols.pc_idx.is_some())),
            rows: GroupRows::with_capacity(&cols.groups, n),
            gaps: Vec::new(),
            gap_rows: Vec::new(),
            status_nonzero: 0,
            prev_stf: None,
            stf_acc: 0,
            prev_pc: None,
            pc_acc: 0,
        }
    }

    /// Take one row (line `ln`): its `SampleTimeFine` and `PacketCounter` cells as unsigned integers
    /// (`None`: not one), whether its `Status` is non-zero, and its group cells by field index.
    fn push_row(
        &mut self,
        cols: &Columns,
        ln: usize,
        stf: Option<u64>,
        pc: Option<u64>,
        status_nonzero: bool,
        cell: impl FnMut(usize) -> CellValue,
    ) -> std::result::Result<(), RowError> {
        self.push_time(cols, ln, stf, pc, status_nonzero)?;
        self.rows.push(&cols.groups, cell)
    }

    /// The time and counter part of [`Samples::push_row`] (the group cells go to [`GroupRows::push`]; the
    /// fast reader takes them in parallel chunks and appends them with [`GroupRows::append`]).
    fn push_time(
        &mut self,
        cols: &Columns,
        ln: usize,
        stf: Option<u64>,
        pc: Option<u64>,
        status_nonzero: bool,
    ) -> std::result::Result<(), RowError> {
        // Timestamp.
        if let Some(i) = cols.stf_idx {
            let raw = stf.ok_or(RowError::Cell(i, "an unsigned integer timestamp (SampleTimeFine)"))?;
            if raw > u32::MAX as u64 {
                return Err(RowError::Cell(i, "a u32 timestamp (SampleTimeFine is at most 4294967295)"));
            }
            if let Some((prev, prev_ln)) = self.prev_stf {
                let mut d = raw as i64 - prev as i64;
                if d < 0 && -d > (1i64 << 31) {
                    d += 1i64 << 32; // the u32 counter wrapped
                }
                if d <= 0 {
                    return Err(RowError::TimeBackwards { i, raw, prev, prev_ln });
                }
                self.stf_acc += d as u64;
            }
            self.prev_stf = Some((raw, ln));
            self.ticks.push(self.stf_acc);
        }
        // Packet counter.
        if let Some(i) = cols.pc_idx {
            let raw = pc
                .filter(|&v| v <= u32::MAX as u64)
                .ok_or(RowError::Cell(i, "an unsigned integer PacketCounter (at most 4294967295)"))?;
            if let Some((prev, prev_ln)) = self.prev_pc {
                let mut d = raw as i128 - prev as i128;
                if d <= 0 {
                    if prev < 65536 && prev - raw > 32768 {
                        d += 65536; // u16 counter wrapped
                    } else if prev - raw > (1u64 << 31) {
                        d += 1i128 << 32; // u32 counter wrapped
                    }
                }
                if d <= 0 {
                    return Err(RowError::CounterBackwards { i, raw, prev, prev_ln });
                }
                let d = d as u64;
                self.pc_acc += d;
                if d > 1 {
                    self.gaps.push(Gap {
                        before_index: self.counters.len() - 1,
                        missing_samples: d - 1,
                        t_before_s: 0.0,
                        t_after_s: 0.0,
                    });
                    self.gap_rows.push(self.counters.len());
                }
            }
            if self.prev_pc.is_none() {
                self.pc_acc = raw;
            }
            self.prev_pc = Some((raw, ln));
            self.counters.push(self.pc_acc);
            if cols.time_from_counter {
                self.ticks.push(self.pc_acc);
            }
        }
        if status_nonzero {
            self.status_nonzero += 1;
        }
        Ok(())
    }
}

/// The data groups of the rows read so far, in the units of [`ImuRecording`] (gyroscope in rad/s), with
/// each row's validity and the counts of invalid samples: the sample building of the DOT, MT Manager and
/// DOT Server readers.
///
/// The samples are kept in the recording's own types (no second copy when the recording is assembled):
/// the 3-wide groups as vectors, `Quat`/`dq` as quaternions, the rotation matrix as its 9 entries.
#[derive(Debug, Default)]
pub(crate) struct GroupRows {
    /// Per 3-wide group (`dv`, `Acc`, `Gyr`, `Mag`, `Euler`, `FreeAcc`), its rows (empty for the others).
    v3: [Vec<Vector3<f64>>; N_GROUPS],
    /// `Quat` and `dq`, normalised (empty for the other groups).
    q4: [Vec<UnitQuaternion<f64>>; N_GROUPS],
    /// The rotation matrix `Mat[r][c]`, row-major.
    mat: Vec<[f64; 9]>,
    pub valid: Vec<bool>,
    pub empty_cell_samples: usize,
    pub zero_quat_samples: usize,
    pub zero_acc_gyr_samples: usize,
}

impl GroupRows {
    pub(crate) fn with_capacity(layout: &GroupLayout, n: usize) -> GroupRows {
        let cap = |g: usize, w: usize| if layout.present[g] && WIDTH[g] == w { n } else { 0 };
        GroupRows {
            v3: std::array::from_fn(|g| Vec::with_capacity(cap(g, 3))),
            q4: std::array::from_fn(|g| Vec::with_capacity(cap(g, 4))),
            mat: Vec::with_capacity(cap(MAT, 9)),
            valid: Vec::with_capacity(n),
            ..Default::default()
        }
    }

    /// Move `other`'s rows (read after this one's) to the end of this one, with its counts.
    pub(crate) fn append(&mut self, mut other: GroupRows) {
        for g in 0..N_GROUPS {
            self.v3[g].append(&mut other.v3[g]);
            self.q4[g].append(&mut other.q4[g]);
        }
        self.mat.append(&mut other.mat);
        self.valid.append(&mut other.valid);
        self.empty_cell_samples += other.empty_cell_samples;
        self.zero_quat_samples += other.zero_quat_samples;
        self.zero_acc_gyr_samples += other.zero_acc_gyr_samples;
    }

    /// Take one row's group cells (`cell(i)`: the cell in field `i`). An empty cell, or a non-finite one
    /// outside an orientation, keeps the row but marks it invalid (its group zero, an orientation the
    /// identity); quaternions are normalised (all zero: invalid, the identity) and must have norm 1 ±
    /// [`QUAT_NORM_TOLERANCE`]; a rotation matrix must be one; the gyroscope is turned into rad/s; a row
    /// with Acc = Gyr = 0 exactly (a DOT recording export's row 0) is invalid.
    // The group loops index several parallel tables (present, WIDTH, slot, data) by group and member.
    #[allow(clippy::needless_range_loop)]
    pub(crate) fn push(
        &mut self,
        layout: &GroupLayout,
        mut cell: impl FnMut(usize) -> CellValue,
    ) -> std::result::Result<(), RowError> {
        let mut row_valid = true;
        let mut row_had_empty = false;
        let mut vals = [0.0f64; 9];
        let mut acc_zero = layout.present[ACC];
        let mut gyr_zero = layout.present[GYR];
        for g in 0..N_GROUPS {
            if !layout.present[g] {
                continue;
            }
            let w = WIDTH[g];
            let mut empty = false;
            for k in 0..w {
                let i = layout.slot[g][k].unwrap_or(0);
                let v = match cell(i) {
                    CellValue::Empty => {
                        empty = true;
                        vals[k] = 0.0;
                        continue;
                    }
                    CellValue::Number(v) => v,
                    CellValue::Bad => return Err(RowError::Cell(i, "a number")),
                };
                if !v.is_finite() {
                    if g == QUAT || g == DQ || g == MAT {
                        return Err(RowError::Cell(i, "a finite number (NaN or infinity in an orientation)"));
                    }
                    empty = true;
                    vals[k] = 0.0;
                    continue;
                }
                vals[k] = v;
            }
            if empty {
                row_had_empty = true;
                row_valid = false;
                for v in vals.iter_mut().take(w) {
                    *v = 0.0;
                }
                if g == QUAT || g == DQ {
                    vals[0] = 1.0;
                }
                if g == MAT {
                    vals[..9].copy_from_slice(&[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]);
                }
            } else if g == QUAT || g == DQ {
                let n2 = vals[0] * vals[0] + vals[1] * vals[1] + vals[2] * vals[2] + vals[3] * vals[3];
                if n2 == 0.0 {
                    // All-zero quaternion: the device had no orientation yet. Keep the sample, mark it invalid.
                    row_valid = false;
                    self.zero_quat_samples += 1;
                    vals[0] = 1.0;
                } else {
                    let n = n2.sqrt();
                    if (n - 1.0).abs() > QUAT_NORM_TOLERANCE {
                        return Err(RowError::QuatNorm { g, n });
                    }
                    for v in vals.iter_mut().take(4) {
                        *v /= n;
                    }
                }
            } else if g == MAT {
                let m = Matrix3::from_row_slice(&vals[..9]);
                let err = (m.transpose() * m - Matrix3::identity()).abs().max();
                if err > MATRIX_ORTHONORMAL_TOLERANCE || m.determinant() <= 0.0 {
                    return Err(RowError::Matrix { err, det: m.determinant() });
                }
            }
            if g == ACC {
                acc_zero = vals[..3].iter().all(|&v| v == 0.0) && !empty;
            }
            if g == GYR {
                gyr_zero = vals[..3].iter().all(|&v| v == 0.0) && !empty;
            }
            match g {
                QUAT | DQ => {
                    self.q4[g].push(UnitQuaternion::new_unchecked(Quaternion::new(vals[0], vals[1], vals[2], vals[3])))
                }
                MAT => self.mat.push(vals),
                GYR => {
                    let s = layout.gyr_scale;
                    self.v3[g].push(Vector3::new(vals[0] * s, vals[1] * s, vals[2] * s))
                }
                _ => self.v3[g].push(Vector3::new(vals[0], vals[1], vals[2])),
            }
        }
        if layout.present[ACC] && layout.present[GYR] && acc_zero && gyr_zero {
            // Row 0 of a DOT recording export: Acc = Gyr = 0 exactly, no measurement yet.
            row_valid = false;
            self.zero_acc_gyr_samples += 1;
        }
        if row_had_empty {
            self.empty_cell_samples += 1;
        }
        self.valid.push(row_valid);
        Ok(())
    }

    /// The `invalid.*` metadata entries: how many samples were marked invalid, and why.
    pub(crate) fn note_invalid(&self, rec: &mut ImuRecording) {
        if self.zero_acc_gyr_samples > 0 {
            rec.metadata.insert(
                "invalid.zero_acc_gyr".into(),
                format!(
                    "{} sample(s) with Acc = Gyr = 0 marked invalid (recording export row 0)",
                    self.zero_acc_gyr_samples
                ),
            );
        }
        if self.zero_quat_samples > 0 {
            rec.metadata.insert(
                "invalid.zero_quaternion".into(),
                format!("{} sample(s) marked invalid", self.zero_quat_samples),
            );
        }
        if self.empty_cell_samples > 0 {
            rec.metadata.insert(
                "invalid.empty_cells".into(),
                format!("{} sample(s) with empty or non-finite cells marked invalid", self.empty_cell_samples),
            );
        }
    }

    /// The recording's vectors from the groups present, and the validity: the orientation from `Quat_*`,
    /// else the rotation matrix, else the Euler angles (saying so in `metadata["orientation_source"]`).
    pub(crate) fn assemble(self, present: &[bool; N_GROUPS], rec: &mut ImuRecording) {
        let GroupRows { mut v3, mut q4, mat, valid, .. } = self;
        let mut v = |g: usize| present[g].then(|| std::mem::take(&mut v3[g]));
        rec.dv_mps = v(DV);
        rec.acc_s_mps2 = v(ACC);
        rec.gyr_s_radps = v(GYR);
        rec.mag_s = v(MAG);
        rec.free_acc_l_mps2 = v(FREE_ACC);
        rec.euler_deg = v(EULER);
        rec.dq = present[DQ].then(|| std::mem::take(&mut q4[DQ]));
        rec.quat_ls = if present[QUAT] {
            Some(std::mem::take(&mut q4[QUAT]))
        } else if present[MAT] {
            rec.metadata.insert("orientation_source".into(), "rotation matrix Mat[r][c] (R_LS)".into());
            Some(
                mat.iter()
                    .map(|c| {
                        let m = Matrix3::from_row_slice(c);
                        UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m))
                    })
                    .collect(),
            )
        } else if present[EULER] {
            rec.metadata.insert("orientation_source".into(), "Euler_X..Z (roll, pitch, yaw), ZYX degrees".into());
            rec.euler_deg.as_ref().map(|e| {
                e.iter()
                    .map(|c| UnitQuaternion::from_euler_angles(c[0].to_radians(), c[1].to_radians(), c[2].to_radians()))
                    .collect()
            })
        } else {
            None
        };
        rec.valid = valid;
    }
}

/// Read the data rows field by field.
fn read_rows<'a>(
    path: &Path,
    table: &Table<'_>,
    cols: &Columns,
    rows: impl Iterator<Item = (usize, &'a str)>,
) -> Result<Samples> {
    let mut s = Samples::with_capacity(cols, 0);
    let mut fields: Vec<(usize, &str)> = Vec::with_capacity(32);
    for (ln, line) in rows {
        if line.trim().is_empty() {
            continue;
        }
        text::split_fields(line, table.sep, &mut fields);
        if fields.len() < cols.required_fields {
            let what = cols.names.get(fields.len()).map(String::as_str).unwrap_or("?");
            return Err(Error::parse(
                path,
                ln,
                column_of(line, line.len()),
                format!(
                    "truncated row: {} field(s), the header has {}; expected a value for column {}",
                    fields.len(),
                    cols.names.len(),
                    show(what)
                ),
            ));
        }
        let stf = cols.stf_idx.and_then(|i| parse_u64(fields[i].1));
        let pc = cols.pc_idx.and_then(|i| parse_u64(fields[i].1));
        let status = cols.status_idx.and_then(|i| fields.get(i)).is_some_and(|&(_, c)| !c.is_empty() && c != "0");
        let cell = |i: usize| {
            let c = fields[i].1;
            if c.is_empty() {
                CellValue::Empty
            } else {
                parse_f64(c).map_or(CellValue::Bad, CellValue::Number)
            }
        };
        s.push_row(cols, ln, stf, pc, status, cell).map_err(|e| row_error(path, cols, ln, line, &fields, e))?;
    }
    Ok(s)
}

/// The message of a [`RowError`] in line `ln`.
fn row_error(path: &Path, cols: &Columns, ln: usize, line: &str, fields: &[(usize, &str)], e: RowError) -> Error {
    let at = |i: usize| column_of(line, fields[i].0);
    match e {
        RowError::Cell(i, expected) => Error::parse(
            path,
            ln,
            at(i),
            format!("column {}: expected {expected}, found {}", show(&cols.names[i]), show(fields[i].1)),
        ),
        RowError::TimeBackwards { i, raw, prev, prev_ln } => Error::parse(
            path,
            ln,
            at(i),
            format!(
                "timestamps go backwards: SampleTimeFine {raw} follows {prev} (line {prev_ln}); expected \
                 increasing times (only the 2^32 wrap of the u32 counter is allowed)"
            ),
        ),
        RowError::CounterBackwards { i, raw, prev, prev_ln } => Error::parse(
            path,
            ln,
            at(i),
            format!(
                "PacketCounter goes backwards or repeats: {raw} follows {prev} (line {prev_ln}); expected \
                 increasing packet numbers"
            ),
        ),
        RowError::QuatNorm { g, n } => Error::parse(
            path,
            ln,
            at(cols.groups.slot[g][0].unwrap_or(0)),
            format!(
                "columns {}: expected a unit quaternion (norm 1 ± {QUAT_NORM_TOLERANCE}), found norm {n:.6}",
                GROUP_NAME[g]
            ),
        ),
        RowError::Matrix { err, det } => Error::parse(
            path,
            ln,
            at(cols.groups.slot[MAT][0].unwrap_or(0)),
            format!(
                "columns Mat[1][1]..Mat[3][3]: expected a rotation matrix (orthonormal, det +1), \
                 found |RᵀR − I| = {err:.4}, det = {det:.4}"
            ),
        ),
    }
}

/// Time, rate, gaps and metadata from the samples, then the recording's fields.
fn finish(path: &Path, table: &Table<'_>, cols: &Columns, s: Samples, rec: &mut ImuRecording) -> Result<()> {
    let n = s.rows.valid.len();
    if n == 0 {
        return Err(Error::parse(
            path,
            table.header_line_no,
            1,
            "header row but no data rows: expected at least one sample after the header",
        ));
    }
    let (time_s, rate_hz) = time_and_rate(path, table, cols, &s, rec)?;
    let gaps = gap_times(&s, &time_s, rate_hz, cols);
    note_counts(table, cols, &s, rate_hz, rec);
    assemble(cols, s, time_s, rate_hz, gaps, table.stated_rate_hz, rec);
    Ok(())
}

/// Time in s since the first sample, and the sample rate in Hz: from `SampleTimeFine` (the median interval
/// between consecutive packets, in integer ticks) or from `PacketCounter` and the stated rate.
fn time_and_rate(
    path: &Path,
    table: &Table<'_>,
    cols: &Columns,
    s: &Samples,
    rec: &mut ImuRecording,
) -> Result<(Vec<f64>, f64)> {
    let (ticks, counters, n) = (&s.ticks, &s.counters, s.rows.valid.len());
    if cols.time_from_counter {
        let rate = table.stated_rate_hz.unwrap_or(0.0);
        if !(rate.is_finite() && rate > 0.0) {
            return Err(Error::parse(path, table.header_line_no, 1, "the stated rate is not a positive number"));
        }
        rec.metadata
            .insert("time_source".into(), format!("PacketCounter / stated rate {rate} Hz (no SampleTimeFine values)"));
        let t0 = ticks[0];
        return Ok((ticks.iter().map(|&t| (t - t0) as f64 / rate).collect::<Vec<f64>>(), rate));
    }
    let per_s = table.vendor.ticks_per_s();
    let t0 = ticks[0];
    let time: Vec<f64> = ticks.iter().map(|&t| (t - t0) as f64 / per_s).collect();
    // Rate from intervals between consecutive packets (not across gaps), in integer ticks.
    let mut dts = Vec::with_capacity(n);
    for k in 1..n {
        let consecutive = counters.is_empty() || counters[k] - counters[k - 1] == 1;
        if consecutive {
            dts.push((ticks[k] - ticks[k - 1]) as f64);
        }
    }
    let rate = match text::median_in_place(&mut dts) {
        Some(dt) if dt > 0.0 => per_s / dt,
        _ => match table.stated_rate_hz {
            Some(r) if r > 0.0 => r,
            _ => {
                return Err(Error::parse(
                    path,
                    table.header_line_no,
                    1,
                    format!(
                        "cannot derive the sample rate: {n} sample(s) without two consecutive packets and no \
                         stated rate; expected at least two samples"
                    ),
                ))
            }
        },
    };
    rec.metadata.insert(
        "time_source".into(),
        format!("SampleTimeFine ({} per tick)", if table.vendor == Vendor::Dot { "1 µs" } else { "100 µs" }),
    );
    Ok((time, rate))
}

/// The gaps with their times; without a packet counter, gaps come from time jumps (> 1.5 intervals).
fn gap_times(s: &Samples, time_s: &[f64], rate_hz: f64, cols: &Columns) -> Vec<Gap> {
    let mut gaps = s.gaps.clone();
    for (gap, &after) in gaps.iter_mut().zip(&s.gap_rows) {
        gap.t_before_s = time_s[after - 1];
        gap.t_after_s = time_s[after];
    }
    if s.counters.is_empty() && !cols.time_from_counter {
        gaps.extend(time_jump_gaps(time_s, rate_hz));
    }
    gaps
}

/// Metadata: rate mismatch warning, invalid-sample counts, status, columns used and ignored.
fn note_counts(table: &Table<'_>, cols: &Columns, s: &Samples, rate_hz: f64, rec: &mut ImuRecording) {
    if let Some(stated) = table.stated_rate_hz {
        if stated > 0.0 && ((rate_hz - stated) / stated).abs() > RATE_MISMATCH_FRACTION {
            rec.metadata.insert(
                "warning.rate".into(),
                format!("the timestamps give {rate_hz:.3} Hz but the header states {stated} Hz"),
            );
        }
    }
    s.rows.note_invalid(rec);
    if cols.status_idx.is_some() {
        rec.metadata.insert("status_nonzero_samples".into(), s.status_nonzero.to_string());
    }
    rec.metadata.insert("columns".into(), cols.names.join(", "));
    if !cols.ignored.is_empty() {
        rec.metadata.insert("ignored_columns".into(), cols.ignored.join(", "));
    }
}

/// The recording's time, rate and gaps, and its vectors ([`GroupRows::assemble`]).
fn assemble(
    cols: &Columns,
    s: Samples,
    time_s: Vec<f64>,
    rate_hz: f64,
    gaps: Vec<Gap>,
    stated_rate_hz: Option<f64>,
    rec: &mut ImuRecording,
) {
    rec.sample_rate_hz = rate_hz;
    rec.stated_rate_hz = stated_rate_hz;
    rec.time_s = time_s;
    s.rows.assemble(&cols.groups.present, rec);
    rec.packet_counter = (!s.counters.is_empty()).then_some(s.counters);
    rec.gaps = gaps;
}

/// The rows read straight from the text: plain cells only (numbers, `Status`, columns fpalab does not use),
/// in line-aligned chunks in parallel — each chunk's group cells taken by [`GroupRows::push`] there —, then
/// the times and counters in order by [`Samples::push_time`], like the field-by-field reader's. `None` as
/// soon as anything is not plain or a row would be an error: the caller then reads the body field by
/// field, for the exact message.
mod fast {
    use super::{CellValue, Columns, GroupRows, Samples, Table, N_GROUPS, WIDTH};
    use crate::io::text::{self, line_chunks};
    use rayon::prelude::*;

    /// What a field of a row is read as.
    #[derive(Clone, Copy)]
    enum Field {
        Skip,
        Stf,
        Pc,
        Status,
        /// A group cell (kept in the order of the plan).
        Value,
    }

    /// How a row's fields are read: what each field is, and where a group cell's value goes in the row.
    pub(super) struct Plan {
        fields: Vec<Field>,
        pos_of: Vec<usize>,
        per_row: usize,
        required: usize,
        sep: u8,
    }

    impl Plan {
        pub(super) fn new(table: &Table<'_>, cols: &Columns) -> Option<Plan> {
            let n_fields = cols.required_fields.max(cols.status_idx.map_or(0, |i| i + 1));
            let mut fields = vec![Field::Skip; n_fields];
            let mut pos_of = vec![usize::MAX; n_fields];
            for g in 0..N_GROUPS {
                if cols.groups.present[g] {
                    for k in 0..WIDTH[g] {
                        fields[cols.groups.slot[g][k]?] = Field::Value;
                    }
                }
            }
            // A row's group cells are kept in field order.
            let mut per_row = 0;
            for (i, f) in fields.iter().enumerate() {
                if matches!(f, Field::Value) {
                    pos_of[i] = per_row;
                    per_row += 1;
                }
            }
            if let Some(i) = cols.status_idx {
                fields[i] = Field::Status;
            }
            if let Some(i) = cols.stf_idx {
                fields[i] = Field::Stf;
            }
            if let Some(i) = cols.pc_idx {
                fields[i] = Field::Pc;
            }
            Some(Plan { fields, pos_of, per_row, required: cols.required_fields, sep: table.sep })
        }
    }

    /// One chunk's rows: the integer cells, the status flags and the group rows.
    pub(crate) struct Chunk {
        stf: Vec<u64>,
        pc: Vec<u64>,
        status: Vec<bool>,
        rows: GroupRows,
    }

    /// All rows of `body` (whole lines), as a new [`Samples`].
    pub(super) fn read_rows(table: &Table<'_>, cols: &Columns, body: &[u8]) -> Option<Samples> {
        let plan = Plan::new(table, cols)?;
        let chunks = read_chunks(&plan, cols, body)?;
        let n: usize = chunks.iter().map(|c| c.status.len()).sum();
        let mut s = Samples::with_capacity(cols, n);
        take_chunks(&mut s, cols, chunks)?;
        Some(s)
    }

    fn read_chunks(plan: &Plan, cols: &Columns, body: &[u8]) -> Option<Vec<Chunk>> {
        // Small pieces are read in one chunk; big ones in a few chunks per thread (the load evens out).
        let pieces = if body.len() < (1 << 18) { 1 } else { 4 * rayon::current_num_threads() };
        line_chunks(body, pieces).into_par_iter().map(|r| read_chunk(&body[r], plan, cols)).collect()
    }

    pub(super) fn take_chunks(s: &mut Samples, cols: &Columns, chunks: Vec<Chunk>) -> Option<()> {
        let n: usize = chunks.iter().map(|c| c.status.len()).sum();
        s.ticks.reserve(n);
        if cols.pc_idx.is_some() {
            s.counters.reserve(n);
        }
        for c in chunks {
            for r in 0..c.status.len() {
                s.push_time(cols, 0, c.stf.get(r).copied(), c.pc.get(r).copied(), c.status[r]).ok()?;
            }
            s.rows.append(c.rows);
        }
        Some(())
    }

    #[inline(always)]
    fn is_pad(b: u8, sep: u8) -> bool {
        b != sep && (b == b' ' || b == b'\t' || b == b'\r')
    }

    /// Read the rows of `b` (whole lines) by `plan`; `None` at the first cell that is not plain or the first
    /// row [`GroupRows::push`] refuses.
    pub(super) fn read_chunk(b: &[u8], plan: &Plan, cols: &Columns) -> Option<Chunk> {
        let (sep, fields, required) = (plan.sep, &plan.fields[..], plan.required);
        let n = b.len();
        let est_rows = n / (8 * plan.per_row.max(1) + 16) + 1;
        let mut c = Chunk {
            stf: Vec::with_capacity(if cols.stf_idx.is_some() { est_rows } else { 0 }),
            pc: Vec::with_capacity(if cols.pc_idx.is_some() { est_rows } else { 0 }),
            status: Vec::with_capacity(est_rows),
            rows: GroupRows::with_capacity(&cols.groups, est_rows),
        };
        let mut vals: Vec<f64> = Vec::with_capacity(plan.per_row);
        let mut p = 0;
        while p < n {
            // A blank line (only spaces) is skipped, as the field-by-field reader does.
            let mut q = p;
            while q < n && matches!(b[q], b' ' | b'\t' | b'\r') {
                q += 1;
            }
            if q == n {
                break;
            }
            if b[q] == b'\n' {
                p = q + 1;
                continue;
            }
            vals.clear();
            let mut status = false;
            let mut f = 0;
            let mut x = p;
            loop {
                while x < n && is_pad(b[x], sep) {
                    x += 1;
                }
                match fields[f] {
                    Field::Skip => {
                        while x < n && b[x] != sep && b[x] != b'\n' {
                            x += 1;
                        }
                    }
                    Field::Stf | Field::Pc => {
                        let (v, e) = text::uint_at(b, x)?;
                        if matches!(fields[f], Field::Stf) {
                            c.stf.push(v);
                        } else {
                            c.pc.push(v);
                        }
                        x = e;
                    }
                    Field::Status => {
                        let s = x;
                        while x < n && b[x] != sep && b[x] != b'\n' {
                            x += 1;
                        }
                        let mut e = x;
                        while e > s && is_pad(b[e - 1], sep) {
                            e -= 1;
                        }
                        status = !(e == s || &b[s..e] == b"0");
                    }
                    Field::Value => {
                        let (v, e) = text::float_at(b, x)?;
                        if !v.is_finite() {
                            return None;
                        }
                        vals.push(v);
                        x = e;
                    }
                }
                while x < n && is_pad(b[x], sep) {
                    x += 1;
                }
                f += 1;
                if x == n || b[x] == b'\n' {
                    if f < required {
                        return None; // truncated row
                    }
                    p = x + 1;
                    break;
                }
                if b[x] != sep {
                    return None;
                }
                x += 1;
                if f == fields.len() {
                    // Columns after the last one used: to the line end.
                    match b[x..].iter().position(|&ch| ch == b'\n') {
                        Some(k) => p = x + k + 1,
                        None => p = n,
                    }
                    break;
                }
            }
            debug_assert_eq!(vals.len(), plan.per_row);
            c.rows.push(&cols.groups, |i| CellValue::Number(vals[plan.pos_of[i]])).ok()?;
            c.status.push(status);
        }
        Some(c)
    }
}

/// The rows of one piece of a table's body ([`PieceReader::read`]).
pub(crate) type BodyChunk = fast::Chunk;

/// The body of a table read piece by piece (whole lines each, in file order) with the fast reader, so
/// the text is never held whole: [`BodyBlocks::read_body`], then [`BodyBlocks::finish`]. `None` from
/// either: a row that is not plain, or an error; the caller then reads the whole file with
/// [`parse_body_text`] for the exact message (the recording is the same either way).
pub(crate) struct BodyBlocks {
    cols: Columns,
    plan: fast::Plan,
    samples: Samples,
}

impl BodyBlocks {
    /// Map the header's columns; `expected_rows` reserves the sample vectors (an estimate: more rows
    /// than that only cost a reallocation).
    pub(crate) fn new(path: &Path, table: &Table<'_>, expected_rows: usize) -> Option<BodyBlocks> {
        let cols = Columns::from_header(path, table).ok()?;
        let plan = fast::Plan::new(table, &cols)?;
        let samples = Samples::with_capacity(&cols, expected_rows);
        Some(BodyBlocks { cols, plan, samples })
    }

    /// Read the body of the file `f` from byte `body_off` (a line start) to its end in parts of `part` bytes,
    /// each in line-aligned pieces parsed by the fast reader on the thread pool, one part's rows added in
    /// order while the next part is read ([`super::blocks::read_body`]).
    pub(crate) fn read_body(&mut self, f: &std::fs::File, body_off: usize, part: usize) -> Option<()> {
        let BodyBlocks { cols, plan, samples } = self;
        let (cols, plan) = (&*cols, &*plan);
        let piece = |lines: &[u8]| fast::read_chunk(lines, plan, cols);
        let take = |s: &mut Samples, chunks: Vec<BodyChunk>| fast::take_chunks(s, cols, chunks);
        super::blocks::read_body(f, body_off, part, &piece, samples, &take)
    }

    /// Time, rate, gaps and metadata, and the recording's fields, as [`parse_body_text`] ends.
    pub(crate) fn finish(self, path: &Path, table: &Table<'_>, rec: &mut ImuRecording) -> Option<()> {
        finish(path, table, &self.cols, self.samples, rec).ok()
    }
}

fn fields_offset(fields: &[(usize, &str)], i: usize) -> usize {
    fields.get(i).map(|f| f.0).unwrap_or(0)
}

fn slot_name(g: usize, k: usize) -> String {
    match g {
        QUAT => format!("Quat_{}", ["W", "X", "Y", "Z"][k]),
        DQ => format!("dq_{}", ["W", "X", "Y", "Z"][k]),
        DV => format!("dv[{}]", k + 1),
        ACC => format!("Acc_{}", ["X", "Y", "Z"][k]),
        GYR => format!("Gyr_{}", ["X", "Y", "Z"][k]),
        MAG => format!("Mag_{}", ["X", "Y", "Z"][k]),
        EULER => format!("Euler_{}", ["X", "Y", "Z"][k]),
        FREE_ACC => format!("FreeAcc_{}", ["X", "Y", "Z"][k]),
        _ => format!("Mat[{}][{}]", k / 3 + 1, k % 3 + 1),
    }
}

/// Gaps found from time jumps alone (a step longer than 1.5 nominal intervals at `rate_hz`, Hz), for files
/// without a packet counter; `missing_samples` is the jump in intervals, less one, at least 1.
pub(crate) fn time_jump_gaps(time_s: &[f64], rate_hz: f64) -> Vec<Gap> {
    let dt_nominal = 1.0 / rate_hz;
    let mut gaps = Vec::new();
    for k in 1..time_s.len() {
        let dt = time_s[k] - time_s[k - 1];
        if dt > 1.5 * dt_nominal {
            let missing = ((dt / dt_nominal).round() as u64).saturating_sub(1).max(1);
            gaps.push(Gap {
                before_index: k - 1,
                missing_samples: missing,
                t_before_s: time_s[k - 1],
                t_after_s: time_s[k],
            });
        }
    }
    gaps
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_map() {
        assert_eq!(map_name("Quat_W"), Some(Col::Group(QUAT, 0)));
        assert_eq!(map_name("Quat_q3"), Some(Col::Group(QUAT, 3)));
        assert_eq!(map_name("dv[3]"), Some(Col::Group(DV, 2)));
        assert_eq!(map_name("Mat[2][1]"), Some(Col::Group(MAT, 3)));
        assert_eq!(map_name("Mat[4][1]"), None);
        assert_eq!(map_name("FreeAcc_U"), Some(Col::Group(FREE_ACC, 2)));
        assert_eq!(map_name("UTC_Year"), None);
        assert_eq!(map_name(" packetcounter "), Some(Col::PacketCounter));
    }
}

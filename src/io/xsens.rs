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

// Column groups and their widths.
const QUAT: usize = 0;
const DQ: usize = 1;
const DV: usize = 2;
const ACC: usize = 3;
const GYR: usize = 4;
const MAG: usize = 5;
const EULER: usize = 6;
const FREE_ACC: usize = 7;
const MAT: usize = 8;
const N_GROUPS: usize = 9;
const WIDTH: [usize; N_GROUPS] = [4, 4, 3, 3, 3, 3, 3, 3, 9];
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

/// Everything the caller knows before the body: where the header is and what the preamble said.
pub(crate) struct Table<'a> {
    pub vendor: Vendor,
    pub sep: u8,
    pub header_line_no: usize,
    pub header: &'a str,
    pub stated_rate_hz: Option<f64>,
}

/// Parse the header and the data rows into `rec` (which already carries source and metadata).
pub(crate) fn parse_body<'a>(
    path: &Path,
    table: &Table<'a>,
    rows: impl Iterator<Item = (usize, &'a str)>,
    rec: &mut ImuRecording,
) -> Result<()> {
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

    let required_fields =
        [pc_idx, stf_idx].iter().flatten().copied().chain(slot.iter().flatten().flatten().copied()).fold(0, usize::max)
            + 1;

    // Per-sample storage.
    let mut ticks: Vec<u64> = Vec::new(); // unwrapped SampleTimeFine or packet counter
    let mut counters: Vec<u64> = Vec::new();
    let mut data: [Vec<f64>; N_GROUPS] = Default::default();
    let mut valid: Vec<bool> = Vec::new();
    let mut gaps: Vec<Gap> = Vec::new();
    let mut gap_rows: Vec<usize> = Vec::new(); // sample index after each counter gap
    let mut empty_cell_samples = 0usize;
    let mut zero_quat_samples = 0usize;
    let mut zero_acc_gyr_samples = 0usize;
    let mut status_nonzero = 0usize;
    let mut prev_stf: Option<(u64, usize)> = None; // raw value, line
    let mut stf_acc: u64 = 0;
    let mut prev_pc: Option<(u64, usize)> = None;
    let mut pc_acc: u64 = 0;
    let mut vals = [0.0f64; 9];
    let gyr_scale = table.vendor.gyr_to_radps();

    for (ln, line) in rows {
        if line.trim().is_empty() {
            continue;
        }
        text::split_fields(line, table.sep, &mut fields);
        if fields.len() < required_fields {
            let what = names.get(fields.len()).map(String::as_str).unwrap_or("?");
            return Err(Error::parse(
                path,
                ln,
                column_of(line, line.len()),
                format!(
                    "truncated row: {} field(s), the header has {}; expected a value for column {}",
                    fields.len(),
                    names.len(),
                    show(what)
                ),
            ));
        }
        let cell_err = |i: usize, expected: &str| {
            let (off, cell) = fields[i];
            Error::parse(
                path,
                ln,
                column_of(line, off),
                format!("column {}: expected {expected}, found {}", show(&names[i]), show(cell)),
            )
        };
        let mut row_valid = true;
        let mut row_had_empty = false;

        // Timestamp.
        if let Some(i) = stf_idx {
            let raw =
                parse_u64(fields[i].1).ok_or_else(|| cell_err(i, "an unsigned integer timestamp (SampleTimeFine)"))?;
            if raw > u32::MAX as u64 {
                return Err(cell_err(i, "a u32 timestamp (SampleTimeFine is at most 4294967295)"));
            }
            if let Some((prev, prev_ln)) = prev_stf {
                let mut d = raw as i64 - prev as i64;
                if d < 0 && -d > (1i64 << 31) {
                    d += 1i64 << 32; // the u32 counter wrapped
                }
                if d <= 0 {
                    let (off, _) = fields[i];
                    return Err(Error::parse(
                        path,
                        ln,
                        column_of(line, off),
                        format!(
                            "timestamps go backwards: SampleTimeFine {raw} follows {prev} (line {prev_ln}); expected \
                             increasing times (only the 2^32 wrap of the u32 counter is allowed)"
                        ),
                    ));
                }
                stf_acc += d as u64;
            }
            prev_stf = Some((raw, ln));
            ticks.push(stf_acc);
        }
        if let Some(i) = pc_idx {
            let raw = parse_u64(fields[i].1)
                .filter(|&v| v <= u32::MAX as u64)
                .ok_or_else(|| cell_err(i, "an unsigned integer PacketCounter (at most 4294967295)"))?;
            if let Some((prev, prev_ln)) = prev_pc {
                let mut d = raw as i128 - prev as i128;
                if d <= 0 {
                    if prev < 65536 && prev - raw > 32768 {
                        d += 65536; // u16 counter wrapped
                    } else if prev - raw > (1u64 << 31) {
                        d += 1i128 << 32; // u32 counter wrapped
                    }
                }
                if d <= 0 {
                    let (off, _) = fields[i];
                    return Err(Error::parse(
                        path,
                        ln,
                        column_of(line, off),
                        format!(
                            "PacketCounter goes backwards or repeats: {raw} follows {prev} (line {prev_ln}); expected \
                             increasing packet numbers"
                        ),
                    ));
                }
                let d = d as u64;
                pc_acc += d;
                if d > 1 {
                    gaps.push(Gap {
                        before_index: counters.len() - 1,
                        missing_samples: d - 1,
                        t_before_s: 0.0,
                        t_after_s: 0.0,
                    });
                    gap_rows.push(counters.len());
                }
            }
            if prev_pc.is_none() {
                pc_acc = raw;
            }
            prev_pc = Some((raw, ln));
            counters.push(pc_acc);
            if time_from_counter {
                ticks.push(pc_acc);
            }
        }
        if let Some(i) = status_idx {
            if let Some(&(_, c)) = fields.get(i) {
                if !c.is_empty() && c != "0" {
                    status_nonzero += 1;
                }
            }
        }

        // Data groups.
        let mut acc_zero = present[ACC];
        let mut gyr_zero = present[GYR];
        for g in 0..N_GROUPS {
            if !present[g] {
                continue;
            }
            let w = WIDTH[g];
            let mut empty = false;
            for k in 0..w {
                let i = slot[g][k].unwrap_or(0);
                let cell = fields[i].1;
                if cell.is_empty() {
                    empty = true;
                    vals[k] = 0.0;
                    continue;
                }
                let v = parse_f64(cell).ok_or_else(|| cell_err(i, "a number"))?;
                if !v.is_finite() {
                    if g == QUAT || g == DQ || g == MAT {
                        return Err(cell_err(i, "a finite number (NaN or infinity in an orientation)"));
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
                    zero_quat_samples += 1;
                    vals[0] = 1.0;
                } else {
                    let n = n2.sqrt();
                    if (n - 1.0).abs() > QUAT_NORM_TOLERANCE {
                        let i = slot[g][0].unwrap_or(0);
                        return Err(Error::parse(
                            path,
                            ln,
                            column_of(line, fields[i].0),
                            format!(
                                "columns {}: expected a unit quaternion (norm 1 ± {QUAT_NORM_TOLERANCE}), found norm {n:.6}",
                                GROUP_NAME[g]
                            ),
                        ));
                    }
                    for v in vals.iter_mut().take(4) {
                        *v /= n;
                    }
                }
            } else if g == MAT {
                let m = Matrix3::from_row_slice(&vals[..9]);
                let err = (m.transpose() * m - Matrix3::identity()).abs().max();
                if err > MATRIX_ORTHONORMAL_TOLERANCE || m.determinant() <= 0.0 {
                    let i = slot[g][0].unwrap_or(0);
                    return Err(Error::parse(
                        path,
                        ln,
                        column_of(line, fields[i].0),
                        format!(
                            "columns Mat[1][1]..Mat[3][3]: expected a rotation matrix (orthonormal, det +1), \
                             found |RᵀR − I| = {err:.4}, det = {:.4}",
                            m.determinant()
                        ),
                    ));
                }
            }
            if g == ACC {
                acc_zero = vals[..3].iter().all(|&v| v == 0.0) && !empty;
            }
            if g == GYR {
                gyr_zero = vals[..3].iter().all(|&v| v == 0.0) && !empty;
            }
            let scale = if g == GYR { gyr_scale } else { 1.0 };
            data[g].extend(vals[..w].iter().map(|v| v * scale));
        }
        if present[ACC] && present[GYR] && acc_zero && gyr_zero {
            // Row 0 of a DOT recording export: Acc = Gyr = 0 exactly, no measurement yet.
            row_valid = false;
            zero_acc_gyr_samples += 1;
        }
        if row_had_empty {
            empty_cell_samples += 1;
        }
        valid.push(row_valid);
    }

    let n = valid.len();
    if n == 0 {
        return Err(Error::parse(
            path,
            table.header_line_no,
            1,
            "header row but no data rows: expected at least one sample after the header",
        ));
    }

    // Time and rate.
    let (time_s, rate_hz) = if time_from_counter {
        let rate = table.stated_rate_hz.unwrap_or(0.0);
        if !(rate.is_finite() && rate > 0.0) {
            return Err(Error::parse(path, table.header_line_no, 1, "the stated rate is not a positive number"));
        }
        rec.metadata
            .insert("time_source".into(), format!("PacketCounter / stated rate {rate} Hz (no SampleTimeFine values)"));
        let t0 = ticks[0];
        (ticks.iter().map(|&t| (t - t0) as f64 / rate).collect::<Vec<f64>>(), rate)
    } else {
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
        let rate = match text::median(&dts) {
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
        (time, rate)
    };

    // Gap times; without a packet counter, gaps come from time jumps.
    for (gap, &after) in gaps.iter_mut().zip(&gap_rows) {
        gap.t_before_s = time_s[after - 1];
        gap.t_after_s = time_s[after];
    }
    if counters.is_empty() && !time_from_counter {
        let dt_nominal = 1.0 / rate_hz;
        for k in 1..n {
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
    }

    if let Some(stated) = table.stated_rate_hz {
        if stated > 0.0 && ((rate_hz - stated) / stated).abs() > RATE_MISMATCH_FRACTION {
            rec.metadata.insert(
                "warning.rate".into(),
                format!("the timestamps give {rate_hz:.3} Hz but the header states {stated} Hz"),
            );
        }
    }
    if zero_acc_gyr_samples > 0 {
        rec.metadata.insert(
            "invalid.zero_acc_gyr".into(),
            format!("{zero_acc_gyr_samples} sample(s) with Acc = Gyr = 0 marked invalid (recording export row 0)"),
        );
    }
    if zero_quat_samples > 0 {
        rec.metadata.insert("invalid.zero_quaternion".into(), format!("{zero_quat_samples} sample(s) marked invalid"));
    }
    if empty_cell_samples > 0 {
        rec.metadata.insert(
            "invalid.empty_cells".into(),
            format!("{empty_cell_samples} sample(s) with empty or non-finite cells marked invalid"),
        );
    }
    if status_idx.is_some() {
        rec.metadata.insert("status_nonzero_samples".into(), status_nonzero.to_string());
    }
    rec.metadata.insert("columns".into(), names.join(", "));
    if !ignored.is_empty() {
        rec.metadata.insert("ignored_columns".into(), ignored.join(", "));
    }

    let v3 = |g: usize, scale: f64| -> Option<Vec<Vector3<f64>>> {
        present[g].then(|| data[g].chunks_exact(3).map(|c| Vector3::new(c[0], c[1], c[2]) * scale).collect())
    };
    let q4 = |g: usize| -> Option<Vec<UnitQuaternion<f64>>> {
        present[g].then(|| {
            data[g]
                .chunks_exact(4)
                .map(|c| UnitQuaternion::new_unchecked(Quaternion::new(c[0], c[1], c[2], c[3])))
                .collect()
        })
    };
    rec.sample_rate_hz = rate_hz;
    rec.stated_rate_hz = table.stated_rate_hz;
    rec.time_s = time_s;
    rec.packet_counter = (!counters.is_empty()).then_some(counters);
    rec.dq = q4(DQ);
    rec.dv_mps = v3(DV, 1.0);
    rec.acc_s_mps2 = v3(ACC, 1.0);
    rec.gyr_s_radps = v3(GYR, 1.0);
    rec.mag_s = v3(MAG, 1.0);
    rec.free_acc_l_mps2 = v3(FREE_ACC, 1.0);
    rec.euler_deg = v3(EULER, 1.0);
    rec.quat_ls = if present[QUAT] {
        q4(QUAT)
    } else if present[MAT] {
        rec.metadata.insert("orientation_source".into(), "rotation matrix Mat[r][c] (R_LS)".into());
        Some(
            data[MAT]
                .chunks_exact(9)
                .map(|c| {
                    let m = Matrix3::from_row_slice(c);
                    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m))
                })
                .collect(),
        )
    } else if present[EULER] {
        rec.metadata.insert("orientation_source".into(), "Euler_X..Z (roll, pitch, yaw), ZYX degrees".into());
        Some(
            data[EULER]
                .chunks_exact(3)
                .map(|c| UnitQuaternion::from_euler_angles(c[0].to_radians(), c[1].to_radians(), c[2].to_radians()))
                .collect(),
        )
    } else {
        None
    };
    rec.valid = valid;
    rec.gaps = gaps;
    Ok(())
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

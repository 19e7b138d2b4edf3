//! `fpalab mocap`: the optical FPA of every stride of a mocap file, without an IMU.

use crate::mocap::{self, OpticalStride};
use crate::model::{LabSettings, MarkerNames, MocapRecording, Side};
use crate::params::Params;
use anyhow::{bail, Context};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The optical FPA of every stride of a mocap file (C3D, Qualisys TSV, or a marker CSV with --rate-hz),
/// from the heel and toe (or first/fifth metatarsal) markers alone, no IMU.
///
/// A stride runs from the mid-stance of one foot-flat phase (heel and toe slower than
/// `validation.mocap_stance_speed_mps`) to the next of the same foot; its FPA is the angle of the foot vector
/// (heel → toe, or heel → FM1/FM5 midpoint) at the first mid-stance against the heel-to-heel stride vector,
/// horizontal, toe-out positive (thesis §8.3.1, as `fpalab validate` computes its reference). Strides are
/// flagged as `validate` excludes them: turning, before a turn, outside the walkway (with --walkway).
///
/// Treadmill recordings are found by themselves (`validation.treadmill_detection`): when a foot standing on
/// the ground moves (faster than `validation.treadmill_min_belt_speed_mps`), the markers are seen from the belt
/// (positions − belt velocity × t) and the strides are measured over the belt; the report says so and gives
/// the belt's speed and direction. --walkway is then not applied.
///
/// When the C3D holds Vicon Plug-in Gait's `LFootProgressAngles` / `RFootProgressAngles` (or `…V`), their Z
/// component at each stride's first mid-stance is printed beside fpalab's, sign turned to toe-out positive,
/// with the difference. PiG measures the foot (ankle joint centre → toe, with the static trial's offsets)
/// against the lab's progression axis; fpalab measures heel → toe against the stride's own direction: the
/// column `lab_axis_deg` (fpalab's foot vector against PiG's axis) separates the two differences.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:\n  fpalab mocap walk.c3d\n  fpalab mocap walk.c3d --side left --out left.csv\n  \
fpalab mocap walk.tsv --heel R_FCC --toe R_TOE --side right\n  \
fpalab mocap mocap_sample.csv --rate-hz 100 --unit mm --heel L_FCC --toe L_TOE --side left\n  \
fpalab mocap walk.c3d --walkway=-0.6,1.5 --walkway-axis y")]
pub struct Args {
    /// Mocap file: C3D, Qualisys TSV, or a marker CSV (two header rows: marker, axis) with --rate-hz.
    pub path: PathBuf,
    /// Foot: left or right (default: every foot whose markers are found).
    #[arg(long, value_parser = parse_side)]
    pub side: Option<Side>,
    /// Heel marker name (default: LHEE/RHEE, L_HEE, L_FCC, … as found). Needs --side.
    #[arg(long, requires = "side")]
    pub heel: Option<String>,
    /// Toe marker name (default: LTOE/RTOE, L_TOE, … as found; else the FM1/FM5 midpoint). Needs --side.
    #[arg(long, requires = "side")]
    pub toe: Option<String>,
    /// Walkway limits along --walkway-axis, m: strides with a heel outside are flagged `outside-walkway`.
    /// Default: no walkway limits (only turns are excluded).
    #[arg(long, value_delimiter = ',', num_args = 2, allow_hyphen_values = true, value_name = "MIN,MAX")]
    pub walkway: Option<Vec<f64>>,
    /// Lab axis the walkway runs along: x or y.
    #[arg(long, default_value = "y", value_parser = parse_axis)]
    pub walkway_axis: usize,
    // --params (here: marker filter, stance speed, turn detection), --out, --force, --strict.
    #[command(flatten)]
    pub files: crate::cli::analyze::FileArgs,
    /// Frame rate (Hz) of a marker CSV (required for one).
    #[arg(long)]
    pub rate_hz: Option<f64>,
    /// Length unit of a marker CSV: mm, cm or m.
    #[arg(long, default_value = "mm")]
    pub unit: String,
}

fn parse_side(s: &str) -> Result<Side, String> {
    s.parse()
}

fn parse_axis(s: &str) -> Result<usize, String> {
    match s.to_ascii_lowercase().as_str() {
        "x" => Ok(0),
        "y" => Ok(1),
        o => Err(format!("walkway axis must be x or y, got `{o}`")),
    }
}

/// The markers of one foot found in a recording.
#[derive(Debug, Clone, PartialEq)]
pub struct FootMarkers {
    pub side: Side,
    pub names: MarkerNames,
    /// In words: `heel LHEE → toe LTOE`.
    pub described: String,
}

/// The first of `candidates` the recording has (exact, then case-insensitive).
fn first_marker(rec: &MocapRecording, candidates: &[String]) -> Option<String> {
    candidates.iter().find_map(|c| rec.marker(c).map(|m| m.name.clone()))
}

/// Find a foot's heel and toe (or FM1/FM5) markers by the names labs use (Plug-in Gait `LHEE`/`LTOE`,
/// Qualisys/gaitmap `L_FCC`/`L_TOE`/`L_FM1`/`L_FM5`), or take the given names. The thesis lab's unsided
/// `HEE`/`FM1`/`FM5` are found once the heel is named (`--side right --heel HEE`).
pub fn foot_markers(
    rec: &MocapRecording,
    side: Side,
    heel: Option<&str>,
    toe: Option<&str>,
) -> Result<FootMarkers, String> {
    let s = if side == Side::Left { "L" } else { "R" };
    // Sided names (`LHEE`, `L_HEE`, `L HEE`); with a heel named explicitly (the user said which foot the
    // markers are on) also the unsided thesis names (`TOE`, `FM1`, `FM5`).
    let bare = heel.is_some();
    let v = |bases: &[&str]| -> Vec<String> {
        let mut c: Vec<String> =
            bases.iter().flat_map(|b| [format!("{s}{b}"), format!("{s}_{b}"), format!("{s} {b}")]).collect();
        if bare {
            c.extend(bases.iter().map(|b| b.to_string()));
        }
        c
    };
    let missing = |what: &str, n: &str| {
        format!(
            "{}: no {what} marker `{n}` (markers: {})",
            rec.source.path.display(),
            rec.markers.iter().map(|m| m.name.as_str()).collect::<Vec<_>>().join(", ")
        )
    };
    let heel = match heel {
        Some(h) => first_marker(rec, &[h.to_string()]).ok_or_else(|| missing("heel", h))?,
        None => first_marker(rec, &v(&["HEE", "HEEL", "FCC", "CAL"])).ok_or_else(|| {
            format!("no {} heel marker found ({s}HEE, {s}_FCC, …): name it with --heel", side.as_str())
        })?,
    };
    let mut names = MarkerNames { heel: heel.clone(), ..Default::default() };
    let described = match toe {
        Some(t) => {
            let t = first_marker(rec, &[t.to_string()]).ok_or_else(|| missing("toe", t))?;
            names.toe = Some(t.clone());
            format!("heel {heel} → toe {t}")
        }
        None => match first_marker(rec, &v(&["TOE", "TOE1", "TOES"])) {
            Some(t) => {
                names.toe = Some(t.clone());
                format!("heel {heel} → toe {t}")
            }
            None => {
                match (first_marker(rec, &v(&["FM1", "MT1", "MET1"])), first_marker(rec, &v(&["FM5", "MT5", "MET5"]))) {
                    (Some(a), Some(b)) => {
                        names.first_metatarsal = Some(a.clone());
                        names.fifth_metatarsal = Some(b.clone());
                        format!("heel {heel} → midpoint of {a} and {b}")
                    }
                    _ => {
                        return Err(format!(
                    "no {} toe or FM1/FM5 markers found ({s}TOE, {s}_TOE, {s}_FM1 + {s}_FM5, …): name one with --toe",
                    side.as_str()
                ))
                    }
                }
            }
        },
    };
    Ok(FootMarkers { side, names, described })
}

/// One foot's strides, with Plug-in Gait's angle at each stride's first mid-stance where the file has it.
#[derive(Debug, Clone)]
pub struct FootResult {
    pub markers: FootMarkers,
    pub strides: Vec<OpticalStride>,
    /// PiG point name and its foot progression angle converted to toe-out positive (−Z), degrees, at each
    /// stride's start frame.
    pub pig: Option<(String, Vec<Option<f64>>)>,
    /// A treadmill recording: the belt velocity (lab frame, horizontal, m/s,
    /// [`mocap::treadmill_belt_velocity_mps`]); the strides were then found in the belt frame.
    pub belt_mps: Option<nalgebra::Vector3<f64>>,
}

impl FootResult {
    /// The treadmill line of the report (`None` over ground).
    pub fn treadmill_note(&self, walkway_given: bool) -> Option<String> {
        self.belt_mps.map(|b| {
            format!(
                "treadmill: the standing foot moves with a belt at {}; strides and FPAs are measured over the belt \
(markers − belt velocity × t){}",
                mocap::describe_belt(&b),
                if walkway_given { "; --walkway is not applied" } else { "" }
            )
        })
    }
}

/// Analyse the feet of a recording (both, or `side`).
pub fn analyze(
    rec: &MocapRecording,
    side: Option<Side>,
    heel: Option<&str>,
    toe: Option<&str>,
    lab: Option<&LabSettings>,
    params: &Params,
) -> anyhow::Result<Vec<FootResult>> {
    let sides = match side {
        Some(s) => vec![s],
        None => vec![Side::Left, Side::Right],
    };
    let mut out = Vec::new();
    let mut errors = Vec::new();
    for s in sides {
        let fm = match foot_markers(rec, s, heel, toe) {
            Ok(m) => m,
            Err(e) => {
                errors.push(e);
                continue;
            }
        };
        let filtered = mocap::filter_markers(rec, params, |n| {
            n == fm.names.heel
                || fm.names.toe.as_deref() == Some(n)
                || fm.names.first_metatarsal.as_deref() == Some(n)
                || fm.names.fifth_metatarsal.as_deref() == Some(n)
        });
        let track = mocap::foot_track(&filtered, &fm.names, (0.5, 0.5)).map_err(anyhow::Error::msg)?;
        let belt_mps = mocap::treadmill_belt_velocity_mps(&track, params);
        let (track, lab) = match &belt_mps {
            Some(b) => (mocap::in_belt_frame(&track, b), None),
            None => (track, lab),
        };
        let strides = mocap::optical_strides(&track, s, lab, params);
        let pig = mocap::pig_foot_progression_deg(rec, s).map(|(name, v)| {
            let at = strides.iter().map(|st| v.get(st.start_frame).copied().flatten().map(|z| -z)).collect();
            (name, at)
        });
        out.push(FootResult { markers: fm, strides, pig, belt_mps });
    }
    if out.is_empty() {
        bail!("{}", errors.join("; "));
    }
    Ok(out)
}

/// Read a mocap file for `fpalab mocap`: C3D / Qualisys TSV by content, else a marker CSV with `rate_hz`.
pub fn read(path: &Path, strict: bool, rate_hz: Option<f64>, unit: &str) -> anyhow::Result<MocapRecording> {
    let bytes = std::fs::read(path).with_context(|| format!("{}: cannot read the file", path.display()))?;
    if crate::io::detect_mocap_format(&bytes).is_some() && rate_hz.is_none() {
        return Ok(crate::io::parse_mocap_with(path, &bytes, strict)?);
    }
    let Some(rate) = rate_hz else {
        bail!(
            "{}: not a C3D or Qualisys TSV file; a marker CSV (two header rows: marker, axis) needs --rate-hz",
            path.display()
        );
    };
    let unit_m =
        crate::io::generic::length_unit_m(unit).with_context(|| format!("--unit must be mm, cm or m, got `{unit}`"))?;
    let layout = crate::io::generic::MarkerLayout { header_rows: 2, unit_m, rate_hz: rate, delimiter: ',' };
    Ok(crate::io::generic::read_marker_csv(path, &layout)?)
}

fn opt(v: Option<f64>, d: usize) -> String {
    v.filter(|x| x.is_finite()).map(|x| format!("{x:.d$}")).unwrap_or_default()
}

/// The definitions printed with every result.
pub const DEFINITIONS: &str = "\
fpa_deg: foot vector (heel → toe) at the stride's first mid-stance against the heel-to-heel stride vector, \
horizontal, toe-out positive (thesis 8.3.1, as fpalab validate).
lab_axis_deg: the same foot vector against the lab progression axis (the lab axis closest to the walking direction).
pig_deg: Vicon Plug-in Gait FootProgressAngles Z at the same frame, sign turned to toe-out positive (PiG: internal \
rotation positive); PiG's foot vector runs from the ankle joint centre to the toe marker, with the static trial's \
offsets, against the lab progression axis.
diff_deg = fpa_deg - pig_deg; lab_axis_deg - fpa_deg is the stride direction's deviation from the lab axis.";

/// The table `fpalab mocap` prints.
pub fn text_report(rec: &MocapRecording, feet: &[FootResult], walkway_given: bool) -> String {
    let mut s = crate::cli::inspect::warning_lines(&rec.metadata);
    let _ =
        writeln!(s, "{} ({}, {} Hz, {} frames)", rec.source.path.display(), rec.source.format, rec.rate_hz, rec.len());
    for f in feet {
        let _ = writeln!(s, "\n{} foot: {}, {} strides", f.markers.side.as_str(), f.markers.described, f.strides.len());
        if let Some(t) = f.treadmill_note(walkway_given) {
            let _ = writeln!(s, "{t}");
        }
        let pig = f.pig.as_ref();
        let _ = writeln!(
            s,
            "stride  start_s    end_s  fpa_deg  lab_axis_deg  len_m{}  excluded",
            if pig.is_some() { "  pig_deg  diff_deg" } else { "" }
        );
        for (k, st) in f.strides.iter().enumerate() {
            let p = pig.and_then(|(_, v)| v.get(k).copied().flatten());
            let _ = writeln!(
                s,
                "{:>6} {:>8.3} {:>8.3} {:>8} {:>13} {:>6}{}  {}",
                st.index,
                st.t_start_s,
                st.t_end_s,
                opt(st.fpa_deg, 2),
                opt(st.fpa_lab_axis_deg, 2),
                opt(st.length_m, 3),
                if pig.is_some() {
                    format!(" {:>8} {:>9}", opt(p, 2), opt(st.fpa_deg.zip(p).map(|(a, b)| a - b), 2))
                } else {
                    String::new()
                },
                st.excluded.join(";")
            );
        }
        let straight: Vec<&OpticalStride> = f.strides.iter().filter(|s| s.excluded.is_empty()).collect();
        if let Some((m, sd, n)) = crate::export::stride_table::mean_sd(straight.iter().filter_map(|s| s.fpa_deg)) {
            let _ = write!(s, "straight strides: {n}, fpa_deg mean {m:.2} SD {sd:.2}");
            if let Some((_, v)) = pig {
                let d = f.strides.iter().zip(v).filter(|(s, _)| s.excluded.is_empty());
                if let Some((md, sdd, nd)) =
                    crate::export::stride_table::mean_sd(d.filter_map(|(s, p)| s.fpa_deg.zip(*p).map(|(a, b)| a - b)))
                {
                    let _ = write!(s, "; fpalab − PiG mean {md:.2} SD {sdd:.2} (n = {nd})");
                }
            }
            let _ = writeln!(s);
        } else {
            let _ = writeln!(s, "no straight strides");
        }
        if let Some((name, _)) = pig {
            let _ = writeln!(s, "PiG: {name} (Z), toe-out positive");
        }
    }
    let _ = writeln!(s, "\n{DEFINITIONS}");
    s
}

/// The tidy CSV: `#` lines (file, markers, definitions, parameters), one row per stride.
pub fn csv(rec: &MocapRecording, feet: &[FootResult], params: &Params, walkway_given: bool) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# fpalab mocap {} ({}, {} Hz)", rec.source.path.display(), rec.source.format, rec.rate_hz);
    for w in crate::io::reader_warnings(&rec.source, &rec.metadata) {
        let _ = writeln!(s, "# WARNING: {w}");
    }
    for f in feet {
        let _ = writeln!(s, "# {} foot: {}", f.markers.side.as_str(), f.markers.described);
        if let Some(t) = f.treadmill_note(walkway_given) {
            let _ = writeln!(s, "# {} foot: {t}", f.markers.side.as_str());
        }
    }
    for l in DEFINITIONS.lines() {
        let _ = writeln!(s, "# {l}");
    }
    s.push_str(&params.as_comment_block());
    let _ = writeln!(
        s,
        "side,stride,t_start_s,t_end_s,start_frame,end_frame,fpa_deg,lab_axis_deg,length_m,pig_deg,diff_deg,excluded"
    );
    for f in feet {
        for (k, st) in f.strides.iter().enumerate() {
            let p = f.pig.as_ref().and_then(|(_, v)| v.get(k).copied().flatten());
            let _ = writeln!(
                s,
                "{},{},{:.4},{:.4},{},{},{},{},{},{},{},{}",
                f.markers.side.as_str(),
                st.index,
                st.t_start_s,
                st.t_end_s,
                st.start_frame,
                st.end_frame,
                opt(st.fpa_deg, 3),
                opt(st.fpa_lab_axis_deg, 3),
                opt(st.length_m, 4),
                opt(p, 3),
                opt(st.fpa_deg.zip(p).map(|(a, b)| a - b), 3),
                st.excluded.join(";")
            );
        }
    }
    s
}

pub fn run(args: &Args) -> anyhow::Result<()> {
    let params = crate::cli::analyze::load_params(args.files.params.as_deref(), None, None)?;
    let rec = read(&args.path, args.files.strict, args.rate_hz, &args.unit)?;
    let lab = match args.walkway.as_deref() {
        Some([a, b]) if a.is_finite() && b.is_finite() && a < b => Some(LabSettings::fixed(*a, *b, args.walkway_axis)),
        Some(v) => bail!("--walkway: expected MIN,MAX in m with MIN < MAX, got {v:?}"),
        None => None,
    };
    let feet = analyze(&rec, args.side, args.heel.as_deref(), args.toe.as_deref(), lab.as_ref(), &params)?;
    match &args.files.out {
        Some(out) => {
            crate::export::write_file(out, csv(&rec, &feet, &params, lab.is_some()).as_bytes(), args.files.force)?;
            let n: usize = feet.iter().map(|f| f.strides.len()).sum();
            eprintln!("wrote {n} strides of {} foot/feet to {}", feet.len(), out.display());
            for w in crate::io::reader_warnings(&rec.source, &rec.metadata) {
                eprintln!("warning: {w}");
            }
        }
        None => print!("{}", text_report(&rec, &feet, lab.is_some())),
    }
    Ok(())
}

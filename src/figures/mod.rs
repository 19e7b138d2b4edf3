//! Publication figures (plotters, SVG and PNG, embedded font). The CLI and the GUI export use the same code.
//!
//! # Design: figure specs + one renderer
//! A figure is described by plain data — a [`Figure`] holding [`Panel`]s holding [`Series`] — and drawn by
//! [`render`]. Builders in [`thesis`] turn validation results into the thesis's figures (Fig. 6.4, 6.5,
//! 10.1–10.5, D.1, Appendix E); anything else (the GUI's export) can build a [`Figure`] by hand:
//!
//! ```no_run
//! use fpalab::figures::{self, Figure, Panel, Series, Mark, Rgb, Format};
//! let mut panel = Panel::new("Heel speed", "time (s)", "speed (m/s)");
//! panel.series.push(Series::line("heel", Rgb::BLUE, vec![[0.0, 0.0], [1.0, 1.2], [2.0, 0.1]]));
//! let fig = Figure::single("One trial", panel).with_footer("params 0123456789abcdef");
//! figures::render(&fig, std::path::Path::new("heel.svg"), Format::Svg, false)?;
//! figures::render(&fig, std::path::Path::new("heel.png"), Format::Png, false)?;
//! # Ok::<(), fpalab::Error>(())
//! ```
//!
//! This API (`Figure`, `Panel`, `Series`, `Mark`, `HLine`, `VSpan`, `Legend`, `Rgb`, `Format`, `render`,
//! `render_svg_string`) is kept stable for the GUI export.
//!
//! # Fonts
//! Text is drawn with DejaVu Sans (a glyph subset shipped in `assets/fonts/` with its licence), compiled
//! into the binary: PNGs need no system font, and every SVG carries the font as a base64 `@font-face`.

mod render;
pub mod thesis;

pub use render::{render, render_svg_string, FONT_FAMILY};

use crate::validate::stats::BoxStats;
use std::path::Path;

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// Thesis colours: dark blue (optical), light blue (dynamic), orange (fixture), green, red, grey.
    pub const DARK_BLUE: Rgb = Rgb(31, 59, 115);
    pub const BLUE: Rgb = Rgb(31, 119, 180);
    pub const LIGHT_BLUE: Rgb = Rgb(110, 170, 220);
    pub const ORANGE: Rgb = Rgb(255, 127, 14);
    pub const GREEN: Rgb = Rgb(44, 160, 44);
    pub const RED: Rgb = Rgb(214, 39, 40);
    pub const PURPLE: Rgb = Rgb(148, 103, 189);
    pub const GREY: Rgb = Rgb(110, 110, 110);
    pub const BLACK: Rgb = Rgb(0, 0, 0);
}

/// Output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    Svg,
    Png,
}

impl Format {
    /// The format a file name asks for (`.svg` / `.png`, case-insensitive).
    pub fn from_path(path: &Path) -> Option<Format> {
        match path.extension()?.to_str()?.to_ascii_lowercase().as_str() {
            "svg" => Some(Format::Svg),
            "png" => Some(Format::Png),
            _ => None,
        }
    }
    pub fn extension(self) -> &'static str {
        match self {
            Format::Svg => "svg",
            Format::Png => "png",
        }
    }
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mark {
    /// Polyline through the points in order.
    Line { width_px: u32, dashed: bool },
    /// One circle per point.
    Points { radius_px: u32, filled: bool },
    /// Box-and-whisker plots from [`Series::boxes`]; `half_width` in x-axis units.
    Boxes { half_width: f64 },
}

/// One data series of a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry; empty = not in the legend.
    pub label: String,
    pub color: Rgb,
    pub mark: Mark,
    /// `[x, y]` in the panel's axis units (lines and points).
    pub points: Vec<[f64; 2]>,
    /// `(x, statistics)` for [`Mark::Boxes`].
    pub boxes: Vec<(f64, BoxStats)>,
}

impl Series {
    pub fn line(label: impl Into<String>, color: Rgb, points: Vec<[f64; 2]>) -> Series {
        Series {
            label: label.into(),
            color,
            mark: Mark::Line { width_px: 2, dashed: false },
            points,
            boxes: Vec::new(),
        }
    }
    pub fn dashed(label: impl Into<String>, color: Rgb, points: Vec<[f64; 2]>) -> Series {
        Series { label: label.into(), color, mark: Mark::Line { width_px: 2, dashed: true }, points, boxes: Vec::new() }
    }
    pub fn points(label: impl Into<String>, color: Rgb, points: Vec<[f64; 2]>) -> Series {
        Series {
            label: label.into(),
            color,
            mark: Mark::Points { radius_px: 3, filled: true },
            points,
            boxes: Vec::new(),
        }
    }
    pub fn boxes(label: impl Into<String>, color: Rgb, half_width: f64, boxes: Vec<(f64, BoxStats)>) -> Series {
        Series { label: label.into(), color, mark: Mark::Boxes { half_width }, points: Vec::new(), boxes }
    }
}

/// A horizontal reference line across the whole panel (mean, ±2 SD, limits of agreement).
#[derive(Debug, Clone, PartialEq)]
pub struct HLine {
    pub y: f64,
    pub color: Rgb,
    pub dashed: bool,
    /// Legend entry; empty = none.
    pub label: String,
}

/// A shaded vertical band (e.g. condition-change intervals of the drift curve).
#[derive(Debug, Clone, PartialEq)]
pub struct VSpan {
    pub x0: f64,
    pub x1: f64,
    pub color: Rgb,
    /// Legend entry; empty = none (give it on one band only).
    pub label: String,
}

/// Where the legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    None,
    #[default]
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
}

/// One chart: axes with labels (units in the label text), series, reference lines, notes.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Fixed axis ranges; `None` = from the data with a 5 % margin.
    pub x_range: Option<[f64; 2]>,
    pub y_range: Option<[f64; 2]>,
    /// Non-empty: a category axis, category `i` at `x = i`.
    pub x_categories: Vec<String>,
    pub series: Vec<Series>,
    pub hlines: Vec<HLine>,
    pub vspans: Vec<VSpan>,
    /// Text lines written in the panel's top-left corner (e.g. `R² = 0.973`).
    pub notes: Vec<String>,
    pub legend: Legend,
}

impl Panel {
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Panel {
        Panel { title: title.into(), x_label: x_label.into(), y_label: y_label.into(), ..Default::default() }
    }
}

/// A whole figure: a title, panels laid out in a grid of `columns` columns, and a footer line
/// (fpalab puts the parameter hash there).
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub title: String,
    pub footer: String,
    pub width_px: u32,
    pub height_px: u32,
    pub columns: usize,
    pub panels: Vec<Panel>,
}

impl Figure {
    /// A one-panel figure, 1000 × 650 px.
    pub fn single(title: impl Into<String>, panel: Panel) -> Figure {
        Figure {
            title: title.into(),
            footer: String::new(),
            width_px: 1000,
            height_px: 650,
            columns: 1,
            panels: vec![panel],
        }
    }
    pub fn with_footer(mut self, footer: impl Into<String>) -> Figure {
        self.footer = footer.into();
        self
    }
}

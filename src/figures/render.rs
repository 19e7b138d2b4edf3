//! The plotters renderer of [`Figure`] specs.

use super::{Figure, Format, HLine, Legend, Mark, Panel, Rgb};
use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

/// The embedded font (DejaVu Sans subset, see `assets/fonts/LICENSE-DejaVu.txt`).
static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans-fpalab.ttf");
/// Font family name used in the figures (and in the SVG `@font-face`).
pub const FONT_FAMILY: &str = "DejaVu Sans";

static REGISTER: Once = Once::new();

fn register_fonts() {
    REGISTER.call_once(|| {
        // Both names: plotters falls back to "sans-serif" for a few defaults.
        let _ = plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES);
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT_BYTES);
    });
}

fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c.0, c.1, c.2)
}

fn font(size: f64) -> TextStyle<'static> {
    (FONT_FAMILY, size).into_font().color(&BLACK)
}

/// Draw `fig` to `path` as `format`. Refuses to replace an existing file unless `overwrite`.
pub fn render(fig: &Figure, path: &Path, format: Format, overwrite: bool) -> Result<()> {
    if !overwrite && path.exists() {
        return Err(Error::file(path, "exists already; not overwritten (use --force or another name)"));
    }
    match format {
        Format::Svg => {
            let s = render_svg_string(fig)?;
            crate::export::write_file(path, s.as_bytes(), overwrite)
        }
        Format::Png => render_png(fig, path, overwrite),
    }
}

/// The figure as an SVG document with the font embedded as a base64 `@font-face`.
pub fn render_svg_string(fig: &Figure) -> Result<String> {
    register_fonts();
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, (fig.width_px, fig.height_px)).into_drawing_area();
        draw_figure(fig, &root)?;
        root.present().map_err(|e| Error::Other(format!("SVG rendering: {e}")))?;
    }
    // Embed the font right after the opening <svg …> tag.
    if let Some(end) = s.find('>') {
        let style = format!(
            "\n<defs><style>@font-face{{font-family:\"{FONT_FAMILY}\";src:url(data:font/ttf;base64,{}) format(\"truetype\");}}</style></defs>",
            base64(FONT_BYTES)
        );
        s.insert_str(end + 1, &style);
    }
    Ok(s)
}

fn render_png(fig: &Figure, path: &Path, overwrite: bool) -> Result<()> {
    register_fonts();
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or_else(|| Path::new("."));
    static COUNTER: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let k = COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = dir.join(format!(".fpalab-fig-{}-{k}.png", std::process::id()));
    let drawn = (|| -> Result<()> {
        let root = BitMapBackend::new(&tmp, (fig.width_px, fig.height_px)).into_drawing_area();
        draw_figure(fig, &root)?;
        root.present().map_err(|e| Error::file(path, format!("PNG rendering: {e}")))
    })();
    if let Err(e) = drawn {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    // Move into place; without `overwrite` a hard link refuses an existing target atomically.
    let moved = if overwrite {
        std::fs::rename(&tmp, path)
    } else {
        std::fs::hard_link(&tmp, path).and_then(|_| std::fs::remove_file(&tmp))
    };
    if let Err(e) = moved {
        let _ = std::fs::remove_file(&tmp);
        return Err(if e.kind() == std::io::ErrorKind::AlreadyExists {
            Error::file(path, "exists already; not overwritten (use --force or another name)")
        } else {
            Error::file(path, format!("cannot write: {e}"))
        });
    }
    Ok(())
}

fn draw_err<E: std::fmt::Display>(e: E) -> Error {
    Error::Other(format!("figure rendering: {e}"))
}

fn draw_figure<DB: DrawingBackend>(fig: &Figure, root: &DrawingArea<DB, Shift>) -> Result<()> {
    root.fill(&WHITE).map_err(draw_err)?;
    let (w, h) = root.dim_in_pixel();
    let footer_h = if fig.footer.is_empty() { 0 } else { 26 };
    let (main, footer) = root.split_vertically(h.saturating_sub(footer_h));
    if !fig.footer.is_empty() {
        footer
            .draw(&Text::new(fig.footer.clone(), (10, 6), font(13.0).color(&RGBColor(90, 90, 90))))
            .map_err(draw_err)?;
    }
    let body = if fig.title.is_empty() { main } else { main.titled(&fig.title, font(24.0)).map_err(draw_err)? };
    let n = fig.panels.len().max(1);
    let cols = fig.columns.clamp(1, n);
    let rows = n.div_ceil(cols);
    let areas = body.split_evenly((rows, cols));
    for (panel, area) in fig.panels.iter().zip(areas.iter()) {
        draw_panel(panel, area)?;
    }
    let _ = w;
    Ok(())
}

/// Data extent of a panel: (x range, y range), with a 5 % margin, never empty.
fn extent(p: &Panel) -> ([f64; 2], [f64; 2]) {
    let mut xs: Vec<f64> = Vec::new();
    let mut ys: Vec<f64> = Vec::new();
    for s in &p.series {
        for [x, y] in &s.points {
            xs.push(*x);
            ys.push(*y);
        }
        for (x, b) in &s.boxes {
            xs.push(*x);
            ys.push(b.whisker_low);
            ys.push(b.whisker_high);
            ys.extend(b.outliers.iter().copied());
        }
    }
    ys.extend(p.hlines.iter().map(|h| h.y));
    for v in &p.vspans {
        xs.push(v.x0);
        xs.push(v.x1);
    }
    if !p.x_categories.is_empty() {
        xs.push(-0.6);
        xs.push(p.x_categories.len() as f64 - 0.4);
    }
    let range = |v: &[f64]| -> [f64; 2] {
        let f: Vec<f64> = v.iter().copied().filter(|x| x.is_finite()).collect();
        if f.is_empty() {
            return [0.0, 1.0];
        }
        let lo = f.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = f.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let span = if hi > lo { hi - lo } else { lo.abs().max(1.0) };
        [lo - 0.05 * span, hi + 0.05 * span]
    };
    let xr = p.x_range.unwrap_or_else(|| {
        if p.x_categories.is_empty() {
            range(&xs)
        } else {
            [-0.6, p.x_categories.len() as f64 - 0.4]
        }
    });
    let mut yr = p.y_range.unwrap_or_else(|| range(&ys));
    // room for the notes and legend at the top
    if p.y_range.is_none() && (!p.notes.is_empty() || p.legend != Legend::None) {
        let extra = 0.06 * (p.notes.len().max(1) as f64 + 1.0);
        yr[1] += (yr[1] - yr[0]) * extra;
    }
    (xr, yr)
}

fn draw_panel<DB: DrawingBackend>(p: &Panel, area: &DrawingArea<DB, Shift>) -> Result<()> {
    let (xr, yr) = extent(p);
    let mut builder = ChartBuilder::on(area);
    builder.margin(12).x_label_area_size(52).y_label_area_size(64);
    if !p.title.is_empty() {
        builder.caption(&p.title, font(18.0));
    }
    let mut chart = builder.build_cartesian_2d(xr[0]..xr[1], yr[0]..yr[1]).map_err(draw_err)?;
    let cats = p.x_categories.clone();
    let cat_fmt = move |x: &f64| -> String {
        let i = x.round();
        if (x - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < cats.len() {
            cats[i as usize].clone()
        } else {
            String::new()
        }
    };
    let num_fmt = |x: &f64| -> String { tick(*x) };
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(&p.x_label)
        .y_desc(&p.y_label)
        .label_style(font(14.0))
        .axis_desc_style(font(16.0))
        .light_line_style(WHITE)
        .bold_line_style(RGBColor(225, 225, 225))
        .y_label_formatter(&num_fmt);
    if p.x_categories.is_empty() {
        mesh.x_label_formatter(&num_fmt);
    } else {
        mesh.x_labels(p.x_categories.len() + 2).x_label_formatter(&cat_fmt).disable_x_mesh();
    }
    mesh.draw().map_err(draw_err)?;

    // Bands first, then reference lines, then data.
    for (k, v) in p.vspans.iter().enumerate() {
        let c = rgb(v.color).mix(0.25);
        let a = chart
            .draw_series(std::iter::once(Rectangle::new([(v.x0, yr[0]), (v.x1, yr[1])], c.filled())))
            .map_err(draw_err)?;
        if !v.label.is_empty() && p.vspans[..k].iter().all(|o| o.label != v.label) {
            a.label(v.label.clone()).legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], c.filled()));
        }
    }
    for hl in &p.hlines {
        draw_hline(&mut chart, hl, xr)?;
    }
    for s in &p.series {
        let c = rgb(s.color);
        match s.mark {
            Mark::Line { width_px, dashed } => {
                let style = c.stroke_width(width_px);
                let pts: Vec<(f64, f64)> =
                    s.points.iter().filter(|p| p[0].is_finite() && p[1].is_finite()).map(|p| (p[0], p[1])).collect();
                let a = if dashed {
                    chart.draw_series(DashedLineSeries::new(pts, 8, 5, style)).map_err(draw_err)?
                } else {
                    chart.draw_series(LineSeries::new(pts, style)).map_err(draw_err)?
                };
                if !s.label.is_empty() {
                    a.label(s.label.clone())
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(3)));
                }
            }
            Mark::Points { radius_px, filled } => {
                let style = if filled { c.mix(0.75).filled() } else { c.stroke_width(1) };
                let a = chart
                    .draw_series(
                        s.points
                            .iter()
                            .filter(|p| p[0].is_finite() && p[1].is_finite())
                            .map(|p| Circle::new((p[0], p[1]), radius_px, style)),
                    )
                    .map_err(draw_err)?;
                if !s.label.is_empty() {
                    a.label(s.label.clone()).legend(move |(x, y)| Circle::new((x + 9, y), 4, c.filled()));
                }
            }
            Mark::Boxes { half_width } => {
                let stroke = c.stroke_width(2);
                let fill = c.mix(0.3).filled();
                let mut first = true;
                for (x, b) in &s.boxes {
                    let (x0, x1) = (x - half_width, x + half_width);
                    chart
                        .draw_series(std::iter::once(Rectangle::new([(x0, b.q1), (x1, b.q3)], fill)))
                        .map_err(draw_err)?;
                    chart
                        .draw_series(std::iter::once(Rectangle::new([(x0, b.q1), (x1, b.q3)], stroke)))
                        .map_err(draw_err)?;
                    let lines = vec![
                        vec![(x0, b.median), (x1, b.median)],
                        vec![(*x, b.q3), (*x, b.whisker_high)],
                        vec![(*x, b.q1), (*x, b.whisker_low)],
                        vec![(x - half_width / 2.0, b.whisker_high), (x + half_width / 2.0, b.whisker_high)],
                        vec![(x - half_width / 2.0, b.whisker_low), (x + half_width / 2.0, b.whisker_low)],
                    ];
                    chart.draw_series(lines.into_iter().map(|l| PathElement::new(l, stroke))).map_err(draw_err)?;
                    let a = chart
                        .draw_series(b.outliers.iter().map(|o| Circle::new((*x, *o), 3, c.stroke_width(1))))
                        .map_err(draw_err)?;
                    if first && !s.label.is_empty() {
                        a.label(s.label.clone())
                            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], c.mix(0.5).filled()));
                        first = false;
                    }
                }
            }
        }
    }
    // Notes in the top-left corner.
    let plot = chart.plotting_area();
    let px0 = plot.get_pixel_range().0.start;
    let py0 = plot.get_pixel_range().1.start;
    for (k, note) in p.notes.iter().enumerate() {
        let pos = (px0 + 10, py0 + 8 + 20 * k as i32);
        area.draw(&Text::new(note.clone(), to_area(area, pos), font(15.0))).map_err(draw_err)?;
    }
    let any_label = p.series.iter().any(|s| !s.label.is_empty())
        || p.hlines.iter().any(|h| !h.label.is_empty())
        || p.vspans.iter().any(|v| !v.label.is_empty());
    if any_label && p.legend != Legend::None {
        let pos = match p.legend {
            Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
            Legend::LowerRight => SeriesLabelPosition::LowerRight,
            Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
            _ => SeriesLabelPosition::UpperRight,
        };
        chart
            .configure_series_labels()
            .position(pos)
            .label_font(font(14.0))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(160, 160, 160))
            .draw()
            .map_err(draw_err)?;
    }
    Ok(())
}

/// Convert absolute backend pixels to the area's own coordinates.
fn to_area<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, p: (i32, i32)) -> (i32, i32) {
    let x0 = area.get_pixel_range().0.start;
    let y0 = area.get_pixel_range().1.start;
    (p.0 - x0, p.1 - y0)
}

fn draw_hline<DB: DrawingBackend>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    hl: &HLine,
    xr: [f64; 2],
) -> Result<()> {
    let c = rgb(hl.color);
    let style = c.stroke_width(2);
    let pts = vec![(xr[0], hl.y), (xr[1], hl.y)];
    let a = if hl.dashed {
        chart.draw_series(DashedLineSeries::new(pts, 8, 5, style)).map_err(draw_err)?
    } else {
        chart.draw_series(LineSeries::new(pts, style)).map_err(draw_err)?
    };
    if !hl.label.is_empty() {
        a.label(hl.label.clone()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
    }
    Ok(())
}

/// Tick label: up to 3 significant decimals, no trailing zeros, a real minus sign.
fn tick(x: f64) -> String {
    let a = x.abs();
    let s = if a >= 100.0 || a == 0.0 {
        format!("{x:.0}")
    } else if a >= 10.0 {
        format!("{x:.1}")
    } else if a >= 1.0 {
        format!("{x:.2}")
    } else {
        format!("{x:.3}")
    };
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    let s = if s == "-0" { "0".to_string() } else { s };
    s.replace('-', "−")
}

/// Standard base64 (RFC 4648) with padding.
fn base64(bytes: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let b = [c[0], *c.get(1).unwrap_or(&0), *c.get(2).unwrap_or(&0)];
        let n = ((b[0] as u32) << 16) | ((b[1] as u32) << 8) | b[2] as u32;
        out.push(T[(n >> 18) as usize & 63] as char);
        out.push(T[(n >> 12) as usize & 63] as char);
        out.push(if c.len() > 1 { T[(n >> 6) as usize & 63] as char } else { '=' });
        out.push(if c.len() > 2 { T[n as usize & 63] as char } else { '=' });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_rfc4648_vectors() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
    }

    #[test]
    fn ticks() {
        assert_eq!(tick(-2.5), "−2.5");
        assert_eq!(tick(10.0), "10");
        assert_eq!(tick(0.125), "0.125");
        assert_eq!(tick(-0.0), "0");
        assert_eq!(tick(250.0), "250");
    }
}

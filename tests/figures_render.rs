//! The figure renderer on synthetic data: every mark kind, SVG with the embedded font, PNG, no overwrite.
use fpalab::figures::{self, Figure, Format, HLine, Legend, Panel, Rgb, Series, VSpan};
use fpalab::validate::stats::box_stats;

fn sample_figure() -> Figure {
    let mut a = Panel::new("Lines and points", "time (s)", "velocity (m/s)");
    let xs: Vec<f64> = (0..100).map(|i| i as f64 * 0.01).collect();
    a.series.push(Series::line("v_x", Rgb::BLUE, xs.iter().map(|&t| [t, (6.0 * t).sin() * 4.0]).collect()));
    a.series.push(Series::dashed("v_x raw", Rgb::BLUE, xs.iter().map(|&t| [t, (6.0 * t).sin() * 4.0 + t]).collect()));
    a.series.push(Series::points("PDP", Rgb::RED, vec![[0.8, -3.9]]));
    a.hlines.push(HLine { y: 0.0, color: Rgb::GREY, dashed: true, label: "zero".into() });
    a.vspans.push(VSpan { x0: 0.2, x1: 0.3, color: Rgb::ORANGE, label: "band".into() });
    a.notes.push("R² = 0.973".into());
    let mut b = Panel::new("Boxes by participant", "participant", "difference (°)");
    b.x_categories = (1..=13).map(|i| format!("P{i}")).collect();
    b.legend = Legend::LowerLeft;
    let boxes: Vec<(f64, _)> = (0..13)
        .map(|i| {
            let v: Vec<f64> = (0..30).map(|k| ((k * 7 + i * 3) % 11) as f64 - 5.0 + i as f64 * 0.2).collect();
            (i as f64, box_stats(&v).unwrap())
        })
        .collect();
    b.series.push(Series::boxes("PDP − optical", Rgb::LIGHT_BLUE, 0.3, boxes));
    Figure {
        title: "Renderer self-test −30…45°".into(),
        footer: "params 0123456789abcdef".into(),
        width_px: 1400,
        height_px: 600,
        columns: 2,
        panels: vec![a, b],
    }
}

#[test]
fn renders_svg_and_png_without_overwriting() {
    let keep = std::env::var_os("FPALAB_FIG_DIR");
    let tmp = tempfile::tempdir().unwrap();
    let dir = keep.map(std::path::PathBuf::from).unwrap_or_else(|| tmp.path().to_path_buf());
    std::fs::create_dir_all(&dir).unwrap();
    let fig = sample_figure();
    let svg = dir.join("selftest.svg");
    let png = dir.join("selftest.png");
    let _ = std::fs::remove_file(&svg);
    let _ = std::fs::remove_file(&png);
    figures::render(&fig, &svg, Format::Svg, false).unwrap();
    figures::render(&fig, &png, Format::Png, false).unwrap();
    let s = std::fs::read_to_string(&svg).unwrap();
    assert!(s.contains("@font-face") && s.contains("base64,"), "font not embedded");
    assert!(s.contains("Renderer self-test") && s.contains("params 0123456789abcdef") && s.contains("P13"));
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert!(bytes.len() > 10_000, "PNG suspiciously small: {}", bytes.len());
    // refuses to overwrite, succeeds with overwrite
    assert!(figures::render(&fig, &png, Format::Png, false).is_err());
    assert!(figures::render(&fig, &svg, Format::Svg, false).is_err());
    figures::render(&fig, &png, Format::Png, true).unwrap();
    // no temporary files left behind
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(".fpalab-fig"))
        .collect();
    assert!(left.is_empty());
    assert_eq!(Format::from_path(&png), Some(Format::Png));
}

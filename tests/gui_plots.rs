//! What the plots draw, read back from the frame egui hands to the renderer (its shapes) and from
//! egui_plot's memory (each plot's bounds and screen rectangle), on the bundled session P01 and the
//! gaitmap walk (issue 12 items 9, 11 and 13): the selected stride's points ringed, the per-step plots'
//! time axes linked, the y range fitted to the used strides and back to all, the 3D view refitted on
//! "chained in L" and "top" with a metre scale that matches the drawing, the legends in one order.
#![cfg(feature = "gui")]

mod guicommon;

use egui::epaint::Shape;
use egui::{Color32, Pos2};
use egui_kittest::kittest::{NodeT, Queryable};
use egui_kittest::Harness;
use egui_plot::{PlotMemory, PlotPoint, PlotTransform};
use fpalab::gui::state::{Command, View};
use fpalab::gui::traj3d::{self, Frame3d};
use fpalab::gui::{load, views, Persisted, Workbench};
use guicommon::{p01, repo};

fn view(h: &mut Harness<'_, Workbench>, v: View) {
    h.get_by_label(v.label()).click();
    guicommon::settle(h);
    assert_eq!(h.state().core.state.view, v);
}

/// Every shape of the last frame, groups flattened.
fn shapes(h: &Harness<'_, Workbench>) -> Vec<Shape> {
    fn flatten(s: &Shape, out: &mut Vec<Shape>) {
        match s {
            Shape::Vec(v) => v.iter().for_each(|s| flatten(s, out)),
            s => out.push(s.clone()),
        }
    }
    let mut out = Vec::new();
    for c in &h.output().shapes {
        flatten(&c.shape, &mut out);
    }
    out
}

/// The transform (bounds and screen rectangle) a per-step plot was drawn with in the last frame.
fn steps_plot(h: &Harness<'_, Workbench>, lower: bool, fit_used: bool) -> PlotTransform {
    let id = views::steps_plot_id(&h.state().core.state, lower, fit_used);
    PlotMemory::load(&h.ctx, id).expect("the per-step plot was drawn").transform()
}

/// Centres of the rings drawn around the selected stride's points.
fn rings(h: &Harness<'_, Workbench>) -> Vec<Pos2> {
    shapes(h)
        .into_iter()
        .filter_map(|s| match s {
            Shape::Circle(c)
                if c.fill == Color32::TRANSPARENT
                    && c.stroke.color == views::SELECTED_RING
                    && c.radius == views::SELECTED_RING_RADIUS =>
            {
                Some(c.center)
            }
            _ => None,
        })
        .collect()
}

/// Centres of the filled circles of colour `fill` (the plotted points of one series).
fn dots(h: &Harness<'_, Workbench>, fill: Color32) -> Vec<Pos2> {
    shapes(h)
        .into_iter()
        .filter_map(|s| match s {
            Shape::Circle(c) if c.fill == fill => Some(c.center),
            _ => None,
        })
        .collect()
}

fn near(pts: &[Pos2], p: Pos2) -> bool {
    pts.iter().any(|q| q.distance(p) < 0.5)
}

/// Item 9: the selected stride's points themselves are ringed (PDP, trajectory and optical in the FPA
/// plot, both differences below), each ring on the point drawn for it, and the rings move with the selection.
#[test]
fn the_selected_strides_points_are_ringed_where_they_are_drawn() {
    let app = p01("NW");
    let s = &app.core.state;
    let e = s.results.estimate.clone().unwrap();
    let (opt, exc) = views::per_stride_reference(s);
    // Two used strides with every value, far apart.
    let full: Vec<usize> = (0..e.strides.len())
        .filter(|&k| {
            exc[k].is_none()
                && opt[k].is_some()
                && e.strides[k].fpa_pdp_deg.is_some()
                && e.strides[k].fpa_traj_deg.is_some()
        })
        .collect();
    assert!(full.len() >= 10, "{} complete strides", full.len());
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    view(&mut h, View::Steps);
    assert!(rings(&h).is_empty(), "nothing selected, nothing ringed");
    for k in [full[2], full[full.len() - 3]] {
        h.state_mut().send(Command::Select(Some(k)));
        guicommon::settle(&mut h);
        let st = &e.strides[k];
        let x = 0.5 * (st.t_start_s + st.t_end_s);
        let (up, low) = (steps_plot(&h, false, true), steps_plot(&h, true, true));
        let at = |tr: &PlotTransform, y: f64| tr.position_from_point(&PlotPoint::new(x, y));
        let (pdp, traj, o) = (st.fpa_pdp_deg.unwrap(), st.fpa_traj_deg.unwrap(), opt[k].unwrap());
        let want = [at(&up, pdp), at(&up, traj), at(&up, o), at(&low, pdp - o), at(&low, traj - o)];
        let got = rings(&h);
        assert_eq!(got.len(), want.len(), "one ring per point of stride {k}: {got:?}");
        for p in want {
            assert!(near(&got, p), "stride {k}: no ring at {p:?}; rings at {got:?}");
        }
        // The rings sit on the points drawn for the stride (PDP blue, trajectory orange), not beside them.
        assert!(near(&dots(&h, views::PDP), want[0]) && near(&dots(&h, views::TRAJ), want[1]));
        assert!(near(&dots(&h, views::PDP), want[3]) && near(&dots(&h, views::TRAJ), want[4]));
    }
}

/// Item 9: the two per-step plots share their time axis: panning the FPA plot moves the difference plot
/// to the same time range.
#[test]
fn the_per_step_plots_time_axes_are_linked() {
    let mut h = guicommon::harness(p01("NW"));
    guicommon::settle(&mut h);
    view(&mut h, View::Steps);
    let x_range = |t: &PlotTransform| (t.bounds().min()[0], t.bounds().max()[0]);
    let (up0, low0) = (steps_plot(&h, false, true), steps_plot(&h, true, true));
    assert_eq!(x_range(&up0), x_range(&low0));
    // Drag the upper plot 300 px to the left: later times come into view.
    let c = up0.frame().center();
    h.hover_at(c);
    h.run();
    h.drag_at(c);
    h.run();
    for i in 1..=10 {
        h.hover_at(c - egui::vec2(30.0 * i as f32, 0.0));
        h.run();
    }
    h.drop_at(c - egui::vec2(300.0, 0.0));
    guicommon::settle(&mut h);
    let (up1, low1) = (steps_plot(&h, false, true), steps_plot(&h, true, true));
    let (a0, a1) = (x_range(&up0), x_range(&up1));
    let shift = a1.0 - a0.0;
    let per_px = (a0.1 - a0.0) / up0.frame().width() as f64;
    assert!(shift > 200.0 * per_px, "the FPA plot panned by {shift:.2} s ({per_px:.4} s/px)");
    let (b0, b1) = x_range(&low1);
    assert!((b0 - a1.0).abs() < 1e-6 && (b1 - a1.1).abs() < 1e-6, "difference plot {b0}–{b1} s, FPA plot {a1:?}");
    assert!(b0 > low0.bounds().min()[0], "the difference plot moved");
}

/// Item 9: the y range fits the strides used in the statistics (outliers left outside), "all strides"
/// fits every point, and "used strides" goes back.
#[test]
fn the_y_range_fits_the_used_strides_and_goes_back_to_all() {
    let app = p01("10MIN");
    let s = &app.core.state;
    let e = s.results.estimate.clone().unwrap();
    let (opt, exc) = views::per_stride_reference(s);
    // The FPA plot's points: PDP and trajectory of every stride, the optical FPA of the used ones.
    let mut used = Vec::new();
    let mut all = Vec::new();
    for (k, st) in e.strides.iter().enumerate() {
        for y in [st.fpa_pdp_deg, st.fpa_traj_deg].into_iter().flatten() {
            all.push(y);
            if exc[k].is_none() {
                used.push(y);
            }
        }
        if let (None, Some(o)) = (&exc[k], opt[k]) {
            used.push(o);
            all.push(o);
        }
    }
    let span = |v: &[f64]| v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &y| (a.min(y), b.max(y)));
    let (u0, u1) = span(&used);
    let (a0, a1) = span(&all);
    assert!(a1 - a0 > 1.5 * (u1 - u0), "the trial has outliers: used {u0:.1}…{u1:.1}°, all {a0:.1}…{a1:.1}°");
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    view(&mut h, View::Steps);
    let y_range = |t: &PlotTransform| (t.bounds().min()[1], t.bounds().max()[1]);
    let check_used = |h: &Harness<'_, Workbench>| {
        let (lo, hi) = y_range(&steps_plot(h, false, true));
        assert!(lo <= u0 && hi >= u1, "used points {u0:.1}…{u1:.1}° inside {lo:.1}…{hi:.1}°");
        assert!(hi - lo < 1.3 * (u1 - u0) + 2.0, "fitted to the used points: {lo:.1}…{hi:.1}°");
        assert!(lo > a0 || hi < a1, "an outlier lies outside");
    };
    check_used(&h);
    h.get_by_label("all strides").click();
    guicommon::settle(&mut h);
    let (lo, hi) = y_range(&steps_plot(&h, false, false));
    assert!(lo <= a0 && hi >= a1, "every point {a0:.1}…{a1:.1}° inside {lo:.1}…{hi:.1}°");
    h.get_by_label("used strides").click();
    guicommon::settle(&mut h);
    check_used(&h);
}

/// Every point of `lines` projected by the 3D view's camera lies inside the view.
fn all_inside(app: &Workbench, lines: &[Vec<nalgebra::Point3<f64>>]) -> Result<(), String> {
    let rect = app.view3d.viewport.ok_or("the 3D view was not drawn")?;
    let m = app.view3d.camera.clip_from_world((rect.width() / rect.height()) as f64);
    for p in lines.iter().flatten() {
        match traj3d::project(&m, rect, p) {
            Some(q) if rect.expand(1.0).contains(q) => {}
            q => return Err(format!("{p:?} drawn at {q:?}, outside {rect:?}")),
        }
    }
    Ok(())
}

/// Item 11: on the gaitmap walk (2 × 20 m), "chained in L" and "top" refit the camera so the whole path is
/// in view, and the metre scale's bar is as long, for its label, as the drawing's own scale: two points of
/// the path a known distance apart are that many bar lengths apart on screen.
#[test]
fn the_3d_view_refits_on_chained_and_top_and_its_metre_scale_matches_the_drawing() {
    let mut app = Workbench::new(Persisted::default());
    app.open(load::Request::Path(repo("tests/data/gaitmap/left")));
    app.wait_for_background();
    let e = app.core.state.results.estimate.clone().unwrap();
    let chained = traj3d::stride_polylines(&e, Frame3d::Chained, 10_000);
    let (lo, hi) = traj3d::bounds(&chained).unwrap();
    assert!((hi - lo).xy().amax() > 10.0, "the chained path spans {:.1} m", (hi - lo).xy().amax());
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    view(&mut h, View::Trajectories);
    // Fitted to the strides in F, the chained path does not fit (the case a missing refit leaves).
    assert!(all_inside(h.state(), &chained).is_err());
    h.get_by_label("chained in L").click();
    guicommon::settle(&mut h);
    assert_eq!(h.state().view3d.camera.frame, Frame3d::Chained);
    all_inside(h.state(), &chained).unwrap();
    // Zoom in (as a user would, scrolling), then "top" fits it again, looking down.
    let c = h.state().view3d.viewport.unwrap().center();
    h.hover_at(c);
    for _ in 0..5 {
        h.event(egui::Event::MouseWheel {
            unit: egui::MouseWheelUnit::Point,
            delta: egui::vec2(0.0, 200.0),
            phase: egui::TouchPhase::Move,
            source: egui::MouseWheelSource::Unknown,
            modifiers: egui::Modifiers::NONE,
        });
        h.run();
    }
    assert!(all_inside(h.state(), &chained).is_err(), "zoomed in, the path runs off the view");
    h.get_by_label("top").click();
    guicommon::settle(&mut h);
    let cam = h.state().view3d.camera;
    assert!(cam.pitch_rad > 1.5, "looking down: pitch {:.3} rad", cam.pitch_rad);
    all_inside(h.state(), &chained).unwrap();

    // The metre scale: its label ("2 m (at the view centre)") and its bar, the horizontal line ending 6 px
    // left of the label.
    let sh = shapes(&h);
    let label = sh
        .iter()
        .find_map(|s| match s {
            Shape::Text(t)
                if t.galley.text().ends_with(" m (at the view centre)")
                    || t.galley.text().ends_with(" cm (at the view centre)") =>
            {
                Some(t.clone())
            }
            _ => None,
        })
        .expect("a metre scale");
    let text = label.galley.text().to_string();
    let len_m: f64 = match text.split_whitespace().take(2).collect::<Vec<_>>()[..] {
        [v, "m"] => v.parse().unwrap(),
        [v, "cm"] => v.parse::<f64>().unwrap() / 100.0,
        _ => panic!("scale label `{text}`"),
    };
    let end = Pos2::new(label.pos.x - 6.0, label.pos.y + label.galley.size().y / 2.0);
    let bar = sh
        .iter()
        .find_map(|s| match s {
            Shape::LineSegment { points: [a, b], .. }
                if (a.y - b.y).abs() < 0.01 && (b.x - a.x) > 10.0 && b.distance(end) < 1.5 =>
            {
                Some(b.x - a.x)
            }
            _ => None,
        })
        .unwrap_or_else(|| panic!("no bar ending at {end:?} for `{text}`"));
    // The drawing's scale: the path's first and last ground points, their distance in L and on screen.
    let rect = h.state().view3d.viewport.unwrap();
    let m = cam.clip_from_world((rect.width() / rect.height()) as f64);
    // (The walk comes back to its start: the point farthest from the first.)
    let p = chained[0][0];
    let q = *chained.iter().flatten().max_by(|a, b| (*a - p).xy().norm().total_cmp(&(*b - p).xy().norm())).unwrap();
    let d_m = (q - p).xy().norm();
    assert!(d_m > 10.0, "the points farthest apart are {d_m:.2} m apart");
    let d_px = traj3d::project(&m, rect, &p).unwrap().distance(traj3d::project(&m, rect, &q).unwrap()) as f64;
    let px_per_m = bar as f64 / len_m;
    assert!(
        (px_per_m / (d_px / d_m) - 1.0).abs() < 0.05,
        "bar {bar:.1} px for {len_m} m = {px_per_m:.2} px/m; the path: {d_px:.1} px for {d_m:.2} m"
    );
    assert!((50.0..=300.0).contains(&bar), "bar {bar:.1} px");
}

/// Item 13: every Signals panel lists its legend in the same order (signal, threshold, selected stride,
/// cursor), as the items are added, not alphabetically ("|a|" sorted after "threshold").
#[test]
fn the_signals_panels_legends_are_in_one_order() {
    let app = p01("NW");
    let mut h = guicommon::harness(app);
    guicommon::settle(&mut h);
    view(&mut h, View::Signals);
    h.state_mut().send(Command::Select(Some(3)));
    let t = fpalab::gui::state::selected_stride(&h.state().core.state).unwrap().t_start_s;
    h.state_mut().send(Command::SetCursor(Some(t)));
    guicommon::settle(&mut h);
    let names = ["|a|", "local variance", "|ω|", "threshold", "selected stride", "cursor"];
    let mut entries: Vec<(f32, f32, String)> = h
        .query_all_by_role(egui::accesskit::Role::CheckBox)
        .filter_map(|n| {
            let l = n.accesskit_node().label()?;
            names.contains(&l.as_str()).then(|| (n.rect().center().y, n.rect().left(), l))
        })
        .collect();
    entries.sort_by(|a, b| a.0.total_cmp(&b.0));
    // One legend per panel: entries closer than 40 px vertically belong to the same one.
    let mut panels: Vec<Vec<String>> = Vec::new();
    let mut last_y = f32::NEG_INFINITY;
    for (y, _, l) in entries {
        if y - last_y > 40.0 || panels.is_empty() {
            panels.push(Vec::new());
        }
        panels.last_mut().unwrap().push(l);
        last_y = y;
    }
    let want = |signal: &str| vec![signal.to_string(), "threshold".into(), "selected stride".into(), "cursor".into()];
    assert_eq!(panels, vec![want("|a|"), want("local variance"), want("|ω|")]);
}

/// Item 12: in the all-views grid at 1100 × 700 the rotated y-axis labels do not overlap one another
/// (a label longer than its plot is high ran into the neighbouring plot's), and each stays within the
/// height of the plots beside it: no two rotated labels' drawn rectangles intersect.
#[test]
fn at_1100_by_700_no_rotated_axis_label_overlaps_another() {
    let mut h = guicommon::harness_sized(p01("NW"), 1100.0, 700.0);
    guicommon::settle(&mut h);
    h.state_mut().send(Command::SetDashboard(true));
    guicommon::settle(&mut h);
    let labels: Vec<(String, egui::Rect)> = shapes(&h)
        .into_iter()
        .filter_map(|s| match s {
            Shape::Text(t) if t.angle != 0.0 && !t.galley.is_empty() => {
                Some((t.galley.text().to_string(), t.visual_bounding_rect()))
            }
            _ => None,
        })
        .collect();
    // Signals (3), per-step (2), inspector (3), drift (1): at least eight rotated labels.
    assert!(labels.len() >= 8, "{} rotated labels: {labels:?}", labels.len());
    for (i, (a, ra)) in labels.iter().enumerate() {
        assert!(ra.top() >= 0.0 && ra.bottom() <= 700.0, "`{a}` at {ra:?} runs off the window");
        for (b, rb) in &labels[i + 1..] {
            let overlap = ra.intersect(*rb);
            assert!(!(overlap.width() > 0.5 && overlap.height() > 0.5), "`{a}` at {ra:?} overlaps `{b}` at {rb:?}");
        }
    }
}

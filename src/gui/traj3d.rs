//! 3D foot trajectories drawn with egui's painter and a nalgebra view-projection: orbit (drag), pan
//! (right/middle drag), zoom (scroll), ground grid, axes, selected stride highlighted, preset views.

use super::state::{AppState, Command};
pub use crate::workbench::figure::{stride_polylines, Frame3d};
use egui::{Color32, Pos2, Stroke};
use nalgebra::{Matrix4, Point3, Vector3};

/// An orbit camera around `target`, angles in radians, distance in metres.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Camera {
    pub yaw_rad: f64,
    pub pitch_rad: f64,
    pub distance_m: f64,
    pub target: [f64; 3],
    pub frame: Frame3d,
}

impl Default for Camera {
    fn default() -> Self {
        Camera { yaw_rad: -0.9, pitch_rad: 0.5, distance_m: 3.0, target: [0.6, 0.0, 0.0], frame: Frame3d::FootFlat }
    }
}

impl Camera {
    /// Looking straight down (the FPA plane).
    pub fn top() -> Self {
        Camera { yaw_rad: std::f64::consts::PI, pitch_rad: 1.5607, ..Default::default() }
    }
    /// Looking along −y (sagittal plane: foot lift).
    pub fn side() -> Self {
        Camera { yaw_rad: -std::f64::consts::FRAC_PI_2, pitch_rad: 0.0, ..Default::default() }
    }
    /// Looking along +x (frontal plane).
    pub fn front() -> Self {
        Camera { yaw_rad: std::f64::consts::PI, pitch_rad: 0.0, ..Default::default() }
    }

    /// Camera position, world metres.
    pub fn eye(&self) -> Point3<f64> {
        let (cy, sy) = (self.yaw_rad.cos(), self.yaw_rad.sin());
        let (cp, sp) = (self.pitch_rad.cos(), self.pitch_rad.sin());
        let t = Point3::from(self.target);
        t + Vector3::new(cp * cy, cp * sy, sp) * self.distance_m
    }

    /// `clip_from_world`: perspective (45° vertical) times look-at, for a viewport of `aspect` = w/h.
    pub fn clip_from_world(&self, aspect: f64) -> Matrix4<f64> {
        let up = if self.pitch_rad.abs() > 1.55 {
            Vector3::new(-self.yaw_rad.cos(), -self.yaw_rad.sin(), 0.0)
        } else {
            Vector3::z()
        };
        let view = Matrix4::look_at_rh(&self.eye(), &Point3::from(self.target), &up);
        let proj = Matrix4::new_perspective(aspect.max(1e-3), 45f64.to_radians(), 0.01, 1000.0);
        proj * view
    }

    /// Orbit by a pointer drag of `(dx, dy)` pixels.
    pub fn orbit(&mut self, dx: f32, dy: f32) {
        self.yaw_rad -= dx as f64 * 0.01;
        self.pitch_rad = (self.pitch_rad + dy as f64 * 0.01).clamp(-1.5607, 1.5607);
    }

    /// Pan the target by a drag of `(dx, dy)` pixels in a viewport `height_px` high.
    pub fn pan(&mut self, dx: f32, dy: f32, height_px: f32) {
        let scale = self.distance_m * 0.8 / height_px.max(1.0) as f64;
        let (cy, sy) = (self.yaw_rad.cos(), self.yaw_rad.sin());
        let right = Vector3::new(-sy, cy, 0.0);
        let fwd = Vector3::new(-cy, -sy, 0.0);
        let up = if self.pitch_rad.abs() > 1.2 { fwd } else { Vector3::z() };
        let d = right * (-dx as f64 * scale) + up * (dy as f64 * scale);
        for i in 0..3 {
            self.target[i] += d[i];
        }
    }

    /// Aim at the box `lo`–`hi` (world metres) and move back until it fits a viewport of `aspect` = w/h,
    /// keeping the viewing direction. The 45° vertical field of view of [`Camera::clip_from_world`] sees a
    /// sphere of radius r whole from r / sin(22.5°); narrower viewports use the horizontal field of view.
    pub fn fit(&mut self, lo: Point3<f64>, hi: Point3<f64>, aspect: f64) {
        let c = nalgebra::center(&lo, &hi);
        let r = ((hi - lo).norm() * 0.5).max(0.05);
        let half_v = 22.5f64.to_radians();
        let half_h = (half_v.tan() * aspect.max(1e-3)).atan();
        let half = half_v.min(half_h);
        self.target = [c.x, c.y, c.z];
        self.distance_m = (r / half.sin() * 1.05).clamp(0.05, 500.0);
    }

    /// Zoom by `factor` (> 1 moves closer).
    pub fn zoom(&mut self, factor: f64) {
        self.distance_m = (self.distance_m / factor.max(1e-3)).clamp(0.05, 500.0);
    }
}

/// Project a world point into `rect`; `None` behind the camera.
pub fn project(m: &Matrix4<f64>, rect: egui::Rect, p: &Point3<f64>) -> Option<Pos2> {
    let c = m * p.to_homogeneous();
    if c.w <= 1e-6 {
        return None;
    }
    let (x, y) = (c.x / c.w, c.y / c.w);
    Some(Pos2::new(
        rect.center().x + (x as f32) * rect.width() * 0.5,
        rect.center().y - (y as f32) * rect.height() * 0.5,
    ))
}

/// The box holding every point of `lines`, world metres (`None` when there is none).
pub fn bounds(lines: &[Vec<Point3<f64>>]) -> Option<(Point3<f64>, Point3<f64>)> {
    let mut it = lines.iter().flatten();
    let first = *it.next()?;
    Some(it.fold((first, first), |(lo, hi), p| (lo.inf(p), hi.sup(p))))
}

/// A length for the scale bar: the 1-2-5 step (0.01 m … 500 m) whose bar is closest to `target_px`,
/// given `px_per_m`. Returns (metres, pixels).
pub fn scale_bar(px_per_m: f64, target_px: f64) -> Option<(f64, f64)> {
    if !(px_per_m.is_finite() && px_per_m > 0.0) {
        return None;
    }
    let steps = (-2..=2).flat_map(|e| [1.0, 2.0, 5.0].map(|m| m * 10f64.powi(e)));
    steps.map(|m| (m, m * px_per_m)).min_by(|a, b| (a.1 - target_px).abs().total_cmp(&(b.1 - target_px).abs()))
}

/// Persistent state of the 3D view (kept by the app between frames).
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct View3d {
    pub camera: Camera,
    /// Draw only the selected stride and its neighbours.
    pub only_near_selected: bool,
    /// Fit the camera to the strides on the next frame (a new frame or preset was chosen).
    #[serde(skip)]
    pub refit: bool,
    /// What the camera was last fitted to (trial label and frame): another trial fits it again.
    #[serde(skip)]
    pub fitted_for: Option<String>,
    /// Where the view was drawn in the last frame, screen points (what the camera projects into).
    #[serde(skip)]
    pub viewport: Option<egui::Rect>,
}

/// The 3D view.
pub fn traj3d_ui(ui: &mut egui::Ui, s: &AppState, v: &mut View3d, out: &mut Vec<Command>) {
    let Some(e) = s.results.estimate.clone() else { return super::views::empty_ui(ui, s) };
    ui.horizontal_wrapped(|ui| {
        let before = v.camera.frame;
        ui.selectable_value(&mut v.camera.frame, Frame3d::FootFlat, "foot-flat frame F")
            .on_hover_text("every stride from the origin");
        ui.selectable_value(&mut v.camera.frame, Frame3d::Chained, "chained in L")
            .on_hover_text("strides joined end to end by heading");
        v.refit |= v.camera.frame != before;
        ui.separator();
        let frame = v.camera.frame;
        for (name, cam) in [
            ("top", Camera::top()),
            ("side", Camera::side()),
            ("front", Camera::front()),
            ("perspective", Camera::default()),
        ] {
            if ui.button(name).on_hover_text("look from here, fitted to the strides").clicked() {
                v.camera = Camera { frame, ..cam };
                v.refit = true;
            }
        }
        if ui.button("fit").on_hover_text("aim at the strides and zoom so that all of them are visible").clicked() {
            v.refit = true;
        }
        ui.separator();
        ui.checkbox(&mut v.only_near_selected, "only near the selected stride");
        if ui.available_width() > 250.0 {
            ui.weak("drag: orbit · right-drag: pan · scroll: zoom");
        }
    });
    let size = ui.available_size();
    let (resp, painter) = ui.allocate_painter(size, egui::Sense::click_and_drag());
    let rect = resp.rect;
    v.viewport = Some(rect);
    painter.rect_filled(rect, 0.0, ui.visuals().extreme_bg_color);
    if resp.dragged_by(egui::PointerButton::Primary) {
        let d = resp.drag_delta();
        v.camera.orbit(d.x, d.y);
    }
    if resp.dragged_by(egui::PointerButton::Secondary) || resp.dragged_by(egui::PointerButton::Middle) {
        let d = resp.drag_delta();
        v.camera.pan(d.x, d.y, rect.height());
    }
    if resp.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            v.camera.zoom((scroll as f64 * 0.003).exp());
        }
    }
    let aspect = (rect.width() / rect.height().max(1.0)) as f64;
    let lines = stride_polylines(&e, v.camera.frame, 10_000);
    let bbox = bounds(&lines);
    let what = format!("{} {:?}", s.dataset.as_ref().map_or("", |d| d.label.as_str()), v.camera.frame);
    if v.fitted_for.as_deref() != Some(what.as_str()) {
        v.fitted_for = Some(what);
        v.refit = true;
    }
    if std::mem::take(&mut v.refit) {
        if let Some((lo, hi)) = bbox {
            v.camera.fit(lo, hi, aspect);
        }
    }
    let m = v.camera.clip_from_world(aspect);
    let seg = |a: Point3<f64>, b: Point3<f64>, stroke: Stroke| {
        if let (Some(pa), Some(pb)) = (project(&m, rect, &a), project(&m, rect, &b)) {
            painter.line_segment([pa, pb], stroke);
        }
    };
    // Ground grid over the strides' extent (0.25 m cells in F, 1 m chained, at most ~80 lines a side) and axes.
    let cell = if v.camera.frame == Frame3d::Chained { 1.0 } else { 0.25 };
    let (lo, hi) = bbox.unwrap_or((Point3::new(-1.0, -1.0, 0.0), Point3::new(1.0, 1.0, 0.0)));
    let cell = cell * ((hi - lo).xy().amax() / cell / 80.0).ceil().max(1.0);
    let (gx0, gx1) = (((lo.x / cell).floor() - 1.0) * cell, ((hi.x / cell).ceil() + 1.0) * cell);
    let (gy0, gy1) = (((lo.y / cell).floor() - 1.0) * cell, ((hi.y / cell).ceil() + 1.0) * cell);
    let grid = Stroke::new(1.0, ui.visuals().weak_text_color().gamma_multiply(0.35));
    let mut x = gx0;
    while x <= gx1 + 1e-9 {
        seg(Point3::new(x, gy0, 0.0), Point3::new(x, gy1, 0.0), grid);
        x += cell;
    }
    let mut y = gy0;
    while y <= gy1 + 1e-9 {
        seg(Point3::new(gx0, y, 0.0), Point3::new(gx1, y, 0.0), grid);
        y += cell;
    }
    let axis_len = cell * 2.0;
    for (dir, col, name) in [
        (Vector3::x(), Color32::from_rgb(220, 50, 50), "x"),
        (Vector3::y(), Color32::from_rgb(50, 180, 50), "y"),
        (Vector3::z(), Color32::from_rgb(60, 90, 230), "z"),
    ] {
        let end = Point3::origin() + dir * axis_len;
        seg(Point3::origin(), end, Stroke::new(2.5, col));
        if let Some(p) = project(&m, rect, &end) {
            painter.text(p, egui::Align2::LEFT_BOTTOM, name, egui::FontId::proportional(14.0), col);
        }
    }
    let sel = s.selected;
    let normal = Stroke::new(1.0, super::views::PDP.gamma_multiply(0.6));
    let highlight = Stroke::new(3.0, Color32::from_rgb(200, 40, 200));
    for (k, line) in lines.iter().enumerate() {
        if v.only_near_selected && sel.is_some_and(|s| k.abs_diff(s) > 2) {
            continue;
        }
        let stroke = if Some(k) == sel { continue } else { normal };
        let pts: Vec<Pos2> = line.iter().filter_map(|p| project(&m, rect, p)).collect();
        painter.add(egui::Shape::line(pts, stroke));
    }
    if let Some(line) = sel.and_then(|k| lines.get(k)) {
        let pts: Vec<Pos2> = line.iter().filter_map(|p| project(&m, rect, p)).collect();
        painter.add(egui::Shape::line(pts, highlight));
    }
    painter.text(
        rect.left_top() + egui::vec2(8.0, 8.0),
        egui::Align2::LEFT_TOP,
        format!("{} strides{}", lines.len(), sel.map_or(String::new(), |k| format!(" · stride {k} highlighted"))),
        egui::FontId::proportional(13.0),
        ui.visuals().text_color(),
    );
    // Metre scale at the camera's target depth: how many pixels one metre across the view covers there.
    let target = Point3::from(v.camera.target);
    let eye = v.camera.eye();
    let right = (target - eye).cross(&Vector3::z());
    let right = if right.norm() > 1e-9 { right.normalize() } else { Vector3::y() };
    if let (Some(a), Some(b)) = (project(&m, rect, &target), project(&m, rect, &(target + right))) {
        if let Some((len_m, len_px)) = scale_bar(a.distance(b) as f64, 120.0) {
            let y = rect.bottom() - 14.0;
            let x0 = rect.left() + 12.0;
            let x1 = x0 + len_px as f32;
            let col = ui.visuals().text_color();
            painter.line_segment([Pos2::new(x0, y), Pos2::new(x1, y)], Stroke::new(2.0, col));
            for xe in [x0, x1] {
                painter.line_segment([Pos2::new(xe, y - 4.0), Pos2::new(xe, y + 4.0)], Stroke::new(2.0, col));
            }
            let text = if len_m >= 1.0 { format!("{len_m} m") } else { format!("{:.0} cm", len_m * 100.0) };
            // Where the label would not fit beside the bar (an all-views cell), the length alone.
            let room = rect.right() - (x1 + 6.0);
            let text = if room > 160.0 { format!("{text} (at the view centre)") } else { text };
            painter.text(
                Pos2::new(x1 + 6.0, y),
                egui::Align2::LEFT_CENTER,
                text,
                egui::FontId::proportional(12.0),
                col,
            );
        }
    }
    if resp.clicked() {
        // Pick the stride whose end point projects nearest to the click.
        if let Some(pos) = resp.interact_pointer_pos() {
            let best = lines
                .iter()
                .enumerate()
                .filter_map(|(k, l)| l.last().and_then(|p| project(&m, rect, p)).map(|q| (k, q.distance(pos))))
                .min_by(|a, b| a.1.total_cmp(&b.1));
            if let Some((k, d)) = best {
                if d < 20.0 {
                    out.push(Command::Select(Some(k)));
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn top_view_maps_x_up_and_target_to_centre() {
        let cam = Camera::top();
        let rect = egui::Rect::from_min_size(Pos2::ZERO, egui::vec2(400.0, 400.0));
        let m = cam.clip_from_world(1.0);
        let c = project(&m, rect, &Point3::from(cam.target)).unwrap();
        assert!((c - rect.center()).length() < 1.0, "{c:?}");
        // +x (forward) points up the screen in the top view, +y (left) to the left.
        let ahead = project(&m, rect, &(Point3::from(cam.target) + Vector3::x() * 0.5)).unwrap();
        assert!(ahead.y < c.y - 10.0 && (ahead.x - c.x).abs() < 1.0, "{ahead:?}");
        let left = project(&m, rect, &(Point3::from(cam.target) + Vector3::y() * 0.5)).unwrap();
        assert!(left.x < c.x - 10.0, "{left:?}");
    }

    #[test]
    fn fit_shows_the_whole_box_and_scale_bar_picks_a_round_length() {
        // A 20 m walk (the gaitmap path chained in L): after the fit every corner projects inside the view.
        let (lo, hi) = (Point3::new(-0.5, -2.0, 0.0), Point3::new(20.0, 3.0, 0.2));
        for cam0 in [Camera::top(), Camera::side(), Camera::front(), Camera::default()] {
            for aspect in [0.5, 1.0, 2.5] {
                let mut cam = cam0;
                cam.fit(lo, hi, aspect);
                let rect = egui::Rect::from_min_size(Pos2::ZERO, egui::vec2(400.0 * aspect as f32, 400.0));
                let m = cam.clip_from_world(aspect);
                for c in 0..8 {
                    let p = Point3::new(
                        if c & 1 == 0 { lo.x } else { hi.x },
                        if c & 2 == 0 { lo.y } else { hi.y },
                        if c & 4 == 0 { lo.z } else { hi.z },
                    );
                    let q = project(&m, rect, &p).expect("in front of the camera");
                    assert!(rect.expand(0.5).contains(q), "{cam0:?} aspect {aspect}: {p:?} at {q:?}");
                }
            }
        }
        assert_eq!(scale_bar(100.0, 120.0), Some((1.0, 100.0)));
        assert_eq!(scale_bar(10.0, 120.0), Some((10.0, 100.0)));
        assert_eq!(scale_bar(0.0, 120.0), None);
        let lines =
            vec![vec![Point3::new(1.0, -1.0, 0.0), Point3::new(3.0, 2.0, 0.5)], vec![Point3::new(-1.0, 0.0, 0.0)]];
        assert_eq!(bounds(&lines), Some((Point3::new(-1.0, -1.0, 0.0), Point3::new(3.0, 2.0, 0.5))));
    }

    #[test]
    fn behind_camera_is_not_drawn_and_zoom_clamps() {
        let mut cam = Camera::default();
        let m = cam.clip_from_world(1.0);
        let rect = egui::Rect::from_min_size(Pos2::ZERO, egui::vec2(100.0, 100.0));
        let behind = cam.eye() + (cam.eye() - Point3::from(cam.target)) * 2.0;
        assert!(project(&m, rect, &behind).is_none());
        cam.zoom(1e9);
        assert!(cam.distance_m >= 0.05);
    }
}

//! One grasp drawn so a person can judge it: the object's wireframe, the hand's links
//! (capsules as strokes of their width), joints, palm, the fingertip contacts with their
//! normals and friction cones, and the contact polygon, in orthographic views (front: x-z,
//! side: y-z, top: x-y, world frame) or an isometric 3-D view; and the paper's snapshot
//! figures (the best grasp at chosen iterations, side by side).

use super::{color, e, DrawResult, Figure};
use crate::db::GraspRecord;
use crate::error::Result;
use crate::hand::{Geometry, Hand};
use crate::math::{from_glam, Vec3};
use crate::object::{Object, Shape};
use plotters::coord::Shift;
use plotters::prelude::*;

/// A view direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum View {
    /// x right, z up (looking along +y).
    Front,
    /// y right, z up (looking along -x).
    Side,
    /// x right, y up (looking down -z).
    Top,
    /// A 3-D view from a chosen azimuth (about world z, from +x) and elevation (degrees);
    /// `iso` is azimuth 45, elevation 30.
    Orbit {
        /// Azimuth (deg).
        azimuth_deg: f64,
        /// Elevation (deg).
        elevation_deg: f64,
    },
}

impl View {
    /// Parse `front`, `side`, `top`, `iso`, or `3d:AZIMUTH:ELEVATION` (degrees).
    ///
    /// ```
    /// use graspswarm::plot::View;
    /// assert_eq!(View::parse("3d:120:-15"), Some(View::Orbit { azimuth_deg: 120.0, elevation_deg: -15.0 }));
    /// assert_eq!(View::parse("3d:1:95"), None);
    /// ```
    pub fn parse(s: &str) -> Option<View> {
        Some(match s {
            "front" => View::Front,
            "side" => View::Side,
            "top" => View::Top,
            "iso" | "3d" => View::Orbit {
                azimuth_deg: 45.0,
                elevation_deg: 30.0,
            },
            other => {
                let rest = other.strip_prefix("3d:")?;
                let (a, e) = rest.split_once(':')?;
                let (a, e): (f64, f64) = (a.trim().parse().ok()?, e.trim().parse().ok()?);
                if !a.is_finite() || !e.is_finite() || e.abs() > 90.0 {
                    return None;
                }
                View::Orbit {
                    azimuth_deg: a,
                    elevation_deg: e,
                }
            }
        })
    }

    fn name(self) -> String {
        match self {
            View::Front => "front (x right, z up)".into(),
            View::Side => "side (y right, z up)".into(),
            View::Top => "top (x right, y up)".into(),
            View::Orbit {
                azimuth_deg,
                elevation_deg,
            } => format!("3-D (azimuth {azimuth_deg}, elevation {elevation_deg})"),
        }
    }

    /// Project a world point (m) to (right, up) in the view plane, and a depth (larger is
    /// nearer the viewer).
    pub fn project(self, p: &Vec3) -> (f64, f64, f64) {
        match self {
            View::Front => (p.x, p.z, -p.y),
            View::Side => (p.y, p.z, p.x),
            View::Top => (p.x, p.y, p.z),
            View::Orbit {
                azimuth_deg,
                elevation_deg,
            } => {
                let (a, el) = (azimuth_deg.to_radians(), elevation_deg.to_radians());
                let right = Vec3::new(-a.sin(), a.cos(), 0.0);
                let toward = Vec3::new(a.cos() * el.cos(), a.sin() * el.cos(), el.sin());
                let up = toward.cross(&right);
                (p.dot(&right), p.dot(&up), p.dot(&toward))
            }
        }
    }
}

/// A contact to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct DrawnContact {
    /// Point (world).
    pub point: Vec3,
    /// Normal into the object.
    pub normal: Vec3,
    /// Friction coefficient.
    pub mu: f64,
    /// Finger name.
    pub finger: String,
}

/// Everything drawn for one grasp, in world coordinates.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GraspPanel {
    /// Caption under the panel (metric values).
    pub caption: String,
    /// Object wireframe segments.
    pub object: Vec<[Vec3; 2]>,
    /// Link capsules: ends and radius.
    pub links: Vec<(Vec3, Vec3, f64)>,
    /// Palm outline segments.
    pub palm: Vec<[Vec3; 2]>,
    /// Joint origins.
    pub joints: Vec<Vec3>,
    /// Contacts.
    pub contacts: Vec<DrawnContact>,
}

fn circle(c: Vec3, u: Vec3, v: Vec3, r: f64, n: usize, out: &mut Vec<[Vec3; 2]>) {
    let p = |k: usize| {
        let t = std::f64::consts::TAU * k as f64 / n as f64;
        c + u * (r * t.cos()) + v * (r * t.sin())
    };
    for k in 0..n {
        out.push([p(k), p(k + 1)]);
    }
}

/// Wireframe segments of an object (world).
pub fn object_wireframe(object: &Object) -> Vec<[Vec3; 2]> {
    let mut s: Vec<[Vec3; 2]> = Vec::new();
    let (x, y, z) = (Vec3::x(), Vec3::y(), Vec3::z());
    let rings = |s: &mut Vec<[Vec3; 2]>, h: f64, radius: &dyn Fn(f64) -> f64| {
        for k in 0..=6 {
            let zk = -h + 2.0 * h * k as f64 / 6.0;
            circle(z * zk, x, y, radius(zk), 36, s);
        }
        for m in 0..12 {
            let t = std::f64::consts::TAU * m as f64 / 12.0;
            let d = x * t.cos() + y * t.sin();
            for k in 0..12 {
                let (z0, z1) = (
                    -h + 2.0 * h * k as f64 / 12.0,
                    -h + 2.0 * h * (k + 1) as f64 / 12.0,
                );
                s.push([d * radius(z0) + z * z0, d * radius(z1) + z * z1]);
            }
        }
    };
    match object.shape() {
        Shape::Sphere { radius } => {
            for k in 1..8 {
                let lat = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * k as f64 / 8.0;
                circle(
                    z * (radius * lat.sin()),
                    x,
                    y,
                    radius * lat.cos(),
                    36,
                    &mut s,
                );
            }
            for m in 0..6 {
                let t = std::f64::consts::PI * m as f64 / 6.0;
                circle(
                    Vec3::zeros(),
                    x * t.cos() + y * t.sin(),
                    z,
                    *radius,
                    36,
                    &mut s,
                );
            }
        }
        Shape::Cuboid { half_extents: h } => {
            for a in [-1.0, 1.0] {
                for b in [-1.0, 1.0] {
                    s.push([
                        Vec3::new(-h.x, a * h.y, b * h.z),
                        Vec3::new(h.x, a * h.y, b * h.z),
                    ]);
                    s.push([
                        Vec3::new(a * h.x, -h.y, b * h.z),
                        Vec3::new(a * h.x, h.y, b * h.z),
                    ]);
                    s.push([
                        Vec3::new(a * h.x, b * h.y, -h.z),
                        Vec3::new(a * h.x, b * h.y, h.z),
                    ]);
                }
            }
        }
        Shape::Cylinder {
            radius,
            half_height,
        } => rings(&mut s, *half_height, &|_| *radius),
        Shape::Barrel {
            end_radius,
            mid_radius,
            half_height,
        } => {
            let (re, rm, h) = (*end_radius, *mid_radius, *half_height);
            rings(&mut s, h, &|zk| rm - (rm - re) * (zk / h).powi(2));
        }
        Shape::Mesh(m) => {
            let tm = m.trimesh();
            let v = tm.vertices();
            let tris = tm.indices();
            let stride = tris.len().div_ceil(20_000).max(1);
            for t in tris.iter().step_by(stride) {
                for (a, b) in [(0, 1), (1, 2), (2, 0)] {
                    if t[a] < t[b] {
                        s.push([from_glam(v[t[a] as usize]), from_glam(v[t[b] as usize])]);
                    }
                }
            }
        }
    }
    let pose = object.pose();
    s.iter()
        .map(|[a, b]| {
            [
                pose * nalgebra::Point3::from(*a),
                pose * nalgebra::Point3::from(*b),
            ]
        })
        .map(|[a, b]| [a.coords, b.coords])
        .collect()
}

impl GraspPanel {
    /// Build the panel of a stored grasp: the hand posed by forward kinematics, the object
    /// (if it can be rebuilt), the contacts of the record.
    pub fn from_record(
        hand: &Hand,
        object: Option<&Object>,
        g: &GraspRecord,
        caption: String,
    ) -> Result<GraspPanel> {
        let mut p = GraspPanel {
            caption,
            object: object.map(object_wireframe).unwrap_or_default(),
            ..Default::default()
        };
        let mut frames = hand.new_frames();
        let mut dofs = g.dofs.clone();
        if dofs.len() != hand.dof_count() {
            return Err(crate::Error::ConfigLength {
                hand: hand.name().into(),
                expected: hand.dof_count(),
                got: dofs.len(),
            });
        }
        hand.clamp_dofs(&mut dofs);
        hand.forward_unchecked(&dofs, &g.wrist.to_iso(), &mut frames);
        let pt = |iso: &crate::math::Iso3, v: &Vec3| (iso * nalgebra::Point3::from(*v)).coords;
        let add_geometry = |p: &mut GraspPanel, iso: &crate::math::Iso3, geo: &Geometry| match geo {
            Geometry::Capsule { a, b, radius } => p.links.push((pt(iso, a), pt(iso, b), *radius)),
            Geometry::Sphere { center, radius } => {
                let c = pt(iso, center);
                p.links.push((c, c, *radius));
            }
            Geometry::Box {
                pose,
                half_extents: h,
            } => {
                let iso = iso * pose;
                for a in [-1.0, 1.0] {
                    for b in [-1.0, 1.0] {
                        for (u, v) in [
                            (
                                Vec3::new(-h.x, a * h.y, b * h.z),
                                Vec3::new(h.x, a * h.y, b * h.z),
                            ),
                            (
                                Vec3::new(a * h.x, -h.y, b * h.z),
                                Vec3::new(a * h.x, h.y, b * h.z),
                            ),
                            (
                                Vec3::new(a * h.x, b * h.y, -h.z),
                                Vec3::new(a * h.x, b * h.y, h.z),
                            ),
                        ] {
                            p.palm.push([pt(&iso, &u), pt(&iso, &v)]);
                        }
                    }
                }
            }
        };
        for geo in hand.palm_geometry() {
            add_geometry(&mut p, frames.palm(), geo);
        }
        for (joint, link) in hand.joints().zip(frames.links()) {
            for geo in &joint.geometry {
                add_geometry(&mut p, link, geo);
            }
        }
        p.joints = hand
            .joint_axes(&frames)
            .into_iter()
            .map(|(_, o)| o)
            .collect();
        for (k, c) in g.quality_input.contacts.iter().enumerate() {
            p.contacts.push(DrawnContact {
                point: Vec3::from(c.point),
                normal: Vec3::from(c.normal),
                mu: c.mu,
                finger: g.fingers.get(k).cloned().unwrap_or_default(),
            });
        }
        Ok(p)
    }

    fn extent(&self, view: View) -> ((f64, f64), (f64, f64)) {
        let mut pts: Vec<(f64, f64)> = Vec::new();
        for [a, b] in self.object.iter().chain(&self.palm) {
            for q in [a, b] {
                let (x, y, _) = view.project(q);
                pts.push((x, y));
            }
        }
        for (a, b, r) in &self.links {
            for q in [a, b] {
                let (x, y, _) = view.project(q);
                pts.push((x - r, y - r));
                pts.push((x + r, y + r));
            }
        }
        let (x0, x1) = super::range(pts.iter().map(|p| p.0));
        let (y0, y1) = super::range(pts.iter().map(|p| p.1));
        ((x0, x1), (y0, y1))
    }

    /// Draw in one view, at `scale` pixels per metre, centred on `center` (view coordinates).
    fn draw_view<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        view: View,
        scale: f64,
        center: (f64, f64),
    ) -> DrawResult {
        let (w, h) = area.dim_in_pixel();
        let to_px = |p: &Vec3| {
            let (x, y, _) = view.project(p);
            (
                (w as f64 / 2.0 + (x - center.0) * scale) as i32,
                (h as f64 / 2.0 - (y - center.1) * scale) as i32,
            )
        };
        let grey = RGBColor(170, 170, 170);
        for [a, b] in &self.object {
            area.draw(&PathElement::new(
                vec![to_px(a), to_px(b)],
                grey.stroke_width(1),
            ))
            .map_err(e)?;
        }
        let skin = RGBColor(222, 184, 135);
        let outline = RGBColor(120, 80, 40);
        for [a, b] in &self.palm {
            area.draw(&PathElement::new(
                vec![to_px(a), to_px(b)],
                outline.stroke_width(2),
            ))
            .map_err(e)?;
        }
        // Links far from the viewer first.
        let mut links: Vec<&(Vec3, Vec3, f64)> = self.links.iter().collect();
        links.sort_by(|a, b| {
            let da = view.project(&(0.5 * (a.0 + a.1))).2;
            let db = view.project(&(0.5 * (b.0 + b.1))).2;
            da.total_cmp(&db)
        });
        for (a, b, r) in links {
            // A capsule: a stroke of its diameter with round ends, outlined.
            let rp = (r * scale).max(1.0);
            let width = (2.0 * rp) as u32;
            let (pa, pb) = (to_px(a), to_px(b));
            for (style, grow) in [(outline, 1), (skin, 0)] {
                for p in [pa, pb] {
                    area.draw(&Circle::new(p, rp as i32 + grow, style.filled()))
                        .map_err(e)?;
                }
                if pa != pb {
                    area.draw(&PathElement::new(
                        vec![pa, pb],
                        style.stroke_width(width + 2 * grow as u32),
                    ))
                    .map_err(e)?;
                }
            }
        }
        for j in &self.joints {
            area.draw(&Circle::new(to_px(j), 3, BLACK.filled()))
                .map_err(e)?;
        }
        // Contact polygon, then normals and friction cones (2 cm long), then the points.
        if self.contacts.len() >= 2 {
            // Edge by edge: plotters' thick polylines spike at sharp corners (miter joins).
            let poly: Vec<(i32, i32)> = self.contacts.iter().map(|c| to_px(&c.point)).collect();
            for k in 0..poly.len() {
                let seg = vec![poly[k], poly[(k + 1) % poly.len()]];
                area.draw(&PathElement::new(
                    seg,
                    RGBColor(0, 114, 178).stroke_width(2),
                ))
                .map_err(e)?;
            }
        }
        let red = RGBColor(213, 94, 0);
        for c in &self.contacts {
            let n = c.normal.normalize();
            let len = 0.02;
            let tip = c.point - n * len;
            // Friction cone generators: the cone of half-angle atan(mu) around the inward
            // normal, drawn outward from the contact (where the finger pushes from).
            let helper = if n.x.abs() < 0.9 {
                Vec3::x()
            } else {
                Vec3::y()
            };
            let u = n.cross(&helper).normalize();
            let v = n.cross(&u);
            for k in 0..8 {
                let t = std::f64::consts::TAU * k as f64 / 8.0;
                let g = -n + (u * t.cos() + v * t.sin()) * c.mu;
                let end = c.point + g.normalize() * len;
                area.draw(&PathElement::new(
                    vec![to_px(&c.point), to_px(&end)],
                    red.mix(0.35),
                ))
                .map_err(e)?;
            }
            area.draw(&PathElement::new(
                vec![to_px(&tip), to_px(&c.point)],
                red.stroke_width(2),
            ))
            .map_err(e)?;
            area.draw(&Circle::new(to_px(&c.point), 5, red.filled()))
                .map_err(e)?;
        }
        Ok(())
    }

    fn draw_views<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        views: &[View],
        font: u32,
    ) -> DrawResult {
        let cells = area.split_evenly((1, views.len().max(1)));
        // One scale for every view, so sizes compare.
        let mut scale = f64::INFINITY;
        for (cell, v) in cells.iter().zip(views) {
            let (w, h) = cell.dim_in_pixel();
            let ((x0, x1), (y0, y1)) = self.extent(*v);
            let s = ((w as f64 - 20.0) / (x1 - x0))
                .min((h as f64 - 2.5 * font as f64 - 20.0) / (y1 - y0));
            scale = scale.min(s);
        }
        for (cell, v) in cells.iter().zip(views) {
            let ((x0, x1), (y0, y1)) = self.extent(*v);
            cell.draw(&Rectangle::new(
                [
                    (0, 0),
                    (
                        cell.dim_in_pixel().0 as i32 - 1,
                        cell.dim_in_pixel().1 as i32 - 1,
                    ),
                ],
                RGBColor(220, 220, 220),
            ))
            .map_err(e)?;
            let titled = cell.titled(&v.name(), ("sans-serif", font)).map_err(e)?;
            self.draw_view(&titled, *v, scale, (0.5 * (x0 + x1), 0.5 * (y0 + y1)))?;
            // A 1 cm scale bar.
            let (_, h) = titled.dim_in_pixel();
            let bar = (0.01 * scale) as i32;
            titled
                .draw(&PathElement::new(
                    vec![(10, h as i32 - 12), (10 + bar, h as i32 - 12)],
                    BLACK.stroke_width(2),
                ))
                .map_err(e)?;
            titled
                .draw(&Text::new(
                    "1 cm",
                    (14 + bar, h as i32 - 20),
                    ("sans-serif", font - 2),
                ))
                .map_err(e)?;
        }
        Ok(())
    }
}

/// One grasp in several views, with its metrics in the caption.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspFigure {
    /// Title.
    pub title: String,
    /// The grasp.
    pub panel: GraspPanel,
    /// Views, left to right.
    pub views: Vec<View>,
}

impl Figure for GraspFigure {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult {
        let area = area.titled(&self.title, ("sans-serif", 22)).map_err(e)?;
        let (w, h) = area.dim_in_pixel();
        let (body, foot) = area.split_vertically(h.saturating_sub(60));
        self.panel.draw_views(&body, &self.views, 15)?;
        let _ = w;
        foot.draw(&Text::new(
            self.panel.caption.clone(),
            (10, 10),
            ("sans-serif", 15),
        ))
        .map_err(e)?;
        let legend =
            "red: contacts, normals and friction cones; blue: contact polygon; grey: object";
        foot.draw(&Text::new(
            legend,
            (10, 34),
            ("sans-serif", 13).into_font().color(&color(6)),
        ))
        .map_err(e)?;
        Ok(())
    }
}

/// The best grasp at chosen iterations, side by side (the paper's Figures 3 to 5).
#[derive(Debug, Clone, PartialEq)]
pub struct SnapshotsFigure {
    /// Title.
    pub title: String,
    /// (label, grasp) per snapshot, left to right.
    pub panels: Vec<(String, GraspPanel)>,
    /// The view.
    pub view: View,
}

impl Figure for SnapshotsFigure {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult {
        let area = area.titled(&self.title, ("sans-serif", 22)).map_err(e)?;
        let cells = area.split_evenly((1, self.panels.len().max(1)));
        for (cell, (label, panel)) in cells.iter().zip(&self.panels) {
            let (_, h) = cell.dim_in_pixel();
            let (body, foot) = cell.split_vertically(h.saturating_sub(80));
            let titled = body.titled(label, ("sans-serif", 16)).map_err(e)?;
            panel.draw_views(&titled, &[self.view], 13)?;
            // One caption part per line, so neighbouring panels never overlap.
            for (k, line) in panel.caption.split(" | ").enumerate() {
                foot.draw(&Text::new(
                    line.to_string(),
                    (6, 4 + 15 * k as i32),
                    ("sans-serif", 13),
                ))
                .map_err(e)?;
            }
        }
        Ok(())
    }
}

//! The depth-buffered triangle rasteriser and the images it fills.

use super::camera::Camera;
use super::mesh::Mesh;
use crate::episode::BodyRole;
use crate::math::{Iso, Vec3};

/// The overlay's colour: yellow, apart from every body's (the crate is red).
pub(crate) const FORCE_RGB: [u8; 3] = [255, 215, 0];
const BACKGROUND_RGB: [u8; 3] = [236, 240, 245];
/// Where the light comes from (world): above, a little from the camera's usual side.
const LIGHT: [f64; 3] = [0.3, -0.5, 0.8];

/// The base colour of a role: far apart in hue, so that a person (or a threshold) tells them
/// apart.
fn colour(role: BodyRole) -> [f64; 3] {
    match role {
        BodyRole::Table => [160.0, 135.0, 105.0],
        BodyRole::Crate => [205.0, 55.0, 45.0],
        BodyRole::Bottle => [45.0, 160.0, 75.0],
        BodyRole::Gripper => [55.0, 100.0, 215.0],
        BodyRole::Hand => [95.0, 95.0, 130.0],
        BodyRole::Arm => [185.0, 185.0, 195.0],
    }
}

/// The number a role has in [`Frame::roles`] (0 is no body).
pub(crate) fn role_id(role: BodyRole) -> u8 {
    match role {
        BodyRole::Table => 1,
        BodyRole::Crate => 2,
        BodyRole::Bottle => 3,
        BodyRole::Gripper => 4,
        BodyRole::Hand => 5,
        BodyRole::Arm => 6,
    }
}

/// One rendered image: colour, depth and the role seen at each pixel, row by row from the top.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
    depth: Vec<f32>,
    roles: Vec<u8>,
}

impl Frame {
    pub(crate) fn new(width: u32, height: u32, far_m: f64) -> Self {
        let n = (width * height) as usize;
        Self {
            width,
            height,
            rgb: BACKGROUND_RGB.repeat(n),
            depth: vec![far_m as f32; n],
            roles: vec![0; n],
        }
    }

    /// Width, pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height, pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Colour, 3 bytes a pixel (RGB), `height × width × 3`.
    pub fn rgb(&self) -> &[u8] {
        &self.rgb
    }

    /// Depth along the optical axis, m, `height × width`; the camera's `far_m` where no body is.
    pub fn depth(&self) -> &[f32] {
        &self.depth
    }

    /// The role seen at each pixel, `height × width`: 0 none, 1 table, 2 crate, 3 bottle,
    /// 4 gripper, 5 hand, 6 arm.
    pub fn roles(&self) -> &[u8] {
        &self.roles
    }

    /// The colour and depth images given up, for whoever converts them.
    pub fn into_parts(self) -> (Vec<u8>, Vec<f32>, Vec<u8>) {
        (self.rgb, self.depth, self.roles)
    }

    fn put(&mut self, x: usize, y: usize, rgb: [u8; 3]) {
        let i = y * self.width as usize + x;
        self.rgb[3 * i..3 * i + 3].copy_from_slice(&rgb);
    }
}

/// A vertex in the camera frame.
type CamVertex = Vec3;

/// The polygon of a triangle in front of the near plane (Sutherland-Hodgman against `z = near`).
fn clip_near(tri: [CamVertex; 3], near: f64) -> Vec<CamVertex> {
    let mut out = Vec::with_capacity(4);
    for i in 0..3 {
        let (a, b) = (tri[i], tri[(i + 1) % 3]);
        let (ina, inb) = (a.z >= near, b.z >= near);
        if ina {
            out.push(a);
        }
        if ina != inb {
            let t = (near - a.z) / (b.z - a.z);
            out.push(a + (b - a) * t);
        }
    }
    out
}

/// Draws `mesh` at `pose` into `frame`, flat-shaded in `role`'s colour.
pub(crate) fn draw_mesh(frame: &mut Frame, camera: &Camera, mesh: &Mesh, pose: &Iso, role: BodyRole) {
    let world: Vec<Vec3> = mesh
        .positions
        .iter()
        .map(|p| (pose * nalgebra::Point3::from(*p)).coords)
        .collect();
    let cam: Vec<Vec3> = world.iter().map(|p| camera.to_camera(p)).collect();
    let light = Vec3::from(LIGHT).normalize();
    let view = camera.forward();
    let base = colour(role);
    let id = role_id(role);
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| i as usize);
        let n = (world[b] - world[a]).cross(&(world[c] - world[a]));
        let len = n.norm();
        if len < 1e-18 {
            continue;
        }
        let n = n / len;
        // Two-sided: parry's meshes are not all wound the same way; the depth test decides
        // what is seen.
        let shade = 0.35 + 0.5 * n.dot(&light).abs() + 0.15 * n.dot(&view).abs();
        let rgb = base.map(|c| (c * shade).min(255.0) as u8);
        draw_triangle(frame, camera, [cam[a], cam[b], cam[c]], rgb, id);
    }
}

/// Fills one camera-frame triangle in `rgb`, the part of it in front of the near plane.
pub(crate) fn draw_triangle(frame: &mut Frame, camera: &Camera, tri: [CamVertex; 3], rgb: [u8; 3], id: u8) {
    let polygon = clip_near(tri, camera.near_m());
    for k in 1..polygon.len().saturating_sub(1) {
        fill(frame, camera, [polygon[0], polygon[k], polygon[k + 1]], rgb, id);
    }
}

/// Fills one camera-frame triangle (in front of the near plane).
fn fill(frame: &mut Frame, camera: &Camera, tri: [CamVertex; 3], rgb: [u8; 3], id: u8) {
    let p = tri.map(|v| camera.project(&v));
    let area = (p[1].0 - p[0].0) * (p[2].1 - p[0].1) - (p[1].1 - p[0].1) * (p[2].0 - p[0].0);
    if area.abs() < 1e-12 {
        return;
    }
    let (w, h) = (f64::from(frame.width), f64::from(frame.height));
    let min_x = p.iter().map(|q| q.0).fold(f64::INFINITY, f64::min).floor().max(0.0);
    let max_x = p.iter().map(|q| q.0).fold(f64::NEG_INFINITY, f64::max).ceil().min(w);
    let min_y = p.iter().map(|q| q.1).fold(f64::INFINITY, f64::min).floor().max(0.0);
    let max_y = p.iter().map(|q| q.1).fold(f64::NEG_INFINITY, f64::max).ceil().min(h);
    if min_x >= max_x || min_y >= max_y {
        return;
    }
    let ortho = camera.is_orthographic();
    let far = camera.far_m();
    // Depth is affine in the image for an orthographic camera; for a perspective one, its
    // inverse is.
    let z = tri.map(|v| if ortho { v.z } else { 1.0 / v.z });
    let inv_area = 1.0 / area;
    let edge = |a: (f64, f64), b: (f64, f64), x: f64, y: f64| (b.0 - a.0) * (y - a.1) - (b.1 - a.1) * (x - a.0);
    let width = frame.width as usize;
    for py in (min_y as usize)..(max_y as usize) {
        let y = py as f64 + 0.5;
        for px in (min_x as usize)..(max_x as usize) {
            let x = px as f64 + 0.5;
            let w0 = edge(p[1], p[2], x, y) * inv_area;
            let w1 = edge(p[2], p[0], x, y) * inv_area;
            let w2 = edge(p[0], p[1], x, y) * inv_area;
            if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                continue;
            }
            let zi = w0 * z[0] + w1 * z[1] + w2 * z[2];
            let depth = if ortho { zi } else { 1.0 / zi };
            let i = py * width + px;
            if depth > far || depth as f32 >= frame.depth[i] {
                continue;
            }
            frame.depth[i] = depth as f32;
            frame.roles[i] = id;
            frame.rgb[3 * i..3 * i + 3].copy_from_slice(&rgb);
        }
    }
}

/// Draws the world segment `a`-`b` over the image (not depth-tested: an overlay), 3 pixels wide.
pub(crate) fn draw_line(frame: &mut Frame, camera: &Camera, a: &Vec3, b: &Vec3, rgb: [u8; 3]) {
    let Some(seg) = clip_segment(camera.to_camera(a), camera.to_camera(b), camera.near_m()) else {
        return;
    };
    let (p, q) = (camera.project(&seg.0), camera.project(&seg.1));
    let steps = ((q.0 - p.0).abs().max((q.1 - p.1).abs()).ceil() as usize).clamp(1, 4 * 4096);
    for s in 0..=steps {
        let t = s as f64 / steps as f64;
        let (x, y) = (p.0 + (q.0 - p.0) * t, p.1 + (q.1 - p.1) * t);
        for dy in -1..=1 {
            for dx in -1..=1 {
                let (px, py) = (x.floor() as i64 + dx, y.floor() as i64 + dy);
                if px >= 0 && py >= 0 && px < i64::from(frame.width) && py < i64::from(frame.height) {
                    frame.put(px as usize, py as usize, rgb);
                }
            }
        }
    }
}

fn clip_segment(a: Vec3, b: Vec3, near: f64) -> Option<(Vec3, Vec3)> {
    match (a.z >= near, b.z >= near) {
        (true, true) => Some((a, b)),
        (false, false) => None,
        (ina, _) => {
            let t = (near - a.z) / (b.z - a.z);
            let cut = a + (b - a) * t;
            Some(if ina { (a, cut) } else { (cut, b) })
        }
    }
}

/// A bar along the bottom edge, filled to `fraction` (at most the whole width), over a dark
/// track.
pub(crate) fn draw_bar(frame: &mut Frame, fraction: f64, rgb: [u8; 3]) {
    let (w, h) = (frame.width as usize, frame.height as usize);
    let thick = (h / 40).max(3);
    let filled = ((fraction.clamp(0.0, 1.0) * w as f64).round() as usize).min(w);
    for y in h - thick..h {
        for x in 0..w {
            frame.put(x, y, if x < filled { rgb } else { [40, 40, 40] });
        }
    }
}

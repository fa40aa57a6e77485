//! A printed marker drawn alone before the camera, for the perception study: the image the
//! detector reads.

use nalgebra::Point3;

use super::camera::Camera;
use super::raster::{Frame, draw_triangle};
use crate::error::{Result, config_error};
use crate::marker::{Intrinsics, Marker};
use crate::math::{Iso, Vec3};

/// Printed black and white (EST): matte laser print reflects about 5 % and 90 % of the light.
const INK: [u8; 3] = [13; 3];
const PAPER: [u8; 3] = [230; 3];
/// The white margin around the border, in cells: ArUco's detector needs one to find the
/// square's outer contour.
const QUIET_CELLS: f64 = 1.0;

/// A grey image (`height × width`, row by row from the top) of `marker` at `pose` (marker frame
/// in camera frame, [`crate::marker::marker_corners`]' convention) seen by `camera`, on the
/// renderer's light background. Each pixel averages `supersample²` point samples, so edges are
/// grey where the pixel straddles them, as a lens and sensor make them.
pub fn render_marker(marker: &Marker, pose: &Iso, camera: &Intrinsics, supersample: u32) -> Result<Vec<u8>> {
    if !(1..=16).contains(&supersample) {
        return Err(config_error("supersample", supersample, "must be in [1, 16]"));
    }
    let (w, h) = (camera.width * supersample, camera.height * supersample);
    let fine = Camera::pinhole(w, h, camera.focal_px * f64::from(supersample));
    let mut frame = Frame::new(w, h, fine.far_m());
    let n = marker.cells();
    let cell = marker.side_m() / n as f64;
    let half = marker.side_m() / 2.0;
    // A point of the marker's face at (column, row) in cells from its top-left corner.
    let at = |col: f64, row: f64| (pose * Point3::new(-half + col * cell, half - row * cell, 0.0)).coords;
    let mut quad = |c0: f64, r0: f64, c1: f64, r1: f64, rgb: [u8; 3]| {
        let (a, b, c, d) = (at(c0, r0), at(c1, r0), at(c1, r1), at(c0, r1));
        for tri in [[a, b, c], [a, c, d]] {
            draw(&mut frame, &fine, tri, rgb);
        }
    };
    let q = QUIET_CELLS;
    let m = n as f64;
    quad(-q, -q, m + q, 0.0, PAPER);
    quad(-q, m, m + q, m + q, PAPER);
    quad(-q, 0.0, 0.0, m, PAPER);
    quad(m, 0.0, m + q, m, PAPER);
    for row in 0..n {
        for col in 0..n {
            let rgb = if marker.is_white(row, col) { PAPER } else { INK };
            quad(col as f64, row as f64, col as f64 + 1.0, row as f64 + 1.0, rgb);
        }
    }
    Ok(downsample(
        frame.rgb(),
        camera.width as usize,
        camera.height as usize,
        supersample as usize,
    ))
}

fn draw(frame: &mut Frame, camera: &Camera, tri: [Vec3; 3], rgb: [u8; 3]) {
    draw_triangle(frame, camera, tri.map(|p| camera.to_camera(&p)), rgb, 0);
}

/// Box-filters an RGB image with identical channels down by `k` into grey.
fn downsample(rgb: &[u8], w: usize, h: usize, k: usize) -> Vec<u8> {
    let fine_w = w * k;
    let mut out = vec![0u8; w * h];
    for y in 0..h {
        for x in 0..w {
            let mut sum = 0u32;
            for dy in 0..k {
                let row = (y * k + dy) * fine_w;
                for dx in 0..k {
                    sum += u32::from(rgb[3 * (row + x * k + dx)]);
                }
            }
            out[y * w + x] = ((sum as f64 / (k * k) as f64).round()) as u8;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker(cells: usize) -> Marker {
        let white = (0..cells * cells)
            .map(|i| {
                let (r, c) = (i / cells, i % cells);
                r > 0 && c > 0 && r < cells - 1 && c < cells - 1 && (r + c) % 2 == 0
            })
            .collect();
        Marker::new(cells, white, 0.1).unwrap()
    }

    /// A fronto-parallel marker covers the pixels the pinhole law says: its black border's outer
    /// edge lies at `f · s / 2 / z` pixels from the centre.
    #[test]
    fn a_facing_marker_spans_the_pixels_of_the_pinhole_law() {
        let camera = Intrinsics {
            width: 200,
            height: 200,
            focal_px: 400.0,
        };
        let pose = Iso::new(Vec3::new(0.0, 0.0, 0.5), Vec3::zeros());
        let image = render_marker(&checker(6), &pose, &camera, 4).unwrap();
        let half_px = 400.0 * 0.05 / 0.5; // 40
        let row: Vec<u8> = image[100 * 200..101 * 200].to_vec();
        // Dark from 100 - 40 to the first inner cell (one cell = 80 / 6 px), light in the quiet
        // zone just outside.
        assert!(row[(100.0 - half_px + 2.0) as usize] < 60, "{:?}", &row[50..70]);
        assert!(row[(100.0 - half_px - 3.0) as usize] > 200, "{:?}", &row[50..70]);
        assert!(row[(100.0 + half_px - 2.0) as usize] < 60);
        assert!(row[(100.0 + half_px + 3.0) as usize] > 200);
    }

    /// Moved by half a pixel, the border's outer edge cuts pixel 60 in two: it is grey, the
    /// average of ink and paper, where a point-sampled image would be one or the other.
    #[test]
    fn a_pixel_straddling_an_edge_is_the_blend_of_both_sides() {
        let camera = Intrinsics {
            width: 200,
            height: 200,
            focal_px: 400.0,
        };
        let pose = Iso::new(Vec3::new(0.5 * 0.5 / 400.0, 0.0, 0.5), Vec3::zeros());
        let image = render_marker(&checker(6), &pose, &camera, 4).unwrap();
        let edge = image[100 * 200 + 60];
        let blend = (f64::from(INK[0]) + f64::from(PAPER[0])) / 2.0;
        assert!(
            (f64::from(edge) - blend).abs() < 3.0,
            "edge pixel {edge}, blend {blend}"
        );
    }

    #[test]
    fn supersampling_out_of_range_is_refused_by_name() {
        let camera = Intrinsics {
            width: 10,
            height: 10,
            focal_px: 10.0,
        };
        let err = render_marker(&checker(4), &Iso::identity(), &camera, 0).unwrap_err();
        assert!(err.to_string().contains("supersample"));
    }
}

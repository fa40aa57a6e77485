//! The marker perception model (`bottlegym_env::marker`) and the marker renderer, for the servo
//! study: conversion only.

use bottlegym_env::marker::{Intrinsics, Marker, MarkerReading, solve_pose};
use bottlegym_env::math::{Iso, PoseRecord};
use bottlegym_env::render;
use numpy::{PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;

use crate::conv::{matrix, vector};
use crate::errors::guarded;

fn iso(pose: [f64; 6]) -> Iso {
    Iso::from(&PoseRecord {
        translation_m: [pose[0], pose[1], pose[2]],
        rotation_vector_rad: [pose[3], pose[4], pose[5]],
    })
}

fn pose6(iso: &Iso) -> [f64; 6] {
    PoseRecord::from(iso).to_array()
}

fn intrinsics(camera: (u32, u32, f64)) -> Intrinsics {
    Intrinsics {
        width: camera.0,
        height: camera.1,
        focal_px: camera.2,
    }
}

/// The head camera the study models: `(width, height, focal_px)`.
#[pyfunction]
pub fn head_camera() -> (u32, u32, f64) {
    let c = Intrinsics::HEAD;
    (c.width, c.height, c.focal_px)
}

/// A grey `uint8` image `(height, width)` of a marker (`white`: its cells, `(n, n)` bool, the
/// black border included) of side `side_m` at `pose` `[x, y, z, rx, ry, rz]` (m, rotation vector
/// in rad; marker in camera frame) seen by `camera` `(width, height, focal_px)`.
#[pyfunction]
#[pyo3(signature = (white, side_m, pose, camera, supersample = 4))]
pub fn render_marker<'py>(
    py: Python<'py>,
    white: PyReadonlyArray2<'py, bool>,
    side_m: f64,
    pose: [f64; 6],
    camera: (u32, u32, f64),
    supersample: u32,
) -> PyResult<Bound<'py, PyArray2<u8>>> {
    // A non-square array fails `Marker::new`'s count of `rows²` values, by name.
    let rows = white.as_array().nrows();
    let bits: Vec<bool> = white.as_array().iter().copied().collect();
    let camera = intrinsics(camera);
    let image = guarded(|| {
        let marker = Marker::new(rows, bits, side_m)?;
        render::render_marker(&marker, &iso(pose), &camera, supersample)
    })
    .map_err(|f| f.into_pyerr(py, ""))?;
    Ok(matrix(py, image, camera.height as usize, camera.width as usize))
}

/// `n` readings `(n, 6)` of the fast model: a marker of side `side_m` truly at `pose`, its
/// corners moved `shrink_px` inwards and off by `sigma_px` each, the pose solved again; episode
/// seed `seed`.
#[pyfunction]
#[pyo3(signature = (pose, side_m, sigma_px, camera, n, seed, shrink_px = 0.0))]
pub fn marker_readings<'py>(
    py: Python<'py>,
    pose: [f64; 6],
    side_m: f64,
    sigma_px: f64,
    camera: (u32, u32, f64),
    n: usize,
    seed: u64,
    shrink_px: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let camera = intrinsics(camera);
    let values = guarded(|| {
        let reading = MarkerReading::new(side_m, sigma_px)?.with_shrink(shrink_px)?;
        let truth = iso(pose);
        let mut rng = bottlegym_env::rng::episode_rng(seed);
        let mut out = Vec::with_capacity(6 * n);
        for _ in 0..n {
            out.extend(pose6(&reading.read(&camera, &truth, &mut rng)?));
        }
        Ok(out)
    })
    .map_err(|f| f.into_pyerr(py, ""))?;
    Ok(matrix(py, values, n, 6))
}

/// The pose `[x, y, z, rx, ry, rz]` that puts a marker's four corners at `corners` (`(4, 2)`
/// pixels, OpenCV's order and the renderer's pixel convention), solved from `guess`.
#[pyfunction]
pub fn solve_marker_pose<'py>(
    py: Python<'py>,
    corners: [[f64; 2]; 4],
    side_m: f64,
    guess: [f64; 6],
    camera: (u32, u32, f64),
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let camera = intrinsics(camera);
    let corners = corners.map(|[u, v]| (u, v));
    let pose = guarded(|| solve_pose(&camera, side_m, &corners, &iso(guess))).map_err(|f| f.into_pyerr(py, ""))?;
    Ok(vector(py, pose6(&pose).to_vec()))
}

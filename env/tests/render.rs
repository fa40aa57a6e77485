//! The renderer against geometry: depths and silhouettes of the scene's bodies in calibrated
//! orthographic views, a perspective projection against the pinhole formula, and the same
//! frames for the same seed.

use bottlegym_env::episode::{BodyRole, Snapshot, SnapshotBody};
use bottlegym_env::math::{Iso, Vec3};
use bottlegym_env::prelude::*;
use bottlegym_env::render::{CameraKind, FixedCamera, Frame, ViewTarget};
use rapier3d::prelude::SharedShape;

use crate::common::assert_each_names_field;

const CRATE: u8 = 2;
const BOTTLE: u8 = 3;

fn fixed(eye: [f64; 3], target: [f64; 3], up: [f64; 3], ortho_half_height_m: f64, size: u32) -> RenderConfig {
    RenderConfig {
        width: size,
        height: size,
        camera: CameraKind::Fixed,
        fixed: FixedCamera {
            eye_m: eye,
            target_m: target,
            up,
            fov_deg: 45.0,
            orthographic_half_height_m: ortho_half_height_m,
        },
        ..RenderConfig::default()
    }
}

fn at(frame: &Frame, x: usize, y: usize) -> (u8, f32) {
    let i = y * frame.width() as usize + x;
    (frame.roles()[i], frame.depth()[i])
}

#[test]
fn the_empty_crates_divider_tops_lie_at_the_configured_height_and_pitch() {
    let config = PegInHoleConfig::default();
    let env = PegInHole::new(config.clone()).unwrap();
    let c = &config.scene.deposit_crate;
    let b = &config.scene.bottle;
    // Independent of the crate builder: the configured floor and divider heights, the crate
    // standing on the table top (z = 0), the cells laid out from the bottle's radius.
    let top_z = c.floor_thickness_m + c.divider_height_m;
    let pitch = 2.0 * (b.body_radius_m + c.clearance_m) + c.divider_thickness_m;
    let cavity_x =
        f64::from(c.columns) * (pitch - c.divider_thickness_m) + f64::from(c.columns - 1) * c.divider_thickness_m;

    // Straight down from 1 m, 0.5 m across in 500 pixels: 1 mm a pixel. The hole's row (y of
    // the target cell's centre) runs across the crate through the middle of cells.
    let hole = env.task().true_hole().translation.vector;
    let (eye_z, half, size) = (1.0, 0.25, 500u32);
    let mut renderer = Renderer::new(fixed(
        [0.0, hole.y, eye_z],
        [0.0, hole.y, 0.0],
        [0.0, 1.0, 0.0],
        half,
        size,
    ))
    .unwrap();
    let frames = env.frames();
    assert_eq!(frames.len(), 1, "after no reset: the scene as it waits");
    let frame = renderer.render(&frames[0], &env.view_target());
    let px = 2.0 * half / f64::from(size);
    let row = size as usize / 2;
    // The world x of a pixel column: the orthographic projection is affine, so two projected
    // points give it.
    let camera = renderer.camera(&frames[0], &env.view_target());
    let to_x = |i: usize| {
        let u = i as f64 + 0.5;
        let (u0, _) = camera.project(&camera.to_camera(&Vec3::new(0.0, hole.y, 0.0)));
        let (u1, _) = camera.project(&camera.to_camera(&Vec3::new(0.1, hole.y, 0.0)));
        (u - u0) / (u1 - u0) * 0.1
    };
    let expected_depth = (eye_z - top_z) as f32;
    // Runs of divider-top pixels (crate, at the divider-top depth) along the row, inside the
    // outer walls.
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for i in 0..size as usize {
        let (role, depth) = at(&frame, i, row);
        let x = to_x(i);
        if role == CRATE && x.abs() < cavity_x / 2.0 - 0.002 && (depth - expected_depth).abs() < 2e-4 {
            match runs.last_mut() {
                Some((_, end)) if *end + 1 == i => *end = i,
                _ => runs.push((i, i)),
            }
        }
    }
    assert_eq!(
        runs.len(),
        c.columns as usize - 1,
        "divider tops along the row at depth {expected_depth} m: {runs:?}"
    );
    let centres: Vec<f64> = runs.iter().map(|&(a, e)| (to_x(a) + to_x(e)) / 2.0).collect();
    for w in centres.windows(2) {
        let gap = (w[1] - w[0]).abs();
        assert!(
            (gap - pitch).abs() <= px,
            "divider spacing {gap} m against the pitch {pitch} m"
        );
    }
    // Between the dividers, the floor: deeper by the divider height.
    let (role, depth) = at(&frame, (runs[0].1 + runs[1].0) / 2, row);
    assert_eq!(role, CRATE);
    let floor = (eye_z - c.floor_thickness_m) as f32;
    assert!((depth - floor).abs() < 2e-4, "floor depth {depth} against {floor}");
}

#[test]
fn the_standing_bottles_silhouette_is_its_diameter_in_a_calibrated_orthographic_view() {
    let config = PickUpConfig::default();
    let env = PickUp::new(config.clone()).unwrap();
    let b = &config.scene.bottle;
    let frames = env.frames();
    let bottle = frames[0]
        .bodies
        .iter()
        .find(|x| x.role == BodyRole::Bottle)
        .unwrap()
        .pose;
    let base = bottle.translation.vector;
    // From the side, level with the body's middle; 0.2 m over 400 pixels: 0.5 mm a pixel.
    let z = base.z + b.body_height_m / 2.0;
    let (half, size) = (0.1, 400u32);
    let mut renderer = Renderer::new(fixed(
        [base.x, base.y - 1.0, z],
        [base.x, base.y, z],
        [0.0, 0.0, 1.0],
        half,
        size,
    ))
    .unwrap();
    let frame = renderer.render(&frames[0], &env.view_target());
    let px = 2.0 * half / f64::from(size);
    let row = size as usize / 2;
    let width_px = (0..size as usize).filter(|&i| at(&frame, i, row).0 == BOTTLE).count();
    let width = width_px as f64 * px;
    // The hull is a polygon of `segments` sides inscribed in the circle: its silhouette lies
    // between the polygon's inner and outer width, give or take a pixel at each edge.
    let d = 2.0 * b.body_radius_m;
    let inner = d * (std::f64::consts::PI / f64::from(b.segments)).cos();
    assert!(
        width >= inner - 2.0 * px && width <= d + 2.0 * px,
        "silhouette {width} m ({width_px} px) against the diameter {d} m (inscribed {inner} m)"
    );
    // Depth at the silhouette's centre: the body's near surface, one radius in front of its
    // axis, which is 1 m from the eye.
    let centre = (0..size as usize)
        .filter(|&i| at(&frame, i, row).0 == BOTTLE)
        .sum::<usize>()
        / width_px;
    let depth = f64::from(at(&frame, centre, row).1);
    assert!(
        (depth - (1.0 - b.body_radius_m)).abs() < 2.0 * px,
        "near surface at {depth} m, expected {}",
        1.0 - b.body_radius_m
    );
}

#[test]
fn a_perspective_camera_shows_a_cube_as_the_pinhole_formula_says() {
    // A 0.1 m cube 1 m in front of a 60° camera: its near face (0.95 m away) spans
    // f·0.1/0.95 pixels, f = (h/2)/tan(30°).
    let cube = SnapshotBody {
        role: BodyRole::Crate,
        pose: Iso::identity(),
        shapes: vec![(SharedShape::cuboid(0.05, 0.05, 0.05), Iso::identity())],
    };
    let snapshot = Snapshot {
        t_s: 0.0,
        bodies: vec![cube],
        contacts: Vec::new(),
        commanded: None,
    };
    let size = 900u32;
    let mut config = fixed([0.0, -1.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.0, size);
    config.fixed.fov_deg = 60.0;
    let mut renderer = Renderer::new(config).unwrap();
    let target = ViewTarget {
        focus: Vec3::zeros(),
        force: (BodyRole::Bottle, BodyRole::Crate),
    };
    let frame = renderer.render(&snapshot, &target);
    let f = f64::from(size) / 2.0 / 30f64.to_radians().tan();
    let expected = f * 0.1 / 0.95;
    let row = size as usize / 2;
    let seen = (0..size as usize).filter(|&i| at(&frame, i, row).0 == CRATE).count() as f64;
    assert!((seen - expected).abs() <= 1.0, "{seen} px against {expected}");
    let depth = f64::from(at(&frame, row, row).1);
    assert!((depth - 0.95).abs() < 1e-5, "depth of the near face {depth}");
    // Everything else is background, at the far plane.
    assert_eq!(at(&frame, 0, 0), (0, renderer.config().far_m as f32));
}

#[test]
fn the_same_seed_renders_the_same_frames_and_another_seed_does_not() {
    let render = |seed: u64| {
        let mut env = PegInHole::new(PegInHoleConfig::default()).unwrap();
        assert_eq!(env.set_frame_rate(Some(30.0)).unwrap(), Some(30.0));
        env.reset(Some(seed)).unwrap();
        env.step(&[0.0035, 5f64.to_radians()]).unwrap();
        let mut renderer = Renderer::new(RenderConfig {
            width: 64,
            height: 64,
            ..RenderConfig::default()
        })
        .unwrap();
        let target = env.view_target();
        env.frames()
            .iter()
            .map(|s| renderer.render(s, &target))
            .collect::<Vec<_>>()
    };
    let (a, b, c) = (render(3), render(3), render(4));
    assert!(a.len() > 10, "{} frames", a.len());
    assert_eq!(a, b);
    assert_ne!(a, c);
}

#[test]
fn a_one_step_episode_records_frames_at_the_rate_asked_and_shows_the_scene_after_a_reset() {
    let mut env = PegInHole::new(PegInHoleConfig::default()).unwrap();
    // 240 Hz physics: 25 frames a second is every 10th step, 24 Hz.
    assert_eq!(env.set_frame_rate(Some(25.0)).unwrap(), Some(24.0));
    env.reset(Some(0)).unwrap();
    let idle = env.frames();
    assert_eq!(idle.len(), 1);
    assert!(
        idle[0].bodies.iter().all(|b| b.role != BodyRole::Bottle),
        "the bottle waits for the action"
    );
    let step = env.step(&[0.0035, 5f64.to_radians()]).unwrap();
    let frames = env.frames();
    let steps = step.info.outcome.steps;
    assert_eq!(frames.len() as u32, 1 + steps / 10, "{steps} physics steps");
    for (k, f) in frames.iter().enumerate() {
        assert!((f.t_s - k as f64 / 24.0).abs() < 1e-9);
    }
    // The last frame is the episode's end: the bottle where the outcome says it is.
    env.reset(None).unwrap();
    assert_eq!(env.frames().len(), 1);
    for bad in [0.0, -1.0, f64::NAN, 241.0] {
        let err = env.set_frame_rate(Some(bad)).unwrap_err().to_string();
        assert!(err.contains("render.fps"), "{err}");
    }
}

#[test]
fn invalid_render_settings_name_the_field_and_range() {
    assert_each_names_field(
        RenderConfig::from_toml_str,
        &[
            ("width = 8", "render.width"),
            ("fps = 0.0", "render.fps"),
            ("[side]\nfov_deg = 0.5", "render.side.fov_deg"),
            ("near_m = 20.0", "render.near_m"),
            (
                "camera = \"fixed\"\n[fixed]\neye_m = [0.0, 0.0, 1.0]\ntarget_m = [0.0, 0.0, 0.0]\nup = [0.0, 0.0, 1.0]",
                "render.fixed.up",
            ),
        ],
    );
    assert!(
        RenderConfig::from_toml_str("colour = 1")
            .unwrap_err()
            .to_string()
            .contains("colour")
    );
    assert_eq!(
        RenderConfig::from_toml_str("camera = \"wrist\"").unwrap().camera,
        CameraKind::Wrist
    );
}

#[test]
fn the_force_overlay_draws_the_bottles_contact_force_as_a_bar_of_its_size() {
    // Straight down into a divider's top: the bottle presses on the crate until the stop.
    let mut env = PegInHole::new(PegInHoleConfig::preset(Preset::Paper)).unwrap();
    env.set_frame_rate(Some(30.0)).unwrap();
    env.reset(Some(1)).unwrap();
    env.step(&[-0.01, (-30f64).to_radians()]).unwrap();
    let frames = env.frames();
    let target = env.view_target();
    let (shot, force) = frames
        .iter()
        .filter_map(|s| s.force_on(target.force.0, target.force.1).map(|(f, _)| (s, f.norm())))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .expect("a frame with the bottle on the crate");
    assert!(force > 10.0, "{force} N");
    let render = |overlay: bool| {
        Renderer::new(RenderConfig {
            force_overlay: overlay,
            ..RenderConfig::default()
        })
        .unwrap()
        .render(shot, &target)
    };
    let yellow = |f: &Frame, y: usize| {
        (0..f.width() as usize)
            .filter(|&x| f.rgb()[3 * (y * f.width() as usize + x)..][..3] == [255, 215, 0])
            .count()
    };
    let (plain, drawn) = (render(false), render(true));
    let bottom = drawn.height() as usize - 1;
    assert_eq!(yellow(&plain, bottom), 0);
    // The bar: the force over 200 N of the width, to the pixel.
    let expected = (force / 200.0).min(1.0) * f64::from(drawn.width());
    assert!(
        (yellow(&drawn, bottom) as f64 - expected).abs() <= 1.0,
        "{} px for {force} N",
        yellow(&drawn, bottom)
    );
    // The line: yellow pixels above the bar too.
    let above: usize = (0..bottom - 10).map(|y| yellow(&drawn, y)).sum();
    assert!(above > 5, "{above} line pixels");
}

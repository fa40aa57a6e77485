//! Renders one Peg-in-Hole and one Pick-Up episode at the paper's optimum and writes the first,
//! middle and last frame of each camera as binary PPM images.
//!
//! `cargo run --release -p bottlegym-env --example render_frames -- OUT_DIR`

use std::io::Write;
use std::path::Path;

use bottlegym_env::prelude::*;
use bottlegym_env::render::{CameraKind, Frame};

fn write_ppm(path: &Path, frame: &Frame) -> std::io::Result<()> {
    let mut f = std::fs::File::create(path)?;
    write!(f, "P6\n{} {}\n255\n", frame.width(), frame.height())?;
    f.write_all(frame.rgb())
}

fn show(env: &dyn Scene, name: &str, out: &Path) -> std::result::Result<(), Box<dyn std::error::Error>> {
    let frames = env.frames();
    let target = env.view_target();
    for camera in [CameraKind::Side, CameraKind::Wrist] {
        let mut renderer = Renderer::new(RenderConfig {
            camera,
            force_overlay: true,
            ..RenderConfig::default()
        })?;
        for (i, k) in [0, frames.len() / 2, frames.len() - 1].into_iter().enumerate() {
            let frame = renderer.render(&frames[k], &target);
            write_ppm(&out.join(format!("{name}_{camera:?}_{i}.ppm")), &frame)?;
        }
    }
    Ok(())
}

fn main() -> std::result::Result<(), Box<dyn std::error::Error>> {
    let out = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    let mut pih = PegInHole::new(PegInHoleConfig::default())?;
    pih.set_frame_rate(Some(30.0))?;
    pih.reset(Some(0))?;
    pih.step(&[0.0035, 5f64.to_radians()])?;
    show(&pih, "pih", &out)?;
    let mut pu = PickUp::new(PickUpConfig::default())?;
    pu.set_frame_rate(Some(30.0))?;
    pu.reset(Some(0))?;
    pu.step(&[0.0025, -0.0275, (-7.5f64).to_radians()])?;
    show(&pu, "pu", &out)?;
    Ok(())
}

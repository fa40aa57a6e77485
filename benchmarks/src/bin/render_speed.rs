//! What rendering costs (issue #18): colour frames per second at 256 × 256 on one core, for the
//! Peg-in-Hole scene (the target: at least 30) and Pick-Up, from the side and the wrist
//! camera; and what recording a one-step episode's frames costs its simulation, with and
//! without recording side by side in one run (alternating episode by episode, so that a load
//! on the machine slows both alike).
//!
//! * **Rendering.** The frames of `--episodes` executed episodes at the paper's optimum
//!   (preset `paper`, its noise, 30 frames per simulated second), each rendered once by a
//!   renderer that has seen the scene's shapes before (its tessellations cached, as in any
//!   episode after the first).
//! * **Recording.** Episodes per second of the same episodes with and without
//!   `set_frame_rate(Some(30.0))`.
//!
//! `cargo run --release -p bottlegym-benchmarks --bin render_speed [-- --episodes 20 --out benchmarks/results/render]`

use std::path::PathBuf;
use std::time::Instant;

use bottlegym_agents::paper::{PAPER_PIH_OPTIMUM, PAPER_PU_OPTIMUM};
use bottlegym_benchmarks::flag_or;
use bottlegym_env::prelude::*;
use bottlegym_env::render::CameraKind;

/// Frames per second of each camera over the episodes' frames, and episodes per second with and
/// without recording.
struct Figures {
    frames: usize,
    fps: Vec<(CameraKind, f64)>,
    plain_eps: f64,
    recorded_eps: f64,
}

fn measure(env: &mut dyn SceneEnv, action: &[f64], episodes: u64) -> Figures {
    let (mut plain_s, mut recorded_s) = (0.0, 0.0);
    let mut all = Vec::new();
    for seed in 0..episodes {
        for record in [false, true] {
            env.frame_rate(record.then_some(30.0));
            let t = Instant::now();
            env.run(seed, action);
            let dt = t.elapsed().as_secs_f64();
            if record {
                recorded_s += dt;
                all.extend(env.scene().frames());
            } else {
                plain_s += dt;
            }
        }
    }
    let target = env.scene().view_target();
    let mut fps = Vec::new();
    for camera in [CameraKind::Side, CameraKind::Wrist] {
        let mut renderer = Renderer::new(RenderConfig {
            camera,
            ..RenderConfig::default()
        })
        .expect("config");
        renderer.render(&all[0], &target);
        let t = Instant::now();
        let mut lit = 0usize;
        for s in &all {
            lit += renderer.render(s, &target).roles().iter().filter(|&&r| r != 0).count();
        }
        let secs = t.elapsed().as_secs_f64();
        assert!(lit > 0, "the frames show something");
        fps.push((camera, all.len() as f64 / secs));
    }
    Figures {
        frames: all.len(),
        fps,
        plain_eps: episodes as f64 / plain_s,
        recorded_eps: episodes as f64 / recorded_s,
    }
}

/// A one-step environment as this benchmark drives it.
trait SceneEnv {
    fn frame_rate(&mut self, fps: Option<f64>);
    fn run(&mut self, seed: u64, action: &[f64]);
    fn scene(&self) -> &dyn Scene;
}

impl<E: Env + Scene> SceneEnv for E {
    fn frame_rate(&mut self, fps: Option<f64>) {
        self.set_frame_rate(fps).expect("rate");
    }
    fn run(&mut self, seed: u64, action: &[f64]) {
        self.reset(Some(seed)).expect("reset");
        self.step(action).expect("step");
    }
    fn scene(&self) -> &dyn Scene {
        self
    }
}

fn main() {
    let episodes: u64 = flag_or("--episodes", 20);
    let out: PathBuf = flag_or("--out", PathBuf::from("benchmarks/results/render"));
    std::fs::create_dir_all(&out).expect("--out");
    let pih_action = [PAPER_PIH_OPTIMUM.x_pih_m, PAPER_PIH_OPTIMUM.phi_pih_deg.to_radians()];
    let pu_action = [
        PAPER_PU_OPTIMUM.h_pu_m,
        PAPER_PU_OPTIMUM.x_pu_m,
        PAPER_PU_OPTIMUM.phi_pu_deg.to_radians(),
    ];
    let mut pih = PegInHole::new(PegInHoleConfig::preset(Preset::Paper)).expect("env");
    let mut pu = PickUp::new(PickUpConfig::preset(Preset::Paper)).expect("env");
    let rows = [
        ("Peg-in-Hole", measure(&mut pih, &pih_action, episodes)),
        ("Pick-Up", measure(&mut pu, &pu_action, episodes)),
    ];
    let mut md = String::from(
        "# Rendering speed (issue #18)\n\n\
         `cargo run --release -p bottlegym-benchmarks --bin render_speed`: one thread, preset `paper` at the paper's \
         optima, 30 frames per simulated second, 256 × 256.\n\n\
         | task | frames | side camera, frames/s | wrist camera, frames/s | vs the 30 fps target | episodes/s without recording | with | recording's cost |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    for (name, f) in &rows {
        let slowest = f.fps.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
        md += &format!(
            "| {name} | {} | {:.0} | {:.0} | {:.1}× | {:.1} | {:.1} | {:.1} % |\n",
            f.frames,
            f.fps[0].1,
            f.fps[1].1,
            slowest / 30.0,
            f.plain_eps,
            f.recorded_eps,
            100.0 * (f.plain_eps / f.recorded_eps - 1.0),
        );
    }
    md += &format!(
        "\n{episodes} episodes per task; machine: {} threads available.\n",
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    print!("{md}");
    std::fs::write(out.join("render_speed.md"), &md).expect("write");
}

//! Short rendered clips of single episodes, for the reproduction's page: an animated GIF of one
//! episode at a parameter set, with its outcome.

use bottlegym_env::render::{RenderConfig, Scene};

use crate::sweep_task::SweepTask;
use crate::video::{VideoError, encode_gif, episode_frames};

/// The clips' rendering: small enough that a page of a dozen stays light (a few hundred kB
/// each), 15 frames per simulated second, the side camera, the contact force overlaid.
pub fn clip_render_config() -> RenderConfig {
    RenderConfig {
        width: 192,
        height: 192,
        fps: 15.0,
        force_overlay: true,
        ..RenderConfig::default()
    }
}

/// One rendered episode.
#[derive(Debug, Clone)]
pub struct Clip {
    /// Whether the episode succeeded.
    pub success: bool,
    /// Frames in the clip.
    pub frames: usize,
    /// Simulated seconds it shows.
    pub duration_s: f64,
    /// The animated GIF.
    pub gif: Vec<u8>,
}

/// Episode `seed` of `params` (SI, the task's lattice order) on `task`'s environment, rendered
/// with `config`: the same episode, outcome included, as a sweep or a robot set runs with that
/// seed (recording changes nothing the episode does).
pub fn clip<T: SweepTask>(task: &T, params: &[f64], seed: u64, config: RenderConfig) -> Result<Clip, VideoError>
where
    T::Env: Scene,
{
    let mut env = task.make_env()?;
    let fps = env.set_frame_rate(Some(config.fps))?.unwrap_or(config.fps);
    let record = task.run_episode(&mut env, params, seed)?;
    let frames = episode_frames(&env, config)?;
    let duration_s = env.frames().last().map_or(0.0, |s| s.t_s);
    Ok(Clip {
        success: record.success,
        frames: frames.len(),
        duration_s,
        gif: encode_gif(&frames, fps)?,
    })
}

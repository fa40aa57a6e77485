//! `--video`, `--camera`, `--video-fps`: an episode written as a video.

use std::path::PathBuf;

use bottlegym_env::render::{CameraKind, RenderConfig, Scene};
use clap::{Args, ValueEnum};

use crate::video;

/// Writing the episode as a video.
#[derive(Args)]
pub(super) struct VideoArgs {
    /// Write the episode as a video from `--camera`, the contact force drawn as a yellow line and
    /// bar: `.mp4` (needs ffmpeg: on PATH or in IMAGEIO_FFMPEG_EXE; without one, a `.gif` is
    /// written beside it) or `.gif`.
    #[arg(long, value_name = "PATH")]
    pub(super) video: Option<PathBuf>,
    /// The camera of `--video`: `side` (orbiting the hole or the bottle) or `wrist` (on the
    /// gripper).
    #[arg(long, value_enum, default_value_t = CameraArg::Side)]
    pub(super) camera: CameraArg,
    /// Frames per simulated second of `--video`, in (0, 240] (rounded to whole physics steps).
    #[arg(long, default_value_t = 30.0)]
    pub(super) video_fps: f64,
}

/// The camera, as typed on the command line (`bottlegym_env::render::CameraKind`).
#[derive(Clone, Copy, ValueEnum)]
pub(super) enum CameraArg {
    /// Orbits the task's focus.
    Side,
    /// Rides on the gripper.
    Wrist,
}

impl VideoArgs {
    /// Starts recording `env`'s episode when a video is asked for; returns the frame rate
    /// recorded (a whole number of physics steps per frame).
    pub(super) fn prepare(&self, env: &mut dyn Scene) -> Result<Option<f64>, String> {
        let Some(path) = &self.video else {
            return Ok(None);
        };
        video::check_path(path).map_err(|e| e.to_string())?;
        env.set_frame_rate(Some(self.video_fps))
            .map_err(|e| format!("--video-fps: {e}"))
    }

    /// Writes the episode recorded at `fps`, and says where to stderr (stdout stays the report).
    pub(super) fn write(&self, env: &dyn Scene, fps: Option<f64>) -> Result<(), String> {
        let (Some(path), Some(fps)) = (&self.video, fps) else {
            return Ok(());
        };
        let config = RenderConfig {
            camera: match self.camera {
                CameraArg::Side => CameraKind::Side,
                CameraArg::Wrist => CameraKind::Wrist,
            },
            fps,
            ..RenderConfig::default()
        };
        let frames = video::episode_frames(env, config).map_err(|e| e.to_string())?;
        let written = video::write_video(path, &frames, fps).map_err(|e| e.to_string())?;
        eprintln!("video: {} ({} frames at {fps:.1} fps)", written.display(), frames.len());
        Ok(())
    }
}

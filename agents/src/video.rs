//! Episode videos: the frames of a rendered episode as an MP4 (through an `ffmpeg` found on the
//! machine) or, where there is none, an animated GIF.
//!
//! `ffmpeg` is looked for as the `IMAGEIO_FFMPEG_EXE` environment variable says (the convention
//! of Python's imageio, whose `imageio-ffmpeg` wheel carries one), then on `PATH`.
//!
//! ```
//! use bottlegym_agents::video::{encode_gif, episode_frames};
//! use bottlegym_env::prelude::*;
//!
//! let mut env = PegInHole::new(PegInHoleConfig::default()).unwrap();
//! let render = RenderConfig { width: 64, height: 64, fps: 10.0, ..RenderConfig::default() };
//! env.set_frame_rate(Some(render.fps)).unwrap();
//! env.reset(Some(0)).unwrap();
//! env.step(&[0.0035, 5f64.to_radians()]).unwrap();
//! let frames = episode_frames(&env, render).unwrap();
//! let gif = encode_gif(&frames, 10.0).unwrap();
//! assert_eq!(&gif[..6], b"GIF89a");
//! ```

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use bottlegym_env::render::{Frame, RenderConfig, Renderer, Scene};

/// Why a video was not written.
#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    /// No frames to write.
    #[error("the episode has no frames to write")]
    Empty,
    /// The file's name does not say what to write.
    #[error("video path {path}: the extension must be .mp4 or .gif")]
    Extension {
        /// The path given.
        path: PathBuf,
    },
    /// The renderer's settings were refused.
    #[error(transparent)]
    Render(#[from] bottlegym_env::EnvError),
    /// Reading or writing failed.
    #[error("{context}: {source}")]
    Io {
        /// What was being done.
        context: String,
        /// The error.
        source: std::io::Error,
    },
    /// The GIF encoder failed.
    #[error("GIF encoding: {0}")]
    Gif(String),
    /// ffmpeg ran and failed.
    #[error("ffmpeg ({exe}) failed: {stderr}")]
    Ffmpeg {
        /// The executable.
        exe: PathBuf,
        /// What it said.
        stderr: String,
    },
}

fn io(context: impl Into<String>) -> impl FnOnce(std::io::Error) -> VideoError {
    let context = context.into();
    move |source| VideoError::Io { context, source }
}

/// Renders every frame `scene` shows (a one-step environment's executed episode, recorded at
/// `config.fps`: set it with [`Scene::set_frame_rate`] before the step) with the contact force
/// overlaid.
pub fn episode_frames(scene: &dyn Scene, config: RenderConfig) -> Result<Vec<Frame>, VideoError> {
    let mut renderer = Renderer::new(RenderConfig {
        force_overlay: true,
        ..config
    })?;
    let target = scene.view_target();
    Ok(scene.frames().iter().map(|s| renderer.render(s, &target)).collect())
}

/// An animated GIF of `frames` at `fps` (GIF delays are whole hundredths of a second: 30 fps
/// plays at 33), looping.
pub fn encode_gif(frames: &[Frame], fps: f64) -> Result<Vec<u8>, VideoError> {
    let first = frames.first().ok_or(VideoError::Empty)?;
    let (w, h) = (
        u16::try_from(first.width()).map_err(|e| VideoError::Gif(e.to_string()))?,
        u16::try_from(first.height()).map_err(|e| VideoError::Gif(e.to_string()))?,
    );
    let delay = (100.0 / fps).round().clamp(1.0, 65535.0) as u16;
    let mut out = Vec::new();
    {
        let mut encoder = gif::Encoder::new(&mut out, w, h, &[]).map_err(|e| VideoError::Gif(e.to_string()))?;
        encoder
            .set_repeat(gif::Repeat::Infinite)
            .map_err(|e| VideoError::Gif(e.to_string()))?;
        for f in frames {
            // Speed 10 of NeuQuant's 1-30: the scene has a handful of flat-shaded colours.
            let mut frame = gif::Frame::from_rgb_speed(w, h, f.rgb(), 10);
            frame.delay = delay;
            encoder
                .write_frame(&frame)
                .map_err(|e| VideoError::Gif(e.to_string()))?;
        }
    }
    Ok(out)
}

/// The `ffmpeg` to encode MP4 with, if the machine has one.
pub fn find_ffmpeg() -> Option<PathBuf> {
    if let Some(exe) = std::env::var_os("IMAGEIO_FFMPEG_EXE").map(PathBuf::from)
        && exe.is_file()
    {
        return Some(exe);
    }
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join("ffmpeg"))
        .find(|p| p.is_file())
}

/// Checks that `path` names a video this module writes (`.mp4` or `.gif`), before an episode
/// is run for it.
pub fn check_path(path: &Path) -> Result<(), VideoError> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("mp4" | "gif") => Ok(()),
        _ => Err(VideoError::Extension {
            path: path.to_path_buf(),
        }),
    }
}

/// Writes `frames` at `fps` to `path`: `.mp4` through ffmpeg (H.264, yuv420p), or, without
/// ffmpeg, a GIF beside it (`path` with `.gif`); `.gif` as a GIF. Returns the file written.
pub fn write_video(path: &Path, frames: &[Frame], fps: f64) -> Result<PathBuf, VideoError> {
    if frames.is_empty() {
        return Err(VideoError::Empty);
    }
    let ext = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let gif_at = |p: &Path| -> Result<PathBuf, VideoError> {
        std::fs::write(p, encode_gif(frames, fps)?).map_err(io(format!("writing {}", p.display())))?;
        Ok(p.to_path_buf())
    };
    match ext.as_deref() {
        Some("gif") => gif_at(path),
        Some("mp4") => match find_ffmpeg() {
            Some(exe) => write_mp4(&exe, path, frames, fps),
            None => gif_at(&path.with_extension("gif")),
        },
        _ => Err(VideoError::Extension {
            path: path.to_path_buf(),
        }),
    }
}

fn write_mp4(exe: &Path, path: &Path, frames: &[Frame], fps: f64) -> Result<PathBuf, VideoError> {
    let (w, h) = (frames[0].width(), frames[0].height());
    let mut child = Command::new(exe)
        .args(["-y", "-loglevel", "error", "-f", "rawvideo", "-pix_fmt", "rgb24", "-s"])
        .arg(format!("{w}x{h}"))
        .arg("-r")
        .arg(format!("{fps}"))
        .args(["-i", "-", "-an", "-c:v", "libx264", "-pix_fmt", "yuv420p"])
        // yuv420p wants even sizes.
        .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
        .arg(path)
        .stdin(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(io(format!("starting {}", exe.display())))?;
    {
        let mut stdin = child.stdin.take().expect("piped");
        for f in frames {
            stdin.write_all(f.rgb()).map_err(io("piping frames to ffmpeg"))?;
        }
    }
    let out = child.wait_with_output().map_err(io("waiting for ffmpeg"))?;
    if !out.status.success() {
        return Err(VideoError::Ffmpeg {
            exe: exe.to_path_buf(),
            stderr: String::from_utf8_lossy(&out.stderr).trim().to_owned(),
        });
    }
    Ok(path.to_path_buf())
}

//! `--noise` and the `--*-error` flags of a fixed error: the perception noise of one run.

use bottlegym_env::noise::{MAX_FIXED_POSITION_M, MAX_FIXED_ROTATION_DEG};
use bottlegym_env::{FrameNoise, NoiseModel, PegInHoleConfig, PickUpConfig};
use clap::{Args, ValueEnum};

use super::check_flag;

/// Perception noise model, as typed on the command line.
#[derive(Clone, Copy, ValueEnum)]
pub(super) enum Noise {
    /// One random axis per frame (paper §3.3).
    Paper,
    /// Gaussian along all three axes.
    Isotropic,
    /// Exact perception.
    None,
    /// The same error in every episode, given with the `--*-error` flags (zero without them).
    Fixed,
}

impl From<Noise> for NoiseModel {
    fn from(n: Noise) -> Self {
        match n {
            Noise::Paper => NoiseModel::Paper,
            Noise::Isotropic => NoiseModel::Isotropic,
            Noise::None => NoiseModel::None,
            Noise::Fixed => NoiseModel::Fixed,
        }
    }
}

/// The perception noise of a Peg-in-Hole run.
#[derive(Args)]
pub(super) struct PegInHoleNoiseArgs {
    /// Perception noise model.
    #[arg(long, value_enum, default_value_t = Noise::Paper)]
    pub(super) noise: Noise,
    /// With `--noise fixed`: the error of the perceived hole frame, X,Y,Z,RX,RY,RZ: an offset in m
    /// and a rotation vector in degrees, both in the hole frame's own axes.
    #[arg(long, allow_hyphen_values = true, value_name = FIXED_ERROR)]
    pub(super) hole_error: Option<String>,
    /// With `--noise fixed`: the error of the perceived bottle-in-gripper frame (m, degrees).
    #[arg(long, allow_hyphen_values = true, value_name = FIXED_ERROR)]
    pub(super) bottle_error: Option<String>,
}

impl PegInHoleNoiseArgs {
    /// Sets the noise model and the fixed errors of `cfg`.
    pub(super) fn apply(&self, cfg: &mut PegInHoleConfig) -> Result<(), String> {
        let n = &mut cfg.noise;
        n.model = self.noise.into();
        set_fixed_errors(
            self.noise,
            [
                ("--hole-error", &self.hole_error, &mut n.hole),
                ("--bottle-error", &self.bottle_error, &mut n.bottle),
            ],
        )
    }
}

/// The perception noise of a Pick-Up run.
#[derive(Args)]
pub(super) struct PickUpNoiseArgs {
    /// Perception noise model.
    #[arg(long, value_enum, default_value_t = Noise::Paper)]
    pub(super) noise: Noise,
    /// With `--noise fixed`: the error of the gripper's TCP (the true TCP is the commanded one
    /// moved by it), X,Y,Z,RX,RY,RZ in m and degrees, in the TCP frame's own axes.
    #[arg(long, allow_hyphen_values = true, value_name = FIXED_ERROR)]
    pub(super) gripper_error: Option<String>,
    /// With `--noise fixed`: the error of the perceived bottle frame (m, degrees).
    #[arg(long, allow_hyphen_values = true, value_name = FIXED_ERROR)]
    pub(super) bottle_error: Option<String>,
}

impl PickUpNoiseArgs {
    /// Sets the noise model and the fixed errors of `cfg`.
    pub(super) fn apply(&self, cfg: &mut PickUpConfig) -> Result<(), String> {
        let n = &mut cfg.noise;
        n.model = self.noise.into();
        set_fixed_errors(
            self.noise,
            [
                ("--gripper-error", &self.gripper_error, &mut n.gripper),
                ("--bottle-error", &self.bottle_error, &mut n.bottle),
            ],
        )
    }
}

/// The value of a `--*-error` flag.
const FIXED_ERROR: &str = "X,Y,Z,RX,RY,RZ";

/// Sets the fixed error of each frame whose flag was given (`(flag, text, frame)`).
fn set_fixed_errors(noise: Noise, frames: [(&str, &Option<String>, &mut FrameNoise); 2]) -> Result<(), String> {
    for (flag, text, frame) in frames {
        set_fixed_error(flag, text.as_deref(), noise, frame)?;
    }
    Ok(())
}

/// Sets `frame`'s fixed error from the text of `flag`, if given; only `--noise fixed` uses it.
fn set_fixed_error(flag: &str, text: Option<&str>, noise: Noise, frame: &mut FrameNoise) -> Result<(), String> {
    let Some(text) = text else { return Ok(()) };
    if !matches!(noise, Noise::Fixed) {
        return Err(format!(
            "{flag} needs --noise fixed: only the fixed noise model uses a given error"
        ));
    }
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 6 {
        return Err(format!(
            "{flag} takes 6 comma-separated numbers X,Y,Z,RX,RY,RZ (m and degrees), got {} in '{text}'",
            parts.len()
        ));
    }
    for (i, part) in parts.iter().enumerate() {
        let value: f64 = part
            .parse()
            .map_err(|_| format!("{flag}: '{part}' is not a number (X,Y,Z,RX,RY,RZ in m and degrees)"))?;
        let (max, unit) = if i < 3 {
            (MAX_FIXED_POSITION_M, "m")
        } else {
            (MAX_FIXED_ROTATION_DEG, "°")
        };
        check_flag(&format!("{flag} component {}", i + 1), value, [-max, max], unit)?;
        frame.fixed_error[i] = value;
    }
    Ok(())
}

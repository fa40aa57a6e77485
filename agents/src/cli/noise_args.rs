//! `--noise` and the `--*-error` flags of a fixed error: the perception noise of one run.

use bottlegym_env::NoiseModel;
use bottlegym_env::options::Keywords;
use clap::{Args, ValueEnum};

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
    /// The visual servo's last marker readings (§3.1; `[noise.servo]` sets the loop).
    Servo,
}

impl From<Noise> for NoiseModel {
    fn from(n: Noise) -> Self {
        match n {
            Noise::Paper => NoiseModel::Paper,
            Noise::Isotropic => NoiseModel::Isotropic,
            Noise::None => NoiseModel::None,
            Noise::Fixed => NoiseModel::Fixed,
            Noise::Servo => NoiseModel::Servo,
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
    /// The noise model and the fixed errors, as keywords.
    pub(super) fn keywords(&self) -> Result<Keywords, String> {
        noise_keywords(
            self.noise,
            [
                ("hole", self.hole_error.as_deref()),
                ("bottle", self.bottle_error.as_deref()),
            ],
        )
    }
}

/// The perception noise of a deposit run: the model, for both actions (a fixed error is set per
/// action in `--config`'s `[pick_up.noise]` and `[peg_in_hole.noise]` tables).
#[derive(Args)]
pub(super) struct DepositNoiseArgs {
    /// Perception noise model of both actions (absent: the preset's, or what `--config` sets).
    #[arg(long, value_enum)]
    pub(super) noise: Option<Noise>,
}

impl DepositNoiseArgs {
    /// The noise model, as keywords.
    pub(super) fn keywords(&self) -> Keywords {
        Keywords::default().noise_model(self.noise.map(NoiseModel::from))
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
    /// The noise model and the fixed errors, as keywords.
    pub(super) fn keywords(&self) -> Result<Keywords, String> {
        noise_keywords(
            self.noise,
            [
                ("gripper", self.gripper_error.as_deref()),
                ("bottle", self.bottle_error.as_deref()),
            ],
        )
    }
}

/// `noise` and the fixed errors of the two frames `errors` (the frame, the text of its
/// `--FRAME-error` flag), as keywords.
fn noise_keywords(noise: Noise, errors: [(&str, Option<&str>); 2]) -> Result<Keywords, String> {
    errors
        .into_iter()
        .try_fold(Keywords::new().noise_model(Some(noise.into())), |keywords, (frame, text)| {
            Ok(keywords.fixed_error(frame, parse_fixed_error(&format!("--{frame}-error"), text)?))
        })
}

/// The value of a `--*-error` flag.
const FIXED_ERROR: &str = "X,Y,Z,RX,RY,RZ";

/// The six numbers of `flag`'s text, if given; their ranges and their need of `--noise fixed`
/// are the keywords' to check ([`Keywords::layer`]).
fn parse_fixed_error(flag: &str, text: Option<&str>) -> Result<Option<[f64; 6]>, String> {
    let Some(text) = text else { return Ok(None) };
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != 6 {
        return Err(format!(
            "{flag} takes 6 comma-separated numbers X,Y,Z,RX,RY,RZ (m and degrees), got {} in '{text}'",
            parts.len()
        ));
    }
    let mut error = [0.0; 6];
    for (value, part) in error.iter_mut().zip(&parts) {
        *value = part
            .parse()
            .map_err(|_| format!("{flag}: '{part}' is not a number (X,Y,Z,RX,RY,RZ in m and degrees)"))?;
    }
    Ok(Some(error))
}

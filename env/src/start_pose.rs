//! Where visual servoing left the gripper: a per-episode spread around a nominal start pose.
//!
//! The start pose only enters the observation (the perceived target relative to the gripper); the
//! action itself is planned from the perceived target. Drawing it per episode keeps the
//! observation from giving the perception error away.

use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::{Result, check_range};
use crate::math::{Iso, Vec3};

/// The spread of the gripper's start pose, drawn uniformly per episode.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(default, deny_unknown_fields)]
pub struct StartPoseSpread {
    /// Half-width of the uniform offset along each world axis.
    pub position_range_m: f64,
    /// Half-width of the uniform rotation about the vertical.
    pub yaw_range_deg: f64,
}

impl Default for StartPoseSpread {
    fn default() -> Self {
        Self {
            position_range_m: 0.02,
            yaw_range_deg: 5.0,
        }
    }
}

impl StartPoseSpread {
    /// Checks both half-widths.
    pub fn validate(&self, path: &str) -> Result<()> {
        check_range(&format!("{path}.position_range_m"), self.position_range_m, 0.0, 0.2)?;
        check_range(&format!("{path}.yaw_range_deg"), self.yaw_range_deg, 0.0, 180.0)
    }

    /// Draws a start pose around `nominal` (offset in the world frame, yaw about the world's
    /// vertical). Always draws four numbers, so later draws do not depend on the spread.
    pub fn sample<R: Rng + ?Sized>(&self, nominal: &Iso, rng: &mut R) -> Iso {
        let mut uniform = |half: f64| {
            let u: f64 = rng.random_range(-1.0..=1.0);
            u * half
        };
        let p = self.position_range_m;
        let offset = Vec3::new(uniform(p), uniform(p), uniform(p));
        let yaw = uniform(self.yaw_range_deg.to_radians());
        Iso::new(offset, Vec3::new(0.0, 0.0, yaw)) * nominal
    }
}

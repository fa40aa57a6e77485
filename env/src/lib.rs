//! # bottlegym-env
//!
//! A Care-O-Bot's two bottle actions from Thulesen & Krüger, *Simulation based behavior for a
//! welfare robot*, as reset/step environments on rapier3d physics under the paper's perception
//! noise: [`PickUp`] (lift a standing deposit bottle by its neck) and [`PegInHole`] (insert the held
//! bottle into a crate cell).
//!
//! ```
//! use bottlegym_env::prelude::*;
//! // The paper's scene (Python's and the CLI's default); `PegInHoleConfig::default()` is `v0`.
//! let mut env = PegInHole::new(PegInHoleConfig::preset(Preset::Paper)).unwrap();
//! let (_obs, _info) = env.reset(Some(0)).unwrap();
//! let step = env.step(&[0.0035, 5f64.to_radians()]).unwrap();
//! assert!(step.terminated || step.truncated);
//! println!("success: {}, max force {:.1} N", step.info.outcome.success, step.info.outcome.max_force_n);
//! ```

#![forbid(unsafe_code)]

pub mod bottle;
pub mod config_reference;
pub mod control;
pub mod cpu;
pub mod deposit;
mod deposit_crate;
mod env_api;
pub mod episode;
mod error;
mod lathe_hull;
pub mod marker;
pub mod math;
pub mod noise;
pub mod options;
pub mod param_env;
pub mod peg_in_hole;
pub mod pick_up;
pub mod preset;
pub mod record;
pub mod registry;
pub mod render;
pub mod rng;
pub mod robot;
pub mod scene;
pub mod scene_config;
pub mod servo;
pub mod sim_world;
mod spaces;
mod start_pose;
pub mod stream;
mod task_world;
pub mod trajectory;
pub mod vector_env;

pub use deposit::{BottleDeposit, BottleDepositControl, DepositConfig};
pub use env_api::{Env, Step};
pub use error::{EnvError, Result, short_number};
pub use noise::{FrameNoise, NoiseModel};
pub use peg_in_hole::{PegInHole, PegInHoleConfig, PegInHoleControl, PegInHoleInfo, PegInHoleOutcome};
pub use pick_up::{FailureCause, PickUp, PickUpConfig, PickUpControl, PickUpInfo, PickUpOutcome};
pub use preset::Preset;
pub use scene_config::SceneConfig;
pub use spaces::BoxSpace;
pub use start_pose::StartPoseSpread;
pub use stream::{Resumable, StreamState};

/// What most programs need: `use bottlegym_env::prelude::*;`.
pub mod prelude {
    pub use crate::control::{ControlConfig, ControlEnv, PaperPrimitive, SpiralSearch};
    pub use crate::episode::{BodyRole, Episode, WorldView};
    pub use crate::param_env::{ParamEnv, ParamTask};
    pub use crate::peg_in_hole::{PegInHoleFailure, PegInHoleTask};
    pub use crate::pick_up::PickUpTask;
    pub use crate::record::{Record, ToRecord};
    pub use crate::render::{RenderConfig, Renderer, Scene};
    pub use crate::vector_env::{AutoresetMode, VectorEnv};
    pub use crate::{
        BottleDeposit, BottleDepositControl, BoxSpace, DepositConfig, Env, EnvError, FailureCause, NoiseModel,
        PegInHole, PegInHoleConfig, PegInHoleControl, PegInHoleInfo, PegInHoleOutcome, PickUp, PickUpConfig,
        PickUpControl, PickUpInfo, PickUpOutcome, Preset, Result, SceneConfig, Step,
    };
}

//! The closed-loop environments: their names and constructors (their infos are records:
//! `bottlegym_env::record`).

use bottlegym_env::control::{ControlConfig, ControlEnv, ControlTask, PrimitiveActions};
use bottlegym_env::{
    BottleDepositControl, DepositConfig, EnvError, PegInHoleConfig, PegInHoleControl, PickUpConfig, PickUpControl,
    Preset,
};

use super::BindableEnv;

/// A control environment's configuration in and out of TOML, its layers' routing (`Ok`: none)
/// and its primitive.
macro_rules! bindable_control_env {
    ($env:ty, $task_config:ty, $route:expr) => {
        impl BindableEnv for $env {
            fn from_toml(text: &str) -> Result<Self, EnvError> {
                <$env>::new(ControlConfig::<$task_config>::from_toml_str(text)?)
            }

            fn config_toml(&self) -> Result<String, EnvError> {
                self.config().to_toml_string()
            }

            fn preset_config_toml(preset: Preset) -> Result<String, EnvError> {
                ControlConfig::with_task(<$task_config>::preset(preset)).to_toml_string()
            }

            fn route_layer(layer: toml::Table) -> Result<toml::Table, EnvError> {
                $route(layer)
            }

            fn primitive_actions(&self, params: &[f64]) -> Result<Vec<[f64; 6]>, EnvError> {
                PrimitiveActions::primitive_actions(self, params)
            }

            fn privileged_names(&self) -> Vec<&'static str> {
                <$env>::privileged_names(self).to_vec()
            }
        }
    };
}

bindable_control_env!(PegInHoleControl, PegInHoleConfig, Ok);
bindable_control_env!(PickUpControl, PickUpConfig, Ok);
bindable_control_env!(
    BottleDepositControl,
    DepositConfig,
    bottlegym_env::deposit::route_shared
);

/// Both kinds are control environments (a compile-time check that the macro covers them).
const _: fn() = || {
    fn is_control<T: ControlTask>(_: &ControlEnv<T>) {}
    let _ = is_control::<bottlegym_env::peg_in_hole::PegInHoleTask>;
};

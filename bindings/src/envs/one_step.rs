//! The one-step environments and the deposit (a parameterised action a step): their
//! constructors and configurations (their infos are records:
//! `bottlegym_env::record`).

use bottlegym_env::{BottleDeposit, DepositConfig, EnvError, PegInHole, PegInHoleConfig, PickUp, PickUpConfig, Preset};

use super::{BindableEnv, to_toml};

/// A one-step environment's configuration in and out of TOML.
macro_rules! bindable_one_step_env {
    ($env:ty, $config:ty) => {
        bindable_one_step_env!($env, $config, Ok);
    };
    ($env:ty, $config:ty, $route:expr) => {
        impl BindableEnv for $env {
            fn from_toml(text: &str) -> Result<Self, EnvError> {
                <$env>::new(<$config>::from_toml_str(text)?)
            }

            fn config_toml(&self) -> Result<String, EnvError> {
                to_toml(self.config())
            }

            fn preset_config_toml(preset: Preset) -> Result<String, EnvError> {
                to_toml(&<$config>::preset(preset))
            }

            fn route_layer(layer: toml::Table) -> Result<toml::Table, EnvError> {
                $route(layer)
            }
        }
    };
}

bindable_one_step_env!(PegInHole, PegInHoleConfig);
bindable_one_step_env!(PickUp, PickUpConfig);
bindable_one_step_env!(BottleDeposit, DepositConfig, bottlegym_env::deposit::route_shared);

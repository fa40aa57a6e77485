//! Pick-Up: its name and its constructor (its infos are records: `bottlegym_env::record`).

use bottlegym_env::{EnvError, PickUp, PickUpConfig, Preset};

use super::{BindableEnv, to_toml};

impl BindableEnv for PickUp {
    fn from_toml(text: &str) -> Result<Self, EnvError> {
        PickUp::new(PickUpConfig::from_toml_str(text)?)
    }

    fn config_toml(&self) -> Result<String, EnvError> {
        to_toml(self.config())
    }

    fn preset_config_toml(preset: Preset) -> Result<String, EnvError> {
        to_toml(&PickUpConfig::preset(preset))
    }
}

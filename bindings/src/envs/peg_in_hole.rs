//! Peg-in-Hole: its name and its constructor (its infos are records: `bottlegym_env::record`).

use bottlegym_env::{EnvError, PegInHole, PegInHoleConfig, Preset};

use super::{BindableEnv, to_toml};

impl BindableEnv for PegInHole {
    fn from_toml(text: &str) -> Result<Self, EnvError> {
        PegInHole::new(PegInHoleConfig::from_toml_str(text)?)
    }

    fn config_toml(&self) -> Result<String, EnvError> {
        to_toml(self.config())
    }

    fn preset_config_toml(preset: Preset) -> Result<String, EnvError> {
        to_toml(&PegInHoleConfig::preset(preset))
    }
}

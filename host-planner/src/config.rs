//! The planner's TOML configuration: one section per stage, every field optional (defaults are
//! the paper's numbers), unknown fields refused so a typo is an error rather than silently ignored.
//!
//! ```toml
//! [budget]
//! n_ph = 3
//! [roadmap]
//! grid_m = 0.01
//! ```

use crate::budget::BudgetParams;
use crate::roadmap::RoadmapParams;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// The whole configuration. Each stage reads its own section.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// `[budget]`: the error budget (et1).
    pub budget: BudgetParams,
    /// `[roadmap]`: buffer, Voronoi and filtering.
    pub roadmap: RoadmapParams,
}

/// A configuration file that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file could not be read.
    #[error("cannot read config {path}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not valid TOML for [`Config`] (unknown field, wrong type...).
    #[error("bad config {path}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// The TOML error, which names the field and line.
        source: Box<toml::de::Error>,
    },
}

impl Config {
    /// Parses a configuration from TOML text.
    pub fn from_toml_str(text: &str) -> Result<Config, toml::de::Error> {
        toml::from_str(text)
    }

    /// Reads and parses a TOML configuration file.
    pub fn from_file(path: &Path) -> Result<Config, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Config::from_toml_str(&text).map_err(|source| ConfigError::Parse {
            path: path.to_path_buf(),
            source: Box::new(source),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_toml_is_the_default_and_unknown_fields_are_refused() {
        assert_eq!(Config::from_toml_str("").unwrap(), Config::default());
        let c = Config::from_toml_str("[budget]\nn_ph = 4.0\n").unwrap();
        assert_eq!(c.budget.n_ph, 4.0);
        let e = Config::from_toml_str("[budget]\nnph = 4.0\n").unwrap_err();
        assert!(e.to_string().contains("nph"), "{e}");
        assert!(Config::from_toml_str("[budgt]\n").is_err());
    }
}

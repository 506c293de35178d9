//! A sweep spec (docs/sweeps.md): the TOML file `axode sweep` runs.

use std::path::Path;

use super::{GridAxis, GridKey, SweepError};

/// A Monte Carlo study as its file names it, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// Scene names or paths, as written.
    pub scenes: Vec<String>,
    /// Seeds, in the order written (a range "1..30" is inclusive).
    pub seeds: Vec<u64>,
    /// Method configurations as the command line writes them (`paper:epsilon_mm=8`), parameter
    /// lists expanded.
    pub methods: Vec<String>,
    /// The grid's axes, in [`GridKey::ALL`] order.
    pub grid: Vec<GridAxis>,
}

impl SweepSpec {
    pub fn load(path: &Path) -> Result<Self, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|source| SweepError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text, path)
    }

    pub fn from_toml_str(text: &str, path: &Path) -> Result<Self, SweepError> {
        todo!()
    }

    /// The grid's keys, in column order.
    pub fn grid_keys(&self) -> Vec<GridKey> {
        self.grid.iter().map(|a| a.key).collect()
    }
}

//! A sweep's plan: every trial its spec asks for (scene × grid point × seed, in that order),
//! the method configurations each is scored with, and the shards that split it.

use std::path::Path;

use super::{points_for, GridKey, GridPoint, SweepError, SweepSpec};
use crate::method::MethodConfig;
use crate::scenario::{Catalogue, Scenario};

/// One trial of the plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedTrial {
    /// Its place in the plan, from 0: the `trial` column of trials.csv.
    pub index: usize,
    /// Index into [`Plan::scenes`].
    pub scene: usize,
    pub point: GridPoint,
    pub seed: u64,
}

/// What a spec asks for, checked: its scenes loaded, its methods resolved, every grid point
/// applied once.
#[derive(Debug, Clone)]
pub struct Plan {
    pub scenes: Vec<Scenario>,
    pub methods: Vec<MethodConfig>,
    pub grid_keys: Vec<GridKey>,
    pub trials: Vec<PlannedTrial>,
}

impl Plan {
    /// The plan of `spec` (read from `spec_path`), its scenes from `catalogue`.
    ///
    /// # Errors
    /// A scene that does not load, a method that is not registered or twice the same
    /// configuration, a grid value a scene cannot take.
    pub fn new(
        spec: &SweepSpec,
        spec_path: &Path,
        catalogue: &Catalogue,
    ) -> Result<Self, SweepError> {
        let scenes = spec
            .scenes
            .iter()
            .map(|name| {
                catalogue.load(name).map_err(|source| SweepError::Scene {
                    spec: spec_path.to_path_buf(),
                    source: Box::new(source),
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let methods = spec
            .methods
            .iter()
            .enumerate()
            .map(|(i, text)| {
                MethodConfig::parse(text).map_err(|source| match spec.method_origins.get(i) {
                    Some(at) => SweepError::Invalid {
                        path: spec_path.to_path_buf(),
                        field: at.field.clone(),
                        line: at.line,
                        column: at.column,
                        message: source.to_string(),
                    },
                    None => SweepError::Method {
                        spec: spec_path.to_path_buf(),
                        source,
                    },
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        for (i, m) in methods.iter().enumerate() {
            if let Some(j) = methods[..i].iter().position(|o| o.label() == m.label()) {
                return Err(SweepError::Other {
                    message: format!(
                        "{}: methods {:?} and {:?} are the same configuration ({})",
                        spec_path.display(),
                        spec.methods[j],
                        spec.methods[i],
                        m.label()
                    ),
                });
            }
        }
        let mut trials = Vec::new();
        for (s, scenario) in scenes.iter().enumerate() {
            for point in points_for(&spec.grid, scenario) {
                point.apply(scenario)?;
                for &seed in &spec.seeds {
                    trials.push(PlannedTrial {
                        index: trials.len(),
                        scene: s,
                        point: point.clone(),
                        seed,
                    });
                }
            }
        }
        Ok(Self {
            scenes,
            methods,
            grid_keys: spec.grid_keys(),
            trials,
        })
    }

    /// The rows a trial of scene `s` has: one per method configuration and segment.
    pub fn rows_per_trial(&self, s: usize) -> usize {
        self.methods.len() * self.scenes[s].robot.n_segments()
    }

    /// The (method, params) pairs in the spec's order, as trials.csv writes them.
    pub fn configs(&self) -> Vec<(String, String)> {
        self.methods
            .iter()
            .map(|m| (m.info.name.to_string(), m.params.text()))
            .collect()
    }

    /// The grid's column names.
    pub fn grid_columns(&self) -> Vec<&'static str> {
        self.grid_keys.iter().map(|k| k.name()).collect()
    }
}

/// The I-th of N disjoint parts of a plan: trials whose index is I − 1 modulo N, so every part
/// gets a share of every scene.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based.
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// Parses `I/N` (1 ≤ I ≤ N).
    pub fn parse(text: &str) -> Result<Self, String> {
        let bad = || format!("expected I/N with 1 ≤ I ≤ N, such as 2/8, got {text:?}");
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if index == 0 || index > count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    pub fn holds(&self, trial: usize) -> bool {
        trial % self.count == self.index - 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

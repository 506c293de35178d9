//! Where named scenes come from: a directory the user names (`--scenes DIR`, or the
//! `AXODE_SCENES` environment variable), or else the catalogue shipped inside the binary, so
//! that `axode run single-seg2` works from any directory and after `cargo install`.

use std::path::{Path, PathBuf};

use super::error::ScenarioError;
use super::model::Scenario;

/// The environment variable that points at a user's own scene directory.
pub const SCENES_ENV: &str = "AXODE_SCENES";

/// Where the embedded files pretend to live: the checkout's own `scenes/`, so a results
/// document names the same robot file whether a scene came from the binary or the checkout.
pub const EMBEDDED_ROOT: &str = "scenes";

/// The shipped scenes and robots (paths relative to `scenes/`), compiled in. A test keeps this
/// list equal to the checkout's `scenes/*.toml` and `scenes/robots/*.toml`.
pub const EMBEDDED: &[(&str, &str)] = &[
    (
        "desectbot-contact.toml",
        include_str!("../../scenes/desectbot-contact.toml"),
    ),
    (
        "desectbot-decoupling.toml",
        include_str!("../../scenes/desectbot-decoupling.toml"),
    ),
    (
        "desectbot-free.toml",
        include_str!("../../scenes/desectbot-free.toml"),
    ),
    (
        "desectbot-rod-seg1.toml",
        include_str!("../../scenes/desectbot-rod-seg1.toml"),
    ),
    (
        "desectbot-rod-seg2.toml",
        include_str!("../../scenes/desectbot-rod-seg2.toml"),
    ),
    (
        "desectbot-insert-roll.toml",
        include_str!("../../scenes/desectbot-insert-roll.toml"),
    ),
    (
        "desectbot-semicircle.toml",
        include_str!("../../scenes/desectbot-semicircle.toml"),
    ),
    (
        "desectbot-square.toml",
        include_str!("../../scenes/desectbot-square.toml"),
    ),
    (
        "free-motion.toml",
        include_str!("../../scenes/free-motion.toml"),
    ),
    (
        "kastner-wall-x.toml",
        include_str!("../../scenes/kastner-wall-x.toml"),
    ),
    (
        "kastner-wall-xyz.toml",
        include_str!("../../scenes/kastner-wall-xyz.toml"),
    ),
    (
        "kastner-wall-y.toml",
        include_str!("../../scenes/kastner-wall-y.toml"),
    ),
    (
        "kastner-wall-z.toml",
        include_str!("../../scenes/kastner-wall-z.toml"),
    ),
    (
        "localize-seg1-disk4.toml",
        include_str!("../../scenes/localize-seg1-disk4.toml"),
    ),
    (
        "localize-seg1-disk5.toml",
        include_str!("../../scenes/localize-seg1-disk5.toml"),
    ),
    (
        "localize-seg1.toml",
        include_str!("../../scenes/localize-seg1.toml"),
    ),
    (
        "localize-seg2-disk2.toml",
        include_str!("../../scenes/localize-seg2-disk2.toml"),
    ),
    (
        "localize-seg2-disk4.toml",
        include_str!("../../scenes/localize-seg2-disk4.toml"),
    ),
    (
        "localize-seg2-disk5.toml",
        include_str!("../../scenes/localize-seg2-disk5.toml"),
    ),
    (
        "localize-seg2.toml",
        include_str!("../../scenes/localize-seg2.toml"),
    ),
    (
        "localize-seg3-disk2.toml",
        include_str!("../../scenes/localize-seg3-disk2.toml"),
    ),
    (
        "localize-seg3-disk4.toml",
        include_str!("../../scenes/localize-seg3-disk4.toml"),
    ),
    (
        "localize-seg3.toml",
        include_str!("../../scenes/localize-seg3.toml"),
    ),
    (
        "multi-seg1-seg2.toml",
        include_str!("../../scenes/multi-seg1-seg2.toml"),
    ),
    (
        "noisy-axode.toml",
        include_str!("../../scenes/noisy-axode.toml"),
    ),
    (
        "repeatability-seg2.toml",
        include_str!("../../scenes/repeatability-seg2.toml"),
    ),
    (
        "robots/bajo2012.toml",
        include_str!("../../scenes/robots/bajo2012.toml"),
    ),
    (
        "robots/desectbot-ball.toml",
        include_str!("../../scenes/robots/desectbot-ball.toml"),
    ),
    (
        "robots/desectbot.toml",
        include_str!("../../scenes/robots/desectbot.toml"),
    ),
    (
        "single-seg1.toml",
        include_str!("../../scenes/single-seg1.toml"),
    ),
    (
        "single-seg2.toml",
        include_str!("../../scenes/single-seg2.toml"),
    ),
    (
        "single-seg3.toml",
        include_str!("../../scenes/single-seg3.toml"),
    ),
    (
        "soft-obstacle.toml",
        include_str!("../../scenes/soft-obstacle.toml"),
    ),
    (
        "total-arm.toml",
        include_str!("../../scenes/total-arm.toml"),
    ),
];

/// The embedded file at `path` (`scenes/robots/bajo2012.toml`), if there is one.
pub(crate) fn embedded_file(path: &Path) -> Option<&'static str> {
    let rel = path.strip_prefix(EMBEDDED_ROOT).ok()?;
    EMBEDDED
        .iter()
        .find(|(name, _)| Path::new(name) == rel)
        .map(|(_, text)| *text)
}

/// A set of named scenes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Catalogue {
    /// The `*.toml` files directly in a directory (robots resolved against it).
    Dir(PathBuf),
    /// The catalogue compiled into the binary.
    Embedded,
}

/// One scene of a catalogue, for `axode list`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Entry {
    pub name: String,
    pub description: String,
    /// Where it came from: its file, or `embedded:scenes/NAME.toml`.
    pub origin: String,
}

impl Catalogue {
    /// `dir` if given, else the directory `AXODE_SCENES` names, else the embedded catalogue.
    pub fn choose(dir: Option<PathBuf>) -> Self {
        dir.or_else(|| std::env::var_os(SCENES_ENV).map(PathBuf::from))
            .map_or(Self::Embedded, Self::Dir)
    }

    /// Where the catalogue is, in words.
    pub fn describe(&self) -> String {
        match self {
            Self::Dir(d) => format!("directory {}", d.display()),
            Self::Embedded => "embedded in the binary".into(),
        }
    }

    /// Every scene, sorted by name, each fully loaded (a broken scene fails with its own error).
    ///
    /// # Errors
    /// [`ScenarioError::Io`] if the directory cannot be listed, else the first scene's error.
    pub fn entries(&self) -> Result<Vec<Entry>, ScenarioError> {
        match self {
            Self::Dir(dir) => scene_files(dir)?
                .iter()
                .map(|p| {
                    Scenario::load(p).map(|s| Entry {
                        name: s.name,
                        description: s.description,
                        origin: p.display().to_string(),
                    })
                })
                .collect(),
            Self::Embedded => {
                let mut out = Vec::new();
                for (file, _) in EMBEDDED.iter().filter(|(f, _)| !f.contains('/')) {
                    let path = Path::new(EMBEDDED_ROOT).join(file);
                    let s = load_embedded(&path).expect("an embedded file")?;
                    out.push(Entry {
                        name: s.name,
                        description: s.description,
                        origin: format!("embedded:{}", path.display()),
                    });
                }
                out.sort_by(|a, b| a.name.cmp(&b.name));
                Ok(out)
            }
        }
    }

    /// The scene a user means: a path (it ends in `.toml` or holds a path separator) is read
    /// from disk; a name is looked up in the catalogue.
    ///
    /// # Errors
    /// As [`Scenario::load`]; an unknown name is [`ScenarioError::Io`] naming where it was
    /// looked for.
    pub fn load(&self, name_or_path: &str) -> Result<Scenario, ScenarioError> {
        if is_path(name_or_path) {
            return Scenario::load(Path::new(name_or_path));
        }
        match self {
            Self::Dir(dir) => Scenario::load(&dir.join(format!("{name_or_path}.toml"))),
            Self::Embedded => {
                let path = Path::new(EMBEDDED_ROOT).join(format!("{name_or_path}.toml"));
                load_embedded(&path).unwrap_or_else(|| {
                    Err(ScenarioError::Io {
                        path,
                        source: std::io::Error::new(
                            std::io::ErrorKind::NotFound,
                            "no such scene in the embedded catalogue (`axode list` names them; \
                             --scenes DIR or AXODE_SCENES reads another)",
                        ),
                    })
                })
            }
        }
    }
}

fn load_embedded(path: &Path) -> Option<Result<Scenario, ScenarioError>> {
    let text = embedded_file(path)?;
    Some(Scenario::from_embedded_str(text, path))
}

fn is_path(name_or_path: &str) -> bool {
    name_or_path.ends_with(".toml")
        || name_or_path.contains('/')
        || name_or_path.contains(std::path::MAIN_SEPARATOR)
}

/// The `*.toml` files directly in `dir`, sorted by stem (subdirectories such as `robots/` are
/// not entered).
fn scene_files(dir: &Path) -> Result<Vec<PathBuf>, ScenarioError> {
    let io = |source| ScenarioError::Io {
        path: dir.to_path_buf(),
        source,
    };
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let path = entry.map_err(io)?.path();
        if path.extension().is_some_and(|e| e == "toml") && path.is_file() {
            files.push(path);
        }
    }
    files.sort_by(|a, b| a.file_stem().cmp(&b.file_stem()));
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_catalogue_is_the_checkouts_scenes_directory() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
        let mut on_disk: Vec<String> = Vec::new();
        for sub in ["", "robots"] {
            for e in std::fs::read_dir(root.join(sub)).unwrap() {
                let p = e.unwrap().path();
                if p.extension().is_some_and(|x| x == "toml") {
                    let name = p.file_name().unwrap().to_string_lossy().into_owned();
                    on_disk.push(if sub.is_empty() {
                        name
                    } else {
                        format!("{sub}/{name}")
                    });
                }
            }
        }
        on_disk.sort();
        let mut embedded: Vec<String> = EMBEDDED.iter().map(|(f, _)| f.to_string()).collect();
        embedded.sort();
        assert_eq!(embedded, on_disk, "add new scene files to EMBEDDED");
        for (f, text) in EMBEDDED {
            assert_eq!(std::fs::read_to_string(root.join(f)).unwrap(), *text);
        }
    }

    #[test]
    fn embedded_and_directory_scenes_are_the_same_scenario() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
        let dir = Catalogue::Dir(root.clone());
        let emb = Catalogue::Embedded;
        let names: Vec<String> = emb.entries().unwrap().into_iter().map(|e| e.name).collect();
        assert_eq!(
            names.len(),
            EMBEDDED.iter().filter(|(f, _)| !f.contains('/')).count()
        );
        let (a, b) = (
            emb.load("single-seg2").unwrap(),
            dir.load("single-seg2").unwrap(),
        );
        assert_eq!(a.robot, b.robot);
        assert_eq!(a.trajectory, b.trajectory);
        assert_eq!(a.robot_file, Path::new("scenes/robots/bajo2012.toml"));
        let err = emb.load("no-such-scene").unwrap_err().to_string();
        assert!(err.contains("scenes/no-such-scene.toml"), "{err}");
    }
}

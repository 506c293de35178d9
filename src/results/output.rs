//! Output files: checked before a run starts, written whole or not at all.

use std::io;
use std::path::{Path, PathBuf};

/// Why an output path cannot be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    /// The operating system's reason is the error's source (shown after it by `{:#}`).
    #[error("cannot write {}", path.display())]
    Io { path: PathBuf, source: io::Error },
    #[error("cannot write {}: it is a directory", path.display())]
    IsDirectory { path: PathBuf },
}

impl OutputError {
    /// The operating system's error behind it (a directory where a file should be becomes
    /// [`io::ErrorKind::IsADirectory`]), for callers whose errors carry an `io::Error`.
    pub fn into_io(self) -> io::Error {
        match self {
            Self::Io { source, .. } => source,
            Self::IsDirectory { .. } => io::Error::from(io::ErrorKind::IsADirectory),
        }
    }
}

fn io_err(path: &Path) -> impl FnOnce(io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Checks, before any work, that a file can be written at `path`: its directory exists and
/// takes a new file, and `path` is not a directory. An existing file is left as it is.
///
/// # Errors
/// [`OutputError`] naming the path.
pub fn check_file_writable(path: &Path) -> Result<(), OutputError> {
    if path.is_dir() {
        return Err(OutputError::IsDirectory {
            path: path.to_path_buf(),
        });
    }
    if is_special(path) {
        return write_into(path, b"");
    }
    let probe = temp_sibling(path);
    std::fs::write(&probe, b"").map_err(io_err(path))?;
    std::fs::remove_file(&probe).map_err(io_err(path))
}

/// Checks that `dir` exists as a directory (creating it and its parents if needed) and takes new
/// files.
///
/// # Errors
/// [`OutputError`] naming the directory.
pub fn check_dir_writable(dir: &Path) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(io_err(dir))?;
    check_file_writable(&dir.join(".axode-write-check"))
}

/// Checks, creating nothing that is not there, that `dir` could be written: it takes new files
/// if it exists, else its nearest existing ancestor is a directory that does (so that a
/// command refused later, on its own input, leaves no directory behind).
///
/// # Errors
/// [`OutputError`] naming `dir`.
pub fn check_dir_creatable(dir: &Path) -> Result<(), OutputError> {
    let mut at = dir;
    while !at.exists() {
        match at.parent() {
            Some(p) if !p.as_os_str().is_empty() => at = p,
            _ => {
                at = Path::new(".");
                break;
            }
        }
    }
    if !at.is_dir() {
        return Err(io_err(dir)(std::io::Error::new(
            std::io::ErrorKind::NotADirectory,
            format!("{} is not a directory", at.display()),
        )));
    }
    let probe = at.join(format!(".axode-write-check-{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(io_err(dir))?;
    std::fs::remove_file(&probe).map_err(io_err(dir))
}

/// Writes `bytes` to a temporary file beside `path`, then renames it over `path`, so that a
/// crash or a full disk never leaves a file that looks complete.
///
/// # Errors
/// [`OutputError`] naming `path`; the temporary file is removed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    // A device or a pipe (`/dev/null`, `/dev/stdout`, a FIFO) is written into: renaming over
    // it would replace it with a file, and it has no half-written state to avoid.
    if is_special(path) {
        return write_into(path, bytes);
    }
    let tmp = temp_sibling(path);
    let result = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io_err(path))
}

/// Writes `bytes` into `path` as it is, without creating or truncating it.
fn write_into(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    std::fs::OpenOptions::new()
        .write(true)
        .open(path)
        .and_then(|mut f| io::Write::write_all(&mut f, bytes))
        .map_err(io_err(path))
}

/// Whether `path` (through its links) is something other than a file or a directory.
fn is_special(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// `dir/.name.tmp-<pid>` beside `path` (same directory, so a rename never crosses devices).
fn temp_sibling(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_directory_is_refused_before_anything_is_written() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no/such/dir/out.json");
        let msg = check_file_writable(&path).unwrap_err().to_string();
        assert!(msg.contains("no/such/dir/out.json"), "{msg}");
        assert!(check_file_writable(dir.path()).is_err(), "a directory");
        assert!(check_file_writable(&dir.path().join("ok.json")).is_ok());
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            0,
            "no probe left"
        );
    }

    #[cfg(unix)]
    #[test]
    fn a_device_is_written_into_not_replaced() {
        let null = Path::new("/dev/null");
        check_file_writable(null).unwrap();
        write_atomic(null, b"results").unwrap();
        let meta = std::fs::metadata(null).unwrap();
        assert!(!meta.is_file(), "/dev/null is still a device");
        assert!(std::fs::read_dir("/dev").unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .starts_with(".null.tmp")));
        if Path::new("/dev/full").exists() {
            let err = write_atomic(Path::new("/dev/full"), b"results").unwrap_err();
            assert!(err.to_string().contains("/dev/full"), "{err}");
            assert!(!std::fs::metadata("/dev/full").unwrap().is_file());
        }
    }

    #[test]
    fn an_atomic_write_replaces_the_file_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("r.json");
        std::fs::write(&path, "old").unwrap();
        write_atomic(&path, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }
}

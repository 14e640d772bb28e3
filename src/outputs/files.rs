//! Writes a run's files whole or not at all: each goes to a temporary name first, and all are
//! renamed into place only when every one has been written.

use std::fs;
use std::path::{Path, PathBuf};

use crate::{Error, Result};

/// An output directory checked writable before a run, which knows the directories the check
/// created, so that a run that then fails leaves nothing behind ([`OutputDir::discard`]).
#[must_use = "a failed run discards it"]
pub struct OutputDir {
    /// The directories the check created, deepest first.
    created: Vec<PathBuf>,
}

impl OutputDir {
    /// Removes the directories the check created, where they are still empty.
    pub fn discard(&self) {
        for dir in &self.created {
            let _ = fs::remove_dir(dir);
        }
    }

    /// `result`, after discarding the directories when it is an error.
    pub fn unless_failed<T>(&self, result: Result<T>) -> Result<T> {
        if result.is_err() {
            self.discard();
        }
        result
    }
}

/// Checks, before a run, that `dir` can be created and written, so that a run does not fail
/// only at its end: creates it and writes and removes a probe file.
pub fn check_writable(dir: &Path) -> Result<OutputDir> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| Error::Io { path, source }
    };
    let created = dir.ancestors().take_while(|a| !a.as_os_str().is_empty() && !a.exists()).map(Path::to_path_buf);
    let made = OutputDir { created: created.collect() };
    fs::create_dir_all(dir).map_err(io(dir))?;
    let probe = dir.join(".swarm-rmp-probe.partial");
    let probed = fs::write(&probe, b"").map_err(io(&probe)).and_then(|()| fs::remove_file(&probe).map_err(io(&probe)));
    made.unless_failed(probed).map(|()| made)
}

/// Writes `files` into `dir`, whole or not at all.
pub fn write_all(dir: &Path, files: &[(&str, Vec<u8>)]) -> Result<()> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| Error::Io { path, source }
    };
    fs::create_dir_all(dir).map_err(io(dir))?;
    let temporary = |name: &str| dir.join(format!(".{name}.partial"));
    let written: Result<()> =
        files.iter().try_for_each(|(name, bytes)| fs::write(temporary(name), bytes).map_err(io(&temporary(name))));
    let renamed = written.and_then(|()| {
        files.iter().try_for_each(|(name, _)| fs::rename(temporary(name), dir.join(name)).map_err(io(&dir.join(name))))
    });
    if renamed.is_err() {
        for (name, _) in files {
            let _ = fs::remove_file(temporary(name));
        }
    }
    renamed
}

/// Writes one file whole or not at all.
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).ok_or_else(|| Error::Invalid {
        what: "output path".into(),
        message: format!("{} names no file", path.display()),
    })?;
    write_all(dir, &[(&name, bytes.to_vec())])
}

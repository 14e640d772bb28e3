//! Writes a run's files whole or not at all: each goes to a temporary name first, and all are
//! renamed into place only when every one has been written.

use std::fs;
use std::path::Path;

use crate::{Error, Result};

/// Checks, before a run, that `dir` can be created and written, so that a run does not fail
/// only at its end: creates it and writes and removes a probe file.
pub fn check_writable(dir: &Path) -> Result<()> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| Error::Io { path, source }
    };
    fs::create_dir_all(dir).map_err(io(dir))?;
    let probe = dir.join(".swarm-rmp-probe.partial");
    fs::write(&probe, b"").map_err(io(&probe))?;
    fs::remove_file(&probe).map_err(io(&probe))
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

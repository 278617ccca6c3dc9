//! Deterministic zip archives, written atomically: the FMUs' (`package`) and the SSPs' (`ssp`).

use std::fs::{self, File};
use std::io::Write;
use std::path::Path;

use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

use crate::DynError;

/// Writes a deterministic zip archive of `entries` to `path`, atomically: into a temporary file
/// in the same folder (`.<name>.partial-<pid>`), synced, then renamed over `path`, so a reader
/// or an interruption sees the old complete file or the new complete one.
pub(crate) fn write_zip(path: &Path, entries: &[(String, &[u8])]) -> Result<(), DynError> {
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::DEFAULT)
        .unix_permissions(0o644);
    let name = path.file_name().ok_or("no file name")?.to_string_lossy();
    let partial = path.with_file_name(format!(".{name}{PARTIAL}{}", std::process::id()));
    let written = (|| -> Result<(), DynError> {
        let mut zip = ZipWriter::new(File::create(&partial)?);
        for (name, data) in entries {
            zip.start_file(name.as_str(), options)?;
            zip.write_all(data)?;
        }
        zip.finish()?.sync_all()?;
        fs::rename(&partial, path)?;
        Ok(())
    })();
    if written.is_err() {
        let _ = fs::remove_file(&partial);
    }
    written
}

/// The infix of [`write_zip`]'s temporary files.
const PARTIAL: &str = ".partial-";

/// Removes the temporary files that a killed `package` left in `dir` (those of processes that
/// are gone; on systems without `/proc`, none).
pub(crate) fn remove_stale_temporaries(dir: &Path) -> Result<(), DynError> {
    for entry in fs::read_dir(dir).map_err(|e| format!("{}: {e}", dir.display()))? {
        let path = entry?.path();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        let Some((_, pid)) = name.strip_prefix('.').and_then(|n| n.rsplit_once(PARTIAL)) else { continue };
        let alive = Path::new("/proc").join(pid).exists() || !Path::new("/proc/self").exists();
        if pid.parse::<u32>().is_ok() && !alive {
            fs::remove_file(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_interrupted_write_leaves_the_old_file_and_a_finished_one_replaces_it() {
        let dir = std::env::temp_dir().join(format!("xtask-write-zip-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let path = dir.join("A.fmu");
        write_zip(&path, &[("a".into(), b"old".as_slice())]).unwrap();
        let old = fs::read(&path).unwrap();
        // A temporary that a killed run left (a pid that cannot be alive) is removed; the
        // destination is untouched meanwhile.
        let stale = dir.join(format!(".A.fmu{PARTIAL}4294967295"));
        fs::write(&stale, b"half").unwrap();
        remove_stale_temporaries(&dir).unwrap();
        assert!(!stale.exists());
        assert_eq!(fs::read(&path).unwrap(), old);
        write_zip(&path, &[("a".into(), b"new".as_slice())]).unwrap();
        assert_ne!(fs::read(&path).unwrap(), old);
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1, "no temporary left behind");
        fs::remove_dir_all(&dir).unwrap();
    }
}

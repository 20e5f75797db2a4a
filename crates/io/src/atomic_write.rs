//! Atomic file replacement: write to a temporary file beside the destination, then rename.
//!
//! A reader (or a study resuming after a crash) therefore sees either the previous file or the
//! complete new one, never a partial file: `rename` within one directory is atomic on POSIX
//! file systems. On any error the temporary file is removed.

use crate::IoError;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Distinguishes concurrent writes of the same name from one process.
static COUNTER: AtomicU64 = AtomicU64::new(0);

/// The directory a file `path` is written into (`.` for a bare file name).
fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Runs `write` on a fresh temporary path `.<name>.tmp.<pid>.<n>` in the destination directory,
/// syncs the result to disk and renames it onto `path` (replacing an existing file). Refuses a
/// destination whose directory does not exist. If `write`, the sync or the rename fails, the
/// temporary file is removed and the destination is left as it was.
///
/// ```
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("out.txt");
/// wlmap_io::write_atomically(&path, |tmp| {
///     std::fs::write(tmp, b"done").map_err(|e| wlmap_io::IoError::Io { path: tmp.into(), source: e })
/// })
/// .unwrap();
/// assert_eq!(std::fs::read(&path).unwrap(), b"done");
/// ```
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), IoError>,
) -> Result<(), IoError> {
    let dir = parent_dir(path);
    if !dir.is_dir() {
        return Err(IoError::NoDirectory {
            path: path.to_path_buf(),
            dir,
        });
    }
    let name = path
        .file_name()
        .ok_or_else(|| IoError::data(path, "output path does not end in a file name"))?;
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp.{}.{n}", std::process::id()));
    let tmp = dir.join(tmp_name);
    // A leftover from a crashed process with the same pid would make cfitsio refuse to create.
    let _ = std::fs::remove_file(&tmp);

    let result = write(&tmp).and_then(|()| {
        std::fs::File::open(&tmp)
            .and_then(|f| f.sync_all())
            .map_err(|e| IoError::io(&tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| IoError::io(path, e))
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn failed_write_leaves_no_partial_file_and_keeps_the_old_one() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.fits");
        std::fs::write(&path, b"old").unwrap();
        let e = write_atomically(&path, |tmp| {
            std::fs::write(tmp, b"half-written").unwrap();
            Err(IoError::data(tmp, "injected failure"))
        })
        .unwrap_err();
        assert!(e.to_string().contains("injected failure"));
        assert_eq!(entries(dir.path()), vec!["out.fits".to_string()]);
        assert_eq!(std::fs::read(&path).unwrap(), b"old");
    }

    #[test]
    fn successful_write_replaces_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.fits");
        std::fs::write(&path, b"old").unwrap();
        write_atomically(&path, |tmp| {
            std::fs::write(tmp, b"new").map_err(|e| IoError::io(tmp, e))
        })
        .unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"new");
        assert_eq!(entries(dir.path()), vec!["out.fits".to_string()]);
    }

    #[test]
    fn missing_directory_is_refused_with_its_name() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no_such_dir").join("out.fits");
        let e = write_atomically(&path, |_| unreachable!("must not be called")).unwrap_err();
        assert!(matches!(e, IoError::NoDirectory { .. }));
        assert!(e.to_string().contains("no_such_dir"), "{e}");
    }

    #[test]
    fn parent_that_is_a_file_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("plain");
        std::fs::write(&file, b"x").unwrap();
        let e = write_atomically(&file.join("out.fits"), |_| unreachable!()).unwrap_err();
        assert!(matches!(e, IoError::NoDirectory { .. }), "{e}");
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn unwritable_directory_gives_an_error_naming_the_file() {
        // /proc/self is a directory in which nobody, root included, can create files.
        let path = Path::new("/proc/self/wlmap-io-test.npy");
        let a = ndarray::Array3::<f64>::zeros((1, 2, 2));
        let e = crate::write_array(path, &a, &[]).unwrap_err();
        assert!(matches!(e, IoError::Io { .. }), "{e}");
        assert!(e.to_string().contains("wlmap-io-test.npy"), "{e}");
        assert!(!path.exists());
    }

    #[test]
    fn failed_rename_removes_the_temporary_file() {
        // The destination is a non-empty directory: the write succeeds, the rename cannot.
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("occupied");
        std::fs::create_dir(&path).unwrap();
        std::fs::write(path.join("inside"), b"x").unwrap();
        let e = write_atomically(&path, |tmp| {
            std::fs::write(tmp, b"new").map_err(|e| IoError::io(tmp, e))
        })
        .unwrap_err();
        assert!(e.to_string().contains("occupied"), "{e}");
        assert_eq!(entries(dir.path()), vec!["occupied".to_string()]);
    }
}

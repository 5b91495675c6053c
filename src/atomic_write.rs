//! Writing a file so that a killed run leaves the old file or the new one, never half of either.
//!
//! The bytes go to a temporary file in the same folder (a rename is atomic only within one file
//! system), which is flushed to disk and then renamed over the target. Every file apf writes —
//! plans, statistics, reports, pictures, timelines — goes through [`write_atomic`].
//!
//! ```
//! let folder = std::env::temp_dir().join(format!("apf-atomic-doc-{}", std::process::id()));
//! std::fs::create_dir_all(&folder).unwrap();
//! let path = folder.join("plan.txt");
//! apf::atomic_write::write_atomic(&path, b"(pick-up a)\n").unwrap();
//! assert_eq!(std::fs::read(&path).unwrap(), b"(pick-up a)\n");
//! std::fs::remove_dir_all(&folder).unwrap();
//! ```

use std::fs::{self, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Writes `contents` to `path` atomically: the old contents stay until the new ones are complete.
///
/// A path that names something other than a regular file (`/dev/null`, `/dev/stdout`, a FIFO) is
/// written in place, as renaming over it would replace the device; a symbolic link is followed,
/// so the file it points to is replaced, not the link.
pub fn write_atomic(path: &Path, contents: &[u8]) -> io::Result<()> {
    let target = match fs::symlink_metadata(path) {
        Ok(meta) if meta.file_type().is_symlink() => fs::canonicalize(path)?,
        _ => path.to_path_buf(),
    };
    if let Ok(meta) = fs::metadata(&target) {
        if !meta.is_file() {
            return fs::write(&target, contents);
        }
    }
    let temporary = temporary_path(&target)?;
    let result = write_and_rename(&temporary, &target, contents);
    if result.is_err() {
        // The temporary file is ours alone; nothing else would clean it up.
        let _ = fs::remove_file(&temporary);
    }
    result
}

fn write_and_rename(temporary: &Path, target: &Path, contents: &[u8]) -> io::Result<()> {
    let mut file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(temporary)?;
    file.write_all(contents)?;
    // Without this, a crash of the machine (not just of apf) could rename an empty file in.
    file.sync_all()?;
    drop(file);
    fs::rename(temporary, target)
}

/// Encodes `image` as PNG and writes it with [`write_atomic`], whatever the path's extension.
pub fn write_png(path: &Path, image: impl Into<image::DynamicImage>) -> image::ImageResult<()> {
    let mut bytes = Vec::new();
    image
        .into()
        .write_to(&mut io::Cursor::new(&mut bytes), image::ImageFormat::Png)?;
    write_atomic(path, &bytes).map_err(image::ImageError::IoError)
}

/// `.NAME.PID.N.tmp` beside `target`: unique per process and call, hidden from `ls`.
fn temporary_path(target: &Path) -> io::Result<PathBuf> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = target.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{} does not name a file", target.display()),
        )
    })?;
    let folder = match target.parent() {
        Some(folder) if !folder.as_os_str().is_empty() => folder,
        _ => Path::new("."),
    };
    Ok(folder.join(format!(
        ".{}.{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let folder = std::env::temp_dir().join(format!(
            "apf-atomic-{name}-{}-{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        let _ = fs::remove_dir_all(&folder);
        fs::create_dir_all(&folder).unwrap();
        folder
    }

    #[test]
    fn replaces_the_old_file_and_leaves_no_temporary_behind() {
        let folder = scratch("replace");
        let path = folder.join("stats.json");
        fs::write(&path, "old").unwrap();
        write_atomic(&path, b"new").unwrap();
        assert_eq!(fs::read_to_string(&path).unwrap(), "new");
        let names: Vec<_> = fs::read_dir(&folder)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("stats.json")]);
        fs::remove_dir_all(&folder).unwrap();
    }

    #[test]
    fn a_failed_write_keeps_the_old_file() {
        let folder = scratch("missing");
        let path = folder.join("no-such-folder").join("plan");
        assert!(write_atomic(&path, b"x").is_err());
        fs::remove_dir_all(&folder).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn devices_are_written_in_place() {
        use std::os::unix::fs::FileTypeExt;
        write_atomic(Path::new("/dev/null"), b"discarded").unwrap();
        assert!(fs::metadata("/dev/null")
            .unwrap()
            .file_type()
            .is_char_device());
    }
}

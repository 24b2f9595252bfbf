//! Output files that are replaced only once their replacement is complete.
//!
//! Every file twinworm writes for a user (a log, a model file, a table, a fuzzy system) is
//! written into a partial file beside its destination, `NAME.XXXXXX.part` in the same
//! directory, and renamed over `NAME` only when it is whole ([`Output::persist`]): a command
//! that fails leaves an existing `NAME` as it was and removes the partial file; one that is
//! killed leaves `NAME` as it was and the partial file behind (a log's complete chunks
//! still read from it). The rename is atomic on one file system, so a reader sees the old
//! file or the new one, never a mixture.
//!
//! A destination that exists and is not a regular file (`/dev/null`, a FIFO) cannot be
//! replaced: it is written in place. A symbolic link is followed, so its target is replaced
//! and the link stays.

use std::{
    fs::{self, File},
    io::{self, BufWriter, Seek, SeekFrom, Write},
    path::{Path, PathBuf},
};
use tempfile::NamedTempFile;

/// Where the bytes go.
#[derive(Debug)]
enum Sink {
    /// The partial file beside the destination.
    Partial(BufWriter<NamedTempFile>),
    /// A destination that is not a regular file, written in place.
    Direct(BufWriter<File>),
}

/// A file being written: its bytes go into a partial file that [`Output::persist`] renames
/// over the destination. Dropped without `persist` (an error), the partial file is removed
/// and the destination is untouched.
#[derive(Debug)]
#[must_use = "the destination is written only by `Output::persist`"]
pub struct Output {
    target: PathBuf,
    sink: Sink,
}

/// `path` itself, or the file a symbolic link at `path` leads to.
fn resolve(path: &Path) -> io::Result<PathBuf> {
    match fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => fs::canonicalize(path),
        _ => Ok(path.to_path_buf()),
    }
}

impl Output {
    /// Starts writing `path`: checks that an existing file there may be written (without
    /// touching it) and creates the partial file in its directory.
    ///
    /// # Errors
    /// The destination is a directory or a file that may not be written, or its directory
    /// does not take a new file.
    pub fn create(path: &Path) -> io::Result<Self> {
        let target = resolve(path)?;
        let name = target.file_name().ok_or_else(|| {
            io::Error::new(io::ErrorKind::InvalidInput, "the path does not name a file")
        })?;
        let existing = match fs::metadata(&target) {
            Ok(m) => Some(m),
            Err(e) if e.kind() == io::ErrorKind::NotFound => None,
            Err(e) => return Err(e),
        };
        if let Some(meta) = &existing {
            if meta.is_dir() {
                return Err(io::Error::new(
                    io::ErrorKind::IsADirectory,
                    "it is a directory",
                ));
            }
            // Opening to append truncates nothing: it only asks whether the file may be
            // written, which a replacement must respect as the file itself would.
            let file = fs::OpenOptions::new().append(true).open(&target)?;
            if !meta.is_file() {
                // A device or a FIFO has no contents to keep: written in place.
                return Ok(Self {
                    target,
                    sink: Sink::Direct(BufWriter::new(file)),
                });
            }
        }
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let mut prefix = name.to_os_string();
        prefix.push(".");
        let mut builder = tempfile::Builder::new();
        builder.prefix(&prefix).suffix(".part");
        #[cfg(unix)]
        {
            // The mode `File::create` gives a new file (0666 less the umask), not the
            // partial file's private 0600.
            use std::os::unix::fs::PermissionsExt;
            builder.permissions(fs::Permissions::from_mode(0o666));
        }
        let partial = builder.tempfile_in(dir)?;
        if let Some(meta) = existing {
            // A replaced file keeps its permissions.
            partial.as_file().set_permissions(meta.permissions())?;
        }
        Ok(Self {
            target,
            sink: Sink::Partial(BufWriter::new(partial)),
        })
    }

    /// The destination.
    pub fn path(&self) -> &Path {
        &self.target
    }

    /// The file the bytes go into until [`Output::persist`]: the partial file, or the
    /// destination itself when it is written in place.
    pub fn partial_path(&self) -> &Path {
        match &self.sink {
            Sink::Partial(w) => w.get_ref().path(),
            Sink::Direct(_) => &self.target,
        }
    }

    /// Flushes everything to the disk and renames the partial file over the destination.
    ///
    /// # Errors
    /// A write, the flush or the rename failed: the destination is as it was and the
    /// partial file is removed.
    pub fn persist(self) -> io::Result<()> {
        match self.sink {
            Sink::Partial(w) => {
                let partial = w.into_inner().map_err(io::IntoInnerError::into_error)?;
                partial.as_file().sync_all()?;
                partial.persist(&self.target).map_err(|e| e.error)?;
                Ok(())
            }
            Sink::Direct(mut w) => w.flush(),
        }
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match &mut self.sink {
            Sink::Partial(w) => w.write(buf),
            Sink::Direct(w) => w.write(buf),
        }
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match &mut self.sink {
            Sink::Partial(w) => w.write_all(buf),
            Sink::Direct(w) => w.write_all(buf),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match &mut self.sink {
            Sink::Partial(w) => w.flush(),
            Sink::Direct(w) => w.flush(),
        }
    }
}

impl Seek for Output {
    fn seek(&mut self, pos: SeekFrom) -> io::Result<u64> {
        match &mut self.sink {
            Sink::Partial(w) => w.seek(pos),
            Sink::Direct(w) => w.seek(pos),
        }
    }
}

/// Checks, before a long computation, that [`Output::create`] at `path` will succeed: a
/// partial file is created and removed again, and an existing file is not touched.
///
/// # Errors
/// As [`Output::create`].
pub fn check(path: &Path) -> io::Result<()> {
    Output::create(path).map(drop)
}

/// Writes `bytes` to `path` through a partial file ([`Output`]): the destination holds the
/// old bytes or all of the new ones.
///
/// # Errors
/// As [`Output::create`] and [`Output::persist`].
pub fn write(path: &Path, bytes: impl AsRef<[u8]>) -> io::Result<()> {
    let mut out = Output::create(path)?;
    out.write_all(bytes.as_ref())?;
    out.persist()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!(
            "twinworm-mcap-output-{}-{name}",
            std::process::id()
        ));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    /// The names in `d`, sorted.
    fn names(d: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn the_destination_changes_only_on_persist() {
        let d = dir("persist");
        let path = d.join("model.toml");
        fs::write(&path, b"old").unwrap();
        let mut out = Output::create(&path).unwrap();
        out.write_all(b"new and longer").unwrap();
        out.flush().unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"old");
        let partial = out.partial_path().to_path_buf();
        assert_eq!(partial.parent(), Some(d.as_path()));
        let shown = partial.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            shown.starts_with("model.toml.") && shown.ends_with(".part"),
            "{shown}"
        );
        assert_eq!(fs::read(&partial).unwrap(), b"new and longer");
        out.persist().unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"new and longer");
        assert_eq!(names(&d), ["model.toml"]);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_dropped_output_leaves_the_old_file_and_no_partial_file() {
        let d = dir("drop");
        let path = d.join("log.mcap");
        fs::write(&path, b"old bytes").unwrap();
        let mut out = Output::create(&path).unwrap();
        out.write_all(&[7; 100_000]).unwrap();
        drop(out);
        assert_eq!(fs::read(&path).unwrap(), b"old bytes");
        assert_eq!(names(&d), ["log.mcap"]);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn check_touches_nothing_and_refuses_what_cannot_be_written() {
        let d = dir("check");
        let path = d.join("a.csv");
        check(&path).unwrap();
        assert!(names(&d).is_empty());
        fs::write(&path, b"kept").unwrap();
        check(&path).unwrap();
        assert_eq!(fs::read(&path).unwrap(), b"kept");
        assert!(check(&d.join("missing/a.csv")).is_err());
        assert!(check(&d).is_err());
        assert_eq!(names(&d), ["a.csv"]);
        fs::remove_dir_all(&d).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_replaced_file_keeps_its_mode_and_a_link_its_target() {
        use std::os::unix::fs::PermissionsExt;
        let d = dir("mode");
        let path = d.join("t.json");
        fs::write(&path, b"{}").unwrap();
        fs::set_permissions(&path, fs::Permissions::from_mode(0o640)).unwrap();
        let link = d.join("link.json");
        std::os::unix::fs::symlink(&path, &link).unwrap();
        write(&link, b"[1]").unwrap();
        assert!(
            fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(fs::read(&path).unwrap(), b"[1]");
        let mode = fs::metadata(&path).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o640);
        fs::remove_dir_all(&d).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_device_is_written_in_place() {
        let null = Path::new("/dev/null");
        write(null, b"discarded").unwrap();
        assert!(!fs::metadata(null).unwrap().is_file());
    }
}

//! Every file the command line reads or writes, through two functions: [`write_atomic`] writes
//! a temporary file beside the target and renames it into place, so that a failure (a full disk,
//! a read-only folder) leaves the old file or none, never a truncated one; [`read_text`] reads
//! at most [`MAX_FILE_BYTES`] in lines of at most [`MAX_LINE_BYTES`], so that `/dev/zero` or a
//! binary file is an error that names the file and the bound, not an allocation failure.

use std::fs::{self, File};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};

/// The largest file flatarm reads, bytes (256 MiB: a 3-motor profile of 4 million samples).
pub const MAX_FILE_BYTES: usize = 256 << 20;

/// The longest line flatarm reads, bytes (1 MiB; a CSV row of 64 motors' references is 5 kB).
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// A file that cannot be read or written; every message names the file (and the line).
#[derive(Debug)]
pub enum FileError {
    /// The operating system refused.
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: io::Error,
    },
    /// The operating system refused; the target is as it was.
    Write {
        /// The file.
        path: PathBuf,
        /// Why.
        source: io::Error,
        /// Whether the file existed before (and so is still there, unchanged).
        existed: bool,
    },
    /// The file is larger than the bound.
    TooLarge {
        /// The file.
        path: PathBuf,
        /// The bound, bytes.
        limit: usize,
    },
    /// A line is longer than the bound.
    LineTooLong {
        /// The file.
        path: PathBuf,
        /// The 1-based line.
        line: usize,
        /// The bound, bytes.
        limit: usize,
    },
    /// The file is not UTF-8 text.
    NotText {
        /// The file.
        path: PathBuf,
        /// The 1-based line of the first byte that is not UTF-8.
        line: usize,
        /// Its offset in the file.
        offset: usize,
    },
}

impl FileError {
    /// The file.
    pub fn path(&self) -> &Path {
        match self {
            FileError::Read { path, .. }
            | FileError::Write { path, .. }
            | FileError::TooLarge { path, .. }
            | FileError::LineTooLong { path, .. }
            | FileError::NotText { path, .. } => path,
        }
    }

    /// The 1-based line the problem is on, if it is on one.
    pub fn line(&self) -> Option<usize> {
        match self {
            FileError::LineTooLong { line, .. } | FileError::NotText { line, .. } => Some(*line),
            _ => None,
        }
    }

    /// What is wrong, without the file's name.
    pub fn reason(&self) -> String {
        match self {
            FileError::Read { source, .. } => source.to_string(),
            FileError::Write {
                source, existed, ..
            } => format!(
                "{source} ({})",
                if *existed {
                    "the file is unchanged"
                } else {
                    "nothing was written"
                }
            ),
            FileError::TooLarge { limit, .. } => format!(
                "larger than {}, the most flatarm reads from one file",
                size(*limit)
            ),
            FileError::LineTooLong { limit, .. } => format!(
                "a line longer than {}, the most flatarm reads in one line (is it a CSV or YAML \
                 text file?)",
                size(*limit)
            ),
            FileError::NotText { offset, .. } => {
                format!("not UTF-8 text (byte {offset}): flatarm reads CSV and YAML text files")
            }
        }
    }
}

impl std::fmt::Display for FileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let path = self.path().display();
        match (self, self.line()) {
            (FileError::Read { .. }, _) => write!(f, "cannot read {path}: {}", self.reason()),
            (FileError::Write { .. }, _) => write!(f, "cannot write {path}: {}", self.reason()),
            (_, Some(line)) => write!(f, "{path}:{line}: {}", self.reason()),
            (_, None) => write!(f, "{path}: {}", self.reason()),
        }
    }
}

impl std::error::Error for FileError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            FileError::Read { source, .. } | FileError::Write { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// `bytes` in MiB, KiB or bytes, whichever is exact.
fn size(bytes: usize) -> String {
    match bytes {
        b if b >= 1 << 20 && b % (1 << 20) == 0 => format!("{} MiB", b >> 20),
        b if b >= 1 << 10 && b % (1 << 10) == 0 => format!("{} KiB", b >> 10),
        b => format!("{b} bytes"),
    }
}

/// Writes `bytes` to `path` atomically: into a temporary file in the same folder, flushed to
/// disk, then renamed over `path`. On any failure the temporary file is removed and `path` is
/// as it was (the old file, or none). An existing file keeps its permissions, a symbolic link
/// keeps pointing where it did (its target is replaced), and a path that is not a regular file
/// (`/dev/stdout`, a named pipe) is written directly, as there is nothing there to lose.
///
/// # Errors
/// [`FileError::Write`] naming the file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    let existing = fs::metadata(path).ok();
    let err = |source: io::Error| FileError::Write {
        path: path.to_path_buf(),
        source,
        existed: existing.is_some(),
    };
    let permissions = match &existing {
        Some(m) if m.is_dir() => {
            return Err(err(io::Error::new(
                io::ErrorKind::IsADirectory,
                "it is a folder",
            )));
        }
        Some(m) if !m.is_file() => {
            let mut f = fs::OpenOptions::new().write(true).open(path).map_err(err)?;
            return f.write_all(bytes).and_then(|()| f.flush()).map_err(err);
        }
        Some(m) => m.permissions(),
        None => new_file_permissions(),
    };
    // Through a symbolic link, the file it points to.
    let target = match &existing {
        Some(_) => fs::canonicalize(path).map_err(err)?,
        None => path.to_path_buf(),
    };
    replace(&target, bytes, permissions).map_err(err)
}

/// Writes `bytes` into a new temporary file beside `target` and renames it over `target`; on
/// any failure the temporary file is removed.
fn replace(target: &Path, bytes: &[u8], permissions: fs::Permissions) -> io::Result<()> {
    let dir = match target.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = target
        .file_name()
        .map_or_else(|| "flatarm".into(), |n| n.to_string_lossy());
    let mut tmp = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .permissions(permissions)
        .tempfile_in(dir)?;
    // Dropping `tmp` on an error removes the temporary file.
    tmp.write_all(bytes)?;
    tmp.as_file().sync_all()?;
    tmp.persist(target).map_err(|e| e.error)?;
    Ok(())
}

/// The permissions of a new file: read and write for all, less the umask (as `File::create`).
fn new_file_permissions() -> fs::Permissions {
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        fs::Permissions::from_mode(0o666)
    }
    #[cfg(not(unix))]
    {
        let mut p = fs::metadata(".").map_or_else(
            |_| unreachable!("the current folder has metadata"),
            |m| m.permissions(),
        );
        p.set_readonly(false);
        p
    }
}

/// Reads the text file at `path`, at most [`MAX_FILE_BYTES`] in lines of at most
/// [`MAX_LINE_BYTES`], failing as soon as a bound is passed (so `/dev/zero` fails after 1 MiB).
///
/// # Errors
/// [`FileError::Read`], [`FileError::TooLarge`], [`FileError::LineTooLong`],
/// [`FileError::NotText`], each naming the file.
pub fn read_text(path: &Path) -> Result<String, FileError> {
    read_text_within(path, MAX_FILE_BYTES, MAX_LINE_BYTES)
}

/// [`read_text`] with the bounds given.
fn read_text_within(path: &Path, max_file: usize, max_line: usize) -> Result<String, FileError> {
    let read_err = |source| FileError::Read {
        path: path.to_path_buf(),
        source,
    };
    let file = File::open(path).map_err(read_err)?;
    let mut reader = file.take(max_file as u64 + 1);
    let mut buf: Vec<u8> = Vec::new();
    let mut chunk = vec![0u8; 64 << 10];
    // The bytes before `checked` are valid UTF-8; `line` and `column` are where they end.
    let (mut checked, mut line, mut column) = (0usize, 1usize, 0usize);
    loop {
        let k = match reader.read(&mut chunk) {
            Ok(0) => break,
            Ok(k) => k,
            Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(read_err(e)),
        };
        if buf.len() + k > max_file {
            return Err(FileError::TooLarge {
                path: path.to_path_buf(),
                limit: max_file,
            });
        }
        buf.extend_from_slice(&chunk[..k]);
        let fresh = &buf[checked..];
        let valid = match std::str::from_utf8(fresh) {
            Ok(_) => fresh.len(),
            // A character cut by the end of the chunk: checked with the next one.
            Err(e) if e.error_len().is_none() => e.valid_up_to(),
            Err(e) => {
                let offset = checked + e.valid_up_to();
                let line = line + bytecount_newlines(&buf[checked..offset]);
                return Err(FileError::NotText {
                    path: path.to_path_buf(),
                    line,
                    offset,
                });
            }
        };
        for &b in &buf[checked..checked + valid] {
            if b == b'\n' {
                line += 1;
                column = 0;
            } else {
                column += 1;
                if column > max_line {
                    return Err(FileError::LineTooLong {
                        path: path.to_path_buf(),
                        line,
                        limit: max_line,
                    });
                }
            }
        }
        checked += valid;
    }
    if checked < buf.len() {
        return Err(FileError::NotText {
            path: path.to_path_buf(),
            line,
            offset: checked,
        });
    }
    Ok(String::from_utf8(buf).unwrap_or_else(|_| unreachable!("every byte was checked")))
}

fn bytecount_newlines(bytes: &[u8]) -> usize {
    bytes.iter().filter(|&&b| b == b'\n').count()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A fresh folder for one test.
    fn folder(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("flatarm-io-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    /// The names in `dir`, sorted.
    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn a_write_replaces_the_file_and_leaves_nothing_else() {
        let dir = folder("replace");
        let file = dir.join("a.csv");
        write_atomic(&file, b"first\n").unwrap();
        write_atomic(&file, b"second\n").unwrap();
        assert_eq!(fs::read(&file).unwrap(), b"second\n");
        assert_eq!(names(&dir), ["a.csv"]);
        fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_rewrite_keeps_the_permissions_and_the_symbolic_link() {
        use std::os::unix::fs::PermissionsExt;
        let dir = folder("permissions");
        let file = dir.join("robot.yaml");
        fs::write(&file, "old\n").unwrap();
        fs::set_permissions(&file, fs::Permissions::from_mode(0o640)).unwrap();
        let link = dir.join("link.yaml");
        std::os::unix::fs::symlink(&file, &link).unwrap();
        write_atomic(&link, b"new\n").unwrap();
        assert!(
            fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert_eq!(fs::read(&file).unwrap(), b"new\n");
        let mode = fs::metadata(&file).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode, 0o640);
        assert_eq!(names(&dir), ["link.yaml", "robot.yaml"]);
        fs::remove_dir_all(&dir).unwrap();
    }

    /// The rename fails after the temporary file is written (the target is a folder that is not
    /// empty): the folder is as it was and no temporary file is left. The public function
    /// refuses a folder before it writes anything, and a missing folder creates nothing.
    #[test]
    fn a_failed_rename_leaves_the_target_and_no_temporary_file() {
        let dir = folder("fail");
        let sub = dir.join("sub");
        fs::create_dir(&sub).unwrap();
        fs::write(sub.join("keep"), "kept").unwrap();
        let perms = fs::metadata(dir.join("sub/keep")).unwrap().permissions();
        assert!(replace(&sub, b"data", perms).is_err());
        assert_eq!(names(&dir), ["sub"]);
        assert_eq!(names(&sub), ["keep"]);
        assert_eq!(fs::read(sub.join("keep")).unwrap(), b"kept");
        let e = write_atomic(&sub, b"data").unwrap_err().to_string();
        assert!(
            e.contains("cannot write") && e.contains("sub: it is a folder"),
            "{e}"
        );
        let e = write_atomic(&dir.join("missing/a.csv"), b"data").unwrap_err();
        assert!(e.to_string().contains("nothing was written"), "{e}");
        assert_eq!(names(&dir), ["sub"]);
        fs::remove_dir_all(&dir).unwrap();
    }

    /// A full disk: a 64 KiB tmpfs holding a file, then a write larger than what is left fails
    /// midway through the temporary file. The old file survives byte for byte, and nothing
    /// else is on the disk. Needs `mount` (root); skipped with a note where it is refused.
    #[cfg(target_os = "linux")]
    #[test]
    fn a_full_disk_keeps_the_old_file() {
        let dir = folder("full");
        let Some(_mount) = Tmpfs::mount(&dir) else {
            return;
        };
        let file = dir.join("tau.csv");
        let old = b"t,tau_1\n0,0.6512\n".repeat(1000);
        fs::write(&file, &old).unwrap();
        let e = write_atomic(&file, &vec![b'1'; 128 << 10]).unwrap_err();
        assert!(
            e.to_string().contains("tau.csv") && e.to_string().contains("unchanged"),
            "{e}"
        );
        assert_eq!(fs::read(&file).unwrap(), old);
        assert_eq!(names(&dir), ["tau.csv"]);
    }

    /// A tmpfs mounted for a test, unmounted (and its folder removed) when dropped.
    pub(crate) struct Tmpfs(PathBuf);

    impl Tmpfs {
        /// Mounts a 64 KiB tmpfs on `dir`, or says why not and gives `None`.
        pub(crate) fn mount(dir: &Path) -> Option<Tmpfs> {
            let status = std::process::Command::new("mount")
                .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
                .arg(dir)
                .stderr(std::process::Stdio::null())
                .status();
            match status {
                Ok(s) if s.success() => Some(Tmpfs(dir.to_path_buf())),
                _ => {
                    eprintln!("note: skipped, mount -t tmpfs was refused here");
                    None
                }
            }
        }
    }

    impl Drop for Tmpfs {
        fn drop(&mut self) {
            let _ = std::process::Command::new("umount").arg(&self.0).status();
            let _ = fs::remove_dir_all(&self.0);
        }
    }

    #[test]
    fn bounded_reads() {
        let dir = folder("read");
        let file = dir.join("a.csv");
        fs::write(&file, "t,q\n0,1\n").unwrap();
        assert_eq!(read_text(&file).unwrap(), "t,q\n0,1\n");
        let e = read_text_within(&file, 4, 100).unwrap_err().to_string();
        assert!(
            e.ends_with("a.csv: larger than 4 bytes, the most flatarm reads from one file"),
            "{e}"
        );
        fs::write(&file, "t,q\n0,123456789\n").unwrap();
        let e = read_text_within(&file, 100, 8).unwrap_err().to_string();
        assert!(e.ends_with("a.csv:2: a line longer than 8 bytes, the most flatarm reads in one line (is it a CSV or YAML text file?)"), "{e}");
        // Characters cut between chunks are still text; a byte that is not UTF-8 is named.
        let mut text = "é\n".repeat(40 << 10).into_bytes();
        fs::write(&file, &text).unwrap();
        assert_eq!(read_text(&file).unwrap().len(), text.len());
        text.extend_from_slice(b"\xff");
        fs::write(&file, &text).unwrap();
        let e = read_text(&file).unwrap_err().to_string();
        assert!(
            e.contains(&format!("a.csv:{}: not UTF-8 text", (40 << 10) + 1)),
            "{e}"
        );
        fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn dev_zero_is_refused_after_one_line() {
        let e = read_text(Path::new("/dev/zero")).unwrap_err().to_string();
        assert_eq!(
            e,
            "/dev/zero:1: a line longer than 1 MiB, the most flatarm reads in one line (is it a \
             CSV or YAML text file?)"
        );
    }
}

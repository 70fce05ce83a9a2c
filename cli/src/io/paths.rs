//! The one check of a command's paths before it does any work: no output may be one of its
//! inputs or another of its outputs (compared as canonical paths, so `./a.csv`, `a.csv` and a
//! symbolic link to it are one file), and an output folder must not be a file.

use std::fs;
use std::path::{Path, PathBuf};

/// What a command writes, as a flag names it.
#[derive(Clone, Copy, Debug)]
pub enum Output<'a> {
    /// One file.
    File(&'a Path),
    /// Files with these extensions (without the dot) in a folder, e.g. `OUT/<robot>/*.svg`.
    Files {
        /// The folder.
        dir: &'a Path,
        /// The extensions of the files written there.
        extensions: &'a [&'a str],
    },
}

/// The file a path names: canonical when it exists; for one that does not exist yet, its
/// folder's canonical path and its name; else the path made absolute.
fn identity(path: &Path) -> PathBuf {
    if let Ok(p) = fs::canonicalize(path) {
        return p;
    }
    let parent = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    match (fs::canonicalize(parent), path.file_name()) {
        (Ok(dir), Some(name)) => dir.join(name),
        _ => std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf()),
    }
}

/// Refuses an output that is one of the `inputs` or that another output also names. Each path
/// comes with the flag that gave it (`"ROBOT"` for the robot file); the message names both flags
/// and the path.
///
/// # Errors
/// A message to show as is.
pub fn check_outputs(inputs: &[(&str, &Path)], outputs: &[(&str, Output)]) -> Result<(), String> {
    let inputs: Vec<(&str, &Path, PathBuf)> = inputs
        .iter()
        .map(|&(flag, p)| (flag, p, identity(p)))
        .collect();
    let mut files: Vec<(&str, &Path, PathBuf)> = Vec::new();
    for &(flag, output) in outputs {
        match output {
            Output::File(path) => {
                let id = identity(path);
                if let Some((inp, _, _)) = inputs.iter().find(|(_, _, i)| *i == id) {
                    return Err(format!(
                        "{flag} {} is the file given as {inp}: writing it would overwrite an \
                         input; give {flag} another path",
                        path.display()
                    ));
                }
                if let Some((other, first, _)) = files.iter().find(|(_, _, f)| *f == id) {
                    let spelt = if first == &path {
                        String::new()
                    } else {
                        format!(" (as {})", first.display())
                    };
                    return Err(format!(
                        "{other} and {flag} both name {}{spelt}: one output would overwrite the \
                         other; give each its own path",
                        path.display()
                    ));
                }
                files.push((flag, path, id));
            }
            Output::Files { dir, extensions } => {
                let dir_id = identity(dir);
                let hit = inputs.iter().find(|(_, _, i)| {
                    i.parent() == Some(dir_id.as_path())
                        && i.extension()
                            .is_some_and(|x| extensions.iter().any(|e| x == *e))
                });
                if let Some((inp, p, _)) = hit {
                    return Err(format!(
                        "{flag} writes the .{} files of {}, and {inp} {} is one of them: writing \
                         them would overwrite an input; give {flag} another folder",
                        extensions.join(" and ."),
                        dir.display(),
                        p.display()
                    ));
                }
            }
        }
    }
    Ok(())
}

/// Refuses an output folder that exists as something other than a folder (a file): the command
/// would find out only when it writes, after its work.
///
/// # Errors
/// A message naming the flag and the path.
pub fn check_folder(flag: &str, dir: &Path) -> Result<(), String> {
    match fs::metadata(dir) {
        Ok(m) if !m.is_dir() => Err(format!(
            "{flag} {} is a file, not a folder: give {flag} a folder (it is created if missing)",
            dir.display()
        )),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outputs_that_clash() {
        let dir = std::env::temp_dir().join(format!("flatarm-paths-{}", std::process::id()));
        fs::create_dir_all(dir.join("out")).unwrap();
        let robot = dir.join("robot.yaml");
        fs::write(&robot, "name: x\n").unwrap();
        let same = dir.join("out/../robot.yaml");
        let e = check_outputs(&[("ROBOT", &robot)], &[("--csv", Output::File(&same))]);
        assert!(e.unwrap_err().contains("is the file given as ROBOT"));
        // Two new files, spelt differently.
        let (a, b) = (dir.join("a.csv"), dir.join("out/../a.csv"));
        let e = check_outputs(
            &[("ROBOT", &robot)],
            &[
                ("--csv", Output::File(&a)),
                ("--references", Output::File(&b)),
            ],
        )
        .unwrap_err();
        assert!(e.starts_with("--csv and --references both name"), "{e}");
        let ok = check_outputs(
            &[("ROBOT", &robot)],
            &[
                ("--csv", Output::File(&a)),
                ("--references", Output::File(&dir.join("r.csv"))),
            ],
        );
        assert_eq!(ok, Ok(()));
        // A folder of SVG files: a YAML there is safe, an SVG input is not.
        let files = Output::Files {
            dir: &dir,
            extensions: &["svg", "html"],
        };
        assert_eq!(
            check_outputs(&[("ROBOT", &robot)], &[("--out", files)]),
            Ok(())
        );
        let svg = dir.join("robot.svg");
        let e = check_outputs(&[("ROBOT", &svg)], &[("--out", files)]).unwrap_err();
        assert!(e.contains("the .svg and .html files"), "{e}");
        assert!(
            check_folder("--out", &robot)
                .unwrap_err()
                .contains("is a file, not a folder")
        );
        assert_eq!(check_folder("--out", &dir), Ok(()));
        assert_eq!(check_folder("--out", &dir.join("new")), Ok(()));
        fs::remove_dir_all(&dir).unwrap();
    }
}

//! Writing results without leaving half-written output behind.
//!
//! A folder is built under a temporary name beside its final place
//! ([`Staging`]) and renamed into place only when everything in it has been
//! written; files are written beside their places and renamed, all or none
//! ([`write_files`]). Renames within one folder are atomic on POSIX file
//! systems, so a reader sees the old output or the complete new one.

use std::fs;
use std::path::{Path, PathBuf};

use crate::error::CliError;

/// The parent folder of `path` ("." for a bare name) and the file name.
fn split(path: &Path) -> Result<(PathBuf, String), CliError> {
    let name = path.file_name().and_then(|n| n.to_str()).filter(|n| *n != "." && *n != "..").ok_or_else(|| {
        CliError::Usage(format!("'{}' does not name a file or folder: give a path such as out/", path.display()))
    })?;
    let parent = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if !parent.is_dir() {
        return Err(CliError::Usage(format!(
            "the folder '{}' that should hold '{name}' does not exist: create it first or choose another path",
            parent.display()
        )));
    }
    Ok((parent, name.to_string()))
}

/// An output folder under construction: `<parent>/.<name>.partial-<pid>`
/// until [`commit`](Self::commit) renames it to `<parent>/<name>`. Dropped
/// without a commit (an error, a panic), it removes itself.
pub(crate) struct Staging {
    target: PathBuf,
    tmp: PathBuf,
    parent: PathBuf,
    name: String,
    committed: bool,
}

impl Staging {
    /// Creates the temporary folder for `target`. Refuses a `target` that
    /// exists and is not a folder, and a missing parent.
    pub(crate) fn new(target: &Path) -> Result<Self, CliError> {
        let (parent, name) = split(target)?;
        if target.exists() && !target.is_dir() {
            return Err(CliError::Usage(format!(
                "'{}' exists and is not a folder: remove it or choose another --out",
                target.display()
            )));
        }
        let tmp = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if tmp.exists() {
            fs::remove_dir_all(&tmp).map_err(CliError::io("remove the stale temporary folder", &tmp))?;
        }
        fs::create_dir(&tmp).map_err(CliError::io("create the output folder", &tmp))?;
        Ok(Self { target: target.to_path_buf(), tmp, parent, name, committed: false })
    }

    /// The folder to write into.
    pub(crate) fn dir(&self) -> &Path {
        &self.tmp
    }

    /// Moves the folder into place, replacing an existing one.
    pub(crate) fn commit(mut self) -> Result<PathBuf, CliError> {
        let old = self.parent.join(format!(".{}.old-{}", self.name, std::process::id()));
        let replaced = self.target.exists();
        if replaced {
            fs::rename(&self.target, &old)
                .map_err(CliError::io("move the previous output folder aside", &self.target))?;
        }
        if let Err(e) = fs::rename(&self.tmp, &self.target) {
            if replaced {
                // Put the previous output back; the new one is removed on drop.
                let _ = fs::rename(&old, &self.target);
            }
            return Err(CliError::io("move the new output folder into place at", &self.target)(e));
        }
        self.committed = true;
        if replaced {
            fs::remove_dir_all(&old).map_err(CliError::io("remove the previous output folder", &old))?;
        }
        Ok(self.target.clone())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            // Best effort: the error that stopped the run is what matters.
            let _ = fs::remove_dir_all(&self.tmp);
        }
    }
}

/// Checks that [`write_files`] may write `path`: it names a file (not `.`,
/// `..` or nothing), its folder exists, and it is not a folder or another
/// non-regular file (a FIFO, a device: replacing one by a rename would
/// destroy it). Nothing is created.
pub(crate) fn check_file(path: &Path) -> Result<(PathBuf, String), CliError> {
    let (parent, name) = split(path)?;
    if path.is_dir() {
        return Err(CliError::Usage(format!("'{}' is a folder: give a file name", path.display())));
    }
    if let Ok(meta) = fs::metadata(path)
        && !meta.is_file()
    {
        return Err(CliError::Usage(format!(
            "'{}' exists and is not a regular file: give a file name",
            path.display()
        )));
    }
    Ok((parent, name))
}

/// Writes several files, all or none: every destination is checked
/// ([`check_file`]) and every file written beside its place before the
/// first is renamed into place; on an error the temporary files are
/// removed and no destination has changed (short of a failing rename
/// within one folder, which leaves the files renamed before it).
pub(crate) fn write_files(files: &[(&Path, &[u8])]) -> Result<(), CliError> {
    let mut targets = Vec::with_capacity(files.len());
    for (i, (path, _)) in files.iter().enumerate() {
        if files[..i].iter().any(|(p, _)| p == path) {
            return Err(CliError::Usage(format!("'{}' is named twice as an output", path.display())));
        }
        let (parent, name) = check_file(path)?;
        targets.push(parent.join(format!(".{name}.partial-{}", std::process::id())));
    }
    let mut written = Vec::with_capacity(files.len());
    let mut result = Ok(());
    for ((_, bytes), tmp) in files.iter().zip(&targets) {
        result = fs::write(tmp, bytes).map_err(CliError::io("write", tmp));
        written.push(tmp);
        if result.is_err() {
            break;
        }
    }
    if result.is_ok() {
        for ((path, _), tmp) in files.iter().zip(&targets) {
            result = fs::rename(tmp, path).map_err(CliError::io("write", *path));
            if result.is_err() {
                break;
            }
        }
    }
    if result.is_err() {
        for tmp in written {
            let _ = fs::remove_file(tmp);
        }
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp() -> PathBuf {
        let d = std::env::temp_dir().join(format!(
            "forcectl-staging-{}-{:?}",
            std::process::id(),
            std::thread::current().id()
        ));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn an_uncommitted_folder_is_removed() {
        let d = tmp();
        let s = Staging::new(&d.join("out")).unwrap();
        fs::write(s.dir().join("half.csv"), "a,b\n").unwrap();
        drop(s);
        assert_eq!(
            fs::read_dir(&d).unwrap().count(),
            0,
            "left behind: {:?}",
            fs::read_dir(&d).unwrap().collect::<Vec<_>>()
        );
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_commit_replaces_the_previous_folder_whole() {
        let d = tmp();
        let out = d.join("out");
        fs::create_dir(&out).unwrap();
        fs::write(out.join("old.csv"), "old").unwrap();
        let s = Staging::new(&out).unwrap();
        fs::write(s.dir().join("new.csv"), "new").unwrap();
        assert_eq!(s.commit().unwrap(), out);
        let names: Vec<_> = fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, ["new.csv"]);
        assert_eq!(fs::read_dir(&d).unwrap().count(), 1);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_file_is_written_whole() {
        let d = tmp();
        write_files(&[(&d.join("a.svg"), b"<svg/>")]).unwrap();
        assert_eq!(fs::read(d.join("a.svg")).unwrap(), b"<svg/>");
        assert!(write_files(&[(&d.join("missing").join("a.svg"), b"x")]).is_err());
        assert_eq!(fs::read_dir(&d).unwrap().count(), 1);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn several_files_are_written_all_or_none() {
        let d = tmp();
        let (a, b) = (d.join("a.csv"), d.join("missing").join("b.svg"));
        assert!(write_files(&[(&a, b"a"), (&b, b"b")]).is_err());
        assert!(write_files(&[(&a, b"a"), (&a, b"b")]).is_err(), "the same file twice");
        assert_eq!(fs::read_dir(&d).unwrap().count(), 0);
        write_files(&[(&a, b"a"), (&d.join("b.svg"), b"b")]).unwrap();
        assert_eq!((fs::read(&a).unwrap(), fs::read(d.join("b.svg")).unwrap()), (b"a".to_vec(), b"b".to_vec()));
        assert_eq!(fs::read_dir(&d).unwrap().count(), 2);
        fs::remove_dir_all(&d).unwrap();
    }
}

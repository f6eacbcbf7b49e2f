//! Where every output file goes (docs/health.md, "Outputs"): a regular file, or nothing,
//! is replaced atomically (a temporary in the same folder, synced, renamed over it); a
//! symbolic link is followed, so the link stays and its target is replaced; a FIFO or a
//! character device is written in place, never renamed over; a folder, a block device
//! or a socket is refused. Nothing is reported written before it is flushed and synced.

use super::{IoError, os};
use std::fs::{File, FileType};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `path` by the rule above with what `write` produces.
pub fn write_atomic(path: &Path, write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<(), IoError> {
    write_and_keep(path, write).map(drop)
}

/// As [`write_atomic`], and the file stays open for what is appended as a run goes.
pub fn write_and_keep(path: &Path, write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<File, IoError> {
    match target(path)? {
        Target::Replace(real) => {
            let mut tmp = temp_file(folder_of(&real))?;
            fill(tmp.as_file_mut(), write).map_err(os("write", path.display()))?;
            commit(tmp, &real, path)
        }
        Target::Stream(real) => {
            let mut file = File::options().write(true).open(&real).map_err(os("open", path.display()))?;
            fill(&mut file, write).map_err(os("write", path.display()))?;
            Ok(file)
        }
    }
}

/// Puts `made`, a finished file a program wrote by name (POV-Ray, ffmpeg) in a folder
/// of ours, at `path` by the same rule: renamed over a file or nothing in its own folder,
/// copied otherwise (into a FIFO or device, or atomically into another folder, which may
/// be on another disk). `made` is gone afterwards, whatever happened.
pub fn put(made: &Path, path: &Path) -> Result<(), IoError> {
    let result = match target(path) {
        Ok(Target::Replace(real)) if folder_of(&real) == folder_of(made) => File::open(made)
            .and_then(|f| sync(&f))
            .and_then(|()| std::fs::rename(made, &real))
            .map(|()| sync_folder(folder_of(&real)))
            .map_err(os("write", path.display())),
        Ok(_) => File::open(made)
            .map_err(os("read", made.display()))
            .and_then(|mut f| write_atomic(path, |w| std::io::copy(&mut f, w).map(drop))),
        Err(e) => Err(e),
    };
    let _ = std::fs::remove_file(made);
    result
}

/// Writes a picture (8-bit `color` pixels, row by row) as PNG at `path`. Encoded in
/// memory first: the encoder writes its last chunk when dropped, where an error is lost.
pub fn write_png(
    path: &Path,
    pixels: &[u8],
    [width, height]: [u32; 2],
    color: image::ExtendedColorType,
) -> Result<(), IoError> {
    use image::ImageEncoder;
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(pixels, width, height, color)
        .map_err(|e| IoError::Invalid(format!("cannot encode {} as PNG: {e}", path.display())))?;
    write_atomic(path, |w| w.write_all(&png))
}

/// Creates the folder `dir` (and its parents) for outputs; a file in the way is one
/// line that says so, not the system's "File exists".
pub fn create_folder(dir: &Path) -> Result<(), IoError> {
    let Err(err) = std::fs::create_dir_all(dir) else {
        return Ok(());
    };
    // The nearest of `dir` and its parents that exists is what is in the way.
    match dir.ancestors().find_map(|p| std::fs::metadata(p).ok().map(|m| (p, m))) {
        Some((p, m)) if !m.is_dir() => Err(IoError::Invalid(format!(
            "cannot create the folder {}: {} is {}, not a folder; name a new or existing folder",
            dir.display(),
            p.display(),
            kind(m.file_type())
        ))),
        _ => Err(os("create", dir.display())(err)),
    }
}

/// Removes the temporaries an earlier writer left in `dir` when it was killed (a
/// SIGKILL leaves no chance to remove them): regular files named as [`temp_file`] names
/// them, directly in `dir`. Returns how many. For a writer that owns the folder (a new
/// `run --out`), never for one that shares it.
pub fn remove_stale_temporaries(dir: &Path) -> Result<usize, IoError> {
    let mut removed = 0;
    for e in std::fs::read_dir(dir).map_err(os("read the folder", dir.display()))? {
        let e = e.map_err(os("read the folder", dir.display()))?;
        let name = e.file_name().to_string_lossy().into_owned();
        let regular = e.file_type().is_ok_and(|t| t.is_file());
        if regular && name.starts_with(TEMP_PREFIX) && name.ends_with(TEMP_SUFFIX) {
            std::fs::remove_file(e.path()).map_err(os("remove", e.path().display()))?;
            removed += 1;
        }
    }
    Ok(removed)
}

/// The name of a temporary: `.sphview-*.partial`.
const TEMP_PREFIX: &str = ".sphview-";
const TEMP_SUFFIX: &str = ".partial";

/// A temporary file in `dir`, removed unless persisted. Created with the mode a plain
/// `File::create` would have (0666 less the umask, usually 0644), not tempfile's 0600, so
/// the file renamed into place has the user's usual permissions; named `.sphview-*` so
/// a leftover of a killed process is recognisable.
fn temp_file(dir: &Path) -> Result<tempfile::NamedTempFile, IoError> {
    let mut b = tempfile::Builder::new();
    b.prefix(TEMP_PREFIX).suffix(TEMP_SUFFIX);
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        b.permissions(std::fs::Permissions::from_mode(0o666));
    }
    b.tempfile_in(dir).map_err(os("create a file in", dir.display()))
}

/// What an output path is, once its links are followed.
#[derive(Debug, PartialEq)]
enum Target {
    /// A regular file or nothing: replaced by renaming.
    Replace(PathBuf),
    /// A FIFO or character device: written in place.
    Stream(PathBuf),
}

/// Links followed at most, as Linux's own limit.
const MAX_LINKS: usize = 40;

fn target(path: &Path) -> Result<Target, IoError> {
    let mut real = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        let meta = match std::fs::symlink_metadata(&real) {
            Ok(m) => m,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Target::Replace(real)),
            Err(e) => return Err(os("write", path.display())(e)),
        };
        let t = meta.file_type();
        if t.is_symlink() {
            let link = std::fs::read_link(&real).map_err(os("follow the link", real.display()))?;
            // A relative link is relative to the folder that holds it.
            real = real.parent().map_or_else(|| link.clone(), |d| d.join(&link));
        } else if t.is_file() {
            return Ok(Target::Replace(real));
        } else if is_stream(t) {
            return Ok(Target::Stream(real));
        } else {
            return Err(IoError::NotAFile { path: path.display().to_string(), kind: kind(t) });
        }
    }
    Err(IoError::Invalid(format!("cannot write {}: more than {MAX_LINKS} links to follow", path.display())))
}

#[cfg(unix)]
fn is_stream(t: FileType) -> bool {
    use std::os::unix::fs::FileTypeExt;
    t.is_fifo() || t.is_char_device()
}

#[cfg(not(unix))]
fn is_stream(_: FileType) -> bool {
    false
}

/// What a file that is not written is, for a message.
fn kind(t: FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a folder"
    } else if t.is_file() {
        "a file"
    } else {
        "a special file"
    }
}

/// The folder a file is in ("." for a bare name).
fn folder_of(path: &Path) -> &Path {
    path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

/// Writes through a buffer, then flushes and syncs: every error is reported here, none
/// is left to a drop that would swallow it.
fn fill(file: &mut File, write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(&mut *file);
    write(&mut w)?;
    w.flush()?;
    drop(w);
    sync(file)
}

/// Syncs a file to its disk; a FIFO or a device has nothing to sync (EINVAL).
pub(crate) fn sync(file: &File) -> std::io::Result<()> {
    match file.sync_all() {
        Err(e) if e.kind() == std::io::ErrorKind::InvalidInput => Ok(()),
        r => r,
    }
}

/// Renames the synced temporary over `real`; `shown` is the path the user gave.
fn commit(tmp: tempfile::NamedTempFile, real: &Path, shown: &Path) -> Result<File, IoError> {
    let file = tmp.persist(real).map_err(|e| e.error).map_err(os("write", shown.display()))?;
    sync_folder(folder_of(real));
    Ok(file)
}

/// Makes the rename itself durable. Best effort: the file's data is already synced, and
/// some file systems cannot sync a folder.
fn sync_folder(dir: &Path) {
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

#[cfg(all(test, unix))]
mod tests {
    use super::*;
    use std::os::unix::fs::symlink;

    #[test]
    fn a_link_is_followed_relative_to_its_folder() {
        let tmp = tempfile::tempdir().unwrap();
        std::fs::create_dir(tmp.path().join("sub")).unwrap();
        let link = tmp.path().join("sub/out.txt");
        symlink("../real.txt", &link).unwrap();
        assert_eq!(target(&link).unwrap(), Target::Replace(tmp.path().join("sub/../real.txt")));
        write_atomic(&link, |w| w.write_all(b"through")).unwrap();
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(std::fs::read(tmp.path().join("real.txt")).unwrap(), b"through");
    }

    #[test]
    fn a_link_loop_is_one_error() {
        let tmp = tempfile::tempdir().unwrap();
        let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
        symlink(&b, &a).unwrap();
        symlink(&a, &b).unwrap();
        let e = write_atomic(&a, |w| w.write_all(b"x")).unwrap_err().to_string();
        assert!(e.contains("links to follow") && e.contains(&a.display().to_string()), "{e}");
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("out.txt");
        std::fs::write(&out, b"old").unwrap();
        let e = write_atomic(&out, |w| {
            w.write_all(b"half")?;
            Err(std::io::Error::other("disk on fire"))
        })
        .unwrap_err();
        assert_eq!(e.to_string(), format!("cannot write {}: disk on fire", out.display()));
        assert_eq!(std::fs::read(&out).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(tmp.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_program_s_file_is_put_through_a_link_into_another_folder() {
        let tmp = tempfile::tempdir().unwrap();
        std::fs::create_dir(tmp.path().join("other")).unwrap();
        let (made, link) = (tmp.path().join(".made.partial"), tmp.path().join("video.mp4"));
        symlink("other/video.mp4", &link).unwrap();
        std::fs::write(&made, b"frames").unwrap();
        put(&made, &link).unwrap();
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(std::fs::read(tmp.path().join("other/video.mp4")).unwrap(), b"frames");
        assert!(!made.exists());
        // Beside its target it is renamed, and gone from its temporary name all the same.
        let plain = tmp.path().join("plain.mp4");
        std::fs::write(&made, b"again").unwrap();
        put(&made, &plain).unwrap();
        assert_eq!(std::fs::read(&plain).unwrap(), b"again");
        assert!(!made.exists());
        let names = |d: &Path| std::fs::read_dir(d).unwrap().count();
        assert_eq!((names(tmp.path()), names(&tmp.path().join("other"))), (3, 1));
    }

    #[test]
    fn a_file_in_the_way_of_a_folder_says_so() {
        let tmp = tempfile::tempdir().unwrap();
        let file = tmp.path().join("taken");
        std::fs::write(&file, b"").unwrap();
        for dir in [file.clone(), file.join("deeper")] {
            let e = create_folder(&dir).unwrap_err().to_string();
            assert!(e.contains(&format!("{} is a file, not a folder", file.display())), "{e}");
            assert!(!e.contains("File exists") && !e.contains("os error"), "{e}");
        }
        create_folder(&tmp.path().join("new/folder")).unwrap();
        create_folder(&tmp.path().join("new")).unwrap();
    }
}

//! Reading input files, and resolving the files one file names (a clip's skeleton, a glTF
//! buffer): only regular files, never more than a bound, and references only inside the folder
//! of the file that makes them.

use std::io::Read;
use std::path::{Component, Path, PathBuf};

use crate::error::{quoted, Error, Result};

/// The largest input file crowd reads (bytes): far above any clip, skeleton or character, and
/// far below what would exhaust memory.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// A file's bytes, refusing anything that is not a regular file (a device, a pipe, a folder)
/// and files over [`MAX_FILE_BYTES`].
pub fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    read_at_most(path, MAX_FILE_BYTES)
}

/// A file's text (UTF-8), with the same checks as [`read_bytes`].
pub fn read_text(path: &Path) -> Result<String> {
    let bytes = read_bytes(path)?;
    String::from_utf8(bytes).map_err(|e| {
        Error::in_file(
            path,
            format!(
                "not UTF-8 text (invalid byte at offset {}); is it a binary file?",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

/// Up to `limit` bytes of a regular file; a longer file is an error, not a truncated read.
fn read_at_most(path: &Path, limit: u64) -> Result<Vec<u8>> {
    let (file, len) = open_regular(path)?;
    if len > limit {
        return Err(too_big(path, len, limit));
    }
    let mut bytes = Vec::with_capacity(len as usize);
    // The file may grow while it is read: read one byte more than the limit to tell.
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(io_error(path))?;
    if bytes.len() as u64 > limit {
        return Err(too_big(path, bytes.len() as u64, limit));
    }
    Ok(bytes)
}

/// The first `len` bytes of a regular file, or all of it when it is shorter: for a file of
/// which another declares how much it uses (a glTF buffer may be padded at its end).
pub fn read_prefix(path: &Path, len: u64) -> Result<Vec<u8>> {
    let (file, file_len) = open_regular(path)?;
    let mut bytes = Vec::with_capacity(len.min(file_len) as usize);
    file.take(len)
        .read_to_end(&mut bytes)
        .map_err(io_error(path))?;
    Ok(bytes)
}

/// A regular file opened for reading, and its length; anything else (a device, a pipe, a
/// folder) is refused.
fn open_regular(path: &Path) -> Result<(std::fs::File, u64)> {
    let meta = std::fs::metadata(path).map_err(io_error(path))?;
    if !meta.is_file() {
        // An I/O error, so that a file that names this one says where it does.
        let (kind, why) = if meta.is_dir() {
            (std::io::ErrorKind::IsADirectory, "is a folder, not a file")
        } else {
            (
                std::io::ErrorKind::InvalidInput,
                "is not a regular file (a device, pipe or socket); crowd reads only files",
            )
        };
        return Err(io_error(path)(std::io::Error::new(kind, why)));
    }
    let file = std::fs::File::open(path).map_err(io_error(path))?;
    Ok((file, meta.len()))
}

fn io_error(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
    move |reason| Error::Io {
        file: path.to_path_buf(),
        reason,
    }
}

fn too_big(path: &Path, len: u64, limit: u64) -> Error {
    Error::in_file(
        path,
        format!("is {len} bytes long; crowd reads files of at most {limit} bytes"),
    )
}

/// The file that `reference`, written in `from`, names: relative to `from`'s folder, and
/// refused when it is absolute or climbs out of that folder with `..`, so that a file cannot
/// make crowd read arbitrary places of the machine.
pub fn resolve(from: &Path, reference: &str) -> std::result::Result<PathBuf, String> {
    let relative = Path::new(reference);
    if reference.is_empty() {
        return Err("the reference is empty".into());
    }
    for part in relative.components() {
        match part {
            Component::Normal(_) | Component::CurDir => {}
            Component::ParentDir => {
                return Err(format!(
                    "{} climbs out of the file's folder with '..'; keep referenced files in that folder or below it",
                    quoted(reference)
                ))
            }
            Component::RootDir | Component::Prefix(_) => {
                return Err(format!(
                    "{} is an absolute path; name referenced files relative to the file's folder",
                    quoted(reference)
                ))
            }
        }
    }
    Ok(from.parent().unwrap_or(Path::new("")).join(relative))
}

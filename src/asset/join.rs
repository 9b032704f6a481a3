//! Parts of one render joined into one file, as render farms join the chunks their machines
//! drew: GIFs block by block (crowd's GIF frames each carry their own palette, so the joined
//! file is the same bytes as one render's), MP4s through ffmpeg's concat demuxer without
//! re-encoding (each part starts on a key frame).

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use super::output::OutputFile;
use crate::error::{Error, Result};

/// A GIF split into the part every file repeats (signature, screen, global palette, looping)
/// and its frames' blocks, without the trailer.
#[derive(Debug)]
struct GifParts<'a> {
    head: &'a [u8],
    frames: &'a [u8],
    count: u32,
}

/// The sub-blocks that start at `at` (size byte, data, ..., a zero): where they end.
fn sub_blocks_end(bytes: &[u8], mut at: usize) -> Option<usize> {
    loop {
        let size = *bytes.get(at)? as usize;
        at += 1 + size;
        if size == 0 {
            return (at <= bytes.len()).then_some(at);
        }
    }
}

fn color_table_bytes(packed: u8) -> usize {
    if packed & 0x80 != 0 {
        3 << ((packed & 7) + 1)
    } else {
        0
    }
}

fn split_gif(bytes: &[u8]) -> std::result::Result<GifParts<'_>, String> {
    if bytes.len() < 13 || !(bytes.starts_with(b"GIF89a") || bytes.starts_with(b"GIF87a")) {
        return Err("is not a GIF".into());
    }
    let mut at = 13 + color_table_bytes(bytes[10]);
    let mut frames_start = None;
    let mut count = 0;
    let truncated = || "is truncated or damaged: a block runs past its end".to_string();
    loop {
        match bytes.get(at) {
            Some(0x21) => {
                let label = *bytes.get(at + 1).ok_or_else(truncated)?;
                let end = sub_blocks_end(bytes, at + 2).ok_or_else(truncated)?;
                // The looping extension belongs to the file; every other one to a frame.
                let looping = label == 0xFF && bytes.get(at + 3..at + 14) == Some(b"NETSCAPE2.0");
                if !looping && frames_start.is_none() {
                    frames_start = Some(at);
                }
                at = end;
            }
            Some(0x2C) => {
                let packed = *bytes.get(at + 9).ok_or_else(truncated)?;
                frames_start.get_or_insert(at);
                at += 10 + color_table_bytes(packed) + 1;
                at = sub_blocks_end(bytes, at).ok_or_else(truncated)?;
                count += 1;
            }
            Some(0x3B) => break,
            Some(other) => {
                return Err(format!(
                    "has a block of unknown kind 0x{other:02x} at byte {at}"
                ))
            }
            None => return Err(truncated()),
        }
    }
    let start = frames_start.unwrap_or(at);
    Ok(GifParts {
        head: &bytes[..start],
        frames: &bytes[start..at],
        count,
    })
}

/// Joins GIFs of one size and settings, frame after frame, into `out`; returns the frames.
pub fn join_gifs(parts: &[PathBuf], out: &Path) -> Result<u32> {
    let files = parts
        .iter()
        .map(|p| std::fs::read(p).map_err(|e| Error::in_file(p, format!("cannot read: {e}"))))
        .collect::<Result<Vec<_>>>()?;
    let mut split = Vec::new();
    for (path, bytes) in parts.iter().zip(&files) {
        split.push(split_gif(bytes).map_err(|why| Error::in_file(path, why))?);
    }
    let first = &split[0];
    for (path, part) in parts.iter().zip(&split).skip(1) {
        if part.head != first.head {
            return Err(Error::in_file(
                path,
                format!(
                    "has another size, palette or looping than {}; join the parts of one render",
                    parts[0].display()
                ),
            ));
        }
    }
    let mut file = OutputFile::create(out)?;
    let mut write = |bytes: &[u8]| file.write_all(bytes);
    let written = write(first.head)
        .and_then(|_| split.iter().try_for_each(|p| write(p.frames)))
        .and_then(|_| write(&[0x3B]));
    written.map_err(|e| file.error("the GIF", e))?;
    file.commit()?;
    Ok(split.iter().map(|p| p.count).sum())
}

/// Joins MP4s of one size and codec into `out` with ffmpeg's concat demuxer, copying the
/// streams.
pub fn join_videos(parts: &[PathBuf], out: &Path) -> Result<()> {
    let temporary = super::output::temporary_beside(out, "partial")?;
    let list_path = super::output::temporary_beside(out, "list")?;
    let mut list = String::new();
    for part in parts {
        let absolute = std::fs::canonicalize(part)
            .map_err(|e| Error::in_file(part, format!("cannot read: {e}")))?;
        // The concat list quotes a path in single quotes, a quote in it as '\''.
        let quoted = absolute.to_string_lossy().replace('\'', "'\\''");
        list.push_str(&format!("file '{quoted}'\n"));
    }
    std::fs::write(&list_path, list)
        .map_err(|e| Error::in_file(&list_path, format!("cannot write: {e}")))?;
    let output = Command::new("ffmpeg")
        .args(["-hide_banner", "-loglevel", "error", "-nostdin", "-y"])
        .args(["-f", "concat", "-safe", "0", "-i"])
        .arg(&list_path)
        .args(["-c", "copy", "-movflags", "+faststart", "-f", "mp4"])
        .arg(&temporary)
        .output();
    let _ = std::fs::remove_file(&list_path);
    let output = output.map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => Error::in_file(
            out,
            "cannot be written: ffmpeg is not installed; install it (apt-get install ffmpeg, or `make test-deps`)",
        ),
        _ => Error::in_file(out, format!("cannot start ffmpeg: {e}")),
    })?;
    if !output.status.success() {
        let _ = std::fs::remove_file(&temporary);
        return Err(Error::in_file(
            out,
            format!(
                "ffmpeg could not join the parts ({}): {}",
                output.status,
                String::from_utf8_lossy(&output.stderr).trim()
            ),
        ));
    }
    std::fs::rename(&temporary, out).map_err(|e| Error::in_file(out, format!("cannot write: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_damaged_gif_is_refused_with_the_reason() {
        assert!(split_gif(b"PNG").unwrap_err().contains("not a GIF"));
        let mut gif = b"GIF89a".to_vec();
        gif.extend([2, 0, 2, 0, 0, 0, 0]);
        gif.extend([0x2C, 0, 0, 0, 0, 2, 0, 2, 0, 0, 2, 5]);
        assert!(split_gif(&gif).unwrap_err().contains("truncated"));
        gif.extend([1, 2, 3, 4, 5, 0, 0x3B]);
        let parts = split_gif(&gif).unwrap();
        assert_eq!((parts.head.len(), parts.count), (13, 1));
    }
}

//! H.264 video in MP4, through ffmpeg: frames of RGBA8 pixels are piped to an `ffmpeg`
//! process that encodes them (libx264, yuv420p, the `-crf` quality) into a temporary file,
//! given its name once ffmpeg has finished it. ffmpeg is a program, not a library here: it is
//! the encoder people have, and crowd links no codec.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};

use crate::error::{Error, Result};

/// How a video is encoded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VideoSettings {
    pub fps: f32,
    /// x264's constant rate factor: 0 is lossless, 51 the worst; 18-23 look clean.
    pub crf: u8,
}

/// A video being written, one frame at a time; it appears under its name on
/// [`VideoWriter::finish`]. Dropped before that, ffmpeg is stopped and nothing is left.
pub struct VideoWriter {
    path: PathBuf,
    temporary: PathBuf,
    ffmpeg: Option<Child>,
    stdin: Option<ChildStdin>,
    frame_bytes: usize,
}

impl VideoWriter {
    /// Starts ffmpeg for `width` x `height` frames into `path` (an `.mp4`).
    pub fn create(
        path: &Path,
        width: u32,
        height: u32,
        settings: VideoSettings,
    ) -> Result<VideoWriter> {
        if path.extension().and_then(|e| e.to_str()) != Some("mp4") {
            return Err(Error::in_file(
                path,
                "is not an .mp4; give a file name ending in .mp4",
            ));
        }
        if width % 2 != 0 || height % 2 != 0 {
            return Err(Error::in_file(
                path,
                format!("H.264 in yuv420p needs an even width and height, not {width}x{height}; give --size with even numbers"),
            ));
        }
        let temporary = super::output::temporary_beside(path, "partial")?;
        let mut ffmpeg = Command::new("ffmpeg")
            .args(["-hide_banner", "-loglevel", "error", "-nostdin", "-y"])
            .args(["-f", "rawvideo", "-pix_fmt", "rgba"])
            .args(["-s", &format!("{width}x{height}")])
            .args(["-framerate", &settings.fps.to_string()])
            .args(["-i", "pipe:0"])
            .args(["-c:v", "libx264", "-preset", "medium"])
            .args(["-crf", &settings.crf.to_string()])
            .args(["-pix_fmt", "yuv420p", "-movflags", "+faststart", "-f", "mp4"])
            .arg(&temporary)
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| match e.kind() {
                std::io::ErrorKind::NotFound => Error::in_file(
                    path,
                    "cannot be written: ffmpeg is not installed; install it (apt-get install ffmpeg, or `make test-deps`)",
                ),
                _ => Error::in_file(path, format!("cannot start ffmpeg: {e}")),
            })?;
        let stdin = ffmpeg.stdin.take();
        Ok(VideoWriter {
            path: path.to_path_buf(),
            temporary,
            ffmpeg: Some(ffmpeg),
            stdin,
            frame_bytes: width as usize * height as usize * 4,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Adds a frame of RGBA8 pixels, rows top to bottom.
    pub fn add_frame(&mut self, rgba: &[u8]) -> Result<()> {
        assert_eq!(rgba.len(), self.frame_bytes, "a frame of the video's size");
        let stdin = self.stdin.as_mut().expect("not yet finished");
        if let Err(reason) = stdin.write_all(rgba) {
            // ffmpeg stopped: its own words say why.
            let said = self.stop();
            return Err(Error::in_file(
                &self.path,
                format!("ffmpeg stopped ({reason}): {said}"),
            ));
        }
        Ok(())
    }

    /// Waits for ffmpeg to finish the file and gives it its name.
    pub fn finish(mut self) -> Result<()> {
        drop(self.stdin.take());
        let ffmpeg = self.ffmpeg.take().expect("finished once");
        let output = ffmpeg
            .wait_with_output()
            .map_err(|e| Error::in_file(&self.path, format!("cannot wait for ffmpeg: {e}")))?;
        if !output.status.success() {
            let _ = std::fs::remove_file(&self.temporary);
            return Err(Error::in_file(
                &self.path,
                format!(
                    "ffmpeg failed ({}): {}",
                    output.status,
                    String::from_utf8_lossy(&output.stderr).trim()
                ),
            ));
        }
        std::fs::rename(&self.temporary, &self.path)
            .map_err(|e| Error::in_file(&self.path, format!("cannot write: {e}")))
    }

    /// Ends ffmpeg and removes its file; returns what it printed.
    fn stop(&mut self) -> String {
        drop(self.stdin.take());
        let said = match self.ffmpeg.take() {
            Some(mut ffmpeg) => {
                let _ = ffmpeg.kill();
                ffmpeg
                    .wait_with_output()
                    .map(|o| String::from_utf8_lossy(&o.stderr).trim().to_string())
                    .unwrap_or_default()
            }
            None => String::new(),
        };
        let _ = std::fs::remove_file(&self.temporary);
        said
    }
}

impl Drop for VideoWriter {
    fn drop(&mut self) {
        if self.ffmpeg.is_some() {
            self.stop();
        }
    }
}

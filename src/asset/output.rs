//! Writing output files: PNG frames, an animated GIF, CSV, JSON. Each file is written under a
//! temporary name in its own folder and renamed to its name once complete, so an interrupted
//! or failed run never leaves a partial file under a final name.

use std::fs::File;
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use super::video::{VideoSettings, VideoWriter};
use crate::error::{Error, Result};

/// A file being written: it appears under its name only on [`OutputFile::commit`]; dropped
/// before that, it leaves nothing behind.
pub struct OutputFile {
    path: PathBuf,
    temporary: PathBuf,
    writer: Option<BufWriter<File>>,
}

/// A hidden name beside `path` for a file that becomes it, or serves it, while it is written
/// (`.NAME.PID.KIND`), after checking that `path` can be a file and making its folder.
pub fn temporary_beside(path: &Path, kind: &str) -> Result<PathBuf> {
    check_output_path(path)?;
    let name = path
        .file_name()
        .ok_or_else(|| Error::in_file(path, "names no file; give a file name"))?;
    if let Some(folder) = path.parent().filter(|f| !f.as_os_str().is_empty()) {
        std::fs::create_dir_all(folder).map_err(|reason| {
            Error::in_file(folder, format!("cannot create the folder: {reason}"))
        })?;
    }
    let mut hidden = std::ffi::OsString::from(".");
    hidden.push(name);
    hidden.push(format!(".{}.{kind}", std::process::id()));
    Ok(path.with_file_name(hidden))
}

impl OutputFile {
    /// Starts writing `path` (making its folder if there is none), refusing a path that names
    /// something other than a regular file (a folder, a device): renaming over it would
    /// replace it.
    pub fn create(path: &Path) -> Result<OutputFile> {
        let temporary = temporary_beside(path, "partial")?;
        let file = File::create(&temporary)
            .map_err(|reason| Error::in_file(path, format!("cannot create: {reason}")))?;
        Ok(OutputFile {
            path: path.to_path_buf(),
            temporary,
            writer: Some(BufWriter::new(file)),
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Flushes the data to disk and gives the file its name.
    pub fn commit(mut self) -> Result<()> {
        let fail =
            |reason: std::io::Error| Error::in_file(&self.path, format!("cannot write: {reason}"));
        let writer = self.writer.take().expect("a file is committed once");
        let file = writer.into_inner().map_err(|e| fail(e.into_error()))?;
        file.sync_all().map_err(fail)?;
        std::fs::rename(&self.temporary, &self.path).map_err(fail)
    }

    /// An error while writing this file, named after its final name.
    pub fn error(&self, what: &str, reason: impl std::fmt::Display) -> Error {
        Error::in_file(&self.path, format!("cannot write {what}: {reason}"))
    }
}

impl Write for OutputFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.writer.as_mut().expect("not yet committed").write(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.writer.as_mut().expect("not yet committed").flush()
    }
}

/// Seeking flushes what is buffered; a file written out of order (the glTF export's
/// channels) seeks to each run.
impl Seek for OutputFile {
    fn seek(&mut self, to: SeekFrom) -> std::io::Result<u64> {
        self.writer.as_mut().expect("not yet committed").seek(to)
    }
}

impl Drop for OutputFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.temporary);
        }
    }
}

/// Refuses an output path that names something other than a regular file (a folder, a
/// device), before a long job runs only to fail at its end.
pub fn check_output_path(path: &Path) -> Result<()> {
    match std::fs::metadata(path) {
        Ok(meta) if meta.is_dir() => Err(Error::in_file(path, "is a folder; give a file name")),
        Ok(meta) if !meta.is_file() => Err(Error::in_file(
            path,
            "is not a regular file (a device or pipe); give a file name",
        )),
        _ => Ok(()),
    }
}

/// Checks a command's outputs before it runs, as (option, path) pairs of the outputs asked for:
/// each a regular file or a new one ([`check_output_path`]), and no two naming the same file
/// (the later would silently replace the earlier).
pub fn check_outputs(outputs: &[(&str, Option<&Path>)]) -> Result<()> {
    let given: Vec<(&str, &Path)> = outputs
        .iter()
        .filter_map(|&(option, path)| Some((option, path?)))
        .collect();
    let key = |p: &Path| {
        std::fs::canonicalize(p)
            .or_else(|_| std::path::absolute(p))
            .map(|a| a.components().collect::<PathBuf>())
            .unwrap_or_else(|_| p.to_path_buf())
    };
    for (i, (option, path)) in given.iter().enumerate() {
        if let Some((other, _)) = given[..i].iter().find(|(_, p)| key(p) == key(path)) {
            return Err(Error::in_file(
                path,
                format!("{option} and {other} name the same file; give each output its own"),
            ));
        }
    }
    for (_, path) in &given {
        check_output_path(path)?;
    }
    Ok(())
}

/// Writes a whole file at once through [`OutputFile`].
pub fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut file = OutputFile::create(path)?;
    file.write_all(bytes)
        .map_err(|e| file.error("the file", e))?;
    file.commit()
}

/// RGB from RGBA (the frames are opaque).
fn rgb(rgba: &[u8]) -> Vec<u8> {
    rgba.chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect()
}

/// Writes an 8-bit RGB PNG from RGBA8 pixels, rows top to bottom.
pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<()> {
    write_png_rgb(path, width, height, &rgb(rgba))
}

/// Writes an 8-bit RGB PNG from RGB8 pixels, rows top to bottom.
pub fn write_png_rgb(path: &Path, width: u32, height: u32, rgb: &[u8]) -> Result<()> {
    let mut file = OutputFile::create(path)?;
    {
        let mut encoder = png::Encoder::new(&mut file, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        // fdeflate's fast mode: the plaza's 1280x720 frames in 7 ms instead of 50, for files
        // 1.4x larger.
        encoder.set_compression(png::Compression::Fast);
        let fail = |e: png::EncodingError| Error::in_file(path, format!("cannot write PNG: {e}"));
        let mut writer = encoder.write_header().map_err(fail)?;
        writer.write_image_data(rgb).map_err(fail)?;
        writer.finish().map_err(fail)?;
    }
    file.commit()
}

/// An animated GIF that loops forever, one frame at a time; it appears under its name when
/// [`GifWriter::finish`] writes its trailer.
struct GifWriter {
    encoder: gif::Encoder<OutputFile>,
    width: u16,
    height: u16,
    /// Frame delay in hundredths of a second.
    delay: u16,
}

impl GifWriter {
    pub fn create(path: &Path, width: u32, height: u32, fps: f32) -> Result<GifWriter> {
        let (Ok(w), Ok(h)) = (u16::try_from(width), u16::try_from(height)) else {
            return Err(Error::in_file(
                path,
                format!("a GIF is at most 65535 pixels a side, not {width}x{height}"),
            ));
        };
        let fail = |e: gif::EncodingError| Error::in_file(path, format!("cannot write GIF: {e}"));
        let mut encoder = gif::Encoder::new(OutputFile::create(path)?, w, h, &[]).map_err(fail)?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(fail)?;
        Ok(GifWriter {
            encoder,
            width: w,
            height: h,
            delay: (100.0 / fps).round().clamp(1.0, 65535.0) as u16,
        })
    }

    /// Adds a frame of RGBA8 pixels, quantised to a 256-colour palette of its own.
    fn add_frame(&mut self, rgba: &[u8]) -> Result<()> {
        let mut pixels = rgba.to_vec();
        let mut frame = gif::Frame::from_rgba_speed(self.width, self.height, &mut pixels, 20);
        frame.delay = self.delay;
        let path = self.encoder.get_ref().path().to_path_buf();
        self.encoder
            .write_frame(&frame)
            .map_err(|e| Error::in_file(path, format!("cannot write GIF: {e}")))
    }

    pub fn path(&self) -> &Path {
        self.encoder.get_ref().path()
    }

    /// Writes the trailer and gives the file its name.
    pub fn finish(self) -> Result<()> {
        let path = self.path().to_path_buf();
        let file = self
            .encoder
            .into_inner()
            .map_err(|e| Error::in_file(&path, format!("cannot write GIF: {e}")))?;
        file.commit()
    }
}

/// Seconds spent encoding a render's frames, on the writer's thread.
#[derive(Clone, Copy, Debug, Default)]
pub struct EncodeTimes {
    pub png_s: f64,
    pub gif_s: f64,
    /// Piping frames to ffmpeg, which encodes beside them.
    pub video_s: f64,
}

/// What a render writes of its frames.
pub struct FrameOutputs<'a> {
    /// The folder for `frame_NNNN.png`, if PNGs are written.
    pub pngs: Option<&'a Path>,
    /// An animated GIF at this many frames a second.
    pub gif: Option<(&'a Path, f32)>,
    pub video: Option<(&'a Path, VideoSettings)>,
}

type WriterResult = Result<(EncodeTimes, Option<GifWriter>, Option<VideoWriter>)>;

/// Writes a render's frames on a thread of its own, in order: `frame_NNNN.png` in a folder,
/// an animated GIF and an MP4 video, as asked. Encoding a frame (a GIF frame's palette takes
/// longer than drawing it on lavapipe) then overlaps drawing the next, and the files are the
/// same bytes as when written in turn. At most two frames wait, so memory stays a few frames.
pub struct FrameWriter {
    frames: std::sync::mpsc::SyncSender<Vec<u8>>,
    worker: std::thread::JoinHandle<WriterResult>,
}

impl FrameWriter {
    /// Frames of `width` x `height` RGBA8 pixels into `outputs`.
    pub fn start(outputs: &FrameOutputs, width: u32, height: u32) -> Result<Self> {
        let mut gif = outputs
            .gif
            .map(|(path, fps)| GifWriter::create(path, width, height, fps))
            .transpose()?;
        let mut video = outputs
            .video
            .map(|(path, settings)| VideoWriter::create(path, width, height, settings))
            .transpose()?;
        let folder = outputs.pngs.map(Path::to_path_buf);
        let (frames, received) = std::sync::mpsc::sync_channel::<Vec<u8>>(2);
        let worker = std::thread::Builder::new()
            .name("frame writer".into())
            .spawn(move || {
                let mut times = EncodeTimes::default();
                for (index, rgba) in (0u32..).zip(received) {
                    if let Some(folder) = &folder {
                        let started = std::time::Instant::now();
                        write_png(&folder.join(frame_name(index)), width, height, &rgba)?;
                        times.png_s += started.elapsed().as_secs_f64();
                    }
                    if let Some(gif) = &mut gif {
                        let started = std::time::Instant::now();
                        gif.add_frame(&rgba)?;
                        times.gif_s += started.elapsed().as_secs_f64();
                    }
                    if let Some(video) = &mut video {
                        let started = std::time::Instant::now();
                        video.add_frame(&rgba)?;
                        times.video_s += started.elapsed().as_secs_f64();
                    }
                }
                Ok((times, gif, video))
            })
            .map_err(|e| Error::Invalid(format!("cannot start a thread to write frames: {e}")))?;
        Ok(FrameWriter { frames, worker })
    }

    /// Queues the next frame, waiting while two are queued. A write that failed ends the
    /// writer, and its error comes back here.
    pub fn push(self, rgba: Vec<u8>) -> std::result::Result<Self, Error> {
        match self.frames.send(rgba) {
            Ok(()) => Ok(self),
            Err(_) => Err(self.join().err().unwrap_or_else(|| {
                Error::Invalid("the frame writer stopped without an error".into())
            })),
        }
    }

    /// Waits for the queued frames; the GIF and the video are given their names only when
    /// `complete` (dropped unfinished, they leave nothing behind).
    pub fn finish(self, complete: bool) -> Result<EncodeTimes> {
        let (mut times, gif, video) = self.join()?;
        if let Some(gif) = gif.filter(|_| complete) {
            gif.finish()?;
        }
        if let Some(video) = video.filter(|_| complete) {
            // ffmpeg's last frames are encoded while it finishes.
            let started = std::time::Instant::now();
            video.finish()?;
            times.video_s += started.elapsed().as_secs_f64();
        }
        Ok(times)
    }

    fn join(self) -> WriterResult {
        drop(self.frames);
        self.worker
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic))
    }
}

/// Makes the output folder if needed.
pub fn create_dir(dir: &Path) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(Error::in_file(
            dir,
            "is not a folder; give a folder for the frames",
        ));
    }
    std::fs::create_dir_all(dir)
        .map_err(|reason| Error::in_file(dir, format!("cannot create the folder: {reason}")))
}

/// The name of frame `index` of a render: `frame_0000.png`, `frame_0001.png`, ...
fn frame_name(index: u32) -> String {
    format!("frame_{index:04}.png")
}

/// Removes the frames an earlier, longer render left in `dir` (`frame_NNNN.png` numbered
/// `frames` or more), so the folder holds one render; returns how many it removed.
pub fn remove_stale_frames(dir: &Path, frames: u32) -> Result<usize> {
    let entries = std::fs::read_dir(dir)
        .map_err(|reason| Error::in_file(dir, format!("cannot list the folder: {reason}")))?;
    let mut removed = 0;
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(index) = name
            .to_str()
            .and_then(|n| n.strip_prefix("frame_")?.strip_suffix(".png"))
            .filter(|digits| digits.len() >= 4 && digits.bytes().all(|b| b.is_ascii_digit()))
            .and_then(|digits| digits.parse::<u64>().ok())
        else {
            continue;
        };
        if index >= u64::from(frames) && entry.file_type().is_ok_and(|t| t.is_file()) {
            std::fs::remove_file(entry.path()).map_err(|reason| {
                Error::in_file(
                    entry.path(),
                    format!("cannot remove a stale frame: {reason}"),
                )
            })?;
            removed += 1;
        }
    }
    Ok(removed)
}

static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Makes SIGINT and SIGTERM set a flag that long jobs poll with [`interrupted`], so they stop
/// between two files instead of dying inside one. A second signal still ends the process at
/// once, through the default handler of a process that has asked to stop.
pub fn stop_on_signals() {
    // Fails only if a handler is already set, which is then the one in force.
    let _ = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            std::process::exit(130);
        }
    });
}

/// Whether SIGINT or SIGTERM has arrived since [`stop_on_signals`].
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::SeqCst)
}

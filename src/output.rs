//! Writing rendered frames: PNG files and an animated GIF.

use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

fn create(path: &Path) -> Result<BufWriter<File>> {
    File::create(path)
        .map(BufWriter::new)
        .map_err(|reason| Error::in_file(path, format!("cannot create: {reason}")))
}

/// RGB from RGBA (the frames are opaque).
fn rgb(rgba: &[u8]) -> Vec<u8> {
    rgba.chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect()
}

/// Writes an 8-bit RGB PNG from RGBA8 pixels, rows top to bottom.
pub fn write_png(path: &Path, width: u32, height: u32, rgba: &[u8]) -> Result<()> {
    let mut encoder = png::Encoder::new(create(path)?, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let fail = |e: png::EncodingError| Error::in_file(path, format!("cannot write PNG: {e}"));
    let mut writer = encoder.write_header().map_err(fail)?;
    writer.write_image_data(&rgb(rgba)).map_err(fail)?;
    writer.finish().map_err(fail)
}

/// An animated GIF that loops forever, one frame at a time.
pub struct GifWriter {
    encoder: gif::Encoder<BufWriter<File>>,
    path: PathBuf,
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
        let mut encoder = gif::Encoder::new(create(path)?, w, h, &[]).map_err(fail)?;
        encoder.set_repeat(gif::Repeat::Infinite).map_err(fail)?;
        Ok(GifWriter {
            encoder,
            path: path.to_path_buf(),
            width: w,
            height: h,
            delay: (100.0 / fps).round().clamp(1.0, 65535.0) as u16,
        })
    }

    /// Adds a frame of RGBA8 pixels, quantised to a 256-colour palette of its own.
    pub fn add_frame(&mut self, rgba: &[u8]) -> Result<()> {
        let mut pixels = rgba.to_vec();
        let mut frame = gif::Frame::from_rgba_speed(self.width, self.height, &mut pixels, 20);
        frame.delay = self.delay;
        let path = &self.path;
        self.encoder
            .write_frame(&frame)
            .map_err(|e| Error::in_file(path, format!("cannot write GIF: {e}")))
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// Makes the output folder if needed.
pub fn create_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir)
        .map_err(|reason| Error::in_file(dir, format!("cannot create the folder: {reason}")))
}

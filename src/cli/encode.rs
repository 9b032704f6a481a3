//! `crowd encode`: a folder of rendered frames made into the GIF and video `crowd render` would
//! have written, so that frames drawn in pieces (on a Ray cluster, or over several runs) are
//! assembled into the same files as one render's.

use std::path::PathBuf;

use anyhow::{bail, Context, Result};

use super::values;
use crowd::asset::output::{FrameOutputs, FrameWriter};
use crowd::asset::video::VideoSettings;

/// Make frame_0000.png, frame_0001.png, ... of a folder into an animated GIF and/or an MP4
/// video, encoded as `crowd render` encodes them (the same GIF bytes as the render that drew
/// them all).
#[derive(clap::Args)]
pub struct EncodeArgs {
    /// The folder of frame_NNNN.png, numbered from 0 without gaps.
    #[arg(value_parser = values::path)]
    pub frames: PathBuf,
    /// Animated GIF to write.
    #[arg(long, value_parser = values::path, required_unless_present = "video")]
    pub gif: Option<PathBuf>,
    /// H.264 video in an MP4 to write (through ffmpeg).
    #[arg(long, value_parser = values::path)]
    pub video: Option<PathBuf>,
    /// Frames per second.
    #[arg(long, default_value_t = 30.0, allow_hyphen_values = true, value_parser = values::number(0.1, 1000.0, "frames per second"))]
    pub fps: f32,
    /// The video's quality: x264's constant rate factor, 0 (lossless) to 51.
    #[arg(long, default_value_t = 20, requires = "video", value_parser = values::whole::<u8>(0, 51, "quality"))]
    pub crf: u8,
}

pub fn run(args: &EncodeArgs) -> Result<()> {
    for path in args.gif.iter().chain(&args.video) {
        crowd::asset::output::check_output_path(path)?;
    }
    let frame = |k: u32| args.frames.join(format!("frame_{k:04}.png"));
    let count = (0u32..).take_while(|&k| frame(k).is_file()).count() as u32;
    if count == 0 {
        bail!(
            "{}: no frame_0000.png there; give the folder a render wrote its frames to",
            args.frames.display()
        );
    }
    let decode = |k: u32| -> Result<(u32, u32, Vec<u8>)> {
        let path = frame(k);
        let bytes =
            std::fs::read(&path).with_context(|| format!("{}: cannot read", path.display()))?;
        let image = crowd::asset::mesh::decode_image(&bytes)
            .map_err(|why| anyhow::anyhow!("{}: {why}", path.display()))?;
        Ok((image.width, image.height, image.rgba))
    };
    let (width, height, first) = decode(0)?;
    let outputs = FrameOutputs {
        pngs: None,
        gif: args.gif.as_deref().map(|p| (p, args.fps)),
        video: args.video.as_deref().map(|p| {
            (
                p,
                VideoSettings {
                    fps: args.fps,
                    crf: args.crf,
                },
            )
        }),
    };
    crowd::asset::output::stop_on_signals();
    let mut writer = FrameWriter::start(&outputs, width, height)?.push(first)?;
    for k in 1..count {
        if crowd::asset::output::interrupted() {
            writer.finish(false)?;
            bail!("interrupted after {k} of {count} frames; no GIF or video was written");
        }
        let (w, h, rgba) = decode(k)?;
        if (w, h) != (width, height) {
            writer.finish(false)?;
            bail!(
                "{}: {w}x{h}, but frame_0000.png is {width}x{height}; a folder holds one render's frames",
                frame(k).display()
            );
        }
        writer = writer.push(rgba)?;
    }
    writer.finish(true)?;
    say!(
        "frames      {}/frame_0000.png ... frame_{:04}.png ({count} at {} fps)",
        args.frames.display(),
        count - 1,
        args.fps
    );
    for path in args.gif.iter().chain(&args.video) {
        let mb = std::fs::metadata(path).map_or(0.0, |m| m.len() as f64 / 1e6);
        say!("wrote       {} ({mb:.1} MB)", path.display());
    }
    Ok(())
}

/// Join GIFs or MP4s that are parts of one render (its frame ranges, in order) into one file:
/// GIFs block by block, the same bytes as one render's GIF; MP4s with ffmpeg, copying the
/// streams.
#[derive(clap::Args)]
pub struct JoinArgs {
    /// The parts, in order: all .gif or all .mp4.
    #[arg(required = true, num_args = 1.., value_parser = values::path)]
    pub parts: Vec<PathBuf>,
    /// The joined file, of the parts' kind.
    #[arg(long, value_parser = values::path)]
    pub out: PathBuf,
}

pub fn join(args: &JoinArgs) -> Result<()> {
    crowd::asset::output::check_output_path(&args.out)?;
    let kind = |p: &std::path::Path| {
        p.extension()
            .and_then(|e| e.to_str())
            .map(str::to_lowercase)
    };
    let wanted = kind(&args.out);
    if let Some(other) = args.parts.iter().find(|p| kind(p) != wanted) {
        bail!(
            "{}: the parts and --out are of one kind (.gif or .mp4), but {} is not a .{}",
            other.display(),
            other.display(),
            wanted.unwrap_or_default()
        );
    }
    match kind(&args.out).as_deref() {
        Some("gif") => {
            let frames = crowd::asset::join::join_gifs(&args.parts, &args.out)?;
            say!(
                "wrote       {} ({} parts, {frames} frames)",
                args.out.display(),
                args.parts.len()
            );
        }
        Some("mp4") => {
            crowd::asset::join::join_videos(&args.parts, &args.out)?;
            say!(
                "wrote       {} ({} parts)",
                args.out.display(),
                args.parts.len()
            );
        }
        _ => bail!(
            "{}: give a .gif or an .mp4 to join into",
            args.out.display()
        ),
    }
    Ok(())
}

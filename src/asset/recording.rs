//! Recorded runs (`.crowdrun`): a scenario simulated once, its bodies' motion states at every
//! frame of a rate, so that any frame range can be drawn again without stepping. The format is
//! documented in `docs/recording.md`:
//!
//! - `CROWDRUN` and the format's version (u32, little-endian);
//! - the header's length (u32) and the header, JSON: the scenario's name and an FNV-1a hash of
//!   its file, the agents, the rate, the frame count, the seed, the gait's hash and the
//!   skeleton's joint count, and a CRC-32 of the JSON itself after it;
//! - the frames, each `agents` states of 16 little-endian f32 (position x, z, heading, speed,
//!   phase, time, then each foot's hold x, y, z and 1 if held, 0 if free, then each foot's
//!   step progress), then a CRC-32 of the frame.
//!
//! Written under a temporary name and renamed when complete (the frame count in the header is
//! filled in then); read with every check: a mismatched version, a corrupt header or frame, or
//! a truncated file is refused with the reason.

use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};

use super::output::OutputFile;
use crate::error::{Error, Result};
use crate::sim::motion::MotionState;

const MAGIC: &[u8; 8] = b"CROWDRUN";
pub const VERSION: u32 = 3;
/// Floats a state takes.
const STATE_FLOATS: usize = 16;
/// Bytes an agent takes in a frame.
pub const STATE_BYTES: usize = STATE_FLOATS * 4;
/// Room left for the header to grow when its frame count is filled in.
const HEADER_ROOM: usize = 4096;

/// What a recording is of: enough to rebuild the scene it replays and to refuse the wrong one.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordingHeader {
    /// The scenario as given (a shipped name or a file), and its file's FNV-1a hash.
    pub scenario: String,
    pub scenario_hash: u64,
    /// Agents the scenario was scaled to, if it was.
    pub scaled_agents: Option<usize>,
    /// The scenario's attributes set for the run (`--set PATH=VALUE`), in order.
    pub overrides: Vec<String>,
    pub agents: usize,
    pub fps: f32,
    pub frames: usize,
    pub seed: u64,
    /// The gait file the bodies walk with, its FNV-1a hash, and the joints of its skeleton.
    pub gait: String,
    pub gait_hash: u64,
    pub joints: usize,
}

/// FNV-1a, 64 bits: a file's fingerprint (not a defence against anyone).
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

impl RecordingHeader {
    fn to_json(&self) -> String {
        serde_json::json!({
            "scenario": self.scenario,
            "scenario_fnv1a": format!("{:016x}", self.scenario_hash),
            "scaled_agents": self.scaled_agents,
            "overrides": self.overrides,
            "agents": self.agents,
            "fps": self.fps,
            "frames": self.frames,
            "seed": self.seed,
            "gait": self.gait,
            "gait_fnv1a": format!("{:016x}", self.gait_hash),
            "joints": self.joints,
        })
        .to_string()
    }

    fn from_json(path: &Path, text: &str) -> Result<RecordingHeader> {
        let bad = |what: &str| {
            Error::in_file(
                path,
                format!("its header has no valid {what}; it is not a recording crowd can read"),
            )
        };
        let v: serde_json::Value = serde_json::from_str(text).map_err(|_| bad("JSON"))?;
        let hex = |key: &str| {
            v[key]
                .as_str()
                .and_then(|s| u64::from_str_radix(s, 16).ok())
                .ok_or_else(|| bad(key))
        };
        let whole = |key: &str| v[key].as_u64().map(|n| n as usize).ok_or_else(|| bad(key));
        Ok(RecordingHeader {
            scenario: v["scenario"]
                .as_str()
                .ok_or_else(|| bad("scenario"))?
                .to_string(),
            scenario_hash: hex("scenario_fnv1a")?,
            scaled_agents: v["scaled_agents"].as_u64().map(|n| n as usize),
            overrides: v["overrides"]
                .as_array()
                .and_then(|list| {
                    list.iter()
                        .map(|o| o.as_str().map(str::to_string))
                        .collect::<Option<Vec<_>>>()
                })
                .ok_or_else(|| bad("overrides"))?,
            agents: whole("agents")?,
            fps: v["fps"]
                .as_f64()
                .filter(|f| *f > 0.0)
                .ok_or_else(|| bad("fps"))? as f32,
            frames: whole("frames")?,
            seed: v["seed"].as_u64().ok_or_else(|| bad("seed"))?,
            gait: v["gait"].as_str().ok_or_else(|| bad("gait"))?.to_string(),
            gait_hash: hex("gait_fnv1a")?,
            joints: whole("joints")?,
        })
    }

    fn frame_bytes(&self) -> usize {
        self.agents * STATE_FLOATS * 4 + 4
    }
}

fn encode(states: &[MotionState], out: &mut Vec<u8>) {
    for s in states {
        let lock = |l: Option<Vec3>| l.map_or([0.0; 4], |p| [p.x, p.y, p.z, 1.0]);
        let (l, r) = (lock(s.locks[0]), lock(s.locks[1]));
        let floats = [
            s.position.x,
            s.position.y,
            s.heading,
            s.speed,
            s.phase,
            s.time,
            l[0],
            l[1],
            l[2],
            l[3],
            r[0],
            r[1],
            r[2],
            r[3],
            s.steps[0],
            s.steps[1],
        ];
        for f in floats {
            out.extend_from_slice(&f.to_le_bytes());
        }
    }
}

fn decode(bytes: &[u8]) -> Vec<MotionState> {
    bytes
        .chunks_exact(STATE_FLOATS * 4)
        .map(|c| {
            let f =
                |i: usize| f32::from_le_bytes([c[4 * i], c[4 * i + 1], c[4 * i + 2], c[4 * i + 3]]);
            let lock =
                |at: usize| (f(at + 3) != 0.0).then(|| Vec3::new(f(at), f(at + 1), f(at + 2)));
            MotionState {
                position: Vec2::new(f(0), f(1)),
                heading: f(2),
                speed: f(3),
                phase: f(4),
                time: f(5),
                locks: [lock(6), lock(10)],
                steps: [f(14), f(15)],
            }
        })
        .collect()
}

/// A recording being written, frame by frame.
pub struct RecordingWriter {
    file: OutputFile,
    header: RecordingHeader,
    frames: usize,
    buffer: Vec<u8>,
}

impl RecordingWriter {
    /// Starts `path`; `header.frames` is filled in by [`RecordingWriter::finish`].
    pub fn create(path: &Path, header: RecordingHeader) -> Result<RecordingWriter> {
        // Refused before the run rather than after it: the longest frame count it can take.
        let longest = RecordingHeader {
            frames: usize::MAX,
            ..header.clone()
        };
        if longest.to_json().len() > HEADER_ROOM {
            return Err(Error::in_file(path, format!("the recording's header would take more than {HEADER_ROOM} bytes: a scenario path or --set list of thousands of characters; shorten them")));
        }
        let mut file = OutputFile::create(path)?;
        let mut start = Vec::new();
        start.extend_from_slice(MAGIC);
        start.extend_from_slice(&VERSION.to_le_bytes());
        start.extend_from_slice(&[0; 4 + HEADER_ROOM + 4]);
        file.write_all(&start)
            .map_err(|e| file.error("the recording", e))?;
        Ok(RecordingWriter {
            file,
            header,
            frames: 0,
            buffer: Vec::new(),
        })
    }

    /// Adds the next frame: every agent's state.
    pub fn push(&mut self, states: &[MotionState]) -> Result<()> {
        if states.len() != self.header.agents {
            return Err(Error::in_file(
                self.file.path(),
                format!(
                    "a frame of {} states for {} agents",
                    states.len(),
                    self.header.agents
                ),
            ));
        }
        self.buffer.clear();
        encode(states, &mut self.buffer);
        let crc = crc32fast::hash(&self.buffer);
        self.buffer.extend_from_slice(&crc.to_le_bytes());
        self.file
            .write_all(&self.buffer)
            .map_err(|e| self.file.error("the recording", e))?;
        self.frames += 1;
        Ok(())
    }

    /// Fills in the frame count and gives the file its name.
    pub fn finish(mut self) -> Result<u64> {
        self.header.frames = self.frames;
        let json = self.header.to_json();
        let mut head = Vec::with_capacity(4 + HEADER_ROOM + 4);
        head.extend_from_slice(&(json.len() as u32).to_le_bytes());
        let mut padded = json.into_bytes();
        padded.resize(HEADER_ROOM, b' ');
        head.extend_from_slice(&padded);
        head.extend_from_slice(&crc32fast::hash(&padded).to_le_bytes());
        let bytes = (MAGIC.len() + 4 + head.len() + self.frames * self.header.frame_bytes()) as u64;
        let file = &mut self.file;
        file.seek(SeekFrom::Start((MAGIC.len() + 4) as u64))
            .and_then(|_| file.write_all(&head))
            .map_err(|e| file.error("the recording", e))?;
        self.file.commit()?;
        Ok(bytes)
    }
}

/// A recording opened for reading: its header checked, any frame read on demand.
pub struct Recording {
    path: PathBuf,
    pub header: RecordingHeader,
    reader: BufReader<File>,
    frames_at: u64,
}

impl Recording {
    pub fn open(path: &Path) -> Result<Recording> {
        let fail = |why: String| Error::in_file(path, why);
        let file = File::open(path).map_err(|e| fail(format!("cannot open: {e}")))?;
        let length = file
            .metadata()
            .map_err(|e| fail(format!("cannot open: {e}")))?
            .len();
        let mut reader = BufReader::new(file);
        let mut start = [0u8; 12];
        reader
            .read_exact(&mut start)
            .map_err(|_| fail("is too short to be a recording".into()))?;
        if &start[..8] != MAGIC {
            return Err(fail("is not a crowd recording (it does not start with CROWDRUN); record one with `crowd simulate --record`".into()));
        }
        let version = u32::from_le_bytes([start[8], start[9], start[10], start[11]]);
        if version != VERSION {
            return Err(fail(format!(
                "is a recording of format version {version}; this crowd reads version {VERSION}: record it again"
            )));
        }
        let mut head = vec![0u8; 4 + HEADER_ROOM + 4];
        reader
            .read_exact(&mut head)
            .map_err(|_| fail("ends inside its header: it is truncated".into()))?;
        let length_of_json = u32::from_le_bytes([head[0], head[1], head[2], head[3]]) as usize;
        let padded = &head[4..4 + HEADER_ROOM];
        let crc = u32::from_le_bytes(head[4 + HEADER_ROOM..].try_into().expect("4 bytes"));
        if crc32fast::hash(padded) != crc || length_of_json > HEADER_ROOM {
            return Err(fail(
                "has a corrupt header (its checksum does not match): record it again".into(),
            ));
        }
        let text = std::str::from_utf8(&padded[..length_of_json])
            .map_err(|_| fail("has a corrupt header (not UTF-8)".into()))?;
        let header = RecordingHeader::from_json(path, text)?;
        let frames_at = (12 + head.len()) as u64;
        let expected = frames_at + (header.frames * header.frame_bytes()) as u64;
        if length != expected {
            let held = length.saturating_sub(frames_at) / header.frame_bytes() as u64;
            return Err(fail(format!(
                "is {length} bytes where its {} frames need {expected}: it is truncated or has more at its end ({held} whole frames there); record it again",
                header.frames
            )));
        }
        Ok(Recording {
            path: path.to_path_buf(),
            header,
            reader,
            frames_at,
        })
    }

    /// Every agent's state at frame `frame`, checked against its checksum.
    pub fn frame(&mut self, frame: usize) -> Result<Vec<MotionState>> {
        let fail = |why: String| Error::in_file(&self.path, why);
        if frame >= self.header.frames {
            return Err(fail(format!(
                "has frames 0 to {}; frame {frame} is past its end",
                self.header.frames.saturating_sub(1)
            )));
        }
        let size = self.header.frame_bytes();
        let mut bytes = vec![0u8; size];
        self.reader
            .seek(SeekFrom::Start(self.frames_at + (frame * size) as u64))
            .and_then(|_| self.reader.read_exact(&mut bytes))
            .map_err(|e| fail(format!("cannot read frame {frame}: {e}")))?;
        let (states, crc) = bytes.split_at(size - 4);
        if crc32fast::hash(states) != u32::from_le_bytes(crc.try_into().expect("4 bytes")) {
            return Err(fail(format!(
                "frame {frame} is corrupt (its checksum does not match): record it again"
            )));
        }
        let states = decode(states);
        if let Some(i) = states
            .iter()
            .position(|s| !(s.position.is_finite() && s.heading.is_finite()))
        {
            return Err(fail(format!(
                "frame {frame}, agent {i}: its state is not finite"
            )));
        }
        Ok(states)
    }
}

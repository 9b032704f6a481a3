//! Recorded runs: what is written reads back the same, and a damaged file is refused with the
//! reason (a flipped byte in a frame or the header, a truncated tail, another format).

mod common;

use glam::{Vec2, Vec3};

use crowd::asset::recording::{Recording, RecordingHeader, RecordingWriter, VERSION};
use crowd::sim::motion::MotionState;

fn header(agents: usize) -> RecordingHeader {
    RecordingHeader {
        scenario: "crossing".into(),
        scenario_hash: 0x1234_5678_9abc_def0,
        scaled_agents: Some(agents),
        overrides: vec!["group[0].speed=1.5".into(), "door.width=1.2".into()],
        agents,
        fps: 30.0,
        frames: 0,
        seed: 7,
        gait: "keyframes/humanoid.gait.xml".into(),
        gait_hash: 42,
        joints: 17,
    }
}

fn states(agents: usize, frame: usize) -> Vec<MotionState> {
    (0..agents)
        .map(|i| {
            let mut s = MotionState::at(Vec2::new(i as f32, frame as f32 * 0.1), 0.3 * i as f32);
            s.speed = 1.2;
            s.phase = 0.25;
            s.time = frame as f32 / 30.0;
            s.locks = [Some(Vec3::new(i as f32, 0.0, 1.5)), None];
            s
        })
        .collect()
}

fn write(path: &std::path::Path, agents: usize, frames: usize) -> u64 {
    let mut writer = RecordingWriter::create(path, header(agents)).unwrap();
    for f in 0..frames {
        writer.push(&states(agents, f)).unwrap();
    }
    writer.finish().unwrap()
}

#[test]
fn a_recording_reads_back_every_frame_as_written() {
    let dir = common::temp_dir("recording");
    let path = dir.join("run.crowdrun");
    let bytes = write(&path, 5, 12);
    assert_eq!(bytes, std::fs::metadata(&path).unwrap().len());
    let mut run = Recording::open(&path).unwrap();
    assert_eq!(
        run.header,
        RecordingHeader {
            frames: 12,
            ..header(5)
        }
    );
    for f in [0, 7, 11] {
        assert_eq!(run.frame(f).unwrap(), states(5, f));
    }
    let error = run.frame(12).unwrap_err().to_string();
    assert!(error.contains("frames 0 to 11"), "{error}");
}

#[test]
fn a_damaged_recording_is_refused_with_the_reason() {
    let dir = common::temp_dir("recording-damaged");
    let path = dir.join("run.crowdrun");
    write(&path, 4, 6);
    let good = std::fs::read(&path).unwrap();
    let try_with = |bytes: &[u8]| {
        let bad = dir.join("bad.crowdrun");
        std::fs::write(&bad, bytes).unwrap();
        Recording::open(&bad).and_then(|mut r| {
            for f in 0..r.header.frames {
                r.frame(f)?;
            }
            Ok(())
        })
    };
    assert!(try_with(&good).is_ok());
    // A flipped byte in the last frame's states.
    let mut frame = good.clone();
    let at = frame.len() - 20;
    frame[at] ^= 0x10;
    let error = try_with(&frame).unwrap_err().to_string();
    assert!(error.contains("frame 5 is corrupt"), "{error}");
    // A flipped byte in the header's JSON.
    let mut head = good.clone();
    head[20] ^= 0x01;
    let error = try_with(&head).unwrap_err().to_string();
    assert!(error.contains("corrupt header"), "{error}");
    // A truncated tail.
    let error = try_with(&good[..good.len() - 3]).unwrap_err().to_string();
    assert!(
        error.contains("truncated") && error.contains("6 frames"),
        "{error}"
    );
    // Another format, and another version.
    let error = try_with(b"GIF89a.....................")
        .unwrap_err()
        .to_string();
    assert!(error.contains("not a crowd recording"), "{error}");
    let mut version = good.clone();
    version[8..12].copy_from_slice(&(VERSION + 1).to_le_bytes());
    let error = try_with(&version).unwrap_err().to_string();
    assert!(
        error.contains("format version") && error.contains("record it again"),
        "{error}"
    );
}

#[test]
fn an_unfinished_recording_leaves_no_file() {
    let dir = common::temp_dir("recording-unfinished");
    let path = dir.join("run.crowdrun");
    let mut writer = RecordingWriter::create(&path, header(3)).unwrap();
    writer.push(&states(3, 0)).unwrap();
    assert!(writer.push(&states(2, 1)).is_err());
    drop(writer);
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

#[test]
fn a_header_too_long_is_refused_before_the_run() {
    let dir = common::temp_dir("recording-long-header");
    let path = dir.join("run.crowdrun");
    let long = RecordingHeader {
        overrides: vec![format!("group[0].random.min={}", "1 ".repeat(3000))],
        ..header(3)
    };
    let error = RecordingWriter::create(&path, long)
        .err()
        .unwrap()
        .to_string();
    assert!(
        error.contains("4096 bytes") && error.contains("--set"),
        "{error}"
    );
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}

//! How an agent plays its clips: which clip, from where in it, how fast, and a crossfade from
//! the clip it played before. Kept apart from where the agent is (its placement), so that the
//! same player drives any locomotion.

use crate::anim::clip::Clip;
use crate::anim::sampling::clip_local_time;

/// A clip played from a phase at a rate, perhaps crossfading from the one before.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Player {
    /// Index into the crowd's clips.
    pub clip: usize,
    /// Where in its clip the agent starts, as a fraction of the clip's duration.
    pub phase: f32,
    /// Playback rate; it also scales the ground speed.
    pub rate: f32,
    /// A crossfade from the clip the agent played before, when it switched clips.
    pub blend: Option<ClipBlend>,
}

/// A crossfade into a player's clip from the one it played before: from crowd time `start`,
/// over `duration` seconds, the old clip's pose (played on as it was) blends into the new.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClipBlend {
    pub from_clip: usize,
    pub from_phase: f32,
    pub from_rate: f32,
    pub start: f32,
    /// Seconds, more than 0.
    pub duration: f32,
}

impl Player {
    /// The clip-local time at crowd time `t`.
    pub fn clip_time(&self, clips: &[Clip], t: f32) -> f32 {
        let clip = &clips[self.clip];
        clip_local_time(clip, t * self.rate + self.phase * clip.duration())
    }

    /// While crossfading at crowd time `t`: the previous clip, its clip-local time, and the
    /// weight of the current clip (0 at the start of the blend, 1 at its end).
    pub fn blend(&self, clips: &[Clip], t: f32) -> Option<(usize, f32, f32)> {
        let b = self.blend?;
        let weight = ((t - b.start) / b.duration).clamp(0.0, 1.0);
        (weight < 1.0).then(|| {
            let clip = &clips[b.from_clip];
            (
                b.from_clip,
                clip_local_time(clip, t * b.from_rate + b.from_phase * clip.duration()),
                weight,
            )
        })
    }
}

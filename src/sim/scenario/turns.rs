//! Who goes first where pedestrians queue for a door, and the personal space that gives way
//! between people walking together (`queue_turn`, `held_to_its_way` and `personal_space` in
//! `shaders/orca.wgsl`).

use glam::Vec2;

use super::draws::mix;
use super::{CrowdModel, Goals, Simulation};

/// The distance two pedestrians of radii `a` and `b`, `distance` apart, keep for ORCA: their
/// radii and a `margin` each; but where a crowd walking together (`relative` velocity under
/// [`TOGETHER`]) has pressed them closer than that, [`PERSONAL_SPACE_GIVE`] less than they
/// are apart, down to their radii. Personal space gives way in a dense crowd (people stand at
/// 4-5 per square metre), bodies do not; ORCA pushing pressed neighbours back out to the full
/// margin within a step only makes a dense crowd tremble and spread. Those who meet keep the
/// whole margin.
pub fn personal_space(a: f32, b: f32, margin: f32, distance: f32, relative: Vec2) -> f32 {
    let full = a + b + 2.0 * margin;
    if relative.length_squared() >= TOGETHER * TOGETHER {
        return full;
    }
    (distance - PERSONAL_SPACE_GIVE).clamp(a + b, full)
}

/// Of two pedestrians in a queue, whose turn it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Turn {
    Mine,
    Theirs,
}

/// Of agents `i` and `j` on the same route, at waypoints `stages` of it (`to`: from `i` to
/// `j`; `mine` and `theirs`: their unit preferred directions), who goes first: the one
/// further along the route, or at the same waypoint the one ahead along the way they share
/// (the mean of their directions), or where neither is ahead by more than [`QUEUE_TIE`], the
/// one whose index hashes higher. Reciprocal avoidance between people pressing for a door
/// leaves each waiting for the other (an arch that lasts as long as they press); people take
/// turns, those behind making way.
pub fn goes_first(
    i: usize,
    j: usize,
    stages: (u32, u32),
    to: Vec2,
    mine: Vec2,
    theirs: Vec2,
) -> Turn {
    let ahead = to.dot(mine + theirs) * 0.5;
    let first = if stages.0 != stages.1 {
        stages.0 > stages.1
    } else if ahead.abs() > QUEUE_TIE {
        ahead < 0.0
    } else {
        mix(i as u32) > mix(j as u32)
    };
    if first {
        Turn::Mine
    } else {
        Turn::Theirs
    }
}

/// The velocity of neighbour `velocity` (`to`: the way to it) that an agent walking along
/// `way` avoids when it is the neighbour's turn: the neighbour ahead stepping back towards it
/// counts as standing, so that a step back does not ripple down the queue (the contacts push
/// instead).
pub fn held_to_its_way(velocity: Vec2, to: Vec2, way: Vec2) -> Vec2 {
    if to.dot(way) <= 0.0 {
        return velocity;
    }
    velocity - to * (velocity.dot(to) / to.length_squared()).min(0.0)
}

/// Metres one of two in a queue must be ahead of the other to go first.
pub const QUEUE_TIE: f32 = 0.03;

/// How much closer than they are ORCA lets two pressed neighbours come, metres.
pub const PERSONAL_SPACE_GIVE: f32 = 0.03;

/// Neighbours whose velocities differ by less than this (m/s) walk together.
pub const TOGETHER: f32 = 1.0;

impl Simulation {
    /// The group agent `i` queues in: its own, where it is a pedestrian following waypoints.
    pub(super) fn queue(&self, i: usize) -> Option<usize> {
        let group = self.group_of[i];
        let queues = self.avoidance.model == CrowdModel::Pedestrian
            && matches!(self.goals[group], Goals::Waypoints(_));
        queues.then_some(group)
    }

    /// Of agent `i`, queueing in `group`, and its neighbour `j` (`to` from `i`), whose turn it
    /// is by [`goes_first`] where `j` is in the same queue and walks the same way (`way`: `i`'s
    /// unit preferred direction); `None` where it is not.
    pub(super) fn turn(
        &self,
        i: usize,
        j: usize,
        group: usize,
        to: Vec2,
        way: Vec2,
    ) -> Option<Turn> {
        let theirs = self.preferred[j].normalize_or_zero();
        let same = self.group_of[j] == group && way.dot(theirs) > 0.0;
        same.then(|| {
            let stages = (self.progress[i].waypoint, self.progress[j].waypoint);
            goes_first(i, j, stages, to, way, theirs)
        })
    }
}

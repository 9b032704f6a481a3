//! What a command draws, chosen once from its options: agents playing clips (the paper's
//! crowd), a walking crowd on the speed wave, or a scenario whose agents have bodies. `crowd
//! render` and `crowd view` take one and ask it for the skeleton, the bodies, the ground and
//! the walls; each then makes the compute pass that animates it.

use super::lod::BodyBoxes;
use super::scene::{wall_boxes, WallBox};
use crate::anim::crowd::Crowd;
use crate::anim::skeleton::Skeleton;
use crate::sim::scenario::Simulation;
use crate::sim::walkers::Walkers;

pub enum CrowdScene {
    /// Agents playing clips, as in the paper.
    Clips(Crowd),
    /// A walking crowd on a gait, its desired speeds on the speed wave.
    Walking(Walkers),
    /// A scenario whose agents have bodies (`Simulation::with_bodies`).
    Scenario(Box<Simulation>),
}

/// What a scene's agents are drawn from: clips, or bodies on a gait.
enum Drawn<'a> {
    Clips(&'a Crowd),
    OnGait(&'a Walkers),
}

impl CrowdScene {
    fn drawn(&self) -> Drawn<'_> {
        match self {
            CrowdScene::Clips(crowd) => Drawn::Clips(crowd),
            CrowdScene::Walking(walkers) => Drawn::OnGait(walkers),
            CrowdScene::Scenario(sim) => Drawn::OnGait(
                sim.bodies()
                    .expect("a scene's scenario has bodies (Simulation::with_bodies)"),
            ),
        }
    }

    pub fn skeleton(&self) -> &Skeleton {
        match self.drawn() {
            Drawn::Clips(crowd) => crowd.skeleton(),
            Drawn::OnGait(walkers) => walkers.skeleton(),
        }
    }

    pub fn agents(&self) -> usize {
        match self.drawn() {
            Drawn::Clips(crowd) => crowd.agents().len(),
            Drawn::OnGait(walkers) => walkers.len(),
        }
    }

    /// The boxes each agent is drawn with at each level of detail.
    pub fn bodies(&self) -> BodyBoxes {
        match self.drawn() {
            Drawn::Clips(crowd) => BodyBoxes::of_crowd(crowd),
            Drawn::OnGait(walkers) => BodyBoxes::of_walkers(walkers),
        }
    }

    /// The side of the square ground, metres.
    pub fn ground_size(&self) -> f32 {
        match self.drawn() {
            Drawn::Clips(crowd) => crowd.ground_size(),
            Drawn::OnGait(walkers) => walkers.ground_size(),
        }
    }

    /// A scenario's obstacles as wall boxes; none otherwise.
    pub fn walls(&self) -> Vec<WallBox> {
        match self {
            CrowdScene::Scenario(sim) => wall_boxes(sim.obstacle_polygons()),
            _ => Vec::new(),
        }
    }
}

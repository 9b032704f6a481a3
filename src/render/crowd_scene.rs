//! What a command draws, chosen once from its options: agents playing clips (the paper's
//! crowd), a walking crowd on the speed wave, or a scenario whose agents have bodies. `crowd
//! render` and `crowd view` take a [`CrowdScene`] and ask it for the skeleton, the bodies, the
//! ground and the walls, then make it an [`AnimatedScene`]: the scene with the compute pass
//! that animates it, which the draw pass reads. A new scene kind is a variant of both, here.

use glam::{Mat4, Vec2};

use super::animate::{AnimatePass, Animation};
use super::draw::checker_size;
use super::layout::GpuMotionState;
use super::lod::BodyBoxes;
use super::lod::Level;
use super::motion::MotionPass;
use super::scene::{self, wall_boxes, Camera, CameraRig, Followed, WallBox};
use super::simulation::SimulatedCrowd;
use super::RenderError;
use crate::anim::crowd::Crowd;
use crate::anim::skeleton::Skeleton;
use crate::anim::skinning::SkinnedMesh;
use crate::asset::export::{ExportCrowd, Ground, JointBox, WorldBox};
use crate::asset::recording::Recording;
use crate::sim::motion::GaitScratch;
use crate::sim::scenario::Simulation;
use crate::sim::walkers::Walkers;
use crate::vk::frame::Idle;
use crate::vk::GpuContext;

pub enum CrowdScene {
    /// Agents playing clips, as in the paper.
    Clips(Crowd),
    /// A walking crowd on a gait, its desired speeds on the speed wave.
    Walking(Walkers),
    /// A scenario whose agents have bodies (`Simulation::with_bodies`).
    Scenario(Box<Simulation>),
    /// A recorded run of a scenario with bodies, drawn again without stepping.
    Replay(Box<Replay>),
}

/// A recorded run drawn again: the scenario rebuilt as it was recorded (for its bodies, walls
/// and ground, never stepped), its bodies' states read from the recording frame by frame,
/// from frame `first` on.
pub struct Replay {
    pub sim: Simulation,
    pub run: Recording,
    pub first: usize,
}

impl Replay {
    /// The recorded frame drawn at time `t` of the replay (the viewer scrubs to times before
    /// 0, the frames before the first).
    pub fn frame_at(&self, t: f32) -> usize {
        let frame = self.first as f64 + (f64::from(t) * f64::from(self.run.header.fps)).round();
        frame.max(0.0) as usize
    }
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
            CrowdScene::Replay(replay) => {
                Drawn::OnGait(replay.sim.bodies().expect("a replay's scenario has bodies"))
            }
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

    /// What an export of `frames` frames at `fps` holds of this scene: its bone boxes (or
    /// `mesh`, worn instead), its walls and its ground, in the colours crowd draws them.
    pub fn export_crowd(
        &self,
        name: String,
        mesh: Option<SkinnedMesh>,
        frames: usize,
        fps: f32,
    ) -> ExportCrowd {
        let boxes = match mesh {
            Some(_) => Vec::new(),
            None => self
                .bodies()
                .level(Level::Near)
                .iter()
                .map(|b| JointBox {
                    joint: b.joint,
                    center: b.center,
                    size: b.size,
                    rotation: b.rotation,
                    color: b.color,
                })
                .collect(),
        };
        let walls = self
            .walls()
            .iter()
            .map(|w| WorldBox {
                center: w.center,
                size: w.size,
                yaw: w.yaw,
                color: scene::WALL,
            })
            .collect();
        let size = self.ground_size();
        ExportCrowd {
            name,
            skeleton: self.skeleton().clone(),
            agents: self.agents(),
            mesh,
            boxes,
            walls,
            ground: Some(Ground {
                size,
                cell: checker_size(size),
                light: scene::GROUND_LIGHT,
                dark: scene::GROUND_DARK,
            }),
            frames,
            fps,
        }
    }

    /// A scenario's obstacles as wall boxes; none otherwise.
    pub fn walls(&self) -> Vec<WallBox> {
        match self {
            CrowdScene::Scenario(sim) => wall_boxes(sim.obstacle_polygons()),
            CrowdScene::Replay(replay) => wall_boxes(replay.sim.obstacle_polygons()),
            _ => Vec::new(),
        }
    }
}

/// Where a scenario is stepped. Either way its bodies are posed on the GPU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepsOn {
    /// All its steps as compute passes; its state stays on the GPU.
    Gpu,
    /// The CPU reference steps it; each frame uploads its bodies' states.
    Cpu,
}

impl StepsOn {
    pub fn describe(self) -> &'static str {
        match self {
            StepsOn::Gpu => "the GPU",
            StepsOn::Cpu => "the CPU",
        }
    }
}

/// A scene animated by the CPU reference, forward in time: the world matrices the GPU passes
/// write, with no device (`crowd export`, and tests against the GPU).
pub struct CpuScene {
    scene: CrowdScene,
    /// Steps taken by a walking crowd (a scenario counts its own).
    steps: usize,
    scratch: Option<GaitScratch>,
}

impl CpuScene {
    pub fn new(scene: CrowdScene) -> CpuScene {
        let scratch = match scene.drawn() {
            Drawn::Clips(_) => None,
            Drawn::OnGait(walkers) => Some(GaitScratch::new(walkers.skeleton())),
        };
        CpuScene {
            scene,
            steps: 0,
            scratch,
        }
    }

    pub fn scene(&self) -> &CrowdScene {
        &self.scene
    }

    /// Every agent's joint world matrices at time `t`, agent-major. A walking crowd or a
    /// scenario first steps on to the step nearest `t`, as the GPU passes do; it never steps
    /// back, so a `t` before the last one's gives the last one's frame. A replay reads its
    /// frame, which fails where the recording is damaged.
    pub fn frame(&mut self, t: f32) -> crate::error::Result<Vec<Mat4>> {
        Ok(match &mut self.scene {
            CrowdScene::Clips(crowd) => crowd.animate(t),
            CrowdScene::Walking(walkers) => {
                let target = (f64::from(t.max(0.0)) / f64::from(walkers.dt())).round() as usize;
                let scratch = self.scratch.as_mut().expect("a walking crowd has scratch");
                while self.steps < target {
                    walkers.step(scratch);
                    self.steps += 1;
                }
                walkers.poses()
            }
            CrowdScene::Scenario(sim) => {
                let target = steps_to(sim, t);
                while sim.steps < target {
                    sim.step();
                }
                sim.bodies().expect("a scene's scenario has bodies").poses()
            }
            CrowdScene::Replay(replay) => {
                let states = replay.run.frame(replay.frame_at(t))?;
                let bodies = replay
                    .sim
                    .bodies_mut()
                    .expect("a replay's scenario has bodies");
                bodies.set_states(states);
                bodies.poses()
            }
        })
    }
}

/// A scene with the compute pass that animates it, frame by frame.
pub enum AnimatedScene {
    /// Agents playing clips: the animate pass.
    Clips(Crowd, Box<AnimatePass>),
    /// A walking crowd on the speed wave: the motion pass steps and poses it.
    Walking(Box<Walkers>, Box<MotionPass>),
    /// A scenario stepped and posed on the GPU (the CPU's copy keeps its start).
    ScenarioOnGpu(Box<Simulation>, Box<SimulatedCrowd>),
    /// A scenario stepped on the CPU; the motion pass poses the bodies' uploaded states.
    ScenarioOnCpu(Box<Simulation>, Box<MotionPass>),
    /// A recorded run; the motion pass poses the recorded states of the frame last uploaded.
    Replayed(Box<Replay>, Box<MotionPass>, Option<usize>),
}

impl AnimatedScene {
    /// Makes the pass that animates `scene`; a scenario is stepped where `steps_on` says.
    pub fn new(
        ctx: &GpuContext,
        scene: CrowdScene,
        steps_on: StepsOn,
    ) -> Result<AnimatedScene, RenderError> {
        Ok(match (scene, steps_on) {
            (CrowdScene::Clips(crowd), _) => {
                let pass = Box::new(AnimatePass::new(ctx, &crowd, false)?);
                AnimatedScene::Clips(crowd, pass)
            }
            (CrowdScene::Walking(walkers), _) => {
                let pass = Box::new(MotionPass::new(ctx, &walkers, false)?);
                AnimatedScene::Walking(Box::new(walkers), pass)
            }
            (CrowdScene::Scenario(sim), StepsOn::Gpu) => {
                let pass = Box::new(SimulatedCrowd::new(ctx, &sim)?);
                AnimatedScene::ScenarioOnGpu(sim, pass)
            }
            (CrowdScene::Scenario(sim), StepsOn::Cpu) => {
                let walkers = sim.bodies().expect("a scene's scenario has bodies");
                let pass = Box::new(MotionPass::posing(ctx, walkers)?);
                AnimatedScene::ScenarioOnCpu(sim, pass)
            }
            (CrowdScene::Replay(replay), _) => {
                let walkers = replay.sim.bodies().expect("a replay's scenario has bodies");
                let pass = Box::new(MotionPass::posing(ctx, walkers)?);
                AnimatedScene::Replayed(replay, pass, None)
            }
        })
    }

    /// The pass whose output (world matrices, agent-major) the draw pass reads.
    pub fn animation(&self) -> &dyn Animation {
        match self {
            AnimatedScene::Clips(_, pass) => pass.as_ref(),
            AnimatedScene::Walking(_, pass)
            | AnimatedScene::ScenarioOnCpu(_, pass)
            | AnimatedScene::Replayed(_, pass, _) => pass.as_ref(),
            AnimatedScene::ScenarioOnGpu(_, pass) => pass.as_ref(),
        }
    }

    pub fn len(&self) -> usize {
        match self {
            AnimatedScene::Clips(crowd, _) => crowd.agents().len(),
            _ => self.walkers().map_or(0, Walkers::len),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Where a scenario is stepped; `None` for other scenes.
    pub fn steps_on(&self) -> Option<StepsOn> {
        match self {
            AnimatedScene::ScenarioOnGpu(..) => Some(StepsOn::Gpu),
            AnimatedScene::ScenarioOnCpu(..) => Some(StepsOn::Cpu),
            _ => None,
        }
    }

    /// The walking members (a scenario's bodies), as they started; `None` for clips.
    pub fn walkers(&self) -> Option<&Walkers> {
        match self {
            AnimatedScene::Clips(..) => None,
            AnimatedScene::Walking(walkers, _) => Some(walkers),
            AnimatedScene::ScenarioOnGpu(sim, _) | AnimatedScene::ScenarioOnCpu(sim, _) => {
                sim.bodies()
            }
            AnimatedScene::Replayed(replay, ..) => replay.sim.bodies(),
        }
    }

    /// The pass that poses the walking members, whose states it holds; `None` for clips.
    pub fn motion(&self) -> Option<&MotionPass> {
        match self {
            AnimatedScene::Clips(..) => None,
            AnimatedScene::Walking(_, pass)
            | AnimatedScene::ScenarioOnCpu(_, pass)
            | AnimatedScene::Replayed(_, pass, _) => Some(pass),
            AnimatedScene::ScenarioOnGpu(_, crowd) => Some(&crowd.bodies),
        }
    }

    /// Whether a scenario stepped on the CPU has steps to take to reach time `t`.
    pub fn cpu_steps_due(&self, t: f32) -> bool {
        match self {
            AnimatedScene::ScenarioOnCpu(sim, _) => sim.steps < steps_to(sim, t),
            AnimatedScene::Replayed(replay, _, shown) => *shown != Some(replay.frame_at(t)),
            _ => false,
        }
    }

    /// A replay's first frame, the recording's frame count and rate; `None` for other scenes.
    pub fn recorded_frames(&self) -> Option<(usize, usize, f32)> {
        match self {
            AnimatedScene::Replayed(replay, ..) => Some((
                replay.first,
                replay.run.header.frames,
                replay.run.header.fps,
            )),
            _ => None,
        }
    }

    /// The recorded frame a replay shows at time `t` (`Replay::frame_at`); `None` for other
    /// scenes.
    pub fn recorded_frame_at(&self, t: f32) -> Option<usize> {
        match self {
            AnimatedScene::Replayed(replay, ..) => Some(replay.frame_at(t)),
            _ => None,
        }
    }

    /// The recorded frame a replay starts at; 0 for the other scenes.
    pub fn first_recorded_frame(&self) -> usize {
        match self {
            AnimatedScene::Replayed(replay, ..) => replay.first,
            _ => 0,
        }
    }

    /// Readies a replay for its lead-in (`DrawPass::advance_levels` over the frames before
    /// its first).
    pub fn prepare_lead_in(&mut self, ctx: &GpuContext) -> Result<(), RenderError> {
        match self {
            AnimatedScene::Replayed(_, pass, _) => pass.prepare_root_pose(ctx),
            _ => Ok(()),
        }
    }

    /// Uploads recorded frame `frame` of a replay, whatever frame its time would show (for the
    /// frames before its first); other scenes are left as they are. No frame that reads the
    /// states may be in flight.
    pub fn show_recorded_frame(
        &mut self,
        ctx: &GpuContext,
        frame: usize,
    ) -> Result<(), RenderError> {
        if let AnimatedScene::Replayed(replay, pass, shown) = self {
            if *shown != Some(frame) {
                let states = replay.run.frame(frame)?;
                pass.upload_states(ctx, &states)?;
                *shown = Some(frame);
            }
        }
        Ok(())
    }

    /// Brings a scenario stepped on the CPU up to time `t` and uploads its bodies' states,
    /// and waits; no frame that reads the states may be in flight (as for
    /// [`MotionPass::upload_states`]). The other scenes step in their frames' compute work.
    pub fn step_on_cpu_to(&mut self, ctx: &GpuContext, t: f32) -> Result<(), RenderError> {
        if let AnimatedScene::Replayed(replay, ..) = self {
            let frame = replay.frame_at(t);
            return self.show_recorded_frame(ctx, frame);
        }
        let AnimatedScene::ScenarioOnCpu(sim, pass) = self else {
            return Ok(());
        };
        let target = steps_to(sim, t);
        if sim.steps >= target {
            return Ok(());
        }
        while sim.steps < target {
            sim.step();
        }
        pass.upload_states(ctx, sim.bodies().expect("a scenario with bodies").states())
    }

    /// Walking member `i` wants `velocity` from now on (a scenario's agent prefers it over its
    /// goals), once no frame is in flight. Clips are steered through [`Crowd::steer`].
    pub fn steer_walker(
        &mut self,
        ctx: &GpuContext,
        idle: &Idle,
        i: usize,
        velocity: Vec2,
    ) -> Result<(), RenderError> {
        match self {
            AnimatedScene::Clips(..) => Ok(()),
            AnimatedScene::Walking(_, pass) => {
                pass.set_desired(idle, i, velocity);
                Ok(())
            }
            AnimatedScene::ScenarioOnCpu(sim, _) => {
                sim.steer(i, Some(velocity));
                Ok(())
            }
            // A recording is what it is.
            AnimatedScene::Replayed(..) => Ok(()),
            AnimatedScene::ScenarioOnGpu(sim, crowd) => {
                sim.steer(i, Some(velocity));
                crowd.simulation.steer(ctx, idle, i, Some(velocity))
            }
        }
    }

    /// The camera for the frame at `t`. A followed walker is where `state` (the last frame's
    /// state of it) puts it.
    pub fn camera(&self, rig: &CameraRig, t: f32, state: Option<GpuMotionState>) -> Camera {
        match self {
            AnimatedScene::Clips(crowd, _) => rig.camera(crowd, t),
            _ => {
                let followed = rig.follow.and(state).map(|s| Followed {
                    root: glam::Vec3::new(s.position[0], 0.0, s.position[1]),
                    heading: s.heading,
                    scale: 1.0,
                });
                let ground = self.walkers().map_or(0.0, Walkers::ground_size);
                rig.frame(ground, followed)
            }
        }
    }
}

/// The steps of `sim` that reach time `t`: where every command that draws a scenario at `t`
/// has stepped it to.
pub fn steps_to(sim: &Simulation, t: f32) -> usize {
    (t.max(0.0) / sim.dt()).round() as usize
}

//! The GPU data layout, defined once here: the structs, the bindings and the entry points of
//! each pass. The WGSL declares the same; tests/layout.rs reads the shaders with naga and
//! checks sizes, offsets, binding names and numbers, entry points and mode codes against
//! these.

use bytemuck::{Pod, Zeroable};
use glam::Vec4;

use crate::anim::clip::Clip;
use crate::anim::crowd::Crowd;
use crate::anim::interp::{acos_unit, Interpolation, SLERP_NLERP_DOT};
use crate::anim::skeleton::Skeleton;
use crate::anim::transform::Transform;

pub use crate::anim::matrix::JointMatrix;
use crate::vk::descriptors::{Binding, EntryUses};

/// `shaders/animate.wgsl`.
pub mod animate {
    use super::{Binding, EntryUses};

    pub const PARENTS: Binding = Binding::new(0, "parents");
    pub const CLIPS: Binding = Binding::new(1, "clips");
    pub const KEY_TIMES: Binding = Binding::new(2, "key_times");
    pub const POSES: Binding = Binding::new(3, "poses");
    pub const MODES: Binding = Binding::new(4, "modes");
    pub const AGENTS: Binding = Binding::new(5, "agents");
    pub const OUTPUT: Binding = Binding::new(6, "output");
    /// Each key interval of each joint, ready to interpolate (super::GpuInterval).
    pub const INTERVALS: Binding = Binding::new(7, "intervals");
    pub const BINDINGS: [Binding; 8] = [
        PARENTS, CLIPS, KEY_TIMES, POSES, MODES, AGENTS, OUTPUT, INTERVALS,
    ];

    /// A thread per agent.
    pub const AGENT_ENTRY: &std::ffi::CStr = c"animate";
    /// A thread per joint of each agent.
    pub const JOINT_ENTRY: &std::ffi::CStr = c"animate_joints";
    /// Threads per workgroup of both entry points.
    pub const WORKGROUP_SIZE: u32 = 64;
    /// Both entry points (the agent one as made for each skeleton).
    pub const USES: EntryUses = EntryUses {
        entry: JOINT_ENTRY,
        reads: &[PARENTS, CLIPS, KEY_TIMES, AGENTS, INTERVALS],
        writes: &[OUTPUT],
    };
    /// The WGSL constants that name [`crate::anim::interp::Interpolation`] codes.
    pub const MODE_CONSTANTS: [(&str, crate::anim::interp::Interpolation); 3] = [
        ("MODE_SLERP", crate::anim::interp::Interpolation::Slerp),
        ("MODE_NLERP", crate::anim::interp::Interpolation::Nlerp),
        ("MODE_STEP", crate::anim::interp::Interpolation::Step),
    ];
}

/// `shaders/motion.wgsl`: the clips as `animate` binds them (0-4), the states, the world
/// matrices at the same binding as `animate`'s, then the walking crowd's own.
pub mod motion {
    use super::animate::{CLIPS, KEY_TIMES, MODES, OUTPUT, PARENTS, POSES};
    use super::{Binding, EntryUses};

    pub const STATES: Binding = Binding::new(5, "states");
    pub const DESIRED: Binding = Binding::new(7, "desired");
    pub const GAIT: Binding = Binding::new(8, "gait");
    pub const WAVES: Binding = Binding::new(9, "waves");
    pub const BINDINGS: [Binding; 10] = [
        PARENTS, CLIPS, KEY_TIMES, POSES, MODES, STATES, OUTPUT, DESIRED, GAIT, WAVES,
    ];

    /// Desired velocities from the members' steering.
    pub const STEER_ENTRY: &std::ffi::CStr = c"steer";
    /// The motion step and the feet's locks.
    pub const STEP_ENTRY: &std::ffi::CStr = c"step";
    /// World matrices from the states.
    pub const POSE_ENTRY: &std::ffi::CStr = c"pose";
    /// Joint 0's world matrix alone, for the cull pass's lead-in into a replay.
    pub const POSE_ROOT_ENTRY: &std::ffi::CStr = c"pose_root";
    pub const ENTRY_POINTS: [&std::ffi::CStr; 4] =
        [STEER_ENTRY, STEP_ENTRY, POSE_ENTRY, POSE_ROOT_ENTRY];
    pub const WORKGROUP_SIZE: u32 = 64;
    pub const STEER_USES: EntryUses = EntryUses {
        entry: STEER_ENTRY,
        reads: &[STATES, WAVES],
        writes: &[DESIRED],
    };
    pub const STEP_USES: EntryUses = EntryUses {
        entry: STEP_ENTRY,
        reads: &[PARENTS, CLIPS, KEY_TIMES, POSES, MODES, DESIRED, GAIT],
        writes: &[STATES],
    };
    pub const POSE_USES: EntryUses = EntryUses {
        entry: POSE_ENTRY,
        reads: &[PARENTS, CLIPS, KEY_TIMES, POSES, MODES, STATES, GAIT],
        writes: &[OUTPUT],
    };
    pub const POSE_ROOT_USES: EntryUses = EntryUses {
        entry: POSE_ROOT_ENTRY,
        reads: &[CLIPS, KEY_TIMES, POSES, MODES, STATES, GAIT],
        writes: &[OUTPUT],
    };
}

pub mod simulation;
pub use simulation::{
    ContactDispatches, GpuContact, GpuGroup, GpuObstacleVertex, GpuOrcaAgent, GpuProgress,
    GpuStatus, SimParams,
};

/// Push constants of the walking crowd's passes.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct MotionParams {
    pub dt: f32,
    pub agent_count: u32,
    pub joint_count: u32,
    /// Clips of the gait, slowest first.
    pub gait_count: u32,
    /// 1 when the gait's first clip stands (speed 0).
    pub standing: u32,
    pub min_rate: f32,
    pub max_rate: f32,
    pub max_speed: f32,
    pub acceleration: f32,
    pub turn_rate: f32,
    /// [`crate::anim::gait::RELEASE`].
    pub release: f32,
    pub wave_period: f32,
    /// Ankle joints; `joint_count` when the skeleton has no feet to lock.
    pub left_ankle: u32,
    pub right_ankle: u32,
    /// Steps recorded before this one: which workgroups look for a foot to step
    /// (`sim::motion::looks_for_steps`).
    pub step_index: u32,
    pub pad0: u32,
}

/// A member's motion state on the GPU (`sim::motion::MotionState`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct GpuMotionState {
    pub position: [f32; 2],
    pub heading: f32,
    pub speed: f32,
    pub phase: f32,
    pub time: f32,
    /// How far each foot is through a standing body's step, 0 when not stepping.
    pub left_step: f32,
    pub right_step: f32,
    /// Where each foot is held (xyz); w is 1 while held, 0 when free.
    pub left_lock: [f32; 4],
    pub right_lock: [f32; 4],
}

/// A clip of the gait, slowest first.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuGaitClip {
    /// Index into the clips bound at [`animate::CLIPS`].
    pub clip: u32,
    pub speed: f32,
    pub duration: f32,
    pub stance: f32,
    pub left_down: f32,
    pub right_down: f32,
    /// 1 for a cycle with sync points, 0 for a clip in place.
    pub synced: u32,
    pub pad: u32,
}

/// A member's speed wave (`sim::walkers::Wave`); `sense` 0 holds the velocity the host set.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuWave {
    pub peak: f32,
    pub phase: f32,
    pub radius: f32,
    pub sense: f32,
}

/// `shaders/draw.wgsl`.
pub mod draw {
    use super::{Binding, EntryUses};

    pub const MATRICES: Binding = Binding::new(0, "matrices");
    pub const BONES: Binding = Binding::new(1, "bones");
    pub const TINTS: Binding = Binding::new(2, "tints");
    pub const PALETTE: Binding = Binding::new(3, "palette");
    pub const WALLS: Binding = Binding::new(4, "walls");
    /// The agents drawn at each level, `agent_count` slots a level (written by the cull pass).
    pub const VISIBLE: Binding = Binding::new(5, "visible");
    /// One `VkDrawIndexedIndirectCommand` a drawn level (written by the cull pass).
    pub const DRAW_ARGS: Binding = Binding::new(6, "draw_args");
    /// Each agent's level last frame, for hysteresis.
    pub const LEVELS: Binding = Binding::new(7, "levels");
    /// A skinned mesh's vertices (super::GpuMeshVertex) and each joint's inverse bind matrix.
    pub const MESH_VERTICES: Binding = Binding::new(8, "mesh_vertices");
    pub const INVERSE_BINDS: Binding = Binding::new(9, "inverse_binds");
    /// Each agent's joints' skinning matrices (world times inverse bind), by the skin pass.
    pub const SKIN_MATRICES: Binding = Binding::new(10, "skin_matrices");
    /// Test mode: one agent's skinned vertex positions (DrawPass::skinned_positions).
    pub const SKINNED_POSITIONS: Binding = Binding::new(11, "skinned_positions");
    pub const SKINNED_ENTRY: &std::ffi::CStr = c"skin_vertices";
    /// Each agent's level this frame, or hidden where it is not drawn (by the cull pass, for
    /// the compaction that lists the drawn agents in order).
    pub const DRAWN: Binding = Binding::new(12, "drawn");
    /// Per block of LIST_BLOCK_AGENTS agents: where its drawn agents start in each level's list.
    pub const BLOCKS: Binding = Binding::new(13, "blocks");
    /// The skin pass's `VkDispatchIndirectCommand`: workgroups for the near and middle lists'
    /// joints (written by the cull pass).
    pub const SKIN_GROUPS: Binding = Binding::new(14, "skin_groups");
    /// What draw.wgsl declares.
    pub const BINDINGS: [Binding; 9] = [
        MATRICES,
        BONES,
        TINTS,
        PALETTE,
        WALLS,
        VISIBLE,
        MESH_VERTICES,
        SKIN_MATRICES,
        SKINNED_POSITIONS,
    ];
    /// What skin.wgsl declares.
    pub const SKIN_BINDINGS: [Binding; 5] =
        [MATRICES, VISIBLE, DRAW_ARGS, INVERSE_BINDS, SKIN_MATRICES];
    pub const SKIN_ENTRY: &std::ffi::CStr = c"skin";
    /// What cull.wgsl declares.
    pub const CULL_BINDINGS: [Binding; 7] = [
        MATRICES,
        VISIBLE,
        DRAW_ARGS,
        LEVELS,
        DRAWN,
        BLOCKS,
        SKIN_GROUPS,
    ];

    pub const BONE_VERTEX: &std::ffi::CStr = c"bone_vertex";
    pub const BONE_FRAGMENT: &std::ffi::CStr = c"bone_fragment";
    pub const GROUND_VERTEX: &std::ffi::CStr = c"ground_vertex";
    pub const GROUND_FRAGMENT: &std::ffi::CStr = c"ground_fragment";
    pub const WALL_VERTEX: &std::ffi::CStr = c"wall_vertex";
    pub const IMPOSTOR_VERTEX: &std::ffi::CStr = c"impostor_vertex";
    pub const MESH_VERTEX: &std::ffi::CStr = c"mesh_vertex";
    pub const MESH_FRAGMENT: &std::ffi::CStr = c"mesh_fragment";
    pub const CHARACTER_VERTEX: &std::ffi::CStr = c"character_vertex";
    pub const CHARACTER_FRAGMENT: &std::ffi::CStr = c"character_fragment";
    pub const ENTRY_POINTS: [&std::ffi::CStr; 10] = [
        CHARACTER_VERTEX,
        CHARACTER_FRAGMENT,
        BONE_VERTEX,
        IMPOSTOR_VERTEX,
        MESH_VERTEX,
        MESH_FRAGMENT,
        BONE_FRAGMENT,
        GROUND_VERTEX,
        GROUND_FRAGMENT,
        WALL_VERTEX,
    ];
    pub const CULL_ENTRY: &std::ffi::CStr = c"cull";
    pub const CULL_WORKGROUP_SIZE: u32 = 64;
    /// One workgroup of this many threads finds where each block of agents starts in the
    /// lists; `scatter`, one thread a block (CULL_WORKGROUP_SIZE a group), lists them there.
    pub const COMPACT_ENTRY: &std::ffi::CStr = c"compact";
    pub const COMPACT_WORKGROUP_SIZE: u32 = 256;
    pub const SCATTER_ENTRY: &std::ffi::CStr = c"scatter";
    pub const LIST_BLOCK_AGENTS: u32 = 64;
    /// The level codes as cull.wgsl names them (render::lod::Level).
    pub const LEVEL_CONSTANTS: [(&str, crate::render::lod::Level); 4] = [
        ("LEVEL_NEAR", crate::render::lod::Level::Near),
        ("LEVEL_MIDDLE", crate::render::lod::Level::Middle),
        ("LEVEL_FAR", crate::render::lod::Level::Far),
        ("LEVEL_HIDDEN", crate::render::lod::Level::Hidden),
    ];
    pub const CULL_USES: EntryUses = EntryUses {
        entry: CULL_ENTRY,
        reads: &[MATRICES],
        writes: &[LEVELS, DRAWN],
    };
    pub const COMPACT_USES: EntryUses = EntryUses {
        entry: COMPACT_ENTRY,
        reads: &[DRAWN],
        writes: &[DRAW_ARGS, BLOCKS, SKIN_GROUPS],
    };
    pub const CULL_SCATTER_USES: EntryUses = EntryUses {
        entry: SCATTER_ENTRY,
        reads: &[DRAWN, BLOCKS],
        writes: &[VISIBLE],
    };
    pub const SKIN_USES: EntryUses = EntryUses {
        entry: SKIN_ENTRY,
        reads: &[MATRICES, VISIBLE, DRAW_ARGS, INVERSE_BINDS],
        writes: &[SKIN_MATRICES],
    };
    pub const SKINNED_USES: EntryUses = EntryUses {
        entry: SKINNED_ENTRY,
        reads: &[MESH_VERTICES, SKIN_MATRICES],
        writes: &[SKINNED_POSITIONS],
    };
    /// Every draw pipeline's stages (draw.wgsl but `skin_vertices`), which read only.
    pub const DRAW_READS: [Binding; 8] = [
        MATRICES,
        BONES,
        TINTS,
        PALETTE,
        WALLS,
        VISIBLE,
        MESH_VERTICES,
        SKIN_MATRICES,
    ];
}

/// Push constants: the only thing that changes per frame is `time`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct Params {
    pub time: f32,
    pub agent_count: u32,
    pub joint_count: u32,
    pub ground_size: f32,
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuClip {
    /// Index of the clip's first key in the key-time table (and, times the joint count, in
    /// the pose table).
    pub first_key: u32,
    pub key_count: u32,
    pub looping: u32,
    pub duration: f32,
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuPose {
    pub rotation: [f32; 4],
    /// xyz used; w is padding.
    pub translation: [f32; 4],
    /// xyz used; w is padding.
    pub scale: [f32; 4],
}

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuAgent {
    pub start: [f32; 2],
    pub direction: [f32; 2],
    /// sin and cos of half the heading.
    pub half_heading: [f32; 2],
    pub clip: u32,
    /// `phase * duration` of the agent's clip.
    pub time_offset: f32,
    pub rate: f32,
    /// `ground_speed * rate * scale`.
    pub speed: f32,
    pub scale: f32,
    /// The crossfade from the previous clip (see `ClipBlend`); `blend_duration` 0 when none.
    pub from_clip: u32,
    /// `from_phase * duration` of the previous clip.
    pub from_time_offset: f32,
    pub from_rate: f32,
    pub blend_start: f32,
    pub blend_duration: f32,
}

impl GpuAgent {
    /// Agent `i` of a crowd, with its derived values computed by the same f32 expressions as
    /// the CPU reference (`Crowd::agent_clip_time`, `Crowd::placement`).
    pub fn of(crowd: &Crowd, i: usize) -> GpuAgent {
        let a = crowd.agents()[i];
        let clip = &crowd.clips()[a.player.clip];
        let rotation = a.rotation();
        GpuAgent {
            start: a.start.to_array(),
            direction: a.direction().to_array(),
            half_heading: [rotation.y, rotation.w],
            clip: a.player.clip as u32,
            time_offset: a.player.phase * clip.duration(),
            rate: a.player.rate,
            speed: clip.ground_speed() * a.player.rate * a.scale,
            scale: a.scale,
            from_clip: a.player.blend.map_or(0, |b| b.from_clip as u32),
            from_time_offset: a.player.blend.map_or(0.0, |b| {
                b.from_phase * crowd.clips()[b.from_clip].duration()
            }),
            from_rate: a.player.blend.map_or(0.0, |b| b.from_rate),
            blend_start: a.player.blend.map_or(0.0, |b| b.start),
            blend_duration: a.player.blend.map_or(0.0, |b| b.duration),
        }
    }
}

/// Everything the compute shader reads, packed from a crowd.
pub struct CrowdData {
    pub clips: ClipData,
    pub agents: Vec<GpuAgent>,
}

/// A skeleton's clips as the passes that animate bind them.
#[derive(Debug, Clone)]
pub struct ClipData {
    pub parents: Vec<i32>,
    pub clips: Vec<GpuClip>,
    pub key_times: Vec<f32>,
    pub poses: Vec<GpuPose>,
    pub modes: Vec<u32>,
}

/// One joint between two keys of a clip, worked out once for every frame that falls between
/// them (as `anim::fast` keeps its keys): the second rotation already in the first's
/// hemisphere, and for slerp the angle between them and 1 / its sine, so the shader does no
/// dot product, flip or acos per joint.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct GpuInterval {
    pub from_rotation: [f32; 4],
    pub to_rotation: [f32; 4],
    pub from_translation: [f32; 3],
    /// Radians between the rotations (slerp).
    pub angle: f32,
    pub to_translation: [f32; 3],
    /// 1 / sin(angle) for slerp; 0 to lerp and normalise instead (nlerp, and slerp of keys
    /// closer than SLERP_NLERP_DOT).
    pub inverse_sine: f32,
    pub from_scale: [f32; 3],
    /// Interpolation code (crate::anim::interp::Interpolation::code).
    pub mode: u32,
    pub to_scale: [f32; 3],
    pub pad: u32,
}

impl GpuInterval {
    /// The interval from key pose `a` to `b` of a joint interpolated by `mode`.
    pub fn between(a: &Transform, b: &Transform, mode: Interpolation) -> GpuInterval {
        let from = Vec4::from(a.rotation);
        let mut to = Vec4::from(b.rotation);
        let (mut angle, mut inverse_sine) = (0.0, 0.0);
        if mode != Interpolation::Step {
            let mut d = from.dot(to);
            if d < 0.0 {
                to = -to;
                d = -d;
            }
            if mode == Interpolation::Slerp && d <= SLERP_NLERP_DOT {
                angle = acos_unit(d);
                inverse_sine = 1.0 / angle.sin();
            }
        }
        GpuInterval {
            from_rotation: from.to_array(),
            to_rotation: to.to_array(),
            from_translation: a.translation.to_array(),
            angle,
            to_translation: b.translation.to_array(),
            inverse_sine,
            from_scale: a.scale.to_array(),
            mode: mode.code(),
            to_scale: b.scale.to_array(),
            pad: 0,
        }
    }

    /// Every interval of the clips, as the poses are laid out: the interval from key k of a
    /// clip (to key k + 1, or to itself at the last key) of joint j at
    /// `(first_key + k) * joints + j`.
    pub fn pack(clip_list: &[Clip]) -> Vec<GpuInterval> {
        let mut out = Vec::new();
        for clip in clip_list {
            let (joints, keys) = (clip.joint_count(), clip.key_count());
            let poses = clip.poses();
            for k in 0..keys {
                let next = (k + 1).min(keys - 1);
                for j in 0..joints {
                    out.push(GpuInterval::between(
                        &poses[k * joints + j],
                        &poses[next * joints + j],
                        clip.interpolation()[j],
                    ));
                }
            }
        }
        out
    }
}

impl ClipData {
    pub fn pack(skeleton: &Skeleton, clip_list: &[Clip]) -> ClipData {
        let mut clips = Vec::new();
        let mut key_times = Vec::new();
        let mut poses = Vec::new();
        let mut modes = Vec::new();
        for clip in clip_list {
            clips.push(GpuClip {
                first_key: key_times.len() as u32,
                key_count: clip.key_count() as u32,
                looping: clip.looping() as u32,
                duration: clip.duration(),
            });
            key_times.extend_from_slice(clip.key_times());
            poses.extend(clip.poses().iter().map(|t| GpuPose {
                rotation: t.rotation.to_array(),
                translation: t.translation.extend(0.0).to_array(),
                scale: t.scale.extend(0.0).to_array(),
            }));
            modes.extend(clip.interpolation().iter().map(|m| m.code()));
        }
        ClipData {
            parents: skeleton.parent_indices(),
            clips,
            key_times,
            poses,
            modes,
        }
    }
}

impl CrowdData {
    /// Packs the crowd.
    pub fn pack(crowd: &Crowd) -> CrowdData {
        let agents = (0..crowd.agents().len())
            .map(|i| GpuAgent::of(crowd, i))
            .collect();
        CrowdData {
            clips: ClipData::pack(crowd.skeleton(), crowd.clips()),
            agents,
        }
    }
}

/// Push constants of the draw pass.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct DrawParams {
    pub view_proj: [[f32; 4]; 4],
    /// xyz: unit direction towards the light; w: ambient light.
    pub light: [f32; 4],
    pub joint_count: u32,
    pub ground_size: f32,
    pub checker_size: f32,
    /// Where the drawn level's boxes start in the bones buffer.
    pub first_box: u32,
    /// Where the level's agents start in the visible list.
    pub visible_offset: u32,
    /// The level drawn (render::lod::Level code).
    pub level: u32,
    /// 1: colour each body by its level instead of its parts.
    pub show_levels: u32,
    /// Vertices a body at the far level: 4 a quad.
    pub far_vertices: u32,
    /// xyz: the camera's position, which impostors face.
    pub eye: [f32; 4],
}

/// Push constants of the cull pass.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct CullParams {
    pub view_proj: [[f32; 4]; 4],
    pub agent_count: u32,
    pub joint_count: u32,
    /// Metres about joint 0 that a body stays within (render::lod::BodyBoxes::radius).
    pub radius: f32,
    /// Pixels of one metre seen from one metre away.
    pub pixels_per_unit: f32,
    pub near_pixels: f32,
    pub middle_pixels: f32,
    pub far_pixels: f32,
    pub hysteresis: f32,
    /// Indices a far body takes in the far level's one draw.
    pub far_indices: u32,
    pub pad0: u32,
    pub pad1: u32,
    pub pad2: u32,
}

/// `VkDrawIndexedIndirectCommand`: one drawn level's arguments.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq, Eq)]
pub struct GpuDrawArgs {
    /// Far: the far bodies' indices.
    pub index_count: u32,
    /// Near and middle: one instance a body.
    pub instance_count: u32,
    pub first_index: u32,
    pub vertex_offset: i32,
    pub first_instance: u32,
}

/// A bone box to draw: which joint carries it, where in the joint's space, and its colour.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuBone {
    pub center: [f32; 3],
    pub joint: u32,
    pub size: [f32; 3],
    pub pad: u32,
    /// The box's axes in the joint's space, as a quaternion (x, y, z, w).
    pub rotation: [f32; 4],
    pub color: [f32; 4],
}

/// Ground colours (linear RGBA, alpha 1).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct Palette {
    pub ground_light: [f32; 4],
    pub ground_dark: [f32; 4],
    pub surroundings: [f32; 4],
    /// A skinned mesh's base colour factor, which multiplies its texture.
    pub mesh_color: [f32; 4],
}

/// A skinned mesh's vertex: position and normal in bind space, texture coordinates, and up to
/// four joints (skeleton indices) with their weights.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct GpuMeshVertex {
    pub position: [f32; 3],
    pub u: f32,
    pub normal: [f32; 3],
    pub v: f32,
    pub joints: [u32; 4],
    pub weights: [f32; 4],
}

//! What can go wrong in crowd's GPU passes: a crowd, a simulation or a skeleton that does not
//! fit the device, and the errors of the Vulkan backend below them ([`GpuError`]). Each message
//! says what to do about it.

use crate::vk::GpuError;

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error(
        "a crowd of {humans} humans of {joints} joints needs a {bytes}-byte output buffer, over this device's \
         {limit_name} of {limit} bytes; the largest crowd that fits is {max_humans} humans"
    )]
    CrowdTooLarge {
        humans: usize,
        joints: usize,
        bytes: u64,
        limit_name: &'static str,
        limit: u64,
        max_humans: u64,
    },
    #[error(
        "a simulation of {agents} agents needs {needed} {what}, over this device's {limit_name} \
         of {limit}; the most agents that fit are {max_agents}: run fewer (--agents), or simulate \
         it on the CPU (crowd simulate --backend cpu)"
    )]
    SimulationTooLarge {
        agents: usize,
        what: &'static str,
        needed: u64,
        limit_name: &'static str,
        limit: u64,
        max_agents: u64,
    },
    #[error("the {shape} dispatch shape handles skeletons of up to {limit} joints, this one has {joints}: use --shape agent")]
    TooManyJoints {
        shape: &'static str,
        joints: usize,
        limit: usize,
    },
    #[error("drawing needs Vulkan 1.3 (dynamic rendering); {0} does not have it: update its driver, or pick another with --device")]
    NeedsVulkan13(String),
    /// A shader made at run time (for one skeleton) that does not compile: a bug in crowd.
    #[error("the {label} shader made for this skeleton does not compile (a bug in crowd, please report it): {message}")]
    ShaderCompile { label: String, message: String },
    /// A recorded run that cannot be read on (a corrupt frame, past its end).
    #[error(transparent)]
    Replay(#[from] crate::error::Error),
}

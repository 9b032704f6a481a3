//! `crowd view`: the crowd live in a resizable window, the same compute and draw passes as
//! `crowd render`, with keys to steer the selected agent as in the paper. Two frames are in
//! flight: the GPU draws one while the CPU records the next.
//!
//! - `app`: the winit application, which routes window events;
//! - `session`: the crowd, its passes and what the user does to them;
//! - `presenter`: the surface, the swapchain and the frames in flight;
//! - `input`: the controls and scripted runs; `camera`: the orbit camera; `steering`: how
//!   held keys turn and speed the selected agent.

mod app;
mod camera;
mod input;
mod presenter;
mod session;
mod steering;

use winit::event_loop::{ControlFlow, EventLoop};

pub use input::{parse_script, ScriptStep, CONTROLS, MAX_SCRIPT_SECONDS, MAX_WINDOW_SIDE};

use crate::vk::{GpuError, GpuOptions};
use app::App;

/// Why the viewer could not run.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error(transparent)]
    Render(#[from] crate::render::RenderError),
    #[error(transparent)]
    File(#[from] crate::Error),
    /// The window system (no display, a failed event loop).
    #[error("{0}")]
    Window(String),
}

type Result<T, E = ViewerError> = std::result::Result<T, E>;

pub struct ViewOptions {
    /// What is shown.
    pub scene: crate::render::crowd_scene::CrowdScene,
    /// Where a scenario is stepped.
    pub steps_on: crate::render::crowd_scene::StepsOn,
    /// What the scene is, for the line the viewer starts with.
    pub about: String,
    pub gpu: GpuOptions,
    pub size: (u32, u32),
    pub script: Option<Vec<ScriptStep>>,
    /// Write the last frame to this PNG file when the window closes.
    pub screenshot: Option<std::path::PathBuf>,
    /// Levels of detail, and whether agents are coloured by theirs.
    pub lod: crate::render::lod::LodSettings,
    pub show_levels: bool,
    /// A clip crowd's skinned mesh, drawn instead of its bone boxes.
    pub mesh: Option<crate::anim::skinning::SkinnedMesh>,
}

/// What a viewing session did, printed when it ends (tests read it).
#[derive(Debug, Clone, Default)]
pub struct ViewReport {
    pub frames: u64,
    pub swapchain_builds: u32,
    pub selected: usize,
    pub heading_degrees: f32,
    pub start_heading_degrees: f32,
    pub rate: f32,
    pub clip: String,
    /// The selected walker, in a walking crowd.
    pub walking: Option<WalkReport>,
    /// A replay's last frame shown, and the recording's frame count.
    pub recorded_frame: Option<(usize, usize)>,
    pub validation_errors: u32,
}

/// The selected walker when the viewer closed.
#[derive(Debug, Clone, Default)]
pub struct WalkReport {
    pub speed: f32,
    /// Set by the keys, if they steered it.
    pub desired_speed: Option<f32>,
    /// The gait's clips and weights at its speed.
    pub gait: String,
}

/// Opens the window and runs until Esc, the window closes or the script ends.
pub fn run(options: ViewOptions) -> Result<ViewReport> {
    let no_display = ["DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET"]
        .iter()
        .all(|v| std::env::var_os(v).is_none());
    let advice = "`crowd render` writes frames to files without one, or run the viewer on a virtual display: `xvfb-run -a crowd view`";
    if no_display {
        return Err(ViewerError::Window(format!(
            "cannot open a window: there is no display (DISPLAY is not set); {advice}"
        )));
    }
    let event_loop = EventLoop::new()
        .map_err(|e| ViewerError::Window(format!("cannot open a window ({e}); {advice}")))?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let mut app = App::new(options);
    event_loop
        .run_app(&mut app)
        .map_err(|e| ViewerError::Window(format!("the window's event loop failed: {e}")))?;
    if let Some(e) = app.error {
        return Err(e);
    }
    app.report
        .ok_or_else(|| ViewerError::Window("the viewer closed before it opened a window".into()))
}

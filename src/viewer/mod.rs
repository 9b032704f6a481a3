//! `crowd view`: the crowd live in a resizable window, the same compute and draw passes as
//! `crowd render`, with keys to steer the selected agent as in the paper.

use std::collections::HashSet;
use std::time::Instant;

use ash::vk;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

use crate::sim::crowd::Crowd;
use crate::vk::GpuError;

/// Why the viewer could not run.
#[derive(Debug, thiserror::Error)]
pub enum ViewerError {
    #[error(transparent)]
    Gpu(#[from] GpuError),
    #[error(transparent)]
    File(#[from] crate::Error),
    /// The window system (no display, a failed event loop).
    #[error("{0}")]
    Window(String),
}

type Result<T, E = ViewerError> = std::result::Result<T, E>;
use crate::render::scene::{agent_tint, CameraRig};
use crate::render::{AnimatePass, DrawPass};
use crate::vk::barrier::{self, ImageUse, Scope};
use crate::vk::owned::PooledCommandBuffer;
use crate::vk::swapchain::Swapchain;
use crate::vk::{GpuContext, GpuOptions, Owned, Surface, VkContext};

/// The controls, as `crowd view --help` and the H key list them.
pub const CONTROLS: &str = "  Left/Right or A/D   turn the selected agent (90 degrees a second)
  Up/Down or W/S      speed it up or slow it down (playback rate, and so its stride)
  Tab                 select the next agent (it is drawn highlighted)
  C or 1-5            switch its clip (the next one, or the crowd's clip 1 to 5), with a crossfade
  mouse drag          orbit the camera; wheel: zoom
  F                   follow the selected agent, or frame the crowd again
  Space               pause
  H                   print these controls
  Esc                 quit";

const TURN_RATE: f32 = std::f32::consts::FRAC_PI_2;
const RATE_CHANGE: f32 = 0.5;
/// The frame step of a scripted run: fixed, so that its results do not depend on the machine.
const SCRIPT_STEP: f32 = 1.0 / 30.0;

/// One step of a scripted run (`--script`), for tests and demos without a person at the keys.
#[derive(Debug, Clone, PartialEq)]
pub enum ScriptStep {
    Wait(f32),
    Hold(KeyCode, f32),
    Press(KeyCode),
    Resize(u32, u32),
}

/// The longest wait or hold a script may ask for, in seconds.
pub const MAX_SCRIPT_SECONDS: f32 = 600.0;
/// The largest window side a script may resize to, in pixels.
pub const MAX_WINDOW_SIDE: u32 = 16384;

/// Parses `"wait 0.5; hold Left 1; press Tab; resize 640x480; press Escape"`.
pub fn parse_script(text: &str) -> std::result::Result<Vec<ScriptStep>, String> {
    text.split(';')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|step| {
            let words: Vec<&str> = step.split_whitespace().collect();
            let seconds = |w: &str| {
                w.parse::<f32>()
                    .ok()
                    .filter(|s| (0.0..=MAX_SCRIPT_SECONDS).contains(s))
                    .ok_or(format!(
                        "'{step}': '{w}' is not a time from 0 to {MAX_SCRIPT_SECONDS} seconds"
                    ))
            };
            match words[..] {
                ["wait", s] => Ok(ScriptStep::Wait(seconds(s)?)),
                ["hold", k, s] => Ok(ScriptStep::Hold(
                    key(k).ok_or(format!("'{step}': unknown key '{k}'"))?,
                    seconds(s)?,
                )),
                ["press", k] => Ok(ScriptStep::Press(
                    key(k).ok_or(format!("'{step}': unknown key '{k}'"))?,
                )),
                ["resize", size] => {
                    let (w, h) = size
                        .split_once('x')
                        .ok_or(format!("'{step}': give WIDTHxHEIGHT"))?;
                    match (w.parse(), h.parse()) {
                        (Ok(w @ 1..=MAX_WINDOW_SIDE), Ok(h @ 1..=MAX_WINDOW_SIDE)) => {
                            Ok(ScriptStep::Resize(w, h))
                        }
                        _ => Err(format!(
                            "'{step}': give WIDTHxHEIGHT, each from 1 to {MAX_WINDOW_SIDE}"
                        )),
                    }
                }
                _ => Err(format!(
                    "'{step}': expected 'wait S', 'hold KEY S', 'press KEY' or 'resize WxH'"
                )),
            }
        })
        .collect()
}

fn key(name: &str) -> Option<KeyCode> {
    Some(match name {
        "Left" => KeyCode::ArrowLeft,
        "Right" => KeyCode::ArrowRight,
        "Up" => KeyCode::ArrowUp,
        "Down" => KeyCode::ArrowDown,
        "A" => KeyCode::KeyA,
        "D" => KeyCode::KeyD,
        "W" => KeyCode::KeyW,
        "S" => KeyCode::KeyS,
        "Tab" => KeyCode::Tab,
        "C" => KeyCode::KeyC,
        "F" => KeyCode::KeyF,
        "H" => KeyCode::KeyH,
        "Space" => KeyCode::Space,
        "Escape" | "Esc" => KeyCode::Escape,
        "1" => KeyCode::Digit1,
        "2" => KeyCode::Digit2,
        "3" => KeyCode::Digit3,
        "4" => KeyCode::Digit4,
        "5" => KeyCode::Digit5,
        _ => return None,
    })
}

pub struct ViewOptions {
    pub crowd: Crowd,
    pub gpu: GpuOptions,
    pub size: (u32, u32),
    pub script: Option<Vec<ScriptStep>>,
    /// Write the last frame to this PNG file when the window closes.
    pub screenshot: Option<std::path::PathBuf>,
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
    pub validation_errors: u32,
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
    let mut app = App {
        options: Some(options),
        viewer: None,
        error: None,
        report: None,
    };
    event_loop
        .run_app(&mut app)
        .map_err(|e| ViewerError::Window(format!("the window's event loop failed: {e}")))?;
    if let Some(e) = app.error {
        return Err(e);
    }
    app.report
        .ok_or_else(|| ViewerError::Window("the viewer closed before it opened a window".into()))
}

struct App {
    options: Option<ViewOptions>,
    viewer: Option<Viewer>,
    error: Option<ViewerError>,
    report: Option<ViewReport>,
}

impl App {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: ViewerError) {
        self.error.get_or_insert(e);
        self.finish(event_loop);
    }

    fn finish(&mut self, event_loop: &ActiveEventLoop) {
        if let Some(viewer) = self.viewer.take() {
            match viewer.close() {
                Ok(report) => self.report = Some(report),
                Err(e) => {
                    self.error.get_or_insert(e);
                }
            }
        }
        event_loop.exit();
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        let Some(options) = self.options.take() else {
            return;
        };
        let attributes = Window::default_attributes()
            .with_title("crowd")
            .with_inner_size(PhysicalSize::new(options.size.0, options.size.1));
        let window = match event_loop.create_window(attributes) {
            Ok(w) => w,
            Err(e) => {
                return self.fail(
                    event_loop,
                    ViewerError::Window(format!(
                        "cannot open a window: {e}; try `crowd render` or `xvfb-run -a crowd view`"
                    )),
                )
            }
        };
        match Viewer::new(window, options) {
            Ok(v) => {
                println!(
                    "crowd view: {} humans on {}; press H for the controls",
                    v.crowd.agents().len(),
                    v.ctx.device_name()
                );
                self.viewer = Some(v);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(viewer) = &mut self.viewer else {
            return;
        };
        match event {
            WindowEvent::CloseRequested => self.finish(event_loop),
            WindowEvent::Resized(_) => viewer.stale = true,
            // Synthetic presses stand for keys already held when the window took focus: acting
            // on them would count those keys twice.
            WindowEvent::KeyboardInput {
                event,
                is_synthetic: false,
                ..
            } if viewer.script.is_none() => {
                if let PhysicalKey::Code(code) = event.physical_key {
                    if event.state == ElementState::Pressed && !event.repeat {
                        if viewer.press(code) {
                            self.finish(event_loop);
                        }
                    } else if event.state == ElementState::Released {
                        viewer.held.remove(&code);
                    }
                }
            }
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => viewer.dragging = state == ElementState::Pressed,
            WindowEvent::CursorMoved { position, .. } => {
                let p = (position.x as f32, position.y as f32);
                if let (true, Some(last)) = (viewer.dragging, viewer.cursor) {
                    viewer.orbit += (p.0 - last.0) * 0.3;
                    viewer.height = (viewer.height * (1.0 - (p.1 - last.1) * 0.003)).max(0.3);
                }
                viewer.cursor = Some(p);
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                viewer.zoom *= 0.9f32.powf(lines);
            }
            WindowEvent::RedrawRequested => match viewer.frame() {
                Ok(true) => {}
                Ok(false) => self.finish(event_loop),
                Err(e) => self.fail(event_loop, e),
            },
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(viewer) = &self.viewer {
            viewer.window.request_redraw();
        }
    }
}

/// Everything the window shows, and the Vulkan objects to show it. Field order is drop order:
/// the passes and the swapchain before the surface, the command buffer before the context's
/// pool, Vulkan before the window.
struct Viewer {
    crowd: Crowd,
    draw: Option<DrawPass>,
    animate: AnimatePass,
    swapchain: Option<Swapchain>,
    surface: Surface,
    acquired: Owned<vk::Semaphore>,
    rendered: Owned<vk::Semaphore>,
    fence: Owned<vk::Fence>,
    cmd: Owned<PooledCommandBuffer>,
    ctx: GpuContext,
    stale: bool,
    time: f32,
    paused: bool,
    selected: usize,
    follow: bool,
    orbit: f32,
    height: f32,
    zoom: f32,
    held: HashSet<KeyCode>,
    dragging: bool,
    cursor: Option<(f32, f32)>,
    script: Option<Vec<ScriptStep>>,
    /// Time left in the current script step.
    script_left: Option<f32>,
    screenshot: Option<std::path::PathBuf>,
    report: ViewReport,
    last_frame: Instant,
    fps: f32,
    window: Window,
}

impl Viewer {
    fn new(window: Window, options: ViewOptions) -> Result<Viewer> {
        let display = window
            .display_handle()
            .map_err(|e| ViewerError::Window(format!("no display handle: {e}")))?
            .as_raw();
        let handle = window
            .window_handle()
            .map_err(|e| ViewerError::Window(format!("no window handle: {e}")))?
            .as_raw();
        let (ctx, surface) = GpuContext::with_window(&options.gpu, display, handle)?;
        let crowd = options.crowd;
        let animate = AnimatePass::new(&ctx, &crowd, false)?;
        let (acquired, rendered) = (ctx.semaphore()?, ctx.semaphore()?);
        let fence = ctx.fence(true)?;
        let cmd = ctx.command_buffer()?;
        ctx.label(*acquired, "image acquired");
        ctx.label(*rendered, "frame rendered");
        ctx.label(*fence, "frame done");
        ctx.label(cmd.cmd, "frame commands");
        let heading = crowd.agents()[0].heading.to_degrees();
        let mut viewer = Viewer {
            report: ViewReport {
                start_heading_degrees: heading,
                heading_degrees: heading,
                ..ViewReport::default()
            },
            crowd,
            ctx,
            surface,
            swapchain: None,
            animate,
            draw: None,
            acquired,
            rendered,
            fence,
            cmd,
            stale: true,
            time: 0.0,
            paused: false,
            selected: 0,
            follow: false,
            orbit: 0.0,
            height: 1.0,
            zoom: 1.0,
            held: HashSet::new(),
            dragging: false,
            cursor: None,
            script_left: None,
            script: options.script,
            screenshot: options.screenshot,
            last_frame: Instant::now(),
            fps: 0.0,
            window,
        };
        viewer.rebuild()?;
        viewer.highlight(0, true);
        Ok(viewer)
    }

    /// Makes the swapchain and the draw pass again for the window's size.
    fn rebuild(&mut self) -> Result<()> {
        let size = self.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return Ok(());
        }
        self.wait()?;
        let swapchain = Swapchain::new(
            &self.ctx,
            &self.surface,
            size.width,
            size.height,
            self.swapchain.as_ref(),
        )?;
        // The old swapchain and draw pass go here; the wait above made them idle.
        self.swapchain = Some(swapchain);
        let extent = self.swapchain.as_ref().expect("just made").extent;
        self.draw = None;
        self.draw = Some(DrawPass::new(
            &self.ctx,
            &self.crowd,
            &self.animate,
            extent.width,
            extent.height,
        )?);
        self.highlight(self.selected, true);
        self.report.swapchain_builds += 1;
        self.stale = false;
        Ok(())
    }

    fn wait(&self) -> Result<()> {
        // SAFETY: the fence belongs to this device.
        unsafe {
            self.ctx
                .device
                .wait_for_fences(&[*self.fence], true, u64::MAX)
        }
        .context("vkWaitForFences")?;
        Ok(())
    }

    fn highlight(&self, agent: usize, on: bool) {
        if let Some(draw) = &self.draw {
            draw.set_tint(
                agent,
                if on {
                    [1.6, 1.6, 0.5, 1.0]
                } else {
                    agent_tint(agent)
                },
            );
        }
    }

    /// Acts on a key press; `true` means quit.
    fn press(&mut self, code: KeyCode) -> bool {
        let clip_count = self.crowd.clips().len();
        match code {
            KeyCode::Escape => return true,
            KeyCode::Space => self.paused = !self.paused,
            KeyCode::KeyF => self.follow = !self.follow,
            KeyCode::KeyH => println!("crowd view controls:\n{CONTROLS}"),
            KeyCode::Tab => {
                if self.wait().is_ok() {
                    self.highlight(self.selected, false);
                    self.selected = (self.selected + 1) % self.crowd.agents().len();
                    self.highlight(self.selected, true);
                    self.report.start_heading_degrees =
                        self.crowd.agents()[self.selected].heading.to_degrees();
                }
            }
            KeyCode::KeyC => {
                self.switch_clip((self.crowd.agents()[self.selected].clip + 1) % clip_count)
            }
            KeyCode::Digit1
            | KeyCode::Digit2
            | KeyCode::Digit3
            | KeyCode::Digit4
            | KeyCode::Digit5 => {
                let n = [
                    KeyCode::Digit1,
                    KeyCode::Digit2,
                    KeyCode::Digit3,
                    KeyCode::Digit4,
                    KeyCode::Digit5,
                ]
                .iter()
                .position(|k| *k == code)
                .unwrap_or(0);
                if n < clip_count {
                    self.switch_clip(n);
                }
            }
            other => {
                self.held.insert(other);
            }
        }
        false
    }

    fn switch_clip(&mut self, clip: usize) {
        let a = self.crowd.agents()[self.selected];
        self.steer(a.heading, a.rate, clip);
    }

    fn steer(&mut self, heading: f32, rate: f32, clip: usize) {
        if self.wait().is_err() {
            return;
        }
        self.crowd
            .steer(self.selected, self.time, heading, rate, clip);
        self.animate.update_agent(&self.crowd, self.selected);
    }

    /// Held keys turn and speed the selected agent over `dt` seconds.
    fn apply_held(&mut self, dt: f32) {
        let held = |k: &[KeyCode]| k.iter().any(|c| self.held.contains(c));
        let turn = (held(&[KeyCode::ArrowLeft, KeyCode::KeyA]) as i32
            - held(&[KeyCode::ArrowRight, KeyCode::KeyD]) as i32) as f32;
        let faster = (held(&[KeyCode::ArrowUp, KeyCode::KeyW]) as i32
            - held(&[KeyCode::ArrowDown, KeyCode::KeyS]) as i32) as f32;
        if turn != 0.0 || faster != 0.0 {
            let a = self.crowd.agents()[self.selected];
            let rate = (a.rate + faster * RATE_CHANGE * dt).clamp(0.25, 2.5);
            self.steer(a.heading + turn * TURN_RATE * dt, rate, a.clip);
        }
    }

    /// Advances the script by one frame; `false` when it has ended.
    fn run_script(&mut self) -> bool {
        loop {
            let Some(script) = &mut self.script else {
                return true;
            };
            let Some(step) = script.first().cloned() else {
                return false;
            };
            match step {
                ScriptStep::Wait(s) | ScriptStep::Hold(_, s) => {
                    let left = self.script_left.get_or_insert(s);
                    if *left > 1e-4 {
                        *left -= SCRIPT_STEP;
                        if let ScriptStep::Hold(k, _) = step {
                            self.held.insert(k);
                        }
                        return true;
                    }
                    if let ScriptStep::Hold(k, _) = step {
                        self.held.remove(&k);
                    }
                    self.script_left = None;
                }
                ScriptStep::Press(k) => {
                    if self.press(k) {
                        return false;
                    }
                }
                ScriptStep::Resize(w, h) => {
                    let _ = self.window.request_inner_size(PhysicalSize::new(w, h));
                    self.stale = true;
                }
            }
            if let Some(script) = &mut self.script {
                script.remove(0);
            }
        }
    }

    /// Draws and presents one frame; `false` when the viewer should close.
    fn frame(&mut self) -> Result<bool> {
        let now = Instant::now();
        let real_dt = (now - self.last_frame).as_secs_f32().min(0.25);
        self.last_frame = now;
        self.fps = if self.fps == 0.0 {
            1.0 / real_dt.max(1e-3)
        } else {
            self.fps * 0.9 + 0.1 / real_dt.max(1e-3)
        };
        let dt = if self.script.is_some() {
            SCRIPT_STEP
        } else {
            real_dt
        };
        if !self.run_script() {
            return Ok(false);
        }
        self.apply_held(dt);
        if self.stale {
            self.rebuild()?;
        }
        let (Some(swapchain), Some(draw)) = (&self.swapchain, &self.draw) else {
            return Ok(true);
        };
        // The last frame was waited for at its end, so its fence is signalled and every buffer
        // it used is free.
        let Some(index) = swapchain.acquire(*self.acquired)? else {
            self.stale = true;
            return Ok(true);
        };
        let camera = self.camera();
        let image = swapchain.images[index as usize];
        let extent = swapchain.extent;
        let device = &self.ctx.device;
        let cmd = self.cmd.cmd;
        // SAFETY: the last frame has finished (see above), so the command buffer and every
        // buffer it uses are free; the swapchain image was acquired, and the submission waits
        // for that.
        unsafe {
            device
                .reset_fences(&[*self.fence])
                .context("vkResetFences")?;
            device
                .reset_command_buffer(cmd, vk::CommandBufferResetFlags::empty())
                .context("vkResetCommandBuffer")?;
            device
                .begin_command_buffer(
                    cmd,
                    &vk::CommandBufferBeginInfo::default()
                        .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
                )
                .context("vkBeginCommandBuffer")?;
            draw.record_frame(&self.ctx, cmd, &self.animate, self.time, &camera, false);
            blit_to_swapchain(&self.ctx, cmd, draw.color_image(), image, extent);
            device
                .end_command_buffer(cmd)
                .context("vkEndCommandBuffer")?;
            let waits = [*self.acquired];
            let stages = [vk::PipelineStageFlags::TRANSFER];
            let signals = [*self.rendered];
            let cmds = [cmd];
            let submit = [vk::SubmitInfo::default()
                .wait_semaphores(&waits)
                .wait_dst_stage_mask(&stages)
                .command_buffers(&cmds)
                .signal_semaphores(&signals)];
            device
                .queue_submit(self.ctx.queue, &submit, *self.fence)
                .context("vkQueueSubmit")?;
        }
        if !swapchain.present(self.ctx.queue, index, *self.rendered)? {
            self.stale = true;
        }
        self.wait()?;
        let timing = draw.timing(&self.ctx, &self.animate)?;
        self.report.frames += 1;
        if !self.paused {
            self.time += dt;
        }
        let ms = |ns: Option<f64>| ns.map_or("-".into(), |n| format!("{:.1} ms", n / 1e6));
        let a = self.crowd.agents()[self.selected];
        self.window.set_title(&format!(
            "crowd - {} humans - {:.0} fps - animate {} draw {} - agent {} ({}, {:.0} deg){}",
            self.crowd.agents().len(),
            self.fps,
            ms(timing.compute_ns),
            ms(timing.draw_ns),
            self.selected,
            self.crowd.clips()[a.clip].name(),
            a.heading.to_degrees(),
            if self.paused { " - paused" } else { "" }
        ));
        Ok(true)
    }

    /// The crowd framed (or the selected agent followed), orbited, raised and zoomed by the mouse.
    fn camera(&self) -> crate::render::scene::Camera {
        let rig = CameraRig {
            orbit: Some(if self.follow {
                self.orbit - 35.0
            } else {
                self.orbit + 30.0
            }),
            height: None,
            distance: None,
            follow: self.follow.then_some(self.selected),
        };
        let mut camera = rig.camera(&self.crowd, self.time);
        let offset = (camera.eye - camera.target) * self.zoom;
        camera.eye = camera.target + glam::Vec3::new(offset.x, offset.y * self.height, offset.z);
        camera
    }

    fn close(mut self) -> Result<ViewReport> {
        let _ = self.wait();
        let shot = match (&self.screenshot, &self.draw) {
            (Some(path), Some(draw)) => draw
                .render(&self.ctx, &self.animate, self.time, &self.camera())
                .map_err(ViewerError::from)
                .and_then(|_| {
                    crate::asset::output::write_png(
                        path,
                        draw.width(),
                        draw.height(),
                        draw.pixels(),
                    )
                    .map_err(ViewerError::from)
                }),
            _ => Ok(()),
        };
        let a = self.crowd.agents()[self.selected];
        self.report.selected = self.selected;
        self.report.heading_degrees = a.heading.to_degrees();
        self.report.rate = a.rate;
        self.report.clip = self.crowd.clips()[a.clip].name().to_string();
        let _ = self.ctx.wait_idle();
        let Viewer {
            draw,
            animate,
            swapchain,
            surface,
            acquired,
            rendered,
            fence,
            cmd,
            ctx,
            report,
            window,
            ..
        } = self;
        // Every object before the context closes, so that its teardown is checked whole; the
        // window after Vulkan.
        drop((
            draw, animate, swapchain, surface, acquired, rendered, fence, cmd,
        ));
        let mut report = report;
        report.validation_errors = ctx.close();
        drop(window);
        shot.map(|_| report)
    }
}
/// Copies the colour target (in `TRANSFER_SRC_OPTIMAL`) onto a swapchain image, scaled and
/// converted to its format, and makes the image ready to present.
fn blit_to_swapchain(
    ctx: &GpuContext,
    cmd: vk::CommandBuffer,
    src: vk::Image,
    dst: vk::Image,
    extent: vk::Extent2D,
) {
    let color = vk::ImageAspectFlags::COLOR;
    // The acquire semaphore's wait (at TRANSFER) orders presentation's earlier read.
    let acquired = Scope::new(vk::PipelineStageFlags::TRANSFER, vk::AccessFlags::empty());
    let dst_use = ImageUse::new(vk::ImageLayout::TRANSFER_DST_OPTIMAL, Scope::TRANSFER_WRITE);
    barrier::image(
        ctx,
        cmd,
        dst,
        color,
        ImageUse::new(vk::ImageLayout::UNDEFINED, acquired),
        dst_use,
    );
    let corner = vk::Offset3D {
        x: extent.width as i32,
        y: extent.height as i32,
        z: 1,
    };
    let layers = vk::ImageSubresourceLayers::default()
        .aspect_mask(color)
        .layer_count(1);
    let region = [vk::ImageBlit::default()
        .src_subresource(layers)
        .src_offsets([vk::Offset3D::default(), corner])
        .dst_subresource(layers)
        .dst_offsets([vk::Offset3D::default(), corner])];
    // SAFETY: `cmd` is recording outside rendering; `src` holds the finished frame in
    // TRANSFER_SRC_OPTIMAL and `dst` was just moved to TRANSFER_DST_OPTIMAL.
    unsafe {
        ctx.device.cmd_blit_image(
            cmd,
            src,
            vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
            dst,
            vk::ImageLayout::TRANSFER_DST_OPTIMAL,
            &region,
            vk::Filter::NEAREST,
        )
    };
    barrier::image(
        ctx,
        cmd,
        dst,
        color,
        dst_use,
        ImageUse::new(vk::ImageLayout::PRESENT_SRC_KHR, Scope::PRESENT),
    );
}

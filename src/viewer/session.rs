//! A viewing session: the crowd, its passes, the presenter and what the user does to them.

use std::io::Write as _;
use std::time::Instant;

use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::dpi::PhysicalSize;
use winit::keyboard::KeyCode;
use winit::window::Window;

use super::camera::OrbitCamera;
use super::input::{Script, ScriptAction, CONTROLS, SCRIPT_STEP};
use super::presenter::{Presented, Presenter};
use super::steering::{clip_key, HeldKeys};
use super::{Result, ViewOptions, ViewReport, ViewerError, WalkReport};
use crate::render::crowd_scene::{AnimatedScene, CrowdScene, StepsOn};
use crate::render::layout::GpuMotionState;
use crate::render::lod::{BodyBoxes, LodSettings};
use crate::render::scene::{agent_tint, Camera, CameraRig};
use crate::render::simulation::check_simulation_fits;
use crate::render::DrawPass;
use crate::sim::walkers::Walkers;
use crate::vk::recorder::Recorder;
use crate::vk::GpuContext;
use bytemuck::Zeroable as _;

/// The selected agent's colour multiplier.
const HIGHLIGHT: [f32; 4] = [1.6, 1.6, 0.5, 1.0];

/// What the keys have done to the selected walking member, and its state.
struct Walker {
    /// The selected member's state, as the last finished frame left it.
    state: GpuMotionState,
    /// Its desired speed (m/s) and direction (radians, as a heading), once keys have steered
    /// it.
    desired: Option<(f32, f32)>,
}

/// Field order is drop order: the passes and the presenter (whose command buffers come from
/// the context's pool) before the context, Vulkan before the window.
pub struct Session {
    draw: Option<DrawPass>,
    lod: LodSettings,
    show_levels: bool,
    bodies: BodyBoxes,
    about: String,
    ground_size: f32,
    walls: Vec<crate::render::scene::WallBox>,
    animated: AnimatedScene,
    walker: Walker,
    presenter: Presenter,
    ctx: GpuContext,
    /// The swapchain no longer fits the window.
    stale: bool,
    time: f32,
    paused: bool,
    selected: usize,
    camera: OrbitCamera,
    held: HeldKeys,
    script: Option<Script>,
    screenshot: Option<std::path::PathBuf>,
    report: ViewReport,
    last_frame: Instant,
    /// The frame slot drawn last, whose timestamps are read once the next frame is on its way.
    last_slot: Option<usize>,
    fps: f32,
    window: Window,
}

impl Session {
    pub fn new(window: Window, options: ViewOptions) -> Result<Session> {
        let display = window
            .display_handle()
            .map_err(|e| ViewerError::Window(format!("no display handle: {e}")))?
            .as_raw();
        let handle = window
            .window_handle()
            .map_err(|e| ViewerError::Window(format!("no window handle: {e}")))?
            .as_raw();
        let (ctx, surface) = GpuContext::with_window(&options.gpu, display, handle)?;
        // What is drawn does not change while the crowd moves: the bodies, ground and walls.
        let bodies = match options.mesh {
            Some(mesh) => options.scene.bodies().with_mesh(mesh),
            None => options.scene.bodies(),
        };
        let (ground_size, walls) = (options.scene.ground_size(), options.scene.walls());
        if let CrowdScene::Scenario(sim) = &options.scene {
            if options.steps_on == StepsOn::Gpu {
                check_simulation_fits(&ctx, sim.len())?;
            }
        }
        let animated = AnimatedScene::new(&ctx, options.scene, options.steps_on)?;
        let walker = Walker {
            state: animated
                .walkers()
                .map(|w| GpuMotionState::of(&w.states()[0]))
                .unwrap_or_else(GpuMotionState::zeroed),
            desired: None,
        };
        let presenter = Presenter::new(&ctx, surface)?;
        let heading = heading_degrees(&animated, &walker, 0);
        let mut session = Session {
            report: ViewReport {
                start_heading_degrees: heading,
                heading_degrees: heading,
                ..ViewReport::default()
            },
            draw: None,
            lod: options.lod,
            show_levels: options.show_levels,
            bodies,
            ground_size,
            walls,
            about: options.about,
            animated,
            walker,
            presenter,
            ctx,
            stale: true,
            time: 0.0,
            paused: false,
            selected: 0,
            camera: OrbitCamera::default(),
            held: HeldKeys::default(),
            script: options.script.map(Script::new),
            screenshot: options.screenshot,
            last_frame: Instant::now(),
            last_slot: None,
            fps: 0.0,
            window,
        };
        session.rebuild()?;
        Ok(session)
    }

    pub fn window(&self) -> &Window {
        &self.window
    }

    pub fn describe(&self) -> String {
        format!(
            "crowd view: {} humans ({}) on {}; press H for the controls",
            self.animated.len(),
            self.about,
            self.ctx.device_name()
        )
    }

    /// Whether a script drives the session (and the keyboard is ignored).
    pub fn scripted(&self) -> bool {
        self.script.is_some()
    }

    pub fn resized(&mut self) {
        self.stale = true;
    }

    pub fn camera(&mut self) -> &mut OrbitCamera {
        &mut self.camera
    }

    pub fn release(&mut self, code: KeyCode) {
        self.held.release(code);
    }

    /// Makes the swapchain and the draw pass again for the window's size.
    fn rebuild(&mut self) -> Result<()> {
        let size = self.window.inner_size();
        if size.width == 0 || size.height == 0 {
            return Ok(());
        }
        self.presenter.rebuild(&self.ctx, size.width, size.height)?;
        let extent = self.presenter.extent().expect("just made");
        // `rebuild` left no frame in flight.
        if let Some(draw) = &mut self.draw {
            // A new size needs new targets only.
            let idle = self.presenter.idle(&self.ctx)?;
            draw.resize(&self.ctx, &idle, extent.width, extent.height)?;
        } else {
            self.draw = Some(self.new_draw_pass(extent)?);
        }
        self.highlight(self.selected, true)?;
        // The new pass has timed no frame yet.
        self.last_slot = None;
        self.report.swapchain_builds += 1;
        self.stale = false;
        Ok(())
    }

    /// The draw pass for the crowd, its levels of detail set.
    fn new_draw_pass(&self, extent: ash::vk::Extent2D) -> Result<DrawPass> {
        let mut draw = DrawPass::new(
            &self.ctx,
            &self.bodies,
            self.animated.len(),
            self.ground_size,
            &self.walls,
            self.animated.animation(),
            extent.width,
            extent.height,
        )?;
        draw.set_lod(self.lod, self.show_levels);
        Ok(draw)
    }

    fn highlight(&mut self, agent: usize, on: bool) -> Result<()> {
        let tint = if on { HIGHLIGHT } else { agent_tint(agent) };
        if let Some(draw) = &self.draw {
            let idle = self.presenter.idle(&self.ctx)?;
            draw.set_tint(&idle, agent, tint);
        }
        Ok(())
    }

    /// Acts on a key press; `true` means quit.
    pub fn press(&mut self, code: KeyCode) -> Result<bool> {
        match code {
            KeyCode::Escape => return Ok(true),
            KeyCode::Space => self.paused = !self.paused,
            KeyCode::Comma
            | KeyCode::Period
            | KeyCode::BracketLeft
            | KeyCode::BracketRight
            | KeyCode::Home
                if self.animated.recorded_frames().is_some() =>
            {
                self.scrub(code)
            }
            KeyCode::KeyF => self.camera.follow = !self.camera.follow,
            KeyCode::KeyH => {
                // A closed or full standard output does not stop the window.
                let _ = writeln!(std::io::stdout(), "crowd view controls:\n{CONTROLS}");
            }
            KeyCode::Tab => {
                self.highlight(self.selected, false)?;
                self.selected = (self.selected + 1) % self.animated.len();
                self.highlight(self.selected, true)?;
                if let Some(pass) = self.animated.motion() {
                    pass.watch(self.selected);
                    self.walker.state = pass.read_states(&self.ctx)?[self.selected];
                    self.walker.desired = None;
                }
                self.report.start_heading_degrees =
                    heading_degrees(&self.animated, &self.walker, self.selected);
            }
            KeyCode::KeyC => {
                if let AnimatedScene::Clips(crowd, _) = &self.animated {
                    let clip_count = crowd.clips().len();
                    let next = (crowd.agents()[self.selected].player.clip + 1) % clip_count;
                    self.switch_clip(next)?;
                }
            }
            code => match (clip_key(code), &self.animated) {
                (Some(n), AnimatedScene::Clips(crowd, _)) => {
                    if n < crowd.clips().len() {
                        self.switch_clip(n)?
                    }
                }
                (Some(_), _) => {}
                (None, _) => self.held.press(code),
            },
        }
        Ok(false)
    }

    /// Moves a replay a frame or a second back or on, or to its first frame, and pauses it
    /// there.
    fn scrub(&mut self, code: KeyCode) {
        let Some((first, _, fps)) = self.animated.recorded_frames() else {
            return;
        };
        // Frames from the replay's first, which the recording's frame 0 lies `first` before.
        let frame = (self.time * fps).round();
        let to = match code {
            KeyCode::Comma => frame - 1.0,
            KeyCode::Period => frame + 1.0,
            KeyCode::BracketLeft => frame - fps.round(),
            KeyCode::BracketRight => frame + fps.round(),
            _ => -(first as f32),
        };
        self.time = to.max(-(first as f32)) / fps;
        self.paused = true;
        self.hold_in_recording();
    }

    /// Keeps a replay's time within its recording: at its end, it stays on the last frame,
    /// paused.
    fn hold_in_recording(&mut self) {
        if let Some((first, frames, fps)) = self.animated.recorded_frames() {
            let last = (frames - 1 - first) as f32 / fps;
            if self.time > last {
                self.time = last;
                self.paused = true;
            }
        }
    }

    fn switch_clip(&mut self, clip: usize) -> Result<()> {
        if let AnimatedScene::Clips(crowd, _) = &self.animated {
            let a = crowd.agents()[self.selected];
            self.steer_clips(a.heading, a.player.rate, clip)?;
        }
        Ok(())
    }

    fn steer_clips(&mut self, heading: f32, rate: f32, clip: usize) -> Result<()> {
        let idle = self.presenter.idle(&self.ctx)?;
        if let AnimatedScene::Clips(crowd, pass) = &mut self.animated {
            crowd.steer(self.selected, self.time, heading, rate, clip);
            pass.update_agent(&idle, crowd, self.selected);
        }
        Ok(())
    }

    /// The held keys' steering of the selected agent over `dt` seconds.
    fn steer(&mut self, dt: f32) -> Result<()> {
        if let AnimatedScene::Clips(crowd, _) = &self.animated {
            let agent = crowd.agents()[self.selected];
            if let Some((heading, rate)) = self.held.steer(&agent, dt) {
                self.steer_clips(heading, rate, agent.player.clip)?;
            }
            return Ok(());
        }
        let Some(walkers) = self.animated.walkers() else {
            return Ok(());
        };
        let w = &mut self.walker;
        let start = w.desired.unwrap_or((w.state.speed, w.state.heading));
        let max = walkers.gait().max_speed();
        if let Some(desired) = self.held.steer_walker(start, max, dt) {
            w.desired = Some(desired);
            let velocity = glam::Vec2::new(desired.1.sin(), desired.1.cos()) * desired.0;
            let idle = self.presenter.idle(&self.ctx)?;
            self.animated
                .steer_walker(&self.ctx, &idle, self.selected, velocity)?;
        }
        Ok(())
    }

    /// A scenario stepped on the CPU steps up to the session's time and hands its bodies'
    /// states to the GPU, once no frame is in flight.
    fn simulate(&mut self) -> Result<()> {
        if self.animated.cpu_steps_due(self.time) {
            let _idle = self.presenter.idle(&self.ctx)?;
            self.animated.step_on_cpu_to(&self.ctx, self.time)?;
        }
        Ok(())
    }

    /// The camera for this frame.
    fn frame_camera(&self) -> Camera {
        self.camera.camera(self.selected, |rig: &CameraRig| {
            self.animated
                .camera(rig, self.time, Some(self.walker.state))
        })
    }

    /// Plays the script up to this frame's hold; `false` when it has ended or pressed Esc.
    fn run_script(&mut self) -> Result<bool> {
        while let Some(script) = &mut self.script {
            match script.next_action() {
                ScriptAction::End => return Ok(false),
                ScriptAction::Hold(key) => {
                    if let Some(k) = key {
                        self.held.press(k);
                    }
                    return Ok(true);
                }
                ScriptAction::Release(k) => self.held.release(k),
                ScriptAction::Press(k) => {
                    if self.press(k)? {
                        return Ok(false);
                    }
                }
                ScriptAction::Resize(w, h) => {
                    let _ = self.window.request_inner_size(PhysicalSize::new(w, h));
                    self.stale = true;
                }
            }
        }
        Ok(true)
    }

    /// Draws and presents one frame, without waiting for it; `false` when the viewer should
    /// close.
    pub fn frame(&mut self) -> Result<bool> {
        let now = Instant::now();
        let real_dt = (now - self.last_frame).as_secs_f32().min(0.25);
        self.last_frame = now;
        self.fps = if self.fps == 0.0 {
            1.0 / real_dt.max(1e-3)
        } else {
            self.fps * 0.9 + 0.1 / real_dt.max(1e-3)
        };
        let dt = if self.scripted() {
            SCRIPT_STEP
        } else {
            real_dt
        };
        if !self.run_script()? {
            return Ok(false);
        }
        self.steer(dt)?;
        self.hold_in_recording();
        self.simulate()?;
        if self.stale {
            self.rebuild()?;
        }
        let Some(draw) = &self.draw else {
            return Ok(true);
        };
        let camera = self.frame_camera();
        let (ctx, animation, time) = (&self.ctx, self.animated.animation(), self.time);
        let presented = self
            .presenter
            .present(ctx, draw.color_image(), |cmd, slot| {
                let mut rec = Recorder::new(ctx, cmd);
                draw.record_frame(&mut rec, slot, animation, time, &camera, false)
            })?;
        let slot = match presented {
            Presented::Shown(slot) => slot,
            Presented::Stale(slot) => {
                self.stale = true;
                slot
            }
            Presented::NoImage => {
                self.stale = true;
                return Ok(true);
            }
        };
        self.report.frames += 1;
        if !self.paused {
            self.time += dt;
        }
        // The frame before this one has had a frame's time to finish: its timestamps.
        if let Some(previous) = self.last_slot.replace(slot) {
            self.presenter.wait(&self.ctx, previous)?;
            let timing = draw.timing(&self.ctx, previous, self.animated.animation())?;
            if let Some(pass) = self.animated.motion() {
                self.walker.state = pass.watched_state(previous);
            }
            self.show_status(timing);
        }
        Ok(true)
    }

    fn show_status(&self, timing: crate::render::draw::FrameTiming) {
        let ms = |ns: Option<f64>| ns.map_or("-".into(), |n| format!("{:.1} ms", n / 1e6));
        let state = &self.walker.state;
        let agent = match (&self.animated, self.animated.walkers()) {
            (AnimatedScene::Clips(crowd, _), _) => {
                let a = crowd.agents()[self.selected];
                format!(
                    "{}, {:.0} deg",
                    crowd.clips()[a.player.clip].name(),
                    a.heading.to_degrees()
                )
            }
            (_, walkers) => format!(
                "{:.2} m/s, {}, {:.0} deg",
                state.speed,
                walkers.map_or(String::new(), |w| weights_at(w, state.speed)),
                state.heading.to_degrees()
            ),
        };
        self.window.set_title(&format!(
            "crowd - {} humans - {:.0} fps - animate {} draw {} - agent {} ({}){}",
            self.animated.len(),
            self.fps,
            ms(timing.compute_ns),
            ms(timing.draw_ns),
            self.selected,
            agent,
            match (
                self.animated.recorded_frame_at(self.time),
                self.animated.recorded_frames()
            ) {
                (Some(frame), Some((_, frames, _))) => {
                    format!(" - recorded frame {frame} of 0 to {}", frames - 1)
                }
                _ => String::new(),
            } + if self.paused { " - paused" } else { "" }
        ));
    }

    /// Ends the session: the screenshot if asked for, the report, and every Vulkan object
    /// freed before the context closes, so that its teardown is checked whole.
    pub fn close(mut self) -> Result<ViewReport> {
        let idle = self.presenter.idle(&self.ctx).map(|_| ());
        let camera = self.frame_camera();
        let shot = match (idle, &self.screenshot, &self.draw) {
            (Err(e), _, _) => Err(ViewerError::from(e)),
            (Ok(()), Some(path), Some(draw)) => draw
                .render(&self.ctx, self.animated.animation(), self.time, &camera)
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
            (Ok(()), _, _) => Ok(()),
        };
        self.report.selected = self.selected;
        self.hold_in_recording();
        self.report.recorded_frame = self
            .animated
            .recorded_frame_at(self.time)
            .zip(self.animated.recorded_frames().map(|(_, frames, _)| frames));
        self.report.heading_degrees = heading_degrees(&self.animated, &self.walker, self.selected);
        match (
            &self.animated,
            self.animated.motion(),
            self.animated.walkers(),
        ) {
            (AnimatedScene::Clips(crowd, _), _, _) => {
                let a = crowd.agents()[self.selected];
                self.report.rate = a.player.rate;
                self.report.clip = crowd.clips()[a.player.clip].name().to_string();
            }
            (_, Some(pass), Some(walkers)) => {
                // The state after the last frame (the screenshot's included).
                let state = pass.read_states(&self.ctx)?[self.selected];
                self.report.heading_degrees = state.heading.to_degrees();
                self.report.walking = Some(WalkReport {
                    speed: state.speed,
                    desired_speed: self.walker.desired.map(|d| d.0),
                    gait: weights_at(walkers, state.speed),
                });
            }
            _ => {}
        }
        let Session {
            draw,
            animated,
            mut presenter,
            ctx,
            mut report,
            window,
            ..
        } = self;
        let settled = presenter.settle(&ctx);
        drop((draw, animated, presenter));
        report.validation_errors = ctx.close();
        drop(window);
        settled?;
        shot.map(|_| report)
    }
}

/// The selected agent's heading, degrees.
fn heading_degrees(animated: &AnimatedScene, walker: &Walker, selected: usize) -> f32 {
    match animated {
        AnimatedScene::Clips(crowd, _) => crowd.agents()[selected].heading.to_degrees(),
        _ => walker.state.heading.to_degrees(),
    }
}

/// The gait's clips and weights at `speed`, e.g. "walk 0.40, run 0.60".
fn weights_at(walkers: &Walkers, speed: f32) -> String {
    let gait = walkers.gait();
    gait.blend_at(speed)
        .layers
        .iter()
        .flatten()
        .filter(|l| l.weight > 0.0)
        .map(|l| {
            let clip = &walkers.clips()[gait.clips()[l.gait_clip].clip];
            format!("{} {:.2}", clip.name(), l.weight)
        })
        .collect::<Vec<_>>()
        .join(", ")
}

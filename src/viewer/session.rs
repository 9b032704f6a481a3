//! A viewing session: the crowd, its passes, the presenter and what the user does to them.

use std::time::Instant;

use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use winit::dpi::PhysicalSize;
use winit::keyboard::KeyCode;
use winit::window::Window;

use super::camera::OrbitCamera;
use super::input::{Script, ScriptAction, CONTROLS, SCRIPT_STEP};
use super::presenter::{Presented, Presenter};
use super::steering::{clip_key, HeldKeys};
use super::{Result, ViewOptions, ViewReport, ViewerError};
use crate::render::scene::agent_tint;
use crate::render::{AnimatePass, DrawPass};
use crate::sim::crowd::Crowd;
use crate::vk::GpuContext;

/// The selected agent's colour multiplier.
const HIGHLIGHT: [f32; 4] = [1.6, 1.6, 0.5, 1.0];

/// Field order is drop order: the passes and the presenter (whose command buffers come from
/// the context's pool) before the context, Vulkan before the window.
pub struct Session {
    crowd: Crowd,
    draw: Option<DrawPass>,
    animate: AnimatePass,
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
        let crowd = options.crowd;
        let animate = AnimatePass::new(&ctx, &crowd, false)?;
        let presenter = Presenter::new(&ctx, surface)?;
        let heading = crowd.agents()[0].heading.to_degrees();
        let mut session = Session {
            report: ViewReport {
                start_heading_degrees: heading,
                heading_degrees: heading,
                ..ViewReport::default()
            },
            crowd,
            draw: None,
            animate,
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
            "crowd view: {} humans on {}; press H for the controls",
            self.crowd.agents().len(),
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
        // The old pass goes first; `rebuild` left no frame in flight.
        self.draw = None;
        self.draw = Some(DrawPass::new(
            &self.ctx,
            self.crowd.skeleton(),
            self.crowd.agents().len(),
            self.crowd.ground_size(),
            &self.animate,
            extent.width,
            extent.height,
        )?);
        self.highlight(self.selected, true)?;
        // The new pass has timed no frame yet.
        self.last_slot = None;
        self.report.swapchain_builds += 1;
        self.stale = false;
        Ok(())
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
        let clip_count = self.crowd.clips().len();
        match code {
            KeyCode::Escape => return Ok(true),
            KeyCode::Space => self.paused = !self.paused,
            KeyCode::KeyF => self.camera.follow = !self.camera.follow,
            KeyCode::KeyH => println!("crowd view controls:\n{CONTROLS}"),
            KeyCode::Tab => {
                self.highlight(self.selected, false)?;
                self.selected = (self.selected + 1) % self.crowd.agents().len();
                self.highlight(self.selected, true)?;
                self.report.start_heading_degrees =
                    self.crowd.agents()[self.selected].heading.to_degrees();
            }
            KeyCode::KeyC => {
                let next = (self.crowd.agents()[self.selected].player.clip + 1) % clip_count;
                self.switch_clip(next)?;
            }
            code => match clip_key(code) {
                Some(n) if n < clip_count => self.switch_clip(n)?,
                Some(_) => {}
                None => self.held.press(code),
            },
        }
        Ok(false)
    }

    fn switch_clip(&mut self, clip: usize) -> Result<()> {
        let a = self.crowd.agents()[self.selected];
        self.steer(a.heading, a.player.rate, clip)
    }

    fn steer(&mut self, heading: f32, rate: f32, clip: usize) -> Result<()> {
        let idle = self.presenter.idle(&self.ctx)?;
        self.crowd
            .steer(self.selected, self.time, heading, rate, clip);
        self.animate.update_agent(&idle, &self.crowd, self.selected);
        Ok(())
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
        let agent = self.crowd.agents()[self.selected];
        if let Some((heading, rate)) = self.held.steer(&agent, dt) {
            self.steer(heading, rate, agent.player.clip)?;
        }
        if self.stale {
            self.rebuild()?;
        }
        let Some(draw) = &self.draw else {
            return Ok(true);
        };
        let camera = self.camera.camera(&self.crowd, self.time, self.selected);
        let (ctx, animate, time) = (&self.ctx, &self.animate, self.time);
        let presented = self
            .presenter
            .present(ctx, draw.color_image(), |cmd, slot| {
                draw.record_frame(ctx, cmd, slot, animate, time, &camera, false)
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
            let timing = draw.timing(&self.ctx, previous, &self.animate)?;
            self.show_status(timing);
        }
        Ok(true)
    }

    fn show_status(&self, timing: crate::render::draw::FrameTiming) {
        let ms = |ns: Option<f64>| ns.map_or("-".into(), |n| format!("{:.1} ms", n / 1e6));
        let a = self.crowd.agents()[self.selected];
        self.window.set_title(&format!(
            "crowd - {} humans - {:.0} fps - animate {} draw {} - agent {} ({}, {:.0} deg){}",
            self.crowd.agents().len(),
            self.fps,
            ms(timing.compute_ns),
            ms(timing.draw_ns),
            self.selected,
            self.crowd.clips()[a.player.clip].name(),
            a.heading.to_degrees(),
            if self.paused { " - paused" } else { "" }
        ));
    }

    /// Ends the session: the screenshot if asked for, the report, and every Vulkan object
    /// freed before the context closes, so that its teardown is checked whole.
    pub fn close(mut self) -> Result<ViewReport> {
        let idle = self.presenter.idle(&self.ctx).map(|_| ());
        let camera = self.camera.camera(&self.crowd, self.time, self.selected);
        let shot = match (idle, &self.screenshot, &self.draw) {
            (Err(e), _, _) => Err(ViewerError::from(e)),
            (Ok(()), Some(path), Some(draw)) => draw
                .render(&self.ctx, &self.animate, self.time, &camera)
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
        let a = self.crowd.agents()[self.selected];
        self.report.selected = self.selected;
        self.report.heading_degrees = a.heading.to_degrees();
        self.report.rate = a.player.rate;
        self.report.clip = self.crowd.clips()[a.player.clip].name().to_string();
        let Session {
            draw,
            animate,
            presenter,
            ctx,
            mut report,
            window,
            ..
        } = self;
        drop((draw, animate, presenter));
        report.validation_errors = ctx.close();
        drop(window);
        shot.map(|_| report)
    }
}

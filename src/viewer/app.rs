//! The winit application: it opens the window when the event loop resumes and hands the
//! window's events to the session.

use std::io::Write as _;

use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::ActiveEventLoop;
use winit::keyboard::PhysicalKey;
use winit::window::{Window, WindowId};

use super::session::Session;
use super::{ViewOptions, ViewReport, ViewerError};

pub struct App {
    pub options: Option<ViewOptions>,
    pub session: Option<Session>,
    pub error: Option<ViewerError>,
    pub report: Option<ViewReport>,
}

impl App {
    pub fn new(options: ViewOptions) -> App {
        App {
            options: Some(options),
            session: None,
            error: None,
            report: None,
        }
    }

    fn fail(&mut self, event_loop: &ActiveEventLoop, e: ViewerError) {
        self.error.get_or_insert(e);
        self.finish(event_loop);
    }

    fn finish(&mut self, event_loop: &ActiveEventLoop) {
        if let Some(session) = self.session.take() {
            match session.close() {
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
        match Session::new(window, options) {
            Ok(session) => {
                // A closed or full standard output does not stop the window.
                let _ = writeln!(std::io::stdout(), "{}", session.describe());
                self.session = Some(session);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(session) = &mut self.session else {
            return;
        };
        match event {
            WindowEvent::CloseRequested => self.finish(event_loop),
            WindowEvent::Resized(_) => session.resized(),
            // Synthetic presses stand for keys already held when the window took focus: acting
            // on them would count those keys twice.
            WindowEvent::KeyboardInput {
                event,
                is_synthetic: false,
                ..
            } if !session.scripted() => {
                if let PhysicalKey::Code(code) = event.physical_key {
                    if event.state == ElementState::Pressed && !event.repeat {
                        match session.press(code) {
                            Ok(false) => {}
                            Ok(true) => self.finish(event_loop),
                            Err(e) => self.fail(event_loop, e),
                        }
                    } else if event.state == ElementState::Released {
                        session.release(code);
                    }
                }
            }
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => session
                .camera()
                .set_dragging(state == ElementState::Pressed),
            WindowEvent::CursorMoved { position, .. } => session
                .camera()
                .cursor_moved((position.x as f32, position.y as f32)),
            WindowEvent::MouseWheel { delta, .. } => {
                let lines = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                session.camera().wheel(lines);
            }
            WindowEvent::RedrawRequested => match session.frame() {
                Ok(true) => {}
                Ok(false) => self.finish(event_loop),
                Err(e) => self.fail(event_loop, e),
            },
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        if let Some(session) = &self.session {
            session.window().request_redraw();
        }
    }
}

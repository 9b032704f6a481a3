//! The viewer's camera: the crowd framed, or the selected agent followed, orbited and raised by
//! dragging the mouse and zoomed by the wheel.

use crate::render::scene::{Camera, CameraRig};

pub struct OrbitCamera {
    /// Degrees added to the rig's default orbit.
    orbit: f32,
    /// Multiplies the camera's height over its target.
    height: f32,
    /// Multiplies its distance.
    zoom: f32,
    pub follow: bool,
    dragging: bool,
    cursor: Option<(f32, f32)>,
}

impl Default for OrbitCamera {
    fn default() -> OrbitCamera {
        OrbitCamera {
            orbit: 0.0,
            height: 1.0,
            zoom: 1.0,
            follow: false,
            dragging: false,
            cursor: None,
        }
    }
}

impl OrbitCamera {
    pub fn set_dragging(&mut self, dragging: bool) {
        self.dragging = dragging;
    }

    /// The cursor moved to `p` (pixels): a drag orbits (x) and raises (y) the camera.
    pub fn cursor_moved(&mut self, p: (f32, f32)) {
        if let (true, Some(last)) = (self.dragging, self.cursor) {
            self.orbit += (p.0 - last.0) * 0.3;
            self.height = (self.height * (1.0 - (p.1 - last.1) * 0.003)).max(0.3);
        }
        self.cursor = Some(p);
    }

    /// The wheel turned by `lines`: zoom in (positive) or out.
    pub fn wheel(&mut self, lines: f32) {
        self.zoom *= 0.9f32.powf(lines);
    }

    /// The camera `frame` makes of the rig, following agent `selected` when asked to, then
    /// orbited, raised and zoomed by the user.
    pub fn camera(&self, selected: usize, frame: impl FnOnce(&CameraRig) -> Camera) -> Camera {
        let rig = CameraRig {
            orbit: Some(if self.follow {
                self.orbit - 35.0
            } else {
                self.orbit + 30.0
            }),
            height: None,
            distance: None,
            follow: self.follow.then_some(selected),
            inside: false,
        };
        let mut camera = frame(&rig);
        let offset = (camera.eye - camera.target) * self.zoom;
        camera.eye = camera.target + glam::Vec3::new(offset.x, offset.y * self.height, offset.z);
        camera
    }
}

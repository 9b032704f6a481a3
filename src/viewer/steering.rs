//! Steering the selected agent: held keys turn it and change its playback rate at bounded
//! rates, and a clip key switches its clip with a crossfade; a walker's keys change its
//! desired speed and direction, which its body follows.

use std::collections::HashSet;

use winit::keyboard::KeyCode;

use crate::anim::crowd::Agent;

/// Radians a second while Left or Right is held.
const TURN_RATE: f32 = std::f32::consts::FRAC_PI_2;
/// Playback rate change a second while Up or Down is held.
const RATE_CHANGE: f32 = 0.5;
/// The playback rates steering keeps to.
const RATES: std::ops::RangeInclusive<f32> = 0.25..=2.5;

/// The keys held down now.
#[derive(Default)]
pub struct HeldKeys(HashSet<KeyCode>);

impl HeldKeys {
    pub fn press(&mut self, key: KeyCode) {
        self.0.insert(key);
    }

    pub fn release(&mut self, key: KeyCode) {
        self.0.remove(&key);
    }

    fn any(&self, keys: &[KeyCode]) -> bool {
        keys.iter().any(|k| self.0.contains(k))
    }

    /// The heading and rate that `agent` has after `dt` seconds of the held keys, if they
    /// change anything.
    pub fn steer(&self, agent: &Agent, dt: f32) -> Option<(f32, f32)> {
        let turn = (self.any(&[KeyCode::ArrowLeft, KeyCode::KeyA]) as i32
            - self.any(&[KeyCode::ArrowRight, KeyCode::KeyD]) as i32) as f32;
        let faster = (self.any(&[KeyCode::ArrowUp, KeyCode::KeyW]) as i32
            - self.any(&[KeyCode::ArrowDown, KeyCode::KeyS]) as i32) as f32;
        (turn != 0.0 || faster != 0.0).then(|| {
            let rate =
                (agent.player.rate + faster * RATE_CHANGE * dt).clamp(*RATES.start(), *RATES.end());
            (agent.heading + turn * TURN_RATE * dt, rate)
        })
    }
}

/// Desired speed change a second while Up or Down is held, walking, m/s.
const SPEED_CHANGE: f32 = 1.0;

impl HeldKeys {
    /// A walker's desired (speed, direction) after `dt` seconds of the held keys, from
    /// `start`, if they change anything: Up and Down change the speed within 0 to `max`,
    /// Left and Right turn the direction (the body follows at its own turn rate).
    pub fn steer_walker(&self, start: (f32, f32), max: f32, dt: f32) -> Option<(f32, f32)> {
        let turn = (self.any(&[KeyCode::ArrowLeft, KeyCode::KeyA]) as i32
            - self.any(&[KeyCode::ArrowRight, KeyCode::KeyD]) as i32) as f32;
        let faster = (self.any(&[KeyCode::ArrowUp, KeyCode::KeyW]) as i32
            - self.any(&[KeyCode::ArrowDown, KeyCode::KeyS]) as i32) as f32;
        (turn != 0.0 || faster != 0.0).then(|| {
            (
                (start.0 + faster * SPEED_CHANGE * dt).clamp(0.0, max),
                start.1 + turn * TURN_RATE * dt,
            )
        })
    }
}

/// The clip a digit key picks (1 to 5), if it is one.
pub fn clip_key(code: KeyCode) -> Option<usize> {
    [
        KeyCode::Digit1,
        KeyCode::Digit2,
        KeyCode::Digit3,
        KeyCode::Digit4,
        KeyCode::Digit5,
    ]
    .iter()
    .position(|k| *k == code)
}

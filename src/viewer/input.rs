//! The viewer's keys and its scripts: what each key does (for `--help` and H), and scripted
//! runs (`--script`) that press and hold keys at a fixed time step, for tests and demos
//! without a person at the keys.

use winit::keyboard::KeyCode;

/// The controls, as `crowd view --help` and the H key list them.
pub const CONTROLS: &str =
    "  Left/Right or A/D   turn the selected agent (90 degrees a second; walking, its desired
                      direction, which its body follows at up to 270 degrees a second)
  Up/Down or W/S      speed it up or slow it down (its playback rate, and so its stride;
                      walking, its desired speed, 1 m/s a second, through idle, walk and run)
  Tab                 select the next agent (it is drawn highlighted)
  C or 1-5            switch its clip (the next one, or the crowd's clip 1 to 5), with a crossfade
                      (clip crowds)
  mouse drag          orbit the camera; wheel: zoom
  F                   follow the selected agent, or frame the crowd again
  Space               pause
  , and .             a replay: one recorded frame back or on (and pause)
  [ and ]             a replay: one second back or on; Home: the recording's frame 0
  H                   print these controls
  Esc                 quit";

/// The frame step of a scripted run: fixed, so that its results do not depend on the machine.
pub const SCRIPT_STEP: f32 = 1.0 / 30.0;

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

pub fn key(name: &str) -> Option<KeyCode> {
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
        "Comma" | "," => KeyCode::Comma,
        "Period" | "." => KeyCode::Period,
        "[" => KeyCode::BracketLeft,
        "]" => KeyCode::BracketRight,
        "Home" => KeyCode::Home,
        _ => return None,
    })
}

/// A script being played: the steps left and the time left in the current one.
pub struct Script {
    steps: Vec<ScriptStep>,
    left: Option<f32>,
}

/// What the script does this frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ScriptAction {
    /// Keep these keys held (none while waiting) for this frame.
    Hold(Option<KeyCode>),
    /// A key held until now is released.
    Release(KeyCode),
    Press(KeyCode),
    Resize(u32, u32),
    /// The script has ended.
    End,
}

impl Script {
    pub fn new(steps: Vec<ScriptStep>) -> Script {
        Script { steps, left: None }
    }

    /// The next action; a frame ends at the first `Hold` (one `SCRIPT_STEP` of it).
    pub fn next_action(&mut self) -> ScriptAction {
        let Some(step) = self.steps.first().cloned() else {
            return ScriptAction::End;
        };
        match step {
            ScriptStep::Wait(s) | ScriptStep::Hold(_, s) => {
                let left = self.left.get_or_insert(s);
                let held = match step {
                    ScriptStep::Hold(k, _) => Some(k),
                    _ => None,
                };
                if *left > 1e-4 {
                    *left -= SCRIPT_STEP;
                    return ScriptAction::Hold(held);
                }
                self.left = None;
                self.steps.remove(0);
                match held {
                    Some(k) => ScriptAction::Release(k),
                    None => self.next_action(),
                }
            }
            ScriptStep::Press(k) => {
                self.steps.remove(0);
                ScriptAction::Press(k)
            }
            ScriptStep::Resize(w, h) => {
                self.steps.remove(0);
                ScriptAction::Resize(w, h)
            }
        }
    }
}

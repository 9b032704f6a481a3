//! Value parsers for the command line: every number is checked against its range when it is
//! parsed, so that a bad value is a usage error (exit 2) naming the option, before anything
//! runs. Values that start with a hyphen (`-1`, `-inf`) reach these parsers
//! (`allow_hyphen_values`) and get the range message rather than clap's "unexpected
//! argument".

/// The largest crowd asked for on the command line (the device's own limit, usually lower, is
/// checked before anything is allocated for it).
const MAX_HUMANS: u64 = 10_000_000;
/// A command-line argument longer than this (bytes) is refused before parsing, so that no
/// message echoes it.
const MAX_ARGUMENT: usize = 4096;
/// Times further from 0 than this many seconds (11 days) lose their milliseconds in f32.
pub const MAX_TIME: f32 = crowd::anim::clip::MAX_TIME;

/// A whole number from `min` to `max`.
pub fn whole<T: TryFrom<u64>>(
    min: u64,
    max: u64,
    what: &'static str,
) -> impl Fn(&str) -> Result<T, String> + Clone + Send + Sync + 'static {
    move |s: &str| {
        s.trim()
            .parse::<u64>()
            .ok()
            .filter(|v| (min..=max).contains(v))
            .and_then(|v| T::try_from(v).ok())
            .ok_or_else(|| {
                if max == u64::MAX {
                    format!("must be a whole number of at least {min} ({what})")
                } else {
                    format!("must be a whole number from {min} to {max} ({what})")
                }
            })
    }
}

/// A finite number from `min` to `max`.
pub fn number(
    min: f32,
    max: f32,
    what: &'static str,
) -> impl Fn(&str) -> Result<f32, String> + Clone + Send + Sync + 'static {
    move |s: &str| {
        s.trim()
            .parse::<f32>()
            .ok()
            .filter(|v| (min..=max).contains(v))
            .ok_or_else(|| format!("must be a number from {min} to {max} ({what})"))
    }
}

pub fn humans(s: &str) -> Result<usize, String> {
    whole(1, MAX_HUMANS, "humans")(s)
}

/// Agents of a scenario: at most as many as a scenario file may hold.
pub fn agents(s: &str) -> Result<usize, String> {
    whole(1, crowd::asset::scenario::MAX_AGENTS as u64, "agents")(s)
}

pub fn seed(s: &str) -> Result<u64, String> {
    whole(0, u64::MAX, "a seed")(s)
}

pub fn time(s: &str) -> Result<f32, String> {
    number(-MAX_TIME, MAX_TIME, "seconds")(s)
}

/// The message for the first argument longer than [`MAX_ARGUMENT`], if any.
pub fn overlong_argument() -> Option<String> {
    std::env::args_os()
        .enumerate()
        .find(|(_, a)| a.len() > MAX_ARGUMENT)
        .map(|(i, a)| {
            format!(
                "argument {i} is {} bytes long; crowd takes arguments of at most {MAX_ARGUMENT} bytes",
                a.len()
            )
        })
}

/// A path that names something: an empty one would only give an error with no file in it.
pub fn path(s: &str) -> Result<std::path::PathBuf, String> {
    if s.trim().is_empty() {
        return Err("give a file or folder path".into());
    }
    Ok(s.into())
}

/// A clip or file argument: a shipped name or a path, not empty.
pub fn name_or_path(s: &str) -> Result<String, String> {
    path(s).map(|_| s.to_string())
}

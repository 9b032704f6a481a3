//! Scenario files (`scenarios/*.scenario.xml`): groups of agents, where they start and where
//! they go, the obstacles, the time step and how long the run lasts.
//!
//! ```xml
//! <scenario name="circle" dt="0.25" seconds="2000">
//!   <avoidance neighbor-dist="15" max-neighbors="10" time-horizon="10" time-horizon-obst="10"/>
//!   <group count="250" speed="1" max-speed="2" radius="1.5">
//!     <circle center="0 0" radius="199"/>
//!     <antipode center="0 0"/>
//!   </group>
//!   <obstacle points="-5 -5, 5 -5, 5 5, -5 5"/>
//!   <wall points="0 -20, 0 20"/>
//! </scenario>
//! ```
//!
//! Points are `x z` pairs in metres, separated by commas; polygons go anticlockwise in the
//! (x, z) plane drawn with x to the right and z up (as RVO2 has them), agents outside them.

use std::path::{Path, PathBuf};

use glam::Vec2;

mod overrides;
mod values;

pub use overrides::Override;
use values::{point, points, positive, signed_area, waypoints, whole, within, MAX_POINTS};

use super::dom::{Document, Element};
use super::files;
use crate::error::{short, Error, Result};
use crate::sim::measure::{polygon_area, Measure};
use crate::sim::neighbors::Period;
use crate::sim::scenario::{
    Avoidance, CrowdModel, Goals, Group, KeepRight, Placement, Scenario, MAX_SECONDS, MAX_STEPS,
};

/// The most agents a scenario file may ask for.
pub const MAX_AGENTS: usize = 4_000_000;
/// The shortest time step, seconds: a tenth of the finest step a crowd is simulated at.
const MIN_DT: f32 = 1e-3;

/// Refuses a run of `seconds` at steps of `dt` that would take more than [`MAX_STEPS`] steps.
pub fn check_steps(seconds: f32, dt: f32) -> std::result::Result<(), String> {
    let steps = (f64::from(seconds) / f64::from(dt)).round();
    if steps > MAX_STEPS as f64 {
        return Err(format!(
            "{seconds} s at steps of {dt} s is {steps:.0} steps; a run takes at most {MAX_STEPS}: run for less time or give a longer 'dt'"
        ));
    }
    Ok(())
}

/// A scenario, the gait its bodies walk with if it names one, and where its runs are
/// measured.
#[derive(Debug, Clone)]
pub struct ScenarioFile {
    pub scenario: Scenario,
    pub gait: Option<PathBuf>,
    pub measures: Vec<Measure>,
}

pub fn load(path: &Path) -> Result<ScenarioFile> {
    load_with(path, &[])
}

/// The scenario at `path` with `overrides` (`--set`) applied to its attributes. The file is
/// checked as written first, so that an error the overrides cause is reported as theirs.
pub fn load_with(path: &Path, overrides: &[Override]) -> Result<ScenarioFile> {
    let text = super::read_text(path)?;
    let plain = parse(&text, path)?;
    if overrides.is_empty() {
        return Ok(plain);
    }
    let mut doc = Document::parse(&text, path)?;
    let given = || {
        overrides
            .iter()
            .map(|o| format!("--set {o}"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    for o in overrides {
        o.apply(&mut doc)
            .map_err(|why| Error::in_file(path, format!("--set {o}: {why}")))?;
    }
    interpret(&doc, path).map_err(|e| Error::Invalid(format!("with {}: {e}", given())))
}

pub fn parse(text: &str, path: &Path) -> Result<ScenarioFile> {
    interpret(&Document::parse(text, path)?, path)
}

fn interpret(doc: &Document, path: &Path) -> Result<ScenarioFile> {
    let root = &doc.root;
    if root.name != "scenario" {
        return Err(doc.error(
            root.pos,
            format!("expected a <scenario> file, found <{}>", short(&root.name)),
        ));
    }
    root.check_attrs(doc, &["name", "dt", "seconds", "gait"])?;
    let dt_attr = root.required(doc, "dt")?;
    let dt = within(doc, dt_attr, MIN_DT, 1.0)?;
    let seconds_attr = root.required(doc, "seconds")?;
    let seconds = positive(doc, seconds_attr, MAX_SECONDS)?;
    check_steps(seconds, dt).map_err(|why| doc.error(seconds_attr.pos, why))?;
    let gait = match root.attr("gait") {
        Some(a) => Some(
            files::resolve(path, &a.value)
                .map_err(|why| doc.error(a.pos, format!("gait: {why}")))?,
        ),
        None => None,
    };
    let mut avoidance = Avoidance {
        neighbor_dist: 5.0,
        max_neighbors: 10,
        time_horizon: 3.0,
        time_horizon_obst: 2.0,
        margin: 0.03,
        model: CrowdModel::Orca,
        keep_right: KeepRight::Always,
    };
    let mut groups = Vec::new();
    let mut obstacles = Vec::new();
    let mut measures = Vec::new();
    let mut period = None;
    let mut agents = 0usize;
    for el in &root.children {
        match el.name.as_str() {
            "avoidance" => {
                el.check_attrs(
                    doc,
                    &[
                        "neighbor-dist",
                        "max-neighbors",
                        "time-horizon",
                        "time-horizon-obst",
                        "margin",
                        "model",
                        "keep-right",
                    ],
                )?;
                if let Some(a) = el.attr("neighbor-dist") {
                    avoidance.neighbor_dist = positive(doc, a, 1000.0)?;
                }
                if let Some(a) = el.attr("max-neighbors") {
                    avoidance.max_neighbors =
                        whole(doc, a, 1, crate::sim::orca::MAX_NEIGHBORS)?;
                }
                if let Some(a) = el.attr("time-horizon") {
                    avoidance.time_horizon = positive(doc, a, 1000.0)?;
                }
                if let Some(a) = el.attr("time-horizon-obst") {
                    avoidance.time_horizon_obst = positive(doc, a, 1000.0)?;
                }
                if let Some(a) = el.attr("margin") {
                    avoidance.margin = within(doc, a, 0.0, 10.0)?;
                }
                if let Some(a) = el.attr("model") {
                    avoidance.model = match a.value.as_str() {
                        "orca" => CrowdModel::Orca,
                        "pedestrian" => CrowdModel::Pedestrian,
                        other => {
                            return Err(doc.error(
                                a.pos,
                                format!(
                                    "model '{}': expected 'orca' (RVO2's agents, each at its preferred speed) or 'pedestrian' (slowed by the density ahead)",
                                    short(other)
                                ),
                            ))
                        }
                    };
                }
                if let Some(a) = el.attr("keep-right") {
                    avoidance.keep_right = match a.value.as_str() {
                        "always" => KeepRight::Always,
                        "oncoming" => KeepRight::Oncoming,
                        other => {
                            return Err(doc.error(
                                a.pos,
                                format!(
                                    "keep-right '{}': expected 'always' (among any neighbours) or 'oncoming' (meeting someone)",
                                    short(other)
                                ),
                            ))
                        }
                    };
                }
            }
            "group" => {
                let group = parse_group(doc, el)?;
                agents += group.count;
                if agents > MAX_AGENTS {
                    return Err(doc.error(
                        el.pos,
                        format!("the scenario has more than {MAX_AGENTS} agents"),
                    ));
                }
                groups.push(group);
            }
            "door" => {
                let door = parse_door(doc, el, measures.len())?;
                if obstacles.iter().map(Vec::len).sum::<usize>() + 4 > MAX_POINTS {
                    return Err(doc.error(el.pos, format!("more than {MAX_POINTS} obstacle points")));
                }
                obstacles.extend(door.walls);
                if let Some(line) = door.measure {
                    if measures.len() == MAX_MEASURES {
                        return Err(doc.error(
                            el.pos,
                            format!("a scenario has at most {MAX_MEASURES} <measure>s"),
                        ));
                    }
                    measures.push(line);
                }
            }
            "obstacle" | "wall" => {
                el.check_attrs(doc, &["points"])?;
                let a = el.required(doc, "points")?;
                let points = points(doc, a)?;
                let wall = el.name == "wall";
                if wall && points.len() != 2 {
                    return Err(doc.error(
                        a.pos,
                        format!("a <wall> has 2 points, not {}", points.len()),
                    ));
                }
                if !wall && points.len() < 3 {
                    return Err(doc.error(
                        a.pos,
                        format!(
                            "a polygon needs at least 3 points, found {}; use <wall points=\"x z, x z\"/> for a wall",
                            points.len()
                        ),
                    ));
                }
                if !wall && signed_area(&points) <= 0.0 {
                    return Err(doc.error(
                        a.pos,
                        "the polygon goes clockwise (or has no area): list its points anticlockwise, x to the right and z up",
                    ));
                }
                if obstacles.iter().map(Vec::len).sum::<usize>() + points.len() > MAX_POINTS {
                    return Err(doc.error(a.pos, format!("more than {MAX_POINTS} obstacle points")));
                }
                obstacles.push(points);
            }
            "periodic" => {
                el.check_attrs(doc, &["x"])?;
                if period.is_some() {
                    return Err(doc.error(el.pos, "a scenario has one <periodic>; this is a second"));
                }
                let a = el.required(doc, "x")?;
                let ends = point(doc, a)?;
                if ends.y <= ends.x || ends.y - ends.x > 1e5 {
                    return Err(doc.error(
                        a.pos,
                        "x=\"start end\": the end must lie beyond the start, at most 100 km on",
                    ));
                }
                period = Some((
                    Period {
                        start: ends.x,
                        length: ends.y - ends.x,
                    },
                    a.pos,
                ));
            }
            "measure" => {
                if measures.len() == MAX_MEASURES {
                    return Err(doc.error(
                        el.pos,
                        format!("a scenario has at most {MAX_MEASURES} <measure>s"),
                    ));
                }
                measures.push(parse_measure(doc, el, measures.len())?);
            }
            other => {
                return Err(doc.error(
                    el.pos,
                    format!(
                        "unknown element <{}> in <scenario>; expected <avoidance>, <group>, <obstacle>, <wall>, <door>, <periodic> or <measure>",
                        short(other)
                    ),
                ))
            }
        }
    }
    if groups.is_empty() {
        return Err(doc.error(root.pos, "the scenario has no <group> of agents"));
    }
    if let Some((period, pos)) = period {
        // Three cells of the neighbour grid fit along it, so that no agent meets another
        // twice, once each way round.
        let reach = groups
            .iter()
            .map(|g| 2.0 * g.radius)
            .fold(avoidance.neighbor_dist, f32::max);
        if period.length < 3.0 * reach {
            return Err(doc.error(
                pos,
                format!(
                    "the period is {} m long; it must be at least 3 times the neighbour distance ({} m): make it longer or the neighbour distance shorter",
                    period.length,
                    3.0 * reach
                ),
            ));
        }
    }
    let name = root.attr("name").map_or_else(
        || {
            path.file_name()
                .map(|f| {
                    f.to_string_lossy()
                        .trim_end_matches(".scenario.xml")
                        .to_string()
                })
                .unwrap_or_default()
        },
        |a| a.value.clone(),
    );
    Ok(ScenarioFile {
        scenario: Scenario {
            name,
            dt,
            seconds,
            avoidance,
            groups,
            obstacles,
            period: period.map(|(p, _)| p),
        },
        gait,
        measures,
    })
}

/// The most measures a scenario may have.
const MAX_MEASURES: usize = 64;

/// A door: a wall with an opening, and the line across the opening if it is measured.
struct Door {
    walls: [Vec<Vec2>; 2],
    measure: Option<Measure>,
}

/// `<door points="x z, x z" width="w" [measure="name"]/>`: a wall between the two points with
/// an opening `w` metres wide at its middle, so that a study can vary the width alone; with
/// `measure`, a line measure across the opening under that name.
fn parse_door(doc: &Document, el: &Element, index: usize) -> Result<Door> {
    el.check_attrs(doc, &["points", "width", "measure"])?;
    let a = el.required(doc, "points")?;
    let [from, to] = points(doc, a)?[..] else {
        return Err(doc.error(a.pos, "a <door> is in a wall between 2 points"));
    };
    let length = (to - from).length();
    let w = el.required(doc, "width")?;
    let width = positive(doc, w, 1000.0)?;
    if width >= length {
        return Err(doc.error(
            w.pos,
            format!("the door is {width} m wide in a wall {length} m long: make it narrower than its wall"),
        ));
    }
    let middle = (from + to) / 2.0;
    let half = (to - from) / length * (width / 2.0);
    let measure = el.attr("measure").map(|m| Measure::Line {
        name: if m.value.is_empty() {
            format!("measure {}", index + 1)
        } else {
            m.value.clone()
        },
        from: middle - half,
        to: middle + half,
    });
    Ok(Door {
        walls: [vec![from, middle - half], vec![middle + half, to]],
        measure,
    })
}

/// `<measure area="x z, x z, x z, ..."/>` (a polygon, anticlockwise) or `<measure line="x z,
/// x z"/>`, with an optional `name`.
fn parse_measure(doc: &Document, el: &Element, index: usize) -> Result<Measure> {
    el.check_attrs(doc, &["name", "area", "line"])?;
    let name = el
        .attr("name")
        .map_or_else(|| format!("measure {}", index + 1), |a| a.value.clone());
    match (el.attr("area"), el.attr("line")) {
        (Some(a), None) => {
            let polygon = points(doc, a)?;
            if polygon.len() < 3 {
                return Err(doc.error(
                    a.pos,
                    format!("an area needs at least 3 points, found {}", polygon.len()),
                ));
            }
            if polygon_area(&polygon) <= 0.0 {
                return Err(doc.error(
                    a.pos,
                    "the area goes clockwise (or has no area): list its points anticlockwise, x to the right and z up",
                ));
            }
            Ok(Measure::Area { name, polygon })
        }
        (None, Some(a)) => match points(doc, a)?[..] {
            [from, to] if from != to => Ok(Measure::Line { name, from, to }),
            ref other => Err(doc.error(
                a.pos,
                format!(
                    "a line is 2 different points, not {}",
                    if other.len() == 2 {
                        "one point twice".to_string()
                    } else {
                        other.len().to_string()
                    }
                ),
            )),
        },
        _ => Err(doc.error(
            el.pos,
            "a <measure> gives either area=\"x z, x z, x z\" or line=\"x z, x z\"",
        )),
    }
}

fn parse_group(doc: &Document, el: &Element) -> Result<Group> {
    el.check_attrs(
        doc,
        &[
            "count",
            "speed",
            "speed-spread",
            "max-speed",
            "radius",
            "arrive",
        ],
    )?;
    let count = whole(doc, el.required(doc, "count")?, 1, MAX_AGENTS)?;
    let speed = positive(doc, el.required(doc, "speed")?, 20.0)?;
    let speed_spread = match el.attr("speed-spread") {
        Some(a) => {
            let v = within(doc, a, 0.0, 20.0)?;
            if v >= speed {
                return Err(doc.error(
                    a.pos,
                    format!("speed-spread {v} must be below the speed {speed}: a speed is above 0"),
                ));
            }
            v
        }
        None => 0.0,
    };
    let max_speed = match el.attr("max-speed") {
        Some(a) => {
            let v = positive(doc, a, 40.0)?;
            if v < speed + speed_spread {
                return Err(doc.error(
                    a.pos,
                    format!(
                        "max-speed {v} is below the fastest preferred speed {}",
                        speed + speed_spread
                    ),
                ));
            }
            v
        }
        None => 1.5 * (speed + speed_spread),
    };
    let radius = positive(doc, el.required(doc, "radius")?, 10.0)?;
    let arrive = match el.attr("arrive") {
        Some(a) => positive(doc, a, 1e4)?,
        None => radius,
    };
    let mut placement = None;
    let mut goals = None;
    for child in &el.children {
        let p = |name: &str| -> Result<Vec2> { point(doc, child.required(doc, name)?) };
        let set_once = |slot: bool, what: &str| -> Result<()> {
            if slot {
                return Err(doc.error(
                    child.pos,
                    format!("a <group> has one {what}; this is a second"),
                ));
            }
            Ok(())
        };
        match child.name.as_str() {
            "circle" | "rectangle" | "hexagonal" | "rings" | "random" => {
                set_once(
                    placement.is_some(),
                    "start (<circle>, <rectangle>, <hexagonal>, <rings> or <random>)",
                )?;
                placement = Some(match child.name.as_str() {
                    "circle" => {
                        child.check_attrs(doc, &["center", "radius"])?;
                        Placement::Circle {
                            center: p("center")?,
                            radius: positive(doc, child.required(doc, "radius")?, 1e6)?,
                        }
                    }
                    "rings" => {
                        child.check_attrs(doc, &["center", "spacing"])?;
                        Placement::Rings {
                            center: p("center")?,
                            spacing: positive(doc, child.required(doc, "spacing")?, 1e4)?,
                        }
                    }
                    kind => {
                        child.check_attrs(doc, &["min", "max"])?;
                        let (min, max) = (p("min")?, p("max")?);
                        if !(max.x > min.x && max.y > min.y) {
                            return Err(doc.error(
                                child.pos,
                                "'max' must lie beyond 'min' in x and in z",
                            ));
                        }
                        match kind {
                            "rectangle" => Placement::Rectangle { min, max },
                            "hexagonal" => Placement::Hexagonal { min, max },
                            _ => Placement::Random { min, max },
                        }
                    }
                });
            }
            "antipode" | "goal" | "shift" | "waypoints" | "wander" | "heading" => {
                set_once(
                    goals.is_some(),
                    "goal (<antipode>, <goal>, <shift>, <waypoints>, <wander> or <heading>)",
                )?;
                goals = Some(match child.name.as_str() {
                    "antipode" => {
                        child.check_attrs(doc, &["center"])?;
                        Goals::Antipode { center: p("center")? }
                    }
                    "goal" => {
                        child.check_attrs(doc, &["at"])?;
                        Goals::Point(p("at")?)
                    }
                    "shift" => {
                        child.check_attrs(doc, &["by"])?;
                        Goals::Shift(p("by")?)
                    }
                    "heading" => {
                        child.check_attrs(doc, &["direction"])?;
                        let a = child.required(doc, "direction")?;
                        let direction = point(doc, a)?;
                        if direction.length() < 1e-6 {
                            return Err(doc.error(a.pos, "the direction has no length"));
                        }
                        Goals::Heading(direction.normalize())
                    }
                    "waypoints" => {
                        child.check_attrs(doc, &["points"])?;
                        let a = child.required(doc, "points")?;
                        Goals::Waypoints(waypoints(doc, a)?)
                    }
                    _ => {
                        child.check_attrs(doc, &["min", "max", "stand", "pause"])?;
                        let (min, max) = (p("min")?, p("max")?);
                        if !(max.x > min.x && max.y > min.y) {
                            return Err(doc.error(
                                child.pos,
                                "'max' must lie beyond 'min' in x and in z",
                            ));
                        }
                        let stand = match child.attr("stand") {
                            Some(a) => within(doc, a, 0.0, 1.0)?,
                            None => 0.0,
                        };
                        let pause = match child.attr("pause") {
                            Some(a) => within(doc, a, 0.0, 3600.0)?,
                            None => 0.0,
                        };
                        Goals::Wander {
                            min,
                            max,
                            stand,
                            pause,
                        }
                    }
                });
            }
            other => {
                return Err(doc.error(
                    child.pos,
                    format!(
                        "unknown element <{}> in <group>; expected a start (<circle>, <rectangle>, <hexagonal>, <rings>, <random>) and a goal (<antipode>, <goal>, <shift>, <waypoints>, <wander>, <heading>)",
                        short(other)
                    ),
                ))
            }
        }
    }
    let placement = placement.ok_or_else(|| {
        doc.error(
            el.pos,
            "the <group> needs a start: <circle>, <rectangle>, <hexagonal>, <rings> or <random>",
        )
    })?;
    let goals = goals.ok_or_else(|| {
        doc.error(
            el.pos,
            "the <group> needs a goal: <antipode>, <goal>, <shift>, <waypoints> or <wander>",
        )
    })?;
    Ok(Group {
        count,
        placement,
        goals,
        speed,
        speed_spread,
        max_speed_factor: max_speed / speed,
        radius,
        arrive,
    })
}

/// An [`Error`] for a scenario that parsed but cannot run (agents in obstacles...), naming
/// the file.
pub fn invalid(path: &Path, why: impl std::fmt::Display) -> Error {
    Error::Invalid(format!("{}: {why}", path.display()))
}

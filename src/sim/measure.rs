//! Measuring a run as pedestrian experiments do: the density and speed of the agents inside an
//! area, and the flow of agents across a line, step by step and summed over each second.

use glam::Vec2;

use crate::sim::neighbors::{offset, Period};

/// A place where a run is measured.
#[derive(Debug, Clone, PartialEq)]
pub enum Measure {
    /// A polygon (anticlockwise, three points or more): agents per square metre inside it,
    /// and their mean speed.
    Area { name: String, polygon: Vec<Vec2> },
    /// A segment: the agents that cross it, each way.
    Line { name: String, from: Vec2, to: Vec2 },
}

impl Measure {
    pub fn name(&self) -> &str {
        match self {
            Measure::Area { name, .. } | Measure::Line { name, .. } => name,
        }
    }
}

/// What one measure has summed: over samples (agent-steps) for an area, over crossings for a
/// line.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Sums {
    /// Area: agents inside, summed over steps. Line: crossings to its left (anticlockwise from
    /// `from` to `to`).
    count: u64,
    /// Area: their speeds, summed. Line: crossings to its right.
    speed_or_back: f64,
}

/// One second of a run: per measure, its density (per square metre) and mean speed (m/s), or
/// its crossings.
#[derive(Debug, Clone, PartialEq)]
pub struct Second {
    pub time: f32,
    pub values: Vec<MeasureValue>,
}

/// A measure's figures over some steps.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MeasureValue {
    /// Mean agents per square metre, and their mean speed (`None` with nobody inside).
    Area { density: f64, speed: Option<f64> },
    /// Agents that crossed to the left and to the right, and the flow per second both ways.
    Line { left: u64, right: u64, flow: f64 },
}

/// The measures of a run, fed the agents' positions and velocities after every step.
#[derive(Debug, Clone)]
pub struct Measurements {
    measures: Vec<Measure>,
    areas: Vec<f32>,
    dt: f32,
    previous: Vec<Vec2>,
    steps: u64,
    total: Vec<Sums>,
    /// Sums of the second under way, and the seconds completed.
    second: Vec<Sums>,
    second_steps: u64,
    steps_per_second: u64,
    seconds: Vec<Second>,
    /// Per measure, the times of its crossings (lines only), seconds from the start.
    crossings: Vec<Vec<f32>>,
    /// A periodic corridor's: a move out of one end and in at the other crosses nothing
    /// between.
    period: Option<Period>,
}

impl Measurements {
    /// Measures of a run stepped every `dt` seconds, its agents first at `start`.
    pub fn new(measures: Vec<Measure>, dt: f32, start: &[Vec2]) -> Measurements {
        let areas = measures
            .iter()
            .map(|m| match m {
                Measure::Area { polygon, .. } => polygon_area(polygon),
                Measure::Line { .. } => 0.0,
            })
            .collect();
        let n = measures.len();
        Measurements {
            measures,
            areas,
            dt,
            previous: start.to_vec(),
            steps: 0,
            total: vec![Sums::default(); n],
            second: vec![Sums::default(); n],
            second_steps: 0,
            steps_per_second: (1.0 / f64::from(dt)).round().max(1.0) as u64,
            seconds: Vec::new(),
            crossings: vec![Vec::new(); n],
            period: None,
        }
    }

    /// The same, for agents wrapping along `period`.
    pub fn with_period(mut self, period: Option<Period>) -> Measurements {
        self.period = period;
        self
    }

    pub fn measures(&self) -> &[Measure] {
        &self.measures
    }

    pub fn is_empty(&self) -> bool {
        self.measures.is_empty()
    }

    /// Takes the state after a step: where every agent is and how fast it goes.
    pub fn record(&mut self, positions: &[Vec2], velocities: &[Vec2]) {
        let time = ((self.steps + 1) as f64 * f64::from(self.dt)) as f32;
        for (k, m) in self.measures.iter().enumerate() {
            let add = match m {
                Measure::Area { polygon, .. } => {
                    let mut sums = Sums::default();
                    for (p, v) in positions.iter().zip(velocities) {
                        if inside(polygon, *p) {
                            sums.count += 1;
                            sums.speed_or_back += f64::from(v.length());
                        }
                    }
                    sums
                }
                Measure::Line { from, to, .. } => {
                    let mut sums = Sums::default();
                    for (a, b) in self.previous.iter().zip(positions) {
                        let a = *b + offset(self.period, *b, *a);
                        let crossed = crossing(*from, *to, a, *b);
                        match crossed {
                            Some(true) => sums.count += 1,
                            Some(false) => sums.speed_or_back += 1.0,
                            None => {}
                        }
                        if crossed.is_some() {
                            self.crossings[k].push(time);
                        }
                    }
                    sums
                }
            };
            for sums in [&mut self.total[k], &mut self.second[k]] {
                sums.count += add.count;
                sums.speed_or_back += add.speed_or_back;
            }
        }
        self.previous.clear();
        self.previous.extend_from_slice(positions);
        self.steps += 1;
        self.second_steps += 1;
        if self.second_steps == self.steps_per_second {
            let values = self.values(&self.second, self.second_steps);
            self.seconds.push(Second {
                time: (self.steps as f64 * f64::from(self.dt)) as f32,
                values,
            });
            self.second = vec![Sums::default(); self.measures.len()];
            self.second_steps = 0;
        }
    }

    fn values(&self, sums: &[Sums], steps: u64) -> Vec<MeasureValue> {
        let seconds = steps as f64 * f64::from(self.dt);
        self.measures
            .iter()
            .zip(sums)
            .zip(&self.areas)
            .map(|((m, s), area)| match m {
                Measure::Area { .. } => MeasureValue::Area {
                    density: s.count as f64 / (steps.max(1) as f64 * f64::from(*area)),
                    speed: (s.count > 0).then(|| s.speed_or_back / s.count as f64),
                },
                Measure::Line { .. } => {
                    let right = s.speed_or_back as u64;
                    MeasureValue::Line {
                        left: s.count,
                        right,
                        flow: (s.count + right) as f64 / seconds.max(f64::MIN_POSITIVE),
                    }
                }
            })
            .collect()
    }

    /// Each measure over the whole run so far.
    pub fn totals(&self) -> Vec<MeasureValue> {
        self.values(&self.total, self.steps)
    }

    /// When the agents crossed measure `k` (a line), seconds from the start, in order.
    pub fn crossing_times(&self, k: usize) -> &[f32] {
        &self.crossings[k]
    }

    /// Each completed second of the run.
    pub fn seconds(&self) -> &[Second] {
        &self.seconds
    }
}

/// Twice the signed area of a polygon, halved: positive anticlockwise (x right, z up).
pub fn polygon_area(polygon: &[Vec2]) -> f32 {
    let n = polygon.len();
    0.5 * (0..n)
        .map(|i| polygon[i].perp_dot(polygon[(i + 1) % n]))
        .sum::<f32>()
}

/// Whether `p` lies inside `polygon` (crossings of the ray from `p` towards +x).
pub fn inside(polygon: &[Vec2], p: Vec2) -> bool {
    let n = polygon.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (polygon[i], polygon[(i + 1) % n]);
        if (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x) {
            inside = !inside;
        }
    }
    inside
}

/// Whether the move from `a` to `b` crosses the segment from `from` to `to`: `Some(true)`
/// to its left (the side anticlockwise of the way from `from` to `to`), `Some(false)` to its
/// right. A move that ends on the segment has crossed; one that starts on it has not.
pub fn crossing(from: Vec2, to: Vec2, a: Vec2, b: Vec2) -> Option<bool> {
    let way = to - from;
    let (side_a, side_b) = (way.perp_dot(a - from), way.perp_dot(b - from));
    let changes = (side_a < 0.0 && side_b >= 0.0) || (side_a > 0.0 && side_b <= 0.0);
    if !changes {
        return None;
    }
    // Where the move meets the segment's line, along the segment (0 at `from`, 1 at `to`).
    let step = b - a;
    let t = (a - from).perp_dot(step) / way.perp_dot(step);
    (0.0..=1.0).contains(&t).then_some(side_a < 0.0)
}
